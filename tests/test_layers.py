"""The layers stay apart: the numeric core never imports the application or input layers.

Checked twice, independently: statically (every ``import`` statement of every
core module, including the ones inside functions) and dynamically (a fresh
interpreter that runs every core entry point has loaded none of typer, rich,
pydantic, tomli_w, matplotlib, jinja2 or ``grasp2f.cli``).
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "grasp2f"
INPUT_LAYER = {"config"}  # the pydantic models: above the core (trajectory.py is numpy only, motion reads it)
ENTRY = {"__init__", "__main__", "_entry"}
CORE = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in INPUT_LAYER | ENTRY)
APP_MODULES = {"typer", "rich", "pydantic", "tomli_w", "matplotlib", "jinja2", "click"}


def _imports(path: Path) -> set[str]:
    """Every module an ``import`` statement of ``path`` names (relative ones resolved inside grasp2f)."""
    names = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and getattr(block.test, "id", None) == "TYPE_CHECKING" for n in ast.walk(block)}
    for node in ast.walk(tree):
        if id(node) in typing_only:  # `if TYPE_CHECKING:` imports are for annotations, never run
            continue
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # `from .x import y` in grasp2f/<core>.py → grasp2f.x; `from . import y` → grasp2f.y
                prefix = "grasp2f" + (f".{base}" if base else "")
                names.update([prefix] if base else [f"grasp2f.{a.name}" for a in node.names])
            else:
                names.add(base)
    return names


def test_the_core_is_what_the_layout_says():
    assert "contact" in CORE and "tolerance" in CORE and "cli" not in CORE
    assert (PKG / "cli" / "__init__.py").is_file()
    assert not any(p.stem in ("render_json", "render_table", "plots", "sweep", "report") for p in PKG.glob("*.py"))


@pytest.mark.parametrize("module", CORE)
def test_core_module_imports_no_application_code(module):
    bad = set()
    for name in _imports(PKG / f"{module}.py"):
        top = name.split(".")[0]
        if top in APP_MODULES or name.startswith("grasp2f.cli") or name in {f"grasp2f.{m}" for m in INPUT_LAYER}:
            bad.add(name)
    assert not bad, f"grasp2f/{module}.py imports {sorted(bad)}"


def test_the_static_check_sees_imports_inside_functions(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .config import Spec\n"
                 "def g():\n    from .cli.render_json import dumps\n    import rich.table\n", encoding="utf-8")
    found = _imports(f)
    assert {"grasp2f.cli.render_json", "rich.table"} <= found and "grasp2f.config" not in found


def test_running_the_core_loads_no_application_module():
    code = """
import json, sys
import numpy as np
import grasp2f
from grasp2f import (GraspProblem, Hand, Load, feasible_angles_many, load_tolerance, adaptive_tolerance, evaluate,
                     squeeze_range, squeeze_interval, withstand, optimize, grasp_quality, load_envelope)
p = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5), (1.0,) * 4, Hand(1.0, 1.2, (1.0, 1.0), (1.0, 1.0)))
feasible_angles_many(p, [0.0, 1.0], Load())
load_tolerance(p, 135.0, 1.0, Load())
adaptive_tolerance(p, 135.0, Load())
evaluate(p, np.array([100.0, 135.0]), 1.0, 180.0)
squeeze_range(p, np.array([100.0, 135.0]), 180.0)
squeeze_interval(p, 135.0, Load())
withstand(p, 135.0, 1.0, (170.0, 190.0), (0.9, 1.1), (0.0, 0.0))
grasp_quality(p, 135.0, 1.0, 180.0, 1.0, 0.0)
load_envelope(p, 135.0, 1.0, step_deg=30.0)
optimize(p, "disturbance_radius", Load(), squeeze_max=3.0)
app = ("typer", "rich", "pydantic", "tomli_w", "matplotlib", "jinja2", "click")
print(json.dumps(sorted(m for m in sys.modules if m.split(".")[0] in app or m.startswith(("grasp2f.cli",
                                                                                         "grasp2f.config")))))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == []
