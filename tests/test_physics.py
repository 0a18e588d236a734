"""First-principles checks of the contact forces, kinematics and torques."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import grasp2f
from grasp2f import Hand, contact_forces, forward_kinematics, grasp_matrix, inverse_kinematics, joint_torques
from grasp2f.model.grasp import contact_points, load_vector
from grasp2f.model.kinematics import fingertip_jacobians

from . import reference as ref
from .conftest import random_case

finite = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(theta=st.floats(0.5, 179.5), lam=st.floats(0, 50), alpha=st.floats(-720, 720),
       f=st.floats(0, 20), m=st.floats(-20, 20))
def test_equilibrium_residual_is_zero(theta, lam, alpha, f, m):
    """W C' = −(L_x, L_y, M*) for every grasp and load (Eq. 3.14)."""
    t = np.deg2rad(theta)
    q = load_vector(lam, alpha, f, m)
    c = contact_forces(t, q)
    resid = grasp_matrix(t) @ c + q[1:]
    scale = 1 + np.abs(c).max()
    assert_allclose(resid, 0.0, atol=1e-12 * scale)


@settings(max_examples=100, deadline=None)
@given(theta=st.floats(1, 179), lam=st.floats(0, 10), alpha=st.floats(0, 360), f=st.floats(0, 5), m=st.floats(-5, 5))
def test_contact_forces_match_pseudoinverse_plus_null_space(theta, lam, alpha, f, m):
    """(3.39) equals −W⁺F_ext + λ n̂ computed numerically (3.24)–(3.26)."""
    t = np.deg2rad(theta)
    ours = contact_forces(t, load_vector(lam, alpha, f, m))
    theirs = ref.contact_forces(np.array(t), lam, alpha, f, m)
    assert_allclose(ours, theirs, rtol=1e-9, atol=1e-9 * (1 + np.abs(theirs).max()))


def test_internal_force_lies_along_the_chord():
    """The squeeze adds force along x_o at both contacts (Eq. 3.24): opposite, equal."""
    t = np.deg2rad(np.linspace(5, 175, 50))
    d = contact_forces(t, load_vector(1.0, 180, 0, 0))
    s, c = np.sin(t), np.cos(t)
    f1 = d[:, 0, None] * np.stack([s, -c], -1) + d[:, 1, None] * np.stack([c, s], -1)
    f2 = d[:, 2, None] * np.stack([-s, -c], -1) + d[:, 3, None] * np.stack([c, -s], -1)
    assert_allclose(f1, np.stack([np.ones_like(t), 0 * t], -1), atol=1e-12)
    assert_allclose(f2, np.stack([-np.ones_like(t), 0 * t], -1), atol=1e-12)


@pytest.mark.parametrize("lam", [0.25, 0.5, 1.0, 3.0])
def test_nominal_friction_angle_is_linear_in_theta(lam):
    """β1 = 90° − θ + arctan(1/(2λ')) = −β2 under the nominal load (SPEC §4)."""
    theta = np.linspace(1, 179, 357)
    c = contact_forces(np.deg2rad(theta), load_vector(lam))
    beta = grasp2f.friction_angles(c)
    expected = 90 - theta + np.degrees(np.arctan(1 / (2 * lam)))
    assert_allclose(beta[:, 0], expected, atol=1e-10)
    assert_allclose(beta[:, 1], -expected, atol=1e-10)


def test_nominal_normal_force_is_eq_4_14():
    theta = np.deg2rad(np.linspace(1, 179, 100))
    c = contact_forces(theta, load_vector(1.3))
    assert_allclose(c[:, 0], (2 * 1.3 * np.sin(theta) - np.cos(theta)) / 2, atol=1e-12)
    assert_allclose(c[:, 2], c[:, 0], atol=1e-12)


def _hand(refhand):
    return Hand(refhand["a"], refhand["h"], refhand["f1"], refhand["f2"], refhand["psi"], refhand["knuckles"])


@pytest.mark.parametrize("seed", range(12))
def test_forward_kinematics_of_ik_lands_on_contacts(seed):
    problem, r, _ = random_case(seed)
    theta = np.deg2rad(np.linspace(0.5, 179.5, 720))
    ik = inverse_kinematics(problem.hand, problem.radius, theta)
    ok = np.all(ik.reachable, -1)
    assert ok.any()
    tips = forward_kinematics(problem.hand, ik.joints[ok])
    assert_allclose(tips, contact_points(problem.hand, problem.radius, theta[ok]), atol=1e-9)
    # the independent Cramer's-rule IK of the thesis gives the same angles
    theirs = ref.ik_thesis(r["hand"], r["r"], theta[ok])
    d = np.angle(np.exp(1j * (ik.joints[ok] - theirs)))
    assert_allclose(d, 0.0, atol=1e-7)
    # unreachable exactly where the thesis's arccos argument leaves [−1, 1]
    theirs_all = ref.ik_thesis(r["hand"], r["r"], theta)
    assert_allclose(ok, np.all(np.isfinite(theirs_all), -1))
    assert np.all(np.isnan(ik.joints[~ok].sum(-1)))


