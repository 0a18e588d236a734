"""The ``motion`` figure: loads along a trajectory against what the grasp tolerates.

Four panels over time t: the load direction α, magnitude F* and moment M* of
every sample (lines), each against its tolerable band at that instant with
the other two load variables as they are there (shaded, exact:
:func:`~grasp2f.load_tolerance` at up to ``band_points`` evenly spaced
samples); and the exact feasible squeeze interval of every sample (shaded)
against the chosen squeeze and the constant-squeeze window.  Samples where the
grasp fails are marked red.  Where a line leaves its shaded band, the grasp
fails.

Renderer layer: matplotlib is imported inside the functions (Agg, headless).
Every line's data are the numeric core's values, so tests can check them.

Any finite numbers are drawn: an axis whose values reach 1e100 (a trajectory
at t = 1e308 s, a load of 1e300 m g) shows them in units of a power of ten,
named in its label (``t (×1e308 s)``), because matplotlib's tick and margin
arithmetic overflows near the largest float.
"""

from __future__ import annotations

__all__ = ["motion_figure", "make_motion_figure"]

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from ..errors import ModelError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..config import Spec
    from ..motion import MotionBlock, MotionResult

Band: TypeAlias = list[list[float | None]]
"""One sample's tolerable intervals ``[[lo, hi], ...]`` (None: unbounded), as :meth:`IntervalSet.as_lists`."""


def _fig(size: tuple[float, float]) -> Figure:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.figure(figsize=size, layout="constrained")


BIG = 1e100
"""Axis values from this magnitude on are drawn in units of a power of ten (see :func:`decade`)."""


def decade(values: np.ndarray, factor: float = 1.0) -> tuple[np.ndarray, int]:
    """(values × factor as drawn, e): divided by 10^e when their finite magnitudes reach :data:`BIG`, else e = 0.

    The product is never formed when it would overflow: ``values / 10^a × (factor / 10^(e − a))``.
    Non-finite values (an unbounded squeeze, a missing one) stay inf and nan.
    """
    v = np.asarray(values, float)
    finite = np.abs(v[np.isfinite(v)])
    top = float(finite.max()) if finite.size else 0.0
    if top == 0.0 or math.log10(top) + math.log10(factor) < math.log10(BIG):
        return v * factor, 0
    a = math.floor(math.log10(top))
    e = math.floor(math.log10(top) + math.log10(factor))
    return v / 10.0 ** a * (factor / 10.0 ** (e - a)), e


def _in(label: str, unit: str, e: int) -> str:
    """An axis label with its unit, scaled by 10^e when e ≠ 0: ``t (s)``, ``t (×1e308 s)``."""
    scale = f"×1e{e}" if e else ""
    inner = " ".join(x for x in (scale, unit) if x)
    return f"{label} ({inner})" if inner else label


def motion_figure(spec: Spec, fig: Figure, result: MotionResult | None = None, *,
                  band_points: int = 300) -> list[Axes]:
    """Draw the motion panels of ``result`` (a :class:`~grasp2f.motion.MotionResult`) into ``fig``.

    Parameters
    ----------
    spec : Spec
        The config (SI, for the squeeze in N).
    fig : matplotlib Figure
    result : MotionResult
        With per-sample results kept (``keep_samples=True``).  None: there is
        no trajectory to draw (``grasp2f plot CONFIG motion``): a ModelError
        that says how to make this figure.
    band_points : int
        Samples (evenly spaced) at which the tolerable bands are computed.

    Returns
    -------
    list of Axes
        α, F*, M*, squeeze.
    """
    if result is None:
        raise ModelError("the motion plot needs a trajectory: run `grasp2f motion CONFIG TRAJECTORY --plot FILE`")
    s = result.sample_arrays()
    axes = fig.subplots(4, 1, sharex=True)
    n = len(s.t)
    idx = np.unique(np.linspace(0, n - 1, min(n, max(2, int(band_points)))).round().astype(int))
    t, t_e = decade(s.t)
    k_force = spec.force_N(1.0) if spec.is_si else 1.0
    _load_panels(list(axes[:3]), t, s, idx, _tolerance_bands(spec, result, s, idx),
                 (k_force, spec.moment_Nm(1.0)) if spec.is_si else None)
    _squeeze_panel(axes[3], spec, result, t, s, k_force)
    axes[3].set_xlabel(_in("t", "s", t_e))
    sq = spec.force_N(result.squeeze) if spec.is_si else result.squeeze
    axes[0].set_title(f"θ = {result.angle_deg:g}°, squeeze {sq:.4g}"
                      f"{' N' if spec.is_si else ''}: {_verdict(result)}; {_speed(result)}", fontsize=9, loc="left")
    return list(axes)


