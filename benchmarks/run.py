"""grasp2f benchmarks: closed forms vs the LP peers use, throughput, start-up, scaling.

Run from the repository root after ``pip install '.[test]'``:

    python benchmarks/run.py            # full run (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # smaller sizes

Every ratio is measured in this one run on this machine.  Not part of the
test suite.
"""

from __future__ import annotations

import argparse
import math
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
from grasp2f.contact import grasp_matrix
from grasp2f.kinematics import inverse_kinematics, torque_map

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs" / "whalen1988.toml"


def random_problem(rng):
    hand = Hand(float(rng.uniform(0.8, 1.5)), float(rng.uniform(0.8, 1.5)), tuple(rng.uniform(0.8, 1.4, 2)),
                tuple(rng.uniform(0.8, 1.4, 2)), float(rng.uniform(-10, 10)), "out")
    return GraspProblem(0.5, tuple(rng.uniform(0.4, 1.5, 2)), tuple(rng.uniform(1.0, 3.0, 2)),
                        tuple(rng.uniform(0.5, 2.0, 4)), hand)


def lp_squeeze(problem, theta_deg, alpha_deg, force, moment):
    """Kerr–Roth LP over contact forces C (friction, unisense, crush, torque rows), HiGHS."""
    th = math.radians(theta_deg)
    W = grasp_matrix(th, 1.0)
    a = math.radians(alpha_deg)
    b_eq = -np.array([-force * math.sin(a), force * math.cos(a), moment])
    A, b = [], []
    for i in range(2):
        mu = problem.friction[i]
        for row in ([-1, 0], [-mu, 1], [-mu, -1], [1, 0]):
            r = [0.0] * 4
            r[2 * i], r[2 * i + 1] = row
            A.append(r)
        b += [0.0, 0.0, 0.0, problem.crush[i]]
    ik = inverse_kinematics(problem.hand, problem.radius, th)
    if not ik.reachable.all():
        return math.nan, math.nan
    T = torque_map(problem.hand, th, ik.joints)
    for j in range(4):
        A += [list(T[j]), list(-T[j])]
        b += [problem.torque[j], problem.torque[j]]
    s, c = math.sin(th), math.cos(th)
    obj = np.array([s, c, s, -c]) / 2.0  # λ = n̂·C / |n̂|²
    out = []
    for sign in (1.0, -1.0):
        r = linprog(sign * obj, A_ub=np.array(A), b_ub=np.array(b), A_eq=W, b_eq=b_eq, bounds=[(None, None)] * 4,
                    method="highs")
        if r.status != 0:
            return math.nan, math.nan
        out.append(sign * r.fun)
    lo, hi = max(out[0], 0.0), out[1]
    return (lo, hi) if lo <= hi + 1e-9 else (math.nan, math.nan)


def timeit(fn, repeat=5):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def bench_lp(n):
    rng = np.random.default_rng(1)
    problem = random_problem(rng)
    th = rng.uniform(60, 150, n)
    al = rng.uniform(150, 210, n)
    mo = rng.uniform(-0.2, 0.2, n)
    t = time.perf_counter()
    ref = np.array([lp_squeeze(problem, th[k], al[k], 1.0, mo[k]) for k in range(n)])
    t_lp = (time.perf_counter() - t) / n
    lo, hi = grasp2f.squeeze_range(problem, th, al, 1.0, mo)
    # per-grasp cost of the closed form on a batch: the same grasps, tiled 100×
    big = [np.tile(v, 100) for v in (th, al, mo)]
    t_cf = timeit(lambda: grasp2f.squeeze_range(problem, big[0], big[1], 1.0, big[2])) / (100 * n)
    t_one = timeit(lambda: [grasp2f.squeeze_range(problem, th[k], al[k], 1.0, mo[k]) for k in range(100)], 3) / 100
    both = ~np.isnan(ref[:, 0]) & ~np.isnan(lo)
    agree_nan = np.array_equal(np.isnan(ref[:, 0]), np.isnan(lo))
    err = float(np.max(np.abs(np.stack([lo, hi], 1)[both] - ref[both]))) if both.any() else 0.0
    return dict(n=n, feasible=int(both.sum()), same_feasibility=agree_nan, max_abs_diff=err,
                lp_us=t_lp * 1e6, closed_us=t_cf * 1e6, speedup=t_lp / t_cf, one_us=t_one * 1e6,
                speedup_one=t_lp / t_one)


def bench_evaluate(sizes):
    spec = grasp2f.load_config(CFG)
    rng = np.random.default_rng(2)
    rows = []
    for n in sizes:
        th = rng.uniform(1, 179, n)
        lam = rng.uniform(0, 3, n)
        al = rng.uniform(0, 360, n)
        r = {"ev": [], "sq": [], "sin": []}
        for _ in range(rounds):  # interleaved: each ratio from timings taken side by side
            r["sin"].append(timeit(lambda th=th: np.sin(th), repeat=3))
            r["ev"].append(timeit(lambda th=th, lam=lam, al=al: grasp2f.evaluate(spec, th, lam, al), repeat=1))
            r["sq"].append(timeit(lambda th=th, al=al: grasp2f.squeeze_range(spec, th, al), repeat=1))
        ev, sq = statistics.median(r["ev"]), statistics.median(r["sq"])
        rows.append(dict(n=n, evaluate_s=ev, grasps_per_s=n / ev, squeeze_range_s=sq,
                         vs_sin=statistics.median(e / s for e, s in zip(r["ev"], r["sin"])),
                         sq_vs_sin=statistics.median(q / s for q, s in zip(r["sq"], r["sin"]))))
    return rows