@pytest.mark.parametrize("seed", range(12))
def test_jacobian_equals_finite_differences(seed):
    problem, _, _ = random_case(seed)
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (20, 4))
    J = fingertip_jacobians(problem.hand, q)
    h = 1e-6
    for j, finger in enumerate((0, 0, 1, 1)):
        dq = np.zeros(4)
        dq[j] = h
        fd = (forward_kinematics(problem.hand, q + dq) - forward_kinematics(problem.hand, q - dq))[:, finger] / (2 * h)
        assert_allclose(J[:, j], fd, atol=1e-8)


@pytest.mark.parametrize("seed", range(16))
def test_torques_equal_virtual_work_by_finite_differences(seed):
    """τ' = Jᵀ C' (3.132) equals (∂P/∂φ · f)/a with ∂P/∂φ from FK differences."""
    problem, r, lam = random_case(seed)
    rng = np.random.default_rng(100 + seed)
    theta = np.deg2rad(np.linspace(2, 178, 177))
    alpha, f, m = rng.uniform(0, 360), rng.uniform(0, 2), rng.uniform(-1, 1)
    C = contact_forces(theta, load_vector(lam, alpha, f, m))
    tau = joint_torques(problem.hand, problem.radius, theta, C)
    ik = inverse_kinematics(problem.hand, problem.radius, theta)
    ok = np.all(ik.reachable, -1)
    assert ok.sum() > 5
    fd = ref.torques_fd(r["hand"], theta[ok], ik.joints[ok], C[ok])
    assert_allclose(tau[ok], fd, atol=1e-7 * (1 + np.abs(fd).max()))
    # a finger that cannot reach has undefined torques; the other keeps its own
    for finger, joints in ((0, [0, 1]), (1, [2, 3])):
        bad = ~ik.reachable[:, finger]
        assert np.all(np.isnan(tau[bad][:, joints]))


def test_thesis_joint_angles_at_135():
    """§5.2.3 prints ζ1 = 147.88°, ζ12 = 6.59°, ζ4 = 32.12°, ζ45 = 173.41°."""
    from .conftest import THESIS_HAND

    q = np.degrees(inverse_kinematics(THESIS_HAND, 0.5, np.deg2rad(135.0)).joints)
    zeta = [q[0], q[0] + q[1], q[2], q[2] + q[3]]
    assert_allclose(zeta, [147.88, 6.59, 32.12, 173.41], atol=0.005)


def test_thesis_torque_crossover_is_lambda_independent():
    """At the θ where link 2 lies along the chord, τ'2 does not depend on λ' (§4.3)."""
    from .conftest import THESIS_HAND

    theta = np.deg2rad(np.linspace(1, 179, 3561))
    q = inverse_kinematics(THESIS_HAND, 0.5, theta).joints
    link2 = np.degrees(q[:, 0] + q[:, 1])  # ζ12 with ψ = 0
    k = np.argmin(np.abs(np.sin(np.deg2rad(link2))))
    t0 = theta[k]
    tau = [joint_torques(THESIS_HAND, 0.5, t0, contact_forces(t0, load_vector(lam)))[1] for lam in (0, 1, 5)]
    assert abs(np.sin(np.deg2rad(link2[k]))) < 1e-3
    assert_allclose(tau, tau[0], atol=5e-3 * 5)


@pytest.mark.parametrize("seed", range(6))
def test_the_virtual_work_torques_equal_the_jacobian_transpose(seed):
    """τ' = (1/a) Jᵀ f: the model's link torques against the forward model's Jacobian (Eqs. 3.132, 5.41)."""
    from grasp2f.model.grasp import contact_frames
    from grasp2f.model.kinematics import torques_at

    problem, _, lam = random_case(seed)
    hand = problem.hand
    theta = np.deg2rad(np.linspace(3, 177, 200))
    C = contact_forces(theta, load_vector(lam, 170.0, 1.3, 0.2))
    ik = inverse_kinematics(hand, problem.radius, theta)
    n, t = contact_frames(hand, theta)  # (..., 2, 2)
    f = C[..., [0, 2], None] * n + C[..., [1, 3], None] * t  # tip forces on the object, palm frame
    dp = fingertip_jacobians(hand, ik.joints)  # (..., 4, 2)
    slow = np.sum(dp * f[..., [0, 0, 1, 1], :], axis=-1) / hand.palm_width
    assert_allclose(torques_at(hand, theta, ik.joints, C), slow, rtol=1e-12, atol=1e-12, equal_nan=True)


def test_margin_model_true_margins_match_evaluate(thesis):
    from grasp2f import evaluate, margin_model

    theta = np.linspace(20, 170, 31)
    q = load_vector(0.8, 175.0, 1.2, 0.1)
    mm = margin_model(thesis, np.deg2rad(theta))
    rows = mm.margins(q)
    ev = evaluate(thesis, theta, 0.8, 175.0, 1.2, 0.1)
    for k, name in enumerate(ev.names):
        idx = [i for i, c in enumerate(mm.constraints) if c.name == name]
        assert_allclose(rows[:, idx].min(axis=1), ev.margins[:, k], rtol=1e-10, atol=1e-12, equal_nan=True)
