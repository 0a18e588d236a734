"""grasp2f benchmarks: the bounds of issue 21, then throughput, start-up and scaling.

Run from the repository root after ``pip install -e '.[test]' highspy``:

    python benchmarks/run.py                # the bounds table, then every other section (minutes on 2 cores)
    python benchmarks/run.py --bounds-only  # the bounds table and its details only
    python benchmarks/run.py --quick        # smaller sizes, fewer rounds: a smoke test (ratios indicative)

Every ratio is measured in this one run on this machine; ratios are medians of
ratios of timings taken side by side, so that a load that comes and goes hits
both sides.  Not part of the test suite.

The bounds (issue 21):

| measure | bound |
|---|---|
| ``evaluate`` / one ``np.sin``, 10⁵ and 10⁶ grasps | ≤ 30× |
| ``squeeze_range`` / one ``np.sin``, 10⁶ | ≤ 40× |
| scalar ``squeeze_interval`` vs one warm persistent-highspy LP solve | ≥ 10× faster |
| batch ``squeeze_range`` vs the best LP loop | ≥ 300×, 0 disagreements on 10⁴ grasps |
| CLI start-up / a one-option typer command validating one pydantic model | ≤ 1.15× |

The LP is Kerr–Roth's over the contact forces C (friction, unisense, crush and
torque rows), built from grasp2f's public building blocks (``grasp_matrix``,
``joint_torques``; reach and clearance from ``evaluate``): once as a persistent
``highspy`` model re-solved warm per grasp (the fastest LP loop we know), once
with ``scipy.optimize.linprog`` (HiGHS too, a new model per solve).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

import grasp2f
from grasp2f import GraspProblem, Hand

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs" / "whalen1988.toml"


def random_problem(rng):
    hand = Hand(float(rng.uniform(0.8, 1.5)), float(rng.uniform(0.8, 1.5)), tuple(rng.uniform(0.8, 1.4, 2)),
                tuple(rng.uniform(0.8, 1.4, 2)), float(rng.uniform(-10, 10)), "out")
    return GraspProblem(0.5, tuple(rng.uniform(0.4, 1.5, 2)), tuple(rng.uniform(1.0, 3.0, 2)),
                        tuple(rng.uniform(0.5, 2.0, 4)), hand)


# -- the LP: data from the public API --------------------------------------------------------------------------

def _pose_ok(problem, th_rad):
    """Both fingers reach and clear (grasp2f's reach and clearance rows ≥ 0): the pose check the LP cannot do."""
    if problem.hand is None:
        return np.ones(np.shape(th_rad), bool)
    ev = grasp2f.evaluate(problem, np.degrees(th_rad), 0.0)
    geo = [k for k, name in enumerate(ev.names) if name.split()[0] in ("reach", "clearance")]
    return np.all(ev.margins[..., geo] >= 0.0, axis=-1)  # nan (unreachable) fails


def _torque_map(problem, th_rad):
    """T with τ' = T C' (rows joints 1, 2, 4, 5; columns C'1n, C'1t, C'2n, C'2t), from joint_torques by linearity."""
    th = np.asarray(th_rad, float)
    cols = [grasp2f.joint_torques(problem.hand, problem.radius, th, np.broadcast_to(e, th.shape + (4,)))
            for e in np.eye(4)]
    return np.stack(cols, -1)  # (..., 4 joints, 4 force components)


def lp_squeeze(problem, theta_deg, alpha_deg, force, moment):
    """(λ'min, λ'max) by two scipy ``linprog`` (HiGHS) solves; (nan, nan) when no squeeze holds."""
    th = math.radians(theta_deg)
    if not _pose_ok(problem, np.array(th)):
        return math.nan, math.nan
    W = grasp2f.grasp_matrix(th, 1.0)
    a = math.radians(alpha_deg)
    b_eq = -np.array([-force * math.sin(a), force * math.cos(a), moment])
    A, b = [], []
    for i in range(2):
        mu = problem.friction[i]
        for row in ([-1, 0], [-mu, 1], [-mu, -1], [1, 0]):
            r = [0.0] * 4
            r[2 * i], r[2 * i + 1] = row
            A.append(r)
        b += [0.0, 0.0, 0.0, problem.crush[i] if problem.crush is not None else math.inf]
    if problem.torque is not None:
        T = _torque_map(problem, np.array(th))
        for j in range(4):
            A += [list(T[j]), list(-T[j])]
            b += [problem.torque[j], problem.torque[j]]
    keep = [k for k, v in enumerate(b) if math.isfinite(v)]
    A, b = np.array(A)[keep], np.array(b)[keep]
    s, c = math.sin(th), math.cos(th)
    obj = np.array([s, c, s, -c]) / 2.0  # λ' = n̂·C / |n̂|²
    out = []
    for sign in (1.0, -1.0):
        r = linprog(sign * obj, A_ub=A, b_ub=b, A_eq=W, b_eq=b_eq, bounds=[(None, None)] * 4, method="highs")
        if r.status == 2:  # infeasible
            return math.nan, math.nan
        if r.status == 3:  # unbounded
            out.append(-sign * math.inf)
            continue
        if r.status != 0:
            return math.nan, math.nan
        out.append(sign * r.fun)
    lo, hi = max(out[0], 0.0), out[1]
    return (lo, hi) if lo <= hi + 1e-9 * max(1.0, abs(hi)) else (math.nan, math.nan)


def timeit(fn, repeat=5):
    """The best of ``repeat`` timings of ``fn()``, with the cyclic GC off while timing (as :mod:`timeit` does)."""
    import gc

    ts = []
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t)
    finally:
        if enabled:
            gc.enable()
    return min(ts)


