"""Scaling of the θ-range scan: blocked = unblocked, linear work, bounded memory.

The scan of :func:`grasp2f.roots.superlevel_sets` runs over blocks of at most
``block_elements`` grid values and evaluates single (point, column) pairs in
batches of at most ``block_points`` afterwards, so its working memory does not
grow with the number of squeezes S or grid points G; only the (sparse) result
does.  These tests check that the answer does not depend on the blocking (and
equals the unblocked computation that evaluates all S×K columns at every
point), that the root finder is exact on closed-form columns, and the memory
at each documented limit of ``feasible`` under tracemalloc.
"""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np
import pytest

import grasp2f.feasible as feasible_mod
from grasp2f import GraspProblem, Load, ModelError
from grasp2f.constraints import margin_model
from grasp2f.feasible import SCAN_BUDGET, feasible_angles_many
from grasp2f.model.grasp import load_vector
from grasp2f.problem import NOMINAL_LOAD
from grasp2f.roots import grid_points_of, superlevel_sets

from .conftest import THESIS_HAND, random_case

MiB = 2**20
MEMORY_BOUND = 500 * MiB  # the stated bound for every documented limit (issue 10, item 8)


def _thesis():
    return GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5), (1.0, 1.0, 1.0, 1.0), THESIS_HAND)


# -- the grid -----------------------------------------------------------------


@pytest.mark.parametrize("G", [1, 7, 3600, 100_003])
def test_grid_blocks_are_the_linspace_grid_bit_for_bit(G):
    lo, hi = 1e-9, 180 - 1e-9
    full = np.linspace(lo, hi, G + 1)
    cuts = sorted({0, G + 1, *np.linspace(0, G + 1, 6).astype(int).tolist()})
    parts = np.concatenate([grid_points_of(lo, hi, G, a, b) for a, b in itertools.pairwise(cuts)])
    assert np.array_equal(parts, full)


# -- blocked vs the unblocked computation ---------------------------------------


def _unblocked(problem, squeezes, load):
    """The computation before blocking: every (squeeze, row) column at every point, one block."""
    q = np.stack([load_vector(s, load.angle_deg, load.force, load.moment) for s in squeezes])

    def dense(x_deg):
        m = margin_model(problem, np.deg2rad(x_deg)).scaled(q[:, None, :])  # (S, m, K)
        return np.moveaxis(m, 0, 1).reshape(len(x_deg), -1)

    def scan(x):
        vals = dense(x)
        return lambda c0, c1: vals[:, c0:c1]

    def at(x, cols):
        return dense(x)[np.arange(len(x)), cols]

    return scan, at


def _results_unblocked(monkeypatch, problem, squeezes, load=NOMINAL_LOAD, **kw):
    real = feasible_mod.superlevel_sets
    scan, at = _unblocked(problem, squeezes, load)

    def whole(_scan, _at, lo, hi, n, **opts):
        opts.update(block_elements=10**9, block_points=10**9)
        return real(scan, at, lo, hi, n, **opts)

    with monkeypatch.context() as m:
        m.setattr(feasible_mod, "superlevel_sets", whole)
        return feasible_mod.feasible_angles_many(problem, squeezes, load, **kw)


def _assert_same(got, want, atol=1e-11):
    """Same intervals (ends within atol degrees) and the same bindings, in every set."""
    assert len(got) == len(want)
    n = 0
    for g, w in zip(got, want):
        assert g.squeeze == w.squeeze
        pairs = [(g.feasible, w.feasible)] + [(g.families[k], w.families[k]) for k in w.families]
        pairs += [(g.constraints[k], w.constraints[k]) for k in w.constraints]
        assert g.families.keys() == w.families.keys() and g.constraints.keys() == w.constraints.keys()
        for sg, sw in pairs:
            assert len(sg) == len(sw), (g.squeeze, sg, sw)
            for ig, iw in zip(sg, sw):
                assert abs(ig.lo - iw.lo) <= atol and abs(ig.hi - iw.hi) <= atol, (g.squeeze, ig, iw)
                assert ig.lo_binding == iw.lo_binding and ig.hi_binding == iw.hi_binding, (g.squeeze, ig, iw)
                n += 1
    return n


