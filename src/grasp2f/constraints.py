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

__all__ = [
    "FAMILIES", "GEOMETRIC", "BASIS", "Constraint", "MarginModel", "RowTable",
    "constraints_of", "row_table", "RowValues", "row_values", "margin_model", "geometry_margins", "geometry_columns",
    "group_sets",
]

from dataclasses import dataclass

import numpy as np

from .clearance import CLEARANCE_ROWS, clearance_columns, pose_clearance
from .contact import contact_components, contact_numerators
from .kinematics import (
    JOINTS,
    NUMPY_OPS,
    FingerPose,
    finger_poses,
    inverse_kinematics,
    pose_torques,
    tip_forces,
    torque_map,
)
from .problem import GraspProblem, as_problem, as_real_array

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
    problem = as_problem(problem)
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
        w_k of :class:`RowTable` (max(1, the row's largest limit or
        coefficient)): dividing by it keeps every coefficient finite for
        limits up to the largest float (1e308 · 2 sin θ would overflow).  A
        positive factor: it changes no sign, no set, no root.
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
    joints, cols = geometry_columns(problem, t)
    if not cols:
        return joints, np.zeros(t.shape + (0,))
    return joints, np.stack(cols, axis=-1)


def geometry_columns(problem: GraspProblem, theta_rad) -> tuple[np.ndarray | None, list[np.ndarray]]:
    """:func:`geometry_margins` with the margins as a list of contiguous arrays, each of shape (...)."""
    t = np.asarray(theta_rad, float)
    if problem.hand is None:
        return None, []
    ik = inverse_kinematics(problem.hand, problem.radius, t)
    cols = [ik.reach_margin[..., k] for k in range(4)]
    if problem.hand.clearance:
        cols += clearance_columns(problem.hand, problem.radius, t, ik.joints)
    return ik.joints, cols


BASIS = ("C'1n", "C'1t", "C'2n", "C'2t", "τ'1", "τ'2", "τ'4", "τ'5")
"""The quantities every load row is affine in: contact forces (Eq. 3.39), then joint torques (3.132)."""


@dataclass(frozen=True)
class RowTable:
    """Every load-dependent constraint row, written once (SPEC §4).

    Row k holds when ``margin_k = limit_k + basis_k · X ≥ 0`` with X the
    :data:`BASIS` quantities (normalised by F_nom; τ' = τ/(a F_nom)).  Every
    fast path derives its margins from this table: :func:`margin_model`
    (coefficients over the load vector), :func:`grasp2f.evaluate` (X from the
    explicit forces and torques), :func:`grasp2f.squeeze_range` (X affine in
    λ').  A new load-linear family is new rows here, nowhere else.

    Attributes
    ----------
    constraints : tuple of Constraint
        The load rows of :func:`constraints_of`, in order.
    limit : ndarray, shape (K,)
        Constant term: C'max, τ'max, or 0 (unisense, friction).
    basis : ndarray, shape (K, n_basis)
        Coefficients over X; ``n_basis`` is 8 with torque rows, else 4 (the
        torques are then not needed, nor defined without a hand).
    weights : ndarray, shape (K,)
        w_k = max(1, largest |coefficient| of the row): dividing a row by it
        keeps every scaled coefficient ≤ 1 in size, so that no limit up to the
        largest float can overflow (a positive factor: no sign changes).
    plans : (tuple, tuple, tuple)
        The (unscaled, scaled) rows as Python floats: per row ((quantity,
        coefficient), …) and the limit, the coefficients divided by 1 or by
        w_k; :meth:`columns` follows them, for floats and arrays alike.  Then
        the rows' names (:attr:`names`).
    """

    constraints: tuple[Constraint, ...]
    limit: np.ndarray
    basis: np.ndarray
    weights: np.ndarray
    plans: tuple = ((), (), ())

    @property
    def names(self) -> tuple[str, ...]:
        """The rows' constraint names, in order."""
        return self.plans[2]

    @property
    def n_basis(self) -> int:
        return self.basis.shape[1]

    def columns(self, xs, const=1.0, *, scaled: bool = False) -> list:
        """Per row, ``const · limit + basis · X``: a list of K values.

        Parameters
        ----------
        xs : sequence of float or ndarray
            The :data:`BASIS` quantities as ``n_basis`` values of one shape
            (...): C'1n, C'1t, C'2n, C'2t, then τ'1, τ'2, τ'4, τ'5 when the
            table has torque rows.  Each row reads only the quantities it
            names, so a nan torque (its finger cannot reach) makes only that
            joint's rows nan.
        const : float or ndarray
            Multiplier of the limits: 1 for margins, 0 for a λ'-coefficient,
            2 sin θ for the scaled form.
        scaled : bool
            Divide each row by its weight (nothing overflows for huge limits).

        Returns
        -------
        list of float or ndarray, each of shape (...)
            The same operations in the same order for Python floats and for
            arrays (one plan, :attr:`plans`), so both give the same bits.
            Arrays: call it under ``np.errstate`` where overflow or nan is
            expected (huge limits, unreachable poses).
        """
        out: list = []
        for terms, lim in self.plans[1 if scaled else 0]:
            j, coef = terms[0]  # every row names at least one quantity
            acc = coef * xs[j]
            for j, coef in terms[1:]:
                acc = acc + coef * xs[j]
            if lim != 0.0:
                acc = acc + const * lim
            out.append(acc)
        return out

    def apply(self, x_forces, x_torques=None, const=1.0, *, scaled: bool = False) -> np.ndarray:
        """:meth:`columns` stacked: shape (..., K), from X as (..., 4) arrays."""
        xf = np.asarray(x_forces, float)
        xs = [xf[..., j] for j in range(4)]
        if self.n_basis == 8:
            xt = np.asarray(x_torques, float)
            xs += [xt[..., j] for j in range(4)]
        with np.errstate(over="ignore", invalid="ignore"):
            cols = self.columns(xs, const, scaled=scaled)
        shape = np.broadcast_shapes(*(np.shape(c) for c in cols))
        return np.stack([np.broadcast_to(c, shape) for c in cols], axis=-1)


