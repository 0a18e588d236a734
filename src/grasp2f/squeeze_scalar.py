"""The scalar squeeze interval: the one formula of every row, compiled to straight-line Python per problem.

:func:`grasp2f.squeeze_interval` evaluates one grasp.  On Python floats the
generic path (:func:`grasp2f.squeeze._ab_rows` with
:data:`~grasp2f.kinematics.MATH_OPS`) spends most of its ~30 µs in function
calls, small lists and attribute look-ups, not in arithmetic.  This module
removes that overhead without writing any formula a second time:

1. **Trace.**  :func:`~grasp2f.squeeze._ab_rows` — the same code the batch
   :func:`~grasp2f.squeeze_range` runs (contact forces, Eq. 3.39; finger poses;
   clearance; tip forces and joint torques, Eq. 3.132; the rows of
   :func:`~grasp2f.constraints.row_table`) — is run once per
   :class:`~grasp2f.GraspProblem` on symbolic values (:class:`Sym`) that
   record every arithmetic operation in order.
2. **Compile.**  The record becomes one straight-line Python function of
   (θ, L_x, L_y, M*): the problem's numbers (lengths, μ, limits, weights) as
   literals, common subexpressions computed once, unused values dropped.
   The operations, their operands and their order are those of the traced
   code, so every value is bit-identical to the generic scalar path.  The
   only simplifications are exact in IEEE arithmetic: operations on two
   constants are done once at compile time, ``x·1 → x``, ``x·(−1) → −x``,
   ``x/1 → x``, ``x − 0 → x``.
3. **Decide.**  The same function checks the pose (reach first; a pair
   clearance row max(u, v)/r by u ≥ 0 alone where that suffices, v only
   where it does not) and classifies each row a_k + b_k λ' ≥ 0, unrolled, as a
   lower or an upper bound, keeping the two best of each side (the two sides
   of a torque limit, whose b are exact negatives, by one sign test).  Binding
   names come from the best row, or from one more pass over the rows when the
   runner-up is within ``tie_rtol`` (symmetric grasps).  The verdicts are the
   generic ones, exactly (:func:`_classification`); the rare cases — a
   coefficient zero to ``zero_rtol`` (a row that always or never holds), one
   near it (|a/b| ≥ 0.5/zero_rtol) where it could decide, a non-finite
   value, ``zero_rtol`` outside [0, 1), a negative or nan ``tie_rtol`` — are
   handed to the generic path.

So the result is the generic path's result, bit for bit, binding names
included; ``tests/test_squeeze_scalar.py`` checks this, and agreement with
the batch :func:`~grasp2f.squeeze_range` to 1e-12, on thousands of random
problems and grasps.

Compiling costs 10–20 ms per problem (the trace, then Python's own
``compile`` of ~450 lines), about 400 calls of the generic path, so
:func:`~grasp2f.squeeze_interval` compiles a problem's kernel only on its
:data:`~grasp2f.squeeze.COMPILE_AFTER`-th call and caches it by identity (a
GraspProblem is frozen, so its rows never change).
"""

from __future__ import annotations

__all__ = ["Sym", "Tape", "TRACE_OPS", "ScalarKernel", "compile_kernel"]

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .constraints import GEOMETRIC, constraints_of, row_table
from .problem import GraspProblem

_BIN = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv,
        ">=": operator.ge, ">": operator.gt, "<=": operator.le, "<": operator.lt, "&": operator.and_}


