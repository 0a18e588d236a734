"""The one body every command runs through: guard → load → compute → render.

A command parses its options, builds a ``work(spec) -> Out`` closure and calls
:func:`run`.  :func:`run` finds the configs (the default one when none is
given), loads each under :func:`~grasp2f.cli.exits.guard`, calls ``work``,
and renders the :class:`Out`: JSON (one document, or a list for several
configs), JSON Lines, CSV or rich tables; raw text (TOML, HTML) as it is; a
note on stderr once stdout is out.  The helpers shared by several commands
(option overrides, ``LO:HI[:STEP]`` ranges, progress bars, figures) live here
too, each once.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, NamedTuple

import typer

from .exits import ExitCode, error, fail, guard
from .streams import stdout_console, write_whole

__all__ = ["DEFAULT_CONFIG", "Out", "Output", "default_configs", "grasp_overrides", "overrides",
           "progress", "run", "save_figure", "squeeze_max_of", "check_image_path"]

DEFAULT_CONFIG = "grasp2f.toml"


@dataclass(frozen=True, slots=True)
class Out:
    """What one config's run produced.

    ``doc`` is its JSON document, ``tables`` makes its tables and lines (the
    :mod:`.tables` model; only when tables or CSV are asked for), ``text`` is raw
    stdout (a TOML or HTML document), ``note`` one line for stderr after the
    output, ``code`` its exit code; ``result`` the core's result object (for
    the report and for tests), never rendered.
    """

    doc: dict | None = None
    tables: Callable[[], list] | None = None
    text: str | None = None
    note: str | None = None
    code: int = ExitCode.OK
    result: Any = None

    @property
    def document(self) -> dict:
        """``doc``, which a data command's :class:`Out` always has."""
        if self.doc is None:
            raise ValueError("this output has no JSON document")
        return self.doc


class Output(NamedTuple):
    """The output format asked for on the command line (at most one of them)."""

    json: bool = False
    jsonl: bool = False
    csv: bool = False

    def check(self) -> None:
        given = [o for o, on in (("--json", self.json), ("--jsonl", self.jsonl), ("--csv", self.csv)) if on]
        if len(given) > 1:
            fail(f"{' and '.join(given)}: give one output format")


def _stdin_has_data(waiting_note: str | None = None) -> bool:
    """Whether stdin is piped or redirected and holds at least one byte; nothing is consumed.

    A terminal is never read (no wait for typing), nor a closed or missing
    stdin (``<&-``, some CI runners).  Otherwise the first byte is looked at
    and left in place for :func:`~grasp2f.config.read_toml`: ``peek`` on a
    buffered stream (the process's own stdin: a pipe, a file, ``/dev/null``),
    read-and-seek-back on a seekable one (``CliRunner``'s ``input=``).  An
    empty stdin (``< /dev/null``, ``printf ''``) has none.  A pipe with no byte
    yet is waited for, as reading it would; after a second ``waiting_note`` is
    said once on stderr.
    """
    stream = sys.stdin
    try:
        if stream is None or stream.isatty():
            return False
        raw = getattr(stream, "buffer", stream)
        peek = getattr(raw, "peek", None)
        if peek is not None:
            if waiting_note is not None and not _ready(raw, 1.0):
                error(waiting_note)
            return bool(peek(1))
        if raw.seekable():
            pos = raw.tell()
            first = raw.read(1)
            raw.seek(pos)
            return bool(first)
    except (AttributeError, OSError, ValueError):  # closed, detached or unreadable: as if absent
        return False
    return False


def _ready(raw, timeout_s: float) -> bool:
    """Whether a pipe or socket on stdin has a byte or its end within ``timeout_s`` (anything else: True)."""
    import select
    import stat

    try:
        fd = raw.fileno()
        mode = os.fstat(fd).st_mode
        if not (stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode)):
            return True
        return bool(select.select([fd], [], [], timeout_s)[0])
    except (AttributeError, OSError, ValueError):
        return True


