"""The grasp constraints of SPEC §4 as margins linear in the load vector.

For a fixed grasp angle θ every constraint except *reach* is an affine
function of q = (λ', L_x, L_y, M*) (see :mod:`grasp2f.contact`).  This module
returns, per constraint row k, coefficients A_k with

    2 sin θ · margin_k = A_k · (1, λ', L_x, L_y, M*),

margin_k ≥ 0 exactly when the constraint holds.  The factor 2 sin θ > 0 keeps
the coefficients finite at the singular ends of the open θ-domain; it changes
no sign, so sets and roots are those of the true margins.

Rows (SPEC §4, thesis Ch. IV):

========  =============================  ==========================
family    row                             inequality
========  =============================  ==========================
unisense  contact i                       C'in ≥ 0
friction  contact i, side "+" / "−"       ±C'it ≤ μ_i C'in   (4.1)–(4.3)
crush     contact i                       C'in ≤ C'n,max,i   (4.15)
torque    joint j, side "+" / "−"         ±τ'_j ≤ τ'max,j    (4.26)
reach     finger i, side "far" / "near"   |l1−l2| ≤ d_i ≤ l1+l2 (3.168)
clearance finger i (link, palm), pair 1–2  see :mod:`grasp2f.clearance`
========  =============================  ==========================

Reach and clearance depend on θ alone (the *geometric* families); their
margins (length units) come separately.  Torque and clearance rows are nan
where a finger cannot reach (the torque and the pose are then undefined).
"""

from __future__ import annotations

__all__ = ["FAMILIES", "GEOMETRIC", "Constraint", "MarginModel", "constraints_of", "margin_model", "geometry_margins",
           "group_sets"]

from dataclasses import dataclass

import numpy as np

from .clearance import CLEARANCE_ROWS, clearance_margins
from .contact import contact_numerators
from .kinematics import JOINTS, inverse_kinematics, torque_map
from .problem import GraspProblem

FAMILIES = ("unisense", "friction", "crush", "torque", "reach", "clearance")
"""Constraint families in reporting order."""

GEOMETRIC = ("reach", "clearance")
"""Families that depend on θ and the hand only, not on the load or squeeze."""

_WHAT = {"unisense": "contact", "friction": "contact", "crush": "contact", "torque": "joint", "reach": "finger",
         "clearance": "finger"}


@dataclass(frozen=True)
class Constraint:
    """One inequality row.

    Attributes
    ----------
    family : str
        One of :data:`FAMILIES`.
    index : int
        Contact (1, 2), joint (1, 2, 4, 5) or finger (1, 2).
    side : str
        "" for one-sided rows; "+"/"−" for the two sides of friction and
        torque; "far"/"near" for reach; "proximal"/"distal"/"palm" for a
        finger's clearance rows, "proximal–distal" etc. for the pair rows of
        clearance (index 12: fingers 1–2).
    """

    family: str
    index: int
    side: str = ""

    @property
    def name(self) -> str:
        """Label without the side, e.g. ``"friction contact 1"``.

        Clearance rows are named by what they keep apart: ``"clearance finger 1
        distal link"``, ``"clearance finger 2 palm"``, ``"clearance fingers 1–2"``.
        """
        if self.family == "clearance":
            if self.index == 12:
                return "clearance fingers 1–2"
            what = {"proximal": "proximal link", "distal": "distal link", "palm": "palm"}[self.side]
            return f"clearance finger {self.index} {what}"
        return f"{self.family} {_WHAT[self.family]} {self.index}"

    @property
    def undefined_binding(self) -> tuple[str, ...]:
        """What binds where this row is undefined (nan): the reach of its finger(s).

        Torque and clearance rows exist only where the finger reaches its
        contact; where they turn nan the binding constraint is that reach.
        """
        if self.family == "torque":
            return (f"reach finger {1 if self.index in (1, 2) else 2}",)
        if self.family == "clearance":
            return ("reach finger 1", "reach finger 2") if self.index == 12 else (f"reach finger {self.index}",)
        return (self.name,)


