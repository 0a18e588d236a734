"""The load envelope: one vectorised pass gives, per direction, exactly the F* band of load_tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from grasp2f import Load, load_config, load_envelope, load_tolerance
from grasp2f.errors import ModelError

from .conftest import random_case


def _same(a, b):
    return [(iv.lo, iv.hi, iv.lo_binding, iv.hi_binding) for iv in a] == [
        (iv.lo, iv.hi, iv.lo_binding, iv.hi_binding) for iv in b]


@pytest.mark.parametrize("seed", range(10))
def test_envelope_equals_load_tolerance_direction_by_direction(seed):
    problem, _, lam = random_case(seed)
    theta, moment = 60.0 + 9 * seed, 0.15 * (seed % 3 - 1)
    env = load_envelope(problem, theta, lam, step_deg=2.5, moment=moment)
    assert len(env) == 144
    for alpha, band in env:
        ref = load_tolerance(problem, theta, lam, Load(alpha, 1.0, moment), ("force",)).force.band
        assert _same(band, ref), (seed, alpha)


def test_thesis_envelope_in_closed_form():
    """θ = 135°, λ' = 1: crush binds straight down (F* ≤ 3√2 − 2) and straight up."""
    spec = load_config("configs/whalen1988.toml")
    env = dict(load_envelope(spec.problem, 135.0, 1.0, step_deg=45.0))
    assert env[180.0].intervals[0].hi == pytest.approx(3 * np.sqrt(2) - 2, rel=1e-12)
    assert "crush contact 1" in env[180.0].intervals[0].hi_binding


def test_a_fine_envelope_is_one_fast_call():
    import time

    spec = load_config("configs/whalen1988.toml")
    t = time.process_time()
    env = load_envelope(spec.problem, 135.0, 1.0, step_deg=0.01)
    assert len(env) == 36000
    assert time.process_time() - t < 10.0  # CPU s: was 2 min 39 s direction by direction; ~0.3 s here


@pytest.mark.parametrize("step", [0.0, -1.0, float("nan"), 400.0])
def test_bad_step_is_a_model_error(step):
    spec = load_config("configs/whalen1988.toml")
    with pytest.raises(ModelError, match="step_deg"):
        load_envelope(spec.problem, 135.0, 1.0, step_deg=step)
