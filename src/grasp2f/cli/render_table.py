"""Result objects → rich tables for a person at a terminal.

Numbers are rounded for reading (3 decimals for angles, 6 significant digits
for ratios); the JSON output carries full precision.  An end of a reported
set is rounded toward the inside of the set, so that a number read off a
table and typed back (``evaluate --angle …``) is a point of the set: the
lower end 90.0000000001° shows as 90.001°, never 90.000°.
"""

from __future__ import annotations

__all__ = ["feasible_tables", "tolerance_tables", "evaluate_tables", "squeeze_tables", "envelope_tables",
           "withstand_tables", "optimize_tables", "adaptive_tables", "motion_tables",
           "motion_speed_sentence"]

import math
import re
from decimal import Decimal
from typing import TYPE_CHECKING, cast

from rich import box
from rich.table import Table
from rich.text import Text

from ..constraints import FAMILIES as _FAMILY_ORDER
from ..errors import printable
from ..problem import JOINTS

if TYPE_CHECKING:
    from rich.console import JustifyMethod

_LAM0 = "λ' ≥ 0"


def _squeeze_text(spec, lam: float) -> str:
    """``λ' = 1`` (normalised) or ``λ = 3 N`` (SI), the one spelling of a squeeze in every heading."""
    return f"λ = {_val(spec.force_N(lam))} N" if spec.is_si else f"λ' = {lam:g}"


def _load_text(spec, alpha: float, force: float, moment: float) -> str:
    """The load in a heading: α, then F and M in N and N·m (SI) or F*, M* (normalised)."""
    if spec.is_si:
        return f"α = {alpha:g}°, F = {_val(spec.force_N(force))} N, M = {_val(spec.moment_Nm(moment))} N·m"
    return f"α = {alpha:g}°, F* = {force:g}, M* = {moment:g}"


def _just(j: str) -> JustifyMethod:
    """A column's justification (``left``/``right``) as rich's type."""
    return cast("JustifyMethod", j)


def _inward(v: float, spec: str, side: int, strict: bool = False) -> str:
    """``format(v, spec)``, moved one unit of its last digit toward the inside of a set if rounding left it.

    ``side`` +1: v is a lower end (the text must be ≥ v); −1: an upper end
    (≤ v); 0: nearest.  ``strict``: the text must lie strictly inside (a
    value converted to other units, whose text typed back converts back
    with a rounding of its own).
    """
    text = format(v, spec)
    if not side or not math.isfinite(v):
        return text
    if spec.endswith("g"):  # the last significant digit, trailing zeros included: .6g of 0.5 is 5.00000e-01
        digits = Decimal(format(v, f".{int(spec.lstrip('+.')[:-1]) - 1}e"))
    else:
        digits = Decimal(text)
    exact = Decimal(v)
    outside = (digits < exact or (strict and digits == exact)) if side > 0 else \
        (digits > exact or (strict and digits == exact))
    if not outside:
        return text
    unit = Decimal(1).scaleb(digits.as_tuple().exponent)  # type: ignore[arg-type]
    return format(digits + unit if side > 0 else digits - unit, spec)


def _deg(v: float, side: int = 0) -> str:
    return f"{_inward(v, '.3f', side)}°"


def _val(v: float, side: int = 0, strict: bool = False) -> str:
    if math.isinf(v):
        return "∞" if v > 0 else "-∞"
    return _inward(v, ".6g", side, strict)


_NUMBERED = re.compile(r"^(.*?) (contact|joint|finger) (\d+)(.*)$")


