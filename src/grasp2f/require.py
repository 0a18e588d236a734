"""What does this grasp need?  The least friction, crush and torque ratings, exact.

The inverse of ``evaluate``: for a grasp angle θ and a set of loads (the
nominal one, every sample of a trajectory, every load of a box), the least
value of one limit for which some squeeze λ' holds the grasp under every
load, the other limits at their configured values.

At a fixed θ the quantities the limits bound are affine in λ' for each load ℓ,
as the model writes them (:func:`~grasp2f.model.rows.row_values`): the
contact forces C' = C'_p(ℓ) + λ' C'_h (Eq. 3.39) and the joint torques
τ' = τ'_p(ℓ) + λ' τ'_h (Eq. 3.132).  So, at one λ', a limit is needed of

* friction μ at contact i: |C'it| / C'in (C'in ≥ 0: the unisense rows);
* crush C'n,max at contact i: C'in (Eq. 4.15);
* torque τ'max at joint j: |τ'_j| (Eq. 4.26);

maximised over the loads (and over both contacts or all joints for a common
rating).  Each is the upper envelope R(λ') of finitely many linear-fractional
functions g_k(λ') = (a_k + b_k λ') / (c_k + d_k λ') (c_k + d_k λ' ≥ 0; affine
ones have d_k = 0, c_k = 1), every one monotone in λ'.  R is quasi-convex, and
its least value over the λ' interval the *other* rows allow (one interval: they
are affine in λ') is found exactly:

    R = max(R_inc, R_dec), the envelopes of the non-decreasing and the
    decreasing g_k.  If R_inc ≥ R_dec at the interval's left end, that end
    is optimal; if R_dec ≥ R_inc at its right end, that one.  Otherwise, with
    the bracket [u, v] (R_inc(u) < R_dec(u), R_inc(v) ≥ R_dec(v)), the g_i
    highest in R_inc at v and the g_d highest in R_dec at u cross inside it at
    a closed-form root x (a quadratic, one Newton polish).  If no g_k is above
    that pair at x, x is optimal (to the left R ≥ g_d ≥ g_d(x), to the right
    R ≥ g_i ≥ g_i(x)); else x replaces u or v and a new pair is taken.  No pair
    comes back, so this ends after a few break points.

No grid, no bisection on a verdict: every answer is a break point — an end of
the allowed λ' interval or a crossing of two requirement functions — to
1e-12 relative.  A free squeeze is any λ' ≥ 0 (up to ``squeeze_max``), one
value for every load; where the least value is only approached as λ' → ∞ it
is reported with ``squeeze=None`` (``attained`` False).

A box of loads (:func:`require_box`: α on an arc, possibly through 0°, F* ∈
[F_lo, F_hi], M* ∈ [M_lo, M_hi], as :func:`~grasp2f.withstand` takes it),
every load held at one λ'.  Each basis quantity is linear in the load
(L_x, L_y, M*) = (−F* sin α, F* cos α, M*) — Eq. 3.39 for the contact forces,
Eq. 3.132 for the torques — so X_j = F* g_j(α) + p_j M* + λ' h_j with
g_j(α) = A_j cos α + B_j sin α, and:

* every row of the model (unisense, friction at a configured μ, crush
  Eq. 4.15, torque Eq. 4.26), and every need that is one quantity (crush:
  C'in; torque: ±τ'_j), is least (largest) over the box at one load that does
  not depend on λ' (its λ' term is the same at every load): an arc end or the
  sinusoid's trough (crest), then an end of F*, then of M*
  (:func:`~grasp2f.withstand.box_argmin`, ``withstand``'s own closed form).
  On the finite set of those loads the λ' interval the other rows allow, and
  the crush and torque answers, are exact: each need's envelope is one of the
  functions of the set.
* the friction need ±C'it / C'in is linear-fractional in the load.  At a
  fixed α it is linear-fractional in (F*, M*) on a rectangle where C'in > 0
  (the unisense rows hold over the box), so largest at a corner.  At a corner
  N/D = (F* g_t + n_0) / (F* g_n + d_0) along α has a derivative with the sign
  of K + P sin α + Q cos α with K = F* (B_t A_n − A_t B_n), P = A_n n_0 −
  A_t d_0, Q = B_t d_0 − B_n n_0 (n_0, d_0 the M* and λ' terms of C'it and
  C'in): a sinusoid, zero at two α in closed form.  So at
  any λ' the largest need over the box, R(λ'), is the largest at 4 corners ×
  (2 arc ends + 2 critical α): exact at one λ'.  Its least value over the
  interval is found by exchange: the finite minimax above on a set S of box
  loads gives v_S at λ'_S, a lower bound (S is in the box); R(λ'_S) is an
  upper bound.  When R(λ'_S) − v_S ≤ ``rtol`` · R(λ'_S), R(λ'_S) at λ'_S is
  the answer; else the candidates at λ'_S join S and the minimax is solved
  again.  The worst load at a critical α moves smoothly with λ', and the
  piece it adds touches R at λ'_S to second order, so the gap closes
  quadratically: a few rounds (at most ``max_rounds``, else a ModelError).

A box of zero width is the one nominal load: the same set of one load, the
same break points, the same answer as :func:`require` (bit for bit on every
example config; it could differ only by the ulps an end of the λ' interval
moves inward where ``withstand``'s closed form, with its rounding allowance
:data:`~grasp2f.problem.VERDICT_RTOL`, refuses a squeeze ``evaluate``
accepts).

Then the one verdict (:mod:`grasp2f.certify`): at the reported value and
squeeze, :func:`~grasp2f.evaluate` holds for every load (for a box:
:func:`~grasp2f.withstand` holds) — where a rounding makes it fail the value
moves up by ulps until it holds (:func:`~grasp2f.certify.settle`).
"""

