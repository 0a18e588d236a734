"""The table model (:mod:`.tables`) → rich, for a person at a terminal.

:func:`emit` prints a list of tables and lines.  rich measures every cell
twice and renders each through its whole layout engine, which for a
17 801-row ``squeeze --angles`` table is most of the run (cProfile: the
column measurements and per-cell rendering, markup parsing of every string
cell included).  A large table without colour is therefore laid out here
(:func:`_fast_lines`) at the column widths rich chooses, each cell wrapped
by rich itself and wrapped once per distinct text; before it is used, the
layout is checked against rich's own rendering of a small table holding the
widest cells of every column, and rich renders the whole table whenever the
two differ.
"""

from __future__ import annotations

__all__ = ["emit", "glue", "to_rich", "render_lines"]

import dataclasses
import re
import sys
from itertools import pairwise
from typing import TYPE_CHECKING, cast

from rich import box
from rich.cells import cell_len
from rich.padding import Padding
from rich.table import Table as RichTable
from rich.text import Text

from .tables import NB, Item, Line, Row, Table, heads, text_rows

if TYPE_CHECKING:
    from rich.console import Console, JustifyMethod

#: rich styles of the model's cell and line styles.
_CELL = {"": "", "name": "bold", "strong": "bold", "ok": "green", "bad": "red", "all": "green"}
_LINE = {"": "", "name": "bold", "strong": "bold", "ok": "bold green", "bad": "bold red", "all": "green"}

#: Tables with more rows than this and no colour are laid out by :func:`_fast_lines`.
FAST_ROWS = 400

#: What rich lays out in place of a space no line may break at: a character it does not break at, one
#: column wide, printed as a space (:func:`_unglue`).  rich breaks at every Unicode space, the no-break
#: space included.
_GLUE = "\ue000"

#: A number with what belongs to it: ``t = 1.894 s``, ``λ = 3 N``, ``(λ' = 0.6118)``, ``0 … 2 s``, ``3 N``,
#: ``±45°``.  Its spaces become :data:`_GLUE`: a number is never parted from its name or its unit.
_NUMBER = r"[-−+±]?(?:\d+(?:\.\d*)?|\.\d+)(?:e[-+]?\d+)?[°%×]?"
_ATOM = re.compile(rf"(?:[^\s=≤≥∈]+ [=≤≥] )?{_NUMBER}(?: … {_NUMBER})?(?: (?:N·mm|N·m|N|mm|m|s|kg|g)(?![\w·]))?")


def glue(text: str) -> str:
    """``text`` with the spaces inside each number-with-name-and-unit (and every no-break space) glued."""
    text = text.replace(NB, _GLUE)
    if " " not in text:
        return text
    return _ATOM.sub(lambda m: m.group(0).replace(" ", _GLUE), text)


def _unglue(text: str) -> str:
    return text.replace(_GLUE, " ")


def _columns(t: Table) -> list[tuple[str, bool, str]]:
    """(heading, numeric, style) of each rich column (a column with bindings is followed by theirs)."""
    out = []
    for c in t.columns:
        out.append((c.head, c.numeric, _CELL[c.style]))
        if c.bound:
            out.append((c.bound, False, "cyan"))
    return out


def to_rich(t: Table, no_wrap: bool = True, rows=None) -> RichTable:
    """The model table as a rich table; ``no_wrap``: numbers are never broken over lines."""
    r = RichTable(title=Text(glue(t.title), style="table.title") if t.title else None, box=box.SIMPLE_HEAVY,
                  title_justify="left",
                  caption=Text(glue(t.caption), style="table.caption") if t.caption else None,
                  caption_justify="left")
    bound = [bool(c.bound) for c in t.columns]
    keep = glue if no_wrap else str  # a table that cannot fit breaks its numbers rather than crop them
    for head, numeric, style in _columns(t):
        # a table too wide for the terminal folds a number (or a word) onto more lines, never crops it to "…"
        r.add_column(Text(head), justify="right" if numeric else "left", style=style or None,
                     no_wrap=numeric and no_wrap, overflow="fold")
    for row in t.rows if rows is None else rows:
        cells: list[Text] = []
        for c, b in zip(row.cells, bound):
            cells.append(Text(keep(c.shown), style=_CELL[c.style]))
            if b:
                cells.append(Text(keep(c.bound)))
        r.add_row(*cells, style=_CELL[row.style] or None)
    return r


