"""Files in and out: reading a config's TOML (bytes, stdin, encodings, size and nesting bounds), one check of
an output path and one atomic write (init, plots, the report).

:func:`read_toml` turns a path or ``-`` into a parsed dict or one error per problem; :mod:`grasp2f.config`
validates the dict.

Writing: a uniquely named temporary file in the target folder (``tempfile.mkstemp``, so
concurrent writers never share one), then ``os.replace``: a reader sees the old
file or the new one, never a part, and an interrupted write leaves nothing
behind.  A new file gets the ordinary permissions (0666 & ~umask), a
rewritten one keeps its own; symlinks are written through.
"""

from __future__ import annotations

__all__ = ["check_output_path", "atomic_write", "atomic_write_text", "read_error", "read_toml", "CONFIG_MAX_BYTES",
           "CONFIG_MAX_DEPTH", "CONFIG_MAX_INT"]

import errno
import math
import os
import re
import stat
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from .errors import ConfigError, ConfigProblem, ModelError

_UMASK: list[int] = []


def _umask() -> int:
    if not _UMASK:  # read once: os.umask can only be read by setting it
        mask = os.umask(0o022)
        os.umask(mask)
        _UMASK.append(mask)
    return _UMASK[0]


def check_output_path(path: str | os.PathLike[str], option: str, example: str) -> None:
    """Refuse an output path that cannot be written, before any work is done.

    Raises :class:`ModelError` naming ``option`` (e.g. ``"--output"``): a folder
    (suggesting ``path/example``), a missing parent, a parent that is a file, an
    unwritable folder.
    """
    p = Path(path)
    if p.is_dir():
        raise ModelError(f"{option}: {p} is a folder; give a file name, e.g. {p / example}")
    if os.fspath(path).endswith(("/", os.sep)):  # "out.html/" names a folder, which does not exist
        raise ModelError(f"{option}: folder {os.fspath(path)} does not exist")
    parent = p.parent
    if not parent.exists():
        raise ModelError(f"{option}: folder {parent} does not exist")
    if not parent.is_dir():
        raise ModelError(f"{option}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ModelError(f"{option}: folder {parent} is not writable")


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], None]) -> None:
    """Call ``write(tmp)`` to fill a temporary file next to ``path``, then move it into place.

    As ``open(path, "w")`` would: a symbolic link is written through (its
    target replaced, the link kept; a loop of links is an ``OSError``), and a
    target that is not a regular file (``/dev/null``, a FIFO) is written in
    place, not replaced.  An existing file keeps its permission bits (not
    set-id bits); a new one gets 0666 less the umask.
    """
    target = os.path.realpath(os.fspath(path))
    if os.path.islink(target):  # realpath stops inside a loop of links
        raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), os.fspath(path))
    try:
        st = os.stat(target)
    except OSError:
        mode = 0o666 & ~_umask()
    else:
        if not stat.S_ISREG(st.st_mode):
            write(target)
            return
        mode = st.st_mode & 0o777
    folder = os.path.dirname(target)
    name = os.path.basename(target)
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=folder)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)  # mkstemp makes 0600
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """:func:`atomic_write` of UTF-8 text with Unix newlines."""

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)

    atomic_write(path, write)


def read_error(exc: OSError, kind: str) -> str:
    """The one-line reason an input file could not be opened (configs, trajectories).

    ``kind`` names what a file should be, e.g. ``"a TOML file"``.
    """
    if isinstance(exc, FileNotFoundError):
        return "no such file"
    if isinstance(exc, IsADirectoryError):
        return f"is a directory, not {kind}"
    if isinstance(exc, PermissionError):
        return "permission denied"
    return f"cannot read: {exc.strerror or exc}"


CONFIG_MAX_BYTES = 1 << 20
"""Largest config file read (1 MiB); a longer input is an error, never read whole."""
CONFIG_MAX_DEPTH = 16
"""Deepest nesting of tables and arrays accepted (a valid config needs 3)."""
CONFIG_MAX_INT = 2**53
"""Largest integer magnitude accepted (exact as a float); larger values are written as floats."""

_UTF8_BOM = b"\xef\xbb\xbf"


def _where(path: list) -> str:
    """Dotted field path of a nested value (``a.b[2]``), shortened for messages."""
    parts = []
    for p in path[:6]:
        if isinstance(p, int):
            parts.append(f"[{p}]")
        else:
            k = p if len(p) <= 40 else p[:40] + "…"
            parts.append(("." if parts else "") + k)
    return "".join(parts) + ("…" if len(path) > 6 else "")


def _int_text(v: int) -> str:
    digits = len(str(abs(v))) if abs(v) < 10**100 else None
    if digits is not None and digits <= 24:
        return str(v)
    approx = f"{math.log10(abs(v)):.0f}"
    return f"an integer of about 10^{approx}"


_AT_LINE = re.compile(r"\(at line (\d+), column \d+\)")


