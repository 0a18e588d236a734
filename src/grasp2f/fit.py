"""Which objects can the hand hold?  The object sizes for which some grasp holds.

The hand, the limits, the load and the object's place stay as configured; the
object's size s — the radius r of a circle, or a common scale k of an
ellipse's semi-axes (a_x, a_y) → (k a_x, k a_y) — varies.  The answer is the
set of sizes for which *some* grasp holds: a grasp angle θ in the open domain
(0°, 180°) and a squeeze λ' ∈ [0, λ'max] at which every margin is ≥ 0 under
the load (the verdict of :func:`~grasp2f.evaluate`).

What is kept as the size changes (docs/fit.md):

* the gap between the object and the palm, h − (the object's lowest point
  below its centre): h − r for a circle (``height="gap"``, the default), or
  the height h of the centre itself (``height="fixed"``; the object then
  reaches the palm at r = h and no larger size exists);
* the load, F_nom as configured (``scale_load=False``), or grown with the
  object's cross-section as a solid bar of one material: F ∝ s², its moment
  (a weight acting at a fixed fraction of the size from the axis) ∝ s³
  (``scale_load=True``).  In the normalised quantities of the model
  (F* = F/F_nom, M* = M/(r F_nom), Eq. 5.27, with F_nom the configured
  nominal load): F* = k², M* = M*₀ k² when scaled; F* = 1, M* = M*₀ / k when
  not (the moment M itself is kept, and r grows).  λ'max, the crush and
  torque limits keep their configured values in newtons (τ' = τ/(a F_nom),
  Eq. 4.26, with the palm width a fixed).  The object's inertia does not
  enter: the load is static.

Method.  At one size the best margin

    Φ(s) = max over θ of v(θ),   v(θ) = min(ρ(θ), g_1(θ)/r, …, g_m(θ)/r),

where ρ(θ) = max over λ' ∈ [0, λ'max] of min_k d_k(θ, λ') is the disturbance
radius of the nominal load (d_k = A_k + B_k λ', each load row's signed
distance in load space, :func:`~grasp2f.quality.distance_lines`: a concave,
piecewise-linear function of λ', maximised by bisection on the sign of its
slope to the last bit), and g_j are the geometric margins (reach, clearance,
joint limits; lengths, divided by the object's reference length r).  Where a
finger cannot reach, only the geometric rows count (the reach margin is
negative there), so v is continuous wherever the pose exists and tends to
zero from both sides where the edge of the reachable set meets holding load
rows; "some grasp holds" is Φ(s) ≥ 0.  Φ is found on a θ grid (``grid_points`` cells; the largest
grid values refined in θ, as :func:`~grasp2f.optimize` does),
and the verdict at s is taken by :func:`~grasp2f.squeeze_interval` at the
maximiser: some squeeze in [0, λ'max] holds there by the verdict of
:func:`~grasp2f.evaluate`, or the size fails.

The sizes are scanned on a geometric grid of ``samples`` points over
``size_range``; every change of the verdict between neighbours brackets an
end, refined by bisection (in log s) on the verdict until the bracket is
narrower than ``rtol`` relative.  The end reported is the bracket's side
where a grasp holds (the witness θ, λ' is reported with it), and what binds
there is every row at zero margin at the witness (within ``binding_atol``):
the constraints that meet where the feasible set shrinks to a point.  A set
narrower than the scan's spacing can fall between two samples and be missed;
an end at the scan's edge is reported as None (no end found in the range),
not as a bound.
"""

from __future__ import annotations

__all__ = ["FitEnd", "FitInterval", "FitGrasp", "FitResult", "SizeVerdict", "HEIGHT_MODES", "fit_sizes",
           "problem_at_size", "size_verdict"]

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .checks import THETA_EDGE_DEG, check_bool, check_callable, check_choice, check_count, check_real
from .constraints import margin_model
from .errors import ModelError
from .model.grasp import load_vector
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem, check_load
from .quality import distance_lines
from .roots import golden_width_min

HEIGHT_MODES = ("gap", "fixed")
"""What stays as the object grows: the gap between the object and the palm, or the centre's height h."""

THETA_LO, THETA_HI = THETA_EDGE_DEG, 180.0 - THETA_EDGE_DEG

_SQUEEZE_ZERO = "squeeze λ' ≥ 0"
_SQUEEZE_MAX = "squeeze λ' ≤ squeeze_max"


