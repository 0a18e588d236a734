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
