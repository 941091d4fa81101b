"""Tables of columns to Excel workbooks: cellwall's one xlsx layout, written from arrays.

Every workbook cellwall writes (the model carrier and the command reports) goes through
:class:`Workbook`, so that they all look alike:

- one sheet per table; row 1 is the header ``name [unit]`` (just ``name`` without a unit),
  frozen; the sheet is an Excel table ``T_<sheet>`` (filter buttons, banded rows);
- column widths fitted to the header and the values as displayed;
- number formats by kind and unit: integers ``0``; metres ``0.000``; kN, kNm ``0.00``;
  MPa ``0.0`` ... (:data:`UNIT_FORMATS`); a format only changes what is displayed, the
  cell holds the full value (floats with their shortest round-trip digits);
- missing values (``NaN``, ``None``) are empty cells; ``inf``/``-inf`` are the texts
  ``inf``/``-inf``; integers beyond 2**53 (more than a double holds) are written as text;
- text is stored as text (shared strings): never a formula, whatever its first
  character; edge spaces, tabs, ``\\n`` and ``\\r`` kept.

Refused (:class:`~cellwall.formats.errors.InputError`, nothing written): more rows than a
sheet holds (1,048,575 below the header), more than 16,384 columns, a sheet name Excel
cannot take (over 31 characters, ``[]:*?/\\``, twice in one workbook), text with
characters XML cannot hold (control characters other than tab/newline/CR, U+FFFE,
U+FFFF, lone surrogates), text over 32,767 characters, text holding ``x005F_`` (read
back altered by openpyxl).

The sheets are written as SpreadsheetML straight into the zip, in blocks of rows, with one
string formatting per row (no per-cell calls): memory stays bounded by one block. (A
general writer such as XlsxWriter costs one Python call per cell, about 4.8 us against
0.9 us here, and writes numbers with 16 significant digits, which loses the last bit of
many doubles.) :func:`open_own` reads such a workbook back without openpyxl's per-cell
objects; any workbook another program saved is read by openpyxl.
"""

from __future__ import annotations

import codecs
import itertools
import math
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

import numpy as np

from .errors import InputError
from .floats import float_texts
from .schema import array_kind

MAX_ROWS = 1_048_576  # rows of a sheet, the header included
MAX_COLS = 16_384
MAX_TEXT = 32_767
MAX_WIDTH = 60.0
EXACT_INT = 2**53  # integers up to this are exact as doubles
BLOCK = 20_000  # rows formatted at once

try:  # ISA-L's deflate for the sheets (a small wheel on every platform; zlib without it)
    from isal import isal_zlib as _isal
except ImportError:  # pragma: no cover - a dependency
    _isal = None

UNIT_FORMATS = {
    "m": "0.000",
    "mm": "0.0",
    "m2": "0.000000",
    "m4": "0.00E+00",
    "kN": "0.00",
    "kNm": "0.00",
    "kN/m": "0.00",
    "kN/m2": "0.00",
    "kNm/rad": "0.00",
    "MPa": "0.0",
    "t": "0.000",
    "kg/m3": "0",
    "rad": "0.000000",
    "deg": "0.0",
    "g": "0.000",
}
INT_FORMAT = "0"
_SHEET_BAD = re.compile(r"[\[\]:*?/\\]")
_XML_BAD = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff\ud800-\udfff]")
_ESCAPE_LIKE = re.compile(r"_x[0-9A-Fa-f]{4}_")
_ATTR = {'"': "&quot;", "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"}


@dataclass
class Column:
    """One column: ``values`` an array (int, float, str) or a list of mixed values.

    ``unit`` goes into the header (``-`` for none); ``format`` is the Excel number
    format (default: by kind and unit).
    """

    name: str
    values: Any
    unit: str = "-"
    format: str | None = None

    @property
    def header(self) -> str:
        return self.name if self.unit in ("-", "") else f"{self.name} [{self.unit}]"


@dataclass
class Sheet:
    name: str
    columns: list[Column]
    table: bool = True  # an Excel table over the header and the rows


def columns(table: dict[str, Any], units: dict[str, str] | None = None) -> list[Column]:
    """Columns from a mapping name -> values, units from ``units`` (name -> unit)."""
    units = units or {}
    return [Column(k, v, units.get(k, "-")) for k, v in table.items()]


