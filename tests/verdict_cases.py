"""Harness of tests/test_one_verdict.py: random configs, probes, and one verdict (``evaluate``) to judge them.

Issue 20 §1, "One verdict": every set a command reports is closed, and every
point of it — its ends included, a one-point set included — passes the verdict
``evaluate`` applies (``margin ≥ 0``, exactly: no rounding allowance); a point
1e-9 (relative) outside a reported end fails; no squeeze interval exceeds
``squeeze_max``; an optimum and every listed runner-up hold.

A *probe* is one grasp-and-load point (θ, λ', α, F*, M*), the constraint names
whose margins it judges (all of them, a family's, or one constraint's), and the
expected verdict: ``"hold"`` (every judged margin ≥ 0) or ``"fail"`` (some
judged margin < 0 or undefined).  Each command's result is turned into probes
(its reported ends, one-point sets, interior points, and the points just
outside each end that is neither a domain end nor shared with another interval
of the same set); :func:`judge` evaluates all probes of a result in one
vectorised ``evaluate`` call and returns the :class:`Violation` s.

Nothing here is tolerant: a probe that expects "hold" fails on a margin of
−1e-17.  What the harness must not do is ask a wrong question, so it skips:

* domain ends (θ = 0°/180°, which are limits — the set is probed at the
  1e-9° edge the API accepts instead; α = 0°/360°, the cut of the circle;
  F* = 0; ±inf; λ' = 0 or ``squeeze_max``) for the outside point;
* outside points that lie in another interval of the same set (an end shared
  with an adjacent interval), or outside the domain the API accepts.
"""

from __future__ import annotations

import functools
import math
import tomllib
from collections import Counter
from dataclasses import dataclass

import numpy as np
import tomli_w

import grasp2f
from grasp2f import Load

EDGE = 1e-9  # grasp2f.problem.THETA_EDGE_DEG: the API refuses θ closer than this to 0° or 180°
OUT_RTOL = 1e-9  # "a point 1e-9 (relative) outside"
THETA_DOMAIN = (0.0, 180.0)
ALPHA_DOMAIN = (0.0, 360.0)


def outside_step(x: float) -> float:
    """The step to a point 1e-9 relative outside ``x`` (absolute 1e-9 for |x| < 1)."""
    return OUT_RTOL * max(1.0, abs(x))


# --------------------------------------------------------------------------------------------- configs
def _r(x: float, nd: int = 4) -> float:
    """A value rounded for a readable config (reproducers are copied from assertion messages)."""
    return float(f"{float(x):.{nd}g}")


def random_document(seed: int) -> dict:
    """A TOML document (dict) drawn from ``seed``: both knuckles, ψ in a wide range, per-contact limits, SI.

    Seeds ≡ 4 (mod 5) are SI configs (metres, newtons, kg; a mass, so ``motion`` applies), a quarter of the
    rest have no hand.  Values are rounded to 4 significant digits so a config reads well in a message.
    """
    rng = np.random.default_rng([20, 1, seed])
    si = seed % 5 == 4
    r = _r(rng.uniform(0.01, 0.08)) if si else _r(math.exp(rng.uniform(math.log(0.1), math.log(3.0))))
    doc: dict = {}
    if si:
        doc["units"] = {"system": "si"}
    doc["object"] = {"radius": r}
    has_hand = si or rng.random() < 0.75
    if has_hand:
        u = rng.random()
        psi = 0.0 if u < 0.2 else _r(rng.uniform(-30, 30)) if u < 0.6 else _r(rng.uniform(-180, 180))
        knuckles = "in" if rng.random() < 0.5 else "out"
        hand = {
            "palm_width": _r(r * rng.uniform(0.5, 3.0)),
            "object_height": _r(r * rng.uniform(1.2, 3.0)),
            "tilt_deg": psi,
            "knuckles": knuckles,
            "finger1": [_r(r * rng.uniform(1.0, 4.0)), _r(r * rng.uniform(1.0, 4.0))],
            "finger2": [_r(r * rng.uniform(1.0, 4.0)), _r(r * rng.uniform(1.0, 4.0))],
        }
        if rng.random() < (0.5 if knuckles == "in" else 0.2):  # knuckles in and clear: rarely any grasp
            hand["clearance"] = False
        doc["hand"] = hand
    # F_nom (SI): a mass (motion needs one) or a force
    f_nom = 1.0
    load: dict = {}
    if si:
        if rng.random() < 0.7:
            load["mass"] = _r(rng.uniform(0.1, 2.0))
            f_nom = load["mass"] * 9.80665
        else:
            load["force"] = _r(rng.uniform(1.0, 20.0))
            f_nom = load["force"]
    limits: dict = {}
    limits["friction"] = _r(rng.uniform(0.15, 1.5)) if rng.random() < 0.5 else \
        [_r(rng.uniform(0.15, 1.5)), _r(rng.uniform(0.15, 1.5))]
    u = rng.random()
    if u < 0.7:
        crush = rng.uniform(0.8, 5.0, 2) * f_nom
        limits["crush"] = _r(crush[0]) if u < 0.35 else [_r(crush[0]), _r(crush[1])]
    if has_hand and rng.random() < 0.75:
        a = doc["hand"]["palm_width"] if si else 1.0
        tq = rng.uniform(0.8, 6.0, 4) * a * f_nom
        limits["torque"] = _r(tq[0]) if rng.random() < 0.5 else [_r(t) for t in tq]
    doc["limits"] = limits
    if rng.random() < 0.4:
        load["angle_deg"] = _r(rng.uniform(0.0, 360.0))
    if rng.random() < 0.3:
        load["moment"] = _r(rng.uniform(-0.4, 0.4) * (r * f_nom if si else 1.0))
    if load:
        doc["load"] = load
    doc["grasp"] = {"angle_deg": _r(rng.uniform(10.0, 170.0)), "squeeze": _r(rng.uniform(0.0, 3.0) * f_nom)}
    doc["feasible"] = {"squeeze": sorted({_r(rng.uniform(0.0, 0.6) * f_nom), _r(rng.uniform(0.6, 3.0) * f_nom)})}
    doc["optimize"] = {"squeeze_max": _r(rng.uniform(1.0, 5.0) * f_nom)}
    return doc


