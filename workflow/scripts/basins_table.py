"""The basin fractions of both systems in one table."""

import pandas as pd

from replicate.io import read_csv, setup_logging, write_csv

setup_logging(snakemake.log[0])
write_csv(snakemake.output[0], pd.concat([read_csv(p) for p in snakemake.input], ignore_index=True))
