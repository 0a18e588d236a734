"""Link widths and fingertip discs: every clearance row of a capsule hand, checked independently.

* widths 0 and point tips give today's rows and margins (the segment rules, written out here again);
* for random hands (two- and three-link fingers, both knuckles, circle and ellipse, tilt, offset, random
  widths and tip radii) the margin of every link but the distal one against the object has the sign of a
  brute-force test (dense samples of the segment inside the object? else the distance, by dense sampling of
  the segment and of the boundary refined by golden sections, less w/2) and, where they are apart, its
  value to 1e-9 relative;
* link–link, disc–link and disc–disc margins against brute-force distances (the crossing of two segments
  by their intersection parameters, distances by golden sections along the segments);
* every θ-end ``feasible`` reports flips ``evaluate`` just inside / outside (±1e-7°);
* scaling every length (hand, object, widths, radii) by k scales every length margin by k and leaves the
  θ-sets;
* the command line: the new rows by name, a bad ``hand.link_width`` exits 2 naming the field.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp2f import Hand, Load, evaluate, feasible_angles, inverse_kinematics
from grasp2f.cli import app
from grasp2f.model.clearance import chain_points, clearance_margins, clearance_rows
from grasp2f.model.ops import MATH_OPS
from grasp2f.problem import GraspProblem
from tests.test_three_link import _scan_and_flip

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs" / "three_link_si.toml"
runner = CliRunner()
GOLD = (math.sqrt(5.0) - 1.0) / 2.0


def _random_problem(rng, *, ellipse: bool, links, width=True, tips=True) -> GraspProblem:
    """A normalised problem (r ≈ 1) with random fingers, knuckles, tilt, offset, posture, widths and tips."""
    fingers = []
    for n in links:
        if n == 3:
            fingers.append((rng.uniform(1.2, 1.8), rng.uniform(0.8, 1.4), rng.uniform(0.4, 0.8)))
        else:
            fingers.append((rng.uniform(1.2, 1.8), rng.uniform(1.2, 2.0)))
    hand = Hand(rng.uniform(0.6, 1.6), rng.uniform(1.9, 2.5), fingers[0], fingers[1],
                tilt_deg=rng.uniform(-10.0, 10.0), knuckles=str(rng.choice(["out", "in"])),
                object_offset=rng.uniform(-0.2, 0.2),
                tip_radius=(rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.2)) if tips else 0.0,
                posture_deg=(rng.uniform(-30.0, 50.0), rng.uniform(-30.0, 50.0)),
                link_width=(rng.uniform(0.0, 0.4), rng.uniform(0.0, 0.4)) if width else 0.0)
    mu = (rng.uniform(0.4, 1.0), rng.uniform(0.4, 1.0))
    tq = tuple(rng.uniform(1.0, 4.0) for _ in hand.joints)
    if ellipse:
        return GraspProblem.ellipse((rng.uniform(0.7, 1.4), rng.uniform(0.7, 1.4)), mu, None, tq, hand)
    return GraspProblem(1.0, mu, None, tq, hand)


def _axes(p: GraspProblem):
    return p.semi_axes if p.semi_axes is not None else (p.radius, p.radius)


def _local(p: GraspProblem, pts):
    """Points (..., 2) of the palm frame in the object's own frame (centre (e, h), turned by −ψ)."""
    h = p.hand
    psi = math.radians(h.tilt_deg)
    d = np.asarray(pts, float) - np.array([h.object_offset, h.object_height])
    c, s = math.cos(psi), math.sin(psi)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], -1)


