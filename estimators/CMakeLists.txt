posecast_module(estimators DEPS posecast::core)
