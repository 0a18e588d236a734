"""Finger kinematics: contact points, inverse kinematics, Jacobian, torques.

Palm frame (SPEC §1): origin midway between the finger base joints, x_p toward
the base of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object
centre at (0, h); ψ is the angle from x_p to x_o.  Joint angles φ are measured
as in Fig. 3.10: φ1 (φ4) is the angle of link 1 from x_p, φ2 (φ5) the angle of
link 2 relative to link 1, counter-clockwise positive, radians here.
Joint order everywhere: (1, 2, 4, 5).
"""

from __future__ import annotations

__all__ = [
    "JOINTS",
    "InverseKinematics",
    "contact_points",
    "contact_frames",
    "inverse_kinematics",
    "forward_kinematics",
    "fingertip_jacobians",
    "torque_map",
    "joint_torques",
    "torques_at",
]

import math
from dataclasses import dataclass

import numpy as np

from .problem import Hand

JOINTS = (1, 2, 4, 5)
"""Joint numbers in the order used by every joint-indexed array."""


def _wrap(a):
    """Wrap angles (radians) into (−π, π]."""
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def contact_points(hand: Hand, radius: float, theta_rad) -> np.ndarray:
    """Contact points in the palm frame, Eqs. (3.152)–(3.155).

    Returns
    -------
    ndarray, shape (..., 2, 2)
        ``[..., i, :]`` is (x_p, y_p) of contact i+1.
    """
    t = np.asarray(theta_rad, float)
    psi = np.deg2rad(hand.tilt_deg)
    h, r = hand.object_height, radius
    p1 = np.stack([-r * np.sin(t + psi), h + r * np.cos(t + psi)], axis=-1)
    p2 = np.stack([r * np.sin(t - psi), h + r * np.cos(t - psi)], axis=-1)
    return np.stack([p1, p2], axis=-2)