def _quiet(make):
    """``make()`` with the C-level stdout silenced (HiGHS prints a banner when a model is created)."""
    import os

    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        return make()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


class HighsSqueezeLP:
    """The Kerr–Roth LP over C as one persistent HiGHS model (``highspy``), the fastest LP loop we know.

    Built once per problem; per grasp only the θ-dependent coefficients (grasp
    matrix, torque map), the equality bounds (the load) and the cost change,
    and the model is re-solved (warm start).  The pose check (reach and
    clearance) is grasp2f's, prepared with the θ data outside the timing.
    """

    def __init__(self, problem):
        import highspy

        self.hs, self.problem = highspy, problem
        h = self.h = _quiet(highspy.Highs)
        h.setOptionValue("output_flag", False)
        h.setOptionValue("presolve", "off")  # an unbounded LP is reported as unbounded, not "or infeasible"
        inf = highspy.kHighsInf
        h.addVars(4, np.full(4, -inf), np.full(4, inf))
        cols = np.arange(4, dtype=np.int32)
        for _ in range(3):  # W C = −F_ext
            h.addRow(0.0, 0.0, 4, cols, np.ones(4))
        for i in range(2):
            mu, crush = problem.friction[i], (problem.crush[i] if problem.crush is not None else inf)
            for (cn, ct), up in (((-1.0, 0.0), 0.0), ((-mu, 1.0), 0.0), ((-mu, -1.0), 0.0), ((1.0, 0.0), crush)):
                h.addRow(-inf, up, 2, np.array([2 * i, 2 * i + 1], np.int32), np.array([cn, ct]))
        self.n_torque = 0 if problem.torque is None else 4
        for j in range(self.n_torque):  # −τmax ≤ T_j C ≤ τmax
            h.addRow(-problem.torque[j], problem.torque[j], 4, cols, np.ones(4))

    def prepare(self, theta_deg):
        """The θ-dependent data of every grasp, vectorised (not part of the LP's timed cost)."""
        th = np.radians(np.asarray(theta_deg, float))
        self.pose_ok = _pose_ok(self.problem, th)
        self.W = grasp2f.grasp_matrix(th, 1.0)
        if self.n_torque:
            self.T = _torque_map(self.problem, th)
        s, c = np.sin(th), np.cos(th)
        self.cost = np.stack([s, c, s, -c], -1) / 2.0  # λ' = n̂·C / |n̂|²
        return self

    def interval(self, k, alpha_deg, force, moment, *, solves=2):
        """(λ'min, λ'max) of prepared grasp k by two LP solves; (nan, nan) when infeasible; inf when unbounded.

        ``solves=1``: the model set to grasp k and solved once (λ'min only): one warm LP of a new grasp."""
        hs, h = self.hs, self.h
        if not self.pose_ok[k]:
            return math.nan, math.nan
        W = self.W[k]
        a = math.radians(alpha_deg)
        fext = (-force * math.sin(a), force * math.cos(a), moment)
        for r in range(3):
            for c in range(4):
                h.changeCoeff(r, c, float(W[r, c]))
            h.changeRowBounds(r, -fext[r], -fext[r])
        if self.n_torque:
            T = self.T[k]
            for j in range(4):
                for c in range(4):
                    h.changeCoeff(11 + j, c, float(T[j, c]))
        h.changeColsCost(4, np.arange(4, dtype=np.int32), self.cost[k])
        out = []
        for sense in (hs.ObjSense.kMinimize, hs.ObjSense.kMaximize)[:solves]:
            h.changeObjectiveSense(sense)
            h.run()
            st = h.getModelStatus()
            if st not in (hs.HighsModelStatus.kOptimal, hs.HighsModelStatus.kInfeasible,
                          hs.HighsModelStatus.kUnbounded):
                # the simplex could not classify an unbounded ray (kUnknown): solve again with presolve, which
                # tells "unbounded or infeasible" — unbounded, as the minimum (solved first) exists
                h.setOptionValue("presolve", "on")
                h.run()
                st = h.getModelStatus()
                h.setOptionValue("presolve", "off")
                if out and st == hs.HighsModelStatus.kUnboundedOrInfeasible:
                    st = hs.HighsModelStatus.kUnbounded
            if st == hs.HighsModelStatus.kInfeasible:
                return math.nan, math.nan
            if st == hs.HighsModelStatus.kUnbounded:
                out.append(-math.inf if sense == hs.ObjSense.kMinimize else math.inf)
            else:
                out.append(h.getInfo().objective_function_value)
        if solves == 1:
            return max(out[0], 0.0), math.nan
        lo, hi = max(out[0], 0.0), out[1]
        return (lo, hi) if lo <= hi + 1e-9 * max(1.0, abs(hi)) else (math.nan, math.nan)


