"""Parameter sweeps: run a command over the grid of ``--set KEY=VALUES``.

Each axis's values are validated once, through the config models, exactly like
file values.  Axes that only change the grasp or the load (``grasp.angle_deg``,
``grasp.squeeze``, ``load.angle_deg``, ``load.moment``) are evaluated
vectorised, in chunks, for ``evaluate`` and ``squeeze``; every other axis
(limits, geometry) builds a new problem per value combination.  Records are
yielded one at a time, so memory stays flat however large the grid.
"""

from __future__ import annotations

__all__ = ["FAST_KEYS", "COMMANDS", "parse_set", "sweep", "sweep_jsonl"]

import itertools
import json
import math
import re

import numpy as np

from ..config import CONFIG_MAX_INT, load_config, read_toml
from ..errors import ConfigError, ConfigProblem, ModelError
from ..names import SWEEP_COMMANDS
from .ranges import DECIMAL, NONFINITE

FAST_KEYS = ("grasp.angle_deg", "grasp.squeeze", "load.angle_deg", "load.moment")
COMMANDS = SWEEP_COMMANDS
MAX_POINTS = 10**7
USES = {"evaluate": ("angle_deg", "squeeze"), "squeeze": ("angle_deg",), "tolerance": ("angle_deg", "squeeze"),
        "feasible": ()}
"""The ``[grasp]`` keys each command uses: the config or a ``--set`` axis must give them, no others."""


_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)
_BOOLEANS = {"true": True, "false": False}


def parse_set(text: str) -> tuple[str, list]:
    """``KEY=LO:HI:STEP`` (inclusive), ``KEY=V1,V2,…`` or ``KEY=V`` → (key, values).

    A value may be an array, as TOML writes it: ``object.semi_axes=[1.2,0.8],[1,1]``
    is two values, each a list (nested arrays too: ``hand.joint_limits_deg=[[..], ..]``).

    Each value is read as TOML would: an integer or a decimal in ASCII digits
    (``1``, ``-0.25``, ``1e-3``; ``inf`` and ``nan`` too, for validation to
    refuse), a boolean (``true``, ``false``, in any case), else a string (quotes
    dropped: ``hand.knuckles=out,in``).  Validation then names the field:
    ``²``, ``١`` or ``1_000`` are strings, never numbers.
    """
    shown = repr(text) if len(text) <= 80 else repr(text[:60] + "…")  # a 400-digit value is not echoed whole
    if "=" not in text:
        raise ModelError(f"--set {shown}: expected KEY=LO:HI:STEP or KEY=V1,V2,...")
    key, spec = text.split("=", 1)
    key = key.strip()
    if key.count(".") != 1 or not all(key.split(".")):
        raise ModelError(f"--set {shown}: KEY must be SECTION.KEY, e.g. limits.friction")

    def num(v):
        v = v.strip()
        if _INTEGER.fullmatch(v):
            if len(v.lstrip("+-0")) > 16 or abs(int(v)) > CONFIG_MAX_INT:  # as in a config file
                raise ModelError(f"--set {shown}: integer out of range: at most 2^53 = {CONFIG_MAX_INT} in "
                                 "magnitude; write larger values as floats, e.g. 1e20")
            return int(v)
        if DECIMAL.fullmatch(v) or NONFINITE.fullmatch(v):
            return float(v)
        if v.lower() in _BOOLEANS:
            return _BOOLEANS[v.lower()]
        return v.strip("'\"")  # strings (e.g. hand.knuckles=out,in) go to validation as strings

    if ":" in spec:
        from .ranges import range_values

        if spec.count(":") != 2:
            raise ModelError(f"--set {shown}: a range is LO:HI:STEP, e.g. {key}=0:1:0.25")
        for name, part in zip(("LO", "HI", "STEP"), (p.strip() for p in spec.split(":"))):
            if not (DECIMAL.fullmatch(part) or NONFINITE.fullmatch(part)):  # float() takes '١' and '1_0'
                raise ModelError(f"--set {shown}: {name} '{part}' is not a number (decimal digits 0-9, e.g. 0.25)")
        return key, range_values(spec, f"--set {shown}", max_points=MAX_POINTS)
    items = _top_level_items(spec, shown)
    if any(not v.strip() for v in items) and len(items) > 1:
        raise ModelError(f"--set {shown}: an empty value in the list (write V1,V2,…)")
    vals = [_array(v.strip(), num, shown) if v.strip().startswith("[") else num(v) for v in items if v.strip()]
    if not vals:
        raise ModelError(f"--set {shown}: no values")
    return key, vals


