"""Figures of the thesis (Figs. 4.1–5.18), exact, and the ones it could not draw.

Renderer layer: imports matplotlib (Agg, headless) and is imported only by
``grasp2f plot``.  Every function returns a matplotlib Figure whose line data
are the numeric core's values, so tests can check them.
"""

from __future__ import annotations

__all__ = ["KINDS", "make_figure", "save_figure"]

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..errors import ConfigError, ConfigProblem, ModelError
from ..evaluate import evaluate
from ..feasible import feasible_angles
from ..files import atomic_write
from ..model.clearance import CLEARANCE_ROWS, clearance_margins, link_points
from ..model.grasp import contact_forces, contact_frames, contact_points, friction_angles, load_vector
from ..model.hand import JOINTS
from ..model.kinematics import inverse_kinematics
from ..names import PLOT_KINDS
from ..tolerance import load_envelope, load_tolerance

KINDS = PLOT_KINDS
THETA = np.linspace(0.25, 179.75, 1437)


def _shade(ax, band, color="tab:green", label="feasible"):
    for n, iv in enumerate(band):
        lo, hi = iv.lo, iv.hi
        if not math.isfinite(lo):
            lo = ax.get_xlim()[0]
        if not math.isfinite(hi):
            hi = ax.get_xlim()[1]
        ax.axvspan(lo, max(hi, lo + 1e-9), color=color, alpha=0.12, lw=0, label=label if n == 0 else None)


def _label_ends(ax, band, fmt):
    y = ax.get_ylim()[1]
    for iv in band:
        for x, b in ((iv.lo, iv.lo_binding), (iv.hi, iv.hi_binding)):
            if b and math.isfinite(x):
                ax.axvline(x, color="tab:green", lw=0.8, ls=":")
                ax.annotate(f"{fmt(x)}\n{', '.join(b)}", (x, y), xytext=(2, -4), textcoords="offset points",
                            fontsize=7, va="top", ha="left", rotation=90, color="darkgreen")


def _theta_family(spec, squeezes, kind, fig):
    p = spec.problem
    t = np.deg2rad(THETA)
    load = spec.load
    mu_lim = [math.degrees(math.atan(m)) for m in p.friction]
    if kind == "friction":
        axes = fig.subplots(1, 2, sharey=True)
    elif kind == "normal":
        axes = fig.subplots(1, 2, sharey=True)
    else:
        axes = fig.subplots(2, 2, sharex=True).ravel()
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for n, lam in enumerate(squeezes):
        col = colors[n % len(colors)]
        q = load_vector(lam, load.angle_deg, load.force, load.moment)
        C = contact_forces(t, q)
        feas = feasible_angles(p, lam, load).feasible
        if kind == "friction":
            beta = friction_angles(C)
            for i, ax in enumerate(axes):
                ax.plot(THETA, beta[:, i], color=col, label=f"λ' = {lam:g}")
        elif kind == "normal":
            for i, ax in enumerate(axes):
                ax.plot(THETA, C[:, 2 * i], color=col, label=f"λ' = {lam:g}")
        else:
            ev = evaluate(p, THETA, lam, load.angle_deg, load.force, load.moment)
            assert ev.torques is not None  # kind "torque" needs a hand (checked by make_figure)
            for j, ax in enumerate(axes):
                ax.plot(THETA, ev.torques[:, j], color=col, label=f"λ' = {lam:g}")
        for ax in axes:
            ax.set_xlim(0, 180)
            for iv in feas:
                ax.axvspan(iv.lo, max(iv.hi, iv.lo + 0.05), color=col, alpha=0.08, lw=0)
    if kind == "friction":
        for i, ax in enumerate(axes):
            ax.axhline(mu_lim[i], color="k", ls="--", lw=1, label=f"±arctan μ{i + 1}")
            ax.axhline(-mu_lim[i], color="k", ls="--", lw=1)
            ax.set_ylim(-180, 180)
            ax.set_title(f"Friction angle at fingertip {i + 1} (Fig. 4.{i + 1})")
            ax.set_ylabel(f"β{i + 1} (degrees)")
    elif kind == "normal":
        for i, ax in enumerate(axes):
            ax.axhline(0, color="k", lw=0.8, label="unisense C'n = 0")
            if p.crush is not None:
                ax.axhline(p.crush[i], color="tab:red", ls="--", lw=1, label=f"crush C'n,max = {p.crush[i]:g}")
            ax.set_title(f"Normal force at contact {i + 1} (Fig. 4.3)")
            ax.set_ylabel(f"C'{i + 1}n = C{i + 1}n / F_nom")
            lim = 3 * max(1.0, *(p.crush or (1.0,)))
            ax.set_ylim(-lim, lim)
    else:
        for j, ax in enumerate(axes):
            if p.torque is not None:
                ax.axhline(p.torque[j], color="tab:red", ls="--", lw=1, label="±τ'max")
                ax.axhline(-p.torque[j], color="tab:red", ls="--", lw=1)
            ax.set_title(f"Joint {JOINTS[j]} (Fig. 4.{4 + j})")
            ax.set_ylabel(f"τ'{JOINTS[j]} = τ / (a F_nom)")
    for ax in axes:
        ax.set_xlabel("grasp angle θ (degrees)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")
    return fig


