# The occlusion robustness study (issue 13): which estimators hold up when occluders hide part of
# the body, and does training on occluded frames help? Ten iClone clips of four actions on one
# body, an SR4000 3 m in front that follows the person, every ToF effect on, 10 fps, at most 4 s
# per clip (346 frames; about 3 minutes on 2 cores). Run it with
#   posecast evaluate scenarios/examples/occlusion-study.yaml --experiment occlusion --out DIR
# The study holds out whole clips for test (another clip of each tested action trains), renders
# the training clips once without occluders and once with a target occluded fraction drawn per
# frame in [0, 0.6], and the test clips at 0, 0.1, ..., 0.6 and with the legs, the upper body and
# either arm hidden at 0.3. It takes the occluder kinds, the tolerance and the distance range from
# the occlusion block below; the block's target is what `posecast generate` of this file uses,
# the study sets its own per set.
schema_version: 1
name: occlusion-study
seed: 20260113
fps: 10
frames: 40
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/007_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/007_04.bvh, action: walk}
  - {file: mocap/cmu-iclone/007_12.bvh, action: walk}
  - {file: mocap/cmu-iclone/005_03.bvh, action: dance}
  - {file: mocap/cmu-iclone/005_11.bvh, action: dance}
  - {file: mocap/cmu-iclone/002_07.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/002_08.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/006_02.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_06.bvh, action: dribble}
sensors:
  - name: front
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
occlusion:
  target: [0.0, 0.6]
  kinds: [box, cylinder, wall, doorframe, furniture]
  tolerance: 0.02
outputs:
  previews: false
