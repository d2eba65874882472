# tests of posecast::scenarios
