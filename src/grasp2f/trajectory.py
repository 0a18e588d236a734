"""Trajectory CSV files for ``grasp2f motion``: reading and validation.

A trajectory is a header row naming the columns, then one row per sample.
Columns (SI units; all but ``t`` optional, default 0):

============  =======  ======================================================
column        unit     meaning
============  =======  ======================================================
``t``         s        time, strictly increasing
``ax, ay``    m/s²     acceleration of the object centre, world frame (y up)
``hand_deg``  degrees  angle of the palm x-axis from the world x-axis, CCW
``alpha_dd``  rad/s²   angular acceleration of the object, CCW
``fx, fy``    N        applied force through the centre, world frame
``mz``        N·m      applied moment, CCW
============  =======  ======================================================

Fields are separated by commas; spaces around a field are ignored; header
names may be double-quoted.  Blank lines and lines whose first non-blank
character is ``#`` are skipped (comments), before and after the header.
Numbers are decimal (``1``, ``-0.5``, ``2.5e-3``) and finite.

Every problem is a :class:`~grasp2f.errors.ConfigError` whose source is
``FILE:LINE`` and whose field is the column, so the command line prints
``error: FILE:LINE: COLUMN: message`` — the first problem in the file, which
is where a person starts fixing it.

The file is read in blocks (:func:`iter_trajectory`), so a long trajectory
is never held in memory at once; numbers are converted by numpy's C parser
(:func:`numpy.loadtxt`), and a block that fails is bisected to the first bad
line, which is then diagnosed field by field with the same parser.
"""

from __future__ import annotations

__all__ = ["COLUMNS", "UNITS", "Trajectory", "iter_trajectory", "read_trajectory", "SpooledTrajectory",
           "spool_trajectory"]

import difflib
import io
import sys
import tempfile
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import IO, NoReturn, Self, TextIO, cast

import numpy as np
from numpy.typing import ArrayLike

from .errors import ConfigError, ConfigProblem, StreamError
from .files import read_error

COLUMNS = ("t", "ax", "ay", "hand_deg", "alpha_dd", "fx", "fy", "mz")
"""The trajectory columns, in their canonical order."""

UNITS = {"t": "s", "ax": "m/s²", "ay": "m/s²", "hand_deg": "deg", "alpha_dd": "rad/s²", "fx": "N", "fy": "N",
         "mz": "N·m"}
"""The unit of each column."""

DEFAULT_BLOCK = 65536
"""Samples per block when reading (bounded memory, vectorised work)."""

Source = str | PathLike[str]
"""A trajectory file: a path, or ``"-"`` for standard input."""

Stdin = IO[bytes] | IO[str]
"""A stream read instead of ``sys.stdin`` (binary, or text already decoded)."""


@dataclass(frozen=True)
class Trajectory:
    """Samples of a trajectory (a whole file or one block of it).

    Attributes
    ----------
    source : str
        The file name (``"<stdin>"`` for standard input).
    columns : tuple of str
        The columns the file gives, in file order (the others are 0).
    t, ax, ay, hand_deg, alpha_dd, fx, fy, mz : ndarray, shape (n,)
        The samples, in the units of :data:`UNITS`.
    lines : ndarray of int, shape (n,)
        The line number (1-based) of each sample in the file.
    """

    source: str
    columns: tuple[str, ...]
    t: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    hand_deg: np.ndarray
    alpha_dd: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    lines: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @classmethod
    def from_arrays(cls, t: ArrayLike, *, ax: ArrayLike = 0.0, ay: ArrayLike = 0.0, hand_deg: ArrayLike = 0.0,
                    alpha_dd: ArrayLike = 0.0, fx: ArrayLike = 0.0, fy: ArrayLike = 0.0, mz: ArrayLike = 0.0,
                    source: str = "<arrays>") -> Trajectory:
        """A trajectory from arrays (scalars broadcast to the length of ``t``).

        Raises
        ------
        ConfigError
            Non-finite values, ``t`` not strictly increasing or empty, or a
            shape that does not match ``t``.
        """
        tt = np.atleast_1d(np.asarray(t, float))
        n = tt.shape[0]
        if tt.ndim != 1 or n == 0:
            raise ConfigError(source, [ConfigProblem("t", f"must be a non-empty 1-D array (got shape {tt.shape})")])
        vals: dict[str, np.ndarray] = {}
        for name, v in (("ax", ax), ("ay", ay), ("hand_deg", hand_deg), ("alpha_dd", alpha_dd), ("fx", fx),
                        ("fy", fy), ("mz", mz)):
            a = np.asarray(v, float)
            try:
                vals[name] = np.array(np.broadcast_to(a, (n,)))
            except ValueError:
                raise ConfigError(source, [ConfigProblem(
                    name, f"must have the length of t ({n}) (got shape {a.shape})")]) from None
        for name, a in (("t", tt), *vals.items()):
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise ConfigError(source, [ConfigProblem(
                    name, f"must be finite (got {float(a[bad[0]])} at sample {int(bad[0])})")])
        step = np.flatnonzero(tt[1:] <= tt[:-1])  # compared, not subtracted: −1.7e308 … 1.7e308 increases
        if step.size:
            k = step[0] + 1
            raise ConfigError(source, [ConfigProblem(
                "t", f"must increase (got {float(tt[k])!r} after {float(tt[k - 1])!r} at sample {k})")])
        return cls(source, COLUMNS, tt, lines=np.arange(1, n + 1), **vals)


