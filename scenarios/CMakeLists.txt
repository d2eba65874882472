find_package(yaml-cpp REQUIRED)
posecast_module(scenarios DEPS posecast::bodies posecast::renderer posecast::estimators
  PRIVATE_DEPS yaml-cpp)