@dataclass(frozen=True)
class Case:
    """One config: its TOML text (what a user writes), the Spec it normalises to, and a label."""

    label: str
    toml: str
    spec: grasp2f.Spec

    @property
    def problem(self) -> grasp2f.GraspProblem:
        return self.spec.problem


def case_from_toml(label: str, text: str) -> Case:
    """Parse TOML text the way the CLI does (tomllib, then parse_config: validation and normalisation)."""
    return Case(label, text, grasp2f.parse_config(tomllib.loads(text), source=label))


@functools.cache
def random_case(seed: int) -> Case:
    return case_from_toml(f"seed {seed}", tomli_w.dumps(random_document(seed)))


# --------------------------------------------------------------------------------------------- probes
@dataclass
class Probe:
    """One point to evaluate and the verdict expected there (see the module docstring)."""

    theta: float
    squeeze: float
    alpha: float
    force: float
    moment: float
    expect: str  # "hold" | "fail"
    command: str  # e.g. "feasible λ'=1"
    what: str  # the set, e.g. "ALL", "family friction", "torque joint 1"
    kind: str  # "end lo", "end hi", "one-point set", "interior", "outside lo", ...
    names: tuple[str, ...] | None = None  # judged margins; None: every constraint (evaluate's holds)
    note: str = ""


@dataclass(frozen=True)
class Violation:
    """A probe whose verdict under ``evaluate`` is not the expected one (or a structural violation)."""

    case: Case
    command: str
    what: str
    kind: str
    point: str
    detail: str
    size: float = math.nan  # the most negative judged margin (a "hold" that fails), or the least one (a "fail" that
    #                         holds); nan for a structural violation without a margin
    aspect: str = "structure"  # "holds": a reported point fails; "outside": a point just outside holds; "structure"

    def __str__(self) -> str:
        return (f"[{self.case.label}] {self.command} | {self.what} | {self.kind}\n"
                f"    point: {self.point}\n    {self.detail}")


def structural(case: Case, command: str, what: str, kind: str, point: str, detail: str, *,
               aspect: str = "structure", size: float = math.nan) -> Violation:
    """A violation found without a probe: a bound exceeded, a set that is not the intersection it claims, …"""
    return Violation(case, command, what, kind, point, detail, size, aspect)


def _point_text(p: Probe) -> str:
    return (f"θ={p.theta!r}° λ'={p.squeeze!r} α={p.alpha!r}° F*={p.force!r} M*={p.moment!r}"
            + (f" ({p.note})" if p.note else ""))


PROBES: Counter = Counter()
"""Probes judged so far, by (command, expected verdict): the coverage test checks the suite is not vacuous."""


def judge(case: Case, probes: list[Probe]) -> list[Violation]:
    """Evaluate every probe (one vectorised ``evaluate`` call) and return those whose verdict differs."""
    if not probes:
        return []
    PROBES.update((p.command.split(" ")[0], p.expect) for p in probes)
    cols = [np.array([getattr(p, f) for p in probes], float) for f in ("theta", "squeeze", "alpha", "force", "moment")]
    ev = grasp2f.evaluate(case.problem, *cols)
    index = {n: k for k, n in enumerate(ev.names)}
    out = []
    for i, p in enumerate(probes):
        m = ev.margins[i]
        sel = list(range(len(ev.names))) if p.names is None else [index[n] for n in p.names if n in index]
        vals = m[sel]
        with np.errstate(invalid="ignore"):
            bad = ~(vals >= 0.0)  # nan (undefined) fails
        if p.names is None:
            assert bool(ev.holds[i]) == (not bad.any())  # the harness reads evaluate's own verdict
        fails = bool(bad.any())
        if p.expect == "hold" and fails:
            failing = ", ".join(f"{ev.names[sel[k]]}: {vals[k]:.3g}" for k in np.flatnonzero(bad))
            worst = float(np.min(np.where(np.isnan(vals), -np.inf, vals)))
            out.append(Violation(case, p.command, p.what, p.kind, _point_text(p),
                                 f"expected to HOLD, evaluate FAILS: {failing}", worst, "holds"))
        elif p.expect == "fail" and not fails:
            k = int(np.argmin(vals)) if len(vals) else 0
            least = f"{ev.names[sel[k]]}: {vals[k]:.3g}" if len(vals) else "(no margin)"
            out.append(Violation(case, p.command, p.what, p.kind, _point_text(p),
                                 f"expected to FAIL (1e-9 relative outside a reported end), evaluate HOLDS; "
                                 f"least judged margin {least}", float(vals[k]) if len(vals) else math.nan,
                                 "outside"))
    return out


