"""The command line as a user and a pipeline use it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

from grasp2f.cli import ExitCode, app

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
runner = CliRunner()
COMMANDS = ["feasible", "tolerance", "evaluate", "squeeze", "envelope", "withstand", "optimize", "check", "init",
            "schema"]


def run(*args, input=None, env=None):
    return runner.invoke(app, list(args), input=input, env=env)


def test_exit_codes_are_an_intenum():
    assert (ExitCode.OK, ExitCode.INTERNAL, ExitCode.BAD_INPUT) == (0, 1, 2)


@pytest.mark.parametrize("cmd", COMMANDS)
def test_every_command_has_help(cmd):
    r = run(cmd, "--help")
    assert r.exit_code == 0 and "Usage" in r.stdout and len(r.stdout) > 200


def test_top_level_help_lists_commands():
    r = run("--help")
    assert r.exit_code == 0 and all(c in r.stdout for c in COMMANDS)


def test_feasible_json_contract():
    r = run("feasible", CFG, "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.feasible/1"
    by = {res["squeeze"]: res for res in doc["results"]}
    assert set(by) == {0.0, 1.0, 5.0}
    one = by[1.0]
    assert_allclose(one["feasible_deg"], [[90.0, 135 + math.degrees(math.atan(0.5))]], atol=1e-9)
    assert set(one["constraints"]) == {"unisense", "friction", "crush", "torque", "reach", "clearance"}
    assert one["feasible"][0]["lo_binding"] == ["torque joint 1", "torque joint 4"]
    assert by[5.0]["feasible_deg"] == []
    for res in doc["results"]:
        for lst in [res["feasible_deg"], *res["constraints"].values()]:
            flat = [v for pair in lst for v in pair]
            assert flat == sorted(flat) and all(0.0 <= v <= 180.0 for v in flat)


def test_feasible_squeeze_option_and_no_crush_key(tmp_path):
    text = Path(CFG).read_text().replace("crush = 1.5", "")
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    r = run("feasible", str(cfg), "--json", "-s", "0.5", "--squeeze", "2")
    doc = json.loads(r.stdout)
    assert [x["squeeze"] for x in doc["results"]] == [0.5, 2.0]
    assert "crush" not in doc["results"][0]["constraints"]


def test_tolerance_json_contract():
    r = run("tolerance", CFG, "--json")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.tolerance/1"
    assert doc["grasp"] == {"angle_deg": 135.0, "squeeze": 1.0}
    assert_allclose(doc["alpha"]["band_deg"], [[135.0, 225.0]], atol=1e-9)
    assert doc["alpha"]["deviation_deg"] == pytest.approx([-45.0, 45.0])
    assert_allclose(doc["force"]["band"], [[0.0, 3 * math.sqrt(2) - 2]], rtol=1e-12)
    assert doc["force"]["constraints"]["friction"] == [[0.0, None]]  # unbounded → null
    assert doc["moment"]["constraints"]["reach"] == [[None, None]]
    assert set(doc["alpha"]["constraints"]) == {"unisense", "friction", "crush", "torque", "reach", "clearance"}


def test_tolerance_vary_alpha_only_and_overrides():
    r = run("tolerance", CFG, "--vary", "alpha", "--json", "--angle", "120", "--squeeze", "0.8")
    doc = json.loads(r.stdout)
    assert "alpha" in doc and "force" not in doc and "moment" not in doc
    assert doc["grasp"] == {"angle_deg": 120.0, "squeeze": 0.8}


def test_evaluate_json():
    r = run("evaluate", CFG, "--json")
    doc = json.loads(r.stdout)
    assert doc["schema"] == "grasp2f.evaluate/1" and doc["holds"] is True
    assert doc["zeta_deg"]["zeta1"] == pytest.approx(147.881, abs=1e-3)
    assert len(doc["constraints"]) == 19 and all(c["holds"] for c in doc["constraints"])
    r = run("evaluate", CFG, "--json", "--angle", "60")
    assert json.loads(r.stdout)["holds"] is False and r.exit_code == 0


@pytest.mark.parametrize("cmd", ["feasible", "tolerance", "evaluate"])
def test_tables_by_default(cmd):
    r = run(cmd, CFG, env={"NO_COLOR": "1"})
    assert r.exit_code == 0 and "\x1b[" not in r.stdout and "constraint" in r.stdout


def test_bad_value_message_and_exit_code(tmp_path):
    cfg = tmp_path / "g.toml"
    cfg.write_text(Path(CFG).read_text().replace("friction = 1.0", "friction = -0.5"))
    for extra in ([], ["--json"]):
        r = run("feasible", str(cfg), *extra)
        assert r.exit_code == 2 and r.stdout == ""
        assert r.stderr.strip() == f"error: {cfg}: limits.friction: must be ≥ 0 (got -0.5)"


def test_bad_option_names_the_option():
    r = run("tolerance", CFG, "--angle", "200", "--json")
    assert r.exit_code == 2 and r.stdout == ""
    assert "--angle (grasp.angle_deg): must be a grasp angle θ in [1e-09, 180 − 1e-09] degrees" in r.stderr
    assert "(got 200.0)" in r.stderr


def test_missing_grasp_section(tmp_path):
    text = Path(CFG).read_text()
    text = text[: text.index("[grasp]")] + text[text.index("[feasible]"):]
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    r = run("tolerance", str(cfg))
    assert r.exit_code == 2 and "grasp" in r.stderr and "--angle" in r.stderr
    assert run("tolerance", str(cfg), "--angle", "135", "--squeeze", "1", "--json").exit_code == 0


def test_stdin_config():
    r = run("feasible", "-", "--json", input=Path(CFG).read_text())
    assert r.exit_code == 0 and json.loads(r.stdout)["source"] == "<stdin>"


def test_check_prints_normalised_toml_and_json():
    import tomllib

    r = run("check", CFG)
    assert r.exit_code == 0 and "valid" in r.stderr
    doc = tomllib.loads(r.stdout)
    assert doc["limits"]["friction"] == [1.0, 1.0] and doc["units"]["system"] == "normalized"
    r = run("check", CFG, "--json")
    assert json.loads(r.stdout)["valid"] is True


def test_init_writes_valid_configs_and_refuses_to_overwrite(tmp_path):
    target = tmp_path / "g.toml"
    assert run("init", str(target)).exit_code == 0
    assert run("check", str(target)).exit_code == 0
    r = run("init", str(target))
    assert r.exit_code == 2 and "exists" in r.stderr
    assert run("init", str(target), "--si", "--force").exit_code == 0
    r = run("check", str(target), "--json")
    assert json.loads(r.stdout)["units"] == "si"


def test_schema_is_json():
    doc = json.loads(run("schema").stdout)
    assert doc["title"] == "grasp2f configuration"


def test_internal_errors_exit_1(monkeypatch):
    import grasp2f.feasible

    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(grasp2f.feasible, "feasible_angles_many", boom)
    r = run("feasible", CFG)
    assert r.exit_code == 1 and "internal error: RuntimeError: kaboom" in r.stderr and "Traceback" not in r.stderr
    r = run("--traceback", "feasible", CFG)
    assert r.exit_code == 1 and "Traceback" in r.stderr


def test_unknown_option_is_bad_input():
    assert run("feasible", CFG, "--nope").exit_code == 2


def test_version():
    r = run("--version")
    assert r.exit_code == 0 and r.stdout.startswith("grasp2f ")


def test_squeeze_json():
    doc = json.loads(run("squeeze", CFG, "--angle", "90", "--json").stdout)
    assert doc["schema"] == "grasp2f.squeeze/1" and doc["angle_deg"] == 90.0
    assert_allclose(doc["interval"], [0.5, 1.0], atol=1e-12)
    assert doc["hi_binding"] == ["torque joint 1", "torque joint 4"]
    doc = json.loads(run("squeeze", CFG, "--angle", "60", "--json").stdout)
    assert doc["interval"] is None and doc["conflict"]
    doc = json.loads(run("squeeze", CFG, "--angles", "60:170:10", "--json").stdout)
    assert [x["angle_deg"] for x in doc["sweep"]] == pytest.approx(list(range(60, 171, 10)))
    r = run("squeeze", CFG, "--angles", "10:5:1")
    assert r.exit_code == 2 and "--angles" in r.stderr


def test_envelope_json():
    doc = json.loads(run("envelope", CFG, "--json").stdout)
    assert doc["schema"] == "grasp2f.envelope/1"
    assert [d["angle_deg"] for d in doc["directions"]] == pytest.approx([15.0 * k for k in range(24)])
    by = {d["angle_deg"]: d for d in doc["directions"]}
    assert_allclose(by[180.0]["force_band"], [[0.0, 3 * math.sqrt(2) - 2]], rtol=1e-12)


def test_withstand_json_and_check_exit():
    args = ["withstand", CFG, "--load-angle", "170:190", "--force", "0:1.5", "--moment", "0", "--json"]
    r = run(*args)
    doc = json.loads(r.stdout)
    assert r.exit_code == 0 and doc["schema"] == "grasp2f.withstand/1" and doc["holds"] is True
    r = run("withstand", CFG, "--load-angle", "150:210", "--force", "0:2.2", "--json", "--check")
    assert r.exit_code == 3 and json.loads(r.stdout)["holds"] is False
    assert run("withstand", CFG, "--force", "x:2").exit_code == 2


def test_tolerance_adaptive_json():
    doc = json.loads(run("tolerance", CFG, "--adaptive", "--squeeze-max", "2", "--json").stdout)
    ad = doc["adaptive"]
    assert ad["squeeze_max"] == 2.0
    assert ad["force"]["band"][0][1] > doc["force"]["band"][0][1]
    assert ad["force"]["end_squeeze"][0]["squeeze"] is not None


def test_optimize_json():
    doc = json.loads(run("optimize", CFG, "--json", "--squeeze-max", "3").stdout)
    assert doc["schema"] == "grasp2f.optimize/1" and doc["index"] == "disturbance_radius"
    assert set(doc["best"]) >= {"angle_deg", "squeeze", "value", "active"}
    assert 0 < doc["best"]["angle_deg"] < 180 and 0 <= doc["best"]["squeeze"] <= 3
    assert run("optimize", CFG, "--index", "nope").exit_code == 2


def test_evaluate_quality_key():
    q = json.loads(run("evaluate", CFG, "--json", "--angle", "100").stdout)["quality"]
    assert q["force_closure"] is True and q["epsilon_l1"] > 0 and q["disturbance_radius"] > 0


def test_si_config_reports_both_forms(tmp_path):
    target = tmp_path / "si.toml"
    assert run("init", str(target), "--si").exit_code == 0
    doc = json.loads(run("tolerance", str(target), "--json").stdout)
    F = 0.5 * 9.80665
    assert doc["units"] == "si" and doc["grasp"]["squeeze_N"] == pytest.approx(4.9)
    assert doc["grasp"]["squeeze"] == pytest.approx(4.9 / F)
    assert_allclose(doc["force"]["band_N"][0][1], doc["force"]["band"][0][1] * F, rtol=1e-12)
    assert_allclose(doc["moment"]["band_Nm"][0][1], doc["moment"]["band"][0][1] * 0.04 * F, rtol=1e-12)
    r = run("tolerance", str(target))
    assert r.exit_code == 0 and " N)" in r.stdout


# ---------------------------------------------------------------- issue 13: one skeleton, Unix manners
DATA_COMMANDS = ["feasible", "tolerance", "evaluate", "squeeze", "envelope", "withstand", "optimize"]
PY = [__import__("sys").executable, "-m", "grasp2f"]


def test_no_config_reads_grasp2f_toml_in_the_current_folder(tmp_path, monkeypatch):
    """The user's own example: `grasp2f tolerance --vary alpha` in a folder with grasp2f.toml."""
    monkeypatch.chdir(tmp_path)
    assert run("init").exit_code == 0 and (tmp_path / "grasp2f.toml").is_file()
    r = run("tolerance", "--vary", "alpha", "--json")
    assert r.exit_code == 0, r.stderr
    want = json.loads(run("tolerance", CFG, "--vary", "alpha", "--json").stdout)
    got = json.loads(r.stdout)
    assert got["source"] == "grasp2f.toml" and got["alpha"]["band_deg"] == want["alpha"]["band_deg"]
    for cmd in ("check", "schema", "squeeze", "evaluate", "withstand"):
        assert run(cmd).exit_code == 0, cmd


