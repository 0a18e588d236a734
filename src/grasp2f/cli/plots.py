"""Figures of the thesis (Figs. 4.1–5.18), exact, and the ones it could not draw.

Renderer layer: imports matplotlib (Agg, headless) and is imported only by
``grasp2f plot`` and the report.  Every function returns a matplotlib Figure
whose line data are the numeric core's values — in an SI config converted to
the config's units (forces in N, moments and torques in N·m, lengths in the
config's length unit), else in the normalised form — so tests can check them.

Layout rules every kind keeps (tests/test_plot_layout.py checks them): legends
sit outside the data (below or beside the axes), every legend entry is visible
on the legend's background, and entries that mean different things differ in
colour or style.
"""

from __future__ import annotations

__all__ = ["KINDS", "make_figure", "save_figure"]

import math
import os
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects as pe
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse as EllipsePatch
from matplotlib.patches import Patch, Polygon, Wedge

from ..errors import ConfigError, ConfigProblem, ModelError
from ..evaluate import evaluate
from ..feasible import feasible_angles
from ..files import atomic_write
from ..model.clearance import TIP_DISC, chain_points, clearance_margins, clearance_rows
from ..model.grasp import contact_forces, contact_frames, contact_points, friction_angles, load_vector
from ..model.hand import JOINTS
from ..model.kinematics import inverse_kinematics
from ..model.shape import Ellipse
from ..names import PLOT_KINDS
from ..tolerance import load_envelope, load_tolerance

KINDS = PLOT_KINDS
THETA = np.linspace(0.25, 179.75, 1437)
ENVELOPE_STEP_DEG = 0.25
"""Direction step of the envelope: each direction's exact F* band, 1440 directions (the boundary of the
tolerable load set is a polygon in the load plane; at this step its corners are drawn sharp)."""

# roles, each its own colour (tests check that the ones drawn together differ)
FINGER = ("tab:blue", "tab:orange")
LOAD = "tab:purple"
CONE = "tab:green"
CONTACT_FORCE = "tab:red"
NOT_CLEAR = "magenta"
BAND = "tab:green"
LIMIT = "black"
CAP = "tab:red"
HALO = [pe.withStroke(linewidth=3.5, foreground="white")]
"""A white outline: a dark line or marker that stays visible on a dark colour map and on a white legend."""


@dataclass(frozen=True)
class Units:
    """How a figure shows a config's quantities: SI (N, N·m, the config's length unit) or normalised.

    ``force``, ``moment`` and ``torque`` are the factors from the normalised values (F*, λ', C'; M*; τ')
    to the drawn ones: :meth:`Spec.force_N`, :meth:`Spec.moment_Nm` and :meth:`Spec.torque_Nm` of 1
    in an SI config, 1 otherwise.
    """

    si: bool
    force: float = 1.0
    moment: float = 1.0
    torque: float = 1.0
    length: str = "length units"

    @classmethod
    def of(cls, spec) -> Units:
        if not spec.is_si:
            return cls(False)
        length = getattr(spec, "length_unit", None) or "m"
        return cls(True, spec.force_N(1.0), spec.moment_Nm(1.0),
                   spec.torque_Nm(1.0) if spec.problem.hand is not None else 1.0, str(length))

    def squeeze(self, lam: float, digits: int = 0) -> str:
        """``λ = 2.5 N`` (SI, 4 significant digits) or ``λ' = 0.509858`` (``:g``); ``digits`` when given."""
        if self.si:
            return f"λ = {lam * self.force:.{digits or 4}g} N"
        return f"λ' = {lam:.{digits}g}" if digits else f"λ' = {lam:g}"

    def newtons(self, v: float) -> str:
        """A force (normalised v) as shown: ``2.5 N`` or ``0.5``."""
        return f"{v * self.force:.4g} N" if self.si else f"{v:.4g}"

    def newton_metres(self, v: float, factor: float) -> str:
        """A moment or torque (normalised v; ``factor`` :attr:`moment` or :attr:`torque`) as shown."""
        return f"{v * factor:.4g} N·m" if self.si else f"{v:.4g}"

    def moment_text(self, v: float) -> str:
        return self.newton_metres(v, self.moment)