def names_by_family(problem) -> dict[str, tuple[str, ...]]:
    out: dict[str, list[str]] = {}
    for c in grasp2f.constraints_of(problem):
        out.setdefault(c.family, [])
        if c.name not in out[c.family]:
            out[c.family].append(c.name)
    return {k: tuple(v) for k, v in out.items()}


def _sets_of(result_sets: dict, combined, problem) -> list[tuple[str, object, tuple[str, ...] | None]]:
    """(label, IntervalSet, judged names) for the combined set, each family's and each constraint's."""
    fams = names_by_family(problem)
    out = [("ALL", combined, None)]
    out += [(f"family {f}", s, fams.get(f, ())) for f, s in result_sets[0].items()]
    out += [(n, s, (n,)) for n, s in result_sets[1].items()]
    return out


def interval_probes(iset, domain, make, *, what: str, names, command: str, edge=None,
                    interior: bool = True) -> list[Probe]:
    """Probes of one IntervalSet over ``domain`` for one variable.

    ``make(x, expect, kind, note)`` builds the Probe at variable value x.  ``edge`` (θ only) maps an end at a
    domain limit to the closest value the API accepts (the set is then probed there, expecting "hold").
    """
    lo_d, hi_d = domain
    probes: list[Probe] = []

    def add(x, expect, kind, note=""):
        probes.append(make(float(x), expect, kind, note))

    for iv in iset.intervals:
        one = iv.lo == iv.hi
        for end, x, sign in (("lo", iv.lo, -1.0), ("hi", iv.hi, 1.0)):
            if one and end == "hi":
                break
            kind = "one-point set" if one else f"end {end}"
            domain_end = x == (lo_d if end == "lo" else hi_d) or math.isinf(x)
            if math.isinf(x):
                # an unbounded end: probe a far point of the set instead
                far = (iv.lo if end == "hi" else iv.hi)
                far = far + sign * 100.0 * max(1.0, abs(far)) if math.isfinite(far) else sign * 100.0
                add(far, "hold", f"far point ({end} = {'+' if sign > 0 else '-'}inf)")
                continue
            if edge is not None and (x < lo_d + edge or x > hi_d - edge):
                add(min(max(x, lo_d + edge), hi_d - edge), "hold", kind + " at the API's θ edge",
                    f"reported {x!r}")
            else:
                add(x, "hold", kind)
            if domain_end:
                continue
            for xo in (x + sign * outside_step(x),):
                if edge is not None and not (lo_d + edge <= xo <= hi_d - edge):
                    continue
                if not (lo_d <= xo <= hi_d) or iset.contains(xo):
                    continue  # outside the domain, or inside an adjacent interval of the same set
                add(xo, "fail", f"outside {end}" + (" of a one-point set" if one else ""), f"end {x!r}")
            if one:
                xo = x + outside_step(x)
                if (edge is None or xo <= hi_d - edge) and xo <= hi_d and not iset.contains(xo):
                    add(xo, "fail", "outside hi of a one-point set", f"end {x!r}")
        if interior and iv.lo < iv.hi and math.isfinite(iv.lo) and math.isfinite(iv.hi):
            for q in (0.25, 0.5, 0.75):
                add(iv.lo + q * (iv.hi - iv.lo), "hold", "interior")
    for p in probes:
        p.what, p.names, p.command = what, names, command
    return probes


# --------------------------------------------------------------------------------------------- feasible
def feasible_violations(case: Case, squeezes=None, load: Load | None = None) -> list[Violation]:
    """``feasible_angles_many``: every set of every squeeze (combined, per family, per constraint)."""
    spec = case.spec
    squeezes = spec.feasible_squeezes if squeezes is None else squeezes
    load = spec.load if load is None else load
    results = feasible_of(case) if squeezes is spec.feasible_squeezes and load is spec.load else \
        grasp2f.feasible_angles_many(case.problem, list(squeezes), load)
    out: list[Violation] = []
    probes: list[Probe] = []
    for res in results:
        lam = res.squeeze
        cmd = f"feasible λ'={lam!r}" + (f" ({spec.force_N(lam)!r} N)" if spec.is_si else "")
        for what, iset, names in _sets_of((res.families, res.constraints), res.feasible, case.problem):
            probes += interval_probes(
                iset, THETA_DOMAIN, lambda x, e, k, n, lam=lam: Probe(x, lam, load.angle_deg, load.force,
                                                                       load.moment, e, "", "", k, note=n),
                what=what, names=names, command=cmd, edge=EDGE)
        # the combined set is the intersection of the per-constraint sets: each of its points is in each of them
        for iv in res.feasible.intervals:
            for x in {iv.lo, iv.hi}:
                missing = [n for n, s in res.constraints.items() if not s.contains(x)]
                if missing:
                    out.append(structural(case, cmd, "ALL", "ALL end outside its own per-constraint sets",
                                          f"θ={x!r}° (ALL interval [{iv.lo!r}, {iv.hi!r}])",
                                          "not in the sets of: " + "; ".join(
                                              f"{n} {res.constraints[n].as_lists()}" for n in missing)))
    return out + judge(case, probes)


