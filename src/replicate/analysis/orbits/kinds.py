"""The kinds of bifurcation point a branch can carry (:mod:`.bifurcations` detects and locates
them). Apart, so that what only reads the tables (the orbit metrics, the sheets, the claims and
figure jobs) does not import the integrator and numba with the detection."""

FOLD = "fold"
BRANCH_POINT = "branch_point"
PERIOD_DOUBLING = "period_doubling"
NEIMARK_SACKER = "neimark_sacker"
GRAZING = "grazing"
BORDER_COLLISION = "border_collision"
KINDS = (FOLD, BRANCH_POINT, PERIOD_DOUBLING, NEIMARK_SACKER, GRAZING, BORDER_COLLISION)
