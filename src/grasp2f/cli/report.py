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
import json
import os
import re
import shlex
import sys
import warnings
from collections.abc import Iterable, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, NotRequired, TypeAlias, TypedDict

from ..files import atomic_write_text, check_output_path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..config import Spec
    from ..feasible import FeasibleResult
    from ..intervals import IntervalSet
    from ..motion import MotionResult
    from ..tolerance import ToleranceResult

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

_VERB = {"friction": ("slips", "slip"), "unisense": ("lifts off", "lift off"),
         "crush": ("reaches its crush limit", "reach their crush limits"),
         "torque": ("saturates", "saturate"), "reach": ("runs out of reach", "run out of reach"),
         "clearance": ("collides", "collide")}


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
    """What :func:`collect` computes: documents, their objects, the commands that print them."""

    docs: dict[str, JSONDoc]
    objects: ReportObjects
    commands: dict[str, str]
    spec_opt: Spec | None
    trajectory: TrajectoryInfo | None


class _MotionRun(TypedDict):
    doc: JSONDoc
    result: MotionResult
    sha256: str | None
    nbytes: int | None


class Cell(TypedDict):
    """A table cell: numbers (``range`` cells pair them as lo … hi) or text, and ``sub``: a line below."""

    nums: list[_Num]
    text: str
    cls: str
    range: bool
    sub: str


Row: TypeAlias = list[Cell]

Bindings: TypeAlias = tuple[tuple[str, ...], tuple[str, ...]]
"""(lo_binding, hi_binding) of one interval."""


class Table(TypedDict):
    """A table of the page, as the template draws it."""

    id: str
    doc: str
    caption: str
    caption_nums: list[_Num]
    head: list[str]
    rows: list[Row]
    deviation: NotRequired[list[_Num]]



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
    objs: ReportObjects = {}
    # grasp2f motion CONFIG TRAJECTORY [--angle --squeeze] --json (first: a bad file fails before the long work)
    traj = None
    if trajectory is not None:
        traj = _motion(spec, trajectory)
        docs["motion"], objs["motion"] = traj["doc"], traj["result"]
    spec.need_grasp("report")
    # grasp2f feasible CONFIG --json
    out = documents.feasible(spec, grid_points=GRID_POINTS)
    docs["feasible"], objs["feasible"] = out.document, out.result
    # grasp2f tolerance / evaluate CONFIG [--angle --squeeze] --json
    docs["tolerance"], docs["evaluate"], objs["tolerance"] = _tolerance_and_state(spec)
    # grasp2f squeeze CONFIG --angles LO:HI:STEP --json
    docs["squeeze"] = documents.squeeze(spec, range_values(SQUEEZE_ANGLES, "--angles")).document
    # grasp2f optimize CONFIG --json
    docs["optimize"] = documents.optimize(spec).document
    # the optimum, re-read from the same bytes with --angle/--squeeze as the cited command gives them
    spec_opt, opt_grasp = _optimum_spec(spec, raw, overrides, docs["optimize"]["best"])
    if spec_opt is not None:
        docs["tolerance_opt"], docs["evaluate_opt"], objs["tolerance_opt"] = _tolerance_and_state(spec_opt)
    # grasp2f envelope CONFIG [--angle --squeeze] --json
    docs["envelope"] = documents.envelope(spec, ENVELOPE_STEP, command="report").document
    # grasp2f check CONFIG --json (the resolved config)
    docs["check"] = check_doc(spec)
    commands = _commands(spec.source, _grasp_opts(spec, angle, squeeze), opt_grasp)
    if traj is not None and trajectory is not None:
        commands["motion"] = _motion_command(spec, trajectory, angle, squeeze) + " --json"
    info: TrajectoryInfo | None = None
    if traj is not None and trajectory is not None:
        info = {"source": trajectory, "sha256": traj["sha256"], "nbytes": traj["nbytes"]}
    return {"docs": docs, "objects": objs, "commands": commands, "spec_opt": spec_opt, "trajectory": info}


