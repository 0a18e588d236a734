"""The whole state of a grasp: joint angles, forces, torques and margins.

Vectorised: every argument broadcasts like numpy, and the result holds arrays
of the broadcast shape (...).  This is what ``grasp2f evaluate`` prints.
"""

from __future__ import annotations

__all__ = ["Evaluation", "evaluate", "BLOCK"]

import math
from dataclasses import dataclass

import numpy as np

from .clearance import pose_clearance
from .constraints import constraints_of, row_table
from .contact import contact_components, sincos_deg
from .errors import ModelError
from .kinematics import finger_poses, pose_angles, pose_torques, tip_forces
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


_RAD = math.pi / 180.0  # np.radians multiplies by this constant: the same bits, without its slow loop
_DEG = 180.0 / math.pi

BLOCK = 16384
"""Grasps per block of the vectorised kernels: temporaries stay in cache and their peak is flat."""


def _validate(raw) -> None:
    """Finite inputs, θ within the edge bound, λ' ≥ 0 and F* ≥ 0 (before broadcasting: cheap)."""
    for name, v in zip(("angle_deg", "squeeze", "load_angle_deg", "force", "moment"), raw):
        if not np.all(np.isfinite(v)):
            raise ModelError(f"{name} must be finite (got {float(v[~np.isfinite(v)].flat[0])!r})")
    check_grasp_angle(raw[0], "angle_deg")
    if np.any(raw[1] < 0) or np.any(raw[3] < 0):
        raise ModelError("squeeze and force must be ≥ 0")


def flat_block(v: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Elements ``start … stop − 1`` of ``v`` in C order (a view when ``v`` is contiguous)."""
    if v.flags.c_contiguous:
        return v.reshape(-1)[start:stop]
    return v.flat[start:stop]


def evaluate(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0, *,
             block: int = BLOCK) -> Evaluation:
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
    block : int
        Grasps per block of the kernel (speed and peak memory only; the
        results do not depend on it).

    Returns
    -------
    Evaluation
        Arrays of the broadcast shape of the inputs.

    Raises
    ------
    ModelError
        θ closer to 0° or 180° than 1e-9°, λ' or F* negative, a non-finite
        input, or ``block`` < 1.

    Examples
    --------
    The thesis grasp θ = 135°, λ' = 1 under the nominal load (F* = 1 along
    −y): each normal force is λ' sin θ + 1/(2√2) = 3/(2√2):

    >>> from grasp2f import evaluate, load_config
    >>> ev = evaluate(load_config("configs/whalen1988.toml"), 135.0, 1.0)
    >>> bool(ev.holds), ev.forces.round(6).tolist()
    (True, [1.06066, -0.353553, 1.06066, 0.353553])
    """
    problem = as_problem(problem)
    raw = [np.asarray(v, float) for v in (angle_deg, squeeze, load_angle_deg, force, moment)]
    _validate(raw)
    if not (isinstance(block, (int, np.integer)) and block >= 1):
        raise ModelError(f"block must be an integer ≥ 1 (got {block!r})")
    th, lam, al, f, m = np.broadcast_arrays(*raw)
    names, groups = _groups(problem)
    n, hand = th.size, problem.hand
    out = {"forces": np.empty((n, 4)), "beta": np.empty((n, 2)), "margins": np.empty((n, len(names))),
           "holds": np.empty(n, bool)}
    if hand is not None:
        out.update(joints=np.empty((n, 4)), zeta=np.empty((n, 4)), torques=np.empty((n, 4)))
    table = row_table(problem)
    for start in range(0, n, block):
        stop = min(n, start + block)
        _kernel(problem, table, groups, [flat_block(v, start, stop) for v in (th, lam, al, f, m)],
                {k: v[start:stop] for k, v in out.items()})
    shaped = {k: v.reshape(th.shape + v.shape[1:]) for k, v in out.items()}
    return Evaluation(th, lam, al, f, m, shaped["forces"], shaped["beta"], shaped.get("joints"), shaped.get("zeta"),
                      shaped.get("torques"), names, shaped["margins"], shaped["holds"])


def _wrap_deg(z):
    """(z + 180) mod 360 − 180 for z in [−540°, 540°): two compares instead of a floating mod."""
    z = np.where(z >= 180.0, z - 360.0, z)
    return np.where(z < -180.0, z + 360.0, z)


def _kernel(problem: GraspProblem, table, groups, inputs, out) -> None:
    """One block of :func:`evaluate`: trig once per distinct angle, one array per quantity.

    sin/cos of θ and α once; θ ± ψ by angle addition; the IK by algebra
    (:func:`~grasp2f.kinematics.finger_poses`); torques as cross products;
    margins from :meth:`~grasp2f.constraints.RowTable.columns` and the
    geometric rows; each output column written into ``out``.
    """
    th, lam, al, f, m = inputs
    t = th * _RAD
    s, c = np.sin(t), np.cos(t)
    sa, ca = sincos_deg(al)  # exact at multiples of 90°: α = 180° has sin α = 0, not 1.2e-16
    lx, ly = -f * sa, f * ca
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        forces = contact_components(s, c, lam, lx, ly, m)  # Eq. (3.39)
        for k in range(4):
            out["forces"][:, k] = forces[k]
        out["beta"][:, 0] = np.arctan2(forces[1], forces[0]) * _DEG  # Eqs. (4.4)–(4.5)
        out["beta"][:, 1] = np.arctan2(forces[3], forces[2]) * _DEG
        xs = list(forces)
        geom: list = []
        hand = problem.hand
        if hand is not None:
            f1, f2 = finger_poses(hand, problem.radius, s, c)
            f1x, f1y, f2x, f2y = tip_forces(hand, s, c, *forces)
            tau = pose_torques(f1, f1x, f1y, hand.palm_width) + pose_torques(f2, f2x, f2y, hand.palm_width)
            q = pose_angles(f1) + pose_angles(f2)
            psi = hand.tilt_deg
            for k in range(4):
                out["torques"][:, k] = tau[k]
                out["joints"][:, k] = q[k] * _DEG
            z1, z4 = out["joints"][:, 0] - psi, out["joints"][:, 2] - psi  # Eqs. (3.144)–(3.147)
            zeta = (z1, z1 + out["joints"][:, 1], z4, z4 + out["joints"][:, 3])
            for k in range(4):
                out["zeta"][:, k] = _wrap_deg(zeta[k])
            if table.n_basis == 8:
                xs += list(tau)
            geom = [f1.far, f1.near, f2.far, f2.near]
            if hand.clearance:
                geom += pose_clearance(hand, problem.radius, f1, f2)
        rows = table.columns(xs) + geom
        holds = out["holds"]
        holds[:] = True
        # per constraint the smallest margin of its rows (the two sides of a cone, of a torque,
        # of reach; the four link pairs of the fingers); nan (undefined) propagates and fails
        for g, idx in enumerate(groups):
            acc = rows[idx[0]]
            for k in idx[1:]:
                acc = np.minimum(acc, rows[k])
            out["margins"][:, g] = acc
            holds &= acc >= 0.0