def _figure_legend(fig, *, loc="outside lower center", ncols=4, fontsize=8, extra=()):
    """One legend for all the figure's axes (each label once), outside the axes, so it never covers data."""
    handles, labels = [], []
    for ax in fig.axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    for h in extra:
        if h.get_label() not in labels:
            handles.append(h)
            labels.append(h.get_label())
    return fig.legend(handles, labels, loc=loc, ncols=min(ncols, max(1, len(labels))), fontsize=fontsize)


def _shade(ax, band, color=BAND, label="tolerable band"):
    for n, iv in enumerate(band):
        lo, hi = iv.lo, iv.hi
        if not math.isfinite(lo):
            lo = ax.get_xlim()[0]
        if not math.isfinite(hi):
            hi = ax.get_xlim()[1]
        ax.axvspan(lo, max(hi, lo + 1e-9), color=color, alpha=0.15, lw=0, label=label if n == 0 else None)


def _label_ends(ax, band, scale, fmt):
    """A dotted line at each binding end of ``band`` and, inside the panel, its value and binding constraints.

    The text stands on the band's side of its line (a lower end's to its right, an upper end's to its
    left), turned to the other side when that would leave the panel, so it never runs into the next one.
    """
    x0, x1 = ax.get_xlim()
    for iv in band:
        for x, b, inward in ((iv.lo, iv.lo_binding, +1), (iv.hi, iv.hi_binding, -1)):
            if not (b and math.isfinite(x)):
                continue
            xs = x * scale
            ax.axvline(xs, color="darkgreen", lw=0.8, ls=":")
            frac = (xs - x0) / (x1 - x0)
            side = -1 if frac > 0.85 else (+1 if frac < 0.15 else inward)
            ax.annotate("\n".join([fmt(x), *b]), (xs, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(3 * side, -4), textcoords="offset points", fontsize=7, va="top",
                        ha="left" if side > 0 else "right", rotation=90, color="darkgreen",
                        bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.7))