# --------------------------------------------------------------------------------------------- squeeze
def squeeze_probes(case: Case, theta: float, load: Load, lo, hi, squeeze_max: float, command: str,
                   conflict=()) -> tuple[list[Probe], list[Violation]]:
    """Probes of one squeeze interval [lo, hi] at (θ, load); structural: hi ≤ squeeze_max."""
    out: list[Violation] = []
    if lo is None or (isinstance(lo, float) and math.isnan(lo)):
        return [], out
    lo, hi = float(lo), float(hi)
    pt = f"θ={theta!r}° α={load.angle_deg!r}° F*={load.force!r} M*={load.moment!r}"
    if hi > squeeze_max:
        out.append(structural(case, command, "λ' interval", "hi above squeeze_max", pt,
                              f"interval [{lo!r}, {hi!r}] exceeds squeeze_max = {squeeze_max!r} "
                              f"by {hi - squeeze_max:.3g}"))
    if lo < 0:
        out.append(structural(case, command, "λ' interval", "lo below 0", pt, f"interval [{lo!r}, {hi!r}]"))
    if lo > hi:
        out.append(structural(case, command, "λ' interval", "lo > hi", pt, f"[{lo!r}, {hi!r}]"))
        return [], out
    # probe the reported ends as reported (even one above squeeze_max): the domain is [0, squeeze_max]
    iset = grasp2f.IntervalSet((grasp2f.Interval(lo, hi),), (0.0, squeeze_max), 0.0)
    probes = interval_probes(
        iset, (0.0, squeeze_max),
        lambda x, e, k, n: Probe(theta, x, load.angle_deg, load.force, load.moment, e, "", "", k, note=n),
        what="λ' interval", names=None, command=command)
    probes = [p for p in probes if p.squeeze >= 0.0]
    return probes, out


def squeeze_thetas(case: Case, n_grid: int = 9) -> list[float]:
    """The grasp angle, a grid, and the ends of every feasible ALL set (where the interval degenerates)."""
    spec = case.spec
    th = [spec.grasp_angle_deg] + list(np.linspace(5.0, 175.0, n_grid))
    for res in feasible_of(case):
        for iv in res.feasible.intervals:
            for x in (iv.lo, iv.hi):
                if EDGE <= x <= 180.0 - EDGE:
                    th.append(x)
    return [float(t) for t in dict.fromkeys(th)]


_FEASIBLE: dict = {}


def feasible_of(case: Case):
    """``feasible_angles_many`` of the case's own squeezes and load, computed once per case."""
    hit = _FEASIBLE.get(id(case))
    if hit is None or hit[0] is not case:
        hit = _FEASIBLE[id(case)] = (case, grasp2f.feasible_angles_many(
            case.problem, list(case.spec.feasible_squeezes), case.spec.load))
    return hit[1]


def si_reentered(spec, lam: float, side: int = 0) -> float:
    """λ' as re-entered in an SI config: the reported newtons (an end converted toward the inside of its set,
    ``side`` +1 for a lower end, −1 for an upper one, as the JSON reports it), normalised again (λ/F_nom)."""
    return spec.force_N(lam, side) / spec.force_scale


def squeeze_violations(case: Case, *, compiled: bool = False) -> list[Violation]:
    """``squeeze_interval`` (scalar), ``squeeze_range`` (vectorised) and, if asked, ``squeeze_function``."""
    spec, P = case.spec, case.problem
    thetas = squeeze_thetas(case)
    load = spec.load
    out: list[Violation] = []
    probes: list[Probe] = []
    smaxes = (math.inf, spec.optimize_squeeze_max)
    for smax in smaxes:
        tag = "" if math.isinf(smax) else f" squeeze_max={smax!r}"
        lo, hi = grasp2f.squeeze_range(P, np.array(thetas), load.angle_deg, load.force, load.moment,
                                       squeeze_max=smax)
        for t, a, b in zip(thetas, lo, hi):
            pr, v = squeeze_probes(case, t, load, a, b, smax, f"squeeze_range{tag}")
            probes += pr
            out += v
        at = grasp2f.squeeze_function(P, squeeze_max=smax) if compiled and math.isfinite(smax) else None
        for t in thetas:
            si = grasp2f.squeeze_interval(P, t, load, squeeze_max=smax)
            pr, v = squeeze_probes(case, t, load, si.lo, si.hi, smax, f"squeeze_interval{tag}")
            probes += pr
            out += v
            if spec.is_si and si.lo is not None:
                for x, end, side in ((si.lo, "lo", 1), (si.hi, "hi", -1)):
                    if math.isfinite(x):
                        probes.append(Probe(t, si_reentered(spec, x, side), load.angle_deg, load.force, load.moment,
                                            "hold", f"squeeze_interval{tag} (SI)", "λ' interval",
                                            f"end {end} re-entered in N", note=f"{spec.force_N(x, side)!r} N"))
            if at is not None:
                sf = at(t, load)
                pr, v = squeeze_probes(case, t, load, sf.lo, sf.hi, smax, f"squeeze_function{tag}")
                probes += pr
                out += v
    return out + judge(case, probes)


