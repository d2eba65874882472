# tests of posecast::bodies
posecast_test(bodies bvh LIBS posecast::bodies)
posecast_test(bodies retarget LIBS posecast::bodies)
find_package(assimp 5.2 REQUIRED)
posecast_test(bodies skeleton LIBS posecast::bodies)
posecast_test(bodies skinned_mesh LIBS posecast::bodies assimp::assimp)
posecast_test(bodies skinning LIBS posecast::bodies)
posecast_test(bodies cesium_animation LIBS posecast::bodies assimp::assimp)
posecast_test(bodies mesh_export LIBS posecast::bodies assimp::assimp)
