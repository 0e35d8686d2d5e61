"""Table 1 (coefficients against the printed digits, fit quality, the check) and Table 2."""

from __future__ import annotations

import csv

import numpy as np
import pandas as pd
import pytest
import yaml

from replicate.physics.backlash import f_pl, odd_polynomial_values
from replicate.physics.case_loading import load_case
from replicate.physics.fit import FitSetup
from replicate.results.tables import (
    add_stabilisation,
    Table1Mismatch,
    build_fit_quality,
    build_table1,
    build_table2,
    check_table1,
    stabilisation_order,
    write_fit_quality,
    write_table1,
    write_table2,
)

#: The set-up the search recovers (asserted by tests/reference/test_fit.py against the printed digits);
#: here it only feeds the table builders.
SETUP = FitSetup("discrete", 3.0, 600)


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def table1(repo_root):
    return build_table1(SETUP, 1.0, repo_root)


def test_table1_lists_every_published_coefficient_as_printed(table1, repo_root):
    published = _rows(repo_root / "data" / "published" / "table1_coefficients.csv")
    adopted = _rows(repo_root / "data" / "published" / "adopted_polynomial.csv")
    rows = table1[table1["source"] == "table"]
    assert len(rows) == len(published)
    assert list(rows["published"]) == [r["coefficient"] for r in published]
    assert list(table1.loc[table1["source"] == "adopted", "published"]) == [
        r["coefficient"] for r in adopted
    ]
    # `fitted`, `difference` and `deviation_units` against an independent least-squares fit
    # (numpy's lstsq on the 601-point grid of SETUP, the odd powers written out) and the printed
    # text's own last digit, not against each other
    x = np.linspace(-SETUP.half_width, SETUP.half_width, SETUP.n_intervals + 1)
    target = np.where(x > 1.0, x - 1.0, np.where(x < -1.0, x + 1.0, 0.0))
    for _, row in table1.iterrows():
        powers = np.arange(1, row["order"] + 1, 2)
        coeffs = np.linalg.lstsq(x[:, None] ** powers, target, rcond=None)[0]
        fitted = coeffs[list(powers).index(row["power"])]
        printed = float(row["published"])
        mantissa, _, exponent = row["published"].partition("e")
        unit = 10.0 ** (int(exponent or 0) - len(mantissa.partition(".")[2]))
        where = (row["source"], row["order"], row["power"])
        assert row["fitted"] == pytest.approx(fitted, abs=1e-12), where
        assert row["difference"] == pytest.approx(fitted - printed, abs=1e-12), where
        assert row["deviation_units"] == pytest.approx((fitted - printed) / unit, abs=1e-6), where
        assert abs(fitted - printed) <= 0.5 * unit * (1 + 1e-9), where  # rounds to the print
    assert table1["rounds_to_published"].all()
    assert (table1["deviation_units"].abs() <= 0.5).all()


def test_table1_files_and_check(tmp_path, repo_root):
    csv_path, md_path, ok_path = tmp_path / "t1.csv", tmp_path / "t1.md", tmp_path / "t1.ok"
    write_table1(SETUP, 1.0, csv_path, md_path, repo_root)
    assert "8.38e-6" in md_path.read_text()
    # the printed text survives the CSV round trip
    assert [r["published"] for r in _rows(csv_path)][:2] == ["0.17386", "0.06375"]
    check_table1(csv_path, ok_path)
    assert ok_path.read_text().startswith("all 18 coefficients round to the printed digits")


def test_table1_check_fails_with_a_clear_message(tmp_path, table1):
    bad = table1.copy()
    row = bad.index[(bad["order"] == 7) & (bad["power"] == 5) & (bad["source"] == "table")][0]
    bad.loc[row, ["fitted", "fitted_rounded", "rounds_to_published"]] = [-0.03670, "-0.03670",
                                                                           False]
    path = tmp_path / "bad.csv"
    bad.to_csv(path, index=False)
    with pytest.raises(Table1Mismatch, match=r"1 of 18 coefficients do not reproduce") as info:
        check_table1(path, tmp_path / "never.ok")
    assert "table order 7, x^5: fitted -0.0367 rounds to -0.03670, paper prints -0.03664" in str(
        info.value
    )
    assert not (tmp_path / "never.ok").exists()


