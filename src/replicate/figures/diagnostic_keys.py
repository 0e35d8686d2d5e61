"""The keys that name a case's diagnostics figures (their file names): which kinds of point are
picked automatically, and the key of a frequency the case lists. Apart from the figure module so
that the workflow can list its targets (and plan its windows' integrator) without importing
matplotlib."""

from __future__ import annotations

from typing import Mapping

#: key of a point chosen on the command line (``replicate point --figure``), not from a sweep
POINT_KEY = "point"
#: automatically picked kinds of point, in figure order; file names use these keys
AUTO_KINDS = ("period1", "period_n", "quasi_periodic", "chaotic")


def omega_key(omega: float) -> str:
    """File-name key of a case-listed frequency, e.g. ``omega1.25``."""
    return f"omega{float(omega):g}"


def figure_keys(listed_omegas) -> list[str]:
    """Every diagnostics figure key of a case: the four automatic kinds, then the listed Omega."""
    return [*AUTO_KINDS, *(omega_key(w) for w in listed_omegas)]


def window_integrator(resolution, settings: Mapping) -> dict:
    """The integrator of a diagnostics window (:func:`~replicate.analysis.diagnostics.
    simulate_window`): the tolerances of the sweep ``resolution`` its point comes from, and the
    ``method`` and ``state_bound`` of ``settings`` (``resolutions.<r>.diagnostics``)."""
    return {"rtol": resolution.rtol, "atol": resolution.atol, "method": settings["method"],
            "state_bound": settings["state_bound"]}
