"""`require` over a box of loads (issue 23 §1), checked from first principles.

The box is ``withstand``'s: α on an arc (possibly through 0°), F* ∈ [F_lo,
F_hi], M* ∈ [M_lo, M_hi], every load held at one squeeze.  Each least value L
reported at squeeze λ* is checked against an independent computation written
here, which shares nothing with the exchange of worst loads that found it:

* the rows of the model (``margin_model``), each minimised over the box by a
  dense scan of α (then Newton steps on the row's α-derivative from the best
  grid point) and of F*, M*; then the λ' that keep every row ≥ 0 (an LP in one
  variable: the λ' term of a row is the same at every load); then a bisection
  on the limit for the least value with a λ' that holds (test code may bisect
  on a verdict: the core may not).  A scan finds a row's minimum or misses it
  upward, so "no λ' holds" found here is true of the box;
* at L and λ* ``withstand`` (the box verdict) holds, and at the worst load
  reported ``evaluate``'s own forces or torques need exactly L;
* with L (1 − 1e-9) the independent LP finds no λ' that holds, and
  ``withstand`` fails on a λ' grid.

A box of zero width is the nominal load: the same answer as ``require``, bit
for bit.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import grasp2f
from grasp2f import GraspProblem, evaluate, load_config, margin_model, require, require_box, withstand
from grasp2f.cli import app

from .test_require import answers, limited  # the one-grasp checks' helpers: the problem a least value claims

ROOT = Path(__file__).resolve().parents[1]
THESIS = str(ROOT / "configs" / "whalen1988.toml")
CAN = str(ROOT / "configs" / "can_si.toml")
MOVE = str(ROOT / "configs" / "pick_place.csv")
JOINTS = (1, 2, 4, 5)
BIG = sys.float_info.max
MEASURED: list[float] = []  # relative differences to the independent least values (printed with -s)


# --- the independent check ----------------------------------------------------------------------------------


def row_minima(coef: np.ndarray, box, n: int = 1441):
    """Per row of 2 sin θ · margin / w = c0 + cλ λ' + cx Lx + cy Ly + cM M*: (its least over the box without the
    λ' term, cλ).  Dense α scan, then Newton on the α-derivative inside the arc; F* and M* scanned at 3 points."""
    (a0, a1), (f0, f1), (m0, m1) = box
    if a1 < a0:
        a1 += 360.0
    lo, hi = math.radians(a0), math.radians(a1)
    al = np.linspace(lo, hi, n)
    c0, cl, cx, cy, cm = coef.T
    g = cy[:, None] * np.cos(al) - cx[:, None] * np.sin(al)  # Lx = −F sin α, Ly = F cos α
    a = al[np.argmin(g, axis=1)]
    for _ in range(4):
        d1 = -cy * np.sin(a) - cx * np.cos(a)
        d2 = -cy * np.cos(a) + cx * np.sin(a)
        a = np.clip(a - np.where(d2 > 0, d1 / np.where(d2 > 0, d2, 1.0), 0.0), lo, hi)
    gmin = np.minimum(g.min(axis=1), cy * np.cos(a) - cx * np.sin(a))
    F, M = np.linspace(f0, f1, 3), np.linspace(m0, m1, 3)
    vals = c0[:, None, None] + F[None, :, None] * gmin[:, None, None] + cm[:, None, None] * M[None, None, :]
    return vals.reshape(len(c0), -1).min(axis=1), cl


def some_squeeze_holds(problem, theta, box, squeeze_max=math.inf, fixed=None) -> bool:
    """Is there a λ' (in [0, squeeze_max], or ``fixed``) at which every row holds at every load of the box?"""
    mm = margin_model(problem, math.radians(theta))
    if not bool(mm.geometry_ok()):
        return False
    A, b = row_minima(np.asarray(mm.coefficients).reshape(-1, 5), box)
    if fixed is not None:
        return bool(np.all(A + b * fixed >= 0))
    if np.any((b == 0) & (A < 0)):
        return False
    with np.errstate(divide="ignore", invalid="ignore"):
        x = -A / b
    lo = max([0.0, *x[b > 0]])
    hi = min([squeeze_max, *x[b < 0]])
    return lo <= hi


