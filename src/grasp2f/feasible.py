"""Feasible grasp angles: the θ-ranges where each constraint holds (Ch. IV).

For a fixed squeeze λ' and load, the margins are smooth functions of θ with no
closed form once the inverse kinematics enters (torques), so the sets are found
by bracketed root refinement (:mod:`grasp2f.roots`) of the 2 sin θ-scaled
margins of :mod:`grasp2f.constraints` on the open domain θ ∈ (0°, 180°).
"""

from __future__ import annotations

__all__ = ["THETA_DOMAIN", "SCAN_BUDGET", "FeasibleResult", "feasible_angles", "feasible_angles_many"]

import math
from dataclasses import dataclass

import numpy as np

from .checks import THETA_EDGE_DEG, check_count, check_real, check_rtol, check_squeeze, check_squeezes
from .constraints import constraints_of, group_sets, margin_model
from .errors import ModelError
from .intervals import Interval, IntervalSet
from .model.grasp import load_vector
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem, check_load
from .roots import superlevel_sets

EDGE_MAX_DEG = 1e-3
"""Largest ``edge_deg``: a set that holds at the edge is reported as reaching 0°/180°, so the edge is the
error of such an end; beyond a thousandth of a degree that report would be a visible misstatement."""

OPTIONS = ("grid_points", "xtol_deg", "edge_deg", "tangency_atol", "merge_tol", "scan_budget", "block_elements",
           "block_points")
"""The keywords of :func:`feasible_angles_many` that :func:`feasible_angles` passes on."""

THETA_DOMAIN = (0.0, 180.0)
"""The (open) grasp-angle domain in degrees; ends at 0/180 are limits."""

SCAN_BUDGET = 10**7
"""Default largest ``grid_points × len(squeezes)`` of :func:`feasible_angles_many`."""

CERTIFY_SQUEEZES = 32
"""Squeezes whose raw sets :func:`feasible_angles_many` assembles and certifies together: enough to batch the
verdict's evaluations, few enough that the working memory does not grow with the number of squeezes."""


@dataclass(frozen=True)
class FeasibleResult:
    """θ-ranges of one squeeze, in degrees.

    Attributes
    ----------
    squeeze : float
        λ'.
    load : Load
        The load analysed (normally the nominal load).
    feasible : IntervalSet
        Where every constraint holds; each end names the binding constraint(s),
        an empty binding marks the singular domain end (0° or 180°, excluded).
    families : dict of str to IntervalSet
        Where each family alone holds (the ``constraints`` key of the JSON output).
    constraints : dict of str to IntervalSet
        Where each single constraint (e.g. ``"torque joint 1"``) holds.
    """

    squeeze: float
    load: Load
    feasible: IntervalSet
    families: dict[str, IntervalSet]
    constraints: dict[str, IntervalSet]


def feasible_angles(problem: GraspProblem, squeeze: float, load: Load = NOMINAL_LOAD, **options) -> FeasibleResult:
    """The grasp angles θ at which ``problem`` holds with squeeze λ'.

    Parameters
    ----------
    problem : GraspProblem or Spec
    squeeze : float
        λ' ≥ 0, finite.
    load : Load
        External load (α, F*, M*); default the nominal load α = 180°, F* = 1.
    **options
        ``grid_points``, ``xtol_deg``, ``edge_deg``, ``tangency_atol``,
        ``merge_tol``, ``scan_budget``, ``block_elements``, ``block_points``: see :func:`feasible_angles_many`.

    Returns
    -------
    FeasibleResult

    Raises
    ------
    ModelError
        Any argument outside its range (named in the message), or an unknown option.

    Examples
    --------
    The thesis's Table 4.1 at λ' = 1: θ from 90° (torque joints 1 and 4 bind)
    to 90° + arctan ½ + 45° (friction binds):

    >>> from grasp2f import feasible_angles, load_config
    >>> res = feasible_angles(load_config("configs/whalen1988.toml"), 1.0)
    >>> [[round(lo, 6), round(hi, 6)] for lo, hi in res.feasible.as_lists()]
    [[90.0, 161.565051]]
    >>> res.feasible.intervals[0].lo_binding
    ('torque joint 1', 'torque joint 4')
    """
    squeeze = check_squeeze(squeeze)
    unknown = [k for k in options if k not in OPTIONS]
    if unknown:
        raise ModelError(f"{unknown[0]}: unknown option of feasible_angles; use one of {', '.join(OPTIONS)}")
    return feasible_angles_many(problem, [squeeze], load, **options)[0]


