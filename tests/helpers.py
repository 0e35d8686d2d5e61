"""Small helpers shared by test modules of several layers (tests/unit, tests/workflow)."""

from __future__ import annotations

from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]

#: the ci profile's sweep lengths and tolerances (workflow/config.yaml), written out so the tests
#: that simulate sweep points with them do not move with the profile
CI_SWEEP_SETTINGS = dict(
    points=2, transient_periods=20, transient_min_time=2000.0, record_periods=128,
    record_min_periods=32, record_time=1000.0, lyapunov_periods=20, lyapunov_min_time=1200.0,
    lyapunov_periodic_time=300.0, lyapunov_periodic_blocks=4, lyapunov_blocks=10, rtol=1e-6,
    atol=1e-8)


def set_key(data: dict, dotted: str, value) -> dict:
    """Set ``data[a][b]... = value`` for ``dotted`` = "a.b..." (creating mappings); ``data``."""
    node = data
    *parents, last = dotted.split(".")
    for part in parents:
        node = node.setdefault(part, {})
    node[last] = value
    return data


def drop_key(data: dict, dotted: str) -> None:
    *parents, last = dotted.split(".")
    for part in parents:
        data = data[part]
    del data[last]


def assert_names_everything(message: str, *parts: str) -> None:
    for part in parts:
        assert part in message, f"{part!r} missing from the message:\n{message}"


def alias_bomb(levels: int = 10, width: int = 9) -> str:
    """YAML whose aliases expand to width**levels leaves (here 9**10, about 3.5e9)."""
    lines = [f"l0: &l0 [{', '.join(['lol'] * width)}]"]
    for k in range(1, levels + 1):
        lines.append(f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def claims_with(tmp_path, change):
    """claims.yaml with ``change(claims)`` applied to its list; (path, the changed claim's id)."""
    data = yaml.safe_load((REPO / "data" / "published" / "claims.yaml").read_text())
    claim_id = change(data["claims"])
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path, claim_id


def first_comparison(claims, **where):
    """The first claim whose predicate is one comparison of per-sweep terms (optionally matching
    ``where``: claim key -> value) and that comparison."""
    for raw in claims:
        pred = raw.get("predicate") or {}
        if "left" in pred and "metric" in pred["left"] and all(raw.get(k) == v for k, v in where.items()):
            return raw, pred
    raise AssertionError("no such claim")
