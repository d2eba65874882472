# Joint map: the CesiumMan rig of cesium-man.glb (19 joints, A-pose). Its arm chain has three
# joints: shoulder (arm_joint_*_4 / arm_joint_R), elbow and wrist; there is no clavicle.
schema: posecast.joint_map/1
name: cesium-man
kind: rig
detect: [Skeleton_torso_joint_1, torso_joint_3, Skeleton_neck_joint_1, leg_joint_L_1]
joints:
  hips: Skeleton_torso_joint_1
  spine: Skeleton_torso_joint_2
  chest: torso_joint_3
  neck: Skeleton_neck_joint_1
  head: Skeleton_neck_joint_2
  left_upper_arm: Skeleton_arm_joint_L__4_
  left_forearm: Skeleton_arm_joint_L__3_
  left_hand: Skeleton_arm_joint_L__2_
  right_upper_arm: Skeleton_arm_joint_R
  right_forearm: Skeleton_arm_joint_R__2_
  right_hand: Skeleton_arm_joint_R__3_
  left_thigh: leg_joint_L_1
  left_shin: leg_joint_L_2
  left_foot: leg_joint_L_3
  left_toe: leg_joint_L_5
  right_thigh: leg_joint_R_1
  right_shin: leg_joint_R_2
  right_foot: leg_joint_R_3
  right_toe: leg_joint_R_5
