# Claim verdicts of the paper case at the `ci` resolution, pinned (replicate.results.pinned).
# Checked by .ci/run after its workflow stage: `python -m replicate.results.pinned` fails, naming each
# claim whose verdict differs from this file. Not edited by hand; after an intended change re-pin:
#   snakemake -c2 all --config resolution=ci
#   python -m replicate.results.pinned --repin --reason "why the verdicts changed"
# `made_at` is the commit the pinned run was made from (`uncommitted` lists files that differed
# from it); `history` keeps every re-pin with its reason and the claims it changed.
resolution: ci
points: 200
report: results/paper/claims_report.json
made_at:
  commit: ed9e4215a8b5f5813787793aa8b35b3ccd7d9037
  uncommitted: []
verdicts:
  A_all_regimes: UNDECIDED
  A_numerous_jumps: HOLDS
  A_grazing_changes: HOLDS
  A_period5_window: UNDECIDED
  A_period5_intermittent_chaos: DOES NOT HOLD
  A_wide_chaotic_bands: HOLDS
  A_poincare_shapes: NOT EVALUABLE
  B_larger_period1: HOLDS
  B_period1_low_high: HOLDS
  B_leaves_period1_later: DOES NOT HOLD
  B_later_complex_onset: HOLDS
  B_narrower_complex_intervals: HOLDS
  B_fewer_narrower_chaos: UNDECIDED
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
history:
- date: 2026-12-15 02:32 UTC
  commit: 19602501bcffd566b6920b699c9ab72297216a94
  reason: 'first pin: ci-profile run (200 points per sweep) of branch issue-14, workflow code as of main
    71d17b5'
  changed:
  - first pin, 23 claims
- date: 2026-12-15 04:05 UTC
  commit: db4f083d6fcd8af75028dd38b609fbb12bd55941
  reason: 'Issue 9: the jump, grazing, coexistence and Hopf claims are judged on the continued periodic
    orbits (summary branch orbits). A_grazing_changes becomes evaluable and HOLDS (attractor grazing located
    on A''s stable branches); B_fewer_grazing_changes becomes evaluable and DOES NOT HOLD (as many grazing
    points on stable orbits in B as in A, 8 and 8 at ci resolution); B_fewer_jumps DOES NOT HOLD (B has
    more stable folds than A, 16 against 9 at ci resolution)'
  changed:
  - 'A_grazing_changes: pinned NOT EVALUABLE, now HOLDS'
  - 'B_fewer_jumps: pinned HOLDS, now DOES NOT HOLD'
  - 'B_fewer_grazing_changes: pinned NOT EVALUABLE, now DOES NOT HOLD'
- date: 2026-12-15 09:56 UTC
  commit: 9150c19a5b39b0c972472e17cf76706b5247eb0d
  reason: 'margins (issue 9): at 200 points A has 0-2 quasi-periodic points per sweep and 1-3 period-5
    points, within the margins measured on the null variants and realizations (docs/claims.md, Margins),
    so A_all_regimes and A_period5_window are UNDECIDED; checked on results/paper/claims_report.md of
    this ci run'
  changed:
  - 'A_all_regimes: pinned HOLDS, now UNDECIDED'
  - 'A_period5_window: pinned HOLDS, now UNDECIDED'
- date: 2026-12-15 10:01 UTC
  commit: d627bd900871c5ed846433da7935d3ff5ba98009
  reason: 'margins (issue 9): B_simpler_landscape''s comparison (15 against 19 class changes at 200 points)
    lies within the class-change margin, a quarter of the larger count, set from the spread of B''s lead
    between realizations at 2000 points (docs/claims.md, Margins); claims reports re-evaluated on this
    ci run''s summaries'
  changed:
  - 'B_simpler_landscape: pinned HOLDS, now UNDECIDED'
- date: 2026-12-24 13:10 UTC
  commit: ed9e4215a8b5f5813787793aa8b35b3ccd7d9037
  reason: 'adaptive transient (issue 24 lever 1): B''s independent point 44 (Omega 0.7412), unresolved
    after the fixed 2000-unit transient, is extended up to transient_cap_time and then reads chaotic (LLE
    0.0101): B has 2 chaotic intervals at ci resolution instead of 1, against A''s 4 with the null variants''
    margin of 2, so B_fewer_narrower_chaos is within the noise: UNDECIDED'
  changed:
  - 'B_fewer_narrower_chaos: pinned HOLDS, now UNDECIDED'
