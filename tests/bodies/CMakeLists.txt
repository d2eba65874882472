# tests of posecast::bodies