# --------------------------------------------------------------------------------------------- tolerance
_VAR_LOAD = {
    "alpha": lambda load, x: (x, load.force, load.moment),
    "force": lambda load, x: (load.angle_deg, x, load.moment),
    "moment": lambda load, x: (load.angle_deg, load.force, x),
}
_DOMAIN = {"alpha": ALPHA_DOMAIN, "force": (0.0, math.inf), "moment": (-math.inf, math.inf)}


def _band_probes(case: Case, theta, lam, load, var, iset, what, names, command, interior=True):
    def make(x, e, k, n):
        a, f, m = _VAR_LOAD[var](load, x)
        return Probe(theta, lam, a, f, m, e, "", "", k, note=n)
    return interval_probes(iset, _DOMAIN[var], make, what=what, names=names, command=command, interior=interior)


_TOLERANCE: dict = {}


def tolerance_of(case: Case, theta: float, lam: float, load: Load):
    """``load_tolerance`` of (θ, λ', load), computed once per case (tolerance and withstand both read it)."""
    key = (id(case), theta, lam, load)
    hit = _TOLERANCE.get(key)
    if hit is None or hit[0] is not case:
        hit = _TOLERANCE[key] = (case, grasp2f.load_tolerance(case.problem, theta, lam, load))
    return hit[1]


def tolerance_violations(case: Case, theta: float, lam: float, load: Load | None = None) -> list[Violation]:
    """``load_tolerance`` at (θ, λ'): every α, F*, M* set (combined, per family, per constraint), the α deviation,
    and the verdict at the nominal load."""
    spec, P = case.spec, case.problem
    load = spec.load if load is None else load
    res = tolerance_of(case, theta, lam, load)
    cmd = f"tolerance θ={theta!r} λ'={lam!r}"
    probes: list[Probe] = []
    for var in ("alpha", "force", "moment"):
        band = getattr(res, var)
        for what, iset, names in _sets_of((band.families, band.constraints), band.band, P):
            probes += _band_probes(case, theta, lam, load, var, iset, f"{var}: {what}", names, cmd)
        dev = band.deviation
        if var == "alpha" and dev is not None and not (dev.lo == -180.0 and dev.hi == 180.0):
            for x, end in ((dev.lo, "lo"), (dev.hi, "hi")):
                a = (load.angle_deg + x) % 360.0
                probes.append(Probe(theta, lam, a, load.force, load.moment, "hold", cmd, "alpha: deviation",
                                    f"deviation {end} (α0 + {x!r})"))
    # the verdict at the nominal load itself: tolerance's holds_at_nominal/reachable/clear vs evaluate's
    ev = grasp2f.evaluate(P, theta, lam, load.angle_deg, load.force, load.moment)
    says = res.reachable and res.clear and res.holds_at_nominal
    out = []
    if says != bool(ev.holds):
        bad = ", ".join(f"{n}: {m:.3g}" for n, m in zip(ev.names, ev.margins) if not m >= 0)
        out.append(structural(case, cmd, "verdict at the nominal load", "holds_at_nominal ≠ evaluate.holds",
                              f"θ={theta!r}° λ'={lam!r} α={load.angle_deg!r}° F*={load.force!r} M*={load.moment!r}",
                              f"tolerance says {'holds' if says else 'fails'} (violated={res.violated}), "
                              f"evaluate {'holds' if ev.holds else 'fails: ' + bad}"))
    return out + judge(case, probes)


def best_margin_over_squeeze(problem, theta, loads, squeeze_max: float, rounds: int = 9, n: int = 65):
    """max over λ' ∈ [0, squeeze_max] of evaluate's smallest margin, per load (an independent search).

    Every margin is affine in λ' (or constant), and each constraint's is the minimum of its rows, so the smallest
    margin is concave in λ': a zooming grid finds its maximum to ~squeeze_max · (2/64)^rounds.  Returns (value, λ').
    """
    loads = np.asarray(loads, float).reshape(-1, 3)
    P = loads.shape[0]
    lo = np.zeros(P)
    hi = np.full(P, float(squeeze_max))
    best = np.full(P, -np.inf)
    arg = np.zeros(P)
    for _ in range(rounds):
        grid = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, n)[None, :]
        ev = grasp2f.evaluate(problem, theta, grid, loads[:, 0:1], loads[:, 1:2], loads[:, 2:3])
        m = np.nanmin(np.where(np.isnan(ev.margins), -np.inf, ev.margins), axis=-1)
        k = np.argmax(m, axis=1)
        v = m[np.arange(P), k]
        better = v > best
        best = np.where(better, v, best)
        arg = np.where(better, grid[np.arange(P), k], arg)
        step = (hi - lo) / (n - 1)
        lo, hi = np.maximum(lo, grid[np.arange(P), k] - step), np.minimum(hi, grid[np.arange(P), k] + step)
    return best, arg


