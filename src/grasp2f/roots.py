"""Exact superlevel sets {x : f_k(x) ≥ 0} of many vectorised columns on an interval.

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
4. find slivers at the edge of a column's domain: a column that is nan at
   one end of a cell and fails at the other may hold between its domain's
   edge and that end (a torque row just inside the reach of its finger, the
   reach failing on the other side).  The edge is located by bisection on
   "defined", the column's largest value between the edge and the defined
   end by golden section; where it holds, the cell splits into two brackets.
   A column undefined at *both* ends of a cell is probed at every point where
   another column's hidden extremum split a cell (an island of reach inside
   one cell): where it is defined there, each half is such an edge cell;
5. refine every bracket, vectorised over all brackets at once, by the
   Illinois variant of regula falsi (bisection where an end is undefined),
   until it is narrower than ``xtol``; the end reported is the bracket side
   where the constraint *holds*.

Each grid cell is assumed to contain at most one extremum per column, and
at most one edge of its domain; a finer grid is the remedy for functions
that oscillate faster than that.

Cost and memory.  Step 1 is the only step that needs every column at every
point: it runs over blocks of grid rows × columns of at most
``block_elements`` values, so its peak memory is a constant times
``block_elements`` whatever the grid size and the number of columns, and its
time is linear in (grid points × columns).  Steps 3–4 evaluate one column at
one point per bracket and step (``at(x, cols)``), in batches of at most
``block_points`` points, so they cost O(brackets) per step, not
O(brackets × columns).  What is kept between blocks is sparse: the brackets,
the extremum candidates and the first grid row.
"""

from __future__ import annotations

__all__ = ["GOLD", "Piece", "SECTION_POINTS", "golden_min", "golden_width_min", "grid_points_of", "section_min",
           "superlevel_sets"]

import math
import operator
from dataclasses import dataclass

import numpy as np

from .errors import ModelError

GOLD = (math.sqrt(5.0) - 1.0) / 2.0
"""The golden ratio's inverse, 0.618…: the bracket shrink per golden-section step."""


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


def grid_points_of(lo: float, hi: float, grid_points: int, start: int, stop: int) -> np.ndarray:
    """Points ``start … stop − 1`` of ``np.linspace(lo, hi, grid_points + 1)``, bit for bit.

    Lets the grid be generated one block at a time (no O(grid_points) array).
    """
    step = (hi - lo) / grid_points
    x = np.arange(start, stop, dtype=float) * step + lo
    if stop == grid_points + 1 and stop > start:
        x[-1] = hi
    return x


def _nonzero2(mask):
    """``np.nonzero`` of a C-contiguous 2-D mask, via flat indices (several times faster when sparse)."""
    return np.divmod(np.flatnonzero(mask), mask.shape[1])


def _batched(at, x, cols, block_points):
    """``at(x, cols)`` in batches of at most ``block_points`` points."""
    n = len(x)
    if n <= block_points:
        return np.asarray(at(x, cols), float) if n else np.zeros(0)
    out = np.empty(n)
    for s in range(0, n, block_points):
        out[s:s + block_points] = at(x[s:s + block_points], cols[s:s + block_points])
    return out


def golden_min(f, a, b, iterations: int):
    """Vectorised golden-section search for the minima of m functions on brackets [a, b].

    Each step keeps one interior point and its value, so it costs one new
    evaluation per candidate; after ``iterations`` steps each bracket has
    shrunk by 0.618^iterations.

    Parameters
    ----------
    f : callable
        ``f(x, idx)`` with x of shape (p,) and ``idx`` of shape (p,) naming
        the candidate (0 … m − 1) each point belongs to; returns shape (p,).
    a, b : ndarray, shape (m,)
        Brackets, a ≤ b.
    iterations : int
        Steps (≥ 1).

    Returns
    -------
    (a, b) : ndarray, each shape (m,)
        The final brackets.
    """
    ea, eb = np.asarray(a, float).copy(), np.asarray(b, float).copy()
    m = len(ea)
    idx = np.arange(m)
    c = eb - GOLD * (eb - ea)
    d = ea + GOLD * (eb - ea)
    fcd = f(np.concatenate([c, d]), np.concatenate([idx, idx]))
    fc, fd = fcd[:m], fcd[m:]
    for it in range(iterations):
        left = fc < fd  # the minimum is in [ea, d]
        ea, eb = np.where(left, ea, c), np.where(left, d, eb)
        if it == iterations - 1:
            break
        keep, fkeep = np.where(left, c, d), np.where(left, fc, fd)
        new = np.where(left, eb - GOLD * (eb - ea), ea + GOLD * (eb - ea))
        fnew = f(new, idx)
        c, fc = np.where(left, new, keep), np.where(left, fnew, fkeep)
        d, fd = np.where(left, keep, new), np.where(left, fkeep, fnew)
    return ea, eb


