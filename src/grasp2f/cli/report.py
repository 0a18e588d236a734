"""``grasp2f report``: one self-contained HTML file to hand to a colleague.

Renderer layer, like :mod:`grasp2f.cli.plots`: it needs the ``report`` extra
(jinja2, matplotlib) and is imported only by the ``report`` command.  It adds
no computation of its own: every number comes from the same core calls and
the same :mod:`grasp2f.cli.render_json` documents as the commands whose
``--json`` output it cites (:data:`COMMANDS` names them), and every figure
from :func:`grasp2f.cli.plots.make_figure`, inlined as SVG.  The page carries no
script and fetches nothing (a Content-Security-Policy says so to the browser),
so it opens offline, and prints with one section per page.

Numbers in the tables are rounded for reading; each carries the full-precision
value in ``data-value`` and its place in the cited JSON document in
``data-path`` (``DOC:key/index/...``), so a reader or a test can check any of
them against the command listed in the provenance section.
"""

from __future__ import annotations

__all__ = ["require_extras", "read_config", "check_output", "check_date",
           "collect", "build_report", "render", "default_output",
           "write_report", "SQUEEZE_ANGLES", "ENVELOPE_STEP"]

import dataclasses
import hashlib
import io
import os
import re
import shlex
import sys
import warnings
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, TypeAlias, TypedDict

from ..files import atomic_write_text, check_output_path
from .tables import Cell as TableCell
from .tables import Column, Item, Num, Row, compact, deg, inward, load_text, phrase, seconds, val
from .tables import Table as TableModel

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..config import Spec
    from ..feasible import FeasibleResult
    from ..motion import MotionResult
    from ..tolerance import ToleranceResult
    from .runner import Out

#: ``grasp2f squeeze --angles`` sweep of the squeeze-interval section (LO:HI:STEP in degrees, as cited).
SQUEEZE_ANGLES = "1:179:1"
#: θ step of the rows shown in the squeeze table (every row is in the figure and the cited JSON).
SQUEEZE_TABLE_EVERY = 10.0
#: ``grasp2f envelope --step``: the command's default.
ENVELOPE_STEP = 15.0
#: ``grasp2f feasible --grid-points``: the command's default.
GRID_POINTS = 3600

# Figure sizes in inches (width, height).
_SIZES = {"grasp": (8.0, 5.0), "friction": (10.0, 4.6), "normal": (10.0, 4.6), "torque": (10.0, 7.5),
          "alpha": (11.0, 4.4), "force": (11.0, 4.4), "moment": (11.0, 4.4), "quality": (9.0, 5.2),
          "envelope": (9.0, 7.5), "squeeze": (9.0, 4.6),
          "motion": (10.0, 8.0)}



# ------------------------------------------------------------------- types
JSONDoc: TypeAlias = dict[str, Any]
"""A JSON document as a ``--json`` command prints it (values are JSON: str, float, list, dict, None)."""

Overrides: TypeAlias = dict[str, Any]
"""Config overrides by section, as for :func:`grasp2f.config.load_config` (e.g. ``{"grasp": {"squeeze": 3.0}}``)."""


class ReportObjects(TypedDict, total=False):
    """The result objects the documents were made from (the figures and tables read their bindings)."""

    motion: MotionResult
    feasible: list[FeasibleResult]
    tolerance: ToleranceResult
    tolerance_opt: ToleranceResult


class TrajectoryInfo(TypedDict):
    """The trajectory file of the motion section: as given, and its SHA-256 and size (None: not re-readable)."""

    source: str
    sha256: str | None
    nbytes: int | None


class ReportData(TypedDict):
    """What :func:`collect` computes: documents, their objects, their tables, the commands that print them."""

    docs: dict[str, JSONDoc]
    tables: dict[str, list[Item]]
    objects: ReportObjects
    commands: dict[str, str]
    spec_opt: Spec | None
    trajectory: TrajectoryInfo | None


class _MotionRun(TypedDict):
    out: Out
    sha256: str | None
    nbytes: int | None


class Cell(TypedDict):
    """A table cell: numbers (``range`` cells pair them as lo … hi) or text, and ``sub``: a line below."""

    nums: list[Num]
    text: str
    cls: str
    range: bool
    sub: str




class Table(TypedDict):
    """A table of the page, as the template draws it."""

    id: str
    doc: str
    caption: str
    caption_nums: list[Num]
    head: list[str]
    rows: list[list[Cell]]



# ------------------------------------------------------------------ set-up
def require_extras() -> None:
    """Raise :class:`~grasp2f.errors.ModelError` naming the install command if jinja2 or matplotlib is missing."""
    from ..errors import ModelError

    missing = []
    for name in ("jinja2", "matplotlib"):
        try:
            __import__(name)
        except ImportError:
            missing.append(name)
    if missing:
        raise ModelError(f"`grasp2f report` needs {' and '.join(missing)}: pip install 'grasp2f[report]'")


class _Tee:
    """A binary stream that keeps a copy of every byte read through it."""

    def __init__(self, stream: IO[bytes] | IO[str]) -> None:
        self._stream, self.data = stream, bytearray()

    def read(self, *args: int) -> bytes | str:
        chunk = self._stream.read(*args)
        self.data += chunk.encode() if isinstance(chunk, str) else chunk
        return chunk


