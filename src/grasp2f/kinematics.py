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
    "FingerPose",
    "finger_poses",
    "pose_angles",
    "pose_torques",
    "poses_from_joints",
    "tip_forces",
    "contact_trig",
    "NUMPY_OPS",
    "MATH_OPS",
]

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .problem import (
    JOINTS,
    Hand,
    as_real_array,
    check_broadcast,
    check_hand,
    check_real,
)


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


class _NumpyOps:
    """Array operations of the pose kernel (numpy; nan where a finger cannot reach)."""

    sqrt = staticmethod(np.sqrt)
    arccos = staticmethod(np.arccos)
    arctan2 = staticmethod(np.arctan2)
    maximum = staticmethod(np.maximum)

    clip = staticmethod(np.clip)

    @staticmethod
    def nan_unless(ok, v):
        return np.where(ok, v, np.nan)


class _MathOps:
    """The same operations on Python floats (the scalar path: no numpy overhead)."""

    sqrt = staticmethod(lambda v: math.sqrt(v) if v >= 0 else math.nan)
    arccos = staticmethod(math.acos)
    arctan2 = staticmethod(math.atan2)
    maximum = staticmethod(lambda u, v: u if u >= v or v != v else v)

    @staticmethod
    def clip(v, lo, hi):
        return min(max(v, lo), hi)

    @staticmethod
    def nan_unless(ok, v):
        return v if ok else math.nan


NUMPY_OPS = _NumpyOps()
"""Operations for :func:`finger_poses` on arrays."""
MATH_OPS = _MathOps()
"""Operations for :func:`finger_poses` on Python floats."""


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
    psi = math.radians(hand.tilt_deg)
    if psi == 0.0:
        return s, c, s, c
    sp, cp = math.sin(psi), math.cos(psi)
    return s * cp + c * sp, c * cp - s * sp, s * cp - c * sp, c * cp + s * sp


@dataclass(slots=True)  # not frozen: a frozen init costs more than the scalar pose itself
class FingerPose:
    """One finger at its contact: the intermediate quantities of the IK, shared downstream.

    Attributes (float or ndarray, shape (...); palm frame, lengths as the hand)
    ----------
    base_x : float
        x of the base joint (the base is on the palm line, y = 0).
    x, y : float or ndarray
        Fingertip (= contact point) relative to the base.
    far, near : float or ndarray
        Reach margins (l1 + l2) − d and d − |l1 − l2|, d = |(x, y)|.
    ok : bool or ndarray of bool
        The finger reaches (both margins ≥ 0).
    cos2, sin2 : float or ndarray
        cos and sin of the elbow angle (φ2 or φ5); nan where not ``ok``.
    cos1, sin1 : float or ndarray
        cos and sin of the base joint angle (φ1 or φ4); nan where not ``ok``.
    joint_x, joint_y : float or ndarray
        The middle joint J = base + l1 (cos1, sin1).
    tip_x, tip_y : float or ndarray
        The fingertip (contact point).
    """

    base_x: float
    x: Any
    y: Any
    far: Any
    near: Any
    ok: Any
    cos2: Any
    sin2: Any
    cos1: Any
    sin1: Any
    joint_x: Any
    joint_y: Any
    tip_x: Any
    tip_y: Any


