# tests of posecast::renderer
posecast_test(renderer embree_renderer LIBS posecast::renderer)
