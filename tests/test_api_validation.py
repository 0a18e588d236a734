"""Issue 20 §5: the Python API validates as the config does.

Every public function rejects every bad argument with :class:`~grasp2f.ModelError`
whose message starts with the argument's name (``NAME must be …`` or ``NAME: …``).
One row per (function, argument, bad value); the issue's own examples are marked
"issue" in their ids.  """

from __future__ import annotations

import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import grasp2f as g
from grasp2f import Body, GraspProblem, Hand, Load, ModelError, Trajectory, load_config
from grasp2f.checks import (
    as_real_array,
    check_broadcast,
    check_count,
    check_real,
    check_rtol,
    check_squeeze_keywords,
    check_theta,
)
from grasp2f.config import thesis_example

ROOT = Path(__file__).resolve().parents[1]
SPEC = load_config(thesis_example())
P = SPEC.problem
HAND = P.hand
CAN = load_config(ROOT / "configs" / "can_si.toml")
BODY = Body(0.5, 9.80665, 0.033)
TRAJ = Trajectory.from_arrays([0.0, 0.5, 1.0], ax=[0.0, 1.0, 0.0])
NAN, INF = math.nan, math.inf



def _hand(**kw):
    return Hand(**{**dict(palm_width=1.0, object_height=1.0, finger1=(1.0, 1.0), finger2=(1.0, 1.0)), **kw})


def _by_hand(t) -> Trajectory:
    """A Trajectory built field by field (not by from_arrays, which checks its arrays itself)."""
    t = np.asarray(t, float)
    z = np.zeros_like(t)
    return Trajectory("<hand>", ("t",), t, z, z, z, z, z, z, z, np.arange(1, len(t) + 1))



def _motion_blocks_eagerly(**kw):
    """motion_blocks checks its arguments when called, not when its first block is asked for."""
    g.motion_blocks(**{**dict(problem=CAN, body=BODY, trajectory=TRAJ, angle_deg=120.0, squeeze=1.0), **kw})


def _motion(*args, **kw):
    return g.motion(CAN, *args, **kw) if args else g.motion(CAN, TRAJ, **kw)


