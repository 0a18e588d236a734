"""Clearance: the fingers can take the pose without passing through anything.

The thesis leaves interference between fingers and object as future work
(§6.3: "checking the inverse kinematic solution to account for interferences
between the object and the fingers").  Here the links are zero-thickness
segments in the palm frame (docs/model.md §1, §7): bases B_i = (∓a/2, 0), middle joints
J_i, link ends T_i (the contacts P_i, or the centres P_i + ρ_i n_i of fingertip
discs), object centre C = (e, h).
A pose is clear when, for each finger i,

1. **proximal link vs object**: dist(B_i J_i, C) ≥ r — the segment stays out
   of the open disc;
2. **distal link vs object**: (J_i − P_i)·(P_i − C) ≥ 0 — the link arrives
   from the outer side of the tangent line at its contact, so (the disc being
   convex and lying on the inner side) it meets the object at P_i only;
3. **palm**: y(J_i) ≥ 0 — the middle joint on the object's side of the palm
   line (B_i, P_i are there already, since h > r);

and 4. **fingers 1–2**: no link of finger 1 crosses or touches a link of
finger 2.

Each row has a continuous margin that changes sign exactly on the boundary of
its condition, in length units, so the θ-endpoints are found by the same exact
root refinement as every other family:

============  ========================================================
row           margin
============  ========================================================
proximal      dist(B_i J_i, C) − r
distal        (J_i − P_i)·(P_i − C) / l_i2  =  r cos γ_i, γ_i the angle
              between the distal link (tip to joint) and the outward normal
              at the contact
palm          y(J_i)
fingers 1–2   per pair of links ab, cd (four pairs):
              max(d_ab(c) d_ab(d), d_cd(a) d_cd(b)) / r, with d_ab(p) the
              signed distance of p from the line through a, b
============  ========================================================

Two segments in general position meet exactly when each one's end points lie
on opposite sides of (or on) the other's line, i.e. when both products are
≤ 0; the pair margin is positive exactly when they are apart (collinear
overlaps aside, where it is 0: touching).  Where a finger cannot reach its
contact the pose does not exist and its rows are nan (the reach row binds).
"""

from __future__ import annotations

__all__ = ["CLEARANCE_ROWS", "link_points", "clearance_margins", "clearance_columns", "pose_clearance"]


import numpy as np

from .finger import FingerPose
from .grasp import contact_points
from .hand import Hand
from .kinematics import contacts_and_tips, poses_from_joints
from .ops import NUMPY_OPS
from .shape import Circle, Ellipse, as_shape

CLEARANCE_ROWS = (
    (1, "proximal"), (1, "distal"), (1, "palm"),
    (2, "proximal"), (2, "distal"), (2, "palm"),
    (12, "proximal–proximal"), (12, "proximal–distal"), (12, "distal–proximal"), (12, "distal–distal"),
)
"""(finger or 12 for the pair, side) of each clearance row, in margin order."""


def link_points(hand: Hand, radius, theta_rad, joints) -> np.ndarray:
    """Base, middle joint and fingertip of both fingers, palm frame.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r.
    theta_rad : array_like, shape (...)
        Grasp angle θ in radians.
    joints : array_like, shape (..., 4)
        (φ1, φ2, φ4, φ5) in radians from :func:`~grasp2f.inverse_kinematics`
        at the same θ (nan where unreachable).

    Returns
    -------
    ndarray, shape (..., 2, 3, 2)
        ``[..., i, k, :]`` is (x_p, y_p) of point k (0 base B, 1 middle joint
        J, 2 the end of the distal link) of finger i+1.  The link end is the
        contact point of Eqs. (3.152)–(3.155), where the IK puts it, or with a
        fingertip disc of radius ρ its centre P + ρ n.
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    a = hand.palm_width
    l11, l21 = hand.finger1[0], hand.finger2[0]
    shape = np.broadcast_shapes(t.shape, q.shape[:-1])
    b1 = np.broadcast_to(np.array([-a / 2, 0.0]), shape + (2,))
    b2 = np.broadcast_to(np.array([a / 2, 0.0]), shape + (2,))
    j1 = b1 + l11 * np.stack([np.cos(q[..., 0]), np.sin(q[..., 0])], -1)
    j2 = b2 + l21 * np.stack([np.cos(q[..., 2]), np.sin(q[..., 2])], -1)
    if hand.plain:
        p = np.broadcast_to(contact_points(hand, radius, t), shape + (2, 2))
    else:  # the link ends: the fingertip-disc centres
        tips = contacts_and_tips(hand, as_shape(radius), np.sin(t), np.cos(t))
        p = np.broadcast_to(np.stack([np.stack(tip[2:], -1) for tip in tips], -2), shape + (2, 2))
    f1 = np.stack([b1, j1, p[..., 0, :]], -2)
    f2 = np.stack([b2, j2, p[..., 1, :]], -2)
    return np.stack([f1, f2], -3)


def clearance_margins(hand: Hand, radius, theta_rad, joints) -> np.ndarray:
    """Margins of the clearance rows (:data:`CLEARANCE_ROWS`), length units, shape (..., 10).

    :func:`clearance_columns` stacked on the last axis; see there.
    """
    cols = clearance_columns(hand, radius, theta_rad, joints)
    return np.stack(cols, axis=-1)


def clearance_columns(hand: Hand, radius, theta_rad, joints) -> list[np.ndarray]:
    """Margins of the clearance rows (:data:`CLEARANCE_ROWS`), length units.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r (< h, the object height).
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., 4)
        IK joint angles at θ (radians, nan where unreachable).

    Returns
    -------
    list of 10 ndarray, each of shape (...)
        In :data:`CLEARANCE_ROWS` order; ≥ 0 where the row holds; nan where a
        finger it involves cannot reach.
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    f1, f2 = poses_from_joints(hand, radius, t, q)
    cols = pose_clearance(hand, as_shape(radius), f1, f2)
    shape = np.broadcast_shapes(t.shape, q.shape[:-1])
    return [np.broadcast_to(c, shape) for c in cols]


