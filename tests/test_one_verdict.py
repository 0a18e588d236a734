"""Issue 20 §1, "One verdict": every reported set holds under ``evaluate``, ends and one-point sets included.

    A reported set is closed and every point of it — its ends included, a one-point set included — passes
    the same verdict ``evaluate`` applies; an end that exists only by a rounding allowance is not reported;
    no interval exceeds ``squeeze_max``; an optimum and every listed runner-up hold.

Three layers (the harness is ``tests/verdict_cases.py``; its docstring says what a probe is and what it skips):

* ``test_regression`` — the failures found before the rule was written (W1–W4, the SI can, optimize's
  runner-ups), one row each, with the config and the call;
* the property tests — 300 random configs (TOML text through ``parse_config``: both knuckles, ψ up to ±180°,
  per-contact friction and crush, per-joint torque, with and without hand, crush, torque and clearance, every
  fifth one SI) through every command of the Python API.  Each (command, block of 75 seeds) is three tests:
  ``test_reported_points_hold`` (ends, one-point sets, interior points: ``evaluate`` holds — for a family's or
  a constraint's own set, its own margins ≥ 0), ``test_points_just_outside_fail`` (1e-9 relative outside every
  end that is not a domain end nor shared with a neighbour: ``evaluate`` fails) and ``test_reported_structure``
  (no squeeze interval above ``squeeze_max``, the combined θ-set inside every per-constraint set, a command's
  own holds/fails verdict equal to ``evaluate``'s);
* ``test_cli_round_trip`` — the JSON of ``feasible``, ``squeeze``, ``tolerance --vary all`` and ``optimize``
  fed back to ``evaluate --json`` at the reported ends (the numbers as printed, SI ones in newtons).

Nothing is tolerant: a margin of −1e-17 at a reported end is a failure, because ``evaluate`` says so.
"""

from __future__ import annotations

import functools
import json
import math
from collections import Counter

import pytest
from typer.testing import CliRunner

import grasp2f
from grasp2f import Load
from grasp2f.cli import app

from . import verdict_cases as vc

SEEDS = range(300)
BLOCKS = [range(k, k + 75) for k in range(0, 300, 75)]
INDICES = ("disturbance_radius", "epsilon_l1", "alpha_band", "force_band", "moment_band")


# ------------------------------------------------------------------------------------------- the commands
def _inside_feasible(case):
    """(θ, λ') inside the first non-empty combined feasible set (tolerance and withstand then have bands)."""
    for res in vc.feasible_of(case):
        if res.feasible.intervals:
            iv = res.feasible.intervals[0]
            return min(max(0.5 * (iv.lo + iv.hi), vc.EDGE), 180.0 - vc.EDGE), res.squeeze
    return None


def _grasps(case):
    """The candidate grasp of the config, and a grasp inside its feasible set when there is one."""
    out = [(case.spec.grasp_angle_deg, case.spec.grasp_squeeze)]
    inside = _inside_feasible(case)
    return out + ([inside] if inside else [])


def _tolerance(case, seed):
    return [v for t, lam in _grasps(case) for v in vc.tolerance_violations(case, t, lam)]


def _withstand(case, seed):
    return [v for t, lam in _grasps(case) for v in vc.withstand_violations(case, t, lam,
                                                                          vc.boxes_from_tolerance(case, t, lam))]