class Tape:
    """The record of one trace: operations in the order they were done, each once (hash-consed).

    Attributes
    ----------
    ops : list of (str, str, tuple)
        (result name, operation, operands); an operand is a :class:`Sym`'s
        name or a constant (float or bool).
    """

    def __init__(self) -> None:
        self.ops: list[tuple[str, str, tuple]] = []
        self._memo: dict[tuple, Sym] = {}

    def input(self, name: str) -> Sym:
        """A named argument of the compiled function."""
        return Sym(self, name)

    def node(self, op: str, *args):
        """The value of ``op`` on ``args``: folded when every operand is a constant, else recorded once."""
        args = tuple(_const(a) for a in args)
        if not any(isinstance(a, Sym) for a in args):
            return _fold(op, args)
        simple = _identity(op, args)
        if simple is not None:
            return simple
        key = (op,) + tuple(a.name if isinstance(a, Sym) else ("k", repr(a)) for a in args)
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = Sym(self, f"v{len(self.ops)}")
            self.ops.append((hit.name, op, tuple(a.name if isinstance(a, Sym) else a for a in args)))
        return hit

    def render(self, stages, local=()) -> list[list[str]]:
        """Python statements computing each stage's outputs: one list of lines per stage.

        Parameters
        ----------
        stages : sequence of sequence of (Sym or constant)
            The values each stage needs (each stage may use the earlier ones').
        local : collection of int
            Stages that may not run (a branch): later stages do not rely on
            what they compute.

        Returns
        -------
        list of list of str
            Per stage, the assignments of the recorded values it needs and no
            earlier (non-local) stage computed, in recording order.  A value
            used once (not an output) is written into its user's expression
            instead of a variable of its own: Python evaluates the nested
            expression in the same order, with the same roundings.
        """
        table = {name: (op, args) for name, op, args in self.ops}
        order = {name: k for k, (name, _, _) in enumerate(self.ops)}
        seen: set[str] = set()
        every: set[str] = set()
        per_stage = []
        for k, outs in enumerate(stages):
            need = {o.name for o in outs if isinstance(o, Sym) and o.name in table} - seen
            stack = list(need)
            while stack:
                for arg in table[stack.pop()][1]:
                    if isinstance(arg, str) and arg in table and arg not in seen and arg not in need:
                        need.add(arg)
                        stack.append(arg)
            if k not in local:
                seen |= need
            every |= need
            per_stage.append(sorted(need, key=order.__getitem__))
        uses: dict[str, int] = {}
        for name in every:
            op, args = table[name]
            for arg, times in zip(args, _OCCURS.get(op, (1, 1, 1))):
                if isinstance(arg, str):
                    uses[arg] = uses.get(arg, 0) + times
        pinned = {o.name for outs in stages for o in outs if isinstance(o, Sym)}
        inline = {n for n in every if uses.get(n, 0) == 1 and n not in pinned}

        def text(arg):
            if isinstance(arg, str) and arg in inline:
                op, args = table[arg]
                return f"({_expr(op, tuple(text(a) for a in args), arg)})"
            return _lit(arg)

        return [[f"{n} = {_expr(*table[n][:1], tuple(text(a) for a in table[n][1]), n)}" for n in names
                 if n not in inline] for names in per_stage]


class Sym:
    """A traced float: arithmetic on it records the operation on its :class:`Tape` and returns a new Sym.

    Truth values and ``==`` are refused: a formula that branches on data
    cannot be traced into straight-line code (write the branch with an op of
    :data:`TRACE_OPS`), and the trace fails loudly instead of taking one side.
    """

    __slots__ = ("name", "tape")
    __array_ufunc__ = None  # numpy scalars defer to the reflected operators below

    def __init__(self, tape: Tape, name: str) -> None:
        self.tape, self.name = tape, name

    def __add__(self, o): return self.tape.node("+", self, o)
    def __radd__(self, o): return self.tape.node("+", o, self)
    def __sub__(self, o): return self.tape.node("-", self, o)
    def __rsub__(self, o): return self.tape.node("-", o, self)
    def __mul__(self, o): return self.tape.node("*", self, o)
    def __rmul__(self, o): return self.tape.node("*", o, self)
    def __truediv__(self, o): return self.tape.node("/", self, o)
    def __rtruediv__(self, o): return self.tape.node("/", o, self)
    def __neg__(self): return self.tape.node("neg", self)
    def __ge__(self, o): return self.tape.node(">=", self, o)
    def __gt__(self, o): return self.tape.node(">", self, o)
    def __le__(self, o): return self.tape.node("<=", self, o)
    def __lt__(self, o): return self.tape.node("<", self, o)
    def __and__(self, o): return self.tape.node("&", self, o)
    def __rand__(self, o): return self.tape.node("&", o, self)

    def __bool__(self):
        raise TypeError("a traced value has no truth value (the formula branches on data)")

    def __eq__(self, o):
        raise TypeError("a traced value cannot be compared with ==")

    __hash__ = object.__hash__