def read_config(config: str, overrides: Overrides | None = None,
                stdin: IO[bytes] | IO[str] | None = None) -> tuple[Spec, bytes]:
    """Load the config exactly as every command does, and keep the bytes that were read.

    Parameters
    ----------
    config : str
        A path, or ``"-"`` for stdin.
    overrides : dict, optional
        As for :func:`grasp2f.config.load_config`.
    stdin : binary stream, optional
        Replaces ``sys.stdin`` for ``"-"``.

    Returns
    -------
    (Spec, bytes)
        The spec and the config bytes (hashed and shown in the report).

    Raises
    ------
    ConfigError
        As :func:`~grasp2f.config.load_config`; also when the file changes
        between the read that validated it and the read that hashed it.
    StreamError
        ``-`` with stdin closed or unreadable.
    """
    from ..config import load_config
    from ..errors import ConfigError, ConfigProblem

    if config == "-":
        stream = stdin if stdin is not None else sys.stdin
        if stream is None:
            return load_config("-", overrides), b""  # raises the config layer's StreamError
        tee = _Tee(getattr(stream, "buffer", stream))
        return load_config("-", overrides, stdin=tee), bytes(tee.data)
    spec = load_config(config, overrides)
    try:
        raw = Path(config).read_bytes()
        again = dataclasses.replace(load_config("-", overrides, stdin=io.BytesIO(raw)), source=spec.source)
    except (OSError, ConfigError):
        again = None
    if again != spec:
        raise ConfigError(config, [ConfigProblem("", "the file changed while it was being read; run again")])
    return spec, raw


def check_output(path: str) -> None:
    """Refuse an ``-o`` path that cannot be written, or is not named as HTML, before any work is done (ModelError)."""
    from ..errors import ModelError

    check_output_path(path, "-o", "report.html")
    if not Path(path).name.lower().endswith((".html", ".htm")):
        raise ModelError(f"-o: {path}: the report is one HTML file; give a name ending in .html or .htm "
                         "(or - for stdout)")


def default_output(source: str) -> str:
    """``<config stem>-report.html`` in the current folder (``grasp2f-report.html`` for stdin)."""
    if source in ("-", "<stdin>"):
        return "grasp2f-report.html"
    return f"{Path(source).stem or 'grasp2f'}-report.html"


def write_report(text: str, path: str) -> None:
    """Write atomically: a temp file in the target folder, then :func:`os.replace`."""
    atomic_write_text(path, text)


# ------------------------------------------------------------- computation
def _q(text: str) -> str:
    return shlex.quote(text)


def _r(v: float) -> str:
    """A float exactly as Python reads it back."""
    return repr(float(v))


def _cfg_arg(source: str) -> str:
    """The config as a command-line argument (``-`` for stdin)."""
    return _q(source) if source != "<stdin>" else "-"


def _commands(source: str, grasp_opts: list[str], opt_grasp: list[str] | None) -> dict[str, str]:
    """The command line that prints each cited JSON document."""
    cfg = _cfg_arg(source)
    g = "".join(f" {o}" for o in grasp_opts)
    cmds = {
        "feasible": f"grasp2f feasible {cfg} --json",
        "tolerance": f"grasp2f tolerance {cfg}{g} --json",
        "evaluate": f"grasp2f evaluate {cfg}{g} --json",
        "squeeze": f"grasp2f squeeze {cfg} --angles {SQUEEZE_ANGLES} --json",
        "optimize": f"grasp2f optimize {cfg} --json",
        "envelope": f"grasp2f envelope {cfg}{g} --json",
        "check": f"grasp2f check {cfg}{g} --json",
    }
    if opt_grasp is not None:
        og = " ".join(opt_grasp)
        cmds["tolerance_opt"] = f"grasp2f tolerance {cfg} {og} --json"
        cmds["evaluate_opt"] = f"grasp2f evaluate {cfg} {og} --json"
    return cmds


def _grasp_opts(spec: Spec, angle: float | None, squeeze: float | None) -> list[str]:
    out = []
    if angle is not None:
        out += ["--angle", _r(angle)]
    if squeeze is not None:
        out += ["--squeeze", _r(squeeze)]
    return out


