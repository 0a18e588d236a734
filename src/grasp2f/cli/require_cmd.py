"""``grasp2f require``: the least limits a grasp needs — the command, its JSON document and its tables.

The numbers are :func:`grasp2f.require.require`'s (:func:`~grasp2f.require.require_box`'s for a box);
this module reads the options, the loads (the nominal one, every load of a box ``--load-angle/--force/--moment
LO:HI`` as ``grasp2f withstand`` takes it, or every sample of ``--trajectory`` as ``grasp2f motion`` reads it)
and renders the result: ``grasp2f.require/1`` JSON, rich tables, CSV.  SI configs add newtons and N·m (a least
rating is converted upward, so that the number typed back into the config still holds).
"""

from __future__ import annotations

__all__ = ["REQUIRE_SCHEMA", "require", "require_doc", "require_tables"]

import math
from decimal import Decimal
from typing import Annotated

import typer

from ..model.hand import JOINTS
from .app import app
from .commands import TABLES, AngleOpt, ConfigsArg, box_side, output_options
from .exits import fail
from .runner import Out, Output, grasp_overrides, run, squeeze_max_of

REQUIRE_SCHEMA = "grasp2f.require/1"


class _Loads:
    """The loads of one run and how to name one of them: the nominal load, the samples of a trajectory, or the
    worst loads of a box (``box``: the box, normalised as :func:`grasp2f.withstand` holds it)."""

    def __init__(self, alpha, force, moment, t=None, source: str | None = None, box=None):
        self.alpha, self.force, self.moment, self.t, self.source, self.box = alpha, force, moment, t, source, box

    @property
    def kind(self) -> str:
        return "box" if self.box is not None else "nominal" if self.t is None else "trajectory"

    def item(self, spec, k: int) -> dict:
        d = {"index": k, "angle_deg": float(self.alpha[k]), "force": float(self.force[k]),
             "moment": float(self.moment[k])}
        if self.box is not None:  # a worst load of the box: where, not which of a list
            del d["index"]
        if self.t is not None:
            d["t"] = float(self.t[k])
        if spec.is_si:
            d["force_N"], d["moment_Nm"] = spec.force_N(d["force"]), spec.moment_Nm(d["moment"])
        return d

    def varying(self) -> list[int]:
        """The sides of the box (0 α, 1 F, 2 M) of some width; all three if none has."""
        sides = [i for i, (lo, hi) in enumerate(self.box) if lo != hi]
        return sides or [0, 1, 2]

    def worst(self, spec, k: int | None) -> list:
        """A worst load of the box as three number cells: α (degrees), F (N in SI, else F*), M (N·m, else M*)."""
        from .tables import Cell, Num, deg

        if k is None:
            return [Cell(), Cell(), Cell()]
        a, f, m = (float(x[k]) for x in (self.alpha, self.force, self.moment))
        if spec.is_si:
            fv, mv = spec.force_N(f), spec.moment_Nm(m)
            return [Cell((Num(deg(a), a),)), Cell((Num(f"{fv:.6g}", fv),)), Cell((Num(f"{mv:.6g}", mv),))]
        return [Cell((Num(deg(a), a),)), Cell((Num(f"{f:.6g}", f),)), Cell((Num(f"{m:.6g}", m),))]

    def where(self, spec, k: int | None) -> str:
        if k is None:
            return ""
        if self.box is not None:  # the sides of the box that vary (the heading shows the others)
            a, f, m = (float(x[k]) for x in (self.alpha, self.force, self.moment))
            if spec.is_si:
                parts = [f"α = {a:g}°", f"F = {spec.force_N(f):.6g} N", f"M = {spec.moment_Nm(m):.6g} N·m"]
            else:
                parts = [f"α = {a:g}°", f"F* = {f:g}", f"M* = {m:g}"]
            vary = [part for part, (lo, hi) in zip(parts, self.box) if lo != hi]
            return ", ".join(vary or parts)
        return "nominal load" if self.t is None else f"t = {float(self.t[k]):g} s"


