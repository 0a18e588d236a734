"""`require`: the least limits a grasp needs, checked from first principles (issue 23 §1).

Each least value L reported at squeeze λ* is checked three ways, none of them
the break-point search that found it:

* with the limit at L the grasp holds by ``evaluate`` at λ* under every load;
* with the limit at L (1 − 1e-9) no squeeze allowed holds under every load: the
  exact squeeze interval of each load (:func:`grasp2f.squeeze_range`) has an
  empty common part, and a dense λ' scan with ``evaluate`` finds no holding λ';
* the need read off ``evaluate``'s own contact forces and torques on a dense λ'
  grid (where the other limits hold) is never below L.
"""

from __future__ import annotations

import dataclasses
import doctest
import importlib
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import grasp2f
from grasp2f import GraspProblem, evaluate, load_config, require, squeeze_range
from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
THESIS = str(ROOT / "configs" / "whalen1988.toml")
CAN = str(ROOT / "configs" / "can_si.toml")
MOVE = str(ROOT / "configs" / "pick_place.csv")
JOINTS = (1, 2, 4, 5)
BIG = sys.float_info.max


# --- the independent checks -------------------------------------------------------------------------------


def limited(problem: GraspProblem, kind: str, index, value: float) -> GraspProblem:
    """``problem`` with one limit set, written here (not require.with_limit): the problem a least value claims."""
    if kind == "friction":
        mu = [value if index in (None, i) else problem.friction[i - 1] for i in (1, 2)]
        return dataclasses.replace(problem, friction=tuple(mu))
    v = max(value, 5e-324)
    if kind == "crush":
        old = problem.crush or (BIG, BIG)
        return dataclasses.replace(problem, crush=tuple(v if index in (None, i) else old[i - 1] for i in (1, 2)))
    old = problem.torque or (BIG,) * 4
    return dataclasses.replace(problem, torque=tuple(v if index in (None, j) else old[k]
                                                     for k, j in enumerate(JOINTS)))


def answers(r):
    """(kind, index, LeastLimit) of every answer at one grasp angle."""
    yield "friction", None, r.friction
    yield "friction", 1, r.friction_contacts[0]
    yield "friction", 2, r.friction_contacts[1]
    yield "crush", None, r.crush
    yield "crush", 1, r.crush_contacts[0]
    yield "crush", 2, r.crush_contacts[1]
    if r.torque is not None:
        yield "torque", None, r.torque
        for j, x in zip(JOINTS, r.torque_joints):
            yield "torque", j, x


def common_squeeze(problem, theta, loads, squeeze_max, fixed=None):
    """The λ' that hold under every load, from the exact per-load squeeze intervals: (lo, hi) or None."""
    al, f, m = loads
    lo, hi = squeeze_range(problem, theta, al, f, m, squeeze_max=squeeze_max)
    if np.any(np.isnan(lo)):
        return None
    a, b = float(lo.max()), float(hi.min())
    if fixed is not None:  # the interval's ends are the verdict's floats: an ulp from a fixed λ' at a limit
        slack = 1e-12 * max(1.0, fixed)
        return (fixed, fixed) if a - slack <= fixed <= b + slack else None
    return (a, b) if a <= b else None


def holds_everywhere(problem, theta, lam, loads) -> bool:
    al, f, m = loads
    return bool(np.all(evaluate(problem, theta, lam, al, f, m).holds))


def scan(squeeze_max, fixed, extra=()):
    if fixed is not None:
        return np.array([fixed])
    top = squeeze_max if math.isfinite(squeeze_max) else 12.0
    return np.unique(np.concatenate([np.linspace(0.0, top, 1201), [x for x in extra if x <= top]]))


def need_on_grid(problem, theta, grid, loads, kind, index):
    """Per λ' of ``grid``: the limit ``kind`` needs under every load (from evaluate's forces and torques), inf
    where another limit fails."""
    al, f, m = loads
    ev = evaluate(problem, theta, grid[:, None], al, f, m)
    own = {"friction": "friction", "crush": "crush", "torque": "torque"}[kind]
    other = [k for k, nm in enumerate(ev.names) if not (nm.startswith(own) and (
        index is None or nm.endswith(f" {index}")))]
    ok = np.all(ev.margins[..., other] >= 0, axis=(-1, -2)) if other else np.ones(len(grid), bool)
    fc = ev.forces
    if kind == "friction":
        cs = (1, 2) if index is None else (index,)
        need = np.max(np.stack([np.abs(fc[..., 2 * i - 1]) / fc[..., 2 * i - 2] for i in cs], -1), axis=(-1, -2))
    elif kind == "crush":
        cs = (1, 2) if index is None else (index,)
        need = np.max(np.stack([fc[..., 2 * i - 2] for i in cs], -1), axis=(-1, -2))
    else:
        js = range(4) if index is None else (JOINTS.index(index),)
        need = np.max(np.abs(ev.torques[..., list(js)]), axis=(-1, -2))
    return np.where(ok, need, np.inf)