def test_thesis_blocked_equals_unblocked(monkeypatch):
    squeezes = [0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0]
    want = _results_unblocked(monkeypatch, _thesis(), squeezes)
    got = feasible_angles_many(_thesis(), squeezes)
    assert _assert_same(got, want) > 5 * len(squeezes)


@pytest.mark.parametrize("seed", range(8))
def test_random_problems_blocked_equals_unblocked(monkeypatch, seed):
    problem, _, lam = random_case(seed, crush=seed % 3 != 0, torque=seed % 4 != 1)
    load = Load(float(150 + 10 * seed), 1.0, 0.05 * (seed - 4))
    squeezes = [0.0, lam, 2 * lam + 0.1, 7.0]
    want = _results_unblocked(monkeypatch, problem, squeezes, load, grid_points=720)
    got = feasible_angles_many(problem, squeezes, load, grid_points=720)
    _assert_same(got, want)


@pytest.mark.parametrize("seed", range(2))
def test_answer_does_not_depend_on_the_block_sizes(seed):
    problem, _, lam = random_case(50 + seed)
    squeezes = [0.0, lam, 3.0]
    ref = feasible_angles_many(problem, squeezes, grid_points=180)
    # tiny blocks: many row chunks and column blocks, three-point refinement batches
    assert feasible_angles_many(problem, squeezes, grid_points=180, block_elements=40, block_points=3) == ref
    assert feasible_angles_many(problem, squeezes, grid_points=180, block_elements=10**8) == ref


# -- the root finder on closed-form columns ---------------------------------------


def _columns(x):
    """Columns with known sets on [0, 10]."""
    with np.errstate(invalid="ignore"):
        return np.stack([
            2.0 - x,  # holds on [0, 2]; the root is a grid point (an end of its bracket)
            (x - 5.05) ** 2 - 0.01**2,  # fails only on (5.04, 5.06), inside one grid cell
            np.where(x < 7.3, 1.0, np.nan),  # undefined beyond 7.3: an end found by bisection
            np.sin(x),  # holds on [0, π] and [2π, 3π]
            x - math.sqrt(2.0),  # holds on [√2, 10]
        ], axis=-1)


def _scan_at(calls):
    def scan(x):
        v = _columns(x)
        return lambda c0, c1: v[:, c0:c1]

    def at(x, cols):
        calls.append(len(x))
        return _columns(x)[np.arange(len(x)), cols]

    return scan, at


@pytest.mark.parametrize("blocks", [dict(), dict(block_elements=7, block_points=2)], ids=["default", "tiny"])
def test_root_finder_on_closed_forms(blocks):
    calls: list = []
    scan, at = _scan_at(calls)
    pieces = superlevel_sets(scan, at, 0.0, 10.0, 5, grid_points=10, xtol=1e-11, **blocks)
    spans = [[(p.lo, p.hi) for p in ps] for ps in pieces]
    exact = [[(0.0, 2.0)], [(0.0, 5.04), (5.06, 10.0)], [(0.0, 7.3)], [(0.0, math.pi), (2 * math.pi, 3 * math.pi)],
             [(math.sqrt(2.0), 10.0)]]
    for got, want in zip(spans, exact):
        assert len(got) == len(want)
        for (a, b), (c, d) in zip(got, want):
            assert abs(a - c) <= 1e-11 and abs(b - d) <= 1e-11
    assert pieces[0][0].hi == 2.0  # the holding end of the bracket is the exact root itself
    assert pieces[2][0].hi_nan and not pieces[0][0].hi_nan
    assert not pieces[0][0].lo_root and pieces[4][0].lo_root


def test_root_on_a_bracket_end_closes_in_one_step():
    """2 − x on a grid through x = 2: one refinement step, not ~37 bisections (issue 14)."""
    calls: list = []

    def scan(x):
        return lambda c0, c1: (2.0 - x)[:, None]

    def at(x, cols):
        calls.append(len(x))
        return 2.0 - x

    (p,), = superlevel_sets(scan, at, 0.0, 10.0, 1, grid_points=10, xtol=1e-11)
    assert p.hi == 2.0 and p.hi_root
    # one refinement step (evaluated half a tolerance past the root) and one to classify the failing side
    assert len(calls) == 2


