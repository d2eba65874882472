# MESA Imaging SR4000 (the 30 MHz, 5 m model), as in the seed dissertation's experiments.
# Source of the numbers: MESA Imaging SR4000 data sheet, unless marked "assumed".
name: sr4000
width: 176                  # data sheet: 176 x 144 pixels
height: 144
fov_x_deg: 43.6             # data sheet: 43.6 x 34.6 degrees field of view
fov_y_deg: 34.6
frame_rate_hz: 25           # frame rate used here; the data sheet allows up to 50 fps
min_range_m: 0.1            # data sheet: calibrated range 0.1 - 5.0 m
max_range_m: 5.0
modulation_frequency_hz: 30.0e6   # data sheet: 30 MHz modulation, 5 m unambiguous range
# unambiguous_range_m left at 0: c / (2 f) = 4.997 m for 30 MHz
depth_step_m: 0.0003        # assumed: 14-bit distance over the 5 m range (5 m / 2^14)
noise:
  reference_range_m: 2.0    # data sheet: repeatability measured at 2 m, central pixels
  reference_reflectivity: 0.99  # assumed: the data sheet's white (high-reflectivity) target
  sigma_ref_m: 0.004        # data sheet: 4 mm repeatability (1 sigma), typical
  reflectivity_body: 0.5    # assumed: skin and clothing near 850 nm
  reflectivity_occluder: 0.7  # assumed
  vignetting: true          # cos^4 natural vignetting of a simple lens (radiometry)
  axial: true
  mixed_pixels: true        # phasor sum of sub-pixel returns
  dropout: true
  dropout_amplitude: 0.03   # assumed: ~3 % of the reference return
  amplitude_sigma: 0.01     # assumed
  phase_wrapping: true      # single-frequency sensor: ranges beyond 5 m alias
  range_limits: true
  quantisation: true
  wiggling: true            # period R_amb / 4 from the odd harmonics of 4-tap demodulation
  wiggling_amplitude_m: 0.003   # assumed: keeps the systematic error inside the data
                                # sheet's +/-10 mm absolute accuracy
  wiggling_phase_rad: 0.0
  outliers: true
  outlier_probability: 2.0e-4   # assumed: a few isolated pixels per frame
  subsamples: 3
