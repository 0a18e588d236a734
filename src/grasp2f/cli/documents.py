"""What each data command computes for one config: its result, JSON document and tables, written once.

The commands (:mod:`.commands`) and the report (:mod:`.report`, which cites
``grasp2f feasible CONFIG --json`` and the like) both call these, so a cited
document is the command's own by construction.  Each returns an
:class:`~.runner.Out` whose ``result`` is the core's result object.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ..errors import ConfigError, ConfigProblem, ModelError
from .exits import ExitCode
from .runner import Out

__all__ = ["box_of", "envelope", "evaluate", "feasible", "motion", "of", "optimize", "squeeze", "tolerance",
           "withstand"]


def _tables(name: str, *args) -> Callable[[], list]:
    """A lazy call of ``tables.<name>(*args)``: the table model, built only when tables or CSV are asked for."""
    def make():
        from . import tables

        return getattr(tables, name)(*args)

    return make


def of(name: str, result, *args, code: int = ExitCode.OK) -> Out:
    """``render_json.<name>_doc(*args)`` and ``tables.<name>_tables(*args)`` for ``result``."""
    from . import render_json

    return Out(getattr(render_json, f"{name}_doc")(*args), _tables(f"{name}_tables", *args), code=code, result=result)


def feasible(spec, *, grid_points: int = 3600) -> Out:
    """``grasp2f feasible``: θ-ranges for each of the spec's squeezes."""
    from ..feasible import feasible_angles_many

    results = feasible_angles_many(spec.problem, spec.feasible_squeezes, spec.load, grid_points=grid_points)
    return of("feasible", results, spec, results)


def tolerance(spec, which: Sequence[str] | None = None, *, adaptive: bool = False, squeeze_max: float = math.inf,
              command: str = "tolerance") -> Out:
    """``grasp2f tolerance``: the α, F*, M* bands at the candidate grasp (and ``--adaptive`` ones)."""
    from ..tolerance import VARIABLES, adaptive_tolerance, load_tolerance

    theta, lam = spec.need_grasp(command)
    which = VARIABLES if which is None else tuple(which)
    res = load_tolerance(spec.problem, theta, lam, spec.load, which)
    if not adaptive:
        return of("tolerance", res, spec, res)
    from .render_json import adaptive_doc, tolerance_doc

    bands = adaptive_tolerance(spec.problem, theta, spec.load, which, squeeze_max=squeeze_max)
    fixed, free = _tables("tolerance_tables", spec, res), _tables("adaptive_tables", spec, bands, squeeze_max)
    return Out({**tolerance_doc(spec, res), "adaptive": adaptive_doc(spec, bands, squeeze_max)},
               lambda: fixed() + free(), result=res)


def evaluate(spec, force_ratio: float | None = None, *, command: str = "evaluate", force: float | None = None,
             check: bool = False) -> Out:
    """``grasp2f evaluate``: the whole state of the candidate grasp, and its quality.

    ``force``: the load magnitude in the config's units (N for an SI config; F* normalised), else
    ``force_ratio`` F*; ``check``: exit code 3 when the grasp fails.
    """
    from ..evaluate import evaluate as _evaluate
    from ..quality import grasp_quality

    theta, lam = spec.need_grasp(command)
    f = 1.0 if force_ratio is None else force_ratio
    if not (f >= 0 and f < math.inf):
        raise ModelError(f"--force-ratio: must be a finite number ≥ 0 (got {force_ratio})")
    if force is not None:
        if not (force >= 0 and force < math.inf):
            raise ModelError(f"--force: must be a finite number ≥ 0 (got {force})")
        f = force / spec.force_N(1.0) if spec.is_si else force  # N → F*, as the config reads [load] force
    args = (spec.problem, theta, lam, spec.load.angle_deg, f, spec.load.moment)
    ev = _evaluate(*args)
    return of("evaluate", ev, spec, ev, spec.problem, grasp_quality(*args),
              code=ExitCode.CHECK_FAILED if check and not bool(ev.holds) else ExitCode.OK)


def squeeze(spec, thetas: Sequence[float] | None = None, *, squeeze_max: float = math.inf,
            table: bool = False) -> Out:
    """``grasp2f squeeze``: [λ'min, λ'max] at the spec's θ, or over ``thetas`` (``--angles``).

    ``table``: tables as one table even for one θ (for CSV).
    """
    from ..squeeze import squeeze_interval
    from .render_json import squeeze_doc

    sweep = thetas is not None
    if thetas is None:
        if spec.grasp_angle_deg is None:  # the one [grasp] value squeeze uses (Spec.need_grasp asks for both)
            raise ConfigError(spec.source, [ConfigProblem(
                "grasp.angle_deg", "required by `squeeze`: add angle_deg to [grasp] or pass --angle or --angles")])
        thetas = [spec.grasp_angle_deg]
    items = [squeeze_interval(spec.problem, float(t), spec.load, squeeze_max=squeeze_max) for t in thetas]
    return Out(squeeze_doc(spec, items, squeeze_max, sweep), _tables("squeeze_tables", spec, items, sweep, table),
               result=items)


