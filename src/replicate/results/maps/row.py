"""One row of a two-parameter map: the case with one unstated parameter changed (its case data and
its sweep settings here), run through the steps of a case by
:func:`replicate.study.pipeline.run_map_row`.

A row *is* a derived case (named ``<case>/maps/<parameter>=<value>``, its case file written next
to its results like a robustness variant's): its sweeps are
:func:`replicate.analysis.sweep.run_independent_chunk` (one chunk holding every point: a chunk's
points do not depend on the chunk count) and :func:`replicate.analysis.sweep.run_continuation`,
gathered by :func:`replicate.analysis.sweep.gather_sweep`; its orbits (when the axis asks for them)
are :func:`replicate.analysis.orbits.tracing.run_case_study`; its summary is
:func:`replicate.results.summary.write_summary` and its verdicts
:func:`replicate.results.claims.write_report`. There is no second code path: the row only runs these
in one process instead of one Snakemake job each (a job per step would cost a process start, imports
and the compiled-code cache load per step, which is most of a short row's time), and writes what
they write under the row's directory.
"""

from __future__ import annotations

from dataclasses import replace

from replicate.analysis.sweep import SweepResolution
from replicate.results.maps.grid import value_name
from replicate.results.robustness import Variant, variant_case_data


def row_resolution(resolution: SweepResolution, omega_points: int, modes) -> SweepResolution:
    """The resolution's sweep settings (every length and tolerance as the case's own sweeps) on
    the map's Omega grid, in one chunk, with the axis's modes."""
    return replace(resolution, points=int(omega_points), chunks=1, modes=tuple(modes))


def row_case_data(case, parameter: str, value: float) -> dict:
    """The case-file content of the row: ``case`` with the unstated ``parameter`` = ``value``
    (the derived-case builder of the robustness variants, :func:`variant_case_data`)."""
    data = variant_case_data(case, Variant(f"{parameter}={value_name(value)}", {parameter: float(value)}))
    data["description"] = (
        f"Map row of case '{case.name}': {parameter} = {value_name(value)} "
        f"(case: {case.parameters[parameter]:g}), everything else as the case"
    )
    old = case.settings["unstated"][parameter]
    data["unstated"][parameter]["reason"] = (
        f"map row of case '{case.name}' (its value {old['value']:g}: {old['reason']})"
    )
    return data
