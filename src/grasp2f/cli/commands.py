"""The commands: each parses its options, builds a ``work(spec)`` and hands it to :func:`~.runner.run`.

stdout carries only data (tables, JSON, CSV); diagnostics go to stderr, one
line each (:mod:`.exits`); the exit path of every run is :mod:`.app`'s.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import os
from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer

from .. import __version__
from ..names import OPTIMIZE_INDICES, PLOT_KINDS, SWEEP_COMMANDS, completer
from . import documents
from .app import app
from .exits import ExitCode, fail, guard, show_tracebacks
from .ranges import grasp_angles, parse_range
from .runner import (
    Out,
    Output,
    check_image_path,
    default_configs,
    grasp_overrides,
    overrides,
    progress,
    run,
    save_figure,
    squeeze_max_of,
)
from .streams import write_whole

__all__ = ["Vary"]


class Vary(StrEnum):
    alpha = "alpha"
    force = "force"
    moment = "moment"
    all = "all"


# The options several commands share, each written once.
ConfigArg = Annotated[str | None, typer.Argument(
    metavar="[CONFIG]", show_default=False,
    help="TOML config file, or - to read it from stdin (default: stdin when it is piped and not empty, "
    "else ./grasp2f.toml).")]
ConfigsArg = Annotated[list[str] | None, typer.Argument(
    metavar="[CONFIG]...", show_default=False,
    help="TOML config file(s); - reads one from stdin (default: stdin when it is piped and not empty, "
    "else ./grasp2f.toml).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON (stdout only) instead of tables.")]
JsonlOpt = Annotated[bool, typer.Option(
    "--jsonl", help="One compact JSON object per config per line, streamed as each finishes.")]
CsvOpt = Annotated[bool, typer.Option(
    "--csv", help="Print the tables as one CSV table (columns config, table, then the tables' columns; units in "
    "the headers, full precision) for spreadsheets and pandas.")]
AngleOpt = Annotated[float | None, typer.Option(
    "--angle", metavar="DEG", help="Grasp angle θ in degrees (overrides [grasp] angle_deg).")]
SqueezeOpt = Annotated[float | None, typer.Option(
    "--squeeze", "-s", metavar="λ'", help="Squeeze λ' (N in SI configs), overrides [grasp] squeeze.")]
SqueezesOpt = Annotated[list[float] | None, typer.Option(
    "--squeeze", "-s", metavar="λ'",
    help="Squeeze λ' of a curve family (repeatable; N in SI configs); overrides [feasible] squeeze.")]
LoadAngleOpt = Annotated[float | None, typer.Option(
    "--load-angle", metavar="DEG", help="Nominal load direction α in degrees (overrides [load] angle_deg).")]
MomentOpt = Annotated[float | None, typer.Option(
    "--moment", metavar="M*", help="Nominal load moment M* (N·m in SI configs), overrides [load] moment.")]
SqueezeMaxOpt = Annotated[float | None, typer.Option(
    "--squeeze-max", metavar="λ'", help="Largest squeeze λ' the controller may use (N in SI configs).")]
CheckOpt = Annotated[bool, typer.Option("--check", help="Exit 3 when the grasp fails somewhere.")]


def deprecated(old: str, new: str) -> None:
    """One ``note:`` line on stderr for an old spelling that still works."""
    from .exits import error

    error(f"note: {old} is deprecated: use {new}")


TABLES = Output()
"""The output format when none is asked for: tables (the default of a command's ``output``)."""


def output_options(*, json: Any = JsonOpt, jsonl: Any = JsonlOpt, csv: bool = True) -> Callable:
    """A command's ``--json``, ``--jsonl`` and ``--csv`` options, declared once: the command takes them as one
    ``output: Output`` parameter (``json``, ``jsonl``: a command's own help for them; ``csv=False``: none)."""
    extra = [("json_out", json), ("jsonl", jsonl)] + ([("csv_out", CsvOpt)] if csv else [])

    def deco(f: Callable) -> Callable:
        sig = inspect.signature(f)
        params = [p for p in sig.parameters.values() if p.name != "output"]
        params += [inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=False, annotation=a) for n, a in extra]

        @functools.wraps(f)
        def command(*args, json_out: bool = False, jsonl: bool = False, csv_out: bool = False, **kwargs):
            return f(*args, output=Output(json_out, jsonl, csv_out), **kwargs)

        command.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
        command.__annotations__ = {**{k: v for k, v in f.__annotations__.items() if k != "output"}, **dict(extra)}
        return command

    return deco


