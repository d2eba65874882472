# tests of posecast::scenarios
find_package(GTest REQUIRED)
include(GoogleTest)
find_package(PNG REQUIRED)

posecast_test(scenarios scenario LIBS posecast::scenarios)
posecast_test(scenarios trajectory LIBS posecast::scenarios)
posecast_test(scenarios atomic_file LIBS posecast::scenarios)
posecast_test(scenarios dataset_writer LIBS posecast::scenarios PNG::PNG)
posecast_test(scenarios itop_writer LIBS posecast::scenarios)
posecast_test(scenarios simulation LIBS posecast::scenarios)
find_package(nlohmann_json 3 REQUIRED)
posecast_test(scenarios experiment LIBS posecast::scenarios nlohmann_json::nlohmann_json)
