"""Beyond the thesis: squeeze, adaptive bands, withstand, quality, optimize — vs brute force and LP."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from grasp2f import GraspProblem, Load, evaluate
from grasp2f.optimize import optimize
from grasp2f.quality import disturbance_radius, edge_wrenches, epsilon_l1, force_closure, load_distances
from grasp2f.squeeze import squeeze_interval, squeeze_range
from grasp2f.tolerance import adaptive_tolerance
from grasp2f.withstand import withstand

from . import reference as ref
from .conftest import random_case


def _lp_squeeze(r, theta_deg, load):
    """Kerr–Roth LP over contact forces: min/max internal force λ = n̂·C/2 (independent model)."""
    th = math.radians(theta_deg)
    W = ref.grasp_matrix(np.array(th))
    a = math.radians(load.angle_deg)
    fext = np.array([-load.force * math.sin(a), load.force * math.cos(a), load.moment])
    s, c = math.sin(th), math.cos(th)
    nhat = np.array([s, c, s, -c]) / 2.0
    mu = r["mu"]
    A, b = [], []
    for i in range(2):
        A += [[0] * 4, [0] * 4, [0] * 4]
        A[-3][2 * i] = -1.0                                             # Cn ≥ 0
        A[-2][2 * i], A[-2][2 * i + 1] = -mu[i], 1.0                    # Ct ≤ μ Cn
        A[-1][2 * i], A[-1][2 * i + 1] = -mu[i], -1.0                   # −Ct ≤ μ Cn
        b += [0.0, 0.0, 0.0]
        if r["crush"] is not None:
            row = [0.0] * 4
            row[2 * i] = 1.0
            A.append(row)
            b.append(r["crush"][i])
    if r["hand"] is not None:
        q = ref.ik_thesis(r["hand"], r["r"], np.array(th))
        if not np.all(np.isfinite(q)):
            return None
        if r["hand"].get("clearance", True) and not all(bool(v) for v in ref.clearance(r["hand"], r["r"], np.array(th), q).values()):
            return None  # the hand cannot take the pose: no squeeze holds
        if r["torque"] is not None:
            T = np.stack([ref.torques_fd(r["hand"], np.array(th), q, e) for e in np.eye(4)], -1)  # τ = T C
            for j in range(4):
                A.append(list(T[j]))
                b.append(r["torque"][j])
                A.append(list(-T[j]))
                b.append(r["torque"][j])
    out = []
    for sign in (1.0, -1.0):
        res = linprog(sign * nhat, A_ub=np.array(A), b_ub=np.array(b), A_eq=W, b_eq=-fext,
                      bounds=[(None, None)] * 4, method="highs")
        if res.status == 2:
            return None
        out.append(sign * res.fun if res.status == 0 else sign * math.inf)
    return max(out[0], 0.0), out[1]


@pytest.mark.parametrize("seed", range(40))
def test_squeeze_interval_matches_lp(seed):
    problem, r, _ = random_case(seed)
    rng = np.random.default_rng(seed + 7)
    theta = float(rng.uniform(15, 165))
    load = Load(float(rng.uniform(120, 240)), 1.0, float(rng.uniform(-0.3, 0.3)))
    si = squeeze_interval(problem, theta, load)
    lp = _lp_squeeze(r, theta, load)
    if lp is None or lp[0] > lp[1] + 1e-9:
        assert not si.holds, (seed, si)
        return
    assert si.holds, (seed, lp, si.conflict)
    assert_allclose([si.lo, si.hi], lp, atol=1e-6, rtol=1e-6)
    lo, hi = squeeze_range(problem, theta, load.angle_deg, load.force, load.moment)
    assert_allclose([lo, hi], [si.lo, si.hi], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(12))
def test_squeeze_interval_matches_a_squeeze_scan(seed):
    problem, r, _ = random_case(seed)
    theta = 60.0 + 6 * seed
    si = squeeze_interval(problem, theta)
    lams = np.linspace(0, 6, 6001)
    _, ok = ref.holds(r, np.full_like(lams, theta), lams)
    if si.holds:
        inside = (lams >= si.lo) & (lams <= si.hi)
        far = (np.abs(lams - si.lo) > 1e-6) & (np.abs(lams - si.hi) > 1e-6)
        assert np.array_equal(ok[far], inside[far])
    else:
        assert not ok.any()


def test_squeeze_range_is_vectorised(thesis):
    th = np.linspace(60, 170, 12)[:, None]
    lo, hi = squeeze_range(thesis, th, [180.0, 170.0, 190.0])
    assert lo.shape == (12, 3) and hi.shape == (12, 3)
    for i in range(12):
        for j, a in enumerate((180.0, 170.0, 190.0)):
            si = squeeze_interval(thesis, float(th[i, 0]), Load(a))
            if si.holds:
                assert_allclose([lo[i, j], hi[i, j]], [si.lo, si.hi], atol=1e-12)
            else:
                assert np.isnan(lo[i, j]) and np.isnan(hi[i, j])


def test_thesis_squeeze_at_90_is_half_to_one(thesis):
    si = squeeze_interval(thesis, 90.0)
    assert_allclose([si.lo, si.hi], [0.5, 1.0], atol=1e-12)
    assert set(si.lo_binding) == {"friction contact 1", "friction contact 2"}
    assert set(si.hi_binding) == {"torque joint 1", "torque joint 4"}
    none = squeeze_interval(thesis, 60.0)
    assert not none.holds and none.conflict


@pytest.mark.parametrize("seed", range(10))
def test_adaptive_bands_equal_existence_of_a_squeeze(seed):
    problem, r, _ = random_case(seed)
    theta, lam_max = 80.0 + 5 * seed, 3.0
    bands = adaptive_tolerance(problem, theta, Load(180.0, 1.0, 0.1), squeeze_max=lam_max)
    for var, xs in (("alpha", np.linspace(0, 360, 721)), ("force", np.linspace(0, 6, 601)),
                    ("moment", np.linspace(-3, 3, 601))):
        band = bands[var].band
        ends = np.array([e for e in band.ends() if math.isfinite(e)] or [np.inf])
        for x in xs:
            if np.min(np.abs(x - ends)) < 1e-6:
                continue
            kw = {"angle_deg": 180.0, "force": 1.0, "moment": 0.1}
            kw[{"alpha": "angle_deg", "force": "force", "moment": "moment"}[var]] = float(x)
            exists = squeeze_interval(problem, theta, Load(**kw), squeeze_max=lam_max).holds
            assert band.contains(float(x)) == exists, (seed, var, x)
        # an independent λ' scan (reference model): a squeeze it finds lies in the band
        lams = np.linspace(0.0, lam_max, 121)
        for x in xs[::40]:
            kw = dict(alpha_deg=180.0, force=1.0, moment=0.1)
            kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = float(x)
            _, ok = ref.holds(r, np.full_like(lams, theta), lams, **kw)
            if ok.any():
                assert band.contains(float(x), 1e-9), (seed, var, x)
        # and against the independent model: at a band end the needed squeeze holds
        for x, lo, hi in bands[var].end_squeeze:
            if lo is not None:
                kw = dict(alpha_deg=180.0, force=1.0, moment=0.1)
                kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = x
                lam = 0.5 * (lo + hi)
                ev = evaluate(problem, theta, lam, kw["alpha_deg"], kw["force"], kw["moment"])
                assert np.all(ev.margins > -1e-7)


def test_adaptive_is_never_narrower_than_fixed(thesis):
    from grasp2f import load_tolerance

    fixed = load_tolerance(thesis, 135.0, 1.0)
    ad = adaptive_tolerance(thesis, 135.0, squeeze_max=5.0)
    for var in ("alpha", "force", "moment"):
        for iv in getattr(fixed, var).band:
            assert ad[var].band.contains(iv.lo, 1e-9) and ad[var].band.contains(iv.hi, 1e-9)
    assert ad["force"].band.intervals[0].hi > fixed.force.band.intervals[0].hi


@pytest.mark.parametrize("seed", range(16))
def test_withstand_matches_dense_sampling(seed):
    problem, r, lam = random_case(seed)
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
    assert res.holds == bool(ev.holds.all()) or (not res.holds and res.worst.margin > -1e-6)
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


@pytest.mark.parametrize("mu", [0.3, 0.7, 1.0, 1.8])
def test_epsilon_matches_convex_hull(mu):
    p = GraspProblem(0.5, (mu, mu * 1.1))
    for theta in np.linspace(5, 175, 35):
        w = edge_wrenches(p, theta)
        eps = float(epsilon_l1(p, theta))
        try:
            hull = ConvexHull(w)
            d = -hull.equations[:, -1]  # normal·x + offset ≤ 0 inside; origin distance = −offset
            expect = max(0.0, float(np.min(d))) if np.all(d > 0) else 0.0
        except Exception:  # flat hull
            expect = 0.0
        assert_allclose(eps, expect, atol=1e-12)
        assert (eps > 0) == bool(force_closure(p, theta))


def test_epsilon_is_zero_on_the_force_closure_boundary():
    p = GraspProblem(0.5, (1.0, 1.0))
    assert float(epsilon_l1(p, 135.0)) == 0.0 and not force_closure(p, 135.0)
    assert float(epsilon_l1(p, 134.999)) > 0 and float(epsilon_l1(p, 134.999)) < 1e-4


@pytest.mark.parametrize("seed", range(8))
def test_disturbance_ball_holds_inside_and_fails_just_outside(seed):
    problem, r, lam = random_case(seed, torque=False)
    theta = 100.0 + 4 * seed
    rad, k = disturbance_radius(problem, theta, lam)
    if not np.isfinite(rad) or rad <= 0:
        return
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    L = np.array([0.0, -1.0, 0.0]) + 0.999999 * float(rad) * d
    F, A = np.hypot(L[:, 0], L[:, 1]), np.degrees(np.arctan2(-L[:, 0], L[:, 1]))
    _, ok = ref.holds(r, np.full(len(F), theta), lam, A, F, L[:, 2])
    assert ok.all()
    from grasp2f.constraints import margin_model

    g = margin_model(problem, math.radians(theta)).coefficients[int(k), 2:]
    out = np.array([0.0, -1.0, 0.0]) - 1.000001 * float(rad) * g / np.linalg.norm(g)
    Fo, Ao = math.hypot(out[0], out[1]), math.degrees(math.atan2(-out[0], out[1]))
    assert not ref.holds(r, theta, lam, Ao, Fo, out[2])[1]


def test_optimize_beats_a_dense_grid(thesis):
    res = optimize(thesis, "disturbance_radius", squeeze_max=3.0)
    th, lam = np.meshgrid(np.linspace(1, 179, 357), np.linspace(0, 3, 121), indexing="ij")
    grid, _ = disturbance_radius(thesis, th, lam)
    assert res.best.value >= grid.max() - 1e-12
    check, _ = disturbance_radius(thesis, res.best.angle_deg, res.best.squeeze)
    assert_allclose(float(check), res.best.value, rtol=1e-9)
    d, _ = load_distances(thesis, res.best.angle_deg, res.best.squeeze)
    assert len(res.best.active) >= 2  # a maximin optimum balances several constraints
    assert res.best.value > float(disturbance_radius(thesis, 135.0, 1.0)[0])  # beats the thesis's choice


def test_optimize_epsilon_prefers_pinching(thesis):
    res = optimize(thesis, "epsilon_l1", squeeze_max=5.0)
    assert_allclose(res.best.angle_deg, 90.0, atol=1e-6)


def test_optimize_band_width(thesis):
    res = optimize(thesis, "alpha_band", squeeze_max=2.0, grid_deg=4.0, squeeze_steps=9)
    from grasp2f import load_tolerance

    t = load_tolerance(thesis, res.best.angle_deg, res.best.squeeze, vary=["alpha"])
    assert_allclose(t.alpha.deviation.width, res.best.value, rtol=1e-12)
    assert res.best.value > 90.0  # wider than the thesis grasp's ±45°
