"""Three-link fingers end to end: the hand, every row, the verdict and the command line.

Checked independently of the model's own formulas:

* reduction: a three-link finger whose posture puts its distal link along a two-link finger's distal
  link (link 2 of the two-link finger split into links 2 and 3) takes that finger's pose and torques;
* equilibrium of the reported contact forces with the moments of every force about the centre;
* the reported torques are the virtual work of the contact force at the contact point as a point of the
  distal link, by central finite differences of its forward kinematics from the reported joint angles;
  the reported angles put the link end on the fingertip and the distal link at the posture asked for;
* every θ-end that ``feasible`` reports flips the verdict of ``evaluate`` just inside / just outside, and
  a dense scan of ``evaluate`` agrees with every θ-set;
* the command line on ``configs/three_link_si.toml``: keys by joint number, exit codes, bad configs.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp2f import Hand, Load, evaluate, feasible_angles, load_config
from grasp2f.cli import app
from grasp2f.problem import GraspProblem

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "three_link_si.toml")
runner = CliRunner()


# --- random hands ----------------------------------------------------------------------------------------------

def _random_problem(rng, *, ellipse: bool, links=(3, 3), torque=True) -> GraspProblem:
    """A normalised problem (r ≈ 1) with random three-link fingers, tips, offset, tilt, posture and knuckles."""
    fingers = []
    for n in links:
        if n == 3:
            fingers.append((rng.uniform(1.2, 1.8), rng.uniform(0.8, 1.4), rng.uniform(0.4, 0.8)))
        else:
            fingers.append((rng.uniform(1.2, 1.8), rng.uniform(1.2, 2.0)))
    hand = Hand(rng.uniform(0.8, 1.6), rng.uniform(1.9, 2.5), fingers[0], fingers[1],
                tilt_deg=rng.uniform(-10.0, 10.0), knuckles=str(rng.choice(["out", "in"])),
                object_offset=rng.uniform(-0.2, 0.2), tip_radius=(rng.uniform(0.0, 0.15), rng.uniform(0.0, 0.15)),
                posture_deg=(rng.uniform(-30.0, 50.0), rng.uniform(-30.0, 50.0)))
    mu = (rng.uniform(0.4, 1.0), rng.uniform(0.4, 1.0))
    tq = tuple(rng.uniform(1.0, 4.0) for _ in hand.joints) if torque else None
    if ellipse:
        return GraspProblem.ellipse((rng.uniform(0.8, 1.25), rng.uniform(0.8, 1.25)), mu, None, tq, hand)
    return GraspProblem(1.0, mu, None, tq, hand)


def _object_contacts(problem: GraspProblem, theta: float):
    """P_1, P_2 relative to the centre, object frame, by the shape's closed form (docs/model.md §3)."""
    s, c = math.sin(theta), math.cos(theta)
    if problem.semi_axes is None:
        r = problem.radius
        return np.array([-r * s, r * c]), np.array([r * s, r * c])
    ax, ay = problem.semi_axes
    d = math.sqrt(ax * ax * s * s + ay * ay * c * c)
    return np.array([-ax * ax * s, ay * ay * c]) / d, np.array([ax * ax * s, ay * ay * c]) / d


def _rot(psi: float) -> np.ndarray:
    return np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])


def _chain(bx: float, links, q):
    """Joint points and link end of a planar chain from relative joint angles, and the distal link's angle."""
    pts, a = [np.array([bx, 0.0])], 0.0
    for length, qi in zip(links, q):
        a += qi
        pts.append(pts[-1] + length * np.array([math.cos(a), math.sin(a)]))
    return pts, a


def _cross(u, v) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


