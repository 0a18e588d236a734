"""Planar motion: does the grasp hold along a trajectory, and how much faster could it go?

Physics (quasi-static, d'Alembert; docs/motion.md, thesis §6.1 and (B.1)).  World
frame x horizontal, y up, gravity g_vec = (0, −g).  Newton for the object,
m a = F_grasp + m g_vec + F_applied and I α̈ = M_grasp + M_applied, so the
load the grasp must balance (W C = −F_ext, Eq. 3.18) is

    F_ext = m (g_vec − a) + F_applied,      M_ext = M_applied − I α̈,

with I = ½ m r² (a solid cylinder) unless given.  The inertial part −m a
points *against* the acceleration: accelerating to +x_w tilts the load
toward −x_w.  F_ext is turned into the palm frame by −hand_deg and into the
object frame by −ψ (moments are unchanged by rotations about z):

    F_o = R(−(hand_deg + ψ)) F_ext,    F_o = F (−sin α, cos α)   (docs/model.md §1)

so α = atan2(−F_ox, F_oy), F* = |F_ext| / (m g), M* = M_ext / (r m g).  At
rest with hand_deg = ψ = 0: F_o = (0, −m g), α = 180°, F* = 1, M* = 0, the
nominal load.

Inertial scale.  Split the load into its static part (gravity and applied)
and its inertial part (−m a, −I α̈); scaling the inertial part by s ≥ 0
gives q(s) = q_static + s q_inertial in the object frame, and every
constraint row is affine in q at the fixed grasp
(:func:`~grasp2f.constraints.margin_model`), so each row's margin is a
positive multiple of u + s v per sample.  The largest s for which every row
holds at every sample is exact: min over v < 0 of −u/v.  Running the same
path k times faster (t → t/k) multiplies every acceleration by k², so the
speed factor is √s.

Everything is vectorised over samples and processed in blocks
(:func:`motion_blocks`), so memory stays bounded for any trajectory length.
"""

from __future__ import annotations

__all__ = ["Body", "MotionLoads", "MotionBlock", "MotionResult", "body_of", "motion_loads", "motion_blocks",
           "motion", "Failure", "FailingRun", "WorstMargin", "Extreme", "LoadRange", "SampleRow"]

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, TypeAlias

import numpy as np

from .checks import (
    as_real_array,
    check_bool,
    check_callable,
    check_count,
    check_instance,
    check_real,
    check_rtol,
    check_squeeze,
    check_theta,
)
from .constraints import MarginModel, constraints_of, margin_model
from .errors import ConfigError, ConfigProblem, ModelError
from .evaluate import evaluate
from .problem import GraspProblem, as_problem
from .squeeze import squeeze_range
from .trajectory import DEFAULT_BLOCK, Trajectory

if TYPE_CHECKING:
    from .config import Spec

Failure: TypeAlias = tuple[float, tuple[str, ...]]
"""(t in s, constraint names): a sample and the constraints that fail there."""
FailingRun: TypeAlias = tuple[float, float, tuple[str, ...]]
"""(first t, last t, constraint names): a maximal run of failing samples and what fails in it."""
WorstMargin: TypeAlias = tuple[str, float, float]
"""(constraint name, smallest margin, t of it) along a move."""
Extreme: TypeAlias = tuple[float, float]
"""(value, t of it): the smallest or largest value of a load quantity along a move."""
LoadRange: TypeAlias = tuple[Extreme, Extreme]
"""((min, t), (max, t)) of a load quantity along a move."""
SampleRow: TypeAlias = tuple[int, int]
"""(sample index in a block, index into :func:`~grasp2f.constraints_of`)."""


@dataclass(frozen=True)
class Body:
    """The grasped object as a rigid body.

    Attributes
    ----------
    mass : float
        m > 0, kg.
    gravity : float
        g > 0, m/s²; gravity is (0, −g) in the world frame.
    radius : float
        r > 0, m (the cylinder's radius; M* = M / (r m g)).
    inertia : float or None
        I > 0 about the cylinder axis, kg·m²; None: ½ m r² (a solid cylinder).

    Raises
    ------
    ModelError
        A field that is not a finite real number > 0 (bools and strings are
        refused; inertia may be None).  The numbers are stored as floats.
    """

    mass: float
    gravity: float
    radius: float
    inertia: float | None = None

    def __post_init__(self) -> None:
        for name in ("mass", "gravity", "radius"):
            object.__setattr__(self, name, check_real(getattr(self, name), f"Body.{name}", lo=0.0, lo_open=True))
        if self.inertia is not None:
            try:
                inertia = check_real(self.inertia, "Body.inertia", lo=0.0, lo_open=True)
            except ModelError:
                raise ModelError(f"Body.inertia must be a finite number > 0 or None (got {self.inertia!r})") from None
            object.__setattr__(self, "inertia", inertia)

    @property
    def weight(self) -> float:
        """F_nom = m g in N, the nominal load every force is divided by."""
        return self.mass * self.gravity

    @property
    def moment_of_inertia(self) -> float:
        """I in kg·m²: the given one, or ½ m r²."""
        return self.inertia if self.inertia is not None else 0.5 * self.mass * self.radius ** 2


