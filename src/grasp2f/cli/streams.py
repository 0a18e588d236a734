"""Standard output as a well-behaved Unix tool uses it.

During a run ``sys.stdout`` is a :class:`GuardedStdout`: any ``OSError`` on a
write (``| head`` closed the pipe, ``> /dev/full``) becomes
:class:`OutputFailed`, which ends the run wherever it happens;
:func:`output_failed` then ends it quietly (a broken pipe: exit 0, as ripgrep
does) or with one line (exit 1).  :func:`write_whole` never leaves half a line
on Ctrl-C.  :func:`stdout_console` and :func:`stderr_console` are the only rich
consoles (no colour when ``NO_COLOR`` is set or the stream is not a terminal).
"""

from __future__ import annotations

import errno
import os
import sys

from .exits import ExitCode, error

__all__ = ["ClosedStdout", "GuardedStdout", "OutputFailed", "mute", "output_failed", "stderr_console",
           "stdout_console", "write_whole"]


class OutputFailed(BaseException):
    """stdout could not be written; ends the run wherever it happens.

    A ``BaseException`` (like ``KeyboardInterrupt``) so that no ``except
    Exception`` on the way — ours, rich's or click's — turns it into an
    internal error or swallows it.
    """

    def __init__(self, error: OSError):
        super().__init__(error)
        self.error = error


class ClosedStdout:
    """Stands in for ``sys.stdout`` when the process started with fd 1 closed (``>&-``)."""

    encoding = "utf-8"
    errors = "strict"

    def write(self, text):
        if not isinstance(text, str):
            raise TypeError("write() argument must be str")
        if text:
            raise OSError(errno.EBADF, "stdout is closed")
        return 0

    def flush(self):
        pass

    def isatty(self):
        return False

    def fileno(self):
        import io

        raise io.UnsupportedOperation("stdout is closed")


class GuardedStdout:
    """``sys.stdout`` during a run: an ``OSError`` on write or flush becomes :class:`OutputFailed`."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise OutputFailed(exc) from None

    def writelines(self, lines):
        for line in lines:
            self.write(line)

    def flush(self):
        try:
            self._stream.flush()
        except OSError as exc:
            raise OutputFailed(exc) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def mute(stream) -> None:
    """Point ``stream``'s file descriptor at /dev/null.

    After a failed write the buffer still holds data, and the interpreter
    flushes it at exit; with fd 1 on /dev/null that flush succeeds instead of
    printing "Exception ignored … BrokenPipeError" (the Python docs' "Note on
    SIGPIPE").  Streams without a descriptor (CliRunner's) are left alone.
    """
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def output_failed(stream, exc: OSError) -> int:
    """The exit code of a run whose stdout failed; one line on stderr unless the reader just left."""
    mute(stream)
    if exc.errno == errno.EPIPE:
        # The reader went away (`| head -1`): the user asked for less output, nothing
        # failed.  End quietly with 0, as ripgrep does (git dies of SIGPIPE, 141);
        # with `set -o pipefail` a pipeline into `head` then still succeeds.
        return ExitCode.OK
    error(f"error: cannot write output: {exc.strerror or exc}")
    return ExitCode.INTERNAL


def write_whole(text: str) -> None:
    """Write and flush ``text`` (whole lines) with Ctrl-C held until it is out.

    Streaming commands write thousands of lines per call; a SIGINT inside the
    OS write would leave half a line on stdout.  SIGINT is blocked for the
    write and delivered right after (``KeyboardInterrupt`` at a line boundary).
    """
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _no_color() -> bool | None:
    return bool(os.environ.get("NO_COLOR")) or None


def stdout_console():
    """The rich console for tables: a terminal's width; piped, no wrapping at 80 but a 120-column cap."""
    from rich.console import Console

    width = None if sys.stdout.isatty() or os.environ.get("COLUMNS") else 120
    return Console(highlight=False, no_color=_no_color(), width=width)


def stderr_console():
    """The rich console for progress bars on stderr."""
    from rich.console import Console

    return Console(stderr=True, highlight=False, no_color=_no_color())