def _const(a):
    if isinstance(a, Sym | bool):
        return a
    if isinstance(a, int | float | np.floating | np.integer):
        return float(a)
    raise TypeError(f"cannot trace an operand of type {type(a).__name__}")


def _fold(op: str, args: tuple):
    """An operation on constants, done now exactly as the compiled code would do it."""
    if op in _BIN:
        return _BIN[op](*args)
    return _UNARY[op](*args)


def _identity(op: str, args: tuple):
    """x·1 → x, x·(−1) → −x, x/1 → x, x − 0 → x, x + (−y) → x − y: exact in IEEE arithmetic (else None).

    (IEEE 754 defines x − y as x + (−y), and addition commutes exactly.)
    """
    if op == "+":
        for x, y in (args, args[::-1]):
            neg = _negated(y)
            if isinstance(x, Sym) and neg is not None:
                return x.tape.node("-", x, neg)
    if op == "*":
        for x, k in (args, args[::-1]):
            if isinstance(x, Sym) and type(k) is float and k == 1.0:
                return x
            if isinstance(x, Sym) and type(k) is float and k == -1.0:
                return x.tape.node("neg", x)
    if op == "/" and type(args[1]) is float and args[1] == 1.0:
        return args[0]
    if op == "-" and type(args[1]) is float and args[1] == 0.0 and math.copysign(1.0, args[1]) > 0:
        return args[0]
    return None


def _negated(v):
    """y for a recorded −y, else None."""
    if not (isinstance(v, Sym) and v.name[0] == "v"):
        return None
    _, op, args = v.tape.ops[int(v.name[1:])]
    return Sym(v.tape, args[0]) if op == "neg" and isinstance(args[0], str) else None


_UNARY: dict[str, Callable[..., Any]] = {
    "neg": operator.neg,
    "sqrt": lambda v: math.sqrt(v) if v >= 0 else math.nan,
    "clip": lambda v, lo, hi: min(max(v, lo), hi),
    "maximum": lambda u, v: u if u >= v or v != v else v,
    "cond": lambda ok, v: v if ok else math.nan,
}


def _lit(a) -> str:
    if isinstance(a, str):
        return a
    if isinstance(a, bool):
        return repr(a)
    if a != a:
        return "nan"
    if a in (math.inf, -math.inf):
        return "inf" if a > 0 else "(-inf)"
    return f"({a!r})" if a < 0 or (a == 0 and math.copysign(1.0, a) < 0) else repr(a)


_OCCURS = {"sqrt": (2,), "clip": (2, 2, 2), "maximum": (2, 4)}
"""How often :func:`_expr` writes each operand of these operations (a value written twice is not inlined)."""


def _expr(op: str, x: tuple, name: str) -> str:
    """The Python expression of one recorded operation on rendered operands (:data:`~grasp2f.kinematics.MATH_OPS`)."""
    if op in _BIN:
        return f"{x[0]} {op} {x[1]}"
    if op == "neg":
        return f"-{x[0]}"
    if op == "sqrt":
        return f"_sqrt({x[0]}) if {x[0]} >= 0.0 else nan"
    if op == "clip":  # min(max(v, lo), hi) as Python's max and min decide it
        v, lo, hi = x
        return f"{hi} if {hi} < (w{name} := ({lo} if {lo} > {v} else {v})) else w{name}"
    if op == "maximum":
        return f"{x[0]} if {x[0]} >= {x[1]} or {x[1]} != {x[1]} else {x[1]}"
    if op == "cond":
        return f"{x[1]} if {x[0]} else nan"
    raise ValueError(op)