def _duplicate_hint(text: str, message: str) -> str:
    """For "Cannot overwrite a value": which key is given twice and where first (TOML takes each key once)."""
    m = _AT_LINE.search(message)
    if "overwrite" not in message or not m:
        return ""
    lines = text.splitlines()
    n = int(m.group(1))
    if not 1 <= n <= len(lines):
        return ""
    key = lines[n - 1].split("=", 1)[0].strip()
    if "=" not in lines[n - 1] or not key:
        return ""
    section, first = "", None
    for k, ln in enumerate(lines[:n - 1], 1):  # the same key earlier in the same table
        t = ln.strip()
        if t.startswith("["):
            section, first = t, None
        elif t.split("=", 1)[0].strip() == key and "=" in t:
            first = k
    where = f" (first on line {first})" if first is not None else ""
    return f": `{key}` is given twice{' in ' + section if section else ''}{where}; keep one of them"


def _structure_problems(data: dict) -> list[ConfigProblem]:
    """Nesting deeper than CONFIG_MAX_DEPTH and integers beyond ±CONFIG_MAX_INT (iterative, no recursion)."""
    problems: list[ConfigProblem] = []
    stack: list[tuple[Any, list[str | int], int]] = [(data, [], 0)]
    big = 0
    while stack:
        value, path, depth = stack.pop()
        if isinstance(value, (dict, list)):
            if depth > CONFIG_MAX_DEPTH:
                problems.append(ConfigProblem(_where(path), f"nested more than {CONFIG_MAX_DEPTH} levels deep "
                                              "(tables and arrays inside each other)"))
                continue
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend((v, [*path, k], depth + 1) for k, v in reversed(list(items)))
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > CONFIG_MAX_INT:
            big += 1
            if big <= 20:
                problems.append(ConfigProblem(_where(path), f"integer out of range: at most 2^53 = {CONFIG_MAX_INT} "
                                              f"in magnitude (got {_int_text(value)}); write larger values as "
                                              "floats, e.g. 1e20"))
    if big > 20:
        problems.append(ConfigProblem("", f"{big - 20} more integers out of range"))
    return problems


def read_toml(path: str | Path, stdin=None) -> tuple[dict, str]:
    """Read and parse TOML from a path or ``-`` (stdin); returns (dict, source).

    At most :data:`CONFIG_MAX_BYTES` (1 MiB) are read, so ``/dev/zero`` or a
    runaway pipe is an error, not an unbounded read.  A UTF-8 byte-order mark
    is accepted and dropped.  After parsing, nesting deeper than
    :data:`CONFIG_MAX_DEPTH` and integers larger than :data:`CONFIG_MAX_INT`
    in magnitude are errors (naming the field), so no later step recurses or
    overflows on them.

    Raises
    ------
    ConfigError
        Missing file, directory, unreadable bytes, too large, empty file,
        invalid TOML, too deep, integer out of range.
    StreamError
        ``-`` with stdin closed or unreadable.
    """
    import tomllib  # here: the writers above need no TOML parser

    from .errors import StreamError

    path = os.fspath(path)  # an int would be taken by open() for a file descriptor, and closed
    source = "<stdin>" if path == "-" else path
    cap = CONFIG_MAX_BYTES
    if not source:
        raise ConfigError("CONFIG", [ConfigProblem("", "the file name is empty")])

    def fail(msg: str) -> NoReturn:
        raise ConfigError(source, [ConfigProblem("", msg)])

    if path == "-":
        stream = stdin if stdin is not None else sys.stdin
        if stream is None:
            raise StreamError("cannot read the config from stdin: stdin is closed")
        stream = getattr(stream, "buffer", stream)
        try:
            got = stream.read(cap + 1)
        except OSError as exc:
            raise StreamError(f"cannot read the config from stdin: {exc.strerror or exc}") from None
        raw: bytes = got.encode() if isinstance(got, str) else bytes(got)
    else:
        try:
            with open(path, "rb") as fh:
                raw = fh.read(cap + 1)
        except OSError as exc:
            fail(read_error(exc, "a TOML file"))
    if len(raw) > cap:
        fail(f"larger than {cap // 2**20} MiB, the limit for a config file (is this the right file?)")
    if raw.startswith(_UTF8_BOM):
        raw = raw[len(_UTF8_BOM):]
    elif raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        fail(f"not UTF-8 text: it starts with a UTF-16 byte-order mark ({raw[0]:02X} {raw[1]:02X}); TOML files "
             "are UTF-8, save it as UTF-8")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        fail(f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); TOML files are UTF-8")
    if not text.strip():
        fail("empty file: a config needs at least [object] radius and [limits] friction (see `grasp2f init`)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        fail(f"invalid TOML: {exc}{_duplicate_hint(text, str(exc))}")
    except RecursionError:
        fail(f"nested more than {CONFIG_MAX_DEPTH} levels deep (tables and arrays inside each other)")
    except ValueError:  # Python's int-string digit limit (4300 digits), raised by tomllib as is
        fail(f"integer out of range: an integer literal has thousands of digits; at most 2^53 = {CONFIG_MAX_INT} "
             "in magnitude")
    problems = _structure_problems(data)
    if problems:
        raise ConfigError(source, problems)
    return data, source