def _theta_family(spec, squeezes, kind, fig):
    p = spec.problem
    u = Units.of(spec)
    t = np.deg2rad(THETA)
    load = spec.load
    mu_lim = [math.degrees(math.atan(m)) for m in p.friction]
    if kind in ("friction", "normal"):
        axes = fig.subplots(1, 2, sharey=True)
    else:  # one panel per joint: 2 × 2 for two-link fingers (Figs. 4.4–4.7), 2 × 3 for three-link ones
        nj = len(p.hand.joints) if p.hand is not None else 4
        axes = fig.subplots(2, 2, sharex=True).ravel() if nj == 4 else fig.subplots(2, 3, sharex=True).ravel()[:nj]
        if nj == 5:
            fig.axes[-1].set_visible(False)
    joints = p.hand.joints if p.hand is not None else JOINTS
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    shades = []
    for n, lam in enumerate(squeezes):
        col = colors[n % len(colors)]
        q = load_vector(lam, load.angle_deg, load.force, load.moment)
        C = contact_forces(t, q, shape=p.shape)  # an ellipse's normal forces carry moment (docs/model.md §4)
        feas = feasible_angles(p, lam, load).feasible
        if kind == "friction":
            beta = friction_angles(C)
            for i, ax in enumerate(axes):
                ax.plot(THETA, beta[:, i], color=col, label=u.squeeze(lam))
        elif kind == "normal":
            for i, ax in enumerate(axes):
                ax.plot(THETA, C[:, 2 * i] * u.force, color=col, label=u.squeeze(lam))
        else:
            ev = evaluate(p, THETA, lam, load.angle_deg, load.force, load.moment)
            assert ev.torques is not None  # kind "torque" needs a hand (checked by make_figure)
            for j, ax in enumerate(axes):
                ax.plot(THETA, ev.torques[:, j] * u.torque, color=col, label=u.squeeze(lam))
        for ax in axes:
            ax.set_xlim(0, 180)
            for iv in feas:
                ax.axvspan(iv.lo, max(iv.hi, iv.lo + 0.05), color=col, alpha=0.08, lw=0)
        # the legend's swatch: the same colour, drawn stronger than the overlapping shades
        shades.append(Patch(facecolor=matplotlib.colors.to_rgba(col, 0.3), edgecolor=col, lw=0.8,
                            label=f"θ feasible at {u.squeeze(lam)}")
                      if feas else Patch(facecolor="none", edgecolor=col, lw=0.8, ls="--",
                                         label=f"no θ feasible at {u.squeeze(lam)}"))
    if kind == "friction":
        for i, ax in enumerate(axes):
            ax.axhline(mu_lim[i], color=LIMIT, ls="--", lw=1, label="±arctan μ (friction limit)")
            ax.axhline(-mu_lim[i], color=LIMIT, ls="--", lw=1)
            ax.set_ylim(-180, 180)
            ax.set_title(f"Friction angle at fingertip {i + 1} (Fig. 4.{i + 1})")
            ax.set_ylabel(f"β{i + 1} (degrees)")
    elif kind == "normal":
        # the curves and the crush line with room to spare, at most 3× the crush limit (the forces of a load
        # with a sideways or moment part grow without bound toward θ = 0°, 180°)
        cap = 3 * max(1.0, *(p.crush or (1.0,))) * u.force
        drawn = [np.asarray(ln.get_ydata(), float) for ax in axes for ln in ax.lines]
        drawn = [y[np.isfinite(y)] for y in drawn if np.isfinite(y).any()]
        top = max([float(y.max()) for y in drawn], default=0.0)
        low = max([float(-y.min()) for y in drawn], default=0.0)
        hi = min(cap, 1.2 * max(top, max(p.crush or (0.0,)) * u.force, 0.5 * u.force))
        lo = min(cap, 1.2 * max(low, 0.2 * hi))  # pulling (Cn < 0, unisense fails) shown, not half the panel
        for i, ax in enumerate(axes):
            ax.axhline(0, color=LIMIT, lw=0.8, label="Cn = 0 (unisense limit)")
            if p.crush is not None:
                ax.axhline(p.crush[i] * u.force, color=CAP, ls="--", lw=1,
                           label="crush limit" + (f" = {u.newtons(p.crush[i])}" if len(set(p.crush)) == 1 else ""))
            ax.set_title(f"Normal force at contact {i + 1} (Fig. 4.3)")
            ax.set_ylabel(f"C{i + 1}n (N)" if u.si else f"C'{i + 1}n = C{i + 1}n / F_nom")
            ax.set_ylim(-lo, hi)
    else:
        for j, ax in enumerate(axes):
            if p.torque is not None:
                same = len(set(p.torque)) == 1
                lab = ("±τmax" if u.si else "±τ'max") + (f" = {u.newton_metres(p.torque[j], u.torque)}" if same else "")
                ax.axhline(p.torque[j] * u.torque, color=CAP, ls="--", lw=1, label=lab)
                ax.axhline(-p.torque[j] * u.torque, color=CAP, ls="--", lw=1)
            ax.set_title(f"Joint {joints[j]} (Fig. 4.{4 + j})" if joints == JOINTS else f"Joint {joints[j]}")
            ax.set_ylabel(f"τ{joints[j]} (N·m)" if u.si else f"τ'{joints[j]} = τ / (a F_nom)")
    for ax in axes:
        ax.set_xlabel("grasp angle θ (degrees)")
        ax.grid(alpha=0.3)
    _figure_legend(fig, extra=shades, ncols=3 if len(squeezes) <= 3 else 4)
    return fig