class _TraceOps:
    """:data:`~grasp2f.kinematics.MATH_OPS` on :class:`Sym` values: each operation recorded, not done."""

    @staticmethod
    def sqrt(v):
        return v.tape.node("sqrt", v) if isinstance(v, Sym) else _fold("sqrt", (_const(v),))

    @staticmethod
    def clip(v, lo, hi):
        return v.tape.node("clip", v, lo, hi) if isinstance(v, Sym) else _fold("clip", (_const(v), lo, hi))

    @staticmethod
    def maximum(u, v):
        t = u.tape if isinstance(u, Sym) else v.tape if isinstance(v, Sym) else None
        return t.node("maximum", u, v) if t is not None else _fold("maximum", (_const(u), _const(v)))

    @staticmethod
    def nan_unless(ok, v):
        t = ok.tape if isinstance(ok, Sym) else v.tape if isinstance(v, Sym) else None
        return t.node("cond", ok, v) if t is not None else _fold("cond", (ok, _const(v)))

    @staticmethod
    def arccos(v):
        raise TypeError("arccos is not traced (the pose kernel is algebraic)")

    arctan2 = arccos


TRACE_OPS = _TraceOps()
"""Operations for :func:`~grasp2f.kinematics.finger_poses` and :func:`~grasp2f.clearance.pose_clearance` on Syms."""


@dataclass(frozen=True)
class ScalarKernel:
    """A problem's compiled scalar squeeze interval (see the module docstring).

    Attributes
    ----------
    interval : callable
        ``interval(theta_deg, load, squeeze_max, zero_rtol, tie_rtol)`` → the
        :class:`~grasp2f.squeeze.SqueezeInterval` of
        :func:`~grasp2f.squeeze_interval` (arguments already checked).
    source : str
        The generated code (to read and debug).
    """

    interval: Callable[..., Any]
    source: str


def compile_kernel(problem: GraspProblem, generic: Callable[..., Any]) -> ScalarKernel:
    """Trace :func:`~grasp2f.squeeze._ab_rows` for ``problem`` and compile the scalar interval.

    Parameters
    ----------
    problem : GraspProblem
    generic : callable
        ``generic(problem, theta_deg, load, squeeze_max, zero_rtol, tie_rtol)``,
        the generic scalar path, which answers the rare cases.
    """
    from . import squeeze as sq
    from .contact import sincos_deg_scalar
    from .evaluate import _RAD

    tape = Tape()
    s, c, lx, ly, m = (tape.input(n) for n in ("s", "c", "lx", "ly", "m"))
    table = row_table(problem)
    xh_torques: list = []

    def columns(xs, const):
        if const == 0.0:
            xh_torques.extend(xs[4:])
        return [v.item() if isinstance(v, np.ndarray) else v for v in table.columns(xs, const, scaled=True)]

    a, b, geom = sq._ab_rows(problem, s, c, lx, ly, m, TRACE_OPS, columns)
    b = _unshifted(b)
    names = tuple(r.name for r in table.constraints)
    geo_names = tuple(r.name for r in constraints_of(problem) if r.family in GEOMETRIC)
    # the pose checks, cheapest first: reach, then the other rows (a pair row by its u alone, see _sufficient),
    # then the pair rows in full where their u did not decide; every failure names all failing rows
    early = [_sufficient(v) for v in geom]
    reach = [v for v, n in zip(geom, geo_names) if n.startswith("reach")]
    sure = [v for v, u, n in zip(geom, early, geo_names) if u is None and not n.startswith("reach")]
    us = [u for u in early if u is not None]
    lazy = [v for v, u in zip(geom, early) if u is not None]
    g_reach, g_all1, g_sure, g_all2, g_lazy, ab_stage = tape.render(
        [reach, geom, sure + us, geom, lazy, list(a) + b + xh_torques], local={1, 3, 4})
    body = ["sal, cal = _sincos(load.angle_deg)", "f = load.force", "lx = -f * sal", "ly = f * cal",
            "m = load.moment", "t = theta * " + repr(_RAD), "s = _sin(t)", "c = _cos(t)"]
    fails = f"return _fails(theta, load, ({', '.join(f'{v} < 0.0' for v in _out(geom))},))"
    for rows_, lines, all_lines in ((reach, g_reach, g_all1), (sure + us, g_sure, g_all2)):
        body += lines
        if rows_:
            checked = _out(rows_[: len(rows_) - (len(us) if rows_ is not reach else 0)])
            if checked:
                body += [f"if not ({' and '.join(f'{v} >= 0.0' for v in checked)}):", *_indent(all_lines, 1),
                         "    " + fails]
    if lazy:
        body += [f"if not ({' and '.join(f'{v} >= 0.0' for v in _out(us))}):", *_indent(g_lazy, 1),
                 f"    if not ({' and '.join(f'{v} >= 0.0' for v in _out(lazy))}):", "        " + fails]
    body += ab_stage + _classification(_out(a), _out(b), [_out(xh_torques)] if xh_torques else [], _negations(b))
    body += _decision(_out(a), _out(b))
    src = _function("interval", "theta, load, smax, zr, tr", body)
    env: dict[str, Any] = {"_sin": math.sin, "_cos": math.cos, "_sqrt": math.sqrt, "nan": math.nan, "inf": math.inf,
           "_sincos": sincos_deg_scalar, "_fails": _failing(sq._pose_fails, sq._new, geo_names), "_new": sq._new,
           "_general": lambda theta, load, smax, zr, tr: generic(problem, theta, load, smax, zr, tr),
           "NAMES": names, "ONE": tuple((n,) for n in names), "GEO": geo_names, "VR": sq.VERDICT_RTOL,
           "_make": object.__new__, "SI": sq.SqueezeInterval, "_set": sq._SET_DICT}
    exec(compile(src, f"<grasp2f squeeze kernel {id(problem):#x}>", "exec"), env)  # the source is built above
    return ScalarKernel(env["interval"], src)