def check_answers(problem, res, loads, *, squeeze_max=math.inf, fixed=None, min_checked=1):
    """Every attained answer of ``res`` passes the three checks of the module docstring."""
    checked = 0
    for r in res.results:
        for kind, index, ll in answers(r):
            if ll.least is None or ll.squeeze is None:
                continue
            L, lam = ll.least, ll.squeeze
            if fixed is not None:
                assert lam == fixed
            assert 0.0 <= lam <= squeeze_max
            at = limited(problem, kind, index, L)
            assert holds_everywhere(at, r.angle_deg, lam, loads), (r.angle_deg, kind, index, ll)
            al, f, m = loads
            ev = evaluate(at, r.angle_deg, lam, al, f, m)
            assert ll.load is not None and ll.binding is not None and ll.binding.startswith(kind)
            assert ll.binding in ev.names
            k = ev.names.index(ll.binding)  # the binding row is at its limit at the load reported
            scale = max(1.0, L, float(np.max(np.abs(ev.forces))))
            assert abs(ev.margins[ll.load, k]) <= 1e-9 * scale or L == 0.0, (kind, index, ev.margins[ll.load])
            grid = scan(squeeze_max, fixed, [lam])
            need = need_on_grid(problem, r.angle_deg, grid, loads, kind, index)
            assert np.all(need >= L * (1 - 1e-12) - 1e-15), (kind, index, L, need.min())
            if L > 1e-6:
                below = limited(problem, kind, index, L * (1 - 1e-9))
                assert common_squeeze(below, r.angle_deg, loads, squeeze_max, fixed) is None, (kind, index, L)
                ev = evaluate(below, r.angle_deg, grid[:, None], al, f, m)
                assert not np.any(np.all(ev.holds, axis=-1)), (kind, index, L)
            # just above L the common interval is not one point (which rounding can lose): it holds λ*
            above = limited(problem, kind, index, L * (1 + 1e-9) + 1e-300)
            span = common_squeeze(above, r.angle_deg, loads, squeeze_max, fixed)
            assert span is not None and span[0] <= lam * (1 + 1e-9) + 1e-12 and lam <= span[1] * (1 + 1e-9) + 1e-12
            checked += 1
    assert checked >= min_checked
    return checked


def nominal():
    return np.array([180.0]), np.array([1.0]), np.array([0.0])


# --- first principles ----------------------------------------------------------------------------------------


def test_pinch_needs_half_the_load_over_the_squeeze():
    """θ = 90°: C'n = λ', C't = ±1/2, so μ ≥ 1/(2λ'); torque caps λ' at 1 (thesis Table 4.1): μ = 1/2."""
    spec = load_config(THESIS)
    r = require(spec, 90.0).results[0]
    assert r.friction.least == pytest.approx(0.5, rel=1e-12) and r.friction.squeeze == pytest.approx(1.0, rel=1e-12)
    assert r.friction.binding == "friction contact 1" and r.friction.load == 0 and r.friction.attained
    # crush: friction needs λ' ≥ 1/2, and C'n = λ'
    assert r.crush.least == pytest.approx(0.5, rel=1e-12) and r.crush.squeeze == pytest.approx(0.5, rel=1e-12)


def test_thesis_grasp_needs_no_friction_at_half_squeeze():
    """θ = 135°: C'1t = (1 − 2λ')/(2√2), zero at λ' = 1/2, which the other limits allow."""
    r = require(load_config(THESIS), 135.0).results[0]
    assert r.friction.least == 0.0 and r.friction.squeeze == pytest.approx(0.5, rel=1e-12)
    assert r.crush.least == pytest.approx(1 / (2 * math.sqrt(2)), rel=1e-12) and r.crush.squeeze < 1e-15


