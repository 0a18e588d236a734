"""θ-ranges: closed-form reference cases, endpoint checks, brute force."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import GraspProblem, evaluate, feasible_angles

from . import reference as ref
from .conftest import THESIS_HAND, random_case

ATAN_HALF = math.degrees(math.atan(0.5))  # 26.565051177077990
CRUSH1_HI = math.degrees(math.atan(0.5) + math.pi - math.asin(2 / math.sqrt(5)))  # 143.130102354156
# clearance of the thesis hand (knuckles out): the distal link is tangent to the object where
# |J − B| = l11 with J = P ± l12 û_t, i.e. 2.5 − sin θ/2 + cos θ ± (cos θ + 2 sin θ) = 1
# (docs/thesis-errata.md): sin θ = 3/5 (θ = arctan 3/4) and 3 sin θ + 4 cos θ = −3 (θ = 180° − arctan 7/24)
CLEAR_LO = math.degrees(math.atan(3 / 4))  # 36.869897645844
CLEAR_HI = 180.0 - math.degrees(math.atan(7 / 24))  # 163.739795291688

# (id, problem kwargs, λ', family or "all", exact interval list) — every value derived in closed form:
# friction under the nominal load: β1 = 90° − θ + arctan(1/(2λ')), |β1| ≤ 45°;
# unisense: (2λ' sin θ − cos θ)/2 ≥ 0 (4.14); crush: (2λ' sin θ − cos θ)/2 ≤ C'max;
# torque joint 1 (ψ = 0): τ'1 = −λ'(h + r cos θ) + (a/2 − r sin θ)/2 ≥ −1 ⟺ 2 cos θ + sin θ ≤ 1.
THESIS = dict(radius=0.5, friction=(1.0, 1.0), crush=(1.5, 1.5), torque=(1.0,) * 4, hand=THESIS_HAND)
CASES = [
    ("friction-lam1", THESIS, 1.0, "friction", [[45 + ATAN_HALF, 135 + ATAN_HALF]]),
    ("friction-lam0", THESIS, 0.0, "friction", [[135.0, 180.0]]),
    ("unisense-lam1", THESIS, 1.0, "unisense", [[ATAN_HALF, 180.0]]),
    ("unisense-lam0", THESIS, 0.0, "unisense", [[90.0, 180.0]]),
    ("torque-lam1", THESIS, 1.0, "torque", [[90.0, 180.0]]),
    ("crush1.5-lam1", THESIS, 1.0, "crush", [[0.0, 180.0]]),
    ("crush1-lam1", {**THESIS, "crush": (1.0, 1.0)}, 1.0, "crush", [[0.0, 90.0], [CRUSH1_HI, 180.0]]),
    ("all-lam1", THESIS, 1.0, "all", [[90.0, 135 + ATAN_HALF]]),
    ("all-lam0", THESIS, 0.0, "all", [[135.0, CLEAR_HI]]),
    ("all-lam0-no-clearance", {**THESIS, "hand": replace(THESIS_HAND, clearance=False)}, 0.0, "all", [[135.0, 180.0]]),
    ("clearance-out", THESIS, 1.0, "clearance", [[CLEAR_LO, CLEAR_HI]]),
    ("clearance-in", {**THESIS, "hand": replace(THESIS_HAND, knuckles="in")}, 1.0, "clearance", []),
    ("mu0.5-lam2", {**THESIS, "friction": (0.5, 0.5)}, 2.0, "friction",
     [[90 - math.degrees(math.atan(0.5)) + math.degrees(math.atan(0.25)),
       90 + math.degrees(math.atan(0.5)) + math.degrees(math.atan(0.25))]]),
]


@pytest.mark.parametrize("pid, kw, lam, family, expected", CASES, ids=[c[0] for c in CASES])
def test_reference_cases(pid, kw, lam, family, expected):
    res = feasible_angles(GraspProblem(**kw), lam)
    got = res.feasible if family == "all" else res.families[family]
    assert len(got) == len(expected)
    if expected:
        assert_allclose(np.array(got.as_lists(), float), np.array(expected), atol=1e-9, rtol=0)


def test_bindings_of_the_thesis_example(thesis):
    iv = feasible_angles(thesis, 1.0).feasible.intervals[0]
    assert iv.lo_binding == ("torque joint 1", "torque joint 4")
    assert set(iv.hi_binding) == {"friction contact 1", "friction contact 2"}


def _check_endpoints(problem, res, delta=1e-6):
    """Each labelled end: binding margin ≈ 0, holds just inside, fails just outside."""
    lam, load = res.squeeze, res.load
    groups = [(res.feasible, None)] + [(s, name) for name, s in res.constraints.items()]
    n_checked = 0
    for s, only in groups:
        for iv in s:
            for end, inward, binding in ((iv.lo, +1, iv.lo_binding), (iv.hi, -1, iv.hi_binding)):
                if not binding or iv.width < 4 * delta:
                    continue
                inside = evaluate(problem, end + inward * delta, lam, load.angle_deg, load.force, load.moment)
                outside = evaluate(problem, end - inward * delta, lam, load.angle_deg, load.force, load.moment)
                at = evaluate(problem, end, lam, load.angle_deg, load.force, load.moment)
                idx = [inside.names.index(b) for b in binding]
                if only is None:
                    assert inside.holds and not outside.holds, (end, binding)
                else:
                    k = inside.names.index(only)
                    assert inside.holds_each[k] and not outside.holds_each[k], (only, end)
                assert np.all(at.margins[idx] > -1e-9), (end, binding, at.margins[idx])
                assert np.min(np.abs(at.margins[idx])) < 1e-8, (end, binding, at.margins[idx])
                n_checked += 1
    return n_checked


@pytest.mark.parametrize("lam", [0.0, 0.35, 1.0, 2.0, 5.0])
def test_thesis_endpoints_hold_inside_fail_outside(thesis, lam):
    assert _check_endpoints(thesis, feasible_angles(thesis, lam)) > 0


def _near_end(theta, s, tol):
    ends = np.array(s.ends() or [np.inf])
    return np.min(np.abs(theta[:, None] - ends[None, :]), axis=1) < tol


@pytest.mark.parametrize("seed", range(24))
def test_random_configs_agree_with_independent_brute_force(seed):
    problem, r, lam = random_case(seed)
    alpha = 180.0 if seed % 3 else float(np.random.default_rng(seed).uniform(120, 240))
    from grasp2f import Load

    load = Load(alpha, 1.0, 0.0 if seed % 2 else 0.2)
    res = feasible_angles(problem, lam, load)
    theta = np.linspace(0.05, 179.95, 40001)
    fam, allok = ref.holds(r, theta, lam, load.angle_deg, load.force, load.moment)
    member = np.array([res.feasible.contains(t) for t in theta])
    keep = ~_near_end(theta, res.feasible, 1e-6)
    assert np.array_equal(member[keep], allok[keep]), f"seed {seed}"
    for name, verdict in fam.items():
        s = res.families[name]
        mem = np.array([s.contains(t) for t in theta])
        k = ~_near_end(theta, s, 1e-6)
        assert np.array_equal(mem[k], verdict[k]), f"seed {seed} family {name}"
    _check_endpoints(problem, res)


def test_no_hand_means_no_reach_or_torque():
    res = feasible_angles(GraspProblem(0.5, (1.0, 1.0)), 1.0)
    assert set(res.families) == {"unisense", "friction"}


def test_unreachable_everywhere_is_a_result_not_a_crash():
    from grasp2f import Hand

    tiny = Hand(10.0, 10.0, (0.1, 0.1), (0.1, 0.1))
    res = feasible_angles(GraspProblem(0.5, (1.0, 1.0), None, (1.0,) * 4, tiny), 1.0)
    assert res.feasible.is_empty and res.families["reach"].is_empty and res.families["torque"].is_empty


def test_narrow_feature_between_grid_points_is_found():
    """A feasible sliver narrower than one grid cell is found by the extremum search."""
    # crush limit just above the peak of C'n = (2 sin θ − cos θ)/2 = √5/2 at θ* = 116.565°:
    # infeasible except |θ − θ*| ≲ 0.0256°; with C'max slightly below the peak: nothing.
    peak = math.sqrt(5) / 2
    theta_star = 90 + ATAN_HALF
    # crush limit a hair below the peak: it fails only on a sliver around θ*, far inside one cell
    eps = 1e-7
    res = feasible_angles(GraspProblem(0.5, (1e6, 1e6), (peak - eps, peak - eps)), 1.0, grid_points=90)
    crush = res.families["crush"]
    assert len(crush) == 2
    gap = crush.intervals[1].lo - crush.intervals[0].hi
    # exact: √5/2 cos(θ − θ*) = peak − eps ⇒ half-width = arccos(1 − eps/peak)
    assert_allclose(gap / 2, math.degrees(math.acos(1 - eps / peak)), rtol=1e-5)
    assert_allclose((crush.intervals[1].lo + crush.intervals[0].hi) / 2, theta_star, atol=1e-7)


def test_touching_from_inside_keeps_the_set_whole():
    """C'max exactly at the peak: the crush set is all θ (touching counts as holding)."""
    peak = math.sqrt(5) / 2
    res = feasible_angles(GraspProblem(0.5, (1e6, 1e6), (peak, peak)), 1.0, grid_points=90)
    assert res.families["crush"].as_lists() == [[0.0, 180.0]]


