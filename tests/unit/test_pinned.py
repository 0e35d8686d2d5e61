"""The check of the ``ci``-resolution verdicts against their pin (``replicate.results.pinned``), on
constructed reports; the real comparison runs in ``.ci/run`` after the workflow stage."""

from __future__ import annotations

import json

import pandas as pd
import pytest
import yaml

from replicate.results import pinned as P
from replicate.results.claims import VERDICTS
from replicate.study.load import load_workflow_config
from conftest import REPO


def write_run(tmp_path, verdicts: dict[str, str], points: int = 200):
    report = tmp_path / "claims_report.json"
    report.write_text(json.dumps({"claims": [{"id": k, "verdict": v} for k, v in verdicts.items()]}))
    summary = tmp_path / "comparison_summary.csv"
    pd.DataFrame({"branch": ["independent"], "metric": ["n_points"], "A": [points], "B": [points], "A_vs_B": [float("nan")]}).to_csv(
        summary, index=False
    )
    return report, summary


def run(tmp_path, *args):
    return P.main(["--root", str(tmp_path), "--pin", str(tmp_path / "pin.yaml"), *args])


def test_repin_then_check_passes_and_a_flip_fails_naming_the_claim(tmp_path, capsys):
    write_run(tmp_path, {"a": "HOLDS", "b": "DOES NOT HOLD"})
    args = ("--report", str(tmp_path / "claims_report.json"), "--summary", str(tmp_path / "comparison_summary.csv"))
    assert run(tmp_path, *args) == 2  # no pin yet
    assert run(tmp_path, "--repin", *args) == 2  # a re-pin needs a reason
    assert "--reason" in capsys.readouterr().err
    assert run(tmp_path, "--repin", "--reason", "first pin", *args) == 0
    pin = yaml.safe_load((tmp_path / "pin.yaml").read_text())
    assert pin["verdicts"] == {"a": "HOLDS", "b": "DOES NOT HOLD"} and pin["points"] == 200
    assert [h["reason"] for h in pin["history"]] == ["first pin"]
    assert run(tmp_path, *args) == 0
    capsys.readouterr()

    write_run(tmp_path, {"a": "HOLDS", "b": "HOLDS", "c": "NOT EVALUABLE"})
    assert run(tmp_path, *args) == 1
    err = capsys.readouterr().err
    assert "b: pinned DOES NOT HOLD, now HOLDS" in err
    assert "c: new claim, now NOT EVALUABLE" in err
    assert "a:" not in err and "--repin --reason" in err

    write_run(tmp_path, {"b": "HOLDS"})
    assert run(tmp_path, *args) == 1
    assert "a: pinned HOLDS, no longer in the report" in capsys.readouterr().err

    # the re-pin keeps the history and records what changed
    assert run(tmp_path, "--repin", "--reason", "b flipped on purpose", *args) == 0
    pin = yaml.safe_load((tmp_path / "pin.yaml").read_text())
    assert pin["verdicts"] == {"b": "HOLDS"}
    assert [h["reason"] for h in pin["history"]] == ["first pin", "b flipped on purpose"]
    assert pin["history"][-1]["changed"] == ["b: pinned DOES NOT HOLD, now HOLDS", "a: pinned HOLDS, no longer in the report"]


def test_a_run_of_another_resolution_is_refused(tmp_path, capsys):
    report, summary = write_run(tmp_path, {"a": "HOLDS"})
    P.repin(tmp_path, tmp_path / "pin.yaml", report, summary, "pin")
    write_run(tmp_path, {"a": "HOLDS"}, points=2000)
    with pytest.raises(P.PinError, match="has 2000 Omega points per sweep.*with 200"):
        P.check(tmp_path / "pin.yaml", report, summary)
    write_run(tmp_path, {"a": "HOLDS"})
    assert P.check(tmp_path / "pin.yaml", report, summary) == []
    with pytest.raises(P.PinError, match="no claims report"):
        P.check(tmp_path / "pin.yaml", tmp_path / "missing.json", summary)


