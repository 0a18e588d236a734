"""The ellipse from first principles, and its reduction to the circle.

Expected values are computed here independently of grasp2f's model: the contact point from the
ellipse's implicit function, the contact forces by solving the four equations (force and moment
balance about the centre, the squeeze λ' = (f1 − f2)·x̂_o / 2) with numpy.linalg.solve, segment–ellipse
contact by the roots of the quadratic along the segment.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp2f import ConfigError, GraspProblem, Hand, Load, ModelError, evaluate, feasible_angles, load_config
from grasp2f.cli import app
from grasp2f.config import read_toml
from grasp2f.model.grasp import contact_forces, grasp_matrix
from grasp2f.model.shape import Circle, Ellipse

ROOT = Path(__file__).resolve().parents[1]


def _independent_forces(axes, theta_deg, lam, alpha_deg, force, moment):
    """C' from the four equations of equilibrium and the squeeze, solved numerically (object frame)."""
    ax, ay = axes
    r = math.sqrt(ax * ay)
    t = math.radians(theta_deg)
    s, c = math.sin(t), math.cos(t)
    p = []
    for sx in (-1.0, 1.0):  # the boundary point whose outward normal is (sx sin θ, cos θ): ∇F ∥ normal
        k = 1.0 / math.sqrt((ax * s) ** 2 + (ay * c) ** 2)
        p.append(np.array([sx * ax * ax * s * k, ay * ay * c * k]) / r)
    un = [np.array([s, -c]), np.array([-s, -c])]
    ut = [np.array([c, s]), np.array([c, -s])]
    a = np.zeros((4, 4))
    for i in range(2):
        for j, u in enumerate((un[i], ut[i])):
            col = 2 * i + j
            a[0, col], a[1, col] = u
            a[2, col] = p[i][0] * u[1] - p[i][1] * u[0]
            a[3, col] = (1.0 if i == 0 else -1.0) * u[0] / 2.0
    al = math.radians(alpha_deg)
    rhs = np.array([force * math.sin(al), -force * math.cos(al), -moment, lam])
    return np.linalg.solve(a, rhs)


def test_contact_points_have_the_normals_that_name_them():
    rng = np.random.default_rng(1)
    for _ in range(50):
        e = Ellipse((rng.uniform(0.2, 2), rng.uniform(0.2, 2)))
        ax, ay = e.semi_axes
        t = rng.uniform(1e-3, math.pi - 1e-3)
        x1, y1, x2, y2 = e.contact_offsets(math.sin(t), math.cos(t), math.sin(t), math.cos(t))
        for x, y, n in ((x1, y1, (-math.sin(t), math.cos(t))), (x2, y2, (math.sin(t), math.cos(t)))):
            assert abs((x / ax) ** 2 + (y / ay) ** 2 - 1) < 1e-14
            g = np.array([x / ax**2, y / ay**2])
            assert np.allclose(g / np.linalg.norm(g), n, atol=1e-14)


def test_forces_solve_equilibrium_and_the_squeeze_for_random_ellipses():
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(200):
        axes = (rng.uniform(0.2, 2), rng.uniform(0.2, 2))
        e = Ellipse(axes)
        theta, lam = rng.uniform(2, 178), rng.uniform(0, 3)
        alpha, force, moment = rng.uniform(0, 360), rng.uniform(0, 3), rng.uniform(-2, 2)
        expected = _independent_forces(axes, theta, lam, alpha, force, moment)
        q = np.array([lam, -force * math.sin(math.radians(alpha)), force * math.cos(math.radians(alpha)), moment])
        got = contact_forces(math.radians(theta), q, shape=e)
        worst = max(worst, float(np.max(np.abs(got - expected)) / max(1.0, np.max(np.abs(expected)))))
        w = grasp_matrix(math.radians(theta), shape=e)
        np.testing.assert_allclose(w @ got, -q[1:], atol=1e-12)  # W C' = −F_ext, moments about the centre
    assert worst < 1e-12


