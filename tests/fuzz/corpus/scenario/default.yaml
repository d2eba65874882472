# posecast's default scenario: both shipped bodies perform every shipped clip, seen by one
# SR4000 3 m in front of the person at 1 m height that keeps its station as the person moves,
# with every ToF effect on.
# The schema is documented in scenarios/README.md.
schema_version: 1
name: posecast-default
seed: 20160501
# fps: absent, so the SR4000 preset's frame rate is used

bodies:
  - name: male
    file: bodies/quaternius-human-male.glb
  - name: female
    file: bodies/quaternius-human-female.glb

clips:
  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}
  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}
  - {file: mocap/cmu-3dsmax/131_03.bvh, action: hop}
  - {file: mocap/cmu-motionbuilder/01_01.bvh, action: jump}
  - {file: mocap/cmu-iclone/001_08.bvh, action: climb-sit}
  - {file: mocap/cmu-iclone/002_01.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_03.bvh, action: run}
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
  - {file: mocap/cmu-iclone/002_06.bvh, action: bend-lift-arm}
  - {file: mocap/cmu-iclone/006_10.bvh, action: turn}
  - {file: mocap/cmu-iclone/007_01.bvh, action: walk}

sensors:
  - name: front
    preset: sr4000
    # 3 m in front of the person, lens 1.0 m above the floor, aimed at the body centre. The
    # SR4000's 34.6 degree vertical field of view needs 3 m to see a 1.8 m person from head to
    # feet (at 2.5 m it sees 1.56 m). The clips' people face -Y and walk that way, so the
    # sensor follows them: its pose is relative to the ground point under their hips.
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
  cloud_pcd: true
  itop_h5: true
  previews: true
