"""The constraint rows of a grasp, and the one formula that evaluates them.

Every constraint is a row with a margin that is ≥ 0 exactly when it holds.
For a fixed grasp angle θ every row except the geometric ones is an affine
function of the load vector q = (λ', L_x, L_y, M*) (:mod:`grasp2f.model.grasp`):
each is ``limit + basis · X`` over the :data:`BASIS` quantities X (contact
forces, joint torques), written once in :func:`row_table`.

Rows (thesis Ch. IV):

========  =============================  ==========================
family    row                             inequality
========  =============================  ==========================
unisense  contact i                       C'in ≥ 0
friction  contact i, side "+" / "−"       ±C'it ≤ μ_i C'in   (4.1)–(4.3)
crush     contact i                       C'in ≤ C'n,max,i   (4.15)
torque    joint j, side "+" / "−"         ±τ'_j ≤ τ'max,j    (4.26)
reach     finger i, side "far" / "near"   |l1−l2| ≤ d_i ≤ l1+l2 (3.168); d_i to
                                          the distal joint of a three-link finger
clearance finger i (link, palm), pair 1–2  see :mod:`grasp2f.model.clearance`
joint_    joint j, side "lo" / "hi"       lo_j ≤ φ_j ≤ hi_j (degrees)
limits
========  =============================  ==========================

Reach, clearance and joint limits depend on θ alone (the *geometric*
families), in length units (joint limits: degrees).  Torque, clearance and
joint-limit rows are nan where a finger cannot reach (the torque and the pose
are then undefined).

:func:`row_values` is the verdict of grasp2f: ``evaluate`` reports its
numbers, the scalar squeeze path reads them on Python floats, and
:func:`row_coefficients` gives the same rows over the load vector for the
closed forms of the analyses (:func:`~grasp2f.constraints.margin_model`).
"""

from __future__ import annotations

__all__ = [
    "FAMILIES", "GEOMETRIC", "BASIS", "Constraint", "RowTable", "RowValues",
    "constraints_of", "basis_of", "row_table", "row_values", "row_coefficients", "geometry_margins", "geometry_columns",
    "geometric_rows",
]

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .clearance import TIP_DISC, clearance_rows, pose_clearance
from .finger import Pose, angles_of, torques_of
from .grasp import contact_components, tip_forces
from .hand import JOINTS
from .kinematics import finger_poses
from .ops import NUMPY_OPS

if TYPE_CHECKING:
    from ..problem import GraspProblem

FAMILIES = ("unisense", "friction", "crush", "torque", "reach", "clearance", "joint_limits")
"""Constraint families in reporting order."""

GEOMETRIC = ("reach", "clearance", "joint_limits")
"""Families that depend on θ and the hand only, not on the load or squeeze."""

_WHAT = {"unisense": "contact", "friction": "contact", "crush": "contact", "torque": "joint", "reach": "finger",
         "clearance": "finger", "joint_limits": "joint"}