def _optimize(case, seed):
    if seed % 5 != (seed // 5) % 5:
        return None  # one seed in five, every residue (SI too) in turn: optimize is the slowest command
    return vc.optimize_violations(case, INDICES[(seed // 25) % len(INDICES)], grid_deg=2.0, refine_iterations=60)


def _motion(case, seed):
    """The candidate grasp along a random move, and a grasp inside the feasible set (which often holds)."""
    if not (case.spec.is_si and case.spec.mass_kg is not None):
        return None
    return [v for t, lam in _grasps(case) for v in vc.motion_violations(case, seed, t, lam)]


COMMANDS = {
    "feasible": lambda case, seed: vc.feasible_violations(case),
    "squeeze": lambda case, seed: vc.squeeze_violations(case, compiled=seed % 6 == 0),
    "tolerance": _tolerance,
    "adaptive": lambda case, seed: vc.adaptive_violations(case, case.spec.grasp_angle_deg,
                                                          case.spec.optimize_squeeze_max),
    "envelope": lambda case, seed: [v for t, lam in _grasps(case) for v in vc.envelope_violations(case, t, lam)],
    "withstand": _withstand,
    "optimize": _optimize,
    "motion": _motion,
}


@functools.cache
def violations_of(command: str, seed: int):
    """The violations of one command on one random config (None: the command does not apply), computed once."""
    return COMMANDS[command](vc.random_case(seed), seed)


def _block_violations(command: str, block: range, aspect: str) -> list:
    """The violations of one aspect ("holds", "outside", "structure") over a block of seeds."""
    return [v for seed in block for v in (violations_of(command, seed) or ()) if v.aspect == aspect]


_PARAMS = [pytest.param(cmd, block, id=f"{cmd}-seeds{block.start}-{block.stop - 1}")
           for cmd in COMMANDS for block in BLOCKS]


@pytest.mark.parametrize("command, block", _PARAMS)
def test_reported_points_hold(command, block):
    found = _block_violations(command, block, "holds")
    assert not found, vc.summarise(found)


@pytest.mark.parametrize("command, block", _PARAMS)
def test_points_just_outside_fail(command, block):
    found = _block_violations(command, block, "outside")
    assert not found, vc.summarise(found)


@pytest.mark.parametrize("command, block", _PARAMS)
def test_reported_structure(command, block):
    found = _block_violations(command, block, "structure")
    assert not found, vc.summarise(found)


# ------------------------------------------------------------------------------------------- not vacuous
def test_the_random_configs_cover_the_space():
    """≥ 300 configs, and the mix the rule names: both knuckles, wide ψ, per-contact limits, SI, no hand, …"""
    docs = [vc.random_document(s) for s in SEEDS]
    hands = [d["hand"] for d in docs if "hand" in d]
    mix = Counter()
    mix["configs"] = len(docs)
    mix["knuckles in"] = sum(h["knuckles"] == "in" for h in hands)
    mix["knuckles out"] = sum(h["knuckles"] == "out" for h in hands)
    mix["|ψ| > 90°"] = sum(abs(h["tilt_deg"]) > 90 for h in hands)
    mix["no hand"] = sum("hand" not in d for d in docs)
    mix["clearance off"] = sum(h.get("clearance") is False for h in hands)
    mix["per-contact friction"] = sum(isinstance(d["limits"]["friction"], list) for d in docs)
    mix["per-contact crush"] = sum(isinstance(d["limits"].get("crush"), list) for d in docs)
    mix["no crush"] = sum("crush" not in d["limits"] for d in docs)
    mix["per-joint torque"] = sum(isinstance(d["limits"].get("torque"), list) for d in docs)
    mix["SI"] = sum("units" in d for d in docs)
    mix["SI with mass"] = sum("mass" in d.get("load", {}) for d in docs)
    need = {"configs": 300, "knuckles in": 60, "knuckles out": 60, "|ψ| > 90°": 40, "no hand": 30,
            "clearance off": 30, "per-contact friction": 60, "per-contact crush": 40, "no crush": 40,
            "per-joint torque": 40, "SI": 60, "SI with mass": 30}
    short = {k: (mix[k], n) for k, n in need.items() if mix[k] < n}
    assert not short, f"the random configs miss part of the space (got, needed): {short}"
    for s in SEEDS:  # every document is a valid config
        vc.random_case(s)


def test_the_probes_are_not_vacuous():
    """Every command is probed at many reported points and many points just outside (so a pass means something)."""
    for cmd in COMMANDS:
        for s in SEEDS:
            violations_of(cmd, s)
    need = {("feasible", "hold"): 25000, ("feasible", "fail"): 6000, ("squeeze_range", "hold"): 5000,
            ("squeeze_range", "fail"): 1500, ("squeeze_interval", "hold"): 5000, ("squeeze_interval", "fail"): 2000,
            ("squeeze_function", "hold"): 400, ("squeeze_function", "fail"): 100, ("tolerance", "hold"): 40000,
            ("tolerance", "fail"): 8000, ("adaptive_tolerance", "hold"): 600, ("adaptive_tolerance", "fail"): 200,
            ("envelope", "hold"): 1500, ("envelope", "fail"): 900, ("withstand", "hold"): 5000,
            ("withstand", "fail"): 300, ("optimize", "hold"): 35, ("motion", "hold"): 900, ("motion", "fail"): 20}
    got = vc.PROBES
    short = {f"{c} {e}": (got[(c, e)], n) for (c, e), n in need.items() if got[(c, e)] < n}
    assert not short, f"too few probes (got, needed): {short}"


def test_the_harness_sees_a_shifted_end():
    """The harness itself: on the thesis's Table 4.1 set [90°, 161.565°] at λ' = 1, an end moved 1e-7° outward
    is caught as a failing reported point, one moved 1e-6° inward (more than the 1e-9-relative step) as a holding
    outside point."""
    case = vc.case_from_toml("thesis", open(_config("whalen1988.toml"), encoding="utf-8").read())
    iv = grasp2f.feasible_angles(case.spec, 1.0).feasible.intervals[0]

    def probes(lo, hi):
        s = grasp2f.IntervalSet((grasp2f.Interval(lo, hi),), vc.THETA_DOMAIN)
        return vc.interval_probes(s, vc.THETA_DOMAIN, lambda x, e, k, n: vc.Probe(x, 1.0, 180.0, 1.0, 0.0, e, "", "",
                                                                                  k, note=n),
                                  what="ALL", names=None, command="shifted", edge=vc.EDGE)

    assert vc.judge(case, probes(iv.lo, iv.hi)) == []
    wider = vc.judge(case, probes(iv.lo - 1e-7, iv.hi + 1e-7))
    assert sorted(v.kind for v in wider) == ["end hi", "end lo"], [str(v) for v in wider]
    narrower = vc.judge(case, probes(iv.lo + 1e-6, iv.hi - 1e-6))
    assert sorted(v.kind for v in narrower) == ["outside hi", "outside lo"], [str(v) for v in narrower]


def test_si_reentry_is_the_configs_own_normalisation():
    """``si_reentered`` (a reported λ in N typed back into an SI config) is what ``parse_config`` makes of it."""
    for seed in (s for s in SEEDS if s % 5 == 4):
        case = vc.random_case(seed)
        lam = grasp2f.squeeze_interval(case.problem, case.spec.grasp_angle_deg, case.spec.load).hi
        if lam is None or not math.isfinite(lam):
            continue
        doc = vc.random_document(seed)
        doc["grasp"]["squeeze"] = case.spec.force_N(lam)
        assert grasp2f.parse_config(doc).grasp_squeeze == vc.si_reentered(case.spec, lam)


# ------------------------------------------------------------------------------------------- regressions
W1 = """
[object]
radius = 2.74
[hand]
palm_width = 6.06
object_height = 3.9
finger1 = [10.93, 7.26]
finger2 = [3.85, 4.42]
[limits]
friction = [1.47, 0.96]
crush = 4.66
torque = 1.34
[grasp]
angle_deg = 83.64
squeeze = 1.1
"""

W2 = """
[object]
radius = 0.33266414238229597
[limits]
friction = 0.16154497406104681
crush = 3.987522626211276
[load]
angle_deg = 162.86695565654472
[grasp]
angle_deg = 90.31601345829822
squeeze = 1.0
"""

W3 = """
[object]
radius = 0.11
[limits]
friction = [0.226, 0.575]
crush = [4.61, 2.18]
"""

# knuckles in, ψ = 166.86°: at λ' = 0.8103 feasible's ALL set is the one point 99.07184969066785°, where
# "clearance fingers 1–2" ends; "clearance finger 2 palm" starts 6.4e-12° later (found by a search over random
# knuckles-in hands with |ψ| ≥ 120°, as the ψ = −155.12° case was)
W4 = """
[object]
radius = 0.4183
[hand]
palm_width = 0.8392
object_height = 0.9756
tilt_deg = 166.86
knuckles = "in"
finger1 = [1.721, 0.9929]
finger2 = [1.368, 1.265]
[limits]
friction = 1.409
[feasible]
squeeze = [0.8103]
"""


def _config(name):
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "configs" / name


def _can(friction: str, torque: str) -> str:
    """configs/can_si.toml with its friction and torque limit replaced, and λ = 5 N for feasible."""
    text = open(_config("can_si.toml"), encoding="utf-8").read()
    text = text.replace("friction = 0.6 ", f"friction = {friction} ").replace("torque = 0.6 ", f"torque = {torque} ")
    return text.replace("squeeze = [2.0, 6.0, 12.0]", "squeeze = [5.0]")


# The SI case (λ ∈ [3.92, 5.00] N at θ = 90°, "ALL from 90.000°" at 5 N, evaluate at (90°, 5 N) failing
# on torque joint 1 by −2.2e-16) does not reproduce on the shipped configs/can_si.toml ([4.09, 8.64] N there).
# These variants reproduce its numbers: μ = 0.625 and τmax = the torque of joint 1 at (90°, 5 N), ± ulps.
CAN_TIGHT = _can("0.625", repr(0.345096675 + 4 * math.ulp(0.345096675)))  # squeeze hi = 5.000000000000003 N fails
CAN_BELOW = _can("0.625", repr(0.345096675 - math.ulp(0.345096675)))  # hi = 4.999999999999998 N; 5 N is outside


def _squeeze_at(case, theta, load, squeeze_max=math.inf):
    si = grasp2f.squeeze_interval(case.problem, theta, load, squeeze_max=squeeze_max)
    cmd = f"squeeze_interval θ={theta!r} squeeze_max={squeeze_max!r}"
    probes, out = vc.squeeze_probes(case, theta, load, si.lo, si.hi, squeeze_max, cmd)
    if case.spec.is_si and si.lo is not None:
        probes += [vc.Probe(theta, vc.si_reentered(case.spec, x, side), load.angle_deg, load.force, load.moment,
                            "hold", cmd + " (SI)", "λ' interval", "end re-entered in N",
                            note=f"{case.spec.force_N(x, side)!r} N")
                   for x, side in ((si.lo, 1), (si.hi, -1)) if math.isfinite(x)]
    return out + vc.judge(case, probes)


def reg_w1_squeeze_interval():
    case = vc.case_from_toml("W1", W1)
    return _squeeze_at(case, 83.64, Load(112.27484603933183, 1.0, 0.0))


def reg_w1_beyond_the_adaptive_band():
    """squeeze_interval at α from the adaptive band's end to 1e-7° beyond it (W1: one-point intervals that fail)."""
    case = vc.case_from_toml("W1", W1)
    band = grasp2f.adaptive_tolerance(case.problem, 83.64, case.spec.load)["alpha"].band
    end = band.intervals[0].hi
    out = []
    for k in range(11):
        out += _squeeze_at(case, 83.64, Load(end + k * 1e-8, 1.0, 0.0))
    return out + vc.adaptive_violations(case, 83.64, 5.0)


def reg_w2_squeeze():
    case = vc.case_from_toml("W2", W2)
    return _squeeze_at(case, case.spec.grasp_angle_deg, case.spec.load, 3.0)


def reg_w2_optimize():
    return vc.optimize_violations(vc.case_from_toml("W2", W2), "epsilon_l1", 3.0)


def reg_w3_optimize():
    return vc.optimize_violations(vc.case_from_toml("W3", W3), "epsilon_l1", 3.0)


def reg_w4_feasible():
    return vc.feasible_violations(vc.case_from_toml("W4", W4))


def reg_si_can_squeeze():
    case = vc.case_from_toml("can_si variant", CAN_TIGHT)
    return _squeeze_at(case, 90.0, case.spec.load) + vc.feasible_violations(case)


def reg_si_can_evaluate_5N():
    """At (90°, 5 N), what `evaluate --angle 90 --squeeze 5` checks: if the squeeze interval reported at 90° (in
    newtons, as printed) contains 5 N, or feasible's ALL set at 5 N contains 90°, evaluate holds there.

    (The converse — a set that leaves out a point evaluate accepts, by an ulp — is not what the rule asks.)"""
    out = []
    for label, text in (("can_si.toml", open(_config("can_si.toml"), encoding="utf-8").read()),
                        ("can_si variant (τmax − 1 ulp)", CAN_BELOW), ("can_si variant (τmax + 4 ulp)", CAN_TIGHT)):
        case = vc.case_from_toml(label, text)
        spec = case.spec
        lam = 5.0 / spec.force_scale  # what `evaluate --squeeze 5` and `feasible -s 5` normalise to
        si = grasp2f.squeeze_interval(spec.problem, 90.0, spec.load)
        in_squeeze = si.lo is not None and spec.force_N(si.lo, 1) <= 5.0 <= spec.force_N(si.hi, -1)
        in_feasible = grasp2f.feasible_angles(spec, lam).feasible.contains(90.0)
        ev = grasp2f.evaluate(spec, 90.0, lam)
        if (in_squeeze or in_feasible) and not ev.holds:
            out.append(vc.structural(case, "evaluate θ=90 λ=5 N", "verdicts", "reported as holding, evaluate fails",
                                     f"θ=90° λ=5 N (λ'={lam!r})",
                                     f"evaluate {'holds' if ev.holds else 'fails'}; squeeze interval "
                                     f"[{spec.force_N(si.lo)!r}, {spec.force_N(si.hi)!r}] N "
                                     f"{'contains' if in_squeeze else 'excludes'} 5 N; feasible at 5 N "
                                     f"{'contains' if in_feasible else 'excludes'} 90°"))
        out += _squeeze_at(case, 90.0, spec.load) + vc.feasible_violations(case)
    return out


def reg_optimize_runner_ups():
    """configs/whalen1988.toml: `optimize` lists local 1 at θ = 36.870°, λ' = 0 (radius −0.439): it fails."""
    case = vc.case_from_toml("whalen1988.toml", open(_config("whalen1988.toml"), encoding="utf-8").read())
    return vc.optimize_violations(case, "disturbance_radius", 5.0)


REGRESSIONS = [
    pytest.param(reg_w1_squeeze_interval, id="W1-squeeze_interval-one-point-fails"),
    pytest.param(reg_w1_beyond_the_adaptive_band, id="W1-squeeze_interval-beyond-adaptive-band"),
    pytest.param(reg_w2_squeeze, id="W2-squeeze-above-squeeze_max"),
    pytest.param(reg_w2_optimize, id="W2-optimize-epsilon_l1"),
    pytest.param(reg_w3_optimize, id="W3-optimize-epsilon_l1-crush"),
    pytest.param(reg_w4_feasible, id="W4-feasible-one-point-outside-own-rows"),
    pytest.param(reg_si_can_squeeze, id="SI-can-squeeze-hi-fails"),
    pytest.param(reg_si_can_evaluate_5N, id="SI-can-evaluate-at-5N"),
    pytest.param(reg_optimize_runner_ups, id="optimize-failing-runner-up"),
]


@pytest.mark.parametrize("check", REGRESSIONS)
def test_regression(check):
    found = check()
    assert not found, vc.summarise(found)


# ------------------------------------------------------------------------------------------- the CLI
runner = CliRunner()


def _cli(args, text):
    r = runner.invoke(app, [*args, "-", "--json"] if args[0] != "evaluate" else [*args, "--json"], input=text)
    assert r.exit_code == 0, (args, r.exit_code, r.stderr)
    return json.loads(r.stdout)


def _evaluate(text, *, angle, squeeze, load_angle=None, force=None, moment=None):
    args = ["evaluate", "-", "--angle", repr(angle), "--squeeze", repr(squeeze)]
    # the hidden --force-ratio on purpose: it takes F* itself in SI configs too, so an end is judged at its own
    # float (--force in N would come back as F*·F_nom/F_nom, an ulp off the end being judged)
    for opt, v in (("--load-angle", load_angle), ("--force-ratio", force), ("--moment", moment)):
        if v is not None:
            args += [opt, repr(v)]
    return _cli(args, text)


def _judge_doc(doc, family=None):
    """(holds, failing margins) of an ``evaluate --json`` document: every constraint, or one family's."""
    rows = [c for c in doc["constraints"] if family is None or c["family"] == family]
    bad = [(c["name"], c["margin"]) for c in rows if not (c["margin"] is not None and c["margin"] >= 0)]
    if family is None:
        assert doc["holds"] == (not bad)
    return not bad, bad


def _ends(intervals, lo_d, hi_d):
    return [x for lo, hi in intervals for x in (lo, hi) if x is not None and lo_d < x < hi_d]


def _cli_case_feasible(text, label, most=10):
    """Every end of ALL and of each family's set (at most ``most`` points, ALL's first), fed to evaluate."""
    out = []
    doc = _cli(["feasible"], text)
    si = doc["units"] == "si"
    checks: dict[tuple, list] = {}
    for res in doc["results"]:
        lam = res["squeeze_N"] if si else res["squeeze"]
        for x in _ends(res["feasible_deg"], 0.0, 180.0):
            checks.setdefault((x, lam), []).append(None)
        for fam, ivs in res["constraints"].items():
            for x in _ends(ivs, 0.0, 180.0):
                checks.setdefault((x, lam), []).append(fam)
    for (x, lam), fams in sorted(checks.items(), key=lambda kv: None not in kv[1])[:most]:
        ev = _evaluate(text, angle=x, squeeze=lam)
        for fam in dict.fromkeys(fams):
            ok, bad = _judge_doc(ev, fam)
            if not ok:
                out.append(f"[{label}] feasible λ={lam!r}: {fam or 'ALL'} end θ={x!r}: evaluate fails {bad}")
    return out


def _cli_case_squeeze(text, label, angle, squeeze_max=None, load_angle=None):
    extra = (["--squeeze-max", repr(squeeze_max)] if squeeze_max is not None else []) + \
        (["--load-angle", repr(load_angle)] if load_angle is not None else [])
    doc = _cli(["squeeze", "--angle", repr(angle), *extra], text)
    out = []
    if doc["interval"] is None:
        return out
    ends = doc["interval_N"] if doc["units"] == "si" else doc["interval"]
    limit = doc["squeeze_max"]
    if limit is not None and doc["interval"][1] is not None and doc["interval"][1] > limit:
        out.append(f"[{label}] squeeze at θ={angle!r}: interval {doc['interval']} above squeeze_max {limit!r}")
    for x in ends:
        if x is None:
            continue
        ok, bad = _judge_doc(_evaluate(text, angle=angle, squeeze=x, load_angle=load_angle))
        if not ok:
            out.append(f"[{label}] squeeze at θ={angle!r}{' ' + ' '.join(extra) if extra else ''}: end λ={x!r} "
                       f"(interval {ends}): evaluate fails {bad}")
    return out


def _cli_case_tolerance(text, label):
    doc = _cli(["tolerance", "--vary", "all"], text)
    si = doc["units"] == "si"
    angle = doc["grasp"]["angle_deg"]
    lam = doc["grasp"]["squeeze_N"] if si else doc["grasp"]["squeeze"]
    out = []
    for var, key, lo_d, hi_d in (("alpha", "band_deg", 0.0, 360.0), ("force", "band", 0.0, math.inf),
                                 ("moment", "band_Nm" if si else "band", -math.inf, math.inf)):
        for x in _ends(doc[var][key], lo_d, hi_d)[:6]:
            kw = {"alpha": "load_angle", "force": "force", "moment": "moment"}[var]
            ok, bad = _judge_doc(_evaluate(text, angle=angle, squeeze=lam, **{kw: x}))
            if not ok:
                out.append(f"[{label}] tolerance {var} band {doc[var][key]}: end {x!r}: evaluate fails {bad}")
    return out


def _cli_case_optimize(text, label, index=None, squeeze_max=None):
    extra = (["--index", index] if index else []) + (["--squeeze-max", repr(squeeze_max)] if squeeze_max else [])
    doc = _cli(["optimize", *extra], text)
    si = doc["units"] == "si"
    out = []
    for k, o in enumerate([doc["best"]] + doc["others"] if doc["best"] else []):
        lam = o["squeeze_N"] if si else o["squeeze"]
        if o["squeeze"] > doc["squeeze_max"]:
            out.append(f"[{label}] optimize {' '.join(extra)}: optimum {k} λ'={o['squeeze']!r} above squeeze_max "
                       f"{doc['squeeze_max']!r}")
        ok, bad = _judge_doc(_evaluate(text, angle=o["angle_deg"], squeeze=lam))
        if not ok:
            out.append(f"[{label}] optimize {' '.join(extra)}: {'best' if k == 0 else f'runner-up {k}'} "
                       f"θ={o['angle_deg']!r} λ={lam!r} (value {o['value']!r}): evaluate fails {bad}")
    return out


def _text(name):
    return open(_config(name), encoding="utf-8").read()


CLI_CASES = [
    pytest.param(lambda: _cli_case_feasible(_text("whalen1988.toml"), "whalen1988"), id="feasible-whalen1988"),
    pytest.param(lambda: _cli_case_feasible(_text("can_si.toml"), "can_si"), id="feasible-can_si"),
    pytest.param(lambda: _cli_case_feasible(W4, "W4"), id="feasible-W4"),
    pytest.param(lambda: _cli_case_feasible(vc.random_case(7).toml, "seed 7"), id="feasible-seed7"),
    pytest.param(lambda: _cli_case_squeeze(W1, "W1", 83.64, load_angle=112.27484603933183), id="squeeze-W1"),
    pytest.param(lambda: _cli_case_squeeze(W2, "W2", 90.31601345829822, squeeze_max=3.0), id="squeeze-W2"),
    pytest.param(lambda: _cli_case_squeeze(CAN_TIGHT, "can_si variant", 90.0), id="squeeze-can_si-variant"),
    pytest.param(lambda: [e for t in (80.0, 100.0, 135.0, 160.0) for e in
                          _cli_case_squeeze(_text("whalen1988.toml"), "whalen1988", t)], id="squeeze-whalen1988"),
    pytest.param(lambda: _cli_case_tolerance(_text("whalen1988.toml"), "whalen1988"), id="tolerance-whalen1988"),
    pytest.param(lambda: _cli_case_tolerance(_text("can_si.toml"), "can_si"), id="tolerance-can_si"),
    pytest.param(lambda: _cli_case_tolerance(vc.random_case(3).toml, "seed 3"), id="tolerance-seed3"),
    pytest.param(lambda: _cli_case_optimize(_text("whalen1988.toml"), "whalen1988"), id="optimize-whalen1988"),
    pytest.param(lambda: _cli_case_optimize(W2, "W2", "epsilon_l1", 3.0), id="optimize-W2-epsilon_l1"),
    pytest.param(lambda: _cli_case_optimize(W3, "W3", "epsilon_l1", 3.0), id="optimize-W3-epsilon_l1"),
]


@pytest.mark.parametrize("check", CLI_CASES)
def test_cli_round_trip(check):
    found = check()
    assert not found, "\n".join(found)
