"""Clearance: the fingers can take the pose without passing through anything.

The thesis leaves interference between fingers and object as future work
(§6.3: "checking the inverse kinematic solution to account for interferences
between the object and the fingers").  Here the links are zero-thickness
segments in the palm frame (docs/model.md §1, §7; of a width, below): bases B_i = (∓a/2, 0), middle joints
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

A three-link finger (B_i, J_i1, J_i2, T_i) has the same rules for its links
and joints: links 1 and 2 (B J_1 and J_1 J_2, "proximal" and "middle") stay
out of the object by rule 1, the distal link J_2 T arrives by rule 2, both
joints J_1, J_2 are above the palm (rows "palm joint 2" and "palm joint 3",
"… 5" and "… 6" on finger 2), and rule 4 takes every pair of links of the two
fingers (:func:`clearance_rows`).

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

**Link widths and fingertip discs** (``hand.link_width`` w_i, ``hand.tip_radius``
ρ_i).  A link of width w is a capsule, the points within w/2 of its segment; a
fingertip disc the points within ρ of its centre T_i.  Two such parts are
clear exactly when their core sets (segment, point) are at least the sum of
their radii apart, so every row is a distance less radii
(:mod:`grasp2f.model.distance`):

=====================  ====================================================
row                    margin
=====================  ====================================================
proximal, middle       the shape's ``link_margin`` with width w_i: dist(link,
                       C) − r − w_i/2 (circle); for the ellipse the segment's
                       signed separation D − w_i/2
                       (:meth:`~grasp2f.model.shape.Ellipse.link_margin`)
distal                 unchanged: the tangent-line rule (the disc touches the
                       object at P_i by design)
palm, palm joint j     y(J) − w_i/2
tip disc palm          y(T_i) − ρ_i (a row when ρ_i > 0)
fingers 1–2            per pair of links: S − (w_1 + w_2)/2, S the segments'
                       signed distance (:func:`~grasp2f.model.distance.segment_segment_margin`:
                       the distance when they do not cross, minus the least
                       end-point-to-segment distance when they cross, the
                       crossing told by the sign test above)
tip disc 1 (ρ_1 > 0)   per link of finger 2: dist(T_1, link) − ρ_1 − w_2/2
tip disc 2 (ρ_2 > 0)   per link of finger 1: dist(T_2, link) − ρ_2 − w_1/2
tip discs (both > 0)   |T_1 − T_2| − ρ_1 − ρ_2
=====================  ====================================================

Each is continuous and changes sign exactly where the parts touch: S passes
from apart to crossing only through a configuration where an end point of one
segment lies on the other, where the distance is 0 on both sides.  With zero
widths (w_1 + w_2 = 0 for a pair) the rows are the zero-width ones above, bit
for bit; with point tips there are no disc rows.  Not checked: the round end
of a distal capsule wider than its disc (w_i/2 > ρ_i) against the palm, and
the distal capsule against the object beyond the tangent-line rule.
"""

from __future__ import annotations

__all__ = ["CLEARANCE_ROWS", "TIP_DISC", "clearance_rows", "link_points", "chain_points", "clearance_margins",
           "clearance_columns", "pose_clearance"]


import numpy as np

from ..errors import ModelError
from .distance import signed_distance, unit_segment_d2
from .finger import Pose, points_of
from .grasp import contact_points
from .hand import Hand, finger_joints
from .kinematics import contacts_and_tips, poses_from_joints
from .ops import NUMPY_OPS
from .shape import Circle, Ellipse, as_shape

CLEARANCE_ROWS = (
    (1, "proximal"), (1, "distal"), (1, "palm"),
    (2, "proximal"), (2, "distal"), (2, "palm"),
    (12, "proximal–proximal"), (12, "proximal–distal"), (12, "distal–proximal"), (12, "distal–distal"),
)
"""(finger or 12 for the pair, side) of each clearance row of a two-link hand, in margin order."""

_LINKS = {2: ("proximal", "distal"), 3: ("proximal", "middle", "distal")}
TIP_DISC = "tip disc"
"""The fingertip disc's part in the side of a clearance row ("tip disc palm", "tip disc–proximal", …)."""


