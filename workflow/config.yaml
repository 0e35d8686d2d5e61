# Workflow settings: which study cases to build and at which resolution.
# Cases are files data/cases/<name>.yaml. A resolution sets what differs from the defaults of
# workflow/schemas/config.schema.yaml (the one place every default is given), or from the
# resolution it `extends`; choose one with `--config resolution=ci`.
cases: [paper, decomposition]
resolution: paper
resolutions:
  paper:
    description: "Resolution used for the published figures"
    # the sweep lengths and tolerances are the schema's defaults, chosen by a convergence check
    # (docs/calibration.md, section 3)
    sweep: {}
    # bifurcation analysis (src/replicate/analysis/orbits/tracing.py): the defaults of
    # workflow/schemas/config.schema.yaml ($defs/continuation)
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
    extends: paper
    description: "Reduced resolution for continuous integration"
    # two chunks: one per core (more only add jobs, each ~1.3 CPU s of start-up; the result is
    # the same for any chunking, docs/sweep_schema.md)
    sweep: {points: 200, chunks: 2}
    # periods up to 4 and a coarser branch step keep the CI run short
    continuation: {max_period: 4, max_branches: 12, max_omega_step: 0.02, basin_grid: 24,
                   basin_max_periods: 150}
    robustness:
      subset: first
      sweep: {points: 50, chunks: 1}
      continuation: {max_period: 2, max_branches: 6}
    maps:
      omega_points: 30
      continuation: {max_period: 2, max_branches: 6, seed_from_sweeps: false}
      axes:
        e_a: {start: 0.1, stop: 0.6, step: 0.25, modes: [independent], orbits: true}
        phi: {start: 0.0, stop: 6.283185307179586, step: 3.141592653589793}
