# MESA Imaging SR4000 (the 30 MHz, 5 m model), as in the seed dissertation's experiments.
# Source of the numbers: MESA Imaging SR4000 data sheet, unless marked "assumed".
name: sr4000
width: 176                  # data sheet: 176 x 144 pixels
height: 144
fov_x_deg: 43.6             # data sheet: 43.6 x 34.6 degrees field of view
fov_y_deg: 34.6
frame_rate_hz: 25           # frame rate used here; the data sheet allows up to 50 fps
# libMesaSR's SR_SetIntegrationTime: 0.3 ms + n x 0.1 ms for n = 0 .. 255 on the SR4000
integration_time_min_s: 0.0003
integration_time_max_s: 0.0258
integration_time_s: 0.0085  # the setting of the anchor measurement below (Chiabrando et al.)
min_range_m: 0.1            # data sheet: calibrated range 0.1 - 5.0 m
max_range_m: 5.0
modulation_frequency_hz: 30.0e6   # data sheet: 30 MHz modulation, 5 m unambiguous range
# unambiguous_range_m left at 0: c / (2 f) = 4.997 m for 30 MHz
depth_step_m: 0.0003        # assumed: 14-bit distance over the 5 m range (5 m / 2^14)
noise:
  reference_range_m: 2.0    # data sheet: repeatability measured at 2 m, central pixels
  reference_reflectivity: 0.99  # assumed: the data sheet's white (high-reflectivity) target
  # Axial noise: photon shot noise of signal and background (Lange & Seitz 2001, "Solid-state
  # time-of-flight range camera", IEEE J. Quantum Electronics 37(3)): sigma = R / sqrt(8) *
  # sqrt(B) / (2 A), A and B in electrons, both growing with the integration time.
  axial_model: shot
  # The anchor: per-pixel standard deviation at the image centre of a real SR4000 facing a flat
  # white wall at 1.30 m, 4.0 mm at 8.5 ms integration time (Chiabrando, Chiabrando, Piatti and
  # Rinaudo 2009, "Sensors for 3D imaging: metric evaluation and calibration of a CCD/CMOS
  # time-of-flight camera", Sensors 9(12)); the wall taken as the reference reflectivity
  # (assumed). The law then gives 3.7 mm at 9.75 ms, which the same paper measured.
  anchor_sigma_m: 0.0040
  anchor_range_m: 1.30
  anchor_integration_time_s: 0.0085
  # assumed: the active light's offset is 1 / 0.4 of its amplitude (the demodulation contrast of
  # lock-in CCD pixels, Lange 2000, PhD thesis, University of Siegen, is of this order)
  demodulation_contrast: 0.4
  # assumed: indoor light through the 850 nm filter and dark current, 5 % of the anchor's offset
  ambient_electrons_per_s: 1.8e6
  # assumed: a white target facing the camera saturates at about 0.6 m and nearer at 8.5 ms
  full_well_electrons: 1.5e6
  saturation: true
  # (the data sheet's 4 mm repeatability at 2 m, whose integration time it does not state, holds
  # at about 21 ms under this law)
  reflectivity_body: 0.5    # assumed: skin and clothing near 850 nm
  reflectivity_occluder: 0.7  # assumed
  vignetting: true          # cos^4 natural vignetting of a simple lens (radiometry)
  # assumed: the LED illumination falls off away from the axis as cos^4 on top of vignetting,
  # so that the noise at the middle of the left and right edges is 1.5 x the centre's
  illumination_falloff_power: 4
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
  wiggling8_amplitude_m: 0.001  # assumed: the next aliased harmonics (R_amb / 8), smaller
  wiggling8_phase_rad: 0.0
  # assumed: dark surfaces read farther; a black target (reflectivity 0.05) reads about 1.2 cm
  # farther than a white one at the same distance
  intensity_bias: true
  intensity_bias_m: 0.004
  # assumed: the residual per-pixel offset after the camera's own fixed-pattern correction
  fixed_pattern: true
  fixed_pattern_m: 0.001
  fixed_pattern_seed: 4000
  outliers: true
  outlier_probability: 2.0e-4   # assumed: a few isolated pixels per frame
  subsamples: 3
