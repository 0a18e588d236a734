"""``grasp2f fit``: which object sizes the hand can hold — the command, its JSON document and its tables.

The numbers are :func:`grasp2f.fit.fit_sizes`'s; this module reads the options and renders the result:
``grasp2f.fit/1`` JSON, rich tables, CSV, and (``--plot FILE``) the feasible region in (size, θ)
drawn by :mod:`.plots_fit`.  Sizes are in the config's length unit (metres in an SI config) for a circle's
radius, or a plain scale of the configured semi-axes for an ellipse.
"""

from __future__ import annotations

__all__ = ["FIT_SCHEMA", "fit", "fit_doc", "fit_tables"]

import math
from pathlib import Path
from typing import Annotated

import typer

from .app import app
from .commands import TABLES, ConfigsArg, LoadAngleOpt, MomentOpt, SqueezeMaxOpt, output_options
from .runner import Out, Output, grasp_overrides, run, squeeze_max_of

FIT_SCHEMA = "grasp2f.fit/1"


def _num(v):
    return None if v is None or not math.isfinite(v) else float(v)


def _size_unit(spec, res) -> str:
    if res.kind == "scale":
        return "× semi-axes"
    return "m" if spec.is_si else ""


def _axes(spec, k: float | None):
    if k is None or spec.problem.semi_axes is None:
        return None
    ax, ay = spec.problem.semi_axes
    return [ax * k, ay * k]


def _end_doc(spec, e) -> dict:
    d: dict = {"size": _num(e.size), "reason": e.reason, "binding": list(e.binding),
               "fails_outside": list(e.fails_outside), "outside": _num(e.outside),
               "grasp": None if e.angle_deg is None or e.size is None else
               {"angle_deg": e.angle_deg, "squeeze": e.squeeze}}
    if spec.problem.semi_axes is not None:
        d["semi_axes"] = _axes(spec, e.size)
    if spec.is_si and d["grasp"] is not None and e.squeeze is not None:
        d["grasp"]["squeeze_N"] = spec.force_N(e.squeeze)
    return d


def fit_doc(spec, res) -> dict:
    """``grasp2f.fit/1``: ``sizes`` ([lo, hi], null for no end in the scanned range) and each end's reason."""
    ld = res.load
    doc: dict = {"schema": FIT_SCHEMA, "source": spec.source, "units": spec.system, "size": res.kind,
                 "configured": res.configured}
    if spec.problem.semi_axes is not None:
        doc["semi_axes"] = list(spec.problem.semi_axes)
    doc.update({"height": res.height, "scale_load": res.scale_load, "squeeze_max": res.squeeze_max,
                "load": {"angle_deg": ld.angle_deg, "force": ld.force, "moment": ld.moment},
                "scan": {"range": list(res.size_range), "samples": res.samples, "evaluations": res.evaluations}})
    if spec.is_si:
        doc["squeeze_max_N"] = spec.force_N(res.squeeze_max)
    doc["sizes"] = res.as_lists()
    doc["intervals"] = [{"lo": _end_doc(spec, iv.lo), "hi": _end_doc(spec, iv.hi)} for iv in res.intervals]
    best = []
    for g in res.best:
        item: dict = {"size": g.size, "angle_deg": g.angle_deg, "squeeze": g.squeeze, "value": _num(g.value),
                      "active": list(g.active)}
        if spec.problem.semi_axes is not None:
            item["semi_axes"] = _axes(spec, g.size)
        if spec.is_si and g.squeeze is not None:
            item["squeeze_N"] = spec.force_N(g.squeeze)
        best.append(item)
    doc["best"] = {"index": res.index, "grasps": best}
    return doc


def _heading(spec, res) -> str:
    p = spec.problem
    what = "radius r" if res.kind == "radius" else "scale k of the semi-axes"
    if p.hand is None:
        place = ""
    elif res.height == "gap":
        low = p.shape.lowest_point(p.hand.tilt_deg)
        place = f"; gap above the palm {p.hand.object_height - low:.6g}{' m' if spec.is_si else ''} kept"
    else:
        place = f"; centre height h = {p.hand.object_height:.6g}{' m' if spec.is_si else ''} kept"
    load = "load grows as a solid bar (F ∝ size²)" if res.scale_load else "load as configured"

    most = (f"λ ≤ {spec.force_N(res.squeeze_max):.6g} N" if spec.is_si else f"λ' ≤ {res.squeeze_max:g}")
    return f"Object sizes some grasp holds — {what}{place}; {load}; {most}"


