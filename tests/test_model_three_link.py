"""The three-link finger of the model (grasp2f.model.finger), from first principles.

Checked independently: the forward kinematics of the chain from its reported angles reaches the tip
with the distal link at the posture asked for; a posture that puts the distal link where a two-link
finger's is gives that finger's pose; the torques are the virtual work of the force at the contact
point, by central finite differences of the contact point's forward kinematics.
"""

from __future__ import annotations

import math

import numpy as np

from grasp2f.model.finger import (
    link_torques,
    place,
    place_three,
    pose_angles,
    posture_direction,
    three_link_angles,
    three_link_torques,
)
from grasp2f.model.ops import MATH_OPS


def _fk(base_x, links, q):
    """Joint positions and the link end of a planar chain from its relative joint angles."""
    pts = [np.array([base_x, 0.0])]
    a = 0.0
    for length, qi in zip(links, q):
        a += qi
        pts.append(pts[-1] + length * np.array([math.cos(a), math.sin(a)]))
    return pts, a


def _random_case(rng):
    finger = int(rng.integers(1, 3))
    base_x = -0.5 if finger == 1 else 0.5
    links = (rng.uniform(0.6, 1.0), rng.uniform(0.4, 0.8), rng.uniform(0.2, 0.5))
    ang = rng.uniform(0.3, 2.8)
    s, c = math.sin(ang), math.cos(ang)
    centre, r = np.array([0.0, 1.2]), 0.4
    n_out = np.array([-s, c]) if finger == 1 else np.array([s, c])
    contact = centre + r * n_out
    rho = rng.uniform(0.0, 0.1)
    tip = contact + rho * n_out
    gamma = rng.uniform(-0.8, 0.8)
    sign = int(rng.choice([-1, 1]))
    return finger, base_x, links, s, c, contact, tip, gamma, sign


def test_the_chain_reaches_the_tip_at_the_posture_asked_for():
    rng = np.random.default_rng(31)
    done = 0
    while done < 200:
        finger, bx, links, s, c, contact, tip, gamma, sign = _random_case(rng)
        d = posture_direction(finger, s, c, gamma)
        pose = place_three(bx, tip[0], tip[1], contact[0], contact[1], d[0], d[1], *links, sign, MATH_OPS)
        if not pose.chain.ok:
            continue
        q = three_link_angles(pose, MATH_OPS)
        pts, a = _fk(bx, links, q)
        assert np.allclose(pts[-1], tip, atol=1e-12)
        un = np.array([s, -c]) if finger == 1 else np.array([-s, -c])
        dist = np.array([math.cos(a), math.sin(a)])
        turn = math.atan2(un[0] * dist[1] - un[1] * dist[0], un @ dist)  # counter-clockwise from û_n
        assert abs(turn - (gamma if finger == 1 else -gamma)) < 1e-12
        done += 1


def test_a_posture_along_a_two_link_fingers_distal_link_gives_its_pose():
    rng = np.random.default_rng(32)
    done = 0
    while done < 200:
        finger, bx, (l1, l2, _), s, c, contact, tip, _, sign = _random_case(rng)
        two = place(bx, tip[0], tip[1], l1, l2, sign, MATH_OPS)
        if not two.ok:
            continue
        d = np.array([tip[0] - two.joint_x, tip[1] - two.joint_y]) / l2
        un = np.array([s, -c]) if finger == 1 else np.array([-s, -c])
        turn = math.atan2(un[0] * d[1] - un[1] * d[0], un @ d)
        gamma = turn if finger == 1 else -turn
        split = rng.uniform(0.2, 0.8) * l2
        dd = posture_direction(finger, s, c, gamma)
        three = place_three(bx, tip[0], tip[1], contact[0], contact[1], dd[0], dd[1], l1, split, l2 - split, sign,
                            MATH_OPS)
        q1, q2, q3 = three_link_angles(three, MATH_OPS)
        p1, p2 = pose_angles(two, MATH_OPS)
        assert abs(q1 - p1) < 1e-9 and abs(q2 - p2) < 1e-9 and abs(q3) < 1e-9, (q1 - p1, q2 - p2, q3)
        f = rng.normal(size=2)
        t1, t2, t3 = three_link_torques(three, f[0], f[1], 1.0)
        two.contact_x, two.contact_y = contact[0], contact[1]
        b1, b2 = link_torques(two, f[0], f[1], 1.0)
        assert abs(t1 - b1) < 1e-9 and abs(t2 - b2) < 1e-9
        j2 = np.array([two.joint_x, two.joint_y]) + split * d  # the distal joint on the two-link finger's link
        lever = contact - j2
        assert abs(t3 - (lever[0] * f[1] - lever[1] * f[0])) < 1e-9
        done += 1


def test_three_link_torques_are_the_virtual_work_at_the_contact_point():
    rng = np.random.default_rng(33)
    done, worst = 0, 0.0
    while done < 200:
        finger, bx, links, s, c, contact, tip, gamma, sign = _random_case(rng)
        d = posture_direction(finger, s, c, gamma)
        pose = place_three(bx, tip[0], tip[1], contact[0], contact[1], d[0], d[1], *links, sign, MATH_OPS)
        if not pose.chain.ok:
            continue
        q = np.array(three_link_angles(pose, MATH_OPS))
        _, a = _fk(bx, links, q)
        rel = contact - tip  # the contact point in the distal link's frame
        off = np.array([math.cos(a) * rel[0] + math.sin(a) * rel[1], -math.sin(a) * rel[0] + math.cos(a) * rel[1]])

        def point(qq, off=off, links=links, bx=bx):
            pts, aa = _fk(bx, links, qq)
            return pts[-1] + np.array([math.cos(aa) * off[0] - math.sin(aa) * off[1],
                                       math.sin(aa) * off[0] + math.cos(aa) * off[1]])

        assert np.allclose(point(q), contact, atol=1e-12)
        f = rng.normal(size=2)
        taus = three_link_torques(pose, f[0], f[1], 0.8)
        h = 1e-6
        for j in range(3):
            dq = np.zeros(3)
            dq[j] = h
            jac = (point(q + dq) - point(q - dq)) / (2 * h)
            err = abs(jac @ f / 0.8 - taus[j])
            worst = max(worst, err)
        done += 1
    assert worst < 1e-8, worst
