"""Load bands at a fixed grasp: closed forms against first principles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from grasp2f import GraspProblem, Load, evaluate, load_config, load_tolerance
from grasp2f.tolerance import linear_superlevel, sinusoid_superlevel

from . import reference as ref
from .conftest import random_case, reference_of

CONFIGS = Path(__file__).resolve().parents[1] / "configs"

SQ2 = math.sqrt(2.0)


def _ref_torque_line(r, theta_deg, lam, vary):
    """τ' of the independent model at two loads: (τ(0), τ(1) − τ(0)) per joint."""
    th = np.deg2rad(theta_deg)
    q = ref.ik_thesis(r["hand"], r["r"], np.array(th))
    taus = []
    for x in (0.0, 1.0):
        f, m = (x, 0.0) if vary == "force" else (1.0, x)
        C = ref.contact_forces(np.array(th), lam, 180.0, f, m)
        taus.append(ref.torques_fd(r["hand"], np.array(th), q, C))
    return taus[0], taus[1] - taus[0]


def test_thesis_bands(thesis):
    res = load_tolerance(thesis, 135.0, 1.0)
    r = reference_of(thesis)
    # α: friction binds at 135° and 225° (§5.1.1); crush and torque never bind (§5.1.2–3)
    assert_allclose(res.alpha.band.as_lists(), [[135.0, 225.0]], atol=1e-9)
    assert (res.alpha.deviation.lo, res.alpha.deviation.hi) == pytest.approx((-45.0, 45.0), abs=1e-9)
    assert res.alpha.families["crush"].as_lists() == [[0.0, 360.0]]
    assert res.alpha.families["torque"].as_lists() == [[0.0, 360.0]]
    # F*: crush (5.17): F* ≤ 2(λ' tan θ − C'max sec θ) = 3√2 − 2
    assert_allclose(res.force.families["crush"].as_lists(), [[0.0, 3 * SQ2 - 2]], rtol=1e-12)
    assert_allclose(res.force.band.as_lists(), [[0.0, 3 * SQ2 - 2]], rtol=1e-12)
    assert set(res.force.band.intervals[0].hi_binding) == {"crush contact 1", "crush contact 2"}
    # F*: torque, two-sided |τ'| ≤ 1 on the independent model's straight lines τ(F) = τ0 + F dτ
    t0, dt = _ref_torque_line(r, 135.0, 1.0, "force")
    bounds = [(np.sign(d) - t) / d for t, d in zip(t0, dt)]
    assert_allclose(res.force.families["torque"].intervals[0].hi, min(b for b in bounds if b > 0), rtol=1e-7)
    assert_allclose(res.force.constraints["torque joint 4"].intervals[0].hi, bounds[2], rtol=1e-7)
    # M*: friction ±sin θ (§5.3.1); crush (5.40); torque from the independent lines
    assert_allclose(res.moment.families["friction"].as_lists(), [[-SQ2 / 2, SQ2 / 2]], rtol=1e-12)
    crush = abs(2 * math.tan(math.radians(135)) * (1.5 - math.sin(math.radians(135))) + math.sin(math.radians(135)))
    assert_allclose(res.moment.families["crush"].as_lists(), [[-crush, crush]], rtol=1e-12)
    t0, dt = _ref_torque_line(r, 135.0, 1.0, "moment")
    ups = [(np.sign(d) - t) / d for t, d in zip(t0, dt)]
    downs = [(-np.sign(d) - t) / d for t, d in zip(t0, dt)]
    tq = res.moment.families["torque"].intervals[0]
    assert_allclose([tq.lo, tq.hi], [max(downs), min(ups)], rtol=1e-7)
    assert_allclose(res.moment.band.as_lists(), [[-SQ2 / 2, SQ2 / 2]], rtol=1e-12)


def _endpoint_checks(problem, res, var, delta):
    """Each labelled band end: holds just inside, fails just outside (independent model)."""
    r = reference_of(problem)
    band = getattr(res, var).band
    n = 0
    for iv in band:
        for end, inward, binding in ((iv.lo, 1, iv.lo_binding), (iv.hi, -1, iv.hi_binding)):
            if not binding or not math.isfinite(end) or iv.width < 4 * delta:
                continue
            vals = []
            for x in (end + inward * delta, end - inward * delta):
                kw = dict(alpha_deg=res.load.angle_deg, force=res.load.force, moment=res.load.moment)
                kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = x
                vals.append(bool(ref.holds(r, res.angle_deg, res.squeeze, **kw)[1]))
            assert vals == [True, False], (var, end, binding)
            n += 1
    return n


