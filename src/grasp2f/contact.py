"""Contact forces of the two-fingered grasp: grasp matrix and Eq. (3.39).

Object frame (SPEC §1): origin at the cylinder centre, x_o along the chord from
contact 1 to contact 2.  Contacts P1 = r(−sin θ, cos θ), P2 = r(sin θ, cos θ).
Local contact frames: û_in points into the object and û_in × û_it = ẑ, so
û_1n = (sin θ, −cos θ), û_1t = (cos θ, sin θ), û_2n = (−sin θ, −cos θ),
û_2t = (cos θ, −sin θ).

Every normalised contact force C' is linear in the *load vector*
q = (λ', L_x, L_y, M*) with (L_x, L_y) = F*(−sin α, cos α) the external force
and M* its moment.  This module returns that linear map, multiplied by
2 sin θ (> 0 on the open domain) so that it stays finite as θ → 0°, 180°:

    2 sin θ · C' = N(θ) q,   rows (C'1n, C'1t, C'2n, C'2t)

    N = [[ 2 s²,  −1,  c s,  −c ],
         [ 2 c s,  0,  −s²,   s ],
         [ 2 s²,  +1,  c s,   c ],
         [−2 c s,  0,   s²,   s ]]      s = sin θ, c = cos θ

which is Eq. (3.39) with F_ext → F* and M'/r → M* (SPEC §3).
"""

from __future__ import annotations

__all__ = [
    "LOAD_TERMS",
    "sincos_deg",
    "sincos_deg_scalar",
    "contact_numerators",
    "contact_forces",
    "contact_components",
    "grasp_matrix",
    "load_vector",
    "friction_angles",
]

import math

import numpy as np

from .problem import as_real_array, check_broadcast, check_load_arrays, check_real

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
    r = np.mod(np.asarray(angle_deg, float), 360.0)
    x = r * (math.pi / 180.0)
    s, c = np.sin(x), np.cos(x)
    s = np.where((r == 0.0) | (r == 180.0), 0.0, np.where(r == 90.0, 1.0, np.where(r == 270.0, -1.0, s)))
    c = np.where((r == 90.0) | (r == 270.0), 0.0, np.where(r == 0.0, 1.0, np.where(r == 180.0, -1.0, c)))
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


def contact_numerators(theta_rad) -> np.ndarray:
    """Linear map N(θ) with 2 sin θ · C' = N q, Eq. (3.39).

    Parameters
    ----------
    theta_rad : array_like
        Grasp angle θ in radians, any shape (...).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Rows (C'1n, C'1t, C'2n, C'2t), columns (λ', L_x, L_y, M*).
    """
    t = np.asarray(theta_rad, float)
    s, c = np.sin(t), np.cos(t)
    one, zero = np.ones_like(t), np.zeros_like(t)
    rows = [
        [2 * s * s, -one, c * s, -c],
        [2 * c * s, zero, -s * s, s],
        [2 * s * s, one, c * s, c],
        [-2 * c * s, zero, s * s, s],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def contact_forces(theta_rad, q) -> np.ndarray:
    """Normalised contact forces C' = (C'1n, C'1t, C'2n, C'2t), Eq. (3.39).

    Parameters
    ----------
    theta_rad : array_like
        θ in radians, shape (...), finite; the domain is open, θ ∈ (0, π): at
        the singular ends the result is ±inf or nan.
    q : array_like, shape (..., 4)
        Load vector (λ', L_x, L_y, M*), finite, see :func:`load_vector`;
        broadcasts with θ.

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
        cols = contact_components(np.sin(t), np.cos(t), q[..., 0], q[..., 1], q[..., 2], q[..., 3])
    return np.stack(cols, axis=-1)


def contact_components(s, c, lam, lx, ly, m):
    """The rows of N(θ) q / (2 sin θ) written out: C'1n, C'1t, C'2n, C'2t, Eq. (3.39).

    Parameters
    ----------
    s, c : float or ndarray, shape (...)
        sin θ, cos θ (s > 0 on the open domain).
    lam, lx, ly, m : float or ndarray, shape (...)
        The load vector q = (λ', L_x, L_y, M*).

    Returns
    -------
    (c1n, c1t, c2n, c2t) : float or ndarray, shape (...)
        Contiguous arrays for array inputs (no (..., 4, 4) temporaries).
    """
    a = 2.0 * lam * s * s + ly * c * s
    b = 2.0 * lam * c * s
    d = ly * s * s
    inv = 1.0 / (2.0 * s)
    return (a - lx - m * c) * inv, (b - d + m * s) * inv, (a + lx + m * c) * inv, (-b + d + m * s) * inv


def grasp_matrix(theta_rad, radius: float = 1.0) -> np.ndarray:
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

    Returns
    -------
    ndarray, shape (..., 3, 4)
    """
    t = as_real_array(theta_rad, "theta_rad")
    radius = check_real(radius, "radius", lo=0.0, lo_open=True)
    s, c = np.sin(t), np.cos(t)
    z = np.zeros_like(t)
    r = np.full_like(t, -float(radius))
    rows = [[s, c, -s, c], [-c, s, -c, -s], [z, r, z, r]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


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
