"""Interval-set algebra against pointwise membership (hypothesis)."""

from __future__ import annotations

import itertools
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from grasp2f import Interval, IntervalSet

DOM = (0.0, 100.0)
pairs = st.lists(st.tuples(st.integers(0, 100), st.integers(0, 100)), max_size=6)


def _set(p, tag):
    ivs = [Interval(float(min(a, b)), float(max(a, b)), (f"{tag}lo",), (f"{tag}hi",)) for a, b in p]
    return IntervalSet.from_intervals(ivs, DOM)


def _member(p, x):
    return any(min(a, b) <= x <= max(a, b) for a, b in p)


POINTS = [x / 4 for x in range(0, 401)]


@settings(max_examples=300, deadline=None)
@given(pairs, pairs)
def test_algebra_matches_membership(p, q):
    a, b = _set(p, "a"), _set(q, "b")
    for s in (a, b, a & b, a | b):
        ivs = s.intervals
        assert all(iv.lo <= iv.hi for iv in ivs)
        assert all(x.hi < y.lo for x, y in itertools.pairwise(ivs))  # sorted, disjoint, not touching
    for x in POINTS:
        assert a.contains(x) == _member(p, x)
        assert (a & b).contains(x) == (_member(p, x) and _member(q, x))
        assert (a | b).contains(x) == (_member(p, x) or _member(q, x))
        # the complement is the closure of the rest: it may share ends
        if not any(x in (iv.lo, iv.hi) for iv in a):
            assert a.complement().contains(x) == (not _member(p, x))
    assert (a & b).as_lists() == (b & a).as_lists()


def test_bindings_merge_at_coincident_ends():
    a = IntervalSet.from_intervals([Interval(1.0, 5.0, ("x",), ("x",))], DOM)
    b = IntervalSet.from_intervals([Interval(1.0 + 1e-12, 4.0, ("y",), ("y",))], DOM)
    c = a & b
    assert c.intervals[0].lo_binding == ("x", "y") and c.intervals[0].hi_binding == ("y",)


def test_unbounded_ends_serialise_as_null():
    s = IntervalSet.full((-math.inf, math.inf))
    assert s.as_lists() == [[None, None]]
    assert IntervalSet.empty(DOM).is_empty


def test_measure_and_component():
    s = IntervalSet.from_intervals([Interval(1.0, 3.0), Interval(5.0, 9.0)], DOM)
    assert s.measure() == 6.0 and s.component(6.0).lo == 5.0 and s.component(4.0) is None
