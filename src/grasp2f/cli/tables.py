"""One table model per result, rendered to rich (:mod:`.render_table`), CSV (:func:`csv_table`) and HTML (the report).

As sqlite-utils renders every output format from one stream of rows, every
table of grasp2f is built once, here, from the core's result object: a
:class:`Table` of :class:`Row` s of :class:`Cell` s, each number a
:class:`Num` that keeps its full-precision value, its unit and its place in
the command's JSON document.  The terminal, the CSV and the report only lay
these out; none of them formats a number or names a binding of its own, so
the same row reads the same everywhere.

Numbers are rounded for reading (3 decimals for angles, 6 significant digits
for ratios); the JSON output carries full precision.  An end of a reported
set is rounded toward the inside of the set (:func:`inward`), so that a
number read off a table and typed back (``evaluate --angle …``) is a point of
the set: the lower end 90.0000000001° shows as 90.001°, never 90.000°.
"""

from __future__ import annotations

__all__ = ["Num", "Cell", "Column", "Row", "Table", "Line", "Item",
           "inward", "deg", "val", "seconds", "compact", "phrase", "VERBS",
           "squeeze_text", "load_text",
           "feasible_tables", "tolerance_tables", "evaluate_tables", "squeeze_tables", "envelope_tables",
           "withstand_tables", "arc_text", "optimize_tables", "adaptive_tables", "motion_tables",
           "motion_speed_sentence",
           "heads", "line", "text_rows", "csv_fields", "csv_table", "CSV_LEAD", "NB"]

import json
import math
import re
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from functools import partial
from typing import NamedTuple, TypeAlias

from ..constraints import FAMILIES as _FAMILY_ORDER
from ..errors import printable
from ..names import zeta_names
from ..problem import JOINTS

# ------------------------------------------------------------------- model
NB = "\u00a0"
"""A space no line may break at (``t = 1.894 s``, ``3 N``): the terminal wraps only at other spaces and
prints it as a space; CSV and JSON hold a space, HTML the no-break space itself."""


class Num(NamedTuple):
    """One number of a table.

    ``text`` is what a person reads (rounded, toward the inside of a set at
    its ends), ``value`` the full-precision value (as the JSON has it:
    None or an infinity for an unbounded end), ``path`` its place in the
    table's JSON document (``key/index/...``; "" when the document does not
    hold it), ``unit`` shown after it; ``twin``: the same quantity in SI
    units, shown in brackets after the number before it: ``0.5 (2.45 N)``.
    """

    text: str
    value: float | None
    path: str = ""
    unit: str = ""
    twin: bool = False

    @property
    def shown(self) -> str:
        t = f"{self.text} {self.unit}" if self.unit else self.text
        return f"({t})" if self.twin else t

    @property
    def data_value(self) -> str:
        """The value as JSON text (null for an unbounded end)."""
        v = self.value
        return "null" if v is None or (isinstance(v, float) and not math.isfinite(v)) else json.dumps(v)


Style: TypeAlias = str
"""A cell's or a line part's meaning, which each renderer draws its own way: "" (plain), "name" (a row's
label), "strong", "ok", "bad", "all" (a row that sums up the others)."""


@dataclass(slots=True)
class Cell:
    """Numbers (a range cell pairs them: lo … hi) or text; ``bound``: the binding of its column's end."""

    nums: tuple[Num, ...] = ()
    text: str = ""
    style: Style = ""
    bound: str = ""
    range: bool = False

    @property
    def shown(self) -> str:
        """The cell as text: its numbers (SI twins in brackets), or its text."""
        if not self.nums:
            return self.text
        if self.range:
            prim = [n for n in self.nums if not n.twin]
            return "; ".join(f"{a.shown} … {b.shown}" for a, b in zip(prim[::2], prim[1::2]))
        return " ".join(n.shown for n in self.nums)


@dataclass(frozen=True, slots=True)
class Column:
    """A column: its heading, whether it holds numbers (right-aligned, never broken), and ``bound``: the
    heading of the bindings of its cells (the terminal and CSV give them a column of their own, the
    report a line under each number)."""

    head: str
    numeric: bool = False
    bound: str = ""
    style: Style = ""
    csv: str = ""  # the CSV's heading when the table's own is not unique among a command's tables ("F* from")


@dataclass(slots=True)
class Row:
    cells: list[Cell]
    style: Style = ""
    key: float | None = None  # the row's own value (θ of a squeeze sweep row): what a shorter view selects on


@dataclass(slots=True)
class Table:
    """A table of one result: ``id`` (unique per output), ``doc`` (the JSON document its paths are in)."""

    id: str
    doc: str
    title: str
    columns: list[Column]
    rows: list[Row] = field(default_factory=list)
    caption: str = ""
    keys: tuple[tuple[str, Num], ...] = ()  # what the title says of every row (λ' of a feasible table): CSV columns

    def add(self, *cells: Cell | str, style: Style = "", key: float | None = None) -> None:
        self.rows.append(Row([c if isinstance(c, Cell) else Cell(text=c) for c in cells], style, key))


@dataclass(frozen=True, slots=True)
class Line:
    """A line of text between tables (a heading, a verdict): ``(text, style)`` parts."""

    parts: tuple[tuple[str, Style], ...]

    @property
    def plain(self) -> str:
        return "".join(t for t, _ in self.parts)


Item: TypeAlias = Table | Line


def line(*parts: str | tuple[str, Style]) -> Line:
    return Line(tuple((p, "") if isinstance(p, str) else p for p in parts))


def heads(t: Table) -> list[str]:
    """The headings of the table's text columns (a column with bindings is followed by theirs)."""
    out: list[str] = []
    for c in t.columns:
        out.append(c.head)
        if c.bound:
            out.append(c.bound)
    return out


def text_rows(t: Table) -> Iterator[list[str]]:
    """Each row as the texts of :func:`heads`' columns: the one row stream the terminal and CSV lay out."""
    bound = [bool(c.bound) for c in t.columns]
    for r in t.rows:
        out: list[str] = []
        for c, b in zip(r.cells, bound):
            out.append(c.shown)
            if b:
                out.append(c.bound)
        yield out


CSV_LEAD = ("config", "table")
"""The first columns of the CSV: the config each row is of, and the id of its table (``evaluate --csv``:
``joints``, ``contacts``, ``torques``, ``margins``)."""