def collect(spec: Spec, raw: bytes, overrides: Overrides | None = None, *, angle: float | None = None,
            squeeze: float | None = None, trajectory: str | None = None) -> ReportData:
    """Run the core exactly as the cited commands do and build their JSON documents.

    Parameters
    ----------
    spec : Spec
        From :func:`read_config` (with the report's ``--angle``/``--squeeze``
        already applied as overrides).
    raw : bytes
        The config bytes (the optimum's rows re-read them with the optimum as
        ``--angle``/``--squeeze``, exactly as the cited command does).
    overrides : dict, optional
        The overrides ``spec`` was loaded with.
    angle, squeeze : float, optional
        The report's ``--angle``/``--squeeze`` as given (squeeze in N for SI
        configs), echoed in the cited commands.
    trajectory : str, optional
        A trajectory CSV (or ``"-"``): adds ``docs["motion"]`` as
        ``grasp2f motion CONFIG TRAJECTORY --json`` makes it, and the
        :class:`~grasp2f.motion.MotionResult` (with its samples, for the plot).

    Returns
    -------
    ReportData
        ``docs`` (name → JSON document), ``objects`` (name → result objects
        the documents were made from), ``commands`` (name → command line),
        ``spec_opt`` (the spec at the optimum, or None), ``trajectory``
        (source, sha256 and size of the trajectory file, or None).
    """
    from . import documents
    from .ranges import range_values
    from .render_json import check_doc

    docs: dict[str, JSONDoc] = {}
    tabs: dict[str, list[Item]] = {}
    objs: ReportObjects = {}

    def cite(name: str, out) -> None:  # the command's document and its tables, from the one Out
        docs[name], tabs[name] = out.document, out.tables()

    # grasp2f motion CONFIG TRAJECTORY [--angle --squeeze] --json (first: a bad file fails before the long work)
    traj = None
    if trajectory is not None:
        traj = _motion(spec, trajectory)
        cite("motion", traj["out"])
        objs["motion"] = traj["out"].result
    spec.need_grasp("report")
    # grasp2f feasible CONFIG --json
    out = documents.feasible(spec, grid_points=GRID_POINTS)
    cite("feasible", out)
    objs["feasible"] = out.result
    # grasp2f tolerance / evaluate CONFIG [--angle --squeeze] --json
    tol = documents.tolerance(spec, command="report")
    cite("tolerance", tol)
    objs["tolerance"] = tol.result
    cite("evaluate", documents.evaluate(spec, command="report"))
    # grasp2f squeeze CONFIG --angles LO:HI:STEP --json
    cite("squeeze", documents.squeeze(spec, range_values(SQUEEZE_ANGLES, "--angles")))
    # grasp2f optimize CONFIG --json
    cite("optimize", documents.optimize(spec))
    # the optimum, re-read from the same bytes with --angle/--squeeze as the cited command gives them
    spec_opt, opt_grasp = _optimum_spec(spec, raw, overrides, docs["optimize"]["best"])
    if spec_opt is not None:
        tol = documents.tolerance(spec_opt, command="report")
        docs["tolerance_opt"], objs["tolerance_opt"] = tol.document, tol.result
        docs["evaluate_opt"] = documents.evaluate(spec_opt, command="report").document
    # grasp2f envelope CONFIG [--angle --squeeze] --json
    cite("envelope", documents.envelope(spec, ENVELOPE_STEP, command="report"))
    # grasp2f check CONFIG --json (the resolved config)
    docs["check"] = check_doc(spec)
    commands = _commands(spec.source, _grasp_opts(spec, angle, squeeze), opt_grasp)
    if traj is not None and trajectory is not None:
        commands["motion"] = _motion_command(spec, trajectory, angle, squeeze) + " --json"
    info: TrajectoryInfo | None = None
    if traj is not None and trajectory is not None:
        info = {"source": trajectory, "sha256": traj["sha256"], "nbytes": traj["nbytes"]}
    return {"docs": docs, "tables": tabs, "objects": objs, "commands": commands, "spec_opt": spec_opt,
            "trajectory": info}


def _optimum_spec(spec: Spec, raw: bytes, overrides: Overrides | None,
                  best: JSONDoc | None) -> tuple[Spec | None, list[str] | None]:
    """The config re-read at the optimum ``best`` (from the optimize doc) and its ``--angle/--squeeze`` options."""
    from ..config import load_config

    if best is None:
        return None, None
    sq = best["squeeze_N"] if spec.is_si else best["squeeze"]
    opt_grasp = ["--angle", _r(best["angle_deg"]), "--squeeze", _r(sq)]
    over = dict(overrides or {})
    over["grasp"] = {**over.get("grasp", {}), "angle_deg": float(best["angle_deg"]), "squeeze": float(sq)}
    spec_opt = dataclasses.replace(load_config("-", over, stdin=io.BytesIO(raw)), source=spec.source)
    return spec_opt, opt_grasp


def _motion_command(spec: Spec, trajectory: str, angle: float | None, squeeze: float | None) -> str:
    """The ``grasp2f motion`` command line of the motion document."""
    g = "".join(f" {o}" for o in _grasp_opts(spec, angle, squeeze))
    return f"grasp2f motion {_cfg_arg(spec.source)} {_q(trajectory)}{g}"


def _motion(spec: Spec, trajectory: str) -> _MotionRun:
    """``grasp2f motion CONFIG TRAJECTORY --json`` (:func:`.documents.motion`), keeping the samples for the plot."""
    from ..errors import ModelError
    from . import documents

    if spec.source == "<stdin>" and trajectory == "-":
        raise ModelError("--trajectory: cannot be - when CONFIG is - too (standard input can be read only once)")
    data = _read_stdin_trajectory() if trajectory == "-" else None
    out = documents.motion(spec, trajectory, keep_samples=True, stdin=None if data is None else io.BytesIO(data))
    if data is None and trajectory != "-":
        try:
            data = Path(trajectory).read_bytes()
        except OSError:
            data = None
    return {"out": out, "sha256": None if data is None else hashlib.sha256(data).hexdigest(),
            "nbytes": None if data is None else len(data)}


def _read_stdin_trajectory() -> bytes | None:
    """The whole of stdin as bytes (None when stdin is closed: the reader then says so).

    The report keeps every sample for its plot anyway, so reading it whole costs no extra order of memory.
    """
    if sys.stdin is None:
        return None
    try:
        data = getattr(sys.stdin, "buffer", sys.stdin).read()
    except OSError as exc:
        from ..errors import StreamError

        raise StreamError(f"cannot read the trajectory from stdin: {exc.strerror or exc}") from None
    return data.encode() if isinstance(data, str) else data