def _checked(source, block) -> int:
    """``block`` as an int ≥ 1, after checking that ``source`` is a path or "-" (:class:`ModelError` naming them)."""
    from .checks import check_count
    from .errors import ModelError

    if not isinstance(source, (str, PathLike)):
        raise ModelError(f"source must be a file path or '-' for stdin (got {type(source).__name__}: {source!r})")
    return check_count(block, "block")


def _open(source: Source, stdin: Stdin | None) -> tuple[io.TextIOBase | TextIO, str]:
    """(text stream, display name); text decoded as UTF-8, bad bytes kept as surrogates."""
    if str(source) == "-":
        given: Stdin | None = stdin if stdin is not None else sys.stdin
        if given is None:
            raise StreamError("cannot read the trajectory from stdin: stdin is closed")
        raw = getattr(given, "buffer", given)
        if isinstance(raw, io.TextIOBase):
            return raw, "<stdin>"
        binary = cast("IO[bytes]", raw)  # not a text stream: bytes (a sys.stdin.buffer or a BytesIO)
        return io.TextIOWrapper(binary, encoding="utf-8", errors="surrogateescape", newline=None), "<stdin>"
    name = str(source)

    def fail(msg: str) -> NoReturn:
        raise ConfigError(name, [ConfigProblem("", msg)])

    try:
        return open(Path(source), encoding="utf-8", errors="surrogateescape", newline=None), name
    except OSError as exc:
        fail(read_error(exc, "a trajectory CSV file"))


def _fail(name: str, line: int, column: str, message: str) -> NoReturn:
    raise ConfigError(f"{name}:{line}", [ConfigProblem(column, message)])


def _shown(text: str) -> str:
    text = text.strip()
    if len(text) > 40:
        text = text[:40] + "…"
    return repr(text)


def _header(name: str, line_no: int, text: str) -> tuple[str, ...]:
    cells = [c.strip() for c in text.split(",")]
    cols: list[str] = []
    for k, cell in enumerate(cells):
        if len(cell) >= 2 and cell[0] == cell[-1] == '"':
            cell = cell[1:-1].strip()
        if not cell:
            _fail(name, line_no, f"column {k + 1}", f"empty column name; allowed: {', '.join(COLUMNS)}")
        if any("\udc80" <= ch <= "\udcff" for ch in cell):
            _fail(name, line_no, f"column {k + 1}", "not UTF-8 text; trajectory files are UTF-8")
        if cell not in COLUMNS:
            hint = ""
            if any(sep in cell for sep in ";\t|"):
                hint = " (fields are separated by commas)"
            else:
                close = difflib.get_close_matches(cell, COLUMNS, n=1, cutoff=0.6)
                if close:
                    hint = f" (did you mean '{close[0]}'?)"
            _fail(name, line_no, cell, f"unknown column{hint}; allowed: {', '.join(COLUMNS)}")
        if cell in cols:
            _fail(name, line_no, cell, f"duplicate column (also column {cols.index(cell) + 1})")
        cols.append(cell)
    if "t" not in cols:
        _fail(name, line_no, "t", f"required column missing (the header has {', '.join(cols)})")
    return tuple(cols)


