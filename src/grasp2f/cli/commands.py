"""Command line: parse, call the core, render.  Nothing else lives here.

Exit codes (:class:`ExitCode`): 0 success, 1 internal error or an unusable
standard stream (stdout full or closed, stdin closed), 2 bad input (unreadable
file, invalid TOML, a value out of range, a bad option or option value),
3 ``withstand --check`` failed, 130 interrupted (Ctrl-C).  A closed pipe on
stdout (``| head``) ends the command quietly with exit 0.
stdout carries only data (tables or JSON); diagnostics go to stderr, one line
each, with control characters escaped (:func:`grasp2f.errors.printable`).

Every run goes through :meth:`_Grasp2fGroup.main` (the console script, ``python
-m grasp2f`` and ``CliRunner`` alike): it turns click's usage errors into one
``error: --option: …`` line, write failures on stdout into one line (or
silence, for a broken pipe), and Ctrl-C into exit 130.
"""

from __future__ import annotations

import errno
import math
import os
import re
import sys
from contextlib import contextmanager
from enum import IntEnum, StrEnum
from pathlib import Path
from typing import Annotated

# pydantic scans every installed distribution for plugins on first use
# (~15 ms of start-up); grasp2f uses none.  Only the command-line process opts
# out, before anything imports pydantic; a library user's process is untouched.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
# One BLAS thread: grasp2f's arrays are small enough that a thread pool only costs
# start-up (tens of ms for OpenBLAS on a loaded machine).  Set before numpy is
# imported, and only where the user has not chosen a value.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import typer  # noqa: E402 (after the environment above, which numpy and pydantic read on import)
from typer.core import TyperGroup  # noqa: E402

from .. import __version__  # noqa: E402


class ExitCode(IntEnum):
    """Process exit codes of every grasp2f command."""

    OK = 0
    INTERNAL = 1  # also: stdout cannot be written (full, closed) or stdin is closed
    BAD_INPUT = 2
    CHECK_FAILED = 3  # `withstand --check`: the grasp does not hold for the whole box
    INTERRUPTED = 130  # Ctrl-C (SIGINT), the shell's 128 + 2


class _OutputFailed(BaseException):
    """stdout could not be written; ends the run wherever it happens.

    A ``BaseException`` (like ``KeyboardInterrupt``) so that no ``except
    Exception`` on the way — ours, rich's or click's — turns it into an
    internal error or swallows it.
    """

    def __init__(self, error: OSError):
        super().__init__(error)
        self.error = error


class _ClosedStdout:
    """Stands in for ``sys.stdout`` when the process started with fd 1 closed (``>&-``)."""

    encoding = "utf-8"
    errors = "strict"

    def write(self, text):
        if not isinstance(text, str):
            raise TypeError("write() argument must be str")
        if text:
            raise OSError(errno.EBADF, "stdout is closed")
        return 0

    def flush(self):
        pass

    def isatty(self):
        return False

    def fileno(self):
        import io

        raise io.UnsupportedOperation("stdout is closed")


class _GuardedStdout:
    """``sys.stdout`` during a run: an ``OSError`` on write or flush becomes :class:`_OutputFailed`."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise _OutputFailed(exc) from None

    def writelines(self, lines):
        for line in lines:
            self.write(line)

    def flush(self):
        try:
            self._stream.flush()
        except OSError as exc:
            raise _OutputFailed(exc) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _mute(stream) -> None:
    """Point ``stream``'s file descriptor at /dev/null.

    After a failed write the buffer still holds data, and the interpreter
    flushes it at exit; with fd 1 on /dev/null that flush succeeds instead of
    printing "Exception ignored … BrokenPipeError" (the Python docs' "Note on
    SIGPIPE").  Streams without a descriptor (CliRunner's) are left alone.
    """
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def _output_failed(stream, exc: OSError) -> int:
    _mute(stream)
    if exc.errno == errno.EPIPE:
        # The reader went away (`| head -1`): the user asked for less output, nothing
        # failed.  End quietly with 0, as ripgrep does (git dies of SIGPIPE, 141);
        # with `set -o pipefail` a pipeline into `head` then still succeeds.
        return ExitCode.OK
    _error(f"error: cannot write output: {exc.strerror or exc}")
    return ExitCode.INTERNAL


def _run(group, args, prog_name, complete_var, extra) -> int:
    """Run one command line; return its exit code.  Nothing escapes but SystemExit."""
    from typer._click.exceptions import NoArgsIsHelpError, UsageError

    saved = sys.stdout
    sys.stdout = _GuardedStdout(saved if saved is not None else _ClosedStdout())
    try:
        try:
            group._main_shell_completion(extra, prog_name, complete_var)
            try:
                with group.make_context(prog_name, list(args), **extra) as ctx:
                    group.invoke(ctx)
                code: int = ExitCode.OK
            except typer.Exit as exc:
                code = exc.exit_code
            sys.stdout.flush()  # here, not at interpreter exit, so a write error is ours to report
            return code
        except NoArgsIsHelpError as exc:  # bare `grasp2f`: the help, on stderr
            exc.show()
            return exc.exit_code
        except UsageError as exc:
            try:
                msg = _usage_message(exc)
            except Exception:
                msg = f"error: {exc.format_message()}"
            _error(msg)
            return ExitCode.BAD_INPUT
        except _OutputFailed as exc:
            return _output_failed(saved, exc.error)
        except OSError as exc:  # outside the commands' guards only output is done (click writing help bytes)
            return _output_failed(saved, exc)
        except (KeyboardInterrupt, typer.Abort):
            _error("interrupted")
            try:
                sys.stdout.flush()  # hand on the complete lines already written
            except _OutputFailed:
                _mute(saved)
            return ExitCode.INTERRUPTED
    finally:
        sys.stdout = saved


def _plain_arguments(command) -> None:
    """Arguments shown as their metavar alone: ``CONFIG...`` in help, not ``CONFIG... <list[str]>``,
    and ``[CONFIG]...`` in the usage line, not ``{CONFIG...}...``."""
    for param in getattr(command, "params", ()):
        if getattr(param, "param_type_name", "") != "argument":
            continue
        name = param.metavar or param.name.upper()
        param.display_type_rich = lambda ctx: None
        param._usage_display_name = lambda name=name: name


class _Grasp2fGroup(TyperGroup):
    """The application's click group, with one exit path for every command (:func:`_run`)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        for command in self.commands.values():
            _plain_arguments(command)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, windows_expand_args=True,
             **extra):
        code = _run(self, sys.argv[1:] if args is None else args, prog_name or "grasp2f", complete_var, extra)
        if standalone_mode:
            sys.exit(code)
        return code


