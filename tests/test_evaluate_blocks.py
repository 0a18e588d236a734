"""evaluate in blocks: bit-identical for every block size, and the same numbers as the shared formulas.

The reference below evaluates the whole batch at once by composing the
one-formula functions directly at the squeeze λ' (not through the rows'
a + b λ' split that :func:`grasp2f.evaluate` uses): contact forces
(Eq. 3.39), finger poses, tip forces, joint torques (virtual work), joint
angles, the clearance rows and the load-row table.  Every output must agree
to rounding (1e-12 of the row's size), whatever the block size, the batch
shape and which inputs are scalars; the verdicts agree wherever the smallest
margin is not zero to rounding; and every block size gives the same bits.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from grasp2f import GraspProblem, Hand, evaluate
from grasp2f.constraints import constraints_of
from grasp2f.errors import ModelError
from grasp2f.evaluate import EVALUATE_BLOCK
from grasp2f.model.clearance import pose_clearance
from grasp2f.model.finger import link_torques as pose_torques
from grasp2f.model.finger import pose_angles
from grasp2f.model.grasp import contact_components, grasp_matrix, sincos_deg, tip_forces
from grasp2f.model.kinematics import finger_poses
from grasp2f.model.rows import row_table

from .conftest import THESIS_HAND, random_case

FIELDS = ("forces", "friction_angles_deg", "joints_deg", "zeta_deg", "torques", "margins")


def reference(problem: GraspProblem, angle_deg, squeeze, load_angle_deg=180.0, force=1.0, moment=0.0) -> dict:
    """Whole-batch evaluation from the shared formula functions (no blocks, no ``out=``)."""
    th, lam, al, f, m = np.broadcast_arrays(*(np.asarray(v, float) for v in
                                              (angle_deg, squeeze, load_angle_deg, force, moment)))
    shape = th.shape
    th, lam, al, f, m = (np.ascontiguousarray(v).reshape(-1) for v in (th, lam, al, f, m))
    t = th * (np.pi / 180.0)
    s, c = np.sin(t), np.cos(t)
    sa, ca = sincos_deg(al)
    res: dict = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        forces = contact_components(s, c, lam, -f * sa, f * ca, m)
        res["forces"] = np.stack(forces, -1)
        res["friction_angles_deg"] = np.stack([np.arctan2(forces[1], forces[0]), np.arctan2(forces[3], forces[2])],
                                              -1) * (180.0 / np.pi)
        xs, geom = list(forces), []
        hand = problem.hand
        if hand is not None:
            f1, f2 = finger_poses(hand, problem.shape, s, c)
            f1x, f1y, f2x, f2y = tip_forces(hand, s, c, *forces)
            tau = pose_torques(f1, f1x, f1y, hand.palm_width) + pose_torques(f2, f2x, f2y, hand.palm_width)
            joints = np.stack(pose_angles(f1) + pose_angles(f2), -1) * (180.0 / np.pi)
            z1, z4 = joints[:, 0] - hand.tilt_deg, joints[:, 2] - hand.tilt_deg
            zeta = np.stack([z1, z1 + joints[:, 1], z4, z4 + joints[:, 3]], -1)
            zeta = np.where(zeta >= 180.0, zeta - 360.0, zeta)  # ζ wrapped into [−180°, 180°)
            res["zeta_deg"] = np.where(zeta < -180.0, zeta + 360.0, zeta)
            res["joints_deg"], res["torques"] = joints, np.stack(tau, -1)
            if problem.torque is not None:
                xs += list(tau)
            geom = [f1.far, f1.near, f2.far, f2.near]
            if hand.clearance:
                geom += pose_clearance(hand, problem.shape, f1, f2)
        table = row_table(problem)
        rows = [np.broadcast_to(r, th.shape) for r in table.columns(xs) + geom]
    names = [con.name for con in constraints_of(problem)]
    order = list(dict.fromkeys(names))
    res["margins"] = np.stack([np.min(np.stack([rows[k] for k, nm in enumerate(names) if nm == g]), axis=0)
                               for g in order], -1)
    with np.errstate(invalid="ignore"):
        res["holds"] = np.all(res["margins"] >= 0.0, axis=-1)
    return {k: v.reshape(shape + v.shape[1:]) for k, v in res.items()}


def assert_same(ev, ref: dict) -> None:
    for name in FIELDS:
        got = getattr(ev, name)
        if name not in ref:
            assert got is None, name
            continue
        assert got.shape == ref[name].shape, name
        atol = 1e-12 * max(1.0, float(np.nanmax(np.abs(ref[name]), initial=0.0)))
        np.testing.assert_allclose(got, ref[name], rtol=1e-12, atol=atol, equal_nan=True, err_msg=name)
    assert ev.holds.shape == ref["holds"].shape
    with np.errstate(invalid="ignore"):
        decided = ~(np.abs(np.nanmin(ref["margins"], axis=-1, initial=np.inf)) <= 1e-11) if ref["margins"].size \
            else np.ones(ev.holds.shape, bool)
    assert np.array_equal(ev.holds[decided], ref["holds"][decided])


def assert_bits(ev, other) -> None:
    for name in (*FIELDS, "holds"):
        a, b = getattr(ev, name), getattr(other, name)
        assert (a is None) == (b is None), name
        if a is not None:
            assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), name


def problems():
    thesis = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5), (1.0, 1.0, 1.0, 1.0), THESIS_HAND)
    tilted = random_case(3)[0]
    assert tilted.hand.tilt_deg != 0.0
    return [
        thesis,
        tilted,
        random_case(8, crush=False)[0],
        dataclasses.replace(thesis, hand=dataclasses.replace(THESIS_HAND, knuckles="in", clearance=False),
                            friction=(0.3, 0.8)),
        GraspProblem(0.7, (0.5, 0.4), (2.0, 1.0)),  # no hand: no joints, zeta, torques
        GraspProblem(0.4, (0.6, 0.6), None, (0.5, 0.7, 0.9, 1.1),
                     Hand(1.3, 1.2, (0.8, 1.1), (1.2, 0.6), tilt_deg=-8.0)),
    ]


def batch(n: int, seed: int):
    rng = np.random.default_rng(seed)
    th = rng.uniform(1e-9, 180.0 - 1e-9, n)
    lam = rng.uniform(0.0, 3.0, n)
    al = rng.uniform(-400.0, 800.0, n)  # outside [0°, 360°): the mod path
    al[::5] = rng.choice([0.0, 90.0, 180.0, 270.0, -90.0, 360.0, -0.0], al[::5].shape)  # exact quadrant points
    return th, lam, al, rng.uniform(0.0, 2.0, n), rng.uniform(-1.0, 1.0, n)


@pytest.mark.parametrize("k", range(6))
def test_blocked_equals_whole_batch_formulas(k):
    problem = problems()[k]
    for n, blocks in ((0, (1, 5)), (1, (1, 4)), (7, (1, 2, 3, 7, 8)), (1000, (97, 999, 1000)),
                      (2501, (1000, 1024, 2500, 4096))):
        th, lam, al, f, m = batch(n, 10 * k + n)
        in_range = np.abs(al) % 360.0  # α already in [0°, 360°): the path without the floating mod
        in_range[::11] = -0.0
        for args in ((th, lam, al, f, m), (th, lam, in_range, 1.0, 0.0), (th, 1.0, 180.0, 1.0, 0.0),
                     (th, lam, 90.0, f, -0.0)):
            ref = reference(problem, *args)
            whole = evaluate(problem, *args)
            assert_same(whole, ref)
            for block in blocks:
                assert_bits(evaluate(problem, *args, block=block), whole)


@pytest.mark.parametrize("k", [0, 1, 4])
def test_leading_batch_dims_and_scalars(k):
    problem = problems()[k]
    rng = np.random.default_rng(k)
    th = rng.uniform(5.0, 175.0, (3, 1, 4))
    lam = rng.uniform(0.0, 2.0, (5, 1))
    al = rng.uniform(0.0, 360.0, (1, 4))
    for args in ((th, lam, al, 1.0, 0.3), (th, 1.2, al), (135.0, 1.0), (135.0, 1.0, 180.0, 1.0, 0.0),
                 (90.0, lam, al, np.full((5, 4), 0.5), 0.0), (th[..., :0], lam)):
        ref = reference(problem, *args)
        for block in (1, 7, EVALUATE_BLOCK):
            ev = evaluate(problem, *args, block=block)
            assert_same(ev, ref)
            assert_bits(ev, evaluate(problem, *args))
            assert ev.margins.shape == ev.holds.shape + (len(ev.names),)
            assert ev.forces.shape == np.broadcast_shapes(*(np.shape(a) for a in args)) + (4,)
    assert evaluate(problem, 135.0, 1.0).holds.shape == ()


def test_calls_carry_nothing_between_them():
    """One call's problem, batch size or block leaves nothing behind for the next."""
    ps = problems()
    for problem, n in ((ps[0], 3000), (ps[1], 5), (ps[4], 3000), (ps[5], 20000), (ps[0], 3000), (ps[1], 1)):
        args = batch(n, n)
        assert_same(evaluate(problem, *args), reference(problem, *args))


def test_forces_balance_the_load_in_every_block():
    """Physics, independently of the kernel's formulas: W C' = −(F_x, F_y, M*) (Eq. 3.18) for every grasp."""
    problem = problems()[1]
    th, lam, al, f, m = batch(2501, 4)
    ev = evaluate(problem, th, lam, al, f, m, block=1000)
    w = grasp_matrix(np.radians(th))
    a = np.radians(al)
    load = np.stack([-f * np.sin(a), f * np.cos(a), m], -1)
    scale = np.abs(ev.forces).max()
    np.testing.assert_allclose(np.einsum("nij,nj->ni", w, ev.forces), -load, rtol=0, atol=1e-13 * scale)


@pytest.mark.parametrize("block", [0, -3, 2.5, "8"])
def test_block_must_be_a_positive_integer(block):
    with pytest.raises(ModelError, match="block"):
        evaluate(problems()[0], 135.0, 1.0, block=block)