# (id, call, the argument named first in the message); marks where the lead wires the check
CASES = [
    # --- Load, Hand, GraspProblem, Body, Interval: the objects refuse what the config refuses
    ("Load-force-neg-issue", lambda: Load(180, -1), "Load.force"),
    ("Load-angle-nan-issue", lambda: Load(NAN), "Load.angle_deg"),
    ("Load-angle-inf", lambda: Load(INF), "Load.angle_deg"),
    ("Load-force-inf", lambda: Load(180.0, INF), "Load.force"),
    ("Load-force-nan", lambda: Load(180.0, NAN), "Load.force"),
    ("Load-moment-nan", lambda: Load(180.0, 1.0, NAN), "Load.moment"),
    ("Load-moment-inf", lambda: Load(180.0, 1.0, -INF), "Load.moment"),
    ("Load-angle-bool", lambda: Load(True), "Load.angle_deg"),
    ("Load-angle-str", lambda: Load("180"), "Load.angle_deg"),
    ("Load-force-None", lambda: Load(180.0, None), "Load.force"),
    ("Load-moment-str", lambda: Load(180.0, 1.0, "0"), "Load.moment"),
    ("Load-force-complex", lambda: Load(180.0, 1j), "Load.force"),
    ("Load-angle-list", lambda: Load([180.0]), "Load.angle_deg"),
    ("Hand-clearance-str", lambda: _hand(clearance="no"), "clearance"),
    ("Hand-clearance-int", lambda: _hand(clearance=1), "clearance"),
    ("Hand-knuckles-None", lambda: _hand(knuckles=None), "knuckles"),
    ("Hand-knuckles-array", lambda: _hand(knuckles=np.array(["out", "in"])), "knuckles"),
    ("Hand-palm-str", lambda: _hand(palm_width="1.0"), "palm_width"),
    ("GraspProblem-hand-str", lambda: GraspProblem(0.5, hand="hand"), "hand"),
    ("GraspProblem-radius-str", lambda: GraspProblem("0.5"), "radius"),
    ("GraspProblem-friction-str", lambda: GraspProblem(0.5, ("1", "1")), "friction"),
    ("Body-mass-bool", lambda: Body(True, 9.8, 0.03), "Body.mass"),
    ("Body-gravity-str", lambda: Body(0.5, "9.8", 0.03), "Body.gravity"),
    ("Body-radius-nan", lambda: Body(0.5, 9.8, NAN), "Body.radius"),
    ("Body-inertia-str", lambda: Body(0.5, 9.8, 0.03, "x"), "Body.inertia"),
    ("Body-inertia-neg", lambda: Body(0.5, 9.8, 0.03, -1.0), "Body.inertia"),
    ("Interval-lo-str", lambda: g.Interval("a", "b"), "lo"),
    ("Interval-hi-nan", lambda: g.Interval(0.0, NAN), "hi"),
    ("Interval-lo-gt-hi", lambda: g.Interval(2.0, 1.0), "interval"),
    ("as_problem-None", lambda: g.as_problem(None), "problem"),
    # --- feasible_angles
    ("feasible-load-force-neg-issue", lambda: g.feasible_angles(P, 1, Load(180, -1)), "Load.force"),
    ("feasible-load-nan-issue", lambda: g.feasible_angles(P, 1, Load(NAN)), "Load.angle_deg"),
    ("feasible-load-tuple", lambda: g.feasible_angles(P, 1.0, (180.0, 1.0, 0.0)), "load"),
    ("feasible-load-None", lambda: g.feasible_angles(P, 1.0, None), "load"),
    ("feasible-squeeze-neg", lambda: g.feasible_angles(P, -1.0), "squeeze"),
    ("feasible-squeeze-nan", lambda: g.feasible_angles(P, NAN), "squeeze"),
    ("feasible-squeeze-inf", lambda: g.feasible_angles(P, INF), "squeeze"),
    ("feasible-squeeze-str", lambda: g.feasible_angles(P, "1"), "squeeze"),
    ("feasible-squeeze-bool", lambda: g.feasible_angles(P, True), "squeeze"),
    ("feasible-squeeze-None", lambda: g.feasible_angles(P, None), "squeeze"),
    ("feasible-option-unknown", lambda: g.feasible_angles(P, 1.0, grid_point=10), "grid_point"),
    ("feasible-problem-None", lambda: g.feasible_angles(None, 1.0), "problem"),
    ("feasible-problem-hand", lambda: g.feasible_angles(HAND, 1.0), "problem"),
    # --- feasible_angles_many
    ("feasible_many-edge-90-issue", lambda: g.feasible_angles_many(P, [1.0], edge_deg=90), "edge_deg"),
    ("feasible_many-edge-0", lambda: g.feasible_angles_many(P, [1.0], edge_deg=0.0), "edge_deg"),
    ("feasible_many-edge-below-bound", lambda: g.feasible_angles_many(P, [1.0], edge_deg=1e-12), "edge_deg"),
    ("feasible_many-edge-nan", lambda: g.feasible_angles_many(P, [1.0], edge_deg=NAN), "edge_deg"),
    ("feasible_many-edge-1", lambda: g.feasible_angles_many(P, [1.0], edge_deg=1.0), "edge_deg"),
    ("feasible_many-xtol-0-issue", lambda: g.feasible_angles_many(P, [1.0], xtol_deg=0), "xtol_deg"),
    ("feasible_many-xtol-neg", lambda: g.feasible_angles_many(P, [1.0], xtol_deg=-1e-11), "xtol_deg"),
    ("feasible_many-xtol-nan", lambda: g.feasible_angles_many(P, [1.0], xtol_deg=NAN), "xtol_deg"),
    ("feasible_many-xtol-inf", lambda: g.feasible_angles_many(P, [1.0], xtol_deg=INF), "xtol_deg"),
    ("feasible_many-xtol-10", lambda: g.feasible_angles_many(P, [1.0], xtol_deg=10.0), "xtol_deg"),
    ("feasible_many-xtol-str", lambda: g.feasible_angles_many(P, [1.0], xtol_deg="1e-11"), "xtol_deg"),
    ("feasible_many-grid-0", lambda: g.feasible_angles_many(P, [1.0], grid_points=0), "grid_points"),
    ("feasible_many-grid-float", lambda: g.feasible_angles_many(P, [1.0], grid_points=36.5), "grid_points"),
    ("feasible_many-grid-bool", lambda: g.feasible_angles_many(P, [1.0], grid_points=True), "grid_points"),
    ("feasible_many-grid-str", lambda: g.feasible_angles_many(P, [1.0], grid_points="3600"), "grid_points"),
    ("feasible_many-tangency-neg", lambda: g.feasible_angles_many(P, [1.0], tangency_atol=-1.0), "tangency_atol"),
    ("feasible_many-tangency-nan", lambda: g.feasible_angles_many(P, [1.0], tangency_atol=NAN), "tangency_atol"),
    ("feasible_many-tangency-1", lambda: g.feasible_angles_many(P, [1.0], tangency_atol=1.0), "tangency_atol"),
    ("feasible_many-merge-1", lambda: g.feasible_angles_many(P, [1.0], merge_tol=1.0), "merge_tol"),
    ("feasible_many-merge-neg", lambda: g.feasible_angles_many(P, [1.0], merge_tol=-1e-9), "merge_tol"),
    ("feasible_many-merge-nan", lambda: g.feasible_angles_many(P, [1.0], merge_tol=NAN), "merge_tol"),
    ("feasible_many-budget-0", lambda: g.feasible_angles_many(P, [1.0], scan_budget=0), "scan_budget"),
    ("feasible_many-budget-float", lambda: g.feasible_angles_many(P, [1.0], scan_budget=1e7), "scan_budget"),
    ("feasible_many-block-elements-0", lambda: g.feasible_angles_many(P, [1.0], block_elements=0),
     "block_elements"),
    ("feasible_many-block-elements-str", lambda: g.feasible_angles_many(P, [1.0], block_elements="x"),
     "block_elements"),
    ("feasible_many-block-points-None", lambda: g.feasible_angles_many(P, [1.0], block_points=None), "block_points"),
    ("feasible_many-squeezes-str", lambda: g.feasible_angles_many(P, "12"), "squeezes"),
    ("feasible_many-squeezes-scalar", lambda: g.feasible_angles_many(P, 1.0), "squeezes"),
    ("feasible_many-squeezes-None", lambda: g.feasible_angles_many(P, None), "squeezes"),
    ("feasible_many-squeezes-2d", lambda: g.feasible_angles_many(P, np.ones((2, 2))), "squeezes"),
    ("feasible_many-squeezes-neg", lambda: g.feasible_angles_many(P, [1.0, -1.0]), r"squeezes\[1\]"),
    ("feasible_many-squeezes-nan", lambda: g.feasible_angles_many(P, [NAN]), r"squeezes\[0\]"),
    ("feasible_many-squeezes-str-item", lambda: g.feasible_angles_many(P, [1.0, "2"]), r"squeezes\[1\]"),
    ("feasible_many-load-str", lambda: g.feasible_angles_many(P, [1.0], "load"), "load"),
    # --- load_tolerance
    ("tolerance-angle-0", lambda: g.load_tolerance(P, 0.0, 1.0), "angle_deg"),
    ("tolerance-angle-180", lambda: g.load_tolerance(P, 180.0, 1.0), "angle_deg"),
    ("tolerance-angle-nan", lambda: g.load_tolerance(P, NAN, 1.0), "angle_deg"),
    ("tolerance-angle-str", lambda: g.load_tolerance(P, "135", 1.0), "angle_deg"),
    ("tolerance-angle-bool", lambda: g.load_tolerance(P, True, 1.0), "angle_deg"),
    ("tolerance-angle-array", lambda: g.load_tolerance(P, [135.0], 1.0), "angle_deg"),
    ("tolerance-squeeze-neg", lambda: g.load_tolerance(P, 135.0, -1.0), "squeeze"),
    ("tolerance-squeeze-inf", lambda: g.load_tolerance(P, 135.0, INF), "squeeze"),
    ("tolerance-squeeze-str", lambda: g.load_tolerance(P, 135.0, "1"), "squeeze"),
    ("tolerance-load-tuple", lambda: g.load_tolerance(P, 135.0, 1.0, (180.0, 1.0, 0.0)), "load"),
    ("tolerance-load-None", lambda: g.load_tolerance(P, 135.0, 1.0, None), "load"),
    ("tolerance-vary-unknown", lambda: g.load_tolerance(P, 135.0, 1.0, vary="angle"), "vary"),
    ("tolerance-vary-None", lambda: g.load_tolerance(P, 135.0, 1.0, vary=None), "vary"),
    ("tolerance-vary-int", lambda: g.load_tolerance(P, 135.0, 1.0, vary=5), "vary"),
    ("tolerance-vary-item-int", lambda: g.load_tolerance(P, 135.0, 1.0, vary=["alpha", 3]), "vary"),
    ("tolerance-zero_rtol-nan", lambda: g.load_tolerance(P, 135.0, 1.0, zero_rtol=NAN), "zero_rtol"),
    ("tolerance-zero_rtol-1", lambda: g.load_tolerance(P, 135.0, 1.0, zero_rtol=1.0), "zero_rtol"),
    ("tolerance-zero_rtol-neg", lambda: g.load_tolerance(P, 135.0, 1.0, zero_rtol=-1e-12), "zero_rtol"),
    ("tolerance-merge_tol-2", lambda: g.load_tolerance(P, 135.0, 1.0, merge_tol=2.0), "merge_tol"),
    # --- adaptive_tolerance
    ("adaptive-angle-0", lambda: g.adaptive_tolerance(P, 0.0), "angle_deg"),
    ("adaptive-load-tuple", lambda: g.adaptive_tolerance(P, 135.0, (180.0, 1.0, 0.0)), "load"),
    ("adaptive-vary-unknown", lambda: g.adaptive_tolerance(P, 135.0, vary=("force", "torque")), "vary"),
    ("adaptive-squeeze_max-nan", lambda: g.adaptive_tolerance(P, 135.0, squeeze_max=NAN), "squeeze_max"),
    ("adaptive-squeeze_max-neg", lambda: g.adaptive_tolerance(P, 135.0, squeeze_max=-1.0), "squeeze_max"),
    ("adaptive-squeeze_max-str", lambda: g.adaptive_tolerance(P, 135.0, squeeze_max="5"), "squeeze_max"),
    ("adaptive-zero_rtol-1", lambda: g.adaptive_tolerance(P, 135.0, zero_rtol=1.0), "zero_rtol"),
    ("adaptive-merge_tol-nan", lambda: g.adaptive_tolerance(P, 135.0, merge_tol=NAN), "merge_tol"),
    # --- load_envelope
    ("envelope-angle-180", lambda: g.load_envelope(P, 180.0, 1.0), "angle_deg"),
    ("envelope-squeeze-neg", lambda: g.load_envelope(P, 135.0, -1.0), "squeeze"),
    ("envelope-step-0", lambda: g.load_envelope(P, 135.0, 1.0, step_deg=0.0), "step_deg"),
    ("envelope-step-nan", lambda: g.load_envelope(P, 135.0, 1.0, step_deg=NAN), "step_deg"),
    ("envelope-step-str", lambda: g.load_envelope(P, 135.0, 1.0, step_deg="15"), "step_deg"),
    ("envelope-step-big", lambda: g.load_envelope(P, 135.0, 1.0, step_deg=720.0), "step_deg"),
    ("envelope-moment-nan", lambda: g.load_envelope(P, 135.0, 1.0, moment=NAN), "moment"),
    ("envelope-moment-str", lambda: g.load_envelope(P, 135.0, 1.0, moment="0"), "moment"),
    ("envelope-zero_rtol-1", lambda: g.load_envelope(P, 135.0, 1.0, zero_rtol=1.0), "zero_rtol"),
    ("envelope-merge_tol-neg", lambda: g.load_envelope(P, 135.0, 1.0, merge_tol=-1.0), "merge_tol"),
    # --- withstand
    ("withstand-angle-0", lambda: g.withstand(P, 0.0, 1.0), "angle_deg"),
    ("withstand-angle-str", lambda: g.withstand(P, "135", 1.0), "angle_deg"),
    ("withstand-squeeze-neg", lambda: g.withstand(P, 135.0, -1.0), "squeeze"),
    ("withstand-squeeze-str", lambda: g.withstand(P, 135.0, "1"), "squeeze"),
    ("withstand-alpha-str", lambda: g.withstand(P, 135.0, 1.0, alpha=("170", "190")), "alpha"),
    ("withstand-alpha-nan", lambda: g.withstand(P, 135.0, 1.0, alpha=(NAN, 190.0)), "alpha"),
    ("withstand-alpha-scalar", lambda: g.withstand(P, 135.0, 1.0, alpha=180.0), "alpha"),
    ("withstand-alpha-triple", lambda: g.withstand(P, 135.0, 1.0, alpha=(1.0, 2.0, 3.0)), "alpha"),
    ("withstand-alpha-long", lambda: g.withstand(P, 135.0, 1.0, alpha=(0.0, 400.0)), "alpha"),
    ("withstand-force-neg", lambda: g.withstand(P, 135.0, 1.0, force=(-1.0, 1.0)), "force"),
    ("withstand-force-bool", lambda: g.withstand(P, 135.0, 1.0, force=(True, 2.0)), "force"),
    ("withstand-force-inf", lambda: g.withstand(P, 135.0, 1.0, force=(0.0, INF)), "force"),
    ("withstand-force-order", lambda: g.withstand(P, 135.0, 1.0, force=(2.0, 1.0)), "force"),
    ("withstand-moment-nan", lambda: g.withstand(P, 135.0, 1.0, moment=(NAN, 0.0)), "moment"),
    ("withstand-moment-order", lambda: g.withstand(P, 135.0, 1.0, moment=(1.0, 0.0)), "moment"),
    ("withstand-moment-None", lambda: g.withstand(P, 135.0, 1.0, moment=None), "moment"),
    ("withstand-zero_rtol-nan", lambda: g.withstand(P, 135.0, 1.0, zero_rtol=NAN), "zero_rtol"),
    ("withstand-zero_rtol-1", lambda: g.withstand(P, 135.0, 1.0, zero_rtol=1.0), "zero_rtol"),
    # --- optimize
    ("optimize-load-nan-issue", lambda: g.optimize(P, load=Load(NAN)), "Load.angle_deg"),
    ("optimize-load-tuple", lambda: g.optimize(P, load=(180.0, 1.0, 0.0)), "load"),
    ("optimize-index-unknown", lambda: g.optimize(P, "radius"), "index"),
    ("optimize-index-list", lambda: g.optimize(P, ["disturbance_radius"]), "index"),
    ("optimize-index-None", lambda: g.optimize(P, None), "index"),
    ("optimize-squeeze_max-nan", lambda: g.optimize(P, squeeze_max=NAN), "squeeze_max"),
    ("optimize-squeeze_max-inf", lambda: g.optimize(P, squeeze_max=INF), "squeeze_max"),
    ("optimize-squeeze_max-neg", lambda: g.optimize(P, squeeze_max=-1.0), "squeeze_max"),
    ("optimize-squeeze_max-str", lambda: g.optimize(P, squeeze_max="5"), "squeeze_max"),
    ("optimize-grid-0", lambda: g.optimize(P, grid_deg=0.0), "grid_deg"),
    ("optimize-grid-tiny", lambda: g.optimize(P, grid_deg=1e-9), "grid_deg"),
    ("optimize-grid-nan", lambda: g.optimize(P, grid_deg=NAN), "grid_deg"),
    ("optimize-grid-big", lambda: g.optimize(P, grid_deg=1000.0), "grid_deg"),
    ("optimize-n_optima-0", lambda: g.optimize(P, n_optima=0), "n_optima"),
    ("optimize-n_optima-bool", lambda: g.optimize(P, n_optima=True), "n_optima"),
    ("optimize-n_optima-float", lambda: g.optimize(P, n_optima=4.0), "n_optima"),
    ("optimize-n_optima-huge", lambda: g.optimize(P, n_optima=10**6), "n_optima"),
    ("optimize-refine-0", lambda: g.optimize(P, refine_iterations=0), "refine_iterations"),
    ("optimize-refine-huge", lambda: g.optimize(P, refine_iterations=10**9), "refine_iterations"),
    ("optimize-progress-str", lambda: g.optimize(P, progress="bar"), "progress"),
    # --- motion, motion_blocks, motion_loads, body_of
    ("motion-t-backwards-across-blocks-issue", lambda: g.motion(CAN, [TRAJ, TRAJ]), "trajectory"),
    ("motion-t-backwards-in-block", lambda: g.motion(CAN, _by_hand([0.0, 2.0, 1.0])), r"trajectory\.t"),
    ("motion-t-repeated-in-blocks", lambda: g.motion(CAN, [_by_hand([0.0, 1.0]), _by_hand([1.0, 2.0])]),
     "trajectory"),
    ("motion-t-nan", lambda: g.motion(CAN, _by_hand([0.0, NAN])), r"trajectory\.t"),
    ("motion-trajectory-str", lambda: g.motion(CAN, "configs/pick_place.csv"), "trajectory"),
    ("motion-trajectory-None", lambda: g.motion(CAN, None), "trajectory"),
    ("motion-trajectory-items", lambda: g.motion(CAN, [1.0, 2.0]), "trajectory"),
    ("motion-trajectory-ragged", lambda: g.motion(CAN, replace(TRAJ, ax=np.zeros(2))), r"trajectory\.ax"),
    ("motion-angle-0", lambda: _motion(angle_deg=0.0, squeeze=1.0), "angle_deg"),
    ("motion-angle-str", lambda: _motion(angle_deg="120", squeeze=1.0), "angle_deg"),
    ("motion-squeeze-neg", lambda: _motion(angle_deg=120.0, squeeze=-1.0), "squeeze"),
    ("motion-squeeze-nan", lambda: _motion(angle_deg=120.0, squeeze=NAN), "squeeze"),
    ("motion-body-str", lambda: _motion(body="can"), "body"),
    ("motion-block-0", lambda: _motion(block=0), "block"),
    ("motion-block-bool", lambda: _motion(block=True), "block"),
    ("motion-block-float", lambda: _motion(block=10.5), "block"),
    ("motion-keep_samples-str", lambda: _motion(keep_samples="yes"), "keep_samples"),
    ("motion-on_block-int", lambda: _motion(on_block=5), "on_block"),
    ("motion-zero_rtol-nan", lambda: _motion(zero_rtol=NAN), "zero_rtol"),
    ("motion-problem-None", lambda: g.motion(None, TRAJ), "problem"),
    ("motion_blocks-angle-0", lambda: _motion_blocks_eagerly(angle_deg=0.0), "angle_deg"),
    ("motion_blocks-squeeze-str", lambda: _motion_blocks_eagerly(squeeze="1"), "squeeze"),
    ("motion_blocks-body-None", lambda: _motion_blocks_eagerly(body=None), "body"),
    ("motion_blocks-block-0", lambda: _motion_blocks_eagerly(block=0), "block"),
    ("motion_blocks-trajectory-int", lambda: _motion_blocks_eagerly(trajectory=5), "trajectory"),
    ("motion_blocks-t-backwards", lambda: _motion_blocks_eagerly(trajectory=_by_hand([1.0, 0.0])),
     r"trajectory\.t"),
    ("motion_blocks-zero_rtol-1", lambda: _motion_blocks_eagerly(zero_rtol=1.0), "zero_rtol"),
    ("motion_loads-body-None", lambda: g.motion_loads(CAN, None, TRAJ), "body"),
    ("motion_loads-trajectory-list", lambda: g.motion_loads(CAN, BODY, [TRAJ]), "trajectory"),
    ("motion_loads-scale-neg", lambda: g.motion_loads(CAN, BODY, TRAJ, scale=-1.0), "scale"),
    ("motion_loads-scale-nan", lambda: g.motion_loads(CAN, BODY, TRAJ, scale=NAN), "scale"),
    ("motion_loads-scale-str", lambda: g.motion_loads(CAN, BODY, TRAJ, scale="1"), "scale"),
    ("body_of-problem", lambda: g.body_of(P), "spec"),
    ("body_of-None", lambda: g.body_of(None), "spec"),
    # --- quality
    ("force_closure-angle-0", lambda: g.force_closure(P, 0.0), "angle_deg"),
    ("force_closure-angle-str", lambda: g.force_closure(P, "90"), "angle_deg"),
    ("force_closure-angle-bool-array", lambda: g.force_closure(P, np.array([True])), "angle_deg"),
    ("force_closure-problem-None", lambda: g.force_closure(None, 90.0), "problem"),
    ("epsilon_l1-angle-nan", lambda: g.epsilon_l1(P, [90.0, NAN]), "angle_deg"),
    ("epsilon_l1-flat_tol-1", lambda: g.epsilon_l1(P, 90.0, flat_tol=1.0), "flat_tol"),
    ("epsilon_l1-flat_tol-nan", lambda: g.epsilon_l1(P, 90.0, flat_tol=NAN), "flat_tol"),
    ("epsilon_l1-problem-spec", lambda: g.epsilon_l1("spec", 90.0), "problem"),
    ("disturbance-angle-180", lambda: g.disturbance_radius(P, 180.0, 1.0), "angle_deg"),
    ("disturbance-squeeze-neg", lambda: g.disturbance_radius(P, 135.0, [1.0, -1.0]), "squeeze"),
    ("disturbance-load_angle-inf", lambda: g.disturbance_radius(P, 135.0, 1.0, INF), "load_angle_deg"),
    ("disturbance-force-neg", lambda: g.disturbance_radius(P, 135.0, 1.0, 180.0, -1.0), "force"),
    ("disturbance-moment-nan", lambda: g.disturbance_radius(P, 135.0, 1.0, 180.0, 1.0, NAN), "moment"),
    ("disturbance-moment-str", lambda: g.disturbance_radius(P, 135.0, 1.0, 180.0, 1.0, "0"), "moment"),
    ("disturbance-shapes", lambda: g.disturbance_radius(P, [100.0, 135.0], [1.0, 2.0, 3.0]), "angle_deg, squeeze"),
    ("grasp_quality-angle-str", lambda: g.grasp_quality(P, "135", 1.0), "angle_deg"),
    ("grasp_quality-squeeze-neg", lambda: g.grasp_quality(P, 135.0, -1.0), "squeeze"),
    ("grasp_quality-load_angle-nan", lambda: g.grasp_quality(P, 135.0, 1.0, NAN), "load_angle_deg"),
    ("grasp_quality-force-neg", lambda: g.grasp_quality(P, 135.0, 1.0, 180.0, -1.0), "force"),
    ("grasp_quality-moment-inf", lambda: g.grasp_quality(P, 135.0, 1.0, 180.0, 1.0, INF), "moment"),
    # --- building blocks: contact, kinematics
    ("contact_forces-theta-str", lambda: g.contact_forces("a", [1.0, 0.0, -1.0, 0.0]), "theta_rad"),
    ("contact_forces-theta-nan", lambda: g.contact_forces(NAN, [1.0, 0.0, -1.0, 0.0]), "theta_rad"),
    ("contact_forces-q-shape", lambda: g.contact_forces(1.0, [1.0, 0.0, -1.0]), "q"),
    ("contact_forces-q-nan", lambda: g.contact_forces(1.0, [1.0, 0.0, NAN, 0.0]), "q"),
    ("contact_forces-shapes", lambda: g.contact_forces([1.0, 2.0], np.zeros((3, 4))), "theta_rad, q"),
    ("friction_angles-shape", lambda: g.friction_angles([1.0, 0.0]), "forces"),
    ("friction_angles-inf", lambda: g.friction_angles([INF, 0.0, 1.0, 0.0]), "forces"),
    ("friction_angles-str", lambda: g.friction_angles("abcd"), "forces"),
    ("grasp_matrix-theta-nan", lambda: g.grasp_matrix(NAN), "theta_rad"),
    ("grasp_matrix-radius-0", lambda: g.grasp_matrix(1.0, 0.0), "radius"),
    ("grasp_matrix-radius-str", lambda: g.grasp_matrix(1.0, "1"), "radius"),
    ("load_vector-squeeze-neg", lambda: g.load_vector(-1.0), "squeeze"),
    ("load_vector-load_angle-nan", lambda: g.load_vector(1.0, NAN), "load_angle_deg"),
    ("load_vector-force-neg", lambda: g.load_vector(1.0, 180.0, [1.0, -1.0]), "force"),
    ("load_vector-moment-inf", lambda: g.load_vector(1.0, 180.0, 1.0, INF), "moment"),
    ("load_vector-shapes", lambda: g.load_vector([1.0, 2.0], [170.0, 180.0, 190.0]), "squeeze, load_angle_deg"),
    ("inverse_kinematics-hand-problem", lambda: g.inverse_kinematics(P, 0.5, 1.0), "hand"),
    ("inverse_kinematics-radius-0", lambda: g.inverse_kinematics(HAND, 0.0, 1.0), "radius"),
    ("inverse_kinematics-radius-nan", lambda: g.inverse_kinematics(HAND, NAN, 1.0), "radius"),
    ("inverse_kinematics-theta-str", lambda: g.inverse_kinematics(HAND, 0.5, "1"), "theta_rad"),
    ("inverse_kinematics-theta-inf", lambda: g.inverse_kinematics(HAND, 0.5, [1.0, INF]), "theta_rad"),
    ("forward_kinematics-hand-None", lambda: g.forward_kinematics(None, np.zeros(4)), "hand"),
    ("forward_kinematics-joints-shape", lambda: g.forward_kinematics(HAND, np.zeros(3)), "joints"),
    ("forward_kinematics-joints-scalar", lambda: g.forward_kinematics(HAND, 0.0), "joints"),
    ("forward_kinematics-joints-inf", lambda: g.forward_kinematics(HAND, [0.0, 0.0, INF, 0.0]), "joints"),
    ("forward_kinematics-joints-str", lambda: g.forward_kinematics(HAND, "abcd"), "joints"),
    ("joint_torques-hand-None", lambda: g.joint_torques(None, 0.5, 1.0, np.zeros(4)), "hand"),
    ("joint_torques-forces-shape", lambda: g.joint_torques(HAND, 0.5, 1.0, np.zeros(3)), "forces"),
    ("joint_torques-forces-nan", lambda: g.joint_torques(HAND, 0.5, 1.0, [NAN, 0.0, 0.0, 0.0]), "forces"),
    ("joint_torques-theta-nan", lambda: g.joint_torques(HAND, 0.5, NAN, np.zeros(4)), "theta_rad"),
    ("joint_torques-shapes", lambda: g.joint_torques(HAND, 0.5, [1.0, 2.0], np.zeros((3, 4))), "theta_rad, forces"),
    ("joint_torques-radius-neg", lambda: g.joint_torques(HAND, -0.5, 1.0, np.zeros(4)), "radius"),
    # --- squeeze_range (lead: squeeze.py)
    ("squeeze_range-squeeze_max-nan-issue", lambda: g.squeeze_range(P, 135.0, squeeze_max=NAN),
                 "squeeze_max"),
    ("squeeze_range-squeeze_max-neg", lambda: g.squeeze_range(P, 135.0, squeeze_max=-1.0),
                 "squeeze_max"),
    ("squeeze_range-squeeze_max-str", lambda: g.squeeze_range(P, 135.0, squeeze_max="5"),
                 "squeeze_max"),
    ("squeeze_range-zero_rtol-nan-issue", lambda: g.squeeze_range(P, 100.0, zero_rtol=NAN),
                 "zero_rtol"),
    ("squeeze_range-zero_rtol-1", lambda: g.squeeze_range(P, 100.0, zero_rtol=1.0), "zero_rtol"),
    ("squeeze_range-block-bool", lambda: g.squeeze_range(P, 100.0, block=True), "block"),
    ("squeeze_range-block-0", lambda: g.squeeze_range(P, 100.0, block=0), "block"),
    ("squeeze_range-angle-str", lambda: g.squeeze_range(P, "100"), "angle_deg"),
    ("squeeze_range-angle-bool", lambda: g.squeeze_range(P, True), "angle_deg"),
    ("squeeze_range-angle-0", lambda: g.squeeze_range(P, [100.0, 0.0]), "angle_deg"),
    ("squeeze_range-load_angle-inf", lambda: g.squeeze_range(P, 135.0, INF), "load_angle_deg"),
    ("squeeze_range-load_angle-nan", lambda: g.squeeze_range(P, 135.0, [180.0, NAN]), "load_angle_deg"),
    ("squeeze_range-force-neg", lambda: g.squeeze_range(P, 135.0, 180.0, -1.0), "force"),
    ("squeeze_range-force-str", lambda: g.squeeze_range(P, 135.0, 180.0, "1"), "force"),
    ("squeeze_range-moment-nan", lambda: g.squeeze_range(P, 135.0, 180.0, 1.0, NAN), "moment"),
    ("squeeze_range-shapes", lambda: g.squeeze_range(P, [100.0, 135.0], 180.0, [1.0, 1.0, 1.0]),
                 "angle_deg, load_angle_deg, force, moment"),
    # --- squeeze_interval (lead: squeeze.py)
    ("squeeze_interval-squeeze_max-nan-issue", lambda: g.squeeze_interval(P, 135.0, squeeze_max=NAN),
                 "squeeze_max"),
    ("squeeze_interval-squeeze_max-neg-issue", lambda: g.squeeze_interval(P, 135.0, squeeze_max=-1.0),
                 "squeeze_max"),
    ("squeeze_interval-zero_rtol-nan", lambda: g.squeeze_interval(P, 135.0, zero_rtol=NAN),
                 "zero_rtol"),
    ("squeeze_interval-zero_rtol-1", lambda: g.squeeze_interval(P, 135.0, zero_rtol=1.0), "zero_rtol"),
    ("squeeze_interval-tie_rtol-nan", lambda: g.squeeze_interval(P, 135.0, tie_rtol=NAN), "tie_rtol"),
    ("squeeze_interval-tie_rtol-neg", lambda: g.squeeze_interval(P, 135.0, tie_rtol=-1e-9), "tie_rtol"),
    ("squeeze_interval-squeeze_max-str", lambda: g.squeeze_interval(P, 135.0, squeeze_max="5"), "squeeze_max"),
    ("squeeze_interval-angle-str", lambda: g.squeeze_interval(P, "135"), "angle_deg"),
    ("squeeze_interval-angle-bool", lambda: g.squeeze_interval(P, True), "angle_deg"),
    ("squeeze_interval-load-tuple", lambda: g.squeeze_interval(P, 135.0, (180.0, 1.0, 0.0)), "load"),
    ("squeeze_interval-load-nan", lambda: g.squeeze_interval(P, 135.0, Load(NAN)), "Load.angle_deg"),
    # --- squeeze_function (lead: squeeze.py)
    ("squeeze_function-squeeze_max-nan", lambda: g.squeeze_function(P, squeeze_max=NAN), "squeeze_max"),
    ("squeeze_function-squeeze_max-neg", lambda: g.squeeze_function(P, squeeze_max=-1.0), "squeeze_max"),
    ("squeeze_function-zero_rtol-1", lambda: g.squeeze_function(P, zero_rtol=1.0), "zero_rtol"),
    ("squeeze_function-tie_rtol-nan", lambda: g.squeeze_function(P, tie_rtol=NAN), "tie_rtol"),
    ("squeeze_function-angle-bool", lambda: g.squeeze_function(P)(True), "angle_deg"),
    ("squeeze_function-load-tuple", lambda: g.squeeze_function(P)(135.0, (180.0, 1.0, 0.0)), "load"),
    ("squeeze_function-problem-None", lambda: g.squeeze_function(None), "problem"),
    # --- evaluate (lead: evaluate.py)
    ("evaluate-angle-str", lambda: g.evaluate(P, "135", 1.0), "angle_deg"),
    ("evaluate-angle-bool", lambda: g.evaluate(P, True, 1.0), "angle_deg"),
    ("evaluate-angle-0", lambda: g.evaluate(P, 0.0, 1.0), "angle_deg"),
    ("evaluate-squeeze-str", lambda: g.evaluate(P, 135.0, "1"), "squeeze"),
    ("evaluate-squeeze-bool", lambda: g.evaluate(P, 135.0, [True, False]), "squeeze"),
    ("evaluate-squeeze-inf", lambda: g.evaluate(P, 135.0, INF), "squeeze"),
    ("evaluate-force-neg", lambda: g.evaluate(P, 135.0, 1.0, 180.0, -1.0), "force"),
    ("evaluate-load_angle-nan", lambda: g.evaluate(P, 135.0, 1.0, NAN), "load_angle_deg"),
    ("evaluate-moment-inf", lambda: g.evaluate(P, 135.0, 1.0, 180.0, 1.0, INF), "moment"),
    ("evaluate-moment-None", lambda: g.evaluate(P, 135.0, 1.0, 180.0, 1.0, None), "moment"),
    ("evaluate-shapes", lambda: g.evaluate(P, [100.0, 135.0], [1.0, 2.0, 3.0]), "angle_deg, squeeze"),
    ("evaluate-block-bool", lambda: g.evaluate(P, 135.0, 1.0, block=True), "block"),
    ("evaluate-block-float", lambda: g.evaluate(P, 135.0, 1.0, block=8192.0), "block"),
    ("evaluate-block-0", lambda: g.evaluate(P, 135.0, 1.0, block=0), "block"),
    # --- constraints (lead: constraints.py)
    ("margin_model-problem-None", lambda: g.margin_model(None, 1.0), "problem"),
    ("margin_model-theta-str", lambda: g.margin_model(P, "1"), "theta_rad"),
    ("margin_model-theta-nan", lambda: g.margin_model(P, NAN), "theta_rad"),  # via inverse_kinematics
    ("margin_model-theta-nan-no-hand", lambda: g.margin_model(GraspProblem(0.5), NAN), "theta_rad"),
    ("constraints_of-problem-None", lambda: g.constraints_of(None), "problem"),
    # --- trajectory input (lead: trajectory.py)
    ("iter_trajectory-block-str", lambda: next(g.iter_trajectory(ROOT / "configs" / "pick_place.csv",
                                                                              block="x")), "block"),
    ("iter_trajectory-block-bool", lambda: next(g.iter_trajectory(ROOT / "configs" / "pick_place.csv",
                                                                               block=True)), "block"),
    ("iter_trajectory-block-0", lambda: next(g.iter_trajectory(ROOT / "configs" / "pick_place.csv", block=0)),
     "block"),
    ("read_trajectory-source-None", lambda: g.read_trajectory(None), "source"),
    ("read_trajectory-source-int", lambda: g.read_trajectory(5), "source"),
    ("spool_trajectory-block-float", lambda: g.spool_trajectory(ROOT / "configs" / "pick_place.csv",
                                                                            block=2.5), "block"),
]


