"""The sweep rules in a temporary copy of the workflow, at a tiny resolution.

* the gathered table does not depend on the chunk count, nor on ``-c1`` vs ``-c2`` (bitwise): a
  run with 2 chunks on 1 core and a run with 3 chunks on 2 cores write identical files (two runs,
  not four, to keep the test short; an effect of either setting would have to be cancelled
  exactly by the other to go unseen);
* a point whose integration fails (state beyond a bound) is a row with its status, and the sweep
  and its figures still complete; the figures are those the package draws from that table (byte
  for byte), whose content ``test_sweep_figures.py`` checks.
"""

import json

import numpy as np
import pytest
import yaml

from conftest import TINY_SWEEP_RESOLUTION, copy_workflow, run_snakemake
from replicate.analysis.sweep import axial_level, read_sweep
from replicate.figures import bifurcation, lle
from replicate.ode import STATUS_STATE_BOUND
from replicate.physics.case_loading import load_case


TINY = {
    **TINY_SWEEP_RESOLUTION,
    "points": 6,
    "chunks": 2,
    "modes": ["independent", "continuation"],
    "transient_min_time": 60.0,
}
OUTPUTS = [
    "results/paper/sweep/sweep_A.parquet",
    "results/paper/sweep/A/continuation_up.parquet",
    "results/paper/sweep/A/continuation_down.parquet",
]


def configure(workdir, **overrides):
    path = workdir / "workflow" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["resolution"] = "ci"
    config["resolutions"]["ci"]["sweep"] = {**TINY, **overrides}
    path.write_text(yaml.safe_dump(config, sort_keys=False))


def build(workdir, cores, *targets):
    result = run_snakemake(workdir, *targets, extra=("--cores", str(cores)))
    assert result.returncode == 0, result.stdout
    return result


@pytest.fixture(scope="module")
def three_runs(tmp_path_factory):
    """(chunks 2, -c1) and (chunks 3, -c2), each from an empty results/."""
    runs = {}
    for label, chunks, cores in (("2/c1", 2, 1), ("3/c2", 3, 2)):
        dest = copy_workflow(tmp_path_factory.mktemp("wf") / "wf")
        configure(dest, chunks=chunks)
        build(dest, cores, *OUTPUTS)
        runs[label] = dest
    return runs


def test_chunks_and_cores_do_not_change_any_byte(three_runs):
    reference = three_runs["2/c1"]
    for label, workdir in three_runs.items():
        for name in OUTPUTS:
            assert (workdir / name).read_bytes() == (reference / name).read_bytes(), (label, name)
    chunks = sorted((three_runs["3/c2"] / "results/paper/sweep/A/independent").glob("chunk_*"))
    assert [p.name for p in chunks] == [f"chunk_{k}.parquet" for k in range(3)]


def test_sweep_table_is_complete_and_logged(three_runs):
    workdir = three_runs["3/c2"]
    frame = read_sweep(workdir / OUTPUTS[0])
    assert len(frame) == 3 * TINY["points"]
    assert set(frame["direction"]) == {"none", "up", "down"}
    assert (frame["status"] == 0).all()
    log = (workdir / "logs/paper/sweep/A/independent/chunk_0.log").read_text()
    assert "points/s" in log and "0 failed" in log


def test_failed_points_are_recorded_and_figures_complete(workflow_copy):
    # Near the primary resonance (Omega ~ 1.1) the state (X5 up to ~7, its velocity) exceeds 4;
    # at lower Omega it stays well below: a bound of 4 fails the resonant point(s) only.
    configure(workflow_copy, state_bound=4.0, modes=["independent"], chunks=1)
    case_path = workflow_copy / "data" / "cases" / "paper.yaml"
    case = yaml.safe_load(case_path.read_text())
    case["sweep"] = {"omega": {"start": 0.1, "stop": 1.1}}
    case_path.write_text(yaml.safe_dump(case, sort_keys=False))
    targets = [
        "results/paper/sweep/sweep_A.parquet",
        "results/paper/figures/bifurcation_A.png",
        "results/paper/figures/lle_A.png",
    ]
    build(workflow_copy, 2, *targets)
    frame = read_sweep(workflow_copy / targets[0])
    failed = frame[frame["status"] != 0]
    assert len(failed) >= 1 and (frame["status"] == 0).sum() >= 1
    assert (failed["status"] == STATUS_STATE_BOUND).all()
    assert failed["status_message"].str.contains("bound").all()
    assert (failed["motion_class"] == "failed").all()
    # what a failed point did not measure is missing (null), every other point has its number
    lle_values = frame["largest_lyapunov"].to_numpy()
    assert np.isnan(lle_values[frame["status"] != 0]).all()
    assert not np.isnan(lle_values[frame["status"] == 0]).any()
    # The figures are the package's figures of that table, byte for byte (so what
    # test_sweep_figures checks of their artists holds for these files): failed points included.
    case = load_case(case_path, root=workflow_copy)
    remade = workflow_copy / "remade"
    # with the provenance the sweep's jobs declared (each figure notes its resolution)
    import pyarrow.parquet as pq

    from replicate import io

    metadata = pq.read_schema(workflow_copy / targets[0]).metadata
    io.set_provenance(json.loads(metadata[io.PROVENANCE_KEY]))
    try:
        bifurcation.make(workflow_copy / targets[0], remade / "bif.png", remade / "bif.pdf", "A")
        lle.make(workflow_copy / targets[0], remade / "lle.png", remade / "lle.pdf", "A",
                 axial_level=axial_level(case))
    finally:
        io.set_provenance(None)
    assert (workflow_copy / targets[1]).read_bytes() == (remade / "bif.png").read_bytes()
    assert (workflow_copy / targets[2]).read_bytes() == (remade / "lle.png").read_bytes()
    log = (workflow_copy / "logs/paper/sweep/A/independent/chunk_0.log").read_text()
    assert "failed" in log
