"""Grasp quality indices: force closure, exact ε (L1), disturbance radius.

* ``force_closure`` — Nguyen's test for two contacts with friction: the chord
  between the contacts lies strictly inside both friction cones.  On a circle
  the chord makes the angle |90° − θ| with each contact normal, so force
  closure ⟺ |90° − θ| < arctan μ_i for both i (thesis Eq. 3.13).
* ``epsilon_l1`` — the Ferrari–Canny L1 quality (as GraspIt! and Dex-Net
  compute it) in closed form: each planar friction cone has two edges, so the
  grasp wrench space is the convex hull of four wrenches (f_x, f_y, m/r) of
  unit contact force; ε is the distance from the origin to the hull's
  boundary, 0 unless the origin is strictly inside.  With four points the
  hull is a tetrahedron: ε is the smallest distance from the origin to its
  four face planes.
* ``epsilon_linf`` — the Ferrari–Canny L∞ quality (GraspIt!'s "epsilon" with
  each contact force bounded by 1 on its own): the grasp wrench space is the
  Minkowski sum of the two contacts' sets conv{0, edge⁺, edge⁻}, the convex
  hull of nine wrenches; ε∞ is the distance from the origin to its boundary
  (found exactly: every supporting plane through three of the nine points).
* ``gws_volume`` — the volume of the L1 grasp wrench space (Dex-Net's
  ``wrench_volume``; "area × moment" of the planar GWS), the tetrahedron of the
  four edge wrenches.
* ``min_singular``, ``grasp_isotropy`` — the least singular value of the
  grasp matrix G (3 × 4: unit normal and tangential wrenches of each contact)
  and σ_min/σ_max (Dex-Net's ``min_singular`` and ``grasp_isotropy``).
* ``least_friction_closure`` — the least friction coefficient at which the
  grasp is force closure (graspnetAPI's score, read off six μ values there;
  exact here): μ > tan|90° − θ| at both contacts, for any object symmetric
  about y_o (the chord between the contacts is x_o), so the infimum is
  tan|90° − θ| (force closure needs μ strictly above it).

Torque scaling: every wrench is (f_x, f_y, m/r) with unit contact force and r
the object's reference length (the radius, or √(a_x a_y) for an ellipse) —
as Dex-Net divides moments by a characteristic length of the object; GraspIt!
uses the object's maximum radius instead, so its ε differs by that ratio on
the moment axis.

* ``disturbance_radius`` — task-oriented: the radius of the largest ball of
  loads (L_x, L_y, M*) about the nominal load that the grasp withstands at
  fixed λ' — min over constraint rows of margin / ‖∂margin/∂load‖ (exact:
  every row is affine in the load).  Negative when the nominal load fails.
"""

from __future__ import annotations

__all__ = ["force_closure", "edge_wrenches", "epsilon_l1", "epsilon_linf", "gws_volume", "grasp_matrix_svd",
           "min_singular", "grasp_isotropy", "least_friction_closure", "distance_lines", "load_distances",
           "disturbance_radius", "GraspQuality", "grasp_quality"]

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .checks import (
    as_real_array,
    check_broadcast,
    check_grasp_angle,
    check_load_arrays,
    check_real,
    check_rtol,
    check_squeeze,
    check_theta,
)
from .constraints import margin_model
from .model.grasp import frames_of, load_vector
from .problem import GraspProblem, as_problem


def force_closure(problem: GraspProblem, angle_deg) -> np.ndarray:
    """Nguyen's two-contact force-closure test, Eq. (3.13); shape of θ.

    ``problem`` is a GraspProblem or a Spec; ``angle_deg`` (array_like) θ in
    degrees, each in [1e-9°, 180° − 1e-9°].  Raises :class:`~grasp2f.ModelError`
    otherwise.
    """
    problem = as_problem(problem)
    th = check_grasp_angle(angle_deg)
    off = np.abs(90.0 - th)
    lim = np.degrees(np.arctan(np.asarray(problem.friction)))
    return (off < lim[0]) & (off < lim[1])


