"""A job that only reads tables and draws (a figure, a table, a report) does not import the
integrator, the model or numba: they cost about 0.2-0.3 CPU s of such a job's 1.3 s, over a
hundred jobs per ci run. Checked in a fresh interpreter, module by module."""

from __future__ import annotations

import subprocess
import sys

#: the modules the light jobs import (replicate.study.jobs imports them on first use)
LIGHT = (
    "replicate.study.jobs",
    "replicate.figures.lle",
    "replicate.figures.bifurcation",
    "replicate.figures.comparison",
    "replicate.figures.continuation",
    "replicate.figures.basins",
    "replicate.figures.maps",
    "replicate.figures.claims_map",
    "replicate.figures.claims_robustness",
    "replicate.figures.decomposition",
    "replicate.figures.diagnostics",
    "replicate.figures.curves",
    "replicate.results.maps.table",
    "replicate.results.summary",
    "replicate.results.claims",
    "replicate.results.robustness",
)
HEAVY = ("numba", "scipy", "replicate.ode", "replicate.physics.model")

SCRIPT = """
import importlib, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
    heavy = [m for m in {heavy!r} if m in sys.modules]
    if heavy:
        print(name, "imports", ", ".join(heavy))
        sys.exit(1)
"""


def test_the_light_jobs_modules_import_no_integrator_model_or_numba():
    run = subprocess.run([sys.executable, "-c", SCRIPT.format(heavy=HEAVY), *LIGHT],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
