# A robot circling a walking person: an SR4000 on a 3 m orbit around the person (it follows
# the person's hips, at 36 degrees per second), a crate the person walks past, and an occluder
# placed in every frame between sensor and person (a box, a piece of furniture or a second
# person) that hides a quarter of the body. The moving-sensor case of the dissertation's
# Sec. 5.2: which viewpoint of the orbit gives the best estimate?
schema_version: 1
name: orbit-occluded-walk
seed: 5202
bodies:
  - {name: male, file: bodies/quaternius-human-male.glb}
clips:
  - {file: mocap/cmu-3dsmax/131_02.bvh, action: walk}
sensors:
  - name: orbit
    preset: sr4000
    follow: true
    trajectory:
      type: orbit
      centre: [0.0, 0.0, 0.95]
      radius_m: 3.0
      height_m: 1.1
      speed_deg_s: 36
      start_deg: -90
occluders:
  # a crate beside the walking path, 1.5 m along it
  - {type: box, position: [0.45, -1.5, 0.45], size_m: [0.5, 0.5, 0.9], yaw_deg: 20}
occlusion: {target: 0.25, kinds: [box, furniture, person]}
noise:
  enabled: true
outputs:
  previews: true
