# posecast::testing: analytic scenes and synthetic frames with known answers, shared by the tests
# and the benchmarks. Header-only and never installed. It needs posecast::core; synthetic_depth.h
# also builds estimator inputs (posecast/estimators/point_cloud.h), so its users link
# posecast::estimators themselves and the renderer's tests stay free of it.
add_library(posecast_testing INTERFACE)
add_library(posecast::testing ALIAS posecast_testing)
target_include_directories(posecast_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(posecast_testing INTERFACE posecast::core)
