"""Excel workbooks (openpyxl): one sheet per table, as in the thesis's workbook flow (App. B).

Each table of the model becomes a sheet of the same name, in the model's order (nodes,
lines, cells, then the others), followed by ``meta`` (key, value) and ``provenance``
(command) when present. Row 1 is the header ``name [unit]`` (just ``name`` when the column
has no unit), frozen, and every sheet is an Excel table (``T_<sheet>``). The ragged cell
vertex list is spread over columns ``n v1 v2 ...`` (count, then the node ids).
Empty text cells are empty strings. Reading strips the units and ignores empty rows.
"""

from __future__ import annotations

import math
import re
import warnings
from contextlib import contextmanager

import numpy as np

from ._convert import no_gc
from .errors import InputError
from .model import Model, Ragged, Table
from .schema import TABLES, kind_of, missing_columns, unit_of

TEXT_SHEETS = {"meta": ("key", "value"), "provenance": ("command",)}
_HEAD = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[[^\]]*\])?\s*$")
_ILLEGAL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f]")


def _col_letter(k: int) -> str:
    from openpyxl.utils import get_column_letter

    return get_column_letter(k + 1)


# -- writing -------------------------------------------------------------------------------
def write_xlsx(model: Model, path: str) -> None:
    """Write ``model`` as a workbook at ``path`` (write-only mode: streamed, fast)."""
    import openpyxl

    wb = openpyxl.Workbook(write_only=True)
    with _exact_floats(), no_gc():  # write-only sheets serialise rows as they are appended
        for name, table in model.tables.items():
            header, columns = _sheet_columns(name, table)
            _write_sheet(wb, name, header, columns, len(table))
        if model.meta:
            keys = list(model.meta)
            values = [model.meta[k] for k in keys]
            _write_sheet(wb, "meta", ["key", "value"], [keys, values], len(keys))
        if model.provenance:
            p = model.provenance
            _write_sheet(wb, "provenance", ["command"], [list(p)], len(p))
        wb.save(path)


@contextmanager
def _exact_floats():
    """Write floats with all 17 digits (openpyxl's ``%.16g`` loses the last bit)."""
    import openpyxl.cell._writer as writer

    plain = writer.safe_string

    def exact(value):
        return repr(value) if type(value) is float and math.isfinite(value) else plain(value)

    writer.safe_string = exact
    try:
        yield
    finally:
        writer.safe_string = plain


def _sheet_columns(name: str, table: Table) -> tuple[list[str], list[list]]:
    header, columns = [], []
    for c in table.names:
        v = table[c]
        kind = kind_of(name, c, v)
        if kind == "ragged":
            rag: Ragged = v
            width = int(rag.counts.max(initial=0))
            header.append("n")
            columns.append(rag.counts.tolist())
            dense = np.full((len(rag), width), None, dtype=object)
            if width:
                rows = rag.row_ids()
                pos = np.arange(len(rag.values)) - rag.offsets[rows]
                dense[rows, pos] = rag.values.tolist()
            for k in range(width):
                header.append(f"v{k + 1}")
                columns.append(dense[:, k].tolist())
            continue
        unit = unit_of(name, c)
        header.append(c if unit == "-" else f"{c} [{unit}]")
        if kind in ("str", "tags"):
            columns.append(np.asarray(v, dtype=str).tolist())
        elif kind == "int":
            columns.append(np.asarray(v, dtype=np.int64).tolist())
        else:
            a = np.asarray(v, dtype=float)
            col = a.tolist()
            for k in np.flatnonzero(~np.isfinite(a)).tolist():
                col[k] = str(col[k])  # nan, inf, -inf as text; read back as such
            columns.append(col)
    return header, columns