def _golden(f, lo, hi, iters=90):
    """The least value of f on [lo, hi] (arrays of brackets), f unimodal there: golden sections."""
    a, b = np.array(lo, float), np.array(hi, float)
    x1, x2 = b - GOLD * (b - a), a + GOLD * (b - a)
    f1, f2 = f(x1), f(x2)
    for _ in range(iters):
        left = f1 < f2
        b = np.where(left, x2, b)
        a = np.where(left, a, x1)
        x2n = np.where(left, x1, a + GOLD * (b - a))
        x1n = np.where(left, b - GOLD * (b - a), x2)
        f2n = np.where(left, f1, np.nan)
        f1n = np.where(left, np.nan, f2)
        x1, x2 = x1n, x2n
        f1 = np.where(np.isnan(f1n), f(x1), f1n)
        f2 = np.where(np.isnan(f2n), f(x2), f2n)
    return np.minimum(np.minimum(f1, f2), np.minimum(f(a), f(b)))


def _ellipse_distance(axes, q):
    """Distance of local points q (n, 2) from the boundaries of ellipses of semi-axes ``axes`` (n, 2): 1000
    samples each, then golden sections about the nearest."""
    ax, ay = axes[:, :1], axes[:, 1:]
    phi = np.linspace(0.0, 2 * math.pi, 1001)[:-1]
    d2 = (q[:, :1] - ax * np.cos(phi)) ** 2 + (q[:, 1:] - ay * np.sin(phi)) ** 2
    k = np.argmin(d2, axis=1)
    step = phi[1] - phi[0]

    def f(t):
        return np.hypot(q[:, 0] - axes[:, 0] * np.cos(t), q[:, 1] - axes[:, 1] * np.sin(t))
    return _golden(f, phi[k] - step, phi[k] + step, iters=60)


def _brute_object_margins(parts):
    """Brute force for capsules against the object: (sign, value or nan) per (problem, a, b, w) of ``parts``.

    A segment ab (palm frame) enters the closed object when one of 4001 samples of it is inside (sign −1);
    else its distance: convex along the segment, so golden sections in its parameter (each point's distance
    by :func:`_ellipse_distance`), minus w/2.
    """
    axes = np.array([_axes(p) for p, *_ in parts], float)
    la = np.array([_local(p, a) for p, a, _, _ in parts])
    lb = np.array([_local(p, b) for p, _, b, _ in parts])
    w = np.array([x for *_, x in parts])
    s = np.linspace(0.0, 1.0, 4001)
    samples = la[:, None, :] + s[None, :, None] * (lb - la)[:, None, :]
    inside = (((samples[..., 0] / axes[:, :1]) ** 2 + (samples[..., 1] / axes[:, 1:]) ** 2) <= 1.0).any(axis=1)

    def f(t):
        return _ellipse_distance(axes, la + np.asarray(t)[:, None] * (lb - la))
    d = _golden(f, np.zeros(len(parts)), np.ones(len(parts)), iters=60)
    return [(-1.0, math.nan) if hit else ((1.0 if dk > 0.5 * wk else -1.0), dk - 0.5 * wk)
            for hit, dk, wk in zip(inside, d, w)]


def _segment_points(a, b, p):
    """dist(p_n, a_n b_n) per row of the (n, 2) arrays, by golden sections along each segment (the distance is
    convex in the parameter)."""
    a, b, p = (np.atleast_2d(np.asarray(v, float)) for v in (a, b, p))
    return _golden(lambda t: np.hypot(*(a + np.asarray(t)[:, None] * (b - a) - p).T), np.zeros(len(a)),
                   np.ones(len(a)), iters=60)


def _crossing(a, b, c, d) -> bool:
    """Segments ab and cd meet at a point interior to both: the intersection parameters, from the 2×2 system."""
    m = np.array([[b[0] - a[0], c[0] - d[0]], [b[1] - a[1], c[1] - d[1]]])
    if abs(np.linalg.det(m)) < 1e-14:
        return False
    s, t = np.linalg.solve(m, np.asarray(c, float) - np.asarray(a, float))
    return 0.0 < s < 1.0 and 0.0 < t < 1.0