def _bind(b, domain_text: str) -> str:
    """Bindings, compressed: ("torque joint 1", "torque joint 4") → "torque joints 1, 4",
    ("clearance finger 1 distal link", "clearance finger 2 distal link") → "clearance fingers 1, 2 distal link"."""
    if not b:
        return domain_text
    groups: dict = {}
    for name in b:
        m = _NUMBERED.match(name)
        key = (m.group(1), m.group(2), m.group(4)) if m else (name, "", "")
        groups.setdefault(key, []).append(m.group(3) if m else "")
    out: list = []
    for (head, what, tail), nums in groups.items():
        if not what:
            out.append(head)
        elif len(nums) > 1:
            tail = tail + "s" if tail.endswith(" link") else tail
            out.append(f"{head} {what}s {', '.join(sorted(nums))}{tail}")
        else:
            out.append(f"{head} {what} {nums[0]}{tail}")
    return "; ".join(out)


def _table(title: str, unit: str) -> Table:
    t = Table(title=title, box=box.SIMPLE_HEAVY, title_justify="left", pad_edge=False)
    t.add_column("constraint", style="bold")
    t.add_column(f"from {unit}".rstrip(), justify="right")
    t.add_column("bound by", style="cyan")
    t.add_column(f"to {unit}".rstrip(), justify="right")
    t.add_column("bound by", style="cyan")
    return t


def _rows(t: Table, label: str, s, fmt, lo_dom: str, hi_dom: str, style: str | None = None, si=None):
    if s.is_empty:
        t.add_row(label, Text("none", style="red"), "", "", "", style=style)
        return
    for n, iv in enumerate(s):
        a, b = int(bool(iv.lo_binding)), -int(bool(iv.hi_binding))  # a domain end is no point: nearest
        lo, hi = fmt(iv.lo, a), fmt(iv.hi, b)
        if si is not None:
            lo, hi = f"{lo} ({si(iv.lo, a)})", f"{hi} ({si(iv.hi, b)})"
        t.add_row(label if n == 0 else "", lo, _bind(iv.lo_binding, lo_dom), hi, _bind(iv.hi_binding, hi_dom),
                  style=style)


def feasible_tables(spec, results) -> list:
    """One table per squeeze: the feasible θ-ranges, then each family."""
    out: list = []
    load = results[0].load if results else spec.load
    for r in results:
        title = (f"Feasible grasp angles θ, {_squeeze_text(spec, r.squeeze)} — load "
                 f"{_load_text(spec, load.angle_deg, load.force, load.moment)}")
        t = _table(title, "θ")
        _rows(t, "ALL", r.feasible, _deg, "θ → 0°", "θ → 180°", style="green")
        for fam in _FAMILY_ORDER:
            if fam in r.families:
                _rows(t, fam, r.families[fam], _deg, "θ → 0°", "θ → 180°")
        out.append(t)
    return out


def tolerance_tables(spec, res) -> list:
    """A heading line and one table per load variable."""
    out: list = []
    head = (f"Grasp θ = {res.angle_deg:g}°, {_squeeze_text(spec, res.squeeze)}; nominal load "
            f"{_load_text(spec, res.load.angle_deg, res.load.force, res.load.moment)}")
    if not res.reachable:
        head += " — a finger cannot reach its contact: no load is tolerable"
    elif not res.clear:
        head += (" — the hand cannot take this pose (" + ", ".join(v for v in res.violated if v.startswith("clearance"))
                 + "): no load is tolerable")
    elif res.violated:
        head += " — fails at the nominal load: " + ", ".join(res.violated)
    out.append(Text(head, style="bold"))
    specs = [
        ("alpha", "Load direction α (degrees, absolute)", _deg, "α = 0°", "α = 360°", None),
        ("force", "Load magnitude F* = F/F_nom", _val, "F* = 0", "unbounded",
         (lambda v, side: f"{_val(spec.force_N(v), side, True)} N") if spec.is_si else None),
        ("moment", "Load moment M* = M/(r F_nom)", _val, "unbounded", "unbounded",
         (lambda v, side: f"{_val(spec.moment_Nm(v), side, True)} N·m") if spec.is_si else None),
    ]
    for var, title, fmt, lo_dom, hi_dom, si in specs:
        b = getattr(res, var)
        if b is None:
            continue
        t = _table(title, "")
        if var == "alpha":
            d = b.deviation
            t.caption = ("the nominal direction itself fails" if d is None else "every direction holds"
                         if d.width >= 360 else
                         f"around the nominal α = {b.nominal:g}°: {_inward(d.lo, '+.3f', 1)}° … "
                         f"{_inward(d.hi, '+.3f', -1)}°")
            t.caption_justify = "left"
        _rows(t, "ALL", b.band, fmt, lo_dom, hi_dom, style="green", si=si)
        for fam in _FAMILY_ORDER:
            if fam in b.families:
                _rows(t, fam, b.families[fam], fmt, lo_dom, hi_dom, si=si)
        out.append(t)
    return out


