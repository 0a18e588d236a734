"""Result objects → JSON-ready dicts (the JSON contract of README.md, schema-versioned).

Every function returns plain dicts/lists/floats; infinities become None
(JSON null) and the output of :func:`dumps` never contains NaN.
"""

from __future__ import annotations

__all__ = [
    "FEASIBLE_SCHEMA",
    "TOLERANCE_SCHEMA",
    "EVALUATE_SCHEMA",
    "CHECK_SCHEMA",
    "feasible_doc",
    "tolerance_doc",
    "evaluate_doc",
    "squeeze_doc",
    "envelope_doc",
    "withstand_doc",
    "optimize_doc",
    "check_doc",
    "dumps",
    "MOTION_SCHEMA",
    "motion_doc",
    "motion_jsonl",
]

import json
import math

from ..names import zeta_names
from ..problem import JOINTS

FEASIBLE_SCHEMA = "grasp2f.feasible/1"
TOLERANCE_SCHEMA = "grasp2f.tolerance/1"
EVALUATE_SCHEMA = "grasp2f.evaluate/1"
CHECK_SCHEMA = "grasp2f.check/1"
SQUEEZE_SCHEMA = "grasp2f.squeeze/1"
ENVELOPE_SCHEMA = "grasp2f.envelope/1"
WITHSTAND_SCHEMA = "grasp2f.withstand/1"
OPTIMIZE_SCHEMA = "grasp2f.optimize/1"


def _num(v):
    if v is None:
        return None
    v = float(v)
    return None if (math.isinf(v) or math.isnan(v)) else v


def _intervals(s):
    """Detailed interval list with bindings."""
    out = []
    for iv in s:
        d = {"lo": _num(iv.lo), "hi": _num(iv.hi), "lo_binding": list(iv.lo_binding),
             "hi_binding": list(iv.hi_binding)}
        out.append(d)
    return out


def _scaled(s, convert):
    """An IntervalSet's ``[[lo, hi], ...]`` in SI units: ``convert(x, side)`` (Spec.force_N, Spec.moment_Nm).

    Each end is converted toward the inside (``side``), so that the SI number
    typed back is a point of the set; infinite ends are null.
    """
    return [[None if math.isinf(iv.lo) else convert(iv.lo, 1), None if math.isinf(iv.hi) else convert(iv.hi, -1)]
            for iv in s]


def _load(spec, load):
    d = {"angle_deg": load.angle_deg, "force": load.force, "moment": load.moment}
    if spec.is_si:
        d["force_N"] = spec.force_N(load.force)
        d["moment_Nm"] = spec.moment_Nm(load.moment)
    return d


def _grasp(spec, angle_deg, squeeze):
    d = {"angle_deg": angle_deg, "squeeze": squeeze}
    if spec.is_si:
        d["squeeze_N"] = spec.force_N(squeeze)
    return d


def _head(schema, spec):
    return {"schema": schema, "source": spec.source, "units": spec.system}


def feasible_doc(spec, results) -> dict:
    """``grasp2f.feasible/1`` for a list of :class:`~grasp2f.FeasibleResult`."""
    doc = _head(FEASIBLE_SCHEMA, spec)
    doc["load"] = _load(spec, results[0].load if results else spec.load)
    doc["domain_deg"] = [0.0, 180.0]
    doc["results"] = []
    for r in results:
        item = {"squeeze": r.squeeze}
        if spec.is_si:
            item["squeeze_N"] = spec.force_N(r.squeeze)
        item["feasible_deg"] = r.feasible.as_lists()
        item["feasible"] = _intervals(r.feasible)
        item["constraints"] = {fam: s.as_lists() for fam, s in r.families.items()}
        item["by_constraint"] = {name: s.as_lists() for name, s in r.constraints.items()}
        doc["results"].append(item)
    return doc


def _band(spec, b, key):
    d = {"nominal": b.nominal, key: b.band.as_lists(), "intervals": _intervals(b.band),
         "constraints": {fam: s.as_lists() for fam, s in b.families.items()},
         "by_constraint": {name: s.as_lists() for name, s in b.constraints.items()}}
    if b.variable == "alpha":
        dev = b.deviation
        d["deviation_deg"] = None if dev is None else [dev.lo, dev.hi]
    if spec.is_si and b.variable == "force":
        d["band_N"] = _scaled(b.band, spec.force_N)
    if spec.is_si and b.variable == "moment":
        d["band_Nm"] = _scaled(b.band, spec.moment_Nm)
    return d


