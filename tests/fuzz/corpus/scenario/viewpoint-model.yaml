# Best-viewpoint selection (Sec. 5.2), step 1 of 3: the pose model's training frames. Twelve
# iClone clips (none of them in viewpoint-train.yaml or viewpoint-test.yaml) seen by eight
# SR4000s around the person (every 45 degrees, 3 m, 1 m high, following the person), so that
# the k-NN has seen the body from every side. Train it with
#   posecast train scenarios/examples/viewpoint-model.yaml --model VISH:knn --every 4 --out knn.pcm
name: viewpoint-model
schema_version: 1
seed: 20140601
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-iclone/001_01.bvh, action: jump}
  - {file: mocap/cmu-iclone/001_08.bvh, action: climb-sit}
  - {file: mocap/cmu-iclone/002_03.bvh, action: run}
  - {file: mocap/cmu-iclone/002_07.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/002_10.bvh, action: wash}
  - {file: mocap/cmu-iclone/005_03.bvh, action: dance}
  - {file: mocap/cmu-iclone/005_11.bvh, action: dance}
  - {file: mocap/cmu-iclone/006_02.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_10.bvh, action: turn}
  - {file: mocap/cmu-iclone/007_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/007_04.bvh, action: slow-walk}
  - {file: mocap/cmu-iclone/003_01.bvh, action: walk-uneven}
sensors:
  - name: az000
    preset: sr4000
    follow: true
    pose: {position: [0.0000, -3.0000, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az045
    preset: sr4000
    follow: true
    pose: {position: [2.1213, -2.1213, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az090
    preset: sr4000
    follow: true
    pose: {position: [3.0000, 0.0000, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az135
    preset: sr4000
    follow: true
    pose: {position: [2.1213, 2.1213, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az180
    preset: sr4000
    follow: true
    pose: {position: [0.0000, 3.0000, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az225
    preset: sr4000
    follow: true
    pose: {position: [-2.1213, 2.1213, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az270
    preset: sr4000
    follow: true
    pose: {position: [-3.0000, 0.0000, 1.0], look_at: [0.0, 0.0, 0.95]}
  - name: az315
    preset: sr4000
    follow: true
    pose: {position: [-2.1213, -2.1213, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
outputs:
  previews: false
