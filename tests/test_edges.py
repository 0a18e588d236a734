"""Edge cases of the numbers (issue 10, items 1–3, 6, 9): huge limits, near-singular angles,
normalisations that overflow.  One id per case; expected values from the mathematics (the
no-limit answer, closed-form F* ends from the independent reference model), never from the code.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import (
    GraspProblem,
    Hand,
    Load,
    evaluate,
    feasible_angles_many,
    load_config,
    load_tolerance,
    squeeze_function,
    squeeze_interval,
    withstand,
)
from grasp2f.checks import THETA_EDGE_DEG
from grasp2f.config import si_example, thesis_example
from grasp2f.errors import ConfigError, ModelError

from . import reference as ref
from .conftest import THESIS_HAND, random_case

SQUEEZES = (0.0, 1.0, 5.0)
KS = [3, 6, 9, 12, 15, 30, 60, 100, 150, 200, 250, 300, 305, 308]


@pytest.fixture(autouse=True)
def _no_runtime_warnings():
    """Item 9: no RuntimeWarning (overflow, invalid value) at finite extremes."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        yield


def _thesis(**kw) -> GraspProblem:
    base = dict(radius=0.5, friction=(1.0, 1.0), crush=(1.5, 1.5), torque=(1.0,) * 4, hand=THESIS_HAND)
    return GraspProblem(**{**base, **kw})


def _ends(results):
    return [[(iv.lo, iv.hi) for iv in r.feasible] for r in results]


def _assert_same_sets(a, b, atol=1e-9):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert len(x) == len(y), (x, y)
        if x:
            assert_allclose(np.array(x), np.array(y), atol=atol, rtol=0)


# ---------------------------------------------------------------- 1. huge limits
@pytest.mark.parametrize("family", ["crush", "torque"])
@pytest.mark.parametrize("k", KS, ids=[f"1e{k}" for k in KS])
def test_huge_limit_gives_the_no_limit_answer_once_it_cannot_bind(family, k):
    n = 2 if family == "crush" else 4
    big = feasible_angles_many(_thesis(**{family: (10.0 ** k,) * n}), SQUEEZES)
    none = feasible_angles_many(_thesis(**{family: None}), SQUEEZES)
    if k >= 12:
        # C'n and |τ'| stay below ~1e11 on the searched domain [1e-9°, 180° − 1e-9°]: the limit cannot bind
        _assert_same_sets(_ends(big), _ends(none))
        for r in big:
            assert all(family not in "".join(iv.lo_binding + iv.hi_binding) for iv in r.feasible)
    else:
        # it may bind only near the singular ends, and where the answers differ the limit binds
        for rb, rn in zip(big, none):
            for ivb, ivn in zip(rb.feasible, rn.feasible):
                for eb, en, bind in ((ivb.lo, ivn.lo, ivb.lo_binding), (ivb.hi, ivn.hi, ivb.hi_binding)):
                    if abs(eb - en) > 1e-9:
                        assert any(b.startswith(family) for b in bind), (k, eb, en, bind)


@pytest.mark.parametrize("k", KS, ids=[f"1e{k}" for k in KS])
def test_huge_friction_coefficient_is_unisense(k):
    """μ → ∞: |C't| ≤ μ C'n holds exactly where C'n > 0, so friction's set is unisense's set."""
    res = feasible_angles_many(_thesis(friction=(10.0 ** k,) * 2), SQUEEZES)
    for r in res:
        if k >= 12:
            _assert_same_sets([[(iv.lo, iv.hi) for iv in r.families["friction"]]],
                              [[(iv.lo, iv.hi) for iv in r.families["unisense"]]])
    # λ' = 0: friction no longer binds; the range is unisense's 90° up to the clearance tangency
    lo = res[0].feasible.intervals[0].lo
    if k >= 12:
        assert_allclose(lo, 90.0, atol=1e-9)


@pytest.mark.parametrize("k", [3, 6, 15, 100, 300, 307], ids=lambda k: f"1e{k}")
def test_huge_crush_gives_the_exact_force_band_end(k):
    """F* ≤ (C'max − C'n(F*=0)) / ∂C'n/∂F*, from the independent pseudo-inverse contact forces."""
    L = 10.0 ** k
    theta, lam = 135.0, 1.0
    band = load_tolerance(_thesis(crush=(L, L)), theta, lam).force.constraints["crush contact 1"]
    th = np.array(math.radians(theta))
    c0 = ref.contact_forces(th, lam, 180.0, 0.0, 0.0)[0]
    c1 = ref.contact_forces(th, lam, 180.0, 1.0, 0.0)[0]
    expected = (L - c0) / (c1 - c0)
    assert band.intervals[0].lo == 0.0
    assert_allclose(band.intervals[0].hi, expected, rtol=1e-9)
    assert band.intervals[0].hi_binding == ("crush contact 1",)


