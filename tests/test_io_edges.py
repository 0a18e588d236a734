"""Issue 20 §3–§4: the browser tests without a browser, crashes on extreme trajectories, raw control bytes.

One test (or one parametrised family) per item; expected values from the definitions: ``printable``'s
escapes, the ``error: FILE: FIELD: MESSAGE`` format, strict JSON, matplotlib's own axis limits.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grasp2f import load_config
from grasp2f.cli import app
from grasp2f.errors import printable
from grasp2f.motion import MotionBlock, motion
from grasp2f.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
CAN = ROOT / "configs" / "can_si.toml"
NO_HAND = ROOT / "configs" / "per_contact_friction.toml"
runner = CliRunner()

# every character the terminal and the report must never write raw, with the escape each one shows as
RAW = {"\x1b": "\\x1b", "\x07": "\\x07", "\x00": "\\x00", "\x7f": "\\x7f", "\x85": "\\x85", "\x9b": "\\x9b",
       "\u202a": "\\u202a", "\u202b": "\\u202b", "\u202c": "\\u202c", "\u202d": "\\u202d", "\u202e": "\\u202e",
       "\u2066": "\\u2066", "\u2067": "\\u2067", "\u2068": "\\u2068", "\u2069": "\\u2069",
       "\u200b": "\\u200b", "\u200c": "\\u200c", "\u200d": "\\u200d", "\u200e": "\\u200e", "\u200f": "\\u200f",
       "\u2060": "\\u2060", "\ufeff": "\\ufeff", "\u2028": "\\u2028", "\u2029": "\\u2029", "\ufffe": "\\ufffe",
       "\U000e0041": "\\U000e0041"}
RAW_RE = re.compile("[" + "".join(RAW) + "]")


def run(*args, input=None):
    return runner.invoke(app, [str(a) for a in args], input=input)


# ---------------------------------------------------------------------------------------------------------------
# §3: without a browser the browser tests are skipped with one reason; GRASP2F_REQUIRE_BROWSER=1 makes it a failure

def _browser_tests(require: bool) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "GRASP2F_REQUIRE_BROWSER"}
    env["PATH"] = str(ROOT / "tests" / "no-such-dir")   # no chromium (nor anything else) on PATH
    if require:
        env["GRASP2F_REQUIRE_BROWSER"] = "1"
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-rsE",
                           "tests/test_report_browser.py"], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=300)


def test_browser_tests_are_skipped_with_a_reason_without_chromium():
    r = _browser_tests(require=False)
    assert r.returncode == 0, r.stdout + r.stderr
    out = r.stdout
    assert re.search(r"\b3 skipped\b", out) and "passed" not in out and "error" not in out, out
    reasons = [ln for ln in out.splitlines() if ln.startswith("SKIPPED")]
    assert reasons and all("no chromium on PATH: apt-get install -y chromium" in ln for ln in reasons), out


def test_a_missing_browser_fails_when_ci_requires_it():
    r = _browser_tests(require=True)
    assert r.returncode == 1, r.stdout + r.stderr
    assert re.search(r"\b3 errors?\b", r.stdout) and "skipped" not in r.stdout, r.stdout
    assert "GRASP2F_REQUIRE_BROWSER is set and there is no chromium on PATH" in r.stdout


def test_ci_sets_the_variable_before_it_runs_the_tests():
    lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    at = lines.index("export GRASP2F_REQUIRE_BROWSER=1")
    assert at < next(k for k, ln in enumerate(lines) if "python -m pytest" in ln)


# ---------------------------------------------------------------------------------------------------------------
# §4a: no infinity reaches the JSON (strict JSON, the contract's null), also per sample

def test_dumps_writes_an_infinity_as_null_and_refuses_nan():
    from grasp2f.cli.render_json import dumps

    assert json.loads(dumps({"a": [1.5, math.inf], "b": {"c": -math.inf}, "d": (2.0,)})) == \
        {"a": [1.5, None], "b": {"c": None}, "d": [2.0]}
    with pytest.raises(ValueError, match="not JSON compliant"):
        dumps({"a": math.nan})


def test_motion_json_of_a_load_beyond_the_largest_float_in_newtons_is_strict_json():
    # fx − m ax = 1.7e308 + 0.85e308 N overflows although F* = fx/(m g) − ax/g does not.  The core refuses
    # such a sample at its line (motion._check_finite): exit 2, one `error: FILE:LINE: COLUMN:` line, no output.
    r = run("motion", CAN, "-", "--json", input="t,ax,fx\n0,-1.7e308,1.7e308\n")
    assert r.exit_code == 2, (r.exit_code, r.stderr)
    assert r.stdout == "" and re.fullmatch(r"error: <stdin>:2: (ax|fx): .*overflow.*\n", r.stderr), r.stderr


def test_motion_jsonl_squeeze_beyond_the_largest_float_in_newtons_is_null():
    from grasp2f.cli.render_json import motion_jsonl

    spec = load_config(CAN)
    n = 3
    block = MotionBlock(t=np.arange(n, dtype=float), alpha_deg=np.full(n, 180.0), force=np.ones(n),
                        moment=np.zeros(n), names=("friction contact 1",), margins=np.ones((n, 1)),
                        holds=np.ones(n, bool), squeeze_lo=np.array([1e308, 0.5, 0.5]),
                        squeeze_hi=np.array([1.5e308, 1e308, 2.0]), accel_lo=np.zeros(n), accel_hi=np.ones(n),
                        static_holds=np.ones(n, bool), accel_limit=None, static_failure=None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        text = motion_jsonl(spec, block)
    rows = [json.loads(ln, parse_constant=lambda c: pytest.fail(f"{c} in the JSON")) for ln in text.splitlines()]
    k = spec.force_scale
    assert [r["squeeze"] for r in rows] == [None, [0.5 * k, None], [0.5 * k, 2.0 * k]]


# ---------------------------------------------------------------------------------------------------------------
# §4b: the motion figure draws any finite time axis (and loads near the largest float) without a warning

TIMES = {
    "1e308…1.7e308": [1e308, 1.7e308],
    "±1.7e308 (span overflows)": [-1.7e308, 1.7e308],
    "the largest float": [1.7976931348623157e308],
    "negative": [-1.7e308, -1e308],
    "one ulp at 1e308": [1e308, float(np.nextafter(1e308, np.inf))],
    "subnormal span": [0.0, 5e-324],
    "ordinary": [0.0, 0.5, 1.0],
}


@pytest.mark.filterwarnings("error::RuntimeWarning")  # no overflow on the way either (issue 20 §4)
@pytest.mark.parametrize("name", list(TIMES))
def test_motion_figure_draws_any_finite_time_axis(name):
    pytest.importorskip("matplotlib")
    from grasp2f.cli.plots_motion import make_motion_figure

    spec = load_config(CAN)
    t = np.array(TIMES[name])
    res = motion(spec, Trajectory.from_arrays(t))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = make_motion_figure(spec, res)
        fig.savefig(io.BytesIO(), format="png", dpi=30)
    ax_alpha, ax_force, _, ax_sq = fig.axes[:4]
    x = ax_alpha.lines[0].get_xdata()
    e = 0 if max(abs(t)) < 1e100 else math.floor(math.log10(max(abs(t))))
    assert ax_sq.get_xlabel() == ("t (s)" if e == 0 else f"t (×1e{e} s)")
    np.testing.assert_allclose(x, t / 10.0 ** e, rtol=1e-15)
    lo, hi = ax_alpha.get_xlim()
    assert math.isfinite(lo) and math.isfinite(hi) and lo <= x.min() and x.max() <= hi
    np.testing.assert_allclose(ax_force.lines[0].get_ydata(), res.sample_arrays().force)


def test_motion_figure_draws_loads_near_the_largest_float_in_powers_of_ten():
    pytest.importorskip("matplotlib")
    from grasp2f.cli.plots_motion import make_motion_figure

    spec = load_config(CAN)
    res = motion(spec, Trajectory.from_arrays([0.0, 1.0], ax=[-1.7e308, 1.7e308], mz=[0.0, 1e300]))
    s = res.sample_arrays()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = make_motion_figure(spec, res)
        fig.savefig(io.BytesIO(), format="png", dpi=30)
    ax_force, ax_moment = fig.axes[1:3]
    e = math.floor(math.log10(s.force.max()))
    assert ax_force.get_ylabel() == f"F* = F/(m g) (×1e{e})"
    np.testing.assert_allclose(ax_force.lines[0].get_ydata(), s.force / 10.0 ** e, rtol=1e-15)
    for ax in (ax_force, ax_moment):
        lo, hi = ax.get_ylim()
        y = ax.lines[0].get_ydata()
        assert math.isfinite(lo) and math.isfinite(hi) and lo <= y.min() and y.max() <= hi


def test_motion_plot_command_with_huge_times_writes_the_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "m.png"
    r = run("motion", CAN, "-", "--plot", out, input="t\n1e308\n1.7e308\n")
    assert r.exit_code == 0, r.stderr
    assert r.stderr == f"wrote {out}\n" and out.read_bytes()[:4] == b"\x89PNG"


# ---------------------------------------------------------------------------------------------------------------
# §4c: control, bidirectional, zero-width characters and BOMs are shown escaped, on the terminal and in the report

def test_printable_escapes_controls_bidi_zero_width_bom_and_noncharacters():
    raw = "a" + "".join(RAW) + " ≥ λ′ é 👍 \u00a0\\n"
    assert printable(raw) == "a" + "".join(RAW.values()) + " ≥ λ′ é 👍 \u00a0\\n"
    assert printable("x\ny\r\n\tz\x1b\u202e", lines=True) == "x\ny\r\n\tz\\x1b\\u202e"
    assert printable("a\nb") == "a\\nb"


@pytest.mark.parametrize("text, shown", [
    ("t,a\u200bx\n0,1\n", "error: {f}:1: a\\u200bx: unknown column (did you mean 'ax'?)"),
    ("\ufeff\ufefft,ax\n0,1\n", "error: {f}:1: \\ufefft: unknown column (did you mean 't'?)"),
    ("t,\u202eax\n0,1\n", "error: {f}:1: \\u202eax: unknown column (did you mean 'ax'?)"),
    ("t,ax\n0,1\u200b\n", "error: {f}:2: ax: not a number (got '1\\u200b')"),
    ("t,ax\n0,1\x1b[2J\x07\n", "error: {f}:2: ax: not a number (got '1\\x1b[2J\\x07')"),
])
def test_trajectory_csv_errors_show_invisible_characters_escaped(tmp_path, text, shown):
    p = tmp_path / "m.csv"
    p.write_text(text, encoding="utf-8")
    r = run("motion", CAN, p)
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.startswith(shown.format(f=p)) and r.stderr.count("\n") == 1, r.stderr
    assert not RAW_RE.search(r.stderr), repr(r.stderr)


def test_trajectory_file_name_in_an_error_is_escaped(tmp_path):
    p = tmp_path / "mo\u202eve\x1b[31m\u200b.csv"
    p.write_text("t,ax\n0,x\n", encoding="utf-8")
    r = run("motion", CAN, p)
    assert r.exit_code == 2
    assert r.stderr == f"error: {tmp_path}/mo\\u202eve\\x1b[31m\\u200b.csv:2: ax: not a number (got 'x')\n"


def test_motion_summary_on_the_terminal_shows_the_trajectory_name_escaped(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)   # a short name: the verdict line is not wrapped
    Path("mo\u202eve\x1b[31m\u200b.csv").write_text("t,ax\n0,0\n1,0\n", encoding="utf-8")
    r = run("motion", CAN, "mo\u202eve\x1b[31m\u200b.csv")
    assert r.exit_code == 0, r.stderr
    assert " along mo\\u202eve\\x1b[31m\\u200b.csv: 2 samples, " in r.stdout.splitlines()[0]
    assert not RAW_RE.search(r.stdout), repr(r.stdout)


HOSTILE_TITLE = "T\x1b[2J\x07itle \u202eevil\u2066 x\u200b\ufeff <b>&"
HOSTILE_NAME = "c\x1b[31m\x07an\u202e\u200b\ufeff.toml"
HOSTILE_MOVE = "mo\u202eve\x1b]0;x\x07\u2069.csv"


@pytest.fixture(scope="module")
def hostile_report(tmp_path_factory):
    """A report of the SI can under a hostile config name and title, along a hostile-named 2-sample move at
    t = 1e308 … 1.7e308 s (the report's motion figure too)."""
    pytest.importorskip("jinja2")
    pytest.importorskip("matplotlib")
    tmp = tmp_path_factory.mktemp("hostile")
    cfg = tmp / HOSTILE_NAME
    cfg.write_bytes(CAN.read_bytes() + "# a comment \u202e with a bidi override\n".encode())
    move = tmp / HOSTILE_MOVE
    move.write_text("t,ax\n1e308,0.5\n1.7e308,-0.5\n", encoding="utf-8")
    out = tmp / "r.html"
    r = run("report", cfg, "--trajectory", move, "--title", HOSTILE_TITLE, "-o", out)
    assert r.exit_code == 0, r.stderr
    return out.read_text(encoding="utf-8"), cfg, move


def test_report_html_has_no_raw_control_or_invisible_characters(hostile_report):
    html, _cfg, _move = hostile_report
    assert not RAW_RE.search(html), [(m.start(), repr(m.group())) for m in RAW_RE.finditer(html)][:5]
    # nor any other C0 control than newline and tab (HTML's forbidden characters), nor a C1 control
    assert not re.search("[\x00-\x08\x0b-\x1f\x7f-\x9f]", html)


def test_report_shows_title_file_names_and_config_escaped(hostile_report):
    html, cfg, move = hostile_report
    title = printable(HOSTILE_TITLE).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    assert title == "T\\x1b[2J\\x07itle \\u202eevil\\u2066 x\\u200b\\ufeff &lt;b&gt;&amp;"
    assert f"<title>{title}</title>" in html and f"<h1>{title}</h1>" in html
    name = f"{cfg.parent}/c\\x1b[31m\\x07an\\u202e\\u200b\\ufeff.toml"
    assert f"Config <code>{name}</code>" in html                          # the header's prose
    move_name = f"{move.parent}/mo\\u202eve\\x1b]0;x\\x07\\u2069.csv"
    assert f"<h2>Motion along {move_name}</h2>" in html                    # the motion section's heading
    assert f"<dt>trajectory</dt><dd><code>{move_name}</code>" in html      # provenance
    # the config as given keeps its lines; its bidi override is shown, not obeyed
    given = re.search(r'<pre class="config-given">(.*?)</pre>', html, re.S).group(1)
    assert "# a comment \\u202e with a bidi override\n" in given and given.count("\n") >= 10


def test_report_motion_figure_along_huge_times_is_drawn(hostile_report):
    html, _cfg, _move = hostile_report
    fig = re.search(r'<figure id="fig-motion".*?</figure>', html, re.S)
    assert fig and "<svg" in fig.group(0) and 'aria-label="loads, margins and squeeze' in fig.group(0)


# ---------------------------------------------------------------------------------------------------------------
# §4d: the torque plot without a hand is a config problem in the `error: FILE: FIELD: MESSAGE` format

def test_torque_plot_without_a_hand_names_the_file_and_the_field(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "t.png"
    r = run("plot", NO_HAND, "torque", "-o", out)
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == (f"error: {NO_HAND}: hand: required by `plot torque`: joint torques need a [hand] section "
                        "(palm_width, object_height, finger1, finger2)\n")
    assert not out.exists() and list(tmp_path.iterdir()) == []
