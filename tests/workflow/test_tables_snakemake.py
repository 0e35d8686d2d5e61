"""Table 1's check rule stops the workflow on a wrong digit (tests/unit/test_tables.py checks the
tables themselves)."""

from __future__ import annotations

import re


def test_check_rule_fails_the_workflow_on_a_wrong_digit(workflow_copy, snakemake):
    """Change one printed digit of Table 1 in a copy of the workflow: the search still finds the
    set-up, but the check rule must stop the workflow and name the coefficient."""
    published = workflow_copy / "data" / "published" / "table1_coefficients.csv"
    text = published.read_text()
    assert text.count("7,3,0.28330\n") == 1
    published.write_text(text.replace("7,3,0.28330\n", "7,3,0.28340\n"))
    result = snakemake(workflow_copy, "results/paper/tables/table1_check.ok")
    assert result.returncode != 0
    log = (workflow_copy / "logs" / "paper" / "table1_check.log").read_text()
    for out in (result.stdout, log):
        assert "1 of 18 coefficients do not reproduce the printed digits" in out
        assert re.search(
            r"table order 7, x\^3: fitted 0\.28330\d* rounds to 0\.28330, paper prints 0\.28340",
            out,
        )
    assert not (workflow_copy / "results" / "paper" / "tables" / "table1_check.ok").exists()