def _lp_cases(rng, n, per_problem=500):
    """n random grasps over random problems: full limits, no crush/torque limit (λ'max unbounded), no hand."""
    cases = []
    for k in range(0, n, per_problem):
        p = random_problem(rng)
        if k // per_problem % 3 == 1:
            p = GraspProblem(p.radius, p.friction, None, None, p.hand)
        elif k // per_problem % 3 == 2:
            p = GraspProblem(p.radius, p.friction, p.crush)
        m = min(per_problem, n - k)
        cases.append((p, rng.uniform(20, 160, m), rng.uniform(150, 210, m), rng.uniform(0.0, 1.5, m),
                      rng.uniform(-0.2, 0.2, m)))
    return cases


def _same(x, y, rtol=1e-6):
    """Both nan, both inf, or close (LP tolerances are ~1e-9)."""
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    if math.isinf(x) or math.isinf(y):
        return x == y
    return abs(x - y) <= rtol * max(1.0, abs(x))


def _have_highspy():
    try:
        import highspy  # noqa: F401
    except ImportError:
        return False
    return True


def bench_lp(n, rounds):
    """Closed form vs LP: agreement on n random grasps, then paired timings (medians over rounds).

    Agreement: per grasp, batch ``squeeze_range``, scalar ``squeeze_interval`` and the LP (persistent highspy,
    or scipy linprog without highspy) give the same interval.  Timings per round on the same grasps (full
    limits: torque rows, reach, clearance): the batch (per grasp), one scalar ``squeeze_interval`` call per
    grasp, the persistent-highspy loop (an interval = two warm solves), one warm highspy LP per grasp (the model
    set to the grasp, one solve), and the scipy ``linprog`` loop.
    """
    rng = np.random.default_rng(1)
    cases = _lp_cases(rng, n)
    highs = _have_highspy()
    bad, examples, unbounded, feasible = 0, [], 0, 0
    for p, th, al, f, mo in cases:
        lo, hi = grasp2f.squeeze_range(p, th, al, f, mo)
        lp = HighsSqueezeLP(p).prepare(th) if highs else None
        for k in range(len(th)):
            ref = lp.interval(k, al[k], f[k], mo[k]) if lp else lp_squeeze(p, th[k], al[k], f[k], mo[k])
            one = grasp2f.squeeze_interval(p, float(th[k]), grasp2f.Load(float(al[k]), float(f[k]), float(mo[k])))
            olo, ohi = (one.lo, one.hi) if one.holds else (math.nan, math.nan)
            ok = _same(lo[k], ref[0]) and _same(hi[k], ref[1]) and _same(olo, lo[k], 1e-12) and \
                _same(ohi, hi[k], 1e-12)
            if not ok:
                bad += 1
                if len(examples) < 3:
                    examples.append(dict(theta=th[k], alpha=al[k], force=f[k], moment=mo[k], batch=(lo[k], hi[k]),
                                         scalar=(olo, ohi), lp=ref))
            feasible += not math.isnan(lo[k])
            unbounded += math.isinf(hi[k])
    p, th, al, f, mo = cases[0]  # full limits: torque rows, reach, clearance
    m = 200
    loads = [grasp2f.Load(float(al[k]), float(f[k]), float(mo[k])) for k in range(m)]
    angles = th[:m].tolist()  # a scalar API's arguments are Python floats
    big = [np.tile(v, 50) for v in (th, al, f, mo)]
    interval = grasp2f.squeeze_interval  # as `from grasp2f import squeeze_interval` binds it
    t: dict[str, list[float]] = {"batch": [], "scalar": [], "highs": [], "solve": [], "linprog": []}
    lp = HighsSqueezeLP(p).prepare(th) if highs else None
    for _ in range(rounds):
        # every side: the best of 3 back-to-back passes (warm, the same for each)
        t["batch"].append(timeit(lambda: grasp2f.squeeze_range(p, *big), 3) / big[0].size)
        # a scalar pass over the 200 grasps takes a few ms: 10 passes per timing
        t["scalar"].append(timeit(lambda: [interval(p, angles[k], loads[k]) for _ in range(10) for k in range(m)],
                                  3) / (10 * m))
        if lp:
            t["highs"].append(timeit(lambda: [lp.interval(k, al[k], f[k], mo[k]) for k in range(m)], 3) / m)
            # one warm LP of a new grasp: the model set to grasp k, one solve (λ'min)
            t["solve"].append(timeit(lambda: [lp.interval(k, al[k], f[k], mo[k], solves=1) for k in range(m)], 3) / m)
        t["linprog"].append(timeit(lambda: [lp_squeeze(p, th[k], al[k], f[k], mo[k]) for k in range(50)], 1) / 50)
    med = {k: statistics.median(v) if v else math.nan for k, v in t.items()}
    if lp:
        best = [min(h, lg) for h, lg in zip(t["highs"], t["linprog"])]
        one_lp = t["solve"]
    else:
        best = t["linprog"]
        one_lp = [lg / 2 for lg in t["linprog"]]
    return dict(n=n, problems=len(cases), feasible=feasible, unbounded=unbounded, disagreements=bad,
                examples=examples, highspy=highs, us={k: v * 1e6 for k, v in med.items()},
                batch_vs_best_lp=statistics.median(bl / b for b, bl in zip(t["batch"], best)),
                scalar_vs_one_lp=statistics.median(o / sc for sc, o in zip(t["scalar"], one_lp)),
                scalar_vs_half_interval_lp=(statistics.median(h / 2 / sc for sc, h in zip(t["scalar"], t["highs"]))
                                            if lp else math.nan),
                highs_vs_linprog=med["linprog"] / med["highs"] if lp else math.nan)


