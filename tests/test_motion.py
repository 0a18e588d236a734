"""Planar motion (issue 12): loads from a trajectory, per-sample verdicts, squeeze window, inertial scale.

Expected values come from the free-body diagram of the object, written out in
each test, from the static commands (tolerance, squeeze_interval) and from an
independent re-evaluation of the grasp (complex-number frame rotation, then
``evaluate`` from scratch) — never from the code under test.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import grasp2f
from grasp2f import Load, load_config, load_tolerance, squeeze_interval
from grasp2f.cli import app
from grasp2f.errors import ConfigError
from grasp2f.motion import Body, body_of, motion
from grasp2f.trajectory import COLUMNS, Trajectory, read_trajectory

ROOT = Path(__file__).resolve().parents[1]
CAN = ROOT / "configs" / "can_si.toml"
MOVE = ROOT / "configs" / "pick_place.csv"
G = 9.80665
runner = CliRunner()


@pytest.fixture(scope="module")
def can():
    return load_config(CAN)


def traj(n=201, T=2.0, **cols):
    t = np.linspace(0.0, T, n)
    return Trajectory.from_arrays(t, **{k: (v(t) if callable(v) else v) for k, v in cols.items()})


def ref_loads(spec, tr, scale=1.0):
    """(α°, F*, M*) from first principles, independently of grasp2f.motion.

    Newton for the object: m a = F_grasp + m g_vec + F_app, I α̈ = M_grasp + M_app.  The load the
    grasp balances is F_ext = −F_grasp = m (g_vec − a) + F_app, M_ext = M_app − I α̈.  Frames are
    rotated with complex numbers: F_o = F_w · exp(−i (hand + ψ)); F_o = F (−sin α, cos α) is
    i F e^{iα}, so α = arg(F_o) − 90°.
    """
    m, g, r = spec.mass_kg, spec.gravity, spec.problem.radius
    inertia = spec.inertia if spec.inertia is not None else 0.5 * m * r * r
    fw = (m * (-scale * tr.ax) + tr.fx) + 1j * (m * (-g - scale * tr.ay) + tr.fy)
    psi = spec.problem.hand.tilt_deg
    fo = fw * np.exp(-1j * np.radians(tr.hand_deg + psi))
    alpha = (np.degrees(np.angle(fo)) - 90.0) % 360.0
    return alpha, np.abs(fo) / (m * g), (tr.mz - scale * inertia * tr.alpha_dd) / (r * m * g)


def holds_from_scratch(spec, tr, theta, lam, scale=1.0):
    a, f, mo = ref_loads(spec, tr, scale)
    return grasp2f.evaluate(spec.problem, theta, lam, a, f, mo).holds


def minimum_jerk(t, T, D):
    """Acceleration of the minimum-jerk move of length D in time T: D/T² (60τ − 180τ² + 120τ³)."""
    tau = np.clip(t / T, 0.0, 1.0)
    return np.where((t >= 0) & (t <= T), D / T ** 2 * (60 * tau - 180 * tau ** 2 + 120 * tau ** 3), 0.0)


# ------------------------------------------------------------------ physics of the load
def test_rest_reproduces_tolerance_at_the_nominal_load(can):
    """At rest with the palm up every sample is the nominal load α = 180°, F* = 1, M* = 0."""
    tr = traj(11)
    res = motion(can, tr)
    s = res.sample_arrays()
    assert_allclose(s.alpha_deg, 180.0, atol=1e-12)
    assert_allclose(s.force, 1.0, rtol=1e-15)
    assert_allclose(s.moment, 0.0, atol=1e-15)
    tol = load_tolerance(can.problem, can.grasp_angle_deg, can.grasp_squeeze, Load(), ("force",))
    assert res.holds == tol.holds_at_nominal is True
    si = squeeze_interval(can.problem, can.grasp_angle_deg, Load())
    assert_allclose(res.squeeze_window, (si.lo, si.hi), rtol=1e-12)
    # no inertial load at all: nothing limits the inertial scale
    assert res.static_holds and res.accel_scale is None and res.speed_factor is None
    assert res.accel_range == (0.0, math.inf)


def test_static_applied_force_reproduces_the_force_band(can):
    """A static pull fy (world +y, palm up) leaves α = 180° while 1 − fy/(m g) > 0, so F* = 1 − fy/(m g):
    the samples that hold are exactly those with F* in tolerance's F* band."""
    w = can.force_scale
    tr = traj(2001, fy=lambda t: w * (-2.0 + 1.6 * t))  # 1 − fy/(m g) runs 3 → −0.2
    s = motion(can, tr).sample_arrays()
    band = load_tolerance(can.problem, can.grasp_angle_deg, can.grasp_squeeze, Load(), ("force",)).force.band
    down = 1.0 - tr.fy / w > 0
    fstar = (1.0 - tr.fy / w)[down]
    assert_allclose(s.force[down], fstar, rtol=1e-12, atol=1e-15)
    assert_allclose(s.alpha_deg[down], 180.0, atol=1e-12)
    assert_allclose(s.alpha_deg[~down], 0.0, atol=1e-12)  # pushed up harder than gravity pulls down
    inside = np.array([band.contains(float(f)) for f in fstar])
    ends = np.array([[iv.lo, iv.hi] for iv in band]).ravel()
    far = np.min(np.abs(fstar[:, None] - ends[None, :]), axis=1) > 1e-9
    assert np.array_equal(s.holds[down][far], inside[far]) and inside.any() and (~inside).any()


