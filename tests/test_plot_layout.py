"""Every plot kind, as drawn: legends off the data and on the figure, every entry visible, entries distinct.

Issue 24 §5: legends covered curves (torque) and the object (knuckles-in grasp), band-end labels ran into
the next panel (force), two quality entries were white on white, finger 1 and the load (and finger 2 and
the cones) shared a colour, friction cones opened away from the object.  Each check below measures the
drawn figure in display coordinates (``get_window_extent`` and the artists' paths through their
transforms), so a figure that repeats any of those faults fails it.
"""

from __future__ import annotations

import math
import re
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

plots = pytest.importorskip("grasp2f.cli.plots", reason="the [plot] extra (matplotlib) is part of [test]")

from matplotlib import colors as mcolors  # noqa: E402
from matplotlib.collections import Collection, QuadMesh  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Wedge  # noqa: E402
from matplotlib.text import Annotation, Text  # noqa: E402
from matplotlib.transforms import Bbox  # noqa: E402

from grasp2f import load_config  # noqa: E402
from grasp2f.motion import motion  # noqa: E402
from grasp2f.trajectory import read_trajectory  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {name: str(ROOT / "configs" / f"{name}.toml")
           for name in ("whalen1988", "whalen1988-knuckles-in", "can_si", "parallel_jaw_si",
                        # beyond the thesis's hand: an ellipse; fingertip discs, an offset, joint limits; all of them
                        "ellipse", "rounded_tips_si", "ellipse_tips_si")}
KINDS = [k for k in plots.KINDS if k != "motion"]
VISIBLE = 0.15  # RGB distance from the legend's background: a light tint (a shaded band) still shows
DISTINCT = 0.15  # between two entries of one legend with the same kind and style
ROLES = 0.3  # between the roles of the grasp drawing: told apart at a glance


# ---------------------------------------------------------------- measuring a drawn figure
def _drawn(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _legends(fig) -> list[Legend]:
    out = list(fig.legends)
    stack = list(fig.subfigs)
    while stack:
        sf = stack.pop()
        out += sf.legends
        stack += sf.subfigs
    return out + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]


def _inside(pts: np.ndarray, box: Bbox) -> bool:
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    return bool(np.any((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)))


def _dense(xy: np.ndarray, k: int = 16) -> np.ndarray:
    """Points along the polyline ``xy`` (k per segment, in data space: a polar line's arcs are followed)."""
    if len(xy) < 2:
        return xy
    s = np.linspace(0, 1, k, endpoint=False)[None, :, None]
    seg = xy[:-1, None, :] + s * (xy[1:, None, :] - xy[:-1, None, :])
    return np.concatenate([seg.reshape(-1, 2), xy[-1:]])


def _covers(artist, box: Bbox, renderer) -> bool:
    """Whether ``artist`` (drawn in an Axes) puts ink inside the display box ``box``."""
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), float)
        if not len(xy):
            return False
        pts = artist.get_transform().transform(_dense(xy) if artist.get_linestyle() not in ("None", "") else xy)
        return _inside(pts, box)
    if isinstance(artist, QuadMesh):
        return artist.get_window_extent(renderer).overlaps(box)
    if isinstance(artist, (Collection, Patch)):
        paths = artist.get_paths() if isinstance(artist, Collection) else [artist.get_path()]
        tr = artist.get_transform()
        corners = np.array([[box.x0 + 1, box.y0 + 1], [box.x1 - 1, box.y1 - 1], [box.x0 + 1, box.y1 - 1],
                            [box.x1 - 1, box.y0 + 1]])
        for path in paths:
            if not len(path.vertices):
                continue
            tp = tr.transform_path(path.interpolated(16))
            if _inside(tp.vertices, box):
                return True
            filled = artist.get_fill() if isinstance(artist, Patch) else len(artist.get_facecolor()) > 0
            if filled and np.any(tp.contains_points(corners)):
                return True
        return False
    if isinstance(artist, Text):
        ext = [artist.get_window_extent(renderer)] if artist.get_text() else []
        if isinstance(artist, Annotation) and artist.arrow_patch is not None:
            ext.append(artist.arrow_patch.get_window_extent(renderer))
        return any(e.width > 0 and e.overlaps(box) for e in ext)
    return False


def _data_artists(ax):
    return [*ax.lines, *ax.collections, *ax.patches, *ax.texts]


def overlaps_of(fig) -> list[str]:
    """Each (legend, data artist) pair whose drawn extents meet: '<legend entries> over <artist>'."""
    renderer = _drawn(fig)
    out = []
    for leg in _legends(fig):
        box = leg.get_window_extent(renderer)
        for ax in fig.axes:
            for a in _data_artists(ax):
                clip = box if isinstance(a, Text) and not a.get_clip_on() else Bbox.intersection(box, ax.bbox)
                if clip is not None and _covers(a, clip, renderer):
                    out.append(f"legend {[t.get_text() for t in leg.get_texts()][:3]} over {a!r}")
    return out


