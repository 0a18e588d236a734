"""Issue 20 leftovers in cli/ and issue 21 §4: one need_grasp, the quality plot with a candidate θ alone,
the help on stdin, ASCII numbers on the command line, SOURCE_DATE_EPOCH, and no private API of typer."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f import load_config
from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs" / "whalen1988.toml"
runner = CliRunner()


def run(*args, input=None, env=None):
    return runner.invoke(app, [str(a) for a in args], input=input, env=env)


@pytest.fixture
def angle_only(tmp_path):
    """The thesis config with [grasp] angle_deg and no squeeze."""
    text = CFG.read_text()
    cut = re.sub(r"(?m)^squeeze = 1\.0 .*\n", "", text, count=1)
    assert cut != text and "angle_deg = 135" in cut
    path = tmp_path / "angle_only.toml"
    path.write_text(cut)
    return path


# ------------------------------------------------------------------ 1. one need_grasp
def test_documents_has_no_copy_of_need_grasp():
    from grasp2f.cli import documents

    assert not hasattr(documents, "need_grasp")
    src = (ROOT / "src" / "grasp2f" / "cli").glob("*.py")
    assert not [p.name for p in src if "documents.need_grasp" in p.read_text() or "def need_grasp" in p.read_text()]


def test_report_names_each_missing_grasp_field(angle_only):
    pytest.importorskip("jinja2")
    pytest.importorskip("matplotlib")
    r = run("report", angle_only, "-o", "-")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == (f"error: {angle_only}: grasp.squeeze: required by `report`: add squeeze to [grasp] or pass "
                        "--squeeze\n")


def test_squeeze_asks_only_for_the_angle(angle_only, tmp_path):
    r = run("squeeze", angle_only, "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["angle_deg"] == 135.0
    bare = tmp_path / "bare.toml"
    bare.write_text(re.sub(r"(?ms)^\[grasp\].*?(?=^\[|\Z)", "", CFG.read_text()))
    r = run("squeeze", bare)
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == (f"error: {bare}: grasp.angle_deg: required by `squeeze`: add angle_deg to [grasp] or pass "
                        "--angle or --angles\n")


# ------------------------------------------------------------------ 2. the quality plot with θ alone
def test_quality_plot_marks_a_candidate_angle_alone_as_a_vertical_line(angle_only):
    pytest.importorskip("matplotlib")
    from grasp2f.cli import plots

    spec = load_config(angle_only)
    assert spec.grasp_angle_deg == 135.0 and spec.grasp_squeeze is None
    fig = plots.make_figure(spec, "quality")
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert "candidate θ = 135°" in lines and "candidate grasp" not in lines
    xs = lines["candidate θ = 135°"].get_xdata()
    assert list(xs) == [135.0, 135.0]
    whole = plots.make_figure(load_config(CFG), "quality").axes[0]
    mark = {ln.get_label(): ln for ln in whole.get_lines()}["candidate grasp"]
    assert list(mark.get_xdata()) == [135.0] and list(mark.get_ydata()) == [1.0]


# ------------------------------------------------------------------ 3. help: stdin first
def test_help_says_a_piped_config_wins():
    r = run("--help")
    assert r.exit_code == 0
    flat = " ".join(r.stdout.split())
    assert "With no CONFIG, every command reads the config piped on standard input, else ./grasp2f.toml." in flat


# ------------------------------------------------------------------ 4. ASCII numbers
@pytest.mark.parametrize("value", ["١٢٠", "１２０", "²", "1_20"])
def test_ranges_take_ascii_decimals_only(value):
    r = run("withstand", CFG, "--load-angle", f"{value}:200", "--json")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == (f"error: --load-angle '{value}:200': LO '{value}' is not a number (decimal digits 0-9, "
                        "e.g. 0.25)\n")
    r = run("squeeze", CFG, "--angles", f"10:{value}:1")
    assert r.exit_code == 2 and r.stderr == (f"error: --angles '10:{value}:1': HI '{value}' is not a number "
                                             "(decimal digits 0-9, e.g. 0.25)\n")


@pytest.mark.parametrize("args, option", [(["evaluate", CFG, "--angle"], "--angle"),
                                          (["feasible", CFG, "-s"], "--squeeze"),
                                          (["feasible", CFG, "--grid-points"], "--grid-points")])
@pytest.mark.parametrize("value", ["١٢٠", "１２０", "²"])
def test_number_options_take_ascii_decimals_only(args, option, value):
    r = run(*args, value, "--json")
    assert r.exit_code == 2 and r.stdout == ""
    word = "a whole number" if option == "--grid-points" else "a number"
    assert r.stderr == f"error: {option}: '{value}' is not {word}\n"


def test_plot_size_takes_ascii_decimals_only(tmp_path):
    r = run("plot", CFG, "grasp", "-o", tmp_path / "g.png", "--size", "١٠,5")
    assert r.exit_code == 2 and r.stderr == "error: --size: expected W,H in inches, e.g. 10,5 (got '١٠,5')\n"


def test_ascii_ranges_still_parse():
    r = run("withstand", CFG, "--load-angle", "+250:2.9e2", "--force", ".5:1.", "--json")
    assert r.exit_code in (0, 3), r.stderr
    doc = json.loads(r.stdout)
    assert doc["box"]["alpha_deg"] == [250.0, 290.0] and doc["box"]["force"] == [0.5, 1.0]


# ------------------------------------------------------------------ 5. SOURCE_DATE_EPOCH
@pytest.mark.parametrize("value", ["²", "١٧٠٠", "-5", "1.5", "9" * 30])
def test_a_malformed_source_date_epoch_is_refused_naming_the_variable(value, tmp_path):
    pytest.importorskip("jinja2")
    pytest.importorskip("matplotlib")
    out = tmp_path / "r.html"
    r = run("report", CFG, "-o", out, env={"SOURCE_DATE_EPOCH": value})
    assert r.exit_code == 2 and r.stdout == "" and not out.exists()
    assert r.stderr.startswith("error: SOURCE_DATE_EPOCH: ") and r.stderr.count("\n") == 1
    assert "Traceback" not in r.stderr


def test_source_date_epoch_sets_the_report_date():
    pytest.importorskip("jinja2")
    import os

    from grasp2f.cli.report import _report_date

    old = os.environ.get("SOURCE_DATE_EPOCH")
    os.environ["SOURCE_DATE_EPOCH"] = "86400"
    try:
        assert _report_date(None).strftime("%Y-%m-%d %H:%M:%S") == "1970-01-02 00:00:00"
    finally:
        if old is None:
            del os.environ["SOURCE_DATE_EPOCH"]
        else:
            os.environ["SOURCE_DATE_EPOCH"] = old


# ------------------------------------------------------------------ issue 21 §4: public API only
# typer's vendored click (typer._click) and its private methods; click itself is no dependency of typer 0.29
_PRIVATE = re.compile(r"\btyper\._|^\s*(from|import)\s+click\b|\._main_shell_completion\b|\._usage_display_name\b")


def test_no_private_api_of_typer_or_click_in_src():
    hits = [f"{p.relative_to(ROOT)}:{n}: {line.strip()}"
            for p in sorted((ROOT / "src").rglob("*.py"))
            for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if _PRIVATE.search(line.split("#", 1)[0])]
    assert hits == []


def test_the_private_api_check_catches_what_it_should():
    for line in ("from typer._click.exceptions import UsageError", "group._main_shell_completion(a, b, c)",
                 "import click", "param._usage_display_name = f"):
        assert _PRIVATE.search(line), line


def test_typer_range_is_pinned_to_what_is_supported():
    import tomllib

    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    typer_dep = next(d for d in deps if d.startswith("typer"))
    assert typer_dep == "typer>=0.29.5,<0.30"


def test_bare_command_prints_help_on_stderr_and_unknown_options_are_one_line():
    r = run()
    assert r.exit_code == 2 and r.stdout == "" and "Usage:" in r.stderr
    r = run("evaluate", CFG, "--zzzz")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == "error: --zzzz: no such option for `grasp2f evaluate` (see `grasp2f evaluate --help`)\n"
    r = run("evalute")
    assert r.exit_code == 2 and r.stderr == "error: 'evalute': no such command (did you mean 'evaluate'?)\n"
    r = run("evaluate", CFG, "--angle")
    assert r.exit_code == 2 and r.stderr == "error: --angle: needs a value\n"