def clearance_rows(hand: Hand) -> tuple[tuple[int, str], ...]:
    """(finger or 12 for the pair, side) of each clearance row of ``hand``, in margin order.

    :data:`CLEARANCE_ROWS` for two two-link fingers without fingertip discs.
    Per finger: each link but the distal one against the object ("proximal",
    "middle"), the distal link's arrival ("distal"), the joints between links
    above the palm ("palm" for a two-link finger's one; "palm joint j" for a
    three-link finger's two, j its joint number), and with a fingertip disc
    (ρ_i > 0) the disc above the palm ("tip disc palm"); then the pairs of
    links of the two fingers, finger 1's link first, in link order; then,
    with discs, disc 1 against each link of finger 2 ("tip disc–proximal", …),
    each link of finger 1 against disc 2 ("proximal–tip disc", …) and, with
    both discs, disc against disc ("tip disc–tip disc").
    """
    rows: list[tuple[int, str]] = []
    rho1, rho2 = hand.tip_radius
    for i, links, rho in ((1, hand.finger1, rho1), (2, hand.finger2, rho2)):
        names = _LINKS[len(links)]
        rows += [(i, n) for n in names]
        if len(links) == 2:
            rows.append((i, "palm"))
        else:
            rows += [(i, f"palm joint {j}") for j in finger_joints(i, 3)[1:]]
        if rho > 0.0:
            rows.append((i, "tip disc palm"))
    names1, names2 = _LINKS[len(hand.finger1)], _LINKS[len(hand.finger2)]
    rows += [(12, f"{a}–{b}") for a in names1 for b in names2]
    if rho1 > 0.0:
        rows += [(12, f"{TIP_DISC}–{b}") for b in names2]
    if rho2 > 0.0:
        rows += [(12, f"{a}–{TIP_DISC}") for a in names1]
    if rho1 > 0.0 and rho2 > 0.0:
        rows.append((12, f"{TIP_DISC}–{TIP_DISC}"))
    return tuple(rows)


