# Snakemake (>= 9) profile for running this workflow on a SLURM cluster with
# snakemake-executor-plugin-slurm (pinned in requirements.txt). Use from the repository root:
#   snakemake --profile profiles/slurm --config resolution=paper
#   snakemake maps --profile profiles/slurm --configfile workflow/maps_full.yaml   (full maps)
# Site-specific settings go on the command line (or in a copy of this file), e.g.
#   --default-resources slurm_account=<account> slurm_partition=<partition>
# and, on clusters without an accounting database (sacct unusable), --slurm-status-command squeue
# (needs MinJobAge well above 120 s in slurm.conf).
executor: slurm
# At most this many SLURM jobs queued or running at once.
jobs: 50
# Outputs written on a compute node can take a while to appear on the submit host's shared
# file system; only a missing file makes Snakemake wait, so this costs nothing when all is well.
latency-wait: 60
# An interrupted run leaves incomplete outputs; rebuild them instead of stopping.
rerun-incomplete: true
# Resubmit a failed job once (e.g. a node lost mid-job, or a job killed at its time limit: the
# heavy rules' runtime grows with the attempt); a real error fails twice and stops.
retries: 1
printshellcmds: true
# Every rule gets these unless it declares its own `resources:` (the sweep rules, robustness_variant
# and map_row do: runtime, mem_mb; fit_setup, diagnostics_figure and diagnostics_class_figures: runtime) or is overridden below. cpus_per_task defaults to the rule's `threads`; runtime is in
# minutes, mem_mb in MB.
default-resources:
  runtime: 15
  mem_mb: 1000
# Per-rule overrides for a site or a finer resolution, e.g.
# set-resources:
#   sweep_independent_chunk:
#     runtime: 240
#     mem_mb: 2000