def _unit_of(n: Num) -> str:
    if n.unit:
        return n.unit
    return "°" if n.text.endswith("°") else ""


_UNITS = {"N", "N·m", "m", "s", "°", "× F_nom", "× r F_nom", "× a F_nom", "μ"}


def _paren(head: str) -> tuple[str, str, str]:
    """``"F* from (× F_nom; N)"`` → (``"F* from"``, ``"× F_nom"``, ``"N"``): the heading, its unit, its twin's
    (a bracket that names no unit, ``β (friction angle)``, is part of the heading)."""
    m = re.fullmatch(r"(.*?) \(([^()]*)\)", head)
    if not m:
        return head, "", ""
    a, _, b = m.group(2).partition("; ")
    if a not in _UNITS:
        return head, "", ""
    return m.group(1), a, b


def _with_unit(head: str, unit: str) -> str:
    return f"{head} ({unit})" if unit and unit not in head else head


def _csv_value(n: Num) -> str:
    """A number as CSV holds it: full precision (``repr``), ``inf``/``-inf`` for an unbounded end, else empty."""
    v = n.value
    if v is None:
        t = n.text.lstrip("(")
        return "inf" if t.startswith("∞") else "-inf" if t.startswith("-∞") else ""
    v = float(v)
    return "inf" if v == math.inf else "-inf" if v == -math.inf else "" if math.isnan(v) else repr(v)


def _csv_text(x: str) -> str:
    return x.replace(NB, " ")


_NUMBER = re.compile(r"[+-]?\d+(\.\d*)?([eE][+-]?\d+)?")


def csv_fields(t: Table) -> list[tuple[str, Callable[[Row], str]]]:
    """The CSV columns of one table: (header, value of a row); one number per cell, units in the headers.

    A column of numbers gives one CSV column per number of its cells (a range cell: ``lo``, ``hi``; an SI
    twin: its own column, ``F from (N)``); a column whose rows are in different units (``margin``: N for a
    friction row, N·m for a torque row) is followed by a ``unit`` column; a column's bindings follow it
    (``from θ bound by``); text in a column of numbers (``none``, ``unreachable``) is left out: the cell
    is empty.
    """
    out: list[tuple[str, Callable[[Row], str]]] = [(h, _const(_csv_value(n))) for h, n in t.keys]
    for j, c in enumerate(t.columns):
        cells = [r.cells[j] for r in t.rows if j < len(r.cells)]
        prim = max((sum(not n.twin for n in x.nums) for x in cells), default=0)
        twin = max((sum(n.twin for n in x.nums) for x in cells), default=0)
        head = c.csv or c.head
        base, u1, u2 = _paren(head)
        if prim == 0:  # a column of text (or numbers written as text: joint 1, 2, 4, 5)
            out.append((head, partial(_number_text if c.numeric else _plain_text, j)))
        else:
            ends = ["lo", "hi"] if prim == 2 and any(x.range for x in cells) else [str(k + 1) for k in range(prim)]
            for is_twin, count, given in ((False, prim, u1), (True, twin, u2)):
                units = {_unit_of(n) for x in cells for n in x.nums if n.twin == is_twin}
                mixed = len(units - {""}) > 1 or (len(units) > 1 and not given and not is_twin)
                unit = given or ("" if mixed else next(iter(units - {""}), ""))
                name0 = base.replace("'", "").replace("*", "") if is_twin else base
                for k in range(count):
                    name = name0 if count == 1 else f"{name0} {ends[k] if k < len(ends) else k + 1}"
                    name = f"{name} (SI)" if is_twin and mixed else _with_unit(name, unit)
                    out.append((name, partial(_nth, j, k, is_twin)))
                if count and mixed:
                    out.append((f"{name0}{' (SI)' if is_twin else ''} unit", partial(_unit_cell, j, is_twin)))
        if c.bound:
            out.append((f"{base} {c.bound}", partial(_bound_text, j)))
    return out


def _const(v: str) -> Callable[[Row], str]:
    return lambda r: v


def _number_text(j: int, r: Row) -> str:
    text = r.cells[j].text
    return text if _NUMBER.fullmatch(text) else ""


def _plain_text(j: int, r: Row) -> str:
    return _csv_text(r.cells[j].text)


def _bound_text(j: int, r: Row) -> str:
    return _csv_text(r.cells[j].bound)


def _unit_cell(j: int, twin: bool, r: Row) -> str:
    return next((_unit_of(n) for n in r.cells[j].nums if n.twin == twin), "")


def _nth(j: int, k: int, twin: bool, r: Row) -> str:
    cell = r.cells[j]
    nums = [n for n in cell.nums if n.twin == twin]
    if k < len(nums):
        return _csv_value(nums[k])
    if twin:  # an unbounded end has no twin: it is unbounded in newtons too
        prim = [n for n in cell.nums if not n.twin]
        if k < len(prim) and _csv_value(prim[k]) in ("inf", "-inf"):
            return _csv_value(prim[k])
    return ""


def csv_table(runs: Iterable[tuple[str, Iterable[Item]]]) -> Iterator[list[str]]:
    """The tables of every config of a run as one long CSV table: one header row, then every row.

    ``runs``: (config, items) per config.  The columns are :data:`CSV_LEAD`, then the union of every
    table's columns (:func:`csv_fields`) in order of first appearance; a row leaves the columns of other
    tables empty.  The lines between tables (headings, verdicts) are left out: they are in the JSON.
    """
    header: list[str] = list(CSV_LEAD)
    where: dict[str, int] = {}
    body: list[tuple[str, Table, list[tuple[str, Callable[[Row], str]]]]] = []
    for source, items in runs:
        for it in items:
            if not isinstance(it, Table):
                continue
            fields = csv_fields(it)
            for h, _ in fields:
                if h not in where:
                    where[h] = len(header)
                    header.append(h)
            body.append((source, it, fields))
    yield header
    for source, t, fields in body:
        for r in t.rows:
            row = [source, t.id] + [""] * (len(header) - 2)
            for h, get in fields:
                row[where[h]] = get(r)
            yield row