def _failing(pose_fails, new, geo_names):
    """``fails(theta, load, mask)``: the pose-failure result, its names cached per mask (which rows are < 0)."""
    cache: dict[tuple, tuple] = {}

    def fails(theta, load, mask):
        bad = cache.get(mask)
        if bad is None:
            bad = cache[mask] = pose_fails(theta, load, geo_names, [-1.0 if b else 0.0 for b in mask]).conflict
        return new(theta, load, None, None, (), (), bad)

    return fails


_GENERAL = "return _general(theta, load, smax, zr, tr)"


def _classification(a: list[str], b: list[str], torques: list[list[str]], pairs: dict[int, int]) -> list[str]:
    """Lines sorting each row a_k + b_k λ' ≥ 0 into a lower or an upper bound, keeping the two best of each.

    The generic path (:func:`~grasp2f.squeeze._classify`) calls a row a lower
    bound when b > tol = zr·max(1, |a|, |b|), an upper bound when b < −tol,
    else (|b| ≤ tol) a row that always holds (a ≥ −tol) or never; a non-finite
    a or b never holds.  The bound is −a/b, kept here as q = a/b (−(a/b) =
    (−a)/b exactly): the two smallest q of the lower bounds (m1 ≤ m2, row ln),
    the two largest of the upper bounds (M1 ≥ M2, row hn).

    With 0 ≤ zr < 1, b > zr and |q| < K = 0.5/zr give zr·|a| < b, so b > tol
    (b > zr·|b| holds for b > 0): the generic verdict; likewise for b < −zr.
    A row with |b| > zr but |q| ≥ K (the generic path may call it a zero
    coefficient) is only ever a *loose* bound or an *extreme* one: a lower bound
    q ≥ K (λ' ≥ −K) cannot raise λ'min above 0 unless every lower bound is that
    loose, which gives λ'min = 0 with no binding name either way; the extreme
    cases — m1 ≤ −K, M1 ≥ K, M1 ≤ −K — and ties that reach |q| ≥ K (see
    :func:`_ties`) go to the generic path, as do |b| ≤ zr, a non-finite a (their
    sum is not finite) and a non-finite b (b of a force row is at most 2 in size;
    the torques are checked once).
    """
    out = ["if not (0.0 <= zr < 1.0 and tr >= 0.0):", "    " + _GENERAL,
           "nzr = -zr", "K = 0.5 / zr if zr > 0.0 else inf", "nK = -K"]
    for tq in torques:
        out += [f"tb = {' + '.join(tq)}", "if tb - tb != 0.0:", "    " + _GENERAL]
    out += [f"ta = {' + '.join(a)}", "if ta - ta != 0.0:", "    " + _GENERAL]
    out.append("m1 = m2 = inf; M1 = M2 = -inf; ln = hn = -1")

    def low(k):
        return [f"if (x := {a[k]} / {b[k]}) < m1: m2 = m1; m1 = x; ln = {k}", "elif x < m2: m2 = x"]

    def high(k):
        return [f"if (x := {a[k]} / {b[k]}) > M1: M2 = M1; M1 = x; hn = {k}", "elif x > M2: M2 = x"]

    done: set[int] = set()
    for k in range(len(a)):
        if k in done:
            continue
        j = pairs.get(k)  # b_j = −b_k exactly: b_k > zr ⟺ b_j < −zr
        out += [f"if {b[k]} > zr:", *_indent(low(k) + (high(j) if j is not None else []), 1),
                f"elif {b[k]} < nzr:", *_indent(high(k) + (low(j) if j is not None else []), 1),
                "else:", "    " + _GENERAL]
        done |= {k} if j is None else {k, j}
    out += ["if m1 <= nK or M1 >= K or (hn >= 0 and M1 <= nK):", "    " + _GENERAL]
    return out