def _load_family(spec, kind, fig):
    p = spec.problem
    u = Units.of(spec)
    theta, lam, load = spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    var = kind
    if var == "alpha":
        xs = np.linspace(0, 360, 1441)
        ev = evaluate(p, theta, lam, xs, load.force, load.moment)
        scale, xlabel, fmt = 1.0, "load angle α (degrees)", (lambda v: f"{v:.2f}°")
    elif var == "force":
        xs = np.linspace(0, 4, 801)
        ev = evaluate(p, theta, lam, load.angle_deg, xs, load.moment)
        scale = u.force
        xlabel = "load magnitude F (N)" if u.si else "load magnitude F* = F / F_nom"
        fmt = u.newtons
    else:
        xs = np.linspace(-2, 2, 801)
        ev = evaluate(p, theta, lam, load.angle_deg, load.force, xs)
        scale = u.moment
        xlabel = "load moment M (N·m)" if u.si else "load moment M* = M / (r F_nom)"
        fmt = u.moment_text
    band = getattr(load_tolerance(p, theta, lam, load, (var,)), var).band
    x = xs * scale
    panels = fig.subfigures(1, 3 if ev.torques is not None else 2)
    axes = [sf.subplots() for sf in panels]
    for i in range(2):
        axes[0].plot(x, ev.friction_angles_deg[:, i], color=FINGER[i], label=f"β{i + 1} (contact {i + 1})")
        axes[1].plot(x, ev.forces[:, 2 * i] * u.force, color=FINGER[i],
                     label=f"C{i + 1}n" if u.si else f"C'{i + 1}n")
    for i in range(2):
        m = math.degrees(math.atan(p.friction[i]))
        axes[0].axhline(m, color=LIMIT, ls="--", lw=0.8, label="±arctan μ" if i == 0 else None)
        axes[0].axhline(-m, color=LIMIT, ls="--", lw=0.8)
    axes[0].set_ylim(-180, 180)
    axes[1].axhline(0, color=LIMIT, lw=0.8, label="Cn = 0 (unisense limit)")
    if p.crush is not None:
        axes[1].axhline(max(p.crush) * u.force, color=CAP, ls="--", lw=1,
                        label=f"crush limit = {u.newtons(max(p.crush))}")
    titles = ["friction angles (degrees)", "normal forces Cn (N)" if u.si else "normal forces C'n"]
    if ev.torques is not None:
        joints = p.hand.joints if p.hand is not None else JOINTS
        for j, col in zip(range(len(joints)), ("tab:blue", "tab:orange", "tab:brown", "tab:cyan", "tab:olive",
                                               "tab:pink")):
            axes[2].plot(x, ev.torques[:, j] * u.torque, color=col,
                         label=f"τ{joints[j]}" if u.si else f"τ'{joints[j]}")
        if p.torque is not None:
            tmax = max(p.torque)
            axes[2].axhline(tmax * u.torque, color=CAP, ls="--", lw=1,
                            label=("±τmax = " + u.newton_metres(tmax, u.torque)) if u.si else f"±τ'max = {tmax:g}")
            axes[2].axhline(-tmax * u.torque, color=CAP, ls="--", lw=1)
        titles.append("joint torques (N·m)" if u.si else "joint torques τ'")
    for sf, ax, ttl in zip(panels, axes, titles):
        ax.set_xlim(x[0], x[-1])
        ax.set_title(ttl, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        _shade(ax, _scaled(band, scale), label=f"tolerable {var}")
        sf.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=7)
    _label_ends(axes[0], band, scale, fmt)
    fig.suptitle(f"Grasp θ = {theta:g}°, {u.squeeze(lam)}: varying {var} (Figs. 5.1–5.18)")
    return fig


def _scaled(band, scale):
    """The intervals of ``band`` in drawn units (ends × scale), for shading."""
    from types import SimpleNamespace

    return [SimpleNamespace(lo=iv.lo * scale, hi=iv.hi * scale) for iv in band]


_LINK_NAMES = {2: ("proximal", "distal"), 3: ("proximal", "middle", "distal")}


def _colliding_links(hand, shape, t, joints) -> set:
    """(finger, "proximal"/"middle"/"distal"/"tip disc") of every link or fingertip disc in a failing clearance row."""
    if not hand.clearance:
        return set()
    m = clearance_margins(hand, shape, t, joints)
    out = set()
    for (i, side), v in zip(clearance_rows(hand), m):
        if v >= 0:
            continue
        if i == 12:  # "proximal–distal", "tip disc–middle", …: finger 1's part, then finger 2's
            s1, s2 = side.split("–")
            out |= {(1, s1), (2, s2)}
        elif side in ("proximal", "middle", "distal"):
            out.add((i, side))
        elif side == f"{TIP_DISC} palm":
            out.add((i, TIP_DISC))
        else:  # palm: a joint between links is below the palm line, both links that meet there go there
            names = _LINK_NAMES[len(hand.finger1 if i == 1 else hand.finger2)]
            if side == "palm":
                out |= {(i, names[0]), (i, names[1])}
            else:  # "palm joint j": the joint between link k and k + 1 of the finger, k = its place − 1
                k = (int(side.split()[-1]) - 1) % 3 - 1
                out |= {(i, names[k]), (i, names[k + 1])}
    return out


def _joints_past_limits(hand, joints_deg) -> list[int]:
    """Indexes (into ``hand.joints``) of the joints whose angle, as ``evaluate`` reports it, is outside
    ``hand.joint_limits_deg`` (the ``joint_limits`` rows' own test)."""
    if hand.joint_limits_deg is None:
        return []
    q = np.atleast_2d(np.asarray(joints_deg, float))[0]
    return [k for k, (v, (lo, hi)) in enumerate(zip(q, hand.joint_limits_deg)) if not lo <= v <= hi]