def test_largest_crush_is_no_limit_on_the_force_band():
    """C'max = 1e308: the end (1e308 − C'n)/0.354 is beyond the largest float — no bound."""
    band = load_tolerance(_thesis(crush=(1e308, 1e308)), 135.0, 1.0).force.families["crush"]
    assert band.intervals[0].hi == math.inf


# ---------------------------------------------------------- 2. near-singular angles
NEAR = [THETA_EDGE_DEG, 3e-9, 1e-7, 1e-4, 0.01, 1.0, 179.0, 180 - 0.01, 180 - 1e-4, 180 - 1e-7, 180 - 3e-9,
        180 - THETA_EDGE_DEG]


@pytest.mark.parametrize("theta", NEAR, ids=[f"{t!r}" for t in NEAR])
def test_every_command_agrees_near_the_singular_ends(theta):
    rng = np.random.default_rng(int(theta * 1e6) % 2**32)
    probs = [_thesis(hand=replace(THESIS_HAND, clearance=False)), _thesis(hand=None, torque=None)]
    probs += [random_case(s)[0] for s in range(4)]
    agree = 0
    for p in probs:
        for _ in range(8):
            lam = float(rng.uniform(0, 3))
            al = float(rng.uniform(150, 210)) if rng.random() < 0.7 else float(rng.uniform(0, 360))
            f, m = float(rng.uniform(0, 1.5)), float(rng.uniform(-0.3, 0.3))
            e = bool(evaluate(p, theta, lam, al, f, m).holds)
            t = load_tolerance(p, theta, lam, Load(al, f, m)).holds_at_nominal
            s = squeeze_interval(p, theta, Load(al, f, m))
            w = withstand(p, theta, lam, (al, al), (f, f), (m, m)).holds
            assert e == t == (s.holds and s.lo <= lam <= s.hi) == w, (theta, lam, al, f, m, e, t, s, w)
            agree += 1
    assert agree == 48


def test_the_nominal_holds_near_the_ends_where_the_mathematics_says_so():
    """No limits but friction and unisense, λ' = 1, nominal load: friction holds on
    [45° + atan ½, 135° + atan ½] and unisense needs θ ≥ atan ½ — so θ → 180° fails, as evaluate says."""
    p = _thesis(hand=None, torque=None, crush=None)
    for theta in (180 - 1e-9, 180 - 1e-6):
        assert not load_tolerance(p, theta, 1.0).holds_at_nominal
        assert "friction contact 1" in load_tolerance(p, theta, 1.0).violated


BAD_THETA = [0.0, 5e-324, 1e-12, THETA_EDGE_DEG / 2, 180 - 1e-12, 180.0, 200.0, math.nan, math.inf]


@pytest.mark.parametrize("theta", BAD_THETA, ids=[repr(t) for t in BAD_THETA])
def test_angles_beyond_the_documented_bound_are_rejected(theta):
    p = _thesis()
    for call in (lambda: evaluate(p, theta, 1.0), lambda: load_tolerance(p, theta, 1.0),
                 lambda: squeeze_interval(p, theta), lambda: withstand(p, theta, 1.0)):
        with pytest.raises(ModelError, match="angle_deg"):
            call()
    if math.isfinite(theta):
        d = thesis_example()
        d["grasp"]["angle_deg"] = theta
        with pytest.raises(ConfigError) as e:
            load_config(d)
        assert e.value.problems[0].field == "grasp.angle_deg" and "singular" in e.value.problems[0].message


# ------------------------------------------------- 3, 6. configs the model cannot take
def _si(sections):
    d = si_example()
    for (sec, key), v in sections.items():
        if v is None:
            d[sec].pop(key)
        else:
            d[sec][key] = v
    return d


def _norm(sections):
    d = thesis_example()
    for (sec, key), v in sections.items():
        d[sec][key] = v
    return d


