"""Compile the package's numba kernels into the on-disk cache (NUMBA_CACHE_DIR) once, before the
stages that use them start side by side: otherwise each of them (and each of the first parallel
jobs of a workflow run) compiles the same kernel at the same time, and only one result is kept.

What is compiled, and how (every kernel getter of the package, the 2-state kernel of each
backlash kind in a second process), is :mod:`replicate.study.kernels`, which the workflow's
``onstart`` hook runs as well on a cold cache. Here: the kinds of every named case
(``data/cases/*.yaml``) and a tabulated mesh force, the kind no named case uses but the
new-case tests do.

    python .ci/warm_numba_cache.py
"""

from __future__ import annotations

import sys
from pathlib import Path

from replicate.study.kernels import warm

if __name__ == "__main__":
    if sys.argv[1:]:
        print(f"usage: python .ci/warm_numba_cache.py (got {' '.join(sys.argv[1:])!r})")
        sys.exit(2)
    sys.exit(warm(sorted(Path("data/cases").glob("*.yaml")), tabulated=True))
