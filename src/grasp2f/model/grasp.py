"""The grasp family: θ ↦ the two contacts, and the contact forces that hold a load there.

Object frame: origin at the object's centre, x_o along the chord from contact
1 to contact 2.  Grasp angle θ puts contact 1 where the outward normal is
(−sin θ, cos θ) and contact 2 at its mirror (:mod:`grasp2f.model.shape`);
the local contact frames are û_1n = (sin θ, −cos θ), û_1t = (cos θ, sin θ),
û_2n = (−sin θ, −cos θ), û_2t = (cos θ, −sin θ) (û_in into the object,
û_in × û_it = ẑ).  In the palm frame the object is tilted by ψ: θ becomes
θ + ψ at contact 1 and θ − ψ at contact 2 (:func:`contact_trig`).

Every normalised contact force C' is linear in the *load vector*
q = (λ', L_x, L_y, M*), (L_x, L_y) = F*(−sin α, cos α) the external force and
M* its moment: the unique solution of equilibrium W C' = −(L_x, L_y, M*)
(Eq. 3.18) with the squeeze λ' = (f_1 − f_2)·x̂_o / 2 (Eq. 3.39):

    2 sin θ · C' = N(θ) q,   rows (C'1n, C'1t, C'2n, C'2t)

    N = [[ 2 s²,  −1,  c s,  −c ],
         [ 2 c s,  0,  −s²,   s ],
         [ 2 s²,  +1,  c s,   c ],
         [−2 c s,  0,   s²,   s ]]      s = sin θ, c = cos θ

written out once, in :func:`contact_components`.
"""

from __future__ import annotations

__all__ = [
    "LOAD_TERMS",
    "sincos_deg",
    "sincos_deg_scalar",
    "load_vector",
    "contact_trig",
    "palm_offsets",
    "contact_points",
    "contact_frames",
    "frames_of",
    "contact_components",
    "contact_forces",
    "tip_forces",
    "grasp_matrix",
    "friction_angles",
]

import math

import numpy as np

from ..checks import as_real_array, check_broadcast, check_load_arrays, check_real
from .hand import Hand
from .ops import NUMPY_OPS
from .shape import Circle, as_shape

LOAD_TERMS = ("squeeze", "Lx", "Ly", "moment")
"""Names of the components of the load vector q = (λ', L_x, L_y, M*)."""


def sincos_deg(angle_deg) -> tuple[np.ndarray, np.ndarray]:
    """(sin α, cos α) of angles in degrees, exact at every multiple of 90°.

    np.sin(π) is 1.2e-16, not 0: divided by sin θ near θ → 180° that rounding
    becomes a visible error in the contact forces of Eq. (3.39) (7e-6 at
    θ = 180° − 1e-9° for the nominal α = 180°).  The angle is reduced modulo
    360° first and the quadrant points are set exactly.

    Returns
    -------
    (ndarray, ndarray), each of the shape of ``angle_deg``
    """
    a = np.asarray(angle_deg, float)
    # np.mod costs nearly a sine: skipped where every angle is in [0°, 360°) already (where it is the identity)
    r = a if a.size and 0.0 <= a.min() and a.max() < 360.0 else np.mod(a, 360.0)
    x = r * (math.pi / 180.0)
    s, c = np.sin(x, out=np.empty_like(r)), np.cos(x, out=np.empty_like(r))
    exact = (r == 0.0) | (r == 90.0) | (r == 180.0) | (r == 270.0)
    if exact.any():
        q = r[exact]
        s[exact] = np.where(q == 90.0, 1.0, np.where(q == 270.0, -1.0, 0.0))
        c[exact] = np.where(q == 0.0, 1.0, np.where(q == 180.0, -1.0, 0.0))
    return s, c


_QUADRANT = {0.0: (0.0, 1.0), 90.0: (1.0, 0.0), 180.0: (0.0, -1.0), 270.0: (-1.0, 0.0)}


def sincos_deg_scalar(angle_deg: float) -> tuple[float, float]:
    """:func:`sincos_deg` for one Python float (the scalar paths); nan for a non-finite angle, as numpy gives."""
    try:
        r = math.fmod(float(angle_deg), 360.0)
    except ValueError:  # ±inf
        return math.nan, math.nan
    r = r + 360.0 if r < 0 else r
    exact = _QUADRANT.get(r)
    if exact is not None:
        return exact
    x = r * (math.pi / 180.0)
    return math.sin(x), math.cos(x)


