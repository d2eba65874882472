# tests of posecast::viewpoint
find_package(GTest REQUIRED)
include(GoogleTest)

posecast_test(viewpoint viewpoints LIBS posecast::viewpoint)
posecast_test(viewpoint viewpoint_loop LIBS posecast::viewpoint posecast::experiments)