# ----------------------------------------------------------------- figures
def _svg(fig: Figure, prefix: str, label: str) -> str:
    """A matplotlib figure as an inline ``<svg>`` element: no prolog, ids prefixed, scalable."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import QuadMesh

    for ax in fig.axes:  # a colour map as thousands of vector quads is megabytes: embed it as one image
        for c in ax.collections:
            if isinstance(c, QuadMesh):
                c.set_rasterized(True)
    buf = io.StringIO()
    try:
        fig.savefig(buf, format="svg", dpi=110, metadata={"Date": None, "Creator": None})
    finally:
        plt.close(fig)
    s = buf.getvalue()
    s = s[s.index("<svg"):]
    s = re.sub(r"<metadata>.*?</metadata>", "", s, flags=re.S)
    s = re.sub(r"<!--.*?-->", "", s, flags=re.S)
    s = re.sub(r"\n\s*\n", "\n", s)
    # unique ids per figure (several SVGs share one HTML id space)
    for a, b in ((' id="', f' id="{prefix}-'), ("url(#", f"url(#{prefix}-"), ('href="#', f'href="#{prefix}-')):
        s = s.replace(a, b)
    head_end = s.index(">")
    head = s[:head_end]
    head = re.sub(r'\s(width|height)="[^"]*"', "", head)
    from markupsafe import escape

    head += f' role="img" aria-label="{escape(label)}" preserveAspectRatio="xMidYMid meet"'
    from markupsafe import Markup

    return Markup(head + s[head_end:])  # matplotlib escapes every text it writes; nothing else is marked safe


def _squeeze_figure(spec: Spec, doc: JSONDoc, size: tuple[float, float]) -> Figure:
    """λ'min and λ'max over θ, from the ``grasp2f squeeze --angles`` document (its numbers, nothing else)."""
    import matplotlib.pyplot as plt
    import numpy as np

    key = "interval_N" if spec.is_si else "interval"
    th = np.array([it["angle_deg"] for it in doc["sweep"]])
    lo = np.array([np.nan if it.get(key) is None else it[key][0] for it in doc["sweep"]], dtype=float)
    hi = np.array([np.nan if it.get(key) is None or it[key][1] is None else it[key][1] for it in doc["sweep"]],
                  dtype=float)
    fig = plt.figure(figsize=size, layout="constrained")
    ax = fig.subplots()
    ok = np.isfinite(lo)
    top = np.nanmax(np.where(np.isfinite(hi), hi, np.nan)) if np.any(np.isfinite(hi)) else 1.0
    cap = 1.15 * max(float(top), float(np.nanmax(lo)) if np.any(ok) else 0.0, 1e-9)
    shown_hi = np.where(np.isfinite(hi), hi, cap)
    ax.fill_between(th, np.where(ok, lo, np.nan), np.where(ok, shown_hi, np.nan), color="tab:green", alpha=0.2,
                    lw=0, label="squeezes that hold")
    unit = " (N)" if spec.is_si else ""
    ax.plot(th, lo, color="tab:blue", label="λ' min" if not spec.is_si else "λ min")
    ax.plot(th, hi, color="tab:red", label="λ' max" if not spec.is_si else "λ max")
    if spec.grasp_angle_deg is not None and spec.grasp_squeeze is not None:
        gs = spec.force_N(spec.grasp_squeeze) if spec.is_si else spec.grasp_squeeze
        ax.plot([spec.grasp_angle_deg], [gs], "k*", ms=12, label="candidate grasp")
    ax.set_xlim(0, 180)
    ax.set_ylim(0, cap)
    ax.set_xlabel("grasp angle θ (degrees)")
    ax.set_ylabel(("squeeze λ" + unit) if spec.is_si else "squeeze λ' = λ / F_nom")
    ax.set_title("Squeeze interval over θ (unbounded λ max drawn at the top edge)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return fig


def figures(spec: Spec, data: ReportData) -> dict[str, str]:
    """kind → inline SVG string, for every figure that applies to ``spec``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plots

    kinds = ["grasp", "friction", "normal"] + (["torque"] if spec.problem.hand is not None else []) + \
        ["alpha", "force", "moment", "quality", "envelope"]
    labels = {"grasp": "the grasp drawn with contact forces and friction cones",
              "friction": "friction angles against θ", "normal": "normal contact forces against θ",
              "torque": "joint torques against θ", "alpha": "the grasp under load-direction changes",
              "force": "the grasp under load-magnitude changes", "moment": "the grasp under load-moment changes",
              "quality": "disturbance radius over θ and λ'", "envelope": "load capacity envelope",
              "squeeze": "squeeze interval over θ"}
    out = {}
    # numpy's "All-NaN slice" when a map has no feasible point is the figure's business, not a diagnostic
    with plt.rc_context({"svg.fonttype": "path", "svg.hashsalt": "grasp2f-report", "figure.dpi": 100}), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for k in kinds:
            fig = plots.make_figure(spec, k, spec.feasible_squeezes, _SIZES[k], None)
            out[k] = _svg(fig, f"fig-{k}", labels[k])
        out["squeeze"] = _svg(_squeeze_figure(spec, data["docs"]["squeeze"], _SIZES["squeeze"]), "fig-squeeze",
                              labels["squeeze"])
        if "motion" in data["objects"]:
            from . import plots_motion

            fig = plots_motion.make_motion_figure(spec, data["objects"]["motion"], _SIZES["motion"])
            out["motion"] = _svg(fig, "fig-motion", "loads, margins and squeeze along the trajectory")
    return out


# ------------------------------------------------------------------ tables
def _num(text: str, value: Any, path: str, unit: str = "") -> Num:
    """A number of a report-only table (the compare and motion summaries), in the model's own formatting."""
    return Num(text, value, path, unit)


def _g(v: float | None, side: int = 0) -> str:
    return ("-∞" if side > 0 else "∞") if v is None else val(v, side)


def _html(t: TableModel, rows: list[Row] | None = None, caption: str | None = None) -> Table:
    """A model table (:mod:`.tables`) as the template draws it: each binding as a line under its number."""
    heads = [c.head + (f", {c.bound}" if c.bound else "") for c in t.columns]
    out_rows: list[list[Cell]] = []
    for r in t.rows if rows is None else rows:
        cells: list[Cell] = []
        for j, (c, col) in enumerate(zip(r.cells, t.columns, strict=True)):
            cls = [{"name": "name", "ok": "ok", "bad": "bad", "strong": "name"}.get(c.style or col.style, "")]
            if col.numeric:
                cls.append("num")
            if c.range:
                cls.append("range")
            if j == 0 and r.style == "all":
                cls.append("all")
            cells.append({"nums": list(c.nums), "text": c.text, "cls": " ".join(x for x in cls if x),
                          "range": c.range, "sub": c.bound})
        out_rows.append(cells)
    cap = t.title if caption is None else caption
    if t.caption:
        cap += f" ({t.caption})"
    return {"id": f"table-{t.id}", "doc": t.doc, "caption": cap, "caption_nums": [], "head": heads,
            "rows": out_rows}


