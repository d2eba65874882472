# posecast::testing: analytic scenes and synthetic frames with known answers, shared by the tests
# and the benchmarks. Header-only and never installed; it needs posecast::core only (the synthetic
# frames are core DepthImages).
add_library(posecast_testing INTERFACE)
add_library(posecast::testing ALIAS posecast_testing)
target_include_directories(posecast_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(posecast_testing INTERFACE posecast::core)