from __future__ import annotations

__all__ = ["LeastLimit", "Requirement", "RequireResult", "require", "require_box", "with_limit"]

import math
import sys
from dataclasses import dataclass, replace

import numpy as np

from .certify import settle
from .checks import (
    check_broadcast,
    check_count,
    check_grasp_angle,
    check_load_arrays,
    check_rtol,
    check_squeeze,
    check_squeeze_max,
)
from .constraints import margin_model
from .errors import ModelError
from .evaluate import _RAD, evaluate
from .model.grasp import sincos_deg
from .model.hand import JOINTS
from .model.ops import NUMPY_OPS
from .model.rows import GEOMETRIC, row_values
from .problem import GraspProblem, as_problem
from .withstand import Box, box_argmin, check_box, withstand

_BIG = sys.float_info.max  # "no limit" on the other contact or joints when the config sets none
_TINY = 5e-324  # the least positive rating a GraspProblem accepts, for a least value of 0
RTOL = 1e-12
"""Default ``rtol`` of :func:`require`: a function within it (relative) of the pair's crossing is not above it."""
MAX_PAIRS = 10_000
"""Default ``max_pairs`` of :func:`require` (the break-point search ends after a few pairs in practice)."""
MAX_ROUNDS = 100
"""Default ``max_rounds`` of :func:`require_box` (the exchange of worst loads ends after a few rounds)."""


@dataclass(frozen=True)
class LeastLimit:
    """The least value of one limit at one grasp angle, and where it is attained.

    Attributes
    ----------
    least : float or None
        The least value, normalised as the problem holds it (μ plain; C'n,max
        = C/F_nom; τ'max = τ/(a F_nom)); None when no value helps (see ``why``).
        With it (and ``squeeze``) the grasp holds by :func:`~grasp2f.evaluate`
        under every load.  A crush or torque rating of 0 (nothing to bear at
        that squeeze) is checked at the least positive float, the least
        rating a :class:`~grasp2f.GraspProblem` takes.
    squeeze : float or None
        λ' that achieves it (the one given when the squeeze is fixed); None
        with ``least`` None, or when ``least`` is only approached as λ' → ∞.
    load : int or None
        Index of the load (sample) where the need is attained.
    binding : str or None
        The constraint at its limit there, e.g. ``"friction contact 2"``.
    why : str or None
        Why there is no value (``least`` None), or that it is not attained.
    """

    least: float | None
    squeeze: float | None
    load: int | None
    binding: str | None
    why: str | None = None

    @property
    def attained(self) -> bool:
        """A finite squeeze achieves ``least``."""
        return self.least is not None and self.squeeze is not None


@dataclass(frozen=True)
class Requirement:
    """Every least limit at one grasp angle.

    Attributes
    ----------
    angle_deg : float
        θ, degrees.
    pose_ok : bool
        The hand can take the pose (reach and clearance hold); else every
        answer is None.
    pose_failing : tuple of str
        The geometric rows that fail.
    friction : LeastLimit
        μ common to both contacts.
    friction_contacts : (LeastLimit, LeastLimit)
        μ_i of contact i, the other contact at its configured μ.
    crush : LeastLimit
        C'n,max common to both contacts.
    crush_contacts : (LeastLimit, LeastLimit)
        Per contact, the other at its configured rating (none: unlimited).
    torque : LeastLimit or None
        τ'max common to all joints; None without a hand.
    torque_joints : tuple of LeastLimit
        Per joint (1, 2, 4, 5), the others at their configured ratings
        (none: unlimited); empty without a hand.
    """

    angle_deg: float
    pose_ok: bool
    pose_failing: tuple[str, ...]
    friction: LeastLimit
    friction_contacts: tuple[LeastLimit, LeastLimit]
    crush: LeastLimit
    crush_contacts: tuple[LeastLimit, LeastLimit]
    torque: LeastLimit | None
    torque_joints: tuple[LeastLimit, ...]


@dataclass(frozen=True)
class RequireResult:
    """What :func:`require` found.

    Attributes
    ----------
    load_angle_deg, force, moment : ndarray, shape (n,)
        The loads (α in degrees, F*, M*), in the order ``LeastLimit.load``
        indexes: those given to :func:`require`; for :func:`require_box`, the
        worst loads of the box where the answers are attained (α in [0°, 360°)).
    squeeze : float or None
        The fixed λ', or None: free (one value for every load, chosen per answer).
    squeeze_max : float
        The largest free λ' (inf: unbounded).
    results : tuple of Requirement
        One per grasp angle, in the order given.
    box : ((float, float), (float, float), (float, float)) or None
        :func:`require_box`'s box: the α arc (degrees, lo ≤ hi ≤ lo + 360°;
        hi > 360° passes through 0°), the F* range and the M* range; None
        for :func:`require`.
    """

    load_angle_deg: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    squeeze: float | None
    squeeze_max: float
    results: tuple[Requirement, ...]
    box: Box | None = None


