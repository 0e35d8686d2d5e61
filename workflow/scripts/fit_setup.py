"""Search the fit set-ups (method, B, h) for the one that reproduces the published Table 1."""

from replicate.config import load_case
from replicate.fit import FitSetup, search_case_fit_setup
from replicate.io import setup_logging, write_json

log = setup_logging(snakemake.log[0])
case = load_case(snakemake.params.case_file, root=".")
record = search_case_fit_setup(case, root=".")
write_json(snakemake.output.setup, record)
best = record["best"]
log.info(
    "best of %d candidates: %s; score %.4g, %d/%d printed coefficients reproduced; "
    "%d candidate(s) reproduce every digit",
    record["search_space"]["candidates"],
    FitSetup.from_dict(best).describe(),
    best["score"],
    best["digits_matched"],
    best["coefficients"],
    len(record["reproducing_candidates"]),
)