# -------------------------------------------------------------- formatting
def inward(v: float, spec: str, side: int, strict: bool = False) -> str:
    """``format(v, spec)``, moved one unit of its last digit toward the inside of a set if rounding left it.

    ``side`` +1: v is a lower end (the text must be ≥ v); −1: an upper end
    (≤ v); 0: nearest.  ``strict``: the text must lie strictly inside (a
    value converted to other units, whose text typed back converts back
    with a rounding of its own).
    """
    text = format(v, spec)
    if not side or not math.isfinite(v) or v == 0.0:  # 0 is 0 in every unit: typed back it is the end itself
        return text
    if spec.endswith("g"):  # the last significant digit, trailing zeros included: .6g of 0.5 is 5.00000e-01
        digits = Decimal(format(v, f".{int(spec.lstrip('+.')[:-1]) - 1}e"))
    else:
        digits = Decimal(text)
    exact = Decimal(v)
    outside = (digits < exact or (strict and digits == exact)) if side > 0 else \
        (digits > exact or (strict and digits == exact))
    if not outside:
        return text
    unit = Decimal(1).scaleb(digits.as_tuple().exponent)  # type: ignore[arg-type]
    return format(digits + unit if side > 0 else digits - unit, spec)


def deg(v: float, side: int = 0) -> str:
    """An angle in degrees, 3 decimals (``side``: as in :func:`inward`)."""
    return f"{inward(v, '.3f', side)}°"


def val(v: float, side: int = 0, strict: bool = False) -> str:
    """A ratio or a value in SI units, 6 significant digits; ∞ for an unbounded end."""
    if math.isinf(v):
        return "∞" if v > 0 else "-∞"
    return inward(v, ".6g", side, strict)


def seconds(v: float | None) -> str:
    """A time along a move: ``0.42 s`` (— when there is none)."""
    return "—" if v is None else f"{v:.6g} s"


_NUMBERED = re.compile(r"^(.*?) (contact|joint|finger) (\d+)(.*)$")


def compact(names: Iterable[str], empty: str = "") -> str:
    """Bindings, compressed: ("torque joint 1", "torque joint 4") → "torque joints 1, 4",
    ("clearance finger 1 distal link", "clearance finger 2 distal link") → "clearance fingers 1, 2 distal links";
    ``empty`` when there are none (the end of the domain)."""
    groups: dict[tuple[str, str, str], list[str]] = {}
    for name in names:
        m = _NUMBERED.match(name)
        key = (m.group(1), m.group(2), m.group(4)) if m else (name, "", "")
        groups.setdefault(key, []).append(m.group(3) if m else "")
    if not groups:
        return empty
    out: list[str] = []
    for (head, what, tail), nums in groups.items():
        if not what:
            out.append(head)
        elif len(nums) > 1:
            tail = tail + "s" if tail.endswith(" link") else tail
            out.append(f"{head} {what}s {', '.join(sorted(nums, key=int))}{tail}")
        else:
            out.append(f"{head} {what} {nums[0]}{tail}")
    return "; ".join(out)


#: What happens when a constraint of each family binds: (one, several).
VERBS = {"friction": ("slips", "slip"), "unisense": ("lifts off", "lift off"),
         "crush": ("reaches its crush limit", "reach their crush limits"),
         "torque": ("saturates", "saturate"), "reach": ("runs out of reach", "run out of reach"),
         "clearance": ("collides", "collide")}


def phrase(names: Sequence[str]) -> str:
    """Bindings with what happens there: "friction contact 2 slips", "crush contacts 1, 2 reach their …"."""
    if not names:
        return "nothing binds"
    groups: dict[str, list[str]] = {}
    for n in names:
        groups.setdefault(n.split(" ", 1)[0], []).append(n)
    return " and ".join(f"{compact(ns)} {VERBS.get(fam, ('binds', 'bind'))[len(ns) > 1]}"
                        for fam, ns in groups.items())


def squeeze_text(spec, lam: float) -> str:
    """``λ' = 1`` (normalised) or ``λ = 3 N`` (SI), the one spelling of a squeeze in every heading."""
    return f"λ = {val(spec.force_N(lam))} N" if spec.is_si else f"λ' = {lam:g}"


def load_text(spec, alpha: float, force: float, moment: float) -> str:
    """The load in a heading: α, then F and M in N and N·m (SI) or F*, M* (normalised)."""
    if spec.is_si:
        return f"α = {alpha:g}°, F = {val(spec.force_N(force))} N, M = {val(spec.moment_Nm(moment))} N·m"
    return f"α = {alpha:g}°, F* = {force:g}, M* = {moment:g}"


def _json(v: float | None) -> float | None:
    """The value as the JSON document holds it (an infinity is null)."""
    return None if v is None or not math.isfinite(v) else v


def _join(base: str, key: str | int) -> str:
    return f"{base}/{key}" if base else str(key)


def _force_nums(spec, v: float, path: str = "", si_path: str = "", side: int = 0,
                value_side: int | None = None) -> tuple[Num, ...]:
    """F* (λ', C') and, in an SI config, its newtons as a twin: ``1.2 (5.88 N)``.

    ``side``: of the text, as in :func:`inward`; ``value_side``: of the twin's value, as its document
    converts it (default ``side``)."""
    first = Num(val(v, side), _json(v), path)
    if not spec.is_si or not math.isfinite(v):
        return (first,)
    vs = side if value_side is None else value_side
    return first, Num(val(spec.force_N(v), side, True), _json(spec.force_N(v, vs)), si_path, "N", True)


def _moment_nums(spec, v: float, path: str = "", si_path: str = "", side: int = 0) -> tuple[Num, ...]:
    """M* and, in an SI config, its N·m as a twin."""
    first = Num(val(v, side), _json(v), path)
    if not spec.is_si or not math.isfinite(v):
        return (first,)
    return first, Num(val(spec.moment_Nm(v), side, True), _json(spec.moment_Nm(v, side)), si_path, "N·m", True)


def _range_columns(unit: str, csv: str = "") -> list[Column]:
    """constraint, from, to; ``csv``: the variable the CSV names in its headings (``F* from``)."""
    return [Column("constraint", style="name"),
            Column(f"from {unit}".rstrip(), True, "bound by", csv=f"{csv} from (°)" if csv == "α" else
                   f"{csv} from" if csv else ""),
            Column(f"to {unit}".rstrip(), True, "bound by", csv=f"{csv} to (°)" if csv == "α" else
                   f"{csv} to" if csv else "")]


