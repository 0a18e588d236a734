"""The hand extensions from first principles: object offset, rounded fingertips, joint limits.

Every expected value here is computed independently of grasp2f's model package: the contact points
and frames from the definitions of docs/model.md §3, the inverse kinematics by the law of cosines and
atan2, the fingertip as a point rigidly attached to the distal link, its Jacobian by central finite
differences of that forward kinematics, and the torques by virtual work τ_j = (∂P/∂φ_j) · f.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from grasp2f import ConfigError, ModelError, evaluate, feasible_angles, load_config
from grasp2f.config import parse_config, read_toml, thesis_example
from grasp2f.problem import GraspProblem, Hand

ROOT = Path(__file__).resolve().parents[1]


def _random_hand(rng, *, knuckles=None, limits=None):
    a = rng.uniform(0.6, 1.4)
    r = rng.uniform(0.3, 0.6)
    h = r + rng.uniform(0.3, 0.9)
    hand = Hand(a, h, (rng.uniform(0.7, 1.3), rng.uniform(0.7, 1.3)), (rng.uniform(0.7, 1.3), rng.uniform(0.7, 1.3)),
                tilt_deg=rng.uniform(-20, 20), knuckles=knuckles or rng.choice(["out", "in"]), clearance=False,
                object_offset=rng.uniform(-0.2, 0.2), tip_radius=(rng.uniform(0, 0.15), rng.uniform(0, 0.15)),
                joint_limits_deg=limits)
    return GraspProblem(r, (1.0, 1.0), None, (1.0, 1.0, 1.0, 1.0), hand)


def _contacts(problem, theta_deg):
    """Contact points, outward normals and contact frames in the palm frame, from the definitions."""
    hand, r = problem.hand, problem.radius
    out = []
    for i, ang in ((0, math.radians(theta_deg + hand.tilt_deg)), (1, math.radians(theta_deg - hand.tilt_deg))):
        s, c = math.sin(ang), math.cos(ang)
        n_out = np.array([-s, c]) if i == 0 else np.array([s, c])
        un = -n_out
        ut = np.array([c, s]) if i == 0 else np.array([c, -s])
        p = np.array([hand.object_offset, hand.object_height]) + r * n_out
        out.append((p, n_out, un, ut))
    return out


def _ik(l1, l2, base, target, sign):
    """Two-link IK by the law of cosines: (φ_base, φ_elbow) in radians, or None when out of reach."""
    x, y = target - base
    d2 = x * x + y * y
    cq = (d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not -1.0 <= cq <= 1.0:
        return None
    q2 = sign * math.acos(cq)
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    q1 = math.atan2(math.sin(q1), math.cos(q1))
    return q1, q2


def _fk_contact(l1, l2, base, q1, q2, offset):
    """The contact point as a point of the distal link: link end plus a fixed offset in the link's frame."""
    a12 = q1 + q2
    end = base + l1 * np.array([math.cos(q1), math.sin(q1)]) + l2 * np.array([math.cos(a12), math.sin(a12)])
    ca, sa = math.cos(a12), math.sin(a12)
    return end + np.array([ca * offset[0] - sa * offset[1], sa * offset[0] + ca * offset[1]])


