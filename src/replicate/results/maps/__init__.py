"""Two-parameter maps (Omega x an unstated parameter) of motion class, largest Lyapunov exponent
and claim verdicts; docs/maps.md.

One algorithm per module: :mod:`.grid` (the settings and the parameter values of a map),
:mod:`.row` (one row of a map: a derived case run through the ordinary sweep, orbit, summary and
claims functions), :mod:`.table` (the rows gathered into one map table), :mod:`.verdicts` (claim
verdicts along the parameter) and :mod:`.conflicts` (where every decidable claim holds, else the
smallest set of claims that cannot hold together).
"""
