"""The settings of the two-parameter maps and the parameter values of each map.

``workflow/config.yaml``, ``resolutions.<resolution>.maps`` (schema and defaults in
``workflow/schemas/config.schema.yaml``, ``$defs/maps``): the Omega points of every row, the
largest number of simulated points one row job may hold, the orbit-continuation overrides of the
rows, and one *axis* per mapped parameter -- an unstated parameter of the case
(``unstated:`` in the case file) with its range ``start, stop, step`` and the sweep modes of its
rows. A row of the map is the case with that one parameter changed
(:mod:`replicate.results.maps.row`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from replicate.analysis.sweep import MODES

#: Parameters whose values repeat with this period: ``phi`` is a phase, so ``phi = start +
#: period`` is the row ``phi = start`` again and is left out of a range that reaches it.
PERIODIC = {"phi": 2.0 * math.pi}
#: decimals kept in a parameter value: ``start + k * step`` without the float round-off of k steps,
#: so that the same value is the same row (and file name) however the range was written
VALUE_DECIMALS = 12
#: the tolerance (relative to the step) within which the range's stop or the case's own value
#: counts as a grid value
ON_GRID = 1e-9
#: Most rows of one axis, counted before any value is made: a row is several jobs, and Snakemake
#: plans every job of every row at each parse (the full maps have 26 rows; a step of 1e-7 would
#: ask for millions and hang the parse)
MAX_AXIS_ROWS = 200


class MapSettingsError(ValueError):
    """An unusable ``maps`` setting; the message names the key and the value."""


@dataclass(frozen=True)
class Axis:
    """One mapped parameter: its values ``start, start + step, ...`` up to ``stop``; ``modes``
    the sweep modes of each row, ``orbits`` whether each row runs the bifurcation analysis."""

    parameter: str
    start: float
    stop: float
    step: float
    modes: tuple[str, ...]
    orbits: bool


@dataclass(frozen=True)
class MapSettings:
    """The ``maps`` settings (no defaults here: :meth:`from_mapping` takes them from the schema,
    ``$defs.maps`` and ``$defs.map_axis`` of workflow/schemas/config.schema.yaml)."""

    omega_points: int
    max_points_per_job: int
    continuation: Mapping
    axes: tuple[Axis, ...]
    enabled: bool

    @classmethod
    def from_mapping(cls, data: Mapping, key: str = "maps", root=None) -> "MapSettings":
        """From a ``maps`` block (``key`` names it in errors): every key it does not give, and
        every axis key an axis does not give, at the schema's default."""
        from replicate.settings.defaults import settings_defaults
        from replicate.settings.paths import workflow_root
        from replicate.settings.schema import load_schema

        data = {**settings_defaults("maps", root), **dict(data)}
        axis_schema = load_schema("config", workflow_root(root))["$defs"]["map_axis"]["properties"]
        axis_defaults = {k: v["default"] for k, v in axis_schema.items() if "default" in v}
        axes = []
        for name, raw in dict(data["axes"]).items():
            raw = {**axis_defaults, **dict(raw)}
            axes.append(Axis(
                parameter=str(name),
                start=float(raw["start"]),
                stop=float(raw["stop"]),
                step=float(raw["step"]),
                modes=tuple(raw["modes"]),
                orbits=bool(raw["orbits"]),
            ))
        settings = cls(
            omega_points=int(data["omega_points"]),
            max_points_per_job=int(data["max_points_per_job"]),
            continuation=dict(data["continuation"]),
            axes=tuple(axes),
            enabled=bool(data["enabled"]),
        )
        settings.check(key)
        return settings

    def axis(self, parameter: str) -> Axis:
        for axis in self.axes:
            if axis.parameter == parameter:
                return axis
        raise MapSettingsError(
            f"no map axis {parameter!r}; the axes are {', '.join(a.parameter for a in self.axes)}"
        )

    def check(self, key: str = "maps") -> None:
        """What the schema cannot check: ranges, steps, modes, the points one job holds."""
        if self.omega_points < 2:
            raise MapSettingsError(f"key `{key}.omega_points` must be >= 2, got {self.omega_points!r}")
        for axis in self.axes:
            where = f"{key}.axes.{axis.parameter}"
            axis_values(axis, where=where)
            bad = [m for m in axis.modes if m not in MODES]
            if bad or not axis.modes:
                raise MapSettingsError(
                    f"key `{where}.modes` must be a non-empty subset of {list(MODES)}, got "
                    f"{list(axis.modes)!r}"
                )
            points = points_per_job(self, axis)
            if points > self.max_points_per_job:
                raise MapSettingsError(
                    f"key `{where}`: one row job would simulate {points} points ({self.omega_points} "
                    f"Omega x {len(directions(axis.modes))} sweep(s) x 2 systems), more than "
                    f"`{key}.max_points_per_job` = {self.max_points_per_job}; lower "
                    f"`{key}.omega_points` or raise the limit"
                )

    def check_case(self, case, key: str = "maps") -> None:
        """Each axis must be an unstated parameter of ``case`` (``unstated:`` of its file)."""
        unstated = sorted(case.settings["unstated"])
        for axis in self.axes:
            if axis.parameter not in unstated:
                raise MapSettingsError(
                    f"key `{key}.axes` has parameter {axis.parameter!r}, which case "
                    f"{case.name!r} does not leave unstated; a map varies an unstated parameter: "
                    f"one of {', '.join(unstated)}"
                )