def _rgb(c, alpha=None, over=(1.0, 1.0, 1.0)):
    r, g, b, a = mcolors.to_rgba(c)
    a = a if alpha is None else alpha
    return np.array([r, g, b]) * a + np.asarray(over) * (1 - a)


def _dist(c1, c2) -> float:
    return float(np.linalg.norm(np.asarray(c1) - np.asarray(c2)))


def _handle_colours(h, bg) -> list[np.ndarray]:
    """The colours a legend handle shows on the background ``bg`` (alpha composited)."""
    if isinstance(h, Line2D):
        out = []
        if h.get_linestyle() not in ("None", "") and h.get_linewidth() > 0:
            out.append(_rgb(h.get_color(), h.get_alpha(), bg))
        if h.get_marker() not in ("None", "", None, " "):
            for c in (h.get_markerfacecolor(), h.get_markeredgecolor()):
                if mcolors.to_rgba(c)[3] > 0:
                    out.append(_rgb(c, h.get_alpha(), bg))
        return out
    out = []
    if isinstance(h, Patch):
        if h.get_fill() and mcolors.to_rgba(h.get_facecolor())[3] > 0:
            out.append(_rgb(h.get_facecolor(), None, bg))
        if h.get_linewidth() > 0 and mcolors.to_rgba(h.get_edgecolor())[3] > 0:
            out.append(_rgb(h.get_edgecolor(), None, bg))
    return out


def _signature(h, bg):
    kind = "line" if isinstance(h, Line2D) else "patch"
    cols = _handle_colours(h, bg)
    style = (h.get_linestyle(), h.get_marker()) if isinstance(h, Line2D) else (h.get_linestyle(), h.get_hatch())
    return kind, cols, style


def _legend_bg(leg) -> np.ndarray:
    frame = leg.get_frame()
    return _rgb(frame.get_facecolor(), None, (1.0, 1.0, 1.0))


def _distinguishable(s1, s2) -> bool:
    (k1, c1, st1), (k2, c2, st2) = s1, s2
    if k1 != k2 or st1 != st2 or len(c1) != len(c2):
        return True
    return any(_dist(a, b) >= DISTINCT for a, b in zip(c1, c2))


def layout_faults(fig) -> list[str]:
    """Every rule a figure breaks, as text: legends over data or off the figure, invisible or look-alike
    entries, axis texts running out of their panel."""
    faults = overlaps_of(fig)
    renderer = _drawn(fig)
    page = fig.bbox
    legends = _legends(fig)
    for leg in legends:
        box = leg.get_window_extent(renderer)
        if not (box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1 and box.y0 >= page.y0 - 1 and box.y1 <= page.y1 + 1):
            faults.append(f"legend {[t.get_text() for t in leg.get_texts()][:2]} leaves the figure")
        bg = _legend_bg(leg)
        sigs = []
        for h, t in zip(leg.legend_handles, leg.get_texts()):
            cols = _handle_colours(h, bg)
            if not any(_dist(c, bg) >= VISIBLE for c in cols):
                faults.append(f"legend entry {t.get_text()!r} is not visible on its background")
            sigs.append((t.get_text(), _signature(h, bg)))
        for (t1, s1), (t2, s2) in combinations(sigs, 2):
            if not _distinguishable(s1, s2):
                faults.append(f"legend entries {t1!r} and {t2!r} look alike")
    for l1, l2 in combinations(legends, 2):
        if l1.get_window_extent(renderer).overlaps(l2.get_window_extent(renderer)):
            faults.append("two legends overlap")
    for ax in fig.axes:
        for t in ax.texts:
            if t.get_text() and not t.get_clip_on():
                e = t.get_window_extent(renderer)
                inner = ax.bbox
                if e.x0 < inner.x0 - 1 or e.x1 > inner.x1 + 1:
                    faults.append(f"text {t.get_text()!r} runs out of its panel")
    return faults


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def figure(cfg: str, kind: str):
    return plots.make_figure(load_config(CONFIGS[cfg]), kind)


# ---------------------------------------------------------------- the checks themselves can fail
def test_the_checks_see_a_legend_over_curves_and_white_on_white():
    fig = figure("whalen1988", "torque")
    assert layout_faults(fig) == []
    ax = fig.axes[0]
    ax.legend(loc="center")  # over joint 1's curves, as the old figure had it
    ax.plot([], [], "wx", label="white")
    ax.legend(loc="center")
    faults = layout_faults(fig)
    assert any("over" in f for f in faults)
    assert any("'white' is not visible" in f for f in faults)
    fig = figure("whalen1988", "force")
    fig.axes[0].text(fig.axes[0].get_xlim()[1] * 0.95, 0.0, "a long label near the right edge")
    assert any("runs out of its panel" in f for f in layout_faults(fig))