def _parse_field(text: str) -> float | None:
    """One field with the block parser: float, or None when it is not a number."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            v = np.loadtxt([text], delimiter=",", comments=None, ndmin=1, dtype=float)
        except ValueError:
            return None
    return float(v[0]) if v.shape == (1,) else None


def _diagnose(name: str, line_no: int, text: str, cols: tuple[str, ...]) -> None:
    """Raise the first problem of one data line (or return if it has none)."""
    fields = text.split(",")
    n = len(cols)
    if len(fields) > n:
        _fail(name, line_no, f"column {n + 1}",
              f"extra field {_shown(fields[n])}: the header has {n} column{'s' if n > 1 else ''} ({', '.join(cols)})")
    for k, col in enumerate(cols):
        if k >= len(fields):
            _fail(name, line_no, col, f"missing value (the row has {len(fields)} of {n} fields)")
        f = fields[k]
        if not f.strip():
            _fail(name, line_no, col, "missing value (an empty field)")
        if any("\udc80" <= ch <= "\udcff" for ch in f):
            _fail(name, line_no, col, "not UTF-8 text; trajectory files are UTF-8")
        v = _parse_field(f)
        if v is None:
            _fail(name, line_no, col, f"not a number (got {_shown(f)})")
        if not np.isfinite(v):
            _fail(name, line_no, col, f"must be a finite number (got {_shown(f)})")


def _convert(texts: list[str]) -> np.ndarray | None:
    """Parse data lines with numpy's C parser; None when any line fails."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return np.loadtxt(texts, delimiter=",", comments=None, ndmin=2, dtype=float)
        except ValueError:
            return None


def _block_values(name: str, texts: list[str], lines: list[int], cols: tuple[str, ...]) -> np.ndarray:
    """(len(texts), len(cols)) float array, or raise at the first bad line."""
    n = len(cols)
    arr = _convert(texts)
    if arr is not None and arr.shape == (len(texts), n) and np.all(np.isfinite(arr)):
        return arr
    # find the first bad line by bisection (each half re-parsed), then diagnose it
    lo, hi = 0, len(texts)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        part = _convert(texts[lo:mid])
        if part is not None and part.shape == (mid - lo, n) and np.all(np.isfinite(part)):
            lo = mid
        else:
            hi = mid
    _diagnose(name, lines[lo], texts[lo], cols)
    # the line alone parses: it differs from its block in the number of fields
    _fail(name, lines[lo], "column 1", f"cannot be parsed: {_shown(texts[lo])}")


def iter_trajectory(source: Source, *, block: int = DEFAULT_BLOCK, stdin: Stdin | None = None) -> Iterator[Trajectory]:
    """Read a trajectory CSV in blocks of at most ``block`` samples.

    Parameters
    ----------
    source : str or Path
        The CSV file, or ``"-"`` for standard input.
    block : int
        Samples per yielded block (≥ 1); memory is O(block).
    stdin : binary or text stream, optional
        Read instead of ``sys.stdin`` when ``source`` is ``"-"``.

    Yields
    ------
    Trajectory
        Consecutive blocks; ``t`` increases strictly across blocks too.

    Raises
    ------
    ConfigError
        At the first problem: source ``"FILE:LINE"``, field the column.
    """
    block = _checked(source, block)
    stream, name = _open(source, stdin)
    try:
        yield from _blocks(stream, name, block)
    finally:
        if str(source) != "-":
            stream.close()


def _blocks(stream: Iterable[str], name: str, block: int) -> Iterator[Trajectory]:
    cols: tuple[str, ...] | None = None
    line_no = 0
    texts: list[str] = []
    lines: list[int] = []
    t_last: float | None = None
    t_line: int | None = None
    count = 0
    try:
        it = iter(stream)
        for raw in it:
            line_no += 1
            if line_no == 1 and raw.startswith("\ufeff"):
                raw = raw[1:]
            if line_no == 1 and raw[:2] in ("\udcff\udcfe", "\udcfe\udcff"):
                _fail(name, 1, "column 1", "not UTF-8 text: it starts with a UTF-16 byte-order mark; save the CSV "
                      "as UTF-8")
            text = raw.rstrip("\r\n")
            s = text.strip()
            if not s or s[0] == "#":
                continue
            if cols is None:
                cols = _header(name, line_no, text)
                continue
            texts.append(text)
            lines.append(line_no)
            if len(texts) >= block:
                out, t_last, t_line = _make(name, cols, texts, lines, t_last, t_line)
                count += len(texts)
                texts, lines = [], []
                yield out
    except UnicodeDecodeError:  # pragma: no cover - surrogateescape keeps bad bytes
        _fail(name, line_no + 1, "column 1", "not UTF-8 text; trajectory files are UTF-8")
    except OSError as exc:
        if name == "<stdin>":
            raise StreamError(f"cannot read the trajectory from stdin: {exc.strerror or exc}") from None
        raise ConfigError(name, [ConfigProblem("", f"cannot read: {exc.strerror or exc}")]) from None
    if cols is None:
        _fail(name, max(line_no, 1), "t", "empty file: expected a header row naming the columns ("
              + ", ".join(COLUMNS) + "), then one row per sample")
    if texts:
        out, t_last, t_line = _make(name, cols, texts, lines, t_last, t_line)
        count += len(texts)
        yield out
    if count == 0:
        _fail(name, line_no + 1, "t", "no samples: the file has a header but no data rows")


