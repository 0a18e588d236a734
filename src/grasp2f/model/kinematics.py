"""The hand's kinematics: both fingers at their contacts, and the joint torques of the tip forces.

Palm frame: origin midway between the finger base joints, x_p toward the base
of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object centre at
(0, h); ψ is the angle from x_p to x_o.  Joint angles φ are measured as in
Fig. 3.10: φ1 (φ4) is the angle of link 1 from x_p, φ2 (φ5) the angle of link
2 relative to link 1, and on a three-link finger φ3 (φ6) the angle of link 3
relative to link 2; counter-clockwise positive, radians.  Joint order
everywhere: :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`, (1, 2, 4, 5)
for two two-link fingers, (1, 2, 3, 4, 5, 6) for two three-link fingers.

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
from .finger import FingerPose, Pose, ThreeLinkPose, angles_of, place, place_three, posture_direction, torques_of
from .grasp import contact_trig, palm_offsets, tip_forces
from .hand import Hand, check_hand
from .ops import MATH_OPS, NUMPY_OPS
from .shape import Circle, Ellipse, as_shape


@dataclass(frozen=True)
class InverseKinematics:
    """Result of :func:`inverse_kinematics`.

    Attributes
    ----------
    joints : ndarray, shape (..., n)
        The joint angles of :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`
        ((φ1, φ2, φ4, φ5) for two-link fingers) in radians, wrapped to
        (−π, π]; nan where the finger cannot reach its contact.
    reach_margin : ndarray, shape (..., 4)
        Length-unit margins (finger 1 too far, finger 1 too close, finger 2
        too far, finger 2 too close): (l1 + l2) − d and d − |l1 − l2|, with d
        the base-to-contact distance (a three-link finger: the distance from
        the base to the distal joint, which links 1–2 reach).  The arccos of Eq. (3.168)/(3.169) exists
        exactly where both margins of a finger are ≥ 0.
    reachable : ndarray of bool, shape (..., 2)
        Whether finger 1, 2 can reach its contact.
    """

    joints: np.ndarray
    reach_margin: np.ndarray
    reachable: np.ndarray


def finger_poses(hand: Hand, shape, s, c, ops=NUMPY_OPS) -> tuple[Pose, Pose]:
    """Both fingers at their contacts, from sin θ and cos θ (no trig of θ ± ψ, no arctan2).

    Finger 1 reaches P1 = (−r sin(θ+ψ), h + r cos(θ+ψ)) from (−a/2, 0), finger
    2 P2 = (r sin(θ−ψ), h + r cos(θ−ψ)) from (a/2, 0), Eqs. (3.152)–(3.163),
    with the knuckle sign S of Eqs. (3.168)/(3.169) (φ5 takes −S).  With an
    object offset e every contact moves by (e, 0); with fingertip discs the
    links reach the disc centres T_i = P_i + ρ_i n_i (:func:`contacts_and_tips`)
    and the poses carry P_i as their contact point.  A three-link finger's
    distal link is set by its posture γ_i (``hand.posture_deg``,
    :func:`~grasp2f.model.finger.posture_direction`) and links 1–2 reach its
    joint J_2 = T_i − l_i3 d_i (:func:`~grasp2f.model.finger.place_three`).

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
    (finger1, finger2) : FingerPose or ThreeLinkPose
        Quantities of shape (...).
    """
    a, k = hand.palm_width, hand.knuckle_sign
    (l11, l12), (l21, l22) = hand.finger1[:2], hand.finger2[:2]
    if hand.plain:  # the thesis's placement: tips on the contacts of a centred object
        x1, y1, x2, y2 = palm_offsets(hand, shape, s, c, ops)
        h = hand.object_height
        if ops is MATH_OPS:  # floats: no errstate (its context costs more than the whole pose)
            return (place(-a / 2, x1, h + y1, l11, l12, k, ops),
                    place(a / 2, x2, h + y2, l21, l22, -k, ops))
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            f1 = place(-a / 2, x1, h + y1, l11, l12, k, ops)
            f2 = place(a / 2, x2, h + y2, l21, l22, -k, ops)
        return f1, f2
    (p1x, p1y, t1x, t1y), (p2x, p2y, t2x, t2y) = contacts_and_tips(hand, shape, s, c, ops)
    if hand.three_link:
        if ops is MATH_OPS:
            return _poses_three(hand, s, c, (p1x, p1y, t1x, t1y), (p2x, p2y, t2x, t2y), ops)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return _poses_three(hand, s, c, (p1x, p1y, t1x, t1y), (p2x, p2y, t2x, t2y), ops)
    if ops is MATH_OPS:
        f1 = place(-a / 2, t1x, t1y, l11, l12, k, ops)
        f2 = place(a / 2, t2x, t2y, l21, l22, -k, ops)
    else:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            f1 = place(-a / 2, t1x, t1y, l11, l12, k, ops)
            f2 = place(a / 2, t2x, t2y, l21, l22, -k, ops)
    f1.contact_x, f1.contact_y, f2.contact_x, f2.contact_y = p1x, p1y, p2x, p2y
    return f1, f2


def _poses_three(hand: Hand, s, c, pts1, pts2, ops) -> tuple[Pose, Pose]:
    """Both fingers at contacts and link ends already computed, some finger with three links."""
    a, k = hand.palm_width, hand.knuckle_sign
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    out: list[Pose] = []
    for finger, links, bx, sign, (px, py, tx, ty), (sf, cf), gamma in (
            (1, hand.finger1, -a / 2, k, pts1, (s1, c1), hand.posture_deg[0]),
            (2, hand.finger2, a / 2, -k, pts2, (s2, c2), hand.posture_deg[1])):
        if len(links) == 3:
            dx, dy = posture_direction(finger, sf, cf, gamma * _RAD)
            out.append(place_three(bx, tx, ty, px, py, dx, dy, links[0], links[1], links[2], sign, ops))
        else:
            pose = place(bx, tx, ty, links[0], links[1], sign, ops)
            pose.contact_x, pose.contact_y = px, py
            out.append(pose)
    return out[0], out[1]


_RAD = np.pi / 180.0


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
    return InverseKinematics(
        joints=np.stack([*angles_of(f1), *angles_of(f2)], axis=-1),
        reach_margin=np.stack([f1.far, f1.near, f2.far, f2.near], axis=-1),
        reachable=np.stack([f1.ok, f2.ok], axis=-1),
    )


def _fingers(hand: Hand, q):
    """Per finger: (link lengths, base x, its joint angles from ``q[..., :]`` in :attr:`Hand.joints` order)."""
    n1 = len(hand.finger1)
    a = hand.palm_width
    return ((hand.finger1, -a / 2, [q[..., m] for m in range(n1)]),
            (hand.finger2, a / 2, [q[..., n1 + m] for m in range(len(hand.finger2))]))


def _chain(bx, links, angles):
    """Points of a planar chain from its relative joint angles: [(x, y) of each joint after the base …, link end]
    and the absolute angle of each link (Eqs. 3.148–3.151, the base on the palm line at x = bx)."""
    pts, cums, cum = [], [], None
    x = y = None
    for length, q in zip(links, angles):
        cum = q if cum is None else cum + q
        if x is None:
            x, y = bx + length * np.cos(cum), length * np.sin(cum)
        else:
            x, y = x + length * np.cos(cum), y + length * np.sin(cum)
        pts.append((x, y))
        cums.append(cum)
    return pts, cums


def forward_kinematics(hand: Hand, joints) -> np.ndarray:
    """Ends of the distal links in the palm frame, Eqs. (3.148)–(3.151).

    The fingertip for a point tip; the centre of the fingertip disc otherwise.

    Parameters
    ----------
    hand : Hand
    joints : array_like, shape (..., n)
        The angles of the joints :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`
        in that order ((φ1, φ2, φ4, φ5) for two-link fingers) in radians;
        finite, or nan (an unreachable finger, as :func:`inverse_kinematics`
        gives), which gives nan.

    Returns
    -------
    ndarray, shape (..., 2, 2)
        ``[..., i, :]`` is (x_p, y_p) of fingertip i+1.

    Raises
    ------
    ModelError
        ``hand`` not a Hand, or ``joints`` not real numbers of shape (..., n).
    """
    hand = check_hand(hand)
    q = as_real_array(joints, "joints", nan_ok=True, last_axis=len(hand.joints))
    tips = []
    for links, bx, angles in _fingers(hand, q):
        cums = _cumulative(angles)
        sx, sy = links[0] * np.cos(cums[0]), links[0] * np.sin(cums[0])
        for length, cum in zip(links[1:], cums[1:]):
            sx, sy = sx + length * np.cos(cum), sy + length * np.sin(cum)
        tips.append(np.stack([sx + bx, sy], -1))
    return np.stack(tips, axis=-2)


def _cumulative(angles):
    """The absolute angle of each link: φ_1, φ_1 + φ_2, …, summed left to right."""
    out = [angles[0]]
    for q in angles[1:]:
        out.append(out[-1] + q)
    return out


def fingertip_jacobians(hand: Hand, joints) -> np.ndarray:
    """∂P_i/∂φ_j of each joint's own fingertip, palm frame.

    Row j of the result is the velocity of the fingertip of joint j's finger
    per unit rate of joint j; projected on (û_n, û_t) these are the elements
    j_ikl of Eqs. (5.42)–(5.49).

    Returns
    -------
    ndarray, shape (..., n, 2)
        Joints :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>` ((1, 2, 4, 5) for
        two-link fingers) by (x_p, y_p).
    """
    q = np.asarray(joints, float)
    rows = []
    for links, _, angles in _fingers(hand, q):
        cums = _cumulative(angles)
        for k in range(len(links)):
            sx, sy = links[k] * np.sin(cums[k]), links[k] * np.cos(cums[k])
            for length, cum in zip(links[k + 1:], cums[k + 1:]):
                sx, sy = sx + length * np.sin(cum), sy + length * np.cos(cum)
            rows.append(np.stack([-sx, sy], -1))
    return np.stack(rows, axis=-2)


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
    ndarray, shape (..., n)
        τ' of the joints :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`
        ((1, 2, 4, 5) for two-link fingers); nan where a finger cannot reach.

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


