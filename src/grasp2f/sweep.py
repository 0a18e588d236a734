"""Parameter sweeps: run a command over the grid of ``--set KEY=VALUES``.

Each axis's values are validated once, through the config models, exactly like
file values.  Axes that only change the grasp or the load (``grasp.angle_deg``,
``grasp.squeeze``, ``load.angle_deg``, ``load.moment``) are evaluated
vectorised, in chunks, for ``evaluate`` and ``squeeze``; every other axis
(limits, geometry) builds a new problem per value combination.  Records are
yielded one at a time, so memory stays flat however large the grid.
"""

from __future__ import annotations

__all__ = ["FAST_KEYS", "COMMANDS", "parse_set", "sweep"]

import itertools
import math

import numpy as np

from .config import CONFIG_MAX_INT, load_config, read_toml
from .errors import ConfigError, ConfigProblem, ModelError

FAST_KEYS = ("grasp.angle_deg", "grasp.squeeze", "load.angle_deg", "load.moment")
COMMANDS = ("evaluate", "squeeze", "tolerance", "feasible")
MAX_POINTS = 10**7


def parse_set(text: str) -> tuple[str, list]:
    """``KEY=LO:HI:STEP`` (inclusive), ``KEY=V1,V2,…`` or ``KEY=V`` → (key, values)."""
    shown = repr(text) if len(text) <= 80 else repr(text[:60] + "…")  # a 400-digit value is not echoed whole
    if "=" not in text:
        raise ModelError(f"--set {shown}: expected KEY=LO:HI:STEP or KEY=V1,V2,...")
    key, spec = text.split("=", 1)
    key = key.strip()
    if key.count(".") != 1 or not all(key.split(".")):
        raise ModelError(f"--set {shown}: KEY must be SECTION.KEY, e.g. limits.friction")

    def num(v):
        v = v.strip()
        if v.lstrip("+-").isdigit():
            if len(v.lstrip("+-0")) > 16 or abs(int(v)) > CONFIG_MAX_INT:  # as in a config file
                raise ModelError(f"--set {shown}: integer out of range: at most 2^53 = {CONFIG_MAX_INT} in "
                                 "magnitude; write larger values as floats, e.g. 1e20")
            return int(v)
        try:
            return float(v)
        except ValueError:
            return v.strip("'\"")  # strings (e.g. hand.knuckles=out,in) go to validation as strings

    if ":" in spec:
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) != 3:
            raise ModelError(f"--set {shown}: a range is LO:HI:STEP, e.g. {key}=0:1:0.25")
        nums = []
        for name, part in zip(("LO", "HI", "STEP"), parts):
            try:
                v = float(part)
            except ValueError:
                raise ModelError(f"--set {shown}: {name} '{part}' is not a number") from None
            if not math.isfinite(v):
                raise ModelError(f"--set {shown}: {name} must be a finite number (got {part})")
            nums.append(v)
        lo, hi, step = nums
        if hi < lo:
            raise ModelError(f"--set {shown}: LO must not exceed HI (got LO {parts[0]}, HI {parts[1]})")
        if step <= 0:
            raise ModelError(f"--set {shown}: STEP must be > 0 (got {parts[2]})")
        count = (hi - lo) / step  # a float: a tiny STEP must not become a 300-digit integer
        if not count < MAX_POINTS:
            if not math.isfinite(count):
                raise ModelError(f"--set {shown}: HI − LO is larger than the largest float; narrow the range")
            raise ModelError(f"--set {shown}: STEP {parts[2]} gives {count + 1:.3g} values, at most {MAX_POINTS} "
                             f"are allowed (use STEP ≥ {(hi - lo) / (MAX_POINTS - 1):.3g})")
        n = int(math.floor(count + 1e-9)) + 1
        return key, [lo + k * step for k in range(n)]
    vals = [num(v) for v in spec.split(",") if v.strip()]
    if not vals:
        raise ModelError(f"--set {shown}: no values")
    return key, vals


def _nest(key, value):
    sec, k = key.split(".")
    return {sec: {k: value}}


def _merge(a, b):
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in a.items()}
    for sec, kv in b.items():
        out.setdefault(sec, {})
        out[sec] = {**out[sec], **kv}
    return out


def _to_validate(key, values):
    """The values of one axis that must pass validation for all of them to.

    A fast key's valid set is an interval of its one value (θ in (0°, 180°),
    λ' ≥ 0, α and M* finite), so its smallest and largest values stand for
    every value between: a 10⁶-point range is checked with two validations,
    not 10⁶.  Any other key: every distinct value.
    """
    if key in FAST_KEYS and values and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        nan = [v for v in values if v != v]
        return dict.fromkeys([min(values), max(values), *nan[:1]])
    return dict.fromkeys(values)