def _tolerance_bands(spec: Spec, result: MotionResult, s: MotionBlock, idx: np.ndarray) -> dict[str, list[Band]]:
    """Per load variable, the exact tolerable band (:func:`~grasp2f.load_tolerance`) at each sample in ``idx``
    (all samples certified together: :func:`~grasp2f.load_tolerances`)."""
    from ..problem import Load
    from ..tolerance import load_tolerances

    bands: dict[str, list[Band]] = {"alpha": [], "force": [], "moment": []}
    loads = [Load(float(s.alpha_deg[j]), float(s.force[j]), float(s.moment[j])) for j in idx]
    for tol in load_tolerances(spec.problem, result.angle_deg, result.squeeze, loads):
        for var in bands:
            bands[var].append(getattr(tol, var).band.as_lists())
    return bands


def _load_panels(axes: list[Axes], t: np.ndarray, s: MotionBlock, idx: np.ndarray,
                 bands: dict[str, list[Band]], si: tuple[float, float] | None = None) -> None:
    """α, F* and M* of every sample (at the drawn times ``t``) against their tolerable bands; failures in red.

    ``si``: (N per F*, N·m per M*) of an SI config: the F* and M* panels get a right-hand axis in N and N·m
    (the lines keep the samples' F* and M*, as the motion result holds them).
    The legend stands outside the panels, on the right of the first.
    """
    fail = ~s.holds
    series = (("alpha", s.alpha_deg, "α", "°", (0.0, 360.0)),
              ("force", s.force, "F* = F/(m g)", "", None),
              ("moment", s.moment, "M* = M/(r m g)", "", None))
    for ax, (var, values, label, unit, dom) in zip(axes, series):
        y, e = (values, 0) if dom else decade(values)
        _band_fill(ax, t[idx], _scaled_bands(bands[var], e), y, dom)
        ax.plot(t, y, color="tab:blue", lw=1.2, label="load at t")
        if fail.any():
            ax.plot(t[fail], y[fail], ".", color="tab:red", ms=2, label="fails")
        ax.set_ylabel(_in(label, unit, e))
        if si is not None and not dom and e == 0:  # (values past 1e100 keep the one, scaled, axis)
            k = si[0] if var == "force" else si[1]
            sec = ax.secondary_yaxis("right", functions=_times(k))
            sec.set_ylabel("F (N)" if var == "force" else "M (N·m)")
    axes[0].set_ylim(0, 360)
    axes[0].set_yticks([0, 90, 180, 270, 360])
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)


def _squeeze_panel(ax: Axes, spec: Spec, result: MotionResult, t: np.ndarray, s: MotionBlock,
                   k_force: float) -> None:
    """Each sample's feasible squeeze interval, the chosen squeeze and the constant-squeeze window."""
    n = len(s.squeeze_lo)
    w = result.squeeze_window
    # one scale for everything on this axis: the intervals, the chosen squeeze and the window
    allv, e = decade(np.concatenate([s.squeeze_lo, s.squeeze_hi, [result.squeeze],
                                     [np.nan, np.nan] if w is None else [w[0], w[1]]]), k_force)
    lo, hi, chosen, (w0, w1) = allv[:n], allv[n:2 * n], float(allv[2 * n]), allv[2 * n + 1:]
    finite_hi = np.where(np.isfinite(hi), hi, np.nan)
    top = float(np.nanmax(np.concatenate([finite_hi, lo, [chosen]])))  # the chosen squeeze is always finite
    top = 1.2 * top if top > 0 else 1.0
    ax.fill_between(t, np.where(np.isnan(lo), np.nan, lo), np.where(np.isinf(hi), top, np.minimum(hi, top)),
                    color="tab:green", alpha=0.2, lw=0, label="feasible squeeze at t")
    ax.axhline(chosen, color="black", lw=1.2, label="chosen squeeze")
    if w is not None:
        ax.axhline(w0, color="tab:green", ls="--", lw=0.9, label="constant-squeeze window")
        if math.isfinite(w1):
            ax.axhline(w1, color="tab:green", ls="--", lw=0.9)
    none = np.isnan(lo)
    if none.any():
        ax.plot(t[none], np.zeros(int(none.sum())), "|", color="tab:red", ms=6, label="no squeeze holds")
    ax.set_ylim(0, top)
    ax.set_ylabel(_in("squeeze", "N", e) if spec.is_si else _in("squeeze λ'", "", e))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)