def test_touching_from_outside_gives_a_single_point():
    """λ' = 1/2, α = 270°: 2 sin θ · C'1n = sin²θ − 1 = −cos²θ ≤ 0, zero only at θ = 90°."""
    from grasp2f import Load

    res = feasible_angles(GraspProblem(0.5, (1.0, 1.0)), 0.5, Load(270.0))
    pts = res.constraints["unisense contact 1"].as_lists()
    # a double root is only as sharp as float64 lets −cos²θ differ from 0: ~√eps rad
    assert len(pts) == 1 and pts[0][1] - pts[0][0] < 2e-6
    assert_allclose(np.mean(pts[0]), 90.0, atol=1e-9)
    assert res.constraints["unisense contact 2"].is_empty is False


_OFFSET_HAND = """[units]
system = "si"
[object]
shape = "ellipse"
semi_axes = [0.035, 0.025]
[hand]
palm_width = 0.06
object_height = 0.085
finger1 = [0.055, 0.045, 0.025]
finger2 = [0.055, 0.045, 0.025]
tip_radius = [0.004, 0.005]
link_width = 0.010
object_offset = 0.004
posture_deg = 10.0
joint_limits_deg = [[15, 170], [-150, 10], [-70, 70], [10, 165], [-10, 150], [-70, 70]]
[limits]
friction = 0.5
crush = 30.0
torque = [0.8, 0.5, 0.15, 0.8, 0.5, 0.15]
[load]
mass = 0.3
"""


