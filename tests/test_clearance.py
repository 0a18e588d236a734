"""Clearance (issue 9): links outside the object, middle joints above the palm, fingers apart.

Expected values come from plain geometry written in tests/reference.py (closest
point by projection, line–line intersection, power of a point), never from
grasp2f.clearance; the thesis-hand numbers are derived in closed form
(docs/thesis-errata.md).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import (
    GraspProblem,
    evaluate,
    feasible_angles,
    load_config,
    load_tolerance,
    optimize,
    squeeze_interval,
    withstand,
)
from grasp2f.errors import ConfigError
from grasp2f.model.kinematics import inverse_kinematics

from . import reference as ref
from .conftest import THESIS_HAND, random_case, reference_of

CLEAR_LO = math.degrees(math.atan(3 / 4))
CLEAR_HI = 180.0 - math.degrees(math.atan(7 / 24))
THESIS = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5), (1.0,) * 4, THESIS_HAND)
IN = replace(THESIS, hand=replace(THESIS_HAND, knuckles="in"))


def _ref_key(name: str) -> str:
    """"clearance finger 1 distal link" → "distal 1"; "clearance fingers 1–2" → "fingers"."""
    if name == "clearance fingers 1–2":
        return "fingers"
    words = name.split()
    return f"{words[3]} {words[2]}"


def _ref_rows(problem, theta_deg):
    """Independent verdicts per clearance row and reach, arrays of θ's shape."""
    r = reference_of(problem)
    th = np.deg2rad(np.asarray(theta_deg, float))
    q = ref.ik_thesis(r["hand"], r["r"], th)
    each = [np.all(np.isfinite(q[..., :2]), -1), np.all(np.isfinite(q[..., 2:]), -1)]
    reach = {"1": each[0], "2": each[1], "fingers": each[0] & each[1]}
    rows = ref.clearance(r["hand"], r["r"], th, np.where(np.isfinite(q), q, 0.0))
    # a row exists where its finger(s) reach; reach[k] tells that for row k
    ok = {k: reach[k.split()[-1] if k != "fingers" else "fingers"] for k in rows}
    return {k: v & ok[k] for k, v in rows.items()}, ok


# ------------------------------------------------------------------ the thesis hand
def test_thesis_hand_knuckles_out_is_clear_between_the_two_tangencies():
    res = feasible_angles(THESIS, 1.0)
    fam = res.families["clearance"]
    assert len(fam) == 1
    assert_allclose(fam.as_lists()[0], [CLEAR_LO, CLEAR_HI], atol=1e-9)
    iv = fam.intervals[0]
    distal = {"clearance finger 1 distal link", "clearance finger 2 distal link"}
    assert set(iv.lo_binding) == set(iv.hi_binding) == distal


def test_thesis_combined_ranges_with_clearance():
    one = feasible_angles(THESIS, 1.0).feasible
    assert_allclose(one.as_lists(), [[90.0, 135 + math.degrees(math.atan(0.5))]], atol=1e-9)
    zero = feasible_angles(THESIS, 0.0).feasible
    assert_allclose(zero.as_lists(), [[135.0, CLEAR_HI]], atol=1e-9)
    assert set(zero.intervals[0].hi_binding) == {"clearance finger 1 distal link", "clearance finger 2 distal link"}
    # the thesis's model, literally: no clearance, the λ' = 0 range runs to the open end
    literal = feasible_angles(replace(THESIS, hand=replace(THESIS_HAND, clearance=False)), 0.0)
    assert "clearance" not in literal.families
    assert_allclose(literal.feasible.as_lists(), [[135.0, 180.0]], atol=1e-9)


def test_thesis_hand_knuckles_in_is_never_clear():
    res = feasible_angles(IN, 1.0)
    assert res.families["clearance"].is_empty and res.feasible.is_empty
    # and why: the fingers cross everywhere (independent geometry agrees on a scan)
    theta = np.linspace(0.5, 179.5, 719)
    rows, exists = _ref_rows(IN, theta)
    assert exists["fingers"].all() and not rows["fingers"].any()


def test_knuckles_in_at_100_deg_fails_in_every_command():
    ev = evaluate(IN, 100.0, 1.0)
    failing = {n for n, m in zip(ev.names, ev.margins) if m < 0}
    assert not bool(ev.holds)
    assert {"clearance finger 1 distal link", "clearance finger 2 distal link", "clearance fingers 1–2"} <= failing
    tol = load_tolerance(IN, 100.0, 1.0)
    assert tol.reachable and not tol.clear and not tol.holds_at_nominal
    assert tol.alpha.band.is_empty and tol.force.band.is_empty and tol.moment.band.is_empty
    si = squeeze_interval(IN, 100.0)
    assert not si.holds and "clearance fingers 1–2" in si.conflict
    w = withstand(IN, 100.0, 1.0)
    assert not w.holds and "clearance fingers 1–2" in w.unreachable


def test_optimum_is_a_clear_grasp():
    res = optimize(THESIS, squeeze_max=2.0)
    rows, _ = _ref_rows(THESIS, np.array([res.best.angle_deg]))
    assert all(bool(v.all()) for v in rows.values())
    assert optimize(IN, squeeze_max=2.0).best is None


# ------------------------------------------------------------ random hands, exact ends
SEEDS = range(16)


def _random(seed):
    problem, _, lam = random_case(seed)
    rng = np.random.default_rng(1000 + seed)
    knuckles = "out" if seed % 2 == 0 else "in"
    return replace(problem, hand=replace(problem.hand, knuckles=knuckles, tilt_deg=float(rng.uniform(-30, 30)))), lam


