"""Units and scale (issue 9, part 1): the answers do not depend on the length unit or on how
a config writes its forces.

* scale invariance: multiplying every length (r, a, h, l_ij) of a normalised config by k > 0
  leaves every θ-range, band, squeeze interval and quality index unchanged (τ' = τ/(a F) and
  M* = M/(r F) are dimensionless);
* SI ↔ normalised twins: an SI config and its hand-normalised twin (λ' = λ/F, C' = C/F,
  τ' = τ/(a F), M* = M/(r F)) give identical results;
* a torque endpoint checked in physical units: |τ_j| from virtual work with finite differences of
  the forward kinematics (tests/reference.py), times F and a, equals τ_max,j there.

Every case goes through ``load_config`` so that the config's normalisation is what is tested.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from grasp2f import disturbance_radius, epsilon_l1, feasible_angles_many, load_config, load_tolerance, squeeze_interval

from . import reference as ref

GRID = 1200  # a coarser bracketing grid keeps these many-example tests fast; ends are still refined to 1e-11°


def _hand_dict(rng, k=1.0):
    return {
        "palm_width": k * float(rng.uniform(0.5, 2.0)),  # a ≠ 1 almost surely
        "object_height": k * float(rng.uniform(0.9, 1.8)),
        "tilt_deg": float(rng.uniform(-20, 20)),
        "knuckles": "out",
        "finger1": [k * float(v) for v in rng.uniform(0.7, 1.6, 2)],
        "finger2": [k * float(v) for v in rng.uniform(0.7, 1.6, 2)],
    }


def _normalised(seed: int, k: float = 1.0) -> dict:
    rng = np.random.default_rng(seed)
    r = float(rng.uniform(0.2, 0.6))
    return {
        "object": {"radius": k * r},
        "hand": _hand_dict(rng, k),
        "limits": {"friction": [float(v) for v in rng.uniform(0.4, 1.5, 2)],
                   "crush": [float(v) for v in rng.uniform(1.0, 3.0, 2)],
                   "torque": [float(v) for v in rng.uniform(0.3, 1.5, 4)]},
        "load": {"angle_deg": float(rng.uniform(150, 210)), "moment": float(rng.uniform(-0.2, 0.2))},
        "grasp": {"angle_deg": float(rng.uniform(80, 140)), "squeeze": float(rng.uniform(0.3, 2.0))},
        "feasible": {"squeeze": [0.0, float(rng.uniform(0.3, 1.0)), float(rng.uniform(1.0, 3.0))]},
    }


def _answers(spec) -> dict:
    """Every number the analyses give, in normalised form (θ-ranges in degrees)."""
    p, load = spec.problem, spec.load
    feas = feasible_angles_many(p, spec.feasible_squeezes, load, grid_points=GRID)
    tol = load_tolerance(p, spec.grasp_angle_deg, spec.grasp_squeeze, load)
    si = squeeze_interval(p, spec.grasp_angle_deg, load)
    out = {"feasible": [r.feasible.as_lists() for r in feas],
           "families": [{f: s.as_lists() for f, s in r.families.items()} for r in feas],
           "bindings": [[(iv.lo_binding, iv.hi_binding) for iv in r.feasible] for r in feas],
           "bands": {v: getattr(tol, v).band.as_lists() for v in ("alpha", "force", "moment")},
           "squeeze": [si.lo, si.hi], "squeeze_bind": (si.lo_binding, si.hi_binding),
           "eps": float(epsilon_l1(p, spec.grasp_angle_deg)),
           "radius": float(disturbance_radius(p, spec.grasp_angle_deg, spec.grasp_squeeze, load.angle_deg,
                                              load.force, load.moment)[0])}
    return out


def _flat(x):
    if isinstance(x, dict):
        return [v for key in sorted(x) for v in _flat(x[key])]
    if isinstance(x, (list, tuple)):
        return [v for item in x for v in _flat(item)]
    return [math.nan if x is None else float(x)]


def _same(a: dict, b: dict, atol=1e-8, rtol=1e-9):
    assert a["bindings"] == b["bindings"] and a["squeeze_bind"] == b["squeeze_bind"]
    for key in ("feasible", "families", "bands", "squeeze", "eps", "radius"):
        fa, fb = np.array(_flat(a[key])), np.array(_flat(b[key]))
        assert fa.shape == fb.shape, key
        assert_allclose(fa, fb, atol=atol, rtol=rtol, equal_nan=True, err_msg=key)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), log_k=st.floats(-3.0, 3.0))
def test_scaling_every_length_changes_nothing(seed, log_k):
    base = _answers(load_config(_normalised(seed)))
    scaled = _answers(load_config(_normalised(seed, 10.0 ** log_k)))
    _same(base, scaled)


def _si_twin(seed: int) -> tuple[dict, dict]:
    """An SI config (m, N, N·m) and its normalisation written by hand."""
    rng = np.random.default_rng(seed + 555)
    mass, g = float(rng.uniform(0.1, 3.0)), 9.80665
    F = mass * g
    n = _normalised(seed, k=1.0)
    k = float(rng.uniform(0.02, 0.2))  # metres per normalised length unit
    r = n["object"]["radius"] * k
    hand = {**n["hand"], "palm_width": n["hand"]["palm_width"] * k, "object_height": n["hand"]["object_height"] * k,
            "finger1": [v * k for v in n["hand"]["finger1"]], "finger2": [v * k for v in n["hand"]["finger2"]]}
    a = hand["palm_width"]
    crush_N = [float(v) for v in rng.uniform(1.0, 3.0, 2) * F]
    torque_Nm = [float(v) for v in rng.uniform(0.3, 1.5, 4) * a * F]
    lam_N, moment_Nm = float(rng.uniform(0.3, 2.0)) * F, float(rng.uniform(-0.2, 0.2)) * r * F
    squeezes_N = [0.0, float(rng.uniform(0.3, 1.0)) * F, float(rng.uniform(1.0, 3.0)) * F]
    si = {"units": {"system": "si"}, "object": {"radius": r}, "hand": hand,
          "limits": {"friction": n["limits"]["friction"], "crush": crush_N, "torque": torque_Nm},
          "load": {"mass": mass, "angle_deg": n["load"]["angle_deg"], "moment": moment_Nm},
          "grasp": {"angle_deg": n["grasp"]["angle_deg"], "squeeze": lam_N}, "feasible": {"squeeze": squeezes_N}}
    twin = {"object": {"radius": r}, "hand": hand,
            "limits": {"friction": n["limits"]["friction"], "crush": [c / F for c in crush_N],
                       "torque": [t / (a * F) for t in torque_Nm]},
            "load": {"angle_deg": n["load"]["angle_deg"], "moment": moment_Nm / (r * F)},
            "grasp": {"angle_deg": n["grasp"]["angle_deg"], "squeeze": lam_N / F},
            "feasible": {"squeeze": [s / F for s in squeezes_N]}}
    return si, twin


@pytest.mark.parametrize("seed", range(8))
def test_si_config_and_its_normalised_twin_agree(seed):
    si, twin = _si_twin(seed)
    assert si["hand"]["palm_width"] != 1.0
    _same(_answers(load_config(si)), _answers(load_config(twin)), rtol=1e-9)


def _torque_ends(spec):
    """(θ, joint index, τmax in N·m) of every torque-bound end of the torque family."""
    out = []
    for res in feasible_angles_many(spec.problem, spec.feasible_squeezes, spec.load, grid_points=GRID):
        for name, s in res.constraints.items():
            if not name.startswith("torque joint"):
                continue
            j = (1, 2, 4, 5).index(int(name.split()[-1]))
            for iv in s:
                for end, b in ((iv.lo, iv.lo_binding), (iv.hi, iv.hi_binding)):
                    if b == (name,):
                        out.append((res.squeeze, end, j))
    return out


@pytest.mark.parametrize("seed", range(10))
def test_torque_endpoint_in_physical_units(seed):
    si, _ = _si_twin(seed)
    spec = load_config(si)
    F, a = spec.force_scale, si["hand"]["palm_width"]
    hand = dict(a=a, h=si["hand"]["object_height"], psi=si["hand"]["tilt_deg"], knuckles="out",
                f1=tuple(si["hand"]["finger1"]), f2=tuple(si["hand"]["finger2"]))
    ends = _torque_ends(spec)
    for lam, theta_deg, j in ends:
        th = np.array(math.radians(theta_deg))
        C = ref.contact_forces(th, lam, spec.load.angle_deg, 1.0, spec.load.moment) * F  # newtons
        q = ref.ik_thesis(hand, spec.problem.radius, th)
        f = ref.contact_force_vectors_palm(hand, th, C)  # N, palm frame
        dq = np.zeros(4)
        dq[j] = 1e-6
        dP = (ref.fk(hand, q + dq) - ref.fk(hand, q - dq))[(0, 0, 1, 1)[j]] / 2e-6  # m / rad
        tau = float(np.dot(dP, f[(0, 0, 1, 1)[j]]))  # N·m
        assert_allclose(abs(tau), si["limits"]["torque"][j], rtol=1e-6)
    # the random hands do produce torque-bound ends (the check above is not vacuous)
    if seed in (0, 1, 2):
        assert ends
