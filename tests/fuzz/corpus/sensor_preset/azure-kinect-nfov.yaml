# Microsoft Azure Kinect DK, depth camera in NFOV unbinned mode.
# Source of the numbers: Azure Kinect DK hardware specification (depth camera modes table),
# unless marked "assumed".
name: azure-kinect-nfov
width: 640                  # spec: NFOV unbinned 640 x 576
height: 576
fov_x_deg: 75.0             # spec: 75 x 65 degrees
fov_y_deg: 65.0
frame_rate_hz: 30           # spec: 0, 5, 15 or 30 fps
min_range_m: 0.5            # spec: operating range 0.5 - 3.86 m
max_range_m: 3.86
# The sensor de-aliases with several modulation frequencies, so no wrapping occurs inside the
# operating range. The single-frequency phasor model (mixed pixels, wiggling) uses 16 MHz
# (assumed), whose c / (2 f) = 9.37 m lies beyond any scene.
modulation_frequency_hz: 16.0e6
depth_step_m: 0.001         # the SDK's depth image is uint16 millimetres
noise:
  reference_range_m: 2.0
  reference_reflectivity: 0.99  # assumed
  sigma_ref_m: 0.0015       # assumed typical value; the spec bounds random error at 17 mm
  reflectivity_body: 0.5    # assumed
  reflectivity_occluder: 0.7  # assumed
  vignetting: true
  axial: true
  mixed_pixels: true
  dropout: true
  dropout_amplitude: 0.03   # assumed
  amplitude_sigma: 0.01     # assumed
  phase_wrapping: false     # multi-frequency de-aliasing (see above)
  range_limits: true
  quantisation: true
  wiggling: true
  wiggling_amplitude_m: 0.002   # assumed; the spec bounds systematic error at 11 mm + 0.1 % d
  wiggling_phase_rad: 0.0
  outliers: true
  outlier_probability: 2.0e-4   # assumed
  subsamples: 3
