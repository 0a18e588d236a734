"""The grasp constraints as margins linear in the load vector, at a batch of grasp angles.

For a fixed grasp angle θ every constraint except reach and clearance is an
affine function of q = (λ', L_x, L_y, M*).  :func:`margin_model` returns, per
constraint row k, coefficients A_k with

    2 sin θ · margin_k / w_k = A_k · (1, λ', L_x, L_y, M*),

margin_k ≥ 0 exactly when the constraint holds.  The factor 2 sin θ > 0 keeps
the coefficients finite at the singular ends of the open θ-domain and the row
weight w_k ≥ 1 keeps huge limits from overflowing; neither changes a sign, so
sets and roots are those of the true margins.  The rows and their numbers are
those of :mod:`grasp2f.model.rows` (:func:`~grasp2f.model.rows.row_coefficients`):
the closed forms of ``feasible``, ``tolerance``, ``withstand`` and ``motion``
read the same physics as ``evaluate``.
"""

from __future__ import annotations

__all__ = ["FAMILIES", "Constraint", "MarginModel", "constraints_of", "margin_model", "group_sets"]

from dataclasses import dataclass

import numpy as np

from .checks import as_real_array
from .model.kinematics import finger_poses
from .model.rows import FAMILIES, Constraint, geometry_columns, row_coefficients
from .model.rows import constraints_of as _constraints_of
from .problem import GraspProblem, as_problem


def constraints_of(problem: GraspProblem) -> tuple[Constraint, ...]:
    """The constraint rows ``problem`` imposes: load rows first, then reach and clearance.

    Families without a limit in the problem (no crush limit, no torque limit,
    no hand) are absent.  ``problem`` is a GraspProblem or a Spec.
    """
    return _constraints_of(as_problem(problem))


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


def margin_model(problem: GraspProblem, theta_rad) -> MarginModel:
    """Build the :class:`MarginModel` of ``problem`` at grasp angles θ.

    The rows of :func:`~grasp2f.model.rows.row_coefficients`: 2 sin θ · C'
    over the load vector (Eq. 3.39) and the torques of those forces
    (Eq. 3.132), through the row table's plan.

    Parameters
    ----------
    problem : GraspProblem or Spec
    theta_rad : array_like
        θ in radians, shape (...).

    Returns
    -------
    MarginModel
        Coefficients of shape (..., n_load, 5).
    """
    problem = as_problem(problem)
    t = as_real_array(theta_rad, "theta_rad")
    s, c = np.sin(t), np.cos(t)
    poses = None
    if problem.hand is not None:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            poses = finger_poses(problem.hand, problem.shape, s, c)
    table = problem.rows
    with np.errstate(over="ignore", invalid="ignore"):
        rows = row_coefficients(problem, table, s, c, poses)
    coef = np.empty(t.shape + (len(rows), 5))
    for k, row in enumerate(rows):
        for j, v in enumerate(row):
            coef[..., k, j] = v
    joints, cols = geometry_columns(problem, t, poses)
    reach = np.stack(cols, axis=-1) if cols else np.zeros(t.shape + (0,))
    return MarginModel(constraints=constraints_of(problem), coefficients=coef, reach=reach, scale=2.0 * s,
                       weights=table.weights, joints=joints)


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