class Workbook:
    """Sheets of columns, saved as one xlsx file (``save`` can be called once sheets are
    added; ``tools.cli.save_workbook`` saves it atomically)."""

    def __init__(self) -> None:
        self.sheets: list[Sheet] = []

    def add(
        self,
        name: str,
        cols: list[Column] | dict[str, Any],
        units: dict[str, str] | None = None,
        table: bool = True,
    ) -> Sheet:
        """Add sheet ``name``: a list of :class:`Column` or a mapping name -> values."""
        if isinstance(cols, dict):
            cols = columns(cols, units)
        sheet = Sheet(name, list(cols), table)
        self.sheets.append(sheet)
        return sheet

    def check(self) -> None:
        """Refuse what xlsx cannot hold, before anything is written."""
        seen: set[str] = set()
        for s in self.sheets:
            _check_sheet_name(s.name, seen)
            check_rows(s.name, _rows(s))
            if len(s.columns) > MAX_COLS:
                raise InputError(
                    f"{len(s.columns):,} columns: an xlsx sheet holds at most {MAX_COLS:,}",
                    None,
                    f"table [{s.name}]",
                )

    def save(self, path: str) -> None:
        """Write the workbook at ``path`` (the caller makes it atomic)."""
        self.check()
        strings = _Strings()
        styles = _Styles()
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
            for k, s in enumerate(self.sheets, start=1):
                _write_sheet(zf, k, s, strings, styles)
            _write_parts(zf, self.sheets, strings, styles)


def check_rows(name: str, n: int) -> None:
    """Refuse a table of ``n`` rows that no xlsx sheet can hold."""
    if n + 1 > MAX_ROWS:
        raise InputError(
            f"{n:,} rows: an xlsx sheet holds at most {MAX_ROWS - 1:,} rows below its "
            "header; write this model as native text (.txt) or a pair (.nodes) instead",
            None,
            f"table [{name}]",
        )


def write_tables(path: str, sheets: list[Sheet], what: str = "the report") -> None:
    """Write ``sheets`` at ``path`` in the format of its extension: ``.xlsx`` (every
    sheet), ``.csv``/``.tsv`` (one table only); any other extension is refused."""
    suffix = Path(path).suffix.lower()
    if suffix == ".xlsx":
        wb = Workbook()
        wb.sheets = list(sheets)
        wb.save(path)
    elif suffix in (".csv", ".tsv"):
        if len(sheets) != 1:
            names = ", ".join(s.name for s in sheets)
            raise InputError(
                f"{what} has {len(sheets)} tables ({names}); a {suffix} file holds one: use .xlsx",
                path,
            )
        write_delimited(path, sheets[0], "," if suffix == ".csv" else "\t")
    else:
        raise InputError(
            f"cannot write {what} as {suffix or '(no extension)'!r}: it can be written as "
            f"{', '.join(extensions_for(len(sheets)))}",
            path,
        )


def extensions_for(n_tables: int) -> list[str]:
    """The endings :func:`write_tables` accepts for ``n_tables`` tables."""
    return [".xlsx", ".csv", ".tsv"] if n_tables == 1 else [".xlsx"]


def require_extension(path: str | None, n_tables: int, what: str) -> None:
    """Refuse, before any work, an output path :func:`write_tables` would refuse."""
    if not path:
        return
    ok = extensions_for(n_tables)
    suffix = Path(path).suffix.lower()
    if suffix not in ok:
        raise InputError(
            f"cannot write {what} as {suffix or '(no extension)'!r}: it can be written as "
            f"{', '.join(ok)}",
            path,
        )


def write_delimited(path: str, sheet: Sheet, sep: str = ",") -> None:
    """One table as CSV/TSV: the header with units, floats with all their digits,
    missing values empty."""
    import csv

    cols = [_plain(c.values) for c in sheet.columns]
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, delimiter=sep, lineterminator="\n")
        w.writerow([c.header for c in sheet.columns])
        w.writerows(zip(*cols, strict=True) if cols else ())


def _plain(values) -> list:
    a = values if isinstance(values, list) else np.asarray(values)
    out = a if isinstance(a, list) else a.tolist()
    return ["" if v is None or (isinstance(v, float) and math.isnan(v)) else v for v in out]


