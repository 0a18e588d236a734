"""Exceptions raised by the numeric core and the config loader.

The core never prints or exits; :mod:`grasp2f.cli.exits` translates these exceptions into
messages on stderr and exit codes (see :class:`grasp2f.cli.exits.ExitCode`).
"""

from __future__ import annotations

__all__ = ["Grasp2fError", "ModelError", "ConfigError", "ConfigProblem", "StreamError", "printable"]

from dataclasses import dataclass

# Characters that would break "one line per problem" or drive the terminal:
# C0/C1 controls and DEL, line/paragraph separators, bidirectional overrides.
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}
_BIDI = frozenset("\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def printable(text: str) -> str:
    """``text`` with every control character escaped, so it prints as one inert line.

    Newline, CR and tab become ``\\n``, ``\\r``, ``\\t``; other C0/C1 controls and
    DEL become ``\\xNN`` (ESC is ``\\x1b``); U+2028/U+2029 and the bidirectional
    controls become ``\\uNNNN``; a file-name byte that is not UTF-8 (decoded by
    Python as a lone surrogate U+DC80–U+DCFF) is shown as the byte, ``\\xNN``.
    Backslashes are left as they are (a Windows path or a TeX title stays
    readable), so the escaping is for display, not reversible.
    """
    if text.isprintable():
        return text
    out = []
    for ch in text:
        o = ord(ch)
        if ch in _NAMED:
            out.append(_NAMED[ch])
        elif o < 0x20 or 0x7F <= o <= 0x9F:
            out.append(f"\\x{o:02x}")
        elif 0xDC80 <= o <= 0xDCFF:
            out.append(f"\\x{o - 0xDC00:02x}")
        elif 0xD800 <= o <= 0xDFFF or o in (0x2028, 0x2029) or ch in _BIDI:
            out.append(f"\\u{o:04x}")
        else:
            out.append(ch)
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