def tolerance_doc(spec, res) -> dict:
    """``grasp2f.tolerance/1`` for a :class:`~grasp2f.ToleranceResult`."""
    doc = _head(TOLERANCE_SCHEMA, spec)
    g = {"angle_deg": res.angle_deg, "squeeze": res.squeeze}
    if spec.is_si:
        g["squeeze_N"] = spec.force_N(res.squeeze)
    doc["grasp"] = g
    doc["load"] = _load(spec, res.load)
    doc["reachable"] = res.reachable
    doc["clear"] = res.clear
    doc["holds_at_nominal"] = res.holds_at_nominal
    doc["violated_at_nominal"] = list(res.violated)
    if res.alpha is not None:
        doc["alpha"] = _band(spec, res.alpha, "band_deg")
    if res.force is not None:
        doc["force"] = _band(spec, res.force, "band")
    if res.moment is not None:
        doc["moment"] = _band(spec, res.moment, "band")
    return doc


def adaptive_doc(spec, bands, squeeze_max) -> dict:
    """The ``adaptive`` block of ``grasp2f.tolerance/1`` (squeeze re-chosen per load)."""
    out = {"squeeze_max": _num(squeeze_max)}
    for var, b in bands.items():
        key = "band_deg" if var == "alpha" else "band"
        out[var] = {key: b.band.as_lists(), "intervals": _intervals(b.band),
                    "end_squeeze": [{"at": _num(x), "squeeze": None if lo is None else [_num(lo), _num(hi)]}
                                    for x, lo, hi in b.end_squeeze]}
    return out


def _squeeze_item(spec, si) -> dict:
    d = {"angle_deg": si.angle_deg,
         "interval": None if si.lo is None else [_num(si.lo), _num(si.hi)],
         "lo_binding": list(si.lo_binding), "hi_binding": list(si.hi_binding), "conflict": list(si.conflict)}
    if spec.is_si and si.lo is not None:
        d["interval_N"] = [_num(spec.force_N(si.lo, 1)), _num(spec.force_N(si.hi, -1))]
    return d


def squeeze_doc(spec, items, squeeze_max, sweep: bool) -> dict:
    """``grasp2f.squeeze/1``: one angle (top-level keys) or a sweep of angles."""
    doc = _head(SQUEEZE_SCHEMA, spec)
    doc["load"] = _load(spec, items[0].load if items else spec.load)
    doc["squeeze_max"] = _num(squeeze_max)
    if sweep:
        doc["sweep"] = [_squeeze_item(spec, si) for si in items]
    else:
        doc.update(_squeeze_item(spec, items[0]))
    return doc


def envelope_doc(spec, angle_deg, squeeze, step, directions) -> dict:
    """``grasp2f.envelope/1``: the F* band for each load direction."""
    doc = _head(ENVELOPE_SCHEMA, spec)
    doc["grasp"] = _grasp(spec, angle_deg, squeeze)
    doc["load"] = _load(spec, spec.load)
    doc["step_deg"] = step
    doc["directions"] = []
    for alpha, band in directions:
        d = {"angle_deg": alpha, "force_band": band.as_lists(), "intervals": _intervals(band)}
        if spec.is_si:
            d["force_band_N"] = _scaled(band, spec.force_N)
        doc["directions"].append(d)
    return doc


def withstand_doc(spec, res) -> dict:
    """``grasp2f.withstand/1``: verdict over a load box and the worst load."""
    doc = _head(WITHSTAND_SCHEMA, spec)
    doc["grasp"] = _grasp(spec, res.angle_deg, res.squeeze)
    doc["box"] = {"alpha_deg": list(res.alpha), "force": list(res.force), "moment": list(res.moment)}
    if spec.is_si:
        doc["box"]["force_N"] = [spec.force_N(v) for v in res.force]
        doc["box"]["moment_Nm"] = [spec.moment_Nm(v) for v in res.moment]
    doc["holds"] = res.holds
    doc["unreachable"] = list(res.unreachable)

    def row(r):
        d = {"constraint": r.name, "margin": _num(r.margin), "angle_deg": r.angle_deg, "force": r.force,
             "moment": r.moment}
        if spec.is_si:
            d["force_N"], d["moment_Nm"] = spec.force_N(r.force), spec.moment_Nm(r.moment)
        return d

    doc["worst"] = None if res.worst is None else row(res.worst)
    doc["constraints"] = [row(r) for r in res.rows]
    return doc