def test_turning_the_hand_at_rest_sweeps_alpha_through_the_alpha_band(can):
    """Palm turned counter-clockwise by φ: gravity turns clockwise by φ in the palm frame, α = 180° − φ."""
    tr = traj(3601, hand_deg=lambda t: 179.9 * t)
    s = motion(can, tr).sample_arrays()
    expect = (180.0 - tr.hand_deg) % 360.0
    assert_allclose(s.alpha_deg, expect, atol=1e-9)
    band = load_tolerance(can.problem, can.grasp_angle_deg, can.grasp_squeeze, Load(), ("alpha",)).alpha.band
    inside = np.array([band.contains(float(a)) for a in expect])
    ends = np.array([[iv.lo, iv.hi] for iv in band]).ravel()
    far = np.min(np.abs(expect[:, None] - ends[None, :]), axis=1) > 1e-9
    assert np.array_equal(s.holds[far], inside[far]) and inside.any() and (~inside).any()


def test_hand_turned_90_degrees_at_rest_gives_alpha_90(can):
    """hand_deg = +90°: x_p points up, so y_p (out of the palm) points to −x_w; gravity (−y_w) then lies
    along −x_p = −x_o (ψ = 0) and F(−sin α, cos α) = F(−1, 0) is α = 90°.  hand_deg = −90° gives 270°."""
    for hand, alpha in ((90.0, 90.0), (-90.0, 270.0), (180.0, 0.0)):
        s = motion(can, traj(3, hand_deg=hand)).sample_arrays()
        assert_allclose((s.alpha_deg - alpha + 180) % 360 - 180, 0.0, atol=1e-12)
        assert_allclose(s.force, 1.0, rtol=1e-15)


@pytest.mark.parametrize("a", [-5.0, 2.0, G, 20.0])
def test_horizontal_acceleration_tilts_the_load_against_it(can, a):
    """Free body: m a = F_grasp + m g_vec, so the grasp balances F_ext = m(g_vec − a) = m(−a, −g).
    For a > 0 (toward +x_w) the load leans toward −x_w: −F sin α = −m a → sin α > 0, cos α = −g/|…| < 0,
    so α = 180° − arctan(a/g) (the d'Alembert force points against the acceleration), F* = √(1 + (a/g)²)."""
    s = motion(can, traj(5, ax=a)).sample_arrays()
    assert_allclose(s.alpha_deg, 180.0 - math.degrees(math.atan(a / G)), rtol=1e-13)
    assert_allclose(s.force, math.sqrt(1 + (a / G) ** 2), rtol=1e-13)
    assert_allclose(s.moment, 0.0, atol=1e-15)


def test_vertical_acceleration_and_free_fall(can):
    """Accelerating up by a: the grasp carries m(g + a), F* = 1 + a/g, α = 180°.  In free fall
    (a = −g) the grasp carries nothing: F* = 0."""
    s = motion(can, traj(3, ay=3.0)).sample_arrays()
    assert_allclose(s.force, 1 + 3.0 / G, rtol=1e-14)
    assert_allclose(s.alpha_deg, 180.0, atol=1e-12)
    s = motion(can, traj(3, ay=-G)).sample_arrays()
    assert_allclose(s.force, 0.0, atol=1e-15)


def test_palm_tilt_psi_adds_to_the_hand_angle(can):
    """World → palm by −hand_deg, palm → object by −ψ: at rest α = 180° − (hand_deg + ψ)."""
    doc = tomllib_load(CAN)
    doc["hand"]["tilt_deg"] = 10.0
    spec = load_config(doc)
    s = motion(spec, traj(3, hand_deg=20.0)).sample_arrays()
    assert_allclose(s.alpha_deg, 150.0, rtol=1e-13)


