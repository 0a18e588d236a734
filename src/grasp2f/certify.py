"""One verdict for every answer: the ends of a reported set hold where ``evaluate`` says they hold.

Every set grasp2f reports — θ-ranges, squeeze intervals, α/F*/M* bands,
squeeze windows, speed factors — is computed in closed form or by root
refinement, in floating point.  At an end the true margin is zero, so the
computed one is zero to rounding, of either sign, and two computations of
it (the set's and :func:`grasp2f.evaluate`'s) may disagree on that sign.
A user reads an end as "safe up to here", so grasp2f settles it:

    every reported set is closed, and every end of it — a one-point set
    included — passes the verdict of :func:`grasp2f.evaluate` (the rows of
    :func:`~grasp2f.constraints.row_values`); an end where the verdict
    fails moves inward to the nearest point where it holds, and a set
    with no such point is not reported.

The search (:func:`settle`) is exact in the sense that matters: the point it
returns holds by the verdict itself (no allowance), and the point it passed
on the way fails, so an end moves by no more than the width of the
verdict's own rounding (a few units in the last place), far inside the
1e-9 relative the answers are quoted to.
"""

from __future__ import annotations

__all__ = ["MAX_STEPS", "settle", "certify_sets", "certify_groups"]

from collections.abc import Callable, Sequence

import numpy as np

from .errors import ModelError
from .intervals import Interval, IntervalSet

MAX_STEPS = 1100
"""Largest number of doubling steps, then of bisection steps, of :func:`settle`.

A step starts at one unit in the last place of the end (at least 2⁻⁵² of
max(1, |x|)) and doubles, so 1100 steps cover the whole float range (2⁻¹⁰⁷⁴
to 2¹⁰²⁴); bisection halves a bracket, so 1100 steps end at adjacent floats
from any bracket.  In practice an end moves by a few ulps: 1–3 steps.
"""


GROW = 4
"""Ulps an end that holds may move outward (:func:`settle`'s ``grow``): the outermost holding float near the root."""


