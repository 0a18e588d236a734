"""Withstand: the exact worst case over a load box vs dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import evaluate
from grasp2f.withstand import withstand

from .conftest import random_case


@pytest.mark.parametrize("seed", range(16))
def test_withstand_matches_dense_sampling(seed):
    problem, _r, lam = random_case(seed)
    rng = np.random.default_rng(50 + seed)
    theta = float(rng.uniform(60, 150))
    a0 = float(rng.uniform(140, 200))
    box = ((a0, a0 + float(rng.uniform(0, 40))), (float(rng.uniform(0, 1)), float(rng.uniform(1, 2))),
           (float(rng.uniform(-0.3, 0)), float(rng.uniform(0, 0.3))))
    res = withstand(problem, theta, lam, *box)
    A, F, M = np.meshgrid(np.linspace(*box[0], 61), np.linspace(*box[1], 21), np.linspace(*box[2], 21),
                          indexing="ij")
    ev = evaluate(problem, theta, lam, A, F, M)
    if res.unreachable:
        assert not res.holds and not ev.holds.any()
        return
    # the exact verdict: withstand holds iff evaluate holds at every row's worst load (each a load of the box)
    at_worst = [evaluate(problem, theta, lam, rw.angle_deg, rw.force, rw.moment) for rw in res.rows]
    assert res.holds == all(bool(at.holds) for at in at_worst), [(rw, bool(at.holds)) for rw, at in
                                                                 zip(res.rows, at_worst)]
    for rw in res.rows:
        assert _on_arc(rw.angle_deg, box[0]) and box[1][0] <= rw.force <= box[1][1]
        assert box[2][0] <= rw.moment <= box[2][1]
    if res.holds:  # no load of the box fails, sampled ones included
        assert ev.holds.all(), (A[~ev.holds][:3], F[~ev.holds][:3], M[~ev.holds][:3])
    else:  # the worst load is a load of the box that fails
        assert not evaluate(problem, theta, lam, res.worst.angle_deg, res.worst.force, res.worst.moment).holds
    for rw in res.rows:
        k = ev.names.index(rw.name)
        sampled = np.nanmin(ev.margins[..., k])
        assert rw.margin <= sampled + 1e-12  # exact worst case is never above a sample
        at = evaluate(problem, theta, lam, rw.angle_deg, rw.force, rw.moment)
        fam = rw.name.split()[0]
        if fam in ("unisense", "crush"):
            assert_allclose(at.margins[k], rw.margin, atol=1e-9)
        else:  # two-sided rows: the worst side is the reported one
            assert at.margins[k] <= rw.margin + 1e-9
        assert sampled - rw.margin < 0.05  # and close to the grid's worst


def _on_arc(a, arc):
    """α (degrees) lies on the arc from arc[0] counter-clockwise to arc[1] (both ends included, to 1e-9°)."""
    lo, hi = arc
    length = (hi - lo) % 360.0 if hi != lo + 360.0 else 360.0
    return (a - lo) % 360.0 <= length + 1e-9 or (a - lo) % 360.0 >= 360.0 - 1e-9


def test_one_at_a_time_bands_do_not_make_a_box(thesis):
    """α = 210° (F* = 1) and F* = 2.2 (α = 180°) each hold, but not together (the thesis's caveat)."""
    from grasp2f import load_tolerance

    t = load_tolerance(thesis, 135.0, 1.0)
    assert t.alpha.band.contains(210.0) and t.force.band.contains(2.2)
    res = withstand(thesis, 135.0, 1.0, (150.0, 210.0), (0.0, 2.2), (0.0, 0.0))
    assert not res.holds
    at = evaluate(thesis, 135.0, 1.0, res.worst.angle_deg, res.worst.force, res.worst.moment)
    assert not at.holds
    assert withstand(thesis, 135.0, 1.0, (170.0, 190.0), (0.0, 1.5), (0.0, 0.0)).holds


@pytest.mark.parametrize("seed", range(6))
def test_an_arc_through_zero_is_the_union_of_its_two_halves(seed):
    """withstand((350, 10)) is the arc 350° → 360° and 0° → 10°: its worst case is the worse of the halves."""
    problem, _, lam = random_case(seed)
    theta = 70.0 + 10 * seed
    both = withstand(problem, theta, lam, (350.0, 10.0), (0.5, 1.5), (-0.1, 0.1))
    a = withstand(problem, theta, lam, (350.0, 360.0), (0.5, 1.5), (-0.1, 0.1))
    b = withstand(problem, theta, lam, (0.0, 10.0), (0.5, 1.5), (-0.1, 0.1))
    assert both.holds == (a.holds and b.holds)
    if both.worst is not None:
        assert both.worst.margin == pytest.approx(min(a.worst.margin, b.worst.margin), rel=1e-12, abs=1e-15)
