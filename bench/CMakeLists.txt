# benchmarks: each prints medians and a ratio against a baseline measured in the same run
add_executable(posecast_bench_skinning skinning_bench.cpp)
target_link_libraries(posecast_bench_skinning PRIVATE posecast::bodies)
find_package(embree 3 REQUIRED)
add_executable(posecast_bench_render render_bench.cpp)
target_link_libraries(posecast_bench_render PRIVATE posecast::renderer embree)
add_executable(posecast_bench_knn knn_bench.cpp)
# faiss directly for its flat scan over the shared store; prototypes from posecast::testing frames
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(faiss REQUIRED)
target_link_libraries(posecast_bench_knn PRIVATE posecast::estimators posecast::testing faiss
  OpenMP::OpenMP_CXX)
add_executable(posecast_bench_features features_bench.cpp)
# timed on the synthetic depth frames of posecast::testing
target_link_libraries(posecast_bench_features PRIVATE posecast::estimators posecast::testing)
# frames/s through the plug-in's C ABI against the same rendering called directly
add_executable(posecast_bench_abi abi_bench.cpp)
# the estimate section trains its model with experiments' extraction
target_link_libraries(posecast_bench_abi PRIVATE posecast::plugin_loader posecast::scenarios
  posecast::experiments)
target_compile_definitions(posecast_bench_abi PRIVATE
  POSECAST_PLUGIN_FILE="$<TARGET_FILE:posecast_plugin>")
add_dependencies(posecast_bench_abi posecast_plugin)
# what writing a dataset costs with rendering taken out: PNG levels, the writer's frames/s
add_executable(posecast_bench_writer writer_bench.cpp)
target_link_libraries(posecast_bench_writer PRIVATE posecast::datasets)
# the action-mixture model's training and inference against k-NN on the default scenario's VISH
add_executable(posecast_bench_amm amm_bench.cpp)
target_link_libraries(posecast_bench_amm PRIVATE posecast::experiments posecast::scenarios)
# the moving-sensor loop's frames/s against rendering and estimating from a fixed sensor
add_executable(posecast_bench_viewpoint viewpoint_bench.cpp)
target_link_libraries(posecast_bench_viewpoint PRIVATE posecast::viewpoint posecast::experiments)
# controlled occlusion: targets met per occluder kind, fixed and orbiting sensor, and the
# placement's cost against the same frames rendered without it
add_executable(posecast_bench_occlusion occlusion_bench.cpp)
target_link_libraries(posecast_bench_occlusion PRIVATE posecast::scenarios)