def test_no_config_and_no_file_is_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for cmd in [*DATA_COMMANDS, "check", "report"]:
        r = run(cmd)
        assert r.exit_code == 2 and r.stdout == ""
        assert r.stderr == "error: no CONFIG given and no ./grasp2f.toml here (create one with grasp2f init)\n"


def test_no_config_reads_a_piped_stdin(tmp_path):
    """A pipe on stdin is the config when no CONFIG is given and there is no ./grasp2f.toml (a real process)."""
    import subprocess

    text = Path(CFG).read_bytes()
    p = subprocess.run([*PY, "squeeze", "--json"], input=text, capture_output=True, cwd=tmp_path, timeout=60)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["source"] == "<stdin>"
    assert json.loads(p.stdout)["interval"] == json.loads(run("squeeze", CFG, "--json").stdout)["interval"]


def test_help_shows_bracketed_sections_and_plain_metavars():
    r = run("evaluate", "--help")
    flat = " ".join(r.stdout.split())
    assert "[grasp] angle_deg" in flat and "[load] moment" in flat
    assert "<" not in r.stdout.replace("<stdin>", "") and "{" not in r.stdout
    assert "Usage: grasp2f evaluate [OPTIONS] [CONFIG]..." in r.stdout
    assert "--angle DEG" in r.stdout
    assert "needs the [plot] extra" in " ".join(run("plot", "--help").stdout.split())
    assert "--install-completion" in run("--help").stdout  # shell completion enabled