def adaptive_violations(case: Case, theta: float, squeeze_max: float, load: Load | None = None) -> list[Violation]:
    """``adaptive_tolerance``: at each finite band end the listed squeezes hold; just outside, none does."""
    spec, P = case.spec, case.problem
    load = spec.load if load is None else load
    bands = grasp2f.adaptive_tolerance(P, theta, load, squeeze_max=squeeze_max)
    cmd = f"adaptive_tolerance θ={theta!r} squeeze_max={squeeze_max!r}"
    out: list[Violation] = []
    probes: list[Probe] = []
    outside: list[tuple[str, float, tuple]] = []
    for var, ab in bands.items():
        dom = _DOMAIN[var]
        ends = {x: (lo, hi) for x, lo, hi in ab.end_squeeze}
        for iv in ab.band.intervals:
            for end, x, sign in (("lo", iv.lo, -1.0), ("hi", iv.hi, 1.0)):
                if not math.isfinite(x):
                    continue
                a, f, m = _VAR_LOAD[var](load, x)
                lam = ends.get(x)
                if lam is None:
                    if not (var != "alpha" and x == dom[0]):
                        out.append(structural(case, cmd, var, f"end {end} without its squeeze", f"{var}={x!r}",
                                              f"end_squeeze has no entry for {x!r}: {ab.end_squeeze}"))
                    lam = (None, None)
                lam_lo, lam_hi = lam
                if x != dom[0] or var != "force":
                    if lam_lo is None:
                        out.append(structural(case, cmd, var, f"end {end}: no squeeze holds",
                                              f"{var}={x!r}", f"end_squeeze {lam}"))
                    else:
                        if lam_hi > squeeze_max:
                            out.append(structural(case, cmd, var, f"end {end}: λ'max above squeeze_max",
                                                  f"{var}={x!r}", f"λ' ∈ [{lam_lo!r}, {lam_hi!r}], "
                                                  f"squeeze_max {squeeze_max!r}"))
                        for y, which in ((lam_lo, "λ'min"), (lam_hi, "λ'max")):
                            probes.append(Probe(theta, y, a, f, m, "hold", cmd, f"{var} band",
                                                f"end {end} at its {which}" + (" (one-point band)"
                                                                                if iv.lo == iv.hi else "")))
                if x in dom:  # α = 0°/360°, F* = 0 (M*'s domain ends are infinite)
                    continue
                xo = x + sign * outside_step(x)
                if ab.band.contains(xo) or not (dom[0] <= xo <= dom[1]):
                    continue
                outside.append((var, xo, _VAR_LOAD[var](load, xo), end, x))
    out += judge(case, probes)
    if outside:
        PROBES[("adaptive_tolerance", "fail")] += len(outside)
        best, arg = best_margin_over_squeeze(P, theta, [o[2] for o in outside], squeeze_max)
        for (var, _xo, (a, f, m), end, x), v, lam in zip(outside, best, arg):
            if v >= 0:
                out.append(structural(case, cmd, f"{var} band", f"outside {end}: some λ' holds",
                                      f"θ={theta!r}° λ'={lam!r} α={a!r}° F*={f!r} M*={m!r} (end {x!r})",
                                      f"expected no λ' ∈ [0, {squeeze_max!r}] to hold 1e-9 outside the band; "
                                      f"evaluate holds at λ'={lam!r} (smallest margin {v:.3g})",
                                      aspect="outside", size=float(v)))
    # squeeze_interval at the α band ends and just beyond (W1: a one-point interval there that fails)
    if "alpha" in bands:
        for iv in bands["alpha"].band.intervals:
            for x, sign in ((iv.lo, -1.0), (iv.hi, 1.0)):
                if x in ALPHA_DOMAIN:
                    continue
                for k in (0.0, 0.1, 1.0):
                    at = Load(x + sign * k * outside_step(x), load.force, load.moment)
                    si = grasp2f.squeeze_interval(P, theta, at, squeeze_max=squeeze_max)
                    pr, v = squeeze_probes(case, theta, at, si.lo, si.hi, squeeze_max,
                                           f"squeeze_interval squeeze_max={squeeze_max!r} at an adaptive α end"
                                           + ("" if k == 0 else f" + {k:g}·1e-9 outside"))
                    out += v + judge(case, pr)
    return out


def envelope_violations(case: Case, theta: float, lam: float, step: float = 30.0) -> list[Violation]:
    spec, P = case.spec, case.problem
    env = grasp2f.load_envelope(P, theta, lam, step_deg=step, moment=spec.load.moment)
    cmd = f"envelope θ={theta!r} λ'={lam!r}"
    probes: list[Probe] = []
    for a, iset in env:
        probes += _band_probes(case, theta, lam, Load(a, 1.0, spec.load.moment), "force", iset, f"F* at α={a:g}°",
                               None, cmd, interior=False)
    return judge(case, probes)