@dataclass(frozen=True)
class SizeVerdict:
    """Whether some grasp holds at one size, and the best one.

    Attributes
    ----------
    size : float
        s: the radius (a circle, in the hand's length unit) or the scale k of the semi-axes (an ellipse).
    holds : bool
        Some (θ, λ') with λ' ∈ [0, λ'max] holds by :func:`~grasp2f.evaluate`'s verdict.
    margin : float
        Φ(s), the best margin over θ (≥ 0 where a grasp holds to rounding); −inf where the size is not a
        valid object (it would reach the palm).
    angle_deg, squeeze : float or None
        The maximiser θ (degrees) and λ' (inside the squeeze interval at θ when ``holds``); None for an
        invalid size.
    values : dict of str to float
        Each constraint's margin at (θ, λ') in the units of v (load rows: signed load-space distance in
        F_nom; geometric rows: length / r); the smallest over a constraint's rows.  The λ' bounds appear as
        ``"squeeze λ' ≥ 0"`` and ``"squeeze λ' ≤ squeeze_max"`` where the best λ' sits on them.
    invalid : str
        Why the size is no object (empty when it is one).
    """

    size: float
    holds: bool
    margin: float
    angle_deg: float | None
    squeeze: float | None
    values: dict[str, float]
    invalid: str = ""


@dataclass(frozen=True)
class FitEnd:
    """One end of a set of sizes that hold.

    Attributes
    ----------
    size : float or None
        The last size that holds, within ``rtol`` of the first that fails; None when the set reaches the
        scanned range's end (no end found there).
    side : {"lo", "hi"}
        The set's lower or upper end ("too small" / "too large" beyond it).
    reason : str
        What fails beyond: ``"too large: finger 1 cannot reach and contacts 1, 2 slip at θ = 151.2°"``.
    binding : tuple of str
        The constraints at zero margin at the end's grasp (constraint names as
        :func:`~grasp2f.constraints_of` gives them, plus the squeeze bounds).
    fails_outside : tuple of str
        The constraints that fail at the best grasp just beyond the end (the first size that fails).
    angle_deg, squeeze : float or None
        The grasp that holds at ``size`` (θ in degrees, λ').
    outside : float or None
        The first size beyond the end that fails (the bracket's other side).
    """

    size: float | None
    side: str
    reason: str
    binding: tuple[str, ...] = ()
    fails_outside: tuple[str, ...] = ()
    angle_deg: float | None = None
    squeeze: float | None = None
    outside: float | None = None


@dataclass(frozen=True)
class FitInterval:
    """One interval [lo, hi] of sizes for which some grasp holds."""

    lo: FitEnd
    hi: FitEnd

    def as_list(self) -> list[float | None]:
        return [self.lo.size, self.hi.size]


@dataclass(frozen=True)
class FitGrasp:
    """The best grasp at one size inside a set (:func:`~grasp2f.optimize` at that size).

    ``value`` is the optimised index (``index`` of :class:`FitResult`); ``active`` the constraints at their
    limit there.  None fields: no grasp found by the optimiser.
    """

    size: float
    angle_deg: float | None
    squeeze: float | None
    value: float | None
    active: tuple[str, ...]


@dataclass(frozen=True)
class FitResult:
    """The sizes for which some grasp holds.

    Attributes
    ----------
    kind : {"radius", "scale"}
        What a size is: the circle's radius (length unit of the hand) or the scale of the ellipse's
        semi-axes (1: as configured).
    configured : float
        The configured size (the radius, or 1).
    intervals : tuple of FitInterval
        Disjoint, ascending.
    best : tuple of FitGrasp
        The best grasp at a few sizes across each interval.
    size_range : (float, float)
        The scanned range; ``samples`` its number of points.
    height, scale_load, squeeze_max, index :
        The options of :func:`fit_sizes`.
    scan : tuple of SizeVerdict
        The verdict at every scanned size.
    evaluations : int
        Sizes at which the verdict was taken (scan and bisection).
    """

    kind: str
    configured: float
    intervals: tuple[FitInterval, ...]
    best: tuple[FitGrasp, ...]
    size_range: tuple[float, float]
    samples: int
    height: str
    scale_load: bool
    squeeze_max: float
    index: str
    load: Load
    scan: tuple[SizeVerdict, ...]
    evaluations: int

    def as_lists(self) -> list[list[float | None]]:
        """The intervals as [lo, hi] lists (None: no end in the scanned range)."""
        return [iv.as_list() for iv in self.intervals]


