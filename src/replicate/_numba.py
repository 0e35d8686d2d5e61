"""The one place where numba compile flags are set.

``fastmath`` stays off: it would let the compiler reorder floating-point sums, and the workflow
promises bitwise-identical results whatever the machine load or chunking.
"""

from numba import njit

JIT_OPTIONS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")


def jit(func=None, **overrides):
    """``numba.njit`` with the project's flags; usable as ``@jit`` or ``@jit(inline="always")``."""
    options = {**JIT_OPTIONS, **overrides}
    if func is None:
        return lambda f: njit(**options)(f)
    return njit(**options)(func)
