"""The figures of the hand beyond the thesis's: an ellipse, an object off the midline, fingertip discs, joint limits.

Each check measures what is drawn against the model: the object's outline through the contact points with
the contacts' normals, the disc centres at P + ρ n_out where the forward kinematics puts the link ends, the
joints past their limits where ``evaluate``'s rows fail, and the θ-family curves of an ellipse the shape's
own forces (not the circle's closed form).
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

plots = pytest.importorskip("grasp2f.cli.plots", reason="the [plot] extra (matplotlib) is part of [test]")

from matplotlib import colors as mcolors  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Ellipse, Wedge  # noqa: E402
from matplotlib.text import Annotation  # noqa: E402

from grasp2f import contact_forces, evaluate, friction_angles, load_config  # noqa: E402
from grasp2f.model.grasp import contact_frames, contact_points, load_vector  # noqa: E402
from grasp2f.model.hand import JOINTS  # noqa: E402
from grasp2f.model.kinematics import forward_kinematics, inverse_kinematics  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NEW = ("ellipse", "rounded_tips_si", "ellipse_tips_si")


def _toml(name: str) -> dict:
    return tomllib.loads((ROOT / "configs" / f"{name}.toml").read_text())


def _spec(name: str, **hand):
    """A config of configs/, with ``hand`` keys replaced."""
    data = copy.deepcopy(_toml(name))
    data["hand"].update(hand)
    return load_config(data)


SPECS = {
    "ellipse": lambda: _spec("ellipse"),
    "rounded_tips_si": lambda: _spec("rounded_tips_si"),
    "ellipse_tips_si": lambda: _spec("ellipse_tips_si"),
    # the ellipse turned and off the midline, each fingertip its own radius
    "ellipse_tilted": lambda: _spec("ellipse_tips_si", tilt_deg=12.0, object_offset=-0.004, tip_radius=[0.004, 0.007],
                                    joint_limits_deg=[[0.0, 180.0], [-180.0, 0.0], [0.0, 180.0], [0.0, 180.0]]),
}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _grasp(spec):
    """The grasp drawing's axes."""
    return plots.make_figure(spec, "grasp").axes[0]


def _object(ax):
    return next(p for p in ax.patches if p.get_label() == "object")


def _finger_lines(ax):
    return [next(ln for ln in ax.lines if ln.get_label() == f"finger {i + 1}") for i in range(2)]


def _outward_normal_of_drawn(patch, point):
    """Unit outward normal of the drawn ellipse (centre, width, height, angle) at ``point``, and its
    implicit function there ((x/a)² + (y/b)² − 1, 0 on the outline)."""
    cx, cy = patch.center
    a, b = patch.width / 2, patch.height / 2
    ang = math.radians(patch.angle)
    ca, sa = math.cos(ang), math.sin(ang)
    dx, dy = point[0] - cx, point[1] - cy
    x, y = ca * dx + sa * dy, -sa * dx + ca * dy  # in the ellipse's own axes
    g = np.array([x / a**2, y / b**2])
    g = np.array([ca * g[0] - sa * g[1], sa * g[0] + ca * g[1]])
    return g / np.linalg.norm(g), (x / a) ** 2 + (y / b) ** 2 - 1.0


# ---------------------------------------------------------------- the object as it is
@pytest.mark.parametrize("name", list(SPECS))
def test_outline_passes_through_the_contacts_with_their_normals(name):
    spec = SPECS[name]()
    p, h = spec.problem, spec.problem.hand
    ax = _grasp(spec)
    obj = _object(ax)
    assert_allclose(obj.center, (h.object_offset, h.object_height), rtol=0, atol=1e-15)  # the centre at (e, h)
    t = math.radians(spec.grasp_angle_deg)
    pts = contact_points(h, p.shape, t)
    n_in, _ = contact_frames(h, t)
    if hasattr(p.shape, "semi_axes"):
        assert isinstance(obj, Ellipse) and not isinstance(obj, Circle)
        assert_allclose([obj.width / 2, obj.height / 2], p.shape.semi_axes, rtol=1e-15)
        assert math.isclose(obj.angle, h.tilt_deg)
    else:
        assert isinstance(obj, Circle) and math.isclose(obj.radius, p.radius)
    # the drawn outline itself (the Bézier curves matplotlib renders, in data coordinates) meets each contact
    path = obj.get_patch_transform().transform_path(obj.get_path())
    outline = np.concatenate([curve(np.linspace(0, 1, 200)) for curve, _ in path.iter_bezier()
                              if curve.degree > 0])
    for i in range(2):
        normal, f = _outward_normal_of_drawn(obj, pts[i])
        assert abs(f) < 1e-12  # on the outline
        assert np.dot(normal, -n_in[i]) > 1 - 1e-12  # where the outward normal is the contact's
        assert np.min(np.linalg.norm(outline - pts[i], axis=1)) < 1e-3 * p.radius
    # the friction cones: apex at the contact, about the inward normal, each contact force inside
    cones = [c for c in ax.patches if isinstance(c, Wedge)]
    forces = [a for a in ax.texts if isinstance(a, Annotation)
              and mcolors.same_color(a.arrow_patch.get_edgecolor(), plots.CONTACT_FORCE)]
    assert len(cones) == 2 and len(forces) == 2
    for cone, i in zip(cones, range(2)):
        assert_allclose(cone.center, pts[i], atol=1e-15)
        axis = math.radians((cone.theta1 + cone.theta2) / 2)
        assert np.dot([math.cos(axis), math.sin(axis)], n_in[i]) > 1 - 1e-12
        arrow = next(a for a in forces if np.allclose(a.xyann, pts[i]))
        d = np.asarray(arrow.xy) - pts[i]
        if bool(evaluate(p, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load.angle_deg, spec.load.force,
                         spec.load.moment).holds):
            angle = math.degrees(math.acos(np.clip(np.dot(d / np.linalg.norm(d), n_in[i]), -1, 1)))
            assert angle <= (cone.theta2 - cone.theta1) / 2 + 1e-9