def constraints_of(problem: GraspProblem) -> tuple[Constraint, ...]:
    """The constraint rows ``problem`` imposes: load rows first, then reach and clearance.

    Families without a limit in the problem (no crush limit, no torque limit,
    no hand) are absent.
    """
    rows = [Constraint("unisense", i) for i in (1, 2)]
    rows += [Constraint("friction", i, s) for i in (1, 2) for s in ("+", "−")]
    if problem.crush is not None:
        rows += [Constraint("crush", i) for i in (1, 2)]
    if problem.torque is not None:
        rows += [Constraint("torque", j, s) for j in JOINTS for s in ("+", "−")]
    if problem.hand is not None:
        rows += [Constraint("reach", i, s) for i in (1, 2) for s in ("far", "near")]
        if problem.hand.clearance:
            rows += [Constraint("clearance", i, s) for i, s in CLEARANCE_ROWS]
    return tuple(rows)


@dataclass(frozen=True)
class MarginModel:
    """Margins of every constraint row at a batch of grasp angles.

    Attributes
    ----------
    constraints : tuple of Constraint
        All rows, load-dependent ones first (``n_load`` of them), then the
        geometric ones (reach, clearance).
    coefficients : ndarray, shape (..., n_load, 5)
        A_k over (1, λ', L_x, L_y, M*): 2 sin θ · margin_k / w_k, with w_k the
        row weight.
    reach : ndarray, shape (..., n_geom)
        Margins of the geometric rows (reach, then clearance; θ only) in
        length units; nan where a clearance row's finger cannot reach.
    scale : ndarray, shape (...)
        2 sin θ, the positive factor in ``coefficients``.
    weights : ndarray, shape (n_load,)
        w_k = max(1, limit_k) > 0 for rows with a limit (friction μ, crush
        C'max, torque τ'max), else 1: dividing by it keeps every coefficient
        finite for limits up to the largest float (1e308 · 2 sin θ would
        overflow).  A positive factor: it changes no sign, no set, no root.
    joints : ndarray or None, shape (..., 4)
        IK joint angles (radians) used for the torque rows; None without hand.
    """

    constraints: tuple[Constraint, ...]
    coefficients: np.ndarray
    reach: np.ndarray
    scale: np.ndarray
    weights: np.ndarray
    joints: np.ndarray | None

    @property
    def n_load(self) -> int:
        return self.coefficients.shape[-2]

    @property
    def geometry(self) -> np.ndarray:
        """The geometric margins (reach, then clearance); same as ``reach``."""
        return self.reach

    def geometry_ok(self) -> np.ndarray:
        """Every geometric row holds (finite and ≥ 0), shape (...)."""
        if not self.reach.shape[-1]:
            return np.ones(self.reach.shape[:-1], bool)
        with np.errstate(invalid="ignore"):
            return np.all(self.reach >= 0, axis=-1)

    def scaled(self, q) -> np.ndarray:
        """2 sin θ · margin / w for load-dependent rows, geometric margins appended.

        Parameters
        ----------
        q : array_like, shape (..., 4)
            Load vector (λ', L_x, L_y, M*), broadcast against θ's shape.

        Returns
        -------
        ndarray, shape (..., n_rows)
            Positive multiples of the margins: the signs are those of the
            constraints.
        """
        q = np.asarray(q, float)
        q1 = np.concatenate([np.ones(q.shape[:-1] + (1,)), q], axis=-1)
        with np.errstate(over="ignore", invalid="ignore"):
            m = (self.coefficients @ q1[..., :, None])[..., 0]
        reach = np.broadcast_to(self.reach, m.shape[:-1] + self.reach.shape[-1:])
        return np.concatenate([m, reach], axis=-1)

    def margins(self, q) -> np.ndarray:
        """True margins: load rows in F_nom units (τ' for torque), geometric rows in lengths.

        Same shapes as :meth:`scaled`; nan at the singular θ = 0°, 180°.
        """
        m = self.scaled(q)
        n = self.n_load
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            load = m[..., :n] * (self.weights / self.scale[..., None])
        return np.concatenate([load, m[..., n:]], axis=-1)