@pytest.mark.parametrize("words, want", [
    ("grasp2f optimize --index ", ["disturbance_radius", "epsilon_l1", "alpha_band", "force_band", "moment_band",
                                   "epsilon_linf", "gws_volume", "min_singular", "grasp_isotropy"]),
    ("grasp2f optimize --index g", ["gws_volume", "grasp_isotropy"]),
    ("grasp2f optimize --index a", ["alpha_band"]),
    ("grasp2f sweep --command t", ["tolerance"]),
    ("grasp2f plot configs/whalen1988.toml f", ["friction", "force"]),
    ("grasp2f tolerance --vary m", ["moment"]),
])
def test_shell_completion_offers_the_allowed_words(words, want):
    """Tab completion (bash) of the options and arguments with a fixed set of values: only those, as typed."""
    from typer.testing import CliRunner

    from grasp2f.cli import app
    from grasp2f.names import OPTIMIZE_INDICES, PLOT_KINDS, SWEEP_COMMANDS

    env = {"_GRASP2F_COMPLETE": "complete_bash", "COMP_WORDS": words, "COMP_CWORD": str(len(words.split(" ")) - 1)}
    r = CliRunner().invoke(app, [], env=env, prog_name="grasp2f")
    assert r.exit_code == 0 and r.stdout.split() == want
    assert set(want) <= set(OPTIMIZE_INDICES) | set(PLOT_KINDS) | set(SWEEP_COMMANDS) | {"alpha", "force", "moment"}


