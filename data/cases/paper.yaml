# The paper's study case. Published parameters are read from data/published/parameters.yaml;
# `published_overrides` may replace any of them for a variant case. Every parameter the paper
# does not state is listed under `unstated` with the value we chose and a one-line reason.
description: "The paper's helical gear pair: System A (piecewise-linear backlash) vs System B (7th-order polynomial)"
published_overrides: {}
unstated:
  beta_deg:
    value: 15.0
    reason: "Helix angle not given; 15 deg is a common helical-gear design value (usual range 8-30 deg)"
  mu_p:
    value: 0.25
    reason: "m_e/m_p not given; 0.25 is the value for two equal solid-disc gears (I = m r^2/2, ratio 1)"
  mu_g:
    value: 0.25
    reason: "m_e/m_g not given; same equal-disc argument as mu_p"
  e_0:
    value: 0.0
    reason: "Mean transmission error not given; it only shifts the mean of the torsional coordinate"
  e_a:
    value: 0.28
    reason: "Transmission-error amplitude not given; calibrated, see docs/calibration.md (System A then shows the period-5 window)"
  f_a:
    value: 0.0
    reason: "Torque fluctuation F_a not given; the paper excites through stiffness and transmission error"
  omega_a_ratio:
    value: 1.0
    reason: "Frequency of the torque fluctuation relative to the mesh frequency; irrelevant while f_a = 0"
  phi:
    value: 0.0
    reason: "Stiffness phase not given; zero puts stiffness and transmission-error maxima together"
  f_z:
    value: 0.0
    reason: "Axial pre-load; the paper says it is often set to zero for basic analysis"
backlash:
  system_b:
    coefficients: published
    order: 7
fit:
  half_widths: {start: 1.5, stop: 4.0, step: 0.05}
  spacings: [0.001, 0.002, 0.005, 0.01, 0.02, 0.025, 0.05, 0.1, 0.2, 0.25, 0.5]
  methods: [discrete, continuous]
# Extra frequencies for the diagnostics figures of both systems (besides one point per motion
# class, picked from the sweep automatically).
diagnostics: [1.11]     # inside System A's period-5 window (docs/calibration.md)
# Robustness of the claim verdicts to what the paper leaves unstated: each value is one variant
# (one setting changed, the rest as above), swept at the robustness settings of the workflow's resolution.
robustness:
  design: one_at_a_time
  parameters:
    e_a: [0.14, 0.56]     # transmission-error amplitude: half and twice the case's value
    f_a: [0.05]           # a torque fluctuation of half the mean force
    phi: [1.5708]         # stiffness phase pi/2 instead of 0
    beta_deg: [25.0]      # a larger helix angle (stronger axial coupling)
  orders: [3, 5, 7, 9]    # System B with this workflow's fitted polynomial (the case uses the printed 7th-order one)
