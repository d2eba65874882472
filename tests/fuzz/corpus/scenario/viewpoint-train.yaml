# Best-viewpoint selection (Sec. 5.2), step 2 of 3: the viewpoint model's training poses. Six
# iClone clips the pose model has not seen; `posecast viewpoint train` renders every fifth frame
# from every candidate viewpoint around the person (the sensor below is only the preset):
#   posecast viewpoint train scenarios/examples/viewpoint-train.yaml --model knn.pcm --out view.pvm
name: viewpoint-train
schema_version: 1
seed: 20140601
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
  - {file: mocap/cmu-iclone/002_08.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/005_05.bvh, action: dance}
  - {file: mocap/cmu-iclone/006_06.bvh, action: dribble}
  - {file: mocap/cmu-iclone/007_12.bvh, action: brisk-walk}
  - {file: mocap/cmu-iclone/002_06.bvh, action: bend-lift-arm}
sensors:
  - name: front
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
outputs:
  previews: false