def _segments_distances(a, b, c, d):
    """The distances of pairs of segments a_n b_n, c_n d_n that do not cross: golden sections along ab of the
    distance to cd (:func:`_segment_points`)."""
    a, b, c, d = (np.asarray(v, float) for v in (a, b, c, d))
    return _golden(lambda t: _segment_points(c, d, a + np.asarray(t)[:, None] * (b - a)), np.zeros(len(a)),
                   np.ones(len(a)), iters=60)


def _poses(p: GraspProblem, rng, n):
    """(θ, chains, margins by row) at n random reachable grasp angles."""
    out = []
    for t in np.radians(rng.uniform(5.0, 175.0, 4 * n)):
        ik = inverse_kinematics(p.hand, p.shape, t)
        if not np.all(ik.reachable):
            continue
        chains = chain_points(p.hand, p.shape, t, ik.joints)
        m = clearance_margins(p.hand, p.shape, t, ik.joints)
        out.append((t, chains, dict(zip(clearance_rows(p.hand), m))))
        if len(out) == n:
            break
    return out


_LINK = {2: ("proximal", "distal"), 3: ("proximal", "middle", "distal")}


# --- widths 0 -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
@pytest.mark.parametrize("links", [(2, 2), (3, 3), (2, 3)], ids=["2-2", "3-3", "2-3"])
def test_widths_zero_give_the_segment_rules(ellipse, links):
    """No width and point tips: today's rows, and today's margins (written out here from docs/model.md)."""
    rng = np.random.default_rng(11 + ellipse + 3 * links[0] + links[1])
    p = _random_problem(rng, ellipse=ellipse, links=links, width=False, tips=False)
    hand = p.hand
    assert hand.link_width == (0.0, 0.0)
    rows = clearance_rows(hand)
    assert not any("tip disc" in s for _, s in rows)
    assert len(rows) == sum(2 * n - 1 for n in links) + links[0] * links[1]
    axes, r = _axes(p), p.shape.reference_length
    checked = 0
    for _, chains, m in _poses(p, rng, 6):
        for i, pts in ((1, chains[0]), (2, chains[1])):
            for k, name in enumerate(_LINK[len(pts) - 1][:-1]):
                la, lb = _local(p, pts[k]) / axes, _local(p, pts[k + 1]) / axes  # the unit-circle frame
                s = np.clip(-la @ (lb - la) / ((lb - la) @ (lb - la)), 0.0, 1.0)
                assert m[(i, name)] == pytest.approx(r * (np.hypot(*(la + s * (lb - la))) - 1.0), rel=1e-12, abs=1e-12)
            palm = [(i, "palm")] if len(pts) == 3 else [(i, f"palm joint {j}") for j in
                                                        ((2, 3) if i == 1 else (5, 6))]
            for k, row in enumerate(palm):
                assert m[row] == pts[k + 1][1]
        for k1, n1 in enumerate(_LINK[links[0]]):
            for k2, n2 in enumerate(_LINK[links[1]]):
                a, b = chains[0][k1], chains[0][k1 + 1]
                c, d = chains[1][k2], chains[1][k2 + 1]

                def side(u, v, q):
                    e = (v - u) / np.hypot(*(v - u))
                    return e[0] * (q[1] - u[1]) - e[1] * (q[0] - u[0])
                want = max(side(a, b, c) * side(a, b, d), side(c, d, a) * side(c, d, b)) / r
                assert m[(12, f"{n1}–{n2}")] == pytest.approx(want, rel=1e-9, abs=1e-12)
        checked += 1
    assert checked >= 3


def test_a_width_zero_is_the_same_hand_bit_for_bit():
    """link_width = 0 written out gives the margins of a hand without it, bit for bit (floats and arrays)."""
    rng = np.random.default_rng(5)
    for links in ((2, 2), (3, 3)):
        p = _random_problem(rng, ellipse=True, links=links, width=False)
        q = dataclasses.replace(p.hand, link_width=(0.0, 0.0))
        theta = np.radians(np.linspace(10, 170, 33))
        e1 = evaluate(p, np.degrees(theta), 1.0)
        e2 = evaluate(dataclasses.replace(p, hand=q), np.degrees(theta), 1.0)
        assert e1.names == e2.names
        np.testing.assert_array_equal(e1.margins, e2.margins)