@app.callback(invoke_without_command=True)
def _main(
    ctx: typer.Context,
    traceback: Annotated[bool, typer.Option(
        "--traceback", help="Show the Python traceback of internal errors.")] = False,
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
):
    """grasp2f: where may I grasp, how hard may I squeeze, and how much load variation does it take?"""
    show_tracebacks(traceback)
    if version:
        typer.echo(f"grasp2f {__version__}")
        raise typer.Exit(ExitCode.OK)
    if ctx.invoked_subcommand is None:
        typer.echo(ctx.get_help())
        raise typer.Exit(ExitCode.OK)


@app.command()
@output_options()
def feasible(
    configs: ConfigsArg = None,
    squeeze: SqueezesOpt = None,
    load_angle: LoadAngleOpt = None,
    moment: MomentOpt = None,
    grid_points: Annotated[int, typer.Option(
        "--grid-points", metavar="N", min=16, max=1_000_000, help="Bracketing grid cells over (0°, 180°).")] = 3600,
    output: Output = TABLES,
):
    """θ-ranges where each constraint holds, for each squeeze, with the binding constraint at every end."""
    sq = ("feasible", "squeeze", "--squeeze", list(squeeze) if squeeze else None)
    run(configs, lambda spec: documents.feasible(spec, grid_points=grid_points), output,
        opts=grasp_overrides(None, None, load_angle, moment, sq))


@app.command()
@output_options()
def tolerance(
    configs: ConfigsArg = None,
    vary: Annotated[list[Vary] | None, typer.Option(
        "--vary", metavar="alpha|force|moment|all",
        help="Which load variable to vary; repeat for several (--vary alpha --vary force); default all.")
    ] = None,
    angle: AngleOpt = None, squeeze: SqueezeOpt = None, load_angle: LoadAngleOpt = None, moment: MomentOpt = None,
    adaptive: Annotated[bool, typer.Option(
        "--adaptive", help="Also give the bands when λ' may be re-chosen for each load.")] = False,
    squeeze_max: SqueezeMaxOpt = None,
    output: Output = TABLES,
):
    """Tolerable bands of load direction α, magnitude F* and moment M* at the candidate grasp (exact)."""
    if squeeze_max is not None and not adaptive:
        fail("--squeeze-max: only used with --adaptive (the bands at the fixed squeeze do not depend on it)")

    def work(spec):
        lam_max = squeeze_max_of(spec, squeeze_max, default=math.inf)
        chosen = {v.value for v in vary or ()}
        which = None if not chosen or Vary.all.value in chosen else tuple(
            v.value for v in Vary if v.value in chosen)  # in the bands' own order, each once
        return documents.tolerance(spec, which, adaptive=adaptive, squeeze_max=lam_max)

    run(configs, work, output, opts=grasp_overrides(angle, squeeze, load_angle, moment))


@app.command()
@output_options()
def evaluate(
    configs: ConfigsArg = None,
    angle: AngleOpt = None, squeeze: SqueezeOpt = None, load_angle: LoadAngleOpt = None, moment: MomentOpt = None,
    force: Annotated[float | None, typer.Option(
        "--force", metavar="F*", help="Load magnitude to evaluate at: F* (N in SI configs); default the nominal "
        "load.")] = None,
    force_ratio: Annotated[float | None, typer.Option(
        "--force-ratio", metavar="F*", hidden=True, help="Deprecated: F* = F/F_nom (use --force).")] = None,
    check_: CheckOpt = False,
    output: Output = TABLES,
):
    """The whole state of one grasp: joint angles, contact forces, friction angles, torques, margins, quality."""
    if force is not None and force_ratio is not None:
        fail("--force and --force-ratio: give one of them (--force-ratio is the old spelling)")
    if force_ratio is not None:
        deprecated("--force-ratio", "--force (F*; N in SI configs)")

    def work(spec):
        return documents.evaluate(spec, force_ratio, force=force, check=check_)

    run(configs, work, output, opts=grasp_overrides(angle, squeeze, load_angle, moment))