def _make(name: str, cols: tuple[str, ...], texts: list[str], lines: list[int], t_last: float | None,
          t_line: int | None) -> tuple[Trajectory, float, int]:
    arr = _block_values(name, texts, lines, cols)
    ln = np.asarray(lines, np.int64)
    data = {c: np.zeros(len(texts)) for c in COLUMNS}
    for k, c in enumerate(cols):
        data[c] = np.ascontiguousarray(arr[:, k])
    t = data["t"]
    prev = np.concatenate([[t_last], t[:-1]]) if t_last is not None else np.concatenate([[-np.inf], t[:-1]])
    bad = np.flatnonzero(t <= prev)
    if bad.size:
        k = bad[0]
        before_line = t_line if k == 0 else ln[k - 1]
        _fail(name, ln[k], "t", f"must increase: got {float(t[k])!r} after {float(prev[k])!r} on line {before_line}")
    return Trajectory(name, cols, lines=ln, **data), float(t[-1]), int(ln[-1])


def read_trajectory(source: Source, *, stdin: Stdin | None = None) -> Trajectory:
    """Read a whole trajectory CSV (see :func:`iter_trajectory` for blocks).

    Raises
    ------
    ConfigError
        At the first problem: source ``"FILE:LINE"``, field the column.
    """
    parts = list(iter_trajectory(source, stdin=stdin))
    first = parts[0]
    cat = {c: np.concatenate([getattr(p, c) for p in parts]) for c in COLUMNS + ("lines",)}
    return Trajectory(first.source, first.columns, **cat)


_FIELDS = COLUMNS + ("lines",)


class SpooledTrajectory:
    """A trajectory read and validated to the end, kept in a temporary file.

    Iterating yields the blocks again (as :class:`Trajectory`), read back from
    the temporary binary file, so memory stays O(block) and a bad line is
    found before any result is written.  Use :func:`spool_trajectory`.

    Attributes
    ----------
    source : str
    columns : tuple of str
    samples : int
    """

    def __init__(self, source: Source, *, block: int = DEFAULT_BLOCK, stdin: Stdin | None = None,
                 dir: str | PathLike[str] | None = None) -> None:
        self._file = tempfile.TemporaryFile(prefix="grasp2f-trajectory-", dir=dir)
        self._sizes: list[int] = []
        self.source: str = ""
        self.columns: tuple[str, ...] = ()
        try:
            for part in iter_trajectory(source, block=block, stdin=stdin):
                if not self._sizes:
                    self.source, self.columns = part.source, part.columns
                np.stack([np.asarray(getattr(part, f), float) for f in _FIELDS], axis=-1).tofile(self._file)
                self._sizes.append(len(part))
        except BaseException:
            self._file.close()
            raise
        self.samples = int(sum(self._sizes))

    def __iter__(self) -> Iterator[Trajectory]:
        self._file.seek(0)
        k = len(_FIELDS)
        for n in self._sizes:
            arr = np.fromfile(self._file, dtype=float, count=n * k).reshape(n, k)
            cols = {f: np.ascontiguousarray(arr[:, i]) for i, f in enumerate(_FIELDS)}
            cols["lines"] = cols["lines"].astype(np.int64)
            yield Trajectory(self.source, self.columns, **cols)

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def spool_trajectory(source: Source, *, block: int = DEFAULT_BLOCK, stdin: Stdin | None = None,
                     dir: str | PathLike[str] | None = None) -> SpooledTrajectory:
    """Read and validate a whole trajectory CSV into a temporary file (see :class:`SpooledTrajectory`).

    For streaming output: every problem in the file is raised (as
    :class:`~grasp2f.errors.ConfigError`) before the first result exists.

    Raises
    ------
    ConfigError
    """
    return SpooledTrajectory(source, block=block, stdin=stdin, dir=dir)
