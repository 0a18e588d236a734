"""The hand's kinematics: both fingers at their contacts, and the joint torques of the tip forces.

Palm frame: origin midway between the finger base joints, x_p toward the base
of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object centre at
(0, h); ψ is the angle from x_p to x_o.  Joint angles φ are measured as in
Fig. 3.10: φ1 (φ4) is the angle of link 1 from x_p, φ2 (φ5) the angle of link
2 relative to link 1, counter-clockwise positive, radians.  Joint order
everywhere: :data:`~grasp2f.model.hand.JOINTS` = (1, 2, 4, 5).

:func:`finger_poses` is the one placement of the fingers every answer uses
(through :func:`~grasp2f.model.rows.row_values`); the array functions below
(:func:`inverse_kinematics`, :func:`joint_torques`, ...) are the public
views of it, and :func:`forward_kinematics` / :func:`fingertip_jacobians`
the independent forward model that the tests check it against.
"""

from __future__ import annotations

__all__ = [
    "InverseKinematics",
    "finger_poses",
    "contacts_and_tips",
    "poses_from_joints",
    "inverse_kinematics",
    "forward_kinematics",
    "fingertip_jacobians",
    "joint_torques",
    "torques_at",
]

from dataclasses import dataclass

import numpy as np

from ..checks import as_real_array, check_broadcast, check_real
from .finger import FingerPose, link_torques, place, pose_angles
from .grasp import contact_trig, palm_offsets, tip_forces
from .hand import Hand, check_hand
from .ops import MATH_OPS, NUMPY_OPS
from .shape import Circle, Ellipse, as_shape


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


def finger_poses(hand: Hand, shape, s, c, ops=NUMPY_OPS) -> tuple[FingerPose, FingerPose]:
    """Both fingers at their contacts, from sin θ and cos θ (no trig of θ ± ψ, no arctan2).

    Finger 1 reaches P1 = (−r sin(θ+ψ), h + r cos(θ+ψ)) from (−a/2, 0), finger
    2 P2 = (r sin(θ−ψ), h + r cos(θ−ψ)) from (a/2, 0), Eqs. (3.152)–(3.163),
    with the knuckle sign S of Eqs. (3.168)/(3.169) (φ5 takes −S).  With an
    object offset e every contact moves by (e, 0); with fingertip discs the
    links reach the disc centres T_i = P_i + ρ_i n_i (:func:`contacts_and_tips`)
    and the poses carry P_i as their contact point.

    Parameters
    ----------
    hand : Hand
    shape : Circle or Ellipse
        The object (its contact points, :mod:`grasp2f.model.shape`).
    s, c : float or ndarray, shape (...)
        sin θ, cos θ.
    ops : NUMPY_OPS or MATH_OPS
        Arrays or Python floats.

    Returns
    -------
    (finger1, finger2) : FingerPose
        Quantities of shape (...).
    """
    a, k = hand.palm_width, hand.knuckle_sign
    if hand.plain:  # the thesis's placement: tips on the contacts of a centred object
        x1, y1, x2, y2 = palm_offsets(hand, shape, s, c, ops)
        h = hand.object_height
        if ops is MATH_OPS:  # floats: no errstate (its context costs more than the whole pose)
            return (place(-a / 2, x1, h + y1, *hand.finger1, k, ops),
                    place(a / 2, x2, h + y2, *hand.finger2, -k, ops))
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            f1 = place(-a / 2, x1, h + y1, *hand.finger1, k, ops)
            f2 = place(a / 2, x2, h + y2, *hand.finger2, -k, ops)
        return f1, f2
    (p1x, p1y, t1x, t1y), (p2x, p2y, t2x, t2y) = contacts_and_tips(hand, shape, s, c, ops)
    if ops is MATH_OPS:
        f1 = place(-a / 2, t1x, t1y, *hand.finger1, k, ops)
        f2 = place(a / 2, t2x, t2y, *hand.finger2, -k, ops)
    else:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            f1 = place(-a / 2, t1x, t1y, *hand.finger1, k, ops)
            f2 = place(a / 2, t2x, t2y, *hand.finger2, -k, ops)
    f1.contact_x, f1.contact_y, f2.contact_x, f2.contact_y = p1x, p1y, p2x, p2y
    return f1, f2


def contacts_and_tips(hand: Hand, shape, s, c, ops=NUMPY_OPS):
    """Contact points P_i and the link ends T_i = P_i + ρ_i n_i of both fingers, palm frame.

    The object centre is at (e, h) (``hand.object_offset``, ``hand.object_height``);
    n_i is the outward normal at contact i, (−sin(θ+ψ), cos(θ+ψ)) and
    (sin(θ−ψ), cos(θ−ψ)); ρ_i the fingertip radius (``hand.tip_radius``).

    Parameters
    ----------
    hand : Hand
    shape : Circle or Ellipse
        The object (:mod:`grasp2f.model.shape`).
    s, c : float or ndarray, shape (...)
        sin θ, cos θ.
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    ((p1x, p1y, t1x, t1y), (p2x, p2y, t2x, t2y)) : float or ndarray, shape (...)
        Lengths in the hand's unit.
    """
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    x1, y1, x2, y2 = palm_offsets(hand, shape, s, c, ops)
    e, h = hand.object_offset, hand.object_height
    p1x, p1y, p2x, p2y = e + x1, h + y1, e + x2, h + y2
    r1, r2 = hand.tip_radius
    return ((p1x, p1y, p1x - r1 * s1, p1y + r1 * c1),
            (p2x, p2y, p2x + r2 * s2, p2y + r2 * c2))