@app.command()
@output_options()
def squeeze(
    configs: ConfigsArg = None,
    angle: AngleOpt = None,
    angles: Annotated[str | None, typer.Option(
        "--angles", metavar="LO:HI:STEP", help="Sweep grasp angles θ (degrees) instead of one.")] = None,
    load_angle: LoadAngleOpt = None, moment: MomentOpt = None, squeeze_max: SqueezeMaxOpt = None,
    output: Output = TABLES,
):
    """How hard may I squeeze? The exact interval [λ'min, λ'max] at θ, with the binding constraints."""
    if angle is not None and angles is not None:
        fail("--angle and --angles: give one of them (one grasp angle, or a sweep of angles)")
    thetas: list[float] = []

    def prepare():
        if angles is None:
            return
        thetas.extend(grasp_angles(angles))

    def work(spec):
        return documents.squeeze(spec, thetas if angles is not None else None,
                                 squeeze_max=squeeze_max_of(spec, squeeze_max, default=math.inf), table=output.csv)

    run(configs, work, output, opts=grasp_overrides(angle, None, load_angle, moment),
        prepare=prepare)


@app.command()
@output_options()
def envelope(
    configs: ConfigsArg = None,
    step: Annotated[float, typer.Option(
        "--step", metavar="DEG", help="Load direction step α in degrees.", min=0.01, max=360)] = 15.0,
    angle: AngleOpt = None, squeeze: SqueezeOpt = None, moment: MomentOpt = None,
    output: Output = TABLES,
):
    """Load capacity envelope: the exact tolerable F* band for each load direction α."""
    def work(spec):
        return documents.envelope(spec, step)

    run(configs, work, output, opts=grasp_overrides(angle, squeeze, None, moment))


@app.command()
@output_options()
def withstand(
    configs: ConfigsArg = None,
    load_angle: Annotated[str | None, typer.Option(
        "--load-angle", metavar="LO:HI",
        help="Load directions α, degrees, counter-clockwise from LO to HI (350:10 is the arc through 0°); "
        "one value: that direction alone.")] = None,
    alpha: Annotated[str | None, typer.Option(
        "--alpha", metavar="LO:HI", hidden=True, help="Deprecated spelling of --load-angle.")] = None,
    force: Annotated[str | None, typer.Option(
        "--force", metavar="LO:HI", help="Load magnitudes F* (N in SI configs); one value: that one.")] = None,
    moment_range: Annotated[str | None, typer.Option(
        "--moment", metavar="LO:HI", help="Load moments M* (N·m in SI configs); one value: that one.")] = None,
    angle: AngleOpt = None, squeeze: SqueezeOpt = None, check_: CheckOpt = False,
    output: Output = TABLES,
):
    """Does the grasp hold for every load in the box at once? Exact worst case, no sampling.

    With no --load-angle, --force or --moment the box is the nominal load alone (a note on stderr says so).
    Each takes a value (as in every other command) or a LO:HI range.
    """
    if alpha is not None:
        if load_angle is not None:
            fail("--load-angle and --alpha: give one of them (--alpha is the old spelling)")
        deprecated("--alpha", "--load-angle")
    arc = load_angle if load_angle is not None else alpha
    box = (box_side(arc, "--load-angle" if load_angle is not None else "--alpha", arc=True),
           box_side(force, "--force"), box_side(moment_range, "--moment"))
    nominal = arc is None and force is None and moment_range is None
    said: list[bool] = []

    def work(spec):
        out = documents.withstand(spec, *box, check=check_)
        if nominal and not said:  # once, after the first output
            said.append(True)
            return dataclasses.replace(out, note="note: no --load-angle, --force or --moment given: "
                                                  "checking the nominal load only")
        return out

    run(configs, work, output, opts=grasp_overrides(angle, squeeze))