SECTION_POINTS = 15
"""Interior points a round of :func:`section_min` where the θ refinements of ``optimize`` and ``fit`` use it."""


def golden_width_min(f, a, b, iterations: int):
    """:func:`section_min` to the width ``iterations`` golden-section steps would leave: 0.618^n of each bracket.

    The brackets of :func:`golden_min` after ``iterations`` steps, reached in
    rounds of :data:`SECTION_POINTS` points (each round does ≈ 4.2 steps'
    work in one call of ``f``); at most ``iterations`` rounds, and fewer
    where the brackets reach the floating-point resolution first.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    return section_min(f, a, b, xtol=(b - a) * GOLD ** int(iterations), points=SECTION_POINTS,
                       max_rounds=int(iterations))


def section_min(f, a, b, *, xtol, points: int = SECTION_POINTS, max_rounds: int = 100):
    """Vectorised k-section search for the minima of m functions on brackets [a, b], each unimodal there.

    Each round evaluates ``points`` equally spaced interior points of every
    bracket still open, all in one call of ``f``, and keeps the two cells
    about the best of them (the middle one of a run of equal bests; nan
    counts as +inf): the bracket shrinks by 2/(points + 1) a round.  Where a
    call's cost is mostly per call, not per point (the model on a few
    angles), a round costs what one golden-section step costs and does
    log(2/(points + 1))/log(0.618) ≈ 4.2 of its steps' work (15 points).

    Parameters
    ----------
    f : callable
        ``f(x, idx)`` with x of shape (p,) and ``idx`` of shape (p,) naming
        the candidate (0 … m − 1) each point belongs to; returns shape (p,).
    a, b : ndarray, shape (m,)
        Brackets, a ≤ b.
    xtol : float or ndarray, shape (m,)
        A bracket at most this wide is done (> 0); one per bracket or one for all.
    points : int
        Interior points a round, ≥ 2.
    max_rounds : int
        At most this many rounds (≥ 1); a bracket that stops shrinking (the
        floating-point resolution of its ends) is done too.

    Returns
    -------
    (a, b) : ndarray, each shape (m,)
        The final brackets.
    """
    ea, eb = np.asarray(a, float).copy(), np.asarray(b, float).copy()
    tol = np.broadcast_to(np.asarray(xtol, float), ea.shape)
    k = int(points)
    frac = np.arange(k + 2) / (k + 1.0)  # x_0 = a, x_1 … x_k interior, x_(k+1) = b
    open_ = np.nonzero(eb - ea > tol)[0]
    for _ in range(int(max_rounds)):
        if not len(open_):
            break
        lo, width = ea[open_], eb[open_] - ea[open_]
        x = lo[:, None] + width[:, None] * frac  # (n, k + 2)
        x[:, -1] = eb[open_]
        v = np.asarray(f(x[:, 1:-1].reshape(-1), np.repeat(open_, k)), float).reshape(len(open_), k)
        v = np.where(np.isnan(v), np.inf, v)
        tie = v == np.min(v, axis=1, keepdims=True)
        first = np.argmax(tie, axis=1)
        last = k - 1 - np.argmax(tie[:, ::-1], axis=1)
        best = (first + last) // 2 + 1  # the index of the best point in x
        rows = np.arange(len(open_))
        na, nb = x[rows, best - 1], x[rows, best + 1]
        shrank = nb - na < width
        ea[open_], eb[open_] = na, nb
        open_ = open_[shrank & (nb - na > tol[open_])]
    return ea, eb


def superlevel_sets(
    scan,
    at,
    lo: float,
    hi: float,
    n_columns: int,
    *,
    grid_points: int = 3600,
    xtol: float = 1e-11,
    tangency_atol: float = 1e-13,
    extremum_iterations: int = 64,
    extremum_screen: float = 8.0,
    block_elements: int = 2**16,
    block_points: int = 4096,
    column_group: int = 1,
) -> list[list[Piece]]:
    """Find {x ∈ [lo, hi] : f(x)[k] ≥ 0} for every column k.

    Parameters
    ----------
    scan : callable
        ``scan(x)`` with x of shape (m,) prepares the columns at the points x
        (e.g. the part shared by all columns) and returns ``block(start,
        stop)``, which returns the columns ``start … stop − 1`` at every x, an
        array of shape (m, stop − start); nan entries count as "does not hold".
        Used for the grid scan only, with m ≤ ``block_points`` + 2 and
        m × (stop − start) ≤ ``block_elements`` (at least one column).
    at : callable
        ``at(x, cols)`` with x and integer cols of shape (m,) returns column
        ``cols[i]`` at ``x[i]``, shape (m,); must agree with ``scan``.  Used for
        every evaluation after the grid scan, m ≤ ``block_points``.
    lo, hi : float
        Search interval, lo < hi.
    n_columns : int
        Number of columns.
    grid_points : int
        Grid cells for bracketing (default 3600), ≥ 1.
    xtol : float
        Width below which a bracket is final; each reported root is within
        ``xtol`` of the exact sign change (default 1e-11, in x's unit).  The
        refinement stops at twice the number of steps bisection would need.
    tangency_atol : float
        |f| at a located extremum below which it counts as touching zero.
    extremum_iterations : int
        Most golden-section steps per hidden extremum (0.618^64 ≈ 4e-14 of a
        cell); a search ends as soon as its outcome is known (a sample
        crosses zero, or the samples' curvature cannot bring the extremum
        across), so only possible tangencies take all of them.
    extremum_screen : float
        A discrete extremum is searched only if its value is within
        ``extremum_screen`` times the larger neighbouring step of zero: a smooth
        function cannot cross zero inside the cell otherwise, and the search
        (the bulk of the cost) is skipped.
    block_elements : int
        Values per grid-scan block (rows × columns, default 2¹⁶ = 512 KiB of
        float64).  Peak memory of the scan is a small multiple of this, and
        independent of ``grid_points`` and ``n_columns``; the answer does not
        depend on it.
    block_points : int
        Points per ``at`` call and most grid rows per ``scan`` call (default
        4096); bounds the memory of whatever ``scan``/``at`` build per point,
        whatever the number of brackets and grid points.
    column_group : int
        Grid-scan column blocks are whole multiples of this many columns when
        a block holds that many (e.g. the rows of one squeeze), default 1.

    Returns
    -------
    list of list of Piece
        Per column, the sorted disjoint pieces where it holds.
    """
    try:
        G = operator.index(grid_points)
    except TypeError:
        G = 0
    if G < 1:
        raise ModelError(f"grid_points must be an integer ≥ 1 (got {grid_points!r})")
    if block_elements < 1 or block_points < 1:
        raise ModelError(f"block_elements and block_points must be ≥ 1 (got {block_elements}, {block_points})")
    n = int(n_columns)
    if n < 1:
        return []
    # the four steps of the module docstring, each a function below
    hold0, br, ex, edges = _scan_grid(scan, lo, hi, G, n, block_elements, block_points, column_group,
                                      extremum_screen)
    n_before = len(br.a)
    br, points = _split_hidden_extrema(at, lo, hi, G, br, ex, tangency_atol, extremum_iterations, block_points)
    # the points where a hidden extremum split a cell: the right ends of the first half of the new brackets
    edges = edges.with_islands(at, lo, hi, G, n, br.b[n_before:n_before + (len(br.a) - n_before) // 2],
                               block_points)
    br, more = _split_domain_edges(at, br, edges, xtol, tangency_atol, extremum_iterations, block_points)
    points += more
    _refine(at, br, xtol, block_points)
    nan_side = np.isnan(_batched(at, np.where(br.ha, br.b, br.a), br.cols, block_points)) if len(br.a) else \
        np.zeros(0, bool)
    return _assemble(lo, hi, n, hold0, br, nan_side, points)


@dataclass
class _Brackets:
    """Brackets [a, b] of column ``cols`` with values fa, fb; ``ha``: the column holds at a."""

    a: np.ndarray
    b: np.ndarray
    fa: np.ndarray
    fb: np.ndarray
    cols: np.ndarray
    ha: np.ndarray


@dataclass
class _Extrema:
    """Interior grid rows whose neighbours agree in sign but whose slope turns (candidates)."""

    i: np.ndarray
    cols: np.ndarray
    dip: np.ndarray  # a local minimum of a holding stretch (else a maximum of a failing one)
    f0: np.ndarray  # values at the neighbours i − 1 and i + 1
    f2: np.ndarray


@dataclass
class _Edges:
    """Cells [a, b] where column ``cols`` is nan at one end and fails (a finite value < 0) at the other.

    ``nan_left``: the nan end is a; ``f``: the value at the other end.
    """

    a: np.ndarray
    b: np.ndarray
    cols: np.ndarray
    nan_left: np.ndarray
    f: np.ndarray

    def with_islands(self, at, lo, hi, G: int, n: int, probes: np.ndarray, block_points: int) -> _Edges:
        """These edge cells and those of the columns undefined at both ends of a cell holding a probe.

        A probe is a point where some column's hidden extremum split its cell (e.g. an island of reach
        inside one cell); every column nan at both of that cell's ends but defined at the probe has two
        edge cells, [x_i, probe] and [probe, x_{i+1}] (a column that holds at the probe is split there
        directly: then its halves are brackets, given as edge cells whose failing end is the probe, with
        the probe's value ≥ 0, which the edge step turns into brackets without a search).
        """
        probes = np.unique(np.asarray(probes, float))
        if not len(probes):
            return self
        i = np.clip(np.floor((probes - lo) / ((hi - lo) / G)).astype(int), 0, G - 1)
        xa, xb = _grid_at(lo, hi, G, i), _grid_at(lo, hi, G, i + 1)
        m = len(probes)
        cols = np.tile(np.arange(n), m)
        pa, pb, pp = (np.repeat(x, n) for x in (xa, xb, probes))
        fa = _batched(at, pa, cols, block_points)
        fb = _batched(at, pb, cols, block_points)
        fp = _batched(at, pp, cols, block_points)
        sel = np.isnan(fa) & np.isnan(fb) & np.isfinite(fp)
        pa, pb, pp, cols, fp = pa[sel], pb[sel], pp[sel], cols[sel], fp[sel]
        return _Edges(np.concatenate([self.a, pa, pp]), np.concatenate([self.b, pp, pb]),
                      np.concatenate([self.cols, cols, cols]),
                      np.concatenate([self.nan_left, np.ones(len(pp), bool), np.zeros(len(pp), bool)]),
                      np.concatenate([self.f, fp, fp]))


def _split_domain_edges(at, br: _Brackets, ed: _Edges, xtol: float, tangency_atol: float, iterations: int,
                        block_points: int) -> tuple[_Brackets, list[tuple[int, float]]]:
    """Step 4: a sliver where a column holds between the edge of its domain and the failing end of a cell.

    Bisection on "defined" from the nan end towards the failing end locates the edge (a probe that holds
    ends it: that is the sliver's point); then the golden-section search of step 3 for the largest value
    between the edge and the failing end.  Where the column holds at some point x*, the cell splits into
    [nan end, x*] and [x*, failing end], refined like every bracket; a largest value in [−tangency_atol, 0)
    is a tangency (an isolated point).  Returns the brackets with the new ones appended and the tangencies.
    """
    points: list[tuple[int, float]] = []
    m = len(ed.a)
    if not m:
        return br, points
    xn = np.where(ed.nan_left, ed.a, ed.b)  # the undefined end
    xf = np.where(ed.nan_left, ed.b, ed.a)  # the end where the column is defined (and fails, or holds: an island)
    u, w = xn.copy(), xf.copy()  # u stays undefined, w defined
    fw = ed.f.copy()
    hit = fw >= 0.0  # a probe (or the island's probe itself) that holds
    steps = max(1, math.ceil(math.log2(max(float(np.max(np.abs(xf - xn))), xtol) / xtol)) + 2)
    act = np.nonzero(~hit)[0]
    for _ in range(steps):
        if not len(act):
            break
        mid = 0.5 * (u[act] + w[act])
        fm = _batched(at, mid, ed.cols[act], block_points)
        undefined = np.isnan(fm)
        u[act] = np.where(undefined, mid, u[act])
        w[act] = np.where(undefined, w[act], mid)
        fw[act] = np.where(undefined, fw[act], fm)
        with np.errstate(invalid="ignore"):
            hit[act] = fm >= 0.0
        act = act[~hit[act] & (np.abs(w[act] - u[act]) > xtol)]
    xs, fx = w.copy(), fw.copy()  # the holding probe, or (after the search) the largest value
    look = np.nonzero(~hit)[0]
    if len(look):  # the largest value on [edge, failing end]: minimise −f ("a bump of −f")
        e, fe = w[look], fw[look]
        lo_, hi_ = np.minimum(e, xf[look]), np.maximum(e, xf[look])
        glo = np.where(e <= xf[look], -fe, -ed.f[look])
        ghi = np.where(e <= xf[look], -ed.f[look], -fe)
        cols = ed.cols[look]
        x_best, g_best = _locate_extrema(lambda x, idx: -_batched(at, x, cols[idx], block_points), lo_, hi_, glo,
                                         ghi, np.zeros(len(look), bool), tangency_atol, iterations)
        xs[look], fx[look] = x_best, -g_best
    with np.errstate(invalid="ignore"):
        split = fx >= 0.0
        touch = (fx < 0.0) & (fx >= -tangency_atol)
    for j in np.nonzero(touch)[0]:
        points.append((int(ed.cols[j]), float(xs[j])))
    s = np.nonzero(split)[0]
    if not len(s):
        return br, points
    # [a, x*] and [x*, b], the nan end keeping its nan; the half between x* and a defined end that holds
    # (an island's probe) is no bracket: the piece goes on through the probe, into the other half
    nl, xa, xb, f, x, fxs, k = ed.nan_left[s], ed.a[s], ed.b[s], ed.f[s], xs[s], fx[s], ed.cols[s]
    one = nl | (x != xa)  # [a, x*]: unless a is the defined end and x* is it
    two = ~nl | (x != xb)  # [x*, b]
    a_val = np.where(nl, np.nan, f)
    b_val = np.where(nl, f, np.nan)
    return _Brackets(np.concatenate([br.a, xa[one], x[two]]), np.concatenate([br.b, x[one], xb[two]]),
                     np.concatenate([br.fa, a_val[one], fxs[two]]), np.concatenate([br.fb, fxs[one], b_val[two]]),
                     np.concatenate([br.cols, k[one], k[two]]),
                     np.concatenate([br.ha, np.zeros(int(one.sum()), bool), np.ones(int(two.sum()), bool)])), points


def _cat(parts, dtype) -> np.ndarray:
    return np.concatenate(parts).astype(dtype, copy=False) if parts else np.zeros(0, dtype)


def _scan_grid(scan, lo, hi, G: int, n: int, block_elements: int, block_points: int, column_group: int,
               extremum_screen: float) -> tuple[np.ndarray, _Brackets, _Extrema, _Edges]:
    """Step 1–2: evaluate the grid in blocks; keep sign changes (brackets), extremum candidates and the
    cells at the edge of a column's domain (nan at one end, failing at the other).

    Row chunks [r0, r1) partition the G cells; a chunk evaluates rows
    e0 = max(r0 − 1, 0) … r1, so every pair (i, i+1) with r0 ≤ i < r1 and every
    interior extremum at i (needing i − 1 … i + 1) is seen by exactly one chunk.
    Rows per chunk: as many as fit the block with all columns, but at least
    block_points / 4 (the part ``scan`` shares between columns, e.g. the
    kinematics, is then built for few, long chunks) and at most block_points;
    columns in blocks of whole column groups where the block allows.
    """
    rows = max(1, min(block_points, max(block_points // 4, block_elements // n - 2)))
    g = max(1, int(column_group))
    width = block_elements // (rows + 2)
    width = n if width >= n else max(1, width // g * g if width >= g else width)
    hold0 = np.zeros(n, bool)
    br: list[list[np.ndarray]] = [[], [], [], [], []]  # cell, column, holds at left, value left, value right
    ex: list[list[np.ndarray]] = [[], [], [], [], []]  # centre row, column, dip, neighbour values
    eg: list[list[np.ndarray]] = [[], [], [], []]  # cell, column, nan at the left end, value at the other
    for r0 in range(0, G, rows):
        r1 = min(r0 + rows, G)
        e0 = max(r0 - 1, 0)
        block = scan(grid_points_of(lo, hi, G, e0, r1 + 1))
        off = r0 - e0
        for c0 in range(0, n, width):
            c1 = min(c0 + width, n)
            v = np.asarray(block(c0, c1), float)
            with np.errstate(invalid="ignore"):
                hold = v >= 0.0
            if r0 == 0:
                hold0[c0:c1] = hold[0]
            hp = hold[off:]
            ci, kk = _nonzero2(hp[:-1] != hp[1:])  # cell i (row off + i) changes the predicate
            if len(ci):
                for part, val in zip(br, (ci + r0, kk + c0, hp[ci, kk], v[ci + off, kk], v[ci + off + 1, kk])):
                    part.append(val)
            vp = v[off:]
            nan = np.isnan(vp)
            ei, ek = _nonzero2((nan[:-1] != nan[1:]) & ~hp[:-1] & ~hp[1:])  # nan at one end, failing at the other
            if len(ei):
                left = nan[ei, ek]
                for part, val in zip(eg, (ei + r0, ek + c0, left, np.where(left, vp[ei + 1, ek], vp[ei, ek]))):
                    part.append(val)
            found = _screen_extrema(v, hold, r0, r1, e0, extremum_screen)
            if found is not None:
                i, k, dip, f0, f2 = found
                for part, val in zip(ex, (i, k + c0, dip, f0, f2)):
                    part.append(val)
    ci = _cat(br[0], int)
    brackets = _Brackets(_grid_at(lo, hi, G, ci), _grid_at(lo, hi, G, ci + 1), _cat(br[3], float),
                         _cat(br[4], float), _cat(br[1], int), _cat(br[2], bool))
    extrema = _Extrema(_cat(ex[0], int), _cat(ex[1], int), _cat(ex[2], bool), _cat(ex[3], float),
                       _cat(ex[4], float))
    ei = _cat(eg[0], int)
    edges = _Edges(_grid_at(lo, hi, G, ei), _grid_at(lo, hi, G, ei + 1), _cat(eg[1], int), _cat(eg[2], bool),
                   _cat(eg[3], float))
    return hold0, brackets, extrema, edges


def _screen_extrema(v, hold, r0: int, r1: int, e0: int, screen: float):
    """Hidden-extremum candidates of one block: interior rows whose neighbours share their sign.

    A cheap dense screen for a strict turn of the discrete slope (a local min
    of a holding stretch, a local max of a failing one; nan never passes),
    then the rest on the few candidates.  Returns (row, local column, dip,
    value at row − 1, value at row + 1) or None.
    """
    i_lo = max(r0, 1)
    if i_lo >= r1:
        return None
    j0, j1 = i_lo - e0, r1 - e0  # local rows of the centres
    with np.errstate(invalid="ignore"):
        d = np.diff(v[j0 - 1:j1 + 1], axis=0)
        d1, d2 = d[:-1], d[1:]
        turn = np.where(hold[j0:j1], (d1 < 0) & (d2 > 0), (d1 > 0) & (d2 < 0))
    ii, kk = _nonzero2(turn)
    if not len(ii):
        return None
    v0, v1, v2 = v[ii + j0 - 1, kk], v[ii + j0, kk], v[ii + j0 + 1, kk]
    h0, h1, h2 = hold[ii + j0 - 1, kk], hold[ii + j0, kk], hold[ii + j0 + 1, kk]
    with np.errstate(invalid="ignore"):
        same = (h0 == h1) & (h1 == h2) & np.isfinite(v0) & np.isfinite(v1) & np.isfinite(v2)
        near = np.abs(v1) <= screen * np.maximum(np.abs(v1 - v0), np.abs(v2 - v1))
    keep = np.nonzero(same & near)[0]
    return ii[keep] + i_lo, kk[keep], h1[keep], v0[keep], v2[keep]


def _vertex(x1, g1, x2, g2, x3, g3):
    """x of the vertex of the parabola through three points (nan when they are collinear or coincide)."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        p, q = (x2 - x1) * (g2 - g3), (x2 - x3) * (g2 - g1)
        return x2 - 0.5 * ((x2 - x1) * p - (x2 - x3) * q) / (p - q)


def _locate_extrema(g, a, b, ga, gb, dip, tol: float, iterations: int, min_steps: int = 8,
                    safety: float = 4.0, probe_steps: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section search for the minimum of g = ±f on each candidate's cell, ending early once decided.

    A candidate's outcome is known before its extremum is pinned down to
    rounding (``iterations`` steps): as soon as a sample crosses (a dip with
    g < −tol, a bump with g ≤ 0: the cell splits there); or when even
    ``safety`` times the curvature the samples show cannot bring the minimum
    across (a lower bound above −tol for a dip, above tol for a bump).  The
    bound is g_best − safety·k·δ², with k the largest second divided
    difference of the golden points and δ either the bracket width (after
    ``min_steps`` steps) or, after ``probe_steps`` steps, the distance
    between the last two parabolic estimates of the extremum when it is
    below 1e-3 of the width.  Each step evaluates, in the same call as the
    golden point, a probe at the vertex of the parabola through the best
    three points, which converges superlinearly on a smooth extremum; the
    probes never steer the golden bracket, so a candidate that is not decided
    early (a possible tangency: a bump whose maximum may lie in [−tol, 0),
    whose location is reported) ends exactly where the plain golden search
    of ``iterations`` steps ends.

    Returns (x, g(x)): the crossing sample, the best sample of a decided
    candidate, or the midpoint of a finished bracket.
    """
    ea, eb = np.asarray(a, float).copy(), np.asarray(b, float).copy()
    gea, geb = np.asarray(ga, float).copy(), np.asarray(gb, float).copy()
    m = len(ea)
    c, d = eb - GOLD * (eb - ea), ea + GOLD * (eb - ea)
    gcd = g(np.concatenate([c, d]), np.concatenate([np.arange(m)] * 2))
    gc, gd = gcd[:m], gcd[m:]
    xp, gp, xp_prev = np.full(m, np.nan), np.full(m, np.nan), np.full(m, np.nan)  # parabolic probes
    xs, gs = np.full(m, np.nan), np.full(m, np.nan)
    act = np.arange(m)
    for it in range(iterations):
        C, D, GC, GD, A, B = c[act], d[act], gc[act], gd[act], ea[act], eb[act]
        GP = gp[act]
        probe_best = GP < np.minimum(GC, GD)  # nan: False
        best = np.where(probe_best, GP, np.minimum(GC, GD))
        xbest = np.where(probe_best, xp[act], np.where(GC < GD, C, D))
        decided = np.where(dip[act], best < -tol, best <= 0.0)  # crossed
        if it >= min(min_steps, probe_steps):
            GA, GB = gea[act], geb[act]
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                k = np.maximum(np.abs(((GD - GC) / (D - C) - (GC - GA) / (C - A)) / (D - A)),
                               np.abs(((GB - GD) / (B - D) - (GD - GC) / (D - C)) / (B - C)))
                w = B - A
                shift = np.abs(xp[act] - xp_prev[act])
                delta = np.where(shift <= 1e-3 * w, shift, np.inf) if it >= probe_steps else np.full(len(act), np.inf)
                if it >= min_steps:
                    delta = np.minimum(delta, w)
                low = best - safety * k * delta ** 2
            decided |= np.isfinite(low) & np.where(dip[act], low >= -tol, low > tol)
        done = act[decided]
        xs[done], gs[done] = xbest[decided], best[decided]
        act = act[~decided]
        if not len(act):
            return xs, gs
        left = gc[act] < gd[act]  # the minimum is in [ea, d]
        A, B = ea[act], eb[act]
        ea[act], gea[act] = np.where(left, A, c[act]), np.where(left, gea[act], gc[act])
        eb[act], geb[act] = np.where(left, d[act], B), np.where(left, gd[act], geb[act])
        if it == iterations - 1:
            break
        A, B, GA, GB = ea[act], eb[act], gea[act], geb[act]
        keep, gkeep = np.where(left, c[act], d[act]), np.where(left, gc[act], gd[act])
        new = np.where(left, B - GOLD * (B - A), A + GOLD * (B - A))
        probe = _vertex(A, GA, keep, gkeep, B, GB)
        probe = np.where((probe > A) & (probe < B), probe, np.nan)  # outside the bracket (or nan): no probe
        has = np.nonzero(np.isfinite(probe))[0]
        vals = g(np.concatenate([new, probe[has]]), np.concatenate([act, act[has]]))
        gnew = vals[:len(act)]
        xp_prev[act], xp[act], gp[act] = xp[act], probe, np.nan
        gp[act[has]] = vals[len(act):]
        c[act], gc[act] = np.where(left, new, keep), np.where(left, gnew, gkeep)
        d[act], gd[act] = np.where(left, keep, new), np.where(left, gkeep, gnew)
    mid = 0.5 * (ea[act] + eb[act])
    xs[act], gs[act] = mid, g(mid, act)
    return xs, gs


def _split_hidden_extrema(at, lo, hi, G: int, br: _Brackets, ex: _Extrema, tangency_atol: float,
                          iterations: int, block_points: int) -> tuple[_Brackets, list[tuple[int, float]]]:
    """Step 3: locate each candidate extremum; one of the other sign splits its cell into two brackets.

    Returns the brackets with the new ones appended and the tangencies
    (isolated feasible points) as (column, x).
    """
    points: list[tuple[int, float]] = []
    if not len(ex.i):
        return br, points
    sign = np.where(ex.dip, 1.0, -1.0)  # minimise sign*f
    xa, xb = _grid_at(lo, hi, G, ex.i - 1), _grid_at(lo, hi, G, ex.i + 1)
    xs, fx = _locate_extrema(lambda x, idx: sign[idx] * _batched(at, x, ex.cols[idx], block_points), xa, xb,
                             sign * ex.f0, sign * ex.f2, ex.dip, tangency_atol, iterations)
    fx = sign * fx
    split = np.where(ex.dip, fx < -tangency_atol, fx >= 0.0)
    touch = ~ex.dip & (fx < 0.0) & (fx >= -tangency_atol)
    for m in np.nonzero(touch)[0]:
        points.append((int(ex.cols[m]), float(xs[m])))
    s = np.nonzero(split)[0]
    if not len(s):
        return br, points
    # two brackets: [x_{i-1}, x*] and [x*, x_{i+1}]
    k = ex.cols[s]
    return _Brackets(np.concatenate([br.a, xa[s], xs[s]]), np.concatenate([br.b, xs[s], xb[s]]),
                     np.concatenate([br.fa, ex.f0[s], fx[s]]), np.concatenate([br.fb, fx[s], ex.f2[s]]),
                     np.concatenate([br.cols, k, k]), np.concatenate([br.ha, ex.dip[s], ~ex.dip[s]])), points


def _refine(at, br: _Brackets, xtol: float, block_points: int) -> None:
    """Step 5, in place: Illinois (regula falsi) where both ends have finite values, bisection
    where an end is nan; a bracket always keeps one end on each side.  Only the brackets still
    wider than xtol are evaluated."""
    a, b, fa, fb, cols, ha = br.a, br.b, br.fa, br.fb, br.cols, br.ha
    if not len(a):
        return
    side = np.zeros(len(a), int)  # which end moved last: −1 left, +1 right
    max_iter = 2 * (max(0, math.ceil(math.log2(max(float(np.max(b - a)), xtol) / xtol))) + 2)
    act = np.nonzero((b - a) > xtol)[0]
    for _ in range(max_iter):
        if not len(act):
            break
        A, B, FA, FB = a[act], b[act], fa[act], fb[act]
        fin = np.isfinite(FA) & np.isfinite(FB) & (FA != FB)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            sec = B - FB * (B - A) / (FB - FA)
        mid = 0.5 * (A + B)
        # a secant step that rounds onto an end (a root at, or within rounding
        # of, that end) is kept: the clip below then tests half a tolerance
        # inside, which closes the bracket in one step instead of bisecting
        ok = fin & (sec >= A) & (sec <= B)
        # stay a little inside the bracket: half a tolerance from an end, so a
        # root near that end is bracketed within xtol by the next step
        x = np.clip(np.where(ok, sec, mid), A + 0.5 * xtol, B - 0.5 * xtol)
        fx = _batched(at, x, cols[act], block_points)
        with np.errstate(invalid="ignore"):
            hx = fx >= 0.0
        left = hx == ha[act]  # x is on a's side
        right = ~left
        sd = side[act]
        # Illinois: halve the value of the end that stays put twice in a row
        FB = np.where(left & (sd == -1), 0.5 * FB, FB)
        FA = np.where(right & (sd == 1), 0.5 * FA, FA)
        a[act] = np.where(left, x, A)
        fa[act] = np.where(left, fx, FA)
        b[act] = np.where(right, x, B)
        fb[act] = np.where(right, fx, FB)
        side[act] = np.where(left, -1, 1)
        act = act[(b[act] - a[act]) > xtol]


def _assemble(lo, hi, n: int, hold0, br: _Brackets, nan_side, points) -> list[list[Piece]]:
    """Step 6: per column, sweep the bracket ends and tangencies in order into pieces."""
    events: list[list[tuple[float, int, bool]]] = [[] for _ in range(n)]
    for ai, bi, k, h, nn in zip(br.a.tolist(), br.b.tolist(), br.cols.tolist(), br.ha.tolist(), nan_side.tolist()):
        # h: holds at the left end, so a piece ends at ai; else one starts at bi
        events[k].append((ai, 1, nn) if h else (bi, 0, nn))
    for k, p in points:
        events[k].append((p, 2, False))
    out: list[list[Piece]] = []
    for k in range(n):
        pieces: list[Piece] = []
        state = bool(hold0[k])
        start, start_root, start_nan = lo, False, False  # read only while state (inside a piece)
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


def _grid_at(lo, hi, G, i):
    """Grid points x_i of ``np.linspace(lo, hi, G + 1)`` at integer indices i (any shape)."""
    i = np.asarray(i)
    x = i.astype(float) * ((hi - lo) / G) + lo
    return np.where(i == G, hi, x)