def _object_patch(shape, centre, tilt_deg: float):
    """The object's outline as a patch: the circle of its radius, or the ellipse of its semi-axes turned by ψ.

    Drawn from the shape's public attributes (``radius``; ``semi_axes`` along x_o, y_o), x_o at ψ from x_p
    counter-clockwise, as :func:`~grasp2f.model.grasp.palm_offsets` places the contacts.
    """
    style = dict(fill=False, lw=2, color="0.3", label="object")
    if isinstance(shape, Ellipse):
        ax_, ay_ = shape.semi_axes
        return EllipsePatch(centre, 2 * ax_, 2 * ay_, angle=tilt_deg, **style)
    return plt.Circle(centre, shape.radius, **style)


def _cone(ax, point, normal, mu, length, label):
    """The friction cone at a contact: apex at the contact, opening into the object about the inward normal
    (the thesis's Fig. 4.8), so a contact force on the object that friction holds lies inside it."""
    phi = math.degrees(math.atan2(normal[1], normal[0]))
    half = math.degrees(math.atan(mu))
    w = Wedge(tuple(point), length, phi - half, phi + half, facecolor=CONE, alpha=0.25, edgecolor=CONE, lw=1,
              label=label)
    ax.add_patch(w)


def _grasp_drawing(spec, fig):
    """The hand at the grasp, to scale: the object as it is (circle, or ellipse turned by ψ, centred at
    (e, h)), the fingers at their contacts ending in their fingertip discs, the friction cones and contact
    forces; links not clear and joints past their limits in the warning colour."""
    p, h = spec.problem, spec.problem.hand
    u = Units.of(spec)
    theta, lam, load = spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    ax = fig.subplots()
    ax.set_aspect("equal", adjustable="datalim")  # the box stays where the layout put it, beside the legend
    t = math.radians(theta)
    shape, r = p.shape, p.radius  # r: the reference length, which sizes the cones and arrows
    obj_c = (h.object_offset, h.object_height) if h is not None else (0.0, 0.0)
    ax.add_patch(_object_patch(shape, obj_c, h.tilt_deg if h is not None else 0.0))
    ev = evaluate(p, theta, lam, load.angle_deg, load.force, load.moment)
    extra: list = []  # legend entries of no one artist, after the fingers
    if h is not None:
        pts = contact_points(h, shape, t)
        n, tt = contact_frames(h, t)
        ax.plot([-h.palm_width * 0.8, h.palm_width * 0.8], [0, 0], color="k", lw=4, label="palm")
        if h.object_offset != 0.0:
            ax.axvline(0.0, color="0.55", ls=":", lw=1, zorder=1, label="palm midline (x_p = 0)")
            ax.plot(*obj_c, "+", color="0.3", ms=9, mew=1.5, zorder=4,
                    label=f"object centre, offset e = {_length(u, h.object_offset)}")
        ik = inverse_kinematics(h, shape, t)
        if np.all(ik.reachable):
            chains = chain_points(h, shape, t, ik.joints)  # per finger (k + 1, 2): base, joints, link end
            bad = _colliding_links(h, shape, t, ik.joints)
            rho, width = h.tip_radius, h.link_width
            for i in range(2):
                pts_i = chains[i]
                tip = pts_i[-1]
                ax.plot(pts_i[:, 0], pts_i[:, 1], "-o", color=FINGER[i], lw=3, ms=6,
                        label=f"finger {i + 1}", zorder=3)
                for link, a0, a1 in zip(_LINK_NAMES[len(pts_i) - 1], pts_i[:-1], pts_i[1:]):
                    hit = (i + 1, link) in bad
                    if width[i] > 0:  # the link as it is: a capsule of its width, in the warning colour if it hits
                        face = NOT_CLEAR if hit else FINGER[i]
                        ax.add_patch(Polygon(_capsule(a0, a1, 0.5 * width[i]), closed=True, zorder=2,
                                             facecolor=matplotlib.colors.to_rgba(face, 0.45 if hit else 0.2),
                                             edgecolor=face, lw=1, gid=f"link {i + 1} {link}",
                                             label="link not clear" if hit else None))
                    elif hit:  # a wide highlight under the link, the finger's colour still seen
                        ax.plot([a0[0], a1[0]], [a0[1], a1[1]], color=NOT_CLEAR, lw=10, alpha=0.45, zorder=2,
                                solid_capstyle="round", label="link not clear")
                if rho[i] > 0:  # the disc on the end of the distal link, touching the object at the contact
                    hit = (i + 1, TIP_DISC) in bad
                    ax.add_patch(plt.Circle(tuple(tip), rho[i], facecolor=matplotlib.colors.to_rgba(FINGER[i], 0.3),
                                            edgecolor=NOT_CLEAR if hit else FINGER[i], lw=2.5 if hit else 1.5,
                                            zorder=2.5, gid=f"fingertip {i + 1}"))
                    if hit:
                        extra.append(Patch(facecolor="none", edgecolor=NOT_CLEAR, lw=2.5,
                                           label="fingertip disc not clear"))
            if max(width) > 0:  # one legend entry for the capsules of both fingers
                size = (f"w = {_length(u, width[0])}" if width[0] == width[1]
                        else f"w1 = {_length(u, width[0])}, w2 = {_length(u, width[1])}")
                extra.append(Patch(facecolor="0.9", edgecolor="0.45", lw=1, label=f"links of width {size}"))
            if max(rho) > 0:  # one legend entry for both discs, in neither finger's colour
                size = (f"ρ = {_length(u, rho[0])}" if rho[0] == rho[1]
                        else f"ρ1 = {_length(u, rho[0])}, ρ2 = {_length(u, rho[1])}")
                extra.append(Patch(facecolor="0.85", edgecolor="0.45", lw=1.5, label=f"fingertip discs, {size}"))
            n1 = len(h.finger1)
            for k in _joints_past_limits(h, ev.joints_deg):  # joint k of hand.joints: its finger's base or a joint
                x, y = chains[0][k] if k < n1 else chains[1][k - n1]
                ax.plot(x, y, "o", ms=15, mfc="none", mec=NOT_CLEAR, mew=2.5, zorder=4,
                        label="joint past its limit")
        for i in range(2):
            _cone(ax, pts[i], n[i], p.friction[i], 0.6 * r, "friction cone")
        scale = 0.5 * r / max(1e-9, float(np.max(np.abs(ev.forces))))
        for i in range(2):
            ax.plot(*pts[i], "ko", ms=4, zorder=4)
            f = ev.forces[2 * i] * n[i] + ev.forces[2 * i + 1] * tt[i]
            ax.annotate("", xy=pts[i] + scale * f, xytext=pts[i],
                        arrowprops=dict(arrowstyle="->", color=CONTACT_FORCE, lw=2), zorder=5)
        ax.plot([], [], color=CONTACT_FORCE, lw=2, label="contact force on the object (to scale)")
    a = math.radians(load.angle_deg + (h.tilt_deg if h is not None else 0.0))
    ax.annotate("", xy=(obj_c[0] - 0.8 * r * math.sin(a), obj_c[1] + 0.8 * r * math.cos(a)),
                xytext=obj_c, arrowprops=dict(arrowstyle="->", color=LOAD, lw=2), zorder=5)
    load_text = f"external load, F = {u.newtons(load.force)}" if u.si else "external load (F* = 1)"
    ax.plot([], [], color=LOAD, lw=2, label=load_text)
    failing = [n for n, m in zip(ev.names, np.atleast_1d(ev.margins)) if not m >= 0]
    verdict = "holds" if bool(ev.holds) else "FAILS: " + ", ".join(failing[:3]) + (" …" if len(failing) > 3 else "")
    ax.set_title(f"Grasp θ = {theta:g}°, {u.squeeze(lam)} ({verdict})", fontsize=9)
    ax.set_xlabel(f"x_p ({u.length})")
    ax.set_ylabel(f"y_p ({u.length})")
    ax.autoscale_view()
    handles, labels = ax.get_legend_handles_labels()
    at = labels.index("finger 2") + 1 if "finger 2" in labels else len(labels)
    handles[at:at] = extra
    labels[at:at] = [hd.get_label() for hd in extra]
    keep = {lab: hd for hd, lab in zip(handles, labels)}  # each label once (a cone per contact, links)
    ax.legend(keep.values(), keep.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0),
              borderaxespad=0.0)
    ax.grid(alpha=0.3)
    return fig