def load_vector(squeeze, load_angle_deg=180.0, force=1.0, moment=0.0) -> np.ndarray:
    """Stack the load vector q = (λ', −F* sin α, F* cos α, M*).

    Parameters
    ----------
    squeeze : array_like
        λ', internal grasp force / F_nom; finite, ≥ 0.
    load_angle_deg : array_like
        α in degrees, counter-clockwise from +y_o to the force; finite.
    force : array_like
        F* = F/F_nom, Eq. (5.5); finite, ≥ 0.
    moment : array_like
        M* = M/(r F_nom), Eq. (5.27); finite.

    Returns
    -------
    ndarray, shape (..., 4)
        The inputs broadcast together, components on the last axis.

    Raises
    ------
    ModelError
        An argument outside its range or shapes that do not broadcast, named in the message.
    """
    squeeze = as_real_array(squeeze, "squeeze", lo=0.0)
    load_angle_deg, force, moment = check_load_arrays(load_angle_deg, force, moment)
    check_broadcast(squeeze=squeeze, load_angle_deg=load_angle_deg, force=force, moment=moment)
    lam, a, f, m = np.broadcast_arrays(squeeze, load_angle_deg, force, moment)
    sa, ca = sincos_deg(a)
    return np.stack([lam, -f * sa, f * ca, m], axis=-1)


def contact_trig(hand: Hand, s, c):
    """sin and cos of θ + ψ and θ − ψ from sin θ, cos θ by angle addition.

    Parameters
    ----------
    hand : Hand
        Gives the tilt ψ.
    s, c : float or ndarray, shape (...)
        sin θ, cos θ.

    Returns
    -------
    (s1, c1, s2, c2) : float or ndarray, shape (...)
        sin(θ+ψ), cos(θ+ψ), sin(θ−ψ), cos(θ−ψ); exactly (s, c, s, c) when ψ = 0.
    """
    tilt = hand.tilt_trig
    if tilt is None:
        return s, c, s, c
    sp, cp = tilt
    return s * cp + c * sp, c * cp - s * sp, s * cp - c * sp, c * cp + s * sp


def palm_offsets(hand: Hand, shape, s, c, ops=NUMPY_OPS):
    """Contact points relative to the object centre in the palm frame (the object turned by ψ).

    Parameters
    ----------
    hand : Hand
        Gives the tilt ψ.
    shape : Circle or Ellipse
    s, c : float or ndarray, shape (...)
        sin θ, cos θ.
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    (x1, y1, x2, y2) : float or ndarray, shape (...)
        P_i − C in the palm frame, lengths.  A circle turned by ψ is the
        circle at θ ± ψ (Eqs. 3.152–3.155, the thesis's form); any other
        shape is placed in its own frame and turned by ψ.
    """
    if isinstance(shape, Circle):
        return shape.contact_offsets(*contact_trig(hand, s, c))
    x1, y1, x2, y2 = shape.contact_offsets(s, c, s, c, ops)
    tilt = hand.tilt_trig
    if tilt is None:
        return x1, y1, x2, y2
    sp, cp = tilt
    return cp * x1 - sp * y1, sp * x1 + cp * y1, cp * x2 - sp * y2, sp * x2 + cp * y2


def contact_points(hand: Hand, radius, theta_rad) -> np.ndarray:
    """Contact points in the palm frame: the object centre (e, h) plus the shape's contact offsets.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r, or the object's shape.
    theta_rad : array_like
        θ in radians, shape (...).

    Returns
    -------
    ndarray, shape (..., 2, 2)
        ``[..., i, :]`` is (x_p, y_p) of contact i+1; for a circle P1 = (e − r sin(θ+ψ),
        h + r cos(θ+ψ)), P2 = (e + r sin(θ−ψ), h + r cos(θ−ψ)), Eqs. (3.152)–(3.155),
        e the object offset.
    """
    t = np.asarray(theta_rad, float)
    x1, y1, x2, y2 = palm_offsets(hand, as_shape(radius), np.sin(t), np.cos(t))
    h, e = hand.object_height, hand.object_offset
    if e != 0.0:
        x1, x2 = e + x1, e + x2
    return np.stack([np.stack([x1, h + y1], -1), np.stack([x2, h + y2], -1)], -2)