# --------------------------------------------------------------------------------------------- withstand
def withstand_violations(case: Case, theta: float, lam: float, boxes) -> list[Violation]:
    """Each box: "holds" ⇒ every corner and every row's worst load holds; "fails" ⇒ the worst load fails."""
    P = case.problem
    out: list[Violation] = []
    probes: list[Probe] = []
    for label, (al, fo, mo) in boxes:
        res = grasp2f.withstand(P, theta, lam, alpha=al, force=fo, moment=mo)
        cmd = f"withstand θ={theta!r} λ'={lam!r} α∈{list(al)} F*∈{list(fo)} M*∈{list(mo)} ({label})"
        if res.holds:
            pts = [(r.angle_deg, r.force, r.moment, f"worst load of {r.name}") for r in res.rows]
            pts += [(a, f, m, "box corner") for a in al for f in fo for m in mo]
            for a, f, m, k in pts:
                probes.append(Probe(theta, lam, a, f, m, "hold", cmd, "holds", k))
        elif res.worst is not None:
            w = res.worst
            probes.append(Probe(theta, lam, w.angle_deg, w.force, w.moment, "fail", cmd, "fails",
                                f"worst load ({w.name}, margin {w.margin:.3g})"))
    return out + judge(case, probes)


def boxes_from_tolerance(case: Case, theta: float, lam: float):
    """Boxes at the edge of the tolerance bands at (θ, λ'): the band component around the nominal, and 1e-9
    wider (each one variable; the others nominal)."""
    load = case.spec.load
    res = tolerance_of(case, theta, lam, load)
    nominal = ((load.angle_deg, load.angle_deg), (load.force, load.force), (load.moment, load.moment))
    boxes = [("nominal load", nominal)]
    for var, k in (("alpha", 0), ("force", 1), ("moment", 2)):
        band = getattr(res, var)
        if var == "alpha":
            dev = band.deviation
            if dev is None or (dev.lo == -180.0 and dev.hi == 180.0):
                continue
            lo, hi = load.angle_deg + dev.lo, load.angle_deg + dev.hi
        else:
            comp = band.band.component(nominal[k][0])
            if comp is None:
                continue
            lo, hi = comp.lo, comp.hi
        if not (math.isfinite(lo) and math.isfinite(hi)):
            continue
        b = list(nominal)
        b[k] = (lo, hi)
        boxes.append((f"{var} band", tuple(b)))
        wlo = lo - outside_step(lo) if not (var == "force" and lo == 0.0) else lo
        b = list(nominal)
        b[k] = (wlo, hi + outside_step(hi))
        if var == "alpha" and b[k][1] - b[k][0] > 360.0:
            continue
        boxes.append((f"{var} band widened by 1e-9", tuple(b)))
    return boxes


# --------------------------------------------------------------------------------------------- optimize
def optimize_violations(case: Case, index: str, squeeze_max: float | None = None, **kw) -> list[Violation]:
    spec = case.spec
    smax = spec.optimize_squeeze_max if squeeze_max is None else squeeze_max
    res = grasp2f.optimize(case.problem, index, spec.load, squeeze_max=smax, **kw)
    cmd = f"optimize {index} squeeze_max={smax!r}"
    load = spec.load
    out, probes = [], []
    for k, o in enumerate([res.best] + list(res.others) if res.best is not None else []):
        what = "best" if k == 0 else f"runner-up {k}"
        pt = f"θ={o.angle_deg!r}° λ'={o.squeeze!r} (value {o.value!r})"
        if not (0.0 <= o.squeeze <= smax):
            out.append(structural(case, cmd, what, "λ' outside [0, squeeze_max]", pt, f"squeeze_max {smax!r}"))
        if not (EDGE <= o.angle_deg <= 180.0 - EDGE):
            out.append(structural(case, cmd, what, "θ outside the API's domain", pt, ""))
            continue
        probes.append(Probe(o.angle_deg, o.squeeze, load.angle_deg, load.force, load.moment, "hold", cmd, what,
                            "optimum", note=f"value {o.value!r}"))
        if spec.is_si:
            probes.append(Probe(o.angle_deg, si_reentered(spec, o.squeeze), load.angle_deg, load.force, load.moment,
                                "hold", cmd + " (SI)", what, "optimum re-entered in N",
                                note=f"{spec.force_N(o.squeeze)!r} N"))
    return out + judge(case, probes)


# --------------------------------------------------------------------------------------------- motion
def random_trajectory(seed: int, n: int = 40):
    rng = np.random.default_rng([20, 2, seed])
    t = np.linspace(0.0, 1.0, n)
    g = 9.80665
    k = rng.uniform(0.5, 3.0, 4)
    ph = rng.uniform(0, 2 * np.pi, 4)
    return grasp2f.Trajectory.from_arrays(
        t, ax=rng.uniform(0.02, 0.5) * g * np.sin(2 * np.pi * k[0] * t + ph[0]),
        ay=rng.uniform(0.02, 0.5) * g * np.sin(2 * np.pi * k[1] * t + ph[1]),
        hand_deg=rng.uniform(0, 15) * np.sin(2 * np.pi * k[2] * t + ph[2]),
        alpha_dd=rng.uniform(0, 20) * np.sin(2 * np.pi * k[3] * t + ph[3]), source=f"<random {seed}>")


