"""TOML configuration: pydantic models, loading, normalisation (docs/config.md).

This is the one place where input is validated.  A config is read from a
path, ``-`` (stdin) or a dict, validated by :class:`GraspConfig` (unknown keys
are errors, every number finite, every range checked), and resolved into a
:class:`Spec`: the normalised numeric problem the core works on, plus what is
needed to report results in the config's own units.

Units (``[units] system``):

``"normalized"`` (default)
    The thesis's dimensionless form: squeeze λ', crush C'n,max, torque τ'max,
    load moment M* are already divided by the nominal load (docs/model.md §2).
``"si"``
    Lengths in m; ``[load] force`` F_nom in N (or ``mass`` in kg times
    ``gravity``, default 9.80665 m/s²); ``[load] moment`` in N·m; crush in N;
    torque in N·m; squeezes in N.  Normalised once at load time:
    λ' = λ/F_nom, C'max = Cmax/F_nom, τ'max = τmax/(a F_nom), M* = M/(r F_nom).
"""

from __future__ import annotations

__all__ = [
    "UnitsSection",
    "ObjectSection",
    "HandSection",
    "LimitsSection",
    "LoadSection",
    "GraspSection",
    "FeasibleSection",
    "OptimizeSection",
    "GraspConfig",
    "Spec",
    "load_config",
    "parse_config",
    "config_json_schema",
    "thesis_example",
    "si_example",
    # reading a TOML file is files.py's; here for the callers that found it here
    "read_toml",
    "CONFIG_MAX_BYTES",
    "CONFIG_MAX_DEPTH",
    "CONFIG_MAX_INT",
]

import difflib
import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from dataclasses import field as dc_field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias, TypeGuard, get_args, get_origin

from annotated_types import MinLen
from pydantic import (
    AfterValidator,
    AllowInfNan,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Strict,
    StrictBool,
    Tag,
    ValidationError,
    model_validator,
)
from pydantic.fields import FieldInfo
from pydantic_core import PydanticCustomError

from .errors import ConfigError, ConfigProblem, ModelError
from .files import CONFIG_MAX_BYTES, CONFIG_MAX_DEPTH, CONFIG_MAX_INT, read_toml
from .model.shape import Ellipse
from .names import OPTIMIZE_INDICES
from .problem import THETA_EDGE_DEG, GraspProblem, Hand, Load

STANDARD_GRAVITY = 9.80665

RADIUS_RANGE = (1e-6, 1e6)
"""object.radius, in the config's length unit: with every other length within LENGTH_RATIO_MAX of it,
every length lies in [1e-14, 1e14] and the squares and products of the geometry stay exact."""

LENGTH_RATIO_MAX = 1e8
"""Every length (palm width, object height, link lengths) within this factor of the radius."""

FORCE_RANGE_N = (1e-9, 1e9)
"""SI configs: the nominal load F_nom (force, or mass × gravity) in newtons."""

NORMALISED_MAX = 1e300
"""No normalised number (λ', C'max, τ'max, M*) may exceed this: beyond it nothing is finite."""

_STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, defer_build=True)


def _fmt(v: Any) -> str:
    """A value as the user wrote it (TOML-ish)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return repr(v if len(v) <= 40 else v[:40] + "…")
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list) and len(v) > 6:
        return f"a list of {len(v)} items"
    return str(v)


# ------------------------------------------------------------------ the types
# Each rule is declared once, on the type; pydantic checks it and :func:`_message` words its errors.
@dataclass(frozen=True)
class Words:
    """How the error messages of a field say what it allows (metadata pydantic ignores; :func:`_message` reads it).

    ``allowed`` is added to a type error ("must be a number (got true); allowed: …") and is the whole message
    of a list of the wrong length or of a value that is no list; ``out_of_range`` replaces "must be ≥ …" when
    the range has a reason the user should be told.
    """

    allowed: str = ""
    out_of_range: str = ""


Number = Annotated[float, Strict(), AllowInfNan(False)]
"""A finite number: an int or a float, never a bool, a string or nan/inf."""
NonNegative = Annotated[Number, Field(ge=0)]
Positive = Annotated[Number, Field(gt=0)]
GraspAngle = Annotated[Number, Field(ge=THETA_EDGE_DEG, le=180.0 - THETA_EDGE_DEG), Words(out_of_range=(
    f"must be a grasp angle θ in [{THETA_EDGE_DEG:g}, 180 − {THETA_EDGE_DEG:g}] degrees: the model is singular at "
    "0° and 180°"))]

_TAGS = ("number", "list")
"""The two shapes of a per-item value; pydantic puts the one it took in the error's location (dropped there)."""


def _number_or_list(v: Any) -> str:
    return "list" if isinstance(v, list) else "number"


def _hand_joints(hand: Any) -> tuple[int, ...]:
    """The joint numbers of a raw or validated ``[hand]``: 1, 2 (3) and 4, 5 (6) by its fingers' lengths.

    A finger whose lengths are not (yet) a list of 2 or 3 counts as two links.
    """
    if isinstance(hand, BaseModel):
        hand = hand.model_dump()
    hand = hand if isinstance(hand, dict) else {}
    out: tuple[int, ...] = ()
    for first, name in ((1, "finger1"), (4, "finger2")):
        links = hand.get(name)
        n = 3 if isinstance(links, list) and len(links) == 3 else 2
        out += tuple(range(first, first + n))
    return out


def _per_joint(text: str, joints: tuple[int, ...]) -> str:
    """``text`` with {n} and {joints} filled in: how many joints, and their numbers."""
    return text.replace("{n}", str(len(joints))).replace("{joints}", ", ".join(map(str, joints)))


def _spread(n: int) -> Callable[[Any], list[float]]:
    """A number stands for all ``n`` items."""
    def spread(v: Any) -> list[float]:
        return v if isinstance(v, list) else [v] * n
    return spread


if TYPE_CHECKING:  # what validation returns: a list (a single number is spread over the items)
    PerContactNonNegative: TypeAlias = list[float]
    PerContactPositive: TypeAlias = list[float]
    PerJointPositive: TypeAlias = list[float]
    LinkLengths: TypeAlias = list[float]
    SemiAxes: TypeAlias = list[float]
    Squeezes: TypeAlias = list[float]
    PerFingerNonNegative: TypeAlias = list[float]
    PerFingerAngle: TypeAlias = list[float]
    JointLimits: TypeAlias = list[list[float]]