def test_option_value_errors_name_the_value():
    r = run("feasible", CFG, "-s", "abc")
    assert r.exit_code == 2 and r.stderr == "error: --squeeze: 'abc' is not a number\n"
    r = run("tolerance", CFG, "--vary", "alfa")
    assert r.exit_code == 2 and "'alfa' is not one of alpha, force, moment, all (did you mean 'alpha'?)" in r.stderr


@pytest.mark.parametrize("cmd", DATA_COMMANDS)
def test_every_data_command_takes_json_jsonl_and_csv_but_one_at_a_time(cmd):
    import csv
    import io

    extra = ["--grid-points", "200"] if cmd == "feasible" else []
    doc = json.loads(run(cmd, CFG, "--json", *extra).stdout)
    assert doc["schema"].startswith(f"grasp2f.{cmd}/")
    lines = run(cmd, CFG, CFG, "--jsonl", *extra).stdout.splitlines()
    assert [json.loads(x) for x in lines] == [doc, doc]
    r = run(cmd, CFG, "--csv", *extra)
    assert r.exit_code == 0 and r.stdout.strip()
    rows = list(csv.reader(io.StringIO(r.stdout)))  # one table: a header, rows as wide as the header
    head, body = rows[0], rows[1:]
    assert head[:2] == ["config", "table"] and body and all(len(row) == len(head) for row in body)
    r = run(cmd, CFG, "--json", "--jsonl")
    assert r.exit_code == 2 and r.stdout == "" and r.stderr == "error: --json and --jsonl: give one output format\n"