def _finger_pose(base_x, tip_x, tip_y, l1, l2, elbow_sign, ops) -> FingerPose:
    """Two-link IK written with algebra: one sqrt for d, one for sin φ2, no trig.

    cos φ2 from the law of cosines (Eqs. 3.168/3.169), sin φ2 = S √(1 − cos²);
    the base angle from (x, y) = R(φ1) (l1 + l2 cos φ2, l2 sin φ2):
    cos φ1 = (x k_c + y k_s)/d², sin φ1 = (y k_c − x k_s)/d².
    """
    x = tip_x - base_x
    y = tip_y
    d2 = x * x + y * y
    d = ops.sqrt(d2)
    far = (l1 + l2) - d
    near = d - abs(l1 - l2)
    ok = (far >= 0) & (near >= 0)
    undefined = ops.nan_unless(ok, 0.0)  # 0 or nan, added below: nan wherever the finger cannot reach
    cos2 = ops.clip((d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0) + undefined
    sin2 = elbow_sign * ops.sqrt((1.0 - cos2) * (1.0 + cos2))
    kc, ks = l1 + l2 * cos2, l2 * sin2
    cos1 = (x * kc + y * ks) / d2
    sin1 = (y * kc - x * ks) / d2
    return FingerPose(base_x, x, y, far, near, ok, cos2, sin2, cos1, sin1, base_x + l1 * cos1, l1 * sin1,
                      tip_x, tip_y)


def finger_poses(hand: Hand, radius: float, s, c, ops=NUMPY_OPS) -> tuple[FingerPose, FingerPose]:
    """Both fingers at their contacts, from sin θ and cos θ (no trig of θ ± ψ, no arctan2).

    Finger 1 reaches P1 = (−r sin(θ+ψ), h + r cos(θ+ψ)) from (−a/2, 0), finger
    2 P2 = (r sin(θ−ψ), h + r cos(θ−ψ)) from (a/2, 0), Eqs. (3.152)–(3.163),
    with the knuckle sign S of Eqs. (3.168)/(3.169) (φ5 takes −S).

    Parameters
    ----------
    hand : Hand
    radius : float
    s, c : float or ndarray, shape (...)
        sin θ, cos θ.
    ops : NUMPY_OPS or MATH_OPS
        Arrays or Python floats.

    Returns
    -------
    (finger1, finger2) : FingerPose
        Quantities of shape (...).
    """
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    a, h, r, k = hand.palm_width, hand.object_height, radius, hand.knuckle_sign
    if ops is MATH_OPS:  # floats: no errstate (its context costs more than the whole pose)
        return (_finger_pose(-a / 2, -r * s1, h + r * c1, *hand.finger1, k, ops),
                _finger_pose(a / 2, r * s2, h + r * c2, *hand.finger2, -k, ops))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        f1 = _finger_pose(-a / 2, -r * s1, h + r * c1, *hand.finger1, k, ops)
        f2 = _finger_pose(a / 2, r * s2, h + r * c2, *hand.finger2, -k, ops)
    return f1, f2


def pose_angles(pose: FingerPose, ops=NUMPY_OPS):
    """(base angle, elbow angle) of a :class:`FingerPose` in radians, base angle in (−π, π]."""
    q1 = ops.arctan2(pose.sin1, pose.cos1)
    q2 = ops.arctan2(pose.sin2, pose.cos2)
    return q1, q2


def pose_torques(pose: FingerPose, fx, fy, palm_width: float):
    """τ' of a finger's two joints for the force (fx, fy) its tip applies, palm frame.

    τ_elbow = (P − J) × f, τ_base = (J − B) × f + τ_elbow (virtual work,
    Eq. 3.132), divided by the palm width a (Eq. 4.22).  nan where the finger
    cannot reach.

    Returns
    -------
    (tau_base, tau_elbow) : float or ndarray, shape (...)
    """
    te = (pose.tip_x - pose.joint_x) * fy - (pose.tip_y - pose.joint_y) * fx
    tb = (pose.joint_x - pose.base_x) * fy - pose.joint_y * fx + te
    return tb / palm_width, te / palm_width


def tip_forces(hand: Hand, s, c, c1n, c1t, c2n, c2t):
    """Forces the fingertips apply to the object in the palm frame, f_i = C_in û_in + C_it û_it.

    Returns
    -------
    (f1x, f1y, f2x, f2y) : float or ndarray, shape (...)
    """
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    return c1n * s1 + c1t * c1, -c1n * c1 + c1t * s1, -c2n * s2 + c2t * c2, -c2n * c2 - c2t * s2


def inverse_kinematics(hand: Hand, radius: float, theta_rad) -> InverseKinematics:
    """Joint angles that put each fingertip on its contact point.

    Finger 1 must reach (a/2 − r sin(θ+ψ), h + r cos(θ+ψ)) from its base,
    finger 2 (−a/2 + r sin(θ−ψ), h + r cos(θ−ψ)), Eqs. (3.160)–(3.163).
    φ2 = S arccos(·) (3.168), φ5 = −S arccos(·) (3.169); φ1, φ4 from the
    atan2 of Eqs. (3.179)/(3.181) and (3.182)/(3.183), written here in the
    equivalent algebraic form of :func:`finger_poses`.

    Parameters
    ----------
    hand : Hand
    radius : float
        Object radius r, finite and > 0.
    theta_rad : array_like
        Grasp angle θ in radians, shape (...), finite.

    Returns
    -------
    InverseKinematics
        Arrays of shape (..., 4) / (..., 2).  Unreachable contacts give nan
        joint angles and ``reachable = False``: never an exception.

    Raises
    ------
    ModelError
        A bad argument (named in the message); an unreachable contact is a result, not an error.
    """
    hand, radius = check_hand(hand), check_real(radius, "radius", lo=0.0, lo_open=True)
    t = as_real_array(theta_rad, "theta_rad")
    f1, f2 = finger_poses(hand, radius, np.sin(t), np.cos(t))
    p1, p2 = pose_angles(f1)
    p4, p5 = pose_angles(f2)
    return InverseKinematics(
        joints=np.stack([p1, p2, p4, p5], axis=-1),
        reach_margin=np.stack([f1.far, f1.near, f2.far, f2.near], axis=-1),
        reachable=np.stack([f1.ok, f2.ok], axis=-1),
    )


def forward_kinematics(hand: Hand, joints) -> np.ndarray:
    """Fingertip positions in the palm frame, Eqs. (3.148)–(3.151).

    Parameters
    ----------
    hand : Hand
    joints : array_like, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians; finite, or nan (an unreachable finger,
        as :func:`inverse_kinematics` gives), which gives nan.

    Returns
    -------
    ndarray, shape (..., 2, 2)
        ``[..., i, :]`` is (x_p, y_p) of fingertip i+1.

    Raises
    ------
    ModelError
        ``hand`` not a Hand, or ``joints`` not real numbers of shape (..., 4).
    """
    hand = check_hand(hand)
    q = as_real_array(joints, "joints", nan_ok=True, last_axis=4)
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
    hand : Hand
    radius : float
        Object radius r, finite and > 0.
    theta_rad : array_like, shape (...)
        θ in radians, finite.
    forces : array_like, shape (..., 4)
        Normalised contact forces (C'1n, C'1t, C'2n, C'2t), finite; broadcasts with θ.

    Returns
    -------
    ndarray, shape (..., 4)
        τ' of joints (1, 2, 4, 5); nan where a finger cannot reach.

    Raises
    ------
    ModelError
        A bad argument, named in the message.
    """
    forces = as_real_array(forces, "forces", last_axis=4)
    theta_rad = as_real_array(theta_rad, "theta_rad")
    check_broadcast(theta_rad=theta_rad, forces=forces[..., 0])
    ik = inverse_kinematics(hand, radius, theta_rad)
    return torques_at(hand, theta_rad, ik.joints, forces)


def poses_from_joints(hand: Hand, radius: float, theta_rad, joints) -> tuple[FingerPose, FingerPose]:
    """:class:`FingerPose` of both fingers from given joint angles (forward kinematics).

    Only the points are filled (base, middle joint J, tip P at the contact
    of Eqs. 3.152–3.155, where the IK puts it); the IK fields are None.

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians (nan where unreachable).
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    s1, c1, s2, c2 = contact_trig(hand, np.sin(t), np.cos(t))
    a, h, r = hand.palm_width, hand.object_height, radius
    tips = ((-r * s1, h + r * c1), (r * s2, h + r * c2))
    out = []
    for l1, bx, qb, (px, py) in ((hand.finger1[0], -a / 2, q[..., 0], tips[0]),
                                  (hand.finger2[0], a / 2, q[..., 2], tips[1])):
        out.append(FingerPose(bx, None, None, None, None, None, None, None, None, None, bx + l1 * np.cos(qb),
                              l1 * np.sin(qb), px, py))
    return out[0], out[1]


def torques_at(hand: Hand, theta_rad, joints, forces) -> np.ndarray:
    """τ' for given joint angles: the map of :func:`torque_map`, written out.

    The virtual-work sum of :func:`pose_torques` on the points of
    :func:`poses_from_joints`.

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., 4)
    forces : array_like, shape (..., 4)
        (C'1n, C'1t, C'2n, C'2t).

    Returns
    -------
    ndarray, shape (..., 4)
        τ' of joints (1, 2, 4, 5).
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    C = np.asarray(forces, float)
    f1x, f1y, f2x, f2y = tip_forces(hand, np.sin(t), np.cos(t), C[..., 0], C[..., 1], C[..., 2], C[..., 3])
    out: list = []
    for (l1, l2), bx, qb, qe, fx, fy in ((hand.finger1, -hand.palm_width / 2, q[..., 0], q[..., 1], f1x, f1y),
                                         (hand.finger2, hand.palm_width / 2, q[..., 2], q[..., 3], f2x, f2y)):
        jx, jy = bx + l1 * np.cos(qb), l1 * np.sin(qb)
        pose = FingerPose(bx, None, None, None, None, None, None, None, None, None, jx, jy,
                          jx + l2 * np.cos(qb + qe), jy + l2 * np.sin(qb + qe))  # the tip from the links
        out += pose_torques(pose, fx, fy, hand.palm_width)
    return np.stack(out, axis=-1)