def _top_level_items(spec: str, shown: str) -> list[str]:
    """``spec`` split at the commas outside brackets: ``[1,2],[3,4]`` is two values."""
    items, depth, start = [], 0, 0
    for k, ch in enumerate(spec):
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
            if depth < 0:
                raise ModelError(f"--set {shown}: a ']' without its '[' (an array is [V1, V2, …])")
        elif ch == "," and depth == 0:
            items.append(spec[start:k])
            start = k + 1
    if depth:
        raise ModelError(f"--set {shown}: a '[' without its ']' (an array is [V1, V2, …])")
    items.append(spec[start:])
    return items


def _array(text: str, num, shown: str) -> list:
    """A TOML-style array value ``[V1, V2, …]`` (nested arrays too: ``[[-90, 90], [0, 170]]``)."""
    if not text.endswith("]"):
        raise ModelError(f"--set {shown}: '{text}' is not an array (write [V1, V2, …], nothing after the ']')")
    inner = text[1:-1]
    if not inner.strip():
        return []
    parts = _top_level_items(inner, shown)
    if any(not v.strip() for v in parts):
        raise ModelError(f"--set {shown}: an empty value in the array '{text}'")
    return [_array(v.strip(), num, shown) if v.strip().startswith("[") else num(v) for v in parts]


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
    return list({_key(v): v for v in values}.values())  # true is not 1: each is validated


def _key(v):
    """A hashable identity of a --set value: its type and value, arrays item by item."""
    if isinstance(v, list):
        return (list, tuple(_key(x) for x in v))
    return (type(v), v)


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
    for item in _blocks(source, sets, command, chunk, stdin, progress):
        if isinstance(item, dict):
            yield item
        else:
            yield from item.records()


