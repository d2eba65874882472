# tests of posecast::renderer
