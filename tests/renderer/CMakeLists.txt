# tests of posecast::renderer
posecast_test(renderer embree_renderer LIBS posecast::renderer posecast::testing)
posecast_test(renderer sensor_preset LIBS posecast::renderer)
posecast_test(renderer tof_noise LIBS posecast::renderer posecast::testing)
posecast_test(renderer osmesa_renderer LIBS posecast::renderer posecast::testing)
posecast_test(renderer png_io LIBS posecast::renderer)
posecast_test(renderer preview LIBS posecast::renderer posecast::testing)
posecast_test(renderer backend_crosscheck LIBS posecast::renderer posecast::testing)
posecast_test(renderer exposure LIBS posecast::renderer posecast::testing)
