"""The config ``grasp2f init`` writes: every key of the schema, set or as a commented example.

Each key the example sets is written with its schema description as a
comment above it; every other key of its section follows as a commented
example (``# key = value``), so a user finds every option in the file and
switches one on by deleting the ``#``.  The descriptions are the pydantic
models' (:mod:`grasp2f.config`), written once; the examples are below, one
per optional key, each a value that validates when uncommented (with the
keys of its group, e.g. an ellipse's ``shape`` and ``semi_axes`` together,
and without the keys it replaces, e.g. ``radius``).
"""

from __future__ import annotations

__all__ = ["EXAMPLES", "Example", "init_text", "toml_text", "toml_value"]

import textwrap
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Example:
    """A commented example: ``keys`` of ``section`` with their values (normalised, SI), uncommented together.

    ``replaces`` are keys of the section the example stands in for (they must go when it is switched on);
    ``si_only`` examples appear in SI templates only; ``note`` follows the first line.
    """

    section: str
    values: dict[str, tuple[Any, Any]]
    replaces: tuple[str, ...] = ()
    note: str = ""
    si_only: bool = False


EXAMPLES: tuple[Example, ...] = (
    Example("units", {"length": (None, "mm")}, note="then every length in mm, torques and moments in N·mm",
            si_only=True),
    Example("units", {"mass": (None, "g")}, si_only=True),
    Example("object", {"shape": ("ellipse", "ellipse"), "semi_axes": ([0.6, 0.4], [0.05, 0.03])},
            replaces=("radius",), note="instead of radius: delete radius above"),
    Example("object", {"inertia": (None, 4e-4)}, si_only=True),
    Example("hand", {"clearance": (True, True)}),
    Example("hand", {"object_offset": (0.1, 0.005)}),
    Example("hand", {"tip_radius": (0.05, 0.004)}),
    Example("hand", {"link_width": (0.06, 0.008)}),
    Example("hand", {"finger1": ([0.7, 0.7, 0.4], [0.056, 0.056, 0.032]),
                     "finger2": ([0.7, 0.7, 0.4], [0.056, 0.056, 0.032]), "posture_deg": (10.0, 10.0)},
            replaces=("finger1", "finger2"),
            note="three-link fingers (joints 1, 2, 3 and 4, 5, 6): delete finger1/finger2 above"),
    Example("hand", {"joint_limits_deg": ([[0.0, 180.0], [-170.0, 170.0], [0.0, 180.0], [-170.0, 170.0]],) * 2},
            note="one pair per joint: six with three-link fingers"),
    Example("load", {"force": (None, 4.9)}, replaces=("mass",), note="instead of mass: delete mass above",
            si_only=True),
    Example("load", {"gravity": (None, 9.80665)}, si_only=True),
    Example("optimize", {"squeeze_max": (5.0, 24.5)}),
    Example("optimize", {"index": ("disturbance_radius", "disturbance_radius")}),
)
"""The commented examples, in the order of their sections' keys."""


def toml_value(v: Any) -> str:
    """One TOML value; arrays of scalars on one line (tomli_w for the scalars and anything nested)."""
    import tomli_w

    if isinstance(v, list) and all(not isinstance(x, dict) for x in v):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return tomli_w.dumps({"v": v}).split("=", 1)[1].strip()


def toml_text(doc: dict) -> str:
    """A config dict (tables of scalars and arrays) as TOML, arrays on one line."""
    out = []
    for sec, body in doc.items():
        if not isinstance(body, dict):
            out.append(f"{sec} = {toml_value(body)}")
            continue
        out.append(f"\n[{sec}]")
        out += [f"{k} = {toml_value(v)}" for k, v in body.items()]
    return "\n".join(out).strip() + "\n"


def _comment(text: str, width: int = 100) -> list[str]:
    return textwrap.wrap(text, width=width - 2, initial_indent="# ", subsequent_indent="#   ")


def init_text(doc: dict, *, si: bool) -> str:
    """The body of ``grasp2f init``: ``doc``'s keys with their descriptions, then each section's other keys as
    commented examples, in the schema's order of sections and keys.

    Parameters
    ----------
    doc : dict
        The example config (it must validate).
    si : bool
        SI example values (and the SI-only keys), else normalised ones.
    """
    from ..config import GraspConfig, section_model

    lines: list[str] = []
    for sec in GraspConfig.model_fields:
        fields = getattr(section_model(sec), "model_fields", {})
        body = doc.get(sec, {})
        examples = [e for e in EXAMPLES if e.section == sec and (si or not e.si_only)]
        if not body and not examples:
            continue
        lines.append(f"[{sec}]")
        for key, value in body.items():
            lines += _comment(fields[key].description or "")
            lines.append(f"{key} = {toml_value(value)}")
        for e in examples:
            first = True
            for key, (norm, si_value) in e.values.items():
                lines += _comment(fields[key].description or "")
                note = f"   # {e.note}" if first and e.note else ""
                lines.append(f"# {key} = {toml_value(si_value if si else norm)}{note}")
                first = False
        lines.append("")
    return "\n".join(lines)
