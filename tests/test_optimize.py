"""Choosing a grasp: optimize vs a dense grid of the same index."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import NOMINAL_LOAD, GraspProblem, Load, evaluate, load_config
from grasp2f.optimize import optimize
from grasp2f.quality import disturbance_radius, load_distances

from . import reference as R
from .conftest import random_case, reference_of


def test_optimize_beats_a_dense_grid(thesis):
    res = optimize(thesis, "disturbance_radius", squeeze_max=3.0)
    th, lam = np.meshgrid(np.linspace(1, 179, 357), np.linspace(0, 3, 121), indexing="ij")
    grid, _ = disturbance_radius(thesis, th, lam)
    assert res.best.value >= grid.max() - 1e-12
    check, _ = disturbance_radius(thesis, res.best.angle_deg, res.best.squeeze)
    assert_allclose(float(check), res.best.value, rtol=1e-9)
    d, _ = load_distances(thesis, res.best.angle_deg, res.best.squeeze)
    nearest = np.sort(d)[:2]
    assert_allclose(nearest, res.best.value, rtol=1e-9)  # a maximin optimum balances several constraints
    assert len(res.best.active) >= 2
    assert res.best.value > float(disturbance_radius(thesis, 135.0, 1.0)[0])  # beats the thesis's choice


def test_optimize_epsilon_prefers_pinching(thesis):
    res = optimize(thesis, "epsilon_l1", squeeze_max=5.0)
    assert_allclose(res.best.angle_deg, 90.0, atol=1e-6)


def test_optimize_band_width(thesis):
    res = optimize(thesis, "alpha_band", squeeze_max=2.0, grid_deg=4.0, n_optima=1)
    from grasp2f import load_tolerance

    t = load_tolerance(thesis, res.best.angle_deg, res.best.squeeze, vary=["alpha"])
    assert_allclose(t.alpha.deviation.width, res.best.value, rtol=1e-12)
    assert res.best.value > 90.0  # wider than the thesis grasp's ±45°


def test_optimize_never_reports_a_singular_end():
    """No hand: the force band grows toward θ → 180°; the optimum stays inside [1e-9°, 180° − 1e-9°]."""
    from grasp2f import GraspProblem
    from grasp2f.checks import THETA_EDGE_DEG
    from grasp2f.optimize import INDICES

    p = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5))
    for index in INDICES:
        res = optimize(p, index, squeeze_max=2.0, grid_deg=6.0, n_optima=2)
        for o in [res.best, *res.others]:
            assert THETA_EDGE_DEG <= o.angle_deg <= 180.0 - THETA_EDGE_DEG, (index, o)
            assert 0.0 <= o.squeeze <= 2.0


def test_band_optimum_is_refined_in_both_variables(thesis):
    """The reported (θ, λ') beats every nearby point, obliquely too (a ridge), not just the grid's λ' values."""
    res = optimize(thesis, "force_band", squeeze_max=2.0, grid_deg=6.0, n_optima=1)
    t, lam, v = res.best.angle_deg, res.best.squeeze, res.best.value
    assert_allclose(_band_width(thesis, "force", t, lam), v, rtol=1e-12)
    lam_grid = np.linspace(0.0, 2.0, 5)
    assert np.min(np.abs(lam - lam_grid)) > 1e-6  # not a grid value
    for dt in (-1e-3, 0.0, 1e-3):
        for dl in (-1e-3, 0.0, 1e-3):
            assert _band_width(thesis, "force", t + dt, lam + dl) <= v + 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_every_reported_optimum_holds(seed):
    """The best grasp and every runner-up hold by evaluate's verdict, for every index (one verdict)."""
    p, _, _ = random_case(seed)
    for index in ("disturbance_radius", "epsilon_l1", "alpha_band"):
        res = optimize(p, index, NOMINAL_LOAD, squeeze_max=3.0, grid_deg=2.0)
        for o in ([res.best] if res.best else []) + list(res.others):
            assert evaluate(p, o.angle_deg, o.squeeze).holds, (seed, index, o)


def test_radius_runner_ups_are_local_maxima(thesis):
    """`others` holds the other local maxima of the λ'-optimal radius over θ where the grasp holds.

    The radius's other local maximum of the thesis hand lies where the load fails (a negative radius): it is
    no grasp, so it is not listed.
    """
    from grasp2f.optimize import _radius_best_squeeze

    res = optimize(thesis, "disturbance_radius", NOMINAL_LOAD, squeeze_max=5.0)
    theta = np.linspace(1.0, 179.0, 357)
    v, _ = _radius_best_squeeze(thesis, theta, NOMINAL_LOAD, 5.0)
    assert np.any(v < 0)  # the failing maximum exists
    for o in [res.best, *res.others]:
        assert o.value >= 0
        x = np.array([o.angle_deg - 1e-4, o.angle_deg, o.angle_deg + 1e-4])
        v, _ = _radius_best_squeeze(thesis, x, NOMINAL_LOAD, 5.0)
        assert v[1] >= max(v[0], v[2]) - 1e-12
        assert_allclose(v[1], o.value, rtol=1e-12)


# ---------------------------------------------------------------- every index against brute force


def _reference_rows(cfg, theta_deg, squeeze):
    """Every load row of the reference model (SPEC §4) as an affine function of the load.

    Returns (m0, mx, my, mm), each (N, rows): margin = m0 + mx L_x + my L_y + mm M*
    (exact: the reference's forces are a pseudo-inverse and a null-space term, its
    torques virtual work, all linear in the load), and the pose verdict (reach, clearance).
    """
    th = np.deg2rad(theta_deg)
    mu, cr, tq, hand = cfg["mu"], cfg["crush"], cfg["torque"], cfg["hand"]
    q = R.ik_thesis(hand, cfg["r"], th) if hand is not None else None

    def rows(alpha, force, moment):
        C = R.contact_forces(th, squeeze, alpha, force, moment)
        out = [C[:, 0], C[:, 2], mu[0] * C[:, 0] - C[:, 1], mu[0] * C[:, 0] + C[:, 1],
               mu[1] * C[:, 2] - C[:, 3], mu[1] * C[:, 2] + C[:, 3]]
        if cr is not None:
            out += [cr[0] - C[:, 0], cr[1] - C[:, 2]]
        if tq is not None:
            tau = R.torques_fd(hand, th, np.where(np.isfinite(q), q, 0.0), C)
            out += [t - s * tau[:, j] for j, t in enumerate(tq) for s in (1.0, -1.0)]
        return np.stack(out, -1)

    base = rows(0.0, 0.0, 0.0)
    my = rows(0.0, 1.0, 0.0) - base  # α = 0°: (L_x, L_y) = (0, 1)
    mx = rows(270.0, 1.0, 0.0) - base  # α = 270°: (L_x, L_y) = (1, 0)
    mm = rows(0.0, 0.0, 1.0) - base
    fam, _ = R.holds(cfg, theta_deg, squeeze)
    pose = fam.get("reach", np.ones(len(th), bool)) & fam.get("clearance", np.ones(len(th), bool))
    return base, mx, my, mm, pose


def _brute_band_widths(problem, var, theta_deg, squeeze, load, step, reach):
    """Lower bounds of the band width around the nominal load: nominal ± k·step, k = 0, 1, …, while every row holds.

    Sampled, not solved: a row's failing gap narrower than ``step`` between two samples
    would be missed, so this is a lower bound only where the band is an interval (F*, M*,
    and α whenever no row fails in a sliver); −inf where the nominal load fails.
    """
    base, mx, my, mm, pose = _reference_rows(reference_of(problem), theta_deg, squeeze)
    k = np.arange(1, int(reach / step) + 1) * step
    a0, f0, m0 = np.deg2rad(load.angle_deg), load.force, load.moment
    out = []
    for sign in (1.0, -1.0):
        if var == "alpha":
            a = a0 + sign * np.deg2rad(k)
            lx, ly, m = -f0 * np.sin(a), f0 * np.cos(a), np.full_like(k, m0)
        elif var == "force":
            f = np.maximum(f0 + sign * k, 0.0)
            lx, ly, m = -f * np.sin(a0), f * np.cos(a0), np.full_like(k, m0)
        else:
            lx, ly, m = np.full_like(k, -f0 * np.sin(a0)), np.full_like(k, f0 * np.cos(a0)), m0 + sign * k
        marg = (base[:, None, :] + mx[:, None, :] * lx[None, :, None] + my[:, None, :] * ly[None, :, None]
                + mm[:, None, :] * m[None, :, None])
        ok = np.all(marg >= -1e-9, axis=-1)  # (N, samples)
        n_ok = np.where(np.all(ok, axis=-1), len(k), np.argmin(ok, axis=-1))
        if var == "force" and sign < 0:
            n_ok = np.minimum(n_ok, np.floor(f0 / step + 1e-9))  # F* ≥ 0: the domain's end
        out.append(n_ok * step)
    nominal = np.all(base + mx * (-f0 * np.sin(a0)) + my * (f0 * np.cos(a0)) + mm * m0 >= -1e-9, axis=-1) & pose
    width = out[0] + out[1]
    if var == "alpha":
        width = np.minimum(width, 360.0)
    return np.where(nominal, width, -np.inf)


def _band_width(problem, var, t, lam, load=NOMINAL_LOAD):
    """The band around the nominal load at (θ, λ') by load_tolerance (its width; −inf when the load fails)."""
    from grasp2f import load_tolerance

    b = getattr(load_tolerance(problem, t, lam, load, vary=[var]), var)
    comp = b.deviation if var == "alpha" else b.band.component(b.nominal, tol=1e-12)
    return -np.inf if comp is None else comp.width


@pytest.mark.parametrize("var, step, reach", [("alpha", 0.5, 180.0), ("force", 0.01, 6.0), ("moment", 0.01, 6.0)])
def test_band_optimum_beats_a_dense_brute_force(thesis, var, step, reach):
    """No (θ, λ') of a dense grid has a wider band (sampled with the independent reference model) than the optimum."""
    res = optimize(thesis, f"{var}_band", NOMINAL_LOAD, squeeze_max=5.0)
    best = res.best
    th, lam = (g.ravel() for g in np.meshgrid(np.arange(1.0, 180.0, 1.0), np.linspace(0.0, 5.0, 51), indexing="ij"))
    nominal = R.holds(reference_of(thesis), th, lam)[1]
    th, lam = th[nominal], lam[nominal]
    grid = np.concatenate([_brute_band_widths(thesis, var, th[i:i + 512], lam[i:i + 512], NOMINAL_LOAD, step, reach)
                           for i in range(0, len(th), 512)])
    assert best.value >= grid.max() - 1e-9
    assert grid.max() > 0.9 * best.value  # the grid is dense enough to mean something
    # the reported value is the exact band at the reported grasp, and no neighbour does better
    assert_allclose(_band_width(thesis, var, best.angle_deg, best.squeeze), best.value, rtol=1e-12)
    for dt in (-1e-3, -1e-6, 0.0, 1e-6, 1e-3):
        for dl in (-1e-3, -1e-6, 0.0, 1e-6, 1e-3):
            lam_n = min(max(best.squeeze + dl, 0.0), 5.0)
            assert _band_width(thesis, var, best.angle_deg + dt, lam_n) <= best.value + 1e-9 * max(1.0, best.value)


def test_alpha_band_optimum_ends_where_the_reference_model_fails(thesis):
    """At the widest α band the nominal load and every direction just inside the band hold, and just outside
    either end a direction fails, by the independent reference model."""
    res = optimize(thesis, "alpha_band", NOMINAL_LOAD, squeeze_max=5.0)
    b = res.best
    from grasp2f import load_tolerance

    dev = load_tolerance(thesis, b.angle_deg, b.squeeze, NOMINAL_LOAD, ("alpha",)).alpha.deviation
    cfg = reference_of(thesis)
    for a, ok in ((180.0 + dev.lo + 1e-6, True), (180.0 + dev.hi - 1e-6, True), (180.0 + dev.lo - 1e-3, False),
                  (180.0 + dev.hi + 1e-3, False), (180.0, True)):
        assert bool(R.holds(cfg, np.array([b.angle_deg]), np.array([b.squeeze]), a)[1][0]) is ok, a


def _random_problems():
    out = []
    for seed in range(6):
        p = random_case(seed)[0]
        out.append((p, NOMINAL_LOAD))
        out.append((p, Load(165.0 + 4 * seed, 0.8 + 0.1 * seed, 0.1 * (seed - 3))))
    return out


def test_band_widths_agree_with_load_tolerance(thesis):
    """The vectorised band kernel is load_tolerance's band, at interior points and at the optimizer's λ' per θ."""
    from grasp2f import load_tolerance
    from grasp2f.constraints import margin_model
    from grasp2f.optimize import _band_best_squeeze
    from grasp2f.squeeze import squeeze_range
    from grasp2f.tolerance import band_widths

    rng = np.random.default_rng(7)
    checked = 0
    for p, load in [(thesis, NOMINAL_LOAD), *_random_problems()[:6]]:
        th = np.linspace(3.0, 177.0, 24)
        lo, hi = squeeze_range(p, th, load.angle_deg, load.force, load.moment, squeeze_max=4.0)
        inner = np.where(np.isnan(lo), 1.0, lo + rng.uniform(0, 1, len(th)) * (np.nan_to_num(hi) - lo))
        mm = margin_model(p, np.deg2rad(th))
        for var in ("alpha", "force", "moment"):
            _, at_best = _band_best_squeeze(var)(p, th, load, 4.0)
            lam = np.stack([inner, at_best], -1)
            w = band_widths(mm.coefficients, mm.geometry_ok(), lam, load, var)
            for i in range(len(th)):
                for j in range(2):
                    full = load_tolerance(p, float(th[i]), float(lam[i, j]), load, (var,))
                    b = getattr(full, var)
                    comp = b.deviation if var == "alpha" else b.band.component(b.nominal, tol=1e-12)
                    ref = -np.inf if comp is None else comp.width
                    if not full.holds_at_nominal:  # load_tolerance's verdict (its band may still reach α0 by 1e-12)
                        assert w[i, j] == -np.inf or np.isclose(w[i, j], ref, rtol=1e-10)
                    elif np.isfinite(ref) or np.isfinite(w[i, j]):
                        checked += 1
                        assert_allclose(w[i, j], ref, rtol=1e-10, atol=1e-12, err_msg=f"{var} {th[i]} {lam[i, j]}")
                    else:
                        assert w[i, j] == ref
    assert checked > 150


def test_band_maximum_over_squeeze_is_exact(thesis):
    """At every θ the optimizer's λ' beats a dense λ' grid of the same band (the closed-form candidates miss none)."""
    from grasp2f.constraints import margin_model
    from grasp2f.optimize import _band_best_squeeze
    from grasp2f.tolerance import band_widths

    lam = np.linspace(0.0, 5.0, 1201)
    for p, load in [(thesis, NOMINAL_LOAD), (GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5)), NOMINAL_LOAD),
                    *_random_problems()[2:6]]:
        th = np.linspace(0.7, 179.3, 48)
        mm = margin_model(p, np.deg2rad(th))
        for var in ("alpha", "force", "moment"):
            v, at = _band_best_squeeze(var)(p, th, load, 5.0)
            dense = band_widths(mm.coefficients, mm.geometry_ok(), np.broadcast_to(lam, (len(th), len(lam))), load,
                                var).max(axis=1)
            fin = np.isfinite(dense)
            assert np.all(v[fin] >= dense[fin] - 1e-9 * np.maximum(1.0, dense[fin])), var
            assert np.all((v == np.inf) == (dense == np.inf)), var  # unbounded exactly where the grid says so
            again = band_widths(mm.coefficients, mm.geometry_ok(), at[:, None], load, var)[:, 0]
            assert np.array_equal(again[np.isfinite(v)], v[np.isfinite(v)])  # the value is attained at the λ' reported


