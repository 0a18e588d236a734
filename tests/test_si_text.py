"""SI all the way: in an SI config every table, line and record a command prints has newtons, N·m and metres
(issue 24 §1), ``[units] length = "mm"`` and ``mass = "g"`` read as m and kg, and values that look like the
wrong unit are said on stderr."""

from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
SI = str(ROOT / "configs" / "can_si.toml")
CFG = str(ROOT / "configs" / "whalen1988.toml")
runner = CliRunner()


def run(*args: str, **kw):
    return runner.invoke(app, list(args), **kw)


def test_optimize_names_the_squeeze_limit_in_newtons():
    out = run("optimize", SI).stdout
    doc = json.loads(run("optimize", SI, "--json").stdout)
    assert f"λ ≤ {doc['squeeze_max'] * 4.903325:.6g} N, λ' ≤ {doc['squeeze_max']:g}" in out.splitlines()[0]
    assert "λ' ≤ 5" in run("optimize", CFG).stdout.splitlines()[0] and " N" not in run("optimize", CFG).stdout


def test_squeeze_line_leads_with_newtons_and_the_moment_in_newton_metres():
    r = run("squeeze", SI)
    doc = json.loads(run("squeeze", SI, "--json").stdout)
    text = " ".join(r.stdout.split())
    assert r.exit_code == 0 and "M = 0 N·m: squeeze λ at least " in text and "M* =" not in text
    lo_n = re.search(r"at least (\S+) N \(λ' = (\S+);", text)
    assert lo_n and float(lo_n.group(1)) == pytest.approx(doc["interval_N"][0], rel=1e-5)
    assert float(lo_n.group(2)) == pytest.approx(doc["interval"][0], rel=1e-5)
    assert "M = 0 N·m" in run("squeeze", SI, "--angles", "100:120:10").stdout.splitlines()[0]


def test_adaptive_table_has_newtons():
    out = run("tolerance", SI, "--adaptive", env={"COLUMNS": "250"}).stdout
    adaptive = out[out.index("Adaptive squeeze"):]
    assert "λ re-chosen per load" in adaptive and "λ (N) needed at from" in adaptive
    force = next(ln for ln in adaptive.splitlines() if ln.strip().startswith("force"))
    assert " N)" in force and re.search(r"\d N$", force)  # F* with its newtons, and the squeeze needed in N
    assert " N" not in run("tolerance", CFG, "--adaptive", env={"COLUMNS": "250"}).stdout.split("Adaptive")[1]


def test_evaluate_gives_reach_and_clearance_margins_in_metres():
    out = run("evaluate", SI, env={"COLUMNS": "200"}).stdout
    rows = [ln for ln in out.splitlines() if ln.strip().startswith(("reach", "clearance"))]
    assert rows and all(re.search(r"\d m +yes$", ln) for ln in rows)
    assert not any(re.search(r"\d m +yes$", ln) for ln in run("evaluate", CFG).stdout.splitlines())


def test_report_verdict_gives_the_moment_in_newton_metres():
    from grasp2f.cli.report import _nominal_sentences
    from grasp2f.config import load_config

    spec = load_config(SI)
    tol, ev = (json.loads(run(c, SI, "--json").stdout) for c in ("tolerance", "evaluate"))
    text = " ".join(_nominal_sentences(spec, tol, ev))
    assert "A load moment M from −0.1" in text and " N·m (M* from " in text and "F = 4.90332 N" in text


def test_sweep_squeeze_records_interval_in_newtons():
    lines = run("sweep", SI, "--set", "grasp.angle_deg=100,120", "--set", "load.moment=0,0.01",
                "--command", "squeeze").stdout.splitlines()
    recs = [json.loads(x) for x in lines]
    assert len(recs) == 4 and all("interval_N" in r for r in recs)
    for r in recs:
        one = json.loads(run("squeeze", SI, "--angle", str(r["set"]["grasp.angle_deg"]), "--moment",
                             str(r["set"]["load.moment"]), "--json").stdout)
        assert r["interval"] == one["interval"] and r["interval_N"] == one["interval_N"]
    assert "interval_N" not in run("sweep", CFG, "--set", "grasp.angle_deg=100", "--command", "squeeze").stdout