def contact_frames(hand: Hand, theta_rad) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal û_in and tangent û_it of both contacts in the palm frame.

    The object-frame vectors of SPEC §1 rotated by ψ:
    û_1n = (sin(θ+ψ), −cos(θ+ψ)), û_1t = (cos(θ+ψ), sin(θ+ψ)),
    û_2n = (−sin(θ−ψ), −cos(θ−ψ)), û_2t = (cos(θ−ψ), −sin(θ−ψ)).

    Returns
    -------
    (normal, tangent) : ndarray, each shape (..., 2, 2)
        ``[..., i, :]`` is the vector of contact i+1.
    """
    t = np.asarray(theta_rad, float)
    psi = np.deg2rad(hand.tilt_deg)
    a, b = t + psi, t - psi
    n = np.stack([np.stack([np.sin(a), -np.cos(a)], -1), np.stack([-np.sin(b), -np.cos(b)], -1)], -2)
    tt = np.stack([np.stack([np.cos(a), np.sin(a)], -1), np.stack([np.cos(b), -np.sin(b)], -1)], -2)
    return n, tt


@dataclass(frozen=True)
class InverseKinematics:
    """Result of :func:`inverse_kinematics`.

    Attributes
    ----------
    joints : ndarray, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians, wrapped to (−π, π]; nan where the finger
        cannot reach its contact.
    reach_margin : ndarray, shape (..., 4)
        Length-unit margins (finger 1 too far, finger 1 too close, finger 2
        too far, finger 2 too close): (l1 + l2) − d and d − |l1 − l2|, with d
        the base-to-contact distance.  The arccos of Eq. (3.168)/(3.169) exists
        exactly where both margins of a finger are ≥ 0.
    reachable : ndarray of bool, shape (..., 2)
        Whether finger 1, 2 can reach its contact.
    """

    joints: np.ndarray
    reach_margin: np.ndarray
    reachable: np.ndarray


def _two_link_ik(x, y, l1, l2, elbow_sign):
    with np.errstate(over="ignore", invalid="ignore"):
        return _two_link_ik_raw(x, y, l1, l2, elbow_sign)


def _two_link_ik_raw(x, y, l1, l2, elbow_sign):
    d = np.hypot(x, y)
    far = (l1 + l2) - d
    near = d - abs(l1 - l2)
    ok = (far >= 0) & (near >= 0)
    cos2 = np.clip((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    q2 = elbow_sign * np.arccos(cos2)
    q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q1 = np.where(ok, _wrap(q1), np.nan)
    q2 = np.where(ok, q2, np.nan)
    return q1, q2, far, near, ok


def inverse_kinematics(hand: Hand, radius: float, theta_rad) -> InverseKinematics:
    """Joint angles that put each fingertip on its contact point.

    Finger 1 must reach (a/2 − r sin(θ+ψ), h + r cos(θ+ψ)) from its base,
    finger 2 (−a/2 + r sin(θ−ψ), h + r cos(θ−ψ)), Eqs. (3.160)–(3.163).
    φ2 = S arccos(·) (3.168), φ5 = −S arccos(·) (3.169); φ1, φ4 from the
    atan2 of Eqs. (3.179)/(3.181) and (3.182)/(3.183), written here in the
    equivalent form φ1 = atan2(y, x) − atan2(l12 sin φ2, l11 + l12 cos φ2).

    Parameters
    ----------
    hand : Hand
    radius : float
        Object radius r.
    theta_rad : array_like
        Grasp angle θ in radians, shape (...).

    Returns
    -------
    InverseKinematics
        Arrays of shape (..., 4) / (..., 2).  Unreachable contacts give nan
        joint angles and ``reachable = False``: never an exception.
    """
    t = np.asarray(theta_rad, float)
    psi = np.deg2rad(hand.tilt_deg)
    a, h, r, s = hand.palm_width, hand.object_height, radius, hand.knuckle_sign
    x1, y1 = a / 2 - r * np.sin(t + psi), h + r * np.cos(t + psi)
    x2, y2 = -a / 2 + r * np.sin(t - psi), h + r * np.cos(t - psi)
    p1, p2, f1, n1, ok1 = _two_link_ik(x1, y1, *hand.finger1, s)
    p4, p5, f2, n2, ok2 = _two_link_ik(x2, y2, *hand.finger2, -s)
    return InverseKinematics(
        joints=np.stack([p1, p2, p4, p5], axis=-1),
        reach_margin=np.stack([f1, n1, f2, n2], axis=-1),
        reachable=np.stack([ok1, ok2], axis=-1),
    )


def forward_kinematics(hand: Hand, joints) -> np.ndarray:
    """Fingertip positions in the palm frame, Eqs. (3.148)–(3.151).

    Parameters
    ----------
    joints : array_like, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians.

    Returns
    -------
    ndarray, shape (..., 2, 2)
        ``[..., i, :]`` is (x_p, y_p) of fingertip i+1.
    """
    q = np.asarray(joints, float)
    a = hand.palm_width
    (l11, l12), (l21, l22) = hand.finger1, hand.finger2
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    q4, q45 = q[..., 2], q[..., 2] + q[..., 3]
    p1 = np.stack([l11 * np.cos(q1) + l12 * np.cos(q12) - a / 2, l11 * np.sin(q1) + l12 * np.sin(q12)], -1)
    p2 = np.stack([l21 * np.cos(q4) + l22 * np.cos(q45) + a / 2, l21 * np.sin(q4) + l22 * np.sin(q45)], -1)
    return np.stack([p1, p2], axis=-2)


def fingertip_jacobians(hand: Hand, joints) -> np.ndarray:
    """∂P_i/∂φ_j of each joint's own fingertip, palm frame.

    Row j of the result is the velocity of the fingertip of joint j's finger
    per unit rate of joint j; projected on (û_n, û_t) these are the elements
    j_ikl of Eqs. (5.42)–(5.49).

    Returns
    -------
    ndarray, shape (..., 4, 2)
        Joints (1, 2, 4, 5) by (x_p, y_p).
    """
    q = np.asarray(joints, float)
    (l11, l12), (l21, l22) = hand.finger1, hand.finger2
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    q4, q45 = q[..., 2], q[..., 2] + q[..., 3]
    d1 = np.stack([-(l11 * np.sin(q1) + l12 * np.sin(q12)), l11 * np.cos(q1) + l12 * np.cos(q12)], -1)
    d2 = np.stack([-l12 * np.sin(q12), l12 * np.cos(q12)], -1)
    d4 = np.stack([-(l21 * np.sin(q4) + l22 * np.sin(q45)), l21 * np.cos(q4) + l22 * np.cos(q45)], -1)
    d5 = np.stack([-l22 * np.sin(q45), l22 * np.cos(q45)], -1)
    return np.stack([d1, d2, d4, d5], axis=-2)


def torque_map(hand: Hand, theta_rad, joints) -> np.ndarray:
    """Linear map T with τ' = T C', i.e. (1/a) Jᵀ of Eqs. (3.132), (5.41), (5.52).

    τ_j = (∂P_i/∂φ_j) · f_i with f_i = C_in û_in + C_it û_it the force
    fingertip i applies to the object (virtual work); normalised by a F_nom,
    Eq. (4.22).

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., 4)
        From :func:`inverse_kinematics` at the same θ.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Rows joints (1, 2, 4, 5); columns (C'1n, C'1t, C'2n, C'2t).
    """
    n, t = contact_frames(hand, theta_rad)
    dp = fingertip_jacobians(hand, joints)  # (..., 4, 2)
    finger = np.array([0, 0, 1, 1])
    jn = np.sum(dp * n[..., finger, :], axis=-1)  # (..., 4): ∂P·û_n
    jt = np.sum(dp * t[..., finger, :], axis=-1)
    zero = np.zeros_like(jn)
    col = [np.where(finger == 0, jn, zero), np.where(finger == 0, jt, zero),
           np.where(finger == 1, jn, zero), np.where(finger == 1, jt, zero)]
    return np.stack(col, axis=-1) / hand.palm_width


def joint_torques(hand: Hand, radius: float, theta_rad, forces) -> np.ndarray:
    """Normalised joint torques τ' = τ/(a F_nom), Eqs. (3.132), (4.22).

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    forces : array_like, shape (..., 4)
        Normalised contact forces (C'1n, C'1t, C'2n, C'2t).

    Returns
    -------
    ndarray, shape (..., 4)
        τ' of joints (1, 2, 4, 5); nan where a finger cannot reach.
    """
    ik = inverse_kinematics(hand, radius, theta_rad)
    return torques_at(hand, theta_rad, ik.joints, forces)


def torques_at(hand: Hand, theta_rad, joints, forces) -> np.ndarray:
    """τ' for given joint angles: the map of :func:`torque_map`, written out.

    The same virtual-work sum τ_j = (∂P_i/∂φ_j)·f_i / a, without building the
    (..., 4, 4) matrix (the fast path of :func:`grasp2f.evaluate`).

    Returns
    -------
    ndarray, shape (..., 4)
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    C = np.asarray(forces, float)
    psi = math.radians(hand.tilt_deg)
    (l11, l12), (l21, l22) = hand.finger1, hand.finger2
    a1, a2 = t + psi, t - psi
    s1, c1 = np.sin(a1), np.cos(a1)
    s2, c2 = np.sin(a2), np.cos(a2)
    # forces the fingertips apply, palm frame: f = C_n û_n + C_t û_t
    f1x = C[..., 0] * s1 + C[..., 1] * c1
    f1y = -C[..., 0] * c1 + C[..., 1] * s1
    f2x = -C[..., 2] * s2 + C[..., 3] * c2
    f2y = -C[..., 2] * c2 - C[..., 3] * s2
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    q4, q45 = q[..., 2], q[..., 2] + q[..., 3]
    sq12, cq12, sq45, cq45 = np.sin(q12), np.cos(q12), np.sin(q45), np.cos(q45)
    t2 = l12 * (-sq12 * f1x + cq12 * f1y)
    t1 = l11 * (-np.sin(q1) * f1x + np.cos(q1) * f1y) + t2
    t5 = l22 * (-sq45 * f2x + cq45 * f2y)
    t4 = l21 * (-np.sin(q4) * f2x + np.cos(q4) * f2y) + t5
    return np.stack([t1, t2, t4, t5], axis=-1) / hand.palm_width
