"""The one parser of ``LO:HI`` and ``LO:HI:STEP`` ranges on the command line.

Used by ``withstand --alpha/--force/--moment``, ``squeeze --angles`` and
``sweep --set KEY=LO:HI:STEP``, so each range is read, checked and reported
the same way: ``error: --set 'grasp.angle_deg=2:1:1': LO must not exceed HI
(got LO 2, HI 1)``.
"""

from __future__ import annotations

import math
import re

from ..errors import ModelError

__all__ = ["DECIMAL", "NONFINITE", "grasp_angles", "parse_range", "range_values"]

#: A number as the command line writes it: ASCII decimal digits (``1``, ``-0.25``, ``1e-3``).  ``float()``
#: alone also takes ``'١'``, full-width digits and ``'1_0'``, which are refused.
DECIMAL = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?", re.ASCII)
#: ``inf`` and ``nan``: floats, parsed so that the check of finiteness names them.
NONFINITE = re.compile(r"[+-]?(inf|infinity|nan)", re.ASCII | re.IGNORECASE)


def parse_range(text: str, where: str, *, n: int = 2, arc: bool = False,
                max_points: int = 100_000) -> tuple[float, ...]:
    """Parse ``LO:HI`` (n = 2; a single ``V`` means V:V) or ``LO:HI:STEP`` (n = 3).

    Parameters
    ----------
    text : str
        The range as written.
    where : str
        What the messages name, e.g. ``"--alpha"`` or ``"--set 'k=0:1:0.1'"``.
    arc : bool
        An angle range, counter-clockwise from LO to HI: HI < LO is the arc
        through 0° (``350:10`` is the 20° around 0°).
    max_points : int
        Most values a ``STEP`` may give.

    Raises
    ------
    ModelError
        Naming ``where``, the part and the value.
    """
    form = "LO:HI:STEP" if n == 3 else "LO:HI"
    parts = [p.strip() for p in text.split(":")]
    if len(parts) == 1 and n == 2:
        parts = parts * 2
    if len(parts) != n:
        raise ModelError(f"{where}: expected {form} (got '{text}')")
    vals = []
    for name, part in zip(("LO", "HI", "STEP"), parts):
        if not (DECIMAL.fullmatch(part) or NONFINITE.fullmatch(part)):
            raise ModelError(f"{where}: {name} '{part}' is not a number (decimal digits 0-9, e.g. 0.25)")
        v = float(part)
        if not math.isfinite(v):
            raise ModelError(f"{where}: {name} must be a finite number (got {part})")
        vals.append(v)
    if vals[1] < vals[0] and not arc:
        raise ModelError(f"{where}: LO must not exceed HI (got LO {parts[0]}, HI {parts[1]})")
    if n == 3:
        lo, hi, step = vals
        if step <= 0:
            raise ModelError(f"{where}: STEP must be > 0 (got {parts[2]})")
        count = (hi - lo) / step  # a float: a tiny STEP must not become a 300-digit integer
        if not count < max_points:
            if not math.isfinite(count):
                raise ModelError(f"{where}: HI − LO is larger than the largest float; narrow the range")
            raise ModelError(f"{where}: STEP {parts[2]} gives {count + 1:.3g} values, at most {max_points} "
                             f"are allowed (use STEP ≥ {(hi - lo) / (max_points - 1):.3g})")
    return tuple(vals)


def range_values(text: str, where: str, *, max_points: int = 100_000) -> list[float]:
    """The values of ``LO:HI:STEP``: LO + k·STEP up to HI, each rounded to the decimals written.

    ``0.2:1.5:0.1`` gives 0.3, not 0.30000000000000004 (the float nearest the
    decimal the user means, equal to what ``0.3`` parses to, so ``jq
    'select(.x == 0.3)'`` matches); a value never passes HI.
    """
    lo, hi, step = parse_range(text, where, n=3, max_points=max_points)
    places = max(_decimals(p) for p in text.split(":"))
    count = math.floor((hi - lo) / step + 1e-9) + 1
    return [min(round(lo + k * step, places), hi) for k in range(count)]


def _decimals(text: str) -> int:
    """Decimal places of a number as written: '0.25' → 2, '1e-3' → 3, '10' → 0."""
    from decimal import Decimal, InvalidOperation

    try:
        exp = Decimal(text.strip()).as_tuple().exponent
    except InvalidOperation:
        return 0
    return max(0, -exp) if isinstance(exp, int) else 0


def grasp_angles(text: str, option: str = "--angles") -> list[float]:
    """The grasp angles θ of ``LO:HI:STEP`` (:func:`range_values`), each inside the open domain
    [1e-9°, 180° − 1e-9°]; :class:`~grasp2f.ModelError` naming the option otherwise."""
    from ..checks import THETA_EDGE_DEG

    where = f"{option} '{text}'"
    thetas = range_values(text, where)
    if not (THETA_EDGE_DEG <= thetas[0] and thetas[-1] <= 180.0 - THETA_EDGE_DEG):
        raise ModelError(f"{where}: θ must stay inside [{THETA_EDGE_DEG:g}°, 180° − {THETA_EDGE_DEG:g}°]")
    return thetas
