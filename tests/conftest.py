"""Shared fixtures: the repository's files, case data to mutate, the pinned paper run's summary,
and a temporary copy of the workflow in which tests may run ``snakemake`` without touching the
checkout.

Every test is marked with its layer, the directory it is in (:data:`LAYERS`): ``unit``,
``reference`` or ``workflow``. The default run (``pytest``, pyproject's ``addopts``) deselects
``workflow``; ``pytest -m workflow`` runs that layer alone (a later ``-m`` replaces the default's).
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
#: the pinned paper-profile run: slim sweep tables, its bifurcation analysis, the verdicts
PAPER_RUN_DATA = REPO / "tests" / "data" / "claims"


def paper_orbit_tables() -> dict:
    """The pinned paper run's bifurcation analysis tables, per system, as ``summarize`` takes
    them (the branches cut to the columns the orbit metrics read)."""
    import pandas as pd

    return {
        system: {
            "points": pd.read_csv(PAPER_RUN_DATA / f"paper_bifurcation_points_{system}.csv"),
            "branches": pd.read_parquet(PAPER_RUN_DATA / f"paper_branches_slim_{system}.parquet"),
            "membership": pd.read_csv(PAPER_RUN_DATA / f"paper_membership_{system}.csv"),
        }
        for system in ("A", "B")
    }

#: The test layers, each a directory of tests/ and the mark its tests carry (pyproject's markers).
LAYERS = ("unit", "reference", "workflow")


def pytest_collection_modifyitems(config, items):
    """Mark every test with its layer, from its directory: one place, so a new test file cannot
    forget it (the workflow layer's snakemake runs were missed by a per-test mark before)."""
    tests = Path(__file__).resolve().parent
    for item in items:
        try:
            layer = Path(item.path).resolve().relative_to(tests).parts[0]
        except ValueError:
            continue
        if layer in LAYERS:
            item.add_marker(getattr(pytest.mark, layer))


@pytest.fixture(scope="session")
def paper_pin() -> dict:
    """The pinned paper run's verdicts, summary settings and provenance
    (``tests/data/claims/paper_verdicts.yaml``); shared, so a test must not change it."""
    return yaml.safe_load((PAPER_RUN_DATA / "paper_verdicts.yaml").read_text())


@pytest.fixture(scope="session")
def paper_points():
    """The pinned paper run's slim sweep tables (``paper_sweep_slim.parquet``); shared."""
    import pandas as pd

    return pd.read_parquet(PAPER_RUN_DATA / "paper_sweep_slim.parquet")


@pytest.fixture(scope="session")
def paper_summary(paper_pin, paper_points):
    """The pinned paper run's summary (``summarize`` of its sweep tables and bifurcation
    analysis, with the pin's summary settings), computed once per session; shared."""
    from replicate.results.summary import SummarySettings, summarize

    return summarize(paper_points, SummarySettings(**paper_pin["summary_settings"]),
                     paper_orbit_tables())


@pytest.fixture(scope="session")
def paper_claims(paper_summary) -> list:
    """The claims judged on :func:`paper_summary`, as dicts (``ClaimResult.as_dict``)."""
    from replicate.results.claims import evaluate, load_claims

    return [r.as_dict() for r in evaluate(load_claims(), paper_summary.table)]


#: The paper's text, relative to the repository root: CI clones the repository into a folder
#: beside a copy of ``shared/``, and the development checkouts sit beside it too. Not part of the
#: repository (its text is the paper's), so tests that read it need this location.
PAPER = REPO.parent / "shared" / "paper" / "helical-gear-backlash-paper.txt"


#: What a copy of the workflow needs: the thin Snakefile, the rules/schemas/scripts/captions and
#: the inputs. Not results/, logs/ or .snakemake/, so every copy starts from nothing.
WORKFLOW_PARTS = ("Snakefile", "workflow", "data")


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope="session")
def paper_text() -> str:
    """The paper's text (:data:`PAPER`).

    Missing, the test is skipped on a developer's machine but FAILS when the environment variable
    ``CI`` is set (any non-empty value, as CI services set it): CI has the paper beside the clone,
    so a missing file there means the checks against the paper silently stopped running.
    """
    if not PAPER.is_file():
        message = f"paper text not found at {PAPER} (expected at ../shared/paper/ from the repository root)"
        if os.environ.get("CI"):
            pytest.fail(message + "; CI is set, so this is an error, not a skip")
        pytest.skip(message)
    return PAPER.read_text(encoding="utf-8")


@pytest.fixture
def paper_case_data() -> dict:
    """A fresh, mutable copy of the paper's case file ``data/cases/paper.yaml``."""
    with (REPO / "data" / "cases" / "paper.yaml").open() as handle:
        return copy.deepcopy(yaml.safe_load(handle))


@pytest.fixture
def workflow_config_data() -> dict:
    """A fresh, mutable copy of the workflow settings ``workflow/config.yaml``."""
    with (REPO / "workflow" / "config.yaml").open() as handle:
        return copy.deepcopy(yaml.safe_load(handle))