def _set_rows(t: Table, label: str, s, fmt, lo_dom: str, hi_dom: str, path: str, style: Style = "",
              twin=None) -> None:
    """The rows of one interval set: ``path`` its ``[[lo, hi], ...]`` in the document; ``twin(v, side, path)``
    the SI twin of an end (its path: ``twin``'s own)."""
    if s.is_empty:
        t.add(Cell(text=label, style="name"), Cell(text="none", style="bad"), Cell(), style=style)
        return
    for n, iv in enumerate(s):
        a, b = int(bool(iv.lo_binding)), -int(bool(iv.hi_binding))  # a domain end is no point: nearest
        lo = (Num(fmt(iv.lo, a), _json(iv.lo), f"{path}/{n}/0"),) + (twin(iv.lo, a, n, 0) if twin else ())
        hi = (Num(fmt(iv.hi, b), _json(iv.hi), f"{path}/{n}/1"),) + (twin(iv.hi, b, n, 1) if twin else ())
        t.add(Cell(text=label if n == 0 else "", style="name"), Cell(lo, bound=compact(iv.lo_binding, lo_dom)),
              Cell(hi, bound=compact(iv.hi_binding, hi_dom)), style=style)


# ------------------------------------------------------------------ tables
def feasible_tables(spec, results) -> list[Item]:
    """One table per squeeze: the feasible θ-ranges, then each family."""
    out: list[Item] = []
    load = results[0].load if results else spec.load
    for k, r in enumerate(results):
        title = (f"Feasible grasp angles θ, {squeeze_text(spec, r.squeeze)} — load "
                 f"{load_text(spec, load.angle_deg, load.force, load.moment)}")
        t = Table(f"feasible-{k}", "feasible", title, _range_columns("θ"),
                  keys=(("λ'", Num(val(r.squeeze), r.squeeze, f"results/{k}/squeeze")),)
                  + ((("λ (N)", Num(val(spec.force_N(r.squeeze)), spec.force_N(r.squeeze), f"results/{k}/squeeze_N")),)
                     if spec.is_si else ()))
        _set_rows(t, "ALL", r.feasible, deg, "θ → 0°", "θ → 180°", f"results/{k}/feasible_deg", style="all")
        for fam in _FAMILY_ORDER:
            if fam in r.families:
                _set_rows(t, fam, r.families[fam], deg, "θ → 0°", "θ → 180°", f"results/{k}/constraints/{fam}")
        out.append(t)
    return out


def _si_twin(spec, var: str, base: str):
    """The SI twin of an end of a tolerance band (``base``: the path of the band's SI list, "" for none)."""
    if not spec.is_si or var == "alpha":
        return None
    conv, unit = (spec.force_N, "N") if var == "force" else (spec.moment_Nm, "N·m")

    def twin(v: float, side: int, n: int, j: int) -> tuple[Num, ...]:
        return (Num(val(conv(v), side, True), _json(conv(v, 1 if j == 0 else -1)), f"{base}/{n}/{j}" if base else "",
                    unit, True),)

    return twin


def tolerance_tables(spec, res, doc: str = "tolerance", base: str = "") -> list[Item]:
    """A heading line and one table per load variable."""
    out: list[Item] = []
    head = (f"Grasp θ = {res.angle_deg:g}°, {squeeze_text(spec, res.squeeze)}; nominal load "
            f"{load_text(spec, res.load.angle_deg, res.load.force, res.load.moment)}")
    if not res.reachable:
        head += " — a finger cannot reach its contact: no load is tolerable"
    elif not res.clear:
        head += (" — the hand cannot take this pose (" + ", ".join(v for v in res.violated if v.startswith("clearance"))
                 + "): no load is tolerable")
    elif res.violated:
        head += " — fails at the nominal load: " + ", ".join(res.violated)
    out.append(line((head, "strong")))
    specs = (("alpha", "Load direction α (degrees, absolute)", deg, "α = 0°", "α = 360°", "band_deg", ""),
             ("force", "Load magnitude F* = F/F_nom", val, "F* = 0", "unbounded", "band", "band_N"),
             ("moment", "Load moment M* = M/(r F_nom)", val, "unbounded", "unbounded", "band", "band_Nm"))
    for var, title, fmt, lo_dom, hi_dom, key, si_key in specs:
        b = getattr(res, var)
        if b is None:
            continue
        t = Table(f"tolerance-{var}", doc, title,
                  _range_columns("", {"alpha": "α", "force": "F*", "moment": "M*"}[var]))
        if var == "alpha":
            d = b.deviation
            t.caption = ("the nominal direction itself fails" if d is None else "every direction holds"
                         if d.width >= 360 else
                         f"around the nominal α = {b.nominal:g}°: {inward(d.lo, '+.3f', 1)}° … "
                         f"{inward(d.hi, '+.3f', -1)}°")
        _set_rows(t, "ALL", b.band, fmt, lo_dom, hi_dom, _join(base, f"{var}/{key}"), style="all",
                  twin=_si_twin(spec, var, _join(base, f"{var}/{si_key}")))
        for fam in _FAMILY_ORDER:
            if fam in b.families:
                _set_rows(t, fam, b.families[fam], fmt, lo_dom, hi_dom, _join(base, f"{var}/constraints/{fam}"),
                          twin=_si_twin(spec, var, ""))
        out.append(t)
    return out


_MARGIN_UNIT = {"unisense": "N", "friction": "N", "crush": "N", "torque": "N·m"}


def _margin_cell(spec, name: str, m: float, path: str = "") -> Cell:
    """A constraint's margin; in an SI config a force row's also in N, a torque row's in N·m (geometry: as is)."""
    if not math.isfinite(m):
        return Cell(text="undefined")
    first = Num(val(m), m, _join(path, "margin") if path else "")
    unit = _MARGIN_UNIT.get(name.split(" ")[0]) if spec.is_si else None
    if unit == "N":
        return Cell((first, Num(val(spec.force_N(m)), spec.force_N(m), _join(path, "margin_N") if path else "",
                                "N", True)))
    if unit == "N·m":
        return Cell((first, Num(val(spec.torque_Nm(m)), spec.torque_Nm(m), _join(path, "margin_Nm") if path else "",
                                "N·m", True)))
    if name.startswith("joint_limits"):  # joint-limit margins are angles
        return Cell((first._replace(text=first.text + "°"),))
    if spec.is_si and name.split(" ")[0] in ("reach", "clearance"):  # lengths, in metres
        return Cell((first._replace(unit="m"),))
    return Cell((first,))


def _yes(ok: bool) -> Cell:
    return Cell(text="yes", style="ok") if ok else Cell(text="NO", style="bad")


