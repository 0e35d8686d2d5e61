"""Where a run writes: every ``results/``, ``logs/`` and rule-benchmark path of the workflow, and
the names of the files a case's steps write (issue 23: no such path is spelled anywhere else).

A case's results sit under ``results/<case>/`` in one layout (:data:`FILES`, relative to that
directory) whatever runs its steps: the per-step rules of a study case, the one job of a
robustness variant (case ``<case>/robustness/<variant>``) and a map row (its directory
``results/<case>/maps/<parameter>=<value>/``). A path is a template in Snakemake's wildcards
(``{case}``, ``{system}``, ...): :func:`result` fills those given and keeps the others for a
rule's ``output:``.
"""

from __future__ import annotations

import string
from pathlib import Path

RESULTS = "results"
LOGS = "logs"
#: Snakemake's ``benchmark:`` files of the heavy rules.
RULE_BENCHMARKS = "benchmarks/results/rules"

#: The files of one case, relative to its directory ``results/<case>/``, by kind.
FILES = {
    # the fit and the tables of the paper
    "fit_setup": "fit/fit_setup.json",
    "table1_csv": "tables/table1_fit_coefficients.csv",
    "table1_md": "tables/table1_fit_coefficients.md",
    "fit_quality_csv": "tables/table1_fit_quality.csv",
    "fit_quality_md": "tables/table1_fit_quality.md",
    "table1_check": "tables/table1_check.ok",
    "table2_csv": "tables/table2_parameters.csv",
    "table2_md": "tables/table2_parameters.md",
    "backlash_png": "figures/backlash_functions.png",
    "backlash_pdf": "figures/backlash_functions.pdf",
    # the sweeps: chunks and continuation sweeps (with their mesh outcomes), gathered
    "sweep_chunk": "sweep/{system}/independent/chunk_{chunk}.parquet",
    "sweep_continuation": "sweep/{system}/continuation_{direction}.parquet",
    "sweep": "sweep/sweep_{system}.parquet",
    "figure": "figures/{name}.{ext}",
    # the bifurcation analysis and the basins
    "branches": "continuation/branches_{system}.parquet",
    "points": "tables/bifurcation_points_{system}.csv",
    "membership": "continuation/membership_{system}.csv",
    "validation": "continuation/validation_{system}.json",
    "jumps": "continuation/sweep_jumps_{system}.csv",
    "traced": "continuation/traced_{system}.pickle",
    "basin_grids": "continuation/basins_{system}.parquet",
    "basin_table": "tables/basins_{system}.csv",
    "basins": "tables/basins.csv",
    # the summary and the claims
    "summary_csv": "tables/comparison_summary.csv",
    "summary_md": "tables/comparison_summary.md",
    "summary_json": "tables/comparison_summary.json",
    "report_md": "claims_report.md",
    "report_json": "claims_report.json",
    "readme_results": "readme_results.md",
    "claims_doc_results": "claims_doc_results.md",
    # the robustness variants (each a case of its own below robustness/<variant>/)
    "variant_case": "robustness/variants/{variant}.yaml",
    "null_check": "robustness/null_check.json",
    "robustness_csv": "tables/claims_robustness.csv",
    "robustness_md": "tables/claims_robustness.md",
    # the maps: one directory per row (a case's layout again), then per axis
    "map_row_dir": "maps/{parameter}={value}",
    "map_row_case": "maps/{parameter}={value}/case.yaml",
    "map_row": "maps/{parameter}={value}/row.json",
    "map_table": "maps/map_{parameter}.parquet",
    "map_claims_csv": "tables/claims_vs_{parameter}.csv",
    "map_claims_md": "claims_vs_{parameter}.md",
    "map_claims_json": "claims_vs_{parameter}.json",
    # the bifurcation curves in (Omega, e_a) of a case with an e_a map (docs/bifurcations.md)
    "curves": "curves/curves_{system}.parquet",
    "curves_table": "tables/bifurcation_curves.csv",
    "codim2": "tables/codim2_points.csv",
    "claim_thresholds": "tables/claim_thresholds.csv",
    "curves_validation": "curves/validation.json",
    # the decomposition
    "decomposition_csv": "tables/decomposition.csv",
    "decomposition_claims": "tables/decomposition_claims.csv",
    "decomposition_md": "tables/decomposition.md",
    "readme_decomposition": "readme_decomposition.md",
    # a row's case file and a row's own (deleted) sweep parts
    "case_file": "case.yaml",
    "row": "row.json",
    "row_part": "parts/{system}_{part}.parquet",
    "row_parts": "parts",
}

#: The log of each step, relative to ``logs/<case>/``.
LOG_FILES = {
    "fit_setup": "fit_setup.log",
    "table1": "table1.log",
    "table1_check": "table1_check.log",
    "table2": "table2.log",
    "backlash_figure": "backlash_figure.log",
    "sweep_chunk": "sweep/{system}/independent/chunk_{chunk}.log",
    "sweep_continuation": "sweep/{system}/continuation_{direction}.log",
    "sweep": "sweep/sweep_{system}.log",
    "figure": "figures/{name}.log",
    "continuation": "continuation/{system}.log",
    "basins": "continuation/basins_{system}.log",
    "basins_table": "tables/basins.log",
    "summary": "tables/comparison_summary.log",
    "report": "claims_report.log",
    "readme_results": "readme_results.log",
    "variant_case": "robustness/variants/{variant}.log",
    "null_check": "robustness/null_check.log",
    "robustness_table": "tables/claims_robustness.log",
    "map_row": "maps/{parameter}={value}.log",
    "map_table": "maps/map_{parameter}.log",
    "curves": "curves/bifurcation_curves.log",
    "decomposition": "decomposition.log",
}