@pytest.mark.parametrize("theta", [80.0, 90.0, 100.0, 110.893, 120.0, 135.0, 150.0, 160.0])
def test_thesis_nominal_free_squeeze(theta):
    spec = load_config(THESIS)
    check_answers(spec.problem, require(spec, theta), nominal(), min_checked=8)


def test_several_loads_fixed_and_capped_squeeze():
    spec = load_config(THESIS)
    rng = np.random.default_rng(23)
    loads = (rng.uniform(150, 210, 6), rng.uniform(0.5, 1.5, 6), rng.uniform(-0.1, 0.1, 6))
    for theta in (105.0, 120.0, 140.0):
        check_answers(spec.problem, require(spec, theta, *loads), loads, min_checked=6)
        check_answers(spec.problem, require(spec, theta, *loads, squeeze_max=0.9), loads, squeeze_max=0.9)
        check_answers(spec.problem, require(spec, theta, *loads, squeeze=1.0), loads, fixed=1.0)


def test_random_grasps_and_loads():
    spec = load_config(THESIS)
    rng = np.random.default_rng(7)
    total = 0
    for _ in range(12):
        theta = float(rng.uniform(60, 165))
        n = int(rng.integers(1, 5))
        loads = (rng.uniform(0, 360, n), rng.uniform(0, 1.5, n), rng.uniform(-0.3, 0.3, n))
        total += check_answers(spec.problem, require(spec, theta, *loads), loads, min_checked=0)
    assert total >= 30


@pytest.mark.parametrize("name", ["per_contact_friction.toml", "tilted_chord.toml", "parallel_jaw_si.toml",
                                  "can_si.toml"])
def test_example_configs(name):
    spec = load_config(str(ROOT / "configs" / name))
    check_answers(spec.problem, require(spec, spec.grasp_angle_deg), nominal(), min_checked=6)


def test_every_sample_of_a_move():
    from grasp2f import body_of, motion_loads, read_trajectory

    spec = load_config(CAN)
    traj = read_trajectory(MOVE)
    ml = motion_loads(spec, body_of(spec), traj)
    loads = (ml.alpha_deg[::25], ml.force[::25], ml.moment[::25])
    res = require(spec, 120.0, *loads)
    check_answers(spec.problem, res, loads, min_checked=10)
    r = res.results[0]
    assert r.friction.least <= spec.problem.friction[0]  # `motion` says this move holds at 3 N
    assert res.load_angle_deg.shape == (len(loads[0]),)


def test_the_exact_answer_matches_the_squeeze_interval_at_the_configured_limits():
    """The configured μ holds at some squeeze exactly when the least μ is at most it (squeeze's own interval)."""
    spec = load_config(THESIS)
    for theta in np.linspace(60, 165, 22):
        r = require(spec, float(theta)).results[0]
        span = common_squeeze(spec.problem, float(theta), nominal(), math.inf)
        mu_ok = r.friction.least is not None and r.friction.least <= 1.0
        assert mu_ok == (span is not None), theta


# --- none, and why --------------------------------------------------------------------------------------------


def test_a_pose_the_hand_cannot_take_has_no_answer():
    r = require(load_config(THESIS), 170.0).results[0]
    assert not r.pose_ok and "clearance finger 1 distal link" in r.pose_failing
    assert all(ll.least is None and "cannot take the pose" in ll.why for _, _, ll in answers(r))


def test_another_limit_that_fails_for_every_squeeze_leaves_no_answer():
    spec = load_config(THESIS)
    tight = dataclasses.replace(spec.problem, crush=(0.1, 0.1))  # C'n ≥ 1/(2√2) whatever the squeeze at 135°
    r = require(tight, 135.0).results[0]
    assert r.friction.least is None and "crush contact" in r.friction.why
    assert r.crush.least == pytest.approx(1 / (2 * math.sqrt(2)), rel=1e-12)  # its own answer exists


def test_a_fixed_squeeze_where_another_limit_fails():
    r = require(load_config(THESIS), 135.0, squeeze=3.0).results[0]
    assert r.friction.least is None and "crush contact 1" in r.friction.why and "3" in r.friction.why
    assert r.crush.least is None and "torque joint" in r.crush.why  # torque fails at λ' = 3 too


