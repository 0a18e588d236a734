"""The whole state of a grasp: joint angles, forces, torques and margins.

Vectorised: every argument broadcasts like numpy, and the result holds arrays
of the broadcast shape (...).  This is what ``grasp2f evaluate`` prints, and
its ``holds`` is the verdict every command's answer is checked against: the
margins are those of :func:`~grasp2f.constraints.row_values`, the one
formula of every constraint row.
"""

from __future__ import annotations

__all__ = ["Evaluation", "evaluate", "BLOCK", "EVALUATE_BLOCK", "rows_hold"]

import math
from dataclasses import dataclass

import numpy as np

from .checks import as_real_array, check_broadcast, check_count, check_grasp_angle, check_load_arrays
from .constraints import constraints_of
from .model.grasp import sincos_deg
from .model.ops import NUMPY_OPS
from .model.rows import row_values
from .problem import GraspProblem, as_problem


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
    joints_deg : ndarray or None, shape (..., n)
        The joint angles of ``hand.joints`` in degrees: φ1, φ2, φ4, φ5 for
        two-link fingers, φ1, φ2, φ3, φ4, φ5, φ6 for three-link ones (nan
        where unreachable); None without hand.
    zeta_deg : ndarray or None, shape (..., n)
        The links' angles from x_o: ζ1 = φ1 − ψ, ζ12 = φ1 + φ2 − ψ, ζ4 = φ4 − ψ,
        ζ45 = φ4 + φ5 − ψ, Eqs. (3.144)–(3.147), and ζ123 = ζ12 + φ3,
        ζ456 = ζ45 + φ6 on three-link fingers; degrees, in [−180°, 180°).
    torques : ndarray or None, shape (..., n)
        τ' = τ/(a F_nom) of the joints of ``hand.joints`` (1, 2, 4, 5 for
        two-link fingers; nan where unreachable); None without hand.
    names : tuple of str
        Constraint names, e.g. ``"friction contact 1"``.
    margins : ndarray, shape (..., len(names))
        Per constraint the smallest margin of its rows: C'in (unisense),
        μ C'in − |C'it| (friction), C'n,max − C'in (crush), τ'max − |τ'|
        (torque), both reach margins in length units (reach), the clearance
        margins of :mod:`grasp2f.clearance` in length units (nan where the
        finger cannot reach).  ≥ 0 holds.  A load row's margin is
        w_k (a_k + b_k λ') of :class:`~grasp2f.constraints.RowValues`.
    holds : ndarray of bool, shape (...)
        Every constraint holds (every margin ≥ 0; nan fails).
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

BLOCK = 32768
"""Grasps per block of the vectorised kernels (:func:`~grasp2f.squeeze_range`): the peak of the temporaries
is flat in the batch size, and at 256 KiB each numpy reuses a temporary operand's buffer for the result
(measured on the benchmark's LP problem, paired: 9 % faster than 16384, 26 % faster than 8192)."""

EVALUATE_BLOCK = 32768
"""Default grasps per block of :func:`evaluate`: peak memory stays flat in the batch size (its
temporaries, ≈ 150 arrays of 8 bytes a grasp, ≈ 40 MiB a block).  A block of 32768 makes each
temporary 256 KiB, the size from which numpy reuses a temporary operand's buffer for the result
(temporary elision): measured paired with np.sin at 10⁵ grasps, 28.8× against 34.1× (16384) and
36.8× (8192)."""


def flat_block(v: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Elements ``start … stop − 1`` of ``v`` in C order (a view when ``v`` is contiguous)."""
    if v.flags.c_contiguous:
        return v.reshape(-1)[start:stop]
    return v.flat[start:stop]


def rows_hold(values, squeeze):
    """The verdict: every geometric margin and every load row a_k + b_k λ' is ≥ 0 (nan fails).

    Parameters
    ----------
    values : RowValues
        From :func:`~grasp2f.constraints.row_values` (floats or arrays).
    squeeze : float or ndarray
        λ'.

    Returns
    -------
    bool or ndarray of bool
        What :attr:`Evaluation.holds` says at these grasps.
    """
    ok = True
    with np.errstate(invalid="ignore", over="ignore"):
        for g in values.geom:
            ok = ok & (g >= 0)
        for a, b in zip(values.a, values.b):
            ok = ok & (a + b * squeeze >= 0)
    return ok


def evaluate(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0, *,
             block: int = EVALUATE_BLOCK) -> Evaluation:
    """Evaluate grasps (θ, λ') under loads (α, F*, M*).

    Every quantity comes from :func:`~grasp2f.constraints.row_values`, the
    one formula of the rows: the contact forces C' = C'_p + λ' C'_h
    (Eq. 3.39), the finger poses (Eqs. 3.160–3.183), the joint torques
    τ' = τ'_p + λ' τ'_h (Eq. 3.132) and every margin, load rows as
    w_k (a_k + b_k λ').  The batch is processed in blocks of ``block``
    grasps, so peak memory is flat in the batch size; the results do not
    depend on the block size.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg : array_like
        θ in degrees, each in [1e-9, 180 − 1e-9] (:data:`~grasp2f.problem.THETA_EDGE_DEG`).
    squeeze : array_like
        λ' ≥ 0.
    load_angle_deg, force, moment : array_like
        α in degrees (counter-clockwise from +y_o), F* ≥ 0 and M*.
    block : int
        Grasps per block, ≥ 1 (default :data:`EVALUATE_BLOCK`).  Speed and
        peak memory only: the results are bit-identical for every block size.

    Returns
    -------
    Evaluation
        Arrays of the broadcast shape (...) of the inputs (C order), with
        the trailing axes of :class:`Evaluation`.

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
    raw = [check_grasp_angle(angle_deg, "angle_deg"), as_real_array(squeeze, "squeeze", lo=0.0),
           *check_load_arrays(load_angle_deg, force, moment)]
    check_broadcast(**dict(zip(("angle_deg", "squeeze", "load_angle_deg", "force", "moment"), raw)))
    block = check_count(block, "block")
    th, lam, al, f, m = np.broadcast_arrays(*raw)
    names, groups = _groups(problem)
    n, hand = th.size, problem.hand
    widths = {"forces": 4, "beta": 2, "margins": len(names)}
    if hand is not None:
        nj = len(hand.joints)
        widths.update(joints=nj, zeta=nj, torques=nj)
    out = _outputs(n, widths)
    out["holds"] = np.empty(n, bool)
    for start in range(0, n, int(block)):
        stop = min(n, start + int(block))
        inputs = [flat_block(v, start, stop) for v in (th, lam, al, f, m)]
        _block(problem, groups, inputs, {k: v[start:stop] for k, v in out.items()})
    shaped = {k: v.reshape(th.shape + v.shape[1:]) for k, v in out.items()}
    return Evaluation(th, lam, al, f, m, shaped["forces"], shaped["beta"], shaped.get("joints"), shaped.get("zeta"),
                      shaped.get("torques"), names, shaped["margins"], shaped["holds"])


def _outputs(n: int, widths: dict) -> dict:
    """The (n, width) float outputs of :func:`evaluate`: C-contiguous pieces of one allocation.

    One buffer instead of six: a repeated call reuses the memory the last result freed (the
    allocator keeps one freed block of this size; six were returned to the system and every
    first touch of their pages cost a page fault).
    """
    buf = np.empty(n * sum(widths.values()))
    out, start = {}, 0
    for key, w in widths.items():
        out[key] = buf[start:start + n * w].reshape(n, w)
        start += n * w
    return out


def _block(problem: GraspProblem, groups, inputs, out) -> None:
    """One block of :func:`evaluate` into ``out``."""
    th, lam, al, f, m = inputs
    t = th * _RAD
    s, c = np.sin(t), np.cos(t)
    sa, ca = sincos_deg(al)
    table = problem.rows
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        v = row_values(problem, table, s, c, -f * sa, f * ca, m, NUMPY_OPS, torques=problem.hand is not None)
        fc = out["forces"]
        for k in range(4):
            np.add(v.xp[k], v.xh[k] * lam, out=fc[:, k])  # C' = C'_p + λ' C'_h
        beta = out["beta"]
        np.multiply(np.arctan2(fc[:, 1], fc[:, 0]), _DEG, out=beta[:, 0])  # Eqs. (4.4)–(4.5)
        np.multiply(np.arctan2(fc[:, 3], fc[:, 2]), _DEG, out=beta[:, 1])
        hand = problem.hand
        if v.poses is not None and hand is not None:
            tq = out["torques"]
            for j in range(len(hand.joints)):
                np.add(v.xp[4 + j], v.xh[4 + j] * lam, out=tq[:, j])
            jd = out["joints"]
            for j, x in enumerate(v.angles or ()):  # computed with the rows (torques=True)
                np.multiply(x, _DEG, out=jd[:, j])
            psi = hand.tilt_deg  # ζ, Eqs. (3.144)–(3.147), wrapped into [−180°, 180°)
            z = out["zeta"]
            first = 0
            for links in (hand.finger1, hand.finger2):  # per finger: the base link, then each link after it
                np.subtract(jd[:, first], psi, out=z[:, first])
                for k in range(first + 1, first + len(links)):
                    np.add(z[:, k - 1], jd[:, k], out=z[:, k])
                first += len(links)
            np.subtract(z, 360.0, out=z, where=z >= 180.0)
            np.add(z, 360.0, out=z, where=z < -180.0)
        w = table.weights.tolist()  # w_k ≥ 1; x · 1.0 is x, bit for bit: not computed
        rows = [(a + b * lam) * w[k] if w[k] != 1.0 else a + b * lam for k, (a, b) in enumerate(zip(v.a, v.b))]
        rows += v.geom
        margins, ok = out["margins"], out["holds"]
        ok[...] = True
        ge = np.empty(ok.shape, bool)
        for g, idx in enumerate(groups):  # per constraint the smallest margin of its rows; nan propagates
            acc = rows[idx[0]]
            for i in idx[1:]:
                acc = np.minimum(acc, rows[i])
            margins[:, g] = acc
            ok &= np.greater_equal(acc, 0.0, out=ge)  # every margin ≥ 0 (nan fails)