def envelope(spec, step_deg: float = 15.0, *, command: str = "envelope") -> Out:
    """``grasp2f envelope``: the tolerable F* band for each load direction."""
    from ..tolerance import load_envelope
    from .render_json import envelope_doc

    theta, lam = spec.need_grasp(command)
    dirs = load_envelope(spec.problem, theta, lam, step_deg=step_deg, moment=spec.load.moment)
    return Out(envelope_doc(spec, theta, lam, step_deg, dirs), _tables("envelope_tables", spec, theta, lam, dirs),
               result=dirs)


def box_of(spec, alpha: tuple[float, ...] | None = None, force: tuple[float, ...] | None = None,
           moment: tuple[float, ...] | None = None) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """A box of loads from the options (None: the nominal value), in the model's units (α degrees, F*, M*).

    ``force`` and ``moment`` are in the config's units (N and N·m for an SI config), converted as the
    config reads [load] force and moment.
    """
    a = alpha or (spec.load.angle_deg,) * 2
    f = force or (1.0, 1.0)
    m = (spec.load.moment,) * 2 if moment is None else moment
    if force is not None and spec.is_si:
        f = tuple(v / spec.force_N(1.0) for v in f)  # N → F*, as the config reads [load] force
    if moment is not None and spec.is_si:
        m = tuple(v / spec.moment_Nm(1.0) for v in m)  # N·m → M*, as the config reads [load] moment
    return a, f, m


def withstand(spec, alpha: tuple[float, ...] | None = None, force: tuple[float, ...] | None = None,
              moment: tuple[float, ...] | None = None, *, check: bool = False) -> Out:
    """``grasp2f withstand``: the exact worst case over a box of loads (None: the nominal value).

    ``force`` and ``moment`` are in the config's units (N and N·m for an SI config).  ``check``:
    exit code 3 when the grasp fails somewhere in the box.
    """
    from ..withstand import withstand as _withstand

    theta, lam = spec.need_grasp("withstand")
    res = _withstand(spec.problem, theta, lam, *box_of(spec, alpha, force, moment))
    return of("withstand", res, spec, res, code=ExitCode.CHECK_FAILED if check and not res.holds else ExitCode.OK)


def optimize(spec, squeeze_max: float | None = None, *, progress=None, posture=None) -> Out:
    """``grasp2f optimize``: the best grasp by the spec's index (``squeeze_max`` in λ'; None: the spec's;
    ``posture`` (lo, hi): choose the three-link fingers' posture in that range too)."""
    from ..optimize import optimize as _optimize

    lam_max = spec.optimize_squeeze_max if squeeze_max is None else squeeze_max
    extra = {} if posture is None else {"posture": posture}
    res = _optimize(spec.problem, spec.optimize_index, spec.load, squeeze_max=lam_max, progress=progress, **extra)
    return of("optimize", res, spec, res)


def motion(spec, trajectory: str, *, block: int | None = None, keep_samples: bool = False, stdin=None,
           on_block=None) -> Out:
    """``grasp2f motion``: the verdict along a trajectory file (``-``: stdin, or ``stdin`` a binary stream).

    ``keep_samples``: keep every sample (for a plot); ``on_block(block)``: called with each block of
    samples, after the whole file has been read and validated (``--jsonl`` streams them).
    """
    from ..motion import body_of
    from ..motion import motion as _motion
    from ..trajectory import DEFAULT_BLOCK, iter_trajectory, spool_trajectory

    spec.need_grasp("motion")
    n = DEFAULT_BLOCK if block is None else block
    if on_block is not None:  # read and validate the whole file first: a bad line leaves stdout empty
        with spool_trajectory(trajectory, block=n) as blocks:
            res = _motion(spec, blocks, body=body_of(spec), block=n, keep_samples=keep_samples, on_block=on_block)
    else:
        kw = {} if stdin is None else {"stdin": stdin}
        res = _motion(spec, iter_trajectory(trajectory, block=n, **kw), body=body_of(spec), block=n,
                      keep_samples=keep_samples)
    return of("motion", res, spec, res)