@pytest.mark.parametrize("name", ["rounded_tips_si", "ellipse_tips_si", "ellipse_tilted"])
def test_fingertip_discs_sit_at_p_plus_rho_n_where_the_links_end(name):
    spec = SPECS[name]()
    p, h = spec.problem, spec.problem.hand
    ax = _grasp(spec)
    t = math.radians(spec.grasp_angle_deg)
    pts = contact_points(h, p.shape, t)
    n_in, _ = contact_frames(h, t)
    ends = forward_kinematics(h, inverse_kinematics(h, p.shape, t).joints)  # the independent forward model
    for i, line in enumerate(_finger_lines(ax)):
        disc = next(c for c in ax.patches if isinstance(c, Circle) and c.get_gid() == f"fingertip {i + 1}")
        rho = h.tip_radius[i]
        assert math.isclose(disc.radius, rho)
        assert_allclose(disc.center, pts[i] - rho * n_in[i], atol=1e-15)  # T = P + ρ n_out
        assert math.isclose(np.linalg.norm(np.asarray(disc.center) - pts[i]), rho, rel_tol=1e-12)  # touches at P
        x, y = line.get_data()
        assert_allclose([x[-1], y[-1]], disc.center, atol=1e-12)  # the distal link ends at the disc's centre
        assert_allclose([x[-1], y[-1]], ends[i], atol=1e-12)
        assert mcolors.same_color(disc.get_edgecolor(), plots.FINGER[i])
    labels = ax.get_legend().get_texts()
    assert sum(t.get_text().startswith("fingertip disc") for t in labels) == 1


def test_point_tips_and_a_centred_object_draw_no_discs_and_no_offset():
    spec = load_config(str(ROOT / "configs" / "whalen1988.toml"))
    ax = _grasp(spec)
    assert [c for c in ax.patches if isinstance(c, Circle)] == [_object(ax)]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert not any("fingertip" in s or "offset" in s or "midline" in s for s in texts)
    spec = SPECS["rounded_tips_si"]()
    texts = [t.get_text() for t in _grasp(spec).get_legend().get_texts()]
    assert f"object centre, offset e = {spec.problem.hand.object_offset:.4g} m" in texts


def test_a_round_ellipse_draws_the_circle():
    """a_x = a_y = r: the ellipse's figure is the circle's, line for line (the model's reduction, drawn)."""
    circle = _toml("whalen1988")
    ellipse = copy.deepcopy(circle)
    r = ellipse["object"].pop("radius")
    ellipse["object"].update(shape="ellipse", semi_axes=[r, r])
    for kind in ("grasp", "friction", "normal", "torque", "moment"):
        f1 = plots.make_figure(load_config(circle), kind)
        f2 = plots.make_figure(load_config(ellipse), kind)
        for a1, a2 in zip(f1.axes, f2.axes, strict=True):
            for l1, l2 in zip(a1.lines, a2.lines, strict=True):
                assert_allclose(l2.get_xydata(), l1.get_xydata(), rtol=1e-12, atol=1e-12, equal_nan=True)


# ---------------------------------------------------------------- the parts that collide, in the warning colour
def _rings(ax):
    return [ln for ln in ax.lines if ln.get_label() == "joint past its limit"]


