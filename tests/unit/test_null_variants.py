"""Null variants of the robustness study: which variants are null, and the check that their
verdicts equal the reference's (replicate.results.robustness.check_null_variants)."""

from __future__ import annotations

import pandas as pd
import pytest

from replicate.physics.case_loading import load_case
from replicate.results import robustness


@pytest.fixture
def case(repo_root):
    return load_case(repo_root / "data" / "cases" / "paper.yaml")


def test_null_variants_cover_every_parameter_outside_the_mesh_equation(case):
    variants = robustness.variants(case, "all")
    nulls = [v for v in variants if v.is_null]
    changed = {k for v in nulls for k in v.unstated}
    assert changed == set(robustness.NULL_PARAMETERS)
    for name in robustness.NULL_PARAMETERS:
        assert sum(1 for v in nulls if name in v.unstated) >= 2
    tolerance = [v for v in nulls if v.tolerance_factor is not None]
    assert len(tolerance) == 1 and tolerance[0].tolerance_factor == 0.5
    # e_a, f_a, phi and the polynomial orders do change the mesh dynamics
    for v in variants:
        if set(v.unstated) & {"e_a", "f_a", "phi"} or v.order is not None:
            assert not v.is_null


def _table(rows):
    return pd.DataFrame(rows, columns=["variant", "claim", "verdict", "null_variant"])


def test_check_null_variants_names_each_changed_verdict(tmp_path):
    rows = [("reference", "c1", "HOLDS", False), ("reference", "c2", "DOES NOT HOLD", False),
            ("beta_deg=10", "c1", "HOLDS", True), ("beta_deg=10", "c2", "HOLDS", True),
            ("e_a=0.14", "c1", "DOES NOT HOLD", False), ("e_a=0.14", "c2", "HOLDS", False)]
    path = tmp_path / "t.csv"
    _table(rows).to_csv(path, index=False)
    problems = robustness.check_null_variants(path)
    assert problems == ["null variant `beta_deg=10`: claim `c2` is HOLDS, the reference's is "
                        "DOES NOT HOLD"]
    assert robustness.main([str(path)]) == 1
    agreeing = [r for r in rows if not (r[0] == "beta_deg=10" and r[1] == "c2")]
    _table(agreeing).to_csv(path, index=False)
    assert robustness.check_null_variants(path) == []
    assert robustness.main([str(path)]) == 0


def test_the_robustness_table_names_the_resolution_of_the_case_run(case, tmp_path):
    """The workflow setting is `resolution` (it was `profile`, which clashed with Snakemake's
    own --profile): the table's words and its builder's parameter say so."""
    import json

    report = {"claims": [{"id": "c1", "verdict": "HOLDS", "branches": [{"checks": ["x = 1"]}]}]}
    paths = []
    for name in (robustness.CASE_RUN, robustness.REFERENCE):
        paths.append(tmp_path / f"{name}.json")
        paths[-1].write_text(json.dumps(report))
    robustness.write_robustness_table(paths, [robustness.CASE_RUN, robustness.REFERENCE], case,
                                      tmp_path / "t.csv", tmp_path / "t.md", resolution="ci")
    text = (tmp_path / "t.md").read_text()
    assert "the case as run (resolution 'ci')" in text
    assert "profile" not in text
    tolerance = [v for v in robustness.variants(case) if v.tolerance_factor is not None][0]
    description = robustness.variant_case_data(case, tolerance)["description"]
    assert "resolution's tolerances" in description and "profile" not in description