def evaluate_tables(spec, ev, problem, quality=None) -> list[Item]:
    """Joint angles, contact forces, torques and every margin of one grasp."""
    out: list[Item] = []
    holds = bool(ev.holds)
    out.append(line((f"Grasp θ = {float(ev.angle_deg):g}°, {squeeze_text(spec, float(ev.squeeze))} under "
                     f"{load_text(spec, float(ev.load_angle_deg), float(ev.force), float(ev.moment))}: ", "strong"),
                    ("holds" if holds else "FAILS", "ok" if holds else "bad")))
    if ev.joints_deg is not None:
        joints = problem.hand.joints if problem.hand is not None else JOINTS
        zetas = zeta_names(joints)
        t = Table("joints", "evaluate", "Finger pose (inverse kinematics)",
                  [Column("joint", True), Column("φ", True),
                   Column(f"ζ = φ - ψ (link: {', '.join('ζ' + z for z in zetas)})", True)])
        for n, (j, phi, z) in enumerate(zip(joints, ev.joints_deg, ev.zeta_deg)):
            t.add(str(j), Cell((Num(deg(phi), phi, f"joints_deg/phi{j}"),)) if math.isfinite(phi) else "unreachable",
                  Cell((Num(deg(z), z, f"zeta_deg/zeta{zetas[n]}"),))
                  if math.isfinite(z) else "unreachable")
        out.append(t)
    si = spec.is_si
    unit = "N" if si else "× F_nom"
    c = "C" if si else "C'"
    t = Table("contacts", "evaluate", "Contact forces" + (" (N)" if si else " (normalised by F_nom)"),
              [Column("contact", True), Column(f"{c}n ({unit})", True), Column(f"{c}t ({unit})", True),
               Column("β (friction angle)", True), Column("±arctan μ", True)])
    for i in range(2):
        cells = []
        for k, key in ((2 * i, "normal"), (2 * i + 1, "tangential")):
            v = float(ev.forces[k])
            cells.append(Cell((Num(val(spec.force_N(v)), spec.force_N(v), f"contacts/{i}/{key}_N") if si else
                               Num(val(v), _json(v), f"contacts/{i}/{key}"),)))
        mu = math.degrees(math.atan(problem.friction[i]))
        t.add(str(i + 1), *cells,
              Cell((Num(deg(ev.friction_angles_deg[i]), _json(ev.friction_angles_deg[i]),
                        f"contacts/{i}/friction_angle_deg"),)),
              Cell((Num(deg(mu), mu, f"contacts/{i}/friction_limit_deg"),)))
    out.append(t)
    if ev.torques is not None:
        t = Table("torques", "evaluate", "Joint torques" + (" (N·m)" if si else " τ' = τ/(a F_nom)"),
                  [Column("joint", True), Column("τ (N·m)" if si else "τ'", True),
                   Column("limit τmax (N·m)" if si else "limit τ'max", True)])
        for n, (j, v) in enumerate(zip(problem.hand.joints if problem.hand is not None else JOINTS, ev.torques)):
            lim: Cell | str = "none"
            if problem.torque is not None:
                lv = spec.torque_Nm(problem.torque[n]) if si else problem.torque[n]
                lim = Cell((Num(val(lv), lv),))
            if not math.isfinite(v):
                t.add(str(j), "unreachable", lim)
            else:
                t.add(str(j), Cell((Num(val(spec.torque_Nm(v)), spec.torque_Nm(v), f"torques_Nm/joint{j}") if si
                                    else Num(val(v), v, f"torques/joint{j}"),)), lim)
        out.append(t)
    if quality is not None:
        out.append(line(f"Quality: force closure {'yes' if quality.force_closure else 'no'}, "
                        f"ε (L1) = {val(quality.epsilon_l1)}, "
                        f"disturbance radius = {val(quality.disturbance_radius)} ({quality.disturbance_binding})"))
        # rounded up: every μ at least this closes the grasp; the least positive float (θ = 90°) is "any μ > 0"
        mu_text = "> 0" if quality.least_friction_closure <= 5e-324 else f"≥ {val(quality.least_friction_closure, 1)}"
        out.append(line(f"Other metrics: ε (L∞) = {val(quality.epsilon_linf)}, GWS volume = "
                        f"{val(quality.gws_volume)}, least singular value = {val(quality.min_singular)}, isotropy = "
                        f"{val(quality.grasp_isotropy)}, force closure needs μ {mu_text} (wrenches (f_x, f_y, m/r), "
                        "unit contact force)"))
    t = Table("margins", "evaluate", "Constraint margins (≥ 0 holds)",
              [Column("constraint", style="name"), Column("margin", True), Column("holds")])
    for i, (name, m) in enumerate(zip(ev.names, ev.margins.tolist())):
        t.add(Cell(text=name, style="name"), _margin_cell(spec, name, m, f"constraints/{i}"),
              _yes(math.isfinite(m) and m >= 0))
    out.append(t)
    return out


_LAM0 = "λ' ≥ 0"


def _squeeze_nums(spec, v: float | None, side: int, path: str, si_path: str) -> tuple[Num, ...] | str:
    if v is None:
        return "—"
    return _force_nums(spec, v, path, si_path, side)


def _cell_of(x: tuple[Num, ...] | str, bound: str = "") -> Cell:
    return Cell(text=x, bound=bound) if isinstance(x, str) else Cell(x, bound=bound)


