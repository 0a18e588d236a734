"""Shared fixtures: the thesis example and seeded random problems."""

from __future__ import annotations

import numpy as np
import pytest

from grasp2f import GraspProblem, Hand

THESIS_HAND = Hand(palm_width=1.0, object_height=1.0, finger1=(1.0, 1.0), finger2=(1.0, 1.0))


@pytest.fixture(autouse=True)
def _no_inherited_columns(monkeypatch):
    """Tables at the piped width unless a test sets COLUMNS itself (pytest-xdist workers inherit COLUMNS=80)."""
    monkeypatch.delenv("COLUMNS", raising=False)


@pytest.fixture
def thesis():
    """Table 4.1: μ = 1, C'max = 1.5, τ'max = 1, r = 0.5, a = l = h = 1, ψ = 0."""
    return GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5), (1.0, 1.0, 1.0, 1.0), THESIS_HAND)


def random_case(seed: int, *, crush=True, torque=True):
    """(GraspProblem, reference-model dict, squeeze) drawn from a seed."""
    rng = np.random.default_rng(seed)
    r = float(rng.uniform(0.2, 0.8))
    hand = dict(a=float(rng.uniform(0.5, 2.0)), h=float(rng.uniform(0.6, 1.8)), psi=float(rng.uniform(-25, 25)),
                knuckles=str(rng.choice(["out", "in"])), f1=tuple(rng.uniform(0.5, 1.6, 2)),
                f2=tuple(rng.uniform(0.5, 1.6, 2)))
    if hand["h"] <= r:  # the object would cut the palm (GraspProblem refuses it): just above it instead,
        hand["h"] = r + 0.05 + (hand["h"] - 0.6)  # without a draw, so every other seed keeps its case
    mu = tuple(rng.uniform(0.2, 1.5, 2))
    cr = tuple(rng.uniform(0.6, 3.0, 2)) if crush else None
    tq = tuple(rng.uniform(0.3, 2.0, 4)) if torque else None
    problem = GraspProblem(r, mu, cr, tq, Hand(hand["a"], hand["h"], hand["f1"], hand["f2"], hand["psi"],
                                              hand["knuckles"]))
    ref = dict(r=r, mu=mu, crush=cr, torque=tq, hand=hand)
    return problem, ref, float(rng.uniform(0.0, 3.0))


def reference_of(problem: GraspProblem) -> dict:
    h = problem.hand
    hand = None if h is None else dict(a=h.palm_width, h=h.object_height, psi=h.tilt_deg, knuckles=h.knuckles,
                                       f1=h.finger1, f2=h.finger2, clearance=h.clearance)
    return dict(r=problem.radius, mu=problem.friction, crush=problem.crush, torque=problem.torque, hand=hand)
