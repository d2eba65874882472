# tests of posecast::plugin