def squeeze_tables(spec, items, sweep: bool, table: bool = False) -> list[Item]:
    """The feasible squeeze interval at one angle (a line; ``table``: a one-row table), or per angle of a sweep."""
    load = items[0].load if items else spec.load
    if not sweep and not table:
        si = items[0]
        if not si.holds:
            return [line((f"θ = {si.angle_deg:g}°: no squeeze holds — conflicting: {', '.join(si.conflict)}", "bad"))]
        lo, hi = _squeeze_nums(spec, si.lo, 1, "", ""), _squeeze_nums(spec, si.hi, -1, "", "")
        lo_why = compact(si.lo_binding, _LAM0)
        hi_why = compact(si.hi_binding, 'unbounded' if math.isinf(si.hi) else 'squeeze max')
        if spec.is_si:  # newtons first, the ratio after them
            assert si.lo is not None
            assert si.hi is not None
            lo_t, hi_t = (f"{_motion_sq(spec, v, side)} (λ' = {val(v, side)}; {why})"
                          for v, side, why in ((si.lo, 1, lo_why), (si.hi, -1, hi_why)))
            return [line(f"θ = {si.angle_deg:g}° under α = {load.angle_deg:g}°, "
                         f"M = {val(spec.moment_Nm(load.moment))} N·m: squeeze λ at least {lo_t}, at most {hi_t}")]
        return [line(f"θ = {si.angle_deg:g}° under α = {load.angle_deg:g}°, M* = {load.moment:g}: squeeze λ' "
                     f"at least {_cell_of(lo).shown} ({lo_why}), at most {_cell_of(hi).shown} ({hi_why})")]
    unit = "× F_nom; N" if spec.is_si else "× F_nom"
    moment = f"M = {val(spec.moment_Nm(load.moment))} N·m" if spec.is_si else f"M* = {load.moment:g}"
    t = Table("squeeze", "squeeze", f"Feasible squeeze λ' by grasp angle — load α = {load.angle_deg:g}°, "
              f"{moment}", [Column("θ", True), Column(f"λ' min ({unit})", True, "bound by"),
                                        Column(f"λ' max ({unit})", True, "bound by")])
    for i, si in enumerate(items):
        p = f"sweep/{i}/" if sweep else ""
        th = Cell((Num(deg(si.angle_deg), si.angle_deg, f"{p}angle_deg"),))
        if si.holds:
            lo = _squeeze_nums(spec, si.lo, 1, f"{p}interval/0", f"{p}interval_N/0")
            hi = _squeeze_nums(spec, si.hi, -1, f"{p}interval/1", f"{p}interval_N/1")
            t.rows.append(Row([th, _cell_of(lo, compact(si.lo_binding, _LAM0)),
                               _cell_of(hi, compact(si.hi_binding, "unbounded" if math.isinf(si.hi)
                                                    else "squeeze max"))], key=si.angle_deg))
        else:
            t.rows.append(Row([th, Cell(text="none", style="bad", bound="conflict: " + compact(si.conflict)),
                               Cell()], key=si.angle_deg))
    return [t]


def envelope_tables(spec, angle_deg, squeeze, directions) -> list[Item]:
    """The tolerable F* band for each load direction α."""
    unit = " (× F_nom; N)" if spec.is_si else " (× F_nom)"
    t = Table("envelope", "envelope", f"Load capacity envelope of θ = {angle_deg:g}°, "
              f"{squeeze_text(spec, squeeze)}: tolerable F* by direction α",
              [Column("α", True), Column("F* from" + unit, True, "bound by"), Column("F* to" + unit, True, "bound by")])
    for i, (alpha, band) in enumerate(directions):
        a = Cell((Num(deg(alpha), alpha, f"directions/{i}/angle_deg"),))
        if band.is_empty:
            t.add(a, Cell(text="none", style="bad"), Cell())
        for n, iv in enumerate(band):
            p = f"directions/{i}/force_band"
            lo = _force_nums(spec, iv.lo, f"{p}/{n}/0", f"{p}_N/{n}/0", int(bool(iv.lo_binding)), 1)
            hi = _force_nums(spec, iv.hi, f"{p}/{n}/1", f"{p}_N/{n}/1", -int(bool(iv.hi_binding)), -1)
            t.add(a if n == 0 else Cell(), Cell(lo, bound=compact(iv.lo_binding, "F* = 0")),
                  Cell(hi, bound=compact(iv.hi_binding, "unbounded")))
    return [t]


def arc_text(alpha) -> str:
    """A box's α arc (lo, hi ≥ lo, degrees) as the user means it: 400:410 is [40°, 50°], -10:10 and 350:10 pass
    through 0°."""
    lo, hi = alpha
    width = hi - lo
    lo = lo % 360.0
    hi = lo + width
    return f"[{lo:g}°, {hi - 360:g}°] (through 0°)" if hi > 360 and width < 360 else f"[{lo:g}°, {hi:g}°]"


def box_text(spec, force, moment) -> str:
    """A box's F* and M* ranges; in an SI config in the units the box was given in (N, N·m), the ratios after."""
    if spec.is_si:
        (f0, f1), (m0, m1) = [val(spec.force_N(v)) for v in force], [val(spec.moment_Nm(v)) for v in moment]
        return (f"F ∈ [{f0} N, {f1} N] (F* ∈ [{val(force[0])}, {val(force[1])}]), "
                f"M ∈ [{m0} N·m, {m1} N·m] (M* ∈ [{val(moment[0])}, {val(moment[1])}])")
    return f"F* ∈ [{val(force[0])}, {val(force[1])}], M* ∈ [{val(moment[0])}, {val(moment[1])}]"


def withstand_tables(spec, res) -> list[Item]:
    """The verdict over a box of loads and the worst case of each constraint."""
    head = (f"θ = {res.angle_deg:g}°, {squeeze_text(spec, res.squeeze)} over α ∈ {arc_text(res.alpha)}, "
            f"{box_text(spec, res.force, res.moment)}: ")
    out: list[Item] = [line((head, "strong"), ("HOLDS for every load", "ok") if res.holds else ("FAILS", "bad"))]
    if res.unreachable:
        out.append(line(("the hand cannot take this pose: " + ", ".join(res.unreachable), "bad")))
        return out
    t = Table("withstand", "withstand", "Worst case of each constraint over the box",
              [Column("constraint"), Column("min margin", True), Column("at α", True),
               Column("F* (× F_nom" + ("; N)" if spec.is_si else ")"), True),
               Column("M* (× r F_nom" + ("; N·m)" if spec.is_si else ")"), True)])
    for i, r in sorted(enumerate(res.rows), key=lambda ir: ir[1].margin):
        p = f"constraints/{i}"
        t.add(r.name, Cell((Num(val(r.margin), _json(r.margin), f"{p}/margin"),), style="bad" if r.margin < 0 else ""),
              Cell((Num(deg(r.angle_deg), r.angle_deg, f"{p}/angle_deg"),)),
              Cell(_force_nums(spec, r.force, f"{p}/force", f"{p}/force_N")),
              Cell(_moment_nums(spec, r.moment, f"{p}/moment", f"{p}/moment_Nm")))
    out.append(t)
    return out