def optimize_doc(spec, res) -> dict:
    """``grasp2f.optimize/1``: the best grasp and the runner-up local optima."""
    doc = _head(OPTIMIZE_SCHEMA, spec)

    def opt(o):
        d = {"angle_deg": o.angle_deg, "squeeze": o.squeeze, "value": _num(o.value), "active": list(o.active)}
        if spec.is_si:
            d["squeeze_N"] = spec.force_N(o.squeeze)
            if res.index == "force_band":  # a width of F*: in newtons too
                d["value_N"] = _num(spec.force_N(o.value)) if math.isfinite(o.value) else None
            elif res.index == "moment_band":
                d["value_Nm"] = _num(spec.moment_Nm(o.value)) if math.isfinite(o.value) else None
        return d

    doc.update({"index": res.index, "squeeze_max": res.squeeze_max, "load": _load(spec, res.load),
                "best": None if res.best is None else opt(res.best), "others": [opt(o) for o in res.others],
                "evaluations": res.evaluations})
    if res.posture_deg is not None:  # chosen by --posture: the posture of the optima
        doc["posture_deg"] = list(res.posture_deg)
    return doc


def evaluate_doc(spec, ev, problem, quality=None) -> dict:
    """``grasp2f.evaluate/1`` for a scalar :class:`~grasp2f.Evaluation`."""
    from ..constraints import constraints_of

    doc = _head(EVALUATE_SCHEMA, spec)
    doc["grasp"] = {"angle_deg": float(ev.angle_deg), "squeeze": float(ev.squeeze)}
    doc["load"] = {"angle_deg": float(ev.load_angle_deg), "force": float(ev.force), "moment": float(ev.moment)}
    if spec.is_si:
        doc["grasp"]["squeeze_N"] = spec.force_N(float(ev.squeeze))
        doc["load"]["force_N"] = spec.force_N(float(ev.force))
        doc["load"]["moment_Nm"] = spec.moment_Nm(float(ev.moment))
    doc["holds"] = bool(ev.holds)
    f = ev.forces
    doc["contacts"] = [
        {"contact": i + 1, "normal": _num(f[2 * i]), "tangential": _num(f[2 * i + 1]),
         "friction_angle_deg": _num(ev.friction_angles_deg[i]),
         "friction_limit_deg": math.degrees(math.atan(problem.friction[i])),
         **({"normal_N": _num(spec.force_N(f[2 * i])), "tangential_N": _num(spec.force_N(f[2 * i + 1]))}
            if spec.is_si else {})}
        for i in range(2)
    ]
    if ev.joints_deg is not None:
        j, z = ev.joints_deg, ev.zeta_deg
        doc["reachable"] = bool(all(math.isfinite(v) for v in j))
        joints = problem.hand.joints if problem.hand is not None else JOINTS
        doc["joints_deg"] = {f"phi{n}": _num(v) for n, v in zip(joints, j)}
        doc["zeta_deg"] = {f"zeta{name}": _num(v) for name, v in zip(zeta_names(joints), z)}
        doc["torques"] = {f"joint{n}": _num(v) for n, v in zip(joints, ev.torques)}
        if spec.is_si:
            doc["torques_Nm"] = {f"joint{n}": _num(None if not math.isfinite(v) else spec.torque_Nm(v))
                                 for n, v in zip(joints, ev.torques)}
    if quality is not None:
        doc["quality"] = {"force_closure": quality.force_closure, "epsilon_l1": quality.epsilon_l1,
                          "disturbance_radius": _num(quality.disturbance_radius),
                          "disturbance_binding": quality.disturbance_binding,
                          "epsilon_linf": quality.epsilon_linf, "gws_volume": quality.gws_volume,
                          "min_singular": quality.min_singular, "grasp_isotropy": quality.grasp_isotropy,
                          "least_friction_closure": quality.least_friction_closure}
    fam = {c.name: c.family for c in constraints_of(problem)}
    doc["constraints"] = []
    for n, m in zip(ev.names, ev.margins.tolist()):
        d = {"name": n, "family": fam[n], "margin": _num(m), "holds": bool(m >= 0) if math.isfinite(m) else False}
        if spec.is_si and fam[n] in ("unisense", "friction", "crush"):  # a force row: its margin in N
            d["margin_N"] = _num(spec.force_N(m) if math.isfinite(m) else None)
        elif spec.is_si and fam[n] == "torque":
            d["margin_Nm"] = _num(spec.torque_Nm(m) if math.isfinite(m) else None)
        doc["constraints"].append(d)
    return doc