@pytest.mark.parametrize("seed", SEEDS)
def test_every_clearance_endpoint_is_where_the_independent_geometry_flips(seed):
    problem, lam = _random(seed)
    res = feasible_angles(problem, lam)
    delta = 1e-7
    for name, s in res.constraints.items():
        if not name.startswith("clearance"):
            continue
        key = _ref_key(name)
        for iv in s:
            for end, inward, binding in ((iv.lo, +1, iv.lo_binding), (iv.hi, -1, iv.hi_binding)):
                if not binding:
                    continue  # a domain end, not a root
                inside, outside = end + inward * delta, end - inward * delta
                rows, exists = _ref_rows(problem, np.array([inside, outside]))
                assert rows[key][0], (seed, name, end, "fails just inside")
                if binding == (name,):
                    assert exists[key][1] and not rows[key][1], (seed, name, end, "holds just outside")
                else:  # the pose ends: the finger stops reaching there
                    assert all(b.startswith("reach") for b in binding) and not exists[key][1], (seed, name, end)


@pytest.mark.parametrize("seed", SEEDS)
def test_sampled_angles_agree_with_the_independent_geometry(seed):
    problem, lam = _random(seed)
    res = feasible_angles(problem, lam)
    theta = np.linspace(0.05, 179.95, 9001)
    rows, _ = _ref_rows(problem, theta)
    for name, s in res.constraints.items():
        if not name.startswith("clearance"):
            continue
        member = np.array([s.contains(t) for t in theta])
        ends = np.array(s.ends() or [np.inf])
        far = np.min(np.abs(theta[:, None] - ends[None, :]), axis=1) > 1e-6
        assert np.array_equal(member[far], rows[_ref_key(name)][far]), (seed, name)


def test_the_random_hands_exercise_every_row():
    """Over the seeds, every clearance row binds somewhere (the tests above are not vacuous)."""
    seen = set()
    for seed in SEEDS:
        problem, lam = _random(seed)
        for name, rows in feasible_angles(problem, lam).constraints.items():
            if name.startswith("clearance"):
                for iv in rows:
                    seen |= {b for b in set(iv.lo_binding) | set(iv.hi_binding) if b == name}
    assert seen == {f"clearance finger {i} {w}" for i in (1, 2) for w in ("proximal link", "distal link", "palm")} | {
        "clearance fingers 1–2"}


@pytest.mark.parametrize("seed", range(8))
def test_evaluate_margins_change_sign_with_the_independent_verdicts(seed):
    problem, lam = _random(seed)
    theta = np.linspace(1.0, 179.0, 357)
    ev = evaluate(problem, theta, lam)
    rows, exists = _ref_rows(problem, theta)
    for k, name in enumerate(ev.names):
        if name.startswith("clearance"):
            m = ev.margins[..., k]
            ok = np.isfinite(m) & (np.abs(m) > 1e-9)
            assert np.array_equal((m >= 0)[ok], rows[_ref_key(name)][ok]), (seed, name)
            assert np.array_equal(np.isnan(m), ~exists[_ref_key(name)]), (seed, name)


# ------------------------------------------------------------------ config and CLI
def test_object_cutting_the_palm_is_a_config_error():
    from grasp2f.config import thesis_example

    d = thesis_example()
    d["hand"]["object_height"] = 0.5  # = radius
    with pytest.raises(ConfigError) as e:
        load_config(d)
    assert any(p.field == "hand.object_height" and "0.5" in p.message for p in e.value.problems)


def test_clearance_switch_in_the_config_and_check():
    from typer.testing import CliRunner

    from grasp2f.cli import app
    from grasp2f.config import thesis_example

    d = thesis_example()
    assert load_config(d).problem.hand.clearance is True
    d["hand"]["clearance"] = False
    spec = load_config(d)
    assert spec.problem.hand.clearance is False
    assert spec.normalized_dict()["hand"]["clearance"] is False
    r = CliRunner().invoke(app, ["check", "configs/whalen1988.toml", "--json"])
    assert r.exit_code == 0
    import json

    assert json.loads(r.stdout)["config"]["hand"]["clearance"] is True


def test_grasp_plot_names_the_failing_row(tmp_path):
    from grasp2f.cli.plots import make_figure
    from grasp2f.config import thesis_example

    d = thesis_example()
    d["hand"]["knuckles"] = "in"
    d["grasp"]["angle_deg"] = 100.0
    fig = make_figure(load_config(d), "grasp")
    title = fig.axes[0].get_title()
    assert "FAILS" in title and "clearance" in title
    from grasp2f.cli.plots import NOT_CLEAR

    warn = [ln for ln in fig.axes[0].get_lines() if ln.get_color() == NOT_CLEAR]
    assert len(warn) == 4  # all four links collide, each highlighted in the not-clear colour


def test_ik_pose_puts_tip_on_contact():
    """The geometry is evaluated on the IK pose: its tip is the contact point (sanity of the inputs)."""
    from grasp2f.model.clearance import link_points
    from grasp2f.model.grasp import contact_points
    from grasp2f.model.kinematics import forward_kinematics

    problem, _ = _random(3)
    th = np.deg2rad(np.linspace(20, 160, 50))
    ik = inverse_kinematics(problem.hand, problem.radius, th)
    pts = link_points(problem.hand, problem.radius, th, ik.joints)
    ok = np.all(ik.reachable, -1)
    assert_allclose(pts[ok][:, :, 2, :], forward_kinematics(problem.hand, ik.joints)[ok], atol=1e-12)
    assert_allclose(pts[ok][:, :, 2, :], contact_points(problem.hand, problem.radius, th)[ok], atol=1e-12)
    assert_allclose(np.linalg.norm(pts[ok][:, 0, 1] - pts[ok][:, 0, 0], axis=-1), problem.hand.finger1[0], rtol=1e-12)