def box_side(text: str | None, option: str, arc: bool = False) -> tuple[float, ...] | None:
    """One side of a ``withstand`` (or ``require``) box; None: the nominal value.  Bad ranges exit 2 naming the
    option."""
    if text is None:
        return None
    from ..errors import ModelError

    where = f"{option} '{text}'"
    with guard():
        lo, hi = parse_range(text, where, arc=arc)
        if arc and hi - lo > 360.0:
            raise ModelError(f"{where}: an arc spans at most 360° (HI − LO = {hi - lo:g}°)")
        if option == "--force" and lo < 0:
            raise ModelError(f"{where}: F* must be ≥ 0 (got LO {text.split(':')[0].strip()})")
    return lo, hi


@app.command()
@output_options()
def optimize(
    configs: ConfigsArg = None,
    index: Annotated[str | None, typer.Option(
        "--index", metavar="INDEX", autocompletion=completer(OPTIMIZE_INDICES),
        help=f"{', '.join(OPTIMIZE_INDICES)} (default: [optimize] index, else the first).")] = None,
    squeeze_max: SqueezeMaxOpt = None, load_angle: LoadAngleOpt = None, moment: MomentOpt = None,
    posture: Annotated[str | None, typer.Option(
        "--posture", metavar="LO:HI",
        help="Choose the posture of the three-link fingers too, in [LO, HI] degrees (one common γ, mirrored; "
             "grid of ≤ 5° then golden section in γ, the exact optimum over θ and λ' for each).")] = None,
    output: Output = TABLES,
):
    """Choose the grasp: maximise a quality index over θ and λ' (global grid, then local refinement).

    With --posture LO:HI (a hand with three-link fingers) the posture γ of the fingers is chosen too and reported.
    """
    span = None
    if posture is not None:
        from ..errors import ModelError

        where = f"--posture '{posture}'"
        with guard():
            span = parse_range(posture, where)
            if not (-180.0 <= span[0] and span[1] <= 180.0):
                raise ModelError(f"{where}: a posture is in [-180, 180] degrees (got {span[0]:g} to {span[1]:g})")

    def work(spec):
        with progress("searching") as cb:
            return documents.optimize(spec, squeeze_max_of(spec, squeeze_max, spec.optimize_squeeze_max), progress=cb,
                                      posture=span)

    run(configs, work, output,
        opts=grasp_overrides(None, None, load_angle, moment, ("optimize", "index", "--index", index)))


@app.command()
def sweep(
    config: ConfigArg = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", metavar="KEY=LO:HI:STEP|V1,V2",
        help="A config key and its values (repeatable); the grid is their product.")] = None,
    command: Annotated[str, typer.Option("--command", metavar="COMMAND", autocompletion=completer(SWEEP_COMMANDS),
                                         help="evaluate, squeeze, tolerance or feasible.")] = "evaluate",
    chunk: Annotated[int, typer.Option("--chunk", metavar="N", min=1, max=10**7,
                                       help="Points per vectorised batch.")] = 65536,
    jsonl: Annotated[bool, typer.Option(
        "--jsonl", help="JSON Lines: the only format (accepted for symmetry).")] = False,
):
    """Run a command over a grid of config overrides; stream JSONL (one object per point)."""
    if not set_:
        fail("--set: required option missing (see `grasp2f sweep --help`)")

    def work(cfg):
        from .sweep import parse_set, sweep_jsonl

        sets = [parse_set(t) for t in set_ or ()]
        keys = [k for k, _ in sets]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            from ..errors import ModelError

            raise ModelError(f"--set: {', '.join(twice)} given more than once (give all its values in one --set, "
                             "e.g. KEY=V1,V2)")
        head = {"schema": "grasp2f.sweep/1", "command": command}
        with progress("sweep", delay_s=0.0) as cb:
            for text in sweep_jsonl(cfg, sets, command, head=head, chunk=chunk, progress=cb):
                write_whole(text)
        return Out()

    run(default_configs(config), work, load=False)


