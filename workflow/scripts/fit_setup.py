"""Search the fit set-ups (method, B, h) for the one that reproduces the published Table 1."""

from replicate.fit import FitSetup, search_fit_settings
from replicate.io import setup_logging, write_json

log = setup_logging(snakemake.log[0])
# the search space and b as the rule's params declare them (the case file is not read)
fit = snakemake.params.fit
record = search_fit_settings(fit["fit"], fit["b"], snakemake.wildcards.case, root=".")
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