# --- one size ------------------------------------------------------------------------------------------------


def _kind(problem: GraspProblem) -> str:
    return "radius" if problem.semi_axes is None else "scale"


def _low_point(problem: GraspProblem) -> float:
    tilt = 0.0 if problem.hand is None else problem.hand.tilt_deg
    return problem.shape.lowest_point(tilt)


def largest_size(problem: GraspProblem, height: str) -> float:
    """The supremum of the valid sizes: inf, or (``height="fixed"``) the size at which the object reaches the palm."""
    if height != "fixed" or problem.hand is None:
        return math.inf
    k = problem.hand.object_height / _low_point(problem)
    return k * problem.radius if problem.semi_axes is None else k


def problem_at_size(problem: GraspProblem, load: Load, size: float, *, height: str = "gap",
                    scale_load: bool = False) -> tuple[GraspProblem, Load]:
    """The problem and load with the object at size ``size``, everything else kept (module docstring).

    Parameters
    ----------
    problem : GraspProblem or Spec
        The configured problem (normalised: forces in F_nom).
    load : Load
        The configured load (α, F* = F/F_nom, M* = M/(r F_nom)).
    size : float
        s > 0: the radius of a circle (the hand's length unit) or the scale k of an ellipse's semi-axes.
    height : {"gap", "fixed"}
        Keep h − (lowest point of the object below its centre), or keep h.
    scale_load : bool
        Grow the load as a solid bar: F* = k², M* = M*₀ k² (k = s / r₀ for a circle); else F* = F*₀,
        M* = M*₀ / k (the moment M in N·m kept).

    Returns
    -------
    (GraspProblem, Load)

    Raises
    ------
    ModelError
        A size that is not a finite number > 0, an object that would reach the palm, or lengths beyond the
        model's ratios (:data:`~grasp2f.problem.LENGTH_RATIO_MAX`).
    """
    problem, load = as_problem(problem), check_load(load)
    height = check_choice(height, "height", HEIGHT_MODES)
    scale_load = check_bool(scale_load, "scale_load")
    size = check_real(size, "size", lo=0.0, lo_open=True)
    k = size / problem.radius if problem.semi_axes is None else size
    hand = problem.hand
    if hand is not None and height == "gap":
        low = _low_point(problem)
        hand = replace(hand, object_height=(hand.object_height - low) + low * k)
    if problem.semi_axes is None:
        new = GraspProblem(problem.radius * k, problem.friction, problem.crush, problem.torque, hand)
    else:
        ax, ay = problem.semi_axes
        new = GraspProblem.ellipse((ax * k, ay * k), problem.friction, problem.crush, problem.torque, hand)
    if scale_load:
        ld = Load(load.angle_deg, load.force * k * k, load.moment * k * k)
    else:
        ld = Load(load.angle_deg, load.force, load.moment / k)
    return new, ld


