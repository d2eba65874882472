# Joint map: the Quaternius human rig of quaternius-human-male.glb and
# quaternius-human-female.glb (66 joints, Unreal-style names, T-pose).
schema: posecast.joint_map/1
name: quaternius
kind: rig
detect: [pelvis, spine_01, spine_03, neck_01, upperarm_l, lowerarm_l, thigh_l, calf_l]
joints:
  hips: pelvis
  spine: spine_01
  chest: spine_03
  neck: neck_01
  head: head
  left_clavicle: clavicle_l
  left_upper_arm: upperarm_l
  left_forearm: lowerarm_l
  left_hand: hand_l
  right_clavicle: clavicle_r
  right_upper_arm: upperarm_r
  right_forearm: lowerarm_r
  right_hand: hand_r
  left_thigh: thigh_l
  left_shin: calf_l
  left_foot: foot_l
  left_toe: ball_l
  right_thigh: thigh_r
  right_shin: calf_r
  right_foot: foot_r
  right_toe: ball_r
