"""The paper's parameter table, ``data/published/parameters.yaml``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from replicate.settings.paths import workflow_root
from replicate.settings.strict_yaml import load_yaml


@dataclass(frozen=True)
class PublishedParameter:
    name: str
    value: float
    symbol: str
    description: str


def load_published_parameters(root: str | Path | None = None) -> dict[str, PublishedParameter]:
    """The paper's parameter table, from ``data/published/parameters.yaml``."""
    path = workflow_root(root) / "data" / "published" / "parameters.yaml"
    raw = load_yaml(path)["parameters"]
    return {
        name: PublishedParameter(name, float(p["value"]), p["symbol"], p["description"])
        for name, p in raw.items()
    }