def _load_family(spec, kind, fig):
    p = spec.problem
    theta, lam, load = spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    var = kind
    if var == "alpha":
        xs = np.linspace(0, 360, 1441)
        ev = evaluate(p, theta, lam, xs, load.force, load.moment)
        xlabel, fmt = "load angle α (degrees)", (lambda v: f"{v:.2f}°")
    elif var == "force":
        xs = np.linspace(0, 4, 801)
        ev = evaluate(p, theta, lam, load.angle_deg, xs, load.moment)
        xlabel, fmt = "load magnitude F* = F / F_nom", (lambda v: f"{v:.4g}")
    else:
        xs = np.linspace(-2, 2, 801)
        ev = evaluate(p, theta, lam, load.angle_deg, load.force, xs)
        xlabel, fmt = "load moment M* = M / (r F_nom)", (lambda v: f"{v:.4g}")
    band = getattr(load_tolerance(p, theta, lam, load, (var,)), var).band
    axes = fig.subplots(1, 3)
    for i in range(2):
        axes[0].plot(xs, ev.friction_angles_deg[:, i], label=f"β{i + 1}")
        axes[1].plot(xs, ev.forces[:, 2 * i], label=f"C'{i + 1}n")
    for i in range(2):
        m = math.degrees(math.atan(p.friction[i]))
        axes[0].axhline(m, color="k", ls="--", lw=0.8, label="±arctan μ" if i == 0 else None)
        axes[0].axhline(-m, color="k", ls="--", lw=0.8)
    axes[0].set_ylim(-180, 180)
    axes[1].axhline(0, color="k", lw=0.8)
    if p.crush is not None:
        axes[1].axhline(max(p.crush), color="tab:red", ls="--", lw=1, label="crush limit")
    if ev.torques is not None:
        for j in range(4):
            axes[2].plot(xs, ev.torques[:, j], label=f"τ'{JOINTS[j]}")
        if p.torque is not None:
            axes[2].axhline(max(p.torque), color="tab:red", ls="--", lw=1, label="±τ'max")
            axes[2].axhline(-max(p.torque), color="tab:red", ls="--", lw=1)
    titles = ("friction angles (degrees)", "normal forces C'n", "joint torques τ'")
    for ax, ttl in zip(axes, titles):
        ax.set_xlim(xs[0], xs[-1])
        ax.set_title(ttl)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        _shade(ax, band, label="tolerable band")
        ax.legend(fontsize=7, loc="best")
    _label_ends(axes[0], band, fmt)
    fig.suptitle(f"Grasp θ = {theta:g}°, λ' = {lam:g}: varying {var} (Figs. 5.1–5.18)")
    return fig


_WARN = "crimson"


