"""The config's schema is the pydantic models (issue 21 §5): the docs, the examples and ``check``'s output follow them.

Every key of the models is in the key table of docs/config.md, with its default and its choices, and the table
has no other key; every shipped config and example validates and its resolved form (``normalized_dict``, what
``grasp2f check`` prints) is a config that resolves to the same problem.  And the rules declared on the types
are worded as the messages promise: the field, the item, the value, what is allowed.
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from typing import get_args, get_origin

import pytest
from pydantic import BaseModel

from grasp2f import ConfigError, load_config
from grasp2f.config import GraspConfig, config_json_schema, si_example, thesis_example
from grasp2f.names import OPTIMIZE_INDICES

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "configs").glob("*.toml"))


def _model_keys() -> dict[str, object]:
    """Every key of the config, dotted (``hand.finger1``), with its pydantic FieldInfo."""
    out = {}
    for section, info in GraspConfig.model_fields.items():
        model = next(t for t in (info.annotation, *get_args(info.annotation))
                     if isinstance(t, type) and issubclass(t, BaseModel))
        out.update({f"{section}.{key}": field for key, field in model.model_fields.items()})
    return out


def _doc_rows() -> dict[str, tuple[str, str]]:
    """The key table of docs/config.md: dotted key → (required column, allowed column)."""
    text = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    table = text.split("\n## Keys\n", 1)[1].strip().split("\n\n", 1)[0]
    rows = {}
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        for key in re.findall(r"`([a-z_]+\.[a-z_0-9]+)`", cells[0]):
            rows[key] = (cells[1], cells[2])
    return rows


def test_the_docs_list_every_key_of_the_models_and_no_other():
    assert set(_doc_rows()) == set(_model_keys())


@pytest.mark.parametrize("key", sorted(_model_keys()))
def test_the_docs_give_each_key_its_default_and_its_choices(key):
    info = _model_keys()[key]
    required, allowed = _doc_rows()[key]
    default = re.fullmatch(r"no \((.*)\)", required)
    if info.is_required():
        assert not required.startswith("no"), (key, required)
    elif default is not None:
        try:
            documented = tomllib.loads(f"v = {default.group(1)}")["v"]
        except tomllib.TOMLDecodeError:  # a default in words ("largest `feasible.squeeze`", "½ m r²")
            assert info.default is None, (key, required)
        else:
            assert documented == info.default, (key, required)
    choices = [x for t in (info.annotation, *get_args(info.annotation)) if get_origin(t) is not None
               and str(get_origin(t)).endswith("Literal") for x in get_args(t)]
    assert all(f'"{c}"' in allowed for c in choices), (key, allowed, choices)


@pytest.mark.parametrize("doc", [*CONFIGS, "thesis", "si"], ids=lambda d: getattr(d, "name", d))
def test_the_resolved_config_is_a_config_that_resolves_to_the_same_problem(doc):
    source = {"thesis": thesis_example, "si": si_example}[doc]() if isinstance(doc, str) else doc
    spec = load_config(source)
    again = load_config(spec.normalized_dict())
    assert again.normalized_dict() == spec.normalized_dict()
    assert (again.problem, again.load, again.feasible_squeezes) == (spec.problem, spec.load, spec.feasible_squeezes)
    assert (again.grasp_angle_deg, again.grasp_squeeze) == (spec.grasp_angle_deg, spec.grasp_squeeze)
    assert (again.optimize_squeeze_max, again.optimize_index) == (spec.optimize_squeeze_max, spec.optimize_index)
    keys = {f"{s}.{k}" for s, sec in spec.normalized_dict().items() for k in sec}
    assert keys <= set(_model_keys())


def test_the_shipped_si_configs_use_only_model_keys_and_the_examples_cover_every_section():
    for path in CONFIGS:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
        assert {f"{s}.{k}" for s, sec in doc.items() for k in sec} <= set(_model_keys()), path
    assert set(thesis_example()) | {"optimize"} == set(GraspConfig.model_fields)


# ------------------------------------------------------------------ messages of the declared rules
def _lines(**changes) -> list[str]:
    doc = thesis_example()
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        doc.setdefault(section, {})[key] = value
    with pytest.raises(ConfigError) as exc:
        load_config(doc)
    return exc.value.lines()


@pytest.mark.parametrize("changes, lines", [
    ({"limits__friction": [1.0, -1.0]}, ["limits.friction[1]: must be ≥ 0 (got -1.0)"]),
    ({"limits__friction": -1}, ["limits.friction: must be ≥ 0 (got -1)"]),
    ({"limits__friction": True}, ["limits.friction: must be a number (got true); allowed: a number or a list of 2 "
                                  "numbers (per contact)"]),
    ({"limits__friction": [True, "x"]}, [
        "limits.friction[0]: must be a number (got true); allowed: a number or a list of 2 numbers (per contact)",
        "limits.friction[1]: must be a number (got 'x'); allowed: a number or a list of 2 numbers (per contact)"]),
    ({"limits__crush": [1.0, math.nan]}, ["limits.crush[1]: must be a finite number (got nan)"]),
    ({"limits__torque": [1.0, -1.0]}, ["limits.torque: must be a number or a list of 4 numbers (per joint 1, 2, 4, "
                                       "5) (got a list of 2 items)"]),
    ({"limits__torque": [1.0] * 5}, ["limits.torque: must be a number or a list of 4 numbers (per joint 1, 2, 4, 5) "
                                     "(got a list of 5 items)"]),
    ({"hand__finger1": 1.0}, ["hand.finger1: must be a list of 2 or 3 link lengths > 0 (got 1.0)"]),
    ({"hand__finger2": [1.0, 0.0]}, ["hand.finger2[1]: must be > 0 (got 0.0)"]),
    ({"hand__clearance": 1}, ["hand.clearance: must be true or false (got 1)"]),
    ({"feasible__squeeze": [0.0, -1.0]}, ["feasible.squeeze[1]: must be ≥ 0 (got -1.0)"]),
    ({"feasible__squeeze": []}, ["feasible.squeeze: must be a list of 1 to 1000 numbers ≥ 0 (got a list of 0 items)"]),
    ({"grasp__angle_deg": 200}, ["grasp.angle_deg: must be a grasp angle θ in [1e-09, 180 − 1e-09] degrees: the model "
                                 "is singular at 0° and 180° (got 200)"]),
    ({"hand__knuckles": "ot"}, ["hand.knuckles: must be one of 'out' or 'in' (got 'ot') (did you mean 'out'?)"]),
    ({"optimize__index": "alpha_bands"}, ["optimize.index: must be one of "
                                          + ", ".join(f"'{i}'" for i in OPTIMIZE_INDICES[:-1])
                                          + f" or '{OPTIMIZE_INDICES[-1]}' (got 'alpha_bands') "
                                          "(did you mean 'alpha_band'?)"]),
], ids=lambda v: str(v)[:40])
def test_each_rule_is_worded_with_field_item_value_and_what_is_allowed(changes, lines):
    assert _lines(**changes) == [f"error: <dict>: {line}" for line in lines]


def test_a_number_stands_for_every_item():
    spec = load_config(thesis_example())
    assert spec.problem.friction == (1.0, 1.0) and spec.problem.torque == (1.0,) * 4
    assert spec.feasible_squeezes == (0.0, 1.0, 5.0)
    doc = thesis_example()
    doc["feasible"]["squeeze"] = 2
    assert load_config(doc).feasible_squeezes == (2.0,)


@pytest.mark.parametrize("load", [{"mass": 5e-324}, {"mass": 0.5, "gravity": 5e-324}, {"force": 1e-10}])
def test_a_nominal_load_out_of_range_is_named_before_anything_is_divided_by_it(load):
    doc = si_example()
    doc["load"] = load
    with pytest.raises(ConfigError) as exc:
        load_config(doc)
    (line,) = exc.value.lines()
    assert "gives F_nom = " in line and "allowed: 1e-09 N to 1e+09 N" in line


def test_the_json_schema_says_a_number_or_a_list():
    limits = config_json_schema()["$defs"]["LimitsSection"]["properties"]
    assert [b["type"] for b in limits["friction"]["oneOf"]] == ["number", "array"]
    assert limits["friction"]["oneOf"][1]["minItems"] == limits["friction"]["oneOf"][1]["maxItems"] == 2
    grasp = config_json_schema()["$defs"]["GraspSection"]["properties"]["angle_deg"]
    assert grasp["anyOf"][0]["minimum"] == 1e-9 and grasp["anyOf"][0]["maximum"] == 180 - 1e-9


def test_a_path_must_be_a_path():
    with pytest.raises(TypeError):
        load_config(1)  # type: ignore[arg-type]  # not a file descriptor to read and close
