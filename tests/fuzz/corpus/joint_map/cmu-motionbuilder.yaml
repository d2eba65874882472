# Joint map: the cgspeed "MotionBuilder-friendly" BVH conversion of the CMU motion capture
# database (31 joints, 120 fps, Y up, frame 0 an added T-pose).
# Keys on the left are posecast's canonical joints (bodies/include/posecast/bodies/joint_map.h);
# values are this naming's joint names. Optional canonical joints may be left out.
schema: posecast.joint_map/1
name: cmu-motionbuilder
kind: mocap
up_axis: y
# a file uses this naming when all of these joints are present
detect: [Hips, LHipJoint, LeftUpLeg, LowerBack, Spine1, Neck1, LeftForeArm]
joints:
  hips: Hips
  spine: LowerBack
  chest: Spine1
  neck: Neck
  head: Head
  left_clavicle: LeftShoulder
  left_upper_arm: LeftArm
  left_forearm: LeftForeArm
  left_hand: LeftHand
  right_clavicle: RightShoulder
  right_upper_arm: RightArm
  right_forearm: RightForeArm
  right_hand: RightHand
  left_thigh: LeftUpLeg
  left_shin: LeftLeg
  left_foot: LeftFoot
  left_toe: LeftToeBase
  right_thigh: RightUpLeg
  right_shin: RightLeg
  right_foot: RightFoot
  right_toe: RightToeBase