def test_the_committed_pin_is_a_ci_resolution_pin():
    pin = P.load_pin(REPO / P.PIN)
    config = load_workflow_config(root=REPO)
    assert pin["resolution"] == P.RESOLUTION
    # the pin describes the current ci resolution (a change of it needs a re-pin)
    assert pin["points"] == config["resolutions"][P.RESOLUTION]["sweep"]["points"]
    assert set(pin["verdicts"].values()) <= set(VERDICTS)
    assert all(h["reason"].strip() and h["commit"] for h in pin["history"])


# -- the pin's `resolution` key (formerly `profile`, as the workflow setting) -------------------


def test_a_repin_writes_the_resolution_key_and_the_committed_pins_use_it(tmp_path):
    report, summary = write_run(tmp_path, {"a": "HOLDS"})
    P.repin(tmp_path, tmp_path / "pin.yaml", report, summary, "pin")
    written = yaml.safe_load((tmp_path / "pin.yaml").read_text())
    assert written["resolution"] == "ci" and "profile" not in written
    # read as text, not through the code under test
    ci = yaml.safe_load((REPO / P.PIN).read_text())
    paper = yaml.safe_load((REPO / "tests" / "data" / "claims" / "paper_verdicts.yaml").read_text())
    assert ci["resolution"] == "ci" and "profile" not in ci
    assert paper["provenance"]["resolution"] == "paper" and "profile" not in paper["provenance"]


def _old_pin(tmp_path, resolution="ci"):
    report, summary = write_run(tmp_path, {"a": "HOLDS"})
    P.repin(tmp_path, tmp_path / "pin.yaml", report, summary, "pin")
    pin = yaml.safe_load((tmp_path / "pin.yaml").read_text())
    pin = {"profile": pin.pop("resolution"), **pin}
    if resolution != "ci":
        pin["resolution"] = resolution
    (tmp_path / "pin.yaml").write_text(yaml.safe_dump(pin, sort_keys=False))
    return report, summary


def test_a_pin_with_the_old_profile_key_is_read_with_one_deprecation_message(tmp_path):
    report, summary = _old_pin(tmp_path)
    path = tmp_path / "pin.yaml"
    with pytest.warns(FutureWarning) as caught:
        assert P.load_pin(path)["resolution"] == "ci"
        assert P.check(path, report, summary) == []  # read again: no second message
    messages = [str(w.message) for w in caught if issubclass(w.category, FutureWarning)]
    assert len(messages) == 1
    assert str(path) in messages[0] and "`profile` is deprecated" in messages[0]
    assert "`resolution`" in messages[0]
    # a re-pin rewrites it with the new key
    P.repin(tmp_path, path, report, summary, "again")
    written = yaml.safe_load(path.read_text())
    assert written["resolution"] == "ci" and "profile" not in written
    assert [h["reason"] for h in written["history"]] == ["pin", "again"]


def test_a_pin_giving_both_keys_differently_is_refused(tmp_path):
    _old_pin(tmp_path, resolution="paper")
    with pytest.raises(P.PinError, match=r"`profile` \(the old name of `resolution`\) has value "
                                         r"'ci', but `resolution` is 'paper'"):
        P.load_pin(tmp_path / "pin.yaml")


def test_the_cli_reads_an_old_paper_pin_provenance(tmp_path):
    from replicate.cli import load_pin

    data = yaml.safe_load((REPO / "tests" / "data" / "claims" / "paper_verdicts.yaml").read_text())
    data["provenance"]["profile"] = data["provenance"].pop("resolution")
    path = tmp_path / "paper_verdicts.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.warns(FutureWarning, match="`provenance`: key `profile` is deprecated"):
        pin = load_pin(path)
    assert pin["provenance"]["resolution"] == "paper" and "profile" not in pin["provenance"]
