"""Batch use: several configs, --jsonl, sweeps, the vectorised Python API."""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import grasp2f
from grasp2f.cli import app
from grasp2f.cli.sweep import parse_set, sweep

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
runner = CliRunner()


def test_several_configs_jsonl_tagged_and_bad_one_reported(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nradius = -1\n[limits]\nfriction = 1\n")
    r = runner.invoke(app, ["tolerance", CFG, str(bad), "-", "--jsonl"], input=Path(CFG).read_text())
    lines = r.stdout.strip().splitlines()
    assert r.exit_code == 2 and len(lines) == 2
    assert [json.loads(x)["source"] for x in lines] == [CFG, "<stdin>"]
    assert f"error: {bad}: object.radius" in r.stderr


def test_several_configs_json_is_a_list():
    r = runner.invoke(app, ["evaluate", CFG, CFG, "--json"])
    docs = json.loads(r.stdout)
    assert isinstance(docs, list) and len(docs) == 2 and docs[0]["schema"] == "grasp2f.evaluate/1"


@pytest.mark.parametrize("text, key, values", [
    ("grasp.squeeze=0:1:0.25", "grasp.squeeze", [0, 0.25, 0.5, 0.75, 1.0]),
    ("limits.friction=0.5,1", "limits.friction", [0.5, 1]),
    ("hand.knuckles=out,in", "hand.knuckles", ["out", "in"]),
])
def test_parse_set(text, key, values):
    k, v = parse_set(text)
    assert k == key and v == pytest.approx(values) if not isinstance(values[0], str) else v == values


@pytest.mark.parametrize("text, values", [
    ("object.semi_axes=[1.2,0.8],[1,1]", [[1.2, 0.8], [1, 1]]),
    ("object.semi_axes=[1.2, 0.8]", [[1.2, 0.8]]),
    ("hand.joint_limits_deg=[[-90,90],[0,170],[-90,90],[-170,0]]", [[[-90, 90], [0, 170], [-90, 90], [-170, 0]]]),
    ("hand.tip_radius=[0.1,0.2],0.3", [[0.1, 0.2], 0.3]),
    ("hand.tip_radius=[]", [[]]),
])
def test_parse_set_arrays(text, values):
    assert parse_set(text)[1] == values


@pytest.mark.parametrize("text, message", [
    ("object.semi_axes=[1.2,0.8", "a '[' without its ']'"),
    ("object.semi_axes=1.2,0.8]", "a ']' without its '['"),
    ("object.semi_axes=[1.2,,0.8]", "an empty value in the array"),
    ("object.semi_axes=[1.2,0.8]x", "is not an array"),
])
def test_parse_set_bad_arrays(text, message):
    with pytest.raises(grasp2f.ModelError) as err:
        parse_set(text)
    assert message in str(err.value)


def test_sweep_over_ellipse_semi_axes_equals_evaluate_of_each_config():
    ell = str(ROOT / "configs" / "ellipse.toml")
    r = runner.invoke(app, ["sweep", ell, "--set", "object.semi_axes=[1.2,0.8],[0.9,0.9]", "--jsonl"])
    assert r.exit_code == 0, r.stderr
    recs = [json.loads(x) for x in r.stdout.splitlines()]
    assert [x["set"]["object.semi_axes"] for x in recs] == [[1.2, 0.8], [0.9, 0.9]]
    for rec in recs:
        spec = grasp2f.load_config(ell, {"object": {"semi_axes": rec["set"]["object.semi_axes"]}})
        ev = grasp2f.evaluate(spec, spec.grasp_angle_deg, spec.grasp_squeeze)
        assert rec["holds"] == bool(ev.holds)
        assert_allclose([rec["margins"][n] for n in ev.names], ev.margins, rtol=1e-12, atol=1e-12)
    assert recs[0]["margins"] != recs[1]["margins"]
    r = runner.invoke(app, ["sweep", ell, "--set", "object.semi_axes=[1.2,-1]"])
    assert r.exit_code == 2 and "object.semi_axes[1]: must be > 0 (got -1)" in r.stderr and "Traceback" not in r.stderr


def test_sweep_fast_path_equals_evaluate():
    sets = [parse_set("grasp.angle_deg=60:170:10"), parse_set("grasp.squeeze=0:2:0.5"),
            parse_set("limits.friction=0.6,1")]
    recs = list(sweep(CFG, sets, "evaluate"))
    assert len(recs) == 12 * 5 * 2
    for rec in recs[::7]:
        s = rec["set"]
        doc = grasp2f.load_config(CFG, {"limits": {"friction": s["limits.friction"]}})
        ev = grasp2f.evaluate(doc, s["grasp.angle_deg"], s["grasp.squeeze"])
        assert rec["holds"] == bool(ev.holds)
        assert_allclose([rec["margins"][n] for n in ev.names], ev.margins, rtol=1e-12, atol=1e-12)
    combos = {(r["set"]["limits.friction"], r["set"]["grasp.angle_deg"], r["set"]["grasp.squeeze"]) for r in recs}
    assert len(combos) == len(recs)


def test_sweep_squeeze_and_slow_commands():
    recs = list(sweep(CFG, [parse_set("grasp.angle_deg=80,90,135")], "squeeze"))
    assert_allclose(recs[1]["interval"], [0.5, 1.0], atol=1e-12)
    recs = list(sweep(CFG, [parse_set("limits.friction=0.8,1")], "tolerance"))
    assert_allclose(recs[1]["alpha_deg"], [[135.0, 225.0]], atol=1e-9)
    recs = list(sweep(CFG, [parse_set("limits.torque=1,2")], "feasible"))
    assert len(recs) == 2 and len(recs[0]["results"]) == 3


def test_sweep_streams_a_million_points():
    sets = [parse_set("grasp.angle_deg=1:179:0.178"), parse_set("grasp.squeeze=0:3:0.003")]
    t = time.process_time()
    gen = sweep(CFG, sets, "squeeze", chunk=4096)
    first = list(itertools.islice(gen, 10))
    assert len(first) == 10 and time.process_time() - t < 5.0  # nothing like 10⁶ records was built


def test_sweep_cli_jsonl_and_errors():
    r = runner.invoke(app, ["sweep", CFG, "--set", "grasp.squeeze=0:1:0.5", "--set", "load.angle_deg=170,190"])
    lines = [json.loads(x) for x in r.stdout.strip().splitlines()]
    assert r.exit_code == 0 and len(lines) == 6 and lines[0]["schema"] == "grasp2f.sweep/1"
    r = runner.invoke(app, ["sweep", CFG, "--set", "grasp.angle_deg=0:200:100"])
    assert r.exit_code == 2 and "--set grasp.angle_deg=0.0" in r.stderr and r.stdout == ""
    r = runner.invoke(app, ["sweep", CFG, "--set", "limits.frition=1"])
    assert r.exit_code == 2 and "did you mean 'friction'" in r.stderr
    assert runner.invoke(app, ["sweep", CFG, "--set", "nonsense"]).exit_code == 2


def test_vectorised_api_shapes():
    spec = grasp2f.load_config(CFG)
    th = np.linspace(30, 170, 8)[:, None, None]
    lam = np.linspace(0, 2, 5)[None, :, None]
    al = np.array([170.0, 180.0, 190.0])
    ev = grasp2f.evaluate(spec, th, lam, al)
    assert ev.holds.shape == (8, 5, 3) and ev.forces.shape == (8, 5, 3, 4) and ev.margins.shape == (8, 5, 3, 19)
    lo, hi = grasp2f.squeeze_range(spec, th[..., 0], al)
    assert lo.shape == (8, 3)
    # squeeze_range is where evaluate holds
    inside = (lam >= lo[:, None, :]) & (lam <= hi[:, None, :])
    with np.errstate(invalid="ignore"):
        far = ~((np.abs(lam - lo[:, None, :]) < 1e-9) | (np.abs(lam - hi[:, None, :]) < 1e-9))
    expect = np.where(np.isnan(lo)[:, None, :], False, inside)
    assert np.array_equal(expect[far], ev.holds[far]) and far.sum() > 100


OPEN = str(ROOT / "configs" / "per_contact_friction.toml")  # no crush limit: some λ'max unbounded


@pytest.mark.parametrize("cfg, command, sets", [
    (CFG, "evaluate", ["grasp.angle_deg=10:170:20", "grasp.squeeze=0:2:0.5"]),
    (CFG, "evaluate", ["limits.friction=0.5,1", "grasp.angle_deg=60:120:30"]),
    (OPEN, "squeeze", ["grasp.angle_deg=1:179:7", "load.angle_deg=0:360:45"]),  # empty, open and closed intervals
    (CFG, "squeeze", ["limits.friction=0.3,1", "grasp.angle_deg=1:179:11"]),
    (CFG, "tolerance", ["limits.friction=0.8,1"]),
])
def test_sweep_jsonl_is_byte_identical_to_json_dumps_of_each_record(cfg, command, sets):
    """The fast writer (templates, one encoder, batched lines) prints exactly what json.dumps prints per record."""
    from grasp2f.cli.sweep import sweep_jsonl

    parsed = [parse_set(t) for t in sets]
    head = {"schema": "grasp2f.sweep/1", "command": command}
    want = "".join(json.dumps({**head, **r}, ensure_ascii=False, allow_nan=False, separators=(",", ":")) + "\n"
                   for r in sweep(cfg, parsed, command, chunk=7))
    got = "".join(sweep_jsonl(cfg, parsed, command, head=head, chunk=7, lines_per_write=3))
    assert got == want
    if cfg == OPEN:
        assert '"interval":null' in got and ',null]' in got and '"interval":[' in got


def test_sweep_grid_values_are_the_decimals_written():
    """LO + k·STEP rounded to the places written: 0.2:1.5:0.1 gives 0.3 (the float `0.3` parses to), so jq matches."""
    _, vals = parse_set("limits.friction=0.2:1.5:0.1")
    assert vals == [float(f"{d / 10:.1f}") for d in range(2, 16)]
    assert 0.3 in vals and 0.30000000000000004 not in vals
    assert parse_set("grasp.angle_deg=1e-3:5e-3:1e-3")[1] == [0.001, 0.002, 0.003, 0.004, 0.005]
    r = runner.invoke(app, ["sweep", CFG, "--set", "limits.friction=0.2:1.5:0.1", "--command", "feasible"])
    assert r.exit_code == 0
    assert [json.loads(x)["set"]["limits.friction"] for x in r.stdout.splitlines()][1] == 0.3


def test_sweep_records_of_an_si_config_carry_the_newtons_the_commands_give():
    """A new user's SI sweep gave F*, M* and λ' only, next to `set` values in newtons: an SI config's
    tolerance and feasible records carry the commands' own SI twins (tolerance --json band_N / band_Nm,
    feasible's squeezes in N as configured); a normalised config's records have none."""
    si = str(ROOT / "configs" / "can_si.toml")
    rec = next(iter(sweep(si, [parse_set("limits.friction=0.5")], "tolerance")))
    spec = grasp2f.load_config(si)
    own = json.loads(runner.invoke(app, ["tolerance", si, "--json"], env={"NO_COLOR": "1"}).stdout)
    base = next(iter(sweep(si, [parse_set("limits.friction=" + repr(spec.problem.friction[0]))], "tolerance")))
    assert base["force_N"] == own["force"]["band_N"] and base["moment_Nm"] == own["moment"]["band_Nm"]
    assert rec["force_N"] != base["force_N"]  # the override changed the band, and its newtons with it
    feas = next(iter(sweep(si, [parse_set("limits.friction=0.5")], "feasible")))
    assert_allclose([x["squeeze_N"] for x in feas["results"]], [spec.force_N(x["squeeze"]) for x in feas["results"]])
    assert_allclose([x["squeeze_N"] for x in feas["results"]], [2.0, 6.0, 12.0], rtol=1e-12)  # as configured
    plain = next(iter(sweep(CFG, [parse_set("limits.friction=0.5")], "tolerance")))
    assert "force_N" not in plain and "moment_Nm" not in plain