# ---------------------------------------------------------------- every kind, every config
@pytest.mark.parametrize("cfg", list(CONFIGS))
@pytest.mark.parametrize("kind", KINDS)
def test_legends_off_the_data_entries_visible_and_distinct(cfg, kind):
    fig = figure(cfg, kind)
    assert _legends(fig), "every kind has a legend"
    assert layout_faults(fig) == []


def test_motion_figure_layout():
    from grasp2f.cli.plots_motion import make_motion_figure

    spec = load_config(CONFIGS["can_si"])
    fig = make_motion_figure(spec, motion(spec, read_trajectory(ROOT / "configs" / "pick_place.csv")))
    assert layout_faults(fig) == []


def test_theta_bands_have_legend_entries():
    for kind in ("friction", "normal", "torque"):
        spec = load_config(CONFIGS["whalen1988"])
        fig = plots.make_figure(spec, kind)
        texts = [t.get_text() for leg in _legends(fig) for t in leg.get_texts()]
        for lam in spec.feasible_squeezes:
            assert any(s.endswith(f"θ feasible at λ' = {lam:g}") for s in texts), (kind, lam, texts)


# ---------------------------------------------------------------- colours by role, cones and forces
def _entry_colour(fig, start: str):
    leg = _legends(fig)[0]
    for h, t in zip(leg.legend_handles, leg.get_texts()):
        if t.get_text().startswith(start):
            return _handle_colours(h, _legend_bg(leg))[-1 if isinstance(h, Patch) else 0]
    raise AssertionError(f"no legend entry {start!r}")


@pytest.mark.parametrize("cfg", ["whalen1988", "whalen1988-knuckles-in", "can_si", "ellipse_tips_si",
                                 "ellipse_tips_si at 150°"])
def test_grasp_roles_have_their_own_colours(cfg):
    if cfg.endswith(" at 150°"):  # its middle joints past their travel
        fig = plots.make_figure(load_config(CONFIGS[cfg.split()[0]], {"grasp": {"angle_deg": 150.0}}), "grasp")
    else:
        fig = figure(cfg, "grasp")
    roles = ["finger 1", "finger 2", "external load", "friction cone", "contact force"]
    if cfg == "whalen1988-knuckles-in":
        roles.append("link not clear")
    if cfg.startswith("ellipse_tips_si"):
        roles.append("fingertip discs")
    if cfg.endswith(" at 150°"):
        roles.append("joint past its limit")
    col = {r: _entry_colour(fig, r) for r in roles}
    for a, b in combinations(roles, 2):
        assert _dist(col[a], col[b]) >= ROLES, (a, b)


def test_friction_cones_open_into_the_object_and_hold_the_contact_forces():
    spec = load_config(CONFIGS["whalen1988"])
    fig = plots.make_figure(spec, "grasp")
    ax = fig.axes[0]
    circle = next(p for p in ax.patches if isinstance(p, Circle))
    centre = np.asarray(circle.center)
    cones = [p for p in ax.patches if isinstance(p, Wedge)]
    assert len(cones) == 2
    forces = [a for a in ax.texts if isinstance(a, Annotation)
              and _dist(_rgb(a.arrow_patch.get_edgecolor()), _rgb(plots.CONTACT_FORCE)) < 1e-9]
    assert len(forces) == 2
    for cone in cones:
        apex = np.asarray(cone.center)
        assert math.isclose(np.linalg.norm(apex - centre), spec.problem.radius, rel_tol=1e-9)  # on the rim
        axis = math.radians((cone.theta1 + cone.theta2) / 2)
        inward = (centre - apex) / np.linalg.norm(centre - apex)
        assert np.dot([math.cos(axis), math.sin(axis)], inward) > 1 - 1e-9  # along the inward normal
        half = (cone.theta2 - cone.theta1) / 2
        assert math.isclose(half, math.degrees(math.atan(spec.problem.friction[0])), rel_tol=1e-9)
        arrow = next(a for a in forces if np.allclose(a.xyann, apex))  # the force drawn at this contact
        d = np.asarray(arrow.xy) - apex
        angle = math.degrees(math.acos(np.clip(np.dot(d / np.linalg.norm(d), inward), -1, 1)))
        assert angle <= half + 1e-9  # the grasp holds: each contact force lies inside its cone


# ---------------------------------------------------------------- SI figures are in SI
def _texts(fig) -> list[str]:
    return [t.get_text() for t in fig.findobj(Text) if t.get_text()]