def evaluate_tables(spec, ev, problem, quality=None) -> list:
    """Joint angles, contact forces, torques and every margin of one grasp."""
    out: list = []
    verdict = Text("holds" if bool(ev.holds) else "FAILS", style="bold green" if bool(ev.holds) else "bold red")
    out.append(Text.assemble(
        (f"Grasp θ = {float(ev.angle_deg):g}°, {_squeeze_text(spec, float(ev.squeeze))} under "
         f"{_load_text(spec, float(ev.load_angle_deg), float(ev.force), float(ev.moment))}: ", "bold"), verdict))
    if ev.joints_deg is not None:
        t = Table(title="Finger pose (inverse kinematics)", box=box.SIMPLE_HEAVY, title_justify="left")
        for c in ("joint", "φ", "ζ = φ - ψ (link)"):
            t.add_column(c, justify="right")
        zeta_names = ("ζ1", "ζ12", "ζ4", "ζ45")
        for n, (j, phi, z) in enumerate(zip(JOINTS, ev.joints_deg, ev.zeta_deg)):
            t.add_row(str(j), _deg(phi) if math.isfinite(phi) else "unreachable",
                      f"{zeta_names[n]} = {_deg(z)}" if math.isfinite(z) else "unreachable")
        out.append(t)
    si = spec.is_si
    unit = "N" if si else "× F_nom"
    f = spec.force_N if si else (lambda v: v)
    t = Table(title="Contact forces" + (" (N)" if si else " (normalised by F_nom)"), box=box.SIMPLE_HEAVY,
              title_justify="left")
    for c in ("contact", f"{'Cn' if si else 'C' + chr(39) + 'n'} ({unit})", f"{'Ct' if si else 'C' + chr(39) + 't'} "
              f"({unit})", "β (friction angle)", "±arctan μ"):
        t.add_column(c, justify="right")
    for i in range(2):
        t.add_row(str(i + 1), _val(f(ev.forces[2 * i])), _val(f(ev.forces[2 * i + 1])),
                  _deg(ev.friction_angles_deg[i]), _deg(math.degrees(math.atan(problem.friction[i]))))
    out.append(t)
    if ev.torques is not None:
        tq = spec.torque_Nm if si else (lambda v: v)
        t = Table(title="Joint torques" + (" (N·m)" if si else " τ' = τ/(a F_nom)"), box=box.SIMPLE_HEAVY,
                  title_justify="left")
        for c in ("joint", "τ (N·m)" if si else "τ'", "limit τmax (N·m)" if si else "limit τ'max"):
            t.add_column(c, justify="right")
        for n, (j, v) in enumerate(zip(JOINTS, ev.torques)):
            lim = "none" if problem.torque is None else _val(tq(problem.torque[n]))
            t.add_row(str(j), _val(tq(v)) if math.isfinite(v) else "unreachable", lim)
        out.append(t)
    if quality is not None:
        out.append(Text(f"Quality: force closure {'yes' if quality.force_closure else 'no'}, "
                        f"ε (L1) = {_val(quality.epsilon_l1)}, "
                        f"disturbance radius = {_val(quality.disturbance_radius)} ({quality.disturbance_binding})"))
    t = Table(title="Constraint margins (≥ 0 holds)", box=box.SIMPLE_HEAVY, title_justify="left")
    t.add_column("constraint", style="bold")
    t.add_column("margin", justify="right")
    t.add_column("holds")
    for name, m in zip(ev.names, ev.margins.tolist()):
        ok = math.isfinite(m) and m >= 0
        t.add_row(name, _margin(spec, name, m), Text("yes", style="green") if ok else Text("NO", style="bold red"))
    out.append(t)
    return out