def test_refinement_steps_on_the_thesis_limits_are_few():
    """Bisection from a 0.05° cell to 1e-11° takes 33 steps; Illinois with a closed endgame ≤ 8."""
    calls: list = []
    real = feasible_mod.superlevel_sets

    def counting(scan, at, *a, **kw):
        return real(scan, lambda x, c: calls.append(len(x)) or at(x, c), *a, **kw)

    bisection = math.ceil(math.log2((180 / 3600) / 1e-11))
    assert bisection == 33
    with pytest.MonkeyPatch.context() as m:
        m.setattr(feasible_mod, "superlevel_sets", counting)
        for lam in (0.0, 1.0, 5.0):
            calls.clear()
            # no hand: no undefined (nan) ends, whose bisection is inherent
            feasible_mod.feasible_angles(GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5)), lam)
            assert 2 <= len(calls) <= 8 + 1, (lam, calls)


# -- memory at the documented limits -------------------------------------------


def _peak(fn):
    """(result, tracemalloc peak, memory still held by the result) of fn()."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        out = fn()
        held, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return out, peak - base, held - base


def test_300_squeezes_use_bounded_flat_memory():
    """Before blocking: 1.8 GB (tracemalloc) for 300 squeezes; now a few MiB, flat in S.

    Bound: the scan holds one block of ``block_elements`` values (and a few
    same-sized temporaries), one batch of ``block_points`` model evaluations,
    and the sparse brackets; only the result grows with S.
    """
    problem = _thesis()
    res10, peak10, held10 = _peak(lambda: feasible_angles_many(problem, np.linspace(0, 5, 10)))
    res, peak, held = _peak(lambda: feasible_angles_many(problem, np.linspace(0, 5, 300)))
    assert len(res) == 300 and res[0] == res10[0] and res[-1] == res10[-1]
    assert peak < 32 * MiB
    # working memory beyond the result itself does not grow with S (the result does, linearly)
    assert peak - held < (peak10 - held10) + 8 * MiB


def test_limit_1000_squeezes_is_within_the_memory_bound():
    """[feasible] squeeze allows 1000 values: the scan's working memory is the same as for 300."""
    # friction and unisense rows only (fast to build); the blocking is the same code path for any rows
    problem = GraspProblem(0.5, (1.0, 1.0))
    res, peak, _held = _peak(lambda: feasible_angles_many(problem, np.linspace(0, 5, 1000)))
    assert len(res) == 1000
    assert peak < 48 * MiB < MEMORY_BOUND


def test_limit_grid_points_1e6_is_within_the_memory_bound():
    """--grid-points 1000000 (before: 3.45 GB RSS): the grid is scanned in blocks."""
    problem = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5))
    res_small, peak_small, _ = _peak(lambda: feasible_angles_many(problem, [1.0], grid_points=10**4))
    (res,), peak, _ = _peak(lambda: feasible_angles_many(problem, [1.0], grid_points=10**6))
    assert peak < 32 * MiB < MEMORY_BOUND
    assert peak < peak_small + 4 * MiB  # independent of the grid size
    _assert_same([res], res_small, atol=1e-11)  # a finer grid finds the same exact ends


def test_limit_combinations_beyond_the_scan_budget_are_refused():
    """1000 squeezes × 10⁶ grid cells (before: tried to allocate 119 GiB) is refused up front."""
    assert 10 * 10**6 <= SCAN_BUDGET < 1000 * 10**6
    with pytest.raises(ModelError, match=r"grid_points × squeezes = 1000000 × 1000 = 1000000000 exceeds "
                                         rf"scan_budget = {SCAN_BUDGET}"):
        feasible_angles_many(_thesis(), np.linspace(0, 5, 1000), grid_points=10**6)
    with pytest.raises(ModelError, match="scan_budget = 100"):
        feasible_angles_many(_thesis(), [0.0, 1.0], grid_points=51, scan_budget=100)


@pytest.mark.parametrize("bad", [0, -5, 2.5, "100"])
def test_bad_grid_points_is_a_model_error(bad):
    with pytest.raises(ModelError, match="grid_points"):
        feasible_angles_many(_thesis(), [1.0], grid_points=bad)
