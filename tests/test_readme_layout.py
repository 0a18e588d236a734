"""README's "Layout" names every module of the package, and no module that does not exist."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "grasp2f"


def _layout() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("\n## Layout\n")
    end = text.index("\n## ", start + 1)
    return text[start:end]


def _modules() -> set[str]:
    """Every module as README writes it: ``config.py``, ``model/shape.py``, ``tables.py`` (cli modules by name)."""
    out = set()
    for p in PKG.rglob("*.py"):
        rel = p.relative_to(PKG)
        if p.name == "__init__.py" or p.name == "py.typed":
            continue
        out.add(str(rel) if rel.parts[0] == "model" else p.name)
    return out


def test_the_layout_names_every_module():
    layout = _layout()
    named = set(re.findall(r"`((?:model/)?[a-z_]+\.py)`", layout))
    missing = sorted(m for m in _modules() if m not in named)
    assert missing == [], f"README Layout does not name {missing}"


def test_the_layout_names_no_module_that_is_gone():
    layout = _layout()
    named = set(re.findall(r"`((?:model/)?[a-z_]+\.py)`", layout))
    gone = sorted(m for m in named if m not in _modules())
    assert gone == [], f"README Layout names {gone}, which do not exist"


def test_each_module_has_one_row_and_every_table_is_unbroken():
    layout = _layout()
    rows = re.findall(r"^\| ((?:`[^`]+`(?:, )?)+) \|", layout, flags=re.M)
    firsts = [m for row in rows for m in re.findall(r"`((?:model/)?[a-z_]+\.py)`", row)]
    twice = sorted({m for m in firsts if firsts.count(m) > 1})
    assert twice == [], f"README Layout has more than one row for {twice}"
    # a blank line inside a table ends it: the rows after it render as a paragraph, without the header
    assert not re.search(r"^\|.*\|\n\n\| `", layout, flags=re.M)
