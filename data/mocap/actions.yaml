# Action labels of the shipped clips (the estimators of chapter 3 classify actions).
# Keys are clip paths relative to this folder; values are action labels. A clip of one capture
# under several namings carries the same label. Descriptions are the CMU database's.
schema: posecast.actions/1
clips:
  cmu-motionbuilder/01_01.bvh: jump   # playground, forward jumps, turn around
  cmu-daz/01_01.bvh: jump             # the same capture, Daz naming
  cmu-3dsmax/131_01.bvh: walk         # start, walk, stop
  cmu-3dsmax/131_02.bvh: walk         # start, walk, stop
  cmu-3dsmax/131_03.bvh: hop          # start, hop, stop
  cmu-iclone/001_08.bvh: climb-sit    # climb, sit, dangle legs, lower self to ground
  cmu-iclone/002_01.bvh: walk
  cmu-iclone/002_03.bvh: run          # run/jog
  cmu-iclone/002_04.bvh: jump         # jump, balance
  cmu-iclone/002_06.bvh: bend-lift-arm  # bend over, scoop up, rise, lift arm
  cmu-iclone/006_10.bvh: turn         # dribble, 90-degree left turns
  cmu-iclone/007_01.bvh: walk
