"""The reuse of a reference variant's mesh results by a robustness variant's steps
(:func:`replicate.study.pipeline.run_variant_system`), and the check that the two agree (rule
robustness_null_check).

A null variant (:attr:`replicate.results.robustness.Variant.reuses_mesh`: the helix angle, the mass
ratios or ``e_0`` changed) has the reference's mesh equation. On the mesh path everything the
sweeps and the orbit study compute on it (D's samples and extremes, the contact loss, the class
and period, the mesh exponents, the traced branches and their bifurcations) is then the
reference's bit for bit: the sweeps start from ``(D, D')`` itself (``model.rest_mesh_state``)
and the continuation seeds from it too. Such a variant takes the reference's per-point mesh
outcomes (``sweep.mesh_outcome``, one JSON file per sweep part) and its traced branches (one
pickle per system) and computes only what depends on its own parameters: X5 and the axial
exponents of every sweep point, the 6-state columns of every branch point, the membership of
its sweep points. :func:`check_null_variant` holds the two paths together: a null variant run
from scratch must give the reference's mesh columns bit for bit, and the reuse of the
reference's mesh results must give every one of its tables exactly.
"""

from __future__ import annotations

import filecmp
import logging
import tempfile
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from replicate.io import read_parquet

log = logging.getLogger("replicate")

#: Sweep columns that are the mesh equation's alone (docs/sweep_schema.md): a null variant's
#: are its reference's bit for bit.
MESH_SWEEP_COLUMNS = ("mode", "direction", "point_index", "omega", "status", "poincare_d",
                      "max_abs_d", "min_d", "contact_loss_fraction", "motion_class", "period")
#: Branch-table columns that are the mesh equation's alone.
MESH_BRANCH_COLUMNS = ("branch", "period", "origin", "branch_status", "point", "omega", "d",
                       "d_rate", "d_max", "d_min", "d_maxima", "crossings_plus",
                       "crossings_minus", "mesh_multipliers_re", "mesh_multipliers_im",
                       "mesh_multiplier_max", "stable")


def check_null_variant(systems, jobs: Mapping[str, Mapping], checked: Mapping,
                       reference_tables: Mapping, reference_mesh: Mapping, *,
                       run: Callable) -> dict:
    """Verify a null variant run from scratch (``checked``: its job's output files) against its
    reference variant: (1) its mesh columns (:data:`MESH_SWEEP_COLUMNS`,
    :data:`MESH_BRANCH_COLUMNS`, the whole bifurcation-point table but its case name) equal the
    reference's (``reference_tables``: ``sweep_A``, ``branches_A``, ``points_A``) bit for bit;
    (2) rerunning it with the reference's mesh results (``reference_mesh``: ``mesh_<part>_A``,
    ``traced_A``), as a reusing null variant's job does, writes every one of its tables byte
    for byte. ``run``: a variant's job for one system
    (:func:`replicate.study.pipeline.run_variant_system`); ``jobs``: per system its keyword
    arguments but the outputs. Returns the findings; raises ``AssertionError`` naming every difference."""
    import pandas as pd

    problems = []
    findings = {"systems": list(systems), "mesh_columns_equal": {}, "reuse_equal": {}}
    for system in systems:
        mine = read_parquet(checked[f"sweep_{system}"])
        ref = read_parquet(reference_tables[f"sweep_{system}"])
        bad = [c for c in MESH_SWEEP_COLUMNS if not _same(mine[c], ref[c])]
        branches = read_parquet(checked[f"branches_{system}"])
        ref_branches = read_parquet(reference_tables[f"branches_{system}"])
        if len(branches) != len(ref_branches):
            bad.append(f"branches: {len(branches)} rows against {len(ref_branches)}")
        else:
            bad += [f"branches.{c}" for c in MESH_BRANCH_COLUMNS
                    if not _same(branches[c], ref_branches[c])]
        points = pd.read_csv(checked[f"points_{system}"]).drop(columns="case")
        ref_points = pd.read_csv(reference_tables[f"points_{system}"]).drop(columns="case")
        if not points.equals(ref_points):
            bad.append("bifurcation points")
        findings["mesh_columns_equal"][system] = not bad
        problems += [f"system {system}: {c} differs from the reference's" for c in bad]
    with tempfile.TemporaryDirectory(prefix="null_check_") as tmp:
        for system in systems:
            names = [k for k in checked if k.endswith(f"_{system}")
                     and not k.startswith(("mesh_", "traced_"))]
            outputs = {k: str(Path(tmp) / Path(checked[k]).name.replace(".", f"_{k}.", 1))
                       for k in names}
            run(system, **jobs[system], outputs=outputs,
                               reference={k: v for k, v in reference_mesh.items()
                                          if k.endswith(f"_{system}")})
            differ = [k for k in names if not filecmp.cmp(outputs[k], checked[k], shallow=False)]
            findings["reuse_equal"][system] = {k: k not in differ for k in names}
            problems += [f"system {system}: {k} with the reference's mesh results differs from "
                         "the variant run from scratch" for k in differ]
    findings["problems"] = problems
    if problems:
        raise AssertionError("null-variant check failed:\n" + "\n".join(problems))
    return findings


def _same(a, b) -> bool:
    """Two columns equal bit for bit (lists element by element; NaN equal to NaN)."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if isinstance(x, (list, np.ndarray)) or isinstance(y, (list, np.ndarray)):
            x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
            if x.shape != y.shape or x.tobytes() != y.tobytes():
                return False
        elif isinstance(x, float) or isinstance(y, float):
            if np.float64(x).tobytes() != np.float64(y).tobytes():
                return False
        elif x != y:
            return False
    return True
