"""A maps axis is counted before it is built (issue 28): a step that would make more rows than an
axis may have is refused at once, naming the key, the count and the smallest allowed step."""

from __future__ import annotations

import pytest

from replicate.results.maps.grid import MAX_AXIS_ROWS, Axis, MapSettingsError, axis_values


def _axis(start, stop, step):
    return Axis("e_a", start, stop, step, ("independent",), False)


@pytest.mark.parametrize("step", [1e-7, 1e-300, 0.5 / MAX_AXIS_ROWS])
def test_too_many_rows_are_refused_before_any_value_is_made(step):
    with pytest.raises(MapSettingsError) as info:
        axis_values(_axis(0.1, 0.6, step), where="maps.axes.e_a")
    message = str(info.value)
    assert "key `maps.axes.e_a.step`" in message and f"the {MAX_AXIS_ROWS} an axis may have" in message


def test_the_largest_allowed_axis_is_built():
    values = axis_values(_axis(0.0, 1.0, 1.0 / (MAX_AXIS_ROWS - 1)))
    assert len(values) == MAX_AXIS_ROWS and values[0] == 0.0 and values[-1] == 1.0