def _ties(a: list[str], b: list[str], side: str, best: str) -> list[str]:
    """Lines naming every row of one side within tr·max(1, |bound|) of the bound (the generic ``_pick``)."""
    test = "> zr" if side == "lo" else "< nzr"
    q = "m1" if side == "lo" else "M1"
    out = [f"T = tr * ({best} if {best} > 1.0 else -{best} if {best} < -1.0 else 1.0)", "tie = []",
           "if not m1 + T < K:" if side == "lo" else "if not M1 - T > nK:",  # a tied row might have |q| ≥ K
           "    " + _GENERAL]
    for k, (ak, bk) in enumerate(zip(a, b)):
        out.append(f"if {bk} {test} and -T <= {ak} / {bk} - {q} <= T: tie.append(NAMES[{k}])")
    out.append(f"{side}_b = tuple(dict.fromkeys(tie))")
    return out


def _decision(a: list[str], b: list[str]) -> list[str]:
    """Lines of :func:`~grasp2f.squeeze._interval_from_rows` from the two best bounds of each side.

    |x − v| ≤ tol of the generic ``_pick`` is −tol ≤ q − q1 ≤ tol here (the
    same number: −(a/b) − (−q1) = −(q − q1) exactly); the names are gathered
    only when the runner-up is that close, else the best row alone binds.
    """
    def indent(lines, n):
        return ["    " * n + line for line in lines]

    lo_tie, hi_tie = _ties(a, b, "lo", "lo1"), _ties(a, b, "hi", "hi1")
    return [
        "lo1 = -m1; lo2 = -m2; hi1 = -M1; hi2 = -M2",
        "lo_b = hi_b = ()",
        "if ln < 0 or lo1 <= VR:  # 0 only to rounding: a λ'min of 1e-10 is a real bound",
        "    if ln >= 0 and -VR <= lo1:",
        "        lo_b = ONE[ln]",
        "        if lo1 - lo2 <= tr * (lo1 if lo1 > 1.0 else -lo1 if lo1 < -1.0 else 1.0):",
        *indent(lo_tie, 3),
        "    lo = 0.0",
        "else:",
        "    lo = lo1",
        "    lo_b = ONE[ln]",
        "    if lo1 - lo2 <= tr * (lo1 if lo1 > 1.0 else 1.0):",
        *indent(lo_tie, 2),
        "if hn < 0 or hi1 >= smax:",
        "    if hn >= 0 and abs(hi1 - smax) <= tr * max(1.0, abs(hi1)):",
        "        hi_b = ONE[hn]",
        "        if hi2 - hi1 <= tr * max(1.0, abs(hi1)):",
        *indent(hi_tie, 3),
        "    hi = smax",
        "else:",
        "    hi = hi1",
        "    hi_b = ONE[hn]",
        "    if hi2 - hi1 <= tr * (hi1 if hi1 > 1.0 else -hi1 if hi1 < -1.0 else 1.0):",
        *indent(hi_tie, 2),
        "if lo > hi + tr * (hi if hi > 1.0 else -hi if hi < -1.0 else 1.0):",
        "    return _new(theta, load, None, None, (), (), tuple(dict.fromkeys((lo_b or ('squeeze ≥ 0',))"
        " + (hi_b or ('squeeze ≤ max',)))))",
        "si = _make(SI)  # SqueezeInterval(theta, load, lo, max(lo, hi), lo_b, hi_b, ()), see squeeze._new",
        "_set(si, {'angle_deg': theta, 'load': load, 'lo': lo, 'hi': hi if hi > lo else lo, 'lo_binding': lo_b,"
        " 'hi_binding': hi_b, 'conflict': ()})",
        "return si",
    ]


