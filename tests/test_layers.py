"""The layers stay apart: the numeric core never imports the application or input layers, and no grasp2f
module imports itself through others (no import cycle, issue 21 §1).

Checked twice, independently: statically (every ``import`` statement of every
core module, including the ones inside functions) and dynamically (a fresh
interpreter that runs every core entry point has loaded none of typer, rich,
pydantic, tomli_w, matplotlib, jinja2 or ``grasp2f.cli``).
"""

from __future__ import annotations

import ast
import itertools
import json
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "grasp2f"
INPUT_LAYER = {"config"}  # the pydantic models: above the core (trajectory.py is numpy only, motion reads it)
ENTRY = {"__init__", "__main__", "_entry"}
# the core: every module of grasp2f/ and of the model package grasp2f/model/, by path relative to grasp2f/
CORE = sorted([p.stem for p in PKG.glob("*.py") if p.stem not in INPUT_LAYER | ENTRY]
              + [f"model/{p.stem}" for p in (PKG / "model").glob("*.py")])
APP_MODULES = {"typer", "rich", "pydantic", "tomli_w", "matplotlib", "jinja2", "click"}


def _imports(path: Path, package: str = "grasp2f") -> set[str]:
    """Every module an ``import`` statement of ``path`` names (relative ones resolved inside ``package``, the
    package that holds ``path``)."""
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
                up = package.split(".")
                up = up[:len(up) - (node.level - 1)]
                prefix = ".".join(up) + (f".{base}" if base else "")
                names.update([prefix] if base else [f"grasp2f.{a.name}" for a in node.names])
            else:
                names.add(base)
    return names


def test_the_core_is_what_the_layout_says():
    assert {"model/grasp", "model/shape", "model/rows", "tolerance"} <= set(CORE) and "cli" not in CORE
    assert (PKG / "cli" / "__init__.py").is_file()
    assert not any(p.stem in ("render_json", "render_table", "plots", "sweep", "report") for p in PKG.glob("*.py"))


@pytest.mark.parametrize("module", CORE)
def test_core_module_imports_no_application_code(module):
    bad = set()
    package = ".".join(["grasp2f", *module.split("/")[:-1]])
    for name in _imports(PKG / f"{module}.py", package):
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
    g = tmp_path / "n.py"  # a module of the model package: `..` is grasp2f, `.` is grasp2f.model
    g.write_text("from ..config import Spec\nfrom .shape import Circle\n", encoding="utf-8")
    assert _imports(g, "grasp2f.model") == {"grasp2f.config", "grasp2f.model.shape"}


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


# -- no import cycle among grasp2f's own modules ----------------------------------------------------------------

def _module_name(path: Path, pkg: Path = PKG) -> str:
    parts = ("grasp2f", *path.relative_to(pkg).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph(pkg: Path = PKG) -> dict[str, dict[str, int]]:
    """grasp2f module → {grasp2f module it imports: line of the first such import}, from the AST of every
    ``pkg/**/*.py``: module-level and function-level imports alike, ``if TYPE_CHECKING:`` blocks left out (they
    never run).  ``from P import x`` is an edge to the module ``P.x`` when there is one, else to ``P``; the
    parent packages a dotted import also runs are not edges (they are being imported already)."""
    files = {_module_name(p, pkg): p for p in sorted(pkg.rglob("*.py"))}
    graph: dict[str, dict[str, int]] = {}
    for mod, path in files.items():
        is_pkg = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                       and getattr(block.test, "id", getattr(block.test, "attr", None)) == "TYPE_CHECKING"
                       for stmt in block.body for n in ast.walk(stmt)}
        edges: dict[str, int] = {}

        def add(target: str, line: int, edges=edges) -> None:
            while target and target not in files:  # grasp2f.x.Name → grasp2f.x
                target = target.rpartition(".")[0]
            if target:
                edges.setdefault(target, line)

        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] == "grasp2f":
                        add(a.name, node.lineno)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    here = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = ".".join(here[:len(here) - (node.level - 1)] + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                if base.split(".")[0] != "grasp2f":
                    continue
                for a in node.names:
                    add(f"{base}.{a.name}" if f"{base}.{a.name}" in files else base, node.lineno)
        graph[mod] = edges
    return graph


def _components(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components that hold a cycle (more than one module, or a module importing itself),
    each sorted, by Tarjan's algorithm."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    sccs: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, {}):
                sccs.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(sccs)


def _shortest_cycle(comp: list[str], graph: dict[str, dict[str, int]]) -> list[str]:
    """A shortest cycle through the component's first module (first = last), by breadth-first search."""
    start, members = comp[0], set(comp)
    prev: dict[str, str] = {}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph[v]):
            if w == start:
                path = [v]
                while path[-1] != start:
                    path.append(prev[path[-1]])
                return [*reversed(path), start]
            if w in members and w not in prev:
                prev[w] = v
                queue.append(w)
    raise AssertionError(f"no cycle through {start}")  # a component always has one


def _cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    return [_shortest_cycle(c, graph) for c in _components(graph)]


def _describe(cycle: list[str], graph: dict[str, dict[str, int]]) -> str:
    return " → ".join(f"{a} (line {graph[a][b]})" for a, b in itertools.pairwise(cycle)) + f" → {cycle[-1]}"


def test_no_import_cycle_among_grasp2f_modules():
    """No two grasp2f modules import each other, directly or through others, at any level of the code."""
    graph = _import_graph()
    assert "grasp2f.cli.app" in graph and "grasp2f.evaluate" in graph["grasp2f.withstand"]
    report = []
    for comp in _components(graph):
        inside = [f"    {a} → {b} (line {n})" for a in comp for b, n in sorted(graph[a].items()) if b in comp]
        e_g = _describe(_shortest_cycle(comp, graph), graph)
        report += [f"modules {', '.join(comp)} import each other; e.g. {e_g}", "  every import among them:", *inside]
    assert not report, "import cycles:\n" + "\n".join(report)


def test_the_cycle_check_sees_every_kind_of_import(tmp_path):
    pkg = tmp_path / "grasp2f"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from .b import g\n")  # a function-level import
    (pkg / "b.py").write_text("from grasp2f.sub import c\n")  # absolute, names a submodule
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .. import b\n"
                                      "import grasp2f.a as a\n")  # the TYPE_CHECKING import is not an edge
    (pkg / "d.py").write_text("from . import e\n")
    (pkg / "e.py").write_text("import os\n")
    graph = _import_graph(pkg)
    assert graph["grasp2f.a"] == {"grasp2f.b": 2} and graph["grasp2f.sub.c"] == {"grasp2f.a": 4}
    assert graph["grasp2f.d"] == {"grasp2f.e": 1}
    assert _cycles(graph) == [["grasp2f.a", "grasp2f.b", "grasp2f.sub.c", "grasp2f.a"]]
    assert _describe(_cycles(graph)[0], graph) == ("grasp2f.a (line 2) → grasp2f.b (line 1) → grasp2f.sub.c "
                                                   "(line 4) → grasp2f.a")
