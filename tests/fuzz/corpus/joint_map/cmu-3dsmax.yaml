# Joint map: the cgspeed "3dsMax-friendly" BVH conversion of the CMU motion capture database
# (31 joints, 120 fps, Y up, frame 0 an added T-pose). Joints are named after where they sit:
# LeftShoulder is the upper-arm joint, LeftHip the thigh joint, lowerneck the base of the neck.
schema: posecast.joint_map/1
name: cmu-3dsmax
kind: mocap
up_axis: y
detect: [Hips, LeftHip, LeftKnee, LeftAnkle, Chest2, lowerneck, LeftElbow]
joints:
  hips: Hips
  spine: lowerback
  chest: Chest2
  neck: lowerneck
  head: Head
  left_clavicle: LeftCollar
  left_upper_arm: LeftShoulder
  left_forearm: LeftElbow
  left_hand: LeftWrist
  right_clavicle: RightCollar
  right_upper_arm: RightShoulder
  right_forearm: RightElbow
  right_hand: RightWrist
  left_thigh: LeftHip
  left_shin: LeftKnee
  left_foot: LeftAnkle
  left_toe: LeftToe
  right_thigh: RightHip
  right_shin: RightKnee
  right_foot: RightAnkle
  right_toe: RightToe