def _param(case):
    case_id, call, name, *marks = case
    return pytest.param(call, name, id=case_id, marks=marks)


@pytest.mark.parametrize("call, name", [_param(c) for c in CASES])
def test_a_bad_argument_is_a_model_error_naming_it(call, name):
    with pytest.raises(ModelError, match=rf"^{name}(?!\w)"):
        call()


def test_the_table_has_one_id_per_row():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))


# ---------------------------------------------------------------------------------------------------------------
# What stays allowed: the checks refuse nothing the documentation allows


def test_good_values_at_the_ends_of_each_range_are_accepted():
    assert Load(1e300, 0.0, -1e300).angle_deg == 1e300  # α is periodic: any finite angle
    assert Load(np.float64(170.0), np.int64(1), 0).force == 1.0 and type(Load(170, 1, 0).angle_deg) is float
    assert Load(np.float32(170.0)).angle_deg == 170.0 and Load(np.asarray(170.0)).angle_deg == 170.0
    res = g.feasible_angles_many(P, np.array([0.0, 1.0]), grid_points=1, xtol_deg=1.0, edge_deg=1e-3,
                                 tangency_atol=0.0, merge_tol=0.0, scan_budget=2, block_elements=1, block_points=1)
    assert len(res) == 2
    assert g.feasible_angles(P, 1, edge_deg=1e-9, xtol_deg=1e-300).feasible.as_lists()[0][0] == pytest.approx(90.0)
    assert g.feasible_angles_many(P, []) == []
    g.load_tolerance(P, 1e-9, 0, vary="force", zero_rtol=0.0, merge_tol=0.999)
    g.load_tolerance(P, np.float64(135.0), np.int64(1), vary=("alpha", "alpha"))
    g.adaptive_tolerance(P, 180.0 - 1e-9, squeeze_max=INF)
    g.adaptive_tolerance(P, 135.0, squeeze_max=0)
    g.load_envelope(P, 135.0, 1.0, step_deg=360.0, moment=-1e300)
    assert g.withstand(P, 135.0, 0, alpha=(350, 10), force=(0, 0), moment=(-1, -1), zero_rtol=0.0).rows
    g.optimize(P, "epsilon_l1", squeeze_max=0.0, grid_deg=180.0, n_optima=1, refine_iterations=1, progress=print)
    g.force_closure(P, [1e-9, 90, 180 - 1e-9])
    g.epsilon_l1(P, 90.0, flat_tol=0.0)
    g.disturbance_radius(P, [[100.0], [135.0]], [0.0, 1.0], 0, 0, 0)
    g.grasp_quality(P, 135, 1, 180, 0, 0)
    assert g.contact_forces(0.0, g.load_vector(1.0)).shape == (4,)  # the singular end is documented: ±inf/nan
    assert np.isnan(g.friction_angles([NAN, 0.0, 1.0, 0.0])[0])
    ik = g.inverse_kinematics(HAND, 0.5, [1.0, 100.0])  # far outside (0, π): unreachable, nan joints, no error
    assert g.forward_kinematics(HAND, ik.joints).shape == (2, 2, 2)  # nan joints in, nan tips out
    g.joint_torques(HAND, 0.5, [[1.0], [2.0]], np.zeros((3, 4)))
    g.grasp_matrix(np.zeros((2, 3)), 2)
    g.Interval(-INF, INF)
    g.Interval(0, 1)