def optimize_tables(spec, res) -> list[Item]:
    """The best grasp and the runner-up local optima."""
    most = (f"λ ≤ {val(spec.force_N(res.squeeze_max))} N, λ' ≤ {res.squeeze_max:g}" if spec.is_si
            else f"λ' ≤ {res.squeeze_max:g}")
    if res.best is None:
        return [line((f"no grasp holds for any θ with {most}", "bad"))]
    t = Table("optimize", "optimize", f"Best grasps by {res.index} ({most})",
              [Column("", csv="grasp"), Column("θ", True), Column("λ'", True), Column(res.index, True),
               Column("active constraints")],
              caption="active constraints: those that bound the index at that grasp — for the disturbance "
              "radius the rows nearest the nominal load (the largest load change withstood reaches them first) and "
              "any at zero margin; for a band, those at its two ends (none: nothing bounds it)")
    for n, o in enumerate([res.best] + list(res.others)):
        p = "best" if n == 0 else f"others/{n - 1}"
        s_th, s_lam = _holding_rounding(spec, o.angle_deg, o.squeeze)
        t.add("best" if n == 0 else f"local {n}",
              Cell((Num(deg(o.angle_deg, s_th), o.angle_deg, f"{p}/angle_deg"),)),
              Cell(_force_nums(spec, o.squeeze, f"{p}/squeeze", f"{p}/squeeze_N", s_lam, 0)),
              Cell(_force_nums(spec, o.value, f"{p}/value", f"{p}/value_N") if res.index == "force_band" else
                   _moment_nums(spec, o.value, f"{p}/value", f"{p}/value_Nm") if res.index == "moment_band" else
                   (Num(val(o.value), _json(o.value), f"{p}/value"),)), compact(o.active, "none"),
              style="all" if n == 0 else "")
    if res.posture_deg is not None:
        g = res.posture_deg[0]
        hand = spec.problem.hand
        three = [i for i, f in ((1, hand.finger1), (2, hand.finger2)) if len(f) == 3] if hand is not None else []
        who = "both fingers, mirrored" if len(three) == 2 else f"finger {three[0]}" if three else "no finger"
        return [line(f"Posture chosen: γ = {deg(g)} ({who}: the distal link at γ from the inward "
                     "contact normal)"), t]
    return [t]


def _holding_rounding(spec, angle_deg: float, squeeze: float) -> tuple[int, int]:
    """The rounding sides (as in :func:`inward`) of θ and λ' under which the grasp as shown still holds.

    An optimum often sits at the end of a family's θ-set (the clearance ends where the force band is
    widest): rounded to the nearest, its θ can fall outside, and the grasp a user types back fails.  The
    nearest rounding is kept where it holds, else the first of the others that holds under the nominal
    load (evaluate's verdict on the shown numbers; with SI configs the shown newtons too); nearest if none.
    """
    from ..evaluate import evaluate

    ld = spec.load
    for s_th in (0, -1, 1):
        for s_lam in (0, -1, 1):
            th = float(inward(angle_deg, ".3f", s_th))
            lams = [float(val(squeeze, s_lam))]
            if spec.is_si and math.isfinite(squeeze):
                lams.append(float(val(spec.force_N(squeeze), s_lam, True)) / spec.force_scale)  # typed back in N
            if not 0.0 < th < 180.0 or min(lams) < 0.0:
                continue
            if all(bool(evaluate(spec.problem, th, lam, ld.angle_deg, ld.force, ld.moment).holds) for lam in lams):
                return s_th, s_lam
    return 0, 0


def adaptive_tables(spec, bands, squeeze_max) -> list[Item]:
    """The bands when the squeeze may be re-chosen for each load (SI: band ends and squeezes also in N, N·m)."""
    si = spec.is_si
    lim = "unbounded" if math.isinf(squeeze_max) else (
        f"λ ≤ {val(spec.force_N(squeeze_max))} N" if si else f"≤ {squeeze_max:g}")
    lam = "λ (N)" if si else "λ'"
    t = Table("adaptive", "tolerance", f"Adaptive squeeze ({lam.split(' ')[0]} re-chosen per load, {lim}): "
              "tolerable bands",
              [Column("variable"), Column("from", True, "bound by", csv="adaptive from"),
               Column("to", True, "bound by", csv="adaptive to"),
               Column(f"{lam} needed at from", True), Column(f"{lam} needed at to", True)])
    for var, b in bands.items():
        fmt = deg if var == "alpha" else val
        need = {x: (lo, hi) for x, lo, hi in b.end_squeeze}
        p = f"adaptive/{var}/{'band_deg' if var == 'alpha' else 'band'}"

        def at(x, need=need) -> Cell:
            if x not in need:
                return Cell()
            lo, hi = need[x]
            if lo is None:
                return Cell(text="none")
            if si:
                lo_n, hi_n = spec.force_N(lo, 1), spec.force_N(hi, -1)
                shown = val(lo_n, 1, True), val(hi_n, -1, True)
                if float(shown[0]) > float(shown[1]):  # narrower than 6 digits: one value, not a crossed range
                    return Cell((Num(f"{val(spec.force_N(lo), 0, True)} N", lo_n),))
                return Cell((Num(f"{shown[0]} N", lo_n), Num(f"{shown[1]} N", hi_n)), range=True)
            shown = val(lo, 1), val(hi, -1)
            if float(shown[0]) > float(shown[1]):  # rounded inward, the ends would cross: the one value
                return Cell((Num(val(lo), lo),))
            return Cell((Num(shown[0], lo), Num(shown[1], hi)), range=True)

        def end(v: float, side: int, path: str, var=var, fmt=fmt) -> tuple[Num, ...]:
            if var == "force":
                return _force_nums(spec, v, path, "", side)
            if var == "moment":
                return _moment_nums(spec, v, path, "", side)
            return (Num(fmt(v, side), _json(v), path),)

        if b.band.is_empty:
            t.add(var, Cell(text="none", style="bad"), Cell(), Cell(), Cell())
        for n, iv in enumerate(b.band):
            t.add(var if n == 0 else "",
                  Cell(end(iv.lo, int(bool(iv.lo_binding)), f"{p}/{n}/0"), bound=compact(iv.lo_binding, "domain")),
                  Cell(end(iv.hi, -int(bool(iv.hi_binding)), f"{p}/{n}/1"), bound=compact(iv.hi_binding, "domain")),
                  at(iv.lo), at(iv.hi))
    return [t]


