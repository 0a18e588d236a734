"""The whole state of a grasp: joint angles, forces, torques and margins.

Vectorised: every argument broadcasts like numpy, and the result holds arrays
of the broadcast shape (...).  This is what ``grasp2f evaluate`` prints.
"""

from __future__ import annotations

__all__ = ["Evaluation", "evaluate", "BLOCK", "EVALUATE_BLOCK"]

import math
from dataclasses import dataclass

import numpy as np

from .constraints import constraints_of, row_table
from .contact import sincos_deg
from .errors import ModelError
from .kinematics import FingerPose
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


_LAST: list = []  # [(problem, layout)] of the last call: a frozen problem's rows never change


def _layout(problem: GraspProblem) -> tuple:
    """(names, groups, (n_basis, row plan)) of ``problem``, the last one kept by identity (hashing costs more)."""
    last = _LAST[0] if _LAST else None
    if last is not None and last[0] is problem:
        return last[1]
    names, groups = _groups(problem)
    table = row_table(problem)
    layout = (names, groups, (table.n_basis, _row_plan(table)))
    _LAST[:] = [(problem, layout)]
    return layout


_RAD = math.pi / 180.0  # np.radians multiplies by this constant: the same bits, without its slow loop
_DEG = 180.0 / math.pi

BLOCK = 16384
"""Grasps per block of the vectorised kernels: temporaries stay in cache and their peak is flat."""