def independent_least(problem, theta, box, kind, index, around: float, squeeze_max=math.inf, fixed=None):
    """The least limit with some λ' holding, by bisection to 1e-13 relative.

    The bracket starts 1e-7 (relative) around ``around`` and widens until its
    ends are a failing and a holding limit: a value reported far off is
    measured as far off, only sooner found when close.
    """
    def ok(v):
        return some_squeeze_holds(limited(problem, kind, index, v), theta, box, squeeze_max, fixed)

    if ok(0.0):
        return 0.0
    lo, hi, grow = around * (1 - 1e-7), max(around * (1 + 1e-7), 1e-300), 1e-7
    while not ok(hi):
        grow *= 10.0
        hi = around * (1 + grow) + grow
        assert grow < 1e9
    while lo > 0 and ok(lo):
        grow *= 10.0
        lo = around * max(0.0, 1 - grow)
    while hi - lo > 1e-13 * hi:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def need_at(problem, theta, lam, load, binding: str) -> float:
    """What the binding row needs at one load, from evaluate's own contact forces and torques."""
    ev = evaluate(problem, theta, lam, *load)
    fc = np.asarray(ev.forces, float).reshape(-1)
    k = int(binding.split()[-1])
    if binding.startswith("friction"):
        return abs(fc[2 * k - 1]) / fc[2 * k - 2]
    if binding.startswith("crush"):
        return fc[2 * k - 2]
    return abs(np.asarray(ev.torques, float).reshape(-1)[JOINTS.index(k)])


def check_box_answers(problem, res, *, squeeze_max=math.inf, fixed=None, only=None, lp=True) -> int:
    """Every attained answer of a require_box result passes the checks of the module docstring."""
    box = res.box
    checked = 0
    for r in res.results:
        for kind, index, ll in answers(r):
            if only is not None and (kind, index) not in only:
                continue
            if ll.least is None:
                if lp and r.pose_ok and "approached" not in (ll.why or ""):  # none: no limit at all helps
                    assert not some_squeeze_holds(limited(problem, kind, index, 1e200), r.angle_deg, box,
                                                  squeeze_max, fixed), (r.angle_deg, kind, index, ll.why)
                continue
            if ll.squeeze is None:
                continue
            L, lam = ll.least, ll.squeeze
            assert 0.0 <= lam <= squeeze_max and (fixed is None or lam == fixed)
            at = limited(problem, kind, index, L)
            assert withstand(at, r.angle_deg, lam, *box).holds, (r.angle_deg, kind, index, ll)
            load = (res.load_angle_deg[ll.load], res.force[ll.load], res.moment[ll.load])
            (a0, a1), (f0, f1), (m0, m1) = box
            assert (load[0] - a0) % 360.0 <= (a1 - a0) + 1e-9 and f0 <= load[1] <= f1 and m0 <= load[2] <= m1
            assert ll.binding is not None and ll.binding.startswith(kind)
            need = need_at(problem, r.angle_deg, lam, load, ll.binding)
            assert need == pytest.approx(L, rel=1e-9, abs=1e-15), (kind, index, need, L)
            if lp:
                ind = independent_least(problem, r.angle_deg, box, kind, index, L, squeeze_max, fixed)
                rel = abs(L - ind) / max(ind, 1e-300) if ind > 1e-12 else abs(L - ind)
                MEASURED.append(rel)
                assert rel <= 1e-9, (r.angle_deg, box, kind, index, L, ind)
                if L > 1e-6:
                    below = limited(problem, kind, index, L * (1 - 1e-9))
                    assert not some_squeeze_holds(below, r.angle_deg, box, squeeze_max, fixed)
                    grid = [fixed] if fixed is not None else np.linspace(0.0, min(squeeze_max, 3.0 * lam + 1), 7)
                    assert not any(withstand(below, r.angle_deg, float(x), *box).holds for x in grid)
            checked += 1
    return checked


def loose(spec):
    """The thesis hand with roomier limits, so that boxes of loads leave answers to check."""
    return dataclasses.replace(spec.problem, friction=(1.2, 1.0), crush=(3.0, 2.5), torque=(3.0, 2.5, 3.0, 2.0))


def random_box(rng, wrap=False):
    c = float(rng.uniform(-20, 20) if wrap else rng.uniform(120, 240))
    w = float(rng.uniform(0, 90))
    f0 = float(rng.uniform(0, 1.0))
    m0 = float(rng.uniform(-0.1, 0.05))
    return ((c - w / 2) % 360.0, (c + w / 2) % 360.0), (f0, f0 + float(rng.uniform(0, 0.5))), \
        (m0, m0 + float(rng.uniform(0, 0.1)))