# --- JSON ----------------------------------------------------------------------------------------------------


def _num(v):
    return None if v is None or not math.isfinite(v) else float(v)


def _si_up(x: float, scale: float) -> float:
    """x · scale moved up by ulps until (x · scale) / scale ≥ x: a least rating typed back in SI still holds."""
    from ..config import si_end

    return si_end(x, scale, 1)


def _scale(spec, kind: str) -> tuple[float, str] | None:
    """(factor to SI, unit) of a limit kind in an SI config; None for friction or a normalised config."""
    if not spec.is_si or kind == "friction":
        return None
    f = spec.force_scale
    if kind == "crush":
        return f, "N"
    return spec.problem.hand.palm_width * f, "N·m"


def _item(spec, loads: _Loads, kind: str, ll) -> dict:
    d = {"least": _num(ll.least), "squeeze": _num(ll.squeeze), "attained": ll.attained, "binding": ll.binding,
         "load": None if ll.load is None else loads.item(spec, ll.load), "why": ll.why}
    sc = _scale(spec, kind)
    if sc is not None:
        d["least_N" if sc[1] == "N" else "least_Nm"] = None if ll.least is None else _si_up(ll.least, sc[0])
    if spec.is_si:
        d["squeeze_N"] = None if ll.squeeze is None else spec.force_N(ll.squeeze)
    return d


def _joints(spec) -> tuple[int, ...]:
    """The hand's joint numbers (:attr:`grasp2f.Hand.joints`), the thesis's without a hand."""
    h = spec.problem.hand
    return h.joints if h is not None else JOINTS


def _configured(spec) -> dict:
    p = spec.problem
    d: dict = {"friction": list(p.friction), "crush": None if p.crush is None else list(p.crush),
               "torque": None if p.torque is None else {f"joint{j}": v for j, v in zip(_joints(spec), p.torque)}}
    if spec.is_si:
        if p.crush is not None:
            d["crush_N"] = [spec.force_N(v) for v in p.crush]
        if p.torque is not None:
            d["torque_Nm"] = {f"joint{j}": spec.torque_Nm(v) for j, v in zip(_joints(spec), p.torque)}
    return d


def require_doc(spec, res, loads: _Loads) -> dict:
    """``grasp2f.require/1``: per grasp angle the least friction, crush and torque limits."""
    doc: dict = {"schema": REQUIRE_SCHEMA, "source": spec.source, "units": spec.system}
    ld: dict = {"kind": loads.kind, "count": None if loads.box is not None else len(loads.alpha)}
    if loads.box is not None:  # as grasp2f.withstand/1 writes its box
        (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi) = loads.box
        ld["box"] = {"alpha_deg": [a_lo, a_hi], "force": [f_lo, f_hi], "moment": [m_lo, m_hi]}
        if spec.is_si:
            ld["box"]["force_N"] = [spec.force_N(v) for v in (f_lo, f_hi)]
            ld["box"]["moment_Nm"] = [spec.moment_Nm(v) for v in (m_lo, m_hi)]
    elif loads.t is None:
        ld["load"] = loads.item(spec, 0)
        del ld["load"]["index"]
    else:
        ld["trajectory"] = loads.source
    doc["loads"] = ld
    sq: dict = {"fixed": _num(res.squeeze), "max": _num(res.squeeze_max)}
    if spec.is_si:
        sq["fixed_N"] = None if res.squeeze is None else spec.force_N(res.squeeze)
        sq["max_N"] = None if math.isinf(res.squeeze_max) else spec.force_N(res.squeeze_max)
    doc["squeeze"] = sq
    doc["configured"] = _configured(spec)
    out = []
    for r in res.results:
        item: dict = {"angle_deg": r.angle_deg, "pose_ok": r.pose_ok, "pose_failing": list(r.pose_failing)}
        item["friction"] = {**_item(spec, loads, "friction", r.friction),
                            "contacts": [{"contact": i, **_item(spec, loads, "friction", c)}
                                         for i, c in enumerate(r.friction_contacts, 1)]}
        item["crush"] = {**_item(spec, loads, "crush", r.crush),
                         "contacts": [{"contact": i, **_item(spec, loads, "crush", c)}
                                      for i, c in enumerate(r.crush_contacts, 1)]}
        if r.torque is None:
            none = {"least": None, "squeeze": None, "attained": False, "binding": None, "load": None,
                    "why": "no [hand]: no joint torques"}
            item["torque"] = {**none, "common": none, "joints": {}}
        else:
            common = _item(spec, loads, "torque", r.torque)
            item["torque"] = {**common, "common": common,
                              "joints": {f"joint{j}": _item(spec, loads, "torque", x)
                                         for j, x in zip(_joints(spec), r.torque_joints)}}
        out.append(item)
    doc["results"] = out
    return doc


