# tests of posecast::bodies
posecast_test(bodies bvh LIBS posecast::bodies)