def test_a_least_value_only_approached_without_bound():
    """No crush or torque limit, θ = 90°: μ ≥ 1/(2λ') → 0 as λ' → ∞, attained by no finite squeeze."""
    p = GraspProblem(radius=0.5, friction=(1.0, 1.0))
    r = require(p, 90.0).results[0]
    assert r.friction.least == pytest.approx(0.0, abs=1e-15)  # |cot θ|, the limit (cos 90° rounds to 6e-17)
    assert r.friction.squeeze is None and not r.friction.attained
    assert "without bound" in r.friction.why
    capped = require(p, 90.0, squeeze_max=4.0).results[0]
    assert capped.friction.least == pytest.approx(1 / 8, rel=1e-12) and capped.friction.squeeze == 4.0
    assert r.torque is None and r.torque_joints == ()


# --- arguments, API, doctest --------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, message", [
    ({"angle_deg": 0.0}, "angle_deg must be a grasp angle"),
    ({"angle_deg": [[90.0]]}, "angle_deg must be a number or a 1-D array"),
    ({"angle_deg": 90.0, "force": -1.0}, "force must be"),
    ({"angle_deg": 90.0, "squeeze": -1.0}, "squeeze must be a finite number ≥ 0"),
    ({"angle_deg": 90.0, "squeeze_max": float("nan")}, "squeeze_max must be"),
    ({"angle_deg": 90.0, "force": []}, "at least one load"),
])
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(grasp2f.ModelError, match=message):
        require(load_config(THESIS), **kwargs)


def test_public_api_and_doctest():
    assert {"require", "RequireResult", "Requirement", "LeastLimit"} <= set(grasp2f.__all__)
    assert grasp2f.require is require
    module = importlib.import_module("grasp2f.require")
    module = sys.modules["grasp2f.require"]
    tests = doctest.DocTestFinder().find(module)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0 and runner.summarize(verbose=False).attempted >= 3


# --- the command line -----------------------------------------------------------------------------------------

cli = CliRunner()


def run(*args, input=None):
    return cli.invoke(app, ["require", *args], input=input)


def test_json_document():
    r = run(THESIS, "--angle", "90", "--json")
    assert r.exit_code == 0 and r.stderr == ""
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.require/1" and doc["units"] == "normalized"
    assert doc["loads"]["kind"] == "nominal" and doc["squeeze"] == {"fixed": None, "max": None}
    (res,) = doc["results"]
    assert res["angle_deg"] == 90.0 and res["pose_ok"]
    assert res["friction"]["least"] == pytest.approx(0.5) and res["friction"]["squeeze"] == pytest.approx(1.0)
    assert [c["contact"] for c in res["friction"]["contacts"]] == [1, 2]
    assert [c["contact"] for c in res["crush"]["contacts"]] == [1, 2]
    assert res["torque"]["common"]["least"] == res["torque"]["least"]
    assert set(res["torque"]["joints"]) == {"joint1", "joint2", "joint4", "joint5"}
    assert res["friction"]["load"]["angle_deg"] == 180.0