def bench_optimize(rounds):
    """``grasp2f optimize`` CLI wall time (fresh process, median) for the default index and alpha_band."""
    out = {}
    for index in ("disturbance_radius", "alpha_band"):
        cmd = [sys.executable, "-m", "grasp2f", "optimize", str(CFG), "--index", index, "--json"]
        ts = []
        for _ in range(rounds):
            t = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            ts.append(time.perf_counter() - t)
        out[index] = statistics.median(ts)
    return out


def bench_startup(repeat):
    """CLI start-up against B = importing its four dependencies: paired and interleaved.

    Each round runs B then the CLI back to back (so both see the same machine
    load); the ratio is the median of the per-round ratios, the times the
    medians.  One warm-up round first (bytecode caches).
    """
    def once(cmd):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t

    bare_cmd = [sys.executable, "-c", "import numpy, typer, pydantic, rich"]
    cli_cmd = [sys.executable, "-m", "grasp2f", "feasible", str(CFG), "--json"]
    once(bare_cmd), once(cli_cmd)
    pairs = [(once(bare_cmd), once(cli_cmd)) for _ in range(repeat)]
    return dict(bare_s=statistics.median(b for b, _ in pairs), cli_s=statistics.median(c for _, c in pairs),
                ratio=statistics.median(c / b for b, c in pairs))


def bench_sweep(sizes):
    rows = []
    for n in sizes:
        k = int(round(math.sqrt(n)))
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
        dt = timeit(lambda: run(S), repeat=3 if S <= 100 else 1)
        scaling.append(dict(S=S, seconds=dt, peak_mib=_peak_mib(lambda: run(S))))
    limits = [("1 squeeze × 10⁶ grid cells", 1, 10**6)] + ([] if quick else [("10 squeezes × 10⁶ grid cells", 10, 10**6)])
    lim = []
    for name, S, G in limits:
        dt, peak = timeit(lambda: run(S, G), repeat=1), _peak_mib(lambda: run(S, G))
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    quick = args.quick
    print(f"# grasp2f benchmarks — {time.strftime('%Y-%m-%d')} — {platform.machine()}, "
          f"{platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}")
    lp = bench_lp(200 if quick else 1000)
    print("\n## squeeze_range vs Kerr–Roth LP (scipy linprog, HiGHS)\n")
    print("| grasps | feasible | same feasibility | max abs diff | LP µs/grasp | closed form µs/grasp (batch) "
          "| speed-up | closed form µs (one call per grasp) | speed-up |")
    print("|---|---|---|---|---|---|---|---|---|")
    print(f"| {lp['n']} | {lp['feasible']} | {lp['same_feasibility']} | {lp['max_abs_diff']:.1e} | {lp['lp_us']:.0f} | "
          f"{lp['closed_us']:.2f} | {lp['speedup']:.0f}× | {lp['one_us']:.0f} | {lp['speedup_one']:.0f}× |")
    sizes = [10**3, 10**4, 10**5] + ([] if quick else [10**6])
    print("\n## evaluate throughput and scaling\n")
    print("| batch | evaluate s | grasps/s | evaluate / np.sin | squeeze_range s |")
    print("|---|---|---|---|---|")
    for r in bench_evaluate(sizes):
        print(f"| {r['n']:,} | {r['evaluate_s']:.4f} | {r['grasps_per_s']:.3g} | {r['vs_sin']:.0f}× | "
              f"{r['squeeze_range_s']:.4f} |")
    st = bench_startup(5 if quick else 15)
    print("\n## CLI start-up (median)\n")
    print("| python -c 'import numpy, typer, pydantic, rich' | grasp2f feasible configs/whalen1988.toml --json | ratio |")
    print("|---|---|---|")
    print(f"| {st['bare_s'] * 1000:.0f} ms | {st['cli_s'] * 1000:.0f} ms | {st['ratio']:.2f}× |")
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
    print("Each pass evaluates one (θ, squeeze, row) per open bracket.  Refinement by bisection alone would take 33 "
          "passes (0.05° cell to 1e-11°); one pass classifies the failing ends; where the grid shows a hidden "
          "extremum (thesis config) the golden-section search adds 65.\n")
    print("| problem | λ' | passes | points evaluated |")
    print("|---|---|---|---|")
    for r in steps:
        print(f"| {r['problem']} | {r['squeeze']:g} | {r['calls']} | {r['points']} |")
    print("\n## sweep (squeeze, JSONL to a pipe)\n")
    print("| points | seconds | µs/point |")
    print("|---|---|---|")
    for r in bench_sweep([10**3, 10**4, 10**5] + ([] if quick else [10**6])):
        print(f"| {r['points']:,} | {r['seconds']:.2f} | {r['us_per_point']:.1f} |")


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
                assert rc == 0 and (mode == "--json" or lines == n)
                row[mode] = (dt, rss / 1024)
            rows.append(row)
    return rows


def _main_with_motion():
    main()
    quick = "--quick" in sys.argv[1:]
    print("\n## motion (configs/can_si.toml, pick and place, fresh process: wall time and peak RSS)\n")
    print("| samples | CSV MB | --json s | µs/sample | peak RSS MiB | --jsonl s (to a pipe) | µs/sample | peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|")
    for r in bench_motion([10**4, 10**5] + ([] if quick else [10**6])):
        (tj, mj), (tl, ml) = r["--json"], r["--jsonl"]
        n = r["samples"]
        print(f"| {n:,} | {r['mb']:.1f} | {tj:.2f} | {tj / n * 1e6:.1f} | {mj:.0f} | {tl:.2f} | {tl / n * 1e6:.1f} | "
              f"{ml:.0f} |")


if __name__ == "__main__":
    _main_with_motion()