def _without_empty_text(t: Table) -> Table:
    """``t`` without its text columns that are empty in every row (a "note" column with nothing to say takes
    no width from the numbers)."""
    keep = [j for j, c in enumerate(t.columns)
            if c.numeric or not t.rows or any(r.cells[j].shown or r.cells[j].bound for r in t.rows)]
    if len(keep) == len(t.columns):
        return t
    rows = [Row([r.cells[j] for j in keep], r.style, r.key) for r in t.rows]
    return dataclasses.replace(t, columns=[t.columns[j] for j in keep], rows=rows)


def _stacked_heads(t: Table, rows: list[list[str]]) -> Table:
    """``t`` with each number column's heading broken at its spaces onto lines no wider than its widest cell
    (or its longest word): ``torque (N·m)`` over ``0.0883602`` as ``torque`` / ``(N·m)``."""
    widest: list[int] = [0] * len(heads(t))
    for r in rows:
        for j, x in enumerate(r):
            widest[j] = max(widest[j], cell_len(x))
    cols, j = [], 0
    for c in t.columns:
        if c.numeric:
            words = c.head.split(" ")
            room = max([widest[j]] + [cell_len(w) for w in words])
            lines = [words[0]]
            for w in words[1:]:
                if cell_len(lines[-1]) + 1 + cell_len(w) <= room:
                    lines[-1] += " " + w
                else:
                    lines.append(w)
            c = dataclasses.replace(c, head="\n".join(lines))
        cols.append(c)
        j += 1 + bool(c.bound)
    return dataclasses.replace(t, columns=cols)


def _line(it: Line) -> Text:
    text = Text.assemble(*((text, _LINE[style]) for text, style in it.parts))
    text.plain = glue(text.plain)  # the same length: the styles stay where they were
    return text


def _fits(t: Table, width: int, rows: list[list[str]]) -> bool:
    """Whether the table fits ``width`` with no cell wrapped (rich's widest measurement of it)."""
    widths = [max(cell_len(x) for x in h.split("\n")) for h in heads(t)]
    for r in rows:
        for j, x in enumerate(r):
            n = cell_len(x)
            if n > widths[j]:
                widths[j] = n
    pad = 2 * len(widths)  # a blank either side of every cell
    return sum(widths) + pad + len(widths) + 1 <= width


def render_lines(con: Console, items: list[Item]) -> list[str]:
    """The lines ``con`` prints for ``items`` (styles kept when it has colour)."""
    out: list[str] = []
    for it in items:
        if isinstance(it, Line):
            text = _capture(con, _line(it))
        else:
            it = _without_empty_text(it)
            rows = list(text_rows(it))
            no_wrap = _fits(it, con.width, rows)  # numbers are not broken over lines unless the table cannot fit so
            if not no_wrap:  # headings over two or more lines first (they are words; numbers are not)
                stacked = _stacked_heads(it, rows)
                if _fits(stacked, con.width, rows):
                    it, no_wrap = stacked, True
            if no_wrap:
                rows = [[glue(x) for x in r] for r in rows]
            fast = (_fast_lines(con, it, rows, no_wrap) if len(it.rows) > FAST_ROWS and con.color_system is None
                    else None)
            text = fast if fast is not None else _capture(con, to_rich(it, no_wrap))
        out.extend(_unglue(text).split("\n")[:-1])
    return out


def emit(items: list[Item]) -> None:
    """Print tables and lines on stdout; every line without trailing whitespace (styles kept on a terminal).

    No line breaks inside a number and what belongs to it (:func:`glue`): ``t = 1.894 s`` stays whole.
    """
    from .streams import stdout_console

    con = stdout_console()
    lines = render_lines(con, items)
    sys.stdout.write("".join(_rstrip_styled(ln) + "\n" for ln in lines))


def _capture(con: Console, renderable) -> str:
    with con.capture() as cap:
        con.print(renderable)
    return cap.get()


_TAIL = re.compile(r"(?:[ \t]|\x1b\[[0-9;]*m)+$")
_STYLE = re.compile(r"\x1b\[[0-9;]*m")


def _rstrip_styled(line: str) -> str:
    """``line`` without trailing blanks, even between the colour codes a terminal gets (the codes are kept)."""
    if "\x1b" not in line:
        return line.rstrip(" \t")
    m = _TAIL.search(line)
    return line if m is None else line[:m.start()] + "".join(_STYLE.findall(m.group(0)))


# ------------------------------------------------------- the large-table path
_MARK = "¤"