def sweep(source, sets, command: str = "evaluate", *, chunk: int = 65536, stdin=None, progress=None):
    """Yield one record (a dict) per grid point.

    Parameters
    ----------
    source : str
        Config path or ``-``.
    sets : list of (key, values)
        From :func:`parse_set`.
    command : {"evaluate", "squeeze", "tolerance", "feasible"}
    chunk : int
        Points evaluated per vectorised batch.
    progress : callable, optional
        ``progress(done, total)``.
    """
    if command not in COMMANDS:
        raise ModelError(f"--command: use one of {', '.join(COMMANDS)} (got {command!r})")
    raw, name = read_toml(source, stdin=stdin)
    # validate every value of every axis once, naming the option on failure
    for key, values in sets:
        for v in _to_validate(key, values):
            try:
                load_config(raw if not isinstance(raw, str) else raw, _nest(key, v))
            except ConfigError as exc:
                probs = [ConfigProblem(p.field, p.message) for p in exc.problems]
                raise ConfigError(f"--set {key}={v!r} ({name})", probs) from None
    total = math.prod(len(v) for _, v in sets)
    if total > MAX_POINTS:
        raise ModelError(f"--set: the grid has {total:.3g} points (the product of the axes), at most {MAX_POINTS} "
                         "are allowed")
    fast = [(k, v) for k, v in sets if k in FAST_KEYS and command in ("evaluate", "squeeze")]
    slow = [(k, v) for k, v in sets if (k, v) not in fast]
    n_fast = math.prod(len(v) for _, v in fast) if fast else 1
    done = 0
    for combo in itertools.product(*(v for _, v in slow)):
        over = {}
        for (k, _), v in zip(slow, combo):
            over = _merge(over, _nest(k, v))
        spec = load_config(raw, over)
        spec = spec.__class__(**{**spec.__dict__, "source": name})
        base = {k: v for (k, _), v in zip(slow, combo)}
        if command in ("evaluate", "squeeze"):
            yield from _fast(spec, command, fast, base, n_fast, chunk)
            done += n_fast
        else:
            yield _slow_record(spec, command, base)
            done += 1
        if progress is not None:
            progress(done, total)


def _fast(spec, command, fast, base, n_fast, chunk):
    from .evaluate import evaluate
    from .squeeze import squeeze_range

    if spec.grasp_angle_deg is None and "grasp.angle_deg" not in dict(fast):
        raise ModelError(f"{command} needs a grasp angle: add [grasp] or --set grasp.angle_deg=...")
    shape = tuple(len(v) for _, v in fast)
    axes = [np.asarray(v, float) for _, v in fast]
    keys = [k for k, _ in fast]
    f = spec.force_scale or 1.0
    conv = {"grasp.angle_deg": 1.0, "grasp.squeeze": 1.0 / f, "load.angle_deg": 1.0,
            "load.moment": 1.0 / (spec.problem.radius * f) if spec.is_si else 1.0}
    defaults = {"grasp.angle_deg": spec.grasp_angle_deg, "grasp.squeeze": spec.grasp_squeeze,
                "load.angle_deg": spec.load.angle_deg, "load.moment": spec.load.moment}
    for start in range(0, n_fast, chunk):
        idx = np.unravel_index(np.arange(start, min(n_fast, start + chunk)), shape) if shape else ()
        cols = {k: axes[i][idx[i]] for i, k in enumerate(keys)}
        val = {k: (cols[k] * conv[k] if k in cols else np.full(len(idx[0]) if shape else 1, defaults[k] or 0.0))
               for k in FAST_KEYS}
        m = len(idx[0]) if shape else 1
        if command == "evaluate":
            ev = evaluate(spec.problem, val["grasp.angle_deg"], val["grasp.squeeze"], val["load.angle_deg"], 1.0,
                          val["load.moment"])
            margins, holds = ev.margins.tolist(), ev.holds.tolist()
            for r in range(m):
                rec = {"set": {**base, **{k: float(cols[k][r]) for k in keys}}, "holds": holds[r],
                       "margins": {n: (None if not math.isfinite(x) else x) for n, x in zip(ev.names, margins[r])}}
                yield rec
        else:
            lo, hi = squeeze_range(spec.problem, val["grasp.angle_deg"], val["load.angle_deg"], 1.0,
                                   val["load.moment"])
            lo, hi = lo.tolist(), hi.tolist()
            for r in range(m):
                iv = None if math.isnan(lo[r]) else [lo[r], None if math.isinf(hi[r]) else hi[r]]
                yield {"set": {**base, **{k: float(cols[k][r]) for k in keys}}, "interval": iv}


def _slow_record(spec, command, base):
    from .feasible import feasible_angles
    from .tolerance import load_tolerance

    if command == "feasible":
        res = [feasible_angles(spec.problem, lam, spec.load) for lam in spec.feasible_squeezes]
        return {"set": base, "results": [{"squeeze": r.squeeze, "feasible_deg": r.feasible.as_lists()} for r in res]}
    if spec.grasp_angle_deg is None:
        raise ModelError("tolerance needs a grasp: add [grasp] or --set grasp.angle_deg=... and grasp.squeeze=...")
    t = load_tolerance(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load)
    return {"set": base, "alpha_deg": t.alpha.band.as_lists(), "force": t.force.band.as_lists(),
            "moment": t.moment.band.as_lists()}