def test_torques_are_the_virtual_work_of_the_force_at_the_contact_point():
    rng = np.random.default_rng(22)
    checked, worst = 0, 0.0
    while checked < 60:
        p = _random_hand(rng)
        hand = p.hand
        theta = rng.uniform(20, 160)
        lam, alpha, force, moment = rng.uniform(0, 2), rng.uniform(0, 360), rng.uniform(0, 2), rng.uniform(-0.5, 0.5)
        ev = evaluate(p, theta, lam, alpha, force, moment)
        if not np.all(np.isfinite(ev.torques)):
            continue
        s_k = -1 if hand.knuckles == "out" else 1
        cts = _contacts(p, theta)
        for i, (links, base, sign, joint_cols) in enumerate((
                (hand.finger1, np.array([-hand.palm_width / 2, 0.0]), s_k, (0, 1)),
                (hand.finger2, np.array([hand.palm_width / 2, 0.0]), -s_k, (2, 3)))):
            pc, n_out, un, ut = cts[i]
            tip = pc + hand.tip_radius[i] * n_out  # the disc centre: what the links reach
            q = _ik(*links, base, tip, sign)
            assert q is not None
            np.testing.assert_allclose(np.radians(ev.joints_deg[list(joint_cols)]), q, atol=1e-9)
            a12 = q[0] + q[1]
            d = pc - tip  # the contact point in the distal link's frame
            offset = (math.cos(a12) * d[0] + math.sin(a12) * d[1], -math.sin(a12) * d[0] + math.cos(a12) * d[1])
            np.testing.assert_allclose(_fk_contact(*links, base, *q, offset), pc, atol=1e-12)
            f = ev.forces[2 * i] * un + ev.forces[2 * i + 1] * ut  # the force the fingertip applies to the object
            step = 1e-6
            for k in range(2):
                dq = np.zeros(2)
                dq[k] = step
                jac = (_fk_contact(*links, base, *(np.array(q) + dq), offset)
                       - _fk_contact(*links, base, *(np.array(q) - dq), offset)) / (2 * step)
                tau = jac @ f / hand.palm_width
                err = abs(tau - ev.torques[joint_cols[k]])
                worst = max(worst, err)
                assert err < 1e-8, (theta, i, k, tau, ev.torques)
        checked += 1
    assert worst < 1e-8


def test_equilibrium_holds_with_offset_and_rounded_tips():
    """W·C' = −F_ext about the object centre: the hand changes where the fingers are, never the forces."""
    rng = np.random.default_rng(5)
    for _ in range(40):
        p = _random_hand(rng)
        theta, lam = rng.uniform(5, 175), rng.uniform(0, 3)
        alpha, force, moment = rng.uniform(0, 360), rng.uniform(0, 2), rng.uniform(-1, 1)
        ev = evaluate(p, theta, lam, alpha, force, moment)
        t = math.radians(theta)
        s, c = math.sin(t), math.cos(t)
        pts = [np.array([-s, c]), np.array([s, c])]  # contacts / r, object frame
        frames = [(np.array([s, -c]), np.array([c, s])), (np.array([-s, -c]), np.array([c, -s]))]
        total_f, total_m = np.zeros(2), 0.0
        for i in range(2):
            f = ev.forces[2 * i] * frames[i][0] + ev.forces[2 * i + 1] * frames[i][1]
            total_f += f
            total_m += pts[i][0] * f[1] - pts[i][1] * f[0]
        load = force * np.array([-math.sin(math.radians(alpha)), math.cos(math.radians(alpha))])
        np.testing.assert_allclose(total_f, -load, atol=1e-12)
        assert abs(total_m + moment) < 1e-12
        squeeze = (frames[0][0] * ev.forces[0] + frames[0][1] * ev.forces[1]
                   - frames[1][0] * ev.forces[2] - frames[1][1] * ev.forces[3])[0] / 2
        assert abs(squeeze - lam) < 1e-12


def _joint_angles_independent(p, theta):
    """φ1, φ2, φ4, φ5 in degrees from the independent IK, or None where a finger cannot reach."""
    hand = p.hand
    s_k = -1 if hand.knuckles == "out" else 1
    cts = _contacts(p, theta)
    out = []
    for i, (links, bx, sign) in enumerate(((hand.finger1, -hand.palm_width / 2, s_k),
                                           (hand.finger2, hand.palm_width / 2, -s_k))):
        pc, n_out, _, _ = cts[i]
        q = _ik(*links, np.array([bx, 0.0]), pc + hand.tip_radius[i] * n_out, sign)
        if q is None:
            return None
        out += [math.degrees(q[0]), math.degrees(q[1])]
    return out