@app.command()
def plot(
    config: Annotated[str | None, typer.Argument(
        metavar="[CONFIG]", show_default=False,
        help="TOML config file, or - for stdin (default: stdin when it is piped and not empty, else "
        "./grasp2f.toml).")] = None,
    kind: Annotated[str | None, typer.Argument(
        metavar="KIND", show_default=False, autocompletion=completer([k for k in PLOT_KINDS if k != "motion"]),
        help=f"{', '.join(k for k in PLOT_KINDS if k != 'motion')} (a move: `grasp2f motion … --plot`).")] = None,
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", metavar="FILE", help="Image file; format from the suffix (.png, .svg, .pdf).")] = None,
    squeeze: Annotated[list[float] | None, typer.Option(
        "--squeeze", "-s", metavar="λ'",
        help="Squeeze λ' (N in SI configs): of each curve of friction, normal, torque, quality (repeatable; "
        "overrides [feasible] squeeze), or of the one grasp of alpha, force, moment, grasp, envelope "
        "(overrides [grasp] squeeze).")] = None,
    angle: AngleOpt = None,
    dpi: Annotated[int, typer.Option("--dpi", metavar="N", min=20, max=1200, help="Raster resolution.")] = 150,
    size: Annotated[str, typer.Option("--size", metavar="W,H", help="Figure size in inches.")] = "10,5",
    title: Annotated[str | None, typer.Option("--title", metavar="TEXT", help="Figure title.")] = None,
):
    """Draw the thesis's figures from the exact core (needs the [plot] extra: matplotlib)."""
    if kind is None and config is not None and config in PLOT_KINDS and not os.path.exists(config):
        config, kind = None, config  # `grasp2f plot friction -o f.png` in a folder with grasp2f.toml
    if kind is None:
        fail("KIND: required argument missing (see `grasp2f plot --help`)")
    if output is None:
        fail("--output: required option missing (see `grasp2f plot --help`)")
    wh: list[float] = []
    one_grasp = kind in _ONE_GRASP_PLOTS

    def prepare():
        from ..errors import ModelError

        if kind not in PLOT_KINDS:
            raise ModelError(f"KIND: unknown plot kind {kind!r}; allowed: {', '.join(PLOT_KINDS)}")
        if one_grasp and squeeze and len(squeeze) > 1:
            raise ModelError(f"--squeeze: `plot {kind}` draws one grasp: give one squeeze (got {len(squeeze)}: "
                             f"{', '.join(f'{v:g}' for v in squeeze)})")
        check_image_path(output, "--output", kind)
        from .ranges import DECIMAL, NONFINITE

        parts = [v.strip() for v in size.split(",")]
        if len(parts) != 2 or not all(DECIMAL.fullmatch(v) or NONFINITE.fullmatch(v) for v in parts):
            raise ModelError(f"--size: expected W,H in inches, e.g. 10,5 (got '{size}')")
        w, h = (float(v) for v in parts)
        if not (0.5 <= w <= 100 and 0.5 <= h <= 100):
            raise ModelError(f"--size: W and H must be between 0.5 and 100 inches (got '{size}')")
        if output.suffix.lower() == ".png" and max(w, h) * dpi >= 2**16:
            raise ModelError(f"--size {size} at --dpi {dpi} is {w * dpi:.0f}×{h * dpi:.0f} pixels; "
                             "a PNG side must be under 65536 pixels")
        wh.extend((w, h))

    def work(spec):
        from ..errors import ConfigError, ConfigProblem, ModelError

        if one_grasp:
            spec.need_grasp(f"plot {kind}")
        elif kind == "torque" and spec.problem.hand is None:
            raise ConfigError(spec.source, [ConfigProblem(
                "hand", "required by `plot torque`: joint torques need a [hand] section (palm_width, "
                "object_height, finger1, finger2)")])
        elif spec.grasp_angle_deg is None or spec.grasp_squeeze is None:  # a marked candidate grasp is a whole one
            spec = dataclasses.replace(spec, grasp_angle_deg=None, grasp_squeeze=None)
        try:
            return Out(note=save_figure(lambda plots: plots.make_figure(
                spec, kind, spec.feasible_squeezes, tuple(wh), title), output, dpi, "--output"))
        except ValueError as exc:  # matplotlib parses $…$ mathtext only when it draws
            if title is None or "$" not in title:
                raise
            lines = [ln for ln in str(exc).splitlines() if ln.strip()]
            why = lines[-1].split(": ", 1)[-1] if lines else "invalid mathtext"
            raise ModelError(f"--title: matplotlib cannot typeset '{title}': {why}") from None

    one = squeeze[0] if one_grasp and squeeze else None
    run([config] if config else None, work, opts=overrides(
        ("grasp", "angle_deg", "--angle", angle), ("grasp", "squeeze", "--squeeze", one),
        ("feasible", "squeeze", "--squeeze", list(squeeze) if squeeze and not one_grasp else None)),
        prepare=prepare)


