"""Writing output files: one check of an output path and one atomic write (init, plots, the report).

A uniquely named temporary file in the target folder (``tempfile.mkstemp``, so
concurrent writers never share one), then ``os.replace``: a reader sees the old
file or the new one, never a part, and an interrupted write leaves nothing
behind.  The file gets the ordinary permissions (0666 & ~umask).
"""

from __future__ import annotations

__all__ = ["check_output_path", "atomic_write", "atomic_write_text", "read_error"]

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import ModelError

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
    parent = p.parent
    if not parent.exists():
        raise ModelError(f"{option}: folder {parent} does not exist")
    if not parent.is_dir():
        raise ModelError(f"{option}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ModelError(f"{option}: folder {parent} is not writable")


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], None]) -> None:
    """Call ``write(tmp)`` to fill a temporary file next to ``path``, then move it into place.

    A symbolic link is written through (its target replaced, the link kept), as
    ``open(path, "w")`` would; an existing file keeps its permission bits, a new
    one gets 0666 less the umask.
    """
    target = os.path.realpath(os.fspath(path))
    folder = os.path.dirname(target)
    name = os.path.basename(target)
    try:
        mode = os.stat(target).st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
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