def _times(k: float) -> tuple[Callable[[Any], Any], Callable[[Any], Any]]:
    """(× k, ÷ k): a secondary axis's forward and inverse maps."""
    def forward(v: Any) -> Any:
        return v * k

    def inverse(v: Any) -> Any:
        return v / k

    return forward, inverse


def _verdict(result: MotionResult) -> str:
    return "holds at every sample" if result.holds else f"fails at {result.failures} of {result.samples} samples"


def _speed(result: MotionResult) -> str:
    """How much faster the move could run, and what limits it."""
    sf = result.speed_factor
    if sf is None:
        return "no speed limit"
    if not result.static_holds:
        return "fails with the inertial loads removed"
    limit = result.accel_limit
    where = "" if limit is None else f" ({limit[1]} at t = {limit[0]:.3g} s)"
    return f"speed factor {sf:.3g}×{where}"


def _scaled_bands(bands: list[Band], e: int) -> list[Band]:
    """The bands in the axis's units of 10^e (None, unbounded, stays None)."""
    if e == 0:
        return bands
    d = 10.0 ** e  # e ≤ 308: the exponent of a finite float
    return [[[None if v is None else v / d for v in iv] for iv in b] for b in bands]


def _band_fill(ax: Axes, tb: np.ndarray, bands: list[Band], y: np.ndarray, dom: tuple[float, float] | None) -> None:
    """Shade the union of each sample's tolerable intervals (stepwise between band samples).

    ``y`` is the drawn line (magnitudes below :data:`BIG`); band ends far beyond the view are drawn at its
    edge, so no coordinate the renderer transforms comes near the largest float.
    """
    finite = y[np.isfinite(y)]
    span = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    pad = max(1.0, span[1] - span[0])
    if dom:
        view = dom
    else:
        edges = np.array([v for b in bands for iv in b for v in iv if v is not None], float)
        reach = 2.0 * max(1.0, float(np.max(np.abs(span))))
        y_lo = min(span[0], float(edges.min()) if edges.size else span[0])
        y_hi = max(span[1], float(edges.max()) if edges.size else span[1])
        y_lo, y_hi = max(y_lo, span[0] - reach), min(y_hi, span[1] + reach)
        margin = 0.05 * max(y_hi - y_lo, 1e-9)
        view = (y_lo - margin, y_hi + margin)
        ax.set_ylim(*view)
    lo_default = dom[0] if dom else span[0] - pad
    hi_default = dom[1] if dom else span[1] + pad
    clip = (min(view[0], lo_default) - pad, max(view[1], hi_default) + pad)
    width = max(1, max((len(b) for b in bands), default=0))
    for k in range(width):
        lo = np.array([b[k][0] if k < len(b) and b[k][0] is not None else (lo_default if k < len(b) else np.nan)
                       for b in bands], float)
        hi = np.array([b[k][1] if k < len(b) and b[k][1] is not None else (hi_default if k < len(b) else np.nan)
                       for b in bands], float)
        ax.fill_between(tb, np.clip(lo, *clip), np.clip(hi, *clip), step="mid", color="tab:green", alpha=0.18,
                        lw=0, label="tolerable at t" if k == 0 else None)


def make_motion_figure(spec: Spec, result: MotionResult, size: tuple[float, float] = (10.0, 8.0),
                       title: str | None = None) -> Figure:
    """A new Figure with :func:`motion_figure` drawn in it."""
    fig = _fig(size)
    motion_figure(spec, fig, result)
    if title:
        fig.suptitle(title)
    return fig
