#!/usr/bin/env python3
"""Snapshot every JSON output of grasp2f on every shipped config, and compare two snapshots.

Issue 21 asks that every JSON output of every command on every config in ``configs/`` be
byte-identical before and after a rewrite (or each difference explained).  This tool takes
the snapshots and finds the differences:

    python tools/json_outputs.py OUTDIR [--exe PATH] [--jobs N]    # take a snapshot
    python tools/json_outputs.py --compare DIR_A DIR_B [--rtol R]  # what differs, and where first

A snapshot is one file per (config, command line): ``OUTDIR/<config>__<slug>.json`` holding the
command's stdout byte for byte (``.jsonl`` for ``sweep``, whose only format is JSON Lines), and
``OUTDIR/_runs.json``, the manifest: for every file its command line, exit code and stderr, and
the combinations skipped because they exit 2 for a reason inherent to the config (e.g. ``motion``
needs an SI config with a mass), with the one error line that says why.

Every command is run from the folder above ``configs/`` with the config named ``configs/<name>``,
so the ``source`` field is the same whichever checkout or executable is measured; stdin is
/dev/null (never a config), ``NO_COLOR=1``.  The executable is ``--exe PATH`` (default: ``grasp2f``
on PATH): snapshot with the old one, rebuild, snapshot with the new one, ``--compare``.

``--compare`` prints each file that is only in one folder, each file whose bytes differ with
the first differing JSON path and both values (and how many leaves differ, the largest numeric
difference), each changed exit code or stderr; exit status 0 when the two snapshots are
identical, 1 otherwise.  ``--rtol R`` counts numbers within relative R as equal when looking for
the first difference (the bytes still differ and the file is still listed).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = "_runs.json"

# (slug, arguments after the config): every command that prints JSON, with the options that change its document.
# Small on purpose: the whole snapshot takes a minute or two.
COMBINATIONS: list[tuple[str, list[str]]] = [
    ("check", ["check", "{cfg}", "--json"]),
    ("feasible", ["feasible", "{cfg}", "--json"]),
    ("feasible-squeeze-0-1-grid-400", ["feasible", "{cfg}", "-s", "0", "-s", "1", "--grid-points", "400", "--json"]),
    ("tolerance", ["tolerance", "{cfg}", "--json"]),
    ("tolerance-adaptive", ["tolerance", "{cfg}", "--adaptive", "--json"]),
    ("tolerance-vary-alpha", ["tolerance", "{cfg}", "--vary", "alpha", "--json"]),
    ("tolerance-vary-force", ["tolerance", "{cfg}", "--vary", "force", "--json"]),
    ("tolerance-vary-moment", ["tolerance", "{cfg}", "--vary", "moment", "--json"]),
    ("tolerance-vary-all", ["tolerance", "{cfg}", "--vary", "all", "--json"]),
    ("evaluate", ["evaluate", "{cfg}", "--json"]),
    ("evaluate-angle-100-force-ratio-1.5", ["evaluate", "{cfg}", "--angle", "100", "--force-ratio", "1.5", "--json"]),
    ("squeeze", ["squeeze", "{cfg}", "--json"]),
    ("squeeze-angles-10-170-10", ["squeeze", "{cfg}", "--angles", "10:170:10", "--json"]),
    ("envelope", ["envelope", "{cfg}", "--json"]),
    ("envelope-step-45", ["envelope", "{cfg}", "--step", "45", "--json"]),
    ("withstand", ["withstand", "{cfg}", "--json"]),
    ("withstand-box", ["withstand", "{cfg}", "--alpha", "170:190", "--force", "0.5:1.5", "--json"]),
    ("withstand-arc-through-0", ["withstand", "{cfg}", "--alpha", "350:10", "--force", "0:1", "--json"]),
    ("optimize", ["optimize", "{cfg}", "--json"]),
    *[(f"optimize-index-{i}", ["optimize", "{cfg}", "--index", i, "--json"])
      for i in ("disturbance_radius", "epsilon_l1", "alpha_band", "force_band", "moment_band")],
    ("sweep-evaluate", ["sweep", "{cfg}", "--set", "grasp.angle_deg=60:150:30", "--set", "grasp.squeeze=0:2:1"]),
    ("sweep-squeeze", ["sweep", "{cfg}", "--command", "squeeze", "--set", "grasp.angle_deg=60:150:30",
                       "--set", "load.moment=-0.1,0,0.1"]),
    ("sweep-tolerance", ["sweep", "{cfg}", "--command", "tolerance", "--set", "grasp.angle_deg=60:150:30",
                         "--set", "grasp.squeeze=0.5,1"]),
    ("sweep-feasible", ["sweep", "{cfg}", "--command", "feasible", "--set", "feasible.squeeze=0,1",
                        "--set", "load.angle_deg=170,180"]),
]
TRAJECTORY_COMBINATIONS: list[tuple[str, list[str]]] = [  # once per configs/*.csv
    ("motion-{traj}", ["motion", "{cfg}", "{csv}", "--json"]),
]


def _jobs(configs: Path) -> list[tuple[str, str, list[str]]]:
    """(file name, config name, arguments) of every run, configs relative to their parent folder."""
    rel = configs.name
    jobs = []
    for cfg in sorted(configs.glob("*.toml")):
        c = f"{rel}/{cfg.name}"
        for slug, args in COMBINATIONS:
            ext = ".jsonl" if args[0] == "sweep" else ".json"
            jobs.append((f"{cfg.stem}__{slug}{ext}", cfg.name, [a.format(cfg=c) for a in args]))
        for traj in sorted(configs.glob("*.csv")):
            for slug, args in TRAJECTORY_COMBINATIONS:
                jobs.append((f"{cfg.stem}__{slug.format(traj=traj.stem)}.json", cfg.name,
                             [a.format(cfg=c, csv=f"{rel}/{traj.name}") for a in args]))
    return jobs


def _inherent(stderr: str, config_path: str) -> bool:
    """Exit 2 whose every error line names the config itself (not an option of this tool's command line)."""
    lines = [ln for ln in stderr.splitlines() if ln.startswith("error: ")]
    return bool(lines) and all(ln.startswith(f"error: {config_path}: ") for ln in lines)


def snapshot(outdir: Path, exe: str, configs: Path, jobs: int) -> int:
    found = shutil.which(exe) if os.sep not in exe else exe
    if not found or not os.access(found, os.X_OK):
        print(f"error: --exe {exe}: not an executable", file=sys.stderr)
        return 2
    outdir.mkdir(parents=True, exist_ok=True)
    stale = [p for p in outdir.iterdir() if p.suffix in (".json", ".jsonl")]
    if stale:
        print(f"error: {outdir} already holds {len(stale)} snapshot files; give an empty or new folder",
              file=sys.stderr)
        return 2
    env = {**os.environ, "NO_COLOR": "1", "COLUMNS": "100"}
    env.pop("FORCE_COLOR", None)
    todo = _jobs(configs)
    version = subprocess.run([found, "--version"], capture_output=True, text=True, env=env, cwd=configs.parent)

    def one(job):
        name, config, args = job
        t = time.perf_counter()
        p = subprocess.run([found, *args], stdin=subprocess.DEVNULL, capture_output=True, env=env,
                           cwd=configs.parent, timeout=600)
        return name, config, args, p, time.perf_counter() - t

    t0 = time.perf_counter()
    runs, skipped, problems = [], [], []
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for name, config, args, p, secs in pool.map(one, todo):
            err = p.stderr.decode("utf-8", "backslashreplace")
            record = {"file": name, "config": config, "args": ["grasp2f", *args], "exit": p.returncode,
                      "stderr": err, "seconds": round(secs, 3)}
            if p.returncode == 2 and not p.stdout and _inherent(err, f"{configs.name}/{config}"):
                skipped.append({**record, "reason": err.strip()})
                continue
            (outdir / name).write_bytes(p.stdout)
            runs.append(record)
            if p.returncode not in (0, 3) or not p.stdout:
                problems.append(record)
    wall = time.perf_counter() - t0
    manifest = {"exe": found, "version": version.stdout.strip(), "configs": str(configs),
                "wall_seconds": round(wall, 1), "jobs": jobs, "runs": runs, "skipped": skipped}
    (outdir / MANIFEST).write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"{len(runs)} files in {outdir} ({len(skipped)} combinations skipped: exit 2 inherent to the config, "
          f"see {MANIFEST}) in {wall:.1f} s with {jobs} job(s)")
    for r in problems:
        print(f"warning: {' '.join(r['args'])}: exit {r['exit']}: {r['stderr'].strip()[:300]}", file=sys.stderr)
    return 1 if problems else 0


