# Is System B tamer because it is smooth, or because it is softer? (issue 15)
# The paper's case (every parameter, unstated value and reason of data/cases/paper.yaml) with
# three more systems, each differing from A or B in one property of the backlash function only.
# The numbers below are ours, computed from the published polynomial (data/published/
# adopted_polynomial.csv); tests/unit/test_decomposition.py recomputes each.
extends: paper
description: >-
  Decomposition of the A -> B change: smoothness (C), operating-point stiffness (D) and
  hardening beyond the fit domain (E), each alone
backlash: null            # the systems below give their functions themselves
robustness: null
studies:
  claims: true            # A and B are the paper's; judged as in the paper case
  maps: false             # the maps of the paper case answer the e_a question already
  robustness: false       # its variant jobs are written for two systems
diagnostics: []
systems:
  - name: A
    label: "piecewise-linear dead zone (the paper's System A)"
    backlash: {kind: piecewise_linear, k: 1.0}
  - name: B
    label: "published 7th-order polynomial (the paper's System B)"
    backlash: {kind: polynomial, coefficients: published}
  - name: C
    label: "dead zone with C-infinity corners, epsilon = 0.2"
    reason: >-
      smoothness alone: the corners are rounded over the widest band that leaves the loaded
      operating point D* = b + f_m/k33 = 1.1 on the straight part (epsilon/2 = f_m/k33 = 0.1),
      so the stiffness there stays exactly 1 as in A; its largest distance from A's function,
      0.0689 epsilon = 0.014, lies within the polynomial's (0.093, at |D| = b)
    backlash: {kind: smoothed_dead_zone, epsilon: 0.2}
  - name: D
    label: "dead zone with contact stiffness 0.5372"
    reason: >-
      operating-point stiffness alone: A's shape with the slope the polynomial has at its loaded
      operating point D* = 1.0134 (f_h'(D*) = 0.5372)
    backlash: {kind: piecewise_linear, k: 0.5372}
  - name: E
    label: "the polynomial, continued linearly beyond |D| = 3"
    reason: >-
      far-field hardening alone: B without the steep growth outside its fit domain (the
      recovered fit half-width B = 3, docs/model.md); value 2.0067 and slope 1.3457 at |D| = 3
    backlash: {kind: polynomial, coefficients: published, linear_beyond: 3.0}
decomposition:
  reference: A
  target: B
  factors:
    - {name: smoothness, label: "smoothness (C - A)", from: A, to: C}
    - {name: operating_point_stiffness, label: "stiffness at the operating point (D - A)", from: A, to: D}
    - {name: far_field_hardening, label: "hardening beyond |D| = 3 (B - E)", from: E, to: B}