_ONE_GRASP_PLOTS = ("alpha", "force", "moment", "grasp", "envelope")
"""The plot kinds drawn at the one candidate grasp (θ and λ' from [grasp], --angle and -s)."""


@app.command()
@output_options(json=Annotated[bool, typer.Option("--json", help="Print JSON (stdout only) instead of TOML.")],
                csv=False)
def check(configs: ConfigsArg = None, output: Output = TABLES):
    """Validate CONFIG(s) and print each resolved to the normalised form (TOML, or --json); an SI config also as
    written, with its defaults (TOML comments, or --json's config_given)."""
    many = len(configs or ()) > 1

    def work(spec):
        from .render_json import check_doc

        doc, ok = check_doc(spec), f"ok: {spec.source} is valid"
        if output.json or output.jsonl:
            return Out(doc, note=ok)
        import tomli_w

        from ..errors import printable

        head = f"# {printable(spec.source)}\n" if many else ""  # several files: one TOML document each
        if spec.is_si and spec.given is not None:  # both forms: as written (comments), then what is computed with
            units = spec.given.get("units", {})
            shown = f"{units.get('length') or 'm'}, {units.get('mass') or 'kg'}, N"
            given = "".join(f"#   {ln}\n" if ln else "#\n" for ln in tomli_w.dumps(spec.given).splitlines())
            head += (f"# As written (SI: {shown}), defaults filled in:\n{given}#\n"
                     f"# Resolved to the normalised form the model computes with (F_nom = "
                     f"{spec.force_N(1.0):.6g} N; forces / F_nom, moments / (r F_nom), torques / (a F_nom)):\n")
        return Out(text=head + tomli_w.dumps(doc["config"]), note=ok)

    run(configs, work, output)


_INIT_HEADER = ("# grasp2f configuration ({units}).\n"
                "# Every key with its description; optional keys commented out (delete the '#' to use one).\n"
                "# The schema: `grasp2f schema`; validate with `grasp2f check FILE`; "
                "options: `grasp2f COMMAND --help`.\n\n")


@app.command()
def init(
    path: Annotated[Path, typer.Argument(metavar="[FILE]", help="File to write; - prints it on stdout.")] = Path(
        "grasp2f.toml"),
    si: Annotated[bool, typer.Option(
        "--si", help="Write an SI gripper example instead of the thesis example.")] = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
):
    """Write a complete, valid starting config (the thesis example, or --si)."""
    def prepare():
        from ..errors import ModelError
        from ..files import check_output_path

        if str(path) == "-":
            return
        if path.is_dir():
            raise ModelError(f"{path}: is a folder; give a file name, e.g. {path / 'grasp2f.toml'}")
        check_output_path(path, str(path), "grasp2f.toml")
        if path.exists() and not force:
            raise ModelError(f"{path}: exists; pass --force to overwrite")

    def work(_):
        from ..config import parse_config, si_example, thesis_example
        from ..errors import ModelError
        from ..files import atomic_write_text
        from .template import init_text

        doc = si_example() if si else thesis_example()
        parse_config(doc, "<template>")  # the template itself must validate
        units = "SI units: m, N, N·m" if si else "normalised form of Whalen 1988, Table 4.1"
        text = _INIT_HEADER.format(units=units) + init_text(doc, si=si)
        if str(path) == "-":
            return Out(text=text)
        try:
            atomic_write_text(path, text)
        except OSError as exc:
            raise ModelError(f"{path}: cannot write: {exc.strerror or exc}") from None
        return Out(note=f"wrote {path}")

    run(None, work, load=False, prepare=prepare)


