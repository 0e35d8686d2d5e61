"""The keys that name a case's diagnostics figures (their file names): which kinds of point are
picked automatically, and the key of a frequency the case lists. Apart from the figure module so
that the workflow can list its targets without importing matplotlib."""

from __future__ import annotations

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