def poses_from_joints(hand: Hand, radius, theta_rad, joints) -> tuple[Pose, Pose]:
    """The poses of both fingers from given joint angles (forward kinematics).

    Only the points are filled (base, the joints between links, link end T
    and contact P of :func:`contacts_and_tips`, where the IK puts them: T = P,
    contact None, for point fingertips of a two-link hand; Eqs. 3.152–3.155);
    the IK fields are None.

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., n)
        The angles of :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>` in radians
        (nan where unreachable).
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    plain = hand.plain
    shape = as_shape(radius)
    if plain:
        x1, y1, x2, y2 = palm_offsets(hand, shape, np.sin(t), np.cos(t))
        h = hand.object_height
        pts = ((x1, h + y1, x1, h + y1), (x2, h + y2, x2, h + y2))
    else:
        pts = contacts_and_tips(hand, shape, np.sin(t), np.cos(t))
    out: list[Pose] = []
    for (links, bx, angles), (px, py, tx, ty) in zip(_fingers(hand, q), pts):
        joints_at, _ = _chain(bx, links[:-1], angles[:-1])
        out.append(_pose_at(bx, joints_at, tx, ty, None if plain else px, None if plain else py))
    return out[0], out[1]


def _pose_at(bx, joints_at, tx, ty, px, py) -> Pose:
    """A pose holding only points: the joints between links (one or two), the link end, the contact."""
    (jx, jy) = joints_at[0]
    if len(joints_at) == 1:
        return FingerPose(bx, None, None, None, None, None, None, None, None, None, jx, jy, tx, ty, px, py)
    (dx, dy) = joints_at[1]
    chain = FingerPose(bx, None, None, None, None, None, None, None, None, None, jx, jy, dx, dy)
    return ThreeLinkPose(chain, dx, dy, tx, ty, tx if px is None else px, ty if py is None else py, None, None)


def torques_at(hand: Hand, theta_rad, joints, forces) -> np.ndarray:
    """τ' for given joint angles: the virtual work of :func:`~grasp2f.model.finger.torques_of`.

    The links are placed from the joint angles (forward kinematics), so this is
    also a check of :func:`finger_poses` (tests: τ = Jᵀ f with J from finite
    differences of :func:`forward_kinematics`).  With a fingertip disc the
    force acts at the contact point, the link end less ρ n (n the outward
    normal at the contact), a point of the distal link.

    Parameters
    ----------
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., n)
        The angles of :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`.
    forces : array_like, shape (..., 4)
        (C'1n, C'1t, C'2n, C'2t).

    Returns
    -------
    ndarray, shape (..., n)
        τ' of the joints :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>`.
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    C = np.asarray(forces, float)
    s, c = np.sin(t), np.cos(t)
    f1x, f1y, f2x, f2y = tip_forces(hand, s, c, C[..., 0], C[..., 1], C[..., 2], C[..., 3])
    s1, c1, s2, c2 = contact_trig(hand, s, c)
    (r1, r2), plain = hand.tip_radius, hand.plain
    out: list = []
    for (links, bx, angles), fx, fy, (nx, ny, rho) in zip(_fingers(hand, q), (f1x, f2x), (f1y, f2y),
                                                           ((-s1, c1, r1), (s2, c2, r2))):
        pts, _ = _chain(bx, links, angles)  # the link end from the links
        tx, ty = pts[-1]
        pose = _pose_at(bx, pts[:-1], tx, ty, None if plain else tx - rho * nx, None if plain else ty - rho * ny)
        out += torques_of(pose, fx, fy, hand.palm_width)
    return np.stack(out, axis=-1)
