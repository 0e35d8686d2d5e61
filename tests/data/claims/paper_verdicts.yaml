# Pinned claim verdicts of the paper case (tests/reference/test_claims_regression.py), and where they come
# from. Recorded by hand after reading the numbers (results/paper/tables/comparison_summary.md,
# results/paper/claims_report.md) and the figures (comparison_AB, bifurcation_A/B, diagnostics_*)
# of the run below; `checked` says what was looked at for each decided verdict.
# Fixture regenerated (issue 14) from a paper-profile run of the code at `provenance.commit`
# (the sweep code of main 71d17b5): every verdict equal to the earlier run's at `previous_commit`;
# the numbers under `checked` are this run's (comparison_summary, sweep tables); what was read off
# figures (diagnostics, bifurcation panels) was read on the earlier run and not re-read.
# Re-pinned for issue 9 (the jump, grazing, coexistence and Hopf claims judged on the continued
# orbits): the sweep tables are bitwise the fixture's (checked), the bifurcation analysis tables
# (paper_bifurcation_points_*, paper_membership_*, paper_branches_slim_*) come from the code at
# `provenance.orbits_commit`; three verdicts changed (A_grazing_changes, B_fewer_jumps,
# B_fewer_grazing_changes), checked on tables/bifurcation_points_*.csv and continuation_*.png.
# Orbit tables regenerated (issue 9, second round) from a paper-profile run of the continuation
# at `provenance.orbits_commit` (membership by the sweep point's own orbit, slow transients,
# ds_min and stalled branches, refused jumps onto the parent branch, vertex crossings, orbit
# properties cached by the orbit instead of id(point)); the sweep tables of that run are value for
# value the fixture's (checked); the branches keep `origin` and `branch_message` (a branch end
# explains a sweep jump only where it is a doubling). Every verdict is unchanged; the orbit
# numbers moved (stable folds A 29 -> 31, B 33; attractor grazing A 29 -> 19, B 31 -> 13, the
# earlier counts partly other orbits' crossings from the id-keyed cache; sweep jumps between
# periodic attractors A 49 -> 28, B 31 -> 7, all explained).
provenance:
  orbits_commit: 4db7545
  resolution: paper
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
  A_grazing_changes: HOLDS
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
  B_fewer_jumps: DOES NOT HOLD
  B_fewer_grazing_changes: DOES NOT HOLD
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
  A_numerous_jumps: >-
    judged on the continuation (issue 9): 29 folds with one stable side on A's 31 branches
    (tables/bifurcation_points_A.csv), e.g. the hysteresis loop of the period-1 resonance between
    the folds at 0.4583 and 0.6028 (figures/continuation_A.png); the sweep heuristic counts 15
    envelope jumps.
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
  B_fewer_jumps: >-
    judged on the continuation: 33 folds with one stable side in B against 29 in A (the limit is
    14.5); B's 16 hysteresis loops against A's 12, many in the period-3/6 isolas at 0.51-0.80
    and 1.05-1.68 (figures/continuation_B.png). The sweep heuristic (6 against 15 envelope jumps)
    misses them because the sweeps stay on other attractors there.
  B_fewer_coexisting_attractors: >-
    judged on the continuation: two or more attractors over 0.272 of the range in B against 0.118
    in A (21 intervals against 15); B's period-3 isola (1.05-1.68) coexists with its period-1/2
    orbits, as the sweeps showed (up and down sweeps disagree over 0.229 against 0.097).
  B_hopf_route: >-
    no Neimark-Sacker point on B's 36 branches: the largest complex-pair modulus is 0.90068, equal
    to its bound exp(-xi33 n T) (continuation/validation_B.json); no quasi-periodic point in B.
  A_grazing_changes: >-
    29 grazing points on stable branches of A (26 at D = +b, 3 at D = -b), e.g. the period-1
    orbit starting to lose contact at 0.4725, 0.5267, 0.5753; none is a border collision (no
    stability change at a grazing point).
  B_fewer_grazing_changes: >-
    31 grazing points on stable branches of B (21 at +b, 10 at -b) against 29 in A: not fewer.
  B_simpler_landscape: "48 class changes against 52, a narrow margin."
  AB_decisive_difference: classes differ over 0.393 of the common range.
  A_more_chaos: chaotic over 0.180 of the range against 0.0055.
  B_more_periodic: periodic over 0.992 against 0.817.
