"""Feasible grasp angles: the θ-ranges where each constraint holds (Ch. IV).

For a fixed squeeze λ' and load, the margins are smooth functions of θ with no
closed form once the inverse kinematics enters (torques), so the sets are found
by bracketed root refinement (:mod:`grasp2f.roots`) of the 2 sin θ-scaled
margins of :mod:`grasp2f.constraints` on the open domain θ ∈ (0°, 180°).
"""

from __future__ import annotations

__all__ = ["THETA_DOMAIN", "FeasibleResult", "feasible_angles", "feasible_angles_many"]

import math
from dataclasses import dataclass

import numpy as np

from .constraints import constraints_of, group_sets, margin_model
from .contact import load_vector
from .errors import ModelError
from .intervals import Interval, IntervalSet
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem
from .roots import superlevel_sets

THETA_DOMAIN = (0.0, 180.0)
"""The (open) grasp-angle domain in degrees; ends at 0/180 are limits."""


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
        Where each family alone holds (SPEC §6 ``constraints``).
    constraints : dict of str to IntervalSet
        Where each single constraint (e.g. ``"torque joint 1"``) holds.
    """

    squeeze: float
    load: Load
    feasible: IntervalSet
    families: dict
    constraints: dict


def feasible_angles(problem: GraspProblem, squeeze: float, load: Load = NOMINAL_LOAD, **options) -> FeasibleResult:
    """The grasp angles θ at which ``problem`` holds with squeeze λ'.

    Parameters
    ----------
    problem : GraspProblem or Spec
    squeeze : float
        λ' ≥ 0.
    load : Load
        External load (α, F*, M*); default the nominal load α = 180°, F* = 1.
    **options
        ``grid_points``, ``xtol_deg``, ``edge_deg``, ``tangency_atol``,
        ``merge_tol``: see :func:`feasible_angles_many`.

    Returns
    -------
    FeasibleResult
    """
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
) -> list:
    """θ-ranges for several squezes at once (one scan shares the kinematics).

    Parameters
    ----------
    problem : GraspProblem or Spec
    squeezes : sequence of float
        λ' values ≥ 0.
    load : Load
    grid_points : int
        Bracketing grid cells over (0°, 180°); a feature narrower than two
        cells with more than one extremum could be missed (default 3600).
    xtol_deg : float
        Root refinement tolerance in degrees (default 1e-11).
    edge_deg : float
        The open domain is searched on [edge, 180 − edge] (default 1e-9°); a
        set that holds at the edge is reported as reaching 0° or 180°.
    tangency_atol : float
        Scaled-margin magnitude at an extremum that counts as touching zero.
    merge_tol : float
        Relative tolerance for merging coincident ends (ties of bindings).

    Returns
    -------
    list of FeasibleResult
        One per squeeze, in order.
    """
    problem = as_problem(problem)
    squeezes = [float(s) for s in squeezes]
    for s in squeezes:
        if not (math.isfinite(s) and s >= 0):
            raise ModelError(f"squeeze must be a finite number ≥ 0 (got {s})")
    rows = constraints_of(problem)
    K = len(rows)
    q = np.stack([load_vector(s, load.angle_deg, load.force, load.moment) for s in squeezes])  # (S, 4)

    def f(x_deg):
        mm = margin_model(problem, np.deg2rad(x_deg))
        m = mm.scaled(q[:, None, :])  # (S, m, K)
        return np.moveaxis(m, 0, 1).reshape(len(x_deg), len(squeezes) * K)

    lo, hi = THETA_DOMAIN[0] + edge_deg, THETA_DOMAIN[1] - edge_deg
    pieces = superlevel_sets(
        f, lo, hi, K * len(squeezes), grid_points=grid_points, xtol=xtol_deg, tangency_atol=tangency_atol
    )
    out = []
    for n, lam in enumerate(squeezes):
        sets = []
        for row, ps in zip(rows, pieces[n * K:(n + 1) * K]):
            # a torque or clearance row ends where its finger stops reaching: reach binds there
            def label(root, nan, row=row):
                return (row.undefined_binding if nan else (row.name,)) if root else ()

            ivs = [
                Interval(
                    p.lo if p.lo_root else THETA_DOMAIN[0],
                    p.hi if p.hi_root else THETA_DOMAIN[1],
                    label(p.lo_root, p.lo_nan),
                    label(p.hi_root, p.hi_nan),
                )
                for p in ps
            ]
            sets.append(IntervalSet.from_intervals(ivs, THETA_DOMAIN, merge_tol))
        by_name, by_family, combined = group_sets(rows, sets, THETA_DOMAIN, merge_tol)
        out.append(FeasibleResult(lam, load, combined, by_family, by_name))
    return out