#: The benchmark file of each heavy rule, relative to ``benchmarks/results/rules/<case>/``.
BENCHMARK_FILES = {
    "fit_setup": "fit_setup.tsv",
    "sweep_chunk": "sweep/{system}/independent/chunk_{chunk}.tsv",
    "sweep_continuation": "sweep/{system}/continuation_{direction}.tsv",
    "continuation": "continuation_{system}.tsv",
    "basins": "basins_{system}.tsv",
    "diagnostics": "figures/diagnostics_{system}_{key}.tsv",
    "diagnostics_classes": "figures/diagnostics_{system}_classes.tsv",
    "robustness_variant": "robustness_variant.tsv",
    "null_check": "robustness_null_check.tsv",
    "map_row": "maps/{parameter}={value}.tsv",
    "curves": "curves/bifurcation_curves.tsv",
}

#: What every figure is written as.
FIGURE_FORMATS = ("png", "pdf")


class _Keep(dict):
    def __missing__(self, key):  # a wildcard not given stays a wildcard
        return "{" + key + "}"


def _fill(template: str, values) -> str:
    names = {name for _, name, _, _ in string.Formatter().parse(template) if name}
    return template.format_map(_Keep({k: v for k, v in values.items() if k in names}))


def case_dir(case: str = "{case}") -> str:
    """``results/<case>``: the directory of a case's results."""
    return f"{RESULTS}/{case}"


def result(kind: str, case: str = "{case}", **wildcards) -> str:
    """The file of ``kind`` (:data:`FILES`) of ``case``, with ``wildcards`` filled in."""
    return f"{case_dir(case)}/{_fill(FILES[kind], wildcards)}"


def map_row_file(kind: str, case: str = "{case}", **wildcards) -> str:
    """A file of ``kind`` of a map row (the row's directory holds a case's layout)."""
    return f"{result('map_row_dir', case, **wildcards)}/{_fill(FILES[kind], wildcards)}"


def result_in(directory: str | Path, kind: str, **wildcards) -> Path:
    """The file of ``kind`` below a case directory given as a path (a map row's)."""
    return Path(directory) / _fill(FILES[kind], wildcards)


def figure(name: str, case: str = "{case}", ext: str = "{ext}") -> str:
    """``results/<case>/figures/<name>.<ext>``."""
    return result("figure", case, name=name, ext=ext)


def figures(name: str, case: str = "{case}") -> list[str]:
    """The figure ``name`` in every format (:data:`FIGURE_FORMATS`)."""
    return [figure(name, case, ext) for ext in FIGURE_FORMATS]


def log(kind: str, case: str = "{case}", **wildcards) -> str:
    """The log of step ``kind`` (:data:`LOG_FILES`) of ``case``."""
    return f"{LOGS}/{case}/{_fill(LOG_FILES[kind], wildcards)}"


def figure_log(name: str, case: str = "{case}") -> str:
    return log("figure", case, name=name)


def benchmark(kind: str, case: str = "{case}", **wildcards) -> str:
    """Snakemake's benchmark file of rule ``kind`` (:data:`BENCHMARK_FILES`) of ``case``."""
    return f"{RULE_BENCHMARKS}/{case}/{_fill(BENCHMARK_FILES[kind], wildcards)}"


def part_log(part: str) -> str:
    """The log of a sweep part (its path under ``logs/`` instead of ``results/``)."""
    return f"{LOGS}/" + part.removeprefix(f"{RESULTS}/").removesuffix(".parquet") + ".log"


def part_mesh_file(part: str | Path) -> str:
    """The mesh outcomes of a sweep part (``sweep.mesh_outcome`` records) beside it."""
    return str(part).removesuffix(".parquet") + "_mesh.json"


def sweep_parts(case: str, system: str, modes, chunks: int) -> list[str]:
    """The parts a system's sweep table is gathered from: the independent chunks, then the
    continuation sweeps up and down (those of ``modes``)."""
    paths = []
    if "independent" in modes:
        paths += [result("sweep_chunk", case, system=system, chunk=k) for k in range(chunks)]
    if "continuation" in modes:
        paths += [result("sweep_continuation", case, system=system, direction=d)
                  for d in ("up", "down")]
    return paths


def relative_to_case(path: str, case: str) -> str:
    """``path`` with the case's own results directory written ``results/<case>/`` (for the
    identity of two cases' jobs)."""
    return str(path).replace(f"{case_dir(case)}/", f"{case_dir('<case>')}/")


def basin_figure_stem(system: str, omega: float) -> str:
    """``basins_<system>_omega<value>``: the name (without suffix) of one basin figure; the
    workflow, the figure script and the report check all name them through this."""
    return f"basins_{system}_omega{omega:.4f}"


def basin_figures(case: str, system: str, table) -> list[str]:
    """The basin figures of ``case``/``system`` for the frequencies of its basin table."""
    omegas = sorted(set(float(o) for o in table["omega"]))
    return [path for o in omegas for path in figures(basin_figure_stem(system, o), case)]


def row_paths(row_dir: str | Path, systems) -> dict[str, Path]:
    """Where a map row writes (a case's layout below its directory), by step name."""
    paths = {"case": result_in(row_dir, "case_file"), "row": result_in(row_dir, "row")}
    for kind in ("summary_csv", "summary_md", "summary_json"):
        paths[kind] = result_in(row_dir, kind)
    paths["report_md"] = result_in(row_dir, "report_md")
    paths["report_json"] = result_in(row_dir, "report_json")
    for system in systems:
        for kind in ("sweep", "branches", "points", "membership", "validation"):
            paths[f"{kind}_{system}"] = result_in(row_dir, kind, system=system)
    return paths
