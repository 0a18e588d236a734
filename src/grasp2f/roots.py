"""Exact superlevel sets {x : f_k(x) ≥ 0} of vectorised functions on an interval.

Used for the θ-ranges, where the margins have no closed form in θ (the
inverse kinematics enters the torques).  The method never reports a grid
resolution as an answer:

1. evaluate every column f_k on a uniform grid of ``grid_points`` cells;
2. bracket every change of the predicate f_k ≥ 0 (nan counts as "fails", so
   the boundary of the reachable set is found like any root);
3. find hidden double crossings: at each discrete interior extremum whose
   neighbours agree in sign, locate the extremum by golden-section search;
   if its value has the other sign, it splits the cell into two brackets,
   if it is zero within ``tangency_atol`` it is a tangency (an isolated
   feasible point, or no change);
4. refine every bracket, vectorised over all brackets at once, by the
   Illinois variant of regula falsi (bisection where an end is undefined),
   until it is narrower than ``xtol``; the end reported is the bracket side
   where the constraint *holds*.

Each grid cell is assumed to contain at most one extremum per column; a
finer grid is the remedy for functions that oscillate faster than that.
"""

from __future__ import annotations

__all__ = ["Piece", "superlevel_sets"]

import math
from dataclasses import dataclass

import numpy as np

_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class Piece:
    """One maximal interval [lo, hi] where a column holds.

    ``lo_root``/``hi_root`` tell whether that end is a root of the column
    (True) or an end of the search interval (False); ``lo_nan``/``hi_nan``
    whether just outside that end the column is undefined (nan) rather than
    negative (e.g. a torque where the finger stops reaching).
    """

    lo: float
    hi: float
    lo_root: bool
    hi_root: bool
    lo_nan: bool = False
    hi_nan: bool = False


def _column(f, x, cols):
    """f evaluated at points x[i], keeping column cols[i] of row i."""
    vals = f(x)
    return vals[np.arange(len(x)), cols]