# --- tables --------------------------------------------------------------------------------------------------


def _up(v: float) -> str:
    """``v`` to 6 significant digits, rounded up: a least value read off the table and typed back holds."""
    text = f"{v:.6g}"
    if not math.isfinite(v) or Decimal(text) >= Decimal(v):
        return text
    digits = Decimal(format(v, ".5e"))
    unit = Decimal(1).scaleb(digits.as_tuple().exponent)  # type: ignore[arg-type]
    return f"{float(digits + unit):.6g}"


def _least_text(spec, kind: str, ll) -> str:
    """The least value as a bare number in the config's units (rounded up), "none" for none."""
    if ll.least is None:
        return "none"
    if ll.least == 0.0 and kind in ("crush", "torque"):  # a rating must be > 0: the least is not a rating
        return "0 (any > 0)"
    sc = _scale(spec, kind)
    return _up(ll.least) if sc is None else _up(_si_up(ll.least, sc[0]))


def _least_value(spec, kind: str, ll) -> float | None:
    """The least value in the config's units (SI: N, N·m, moved up as the table's text is), None for none."""
    if ll.least is None:
        return None
    sc = _scale(spec, kind)
    return ll.least if sc is None else _si_up(ll.least, sc[0])


def _squeeze_value(spec, ll) -> float | None:
    """The squeeze in the config's units (N in SI configs); None where there is none or it is unbounded."""
    if ll.least is None or ll.squeeze is None:
        return None
    return spec.force_N(ll.squeeze) if spec.is_si else ll.squeeze


def _configured_value(spec, kind: str, value: float | None) -> float | None:
    sc = _scale(spec, kind)
    return None if value is None else value if sc is None else value * sc[0]


def _unit(spec, kind: str) -> str:
    if kind == "friction":
        return "μ"
    if spec.is_si:
        return "N" if kind == "crush" else "N·m"
    return "× F_nom" if kind == "crush" else "× a F_nom"


def _squeeze_text(spec, ll) -> str:
    if ll.least is None:
        return ""
    if ll.squeeze is None:
        return "→ ∞"
    return f"{spec.force_N(ll.squeeze):.6g}" if spec.is_si else f"{ll.squeeze:.6g}"


def _configured_text(spec, kind: str, value: float | None) -> str:
    if value is None:
        return "none"
    sc = _scale(spec, kind)
    return f"{value:.6g}" if sc is None else f"{value * sc[0]:.6g}"


def _rows(spec, r):
    """(label, kind, configured value, LeastLimit) per line of the table of one grasp angle."""
    p = spec.problem
    mu1, mu2 = p.friction
    c = p.crush or (None, None)
    yield "friction μ, both contacts", "friction", mu1 if mu1 == mu2 else None, r.friction
    yield f"friction μ1 (μ2 = {mu2:g})", "friction", mu1, r.friction_contacts[0]
    yield f"friction μ2 (μ1 = {mu1:g})", "friction", mu2, r.friction_contacts[1]
    yield "crush, both contacts", "crush", c[0] if c[0] == c[1] else None, r.crush
    yield "crush contact 1", "crush", c[0], r.crush_contacts[0]
    yield "crush contact 2", "crush", c[1], r.crush_contacts[1]
    if r.torque is not None:
        t = p.torque or (None,) * len(_joints(spec))
        yield "torque, all joints", "torque", t[0] if len(set(t)) == 1 else None, r.torque
        for j, tj, x in zip(_joints(spec), t, r.torque_joints):
            yield f"torque joint {j}", "torque", tj, x