def _model(data: ReportData, name: str) -> list[TableModel]:
    return [it for it in data["tables"][name] if isinstance(it, TableModel)]


def _feasible_tables(spec: Spec, data: ReportData) -> list[Table]:
    return [_html(t) for t in _model(data, "feasible")]


def _tolerance_tables(spec: Spec, data: ReportData) -> list[Table]:
    return [_html(t) for t in _model(data, "tolerance")]


def _state_tables(spec: Spec, data: ReportData) -> list[Table]:
    """The candidate's state (``grasp2f evaluate``): joints, contacts, torques, every margin."""
    return [_html(t) for t in _model(data, "evaluate")]


def _squeeze_table(spec: Spec, data: ReportData) -> Table:
    """The ``squeeze --angles`` table, every :data:`SQUEEZE_TABLE_EVERY` degrees of θ."""
    (t,) = _model(data, "squeeze")
    rows = [r for r in t.rows if r.key is not None
            and abs(r.key / SQUEEZE_TABLE_EVERY - round(r.key / SQUEEZE_TABLE_EVERY)) <= 1e-9]
    return _html(t, rows, f"{t.title}; every {SQUEEZE_TABLE_EVERY:g}° of θ (the figure and the cited JSON have "
                 "every degree)")


def _optimize_table(spec: Spec, data: ReportData) -> Table | None:
    tabs = _model(data, "optimize")
    return _html(tabs[0]) if tabs else None


def _envelope_table(spec: Spec, data: ReportData) -> Table:
    (t,) = _model(data, "envelope")
    return _html(t)


def _alpha_dev_cell(doc_name: str, tol: JSONDoc) -> TableCell:
    a = tol.get("alpha")
    if a is None or a.get("deviation_deg") is None:
        return TableCell(text="fails", style="bad")
    lo, hi = a["deviation_deg"]
    return TableCell((_num(inward(lo, "+.3f", 1) + "°", lo, "alpha/deviation_deg/0"),
                      _num(inward(hi, "+.3f", -1) + "°", hi, "alpha/deviation_deg/1")), range=True)


def _band_cell(tol: JSONDoc, var: str, key: str) -> TableCell:
    d = tol.get(var)
    if d is None or not d[key]:
        return TableCell(text="none", style="bad")
    nums: list[Num] = []
    for i, (lo, hi) in enumerate(d[key]):
        nums += [_num(_g(lo, 1), lo, f"{var}/{key}/{i}/0"), _num(_g(hi, -1), hi, f"{var}/{key}/{i}/1")]
    return TableCell(tuple(nums), range=True)


def _docs_cell(cell: TableCell, doc: str) -> TableCell:
    """``cell`` with each number's path in document ``doc`` (a table citing several documents)."""
    return TableCell(tuple(n._replace(path=f"{doc}:{n.path}" if n.path else "") for n in cell.nums), cell.text,
                     cell.style, cell.bound, cell.range)


def _compare_table(spec: Spec, data: ReportData) -> Table | None:
    """Candidate and optimum side by side, one quantity a row (narrow enough for a phone)."""
    docs = data["docs"]
    if "tolerance_opt" not in docs:
        return None
    opt = docs["optimize"]
    cols = []
    for suffix in ("", "_opt"):
        tol, ev = docs["tolerance" + suffix], docs["evaluate" + suffix]
        g, q = ev["grasp"], ev["quality"]
        e, t = "evaluate" + suffix, "tolerance" + suffix
        sq = [_num(val(g["squeeze"]), g["squeeze"], "grasp/squeeze")]
        if spec.is_si:
            sq.append(Num(val(g["squeeze_N"]), g["squeeze_N"], "grasp/squeeze_N", "N", True))
        cells = [
            (e, TableCell((_num(deg(g["angle_deg"]), g["angle_deg"], "grasp/angle_deg"),))),
            (e, TableCell(tuple(sq))),
            (e, TableCell(text="holds" if ev["holds"] else "FAILS", style="ok" if ev["holds"] else "bad")),
            (t, _alpha_dev_cell(t, tol)),
            (t, _band_cell(tol, "force", "band")),
            (t, _band_cell(tol, "moment", "band")),
            (e, TableCell((_num(_g(q["disturbance_radius"]), q["disturbance_radius"],
                                "quality/disturbance_radius"),))),
            (e, TableCell((_num(_g(q["epsilon_l1"]), q["epsilon_l1"], "quality/epsilon_l1"),))),
            (e, TableCell(text="yes" if q["force_closure"] else "no")),
        ]
        cols.append([_docs_cell(c, d) for d, c in cells])
    labels = ["grasp angle θ", "squeeze λ'", "nominal load", "α deviation", "F* band", "M* band",
              "disturbance radius", "ε (L1)", "force closure"]
    table = TableModel("compare", "", f"The candidate against the optimum by {opt['index']}",
                       [Column("", style="name"), Column("candidate", True), Column("optimum", True)])
    for k, lab in enumerate(labels):
        table.add(lab, cols[0][k], cols[1][k])
    return _html(table)