# --- capsules against the object --------------------------------------------------------------------------------

@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
def test_capsule_object_margins_agree_with_brute_force(ellipse):
    rng = np.random.default_rng(101 + ellipse)
    signs = set()
    values = 0
    parts, got = [], []
    for links in ((2, 2), (3, 3), (3, 2)):
        for _ in range(3):
            p = _random_problem(rng, ellipse=ellipse, links=links)
            for _, chains, m in _poses(p, rng, 3):
                for i, pts in ((1, chains[0]), (2, chains[1])):
                    for k, name in enumerate(_LINK[len(pts) - 1][:-1]):
                        parts.append((p, pts[k], pts[k + 1], p.hand.link_width[i - 1]))
                        got.append(float(m[(i, name)]))
    for g, (sign, value), part in zip(got, _brute_object_margins(parts), parts):
        if abs(g) > 1e-6:  # away from contact, where sampling cannot tell
            assert math.copysign(1.0, g) == sign, (part, g, value)
        signs.add(sign)
        if not math.isnan(value):
            assert g == pytest.approx(value, rel=1e-9, abs=1e-12), (part, g, value)
            values += 1
    assert signs == {-1.0, 1.0} and values >= 20


def test_capsule_margin_on_floats_is_the_arrays_margin():
    """The scalar path (Python floats) gives the arrays' bits, the Newton root included."""
    rng = np.random.default_rng(3)
    p = _random_problem(rng, ellipse=True, links=(3, 3))
    shape, hand = p.shape, p.hand
    pts = rng.uniform(-3.0, 3.0, (200, 4)) + np.array([0.0, 2.0, 0.0, 2.0])
    w = 0.3
    arr = shape.link_margin(pts[:, 0], pts[:, 1], pts[:, 2], pts[:, 3], hand.object_offset, hand.object_height,
                            tilt=hand.tilt_trig, width=w)
    flt = [shape.link_margin(*map(float, row), hand.object_offset, hand.object_height, MATH_OPS, hand.tilt_trig, w)
           for row in pts]
    np.testing.assert_array_equal(arr, np.array(flt))


# --- the fingers apart ------------------------------------------------------------------------------------------