def _write_sheet(wb, name: str, header: list[str], columns: list[list], n: int) -> None:
    from openpyxl.cell import WriteOnlyCell
    from openpyxl.worksheet.table import Table as XTable
    from openpyxl.worksheet.table import TableStyleInfo

    ws = wb.create_sheet(name[:31])
    ws.freeze_panes = "A2"
    ws.append(header)
    text_cols = [k for k, col in enumerate(columns) if any(isinstance(v, str) for v in col[:1])]
    text_cols = [k for k in text_cols if all(isinstance(v, str) for v in columns[k])]
    for k in text_cols:  # text stays text: no formulas from '=...', no illegal characters
        col = columns[k]
        cells = {}
        for s in dict.fromkeys(col):
            if _ILLEGAL.search(s):
                raise InputError(
                    f"column '{header[k]}' holds a control character, which xlsx cannot store",
                    None,
                    f"table [{name}]",
                )
            if s == "":
                cells[s] = None
            elif s[0] in "=+-@" or s.startswith(" ") or s != s.strip():
                cell = WriteOnlyCell(ws, s)
                cell.data_type = "s"
                cells[s] = cell
            else:
                cells[s] = s
        columns[k] = [cells[s] for s in col]
    for row in zip(*columns, strict=True) if columns else ():
        ws.append(row)
    if header:
        ref = f"A1:{_col_letter(len(header) - 1)}{max(n, 1) + 1}"
        tab = XTable(displayName=f"T_{re.sub(r'[^A-Za-z0-9_]', '_', name)}", ref=ref)
        tab._initialise_columns()
        for col, h in zip(tab.tableColumns, header, strict=True):
            col.name = h
        tab.tableStyleInfo = TableStyleInfo(name="TableStyleLight9", showRowStripes=True)
        with warnings.catch_warnings():  # the columns are set above
            warnings.simplefilter("ignore", UserWarning)
            ws.add_table(tab)


# -- reading -------------------------------------------------------------------------------
def read_xlsx(path: str) -> Model:
    """Read a workbook written by :func:`write_xlsx` (or laid out the same way by hand)."""
    import zipfile

    import openpyxl

    try:
        wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except (zipfile.BadZipFile, KeyError, OSError, ValueError, TypeError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"not an xlsx workbook ({msg})", path) from None
    except Exception as e:  # openpyxl's own InvalidFileException and friends
        msg = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"not an xlsx workbook ({msg})", path) from None
    try:
        with no_gc():
            return _read_workbook(wb, path)
    finally:
        wb.close()


def _read_workbook(wb, path: str) -> Model:
    names = wb.sheetnames
    if "nodes" not in names:
        raise InputError(
            f"no sheet named 'nodes' (sheets: {', '.join(names) or 'none'})", path, "sheet 'nodes'"
        )
    model = Model(tables={})
    tables: dict[str, Table] = {}
    row_numbers: dict[str, list[int]] = {}
    for sheet in names:
        rows = [r for r in wb[sheet].iter_rows(values_only=True)]
        if sheet in TEXT_SHEETS:
            body = [r for r in rows[1:] if any(v not in (None, "") for v in r)]
            if sheet == "meta":
                model.meta = {
                    str(r[0]): "" if len(r) < 2 or r[1] is None else str(r[1]) for r in body
                }
            else:
                model.provenance = [str(r[0]) for r in body if r and r[0] is not None]
            continue
        table, numbers = _read_sheet(sheet, rows, path)
        if table.names or sheet in TABLES:  # an empty sheet of no known table is skipped
            tables[sheet], row_numbers[sheet] = table, numbers
    model.tables = tables
    model.__post_init__()
    from ._convert import require_consistent

    def locate(table: str, row: int):
        rows = row_numbers.get(table, [])
        cell = f" cell A{rows[row]}" if 0 <= row < len(rows) else ""
        return path, f"sheet '{table}'{cell}"

    return require_consistent(model, locate)


def _place(sheet: str, col: int, row: int) -> str:
    return f"sheet '{sheet}' cell {_col_letter(col)}{row}"


def _read_sheet(sheet: str, rows: list[tuple], path: str) -> Table:
    if not rows or not any(v not in (None, "") for v in rows[0]):
        if sheet in TABLES:
            raise InputError("no header row (row 1 is empty)", path, _place(sheet, 0, 1))
        return Table(), []
    head = list(rows[0])
    while head and head[-1] in (None, ""):
        head.pop()
    names = []
    for k, h in enumerate(head):
        m = _HEAD.match(str(h)) if h is not None else None
        if m is None or not m.group(1):
            raise InputError("empty or malformed column header", path, _place(sheet, k, 1))
        names.append(m.group(1))
    ragged = any(c.kind == "ragged" for c in TABLES.get(sheet, []))
    fixed = names
    if ragged:
        k = names.index("n") if "n" in names else len(names)
        fixed = names[:k]
    present = fixed + (["nodes"] if ragged and "n" in names else [])
    miss = missing_columns(sheet, present)
    if miss:
        order = [c.name for c in TABLES[sheet]]
        want = order.index(miss[0])
        col = len(fixed) if miss[0] == "nodes" else want
        raise InputError(
            f"missing column '{miss[0]}' (header: {', '.join(map(str, head)) or 'empty'})",
            path,
            _place(sheet, min(col, len(head)), 1),
        )
    if len(set(fixed)) != len(fixed):
        dup = next(c for c in fixed if fixed.count(c) > 1)
        raise InputError(f"column '{dup}' appears twice", path, _place(sheet, fixed.index(dup), 1))
    # data rows (row numbers are 1-based sheet rows); drop fully empty rows
    body = [(k + 2, r) for k, r in enumerate(rows[1:]) if any(v not in (None, "") for v in r)]
    numbers = [b[0] for b in body]
    data = [b[1] for b in body]
    table = Table()
    for c, name in enumerate(fixed):
        col = [r[c] if c < len(r) else None for r in data]
        kind = kind_of(sheet, name, None) if _known(sheet, name) else _infer(col)
        table[name] = _convert(col, kind, sheet, c, numbers, path, name)
    if ragged:
        table["nodes"] = _read_ragged(data, len(fixed), sheet, numbers, path)
    return table, numbers


