"""Exceptions raised by the numeric core and the config loader.

The core never prints or exits; :mod:`grasp2f.cli.exits` translates these exceptions into
messages on stderr and exit codes (see :class:`grasp2f.cli.exits.ExitCode`).
"""

from __future__ import annotations

__all__ = ["Grasp2fError", "ModelError", "ConfigError", "ConfigProblem", "StreamError", "printable"]

from collections.abc import Callable
from dataclasses import dataclass

# Characters that would break "one line per problem", drive the terminal, or hide or reorder text:
# C0/C1 controls and DEL, line/paragraph separators, every format character (Unicode category Cf:
# bidirectional controls, zero-width spaces and joiners, the byte-order mark U+FEFF, the soft hyphen),
# noncharacters, and surrogates.  The same escaping serves the terminal and the HTML report.
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}
_LAYOUT = frozenset("\n\r\t")


def _escaped(ch: str, category: Callable[[str], str]) -> str | None:
    """The escape of one character that :func:`printable` does not let through, else None."""
    o = ord(ch)
    if ch in _NAMED:
        return _NAMED[ch]
    if o < 0x20 or 0x7F <= o <= 0x9F:
        return f"\\x{o:02x}"
    if 0xDC80 <= o <= 0xDCFF:  # a file-name byte that is not UTF-8 (surrogateescape)
        return f"\\x{o - 0xDC00:02x}"
    cat = category(ch)
    if cat in ("Cf", "Cs", "Zl", "Zp") or 0xFDD0 <= o <= 0xFDEF or (o & 0xFFFE) == 0xFFFE:
        return f"\\u{o:04x}" if o <= 0xFFFF else f"\\U{o:08x}"
    return None


def printable(text: str, *, lines: bool = False) -> str:
    """``text`` with every control and invisible formatting character escaped, so it shows as inert text.

    Newline, CR and tab become ``\\n``, ``\\r``, ``\\t``; other C0/C1 controls and
    DEL become ``\\xNN`` (ESC is ``\\x1b``, BEL ``\\x07``); U+2028/U+2029, every
    format character (the bidirectional controls U+202A–U+202E and U+2066–U+2069,
    U+200E/U+200F, the zero-width U+200B–U+200D and U+2060, the byte-order mark
    U+FEFF, …), noncharacters (U+FFFE, U+FFFF, …) and lone surrogates become
    ``\\uNNNN`` (``\\UNNNNNNNN`` above U+FFFF); a file-name byte that is not UTF-8
    (decoded by Python as a lone surrogate U+DC80–U+DCFF) is shown as the byte,
    ``\\xNN``.  Backslashes are left as they are (a Windows path or a TeX title stays
    readable), so the escaping is for display, not reversible.

    ``lines``: keep newline, CR and tab as they are (a multi-line text shown as a
    block, such as a config file in the HTML report); everything else as above.
    The terminal's messages (:mod:`grasp2f.cli.exits`) and the report's every text
    (:mod:`grasp2f.cli.report`) go through this one function.
    """
    if text.isprintable():
        return text
    from unicodedata import category

    out = []
    for ch in text:
        if ch.isprintable() or (lines and ch in _LAYOUT):
            out.append(ch)
            continue
        esc = _escaped(ch, category)
        out.append(ch if esc is None else esc)
    return "".join(out)


class Grasp2fError(Exception):
    """Base class of every error grasp2f raises on purpose."""


class StreamError(Grasp2fError):
    """A standard stream cannot be used: stdin is closed or unreadable.

    Not a problem with the input's content (that is :class:`ConfigError`) but
    with the process's environment; the command line exits 1 for it, as for
    an unwritable stdout.
    """


class ModelError(Grasp2fError, ValueError):
    """A model or argument handed to the numeric core is unusable.

    Examples: a torque limit without a hand, a squeeze that is negative, an
    unknown ``vary`` name.  Physical impossibilities (an unreachable contact, a
    grasp that violates a constraint) are *results*, never this exception.
    """


@dataclass(frozen=True)
class ConfigProblem:
    """One problem found in a configuration file.

    Attributes
    ----------
    field : str
        Dotted path of the offending key, e.g. ``"limits.friction"``; empty for
        problems with the file as a whole (unreadable, invalid TOML).
    message : str
        What is wrong and what is allowed, e.g. ``"must be ≥ 0 (got -0.5)"``.
    """

    field: str
    message: str


class ConfigError(Grasp2fError):
    """A configuration could not be read or validated.

    Carries *every* problem found (not just the first) and the source it came
    from (a path, ``"<stdin>"`` or ``"<dict>"``).
    """

    def __init__(self, source: str, problems: list[ConfigProblem]):
        self.source = source
        self.problems = list(problems)
        super().__init__(
            "; ".join(f"{p.field}: {p.message}" if p.field else p.message for p in self.problems)
        )

    def lines(self) -> list[str]:
        """One ``error: SOURCE: FIELD: MESSAGE`` line per problem, control characters escaped."""
        out = []
        for p in self.problems:
            where = f"{self.source}: {p.field}" if p.field else self.source
            out.append(printable(f"error: {where}: {p.message}"))
        return out