def edge_wrenches(problem: GraspProblem, angle_deg) -> np.ndarray:
    """The four friction-cone edge wrenches (f_x, f_y, m/r), unit force.

    The contact points and frames are the model's (:mod:`grasp2f.model.shape`,
    :func:`~grasp2f.model.grasp.frames_of`) in the object frame (ψ = 0).

    Returns
    -------
    ndarray, shape (..., 4, 3)
        Contact 1 edges (n ± μ t)/√(1+μ²), then contact 2, object frame.
    """
    t = np.deg2rad(np.asarray(angle_deg, float))
    s, c = np.sin(t), np.cos(t)
    shape = problem.shape
    x1, y1, x2, y2 = shape.contact_offsets(s, c, s, c)
    r = shape.reference_length
    p = [np.stack([x1, y1], -1) / r, np.stack([x2, y2], -1) / r]  # contact points / r
    n, tt = frames_of(s, c, s, c)
    out = []
    for i in range(2):
        mu = problem.friction[i]
        for sign in (1.0, -1.0):
            f = (n[..., i, :] + sign * mu * tt[..., i, :]) / np.sqrt(1.0 + mu * mu)
            m = p[i][..., 0] * f[..., 1] - p[i][..., 1] * f[..., 0]
            out.append(np.concatenate([f, m[..., None]], -1))
    return np.stack(out, -2)


