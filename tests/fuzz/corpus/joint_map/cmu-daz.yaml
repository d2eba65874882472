# Joint map: the cgspeed "Daz-friendly" BVH conversion of the CMU motion capture database
# (43 joints, root `hip`, 120 fps, Y up, frame 0 an added T-pose). No toe joints.
schema: posecast.joint_map/1
name: cmu-daz
kind: mocap
up_axis: y
detect: [hip, abdomen, chest, lShldr, lForeArm, lThigh, lShin]
joints:
  hips: hip
  spine: abdomen
  chest: chest
  neck: neck
  head: head
  left_clavicle: lCollar
  left_upper_arm: lShldr
  left_forearm: lForeArm
  left_hand: lHand
  right_clavicle: rCollar
  right_upper_arm: rShldr
  right_forearm: rForeArm
  right_hand: rHand
  left_thigh: lThigh
  left_shin: lShin
  left_foot: lFoot
  right_thigh: rThigh
  right_shin: rShin
  right_foot: rFoot