def _best_squeeze(A, B, squeeze_max: float):
    """max over λ' ∈ [0, λ'max] of min_k (A_k + B_k λ'), per θ: (value, λ', bound) with bound −1/0/+1 where
    the maximiser sits on λ' = 0, inside, on λ'max.

    The function is concave and piecewise linear, so its maximum is at λ' = 0, λ'max or where a rising
    line meets a falling one: every such crossing inside (0, λ'max) is a candidate, all θ at once (exact,
    as :func:`~grasp2f.optimize.optimize` maximises the disturbance radius).
    """
    n, K = A.shape
    i, j = np.triu_indices(K, 1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x = (A[:, j] - A[:, i]) / (B[:, i] - B[:, j])
        x = np.where(np.isfinite(x) & (x > 0) & (x < squeeze_max) & (B[:, i] * B[:, j] < 0), x, 0.0)
        cands = np.concatenate([np.zeros((n, 1)), np.full((n, 1), float(squeeze_max)), x], axis=-1)
        vals = np.min(A[:, None, :] + B[:, None, :] * cands[..., None], axis=-1)  # (n, candidates)
    vals = np.where(np.isnan(vals), -np.inf, vals)
    rows = np.arange(n)
    p = np.argmax(vals, axis=-1)
    lam = cands[rows, p]
    val = vals[rows, p]
    bound = np.where(lam <= 0.0, -1, np.where(lam >= squeeze_max, 1, 0))
    return val, lam, bound


def _v(problem: GraspProblem, load: Load, squeeze_max: float, theta_deg):
    """v(θ) of the module docstring at grasp angles θ (degrees): (v, λ', per-row values (N, rows), bound)."""
    th = np.deg2rad(np.asarray(theta_deg, float))
    mm = margin_model(problem, th)
    q0 = load_vector(0.0, load.angle_deg, load.force, load.moment)
    A, B = distance_lines(mm.coefficients, np.broadcast_to(q0, th.shape + (4,)))
    geom = mm.reach / problem.radius
    rho, lam, bound = _best_squeeze(A, B, squeeze_max)
    g = np.where(np.isnan(geom), np.inf, geom)  # nan: the finger cannot reach, which its reach row says (< 0)
    gmin = np.min(g, axis=-1, initial=np.inf)
    # a load row −inf is undefined (no pose: only the geometric rows count, the reach margin < 0) or, where
    # the pose exists, a row that fails for every load
    defined = np.all(A > -np.inf, axis=-1)
    v = np.where(defined, np.minimum(rho, gmin), np.where(gmin >= 0, -np.inf, gmin))
    rows = np.concatenate([A + B * lam[:, None], g], axis=-1)
    return v, lam, rows, bound


def _local_maxima(vals, k_max: int):
    """Indices of the grid-local maxima of ``vals`` (> −inf), best first; a plateau counts once, at its middle."""
    v = np.where(np.isnan(vals), -np.inf, vals)
    starts = np.concatenate([[0], np.nonzero(v[1:] != v[:-1])[0] + 1])
    stops = np.concatenate([starts[1:], [len(v)]]) - 1
    rv = v[starts]
    left = np.concatenate([[-np.inf], rv[:-1]])
    right = np.concatenate([rv[1:], [-np.inf]])
    keep = (rv > -np.inf) & (rv >= left) & (rv >= right)
    idx = (starts[keep] + stops[keep]) // 2
    return idx[np.argsort(-v[idx], kind="stable")][:k_max]


def size_verdict(problem: GraspProblem, load: Load, size: float, *, squeeze_max: float, height: str = "gap",
                 scale_load: bool = False, grid_points: int = 720, peaks: int = 6,
                 refine_iterations: int = 80) -> SizeVerdict:
    """Does some grasp hold with the object at size ``size``?  The best margin Φ(s) and its grasp.

    Parameters
    ----------
    problem, load, size, height, scale_load
        As :func:`problem_at_size`.
    squeeze_max : float
        λ'max ≥ 0, finite: the squeeze is searched in [0, λ'max] (F_nom units, the configured F_nom).
    grid_points : int
        θ grid cells over (0°, 180°), in [16, 10⁶] (default 720: 0.25°).  Each cell is assumed to hold
        at most one extremum of v (a peak narrower than a cell that no grid point sees is missed).
    peaks : int
        How many of the best grid-local maxima are refined, in [1, 1000].
    refine_iterations : int
        The θ refinement per peak in golden-section steps' worth, in [1, 1000]: each bracket of two cells
        refined to 0.618^n of its width (0.618^80 ≈ 2e-17; :func:`~grasp2f.roots.golden_width_min`).

    Returns
    -------
    SizeVerdict
    """
    problem, load = as_problem(problem), check_load(load)
    squeeze_max = check_real(squeeze_max, "squeeze_max", lo=0.0, finite=True)
    grid_points = check_count(grid_points, "grid_points", 16, 10**6)
    peaks = check_count(peaks, "peaks", 1, 1000)
    refine_iterations = check_count(refine_iterations, "refine_iterations", 1, 1000)
    return _verdict(problem, load, size, squeeze_max, height, scale_load, grid_points, peaks, refine_iterations)


def names_of(p: GraspProblem) -> list[str]:
    """The constraint names of ``p``'s rows, in row order (those of :func:`_v`'s ``rows``, geometric ones last)."""
    return [c.name for c in p.constraints]


def _witness(p, ld, squeeze_max: float, theta, names):
    """(v, θ, λ', values) at the first grid θ whose squeeze interval holds (certified), or None."""
    from .squeeze import squeeze_interval

    v, lam, rows, _ = _v(p, ld, squeeze_max, theta)
    for j in range(len(theta)):
        si = squeeze_interval(p, float(theta[j]), ld, squeeze_max=squeeze_max)
        if si.lo is None or si.hi is None:
            continue
        values: dict[str, float] = {}
        for name, x in zip(names, rows[j]):
            values[name] = min(values.get(name, math.inf), float(x))
        return float(v[j]), float(theta[j]), min(max(float(lam[j]), si.lo), si.hi), values
    return None


def _verdict(problem, load, size, squeeze_max, height, scale_load, grid_points, peaks, refine_iterations,
             decided_margin: float = math.inf):
    from .squeeze import squeeze_interval

    if size >= largest_size(problem, height):
        return SizeVerdict(size, False, -math.inf, None, None, {}, "the object would reach the palm")
    try:
        p, ld = problem_at_size(problem, load, size, height=height, scale_load=scale_load)
    except ModelError as exc:
        return SizeVerdict(size, False, -math.inf, None, None, {}, str(exc))
    theta = np.linspace(0.0, 180.0, grid_points + 1)[1:-1]
    vals = _v(p, ld, squeeze_max, theta)[0]
    idx = _local_maxima(vals, peaks)
    if not len(idx):  # v is −inf everywhere (no row defined): no grasp
        return SizeVerdict(size, False, -math.inf, None, None, {})
    if vals[idx[0]] >= decided_margin:  # clearly inside: the best grid point, if its squeeze interval holds
        found = _witness(p, ld, squeeze_max, theta[idx[:1]], names_of(p))
        if found is not None:
            return SizeVerdict(size, True, *found)
    lo = np.where(idx > 0, theta[np.maximum(idx - 1, 0)], THETA_LO)
    hi = np.where(idx < len(theta) - 1, theta[np.minimum(idx + 1, len(theta) - 1)], THETA_HI)
    a, b = golden_width_min(lambda x, _: -_v(p, ld, squeeze_max, x)[0], lo, hi, refine_iterations)
    cand = np.concatenate([0.5 * (a + b), a, b, theta[idx]])
    v, lam, rows, bound = _v(p, ld, squeeze_max, cand)
    order = np.argsort(-np.where(np.isnan(v), -np.inf, v), kind="stable")
    names = [c.name for c in p.constraints]
    witness = None
    for j in order:  # the best candidate whose squeeze interval (certified by the verdict) is not empty
        if not v[j] >= -1e-9:
            break
        si = squeeze_interval(p, float(cand[j]), ld, squeeze_max=squeeze_max)
        if si.lo is not None and si.hi is not None:
            witness = (j, min(max(float(lam[j]), si.lo), si.hi))
            break
    j = order[0] if witness is None else witness[0]
    squeeze = float(lam[j]) if witness is None else witness[1]
    values: dict[str, float] = {}
    for name, x in zip(names, rows[j]):
        values[name] = min(values.get(name, math.inf), float(x))
    if bound[j] < 0:
        values[_SQUEEZE_ZERO] = 0.0
    elif bound[j] > 0:
        values[_SQUEEZE_MAX] = 0.0
    return SizeVerdict(size, witness is not None, float(v[j]), float(cand[j]), squeeze, values)


# --- the sizes -----------------------------------------------------------------------------------------------

_ONE_MANY = {"friction": ("slips", "slip"), "unisense": ("lifts off", "lift off"),
             "crush": ("reaches its crush limit", "reach their crush limits")}


def _numbers(names, word: str) -> str:
    nums = sorted({n.rsplit(" ", 1)[-1] for n in names}, key=lambda t: int(t) if t.isdigit() else 0)
    return f"{word}{'s' if len(nums) > 1 else ''} {', '.join(nums)}"


def reason_text(side: str, binding, angle_deg: float | None, invalid: str = "") -> str:
    """The words for an end: "too large: finger 1 cannot reach and contacts 1, 2 slip at θ = 151.234°"."""
    head = "too large" if side == "hi" else "too small"
    if invalid:
        return f"{head}: {invalid}"
    groups: dict[str, list[str]] = {}
    for n in binding:
        if n in (_SQUEEZE_ZERO, _SQUEEZE_MAX):
            groups.setdefault(n, []).append(n)
            continue
        fam = n.split(" ", 1)[0]
        if n.startswith("clearance finger "):  # one finger's link or middle joint: grouped by the part
            key = "clearance finger " + n.split(" ", 3)[3]
            groups.setdefault(key, []).append(n.split(" ", 3)[2])
            continue
        groups.setdefault(n if fam == "clearance" else fam, []).append(n)
    parts: list[str] = []
    for key, ns in groups.items():
        fam = key.split(" ", 1)[0]
        many = len(ns) > 1
        if key == _SQUEEZE_ZERO:
            parts.append("even with no squeeze")
        elif key == _SQUEEZE_MAX:
            parts.append("the squeeze is at squeeze_max")
        elif fam in _ONE_MANY:
            parts.append(f"{_numbers(ns, 'contact')} {_ONE_MANY[fam][many]}")
        elif fam == "torque":
            parts.append(f"too heavy for {_numbers(ns, 'joint')}")
        elif fam == "reach":
            parts.append(f"{_numbers(ns, 'finger')} cannot reach")
        elif fam == "joint_limits":
            parts.append(f"{_numbers(ns, 'joint')} at {'their' if many else 'its'} travel limit")
        elif key.startswith("clearance fingers"):
            parts.append("fingers 1–2 collide")
        elif key.startswith("clearance finger "):
            part = key[len("clearance finger "):]
            who = f"finger{'s' if many else ''} {', '.join(sorted(set(ns)))}"
            if part == "palm" or part.startswith("palm joint") or part.endswith(" palm"):  # a joint or a disc
                parts.append(f"{who} {'reach' if many else 'reaches'} the palm")
            else:
                parts.append(f"{who} {part}{'s' if many else ''} {'hit' if many else 'hits'} the object")
        else:
            parts.append(f"{key} binds")
    parts = list(dict.fromkeys(parts))
    text = " and ".join(parts) if parts else "the last grasp fails"
    where = "" if angle_deg is None else f" at θ = {angle_deg:.3f}°"
    return f"{head}: {text}{where}"


def _refine(a: SizeVerdict, b: SizeVerdict, verdict: Callable[[float], SizeVerdict], rtol: float,
            max_steps: int) -> tuple[SizeVerdict, SizeVerdict]:
    """Shrink the bracket [a holds, b fails] by bisection in ln s until |ln(b/a)| ≤ rtol.

    Bisection on the verdict, not regula falsi on Φ: beyond an end Φ need not cross zero (it can stay a
    rounding below zero, at another θ, where rows meet at zero margin for every size), so only the sign is
    used.  Returns the final (holding, failing) pair; the holding side's grasp holds by the verdict.
    """
    for _ in range(max_steps):
        if abs(math.log(b.size / a.size)) <= rtol:
            break
        m = verdict(math.sqrt(a.size) * math.sqrt(b.size))
        if m.size in (a.size, b.size):
            break
        if m.holds:
            a = m
        else:
            b = m
    return a, b


def _binding(values: dict[str, float], atol: float) -> tuple[str, ...]:
    return tuple(n for n, x in values.items() if x <= atol)


def _failing(values: dict[str, float]) -> tuple[str, ...]:
    return tuple(n for n, x in values.items() if x < 0 and n not in (_SQUEEZE_ZERO, _SQUEEZE_MAX))


def fit_sizes(problem: GraspProblem, load: Load = NOMINAL_LOAD, *, squeeze_max: float, height: str = "gap",
              scale_load: bool = False, size_range: tuple[float, float] | None = None, samples: int = 73,
              rtol: float = 1e-9, max_bisections: int = 200, grid_points: int = 720, peaks: int = 6,
              scan_iterations: int = 30, refine_iterations: int = 64, recheck_margin: float = 1e-6,
              decided_margin: float = 1e-3, binding_atol: float = 1e-6, best_sizes: int = 3,
              index: str = "disturbance_radius", progress: Callable[[int, int], None] | None = None) -> FitResult:
    """The object sizes for which some grasp holds, as intervals with what binds at each end.

    Parameters
    ----------
    problem : GraspProblem or Spec
        The hand, the limits and the configured object (its shape; its size is what varies).
    load : Load
        The configured nominal load (F* = 1 in a config).
    squeeze_max : float
        λ'max ≥ 0, finite (a config's ``optimize.squeeze_max``), in the configured F_nom.
    height : {"gap", "fixed"}
        Keep the object's gap above the palm (default) or its centre's height h.
    scale_load : bool
        Grow the load with the cross-section (a solid bar): F ∝ s², M ∝ s³.
    size_range : (float, float), optional
        The scanned sizes [lo, hi], 0 < lo < hi (radius in the hand's length unit, or ellipse scale);
        default 10⁻³ to 10³ times the configured size, capped where the object reaches the palm
        (``height="fixed"``).
    samples : int
        Scan points, geometric over ``size_range``, in [2, 10⁵] (default 73: 12 a decade over six decades).
        A set narrower than the spacing can fall between two points and be missed.
    rtol : float
        Each end is refined until its bracket [s_in, s_out] has |ln(s_out/s_in)| ≤ rtol, in [1e-15, 1e-2]
        (default 1e-9), by bisection in ln s on the verdict.
    max_bisections : int
        Cap on bisection steps per end, in [1, 10⁴] (a scan cell of ratio R needs log2(ln R / rtol): 27 for
        12 samples a decade).
    grid_points, peaks
        The θ search at each size (:func:`size_verdict`).
    scan_iterations, refine_iterations : int
        That search's θ refinement in golden-section steps' worth (each bracket refined to 0.618^n of its
        width, :func:`~grasp2f.roots.golden_width_min`), each in [1, 1000]: first ``scan_iterations`` (default 30: θ to
        ≈ 3e-7° of the grid's 0.5° bracket, Φ to ≈ 1e-8), then, where no grasp holds and Φ > −``recheck_margin``
        (the coarse search could have missed a grasp), again with ``refine_iterations`` (default 64: ≈ 2e-14°).
    recheck_margin : float
        See above, in [0, 1] (default 1e-6).
    decided_margin : float
        A size whose best θ-grid point has v ≥ this (default 1e-3, in [0, ∞]) and a non-empty squeeze
        interval there (certified by the verdict) holds without the golden-section search: far from an
        end (where Φ → 0) the search cannot change the verdict, and the ends are refined where v is below
        it.  Its recorded margin is then that grid point's v (a lower bound of Φ).  ``inf``: search at every
        size.
    binding_atol : float
        A row binds at an end when its margin there (load rows: load-space distance in F_nom; geometric
        rows: length / r) is ≤ this, in [0, 1] (default 1e-6).
    best_sizes : int
        Sizes per interval at which the best grasp is reported (geometric, inside the interval), in [0, 100].
    index : str
        The quality index of those best grasps (:data:`grasp2f.optimize.INDICES`).
    progress : callable, optional
        ``progress(done, total)`` during the scan.

    Returns
    -------
    FitResult

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    The thesis hand as a solid bar (the load grows with the cross-section) is too large above
    r = 0.990403 (lengths in units of its links), where friction at both contacts needs more squeeze
    than the torque ratings of all four joints allow:

    >>> from grasp2f import fit_sizes, load_config
    >>> spec = load_config("configs/whalen1988.toml")
    >>> res = fit_sizes(spec.problem, spec.load, squeeze_max=spec.optimize_squeeze_max, scale_load=True,
    ...                 size_range=(0.98, 1.0), samples=2, best_sizes=0)
    >>> [[None if x is None else round(x, 6) for x in iv] for iv in res.as_lists()]
    [[None, 0.990403]]
    >>> res.intervals[0].hi.reason
    'too large: contacts 1, 2 slip and too heavy for joints 1, 2, 4, 5 at θ = 123.776°'
    """
    from .optimize import INDICES
    from .optimize import optimize as _optimize

    problem, load = as_problem(problem), check_load(load)
    squeeze_max = check_real(squeeze_max, "squeeze_max", lo=0.0, finite=True)
    height = check_choice(height, "height", HEIGHT_MODES)
    scale_load = check_bool(scale_load, "scale_load")
    samples = check_count(samples, "samples", 2, 10**5)
    rtol = check_real(rtol, "rtol", lo=1e-15, hi=1e-2)
    max_bisections = check_count(max_bisections, "max_bisections", 1, 10**4)
    grid_points = check_count(grid_points, "grid_points", 16, 10**6)
    peaks = check_count(peaks, "peaks", 1, 1000)
    scan_iterations = check_count(scan_iterations, "scan_iterations", 1, 1000)
    refine_iterations = check_count(refine_iterations, "refine_iterations", 1, 1000)
    recheck_margin = check_real(recheck_margin, "recheck_margin", lo=0.0, hi=1.0)
    decided_margin = check_real(decided_margin, "decided_margin", lo=0.0, finite=False)
    binding_atol = check_real(binding_atol, "binding_atol", lo=0.0, hi=1.0)
    best_sizes = check_count(best_sizes, "best_sizes", 0, 100)
    index = check_choice(index, "index", INDICES)
    progress = check_callable(progress, "progress")
    kind = _kind(problem)
    ref = problem.radius if kind == "radius" else 1.0
    top = largest_size(problem, height)
    if size_range is None:
        lo_s, hi_s = ref * 1e-3, min(ref * 1e3, top)
    else:
        if isinstance(size_range, str) or len(size_range) != 2:
            raise ModelError(f"size_range must be two sizes (lo, hi) (got {size_range!r})")
        lo_s = check_real(size_range[0], "size_range[0]", lo=0.0, lo_open=True, finite=True)
        hi_s = check_real(size_range[1], "size_range[1]", lo=0.0, lo_open=True, finite=True)
        if not lo_s < hi_s:
            raise ModelError(f"size_range must have lo < hi (got {lo_s!r}, {hi_s!r})")
        if lo_s >= top:
            raise ModelError(f"size_range[0] must be < {top!r}, where the object reaches the palm "
                             f"(height fixed; got {lo_s!r})")
        hi_s = min(hi_s, top)
    sizes = np.geomspace(lo_s, hi_s, samples)
    sizes[0], sizes[-1] = lo_s, hi_s
    count = [0]

    def verdict(s: float) -> SizeVerdict:
        # a size that holds is certified by its grasp; one that fails with Φ near zero is searched again with
        # the fine θ refinement, where the coarse search's error could decide the sign
        count[0] += 1
        v = _verdict(problem, load, float(s), squeeze_max, height, scale_load, grid_points, peaks, scan_iterations,
                     decided_margin)
        if v.holds or not v.margin > -recheck_margin:
            return v
        count[0] += 1
        return _verdict(problem, load, float(s), squeeze_max, height, scale_load, grid_points, peaks,
                        refine_iterations)

    fine = verdict

    scan: list[SizeVerdict] = []
    for k, s in enumerate(sizes):
        scan.append(verdict(float(s)))
        if progress is not None:
            progress(k + 1, samples)
    holds = [sv.holds for sv in scan]

    def end(i_in: int, i_out: int, side: str) -> FitEnd:
        a, b = _refine(scan[i_in], scan[i_out], fine, rtol, max_bisections)
        if a.margin >= decided_margin:  # decided on the grid: its grasp searched in full, for what binds there
            count[0] += 1
            full = _verdict(problem, load, a.size, squeeze_max, height, scale_load, grid_points, peaks,
                            refine_iterations)
            a = full if full.holds else a
        bind = _binding(a.values, binding_atol)
        return FitEnd(a.size, side, reason_text(side, bind, a.angle_deg, b.invalid), bind, _failing(b.values),
                      a.angle_deg, a.squeeze, b.size)

    intervals: list[FitInterval] = []
    k = 0
    while k < samples:
        if not holds[k]:
            k += 1
            continue
        j = k
        while j + 1 < samples and holds[j + 1]:
            j += 1
        lo_end = (FitEnd(None, "lo", f"no end found: holds down to the scan's smallest size {lo_s:.6g}",
                         angle_deg=scan[0].angle_deg, squeeze=scan[0].squeeze)
                  if k == 0 else end(k, k - 1, "lo"))
        hi_end = (FitEnd(None, "hi", f"no end found: holds up to the scan's largest size {hi_s:.6g}",
                         angle_deg=scan[-1].angle_deg, squeeze=scan[-1].squeeze)
                  if j == samples - 1 else end(j, j + 1, "hi"))
        intervals.append(FitInterval(lo_end, hi_end))
        k = j + 1
    best: list[FitGrasp] = []
    for iv in intervals:
        a = iv.lo.size if iv.lo.size is not None else lo_s
        b = iv.hi.size if iv.hi.size is not None else hi_s
        for n in range(best_sizes):
            s = a * (b / a) ** ((n + 0.5) / best_sizes)
            p, ld = problem_at_size(problem, load, s, height=height, scale_load=scale_load)
            o = _optimize(p, index, ld, squeeze_max=squeeze_max).best
            best.append(FitGrasp(float(s), None, None, None, ()) if o is None else
                        FitGrasp(float(s), o.angle_deg, o.squeeze, o.value, o.active))
    return FitResult(kind, ref, tuple(intervals), tuple(best), (float(lo_s), float(hi_s)), samples, height,
                     scale_load, float(squeeze_max), index, load, tuple(scan), count[0])

