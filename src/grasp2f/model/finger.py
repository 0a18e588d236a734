"""A finger: a planar chain of links from a base joint on the palm to the fingertip.

A finger is the thesis's two-link chain (Fig. 3.10) or a three-link chain
(§6.3's future work) whose distal link is set by its posture.  A finger answers
"place my tip at this contact" (:func:`place`, :func:`place_three`: the joint
angles as sines and cosines, the link points, the reach margins) and "what
torques does a tip force cost my joints" (:func:`link_torques`,
:func:`three_link_torques`: virtual work, Eq. 3.132).  :func:`angles_of`,
:func:`torques_of` and :func:`points_of` answer for either kind of pose.
Joint angles are as in Fig. 3.10: the base angle from the palm x-axis, each
further angle relative to the previous link, counter-clockwise positive,
radians.
"""

from __future__ import annotations

__all__ = ["FingerPose", "place", "pose_angles", "link_torques", "ThreeLinkPose", "place_three", "three_link_angles",
           "three_link_torques", "posture_direction", "Pose", "angles_of", "torques_of", "points_of"]

import math
from dataclasses import dataclass
from typing import Any

from .ops import NUMPY_OPS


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
        The end of the distal link, which the IK places: the contact point P
        for a point fingertip, the centre T = P + ρ n of a fingertip disc of
        radius ρ (n the outward normal at P).
    contact_x, contact_y : float or ndarray or None
        The contact point P, where the fingertip touches the object and the
        contact force acts; None when it is the tip (ρ = 0).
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
    contact_x: Any = None
    contact_y: Any = None

    @property
    def contact(self) -> tuple[Any, Any]:
        """The contact point P (palm frame): where the force acts; the tip when no disc."""
        if self.contact_x is None:
            return self.tip_x, self.tip_y
        return self.contact_x, self.contact_y


