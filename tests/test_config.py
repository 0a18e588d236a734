"""Config validation, error messages, units."""

from __future__ import annotations

import io
import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from grasp2f import ConfigError, feasible_angles, load_config, load_tolerance
from grasp2f.config import config_json_schema, si_example, thesis_example

ROOT = Path(__file__).resolve().parents[1]


def _problems(doc):
    with pytest.raises(ConfigError) as exc:
        load_config(doc)
    return {p.field: p.message for p in exc.value.problems}


def test_shipped_config_is_the_thesis_example():
    spec = load_config(ROOT / "configs" / "whalen1988.toml")
    assert spec == load_config(thesis_example()).__class__(**{**load_config(thesis_example()).__dict__,
                                                             "source": str(ROOT / "configs" / "whalen1988.toml")})


@pytest.mark.parametrize("path, value, field, needle", [
    (("limits", "friction"), -0.5, "limits.friction", "≥ 0 (got -0.5)"),
    (("object", "radius"), 0, "object.radius", "must be > 0 (got 0)"),
    (("object", "radius"), math.nan, "object.radius", "finite"),
    (("object", "radius"), math.inf, "object.radius", "finite"),
    (("object", "radius"), "1", "object.radius", "must be a number (got '1')"),
    (("object", "radius"), True, "object.radius", "must be a number (got true)"),
    (("grasp", "angle_deg"), 180.0, "grasp.angle_deg", "in [1e-09, 180 − 1e-09] degrees"),
    (("grasp", "angle_deg"), 0.0, "grasp.angle_deg", "the model is singular at 0° and 180° (got 0.0)"),
    (("grasp", "squeeze"), -1.0, "grasp.squeeze", "≥ 0"),
    (("limits", "crush"), [1.0], "limits.crush", "list of 2"),
    (("limits", "torque"), [1.0, 2.0], "limits.torque", "list of 4"),
    (("limits", "torque"), 0.0, "limits.torque", "> 0"),
    (("hand", "knuckles"), "sideways", "hand.knuckles", "'out' or 'in'"),
    (("hand", "finger1"), 1.0, "hand.finger1", "list of 2"),
    (("feasible", "squeeze"), [], "feasible.squeeze", "1 to 1000"),
    (("feasible", "squeeze"), [1.0] * 1001, "feasible.squeeze", "1 to 1000"),
    (("units", "system"), "imperial", "units.system", "'normalized' or 'si'"),
], ids=lambda v: str(v)[:20])
def test_bad_values_name_field_and_value(path, value, field, needle):
    doc = thesis_example()
    doc[path[0]][path[1]] = value
    probs = _problems(doc)
    assert field in probs and needle in probs[field], probs


def test_unknown_keys_are_errors_with_suggestions():
    doc = thesis_example()
    doc["object"]["radus"] = 1.0
    doc["limit"] = {}
    probs = _problems(doc)
    assert "did you mean 'radius'" in probs["object.radus"]
    assert "did you mean 'limits'" in probs["limit"]


def test_all_problems_at_once():
    doc = thesis_example()
    doc["object"]["radius"] = -1
    doc["limits"]["friction"] = -1
    doc["grasp"]["angle_deg"] = 400
    assert {"object.radius", "limits.friction", "grasp.angle_deg"} <= set(_problems(doc))


def test_cross_field_rules():
    doc = thesis_example()
    del doc["hand"]
    assert "needs a [hand]" in _problems(doc)["limits.torque"]
    doc = thesis_example()
    doc["units"]["system"] = "si"
    assert "required" in _problems(doc)["load.force"]
    doc["load"]["force"] = 1.0
    doc["load"]["mass"] = 1.0
    assert "not both" in _problems(doc)["load.mass"]
    doc = thesis_example()
    doc["load"]["force"] = 3.0
    assert "si" in _problems(doc)["load.force"]


def test_load_angle_is_normalised():
    doc = thesis_example()
    doc["load"]["angle_deg"] = -90.0
    assert load_config(doc).load.angle_deg == 270.0