@pytest.mark.parametrize("seed", range(30))
def test_random_bands_agree_with_brute_force(seed):
    problem, r, lam = random_case(seed)
    rng = np.random.default_rng(1000 + seed)
    theta = float(rng.uniform(20, 160))
    load = Load(float(rng.uniform(0, 360)) if seed % 2 else 180.0, 1.0, float(rng.uniform(-0.3, 0.3)))
    res = load_tolerance(problem, theta, lam, load)
    grids = {"alpha": np.linspace(0, 360, 7201), "force": np.linspace(0, 8, 4001), "moment": np.linspace(-4, 4, 4001)}
    for var, xs in grids.items():
        kw = dict(alpha_deg=load.angle_deg, force=load.force, moment=load.moment)
        kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = xs
        _, verdict = ref.holds(r, np.full_like(xs, theta), lam, **kw)
        band = getattr(res, var).band
        member = np.array([band.contains(x) for x in xs])
        ends = np.array([e for e in band.ends() if math.isfinite(e)] or [np.inf])
        keep = np.min(np.abs(xs[:, None] - ends[None, :]), 1) > 1e-6
        assert np.array_equal(member[keep], verdict[keep]), (seed, var)
        _endpoint_checks(problem, res, var, 1e-6)


def test_band_through_zero_is_two_intervals_and_one_deviation():
    """θ = 45°, α0 = 0°: the mirror of the thesis grasp, friction band ±45° around 0°."""
    res = load_tolerance(GraspProblem(0.5, (1.0, 1.0)), 45.0, 1.0, Load(0.0), vary=["alpha"])
    assert_allclose(res.alpha.band.as_lists(), [[0.0, 45.0], [315.0, 360.0]], atol=1e-9)
    d = res.alpha.deviation
    assert_allclose([d.lo, d.hi], [-45.0, 45.0], atol=1e-9)
    assert d.lo_binding and d.hi_binding
    assert res.force is None and res.moment is None


def test_unreachable_grasp_has_empty_bands():
    from grasp2f import Hand

    p = GraspProblem(0.5, (1.0, 1.0), None, (1.0,) * 4, Hand(10.0, 10.0, (0.1, 0.1), (0.1, 0.1)))
    res = load_tolerance(p, 90.0, 1.0)
    assert not res.reachable and "reach finger 1" in res.violated
    assert res.alpha.band.is_empty and res.force.band.is_empty and res.moment.band.is_empty


def test_nominal_failure_is_reported():
    res = load_tolerance(GraspProblem(0.5, (1.0, 1.0)), 100.0, 0.0)
    assert "friction contact 1" in res.violated and res.alpha.deviation is None


@pytest.mark.parametrize("u, v, expected", [
    (1.0, -0.5, [[0.0, 2.0]]), (-1.0, 0.5, [[2.0, None]]), (1.0, 0.0, [[0.0, None]]), (-1.0, 0.0, []),
    (-1.0, -0.5, []), (1.0, 1e-300, [[0.0, None]]), (0.0, 1.0, [[0.0, None]]),
], ids=["upper", "lower", "always", "never", "never-neg", "tiny-slope", "at-zero"])
def test_linear_superlevel(u, v, expected):
    s = linear_superlevel(u, v, (0.0, math.inf), "c", zero_tol=1e-12)
    assert s.as_lists() == expected


def test_linear_superlevel_zero_slope_from_rounding_is_not_a_bound():
    s = linear_superlevel(1.0, -5e-17, (0.0, math.inf), "c", zero_tol=1e-12)
    assert s.as_lists() == [[0.0, None]]


@pytest.mark.parametrize("A, B, C, expected", [
    (1.0, 0.0, 0.0, [[0.0, 90.0], [270.0, 360.0]]),
    (0.0, 1.0, 0.0, [[0.0, 180.0], [360.0, 360.0]]),  # 0° is 360°: a set holding one holds both
    (0.0, -1.0, 0.0, [[0.0, 0.0], [180.0, 360.0]]),
    (-1.0, 0.0, 0.5, [[60.0, 300.0]]),
    (1.0, 0.0, 2.0, [[0.0, 360.0]]),
    (1.0, 0.0, -2.0, []),
], ids=["cos", "sin", "minus-sin", "shifted", "always", "never"])
def test_sinusoid_superlevel(A, B, C, expected):
    s = sinusoid_superlevel(A, B, C, "c")
    assert_allclose(np.array(s.as_lists(), float).reshape(-1, 2), np.array(expected, float).reshape(-1, 2), atol=1e-12)
    xs = np.linspace(0, 360, 3601)
    ok = A * np.cos(np.deg2rad(xs)) + B * np.sin(np.deg2rad(xs)) + C >= 0
    mem = np.array([s.contains(x) for x in xs])
    ends = np.array(s.ends() or [np.inf])
    keep = np.min(np.abs(xs[:, None] - ends[None, :]), 1) > 1e-9
    assert np.array_equal(mem[keep], ok[keep])