def _margin(spec, name: str, m: float) -> str:
    """A constraint's margin; in an SI config a force row's also in N, a torque row's in N·m (geometry: as is)."""
    if not math.isfinite(m):
        return "undefined"
    unit = _MARGIN_UNIT.get(name.split(" ")[0]) if spec.is_si else None
    if unit == "N":
        return f"{_val(m)} ({_val(spec.force_N(m))} N)"
    if unit == "N·m":
        return f"{_val(m)} ({_val(spec.torque_Nm(m))} N·m)"
    if name.startswith("joint_limits"):  # joint-limit margins are angles
        return f"{_val(m)}°"
    return _val(m)


_MARGIN_UNIT = {"unisense": "N", "friction": "N", "crush": "N", "torque": "N·m"}


def _sq(spec, v, side: int = 0):
    if v is None:
        return "—"
    s = _val(v, side)
    if spec.is_si and math.isfinite(v):
        s += f" ({_val(spec.force_N(v), side, True)} N)"
    return s


def squeeze_tables(spec, items, sweep: bool) -> list:
    """The feasible squeeze interval at one angle, or per angle of a sweep."""
    load = items[0].load if items else spec.load
    unit = "N" if spec.is_si else "× F_nom"
    if not sweep:
        si = items[0]
        if not si.holds:
            return [Text(f"θ = {si.angle_deg:g}°: no squeeze holds — conflicting: {', '.join(si.conflict)}",
                         style="bold red")]
        return [Text(f"θ = {si.angle_deg:g}° under α = {load.angle_deg:g}°, M* = {load.moment:g}: squeeze λ' "
                     f"at least {_sq(spec, si.lo, 1)} ({_bind(si.lo_binding, _LAM0)}), "
                     f"at most {_sq(spec, si.hi, -1)} "
                     f"({_bind(si.hi_binding, 'unbounded' if math.isinf(si.hi) else 'squeeze max')})")]
    t = Table(title=f"Feasible squeeze λ' by grasp angle — load α = {load.angle_deg:g}°, M* = {load.moment:g}",
              box=box.SIMPLE_HEAVY, title_justify="left")
    for c, j in (("θ", "right"), (f"λ' min ({unit})", "right"), ("bound by", "left"), (f"λ' max ({unit})", "right"),
                 ("bound by", "left")):
        t.add_column(c, justify=_just(j))
    for si in items:
        if si.holds:
            t.add_row(_deg(si.angle_deg), _sq(spec, si.lo, 1), _bind(si.lo_binding, _LAM0), _sq(spec, si.hi, -1),
                      _bind(si.hi_binding, "unbounded" if math.isinf(si.hi) else "squeeze max"))
        else:
            t.add_row(_deg(si.angle_deg), Text("none", style="red"), "conflict: " + _bind(si.conflict, ""), "", "")
    return [t]


def _force(spec, v: float, side: int = 0) -> str:
    """F* (× F_nom), and in an SI config also in newtons: ``1.2 (5.88 N)``; ``side`` as in :func:`_inward`."""
    s = _val(v, side)
    if spec.is_si and math.isfinite(v):
        s += f" ({_val(spec.force_N(v), side, True)} N)"
    return s


def _moment(spec, v: float) -> str:
    """M* (× r F_nom), and in an SI config also in N·m."""
    s = _val(v)
    if spec.is_si and math.isfinite(v):
        s += f" ({_val(spec.moment_Nm(v))} N·m)"
    return s