def _capsule(a, b, radius: float, n: int = 24) -> np.ndarray:
    """The outline (2 n, 2) of the points within ``radius`` of the segment ab: a half circle about each end."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    base = math.atan2(d[1], d[0])
    half = np.linspace(-math.pi / 2, math.pi / 2, n)
    ends = [b + radius * np.stack([np.cos(base + half), np.sin(base + half)], -1),
            a + radius * np.stack([np.cos(base + math.pi + half), np.sin(base + math.pi + half)], -1)]
    return np.concatenate(ends)


def _length(u: Units, v: float) -> str:
    """A length as drawn: ``0.006 m`` (SI, the config's length unit) or ``0.1`` (the config's units)."""
    return f"{v:.4g} {u.length}" if u.si else f"{v:.4g}"


def _closed(v):
    """A ring's values with the first repeated at the end (α = 360°)."""
    return np.append(v, v[0])


def _envelope(spec, fig, step=ENVELOPE_STEP_DEG):
    """The tolerable load magnitudes per direction: the least and the largest F (a fast move fails below the
    least as surely as above the largest), shaded between; unbounded ones drawn at the rim."""
    p, theta, lam, load = spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    u = Units.of(spec)
    env = load_envelope(p, theta, lam, step_deg=step, moment=load.moment)
    alphas = np.array([a for a, _ in env])
    lo = np.array([min((iv.lo for iv in b), default=np.nan) for _, b in env])
    hi = np.array([max((iv.hi for iv in b), default=np.nan) for _, b in env])
    finite = hi[np.isfinite(hi)]
    top = max(float(finite.max()) if finite.size else 0.0, float(np.nanmax(lo)) if np.isfinite(lo).any() else 0.0,
              1.0)
    cap = 1.15 * top  # unbounded shown at the rim
    shown_hi = np.where(np.isinf(hi), cap, hi) * u.force
    shown_lo = lo * u.force
    ok = np.isfinite(lo)
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(1)
    ring = np.deg2rad(np.append(alphas, 360.0))
    if ok.any():
        ax.fill_between(ring, _closed(np.where(ok, shown_lo, np.nan)), _closed(np.where(ok, shown_hi, np.nan)),
                        where=_closed(ok), color="tab:blue", alpha=0.18, lw=0, label="tolerable load")
        ax.plot(ring, _closed(np.where(ok, shown_hi, np.nan)), color="tab:blue", lw=1.5,
                label="largest tolerable F" if u.si else "largest tolerable F*")
        least = "least tolerable F" if u.si else "least tolerable F*"
        if ok.any() and np.all(lo[ok] == 0.0):
            least += " (0 in every direction)"
        ax.plot(ring, _closed(np.where(ok, shown_lo, np.nan)), color="tab:orange", lw=1.5, ls="--", label=least)
    else:  # nothing to draw but the reason (a grasp the hand cannot take, or one no load keeps)
        ax.text(0.5, 0.5, "no load is tolerable in any direction", transform=ax.transAxes, ha="center",
                va="center", fontsize=9, color="tab:red", bbox=dict(fc="white", ec="tab:red"))
    if np.isinf(hi).any():
        ax.plot(ring, _closed(np.where(np.isinf(hi), cap * u.force, np.nan)), color="tab:blue", lw=3, ls=":",
                label="unbounded (drawn at the rim)")
    ax.plot([math.radians(load.angle_deg)], [load.force * u.force], "*", color="tab:red", mec="black", ms=12,
            label=f"nominal load, F = {u.newtons(load.force)}" if u.si else "nominal load (F* = 1)")
    ax.set_rmax(cap * u.force * 1.02)
    ax.set_rmin(0.0)
    ax.set_title(f"Load capacity envelope, θ = {theta:g}°, {u.squeeze(lam)}", fontsize=10)
    ax.set_xlabel("load direction α (degrees from +y_o, counter-clockwise)", fontsize=8)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.1, 1.0), borderaxespad=0.0,
              title="radius: tolerable F (N)" if u.si else "radius: tolerable F* = F / F_nom", title_fontsize=7)
    ax._grasp2f_data = (alphas, lo, hi)
    return fig


