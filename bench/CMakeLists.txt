# benchmarks: each prints medians and a ratio against a baseline measured in the same run
add_executable(posecast_bench_skinning skinning_bench.cpp)
target_link_libraries(posecast_bench_skinning PRIVATE posecast::bodies)
find_package(embree 3 REQUIRED)
add_executable(posecast_bench_render render_bench.cpp)
target_link_libraries(posecast_bench_render PRIVATE posecast::renderer embree)
add_executable(posecast_bench_knn knn_bench.cpp)
target_link_libraries(posecast_bench_knn PRIVATE posecast::estimators)