def with_limit(problem: GraspProblem, kind: str, index: int | None, value: float) -> GraspProblem:
    """``problem`` with one limit set to ``value``: the problem a least limit is checked on.

    Parameters
    ----------
    problem : GraspProblem
    kind : {"friction", "crush", "torque"}
    index : int or None
        Contact (1, 2) or joint (of ``hand.joints``: 1, 2, 4, 5 for two-link
        fingers, 3 and 6 on three-link ones); None: every contact or joint.
    value : float
        The limit, normalised (μ; C'n,max; τ'max).  A crush or torque rating
        of 0 becomes the least positive float (a GraspProblem needs > 0); a
        contact or joint without a configured rating gets the largest float.

    Returns
    -------
    GraspProblem
    """
    problem = as_problem(problem)
    if kind == "friction":
        m1, m2 = problem.friction
        return replace(problem, friction=(value if index in (None, 1) else m1, value if index in (None, 2) else m2))
    v = max(float(value), _TINY)
    if kind == "crush":
        c1, c2 = problem.crush or (_BIG, _BIG)
        return replace(problem, crush=(v if index in (None, 1) else c1, v if index in (None, 2) else c2))
    if kind == "torque":
        joints = problem.hand.joints if problem.hand is not None else JOINTS
        old = problem.torque or (_BIG,) * len(joints)
        return replace(problem, torque=tuple(v if index in (None, j) else t for j, t in zip(joints, old)))
    raise ValueError(f"unknown limit kind {kind!r}")


def require(problem: GraspProblem, angle_deg, load_angle_deg=180.0, force=1.0, moment=0.0, *,
            squeeze=None, squeeze_max=math.inf, rtol: float = RTOL, max_pairs: int = MAX_PAIRS) -> RequireResult:
    """The least friction coefficient, crush rating and torque ratings a grasp needs, exact.

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg : float or array_like, shape (m,)
        Grasp angles θ, degrees, in [1e-9°, 180° − 1e-9°].
    load_angle_deg, force, moment : float or array_like, shape (n,)
        The loads that must all be held: α (degrees), F* ≥ 0, M*; broadcast
        together (default the nominal load α = 180°, F* = 1, M* = 0).
    squeeze : float or None
        A fixed λ' ≥ 0; None (default): free, λ' ∈ [0, squeeze_max], one
        value for every load, chosen for each answer.
    squeeze_max : float
        The largest free λ', ≥ 0 (default unbounded).
    rtol : float
        In [0, 1): at the crossing of the active rising and falling pair, a
        requirement function within ``rtol`` (relative) of the pair's value
        is not above it, so the crossing is the optimum (default 1e-12).
    max_pairs : int
        Most pairs the break-point search takes, ≥ 1 (default 10 000; it
        ends after a few); a search not ended by then is a
        :class:`~grasp2f.ModelError`, never a value that may not be least.

    Returns
    -------
    RequireResult
        Per θ, every least limit with the squeeze that achieves it, the load
        where it is attained and the constraint at its limit there.  At the
        value and squeeze reported the grasp holds by
        :func:`~grasp2f.evaluate` under every load (:func:`with_limit`); with
        any smaller value no squeeze allowed holds it.

    Raises
    ------
    ModelError
        An argument outside its range, named in the message.

    Examples
    --------
    At θ = 90° (a pinch) each contact carries half the load tangentially and
    the squeeze normally, so friction needs μ ≥ 1/(2λ'); the torque limit caps
    the squeeze at λ' = 1 (Table 4.1), so the thesis hand needs μ = 1/2:

    >>> from grasp2f import load_config, require
    >>> r = require(load_config("configs/whalen1988.toml"), 90.0).results[0]
    >>> round(r.friction.least, 12), round(r.friction.squeeze, 12), r.friction.binding
    (0.5, 1.0, 'friction contact 1')
    """
    problem = as_problem(problem)
    thetas = _check_thetas(angle_deg)
    al, f, m = check_load_arrays(load_angle_deg, force, moment)
    shape = check_broadcast(load_angle_deg=al, force=f, moment=m)
    if len(shape) > 1:
        raise ModelError(f"load_angle_deg, force and moment must be numbers or 1-D arrays (got shape {shape})")
    al, f, m = (np.ascontiguousarray(np.broadcast_to(x, shape or (1,)), float) for x in (al, f, m))
    if not len(al):
        raise ModelError("load_angle_deg, force and moment: at least one load is needed (got none)")
    fixed = None if squeeze is None else check_squeeze(squeeze)
    lam_max = check_squeeze_max(squeeze_max)
    search = (check_rtol(rtol, "rtol"), check_count(max_pairs, "max_pairs"))
    results = tuple(_at_theta(problem, float(th), (al, f, m), fixed, lam_max, search) for th in thetas)
    return RequireResult(al, f, m, fixed, lam_max, results)


