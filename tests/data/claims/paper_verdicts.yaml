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
# Re-pinned (issue 9, third round) from a paper-resolution run of aca09a0 (sweeps on the mesh
# equation, now the default; class and period from D alone; continuation as before): the sweep
# and orbit tables of that run replace the fixture's. Verdicts judged with the margins of
# data/published/claims.yaml: A_all_regimes and B_simpler_landscape become UNDECIDED (their
# comparisons lie within the noise measured between this run, the 6-state run at 807781d/4db7545
# and a run with every tolerance halved; docs/claims.md, Margins); every other verdict is
# unchanged, and equal in all three runs. The numbers under `checked` were re-read on this run's
# summary where they changed.
# Membership regenerated (issue 15's validation gap) from a paper-resolution run of the
# continuation at `provenance.membership_commit` on sweeps value for value the fixture's (checked):
# the branches and bifurcation points are the fixture's exactly (checked), the membership gains the
# sweep integrator's spread and places a point next to a fold on the nearer sheet; A's sweep jumps
# 19 -> 18 and its ridden folds 12 -> 13 (all explained, all left at the fold); every verdict is
# unchanged.
# Re-pinned (an orbit traced once) from one paper-resolution run on this project's 2-core machine:
# the sweeps of 38d2a5c (the sweep code of main; classes, periods, min_d equal to the earlier
# fixture's at all 12000 points, exponents at all but 3, X5 envelopes within 1.5e-7 relative at
# periodic points), the bifurcation analysis and everything downstream of `provenance.orbits_commit`:
# a branch ends where it runs onto an orbit traced already (B's branches 17 and 29 had retraced
# 11/12 and 25, A's 12 and B's 27 came back along their own orbit shifted by 6 periods), no sweep
# jump across such a join or from a point misread next to a doubling to the child born there. Of
# the 353 summary numbers 13 moved, all orbit counts (A's stable folds 29 -> 28, doublings
# 56 -> 53, grazing 64 -> 62; B's doublings 72 -> 68, grazing 49 -> 44, attractor grazing
# 15 -> 12, coexistence share 0.305 -> 0.270 in 20 intervals, sweep jumps 6 -> 4, all explained),
# and the complex-pair maxima by 1e-10 (another machine than the earlier fixture's). Every verdict
# is unchanged; the `checked` notes below are this run's numbers where they moved.
# Orbit tables regenerated (issue 26) from a paper-resolution run of the continuation at
# `provenance.orbits_commit` on the sweeps of main e9f6f3e (classes, periods and min_d of all
# 12000 points equal to this fixture's, checked): a doubled branch ends only at its vertex, at the
# shorter orbit's doubling located on that orbit (no longer where its distance to the shorter orbit
# dipped below 5 % of its largest), so branches run on where they had stopped early (A's period-16
# branch from 1.572673 is now a closed curve of 1741 points, before cut at 1.3179; B 35 -> 29
# branches, no branch re-seeded where another had stopped); the membership is unchanged for the
# points it places. Orbit numbers moved: stable folds A 28 -> 37, B 33 -> 35; doublings A 53 -> 69,
# B 68 -> 72; hysteresis loops A 11 -> 17, B 16 -> 17; attractor grazing B 12 -> 13; coexistence
# share A 0.114 -> 0.117, B 0.270 -> 0.272; sweep jumps (now between consecutive resolved points,
# across unresolved ones) A 44 (all explained, 33 bridged), B 20 (19 explained, 18 bridged; the
# one unexplained is named in docs/bifurcations.md). Every verdict is unchanged.
# Re-pinned (issue 26, a branch that laps its curve) from one paper-resolution `all` of this
# project's code on its 2-core machine, both cases from an empty results/, the continuation jobs
# and everything downstream rerun at `provenance.orbits_commit`. The sweeps are those of the
# current sweep code (the adaptive transient continued past the fixed length for an unresolved
# point): bitwise equal to the last stop's paper run of the same sweep code; against the
# earlier fixture 37 of the
# 12000 points changed class or period (36 unresolved -> resolved, A 1.594247 independent period
# 2 -> 6) and min_d moved at 3517. The orbit tables: A's period-16 branch 11 had gone round its
# closed curve three times (1741 points; every fold, doubling and grazing on it listed three
# times) and now ends after one lap (607 points, "returned to its own point 1"); the period-10
# branch 21, which the earlier fixture ended on a failed corrector at 1.0862, runs on in the
# current code into a closed curve that misses its first point (it had gone round it 6-7 times up
# to 4000 points in the last stop's run) and ends after one lap (562 points); the corrector and
# stall ends name the first grazing beyond them. Orbit numbers moved: stable folds A 37 -> 34,
# B 35 -> 36; hysteresis loops A 17 -> 15; doublings A 69 -> 65, B 72 -> 76; coexistence share
# A 0.117, B 0.273; sweep jumps A 49 (all explained, 33 bridged), B 20 (19 explained, 15
# bridged). Every verdict is unchanged; the `checked` notes below are this run's numbers where
# they moved.
provenance:
  orbits_commit: 14b71bc            # continuation and everything downstream
  membership_commit: 14b71bc
  sweep_commit: 56c635e             # the sweep code of main at the re-pin (unchanged since session 4)
  resolution: paper
  points: 2000                      # Omega points per sweep (independent, up, down; per system)
  commit: 14b71bc
  previous_commit: 807781d8748f35d66e26695b2cda49a1c6df03ed
  e_a: 0.28
  fixture: paper_sweep_slim.parquet # replicate.results.summary.slim_points of results/paper/sweep/sweep_{A,B}.parquet