# --- first principles ----------------------------------------------------------------------------------------

SOME = {("friction", None), ("friction", 1), ("crush", None), ("crush", 2), ("torque", None), ("torque", 4)}


def test_random_grasps_and_boxes_agree_with_an_independent_lp():
    problem = loose(load_config(THESIS))
    rng = np.random.default_rng(2023)
    total = 0
    for n in range(10):
        theta = float(rng.uniform(75, 155))
        box = random_box(rng, wrap=n % 3 == 0)
        total += check_box_answers(problem, require_box(problem, theta, *box), only=SOME)
    bare = GraspProblem(radius=0.5, friction=(0.8, 0.8), crush=(2.0, 2.0))  # no hand: friction and crush alone
    for _ in range(4):
        theta, box, top = float(rng.uniform(50, 150)), random_box(rng), float(rng.uniform(1.0, 6.0))
        total += check_box_answers(bare, require_box(bare, theta, *box, squeeze_max=top), squeeze_max=top,
                                   only=SOME)
    assert total >= 30
    print(f"\n{len(MEASURED)} least values, largest relative difference to the independent LP "
          f"{max(MEASURED):.2e}")


def test_capped_and_fixed_squeeze():
    problem = loose(load_config(THESIS))
    box = ((160.0, 215.0), (0.6, 1.1), (-0.05, 0.02))
    res = require_box(problem, 110.0, *box, squeeze_max=0.9)
    assert check_box_answers(problem, res, squeeze_max=0.9, only=SOME) >= 3
    res = require_box(problem, 125.0, *box, squeeze=1.0)
    assert check_box_answers(problem, res, fixed=1.0, only=SOME) >= 3


def test_every_answer_of_one_box_without_the_lp():
    """All 13 answers at a few grasps: withstand holds at L, the worst load needs L (no bisection: fast)."""
    problem = loose(load_config(THESIS))
    box = ((150.0, 200.0), (0.5, 1.0), (0.0, 0.05))
    assert sum(check_box_answers(problem, require_box(problem, th, *box), lp=False)
               for th in (95.0, 110.0, 130.0)) >= 25


def test_an_ellipse():
    spec = load_config(str(ROOT / "configs" / "ellipse.toml"))
    box = ((170.0, 200.0), (0.8, 1.0), (-0.02, 0.02))
    res = require_box(spec, spec.grasp_angle_deg, *box)
    assert check_box_answers(spec.problem, res, only={("friction", None), ("crush", None), ("torque", None)}) >= 2


def test_a_zero_width_box_is_the_nominal_answer():
    for path, thetas, kws in ((THESIS, (90.0, 110.893, 135.0, 170.0), ({}, {"squeeze_max": 0.9}, {"squeeze": 1.0})),
                              (CAN, (120.0, 140.0), ({},)),
                              (str(ROOT / "configs" / "per_contact_friction.toml"), (100.0,), ({},))):
        spec = load_config(path)
        a, m = spec.load.angle_deg, spec.load.moment
        for kw in kws:
            nominal = require(spec, list(thetas), a, 1.0, m, **kw)
            boxed = require_box(spec, list(thetas), (a, a), (1.0, 1.0), (m, m), **kw)
            assert boxed.results == nominal.results, (path, kw)
            assert boxed.load_angle_deg.tolist() == [a] and boxed.force.tolist() == [1.0]
    # any single load, not only the configured one
    spec = load_config(THESIS)
    box = ((200.0, 200.0), (0.7, 0.7), (0.03, 0.03))
    assert require_box(spec, 120.0, *box).results == require(spec, 120.0, 200.0, 0.7, 0.03).results


def test_the_arc_through_zero():
    """350:10, −10:10 and 350:370 are one arc; the worst load of an arc through 0° is on it."""
    problem = loose(load_config(THESIS))
    boxes = [((a0, a1), (0.2, 0.6), (0.0, 0.05)) for a0, a1 in ((350.0, 10.0), (-10.0, 10.0), (350.0, 370.0))]
    got = [require_box(problem, 100.0, *b) for b in boxes]
    assert got[0].results == got[1].results == got[2].results
    assert check_box_answers(problem, got[0], only=SOME) >= 3
    assert all(a >= 350.0 or a <= 10.0 for a in got[0].load_angle_deg)