def _known(sheet: str, name: str) -> bool:
    return any(c.name == name for c in TABLES.get(sheet, []))


def _infer(col: list) -> str:
    vals = [v for v in col if v is not None]
    if vals and all(isinstance(v, int | bool) for v in vals):
        return "int"
    if vals and all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
        return "float"
    return "str"


def _convert(
    col: list, kind: str, sheet: str, c: int, numbers: list[int], path: str, name: str = "n"
):
    if kind in ("str", "tags"):
        out = []
        for v in col:
            if v is None:
                out.append("")
            elif isinstance(v, float) and v.is_integer():
                out.append(str(int(v)))
            else:
                out.append(str(v))
        return np.array(out, dtype=str) if out else np.zeros(0, "<U1")
    dt = np.int64 if kind == "int" else float
    try:
        a = np.array(col, dtype=dt) if col else np.zeros(0, dt)
        ok = all(isinstance(v, int | float) and not isinstance(v, bool) for v in col)
        finite = kind == "float" and (sheet != "nodes" or np.isfinite(a).all())
        if ok and (finite or kind == "int" and _integral(col)):
            return a
    except (TypeError, ValueError, OverflowError):
        pass
    for k, v in enumerate(col):
        place = _place(sheet, c, numbers[k])
        if v is None:
            raise InputError(f"column '{name}': empty cell where a number is needed", path, place)
        try:
            if kind == "int" and isinstance(v, float) and not v.is_integer():
                raise ValueError
            x = float(v) if kind == "float" else int(float(v)) if _int_like(v) else int(v)
        except (TypeError, ValueError, OverflowError):
            what = "an integer" if kind == "int" else "a number"
            raise InputError(f"column '{name}' must be {what}, got {v!r}", path, place) from None
        if kind == "float" and not np.isfinite(x) and sheet == "nodes":
            raise InputError(f"column '{name}' must be finite, got {v!r}", path, place)
    return np.array([float(v) if kind == "float" else int(float(v)) for v in col], dtype=dt)


def _int_like(v) -> bool:
    return isinstance(v, float) and v.is_integer()


def _integral(col: list) -> bool:
    return all(isinstance(v, int) or (isinstance(v, float) and v.is_integer()) for v in col)


def _read_ragged(data: list[tuple], at: int, sheet: str, numbers: list[int], path: str) -> Ragged:
    counts = _convert(
        [r[at] if at < len(r) else None for r in data], "int", sheet, at, numbers, path
    )
    offsets = np.zeros(len(data) + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    values = np.zeros(int(offsets[-1]), np.int64)
    for k, (r, n) in enumerate(zip(data, counts.tolist(), strict=True)):
        if n < 0:
            raise InputError(
                "vertex count must not be negative", path, _place(sheet, at, numbers[k])
            )
        vs = list(r[at + 1 : at + 1 + n])
        if len(vs) < n or any(v is None for v in vs):
            miss = at + 1 + next((q for q, v in enumerate(vs) if v is None), len(vs))
            raise InputError(
                f"row lists {n} vertices but cell {_col_letter(miss)}{numbers[k]} is empty",
                path,
                _place(sheet, miss, numbers[k]),
            )
        for q, v in enumerate(vs):
            if not (isinstance(v, int) or _int_like(v)):
                raise InputError(
                    f"node id must be an integer, got {v!r}",
                    path,
                    _place(sheet, at + 1 + q, numbers[k]),
                )
        values[offsets[k] : offsets[k + 1]] = vs
    return Ragged(offsets, values)
