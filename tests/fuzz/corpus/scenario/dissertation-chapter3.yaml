# The dissertation's own conditions for the chapter-3 experiment (Sec. 3.4, Table 3.2):
# one body, every frame at the SR4000's 25 fps, 23 iClone clips with 14 actions (as many
# sequences as the dissertation's 28 Stanford ones, less the other namings' duplicates), seen by
# one SR4000 3 m in front of the person that follows it, every ToF effect on. Run it with
#   posecast evaluate scenarios/examples/dissertation-chapter3.yaml --experiment chapter3 --out DIR
# Numbers from it are the ones to set beside the dissertation's table; the default scenario's are
# not (two bodies, 7 actions).
schema_version: 1
name: posecast-dissertation-chapter3
seed: 20160501
# fps: absent, so the SR4000 preset's 25 fps is used

bodies:
  - name: male
    file: bodies/quaternius-human-male.glb

clips:
  - {file: mocap/cmu-iclone/001_01.bvh, action: jump}
  - {file: mocap/cmu-iclone/001_08.bvh, action: climb-sit}
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_03.bvh, action: run}
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
  - {file: mocap/cmu-iclone/002_06.bvh, action: bend-lift-arm}
  - {file: mocap/cmu-iclone/002_07.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/002_08.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/002_09.bvh, action: swordplay}
  - {file: mocap/cmu-iclone/002_10.bvh, action: wash}
  - {file: mocap/cmu-iclone/003_01.bvh, action: walk-uneven}
  - {file: mocap/cmu-iclone/005_03.bvh, action: dance}
  - {file: mocap/cmu-iclone/005_05.bvh, action: dance}
  - {file: mocap/cmu-iclone/005_11.bvh, action: dance}
  - {file: mocap/cmu-iclone/005_12.bvh, action: dance}
  - {file: mocap/cmu-iclone/006_02.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_06.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_08.bvh, action: dribble}
  - {file: mocap/cmu-iclone/006_10.bvh, action: turn}
  - {file: mocap/cmu-iclone/006_14.bvh, action: dribble-shoot}
  - {file: mocap/cmu-iclone/007_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/007_04.bvh, action: slow-walk}
  - {file: mocap/cmu-iclone/007_12.bvh, action: brisk-walk}

sensors:
  - name: front
    preset: sr4000
    follow: true
    pose:
      position: [0.0, -3.0, 1.0]
      look_at: [0.0, 0.0, 0.95]

noise:
  enabled: true
  axial: true
  mixed_pixels: true
  dropouts: true
  phase_wrapping: true
  range_limits: true
  quantisation: true
  wiggling: true
  motion_blur: true
  outliers: true

outputs:
  depth_png: true
  labels_png: true
  joints_csv: true
  camera_json: true
  meta_json: true
  cloud_pcd: false
  itop_h5: true
  previews: true