def test_a_wider_box_needs_at_least_as_much():
    problem = loose(load_config(THESIS))
    small = require_box(problem, 110.0, (170.0, 190.0), (0.8, 1.0), (0.0, 0.0)).results[0]
    large = require_box(problem, 110.0, (160.0, 200.0), (0.6, 1.2), (-0.02, 0.02)).results[0]
    nominal = require(problem, 110.0).results[0]
    for (_, _, n), (_, _, s), (_, _, big) in zip(answers(nominal), answers(small), answers(large)):
        if big.least is not None:
            assert s.least is not None and n.least is not None and n.least <= s.least <= big.least


def test_the_worst_load_of_the_pinch():
    """θ = 90°: C'1n = λ' + F* sin α / 2, C'1t = −F* cos α / 2; at α = 210°, F* = 1.2 with λ' ≤ 0.7 (torque):
    μ = 0.6 cos 30° / 0.4 = 3√3/4 (the doctest of require_box)."""
    res = require_box(load_config(THESIS), 90.0, (150.0, 210.0), (0.5, 1.2))
    r = res.results[0]
    assert r.friction.least == pytest.approx(3 * math.sqrt(3) / 4, rel=1e-12)
    assert r.friction.squeeze == pytest.approx(0.7, rel=1e-12)
    k = r.friction.load
    assert (res.load_angle_deg[k], res.force[k], res.moment[k]) == (210.0, 1.2, 0.0)


# a box where contact 1's friction need is largest inside the arc and the squeeze is inside its interval: the
# exchange takes 4 rounds (no hand, crush 2 caps the squeeze)
BARE = GraspProblem(radius=0.5, friction=(0.8, 0.8), crush=(2.0, 2.0))
INSIDE = (64.26017127705816, ((323.6420546646453, 351.64962355326696), (0.004899414988575601, 0.5002717741091867),
                              (-0.10624751780161298, -0.026838979285081013)))


def test_an_interior_worst_direction_and_squeeze():
    theta, box = INSIDE
    res = require_box(BARE, theta, *box)
    ll = res.results[0].friction_contacts[0]
    assert check_box_answers(BARE, res, only={("friction", 1)}) == 1
    a = res.load_angle_deg[ll.load]
    assert box[0][0] + 1.0 < a < box[0][1] - 1.0  # a critical α, not an arc end
    assert 0.2 < ll.squeeze < 1.9  # neither end of the squeeze interval


# --- arguments --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, message", [
    ({"alpha": (0.0, 400.0)}, "alpha range spans more than 360°"),
    ({"alpha": (0.0,)}, "alpha must be a \\(lo, hi\\) pair"),
    ({"force": (-1.0, 1.0)}, "force must be a \\(lo, hi\\) pair of finite numbers ≥ 0"),
    ({"force": (2.0, 1.0)}, "force range needs 0 ≤ lo ≤ hi"),
    ({"moment": (1.0, float("nan"))}, "moment must be"),
    ({"max_rounds": 0}, "max_rounds"),
    ({"squeeze": -1.0}, "squeeze must be a finite number ≥ 0"),
])
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(grasp2f.ModelError, match=message):
        require_box(load_config(THESIS), 100.0, **kwargs)


def test_an_exchange_cut_short_is_an_error_not_a_value():
    theta, box = INSIDE
    with pytest.raises(grasp2f.ModelError, match="max_rounds = 3"):
        require_box(BARE, theta, *box, max_rounds=3)


def test_public_api():
    assert "require_box" in grasp2f.__all__ and grasp2f.require_box is require_box


# --- the command line -----------------------------------------------------------------------------------------

cli = CliRunner()


def run(*args):
    return cli.invoke(app, ["require", *args])


def test_json_document_of_a_box():
    r = run(THESIS, "--angle", "90", "--load-angle", "150:210", "--force", "0.5:1.2", "--json")
    assert r.exit_code == 0 and r.stderr == ""
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.require/1"
    assert doc["loads"] == {"kind": "box", "count": None,
                            "box": {"alpha_deg": [150.0, 210.0], "force": [0.5, 1.2], "moment": [0.0, 0.0]}}
    (res,) = doc["results"]
    fr = res["friction"]
    assert fr["least"] == pytest.approx(3 * math.sqrt(3) / 4, rel=1e-12) and fr["binding"] == "friction contact 1"
    assert fr["load"] == {"angle_deg": 210.0, "force": 1.2, "moment": 0.0}
    assert res["torque"]["common"]["load"]["angle_deg"] == 210.0
    assert set(res["torque"]["joints"]) == {"joint1", "joint2", "joint4", "joint5"}
    assert [c["contact"] for c in fr["contacts"]] == [1, 2]