def bench_evaluate(sizes, rounds):
    """evaluate and squeeze_range over one np.sin of the same batch (thesis config, clearance on): paired medians."""
    spec = grasp2f.load_config(CFG)
    rng = np.random.default_rng(2)
    rows = []
    for n in sizes:
        th = rng.uniform(1, 179, n)
        lam = rng.uniform(0, 3, n)
        al = rng.uniform(0, 360, n)
        r: dict[str, list[float]] = {"ev": [], "sq": [], "sin": [], "sin2": []}
        for _ in range(rounds):  # interleaved: each ratio from timings taken side by side
            r["sin"].append(timeit(lambda th=th: np.sin(th), repeat=3))
            r["ev"].append(timeit(lambda th=th, lam=lam, al=al: grasp2f.evaluate(spec, th, lam, al), repeat=3))
            r["sin2"].append(timeit(lambda th=th: np.sin(th), repeat=3))
            r["sq"].append(timeit(lambda th=th, al=al: grasp2f.squeeze_range(spec, th, al), repeat=3))
        ev, sq = statistics.median(r["ev"]), statistics.median(r["sq"])
        rows.append(dict(n=n, evaluate_s=ev, grasps_per_s=n / ev, squeeze_range_s=sq,
                         sin_s=statistics.median(r["sin"] + r["sin2"]),
                         vs_sin=statistics.median(e / s for e, s in zip(r["ev"], r["sin"])),
                         sq_vs_sin=statistics.median(q / s for q, s in zip(r["sq"], r["sin2"]))))
    return rows