def directions(modes) -> tuple[str, ...]:
    """The sweeps (directions) a row of these modes runs per system."""
    out = ()
    if "independent" in modes:
        out += ("none",)
    if "continuation" in modes:
        out += ("up", "down")
    return out


def points_per_job(settings: MapSettings, axis: Axis) -> int:
    """Simulated points of one row job: Omega points x sweeps x the two systems."""
    return settings.omega_points * len(directions(axis.modes)) * 2


def axis_values(axis: Axis, case_value: float | None = None, where: str = "maps.axes") -> list[float]:
    """The parameter values of ``axis``: ``start + k step`` for k = 0, 1, ... up to ``stop``
    (the stop itself when it lies on the grid, except for a periodic parameter whose stop is its
    start again), plus ``case_value`` (the case's own value, so that the map holds the case's
    row) when it is not on the grid already. Raises :class:`MapSettingsError` naming the key for
    an empty or inverted range or a step that is not positive."""
    for name in ("start", "stop", "step"):
        value = getattr(axis, name)
        if not math.isfinite(value):
            raise MapSettingsError(f"key `{where}.{name}` must be a finite number, got {value!r}")
    if not axis.step > 0:
        raise MapSettingsError(f"key `{where}.step` must be > 0, got {axis.step!r}")
    if not axis.stop > axis.start:
        raise MapSettingsError(
            f"key `{where}.stop` must be > {where}.start ({axis.start!r}): the range is empty or "
            f"inverted, got {axis.stop!r}"
        )
    intervals = (axis.stop - axis.start) / axis.step
    if intervals >= MAX_AXIS_ROWS:  # counted, not built: also bounds a huge stop or tiny step
        raise MapSettingsError(
            f"key `{where}.step` has bad value {axis.step!r}: the range {axis.start!r}..{axis.stop!r} "
            f"would have {math.floor(intervals) + 1:.0f} rows, more than the {MAX_AXIS_ROWS} an axis "
            f"may have; use a step >= {(axis.stop - axis.start) / (MAX_AXIS_ROWS - 1):.3g}"
        )
    count = int(math.floor(intervals + ON_GRID)) + 1
    values = [round(axis.start + k * axis.step, VALUE_DECIMALS) for k in range(count)]
    period = PERIODIC.get(axis.parameter)
    if period is not None:
        values = [v for v in values if v < axis.start + period - ON_GRID * axis.step]
    if case_value is not None:
        case_value = round(float(case_value), VALUE_DECIMALS)
        if not any(abs(v - case_value) <= ON_GRID * axis.step for v in values):
            values = sorted(values + [case_value])
    return values


def value_name(value: float) -> str:
    """The file-name form of a parameter value (distinct for values ``VALUE_DECIMALS`` apart)."""
    text = np.format_float_positional(round(float(value), VALUE_DECIMALS), trim="-")
    return "0" if text == "-0" else text


def row_name(case_name: str, parameter: str, value: float) -> str:
    """The derived case of one map row: ``<case>/maps/<parameter>=<value>``."""
    return f"{case_name}/maps/{parameter}={value_name(value)}"