def test_evaluate_on_an_ellipse_hand_matches_the_independent_forces():
    rng = np.random.default_rng(3)
    for _ in range(20):
        axes = (rng.uniform(0.3, 0.6), rng.uniform(0.3, 0.6))
        hand = Hand(1.0, 1.2, (1.0, 1.0), (1.0, 1.0), tilt_deg=rng.uniform(-15, 15), object_offset=rng.uniform(-.1, .1),
                    tip_radius=rng.uniform(0, 0.1))
        p = GraspProblem.ellipse(axes, (1.0, 1.0), None, (1.0,) * 4, hand)
        theta, lam, alpha, force, moment = rng.uniform(20, 160), 1.0, rng.uniform(0, 360), 1.3, rng.uniform(-1, 1)
        ev = evaluate(p, theta, lam, alpha, force, moment)
        np.testing.assert_allclose(ev.forces, _independent_forces(axes, theta, lam, alpha, force, moment), atol=1e-12)


def _segment_meets_ellipse(a, b, centre, axes, psi):
    """Whether the closed segment ab meets the open ellipse: roots of the quadratic along the segment."""
    cp, sp = math.cos(psi), math.sin(psi)

    def local(p):
        d = np.asarray(p, float) - centre
        return np.array([(cp * d[0] + sp * d[1]) / axes[0], (-sp * d[0] + cp * d[1]) / axes[1]])

    u, v = local(a), local(b)
    w = v - u
    qa, qb, qc = w @ w, 2 * (u @ w), u @ u - 1.0
    if qc < 0 or v @ v - 1.0 < 0:
        return True
    disc = qb * qb - 4 * qa * qc
    if disc <= 0:
        return False
    t1, t2 = (-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)
    return t2 > 0 and t1 < 1


def test_link_margin_changes_sign_exactly_where_the_segment_touches():
    rng = np.random.default_rng(4)
    agree = 0
    for _ in range(2000):
        axes = (rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.5))
        e = Ellipse(axes)
        psi = rng.uniform(-math.pi, math.pi)
        centre = rng.uniform(-1, 1, 2)
        a, b = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        m = e.link_margin(a[0], a[1], b[0], b[1], centre[0], centre[1], tilt=(math.sin(psi), math.cos(psi)))
        if abs(m) < 1e-9:
            continue
        assert (m < 0) == _segment_meets_ellipse(a, b, centre, axes, psi)
        agree += 1
    assert agree > 1900
    # a tangent segment touches: margin 0 to rounding, and ± a small normal shift flips its sign
    for _ in range(200):
        axes = (rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.5))
        e = Ellipse(axes)
        t = rng.uniform(0, 2 * math.pi)
        p = np.array([axes[0] * math.cos(t), axes[1] * math.sin(t)])
        n = np.array([math.cos(t) / axes[0], math.sin(t) / axes[1]])
        n /= np.linalg.norm(n)
        tan = np.array([-n[1], n[0]])
        for shift, sign in ((0.0, 0), (1e-9, 1), (-1e-9, -1)):
            a, b = p + shift * n - 0.3 * tan, p + shift * n + 0.4 * tan
            m = e.link_margin(a[0], a[1], b[0], b[1], 0.0, 0.0)
            if sign == 0:
                assert abs(m) < 1e-14
            else:
                assert np.sign(m) == sign, (shift, m)


def _twin(data: dict) -> dict:
    """The config with its circle written as an ellipse of equal semi-axes."""
    out = json.loads(json.dumps(data))
    r = out["object"].pop("radius")
    out["object"]["shape"] = "ellipse"
    out["object"]["semi_axes"] = [r, r]
    return out


def _close(a, b, path=""):
    """Two JSON documents equal, numbers to 1e-12 (relative to max(1, |x|)), the config echo aside."""
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            if k not in ("source", "config"):
                _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert abs(a - b) <= 1e-12 * max(1.0, abs(a)), (path, a, b)
        return abs(a - b)
    else:
        assert a == b, (path, a, b)


COMMANDS = [["feasible"], ["tolerance", "--vary", "all"], ["evaluate"], ["squeeze", "--angles", "10:170:20"],
            ["withstand", "--load-angle", "170:190", "--force", "0.5:1.5"], ["envelope", "--step", "45"]]