def copy_workflow(dest: Path) -> Path:
    """Copy the workflow (:data:`WORKFLOW_PARTS`) to the new directory ``dest``; ``dest``."""
    dest.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", ".snakemake", "*.pyc")
    for part in WORKFLOW_PARTS:
        src = REPO / part
        if src.is_dir():
            shutil.copytree(src, dest / part, ignore=ignore)
        else:
            shutil.copy2(src, dest / part)
    return dest


@pytest.fixture
def workflow_copy(tmp_path: Path) -> Path:
    """A copy of the workflow (Snakefile, workflow/, data/) in a temporary directory."""
    return copy_workflow(tmp_path / "wf")


def run_snakemake(
    workdir: Path,
    *targets: str,
    config: dict | None = None,
    dry_run: bool = False,
    extra: tuple[str, ...] = (),
    timeout: float = 1800,
    quiet: bool = True,
) -> subprocess.CompletedProcess:
    """Run ``snakemake <targets> --cores 1 --quiet progress rules`` in ``workdir`` (without
    ``--quiet`` for ``quiet=False``: a dry run then lists every job with its inputs and outputs).

    Targets come first on purpose: ``-q`` and ``--config`` take any number of values, so
    ``snakemake -q all`` would read ``all`` as a quietness level, not as the target, and then
    print nothing at all (not even errors). ``config`` becomes ``--config key=value ...``, last.
    stdout and stderr are merged into ``.stdout`` for the test's assertions.
    """
    cmd = [sys.executable, "-m", "snakemake", *targets, "--cores", "1"]
    cmd += [*(("--quiet", "progress", "rules") if quiet else ()), *extra]
    if dry_run:
        cmd.append("--dry-run")
    if config:
        cmd += ["--config", *(f"{k}={v}" for k, v in config.items())]
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        cmd,
        cwd=workdir,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope="session")
