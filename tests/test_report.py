"""`grasp2f report`: the HTML is self-contained, escaped, and every number in it is the CLI's `--json` number.

Two reports are built once per session, by ``grasp2f report`` processes running side by side: the thesis
example under a hostile file name and title, written with ``-o FILE``, and the SI motion example (a can on a
pick-and-place move) read from stdin and written to stdout.  The numbers are checked by running, with
CliRunner, the exact commands the report's provenance section lists, and looking each table cell up in that
command's JSON by the cell's ``data-path``.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import json
import math
import os
import re
import shlex
import shutil
import sys
import tempfile
import tomllib
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs" / "whalen1988.toml"
SI_CFG = ROOT / "configs" / "can_si.toml"
MOVE = ROOT / "configs" / "pick_place.csv"
runner = CliRunner()

SECTIONS = ["verdict", "grasp", "feasible", "tolerance", "squeeze", "quality", "envelope", "config", "provenance"]
FIGURES = {"grasp", "friction", "normal", "torque", "alpha", "force", "moment", "squeeze", "quality", "envelope"}
# with --trajectory: the motion section (and its figure) comes after the envelope
MOTION_SECTIONS = SECTIONS[:7] + ["motion"] + SECTIONS[7:]
MOTION_FIGURES = FIGURES | {"motion"}

HOSTILE_DIR = "<script>alert(1)<"           # a folder name: with the file below the path spells a whole tag
HOSTILE_FILE = "script>.toml"
HOSTILE_TITLE = "<script>alert('title')</script> & <b>bold</b>"
HOSTILE_COMMENT = '# </pre><script>alert("config")</script><img src=x onerror=alert(2)>'


def sections(which):
    return MOTION_SECTIONS if which == "si" else SECTIONS


def figures(which):
    return MOTION_FIGURES if which == "si" else FIGURES


class Page(HTMLParser):
    """Every start tag with its attributes and the stack of enclosing tags; text per innermost element."""

    VOID = {"meta", "link", "br", "img", "input", "hr", "source", "col", "area", "base", "wbr", "path", "use",
            "rect", "circle", "ellipse", "line", "polyline", "polygon", "stop", "image"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags = []           # (tag, attrs dict, ancestors tuple)
        self.stack = []
        self.text = []           # (ancestors incl. self as (tag, attrs), data)
        self.errors = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a, tuple(t for t, _ in self.stack)))
        if tag not in self.VOID:
            self.stack.append((tag, a))

    def handle_startendtag(self, tag, attrs):
        self.tags.append((tag, dict(attrs), tuple(t for t, _ in self.stack)))

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        for i in range(len(self.stack) - 1, -1, -1):
            if self.stack[i][0] == tag:
                if i != len(self.stack) - 1:
                    self.errors.append(f"unclosed {[t for t, _ in self.stack[i + 1:]]} before </{tag}>")
                del self.stack[i:]
                return
        self.errors.append(f"stray </{tag}>")

    def handle_data(self, data):
        self.text.append((tuple(self.stack), data))

    def text_of(self, tag, **attrs) -> str:
        """All text inside any element ``tag`` whose attributes include ``attrs``."""
        out = []
        for stack, data in self.text:
            if any(t == tag and all(a.get(k) == v for k, v in attrs.items()) for t, a in stack):
                out.append(data)
        return "".join(out)


def parse(html: str) -> Page:
    p = Page()
    p.feed(html)
    p.close()
    return p


def cli(args, input=None):
    return runner.invoke(app, args, input=input)


def run_command(line: str, stdin: bytes | None) -> dict:
    """Run a ``grasp2f … --json`` line from the report's provenance and return its JSON."""
    argv = shlex.split(line)
    assert argv[0] == "grasp2f"
    r = cli(argv[1:], input=stdin if "-" in argv[1:3] else None)
    assert r.exit_code == 0, (line, r.stderr)
    return json.loads(r.stdout)