@dataclass(frozen=True)
class Constraint:
    """One inequality row.

    Attributes
    ----------
    family : str
        One of :data:`FAMILIES`.
    index : int
        Contact (1, 2), joint (1, 2, 4, 5; 3 and 6 on three-link fingers) or
        finger (1, 2).
    side : str
        "" for one-sided rows; "+"/"−" for the two sides of friction and
        torque; "far"/"near" for reach; "lo"/"hi" for joint limits;
        "proximal"/"middle"/"distal"/"palm"/"palm joint j"/"tip disc palm" for
        a finger's clearance rows, "proximal–distal", "tip disc–proximal",
        "tip disc–tip disc" etc. for the pair rows of clearance (index 12:
        fingers 1–2, finger 1's part first).
    """

    family: str
    index: int
    side: str = ""

    @property
    def name(self) -> str:
        """Label without the side, e.g. ``"friction contact 1"``.

        Clearance rows are named by what they keep apart: ``"clearance finger 1
        distal link"``, ``"clearance finger 1 middle link"``, ``"clearance
        finger 2 palm"``, ``"clearance finger 2 palm joint 6"`` (a three-link
        finger's joints), ``"clearance finger 1 tip disc palm"`` (its fingertip
        disc), ``"clearance fingers 1–2"`` (every pair of links),
        ``"clearance fingers 1–2 tip disc 1"`` (disc 1 against finger 2's links;
        ``… tip disc 2`` the other way), ``"clearance fingers 1–2 tip discs"``.
        """
        if self.family == "clearance":
            if self.index == 12:
                first, second = self.side.split("–") if "–" in self.side else (self.side, "")
                if first == TIP_DISC and second == TIP_DISC:
                    return "clearance fingers 1–2 tip discs"
                if TIP_DISC in (first, second):
                    return f"clearance fingers 1–2 tip disc {1 if first == TIP_DISC else 2}"
                return "clearance fingers 1–2"
            what = {"proximal": "proximal link", "middle": "middle link", "distal": "distal link"}.get(
                self.side, self.side)
            return f"clearance finger {self.index} {what}"
        return f"{self.family} {_WHAT[self.family]} {self.index}"

    @property
    def undefined_binding(self) -> tuple[str, ...]:
        """What binds where this row is undefined (nan): the reach of its finger(s).

        Torque and clearance rows exist only where the finger reaches its
        contact; where they turn nan the binding constraint is that reach.
        """
        if self.family in ("torque", "joint_limits"):
            return (f"reach finger {1 if self.index in (1, 2, 3) else 2}",)
        if self.family == "clearance":
            return ("reach finger 1", "reach finger 2") if self.index == 12 else (f"reach finger {self.index}",)
        return (self.name,)


def constraints_of(problem: GraspProblem) -> tuple[Constraint, ...]:
    """The constraint rows ``problem`` imposes: load rows first, then reach and clearance.

    Families without a limit in the problem (no crush limit, no torque limit,
    no hand) are absent.  Built once per problem (:attr:`GraspProblem.constraints
    <grasp2f.GraspProblem.constraints>`, a frozen problem's rows never change).
    """
    return problem.constraints


def build_constraints(problem: GraspProblem) -> tuple[Constraint, ...]:
    """The rows of :func:`constraints_of`, built (what :attr:`GraspProblem.constraints` caches)."""
    rows = [Constraint("unisense", i) for i in (1, 2)]
    rows += [Constraint("friction", i, s) for i in (1, 2) for s in ("+", "−")]
    if problem.crush is not None:
        rows += [Constraint("crush", i) for i in (1, 2)]
    joints = problem.hand.joints if problem.hand is not None else JOINTS
    if problem.torque is not None:
        rows += [Constraint("torque", j, s) for j in joints for s in ("+", "−")]
    if problem.hand is not None:
        rows += [Constraint("reach", i, s) for i in (1, 2) for s in ("far", "near")]
        if problem.hand.clearance:
            rows += [Constraint("clearance", i, s) for i, s in clearance_rows(problem.hand)]
        if problem.hand.joint_limits_deg is not None:
            rows += [Constraint("joint_limits", j, s) for j in joints for s in ("lo", "hi")]
    return tuple(rows)


def geometry_margins(problem: GraspProblem, theta_rad) -> tuple[np.ndarray | None, np.ndarray]:
    """IK joint angles and the margins of the geometric rows (reach, clearance).

    Parameters
    ----------
    problem : GraspProblem
    theta_rad : array_like, shape (...)

    Returns
    -------
    (joints, margins) : ndarray (..., n) or None, ndarray (..., n_geom)
        Joint angles (radians, nan where unreachable; None without a hand)
        and the margins of the rows ``[c for c in constraints_of(problem) if
        c.family in GEOMETRIC]`` in that order, length units: those of
        :func:`row_values`, bit for bit.
    """
    t = np.asarray(theta_rad, float)
    joints, cols = geometry_columns(problem, t)
    if not cols:
        return joints, np.zeros(t.shape + (0,))
    return joints, np.stack(cols, axis=-1)