def check_doc(spec) -> dict:
    """``grasp2f.check/1``: the config resolved to the normalised form."""
    return {"schema": CHECK_SCHEMA, "source": spec.source, "valid": True, "units": spec.system,
            "force_scale_N": spec.force_scale, "config": spec.normalized_dict(),
            **({"config_given": spec.given} if spec.is_si and spec.given is not None else {})}


def _finite(doc):
    """``doc`` with every ±inf float as None (the contract's null); NaN is left to fail loudly."""
    if isinstance(doc, float):
        return None if math.isinf(doc) else doc
    if isinstance(doc, dict):
        return {k: _finite(v) for k, v in doc.items()}
    if isinstance(doc, (list, tuple)):
        return [_finite(v) for v in doc]
    return doc


def dumps(doc) -> str:
    """Serialise with no NaN/Infinity tokens (strict JSON).

    An infinity that reached the document (an SI value that overflows, say) is written as null, as the
    documents write every infinity; a NaN is a bug and raises ValueError.
    """
    try:
        return json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False)
    except ValueError:
        return json.dumps(_finite(doc), indent=2, ensure_ascii=False, allow_nan=False)


# ------------------------------------------------------------------ motion
MOTION_SCHEMA = "grasp2f.motion/1"


def _motion_squeeze(spec, lo, hi):
    """A normalised squeeze interval in the config's units (N for SI); None stays None."""
    if not spec.is_si:
        return [_num(lo), None if math.isinf(hi) else _num(hi)]
    return [_num(spec.force_N(lo, 1)), None if math.isinf(hi) else _num(spec.force_N(hi, -1))]


def motion_doc(spec, res) -> dict:
    """``grasp2f.motion/1``: the verdict on a whole trajectory (:class:`~grasp2f.motion.MotionResult`).

    Squeezes are in the config's units (N for SI; ``*_normalized`` keys give
    λ' = λ/(m g)); loads are F*, M* (normalised) with ``*_N`` / ``*_Nm`` in SI.
    """
    doc = _head(MOTION_SCHEMA, spec)
    b = res.body
    doc["trajectory"] = {"source": res.source, "columns": list(res.columns), "samples": res.samples,
                         "t_range": [res.t_range[0], res.t_range[1]]}
    doc["body"] = {"mass_kg": b.mass, "gravity": b.gravity, "radius_m": b.radius,
                   "inertia_kgm2": b.moment_of_inertia, "weight_N": b.weight}
    g = {"angle_deg": res.angle_deg, "squeeze": res.squeeze}
    if spec.is_si:
        g["squeeze_N"] = spec.force_N(res.squeeze)
    doc["grasp"] = g
    doc["squeeze_unit"] = "N" if spec.is_si else "normalized"
    doc["samples"] = res.samples
    doc["holds"] = res.holds
    doc["failures"] = res.failures
    doc["first_failure"] = (None if res.first_failure is None else
                            {"t": res.first_failure[0], "violated": list(res.first_failure[1])})
    doc["failing"] = [{"from_t": a, "to_t": z, "violated": list(v)} for a, z, v in res.failing]
    w = res.squeeze_window
    doc["squeeze_window"] = None if w is None else _motion_squeeze(spec, *w)
    doc["squeeze_window_normalized"] = None if w is None else [_num(w[0]), _num(w[1])]
    doc["squeeze_window_t"] = [res.window_t[0], res.window_t[1]]
    doc["squeeze_in_window"] = w is not None and w[0] <= res.squeeze <= w[1]
    doc["static_holds"] = res.static_holds
    doc["static_failure"] = (None if res.static_failure is None else
                             {"t": res.static_failure[0], "violated": list(res.static_failure[1])})
    doc["accel_scale"] = _num(res.accel_scale)
    doc["speed_factor"] = _num(res.speed_factor)
    doc["accel_limit"] = None if res.accel_limit is None else {"t": res.accel_limit[0],
                                                                "constraint": res.accel_limit[1]}
    doc["accel_range"] = None if res.accel_range is None else [_num(res.accel_range[0]), _num(res.accel_range[1])]
    load = {}
    for key, (lo, hi) in res.load_range.items():
        d = {"min": lo[0], "min_t": lo[1], "max": hi[0], "max_t": hi[1]}
        if spec.is_si and key == "force":
            d["min_N"], d["max_N"] = _num(spec.force_N(lo[0])), _num(spec.force_N(hi[0]))
        if spec.is_si and key == "moment":
            d["min_Nm"], d["max_Nm"] = _num(spec.moment_Nm(lo[0])), _num(spec.moment_Nm(hi[0]))
        load[key] = d
    doc["load"] = load
    doc["constraints"] = [{"name": n, "min_margin": _num(m), "t": t} for n, m, t in res.worst]
    return doc


