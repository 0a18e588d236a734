"""The config the user gave (issue 20 §2).

A config piped on stdin wins over ./grasp2f.toml (and says so); a command asks
only for the values it uses; ``--set`` reads booleans and ASCII decimals only;
stdin is read once.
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
CFG = ROOT / "configs" / "whalen1988.toml"
PY = [sys.executable, "-m", "grasp2f"]
NOTE = "note: the config is read from stdin; ./grasp2f.toml was not read\n"
runner = CliRunner()


def run(*args, input=None):
    return runner.invoke(app, [str(a) for a in args], input=input)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A folder with the thesis config as ./grasp2f.toml, and my.toml (r = 0.4, μ = 0.5) beside it."""
    (tmp_path / "grasp2f.toml").write_text(CFG.read_text())
    mine = CFG.read_text().replace("radius = 0.5", "radius = 0.4").replace("friction = 1.0", "friction = 0.5")
    assert mine.count("0.4") == 1 and "friction = 0.5" in mine
    (tmp_path / "my.toml").write_text(mine)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _radius(stdout: str) -> float:
    return json.loads(stdout)["config"]["object"]["radius"]


# ---------------------------------------------------------------- stdin wins
def test_a_config_piped_on_stdin_wins_over_the_file_here_and_says_so(folder):
    mine = (folder / "my.toml").read_text()
    r = run("tolerance", "--vary", "alpha", "--json", input=mine)
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["source"] == "<stdin>"
    assert r.stderr == NOTE
    # the bands are my.toml's, not ./grasp2f.toml's
    assert doc == json.loads(run("tolerance", "my.toml", "--vary", "alpha", "--json").stdout) | {"source": "<stdin>"}
    assert doc["alpha"]["band_deg"] != json.loads(run("tolerance", "grasp2f.toml", "--vary", "alpha",
                                                      "--json").stdout)["alpha"]["band_deg"]
    r = run("check", "--json", input=mine)
    assert r.exit_code == 0 and _radius(r.stdout) == 0.4 and r.stderr.startswith(NOTE)


def test_an_empty_stdin_falls_back_to_the_file_here(folder):
    for given in (None, ""):
        r = run("check", "--json", input=given)
        assert r.exit_code == 0, r.stderr
        assert json.loads(r.stdout)["source"] == "grasp2f.toml" and _radius(r.stdout) == 0.5
        assert r.stderr == "ok: grasp2f.toml is valid\n"