def _quality(spec, fig, n_theta=180, n_lam=61):
    from ..optimize import optimize
    from ..quality import disturbance_radius

    p, load = spec.problem, spec.load
    u = Units.of(spec)
    lam_max = spec.optimize_squeeze_max or 1.0
    th = np.linspace(0.5, 179.5, n_theta)
    lams = np.linspace(0, lam_max, n_lam)
    T, L = np.meshgrid(th, lams, indexing="ij")
    R, _ = disturbance_radius(p, T, L, load.angle_deg, load.force, load.moment)
    # the radius as the tables give it: a distance in (F*, M*) space, unitless (forces / F_nom, moments /
    # (r F_nom)); in newtons it would mix forces with moments over r
    Rshow = np.where(np.isfinite(R), R, np.nan)
    ax = fig.subplots()
    ax.set_facecolor("0.82")  # where the map has no value: the hand cannot take the grasp
    finite = Rshow[np.isfinite(Rshow)]
    top = max(float(finite.max()), 0.1) if finite.size else 1.0
    im = ax.pcolormesh(T, L * u.force, np.clip(Rshow, -top, None), shading="auto", cmap="viridis", vmin=-top,
                       vmax=top)
    fig.colorbar(im, ax=ax, label="disturbance radius (unitless, as in the tables; negative: fails, clipped)")
    boundary = dict(colors=LIMIT, linewidths=1.5)
    if finite.size and finite.max() > 0 and finite.min() < 0:
        cs = ax.contour(T, L * u.force, Rshow, levels=[0.0], **boundary)
        cs.set_path_effects(HALO)
        ax.plot([], [], color=LIMIT, lw=1.5, path_effects=HALO, label="feasible region boundary (radius 0)")
    extra = [Patch(facecolor="0.82", edgecolor="0.4", label="no value: the hand cannot take the grasp")
             ] if not np.isfinite(R).all() else []
    best = optimize(p, "disturbance_radius", load, squeeze_max=lam_max).best
    if best is not None:
        ax.plot(best.angle_deg, best.squeeze * u.force, "*", color="tab:red", mec="black", ms=14,
                label=f"optimum θ = {best.angle_deg:.2f}°, {u.squeeze(best.squeeze, 3)}")
    if spec.grasp_angle_deg is not None and spec.grasp_squeeze is not None:
        ax.plot(spec.grasp_angle_deg, spec.grasp_squeeze * u.force, "x", color=LIMIT, mew=2, ms=10,
                path_effects=HALO, label="candidate grasp")
    elif spec.grasp_angle_deg is not None:  # [grasp] angle_deg alone: the candidate θ, at every λ'
        ax.axvline(spec.grasp_angle_deg, color=LIMIT, ls="--", lw=1.2, path_effects=HALO,
                   label=f"candidate θ = {spec.grasp_angle_deg:g}°")
    ax.set_xlim(th[0], th[-1])
    ax.set_ylim(0, lam_max * u.force)
    ax.set_xlabel("grasp angle θ (degrees)")
    ax.set_ylabel("squeeze λ (N)" if u.si else "squeeze λ' = λ / F_nom")
    ax.set_title("Disturbance radius over (θ, λ)" if u.si else "Disturbance radius over (θ, λ')")
    handles = ax.get_legend_handles_labels()[0] + extra
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center", ncols=2, fontsize=7)
    ax._grasp2f_data = (T, L, R)
    return fig


