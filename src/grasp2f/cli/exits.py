"""How a run ends: the exit codes, and every message on stderr.

Exit codes (:class:`ExitCode`): 0 success, 1 internal error or an unusable
standard stream (stdout full or closed, stdin closed), 2 bad input (unreadable
file, invalid TOML, a value out of range, a bad option or option value),
3 ``--check`` failed, 130 interrupted (Ctrl-C).

Every diagnostic is one line through :func:`error`: core and config exceptions
by :func:`guard` (config problems in the format
:class:`~grasp2f.errors.ConfigError` carries, ``error: FILE: FIELD: MESSAGE``),
click's usage errors by :func:`usage_message` in the same shape
(``error: --option: what is wrong``).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from enum import IntEnum
from typing import NoReturn

import typer

__all__ = ["ExitCode", "begin_run", "error", "error_kind",
           "fail", "guard", "reported", "show_tracebacks", "usage_message"]


class ExitCode(IntEnum):
    """Process exit codes of every grasp2f command."""

    OK = 0
    INTERNAL = 1  # also: stdout cannot be written (full, closed) or stdin is closed
    BAD_INPUT = 2
    CHECK_FAILED = 3  # `withstand --check`, `motion --check`: the grasp fails somewhere
    INTERRUPTED = 130  # Ctrl-C (SIGINT), the shell's 128 + 2


_state: dict = {"traceback": False, "reported": []}


def reported() -> list[int]:
    """The exit codes of the problems reported so far in this run (a closed pipe must not hide them)."""
    return list(_state["reported"])


def _exit(code: int) -> typer.Exit:
    _state["reported"].append(code)
    return typer.Exit(code)


def show_tracebacks(on: bool) -> None:
    """``--traceback``: print the Python traceback of internal errors instead of one line."""
    _state["traceback"] = on


def begin_run() -> None:
    """Forget what earlier runs in this process reported (CliRunner runs many)."""
    _state["traceback"] = False
    _state["reported"] = []


def error(msg: str) -> None:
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


def fail(msg: str) -> NoReturn:
    """Report a bad command line (``msg`` without the ``error:`` prefix) and exit 2."""
    error(f"error: {msg}")
    raise _exit(ExitCode.BAD_INPUT)


@contextmanager
def guard(option_of: dict | None = None) -> Iterator[None]:
    """Translate core and config exceptions into messages and exit codes (``typer.Exit``).

    ``option_of`` maps a config field to the option that set it: a problem with
    ``grasp.squeeze`` set by ``--squeeze`` names the option.
    """
    from ..errors import ConfigError, ModelError, StreamError

    try:
        yield
    except StreamError as exc:
        error(f"error: {exc}")
        raise _exit(ExitCode.INTERNAL) from None
    except ConfigError as exc:
        option_of = option_of or {}
        for p in exc.problems:
            if p.field in option_of:
                error(f"error: {option_of[p.field]} ({p.field}): {p.message}")
            else:
                where = f"{exc.source}: {p.field}" if p.field else exc.source
                error(f"error: {where}: {p.message}")
        raise _exit(ExitCode.BAD_INPUT) from None
    except ModelError as exc:
        error(f"error: {exc}")
        raise _exit(ExitCode.BAD_INPUT) from None
    except (typer.Exit, typer.Abort, KeyboardInterrupt):
        raise
    except Exception as exc:
        if _state["traceback"]:
            import traceback

            traceback.print_exc()
        else:
            error(f"error: internal error: {type(exc).__name__}: {exc} (rerun with --traceback for details)")
        raise _exit(ExitCode.INTERNAL) from None


def _option_name(param) -> str:
    if param is None:
        return "value"
    opts = [o for o in getattr(param, "opts", []) if o.startswith("-")]
    if opts:
        return max(opts, key=len)
    return param.metavar or (param.name or "value").upper()


_BOUNDS = {"greater_than_equal": ("≥", "ge"), "less_than_equal": ("≤", "le"),
           "greater_than": (">", "gt"), "less_than": ("<", "lt")}


def _bad_value(exc) -> str:
    """What is wrong with a rejected option value (typer validates with pydantic), in the config format."""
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
    if typ in ("float_parsing", "float_type", "decimal_parsing"):
        return f"'{got}' is not a number"
    if typ in ("int_parsing", "int_type", "int_from_float", "int_parsing_size"):
        return f"'{got}' is not a whole number"
    if typ in ("bool_parsing", "bool_type"):
        return f"'{got}' is not true or false"
    if typ == "finite_number" or (typ in _BOUNDS and str(got).strip().lower().lstrip("+-") == "nan"):
        return f"must be a finite number (got {got})"
    if typ in _BOUNDS:
        sign, key = _BOUNDS[typ]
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


#: click's usage errors, most specific first.  typer exports none of them but ``BadParameter``
#: (its ``typer._click`` copy of click is private), so they are told apart by class name, which is
#: click's documented API; every one is a :class:`typer.TyperException`.
_USAGE_ERRORS = ("NoArgsIsHelpError", "NoSuchOption", "BadOptionUsage", "MissingParameter", "BadParameter",
                 "UsageError")


def error_kind(exc: BaseException) -> str | None:
    """Which of click's usage errors ``exc`` is (:data:`_USAGE_ERRORS`), or None for any other exception."""
    names = [c.__name__ for c in type(exc).__mro__]
    return next((k for k in _USAGE_ERRORS if k in names), None)


def usage_message(exc) -> str:
    """One ``error: …`` line for a click usage error (bad option, value, command)."""
    import re

    kind = error_kind(exc)
    ctx = exc.ctx
    where = f"see `{ctx.command_path} --help`" if ctx is not None else "see `grasp2f --help`"
    if kind == "NoSuchOption":
        near = sorted(exc.possibilities or ())
        hint = f"did you mean {' or '.join(near)}?" if near else where
        cmd = f" for `{ctx.command_path}`" if ctx is not None else ""
        return f"error: {exc.option_name}: no such option{cmd} ({hint})"
    if kind == "BadOptionUsage":
        msg = exc.message
        if "requires an argument" in msg:
            msg = "needs a value"
        elif "does not take a value" in msg:
            msg = "takes no value"
        return f"error: {exc.option_name}: {msg.rstrip('.')}"
    if kind == "MissingParameter":
        kind = "option" if getattr(exc.param, "param_type_name", "") == "option" else "argument"
        return f"error: {_option_name(exc.param)}: required {kind} missing ({where})"
    if isinstance(exc, typer.BadParameter):
        return f"error: {_option_name(exc.param)}: {_bad_value(exc)}"
    m = re.match(r"No such command '(.*)'\.(?: Did you mean (.*)\?)?", exc.message, re.S)
    if m:
        hint = f"did you mean {m.group(2)}?" if m.group(2) else where
        return f"error: '{m.group(1)}': no such command ({hint})"
    return f"error: {exc.format_message().rstrip('.')} ({where})"
