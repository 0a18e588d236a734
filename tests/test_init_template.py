"""`grasp2f init`: every key of the schema in the file, set or as a commented example that validates."""

from __future__ import annotations

import re
import tomllib

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app
from grasp2f.cli.template import EXAMPLES
from grasp2f.config import GraspConfig, parse_config, section_model, si_example, thesis_example
from grasp2f.errors import ConfigError

runner = CliRunner()


def _init(si: bool) -> str:
    r = runner.invoke(app, ["init", "-"] + (["--si"] if si else []))
    assert r.exit_code == 0, r.stderr
    return r.stdout


@pytest.mark.parametrize("si", [False, True], ids=["normalised", "si"])
def test_the_template_is_the_example(si):
    doc = {sec: body for sec, body in tomllib.loads(_init(si)).items() if body}  # [optimize]: examples only
    assert doc == (si_example() if si else thesis_example())


def _sections(text: str) -> dict[str, str]:
    parts = re.split(r"^\[(\w+)\]$", text, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2]))


@pytest.mark.parametrize("si", [False, True], ids=["normalised", "si"])
def test_every_key_of_the_schema_is_in_the_file(si):
    secs = _sections(_init(si))
    missing = []
    for sec in GraspConfig.model_fields:
        for key, field in section_model(sec).model_fields.items():
            si_only = (field.description or "").startswith("si only")
            if si_only and not si:
                continue
            body = secs.get(sec, "")
            if not re.search(rf"^(# )?{key} = ", body, flags=re.M):
                missing.append(f"{sec}.{key}")
            else:  # its description is the comment above it
                assert field.description.split(",")[0][:40] in body.replace("\n#   ", " ")
    assert not missing


CASES = [(si, e) for e in EXAMPLES for si in (False, True) if si or not e.si_only]


def test_si_only_keys_are_left_out_of_the_normalised_template_because_they_do_not_validate_there():
    text = _init(False)
    for e in (e for e in EXAMPLES if e.si_only):
        for key in e.values:
            assert not re.search(rf"^(# )?{key} = ", _sections(text).get(e.section, ""), flags=re.M), key
            doc = thesis_example()
            doc.setdefault(e.section, {})[key] = e.values[key][1]
            with pytest.raises(ConfigError):
                parse_config(doc, "<normalised>")


@pytest.mark.parametrize("si, example", CASES, ids=[f"{'si' if si else 'normalised'}-{'+'.join(e.values)}"
                                                    for si, e in CASES])
def test_each_commented_example_validates_when_switched_on(si, example):
    text = _init(si)
    secs = _sections(text)
    body = secs[example.section]
    for key in example.replaces:
        body = re.sub(rf"^{key} = .*$", "", body, flags=re.M)
    for key in example.values:
        body, n = re.subn(rf"^# ({key} = [^#\n]*?)(   # .*)?$", r"\1", body, flags=re.M)
        assert n == 1, key
    secs[example.section] = body
    doc = tomllib.loads("".join(f"[{s}]{b}" for s, b in secs.items()))
    for key, (norm, si_value) in example.values.items():
        assert doc[example.section][key] == (si_value if si else norm)
    parse_config(doc, "<switched on>")


def test_init_file_checks(tmp_path):
    path = tmp_path / "g.toml"
    r = runner.invoke(app, ["init", str(path), "--si"])
    assert r.exit_code == 0 and path.exists()
    r = runner.invoke(app, ["check", str(path)])
    assert r.exit_code == 0, r.stderr
