"""One table model per result: the terminal, the CSV and the report lay out the same rows.

The report's tables and the terminal's are checked against each other (not against a stored text): every
row of a table the report cites from a command is a row that command prints, cell for cell.  The cheap
layout of large tables is checked against rich's own rendering of the same model.
"""

from __future__ import annotations

import csv
import io
import shlex
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
SI_CFG = str(ROOT / "configs" / "can_si.toml")
runner = CliRunner()

#: Report tables that no command prints (a summary of several documents, the candidate beside the optimum).
REPORT_ONLY = {"table-motion", "table-compare"}


def _norm(text: str) -> str:
    return " ".join(text.split())


def _html_tables(page) -> dict[str, tuple[str, str, list[str]]]:
    """id → (data-doc, caption, rows): each row its cells' texts joined, each binding after its number."""
    from html.parser import HTMLParser

    class P(HTMLParser):
        def __init__(self):
            super().__init__(convert_charrefs=True)
            self.out, self.cur, self.row, self.cell, self.sub, self.where = {}, None, None, None, None, None

        def handle_starttag(self, tag, attrs):
            a = dict(attrs)
            if tag == "table":
                self.cur = a["id"]
                self.out[self.cur] = [a.get("data-doc", ""), "", [], []]
            elif self.cur and tag == "caption":
                self.where = "caption"
            elif self.cur and tag == "th":
                self.where = "th"
                self.out[self.cur][3].append("")
            elif self.cur and tag == "tr" and self.where != "th":
                self.row = []
            elif self.cur and tag == "td":
                self.cell, self.sub, self.where = [], None, "td"
            elif self.cur and tag == "span" and a.get("class") == "sub":
                self.sub = []

        def handle_endtag(self, tag):
            if tag == "table":
                self.cur = None
            elif tag in ("caption", "th"):
                self.where = None
            elif tag == "td" and self.cell is not None:
                self.row.append(("".join(self.cell), None if self.sub is None else "".join(self.sub)))
                self.cell = self.sub = None
            elif tag == "tr" and self.row is not None:
                if self.row:
                    self.out[self.cur][2].append(self.row)
                self.row = None

        def handle_data(self, data):
            if self.where == "caption":
                self.out[self.cur][1] += data
            elif self.where == "th":
                self.out[self.cur][3][-1] += data
            elif self.sub is not None:
                self.sub.append(data)
            elif self.cell is not None:
                self.cell.append(data)

    p = P()
    p.feed(page)
    tables = {}
    for tid, (doc, caption, rows, heads) in p.out.items():
        bound = [h.endswith(", bound by") for h in heads]
        texts = []
        for row in rows:
            parts = []
            for (text, sub), b in zip(row, bound, strict=True):
                parts.append(text)
                if b:
                    parts.append(sub or "")
            texts.append(_norm(" ".join(x for x in parts if x.strip())))
        tables[tid] = (doc, _norm(caption), texts)
    return tables


def _terminal(command: str, stdin: bytes | None) -> list[str]:
    """The lines a cited ``grasp2f … --json`` command prints as tables, on a terminal wide enough for any row."""
    argv = [a for a in shlex.split(command)[1:] if a != "--json"]
    r = runner.invoke(app, argv, input=stdin if "-" in argv[1:3] else None, env={"COLUMNS": "400", "NO_COLOR": "1"})
    assert r.exit_code == 0, (command, r.stderr)
    return [_norm(ln) for ln in r.stdout.splitlines()]


def _in_order(rows: list[str], lines: list[str]) -> bool:
    it = iter(lines)
    return all(any(row == ln for ln in it) for row in rows)


@pytest.mark.parametrize("which", ["thesis", "si"])
def test_every_report_table_is_the_commands_own(which):
    """Each row of a report table cited from a command reads exactly as the row the command prints."""
    from tests.test_report import _reports, built

    html = _reports()[which][0]
    _, _, _, _, _, commands = built(which)
    stdin = _reports()[which][3]
    tables = _html_tables(html)
    cited = {tid: t for tid, t in tables.items() if tid not in REPORT_ONLY}
    assert {"table-feasible-0", "table-tolerance-alpha", "table-margins", "table-squeeze", "table-envelope",
            "table-optimize"} <= set(cited)
    if which == "si":
        assert {"table-motion-load", "table-motion-margins"} <= set(cited)
    printed: dict[str, list[str]] = {}
    for tid, (doc, caption, rows) in cited.items():
        assert doc in commands, tid
        lines = printed.setdefault(doc, _terminal(commands[doc], stdin))
        assert rows, tid
        assert any(caption.startswith(ln) for ln in lines if ln), (tid, caption)  # its title, as printed
        assert _in_order(rows, lines), (tid, [r for r in rows if r not in lines][:3])
    # a binding that names both fingers' distal links reads the same in both (it once read "distal link")
    assert any("distal links" in r for _, _, rows in cited.values() for r in rows) or which == "si"