def default_configs(given: str | Sequence[str] | None, *, stdin: bool = True) -> list[str]:
    """The CONFIG arguments, or the default: stdin when it is piped and not empty, else ./grasp2f.toml.

    A config piped on stdin (``cat my.toml | grasp2f tolerance``) is the
    user's explicit input: it wins over ./grasp2f.toml, and a note on stderr
    says the file was not read.  An empty stdin (``< /dev/null``), a closed
    one or a terminal falls back to the file; with neither, one line naming
    ``grasp2f init``, exit 2.  ``stdin=False``: stdin is taken by something
    else (a trajectory ``-``), only the file is a default.  ``-`` given twice
    is refused: standard input can be read only once.
    """
    if given:
        items = [given] if isinstance(given, str) else list(given)
        if items.count("-") > 1:
            fail(f"CONFIG: - given {items.count('-')} times (standard input can be read only once)")
        return items
    here = os.path.isfile(DEFAULT_CONFIG)
    waiting = (f"note: waiting for the config on stdin (a pipe); ./{DEFAULT_CONFIG} is read only when stdin "
               "is empty (end the input, or redirect < /dev/null)") if here else None
    if stdin and _stdin_has_data(waiting):
        if here:
            error(f"note: the config is read from stdin; ./{DEFAULT_CONFIG} was not read")
        return ["-"]
    if here:
        return [DEFAULT_CONFIG]
    fail(f"no CONFIG given and no ./{DEFAULT_CONFIG} here (create one with grasp2f init)")


def run(configs: Sequence[Any] | None, work: Callable[[Any], Out], output: Output | None = None, *,
        opts: tuple[dict, dict] = ({}, {}), load: bool = True, prepare: Callable[[], None] | None = None) -> None:
    """Run ``work`` on every config and render what it returns; exit with the worst code seen.

    Parameters
    ----------
    configs
        The CONFIG arguments (``None`` or empty: :func:`default_configs`); with
        ``load=False`` the items themselves are passed to ``work`` as given.
    work
        ``work(spec) -> Out`` for one loaded :class:`~grasp2f.config.Spec`.
    output
        The output format.
    opts
        ``(overrides, option_of)`` from :func:`overrides`: values set by options,
        and which option set each field (named in error messages).
    prepare
        Checks of the command line made once, before any config is read.

    A bad config is reported and the others still run.  The exit code is 2 if
    any config was bad input, 1 for an internal error, else the largest code
    ``work`` returned (3 for a failed ``--check``).
    """
    over, names = opts
    output = output or Output()
    output.check()
    if prepare is not None:
        with guard(names):
            prepare()
    items = default_configs(configs) if load else list(configs or [None])
    codes: list[int] = []
    docs: list[dict] = []
    tables: list[tuple[str, list]] = []  # --csv: every config's tables, one long table at the end
    notes: list[str] = []  # with --json the document comes last: its notes ("ok: …") after it
    for item in items:
        try:
            with guard(names):
                if load:
                    from ..config import load_config

                    item = load_config(item, over)
                    _warn(item)
                out = work(item)
            with guard(names):
                title = getattr(item, "source", None) if load and len(items) > 1 and not output.csv else None
                _render(out, output, docs, title)
                if output.csv and out.text is None and out.tables is not None:
                    from ..errors import printable

                    tables.append((printable(str(getattr(item, "source", ""))), out.tables()))
                if out.note and ((output.json and out.doc is not None) or (output.csv and out.tables is not None)):
                    notes.append(out.note)
                elif out.note:
                    sys.stdout.flush()  # the note ("wrote …", "ok: …") only once the output is out
                    error(out.note)
        except typer.Exit as exc:
            codes.append(exc.exit_code)
            continue
        codes.append(out.code)
    if (output.json and docs) or (output.csv and tables):
        with guard(names):
            if output.json:
                _emit_json(docs[0] if len(items) == 1 else docs)
            else:
                _emit_csv(tables)
            sys.stdout.flush()
        for note in notes:
            error(note)
    worst = worst_code(codes)
    if worst != ExitCode.OK:
        raise typer.Exit(worst)


def _warn(spec) -> None:
    """One ``warning: FILE: FIELD: MESSAGE`` line on stderr per value that looks like the wrong unit."""
    from ..errors import printable

    for w in getattr(spec, "warnings", ()):
        error(f"warning: {printable(spec.source)}: {w.field}: {w.message}")


def worst_code(codes: Sequence[int]) -> int:
    """The exit code of a run over several configs: 2 if any was bad input, else 1 for an internal error,
    else the largest (3 for a failed ``--check``), whatever their order."""
    for code in (ExitCode.BAD_INPUT, ExitCode.INTERNAL):
        if code in codes:
            return code
    return max(codes, default=ExitCode.OK)


def _render(out: Out, output: Output, docs: list, title: str | None) -> None:
    import json

    if out.text is not None:
        sys.stdout.write(out.text)
    elif out.doc is not None and output.jsonl:
        write_whole(json.dumps(out.doc, ensure_ascii=False, allow_nan=False, separators=(",", ":")) + "\n")
    elif out.doc is not None and output.json:
        docs.append(out.doc)
    elif out.tables is not None and output.csv:
        pass  # one long table of every config, written by run() at the end
    elif out.tables is not None:
        if title is not None:
            from rich.text import Text

            from ..errors import printable

            stdout_console().rule(Text(printable(title)))
        _emit_tables(out.tables())