else:
    PerContactNonNegative = Annotated[
        Annotated[NonNegative, Tag("number")]
        | Annotated[list[NonNegative], Field(min_length=2, max_length=2), Tag("list")],
        Discriminator(_number_or_list), AfterValidator(_spread(2)),
        Words(allowed="a number or a list of 2 numbers (per contact)")]
    """μ ≥ 0 at both contacts, or [μ1, μ2]: validated to a list of 2."""
    PerContactPositive = Annotated[
        Annotated[Positive, Tag("number")] | Annotated[list[Positive], Field(min_length=2, max_length=2), Tag("list")],
        Discriminator(_number_or_list), AfterValidator(_spread(2)),
        Words(allowed="a number or a list of 2 numbers (per contact)")]
    # a number is spread over the hand's joints by GraspConfig (it knows the fingers); {n}, {joints}: the hand's
    PerJointPositive = Annotated[
        Annotated[Positive, Tag("number")] | Annotated[list[Positive], Field(min_length=4, max_length=6), Tag("list")],
        Discriminator(_number_or_list),
        Words(allowed="a number or a list of {n} numbers (per joint {joints})")]
    LinkLengths = Annotated[list[Positive], Field(min_length=2, max_length=3),
                            Words(allowed="a list of 2 or 3 link lengths > 0")]
    SemiAxes = Annotated[list[Positive], Field(min_length=2, max_length=2),
                         Words(allowed="a list of 2 semi-axes [a_x, a_y] > 0")]
    Squeezes = Annotated[
        Annotated[NonNegative, Tag("number")] | Annotated[list[NonNegative], Field(min_length=1, max_length=1000),
                                                          Tag("list")],
        Discriminator(_number_or_list), AfterValidator(_spread(1)), Words(allowed="a list of 1 to 1000 numbers ≥ 0")]
    PerFingerNonNegative = Annotated[
        Annotated[NonNegative, Tag("number")]
        | Annotated[list[NonNegative], Field(min_length=2, max_length=2), Tag("list")],
        Discriminator(_number_or_list), AfterValidator(_spread(2)),
        Words(allowed="a number ≥ 0 or a list of 2 numbers ≥ 0 (per finger)")]
    """ρ (or w) ≥ 0 of both fingers, or [ρ1, ρ2]: validated to a list of 2."""
    JointAngle = Annotated[Number, Field(ge=-180, le=180)]
    PerFingerAngle = Annotated[
        Annotated[JointAngle, Tag("number")]
        | Annotated[list[JointAngle], Field(min_length=2, max_length=2), Tag("list")],
        Discriminator(_number_or_list), AfterValidator(_spread(2)),
        Words(allowed="a number or a list of 2 numbers (per finger), degrees in [-180, 180]")]
    """γ of both fingers, or [γ1, γ2], degrees: validated to a list of 2."""
    JointLimits = Annotated[
        list[Annotated[list[JointAngle], Field(min_length=2, max_length=2)]],
        Field(min_length=4, max_length=6),
        Words(allowed="a list of {n} [lo, hi] pairs in degrees, one per joint {joints}")]
    """[[lo, hi], …] per joint of the hand (1, 2, 4, 5 for two-link fingers), each −180 ≤ lo ≤ hi ≤ 180 degrees
    (the order of each pair: :class:`HandSection`)."""
OptimizeIndex = Literal[OPTIMIZE_INDICES]  # type: ignore[valid-type]


class UnitsSection(BaseModel):
    """``[units]``: how the numbers of the file are to be read."""

    model_config = _STRICT
    system: Literal["normalized", "si"] = Field(
        "normalized", description='"normalized" (thesis form, forces / F_nom) or "si" (m, N, N·m)')
    length: Literal["m", "mm"] | None = Field(
        None, description='si only: the unit of every length, "m" (default) or "mm" (then torques and moments '
        "in N·mm, inertia in kg·mm² or g·mm²)")
    mass: Literal["kg", "g"] | None = Field(
        None, description='si only: the unit of load.mass and object.inertia, "kg" (default) or "g"')


class ObjectSection(BaseModel):
    """``[object]``: the object's cross-section, a circle (the thesis's cylinder) or an ellipse."""

    model_config = _STRICT
    shape: Literal["circle", "ellipse"] | None = Field(
        None, description='"circle" (default: give radius) or "ellipse" (give semi_axes)')
    radius: Positive | None = Field(
        None, description="r > 0, cylinder radius (same length unit as the hand); required for a circle")
    semi_axes: SemiAxes | None = Field(
        None, description="[a_x, a_y] > 0, semi-axes of an ellipse along the contact chord x_o and across it "
        "y_o; required with shape = \"ellipse\" (reference length r = √(a_x a_y))")
    inertia: Positive | None = Field(
        None, description="si only: moment of inertia about the cylinder axis, kg·m² (default ½ m r², "
        "a solid cylinder, or m(a_x² + a_y²)/4, a solid ellipse; used by `grasp2f motion`)")


class HandSection(BaseModel):
    """``[hand]``: the two-fingered gripper; without it, no reach or torque."""

    model_config = _STRICT
    palm_width: Positive = Field(description="a > 0, distance between the finger base joints")
    object_height: Positive = Field(description="h > 0, object centre above the palm")
    tilt_deg: Annotated[Number, Field(ge=-180, le=180)] = Field(
        0.0, description="ψ, contact chord tilt from the palm x-axis, degrees")
    knuckles: Literal["out", "in"] = Field("out", description='"out" (S = −1, preferred) or "in" (S = +1)')
    finger1: LinkLengths = Field(description="[l11, l12] or [l11, l12, l13] > 0, link lengths of finger 1 (joints "
                                 "1, 2 and, with three links, 3), base link first")
    finger2: LinkLengths = Field(description="[l21, l22] or [l21, l22, l23] > 0, link lengths of finger 2 (joints "
                                 "4, 5 and, with three links, 6), base link first")
    clearance: StrictBool = Field(
        True, description="check that no link passes through the object, the palm or the other finger "
        "(false: the thesis's model, literally)")
    object_offset: Number | None = Field(
        None, description="e, x of the object centre in the palm frame (same length unit; default 0: centred)")
    tip_radius: PerFingerNonNegative | None = Field(
        None, description="ρ ≥ 0, fingertip disc radius, or [ρ1, ρ2] per finger (default 0: point tips); "
        "the disc touches the object at the contact, its centre is what the links reach")
    link_width: PerFingerNonNegative | None = Field(
        None, description="w ≥ 0, link width, or [w1, w2] per finger (default 0: segments); each link is a capsule "
        "of radius w/2: every link but the distal one at least w/2 from the object, the joints between links w/2 "
        "above the palm, the fingers' links (w1 + w2)/2 apart")
    joint_limits_deg: JointLimits | None = Field(
        None, description="[[lo, hi], …] per joint in joint order (1, 2, 4, 5; with three-link fingers 1, 2, 3, "
        "4, 5, 6) in degrees, −180 ≤ lo ≤ hi ≤ 180, on the joint angles evaluate reports (φ1, φ4 from the palm "
        "x-axis, each other relative to the previous link); absent: no limits")
    posture_deg: PerFingerAngle | None = Field(
        None, description="γ, a three-link finger's posture: the angle from the inward contact normal to the "
        "distal link (joint to tip), degrees, counter-clockwise for finger 1 and clockwise for finger 2 (a "
        "mirrored hand has mirrored postures), or [γ1, γ2] per finger (default 0); only with a three-link finger")

    @model_validator(mode="after")
    def _pairs_in_order(self):
        """Each [lo, hi] of ``joint_limits_deg`` with lo ≤ hi, named by its joint (the range of each value is its
        type's; the count is a cross-section rule, :func:`_cross_problems`)."""
        joints = _hand_joints(self)
        for k, (lo, hi) in enumerate(self.joint_limits_deg or ()):
            if lo > hi:
                j = f" (joint {joints[k]})" if k < len(joints) else ""
                raise PydanticCustomError("grasp2f_cross", "{field}: {msg}", {
                    "field": "hand.joint_limits_deg",
                    "msg": f"pair {k}{j} must be [lo, hi] with lo ≤ hi (got [{_fmt(lo)}, {_fmt(hi)}])"})
        return self