def epsilon_l1(problem: GraspProblem, angle_deg, *, flat_tol: float = 1e-12) -> np.ndarray:
    """Exact L1 grasp quality ε, shape of θ (0 without force closure).

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg : array_like
        θ in degrees, each in [1e-9°, 180° − 1e-9°].
    flat_tol : float
        Tetrahedron volume (relative) below which the hull is flat, ε = 0; in [0, 1).
    """
    problem, flat_tol = as_problem(problem), check_rtol(flat_tol, "flat_tol")
    angle_deg = check_grasp_angle(angle_deg)
    w = edge_wrenches(problem, angle_deg)  # (..., 4, 3)
    dists = []
    inside = np.ones(w.shape[:-2], bool)
    vol = np.abs(np.einsum("...i,...i->...", np.cross(w[..., 1, :] - w[..., 0, :], w[..., 2, :] - w[..., 0, :]),
                           w[..., 3, :] - w[..., 0, :]))
    for face in combinations(range(4), 3):
        other = ({0, 1, 2, 3} - set(face)).pop()
        a, b, c = (w[..., k, :] for k in face)
        nrm = np.cross(b - a, c - a)
        norm = np.linalg.norm(nrm, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            nh = nrm / norm[..., None]
        off = np.einsum("...i,...i->...", nh, a)  # plane: nh·x = off
        side = np.einsum("...i,...i->...", nh, w[..., other, :]) - off
        # orient outward: the opposite vertex is on the inner side
        sgn = np.where(side < 0, 1.0, -1.0)
        d = sgn * off  # outward normal: origin inside ⟺ d > 0 for every face
        inside &= d > 0
        dists.append(d)
    eps = np.min(np.stack(dists, -1), axis=-1)
    # the origin is strictly inside exactly when Nguyen's test passes; using the
    # analytic test makes ε exactly 0 on the boundary instead of a rounding residue
    ok = inside & (vol > flat_tol) & np.isfinite(eps) & force_closure(problem, angle_deg)
    return np.where(ok, eps, 0.0)


def epsilon_linf(problem: GraspProblem, angle_deg, *, flat_tol: float = 1e-12) -> np.ndarray:
    """Exact L∞ grasp quality ε∞ (each contact force ≤ 1 on its own), shape of θ; 0 without force closure.

    The grasp wrench space is {w1 + w2 : w_i ∈ conv(0, e_i⁺, e_i⁻)}, the
    convex hull of the nine sums of one point per contact (:func:`edge_wrenches`
    in (f_x, f_y, m/r)); ε∞ is the distance from the origin to its boundary,
    the least distance to a supporting plane through three of the nine points.
    It is at least :func:`epsilon_l1` (the L1 hull lies inside).

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg : array_like
        θ in degrees, each in [1e-9°, 180° − 1e-9°].
    flat_tol : float
        Relative tolerance, in [0, 1): a triple whose plane normal is shorter
        than this (relative) spans no plane; a point within it of a plane lies
        on it.
    """
    problem, flat_tol = as_problem(problem), check_rtol(flat_tol, "flat_tol")
    angle_deg = check_grasp_angle(angle_deg)
    w = edge_wrenches(problem, angle_deg)  # (..., 4, 3)
    zero = np.zeros_like(w[..., :1, :])
    c1, c2 = np.concatenate([zero, w[..., 0:2, :]], -2), np.concatenate([zero, w[..., 2:4, :]], -2)
    pts = (c1[..., :, None, :] + c2[..., None, :, :]).reshape(w.shape[:-2] + (9, 3))  # (..., 9, 3)
    scale = np.max(np.linalg.norm(pts, axis=-1), axis=-1)  # (...)
    best = np.full(w.shape[:-2], np.inf)
    for i, j, k in combinations(range(9), 3):
        nrm = np.cross(pts[..., j, :] - pts[..., i, :], pts[..., k, :] - pts[..., i, :])
        norm = np.linalg.norm(nrm, axis=-1)
        plane = norm > flat_tol * scale * scale
        with np.errstate(divide="ignore", invalid="ignore"):
            nh = nrm / norm[..., None]
        off = np.einsum("...i,...i->...", nh, pts[..., i, :])
        side = np.einsum("...pi,...i->...p", pts, nh) - off[..., None]  # (..., 9)
        tol = flat_tol * scale[..., None]
        below, above = np.all(side <= tol, -1), np.all(side >= -tol, -1)
        d = np.where(below, off, np.where(above, -off, np.nan))  # > 0: the origin on the hull's side
        best = np.where(plane & (below | above) & (d < best), d, best)
    ok = np.isfinite(best) & (best > 0) & force_closure(problem, angle_deg)
    return np.where(ok, best, 0.0)


def gws_volume(problem: GraspProblem, angle_deg) -> np.ndarray:
    """Volume of the L1 grasp wrench space in (f_x, f_y, m/r), shape of θ.

    The tetrahedron of the four :func:`edge_wrenches`: |det(e2 − e1, e3 − e1,
    e4 − e1)| / 6 (Dex-Net's ``wrench_volume`` of the planar grasp; 0 for a
    flat hull).  ``angle_deg`` in [1e-9°, 180° − 1e-9°].
    """
    problem = as_problem(problem)
    w = edge_wrenches(problem, check_grasp_angle(angle_deg))
    d = w[..., 1:, :] - w[..., :1, :]
    return np.abs(np.linalg.det(d)) / 6.0


def grasp_matrix_svd(problem: GraspProblem, angle_deg) -> np.ndarray:
    """Singular values of the grasp matrix G (3 × 4), largest first: shape θ + (3,).

    G's columns are the unit normal and tangential wrenches (f_x, f_y, m/r)
    of contact 1 then contact 2: :func:`grasp2f.grasp_matrix` of the shape,
    Eq. (3.18) with the moment row divided by the reference length r.  ``angle_deg`` in
    [1e-9°, 180° − 1e-9°].
    """
    from .model.grasp import grasp_matrix

    problem = as_problem(problem)
    G = grasp_matrix(np.deg2rad(check_grasp_angle(angle_deg)), shape=problem.shape)  # (..., 3, 4), moment row / r
    return np.linalg.svd(G, compute_uv=False)


def min_singular(problem: GraspProblem, angle_deg) -> np.ndarray:
    """Least singular value of the grasp matrix (:func:`grasp_matrix_svd`), shape of θ (Dex-Net's ``min_singular``)."""
    return grasp_matrix_svd(problem, angle_deg)[..., -1]


def grasp_isotropy(problem: GraspProblem, angle_deg) -> np.ndarray:
    """σ_min / σ_max of the grasp matrix (:func:`grasp_matrix_svd`), in [0, 1], shape of θ (Dex-Net's
    ``grasp_isotropy``)."""
    sv = grasp_matrix_svd(problem, angle_deg)
    return sv[..., -1] / sv[..., 0]


def least_friction_closure(problem: GraspProblem, angle_deg) -> np.ndarray:
    """The least friction coefficient μ (common to both contacts) at which the grasp is force closure.

    Force closure of two contacts ⟺ the chord between them lies strictly
    inside both friction cones, Eq. (3.13); the chord is x_o and the normals
    make the angle |90° − θ| with it (any object symmetric about y_o), so
    the grasp is force closure exactly for μ > tan|90° − θ|.  The value
    returned is the least float μ at which :func:`force_closure` holds (its
    test in floats: just above tan|90° − θ|; the least positive float at
    θ = 90°, where any friction closes), found exactly by bisection on the
    floats' bit patterns between tan|90° − θ| / 2 and 2 tan|90° − θ| (64
    halvings at most: every float is reached).  Shape of θ; ``angle_deg`` in
    [1e-9°, 180° − 1e-9°].  (graspnetAPI scores a grasp by the least of
    μ ∈ {0.2, 0.4, …, 1.2} at which it is force closure.)
    """
    as_problem(problem)
    th = np.asarray(check_grasp_angle(angle_deg), float)
    off = np.abs(90.0 - th)
    mu = np.tan(np.deg2rad(off))

    def closes(m):
        return off < np.degrees(np.arctan(m))

    lo = np.asarray(0.5 * mu, float).view(np.int64)  # fails (arctan(μ/2) < |90° − θ|, or μ = 0)
    hi = np.asarray(np.maximum(2.0 * mu, 1e-300), float).view(np.int64)  # closes
    for _ in range(64):
        if not np.any(hi - lo > 1):
            break
        mid = lo + (hi - lo) // 2
        ok = closes(mid.view(float))
        hi, lo = np.where(ok, mid, hi), np.where(ok, lo, mid)
    return hi.view(float)


def distance_lines(coef, q0) -> tuple[np.ndarray, np.ndarray]:
    """Each row's signed load-space distance as a line in λ': distance_k = A_k + B_k λ'.

    Parameters
    ----------
    coef : ndarray, shape (..., K, 5)
        :attr:`~grasp2f.constraints.MarginModel.coefficients` over (1, λ', L_x, L_y, M*).
    q0 : ndarray, shape (..., 4)
        The load vector at λ' = 0, (0, L_x, L_y, M*).

    Returns
    -------
    (A, B) : ndarray, each shape (..., K)
        margin_k / ‖∂margin_k/∂(L_x, L_y, M*)‖ = A_k + B_k λ'; a load-independent
        row is ±inf (+ where it holds) with B = 0; an undefined row −inf.
    """
    q1 = np.concatenate([np.ones(np.shape(q0)[:-1] + (1,)), q0], -1)
    a = (coef @ q1[..., :, None])[..., 0]  # at λ' = 0
    b = coef[..., 1]
    g = np.linalg.norm(coef[..., 2:], axis=-1)
    ok_g = g > 1e-12 * np.max(np.abs(coef), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        A = np.where(ok_g, a / g, np.where(a >= 0, np.inf, -np.inf))
        B = np.where(ok_g, b / g, 0.0)
    return np.where(np.isnan(A), -np.inf, A), np.where(np.isnan(B), 0.0, B)


def load_distances(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0):
    """Signed distance of the nominal load to each row's boundary in load space.

    Returns
    -------
    (distances, reach_ok) : ndarray (..., n_load), ndarray of bool (...)
        margin_k / ‖∂margin_k/∂(L_x, L_y, M*)‖ (:func:`distance_lines` at λ');
        ±inf for load-independent rows (+ if holding), −inf for undefined rows.
    """
    shape = np.broadcast_shapes(*(np.shape(v) for v in (angle_deg, squeeze, load_angle_deg, force, moment)))
    th = np.deg2rad(np.broadcast_to(np.asarray(angle_deg, float), shape))
    mm = margin_model(problem, th)
    q0 = np.broadcast_to(load_vector(0.0, load_angle_deg, force, moment), shape + (4,))
    A, B = distance_lines(mm.coefficients, q0)
    lam = np.broadcast_to(np.asarray(squeeze, float), shape)[..., None]
    with np.errstate(invalid="ignore"):
        ratio = np.where(np.isinf(A), A, A + B * lam)
    reach_ok = np.broadcast_to(mm.geometry_ok(), shape)  # reach and clearance
    return ratio, reach_ok


def disturbance_radius(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0):
    """Largest ball of loads about the nominal one that the grasp withstands.

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg, squeeze, load_angle_deg, force, moment : array_like
        θ in [1e-9°, 180° − 1e-9°], λ' ≥ 0, and the nominal load (α, F* ≥ 0,
        M*), all finite; broadcast together.

    Returns
    -------
    (radius, row) : ndarray, ndarray of int
        Radius in the load space (L_x, L_y, M*) (units of F_nom, M* for the
        moment axis), −inf where a finger cannot reach or a load-independent
        row fails; ``row`` indexes the load rows of
        :func:`~grasp2f.constraints_of` (−1 for reach).

    Raises
    ------
    ModelError
        An argument outside its range or shapes that do not broadcast, named in the message.
    """
    problem, angle_deg = as_problem(problem), check_grasp_angle(angle_deg)
    squeeze = as_real_array(squeeze, "squeeze", lo=0.0)
    load_angle_deg, force, moment = check_load_arrays(load_angle_deg, force, moment)
    check_broadcast(angle_deg=angle_deg, squeeze=squeeze, load_angle_deg=load_angle_deg, force=force, moment=moment)
    ratio, reach_ok = load_distances(problem, angle_deg, squeeze, load_angle_deg, force, moment)
    k = np.argmin(ratio, axis=-1)
    r = np.take_along_axis(ratio, k[..., None], -1)[..., 0]
    return np.where(reach_ok, r, -np.inf), np.where(reach_ok, k, -1)


def _geometric_failure(problem: GraspProblem, angle_deg: float) -> str:
    """The first failing geometric row (reach before clearance)."""
    from .constraints import constraints_of
    from .model.rows import GEOMETRIC, geometry_margins

    _, geom = geometry_margins(problem, np.deg2rad(float(angle_deg)))
    rows = [c for c in constraints_of(problem) if c.family in GEOMETRIC]
    bad = [c.name for c, m in zip(rows, geom) if np.isfinite(m) and m < 0]
    return bad[0] if bad else "reach"


@dataclass(frozen=True)
class GraspQuality:
    """The quality indices of one grasp (what ``grasp2f evaluate`` reports): force closure, ε (L1), the
    disturbance radius and its binding, ε (L∞), the L1 wrench-space volume, the grasp matrix's least singular
    value and isotropy, and the least force-closure friction (:func:`least_friction_closure`).

    ``disturbance_binding`` names the constraint whose boundary is nearest
    the nominal load; when the pose itself fails, the failing reach or
    clearance constraint (e.g. ``"clearance finger 1 distal link"``).
    """

    force_closure: bool
    epsilon_l1: float
    disturbance_radius: float
    disturbance_binding: str
    epsilon_linf: float = 0.0
    gws_volume: float = 0.0
    min_singular: float = 0.0
    grasp_isotropy: float = 0.0
    least_friction_closure: float = 0.0


def grasp_quality(problem: GraspProblem, angle_deg: float, squeeze: float, load_angle_deg: float = 180.0,
                  force: float = 1.0, moment: float = 0.0) -> GraspQuality:
    """Every quality index of one grasp (:class:`GraspQuality`).

    θ in [1e-9°, 180° − 1e-9°], λ' ≥ 0, α, F* ≥ 0 and M*: finite numbers
    (:class:`~grasp2f.ModelError` naming the argument otherwise).
    """
    from .constraints import constraints_of
    from .model.rows import GEOMETRIC

    problem, angle_deg, squeeze = as_problem(problem), check_theta(angle_deg), check_squeeze(squeeze)
    load_angle_deg, force = check_real(load_angle_deg, "load_angle_deg"), check_real(force, "force", lo=0.0)
    moment = check_real(moment, "moment")
    rad, k = disturbance_radius(problem, angle_deg, squeeze, load_angle_deg, force, moment)
    rows = [c for c in constraints_of(problem) if c.family not in GEOMETRIC]
    sv = grasp_matrix_svd(problem, angle_deg)
    return GraspQuality(bool(force_closure(problem, angle_deg)), float(epsilon_l1(problem, angle_deg)), float(rad),
                        rows[int(k)].name if int(k) >= 0 else _geometric_failure(problem, angle_deg),
                        float(epsilon_linf(problem, angle_deg)), float(gws_volume(problem, angle_deg)),
                        float(sv[-1]), float(sv[-1] / sv[0]), float(least_friction_closure(problem, angle_deg)))