def place(base_x, tip_x, tip_y, l1, l2, elbow_sign, ops=NUMPY_OPS) -> FingerPose:
    """Put the tip of a two-link finger on (tip_x, tip_y): its inverse kinematics, with algebra.

    One sqrt for d, one for sin φ2, no trig.  The base is at (base_x, 0);
    ``elbow_sign`` is the knuckle sign S of Eqs. (3.168)/(3.169) (finger 2
    takes −S).  Floats or arrays of one shape (...), ``ops`` to match.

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


def pose_angles(pose: FingerPose, ops=NUMPY_OPS):
    """(base angle, elbow angle) of a :class:`FingerPose` in radians, base angle in (−π, π]."""
    q1 = ops.arctan2(pose.sin1, pose.cos1)
    q2 = ops.arctan2(pose.sin2, pose.cos2)
    return q1, q2


def link_torques(pose: FingerPose, fx, fy, palm_width: float):
    """τ' of a finger's two joints for the force (fx, fy) its tip applies to the object, palm frame.

    The force acts at the contact point P as a point of the distal link
    (P = the tip for a point fingertip; for a fingertip disc P, not its
    centre): by virtual work (Eq. 3.132) τ_j = (∂P/∂φ_j) · f, i.e.
    τ_elbow = (P − J) × f, τ_base = (J − B) × f + τ_elbow, divided by the
    palm width a (Eq. 4.22); counter-clockwise positive.  nan where the
    finger cannot reach.

    Returns
    -------
    (tau_base, tau_elbow) : float or ndarray, shape (...)
    """
    px, py = pose.contact
    te = (px - pose.joint_x) * fy - (py - pose.joint_y) * fx
    tb = (pose.joint_x - pose.base_x) * fy - pose.joint_y * fx + te
    return tb / palm_width, te / palm_width


@dataclass(slots=True)
class ThreeLinkPose:
    """A three-link finger at its contact: the first two links (a :class:`FingerPose` reaching the
    distal joint) and the distal link, fixed by its posture.

    Attributes (float or ndarray, shape (...); palm frame)
    ----------
    chain : FingerPose
        Links 1 and 2 from the base to the distal joint J_2 (their reach margins,
        angles φ_1, φ_2 and middle joint J_1).
    distal_x, distal_y : float or ndarray
        The distal joint J_2 = T − l_3 d, d the unit direction of the distal link.
    tip_x, tip_y : float or ndarray
        T, the end of the distal link (the contact point, or a fingertip disc's centre).
    contact_x, contact_y : float or ndarray
        The contact point P, where the force acts.
    cos3, sin3 : float or ndarray
        cos and sin of φ_3, the distal link's angle relative to link 2 (nan where not reachable).
    """

    chain: FingerPose
    distal_x: Any
    distal_y: Any
    tip_x: Any
    tip_y: Any
    contact_x: Any
    contact_y: Any
    cos3: Any
    sin3: Any

    # the reach of links 1–2 to the distal joint is the finger's reach (the same rows as a two-link finger's)
    @property
    def base_x(self) -> float:
        """x of the base joint (on the palm line)."""
        return self.chain.base_x

    @property
    def far(self) -> Any:
        """(l1 + l2) − |J_2 − B|: links 1–2 reach the distal joint (≥ 0)."""
        return self.chain.far

    @property
    def near(self) -> Any:
        """|J_2 − B| − |l1 − l2| (≥ 0)."""
        return self.chain.near

    @property
    def ok(self) -> Any:
        """The finger reaches (both margins ≥ 0)."""
        return self.chain.ok

    @property
    def contact(self) -> tuple[Any, Any]:
        """The contact point P (palm frame), where the force acts."""
        return self.contact_x, self.contact_y


Pose = FingerPose | ThreeLinkPose
"""A finger at its contact: two links (:class:`FingerPose`) or three (:class:`ThreeLinkPose`)."""


def place_three(base_x, tip_x, tip_y, contact_x, contact_y, dir_x, dir_y, l1, l2, l3, elbow_sign,
                ops=NUMPY_OPS) -> ThreeLinkPose:
    """Put the tip of a three-link finger on (tip_x, tip_y) with its distal link along (dir_x, dir_y).

    The posture fixes the distal link: its joint is J_2 = T − l_3 d (d a unit
    vector, from the distal joint to the tip); links 1 and 2 reach J_2 by
    :func:`place` with the knuckle sign S.  φ_3 is the angle of d relative to
    link 2: cos φ_3 = u_2 · d, sin φ_3 = u_2 × d, u_2 = (J_2 − J_1)/l_2.

    Parameters
    ----------
    base_x : float
        x of the base joint (on the palm line, y = 0).
    tip_x, tip_y, contact_x, contact_y : float or ndarray, shape (...)
        The link end T and the contact point P (equal for a point fingertip).
    dir_x, dir_y : float or ndarray, shape (...)
        d, unit direction of the distal link (joint → tip).
    l1, l2, l3 : float
        Link lengths > 0.
    elbow_sign : int
        S of links 1–2 (Eqs. 3.168/3.169).

    Returns
    -------
    ThreeLinkPose
    """
    jx, jy = tip_x - l3 * dir_x, tip_y - l3 * dir_y
    chain = place(base_x, jx, jy, l1, l2, elbow_sign, ops)
    ux, uy = (jx - chain.joint_x) / l2, (jy - chain.joint_y) / l2
    undefined = ops.nan_unless(chain.ok, 0.0)  # the pose, its torques and rows: nan where links 1–2 cannot reach
    return ThreeLinkPose(chain, jx + undefined, jy + undefined, tip_x, tip_y, contact_x, contact_y,
                         ux * dir_x + uy * dir_y, ux * dir_y - uy * dir_x)


def three_link_angles(pose: ThreeLinkPose, ops=NUMPY_OPS):
    """(φ_1, φ_2, φ_3) of a :class:`ThreeLinkPose` in radians, each in (−π, π]."""
    q1, q2 = pose_angles(pose.chain, ops)
    return q1, q2, ops.arctan2(pose.sin3, pose.cos3)


def three_link_torques(pose: ThreeLinkPose, fx, fy, palm_width: float):
    """τ' of a three-link finger's joints for the force (fx, fy) its tip applies to the object.

    The force acts at the contact point P, a point of the distal link; by
    virtual work τ_j = (∂P/∂φ_j) · f = (P − O_j) × f, O_j the joint's
    position (the base B, J_1, J_2), divided by the palm width a (Eq. 4.22).
    Summed link by link from the tip, as :func:`link_torques` does:
    τ_3 = (P − J_2) × f, τ_2 = (J_2 − J_1) × f + τ_3, τ_1 = (J_1 − B) × f + τ_2;
    nan where links 1–2 cannot reach the distal joint.

    Returns
    -------
    (tau1, tau2, tau3) : float or ndarray, shape (...)
    """
    px, py = pose.contact_x, pose.contact_y
    c = pose.chain
    t3 = (px - pose.distal_x) * fy - (py - pose.distal_y) * fx
    t2 = (pose.distal_x - c.joint_x) * fy - (pose.distal_y - c.joint_y) * fx + t3
    t1 = (c.joint_x - c.base_x) * fy - c.joint_y * fx + t2
    return t1 / palm_width, t2 / palm_width, t3 / palm_width


def posture_direction(finger: int, s, c, posture_rad: float):
    """d, the unit direction (joint → tip) of a distal link set at posture γ to the inward contact normal.

    Parameters
    ----------
    finger : {1, 2}
    s, c : float or ndarray, shape (...)
        sin and cos of the contact's rotated grasp angle (θ + ψ for finger 1,
        θ − ψ for finger 2): inward normals (s, −c) and (−s, −c).
    posture_rad : float
        γ, counter-clockwise from the inward normal for finger 1, clockwise
        for finger 2 (a mirrored hand has mirrored postures); radians.

    Returns
    -------
    (dx, dy) : float or ndarray, shape (...)
    """
    cg, sg = math.cos(posture_rad), math.sin(posture_rad)
    if finger == 1:
        return cg * s + sg * c, sg * s - cg * c
    return -(cg * s + sg * c), sg * s - cg * c


def angles_of(pose: Pose, ops=NUMPY_OPS) -> tuple:
    """The joint angles of a finger's pose, base joint first, radians in (−π, π]: (φ1, φ2) or (φ1, φ2, φ3)."""
    if isinstance(pose, ThreeLinkPose):
        return three_link_angles(pose, ops)
    return pose_angles(pose, ops)


def torques_of(pose: Pose, fx, fy, palm_width: float) -> tuple:
    """τ' of a finger's joints, base joint first, for the force (fx, fy) its tip applies to the object.

    :func:`link_torques` or :func:`three_link_torques`: the virtual work of the
    force at the contact point as a point of the distal link (Eq. 3.132),
    divided by the palm width (Eq. 4.22).
    """
    if isinstance(pose, ThreeLinkPose):
        return three_link_torques(pose, fx, fy, palm_width)
    return link_torques(pose, fx, fy, palm_width)


def points_of(pose: Pose) -> list[tuple[Any, Any]]:
    """The chain's points, palm frame: the base, each joint between links, the end of the distal link.

    [B, J, T] for two links, [B, J_1, J_2, T] for three (T the contact point,
    or the fingertip disc's centre).
    """
    if isinstance(pose, ThreeLinkPose):
        c = pose.chain
        return [(c.base_x, 0.0), (c.joint_x, c.joint_y), (pose.distal_x, pose.distal_y), (pose.tip_x, pose.tip_y)]
    return [(pose.base_x, 0.0), (pose.joint_x, pose.joint_y), (pose.tip_x, pose.tip_y)]
