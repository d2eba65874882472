# tests of posecast::estimators