def fit_tables(spec, res) -> list:
    """The intervals with each end's reason, and the best grasp at a few sizes in them."""
    from .tables import Cell, Column, Num, Table, _force_nums, compact, deg, line, val

    unit = _size_unit(spec, res)
    u = f" ({unit})" if unit else ""
    lo_s, hi_s = res.size_range
    scanned = line((f"scanned {lo_s:.6g} … {hi_s:.6g}{(' ' + unit) if unit else ''}, {res.samples} sizes "
                    f"(a set narrower than their spacing can be missed); each end to {1e-9:g} relative", ""))
    if not res.intervals:
        return [line((f"{_heading(spec, res)}: no size in the scanned range holds", "bad")), scanned]
    t = Table("fit", "fit", _heading(spec, res),
              [Column(f"from{u}", True, "too small"), Column(f"to{u}", True, "too large")])
    for n, iv in enumerate(res.intervals):
        lo, hi = iv.lo, iv.hi
        lo_cell = (Cell(text="—", bound=lo.reason) if lo.size is None else
                   Cell((Num(val(lo.size, 1), lo.size, f"sizes/{n}/0"),), bound=_why(lo.reason)))
        hi_cell = (Cell(text="—", bound=hi.reason) if hi.size is None else
                   Cell((Num(val(hi.size, -1), hi.size, f"sizes/{n}/1"),), bound=_why(hi.reason)))
        t.add(lo_cell, hi_cell)
    out: list = [t, scanned]
    if res.best:
        b = Table("fit-best", "fit", f"Best grasp by {res.index} at sizes across the set",
                  [Column(f"size{u}", True), Column("θ", True), Column("λ'", True), Column(res.index, True),
                   Column("active constraints")])
        for n, g in enumerate(res.best):
            p = f"best/grasps/{n}"
            size = Cell((Num(val(g.size), g.size, f"{p}/size"),))
            if g.angle_deg is None or g.squeeze is None or g.value is None:
                b.add(size, Cell(text="none", style="bad"), Cell(), Cell(), "")
                continue
            b.add(size, Cell((Num(deg(g.angle_deg), g.angle_deg, f"{p}/angle_deg"),)),
                  Cell(_force_nums(spec, g.squeeze, f"{p}/squeeze", f"{p}/squeeze_N")),
                  Cell((Num(val(g.value), _num(g.value), f"{p}/value"),)), compact(g.active, "none"))
        out.append(b)
    return out


def _why(reason: str) -> str:
    """An end's reason without its "too small: "/"too large: " (the column heading says it)."""
    return reason.split(": ", 1)[1] if reason.startswith("too ") and ": " in reason else reason


@app.command("fit")
@output_options()
def fit(
    configs: ConfigsArg = None,
    height: Annotated[str, typer.Option(
        "--height", metavar="gap|fixed", help="What stays as the object grows: its gap above the palm (h − r, "
        "default) or the height h of its centre.")] = "gap",
    scale_load: Annotated[bool, typer.Option(
        "--scale-load", help="Grow the load with the object's cross-section, as a solid bar of one material "
        "(F ∝ size², its moment ∝ size³); default: the load as configured.")] = False,
    sizes: Annotated[str | None, typer.Option(
        "--sizes", metavar="LO:HI", help="The sizes scanned: radius (config length unit) or ellipse scale; "
        "default 1e-3 to 1e3 times the configured size.")] = None,
    samples: Annotated[int, typer.Option(
        "--samples", metavar="N", min=2, max=100000, help="Sizes scanned, geometrically spaced over --sizes; "
        "a set narrower than their spacing can be missed.")] = 73,
    squeeze_max: SqueezeMaxOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    plot_out: Annotated[Path | None, typer.Option(
        "--plot", metavar="FILE", help="Also draw the feasible region in (size, θ) (.png, .svg, .pdf; needs "
        "matplotlib).")] = None,
    output: Output = TABLES,
):
    """Which objects can the hand hold: the sizes for which some grasp holds, each end with what binds."""
    import importlib

    from .runner import check_image_path, save_figure

    rng: list[float] = []

    def prepare():
        from ..errors import ModelError
        from ..fit import HEIGHT_MODES

        if height not in HEIGHT_MODES:
            raise ModelError(f"--height: must be one of {', '.join(HEIGHT_MODES)} (got '{height}')")
        if sizes is not None:
            from .ranges import parse_range

            lo, hi = parse_range(sizes, "--sizes")
            if not (0 < lo < hi < math.inf):
                raise ModelError(f"--sizes: expected LO:HI with 0 < LO < HI, finite (got '{sizes}')")
            rng.extend((lo, hi))
        if plot_out is not None:
            check_image_path(plot_out, "--plot", "fit")

    def work(spec):
        from ..errors import ModelError
        from ..fit import fit_sizes, largest_size
        from .runner import progress

        top = largest_size(spec.problem, height)
        if rng and rng[0] >= top:  # named as the option, before the core refuses its argument
            raise ModelError(f"--sizes: LO must be below {top:.6g}, the size at which the object reaches the palm "
                             f"with --height {height} (got '{sizes}')")
        lam_max = squeeze_max_of(spec, squeeze_max, spec.optimize_squeeze_max)
        with progress("scanning sizes") as cb:
            res = fit_sizes(spec.problem, spec.load, squeeze_max=lam_max, height=height, scale_load=scale_load,
                            size_range=(rng[0], rng[1]) if rng else None, samples=samples, index=spec.optimize_index,
                            progress=cb)
        note = None if plot_out is None else save_figure(
            lambda _: importlib.import_module("grasp2f.cli.plots_fit").make_fit_figure(spec, res),
            plot_out, 150, "--plot")
        return Out(fit_doc(spec, res), lambda: fit_tables(spec, res), note=note, result=res)

    run(configs, work, output, opts=grasp_overrides(None, None, load_angle, moment), prepare=prepare)