# --- reduction ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(4))
def test_a_posture_along_the_two_link_distal_link_gives_the_two_link_pose_and_torques(seed):
    rng = np.random.default_rng(100 + seed)
    done = 0
    while done < 12:
        two = _random_problem(rng, ellipse=bool(seed % 2), links=(2, 2))
        h2 = two.hand
        theta = rng.uniform(60.0, 150.0)
        ev2 = evaluate(two, theta, 1.0, 180.0 + rng.uniform(-30, 30), 1.0, rng.uniform(-0.2, 0.2))
        if not np.all(np.isfinite(ev2.joints_deg)):
            continue
        # the two-link distal link's direction, and its angle from the inward normal (palm frame)
        t, psi = math.radians(theta), math.radians(h2.tilt_deg)
        postures, fingers = [], []
        for i, links in enumerate((h2.finger1, h2.finger2)):
            q = np.radians(ev2.joints_deg[2 * i:2 * i + 2])
            absolute = q[0] + q[1]
            n_in = _rot(psi) @ (np.array([math.sin(t), -math.cos(t)]) if i == 0 else
                                np.array([-math.sin(t), -math.cos(t)]))
            d = np.array([math.cos(absolute), math.sin(absolute)])
            turn = math.atan2(_cross(n_in, d), float(n_in @ d))  # counter-clockwise from û_n
            postures.append(math.degrees(turn if i == 0 else -turn))
            split = rng.uniform(0.2, 0.8) * links[1]
            fingers.append((links[0], split, links[1] - split))
        h3 = dataclasses.replace(h2, finger1=fingers[0], finger2=fingers[1], posture_deg=tuple(postures))
        three = dataclasses.replace(two, hand=h3, torque=None)
        ev3 = evaluate(three, theta, 1.0, ev2.load_angle_deg, 1.0, ev2.moment)
        q3 = ev3.joints_deg
        np.testing.assert_allclose(q3[[0, 1, 3, 4]], ev2.joints_deg, atol=1e-9)
        np.testing.assert_allclose(q3[[2, 5]], 0.0, atol=1e-9)
        np.testing.assert_allclose(ev3.forces, ev2.forces, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ev3.torques[[0, 1, 3, 4]], ev2.torques, atol=1e-9)
        done += 1


# --- first principles -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
def test_equilibrium_pose_and_torques_from_first_principles(ellipse):
    rng = np.random.default_rng(7 + ellipse)
    done, worst = 0, 0.0
    while done < 60:
        p = _random_problem(rng, ellipse=ellipse, links=[(3, 3), (3, 2), (2, 3)][done % 3])
        h = p.hand
        theta, lam = rng.uniform(30.0, 150.0), rng.uniform(0.0, 2.0)
        alpha, force, moment = rng.uniform(0.0, 360.0), rng.uniform(0.0, 2.0), rng.uniform(-0.5, 0.5)
        ev = evaluate(p, theta, lam, alpha, force, moment)
        if not np.all(np.isfinite(ev.joints_deg)):
            assert not ev.holds
            continue
        t, psi = math.radians(theta), math.radians(h.tilt_deg)
        s, c = math.sin(t), math.cos(t)
        un = [np.array([s, -c]), np.array([-s, -c])]
        ut = [np.array([c, s]), np.array([c, -s])]
        f = [ev.forces[2 * i] * un[i] + ev.forces[2 * i + 1] * ut[i] for i in (0, 1)]  # on the object, x_o y_o
        # equilibrium W C = −F_ext: forces, and moments of every force about the centre
        a_ = math.radians(alpha)
        fext = force * np.array([-math.sin(a_), math.cos(a_)])
        np.testing.assert_allclose(f[0] + f[1] + fext, 0.0, atol=1e-12 * max(1.0, lam, force))
        pc = _object_contacts(p, t)
        assert abs((_cross(pc[0], f[0]) + _cross(pc[1], f[1])) / p.radius + moment) < 1e-11 * max(1.0, lam, force)
        # the pose: forward kinematics of the reported angles
        q = np.radians(ev.joints_deg)
        n1 = len(h.finger1)
        centre = np.array([h.object_offset, h.object_height])
        for i, (links, qi) in enumerate(((h.finger1, q[:n1]), (h.finger2, q[n1:]))):
            bx = -h.palm_width / 2 if i == 0 else h.palm_width / 2
            pts, a_end = _chain(bx, links, qi)
            contact = centre + _rot(psi) @ pc[i]
            n_out = -(_rot(psi) @ un[i])
            tip = contact + h.tip_radius[i] * n_out
            np.testing.assert_allclose(pts[-1], tip, atol=1e-12)
            if len(links) == 3:
                n_in = -n_out
                d = np.array([math.cos(a_end), math.sin(a_end)])
                turn = math.degrees(math.atan2(_cross(n_in, d), float(n_in @ d)))
                assert abs(turn - (h.posture_deg[0] if i == 0 else -h.posture_deg[1])) < 1e-9
            # torques: the contact point as a point of the distal link, central differences of its kinematics
            rel = _rot(-a_end) @ (contact - pts[-1])
            fp = _rot(psi) @ f[i]  # the force on the object, palm frame

            def point(qq, links=links, bx=bx, rel=rel):
                pp, aa = _chain(bx, links, qq)
                return pp[-1] + _rot(aa) @ rel

            first = 0 if i == 0 else n1
            step = 1e-6
            for j in range(len(links)):
                dq = np.zeros(len(links))
                dq[j] = step
                jac = (point(qi + dq) - point(qi - dq)) / (2 * step)
                tau = float(jac @ fp) / h.palm_width
                err = abs(tau - ev.torques[first + j]) / max(1.0, abs(tau))
                worst = max(worst, err)
        done += 1
    assert worst < 1e-7, worst