def _motion_tables(spec: Spec, data: ReportData) -> list[Table]:
    """The ``grasp2f motion`` summary, then its load and closest-approach tables (as the command prints them)."""
    model = {t.id: t for t in _model(data, "motion")}
    return [_motion_summary_table(spec, data["docs"]["motion"]), _html(model["motion-load"]),
            _html(model["motion-margins"])]


def _motion_summary_table(spec: Spec, d: JSONDoc) -> Table:
    """Verdict, first failure, squeeze window and speed factor along the move."""
    unit = "N" if spec.is_si else ""

    def sq_cell(base: str, pair: list[float | None] | None) -> TableCell:
        if pair is None:
            return TableCell(text="none", style="bad")
        return TableCell((_num(_g(pair[0], 1), pair[0], f"{base}/0"), _num(_g(pair[1], -1), pair[1], f"{base}/1")),
                         range=True)

    def yes(ok: bool) -> TableCell:
        return TableCell(text="yes" if ok else "no", style="ok" if ok else "bad")

    t0, t1 = d["trajectory"]["t_range"]
    t = TableModel("motion", "motion", "Along the trajectory", [Column("", style="name"), Column("")])
    t.add("samples", TableCell((_num(f"{d['samples']}", d["samples"], "samples"),)))
    t.add("time span (s)", TableCell((_num(f"{t0:.6g}", t0, "trajectory/t_range/0"),
                                      _num(f"{t1:.6g}", t1, "trajectory/t_range/1")), range=True))
    t.add("verdict", TableCell(text="holds at every sample" if d["holds"] else
                               f"fails at {d['failures']} of {d['samples']} samples",
                               style="ok" if d["holds"] else "bad"))
    if d["first_failure"] is not None:
        ff = d["first_failure"]
        t.add("first failure (s)", TableCell((_num(f"{ff['t']:.6g}", ff["t"], "first_failure/t"),)))
        t.add("violated there", compact(ff["violated"]))
    t.add("held at rest (static)", yes(d["static_holds"]))
    t.add(f"constant squeeze that holds throughout{' (N)' if unit else ''}",
          sq_cell("squeeze_window", d["squeeze_window"]))
    t.add("chosen squeeze inside it", yes(d["squeeze_in_window"]))
    if d["speed_factor"] is not None:
        t.add("could run faster by", TableCell((_num(val(d["speed_factor"]), d["speed_factor"], "speed_factor"),)))
    if d["accel_limit"] is not None:
        t.add("then the limit is", f"{compact([d['accel_limit']['constraint']])} at t = "
              f"{seconds(d['accel_limit']['t'])}")
    return _html(t)


# ----------------------------------------------------------------- verdict
def _end_binding(intervals: list[JSONDoc], angle: float, which: str) -> list[str]:
    """Bindings of the α band end at ``angle`` (mod 360), looked up in the doc's intervals."""
    a = angle % 360.0
    for d in intervals:
        x = d[which]
        if x is not None and (abs(x - a) < 1e-9 or abs(abs(x - a) - 360.0) < 1e-9):
            if d[f"{which}_binding"]:
                return d[f"{which}_binding"]
    return []


def _fmt_grasp(spec: Spec, g: JSONDoc) -> str:
    sq = f"λ = {g['squeeze_N']:.4g} N (λ' = {g['squeeze']:.4g})" if spec.is_si else f"λ' = {g['squeeze']:.4g}"
    return f"θ = {g['angle_deg']:.4g}°, {sq}"


def verdict(spec: Spec, data: ReportData) -> list[str]:
    """The one-paragraph verdict, as a list of sentences (plain text; the template escapes it)."""
    docs = data["docs"]
    s = _nominal_sentences(spec, docs["tolerance"], docs["evaluate"])
    mo = docs.get("motion")
    if mo is not None:
        s.append(_motion_sentence(mo))
    opt = _optimum_sentence(spec, docs)
    if opt is not None:
        s.append(opt)
    return s


def _nominal_sentences(spec: Spec, tol: JSONDoc, ev: JSONDoc) -> list[str]:
    """Whether the candidate holds under the nominal load, and how far α, F* and M* may move."""
    load = tol["load"]
    head = f"The candidate grasp {_fmt_grasp(spec, ev['grasp'])}"
    lt = load_text(spec, load["angle_deg"], load["force"], load["moment"])
    if not tol["reachable"]:
        return [f"{head} cannot be reached by the fingers; no load is held."]
    if not tol["holds_at_nominal"]:
        return [f"{head} FAILS under the nominal load ({lt}): {phrase(tol['violated_at_nominal'])}."]
    s = [f"{head} holds under the nominal load ({lt})."]
    a = tol.get("alpha")
    if a is not None and a.get("deviation_deg") is not None:
        s.append(_alpha_sentence(a))
    f = tol.get("force")
    if f is not None:
        for iv in f["intervals"]:
            if iv["lo"] <= 1.0 and (iv["hi"] is None or iv["hi"] >= 1.0):
                if iv["hi"] is None:
                    s.append("The load may grow without bound.")
                else:
                    si = f" ({spec.force_N(iv['hi']):.4g} N)" if spec.is_si else ""
                    s.append(f"The load may grow to {iv['hi']:.4g}× its nominal magnitude{si} before "
                             f"{phrase(iv['hi_binding'])}.")
    m = tol.get("moment")
    if m is not None:
        for iv in m["intervals"]:
            m0 = load["moment"]
            if (iv["lo"] is None or iv["lo"] <= m0) and (iv["hi"] is None or iv["hi"] >= m0):
                lo_t = "−∞" if iv["lo"] is None else f"{iv['lo']:.4g}".replace("-", "−")
                hi_t = "∞" if iv["hi"] is None else f"{iv['hi']:.4g}".replace("-", "−")
                if spec.is_si:  # N·m first, as the config gives the moment
                    lo_n = "−∞" if iv["lo"] is None else f"{spec.moment_Nm(iv['lo'], 1):.4g}".replace("-", "−")
                    hi_n = "∞" if iv["hi"] is None else f"{spec.moment_Nm(iv['hi'], -1):.4g}".replace("-", "−")
                    s.append(f"A load moment M from {lo_n} N·m to {hi_n} N·m (M* from {lo_t} to {hi_t}) is held.")
                else:
                    s.append(f"A load moment M* from {lo_t} to {hi_t} is held.")
    return s