def sweep_jsonl(source, sets, command: str = "evaluate", *, head: dict | None = None, chunk: int = 65536,
                stdin=None, progress=None, lines_per_write: int = 2048):
    """Yield the sweep as JSON Lines text, a few thousand lines per string.

    Byte-identical to ``json.dumps({**head, **record}, ensure_ascii=False,
    allow_nan=False, separators=(",", ":")) + "\n"`` for each record of
    :func:`sweep`, but one reused encoder, and the vectorised points formatted
    through one template per batch (a finite float's JSON text is its
    ``repr``), so 10⁶ points cost seconds, not tens of seconds.  Memory stays
    flat: at most ``lines_per_write`` lines are held at a time.

    Parameters
    ----------
    head : dict, optional
        Keys written first in every record (``schema``, ``command``).
    lines_per_write : int
        Lines joined into each yielded string (one ``write`` each).
    """
    enc = json.JSONEncoder(ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    head = head or {}
    pending: list[str] = []
    for item in _blocks(source, sets, command, chunk, stdin, progress):
        if isinstance(item, dict):
            pending.append(enc.encode({**head, **item}) + "\n")
            if len(pending) >= lines_per_write:
                yield "".join(pending)
                pending = []
            continue
        if pending:
            yield "".join(pending)
            pending = []
        yield from item.jsonl(enc, head, lines_per_write)
    if pending:
        yield "".join(pending)


def _blocks(source, sets, command, chunk, stdin, progress):
    """Slow-path records (dicts) and fast-path :class:`_Block` s, in grid order."""
    if command not in COMMANDS:
        import difflib

        near = difflib.get_close_matches(str(command), COMMANDS, n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise ModelError(f"--command: '{command}' is not one of {', '.join(COMMANDS)}{hint}")
    raw, name = read_toml(source, stdin=stdin)
    # validate every value of every axis once, naming the option on failure
    for key, values in sets:
        for v in _to_validate(key, values):
            try:
                load_config(raw, _nest(key, v))
            except ConfigError as exc:
                probs = [ConfigProblem(p.field, p.message) for p in exc.problems]
                shown = ("true" if v else "false") if isinstance(v, bool) else repr(v)  # as it was written
                raise ConfigError(f"--set {key}={shown} ({name})", probs) from None
    _need_grasp(raw, [k for k, _ in sets], command, name)
    total = math.prod(len(v) for _, v in sets)
    if total > MAX_POINTS:
        raise ModelError(f"--set: the grid has {total:.3g} points (the product of the axes), at most {MAX_POINTS} "
                         "are allowed")
    fast = [(k, v) for k, v in sets if k in FAST_KEYS and command in ("evaluate", "squeeze")]
    slow = [(k, v) for k, v in sets if (k, v) not in fast]
    n_fast = math.prod(len(v) for _, v in fast) if fast else 1
    done = 0
    for combo in itertools.product(*(v for _, v in slow)):
        over: dict = {}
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


class _Block:
    """One vectorised batch of grid points: the set columns and the results.

    ``cols`` is a list of per-point rows ``[set values…, results…]`` (floats);
    ``holds`` (evaluate) a list of bools.
    """

    def __init__(self, command, base, keys, names, rows, holds, si: bool = False):
        self.command, self.base, self.keys, self.names = command, base, keys, names
        self.rows, self.holds, self.si = rows, holds, si  # si: squeeze rows end with the interval in N

    def _record(self, r: int) -> dict:
        row, k = self.rows[r], len(self.keys)
        rec: dict = {"set": {**self.base, **dict(zip(self.keys, row[:k]))}}
        if self.command == "evaluate":
            rec["holds"] = self.holds[r]
            rec["margins"] = {n: (x if math.isfinite(x) else None) for n, x in zip(self.names, row[k:])}
        else:
            lo, hi = row[k], row[k + 1]
            rec["interval"] = None if math.isnan(lo) else [lo, None if math.isinf(hi) else hi]
            if self.si:
                lo_n, hi_n = row[k + 2], row[k + 3]
                rec["interval_N"] = None if math.isnan(lo_n) else [lo_n, None if math.isinf(hi_n) else hi_n]
        return rec

    def records(self):
        for r in range(len(self.rows)):
            yield self._record(r)

    def jsonl(self, enc, head, per_write):
        """The block's lines, ``per_write`` per string (see :func:`sweep_jsonl`)."""
        m = len(self.rows)
        if m == 0:
            return
        if len(set(self.keys)) != len(self.keys) or set(self.keys) & set(self.base) or (
                set(head) & {"set", "holds", "margins", "interval", "interval_N"}):
            lines = np.full(m, None, dtype=object)  # a key given twice: the dict path decides what survives
            kinds = np.full(m, -1)
        else:
            lines, kinds = self._lines(enc, head)
        for r in np.flatnonzero(kinds < 0).tolist():
            lines[r] = enc.encode({**head, **self._record(r)}) + "\n"
        for start in range(0, m, per_write):
            yield "".join(lines[start:start + per_write].tolist())

    def _lines(self, enc, head):
        """Every line of the block as an object array of str, and each row's kind.

        Vectorised over the block: each column's distinct values are turned into
        text once (a finite float's JSON text is its ``repr``; distinct by bit
        pattern, so -0.0 stays ``-0.0``), then the constant parts (encoded once)
        and the columns are concatenated element-wise.  Kind -1 marks a row these
        templates cannot write (a non-finite set value or margin); the caller
        encodes it from its dict.
        """
        k = len(self.keys)
        table = np.asarray(self.rows, float).reshape(len(self.rows), -1)

        def lit(obj) -> str:
            return enc.encode(obj)

        def text(j):
            u, inv = np.unique(np.ascontiguousarray(table[:, j]).view(np.int64), return_inverse=True)
            return np.array([repr(x) for x in u.view(np.float64).tolist()], dtype=object)[inv.reshape(-1)]

        line = np.full(len(table), lit(head)[:-1] + ("," if head else "") + '"set":' + lit(self.base)[:-1],
                       dtype=object)
        for j, key in enumerate(self.keys):
            line = line + (("," if j or self.base else "") + lit(key) + ":") + text(j)
        line = line + "}"
        sets_ok = np.isfinite(table[:, :k]).all(axis=1)
        if self.command == "evaluate":
            ok = sets_ok & np.isfinite(table[:, k:]).all(axis=1)
            line = line + np.where(np.asarray(self.holds, bool), ',"holds":true', ',"holds":false').astype(object)
            for j, name in enumerate(self.names):
                line = line + (("," if j else ',"margins":{') + lit(name) + ":") + text(k + j)
            line = line + ("}}\n" if self.names else ',"margins":{}}\n')
            return line, np.where(ok, 1, -1)
        lo, hi = table[:, k], table[:, k + 1]
        closed = np.isfinite(lo) & np.isfinite(hi)
        opened = np.isfinite(lo) & np.isposinf(hi)
        empty = np.isnan(lo)
        lo_t = text(k)
        interval = np.where(closed, "[" + lo_t + "," + text(k + 1) + "]",
                            np.where(opened, "[" + lo_t + ",null]", "null"))
        line = line + ',"interval":' + interval
        ok = sets_ok & (closed | opened | empty)
        if self.si:
            lo_n, hi_n = table[:, k + 2], table[:, k + 3]
            closed_n, opened_n = np.isfinite(lo_n) & np.isfinite(hi_n), np.isfinite(lo_n) & np.isposinf(hi_n)
            line = line + ',"interval_N":' + np.where(closed_n, "[" + text(k + 2) + "," + text(k + 3) + "]",
                                                      np.where(opened_n, "[" + text(k + 2) + ",null]", "null"))
            ok &= (closed_n == closed) & (opened_n == opened)  # else (an overflow to inf): the dict path
        return line + "}\n", np.where(ok, 1, -1)


def _need_grasp(raw: dict, keys, command: str, name: str) -> None:
    """Each ``[grasp]`` key ``command`` uses (:data:`USES`) is in the config or swept, before any record."""
    grasp = raw.get("grasp")
    given = grasp if isinstance(grasp, dict) else {}
    missing = [ConfigProblem(f"grasp.{key}", f"required by `sweep --command {command}`: add {key} to [grasp] or "
                                             f"pass --set grasp.{key}=V1,V2,…")
               for key in USES[command] if given.get(key) is None and f"grasp.{key}" not in keys]
    if missing:
        raise ConfigError(name, missing)


def _fast(spec, command, fast, base, n_fast, chunk):
    from ..evaluate import evaluate
    from ..squeeze import squeeze_range

    shape = tuple(len(v) for _, v in fast)
    axes = [np.asarray(v, float) for _, v in fast]
    keys = [k for k, _ in fast]
    si = spec.is_si
    conv = {"grasp.angle_deg": 1.0, "grasp.squeeze": 1.0 / spec.force_N(1.0) if si else 1.0, "load.angle_deg": 1.0,
            "load.moment": 1.0 / spec.moment_Nm(1.0) if si else 1.0}
    defaults = {"grasp.angle_deg": spec.grasp_angle_deg, "grasp.squeeze": spec.grasp_squeeze,
                "load.angle_deg": spec.load.angle_deg, "load.moment": spec.load.moment}
    for start in range(0, n_fast, chunk):
        idx = np.unravel_index(np.arange(start, min(n_fast, start + chunk)), shape) if shape else ()
        m = len(idx[0]) if shape else 1
        cols = {k: axes[i][idx[i]] for i, k in enumerate(keys)}
        val = {k: (cols[k] * conv[k] if k in cols else np.full(m, defaults[k] or 0.0)) for k in FAST_KEYS}
        setcols = [cols[k] for k in keys]
        if command == "evaluate":
            ev = evaluate(spec.problem, val["grasp.angle_deg"], val["grasp.squeeze"], val["load.angle_deg"], 1.0,
                          val["load.moment"])
            table = np.column_stack([*setcols, np.asarray(ev.margins, float).reshape(m, -1)])
            yield _Block(command, base, keys, list(ev.names), table.tolist(), np.asarray(ev.holds).tolist())
        else:
            lo, hi = squeeze_range(spec.problem, val["grasp.angle_deg"], val["load.angle_deg"], 1.0,
                                   val["load.moment"])
            lo, hi = np.asarray(lo, float).reshape(m), np.asarray(hi, float).reshape(m)
            extra = [spec.forces_N(lo, 1), spec.forces_N(hi, -1)] if si else []
            table = np.column_stack([*setcols, lo, hi, *extra])
            yield _Block(command, base, keys, [], table.tolist(), [], si)


def _slow_record(spec, command, base):
    from ..feasible import feasible_angles
    from ..tolerance import load_tolerance
    from .render_json import _scaled

    si = spec.is_si
    if command == "feasible":
        res = [feasible_angles(spec.problem, lam, spec.load) for lam in spec.feasible_squeezes]
        return {"set": base, "results": [{"squeeze": r.squeeze, **({"squeeze_N": spec.force_N(r.squeeze)} if si
                                                                   else {}),
                                          "feasible_deg": r.feasible.as_lists()} for r in res]}
    theta, lam = spec.need_grasp("sweep --command tolerance", angle="--set grasp.angle_deg=V1,V2,…",
                                 squeeze="--set grasp.squeeze=V1,V2,…")  # checked by _need_grasp already
    t = load_tolerance(spec.problem, theta, lam, spec.load)
    assert t.alpha is not None  # all three were asked for
    assert t.force is not None
    assert t.moment is not None
    rec = {"set": base, "alpha_deg": t.alpha.band.as_lists(), "force": t.force.band.as_lists(),
           "moment": t.moment.band.as_lists()}
    if si:  # as tolerance --json gives them: each end toward the inside, infinite ends null
        rec.update(force_N=_scaled(t.force.band, spec.force_N), moment_Nm=_scaled(t.moment.band, spec.moment_Nm))
    return rec