def bench_three_link(n, rounds):
    """evaluate on an ellipse with three-link fingers (configs/three_link_si.toml: tips, joint limits, per-joint
    torques, clearance, 12 mm links; and the same hand with links of no width) over the circle with two-link
    fingers (configs/whalen1988.toml): paired medians."""
    import dataclasses

    two = grasp2f.load_config(CFG).problem
    three = grasp2f.load_config(str(ROOT / "configs" / "three_link_si.toml")).problem
    thin = dataclasses.replace(three, hand=dataclasses.replace(three.hand, link_width=(0.0, 0.0)))
    rng = np.random.default_rng(3)
    th, lam, al = rng.uniform(1, 179, n), rng.uniform(0, 3, n), rng.uniform(0, 360, n)
    r: dict[str, list[float]] = {"two": [], "three": [], "thin": []}
    for _ in range(rounds):  # interleaved: each ratio from timings taken side by side
        for key, p in (("two", two), ("three", three), ("thin", thin)):
            r[key].append(timeit(lambda p=p: grasp2f.evaluate(p, th, lam, al), repeat=3))
    return dict(n=n, two_s=statistics.median(r["two"]), three_s=statistics.median(r["three"]),
                thin_s=statistics.median(r["thin"]),
                ratio=statistics.median(b / a for a, b in zip(r["two"], r["three"])),
                thin_ratio=statistics.median(b / a for a, b in zip(r["two"], r["thin"])),
                rows=(len(two.constraints), len(three.constraints)))


# the floor of issue 21: a one-option typer command validating one pydantic model (plugins off, as the CLI does)
FLOOR = """
import os
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
import typer
from pydantic import BaseModel

class M(BaseModel):
    x: float

app = typer.Typer()

@app.command()
def main(json_out: bool = typer.Option(False, "--json")):
    print(M(x=1.0).x)

app()
"""


def bench_startup(repeat):
    """CLI start-up against the floor (and B = importing numpy, typer, pydantic, rich): paired, interleaved.

    Each round runs B, the floor, the floor with numpy imported, then the CLI back to back (so all see the
    same machine load); a ratio is the median of the per-round ratios, a time the median.  One warm-up
    round first (bytecode caches).
    """
    def once(cmd):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t

    # As installed: pip byte-compiles a package it installs, as it did numpy, typer, pydantic and rich.  An
    # editable install under PYTHONDONTWRITEBYTECODE=1 would otherwise recompile every grasp2f module per start.
    import compileall

    compileall.compile_dir(str(Path(grasp2f.__file__).parent), quiet=1)
    cmds = {"bare": [sys.executable, "-c", "import numpy, typer, pydantic, rich"],
            "floor": [sys.executable, "-c", FLOOR, "--json"],
            "floor_np": [sys.executable, "-c", "import numpy\n" + FLOOR, "--json"],
            "cli": [sys.executable, "-m", "grasp2f", "feasible", str(CFG), "--json"]}
    for cmd in cmds.values():
        once(cmd)
    rows = [{k: once(c) for k, c in cmds.items()} for _ in range(repeat)]
    med = {k: statistics.median(r[k] for r in rows) for k in cmds}
    return dict(ms={k: v * 1000 for k, v in med.items()},
                cli_vs_floor=statistics.median(r["cli"] / r["floor"] for r in rows),
                cli_vs_floor_np=statistics.median(r["cli"] / r["floor_np"] for r in rows),
                numpy_vs_floor=statistics.median(r["floor_np"] / r["floor"] for r in rows),
                cli_vs_bare=statistics.median(r["cli"] / r["bare"] for r in rows))


def _load_note():
    try:
        one, five, _ = os.getloadavg()
    except OSError:
        return "load average unknown"
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} CPUs"