def geometry_columns(problem: GraspProblem, theta_rad, poses: tuple[Pose, Pose] | None = None
                     ) -> tuple[np.ndarray | None, list[np.ndarray]]:
    """:func:`geometry_margins` as a list of arrays of shape (...); ``poses`` if already placed at θ."""
    t = np.asarray(theta_rad, float)
    hand = problem.hand
    if hand is None:
        return None, []
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        f1, f2 = poses if poses is not None else finger_poses(hand, problem.shape, np.sin(t), np.cos(t))
        angles = [*angles_of(f1), *angles_of(f2)]
        cols = geometric_rows(hand, problem.shape, f1, f2, NUMPY_OPS, angles)
    return np.stack(angles, axis=-1), [np.broadcast_to(np.asarray(col, float), t.shape) for col in cols]


_DEG = 180.0 / math.pi  # as evaluate converts the joint angles it reports: the same bits


def geometric_rows(hand, shape, f1: Pose, f2: Pose, ops=NUMPY_OPS, angles: list | None = None) -> list:
    """The margins of the geometric rows of a hand at its poses: reach, clearance, joint limits.

    Parameters
    ----------
    hand : Hand
    shape : Circle or Ellipse
        The object.
    f1, f2 : FingerPose or ThreeLinkPose
        Both fingers at their contacts (:func:`~grasp2f.model.kinematics.finger_poses`).
    ops : NUMPY_OPS or MATH_OPS
    angles : list, optional
        The joint angles of both poses (radians, ``angles_of`` of each, in joint order) when the caller has
        them already; computed here when joint limits need them and they are not given.

    Returns
    -------
    list of float or ndarray, each of shape (...)
        In the order of the geometric rows of :func:`constraints_of`: reach
        (far, near of finger 1, then 2; lengths), clearance (lengths; with
        ``hand.clearance``), joint limits (φ_j − lo_j, hi_j − φ_j per joint
        of ``hand.joints``, degrees, φ in (−180°, 180°] as ``evaluate``
        reports it; with ``hand.joint_limits_deg``).  nan where a finger
        cannot reach.
    """
    cols = [f1.far, f1.near, f2.far, f2.near]
    if hand.clearance:
        cols += pose_clearance(hand, shape, f1, f2, ops)
    if hand.joint_limits_deg is not None:
        if angles is None:
            angles = [*angles_of(f1, ops), *angles_of(f2, ops)]
        for q, (lo, hi) in zip(angles, hand.joint_limits_deg):
            deg = q * _DEG
            cols += [deg - lo, hi - deg]
    return cols


BASIS = ("C'1n", "C'1t", "C'2n", "C'2t", "τ'1", "τ'2", "τ'4", "τ'5")
"""The quantities every load row of a two-link hand is affine in: contact forces (Eq. 3.39), then joint
torques (3.132); a hand's own are :func:`basis_of` (the torques of ``hand.joints``)."""


def basis_of(problem: GraspProblem) -> tuple[str, ...]:
    """The :data:`BASIS` quantities of ``problem``: the contact forces, then τ' of every joint of its hand."""
    if problem.hand is None:
        return BASIS[:4]
    return BASIS[:4] + tuple(f"τ'{j}" for j in problem.hand.joints)