def test_report_tables_round_each_end_toward_the_inside():
    """The report shows the terminal's numbers: an end of a θ-range is shown inside the range, so that the
    angle read off the page and typed back (``evaluate --angle``) is a feasible one."""
    from tests.test_report import built, numbers

    ends = [(p, v, float(t.replace("°", ""))) for p, v, t in numbers(built("thesis")[1])
            if p.startswith("feasible:") and v is not None]
    assert len(ends) > 20
    for path, value, shown in ends:
        assert shown >= value if path.endswith("/0") else shown <= value, (path, value, shown)


def _squeeze_items(spec, thetas):
    from grasp2f.cli import documents

    return documents.squeeze(spec, thetas).tables()


@pytest.mark.parametrize("width", [60, 120, 200])
def test_the_cheap_layout_of_a_large_table_is_richs_text(monkeypatch, width):
    from rich.console import Console

    from grasp2f.cli import render_table
    from grasp2f.cli.ranges import range_values
    from grasp2f.config import load_config

    spec = load_config(CFG)
    items = _squeeze_items(spec, range_values("1:179:1", "--angles"))
    con = Console(width=width, no_color=True, color_system=None, highlight=False)
    monkeypatch.setattr(render_table, "FAST_ROWS", 10**9)
    slow = render_table.render_lines(con, items)
    called = []
    real = render_table._layout
    monkeypatch.setattr(render_table, "_layout", lambda *a: called.append(1) or real(*a))
    monkeypatch.setattr(render_table, "FAST_ROWS", 50)
    fast = render_table.render_lines(con, items)
    assert called, "the large table took the cheap path"
    assert fast == slow
    assert len(slow) > 179  # every row, and rows with long conflicts wrapped at width 60


def test_csv_is_the_same_row_stream_as_the_terminal():
    """Each CSV row is a row of a table the terminal prints: the same bindings, the numbers at full precision."""
    from grasp2f.cli import documents
    from grasp2f.cli.tables import Table, text_rows
    from grasp2f.config import load_config

    spec = load_config(CFG)
    model = [t for t in documents.feasible(spec, grid_points=400).tables() if isinstance(t, Table)]
    r = runner.invoke(app, ["feasible", CFG, "--grid-points", "400", "--csv"])
    assert r.exit_code == 0
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    want = [(t.id, row) for t in model for row in text_rows(t)]
    assert len(rows) == len(want)
    for got, (tid, row) in zip(rows, want, strict=True):
        assert got["table"] == tid and got["constraint"] == row[0]
        assert [got["from θ bound by"], got["to θ bound by"]] == [row[2], row[4]]
        for x, shown in ((got["from θ (°)"], row[1]), (got["to θ (°)"], row[3])):
            assert (x == "") == (shown in ("none", ""))
            if x:  # the table's text is the value rounded (toward the inside of the set at a bound end)
                v = float(x)
                assert shown in (f"{v:.3f}°", f"{v + 0.001:.3f}°", f"{v - 0.001:.3f}°")


def test_output_options_are_declared_once_and_offered_by_every_data_command():
    src = (ROOT / "src" / "grasp2f" / "cli" / "commands.py").read_text(encoding="utf-8")
    assert src.count('"--csv"') == 1 and src.count("json_out: JsonOpt") == 0
    for cmd in ("feasible", "tolerance", "evaluate", "squeeze", "envelope", "withstand", "optimize", "motion"):
        h = runner.invoke(app, [cmd, "--help"], env={"COLUMNS": "200"}).stdout
        assert all(h.count(f" {o} ") == 1 for o in ("--json", "--jsonl", "--csv")), cmd
    h = runner.invoke(app, ["check", "--help"], env={"COLUMNS": "200"}).stdout
    assert " --json " in h and " --jsonl " in h and "--csv" not in h
    r = runner.invoke(app, ["evaluate", CFG, "--json", "--csv"])
    assert r.exit_code == 2 and r.stdout == "" and r.stderr == "error: --json and --csv: give one output format\n"