def _heading(spec, res, loads: _Loads) -> str:
    if loads.box is not None:
        from .tables import arc_text

        def side(name: str, pair, unit: str = "", convert=float) -> str:  # one value where the side has no width
            lo, hi = (convert(v) for v in pair)
            return f"{name} = {lo:.6g}{unit}" if lo == hi else f"{name} ∈ [{lo:.6g}, {hi:.6g}]{unit}"

        a_lo, a_hi = loads.box[0]
        arc = f"α = {a_lo % 360.0:g}°" if a_lo == a_hi else f"α ∈ {arc_text(loads.box[0])}"
        if spec.is_si:
            what = (f"every load {arc}, {side('F', loads.box[1], ' N', spec.force_N)}, "
                    f"{side('M', loads.box[2], ' N·m', spec.moment_Nm)}")
        else:
            what = f"every load {arc}, {side('F*', loads.box[1])}, {side('M*', loads.box[2])}"
    elif loads.t is None:
        a, f, m = (float(x[0]) for x in (loads.alpha, loads.force, loads.moment))
        if spec.is_si:
            what = f"load α = {a:g}°, F = {spec.force_N(f):.6g} N, M = {spec.moment_Nm(m):.6g} N·m"
        else:
            what = f"load α = {a:g}°, F* = {f:g}, M* = {m:g}"
    else:
        from ..errors import printable

        what = f"all {len(loads.t)} samples of {printable(loads.source or '')}"
    unit = " N" if spec.is_si else ""
    if res.squeeze is not None:
        lam = spec.force_N(res.squeeze) if spec.is_si else res.squeeze
        sq = f"squeeze fixed at {lam:g}{unit}"
    else:
        hi = res.squeeze_max
        top = "∞" if math.isinf(hi) else f"{spec.force_N(hi) if spec.is_si else hi:g}{unit}"
        from .tables import NB

        sq = f"squeeze free in [0,{NB}{top}{')' if math.isinf(hi) else ']'}"  # the interval is never parted
    return f"{what}; {sq}"


def _lam_for(spec, what: str) -> str:
    """The CSV heading of the squeeze that attains the least ``what`` (three such columns in one table)."""
    return f"λ for {what} (N)" if spec.is_si else f"λ' for {what}"