EVALUATE_BLOCK = 8192
"""Default grasps per block of :func:`evaluate`: its ≈ 75 work arrays (8 bytes a grasp each, 4.5 MiB) stay in
L3, and the ≈ 400 ufunc calls per block cost ≈ 40 ns a grasp (measured: 4096 is 15 % slower, 16384 no faster)."""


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
             block: int = EVALUATE_BLOCK) -> Evaluation:
    """Evaluate grasps (θ, λ') under loads (α, F*, M*).

    The batch is processed in blocks of ``block`` grasps.  Every block reuses
    one set of work arrays (ufuncs with ``out=``), so the work memory is
    ≈ 75 arrays of ``min(block, n)`` floats whatever the batch size, and no
    operation allocates; one idle set (≤ 4.5 MiB, only for ``block`` ≤
    :data:`EVALUATE_BLOCK`) is kept for the next call, which then touches no
    fresh memory.  Each quantity is computed once per grasp:
    sin and cos of θ and of α once (θ ± ψ by angle addition), the inverse
    kinematics by algebra (:func:`~grasp2f.kinematics.finger_poses`), the
    torques as cross products (:func:`~grasp2f.kinematics.pose_torques`), the
    load rows of :func:`~grasp2f.constraints.row_table` with ±1 coefficients
    as additions, the clearance rows of :func:`~grasp2f.clearance.pose_clearance`.
    The operations are those of these functions, in their order, so the
    results are theirs bit for bit, for every block size.  Inputs of size 1
    (the default load, say) are used as scalars: not copied, their sin and
    cos taken once.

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
        Grasps per block of the kernel, ≥ 1 (default :data:`EVALUATE_BLOCK`).
        Speed and peak memory only: the results are bit-identical for every
        block size.  The work arrays take about 75 · 8 · min(block, n)
        bytes.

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
    raw = [np.asarray(v, float) for v in (angle_deg, squeeze, load_angle_deg, force, moment)]
    _validate(raw)
    if not (isinstance(block, (int, np.integer)) and block >= 1):
        raise ModelError(f"block must be an integer ≥ 1 (got {block!r})")
    th, lam, al, f, m = np.broadcast_arrays(*raw)
    names, groups, plan = _layout(problem)
    n, hand = th.size, problem.hand
    out = {"forces": np.empty((n, 4)), "beta": np.empty((n, 2)), "margins": np.empty((n, len(names))),
           "holds": np.empty(n, bool)}
    if hand is not None:
        out.update(joints=np.empty((n, 4)), zeta=np.empty((n, 4)), torques=np.empty((n, 4)))
    if n:
        # size-1 inputs as Python floats (their broadcast value): no copies, and the sin/cos of a scalar α once
        scalar = [None] + [float(v.reshape(-1)[0]) if v.size == 1 else None for v in raw[1:]]
        sincos = None
        if scalar[2] is not None:
            sa, ca = sincos_deg(np.full(1, scalar[2]))  # the same elementwise formula as on a block
            sincos = (float(sa[0]), float(ca[0]))
        work = _Work.take(min(int(block), n))
        for start in range(0, n, block):
            stop = min(n, start + block)
            work.start(stop - start)
            inputs: list[float | np.ndarray] = [flat_block(th, start, stop)]
            inputs += [s if s is not None else flat_block(v, start, stop) for s, v in zip(scalar[1:], (lam, al, f, m))]
            _kernel(problem, plan, groups, inputs, sincos, {k: v[start:stop] for k, v in out.items()}, work)
        work.give_back()
    shaped = {k: v.reshape(th.shape + v.shape[1:]) for k, v in out.items()}
    return Evaluation(th, lam, al, f, m, shaped["forces"], shaped["beta"], shaped.get("joints"), shaped.get("zeta"),
                      shaped.get("torques"), names, shaped["margins"], shaped["holds"])


class _Work(dict):
    """Named work arrays of one block length, allocated on first use and reused by every block.

    ``work[name]`` is the array ``name``, of the length of the current block
    (a name ending in ``?`` is bool).  A name is one quantity at a time: the
    kernel writes each with ``out=`` and reads it before the name is written
    again.  Quantities that die within one phase of the kernel share arrays
    (:data:`_SHARED`).  The dict holds the views of the current block length
    (a C-level lookup); the full-length arrays live in ``store``.

    One idle set is kept between calls (:meth:`take`, :meth:`give_back`) when
    its length is at most :data:`EVALUATE_BLOCK`: fresh memory costs a page
    fault per 4 KiB on first touch, more than the arithmetic on it.  That
    bounds what stays allocated to about 75 · 8 · EVALUATE_BLOCK bytes
    (4.5 MiB); a larger ``block`` allocates per call and keeps nothing.
    """

    _idle: list = []  # at most one spare set (list.pop/append are atomic: a concurrent call makes its own)

    def __init__(self, size: int):
        super().__init__()
        self.store: dict = {}
        self.size = self.n = size

    @classmethod
    def take(cls, size: int) -> _Work:
        """A set for blocks of up to ``size`` grasps: the idle one if it is long enough, else a new one."""
        try:
            work = cls._idle.pop()
        except IndexError:
            return cls(size)
        if work.size < size:
            return cls(size)
        work.n = -1
        work.clear()
        return work

    def give_back(self) -> None:
        """Keep this set for the next call if it is at most :data:`EVALUATE_BLOCK` long and none is kept."""
        if self.size <= EVALUATE_BLOCK and not _Work._idle:
            self.clear()
            _Work._idle.append(self)

    def start(self, n: int) -> None:
        """Begin a block of ``n`` ≤ size grasps (the last block may be shorter)."""
        if n != self.n:
            self.n = n
            self.clear()

    def __missing__(self, name: str) -> np.ndarray:
        slot = _SHARED.get(name, name)
        base = self.store.get(slot)
        if base is None:
            base = self.store[slot] = np.empty(self.size, bool if slot.endswith("?") else float)
        v = self[name] = base[: self.n]
        return v


def _shared_names() -> dict:
    """Work arrays of quantities that die within one phase of :func:`_kernel` share the slots ``p0, p1, …``.

    Phases in kernel order; every quantity of a phase is dead before the
    next phase writes its slots (outputs that live on — contact forces,
    finger poses, tips, torques, geometric rows — keep their own arrays).
    """
    phases = [
        # sin/cos of θ and α, the load, the factors of Eq. (3.39)
        ["t", "al_mod", "al_rad", "sa", "ca", "nf", "lx", "ly", "two_lam", "cf_a", "cf_b", "cf_d", "cf_inv",
         "cf_mc", "cf_ms"],
        ["f1x", "f1d2", "f2x", "f2d2"] + [""] * 4,  # the IK's base-to-tip vectors; then the tip forces
        [""] * 4 + ["fx1", "fy1", "fx2", "fy2"],
        [""] * 8 + ["q0", "q1", "q2", "q3", "z1", "z4", "z12", "z45"],  # joint angles and ζ
        [f"f{i}u{k}{c}" for i in (1, 2) for k in (0, 1) for c in "xy"]  # clearance: link directions, sides
        + [f"side{i}{k}{q}" for i in range(2) for k in range(2) for q in range(3)],
        [f"row{k}" for k in range(16)] + ["row_term"],  # the load rows (≤ 16: unisense, friction, crush, torque)
    ]
    return {name: f"p{slot}" for names in phases for slot, name in enumerate(names) if name}


_SHARED = _shared_names()


def _row_plan(table) -> list:
    """Per load row of the :class:`~grasp2f.constraints.RowTable`: its (quantity, coefficient) terms and limit."""
    return [([(int(j), float(table.basis[k, j])) for j in np.nonzero(table.basis[k])[0]], float(table.limit[k]))
            for k in range(len(table.limit))]


def _load_rows(plan, xs, work) -> list:
    """:meth:`RowTable.columns` (``const=1``, unscaled) into work arrays, bit for bit.

    ``limit + Σ coef·X`` summed in the table's order; a coefficient ±1 is a
    signed addition (1·x = x and x + (−y) = x − y exactly in IEEE arithmetic),
    a row that is one quantity with coefficient 1 and no limit is that array.
    """
    rows = []
    for k, (terms, limit) in enumerate(plan):
        r = f"row{k}"
        j, a = terms[0]
        if a == 1.0 or a == -1.0:
            sign, acc = a, xs[j]  # the value is sign · acc
        else:
            sign, acc = 1.0, np.multiply(xs[j], a, out=work[r])
        for j, a in terms[1:]:
            x = xs[j]
            if a != 1.0 and a != -1.0:
                x = np.multiply(x, a, out=work["row_term"])
                a = 1.0
            if sign == 1.0:
                acc = (np.add if a == 1.0 else np.subtract)(acc, x, out=work[r])
            elif a == 1.0:
                acc = np.subtract(x, acc, out=work[r])  # (−acc) + x
            else:  # (−acc) + (−x); −(acc + x) would turn +0 into −0
                acc = np.subtract(np.negative(acc, out=work[r]), x, out=work[r])
            sign = 1.0
        if limit != 0.0:
            acc = np.add(acc, limit, out=work[r]) if sign == 1.0 else np.subtract(limit, acc, out=work[r])
            sign = 1.0
        if sign == -1.0:
            acc = np.negative(acc, out=work[r])
        rows.append(acc)
    return rows


def _sincos_deg_block(al, work):
    """:func:`~grasp2f.contact.sincos_deg` of one block, bit for bit, into work arrays.

    Skips the floating mod when every angle is in [0°, 360°) already (there
    ``mod(α, 360) = α``; −0 becomes +0, which the exact quadrant points map
    alike), and the quadrant fix-up when no angle is a multiple of 90°.
    """
    if al.min() >= 0.0 and al.max() < 360.0:
        r = al
    else:
        r = np.mod(al, 360.0, out=work["al_mod"])
    x = np.multiply(r, _RAD, out=work["al_rad"])
    s, c = np.sin(x, out=work["sa"]), np.cos(x, out=work["ca"])
    zs, zc, b = work["al_zs?"], work["al_zc?"], work["al_b?"]
    np.logical_or(np.equal(r, 0.0, out=zs), np.equal(r, 180.0, out=b), out=zs)
    np.logical_or(np.equal(r, 90.0, out=zc), np.equal(r, 270.0, out=b), out=zc)
    if zs.any() or zc.any():  # the formulas of sincos_deg
        s[...] = np.where(zs, 0.0, np.where(r == 90.0, 1.0, np.where(r == 270.0, -1.0, s)))
        c[...] = np.where(zc, 0.0, np.where(r == 0.0, 1.0, np.where(r == 180.0, -1.0, c)))
    return s, c


def _times(a, b, out):
    """a · b: a Python float for two scalars, else into ``out``."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.multiply(a, b, out=out)
    return a * b