def test_withstand_moment_in_newton_metres_is_read_back_as_the_config_reads_it():
    """``withstand --moment`` in an SI config is N·m: the box shown in N·m is the one given."""
    import json

    r = runner.invoke(app, ["withstand", SI_CFG, "--moment", "-0.01:0.02", "--json"])
    assert r.exit_code in (0, 3), r.stderr
    box = json.loads(r.stdout)["box"]
    assert box["moment_Nm"] == pytest.approx([-0.01, 0.02], rel=1e-12)


@pytest.mark.parametrize("width", [40, 60, 80, 100, 140])
@pytest.mark.parametrize("args", [["--angles", "100:130:10"],
                                  ["--load-angle", "170:190", "--force", "2:5", "--moment", "-0.01:0.01"]],
                         ids=["sweep", "box"])
def test_no_cell_is_cropped_at_any_width_and_numbers_stay_whole_where_the_table_can_fit(width, args):
    """A review read μ = 1.9278… off an 80-column table whose cell was 1.92789e-17: rich crops a column it
    narrows.  Every cell's text must be on the screen — whole on one line where headings broken at their
    spaces let the table fit, else folded over lines, never cut to "…"."""
    def run(w):
        res = CliRunner().invoke(app, ["require", str(ROOT / "configs" / "three_link_si.toml"), *args],
                                 env={"COLUMNS": str(w), "NO_COLOR": "1"})
        assert res.exit_code == 0, res.output
        return res.stdout

    def body(text):  # the characters of the cells: every line after the table's rule, blanks aside
        lines = text.splitlines()
        rule = next(k for k, line in enumerate(lines) if "━" in line)
        return sorted("".join(lines[rule + 1:]).replace(" ", ""))

    out, wide = run(width), run(400)
    assert "…" not in out.replace(" … ", "")  # a range's own " … " is text, not a crop
    assert max(len(line) for line in out.splitlines()) <= width
    assert body(out) == body(wide)  # every character of every cell is on the screen
    if width >= 80 and args[0] == "--angles":  # it fits with its headings over two lines: numbers whole
        assert "7.24647e-17" in out and "100.000°" in out and "0.0883602" in out


_CYL2 = """[units]
system = "si"
[object]
radius = 0.03
[hand]
palm_width = 0.07
object_height = 0.08
finger1 = [0.07, 0.06]
finger2 = [0.07, 0.06]
[limits]
friction = 0.7
crush = 40.0
torque = 0.5
[load]
mass = 0.4
[optimize]
index = "{index}"
squeeze_max = 15.0
"""


@pytest.mark.parametrize("index", ["force_band", "disturbance_radius", "alpha_band"])
def test_every_optimum_as_shown_holds_when_typed_back(tmp_path, index):
    """A new user typed back the runner-up ``167.882°, 0 N`` of ``optimize --index force_band`` and it failed:
    that optimum is the end of the clearance family's θ-set (167.8819…°), which the nearest rounding left.
    Every θ and λ (λ' and N) an optimize table shows, typed back into evaluate, holds."""
    from grasp2f import evaluate
    from grasp2f.cli import documents
    from grasp2f.config import load_config

    cfg = tmp_path / "cyl2.toml"
    cfg.write_text(_CYL2.format(index=index))
    spec = load_config(cfg)
    (table,) = [t for t in documents.optimize(spec).tables() if hasattr(t, "rows")]
    ld = spec.load
    assert len(table.rows) >= (2 if index == "force_band" else 1)  # force_band: the runner-up at the end
    for row in table.rows:
        theta = float(row.cells[1].nums[0].text.rstrip("°"))
        lam, lam_n = row.cells[2].nums[0].text, row.cells[2].nums[1].text
        for squeeze in (float(lam), float(lam_n.split()[0]) / spec.force_scale):
            assert evaluate(spec.problem, theta, squeeze, ld.angle_deg, ld.force, ld.moment).holds, (theta, squeeze)