def test_check_shows_both_forms_and_stays_a_valid_config():
    r = run("check", SI)
    assert r.exit_code == 0
    assert "# As written (SI: m, kg, N), defaults filled in:" in r.stdout and "#   radius = 0.033" in r.stdout
    doc = tomllib.loads(r.stdout)
    assert doc["units"]["system"] == "normalized" and doc["object"]["radius"] == 0.033
    j = json.loads(run("check", SI, "--json").stdout)
    assert j["config_given"]["load"]["mass"] == 0.5 and j["config"]["units"]["system"] == "normalized"
    assert "# As written" not in run("check", CFG).stdout


MM = """[units]
system = "si"
length = "mm"
mass = "g"

[object]
radius = 33

[hand]
palm_width = 70
object_height = 70
finger1 = [70, 60]
finger2 = [70, 60]

[limits]
friction = 0.6
crush = 25
torque = 600

[load]
mass = 500
moment = 1.5

[grasp]
angle_deg = 120
squeeze = 3
"""


def test_millimetres_and_grams_are_metres_and_kilograms():
    metres = (MM.replace('length = "mm"\nmass = "g"\n', "").replace("radius = 33", "radius = 0.033")
              .replace("palm_width = 70", "palm_width = 0.07").replace("object_height = 70", "object_height = 0.07")
              .replace("[70, 60]", "[0.07, 0.06]").replace("torque = 600", "torque = 0.6")
              .replace("mass = 500", "mass = 0.5").replace("moment = 1.5", "moment = 0.0015"))
    mm = json.loads(run("evaluate", "-", "--json", input=MM).stdout)
    m = json.loads(run("evaluate", "-", "--json", input=metres).stdout)
    assert mm == m and mm["load"]["moment_Nm"] == pytest.approx(0.0015)
    r = run("check", "-", input=MM)
    assert r.exit_code == 0 and r.stderr.count("warning") == 0 and "(SI: mm, g, N)" in r.stdout


@pytest.mark.parametrize("key", ["length", "mass"])
def test_units_other_than_system_need_si(key):
    r = run("check", "-", input=f'[units]\n{key} = "{"mm" if key == "length" else "g"}"\n[object]\nradius = 1\n'
                                 "[limits]\nfriction = 1\n")
    assert r.exit_code == 2 and r.stderr.startswith(f"error: <stdin>: units.{key}: only with units.system = 'si'")
    r = run("check", "-", input=MM.replace('length = "mm"', 'length = "cm"'))
    assert r.exit_code == 2 and "units.length" in r.stderr


def test_values_that_look_like_the_wrong_unit_are_warned_about():
    mm_as_m = MM.replace('length = "mm"\n', "").replace("mass = 500", "mass = 0.5").replace('mass = "g"\n', "")
    r = run("evaluate", "-", input=mm_as_m)
    assert r.exit_code == 0 and r.stdout
    assert r.stderr.splitlines()[0].startswith("warning: <stdin>: hand.finger1: 70 m is a very large gripper")
    heavy = run("evaluate", "-", input=MM.replace('mass = "g"\n', "").replace("mass = 500", "mass = 400"))
    assert heavy.exit_code == 0
    assert heavy.stderr.startswith("warning: <stdin>: load.mass: 400 kg is more than ten times what a steel "
                                   "cylinder of radius 33 mm")
    assert 'set [units] mass = "g"' in heavy.stderr
    assert run("evaluate", SI).stderr == ""


@given(digits=st.integers(1, 10**6), exp=st.integers(-6, 3),
       scale=st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False))
@settings(max_examples=400, deadline=None)
def test_a_value_given_in_newtons_comes_back_as_written(digits, exp, scale):
    from grasp2f.config import si_end

    v = digits * 10.0 ** exp  # a short decimal, as a user types it
    x = v / scale  # what the config computes with
    y = si_end(x, scale)
    assert y / scale == x  # it reads back as the same normalised value
    assert abs(y - x * scale) <= 2 * math.ulp(x * scale)  # and moves by an ulp at most
    assert len(repr(y)) <= len(repr(x * scale))
    if abs(v - x * scale) <= math.ulp(x * scale):  # the written value is a neighbour of x·scale: it is the echo
        assert len(repr(y)) <= len(repr(v))