def _alpha_sentence(a: JSONDoc) -> str:
    """How far the load direction may swing, and what binds at each end (``a``: the doc's ``alpha``)."""
    lo, hi = a["deviation_deg"]
    if lo <= -180 and hi >= 180:
        return "The load may point in any direction."
    lb = _end_binding(a["intervals"], a["nominal"] + lo, "lo")
    hb = _end_binding(a["intervals"], a["nominal"] + hi, "hi")
    if abs(lo + hi) < 1e-9 and sorted(lb) == sorted(hb):
        return f"The load direction may swing ±{hi:.3g}° before {phrase(lb)}."
    if abs(lo + hi) < 1e-9:
        return (f"The load direction may swing ±{hi:.3g}°: clockwise until {phrase(lb)}, "
                f"counter-clockwise until {phrase(hb)}.")
    return (f"The load direction may swing from {lo:+.3g}° (until {phrase(lb)}) to "
            f"{hi:+.3g}° (until {phrase(hb)}).".replace("-", "−"))


def _motion_sentence(mo: JSONDoc) -> str:
    """Whether the grasp holds along the trajectory, and how much faster it could run."""
    t0, t1 = mo["trajectory"]["t_range"]
    where = f"Along {mo['trajectory']['source']} ({mo['samples']} samples, t = {t0:g} … {t1:g} s)"
    if mo["holds"]:
        return f"{where} it holds at every sample" + (
            f"; the move could run {mo['speed_factor']:.3g}× faster before "
            f"{phrase([mo['accel_limit']['constraint']])} (t = {seconds(mo['accel_limit']['t'])})."
            if mo["speed_factor"] is not None and mo["accel_limit"] is not None else ".")
    ff = mo["first_failure"]
    return f"{where} it fails at {mo['failures']} samples, first at t = {ff['t']:g} s: {phrase(ff['violated'])}."


def _optimum_sentence(spec: Spec, docs: dict[str, JSONDoc]) -> str | None:
    """The optimum against the candidate (None when the optimum's documents are absent)."""
    opt = docs["optimize"]
    if opt["best"] is None:
        return f"No grasp holds for any squeeze up to λ'max = {opt['squeeze_max']:.4g}."
    if "evaluate_opt" not in docs:
        return None
    go = docs["evaluate_opt"]["grasp"]
    r0 = docs["evaluate"]["quality"]["disturbance_radius"]
    r1 = docs["evaluate_opt"]["quality"]["disturbance_radius"]
    best = f"The optimum grasp by {opt['index'].replace('_', ' ')}, {_fmt_grasp(spec, go)}"
    if r1 is not None and r0 is not None and r0 > 0:
        return f"{best}, has {r1 / r0:.2g}× the candidate's disturbance radius ({r1:.4g} against {r0:.4g})."
    if r1 is not None:
        return f"{best}, has disturbance radius {r1:.4g}; the candidate has none."
    return f"{best}."


# ------------------------------------------------------------------ render
def _toml(d: JSONDoc) -> str:
    """The resolved config as TOML, arrays on one line."""
    from .template import toml_text

    return toml_text(d)


def _strip_none(d: Any) -> Any:  # JSON in, the same JSON without null-valued keys out
    if isinstance(d, dict):
        return {k: _strip_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, list):
        return [_strip_none(v) for v in d]
    return d


def _template() -> str:
    from importlib.resources import files

    return (files("grasp2f.cli") / "templates" / "report.html.j2").read_text(encoding="utf-8")


class Block(str):
    """A multi-line text shown as a block (a config file): its newlines and tabs are kept, as written."""

    __slots__ = ()


def _shown(value: Any) -> Any:
    """Every text the template outputs, as the terminal shows it (:func:`grasp2f.errors.printable`).

    Control characters (ESC, BEL, …), bidirectional overrides, zero-width characters and byte-order marks
    in a title, a file name or a config are escaped (``\\x1b``, ``\\u202e``), never written raw; a
    :class:`Block` keeps its line breaks and tabs.  The figures (already-safe SVG) pass through.
    Autoescaping then makes ``<``, ``&`` and quotes text.
    """
    from markupsafe import Markup

    from ..errors import printable

    if isinstance(value, Markup) or not isinstance(value, str):
        return value
    return printable(value, lines=isinstance(value, Block))


def render(context: dict[str, Any]) -> str:
    """Render the report template (Jinja2, autoescaping on, undefined names are errors).

    Every output text goes through :func:`_shown` first (Jinja2's ``finalize``): no raw control or
    invisible formatting character reaches the page.
    """
    import jinja2

    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True, finalize=_shown)
    return env.from_string(_template()).render(**context)


#: What each cited document is, for the provenance section.
_DOC_TITLES = {"feasible": "feasible θ-ranges", "tolerance": "tolerance bands at the candidate",
               "evaluate": "state of the candidate", "squeeze": "squeeze interval over θ",
               "optimize": "optimum", "tolerance_opt": "tolerance bands at the optimum",
               "evaluate_opt": "state of the optimum", "envelope": "load envelope", "check": "resolved config",
               "motion": "motion along the trajectory"}


