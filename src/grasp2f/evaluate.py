"""The whole state of a grasp: joint angles, forces, torques and margins.

Vectorised: every argument broadcasts like numpy, and the result holds arrays
of the broadcast shape (...).  This is what ``grasp2f evaluate`` prints.
"""

from __future__ import annotations

__all__ = ["Evaluation", "evaluate"]

from dataclasses import dataclass

import numpy as np

from .constraints import constraints_of, geometry_columns, row_table
from .contact import contact_forces, friction_angles, load_vector
from .errors import ModelError
from .kinematics import torques_at
from .problem import GraspProblem, as_problem, check_grasp_angle


@dataclass(frozen=True)
class Evaluation:
    """State of a batch of grasps, arrays of the broadcast shape (...).

    Attributes
    ----------
    angle_deg, squeeze, load_angle_deg, force, moment : ndarray, shape (...)
        θ, λ', α, F*, M* as broadcast.
    forces : ndarray, shape (..., 4)
        C' = (C'1n, C'1t, C'2n, C'2t), normalised by F_nom, Eq. (3.39).
    friction_angles_deg : ndarray, shape (..., 2)
        β1, β2 = atan2(C'it, C'in) in degrees, Eqs. (4.4)–(4.5).
    joints_deg : ndarray or None, shape (..., 4)
        φ1, φ2, φ4, φ5 in degrees (nan where unreachable); None without hand.
    zeta_deg : ndarray or None, shape (..., 4)
        ζ1 = φ1 − ψ, ζ12 = φ1 + φ2 − ψ, ζ4 = φ4 − ψ, ζ45 = φ4 + φ5 − ψ,
        Eqs. (3.144)–(3.147), degrees.
    torques : ndarray or None, shape (..., 4)
        τ' = τ/(a F_nom) of joints 1, 2, 4, 5 (nan where unreachable); None
        without hand.
    names : tuple of str
        Constraint names, e.g. ``"friction contact 1"``.
    margins : ndarray, shape (..., len(names))
        Per constraint the smallest margin of its rows: C'in (unisense),
        μ C'in − |C'it| (friction), C'n,max − C'in (crush), τ'max − |τ'|
        (torque), both reach margins in length units (reach), the clearance
        margins of :mod:`grasp2f.clearance` in length units (nan where the
        finger cannot reach).  ≥ 0 holds.
    holds : ndarray of bool, shape (...)
        Every constraint holds.
    """

    angle_deg: np.ndarray
    squeeze: np.ndarray
    load_angle_deg: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    forces: np.ndarray
    friction_angles_deg: np.ndarray
    joints_deg: np.ndarray | None
    zeta_deg: np.ndarray | None
    torques: np.ndarray | None
    names: tuple
    margins: np.ndarray
    holds: np.ndarray

    @property
    def holds_each(self) -> np.ndarray:
        """Per-constraint verdicts, shape (..., len(names)); nan → False."""
        with np.errstate(invalid="ignore"):
            return self.margins >= 0.0


def _groups(problem: GraspProblem) -> tuple[tuple[str, ...], list[list[int]]]:
    """Constraint names in order and, per name, its rows in :func:`constraints_of` order."""
    index: dict[str, list[int]] = {}
    for k, c in enumerate(constraints_of(problem)):
        index.setdefault(c.name, []).append(k)
    return tuple(index), list(index.values())


def evaluate(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0) -> Evaluation:
    """Evaluate grasps (θ, λ') under loads (α, F*, M*).

    Parameters
    ----------
    problem : GraspProblem
    angle_deg : array_like
        θ in degrees, each in [1e-9, 180 − 1e-9] (:data:`~grasp2f.problem.THETA_EDGE_DEG`).
    squeeze : array_like
        λ' ≥ 0.
    load_angle_deg, force, moment : array_like
        α in degrees, F* ≥ 0 and M*.

    Returns
    -------
    Evaluation
        Arrays of the broadcast shape of the inputs.

    Raises
    ------
    ModelError
        θ closer to 0° or 180° than 1e-9°, λ' or F* negative, or a non-finite input.
    """
    problem = as_problem(problem)
    th, lam, al, f, m = np.broadcast_arrays(*(np.asarray(v, float) for v in
                                             (angle_deg, squeeze, load_angle_deg, force, moment)))
    for name, v in (("angle_deg", th), ("squeeze", lam), ("load_angle_deg", al), ("force", f), ("moment", m)):
        if not np.all(np.isfinite(v)):
            raise ModelError(f"{name} must be finite (got {float(v[~np.isfinite(v)].flat[0])!r})")
    check_grasp_angle(th, "angle_deg")
    if np.any(lam < 0) or np.any(f < 0):
        raise ModelError("squeeze and force must be ≥ 0")
    t = np.deg2rad(th)
    forces = contact_forces(t, load_vector(lam, al, f, m))  # (..., 4), Eq. (3.39)
    table = row_table(problem)
    joints, geom = geometry_columns(problem, t)  # reach and clearance margins, θ only
    joints_deg = zeta = torques = None
    xs = [forces[..., k].copy() for k in range(4)]
    if problem.hand is not None:
        torques = torques_at(problem.hand, t, joints, forces)
        if table.n_basis == 8:
            xs += [torques[..., k].copy() for k in range(4)]
        joints_deg = np.degrees(joints)
        psi = problem.hand.tilt_deg
        zeta = np.stack([joints_deg[..., 0] - psi, joints_deg[..., 0] + joints_deg[..., 1] - psi,
                         joints_deg[..., 2] - psi, joints_deg[..., 2] + joints_deg[..., 3] - psi], -1)
        zeta = (zeta + 180.0) % 360.0 - 180.0
    rows = table.columns(xs) + geom
    names, groups = _groups(problem)
    # per constraint the smallest margin of its rows (the two sides of a cone, of a torque,
    # of reach; the four link pairs of the fingers): μ C'n − |C't|, τ'max − |τ'|, …
    cols = []
    for idx in groups:
        acc = rows[idx[0]]
        for k in idx[1:]:
            acc = np.minimum(acc, rows[k])  # nan (undefined) propagates
        cols.append(np.broadcast_to(acc, th.shape))
    margins = np.stack(cols, axis=-1)
    with np.errstate(invalid="ignore"):
        holds = np.all(margins >= 0.0, axis=-1)
    return Evaluation(th, lam, al, f, m, forces, friction_angles(forces), joints_deg, zeta, torques,
                      names, margins, holds)