def _colliding_links(hand, radius, t, joints) -> set:
    """(finger, "proximal"/"distal") of every link in a failing clearance row."""
    if not hand.clearance:
        return set()
    m = clearance_margins(hand, radius, t, joints)
    out = set()
    for (i, side), v in zip(CLEARANCE_ROWS, m):
        if v >= 0:
            continue
        if i == 12:
            s1, s2 = side.split("–")
            out |= {(1, s1), (2, s2)}
        elif side in ("proximal", "distal"):
            out.add((i, side))
        else:  # palm: the middle joint is below the palm line, both links of the finger go there
            out |= {(i, "proximal"), (i, "distal")}
    return out


def _grasp_drawing(spec, fig):
    p, h = spec.problem, spec.problem.hand
    theta, lam, load = spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    ax = fig.subplots()
    ax.set_aspect("equal")
    t = math.radians(theta)
    obj_c = (0.0, h.object_height) if h is not None else (0.0, 0.0)
    ax.add_patch(plt.Circle(obj_c, p.radius, fill=False, lw=2, color="0.3", label="object"))
    ev = evaluate(p, theta, lam, load.angle_deg, load.force, load.moment)
    if h is not None:
        pts = contact_points(h, p.radius, t)
        n, tt = contact_frames(h, t)
        ax.plot([-h.palm_width * 0.8, h.palm_width * 0.8], [0, 0], color="k", lw=4, label="palm")
        ik = inverse_kinematics(h, p.radius, t)
        if np.all(ik.reachable):
            pts3 = link_points(h, p.radius, t, ik.joints)  # (2, 3, 2): base, middle joint, tip
            bad = _colliding_links(h, p.radius, t, ik.joints)
            for i in range(2):
                b, k, tip = pts3[i]
                ax.plot([b[0], k[0], tip[0]], [b[1], k[1], tip[1]], "-o", lw=3, ms=6, label=f"finger {i + 1}")
                for link, (u, v) in (("proximal", (b, k)), ("distal", (k, tip))):
                    if (i + 1, link) in bad:
                        ax.plot([u[0], v[0]], [u[1], v[1]], color=_WARN, lw=5, ls="--", zorder=5,
                                label="not clear" if not any(lab == "not clear" for lab in
                                                             ax.get_legend_handles_labels()[1]) else None)
        scale = 0.5 * p.radius / max(1e-9, float(np.max(np.abs(ev.forces))))
        for i in range(2):
            ax.plot(*pts[i], "ko", ms=5)
            mu = p.friction[i]
            for sgn in (1, -1):
                e = (n[i] + sgn * mu * tt[i]) / math.sqrt(1 + mu * mu)
                ax.plot([pts[i][0], pts[i][0] - 0.6 * p.radius * e[0]], [pts[i][1], pts[i][1] - 0.6 * p.radius * e[1]],
                        color="tab:orange", lw=1, label="friction cone" if i == 0 and sgn == 1 else None)
            f = ev.forces[2 * i] * n[i] + ev.forces[2 * i + 1] * tt[i]
            ax.annotate("", xy=pts[i] + scale * f, xytext=pts[i],
                        arrowprops=dict(arrowstyle="->", color="tab:red", lw=2))
        ax.plot([], [], color="tab:red", lw=2, label="contact force (on object)")
    a = math.radians(load.angle_deg + (h.tilt_deg if h is not None else 0.0))
    ax.annotate("", xy=(obj_c[0] - 0.8 * p.radius * math.sin(a), obj_c[1] + 0.8 * p.radius * math.cos(a)), xytext=obj_c,
                arrowprops=dict(arrowstyle="->", color="tab:blue", lw=2))
    ax.plot([], [], color="tab:blue", lw=2, label="external load")
    failing = [n for n, m in zip(ev.names, np.atleast_1d(ev.margins)) if not m >= 0]
    verdict = "holds" if bool(ev.holds) else "FAILS: " + ", ".join(failing[:3]) + (" …" if len(failing) > 3 else "")
    ax.set_title(f"Grasp θ = {theta:g}°, λ' = {lam:g} ({verdict})", fontsize=9)
    ax.set_xlabel("x_p (length units)")
    ax.set_ylabel("y_p (length units)")
    ax.autoscale_view()
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    return fig