def body_of(spec: Spec) -> Body:
    """The :class:`Body` of a Spec from :func:`grasp2f.load_config`.

    Raises
    ------
    ConfigError
        The config is not SI or has no ``[load] mass`` (field ``load.mass``).
    ModelError
        ``spec`` is not a Spec (a GraspProblem has no mass: build a :class:`Body`).
    """
    if isinstance(spec, GraspProblem) or not all(hasattr(spec, a) for a in ("mass_kg", "gravity", "system",
                                                                             "problem", "inertia", "source")):
        raise ModelError(f"spec must be a Spec from grasp2f.load_config (got {type(spec).__name__}"
                         + ("; a GraspProblem has no mass: build a grasp2f.Body" if isinstance(spec, GraspProblem)
                            else "") + ")")
    mass, gravity = spec.mass_kg, spec.gravity
    if spec.system != "si" or mass is None or gravity is None:  # (an SI config with a mass has a gravity)
        what = "units.system is 'normalized'" if spec.system != "si" else "[load] gives force, not mass"
        raise ConfigError(spec.source, [ConfigProblem(
            "load.mass", f"required by a trajectory (`motion`, `require --trajectory`, `report --trajectory`; {what}): "
            "the inertial load m·a needs the mass; use "
            "[units] system = \"si\" and [load] mass in kg (F_nom = m g)")])
    return Body(float(mass), float(gravity), float(spec.problem.radius), spec.inertia)


@dataclass(frozen=True)
class MotionLoads:
    """Per-sample loads of a trajectory in the object frame, normalised by m g.

    Attributes
    ----------
    alpha_deg : ndarray, shape (n,)
        α in [0°, 360°), counter-clockwise from +y_o to F_ext (docs/model.md §1); 0
        where F* = 0 (no direction).
    force : ndarray, shape (n,)
        F* = |F_ext| / (m g).
    moment : ndarray, shape (n,)
        M* = M_ext / (r m g), counter-clockwise positive.
    static, inertial : ndarray, shape (n, 3)
        (L_x, L_y, M*) of the static part (gravity + applied) and of the
        inertial part (−m a, −I α̈), object frame: the load at inertial
        scale s is ``static + s * inertial``.
    """

    alpha_deg: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    static: np.ndarray
    inertial: np.ndarray


def motion_loads(problem: GraspProblem | Spec, body: Body, trajectory: Trajectory, *,
                 scale: float = 1.0) -> MotionLoads:
    """Loads (α, F*, M*) the grasp must balance at each sample.

    Parameters
    ----------
    problem : GraspProblem or Spec
        Only ψ (``problem.hand.tilt_deg``, 0 without a hand) is used.
    body : Body
    trajectory : Trajectory
        Its columns finite, of one length, ``t`` strictly increasing.
    scale : float
        s ≥ 0, finite, multiplying the inertial terms m a and I α̈ (1: the
        trajectory as given).

    Returns
    -------
    MotionLoads
        Arrays of shape (n,) / (n, 3).

    Raises
    ------
    ModelError
        A bad argument, named in the message.
    """
    prob = as_problem(problem)
    body = check_instance(body, "body", Body)
    _check_block(check_instance(trajectory, "trajectory", Trajectory), "trajectory", None)
    scale = check_real(scale, "scale", lo=0.0)
    return _motion_loads(prob, body, trajectory, scale)


