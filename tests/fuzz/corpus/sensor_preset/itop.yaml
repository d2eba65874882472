# The camera of the ITOP dataset (Haque et al., "Towards Viewpoint Invariant 3D Human Pose
# Estimation", ECCV 2016): 320 x 240 depth images with fx = fy = 285.71, cx = 160, cy = 120,
# the intrinsics distributed with the dataset. The dataset's sensor (an Asus Xtion PRO) is a
# structured-light camera; its noise is approximated here with the ToF model's effects that
# apply (axial noise growing as amplitude falls, dropout, quantisation, outliers), while the
# phase-specific ones (mixed-pixel phasors, wrapping, wiggling) are switched off.
name: itop
width: 320
height: 240
fx: 285.71
fy: 285.71
cx: 160.0
cy: 120.0
frame_rate_hz: 30           # Xtion PRO: 30 fps at this resolution (assumed mode)
min_range_m: 0.8            # Asus Xtion PRO specification: 0.8 - 3.5 m
max_range_m: 3.5
modulation_frequency_hz: 16.0e6   # unused with the phase effects off
depth_step_m: 0.001         # millimetre depth images
noise:
  reference_range_m: 2.0
  reference_reflectivity: 0.99  # assumed
  # sigma grows as 1 / A, i.e. as r^2 at normal incidence, which matches the quadratic growth
  # Khoshelham & Elberink (Sensors 2012) report for structured light (about 4 cm at 5 m,
  # hence about 6 mm at 2 m)
  sigma_ref_m: 0.006
  reflectivity_body: 0.5    # assumed
  reflectivity_occluder: 0.7  # assumed
  vignetting: false
  axial: true
  mixed_pixels: false       # structured light does not sum phasors
  dropout: true
  dropout_amplitude: 0.03   # assumed
  amplitude_sigma: 0.01     # assumed
  phase_wrapping: false
  range_limits: true
  quantisation: true
  wiggling: false
  outliers: true
  outlier_probability: 2.0e-4   # assumed
  subsamples: 1