class LimitsSection(BaseModel):
    """``[limits]``: friction, crush and torque limits."""

    model_config = _STRICT
    friction: PerContactNonNegative = Field(description="μ ≥ 0, or [μ1, μ2] per contact")
    crush: PerContactPositive | None = Field(
        None, description="C'n,max > 0 (N in SI), or [contact1, contact2]; absent: no limit")
    torque: PerJointPositive | None = Field(
        None, description="τ'max > 0 (N·m in SI), or one per joint in joint order (joints 1, 2, 4, 5; with "
        "three-link fingers 1, 2, 3, 4, 5, 6); needs [hand]")


class LoadSection(BaseModel):
    """``[load]``: the nominal external load."""

    model_config = _STRICT
    angle_deg: Number = Field(180.0, description="α, from +y_o counter-clockwise to the force, degrees (any real); "
                              "object frame: with a chord tilt ψ, straight down the palm is 180 − ψ")
    moment: Number = Field(0.0, description="M* (normalized) or M in N·m (si), counter-clockwise positive")
    force: Positive | None = Field(None, description="si only: F_nom in N (or give mass)")
    mass: Positive | None = Field(None, description="si only: object mass in kg, F_nom = mass × gravity")
    gravity: Positive | None = Field(None, description="si only, with mass: m/s², default 9.80665")


class GraspSection(BaseModel):
    """``[grasp]``: the candidate grasp; each key is asked for only by a command that uses it.

    Both are used by tolerance, evaluate, envelope, withstand, motion, report
    and the one-grasp plots; ``squeeze`` uses ``angle_deg`` alone.  The
    options ``--angle`` and ``--squeeze`` give either instead.
    """

    model_config = _STRICT
    angle_deg: GraspAngle | None = Field(
        None, description="θ in [1e-9, 180 − 1e-9] degrees (the model is singular at 0° and 180°); "
        "needed by the one-grasp commands and squeeze, unless --angle gives it")
    squeeze: NonNegative | None = Field(
        None, description="λ' ≥ 0 (normalized) or λ in N (si); needed by the one-grasp commands, unless "
        "--squeeze gives it")


class FeasibleSection(BaseModel):
    """``[feasible]``: what ``grasp2f feasible`` analyses."""

    model_config = _STRICT
    squeeze: Squeezes = Field([1.0], description="λ' values ≥ 0 (N in si), at most 1000")


class OptimizeSection(BaseModel):
    """``[optimize]``: what ``grasp2f optimize`` searches."""

    model_config = _STRICT
    squeeze_max: NonNegative | None = Field(
        None, description="largest λ' (N in si) to consider; default the largest [feasible] squeeze")
    index: OptimizeIndex = Field("disturbance_radius", description="quality index to maximise")


