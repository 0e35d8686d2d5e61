"""Backwards-compatible name of the ODE engine, which now lives in :mod:`replicate.ode`.

Every public name of :mod:`replicate.ode` is re-exported here, so ``from replicate.integrate
import ...`` keeps working; new code imports from :mod:`replicate.ode`. The few private names that
:mod:`replicate.lyapunov` used to import from this module before the split are kept as aliases of
their public successors, for code written against the old module.
"""

from replicate._numba import jit  # noqa: F401  (was importable from here)
from replicate.ode import *  # noqa: F401,F403
from replicate.ode import __all__ as _ode_all
from replicate.ode import (
    CORE_FILES as _CORE_FILES,  # noqa: F401
    F8 as _F8,  # noqa: F401
    I8 as _I8,  # noqa: F401
    check_count as _check_count,  # noqa: F401
    check_options as _options,  # noqa: F401
    check_period as _period,  # noqa: F401
    require as _require,  # noqa: F401
)

__all__ = [*_ode_all, "jit"]