def test_squeeze_given_in_newtons_is_echoed_as_written():
    doc = json.loads(run("evaluate", SI, "-s", "3", "--json").stdout)
    assert doc["grasp"]["squeeze_N"] == 3.0


@pytest.mark.parametrize("cfg", [SI, CFG], ids=["si", "normalised"])
def test_adaptive_needed_squeeze_ranges_never_cross_after_rounding(cfg):
    out = run("tolerance", cfg, "--adaptive", env={"COLUMNS": "250"}).stdout
    adaptive = out[out.index("Adaptive squeeze"):]
    ranges = re.findall(r"(-?[\d.e+-]+)(?: N)? … (-?[\d.e+-]+)(?: N)?", adaptive)
    assert all(float(lo) <= float(hi) for lo, hi in ranges), ranges
    doc = json.loads(run("tolerance", cfg, "--adaptive", "--json").stdout)
    narrow = [e for k, b in doc["adaptive"].items() if k != "squeeze_max" for e in b["end_squeeze"]
              if e["squeeze"] is not None and e["squeeze"][1] - e["squeeze"][0] < 1e-9]
    assert cfg != SI or narrow  # the SI case has ends where one squeeze (to 1e-14) holds: shown as one value


def test_withstand_heading_gives_the_box_in_the_units_it_was_typed_in():
    head = run("withstand", SI, "--load-angle", "170:190", "--force", "0.5:1.5", "--moment", "-0.01:0.02",
               env={"COLUMNS": "250"}).stdout.splitlines()[0]
    assert "F ∈ [0.5 N, 1.5 N] (F* ∈ [" in head and "M ∈ [-0.01 N·m, 0.02 N·m] (M* ∈ [" in head
    head = run("withstand", CFG, "--load-angle", "170:190", "--force", "0.5:1.5",
               env={"COLUMNS": "250"}).stdout.splitlines()[0]
    assert "F* ∈ [0.5, 1.5], M* ∈ [0, 0]" in head and " N" not in head


def test_an_exact_zero_end_is_shown_as_zero_in_newtons_too():
    out = run("squeeze", SI, "--angle", "150", env={"COLUMNS": "250"}).stdout
    assert "at least 0 N (λ' = 0" in out and "0.00001" not in out


def test_a_large_ellipse_is_warned_about_with_a_semi_axis_as_written(tmp_path):
    f = tmp_path / "big.toml"
    f.write_text('[units]\nsystem = "si"\n[object]\nshape = "ellipse"\nsemi_axes = [4.0, 3.0]\n'
                 "[limits]\nfriction = 1\n[load]\nmass = 1\n")
    r = run("check", str(f))
    assert r.exit_code == 0 and "object.semi_axes: 4 m is a very large gripper" in r.stderr


@pytest.mark.parametrize("index, key, unit", [("force_band", "value_N", "N"), ("moment_band", "value_Nm", "N·m")])
def test_a_band_optimum_of_an_si_config_is_in_si_units_too(index, key, unit):
    """``optimize --index force_band`` printed the width of F* alone in an SI config: the table and JSON give
    it in N (N·m for the moment band) as well, the newtons being F_nom times the ratio."""
    from grasp2f import load_config
    from grasp2f.cli import app

    cfg = str(Path(__file__).resolve().parents[1] / "configs" / "can_si.toml")
    spec = load_config(cfg)
    r = CliRunner().invoke(app, ["optimize", cfg, "--index", index, "--json"])
    assert r.exit_code == 0, r.output
    best = json.loads(r.stdout)["best"]
    want = spec.force_N(best["value"]) if key == "value_N" else spec.moment_Nm(best["value"])
    assert best[key] == pytest.approx(want, rel=1e-12) and best[key] > 0
    r = CliRunner().invoke(app, ["optimize", cfg, "--index", index], env={"COLUMNS": "200"})
    assert f"({best[key]:.6g} {unit})" in r.stdout
