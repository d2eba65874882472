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
  # iClone: 23 clips. Overlapping poses on purpose (walk, slow, brisk and uneven walks, the
  # dribbles) beside distinct ones (swordplay, washing, dance, climbing), as chapter 3 needs.
  cmu-iclone/001_01.bvh: jump         # playground, forward jumps, turn around
  cmu-iclone/001_08.bvh: climb-sit    # climb, sit, dangle legs, lower self to ground
  cmu-iclone/002_01.bvh: walk
  cmu-iclone/002_03.bvh: run          # run/jog
  cmu-iclone/002_04.bvh: jump         # jump, balance
  cmu-iclone/002_06.bvh: bend-lift-arm  # bend over, scoop up, rise, lift arm
  cmu-iclone/002_07.bvh: swordplay
  cmu-iclone/002_08.bvh: swordplay
  cmu-iclone/002_09.bvh: swordplay
  cmu-iclone/002_10.bvh: wash         # wash self
  cmu-iclone/003_01.bvh: walk-uneven  # walk on uneven terrain
  cmu-iclone/005_03.bvh: dance        # sideways arabesque, turn step, folding arms
  cmu-iclone/005_05.bvh: dance        # raised leg above hip height, jete en tournant
  cmu-iclone/005_11.bvh: dance        # sideways steps, pirouette
  cmu-iclone/005_12.bvh: dance        # arms held high, upper body rotation
  cmu-iclone/006_02.bvh: dribble      # basketball, forward dribble
  cmu-iclone/006_06.bvh: dribble      # backward dribble
  cmu-iclone/006_08.bvh: dribble      # sideways dribble
  cmu-iclone/006_10.bvh: turn         # dribble, 90-degree left turns
  cmu-iclone/006_14.bvh: dribble-shoot  # crossover dribble, shoot
  cmu-iclone/007_01.bvh: walk
  cmu-iclone/007_04.bvh: slow-walk
  cmu-iclone/007_12.bvh: brisk-walk
