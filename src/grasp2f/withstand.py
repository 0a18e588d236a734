"""Does a grasp hold for *every* load in a box?  Exact worst case.

At a fixed grasp (θ, λ') each row is 2 sin θ · margin = C + F g(α) + c_M M*
with g(α) = A cos α + B sin α = R cos(α − φ).  Its minimum over the box
α ∈ arc, F* ∈ [F_lo, F_hi], M* ∈ [M_lo, M_hi] separates:

* over α: g is smallest at an arc end or at α = φ + 180° if that lies on the
  arc;
* over F*: F g_min is smallest at F_lo if g_min ≥ 0, else at F_hi;
* over M*: at M_lo if c_M ≥ 0, else at M_hi.

The grasp withstands the box exactly when every row's minimum is ≥ 0.
"""

from __future__ import annotations

__all__ = ["RowWorst", "WithstandResult", "withstand"]

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_pair, check_rtol, check_squeeze, check_theta
from .constraints import margin_model
from .errors import ModelError
from .evaluate import evaluate
from .problem import VERDICT_RTOL, GraspProblem, as_problem


@dataclass(frozen=True)
class RowWorst:
    """The smallest margin of one constraint row over the box and where."""

    name: str
    margin: float
    angle_deg: float
    force: float
    moment: float


@dataclass(frozen=True)
class WithstandResult:
    """Verdict of :func:`withstand`.

    Attributes
    ----------
    holds : bool
        Every load of the box is withstood.
    worst : RowWorst or None
        The row with the smallest margin over the box (margins in F_nom
        units, τ' for torques) and the load where it is attained; None when a
        finger cannot reach (then ``unreachable`` names it).
    rows : list of RowWorst
        Per constraint name, its own worst case.
    """

    angle_deg: float
    squeeze: float
    alpha: tuple[float, float]
    force: tuple[float, float]
    moment: tuple[float, float]
    holds: bool
    worst: RowWorst | None
    rows: list[RowWorst]
    unreachable: tuple[str, ...]


def _arc_min(A, B, start, length):
    """min of A cos α + B sin α over α ∈ [start, start + length] (degrees)."""
    def g(a):
        r = math.radians(a)
        return A * math.cos(r) + B * math.sin(r)

    cands = [start, start + length]
    if A or B:
        amin = math.degrees(math.atan2(B, A)) + 180.0
        k = (amin - start) % 360.0
        if k <= length:
            cands.append(start + k)
    vals = [(g(a), a) for a in cands]
    v, a = min(vals)
    return v, a % 360.0


def withstand(problem: GraspProblem, angle_deg: float, squeeze: float, alpha=(180.0, 180.0),
              force=(1.0, 1.0), moment=(0.0, 0.0), *, zero_rtol: float = VERDICT_RTOL) -> WithstandResult:
    """Exact worst case of every constraint over a box of loads.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg, squeeze : float
        The grasp (θ in degrees, in [1e-9°, 180° − 1e-9°]; λ' ≥ 0, finite), held fixed.
    alpha : (float, float)
        Load direction arc from ``alpha[0]`` counter-clockwise to ``alpha[1]``
        (finite degrees, at most 360° long); ``alpha[1] < alpha[0]`` is an arc
        through 0°, e.g. (350, 10).
    force : (float, float)
        F* range, finite, 0 ≤ lo ≤ hi.
    moment : (float, float)
        M* range, finite, lo ≤ hi.
    zero_rtol : float
        Rounding allowance of the closed-form minimum of each row over the box
        (≥ −zero_rtol × the sum of the sizes of its terms; default
        :data:`~grasp2f.problem.VERDICT_RTOL`).  The verdict itself is that of
        :func:`~grasp2f.evaluate` at every row's worst load, with no allowance.

    Returns
    -------
    WithstandResult
        ``holds`` only where evaluate holds at every worst load; each row's
        ``margin`` is evaluate's margin of that constraint at its worst load.

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    α ∈ [150°, 210°] with F* up to 1.5 is too much for the thesis grasp: the
    crush limit of contact 2 fails first, at α = 210°, F* = 1.5:

    >>> from grasp2f import load_config, withstand
    >>> res = withstand(load_config("configs/whalen1988.toml"), 135.0, 1.0, alpha=(150, 210), force=(0.5, 1.5))
    >>> res.holds, res.worst.name, res.worst.angle_deg, res.worst.force
    (False, 'crush contact 2', 210.0, 1.5)
    """
    problem = as_problem(problem)
    box = check_box(alpha, force, moment)
    angle_deg, squeeze, zero_rtol = check_theta(angle_deg), check_squeeze(squeeze), check_rtol(zero_rtol, "zero_rtol")
    (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi) = box
    mm = margin_model(problem, math.radians(angle_deg))
    # a nan clearance row belongs to an unreachable finger, whose reach row is named
    geo = mm.constraints[mm.n_load:]
    bad_reach = tuple(dict.fromkeys(c.name for c, m in zip(geo, mm.reach) if np.isfinite(m) and m < 0))
    common = (float(angle_deg), float(squeeze), (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi))
    if bad_reach:
        return WithstandResult(*common, False, None, [], bad_reach)
    with np.errstate(over="ignore"):  # a limit near the largest float: its margin is too large to be a float
        found = [_row_worst(row, c.name, float(squeeze), box, float(w / mm.scale), zero_rtol)
                 for row, c, w in zip(mm.coefficients, mm.constraints, mm.weights)]
    # the verdict of evaluate at every row's worst load: what a user checking the answer sees there
    ev = evaluate(problem, float(angle_deg), float(squeeze), np.array([rw.angle_deg for rw, _ in found]),
                  np.array([rw.force for rw, _ in found]), np.array([rw.moment for rw, _ in found]))
    col = {nm: k for k, nm in enumerate(ev.names)}
    ok = all(holds for _, holds in found) and bool(np.all(ev.holds))
    per_name: dict[str, RowWorst] = {}
    for k, (rw, _) in enumerate(found):
        rw = RowWorst(rw.name, float(ev.margins[k, col[rw.name]]), rw.angle_deg, rw.force, rw.moment)
        if rw.name not in per_name or rw.margin < per_name[rw.name].margin:
            per_name[rw.name] = rw
    rows = list(per_name.values())
    worst = min(rows, key=lambda r: r.margin)
    return WithstandResult(*common, ok, worst, rows, ())


Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]


