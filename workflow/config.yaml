# Workflow settings: which study cases to build and at which resolution.
# Cases are files data/cases/<name>.yaml; resolution profiles are defined below.
cases: [paper]
profile: paper
profiles:
  paper:
    description: "Resolution used for the published figures"
    # sweep lengths were chosen by a convergence check: docs/calibration.md, section 3
    sweep:
      points: 2000
      chunks: 8
      modes: [independent, continuation]
      transient_periods: 20
      transient_min_time: 2000.0
      continuation_transient_periods: 20
      continuation_transient_min_time: 300.0
      record_periods: 128
      record_min_periods: 32
      record_time: 1000.0
      lyapunov_periods: 20
      lyapunov_min_time: 1200.0
      lyapunov_periodic_time: 300.0
      lyapunov_periodic_blocks: 4
      lyapunov_blocks: 10
      rtol: 1.0e-6
      atol: 1.0e-8
      state_bound: 1.0e+6
    # bifurcation analysis (src/replicate/orbits/analysis.py, OrbitStudySettings): defaults
    continuation: {}
    # robustness study of the claims (case key `robustness:`): its variants at a reduced resolution;
    # a coarse grid needs a longer continuation transient (neighbouring attractors lie further apart)
    robustness:
      subset: all
      sweep: {points: 150, chunks: 2, continuation_transient_periods: 200}
      # the variants trace what the mesh equation reaches from the low-Omega orbit through its
      # doublings, not what a noisy sweep landed on: null variants then see the same branches
      continuation: {max_period: 8, seed_from_sweeps: false}
    # two-parameter maps (docs/maps.md): the reduced maps of `all` are the defaults of
    # workflow/schemas/config.schema.yaml ($defs/maps); `--configfile workflow/maps_full.yaml`
    # sets the full resolution
  ci:
    description: "Reduced resolution for continuous integration"
    sweep:
      points: 200
      chunks: 4
      modes: [independent, continuation]
      transient_periods: 20
      transient_min_time: 2000.0
      continuation_transient_periods: 20
      continuation_transient_min_time: 300.0
      record_periods: 128
      record_min_periods: 32
      record_time: 1000.0
      lyapunov_periods: 20
      lyapunov_min_time: 1200.0
      lyapunov_periodic_time: 300.0
      lyapunov_periodic_blocks: 4
      lyapunov_blocks: 10
      rtol: 1.0e-6
      atol: 1.0e-8
      state_bound: 1.0e+6
    # periods up to 4 and a coarser branch step keep the CI run short
    continuation: {max_period: 4, max_branches: 12, max_omega_step: 0.02, basin_grid: 24,
                   basin_max_periods: 150}
    robustness:
      subset: first
      sweep: {points: 50, chunks: 1, continuation_transient_periods: 200}
      continuation: {max_period: 2, max_branches: 6, seed_from_sweeps: false}
    maps:
      omega_points: 30
      continuation: {max_period: 2, max_branches: 6, seed_from_sweeps: false}
      axes:
        e_a: {start: 0.1, stop: 0.6, step: 0.25, modes: [independent], orbits: true}
        phi: {start: 0.0, stop: 6.283185307179586, step: 3.141592653589793}