def require_box(problem: GraspProblem, angle_deg, alpha=(180.0, 180.0), force=(1.0, 1.0), moment=(0.0, 0.0), *,
                squeeze=None, squeeze_max=math.inf, rtol: float = RTOL, max_pairs: int = MAX_PAIRS,
                max_rounds: int = MAX_ROUNDS) -> RequireResult:
    """The least friction coefficient, crush rating and torque ratings for every load of a box, exact.

    :func:`require` over the box :func:`~grasp2f.withstand` checks: with one
    constant squeeze for the whole box, the least value of each limit such
    that every load α ∈ arc, F* ∈ [F_lo, F_hi], M* ∈ [M_lo, M_hi] holds, and
    the worst load of the box, where the least value is attained (see the
    module docstring: closed-form worst loads, no grid over the box).

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg : float or array_like, shape (m,)
        Grasp angles θ, degrees, in [1e-9°, 180° − 1e-9°].
    alpha : (float, float)
        Load directions, degrees, counter-clockwise from ``alpha[0]`` to
        ``alpha[1]`` (at most 360° long); ``alpha[1] < alpha[0]`` is the arc
        through 0°, e.g. (350, 10).  Default the nominal direction 180°.
    force : (float, float)
        F* range, 0 ≤ lo ≤ hi (normalised by F_nom; default 1).
    moment : (float, float)
        M* range, lo ≤ hi (normalised by r F_nom; default 0).
    squeeze, squeeze_max, rtol, max_pairs
        As for :func:`require`.  ``rtol`` also ends the exchange of worst
        loads of the friction answers: the least value reported is at most
        ``rtol`` (relative) above the least over the box.
    max_rounds : int
        Most exchange rounds of a friction answer, ≥ 1 (default 100; it ends
        after a few); not ended by then is a :class:`~grasp2f.ModelError`.

    Returns
    -------
    RequireResult
        With ``box`` set; ``LeastLimit.load`` indexes the worst loads in
        ``load_angle_deg``, ``force``, ``moment``.  At the value and squeeze
        reported :func:`~grasp2f.withstand` holds over the box
        (:func:`with_limit`); with any smaller value no squeeze allowed holds
        every load.  A box of zero width gives :func:`require`'s answer at
        that load.

    Raises
    ------
    ModelError
        An argument outside its range, named in the message.

    Examples
    --------
    The thesis pinch at θ = 90° needs μ = 1/2 under the nominal load.  A
    load that may also turn 30° either way and grow to F* = 1.2 needs
    μ = 3√3/4: at α = 210°, F* = 1.2 contact 1 carries C'1t = 0.6 cos 30°
    against C'1n = λ' − 0.3, and the torque limits allow at most λ' = 0.7
    over the box:

    >>> from grasp2f import load_config, require_box
    >>> res = require_box(load_config("configs/whalen1988.toml"), 90.0, alpha=(150, 210), force=(0.5, 1.2))
    >>> r = res.results[0]
    >>> k = r.friction.load
    >>> round(r.friction.least, 12), round(r.friction.squeeze, 12), r.friction.binding
    (1.299038105677, 0.7, 'friction contact 1')
    >>> float(res.load_angle_deg[k]), float(res.force[k]), float(res.moment[k])
    (210.0, 1.2, 0.0)
    """
    problem = as_problem(problem)
    thetas = _check_thetas(angle_deg)
    box = check_box(alpha, force, moment)
    fixed = None if squeeze is None else check_squeeze(squeeze)
    lam_max = check_squeeze_max(squeeze_max)
    search = (check_rtol(rtol, "rtol"), check_count(max_pairs, "max_pairs"))
    rounds = check_count(max_rounds, "max_rounds")
    sink: dict[tuple[float, float, float], int] = {}
    results = tuple(_Box(problem, float(th), box, fixed, lam_max, search, rounds, sink).requirement()
                    for th in thetas)
    al, f, m = (np.array([load[q] for load in sink], float) for q in range(3))
    return RequireResult(al, f, m, fixed, lam_max, results, box)


def _check_thetas(angle_deg) -> np.ndarray:
    thetas = np.atleast_1d(check_grasp_angle(angle_deg, "angle_deg"))
    if thetas.ndim != 1:
        raise ModelError(f"angle_deg must be a number or a 1-D array of grasp angles (got shape {thetas.shape})")
    return thetas


