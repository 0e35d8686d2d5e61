# Pinned claim verdicts of the paper case (tests/test_claims_regression.py), and where they come
# from. Recorded by hand after reading the numbers (results/paper/tables/comparison_summary.md,
# results/paper/claims_report.md) and the figures (comparison_AB, bifurcation_A/B, diagnostics_*)
# of the run below; `checked` says what was looked at for each decided verdict.
# Fixture regenerated (issue 14) from a paper-profile run of the code at `provenance.commit`
# (the sweep code of main 71d17b5): every verdict equal to the earlier run's at `previous_commit`;
# the numbers under `checked` are this run's (comparison_summary, sweep tables); what was read off
# figures (diagnostics, bifurcation panels) was read on the earlier run and not re-read.
provenance:
  profile: paper
  points: 2000                      # Omega points per sweep (independent, up, down; per system)
  commit: 807781d8748f35d66e26695b2cda49a1c6df03ed
  previous_commit: 8bbfa0532631008d1260752b53d033369b891be6
  e_a: 0.28
  fixture: paper_sweep_slim.parquet # replicate.summary.slim_points of results/paper/sweep/sweep_{A,B}.parquet
summary_settings:                   # the case file's `summary:` defaults at the time
  jump_threshold: 0.2
  jump_isolation: 3.0
  min_run_points: 2
  contact_loss_threshold: 0.001
  grazing_window: 0.01
  b: 1.0
verdicts:
  A_all_regimes: HOLDS
  A_numerous_jumps: HOLDS
  A_grazing_changes: NOT EVALUABLE
  A_period5_window: HOLDS
  A_period5_intermittent_chaos: DOES NOT HOLD
  A_wide_chaotic_bands: HOLDS
  A_poincare_shapes: NOT EVALUABLE
  B_larger_period1: HOLDS
  B_period1_low_high: HOLDS
  B_leaves_period1_later: DOES NOT HOLD
  B_later_complex_onset: DOES NOT HOLD
  B_narrower_complex_intervals: HOLDS
  B_fewer_narrower_chaos: HOLDS
  B_milder_chaos: HOLDS
  B_fewer_jumps: HOLDS
  B_fewer_grazing_changes: NOT EVALUABLE
  B_fewer_coexisting_attractors: DOES NOT HOLD
  B_hopf_route: DOES NOT HOLD
  B_simpler_landscape: HOLDS
  AB_decisive_difference: HOLDS
  A_more_chaos: HOLDS
  B_physically_consistent: NOT EVALUABLE
  B_more_periodic: HOLDS
checked:
  A_all_regimes: >-
    period-1 1336, chaotic 360, periods up to 36 in the independent sweep; quasi-periodic only 3
    isolated points (Omega = 0.953, 0.981, 1.014; in the earlier run Omega = 1.017, whose
    diagnostics figure showed 20 tight clusters and spectral lines at multiples of Omega/20: a
    slowly converging period-20 orbit rather than a torus). Holds by the predicate, but on those
    few points.
  A_numerous_jumps: 15 isolated envelope jumps over the up and down sweeps (13 in the earlier run, bifurcation_A, panel b).
  A_period5_window: period 5 on 1.104-1.121 and 1.166-1.181 (24 points), diagnostics at Omega = 1.11.
  A_period5_intermittent_chaos: >-
    the sequence is chaos, period 5, period 10 (doubling bubble, one unresolved point at 1.160),
    period 5, chaos in all three sweeps: no chaotic point inside the window; in the earlier run
    the chaotic points next to it had laminar period-5 fractions of ~3 % of their Poincare
    samples, so no temporal intermittency either.
  A_wide_chaotic_bands: widest chaotic interval 0.277 in Omega (1.295-1.571), exponent up to 0.107.
  B_larger_period1: period-1 over 0.794 of the range against 0.668.
  B_period1_low_high: lowest third 0.794 against 0.655; highest third 1 for both.
  B_leaves_period1_later: >-
    B leaves period-1 at 0.527 (subharmonic period-2/3/6 window 0.53-0.75, visible in
    comparison_AB), A at 0.734. The polynomial's slope at the loaded operating point D* = 1.013
    is 0.54, against 1 for f_PL in contact, so B's torsional resonances sit lower.
  B_later_complex_onset: B's first chaotic run at 0.663 (inside that window), A's at 0.841.
  B_narrower_complex_intervals: mean width 0.0032 against 0.053.
  B_fewer_narrower_chaos: 5 chaotic intervals (widest 0.007) against 8 (widest 0.277).
  B_milder_chaos: largest exponent 0.052 against 0.107.
  B_fewer_jumps: 6 against 15, inside the factor 0.5 (7.5; 6 against 13 in the earlier run).
  B_fewer_coexisting_attractors: >-
    up and down sweeps disagree over 0.229 of the range in B against 0.097 in A: B's upward sweep
    follows a period-3 branch from 1.30 to 1.68 (envelope up to 6.3) while the downward sweep is
    period-2/1 (checked point by point); hardening of the 7th-order term.
  B_hopf_route: >-
    no quasi-periodic point in B; docs/calibration.md shows a Neimark-Sacker bifurcation cannot
    occur in this model (constant divergence of the torsional subsystem).
  B_simpler_landscape: "48 class changes against 52, a narrow margin."
  AB_decisive_difference: classes differ over 0.393 of the common range.
  A_more_chaos: chaotic over 0.180 of the range against 0.0055.
  B_more_periodic: periodic over 0.992 against 0.817.
