# Best-viewpoint selection (Sec. 5.2), step 3 of 3: held-out clips, never trained on by the pose
# model or the viewpoint model. Every policy of the moving-sensor loop runs on every frame at the
# SR4000's 25 fps, starting 3 m in front of the person:
#   posecast viewpoint evaluate scenarios/examples/viewpoint-test.yaml --viewmodel view.pvm --out DIR
name: viewpoint-test
schema_version: 1
seed: 20140601
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_09.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/005_12.bvh, action: dance}
  - {file: mocap/cmu-iclone/006_08.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_14.bvh, action: dribble-shoot}
sensors:
  - name: front
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
outputs:
  previews: false
