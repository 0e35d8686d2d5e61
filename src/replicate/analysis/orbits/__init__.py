"""Periodic orbits of periodically forced vector fields: shooting, Floquet multipliers,
pseudo-arclength continuation in the forcing frequency, bifurcation detection and location,
and basins of attraction.

One algorithm per module:

* :mod:`.shooting`       -- period-n orbits as fixed points of the n-fold stroboscopic map
  (Newton's method with the monodromy matrix from the variational equations);
* :mod:`.floquet`        -- multipliers of an orbit, the gear model's exact block structure
  (two mesh multipliers plus four axial ones in closed form), stability, test functions;
* :mod:`.continuation`   -- pseudo-arclength predictor-corrector continuation with step control;
* :mod:`.bifurcations`   -- detection and location of folds, period doublings, Neimark-Sacker
  points and grazing/border collisions along a branch, and branch switching at a doubling;
* :mod:`.basins`         -- basins of attraction over a grid of initial conditions;
* :mod:`.tracing`        -- the gear-model study of a case: seeding from the sweeps, all branches,
  the tables the workflow writes.

Everything up to :mod:`.bifurcations` works for any :class:`~replicate.ode.VectorField`
with a forcing period; only :mod:`.tracing` knows the gear model.
"""