OUT_OF_RANGE = [
    ("si-mass-1e308", _si({("load", "mass"): 1e308}), "load.mass", "F_nom"),
    ("si-force-1e308", _si({("load", "mass"): None, ("load", "force"): 1e308}), "load.force", "F_nom"),
    ("si-force-1e-320", _si({("load", "mass"): None, ("load", "force"): 1e-320}), "load.force", "F_nom"),
    ("si-torque-1e308", _si({("limits", "torque"): 1e308}), "limits.torque", "normalises"),
    ("si-squeeze-1e308", _si({("grasp", "squeeze"): 1e308}), "grasp.squeeze", "normalises"),
    ("si-crush-tiny", _si({("limits", "crush"): 5e-324}), "limits.crush", "normalises"),
    ("si-moment-huge", _si({("load", "moment"): 1e305}), "load.moment", "normalises"),
    ("palm-width-5e-324", _si({("hand", "palm_width"): 5e-324}), "hand.palm_width", "within a factor"),
    ("palm-width-1e300", _norm({("hand", "palm_width"): 1e300}), "hand.palm_width", "within a factor"),
    ("radius-tiny", _norm({("object", "radius"): 1e-300}), "object.radius", "between 1e-06 and 1e+06"),
    ("sunk-object", _norm({("hand", "object_height"): 0.4}), "hand.object_height", "cut the palm"),
    ("object-on-palm", _norm({("hand", "object_height"): 0.5}), "hand.object_height", "cut the palm"),
    ("norm-squeeze-1e308", _norm({("grasp", "squeeze"): 1e308}), "grasp.squeeze", "normalises"),
    ("radius-1e-160", _norm({("object", "radius"): 1e-160}), "object.radius", "between 1e-06 and 1e+06"),
    ("radius-1e200", _norm({("object", "radius"): 1e200}), "object.radius", "between 1e-06 and 1e+06"),
    ("si-crush-huge-small-force", _si({("limits", "crush"): 1e308, ("load", "mass"): 0.01}), "limits.crush",
     "normalises"),
]


@pytest.mark.parametrize("key", ["crush", "torque"])
def test_the_largest_finite_limit_in_a_config_is_no_limit(key):
    """Issue 10: a config limit of 1e308 (normalised) gives the answer without that limit."""
    d = _norm({("limits", key): 1e308})
    none = thesis_example()
    none["limits"].pop(key)
    got = feasible_angles_many(load_config(d).problem, SQUEEZES)
    want = feasible_angles_many(load_config(none).problem, SQUEEZES)
    _assert_same_sets(_ends(got), _ends(want))


@pytest.mark.parametrize("doc, field, words", [c[1:] for c in OUT_OF_RANGE], ids=[c[0] for c in OUT_OF_RANGE])
def test_out_of_range_configs_name_the_field(doc, field, words):
    with pytest.raises(ConfigError) as e:
        load_config(doc)
    fields = {p.field: p.message for p in e.value.problems}
    assert field in fields and words in fields[field], fields


def test_a_batch_finishes_its_other_configs(tmp_path):
    import json

    import tomli_w
    from typer.testing import CliRunner

    from grasp2f.cli import app

    good = tmp_path / "good.toml"
    good.write_text(tomli_w.dumps(si_example()))
    bad = tmp_path / "bad.toml"
    bad.write_text(tomli_w.dumps(_si({("load", "mass"): 1e308})))
    r = CliRunner().invoke(app, ["evaluate", str(good), str(bad), str(good), "--jsonl"])
    assert r.exit_code == 2
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert len(lines) == 2 and all(d["schema"] == "grasp2f.evaluate/1" for d in lines)
    assert r.stderr.count("error: ") == 1 and "load.mass" in r.stderr