def test_joints_past_their_limits_are_ringed_where_the_rows_fail():
    spec = load_config(str(ROOT / "configs" / "ellipse_tips_si.toml"), {"grasp": {"angle_deg": 150.0}})
    p = spec.problem
    ev = evaluate(p, 150.0, spec.grasp_squeeze)
    failing = [j for j in JOINTS if ev.margins[ev.names.index(f"joint_limits joint {j}")] < 0]
    assert failing  # at 150° the middle joints are past their travel (feasible: ALL ends at 142.3°)
    ax = _grasp(spec)
    rings = _rings(ax)
    assert len(rings) == len(failing)
    f1, f2 = _finger_lines(ax)
    where = {1: (f1, 0), 2: (f1, 1), 4: (f2, 0), 5: (f2, 1)}  # joint: its finger's line, base or middle point
    for j, ring in zip(failing, rings):
        line, k = where[j]
        assert_allclose(ring.get_xydata()[0], line.get_xydata()[k], atol=1e-15)
        assert mcolors.same_color(ring.get_markeredgecolor(), plots.NOT_CLEAR)
    assert not _rings(_grasp(load_config(str(ROOT / "configs" / "ellipse_tips_si.toml"))))  # it holds: none


def test_links_not_clear_of_an_ellipse_are_highlighted_where_the_rows_fail():
    spec = _spec("ellipse", knuckles="in")
    ev = evaluate(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze)
    rows = [n for n, m in zip(ev.names, ev.margins) if n.startswith("clearance") and m < 0]
    ax = _grasp(spec)
    marks = [ln for ln in ax.lines if ln.get_label() == "link not clear"]
    assert rows and marks  # knuckles in: the links cut the ellipse
    for ln in marks:
        assert mcolors.same_color(ln.get_color(), plots.NOT_CLEAR)
    fingers = {n.split()[2] for n in rows if n.split()[2] in ("1", "2")}
    finger_lines = _finger_lines(ax)
    for f in fingers:  # each failing finger has a highlighted link lying on that finger's links
        pts = finger_lines[int(f) - 1].get_xydata()
        assert any(all(any(np.allclose(q, pt) for pt in pts) for q in ln.get_xydata()) for ln in marks)


# ---------------------------------------------------------------- the θ-family of an ellipse: the shape's forces
def test_theta_curves_of_an_ellipse_are_its_own_forces():
    """A sideways load with a moment: the ellipse's normal forces carry moment, so its curves are not the circle's."""
    spec = load_config(str(ROOT / "configs" / "ellipse.toml"), {"load": {"angle_deg": 150.0, "moment": 0.3}})
    p, load = spec.problem, spec.load
    lam = spec.feasible_squeezes[1]
    fig = plots.make_figure(spec, "friction", [lam])
    x, y = fig.axes[0].lines[0].get_data()
    ev = evaluate(p, x, lam, load.angle_deg, load.force, load.moment)
    assert_allclose(y, ev.friction_angles_deg[:, 0], atol=1e-9)
    y2 = fig.axes[1].lines[0].get_ydata()
    assert_allclose(y2, ev.friction_angles_deg[:, 1], atol=1e-9)
    circle = friction_angles(contact_forces(np.deg2rad(x), load_vector(lam, load.angle_deg, load.force, load.moment)))
    assert np.max(np.abs(circle[:, 0] - y)) > 1.0  # the circle's closed form would be visibly wrong here
    fig = plots.make_figure(spec, "normal", [lam])
    x, y = fig.axes[1].lines[0].get_data()
    assert_allclose(y, evaluate(p, x, lam, load.angle_deg, load.force, load.moment).forces[:, 2], atol=1e-12)


@pytest.mark.parametrize("name", NEW)
def test_every_kind_draws_the_new_configs(name):
    spec = SPECS[name]()
    for kind in ("friction", "normal", "torque", "alpha", "force", "moment", "grasp", "envelope"):
        fig = plots.make_figure(spec, kind)
        finite = [ln for ax in fig.axes for ln in ax.lines
                  if isinstance(ln, Line2D) and len(ln.get_xydata()) > 2 and np.isfinite(ln.get_xydata()).any()]
        assert finite, (name, kind)


@pytest.mark.parametrize("name", ["ellipse_tips_si", "rounded_tips_si", "ellipse"])
def test_normal_force_panels_fit_the_curves_and_the_crush_line(name):
    """The y-range holds every curve (up to 3× the crush limit) and the crush line, and the data fill it."""
    spec = SPECS[name]()
    fig = plots.make_figure(spec, "normal")
    crush = max(spec.problem.crush) * (spec.force_N(1.0) if spec.is_si else 1.0)
    for ax in fig.axes:
        lo, hi = ax.get_ylim()
        ys = np.concatenate([ln.get_ydata() for ln in ax.lines if len(ln.get_ydata()) > 2])
        ys = ys[np.isfinite(ys) & (np.abs(ys) <= 3 * max(1.0, crush))]
        assert lo <= ys.min() and ys.max() <= hi and crush < hi
        assert hi <= 1.2 * max(ys.max(), crush) + 1e-12  # no empty band above (was ±3× crush)