def test_json_si_units_and_trajectory():
    r = run(CAN, "--trajectory", MOVE, "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    spec = load_config(CAN)
    assert doc["loads"] == {"kind": "trajectory", "count": 1001, "trajectory": MOVE}
    res = doc["results"][0]
    crush, torque = res["crush"], res["torque"]["joints"]["joint1"]
    assert crush["least_N"] >= crush["least"] * spec.force_scale * (1 - 1e-15)
    assert crush["least_N"] / spec.force_scale >= crush["least"]  # typed back, it still holds
    assert torque["least_Nm"] == pytest.approx(torque["least"] * spec.problem.hand.palm_width * spec.force_scale)
    assert crush["squeeze_N"] == pytest.approx(crush["squeeze"] * spec.force_scale)
    assert 0.0 <= crush["load"]["t"] <= 2.0 and "force_N" in crush["load"]
    assert doc["configured"]["crush_N"] == pytest.approx([25.0, 25.0])


def test_fixed_squeeze_in_newtons_and_sweep():
    r = run(CAN, "--squeeze", "3", "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["squeeze"]["fixed_N"] == pytest.approx(3.0)
    assert doc["results"][0]["friction"]["squeeze_N"] == pytest.approx(3.0)
    r = run(THESIS, "--angles", "80:160:20", "--json")
    assert r.exit_code == 0
    assert [x["angle_deg"] for x in json.loads(r.stdout)["results"]] == [80, 100, 120, 140, 160]


def test_tables_and_csv():
    r = run(THESIS, "--angle", "90")
    assert r.exit_code == 0 and "Least limits at θ = 90°" in r.stdout and "friction μ1 (μ2 = 1)" in r.stdout
    assert "torque joint 5" in r.stdout
    r = run(THESIS, "--angles", "80:170:10")
    assert r.exit_code == 0 and "Least limits by grasp angle" in r.stdout and "pose: clearance" in r.stdout
    r = run(CAN, "--trajectory", MOVE, "--angles", "150:155:5")  # at 155° friction 0.6 is short: crush has none
    assert r.exit_code == 0 and "crush: no squeeze satisfies friction contact" in " ".join(r.stdout.split())
    r = run(CAN, "--csv")  # data: one header row, one number per cell at full precision, as the JSON has it
    assert r.exit_code == 0
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert list(rows[0]) == ["config", "table", "limit", "unit", "configured", "least", "at λ (N)", "attained at",
                             "binding"]
    crush1 = next(row for row in rows if row["limit"] == "crush contact 1")
    doc = json.loads(run(CAN, "--json").stdout)["results"][0]["crush"]["contacts"][0]
    assert crush1["unit"] == "N" and crush1["binding"] == "crush contact 1"
    assert float(crush1["least"]) == doc["least_N"] and float(crush1["at λ (N)"]) == doc["squeeze_N"]


@pytest.mark.parametrize("args, start", [
    (["--angle", "abc"], "error: --angle: "),
    (["--squeeze-max", "-1"], "error: --squeeze-max: "),
    (["--squeeze", "1", "--squeeze-max", "2"], "error: --squeeze and --squeeze-max: "),
    (["--angle", "90", "--angles", "80:100:10"], "error: --angle and --angles: "),
    (["--angles", "0:10:5"], "error: --angles '0:10:5': "),
    (["--trajectory", MOVE, "--moment", "0.1"], "error: --moment: not used with --trajectory"),
    (["--trajectory", MOVE], "error: "),  # the thesis config has no mass
])
def test_bad_options_exit_2_with_one_line(args, start):
    r = run(THESIS, *args)
    assert r.exit_code == 2 and r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(start), r.stderr


def test_help():
    r = cli.invoke(app, ["require", "--help"])
    assert r.exit_code == 0 and "Usage: grasp2f require [OPTIONS]" in r.stdout and "--trajectory" in r.stdout


@pytest.mark.parametrize("kw, word", [({"max_pairs": 0}, "max_pairs"), ({"rtol": float("nan")}, "rtol"),
                                      ({"rtol": 1.0}, "rtol"), ({"max_pairs": 2.5}, "max_pairs")])
def test_the_search_keywords_are_checked(kw, word):
    from grasp2f import ModelError

    with pytest.raises(ModelError, match=word):
        require(GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5)), 100.0, **kw)


def test_a_search_cut_short_is_an_error_not_a_value():
    """_minimax with fewer pairs than its search takes refuses instead of answering (a rising and a falling
    line whose crossing is under a third, rising, function: two pairs are needed)."""
    from grasp2f import ModelError
    from grasp2f.require import _Funcs, _minimax

    # g0 = λ (rising), g1 = 2 − λ (falling), g2 = 0.5 + 0.6 λ (rising, above the first crossing at λ = 1)
    f = _Funcs(np.array([0.0, 2.0, 0.5]), np.array([1.0, -1.0, 0.6]), np.ones(3), np.zeros(3), np.zeros(3, int),
               np.array(["a", "b", "c"]))
    value, lam, _ = _minimax(f, 0.0, 2.0)
    assert lam == pytest.approx(1.5 / 1.6, rel=1e-12) and value == pytest.approx(2 - 1.5 / 1.6, rel=1e-12)
    with pytest.raises(ModelError, match="max_pairs = 1"):
        _minimax(f, 0.0, 2.0, max_pairs=1)


def test_a_least_rating_of_zero_is_shown_as_any_positive_one_and_a_tiny_one_holds():
    r = run(THESIS)
    row = next(ln for ln in r.stdout.splitlines() if ln.strip().startswith("torque joint 1"))
    assert "0 (any > 0)" in row
    doc = json.loads(run(THESIS, "--json").stdout)
    j1 = doc["results"][0]["torque"]["joints"]["joint1"]
    assert j1["least"] == 0.0
    spec = grasp2f.load_config(THESIS, {"limits": {"torque": [1e-9, 1.0, 1.0, 1.0]}})
    ev = grasp2f.evaluate(spec.problem, doc["results"][0]["angle_deg"], j1["squeeze"])
    assert bool(ev.holds)