# --- one grasp angle ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Funcs:
    """Requirement functions g_k(λ') = (a_k + b_k λ') / (c_k + d_k λ'), with the load and row of each."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    load: np.ndarray
    name: np.ndarray


def _rows_at(problem: GraspProblem, theta: float, loads):
    """The model's rows at θ under the loads (α degrees, F*, M* arrays of one length): the verdict's numbers."""
    al, f, m = loads
    sa, ca = sincos_deg(al)
    lx, ly = -f * sa, f * ca
    t = np.full(len(al), theta) * _RAD  # as evaluate computes it: the same bits
    return row_values(problem, problem.rows, np.sin(t), np.cos(t), lx, ly, m, NUMPY_OPS,
                      torques=problem.hand is not None)


def _pose_failing(problem: GraspProblem, v) -> tuple[str, ...]:
    """The geometric rows (reach, clearance, joint limits) that fail: they do not depend on the load."""
    geo = [c for c in _all_rows(problem) if c.family in GEOMETRIC]
    return tuple(dict.fromkeys(
        (c.undefined_binding[0] if c.family == "clearance" and not np.all(np.isfinite(g)) else c.name)
        for c, g in zip(geo, v.geom) if not np.all(np.asarray(g) >= 0)))


def _answers(problem: GraspProblem, theta: float, failing: tuple[str, ...], least) -> Requirement:
    """Every answer at θ: ``least(kind, index)`` per limit, or none of them where the pose fails."""
    hand = problem.hand
    if failing:
        none = LeastLimit(None, None, None, None, "the hand cannot take the pose: " + ", ".join(failing))
        joints = tuple(none for _ in hand.joints) if hand is not None else ()
        return Requirement(theta, False, failing, none, (none, none), none, (none, none),
                           none if hand is not None else None, joints)
    fr = least("friction", None)
    frc = (least("friction", 1), least("friction", 2))
    cr = least("crush", None)
    crc = (least("crush", 1), least("crush", 2))
    if hand is None:
        return Requirement(theta, True, (), fr, frc, cr, crc, None, ())
    return Requirement(theta, True, (), fr, frc, cr, crc, least("torque", None),
                       tuple(least("torque", j) for j in hand.joints))


def _at_theta(problem: GraspProblem, theta: float, loads, fixed, lam_max, search) -> Requirement:
    v = _rows_at(problem, theta, loads)
    failing = _pose_failing(problem, v)
    if failing:
        return _answers(problem, theta, failing, None)
    return _answers(problem, theta, (), _Context(problem, theta, loads, v, fixed, lam_max, search).least)


def _all_rows(problem: GraspProblem):
    from .model.rows import constraints_of

    return constraints_of(problem)


class _Context:
    """The rows and basis quantities at one θ over a finite set of loads, and the answers built on them.

    ``verdict(problem, λ')`` is the one verdict a reported value is certified
    by (default: :func:`~grasp2f.evaluate` holds under every load of the set);
    ``place(k)`` turns the index of a load of the set into the index
    :attr:`LeastLimit.load` reports (default: itself).
    """

    def __init__(self, problem, theta, loads, v, fixed, lam_max, search, verdict=None, place=None):
        n = len(loads[0])
        self.problem, self.theta, self.search, self.loads, self.n = problem, theta, search, loads, n
        self.constraints = problem.rows.constraints
        self.xp = [np.broadcast_to(np.asarray(x, float), (n,)) for x in v.xp]
        self.xh = [np.broadcast_to(np.asarray(x, float), (n,)) for x in v.xh]
        self.rows_a = np.stack([np.broadcast_to(np.asarray(a, float), (n,)) for a in v.a]) if v.a else np.zeros((0, n))
        self.rows_b = np.stack([np.broadcast_to(np.asarray(b, float), (n,)) for b in v.b]) if v.b else np.zeros((0, n))
        self.fixed, self.lam_max = fixed, lam_max
        self.boxed = verdict is not None  # the verdict is a box's: the λ' interval's ends are certified by it too
        self.verdict = verdict or self._holds_at_every_load
        self.place = place or (lambda k: k)

    def _holds_at_every_load(self, problem: GraspProblem, lam: float) -> bool:
        al, f, m = self.loads
        return bool(np.all(evaluate(problem, self.theta, lam, al, f, m).holds))

    def _funcs(self, kind: str, index: int | None) -> _Funcs:
        n, xp, xh = self.n, self.xp, self.xh
        ones, zeros = np.ones(n), np.zeros(n)
        parts = []
        if kind == "friction":
            for i in (1, 2) if index is None else (index,):
                k = 2 * (i - 1)
                for sgn in (1.0, -1.0):
                    parts.append((sgn * xp[k + 1], sgn * xh[k + 1], xp[k], xh[k], f"friction contact {i}"))
        elif kind == "crush":
            for i in (1, 2) if index is None else (index,):
                k = 2 * (i - 1)
                parts.append((xp[k], xh[k], ones, zeros, f"crush contact {i}"))
        else:
            joints = self.problem.hand.joints
            for j in joints if index is None else (index,):
                k = 4 + joints.index(j)
                for sgn in (1.0, -1.0):
                    parts.append((sgn * xp[k], sgn * xh[k], ones, zeros, f"torque joint {j}"))
        a, b, c, d = (np.concatenate([np.broadcast_to(p[q], (n,)) for p in parts]) for q in range(4))
        load = np.tile(np.arange(n), len(parts))
        name = np.repeat(np.array([p[4] for p in parts], dtype=object), n)
        return _Funcs(a, b, c, d, load, name)

    def _others(self, kind: str, index: int | None):
        """The rows not governed by this limit, flat: (a, b, names)."""
        keep = [k for k, c in enumerate(self.constraints)
                if not (c.family == kind and (index is None or c.index == index))]
        a = self.rows_a[keep].reshape(-1)
        b = self.rows_b[keep].reshape(-1)
        names = np.repeat(np.array([self.constraints[k].name for k in keep], dtype=object), self.n)
        return a, b, names

    def solve(self, kind: str, index: int | None, lo: float, hi: float) -> tuple[float, float, int, str]:
        """The finite minimax over this set's loads: (value, λ'*, index of the load, binding row)."""
        f = self._funcs(kind, index)
        value, lam, k = _minimax(f, lo, hi, *self.search)
        return value, lam, int(f.load[k]), str(f.name[k])

    def least(self, kind: str, index: int | None, solve=None) -> LeastLimit:
        """One answer: the λ' interval the other rows allow, the minimax on it (``solve``), certified."""
        a, b, names = self._others(kind, index)
        unlimited = with_limit(self.problem, kind, index, _BIG)  # the other rows alone, by the one verdict
        span = _interval(a, b, names, self.fixed, self.lam_max,
                         (lambda x: self.verdict(unlimited, x)) if self.boxed else None)
        if isinstance(span, str):
            return LeastLimit(None, None, None, None, span)
        lo, hi = span
        value, lam, k, name = (solve or self.solve)(kind, index, lo, hi)
        if not math.isfinite(value):
            return LeastLimit(None, None, None, None, f"{name} fails for every squeeze allowed, whatever the "
                              "limit (a contact force with no normal component)")
        value = max(value, 0.0)
        if not math.isfinite(lam):
            return LeastLimit(value, None, self.place(k), name,
                              "approached only as the squeeze grows without bound (give a largest squeeze)")
        zero = value == 0.0 and kind != "friction"  # a rating of 0: checked at the least positive float
        value = self._certified(kind, index, value, lam)
        if zero and value == _TINY:
            value = 0.0
        if not math.isfinite(value):  # no rating at this squeeze holds by the verdict: rounding of another row
            return LeastLimit(None, None, None, None, f"the verdict fails at λ' = {lam!r} for every rating")
        return LeastLimit(value, lam, self.place(k), name)

    def _certified(self, kind: str, index: int | None, value: float, lam: float) -> float:
        """``value``, or the nearest larger float at which the verdict holds at ``lam`` (nan: none)."""

        def holds(_, pts):
            return np.array([self.verdict(with_limit(self.problem, kind, index, float(p)), lam) for p in pts])

        start = value if kind == "friction" or value > 0 else _TINY
        if not holds(None, [start])[0] and not holds(None, [_BIG])[0]:
            return math.nan  # no rating holds: the other rows fail at lam by the verdict's rounding
        return float(settle([start], [_BIG], holds)[0])


