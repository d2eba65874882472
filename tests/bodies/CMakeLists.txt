# tests of posecast::bodies
posecast_test(bodies bvh LIBS posecast::bodies)
posecast_test(bodies retarget LIBS posecast::bodies)
find_package(assimp 5.2 REQUIRED)
posecast_test(bodies skeleton LIBS posecast::bodies)
posecast_test(bodies skinned_mesh LIBS posecast::bodies assimp::assimp)
posecast_test(bodies skinning LIBS posecast::bodies)
posecast_test(bodies cesium_animation LIBS posecast::bodies assimp::assimp)
posecast_test(bodies mesh_export LIBS posecast::bodies assimp::assimp)
posecast_test(bodies gltf_check LIBS posecast::bodies)
# the draft joint map printed when no map matches a skeleton
posecast_test(bodies joint_map_draft LIBS posecast::bodies)