@pytest.mark.parametrize("name", ["whalen1988.toml", "tilted_chord.toml", "can_si.toml", "per_contact_friction.toml"])
def test_an_ellipse_with_equal_semi_axes_gives_the_circles_answers(name, tmp_path):
    import tomli_w

    data, _ = read_toml(str(ROOT / "configs" / name))
    twin = tmp_path / name
    twin.write_text(tomli_w.dumps(_twin(data)), encoding="utf-8")
    runner = CliRunner()
    for cmd in COMMANDS:
        docs = []
        for path in (ROOT / "configs" / name, twin):
            res = runner.invoke(app, [cmd[0], str(path), *cmd[1:], "--json"])
            assert res.exit_code == 0, (cmd, res.output)
            docs.append(json.loads(res.stdout))
        _close(docs[0], docs[1], cmd[0])


def test_reduction_of_every_margin_to_1e_12():
    for name in ("whalen1988.toml", "tilted_chord.toml", "whalen1988-knuckles-in.toml"):
        data, _ = read_toml(str(ROOT / "configs" / name))
        a, b = load_config(data), load_config(_twin(data))
        th = np.linspace(0.5, 179.5, 2001)
        ea, eb = evaluate(a, th, 1.0, 150.0, 1.3, 0.2), evaluate(b, th, 1.0, 150.0, 1.3, 0.2)
        for key in ("forces", "torques", "margins"):
            x, y = getattr(ea, key), getattr(eb, key)
            assert np.array_equal(np.isnan(x), np.isnan(y))
            assert np.nanmax(np.abs(x - y)) < 1e-12, (name, key)
        assert np.nanmax(np.abs(ea.joints_deg - eb.joints_deg)) < 1e-12 * 180


def test_feasible_ends_on_an_ellipse_flip_the_independent_tests():
    """Friction, unisense and proximal-link ends of an ellipse hand, checked just inside and outside."""
    hand = Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), tilt_deg=10.0, object_offset=0.05)
    axes = (0.62, 0.38)
    p = GraspProblem.ellipse(axes, (0.8, 0.8), None, None, hand)
    checked = 0
    load = Load(160.0, 1.0, 0.15)  # off-nominal: L_x and M* ≠ 0, where the ellipse's forces differ from a circle's
    for lam in (0.3, 1.0, 3.0):
        res = feasible_angles(p, lam, load)
        for fam in ("friction", "unisense"):
            for iv in res.families[fam].intervals:
                for end, inward in ((iv.lo, 1.0), (iv.hi, -1.0)):
                    if not 1e-6 < end < 180 - 1e-6:
                        continue
                    d = 1e-7

                    def ok(t, lam=lam, fam=fam):
                        f = _independent_forces(axes, t, lam, 160.0, 1.0, 0.15)
                        if fam == "unisense":
                            return f[0] >= 0 and f[2] >= 0
                        return abs(f[1]) <= 0.8 * f[0] and abs(f[3]) <= 0.8 * f[2]

                    assert ok(end + inward * d) and not ok(end - inward * d), (fam, lam, end)
                    checked += 1
    assert checked >= 4


