find_package(assimp 5.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
posecast_module(bodies DEPS posecast::core
  PRIVATE_DEPS assimp::assimp yaml-cpp nlohmann_json::nlohmann_json)