@pytest.mark.parametrize("cfg", ["offset_hand", "three_link_si.toml"])
def test_a_reach_binding_names_only_a_finger_whose_reach_ends_there(tmp_path, cfg):
    """A new user's hand with its object off the midline: finger 1 reaches from 71.42°, finger 2 from 75.92°,
    and the pair clearance rows (which need both fingers) were said to end by "reach fingers 1, 2" at 75.92°.
    Every end bound by "reach finger i" is an end of finger i's own reach set."""
    from grasp2f import feasible_angles, load_config

    path = tmp_path / "hand.toml"
    if cfg == "offset_hand":
        path.write_text(_OFFSET_HAND)
    else:
        path = Path(__file__).resolve().parents[1] / "configs" / cfg
    spec = load_config(path)
    seen = 0
    for lam in (0.3, 0.68, 2.0):
        res = feasible_angles(spec.problem, lam, spec.load)
        sets = {**res.constraints, **res.families}
        for name, s in sets.items():
            for iv in s.intervals:
                for x, bind in ((iv.lo, iv.lo_binding), (iv.hi, iv.hi_binding)):
                    for b in bind:
                        if b.startswith("reach finger") and name != b:
                            ends = [e for v in res.constraints[b].intervals for e in (v.lo, v.hi)]
                            assert min(abs(e - x) for e in ends) <= 1e-9 * max(1.0, x), (name, x, b, ends)
                            seen += 1
    assert seen > 0