def bounds(quick):
    """Measure the issue 21 bounds in one run; print the table and its details."""
    ev_sizes = [10**4, 10**5] if quick else [10**5, 10**6]
    rounds = 3 if quick else 7
    n_lp = 1000 if quick else 10**4
    ev = bench_evaluate(ev_sizes, rounds)
    lp = bench_lp(n_lp, rounds)
    st = bench_startup(5 if quick else 15)
    tl = bench_three_link(10**4 if quick else 10**5, rounds)
    rows = []
    for r in ev:
        rows.append((f"`evaluate` / one `np.sin`, {r['n']:,} grasps", r["vs_sin"], "≤ 30×", r["vs_sin"] <= 30))
    big = ev[-1]
    rows.append((f"`squeeze_range` / one `np.sin`, {big['n']:,} grasps", big["sq_vs_sin"], "≤ 40×",
                 big["sq_vs_sin"] <= 40))
    one = "one warm persistent-highspy LP solve" if lp["highspy"] else "half a scipy linprog interval (no highspy)"
    rows.append((f"scalar `squeeze_interval` vs {one} (times faster)", lp["scalar_vs_one_lp"], "≥ 10×",
                 lp["scalar_vs_one_lp"] >= 10))
    rows.append(("batch `squeeze_range` vs the best LP loop (times faster)", lp["batch_vs_best_lp"], "≥ 300×",
                 lp["batch_vs_best_lp"] >= 300))
    rows.append((f"disagreements, batch / scalar / LP, on {lp['n']:,} grasps", lp["disagreements"], "0",
                 lp["disagreements"] == 0))
    rows.append(("CLI start-up / a one-option typer command validating one pydantic model", st["cli_vs_floor"],
                 "≤ 1.15×", st["cli_vs_floor"] <= 1.15))
    rows.append((f"`evaluate`, ellipse with three-link fingers (tips, joint limits) / circle with two-link fingers, "
                 f"{tl['n']:,} grasps ({tl['rows'][1]} rows / {tl['rows'][0]})", tl["thin_ratio"], "≤ 2×",
                 tl["thin_ratio"] <= 2))
    rows.append(("… the same with 12 mm links (capsule clearance: `configs/three_link_si.toml`)", tl["ratio"],
                 "≤ 2×", tl["ratio"] <= 2))
    print("\n## The bounds of issue 21 (ratios measured in this run)\n")
    print(f"Machine: {_load_note()} at the start of this section" + (" (--quick: smaller sizes)" if quick else ""))
    print("\n| measure | value | bound | pass |")
    print("|---|---|---|---|")
    for name, value, bound, ok in rows:
        shown = f"{value}" if isinstance(value, int) else f"{value:.1f}×"
        print(f"| {name} | {shown} | {bound} | {'pass' if ok else '**FAIL**'} |")
    print(f"\nMachine at the end: {_load_note()}.")
    print("\n### evaluate and squeeze_range (configs/whalen1988.toml, clearance on; paired medians)\n")
    print("| batch | np.sin s | evaluate s | grasps/s | evaluate / np.sin | squeeze_range s | squeeze_range / np.sin |")
    print("|---|---|---|---|---|---|---|")
    for r in ev:
        print(f"| {r['n']:,} | {r['sin_s']:.5f} | {r['evaluate_s']:.4f} | {r['grasps_per_s']:.3g} | {r['vs_sin']:.1f}× "
              f"| {r['squeeze_range_s']:.4f} | {r['sq_vs_sin']:.1f}× |")
    print("\n### squeeze vs the Kerr–Roth LP\n")
    print(f"Agreement on {lp['n']:,} random grasps over {lp['problems']} random problems (a third without crush or "
          f"torque limits: λ'max unbounded; a third without a hand): {lp['feasible']:,} feasible, "
          f"{lp['unbounded']:,} unbounded, **{lp['disagreements']} disagreements** (batch, scalar and "
          f"{'a persistent HiGHS model' if lp['highspy'] else 'scipy linprog'}).")
    for e in lp["examples"]:
        print(f"- disagreement: {e}")
    u = lp["us"]
    print("\nPer-grasp cost on 200 grasps of one problem with full limits (medians; every side warm, best of 3 "
          "back-to-back timings per round; the LP model built and its θ data prepared outside the timing):\n")
    print("| batch squeeze_range | scalar squeeze_interval | highspy: one warm LP (set + 1 solve) "
          "| highspy: interval (2 solves) "
          "| scipy linprog: interval |")
    print("|---|---|---|---|---|")
    print(f"| {u['batch']:.2f} µs | {u['scalar']:.2f} µs | {u['solve']:.0f} µs | {u['highs']:.0f} µs "
          f"| {u['linprog']:.0f} µs |")
    print(f"\nscalar squeeze_interval vs half a highspy interval (update + solve): "
          f"{lp['scalar_vs_half_interval_lp']:.1f}×; persistent highspy vs scipy linprog: "
          f"{lp['highs_vs_linprog']:.1f}×.")
    ms = st["ms"]
    print("\n### CLI start-up (medians, paired and interleaved)\n")
    print("| B = import numpy, typer, pydantic, rich | floor: one-option typer command, one pydantic model "
          "| floor + import numpy | grasp2f feasible configs/whalen1988.toml --json | CLI / floor "
          "| (floor + numpy) / floor | CLI / (floor + numpy) | CLI / B |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| {ms['bare']:.0f} ms | {ms['floor']:.0f} ms | {ms['floor_np']:.0f} ms | {ms['cli']:.0f} ms "
          f"| {st['cli_vs_floor']:.2f}× | {st['numpy_vs_floor']:.2f}× | {st['cli_vs_floor_np']:.2f}× "
          f"| {st['cli_vs_bare']:.2f}× |")
    print("\nThe floor imports no numpy and a `feasible` run must: `(floor + numpy) / floor` is the least CLI / floor "
          "any numpy-based CLI can reach.")
    return all(ok for *_, ok in rows)