def _tolerance_and_state(s: Spec) -> tuple[JSONDoc, JSONDoc, ToleranceResult]:
    """``grasp2f tolerance`` and ``grasp2f evaluate`` at the spec's grasp: their documents, and the bands."""
    from . import documents

    tol = documents.tolerance(s, command="report")
    return tol.document, documents.evaluate(s, command="report").document, tol.result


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
    """``grasp2f motion CONFIG TRAJECTORY --json``: the same calls, keeping the samples for the plot."""
    from ..errors import ModelError

    try:
        from ..motion import body_of
        from ..motion import motion as run_motion
        from ..trajectory import DEFAULT_BLOCK, iter_trajectory
        from .render_json import motion_doc
    except ImportError:
        raise ModelError("--trajectory: this version of grasp2f has no motion feature (`grasp2f motion`)") from None
    if spec.source == "<stdin>" and trajectory == "-":
        raise ModelError("--trajectory: cannot be - when CONFIG is - too (standard input can be read only once)")
    body = body_of(spec)
    data = _read_stdin_trajectory() if trajectory == "-" else None
    stdin = None if data is None else io.BytesIO(data)
    res = run_motion(spec, iter_trajectory(trajectory, block=DEFAULT_BLOCK, stdin=stdin), body=body,
                     block=DEFAULT_BLOCK, keep_samples=True)
    if data is None and trajectory != "-":
        try:
            data = Path(trajectory).read_bytes()
        except OSError:
            data = None
    return {"doc": motion_doc(spec, res), "result": res,
            "sha256": None if data is None else hashlib.sha256(data).hexdigest(),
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


# -------------------------------------------------------------- formatting
def _deg(v: float | None) -> str:
    return "—" if v is None else f"{v:.3f}°".replace("-", "−")


def _g(v: float | None, lo_end: bool = False) -> str:
    if v is None:
        return "−∞" if lo_end else "∞"
    if v == 0:
        return "0"
    return f"{v:.6g}".replace("-", "−")


def _signed_deg(v: float) -> str:
    return f"{v:+.3f}°".replace("-", "−")


_NUMBERED = re.compile(r"^(.*?)(\w+) (\d+)((?: .*)?)$")


def compact(names: Iterable[str]) -> str:
    """Group names that differ only in one number.

    ("torque joint 1", "torque joint 4") → "torque joints 1, 4";
    ("clearance finger 1 distal link", "clearance finger 2 distal link") →
    "clearance fingers 1, 2 distal link"; other names stay as they are.
    """
    groups: dict[tuple[str, str | None, str | None], list[str]] = {}  # (head, word, tail) → the numbers
    for name in names:
        m = _NUMBERED.match(name)
        key = (m.group(1), m.group(2), m.group(4)) if m else (name, None, None)
        groups.setdefault(key, []).append(m.group(3) if m else "")
    parts = []
    for (head, word, tail), nums in groups.items():
        if word is None:
            parts.append(head)
        elif len(nums) == 1:
            parts.append(f"{head}{word} {nums[0]}{tail}")
        else:
            parts.append(f"{head}{word}s {', '.join(sorted(nums, key=int))}{tail}")
    return "; ".join(parts)


def _phrase(names: Sequence[str]) -> str:
    """Bindings with what happens there: "friction contact 2 slips"."""
    if not names:
        return "nothing binds"
    out = []
    groups: dict[str, list[str]] = {}
    for n in names:
        groups.setdefault(n.split(" ", 1)[0], []).append(n)
    for fam, ns in groups.items():
        c = compact(ns)
        plural = len(ns) > 1
        verb = _VERB.get(fam, ("binds", "bind"))[1 if plural else 0]
        out.append(f"{c} {verb}")
    return " and ".join(out)


class _Num:
    """One number in a table: text shown, full value and its JSON path."""

    __slots__ = ("path", "text", "unit", "value")

    def __init__(self, text: str, value: object, path: str, unit: str = "") -> None:
        self.text, self.value, self.path, self.unit = text, value, path, unit

    @property
    def data_value(self) -> str:
        return "null" if self.value is None else json.dumps(self.value)


def _n(doc: str, path: Sequence[str | int], value: Any, fmt: str, unit: str = "", lo_end: bool = False) -> _Num:
    p = f"{doc}:" + "/".join(str(x) for x in path)
    if fmt == "deg":
        text = _deg(value)
    elif fmt == "sdeg":
        text = _signed_deg(value)
    else:
        text = _g(value, lo_end)
    return _Num(text, value, p, unit)


def _cell(*nums: _Num | None, text: str = "", cls: str = "", sub: str = "") -> Cell:
    """A table cell: numbers (``range`` cells pair them as lo … hi) or text, and ``sub``: a line below (a binding)."""
    return {"nums": [n for n in nums if n is not None], "text": text, "cls": cls, "range": "range" in cls.split(),
            "sub": sub}


def _interval_rows(doc_name: str, base: list[str | int], pairs: list[list[float | None]], bindings: list[Bindings],
                   fmt: str, label: str, lo_text: str, hi_text: str,
                   si: tuple[list[str | int], str, list[list[float | None]]] | None = None, cls: str = "") -> list[Row]:
    """Rows of one constraint's interval set (``pairs`` from the doc, ``bindings`` [(lo_b, hi_b)])."""
    rows = []
    if not pairs:
        return [[_cell(text=label, cls="name " + cls), _cell(text="none", cls="bad"), _cell()]]
    for i, (lo, hi) in enumerate(pairs):
        lb, hb = bindings[i] if i < len(bindings) else ((), ())
        lo_c = [_n(doc_name, base + [i, 0], lo, fmt, lo_end=True)]
        hi_c = [_n(doc_name, base + [i, 1], hi, fmt)]
        if si is not None:  # (path of the SI twin list in the same doc, unit, the list)
            si_base, unit, si_pairs = si
            lo_c.append(_n(doc_name, si_base + [i, 0], si_pairs[i][0], "g", unit, lo_end=True))
            hi_c.append(_n(doc_name, si_base + [i, 1], si_pairs[i][1], "g", unit))
        rows.append([_cell(text=label if i == 0 else "", cls="name " + cls),
                     _cell(*lo_c, cls="num", sub=compact(lb) if lb else lo_text),
                     _cell(*hi_c, cls="num", sub=compact(hb) if hb else hi_text)])
    return rows


def _bind_pairs(iset: IntervalSet) -> list[Bindings]:
    return [(iv.lo_binding, iv.hi_binding) for iv in iset]


def _dict_bind_pairs(ivs: list[JSONDoc]) -> list[Bindings]:
    return [(tuple(d["lo_binding"]), tuple(d["hi_binding"])) for d in ivs]


# ------------------------------------------------------------------ tables
def _feasible_tables(spec: Spec, data: ReportData) -> list[Table]:
    doc, res = data["docs"]["feasible"], data["objects"]["feasible"]
    out: list[Table] = []
    for k, (item, r) in enumerate(zip(doc["results"], res, strict=True)):
        cap = [_n("feasible", ["results", k, "squeeze"], item["squeeze"], "g")]
        if spec.is_si:
            cap.append(_n("feasible", ["results", k, "squeeze_N"], item["squeeze_N"], "g", "N"))
        rows = _interval_rows("feasible", ["results", k, "feasible_deg"], item["feasible_deg"],
                              _dict_bind_pairs(item["feasible"]), "deg", "all constraints", "θ → 0°", "θ → 180°",
                              cls="all")
        for fam, pairs in item["constraints"].items():
            rows += _interval_rows("feasible", ["results", k, "constraints", fam], pairs,
                                   _bind_pairs(r.families[fam]), "deg", fam, "θ → 0°", "θ → 180°")
        out.append({"id": f"table-feasible-{k}", "doc": "feasible", "caption_nums": cap,
                    "caption": "Feasible grasp angles θ at squeeze λ' =",
                    "head": ["constraint", "from θ, bound by", "to θ, bound by"], "rows": rows})
    return out


_TOL_VARS = (("alpha", "band_deg", "deg", "load direction α", "α"),
             ("force", "band", "g", "load magnitude F* = F / F_nom", "F*"),
             ("moment", "band", "g", "load moment M* = M / (r F_nom)", "M*"))


def _tolerance_tables(spec: Spec, data: ReportData) -> list[Table]:
    doc, res = data["docs"]["tolerance"], data["objects"]["tolerance"]
    out: list[Table] = []
    for var, key, fmt, title, sym in _TOL_VARS:
        if var not in doc:
            continue
        d, band = doc[var], getattr(res, var)
        si: tuple[list[str | int], str, list[list[float | None]]] | None = None
        if spec.is_si and var == "force":
            si = ([var, "band_N"], "N", d["band_N"])
        if spec.is_si and var == "moment":
            si = ([var, "band_Nm"], "N·m", d["band_Nm"])
        lo_t, hi_t = ("0°", "360°") if var == "alpha" else (("F* = 0", "unbounded") if var == "force"
                                                             else ("unbounded", "unbounded"))
        rows = _interval_rows("tolerance", [var, key], d[key], _dict_bind_pairs(d["intervals"]), fmt,
                              "all constraints", lo_t, hi_t, si=si, cls="all")
        for fam, pairs in d["constraints"].items():
            rows += _interval_rows("tolerance", [var, "constraints", fam], pairs, _bind_pairs(band.families[fam]),
                                   fmt, fam, lo_t, hi_t)
        cap = [_n("tolerance", [var, "nominal"], d["nominal"], fmt)]
        extra = []
        if var == "alpha" and d.get("deviation_deg") is not None:
            extra = [_n("tolerance", [var, "deviation_deg", 0], d["deviation_deg"][0], "sdeg"),
                     _n("tolerance", [var, "deviation_deg", 1], d["deviation_deg"][1], "sdeg")]
        out.append({"id": f"table-tolerance-{var}", "doc": "tolerance", "caption": f"Tolerable {title}; nominal",
                    "caption_nums": cap, "deviation": extra,
                    "head": ["constraint", f"from {sym}, bound by", f"to {sym}, bound by"], "rows": rows})
    return out


def _state_tables(spec: Spec, data: ReportData) -> list[Table]:
    """The candidate's state (``grasp2f evaluate``): contacts, joints, every margin."""
    ev = data["docs"]["evaluate"]
    out: list[Table] = []
    rows = []
    for i, c in enumerate(ev["contacts"]):
        cells = [_cell(text=f"contact {c['contact']}", cls="name"),
                 _cell(_n("evaluate", ["contacts", i, "normal"], c["normal"], "g"),
                       _n("evaluate", ["contacts", i, "normal_N"], c["normal_N"], "g", "N") if spec.is_si else None,
                       cls="num"),
                 _cell(_n("evaluate", ["contacts", i, "tangential"], c["tangential"], "g"),
                       _n("evaluate", ["contacts", i, "tangential_N"], c["tangential_N"], "g", "N")
                       if spec.is_si else None, cls="num"),
                 _cell(_n("evaluate", ["contacts", i, "friction_angle_deg"], c["friction_angle_deg"], "deg"),
                       cls="num"),
                 _cell(_n("evaluate", ["contacts", i, "friction_limit_deg"], c["friction_limit_deg"], "deg"),
                       cls="num")]
        rows.append(cells)
    out.append({"id": "table-contacts", "doc": "evaluate", "caption": "Contact forces at the candidate grasp",
                "caption_nums": [], "head": ["", "normal C'n", "tangential C't", "friction angle β", "limit arctan μ"],
                "rows": rows})
    if "torques" in ev:
        rows = []
        for (jk, jv), (tk, tv) in zip(ev["joints_deg"].items(), ev["torques"].items(), strict=True):
            rows.append([_cell(text=tk.replace("joint", "joint "), cls="name"),
                         _cell(_n("evaluate", ["joints_deg", jk], jv, "deg"), cls="num"),
                         _cell(_n("evaluate", ["torques", tk], tv, "g"),
                               _n("evaluate", ["torques_Nm", tk], ev["torques_Nm"][tk], "g", "N·m")
                               if spec.is_si else None, cls="num")])
        out.append({"id": "table-joints", "doc": "evaluate", "caption": "Joint angles and torques",
                    "caption_nums": [], "head": ["joint", "angle φ", "torque τ' = τ / (a F_nom)"], "rows": rows})
    rows = []
    for i, c in enumerate(ev["constraints"]):
        rows.append([_cell(text=c["name"], cls="name"), _cell(text=c["family"]),
                     _cell(_n("evaluate", ["constraints", i, "margin"], c["margin"], "g"), cls="num"),
                     _cell(text="holds" if c["holds"] else "violated", cls="ok" if c["holds"] else "bad")])
    out.append({"id": "table-margins", "doc": "evaluate", "caption": "Every constraint's margin at the nominal load",
                "caption_nums": [], "head": ["constraint", "family", "margin", ""], "rows": rows})
    return out


def _squeeze_table(spec: Spec, data: ReportData) -> Table:
    doc = data["docs"]["squeeze"]
    rows = []
    key = "interval"
    for i, it in enumerate(doc["sweep"]):
        t = it["angle_deg"]
        if abs(t / SQUEEZE_TABLE_EVERY - round(t / SQUEEZE_TABLE_EVERY)) > 1e-9:
            continue
        th = _cell(_n("squeeze", ["sweep", i, "angle_deg"], t, "deg"), cls="num")
        if it[key] is None:
            rows.append([th, _cell(text="none", cls="bad", sub="conflict: " + compact(it["conflict"])), _cell()])
            continue
        lo = [_n("squeeze", ["sweep", i, key, 0], it[key][0], "g")]
        hi = [_n("squeeze", ["sweep", i, key, 1], it[key][1], "g")]
        if spec.is_si:
            lo.append(_n("squeeze", ["sweep", i, "interval_N", 0], it["interval_N"][0], "g", "N"))
            hi.append(_n("squeeze", ["sweep", i, "interval_N", 1], it["interval_N"][1], "g", "N"))
        rows.append([th, _cell(*lo, cls="num", sub=compact(it["lo_binding"]) or "λ′ ≥ 0"),
                     _cell(*hi, cls="num", sub=compact(it["hi_binding"]) or "unbounded")])
    return {"id": "table-squeeze", "doc": "squeeze", "caption": f"Squeeze interval every {SQUEEZE_TABLE_EVERY:g}° "
            "of θ (the figure and the cited JSON have every degree)", "caption_nums": [],
            "head": ["θ", "λ' min, bound by", "λ' max, bound by"], "rows": rows}


def _alpha_dev_cells(doc_name: str, tol: JSONDoc) -> Cell:
    a = tol.get("alpha")
    if a is None or a.get("deviation_deg") is None:
        return _cell(text="fails", cls="bad")
    lo, hi = a["deviation_deg"]
    return _cell(_n(doc_name, ["alpha", "deviation_deg", 0], lo, "sdeg"),
                 _n(doc_name, ["alpha", "deviation_deg", 1], hi, "sdeg"), cls="num range")


def _band_cell(doc_name: str, tol: JSONDoc, var: str, key: str) -> Cell:
    d = tol.get(var)
    if d is None or not d[key]:
        return _cell(text="none", cls="bad")
    nums = []
    for i, (lo, hi) in enumerate(d[key]):
        nums += [_n(doc_name, [var, key, i, 0], lo, "g", lo_end=True), _n(doc_name, [var, key, i, 1], hi, "g")]
    return _cell(*nums, cls="num range")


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
        sq = [_n(e, ["grasp", "squeeze"], g["squeeze"], "g")]
        if spec.is_si:
            sq.append(_n(e, ["grasp", "squeeze_N"], g["squeeze_N"], "g", "N"))
        cols.append([
            _cell(_n(e, ["grasp", "angle_deg"], g["angle_deg"], "deg"), cls="num"),
            _cell(*sq, cls="num"),
            _cell(text="holds" if ev["holds"] else "FAILS", cls="ok" if ev["holds"] else "bad"),
            _alpha_dev_cells(t, tol),
            _band_cell(t, tol, "force", "band"),
            _band_cell(t, tol, "moment", "band"),
            _cell(_n(e, ["quality", "disturbance_radius"], q["disturbance_radius"], "g"), cls="num"),
            _cell(_n(e, ["quality", "epsilon_l1"], q["epsilon_l1"], "g"), cls="num"),
            _cell(text="yes" if q["force_closure"] else "no"),
        ])
    labels = ["grasp angle θ", "squeeze λ'", "nominal load", "α deviation", "F* band", "M* band",
              "disturbance radius", "ε (L1)", "force closure"]
    rows = [[_cell(text=lab, cls="name")] + [c[k] for c in cols] for k, lab in enumerate(labels)]
    return {"id": "table-compare", "doc": "", "caption": f"The candidate against the optimum by {opt['index']}",
            "caption_nums": [], "head": ["", "candidate", "optimum"], "rows": rows}


def _optimize_table(spec: Spec, data: ReportData) -> Table:
    doc = data["docs"]["optimize"]
    rows = []
    entries: list[tuple[str, JSONDoc, list[str | int]]] = [("best", doc["best"], ["best"])] if doc["best"] else []
    entries += [(f"local optimum {i + 1}", o, ["others", i]) for i, o in enumerate(doc["others"])]
    for label, o, base in entries:
        sq = [_n("optimize", base + ["squeeze"], o["squeeze"], "g")]
        if spec.is_si:
            sq.append(_n("optimize", base + ["squeeze_N"], o["squeeze_N"], "g", "N"))
        rows.append([_cell(text=label, cls="name"), _cell(_n("optimize", base + ["angle_deg"], o["angle_deg"], "deg"),
                                                          cls="num"),
                     _cell(*sq, cls="num"), _cell(_n("optimize", base + ["value"], o["value"], "g"), cls="num"),
                     _cell(text=compact(o["active"]), cls="bind")])
    return {"id": "table-optimize", "doc": "optimize", "caption": f"Optimum by {doc['index']} over θ and "
            "λ' ∈ [0, λ'max]; λ'max", "caption_nums": [_n("optimize", ["squeeze_max"], doc["squeeze_max"], "g")],
            "head": ["", "θ", "λ'", doc["index"], "active constraints"], "rows": rows}


def _envelope_table(spec: Spec, data: ReportData) -> Table:
    doc = data["docs"]["envelope"]
    rows = []
    for i, d in enumerate(doc["directions"]):
        a = _cell(_n("envelope", ["directions", i, "angle_deg"], d["angle_deg"], "deg"), cls="num")
        if not d["force_band"]:
            rows.append([a, _cell(text="none", cls="bad"), _cell()])
            continue
        for j, (lo, hi) in enumerate(d["force_band"]):
            iv = d["intervals"][j]
            lo_c = [_n("envelope", ["directions", i, "force_band", j, 0], lo, "g", lo_end=True)]
            hi_c = [_n("envelope", ["directions", i, "force_band", j, 1], hi, "g")]
            if spec.is_si:
                lo_c.append(_n("envelope", ["directions", i, "force_band_N", j, 0], d["force_band_N"][j][0], "g",
                               "N", lo_end=True))
                hi_c.append(_n("envelope", ["directions", i, "force_band_N", j, 1], d["force_band_N"][j][1], "g",
                               "N"))
            rows.append([a if j == 0 else _cell(), _cell(*lo_c, cls="num", sub=compact(iv["lo_binding"]) or "F* = 0"),
                         _cell(*hi_c, cls="num", sub=compact(iv["hi_binding"]) or "unbounded")])
    return {"id": "table-envelope", "doc": "envelope", "caption": f"Tolerable F* for each load direction α "
            f"(step {doc['step_deg']:g}°)", "caption_nums": [],
            "head": ["α", "from F*, bound by", "to F*, bound by"], "rows": rows}


#: Constraint families that depend on θ only, not on the load (as ``grasp2f motion`` shows them).
_GEOMETRIC = ("reach", "clearance")


def _t(v: float | None) -> str:
    return "θ only" if v is None else f"{v:.4g} s"


def _motion_tables(spec: Spec, data: ReportData) -> list[Table]:
    """The ``grasp2f motion`` summary: verdict, squeeze window, speed, loads and closest approaches."""
    d = data["docs"]["motion"]
    return [_motion_summary_table(spec, d), _motion_load_table(d), _motion_margin_table(d)]


def _motion_summary_table(spec: Spec, d: JSONDoc) -> Table:
    """Verdict, first failure, squeeze window and speed factor along the move."""
    unit = "N" if spec.is_si else ""

    def sq_cells(base: list[str | int], pair: list[float | None] | None) -> Cell:
        if pair is None:
            return _cell(text="none", cls="bad")
        return _cell(_n("motion", base + [0], pair[0], "g"), _n("motion", base + [1], pair[1], "g"), cls="num range")

    verdict_text = "holds at every sample" if d["holds"] else f"fails at {d['failures']} of {d['samples']} samples"
    rows = [
        [_cell(text="samples", cls="name"), _cell(_n("motion", ["samples"], d["samples"], "g"), cls="num")],
        [_cell(text="time span (s)", cls="name"),
         _cell(_n("motion", ["trajectory", "t_range", 0], d["trajectory"]["t_range"][0], "g"),
               _n("motion", ["trajectory", "t_range", 1], d["trajectory"]["t_range"][1], "g"), cls="num range")],
        [_cell(text="verdict", cls="name"), _cell(text=verdict_text, cls="ok" if d["holds"] else "bad")],
    ]
    if d["first_failure"] is not None:
        rows.append([_cell(text="first failure (s)", cls="name"),
                     _cell(_n("motion", ["first_failure", "t"], d["first_failure"]["t"], "g"), cls="num")])
        rows.append([_cell(text="violated there", cls="name"),
                     _cell(text=compact(d["first_failure"]["violated"]), cls="bind")])
    rows.append([_cell(text="held at rest (static)", cls="name"),
                 _cell(text="yes" if d["static_holds"] else "no", cls="ok" if d["static_holds"] else "bad")])
    rows.append([_cell(text=f"constant squeeze that holds throughout{' (N)' if unit else ''}", cls="name"),
                 sq_cells(["squeeze_window"], d["squeeze_window"])])
    rows.append([_cell(text="chosen squeeze inside it", cls="name"),
                 _cell(text="yes" if d["squeeze_in_window"] else "no",
                       cls="ok" if d["squeeze_in_window"] else "bad")])
    if d["speed_factor"] is not None:
        rows.append([_cell(text="could run faster by", cls="name"),
                     _cell(_n("motion", ["speed_factor"], d["speed_factor"], "g"), cls="num")])
    if d["accel_limit"] is not None:
        rows.append([_cell(text="then the limit is", cls="name"),
                     _cell(text=f"{compact([d['accel_limit']['constraint']])} at t = {_t(d['accel_limit']['t'])}",
                           cls="bind")])
    return {"id": "table-motion", "doc": "motion", "caption": "Along the trajectory", "caption_nums": [],
            "head": ["", ""], "rows": rows}


def _motion_load_table(d: JSONDoc) -> Table:
    """Smallest and largest F*, M* and α deviation along the move, with their times."""
    rows = []
    names = {"force": "F* = |F_ext| / (m g)", "moment": "M* = M / (r m g)", "deviation_deg": "α − α₀ (degrees)"}
    for key, v in d["load"].items():
        lo = [_n("motion", ["load", key, "min"], v["min"], "g")]
        hi = [_n("motion", ["load", key, "max"], v["max"], "g")]
        for k2, u in (("_N", "N"), ("_Nm", "N·m")):
            if f"min{k2}" in v:
                lo.append(_n("motion", ["load", key, f"min{k2}"], v[f"min{k2}"], "g", u))
                hi.append(_n("motion", ["load", key, f"max{k2}"], v[f"max{k2}"], "g", u))
        rows.append([_cell(text=names.get(key, key), cls="name"), _cell(*lo, cls="num"),
                     _cell(_n("motion", ["load", key, "min_t"], v["min_t"], "g"), cls="num"),
                     _cell(*hi, cls="num"), _cell(_n("motion", ["load", key, "max_t"], v["max_t"], "g"), cls="num")])
    return {"id": "table-motion-load", "doc": "motion", "caption": "Load along the move (object frame)",
            "caption_nums": [], "head": ["quantity", "min", "at t (s)", "max", "at t (s)"], "rows": rows}


def _motion_margin_table(d: JSONDoc) -> Table:
    """Each constraint's smallest margin along the move, the closest first."""
    rows = []
    for i, c in sorted(enumerate(d["constraints"]), key=lambda ic: (ic[1]["min_margin"] is None,
                                                                   ic[1]["min_margin"] or 0.0)):
        ok = c["min_margin"] is not None and c["min_margin"] >= 0
        rows.append([_cell(text=c["name"], cls="name"),
                     _cell(_n("motion", ["constraints", i, "min_margin"], c["min_margin"], "g"), cls="num"),
                     _cell(text="θ only", cls="bind") if c["t"] is None or c["name"].split(" ")[0] in _GEOMETRIC
                     else _cell(_n("motion", ["constraints", i, "t"], c["t"], "g"), cls="num"),
                     _cell(text="holds" if ok else "violated", cls="ok" if ok else "bad")])
    return {"id": "table-motion-margins", "doc": "motion", "caption": "Closest approach of each constraint "
            "(smallest margin along the move)", "caption_nums": [], "head": ["constraint", "min margin", "at t (s)",
                                                                             ""], "rows": rows}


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
    lt = f"α = {load['angle_deg']:g}°, F* = {load['force']:g}, M* = {load['moment']:g}"
    if not tol["reachable"]:
        return [f"{head} cannot be reached by the fingers; no load is held."]
    if not tol["holds_at_nominal"]:
        return [f"{head} FAILS under the nominal load ({lt}): {_phrase(tol['violated_at_nominal'])}."]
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
                             f"{_phrase(iv['hi_binding'])}.")
    m = tol.get("moment")
    if m is not None:
        for iv in m["intervals"]:
            m0 = load["moment"]
            if (iv["lo"] is None or iv["lo"] <= m0) and (iv["hi"] is None or iv["hi"] >= m0):
                lo_t = "−∞" if iv["lo"] is None else f"{iv['lo']:.4g}".replace("-", "−")
                hi_t = "∞" if iv["hi"] is None else f"{iv['hi']:.4g}".replace("-", "−")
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
        return f"The load direction may swing ±{hi:.3g}° before {_phrase(lb)}."
    if abs(lo + hi) < 1e-9:
        return (f"The load direction may swing ±{hi:.3g}°: clockwise until {_phrase(lb)}, "
                f"counter-clockwise until {_phrase(hb)}.")
    return (f"The load direction may swing from {lo:+.3g}° (until {_phrase(lb)}) to "
            f"{hi:+.3g}° (until {_phrase(hb)}).".replace("-", "−"))


