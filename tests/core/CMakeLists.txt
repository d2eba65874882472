posecast_test(core status LIBS posecast::core)
posecast_test(core rng LIBS posecast::core)
posecast_test(core camera LIBS posecast::core)
posecast_test(core parallel LIBS posecast::core)