def row_table(problem: GraspProblem) -> RowTable:
    """The :class:`RowTable` of ``problem``'s load rows (SPEC §4, thesis Ch. IV).

    ========  ======================  ==========  =====================
    family    row                     limit       basis · X
    ========  ======================  ==========  =====================
    unisense  contact i               0           C'in            (C'in ≥ 0)
    friction  contact i, side "+"     0           μ_i C'in − C'it (4.1)–(4.3)
    friction  contact i, side "−"     0           μ_i C'in + C'it
    crush     contact i               C'max,i     −C'in           (4.15)
    torque    joint j, side "+"       τ'max,j     −τ'_j           (4.26)
    torque    joint j, side "−"       τ'max,j     +τ'_j
    ========  ======================  ==========  =====================
    """
    rows = tuple(c for c in constraints_of(problem) if c.family not in GEOMETRIC)
    nb = 8 if problem.torque is not None else 4
    limit = np.zeros(len(rows))
    basis = np.zeros((len(rows), nb))
    for k, c in enumerate(rows):
        i = c.index - 1
        if c.family == "unisense":
            basis[k, 2 * i] = 1.0
        elif c.family == "friction":
            basis[k, 2 * i] = problem.friction[i]
            basis[k, 2 * i + 1] = -1.0 if c.side == "+" else 1.0
        elif c.family == "crush" and problem.crush is not None:
            limit[k] = problem.crush[i]
            basis[k, 2 * i] = -1.0
        elif c.family == "torque" and problem.torque is not None:
            j = JOINTS.index(c.index)
            limit[k] = problem.torque[j]
            basis[k, 4 + j] = -1.0 if c.side == "+" else 1.0
    weights = np.maximum(1.0, np.maximum(np.abs(limit), np.max(np.abs(basis), axis=1, initial=0.0)))
    plans = tuple(
        tuple((tuple((int(j), float(basis[k, j] / w)) for j in np.nonzero(basis[k])[0]), float(limit[k] / w))
              for k, w in enumerate(ws))
        for ws in (np.ones_like(weights), weights)) + (tuple(c.name for c in rows),)
    return RowTable(rows, limit, basis, weights, plans)


@dataclass(frozen=True)
class RowValues:
    """Every constraint row at a batch of grasp angles and loads, as a function of the squeeze.

    This is the verdict of grasp2f, written once: a grasp (θ, λ', load)
    holds exactly when every geometric margin is ≥ 0 (nan, an unreachable
    finger, fails) and every load row's ``a_k + b_k · λ'`` is ≥ 0, computed
    in floating point as written.  :func:`grasp2f.evaluate` reports these
    numbers; every set a command reports is checked against them at its ends
    (:mod:`grasp2f.certify`), so what a command says holds, ``evaluate``
    says holds.

    Attributes (float or ndarray, shape (...))
    ----------
    a, b : list
        Per load row of the :class:`RowTable` (scaled: divided by its weight
        w_k ≥ 1): the margin at λ' = 0 and its λ'-coefficient, so that
        margin_k / w_k = a_k + b_k λ' (F_nom units; τ' for torque rows).
    geom : list
        The geometric margins (reach far/near of each finger, then the
        clearance rows of :mod:`grasp2f.clearance`), length units; nan where
        a finger cannot reach.
    xp, xh : list
        The :data:`BASIS` quantities at λ' = 0 and per unit λ': the contact
        forces C' = C'_p + λ' C'_h (Eq. 3.39, C'_h = (sin θ, cos θ, sin θ,
        −cos θ), Eq. 3.24), then the joint torques τ'_p, τ'_h (Eq. 3.132)
        when computed.
    poses : (FingerPose, FingerPose) or None
        The fingers at their contacts; None without a hand.
    """

    a: list
    b: list
    geom: list
    xp: list
    xh: list
    poses: tuple[FingerPose, FingerPose] | None

    def load_margins(self, squeeze) -> list:
        """a_k + b_k λ' per load row (scaled by 1/w_k), the verdict's numbers."""
        return [a + b * squeeze for a, b in zip(self.a, self.b)]