def settle(x, toward, holds: Callable[[np.ndarray, np.ndarray], np.ndarray], *,
           max_steps: int = MAX_STEPS, beyond=None, grow: int = GROW) -> np.ndarray:
    """For each end x_i, the point nearest x_i on the way to ``toward_i`` where the verdict holds.

    Parameters
    ----------
    x, toward : array_like of float, shape (n,)
        The ends and, for each, the other end of its interval (it bounds the
        search: the point returned lies between x_i and toward_i, both
        included); ``toward`` may be ±inf.
    holds : callable
        ``holds(index, points)`` → bool array: the verdict at ``points[j]``
        for end ``index[j]`` (index into x).  Called with every end at once,
        then with the ends still searching.
    max_steps : int
        At most this many doubling steps, then bisection steps
        (:data:`MAX_STEPS` covers the float range).
    beyond : array_like of float, shape (n,), or None
        Where an end that holds may move outward, away from toward_i, up to
        (the domain's end; None: it stays).  It moves one float at a time
        while the verdict holds, at most ``grow`` floats: an end computed an
        ulp inside the verdict's boundary (90.00000000000001° where 90° holds)
        becomes the boundary.
    grow : int
        At most this many outward floats (default :data:`GROW`).

    Returns
    -------
    ndarray, shape (n,)
        x_i itself where it holds (or the outermost holding float within
        ``grow`` steps outward); else the nearest holding point found
        (doubling steps from x_i, then bisection between the last failing and
        the first holding point down to adjacent floats); nan where no point
        up to toward_i holds.
    """
    if not (isinstance(max_steps, (int, np.integer)) and not isinstance(max_steps, bool) and max_steps >= 1):
        raise ModelError(f"max_steps must be an integer ≥ 1 (got {max_steps!r})")
    x = np.asarray(x, float).reshape(-1).copy()
    t = np.asarray(toward, float).reshape(-1)
    n = len(x)
    out = np.full(n, np.nan)
    if not n:
        return out
    idx = np.arange(n)
    ok = np.asarray(holds(idx, x), bool)
    out[ok] = x[ok]
    if beyond is not None and grow > 0:
        _grow(out, np.nonzero(ok)[0], np.asarray(beyond, float).reshape(-1), holds, grow)
    todo = np.nonzero(~ok & (t != x))[0]
    if not len(todo):
        return out
    fail = x[todo].copy()
    direction = np.sign(t[todo] - fail)
    step = np.maximum(np.spacing(np.abs(fail)), 2.0**-52 * np.maximum(1.0, np.abs(fail)))
    found = np.full(len(todo), np.nan)
    active = np.ones(len(todo), bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(max_steps):  # doubling steps from the failing end
            a = np.nonzero(active)[0]
            if not len(a):
                break
            cand = fail[a] + direction[a] * step[a]
            target = t[todo[a]]
            past = ~((cand - target) * direction[a] < 0)  # at or past the other end (or overflowed)
            cand = np.where(past, target, cand)
            h = np.asarray(holds(todo[a], cand), bool)
            found[a[h]] = cand[h]
            active[a[h]] = False
            fail[a[~h]] = cand[~h]
            active[a[~h & past]] = False  # the other end fails too: nothing holds on the way
            step[a] *= 2.0
        b = np.nonzero(np.isfinite(found))[0]
        for _ in range(max_steps):  # bisection between the last failing and the first holding point
            if not len(b):
                break
            mid = fail[b] + (found[b] - fail[b]) / 2.0
            inner = (mid != fail[b]) & (mid != found[b])
            b, mid = b[inner], mid[inner]
            if not len(b):
                break
            h = np.asarray(holds(todo[b], mid), bool)
            found[b[h]] = mid[h]
            fail[b[~h]] = mid[~h]
    out[todo] = found
    return out


def _grow(out: np.ndarray, g: np.ndarray, beyond: np.ndarray, holds, grow: int) -> None:
    """Move the holding ends ``out[g]`` outward, toward ``beyond`` (not past it), a float at a time.

    An end at 0 (or subnormal) stays: its next floats are rounding dust, not a boundary.
    """
    g = g[~np.isnan(beyond[g]) & (beyond[g] != out[g]) & (np.abs(out[g]) >= np.finfo(float).tiny)]
    for _ in range(grow):
        if not len(g):
            return
        outward = np.where(beyond[g] > out[g], np.inf, -np.inf)
        cand = np.nextafter(out[g], outward)
        room = np.where(outward > 0, cand <= beyond[g], cand >= beyond[g])
        g, cand = g[room], cand[room]
        if not len(g):
            return
        h = np.asarray(holds(g, cand), bool)
        out[g[h]] = cand[h]
        g = g[h]


def certify_sets(sets: Sequence[IntervalSet], holds: Callable[[np.ndarray, np.ndarray], np.ndarray], *,
                 checked_at: Callable[[float], float] | None = None,
                 failing: Callable[[int, float], tuple[str, ...]] | None = None,
                 max_steps: int = MAX_STEPS, grow: int = GROW) -> list[IntervalSet]:
    """Each set with every end settled by the verdict (:func:`settle`); intervals with no holding point dropped.

    Parameters
    ----------
    sets : sequence of IntervalSet
        The sets to certify; set s's ends are checked with ``holds`` keyed s.
    holds : callable
        ``holds(keys, points)`` → bool array: the verdict at ``points[j]``
        for set ``keys[j]``.
    checked_at : callable or None
        Where an end is checked: ``checked_at(end)`` → the point evaluated,
        or nan for an end that is not a point of the set (an unbounded end,
        or the open θ-domain's 0°/180° reported for the search edge, which
        is then checked at the edge).  Default: the end itself, infinite
        ends skipped.
    failing : callable or None
        ``failing(key, point)`` → the names of the constraints that fail at
        ``point`` for set ``key``: the binding of a domain end that had to
        move (it is no longer the domain's end).  Default: keep the label.
    max_steps, grow : int
        As in :func:`settle` (a set that is an intersection of certified sets
        takes ``grow=0``: it must not grow past them).

    Returns
    -------
    list of IntervalSet
        Same domains and tolerances; an end keeps its binding labels (it
        moved by rounding only), but for a moved domain end (see ``failing``).
    """
    def point(x: float) -> float:
        return checked_at(x) if checked_at is not None else (x if np.isfinite(x) else np.nan)

    ends: list[tuple[int, int, int, float, float, float]] = []  # (set, interval, side 0/1, point, toward, beyond)
    for s, iset in enumerate(sets):
        for i, iv in enumerate(iset.intervals):
            for side, (e, other, bound) in enumerate(((iv.lo, iv.hi, iv.lo_binding), (iv.hi, iv.lo, iv.hi_binding))):
                p, q = point(e), point(other)
                if np.isnan(p):
                    continue
                if np.isnan(q):
                    q = np.inf if side == 0 else -np.inf
                edge = point(iset.domain[side])  # a real end (one with a binding) may grow up to the domain's end
                beyond = (-np.inf if side == 0 else np.inf) if np.isnan(edge) else edge
                ends.append((s, i, side, float(p), float(q), float(beyond) if bound else float(p)))
    if not ends:
        return list(sets)
    keys = np.array([e[0] for e in ends])
    pts = np.array([e[3] for e in ends])
    tow = np.array([e[4] for e in ends])
    got = settle(pts, tow, lambda j, x: holds(keys[j], x), max_steps=max_steps,
                 beyond=np.array([e[5] for e in ends]), grow=grow)
    moved: dict[tuple[int, int, int], float] = {}
    for (s, i, side, p, _, _), g in zip(ends, got):
        if not g == p:  # moved, or nan
            moved[(s, i, side)] = float(g)
    out = []
    for s, iset in enumerate(sets):
        ivs: list[Interval] = []
        for i, iv in enumerate(iset.intervals):
            lo, hi, lb, hb = iv.lo, iv.hi, iv.lo_binding, iv.hi_binding
            if (s, i, 0) in moved:
                lb = lb or (failing(s, checked_at(lo) if checked_at else lo) if failing else ())
                lo = moved[(s, i, 0)]
            if (s, i, 1) in moved:
                hb = hb or (failing(s, checked_at(hi) if checked_at else hi) if failing else ())
                hi = moved[(s, i, 1)]
            if np.isnan(lo) or np.isnan(hi) or not lo <= hi:
                continue  # no point of it holds: not an answer
            if ivs and lo <= ivs[-1].hi:  # grown shut: every float of the gap was checked and holds
                lo, lb = ivs[-1].lo, ivs[-1].lo_binding
                ivs.pop()
            ivs.append(Interval(lo, hi, lb, hb))
        out.append(IntervalSet(tuple(ivs), iset.domain, iset.tol))
    return out


def certify_groups(groups: Sequence[dict[str, IntervalSet]], rows, margins_ok: Callable[[np.ndarray, np.ndarray],
                   np.ndarray], domain: tuple[float, float], merge_tol: float, *,
                   checked_at: Callable[[float], float] | None = None,
                   max_steps: int = MAX_STEPS) -> list[tuple[dict, dict, IntervalSet]]:
    """Per constraint, per family and overall sets of several analyses, certified and nested.

    Per constraint first; then each family as the intersection of its
    certified constraints; then all of them as the intersection of the
    certified families — each certified again (:func:`certify_sets`), so the
    sets stay nested and every end holds by the constraints it speaks for.

    Parameters
    ----------
    groups : sequence of dict of str to IntervalSet
        Per analysis (a squeeze of ``feasible``, a load variable of
        ``tolerance``), the set of each constraint name.
    rows : sequence of Constraint
        The problem's rows (their names, in the verdict's column order, and
        families).
    margins_ok : callable
        ``margins_ok(group, points)`` → bool array (n, number of names): per
        point, which constraints hold (:attr:`grasp2f.Evaluation.margins`
        ≥ 0, nan failing) for analysis ``group[j]`` at ``points[j]``.
    domain, merge_tol
        Of the sets.
    checked_at, max_steps
        As in :func:`certify_sets`.

    Returns
    -------
    list of (by_name, by_family, combined)
        Per group: dicts of IntervalSet keyed by constraint name and by
        family (families in :data:`~grasp2f.constraints.FAMILIES` order), and
        the set where all hold.
    """
    from .constraints import FAMILIES

    names = list(dict.fromkeys(r.name for r in rows))
    family = {r.name: r.family for r in rows}
    col = {nm: k for k, nm in enumerate(names)}
    fams = [f for f in FAMILIES if any(family[nm] == f for nm in names)]
    members = {f: tuple(nm for nm in names if family[nm] == f) for f in fams}
    G = len(groups)

    def run(sets: list[IntervalSet], keys: list[tuple[int, tuple[str, ...]]], grow: int = 0) -> list[IntervalSet]:
        mask = np.zeros((len(keys), len(names)), bool)
        for k, (_, cols) in enumerate(keys):
            mask[k, [col[m] for m in cols]] = True
        group = np.array([g for g, _ in keys], int)

        def ok(key_idx, pts):
            return margins_ok(group[key_idx], pts) | ~mask[key_idx]

        def failing(key: int, x: float) -> tuple[str, ...]:
            good = ok(np.array([key]), np.array([x]))[0]
            return tuple(nm for nm, g in zip(names, good) if not g)

        return certify_sets(sets, lambda k, x: np.all(ok(k, x), axis=-1), checked_at=checked_at, failing=failing,
                            max_steps=max_steps, grow=grow)

    def meet(sets: list[IntervalSet]) -> IntervalSet:
        acc = IntervalSet.full(domain, merge_tol)
        for s in sets:
            acc = acc & s
        return acc

    flat = run([groups[g][nm] for g in range(G) for nm in names], [(g, (nm,)) for g in range(G) for nm in names],
               grow=GROW)  # the intersections below stay inside what this round grew to
    by_name = [dict(zip(names, flat[g * len(names):(g + 1) * len(names)])) for g in range(G)]
    pairs = [(g, f) for g in range(G) for f in fams]
    flat = run([meet([by_name[g][nm] for nm in members[f]]) for g, f in pairs], [(g, members[f]) for g, f in pairs])
    by_family = [dict(zip(fams, flat[g * len(fams):(g + 1) * len(fams)])) for g in range(G)]
    combined = run([meet(list(by_family[g].values())) for g in range(G)], [(g, tuple(names)) for g in range(G)])
    return [(by_name[g], by_family[g], combined[g]) for g in range(G)]