def test_pair_margins_agree_with_brute_force():
    rng = np.random.default_rng(202)
    crossing = 0
    pairs: list = []
    discs: list = []
    for links in ((2, 2), (3, 3), (2, 3)):
        for _ in range(4):
            p = _random_problem(rng, ellipse=bool(rng.integers(2)), links=links)
            # the palm narrow and the widths wide, so the fingers meet at some grasp angles
            hand = dataclasses.replace(p.hand, palm_width=rng.uniform(0.05, 0.4), link_width=(
                rng.uniform(0.1, 0.6), rng.uniform(0.0, 0.6)), tip_radius=(rng.uniform(0.05, 0.3),
                                                                           rng.uniform(0.0, 0.3)))
            p = dataclasses.replace(p, hand=hand)
            (w1, w2), (r1, r2) = hand.link_width, hand.tip_radius
            for _, (c1, c2), m in _poses(p, rng, 3):
                for k1, n1 in enumerate(_LINK[links[0]]):
                    for k2, n2 in enumerate(_LINK[links[1]]):
                        a, b, c, d = c1[k1], c1[k1 + 1], c2[k2], c2[k2 + 1]
                        got = float(m[(12, f"{n1}–{n2}")])
                        if _crossing(a, b, c, d):
                            assert got < 0.0
                            crossing += 1
                        else:
                            pairs.append((a, b, c, d, 0.5 * (w1 + w2), got))
                for k2, n2 in enumerate(_LINK[links[1]]):
                    if r1 > 0:
                        discs.append((c2[k2], c2[k2 + 1], c1[-1], r1 + 0.5 * w2, float(m[(12, f"tip disc–{n2}")])))
                for k1, n1 in enumerate(_LINK[links[0]]):
                    if r2 > 0:
                        discs.append((c1[k1], c1[k1 + 1], c2[-1], r2 + 0.5 * w1, float(m[(12, f"{n1}–tip disc")])))
                if r1 > 0 and r2 > 0:
                    want = math.dist(c1[-1], c2[-1]) - r1 - r2
                    assert float(m[(12, "tip disc–tip disc")]) == pytest.approx(want, rel=1e-12, abs=1e-12)
                for i, pts, w, rho in ((1, c1, w1, r1), (2, c2, w2, r2)):
                    palm = [(i, "palm")] if len(pts) == 3 else [(i, f"palm joint {j}") for j in
                                                                ((2, 3) if i == 1 else (5, 6))]
                    for k, row in enumerate(palm):
                        assert float(m[row]) == pytest.approx(pts[k + 1][1] - 0.5 * w, rel=1e-12, abs=1e-15)
                    if rho > 0:
                        assert float(m[(i, "tip disc palm")]) == pytest.approx(pts[-1][1] - rho, rel=1e-12)
    a, b, c, d, half, got = (np.array(v) for v in zip(*pairs))
    np.testing.assert_allclose(got, _segments_distances(a, b, c, d) - half, rtol=1e-9, atol=1e-12)
    apart = len(pairs)
    a, b, q, reach, got = (np.array(v) for v in zip(*discs))
    np.testing.assert_allclose(got, _segment_points(a, b, q) - reach, rtol=1e-9, atol=1e-12)
    assert len(discs) >= 20
    assert crossing >= 3 and apart >= 30


def test_the_signed_segment_distance_is_continuous_through_a_crossing():
    """Sliding one segment across another: the margin passes through 0 where an end point touches."""
    from grasp2f.model.distance import segment_segment_margin

    xs = np.linspace(-1.0, 1.0, 2001)  # segment cd: vertical through x, from y = 0.5 down to y = 0.5 − 1
    a, b = (np.full_like(xs, -1.0), np.zeros_like(xs)), (np.ones_like(xs), np.zeros_like(xs))
    for lift in (0.2, 0.5, 0.8):  # cd from (x, lift) to (x, lift − 1): crosses ab for every x in (−1, 1)
        c, d = (xs + 0.3, np.full_like(xs, lift)), (xs + 0.3, np.full_like(xs, lift - 1.0))
        u = (c[1] - 0.0) * (d[1] - 0.0)  # d_ab(c) d_ab(d)
        v = ((xs + 0.3) - (-1.0)) * ((xs + 0.3) - 1.0)  # along ab: the ends on either side of cd's line
        m = segment_segment_margin(a, b, c, d, np.maximum(u, v))
        assert np.all(np.abs(np.diff(m)) <= 1.0001 * np.diff(xs)[0] + 1e-12)  # 1-Lipschitz in the shift
        cross = (xs + 0.3 > -1.0) & (xs + 0.3 < 1.0)
        assert np.all(m[cross] < 0.0) and np.all(m[~cross & (np.abs(xs + 0.3) > 1.0 + 1e-9)] > 0.0)


# --- θ-ends, scaling -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
def test_every_theta_end_on_random_capsule_hands_flips_the_verdict(ellipse):
    rng = np.random.default_rng(31 + ellipse)
    ends = hands = 0
    while (ends < 8 and hands < 30) or hands < 3:
        links = ((2, 2), (3, 3), (2, 3))[hands % 3]
        p = _random_problem(rng, ellipse=ellipse, links=links)
        hand = dataclasses.replace(p.hand, link_width=(rng.uniform(0.2, 0.7), rng.uniform(0.2, 0.7)))
        p = dataclasses.replace(p, hand=hand)
        load = Load(180.0 + rng.uniform(-20, 20), 1.0, rng.uniform(-0.1, 0.1))
        ends += _scan_and_flip(p, rng.uniform(0.3, 1.5), load)
        hands += 1
    assert ends >= 8