def _motion_loads(prob: GraspProblem, body: Body, trajectory: Trajectory, scale: float = 1.0) -> MotionLoads:
    """:func:`motion_loads` of checked arguments."""
    psi = prob.hand.tilt_deg if prob.hand is not None else 0.0
    w, g = body.weight, body.gravity
    rw = body.radius * w
    phi = np.deg2rad(trajectory.hand_deg + psi)  # world → object: rotate by −phi
    c, s = np.cos(phi), np.sin(phi)

    def to_object(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return c * x + s * y, c * y - s * x

    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported by the caller, at its line
        sx, sy = to_object(trajectory.fx / w, trajectory.fy / w - 1.0)  # m g_vec / (m g) = (0, −1)
        ix, iy = to_object(-trajectory.ax / g, -trajectory.ay / g)  # −m a / (m g)
        sm = trajectory.mz / rw
        im = -body.moment_of_inertia * trajectory.alpha_dd / rw
        static, inertial = np.stack([sx, sy, sm], -1), np.stack([ix, iy, im], -1)
        a, f, m = _scaled_loads(static, inertial, scale)
    return MotionLoads(a, f, m, static, inertial)


def _scaled_loads(static: np.ndarray, inertial: np.ndarray, scale) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(α in [0°, 360°), F*, M*) of the load ``static + scale · inertial`` ((..., 3) arrays over (L_x, L_y, M*))."""
    with np.errstate(over="ignore", invalid="ignore"):
        lx, ly, m = (static[..., k] + scale * inertial[..., k] for k in range(3))
        f = np.hypot(lx, ly)
        a = np.degrees(np.arctan2(-lx, ly))
    a = np.where(a < 0.0, a + 360.0, a)
    a = np.where(a >= 360.0, a - 360.0, a)
    return a, f, m


@dataclass(frozen=True)
class MotionBlock:
    """Per-sample results for a block of consecutive samples.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time, s.
    alpha_deg, force, moment : ndarray, shape (n,)
        α, F*, M* (see :class:`MotionLoads`).
    names : tuple of str
        Constraint names of ``margins`` (as :func:`~grasp2f.evaluate`).
    margins : ndarray, shape (n, len(names))
        Per constraint the smallest margin at the fixed grasp (≥ 0 holds; nan
        undefined, e.g. a torque where the finger cannot reach).
    holds : ndarray of bool, shape (n,)
        Every constraint holds (including reach and clearance).
    squeeze_lo, squeeze_hi : ndarray, shape (n,)
        The exact feasible squeeze interval [λ'min, λ'max] at each sample
        (:func:`~grasp2f.squeeze_range`), normalised; nan where none holds,
        hi = inf when unbounded.
    accel_lo, accel_hi : ndarray, shape (n,)
        Inertial scales s ≥ 0 for which every constraint holds at the sample:
        [accel_lo, accel_hi] (hi may be inf); nan where no s holds.
    static_holds : ndarray of bool, shape (n,)
        Every constraint holds with the inertial terms removed (s = 0).
    accel_limit : (int, int) or None
        (sample index in the block, index into :func:`~grasp2f.constraints_of`)
        of the smallest ``accel_hi`` of the block and the row that sets it;
        None when no sample's scale is bounded.
    static_failure : (int, int) or None
        The block's first sample that fails with the inertial terms removed,
        and the first row (:func:`~grasp2f.constraints_of` order) failing there.
    """

    t: np.ndarray
    alpha_deg: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    names: tuple[str, ...]
    margins: np.ndarray
    holds: np.ndarray
    squeeze_lo: np.ndarray
    squeeze_hi: np.ndarray
    accel_lo: np.ndarray
    accel_hi: np.ndarray
    static_holds: np.ndarray
    accel_limit: SampleRow | None
    static_failure: SampleRow | None

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def violated(self) -> np.ndarray:
        """Per-sample, per-constraint failure (margin < 0 or undefined), shape (n, len(names))."""
        with np.errstate(invalid="ignore"):
            return ~(self.margins >= 0.0)


def _accel_bounds(mm: MarginModel, squeeze: float, loads: MotionLoads, zero_rtol: float, verdict=None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, SampleRow | None, SampleRow | None]:
    """Per-sample [s_lo, s_hi] from u + s v ≥ 0 over the load rows (positive multiples of margins).

    ``verdict(j, s)`` (evaluate's verdict of sample j at inertial scale s), when given, decides: the
    static verdicts are its at s = 0, and both ends are settled by it (:func:`~grasp2f.certify.settle`).

    Returns (s_lo, s_hi, static, limit, static_fail): arrays of shape (n,) (nan where no s holds) and
    the block's (sample, row) of the smallest s_hi and of the first static failure (or None).
    """
    coef = mm.coefficients  # (k, 5) over (1, λ', Lx, Ly, M*)
    cl = coef[:, 2:]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        u = np.einsum("kc,nc->kn", cl, loads.static)  # (k, n)
        u += (coef[:, 0] + coef[:, 1] * squeeze)[:, None]
        v = np.einsum("kc,nc->kn", cl, loads.inertial)
        tol = np.einsum("kc,nc->kn", np.abs(cl), np.abs(loads.inertial))
        tol *= zero_rtol
        r = u / v
        np.negative(r, out=r)
        neg = v < -tol
        pos = v > tol
        s_hi = np.where(neg, r, np.inf).min(axis=0, initial=np.inf)
        s_lo = np.where(pos, r, 0.0).max(axis=0, initial=0.0)
        bad_u = ~(u >= 0.0)
        zero = ~(neg | pos)
        never = np.any(zero & bad_u, axis=0)
        static = ~np.any(bad_u, axis=0)
    n = u.shape[1]
    geom_ok = bool(np.all(mm.reach >= 0.0)) if mm.reach.size else True
    if not geom_ok:
        static = np.zeros(n, bool)
        empty = np.ones(n, bool)
    else:
        empty = never | ~(s_lo <= s_hi)
    s_lo, s_hi = np.where(empty, np.nan, s_lo), np.where(empty, np.nan, s_hi)
    if verdict is not None and geom_ok and n:
        static = np.asarray(verdict(np.arange(n), np.zeros(n)), bool)
        _settle_scales(verdict, s_lo, s_hi)
    limit: SampleRow | None = None
    static_fail: SampleRow | None = None
    if n and geom_ok:
        cand = np.where(np.isnan(s_hi), np.inf, s_hi)
        j = int(np.argmin(cand))
        if np.isfinite(cand[j]):
            limit = (j, int(np.argmin(np.where(neg[:, j], r[:, j], np.inf))))
    if n and not static.all():
        j = int(np.argmin(static))
        with np.errstate(invalid="ignore"):
            row = (u.shape[0] + int(np.argmax(~(mm.reach >= 0.0)))) if not geom_ok else int(np.nanargmin(
                np.where(np.isnan(u[:, j]), -np.inf, u[:, j])))
        static_fail = (j, row)
    return s_lo, s_hi, static, limit, static_fail


def _settle_scales(verdict, a_lo: np.ndarray, a_hi: np.ndarray) -> None:
    """Each sample's inertial-scale interval [s_lo, s_hi], in place, with both ends checked by ``verdict(j, s)``.

    An end where :func:`~grasp2f.evaluate` fails at the load of that scale
    moves inward to the nearest scale that holds (:func:`~grasp2f.certify.settle`);
    a sample with no such scale gets nan for both.
    """
    from .certify import settle

    for x, other in ((a_lo, a_hi), (a_hi, a_lo)):
        j = np.nonzero(np.isfinite(x))[0]
        if len(j):
            def at(k, s, j=j):
                return verdict(j[k], s)

            x[j] = settle(x[j], other[j], at)
    with np.errstate(invalid="ignore"):
        bad = ~(a_lo <= a_hi)
    a_lo[bad] = np.nan
    a_hi[bad] = np.nan


def _check_finite(part: Trajectory, loads: MotionLoads, body: Body) -> None:
    """A sample whose load overflows is an input error at its line.

    Overflow: F*, M* or α not finite, or the load in SI units not finite (|F_ext| = F* m g in N,
    M_ext = M* r m g in N·m: fx − m ax can overflow where fx/(m g) − ax/g does not).
    """
    w = body.weight
    with np.errstate(invalid="ignore", over="ignore"):
        ok = (np.isfinite(loads.force) & np.isfinite(loads.moment) & np.isfinite(loads.alpha_deg)
              & np.isfinite(loads.force * w) & np.isfinite(loads.moment * (body.radius * w)))
    if ok.all():
        return
    j = int(np.argmin(ok))
    cols = [c for c in part.columns if c != "t"] or ["t"]
    col = max(cols, key=lambda c: abs(float(getattr(part, c)[j])))
    got = float(getattr(part, col)[j])
    raise ConfigError(f"{part.source}:{int(part.lines[j])}", [ConfigProblem(
        col, f"the load at this sample is not a finite number (overflow; got {col} = {got!r})")])


def _blocks_of(trajectory: Trajectory | Iterable[Trajectory], block: int) -> Iterator[Trajectory]:
    if isinstance(trajectory, Trajectory):
        n = len(trajectory)
        if n <= block:
            yield trajectory
            return
        for k in range(0, n, block):
            sl = slice(k, k + block)
            yield Trajectory(trajectory.source, trajectory.columns,
                             **{c: getattr(trajectory, c)[sl] for c in ("t", "ax", "ay", "hand_deg", "alpha_dd", "fx",
                                                                        "fy", "mz", "lines")})
    else:
        yield from trajectory


_COLUMNS = ("t", "ax", "ay", "hand_deg", "alpha_dd", "fx", "fy", "mz")


def _check_block(part: Trajectory, name: str, t_last: float | None) -> float | None:
    """Raise :class:`ModelError` unless ``part`` is a well-formed block starting after ``t_last``; its last t.

    A :class:`Trajectory` built by :meth:`~Trajectory.from_arrays` or read from a file is checked there (with
    :class:`ConfigError` at the line); one built by hand, or a sequence of blocks, is checked here: every
    column a finite 1-D array of one length, ``t`` strictly increasing, within the block and across blocks.
    """
    n = None
    for c in _COLUMNS:
        a = as_real_array(getattr(part, c, None), f"{name}.{c}")
        if a.ndim != 1 or (n is not None and a.shape[0] != n):
            raise ModelError(f"{name}.{c} must be a 1-D array of the length of {name}.t "
                             f"(got shape {a.shape}{'' if n is None else f', t has {n} samples'})")
        n = a.shape[0]
    lines = getattr(part, "lines", None)
    if getattr(lines, "shape", None) != (n,):
        raise ModelError(f"{name}.lines must be an array of {n} line numbers (got {lines!r})")
    if not n:
        return t_last
    t = part.t
    step = np.flatnonzero(t[1:] <= t[:-1])  # compared, not subtracted: a span beyond the largest float is no overflow
    if step.size:
        k = int(step[0]) + 1
        raise ModelError(f"{name}.t must increase (got {float(t[k])!r} after {float(t[k - 1])!r} at sample {k})")
    if t_last is not None and not t[0] > t_last:
        raise ModelError(f"{name}: t must increase across blocks (a block starts at t = {float(t[0])!r} after "
                         f"t = {t_last!r}, the end of the block before)")
    return float(t[-1])


def _checked_blocks(blocks: Iterable, name: str = "trajectory") -> Iterator[Trajectory]:
    """The blocks of an iterable, each checked by :func:`_check_block` when reached (t increasing across blocks)."""
    t_last: float | None = None
    for k, part in enumerate(blocks):
        if not isinstance(part, Trajectory):
            raise ModelError(f"{name} must be a grasp2f.Trajectory or an iterable of them (got "
                             f"{type(part).__name__} as block {k})")
        t_last = _check_block(part, f"{name} block {k}", t_last)
        yield part


def _checked_source(trajectory, block: int, name: str = "trajectory") -> Iterator[Trajectory]:
    """The blocks of ``trajectory``: a whole :class:`Trajectory` is checked now and cut into blocks of ``block``
    samples; the blocks of an iterable are checked one by one as they are reached."""
    if isinstance(trajectory, Trajectory):
        _check_block(trajectory, name, None)
        return _blocks_of(trajectory, block)
    if isinstance(trajectory, (str, bytes)) or not isinstance(trajectory, Iterable):
        raise ModelError(f"{name} must be a grasp2f.Trajectory or an iterable of them (got "
                         f"{type(trajectory).__name__}: {trajectory!r:.80})")
    return _checked_blocks(trajectory, name)


def motion_blocks(problem: GraspProblem | Spec, body: Body, trajectory: Trajectory | Iterable[Trajectory],
                  angle_deg: float, squeeze: float, *, block: int = DEFAULT_BLOCK, zero_rtol: float = 1e-12
                  ) -> Iterator[MotionBlock]:
    """Per-sample results along a trajectory, one :class:`MotionBlock` per block.

    Parameters
    ----------
    problem : GraspProblem or Spec
    body : Body
    trajectory : Trajectory or iterable of Trajectory
        A whole trajectory (cut into blocks of ``block`` samples) or blocks,
        e.g. from :func:`~grasp2f.trajectory.iter_trajectory`; ``t``
        strictly increasing, within each block and across blocks, every
        column finite.
    angle_deg : float
        θ in [1e-9°, 180° − 1e-9°], the fixed grasp angle.
    squeeze : float
        λ' ≥ 0, finite (normalised by m g).
    block : int
        Samples per block, an integer ≥ 1 (memory is O(block)).
    zero_rtol : float
        A row's inertial coefficient v counts as 0 (the row does not limit s)
        when |v| ≤ zero_rtol · Σ|terms of v|, i.e. when it is cancellation
        noise; in [0, 1).

    Returns
    -------
    iterator of MotionBlock
        The arguments are checked now; a block is checked when it is reached.

    Raises
    ------
    ModelError
        A bad argument (named in the message); a bad block when it is reached.
    """
    prob = as_problem(problem)
    body = check_instance(body, "body", Body)
    angle_deg, squeeze = check_theta(angle_deg), check_squeeze(squeeze)
    block = check_count(block, "block")
    zero_rtol = check_rtol(zero_rtol, "zero_rtol")
    return _motion_blocks(prob, body, _checked_source(trajectory, block), angle_deg, squeeze, zero_rtol)


def _motion_blocks(prob: GraspProblem, body: Body, blocks: Iterable[Trajectory], angle_deg: float, squeeze: float,
                   zero_rtol: float) -> Iterator[MotionBlock]:
    """:func:`motion_blocks` of checked arguments and checked blocks (a generator)."""
    mm = margin_model(prob, math.radians(angle_deg))
    per_sample, fixed_names, fixed_margins = _split_fixed_geometry(prob, angle_deg, squeeze)
    fixed_ok = bool(np.all(fixed_margins >= 0.0))
    for part in blocks:
        loads = _motion_loads(prob, body, part)
        _check_finite(part, loads, body)
        ev = evaluate(per_sample, angle_deg, squeeze, loads.alpha_deg, loads.force, loads.moment)
        lo, hi = squeeze_range(per_sample, angle_deg, loads.alpha_deg, loads.force, loads.moment,
                               zero_rtol=zero_rtol)
        names, margins, holds = ev.names, ev.margins, np.asarray(ev.holds, bool)
        if fixed_names:
            n = margins.shape[0]
            names = names + fixed_names
            margins = np.concatenate([margins, np.broadcast_to(fixed_margins, (n, len(fixed_names)))], axis=-1)
            holds = holds & fixed_ok
            if not fixed_ok:
                lo, hi = np.full(n, np.nan), np.full(n, np.nan)
        def verdict(j, s, loads=loads):
            a, f, m = _scaled_loads(loads.static[j], loads.inertial[j], s)
            return evaluate(per_sample, angle_deg, squeeze, a, f, m).holds

        a_lo, a_hi, static, limit, static_fail = _accel_bounds(mm, squeeze, loads, zero_rtol,
                                                               verdict if fixed_ok else None)
        yield MotionBlock(part.t, loads.alpha_deg, loads.force, loads.moment, names, margins, holds,
                          np.asarray(lo, float), np.asarray(hi, float), a_lo, a_hi, static, limit, static_fail)


def _split_fixed_geometry(problem: GraspProblem, angle_deg: float, squeeze: float
                          ) -> tuple[GraspProblem, tuple[str, ...], np.ndarray]:
    """(problem for the per-sample calls, names and margins of the clearance constraints at θ).

    Clearance depends on θ and the hand only (:data:`~grasp2f.constraints.GEOMETRIC`), and θ is fixed
    along a move: it is evaluated once, with :func:`~grasp2f.evaluate` itself, instead of at every
    sample (it is most of the cost of a sample).  The per-sample calls use the same problem with
    ``clearance=False``; evaluate lists the clearance constraints last, which is checked here — if
    the two calls do not line up, every sample is evaluated with the full problem instead.
    """
    import dataclasses

    hand = problem.hand
    if hand is None or not hand.clearance:
        return problem, (), np.zeros(0)
    lean = dataclasses.replace(problem, hand=dataclasses.replace(hand, clearance=False))
    full = evaluate(problem, angle_deg, squeeze)
    part = evaluate(lean, angle_deg, squeeze)
    k = len(part.names)
    extra = tuple(full.names[k:])
    if tuple(full.names[:k]) != tuple(part.names) or not all(nm.startswith("clearance") for nm in extra):
        return problem, (), np.zeros(0)
    return lean, extra, np.asarray(full.margins[k:], float)


@dataclass(frozen=True)
class MotionResult:
    """Verdict on a whole trajectory at one grasp.

    Attributes
    ----------
    angle_deg, squeeze : float
        The fixed grasp θ (degrees) and λ' (normalised by m g).
    body : Body
    samples : int
    t_range : (float, float)
        First and last time, s.
    holds : bool
        Every constraint holds at every sample.
    failures : int
        Samples at which some constraint fails.
    first_failure : (float, tuple of str) or None
        Time and violated constraints of the first failing sample.
    failing : tuple of (float, float, tuple of str)
        Maximal runs of consecutive failing samples: first t, last t, every
        constraint violated somewhere in the run.
    worst : tuple of (str, float, float)
        Per constraint: name, smallest margin along the move (nan where it is
        undefined at some sample) and the time of it.
    squeeze_window : (float, float) or None
        The constant squeezes [lo, hi] (normalised; hi may be inf) that hold at
        every sample: the intersection of the per-sample intervals; None when
        empty.
    window_t : (float or None, float or None)
        Times of the samples setting the window's lower and upper ends (None:
        λ' ≥ 0 resp. unbounded).  When the window is empty: the samples whose
        intervals conflict (or the first sample with no squeeze at all, twice).
    static_holds : bool
        The grasp holds at every sample with the inertial terms removed.
    accel_scale : float or None
        Largest s ≥ 0 such that the grasp holds at every sample for every
        inertial scale in [0, s]; None when nothing limits it; 0 when the
        static part alone fails.
    accel_range : (float, float) or None
        Every s ≥ 0 for which the grasp holds at every sample (one interval;
        hi may be inf); None when no s does.
    accel_limit : (float, str) or None
        Time and constraint at which the grasp would fail first as s grows
        past ``accel_scale`` (None when unlimited or statically failing).
    static_failure : (float, tuple of str) or None
        When the static part fails: the first such sample and the first
        constraint (in :func:`~grasp2f.constraints_of` order) failing there.
    load_range : dict of str to ((float, float), (float, float))
        ``"force"``, ``"moment"``, ``"deviation_deg"`` (α − 180° in
        [−180°, 180°), 0 where F* = 0): each ((min, t), (max, t)).
    blocks : tuple of MotionBlock or None
        The per-sample results (``keep_samples=True``).
    source : str
        The trajectory's source (file name).
    columns : tuple of str
        The columns the trajectory file gave.
    """

    angle_deg: float
    squeeze: float
    body: Body
    samples: int
    t_range: tuple[float, float]
    holds: bool
    failures: int
    first_failure: Failure | None
    failing: tuple[FailingRun, ...]
    worst: tuple[WorstMargin, ...]
    squeeze_window: tuple[float, float] | None
    window_t: tuple[float | None, float | None]
    static_holds: bool
    accel_scale: float | None
    accel_range: tuple[float, float] | None
    accel_limit: tuple[float, str] | None
    static_failure: Failure | None
    load_range: dict[str, LoadRange]
    blocks: tuple[MotionBlock, ...] | None = None
    source: str = ""
    columns: tuple[str, ...] = ()

    @property
    def speed_factor(self) -> float | None:
        """√accel_scale: how many times faster the same path could be run (None: unlimited)."""
        return None if self.accel_scale is None else math.sqrt(self.accel_scale)

    def sample_arrays(self) -> MotionBlock:
        """All kept samples as one :class:`MotionBlock` (needs ``keep_samples=True``)."""
        if self.blocks is None:
            raise ModelError("the per-sample results were not kept: call motion(..., keep_samples=True)")
        b = self.blocks
        if len(b) == 1:
            return b[0]
        cat = {f: np.concatenate([getattr(x, f) for x in b]) for f in
               ("t", "alpha_deg", "force", "moment", "margins", "holds", "squeeze_lo", "squeeze_hi", "accel_lo",
                "accel_hi", "static_holds")}
        offsets = np.cumsum([0] + [len(x) for x in b])
        lims = [(x.accel_hi[x.accel_limit[0]], o + x.accel_limit[0], x.accel_limit[1])
                for x, o in zip(b, offsets) if x.accel_limit is not None]
        limit = min(lims)[1:] if lims else None
        fails = [(o + x.static_failure[0], x.static_failure[1]) for x, o in zip(b, offsets)
                 if x.static_failure is not None]
        return MotionBlock(names=b[0].names, accel_limit=limit, static_failure=fails[0] if fails else None, **cat)


class _Summary:
    """Reduces MotionBlocks to a MotionResult, block by block (O(1) memory but for failing runs).

    :meth:`add` folds a block in one named step per part of the result (failures, worst margins,
    squeeze window, inertial scale, load ranges); :meth:`result` packages them.
    """

    def __init__(self, problem: GraspProblem) -> None:
        self.rows: list[str] = [c.name for c in constraints_of(problem)]
        self.n = 0
        self.t0 = self.t1 = math.nan
        self.failures = 0
        self.first_failure: Failure | None = None
        self.runs: list[FailingRun] = []
        self.open_run: FailingRun | None = None
        self.names: tuple[str, ...] = ()
        self.worst: list[Extreme] = []  # (smallest margin, t) per constraint; −inf: undefined somewhere
        self.lo: tuple[float, float | None] = (0.0, None)  # (largest λ'min, t); None: no sample bounds it
        self.hi: tuple[float, float | None] = (math.inf, None)  # (smallest λ'max, t)
        self.no_squeeze: float | None = None  # t of the first sample at which no squeeze holds
        self.s_lo = 0.0
        self.s_hi: tuple[float, float, int] = (math.inf, math.nan, -1)  # (smallest s_hi, t, row)
        self.accel_empty = False
        self.static_failure: Failure | None = None
        self.ranges: dict[str, LoadRange] = {}

    def add(self, b: MotionBlock) -> None:
        if len(b) == 0:
            return
        if self.n == 0:
            self.t0 = float(b.t[0])
            self.names = b.names
        self.t1 = float(b.t[-1])
        self.n += len(b)
        self._add_failures(b)
        self._add_worst(b)
        self._add_squeeze(b)
        self._add_accel(b)
        self._add_loads(b)

    def _add_failures(self, b: MotionBlock) -> None:
        """Count failing samples, keep the first one and the maximal failing runs."""
        viol = b.violated
        fail = ~b.holds
        nf = int(fail.sum())
        self.failures += nf
        if nf and self.first_failure is None:
            j = int(np.argmax(fail))
            self.first_failure = (float(b.t[j]), tuple(nm for nm, v in zip(b.names, viol[j]) if v))
        self._runs(b.t, fail, viol)

    def _add_worst(self, b: MotionBlock) -> None:
        """Worst margin per constraint and its time (undefined counts as the worst, −inf)."""
        m = np.where(np.isnan(b.margins), -np.inf, b.margins)
        j = np.argmin(m, axis=0)
        block_worst = [(float(m[j[k], k]), float(b.t[j[k]])) for k in range(m.shape[1])]
        if not self.worst:
            self.worst = block_worst
        else:
            self.worst = [new if new[0] < old[0] else old for old, new in zip(self.worst, block_worst)]

    def _add_squeeze(self, b: MotionBlock) -> None:
        """The constant-squeeze window: the largest λ'min and the smallest λ'max so far, with their times."""
        none = np.isnan(b.squeeze_lo)
        if none.any() and self.no_squeeze is None:
            self.no_squeeze = float(b.t[int(np.argmax(none))])
        if none.all():
            return
        lo = np.where(none, -np.inf, b.squeeze_lo)
        hi = np.where(none, np.inf, b.squeeze_hi)
        j, k = int(np.argmax(lo)), int(np.argmin(hi))
        if lo[j] > self.lo[0] or (self.lo[1] is None and lo[j] > 0.0):
            self.lo = (float(lo[j]), float(b.t[j]))
        if hi[k] < self.hi[0]:
            self.hi = (float(hi[k]), float(b.t[k]))

    def _add_accel(self, b: MotionBlock) -> None:
        """The inertial scales [s_lo, s_hi] that hold at every sample so far, and the first static failure."""
        emp = np.isnan(b.accel_lo)
        if emp.any():
            self.accel_empty = True
        if not emp.all():
            self.s_lo = max(self.s_lo, float(np.max(np.where(emp, 0.0, b.accel_lo))))
        if b.accel_limit is not None:
            k, row = b.accel_limit
            if b.accel_hi[k] < self.s_hi[0]:
                self.s_hi = (float(b.accel_hi[k]), float(b.t[k]), int(row))
        if self.static_failure is None and b.static_failure is not None:
            j, row = b.static_failure
            self.static_failure = (float(b.t[j]), (self.rows[row],))

    def _add_loads(self, b: MotionBlock) -> None:
        """Load ranges; α ∈ [0°, 360°) is measured from the nominal direction: α − 180° ∈ [−180°, 180°)."""
        self._extreme("force", b.force, b.t)
        self._extreme("moment", b.moment, b.t)
        self._extreme("deviation_deg", np.where(b.force > 0, b.alpha_deg - 180.0, 0.0), b.t)

    def _extreme(self, key: str, values: np.ndarray, t: np.ndarray) -> None:
        j, k = int(np.argmin(values)), int(np.argmax(values))
        cur = self.ranges.get(key)
        lo, hi = (float(values[j]), float(t[j])), (float(values[k]), float(t[k]))
        if cur is not None:
            lo = cur[0] if cur[0][0] <= lo[0] else lo
            hi = cur[1] if cur[1][0] >= hi[0] else hi
        self.ranges[key] = (lo, hi)

    def _runs(self, t: np.ndarray, fail: np.ndarray, viol: np.ndarray) -> None:
        if not fail.any():
            if self.open_run is not None:
                self.runs.append(self.open_run)
                self.open_run = None
            return
        f = fail.astype(np.int8)
        edges = np.diff(np.concatenate([[0], f, [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
        names = np.asarray(self.names, object)
        for s, e in zip(starts, ends):
            used = tuple(names[np.any(viol[s:e + 1], axis=0)])
            if s == 0 and self.open_run is not None:
                r0, _, used0 = self.open_run
                self.open_run = (r0, float(t[e]), tuple(dict.fromkeys(used0 + used)))
            else:
                if self.open_run is not None:
                    self.runs.append(self.open_run)
                self.open_run = (float(t[s]), float(t[e]), used)
            if e != len(t) - 1:
                self.runs.append(self.open_run)
                self.open_run = None

    def _window(self) -> tuple[tuple[float, float] | None, tuple[float | None, float | None]]:
        """The constant-squeeze window (the intersection of the per-sample intervals) and its ends' times."""
        lo, lo_t = self.lo
        hi, hi_t = self.hi
        if self.no_squeeze is not None:
            return None, (self.no_squeeze, self.no_squeeze)
        if not lo <= hi:  # every per-sample interval's ends hold by the verdict: so does their intersection
            return None, (lo_t, hi_t)
        return (lo, hi), (lo_t, hi_t)

    def _accel(self) -> tuple[float | None, tuple[float, float] | None, tuple[float, str] | None, Failure | None]:
        """``accel_scale, accel_range, accel_limit, static_failure`` of the :class:`MotionResult`."""
        s_hi, s_t, s_row = self.s_hi
        acc_range = None if self.accel_empty or self.s_lo > s_hi else (self.s_lo, s_hi)
        if self.static_failure is not None:
            return 0.0, acc_range, None, self.static_failure
        accel = None if math.isinf(s_hi) else s_hi
        limit = None if accel is None else (s_t, self.rows[s_row] if s_row >= 0 else "")
        return accel, acc_range, limit, None

    def result(self, angle_deg: float, squeeze: float, body: Body, blocks: list[MotionBlock] | None,
               source: str = "", columns: tuple[str, ...] = ()) -> MotionResult:
        if self.n == 0:
            raise ModelError("the trajectory has no samples")
        runs = self.runs + ([self.open_run] if self.open_run is not None else [])
        window, wt = self._window()
        accel, acc_range, limit, sfail = self._accel()
        worst = tuple((nm, (math.nan if math.isinf(v) else v), t) for nm, (v, t) in zip(self.names, self.worst))
        return MotionResult(
            angle_deg=float(angle_deg), squeeze=float(squeeze), body=body, samples=self.n, t_range=(self.t0, self.t1),
            holds=self.failures == 0, failures=self.failures, first_failure=self.first_failure, failing=tuple(runs),
            worst=worst, squeeze_window=window, window_t=wt, static_holds=self.static_failure is None,
            accel_scale=accel, accel_range=acc_range, accel_limit=limit, static_failure=sfail,
            load_range=dict(self.ranges), blocks=None if blocks is None else tuple(blocks), source=source,
            columns=tuple(columns))


def _body_for(problem: GraspProblem | Spec, body: Body | None) -> Body:
    """``body``, or the :class:`Body` of a Spec (a GraspProblem has no mass: ModelError)."""
    if body is not None:
        return check_instance(body, "body", Body)
    if isinstance(problem, GraspProblem):
        raise ModelError("body is required with a GraspProblem (the mass, gravity and radius of the object)")
    return body_of(problem)


def _grasp_for(problem: GraspProblem | Spec, angle_deg: float | None, squeeze: float | None) -> tuple[float, float]:
    """(θ, λ'): the given ones, else the Spec's ``[grasp]`` (ModelError / ConfigError when there is none)."""
    if angle_deg is not None and squeeze is not None:
        return check_theta(angle_deg), check_squeeze(squeeze)
    if isinstance(problem, GraspProblem):
        raise ModelError("angle_deg and squeeze are required with a GraspProblem")
    given = replace(problem, grasp_angle_deg=problem.grasp_angle_deg if angle_deg is None else angle_deg,
                    grasp_squeeze=problem.grasp_squeeze if squeeze is None else squeeze)
    theta, lam = given.need_grasp("motion")  # ConfigError naming each missing field and its option
    return check_theta(theta), check_squeeze(lam)


def motion(problem: GraspProblem | Spec, trajectory: Trajectory | Iterable[Trajectory],
           angle_deg: float | None = None, squeeze: float | None = None, *, body: Body | None = None,
           block: int = DEFAULT_BLOCK, keep_samples: bool = True,
           on_block: Callable[[MotionBlock], object] | None = None, zero_rtol: float = 1e-12
           ) -> MotionResult:
    """Will the grasp hold along this trajectory, and how much faster could it go?

    Parameters
    ----------
    problem : GraspProblem or Spec
        A Spec from :func:`grasp2f.load_config` (SI with ``[load] mass``)
        also supplies ``body``, ``angle_deg`` and ``squeeze`` when not given.
    trajectory : Trajectory or iterable of Trajectory
        See :func:`motion_blocks` (``t`` strictly increasing across blocks too).
    angle_deg : float, optional
        θ in degrees, in [1e-9°, 180° − 1e-9°] (default: the Spec's ``[grasp] angle_deg``).
    squeeze : float, optional
        λ' ≥ 0 normalised by m g (default: the Spec's ``[grasp] squeeze``).
    body : Body, optional
        Default :func:`body_of` the Spec.
    block : int
        Samples per block, an integer ≥ 1.
    keep_samples : bool
        Keep the per-sample results in ``MotionResult.blocks`` (False: memory
        stays O(block) for any length).
    on_block : callable, optional
        Called with each :class:`MotionBlock` as it is computed (streaming).
    zero_rtol : float
        See :func:`motion_blocks`; in [0, 1).

    Returns
    -------
    MotionResult

    Raises
    ------
    ConfigError
        The Spec cannot give the body (not SI, no mass) or has no grasp.
    ModelError
        A bad argument, named in the message: a grasp angle or squeeze out of
        range, a trajectory whose ``t`` does not increase (within or across
        blocks), a keyword out of its range.

    Examples
    --------
    The can of ``configs/can_si.toml`` (θ = 120°, λ = 3 N) held still: the
    load is the nominal one at every sample, and with no inertial load there
    is nothing to scale, so no speed limit:

    >>> from grasp2f import Trajectory, load_config, motion
    >>> spec = load_config("configs/can_si.toml")
    >>> still = motion(spec, Trajectory.from_arrays([0.0, 1.0]))
    >>> still.samples, still.holds, still.speed_factor
    (2, True, None)
    >>> s = still.sample_arrays()
    >>> s.alpha_deg.tolist(), s.force.tolist(), s.moment.tolist()
    ([180.0, 180.0], [1.0, 1.0], [0.0, 0.0])

    Accelerating at a = g towards +x: F_ext = m (g_vec − a) = −m g (1, 1),
    so the load tilts 45° back (α = 135°) and grows to F* = √2:

    >>> s = motion(spec, Trajectory.from_arrays([0.0, 1.0], ax=spec.gravity)).sample_arrays()
    >>> s.alpha_deg.round(9).tolist(), (s.force ** 2).round(12).tolist()
    ([135.0, 135.0], [2.0, 2.0])
    """
    prob = as_problem(problem)
    block = check_count(block, "block")
    blocks = _checked_source(trajectory, block)
    keep_samples, on_block = check_bool(keep_samples, "keep_samples"), check_callable(on_block, "on_block")
    zero_rtol = check_rtol(zero_rtol, "zero_rtol")
    body = _body_for(problem, body)
    angle, sq = _grasp_for(problem, angle_deg, squeeze)
    summary = _Summary(prob)
    kept: list[MotionBlock] | None = [] if keep_samples else None
    first: list[Trajectory] = []  # the first block: the trajectory's source and columns

    def parts() -> Iterator[Trajectory]:
        for part in blocks:
            if not first:
                first.append(part)
            yield part

    for b in _motion_blocks(prob, body, parts(), angle, sq, zero_rtol):
        summary.add(b)
        if kept is not None:
            kept.append(b)
        if on_block is not None:
            on_block(b)
    source, columns = (first[0].source, first[0].columns) if first else ("", ())
    return summary.result(angle, sq, body, kept, source, columns)