def require_tables(spec, res, loads: _Loads, sweep: bool) -> list:
    """One table per grasp angle (every limit), or with ``--angles`` one line per angle (the common limits)."""
    from .tables import Cell, Column, Num, Table, line

    def num(text: str, value: float | None) -> Cell:
        return Cell((Num(text, value),)) if text else Cell()

    head = _heading(spec, res, loads)
    lam = "λ (N)" if spec.is_si else "λ'"
    if sweep:
        cu = " (N)" if spec.is_si else " C'"
        tu = " (N·m)" if spec.is_si else " τ'"
        t = Table("require", "require", f"Least limits by grasp angle — {head}",
                  [Column("θ", True), Column("μ", True), Column(lam, True, csv=_lam_for(spec, "μ")),
                   Column(f"crush{cu}", True), Column(lam, True, csv=_lam_for(spec, "crush")),
                   Column(f"torque{tu}", True), Column(lam, True, csv=_lam_for(spec, "torque")), Column("note")])
        for r in res.results:
            cells: list = [num(f"{r.angle_deg:.3f}°", r.angle_deg)]
            for kind, ll in (("friction", r.friction), ("crush", r.crush), ("torque", r.torque)):
                if ll is None:
                    cells += [Cell(), Cell()]
                    continue
                cells += [num(_least_text(spec, kind, ll), _least_value(spec, kind, ll)),
                          num(_squeeze_text(spec, ll), _squeeze_value(spec, ll))]
            note = "" if r.pose_ok else "pose: " + ", ".join(r.pose_failing)
            why = [f"{kind}: {ll.why}" for kind, ll in (("μ", r.friction), ("crush", r.crush), ("torque", r.torque))
                   if ll is not None and ll.least is None]
            if r.pose_ok and why:
                note = why[0]
            t.add(*cells, note)
        return [t]
    out: list = []
    for r in res.results:
        if not r.pose_ok:
            out.append(line((f"θ = {r.angle_deg:g}°: the hand cannot take the pose ({', '.join(r.pose_failing)}): "
                             "no limit helps", "bad")))
            continue
        box = loads.box is not None
        heads = ["worst α", "worst F (N)" if spec.is_si else "worst F*", "worst M (N·m)" if spec.is_si else "worst M*"]
        sides = loads.varying() if box else []  # the sides of the box that vary (the heading gives the others)
        where = [Column(heads[i], True) for i in sides] if box else [Column("attained at")]
        t = Table(f"require-{len(out)}", "require", f"Least limits at θ = {r.angle_deg:g}° — {head}",
                  [Column("limit"), Column("unit"), Column("configured", True), Column("least", True),
                   Column(f"at {lam}", True), *where, Column("binding")])
        for label, kind, conf, ll in _rows(spec, r):
            least = (Cell(text="none", style="bad") if ll.least is None
                     else num(_least_text(spec, kind, ll), _least_value(spec, kind, ll)))
            bind = ll.binding or ""
            if ll.least is None or ll.squeeze is None:
                bind = ll.why or bind
            if box:  # the worst load of the box, each side a number (full precision in CSV)
                cells = loads.worst(spec, ll.load if ll.least is not None else None)
                at = [cells[i] for i in sides]
            else:
                at = [loads.where(spec, ll.load) if ll.least is not None else ""]
            t.add(label, _unit(spec, kind), num(_configured_text(spec, kind, conf), _configured_value(spec, kind, conf))
                  if conf is not None else "—", least, num(_squeeze_text(spec, ll), _squeeze_value(spec, ll)),
                  *at, bind)
        out.append(t)
    return out


# --- the command ---------------------------------------------------------------------------------------------