def test_motion_accepts_blocks_that_continue_and_empty_blocks():
    a = Trajectory.from_arrays([0.0, 0.5])
    b = Trajectory.from_arrays([0.75, 1.0])
    empty = replace(a, **{c: np.zeros(0) for c in ("t", "ax", "ay", "hand_deg", "alpha_dd", "fx", "fy", "mz",
                                                   "lines")})
    res = g.motion(CAN, iter([a, empty, b]), keep_samples=np.bool_(False), on_block=lambda blk: None)
    assert res.samples == 4 and res.t_range == (0.0, 1.0)
    assert g.motion(CAN, a, block=1).samples == 2
    assert len(list(g.motion_blocks(CAN, BODY, [a, b], 120.0, 1))) == 2


def test_the_blocks_of_an_iterable_are_checked_as_they_are_reached():
    """motion_blocks streams: the second block's bad t is found when the second block is reached."""
    blocks = g.motion_blocks(CAN, BODY, [TRAJ, TRAJ], 120.0, 1.0)
    assert len(next(blocks)) == 3
    with pytest.raises(ModelError, match=r"^trajectory block 1: t must increase across blocks"):
        next(blocks)


def test_an_issue_example_answers_again_once_its_argument_is_right():
    """The issue's squeeze_range(P, 100, zero_rtol=nan) → [0, inf]: with a valid zero_rtol it is [0.350, 1.099]."""
    lo, hi = g.squeeze_range(P, 100.0, zero_rtol=1e-12)
    assert (round(float(lo), 3), round(float(hi), 3)) == (0.35, 1.099)
    assert g.feasible_angles(P, 1, Load(180, 1)).feasible.as_lists()[0][0] == pytest.approx(90.0)