def _is_num(v: Any) -> TypeGuard[float]:
    """A finite int or float (not a bool)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _cross_problems(data: Any) -> list[tuple[str, str]]:
    """Rules that tie sections together, checked on raw or validated data."""
    if not isinstance(data, dict):
        return []

    def sec(name):
        s = data.get(name)
        if isinstance(s, BaseModel):
            return s.model_dump(exclude_unset=True)
        return s if isinstance(s, dict) else None

    out = []
    units = sec("units") or {}
    system = units.get("system", "normalized")
    limits, load = sec("limits") or {}, sec("load") or {}
    hand, obj = sec("hand") or {}, sec("object") or {}
    h, r = hand.get("object_height"), obj.get("radius")
    ellipse = obj.get("shape") == "ellipse"
    axes = obj.get("semi_axes")
    r_name = "object.radius"
    if ellipse:
        if r is not None:
            out.append(("object.radius", "only for a circle: an ellipse gives semi_axes (its reference length "
                        "is √(a_x a_y))"))
        if axes is None:
            out.append(("object.semi_axes", 'required with shape = "ellipse": [a_x, a_y], along the contact '
                        "chord and across it"))
        r = None
        if isinstance(axes, list) and len(axes) == 2 and all(_is_num(x) and x > 0 for x in axes):
            r, r_name = Ellipse(tuple(axes)).reference_length, "object.semi_axes"
            tilt = hand.get("tilt_deg", 0.0)
            low = Ellipse(tuple(axes)).lowest_point(tilt if _is_num(tilt) else 0.0)
            if _is_num(h) and 0 < h <= low:
                out.append(("hand.object_height", f"must be > {low:.6g}, how far the ellipse reaches below its "
                            f"centre (got {_fmt(h)}): the object would cut the palm"))
            for k, x in enumerate(axes):
                if not (r / LENGTH_RATIO_MAX <= x <= r * LENGTH_RATIO_MAX):
                    out.append((f"object.semi_axes[{k}]", f"must be within a factor {LENGTH_RATIO_MAX:g} of "
                                f"√(a_x a_y) = {r:.6g} (got {_fmt(x)}): the length ratios would overflow"))
    else:
        if axes is not None:
            out.append(("object.semi_axes", 'only with shape = "ellipse" (a circle gives radius)'))
        if r is None and "object" in data:
            out.append(("object.radius", "required"))
        if _is_num(h) and _is_num(r) and 0 < h <= r:
            out.append(("hand.object_height", f"must be > object.radius = {_fmt(r)} (got {_fmt(h)}): "
                        "the object would cut the palm"))
    lo_r, hi_r = RADIUS_RANGE
    r_is = f"√(a_x a_y) = {_fmt(r)}" if ellipse else f"object.radius = {_fmt(r)}"
    if _is_num(r) and r > 0 and not (lo_r <= r <= hi_r):
        out.append((r_name, ("give a reference length √(a_x a_y) " if ellipse else "must be ") + f"between {lo_r:g} "
                    f"and {hi_r:g} (any length unit; got {_fmt(r)}): squared lengths of the kinematics would overflow "
                    "or underflow"))
    elif _is_num(r) and r > 0:
        lengths = [("hand.palm_width", hand.get("palm_width")), ("hand.object_height", h)]
        for name in ("finger1", "finger2"):
            links = hand.get(name)
            if isinstance(links, list):
                lengths += [(f"hand.{name}[{i}]", x) for i, x in enumerate(links)]
        for name in ("tip_radius", "link_width"):
            per = hand.get(name)
            per = per if isinstance(per, list) else [per]
            lengths += [(f"hand.{name}[{i}]" if len(per) > 1 else f"hand.{name}", x) for i, x in enumerate(per)]
        e = hand.get("object_offset")
        if _is_num(e) and abs(e) > r * LENGTH_RATIO_MAX:
            out.append(("hand.object_offset", f"must be within ±{LENGTH_RATIO_MAX:g} × {r_is} "
                        f"(got {_fmt(e)}): the length ratios of the model would overflow"))
        for field, x in lengths:
            if _is_num(x) and x > 0 and not (r / LENGTH_RATIO_MAX <= x <= r * LENGTH_RATIO_MAX):
                out.append((field, f"must be within a factor {LENGTH_RATIO_MAX:g} of {r_is} "
                            f"(got {_fmt(x)}): the length ratios of the model would overflow"))
    for key in ("length", "mass"):
        if units.get(key) is not None and system != "si":
            out.append((f"units.{key}", "only with units.system = 'si' (normalized numbers have no units: "
                        "lengths in any one unit, forces divided by F_nom)"))
    if obj.get("inertia") is not None and system != "si":
        out.append(("object.inertia", "only with units.system = 'si' (kg·m²)"))
    if limits.get("torque") is not None and data.get("hand") is None:
        out.append(("limits.torque", "needs a [hand] section (joint torques depend on the finger pose)"))
    joints = _hand_joints(hand)
    torque, pairs = limits.get("torque"), hand.get("joint_limits_deg")
    if isinstance(torque, list) and 4 <= len(torque) <= 6 and len(torque) != len(joints) and data.get("hand"):
        out.append(("limits.torque", _per_joint("must be a number or a list of {n} numbers (per joint {joints})",
                                                joints) + f" (got a list of {len(torque)} items)"))
    if isinstance(pairs, list) and 4 <= len(pairs) <= 6 and len(pairs) != len(joints):
        out.append(("hand.joint_limits_deg", _per_joint("must be a list of {n} [lo, hi] pairs in degrees, one per "
                                                        "joint {joints}", joints) + f" (got a list of {len(pairs)} "
                                                                                    "items)"))
    if hand.get("posture_deg") is not None and len(joints) == 4:
        out.append(("hand.posture_deg", "only with a three-link finger (hand.finger1 or hand.finger2 of 3 link "
                    "lengths): a two-link finger's pose is fixed by its contact"))
    if system == "si":
        if load.get("force") is None and load.get("mass") is None:
            out.append(("load.force",
                        "required with units.system = 'si' (the nominal load in N, or give load.mass in kg)"))
        if load.get("force") is not None and load.get("mass") is not None:
            out.append(("load.mass", "give load.force or load.mass, not both"))
        if load.get("gravity") is not None and load.get("mass") is None:
            out.append(("load.gravity", "only meaningful with load.mass"))
    elif system == "normalized":
        for key in ("force", "mass", "gravity"):
            if load.get(key) is not None:
                out.append((f"load.{key}",
                            "only with units.system = 'si' (normalized loads have F* = 1 by definition)"))
    return out


class GraspConfig(BaseModel):
    """The whole configuration file (docs/config.md)."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, defer_build=True,
                              json_schema_extra={"title": "grasp2f configuration"})
    units: UnitsSection = Field(default_factory=UnitsSection)
    object: ObjectSection
    hand: HandSection | None = None
    limits: LimitsSection
    load: LoadSection = Field(default_factory=LoadSection)
    grasp: GraspSection | None = None
    feasible: FeasibleSection = Field(default_factory=FeasibleSection)
    optimize: OptimizeSection = Field(default_factory=OptimizeSection)

    @model_validator(mode="after")
    def _cross(self):
        torque = self.limits.torque
        if torque is not None and not isinstance(torque, list):  # a number stands for every joint of the hand
            self.limits.torque = [torque] * len(_hand_joints(self.hand))
        probs = _cross_problems({k: getattr(self, k) for k in type(self).model_fields})
        if probs:
            field, msg = probs[0]
            raise PydanticCustomError("grasp2f_cross", "{field}: {msg}", {"field": field, "msg": msg})
        return self


# --------------------------------------------------------------------- Spec
def si_end(x: float, scale: float, side: int = 0) -> float:
    """x · scale, the one SI conversion; with ``side`` ±1 moved by ulps so that (x · scale) / scale is
    ≥ x (+1) or ≤ x (−1).

    The config reads an SI value v back as v / scale (λ' = λ/F_nom, M* = M/(r F_nom)).  With ``side`` 0
    the result is, of x · scale and its neighbouring floats that read back as x exactly, the one with the
    shortest decimal form: a value given in newtons (``-s 3``) is echoed as written (3.0, not
    2.9999999999999996), and any other value moves by at most an ulp.
    """
    y = x * scale
    if not side and math.isfinite(y) and y / scale == x:
        y = float(y)  # a numpy scalar's repr is np.float64(…): compare decimals of Python floats
        best, size = y, len(repr(y))
        for c in (math.nextafter(y, -math.inf), math.nextafter(y, math.inf)):
            if c / scale == x and len(repr(c)) < size:
                best, size = c, len(repr(c))
        return best
    if side and math.isfinite(y):
        for _ in range(8):  # one or two ulps suffice
            back = y / scale
            if (back >= x) if side > 0 else (back <= x):
                break
            y = math.nextafter(y, math.inf if side > 0 else -math.inf)
    return y


def si_ends(x, scale: float, side: int = 0):
    """:func:`si_end` of every element of the array ``x`` (vectorised; the same floats)."""
    import numpy as np

    x = np.asarray(x, float)
    with np.errstate(over="ignore", invalid="ignore"):
        y = x * scale
        if side:
            for _ in range(8):
                fin = np.isfinite(y)
                bad = fin & ((y / scale < x) if side > 0 else (y / scale > x))
                if not bad.any():
                    break
                y = np.where(bad, np.nextafter(y, np.inf if side > 0 else -np.inf), y)
    return y


