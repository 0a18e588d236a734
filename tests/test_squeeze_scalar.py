"""The compiled scalar squeeze interval equals the generic scalar path and the batch squeeze_range.

The compiled kernel (:mod:`grasp2f.squeeze_scalar`) is the one formula of every
row traced into straight-line code, plus an unrolled decision.  Here, on
thousands of random problems and grasps — no hand, no crush or torque limit
(λ'max unbounded), clearance off, knuckles in, per-contact friction including
μ = 0, huge limits, θ at the edges, loads at multiples of 90°, a finite
squeeze_max, symmetric grasps where bounds tie — it must give

* exactly the generic path's result (:func:`grasp2f.squeeze._generic`:
  ``_ab_rows`` on Python floats, every row classified by ``_classify`` and
  ``_pick``): the same floats bit for bit and the same binding names, and
* the batch :func:`~grasp2f.squeeze_range`'s interval to 1e-12 (relative).

Both the kernel's fast decision and its hand-offs to the generic path occur
(counted), so each is checked.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import grasp2f
from grasp2f import GraspProblem, Hand, Load, load_config
from grasp2f import squeeze as sq
from grasp2f.squeeze_scalar import TRACE_OPS, Tape, compile_kernel


def _problem(rng) -> GraspProblem:
    """A random problem: each limit family present or not, the hand in every variant."""
    kind = rng.integers(0, 6)
    mu = tuple(float(v) for v in rng.choice([0.0, 0.3, 1.0, 1.7], 2)) if rng.random() < 0.2 else \
        tuple(float(v) for v in rng.uniform(0.1, 1.6, 2))
    crush = None if kind in (1, 4) else tuple(float(v) for v in rng.uniform(0.6, 3.0, 2))
    if rng.random() < 0.1 and crush is not None:  # no limit, or limits whose rows have |a/b| ≈ 1/zero_rtol
        crush = (float(rng.choice([1e308, 1e11, 3e11, 1e12, 1e13])), float(rng.uniform(0.6, 3.0)))
    if kind == 2:
        return GraspProblem(float(rng.uniform(0.2, 0.8)), mu, crush)  # no hand
    h = float(rng.uniform(0.6, 1.8))
    r = float(rng.uniform(0.2, min(0.8, h - 0.05)))
    hand = Hand(float(rng.uniform(0.5, 2.0)), h, tuple(float(v) for v in rng.uniform(0.5, 1.6, 2)),
                tuple(float(v) for v in rng.uniform(0.5, 1.6, 2)),
                0.0 if rng.random() < 0.3 else float(rng.uniform(-25, 25)),
                "in" if rng.random() < 0.25 else "out", clearance=kind != 3)
    torque = None if kind in (4, 5) else tuple(float(v) for v in rng.uniform(0.3, 2.0, 4))
    if torque is not None and rng.random() < 0.1:
        torque = (float(rng.choice([1e11, 5e11, 1e12])),) + torque[1:]
    return GraspProblem(r, mu, crush, torque, hand)


def _grasps(rng, n):
    """θ (with the edges), α (a third at multiples of 90°), F* (some 0), M*."""
    th = rng.uniform(1.0, 179.0, n)
    th[: n // 10] = rng.choice([1e-9, 1e-6, 0.5, 90.0, 179.5, 180.0 - 1e-6, 180.0 - 1e-9], n // 10)
    al = np.where(rng.random(n) < 0.3, rng.integers(0, 4, n) * 90.0, rng.uniform(0.0, 360.0, n))
    f = np.where(rng.random(n) < 0.1, 0.0, rng.uniform(0.0, 1.5, n))
    m = np.where(rng.random(n) < 0.5, 0.0, rng.uniform(-0.3, 0.3, n))
    return th, al, f, m


def _counting(kernel_fn):
    """Wrap the generic hand-off of a compiled kernel to count its calls."""
    g = kernel_fn.__globals__
    inner = g["_general"]
    count = [0]

    def general(*args):
        count[0] += 1
        return inner(*args)

    g["_general"] = general
    return count


def _same_float(x, y) -> bool:
    return (x is None and y is None) or (x is not None and y is not None and
                                         (x == y or (math.isnan(x) and math.isnan(y))))


def _assert_equal(fast: sq.SqueezeInterval, slow: sq.SqueezeInterval):
    assert _same_float(fast.lo, slow.lo) and _same_float(fast.hi, slow.hi), (fast, slow)
    assert (fast.lo_binding, fast.hi_binding, fast.conflict) == (slow.lo_binding, slow.hi_binding, slow.conflict), \
        (fast, slow)
    assert fast == slow


def _close(x, y, rtol=1e-12) -> bool:
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    if math.isinf(x) or math.isinf(y):
        return x == y
    return abs(x - y) <= rtol * max(1.0, abs(x))


@pytest.mark.parametrize("seed", range(4))
def test_compiled_equals_generic_and_batch(seed):
    rng = np.random.default_rng(seed)
    fast_calls = handed_off = holds = unbounded = pose_fails = 0
    for _ in range(60):
        p = _problem(rng)
        kernel = compile_kernel(p, sq._generic).interval
        count = _counting(kernel)
        th, al, f, m = _grasps(rng, 25)
        smax = math.inf if rng.random() < 0.7 else float(rng.uniform(0.2, 3.0))
        lo, hi = sq.squeeze_range(p, th, al, f, m, squeeze_max=smax)
        for k in range(len(th)):
            load = Load(float(al[k]), float(f[k]), float(m[k]))
            before = count[0]
            fast = kernel(float(th[k]), load, smax, 1e-12, 1e-9)
            slow = sq._generic(p, float(th[k]), load, smax, 1e-12, 1e-9)
            _assert_equal(fast, slow)
            blo, bhi = (fast.lo, fast.hi) if fast.holds else (math.nan, math.nan)
            assert _close(blo, lo[k]) and _close(bhi, hi[k]), (p, th[k], load, fast, lo[k], hi[k])
            handed_off += count[0] > before
            fast_calls += count[0] == before
            holds += fast.holds
            unbounded += fast.holds and math.isinf(fast.hi)
            pose_fails += any(n.startswith(("reach", "clearance")) for n in fast.conflict)
    # every kind of answer occurred, most by the fast decision; the hand-offs are θ within 1e-6° of the edges
    # and the limits 1e11…1e308, whose rows have b zero to zero_rtol or |a/b| near 1/zero_rtol
    assert holds > 200 and unbounded > 10 and pose_fails > 500 and 1500 - holds - pose_fails > 50
    assert fast_calls > 1200 and handed_off > 30


def test_ties_name_every_binding_row():
    """A symmetric grasp: contacts 1 and 2 bind together (the tie pass of the fast decision, not the hand-off)."""
    p = load_config("configs/whalen1988.toml").problem
    kernel = compile_kernel(p, sq._generic).interval
    count = _counting(kernel)
    rng = np.random.default_rng(7)
    tied = 0
    for th in rng.uniform(60.0, 175.0, 300):
        for load in (Load(), Load(180.0, 0.5), Load(90.0, 0.3), Load(180.0, 1.0, 0.1)):
            fast = kernel(float(th), load, math.inf, 1e-12, 1e-9)
            _assert_equal(fast, sq._generic(p, float(th), load, math.inf, 1e-12, 1e-9))
            tied += len(fast.lo_binding) > 1 or len(fast.hi_binding) > 1
    assert tied > 300
    assert count[0] == 0
    # round angles, where a friction row's λ'-coefficient μ sin θ + cos θ is 0 to rounding (135°): handed off
    for th in (90.0, 100.0, 120.0, 135.0, 150.0, 161.565051177073):
        for load in (Load(), Load(180.0, 0.5), Load(90.0, 0.3)):
            _assert_equal(kernel(th, load, math.inf, 1e-12, 1e-9), sq._generic(p, th, load, math.inf, 1e-12, 1e-9))
    assert count[0] > 0
    # the thesis example: both crush contacts cap the squeeze at 3/√2 − 1/2
    si = kernel(135.0, Load(), math.inf, 1e-12, 1e-9)
    assert si.hi_binding == ("crush contact 1", "crush contact 2")
    assert abs(si.hi - (3 / math.sqrt(2) - 0.5)) <= 1e-15


def test_squeeze_max_and_tolerances():
    """squeeze_max binding or not (and 0, < 0, nan), ties at the cap, any tie_rtol and zero_rtol (odd ones: generic)."""
    p = load_config("configs/whalen1988.toml").problem
    kernel = compile_kernel(p, sq._generic).interval
    count = _counting(kernel)
    for th in np.linspace(80.0, 165.0, 69):
        full = kernel(float(th), Load(), math.inf, 1e-12, 1e-9)
        caps = [0.1, 1.0, 5.0, 0.0, -1.0, math.nan] + ([full.hi, full.hi * (1 + 1e-10)] if full.holds else [])
        for smax in caps:
            for zr, tr in ((1e-12, 1e-9), (1e-12, 1e-7), (1e-12, 0.0), (0.0, 1e-9), (1.0, 1e-9), (0.5, 1e-9),
                           (1e-12, math.inf), (1e-12, -1e-9), (1e-12, math.nan), (-1e-12, 1e-9), (math.nan, 1e-9)):
                load = Load(180.0, 0.7)
                _assert_equal(kernel(float(th), load, smax, zr, tr), sq._generic(p, float(th), load, smax, zr, tr))
    assert count[0] > 0  # zero_rtol ≥ 1 is handed off


def test_zero_coefficient_and_overflow_are_handed_off():
    """A row whose λ'-coefficient vanishes (μ sin θ = cos θ) and loads that overflow: the generic path decides.

    (A non-finite load cannot be built: Load refuses it, issue 20 §5; F* = 1e300 and 1.7e308 overflow inside.)
    """
    p = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5))
    kernel = compile_kernel(p, sq._generic).interval
    count = _counting(kernel)
    for th, load in ((45.0, Load()), (45.0, Load(0.0, 0.0)), (1e-9, Load(90.0, 1e300)), (90.0, Load(180.0, 1.7e308)),
                     (90.0, Load(170.0, 1.7e308, -1.7e308))):
        _assert_equal(kernel(th, load, math.inf, 1e-12, 1e-9), sq._generic(p, th, load, math.inf, 1e-12, 1e-9))
    assert count[0] >= 3


def test_public_function_compiles_after_a_while():
    """squeeze_interval answers by the generic path first, then compiles; the answers agree throughout."""
    p = load_config("configs/whalen1988.toml").problem
    p = GraspProblem(p.radius, p.friction, p.crush, p.torque, p.hand)  # a fresh problem: not cached yet
    thetas = np.linspace(60.0, 170.0, sq.COMPILE_AFTER + 50)
    for k, th in enumerate(thetas):
        si = sq.squeeze_interval(p, float(th))
        entry = sq._KERNELS[id(p)]
        assert (entry[3] is not None) == (k + 1 >= sq.COMPILE_AFTER) and entry[2] is None  # the defaults' kernel
        _assert_equal(si, sq._generic(p, float(th), Load(), math.inf, 1e-12, 1e-9))
    # other keywords: the general kernel, compiled on its first call now that the problem has had its 400
    for th in thetas[:20]:
        for kw in ({"squeeze_max": 1.2}, {"tie_rtol": 1e-7}, {"squeeze_max": float("inf")}, {"zero_rtol": 1e-12}):
            si = sq.squeeze_interval(p, float(th), Load(170.0, 0.8), **kw)
            assert sq._KERNELS[id(p)][2] is not None
            args = {"squeeze_max": math.inf, "zero_rtol": 1e-12, "tie_rtol": 1e-9, **kw}
            _assert_equal(si, sq._generic(p, float(th), Load(170.0, 0.8), args["squeeze_max"], args["zero_rtol"],
                                          args["tie_rtol"]))
    with pytest.raises(grasp2f.ModelError):  # the compiled paths check θ and load as the slow path does
        sq.squeeze_interval(p, 0.0)
    with pytest.raises(grasp2f.ModelError):
        sq.squeeze_interval(p, 90.0, (180.0, 1.0, 0.0), squeeze_max=2.0)


def test_the_trace_is_the_formula():
    """The tracer folds only exact identities, and refuses a formula that branches on data."""
    tape = Tape()
    x, y = tape.input("x"), tape.input("y")
    assert (x * 1.0) is x and (1.0 * x) is x and (x / 1.0) is x and (x - 0.0) is x
    assert x * 2.0 is tape.node("*", x, 2.0)  # each value recorded once
    assert 2.0 * 3.0 + 0.0 == 6.0 and tape.node("+", 2.0, 3.0) == 5.0
    with pytest.raises(TypeError):
        bool(x > y)
    with pytest.raises(TypeError):
        _ = x == y
    z = TRACE_OPS.clip(x, -1.0, 1.0)
    (lines,) = tape.render([[z, TRACE_OPS.sqrt(y), TRACE_OPS.maximum(x, y), TRACE_OPS.nan_unless(x >= 0.0, y)]])
    env = {"_sqrt": math.sqrt, "nan": math.nan}
    for xv, yv in ((0.3, 4.0), (-2.0, -1.0), (2.0, math.nan), (math.nan, 0.0)):
        loc = {"x": xv, "y": yv}
        exec("\n".join(lines), env, loc)  # the rendered statements of the trace
        vals = [loc[v.name] for v in (z, TRACE_OPS.sqrt(y), TRACE_OPS.maximum(x, y),
                                      TRACE_OPS.nan_unless(x >= 0.0, y))]
        want = [min(max(xv, -1.0), 1.0), math.sqrt(yv) if yv >= 0 else math.nan,
                xv if xv >= yv or yv != yv else yv, yv if xv >= 0.0 else math.nan]
        assert all(_same_float(u, w) for u, w in zip(vals, want)), (vals, want)


@pytest.mark.parametrize("seed", range(2))
def test_squeeze_function_equals_squeeze_interval(seed):
    """squeeze_function(problem, ...)(θ, load) is squeeze_interval(problem, θ, load, ...), bit for bit.

    Its kernel has squeeze_max, zero_rtol and tie_rtol compiled in (and the
    sign of each λ'-coefficient that the constant zero_rtol decides), so it is
    checked with odd constants too: zero and large (0.5, 0.999) tolerances, a cap of 0 (a cap < 0 and
    tolerances outside [0, 1) or nan are refused, issue 20 §5: tests/test_api_validation.py).
    """
    rng = np.random.default_rng(100 + seed)
    holds = pose_fails = 0
    for _ in range(40):
        p = _problem(rng)
        smax = [math.inf, float(rng.uniform(0.2, 3.0)), 0.0, 1e-9][int(rng.integers(0, 4)) if rng.random() < 0.3 else 0]
        zr, tr = [(1e-12, 1e-9), (0.0, 1e-9), (1e-12, 0.0), (0.999, 1e-9), (1e-3, 1e-6), (0.5, 1e-9),
                  (1e-12, 0.5)][int(rng.integers(0, 7)) if rng.random() < 0.3 else 0]
        at = grasp2f.squeeze_function(p, squeeze_max=smax, zero_rtol=zr, tie_rtol=tr)
        th, al, f, m = _grasps(rng, 25)
        for k in range(len(th)):
            load = Load(float(al[k]), float(f[k]), float(m[k]))
            got = at(float(th[k]), load)
            _assert_equal(got, sq._generic(p, float(th[k]), load, smax, zr, tr))
            _assert_equal(got, grasp2f.squeeze_interval(p, float(th[k]), load, squeeze_max=smax, zero_rtol=zr,
                                                        tie_rtol=tr))
            holds += got.holds
            pose_fails += any(n.startswith(("reach", "clearance")) for n in got.conflict)
    assert holds > 120 and pose_fails > 150


def test_squeeze_function_checks_its_arguments():
    p = load_config("configs/whalen1988.toml")
    at = grasp2f.squeeze_function(p)
    assert at(135) == at(135.0) == at(np.float64(135.0)) == grasp2f.squeeze_interval(p, 135.0)
    assert at(135.0) == at(135.0, Load())
    for bad in (0.0, 180.0, -5.0, math.nan, math.inf, 1e-10):
        with pytest.raises(grasp2f.ModelError, match="angle_deg must be a grasp angle"):
            at(bad)
    for bad_load in ((180.0, 1.0, 0.0), None, "180"):
        with pytest.raises(grasp2f.ModelError, match=r"load must be a grasp2f\.Load"):
            at(135.0, bad_load)
        with pytest.raises(grasp2f.ModelError, match=r"load must be a grasp2f\.Load"):
            grasp2f.squeeze_interval(p, 135.0, bad_load)
    with pytest.raises(grasp2f.ModelError, match="squeeze_max must be a number"):
        grasp2f.squeeze_function(p, squeeze_max="lots")
    with pytest.raises(grasp2f.ModelError, match="expected a GraspProblem"):
        grasp2f.squeeze_function("configs/whalen1988.toml")
    for not_a_problem in (None, "configs/whalen1988.toml", 3):  # also before any problem was asked (no shortcut)
        with pytest.raises(grasp2f.ModelError, match="expected a GraspProblem"):
            grasp2f.squeeze_interval(not_a_problem, 135.0)
    assert at.__name__ == "squeeze_at" and "squeeze_function" in at.__doc__


def test_value_ranges_of_the_trace_are_sound():
    """Every recorded value lies in the range the tracer proved for it (or is nan), on random inputs.

    The ranges drop math.sqrt's guard where the operand is never negative and
    fix a λ'-coefficient's sign at compile time, so an unsound range would be
    a wrong answer (or a ValueError from math.sqrt) on some grasp.
    """
    from grasp2f.squeeze_scalar import _BIN, _UNARY, trace

    rng = np.random.default_rng(5)
    checked = unguarded = 0
    for _ in range(30):
        p = _problem(rng)
        tape = trace(p)[0]
        for th in np.concatenate([rng.uniform(1e-9, 180.0 - 1e-9, 40), [1e-9, 180.0 - 1e-9, 90.0, 1e-6]]):
            t = float(th) * 0.017453292519943295
            env = {"s": math.sin(t), "c": math.cos(t)}
            env.update(zip(("lx", "ly", "m"), (float(v) for v in rng.normal(0.0, [1.0, 1.0, 0.3]) *
                                               (1e6 if rng.random() < 0.1 else 1.0))))
            for name in ("s", "c"):
                lo, hi = tape.ranges[name]
                assert lo <= env[name] <= hi
            for name, op, args in tape.ops:
                vals = tuple(env[a] if isinstance(a, str) else a for a in args)
                if op == "sqrt+":
                    assert not vals[0] < 0.0, (p, th, name)  # math.sqrt would raise
                    unguarded += 1
                v = _BIN[op](*vals) if op in _BIN else _UNARY[op](*vals)
                env[name] = v
                if name in tape.ranges and not isinstance(v, bool) and v == v:
                    lo, hi = tape.ranges[name]
                    assert lo <= v <= hi, (p, th, name, op, v, lo, hi)
                    checked += 1
    assert checked > 100_000 and unguarded > 1000


def test_alternating_problems_get_their_own_kernels():
    """The last-problem shortcut of squeeze_interval never answers for another problem (same grasps, two hands)."""
    base = load_config("configs/whalen1988.toml").problem
    one = GraspProblem(base.radius, base.friction, base.crush, base.torque, base.hand)
    two = GraspProblem(base.radius, (0.3, 0.3), base.crush, base.torque, base.hand)
    for p in (one, two):
        for th in np.linspace(60.0, 170.0, sq.COMPILE_AFTER):
            sq.squeeze_interval(p, float(th))
    assert sq._KERNELS[id(one)][3] is not None and sq._KERNELS[id(two)][3] is not None
    differ = 0
    for th in np.linspace(80.0, 165.0, 40):
        a, b = sq.squeeze_interval(one, float(th)), sq.squeeze_interval(two, float(th))
        _assert_equal(a, sq._generic(one, float(th), Load(), math.inf, 1e-12, 1e-9))
        _assert_equal(b, sq._generic(two, float(th), Load(), math.inf, 1e-12, 1e-9))
        differ += a != b
    assert differ > 30