def build_report(spec: Spec, raw: bytes, overrides: Overrides | None = None, *, angle: float | None = None,
                 squeeze: float | None = None, title: str | None = None, output: str | None = None,
                 trajectory: str | None = None, now: datetime | None = None) -> str:
    """Compute, draw and render the whole report; returns the HTML text.

    Parameters
    ----------
    spec, raw, overrides
        From :func:`read_config`.
    angle, squeeze : float, optional
        The report's ``--angle``/``--squeeze`` as given (echoed in commands).
    title : str, optional
        The report's title (default: the config's file name).
    output : str, optional
        The ``-o`` value, echoed in the reproducing ``grasp2f report`` line.
    trajectory : str, optional
        ``--trajectory MOVE.csv``: adds the motion section (as ``grasp2f motion``).
    now : datetime, optional
        The report date (default: ``SOURCE_DATE_EPOCH`` when set, else now, UTC).
    """
    import matplotlib
    import numpy as np

    from .. import __version__

    data = collect(spec, raw, overrides, angle=angle, squeeze=squeeze, trajectory=trajectory)
    figs = figures(spec, data)
    cfg = _cfg_arg(spec.source)
    plot_opts = _grasp_opts(spec, angle, None)  # `grasp2f plot` has no option for the candidate's squeeze
    name = Path(spec.source).name if spec.source != "<stdin>" else "<stdin>"
    context = {
        "title": title if title is not None else f"Grasp report: {name}",
        "source": spec.source,
        "version": __version__,
        "date": _report_date(now).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "sha256": hashlib.sha256(raw).hexdigest(),
        "nbytes": len(raw),
        "python": sys.version.split()[0], "numpy": np.__version__, "matplotlib": matplotlib.__version__,
        "units": spec.system, "si": _si_scales(spec),
        "verdict": verdict(spec, data),
        "figs": figs,
        "state_tables": _state_tables(spec, data),
        "feasible_tables": _feasible_tables(spec, data),
        "tolerance_tables": _tolerance_tables(spec, data),
        "squeeze_table": _squeeze_table(spec, data),
        "optimize_table": _optimize_table(spec, data),
        "compare_table": _compare_table(spec, data),
        "envelope_table": _envelope_table(spec, data),
        "motion_tables": _motion_tables(spec, data) if "motion" in data["docs"] else None,
        "trajectory": data["trajectory"],
        "config_given": Block(_config_text(raw)),
        "config_resolved": Block(_toml(_strip_none(spec.normalized_dict()))),
        "commands": [{"doc": k, "what": _DOC_TITLES.get(k, k), "cmd": v} for k, v in data["commands"].items()],
        "plot_commands": [f"grasp2f plot {cfg} {k} -o {k}.svg" + "".join(f" {o}" for o in plot_opts)
                          for k in figs if k not in ("squeeze", "motion")],
        "motion_plot": None if trajectory is None else
        _motion_command(spec, trajectory, angle, squeeze) + " --plot motion.svg",
        "plot_note": None if squeeze is None else
        f"`grasp2f plot` has no option for the candidate squeeze: set [grasp] squeeze = {_r(squeeze)} in the config "
        "to redraw these figures.",
        "report_cmd": _report_command(spec, angle, squeeze, trajectory, title, output),
        "stdin": spec.source == "<stdin>",
        "squeeze_angles": SQUEEZE_ANGLES,
    }
    return render(context)


def _report_date(now: datetime | None) -> datetime:
    """``now``, else ``SOURCE_DATE_EPOCH`` when set (reproducible builds), else the current time, UTC."""
    if now is not None:
        return now
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if not epoch:
        return datetime.now(UTC)
    from ..errors import ModelError, printable

    shown = epoch if len(epoch) <= 40 else f"{epoch[:20]}… ({len(epoch)} characters)"
    # the reproducible-builds definition: ASCII digits; a malformed value is an error, not a silent "now"
    if not (epoch.isascii() and epoch.isdigit()):
        raise ModelError(f"SOURCE_DATE_EPOCH: must be a whole number of seconds since 1970-01-01 UTC in ASCII "
                         f"digits (got '{printable(shown)}')")
    try:
        return datetime.fromtimestamp(int(epoch), UTC)
    except (OverflowError, OSError, ValueError):
        raise ModelError(f"SOURCE_DATE_EPOCH: {shown} seconds is past the dates this system can represent") from None


def check_date() -> None:
    """Refuse a malformed ``SOURCE_DATE_EPOCH`` before any work (exit 2 naming the variable)."""
    _report_date(None)


def _report_command(spec: Spec, angle: float | None, squeeze: float | None, trajectory: str | None,
                    title: str | None, output: str | None) -> str:
    """The ``grasp2f report`` line that makes this report again."""
    opts = _grasp_opts(spec, angle, squeeze)
    if trajectory is not None:
        opts += ["--trajectory", _q(trajectory)]
    if title is not None:
        opts += ["--title", _q(title)]
    if output is not None:
        opts += ["-o", _q(output)]
    return f"grasp2f report {_cfg_arg(spec.source)}" + "".join(f" {o}" for o in opts)


def _si_scales(spec: Spec) -> dict[str, float | None] | None:
    """The SI scales of an SI config (F_nom, m, g, r F_nom, a F_nom), None for a normalised one."""
    if not spec.is_si:
        return None
    return {"force_N": spec.force_N(1.0), "mass_kg": spec.mass_kg, "gravity": spec.gravity,
            "moment_Nm": spec.moment_Nm(1.0), "torque_Nm": None if spec.problem.hand is None else spec.torque_Nm(1.0)}


def _config_text(raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:  # cannot happen: the config layer accepted these bytes as UTF-8 TOML
        return raw.decode("utf-8", "replace")
