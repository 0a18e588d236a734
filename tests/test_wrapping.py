"""Numbers and units are never broken over lines — in headings, summary lines and titles too (issue 24 §4).

Each check renders a command at 40, 60, 80 and 120 columns and looks for every number of its lines and
titles together with its name and unit (``t = 1.894 s``, ``3 N``, ``(λ' = 0.6118)``) whole on one line.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app
from grasp2f.cli.render_table import _ATOM, glue
from grasp2f.cli.tables import Line, Table

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
SI = str(ROOT / "configs" / "can_si.toml")
MOVE = str(ROOT / "configs" / "pick_place.csv")
runner = CliRunner()
WIDTHS = (40, 60, 80, 120)

CASES = {
    "motion-holds": ["motion", SI, MOVE],
    "motion-fails": ["motion", SI, MOVE, "--squeeze", "1.5"],
    "squeeze-si": ["squeeze", SI],
    "squeeze": ["squeeze", CFG],
    "withstand-si": ["withstand", SI, "--load-angle", "170:190", "--force", "0:8", "--moment", "-0.01:0.01"],
    "optimize-si": ["optimize", SI],
    "tolerance-si": ["tolerance", SI],
    "evaluate-si": ["evaluate", SI],
    "require-angles-si": ["require", SI, "--angles", "100:140:10"],
}


@pytest.mark.parametrize("width", range(96, 121, 2))
def test_the_free_squeeze_interval_of_require_is_never_parted(width):
    out = runner.invoke(app, ["require", SI, "--angles", "100:140:10"], env={"COLUMNS": str(width)}).stdout
    assert "[0, ∞)" in out and not any(ln.rstrip().endswith("[0,") for ln in out.splitlines())


def _atoms(args: list[str]) -> list[str]:
    """Every number-with-name-and-unit of the lines and table titles the command prints (its model)."""
    wide = runner.invoke(app, args, env={"COLUMNS": "2000"}).stdout
    return sorted({m.group(0) for m in _ATOM.finditer(wide) if " " in m.group(0)})


def _heading_lines(text: str) -> list[str]:
    """The lines of headings, summaries and titles: everything but table rows and rules."""
    return [ln for ln in text.splitlines() if ln and not ln.startswith(" ")]


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("case", CASES)
def test_no_number_is_parted_from_its_name_or_unit(case, width):
    args = CASES[case]
    atoms = _atoms(args)
    r = runner.invoke(app, args, env={"COLUMNS": str(width)})
    assert r.exit_code == 0, r.stderr
    lines = r.stdout.splitlines()
    assert all(len(ln) <= width for ln in lines)
    heads = "\n".join(_heading_lines(r.stdout))
    for atom in atoms:
        if atom.split(" ")[0] in heads.replace("\n", " ") and " ".join(heads.split()).count(atom):
            assert any(atom in ln for ln in lines), (atom, width)  # whole on some line, not broken over two


def test_the_issues_examples_are_whole_at_every_width():
    for width in WIDTHS:
        out = runner.invoke(app, ["motion", SI, MOVE], env={"COLUMNS": str(width)}).stdout
        assert not re.search(r"(t =|\d)\n(s|N|N·m)\b", out), width  # "at t = 1.894⏎s", "the chosen 3⏎N"
        assert "the chosen 3 N is" in " ".join(out.split()) and any("3 N" in ln for ln in out.splitlines())
        fails = runner.invoke(app, ["motion", SI, MOVE, "--squeeze", "1.5"], env={"COLUMNS": str(width)}).stdout
        first = next(ln for ln in fails.splitlines() if "first at" in ln or ln.startswith("t = "))
        assert re.search(r"t = [\d.]+ s", fails) and not fails.splitlines()[0].endswith("t ="), first
        assert not re.search(r"t =\n", fails) and not re.search(r"t\n= ", fails)


def test_glue_keeps_the_lengths_and_only_joins_numbers_to_their_words():
    text = "first at t = 0.18125 s: friction contact 2, the chosen 3 N (λ' = 0.6118) … 10.533 N"
    g = glue(text)
    assert len(g) == len(text) and g.replace("\ue000", " ") == text
    assert g.split(" ") == ["first", "at", "t\ue000=\ue0000.18125\ue000s:", "friction", "contact", "2,", "the",
                            "chosen", "3\ue000N", "(λ'\ue000=\ue0000.6118)", "…", "10.533\ue000N"]


def test_the_model_lines_and_titles_of_motion_all_get_glued():
    from grasp2f.cli import documents
    from grasp2f.config import load_config

    items = documents.motion(load_config(SI), MOVE).tables()
    texts = [it.plain for it in items if isinstance(it, Line)] + [it.title for it in items if isinstance(it, Table)]
    assert any("t = " in t for t in texts)
    for t in texts:
        for m in _ATOM.finditer(t):
            assert " " not in glue(m.group(0))