def test_schema_json_and_init_to_stdout(tmp_path, monkeypatch):
    assert json.loads(run("schema", "--json").stdout) == json.loads(run("schema").stdout)
    monkeypatch.chdir(tmp_path)
    r = run("init", "-", "--si")
    assert r.exit_code == 0 and not (tmp_path / "-").exists()
    assert "grasp2f schema" in r.stdout  # the header points at help that is installed
    r2 = run("check", "-", "--json", input=r.stdout)
    assert r2.exit_code == 0 and json.loads(r2.stdout)["units"] == "si"


def test_withstand_alpha_through_zero_is_an_arc():
    """350:10 is the 20° arc through 0°: the same worst case as the box checked as 350:360 and 0:10 together."""
    whole = json.loads(run("withstand", CFG, "--load-angle", "350:10", "--json").stdout)
    a = json.loads(run("withstand", CFG, "--load-angle", "350:360", "--json").stdout)
    b = json.loads(run("withstand", CFG, "--load-angle", "0:10", "--json").stdout)
    assert whole["holds"] == (a["holds"] and b["holds"])
    assert "α ∈ [350°, 10°] (through 0°)" in run("withstand", CFG, "--load-angle", "350:10").stdout
    worst = {r["constraint"]: r["margin"] for r in whole["constraints"]}
    assert len(worst) >= 10  # unisense, friction, crush, torque, reach: every constraint of the box
    for name, m in worst.items():
        parts = [r["margin"] for d in (a, b) for r in d["constraints"] if r["constraint"] == name]
        assert m == pytest.approx(min(parts), abs=1e-12)


def test_withstand_without_a_box_says_it_checks_the_nominal_load():
    r = run("withstand", CFG)
    assert r.exit_code == 0 and "checking the nominal load only" in r.stderr
    assert "note:" not in run("withstand", CFG, "--load-angle", "170:190").stderr


def test_si_tables_are_in_newtons_and_newton_metres():
    """parallel_jaw_si.toml: F_nom = 1 kg × 9.80665 m/s², a = 0.08 m; the SI table shows C·F_nom and τ'·a·F_nom."""
    import csv
    import io

    cfg = str(ROOT / "configs" / "parallel_jaw_si.toml")
    doc = json.loads(run("evaluate", cfg, "--json").stdout)
    rows = list(csv.DictReader(io.StringIO(run("evaluate", cfg, "--csv").stdout)))
    f_nom, a = 1.0 * 9.80665, 0.08
    forces = [row for row in rows if row["table"] == "contacts"]
    for row, c in zip(forces, doc["contacts"], strict=True):
        assert float(row["Cn (N)"]) == pytest.approx(c["normal"] * f_nom, rel=1e-12)
        assert float(row["Ct (N)"]) == pytest.approx(c["tangential"] * f_nom, rel=1e-12)
    torques = [row for row in rows if row["table"] == "torques"]
    assert len(torques) == 4
    for row in torques:
        assert float(row["τ (N·m)"]) == pytest.approx(doc["torques"][f"joint{row['joint']}"] * a * f_nom, rel=1e-12)
        assert float(row["limit τmax (N·m)"]) == pytest.approx(2.0)  # [limits] torque = 2.0 N·m, as written
    head = run("evaluate", cfg).stdout.splitlines()[0]
    assert "λ = 10 N" in head and "F = 9.80665 N" in head and "M = 0 N·m" in head


