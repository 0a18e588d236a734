"""An independent reference model for the tests (no grasp2f code is used).

* contact forces from the grasp matrix (3.18) by Moore–Penrose pseudo-inverse
  plus the null-space internal force (3.24)–(3.26), not from (3.39);
* inverse kinematics by the thesis's Cramer's-rule formulas (3.168)–(3.183);
* joint torques by virtual work with central finite differences of the
  forward kinematics (3.148)–(3.151), not from the Jacobian (5.42)–(5.49);
* constraints written out as plain inequalities (SPEC §4);
* clearance by plain geometry: the closest point of a segment to the centre
  by projection, segment crossings by solving the 2×2 system of the two
  lines, the distal link against the object by the power of its middle
  joint (the second intersection of its line with the circle), not the
  tangent-line argument of grasp2f.clearance.
"""

from __future__ import annotations

import numpy as np


def grasp_matrix(theta):
    s, c = np.sin(theta), np.cos(theta)
    z = np.zeros_like(theta)
    # normalised: moment row divided by r, so W C' = -(Lx, Ly, M*)
    return np.stack([np.stack([s, c, -s, c], -1), np.stack([-c, s, -c, -s], -1),
                     np.stack([z, -np.ones_like(theta), z, -np.ones_like(theta)], -1)], -2)


def contact_forces(theta, squeeze, alpha_deg, force, moment):
    """Normalised C' = (C1n, C1t, C2n, C2t) by pseudo-inverse + null space."""
    theta = np.asarray(theta, float)
    a = np.deg2rad(alpha_deg)
    fext = np.stack(np.broadcast_arrays(-force * np.sin(a), force * np.cos(a), moment * np.ones_like(a)), -1)
    fext = np.broadcast_to(fext, theta.shape + (3,))
    W = grasp_matrix(theta)
    cp = -(np.linalg.pinv(W) @ fext[..., None])[..., 0]
    s, c = np.sin(theta), np.cos(theta)
    null = np.stack([s, c, s, -c], -1)
    return cp + np.asarray(squeeze, float)[..., None] * null


def ik_thesis(hand, r, theta):
    """(φ1, φ2, φ4, φ5) by Eqs. (3.168)-(3.183); nan where unreachable."""
    a, h, psi = hand["a"], hand["h"], np.deg2rad(hand["psi"])
    (l11, l12), (l21, l22) = hand["f1"], hand["f2"]
    S = -1.0 if hand["knuckles"] == "out" else 1.0
    tp, tm = theta + psi, theta - psi
    arg2 = ((a / 2 - r * np.sin(tp)) ** 2 + (h + r * np.cos(tp)) ** 2 - l11**2 - l12**2) / (2 * l11 * l12)
    arg5 = ((-a / 2 + r * np.sin(tm)) ** 2 + (h + r * np.cos(tm)) ** 2 - l21**2 - l22**2) / (2 * l21 * l22)
    with np.errstate(invalid="ignore"):
        p2 = S * np.arccos(np.where(np.abs(arg2) <= 1 + 1e-15, np.clip(arg2, -1, 1), np.nan))
        p5 = -S * np.arccos(np.where(np.abs(arg5) <= 1 + 1e-15, np.clip(arg5, -1, 1), np.nan))
    den1 = l11**2 + l12**2 + 2 * l11 * l12 * np.cos(p2)
    s1 = (l11 * (h + r * np.cos(tp)) + l12 * (h * np.cos(p2) - a / 2 * np.sin(p2) + r * np.cos(tp - p2))) / den1
    c1 = (l11 * (a / 2 - r * np.sin(tp)) + l12 * (h * np.sin(p2) + a / 2 * np.cos(p2) - r * np.sin(tp - p2))) / den1
    den4 = l21**2 + l22**2 + 2 * l21 * l22 * np.cos(p5)
    s4 = (l21 * (h + r * np.cos(tm)) + l22 * (h * np.cos(p5) + a / 2 * np.sin(p5) + r * np.cos(tm + p5))) / den4
    c4 = (l21 * (-a / 2 + r * np.sin(tm)) + l22 * (h * np.sin(p5) - a / 2 * np.cos(p5) + r * np.sin(tm + p5))) / den4
    return np.stack([np.arctan2(s1, c1), p2, np.arctan2(s4, c4), p5], -1)


def fk(hand, q):
    a = hand["a"]
    (l11, l12), (l21, l22) = hand["f1"], hand["f2"]
    x1 = l11 * np.cos(q[..., 0]) + l12 * np.cos(q[..., 0] + q[..., 1]) - a / 2
    y1 = l11 * np.sin(q[..., 0]) + l12 * np.sin(q[..., 0] + q[..., 1])
    x2 = l21 * np.cos(q[..., 2]) + l22 * np.cos(q[..., 2] + q[..., 3]) + a / 2
    y2 = l21 * np.sin(q[..., 2]) + l22 * np.sin(q[..., 2] + q[..., 3])
    return np.stack([np.stack([x1, y1], -1), np.stack([x2, y2], -1)], -2)


