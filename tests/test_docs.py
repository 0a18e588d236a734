"""README truth: every console example is what the command prints; every command has help and is documented.

sqlite-utils' ``test_docs.py`` idea.  Each ```` ```console ```` block of README.md
holds ``$ command`` lines, each followed by its output (stdout and stderr, as a
terminal shows them).  A last output line ``...`` means "the output goes on";
the lines above it must be the first lines printed.  The commands run in a
shell at the repository root, ``grasp2f`` being this checkout's
``python -m grasp2f``, with no COLUMNS (tables at the piped width) and NO_COLOR.

Regenerate the examples after a change to the output::

    python tests/test_docs.py --write
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BLOCK = re.compile(r"(```console\n)(.*?)(```)", re.S)
ELIDED = "..."


def examples(text: str) -> list[tuple[str, list[str]]]:
    """(command, expected output lines) for every ``$ `` line of every console block."""
    out: list[tuple[str, list[str]]] = []
    for _, body, _ in BLOCK.findall(text):
        for line in body.splitlines():
            if line.startswith("$ "):
                out.append((line[2:], []))
            elif out:
                out[-1][1].append(line)
            else:
                raise AssertionError(f"a console block must start with a `$ ` command line: {line!r}")
    return out


def shell(cmd: str) -> str:
    """Run one README command line; its stdout and stderr as the terminal shows them, trailing blanks dropped."""
    py = f"{sys.executable} -m grasp2f "
    line = re.sub(r"(^|\|\s*|;\s*|&&\s*)grasp2f ", lambda m: m.group(1) + py, cmd)
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    env["NO_COLOR"] = "1"
    p = subprocess.run(["bash", "-o", "pipefail", "-c", line], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=120, stdin=subprocess.DEVNULL, check=False)
    return "\n".join(ln.rstrip() for ln in p.stdout.decode().rstrip("\n").splitlines())


def matches(expected: list[str], got: str) -> bool:
    lines = got.splitlines()
    if expected and expected[-1].strip() == ELIDED:
        head = expected[:-1]
        return lines[:len(head)] == head and len(lines) > len(head)
    return lines == expected


EXAMPLES = examples(README.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def outputs() -> dict[str, str]:
    with ThreadPoolExecutor(max_workers=2) as pool:  # the machine has two cores
        return dict(zip((c for c, _ in EXAMPLES), pool.map(shell, [c for c, _ in EXAMPLES])))


def test_the_readme_has_console_examples():
    cmds = [c for c, _ in EXAMPLES]
    assert len(cmds) >= 8
    for name in ("feasible", "tolerance", "evaluate", "squeeze", "optimize", "withstand", "motion"):
        assert any(f"grasp2f {name}" in c for c in cmds), name


@pytest.mark.parametrize("cmd, expected", EXAMPLES, ids=[c[:60] for c, _ in EXAMPLES])
def test_readme_console_example_is_real_output(outputs, cmd, expected):
    got = outputs[cmd]
    assert matches(expected, got), f"$ {cmd}\n--- README\n" + "\n".join(expected) + "\n--- actual\n" + got


def test_readme_python_example_runs_and_says_true(monkeypatch):
    """The ```python block of README.md runs as written; each line ending ``# (…)`` or ``# [[…]]`` shows its value."""
    import ast
    import re

    monkeypatch.chdir(ROOT)
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks
    checked = 0
    for block in blocks:
        ns: dict = {}
        for line in block.splitlines():
            code, _, comment = line.partition("  # ")
            exec(code, ns)  # the README's own statements, in order
            said = comment.strip()
            if said.startswith(("(", "[")) and "=" not in code.split("(")[0]:
                value = eval(code.strip(), ns)
                try:
                    want = ast.literal_eval(said)
                except (ValueError, SyntaxError):  # "[[90.0, 161.565...]]": the numbers to the digits shown
                    shown = re.findall(r"-?\d+\.\d+", said)
                    got = [float(v) for v in re.findall(r"-?\d+\.\d+(?:e-?\d+)?", repr(value))]
                    assert len(shown) == len(got) and all(
                        abs(g - float(w)) <= 10.0 ** -len(w.split(".")[1]) for g, w in zip(got, shown)), \
                        (code, value, said)
                else:
                    assert value == want, (code, value, said)
                checked += 1
    assert checked >= 4


def _commands() -> list[str]:
    from grasp2f.cli import app

    return [c.name or c.callback.__name__.rstrip("_").replace("_", "-") for c in app.registered_commands
            if c.callback is not None]


@pytest.mark.parametrize("name", _commands())
def test_every_command_has_help_and_is_documented(name):
    from typer.testing import CliRunner

    from grasp2f.cli import app

    r = CliRunner().invoke(app, [name, "--help"])
    assert r.exit_code == 0 and f"Usage: grasp2f {name} [OPTIONS]" in r.stdout
    summary = r.stdout.split("\n\n")[1].strip()
    assert len(summary) > 20  # a sentence, not a bare name
    readme = README.read_text(encoding="utf-8")
    assert f"grasp2f {name}" in readme, f"README does not show `grasp2f {name}`"
    table = readme[readme.index("| command | answers |"):readme.index("## ", readme.index("| command | answers |"))]
    assert f"`grasp2f {name}" in table, f"`grasp2f {name}` is missing from README's command table"


def write() -> int:
    """Rewrite every console block of README.md with the real output; return how many changed."""
    text = README.read_text(encoding="utf-8")
    changed = 0

    def block(m: re.Match) -> str:
        nonlocal changed
        lines: list[str] = []
        for cmd, expected in examples(m.group(1) + m.group(2) + m.group(3)):
            got = shell(cmd)
            if matches(expected, got):
                lines += [f"$ {cmd}", *expected]
            else:
                changed += 1
                keep = expected and expected[-1].strip() == ELIDED
                new = got.splitlines()
                lines += [f"$ {cmd}", *(new[:max(1, len(expected) - 1)] + [ELIDED] if keep else new)]
        return m.group(1) + "\n".join(lines) + "\n" + m.group(3)

    README.write_text(BLOCK.sub(block, text), encoding="utf-8")
    return changed


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:] == ["--write"]:
        print(f"{write()} example(s) regenerated in {README}")
    else:
        sys.exit(pytest.main([__file__, "-q"]))
