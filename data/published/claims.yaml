# The paper's qualitative claims about System A (piecewise-linear backlash) and System B
# (7th-order polynomial backlash), each restated in our words (not the paper's sentences) with the
# section it comes from, and turned into a predicate over the comparative summary table
# (results/<case>/tables/comparison_summary.csv; metric definitions in replicate.results.summary).
#
# Predicate grammar (validated by workflow/schemas/claims.schema.yaml, evaluated by
# replicate.results.claims):
#   a comparison   {left: TERM, op: "<"|"<="|">"|">=", right: TERM, factor: f, offset: c}
#                  holds when  left  op  factor * right + c   (factor 1, offset 0 by default);
#   TERM           {system: A|B|AB, metric: <name>, branch: <branch>}  or  {value: <number>};
#                  a term without `branch` takes each branch listed under the claim's `branches`;
#   {all: [...]} / {any: [...]} combine comparisons.
# `quantifier` says whether the predicate must hold on `any` or on `all` of the listed branches
# (independent, up, down: the three sweeps; continuation: metrics of up and down together;
# orbits: the bifurcation analysis, continued periodic orbits with their Floquet multipliers,
# definitions in replicate.analysis.orbits.metrics). Claims about jumps, coexistence, grazing and
# the Hopf route are judged on `orbits`: located bifurcations do not move with the numerical noise
# of a brute-force sweep; the sweep heuristics stay in the summary table as a cross-check.
# Verdicts: HOLDS, DOES NOT HOLD, or NOT EVALUABLE (a number is missing, too much of a system's
# sweep is unresolved or failed, or the claim has no predicate and says why under `not_evaluable`).
# Every threshold below is OURS, not the paper's: the paper gives none. `tolerance` says how we
# read the paper's adjective; the robustness study shows how far a verdict depends on the
# unstated parameters.
source: >-
  Impact of Gear Backlash Function on the Dynamic Behavior of Helical Gear Transmission Systems
settings:
  max_unclassified_fraction: 0.25
  max_unclassified_reason: >-
    a claim about a sweep of which more than a quarter of the Omega range is unresolved or failed
    would be judged on too little classified motion
