"""One settings mapping on top of another (a case's ``extends``, a resolution's, ``--config``)."""

from __future__ import annotations

import copy
from typing import Mapping


def merge(base: Mapping, over: Mapping) -> dict:
    """``over`` on top of ``base``: mappings merge key by key, any other value replaces."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out
