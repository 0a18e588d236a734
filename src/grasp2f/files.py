"""Writing output files: one check of an output path and one atomic write (init, plots, the report).

A uniquely named temporary file in the target folder (``tempfile.mkstemp``, so
concurrent writers never share one), then ``os.replace``: a reader sees the old
file or the new one, never a part, and an interrupted write leaves nothing
behind.  A new file gets the ordinary permissions (0666 & ~umask), a
rewritten one keeps its own; symlinks are written through.
"""

from __future__ import annotations

__all__ = ["check_output_path", "atomic_write", "atomic_write_text", "read_error"]

import errno
import os
import stat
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