def test_fit_quality_numbers_and_stabilisation(repo_root, tmp_path):
    quality = build_fit_quality(SETUP, 1.0, repo_root)
    assert list(quality["order"]) == [3, 5, 7, 9]
    x = np.linspace(-3.0, 3.0, 300001)
    for row in quality.itertuples():
        coeffs = build_table1(SETUP, 1.0, repo_root)
        coeffs = coeffs[(coeffs["source"] == "table") & (coeffs["order"] == row.order)]["fitted"]
        dev = odd_polynomial_values(x, coeffs.to_numpy()) - f_pl(x)
        # brute force on a fine grid (independent of the exact critical-point search)
        assert row.max_abs_deviation == pytest.approx(np.max(np.abs(dev)), rel=1e-6)
        assert row.rms_deviation == pytest.approx(np.sqrt(np.mean(dev**2)), rel=1e-4)
    # deviations decrease with the order
    assert quality["max_abs_deviation"].is_monotonic_decreasing
    # the paper's statement, checked by a number (our 5 % threshold)
    assert stabilisation_order(quality) == 7
    assert stabilisation_order(quality, "rms_deviation") == 7
    write_fit_quality(SETUP, 1.0, tmp_path / "q.csv", tmp_path / "q.md", repo_root)
    assert "Holds: yes" in (tmp_path / "q.md").read_text()


def test_stabilisation_order_on_synthetic_measures():
    def frame(values):
        q = pd.DataFrame({"order": [3, 5, 7, 9, 11], "max_abs_deviation": values})
        return add_stabilisation(q, "max_abs_deviation")

    assert stabilisation_order(frame([1.0, 0.5, 0.49, 0.489, 0.488])) == 5
    assert stabilisation_order(frame([1.0, 0.5, 0.25, 0.2, 0.199])) == 9
    assert stabilisation_order(frame([1.0, 0.99, 0.5, 0.49, 0.489])) == 7
    # the highest order is stabilised vacuously: a still-falling measure stabilises only there
    assert stabilisation_order(frame([1.0, 0.5, 0.25, 0.12, 0.06])) == 11


def test_table2_lists_every_parameter_from_the_case(tmp_path, repo_root, write_yaml,
                                                    paper_case_data):
    published = yaml.safe_load((repo_root / "data" / "published" / "parameters.yaml").read_text())
    data = paper_case_data
    data["published_overrides"] = {"xi33": 0.08}
    case = load_case(write_yaml(tmp_path / "variant.yaml", data), root=repo_root)
    table = build_table2(case)
    assert sorted(table["name"]) == sorted(case.parameters)
    assert table["name"].is_unique
    pub = table[table["group"] == "published"].set_index("name")
    assert list(pub.index) == list(published["parameters"])
    for name, entry in published["parameters"].items():
        assert pub.loc[name, "paper_value"] == entry["value"]
        assert pub.loc[name, "symbol"] == entry["symbol"]
    assert pub.loc["xi33", "value_used"] == 0.08 and pub.loc["xi33", "overridden"]
    assert not pub.drop("xi33")["overridden"].any()
    unstated = table[table["group"] == "unstated"].set_index("name")
    assert list(unstated.index) == list(data["unstated"])  # the second group, in file order
    for name, entry in data["unstated"].items():
        assert unstated.loc[name, "value_used"] == entry["value"]
        assert unstated.loc[name, "reason"] == entry["reason"]
    assert (table["group"].tolist().index("unstated")) == len(published["parameters"])
    write_table2(case, tmp_path / "t2.csv", tmp_path / "t2.md")
    md = (tmp_path / "t2.md").read_text()
    assert "## Not stated by the paper" in md and data["unstated"]["e_a"]["reason"] in md