# --- the θ-sets -------------------------------------------------------------------------------------------------

def _scan_and_flip(p: GraspProblem, lam: float, load: Load) -> int:
    """Every θ-end of ``feasible`` flips ``evaluate`` 1e-7° in/out; a dense scan agrees with the set.  The ends."""
    res = feasible_angles(p, lam, load)
    ivs = list(res.feasible)
    args = (lam, load.angle_deg, load.force, load.moment)
    ends = 0
    for k, iv in enumerate(ivs):
        assert bool(evaluate(p, iv.lo, *args).holds) and bool(evaluate(p, iv.hi, *args).holds)
        for x, inside in ((iv.lo, +1), (iv.hi, -1)):
            if not 1e-6 < x < 180.0 - 1e-6 or iv.hi - iv.lo < 3e-7:
                continue
            neighbour = [j.hi if inside > 0 else j.lo for j in ivs[k - 1:k] + ivs[k + 1:k + 2]]
            if any(abs(n - x) < 3e-7 for n in neighbour):
                continue
            assert bool(evaluate(p, x + inside * 1e-7, *args).holds), (x, iv)
            assert not bool(evaluate(p, x - inside * 1e-7, *args).holds), (x, iv)
            ends += 1
    grid = np.linspace(1e-3, 180.0 - 1e-3, 7201)
    holds = evaluate(p, grid, *args).holds
    member = np.zeros(grid.shape, bool)
    near = np.zeros(grid.shape, bool)
    for iv in ivs:
        member |= (grid >= iv.lo) & (grid <= iv.hi)
        near |= (np.abs(grid - iv.lo) < 1e-6) | (np.abs(grid - iv.hi) < 1e-6)
    bad = (holds != member) & ~near
    assert not bad.any(), grid[bad][:5]
    return ends


def test_every_theta_end_of_the_shipped_three_link_config_flips_the_verdict():
    spec = load_config(CFG)
    ends = sum(_scan_and_flip(spec.problem, lam, spec.load) for lam in spec.feasible_squeezes)
    assert ends >= 4