@dataclass(frozen=True)
class RowTable:
    """Every load-dependent constraint row, written once (docs/model.md §7).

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
        Coefficients over X; ``n_basis`` is 4 + the number of joints with
        torque rows (8 for two-link fingers), else 4 (the torques are then not
        needed, nor defined without a hand).
    weights : ndarray, shape (K,)
        w_k = max(1, largest |coefficient| of the row): dividing a row by it
        keeps every scaled coefficient ≤ 1 in size, so that no limit up to the
        largest float can overflow (a positive factor: no sign changes).
    plans : (tuple, tuple, tuple)
        The (unscaled, scaled) rows as Python floats: per row the first
        quantity and its coefficient, the further (quantity, coefficient,
        unit) terms (unit ±1 for a coefficient ±1, else 0) and the limit,
        coefficients and limit divided by 1 or by w_k; :meth:`columns` follows
        them, for floats and arrays alike.  Then the rows' names (:attr:`names`).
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
            (...): C'1n, C'1t, C'2n, C'2t, then τ' of each joint of
            ``hand.joints`` (τ'1, τ'2, τ'4, τ'5) when the table has torque rows.  Each row reads only the quantities it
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
        for j, coef, rest, lim in self.plans[1 if scaled else 0]:
            acc = xs[j] if coef == 1.0 else coef * xs[j]  # 1·x is x, bit for bit (and may be x itself)
            for j, coef, unit in rest:
                if unit == 1.0:  # a + 1·x is a + x, a + (−1)·x is a − x: the same bits
                    acc = acc + xs[j]
                elif unit == -1.0:
                    acc = acc - xs[j]
                else:
                    acc = acc + coef * xs[j]
            if lim != 0.0:
                acc = acc + const * lim
            out.append(acc)
        return out

    def margins_and_slopes(self, xp, xh) -> tuple[list, list]:
        """``(columns(xp, 1.0, scaled=True), columns(xh, 0.0, scaled=True))`` in one pass over the plan.

        The a_k and b_k of :class:`RowValues`: the same operations in the same order as the two
        :meth:`columns` calls, so the same bits.  A value may be one of ``xp``, ``xh`` itself (a row
        that is one quantity, e.g. unisense): read it, do not write into it.
        """
        a: list = []
        b: list = []
        for j, coef, rest, lim in self.plans[1]:
            if coef == 1.0:
                pa, pb = xp[j], xh[j]
            else:
                pa, pb = coef * xp[j], coef * xh[j]
            for j, coef, unit in rest:
                if unit == 1.0:
                    pa, pb = pa + xp[j], pb + xh[j]
                elif unit == -1.0:
                    pa, pb = pa - xp[j], pb - xh[j]
                else:
                    pa, pb = pa + coef * xp[j], pb + coef * xh[j]
            if lim != 0.0:
                pa, pb = pa + lim, pb + 0.0  # const · lim: 1 · lim, 0 · lim (lim finite)
            a.append(pa)
            b.append(pb)
        return a, b

    def apply(self, x_forces, x_torques=None, const=1.0, *, scaled: bool = False) -> np.ndarray:
        """:meth:`columns` stacked: shape (..., K), from X as (..., 4) arrays."""
        xf = np.asarray(x_forces, float)
        xs = [xf[..., j] for j in range(4)]
        if self.n_basis > 4:
            xt = np.asarray(x_torques, float)
            xs += [xt[..., j] for j in range(self.n_basis - 4)]
        with np.errstate(over="ignore", invalid="ignore"):
            cols = self.columns(xs, const, scaled=scaled)
        shape = np.broadcast_shapes(*(np.shape(c) for c in cols))
        return np.stack([np.broadcast_to(c, shape) for c in cols], axis=-1)


def row_table(problem: GraspProblem) -> RowTable:
    """The :class:`RowTable` of ``problem``'s load rows (docs/model.md §7, thesis Ch. IV).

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
    joints = problem.hand.joints if problem.hand is not None else JOINTS
    nb = 4 + len(joints) if problem.torque is not None else 4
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
            j = joints.index(c.index)
            limit[k] = problem.torque[j]
            basis[k, 4 + j] = -1.0 if c.side == "+" else 1.0
    weights = np.maximum(1.0, np.maximum(np.abs(limit), np.max(np.abs(basis), axis=1, initial=0.0)))
    plans = tuple(tuple(_plan_row(basis[k], limit[k], w) for k, w in enumerate(ws))
                  for ws in (np.ones_like(weights), weights)) + (tuple(c.name for c in rows),)
    return RowTable(rows, limit, basis, weights, plans)