@dataclass(frozen=True)
class Spec:
    """A validated configuration, resolved to the normalised form.

    Attributes
    ----------
    problem : GraspProblem
        Object, hand and limits, normalised.
    load : Load
        Nominal load (α in [0, 360), F* = 1, M* normalised).
    grasp_angle_deg, grasp_squeeze : float or None
        Candidate grasp θ and λ' (each None when ``[grasp]`` does not give it:
        :meth:`need_grasp` asks for them where a command uses them).
    feasible_squeezes : tuple of float
        λ' values for ``feasible``.
    system : {"normalized", "si"}
    force_scale : float or None
        F_nom in N for SI configs, else None.
    source : str
        Where the config came from.
    mass_kg, gravity : float or None
        SI configs with ``[load] mass``: m in kg and g in m/s² (F_nom = m g).
    inertia : float or None
        ``[object] inertia`` in kg·m² when given (SI only), else None.
    """

    problem: GraspProblem
    load: Load
    grasp_angle_deg: float | None
    grasp_squeeze: float | None
    feasible_squeezes: tuple
    optimize_squeeze_max: float
    optimize_index: str
    system: str
    force_scale: float | None
    source: str
    mass_kg: float | None = None
    gravity: float | None = None
    inertia: float | None = None
    #: the config as written (in its own units), defaults filled in: what ``check`` shows beside the normalised form
    given: dict | None = dc_field(default=None, compare=False)
    #: values that look like the wrong unit (a 30 m object): said on stderr, not refused
    warnings: tuple[ConfigProblem, ...] = dc_field(default=(), compare=False)

    def need_grasp(self, command: str, *, angle: str = "--angle", squeeze: str = "--squeeze") -> tuple[float, float]:
        """(θ, λ') of the candidate grasp, which ``command`` uses.

        Raises
        ------
        ConfigError
            One problem per missing value, naming its field and how to give
            it: the ``[grasp]`` key, or ``angle`` / ``squeeze``, the command's
            option that sets it.
        """
        theta, lam = self.grasp_angle_deg, self.grasp_squeeze
        if theta is None or lam is None:
            raise ConfigError(self.source, [
                ConfigProblem(f"grasp.{key}", f"required by `{command}`: add {key} to [grasp] or pass {option}")
                for key, value, option in (("angle_deg", theta, angle), ("squeeze", lam, squeeze)) if value is None])
        return theta, lam

    # unit conversions back to the config's own units (SI) -----------------
    @property
    def is_si(self) -> bool:
        return self.system == "si"

    def _newtons(self) -> float:
        if self.force_scale is None:
            raise ModelError(f"{self.source}: not an SI config: there is no F_nom in newtons to convert with")
        return self.force_scale

    def force_N(self, x: float, side: int = 0) -> float:
        """F* (or λ', C') → newtons (SI configs).

        ``side`` +1 (a lower end of a set) or −1 (an upper end): the newtons
        whose normalised value, as a config or option gives it back
        (λ = λ_N / F_nom), is on the inside of x: a reported end typed back in
        newtons is still a point of the set.
        """
        return si_end(x, self._newtons(), side)

    def forces_N(self, x, side: int = 0):
        """:meth:`force_N` of every element of an array (vectorised)."""
        return si_ends(x, self._newtons(), side)

    def moment_Nm(self, m_star: float, side: int = 0) -> float:
        """M* → N·m (M = M* r F_nom; SI configs); ``side`` as in :meth:`force_N` (M* = M / (r F_nom))."""
        return si_end(m_star, self.problem.radius * self._newtons(), side)

    def torque_Nm(self, tau: float) -> float:
        """τ' → N·m (τ = τ' a F_nom; SI configs with a hand)."""
        if self.problem.hand is None:
            raise ModelError(f"{self.source}: no [hand], so no joint torques")
        return tau * self.problem.hand.palm_width * self._newtons()

    def normalized_config(self) -> GraspConfig:
        """The resolved config in the normalised form, as the models hold it: a valid config in itself.

        Each section takes the model's keys from the object that holds them (the hand's from
        :class:`Hand`, the limits from :class:`GraspProblem`); ``[load]`` has no force (F* = 1 by
        definition) and ``[grasp]`` only the values given.
        """
        p = self.problem
        grasp = {k: v for k, v in (("angle_deg", self.grasp_angle_deg), ("squeeze", self.grasp_squeeze))
                 if v is not None}
        doc = {"units": {"system": "normalized"}, "object": _object_keys(p),
               "hand": None if p.hand is None else _hand_keys(p.hand), "limits": _keys(LimitsSection, p),
               "load": {"angle_deg": self.load.angle_deg, "moment": self.load.moment},
               "grasp": grasp or None, "feasible": {"squeeze": list(self.feasible_squeezes)},
               "optimize": {"squeeze_max": self.optimize_squeeze_max, "index": self.optimize_index}}
        return GraspConfig.model_validate({k: v for k, v in doc.items() if v is not None})

    def normalized_dict(self) -> dict:
        """The resolved config as a normalised TOML-ready dict: :meth:`normalized_config`, absent keys left out."""
        return self.normalized_config().model_dump(exclude_none=True)


def _keys(model: type[BaseModel], obj: object) -> dict:
    """The values of ``obj``'s attributes that are keys of the section ``model`` (tuples as lists, as TOML reads)."""
    out = {}
    for name in model.model_fields:
        v = getattr(obj, name, None)
        if v is not None:
            out[name] = list(v) if isinstance(v, tuple) else v
    return out


def _object_keys(p: GraspProblem) -> dict:
    """The ``[object]`` keys of a problem: radius for a circle (as always), shape and semi_axes for an ellipse."""
    if p.semi_axes is None:
        return {"radius": p.radius}
    return {"shape": "ellipse", "semi_axes": list(p.semi_axes)}


def _hand_keys(hand: Hand) -> dict:
    """The ``[hand]`` keys of a :class:`Hand`; the extensions (offset, tip radius, joint limits) only when set."""
    out = _keys(HandSection, hand)
    if hand.object_offset == 0.0:
        del out["object_offset"]
    if hand.tip_radius == (0.0, 0.0):
        del out["tip_radius"]
    if hand.link_width == (0.0, 0.0):
        del out["link_width"]
    if hand.joint_limits_deg is not None:
        out["joint_limits_deg"] = [list(p) for p in hand.joint_limits_deg]
    if not hand.three_link:
        del out["posture_deg"]
    return out