def test_tables_fit_80_columns_without_trailing_blanks():
    for cmd in DATA_COMMANDS:
        out = run(cmd, str(ROOT / "configs" / "can_si.toml"), env={"COLUMNS": "80"}).stdout
        lines = out.splitlines()
        assert lines and max(len(ln) for ln in lines) <= 80, cmd
        assert not any(ln != ln.rstrip() for ln in lines), cmd
        assert "λ′" not in out and "open end" not in out and "−" not in out, cmd


def test_squeeze_angles_never_go_past_hi():
    """--angles LO:HI:STEP: LO + k·STEP rounded past HI is HI itself (not 50° for 10:49.9999999999:10)."""
    doc = json.loads(run("squeeze", CFG, "--angles", "10:49.9999999999:10", "--json").stdout)
    angles = [item["angle_deg"] for item in doc["sweep"]]
    assert angles == [10.0, 20.0, 30.0, 40.0, 49.9999999999]
    r = run("squeeze", CFG, "--angles", "1e-9:179.999999999:10", "--json")
    assert r.exit_code == 0 and max(i["angle_deg"] for i in json.loads(r.stdout)["sweep"]) <= 179.999999999


def test_squeeze_angles_are_the_decimals_written_as_in_sweep():
    """One range parser: --angles and sweep --set give LO + k·STEP rounded to the places written."""
    doc = json.loads(run("squeeze", CFG, "--angles", "100.1:101:0.1", "--json").stdout)
    angles = [item["angle_deg"] for item in doc["sweep"]]
    assert angles == [float(f"{100.1 + k / 10:.1f}") for k in range(10)]  # 100.3 is 100.3, not 100.30000000000001
    lines = run("sweep", CFG, "--set", "grasp.angle_deg=100.1:101:0.1", "--command", "squeeze").stdout.splitlines()
    assert [json.loads(x)["set"]["grasp.angle_deg"] for x in lines] == angles
    for bad in (["squeeze", CFG, "--angles", "2:1:1"], ["sweep", CFG, "--set", "grasp.angle_deg=2:1:1"]):
        assert run(*bad).stderr.endswith(": LO must not exceed HI (got LO 2, HI 1)\n")


def test_check_takes_several_configs(tmp_path):
    """Like every data command: JSON a list in argument order, TOML one headed document each, ok per file."""
    import tomllib

    other = tmp_path / "si.toml"
    assert run("init", str(other), "--si").exit_code == 0
    r = run("check", CFG, str(other), "--json")
    docs = json.loads(r.stdout)
    assert r.exit_code == 0 and [d["source"] for d in docs] == [CFG, str(other)]
    assert [d["units"] for d in docs] == ["normalized", "si"]
    assert r.stderr.splitlines() == [f"ok: {CFG} is valid", f"ok: {other} is valid"]
    r = run("check", CFG, str(other))
    parts = r.stdout.split(f"# {other}\n")
    assert r.exit_code == 0 and parts[0].startswith(f"# {CFG}\n") and len(parts) == 2
    assert tomllib.loads(parts[0]) == docs[0]["config"] and tomllib.loads(parts[1]) == docs[1]["config"]
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nradius = -1\n")
    r = run("check", CFG, str(bad))
    assert r.exit_code == 2 and f"ok: {CFG} is valid" in r.stderr and f"error: {bad}" in r.stderr


@pytest.mark.parametrize("args, keys", [
    (["--vary", "alpha", "--vary", "force"], ["alpha", "force"]),
    (["--vary", "moment", "--vary", "alpha", "--vary", "moment"], ["alpha", "moment"]),
    (["--vary", "force"], ["force"]),
    ([], ["alpha", "force", "moment"]),
    (["--vary", "all", "--vary", "force"], ["alpha", "force", "moment"]),
], ids=["two", "repeated-and-reordered", "one", "default", "all-wins"])
def test_vary_may_be_repeated(args, keys):
    """A new user wrote ``--vary alpha --vary force`` and got only the force band: each one given is varied."""
    res = CliRunner().invoke(app, ["tolerance", str(CFG), *args, "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert [k for k in ("alpha", "force", "moment") if k in doc] == keys