@app.command("require")
@output_options()
def require(
    configs: ConfigsArg = None,
    angle: AngleOpt = None,
    angles: Annotated[str | None, typer.Option(
        "--angles", metavar="LO:HI:STEP", help="Sweep grasp angles θ (degrees) instead of one.")] = None,
    squeeze: Annotated[float | None, typer.Option(
        "--squeeze", "-s", metavar="λ'", help="Fix the squeeze λ' (N in SI configs); default: free, one squeeze for "
        "every load, chosen for each limit ([grasp] squeeze is not used).")] = None,
    squeeze_max: Annotated[float | None, typer.Option(
        "--squeeze-max", metavar="λ'", help="Largest free squeeze λ' (N in SI configs); default unbounded.")] = None,
    trajectory: Annotated[str | None, typer.Option(
        "--trajectory", metavar="MOVE.csv",
        help="Every sample of this move must be held (as `grasp2f motion` reads it; needs [load] mass).")] = None,
    load_angle: Annotated[str | None, typer.Option(
        "--load-angle", metavar="DEG|LO:HI",
        help="Load direction α in degrees (overrides [load] angle_deg), or every direction counter-clockwise from "
        "LO to HI (350:10 is the arc through 0°) as `grasp2f withstand` takes it.")] = None,
    force: Annotated[str | None, typer.Option(
        "--force", metavar="F*|LO:HI",
        help="Load magnitudes F* of a box (N in SI configs; default the nominal one); one value: that one.")] = None,
    moment: Annotated[str | None, typer.Option(
        "--moment", metavar="M*|LO:HI",
        help="Load moment M* (N·m in SI configs; overrides [load] moment), or every moment from LO to HI.")] = None,
    output: Output = TABLES,
):
    """The least friction coefficient, crush rating and joint torque ratings this grasp needs, exact.

    Under the nominal load, every sample of --trajectory, or every load of a box: a LO:HI range for
    --load-angle, --moment, or --force (a box side not given is the nominal value). With one squeeze
    for the whole box, each least value comes with the worst load of the box (α, F, M), where it is
    attained. Free squeeze (default): any λ' ≥ 0, up to --squeeze-max.

    Example: grasp2f require configs/can_si.toml --load-angle 170:190 --force 4:6
    """
    from .runner import default_configs

    if angle is not None and angles is not None:
        fail("--angle and --angles: give one of them (one grasp angle, or a sweep of angles)")
    if squeeze is not None and squeeze_max is not None:
        fail("--squeeze and --squeeze-max: give one of them (a fixed squeeze, or the largest free one)")
    if trajectory is not None:
        for name, value in (("--load-angle", load_angle), ("--force", force), ("--moment", moment)):
            if value is not None:
                fail(f"{name}: not used with --trajectory (the loads are the trajectory's samples; a box of loads "
                     "and a move are two questions)")
    sides = (box_side(load_angle, "--load-angle", arc=True), box_side(force, "--force"),
             box_side(moment, "--moment"))
    # a box: --force, or a range of width > 0; else single values override the nominal load, as elsewhere
    boxed = force is not None or any(side is not None and side[0] != side[1] for side in sides)
    nominal_angle = None if boxed or sides[0] is None else sides[0][0]
    nominal_moment = None if boxed or sides[2] is None else sides[2][0]
    thetas: list[float] = []
    configs_ = default_configs(configs, stdin=trajectory != "-")

    def prepare():
        from ..errors import ModelError
        from .ranges import grasp_angles

        if configs_.count("-") and trajectory == "-":
            raise ModelError("--trajectory: cannot be - when CONFIG is - too (standard input can be read only once)")
        if angles is None:
            return
        thetas.extend(grasp_angles(angles))

    def work(spec):
        from ..errors import ConfigError, ConfigProblem
        from ..require import require as _require

        if angles is None:
            if spec.grasp_angle_deg is None:
                raise ConfigError(spec.source, [ConfigProblem(
                    "grasp.angle_deg", "required by `require`: add angle_deg to [grasp] or pass --angle or --angles")])
            ths = [spec.grasp_angle_deg]
        else:
            ths = thetas
        fixed = spec.grasp_squeeze if squeeze is not None else None
        lam_max = squeeze_max_of(spec, squeeze_max, default=math.inf)
        if boxed:
            from ..require import require_box
            from .documents import box_of

            res = require_box(spec.problem, ths, *box_of(spec, *sides), squeeze=fixed, squeeze_max=lam_max)
            loads = _Loads(res.load_angle_deg, res.force, res.moment, box=res.box)
        else:
            loads = _loads(spec, trajectory)
            res = _require(spec.problem, ths, loads.alpha, loads.force, loads.moment, squeeze=fixed,
                           squeeze_max=lam_max)
        sweep = angles is not None
        return Out(require_doc(spec, res, loads), lambda: require_tables(spec, res, loads, sweep), result=res)

    run(configs_, work, output, opts=grasp_overrides(angle, squeeze, nominal_angle, nominal_moment),
        prepare=prepare)


def _loads(spec, trajectory: str | None) -> _Loads:
    import numpy as np

    if trajectory is None:
        ld = spec.load
        return _Loads(np.array([ld.angle_deg]), np.array([ld.force]), np.array([ld.moment]))
    from ..motion import body_of, motion_loads
    from ..trajectory import read_trajectory

    body = body_of(spec)
    traj = read_trajectory(trajectory)
    ml = motion_loads(spec, body, traj)
    return _Loads(ml.alpha_deg, ml.force, ml.moment, traj.t, traj.source)