def _normalised(cfg: GraspConfig, si: bool, f: float) -> dict:
    """The config's values in the thesis's normalised form (docs/model.md §2), before any is checked or used.

    Python floats overflow to inf and underflow to 0 quietly: :func:`_normalised_problems` checks these.
    """
    lim, r = cfg.limits, _reference_length(cfg)
    torque = None
    if lim.torque is not None:
        # normalised configs give τ'max = τmax/(a F_nom) directly; only SI torques are divided
        a = cfg.hand.palm_width if cfg.hand is not None else 1.0  # a torque limit needs a hand (cross-section rule)
        torque = tuple(t / (a * f) if si else t for t in lim.torque)  # one per joint of the hand
    return {
        "crush": None if lim.crush is None else _pair([c / f for c in lim.crush]),
        "torque": torque,
        "moment": cfg.load.moment / (r * f) if si else cfg.load.moment,
        "grasp_squeeze": None if cfg.grasp is None or cfg.grasp.squeeze is None else cfg.grasp.squeeze / f,
        "feasible_squeezes": tuple(s / f for s in cfg.feasible.squeeze),
        "optimize_squeeze_max": (max(cfg.feasible.squeeze) if cfg.optimize.squeeze_max is None
                                 else cfg.optimize.squeeze_max) / f,
    }


def _normalised_problems(cfg: GraspConfig, f: float, norm: dict) -> list[ConfigProblem]:
    """Values that the normalisation sends out of range, named by field."""
    out = []
    lim = cfg.limits
    checks: list[tuple[str, Sequence[float] | None, Sequence[float | None] | None, str, float]]
    # limits may be as large as any finite float (the rows are scaled by max(1, limit)): only
    # overflow to inf or underflow to 0 is refused; load-like values stay within NORMALISED_MAX
    checks = [("limits.crush", lim.crush, norm["crush"], "C'max = C/F_nom", math.inf),
              ("limits.torque", lim.torque, norm["torque"], "τ'max = τ/(a F_nom)", math.inf),
              ("feasible.squeeze", cfg.feasible.squeeze, norm["feasible_squeezes"], "λ' = λ/F_nom",
               NORMALISED_MAX)]
    if cfg.grasp is not None and cfg.grasp.squeeze is not None:
        checks.append(("grasp.squeeze", [cfg.grasp.squeeze], [norm["grasp_squeeze"]], "λ' = λ/F_nom",
                       NORMALISED_MAX))
    checks.append(("load.moment", [cfg.load.moment], [norm["moment"]], "M* = M/(r F_nom)", NORMALISED_MAX))
    if cfg.optimize.squeeze_max is not None:
        checks.append(("optimize.squeeze_max", [cfg.optimize.squeeze_max], [norm["optimize_squeeze_max"]],
                       "λ' = λ/F_nom", NORMALISED_MAX))
    for name, given, values, what, most in checks:
        if given is None:
            continue
        for x, y in zip(given, values or ()):
            if y is None or not (math.isfinite(y) and abs(y) <= most) or (x != 0 and y == 0):
                how = f" with F_nom = {f:.6g} N" if cfg.units.system == "si" else ""
                bound = "finite" if most == math.inf else f"at most {most:g}"
                out.append(ConfigProblem(name, f"{_fmt(x)} normalises to {what} = {y:.6g}{how}: "
                                               f"out of range ({bound} and not 0)"))
                break
    return out


def _in_base_units(cfg: GraspConfig) -> GraspConfig:
    """An SI config in mm or g, converted to m, kg, N·m (every other value as it is)."""
    u = cfg.units
    k_len = 1000.0 if u.length == "mm" else 1.0  # divided by: 33 / 1000 is the float nearest 0.033
    k_mass = 1000.0 if u.mass == "g" else 1.0
    if k_len == 1.0 and k_mass == 1.0:
        return cfg

    def length(v):
        return None if v is None else [x / k_len for x in v] if isinstance(v, list) else v / k_len

    o = cfg.object
    obj = o.model_copy(update={"radius": length(o.radius), "semi_axes": length(o.semi_axes),
                               "inertia": None if o.inertia is None else o.inertia / k_mass / k_len ** 2})
    hand = None
    if cfg.hand is not None:
        h = cfg.hand
        hand = h.model_copy(update={k: length(getattr(h, k)) for k in (  # the posture is an angle
            "palm_width", "object_height", "finger1", "finger2", "object_offset", "tip_radius", "link_width")})
    lim = cfg.limits.model_copy(update={"torque": length(cfg.limits.torque)})  # N·mm → N·m
    ld = cfg.load.model_copy(update={"moment": cfg.load.moment / k_len,
                                     "mass": None if cfg.load.mass is None else cfg.load.mass / k_mass})
    return cfg.model_copy(update={"object": obj, "hand": hand, "limits": lim, "load": ld,
                                  "units": u.model_copy(update={"length": "m", "mass": "kg"})})


#: A dense object (steel, 7850 kg/m³) as long as ten radii weighs 7850 π r² · 10 r ≈ 2.5e5 r³ kg.
_DENSE_KG_PER_R3 = 7850 * math.pi * 10


def _unit_warnings(given: GraspConfig, cfg: GraspConfig, f: float) -> tuple[ConfigProblem, ...]:
    """Values of an SI config that look like the wrong unit: a 30 m object, a 400 kg load in a 50 mm hand."""
    if given.units.system != "si":
        return ()
    out = []
    mm = given.units.length == "mm"
    unit = "mm" if mm else "m"
    r = _reference_length(cfg)  # in m
    sizes = [("object.radius", r) if given.object.radius is not None
             else ("object.semi_axes", max(cfg.object.semi_axes or (r,)))]  # the largest semi-axis, as written
    if cfg.hand is not None:
        sizes += [("hand.finger1", max(cfg.hand.finger1)), ("hand.finger2", max(cfg.hand.finger2)),
                  ("hand.palm_width", cfg.hand.palm_width)]
    field, big = max(sizes, key=lambda x: x[1])
    if not mm and big > 1.0:
        out.append(ConfigProblem(field, f"{big:g} m is a very large gripper; if the lengths are millimetres, "
                                        'set [units] length = "mm"'))
    elif mm and big < 1e-3:
        out.append(ConfigProblem(field, f"{big * 1e3:g} mm is a very small gripper; if the lengths are metres, "
                                        'leave out [units] length (or set it to "m")'))
    heavy = _DENSE_KG_PER_R3 * r ** 3
    kg = f / STANDARD_GRAVITY
    if kg > 10 * heavy:
        what = "load.mass" if given.load.mass is not None else "load.force"
        shown = (f"{given.load.mass:g} {given.units.mass or 'kg'}" if given.load.mass is not None
                 else f"{f:g} N ({kg:.3g} kg)")
        hint = ('; if it is in grams, set [units] mass = "g"' if given.load.mass is not None and
                given.units.mass != "g" else "")
        out.append(ConfigProblem(what, f"{shown} is more than ten times what a steel cylinder of radius "
                                       f"{r * (1e3 if mm else 1):g} {unit}, ten radii long, weighs "
                                       f"({heavy:.3g} kg){hint}"))
    return tuple(out)