def test_without_the_file_here_a_piped_config_needs_no_note_and_an_empty_stdin_is_no_config(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("squeeze", "--json", input=CFG.read_text())
    assert r.exit_code == 0 and json.loads(r.stdout)["source"] == "<stdin>" and r.stderr == ""
    r = run("squeeze", "--json", input="")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr == "error: no CONFIG given and no ./grasp2f.toml here (create one with grasp2f init)\n"


@pytest.mark.parametrize("how", ["pipe", "file", "devnull", "empty-pipe", "closed", "terminal"])
def test_stdin_of_a_real_process(folder, how):
    """What counts as the user's config on a real stdin: a non-empty pipe or file; never a terminal, never
    an empty or closed stdin (CI), which keep today's ./grasp2f.toml."""
    mine = (folder / "my.toml").read_bytes()
    argv, kw = [*PY, "check", "--json"], {}
    if how == "pipe":
        kw["input"] = mine
    elif how == "file":
        kw["stdin"] = open(folder / "my.toml", "rb")
    elif how == "devnull":
        kw["stdin"] = subprocess.DEVNULL
    elif how == "empty-pipe":
        kw["input"] = b""
    elif how == "closed":
        argv = ["sh", "-c", 'exec "$@" <&-', "sh", *argv]
    else:
        import pty

        leader, follower = pty.openpty()  # a terminal nobody types on: it must not be waited for
        kw["stdin"] = follower
    try:
        p = subprocess.run(argv, capture_output=True, cwd=folder, timeout=60, **kw)
    finally:
        if how == "file":
            kw["stdin"].close()
        elif how == "terminal":
            os.close(leader)
            os.close(follower)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    if how in ("pipe", "file"):
        assert doc["source"] == "<stdin>" and _radius(p.stdout) == 0.4
        assert p.stderr.decode() == NOTE + "ok: <stdin> is valid\n"
    else:
        assert doc["source"] == "grasp2f.toml" and _radius(p.stdout) == 0.5
        assert p.stderr.decode() == "ok: grasp2f.toml is valid\n"


def test_a_slow_pipe_is_waited_for_with_a_note(folder):
    p = subprocess.run(["sh", "-c", '(sleep 2; cat my.toml) | "$@"', "sh", *PY, "check", "--json"],
                       capture_output=True, cwd=folder, timeout=60)
    assert p.returncode == 0, p.stderr
    assert _radius(p.stdout) == 0.4
    err = p.stderr.decode().splitlines()
    assert err[0].startswith("note: waiting for the config on stdin (a pipe); ./grasp2f.toml is read only when")
    assert err[1:] == [NOTE.strip(), "ok: <stdin> is valid"]


def test_a_trajectory_on_stdin_is_not_taken_for_the_config(tmp_path, monkeypatch):
    (tmp_path / "grasp2f.toml").write_text((ROOT / "configs" / "can_si.toml").read_text())
    monkeypatch.chdir(tmp_path)
    move = (ROOT / "configs" / "pick_place.csv").read_text()
    r = run("motion", "-", "--json", input=move)
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["source"] == "grasp2f.toml" and r.stderr == ""


def test_stdin_can_be_read_only_once():
    for args in (["evaluate", "-", "-"], ["feasible", "-", str(CFG), "-", "--json"]):
        r = run(*args, input=CFG.read_text())
        assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
        n = args.count("-")
        assert r.stderr == f"error: CONFIG: - given {n} times (standard input can be read only once)\n"
    assert run("evaluate", "-", str(CFG), "--json", input=CFG.read_text()).exit_code == 0


# ------------------------------------------------- a command asks only for what it uses
def _without(text: str, section: str) -> str:
    """``text`` without the ``[section]`` table (up to the next one)."""
    head, rest = text.split(f"[{section}]", 1)
    return head + rest[rest.index("\n["):] if "\n[" in rest else head


@pytest.fixture
def no_grasp(tmp_path):
    f = tmp_path / "no-grasp.toml"
    f.write_text(_without(CFG.read_text(), "grasp"))
    assert "[grasp]" not in f.read_text() and "[feasible]" in f.read_text()
    return f


def test_squeeze_with_angle_needs_no_grasp_section(no_grasp):
    r = run("squeeze", no_grasp, "--angle", "120", "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["angle_deg"] == 120.0 and r.stderr == ""
    assert doc["interval"] == json.loads(run("squeeze", CFG, "--angle", "120", "--json").stdout)["interval"]


def test_a_grasp_section_may_give_the_angle_alone(tmp_path):
    half = tmp_path / "half.toml"
    half.write_text(CFG.read_text().replace("squeeze = 1.0                # λ'", ""))
    r = run("check", half, "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["config"]["grasp"] == {"angle_deg": 135.0}
    r = run("squeeze", half, "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["angle_deg"] == 135.0
    r = run("evaluate", half, "--json")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr == (f"error: {half}: grasp.squeeze: required by `evaluate`: add squeeze to [grasp] or pass "
                        "--squeeze\n")
    r = run("evaluate", half, "--squeeze", "1", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout) == json.loads(run("evaluate", CFG, "--json").stdout) | {
        "source": str(half)}


@pytest.mark.parametrize("command", ["tolerance", "evaluate", "envelope", "withstand"])
def test_a_missing_grasp_value_names_its_field_and_option(no_grasp, command):
    r = run(command, no_grasp, "--json")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr.splitlines() == [
        f"error: {no_grasp}: grasp.angle_deg: required by `{command}`: add angle_deg to [grasp] or pass --angle",
        f"error: {no_grasp}: grasp.squeeze: required by `{command}`: add squeeze to [grasp] or pass --squeeze"]
    r = run(command, no_grasp, "--angle", "120", "--json")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stderr.splitlines() == [
        f"error: {no_grasp}: grasp.squeeze: required by `{command}`: add squeeze to [grasp] or pass --squeeze"]
    r = run(command, no_grasp, "--angle", "135", "--squeeze", "1", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout) == json.loads(run(command, CFG, "--json").stdout) | {"source": str(no_grasp)}


def test_sweep_asks_only_for_the_grasp_values_its_command_uses(no_grasp):
    r = run("sweep", no_grasp, "--set", "grasp.angle_deg=120", "--command", "squeeze")
    assert r.exit_code == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["set"] == {"grasp.angle_deg": 120.0}
    assert rec["interval"] == json.loads(run("squeeze", CFG, "--angle", "120", "--json").stdout)["interval"]
    r = run("sweep", no_grasp, "--set", "grasp.angle_deg=120", "--command", "evaluate")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr == (f"error: {no_grasp}: grasp.squeeze: required by `sweep --command evaluate`: add squeeze to "
                        "[grasp] or pass --set grasp.squeeze=V1,V2,…\n")
    r = run("sweep", no_grasp, "--set", "load.angle_deg=170", "--command", "tolerance")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert [ln.split(": ")[2] for ln in r.stderr.splitlines()] == ["grasp.angle_deg", "grasp.squeeze"]
    r = run("sweep", no_grasp, "--set", "limits.friction=1", "--command", "feasible")
    assert r.exit_code == 0, r.stderr
    r = run("sweep", no_grasp, "--set", "grasp.angle_deg=135", "--set", "grasp.squeeze=1")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["holds"] is True


@pytest.fixture
def drawn(monkeypatch):
    """The (θ, λ', hand given) of every figure ``plot`` draws."""
    plots = pytest.importorskip("grasp2f.cli.plots", reason="the [plot] extra (matplotlib) is part of [test]")
    seen: list = []
    make = plots.make_figure

    def spy(spec, kind, *args, **kw):
        seen.append((kind, spec.grasp_angle_deg, spec.grasp_squeeze))
        return make(spec, kind, *args, **kw)

    monkeypatch.setattr(plots, "make_figure", spy)
    return seen


def test_plot_grasp_with_angle_and_squeeze_needs_nothing_from_the_grasp_section(no_grasp, tmp_path, drawn):
    png = tmp_path / "g.png"
    r = run("plot", no_grasp, "grasp", "--angle", "120", "-s", "0.75", "-o", png)
    assert r.exit_code == 0, r.stderr
    assert r.stderr == f"wrote {png}\n" and png.stat().st_size > 1000
    assert drawn == [("grasp", 120.0, 0.75)]
    r = run("plot", CFG, "alpha", "-s", "0.75", "-o", png)  # -s is the drawn grasp's squeeze, not ignored
    assert r.exit_code == 0 and drawn[-1] == ("alpha", 135.0, 0.75)
    r = run("plot", no_grasp, "grasp", "--angle", "120", "-s", "1", "-s", "2", "-o", png)
    assert r.exit_code == ExitCode.BAD_INPUT
    assert r.stderr == "error: --squeeze: `plot grasp` draws one grasp: give one squeeze (got 2: 1, 2)\n"
    r = run("plot", no_grasp, "envelope", "-o", png)
    assert r.exit_code == ExitCode.BAD_INPUT and r.stderr.splitlines() == [
        f"error: {no_grasp}: grasp.angle_deg: required by `plot envelope`: add angle_deg to [grasp] or pass --angle",
        f"error: {no_grasp}: grasp.squeeze: required by `plot envelope`: add squeeze to [grasp] or pass --squeeze"]
    assert len(drawn) == 2


def test_plots_of_curve_families_need_no_grasp_and_mark_only_a_whole_one(no_grasp, tmp_path, drawn):
    png = tmp_path / "q.png"
    half = tmp_path / "half.toml"
    half.write_text(CFG.read_text().replace("squeeze = 1.0                # λ'", ""))
    for cfg, kind in ((no_grasp, "friction"), (half, "quality"), (CFG, "quality")):
        r = run("plot", cfg, kind, "-s", "1", "-o", png)
        assert r.exit_code == 0, r.stderr
    assert drawn == [("friction", None, None), ("quality", None, None), ("quality", 135.0, 1.0)]


def test_the_torque_plot_without_a_hand_names_the_file_and_section(tmp_path):
    pytest.importorskip("grasp2f.cli.plots", reason="the [plot] extra (matplotlib) is part of [test]")
    bare = tmp_path / "bare.toml"
    bare.write_text(_without(CFG.read_text(), "hand").replace("torque = 1.0", ""))
    r = run("plot", bare, "torque", "-o", tmp_path / "t.png")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == "" and not (tmp_path / "t.png").exists()
    assert r.stderr == (f"error: {bare}: hand: required by `plot torque`: joint torques need a [hand] section "
                        "(palm_width, object_height, finger1, finger2)\n")


# ------------------------------------------------------- --set: booleans and ASCII decimals
def _records(r) -> list[dict]:
    assert r.exit_code == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines()]


def test_booleans_sweep_like_numbers(tmp_path):
    recs = _records(run("sweep", CFG, "--set", "hand.clearance=true,false", "--set", "grasp.angle_deg=170",
                        "--command", "squeeze"))
    assert [rec["set"] for rec in recs] == [{"hand.clearance": True, "grasp.angle_deg": 170.0},
                                            {"hand.clearance": False, "grasp.angle_deg": 170.0}]
    thesis = tmp_path / "thesis.toml"  # clearance = false: the thesis's model, literally
    thesis.write_text(CFG.read_text().replace('knuckles = "out"', 'knuckles = "out"\nclearance = false'))
    literally = json.loads(run("squeeze", thesis, "--angle", "170", "--json").stdout)["interval"]
    assert recs[0]["interval"] is None and recs[1]["interval"] == literally and literally[1] > 0
    one = _records(run("sweep", CFG, "--set", "hand.clearance=false", "--set", "grasp.angle_deg=170",
                       "--command", "squeeze"))
    assert one == recs[1:]
    assert _records(run("sweep", CFG, "--set", "hand.clearance=FALSE,True", "--set", "grasp.angle_deg=170",
                        "--command", "squeeze")) == recs[::-1]


@pytest.mark.parametrize("value, message", [
    ("yes", "must be true or false (got 'yes')"),
    ("1", "must be true or false (got 1)"),
    ("'false'", "must be true or false (got 'false')"),  # quoted: a string, as in TOML
])
def test_a_boolean_key_refuses_anything_but_true_and_false(value, message):
    r = run("sweep", CFG, "--set", f"hand.clearance={value}")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    got = {"yes": "'yes'", "1": "1", "'false'": "'false'"}[value]
    assert r.stderr == f"error: --set hand.clearance={got} ({CFG}): hand.clearance: {message}\n"


def test_a_boolean_in_a_file_is_refused_in_the_same_words(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(CFG.read_text().replace('knuckles = "out"', 'knuckles = "out"\nclearance = "yes"'))
    r = run("check", f)
    assert r.exit_code == ExitCode.BAD_INPUT
    assert r.stderr == f"error: {f}: hand.clearance: must be true or false (got 'yes')\n"


@pytest.mark.parametrize("value", ["²", "¹", "①", "١", "१००", "１", "1_000", "0x10", "1e", "--1", "true"])
def test_a_number_is_written_in_ascii_decimals(value):
    r = run("sweep", CFG, "--set", f"grasp.squeeze={value}")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    got = "true" if value == "true" else f"'{value}'"
    assert r.stderr == f"error: --set grasp.squeeze={got} ({CFG}): grasp.squeeze: must be a number (got {got})\n"


@pytest.mark.parametrize("value, want", [("1", 1), ("+2", 2), ("1.", 1.0), (".5", 0.5), ("2.50", 2.5), ("1e0", 1.0),
                                         ("25E-1", 2.5), (" 1.5 ", 1.5), ("0", 0)])
def test_ascii_decimals_are_numbers(value, want):
    rec, = _records(run("sweep", CFG, "--set", f"limits.friction={value}", "--command", "feasible"))
    assert rec["set"] == {"limits.friction": want} and type(rec["set"]["limits.friction"]) is type(want)


@pytest.mark.parametrize("value", ["nan", "inf", "-Infinity"])
def test_non_finite_values_are_refused_by_validation(value):
    r = run("sweep", CFG, "--set", f"load.moment={value}")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    got = value.lower().replace("infinity", "inf")
    assert r.stderr.endswith(f": load.moment: must be a finite number (got {got})\n")


@pytest.mark.parametrize("spec, part", [("١:١٢٠:١", "LO '١'"), ("100:1_20:10", "HI '1_20'"),
                                        ("100:120:²", "STEP '²'")])
def test_a_range_is_written_in_ascii_decimals_too(spec, part):
    r = run("sweep", CFG, "--set", f"grasp.angle_deg={spec}")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr == (f"error: --set 'grasp.angle_deg={spec}': {part} is not a number "
                        "(decimal digits 0-9, e.g. 0.25)\n")


def test_true_is_not_taken_for_1_in_a_list():
    r = run("sweep", CFG, "--set", "limits.friction=1,true", "--command", "feasible")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == ""
    assert r.stderr.startswith(f"error: --set limits.friction=true ({CFG}): limits.friction: must be a number "
                               "(got true)")


@pytest.mark.parametrize("command", ["motion", "report"])
def test_motion_and_report_name_the_missing_grasp_value_too(tmp_path, command):
    can = tmp_path / "can.toml"
    can.write_text(_without((ROOT / "configs" / "can_si.toml").read_text(), "grasp"))
    move = str(ROOT / "configs" / "pick_place.csv")
    args = [can, move] if command == "motion" else [can, "-o", tmp_path / "r.html", "--trajectory", move]
    r = run(command, *args, "--angle", "120")
    assert r.exit_code == ExitCode.BAD_INPUT and r.stdout == "" and not (tmp_path / "r.html").exists()
    assert r.stderr == (f"error: {can}: grasp.squeeze: required by `{command}`: add squeeze to [grasp] or pass "
                        "--squeeze\n")
