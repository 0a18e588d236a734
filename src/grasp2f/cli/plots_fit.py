"""The ``fit`` figure: the feasible region in (object size, grasp angle θ).

At each of ``n_sizes`` sizes (geometric over the scanned range) and ``n_theta`` grasp angles, a cell is
filled where some squeeze λ' ∈ [0, λ'max] holds there (:func:`~grasp2f.squeeze_range`, exact at each
grid point, on the problem of :func:`~grasp2f.fit.problem_at_size`).  The ends of the sets found by
:func:`~grasp2f.fit.fit_sizes` are dashed vertical lines (the grasp that holds there a cross), and the
best grasps at sizes inside the sets are dots.  The picture is a sampled view; the ends are the exact ones.

Renderer layer: matplotlib is imported inside the functions (Agg, headless), only when a figure is drawn.
"""

from __future__ import annotations

__all__ = ["fit_region", "make_fit_figure"]

import numpy as np


def fit_region(spec, res, n_sizes: int = 160, n_theta: int = 360):
    """(sizes (n_sizes,), θ (n_theta,), holds (n_theta, n_sizes)) of the region drawn."""
    from ..errors import ModelError
    from ..fit import problem_at_size
    from ..squeeze import squeeze_range

    lo, hi = res.size_range
    sizes = np.geomspace(lo, hi, n_sizes)
    theta = np.linspace(0.0, 180.0, n_theta + 2)[1:-1]
    holds = np.zeros((n_theta, n_sizes), bool)
    for k, s in enumerate(sizes):
        try:
            p, ld = problem_at_size(spec.problem, spec.load, float(s), height=res.height, scale_load=res.scale_load)
        except ModelError:
            continue  # the object would reach the palm: no grasp
        a, _ = squeeze_range(p, theta, ld.angle_deg, ld.force, ld.moment, squeeze_max=res.squeeze_max)
        holds[:, k] = ~np.isnan(a)
    return sizes, theta, holds


def make_fit_figure(spec, res, size=(10.0, 5.0)):
    """The figure of a :class:`~grasp2f.fit.FitResult` for a Spec."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    sizes, theta, holds = fit_region(spec, res)
    fig = plt.figure(figsize=size, layout="constrained")
    ax = fig.add_subplot()
    edges = np.sqrt(sizes[1:] * sizes[:-1])
    xe = np.concatenate([[sizes[0] ** 2 / edges[0]], edges, [sizes[-1] ** 2 / edges[-1]]])
    te = np.concatenate([[0.0], 0.5 * (theta[1:] + theta[:-1]), [180.0]])
    ax.pcolormesh(xe, te, holds.astype(float), cmap="Greens", vmin=0.0, vmax=1.6, shading="flat")
    handles = [Patch(color=plt.get_cmap("Greens")(1 / 1.6), label="some squeeze holds")]
    first = True
    for iv in res.intervals:
        for e in (iv.lo, iv.hi):
            if e.size is None:
                continue
            ax.axvline(e.size, color="black", ls="--", lw=1.0, label="end of a set" if first else None)
            if e.angle_deg is not None:
                ax.plot([e.size], [e.angle_deg], "x", color="tab:red", ms=8, mew=2,
                        label="grasp at the end" if first else None)
            first = False
    best = [g for g in res.best if g.angle_deg is not None]
    if best:
        ax.plot([g.size for g in best], [g.angle_deg for g in best], "o", color="tab:blue",
                label=f"best by {res.index}")
    ax.set_xscale("log")
    ax.set_ylim(0.0, 180.0)
    ax.set_xlim(xe[0], xe[-1])
    unit = " (× configured semi-axes)" if res.kind == "scale" else (" (m)" if spec.is_si else "")
    ax.set_xlabel(("object scale k" if res.kind == "scale" else "object radius r") + unit)
    ax.set_ylabel("grasp angle θ (°)")
    how = "gap above the palm kept" if res.height == "gap" else "centre height kept"
    load = "load ∝ size²" if res.scale_load else "load as configured"
    ax.set_title(f"Where some grasp holds — {how}, {load}")
    h, _ = ax.get_legend_handles_labels()
    fig.legend(handles=[*handles, *h], loc="outside lower center", ncols=4, fontsize=8)
    return fig