def _scaled(p: GraspProblem, k: float) -> GraspProblem:
    h = p.hand
    hand = dataclasses.replace(h, palm_width=k * h.palm_width, object_height=k * h.object_height,
                               finger1=tuple(k * x for x in h.finger1), finger2=tuple(k * x for x in h.finger2),
                               object_offset=k * h.object_offset, tip_radius=tuple(k * x for x in h.tip_radius),
                               link_width=tuple(k * x for x in h.link_width))
    if p.semi_axes is not None:
        return GraspProblem.ellipse(tuple(k * x for x in p.semi_axes), p.friction, p.crush, p.torque, hand)
    return GraspProblem(k * p.radius, p.friction, p.crush, p.torque, hand)


@pytest.mark.parametrize("ellipse", [False, True], ids=["circle", "ellipse"])
def test_scaling_every_length_scales_the_margins_and_keeps_the_theta_sets(ellipse):
    rng = np.random.default_rng(41 + ellipse)
    k = 7.3
    for links in ((2, 2), (3, 3)):
        p = _random_problem(rng, ellipse=ellipse, links=links)
        p = dataclasses.replace(p, hand=dataclasses.replace(p.hand, link_width=(0.3, 0.5)))
        q = _scaled(p, k)
        grid = np.linspace(1.0, 179.0, 161)
        e1, e2 = evaluate(p, grid, 1.0), evaluate(q, grid, 1.0)
        assert e1.names == e2.names
        geo = [j for j, n in enumerate(e1.names) if n.startswith(("reach", "clearance"))]
        a, b = e1.margins[:, geo], e2.margins[:, geo]
        ok = np.isfinite(a)
        np.testing.assert_array_equal(ok, np.isfinite(b))
        np.testing.assert_allclose(b[ok], k * a[ok], rtol=1e-9, atol=1e-12 * k)
        load = Load(180.0, 1.0, 0.0)
        s1, s2 = feasible_angles(p, 0.8, load).feasible, feasible_angles(q, 0.8, load).feasible
        assert len(list(s1)) == len(list(s2))
        for u, v in zip(s1, s2):
            assert u.lo == pytest.approx(v.lo, abs=1e-8) and u.hi == pytest.approx(v.hi, abs=1e-8)


# --- the command line -------------------------------------------------------------------------------------------

def test_evaluate_json_names_the_capsule_rows():
    res = runner.invoke(app, ["evaluate", str(CFG), "--json"])
    assert res.exit_code == 0, res.output
    names = [c["name"] for c in json.loads(res.stdout)["constraints"]]
    for n in ("clearance finger 1 tip disc palm", "clearance finger 2 tip disc palm", "clearance fingers 1–2",
              "clearance fingers 1–2 tip disc 1", "clearance fingers 1–2 tip disc 2",
              "clearance fingers 1–2 tip discs"):
        assert n in names


@pytest.mark.parametrize("value, needle", [
    ("-0.01", "must be ≥ 0"), ("[0.01, 0.01, 0.01]", "hand.link_width"), ('"thick"', "hand.link_width"),
    ("nan", "hand.link_width"), ("inf", "hand.link_width"), ("1e9", "hand.link_width"),
])
def test_a_bad_link_width_exits_2_naming_the_field(tmp_path, value, needle):
    text = CFG.read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("link_width")]
    at = next(i for i, ln in enumerate(lines) if ln.startswith("tip_radius"))
    lines.insert(at + 1, f"link_width = {value}")
    cfg = tmp_path / "bad.toml"
    cfg.write_text("\n".join(lines) + "\n", encoding="utf-8")
    res = runner.invoke(app, ["evaluate", str(cfg)])
    assert res.exit_code == 2, res.output
    assert "hand.link_width" in res.output and needle in res.output
