"""How hard may I squeeze? The closed-form interval vs a Kerr–Roth LP (scipy HiGHS) and a λ' scan."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import linprog

from grasp2f import Load
from grasp2f.squeeze import squeeze_interval, squeeze_range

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
        clear = ref.clearance(r["hand"], r["r"], np.array(th), q).values()
        if r["hand"].get("clearance", True) and not all(bool(v) for v in clear):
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
        out.append(sign * res.fun if res.status == 0 else -sign * math.inf)  # unbounded: min → −inf, max → +inf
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


def test_unbounded_squeeze_matches_lp_and_the_scalar_path():
    """No crush and no torque limit: λ'max often unbounded (LP: unbounded); scalar path = batch = LP, 16 × 25 grasps."""
    unbounded = 0
    for seed in range(16):
        problem, r, _ = random_case(seed, crush=False, torque=False)
        rng = np.random.default_rng(seed + 101)
        th, al, mo = rng.uniform(20, 160, 25), rng.uniform(120, 240, 25), rng.uniform(-0.3, 0.3, 25)
        lo, hi = squeeze_range(problem, th, al, 1.0, mo)
        for k in range(25):
            load = Load(float(al[k]), 1.0, float(mo[k]))
            si = squeeze_interval(problem, float(th[k]), load)
            lp = _lp_squeeze(r, float(th[k]), load)
            if lp is None or lp[0] > lp[1] + 1e-9:
                assert not si.holds and np.isnan(lo[k]) and np.isnan(hi[k]), (seed, k, si)
                continue
            assert si.holds, (seed, k, lp, si.conflict)
            assert (si.lo, si.hi) == (lo[k], hi[k])  # the scalar path on Python floats rounds like the arrays
            assert_allclose([si.lo, si.hi], lp, atol=1e-6, rtol=1e-6)  # inf == inf included
            unbounded += si.hi == math.inf
    assert unbounded >= 20