summary_settings:                   # the case file's `summary:` defaults at the time
  jump_threshold: 0.2
  jump_isolation: 3.0
  min_run_points: 2
  contact_loss_threshold: 0.001
  grazing_window: 0.01
  b: 1.0
  fit_domain_systems: [B]             # added when the setting was introduced: the run's case had B alone
verdicts:
  A_all_regimes: UNDECIDED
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
  B_simpler_landscape: UNDECIDED
  AB_decisive_difference: HOLDS
  A_more_chaos: HOLDS
  B_physically_consistent: NOT EVALUABLE
  B_more_periodic: HOLDS
checked:
  A_all_regimes: >-
    period-1, chaotic (362 points) and periods up to 32 in every sweep, but quasi-periodic
    motion only on 0-4 isolated points per sweep (1 independent, 2 up, 4 down here; 3, 2, 1 in
    the 6-state run, 0, 1, 3 with the tolerances halved; in an earlier run the one examined,
    Omega = 1.017, was a slowly converging period-20 orbit rather than a torus): within the
    margin of 2, UNDECIDED.
  A_numerous_jumps: >-
    judged on the continuation (issue 9): 34 folds with one stable side on A's 29 branches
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
  B_larger_period1: period-1 over 0.795 of the range against 0.668.
  B_period1_low_high: lowest third 0.797 against 0.655; highest third 1 for both.
  B_leaves_period1_later: >-
    B leaves period-1 at 0.527 (subharmonic period-2/3/6 window 0.53-0.75, visible in
    comparison_AB), A at 0.734. The polynomial's slope at the loaded operating point D* = 1.013
    is 0.54, against 1 for f_PL in contact, so B's torsional resonances sit lower.
  B_later_complex_onset: B's first chaotic run at 0.663 (inside that window), A's at 0.841.
  B_narrower_complex_intervals: mean width 0.0035 against 0.048.
  B_fewer_narrower_chaos: >-
    5 chaotic intervals (widest 0.007) against 10 (widest 0.277); 8 and 9 in the other two runs,
    beyond the margin of 2 in all three.
  B_milder_chaos: largest exponent 0.052 against 0.107.
  B_fewer_jumps: >-
    judged on the continuation: 36 folds with one stable side in B against 34 in A (the limit is
    17); B's 17 hysteresis loops against A's 15, many in the period-3/6 isolas at 0.51-0.80
    and 1.05-1.68 (figures/continuation_B.png). The sweep heuristic (6 against 15 envelope jumps)
    misses them because the sweeps stay on other attractors there.
  B_fewer_coexisting_attractors: >-
    judged on the continuation: two or more attractors over 0.273 of the range in B against 0.117
    in A (20 intervals against 14); B's period-3 isola (1.05-1.68) coexists with its period-1/2
    orbits, as the sweeps showed (up and down sweeps disagree over 0.229 against 0.097).
  B_hopf_route: >-
    no Neimark-Sacker point on B's 35 branches: the largest complex-pair modulus is 0.90068, equal
    to its bound exp(-xi33 n T) (continuation/validation_B.json); no quasi-periodic point in B.
  A_grazing_changes: >-
    15 grazing points on stable branches of A (14 at D = +b, 1 at D = -b), e.g. the period-1
    orbit starting to lose contact at 0.4725, 0.5267, 0.5754; none is a border collision (no
    stability change at a grazing point).
  B_fewer_grazing_changes: >-
    13 grazing points on stable branches of B against 15 in A: not fewer
    (13 against 19 in the 6-state run, 17 against 17 with the tolerances halved).
  B_simpler_landscape: >-
    42 class changes against 53 here, 48 against 52 in the 6-state run, 52 against 53 with the
    tolerances halved: B's lead (1-12) is within the noise between runs, UNDECIDED.
  AB_decisive_difference: classes differ over 0.393 of the common range.
  A_more_chaos: chaotic over 0.181 of the range against 0.0055.
  B_more_periodic: periodic over 0.994 against 0.818.