def feasible_angles_many(
    problem: GraspProblem,
    squeezes,
    load: Load = NOMINAL_LOAD,
    *,
    grid_points: int = 3600,
    xtol_deg: float = 1e-11,
    edge_deg: float = 1e-9,
    tangency_atol: float = 1e-13,
    merge_tol: float = 1e-9,
    scan_budget: int = SCAN_BUDGET,
    block_elements: int = 2**16,
    block_points: int = 4096,
) -> list[FeasibleResult]:
    """θ-ranges for several squeezes at once (one scan shares the kinematics).

    Parameters
    ----------
    problem : GraspProblem or Spec
    squeezes : sequence of float
        λ' values, each finite and ≥ 0 (a 1-D sequence, not a string).
    load : Load
    grid_points : int
        Bracketing grid cells over (0°, 180°), an integer ≥ 1; a feature
        narrower than two cells with more than one extremum could be missed
        (default 3600).
    xtol_deg : float
        Root refinement tolerance in degrees, in (0, 1] (default 1e-11).
    edge_deg : float
        The open domain is searched on [edge, 180 − edge], edge in
        [:data:`~grasp2f.problem.THETA_EDGE_DEG`, :data:`EDGE_MAX_DEG`] =
        [1e-9°, 1e-3°] (default 1e-9°); a set that holds at the edge is
        reported as reaching 0° or 180°.
    tangency_atol : float
        Scaled-margin magnitude at an extremum that counts as touching zero,
        in [0, 1e-3] (the scaled margins are of order 1; default 1e-13).
    merge_tol : float
        Relative tolerance for merging coincident ends (ties of bindings), in
        [0, 1) (default 1e-9).
    scan_budget : int
        Largest ``grid_points × len(squeezes)`` accepted, an integer ≥ 1
        (default :data:`SCAN_BUDGET`).  The grid scan costs time linear in
        that product (all constraint rows of every squeeze at every grid
        point); beyond the budget a :class:`~grasp2f.errors.ModelError` names
        both numbers instead of running for minutes.
    block_elements, block_points : int
        Memory blocking of :func:`grasp2f.roots.superlevel_sets`, integers
        ≥ 1: values per grid-scan block and points per refinement batch.
        Peak memory is bounded by these, independent of ``grid_points`` and
        the number of squeezes; the answer does not depend on them.

    Returns
    -------
    list of FeasibleResult
        One per squeeze, in order.

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    >>> from grasp2f import feasible_angles_many, load_config
    >>> spec = load_config("configs/whalen1988.toml")
    >>> [[[round(x, 3) for x in iv] for iv in r.feasible.as_lists()]
    ...  for r in feasible_angles_many(spec.problem, [0.0, 1.0, 5.0])]
    [[[135.0, 163.74]], [[90.0, 161.565]], []]

    Notes
    -----
    The margin model at a set of θ (coefficients of shape (m, K, 5)) is shared
    by all squeezes: the grid scan builds it once per block of grid points and
    applies the squeezes block by block; after the scan every evaluation is
    one (θ, squeeze, row) triple, so root refinement costs O(K) per bracket and
    step, and the whole computation is linear in the number of squeezes.
    """
    problem = as_problem(problem)
    squeezes = check_squeezes(squeezes)
    load = check_load(load)
    xtol_deg = check_real(xtol_deg, "xtol_deg", lo=0.0, hi=1.0, lo_open=True)
    edge_deg = check_real(edge_deg, "edge_deg", lo=THETA_EDGE_DEG, hi=EDGE_MAX_DEG)
    tangency_atol = check_real(tangency_atol, "tangency_atol", lo=0.0, hi=1e-3)
    merge_tol = check_rtol(merge_tol, "merge_tol")
    scan_budget = check_count(scan_budget, "scan_budget")
    block_elements, block_points = check_count(block_elements, "block_elements"), check_count(block_points,
                                                                                              "block_points")
    squeezes, cells = _check(squeezes, grid_points, scan_budget)
    if not squeezes:
        return []
    rows = constraints_of(problem)
    q = np.stack([load_vector(s, load.angle_deg, load.force, load.moment) for s in squeezes])  # (S, 4)
    scan, at = _margin_columns(problem, q, len(rows))
    lo, hi = THETA_DOMAIN[0] + edge_deg, THETA_DOMAIN[1] - edge_deg
    pieces = superlevel_sets(
        scan, at, lo, hi, len(rows) * len(squeezes), grid_points=cells, xtol=xtol_deg, tangency_atol=tangency_atol,
        block_elements=block_elements, block_points=block_points, column_group=len(rows),
    )
    K, out = len(rows), []
    for s0 in range(0, len(squeezes), CERTIFY_SQUEEZES):  # raw sets of a few squeezes at a time: flat memory
        s1 = min(s0 + CERTIFY_SQUEEZES, len(squeezes))
        raw = [_assemble(rows, pieces[n * K:(n + 1) * K], merge_tol) for n in range(s0, s1)]
        pieces[s0 * K:s1 * K] = [[] for _ in range((s1 - s0) * K)]
        out += _certified(problem, rows, raw, squeezes[s0:s1], load, max(edge_deg, THETA_EDGE_DEG), merge_tol)
    return out