# -- checks ------------------------------------------------------------------------------
def _check_sheet_name(name: str, seen: set[str]) -> None:
    place = f"table [{name}]"
    if not name or len(name) > 31:
        raise InputError(
            f"the name is {len(name)} characters: an xlsx sheet name holds 1 to 31", None, place
        )
    if _SHEET_BAD.search(name) or name[0] == "'" or name[-1] == "'" or _XML_BAD.search(name):
        raise InputError(
            "an xlsx sheet name cannot hold [ ] : * ? / \\, control characters or start or "
            "end with an apostrophe",
            None,
            place,
        )
    if name.lower() in seen or name.lower() == "history":
        raise InputError(
            "two sheets of this name (Excel ignores case), or the reserved 'History'",
            None,
            place,
        )
    seen.add(name.lower())


def _rows(s: Sheet) -> int:
    return max((len(c.values) for c in s.columns), default=0)


def check_text(values, sheet: str, column: str, rows=None) -> None:
    """Refuse text xlsx cannot hold; ``values`` are distinct strings."""
    for s in values:
        bad = _XML_BAD.search(s)
        if bad or len(s) > MAX_TEXT or "x005F_" in s:
            if bad:
                why = f"holds the character U+{ord(bad.group(0)):04X}, which xlsx cannot store"
            elif len(s) > MAX_TEXT:
                why = f"holds {len(s):,} characters, more than the {MAX_TEXT:,} of an xlsx cell"
            else:
                why = "holds the text 'x005F_', which xlsx readers take for an escape"
            shown = s[:40].encode("unicode_escape").decode("ascii")
            raise InputError(
                f"column '{column}': the value '{shown}' {why}", None, f"table [{sheet}]"
            )


# -- the parts -----------------------------------------------------------------------------
class _Strings:
    """The shared strings table."""

    def __init__(self) -> None:
        self.index: dict[str, int] = {}

    def ids(self, values) -> list[int]:
        out = []
        for s in values:
            k = self.index.get(s)
            if k is None:
                k = self.index[s] = len(self.index)
            out.append(k)
        return out

    def xml(self) -> bytes:
        items = "".join(f"<si>{_text(s)}</si>" for s in self.index)
        n = len(self.index)
        return _bytes(f'<sst xmlns="{_NS}" count="{n}" uniqueCount="{n}">{items}</sst>')


class _Styles:
    """Cell formats: one per number format."""

    def __init__(self) -> None:
        self.formats: dict[str, int] = {"General": 0}

    def of(self, fmt: str) -> int:
        k = self.formats.get(fmt)
        if k is None:
            k = self.formats[fmt] = len(self.formats)
        return k

    def xml(self) -> bytes:
        custom = [f for f in self.formats if f != "General"]
        ids = {f: 164 + k for k, f in enumerate(custom)}
        num = "".join(f'<numFmt numFmtId="{ids[f]}" formatCode="{_attr(f)}"/>' for f in custom)
        xfs = "".join(
            '<xf numFmtId="0" fontId="0" fillId="0" borderId="0" xfId="0"/>'
            if f == "General"
            else f'<xf numFmtId="{ids[f]}" fontId="0" fillId="0" borderId="0" xfId="0" '
            'applyNumberFormat="1"/>'
            for f in self.formats
        )
        return _bytes(
            f'<styleSheet xmlns="{_NS}">'
            + (f'<numFmts count="{len(custom)}">{num}</numFmts>' if custom else "")
            + '<fonts count="1"><font><sz val="11"/><name val="Calibri"/><family val="2"/>'
            "</font></fonts>"
            '<fills count="2"><fill><patternFill patternType="none"/></fill>'
            '<fill><patternFill patternType="gray125"/></fill></fills>'
            '<borders count="1"><border><left/><right/><top/><bottom/><diagonal/></border>'
            "</borders>"
            '<cellStyleXfs count="1"><xf numFmtId="0" fontId="0" fillId="0" borderId="0"/>'
            "</cellStyleXfs>"
            f'<cellXfs count="{len(self.formats)}">{xfs}</cellXfs>'
            '<cellStyles count="1"><cellStyle name="Normal" xfId="0" builtinId="0"/>'
            "</cellStyles></styleSheet>"
        )


_NS = "http://schemas.openxmlformats.org/spreadsheetml/2006/main"
_R = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
_PKG = "http://schemas.openxmlformats.org/package/2006/relationships"
_CT = "application/vnd.openxmlformats-officedocument.spreadsheetml"