def envelope_tables(spec, angle_deg, squeeze, directions) -> list:
    t = Table(title=f"Load capacity envelope of θ = {angle_deg:g}°, {_squeeze_text(spec, squeeze)}: tolerable F* "
                    "by direction α", box=box.SIMPLE_HEAVY, title_justify="left")
    unit = " (× F_nom; N)" if spec.is_si else " (× F_nom)"
    for c, j in (("α", "right"), ("F* from" + unit, "right"), ("bound by", "left"), ("F* to" + unit, "right"),
                 ("bound by", "left")):
        t.add_column(c, justify=_just(j))
    for alpha, band in directions:
        if band.is_empty:
            t.add_row(_deg(alpha), Text("none", style="red"), "", "", "")
        for n, iv in enumerate(band):
            t.add_row(_deg(alpha) if n == 0 else "", _force(spec, iv.lo, int(bool(iv.lo_binding))),
                      _bind(iv.lo_binding, "F* = 0"), _force(spec, iv.hi, -int(bool(iv.hi_binding))),
                      _bind(iv.hi_binding, "unbounded"))
    return [t]


def withstand_tables(spec, res) -> list:
    lo, hi = res.alpha
    width = hi - lo
    lo = lo % 360.0  # the arc as the user means it: 400:410 is [40°, 50°], -10:10 and 350:10 pass through 0°
    hi = lo + width
    arc = (f"[{lo:g}°, {hi - 360:g}°] (through 0°)" if hi > 360 and width < 360 else f"[{lo:g}°, {hi:g}°]")
    f0, f1, m0, m1 = (_force(spec, res.force[0]), _force(spec, res.force[1]), _moment(spec, res.moment[0]),
                      _moment(spec, res.moment[1]))
    head = (f"θ = {res.angle_deg:g}°, {_squeeze_text(spec, res.squeeze)} over α ∈ {arc}, "
            f"F* ∈ [{f0}, {f1}], M* ∈ [{m0}, {m1}]: ")
    verdict = Text("HOLDS for every load" if res.holds else "FAILS", style="bold green" if res.holds else "bold red")
    out: list = [Text.assemble((head, "bold"), verdict)]
    if res.unreachable:
        out.append(Text("the hand cannot take this pose: " + ", ".join(res.unreachable), style="red"))
        return out
    t = Table(title="Worst case of each constraint over the box", box=box.SIMPLE_HEAVY, title_justify="left")
    for c, j in (("constraint", "left"), ("min margin", "right"), ("at α", "right"),
                 ("F* (× F_nom" + ("; N)" if spec.is_si else ")"), "right"),
                 ("M* (× r F_nom" + ("; N·m)" if spec.is_si else ")"), "right")):
        t.add_column(c, justify=_just(j))
    for r in sorted(res.rows, key=lambda r: r.margin):
        t.add_row(r.name, Text(_val(r.margin), style="red" if r.margin < 0 else ""), _deg(r.angle_deg),
                  _force(spec, r.force), _moment(spec, r.moment))
    out.append(t)
    return out


def optimize_tables(spec, res) -> list:
    if res.best is None:
        return [Text(f"no grasp holds for any θ with λ' ≤ {res.squeeze_max:g}", style="bold red")]
    t = Table(title=f"Best grasps by {res.index} (λ' ≤ {res.squeeze_max:g})", box=box.SIMPLE_HEAVY,
              title_justify="left")
    for c, j in (("", "left"), ("θ", "right"), ("λ'", "right"), (res.index, "right"), ("active constraints", "left")):
        t.add_column(c, justify=_just(j))
    for n, o in enumerate([res.best] + list(res.others)):
        t.add_row("best" if n == 0 else f"local {n}", _deg(o.angle_deg), _sq(spec, o.squeeze), _val(o.value),
                  _bind(o.active, "none"), style="green" if n == 0 else None)
    t.caption = ("active constraints: those at their limit at that grasp, which bound the index "
                 "(none: no constraint is at its limit there)")
    t.caption_justify = "left"
    return [t]


