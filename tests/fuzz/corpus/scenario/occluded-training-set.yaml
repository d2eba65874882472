# An occluded training set with exact ground truth: both shipped bodies perform five actions,
# seen by an SR4000 3 m in front of them, and in every frame an occluder hides a fraction of the
# body drawn uniform in [0, 0.6], mostly the legs: a box or a low wall rising from the floor, a
# chair, table or crate, a doorway, or a second person walking past. Each frame records the
# target beside the measured fraction, an occlusion mask, the amodal body-part labels, and per
# joint whether an occluder hides it.
schema_version: 1
name: occluded-training-set
seed: 1313
frames: 120
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
  - {name: female, file: bodies/quaternius-human-female.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}
  - {file: mocap/cmu-iclone/002_03.bvh, action: run}
  - {file: mocap/cmu-iclone/002_04.bvh, action: jump}
  - {file: mocap/cmu-iclone/002_06.bvh, action: bend-lift-arm}
  - {file: mocap/cmu-iclone/006_10.bvh, action: turn}
sensors:
  - name: front
    preset: sr4000
    follow: true
    pose: {position: [0.0, -3.0, 1.0], look_at: [0.0, 0.0, 0.95]}
noise:
  enabled: true
  motion_blur: true
occlusion:
  target: [0.0, 0.6]
  parts: [legs]
  kinds: [box, wall, doorframe, furniture, person]
outputs:
  previews: true