# ------------------------------------------------------------------ motion
def _verb(name: str) -> str:
    return VERBS.get(name.split(" ")[0], ("fails", "fail"))[0]


def _motion_sq(spec, v, side: int = 0) -> str:
    if math.isinf(v):
        return "unbounded"
    return f"{val(spec.force_N(v), side, True)} N" if spec.is_si else val(v, side)


def motion_speed_sentence(res) -> str:
    """"this move could run 1.23× faster before friction contact 1 slips at t = 0.42 s"."""
    if not res.static_holds:
        t, names = res.static_failure
        why = ", ".join(names) or "a constraint"
        return (f"even run slowly the grasp fails ({why} at t = {seconds(t)} with the inertial loads removed): "
                "no speed-up, speed factor 0")
    if res.accel_scale is None:
        return "no constraint limits the speed: the grasp holds however fast this path is run"
    t, name = res.accel_limit
    k = res.speed_factor
    if k >= 1:
        return (f"this move could run {k:.4g}× faster (accelerations × {res.accel_scale:.4g}) before {name} "
                f"{_verb(name)} at t = {seconds(t)}")
    return (f"this move is too fast: it must run at most {k:.4g}× its speed (accelerations × "
            f"{res.accel_scale:.4g}); any faster and {name} {_verb(name)} at t = {seconds(t)}")


def motion_tables(spec, res) -> list[Item]:
    """Verdict, load range, closest approach of each constraint, failing intervals, squeeze window, speed."""
    out: list[Item] = [_motion_verdict(spec, res), _motion_loads(spec, res), _motion_margins(spec, res)]
    if res.failing:
        out.append(_motion_failing(res))
    out.append(_motion_window(spec, res))
    out.append(line(("How much faster? ", "strong"), motion_speed_sentence(res)))
    return out


def _motion_verdict(spec, res) -> Line:
    sq = f"λ' = {res.squeeze:.4g}"
    if spec.is_si:
        sq = f"λ = {val(spec.force_N(res.squeeze))} N ({sq})"
    head = (f"Grasp θ = {res.angle_deg:g}°, {sq} along {printable(res.source)}: {res.samples} samples, "
            f"t = {res.t_range[0]:g} … {res.t_range[1]:g} s — ")
    if res.holds:
        return line((head, "strong"), ("HOLDS at every sample", "ok"))
    t0, names = res.first_failure
    return line((head, "strong"), (f"FAILS at {res.failures} sample{'s' if res.failures != 1 else ''}, first at "
                                   f"t = {seconds(t0)}: " + compact(names), "bad"))


def _time(v: float | None, path: str) -> Cell:
    return Cell(text=seconds(v)) if v is None else Cell((Num(f"{v:.6g}", v, path, "s"),))


def _motion_loads(spec, res) -> Table:
    t = Table("motion-load", "motion", "Load along the move (object frame)",
              [Column("quantity"), Column("min", True), Column("at t", True, csv="min at t"), Column("max", True),
               Column("at t", True, csv="max at t")])
    rows = (("force", "F* = |F_ext| / (m g)"), ("moment", "M* = M / (r m g)"),
            ("deviation_deg", "α − 180° (load direction)"))
    for key, label in rows:
        (lo, lo_t), (hi, hi_t) = res.load_range[key]
        p = f"load/{key}"
        cells = []
        for v, end in ((lo, "min"), (hi, "max")):
            if key == "force":
                nums = _force_nums(spec, v, f"{p}/{end}", f"{p}/{end}_N")
            elif key == "moment":
                nums = _moment_nums(spec, v, f"{p}/{end}", f"{p}/{end}_Nm")
            else:
                nums = (Num(f"{v:+.3f}°", v, f"{p}/{end}"),)
            cells.append(Cell(nums))
        t.add(label, cells[0], _time(lo_t, f"{p}/min_t"), cells[1], _time(hi_t, f"{p}/max_t"))
    return t


_GEOMETRIC = ("reach", "clearance")


def _motion_margins(spec, res) -> Table:
    t = Table("motion-margins", "motion",
              "Closest approach of each constraint (smallest margin along the move; ≥ 0 holds)",
              [Column("constraint"), Column("min margin", True), Column("at t", True), Column("holds")])

    def order(r):
        geo = r[1][0].split(" ")[0] in _GEOMETRIC
        m = r[1][1]
        return (geo, -math.inf if math.isnan(m) else m if not geo else 0.0)

    for i, (name, m, at) in sorted(enumerate(res.worst), key=order):
        geo = name.split(" ")[0] in _GEOMETRIC
        cell = _margin_cell(spec, name, m)
        if cell.nums:  # the motion document holds the normalised margin (its SI twin is the table's)
            cell.nums = (cell.nums[0]._replace(path=f"constraints/{i}/min_margin"),) + cell.nums[1:]
        t.add(name, cell, "θ only" if geo else _time(at, f"constraints/{i}/t"), _yes(math.isfinite(m) and m >= 0))
    return t


def _motion_failing(res) -> Table:
    shown = 20
    t = Table("motion-failing", "motion", "Where it fails (runs of consecutive failing samples)",
              [Column("from t", True), Column("to t", True), Column("violated")])
    for k, (a, z, names) in enumerate(res.failing[:shown]):
        t.add(_time(a, f"failing/{k}/from_t"), _time(z, f"failing/{k}/to_t"), compact(names))
    if len(res.failing) > shown:
        t.caption = f"… and {len(res.failing) - shown} more runs (all of them in --json)"
    return t


def _motion_window(spec, res) -> Line:
    w = res.squeeze_window
    a, z = res.window_t
    if w is None:
        why = (f"no squeeze at all holds at t = {seconds(a)}" if a == z else
               f"the squeeze needed at t = {seconds(a)} exceeds the largest allowed at t = {seconds(z)}")
        return line((f"Constant squeeze: none holds at every sample — {why}", "bad"))
    lo_why = f"needed at t = {seconds(a)}" if a is not None else "squeeze ≥ 0"
    hi_why = f"at t = {seconds(z)}" if z is not None else "unbounded"
    inside = w[0] <= res.squeeze <= w[1]
    return line(f"Constant squeeze that holds at every sample: {_motion_sq(spec, w[0], 1)} ({lo_why}) … "
                f"{_motion_sq(spec, w[1], -1)} ({hi_why}); the chosen {_motion_sq(spec, res.squeeze)} is ",
                ("inside", "ok") if inside else ("outside", "bad"))
