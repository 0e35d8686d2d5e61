"""The orbit's extrema as the grazing detection pairs them (``replicate.analysis.orbits.grazing``)
and the curve check's matching of located points with curve crossings, on hand-built data whose
answer is known."""

from __future__ import annotations

import numpy as np

from replicate.analysis.orbits.gear_curves import _checked, _same
from replicate.analysis.orbits.grazing import OrbitExtrema, cyclic_offset

SPAN = 10.0
#: max, min, max, min at times 1, 3, 6, 9.9 of a periodic orbit of span 10
TIMES = np.array([1.0, 3.0, 6.0, 9.9])
VALUES = np.array([1.2, 0.9, 1.05, 0.7])


def test_extrema_alternate_and_count_the_crossings_between_them():
    e = OrbitExtrema(TIMES, VALUES, SPAN)
    assert e.is_maximum.tolist() == [True, False, True, False]
    # D > 1 around the maxima 1.2 and 1.05: two excursions, four crossings of D = 1
    assert e.crossings(1.0) == 4
    # at 0.85 only the minimum 0.7 lies below: one excursion above, two crossings
    assert e.crossings(0.85) == 2
    assert e.crossings(1.5) == 0


def test_pairing_follows_the_extrema_across_the_end_of_the_period():
    a = OrbitExtrema(TIMES, VALUES, SPAN)
    # the same orbit a little later: the last minimum (9.9) moved past the section to 0.1 and
    # now comes first; every time moves by 0.2 (the cyclic shift that moves them least)
    later = OrbitExtrema(np.array([0.1, 1.2, 3.2, 6.2]), np.array([0.7, 1.2, 0.9, 1.05]), SPAN)
    index = a.matched(later)
    assert index.tolist() == [1, 2, 3, 0]
    assert np.allclose(cyclic_offset(later.times[index] - a.times, SPAN), 0.2)
    # a pair born between them: no pairing
    born = OrbitExtrema(np.array([1.0, 3.0, 4.0, 4.5, 6.0, 9.9]),
                        np.array([1.2, 0.9, 1.0, 0.95, 1.05, 0.7]), SPAN)
    assert a.matched(born) is None
    # the nearest maximum to t = 9.5 is the one at 1.0 (0.5 across the end of the period)
    assert a.nearest(9.5, True) == 0
    assert a.nearest(9.5, False) == 3


def test_a_fold_or_doubling_that_jumped_across_minus_or_plus_one_matches_the_grazing_curve():
    crossing = {"kind": "grazing", "period": 2, "flank": "-b"}
    smooth = _checked("period_doubling", 2, float("nan"), 0.8, True, complex(-1.00001, 0.0),
                      np.zeros(2))
    jumped = _checked("period_doubling", 2, float("nan"), 0.8, True, complex(-1.04, 0.0),
                      np.zeros(2))
    assert not smooth["at_grazing"] and jumped["at_grazing"]
    assert not _same(smooth, crossing) and _same(jumped, crossing)
    assert _same(smooth, {"kind": "period_doubling", "period": 2, "flank": ""})
    assert not _same(jumped, {**crossing, "period": 1})
    # a table without multiplier columns (NaN) is never taken for a jump
    unknown = _checked("fold", 1, "", 0.5, True, complex(float("nan"), 0.0), np.zeros(2))
    assert not unknown["at_grazing"]
