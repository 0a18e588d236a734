"""The one runner every command goes through (grasp2f.cli.runner.run): semantics a review of issue 13 asked for.

Exit codes do not depend on the order of the configs; a closed pipe never hides
a problem already reported; notes come after the output they are about; every
range error names its option; the help shows plain metavars.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import ExitCode, app

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
KNUCKLES_IN = str(ROOT / "configs" / "whalen1988-knuckles-in.toml")  # never clear: withstand fails
runner = CliRunner()


def run(*args, input=None):
    return runner.invoke(app, list(args), input=input)


@pytest.fixture
def bad(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[object]\nradius = -1\n")
    return str(f)


@pytest.mark.parametrize("order", ["bad-first", "bad-last"])
def test_the_exit_code_does_not_depend_on_the_order_of_the_configs(bad, order):
    cfgs = [bad, KNUCKLES_IN] if order == "bad-first" else [KNUCKLES_IN, bad]
    r = run("withstand", *cfgs, "--check", "--json")
    assert r.exit_code == ExitCode.BAD_INPUT  # any bad config: 2, even when another one fails its check (3)
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("error: ")]
    assert errors and all(ln.startswith(f"error: {bad}: ") for ln in errors)
    r = run("withstand", CFG, KNUCKLES_IN, "--check", "--json")
    assert r.exit_code == ExitCode.CHECK_FAILED


def _into_a_closed_pipe(*runs):
    """Run ``python -m grasp2f ARGS`` for each ARGS of ``runs`` at once, stdout a pipe whose reader left before
    the first byte; (exit code, stderr) of each.

    Every write is EPIPE whatever the size of the output (a reader such as ``head -1`` that leaves
    early needs more than a pipe buffer of output to be seen; this needs none)."""
    r, w = os.pipe()
    os.close(r)
    try:
        procs = [subprocess.Popen([sys.executable, "-m", "grasp2f", *args], stdout=w, stderr=subprocess.PIPE, text=True)
                 for args in runs]
    finally:
        os.close(w)
    done = []
    for p in procs:
        try:
            done.append((p.communicate(timeout=60)[1], p.returncode))
        finally:
            p.kill()
    return [(code, err) for err, code in done]


def test_a_closed_pipe_does_not_hide_an_error_already_reported(bad):
    small = ["--angles", "60:170:10"]
    (code, err), fine = _into_a_closed_pipe(["squeeze", bad, CFG, *small], ["squeeze", CFG, *small])
    assert code == ExitCode.BAD_INPUT, (code, err)
    assert err.startswith(f"error: {bad}: ") and "Traceback" not in err
    assert all(ln.startswith("error: ") for ln in err.splitlines()), err
    # and without an error the reader leaving is no failure: exit 0, nothing on stderr
    assert fine == (0, "")


def test_notes_come_after_the_output():
    """One merged stream, as a terminal shows it: the data first, then the note about it."""
    for args, note in ((["withstand", CFG], "note: no --load-angle"), (["check", CFG, CFG, "--json"], "ok: ")):
        out = subprocess.run([sys.executable, "-m", "grasp2f", *args], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, timeout=60)
        lines = out.stdout.rstrip("\n").split("\n")
        first = next(i for i, ln in enumerate(lines) if ln.startswith(note))
        assert first > 0 and all(ln.startswith(note) for ln in lines[first:]), lines
    r = run("withstand", CFG, CFG)
    assert r.stderr.count("note: ") == 1  # once, not once per config


@pytest.mark.parametrize(("given", "same_as", "shown"), [
    ("400:410", "40:50", "[40°, 50°]"),
    ("-10:10", "350:10", "[350°, 10°] (through 0°)"),
    ("350:370", "350:10", "[350°, 10°] (through 0°)"),
])
def test_an_arc_is_the_same_however_it_is_written(given, same_as, shown):
    a = json.loads(run("withstand", CFG, "--load-angle", given, "--json").stdout)
    b = json.loads(run("withstand", CFG, "--load-angle", same_as, "--json").stdout)
    assert a["holds"] == b["holds"] and a["worst"]["margin"] == pytest.approx(b["worst"]["margin"], abs=1e-12)
    assert f"α ∈ {shown}" in run("withstand", CFG, "--load-angle", given).stdout


@pytest.mark.parametrize(("args", "line"), [
    (["withstand", CFG, "--load-angle", "0:720"],
     "error: --load-angle '0:720': an arc spans at most 360° (HI − LO = 720°)"),
    (["withstand", CFG, "--force", "-1:1"], "error: --force '-1:1': F* must be ≥ 0 (got LO -1)"),
    (["sweep", CFG, "--set", "grasp.squeeze=1,,2"],
     "error: --set 'grasp.squeeze=1,,2': an empty value in the list (write V1,V2,…)"),
    (["sweep", CFG, "--set", "grasp.squeeze=1", "--set", "grasp.squeeze=2"],
     "error: --set: grasp.squeeze given more than once (give all its values in one --set, e.g. KEY=V1,V2)"),
    (["sweep", CFG, "--set", "grasp.squeeze=1", "--command", "evaluat"],
     "error: --command: 'evaluat' is not one of evaluate, squeeze, tolerance, feasible (did you mean 'evaluate'?)"),
    (["motion", CFG], "error: TRAJECTORY: required argument missing (see `grasp2f motion --help`)"),
])
def test_command_line_mistakes_are_one_line_naming_the_option(args, line):
    r = run(*args)
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == "" and r.stderr == line + "\n"


def test_init_names_a_folder_once(tmp_path):
    r = run("init", str(tmp_path))
    assert r.exit_code == 2 and r.stderr == f"error: {tmp_path}: is a folder; give a file name, e.g. " \
                                            f"{tmp_path / 'grasp2f.toml'}\n"


def test_jsonl_is_accepted_wherever_json_lines_come_out():
    r = run("check", CFG, CFG, "--jsonl")
    docs = [json.loads(x) for x in r.stdout.splitlines()]
    assert r.exit_code == 0 and [d["schema"] for d in docs] == ["grasp2f.check/1"] * 2
    r = run("sweep", CFG, "--set", "grasp.squeeze=0,1", "--jsonl")
    assert r.exit_code == 0 and len(r.stdout.splitlines()) == 2


def test_a_document_that_cannot_be_written_is_one_internal_error(monkeypatch):
    import grasp2f.cli.render_json as rj

    def broken(doc):
        raise ValueError("Out of range float values are not JSON compliant")

    monkeypatch.setattr(rj, "dumps", broken)
    r = run("feasible", CFG, "--json")
    assert r.exit_code == ExitCode.INTERNAL and r.stdout == "" and "Traceback" not in r.stderr
    assert r.stderr.startswith("error: internal error: ValueError")


def test_help_shows_plain_metavars():
    for cmd in ("feasible", "tolerance", "evaluate", "squeeze", "envelope", "withstand", "optimize", "sweep", "plot",
                "check", "init", "schema", "report", "motion"):
        text = run(cmd, "--help").stdout
        for typer_metavar in ("<str>", "<int", "<float", "<path>", "<list"):
            assert typer_metavar not in text, (cmd, typer_metavar)


def test_trailing_blanks_go_even_between_colour_codes():
    from grasp2f.cli.render_table import _rstrip_styled

    assert _rstrip_styled("ab \x1b[0m \x1b[1m \x1b[0m") == "ab\x1b[0m\x1b[1m\x1b[0m"
    assert _rstrip_styled("x \t ") == "x" and _rstrip_styled("plain") == "plain"
    assert _rstrip_styled("\x1b[1mθ\x1b[0m") == "\x1b[1mθ\x1b[0m"


@pytest.mark.parametrize("args", [
    ["motion", str(ROOT / "configs" / "can_si.toml"), str(ROOT / "configs" / "pick_place.csv")],
    ["evaluate", str(ROOT / "configs" / "can_si.toml")],
    ["tolerance", str(ROOT / "configs" / "can_si.toml")],
    ["withstand", str(ROOT / "configs" / "can_si.toml"), "--load-angle", "170:190", "--force", "0.5:1.5"],
], ids=["motion", "evaluate", "tolerance", "withstand"])
def test_80_columns_wrap_but_never_cut_a_number(args):
    """A table too wide for 80 columns wraps at spaces; every number of the wide table is still there whole."""
    import re

    number = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")

    def numbers(columns):
        out = subprocess.run([sys.executable, "-m", "grasp2f", *args], capture_output=True, text=True, timeout=60,
                             env={**__import__("os").environ, "COLUMNS": columns})
        assert out.returncode == 0, out.stderr
        lines = out.stdout.splitlines()
        assert max(len(ln) for ln in lines) <= int(columns)
        return sorted(number.findall(out.stdout))

    assert numbers("80") == numbers("250")


def test_si_configs_get_newtons_in_withstand_and_envelope_too():
    si = str(ROOT / "configs" / "can_si.toml")
    scale = json.loads(run("check", si, "--json").stdout)["force_scale_N"]
    env = json.loads(run("envelope", si, "--step", "90", "--json").stdout)
    assert env["grasp"]["squeeze_N"] == pytest.approx(env["grasp"]["squeeze"] * scale, rel=1e-15)
    ws = json.loads(run("withstand", si, "--load-angle", "170:190", "--force", "0.5:1.5", "--json").stdout)
    assert ws["box"]["force_N"] == pytest.approx([0.5, 1.5], rel=1e-15)  # --force is in N in an SI config
    assert ws["box"]["force"] == pytest.approx([0.5 / scale, 1.5 / scale], rel=1e-15)
    for row in ws["constraints"]:
        assert row["force_N"] == pytest.approx(row["force"] * scale, rel=1e-15)
    table = run("withstand", si, "--load-angle", "170:190", "--force", "0.5:1.5").stdout
    assert f"{1.5 / scale:.6g} (1.5 N)" in table and "λ = " in table and "λ' = " not in table
    assert "(× F_nom; N)" in run("envelope", si, "--step", "90").stdout
    assert "(× F_nom)" in run("envelope", CFG, "--step", "90").stdout  # normalised: no newtons


def test_motion_takes_csv_like_every_data_command():
    import csv
    import io

    args = ["motion", str(ROOT / "configs" / "can_si.toml"), str(ROOT / "configs" / "pick_place.csv")]
    r = run(*args, "--csv")
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert r.exit_code == 0 and {row["table"] for row in rows} >= {"motion-load", "motion-margins"}
    doc = json.loads(run(*args, "--json").stdout)
    got = {row["constraint"]: float(row["min margin"]) for row in rows if row["table"] == "motion-margins"}
    want = {c["name"]: c["min_margin"] for c in doc["constraints"]}
    assert got == want  # full precision: the JSON's own numbers
    assert run(*args, "--csv", "--json").exit_code == 2


def test_si_evaluate_gives_force_and_torque_margins_in_newtons():
    """A force row's margin is a force (× F_nom), a torque row's a torque (× a F_nom): both also in SI."""
    si = str(ROOT / "configs" / "parallel_jaw_si.toml")
    doc = json.loads(run("evaluate", si, "--json").stdout)
    scale = json.loads(run("check", si, "--json").stdout)["force_scale_N"]
    a = 0.08  # parallel_jaw_si.toml palm width, m
    rows = {c["name"]: c for c in doc["constraints"]}
    for name, c in rows.items():
        if c["family"] in ("unisense", "friction", "crush"):
            assert c["margin_N"] == pytest.approx(c["margin"] * scale, rel=1e-12), name
        elif c["family"] == "torque":
            assert c["margin_Nm"] == pytest.approx(c["margin"] * a * scale, rel=1e-12), name
        else:
            assert "margin_N" not in c and "margin_Nm" not in c
    crush = rows["crush contact 1"]
    assert f"({crush['margin_N']:.6g} N)" in run("evaluate", si).stdout
    assert "margin_N" not in json.dumps(json.loads(run("evaluate", CFG, "--json").stdout))  # normalised config
