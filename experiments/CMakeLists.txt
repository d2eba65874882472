# experiments over datasets and simulations: feature extraction and its cache, the protocol
# runner, result tables, results.json, plots, scoring, and one file per experiment
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
posecast_module(experiments DEPS posecast::datasets posecast::estimators posecast::scenarios
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# HDF5's C API for reading ITOP-style prediction files (score.h), privately
target_include_directories(posecast_experiments PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(posecast_experiments PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(posecast_experiments PRIVATE ${HDF5_C_LIBRARIES})