def test_every_joint_limit_end_flips_an_independent_test():
    """Limits chosen to cut through the joint-angle curves: every θ-end of the family flips the verdict."""
    rng = np.random.default_rng(7)
    ends = 0
    for trial in range(12):
        base = _random_hand(rng, knuckles="out")
        thetas = np.linspace(10, 170, 33)
        angles = np.array([_joint_angles_independent(base, t) or [np.nan] * 4 for t in thetas])
        if np.isnan(angles).all():
            continue
        lo = np.nanpercentile(angles, 30, axis=0)
        hi = np.nanpercentile(angles, 85, axis=0)
        limits = tuple((float(a), float(b)) for a, b in zip(lo, hi))
        hand = Hand(base.hand.palm_width, base.hand.object_height, base.hand.finger1, base.hand.finger2,
                    base.hand.tilt_deg, "out", False, base.hand.object_offset, base.hand.tip_radius, limits)
        p = GraspProblem(base.radius, (1.0, 1.0), None, None, hand)
        res = feasible_angles(p, 1.0)
        fam = res.families["joint_limits"]

        def inside(t, p=p, limits=limits):
            q = _joint_angles_independent(p, t)
            return q is not None and all(a <= x <= b for x, (a, b) in zip(q, limits))

        for iv in fam.intervals:
            for end, direction in ((iv.lo, -1.0), (iv.hi, 1.0)):
                if end <= 1e-6 or end >= 180 - 1e-6:
                    continue
                d = max(1e-9, abs(end) * 1e-12) * 1e3
                assert inside(end - direction * d), (trial, end)
                assert not inside(end + direction * d), (trial, end)
                ends += 1
        # a dense independent scan agrees with the set
        ends_here = fam.ends()
        for t in np.linspace(0.5, 179.5, 719):
            if all(abs(t - e) > 1e-6 for e in ends_here):
                assert inside(float(t)) == fam.contains(float(t)), (trial, t)
    assert ends >= 10


def test_defaults_give_the_same_bits_on_every_config():
    """object_offset = 0, tip_radius = 0 written out: every margin, force, torque and angle the same."""
    for path in sorted((ROOT / "configs").glob("*.toml")):
        data, _ = read_toml(str(path))
        if "hand" not in data or {"object_offset", "tip_radius"} & set(data["hand"]):
            continue
        spec = load_config(data)
        explicit = dict(data, hand=dict(data["hand"], object_offset=0.0, tip_radius=[0.0, 0.0]))
        spec2 = load_config(explicit)
        assert spec2.normalized_dict() == spec.normalized_dict()
        th = np.linspace(1.0, 179.0, 301)
        a, b = evaluate(spec, th, 1.0), evaluate(spec2, th, 1.0)
        for name in ("forces", "torques", "joints_deg", "margins", "holds"):
            assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), (path.name, name)


@pytest.mark.parametrize("key, value, field, words", [
    ("tip_radius", -0.1, "hand.tip_radius", "≥ 0"),
    ("tip_radius", [0.1, 0.2, 0.3], "hand.tip_radius", "per finger"),
    ("object_offset", "x", "hand.object_offset", "must be a number"),
    ("joint_limits_deg", [[0, 10]] * 3, "hand.joint_limits_deg", "4 [lo, hi] pairs"),
    ("joint_limits_deg", [[0, 10], [0, 10], [0, 200], [0, 10]], "hand.joint_limits_deg[2][1]", "≤ 180"),
    ("joint_limits_deg", [[0, 10], [20, 10], [0, 10], [0, 10]], "hand.joint_limits_deg", "lo ≤ hi"),
])
def test_bad_hand_extensions_name_the_field(key, value, field, words):
    d = thesis_example()
    d["hand"][key] = value
    with pytest.raises(ConfigError) as exc:
        parse_config(d)
    text = str(exc.value)
    assert f"{field}:" in text and words in text, text


def test_model_refuses_bad_extensions():
    with pytest.raises(ModelError, match="tip_radius"):
        Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), tip_radius=-1.0)
    with pytest.raises(ModelError, match="joint_limits_deg"):
        Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), joint_limits_deg=((0, 1),) * 3)
    with pytest.raises(ModelError, match="joint 2"):
        Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), joint_limits_deg=((0, 1), (5, 1), (0, 1), (0, 1)))
    with pytest.raises(ModelError, match="object_offset"):
        Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), object_offset=math.inf)
    assert Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), tip_radius=0.25).tip_radius == (0.25, 0.25)
