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
   ``x/1 → x``, ``x − 0 → x``.  Two more use facts, not identities: each
   recorded value carries a range it provably lies in (:func:`_bounds`,
   from sin θ ∈ [sin 1e-9°/2, 1], cos θ ∈ [−1, 1]), so ``math.sqrt`` of a
   value that is never negative (a sum of squares, 1 − cos² of a clipped
   cosine) needs no guard; and past the reach check, a value that is nan
   where a finger cannot reach (``nan_unless(reach holds, v)``) is ``v``.
3. **Decide.**  The same function checks the pose (reach first; a pair
   clearance row max(u, v)/r by u ≥ 0 alone where that suffices, v only
   where it does not — also when naming the failing rows of a pose that
   fails) and classifies each row a_k + b_k λ' ≥ 0, unrolled, as a
   lower or an upper bound, keeping the two best of each side (the two sides
   of a torque limit, whose b are exact negatives, by one sign test; with
   zero_rtol a constant, :func:`~grasp2f.squeeze_function`, a b whose range
   lies beyond ±zero_rtol — b = sin θ, say — by none).  Binding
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
GraspProblem is frozen, so its rows never change);
:func:`~grasp2f.squeeze_function` compiles at once and returns the kernel
itself (~5 µs a call).
"""

from __future__ import annotations

__all__ = ["Sym", "Tape", "TRACE_OPS", "ScalarKernel", "compile_kernel", "trace"]

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .constraints import GEOMETRIC, constraints_of, row_table
from .problem import THETA_EDGE_DEG, GraspProblem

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
        self.ranges: dict[str, tuple[float, float]] = {}
        self.assigned: list[set[str]] = []  # by render(): the names each stage assigns
        self._memo: dict[tuple, Sym] = {}

    def input(self, name: str, lo: float = -math.inf, hi: float = math.inf) -> Sym:
        """A named argument of the compiled function, known to lie in [lo, hi] (or be nan)."""
        self.ranges[name] = (float(lo), float(hi))
        return Sym(self, name)

    def range_of(self, a) -> tuple[float, float]:
        """[lo, hi] containing every value of ``a`` that is not nan (a name, a Sym or a constant)."""
        if isinstance(a, Sym):
            a = a.name
        if isinstance(a, str):
            return self.ranges.get(a, _ANY)
        return (a, a) if isinstance(a, float) and a == a else _ANY

    def node(self, op: str, *args):
        """The value of ``op`` on ``args``: folded when every operand is a constant, else recorded once."""
        args = tuple(_const(a) for a in args)
        if not any(isinstance(a, Sym) for a in args):
            return _fold(op, args)
        simple = _identity(op, args)
        if simple is not None:
            return simple
        if op == "sqrt" and self.range_of(args[0])[0] >= 0.0:
            op = "sqrt+"  # never negative: math.sqrt needs no guard (nan stays nan)
        key = (op,) + tuple(a.name if isinstance(a, Sym) else ("k", repr(a)) for a in args)
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = Sym(self, f"v{len(self.ops)}")
            self.ops.append((hit.name, op, tuple(a.name if isinstance(a, Sym) else a for a in args)))
            bounds = _bounds(op, [self.range_of(a) for a in args], args)
            if bounds is not None:
                self.ranges[hit.name] = bounds
        return hit

    def true_given(self, rows) -> set[str]:
        """Recorded comparisons and conjunctions that are True wherever every one of ``rows`` is ≥ 0."""
        true: set[str] = set()
        names = {r.name for r in rows if isinstance(r, Sym)}
        for name, op, args in self.ops:
            if (op == ">=" and args[0] in names and type(args[1]) is float and args[1] <= 0.0) or \
                    (op == "&" and all(a is True or a in true for a in args)):
                true.add(name)
        return true

    def inline(self, v, available) -> str:
        """The expression of ``v`` written out whole, down to the names in ``available`` (no assignments)."""
        table = {name: (op, args) for name, op, args in self.ops}

        def text(arg):
            if isinstance(arg, str) and arg in table and arg not in available:
                op, args = table[arg]
                x = tuple(text(a) for a in args)
                if op == "maximum":  # its second operand once, by name (the same value, the same order)
                    return f"({x[0]} if {x[0]} >= (m{arg} := {x[1]}) or m{arg} != m{arg} else m{arg})"
                return f"({_expr(op, x, arg)})"
            return _lit(arg)

        return text(v.name if isinstance(v, Sym) else v)

    def render(self, stages, local=(), known=frozenset(), known_from=0) -> list[list[str]]:
        """Python statements computing each stage's outputs: one list of lines per stage.

        Parameters
        ----------
        stages : sequence of sequence of (Sym or constant)
            The values each stage needs (each stage may use the earlier ones').
        local : collection of int
            Stages that may not run (a branch): later stages do not rely on
            what they compute.
        known : set of str
            Recorded conditions that are True in the stages from
            ``known_from`` on (they run only after a check of them): there a
            ``cond(ok, v)`` with ``ok`` known is written as ``v``.
        known_from : int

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
        plain = {name: ("id", (args[1],)) for name, (op, args) in table.items()
                 if op == "cond" and args[0] in known}  # cond(True, v) is v
        tables = [dict(table, **plain) if k >= known_from and plain else table for k in range(len(stages))]
        order = {name: k for k, (name, _, _) in enumerate(self.ops)}
        seen: set[str] = set()
        per_stage = []
        uses: dict[str, int] = {}
        counted: set[tuple] = set()
        for k, outs in enumerate(stages):
            tk = tables[k]
            need = {o.name for o in outs if isinstance(o, Sym) and o.name in tk} - seen
            stack = list(need)
            while stack:
                for arg in tk[stack.pop()][1]:
                    if isinstance(arg, str) and arg in tk and arg not in seen and arg not in need:
                        need.add(arg)
                        stack.append(arg)
            if k not in local:
                seen |= need
            for name in need - {n for n in need if (n, tk[n]) in counted}:  # each form of a value once
                counted.add((name, tk[name]))
                op, args = tk[name]
                for arg, times in zip(args, _OCCURS.get(op, (1, 1, 1))):
                    if isinstance(arg, str):
                        uses[arg] = uses.get(arg, 0) + times
            per_stage.append(sorted(need, key=order.__getitem__))
        pinned = {o.name for outs in stages for o in outs if isinstance(o, Sym)}
        inline = {n for n in uses if uses[n] == 1 and n not in pinned}
        self.assigned = [{n for n in names if n not in inline} for names in per_stage]

        def text(arg, tk):
            if isinstance(arg, str) and arg in inline:
                op, args = tk[arg]
                return f"({_expr(op, tuple(text(a, tk) for a in args), arg)})"
            return _lit(arg)

        return [[f"{n} = {_expr(tables[k][n][0], tuple(text(a, tables[k]) for a in tables[k][n][1]), n)}"
                 for n in names if n not in inline] for k, names in enumerate(per_stage)]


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


_ANY = (-math.inf, math.inf)


def _bounds(op: str, ranges: list[tuple[float, float]], args: tuple) -> tuple[float, float] | None:
    """[lo, hi] containing every non-nan result of ``op`` on operands in ``ranges`` (None: not a number).

    Each bound is the operation on the operands' bounds in float arithmetic:
    a correctly rounded +, −, ·, /, √ is monotone in each operand (for a
    product or quotient, on each side of 0), so the rounded results lie
    between the rounded corner values.  Used only to prove a value never
    negative (:func:`math.sqrt` needs no guard) or of one sign (a row's
    λ'-coefficient is classified once, at compile time).
    """
    def ok(lo, hi):
        return (lo, hi) if lo == lo and hi == hi else _ANY

    if op in ("+", "-", "*", "/"):
        (a, b), (c, d) = ranges
        if op == "+":
            return ok(a + c, b + d)
        if op == "-":
            return ok(a - d, b - c)
        if op == "*" and isinstance(args[0], Sym) and isinstance(args[1], Sym) and args[0].name == args[1].name:
            lo = 0.0 if a <= 0.0 <= b else min(a * a, b * b)
            return ok(lo, max(a * a, b * b))
        if op == "/" and not (c > 0.0 or d < 0.0):
            return _ANY
        f = operator.mul if op == "*" else operator.truediv
        corners = [f(x, y) for x in (a, b) for y in (c, d)]
        return _ANY if any(v != v for v in corners) else (min(corners), max(corners))
    if op == "neg":
        return (-ranges[0][1], -ranges[0][0])
    if op in ("sqrt", "sqrt+"):
        lo, hi = ranges[0]
        return (math.sqrt(max(lo, 0.0)), math.sqrt(hi)) if hi >= 0.0 else _ANY
    if op == "clip":
        (lo, hi), k_lo, k_hi = ranges[0], args[1], args[2]
        if type(k_lo) is float and type(k_hi) is float:
            return (min(max(lo, k_lo), k_hi), min(max(hi, k_lo), k_hi))
        return _ANY
    if op == "maximum":
        (a, b), (c, d) = ranges
        return (min(a, c), max(b, d))
    if op == "cond":
        return ranges[1]
    return None


_UNARY: dict[str, Callable[..., Any]] = {
    "neg": operator.neg,
    "sqrt": lambda v: math.sqrt(v) if v >= 0 else math.nan,
    "sqrt+": math.sqrt,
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


_OCCURS = {"sqrt": (2,), "clip": (2, 2, 2), "maximum": (2, 4), "cond": (1, 1)}
"""How often :func:`_expr` writes each operand of these operations (a value written twice is not inlined)."""


def _expr(op: str, x: tuple, name: str) -> str:
    """The Python expression of one recorded operation on rendered operands (:data:`~grasp2f.kinematics.MATH_OPS`)."""
    if op in _BIN:
        return f"{x[0]} {op} {x[1]}"
    if op == "neg":
        return f"-{x[0]}"
    if op == "sqrt":
        return f"_sqrt({x[0]}) if {x[0]} >= 0.0 else nan"
    if op == "sqrt+":
        return f"_sqrt({x[0]})"
    if op == "id":
        return x[0]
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


def trace(problem: GraspProblem):
    """The problem's rows recorded on one :class:`Tape`: ``(tape, a, b, geom, torques)``.

    Inputs of the tape: ``s``, ``c`` (sin θ, cos θ, with θ within the edge
    bound: s ≥ sin(1e-9°)/2, −1 ≤ c ≤ 1) and the load ``lx``, ``ly``, ``m``.
    ``a``, ``b``: each constraint row's a_k + b_k λ' (b with a trailing
    ``+ 0`` dropped); ``geom``: the pose rows (reach, clearance);
    ``torques``: the torque rows' b before scaling, checked for finiteness.
    """
    from . import squeeze as sq
    from .evaluate import _RAD

    tape = Tape()
    # θ within the edge bound: sin θ ≥ sin(1e-9°) ≈ 1.7e-11 (half that, to be safe of rounding near 180°)
    s = tape.input("s", 0.5 * math.sin(THETA_EDGE_DEG * _RAD), 1.0)
    c = tape.input("c", -1.0, 1.0)
    lx, ly, m = (tape.input(n) for n in ("lx", "ly", "m"))
    table = row_table(problem)
    xh_torques: list = []

    def columns(xs, const):
        if const == 0.0:
            xh_torques.extend(xs[4:])
        return [v.item() if isinstance(v, np.ndarray) else v for v in table.columns(xs, const, scaled=True)]

    a, b, geom = sq._ab_rows(problem, s, c, lx, ly, m, TRACE_OPS, columns)
    return tape, a, _unshifted(b), geom, xh_torques


def compile_kernel(problem: GraspProblem, generic: Callable[..., Any],
                   fixed: tuple[float, float, float] | None = None) -> ScalarKernel:
    """Trace :func:`~grasp2f.squeeze._ab_rows` for ``problem`` and compile the scalar interval.

    Parameters
    ----------
    problem : GraspProblem
    generic : callable
        ``generic(problem, theta_deg, load, squeeze_max, zero_rtol, tie_rtol)``,
        the generic scalar path, which answers the rare cases.
    fixed : (squeeze_max, zero_rtol, tie_rtol) or None
        None: ``interval(theta_deg, load, squeeze_max, zero_rtol, tie_rtol)``
        with the arguments already checked (:func:`~grasp2f.squeeze_interval`).
        Else these three are compiled in as constants and ``interval`` is
        ``squeeze_at(angle_deg, load=NOMINAL_LOAD)``, which checks its own
        arguments (:func:`~grasp2f.squeeze_function`).
    """
    from . import squeeze as sq
    from .contact import sincos_deg_scalar
    from .evaluate import _RAD

    tape, a, b, geom, xh_torques = trace(problem)
    names = tuple(r.name for r in row_table(problem).constraints)
    geo_names = tuple(r.name for r in constraints_of(problem) if r.family in GEOMETRIC)
    # the pose checks, cheapest first: reach, then the other rows (a pair row by its u alone, see _sufficient),
    # then the pair rows in full where their u did not decide; every failure names all failing rows
    early = [_sufficient(v) for v in geom]
    reach = [v for v, n in zip(geom, geo_names) if n.startswith("reach")]
    sure = [v for v, u, n in zip(geom, early, geo_names) if u is None and not n.startswith("reach")]
    us = [u for u in early if u is not None]
    lazy = [v for v, u in zip(geom, early) if u is not None]
    # past the reach check, reach-guarded values (nan where a finger cannot reach) are the values themselves
    plain = [v for v, u in zip(geom, early) if u is None]
    g_reach, g_all1, g_sure, g_all2, g_lazy, ab_stage = tape.render(
        [reach, plain + us, sure + us, plain, lazy, list(a) + b + xh_torques], local={1, 3, 4},
        known=tape.true_given(reach), known_from=2)
    done = tape.assigned
    body = ["sal, cal = _sincos(load.angle_deg)", "f = load.force", "lx = -f * sal", "ly = f * cal",
            "m = load.moment", "t = theta * " + repr(_RAD), "s = _sin(t)", "c = _cos(t)"]

    def fails(available):
        # a pair row max(u, w)/k fails only where u does not hold: w is written out (and computed) only there
        tests = [f"{_lit(v.name)} < 0.0" if u is None else
                 f"(not {_lit(u.name)} >= 0.0 and {tape.inline(v, available)} < 0.0)" for v, u in zip(geom, early)]
        return f"return _fails(theta, load, ({', '.join(tests)},))"

    for rows_, lines, all_lines, available in ((reach, g_reach, g_all1, done[0] | done[1]),
                                               (sure + us, g_sure, g_all2, done[0] | done[2] | done[3])):
        body += lines
        if rows_:
            checked = _out(rows_[: len(rows_) - (len(us) if rows_ is not reach else 0)])
            if checked:
                body += [f"if not ({' and '.join(f'{v} >= 0.0' for v in checked)}):", *_indent(all_lines, 1),
                         "    " + fails(available)]
    if lazy:
        body += [f"if not ({' and '.join(f'{v} >= 0.0' for v in _out(us))}):", *_indent(g_lazy, 1),
                 f"    if not ({' and '.join(f'{v} >= 0.0' for v in _out(lazy))}):",
                 "        " + fails(done[0] | done[2] | done[4])]
    # with zero_rtol fixed, a λ'-coefficient whose range lies beyond ±zr has its sign known (b = sin θ, say)
    signs = [0] * len(b) if fixed is None or not 0.0 <= fixed[1] < 1.0 else \
        [1 if tape.range_of(v)[0] > fixed[1] else -1 if tape.range_of(v)[1] < -fixed[1] else 0 for v in b]
    body += ab_stage + _classification(_out(a), _out(b), [_out(xh_torques)] if xh_torques else [], _negations(b),
                                       fixed=fixed, signs=signs)
    body += _decision(_out(a), _out(b), signs)
    if fixed is None:
        src = _function("interval", "theta, load, smax, zr, tr", body)
    else:
        src = _closure("squeeze_at", "theta, load=NOMINAL", _checks(fixed) + body)
    env: dict[str, Any] = {"_sin": math.sin, "_cos": math.cos, "_sqrt": math.sqrt, "nan": math.nan, "inf": math.inf,
           "_sincos": sincos_deg_scalar, "_fails": _failing(sq._pose_fails, sq._new, geo_names), "_new": sq._new,
           "_general": lambda theta, load, smax, zr, tr: generic(problem, theta, load, smax, zr, tr),
           "NAMES": names, "ONE": tuple((n,) for n in names), "GEO": geo_names, "VR": sq.VERDICT_RTOL,
           "_make": object.__new__, "SI": sq.SqueezeInterval, "_set": sq._SET_DICT,
           "NOMINAL": sq.NOMINAL_LOAD, "Load": sq.Load, "_angle": sq._checked_angle, "_load": sq._checked_load}
    exec(compile(src, f"<grasp2f squeeze kernel {id(problem):#x}>", "exec"), env)  # the source is built above
    return ScalarKernel(env["interval"] if fixed is None else env["_make_squeeze_at"](env), src)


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


def _classification(a: list[str], b: list[str], torques: list[list[str]], pairs: dict[int, int],
                    fixed: tuple[float, float, float] | None = None, signs: list[int] | None = None) -> list[str]:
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
    if fixed is None:
        out = ["if not (0.0 <= zr < 1.0 and tr >= 0.0):", "    " + _GENERAL,
               "nzr = -zr", "K = 0.5 / zr if zr > 0.0 else inf", "nK = -K"]
    else:  # zero_rtol and tie_rtol are constants: the same test and the same K, done once here
        zr, tr = fixed[1], fixed[2]
        if not (0.0 <= zr < 1.0 and tr >= 0.0):
            return [_GENERAL]
        K = 0.5 / zr if zr > 0.0 else math.inf
        out = [f"nzr = {_lit(-zr)}", f"K = {_lit(K)}", f"nK = {_lit(-K)}"]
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
        sign = signs[k] if signs else 0
        if sign > 0:  # b_k > zr for every θ: a lower bound (and b_j an upper one)
            out += low(k) + (high(j) if j is not None else [])
        elif sign < 0:
            out += high(k) + (low(j) if j is not None else [])
        else:
            out += [f"if {b[k]} > zr:", *_indent(low(k) + (high(j) if j is not None else []), 1),
                    f"elif {b[k]} < nzr:", *_indent(high(k) + (low(j) if j is not None else []), 1),
                    "else:", "    " + _GENERAL]
        done |= {k} if j is None else {k, j}
    out += ["if m1 <= nK or M1 >= K or (hn >= 0 and M1 <= nK):", "    " + _GENERAL]
    return out


def _ties(a: list[str], b: list[str], side: str, best: str, signs: list[int] | None = None) -> list[str]:
    """Lines naming every row of one side within tr·max(1, |bound|) of the bound (the generic ``_pick``)."""
    test = "> zr" if side == "lo" else "< nzr"
    q = "m1" if side == "lo" else "M1"
    out = [f"T = tr * ({best} if {best} > 1.0 else -{best} if {best} < -1.0 else 1.0)", "tie = []",
           "if not m1 + T < K:" if side == "lo" else "if not M1 - T > nK:",  # a tied row might have |q| ≥ K
           "    " + _GENERAL]
    want = 1 if side == "lo" else -1
    for k, (ak, bk) in enumerate(zip(a, b)):
        sign = signs[k] if signs else 0
        if sign == -want:
            continue  # on the other side for every θ
        pre = "" if sign == want else f"{bk} {test} and "
        out.append(f"if {pre}-T <= {ak} / {bk} - {q} <= T: tie.append(NAMES[{k}])")
    out.append(f"{side}_b = tuple(dict.fromkeys(tie))")
    return out


def _decision(a: list[str], b: list[str], signs: list[int] | None = None) -> list[str]:
    """Lines of :func:`~grasp2f.squeeze._interval_from_rows` from the two best bounds of each side.

    |x − v| ≤ tol of the generic ``_pick`` is −tol ≤ q − q1 ≤ tol here (the
    same number: −(a/b) − (−q1) = −(q − q1) exactly); the names are gathered
    only when the runner-up is that close, else the best row alone binds.
    """
    def indent(lines, n):
        return ["    " * n + line for line in lines]

    lo_tie, hi_tie = _ties(a, b, "lo", "lo1", signs), _ties(a, b, "hi", "hi1", signs)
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


def _checks(fixed: tuple[float, float, float]) -> list[str]:
    """The argument checks of a :func:`~grasp2f.squeeze_function` callable, and its three constants."""
    smax, zr, tr = (_lit(v) for v in fixed)
    lo, hi = _lit(THETA_EDGE_DEG), _lit(180.0 - THETA_EDGE_DEG)
    return [f"if type(theta) is not float or not ({lo} <= theta <= {hi}):", "    theta = _angle(theta)",
            "if type(load) is not Load:", "    load = _load(load)", f"smax = {smax}", f"zr = {zr}", f"tr = {tr}"]


def _closure(name: str, args: str, body: list[str]) -> str:
    """``_make_{name}(env)``: the function ``name`` with every helper a closure variable (no extra parameters)."""
    free = ("_sin", "_cos", "_sqrt", "nan", "inf", "_sincos", "_fails", "_new", "NAMES", "ONE", "GEO", "VR", "_make",
            "SI", "_set", "NOMINAL", "Load", "_angle", "_load", "_general")
    return (f"def _make_{name}(env):\n" + "".join(f"    {k} = env[{k!r}]\n" for k in free)
            + f"    def {name}({args}):\n" + "".join(f"        {line}\n" for line in body) + f"    return {name}\n")


def _function(name: str, args: str, body: list[str]) -> str:
    defaults = ", ".join(f"{k}={k}" for k in ("_sin", "_cos", "_sqrt", "nan", "inf", "_sincos", "_fails", "_new",
                                                "NAMES", "ONE", "GEO", "VR", "_make", "SI", "_set"))
    return f"def {name}({args}, {defaults}):\n" + "".join(f"    {line}\n" for line in body)