def _resolve(given: GraspConfig, source: str) -> Spec:
    import dataclasses

    cfg = _in_base_units(given)
    spec = _resolve_base(cfg, source)
    return dataclasses.replace(spec, given=given.model_dump(exclude_none=True),
                               warnings=_unit_warnings(given, cfg, spec.force_scale or 1.0))


def _resolve_base(cfg: GraspConfig, source: str) -> Spec:
    si = cfg.units.system == "si"
    f = 1.0
    if si and cfg.load.force is not None:
        f = cfg.load.force
    elif si and cfg.load.mass is not None:  # the cross-section rules ensure one of them in SI
        f = cfg.load.mass * (cfg.load.gravity or STANDARD_GRAVITY)
    lo, hi = FORCE_RANGE_N
    if si and not (lo <= f <= hi):  # checked first: the normalisation divides by it
        if cfg.load.force is not None:
            field, given = "load.force", _fmt(cfg.load.force)
        else:
            g = cfg.load.gravity
            field, given = "load.mass", _fmt(cfg.load.mass) + ("" if g is None else f" × load.gravity = {_fmt(g)}")
        raise ConfigError(source, [ConfigProblem(
            field, f"gives F_nom = {f:.6g} N; allowed: {lo:g} N to {hi:g} N (got {given})")])
    norm = _normalised(cfg, si, f)
    problems = _normalised_problems(cfg, f, norm)
    if problems:
        raise ConfigError(source, problems)
    return _build_spec(cfg, source, si, f, norm)


def _links(values: Sequence[float]) -> tuple[float, ...]:
    """A finger's validated link lengths (2 or 3) as floats."""
    return tuple(float(v) for v in values)


def _pair(values: Sequence[float]) -> tuple[float, float]:
    a, b = values  # validated lists of two
    return (float(a), float(b))


def _reference_length(cfg: GraspConfig) -> float:
    """r: the circle's radius, or √(a_x a_y) of the ellipse (the cross-section rules ensure one is given)."""
    if cfg.object.semi_axes is not None:
        return Ellipse(_pair(cfg.object.semi_axes)).reference_length
    assert cfg.object.radius is not None
    return cfg.object.radius


def _build_spec(cfg: GraspConfig, source: str, si: bool, f: float, norm: dict) -> Spec:
    r = _reference_length(cfg)
    hand = None
    if cfg.hand is not None:
        h = cfg.hand
        hand = Hand(h.palm_width, h.object_height, _links(h.finger1), _links(h.finger2), h.tilt_deg, h.knuckles,
                    h.clearance, object_offset=0.0 if h.object_offset is None else float(h.object_offset),
                    tip_radius=(0.0, 0.0) if h.tip_radius is None else _pair(h.tip_radius),
                    joint_limits_deg=None if h.joint_limits_deg is None else tuple(_pair(p)
                                                                                    for p in h.joint_limits_deg),
                    posture_deg=(0.0, 0.0) if h.posture_deg is None else _pair(h.posture_deg),
                    link_width=(0.0, 0.0) if h.link_width is None else _pair(h.link_width))
    axes = None if cfg.object.semi_axes is None else _pair(cfg.object.semi_axes)
    problem = GraspProblem(r, _pair(cfg.limits.friction), norm["crush"], norm["torque"], hand, axes)
    inertia = cfg.object.inertia
    if inertia is None and axes is not None and si and cfg.load.mass is not None:
        inertia = cfg.load.mass * (axes[0] ** 2 + axes[1] ** 2) / 4.0  # a solid ellipse
    load = Load(cfg.load.angle_deg % 360.0, 1.0, norm["moment"])
    g = cfg.grasp
    return Spec(
        problem=problem, load=load,
        grasp_angle_deg=None if g is None else g.angle_deg,
        grasp_squeeze=norm["grasp_squeeze"],
        feasible_squeezes=norm["feasible_squeezes"],
        optimize_squeeze_max=norm["optimize_squeeze_max"],
        optimize_index=cfg.optimize.index,
        system=cfg.units.system, force_scale=f if si else None, source=source,
        mass_kg=cfg.load.mass if si else None,
        gravity=(cfg.load.gravity or STANDARD_GRAVITY) if si and cfg.load.mass is not None else None,
        inertia=inertia,
    )


# ------------------------------------------------------------ error messages
_SECTIONS = {name: fld.annotation for name, fld in GraspConfig.model_fields.items()}


def section_model(name: str):
    """The pydantic model of config section ``name`` (None for an unknown section)."""
    ann = _SECTIONS.get(name)
    for cand in getattr(ann, "__args__", (ann,)):
        if isinstance(cand, type) and issubclass(cand, BaseModel):
            return cand
    return None


_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    """A key as TOML writes it: bare when it can be, else quoted and escaped."""
    return k if _BARE.match(k) else json.dumps(k, ensure_ascii=True)


def _path(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + _key(str(part))
    return out


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown key{hint}; allowed: {', '.join(options)}"


_RANGE = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", "≥"), "less_than": ("lt", "<"),
          "less_than_equal": ("le", "≤")}


def _annotation(loc: Sequence[Any]) -> Any:
    """The annotation of the field at ``loc`` (section, key), or None."""
    model = section_model(str(loc[0])) if loc else None
    info = model.model_fields.get(str(loc[1])) if model is not None and len(loc) > 1 else None
    return None if info is None else info.rebuild_annotation()


def _parts(ann: Any) -> list[Any]:
    """``ann`` and, through unions and Annotated, every type and metadata object inside it."""
    out, todo = [], [ann]
    while todo:
        t = todo.pop()
        out.append(t)
        todo.extend(getattr(t, "__metadata__", ()))
        todo.extend(t.metadata if isinstance(t, FieldInfo) else get_args(t))
    return out


def _words(loc: Sequence[Any]) -> Words | None:
    """The :class:`Words` declared on the type of the field at ``loc``, if any."""
    return next((w for w in _parts(_annotation(loc)) if isinstance(w, Words)), None)


def _literal_options(loc: Sequence[Any]) -> list[Any]:
    return [x for t in _parts(_annotation(loc)) if get_origin(t) is Literal for x in get_args(t)]