def test_moments_from_angular_acceleration_and_applied_moment(can):
    """I α̈ = M_grasp + M_app, so the grasp balances M_ext = M_app − I α̈; M* = M_ext/(r m g) with
    I = ½ m r² (solid cylinder): M* = −r α̈/(2 g), or the given [object] inertia."""
    r, m = can.problem.radius, can.mass_kg
    s = motion(can, traj(3, alpha_dd=4.0)).sample_arrays()
    assert_allclose(s.moment, -r * 4.0 / (2 * G), rtol=1e-13)
    s = motion(can, traj(3, mz=0.01)).sample_arrays()
    assert_allclose(s.moment, 0.01 / (r * m * G), rtol=1e-13)
    doc = tomllib_load(CAN)
    doc["object"]["inertia"] = 1e-3
    spec = load_config(doc)
    s = motion(spec, traj(3, alpha_dd=4.0, mz=0.01)).sample_arrays()
    assert_allclose(s.moment, (0.01 - 1e-3 * 4.0) / (r * m * G), rtol=1e-13)


def test_loads_agree_with_the_independent_model_on_a_mixed_trajectory(can):
    rng = np.random.default_rng(3)
    n = 500
    tr = Trajectory.from_arrays(np.arange(n) * 0.01, ax=rng.normal(0, 5, n), ay=rng.normal(0, 5, n),
                                hand_deg=rng.uniform(-180, 180, n), alpha_dd=rng.normal(0, 20, n),
                                fx=rng.normal(0, 2, n), fy=rng.normal(0, 2, n), mz=rng.normal(0, 0.05, n))
    res = motion(can, tr)
    s = res.sample_arrays()
    a, f, mo = ref_loads(can, tr)
    assert_allclose((s.alpha_deg - a + 180) % 360 - 180, 0.0, atol=1e-9)
    assert_allclose(s.force, f, rtol=1e-12)
    assert_allclose(s.moment, mo, rtol=1e-12, atol=1e-15)
    assert np.all((s.alpha_deg >= 0) & (s.alpha_deg < 360))
    # per-sample verdicts: evaluate from scratch on the independent loads
    ev = grasp2f.evaluate(can.problem, can.grasp_angle_deg, can.grasp_squeeze, a, f, mo)
    assert np.array_equal(s.holds, ev.holds) and (~s.holds).any() and s.holds.any()
    assert s.names == ev.names
    assert_allclose(s.margins, ev.margins, rtol=1e-12, atol=1e-15)
    # per-sample squeeze: squeeze_range at the same loads
    lo, hi = grasp2f.squeeze_range(can.problem, can.grasp_angle_deg, a, f, mo)
    assert np.array_equal(np.isnan(s.squeeze_lo), np.isnan(lo))
    ok = ~np.isnan(lo)
    assert_allclose(s.squeeze_lo[ok], lo[ok], rtol=1e-9, atol=1e-12)
    assert_allclose(s.squeeze_hi[ok], hi[ok], rtol=1e-9, atol=1e-12)
    # first failure, counted and named from scratch
    j = int(np.argmax(~ev.holds))
    assert res.first_failure[0] == tr.t[j] and res.failures == int((~ev.holds).sum())
    viol = {nm for nm, mg in zip(ev.names, ev.margins[j]) if not mg >= 0}
    assert set(res.first_failure[1]) == viol


@pytest.mark.parametrize("theta", [160.0, 30.0])
def test_a_grasp_the_fingers_cannot_take_fails_everywhere(can, theta):
    """θ = 160°, 30°: a distal link would pass through the can (clearance).  Clearance depends on θ alone, so
    every sample fails with it, no squeeze holds, and the static part fails too — as evaluate and
    squeeze_range say for the same loads with the full problem."""
    tr = read_trajectory(MOVE)
    res = motion(can, tr, theta, can.grasp_squeeze)
    a, f, mo = ref_loads(can, tr)
    ev = grasp2f.evaluate(can.problem, theta, can.grasp_squeeze, a, f, mo)
    s = res.sample_arrays()
    assert s.names == ev.names
    assert_allclose(s.margins, ev.margins, rtol=1e-12, atol=1e-15)
    assert not ev.holds.any() and not s.holds.any()
    assert "clearance finger 1 distal link" in res.first_failure[1]
    lo, _ = grasp2f.squeeze_range(can.problem, theta, a, f, mo)
    assert np.isnan(lo).all() and np.isnan(s.squeeze_lo).all() and res.squeeze_window is None
    assert not res.static_holds and res.accel_scale == 0.0 and res.accel_range is None
    assert res.static_failure[1][0].startswith(("clearance", "unisense", "friction"))