def test_sinusoid_tangency_is_one_direction():
    s = sinusoid_superlevel(0.0, 1.0, -1.0, "c")
    assert len(s) == 1 and s.intervals[0].lo == pytest.approx(90.0) and s.intervals[0].width < 1e-6


def test_band_ends_evaluate_to_zero_margin(thesis):
    res = load_tolerance(thesis, 120.0, 0.8)
    b = res.alpha.band.intervals[0]
    ev = evaluate(thesis, 120.0, 0.8, [b.lo, b.hi])
    for k, binding in enumerate((b.lo_binding, b.hi_binding)):
        idx = [ev.names.index(n) for n in binding]
        assert_allclose(ev.margins[k, idx], 0.0, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))
def test_sinusoid_sets_hold_0_and_360_alike(A, B, C):
    """α = 0° and α = 360° are one load direction: every α set holds both or neither."""
    s = sinusoid_superlevel(A, B, C, "c")
    assert s.contains(0.0) == s.contains(360.0)


@pytest.mark.parametrize("seed", range(40))
def test_alpha_bands_hold_the_cut_as_evaluate_does(seed):
    """Every α set of every row, family and the band holds 0° iff it holds 360°, and iff evaluate holds there
    (regression: θ = 90°, λ' = 1 holds at α = 180° and at α = 0° with torque margins exactly 0, and the band
    once lost α = 0°/360°)."""
    problem, _, lam = random_case(seed)
    theta = float(np.random.default_rng(7000 + seed).uniform(20, 160))
    res = load_tolerance(problem, theta, lam, Load(180.0), vary=["alpha"]).alpha
    for name, band in [("band", res.band), *res.families.items(), *res.constraints.items()]:
        assert band.contains(0.0) == band.contains(360.0), (seed, name)
    assert res.band.contains(0.0) == bool(evaluate(problem, theta, lam, 0.0).holds)


def test_the_thesis_hand_at_90_holds_both_vertical_loads():
    spec = load_config(CONFIGS / "whalen1988.toml")
    band = load_tolerance(spec, 90.0, 1.0, spec.load, vary=["alpha"]).alpha.band
    assert bool(evaluate(spec, 90.0, 1.0, 0.0).holds) and bool(evaluate(spec, 90.0, 1.0, 180.0).holds)
    assert band.contains(0.0) and band.contains(180.0) and band.contains(360.0)
    assert not band.contains(90.0) and not band.contains(1e-9) and not band.contains(180.0 + 1e-9)


@pytest.mark.parametrize("cfg", ["whalen1988.toml", "three_link_si.toml", "tilted_chord.toml", "can_si.toml"])
def test_many_loads_certified_together_give_each_load_alone(cfg):
    """``load_tolerances`` (a move's samples, ``motion --plot``) certifies all loads' band ends in one pass per
    round: each result is ``load_tolerance`` of that load alone — every band, binding and deviation — and the
    ends hold by evaluate's verdict (the nominal failures too)."""
    from grasp2f import load_tolerances

    p = load_config(Path(__file__).resolve().parents[1] / "configs" / cfg).problem
    rng = np.random.default_rng(len(cfg))
    loads = [Load(float(a), float(f), float(m))
             for a, f, m in zip(rng.uniform(0, 360, 25), rng.uniform(0, 3, 25), rng.uniform(-0.5, 0.5, 25))]
    loads.append(Load(170.0, 1.0, 0.0))
    many = load_tolerances(p, 110.9, 0.75, loads)
    assert len(many) == len(loads)
    for got, ld in zip(many, loads):
        assert repr(got) == repr(load_tolerance(p, 110.9, 0.75, ld))
    assert any(r.violated for r in many)  # loads the grasp fails at nominally are in the batch too
    assert any(len(r.force.band) for r in many)
    assert load_tolerances(p, 110.9, 0.75, []) == []
