"""Random and mutated TOML documents never crash the CLI (exit 0 or 2 only)."""

from __future__ import annotations

import json
import math
import re

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from grasp2f.config import thesis_example

runner = CliRunner()
KEYS = ["radius", "palm_width", "object_height", "tilt_deg", "knuckles", "finger1", "finger2", "friction",
        "crush", "torque", "angle_deg", "moment", "force", "mass", "gravity", "squeeze", "system"]
SECTIONS = ["units", "object", "hand", "limits", "load", "grasp", "feasible"]

scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3), st.integers(-10**6, 10**6),
    st.booleans(), st.text(max_size=8), st.sampled_from(["out", "in", "si", "normalized", ""]),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, 179.999999, 1e-9, 1e9]),
)
values = st.one_of(scalars, st.lists(scalars, max_size=6), st.lists(st.floats(0, 5), min_size=0, max_size=40),
                   st.lists(st.text(max_size=3), min_size=100, max_size=300),
                   st.dictionaries(st.text(max_size=5), scalars, max_size=3))
key = st.one_of(st.sampled_from(KEYS), st.text(min_size=1, max_size=6))
section = st.one_of(st.sampled_from(SECTIONS), st.text(min_size=1, max_size=6))


@st.composite
def documents(draw):
    if draw(st.booleans()):
        doc = thesis_example()
        for _ in range(draw(st.integers(1, 4))):
            op = draw(st.sampled_from(["set", "del", "add", "section"]))
            sec = draw(st.sampled_from(list(doc)))
            if op == "set" and isinstance(doc[sec], dict) and doc[sec]:
                doc[sec][draw(st.sampled_from(sorted(doc[sec])))] = draw(values)
            elif op == "del":
                if isinstance(doc[sec], dict) and doc[sec] and draw(st.booleans()):
                    doc[sec].pop(draw(st.sampled_from(sorted(doc[sec]))))
                else:
                    doc.pop(sec)
                    if not doc:
                        doc = {"object": {}}
            elif op == "add" and isinstance(doc[sec], dict):
                doc[sec][draw(key)] = draw(values)
            else:
                doc[draw(section)] = draw(st.one_of(values, st.dictionaries(key, values, max_size=4)))
        return doc
    return draw(st.dictionaries(section, st.one_of(values, st.dictionaries(key, values, max_size=5)), max_size=6))


LINE = re.compile(r"^error: (<stdin>|--[a-z-]+( \([^)]*\))?|[^:]+\.toml): \S.*$")


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=documents(), js=st.booleans(),
       cmd=st.sampled_from(["feasible", "tolerance", "evaluate", "check", "squeeze", "envelope", "withstand"]))
def test_cli_survives_any_document(tmp_path_factory, doc, cmd, js):
    path = tmp_path_factory.mktemp("fz") / "c.toml"
    try:
        path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    except (TypeError, ValueError):
        return  # not representable as TOML
    args = [cmd, str(path)] + (["--json"] if js else [])
    if cmd == "feasible":
        args += ["--grid-points", "64"]
    r = runner.invoke(app_(), args)
    assert r.exit_code in (0, 2), (r.exit_code, r.stderr, doc)
    assert "Traceback" not in r.stderr
    if r.exit_code == 2:
        assert r.stdout == ""
        lines = r.stderr.strip().splitlines()
        assert lines and all(LINE.match(ln) for ln in lines), r.stderr
    elif js:
        json.loads(r.stdout)


def app_():
    from grasp2f.cli import app

    return app


def _run_json(doc, cmd, *extra):
    r = runner.invoke(app_(), [cmd, "-", "--json", *extra], input=tomli_w.dumps(doc))
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def test_degenerate_but_valid_inputs_are_results():
    doc = thesis_example()
    doc["limits"]["friction"] = 0.0
    assert _run_json(doc, "feasible", "--grid-points", "200")["results"][0]["feasible_deg"] == []
    doc = thesis_example()
    # the θ-sets of every constraint at the evaluated squeeze and load: evaluate's verdict at θ must agree
    sets = _run_json(doc, "feasible", "-s", str(doc["grasp"]["squeeze"]))["results"][0]["by_constraint"]
    for theta in (1e-9, 180 - 1e-9):
        out = _run_json(doc, "tolerance", "--angle", str(theta))
        assert "alpha" in out
        out = _run_json(doc, "evaluate", "--angle", str(theta))
        rows = {c["name"]: c for c in out["constraints"]}
        assert type(out["holds"]) is bool and out["holds"] == all(c["margin"] >= 0 for c in rows.values())
        assert all(c["holds"] is (c["margin"] >= 0) for c in rows.values())
        assert rows.keys() == sets.keys()
        inside = {name: any(lo <= theta <= hi for lo, hi in sets[name]) for name in sets}
        assert {n: c["holds"] for n, c in rows.items()} == inside, theta
        assert out["holds"] is all(inside.values()) is False  # the thesis grasp fails this close to 0° and 180°
    out = _run_json(doc, "tolerance", "--squeeze", "1e9")
    assert out["holds_at_nominal"] is False
    doc["hand"].update(finger1=[0.01, 0.01], finger2=[0.01, 0.01])
    out = _run_json(doc, "evaluate")
    assert out["reachable"] is False and out["holds"] is False
    assert all(v is None for v in out["torques"].values())
    out = _run_json(doc, "feasible", "--grid-points", "200")
    assert out["results"][1]["constraints"]["reach"] == []
    assert math.isfinite(out["results"][1]["squeeze"])
