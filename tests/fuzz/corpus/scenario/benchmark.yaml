# The benchmark of `posecast evaluate` (the dissertation's Sec. 2.3 experiment, Tables 2.2 /
# 2.3): both shipped Quaternius bodies perform every shipped clip with its action, seen by one
# SR4000 3 m in front of the person (as in scenarios/default.yaml: it follows the person), every
# ToF effect on. The SR4000 runs at 25 fps; the benchmark samples the clips at 6.25 fps, i.e.
# every 4th frame of the 25 fps stream, which keeps about 2,100 frames (the dissertation used
# about 8,200) and a run of a few minutes on two cores. Neighbouring frames at 25 fps differ by
# a few millimetres, so the subsampling drops near-duplicates rather than poses.
schema_version: 1
name: posecast-benchmark
seed: 20160501
fps: 6.25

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

# evaluate renders frames in memory; nothing is written from these switches
outputs:
  previews: false
