# tests of posecast::scenarios
find_package(GTest REQUIRED)
include(GoogleTest)

posecast_test(scenarios scenario LIBS posecast::scenarios)
posecast_test(scenarios trajectory LIBS posecast::scenarios)
posecast_test(scenarios simulation LIBS posecast::scenarios)
posecast_test(scenarios occluders LIBS posecast::scenarios)