def test_the_ellipse_config_keys_and_their_errors():
    base = {"object": {"shape": "ellipse", "semi_axes": [0.6, 0.4]}, "limits": {"friction": 1.0}}
    spec = load_config(base)
    assert spec.problem.semi_axes == (0.6, 0.4) and spec.problem.radius == math.sqrt(0.24)
    assert isinstance(spec.problem.shape, Ellipse)
    assert isinstance(load_config({"object": {"radius": 0.5}, "limits": {"friction": 1.0}}).problem.shape, Circle)
    cases = [
        ({"shape": "ellipse"}, "object.semi_axes: required"),
        ({"shape": "ellipse", "semi_axes": [0.5, 0.5], "radius": 0.5}, "object.radius: only for a circle"),
        ({"radius": 0.5, "semi_axes": [0.5, 0.5]}, "object.semi_axes: only with shape"),
        ({"shape": "ellipse", "semi_axes": [0.5, -1]}, "object.semi_axes[1]: must be > 0"),
        ({"shape": "ellipse", "semi_axes": [0.5]}, "object.semi_axes: must be a list of 2 semi-axes"),
        ({"shape": "oval", "radius": 0.5}, "object.shape: must be one of 'circle' or 'ellipse'"),
        ({}, "object.radius: required"),
    ]
    for obj, words in cases:
        with pytest.raises(ConfigError) as exc:
            load_config({"object": obj, "limits": {"friction": 1.0}})
        assert words in str(exc.value), (obj, str(exc.value))
    hand = {"palm_width": 1.0, "object_height": 0.5, "finger1": [1.0, 1.0], "finger2": [1.0, 1.0]}
    with pytest.raises(ConfigError, match=r"hand\.object_height: must be > 0\.6"):
        load_config({"object": {"shape": "ellipse", "semi_axes": [0.3, 0.6]}, "hand": hand, "limits": {"friction": 1}})
    with pytest.raises(ModelError, match="object_height"):
        GraspProblem.ellipse((0.3, 0.6), hand=Hand(1.0, 0.5, (1.0, 1.0), (1.0, 1.0)))
    with pytest.raises(ModelError, match="reference length"):
        GraspProblem(0.5, semi_axes=(0.3, 0.6))


def test_si_ellipse_inertia_defaults_to_the_solid_ellipse():
    d = {"units": {"system": "si"}, "object": {"shape": "ellipse", "semi_axes": [0.04, 0.02]},
         "limits": {"friction": 1.0}, "load": {"mass": 0.5}}
    assert load_config(d).inertia == pytest.approx(0.5 * (0.04**2 + 0.02**2) / 4)


def test_proximal_link_ends_on_a_tilted_ellipse_flip_the_quadratic_test():
    """Every θ-end of a proximal-link row: the independent IK's link meets the ellipse just outside, not inside."""
    from tests.test_model_hand import _ik

    axes, psi_deg = (0.8, 0.45), 12.0
    hand = Hand(0.4, 0.7, (1.0, 0.8), (0.8, 1.0), tilt_deg=psi_deg, object_offset=0.04, tip_radius=(0.03, 0.05))
    p = GraspProblem.ellipse(axes, (1.0, 1.0), None, None, hand)
    res = feasible_angles(p, 1.0)
    psi = math.radians(psi_deg)
    centre = np.array([0.04, 0.7])
    e = Ellipse(axes)

    def clear(t_deg, finger):
        t = math.radians(t_deg)
        x1, y1, x2, y2 = e.contact_offsets(math.sin(t), math.cos(t), math.sin(t), math.cos(t))
        local = (x1, y1) if finger == 1 else (x2, y2)
        rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
        pc = centre + rot @ np.array(local)
        ang = t + psi if finger == 1 else t - psi
        n_out = np.array([-math.sin(ang), math.cos(ang)]) if finger == 1 else np.array([math.sin(ang), math.cos(ang)])
        tip = pc + hand.tip_radius[finger - 1] * n_out
        base = np.array([-0.2 if finger == 1 else 0.2, 0.0])
        links = hand.finger1 if finger == 1 else hand.finger2
        q = _ik(*links, base, tip, -1 if finger == 1 else 1)
        if q is None:
            return None
        joint = base + links[0] * np.array([math.cos(q[0]), math.sin(q[0])])
        return not _segment_meets_ellipse(base, joint, centre, axes, psi)

    checked = 0
    for finger in (1, 2):
        rows = res.constraints[f"clearance finger {finger} proximal link"]
        for iv in rows.intervals:
            for end, inward in ((iv.lo, 1.0), (iv.hi, -1.0)):
                if not 1e-3 < end < 180 - 1e-3:
                    continue
                a, b = clear(end + inward * 1e-7, finger), clear(end - inward * 1e-7, finger)
                if a is None or b is None:
                    continue  # an end where the finger stops reaching: the reach row's
                assert a and not b, (finger, end)
                checked += 1
        for t in np.linspace(1.0, 179.0, 357):
            v = clear(float(t), finger)
            if v is not None and all(abs(t - x) > 1e-6 for x in rows.ends()):
                assert v == rows.contains(float(t)), (finger, t)
    assert checked >= 3