def inverse_kinematics(hand: Hand, radius, theta_rad) -> InverseKinematics:
    """Joint angles that put each fingertip on its contact point.

    Finger 1 must reach (a/2 − r sin(θ+ψ), h + r cos(θ+ψ)) from its base,
    finger 2 (−a/2 + r sin(θ−ψ), h + r cos(θ−ψ)), Eqs. (3.160)–(3.163).
    φ2 = S arccos(·) (3.168), φ5 = −S arccos(·) (3.169); φ1, φ4 from the
    atan2 of Eqs. (3.179)/(3.181) and (3.182)/(3.183), written here in the
    equivalent algebraic form of :func:`finger_poses`.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r, finite and > 0, or the object's shape.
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
    hand, shape = check_hand(hand), _shape(radius)
    t = as_real_array(theta_rad, "theta_rad")
    f1, f2 = finger_poses(hand, shape, np.sin(t), np.cos(t))
    p1, p2 = pose_angles(f1)
    p4, p5 = pose_angles(f2)
    return InverseKinematics(
        joints=np.stack([p1, p2, p4, p5], axis=-1),
        reach_margin=np.stack([f1.far, f1.near, f2.far, f2.near], axis=-1),
        reachable=np.stack([f1.ok, f2.ok], axis=-1),
    )


def forward_kinematics(hand: Hand, joints) -> np.ndarray:
    """Ends of the distal links in the palm frame, Eqs. (3.148)–(3.151).

    The fingertip for a point tip; the centre of the fingertip disc otherwise.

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


def joint_torques(hand: Hand, radius, theta_rad, forces) -> np.ndarray:
    """Normalised joint torques τ' = τ/(a F_nom), Eqs. (3.132), (4.22).

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r, finite and > 0, or the object's shape.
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


def _shape(radius):
    """The shape of a radius argument (a number > 0: a circle), checked."""
    if isinstance(radius, (Circle, Ellipse)):
        return radius
    return Circle(check_real(radius, "radius", lo=0.0, lo_open=True))


def poses_from_joints(hand: Hand, radius, theta_rad, joints) -> tuple[FingerPose, FingerPose]:
    """:class:`FingerPose` of both fingers from given joint angles (forward kinematics).

    Only the points are filled (base, middle joint J, link end T and contact
    P of :func:`contacts_and_tips`, where the IK puts them: T = P, contact
    None, for point fingertips; Eqs. 3.152–3.155); the IK fields are None.

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians (nan where unreachable).
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    a = hand.palm_width
    plain = hand.plain
    shape = as_shape(radius)
    if plain:
        x1, y1, x2, y2 = palm_offsets(hand, shape, np.sin(t), np.cos(t))
        h = hand.object_height
        pts = ((x1, h + y1, x1, h + y1), (x2, h + y2, x2, h + y2))
    else:
        pts = contacts_and_tips(hand, shape, np.sin(t), np.cos(t))
    out = []
    for l1, bx, qb, (px, py, tx, ty) in ((hand.finger1[0], -a / 2, q[..., 0], pts[0]),
                                          (hand.finger2[0], a / 2, q[..., 2], pts[1])):
        out.append(FingerPose(bx, None, None, None, None, None, None, None, None, None, bx + l1 * np.cos(qb),
                              l1 * np.sin(qb), tx, ty, None if plain else px, None if plain else py))
    return out[0], out[1]


def torques_at(hand: Hand, theta_rad, joints, forces) -> np.ndarray:
    """τ' for given joint angles: the virtual work of :func:`~grasp2f.model.finger.link_torques`.

    The links are placed from the joint angles (forward kinematics), so this is
    also a check of :func:`finger_poses` (tests: τ = Jᵀ f with J from finite
    differences of :func:`forward_kinematics`).  With a fingertip disc the
    force acts at the contact point, the link end less ρ n (n the outward
    normal at the contact), a point of the distal link.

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
    s, c = np.sin(t), np.cos(t)
    f1x, f1y, f2x, f2y = tip_forces(hand, s, c, C[..., 0], C[..., 1], C[..., 2], C[..., 3])
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    (r1, r2), plain = hand.tip_radius, hand.plain
    out: list = []
    for (l1, l2), bx, qb, qe, fx, fy, (nx, ny, rho) in (
            (hand.finger1, -hand.palm_width / 2, q[..., 0], q[..., 1], f1x, f1y, (-s1, c1, r1)),
            (hand.finger2, hand.palm_width / 2, q[..., 2], q[..., 3], f2x, f2y, (s2, c2, r2))):
        jx, jy = bx + l1 * np.cos(qb), l1 * np.sin(qb)
        tx, ty = jx + l2 * np.cos(qb + qe), jy + l2 * np.sin(qb + qe)  # the link end from the links
        pose = FingerPose(bx, None, None, None, None, None, None, None, None, None, jx, jy, tx, ty,
                          None if plain else tx - rho * nx, None if plain else ty - rho * ny)
        out += link_torques(pose, fx, fy, hand.palm_width)
    return np.stack(out, axis=-1)