def test_squeeze_window_is_the_intersection_of_the_sample_intervals(can):
    tr = read_trajectory(MOVE)
    res = motion(can, tr)
    a, f, mo = ref_loads(can, tr)
    lo, hi = grasp2f.squeeze_range(can.problem, can.grasp_angle_deg, a, f, mo)
    assert not np.isnan(lo).any()
    assert_allclose(res.squeeze_window, (lo.max(), hi.min()), rtol=1e-12)
    assert res.window_t == (tr.t[np.argmax(lo)], tr.t[np.argmin(hi)])
    # just inside the window every sample holds, just outside some fails
    w0, w1 = res.squeeze_window
    for lam, expect in ((w0 * (1 + 1e-7), True), (w1 * (1 - 1e-7), True), (w0 * (1 - 1e-6), False),
                        (w1 * (1 + 1e-6), False)):
        assert bool(holds_from_scratch(can, tr, can.grasp_angle_deg, lam).all()) is expect


def test_no_window_when_some_sample_has_no_squeeze(can):
    # a slow swing of the palm by ±120° at rest: near α = 60° no squeeze holds at all
    res = motion(can, traj(601, hand_deg=lambda t: 120 * np.sin(np.pi * t)))
    s = res.sample_arrays()
    none = np.isnan(s.squeeze_lo)
    assert none.any() and res.squeeze_window is None and res.window_t == (s.t[np.argmax(none)],) * 2


def test_no_window_when_the_sample_intervals_conflict(can):
    """Two static loads, made with an applied force (F_ext = m g_vec + F_app = F* m g (−sin α, cos α)):
    each has a squeeze interval, but they do not overlap."""
    w = can.force_scale
    loads = [(100.0, 0.15), (120.0, 2.8)]
    fx = [-f * w * math.sin(math.radians(a)) for a, f in loads]
    fy = [f * w * math.cos(math.radians(a)) + w for a, f in loads]
    res = motion(can, Trajectory.from_arrays([0.0, 1.0], fx=fx, fy=fy))
    (lo_a, _hi_a), (lo_b, hi_b) = (grasp2f.squeeze_range(can.problem, can.grasp_angle_deg, a, f) for a, f in loads)
    assert hi_b < lo_a  # disjoint, from squeeze_range itself
    s = res.sample_arrays()
    assert_allclose(s.squeeze_lo, [lo_a, lo_b], rtol=1e-9)
    assert res.squeeze_window is None and res.window_t == (0.0, 1.0)


# ------------------------------------------------------------------ inertial scale
def bisect_scale(spec, tr, theta, lam, hi=1e3, rel=1e-13):
    """Largest s with every sample holding for all of [0, s], by bisection on from-scratch verdicts."""
    assert holds_from_scratch(spec, tr, theta, lam, 0.0).all()
    assert not holds_from_scratch(spec, tr, theta, lam, hi).all()
    lo = 0.0
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds_from_scratch(spec, tr, theta, lam, mid).all() else (lo, mid)
    return lo, hi


@pytest.mark.parametrize("theta, squeeze_N", [(120.0, 3.0), (110.0, 6.0), (130.0, 8.0)])
def test_accel_scale_agrees_with_an_independent_bisection(can, theta, squeeze_N):
    tr = read_trajectory(MOVE)
    lam = squeeze_N / can.force_scale
    res = motion(can, tr, theta, lam)
    lo, hi = bisect_scale(can, tr, theta, lam)
    assert lo - 1e-9 * hi <= res.accel_scale <= hi + 1e-9 * hi
    assert res.speed_factor == pytest.approx(math.sqrt(res.accel_scale), rel=1e-15)
    assert res.holds is (res.accel_scale >= 1.0)
    # the limiting sample and constraint: just past s*, that constraint fails at that sample
    t_lim, name = res.accel_limit
    j = int(np.flatnonzero(tr.t == t_lim)[0])
    a, f, mo = ref_loads(can, tr, res.accel_scale * (1 + 1e-6))
    ev = grasp2f.evaluate(can.problem, theta, lam, a[j], f[j], mo[j])
    assert ev.margins[list(ev.names).index(name)] < 0