def motion_jsonl(spec, block) -> str:
    """One compact JSON line per sample of a :class:`~grasp2f.motion.MotionBlock`.

    Keys: ``t``, ``alpha_deg`` (null where F* = 0), ``force`` (F*), ``moment``
    (M*), ``holds``, ``violated`` (names), ``squeeze`` ([lo, hi] in the
    config's units, hi null when unbounded; null when no squeeze holds).
    Formatted in bulk: floats as ``repr`` (what :func:`json.dumps` writes).
    """
    import numpy as np

    n = len(block)
    if n == 0:
        return ""
    viol = block.violated
    names = block.names
    code = viol @ (1 << np.arange(len(names), dtype=np.int64)) if len(names) < 63 else None
    if code is None:  # pragma: no cover - more constraints than bits
        vtxt = [json.dumps([nm for nm, v in zip(names, row) if v], ensure_ascii=False, separators=(",", ":"))
                for row in viol]
    else:
        uniq, inv = np.unique(code, return_inverse=True)
        texts = np.array([json.dumps([nm for b, nm in enumerate(names) if int(c) >> b & 1], ensure_ascii=False,
                                     separators=(",", ":"))
                          for c in uniq], dtype=object)
        vtxt = texts[inv].tolist()
    with np.errstate(over="ignore"):  # beyond the largest float in N: no squeeze / unbounded, as the summary
        lo, hi = ((spec.forces_N(block.squeeze_lo), spec.forces_N(block.squeeze_hi)) if spec.is_si
                  else (block.squeeze_lo, block.squeeze_hi))
    none = ~np.isfinite(lo)
    unb = np.isinf(hi)
    lo_l, hi_l = lo.tolist(), hi.tolist()
    if none.any() or unb.any():
        none_l, unb_l = none.tolist(), unb.tolist()
        sq = ["null" if e else (f"[{a!r},null]" if u else f"[{a!r},{b!r}]")
              for a, b, e, u in zip(lo_l, hi_l, none_l, unb_l)]
    else:
        sq = [f"[{a!r},{b!r}]" for a, b in zip(lo_l, hi_l)]
    al = block.alpha_deg.tolist()
    if np.any(block.force == 0):
        al = [None if f == 0 else a for a, f in zip(al, block.force.tolist())]
        al = ["null" if a is None else repr(a) for a in al]
        fmt_a = "{}"
    else:
        fmt_a = "{!r}"
    tmpl = ('{{"t":{!r},"alpha_deg":' + fmt_a + ',"force":{!r},"moment":{!r},"holds":{},"violated":{},'
            '"squeeze":{}}}\n')
    hold = ["true" if h else "false" for h in block.holds.tolist()]
    return "".join([tmpl.format(*r) for r in zip(block.t.tolist(), al, block.force.tolist(), block.moment.tolist(),
                                                   hold, vtxt, sq)])
