# tests of posecast::experiments
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
posecast_test(experiments experiment LIBS posecast::experiments nlohmann_json::nlohmann_json)
posecast_test(experiments score LIBS posecast::experiments)
# score_test writes ITOP-style HDF5 fixtures with HDF5's C API
target_include_directories(experiments_score_test PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(experiments_score_test PRIVATE ${HDF5_C_LIBRARIES})
# the PNG charts, private to the library: its src/ on the include path
posecast_test(experiments plot LIBS posecast::experiments)
target_include_directories(experiments_plot_test PRIVATE ${PROJECT_SOURCE_DIR}/experiments/src)
posecast_test(experiments viewpoint_eval LIBS posecast::experiments nlohmann_json::nlohmann_json)
posecast_test(experiments occlusion_study LIBS posecast::experiments nlohmann_json::nlohmann_json)
# the occlusion figure of posecast generate (uses the chart colours: src/ on the include path)
posecast_test(experiments occlusion_figures LIBS posecast::experiments)
target_include_directories(experiments_occlusion_figures_test PRIVATE
  ${PROJECT_SOURCE_DIR}/experiments/src)
# sharded feature extraction: merged parts against a single extraction byte for byte
posecast_test(experiments feature_shards LIBS posecast::experiments)
