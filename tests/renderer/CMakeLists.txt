# tests of posecast::renderer
posecast_test(renderer embree_renderer LIBS posecast::renderer)
posecast_test(renderer osmesa_renderer LIBS posecast::renderer)