def geometry_margins(problem: GraspProblem, theta_rad) -> tuple[np.ndarray | None, np.ndarray]:
    """IK joint angles and the margins of the geometric rows (reach, clearance).

    Parameters
    ----------
    problem : GraspProblem
    theta_rad : array_like, shape (...)

    Returns
    -------
    (joints, margins) : ndarray (..., 4) or None, ndarray (..., n_geom)
        Joint angles (radians, nan where unreachable; None without a hand)
        and the margins of the rows ``[c for c in constraints_of(problem) if
        c.family in GEOMETRIC]`` in that order, length units.
    """
    t = np.asarray(theta_rad, float)
    if problem.hand is None:
        return None, np.zeros(t.shape + (0,))
    ik = inverse_kinematics(problem.hand, problem.radius, t)
    margins = ik.reach_margin
    if problem.hand.clearance:
        margins = np.concatenate([margins, clearance_margins(problem.hand, problem.radius, t, ik.joints)], axis=-1)
    return ik.joints, margins


def _weight(limit: float) -> float:
    return max(1.0, float(limit))


def margin_model(problem: GraspProblem, theta_rad) -> MarginModel:
    """Build the :class:`MarginModel` of ``problem`` at grasp angles θ.

    Parameters
    ----------
    problem : GraspProblem
    theta_rad : array_like
        θ in radians, shape (...).

    Returns
    -------
    MarginModel
        Coefficients of shape (..., n_load, 5).
    """
    t = np.asarray(theta_rad, float)
    rows = constraints_of(problem)
    n = contact_numerators(t)  # (..., 4, 4): C1n, C1t, C2n, C2t over q
    z = np.zeros(t.shape + (4, 1))
    n5 = np.concatenate([z, n], axis=-1)  # (..., 4, 5) over (1, q)
    scale = 2.0 * np.sin(t)
    e0 = np.zeros(5)
    e0[0] = 1.0

    joints, reach = geometry_margins(problem, t)
    tq = None
    if problem.hand is not None:
        if problem.torque is not None:
            tq = torque_map(problem.hand, t, joints) @ n5  # (..., 4, 5): 2 sinθ τ'

    out, weights = [], []
    for c in rows:
        if c.family in GEOMETRIC:
            continue
        i = c.index - 1
        if c.family == "unisense":
            w = 1.0
            out.append(n5[..., 2 * i, :])
        elif c.family == "friction":
            mu = problem.friction[i]
            w = _weight(mu)
            sign = -1.0 if c.side == "+" else 1.0
            out.append((mu / w) * n5[..., 2 * i, :] + (sign / w) * n5[..., 2 * i + 1, :])
        elif c.family == "crush":
            lim = problem.crush[i]
            w = _weight(lim)
            out.append((lim / w) * scale[..., None] * e0 - n5[..., 2 * i, :] / w)
        elif c.family == "torque":
            j = JOINTS.index(c.index)
            lim = problem.torque[j]
            w = _weight(lim)
            sign = -1.0 if c.side == "+" else 1.0
            out.append((lim / w) * scale[..., None] * e0 + (sign / w) * tq[..., j, :])
        weights.append(w)
    coef = np.stack(out, axis=-2)
    return MarginModel(constraints=rows, coefficients=coef, reach=reach, scale=scale,
                       weights=np.asarray(weights, float), joints=joints)


def group_sets(rows, sets, domain, tol: float = 1e-9):
    """Intersect per-row sets by constraint name, by family, and overall.

    Parameters
    ----------
    rows : sequence of Constraint
    sets : sequence of IntervalSet
        The set where each row alone holds.
    domain : (float, float)

    Returns
    -------
    by_name : dict of str to IntervalSet
        e.g. ``"friction contact 1"``: both sides of that friction cone.
    by_family : dict of str to IntervalSet
        Only the families present, in :data:`FAMILIES` order.
    combined : IntervalSet
        Where every row holds.
    """
    from .intervals import IntervalSet

    by_name: dict = {}
    fam_of: dict = {}
    for row, s in zip(rows, sets):
        by_name[row.name] = by_name[row.name] & s if row.name in by_name else s
        fam_of[row.name] = row.family
    by_family: dict = {}
    for fam in FAMILIES:
        members = [s for name, s in by_name.items() if fam_of[name] == fam]
        if members:
            acc = members[0]
            for s in members[1:]:
                acc = acc & s
            by_family[fam] = acc
    combined = IntervalSet.full(domain, tol)
    for s in by_family.values():
        combined = combined & s
    return by_name, by_family, combined
