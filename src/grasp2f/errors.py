"""Exceptions raised by the numeric core and the config loader.

The core never prints or exits; ``cli.py`` translates these exceptions into
messages on stderr and exit codes (see :class:`grasp2f.cli.ExitCode`).
"""

from __future__ import annotations

__all__ = ["Grasp2fError", "ModelError", "ConfigError", "ConfigProblem"]

from dataclasses import dataclass


class Grasp2fError(Exception):
    """Base class of every error grasp2f raises on purpose."""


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
        """One ``error: SOURCE: FIELD: MESSAGE`` line per problem."""
        out = []
        for p in self.problems:
            where = f"{self.source}: {p.field}" if p.field else self.source
            out.append(f"error: {where}: {p.message}")
        return out