@pytest.mark.parametrize("squeeze_max", [1e3, 1e100, 1e300, 1e308], ids=lambda v: f"{v:g}")
def test_adaptive_bands_with_a_huge_squeeze_max_are_the_unbounded_ones(squeeze_max):
    """Fourier–Motzkin with λ' ≤ λ'max: once λ'max cannot bind, the bands are those without it."""
    p = _thesis()
    from grasp2f import adaptive_tolerance

    big = adaptive_tolerance(p, 135.0, squeeze_max=squeeze_max)
    free = adaptive_tolerance(p, 135.0)
    for var in ("alpha", "force", "moment"):
        assert_allclose(np.array(big[var].band.as_lists(), float), np.array(free[var].band.as_lists(), float),
                        rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("offset", [-1e-9, -1e-11, -1e-12, 1e-12, 1e-11, 1e-9], ids=lambda d: f"{d:+g}")
@pytest.mark.parametrize("end, lam", [(135 + math.degrees(math.atan(0.5)), 1.0), (135.0, 0.0)],
                         ids=["friction-end-lam1", "friction-start-lam0"])
def test_commands_agree_right_next_to_an_exact_endpoint(end, lam, offset):
    """Within 1e-12° of an endpoint known in closed form every command gives the same verdict;
    only closer than rounding (~1e-14°) may they differ (VERDICT_RTOL)."""
    p = _thesis()
    theta = end + offset
    e = bool(evaluate(p, theta, lam).holds)
    t = load_tolerance(p, theta, lam).holds_at_nominal
    s = squeeze_interval(p, theta)
    w = withstand(p, theta, lam).holds
    inside = (offset < 0) if lam == 1.0 else (offset > 0)
    assert e == t == w == (s.holds and s.lo <= lam <= s.hi) == inside, (theta, e, t, w, s)


@pytest.mark.parametrize("theta", [180 - THETA_EDGE_DEG, 180 - 1e-7, THETA_EDGE_DEG, 1e-7], ids=repr)
def test_the_nominal_load_is_exactly_symmetric_near_the_singular_ends(theta):
    """α = 180° has sin α = 0 exactly (not sin π = 1.2e-16, which divided by sin θ ≈ 1.7e-11 was
    a 7e-6 error): with ψ = 0 the two contacts carry mirror-image forces, and at θ → 180° the
    grasp of the review (λ' = 0.3, F* = 0.6) holds in every command, as the closed form says."""
    p = _thesis(hand=replace(THESIS_HAND, clearance=False))
    ev = evaluate(p, theta, 0.3, 180.0, 0.6)
    c1n, c1t, c2n, c2t = ev.forces
    assert c1n == c2n and c1t == -c2t
    if theta > 90:
        assert bool(ev.holds) and load_tolerance(p, theta, 0.3, Load(180.0, 0.6, 0.0)).holds_at_nominal
        assert withstand(p, theta, 0.3, (180.0, 180.0), (0.6, 0.6)).holds


# ---------------------------------------------------------------------------------------------------------------
# The core's own objects refuse what the config refuses: no NameError, ZeroDivisionError or silent nan later

HAND_ARGS = dict(palm_width=1.0, object_height=1.0, finger1=(1.0, 1.0), finger2=(1.0, 1.0))


@pytest.mark.parametrize("field, value", [
    ("palm_width", 0.0), ("palm_width", -1.0), ("palm_width", math.inf), ("object_height", math.nan),
    ("finger1", (1.0, 0.0)), ("finger2", (1.0,)), ("finger1", (1.0, math.inf)), ("tilt_deg", math.nan),
    ("finger2", "ab"), ("palm_width", True),
])
def test_a_hand_with_a_non_finite_or_non_positive_size_is_refused(field, value):
    with pytest.raises(ModelError, match=f"^{field} must be"):
        Hand(**{**HAND_ARGS, field: value})


@pytest.mark.parametrize("field, value", [
    ("radius", 0.0), ("radius", math.nan), ("friction", (math.inf, 1.0)), ("friction", (-0.1, 1.0)),
    ("crush", (math.inf, 1.5)), ("crush", (0.0, 1.5)), ("crush", (1.5,)), ("torque", (math.inf, 1.0, 1.0, 1.0)),
    ("torque", (1.0, 1.0, 1.0, -1.0)), ("torque", (1.0, 1.0)),
])
def test_a_problem_with_a_non_finite_or_non_positive_limit_is_refused(field, value):
    """An infinite limit is None (no limit), as in a config; μ = 0 and 1e308 stay allowed."""
    base = dict(radius=0.5, friction=(1.0, 1.0), crush=(1.5, 1.5), torque=(1.0, 1.0, 1.0, 1.0), hand=Hand(**HAND_ARGS))
    with pytest.raises(ModelError, match=f"^{field} must be"):
        GraspProblem(**{**base, field: value})
    GraspProblem(**{**base, "friction": (0.0, 0.0), "crush": (1e308, 1e308), "torque": None})


def test_a_non_finite_load_angle_is_refused():
    """α = ±inf or nan is not a load (issue 20 §5): Load refuses it, so no path answers one.

    (It was "no squeeze holds" on every path; squeeze_range's arrays: tests/test_api_validation.py.)
    """
    for alpha in (math.inf, -math.inf, math.nan):
        with pytest.raises(ModelError, match=r"^Load\.angle_deg must be a finite number"):
            Load(alpha, 1.0, 0.0)


@pytest.mark.parametrize("bad", ["1.5", None, True, 10**400, [1.0]], ids=["str", "None", "bool", "1e400", "list"])
@pytest.mark.parametrize("keyword", ["squeeze_max", "zero_rtol", "tie_rtol"])
def test_scalar_paths_refuse_a_keyword_that_is_not_a_number_alike(keyword, bad):
    p = load_config(thesis_example()).problem
    for call in (lambda: squeeze_function(p, **{keyword: bad}), lambda: squeeze_interval(p, 135.0, **{keyword: bad})):
        with pytest.raises(ModelError, match=f"^{keyword} must be a number"):
            call()