def pose_clearance(hand: Hand, shape: Circle | Ellipse, f1: FingerPose, f2: FingerPose, ops=NUMPY_OPS) -> list:
    """The clearance margins from the link points of both fingers (the one formula of the rows).

    Parameters
    ----------
    hand : Hand
    shape : Circle or Ellipse
        The object: what the links must stay outside (:mod:`grasp2f.model.shape`).
    f1, f2 : FingerPose
        From :func:`~grasp2f.model.kinematics.finger_poses` or
        :func:`~grasp2f.model.kinematics.poses_from_joints` (only the points are read).
    ops : NUMPY_OPS or MATH_OPS
        Arrays or Python floats.

    Returns
    -------
    list of 10 float or ndarray, each of shape (...)
        In :data:`CLEARANCE_ROWS` order.
    """
    if ops is not NUMPY_OPS:  # floats: no errstate context (it costs more than the rows)
        return _pose_clearance(hand, shape, f1, f2, ops)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return _pose_clearance(hand, shape, f1, f2, ops)


def _pose_clearance(hand: Hand, shape: Circle | Ellipse, f1: FingerPose, f2: FingerPose, ops) -> list:
    """:func:`pose_clearance` without the errstate context."""
    h, r, e = hand.object_height, shape.reference_length, hand.object_offset
    (l11, l12), (l21, l22) = hand.finger1, hand.finger2
    tilt = hand.tilt_trig
    out = []
    for f, l2 in ((f1, l12), (f2, l22)):
        jx, jy = f.joint_x, f.joint_y
        px, py = f.contact  # the distal link arrives at the contact (through its fingertip disc, if any)
        out += [shape.link_margin(f.base_x, 0.0, jx, jy, e, h, ops, tilt),
                shape.arrival_margin(jx, jy, px, py, e, h, l2, ops, tilt),
                jy]
    # the four links' unit directions; the signed distance (left positive) of a point p from the line
    # through a with unit direction u is u_x (p_y − a_y) − u_y (p_x − a_x); the proximal lines pass
    # through the bases, on the palm line y = 0, where p_y − 0 is p_y (the same bits: not computed)
    b1, j1x, j1y, t1x, t1y = f1.base_x, f1.joint_x, f1.joint_y, f1.tip_x, f1.tip_y
    b2, j2x, j2y, t2x, t2y = f2.base_x, f2.joint_x, f2.joint_y, f2.tip_x, f2.tip_y
    p1x, p1y = (j1x - b1) / l11, j1y / l11
    d1x, d1y = (t1x - j1x) / l12, (t1y - j1y) / l12
    p2x, p2y = (j2x - b2) / l21, j2y / l21
    d2x, d2y = (t2x - j2x) / l22, (t2y - j2y) / l22
    # finger 2's points B2, J2, T2 against finger 1's proximal and distal lines, and the other way round
    side1 = ((p1x * 0.0 - p1y * (b2 - b1), p1x * j2y - p1y * (j2x - b1), p1x * t2y - p1y * (t2x - b1)),
             (d1x * (0.0 - j1y) - d1y * (b2 - j1x), d1x * (j2y - j1y) - d1y * (j2x - j1x),
              d1x * (t2y - j1y) - d1y * (t2x - j1x)))
    side2 = ((p2x * 0.0 - p2y * (b1 - b2), p2x * j1y - p2y * (j1x - b2), p2x * t1y - p2y * (t1x - b2)),
             (d2x * (0.0 - j2y) - d2y * (b1 - j2x), d2x * (j1y - j2y) - d2y * (j1x - j2x),
              d2x * (t1y - j2y) - d2y * (t1x - j2x)))
    maximum = ops.maximum
    for k1 in (0, 1):  # proximal, distal link of finger 1
        for k2 in (0, 1):  # … of finger 2
            u = side1[k1][k2] * side1[k1][k2 + 1]
            v = side2[k2][k1] * side2[k2][k1 + 1]
            out.append(maximum(u, v) / r)
    return out
