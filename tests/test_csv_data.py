"""``--csv``: data for spreadsheets and pandas — one long table, one header row, one number per cell.

Every table of a run (every config's) is one CSV table: ``config``, ``table`` (the table's id), then the
union of the tables' columns; units are in the headers, numbers at full precision (``repr``), an unbounded
end is ``inf``.  Checked with the ``csv`` module against the JSON document, and with ``pandas.read_csv``
where pandas is installed.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import app

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
SI = str(ROOT / "configs" / "can_si.toml")
MOVE = str(ROOT / "configs" / "pick_place.csv")
runner = CliRunner()

COMMANDS = [["feasible", "--grid-points", "400"], ["tolerance", "--adaptive"], ["evaluate"], ["squeeze"],
            ["squeeze", "--angles", "100:140:20"], ["envelope", "--step", "90"], ["withstand"], ["optimize"],
            ["require"], ["require", "--angles", "110:130:10"], ["require", "--load-angle", "170:190"],
            ["fit", "--samples", "8"]]


def run(*args: str):
    return runner.invoke(app, list(args))


def table(text: str) -> tuple[list[str], list[dict[str, str]]]:
    rows = list(csv.reader(io.StringIO(text)))
    head, body = rows[0], rows[1:]
    assert body and all(len(r) == len(head) for r in body)
    return head, [dict(zip(head, r)) for r in body]


@pytest.mark.parametrize("cfg", [CFG, SI])
@pytest.mark.parametrize("cmd", COMMANDS, ids=lambda c: " ".join(c))
def test_one_header_row_and_one_number_per_cell(cmd, cfg):
    r = run(cmd[0], cfg, *cmd[1:], "--csv")
    assert r.exit_code == 0, r.stderr
    head, rows = table(r.stdout)
    assert head[:2] == ["config", "table"] and len(set(head)) == len(head)
    assert "\n\n" not in r.stdout  # no blank line, no title row: one table
    assert all(row["config"] == cfg and row["table"] for row in rows)
    for row in rows:
        for h, x in row.items():
            assert "∞" not in x and "\u00a0" not in x, (h, x)
            assert not re.fullmatch(r"-?[\d.e+-]+ \(.*\)", x), (h, x)  # no twin in brackets: its own column
            assert not x.endswith("°") or h.endswith(("bound by", " unit")), (h, x)  # degrees: in the header


def test_numbers_are_the_json_values_at_full_precision():
    doc = json.loads(run("evaluate", SI, "--json").stdout)
    _, rows = table(run("evaluate", SI, "--csv").stdout)
    contacts = [r for r in rows if r["table"] == "contacts"]
    assert [float(r["Cn (N)"]) for r in contacts] == [c["normal_N"] for c in doc["contacts"]]
    assert [float(r["Ct (N)"]) for r in contacts] == [c["tangential_N"] for c in doc["contacts"]]
    joints = [r for r in rows if r["table"] == "joints"]
    assert [float(r["φ (°)"]) for r in joints] == list(doc["joints_deg"].values())
    margins = {r["constraint"]: r for r in rows if r["table"] == "margins"}
    for c in doc["constraints"]:
        assert float(margins[c["name"]]["margin"]) == c["margin"]
        if "margin_N" in c:
            assert float(margins[c["name"]]["margin (SI)"]) == c["margin_N"]
            assert margins[c["name"]]["margin (SI) unit"] == "N"
        if c["family"] in ("reach", "clearance"):
            assert margins[c["name"]]["margin unit"] == "m"  # a length, in the config's metres


def test_unbounded_ends_are_inf_and_ratios_and_newtons_have_their_own_columns():
    doc = json.loads(run("tolerance", SI, "--vary", "force", "--json").stdout)
    head, rows = table(run("tolerance", SI, "--vary", "force", "--csv").stdout)
    assert {"F* from", "F from (N)", "F* to", "F to (N)"} <= set(head)
    uni = next(r for r in rows if r["constraint"] == "unisense")
    assert float(uni["F* to"]) == math.inf and float(uni["F to (N)"]) == math.inf
    every = next(r for r in rows if r["constraint"] == "ALL")
    assert float(every["F* to"]) == doc["force"]["band"][0][1]
    assert float(every["F to (N)"]) == doc["force"]["band_N"][0][1]


def test_several_configs_make_one_table_with_one_header():
    r = run("squeeze", CFG, SI, "--csv")
    assert r.exit_code == 0
    _, rows = table(r.stdout)
    assert r.stdout.count("config,table") == 1
    assert [row["config"] for row in rows] == [CFG, SI]
    assert rows[0]["λ' min (× F_nom)"] and not rows[0]["λ min (N)"] and rows[1]["λ min (N)"]


def test_feasible_rows_carry_their_squeeze():
    _, rows = table(run("feasible", SI, "--grid-points", "400", "--csv").stdout)
    doc = json.loads(run("feasible", SI, "--grid-points", "400", "--json").stdout)
    want = [res["squeeze"] for res in doc["results"]]
    got = list(dict.fromkeys(float(r["λ'"]) for r in rows))
    assert got == want and all(r["λ (N)"] for r in rows)


def test_motion_csv_keeps_its_times_apart():
    head, rows = table(run("motion", SI, MOVE, "--csv").stdout)
    assert "min at t (s)" in head and "max at t (s)" in head
    doc = json.loads(run("motion", SI, MOVE, "--json").stdout)
    force = next(r for r in rows if r["table"] == "motion-load" and r["quantity"].startswith("F*"))
    assert float(force["min at t (s)"]) == doc["load"]["force"]["min_t"]
    assert float(force["max at t (s)"]) == doc["load"]["force"]["max_t"]


def test_pandas_reads_it_as_numbers():
    pd = pytest.importorskip("pandas")
    df = pd.read_csv(io.StringIO(run("tolerance", SI, "--csv").stdout))
    force = df[df.table == "tolerance-force"].dropna(axis=1, how="all")
    assert force["F* to"].dtype.kind == "f" and math.isinf(force["F* to"].max())
    ev = pd.read_csv(io.StringIO(run("evaluate", SI, "--csv").stdout))
    assert ev[ev.table == "contacts"]["Cn (N)"].dtype.kind == "f"