def superlevel_sets(
    f,
    lo: float,
    hi: float,
    n_columns: int,
    *,
    grid_points: int = 3600,
    xtol: float = 1e-11,
    tangency_atol: float = 1e-13,
    extremum_iterations: int = 64,
    extremum_screen: float = 8.0,
) -> list[list[Piece]]:
    """Find {x ∈ [lo, hi] : f(x)[k] ≥ 0} for every column k.

    Parameters
    ----------
    f : callable
        ``f(x)`` with x of shape (m,) returns an array of shape (m, n_columns);
        nan entries count as "does not hold".
    lo, hi : float
        Search interval.
    n_columns : int
        Number of columns f returns.
    grid_points : int
        Grid cells for bracketing (default 3600).
    xtol : float
        Width below which a bracket is final; each reported root is within
        ``xtol`` of the exact sign change (default 1e-11, in x's unit).  The
        refinement stops at twice the number of steps bisection would need.
    tangency_atol : float
        |f| at a located extremum below which it counts as touching zero.
    extremum_iterations : int
        Golden-section steps per hidden extremum (0.618^64 ≈ 4e-14 of a cell).
    extremum_screen : float
        A discrete extremum is searched only if its value is within
        ``extremum_screen`` times the larger neighbouring step of zero: a smooth
        function cannot cross zero inside the cell otherwise, and the search
        (the bulk of the cost) is skipped.

    Returns
    -------
    list of list of Piece
        Per column, the sorted disjoint pieces where it holds.
    """
    x = np.linspace(lo, hi, grid_points + 1)
    vals = f(x)
    with np.errstate(invalid="ignore"):
        hold = vals >= 0.0

    # events: (position, kind, column) with kind "start" (holds from here on),
    # "end" (holds up to here), "point" (holds only here).
    starts_a, starts_b, starts_c, starts_h = [], [], [], []

    ci, kk = np.nonzero(hold[:-1] != hold[1:])
    starts_a.append(x[ci])
    starts_b.append(x[ci + 1])
    starts_c.append(kk)
    starts_h.append(hold[ci, kk])

    points: list[tuple[int, float]] = []
    # hidden extrema: interior grid point i with neighbours of the same sign
    if grid_points >= 2:
        v0, v1, v2 = vals[:-2], vals[1:-1], vals[2:]
        h0, h1, h2 = hold[:-2], hold[1:-1], hold[2:]
        with np.errstate(invalid="ignore"):
            d1, d2 = v1 - v0, v2 - v1
            same = (h0 == h1) & (h1 == h2) & np.isfinite(v0) & np.isfinite(v1) & np.isfinite(v2)
            near = np.abs(v1) <= extremum_screen * np.maximum(np.abs(d1), np.abs(d2))
            dip = same & near & h1 & (d1 < 0) & (d2 > 0)  # local min of a holding stretch
            rise = same & near & ~h1 & (d1 > 0) & (d2 < 0)  # local max of a failing stretch
        ii, kk2 = np.nonzero(dip | rise)
        if len(ii):
            sign = np.where(dip[ii, kk2], 1.0, -1.0)  # minimise sign*f
            a, b = x[ii].copy(), x[ii + 2].copy()
            both = np.concatenate([kk2, kk2])
            for _ in range(extremum_iterations):
                c = b - _GOLD * (b - a)
                d = a + _GOLD * (b - a)
                fcd = _column(f, np.concatenate([c, d]), both)
                left = sign * fcd[: len(c)] < sign * fcd[len(c):]
                a, b = np.where(left, a, c), np.where(left, d, b)
            xs = 0.5 * (a + b)
            fx = _column(f, xs, kk2)
            is_dip = sign > 0
            split = np.where(is_dip, fx < -tangency_atol, fx >= 0.0)
            touch = ~is_dip & (fx < 0.0) & (fx >= -tangency_atol)
            for m in np.nonzero(touch)[0]:
                points.append((int(kk2[m]), float(xs[m])))
            s = np.nonzero(split)[0]
            if len(s):
                # two brackets: [x_{i-1}, x*] and [x*, x_{i+1}]
                starts_a += [x[ii[s]], xs[s]]
                starts_b += [xs[s], x[ii[s] + 2]]
                starts_c += [kk2[s], kk2[s]]
                h_left = np.where(is_dip[s], True, False)
                starts_h += [h_left, ~h_left]

    a = np.concatenate(starts_a)
    b = np.concatenate(starts_b)
    cols = np.concatenate(starts_c).astype(int)
    ha = np.concatenate(starts_h).astype(bool)
    if len(a):
        # Illinois (regula falsi) where both ends have finite values, bisection
        # where an end is nan; the bracket always keeps one end on each side
        fa = _column(f, a, cols)
        fb = _column(f, b, cols)
        side = np.zeros(len(a), int)  # which end moved last: −1 left, +1 right
        max_iter = 2 * (max(0, math.ceil(math.log2(max(float(np.max(b - a)), xtol) / xtol))) + 2)
        for _ in range(max_iter):
            active = (b - a) > xtol
            if not active.any():
                break
            fin = np.isfinite(fa) & np.isfinite(fb) & (fa != fb)
            with np.errstate(invalid="ignore", divide="ignore"):
                sec = b - fb * (b - a) / (fb - fa)
            mid = 0.5 * (a + b)
            ok = fin & (sec > a) & (sec < b)
            x = np.where(ok, sec, mid)
            # stay a little inside the bracket: half a tolerance from an end, so a
            # root near that end is bracketed within xtol by the next step
            x = np.clip(x, a + 0.5 * xtol, b - 0.5 * xtol)
            x = np.where(active, x, a)
            fx = _column(f, x, cols)
            with np.errstate(invalid="ignore"):
                hx = fx >= 0.0
            left = (hx == ha) & active  # x is on a's side
            right = (hx != ha) & active
            # Illinois: halve the value of the end that stays put twice in a row
            fb = np.where(left & (side == -1), 0.5 * fb, fb)
            fa = np.where(right & (side == 1), 0.5 * fa, fa)
            a = np.where(left, x, a)
            fa = np.where(left, fx, fa)
            b = np.where(right, x, b)
            fb = np.where(right, fx, fb)
            side = np.where(left, -1, np.where(right, 1, side))

    nan_side = np.zeros(len(a), bool)
    if len(a):
        fail_x = np.where(ha, b, a)
        nan_side = np.isnan(_column(f, fail_x, cols))

    events: list[list[tuple[float, int, bool]]] = [[] for _ in range(n_columns)]
    for ai, bi, k, h, nn in zip(a.tolist(), b.tolist(), cols.tolist(), ha.tolist(), nan_side.tolist()):
        # h: holds at the left end, so a piece ends at ai; else one starts at bi
        events[k].append((ai, 1, nn) if h else (bi, 0, nn))
    for k, p in points:
        events[k].append((p, 2, False))

    out: list[list[Piece]] = []
    for k in range(n_columns):
        pieces: list[Piece] = []
        state = bool(hold[0, k])
        start, start_root, start_nan = (lo, False, False) if state else (None, False, False)
        for pos, kind, nn in sorted(events[k]):
            if kind == 0 and not state:
                start, start_root, start_nan, state = pos, True, nn, True
            elif kind == 1 and state:
                pieces.append(Piece(start, max(pos, start), start_root, True, start_nan, nn))
                state = False
            elif kind == 2 and not state:
                pieces.append(Piece(pos, pos, True, True))
        if state:
            pieces.append(Piece(start, hi, start_root, False, start_nan, False))
        out.append(pieces)
    return out