@functools.cache
def _reports() -> dict:
    """Run the report commands as a user does, as processes, at the same time (CI has two cores).

    Returns which → (html, config bytes, source as given, stdin for the cited commands).
    """
    import subprocess

    tmp = Path(tempfile.mkdtemp(prefix="grasp2f-report-test-"))
    atexit.register(shutil.rmtree, tmp, True)
    folder = tmp / HOSTILE_DIR
    folder.mkdir()
    hostile = folder / HOSTILE_FILE
    raw = (CFG.read_text(encoding="utf-8") + "\n" + HOSTILE_COMMENT + "\n").encode()
    hostile.write_bytes(raw)
    plain = CFG.relative_to(Path.cwd()) if CFG.is_relative_to(Path.cwd()) else CFG
    jobs = {   # which: (argv after `grasp2f`, stdin bytes, output file or None for stdout, config bytes, source)
        "thesis": (["report", str(hostile), "-o", str(tmp / "out.html"), "--title", HOSTILE_TITLE], None,
                   tmp / "out.html", raw, str(hostile)),
        # the motion example: an SI can on a pick-and-place move, the config piped in, the page piped out
        "si": (["report", "-", "-o", "-", "--trajectory", str(MOVE)], SI_CFG.read_bytes(), None,
               SI_CFG.read_bytes(), "<stdin>"),
    }
    if os.environ.get("GRASP2F_SCREENSHOT_DIR"):   # the README's pictures: the example as a user runs it
        out = tmp / "whalen1988-report.html"
        jobs["plain"] = (["report", str(plain), "-o", str(out)], None, out, CFG.read_bytes(), str(plain))
    procs = {w: subprocess.Popen([sys.executable, "-m", "grasp2f", *argv], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for w, (argv, *_rest) in jobs.items()}
    done = {}
    for w, (_argv, stdin, out, cfg_bytes, source) in jobs.items():
        stdout, stderr = procs[w].communicate(stdin or b"", timeout=300)
        assert procs[w].returncode == 0, stderr.decode()
        if out is None:
            html = stdout.decode("utf-8")
            assert html.startswith("<!DOCTYPE html>")
        else:
            assert stdout == b"" and stderr.decode().strip() == f"wrote {out}"
            html = out.read_text(encoding="utf-8")
        done[w] = (html, cfg_bytes, source, stdin)
    return done


@functools.cache
def built(which: str):
    """(html, page, config bytes, config source as given, {doc: JSON of its command}, {doc: command})."""
    html, raw, source, stdin = _reports()[which]
    page = parse(html)
    commands = {}
    for stack, data in page.text:
        if stack and stack[-1][0] == "pre" and "data-doc" in stack[-1][1]:
            doc = stack[-1][1]["data-doc"]
            commands[doc] = commands.get(doc, "") + data
    docs = {doc: run_command(cmd, stdin) for doc, cmd in commands.items()}
    return html, page, raw, source, docs, commands


def lookup(doc, path: str):
    cur = doc
    for part in path.split("/"):
        cur = cur[int(part)] if isinstance(cur, list) else cur[part]
    return cur


def numbers(page: Page):
    """(data-path, data-value, shown text) of every number in the page."""
    out = []
    for _tag, a, _ in page.tags:
        if "data-path" in a:
            out.append((a["data-path"], json.loads(a["data-value"]), a))
    texts = {}
    for stack, data in page.text:
        if stack and "data-path" in stack[-1][1]:
            texts[id(stack[-1][1])] = texts.get(id(stack[-1][1]), "") + data
    return [(p, v, texts.get(id(a), "")) for p, v, a in out]


def shown_value(text: str):
    t = text.strip().replace("−", "-").replace("°", "").replace("∞", "inf")
    return float(t)


# ---------------------------------------------------------------- structure
@pytest.mark.parametrize("which", ["thesis", "si"])
def test_every_section_present_in_reading_order(which):
    page = built(which)[1]
    ids = [a["id"] for t, a, _ in page.tags if t == "section"]
    assert ids == sections(which)
    assert not page.errors
    nav = [a["href"] for t, a, anc in page.tags if t == "a" and "nav" in anc]
    assert nav == [f"#{s}" for s in sections(which)]


@pytest.mark.parametrize("which", ["thesis", "si"])
def test_every_figure_is_an_inline_svg(which):
    page = built(which)[1]
    figs = {a["id"].removeprefix("fig-") for t, a, _ in page.tags if t == "figure"}
    assert figs == figures(which)
    roots = [(a, anc) for t, a, anc in page.tags if t == "svg" and anc[-1] == "figure"]
    assert len(roots) == len(figs)
    for a, _ in roots:
        assert "viewbox" in a and "width" not in a and "height" not in a   # scales with the page
        assert a.get("role") == "img" and a.get("aria-label")
    assert not [t for t, _, _ in page.tags if t in ("img", "iframe", "object", "embed", "link", "script")]
    # every id is unique in the page (several SVGs share one id space)
    ids = [a["id"] for _, a, _ in page.tags if "id" in a]
    assert len(ids) == len(set(ids))
    # each figure sits in the section the issue puts it in
    where = {a["id"]: [x for x in anc if x == "section"] for t, a, anc in page.tags if t == "figure"}
    assert all(v == ["section"] for v in where.values())


@pytest.mark.parametrize("which", ["thesis", "si"])
def test_nothing_is_fetched(which):
    html, page = built(which)[:2]
    for tag, a, _ in page.tags:
        for k, v in a.items():
            if k in ("src", "href", "xlink:href", "action", "poster", "srcset", "data") or k.endswith(":href"):
                assert v is not None and (v.startswith("#") or v.startswith("data:image/png;base64,")), (tag, k, v)
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", html, re.I)
    css = page.text_of("style")
    assert "@import" not in css and not re.search(r"url\((?!#)", css)
    csp = [a["content"] for t, a, _ in page.tags if t == "meta" and a.get("http-equiv") == "Content-Security-Policy"]
    assert csp and "default-src 'none'" in csp[0] and "script-src" not in csp[0]


def test_print_and_colour_schemes_are_in_the_stylesheet():
    css = built("thesis")[1].text_of("style")
    assert "@media (prefers-color-scheme: dark)" in css
    m = re.search(r"@media print \{(.*)\}\s*$", css, re.S)
    assert m and "break-before: page" in m.group(1)
    assert re.search(r"@media \(max-width: \d+rem\)", css)


# ------------------------------------------------------------------ numbers
@pytest.mark.parametrize("which", ["thesis", "si"])
def test_every_number_is_the_json_of_the_listed_command(which):
    _, page, _, _, docs, commands = built(which)
    nums = numbers(page)
    assert len(nums) > 200
    seen = set()
    for path, value, text in nums:
        doc, _, p = path.partition(":")
        assert doc in docs, path
        want = lookup(docs[doc], p)
        assert value == want, (path, value, want)
        seen.add(path)
        # the text a person reads is that value, rounded (toward the inside at the end of a set, as the
        # terminal's tables: within one unit of the last digit shown; ∞ for an unbounded end)
        if value is None:
            assert text in ("∞", "-∞"), (path, text)
        else:
            assert math.isclose(shown_value(text), value, rel_tol=1.1e-5, abs_tol=1.1e-3), (path, text, value)
    # and nothing the tables promise is missing: every interval end of every family, band and envelope
    fe = docs["feasible"]
    for k, res in enumerate(fe["results"]):
        for fam, pairs in res["constraints"].items():
            for i in range(len(pairs)):
                assert {f"feasible:results/{k}/constraints/{fam}/{i}/{j}" for j in (0, 1)} <= seen
        for i, _ in enumerate(res["feasible_deg"]):
            assert f"feasible:results/{k}/feasible_deg/{i}/1" in seen
    tol = docs["tolerance"]
    for var, key in (("alpha", "band_deg"), ("force", "band"), ("moment", "band")):
        for fam, pairs in tol[var]["constraints"].items():
            assert all(f"tolerance:{var}/constraints/{fam}/{i}/1" in seen for i in range(len(pairs)))
        assert all(f"tolerance:{var}/{key}/{i}/0" in seen for i in range(len(tol[var][key])))
    for i, d in enumerate(docs["envelope"]["directions"]):
        assert all(f"envelope:directions/{i}/force_band/{j}/1" in seen for j in range(len(d["force_band"])))
    assert "optimize:best/angle_deg" in seen and "evaluate_opt:quality/disturbance_radius" in seen
    for i in range(len(docs["evaluate"]["constraints"])):   # every constraint row, clearance or not
        assert f"evaluate:constraints/{i}/margin" in seen
    if which == "si":
        si_paths = [p for p in seen if p.endswith("_N") or "_N/" in p or "_Nm" in p]
        assert len(si_paths) > 50
        mo = docs["motion"]
        assert {"motion:samples", "motion:squeeze_window/0", "motion:squeeze_window/1", "motion:speed_factor",
                "motion:load/force/max", "motion:load/force/max_N"} <= seen
        assert all(f"motion:constraints/{i}/min_margin" in seen for i in range(len(mo["constraints"])))
    # the command lines cite the same config
    assert set(commands) >= {"feasible", "tolerance", "evaluate", "squeeze", "optimize", "envelope", "check"}


def test_thesis_verdict_from_first_principles():
    """Table 4.1 at θ = 135°, λ' = 1 (README): α ±45° (μ = 1: arctan 1), F* ≤ 3√2 − 2, |M*| ≤ sin 135°."""
    page = built("thesis")[1]
    text = " ".join(page.text_of("section", id="verdict").split())
    assert "θ = 135°, λ' = 1 holds under the nominal load" in text
    assert f"±{math.degrees(math.atan(1.0)):.3g}°" in text
    assert "friction contact 2 slips" in text and "friction contact 1 slips" in text
    assert f"{3 * math.sqrt(2) - 2:.4g}×" in text and "crush contacts 1, 2" in text
    s = math.sin(math.radians(135))
    assert f"from −{s:.4g} to {s:.4g}" in text
    opt = built("thesis")[4]["optimize"]["best"]
    assert f"θ = {opt['angle_deg']:.4g}°" in text


def test_config_shown_as_given_and_as_resolved():
    _, page, raw, source, docs, _ = built("thesis")
    assert page.text_of("pre", **{"class": "config-given"}) == raw.decode()
    resolved = tomllib.loads(page.text_of("pre", **{"class": "config-resolved"}))

    def strip(d):
        return {k: strip(v) for k, v in d.items() if v is not None} if isinstance(d, dict) else d

    assert resolved == strip(docs["check"]["config"])
    prov = page.text_of("section", id="provenance")
    assert hashlib.sha256(raw).hexdigest() in prov
    assert re.search(r"grasp2f\s*" + re.escape(__import__("grasp2f").__version__), prov)
    assert re.search(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", prov)
    assert f"grasp2f report {shlex.quote(source)} --title {shlex.quote(HOSTILE_TITLE)} -o " in prov


def test_si_report_states_units_and_reads_stdin():
    _, page, raw, source, _docs, commands = built("si")
    assert source == "<stdin>" and all(" - " in c for c in commands.values())
    cfg = page.text_of("section", id="config")
    assert page.text_of("pre", **{"class": "config-given"}) == raw.decode()
    f_nom = 0.5 * 9.80665   # configs/can_si.toml: 0.5 kg under standard gravity
    assert f"F_nom = {f_nom:.6g} N" in cfg and "m/s²" in cfg
    prov = page.text_of("section", id="provenance")
    assert hashlib.sha256(raw).hexdigest() in prov
    assert hashlib.sha256(MOVE.read_bytes()).hexdigest() in prov
    assert commands["motion"] == f"grasp2f motion - {shlex.quote(str(MOVE))} --json"


def test_motion_verdict_matches_the_motion_command():
    _, page, _, _, docs, _ = built("si")
    mo = docs["motion"]
    text = " ".join(page.text_of("section", id="verdict").split())
    assert f"({mo['samples']} samples, t = 0 … 2 s) it holds at every sample" in text
    assert f"{mo['speed_factor']:.3g}× faster before {mo['accel_limit']['constraint']} slips" in text
    # the move's own check: a constant squeeze that holds throughout contains the chosen one (3 N)
    lo, hi = mo["squeeze_window"]
    assert lo <= 3.0 <= hi and mo["squeeze_in_window"]


def test_trajectory_needs_an_si_mass(tmp_path):
    r = cli(["report", str(CFG), "--trajectory", str(MOVE), "-o", str(tmp_path / "x.html")])
    assert r.exit_code == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    assert not (tmp_path / "x.html").exists()


# ----------------------------------------------------------------- escaping
def test_hostile_file_name_title_and_config_text_are_only_text():
    html, page, _raw, source, _, _ = built("thesis")
    assert "<script>alert(1)</script>.toml" in source
    assert not [t for t, _, _ in page.tags if t in ("script", "img", "b")]
    assert not [a for _, a, _ in page.tags if any(k.startswith("on") for k in a)]
    assert page.text_of("title") == HOSTILE_TITLE
    assert page.text_of("h1") == HOSTILE_TITLE
    assert source in page.text_of("header")
    assert HOSTILE_COMMENT in page.text_of("pre", **{"class": "config-given"})
    assert "<script" not in html.lower() and "&lt;script&gt;alert(1)&lt;/script&gt;.toml" in html


# ---------------------------------------------------------------- the command
def test_without_the_extra_it_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "jinja2", None)
    r = cli(["report", str(CFG), "-o", "-"])
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.strip() == "error: `grasp2f report` needs jinja2: pip install 'grasp2f[report]'"


def test_needs_a_grasp_and_a_writable_target(tmp_path):
    text = CFG.read_text().split("[grasp]")[0] + "[feasible]\nsqueeze = [1.0]\n"
    cfg = tmp_path / "nograsp.toml"
    cfg.write_text(text)
    r = cli(["report", str(cfg), "-o", str(tmp_path / "x.html")])
    assert r.exit_code == 2 and "required by `report`" in r.stderr and r.stdout == ""
    r = cli(["report", str(CFG), "-o", str(tmp_path / "missing" / "x.html")])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "does not exist" in r.stderr
    assert not (tmp_path / "x.html").exists()


def test_output_must_be_named_as_html(tmp_path):
    """`-o x.pdf` is refused before any work (the report is HTML only), naming the option and what is allowed."""
    for name in ("x.pdf", "x.png", "x", "x.html.bak"):
        r = cli(["report", str(CFG), "-o", str(tmp_path / name)])
        assert r.exit_code == 2 and r.stdout == "" and r.stderr.count("\n") == 1, (name, r.stderr)
        assert r.stderr.startswith(f"error: -o: {tmp_path / name}: the report is one HTML file") and \
            ".html or .htm" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_default_name_and_atomic_write(tmp_path, monkeypatch):
    from grasp2f.cli import report

    assert report.default_output("configs/whalen1988.toml") == "whalen1988-report.html"
    assert report.default_output("<stdin>") == "grasp2f-report.html"
    monkeypatch.chdir(tmp_path)
    target = tmp_path / "whalen1988-report.html"
    target.write_text("old")
    calls = []

    def fake_build(spec, raw, over, **kw):   # the command's plumbing only; the real build is tested above
        calls.append(kw)
        return "<!DOCTYPE html><title>new</title>"

    monkeypatch.setattr(report, "build_report", fake_build)
    r = cli(["report", str(CFG), "--angle", "120"])
    assert r.exit_code == 0 and r.stderr.strip() == "wrote whalen1988-report.html"
    assert target.read_text() == "<!DOCTYPE html><title>new</title>"
    assert calls[0]["angle"] == 120.0 and calls[0]["output"] is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["whalen1988-report.html"]   # no temp file left

    def failing(spec, raw, over, **kw):
        raise RuntimeError("boom")

    monkeypatch.setattr(report, "build_report", failing)
    r = cli(["report", str(CFG)])
    assert r.exit_code == 1 and target.read_text() == "<!DOCTYPE html><title>new</title>"