def _motion_sentence(mo: JSONDoc) -> str:
    """Whether the grasp holds along the trajectory, and how much faster it could run."""
    t0, t1 = mo["trajectory"]["t_range"]
    where = f"Along {mo['trajectory']['source']} ({mo['samples']} samples, t = {t0:g} … {t1:g} s)"
    if mo["holds"]:
        return f"{where} it holds at every sample" + (
            f"; the move could run {mo['speed_factor']:.3g}× faster before "
            f"{_phrase([mo['accel_limit']['constraint']])} (t = {_t(mo['accel_limit']['t'])})."
            if mo["speed_factor"] is not None and mo["accel_limit"] is not None else ".")
    ff = mo["first_failure"]
    return f"{where} it fails at {mo['failures']} samples, first at t = {ff['t']:g} s: {_phrase(ff['violated'])}."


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
    """The resolved config as TOML, arrays on one line (tables of scalars and arrays; tomli_w for values)."""
    import tomli_w

    def val(v: object) -> str:
        if isinstance(v, list) and all(not isinstance(x, (list, dict)) for x in v):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return tomli_w.dumps({"v": v}).split("=", 1)[1].strip()

    out = []
    for sec, body in d.items():
        if not isinstance(body, dict):
            out.append(f"{sec} = {val(body)}")
            continue
        out.append(f"\n[{sec}]")
        out += [f"{k} = {val(v)}" for k, v in body.items()]
    return "\n".join(out).strip() + "\n"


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
    fs = spec.force_scale
    if not spec.is_si or fs is None:  # (an SI config always has its F_nom)
        return None
    p = spec.problem
    return {"force_N": fs, "mass_kg": spec.mass_kg, "gravity": spec.gravity, "moment_Nm": p.radius * fs,
            "torque_Nm": None if p.hand is None else p.hand.palm_width * fs}


def _config_text(raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:  # cannot happen: the config layer accepted these bytes as UTF-8 TOML
        return raw.decode("utf-8", "replace")
