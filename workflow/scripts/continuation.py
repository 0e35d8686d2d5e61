"""Continue the periodic orbits of one system and locate their bifurcations."""

from replicate.study.jobs import continuation

continuation(snakemake)
