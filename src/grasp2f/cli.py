"""Command line: parse, call the core, render.  Nothing else lives here.

Exit codes (:class:`ExitCode`): 0 success, 1 internal error, 2 bad input
(unreadable file, invalid TOML, a value out of range, a bad option).
stdout carries only data (tables or JSON); diagnostics go to stderr.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from enum import Enum, IntEnum
from pathlib import Path
from typing import Annotated, Optional

import typer

from . import __version__


class ExitCode(IntEnum):
    """Process exit codes of every grasp2f command."""

    OK = 0
    INTERNAL = 1
    BAD_INPUT = 2


class Vary(str, Enum):
    alpha = "alpha"
    force = "force"
    moment = "moment"
    all = "all"


app = typer.Typer(
    name="grasp2f",
    help="Exact feasibility and load-tolerance bands for two-fingered planar grasps of a cylinder "
    "(Whalen 1988). Tables for people, --json for pipelines.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_state = {"traceback": False}

ConfigArg = Annotated[str, typer.Argument(metavar="CONFIG", help="TOML config file, or - to read it from stdin.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON (stdout only) instead of tables.")]
AngleOpt = Annotated[Optional[float], typer.Option("--angle", help="Grasp angle θ in degrees (overrides [grasp] angle_deg).")]
SqueezeOpt = Annotated[Optional[float], typer.Option(
    "--squeeze", help="Squeeze λ' (N in SI configs), overrides [grasp] squeeze.")]
LoadAngleOpt = Annotated[Optional[float], typer.Option(
    "--load-angle", help="Nominal load direction α in degrees (overrides [load] angle_deg).")]
MomentOpt = Annotated[Optional[float], typer.Option(
    "--moment", help="Nominal load moment M* (N·m in SI configs), overrides [load] moment.")]


def _stdout():
    from rich.console import Console

    # a pipe or file has no width: do not wrap tables at rich's default 80
    width = None if sys.stdout.isatty() or os.environ.get("COLUMNS") else 120
    return Console(highlight=False, no_color=bool(os.environ.get("NO_COLOR")) or None, width=width)


def _stderr():
    from rich.console import Console

    return Console(stderr=True, highlight=False, no_color=bool(os.environ.get("NO_COLOR")) or None)


def _error(msg: str) -> None:
    # plain write: error lines must never be wrapped or styled
    sys.stderr.write(msg.rstrip("\n") + "\n")


@contextmanager
def _guard(option_of: dict | None = None):
    """Translate core and config exceptions into messages and exit codes."""
    from .errors import ConfigError, ModelError

    try:
        yield
    except ConfigError as exc:
        option_of = option_of or {}
        for p in exc.problems:
            if p.field in option_of:
                _error(f"error: {option_of[p.field]} ({p.field}): {p.message}")
            else:
                where = f"{exc.source}: {p.field}" if p.field else exc.source
                _error(f"error: {where}: {p.message}")
        raise typer.Exit(ExitCode.BAD_INPUT)
    except ModelError as exc:
        _error(f"error: {exc}")
        raise typer.Exit(ExitCode.BAD_INPUT)
    except (typer.Exit, typer.Abort, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 - the one place internal errors become exit 1
        if _state["traceback"]:
            import traceback

            traceback.print_exc()
        else:
            _error(f"error: internal error: {type(exc).__name__}: {exc} (rerun with --traceback for details)")
        raise typer.Exit(ExitCode.INTERNAL)


def _load(config: str, overrides: dict):
    from .config import load_config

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


def _need_grasp(spec, command: str):
    from .errors import ConfigError, ConfigProblem

    if spec.grasp_angle_deg is None:
        raise ConfigError(spec.source, [ConfigProblem(
            "grasp", f"required by `{command}`: add a [grasp] section (angle_deg, squeeze) or pass --angle and --squeeze")])


def _emit_json(doc) -> None:
    from .render_json import dumps

    sys.stdout.write(dumps(doc) + "\n")


def _emit_tables(items) -> None:
    con = _stdout()
    for it in items:
        con.print(it)


@app.callback(invoke_without_command=True)
def _main(
    ctx: typer.Context,
    traceback: Annotated[bool, typer.Option("--traceback", help="Show the Python traceback of internal errors.")] = False,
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


@app.command()
def feasible(
    config: ConfigArg,
    squeeze: Annotated[Optional[list[float]], typer.Option(
        "--squeeze", "-s", help="Squeeze λ' to analyse (repeatable; N in SI configs); overrides [feasible] squeeze.")] = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    grid_points: Annotated[int, typer.Option(
        "--grid-points", min=16, max=1_000_000, help="Bracketing grid cells over (0°, 180°).")] = 3600,
    json_out: JsonOpt = False,
):
    """θ-ranges where each constraint holds, for each squeeze, with the binding constraint at every end."""
    over, names = _overrides([("feasible", "squeeze", "--squeeze", list(squeeze) if squeeze else None),
                              ("load", "angle_deg", "--load-angle", load_angle), ("load", "moment", "--moment", moment)])
    with _guard(names):
        from .feasible import feasible_angles

        spec = _load(config, over)
        results = [feasible_angles(spec.problem, lam, spec.load, grid_points=grid_points)
                   for lam in spec.feasible_squeezes]
        if json_out:
            from .render_json import feasible_doc

            _emit_json(feasible_doc(spec, results))
        else:
            from .render_table import feasible_tables

            _emit_tables(feasible_tables(spec, results))


@app.command()
def tolerance(
    config: ConfigArg,
    vary: Annotated[Vary, typer.Option("--vary", help="Which load variable to vary.")] = Vary.all,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    json_out: JsonOpt = False,
):
    """Tolerable bands of load direction α, magnitude F* and moment M* at the candidate grasp (exact)."""
    over, names = _overrides([("grasp", "angle_deg", "--angle", angle), ("grasp", "squeeze", "--squeeze", squeeze),
                              ("load", "angle_deg", "--load-angle", load_angle), ("load", "moment", "--moment", moment)])
    with _guard(names):
        from .tolerance import VARIABLES, load_tolerance

        spec = _load(config, over)
        _need_grasp(spec, "tolerance")
        which = VARIABLES if vary is Vary.all else (vary.value,)
        res = load_tolerance(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load, which)
        if json_out:
            from .render_json import tolerance_doc

            _emit_json(tolerance_doc(spec, res))
        else:
            from .render_table import tolerance_tables

            _emit_tables(tolerance_tables(spec, res))


@app.command()
def evaluate(
    config: ConfigArg,
    angle: AngleOpt = None,
    squeeze: SqueezeOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    force_ratio: Annotated[Optional[float], typer.Option(
        "--force-ratio", help="Load magnitude F* = F/F_nom to evaluate at (default 1).")] = None,
    json_out: JsonOpt = False,
):
    """The whole state of one grasp: joint angles, contact forces, friction angles, torques, every margin."""
    over, names = _overrides([("grasp", "angle_deg", "--angle", angle), ("grasp", "squeeze", "--squeeze", squeeze),
                              ("load", "angle_deg", "--load-angle", load_angle), ("load", "moment", "--moment", moment)])
    with _guard(names):
        from .errors import ModelError
        from .evaluate import evaluate as _evaluate

        spec = _load(config, over)
        _need_grasp(spec, "evaluate")
        f = 1.0 if force_ratio is None else force_ratio
        if not (f >= 0 and f < float("inf")):
            raise ModelError(f"--force-ratio: must be a finite number ≥ 0 (got {force_ratio})")
        ev = _evaluate(spec.problem, spec.grasp_angle_deg, spec.grasp_squeeze, spec.load.angle_deg, f,
                       spec.load.moment)
        if json_out:
            from .render_json import evaluate_doc

            _emit_json(evaluate_doc(spec, ev, spec.problem))
        else:
            from .render_table import evaluate_tables

            _emit_tables(evaluate_tables(spec, ev, spec.problem))


@app.command()
def check(config: ConfigArg, json_out: JsonOpt = False):
    """Validate CONFIG and print it resolved to the normalised form (TOML, or --json)."""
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
        _error(f"ok: {spec.source} is valid")


@app.command()
def init(
    path: Annotated[Path, typer.Argument(help="File to write.")] = Path("grasp2f.toml"),
    si: Annotated[bool, typer.Option("--si", help="Write an SI gripper example instead of the thesis example.")] = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
):
    """Write a complete, valid starting config (the thesis example, or --si)."""
    with _guard():
        import tomli_w

        from .config import parse_config, si_example, thesis_example

        doc = si_example() if si else thesis_example()
        parse_config(doc, "<template>")  # the template itself must validate
        if path.exists() and not force:
            _error(f"error: {path}: exists; pass --force to overwrite")
            raise typer.Exit(ExitCode.BAD_INPUT)
        header = ("# grasp2f configuration (" + ("SI units: m, N, N·m" if si else
                  "normalised form of Whalen 1988, Table 4.1") + ").\n"
                  "# Every key is documented in docs/config.md; validate with `grasp2f check FILE`.\n\n")
        tmp = path.with_name(f".{path.name}.tmp")
        try:
            tmp.write_text(header + tomli_w.dumps(doc), encoding="utf-8")
            os.replace(tmp, path)
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            _error(f"error: {path}: cannot write: {exc.strerror or exc}")
            raise typer.Exit(ExitCode.BAD_INPUT)
        _error(f"wrote {path}")


@app.command()
def schema():
    """Print the JSON Schema of the config file (for editor validation and completion)."""
    with _guard():
        from .config import config_json_schema

        _emit_json(config_json_schema())


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
