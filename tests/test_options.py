"""Options mean one thing everywhere (issue 24 §3): one name per quantity, SI options in SI, the old
spellings still working with a note on stderr."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
SI = str(ROOT / "configs" / "can_si.toml")
KNUCKLES_IN = str(ROOT / "configs" / "whalen1988-knuckles-in.toml")
runner = CliRunner()
F_NOM = 0.5 * 9.80665


def run(*args: str):
    return runner.invoke(app, list(args))


def test_withstand_takes_load_angle_and_alpha_is_the_old_spelling():
    new = run("withstand", CFG, "--load-angle", "170:190", "--json")
    old = run("withstand", CFG, "--alpha", "170:190", "--json")
    assert new.exit_code == old.exit_code == 0 and json.loads(new.stdout) == json.loads(old.stdout)
    assert new.stderr == "" and old.stderr == "note: --alpha is deprecated: use --load-angle\n"
    both = run("withstand", CFG, "--alpha", "170:190", "--load-angle", "170:190")
    assert both.exit_code == 2 and both.stderr.startswith("error: --load-angle and --alpha: give one of them")


def test_withstand_takes_a_value_where_other_commands_do():
    one = json.loads(run("withstand", CFG, "--load-angle", "170", "--moment", "0.1", "--json").stdout)
    assert one["box"]["alpha_deg"] == [170, 170] and one["box"]["moment"] == [0.1, 0.1]
    ev = json.loads(run("evaluate", CFG, "--load-angle", "170", "--moment", "0.1", "--json").stdout)
    assert one["holds"] == ev["holds"]


def test_force_is_in_newtons_in_si_configs_everywhere():
    ws = json.loads(run("withstand", SI, "--force", "0:8", "--json").stdout)
    assert ws["box"]["force_N"] == [0, 8] and ws["box"]["force"][1] == pytest.approx(8 / F_NOM)
    ev = json.loads(run("evaluate", SI, "--force", "8", "--json").stdout)
    assert ev["load"]["force_N"] == pytest.approx(8) and ev["load"]["force"] == pytest.approx(8 / F_NOM)
    norm = json.loads(run("evaluate", CFG, "--force", "2", "--json").stdout)
    assert norm["load"]["force"] == 2


def test_force_ratio_is_the_old_spelling_of_a_ratio():
    r = run("evaluate", SI, "--force-ratio", "2", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["load"]["force"] == 2
    assert r.stderr == "note: --force-ratio is deprecated: use --force (F*; N in SI configs)\n"
    assert "--force-ratio" not in run("evaluate", "--help").stdout
    both = run("evaluate", SI, "--force", "1", "--force-ratio", "2")
    assert both.exit_code == 2 and both.stderr.startswith("error: --force and --force-ratio: give one of them")


@pytest.mark.parametrize("cmd", ["tolerance", "evaluate", "envelope", "withstand", "motion", "require", "report"])
def test_every_squeeze_option_has_the_short_s(cmd):
    assert "-s" in run(cmd, "--help").stdout.replace("--squeeze-max", "")
    if cmd in ("tolerance", "evaluate"):
        a = json.loads(run(cmd, CFG, "-s", "0.8", "--json").stdout)
        b = json.loads(run(cmd, CFG, "--squeeze", "0.8", "--json").stdout)
        assert a == b and a["grasp"]["squeeze"] == 0.8


def test_evaluate_check_exits_3_when_the_grasp_fails():
    r = run("evaluate", KNUCKLES_IN, "--check")
    assert r.exit_code == 3 and "FAILS" in r.stdout
    assert run("evaluate", KNUCKLES_IN).exit_code == 0
    assert run("evaluate", CFG, "--check").exit_code == 0


def test_json_shape_one_document_per_config_and_jsonl_independent_of_count():
    one = json.loads(run("evaluate", CFG, "--json").stdout)
    two = json.loads(run("evaluate", CFG, SI, "--json").stdout)
    assert isinstance(one, dict) and isinstance(two, list) and two[0] == one
    lines = run("evaluate", CFG, "--jsonl").stdout.splitlines()
    assert [json.loads(x) for x in lines] == [one]
