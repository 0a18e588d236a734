"""The application object and its one exit path.

Every run goes through :meth:`Grasp2fGroup.main` (the console script, ``python
-m grasp2f`` and ``CliRunner`` alike): it turns click's usage errors into one
``error: --option: …`` line, write failures on stdout into one line (or
silence, for a broken pipe: exit 0), and Ctrl-C into exit 130.  The commands
register themselves on :data:`app` in :mod:`.commands`.
"""

from __future__ import annotations

import sys

import typer
from typer.core import TyperGroup

from .exits import ExitCode, begin_run, error, reported, usage_message
from .runner import worst_code
from .streams import ClosedStdout, GuardedStdout, OutputFailed, mute, output_failed

__all__ = ["Grasp2fGroup", "app", "main"]


def _run(group, args, prog_name, complete_var, extra) -> int:
    """Run one command line; return its exit code.  Nothing escapes but SystemExit.

    Only typer's public API: :meth:`TyperGroup.main` with ``standalone_mode=False``
    (shell completion, parsing, invoking) raises click's usage errors, which are
    :class:`typer.TyperException` subclasses, told apart by :func:`~.exits.error_kind`.
    """
    from .exits import error_kind

    begin_run()
    saved = sys.stdout
    sys.stdout = GuardedStdout(saved if saved is not None else ClosedStdout())
    try:
        try:
            try:
                code = TyperGroup.main(group, args=list(args), prog_name=prog_name, complete_var=complete_var,
                                       standalone_mode=False, **extra)
            except typer.Exit as exc:
                code = exc.exit_code
            if code == ExitCode.INTERRUPTED:  # typer returns Ctrl-C inside a command as exit code 130
                return _interrupted(saved)
            code = ExitCode.OK if code is None else code
            sys.stdout.flush()  # here, not at interpreter exit, so a write error is ours to report
            return code
        except typer.TyperException as exc:
            kind = error_kind(exc)
            if kind == "NoArgsIsHelpError":  # bare `grasp2f`: the help, on stderr
                typer.echo(exc.format_message(), err=True)
                return exc.exit_code
            if kind is None:
                raise
            try:
                msg = usage_message(exc)
            except Exception:
                msg = f"error: {exc.format_message()}"
            error(msg)
            return ExitCode.BAD_INPUT
        except OutputFailed as exc:
            code = output_failed(saved, exc.error)
            # the reader left (`| head`): quiet, but not over problems already reported on stderr
            return worst_code(reported()) if code == ExitCode.OK else code
        except OSError as exc:  # outside the commands' guards only output is done (click writing help bytes)
            return output_failed(saved, exc)
        except (KeyboardInterrupt, typer.Abort):
            return _interrupted(saved)
    finally:
        sys.stdout = saved


def _interrupted(saved) -> int:
    error("interrupted")
    try:
        sys.stdout.flush()  # hand on the complete lines already written
    except OutputFailed:
        mute(saved)
    return ExitCode.INTERRUPTED


def _plain_arguments(command) -> None:
    """Arguments shown as their metavar alone: ``CONFIG...`` in help, not ``CONFIG... <list[str]>``,
    and ``[CONFIG]...`` in the usage line, not ``{CONFIG...}...``."""
    for param in getattr(command, "params", ()):
        if getattr(param, "param_type_name", "") != "argument":
            continue
        name = param.metavar or param.name.upper()
        param.display_type_rich = lambda ctx: None
        param.get_usage_pieces = lambda ctx, name=name: [name]  # click's public Parameter method


class Grasp2fGroup(TyperGroup):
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


app = typer.Typer(
    name="grasp2f",
    cls=Grasp2fGroup,
    help="Exact feasibility and load-tolerance bands for two-fingered planar grasps of a cylinder "
    "(Whalen 1988). Tables for people, --json for pipelines, --csv for spreadsheets. With no CONFIG, "
    "every command reads the config piped on standard input, else ./grasp2f.toml.",
    no_args_is_help=True,
    add_completion=True,
    rich_markup_mode=None,  # help is plain text: "[grasp] angle_deg" stays as written
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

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
        error("interrupted")
        code = ExitCode.INTERRUPTED
    sys.exit(code)