def chain_points(hand: Hand, radius, theta_rad, joints) -> list[np.ndarray]:
    """Base, the joints between links and the end of the distal link of each finger, palm frame.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r, or the object's shape.
    theta_rad : array_like, shape (...)
        Grasp angle θ in radians.
    joints : array_like, shape (..., n)
        The angles of :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>` in radians from
        :func:`~grasp2f.inverse_kinematics` at the same θ (nan where unreachable).

    Returns
    -------
    list of 2 ndarray, shape (..., k_i + 1, 2)
        Per finger its k_i + 1 points (k_i links): the base B, each joint
        between links, the end of the distal link, (x_p, y_p).  The link end
        is the contact point of Eqs. (3.152)–(3.155), where the IK puts it, or
        with a fingertip disc of radius ρ its centre P + ρ n.
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    shape = np.broadcast_shapes(t.shape, q.shape[:-1])
    if hand.plain:
        p = np.broadcast_to(contact_points(hand, radius, t), shape + (2, 2))
        poses = poses_from_joints(hand, radius, t, q)
    else:
        poses = poses_from_joints(hand, radius, t, q)
        tips = contacts_and_tips(hand, as_shape(radius), np.sin(t), np.cos(t))
        p = np.broadcast_to(np.stack([np.stack(tip[2:], -1) for tip in tips], -2), shape + (2, 2))
    out = []
    for i, pose in enumerate(poses):
        pts = [np.broadcast_to(np.stack([np.broadcast_to(x, shape), np.broadcast_to(y, shape)], -1), shape + (2,))
               for x, y in points_of(pose)[:-1]]
        out.append(np.stack(pts + [p[..., i, :]], -2))
    return out


def link_points(hand: Hand, radius, theta_rad, joints) -> np.ndarray:
    """Base, the joints between links and the fingertip of both fingers, palm frame: :func:`chain_points` stacked.

    Parameters
    ----------
    hand : Hand
        Both fingers with the same number of links k (a hand with one
        two-link and one three-link finger: :func:`chain_points`).
    radius : float or Circle or Ellipse
        Object radius r.
    theta_rad : array_like, shape (...)
        Grasp angle θ in radians.
    joints : array_like, shape (..., n)
        The angles of :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>` ((φ1, φ2, φ4, φ5)
        for two-link fingers) in radians from :func:`~grasp2f.inverse_kinematics` at the same θ
        (nan where unreachable).

    Returns
    -------
    ndarray, shape (..., 2, k + 1, 2)
        ``[..., i, m, :]`` is (x_p, y_p) of point m (0 base B, then each joint
        between links, k the end of the distal link) of finger i+1.  The link
        end is the contact point of Eqs. (3.152)–(3.155), where the IK puts
        it, or with a fingertip disc of radius ρ its centre P + ρ n.

    Raises
    ------
    ModelError
        The fingers have different numbers of links.
    """
    if len(hand.finger1) != len(hand.finger2):
        raise ModelError("link_points needs fingers of one number of links (got "
                         f"{len(hand.finger1)} and {len(hand.finger2)}): use chain_points")
    return np.stack(chain_points(hand, radius, theta_rad, joints), -3)


def clearance_margins(hand: Hand, radius, theta_rad, joints) -> np.ndarray:
    """Margins of the clearance rows (:func:`clearance_rows`), length units, shape (..., rows).

    :func:`clearance_columns` stacked on the last axis; see there.
    """
    cols = clearance_columns(hand, radius, theta_rad, joints)
    return np.stack(cols, axis=-1)


def clearance_columns(hand: Hand, radius, theta_rad, joints) -> list[np.ndarray]:
    """Margins of the clearance rows (:func:`clearance_rows`), length units.

    Parameters
    ----------
    hand : Hand
    radius : float or Circle or Ellipse
        Object radius r (< h, the object height).
    theta_rad : array_like, shape (...)
    joints : array_like, shape (..., n)
        IK joint angles at θ (radians, nan where unreachable), in
        :attr:`Hand.joints <grasp2f.model.hand.Hand.joints>` order.

    Returns
    -------
    list of ndarray, each of shape (...)
        In :func:`clearance_rows` order; ≥ 0 where the row holds; nan where a
        finger it involves cannot reach.
    """
    t = np.asarray(theta_rad, float)
    q = np.asarray(joints, float)
    f1, f2 = poses_from_joints(hand, radius, t, q)
    cols = pose_clearance(hand, as_shape(radius), f1, f2)
    shape = np.broadcast_shapes(t.shape, q.shape[:-1])
    return [np.broadcast_to(c, shape) for c in cols]


def pose_clearance(hand: Hand, shape: Circle | Ellipse, f1: Pose, f2: Pose, ops=NUMPY_OPS) -> list:
    """The clearance margins from the link points of both fingers (the one formula of the rows).

    Parameters
    ----------
    hand : Hand
    shape : Circle or Ellipse
        The object: what the links must stay outside (:mod:`grasp2f.model.shape`).
    f1, f2 : FingerPose or ThreeLinkPose
        From :func:`~grasp2f.model.kinematics.finger_poses` or
        :func:`~grasp2f.model.kinematics.poses_from_joints` (only the points are read).
    ops : NUMPY_OPS or MATH_OPS
        Arrays or Python floats.

    Returns
    -------
    list of float or ndarray, each of shape (...)
        In :func:`clearance_rows` order (10 for two-link fingers).
    """
    if ops is not NUMPY_OPS:  # floats: no errstate context (it costs more than the rows)
        return _pose_clearance(hand, shape, f1, f2, ops)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return _pose_clearance(hand, shape, f1, f2, ops)


def _pose_clearance(hand: Hand, shape: Circle | Ellipse, f1: Pose, f2: Pose, ops) -> list:
    """:func:`pose_clearance` without the errstate context."""
    h, r, e = hand.object_height, shape.reference_length, hand.object_offset
    tilt = hand.tilt_trig
    out = []
    chains = []
    for f, links, w, rho in ((f1, hand.finger1, hand.link_width[0], hand.tip_radius[0]),
                             (f2, hand.finger2, hand.link_width[1], hand.tip_radius[1])):
        pts = points_of(f)  # B, the joints between links, T
        px, py = f.contact  # the distal link arrives at the contact (through its fingertip disc, if any)
        out += shape.link_margins(pts[:-1], e, h, ops, tilt, w, lengths=links)  # every link but the distal one: w/2 out
        jx, jy = pts[-2]
        out.append(shape.arrival_margin(jx, jy, px, py, e, h, links[-1], ops, tilt))
        half = 0.5 * w
        out += [y if w == 0.0 else y - half for _, y in pts[1:-1]]  # every joint between links w/2 above the palm
        if rho > 0.0:
            out.append(pts[-1][1] - rho)  # the disc's centre ρ above the palm
        chains.append((pts, links))
    (pts1, links1), (pts2, links2) = chains
    # the differences between the fingers' points, each once: diff[k][m] = point m of finger 2 − point k of
    # finger 1; a base is on the palm line, its y the number 0.0, and p_y − 0.0 is p_y, bit for bit
    diff = [[(px - ax, py if k == 0 else py - ay) for px, py in pts2] for k, (ax, ay) in enumerate(pts1)]

    def units(pts, links):
        """Each link's unit direction (the first starts on the palm line, a_y = 0)."""
        return [((pts[k + 1][0] - pts[k][0]) / length,
                 (pts[k + 1][1] if k == 0 else pts[k + 1][1] - pts[k][1]) / length) for k, length in enumerate(links)]

    dir1, dir2 = units(pts1, links1), units(pts2, links2)
    # the signed distance (left positive) of a point p from the line through a with unit direction u is
    # u_x (p_y − a_y) − u_y (p_x − a_x): per link of one finger, of every point of the other; for finger 2's
    # links p − a = −diff, and u_y d_x − u_x d_y is the same expression, bit for bit
    side1 = [[ux * dy - uy * dx for dx, dy in diff[k]] for k, (ux, uy) in enumerate(dir1)]
    side2 = [[uy * diff[m][k][0] - ux * diff[m][k][1] for m in range(len(pts1))] for k, (ux, uy) in enumerate(dir2)]
    maximum = ops.maximum
    (w1, w2), (rho1, rho2) = hand.link_width, hand.tip_radius
    wide = 0.5 * (w1 + w2)
    d2: dict = {}

    def to_link(i, k, m):
        """dist² of point m of the other finger from link k of finger i (each found once: links share points)."""
        key = (i, k, m)
        if key not in d2:
            if i == 1:  # p − a = diff[k][m]: the projection in [0, l]
                (dx, dy), (ux, uy), lo, hi = diff[k][m], dir1[k], 0.0, links1[k]
            else:  # a − p = diff[m][k]: in [−l, 0]
                (dx, dy), (ux, uy), lo, hi = diff[m][k], dir2[k], -links2[k], 0.0
            d2[key] = unit_segment_d2(dx, dy, ux, uy, lo, hi, ops)
        return d2[key]

    for k1 in range(len(links1)):  # each link of finger 1
        for k2 in range(len(links2)):  # … against each of finger 2
            u = side1[k1][k2] * side1[k1][k2 + 1]
            v = side2[k2][k1] * side2[k2][k1 + 1]
            if wide == 0.0:  # segments: apart exactly when neither crosses the other's line between its ends
                out.append(maximum(u, v) / r)
            else:  # capsules: the segments' signed distance, less both half widths
                ends = (to_link(2, k2, k1), to_link(2, k2, k1 + 1), to_link(1, k1, k2), to_link(1, k1, k2 + 1))
                out.append(signed_distance(ends, maximum(u, v), ops) - wide)
    t1, t2 = len(pts1) - 1, len(pts2) - 1  # the discs' centres: the last points
    if rho1 > 0.0:  # disc 1 against each link of finger 2
        reach = rho1 + 0.5 * w2
        out += [ops.sqrt(to_link(2, k, t1)) - reach for k in range(len(links2))]
    if rho2 > 0.0:  # each link of finger 1 against disc 2
        reach = rho2 + 0.5 * w1
        out += [ops.sqrt(to_link(1, k, t2)) - reach for k in range(len(links1))]
    if rho1 > 0.0 and rho2 > 0.0:  # disc against disc
        dx, dy = diff[t1][t2]  # T_2 − T_1
        out.append(ops.sqrt(dx * dx + dy * dy) - (rho1 + rho2))
    return out