def test_running_the_path_faster_scales_accelerations_by_k_squared(can):
    """The same minimum-jerk path run in T/k instead of T: accelerations × k².  Just below k = √s* the
    grasp holds, just above it fails."""
    T, D = 1.0, 0.5
    lam = 3.0 / can.force_scale

    def move(k, n=4001):
        t = np.linspace(0.0, T / k, n)
        return Trajectory.from_arrays(t, ax=minimum_jerk(t, T / k, D))

    k_star = motion(can, move(1.0), can.grasp_angle_deg, lam).speed_factor
    assert 10.0 > k_star > 1.0  # a real speed-up limit on this move
    # sample times scale with 1/k, so the samples are the same points of the path
    assert holds_from_scratch(can, move(k_star * (1 - 1e-6)), can.grasp_angle_deg, lam).all()
    assert not holds_from_scratch(can, move(k_star * (1 + 1e-6)), can.grasp_angle_deg, lam).all()


def test_accel_scale_is_zero_when_the_static_part_fails(can):
    # hand turned to 90°: gravity along the chord; at this squeeze the static load alone fails
    tr = traj(11, hand_deg=90.0, ax=1.0)
    res = motion(can, tr)
    assert not holds_from_scratch(can, tr, can.grasp_angle_deg, can.grasp_squeeze, 0.0).all()
    assert res.accel_scale == 0.0 and res.speed_factor == 0.0 and not res.static_holds
    assert res.static_failure is not None and res.static_failure[1]
    assert res.accel_limit is None


def test_accel_range_when_the_motion_itself_is_needed(can):
    """Statically failing, held by the motion: accelerating up by a = g adds F* = s to a static load that
    pushes up with 0.5 m g (fy = 1.5 m g): the load is 0.5 − s at α = 0° for s < 0.5 and s − 0.5 at
    α = 180° beyond.  With F*up and F*down the largest magnitudes tolerated straight up and straight down
    (tolerance's F* bands, both starting at 0), the grasp holds for s in [0.5 − F*up, 0.5 + F*down]:
    an interval that excludes s = 0."""
    w = can.force_scale
    tr = traj(3, fy=1.5 * w, ay=G)
    res = motion(can, tr)
    assert not res.static_holds and res.accel_scale == 0.0 and res.speed_factor == 0.0

    def top(angle):
        band = load_tolerance(can.problem, can.grasp_angle_deg, can.grasp_squeeze, Load(angle), ("force",)).force.band
        assert band.intervals[0].lo == 0.0
        return band.intervals[0].hi

    up, down = top(0.0), top(180.0)
    assert up < 0.5
    assert_allclose(res.accel_range, (0.5 - up, 0.5 + down), rtol=1e-9)


def test_blocks_do_not_change_the_answer(can):
    tr = read_trajectory(MOVE)
    lam = 8.0 / can.force_scale
    a = motion(can, tr, 130.0, lam, block=7)
    b = motion(can, tr, 130.0, lam, block=10 ** 6)
    for f in ("holds", "failures", "first_failure", "failing", "squeeze_window", "window_t", "accel_scale",
              "accel_limit", "accel_range", "worst", "load_range"):
        assert getattr(a, f) == getattr(b, f), f
    assert not a.holds and len(a.failing) >= 1
    # runs of failing samples, from scratch
    bad = ~holds_from_scratch(can, tr, 130.0, lam)
    edges = np.diff(np.concatenate([[0], bad.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    assert [(r[0], r[1]) for r in a.failing] == [(tr.t[s], tr.t[e]) for s, e in zip(starts, ends)]


def test_worst_margins_and_load_ranges(can):
    tr = read_trajectory(MOVE)
    res = motion(can, tr)
    a, f, mo = ref_loads(can, tr)
    ev = grasp2f.evaluate(can.problem, can.grasp_angle_deg, can.grasp_squeeze, a, f, mo)
    for k, (name, m, _t) in enumerate(res.worst):
        assert name == ev.names[k]
        assert m == pytest.approx(ev.margins[:, k].min(), rel=1e-9, abs=1e-12)
    (fmin, _), (fmax, tmax) = res.load_range["force"]
    assert fmin == pytest.approx(f.min(), rel=1e-12) and fmax == pytest.approx(f.max(), rel=1e-12)
    assert tmax == tr.t[np.argmax(f)]


# ------------------------------------------------------------------ config and API errors
def test_motion_needs_si_with_mass():
    with pytest.raises(ConfigError) as e:
        body_of(load_config(ROOT / "configs" / "whalen1988.toml"))
    assert e.value.problems[0].field == "load.mass"
    doc = tomllib_load(CAN)
    del doc["load"]["mass"]
    doc["load"]["force"] = 4.9
    with pytest.raises(ConfigError) as e:
        body_of(load_config(doc))
    assert e.value.problems[0].field == "load.mass"


def test_body_and_argument_checks(can):
    with pytest.raises(grasp2f.ModelError):
        Body(0.0, G, 0.03)
    with pytest.raises(grasp2f.ModelError):
        motion(can, traj(3), 180.0, 1.0)
    with pytest.raises(grasp2f.ModelError):
        motion(can, traj(3), 120.0, -1.0)
    with pytest.raises(grasp2f.ModelError):
        motion(can.problem, traj(3), 120.0, 1.0)  # a bare problem needs a body
    b = Body(0.5, G, 0.033)
    assert b.moment_of_inertia == pytest.approx(0.5 * 0.5 * 0.033 ** 2) and b.weight == 0.5 * G
    with pytest.raises(ConfigError, match=r"t: must increase \(got 0.0 after 0.0 at sample 1\)"):
        Trajectory.from_arrays([0.0, 0.0])
    with pytest.raises(ConfigError, match=r"ax: must be finite \(got nan at sample 1\)"):
        Trajectory.from_arrays([0.0, 1.0], ax=[1.0, np.nan])


def test_shipped_example_is_the_closed_form_it_says(can):
    """configs/pick_place.csv: lift 150 mm in 0.5 s, move 500 mm in 1 s with a 20° palm tilt, lower."""
    tr = read_trajectory(MOVE)
    t = tr.t
    assert_allclose(tr.ay, minimum_jerk(t, 0.5, 0.15) - minimum_jerk(t - 1.5, 0.5, 0.15), rtol=1e-5, atol=1e-6)
    assert_allclose(tr.ax, minimum_jerk(t - 0.5, 1.0, 0.5), rtol=1e-5, atol=1e-6)
    assert_allclose(tr.alpha_dd, minimum_jerk(t - 0.5, 1.0, math.radians(20)), rtol=1e-5, atol=1e-6)
    # alpha_dd is the second derivative of hand_deg (the can turns with the hand): integrate it twice
    dt = np.diff(t)
    omega = np.concatenate([[0.0], np.cumsum(0.5 * (tr.alpha_dd[1:] + tr.alpha_dd[:-1]) * dt)])
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (omega[1:] + omega[:-1]) * dt)])
    assert_allclose(angle, np.radians(tr.hand_deg), atol=2e-5)
    assert tr.hand_deg[-1] == 20.0