def adaptive_tables(spec, bands, squeeze_max) -> list:
    lim = "unbounded" if math.isinf(squeeze_max) else f"≤ {squeeze_max:g}"
    t = Table(title=f"Adaptive squeeze (λ' re-chosen per load, {lim}): tolerable bands", box=box.SIMPLE_HEAVY,
              title_justify="left")
    for c, j in (("variable", "left"), ("from", "right"), ("bound by", "left"), ("to", "right"), ("bound by", "left"),
                 ("λ' needed at the ends", "left")):
        t.add_column(c, justify=_just(j))
    for var, b in bands.items():
        fmt = _deg if var == "alpha" else _val
        need = {x: (lo, hi) for x, lo, hi in b.end_squeeze}

        def at(x, need=need, fmt=fmt):
            if x not in need:
                return ""
            lo, hi = need[x]
            return "none" if lo is None else f"{fmt(x)}: [{_val(lo, 1)}, {_val(hi, -1)}]"

        if b.band.is_empty:
            t.add_row(var, Text("none", style="red"), "", "", "", "")
        for n, iv in enumerate(b.band):
            ends = "; ".join(e for e in (at(iv.lo), at(iv.hi)) if e)
            t.add_row(var if n == 0 else "", fmt(iv.lo, int(bool(iv.lo_binding))), _bind(iv.lo_binding, "domain"),
                      fmt(iv.hi, -int(bool(iv.hi_binding))),
                      _bind(iv.hi_binding, "domain"), ends)
    return [t]


# ------------------------------------------------------------------ motion
_MOTION_VERB = {"friction": "slips", "unisense": "lets go", "crush": "exceeds its crush limit",
                "torque": "exceeds its torque limit", "reach": "cannot reach", "clearance": "collides"}


def _t(v) -> str:
    return "—" if v is None else f"{v:.6g} s"


def _motion_sq(spec, v, side: int = 0) -> str:
    if math.isinf(v):
        return "unbounded"
    return f"{_val(spec.force_N(v), side, True)} N" if spec.is_si else _val(v, side)


def motion_speed_sentence(res) -> str:
    """"this move could run 1.23× faster before friction contact 1 slips at t = 0.42 s"."""
    if not res.static_holds:
        t, names = res.static_failure
        why = ", ".join(names) or "a constraint"
        return (f"even run slowly the grasp fails ({why} at t = {_t(t)} with the inertial loads removed): "
                "no speed-up, speed factor 0")
    if res.accel_scale is None:
        return "no constraint limits the speed: the grasp holds however fast this path is run"
    t, name = res.accel_limit
    verb = _MOTION_VERB.get(name.split(" ")[0], "fails")
    k = res.speed_factor
    if k >= 1:
        return (f"this move could run {k:.4g}× faster (accelerations × {res.accel_scale:.4g}) before {name} {verb} "
                f"at t = {_t(t)}")
    return (f"this move is too fast: it must run at most {k:.4g}× its speed (accelerations × "
            f"{res.accel_scale:.4g}); any faster and {name} {verb} at t = {_t(t)}")


def motion_tables(spec, res) -> list:
    """Verdict, load range, closest approach of each constraint, failing intervals, squeeze window, speed."""
    out: list = [_motion_verdict(spec, res), _motion_loads(spec, res), _motion_margins(spec, res)]
    if res.failing:
        out.append(_motion_failing(res))
    out.append(_motion_window(spec, res))
    out.append(Text.assemble(("How much faster? ", "bold"), motion_speed_sentence(res)))
    return out


def _motion_verdict(spec, res) -> Text:
    sq = f"λ' = {res.squeeze:.4g}"
    if spec.is_si:
        sq = f"λ = {_val(spec.force_N(res.squeeze))} N ({sq})"
    head = (f"Grasp θ = {res.angle_deg:g}°, {sq} along {printable(res.source)}: {res.samples} samples, "
            f"t = {res.t_range[0]:g} … {res.t_range[1]:g} s — ")
    if res.holds:
        verdict = Text("HOLDS at every sample", style="bold green")
    else:
        t0, names = res.first_failure
        verdict = Text(f"FAILS at {res.failures} sample{'s' if res.failures != 1 else ''}, first at t = {_t(t0)}: "
                       + _bind(names, ""), style="bold red")
    return Text.assemble((head, "bold"), verdict)