@pytest.mark.parametrize("cfg", ["can_si", "ellipse_tips_si"])
@pytest.mark.parametrize("kind", KINDS)
def test_si_config_draws_si(kind, cfg):
    spec = load_config(CONFIGS[cfg])
    fig = plots.make_figure(spec, kind)
    texts = _texts(fig)
    joined = " | ".join(texts)
    assert "λ'" not in joined and "F_nom" not in joined and "length units" not in joined and "τ'" not in joined
    assert "C'" not in joined, joined
    if kind in ("friction", "normal", "torque"):
        for lam in spec.feasible_squeezes:
            assert f"λ = {spec.force_N(lam):.4g} N" in texts
    elif kind != "quality":
        assert f"λ = {spec.force_N(spec.grasp_squeeze):.4g} N" in joined


def test_si_values_are_the_core_values_in_newtons():
    from numpy.testing import assert_allclose

    from grasp2f import contact_forces, evaluate
    from grasp2f.model.grasp import load_vector

    spec = load_config(CONFIGS["can_si"])
    F = spec.force_N(1.0)
    lam = spec.feasible_squeezes[0]
    fig = plots.make_figure(spec, "normal")
    x, y = fig.axes[0].lines[0].get_data()
    assert_allclose(y, contact_forces(np.deg2rad(x), load_vector(lam, spec.load.angle_deg))[:, 0] * F, rtol=1e-12)
    assert "C1n (N)" in fig.axes[0].get_ylabel()
    fig = plots.make_figure(spec, "torque")
    x, y = fig.axes[1].lines[0].get_data()
    tau = evaluate(spec.problem, x, lam, spec.load.angle_deg).torques[:, 1]
    assert_allclose(y, np.vectorize(spec.torque_Nm)(tau), rtol=1e-12)
    assert "N·m" in fig.axes[1].get_ylabel()
    fig = plots.make_figure(spec, "force")
    xs = fig.axes[0].lines[0].get_xdata()
    assert_allclose([xs[0], xs[-1]], [0.0, 4 * F], rtol=1e-12)
    assert fig.axes[0].get_xlabel().endswith("(N)")
    ends = [t.get_text() for t in fig.axes[0].texts]
    assert ends and all(t.splitlines()[0].endswith(" N") for t in ends)  # the band's ends in newtons
    fig = plots.make_figure(spec, "grasp")
    assert fig.axes[0].get_xlabel() == "x_p (m)"
    fig = plots.make_figure(spec, "envelope")
    ax = fig.axes[0]
    _, _, hi = ax._grasp2f_data
    largest = next(ln for ln in ax.lines if ln.get_label().startswith("largest"))
    ok = np.isfinite(hi)
    assert_allclose(largest.get_ydata()[:-1][ok], hi[ok] * F, rtol=1e-12)
    star = next(ln for ln in ax.lines if ln.get_label().startswith("nominal load"))
    assert_allclose(star.get_ydata(), [spec.force_N(spec.load.force)])


def test_normalised_config_stays_normalised():
    spec = load_config(CONFIGS["whalen1988"])
    for kind in ("friction", "torque", "force", "grasp"):
        joined = " | ".join(_texts(plots.make_figure(spec, kind)))
        assert not re.search(r"\d N\b", joined) and "N·m" not in joined, (kind, joined)
        assert "λ' = 1" in joined or "λ' = 0" in joined


def test_envelope_shows_the_least_load_too():
    spec = load_config(dict(_user_si()))
    fig = plots.make_figure(spec, "envelope")
    ax = fig.axes[0]
    _, lo, _ = ax._grasp2f_data
    assert np.nanmax(lo) > 0  # this grasp needs a least load in some directions
    least = next(ln for ln in ax.lines if ln.get_label().startswith("least"))
    y = least.get_ydata()[:-1]
    ok = np.isfinite(lo)
    np.testing.assert_allclose(y[ok], lo[ok] * spec.force_N(1.0), rtol=1e-12)
    assert layout_faults(fig) == []


def _user_si():
    """Issue 24's gripper (r = 30 mm, links 50/45 mm, μ 0.5, 0.4 kg), grasped at 130° with 3 N."""
    return {"units": {"system": "si"}, "object": {"radius": 0.03},
            "hand": {"palm_width": 0.06, "object_height": 0.06, "finger1": [0.05, 0.045],
                     "finger2": [0.05, 0.045]},
            "limits": {"friction": 0.5, "crush": 20.0, "torque": 0.5},
            "load": {"mass": 0.4}, "grasp": {"angle_deg": 130.0, "squeeze": 3.0},
            "feasible": {"squeeze": [1.0, 3.0, 6.0]}}