def frames_of(s1, c1, s2, c2) -> tuple[np.ndarray, np.ndarray]:
    """Unit inward normals û_in and tangents û_it of both contacts from sin, cos of θ ± ψ.

    û_1n = (s1, −c1), û_1t = (c1, s1), û_2n = (−s2, −c2), û_2t = (c2, −s2).

    Returns
    -------
    (normal, tangent) : ndarray, each shape (..., 2, 2)
        ``[..., i, :]`` is the vector of contact i+1.
    """
    n = np.stack([np.stack([s1, -c1], -1), np.stack([-s2, -c2], -1)], -2)
    t = np.stack([np.stack([c1, s1], -1), np.stack([c2, -s2], -1)], -2)
    return n, t


def contact_frames(hand: Hand, theta_rad) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal û_in and tangent û_it of both contacts in the palm frame (:func:`frames_of` at θ ± ψ).

    Returns
    -------
    (normal, tangent) : ndarray, each shape (..., 2, 2)
        ``[..., i, :]`` is the vector of contact i+1.
    """
    t = np.asarray(theta_rad, float)
    s1, c1, s2, c2 = contact_trig(hand, np.sin(t), np.cos(t))
    return frames_of(np.asarray(s1), np.asarray(c1), np.asarray(s2), np.asarray(c2))


def contact_forces(theta_rad, q, shape=None) -> np.ndarray:
    """Normalised contact forces C' = (C'1n, C'1t, C'2n, C'2t), Eq. (3.39) and its form for any shape.

    Parameters
    ----------
    theta_rad : array_like
        θ in radians, shape (...), finite; the domain is open, θ ∈ (0, π): at
        the singular ends the result is ±inf or nan.
    q : array_like, shape (..., 4)
        Load vector (λ', L_x, L_y, M*), finite, see :func:`load_vector`;
        broadcasts with θ.
    shape : Circle or Ellipse, optional
        The object (default: a circle, where the forces do not depend on r).

    Returns
    -------
    ndarray, shape (..., 4)
        Normal and tangential components in the local contact frames,
        divided by F_nom.  Positive normal components push into the object.

    Raises
    ------
    ModelError
        A bad argument, named in the message.
    """
    t = as_real_array(theta_rad, "theta_rad")
    q = as_real_array(q, "q", last_axis=4)
    check_broadcast(theta_rad=t, q=q[..., 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        cols = contact_components(np.sin(t), np.cos(t), q[..., 0], q[..., 1], q[..., 2], q[..., 3],
                                  shape=None if shape is None else as_shape(shape, "shape"))
    return np.stack(cols, axis=-1)


def contact_components(s, c, lam, lx, ly, m, *, scaled: bool = False, shape=None, ops=NUMPY_OPS):
    """The rows of N(θ) q / (2 sin θ) written out: C'1n, C'1t, C'2n, C'2t, Eq. (3.39).

    The unique solution of equilibrium (forces, and the moments of every
    force about the centre) and the squeeze λ' = (f_1 − f_2)·x̂_o / 2
    (docs/model.md §4).  For a circle (``shape`` None or a :class:`Circle`)
    it is Eq. (3.39); for a shape symmetric about y_o with contact 2 at
    r (X, Y) and g = sin θ / X (:meth:`~grasp2f.model.shape.Ellipse.chord_terms`):

        2s C'1n = 2s² λ' − (s² + c gY) L_x + cs L_y − c g M*
        2s C'1t = 2cs λ' − (cs − s gY) L_x − s² L_y + s g M*
        2s C'2n = 2s² λ' + (s² + c gY) L_x + cs L_y + c g M*
        2s C'2t = −2cs λ' − (cs − s gY) L_x + s² L_y + s g M*

    Parameters
    ----------
    s, c : float or ndarray, shape (...)
        sin θ, cos θ (s > 0 on the open domain).
    lam, lx, ly, m : float or ndarray, shape (...)
        The load vector q = (λ', L_x, L_y, M*).
    scaled : bool
        Return 2 sin θ · C' = N(θ) q instead (finite at θ = 0, 180°: the
        form :func:`~grasp2f.constraints.margin_model` works in).
    shape : Circle or Ellipse or None
        The object (None: a circle).
    ops : NUMPY_OPS or MATH_OPS
        Arrays or floats (the ellipse's chord terms take a square root).

    Returns
    -------
    (c1n, c1t, c2n, c2t) : float or ndarray, shape (...)
        Contiguous arrays for array inputs (no (..., 4, 4) temporaries).
    """
    if shape is not None and not isinstance(shape, Circle):
        return _symmetric_components(s, c, lam, lx, ly, m, scaled, *shape.chord_terms(s, c, ops))
    a = 2.0 * lam * s * s + ly * c * s
    b = 2.0 * lam * c * s
    d = ly * s * s
    n1n, n1t, n2n, n2t = a - lx - m * c, b - d + m * s, a + lx + m * c, -b + d + m * s
    if scaled:
        return n1n, n1t, n2n, n2t
    inv = 1.0 / (2.0 * s)
    return n1n * inv, n1t * inv, n2n * inv, n2t * inv


def _symmetric_components(s, c, lam, lx, ly, m, scaled: bool, g, gy):
    """:func:`contact_components` of a shape symmetric about y_o, from its chord terms g, gY."""
    ss, cs = s * s, c * s
    a = 2.0 * lam * ss + ly * cs
    b = 2.0 * lam * cs
    d = ly * ss
    kx = ss + c * gy
    tx = cs - s * gy
    mn, mt = m * c * g, m * s * g
    n1n, n1t, n2n, n2t = a - kx * lx - mn, b - tx * lx - d + mt, a + kx * lx + mn, -b - tx * lx + d + mt
    if scaled:
        return n1n, n1t, n2n, n2t
    inv = 1.0 / (2.0 * s)
    return n1n * inv, n1t * inv, n2n * inv, n2t * inv


def tip_forces(hand: Hand, s, c, c1n, c1t, c2n, c2t):
    """Forces the fingertips apply to the object in the palm frame, f_i = C_in û_in + C_it û_it.

    Returns
    -------
    (f1x, f1y, f2x, f2y) : float or ndarray, shape (...)
    """
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    return c1n * s1 + c1t * c1, -c1n * c1 + c1t * s1, -c2n * s2 + c2t * c2, -c2n * c2 - c2t * s2


def grasp_matrix(theta_rad, radius: float = 1.0, *, shape=None) -> np.ndarray:
    """Planar grasp matrix W of Eq. (3.18) (the z columns dropped).

    ``W @ C = −F_ext`` with C = (C1n, C1t, C2n, C2t) and
    F_ext = (F_x, F_y, M) in the object frame.  With ``radius=1`` and
    normalised C' the moment row gives M* directly.

    Parameters
    ----------
    theta_rad : array_like
        θ in radians, shape (...), finite.
    radius : float
        r, finite and > 0 (default 1).
    shape : Circle or Ellipse, optional
        The object; then the moment row is (P_i × û_in, P_i × û_it) / r_ref
        with P_i its contact points and r_ref its reference length (a
        normalised C' gives M* directly; ``radius`` is not used).

    Returns
    -------
    ndarray, shape (..., 3, 4)
    """
    t = as_real_array(theta_rad, "theta_rad")
    if shape is not None:
        return _shape_grasp_matrix(t, as_shape(shape, "shape"))
    radius = check_real(radius, "radius", lo=0.0, lo_open=True)
    s, c = np.sin(t), np.cos(t)
    z = np.zeros_like(t)
    r = np.full_like(t, -float(radius))
    rows = [[s, c, -s, c], [-c, s, -c, -s], [z, r, z, r]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def _shape_grasp_matrix(t: np.ndarray, shape) -> np.ndarray:
    """W of any shape: force rows from the contact frames, moment row P × û / r_ref."""
    s, c = np.sin(t), np.cos(t)
    x1, y1, x2, y2 = shape.contact_offsets(s, c, s, c)
    r = shape.reference_length
    n, tt = frames_of(s, c, s, c)
    cols = []
    for (px, py), i in (((x1, y1), 0), ((x2, y2), 1)):
        for u in (n[..., i, :], tt[..., i, :]):
            cols.append(np.stack([u[..., 0], u[..., 1], (px * u[..., 1] - py * u[..., 0]) / r], -1))
    return np.stack(cols, axis=-1)


def friction_angles(forces) -> np.ndarray:
    """Friction angles β_i = atan2(C_it, C_in) in degrees, Eqs. (4.4)–(4.5).

    Parameters
    ----------
    forces : array_like, shape (..., 4)
        (C1n, C1t, C2n, C2t) in any common unit; finite, or nan (an undefined
        force, e.g. at a singular θ), which gives nan.

    Returns
    -------
    ndarray, shape (..., 2)
        β1, β2 in (−180°, 180°]; |β| > 90° means the normal force pulls.

    Raises
    ------
    ModelError
        ``forces`` not real numbers of shape (..., 4), or an infinite one.
    """
    f = as_real_array(forces, "forces", nan_ok=True, last_axis=4)
    return np.degrees(np.arctan2(f[..., [1, 3]], f[..., [0, 2]]))