# -- compare ----------------------------------------------------------------------------------------------------

def _load(data: bytes):
    text = data.decode("utf-8", "backslashreplace")
    try:
        return json.loads(text)
    except ValueError:
        pass
    try:
        return [json.loads(line) for line in text.splitlines() if line.strip()]  # JSON Lines
    except ValueError:
        return text  # not JSON: compared as one string


def _key(path: str, k) -> str:
    return f"{path}[{k}]" if isinstance(k, int) else f"{path}.{k}" if str(k).isidentifier() else f"{path}[{k!r}]"


def _numbers_equal(a, b, rtol: float) -> bool:
    return a == b or (rtol > 0 and abs(a - b) <= rtol * max(abs(a), abs(b)))


def _diffs(a, b, path: str, rtol: float, out: list) -> None:
    """Every differing leaf (path, value in A, value in B), in document order."""
    num = (int, float)
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, num) and isinstance(b, num)):
        if type(a) is not type(b):
            out.append((path, a, b))
            return
    elif type(a) is not type(b):  # 1 vs 1.0: the same number, different bytes
        out.append((path, a, b))
        return
    if isinstance(a, dict):
        before = len(out)
        for k in a:
            if k not in b:
                out.append((_key(path, k), a[k], "<missing>"))
            else:
                _diffs(a[k], b[k], _key(path, k), rtol, out)
        out.extend((_key(path, k), "<missing>", b[k]) for k in b if k not in a)
        if len(out) == before and list(a) != list(b):
            out.append((path + " (key order)", list(a), list(b)))
    elif isinstance(a, list):
        for i, (x, y) in enumerate(zip(a, b)):
            _diffs(x, y, _key(path, i), rtol, out)
        if len(a) != len(b):
            out.append((path + " (length)", len(a), len(b)))
    elif isinstance(a, float) and isinstance(b, float):
        if not _numbers_equal(a, b, rtol):
            out.append((path, a, b))
    elif a != b:
        out.append((path, a, b))