def row_values(problem: GraspProblem, table: RowTable, s, c, lx, ly, m, ops=NUMPY_OPS, *,
               torques: bool = False) -> RowValues:
    """Every row of ``problem`` at (θ, load) as a + b λ' and the geometric margins: the one formula.

    Parameters
    ----------
    problem : GraspProblem
    table : RowTable
        ``row_table(problem)``.
    s, c : float or ndarray, shape (...)
        sin θ, cos θ (θ the grasp angle).
    lx, ly, m : float or ndarray, shape (...)
        The load in the object frame: L_x = −F* sin α, L_y = F* cos α, M*.
    ops : NUMPY_OPS or MATH_OPS
        Arrays or Python floats: the same operations in the same order, so
        the same bits (the scalar squeeze path and :func:`grasp2f.evaluate`
        agree exactly).
    torques : bool
        Compute the joint torques even without torque rows (for display).

    Returns
    -------
    RowValues
    """
    if ops is NUMPY_OPS:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return _row_values(problem, table, s, c, lx, ly, m, ops, torques)
    return _row_values(problem, table, s, c, lx, ly, m, ops, torques)  # floats: no errstate (it costs more)


def _row_values(problem, table, s, c, lx, ly, m, ops, torques: bool) -> RowValues:
    xp = list(contact_components(s, c, 0.0, lx, ly, m))
    xh = [s, c, s, -c]
    geom: list = []
    hand = problem.hand
    poses = None
    if hand is not None:
        poses = f1, f2 = finger_poses(hand, problem.radius, s, c, ops)
        geom = [f1.far, f1.near, f2.far, f2.near]
        if hand.clearance:
            geom += pose_clearance(hand, problem.radius, f1, f2, ops)
        if torques or problem.torque is not None:
            for x in (xp, xh):
                f1x, f1y, f2x, f2y = tip_forces(hand, s, c, *x[:4])
                x += pose_torques(f1, f1x, f1y, hand.palm_width) + pose_torques(f2, f2x, f2y, hand.palm_width)
    return RowValues(table.columns(xp, 1.0, scaled=True), table.columns(xh, 0.0, scaled=True), geom, xp, xh, poses)


def margin_model(problem: GraspProblem, theta_rad) -> MarginModel:
    """Build the :class:`MarginModel` of ``problem`` at grasp angles θ.

    The rows of :func:`row_table` with X written over the load vector:
    2 sin θ · C' = N(θ) q (Eq. 3.39, :func:`~grasp2f.contact.contact_numerators`)
    and τ' = T C' (Eq. 3.132, :func:`~grasp2f.kinematics.torque_map`).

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
    problem = as_problem(problem)
    t = as_real_array(theta_rad, "theta_rad")
    table = row_table(problem)
    n = contact_numerators(t)  # (..., 4, 4): C1n, C1t, C2n, C2t over q
    xmap = np.concatenate([np.zeros(t.shape + (4, 1)), n], axis=-1)  # (..., 4, 5): 2 sin θ · C' over (1, q)
    scale = 2.0 * np.sin(t)
    joints, reach = geometry_margins(problem, t)
    if table.n_basis == 8 and problem.hand is not None:
        xmap = np.concatenate([xmap, torque_map(problem.hand, t, joints) @ xmap], axis=-2)  # + 2 sin θ · τ'
    w = table.weights
    coef = np.moveaxis(table.apply(np.swapaxes(xmap[..., :4, :], -1, -2),
                                   np.swapaxes(xmap[..., 4:, :], -1, -2) if table.n_basis == 8 else None,
                                   const=0.0, scaled=True), -1, -2)  # (..., K, 5)
    coef[..., 0] += (table.limit / w) * scale[..., None]
    return MarginModel(constraints=constraints_of(problem), coefficients=coef, reach=reach, scale=scale,
                       weights=w, joints=joints)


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

    by_name: dict[str, IntervalSet] = {}
    fam_of: dict[str, str] = {}
    for row, s in zip(rows, sets):
        by_name[row.name] = by_name[row.name] & s if row.name in by_name else s
        fam_of[row.name] = row.family
    by_family: dict[str, IntervalSet] = {}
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