def contact_force_vectors_palm(hand, theta, C):
    """Force each fingertip applies to the object, palm frame, (..., 2, 2)."""
    psi = np.deg2rad(hand["psi"])
    s, c = np.sin(theta), np.cos(theta)
    # object-frame unit vectors, then rotate by psi
    n1, t1 = np.stack([s, -c], -1), np.stack([c, s], -1)
    n2, t2 = np.stack([-s, -c], -1), np.stack([c, -s], -1)
    f1 = C[..., 0:1] * n1 + C[..., 1:2] * t1
    f2 = C[..., 2:3] * n2 + C[..., 3:4] * t2
    R = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
    return np.stack([f1 @ R.T, f2 @ R.T], -2)


def torques_fd(hand, theta, q, C, h=1e-6):
    """τ'_j = (∂P_i/∂φ_j · f_i)/a by central differences of the FK."""
    f = contact_force_vectors_palm(hand, theta, C)
    out = []
    for j, finger in zip(range(4), (0, 0, 1, 1)):
        dq = np.zeros(4)
        dq[j] = h
        dP = (fk(hand, q + dq) - fk(hand, q - dq))[..., finger, :] / (2 * h)
        out.append(np.sum(dP * f[..., finger, :], -1) / hand["a"])
    return np.stack(out, -1)


def _seg_circle_dist(a, b, c):
    """Distance from point c to segment ab (closest point by projection)."""
    d = b - a
    s = np.clip(np.sum((c - a) * d, -1) / np.sum(d * d, -1), 0.0, 1.0)
    return np.linalg.norm(a + s[..., None] * d - c, axis=-1)


def _segments_meet(p, p2, q, q2):
    """Do segments p-p2 and q-q2 share a point? Solve p + s u = q + t v."""
    u, v, w = p2 - p, q2 - q, q - p
    den = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (w[..., 0] * v[..., 1] - w[..., 1] * v[..., 0]) / den
        t = (w[..., 0] * u[..., 1] - w[..., 1] * u[..., 0]) / den
    return (np.abs(den) > 1e-300) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)


def clearance(hand, r, theta, q):
    """Per-row verdicts of the clearance family by plain geometry, arrays of θ's shape.

    Returns a dict: proximal link i outside the disc, distal link i inside the
    disc nowhere but at its tip (power of a point), middle joint i above the
    palm, and no link of finger 1 meeting a link of finger 2.
    """
    a, h = hand["a"], hand["h"]
    (l11, _), (l21, _) = hand["f1"], hand["f2"]
    cen = np.array([0.0, h])
    base = [np.array([-a / 2, 0.0]), np.array([a / 2, 0.0])]
    mid = [base[0] + l11 * np.stack([np.cos(q[..., 0]), np.sin(q[..., 0])], -1),
           base[1] + l21 * np.stack([np.cos(q[..., 2]), np.sin(q[..., 2])], -1)]
    tip = fk(hand, q)
    out = {}
    base = [np.broadcast_to(b, mid[0].shape) for b in base]
    for i in range(2):
        out[f"proximal {i + 1}"] = _seg_circle_dist(base[i], mid[i], cen) >= r
        # power of the point J: the line J→P meets the circle at P and at a second point
        # J + s0 (P − J) with s0 = (|J−C|² − r²)/|P−J|²; the open link enters the disc iff s0 < 1
        jc2 = np.sum((mid[i] - cen) ** 2, -1)
        l2 = np.sum((tip[..., i, :] - mid[i]) ** 2, -1)
        out[f"distal {i + 1}"] = jc2 - r * r >= l2
        out[f"palm {i + 1}"] = mid[i][..., 1] >= 0
    links1 = [(base[0], mid[0]), (mid[0], tip[..., 0, :])]
    links2 = [(base[1], mid[1]), (mid[1], tip[..., 1, :])]
    meet = np.zeros(mid[0].shape[:-1], bool)
    for p, p2 in links1:
        for q1, q2 in links2:
            meet |= _segments_meet(p, p2, q1, q2)
    out["fingers"] = ~meet
    return out


def holds(cfg, theta_deg, squeeze, alpha_deg=180.0, force=1.0, moment=0.0):
    """Per-family verdicts dict and overall verdict, arrays of θ's shape."""
    theta = np.deg2rad(np.asarray(theta_deg, float))
    C = contact_forces(theta, squeeze, alpha_deg, force, moment)
    mu = cfg["mu"]
    fam = {
        "unisense": (C[..., 0] >= 0) & (C[..., 2] >= 0),
        "friction": (np.abs(C[..., 1]) <= mu[0] * C[..., 0]) & (np.abs(C[..., 3]) <= mu[1] * C[..., 2]),
    }
    if cfg.get("crush") is not None:
        fam["crush"] = (C[..., 0] <= cfg["crush"][0]) & (C[..., 2] <= cfg["crush"][1])
    if cfg.get("hand") is not None:
        q = ik_thesis(cfg["hand"], cfg["r"], theta)
        reach = np.all(np.isfinite(q), -1)
        fam["reach"] = reach
        if cfg["hand"].get("clearance", True):
            qq = np.where(np.isfinite(q), q, 0.0)
            ok = reach.copy()
            for v in clearance(cfg["hand"], cfg["r"], theta, qq).values():
                ok &= v
            fam["clearance"] = ok
        if cfg.get("torque") is not None:
            tau = torques_fd(cfg["hand"], theta, np.where(np.isfinite(q), q, 0.0), C)
            with np.errstate(invalid="ignore"):
                fam["torque"] = reach & np.all(np.abs(tau) <= np.asarray(cfg["torque"]), -1)
    allok = np.ones(np.shape(theta), bool)
    for v in fam.values():
        allok &= v
    return fam, allok