def _option_name(param) -> str:
    if param is None:
        return "value"
    opts = [o for o in getattr(param, "opts", []) if o.startswith("-")]
    if opts:
        return max(opts, key=len)
    return param.metavar or (param.name or "value").upper()


def _bad_value(exc) -> str:
    """What is wrong with a rejected option value, in the config error format."""
    import difflib
    import re

    cause = exc.__cause__
    errs = cause.errors() if hasattr(cause, "errors") else []
    if not errs:
        return exc.message.rstrip(".")
    e = errs[0]
    typ, got, ctx = e["type"], e.get("input"), e.get("ctx") or {}
    if isinstance(got, str) and len(got) > 40:  # a 400-digit value is not repeated back in full
        got = f"{got[:20]}… ({len(got)} characters)"
    bound = {"greater_than_equal": ("≥", "ge"), "less_than_equal": ("≤", "le"),
             "greater_than": (">", "gt"), "less_than": ("<", "lt")}
    if typ in ("float_parsing", "float_type", "decimal_parsing"):
        return f"'{got}' is not a number"
    if typ in ("int_parsing", "int_type", "int_from_float", "int_parsing_size"):
        return f"'{got}' is not a whole number"
    if typ in ("bool_parsing", "bool_type"):
        return f"'{got}' is not true or false"
    if typ == "finite_number" or (typ in bound and str(got).strip().lower().lstrip("+-") == "nan"):
        return f"must be a finite number (got {got})"
    if typ in bound:
        sign, key = bound[typ]
        limit = ctx[key]
        limit = str(int(limit)) if float(limit).is_integer() and abs(limit) < 1e16 else f"{limit:g}"
        return f"must be {sign} {limit} (got {got})"
    m = re.search(r"is not one of (.*)\.$", e.get("msg", ""))
    if m:
        choices = [c.strip().strip("'") for c in m.group(1).split(",")]
        near = difflib.get_close_matches(str(got), choices, n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        return f"'{got}' is not one of {', '.join(choices)}{hint}"
    return f"{e.get('msg', 'invalid').removeprefix('Value error, ').rstrip('.')} (got '{got}')"


def _usage_message(exc) -> str:
    """One ``error: …`` line for a click usage error (bad option, value, command)."""
    import re

    from typer._click.exceptions import BadOptionUsage, BadParameter, MissingParameter, NoSuchOption

    ctx = exc.ctx
    where = f"see `{ctx.command_path} --help`" if ctx is not None else "see `grasp2f --help`"
    if isinstance(exc, NoSuchOption):
        near = sorted(exc.possibilities or ())
        hint = f"did you mean {' or '.join(near)}?" if near else where
        cmd = f" for `{ctx.command_path}`" if ctx is not None else ""
        return f"error: {exc.option_name}: no such option{cmd} ({hint})"
    if isinstance(exc, BadOptionUsage):
        msg = exc.message
        if "requires an argument" in msg:
            msg = "needs a value"
        elif "does not take a value" in msg:
            msg = "takes no value"
        return f"error: {exc.option_name}: {msg.rstrip('.')}"
    if isinstance(exc, MissingParameter):
        kind = "option" if getattr(exc.param, "param_type_name", "") == "option" else "argument"
        return f"error: {_option_name(exc.param)}: required {kind} missing ({where})"
    if isinstance(exc, BadParameter):
        return f"error: {_option_name(exc.param)}: {_bad_value(exc)}"
    m = re.match(r"No such command '(.*)'\.(?: Did you mean (.*)\?)?", exc.message, re.S)
    if m:
        hint = f"did you mean {m.group(2)}?" if m.group(2) else where
        return f"error: '{m.group(1)}': no such command ({hint})"
    return f"error: {exc.format_message().rstrip('.')} ({where})"


class Vary(StrEnum):
    alpha = "alpha"
    force = "force"
    moment = "moment"
    all = "all"


app = typer.Typer(
    name="grasp2f",
    cls=_Grasp2fGroup,
    help="Exact feasibility and load-tolerance bands for two-fingered planar grasps of a cylinder "
    "(Whalen 1988). Tables for people, --json for pipelines, --csv for spreadsheets. With no CONFIG, "
    "every command reads ./grasp2f.toml (or standard input when it is a pipe).",
    no_args_is_help=True,
    add_completion=True,
    rich_markup_mode=None,  # help is plain text: "[grasp] angle_deg" stays as written
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_state = {"traceback": False}

DEFAULT_CONFIG = "grasp2f.toml"

ConfigArg = Annotated[str | None, typer.Argument(
    metavar="[CONFIG]", show_default=False,
    help="TOML config file, or - to read it from stdin (default: ./grasp2f.toml, or stdin when it is a pipe).")]
ConfigsArg = Annotated[list[str] | None, typer.Argument(
    metavar="[CONFIG]...", show_default=False,
    help="TOML config file(s); - reads one from stdin (default: ./grasp2f.toml, or stdin when it is a pipe).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON (stdout only) instead of tables.")]
JsonlOpt = Annotated[bool, typer.Option(
    "--jsonl", help="One compact JSON object per config per line, streamed as each finishes.")]
CsvOpt = Annotated[bool, typer.Option(
    "--csv", help="Print the tables as CSV (one block per table, a blank line between) for spreadsheets.")]
AngleOpt = Annotated[float | None, typer.Option(
    "--angle", metavar="DEG", help="Grasp angle θ in degrees (overrides [grasp] angle_deg).")]
SqueezeOpt = Annotated[float | None, typer.Option(
    "--squeeze", metavar="λ'", help="Squeeze λ' (N in SI configs), overrides [grasp] squeeze.")]
LoadAngleOpt = Annotated[float | None, typer.Option(
    "--load-angle", metavar="DEG", help="Nominal load direction α in degrees (overrides [load] angle_deg).")]
MomentOpt = Annotated[float | None, typer.Option(
    "--moment", metavar="M*", help="Nominal load moment M* (N·m in SI configs), overrides [load] moment.")]
SqueezeMaxOpt = Annotated[float | None, typer.Option(
    "--squeeze-max", metavar="λ'", help="Largest squeeze λ' the controller may use (N in SI configs).")]


def _stdout():
    from rich.console import Console

    # a pipe or file has no width: do not wrap tables at rich's default 80, but cap them
    width = None if sys.stdout.isatty() or os.environ.get("COLUMNS") else 120
    return Console(highlight=False, no_color=bool(os.environ.get("NO_COLOR")) or None, width=width)


def _stderr():
    from rich.console import Console

    return Console(stderr=True, highlight=False, no_color=bool(os.environ.get("NO_COLOR")) or None)


def _error(msg: str) -> None:
    """Write one diagnostic line to stderr: the one place every message goes through.

    Control characters (a newline or ESC in a file name, an option value) are
    escaped, so each problem is exactly one inert line; the write is plain, never
    wrapped or styled.  A stderr that cannot be written is given up on silently.
    """
    from ..errors import printable

    try:
        sys.stderr.write(printable(msg.rstrip("\n")) + "\n")
        sys.stderr.flush()
    except (OSError, AttributeError, ValueError):
        pass


def _fail(msg: str) -> None:
    """Report a bad command line (``msg`` without the ``error:`` prefix) and exit 2."""
    _error(f"error: {msg}")
    raise typer.Exit(ExitCode.BAD_INPUT)


@contextmanager
def _guard(option_of: dict | None = None):
    """Translate core and config exceptions into messages and exit codes.

    Config problems are written by the format :class:`~grasp2f.errors.ConfigError`
    carries (``error: FILE: FIELD: MESSAGE``); a field set by an option names the option.
    """
    from ..errors import ConfigError, ModelError, StreamError

    try:
        yield
    except StreamError as exc:
        _error(f"error: {exc}")
        raise typer.Exit(ExitCode.INTERNAL) from None
    except ConfigError as exc:
        option_of = option_of or {}
        for p in exc.problems:
            if p.field in option_of:
                _error(f"error: {option_of[p.field]} ({p.field}): {p.message}")
            else:
                where = f"{exc.source}: {p.field}" if p.field else exc.source
                _error(f"error: {where}: {p.message}")
        raise typer.Exit(ExitCode.BAD_INPUT) from None
    except ModelError as exc:
        _error(f"error: {exc}")
        raise typer.Exit(ExitCode.BAD_INPUT) from None
    except (typer.Exit, typer.Abort, KeyboardInterrupt):
        raise
    except Exception as exc:
        if _state["traceback"]:
            import traceback

            traceback.print_exc()
        else:
            _error(f"error: internal error: {type(exc).__name__}: {exc} (rerun with --traceback for details)")
        raise typer.Exit(ExitCode.INTERNAL) from None


def _stdin_is_pipe() -> bool:
    import stat

    try:
        return stat.S_ISFIFO(os.fstat(sys.stdin.fileno()).st_mode)
    except (AttributeError, OSError, ValueError):
        return False


def _configs(given) -> list[str]:
    """The CONFIG arguments, or the default: ./grasp2f.toml, else stdin when it is a pipe.

    A file in the current folder wins over a pipe on stdin that may be meant
    for something else (``while read …; do grasp2f evaluate; done``); with
    neither, one line naming ``grasp2f init``, exit 2.
    """
    if given:
        return list(given) if isinstance(given, list | tuple) else [given]
    if os.path.isfile(DEFAULT_CONFIG):
        return [DEFAULT_CONFIG]
    if _stdin_is_pipe():
        return ["-"]
    _fail(f"no CONFIG given and no ./{DEFAULT_CONFIG} here (create one with grasp2f init)")
    raise AssertionError  # unreachable: _fail exits


def _load(config: str, overrides: dict):
    from ..config import load_config

    return load_config(config, overrides)


def _overrides(pairs) -> tuple[dict, dict]:
    """(section, key, option, value) → nested overrides and field → option map."""
    over: dict = {}
    names: dict = {}
    for section, key, option, value in pairs:
        if value is None:
            continue
        over.setdefault(section, {})[key] = value
        names[f"{section}.{key}"] = option
    return over, names


def _grasp_load(angle=None, squeeze=None, load_angle=None, moment=None) -> tuple[dict, dict]:
    """The overrides of the options every grasp command shares."""
    return _overrides([("grasp", "angle_deg", "--angle", angle), ("grasp", "squeeze", "--squeeze", squeeze),
                       ("load", "angle_deg", "--load-angle", load_angle), ("load", "moment", "--moment", moment)])


def _range(text: str | None, option: str, default: tuple, n: int = 2, arc: bool = False) -> tuple:
    """Parse ``LO:HI`` (or ``LO:HI:STEP`` with n=3; a single ``V`` means V:V).

    ``arc``: an angle range, counter-clockwise from LO to HI; HI < LO is the
    arc through 0° (``350:10`` is the 20° around 0°).
    """
    import math

    from ..errors import ModelError

    if text is None:
        return default
    form = "LO:HI:STEP" if n == 3 else "LO:HI"
    parts = text.split(":")
    if len(parts) == 1 and n == 2:
        parts = parts * 2
    if len(parts) != n:
        raise ModelError(f"{option}: expected {form} (got '{text}')")
    vals = []
    for name, part in zip(("LO", "HI", "STEP"), parts):
        try:
            v = float(part)
        except ValueError:
            raise ModelError(f"{option}: {name} '{part.strip()}' is not a number (in '{text}')") from None
        if not math.isfinite(v):
            raise ModelError(f"{option}: {name} must be a finite number (got {part.strip()} in '{text}')")
        vals.append(v)
    if vals[1] < vals[0] and not arc:
        raise ModelError(f"{option}: LO must not exceed HI (got '{text}')")
    if n == 3:
        if vals[2] <= 0:
            raise ModelError(f"{option}: STEP must be > 0 (got {parts[2].strip()} in '{text}')")
        count = (vals[1] - vals[0]) / vals[2]
        if not count <= 100000:
            raise ModelError(f"{option}: STEP {parts[2].strip()} gives {count:.3g} points, at most 100000 are allowed "
                             f"(use STEP ≥ {(vals[1] - vals[0]) / 100000:.3g})")
    return tuple(vals)


def _need_grasp(spec, command: str):
    from ..errors import ConfigError, ConfigProblem

    if spec.grasp_angle_deg is None:
        raise ConfigError(spec.source, [ConfigProblem(
            "grasp", f"required by `{command}`: add a [grasp] section (angle_deg, squeeze) "
                     "or pass --angle and --squeeze")])


def _write_whole(text: str) -> None:
    """Write and flush ``text`` (whole lines) with Ctrl-C held until it is out.

    Streaming commands write thousands of lines per call; a SIGINT inside the
    OS write would leave half a line on stdout.  SIGINT is blocked for the
    write and delivered right after (``KeyboardInterrupt`` at a line boundary).
    """
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _emit_json(doc) -> None:
    from .render_json import dumps

    sys.stdout.write(dumps(doc) + "\n")


def _emit_tables(items) -> None:
    """Print rich renderables; every line without trailing whitespace (styles kept on a terminal)."""
    import re

    from rich.table import Table

    con = _stdout()
    for it in items:
        if isinstance(it, Table):  # numbers and units are never broken over lines; text columns wrap
            for col in it.columns:
                col.no_wrap = col.no_wrap or col.justify == "right"
        with con.capture() as cap:
            con.print(it)
        text = cap.get()
        sys.stdout.write("\n".join(re.sub(r"[ \t]+((?:\x1b\[[0-9;]*m)*)$", r"\1", ln) for ln in text.split("\n")))


_DEGREES = re.compile(r"^-?\d+(\.\d+)?°$")


def _emit_csv(items) -> None:
    """Every rich table of ``items`` as CSV: header row, data rows, a blank line between tables.

    Cells are the table's text (units in the headers, no styling); the one-line
    summaries between tables are left out (they are in the JSON).
    """
    import csv

    from rich.table import Table
    from rich.text import Text

    def plain(cell) -> str:
        return cell.plain if isinstance(cell, Text) else str(cell)

    w = csv.writer(sys.stdout, lineterminator="\n")
    first = True
    for it in items:
        if not isinstance(it, Table):
            continue
        if not first:
            sys.stdout.write("\n")
        first = False
        heads = [plain(c.header) for c in it.columns]
        cols = [[plain(cell) for cell in c.cells] for c in it.columns]
        for j, col in enumerate(cols):  # angles: bare numbers, the degree sign moves to the header
            if any(col) and all(_DEGREES.match(cell) for cell in col if cell):
                cols[j] = [cell.removesuffix("°") for cell in col]
                heads[j] += " (°)"
        w.writerow(heads)
        for row in zip(*cols):
            w.writerow(row)


@app.callback(invoke_without_command=True)
def _main(
    ctx: typer.Context,
    traceback: Annotated[bool, typer.Option(
        "--traceback", help="Show the Python traceback of internal errors.")] = False,
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
):
    """grasp2f: where may I grasp, how hard may I squeeze, and how much load variation does it take?"""
    _state["traceback"] = traceback
    if version:
        typer.echo(f"grasp2f {__version__}")
        raise typer.Exit(ExitCode.OK)
    if ctx.invoked_subcommand is None:
        typer.echo(ctx.get_help())
        raise typer.Exit(ExitCode.OK)


class _Out:
    """What one config's run produced: its JSON document, its tables (lazily), its exit code."""

    __slots__ = ("code", "doc", "tables")

    def __init__(self, doc: dict, tables, code: int = ExitCode.OK):
        self.doc, self.tables, self.code = doc, tables, code


def _run_many(configs, over: dict, names: dict, work, json_out: bool = False, jsonl: bool = False,
              csv_out: bool = False) -> None:
    """The one body of every data command: guard → load → compute → render.

    ``work(spec) -> _Out`` runs on each config (the default one when none is
    given); a bad config is reported and the others still run.  Output is
    JSON (one document, or a list for several configs), JSON Lines, CSV or
    tables.  The exit code is the worst seen: 2 if any config was bad input,
    1 for an internal error, else the largest code ``work`` returned (3 for a
    failed ``--check``).
    """
    import json as _json

    given = sum((json_out, jsonl, csv_out))
    if given > 1:
        both = " and ".join(o for o, on in (("--json", json_out), ("--jsonl", jsonl), ("--csv", csv_out)) if on)
        _fail(f"{both}: give one output format")
    configs = _configs(configs)
    worst = ExitCode.OK
    docs = []
    for cfg in configs:
        try:
            with _guard(names):
                spec = _load(cfg, over)
                out = work(spec)
        except typer.Exit as exc:
            worst = max(worst, ExitCode(exc.exit_code))
            continue
        if out.code > worst and worst not in (ExitCode.BAD_INPUT, ExitCode.INTERNAL):
            worst = ExitCode(out.code)
        try:
            with _guard(names):
                if jsonl:
                    _write_whole(_json.dumps(out.doc, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
                                 + "\n")
                elif json_out:
                    docs.append(out.doc)
                elif csv_out:
                    _emit_csv(out.tables())
                else:
                    if len(configs) > 1:
                        from rich.text import Text

                        from ..errors import printable

                        _stdout().rule(Text(printable(spec.source)))
                    _emit_tables(out.tables())
        except typer.Exit as exc:
            worst = max(worst, ExitCode(exc.exit_code))
    if json_out and docs:
        _emit_json(docs[0] if len(configs) == 1 else docs)
    if worst != ExitCode.OK:
        raise typer.Exit(worst)


def _tables(name: str, *args):
    """A lazy call of ``render_table.<name>(*args)`` (rich is imported only for tables)."""
    def make():
        from . import render_table

        return getattr(render_table, name)(*args)

    return make


def _doc(name: str, *args) -> dict:
    from . import render_json

    return getattr(render_json, name)(*args)


@app.command()
def feasible(
    configs: ConfigsArg = None,
    squeeze: Annotated[list[float] | None, typer.Option(
        "--squeeze", "-s", metavar="λ'",
        help="Squeeze λ' to analyse (repeatable; N in SI configs); overrides [feasible] squeeze.")] = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    grid_points: Annotated[int, typer.Option(
        "--grid-points", metavar="N", min=16, max=1_000_000, help="Bracketing grid cells over (0°, 180°).")] = 3600,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """θ-ranges where each constraint holds, for each squeeze, with the binding constraint at every end."""
    over, names = _grasp_load(load_angle=load_angle, moment=moment)
    if squeeze:
        over["feasible"] = {"squeeze": list(squeeze)}
        names["feasible.squeeze"] = "--squeeze"

    def work(spec):
        from ..feasible import feasible_angles_many

        results = feasible_angles_many(spec.problem, spec.feasible_squeezes, spec.load, grid_points=grid_points)
        return _Out(_doc("feasible_doc", spec, results), _tables("feasible_tables", spec, results))

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


@app.command()
def tolerance(
    configs: ConfigsArg = None,
    vary: Annotated[Vary, typer.Option("--vary", help="Which load variable to vary.")] = Vary.all,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    adaptive: Annotated[bool, typer.Option(
        "--adaptive", help="Also give the bands when λ' may be re-chosen for each load.")] = False,
    squeeze_max: SqueezeMaxOpt = None,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """Tolerable bands of load direction α, magnitude F* and moment M* at the candidate grasp (exact)."""
    if squeeze_max is not None and not adaptive:
        _fail("--squeeze-max: only used with --adaptive (the bands at the fixed squeeze do not depend on it)")
    over, names = _grasp_load(angle, squeeze, load_angle, moment)

    def work(spec):
        from ..tolerance import VARIABLES, adaptive_tolerance, load_tolerance

        _need_grasp(spec, "tolerance")
        which = VARIABLES if vary is Vary.all else (vary.value,)
        res = load_tolerance(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load, which)
        doc = _doc("tolerance_doc", spec, res)
        if not adaptive:
            return _Out(doc, _tables("tolerance_tables", spec, res))
        lam_max = _squeeze_max(spec, squeeze_max, default=float("inf"))
        bands = adaptive_tolerance(spec.problem, spec.grasp_angle_deg, spec.load, which, squeeze_max=lam_max)
        doc["adaptive"] = _doc("adaptive_doc", spec, bands, lam_max)
        fixed, free = _tables("tolerance_tables", spec, res), _tables("adaptive_tables", spec, bands, lam_max)
        return _Out(doc, lambda: fixed() + free())

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


@app.command()
def evaluate(
    configs: ConfigsArg = None,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    force_ratio: Annotated[float | None, typer.Option(
        "--force-ratio", metavar="F*", help="Load magnitude F* = F/F_nom to evaluate at (default 1).")] = None,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """The whole state of one grasp: joint angles, contact forces, friction angles, torques, margins, quality."""
    over, names = _grasp_load(angle, squeeze, load_angle, moment)

    def work(spec):
        from ..errors import ModelError
        from ..evaluate import evaluate as _evaluate
        from ..quality import grasp_quality

        _need_grasp(spec, "evaluate")
        f = 1.0 if force_ratio is None else force_ratio
        if not (f >= 0 and f < float("inf")):
            raise ModelError(f"--force-ratio: must be a finite number ≥ 0 (got {force_ratio})")
        args = (spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load.angle_deg, f, spec.load.moment)
        ev, quality = _evaluate(*args), grasp_quality(*args)
        return _Out(_doc("evaluate_doc", spec, ev, spec.problem, quality),
                    _tables("evaluate_tables", spec, ev, spec.problem, quality))

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


def _squeeze_max(spec, value, default):
    from ..errors import ModelError

    if value is None:
        return default
    if not (value >= 0 and value < float("inf")):
        raise ModelError(f"--squeeze-max: must be a finite number ≥ 0 (got {value})")
    return value / (spec.force_scale or 1.0)


@app.command()
def squeeze(
    configs: ConfigsArg = None,
    angle: AngleOpt = None,
    angles: Annotated[str | None, typer.Option(
        "--angles", metavar="LO:HI:STEP", help="Sweep grasp angles θ (degrees) instead of one.")] = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    squeeze_max: SqueezeMaxOpt = None,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """How hard may I squeeze? The exact interval [λ'min, λ'max] at θ, with the binding constraints."""
    if angle is not None and angles is not None:
        _fail("--angle and --angles: give one of them (one grasp angle, or a sweep of angles)")
    over, names = _grasp_load(angle=angle, load_angle=load_angle, moment=moment)

    def work(spec):
        from ..errors import ConfigError, ConfigProblem, ModelError
        from ..squeeze import squeeze_interval

        lam_max = _squeeze_max(spec, squeeze_max, default=float("inf"))
        if angles is not None:
            lo, hi, step = _range(angles, "--angles", (), n=3)
            from ..problem import THETA_EDGE_DEG

            if not (THETA_EDGE_DEG <= lo and hi <= 180.0 - THETA_EDGE_DEG):
                raise ModelError(f"--angles: θ must stay inside [{THETA_EDGE_DEG:g}°, 180° − {THETA_EDGE_DEG:g}°] "
                                 f"(got {angles!r})")
            n = math.floor((hi - lo) / step + 1e-9) + 1
            thetas = [min(lo + k * step, hi) for k in range(n)]  # never past HI (rounding of k·STEP)
        elif spec.grasp_angle_deg is None:
            raise ConfigError(spec.source, [ConfigProblem(
                "grasp.angle_deg", "required by `squeeze`: add [grasp] angle_deg or pass --angle or --angles")])
        else:
            thetas = [spec.grasp_angle_deg]
        items = [squeeze_interval(spec.problem, float(t), spec.load, squeeze_max=lam_max) for t in thetas]
        sweep = angles is not None
        return _Out(_doc("squeeze_doc", spec, items, lam_max, sweep),
                    _tables("squeeze_tables", spec, items, sweep or csv_out))  # CSV: always the table

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


@app.command()
def envelope(
    configs: ConfigsArg = None,
    step: Annotated[float, typer.Option(
        "--step", metavar="DEG", help="Load direction step α in degrees.", min=0.01, max=360)] = 15.0,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    moment: MomentOpt = None,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """Load capacity envelope: the exact tolerable F* band for each load direction α."""
    over, names = _grasp_load(angle, squeeze, moment=moment)

    def work(spec):
        from ..tolerance import load_envelope

        _need_grasp(spec, "envelope")
        dirs = load_envelope(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, step_deg=step,
                             moment=spec.load.moment)
        g = (spec, spec.grasp_angle_deg, spec.grasp_squeeze)
        return _Out(_doc("envelope_doc", *g, step, dirs), _tables("envelope_tables", *g, dirs))

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


@app.command()
def withstand(
    configs: ConfigsArg = None,
    alpha: Annotated[str | None, typer.Option(
        "--alpha", metavar="LO:HI",
        help="Load directions α, degrees, counter-clockwise from LO to HI (350:10 is the arc through 0°).")] = None,
    force: Annotated[str | None, typer.Option("--force", metavar="LO:HI", help="Load magnitudes F*.")] = None,
    moment_range: Annotated[str | None, typer.Option(
        "--moment", metavar="LO:HI", help="Load moments M* (N·m in SI configs).")] = None,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    check_: Annotated[bool, typer.Option("--check", help="Exit 3 when the grasp fails somewhere in the box.")] = False,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """Does the grasp hold for every load in the box at once? Exact worst case, no sampling.

    With no --alpha, --force or --moment the box is the nominal load alone (a note on stderr says so).
    """
    over, names = _grasp_load(angle, squeeze)

    def work(spec):
        from ..withstand import withstand as _withstand

        _need_grasp(spec, "withstand")
        a = _range(alpha, "--alpha", (spec.load.angle_deg, spec.load.angle_deg), arc=True)
        f = _range(force, "--force", (1.0, 1.0))
        m = _range(moment_range, "--moment", (spec.load.moment, spec.load.moment))
        if moment_range is not None and spec.is_si:
            m = tuple(v / (spec.problem.radius * spec.force_scale) for v in m)
        res = _withstand(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, a, f, m)
        if alpha is None and force is None and moment_range is None:
            _error("note: no --alpha, --force or --moment given: checking the nominal load only")
        code = ExitCode.CHECK_FAILED if check_ and not res.holds else ExitCode.OK
        return _Out(_doc("withstand_doc", spec, res), _tables("withstand_tables", spec, res), code)

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


@app.command()
def optimize(
    configs: ConfigsArg = None,
    index: Annotated[str | None, typer.Option(
        "--index", help="disturbance_radius (default), epsilon_l1, alpha_band, force_band or moment_band.")] = None,
    squeeze_max: SqueezeMaxOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    json_out: JsonOpt = False,
    jsonl: JsonlOpt = False,
    csv_out: CsvOpt = False,
):
    """Choose the grasp: maximise a quality index over θ and λ' (global grid, then local refinement)."""
    over, names = _grasp_load(load_angle=load_angle, moment=moment)
    if index is not None:
        over["optimize"] = {"index": index}
        names["optimize.index"] = "--index"

    def work(spec):
        from ..optimize import optimize as _optimize

        lam_max = _squeeze_max(spec, squeeze_max, default=spec.optimize_squeeze_max)
        res = _with_progress(lambda cb: _optimize(spec.problem, spec.optimize_index, spec.load,
                                                  squeeze_max=lam_max, progress=cb))
        return _Out(_doc("optimize_doc", spec, res), _tables("optimize_tables", spec, res))

    _run_many(configs, over, names, work, json_out, jsonl, csv_out)


def _with_progress(run):
    """Run ``run(callback)``; show a rich progress bar on a terminal's stderr after one second."""
    import time

    if not sys.stderr.isatty():
        return run(None)
    from rich.progress import Progress

    start = time.monotonic()
    state: dict = {"bar": None, "task": None}

    def cb(done, total):
        if state["bar"] is None and time.monotonic() - start > 1.0:
            bar = state["bar"] = Progress(console=_stderr(), transient=True)
            bar.start()
            state["task"] = bar.add_task("searching", total=total)
        if state["bar"] is not None:
            state["bar"].update(state["task"], completed=done)

    try:
        return run(cb)
    finally:
        if state["bar"] is not None:
            state["bar"].stop()


@app.command()
def sweep(
    config: ConfigArg = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="KEY=LO:HI:STEP|V1,V2",
        help="A config key and its values (repeatable); the grid is their product.")] = None,
    command: Annotated[str, typer.Option("--command", help="evaluate, squeeze, tolerance or feasible.")] = "evaluate",
    chunk: Annotated[int, typer.Option("--chunk", metavar="N", min=1, max=10**7,
                                       help="Points per vectorised batch.")] = 65536,
):
    """Run a command over a grid of config overrides; stream JSONL (one object per point)."""
    if not set_:
        _fail("--set: required option missing (see `grasp2f sweep --help`)")
    assert set_ is not None
    (cfg,) = _configs(config)
    with _guard():
        from .sweep import parse_set, sweep_jsonl

        sets = [parse_set(t) for t in set_]
        head = {"schema": "grasp2f.sweep/1", "command": command}
        bar = None
        if sys.stderr.isatty():
            from rich.progress import Progress

            bar = Progress(console=_stderr(), transient=True)
            task = bar.add_task("sweep", total=None)
            bar.start()
        try:
            cb = (lambda d, t: bar.update(task, completed=d, total=t)) if bar else None
            for text in sweep_jsonl(cfg, sets, command, head=head, chunk=chunk, progress=cb):
                _write_whole(text)
        finally:
            if bar is not None:
                bar.stop()
        sys.stdout.flush()


from ..names import PLOT_KINDS  # noqa: E402  (the one list, dependency-free)


@app.command()
def plot(
    config: Annotated[str | None, typer.Argument(
        metavar="[CONFIG]", show_default=False,
        help="TOML config file, or - for stdin (default: ./grasp2f.toml).")] = None,
    kind: Annotated[str | None, typer.Argument(
        metavar="KIND", show_default=False,
        help="friction, normal, torque, alpha, force, moment, grasp, envelope or quality.")] = None,
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", metavar="FILE", help="Image file; format from the suffix (.png, .svg, .pdf).")] = None,
    squeeze: Annotated[list[float] | None, typer.Option(
        "--squeeze", "-s", metavar="λ'",
        help="Squeeze λ' of a curve family (repeatable); default [feasible] squeeze.")] = None,
    angle: AngleOpt = None,
    dpi: Annotated[int, typer.Option("--dpi", metavar="N", min=20, max=1200, help="Raster resolution.")] = 150,
    size: Annotated[str, typer.Option("--size", metavar="W,H", help="Figure size in inches.")] = "10,5",
    title: Annotated[str | None, typer.Option("--title", help="Figure title.")] = None,
):
    """Draw the thesis's figures from the exact core (needs the [plot] extra: matplotlib)."""
    if kind is None and config is not None and config in PLOT_KINDS and not os.path.exists(config):
        config, kind = None, config  # `grasp2f plot friction -o f.png` in a folder with grasp2f.toml
    if kind is None:
        _fail("KIND: required argument missing (see `grasp2f plot --help`)")
    if output is None:
        _fail("--output: required option missing (see `grasp2f plot --help`)")
    assert kind is not None
    assert output is not None
    (config,) = _configs(config)
    over, names = _overrides([("grasp", "angle_deg", "--angle", angle),
                              ("feasible", "squeeze", "--squeeze", list(squeeze) if squeeze else None)])
    with _guard(names):
        from ..errors import ModelError

        if kind not in PLOT_KINDS:
            raise ModelError(f"KIND: unknown plot kind {kind!r}; allowed: {', '.join(PLOT_KINDS)}")
        _check_output(output, kind)
        if output.suffix.lower() not in (".png", ".svg", ".pdf"):
            raise ModelError(f"--output: {output}: the suffix must be .png, .svg or .pdf")
        try:
            w, h = (float(v) for v in size.split(","))
        except ValueError:
            raise ModelError(f"--size: expected W,H in inches, e.g. 10,5 (got '{size}')") from None
        if not (0.5 <= w <= 100 and 0.5 <= h <= 100):
            raise ModelError(f"--size: W and H must be between 0.5 and 100 inches (got '{size}')")
        if output.suffix.lower() == ".png" and max(w, h) * dpi >= 2**16:
            raise ModelError(f"--size {size} at --dpi {dpi} is {w * dpi:.0f}×{h * dpi:.0f} pixels; "
                             "a PNG side must be under 65536 pixels")
        spec = _load(config, over)
        if kind in ("alpha", "force", "moment", "grasp", "envelope"):
            _need_grasp(spec, f"plot {kind}")
        try:
            import importlib

            plots = importlib.import_module("grasp2f.cli.plots")
        except ImportError:
            raise ModelError("plotting needs matplotlib: pip install 'grasp2f[plot]'") from None
        try:
            fig = plots.make_figure(spec, kind, spec.feasible_squeezes, (w, h), title)
            plots.save_figure(fig, str(output), dpi)
        except OSError as exc:
            raise ModelError(f"--output: {output}: cannot write: {exc.strerror or exc}") from None
        except ValueError as exc:  # matplotlib parses $…$ mathtext only when it draws
            if title is None or "$" not in title:
                raise
            lines = [ln for ln in str(exc).splitlines() if ln.strip()]
            why = lines[-1].split(": ", 1)[-1] if lines else "invalid mathtext"
            raise ModelError(f"--title: matplotlib cannot typeset '{title}': {why}") from None
        _error(f"wrote {output}")



@app.command()
def check(config: ConfigArg = None, json_out: JsonOpt = False):
    """Validate CONFIG and print it resolved to the normalised form (TOML, or --json)."""
    (config,) = _configs(config)
    with _guard():
        spec = _load(config, {})
        doc = spec.normalized_dict()
        if json_out:
            from .render_json import CHECK_SCHEMA

            _emit_json({"schema": CHECK_SCHEMA, "source": spec.source, "valid": True,
                        "units": spec.system, "force_scale_N": spec.force_scale, "config": doc})
        else:
            import tomli_w

            sys.stdout.write(tomli_w.dumps(doc))
        sys.stdout.flush()  # "ok" only once the output is out
        _error(f"ok: {spec.source} is valid")


@app.command()
def init(
    path: Annotated[Path, typer.Argument(metavar="[FILE]", help="File to write; - prints it on stdout.")] = Path(
        "grasp2f.toml"),
    si: Annotated[bool, typer.Option(
        "--si", help="Write an SI gripper example instead of the thesis example.")] = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
):
    """Write a complete, valid starting config (the thesis example, or --si)."""
    with _guard():
        import tomli_w

        from ..config import parse_config, si_example, thesis_example

        doc = si_example() if si else thesis_example()
        parse_config(doc, "<template>")  # the template itself must validate
        header = ("# grasp2f configuration (" + ("SI units: m, N, N·m" if si else
                  "normalised form of Whalen 1988, Table 4.1") + ").\n"
                  "# Every key, its unit and its range: `grasp2f schema` (JSON Schema, a description per key);\n"
                  "# validate with `grasp2f check FILE`; options: `grasp2f COMMAND --help`.\n\n")
        if str(path) == "-":
            sys.stdout.write(header + tomli_w.dumps(doc))
            return
        if path.is_dir():
            _fail(f"{path}: is a folder; give a file name, e.g. {path / 'grasp2f.toml'}")
        if not path.parent.is_dir():
            _fail(f"{path}: folder {path.parent} does not exist" if not path.parent.exists()
                  else f"{path}: {path.parent} is not a folder")
        if path.exists() and not force:
            _error(f"error: {path}: exists; pass --force to overwrite")
            raise typer.Exit(ExitCode.BAD_INPUT) from None
        try:
            _atomic_write(path, header + tomli_w.dumps(doc))
        except OSError as exc:
            _fail(f"{path}: cannot write: {exc.strerror or exc}")
        _error(f"wrote {path}")


def _atomic_write(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`grasp2f.files.atomic_write_text`)."""
    from ..files import atomic_write_text

    atomic_write_text(path, text)


@app.command()
def schema(json_out: Annotated[bool, typer.Option(
        "--json", help="Accepted for symmetry: the schema is JSON.")] = False):
    """Print the JSON Schema of the config file (for editor validation and completion)."""
    with _guard():
        from ..config import config_json_schema

        _emit_json(config_json_schema())


@app.command()
def report(
    config: ConfigArg = None,
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="FILE",
        help="HTML file to write, or - for stdout (default: <config stem>-report.html in the current folder).")] = None,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    trajectory: Annotated[str | None, typer.Option(
        "--trajectory", metavar="MOVE.csv",
        help="Add the motion summary of this trajectory (as `grasp2f motion`).")] = None,
    title: Annotated[str | None, typer.Option(
        "--title", help="Report title (default: from the config's file name).")] = None,
):
    """One self-contained HTML file to share: verdict, tables, figures, config, provenance.

    Needs jinja2 and matplotlib (the [report] extra).
    """
    (config,) = _configs(config)
    over, names = _grasp_load(angle, squeeze)
    with _guard(names):
        import importlib

        from ..errors import ModelError

        rep = importlib.import_module("grasp2f.cli.report")
        rep.require_extras()
        if output not in (None, "-"):
            rep.check_output(output)
        spec, raw = rep.read_config(config, over)
        _need_grasp(spec, "report")
        target = output if output is not None else rep.default_output(spec.source)
        if output is None:
            rep.check_output(target)
        html = rep.build_report(spec, raw, over, angle=angle, squeeze=squeeze, title=title, output=output,
                                trajectory=trajectory)
        if target == "-":
            sys.stdout.write(html)
        else:
            try:
                rep.write_report(html, target)
            except OSError as exc:
                raise ModelError(f"-o: {target}: cannot write: {exc.strerror or exc}") from None
            _error(f"wrote {target}")


@app.command()
def motion(
    config: ConfigArg = None,
    trajectory: Annotated[str | None, typer.Argument(
        metavar="TRAJECTORY", show_default=False,
        help="Trajectory CSV: a header, then t,ax,ay,hand_deg,alpha_dd,fx,fy,mz rows "
        "(SI; all but t optional); - reads it from stdin.")] = None,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    check_: Annotated[bool, typer.Option("--check", help="Exit 3 when the grasp fails at some sample.")] = False,
    json_out: JsonOpt = False,
    jsonl: Annotated[bool, typer.Option(
        "--jsonl", help="One compact JSON object per sample, streamed (t, alpha_deg, force, moment, holds, violated, "
        "squeeze); the file is validated first.")] = False,
    plot_out: Annotated[Path | None, typer.Option(
        "--plot", metavar="FILE", help="Also draw α, F*, M* and the squeeze over time (.png, .svg, .pdf; needs "
        "matplotlib).")] = None,
    block: Annotated[int, typer.Option("--block", min=1, max=10**7, help="Samples per vectorised block.")] = 65536,
):
    """Does the grasp hold along a move, where does it fail first, which squeeze keeps it, how much faster?"""
    if trajectory is None and config is not None:
        config, trajectory = None, config  # `grasp2f motion move.csv` in a folder with grasp2f.toml
    if trajectory is None:
        _fail("TRAJECTORY: required argument missing (see `grasp2f motion --help`)")
    assert trajectory is not None
    (config,) = _configs(config)
    over, names = _grasp_load(angle, squeeze)
    with _guard(names):
        from ..errors import ModelError
        from ..motion import body_of
        from ..motion import motion as _motion
        from ..trajectory import iter_trajectory, spool_trajectory

        if config == "-" and trajectory == "-":
            raise ModelError("TRAJECTORY: cannot be - when CONFIG is - too (standard input can be read only once)")
        if plot_out is not None:
            if plot_out.suffix.lower() not in (".png", ".svg", ".pdf"):
                raise ModelError(f"--plot: {plot_out}: the suffix must be .png, .svg or .pdf")
            if not plot_out.parent.is_dir():
                raise ModelError(f"--plot: folder {plot_out.parent} does not exist")
        spec = _load(config, over)
        _need_grasp(spec, "motion")
        body = body_of(spec)
        keep = plot_out is not None
        if jsonl:
            from .render_json import motion_jsonl

            def write(b):
                sys.stdout.write(motion_jsonl(spec, b))

            # read and validate the whole file first: a bad line leaves stdout empty
            with spool_trajectory(trajectory, block=block) as blocks:
                res = _motion(spec, blocks, body=body, block=block, keep_samples=keep, on_block=write)
            sys.stdout.flush()
        else:
            res = _motion(spec, iter_trajectory(trajectory, block=block), body=body, block=block, keep_samples=keep)
            if json_out:
                from .render_json import motion_doc

                _emit_json(motion_doc(spec, res))
            else:
                from .render_table import motion_tables

                _emit_tables(motion_tables(spec, res))
        if plot_out is not None:
            try:
                import importlib

                pm = importlib.import_module("grasp2f.cli.plots_motion")
                plots = importlib.import_module("grasp2f.cli.plots")
            except ImportError:
                raise ModelError("--plot needs matplotlib: pip install 'grasp2f[plot]'") from None
            fig = pm.make_motion_figure(spec, res)
            try:
                plots.save_figure(fig, str(plot_out), 150)
            except OSError as exc:
                raise ModelError(f"--plot: {plot_out}: cannot write: {exc.strerror or exc}") from None
            _error(f"wrote {plot_out}")
    if check_ and not res.holds:
        raise typer.Exit(ExitCode.CHECK_FAILED)


def _check_output(output: Path, kind: str) -> None:
    """Refuse an output path that cannot be written, before any work is done."""
    from ..files import check_output_path

    check_output_path(output, "--output", kind + (output.suffix or ".png"))


def _only_invoked(args: list[str]) -> typer.Typer:
    """``app`` with only the subcommand named in ``args`` registered, when one is.

    typer builds every parameter's converter (a pydantic ``TypeAdapter``) for
    every command of a group before it runs any; building the one command that
    runs keeps start-up near that of a single command.  Help, unknown commands
    ("did you mean …") and completion get the whole application.
    """
    import copy

    name = next((a for a in args if not a.startswith("-")), None)
    mine = [c for c in app.registered_commands
            if (c.name or getattr(c.callback, "__name__", "").replace("_", "-")) == name]
    if not mine or any(a in ("-h", "--help") for a in args):
        return app
    one = copy.copy(app)
    one.registered_commands = mine
    return one


def main() -> None:
    """Console-script entry point: run, then exit with the :class:`ExitCode` of the run."""
    try:
        code = _only_invoked(sys.argv[1:])(standalone_mode=False)
    except KeyboardInterrupt:  # Ctrl-C before or after the run proper
        _error("interrupted")
        code = ExitCode.INTERRUPTED
    sys.exit(code)



if __name__ == "__main__":  # pragma: no cover
    main()
