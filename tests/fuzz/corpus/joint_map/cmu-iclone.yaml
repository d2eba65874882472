# Joint map: the iClone Character Creator rig of the CMU motion capture database (root
# CC_Base_Hip or RL_BoneRoot, twist and finger bones, 60 fps, centimetres). The rig's zero pose
# lies along +Y with Z up, but the motion itself is Y up (head above feet along +Y), and the
# motion is what counts here. The pelvis, not the hip, carries the thighs.
schema: posecast.joint_map/1
name: cmu-iclone
kind: mocap
up_axis: y
detect: [CC_Base_Hip, CC_Base_Waist, CC_Base_Spine02, CC_Base_L_Upperarm, CC_Base_L_Thigh]
joints:
  hips: CC_Base_Pelvis
  spine: CC_Base_Waist
  chest: CC_Base_Spine02
  neck: CC_Base_NeckTwist01
  head: CC_Base_Head
  left_clavicle: CC_Base_L_Clavicle
  left_upper_arm: CC_Base_L_Upperarm
  left_forearm: CC_Base_L_Forearm
  left_hand: CC_Base_L_Hand
  right_clavicle: CC_Base_R_Clavicle
  right_upper_arm: CC_Base_R_Upperarm
  right_forearm: CC_Base_R_Forearm
  right_hand: CC_Base_R_Hand
  left_thigh: CC_Base_L_Thigh
  left_shin: CC_Base_L_Calf
  left_foot: CC_Base_L_Foot
  left_toe: CC_Base_L_ToeBase
  right_thigh: CC_Base_R_Thigh
  right_shin: CC_Base_R_Calf
  right_foot: CC_Base_R_Foot
  right_toe: CC_Base_R_ToeBase