def _check(squeezes, grid_points, scan_budget: int) -> tuple[list[float], int]:
    """Validate the squeezes and the grid (one place); returns (λ' list, grid cells)."""
    out = [float(s) for s in squeezes]
    for s in out:
        if not (math.isfinite(s) and s >= 0):
            raise ModelError(f"squeeze must be a finite number ≥ 0 (got {s})")
    cells = check_count(grid_points, "grid_points")
    if cells * len(out) > scan_budget:
        raise ModelError(
            f"grid_points × squeezes = {cells} × {len(out)} = {cells * len(out)} exceeds scan_budget = "
            f"{scan_budget}; use fewer grid points or fewer squeezes"
        )
    return out, cells


def _margin_columns(problem: GraspProblem, q: np.ndarray, K: int):
    """The two evaluators :func:`~grasp2f.roots.superlevel_sets` needs; columns are (squeeze, row).

    ``scan(x)`` builds the margin model at grid points x once, shared by every
    squeeze, and returns ``block(c0, c1)`` giving columns c0…c1−1; ``at(x,
    cols)`` gives one value per point: column cols[i] at θ = x[i].
    """

    def scan(x_deg):
        mm = margin_model(problem, np.deg2rad(x_deg))

        def block(c0, c1):
            s0, s1 = c0 // K, -(-c1 // K)
            m = mm.scaled(q[s0:s1, None, :])  # (s1 − s0, m, K)
            m = np.moveaxis(m, 0, 1).reshape(len(x_deg), (s1 - s0) * K)
            return m[:, c0 - s0 * K:c1 - s0 * K]

        return block

    def at(x_deg, cols):
        s, k = np.divmod(cols, K)
        m = margin_model(problem, np.deg2rad(x_deg)).scaled(q[s])  # (m, K)
        return m[np.arange(len(x_deg)), k]

    return scan, at


def _assemble(rows, pieces, merge_tol: float) -> dict:
    """Per-row pieces → labelled interval sets, one per constraint name."""
    reach_ends: dict[str, list[float]] = {}  # each finger's reach row: the θ where its pieces end
    for row, ps in zip(rows, pieces):
        if row.family == "reach":
            reach_ends.setdefault(row.name, []).extend(
                x for p in ps for x, r in ((p.lo, p.lo_root), (p.hi, p.hi_root)) if r)  # a finger has two rows

    def unreached(names: tuple[str, ...], x: float) -> tuple[str, ...]:
        """Of a row's fingers' reach rows, those that end at x (a pair row: the finger that stops reaching)."""
        tol = merge_tol * max(1.0, abs(x))
        hit = tuple(n for n in names if any(abs(e - x) <= tol for e in reach_ends.get(n, ())))
        return hit or names

    sets = []
    for row, ps in zip(rows, pieces):
        # a torque or clearance row ends where its finger stops reaching: reach binds there
        def label(root, nan, x, row=row):
            return (unreached(row.undefined_binding, x) if nan else (row.name,)) if root else ()

        ivs = [
            Interval(
                p.lo if p.lo_root else THETA_DOMAIN[0],
                p.hi if p.hi_root else THETA_DOMAIN[1],
                label(p.lo_root, p.lo_nan, p.lo),
                label(p.hi_root, p.hi_nan, p.hi),
            )
            for p in ps
        ]
        sets.append(IntervalSet.from_intervals(ivs, THETA_DOMAIN, merge_tol))
    return group_sets(rows, sets, THETA_DOMAIN, merge_tol)[0]


def _certified(problem: GraspProblem, rows, raw: list[dict], squeezes: list[float], load: Load, edge: float,
               merge_tol: float) -> list[FeasibleResult]:
    """Every set checked at its ends by :func:`~grasp2f.evaluate`'s verdict (:func:`~grasp2f.certify.certify_groups`).

    A set that reaches the open domain's end (reported as 0° or 180°) is
    checked at the search edge.
    """
    from .certify import certify_groups
    from .evaluate import evaluate

    lam = np.asarray(squeezes, float)

    def margins_ok(group, pts):
        ev = evaluate(problem, pts, lam[group], load.angle_deg, load.force, load.moment)
        with np.errstate(invalid="ignore"):
            return ev.margins >= 0.0

    def checked_at(x: float) -> float:
        return edge if x == THETA_DOMAIN[0] else 180.0 - edge if x == THETA_DOMAIN[1] else x

    out = certify_groups(raw, rows, margins_ok, THETA_DOMAIN, merge_tol, checked_at=checked_at)
    return [FeasibleResult(s, load, combined, fams, names) for s, (names, fams, combined) in zip(squeezes, out)]