def bench_optimize(rounds):
    """``grasp2f optimize`` CLI wall time (fresh process, median) for the default index and alpha_band."""
    out = {}
    for index in ("disturbance_radius", "alpha_band"):
        cmd = [sys.executable, "-m", "grasp2f", "optimize", str(CFG), "--index", index, "--json"]
        ts = []
        for _ in range(rounds if index == "disturbance_radius" else max(1, rounds // 3)):  # the band search is slow
            t = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            ts.append(time.perf_counter() - t)
        out[index] = statistics.median(ts)
    return out


def bench_sweep(sizes):
    rows = []
    for n in sizes:
        k = round(math.sqrt(n))
        args = [sys.executable, "-m", "grasp2f", "sweep", str(CFG), "--set", f"grasp.angle_deg=1:179:{178 / (k - 1)}",
                "--set", f"grasp.squeeze=0:3:{3 / (k - 1)}", "--command", "squeeze"]
        t = time.perf_counter()
        out = subprocess.run(args, check=True, stdout=subprocess.PIPE).stdout
        dt = time.perf_counter() - t
        rows.append(dict(points=out.count(b"\n"), seconds=dt, us_per_point=dt / max(1, out.count(b"\n")) * 1e6))
    return rows


def _peak_mib(fn):
    """tracemalloc peak (MiB) of one call of fn (numpy reports its buffers to tracemalloc)."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def bench_feasible_scaling(quick):
    """feasible over S squeezes (thesis config), the documented limits, root-refinement call counts."""
    import grasp2f.feasible as F
    from grasp2f.errors import ModelError

    spec = grasp2f.load_config(CFG)
    run = lambda S, G=3600: F.feasible_angles_many(spec.problem, np.linspace(0.0, 5.0, S), spec.load,  # noqa: E731
                                                   grid_points=G)
    scaling = []
    for S in (10, 100, 300) + (() if quick else (1000,)):
        dt = timeit(lambda S=S: run(S), repeat=3 if S <= 100 else 1)
        scaling.append(dict(S=S, seconds=dt, peak_mib=_peak_mib(lambda S=S: run(S))))
    limits = [("1 squeeze × 10⁶ grid cells", 1, 10**6)]
    limits += [] if quick else [("10 squeezes × 10⁶ grid cells", 10, 10**6)]
    lim = []
    for name, S, G in limits:
        dt, peak = timeit(lambda S=S, G=G: run(S, G), repeat=1), _peak_mib(lambda S=S, G=G: run(S, G))
        lim.append(dict(limit=name, seconds=f"{dt:.1f}", peak_mib=f"{peak:.1f}"))
    try:
        run(1000, 10**6)
        refused = "ran"
    except ModelError as exc:
        refused = f"refused: {exc}"
    lim.append(dict(limit="1000 squeezes × 10⁶ grid cells", seconds="—", peak_mib=refused))
    # evaluation passes after the grid scan (each one (θ, squeeze, row) per bracket)
    calls = []
    real = F.superlevel_sets

    def counting(scan, at, *a, **kw):
        return real(scan, lambda x, c: calls.append(len(x)) or at(x, c), *a, **kw)

    F.superlevel_sets = counting
    try:
        steps = []
        for name, problem, load in (("thesis limits, no hand", GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5)),
                                     grasp2f.NOMINAL_LOAD), ("thesis config", spec.problem, spec.load)):
            for lam in (0.0, 1.0, 5.0):
                calls.clear()
                F.feasible_angles_many(problem, [lam], load)
                steps.append(dict(problem=name, squeeze=lam, calls=len(calls), points=sum(calls)))
    finally:
        F.superlevel_sets = real
    return scaling, lim, steps


def _pick_place_csv(path, n):
    """The pick and place of configs/pick_place.csv (closed-form minimum-jerk segments), n samples."""
    t = np.linspace(0.0, 2.0, n)

    def acc(t0, T, D):
        tau = np.clip((t - t0) / T, 0.0, 1.0)
        return np.where((t >= t0) & (t <= t0 + T), D / T**2 * (60 * tau - 180 * tau**2 + 120 * tau**3), 0.0)

    tau = np.clip(t - 0.5, 0.0, 1.0)
    hand = 20.0 * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    cols = [t, acc(0.5, 1.0, 0.5), acc(0.0, 0.5, 0.15) - acc(1.5, 0.5, 0.15), hand, acc(0.5, 1.0, math.radians(20))]
    np.savetxt(path, np.stack(cols, 1), delimiter=",", fmt="%.9g", header="t,ax,ay,hand_deg,alpha_dd", comments="")


def bench_motion(sizes):
    """`grasp2f motion` on configs/can_si.toml: wall time and peak RSS of a fresh process, --json and --jsonl."""
    import tempfile

    cfg = ROOT / "configs" / "can_si.toml"
    probe = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
             "p = subprocess.run(sys.argv[1:], stdout=subprocess.PIPE); dt = time.perf_counter() - t; "
             "print(dt, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, p.stdout.count(b'\\n'), p.returncode)")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            csv = Path(tmp) / f"move{n}.csv"
            _pick_place_csv(csv, n)
            row = dict(samples=n, mb=csv.stat().st_size / 1e6)
            for mode in ("--json", "--jsonl"):
                out = subprocess.run([sys.executable, "-c", probe, sys.executable, "-m", "grasp2f", "motion", str(cfg),
                                      str(csv), mode], check=True, stdout=subprocess.PIPE, text=True).stdout.split()
                dt, rss, lines, rc = float(out[0]), int(out[1]), int(out[2]), int(out[3])
                assert rc == 0
                assert mode == "--json" or lines == n
                row[mode] = (dt, rss / 1024)
            rows.append(row)
    return rows


def more(quick):
    """The other sections: optimize, feasible scaling, sweep, motion."""
    op = bench_optimize(3 if quick else 7)
    print("\n## optimize (CLI, fresh process, median)\n")
    print("| grasp2f optimize configs/whalen1988.toml --json | --index alpha_band |")
    print("|---|---|")
    print(f"| {op['disturbance_radius']:.2f} s | {op['alpha_band']:.2f} s |")
    sc, lim, steps = bench_feasible_scaling(quick)
    print("\n## feasible over S squeezes (configs/whalen1988.toml, 3600 grid cells)\n")
    print("| squeezes | seconds | tracemalloc peak MiB |")
    print("|---|---|---|")
    for r in sc:
        print(f"| {r['S']} | {r['seconds']:.2f} | {r['peak_mib']:.1f} |")
    t = {r["S"]: r["seconds"] for r in sc}
    print(f"\nT(S = 300) / T(S = 10) = {t[300] / t[10]:.1f} (goal ≤ 40)")
    print("\n## feasible at the documented limits (configs/whalen1988.toml)\n")
    print("| limit | seconds | tracemalloc peak MiB |")
    print("|---|---|---|")
    for r in lim:
        print(f"| {r['limit']} | {r['seconds']} | {r['peak_mib']} |")
    print("\n## feasible: evaluation passes after the grid scan\n")
    print("| problem | λ' | passes | points evaluated |")
    print("|---|---|---|---|")
    for r in steps:
        print(f"| {r['problem']} | {r['squeeze']:g} | {r['calls']} | {r['points']} |")
    print("\n## sweep (squeeze, JSONL to a pipe)\n")
    print("| points | seconds | µs/point |")
    print("|---|---|---|")
    for r in bench_sweep([10**3, 10**4, 10**5] + ([] if quick else [10**6])):
        print(f"| {r['points']:,} | {r['seconds']:.2f} | {r['us_per_point']:.1f} |")
    print("\n## motion (configs/can_si.toml, pick and place, fresh process: wall time and peak RSS)\n")
    print("| samples | CSV MB | --json s | µs/sample | peak RSS MiB | --jsonl s (to a pipe) | µs/sample "
          "| peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|")
    for r in bench_motion([10**4, 10**5] + ([] if quick else [10**6])):
        (tj, mj), (tl, ml) = r["--json"], r["--jsonl"]
        n = r["samples"]
        print(f"| {n:,} | {r['mb']:.1f} | {tj:.2f} | {tj / n * 1e6:.1f} | {mj:.0f} | {tl:.2f} | {tl / n * 1e6:.1f} | "
              f"{ml:.0f} |")


def main(argv=None):
    ap = argparse.ArgumentParser(description="grasp2f benchmarks (see the module docstring)")
    ap.add_argument("--quick", action="store_true", help="smaller sizes and fewer rounds: a smoke test")
    ap.add_argument("--bounds-only", action="store_true", help="only the issue 21 bounds and their details")
    args = ap.parse_args(argv)
    versions = f"numpy {np.__version__}"
    if _have_highspy():
        from importlib.metadata import version

        versions += f", highspy {version('highspy')}"
    else:
        versions += ", no highspy (`pip install highspy`: the LP side falls back on scipy linprog)"
    print(f"# grasp2f benchmarks — {time.strftime('%Y-%m-%d')} — {platform.machine()}, "
          f"{platform.python_implementation()} {platform.python_version()}, {versions}")
    ok = bounds(args.quick)
    if not args.bounds_only:
        more(args.quick)
    print(f"\nAll bounds {'pass' if ok else 'NOT all pass'}" + (" (--quick: indicative only)" if args.quick else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