def _emit_json(doc) -> None:
    from .render_json import dumps

    sys.stdout.write(dumps(doc) + "\n")


def _emit_tables(items) -> None:
    """Print the tables and lines of ``items`` (:mod:`.render_table`)."""
    from .render_table import emit

    emit(items)


def _emit_csv(runs) -> None:
    """Every table of every config as one long CSV table (:func:`.tables.csv_table`): one header, then rows."""
    import csv

    from .tables import csv_table

    w = csv.writer(sys.stdout, lineterminator="\n")
    for row in csv_table(runs):
        w.writerow(row)


def overrides(*pairs: tuple[str, str, str, Any]) -> tuple[dict, dict]:
    """``(section, key, option, value)`` pairs → (nested config overrides, field → option); ``None`` values skipped."""
    over: dict = {}
    names: dict = {}
    for section, key, option, value in pairs:
        if value is None:
            continue
        over.setdefault(section, {})[key] = value
        names[f"{section}.{key}"] = option
    return over, names


def grasp_overrides(angle=None, squeeze=None, load_angle=None, moment=None, *more) -> tuple[dict, dict]:
    """The overrides of the options the grasp commands share (``--angle``, ``--squeeze``, ``--load-angle``,
    ``--moment``), plus ``more`` pairs."""
    return overrides(("grasp", "angle_deg", "--angle", angle), ("grasp", "squeeze", "--squeeze", squeeze),
                     ("load", "angle_deg", "--load-angle", load_angle), ("load", "moment", "--moment", moment),
                     *more)


def squeeze_max_of(spec, value: float | None, default: float) -> float:
    """``--squeeze-max`` in λ' (an SI config's value is in newtons), or ``default``."""
    from ..errors import ModelError

    if value is None:
        return default
    if not (value >= 0 and value < float("inf")):
        raise ModelError(f"--squeeze-max: must be a finite number ≥ 0 (got {value})")
    return value / spec.force_N(1.0) if spec.is_si else value


@contextmanager
def progress(label: str, delay_s: float = 1.0) -> Iterator[Callable[[int, int | None], None] | None]:
    """A ``callback(done, total)`` drawing a transient rich progress bar on stderr.

    Yields ``None`` (no bar, no cost) when stderr is not a terminal; on a
    terminal the bar appears only once the work has taken ``delay_s`` seconds.
    """
    import time

    if not sys.stderr.isatty():
        yield None
        return
    from rich.progress import Progress

    from .streams import stderr_console

    start = time.monotonic()
    state: dict = {"bar": None, "task": None}

    def cb(done: int, total: int | None) -> None:
        if state["bar"] is None and time.monotonic() - start > delay_s:
            bar = state["bar"] = Progress(console=stderr_console(), transient=True)
            bar.start()
            state["task"] = bar.add_task(label, total=total)
        if state["bar"] is not None:
            state["bar"].update(state["task"], completed=done, total=total)

    try:
        yield cb
    finally:
        if state["bar"] is not None:
            state["bar"].stop()


IMAGE_SUFFIXES = (".png", ".svg", ".pdf")


def check_image_path(path, option: str, stem: str) -> None:
    """Refuse an image path the figure cannot be written to, before any work is done.

    A folder is answered with a file name in it (``stem`` and the suffix given, or .png).
    """
    from ..errors import ModelError
    from ..files import check_output_path

    check_output_path(path, option, stem + (path.suffix or ".png"))
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise ModelError(f"{option}: {path}: the suffix must be .png, .svg or .pdf")


def save_figure(make: Callable[[Any], Any], path, dpi: int, option: str) -> str:
    """Draw ``make(plots_module)`` and save it to ``path``; returns the "wrote …" note.

    matplotlib is imported here, only when a figure is drawn (the [plot] extra).
    """
    import importlib

    from ..errors import ModelError

    try:
        plots = importlib.import_module("grasp2f.cli.plots")
    except ImportError:
        raise ModelError(f"{option} needs matplotlib: pip install 'grasp2f[plot]'") from None
    fig = make(plots)
    try:
        plots.save_figure(fig, str(path), dpi)
    except OSError as exc:
        raise ModelError(f"{option}: {path}: cannot write: {exc.strerror or exc}") from None
    return f"wrote {path}"