# ---------------------------------------------------------------------------------------------------------------
# The checkers themselves


@pytest.mark.parametrize("kw, good, bad", [
    (dict(), [0.0, -1e308, 5, np.float32(1.5)], [NAN, INF, -INF, True, "1", None, 1j, [1.0], 10**400]),
    (dict(lo=0.0), [0.0, 1e308], [-1e-300, INF, NAN]),
    (dict(lo=0.0, lo_open=True), [1e-300], [0.0, -0.0]),
    (dict(lo=0.0, finite=False), [0.0, INF], [-INF, NAN]),
    (dict(lo=0.0, hi=1.0, hi_open=True), [0.0, 0.5, np.nextafter(1.0, 0.0)], [1.0, NAN, -0.0 - 1e-300]),
])
def test_check_real_ranges(kw, good, bad):
    for v in good:
        assert check_real(v, "x", **kw) == float(v) and type(check_real(v, "x", **kw)) is float
    for v in bad:
        with pytest.raises(ModelError, match=r"^x must be a"):
            check_real(v, "x", **kw)


def test_the_messages_say_what_is_allowed_and_what_was_given():
    cases = [
        (lambda: check_real(-1, "squeeze", lo=0.0), "squeeze must be a finite number ≥ 0 (got -1)"),
        (lambda: check_rtol(NAN, "zero_rtol"), "zero_rtol must be a number in [0, 1) (got nan)"),
        (lambda: check_squeeze_keywords(NAN, 1e-12, 1e-9), "squeeze_max must be a number ≥ 0, or inf (got nan)"),
        (lambda: check_squeeze_keywords(INF, 1e-12, 1.0), "tie_rtol must be a number in [0, 1) (got 1.0)"),
        (lambda: check_real(90, "edge_deg", lo=1e-9, hi=1e-3), "edge_deg must be a number in [1e-9, 0.001] (got 90)"),
        (lambda: check_count(True, "block"), "block must be an integer ≥ 1 (got True)"),
        (lambda: check_count(10**9, "refine_iterations", 1, 1000),
         "refine_iterations must be an integer in [1, 1000] (got 1000000000)"),
        (lambda: check_theta("abc"), "angle_deg must be a grasp angle θ in [1e-09°, 180° − 1e-09°] (the model is "
                                     "singular at 0° and 180°; got 'abc')"),
        (lambda: as_real_array([1.0, -2.0, 3.0], "force", lo=0.0),
         "force must be a finite number ≥ 0, every element (got -2.0 at index 1)"),
        (lambda: as_real_array(np.zeros((2, 3)), "q", last_axis=4), "q must have shape (..., 4) (got shape (2, 3))"),
        (lambda: check_broadcast(a=np.zeros(2), b=np.zeros(3)), "a, b must broadcast together (got shapes a (2,), "
                                                                "b (3,))"),
    ]
    for call, message in cases:
        with pytest.raises(ModelError) as e:
            call()
        assert str(e.value) == message


def test_check_squeeze_keywords_returns_floats():
    assert check_squeeze_keywords(INF, 1e-12, 1e-9) == (INF, 1e-12, 1e-9)
    assert check_squeeze_keywords(2, 0, np.float64(0.5)) == (2.0, 0.0, 0.5)
    assert all(type(v) is float for v in check_squeeze_keywords(2, 0, np.float64(0.5)))


def test_as_real_array_keeps_a_float_array_and_converts_others():
    a = np.linspace(0, 1, 5)
    assert as_real_array(a, "a") is a
    assert as_real_array([1, 2], "a").dtype == np.float64
    for bad in (np.array([True]), np.array(["1"]), np.array([1 + 0j]), [[1.0], [1.0, 2.0]], None, "1",
                np.array([1.0, None], dtype=object)):
        with pytest.raises(ModelError, match=r"^a must be"):
            as_real_array(bad, "a")
    assert as_real_array([NAN, 1.0], "a", nan_ok=True, lo=0.0).shape == (2,)
    assert re.search("every element", _message(lambda: as_real_array([NAN, -1.0], "a", nan_ok=True, lo=0.0)))


def _message(call) -> str:
    with pytest.raises(ModelError) as e:
        call()
    return str(e.value)
