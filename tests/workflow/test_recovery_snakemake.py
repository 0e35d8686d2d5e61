"""Recovery does not depend on the inputs being valid (issue 28): `snakemake --unlock` reads no
case file and no setting, so it works while a case file is broken, and the same directory's next
plan still refuses that file by name."""

from __future__ import annotations

from conftest import run_snakemake


def test_unlock_works_while_a_case_file_is_invalid(workflow_copy):
    case = workflow_copy / "data" / "cases" / "paper.yaml"
    case.write_text(case.read_text() + "\nnot_a_key: 1\n")
    lock = workflow_copy / ".snakemake" / "locks"
    lock.mkdir(parents=True)
    (lock / "0.input.lock").write_text("stale lock of a killed run\n")
    unlock = run_snakemake(workflow_copy, extra=("--unlock",), timeout=300)
    assert unlock.returncode == 0, unlock.stdout
    assert not (lock.exists() and any(lock.iterdir())), "the stale lock is still there"
    plan = run_snakemake(workflow_copy, "all", dry_run=True, timeout=300)
    assert plan.returncode != 0
    assert str(case.name) in plan.stdout and "not_a_key" in plan.stdout, plan.stdout