def _message(err: dict, data: Any = None) -> tuple[str, str]:
    loc = list(err["loc"])
    typ, ctx, got = err["type"], err.get("ctx") or {}, err.get("input")
    words = _words(loc)
    if words is not None and "{n}" in words.allowed:  # a per-joint value: the hand's joints say how many
        hand = data.get("hand") if isinstance(data, dict) else None
        words = Words(_per_joint(words.allowed, _hand_joints(hand)), words.out_of_range)
    if words is not None and len(loc) > 2 and loc[2] in _TAGS:
        del loc[2]  # the shape pydantic took ("number" or "list"): the index that follows says it
    field = _path(loc)
    if typ == "grasp2f_cross":
        return ctx["field"], ctx["msg"]
    if typ == "grasp2f":
        return field, err["msg"]
    if typ == "extra_forbidden":
        if len(loc) == 1:
            return field, _suggest(str(loc[0]), list(_SECTIONS)).replace("unknown key", "unknown section")
        model = section_model(str(loc[0]))
        return field, _suggest(str(loc[-1]), list(model.model_fields) if model else [])
    if typ == "missing":
        return field, "required"
    if words is not None and words.allowed and typ in ("too_short", "too_long"):
        k = len(got) if isinstance(got, list) else 0
        return field, f"must be {words.allowed} (got a list of {k} item" + ("" if k == 1 else "s") + ")"
    if words is not None and words.allowed and typ == "list_type":
        return field, f"must be {words.allowed} (got {_fmt(got)})"
    if words is not None and words.out_of_range and typ in _RANGE:
        return field, f"{words.out_of_range} (got {_fmt(got)})"
    if typ in ("float_type", "float_parsing", "int_type", "int_parsing"):
        allowed = f"; allowed: {words.allowed}" if words is not None and words.allowed else ""
        return field, f"must be a number (got {_fmt(got)}){allowed}"
    if typ == "finite_number":
        return field, f"must be a finite number (got {_fmt(got)})"
    if typ in _RANGE:
        key, rel = _RANGE[typ]
        return field, f"must be {rel} {ctx[key]:g} (got {_fmt(got)})"
    if typ == "literal_error":
        options = [str(x) for x in _literal_options(loc)]
        close = difflib.get_close_matches(got, options, n=1, cutoff=0.6) if isinstance(got, str) else []
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        return field, f"must be one of {ctx.get('expected', '')} (got {_fmt(got)}){hint}"
    if typ in ("model_type", "model_attributes_type", "dict_type"):
        return field, f"must be a table [{field}] of keys (got {_fmt(got)})"
    if typ in ("bool_type", "bool_parsing"):
        return field, f"must be true or false (got {_fmt(got)})"
    if typ in ("string_type", "str_type"):
        return field, f"must be a string (got {_fmt(got)})"
    if typ == "list_type":
        return field, f"must be a list (got {_fmt(got)})"
    return field, f"{err.get('msg', 'invalid')} (got {_fmt(got)})"


def _length_first(errors: Sequence[Any], data: dict) -> list[dict]:
    """The errors, with those of the items of a list too short for its field replaced by that one.

    pydantic checks a list's minimum length only once its items are valid; a list of the wrong length
    is the first thing to tell (its items may be meant for other places), as a list too long already is.
    """
    out: list[dict] = []
    for err in map(dict, errors):
        loc = err["loc"]
        if (len(loc) > 3 and loc[2] in _TAGS) or (len(loc) > 2 and isinstance(loc[2], int)):
            short = [m.min_length for m in _parts(_annotation(loc)) if isinstance(m, MinLen)]
            raw = data.get(loc[0], {}).get(loc[1]) if isinstance(data.get(loc[0]), dict) else None
            if short and isinstance(raw, list) and len(raw) < max(short):
                err = {"type": "too_short", "loc": loc[:2], "input": raw}
        out.append(err)
    return out


def parse_config(data: Any, source: str = "<dict>") -> Spec:
    """Validate a parsed TOML document (a dict) and resolve it into a Spec.

    Raises
    ------
    ConfigError
        With one :class:`ConfigProblem` per problem found.
    """
    if not isinstance(data, dict):
        raise ConfigError(source, [ConfigProblem("", "a config must be a TOML table of sections")])
    try:
        cfg = GraspConfig.model_validate(data)
    except ValidationError as exc:
        problems, seen = [], set()
        for err in _length_first(exc.errors(include_url=False), data):
            field, msg = _message(err, data)
            if (field, msg) not in seen:
                seen.add((field, msg))
                problems.append(ConfigProblem(field, msg))
        for field, msg in _cross_problems(data):
            if (field, msg) not in seen:
                seen.add((field, msg))
                problems.append(ConfigProblem(field, msg))
        raise ConfigError(source, problems) from None
    return _resolve(cfg, source)


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def load_config(source: str | Path | dict, overrides: dict | None = None, *, stdin=None) -> Spec:
    """Load, validate and normalise a configuration.

    Parameters
    ----------
    source : str, Path or dict
        A TOML file path, ``"-"`` for stdin, or an already parsed dict.
    overrides : dict, optional
        Nested values applied on top of the file *before* validation (so
        command-line overrides are checked like file values), e.g.
        ``{"grasp": {"angle_deg": 120.0}}``.

    Returns
    -------
    Spec

    Raises
    ------
    ConfigError
    """
    if isinstance(source, dict):
        data, name = source, "<dict>"
    else:
        data, name = read_toml(source, stdin=stdin)
    if overrides:
        data = _merge(data, overrides)
    return parse_config(data, name)


def config_json_schema() -> dict:
    """JSON Schema of the config file, generated from :class:`GraspConfig`."""
    schema = GraspConfig.model_json_schema()
    schema["$schema"] = "http://json-schema.org/draft-07/schema#"
    return schema


def thesis_example() -> dict:
    """The thesis's worked example, Table 4.1, as a normalised config dict."""
    return {
        "units": {"system": "normalized"},
        "object": {"radius": 0.5},
        "hand": {"palm_width": 1.0, "object_height": 1.0, "tilt_deg": 0.0, "knuckles": "out",
                 "finger1": [1.0, 1.0], "finger2": [1.0, 1.0]},
        "limits": {"friction": 1.0, "crush": 1.5, "torque": 1.0},
        "load": {"angle_deg": 180.0, "moment": 0.0},
        "grasp": {"angle_deg": 135.0, "squeeze": 1.0},
        "feasible": {"squeeze": [0.0, 1.0, 5.0]},
    }


def si_example() -> dict:
    """An SI gripper: the thesis example scaled to a 40 mm can of 0.5 kg."""
    return {
        "units": {"system": "si"},
        "object": {"radius": 0.04},
        "hand": {"palm_width": 0.08, "object_height": 0.08, "tilt_deg": 0.0, "knuckles": "out",
                 "finger1": [0.08, 0.08], "finger2": [0.08, 0.08]},
        "limits": {"friction": 1.0, "crush": 7.35, "torque": 0.392},
        "load": {"mass": 0.5, "angle_deg": 180.0, "moment": 0.0},
        "grasp": {"angle_deg": 135.0, "squeeze": 4.9},
        "feasible": {"squeeze": [0.0, 4.9, 24.5]},
    }