# ------------------------------------------------------------------ command line
def run(*args, input=None):
    return runner.invoke(app, [str(a) for a in args], input=input)


def test_cli_table_json_and_jsonl_agree(can):
    r = run("motion", CAN, MOVE)
    assert r.exit_code == 0, r.stderr
    text = " ".join(r.stdout.split())
    assert "HOLDS at every sample" in text and "could run 1.328× faster" in text
    assert "before friction contact 2 slips at t = 1.894 s" in text
    r = run("motion", CAN, MOVE, "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    res = motion(can, read_trajectory(MOVE))
    assert doc["schema"] == "grasp2f.motion/1" and doc["samples"] == 1001 and doc["holds"] is True
    assert doc["accel_scale"] == pytest.approx(res.accel_scale, rel=1e-15)
    assert doc["speed_factor"] == pytest.approx(math.sqrt(res.accel_scale), rel=1e-15)
    assert doc["accel_limit"]["constraint"] == res.accel_limit[1]
    assert_allclose(doc["squeeze_window"], np.array(res.squeeze_window) * can.force_scale, rtol=1e-15)
    assert doc["grasp"]["squeeze_N"] == pytest.approx(3.0) and doc["squeeze_unit"] == "N"
    assert doc["first_failure"] is None and doc["failing"] == []
    r = run("motion", CAN, MOVE, "--jsonl")
    assert r.exit_code == 0, r.stderr
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert len(lines) == 1001
    assert set(lines[0]) == {"t", "alpha_deg", "force", "moment", "holds", "violated", "squeeze"}
    lo = max(x["squeeze"][0] for x in lines)
    hi = min(x["squeeze"][1] for x in lines)
    assert [lo, hi] == pytest.approx(doc["squeeze_window"], rel=1e-15)
    s = res.sample_arrays()
    assert [x["alpha_deg"] for x in lines] == s.alpha_deg.tolist()
    assert [x["force"] for x in lines] == s.force.tolist()


def test_cli_check_exit_codes_and_overrides(can):
    assert run("motion", CAN, MOVE, "--check").exit_code == 0
    r = run("motion", CAN, MOVE, "--check", "--squeeze", "12", "--angle", "130", "--json")
    assert r.exit_code == 3, r.stderr
    doc = json.loads(r.stdout)
    assert doc["holds"] is False and doc["first_failure"]["violated"]
    assert doc["grasp"]["angle_deg"] == 130.0
    r = run("motion", CAN, MOVE, "--check", "--squeeze", "12", "--angle", "130", "--jsonl")
    assert r.exit_code == 3
    bad = [json.loads(x) for x in r.stdout.splitlines() if '"holds":false' in x]
    assert bad and all(x["violated"] for x in bad)


def test_cli_reads_the_trajectory_from_stdin():
    r = run("motion", CAN, "-", "--json", input=MOVE.read_text())
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["trajectory"]["source"] == "<stdin>" and doc["samples"] == 1001


def test_cli_jsonl_free_fall_has_no_load_direction(tmp_path):
    p = tmp_path / "fall.csv"
    p.write_text(f"t,ay\n0,0\n0.1,{-G!r}\n")
    r = run("motion", CAN, p, "--jsonl")
    assert r.exit_code == 0, r.stderr
    rest, fall = (json.loads(x) for x in r.stdout.splitlines())
    assert rest["alpha_deg"] == 180.0 and fall["alpha_deg"] is None and fall["force"] == 0.0


def test_cli_bad_configs_exit_2():
    r = run("motion", ROOT / "configs" / "whalen1988.toml", MOVE)
    assert r.exit_code == 2 and r.stdout == ""
    assert re.match(r"^error: .*whalen1988\.toml: load\.mass: required by a trajectory \(`motion`", r.stderr)
    r = run("motion", "-", "-", input="")
    assert r.exit_code == 2 and r.stdout == "" and r.stderr.startswith("error: TRAJECTORY: cannot be -")
    r = run("motion", CAN, "/nonexistent/move.csv")
    assert r.exit_code == 2 and r.stdout == "" and r.stderr.startswith("error: /nonexistent/move.csv: no such file")


def test_cli_plot(tmp_path):
    out = tmp_path / "m.png"
    short = tmp_path / "short.csv"
    short.write_text("".join(MOVE.read_text().splitlines(keepends=True)[:60]))
    r = run("motion", CAN, short, "--plot", out, "--json")
    assert r.exit_code == 0, r.stderr
    assert out.stat().st_size > 10000 and out.read_bytes()[:4] == b"\x89PNG"
    r = run("plot", CAN, "motion", "-o", tmp_path / "x.png")
    assert r.exit_code == 2 and "grasp2f motion CONFIG TRAJECTORY --plot" in r.stderr


def test_motion_figure_lines_are_the_samples(can):
    pytest.importorskip("matplotlib")
    from grasp2f.cli.plots_motion import make_motion_figure

    res = motion(can, read_trajectory(MOVE))
    fig = make_motion_figure(can, res)
    ax_alpha, ax_force, ax_moment, ax_sq = fig.axes[:4]
    s = res.sample_arrays()
    assert_allclose(ax_alpha.lines[0].get_ydata(), s.alpha_deg)
    assert_allclose(ax_force.lines[0].get_ydata(), s.force)
    assert_allclose(ax_moment.lines[0].get_ydata(), s.moment)
    chosen = next(ln for ln in ax_sq.lines if ln.get_label() == "chosen squeeze")
    assert_allclose(chosen.get_ydata(), 3.0)


# ------------------------------------------------------------------ trajectory CSV errors
def cli_error(tmp_path, text, *extra):
    p = tmp_path / "m.csv"
    p.write_bytes(text.encode("utf-8", "surrogateescape") if isinstance(text, str) else text)
    r = run("motion", CAN, p, *extra)
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    m = re.match(rf"^error: {re.escape(str(p))}:(\d+): ([^:]+): (.+)$", lines[0])
    assert m, lines[0]
    return int(m.group(1)), m.group(2), m.group(3)


@pytest.mark.parametrize("text, line, column, words", [
    ("", 1, "t", "empty file"),
    ("# only a comment\n\n", 2, "t", "empty file"),
    ("t,ax\n", 2, "t", "no samples"),
    ("t,axx\n0,1\n", 1, "axx", "did you mean 'ax'"),
    ("t;ax\n0;1\n", 1, "t;ax", "separated by commas"),
    ("ax,ay\n0,1\n", 1, "t", "required column missing"),
    ("t,ax,ax\n0,1,2\n", 1, "ax", "duplicate column"),
    ("t,,ax\n0,1,2\n", 1, "column 2", "empty column name"),
    ("t,ax\n0,1\n1,abc\n", 3, "ax", "not a number"),
    ("t,ax\n0,1\n1,nan\n", 3, "ax", "finite"),
    ("t,ax\n0,1\n1,-inf\n", 3, "ax", "finite"),
    ("t,ax\n0,1\n1,\n", 3, "ax", "missing value"),
    ("t,ax\n0,1\n1\n", 3, "ax", "missing value"),
    ("t,ax\n0,1\n1,2,3\n", 3, "column 3", "extra field"),
    ("t,ax\n0,1\n0,2\n", 3, "t", "must increase: got 0.0 after 0.0 on line 2"),
    ("t,ax\n0,1\n# note\n\n2,1\n1,2\n", 6, "t", "must increase: got 1.0 after 2.0 on line 5"),
    ("t,ax\n0,1\n1,1_0\n", 3, "ax", "not a number"),
    ("t,ax,mz\n0,1,0\n1,2,1e308\n", 3, "mz", "overflow"),
    ("t,ax,fx\n0,1,0\n1,-1.7e308,1.7e308\n", 3, "ax", "overflow"),
    (b"t,ax\n0,1\n1,\xff\n", 3, "ax", "UTF-8"),
    ("t,ax\n0,1\n".encode("utf-16"), 1, "column 1", "UTF-16 byte-order mark"),
])
def test_bad_csv_names_the_line_and_column(tmp_path, text, line, column, words):
    got = cli_error(tmp_path, text)
    assert got[:2] == (line, column), got
    assert words in got[2]


def test_csv_comments_blank_lines_bom_crlf_quotes_and_spaces_are_accepted(tmp_path):
    p = tmp_path / "ok.csv"
    p.write_bytes(b'\xef\xbb\xbf# comment\r\n"t", ax ,hand_deg\r\n\r\n0, 0 ,0\r\n0.5,1e-1,+2\r\n'
                  b'  # more\r\n1,.5,3.\r\n')
    tr = read_trajectory(p)
    assert tr.columns == ("t", "ax", "hand_deg")
    assert tr.t.tolist() == [0.0, 0.5, 1.0] and tr.ax.tolist() == [0.0, 0.1, 0.5]
    assert tr.hand_deg.tolist() == [0.0, 2.0, 3.0] and tr.ay.tolist() == [0.0] * 3
    assert tr.lines.tolist() == [4, 5, 7]


@st.composite
def broken_csvs(draw):
    """A valid CSV with one mutation; returns (bytes, line, column) of the first problem."""
    cols = ["t"] + draw(st.lists(st.sampled_from(COLUMNS[1:]), unique=True, max_size=7))
    n = draw(st.integers(1, 40))
    rows = [[f"{0.01 * k:.2f}"] + [repr(draw(st.floats(-1e3, 1e3))) for _ in cols[1:]] for k in range(n)]
    j = draw(st.integers(0, n - 1))
    line = 2 + j
    kind = draw(st.sampled_from(["text", "nonfinite", "empty", "drop", "extra", "order", "header"]))
    if kind == "header":
        bad = draw(st.text(alphabet="abcxyz_", min_size=1, max_size=6).filter(lambda s: s not in COLUMNS))
        k = draw(st.integers(0, len(cols) - 1))
        hdr = list(cols)
        hdr[k] = bad
        return (",".join(hdr) + "\n" + "".join(",".join(r) + "\n" for r in rows)).encode(), 1, bad
    k = draw(st.integers(0, len(cols) - 1))
    col = cols[k]
    if kind == "text":
        rows[j][k] = draw(st.sampled_from(["abc", "1.2.3", "--1", "1e", "0x10", "one", "1 2", "$"]))
    elif kind == "nonfinite":
        rows[j][k] = draw(st.sampled_from(["nan", "inf", "-inf", "NaN", "Infinity"]))
    elif kind == "empty":
        if len(cols) == 1:
            return None  # the line would be blank, and blank lines are skipped
        rows[j][k] = draw(st.sampled_from(["", "  "]))
    elif kind == "drop":
        if len(cols) == 1:
            return None
        del rows[j][-1]
        col = cols[-1]
    elif kind == "extra":
        rows[j].append("1.0")
        col = f"column {len(cols) + 1}"
    elif kind == "order":
        if j == 0:
            return None
        rows[j][0] = rows[j - 1][0] if draw(st.booleans()) else f"{0.01 * (j - 1) - 0.5:.2f}"
        col = "t"
    return (",".join(cols) + "\n" + "".join(",".join(r) + "\n" for r in rows)).encode(), line, col


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=broken_csvs(), block=st.sampled_from([1, 3, 65536]), js=st.booleans())
def test_fuzzed_bad_csvs_exit_2_with_line_and_column(tmp_path, case, block, js):
    if case is None:
        return
    text, line, column = case
    extra = ["--block", str(block)] + (["--jsonl"] if js else [])
    got = cli_error(tmp_path, text, *extra)
    assert got[:2] == (line, column), (got, text)


def tomllib_load(path):
    import tomllib

    return tomllib.loads(Path(path).read_text())