def make_figure(spec, kind: str, squeezes=None, size=(10.0, 5.0), title: str | None = None):
    """Build the figure of ``kind`` (one of :data:`KINDS`) for a Spec."""
    if kind == "torque" and spec.problem.hand is None:  # a config problem: error: FILE: hand: …
        raise ConfigError(spec.source, [ConfigProblem(
            "hand", "required by the torque plot (joint torques depend on the finger pose): add a [hand] "
                    "section (palm_width, object_height, finger1, finger2)")])
    fig = plt.figure(figsize=size, layout="constrained")
    squeezes = list(squeezes or spec.feasible_squeezes)
    if kind in ("friction", "normal", "torque"):
        _theta_family(spec, squeezes, kind, fig)
    elif kind in ("alpha", "force", "moment"):
        _load_family(spec, kind, fig)
    elif kind == "grasp":
        _grasp_drawing(spec, fig)
    elif kind == "envelope":
        _envelope(spec, fig)
    elif kind == "quality":
        _quality(spec, fig)
    elif kind == "motion":
        __import__("grasp2f.cli.plots_motion", fromlist=["motion_figure"]).motion_figure(spec, fig)
    else:
        raise ModelError(f"unknown plot kind {kind!r}: use one of {', '.join(KINDS)}")
    if title:
        fig.suptitle(title)
    return fig


def save_figure(fig, path: str, dpi: int = 150) -> None:
    """Write atomically (:func:`grasp2f.files.atomic_write`); the format from the suffix."""
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower()
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))
    finally:
        plt.close(fig)
