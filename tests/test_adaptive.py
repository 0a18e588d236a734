"""Adaptive bands (λ' re-chosen per load, Fourier–Motzkin) vs the existence of a squeeze."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grasp2f import Load, evaluate
from grasp2f.squeeze import squeeze_interval
from grasp2f.tolerance import adaptive_tolerance

from . import reference as ref
from .conftest import random_case


@pytest.mark.parametrize("seed", range(10))
def test_adaptive_bands_equal_existence_of_a_squeeze(seed):
    problem, r, _ = random_case(seed)
    theta, lam_max = 80.0 + 5 * seed, 3.0
    bands = adaptive_tolerance(problem, theta, Load(180.0, 1.0, 0.1), squeeze_max=lam_max)
    for var, xs in (("alpha", np.linspace(0, 360, 721)), ("force", np.linspace(0, 6, 601)),
                    ("moment", np.linspace(-3, 3, 601))):
        band = bands[var].band
        ends = np.array([e for e in band.ends() if math.isfinite(e)] or [np.inf])
        for x in xs:
            if np.min(np.abs(x - ends)) < 1e-6:
                continue
            kw = {"angle_deg": 180.0, "force": 1.0, "moment": 0.1}
            kw[{"alpha": "angle_deg", "force": "force", "moment": "moment"}[var]] = float(x)
            exists = squeeze_interval(problem, theta, Load(**kw), squeeze_max=lam_max).holds
            assert band.contains(float(x)) == exists, (seed, var, x)
        # an independent λ' scan (reference model): a squeeze it finds lies in the band
        lams = np.linspace(0.0, lam_max, 121)
        for x in xs[::40]:
            kw = dict(alpha_deg=180.0, force=1.0, moment=0.1)
            kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = float(x)
            _, ok = ref.holds(r, np.full_like(lams, theta), lams, **kw)
            if ok.any():
                assert band.contains(float(x), 1e-9), (seed, var, x)
        # and against the independent model: at a band end the needed squeeze holds
        for x, lo, hi in bands[var].end_squeeze:
            if lo is not None:
                kw = dict(alpha_deg=180.0, force=1.0, moment=0.1)
                kw[{"alpha": "alpha_deg", "force": "force", "moment": "moment"}[var]] = x
                lam = 0.5 * (lo + hi)
                ev = evaluate(problem, theta, lam, kw["alpha_deg"], kw["force"], kw["moment"])
                assert np.all(ev.margins > -1e-7)


def test_adaptive_is_never_narrower_than_fixed(thesis):
    from grasp2f import load_tolerance

    fixed = load_tolerance(thesis, 135.0, 1.0)
    ad = adaptive_tolerance(thesis, 135.0, squeeze_max=5.0)
    for var in ("alpha", "force", "moment"):
        for iv in getattr(fixed, var).band:
            assert ad[var].band.contains(iv.lo, 1e-9) and ad[var].band.contains(iv.hi, 1e-9)
    assert ad["force"].band.intervals[0].hi > fixed.force.band.intervals[0].hi
