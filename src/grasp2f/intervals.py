"""Closed intervals with labelled ends, and sorted disjoint unions of them.

An end's *binding* is the tuple of constraint names whose margin is zero
there; an empty tuple marks an end of the domain (θ → 0°/180°, α = 0°/360°,
F* = 0, ±∞).  Unbounded ends are ±inf (serialised as JSON null).
"""

from __future__ import annotations

__all__ = ["Interval", "IntervalSet"]

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from .checks import check_real
from .errors import ModelError


def _close(a: float, b: float, tol: float) -> bool:
    if a == b:
        return True
    if math.isinf(a) or math.isinf(b):
        return False
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _end(a: float, a_binding: tuple[str, ...], b: float, b_binding: tuple[str, ...], tol: float, *,
         larger: bool) -> tuple[float, tuple[str, ...]]:
    """The larger (``larger``) or smaller of two interval ends, with its binding.

    Ends within ``tol`` (relative, :func:`_close`) are one point: its binding is both (a's names first).
    """
    if _close(a, b, tol):
        return (max(a, b) if larger else min(a, b)), _merge(a_binding, b_binding)
    if (b > a) if larger else (b < a):
        return b, b_binding
    return a, a_binding


def _json_end(v: float) -> float | None:
    """An interval end for JSON: None for ±inf (null)."""
    return None if math.isinf(v) else float(v)