def _si_twin(k=0.1, F=20.0, m_star=0.3):
    """The thesis example scaled by k in length and F newtons of nominal load."""
    doc = thesis_example()
    doc["units"] = {"system": "si"}
    doc["object"]["radius"] = 0.5 * k
    doc["hand"].update(palm_width=k, object_height=k, finger1=[k, k], finger2=[k, k])
    doc["limits"].update(crush=1.5 * F, torque=1.0 * k * F)
    doc["load"].update(force=F, moment=m_star * 0.5 * k * F)
    doc["grasp"]["squeeze"] = 1.0 * F
    doc["feasible"]["squeeze"] = [0.0, 1.0 * F, 5.0 * F]
    return doc


def test_si_config_equals_its_normalised_twin():
    norm = thesis_example()
    norm["load"]["moment"] = 0.3
    a, b = load_config(norm), load_config(_si_twin())
    assert_allclose(b.feasible_squeezes, a.feasible_squeezes, rtol=1e-14)
    assert_allclose(b.problem.crush + b.problem.torque, a.problem.crush + a.problem.torque, rtol=1e-14)
    for lam_a, lam_b in zip(a.feasible_squeezes, b.feasible_squeezes):
        ra, rb = feasible_angles(a.problem, lam_a, a.load), feasible_angles(b.problem, lam_b, b.load)
        assert_allclose(ra.feasible.ends(), rb.feasible.ends(), atol=1e-9)
    ta = load_tolerance(a.problem, 135.0, a.grasp_squeeze, a.load)
    tb = load_tolerance(b.problem, 135.0, b.grasp_squeeze, b.load)
    for var in ("alpha", "force", "moment"):
        assert_allclose(getattr(ta, var).band.ends(), getattr(tb, var).band.ends(), rtol=1e-12)
    assert b.moment_Nm(1.0) == pytest.approx(0.05 * 20.0)
    assert b.torque_Nm(1.0) == pytest.approx(0.1 * 20.0)


def test_mass_and_gravity():
    doc = _si_twin()
    del doc["load"]["force"]
    doc["load"]["mass"] = 2.0
    assert load_config(doc).force_scale == pytest.approx(2.0 * 9.80665)
    doc["load"]["gravity"] = 1.62
    assert load_config(doc).force_scale == pytest.approx(2.0 * 1.62)


def test_examples_validate():
    assert load_config(si_example()).is_si
    assert not load_config(thesis_example()).is_si


@pytest.mark.parametrize("content, needle", [
    (b"", "empty file"), (b"   \n", "empty file"), (b"[object\nradius = 1", "invalid TOML"),
    (b"\xff\xfe[object]", "not UTF-8"), (b"radius = 1\nradius = 2", "invalid TOML"),
])
def test_unreadable_files(tmp_path, content, needle):
    f = tmp_path / "c.toml"
    f.write_bytes(content)
    with pytest.raises(ConfigError) as exc:
        load_config(f)
    assert needle in exc.value.lines()[0] and str(f) in exc.value.lines()[0]


def test_invalid_toml_reports_line_and_column(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("[object]\nradius = = 1\n")
    with pytest.raises(ConfigError) as exc:
        load_config(f)
    assert "line 2" in exc.value.lines()[0] and "column" in exc.value.lines()[0]


def test_missing_and_directory(tmp_path):
    for path, needle in ((tmp_path / "nope.toml", "no such file"), (tmp_path, "directory")):
        with pytest.raises(ConfigError) as exc:
            load_config(path)
        assert needle in exc.value.lines()[0]


def test_stdin():
    text = (ROOT / "configs" / "whalen1988.toml").read_bytes()
    spec = load_config("-", stdin=io.BytesIO(text))
    assert spec.source == "<stdin>" and spec.grasp_angle_deg == 135.0


def test_overrides_are_validated():
    with pytest.raises(ConfigError) as exc:
        load_config(thesis_example(), {"grasp": {"angle_deg": 200.0}})
    assert exc.value.problems[0].field == "grasp.angle_deg"
    assert load_config(thesis_example(), {"grasp": {"angle_deg": 120.0}}).grasp_angle_deg == 120.0


def test_json_schema_is_generated_from_the_models():
    schema = config_json_schema()
    assert set(schema["properties"]) == {"units", "object", "hand", "limits", "load", "grasp", "feasible", "optimize"}
    assert schema["additionalProperties"] is False