def _negations(b: list) -> dict[int, int]:
    """Rows whose b is exactly the other's negated: k → j for b_k = −x, b_j = x or b_k = c·x, b_j = (−c)·x.

    The two sides of a joint's torque limit are such pairs; one test of b_k's sign classifies both.
    """
    def form(v):
        rec = v.tape.ops[int(v.name[1:])] if isinstance(v, Sym) and v.name[0] == "v" else None
        if rec is not None and rec[1] == "neg":
            return ("neg", rec[2][0])
        if rec is not None and rec[1] == "*" and type(rec[2][0]) is float and isinstance(rec[2][1], str):
            return ("mul", rec[2][0], rec[2][1])
        return ("is", v.name) if isinstance(v, Sym) else None

    forms = [form(v) for v in b]
    out: dict[int, int] = {}
    used: set[int] = set()
    for k, fk in enumerate(forms):
        for j, fj in enumerate(forms):
            if k in used or j in used or j == k or fk is None or fj is None:
                continue
            if (fk[0] == "neg" and fj == ("is", fk[1])) or (fk[0] == "mul" and fj[0] == "mul" and fj[2] == fk[2]
                                                            and fj[1] == -fk[1] and fk[1] != 0.0):
                out[k] = j
                used |= {k, j}
    return out


def _indent(lines: list[str], n: int) -> list[str]:
    return ["    " * n + line for line in lines]


def _sufficient(v):
    """For a geometric row ``maximum(u, w) / k`` (k > 0): u, whose u ≥ 0 already makes the row hold; else None."""
    rec = v.tape.ops[int(v.name[1:])] if isinstance(v, Sym) and v.name[0] == "v" else None
    if rec is None or rec[1] != "/" or not (type(rec[2][1]) is float and rec[2][1] > 0.0):
        return None
    num = rec[2][0]
    inner = v.tape.ops[int(num[1:])] if isinstance(num, str) and num[0] == "v" else None
    if inner is None or inner[1] != "maximum" or not isinstance(inner[2][0], str):
        return None
    return Sym(v.tape, inner[2][0])


def _unshifted(values) -> list:
    """``x + 0`` → ``x`` (only the sign of a zero changes: b is compared with ±zr, never divided by when 0)."""
    out = []
    for v in values:
        rec = v.tape.ops[int(v.name[1:])] if isinstance(v, Sym) and v.name[0] == "v" else None
        if rec is not None:
            _, op, args = rec
            if op == "+" and type(args[1]) is float and args[1] == 0.0:
                v = Sym(v.tape, args[0]) if isinstance(args[0], str) else args[0]
        out.append(v)
    return out


def _out(values) -> list[str]:
    return [_lit(v.name if isinstance(v, Sym) else v) for v in values]


def _function(name: str, args: str, body: list[str]) -> str:
    defaults = ", ".join(f"{k}={k}" for k in ("_sin", "_cos", "_sqrt", "nan", "inf", "_sincos", "_fails", "_new",
                                                "NAMES", "ONE", "GEO", "VR", "_make", "SI", "_set"))
    return f"def {name}({args}, {defaults}):\n" + "".join(f"    {line}\n" for line in body)
