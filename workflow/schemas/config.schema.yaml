$schema: "https://json-schema.org/draft/2020-12/schema"
title: workflow settings (workflow/config.yaml)
description: >-
  Every default of the workflow settings is given here and nowhere else (the dataclasses that
  hold them, e.g. SweepResolution and OrbitStudySettings, have none). A resolution in
  workflow/config.yaml sets only what differs from them, or from the resolution it `extends`.
type: object
additionalProperties: false
required: [cases, resolution, resolutions]
properties:
  cases:
    description: names of study cases; each must be a file data/cases/<name>.yaml
    type: array
    minItems: 1
    uniqueItems: true
    maxItems: 50
    items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$", maxLength: 64}
  resolution:
    description: >-
      the resolution to run, one of `resolutions` (formerly `profile`, which clashed with
      Snakemake's own --profile; the old key is still read, with a deprecation message)
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"
    maxLength: 64
  reuse_identical_systems:
    description: >-
      true: a system of a study case whose sweep, continuation and basin jobs would compute
      exactly what those of the same system of an earlier case in `cases` compute (the same
      params and input files, workflow/rules/common.smk) takes that case's outputs instead of
      recomputing them (the decomposition case's A and B are the paper case's); false: every
      case computes its own, e.g. to check that the two agree
    type: boolean
    default: true
  resolutions:
    description: named resolutions (formerly `profiles`); `paper` and `ci` must exist
    type: object
    required: [paper, ci]
    maxProperties: 50
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$", maxLength: 64}
    additionalProperties: {$ref: "#/$defs/resolution"}
$defs:
  resolution:
    type: object
    additionalProperties: false
    required: [description]
    properties:
      extends:
        description: >-
          another resolution this one starts from: its settings apply, then this one's
          (mappings merge key by key, any other value replaces)
        type: string
        maxLength: 64
      description: {type: string}
      sweep: {$ref: "#/$defs/sweep_resolution", default: {}}
      continuation: {$ref: "#/$defs/continuation", default: {}}
      robustness: {$ref: "#/$defs/robustness", default: {}}
      maps: {$ref: "#/$defs/maps", default: {}}
      basins: {$ref: "#/$defs/basins", default: {}}
      diagnostics: {$ref: "#/$defs/diagnostics", default: {}}
  basins:
    description: >-
      The integrator of the basins of attraction (src/replicate/analysis/orbits/basins.py): a cell's
      distance to an attractor is tested at 1e-4, so tight tolerances. The Runge-Kutta pair is
      chosen per field (DOP853 for a polynomial one, whose events are not located: fewer
      evaluations at these tolerances, benchmarks/README.md, bench_basins.py; DOPRI5 otherwise).
    type: object
    additionalProperties: false
    default: {}
    properties:
      rtol: {type: number, minimum: 1.0e-13, maximum: 1.0e-3, default: 1.0e-8, description: relative tolerance of a basin cell's integration}
      atol: {type: number, minimum: 1.0e-15, maximum: 1.0e-3, default: 1.0e-10, description: absolute tolerance of a basin cell's integration}
  diagnostics:
    description: >-
      The integrator of the diagnostics windows (src/replicate/figures/diagnostics.py), which
      continue a sweep point's attractor at the sweep's rtol and atol.
    type: object
    additionalProperties: false
    default: {}
    properties:
      method:
        description: Runge-Kutta pair of the window's integration
        enum: [dopri5, dop853]
        default: dopri5
      state_bound:
        description: a state component beyond this ends the window as failed (divergence guard)
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+12
        default: 1.0e+8
  continuation:
    type: object
    description: >-
      Bifurcation analysis (src/replicate/analysis/orbits/tracing.py, OrbitStudySettings, which has
      no defaults of its own): periodic orbits continued in Omega, seeded from the sweeps
    additionalProperties: false
    default: {}
    properties:
      max_period: {type: integer, minimum: 1, maximum: 64, default: 16, description: longest period traced, in mesh periods}
      max_branches: {type: integer, minimum: 1, maximum: 1000, default: 60, description: branches traced per system}
      ds: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02, description: first arclength step}
      ds_min:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0e-5
        description: >-
          smallest arclength step before a branch ends (corrector_failed); smaller steps let the
          corrector of the period-12 and -16 orbits of the paper case (multipliers of 1e3 and more)
          crawl on at 1e-7 until max_points
      max_omega_step: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.005, description: largest Omega step along a branch}
      max_points: {type: integer, minimum: 10, maximum: 100000, default: 4000, description: points per branch}
      rtol: {type: number, minimum: 1.0e-14, maximum: 1.0e-6, default: 1.0e-10, description: integrator relative tolerance of the shooting}
      atol: {type: number, minimum: 1.0e-16, maximum: 1.0e-6, default: 1.0e-12, description: integrator absolute tolerance of the shooting}
      method:
        enum: [auto, dopri5, dop853]
        default: auto
        description: >-
          Runge-Kutta pair of the shooting and continuation integrations: `auto` is DOP853 for a
          polynomial backlash function (Systems B and E: at the shooting's rtol 1e-10 it takes
          0.6x DOPRI5's time, the same branches) and DOPRI5 for every other kind (on f_PL's kinks
          and the smoothed dead zone's steep corners DOP853 costs 1.1-1.2x; OrbitStudySettings.
          for_field, benchmarks/README.md, bench_shooting_method.py)
      tol: {type: number, minimum: 1.0e-13, maximum: 1.0e-4, default: 1.0e-8, description: Newton convergence tolerance (shooting and continuation corrector)}
      membership_rtol:
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 1.0e-5
        description: >-
          a sweep point lies on a branch within this relative distance (10 times the sweeps' rtol:
          their samples carry integration errors of that order)
      seed_transient: {type: integer, minimum: 0, maximum: 100000, default: 300, description: periods before the first Newton solve at the lowest Omega}
      basin_grid: {type: integer, minimum: 4, maximum: 2000, default: 200, description: cells per side of each basin grid}
      basin_max_periods: {type: integer, minimum: 1, maximum: 100000, default: 300, description: periods a basin cell may take to settle}
      end_outside_fit_domain:
        type: boolean
        default: false
        description: >-
          end a System B branch where its orbit leaves the fit domain of the polynomial (off: the
          sweeps evaluate System B there too, and the analysis follows the same attractors)
      seed_from_sweeps:
        type: boolean
        default: true
        description: >-
          also start branches from the sweeps' periodic attractors not yet traced (off: only the
          low-Omega orbit and its doublings, so the traced set depends on the mesh equation alone)
  robustness:
    description: >-
      How the robustness study of the claims (case key `robustness:`) runs at this resolution. Its
      variants are swept through the same rules as the case, at this resolution's sweep settings
      with these overrides.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: build the robustness study (a case without variants builds none anyway)
        type: boolean
        default: true
      subset:
        description: "`all` listed values, or only the `first` value of each parameter and the first order"
        enum: [all, first]
        default: all
      null_check:
        description: >-
          on the mesh path, null variants (helix angle, mass ratios, e_0) take the reference
          variant's mesh results and compute only the axial coordinates; with this on, the last
          of them is run from scratch instead and rule robustness_null_check verifies that it
          reproduces the reference's mesh results bit for bit and the reuse its every table
        type: boolean
        default: true
      continuation:
        description: >-
          overrides of the resolution's continuation settings for the variants; any key of
          `continuation` (checked against it when the workflow starts)
        type: object
        default: {}
      sweep:
        description: >-
          overrides of the resolution's sweep settings for the variants (a reduced resolution); any
          key of `sweep` (checked against it when the workflow starts)
        type: object
        default: {}
  sweep_resolution:
    description: >-
      Resolution of the frequency sweeps (docs/sweep_schema.md, docs/calibration.md). Lengths are
      in mesh periods T = 2 pi / Omega unless named *_time (non-dimensional time tau).
    type: object
    additionalProperties: false
    default: {}
    properties:
      points:
        description: Omega grid points per system (and per continuation direction)
        type: integer
        minimum: 2
        maximum: 100000
        default: 2000
      chunks:
        description: Snakemake jobs the independent sweep of one system is split into
        type: integer
        minimum: 1
        maximum: 1000
        default: 8
      modes:
        description: initial-condition modes to run
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [independent, continuation]}
        default: [independent, continuation]
      transient_periods:
        description: mesh periods discarded before recording (independent mode)
        type: integer
        minimum: 0
        maximum: 100000
        default: 20
      transient_min_time:
        description: minimum discarded time tau, so the axial modes (decay rate xi11) settle at high Omega
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 2000.0
      continuation_transient_periods:
        description: mesh periods discarded at each continuation step (it starts on the previous attractor)
        type: integer
        minimum: 0
        maximum: 100000
        default: 20
      continuation_transient_min_time:
        description: minimum discarded time tau at each continuation step
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 300.0
      # The adaptive transient (src/replicate/analysis/adaptive_transient.py) ends a mesh-path
      # point's transient once D's section has provably settled: periodic points settle after a
      # median of about 100 of the 2000 time units
      # (benchmarks/results/bench_adaptive_transient.json), and points still unresolved after the
      # full length get more time instead, up to a cap.
      transient:
        description: >-
          how the transient of a mesh-path point is run: adaptive (in windows, ended once D's
          stroboscopic samples have settled, see transient_stop_rtol; a point that has not
          settled runs the full length, and one still unresolved after it up to
          transient_cap_time) or fixed (always the full length: the general path, bitwise the
          results before the adaptive transient). The full path (equations full) is always fixed
        enum: [adaptive, fixed]
        default: adaptive
      transient_window_periods:
        # 8: periods up to 8 can settle in two windows of 8 periods (the longer ones, rare and
        # slow next to the cascade, run the full length), at a window short enough (50 time
        # units at Omega = 1) not to overshoot the median settling time of 100 by much
        description: fewest mesh periods of one window of the adaptive transient (the longest period that can end a transient early)
        type: integer
        minimum: 2
        maximum: 4096
        default: 8
      transient_window_time:
        # 50 time units: half the median settling time; at high Omega (short periods) the window
        # is set by time, so the test's cost per time unit does not grow with Omega
        description: fewest time units tau of one window of the adaptive transient
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 50.0
      transient_stop_rtol:
        # 1e-5: a hundredth of the classifier's period_rtol (1e-3), so a settled section is far
        # inside the tolerance it is classified at, and ten times the integrator's rtol (1e-6), of
        # which order the samples' own errors are (a stricter test would never stop)
        description: >-
          the adaptive transient ends once D's samples repeat with a period n, and no longer drift
          window to window, to this fraction of max |D| (must be below the case's period_rtol)
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e-3
        default: 1.0e-5
      transient_cap_time:
        # 8000 = 4 x transient_min_time: the points still unresolved after the full transient
        # (about 0.5 % of the paper sweeps) are those slowest to settle next to a bifurcation;
        # four times the time costs a few per cent of a sweep and resolves most of them
        description: >-
          adaptive transient: the total time tau a point still unresolved after the full
          transient and record may run before its final record (below the full transient: no
          extension)
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 8000.0
      transient_stop_continuation:
        # false: a continuation point starts on the previous point's attractor and its transient
        # is only continuation_transient_min_time (300) long, so an early stop saves little (A up,
        # 200 points: 1.44 s with it against 1.35-1.40 s without, bench_adaptive_transient.py), while
        # the state it hands on differs from the full transient's at the stop tolerance's level,
        # which moves the next points where the continuation itself has not converged (E near
        # Omega = 1.15, a period-6 orbit whose 6-period residual is 7e-4 of the 1e-3 tolerance after
        # 300 time units: 10 of 60 points flipped between period 6 and 12). Without it a
        # continuation sweep is bitwise the fixed transient's, except the unresolved points it
        # extends (each hands on the state of its full-length record, not of its extension)
        description: >-
          adaptive transient: also end the transients of a continuation sweep's points early (off:
          only the extension of its unresolved points applies to them)
        type: boolean
        default: false
      record_periods:
        description: most mesh periods recorded (Poincare samples, maxima); >= 2 * max_period to detect max_period
        type: integer
        minimum: 2
        maximum: 4096
        default: 128
      record_min_periods:
        description: fewest mesh periods recorded (at low Omega, where record_time is fewer periods)
        type: integer
        minimum: 2
        maximum: 4096
        default: 32
      record_time:
        description: recorded time tau wanted; the record is ceil(record_time / T) periods clipped to [record_min_periods, record_periods]
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+6
        default: 1000.0
      lyapunov_periods:
        description: mesh periods over which the Lyapunov spectrum is averaged (after the transient)
        type: integer
        minimum: 1
        maximum: 100000
        default: 20
      lyapunov_min_time:
        description: minimum averaging time tau for the Lyapunov spectrum
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 1200.0
      lyapunov_periodic_time:
        description: averaging time tau for points whose samples are already periodic (their class does not depend on it)
        type: number
        minimum: 0
        maximum: 1.0e+6
        default: 300.0
      lyapunov_periodic_blocks:
        description: blocks of a periodic point's Lyapunov window (the first is discarded as tangent-frame alignment)
        type: integer
        minimum: 3
        maximum: 1000
        default: 4
      lyapunov_blocks:
        description: blocks of the Lyapunov window (the first is discarded as tangent-frame alignment; the rest give the standard error)
        type: integer
        minimum: 3
        maximum: 1000
        default: 10
      rtol:
        description: relative tolerance of the adaptive integrator
        type: number
        minimum: 1.0e-13
        maximum: 0.001
        default: 1.0e-6
      atol:
        description: absolute tolerance of the adaptive integrator
        type: number
        minimum: 1.0e-15
        maximum: 0.001
        default: 1.0e-8
      state_bound:
        description: a state component beyond this ends the point as failed (divergence guard)
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+12
        default: 1.0e+6
      equations:
        description: >-
          how a point is integrated: mesh (the default: the reduced (D, D') equation with the
          closed-form axial exponents and the axial periodic steady state;
          replicate.analysis.sweep.simulate_point_mesh) or full (the general 6-state path, for a
          model whose mesh equation does not close). They agree within their error bars
          (tests/unit/test_sweep_mesh.py), not bitwise. The mesh path is the default because the
          parameters that do not enter the mesh equation (helix angle, mass ratios, e_0) then
          leave every mesh result bitwise unchanged, so a null variant can only differ through
          the axial X5 (docs/claims.md, Null variants), and because it is 1.7-2.2x faster
          (benchmarks/results/bench_sweep_points.json)
        enum: [full, mesh]
        default: mesh
      method:
        description: >-
          Runge-Kutta pair of the adaptive integrator, Dormand-Prince 5(4) or 8(5,3)
          (benchmarks/README.md compares them)
        enum: [dopri5, dop853]
        default: dopri5
      contact_crossings:
        description: >-
          what a crossing of the contact boundaries D = -/+ b does to the steps of the mesh
          path's integrations: land (the default: every crossing ends a step, as on System A's
          kinks) or mark_where_smooth (where the backlash function's slope is continuous across
          them, System B's polynomial and a table (C1), they are only located on the dense
          output of the steps a run without events takes: 0.79-0.87x the CPU of B's and E's
          sweep points, benchmarks/bench_marked_events.py; A's kinks and the smoothed dead
          zone's corners still land; replicate.analysis.sweep.mesh_event_mode). Both are at the
          integrator's accuracy, but the steps differ, so where a sweep is sensitive to any
          change (next to period doublings, coexisting attractors) points move: at the paper
          resolution 25 of B's 6000 points, where a null change of rtol moves 13, with the
          branches seeded from them and some map verdicts (benchmarks/README.md). The default
          keeps the recorded results.
        enum: [land, mark_where_smooth]
        default: land
  maps:
    description: >-
      Two-parameter maps (docs/maps.md, src/replicate/results/maps/): per case, motion class,
      largest Lyapunov exponent and claim verdicts over Omega x each axis (an unstated parameter).
      Each row (one parameter value) is the case with that value, run at the resolution's sweep
      lengths and tolerances on `omega_points` points. The defaults are the reduced maps that `all`
      builds; workflow/maps_full.yaml sets the full resolution (docs/maps.md).
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: build the maps in `all` (the `maps` target builds them anyway)
        type: boolean
        default: true
      omega_points:
        description: Omega points of every row, on the case's sweep range
        type: integer
        minimum: 2
        maximum: 100000
        default: 100
      max_points_per_job:
        description: most simulated points one row job may hold (Omega points x sweeps x 2 systems)
        type: integer
        minimum: 1
        maximum: 10000000
        default: 20000
      continuation:
        description: >-
          overrides of the resolution's continuation settings for the rows' bifurcation analysis
          (axes with `orbits: true`): branches from the low-Omega orbit and its doublings only,
          periods up to 4, the coarse branch step of the ci resolution; any key of `continuation`
          (checked against it when the workflow starts)
        type: object
        default: {max_period: 4, max_branches: 12, max_omega_step: 0.02, seed_from_sweeps: false}
      axes:
        description: >-
          the mapped parameters: each an unstated parameter of the case (checked against the
          case file when the workflow starts), its values start, start + step, ... up to stop
          (the case's own value added when it is not on the grid; a phase's stop = start + 2 pi
          is the start again, left out)
        type: object
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/map_axis"}
        default:
          e_a: {start: 0.1, stop: 0.6, step: 0.05, modes: [independent], orbits: true}
          phi: {start: 0.0, stop: 6.283185307179586, step: 0.7853981633974483}
  map_axis:
    type: object
    additionalProperties: false
    required: [start, stop, step]
    properties:
      start: {type: number, minimum: -100, maximum: 100}
      stop: {type: number, minimum: -100, maximum: 100}
      step: {type: number, maximum: 100, description: "> 0 (checked when the workflow starts)"}
      modes:
        description: sweep modes of each row (continuation = the up and down sweeps)
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [independent, continuation]}
        default: [independent]
      orbits:
        description: >-
          run the bifurcation analysis on each row (the claims about jumps, grazing,
          coexistence and the Hopf route are judged on it; without it they are NOT EVALUABLE)
        type: boolean
        default: false