def _minus(a, b, out):
    """a − b: a Python float for two scalars, else into ``out``."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.subtract(a, b, out=out)
    return a - b


def _contact_forces(work, s, c, lam, lx, ly, m):
    """:func:`~grasp2f.contact.contact_components` into work arrays (Eq. 3.39), common factors once."""
    mul, add, sub = np.multiply, np.add, np.subtract
    two_lam = _times(lam, 2.0, work["two_lam"])
    a = mul(mul(two_lam, s, out=work["cf_a"]), s, out=work["cf_a"])
    a = add(a, mul(mul(ly, c, out=work["t1"]), s, out=work["t1"]), out=a)  # 2λ's s s + L_y c s
    b = mul(mul(two_lam, c, out=work["cf_b"]), s, out=work["cf_b"])  # 2λ' c s
    d = mul(mul(ly, s, out=work["cf_d"]), s, out=work["cf_d"])  # L_y s s
    inv = np.true_divide(1.0, mul(s, 2.0, out=work["cf_inv"]), out=work["cf_inv"])
    mc, ms = mul(m, c, out=work["cf_mc"]), mul(m, s, out=work["cf_ms"])
    c1n = mul(sub(sub(a, lx, out=work["c1n"]), mc, out=work["c1n"]), inv, out=work["c1n"])
    c1t = mul(add(sub(b, d, out=work["c1t"]), ms, out=work["c1t"]), inv, out=work["c1t"])
    c2n = mul(add(add(a, lx, out=work["c2n"]), mc, out=work["c2n"]), inv, out=work["c2n"])
    c2t = mul(add(sub(d, b, out=work["c2t"]), ms, out=work["c2t"]), inv, out=work["c2t"])  # (−b) + d = d − b
    return c1n, c1t, c2n, c2t


def _pose(work, tag, base_x, tip_x, tip_y, l1, l2, elbow_sign) -> FingerPose:
    """:func:`~grasp2f.kinematics.finger_poses` of one finger (its ``_finger_pose``) into work arrays."""
    mul, add, sub, div = np.multiply, np.add, np.subtract, np.true_divide
    x = sub(tip_x, base_x, out=work[tag + "x"])
    y = tip_y
    d2 = add(mul(x, x, out=work[tag + "d2"]), mul(y, y, out=work["t1"]), out=work[tag + "d2"])
    d = np.sqrt(d2, out=work["t2"])
    far = sub(l1 + l2, d, out=work[tag + "far"])
    near = sub(d, abs(l1 - l2), out=work[tag + "near"])
    ok = np.bitwise_and(np.greater_equal(far, 0, out=work[tag + "ok?"]),
                        np.greater_equal(near, 0, out=work["b1?"]), out=work[tag + "ok?"])
    cos2 = work[tag + "cos2"]
    div(sub(sub(d2, l1 * l1, out=cos2), l2 * l2, out=cos2), 2 * l1 * l2, out=cos2)
    np.clip(cos2, -1.0, 1.0, out=cos2)
    add(cos2, 0.0, out=cos2)  # + where(ok, 0, nan) of finger_poses
    bad = np.logical_not(ok, out=work["b1?"])
    if bad.any():
        np.copyto(cos2, np.nan, where=bad)
    sin2 = work[tag + "sin2"]
    mul(sub(1.0, cos2, out=sin2), add(cos2, 1.0, out=work["t1"]), out=sin2)
    mul(np.sqrt(sin2, out=sin2), float(elbow_sign), out=sin2)
    kc = add(mul(cos2, l2, out=work["t1"]), l1, out=work["t1"])
    ks = mul(sin2, l2, out=work["t2"])
    cos1 = div(add(mul(x, kc, out=work[tag + "cos1"]), mul(y, ks, out=work["t3"]), out=work[tag + "cos1"]), d2,
               out=work[tag + "cos1"])
    sin1 = div(sub(mul(y, kc, out=work[tag + "sin1"]), mul(x, ks, out=work["t3"]), out=work[tag + "sin1"]), d2,
               out=work[tag + "sin1"])
    jx = add(mul(cos1, l1, out=work[tag + "jx"]), base_x, out=work[tag + "jx"])
    jy = mul(sin1, l1, out=work[tag + "jy"])
    return FingerPose(base_x, x, y, far, near, ok, cos2, sin2, cos1, sin1, jx, jy, tip_x, tip_y)


def _side(work, name, line, p):
    """``clearance._side``: signed distance of p from a line (point, unit direction) into ``work[name]``."""
    ax, ay, ux, uy = line
    r, t = work[name], work["t_side"]
    exact = not isinstance(ay, np.ndarray) and ay == 0.0 and math.copysign(1.0, ay) > 0
    dy = p[1] if exact and isinstance(p[1], np.ndarray) else _minus(p[1], ay, r)  # x − (+0) = x exactly
    np.multiply(ux, dy, out=r)
    np.multiply(uy, _minus(p[0], ax, t), out=t)
    return np.subtract(r, t, out=r)


def _clearance(work, hand, r: float, poses, diffs) -> list:
    """:func:`~grasp2f.clearance.pose_clearance` into work arrays (``diffs``: J − B, P − J of each finger)."""
    mul, add, sub, div = np.multiply, np.add, np.subtract, np.true_divide
    h = hand.object_height
    out = []
    for tag, f, l2, (abx, _, _) in (("f1", poses[0], hand.finger1[1], diffs[0]),
                                    ("f2", poses[1], hand.finger2[1], diffs[1])):
        jx, jy, px, py = f.joint_x, f.joint_y, f.tip_x, f.tip_y
        # _seg_dist(B, J; C): a = B = (base_x, 0), b = J, p = C = (0, h); J − B is abx, jy − 0 is jy
        aby, apx, apy = jy, 0.0 - f.base_x, h - 0.0
        t1, t2, t3 = work["t1"], work["t2"], work["t3"]
        sp = add(mul(abx, apx, out=t1), mul(aby, apy, out=t2), out=t1)
        den = add(mul(abx, abx, out=t2), mul(aby, aby, out=t3), out=t2)
        sp = np.clip(div(sp, den, out=t1), 0.0, 1.0, out=t1)
        ex = sub(apx, mul(sp, abx, out=t2), out=t2)
        ey = sub(apy, mul(sp, aby, out=t3), out=t3)
        dist = np.sqrt(add(mul(ex, ex, out=t2), mul(ey, ey, out=t3), out=t2), out=t2)
        prox = sub(dist, r, out=work[tag + "prox"])
        distal = work[tag + "distal"]
        mul(sub(jx, px, out=distal), px, out=distal)
        add(distal, mul(sub(jy, py, out=t2), sub(py, h, out=t3), out=t2), out=distal)
        div(distal, l2, out=distal)
        out += [prox, distal, jy]
    lines, pts = [], []
    for tag, f, (l1, l2), (bx, dx, dy) in (("f1", poses[0], hand.finger1, diffs[0]),
                                           ("f2", poses[1], hand.finger2, diffs[1])):
        lines.append([(f.base_x, 0.0, div(bx, l1, out=work[tag + "u0x"]), div(f.joint_y, l1, out=work[tag + "u0y"])),
                      (f.joint_x, f.joint_y, div(dx, l2, out=work[tag + "u1x"]), div(dy, l2, out=work[tag + "u1y"]))])
        pts.append([(f.base_x, 0.0), (f.joint_x, f.joint_y), (f.tip_x, f.tip_y)])
    # side[i][k][q]: point q of the other finger against link k of finger i
    side = [[[_side(work, f"side{i}{k}{q}", lines[i][k], pts[1 - i][q]) for q in range(3)] for k in range(2)]
            for i in range(2)]
    for k1 in (0, 1):  # proximal, distal link of finger 1
        for k2 in (0, 1):  # … of finger 2
            u = mul(side[0][k1][k2], side[0][k1][k2 + 1], out=work["t1"])
            v = mul(side[1][k2][k1], side[1][k2][k1 + 1], out=work["t2"])
            out.append(div(np.maximum(u, v, out=work[f"pair{k1}{k2}"]), r, out=work[f"pair{k1}{k2}"]))
    return out


def _wrap_into(z, mask, dst) -> None:
    """ζ into [−180°, 180°) in place, then copied to ``dst``; for z in [−540°, 540°).

    ``where(z ≥ 180, z − 360, z)``, then ``where(z < −180, z + 360, z)``: two
    compares instead of a floating mod, and no work where nothing wraps.
    """
    if np.greater_equal(z, 180.0, out=mask).any():
        np.subtract(z, 360.0, out=z, where=mask)
    if np.less(z, -180.0, out=mask).any():
        np.add(z, 360.0, out=z, where=mask)
    np.copyto(dst, z)


def _kernel(problem: GraspProblem, plan, groups, inputs, sincos, out, work) -> None:
    """One block of :func:`evaluate` into ``out``, every temporary a :class:`_Work` array.

    The operations, in order, of :func:`~grasp2f.contact.sincos_deg`,
    :func:`~grasp2f.contact.contact_components`,
    :func:`~grasp2f.kinematics.finger_poses`, :func:`~grasp2f.kinematics.tip_forces`,
    :func:`~grasp2f.kinematics.pose_torques`, :func:`~grasp2f.kinematics.pose_angles`,
    :meth:`~grasp2f.constraints.RowTable.columns` and
    :func:`~grasp2f.clearance.pose_clearance`, each shared factor computed
    once; per constraint the smallest margin of its rows.
    """
    mul, add, sub, div = np.multiply, np.add, np.subtract, np.true_divide
    n_basis, row_plan = plan
    th, lam, al, f, m = inputs
    t = mul(th, _RAD, out=work["t"])
    s, c = np.sin(t, out=work["s"]), np.cos(t, out=work["c"])
    sa, ca = sincos if sincos is not None else _sincos_deg_block(al, work)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        nf = -f if not isinstance(f, np.ndarray) else np.negative(f, out=work["nf"])
        lx, ly = _times(nf, sa, work["lx"]), _times(f, ca, work["ly"])  # (−F* sin α, F* cos α)
        forces = _contact_forces(work, s, c, lam, lx, ly, m)  # Eq. (3.39)
        for k in range(4):
            np.copyto(out["forces"][:, k], forces[k])
        tmp = work["t1"]
        mul(np.arctan2(forces[1], forces[0], out=tmp), _DEG, out=out["beta"][:, 0])  # Eqs. (4.4)–(4.5)
        mul(np.arctan2(forces[3], forces[2], out=tmp), _DEG, out=out["beta"][:, 1])
        xs = list(forces)
        geom: list = []
        hand = problem.hand
        if hand is not None:
            r = float(problem.radius)
            psi = math.radians(hand.tilt_deg)  # contact_trig: θ ± ψ by angle addition
            if psi == 0.0:
                s1, c1, s2, c2 = s, c, s, c
            else:
                sp, cp = math.sin(psi), math.cos(psi)
                s1 = add(mul(s, cp, out=work["s1"]), mul(c, sp, out=tmp), out=work["s1"])
                c1 = sub(mul(c, cp, out=work["c1"]), mul(s, sp, out=tmp), out=work["c1"])
                s2 = sub(mul(s, cp, out=work["s2"]), mul(c, sp, out=tmp), out=work["s2"])
                c2 = add(mul(c, cp, out=work["c2"]), mul(s, sp, out=tmp), out=work["c2"])
            a, h, k = hand.palm_width, hand.object_height, hand.knuckle_sign
            tip1 = (mul(s1, -r, out=work["tx1"]), add(mul(c1, r, out=work["ty1"]), h, out=work["ty1"]))
            tip2 = (mul(s2, r, out=work["tx2"]), add(mul(c2, r, out=work["ty2"]), h, out=work["ty2"]))
            f1 = _pose(work, "f1", -a / 2, *tip1, *hand.finger1, k)
            f2 = _pose(work, "f2", a / 2, *tip2, *hand.finger2, -k)
            # tip_forces: f_i = C_in û_in + C_it û_it ((−p)·q = −(p·q), x + (−y) = x − y: the same bits)
            c1n, c1t, c2n, c2t = forces
            f1x = add(mul(c1n, s1, out=work["fx1"]), mul(c1t, c1, out=tmp), out=work["fx1"])
            f1y = sub(mul(c1t, s1, out=work["fy1"]), mul(c1n, c1, out=tmp), out=work["fy1"])
            f2x = sub(mul(c2t, c2, out=work["fx2"]), mul(c2n, s2, out=tmp), out=work["fx2"])
            f2y = sub(np.negative(mul(c2n, c2, out=work["fy2"]), out=work["fy2"]), mul(c2t, s2, out=tmp),
                      out=work["fy2"])
            tau, diffs = [], []
            for tag, pose, fx, fy in (("f1", f1, f1x, f1y), ("f2", f2, f2x, f2y)):
                # pose_torques: τ_elbow = (P − J) × f, τ_base = (J − B) × f + τ_elbow, over a
                bx = sub(pose.joint_x, pose.base_x, out=work[tag + "bx"])
                dx = sub(pose.tip_x, pose.joint_x, out=work[tag + "dx"])
                dy = sub(pose.tip_y, pose.joint_y, out=work[tag + "dy"])
                te = sub(mul(dx, fy, out=work[tag + "te"]), mul(dy, fx, out=tmp), out=work[tag + "te"])
                tb = sub(mul(bx, fy, out=work[tag + "tb"]), mul(pose.joint_y, fx, out=tmp), out=work[tag + "tb"])
                add(tb, te, out=tb)
                tau += [div(tb, a, out=tb), div(te, a, out=te)]
                diffs.append((bx, dx, dy))
            psi_deg = hand.tilt_deg
            joints = []
            for j, (sn, cs) in enumerate(((f1.sin1, f1.cos1), (f1.sin2, f1.cos2), (f2.sin1, f2.cos1),
                                          (f2.sin2, f2.cos2))):
                np.copyto(out["torques"][:, j], tau[j])
                q = mul(np.arctan2(sn, cs, out=work[f"q{j}"]), _DEG, out=work[f"q{j}"])  # pose_angles, degrees
                np.copyto(out["joints"][:, j], q)
                joints.append(q)
            # ζ, Eqs. (3.144)–(3.147); x − (+0) = x, so ψ = 0 subtracts nothing
            if psi_deg == 0.0 and math.copysign(1.0, psi_deg) > 0:
                z1, z4 = joints[0], joints[2]
            else:
                z1, z4 = sub(joints[0], psi_deg, out=work["z1"]), sub(joints[2], psi_deg, out=work["z4"])
            z12, z45 = add(z1, joints[1], out=work["z12"]), add(z4, joints[3], out=work["z45"])
            mask = work["b1?"]
            for j, z in enumerate((z1, z12, z4, z45)):
                _wrap_into(z, mask, out["zeta"][:, j])
            if n_basis == 8:  # the table has torque rows
                xs += tau
            geom = [f1.far, f1.near, f2.far, f2.near]
            if hand.clearance:
                geom += _clearance(work, hand, r, (f1, f2), diffs)
        rows = _load_rows(row_plan, xs, work) + geom
        # per constraint the smallest margin of its rows (the two sides of a cone, of a torque, of reach; the
        # four link pairs of the fingers); nan (undefined) propagates and fails.  Every constraint holds
        # exactly when the smallest margin of all is ≥ 0 (np.minimum propagates nan).
        least = work["least"]
        margins = out["margins"]
        for g, idx in enumerate(groups):
            acc = rows[idx[0]]
            if len(idx) > 1:
                acc = np.minimum(acc, rows[idx[1]], out=work["group"])
                for i in idx[2:]:
                    np.minimum(acc, rows[i], out=acc)
            np.copyto(margins[:, g], acc)
            if g == 0:
                np.copyto(least, acc)
            else:
                np.minimum(least, acc, out=least)
        np.greater_equal(least, 0.0, out=out["holds"])