claims:
  # ---------------------------------------------------------------- System A
  - id: A_all_regimes
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      As the frequency changes, the piecewise-linear system passes through stable periodic,
      quasi-periodic, high-period and chaotic motion.
    branches: [independent, up, down]
    quantifier: any
    predicate:
      all:
        - {left: {system: A, metric: points_period1}, op: ">=", right: {value: 2}}
        - left: {system: A, metric: points_quasi_periodic}
          op: ">="
          right: {value: 2}
          margin:
            absolute: 2
            reason: >-
              A has 0-3 quasi-periodic points per 2000-point sweep across the realizations of
              the model measured (the 6-state and the mesh path, tolerances halved; docs/claims.md,
              Margins), so a count within 2 of the bound is noise
        - {left: {system: A, metric: points_chaotic}, op: ">=", right: {value: 2}}
        - {left: {system: A, metric: max_period}, op: ">=", right: {value: 3}}
    tolerance: >-
      each regime on at least 2 points of one sweep (one point could be a misclassification);
      "high-period" read as period 3 or more

  - id: A_numerous_jumps
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      The piecewise-linear system reacts sharply to frequency changes, jumping suddenly and often
      from one attractor to another.
    branches: [orbits]
    quantifier: any
    predicate:
      left: {system: A, metric: orbit_stable_folds}
      op: ">="
      right: {value: 6}
    tolerance: >-
      "numerous" read as at least 6 folds with a stable side on the continued periodic branches
      (each is a jump of any sweep that passes it)

  - id: A_grazing_changes
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      Some of the sudden changes of the piecewise-linear system's attractor happen where the
      trajectory just touches the edge of the backlash zone (grazing, boundary crises).
    branches: [orbits]
    quantifier: any
    predicate:
      left: {system: A, metric: orbit_attractor_grazing}
      op: ">="
      right: {value: 1}
    tolerance: >-
      at least one located grazing point (a local extremum of D touching D = +b or D = -b) or
      border collision on a stable periodic branch

  - id: A_period5_window
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: "There is a frequency band in which the piecewise-linear system moves with period 5."
    branches: [independent, up, down]
    quantifier: any
    predicate:
      left: {system: A, metric: period5_points}
      op: ">="
      right: {value: 2}
      margin:
        absolute: 1
        reason: >-
          a sweep's period-5 count moved by 1-2 points between the null variants and
          realizations measured (docs/claims.md, Margins); one point more or less must not
          decide the window
    tolerance: "at least 2 period-5 points in one sweep"

  - id: A_period5_intermittent_chaos
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      Inside that band the period-5 motion gives way to chaos now and then and comes back.
    branches: [independent, up, down]
    quantifier: any
    predicate:
      left: {system: A, metric: period5_intermittent_windows}
      op: ">="
      right: {value: 1}
    tolerance: >-
      read along Omega: a stretch of period-5 (or multiple-of-5) and chaotic points in which a
      chaotic point lies between two period-5 points

  - id: A_wide_chaotic_bands
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      The largest Lyapunov exponent of the piecewise-linear system is positive over wide chaotic
      bands.
    branches: [independent]
    quantifier: any
    predicate:
      all:
        - {left: {system: A, metric: largest_lyapunov_max}, op: ">", right: {value: 0}}
        - {left: {system: A, metric: chaotic_width_max}, op: ">=", right: {system: A, metric: omega_span}, factor: 0.02}
    tolerance: >-
      "wide" read as a chaotic interval of at least 2 % of the Omega range (about 0.06 for a range
      of width 2.9)

  - id: A_poincare_shapes
    section: "Dynamics of System A (Piecewise-Linear Backlash)"
    claim: >-
      Stroboscopic sections of chaotic motion are scattered, fractal-looking clouds; those of
      quasi-periodic motion are closed curves.
    not_evaluable: >-
      a judgement of shapes; the diagnostics figures show the sections for the eye, but the
      summary computes no dimension of them

  # ---------------------------------------------------------------- System B
  - id: B_larger_period1
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "With the polynomial backlash, period-1 motion covers clearly more of the frequency range."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: fraction_period1}
      op: ">="
      right: {system: A, metric: fraction_period1}
      offset: 0.05
    tolerance: '"significantly larger" read as at least 5 % more of the Omega range'

  - id: B_period1_low_high
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "The gain in period-1 motion shows above all at the low and the high end of the range."
    branches: [independent]
    quantifier: all
    predicate:
      all:
        - {left: {system: B, metric: fraction_period1_low}, op: ">=", right: {system: A, metric: fraction_period1_low}}
        - {left: {system: B, metric: fraction_period1_high}, op: ">=", right: {system: A, metric: fraction_period1_high}}
    tolerance: "B at least as much period-1 as A in both the lowest and the highest third of the range"

  - id: B_leaves_period1_later
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "Sweeping upward in frequency, the polynomial system keeps period-1 motion longer."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: first_omega_period1_lost}
      op: ">"
      right: {system: A, metric: first_omega_period1_lost}
    tolerance: >-
      strictly higher first Omega of a run of `min_run_points` non-period-1 points (censored at
      the top of the range if period-1 is never lost)

  - id: B_later_complex_onset
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "Complex (quasi-periodic or chaotic) motion sets in at a higher frequency for the polynomial system."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: first_omega_complex}
      op: ">"
      right: {system: A, metric: first_omega_complex}
    tolerance: "strictly higher first Omega of a run of `min_run_points` quasi-periodic or chaotic points"

  - id: B_narrower_complex_intervals
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "Where the polynomial system is quasi-periodic or chaotic, those frequency intervals are clearly narrower."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: complex_width_mean}
      op: "<="
      right: {system: A, metric: complex_width_mean}
      factor: 0.75
    tolerance: '"notably narrower" read as a mean interval width at most 75 % of A''s'

  - id: B_fewer_narrower_chaos
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "The polynomial system has fewer chaotic intervals, and its widest one is narrower than A's widest."
    branches: [independent]
    quantifier: all
    predicate:
      all:
        - left: {system: B, metric: chaotic_intervals}
          op: "<"
          right: {system: A, metric: chaotic_intervals}
          margin:
            absolute: 2
            reason: >-
              A's count of chaotic intervals moved by 2 between the null variants at 150 points
              (halved tolerances) and B's by 1 (docs/claims.md, Margins)
        - {left: {system: B, metric: chaotic_width_max}, op: "<", right: {system: A, metric: chaotic_width_max}}
    tolerance: "strict inequalities on the count and on the widest interval"

  - id: B_milder_chaos
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "Whatever chaos the polynomial system shows is less violent than the piecewise-linear system's."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: largest_lyapunov_max}
      op: "<"
      right: {system: A, metric: largest_lyapunov_max}
    tolerance: >-
      "less violent" measured by the largest exponent found over the sweep (the paper's remark on
      more structured Poincare sections is left to the diagnostics figures)

  - id: B_fewer_jumps
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "The frequent jumps of the piecewise-linear system are mostly missing in the polynomial system."
    branches: [orbits]
    quantifier: all
    predicate:
      all:
        - {left: {system: A, metric: orbit_stable_folds}, op: ">=", right: {value: 1}}
        - {left: {system: B, metric: orbit_stable_folds}, op: "<=", right: {system: A, metric: orbit_stable_folds}, factor: 0.5}
    tolerance: >-
      "largely absent" read as at most half as many folds with a stable side as A on the
      continued branches (and A must have some)

  - id: B_fewer_grazing_changes
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "The grazing-induced sudden changes of the piecewise-linear system are mostly missing in the polynomial system."
    branches: [orbits]
    quantifier: all
    predicate:
      all:
        - {left: {system: A, metric: orbit_attractor_grazing}, op: ">=", right: {value: 1}}
        - left: {system: B, metric: orbit_attractor_grazing}
          op: "<="
          right: {system: A, metric: orbit_attractor_grazing}
          factor: 0.5
          margin:
            absolute: 2
            reason: >-
              the grazing counts moved by 2-4 between realizations at 2000 points (which
              branches the sweeps seed; docs/claims.md, Margins)
    tolerance: >-
      at most half as many grazing points and border collisions on stable branches (either
      boundary) as A, and A must have some

  - id: B_fewer_coexisting_attractors
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "The polynomial system has fewer coexisting attractors."
    branches: [orbits]
    quantifier: all
    predicate:
      left: {system: B, metric: orbit_fraction_coexistence}
      op: "<"
      right: {system: A, metric: orbit_fraction_coexistence}
      margin:
        absolute: 0.02
        reason: >-
          three grid cells at 150 points (one cell moved the fraction by 0.0067 between null
          variants; docs/claims.md, Margins)
    tolerance: >-
      measured as the fraction of the Omega range with two or more attractors (stable continued
      periodic orbits, plus a chaotic or quasi-periodic attractor where a sweep found one);
      strictly smaller

  - id: B_hopf_route
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: >-
      The polynomial system follows an orderly path: period-1, a Hopf-type onset of quasi-periodic
      motion, a short window of chaos or high-period motion, then period-1 again.
    branches: [orbits]
    quantifier: any
    predicate:
      left: {system: B, metric: orbit_neimark_sacker}
      op: ">="
      right: {value: 1}
    tolerance: >-
      a Hopf-type onset of quasi-periodic motion from a periodic orbit is a Neimark-Sacker
      bifurcation: at least one located on B's continued branches (the sweep heuristic
      `hopf_routes` stays in the summary as a cross-check)

  - id: B_simpler_landscape
    section: "Dynamics of System B (7th-Order Polynomial Backlash)"
    claim: "Overall the polynomial system's dynamics are simpler: its motion changes type less often along the sweep."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: class_changes}
      op: "<"
      right: {system: A, metric: class_changes}
      margin:
        relative: 0.25
        reason: >-
          between realizations at 2000 points (the 6-state and the mesh path, tolerances
          halved) A's class changes moved between 52 and 59 and B's between 47 and 52, so B's
          lead ranged from 1 to 12 changes, up to a fifth of A's count (docs/claims.md, Margins)
    tolerance: "fewer changes of motion class (period-n counted by n) between neighbouring points"

  # ---------------------------------------------------------------- comparison and conclusion
  - id: AB_decisive_difference
    section: "Comparative Summary and Physical Interpretation"
    claim: "The form of the backlash function changes the predicted dynamics decisively, not as a detail."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: AB, metric: class_disagreement_fraction}
      op: ">="
      right: {value: 0.2}
    tolerance: '"decisive" read as different motion classes over at least 20 % of the common Omega range'

  - id: A_more_chaos
    section: "Comparative Summary and Physical Interpretation"
    claim: "The piecewise-linear function overstates the tendency to chaos compared with the polynomial one."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: A, metric: fraction_chaotic}
      op: ">"
      right: {system: B, metric: fraction_chaotic}
      offset: 0.01
    tolerance: "A chaotic over at least 1 % more of the Omega range than B"

  - id: B_physically_consistent
    section: "Comparative Summary and Physical Interpretation"
    claim: "The polynomial model matches the physical behaviour of helical gears better."
    not_evaluable: >-
      needs measurements of a real helical gear pair; a comparison of two models says nothing
      about which one is closer to the machine

  - id: B_more_periodic
    section: "Conclusion"
    claim: "The polynomial model is steadier: more of the frequency range runs periodically."
    branches: [independent]
    quantifier: all
    predicate:
      left: {system: B, metric: fraction_periodic}
      op: ">="
      right: {system: A, metric: fraction_periodic}
      offset: 0.05
    tolerance: "periodic motion of any period over at least 5 % more of the Omega range"