def check_box(alpha, force, moment) -> Box:
    """The load box of :func:`withstand` (and :func:`~grasp2f.require_box`), checked and normalised.

    ``alpha`` is an arc (lo, hi) in degrees, hi < lo passing through 0°
    (returned with hi moved up by 360° so that lo ≤ hi ≤ lo + 360°);
    ``force`` a F* range 0 ≤ lo ≤ hi; ``moment`` a M* range lo ≤ hi.  Any
    other value is a :class:`~grasp2f.ModelError` naming it.
    """
    alpha, force, moment = check_pair(alpha, "alpha"), check_pair(force, "force", lo=0.0), check_pair(moment, "moment")
    return _check_box(alpha, force, moment)


def _check_box(alpha, force, moment) -> Box:
    """Validate the load box (one place): finite numbers, F* range in [0, ∞), lo ≤ hi."""
    try:
        (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi) = ((float(x), float(y)) for x, y in (alpha, force, moment))
    except (TypeError, ValueError):
        raise ModelError(f"alpha, force and moment must be (lo, hi) pairs of numbers (got {alpha!r}, {force!r}, "
                         f"{moment!r})") from None
    for name, pair in (("alpha", (a_lo, a_hi)), ("force", (f_lo, f_hi)), ("moment", (m_lo, m_hi))):
        if not all(math.isfinite(v) for v in pair):
            raise ModelError(f"{name} range must be finite numbers (got {pair!r})")
    if a_hi < a_lo:  # an arc through 0°: from a_lo counter-clockwise past 360° to a_hi
        a_hi += 360.0 * math.ceil((a_lo - a_hi) / 360.0)
    if a_hi - a_lo > 360.0:
        raise ModelError(f"alpha range spans more than 360° (got {a_lo}:{a_hi})")
    if not (0.0 <= f_lo <= f_hi):
        raise ModelError(f"force range needs 0 ≤ lo ≤ hi (got {f_lo}:{f_hi})")
    if not m_lo <= m_hi:
        raise ModelError(f"moment range needs lo ≤ hi (got {m_lo}:{m_hi})")
    return (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi)


def box_argmin(cx: float, cy: float, cm: float, box: Box) -> tuple[float, float, float, float]:
    """Where c_x L_x + c_y L_y + c_M M* is least over the box (L_x = −F* sin α, L_y = F* cos α).

    Separable: α first (g(α) = c_y cos α − c_x sin α at an arc end or its
    trough), then F* (F_lo if the least g is ≥ 0, else F_hi), then M* (M_lo
    if c_M ≥ 0, else M_hi).  The load does not depend on the squeeze: the
    squeeze term of a row is the same at every load.

    Parameters
    ----------
    cx, cy, cm : float
        Coefficients of L_x, L_y, M*.
    box : ((float, float), (float, float), (float, float))
        α arc (degrees, ``lo ≤ hi ≤ lo + 360``), F* range, M* range, as
        :func:`withstand` normalises them.

    Returns
    -------
    (g_min, α, F*, M*) : floats
        The least g over the arc and the load where the sum is least (α in
        [0°, 360°)).
    """
    (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi) = box
    gmin, ag = _arc_min(cy, -cx, a_lo, a_hi - a_lo)
    return gmin, ag, f_lo if gmin >= 0 else f_hi, m_lo if cm >= 0 else m_hi


def _row_worst(row, name: str, lam: float, box: Box, to_margin: float, zero_rtol: float) -> tuple[RowWorst, bool]:
    """One row's minimum over the box (separable: α, then F*, then M*) and whether it holds."""
    c0, cl, cx, cy, cm = (float(v) for v in row)
    gmin, ag, fw, mw = box_argmin(cx, cy, cm, box)
    val = c0 + cl * lam + fw * gmin + cm * mw
    # within rounding of the summands
    tol = zero_rtol * (abs(c0) + abs(cl * lam) + (abs(cx) + abs(cy)) * fw + abs(cm * mw))
    return RowWorst(name, val * to_margin, ag, fw, mw), val >= -tol
