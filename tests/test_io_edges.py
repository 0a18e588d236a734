"""Issue 20 §3–§4: the browser tests without a browser, crashes on extreme trajectories, raw control bytes.

One test (or one parametrised family) per item; expected values from the definitions: ``printable``'s
escapes, the ``error: FILE: FIELD: MESSAGE`` format, strict JSON, matplotlib's own axis limits.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from grasp2f.cli import app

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