def _merge(a: tuple[str, ...], b: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(dict.fromkeys(a + b))


@dataclass(frozen=True)
class Interval:
    """The closed interval [lo, hi] (lo ≤ hi; lo = hi is a single point).

    ``lo`` and ``hi`` are real numbers (±inf for an unbounded end, nan refused);
    :class:`~grasp2f.ModelError` otherwise, or when lo > hi.
    """

    lo: float
    hi: float
    lo_binding: tuple[str, ...] = ()
    hi_binding: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        lo, hi = self.lo, self.hi
        if isinstance(lo, float) and isinstance(hi, float) and lo <= hi:  # the fast path (nan fails lo <= hi)
            return
        lo, hi = check_real(lo, "lo", finite=False), check_real(hi, "hi", finite=False)
        if not lo <= hi:
            raise ModelError(f"interval needs lo ≤ hi (got [{self.lo}, {self.hi}])")

    @property
    def width(self) -> float:
        return self.hi - self.lo

    def contains(self, x: float, tol: float = 0.0) -> bool:
        """Whether lo − tol ≤ x ≤ hi + tol."""
        return self.lo - tol <= x <= self.hi + tol


@dataclass(frozen=True)
class IntervalSet:
    """A sorted, disjoint union of closed intervals inside a closed domain.

    Parameters
    ----------
    intervals : tuple of Interval
        Normalised on construction with :meth:`union` semantics is *not*
        applied: build sets with :meth:`from_intervals` to sort and merge.
    domain : (float, float)
        The domain (−inf/inf allowed).
    tol : float
        Relative tolerance under which two ends count as the same point for
        their labels: the bindings are merged, default 1e-9.  It never
        changes what the set contains (two intervals a gap apart stay apart,
        ends that do not meet leave nothing between them).
    """

    intervals: tuple[Interval, ...]
    domain: tuple[float, float]
    tol: float = 1e-9

    # ----------------------------------------------------------------- build
    @classmethod
    def from_intervals(cls, intervals: Iterable[Interval], domain: tuple[float, float],
                       tol: float = 1e-9) -> IntervalSet:
        """Sort, clip to the domain and merge overlapping intervals."""
        lo_d, hi_d = domain
        items: list[Interval] = []
        for iv in intervals:
            lo, hi = max(iv.lo, lo_d), min(iv.hi, hi_d)
            if lo > hi:
                continue
            lb = iv.lo_binding if lo == iv.lo else ()
            hb = iv.hi_binding if hi == iv.hi else ()
            items.append(Interval(lo, hi, lb, hb))
        items.sort(key=lambda iv: (iv.lo, iv.hi))
        out: list[Interval] = []
        for iv in items:
            if out and iv.lo <= out[-1].hi:  # overlapping or touching; a gap, however small, stays a gap
                cur = out[-1]
                hi, hb = _end(cur.hi, cur.hi_binding, iv.hi, iv.hi_binding, tol, larger=True)
                lb = _merge(cur.lo_binding, iv.lo_binding) if _close(cur.lo, iv.lo, tol) else cur.lo_binding
                out[-1] = Interval(cur.lo, hi, lb, hb)
            else:
                out.append(iv)
        return cls(tuple(out), (lo_d, hi_d), tol)

    @classmethod
    def full(cls, domain: tuple[float, float], tol: float = 1e-9) -> IntervalSet:
        """The whole domain, with unlabelled (domain) ends."""
        lo, hi = domain
        return cls((Interval(lo, hi),), (lo, hi), tol)

    @classmethod
    def empty(cls, domain: tuple[float, float], tol: float = 1e-9) -> IntervalSet:
        lo, hi = domain
        return cls((), (lo, hi), tol)

    # ------------------------------------------------------------ set algebra
    def intersection(self, other: IntervalSet) -> IntervalSet:
        """Points in both sets; coincident ends merge their bindings."""
        tol = max(self.tol, other.tol)
        a, b = self.intervals, other.intervals
        i = j = 0
        out: list[Interval] = []
        while i < len(a) and j < len(b):
            x, y = a[i], b[j]
            lo, lb = _end(x.lo, x.lo_binding, y.lo, y.lo_binding, tol, larger=True)
            hi, hb = _end(x.hi, x.hi_binding, y.hi, y.hi_binding, tol, larger=False)
            if lo <= hi:  # ends that do not meet, however close, leave nothing between them
                out.append(Interval(lo, hi, lb, hb))
            if x.hi < y.hi:
                i += 1
            else:
                j += 1
        dom = (max(self.domain[0], other.domain[0]), min(self.domain[1], other.domain[1]))
        return IntervalSet.from_intervals(out, dom, tol)

    __and__ = intersection

    def union(self, other: IntervalSet) -> IntervalSet:
        dom = (min(self.domain[0], other.domain[0]), max(self.domain[1], other.domain[1]))
        return IntervalSet.from_intervals(self.intervals + other.intervals, dom, max(self.tol, other.tol))

    __or__ = union

    def complement(self) -> IntervalSet:
        """The closure of the domain minus this set (ends are shared)."""
        lo_d, hi_d = self.domain
        out: list[Interval] = []
        cur = lo_d
        cur_b: tuple[str, ...] = ()
        for iv in self.intervals:
            if iv.lo > cur:
                out.append(Interval(cur, iv.lo, cur_b, iv.lo_binding))
            cur, cur_b = iv.hi, iv.hi_binding
        if cur < hi_d:
            out.append(Interval(cur, hi_d, cur_b, ()))
        return IntervalSet(tuple(out), self.domain, self.tol)

    # --------------------------------------------------------------- queries
    def __iter__(self) -> Iterator[Interval]:
        return iter(self.intervals)

    def __len__(self) -> int:
        return len(self.intervals)

    @property
    def is_empty(self) -> bool:
        return not self.intervals

    def contains(self, x: float, tol: float = 0.0) -> bool:
        return any(iv.contains(x, tol) for iv in self.intervals)

    def component(self, x: float, tol: float = 0.0) -> Interval | None:
        """The interval holding ``x``, or None."""
        for iv in self.intervals:
            if iv.contains(x, tol):
                return iv
        return None

    def measure(self) -> float:
        return sum(iv.width for iv in self.intervals)

    def ends(self) -> list[float]:
        return [e for iv in self.intervals for e in (iv.lo, iv.hi)]

    def as_lists(self) -> list[list[float | None]]:
        """``[[lo, hi], ...]`` with infinite ends as None (JSON null)."""
        return [[_json_end(iv.lo), _json_end(iv.hi)] for iv in self.intervals]