def _bytes(xml: str) -> bytes:
    return ('<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n' + xml).encode("utf-8")


def _text(s: str) -> str:
    """A ``<t>`` element of ``s``: edge spaces kept, CR as a character reference (XML
    turns a literal CR into LF), Excel's ``_xHHHH_`` escape of the text itself escaped."""
    s = escape(s).replace("\r", "&#13;")
    if "_x" in s:
        s = _ESCAPE_LIKE.sub(lambda m: "_x005F" + m.group(0), s)
    return f'<t xml:space="preserve">{s}</t>'


def _attr(s: str) -> str:
    return escape(s, _ATTR)


def col_letter(k: int) -> str:
    """Column letters of the 0-based column ``k`` (0 -> A, 26 -> AA)."""
    out = ""
    k += 1
    while k:
        k, r = divmod(k - 1, 26)
        out = chr(65 + r) + out
    return out


# -- one sheet -------------------------------------------------------------------------------
def _kind(values) -> str:
    if isinstance(values, np.ma.MaskedArray):
        values = np.ma.getdata(values)
    if isinstance(values, list):
        return "mixed"
    return array_kind(np.asarray(values))


def number_format(kind: str, unit: str) -> str:
    """The default Excel number format of a column of ``kind`` in ``unit``."""
    if kind == "int":
        return INT_FORMAT
    if kind in ("float", "mixed"):
        return UNIT_FORMATS.get(unit, "General")
    return "General"


def _fitted_width(header: str, kind: str, fmt: str, values) -> float:
    w = len(header) + 3.0  # room for the filter button
    n = len(values)
    if n == 0:
        return min(w, MAX_WIDTH)
    if isinstance(values, np.ma.MaskedArray):
        values = values.compressed()
        if len(values) == 0:
            return min(w + 1.0, MAX_WIDTH)
    if kind == "int":
        a = np.asarray(values)
        w = max(w, len(str(int(a.min()))), len(str(int(a.max()))))
    elif kind == "float":
        a = np.asarray(values, dtype=float)
        fin = a[np.isfinite(a)]
        if len(fin):
            lo, hi = float(fin.min()), float(fin.max())
            m = re.fullmatch(r"0(?:\.(0+))?", fmt)
            if m:
                d = len(m.group(1) or "")
                w = max(w, len(f"{lo:.{d}f}"), len(f"{hi:.{d}f}"))
            elif "E" in fmt:
                w = max(w, 10)
            else:  # General: up to 11 characters shown
                w = max(w, min(11, max(len(repr(lo)), len(repr(hi)))))
        if len(fin) < n:
            w = max(w, 4)
    elif kind == "str":
        a = np.asarray(values)
        w = max(w, int(np.char.str_len(a.astype(str)).max(initial=0)))
    else:
        w = max(w, max((len(_shown(v)) for v in values), default=0))
    return min(w + 1.0, MAX_WIDTH)


