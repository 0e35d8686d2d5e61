# The full resolution of the two-parameter maps (docs/maps.md), a resolution of its own for a
# cluster: snakemake maps --profile profiles/slurm --configfile workflow/maps_full.yaml
# (merged over workflow/config.yaml: the paper resolution's sweep lengths, these map grids).
resolutions:
  paper:
    maps:
      omega_points: 400
      axes:
        e_a: {start: 0.1, stop: 0.6, step: 0.02, modes: [independent, continuation], orbits: true}
        phi: {start: 0.0, stop: 6.283185307179586, step: 0.39269908169872414}
