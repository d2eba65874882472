# Microsoft Kinect for Xbox One (Kinect v2) depth camera.
# Source of the numbers: the Kinect for Windows v2 sensor specification (512 x 424 depth,
# 70.6 x 60 degrees, 0.5 - 4.5 m, 30 fps) and Sell & O'Connor, "The Xbox One System on a Chip
# and Kinect Sensor", IEEE Micro 2014 (modulation), unless marked "assumed".
name: kinect-v2
width: 512
height: 424
fov_x_deg: 70.6
fov_y_deg: 60.0
frame_rate_hz: 30
min_range_m: 0.5
max_range_m: 4.5
# three modulation frequencies (about 16, 80 and 120 MHz) are combined for de-aliasing; the
# phasor model uses the lowest one, and the combined unambiguous range is 18.75 m
modulation_frequency_hz: 16.0e6
unambiguous_range_m: 18.75
depth_step_m: 0.001         # the depth image is uint16 millimetres
noise:
  reference_range_m: 2.0
  reference_reflectivity: 0.99  # assumed
  sigma_ref_m: 0.002        # assumed, in line with published evaluations (~1.5 - 3 mm at 1 - 3 m)
  reflectivity_body: 0.5    # assumed
  reflectivity_occluder: 0.7  # assumed
  vignetting: true
  axial: true
  mixed_pixels: true
  dropout: true
  dropout_amplitude: 0.03   # assumed
  amplitude_sigma: 0.01     # assumed
  phase_wrapping: false     # de-aliased well beyond max_range_m
  range_limits: true
  quantisation: true
  wiggling: true
  wiggling_amplitude_m: 0.002   # assumed
  wiggling_phase_rad: 0.0
  outliers: true
  outlier_probability: 2.0e-4   # assumed
  subsamples: 3