@app.command()
def schema(json_out: Annotated[bool, typer.Option(
        "--json", help="Accepted for symmetry: the schema is JSON.")] = False):
    """Print the JSON Schema of the config file (for editor validation and completion)."""
    def work(_):
        from ..config import config_json_schema

        return Out(config_json_schema())

    run(None, work, Output(json=True), load=False)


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
        "--title", metavar="TEXT", help="Report title (default: from the config's file name).")] = None,
):
    """One self-contained HTML file to share: verdict, tables, figures, config, provenance.

    Needs jinja2 and matplotlib (the [report] extra).
    """
    import importlib

    opts = grasp_overrides(angle, squeeze)
    over = opts[0]

    def prepare():
        rep = importlib.import_module("grasp2f.cli.report")
        rep.require_extras()
        rep.check_date()
        if output not in (None, "-"):
            rep.check_output(output)

    def work(cfg):
        from ..errors import ModelError

        rep = importlib.import_module("grasp2f.cli.report")
        spec, raw = rep.read_config(cfg, over)
        spec.need_grasp("report")
        target = output if output is not None else rep.default_output(spec.source)
        if output is None:
            rep.check_output(target)
        html = rep.build_report(spec, raw, over, angle=angle, squeeze=squeeze, title=title, output=output,
                                trajectory=trajectory)
        if target == "-":
            return Out(text=html)
        try:
            rep.write_report(html, target)
        except OSError as exc:
            raise ModelError(f"-o: {target}: cannot write: {exc.strerror or exc}") from None
        return Out(note=f"wrote {target}")

    run(default_configs(config, stdin=trajectory != "-"), work, opts=opts, load=False, prepare=prepare)


@app.command()
@output_options(jsonl=Annotated[bool, typer.Option(
    "--jsonl", help="One compact JSON object per sample, streamed (t, alpha_deg, force, moment, holds, violated, "
    "squeeze); the file is validated first.")])
def motion(
    config: ConfigArg = None,
    trajectory: Annotated[str | None, typer.Argument(
        metavar="TRAJECTORY", show_default=False,
        help="Trajectory CSV: a header, then t,ax,ay,hand_deg,alpha_dd,fx,fy,mz rows "
        "(SI; all but t optional); - reads it from stdin.")] = None,
    angle: AngleOpt = None, squeeze: SqueezeOpt = None,
    check_: Annotated[bool, typer.Option("--check", help="Exit 3 when the grasp fails at some sample.")] = False,
    plot_out: Annotated[Path | None, typer.Option(
        "--plot", metavar="FILE", help="Also draw α, F*, M* and the squeeze over time (.png, .svg, .pdf; needs "
        "matplotlib).")] = None,
    block: Annotated[int, typer.Option("--block", metavar="N", min=1, max=10**7,
                                       help="Samples per vectorised block.")] = 65536,
    output: Output = TABLES,
):
    """Does the grasp hold along a move, where does it fail first, which squeeze keeps it, how much faster?"""
    import importlib

    if trajectory is None and config is not None and not config.lower().endswith(".toml"):
        config, trajectory = None, config  # `grasp2f motion move.csv` in a folder with grasp2f.toml
    if trajectory is None:
        fail("TRAJECTORY: required argument missing (see `grasp2f motion --help`)")
    configs = default_configs(config, stdin=trajectory != "-")  # a trajectory on stdin is not the config

    def prepare():
        from ..errors import ModelError

        if configs == ["-"] and trajectory == "-":
            raise ModelError("TRAJECTORY: cannot be - when CONFIG is - too (standard input can be read only once)")
        if plot_out is not None:
            check_image_path(plot_out, "--plot", "motion")

    def work(spec):
        from .render_json import motion_jsonl

        on_block = (lambda b: write_whole(motion_jsonl(spec, b))) if output.jsonl else None
        out = documents.motion(spec, trajectory, block=block, keep_samples=plot_out is not None, on_block=on_block)
        res = out.result
        if output.jsonl:
            out = Out(result=res)
        code = ExitCode.CHECK_FAILED if check_ and not res.holds else ExitCode.OK
        note = None if plot_out is None else save_figure(
            lambda _: importlib.import_module("grasp2f.cli.plots_motion").make_motion_figure(spec, res),
            plot_out, 150, "--plot")
        return Out(out.doc, out.tables, note=note, code=code)

    run(configs, work, output, opts=grasp_overrides(angle, squeeze), prepare=prepare)