def _motion_loads(spec, res) -> Table:
    t = Table(title="Load along the move (object frame)", box=box.SIMPLE_HEAVY, title_justify="left")
    for c, j in (("quantity", "left"), ("min", "right"), ("at t", "right"), ("max", "right"), ("at t", "right")):
        t.add_column(c, justify=_just(j))

    def in_n(v):
        return f"{_val(v)} ({_val(spec.force_N(v))} N)"

    def in_nm(v):
        return f"{_val(v)} ({_val(spec.moment_Nm(v))} N·m)"

    rows = (("force", "F* = |F_ext| / (m g)", in_n if spec.is_si else _val),
            ("moment", "M* = M / (r m g)", in_nm if spec.is_si else _val),
            ("deviation_deg", "α − 180° (load direction)", lambda v: f"{v:+.3f}°"))
    for key, label, fmt in rows:
        (lo, lo_t), (hi, hi_t) = res.load_range[key]
        t.add_row(label, fmt(lo), _t(lo_t), fmt(hi), _t(hi_t))
    return t


def _motion_margins(spec, res) -> Table:
    t = Table(title="Closest approach of each constraint (smallest margin along the move; ≥ 0 holds)",
              box=box.SIMPLE_HEAVY, title_justify="left")
    for c, j in (("constraint", "left"), ("min margin", "right"), ("at t", "right"), ("holds", "left")):
        t.add_column(c, justify=_just(j))

    def order(r):
        geo = r[0].split(" ")[0] in ("reach", "clearance")
        return (geo, -math.inf if math.isnan(r[1]) else r[1] if not geo else 0.0)

    for name, m, at in sorted(res.worst, key=order):
        ok = math.isfinite(m) and m >= 0
        geo = name.split(" ")[0] in ("reach", "clearance")
        t.add_row(name, _margin(spec, name, m), "θ only" if geo else _t(at),
                  Text("yes", style="green") if ok else Text("NO", style="bold red"))
    return t


def _motion_failing(res) -> Table:
    t = Table(title="Where it fails (runs of consecutive failing samples)", box=box.SIMPLE_HEAVY,
              title_justify="left")
    for c, j in (("from t", "right"), ("to t", "right"), ("violated", "left")):
        t.add_column(c, justify=_just(j))
    shown = 20
    for a, z, names in res.failing[:shown]:
        t.add_row(_t(a), _t(z), _bind(names, ""))
    if len(res.failing) > shown:
        t.caption = f"… and {len(res.failing) - shown} more runs (all of them in --json)"
        t.caption_justify = "left"
    return t


def _motion_window(spec, res) -> Text:
    w = res.squeeze_window
    a, z = res.window_t
    if w is None:
        why = (f"no squeeze at all holds at t = {_t(a)}" if a == z else
               f"the squeeze needed at t = {_t(a)} exceeds the largest allowed at t = {_t(z)}")
        return Text(f"Constant squeeze: none holds at every sample — {why}", style="red")
    lo_why = f"needed at t = {_t(a)}" if a is not None else "squeeze ≥ 0"
    hi_why = f"at t = {_t(z)}" if z is not None else "unbounded"
    inside = w[0] <= res.squeeze <= w[1]
    return Text.assemble(
        f"Constant squeeze that holds at every sample: {_motion_sq(spec, w[0], 1)} ({lo_why}) … "
        f"{_motion_sq(spec, w[1], -1)} ({hi_why}); the chosen {_motion_sq(spec, res.squeeze)} is ",
        ("inside", "green") if inside else ("outside", "bold red"))