def _show(v) -> str:
    s = v if v == "<missing>" else json.dumps(v, ensure_ascii=False)
    return s if len(s) <= 160 else s[:157] + "…"


def _largest_numeric(diffs) -> str:
    worst = None
    for _, x, y in diffs:
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool) \
                and not isinstance(y, bool) and math.isfinite(x) and math.isfinite(y):
            d = abs(x - y)
            rel = d / max(abs(x), abs(y)) if d else 0.0
            if worst is None or rel > worst[1]:
                worst = (d, rel)
    return "" if worst is None else f"; largest numeric difference {worst[0]:.3g} (relative {worst[1]:.3g})"


def compare(a: Path, b: Path, rtol: float) -> int:
    files_a = {p.name for p in a.iterdir() if p.suffix in (".json", ".jsonl") and p.name != MANIFEST}
    files_b = {p.name for p in b.iterdir() if p.suffix in (".json", ".jsonl") and p.name != MANIFEST}
    n_diff = 0
    for name in sorted(files_a - files_b):
        print(f"{name}: only in {a}")
    for name in sorted(files_b - files_a):
        print(f"{name}: only in {b}")
    same = 0
    for name in sorted(files_a & files_b):
        da, db = (a / name).read_bytes(), (b / name).read_bytes()
        if da == db:
            same += 1
            continue
        n_diff += 1
        diffs: list = []
        _diffs(_load(da), _load(db), "$", rtol, diffs)
        if not diffs:
            what = "within --rtol" if rtol else "the same JSON, different bytes (formatting)"
            print(f"{name}: bytes differ; {what}")
            continue
        path, x, y = diffs[0]
        print(f"{name}: first difference at {path}: {_show(x)} | {_show(y)}  "
              f"({len(diffs)} differing value(s){_largest_numeric(diffs)})")
    n_diff += len(files_a ^ files_b)
    # the manifests: exit codes, stderr, skipped combinations
    ma, mb = (json.loads((d / MANIFEST).read_text(encoding="utf-8")) if (d / MANIFEST).is_file() else None
              for d in (a, b))
    if ma and mb:
        runs_a, runs_b = ({r["file"]: r for r in m["runs"] + m["skipped"]} for m in (ma, mb))
        for name in sorted(runs_a.keys() & runs_b.keys()):
            ra, rb = runs_a[name], runs_b[name]
            if ra["exit"] != rb["exit"]:
                n_diff += 1
                print(f"{name}: exit {ra['exit']} | {rb['exit']}")
            if ra["stderr"] != rb["stderr"]:
                n_diff += 1
                print(f"{name}: stderr {_show(ra['stderr'])} | {_show(rb['stderr'])}")
        skip_a = {r["file"] for r in ma["skipped"]}
        skip_b = {r["file"] for r in mb["skipped"]}
        for name in sorted(skip_a ^ skip_b):
            n_diff += 1
            print(f"{name}: skipped (exit 2 inherent to the config) only in {a if name in skip_a else b}")
    else:
        print(f"note: no {MANIFEST} in {a if not ma else b}: exit codes and stderr not compared")
    print(f"{same} of {len(files_a | files_b)} files identical; {n_diff} difference(s)")
    return 1 if n_diff else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("outdir", nargs="?", type=Path, help="folder for the snapshot (new or empty)")
    ap.add_argument("--exe", default="grasp2f", help="the grasp2f executable (default: grasp2f on PATH)")
    ap.add_argument("--configs", type=Path, default=ROOT / "configs",
                    help="folder of *.toml configs and *.csv trajectories (default: this checkout's configs/)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("DIR_A", "DIR_B"), help="compare two snapshots")
    ap.add_argument("--rtol", type=float, default=0.0,
                    help="with --compare: numbers within this relative difference count as equal (default 0)")
    ns = ap.parse_args(argv)
    if ns.compare:
        if ns.outdir is not None:
            ap.error("give OUTDIR or --compare DIR_A DIR_B, not both")
        for d in ns.compare:
            if not d.is_dir():
                ap.error(f"{d}: not a folder")
        return compare(*ns.compare, ns.rtol)
    if ns.outdir is None:
        ap.error("give OUTDIR (or --compare DIR_A DIR_B)")
    return snapshot(ns.outdir, ns.exe, ns.configs.resolve(), ns.jobs)


if __name__ == "__main__":
    sys.exit(main())