def test_unbounded_force_band_is_reported_as_such():
    """No crush limit and no hand: where the nominal load's direction needs only friction, any F* holds (+inf)."""
    p = GraspProblem(1.0, (0.9, 0.3))
    res = optimize(p, "force_band", NOMINAL_LOAD, squeeze_max=5.0)
    b = res.best
    assert b.value == np.inf
    assert _band_width(p, "force", b.angle_deg, b.squeeze) == np.inf
    big = np.array([1.0, 1e3, 1e6])
    assert np.all(R.holds(reference_of(p), np.full(3, b.angle_deg), np.full(3, b.squeeze), 180.0, big)[1])


def _epsilon_reference(problem, theta_deg):
    """Ferrari–Canny L1 ε by scipy's convex hull of the four friction-cone edge wrenches (f_x, f_y, m/r)."""
    from scipy.spatial import ConvexHull

    t = np.deg2rad(theta_deg)
    s, c = np.sin(t), np.cos(t)
    pts = ((np.array([-s, c]), np.array([s, -c]), np.array([c, s])),  # P/r, û_n, û_t of contact 1 (SPEC §1)
           (np.array([s, c]), np.array([-s, -c]), np.array([c, -s])))
    w = []
    for (p, n, tt), mu in zip(pts, problem.friction):
        for sign in (1.0, -1.0):
            f = (n + sign * mu * tt) / np.hypot(1.0, mu)
            w.append([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    try:
        hull = ConvexHull(np.array(w))
    except Exception:  # a flat hull: the origin is not inside
        return 0.0
    d = -hull.equations[:, 3]  # outward normals: origin inside ⟺ every offset > 0
    return float(max(0.0, d.min()))


def test_optimize_epsilon_beats_a_dense_brute_force(thesis):
    """ε over the θ where the nominal load holds for some λ' ∈ [0, λ'max] (reference model), by scipy's hull."""
    res = optimize(thesis, "epsilon_l1", NOMINAL_LOAD, squeeze_max=5.0)
    th, lam = (g.ravel() for g in np.meshgrid(np.arange(0.5, 180.0, 0.5), np.linspace(0.0, 5.0, 101), indexing="ij"))
    ok = R.holds(reference_of(thesis), th, lam)[1].reshape(-1, 101).any(axis=1)
    grid = [_epsilon_reference(thesis, t) for t in np.arange(0.5, 180.0, 0.5)[ok]]
    assert res.best.value >= max(grid) - 1e-12
    assert_allclose(res.best.value, _epsilon_reference(thesis, res.best.angle_deg), rtol=1e-9)


def test_a_plateau_is_one_optimum_at_its_middle():
    from grasp2f.optimize import _local_maxima

    inf = np.inf
    v = np.array([0.0, 1.0, 3.0, 3.0, 3.0, 3.0, 2.0, 5.0, np.nan, inf, inf, inf])
    # the ∞ plateau runs into the domain end: its middle (10), not its edges (9, 11); then 3's plateau (3), then 5
    assert list(_local_maxima(v, 10)) == [10, 7, 3]
    assert list(_local_maxima(np.full(5, 2.0), 10)) == [2]
    assert list(_local_maxima(np.array([-inf, np.nan]), 10)) == []


def test_an_unbounded_band_is_reported_inside_its_region_not_at_a_domain_end():
    """No crush limit, no hand: at λ' = 0 the forces scale with F*, so wherever the nominal load holds every F* does.

    The optimum is +inf (null in JSON), at a grasp well inside that region (not on the singular end θ → 180°).
    """
    from grasp2f.checks import THETA_EDGE_DEG
    from grasp2f.tolerance import load_tolerance

    spec = load_config("configs/per_contact_friction.toml")
    res = optimize(spec.problem, "force_band", spec.load, squeeze_max=spec.optimize_squeeze_max)
    assert res.best.value == np.inf
    assert THETA_EDGE_DEG + 1.0 < res.best.angle_deg < 180.0 - 1.0
    for dt in (-1.0, 0.0, 1.0):  # the neighbourhood is unbounded too: not a plateau's edge
        f = load_tolerance(spec.problem, res.best.angle_deg + dt, res.best.squeeze, spec.load, ("force",)).force
        assert f.band.component(f.nominal, tol=1e-12).hi == np.inf
    assert all(o.angle_deg < 180.0 - 1.0 for o in res.others)


def test_a_window_narrower_than_the_grid_is_found_from_the_exact_theta_sets():
    from grasp2f import evaluate, feasible_angles, load_config, optimize

    from .test_roots import NARROW

    spec = load_config(NARROW)
    res = optimize(spec.problem, load=spec.load, squeeze_max=spec.optimize_squeeze_max)
    assert res.best is not None  # no angle of the 0.5° grid holds
    b = res.best
    assert bool(evaluate(spec.problem, b.angle_deg, b.squeeze).holds)
    window = feasible_angles(spec.problem, b.squeeze).feasible
    assert any(iv.lo - 1e-9 <= b.angle_deg <= iv.hi + 1e-9 for iv in window.intervals) and window.measure() < 0.02


def test_a_plateau_of_the_full_alpha_circle_is_held_at_its_middle_squeeze(tmp_path):
    """A new user's alpha_band optimum sat at the low edge of the λ' range where the band is the whole circle:
    typed back (rounded), the band had two 0.1° gaps.  The squeeze chosen is the plateau's middle: 5 % either
    side of it the band is still 360°, and the plateau's ends (found here by bisection) are about equally far."""
    from grasp2f import load_tolerance

    cfg = tmp_path / "cyl2.toml"
    cfg.write_text('[units]\nsystem = "si"\n[object]\nradius = 0.03\n[hand]\npalm_width = 0.07\n'
                   'object_height = 0.08\nfinger1 = [0.07, 0.06]\nfinger2 = [0.07, 0.06]\n[limits]\n'
                   'friction = 0.7\ncrush = 40.0\ntorque = 0.5\n[load]\nmass = 0.4\n[optimize]\nindex = "alpha_band"\n'
                   'squeeze_max = 15.0\n')
    spec = load_config(cfg)
    res = optimize(spec.problem, "alpha_band", spec.load, squeeze_max=spec.optimize_squeeze_max)
    th, lam = res.best.angle_deg, res.best.squeeze
    assert res.best.value == 360.0

    def full(x: float) -> bool:
        return load_tolerance(spec.problem, th, x, spec.load, ("alpha",)).alpha.band.as_lists() == [[0.0, 360.0]]

    assert full(lam) and full(0.95 * lam) and full(1.05 * lam)

    def edge(inside: float, outside: float) -> float:
        for _ in range(50):
            mid = 0.5 * (inside + outside)
            inside, outside = (mid, outside) if full(mid) else (inside, mid)
        return inside

    lo, hi = edge(lam, 0.0), edge(lam, spec.optimize_squeeze_max)
    assert abs((lam - lo) - (hi - lam)) <= 0.02 * (hi - lo)
