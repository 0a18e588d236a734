"""Every plot kind renders a real image whose data are the core's values."""

from __future__ import annotations

import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

from grasp2f import contact_forces, evaluate, friction_angles, load_config, load_tolerance
from grasp2f.cli import app
from grasp2f.model.grasp import load_vector

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
KINDS = ["friction", "normal", "torque", "alpha", "force", "moment", "grasp", "envelope", "quality"]
runner = CliRunner()

plots = pytest.importorskip("grasp2f.cli.plots", reason="the [plot] extra (matplotlib) is part of [test]")


def _png_size(path):
    head = Path(path).read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_renders_png_and_svg(tmp_path, kind):
    png, svg = tmp_path / f"{kind}.png", tmp_path / f"{kind}.svg"
    r = runner.invoke(app, ["plot", CFG, kind, "-o", str(png), "--dpi", "50", "--size", "8,4"])
    assert r.exit_code == 0, r.stderr
    assert _png_size(png) == (400, 200)
    r = runner.invoke(app, ["plot", CFG, kind, "-o", str(svg), "--title", "t"])
    assert r.exit_code == 0 and svg.read_text()[:200].count("<svg") + svg.read_text()[:400].count("<svg") >= 1
    assert not list(tmp_path.glob(".grasp2f-*"))  # no temp file left behind


def test_friction_curves_are_the_core_values():
    spec = load_config(CFG)
    fig = plots.make_figure(spec, "friction", [0.0, 1.0])
    for lam, line in zip([0.0, 1.0], fig.axes[0].lines):
        x, y = line.get_data()
        beta = friction_angles(contact_forces(np.deg2rad(x), load_vector(lam)))
        assert_allclose(y, beta[:, 0], atol=1e-12)
        assert_allclose(y, 90 - x + math.degrees(math.atan2(1, 2 * lam)), atol=1e-9)


def test_torque_and_normal_curves_are_the_core_values():
    spec = load_config(CFG)
    fig = plots.make_figure(spec, "torque", [1.0])
    for j, ax in enumerate(fig.axes[:4]):
        x, y = ax.lines[0].get_data()
        assert_allclose(y, evaluate(spec.problem, x, 1.0).torques[:, j], atol=1e-12, equal_nan=True)
    fig = plots.make_figure(spec, "normal", [1.0])
    x, y = fig.axes[0].lines[0].get_data()
    assert_allclose(y, (2 * np.sin(np.deg2rad(x)) - np.cos(np.deg2rad(x))) / 2, atol=1e-12)


def test_load_plot_band_is_the_tolerance_band():
    spec = load_config(CFG)
    fig = plots.make_figure(spec, "alpha")
    x, y = fig.axes[0].lines[0].get_data()
    assert_allclose(y, evaluate(spec.problem, 135.0, 1.0, x).friction_angles_deg[:, 0], atol=1e-12)
    labels = [t.get_text() for t in fig.axes[0].texts]
    assert any("135.00°" in s and "friction contact 2" in s for s in labels)


def test_envelope_and_quality_data():
    spec = load_config(CFG)
    fig = plots.make_figure(spec, "envelope")
    alphas, fmin, fmax = fig.axes[0]._grasp2f_data
    k = int(np.argmin(np.abs(alphas - 180.0)))
    band = load_tolerance(spec.problem, 135.0, 1.0).force.band.intervals[0]
    assert_allclose([fmin[k], fmax[k]], [band.lo, band.hi], rtol=1e-12)
    assert np.diff(alphas).max() <= 0.25  # a fine step: the polygon's corners drawn where they are
    from grasp2f.quality import disturbance_radius

    fig = plots.make_figure(spec, "quality")
    T, L, R = fig.axes[0]._grasp2f_data
    assert_allclose(R, disturbance_radius(spec.problem, T, L)[0])


def test_missing_matplotlib_is_a_clear_error(tmp_path, monkeypatch):
    import grasp2f

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # as if not installed
    monkeypatch.delitem(sys.modules, "grasp2f.cli.plots")
    monkeypatch.delattr(grasp2f, "plots", raising=False)
    r = runner.invoke(app, ["plot", CFG, "grasp", "-o", str(tmp_path / "g.png")])
    assert r.exit_code == 2 and "pip install 'grasp2f[plot]'" in r.stderr and "Traceback" not in r.stderr


def test_bad_plot_arguments(tmp_path):
    assert runner.invoke(app, ["plot", CFG, "pie", "-o", str(tmp_path / "x.png")]).exit_code == 2
    r = runner.invoke(app, ["plot", CFG, "grasp", "-o", str(tmp_path / "x.gif")])
    assert r.exit_code == 2 and ".png" in r.stderr
    assert runner.invoke(app, ["plot", CFG, "grasp", "-o", str(tmp_path / "x.png"), "--size", "a"]).exit_code == 2


def test_command_path_imports_no_matplotlib_or_scipy():
    code = ("import sys; from grasp2f.cli import app; from typer.testing import CliRunner; "
            f"r = CliRunner().invoke(app, ['feasible', {CFG!r}, '--json']); assert r.exit_code == 0; "
            "bad = [m for m in ('matplotlib', 'scipy') if m in sys.modules]; print(bad); assert not bad")
    subprocess.run([sys.executable, "-c", code], check=True)