def _envelope(spec, fig, step=2.0):
    p, theta, lam, load = spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load
    env = load_envelope(p, theta, lam, step_deg=step, moment=load.moment)
    alphas = np.array([a for a, _ in env])
    fmax = np.array([max((iv.hi for iv in b), default=0.0) for _, b in env])
    cap = 4.0 * max(1.0, float(np.nanmax(np.where(np.isfinite(fmax), fmax, 0.0))))
    shown = np.where(np.isfinite(fmax), fmax, cap)
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(1)
    ax.plot(np.deg2rad(np.append(alphas, 360.0)), np.append(shown, shown[0]), color="tab:blue",
            label="max tolerable F*")
    ax.fill(np.deg2rad(alphas), shown, color="tab:blue", alpha=0.15)
    ax.plot([math.radians(load.angle_deg)], [1.0], "r*", ms=12, label="nominal load (F* = 1)")
    ax.set_title(f"Load capacity envelope, θ = {theta:g}°, λ' = {lam:g} (α from +y_o, counter-clockwise)")
    ax.set_xlabel("load direction α (degrees)")
    ax.text(math.radians(100), ax.get_rmax() * 1.08, "radius: tolerable F* = F / F_nom (unbounded shown at the rim)",
            fontsize=7, ha="center")
    ax.legend(fontsize=7, loc="lower left")
    ax._grasp2f_data = (alphas, fmax)
    return fig


def _quality(spec, fig, n_theta=180, n_lam=61):
    from ..optimize import optimize
    from ..quality import disturbance_radius

    p, load = spec.problem, spec.load
    lam_max = spec.optimize_squeeze_max or 1.0
    th = np.linspace(0.5, 179.5, n_theta)
    lams = np.linspace(0, lam_max, n_lam)
    T, L = np.meshgrid(th, lams, indexing="ij")
    R, _ = disturbance_radius(p, T, L, load.angle_deg, load.force, load.moment)
    Rshow = np.where(np.isfinite(R), R, np.nan)
    ax = fig.subplots()
    top = max(float(np.nanmax(Rshow)), 0.1) if np.isfinite(np.nanmax(Rshow)) else 1.0
    im = ax.pcolormesh(T, L, np.clip(Rshow, -top, None), shading="auto", cmap="viridis", vmin=-top, vmax=top)
    fig.colorbar(im, ax=ax, label="disturbance radius (F_nom units; negative: fails, clipped)")
    if np.nanmax(Rshow) > 0 and np.nanmin(Rshow) < 0:
        ax.contour(T, L, Rshow, levels=[0.0], colors="w", linewidths=1.5)
    ax.plot([], [], color="w", lw=1.5, label="feasible region boundary")
    best = optimize(p, "disturbance_radius", load, squeeze_max=lam_max).best
    if best is not None:
        ax.plot(best.angle_deg, best.squeeze, "r*", ms=14,
                label=f"optimum θ = {best.angle_deg:.2f}°, λ' = {best.squeeze:.3f}")
    if spec.grasp_angle_deg is not None and spec.grasp_squeeze is not None:
        ax.plot(spec.grasp_angle_deg, spec.grasp_squeeze, "wx", ms=10, label="candidate grasp")
    elif spec.grasp_angle_deg is not None:  # [grasp] angle_deg alone: the candidate θ, at every λ'
        ax.axvline(spec.grasp_angle_deg, color="w", ls="--", lw=1.2, label=f"candidate θ = {spec.grasp_angle_deg:g}°")
    ax.set_xlabel("grasp angle θ (degrees)")
    ax.set_ylabel("squeeze λ' = λ / F_nom")
    ax.set_title("Disturbance radius over (θ, λ')")
    ax.legend(fontsize=7, loc="upper left")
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