@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
def test_every_theta_end_on_random_three_link_hands_flips_the_verdict(ellipse):
    rng = np.random.default_rng(21 + ellipse)
    ends = hands = 0
    while ends < 6 and hands < 16:  # random hands until enough ends were checked (an empty set is checked too)
        p = _random_problem(rng, ellipse=ellipse)
        load = Load(180.0 + rng.uniform(-20, 20), 1.0, rng.uniform(-0.1, 0.1))
        ends += _scan_and_flip(p, rng.uniform(0.3, 1.5), load)
        hands += 1
    assert ends >= 6


# --- the command line -------------------------------------------------------------------------------------------

def _run(*args):
    return runner.invoke(app, list(args))


def test_evaluate_json_keys_follow_the_joint_numbering():
    r = _run("evaluate", CFG, "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert list(d["joints_deg"]) == [f"phi{j}" for j in (1, 2, 3, 4, 5, 6)]
    assert list(d["zeta_deg"]) == ["zeta1", "zeta12", "zeta123", "zeta4", "zeta45", "zeta456"]
    assert list(d["torques"]) == [f"joint{j}" for j in (1, 2, 3, 4, 5, 6)]
    assert list(d["torques_Nm"]) == list(d["torques"])
    names = [c["name"] for c in d["constraints"]]
    assert {"torque joint 3", "torque joint 6", "joint_limits joint 3", "joint_limits joint 6",
            "clearance finger 1 middle link", "clearance finger 2 palm joint 6"} <= set(names)
    assert d["holds"] is True
    # the distal link at the posture: ζ123 is the inward normal's angle turned by +γ (finger 1), ζ456 by −γ
    theta = d["grasp"]["angle_deg"]
    assert math.isclose(d["zeta_deg"]["zeta123"], -(90.0 - theta) + 20.0, abs_tol=1e-9)
    assert math.isclose(d["zeta_deg"]["zeta456"], 180.0 + (90.0 - theta) - 20.0, abs_tol=1e-9)


@pytest.mark.parametrize("args", [
    ["feasible", CFG, "--json"], ["tolerance", CFG, "--json"], ["squeeze", CFG, "--json"],
    ["withstand", CFG, "--json"], ["envelope", CFG, "--json"], ["require", CFG, "--json"],
    ["check", CFG, "--json"], ["sweep", CFG, "--set", "hand.posture_deg=0,20", "--set", "grasp.angle_deg=110,120"],
])
def test_every_command_runs_on_the_three_link_config(args):
    r = _run(*args)
    assert r.exit_code == 0, r.output
    if args[0] == "sweep":
        docs = [json.loads(ln) for ln in r.stdout.splitlines()]
        assert len(docs) == 4 and all("torque joint 6" in d["margins"] for d in docs)
    else:
        json.loads(r.stdout)
    if args[0] == "require":
        res = json.loads(r.stdout)["results"][0]["torque"]["joints"]
        assert list(res) == [f"joint{j}" for j in (1, 2, 3, 4, 5, 6)]


def test_optimize_chooses_the_posture_and_reports_it():
    from grasp2f import optimize

    r = _run("optimize", CFG, "--posture", "5:5", "--json")  # a range of one posture: the key, quickly
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["posture_deg"] == [5.0, 5.0]
    spec = load_config(CFG)
    lam = spec.optimize_squeeze_max
    res = optimize(spec.problem, "disturbance_radius", spec.load, squeeze_max=lam, posture=(0.0, 10.0),
                   posture_iterations=6)
    g1, g2 = res.posture_deg
    assert g1 == g2 and 0.0 <= g1 <= 10.0
    p = dataclasses.replace(spec.problem, hand=dataclasses.replace(spec.problem.hand, posture_deg=(g1, g2)))
    assert bool(evaluate(p, res.best.angle_deg, res.best.squeeze).holds)
    for gamma in (0.0, 10.0):  # the ends of the range are no better
        q = dataclasses.replace(spec.problem, hand=dataclasses.replace(spec.problem.hand, posture_deg=(gamma, gamma)))
        other = optimize(q, "disturbance_radius", spec.load, squeeze_max=lam)
        assert other.best is None or other.best.value <= res.best.value + 1e-12
    r = _run("optimize", str(ROOT / "configs" / "whalen1988.toml"), "--posture", "0:10")
    assert r.exit_code == 2 and "three-link" in r.output


@pytest.mark.parametrize("hand, needle", [
    ({"finger1": [0.06, 0.05, 0.03, 0.02]}, "hand.finger1: must be a list of 2 or 3 link lengths > 0"),
    ({"posture_deg": math.inf}, "hand.posture_deg: must be a finite number"),
    ({"posture_deg": 200.0}, "hand.posture_deg: must be ≤ 180"),
    ({"posture_deg": [1.0, 2.0, 3.0]}, "hand.posture_deg: must be a number or a list of 2 numbers (per finger)"),
    ({"joint_limits_deg": [[-90.0, 90.0]] * 4},
     "hand.joint_limits_deg: must be a list of 6 [lo, hi] pairs in degrees, one per joint 1, 2, 3, 4, 5, 6 "
     "(got a list of 4 items)"),
    ({"finger2": [0.06, 0.05], "joint_limits_deg": [[-90.0, 90.0]] * 6},
     "hand.joint_limits_deg: must be a list of 5 [lo, hi] pairs in degrees, one per joint 1, 2, 3, 4, 5 "
     "(got a list of 6 items)"),
    ({"limits.torque": [0.5] * 4},
     "limits.torque: must be a number or a list of 6 numbers (per joint 1, 2, 3, 4, 5, 6) (got a list of 4 items)"),
    ({"limits.torque": [0.5] * 3},
     "limits.torque: must be a number or a list of 6 numbers (per joint 1, 2, 3, 4, 5, 6) (got a list of 3 items)"),
    ({"finger1": [0.06, 0.05], "finger2": [0.06, 0.05], "joint_limits_deg": None},
     "hand.posture_deg: only with a three-link finger"),
], ids=lambda v: str(v)[:40])
def test_a_bad_three_link_config_exits_2_naming_the_field(tmp_path, hand, needle):
    import tomllib

    import tomli_w

    doc = tomllib.loads(Path(CFG).read_text(encoding="utf-8"))
    for k, v in hand.items():
        section, key = ("limits", k.split(".")[1]) if k.startswith("limits.") else ("hand", k)
        if v is None:
            doc[section].pop(key, None)
        else:
            doc[section][key] = v
    path = tmp_path / "bad.toml"
    path.write_bytes(tomli_w.dumps(doc).encode())
    r = _run("evaluate", str(path))
    assert r.exit_code == 2, r.output
    assert needle in r.output, r.output
    assert "Traceback" not in r.output


MIXED = """[units]
system = "si"
[object]
shape = "ellipse"
semi_axes = [0.035, 0.025]
[hand]
palm_width = 0.06
object_height = 0.085
tilt_deg = 7.0
object_offset = 0.004
finger1 = [0.06, 0.05, 0.03]
finger2 = [0.065, 0.07]
tip_radius = [0.004, 0.006]
[limits]
friction = [0.6, 0.5]
crush = 25.0
torque = [0.6, 0.4, 0.1, 0.6, 0.4]
[load]
mass = 0.3
[feasible]
squeeze = [2.0, 6.0]
"""


def test_a_posture_chosen_for_a_mixed_hand_names_the_one_three_link_finger(tmp_path):
    from typer.testing import CliRunner

    from grasp2f.cli import app

    f = tmp_path / "mixed.toml"
    f.write_text(MIXED)
    r = CliRunner().invoke(app, ["optimize", str(f), "--posture", "5:5"])
    assert r.exit_code == 0, r.stderr
    assert r.stdout.splitlines()[0].startswith("Posture chosen: γ = 5.000° (finger 1: ")