def _shown(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else str(v)
    return str(v)


def _cells(col: Column, letter: str, sheet: str, strings: _Strings, styles: _Styles):
    """(template piece, values, width) of one column; the piece takes a row number and a
    value (``%d``/``%r``) or a ready cell (``%s``) per row."""
    kind = _kind(col.values)
    fmt = col.format or number_format(kind, col.unit)
    st = styles.of(fmt)
    vals = col.values
    width = _fitted_width(col.header, kind, fmt, vals)
    if isinstance(vals, np.ma.MaskedArray) and np.ma.getmaskarray(vals).any():
        a = np.ma.getdata(vals)
        mask = np.ma.getmaskarray(vals).tolist()
        if kind == "int" and (a.size == 0 or max(-int(a.min()), int(a.max())) <= EXACT_INT):
            head = f'<c r="{letter}'
            tail = f'" s="{st}"><v>'
            cells = [
                "" if m else f"{head}{r}{tail}{v}</v></c>"
                for r, v, m in zip(itertools.count(2), a.tolist(), mask, strict=False)
            ]
            return "%s", cells, width
        obj = [None if m else v for v, m in zip(a.tolist(), mask, strict=True)]
        return "%s", _mixed(obj, letter, st, sheet, col.name, strings), width
    vals = np.ma.getdata(vals) if isinstance(vals, np.ma.MaskedArray) else vals
    if kind == "int":
        a = np.asarray(vals, dtype=np.int64)
        if a.size == 0 or (int(a.min()) >= -EXACT_INT and int(a.max()) <= EXACT_INT):
            return f'<c r="{letter}%d" s="{st}"><v>%d</v></c>', a.tolist(), width
        return "%s", _mixed(a.tolist(), letter, st, sheet, col.name, strings), width
    if kind == "float":
        a = np.asarray(vals, dtype=float)
        texts = float_texts(a)  # the shortest round-trip texts at once
        if texts is not None:
            return f'<c r="{letter}%d" s="{st}"><v>%s</v></c>', texts, width
        if np.isfinite(a).all():
            return f'<c r="{letter}%d" s="{st}"><v>%r</v></c>', a.tolist(), width
        return "%s", _mixed(a.tolist(), letter, st, sheet, col.name, strings), width
    if kind == "str":
        a = np.asarray(vals).astype(str)
        uniq, inv = np.unique(a, return_inverse=True)
        u = uniq.tolist()
        check_text(u, sheet, col.name)
        ids = strings.ids(u)
        if "" not in u:  # no empty cell: a template like the numbers'
            return (
                f'<c t="s" r="{letter}%d"><v>%d</v></c>',
                np.asarray(ids)[inv.ravel()].tolist(),
                width,
            )
        cell = np.array(
            [None if s == "" else f'"><v>{k}</v></c>' for s, k in zip(u, ids, strict=True)],
            dtype=object,
        )[inv.ravel()]
        head = f'<c t="s" r="{letter}'
        cells = ["" if c is None else f"{head}{r}{c}" for r, c in enumerate(cell.tolist(), start=2)]
        return "%s", cells, width
    return "%s", _mixed(list(vals), letter, st, sheet, col.name, strings), width


def _mixed(values: list, letter: str, st: int, sheet: str, name: str, strings: _Strings):
    """Ready cells of a column of mixed values, one at a time (the rare path)."""
    out = []
    for r, v in enumerate(values, start=2):
        if isinstance(v, np.generic):
            v = v.item()
        if v is None or (isinstance(v, float) and math.isnan(v)):
            out.append("")
        elif isinstance(v, bool):
            out.append(f'<c r="{letter}{r}" t="b"><v>{int(v)}</v></c>')
        elif isinstance(v, int) and abs(v) <= EXACT_INT:
            out.append(f'<c r="{letter}{r}" s="{st}"><v>{v}</v></c>')
        elif isinstance(v, float) and math.isfinite(v):
            out.append(f'<c r="{letter}{r}" s="{st}"><v>{v!r}</v></c>')
        elif v == "":
            out.append("")
        else:  # text, inf, -inf and integers beyond 2**53 as text
            s = str(v)
            check_text([s], sheet, name)
            (k,) = strings.ids([s])
            out.append(f'<c r="{letter}{r}" t="s"><v>{k}</v></c>')
    return out


def _write_sheet(zf: zipfile.ZipFile, k: int, s: Sheet, strings: _Strings, styles: _Styles):
    n = _rows(s)
    letters = [col_letter(c) for c in range(len(s.columns))]
    pieces, values, widths = [], [], []
    for col, letter in zip(s.columns, letters, strict=True):
        if len(col.values) != n:
            raise ValueError(f"sheet {s.name}: column {col.name} has {len(col.values)} rows")
        piece, vals, width = _cells(col, letter, s.name, strings, styles)
        pieces.append(piece)
        values.append(vals)
        widths.append(width)
    # a sheet without empty cells leaves out the cells' references (r="B17", optional in
    # SpreadsheetML: a cell without one is the next in its row): a third less to format
    # and to compress
    positional = all(p != "%s" for p in pieces)
    if positional:
        pieces = [p.replace(f' r="{L}%d"', "") for p, L in zip(pieces, letters, strict=True)]
    else:
        values = [
            v
            for p, vals in zip(pieces, values, strict=True)
            for v in ((range(2, n + 2), vals) if p != "%s" else (vals,))
        ]
    headers = [c.header for c in s.columns]
    check_text(headers, s.name, "header")
    hid = strings.ids(headers)
    last = f"{letters[-1]}{n + 1}" if letters else "A1"
    head_row = "".join(
        f'<c r="{L}1" t="s"><v>{h}</v></c>' for L, h in zip(letters, hid, strict=True)
    )
    cols = "".join(
        f'<col min="{c + 1}" max="{c + 1}" width="{w:.2f}" customWidth="1"/>'
        for c, w in enumerate(widths)
    )
    top = (
        f'<worksheet xmlns="{_NS}" xmlns:r="{_R}"><dimension ref="A1:{last}"/>'
        f"<sheetViews><sheetView {'tabSelected=' + chr(34) + '1' + chr(34) + ' ' if k == 1 else ''}"
        'workbookViewId="0"><pane ySplit="1" topLeftCell="A2" activePane="bottomLeft" '
        'state="frozen"/><selection pane="bottomLeft" activeCell="A2" sqref="A2"/>'
        '</sheetView></sheetViews><sheetFormatPr defaultRowHeight="15"/>'
        + (f"<cols>{cols}</cols>" if cols else "")
        + f'<sheetData><row r="1">{head_row}</row>'
    )
    table = s.table and bool(s.columns) and len({h.lower() for h in headers}) == len(headers)
    tail = "</sheetData>" + (
        '<pageMargins left="0.7" right="0.7" top="0.75" bottom="0.75" header="0.3" footer="0.3"/>'
    )
    if table:
        tail += '<tableParts count="1"><tablePart r:id="rId1"/></tableParts>'
    tail += "</worksheet>"
    with zf.open(f"xl/worksheets/sheet{k}.xml", "w", force_zip64=True) as f:
        _fast_deflate(f)
        f.write(_bytes(top))
        weave = positional and pieces
        blocks = (_woven_rows if weave else _formatted_rows)(pieces, values, n)
        for text in blocks:
            f.write(text.encode("utf-8", "surrogatepass"))
        f.write(tail.encode("utf-8"))
    s._table_ref = f"A1:{letters[-1]}{max(n, 1) + 1}" if table else None  # type: ignore[attr-defined]
    s._headers = headers  # type: ignore[attr-defined]


def _formatted_rows(pieces: list[str], values: list, n: int):
    """The XML of rows 2..n+1, BLOCK rows a text: one ``%`` of the row template a row."""
    row = '<row r="%d">' + "".join(pieces) + "</row>"
    it = zip(range(2, n + 2), *values, strict=True)
    while block := list(itertools.islice(it, BLOCK)):
        yield "".join(map(row.__mod__, block))


def _woven_rows(pieces: list[str], values: list, n: int):
    """As :func:`_formatted_rows` for templates of one value each (``%d``, ``%s``,
    ``%r``): the value texts are woven between the templates' fixed parts by slice
    assignment into one list a block and joined, no formatting call a row (1.6 times
    as fast on a 350,924-row sheet of 9 columns)."""
    cut = [p.split("%", 1) for p in pieces]
    # the fixed text after the row number, between the values and after the last one
    glue = ['">'] + [""] * len(pieces)
    for j, (before, after) in enumerate(cut):
        glue[j] += before
        glue[j + 1] += after[1:]
    glue[-1] += "</row>"
    texts = [
        v if p[1][0] == "s" else list(map(repr if p[1][0] == "r" else str, v))
        for p, v in zip(cut, values, strict=True)
    ]
    width = 2 * len(pieces) + 3  # per row: its head, number, glue and value a column, end
    for a in range(0, n, BLOCK):
        b = min(a + BLOCK, n)
        m = b - a
        out: list = [None] * (m * width)
        out[0::width] = ['<row r="'] * m
        out[1::width] = list(map(str, range(a + 2, b + 2)))
        for j, t in enumerate(texts):
            out[2 + 2 * j :: width] = [glue[j]] * m
            out[3 + 2 * j :: width] = t[a:b]
        out[width - 1 :: width] = [glue[-1]] * m
        yield "".join(out)


def _fast_deflate(member) -> bool:
    """Give the zip member being written an ISA-L deflate compressor: the same raw
    deflate stream as zlib's (any unzip reads it), some 3 times faster at level 1 and a
    little smaller (the 113 MB forces sheet of a 16,811-node wall: 0.18 s and 23.1 MB
    against 0.58 s and 24.8 MB). True if it did; zlib stays without isal."""
    if _isal is None or getattr(member, "_compressor", None) is None:
        return False
    member._compressor = _isal.compressobj(1, _isal.DEFLATED, -15)
    return True


def _table_name(sheet: str, used: set[str]) -> str:
    base = "T_" + re.sub(r"[^A-Za-z0-9_]", "_", sheet)
    name, k = base, 1
    while name.lower() in used:
        k += 1
        name = f"{base}_{k}"
    used.add(name.lower())
    return name


def _write_parts(zf: zipfile.ZipFile, sheets: list[Sheet], strings: _Strings, styles: _Styles):
    used: set[str] = set()
    overrides = []
    n_table = 0
    for k, s in enumerate(sheets, start=1):
        overrides.append((f"/xl/worksheets/sheet{k}.xml", f"{_CT}.worksheet+xml"))
        ref = getattr(s, "_table_ref", None)
        if ref is None:
            continue
        n_table += 1
        name = _table_name(s.name, used)
        tcols = "".join(
            f'<tableColumn id="{c + 1}" name="{_attr(h)}"/>' for c, h in enumerate(s._headers)
        )
        zf.writestr(
            f"xl/tables/table{n_table}.xml",
            _bytes(
                f'<table xmlns="{_NS}" id="{n_table}" name="{name}" displayName="{name}" '
                f'ref="{ref}" totalsRowShown="0"><autoFilter ref="{ref}"/>'
                f'<tableColumns count="{len(s._headers)}">{tcols}</tableColumns>'
                '<tableStyleInfo name="TableStyleLight9" showFirstColumn="0" '
                'showLastColumn="0" showRowStripes="1" showColumnStripes="0"/></table>'
            ),
        )
        zf.writestr(
            f"xl/worksheets/_rels/sheet{k}.xml.rels",
            _bytes(
                f'<Relationships xmlns="{_PKG}"><Relationship Id="rId1" '
                f'Type="{_R}/table" Target="../tables/table{n_table}.xml"/></Relationships>'
            ),
        )
        overrides.append((f"/xl/tables/table{n_table}.xml", f"{_CT}.table+xml"))
    zf.writestr("xl/sharedStrings.xml", strings.xml())
    zf.writestr("xl/styles.xml", styles.xml())
    listed = "".join(
        f'<sheet name="{_attr(s.name)}" sheetId="{k}" r:id="rId{k}"/>'
        for k, s in enumerate(sheets, start=1)
    )
    zf.writestr(
        "xl/workbook.xml",
        _bytes(
            f'<workbook xmlns="{_NS}" xmlns:r="{_R}"><bookViews><workbookView activeTab="0"/>'
            f"</bookViews><sheets>{listed}</sheets></workbook>"
        ),
    )
    n = len(sheets)
    rels = "".join(
        f'<Relationship Id="rId{k}" Type="{_R}/worksheet" Target="worksheets/sheet{k}.xml"/>'
        for k in range(1, n + 1)
    )
    rels += (
        f'<Relationship Id="rId{n + 1}" Type="{_R}/styles" Target="styles.xml"/>'
        f'<Relationship Id="rId{n + 2}" Type="{_R}/sharedStrings" Target="sharedStrings.xml"/>'
    )
    zf.writestr(
        "xl/_rels/workbook.xml.rels",
        _bytes(f'<Relationships xmlns="{_PKG}">{rels}</Relationships>'),
    )
    zf.writestr(
        "_rels/.rels",
        _bytes(
            f'<Relationships xmlns="{_PKG}"><Relationship Id="rId1" '
            f'Type="{_R}/officeDocument" Target="xl/workbook.xml"/>'
            '<Relationship Id="rId2" Type="http://schemas.openxmlformats.org/officeDocument/'
            '2006/relationships/extended-properties" Target="docProps/app.xml"/>'
            "</Relationships>"
        ),
    )
    zf.writestr(
        "docProps/app.xml",
        _bytes(
            '<Properties xmlns="http://schemas.openxmlformats.org/officeDocument/2006/'
            f'extended-properties"><Application>{APPLICATION}</Application></Properties>'
        ),
    )
    overrides += [
        ("/xl/workbook.xml", f"{_CT}.sheet.main+xml"),
        ("/xl/styles.xml", f"{_CT}.styles+xml"),
        ("/xl/sharedStrings.xml", f"{_CT}.sharedStrings+xml"),
        (
            "/docProps/app.xml",
            "application/vnd.openxmlformats-officedocument.extended-properties+xml",
        ),
    ]
    over = "".join(f'<Override PartName="{p}" ContentType="{t}"/>' for p, t in overrides)
    zf.writestr(
        "[Content_Types].xml",
        _bytes(
            '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
            '<Default Extension="rels" '
            'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
            '<Default Extension="xml" ContentType="application/xml"/>'
            f"{over}</Types>"
        ),
    )


# -- reading back what this module wrote -----------------------------------------------------
APPLICATION = "cellwall"
_SHEET_ENTRY = re.compile(r'<sheet name="([^"]*)" sheetId="\d+" r:id="rId(\d+)"/>')
_SI = re.compile(r'<si><t xml:space="preserve">([^<]*)</t></si>')
_CELL = re.compile(
    r'<c(?: t="(\w)")?(?: r="([A-Z]+)\d+")?(?: s="\d+")?(?: t="(\w)")?><v>([^<]*)</v></c>'
    r"|(</row>)"
)
_ENTITY = re.compile(r"&(amp|lt|gt|quot|#(\d+));")
_ENTITIES = {"amp": "&", "lt": "<", "gt": ">", "quot": '"'}


def _unescape(s: str) -> str:
    if "&" in s:
        s = _ENTITY.sub(lambda m: chr(int(m.group(2))) if m.group(2) else _ENTITIES[m.group(1)], s)
    return s.replace("_x005F_", "_") if "_x005F_" in s else s


class OwnWorkbook:
    """A workbook written by :class:`Workbook`, read without openpyxl's per-cell objects:
    ``sheetnames``, ``wb[name].iter_rows(values_only=True)`` (the same row tuples as
    openpyxl's) and ``close()``. :func:`open_own` gives one only for such a file."""

    def __init__(self, zf: zipfile.ZipFile) -> None:
        self.zf = zf
        book = zf.read("xl/workbook.xml").decode("utf-8")
        entries = _SHEET_ENTRY.findall(book)
        self.sheetnames = [_unescape(n) for n, _ in entries]
        self._parts = {_unescape(n): f"xl/worksheets/sheet{k}.xml" for n, k in entries}
        text = zf.read("xl/sharedStrings.xml").decode("utf-8")
        self.strings = [_unescape(s) for s in _SI.findall(text)]

    def __getitem__(self, name: str) -> _OwnSheet:
        return _OwnSheet(self, self._parts[name])

    def close(self) -> None:
        self.zf.close()


class _OwnSheet:
    def __init__(self, book: OwnWorkbook, part: str) -> None:
        self.book, self.part = book, part

    def iter_rows(self, values_only: bool = True):
        strings = self.book.strings
        index: dict[str, int] = {}
        row: list = []
        decode = codecs.getincrementaldecoder("utf-8")("surrogatepass").decode
        with self.book.zf.open(self.part) as f:
            rest = ""
            while True:
                chunk = f.read(1 << 22)
                text = rest + decode(chunk, final=not chunk)
                cut = text.rfind("</row>") + 6 if chunk else len(text)
                if cut < 6 and chunk:
                    rest = text
                    continue
                body, rest = text[:cut], text[cut:]
                for t1, letters, t2, v, end in _CELL.findall(body):
                    if end:
                        yield tuple(row)
                        row = []
                        continue
                    if letters:  # else the next cell of the row
                        k = index.get(letters)
                        if k is None:
                            k = index[letters] = _col_index(letters)
                        if len(row) < k:
                            row.extend([None] * (k - len(row)))
                    t = t1 or t2
                    if t == "s":
                        row.append(strings[int(v)])
                    elif t == "b":
                        row.append(v == "1")
                    elif "." in v or "e" in v or "E" in v:
                        row.append(float(v))
                    else:
                        row.append(int(v))
                if not chunk:
                    break


def _col_index(letters: str) -> int:
    k = 0
    for ch in letters:
        k = k * 26 + ord(ch) - 64
    return k - 1


def open_own(path: str) -> OwnWorkbook | None:
    """The workbook at ``path`` if this module wrote it (and nothing re-saved it)."""
    try:
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile, ValueError):
        return None
    try:
        app = zf.read("docProps/app.xml").decode("utf-8", "replace")
        if f"<Application>{APPLICATION}</Application>" in app:
            return OwnWorkbook(zf)
    except (KeyError, UnicodeDecodeError):
        pass
    zf.close()
    return None