def test_json_si_box_through_zero_and_tables():
    r = run(CAN, "--angle", "100", "--load-angle", "170:190", "--force", "0:6", "--moment", "-0.02:0.02", "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    spec = load_config(CAN)
    box = doc["loads"]["box"]
    assert box["force_N"] == pytest.approx([0.0, 6.0]) and box["moment_Nm"] == pytest.approx([-0.02, 0.02])
    assert box["force"][1] == pytest.approx(6.0 / spec.force_N(1.0))
    crush = doc["results"][0]["crush"]
    assert crush["least_N"] >= crush["least"] * spec.force_scale * (1 - 1e-15)
    assert 0.0 <= crush["load"]["force_N"] <= 6.0 + 1e-12 and "index" not in crush["load"]
    assert crush["squeeze_N"] == pytest.approx(crush["squeeze"] * spec.force_scale)
    r = run(THESIS, "--angle", "100", "--load-angle", "350:10", "--force", "0.2:0.6")
    assert r.exit_code == 0 and r.stderr == ""
    text = " ".join(r.stdout.split())
    assert "every load α ∈ [350°, 10°] (through 0°), F* ∈ [0.2, 0.6], M* = 0" in text
    assert "worst α worst F* binding" in text and "worst M*" not in text  # a column per side that varies
    r = cli.invoke(app, ["require", CAN, "--load-angle", "170:190", "--force", "0:6", "--moment", "-0.01:0.01"],
                   env={"COLUMNS": "240"})  # wide enough for every heading on one line
    text = " ".join(r.stdout.split())
    assert r.exit_code == 0 and "F ∈ [0, 6] N, M ∈ [-0.01, 0.01] N·m" in text
    assert "worst α worst F (N) worst M (N·m) binding" in text


def test_single_values_keep_the_nominal_load():
    one = json.loads(run(THESIS, "--angle", "120", "--load-angle", "170", "--json").stdout)
    assert one["loads"]["kind"] == "nominal" and one["loads"]["load"]["angle_deg"] == 170.0
    zero = json.loads(run(THESIS, "--angle", "120", "--load-angle", "170:170", "--force", "1", "--json").stdout)
    assert zero["loads"]["kind"] == "box"
    for k in ("friction", "crush", "torque"):  # a zero-width box: the nominal answer
        assert zero["results"][0][k]["least"] == one["results"][0][k]["least"]
        assert zero["results"][0][k]["squeeze"] == one["results"][0][k]["squeeze"]


@pytest.mark.parametrize("args, start", [
    (["--load-angle", "10:400"], "error: --load-angle '10:400': an arc spans at most 360° (HI − LO = 390°)"),
    (["--force", "-1:2"], "error: --force '-1:2': F* must be ≥ 0 (got LO -1)"),
    (["--force", "2:1"], "error: --force '2:1': LO must not exceed HI (got LO 2, HI 1)"),
    (["--moment", "a:0.1"], "error: --moment 'a:0.1': LO 'a' is not a number"),
    (["--moment", "0:inf"], "error: --moment '0:inf': HI must be a finite number"),
    (["--load-angle", "1:2:3"], "error: --load-angle '1:2:3': expected LO:HI"),
    (["--trajectory", MOVE, "--force", "0:1"], "error: --force: not used with --trajectory"),
    (["--trajectory", MOVE, "--load-angle", "150:210"], "error: --load-angle: not used with --trajectory"),
])
def test_bad_box_options_exit_2_with_one_line(args, start):
    r = run(CAN, *args)
    assert r.exit_code == 2 and r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(start), r.stderr
    assert "Traceback" not in r.stderr


def test_help_names_the_box():
    r = cli.invoke(app, ["require", "--help"])
    text = " ".join(r.stdout.split())
    assert r.exit_code == 0 and "--force" in text and "every load of a box" in text and "LO:HI" in text
