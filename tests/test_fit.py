"""`grasp2f fit`: the object sizes for which some grasp holds, checked from first principles.

Each reported end is checked against an independent feasibility test just inside and just outside,
size · (1 ∓ 1e-8): a dense θ scan in which, at every θ, the squeeze interval is built from the reference
model of tests/reference.py (pseudo-inverse contact forces, Cramer's-rule IK, finite-difference torques,
plain-geometry clearance) — every constraint an affine inequality in λ' — and a squeeze that holds is
confirmed by the reference verdict.  Inside, some (θ, λ') must hold; outside, none may, and the
constraints named as binding must on their own admit no squeeze near the end's grasp angle.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import grasp2f
from grasp2f import GraspProblem, Hand, Load, ModelError, fit_sizes, problem_at_size
from grasp2f.cli import app
from tests import reference as ref
from tests.conftest import reference_of

THESIS = "configs/whalen1988.toml"
FAST = dict(best_sizes=0)


def _spec(path=THESIS):
    return grasp2f.load_config(path)


def _rows(cfg, theta_deg, load: Load):
    """Every load constraint as a + b λ' ≥ 0 by the reference model, at grasp angles θ: (a, b) of shape (n, rows);
    and the geometric verdict (reach and clearance), shape (n,)."""
    th = np.deg2rad(np.asarray(theta_deg, float))
    C0 = ref.contact_forces(th, 0.0, load.angle_deg, load.force, load.moment)
    N = ref.contact_forces(th, 1.0, load.angle_deg, load.force, load.moment) - C0
    mu = cfg["mu"]
    a = [C0[:, 0], C0[:, 2]]
    b = [N[:, 0], N[:, 2]]
    for i, (n, t) in enumerate(((0, 1), (2, 3))):
        a += [mu[i] * C0[:, n] - C0[:, t], mu[i] * C0[:, n] + C0[:, t]]
        b += [mu[i] * N[:, n] - N[:, t], mu[i] * N[:, n] + N[:, t]]
    if cfg.get("crush") is not None:
        for i, n in enumerate((0, 2)):
            a.append(cfg["crush"][i] - C0[:, n])
            b.append(-N[:, n])
    fam, _ = ref.holds(cfg, theta_deg, 0.0, load.angle_deg, load.force, load.moment)
    geo = fam["reach"] & fam.get("clearance", True)
    if cfg.get("torque") is not None:
        q = ref.ik_thesis(cfg["hand"], cfg["r"], th)
        q = np.where(np.isfinite(q), q, 0.0)
        t0 = ref.torques_fd(cfg["hand"], th, q, C0)
        tn = ref.torques_fd(cfg["hand"], th, q, C0 + N) - t0
        for j, lim in enumerate(cfg["torque"]):
            a += [lim - t0[:, j], lim + t0[:, j]]
            b += [-tn[:, j], tn[:, j]]
    return np.stack(a, -1), np.stack(b, -1), geo


def _interval(a, b, squeeze_max):
    """The squeeze interval [lo, hi] ∩ [0, λ'max] of rows a + b λ' ≥ 0 per θ (lo > hi: none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        x = -a / b
        lo = np.max(np.where(b > 0, x, -np.inf), axis=-1, initial=0.0)
        hi = np.min(np.where(b < 0, x, np.inf), axis=-1, initial=squeeze_max)
    never = np.any((b == 0) & (a < 0), axis=-1)
    return lo, np.where(never, -np.inf, hi)


def _reference_holds_somewhere(problem, load, squeeze_max, theta):
    """Does some (θ, λ') hold by the reference model among the grasp angles ``theta``?  A witness λ' in the
    middle of the squeeze interval is confirmed by the reference verdict."""
    cfg = reference_of(problem)
    a, b, geo = _rows(cfg, theta, load)
    lo, hi = _interval(a, b, squeeze_max)
    ok = np.nonzero(geo & (lo <= hi))[0]
    for k in ok[:50]:
        lam = 0.5 * (lo[k] + hi[k])
        _, holds = ref.holds(cfg, np.array([theta[k]]), lam, load.angle_deg, load.force, load.moment)
        if holds[0]:
            return True
    return False


def _windows(theta0, half=0.02, n=4001):
    """A dense window around θ0 and a dense scan of the whole open domain."""
    local = np.clip(np.linspace(theta0 - half, theta0 + half, n), 1e-6, 180 - 1e-6)
    return np.concatenate([local, np.linspace(0.01, 179.99, 18000)])


def _check_end(spec_problem, load, end, squeeze_max, **how):
    """The end flips the independent test: holds at size·(1 ∓ 1e-8) inside, fails outside; the binding rows
    alone admit no squeeze just outside near the end's grasp angle."""
    s = end.size
    inward = -1 if end.side == "hi" else 1
    p_in, l_in = problem_at_size(spec_problem, load, s * (1 + inward * 1e-8), **how)
    p_out, l_out = problem_at_size(spec_problem, load, s * (1 - inward * 1e-8), **how)
    theta = _windows(end.angle_deg)
    assert _reference_holds_somewhere(p_in, l_in, squeeze_max, theta)
    assert not _reference_holds_somewhere(p_out, l_out, squeeze_max, theta)
    # the end's own grasp holds by evaluate at the end itself
    p_end, l_end = problem_at_size(spec_problem, load, s, **how)
    assert grasp2f.evaluate(p_end, end.angle_deg, end.squeeze, l_end.angle_deg, l_end.force, l_end.moment).holds
    return p_out, l_out


@pytest.fixture(scope="module")
def thesis_scaled():
    spec = _spec()
    res = fit_sizes(spec.problem, spec.load, squeeze_max=spec.optimize_squeeze_max, scale_load=True,
                    size_range=(0.6, 1.3), samples=3, **FAST)
    return spec, res


def test_scaled_load_end_flips_the_independent_test(thesis_scaled):
    spec, res = thesis_scaled
    assert len(res.intervals) == 1
    iv = res.intervals[0]
    assert iv.lo.size is None  # holds down to the scan's end
    hi = iv.hi
    assert hi.size == pytest.approx(0.990403059, rel=1e-8)
    assert hi.outside / hi.size - 1 <= 1e-9 + 1e-15
    p_out, l_out = _check_end(spec.problem, spec.load, hi, spec.optimize_squeeze_max, scale_load=True)
    # what binds: friction at both contacts and the torque of every joint, at θ ≈ 123.8°
    assert set(hi.binding) == {"friction contact 1", "friction contact 2", "torque joint 1", "torque joint 2",
                               "torque joint 4", "torque joint 5"}
    assert hi.reason.startswith("too large: contacts 1, 2 slip and too heavy for joints 1, 2, 4, 5")
    # those rows alone admit no squeeze just outside, near the end's grasp angle
    cfg = reference_of(p_out)
    th = np.linspace(hi.angle_deg - 0.02, hi.angle_deg + 0.02, 4001)
    a, b, _ = _rows(cfg, th, l_out)
    keep = [2, 3, 4, 5] + list(range(8, 16))  # friction (4 rows), torque (8 rows); crush and unisense dropped
    lo, up = _interval(a[:, keep], b[:, keep], spec.optimize_squeeze_max)
    assert np.all(lo > up)


def test_fixed_height_ends_where_the_object_reaches_the_palm():
    spec = _spec()
    res = fit_sizes(spec.problem, spec.load, squeeze_max=spec.optimize_squeeze_max, height="fixed",
                    size_range=(0.95, 2.0), samples=2, **FAST)
    hi = res.intervals[0].hi
    assert hi.size < 1.0  # h = 1: the object may not reach the palm …
    assert_allclose(hi.size, 1.0, rtol=2e-9)  # … and every smaller one is held: the end is r = h to 1e-9
    assert "reach the palm" in hi.reason
    p_in, l_in = problem_at_size(spec.problem, spec.load, hi.size * (1 - 1e-8), height="fixed")
    assert _reference_holds_somewhere(p_in, l_in, spec.optimize_squeeze_max, _windows(hi.angle_deg))
    with pytest.raises(ModelError):
        problem_at_size(spec.problem, spec.load, 1.0, height="fixed")


def test_fixed_height_scaled_load_end():
    spec = _spec()
    how = dict(height="fixed", scale_load=True)
    res = fit_sizes(spec.problem, spec.load, squeeze_max=spec.optimize_squeeze_max, size_range=(0.85, 0.87),
                    samples=2, **how, **FAST)
    hi = res.intervals[0].hi
    assert hi.size == pytest.approx(0.858692414, rel=1e-8)
    _check_end(spec.problem, spec.load, hi, spec.optimize_squeeze_max, **how)
    assert {"friction contact 1", "torque joint 1", "clearance finger 1 palm"} <= set(hi.binding)


def test_invariant_under_scaling_the_whole_hand(thesis_scaled):
    """Lengths × k: the sizes × k (the normalised model has no length scale of its own)."""
    spec, res = thesis_scaled
    k = 2.5
    p = spec.problem
    h = p.hand
    big = GraspProblem(p.radius * k, p.friction, p.crush, p.torque,
                       Hand(h.palm_width * k, h.object_height * k, (k, k), (k, k)))
    res_k = fit_sizes(big, spec.load, squeeze_max=spec.optimize_squeeze_max, scale_load=True,
                      size_range=(0.98 * k, 1.0 * k), samples=2, **FAST)
    assert res_k.intervals[0].hi.size == pytest.approx(res.intervals[0].hi.size * k, rel=3e-9)
    assert res_k.intervals[0].hi.binding == res.intervals[0].hi.binding


def test_problem_at_size_keeps_gap_or_height_and_scales_the_load():
    spec = _spec()
    p, load = spec.problem, Load(180.0, 1.0, 0.2)
    same, ld = problem_at_size(p, load, p.radius)
    assert same == p and ld == load
    gap, ld_gap = problem_at_size(p, load, 0.8)
    assert gap.radius == 0.8 and gap.hand.object_height == pytest.approx(1.3)  # h − r = 0.5 kept
    assert ld_gap.force == 1.0 and ld_gap.moment == pytest.approx(0.2 * 0.5 / 0.8)  # M kept, M* = M/(r F_nom)
    fixed, _ = problem_at_size(p, load, 0.8, height="fixed")
    assert fixed.hand.object_height == 1.0
    _, ld_s = problem_at_size(p, load, 1.0, scale_load=True)  # k = 2: F ∝ k², M ∝ k³, M* ∝ k²
    assert ld_s.force == pytest.approx(4.0) and ld_s.moment == pytest.approx(0.8)
    with pytest.raises(ModelError, match="height must be one of gap, fixed"):
        problem_at_size(p, load, 0.8, height="tall")


def test_ellipse_scale_end_flips():
    """An ellipse grows by a common scale of its semi-axes; checked with squeeze_range (closed form) and evaluate."""
    spec = _spec("configs/ellipse.toml")
    res = fit_sizes(spec.problem, spec.load, squeeze_max=spec.optimize_squeeze_max, scale_load=True,
                    size_range=(1.9, 2.1), samples=2, **FAST)
    assert res.kind == "scale" and res.configured == 1.0
    hi = res.intervals[0].hi
    assert hi.size == pytest.approx(2.003846979, rel=1e-8)
    assert hi.reason.startswith("too large: too heavy for joints 1, 2, 4, 5")
    theta = _windows(hi.angle_deg)

    def somewhere(k):
        p, ld = problem_at_size(spec.problem, spec.load, k, scale_load=True)
        lo, up = grasp2f.squeeze_range(p, theta, ld.angle_deg, ld.force, ld.moment,
                                       squeeze_max=spec.optimize_squeeze_max)
        ok = np.nonzero(~np.isnan(lo))[0]
        if not len(ok):
            return False
        j = ok[0]
        return bool(grasp2f.evaluate(p, theta[j], 0.5 * (lo[j] + up[j]), ld.angle_deg, ld.force, ld.moment).holds)

    assert somewhere(hi.size * (1 - 1e-8)) and not somewhere(hi.size * (1 + 1e-8))
    ax, ay = spec.problem.semi_axes
    p_end, _ = problem_at_size(spec.problem, spec.load, hi.size, scale_load=True)
    assert p_end.semi_axes == pytest.approx((ax * hi.size, ay * hi.size))


def test_bad_arguments_name_the_argument():
    spec = _spec()
    for kw, match in ((dict(samples=1), "samples"), (dict(size_range=(2.0, 1.0)), "lo < hi"),
                      (dict(rtol=0.5), "rtol"), (dict(height="x"), "height"), (dict(index="nope"), "index")):
        with pytest.raises(ModelError, match=match):
            fit_sizes(spec.problem, spec.load, squeeze_max=5.0, **kw)


# --- the command ---------------------------------------------------------------------------------------------

runner = CliRunner()


def test_cli_json(thesis_scaled):
    args = ["fit", THESIS, "--scale-load", "--sizes", "0.98:1", "--samples", "2"]
    r = runner.invoke(app, [*args, "--json"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.fit/1" and doc["size"] == "radius" and doc["scale_load"] is True
    (lo, hi), = doc["sizes"]
    assert lo is None and hi == pytest.approx(thesis_scaled[1].intervals[0].hi.size, rel=2e-9)
    end = doc["intervals"][0]["hi"]
    assert end["reason"].startswith("too large:") and "torque joint 1" in end["binding"]
    assert doc["best"]["index"] == "disturbance_radius" and len(doc["best"]["grasps"]) == 3
    assert all(0.98 <= g["size"] <= hi for g in doc["best"]["grasps"])


def test_tables_and_csv(thesis_scaled):
    from grasp2f.cli.fit_cmd import fit_doc, fit_tables
    from grasp2f.cli.tables import Table, text_rows

    spec, res = thesis_scaled
    doc = fit_doc(spec, res)
    items = fit_tables(spec, res)
    t = next(i for i in items if isinstance(i, Table) and i.id == "fit")
    text = " ".join(" ".join(r) for r in text_rows(t))
    assert "too heavy for joints 1, 2, 4, 5" in text and "0.990403" in text
    for row in t.rows:  # every number's path is its place in the document
        for cell in row.cells:
            for n in cell.nums:
                a, k, j = n.path.split("/")
                assert doc[a][int(k)][int(j)] == n.value
    c = runner.invoke(app, ["fit", THESIS, "--sizes", "0.4:0.6", "--samples", "2", "--csv"])
    assert c.exit_code == 0, c.stderr
    assert c.stdout.splitlines()[0].startswith("config,table")
    assert any(",fit-best," in ln for ln in c.stdout.splitlines())


@pytest.mark.parametrize("args, message", [
    (["--height", "tall"], "error: --height: must be one of gap, fixed (got 'tall')"),
    (["--sizes", "2:1"], "error: --sizes: LO must not exceed HI (got LO 2, HI 1)"),
    (["--sizes", "0:1"], "error: --sizes: expected LO:HI with 0 < LO < HI, finite (got '0:1')"),
    (["--sizes", "a:1"], "error: --sizes: LO 'a' is not a number"),
    (["--samples", "1"], "--samples"),
    (["--plot", "/tmp/x.gif"], "error: --plot: /tmp/x.gif: the suffix must be .png, .svg or .pdf"),
])
def test_cli_bad_input(args, message):
    r = runner.invoke(app, ["fit", THESIS, *args])
    assert r.exit_code == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr and not r.stdout


def test_cli_si_config_reports_metres_and_newtons():
    r = runner.invoke(app, ["fit", "configs/can_si.toml", "--sizes", "0.03:0.04", "--samples", "2", "--json"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["units"] == "si" and doc["squeeze_max_N"] == pytest.approx(12.0)
    assert doc["sizes"] == [[None, None]]  # the can holds over the whole (small) range scanned
    assert math.isclose(doc["configured"], 0.033)


def test_replace_keeps_other_fields():
    """problem_at_size leaves the limits and the hand's other fields alone."""
    spec = _spec("configs/ellipse_tips_si.toml")
    p, _ = problem_at_size(spec.problem, spec.load, 1.1)
    assert p.friction == spec.problem.friction and p.torque == spec.problem.torque
    assert replace(p.hand, object_height=spec.problem.hand.object_height) == spec.problem.hand


def test_deciding_clear_sizes_on_the_grid_changes_no_answer():
    spec = grasp2f.load_config(THESIS)
    kw = dict(squeeze_max=5.0, scale_load=True, size_range=(0.2, 3.0), samples=10, best_sizes=0)
    quick = grasp2f.fit_sizes(spec.problem, spec.load, **kw)
    full = grasp2f.fit_sizes(spec.problem, spec.load, decided_margin=math.inf, **kw)
    assert quick.as_lists() == full.as_lists()
    for a, b in zip(quick.intervals, full.intervals):
        assert (a.lo.reason, a.hi.reason, a.hi.binding) == (b.lo.reason, b.hi.reason, b.hi.binding)
    assert quick.evaluations <= full.evaluations