def _proxy_rows(t: Table, rows: list[list[str]]) -> list:
    """The rows holding, for every text column, its widest cell and its longest word (they set rich's widths)."""
    n = len(rows[0])
    wide, long = [(-1, 0)] * n, [(-1, 0)] * n  # (width, row) of each column's widest cell and longest word
    seen: dict[str, tuple[int, int]] = {}
    for i, r in enumerate(rows):
        for j, x in enumerate(r):
            m = seen.get(x)
            if m is None:
                m = seen[x] = (cell_len(x), max((cell_len(w) for w in x.split()), default=0))
            if m[0] > wide[j][0]:
                wide[j] = (m[0], i)
            if m[1] > long[j][0]:
                long[j] = (m[1], i)
    keep = {0} | {i for _, i in wide} | {i for _, i in long}
    return [t.rows[i] for i in sorted(keep)]


def _widths(con: Console, t: Table, proxy: list, no_wrap: bool) -> list[int] | None:
    """The widths rich gives the columns (padding included), read off a probe row of one-character cells."""
    probe = to_rich(t, no_wrap, proxy)
    probe.title = probe.caption = None
    for col in probe.columns:
        col.justify = "left"
    probe.add_row(*([_MARK] * len(probe.columns)))
    lines = _capture(con, probe).split("\n")
    marks = [ln for ln in lines if _MARK in ln]
    rule = [ln for ln in lines if "━" in ln]
    if len(marks) != 1 or len(rule) != 1 or marks[0].count(_MARK) != len(probe.columns):
        return None
    starts = [i for i, ch in enumerate(marks[0]) if ch == _MARK]
    starts = [s - 1 for s in starts]  # back over each left padding
    end = len(rule[0].rstrip())
    return [b - a - 1 for a, b in pairwise(starts)] + [end - starts[-1]]


def _fast_lines(con: Console, t: Table, rows: list[list[str]], no_wrap: bool) -> str | None:
    """The table's text as rich prints it, or None when the cheap layout cannot be trusted for it."""
    proxy = _proxy_rows(t, rows)
    widths = _widths(con, t, proxy, no_wrap)
    if widths is None:
        return None
    small = Table(t.id, t.doc, t.title, t.columns, proxy, t.caption)
    want = _capture(con, to_rich(small, no_wrap))
    got = _layout(con, small, [[glue(x) if no_wrap else x for x in r] for r in text_rows(small)], widths, no_wrap)
    if got != want:
        return None
    return _layout(con, t, rows, widths, no_wrap)


def _layout(con: Console, t: Table, rows: list[list[str]], widths: list[int], no_wrap: bool) -> str:
    cols = _columns(t)
    n = len(cols)
    pads = [(1, 1)] * n
    just = ["right" if numeric else "left" for _, numeric, _ in cols]
    nowrap = [numeric and no_wrap for _, numeric, _ in cols]
    cache: dict[tuple[int, str], list[str]] = {}

    def cell(j: int, text: str) -> list[str]:
        w = widths[j]
        pl, pr = pads[j]
        inner = w - pl - pr
        size = cell_len(text)
        if size <= inner and "\n" not in text:
            fill = " " * (inner - size)
            return [" " * pl + (text + fill if just[j] == "left" else fill + text) + " " * pr]
        key = (j, text)
        got = cache.get(key)
        if got is None:
            opts = con.options.update(width=w, justify=cast("JustifyMethod", just[j]), no_wrap=nowrap[j],
                                      height=None)
            got = cache[key] = ["".join(s.text for s in ln)
                                for ln in con.render_lines(Padding(Text(text), (0, pr, 0, pl)), opts, pad=True)]
        return got

    table_width = sum(widths) + n + 1
    out: list[str] = []
    if t.title:
        out.append(_annotation(con, glue(t.title), table_width))
    out.append(" " * table_width)  # the top edge

    def row(texts: list[str], bottom: bool) -> None:
        cs = [cell(j, x) for j, x in enumerate(texts)]
        h = max(len(c) for c in cs)
        for j, c in enumerate(cs):
            if len(c) < h:
                blank = [" " * widths[j]] * (h - len(c))
                cs[j] = blank + c if bottom else c + blank
        for k in range(h):
            out.append(" " + " ".join(c[k] for c in cs) + " ")

    row(heads(t), True)
    out.append(" " + "━" * (table_width - 2) + " ")
    for texts in rows:
        row(texts, False)
    out.append(" " * table_width)  # the bottom edge
    if t.caption:
        out.append(_annotation(con, glue(t.caption), table_width))
    return "\n".join(out) + "\n"


def _annotation(con: Console, text: str, width: int) -> str:
    lines = con.render_lines(Text(text), con.options.update(width=width, justify="left", height=None), pad=True)
    return "\n".join("".join(s.text for s in ln) for ln in lines)