def _plan_row(basis_row: np.ndarray, limit: float, w: float) -> tuple:
    """One row of a plan: (first quantity, its coefficient, ((quantity, coefficient, ±1 or 0), …), limit), over w.

    Every row names at least one quantity; the ±1 marks a unit coefficient of a later term (added or
    subtracted as it is: the same bits as the product).
    """
    terms = [(int(j), float(basis_row[j] / w)) for j in np.nonzero(basis_row)[0]]
    rest = tuple((j, coef, coef if coef in (1.0, -1.0) else 0.0) for j, coef in terms[1:])
    return terms[0][0], terms[0][1], rest, float(limit / w)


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
    poses : (Pose, Pose) or None
        The fingers at their contacts (:class:`~grasp2f.model.finger.FingerPose` or
        :class:`~grasp2f.model.finger.ThreeLinkPose`); None without a hand.
    angles : list or None
        The joint angles of both fingers in joint order (radians), where computed: for joint limits or
        with ``torques`` (what :func:`grasp2f.evaluate` reports); else None.
    """

    a: list
    b: list
    geom: list
    xp: list
    xh: list
    poses: tuple[Pose, Pose] | None
    angles: list | None = None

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
    xp = list(contact_components(s, c, 0.0, lx, ly, m, shape=problem.shape, ops=ops))
    xh = [s, c, s, -c]
    geom: list = []
    hand = problem.hand
    poses = None
    angles = None
    if hand is not None:
        poses = f1, f2 = finger_poses(hand, problem.shape, s, c, ops)
        if torques or hand.joint_limits_deg is not None:  # once, for the joint-limit rows and for display
            angles = [*angles_of(f1, ops), *angles_of(f2, ops)]
        geom = geometric_rows(hand, problem.shape, f1, f2, ops, angles)
        if torques or problem.torque is not None:
            for x in (xp, xh):
                x += _joint_torques(hand, poses, s, c, x)
    a, b = table.margins_and_slopes(xp, xh)
    return RowValues(a, b, geom, xp, xh, poses, angles)


def _joint_torques(hand, poses, s, c, forces) -> list:
    """τ' of the joints of ``hand.joints`` ((1, 2, 4, 5) for two-link fingers) for contact forces
    (C'1n, C'1t, C'2n, C'2t): the tip forces' virtual work (Eq. 3.132), at the contact point as a point
    of the distal link."""
    f1, f2 = poses
    f1x, f1y, f2x, f2y = tip_forces(hand, s, c, *forces[:4])
    return [*torques_of(f1, f1x, f1y, hand.palm_width), *torques_of(f2, f2x, f2y, hand.palm_width)]


def row_coefficients(problem: GraspProblem, table: RowTable, s, c, poses=None) -> list:
    """The load rows over the load vector: per row (c_0, c_λ, c_x, c_y, c_M) with

        2 sin θ · margin_k / w_k = c_0 + c_λ λ' + c_x L_x + c_y L_y + c_M M*,

    the numbers of :func:`row_values` written as coefficients (the matrix form
    of Eq. 3.39 and Eq. 3.132, finite at θ = 0°, 180°).  The same plan of the
    :class:`RowTable`, the same contact forces (:func:`~grasp2f.model.grasp.contact_components`
    with ``scaled=True``) and torques (:func:`~grasp2f.model.finger.torques_of`).

    Parameters
    ----------
    problem : GraspProblem
    table : RowTable
        ``problem.rows``.
    s, c : ndarray, shape (...)
        sin θ, cos θ.
    poses : (Pose, Pose), optional
        The fingers at θ (:func:`~grasp2f.model.kinematics.finger_poses`);
        needed for torque rows.

    Returns
    -------
    list of K lists of 5 arrays, each of shape (...) (or broadcastable to it)
    """
    scale = 2.0 * s
    units = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    shape = problem.shape
    xs = [list(contact_components(s, c, *q, scaled=True, shape=shape)) for q in units]
    if table.n_basis > 4:
        if poses is None:
            raise ValueError("torque rows need the finger poses")
        for x in xs:
            x += _joint_torques(problem.hand, poses, s, c, x)
    zero = [0.0] * table.n_basis
    cols = [table.columns(zero, scale, scaled=True)] + [table.columns(x, 0.0, scaled=True) for x in xs]
    return [list(k) for k in zip(*cols)]