def motion_violations(case: Case, seed: int, angle: float | None = None, squeeze: float | None = None
                      ) -> list[Violation]:
    """``motion``: per-sample verdicts and squeeze intervals, the squeeze window, the acceleration scale."""
    spec, P = case.spec, case.problem
    traj = random_trajectory(seed)
    res = grasp2f.motion(spec, traj, angle, squeeze)
    theta, lam = res.angle_deg, res.squeeze
    s = res.sample_arrays()
    cmd = f"motion θ={theta!r} λ'={lam!r}"
    out: list[Violation] = []
    probes: list[Probe] = []
    ev = grasp2f.evaluate(P, theta, lam, s.alpha_deg, s.force, s.moment)
    for i in np.flatnonzero(np.asarray(ev.holds, bool) != np.asarray(s.holds, bool)):
        out.append(structural(case, cmd, "per-sample verdict", "motion holds ≠ evaluate.holds",
                              f"t={float(s.t[i])!r} α={float(s.alpha_deg[i])!r} F*={float(s.force[i])!r} "
                              f"M*={float(s.moment[i])!r}",
                              f"motion says {bool(s.holds[i])}, evaluate {bool(ev.holds[i])}"))
    for i in range(len(s.t)):
        a, f, m = float(s.alpha_deg[i]), float(s.force[i]), float(s.moment[i])
        lo, hi = float(s.squeeze_lo[i]), float(s.squeeze_hi[i])
        if math.isnan(lo):
            continue
        for x, end in ((lo, "lo"), (hi, "hi")):
            if math.isfinite(x):
                probes.append(Probe(theta, x, a, f, m, "hold", cmd, "per-sample λ' interval", f"end {end}",
                                    note=f"t={float(s.t[i])!r}"))
    out += judge(case, probes)

    def at_all(lam_x, loads, expect, what, kind, note):
        """Every sample holds (expect "hold"), or some sample fails (expect "fail"), at λ' = lam_x."""
        a, f, m = loads
        PROBES[("motion", expect)] += 1
        e = grasp2f.evaluate(P, theta, lam_x, a, f, m)
        holds = np.asarray(e.holds, bool)
        if expect == "hold" and not holds.all():
            i = int(np.flatnonzero(~holds)[0])
            bad = ", ".join(f"{nm}: {v:.3g}" for nm, v in zip(e.names, e.margins[i]) if not v >= 0)
            out.append(structural(case, cmd, what, kind, f"λ'={lam_x!r} ({note}) at t={float(s.t[i])!r}",
                                  f"expected every sample to HOLD, evaluate FAILS: {bad}", aspect="holds",
                                  size=float(np.nanmin(e.margins[i]))))
        if expect == "fail" and holds.all():
            k = np.nanargmin(np.nanmin(e.margins, axis=-1))
            out.append(structural(case, cmd, what, kind, f"λ'={lam_x!r} ({note})",
                                  f"expected some sample to FAIL 1e-9 outside, every sample HOLDS (least margin "
                                  f"{np.nanmin(e.margins[k]):.3g} at t={float(s.t[k])!r})", aspect="outside",
                                  size=float(np.nanmin(e.margins[k]))))

    loads = (s.alpha_deg, s.force, s.moment)
    if res.squeeze_window is not None:
        wlo, whi = res.squeeze_window
        for x, end, sign in ((wlo, "lo", -1.0), (whi, "hi", 1.0)):
            if not math.isfinite(x):
                continue
            at_all(x, loads, "hold", "squeeze window", f"end {end}", "as reported")
            if spec.is_si:
                side = 1 if end == "lo" else -1
                at_all(si_reentered(spec, x, side), loads, "hold", "squeeze window", f"end {end} re-entered in N",
                       f"{spec.force_N(x, side)!r} N")
            xo = x + sign * outside_step(x)
            if xo >= 0.0 and not (end == "lo" and x == 0.0):
                at_all(xo, loads, "fail", "squeeze window", f"outside {end}", f"end {x!r}")
    if res.accel_scale is not None and res.accel_scale > 0:
        body = grasp2f.body_of(spec)
        for sc, expect, kind in ((res.accel_scale, "hold", "accel_scale"),
                                 (res.accel_scale * (1 + OUT_RTOL), "fail", "outside accel_scale")):
            ml = grasp2f.motion_loads(spec, body, traj, scale=sc)
            at_all(lam, (ml.alpha_deg, ml.force, ml.moment), expect, "acceleration scale", kind, f"s={sc!r}")
    return out


# --------------------------------------------------------------------------------------------- summaries
def summarise(violations: list[Violation], limit: int = 12) -> str:
    """Counts by (command head, kind) and the first ``limit`` violations in full (with their configs)."""
    heads = Counter((v.command.split(" ")[0], v.kind) for v in violations)
    worst: dict = {}
    for v in violations:
        key = (v.command.split(" ")[0], v.kind)
        if not math.isnan(v.size) and (key not in worst or abs(v.size) > abs(worst[key])):
            worst[key] = v.size
    lines = [f"{len(violations)} violation(s) of 'one verdict' in {len({v.case.label for v in violations})} "
             "config(s), by command and kind (largest margin involved):"]
    lines += [f"  {n:4d} × {c}: {k}" + (f" ({worst[(c, k)]:.3g})" if (c, k) in worst else "")
              for (c, k), n in heads.most_common()]
    shown = set()
    for v in violations[:limit]:
        lines.append(str(v))
        if v.case.label not in shown:
            shown.add(v.case.label)
            lines.append("    config:\n" + "\n".join("      " + ln for ln in v.case.toml.strip().splitlines()))
    if len(violations) > limit:
        lines.append(f"  … and {len(violations) - limit} more")
    return "\n".join(lines)