def ci_plan(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """``snakemake all --dry-run --config resolution=ci`` of an unmodified copy of the workflow,
    every job listed (not quiet): ``(the copy, the result)``. Planned once per session for the
    tests that read what the unchanged ci plan holds (about 3 CPU s of Snakemake start-up, parse
    and planning each); shared, so a test must not change the copy."""
    workdir = copy_workflow(tmp_path_factory.mktemp("ci_plan") / "wf")
    result = run_snakemake(workdir, "all", dry_run=True, quiet=False, timeout=600,
                           config={"resolution": "ci"})
    return workdir, result


@pytest.fixture
def snakemake():
    """The :func:`run_snakemake` helper, as a fixture."""
    return run_snakemake


def _write_yaml(path: Path, data) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def write_yaml():
    """``write_yaml(path, data) -> path``: dump ``data`` as YAML (parents created)."""
    return _write_yaml


#: A sweep resolution small enough for workflow tests (seconds per run); tests override the
#: point count, chunking and modes they need.
TINY_SWEEP_RESOLUTION = {
    "transient_periods": 5,
    "continuation_transient_periods": 5,
    "record_periods": 16,
    "record_min_periods": 16,
    "record_time": 1.0,
    "lyapunov_periods": 4,
    "lyapunov_min_time": 40.0,
    "lyapunov_periodic_time": 20.0,
    "lyapunov_blocks": 3,
    "lyapunov_periodic_blocks": 3,
    "rtol": 1e-7,
    "atol": 1e-9,
}


#: The tiny build (:func:`tiny_build`): System A's independent sweep of the paper case in
#: ``TINY_BUILD_CHUNKS`` chunks of 2 points (each chunk ~1 s of work after start-up, so that
#: test_faults' kill lands between chunks), its bifurcation figure, the fit set-up and Table 1.
TINY_BUILD_CHUNKS = 4
TINY_BUILD_SWEEP = {
    **TINY_SWEEP_RESOLUTION,
    "points": 2 * TINY_BUILD_CHUNKS,
    "chunks": TINY_BUILD_CHUNKS,
    "modes": ["independent"],
    "transient_min_time": 200.0,
}
TINY_BUILD_TARGETS = (
    "results/paper/sweep/sweep_A.parquet",
    "results/paper/figures/bifurcation_A.png",
    "results/paper/fit/fit_setup.json",
    "results/paper/tables/table1_fit_coefficients.csv",
)


def tiny_workflow_copy(dest: Path) -> Path:
    """A copy of the workflow at ``dest`` set up for the tiny build: resolution ``ci`` with the
    sweep :data:`TINY_BUILD_SWEEP`, the paper case only (parsing one case is quicker), no
    robustness study. Nothing built."""
    copy_workflow(dest)
    path = dest / "workflow" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["resolution"] = "ci"
    config["cases"] = ["paper"]
    config["resolutions"]["ci"]["sweep"] = dict(TINY_BUILD_SWEEP)
    config["resolutions"]["ci"]["robustness"] = {"enabled": False}
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return dest


@pytest.fixture(scope="session")
def tiny_build(tmp_path_factory) -> Path:
    """The tiny build (:data:`TINY_BUILD_TARGETS` of :func:`tiny_workflow_copy`), made once per
    session with ``snakemake -c2``. Shared: a test that changes or reruns anything works on a
    copy (:func:`tiny_build_copy`); it may read this one (the clean run's bytes)."""
    workdir = tiny_workflow_copy(tmp_path_factory.mktemp("tiny_build") / "wf")
    result = run_snakemake(workdir, *TINY_BUILD_TARGETS, extra=("--cores", "2"))
    assert result.returncode == 0, result.stdout
    return workdir


@pytest.fixture
def tiny_build_copy(tiny_build, tmp_path) -> Path:
    """A copy of :func:`tiny_build` (results, logs and Snakemake's records: nothing to do)."""
    return _copy_built(tiny_build, tmp_path)


def _copy_built(workdir: Path, tmp_path: Path) -> Path:
    """A copy of a built workflow directory, Snakemake's records included, at ``tmp_path/wf``."""
    dest = tmp_path / "wf"
    shutil.copytree(workdir, dest, symlinks=True)
    return dest


#: The tiny study (:func:`tiny_study`): the paper case's sweeps and orbits and three of its
#: robustness variants at the same settings (so that the reference variant is the case itself,
#: run through the per-step rules: test_robustness_workflow), and the decomposition case's
#: Systems A and B, which take the paper case's outputs (test_reuse_snakemake). One build for
#: both: each of the two modules built nearly all of it on its own before (about 50 CPU s each).
TINY_STUDY_SWEEP = {**TINY_SWEEP_RESOLUTION, "points": 6, "chunks": 2,
                    "modes": ["independent", "continuation"], "transient_min_time": 60.0,
                    "continuation_transient_min_time": 60.0}
TINY_STUDY_ORBITS = {"max_period": 2, "max_branches": 2, "seed_from_sweeps": False,
                     "max_omega_step": 0.02, "basin_grid": 6, "basin_max_periods": 20}
TINY_STUDY_VARIANTS = ("reference", "order=3", "phi=1.5708")
TINY_STUDY_CASE_FILES = ("results/paper/claims_report.json",
                         "results/paper/continuation/branches_A.parquet",
                         "results/paper/continuation/branches_B.parquet")
TINY_STUDY_VARIANT_REPORTS = tuple(f"results/paper/robustness/{v}/claims_report.json"
                                   for v in TINY_STUDY_VARIANTS)
#: what the decomposition case takes of the paper case (B's jobs also read the fit set-up under
#: the decomposition case's own results/ directory)
TINY_STUDY_TAKEN = tuple(f"results/decomposition/{p}" for s in "AB" for p in (
    f"sweep/sweep_{s}.parquet", f"continuation/branches_{s}.parquet",
    f"tables/bifurcation_points_{s}.csv", f"continuation/membership_{s}.csv",
    f"continuation/validation_{s}.json", f"continuation/sweep_jumps_{s}.csv",
    f"continuation/basins_{s}.parquet", f"tables/basins_{s}.csv"))


def tiny_study_workflow_copy(dest: Path) -> Path:
    """A copy of the workflow at ``dest`` set up for the tiny study: resolution ``ci`` with the
    sweep :data:`TINY_STUDY_SWEEP` and the orbits :data:`TINY_STUDY_ORBITS` for the cases and
    the robustness variants alike (every robustness setting spelled out, else the paper
    resolution's would be inherited), and a listed basin frequency, so that the basin tables
    have rows whatever the tiny continuation finds (the decomposition case extends the paper
    case: the same for both). Nothing built."""
    copy_workflow(dest)
    path = dest / "workflow" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["resolution"] = "ci"
    ci = config["resolutions"]["ci"]
    ci["sweep"] = dict(TINY_STUDY_SWEEP)
    ci["continuation"] = {**ci["continuation"], **TINY_STUDY_ORBITS}
    ci["robustness"] = {"subset": "first", "sweep": dict(TINY_STUDY_SWEEP),
                        "continuation": dict(TINY_STUDY_ORBITS)}
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    case_path = dest / "data" / "cases" / "paper.yaml"
    case_path.write_text(yaml.safe_dump({**yaml.safe_load(case_path.read_text()),
                                         "basins": [2.0]}, sort_keys=False))
    return dest


@pytest.fixture(scope="session")
def tiny_study(tmp_path_factory) -> tuple[Path, str]:
    """The tiny study built once per session with ``snakemake -c2`` (the case files, the variant
    reports and the decomposition's taken outputs of :func:`tiny_study_workflow_copy`):
    ``(workdir, Snakemake's output)``. Shared: a test that changes or reruns anything works on
    a copy (:func:`tiny_study_copy`)."""
    workdir = tiny_study_workflow_copy(tmp_path_factory.mktemp("tiny_study") / "wf")
    result = run_snakemake(workdir, *TINY_STUDY_CASE_FILES, *TINY_STUDY_VARIANT_REPORTS,
                           *TINY_STUDY_TAKEN, extra=("--cores", "2"))
    assert result.returncode == 0, result.stdout
    return workdir, result.stdout


@pytest.fixture
def tiny_study_copy(tiny_study, tmp_path) -> Path:
    """A copy of :func:`tiny_study` (results, logs and Snakemake's records: nothing to do)."""
    return _copy_built(tiny_study[0], tmp_path)
