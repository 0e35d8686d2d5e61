"""A job computes from what its rule declares, and nothing else (issue 12).

Snakemake reruns a job when its declared params or inputs change. A script that read its settings
from somewhere else (the case file, which most rules do not declare) could compute from settings
that never trigger its rerun, or rerun for settings it ignores. These tests give a script params
that disagree with the case file on disk and check that the params win; check that no script
reads an undeclared case file. Through Snakemake (a case setting only one rule uses reruns only
that rule, whose output then changes): tests/workflow/test_job_specs_snakemake.py.
"""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import pytest

from conftest import REPO, TINY_SWEEP_RESOLUTION
from replicate.analysis import sweep
from replicate.io import read_json
from replicate.physics.case_loading import load_case
from replicate.study import plan

SCRIPTS = REPO / "workflow" / "scripts"


class Items(dict):
    """Named and positional access, as Snakemake's input/output/params/log objects allow."""

    def __init__(self, positional=(), **named):
        super().__init__(named)
        self._items = list(positional) or list(named.values())

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None

    def __getitem__(self, key):
        return self._items[key] if isinstance(key, int) else dict.__getitem__(self, key)


class Job:
    """The ``snakemake`` object a rule's script sees, reduced to what the scripts use."""

    def __init__(self, *, input=(), output=(), params=None, wildcards=None, log=()):
        self.input = input if isinstance(input, Items) else Items(input)
        self.output = output if isinstance(output, Items) else Items(output)
        self.params = Items(**(params or {}))
        self.wildcards = Items(**(wildcards or {}))
        self.log = Items(log)


def run_script(name: str, job: Job, workdir: Path, monkeypatch) -> None:
    """Run ``workflow/scripts/<name>.py`` as Snakemake would, in ``workdir``."""
    monkeypatch.chdir(workdir)
    runpy.run_path(str(SCRIPTS / f"{name}.py"), init_globals={"snakemake": job}, run_name="__main__")


@pytest.fixture
def workdir(workflow_copy):
    (workflow_copy / "logs").mkdir()
    return workflow_copy


def test_fit_setup_searches_the_declared_space_not_the_case_files(workdir, monkeypatch):
    """The rule declares `params.fit`; the case file on disk searches 11 spacings, the params
    only 2: the record is the params' search. (The script once reloaded the case file.)"""
    case = load_case(workdir / "data" / "cases" / "paper.yaml", root=workdir)
    fit = case.as_dict()["fit"]
    assert len(fit["spacings"]) > 2
    fit["spacings"] = [0.002, 0.05]
    fit["half_widths"] = {"start": 2.5, "stop": 3.0, "step": 0.25}
    out = workdir / "results" / "paper" / "fit" / "fit_setup.json"
    job = Job(
        input=Items(table1="data/published/table1_coefficients.csv"),
        output=Items(setup=str(out)),
        # the old rule's case_file param too, so that a script reading it would find the file
        params={"fit": {"fit": fit, "b": case.published["b"].value},
                "case_file": "data/cases/paper.yaml"},
        wildcards={"case": "paper"},
        log=[str(workdir / "logs" / "fit_setup.log")],
    )
    run_script("fit_setup", job, workdir, monkeypatch)
    record = read_json(out)
    space = record["search_space"]
    assert space["spacings"] == [0.002, 0.05], space
    assert sorted({c["half_width"] for c in [record["best"], *record["runner_ups"]]}) <= [2.5, 2.75, 3.0]


def test_sweep_chunk_simulates_the_declared_parameters_not_the_case_files(workdir, monkeypatch):
    """`params.settings` says e_a = 0.05 while the case file says 0.28: the chunk's points are
    those of e_a = 0.05 (bitwise), computed from the params alone."""
    path = workdir / "data" / "cases" / "paper.yaml"
    data = load_case(path, root=workdir).as_dict()
    data["unstated"]["e_a"]["value"] = 0.05
    declared = load_case(path, root=workdir, data=data)
    on_disk = load_case(path, root=workdir)
    assert on_disk.parameters["e_a"] != declared.parameters["e_a"]
    resolution = sweep.SweepResolution.from_mapping(
        {**TINY_SWEEP_RESOLUTION, "points": 2, "chunks": 1, "modes": ["independent"]}
    )
    out = workdir / "results" / "paper" / "sweep" / "A" / "independent" / "chunk_0.parquet"
    job = Job(
        output=[str(out)],
        params={"case_file": "data/cases/paper.yaml",
                "settings": plan.job_settings(declared, "A", resolution)},
        wildcards={"case": "paper", "system": "A", "chunk": "0"},
        log=[str(workdir / "logs" / "chunk.log")],
    )
    run_script("sweep_independent_chunk", job, workdir, monkeypatch)
    frame = sweep.read_sweep(out)
    assert len(frame) == 2
    for _, row in frame.iterrows():
        expected = sweep.independent_point(declared, "A", row["omega"], resolution)
        assert row["max_abs_d"] == expected["max_abs_d"]
        assert row["largest_lyapunov"] == expected["largest_lyapunov"]
    # and it is not what the file's e_a gives
    other = sweep.independent_point(on_disk, "A", frame["omega"].iloc[-1], resolution)
    assert frame["max_abs_d"].iloc[-1] != other["max_abs_d"]


def test_a_spec_case_holds_only_the_declared_sections():
    """A job's case (built from its params) has no setting its rule did not declare: reading one
    fails instead of silently coming from somewhere else."""
    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    spec = plan.case_spec(case, "B", sections=("basins",))
    built = sweep.load_sweep_case(spec)
    assert built.name == "paper" and dict(built.parameters) == dict(case.parameters)
    assert set(built.settings) == {"sweep", "systems", "basins"}
    assert built.system_names == ("B",)
    with pytest.raises(KeyError):
        built.settings["fit"]


# Calls that read a case file, and the rule inputs through which a script may do so.
_CASE_READ = re.compile(r"load_case\((?P<arg>[^)]*)\)")


@pytest.mark.parametrize("script", sorted(p.name for p in SCRIPTS.glob("*.py")))
def test_no_script_reads_an_undeclared_case_file(script):
    """A script may read the case file only as a declared input (`snakemake.input.case`: then
    any change of it reruns the job); never through a path passed as a param."""
    text = (SCRIPTS / script).read_text()
    for call in _CASE_READ.finditer(text):
        assert call.group("arg").startswith("snakemake.input."), (script, call.group(0))
    # a path param is only ever the label of a declared spec (where its settings came from)
    for use in re.finditer(r"snakemake\.params\.case_file", text):
        line = text[text.rfind("\n", 0, use.start()) + 1:text.find("\n", use.end())]
        assert '"case_file": snakemake.params.case_file' in line, (script, line)