Load = tuple[float, float, float]


def _arrays(loads) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A list of (α, F*, M*) as three arrays."""
    return tuple(np.array([ld[q] for ld in loads], float) for q in range(3))  # type: ignore[return-value]


class _Box:
    """The answers at one θ over a box of loads (module docstring): worst loads in closed form, then exchange.

    ``sink`` collects the worst loads reported (shared by every θ of a call):
    load → its index in :attr:`RequireResult.load_angle_deg` etc.
    """

    def __init__(self, problem, theta, box: Box, fixed, lam_max, search, rounds: int, sink: dict):
        self.problem, self.theta, self.box, self.search, self.rounds, self.sink = (
            problem, theta, box, search, rounds, sink)
        self.fixed, self.lam_max = fixed, lam_max
        # the basis quantities over the load: X_j = px_j L_x + py_j L_y + pm_j M* + λ' h_j (Eq. 3.39, 3.132)
        t = np.full(3, theta) * _RAD
        eye = np.eye(3)
        v = row_values(problem, problem.rows, np.sin(t), np.cos(t), eye[0], eye[1], eye[2], NUMPY_OPS,
                       torques=problem.hand is not None)
        self.failing = _pose_failing(problem, v)
        if self.failing:
            return
        self.p = np.array([np.broadcast_to(np.asarray(x, float), (3,)) for x in v.xp])
        self.h = np.array([float(np.broadcast_to(np.asarray(x, float), (3,))[0]) for x in v.xh])
        seeds: dict[Load, None] = {}
        mm = margin_model(problem, math.radians(theta))  # as withstand finds each row's worst load: the same bits
        for row in np.asarray(mm.coefficients).reshape(-1, 5):
            seeds[box_argmin(float(row[2]), float(row[3]), float(row[4]), box)[1:]] = None
        for px, py, pm in self.p:  # each quantity where it is largest and least: the crush and torque needs
            for sgn in (1.0, -1.0):
                seeds[box_argmin(sgn * float(px), sgn * float(py), sgn * float(pm), box)[1:]] = None
        self.seeds = seeds
        self.ctx = self._context(list(seeds), fixed, lam_max)

    def _context(self, loads: list, fixed, lam_max) -> _Context:
        arrays = _arrays(loads)
        return _Context(self.problem, self.theta, arrays, _rows_at(self.problem, self.theta, arrays), fixed,
                        lam_max, self.search, verdict=self.verdict, place=self.place)

    def requirement(self) -> Requirement:
        if self.failing:
            return _answers(self.problem, self.theta, self.failing, None)
        return _answers(self.problem, self.theta, (), self.least)

    def least(self, kind: str, index: int | None) -> LeastLimit:
        return self.ctx.least(kind, index, self.solve_friction if kind == "friction" else self.solve_at_seeds)

    def verdict(self, problem: GraspProblem, lam: float) -> bool:
        """The box verdict: :func:`~grasp2f.withstand` holds."""
        (a_lo, a_hi), force, moment = self.box
        return withstand(problem, self.theta, lam, (a_lo, a_hi), force, moment).holds

    def place(self, load: Load) -> int:
        return self.sink.setdefault(load, len(self.sink))

    def _load(self, ctx: _Context, k: int) -> Load:
        al, f, m = ctx.loads
        return float(al[k]), float(f[k]), float(m[k])

    def solve_at_seeds(self, kind: str, index: int | None, lo: float, hi: float) -> tuple[float, float, Load, str]:
        """Crush and torque: the finite minimax on the seeds is exact over the box."""
        value, lam, k, name = self.ctx.solve(kind, index, lo, hi)
        return value, lam, self._load(self.ctx, k), name

    def solve_friction(self, kind: str, index: int | None, lo: float, hi: float) -> tuple[float, float, Load, str]:
        """The exchange of worst loads (module docstring): v_S ≤ least ≤ R(λ'_S), until they meet within rtol."""
        rtol = self.search[0]
        loads = dict(self.seeds)
        ctx = self.ctx
        for _ in range(self.rounds):
            value, lam, k, name = ctx.solve(kind, index, lo, hi)
            here = self._load(ctx, k)
            if not (math.isfinite(value) and math.isfinite(lam)):
                return value, lam, here, name  # none, or the limit as λ' → ∞ (the same at every load)
            cand = self.candidates(index, lam)
            cc = self._context(cand, None, math.inf)
            f = cc._funcs(kind, index)
            vals = _values(f, lam)
            j = int(np.argmax(vals))
            top = float(vals[j])
            if not top > value:
                return value, lam, here, name
            new = [ld for ld in cand if ld not in loads]
            if top - value <= rtol * abs(top) or not new:
                return top, lam, cand[int(f.load[j])], str(f.name[j])
            loads.update(dict.fromkeys(new))
            ctx = self._context(list(loads), self.fixed, self.lam_max)
        raise ModelError(f"require_box: the exchange of worst loads took max_rounds = {self.rounds} rounds without "
                         "ending (raise max_rounds)")

    def candidates(self, index: int | None, lam: float) -> list[Load]:
        """The loads where a friction need ±C'it/C'in can be largest over the box at λ' = ``lam``.

        At each corner (F*, M*): the arc ends and the zeros of the derivative
        along α.  With N = F* (A_t cos α + B_t sin α) + n_0 (C'it) and
        D = F* (A_n cos α + B_n sin α) + d_0 (C'in), n_0 = pm_t M* + λ' h_t,
        d_0 = pm_n M* + λ' h_n, the numerator of (N/D)' is F* times

            K + P sin α + Q cos α,   K = F* (B_t A_n − A_t B_n),
            P = A_n n_0 − A_t d_0,   Q = B_t d_0 − B_n n_0,

        zero where cos(α − φ) = −K/ρ (ρ = hypot(P, Q), φ = atan2(P, Q)).  The
        sign of N does not move the zeros: both signs share them.  −K/ρ is
        clamped into [−1, 1] (a tangency rounded past 1 keeps its point; a
        point that is no extremum is one more load of the box, harmless).
        """
        (a_lo, a_hi), (f_lo, f_hi), (m_lo, m_hi) = self.box
        p, h = self.p, self.h
        out: dict[Load, None] = {}
        for i in (1, 2) if index is None else (index,):
            n, t = 2 * (i - 1), 2 * (i - 1) + 1
            at, bt = float(p[t, 1]), -float(p[t, 0])  # X = F* (A cos α + B sin α) + ...: A = p_y, B = −p_x
            an, bn = float(p[n, 1]), -float(p[n, 0])
            for fv in dict.fromkeys((f_lo, f_hi)):
                for mv in dict.fromkeys((m_lo, m_hi)):
                    alphas = [a_lo, a_hi]
                    n0 = float(p[t, 2]) * mv + lam * float(h[t])
                    d0 = float(p[n, 2]) * mv + lam * float(h[n])
                    k0 = fv * (bt * an - at * bn)
                    pc, qc = an * n0 - at * d0, bt * d0 - bn * n0
                    rho = math.hypot(pc, qc)
                    if fv > 0.0 and rho > 0.0 and math.isfinite(rho):
                        phi = math.degrees(math.atan2(pc, qc))
                        w = math.degrees(math.acos(min(1.0, max(-1.0, -k0 / rho))))
                        for ac in (phi - w, phi + w):
                            k = (ac - a_lo) % 360.0
                            if k <= a_hi - a_lo:
                                alphas.append(a_lo + k)
                    for a in alphas:
                        out[(a % 360.0, fv, mv)] = None
        return list(out)


def _interval(a, b, names, fixed, lam_max, verdict=None):
    """The λ' the rows a_k + b_k λ' ≥ 0 allow within [0, lam_max] (or at ``fixed``): (lo, hi) or why not.

    Both ends hold by the verdict (every row ≥ 0 in floating point, and
    ``verdict(λ')`` when given: the box verdict of the other rows): an end
    that fails by rounding moves inward (:func:`~grasp2f.certify.settle`).
    """
    def ok(x: float) -> np.ndarray:
        with np.errstate(invalid="ignore", over="ignore"):
            return a + b * x >= 0

    def holds(_, pts):
        return np.array([bool(np.all(ok(float(p)))) and (verdict is None or verdict(float(p))) for p in pts])

    if fixed is not None:
        good = ok(fixed)
        if np.all(good):
            return fixed, fixed
        bad = list(dict.fromkeys(names[~good]))
        return f"at λ' = {fixed:g} {', '.join(bad)} fail{'s' if len(bad) == 1 else ''} whatever this limit is"
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x = -a / b
        never = ~np.isfinite(a) | ~np.isfinite(b) | ((b == 0) & ~(a >= 0))
    if np.any(never):
        bad = list(dict.fromkeys(names[never]))
        return f"{', '.join(bad)} fail{'s' if len(bad) == 1 else ''} for every squeeze, whatever this limit is"
    pos, neg = b > 0, b < 0
    lo, lo_by = 0.0, "λ' ≥ 0"
    if np.any(pos) and np.max(x[pos]) > 0.0:
        k = np.flatnonzero(pos)[np.argmax(x[pos])]
        lo, lo_by = float(x[k]), str(names[k])
    hi, hi_by = lam_max, "the largest squeeze"
    if np.any(neg) and np.min(x[neg]) < lam_max:
        k = np.flatnonzero(neg)[np.argmin(x[neg])]
        hi, hi_by = float(x[k]), str(names[k])
    both = f"{lo_by} at every load" if lo_by == hi_by else f"{lo_by} and {hi_by} together"
    why = f"no squeeze satisfies {both}, whatever this limit is"
    if not lo <= hi:
        return why
    lo = float(settle([lo], [hi], holds)[0])
    if not lo == lo:
        return why
    if math.isfinite(hi):
        hi = float(settle([hi], [lo], holds)[0])
        if not lo <= hi:
            return why
    return lo, hi


# --- the exact minimax --------------------------------------------------------------------------------------


def _values(f: _Funcs, x: float) -> np.ndarray:
    """g_k(x); where the denominator is 0 (a normal force of 0): +inf, −inf or 0 by the numerator's sign."""
    num = f.a + f.b * x
    den = f.c + f.d * x
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = num / den
    bad = ~(den > 0)
    if np.any(bad):
        r = np.where(bad, np.where(num > 0, np.inf, np.where(num < 0, -np.inf, 0.0)), r)
    return r


def _limits(f: _Funcs) -> np.ndarray:
    """g_k as λ' → ∞."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f.d > 0, f.b / f.d,
                        np.where(f.b > 0, np.inf, np.where(f.b < 0, -np.inf, f.a / f.c)))


def _minimax(f: _Funcs, lo: float, hi: float, rtol: float = RTOL, max_pairs: int = MAX_PAIRS
             ) -> tuple[float, float, int]:
    """min over λ' ∈ [lo, hi] of max_k g_k(λ'): (value, λ'*, k*); λ'* inf when the least is only approached.

    See the module docstring: the left/right end tests, then crossings of the
    active non-decreasing and decreasing pair, each a closed-form root.
    """
    rising = f.b * f.c - f.a * f.d >= 0  # g_k' has the sign of b c − a d
    inc, dec = np.flatnonzero(rising), np.flatnonzero(~rising)

    def top(vals, idx):
        return (-math.inf, -1) if not len(idx) else (float(vals[idx].max()), int(idx[np.argmax(vals[idx])]))

    at_u = _values(f, lo)
    (mi, _), (md, _) = top(at_u, inc), top(at_u, dec)
    if lo == hi or mi >= md:
        return _result(at_u, lo)
    at_v = _values(f, hi) if math.isfinite(hi) else _limits(f)
    (mi, _), (md, _) = top(at_v, inc), top(at_v, dec)
    if md >= mi:
        if math.isfinite(hi):
            return _result(at_v, hi)
        k = int(np.argmax(at_v))
        return float(at_v[k]), math.inf, k
    u, v = lo, hi
    best: tuple[float, float, int] | None = _result(at_u, lo)
    for _ in range(max_pairs):
        i, d = top(at_v, inc)[1], top(at_u, dec)[1]
        x = _crossing(f, i, d, u, v)
        if x is None:
            break
        at_x = _values(f, x)
        (mi, _), (md, _) = top(at_x, inc), top(at_x, dec)
        pair = max(float(at_x[i]), float(at_x[d]))
        here = _result(at_x, x)
        if best is None or here[0] < best[0]:
            best = here
        if max(mi, md) <= pair + rtol * abs(pair):  # nothing above the pair at its crossing: optimal
            return here
        if mi >= md:
            v, at_v = x, at_x
        else:
            u, at_u = x, at_x
    else:
        raise ModelError(f"require: the break-point search took max_pairs = {max_pairs} pairs without ending "
                         "(raise max_pairs)")
    if math.isfinite(v):
        right = _result(at_v, v)
        if best is None or right[0] < best[0]:
            best = right
    assert best is not None
    return best


def _result(vals: np.ndarray, x: float) -> tuple[float, float, int]:
    k = int(np.argmax(vals))
    return float(vals[k]), float(x), k


def _crossing(f: _Funcs, i: int, d: int, u: float, v: float) -> float | None:
    """Where g_i = g_d strictly inside (u, v): the root of (a_i + b_i x)(c_d + d_d x) = (a_d + b_d x)(c_i + d_i x).

    The quadratic's roots in closed form (the stable formula), then one or two
    Newton steps on g_i − g_d; None when no root lies inside (rounding at a
    bracket that is already a break point).
    """
    ai, bi, ci, di = (float(f.a[i]), float(f.b[i]), float(f.c[i]), float(f.d[i]))
    ad, bd, cd, dd = (float(f.a[d]), float(f.b[d]), float(f.c[d]), float(f.d[d]))
    qa = bi * dd - bd * di
    qb = ai * dd + bi * cd - ad * di - bd * ci
    qc = ai * cd - ad * ci
    roots = []
    if qa == 0.0:
        if qb != 0.0:
            roots.append(-qc / qb)
    else:
        disc = qb * qb - 4.0 * qa * qc
        sq = math.sqrt(disc) if disc > 0 else 0.0
        q = -0.5 * (qb + math.copysign(sq, qb))
        roots.append(q / qa)
        if q != 0.0:
            roots.append(qc / q)

    def h(x: float) -> tuple[float, float]:
        ni, nd, mi, md = ai + bi * x, ad + bd * x, ci + di * x, cd + dd * x
        val = ni / mi - nd / md
        slope = (bi * ci - ai * di) / (mi * mi) - (bd * cd - ad * dd) / (md * md)
        return val, slope

    inside = []
    for x in roots:
        if not (math.isfinite(x) and u < x < v):
            continue
        for _ in range(2):  # Newton polish of the crossing itself (the quadratic may have cancelled)
            val, slope = h(x)
            if not (slope != 0.0 and math.isfinite(val) and math.isfinite(slope)):
                break
            y = x - val / slope
            if not (u < y < v) or abs(h(y)[0]) >= abs(val):
                break
            x = y
        inside.append((abs(h(x)[0]), x))
    return min(inside)[1] if inside else None
