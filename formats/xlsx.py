"""Excel workbooks: one sheet per table, as in the thesis's workbook flow (App. B).

Each table of the model becomes a sheet of the same name, in the model's order (nodes,
lines, cells, then the others), followed by ``meta`` (key, value) and ``provenance``
(command) when present. The layout (header ``name [unit]``, frozen, Excel table
``T_<sheet>``, fitted widths, number formats by unit, NaN as an empty cell) and what
xlsx cannot hold (refused) are :mod:`cellwall.formats.workbook`'s. The ragged cell vertex
list is spread over columns ``n v1 v2 ...`` (count, then the node ids). A table of more
rows than a sheet holds goes on to sheets ``name (2)``, ``name (3)``, ... (a warning
says so), joined again on reading.

Reading (openpyxl) strips the units, ignores empty rows, takes an empty text cell as an
empty string and an empty number cell outside ``nodes`` as NaN, reads ``inf``/``-inf``
and integers written as text, and gives support DOFs typed as numbers their zeros back.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from ._convert import no_gc
from .errors import InputError
from .model import Model, Ragged, Table
from .schema import TABLES, kind_of, missing_columns, unit_of
from .workbook import Column, Workbook, col_letter

TEXT_SHEETS = {"meta": ("key", "value"), "provenance": ("command",)}
MAX_SHEET_NAME = 31  # characters of a sheet's name (Excel)
_BIG_INT = re.compile(r"-?[1-9][0-9]{15,}")  # integers written as text (beyond 2**53)
_HEAD = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[[^\]]*\])?\s*$")


def _col_letter(k: int) -> str:
    return col_letter(k)


# Display formats of metre columns that hold small values (the cell keeps every digit).
SMALL_LENGTHS = {"displacements", "modes"}


# -- writing -------------------------------------------------------------------------------
def write_xlsx(model: Model, path: str) -> None:
    """Write ``model`` as a workbook at ``path`` (streamed from the column arrays). A
    table longer than a sheet goes on to sheets ``name (2)``, ``name (3)``, ... (said
    in a warning), which :func:`read_xlsx` joins again."""
    from . import workbook

    per_sheet = workbook.MAX_ROWS - 1  # below the header
    parts: dict[str, int] = {}
    for name, table in model.tables.items():  # at once, before any work
        k = -(-len(table) // per_sheet) if len(table) else 1
        if k > 1 and len(_part_name(name, k)) > MAX_SHEET_NAME:
            raise InputError(
                f"{len(table):,} rows: an xlsx sheet holds at most {per_sheet:,} rows below "
                f"its header, and the sheets of the rest would be named beyond Excel's "
                f"{MAX_SHEET_NAME} characters ('{_part_name(name, k)}'); write this model as "
                "native text (.txt) or .cwz instead",
                None,
                f"table [{name}]",
            )
        parts[name] = k
    wb = Workbook()
    names = [*model.tables]
    for special in TEXT_SHEETS:
        if (
            special in names
            and (special != "meta" or model.meta)
            and (special != "provenance" or model.provenance)
        ):
            raise InputError(
                f"a table named '{special}' would clash with the workbook's {special} sheet",
                None,
                f"table [{special}]",
            )
    for name, table in model.tables.items():
        k = parts[name]
        if k == 1:
            wb.add(name, _sheet_columns(name, table))
            continue
        sheets = [_part_name(name, j) for j in range(1, k + 1)]
        warnings.warn(
            f"table [{name}] has {len(table):,} rows, more than an xlsx sheet holds "
            f"({per_sheet:,} below the header): written over {k} sheets "
            f"({', '.join(sheets)}), which cellwall reads back as one table",
            stacklevel=2,
        )
        for j, sheet in enumerate(sheets):
            rows = _row_range(table, j * per_sheet, min(len(table), (j + 1) * per_sheet))
            wb.add(sheet, _sheet_columns(name, rows))
    lost = [k for k, v in model.meta.items() if k == "" and str(v) == ""]
    lost += [p for p in model.provenance if p == ""]
    if lost:
        warnings.warn(
            "an empty meta entry or provenance line is an empty row, which xlsx does not "
            "carry: it is left out",
            stacklevel=2,
        )
    if model.meta:
        keys = list(model.meta)
        wb.add(
            "meta",
            [
                Column("key", np.array(keys, dtype=str)),
                Column("value", np.array([str(model.meta[k]) for k in keys], dtype=str)),
            ],
        )
    if model.provenance:
        wb.add("provenance", [Column("command", np.array(list(model.provenance), dtype=str))])
    wb.save(path)


_PART = re.compile(r"(.+) \((\d+)\)\Z")


def _part_name(table: str, k: int) -> str:
    """The sheet of part ``k`` (1, 2, ...) of a table longer than a sheet."""
    return table if k == 1 else f"{table} ({k})"


def _row_range(table: Table, a: int, b: int) -> Table:
    """Rows ``a:b`` of ``table`` (views; a ragged column re-based)."""
    out = {}
    for c, v in table.columns.items():
        if isinstance(v, Ragged):
            o = v.offsets
            out[c] = Ragged(o[a : b + 1] - o[a], v.values[o[a] : o[b]])
        else:
            out[c] = v[a:b]
    return Table(out)


def _join(parts: list[Table]) -> Table:
    """The rows of ``parts`` (tables of the same columns) one after another."""
    out = {}
    for c in parts[0].names:
        cols = [t[c] for t in parts]
        if isinstance(cols[0], Ragged):
            shift = np.cumsum([len(r.values) for r in cols[:-1]])  # values before each part
            later = [r.offsets[1:] + d for r, d in zip(cols[1:], shift, strict=True)]
            offsets = [cols[0].offsets, *later]
            out[c] = Ragged(np.concatenate(offsets), np.concatenate([r.values for r in cols]))
        else:
            out[c] = np.concatenate(cols)
    return Table(out)


def _sheet_columns(name: str, table: Table) -> list[Column]:
    out = []
    for c in table.names:
        v = table[c]
        kind = kind_of(name, c, v)
        if kind == "ragged":
            out += _ragged_columns(v)
            continue
        unit = unit_of(name, c)
        fmt = "0.000000" if unit == "m" and name in SMALL_LENGTHS else None
        if kind in ("str", "tags"):
            v = np.asarray(v, dtype=str)
            if name not in TABLES and len(v) and all(map(_BIG_INT.fullmatch, np.unique(v))):
                warnings.warn(
                    f"table [{name}] column '{c}' holds only integers of 16 digits or more as "
                    "text: xlsx reads it back as integers",
                    stacklevel=3,
                )
        elif kind == "int":
            v = np.asarray(v, dtype=np.int64)
        else:
            v = np.asarray(v, dtype=float)
            if name not in TABLES and len(v) and not np.isfinite(v).any():
                warnings.warn(
                    f"table [{name}] column '{c}' holds no finite number: xlsx does not "
                    "carry its kind, it reads back as text",
                    stacklevel=3,
                )
        out.append(Column(c, v, unit, fmt))
    return out


def _ragged_columns(rag: Ragged) -> list[Column]:
    """The vertex lists spread over ``n v1 v2 ...`` (count, then the node ids)."""
    counts = rag.counts
    width = int(counts.max(initial=0))
    cols = [Column("n", counts.astype(np.int64))]
    if width:
        dense = np.zeros((len(rag), width), np.int64)
        rows = rag.row_ids()
        pos = np.arange(len(rag.values)) - rag.offsets[rows]
        dense[rows, pos] = rag.values
        used = np.arange(width)[None, :] < counts[:, None]
        for k in range(width):
            cols.append(Column(f"v{k + 1}", np.ma.array(dense[:, k], mask=~used[:, k])))
    return cols


# -- reading -------------------------------------------------------------------------------
def read_xlsx(path: str) -> Model:
    """Read a workbook written by :func:`write_xlsx` (or laid out the same way by hand)."""
    import zipfile

    from .workbook import open_own

    own = open_own(path)  # written by cellwall and not re-saved: parsed directly
    if own is not None:
        import zlib

        try:
            with no_gc():
                return _read_workbook(own, path)
        except (zipfile.BadZipFile, zlib.error, EOFError, KeyError, IndexError) as e:
            msg = " ".join(str(e).split()) or type(e).__name__
            raise InputError(f"not an xlsx workbook ({msg})", path) from None
        finally:
            own.close()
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
    pieces: dict[str, list[Table]] = {}  # a table's sheets, when it is longer than one
    parts: dict[str, int] = {}
    row_numbers: dict[str, list[tuple[str, int]]] = {}
    for sheet in names:
        rows = [r for r in wb[sheet].iter_rows(values_only=True)]
        if sheet in TEXT_SHEETS:
            body = [r for r in rows[1:] if any(v not in (None, "") for v in r)]
            if sheet == "meta":
                model.meta = {
                    "" if r[0] is None else str(r[0]): ""
                    if len(r) < 2 or r[1] is None
                    else str(r[1])
                    for r in body
                }
            else:
                model.provenance = [str(r[0]) for r in body if r and r[0] is not None]
            continue
        part = _PART.match(sheet)
        if part and part.group(1) in tables and int(part.group(2)) == parts[part.group(1)] + 1:
            # the next part of a table longer than a sheet: read as that table's rows
            base = part.group(1)
            table, numbers = _read_sheet(base, rows, path, shown=sheet)
            if table.names != tables[base].names:
                raise InputError(
                    f"the columns differ from sheet '{base}''s ({', '.join(table.names)})",
                    path,
                    f"sheet '{sheet}' row 1",
                )
            pieces[base].append(table)
            row_numbers[base] += [(sheet, r) for r in numbers]
            parts[base] += 1
            continue
        table, numbers = _read_sheet(sheet, rows, path)
        if table.names or sheet in TABLES:  # an empty sheet of no known table is skipped
            tables[sheet], pieces[sheet], parts[sheet] = table, [table], 1
            row_numbers[sheet] = [(sheet, r) for r in numbers]
    for name, p in pieces.items():
        if len(p) > 1:
            tables[name] = _join(p)
    model.tables = tables
    model.__post_init__()
    from ._convert import require_consistent

    def locate(table: str, row: int):
        rows = row_numbers.get(table, [])
        if 0 <= row < len(rows):
            sheet, number = rows[row]
            return path, f"sheet '{sheet}' cell A{number}"
        return path, f"sheet '{table}'"

    return require_consistent(model, locate)


def _place(sheet: str, col: int, row: int) -> str:
    return f"sheet '{sheet}' cell {_col_letter(col)}{row}"


def _read_sheet(sheet: str, rows: list[tuple], path: str, shown: str | None = None) -> Table:
    """The table of sheet ``shown`` (default ``sheet``) read as table ``sheet``."""
    shown = shown or sheet
    if not rows or not any(v not in (None, "") for v in rows[0]):
        if sheet in TABLES:
            raise InputError("no header row (row 1 is empty)", path, _place(shown, 0, 1))
        return Table(), []
    head = list(rows[0])
    while head and head[-1] in (None, ""):
        head.pop()
    names = []
    for k, h in enumerate(head):
        m = _HEAD.match(str(h)) if h is not None else None
        if m is None or not m.group(1):
            raise InputError("empty or malformed column header", path, _place(shown, k, 1))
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
            _place(shown, min(col, len(head)), 1),
        )
    if len(set(fixed)) != len(fixed):
        dup = next(c for c in fixed if fixed.count(c) > 1)
        raise InputError(f"column '{dup}' appears twice", path, _place(shown, fixed.index(dup), 1))
    # data rows (row numbers are 1-based sheet rows); drop fully empty rows
    body = [(k + 2, r) for k, r in enumerate(rows[1:]) if any(v not in (None, "") for v in r)]
    numbers = [b[0] for b in body]
    data = [b[1] for b in body]
    table = Table()
    for c, name in enumerate(fixed):
        col = [r[c] if c < len(r) else None for r in data]
        kind = kind_of(sheet, name, None) if _known(sheet, name) else _infer(col)
        table[name] = _convert(col, kind, sheet, c, numbers, path, name, shown)
    if ragged:
        table["nodes"] = _read_ragged(data, len(fixed), sheet, numbers, path, shown)
    return table, numbers


def _known(sheet: str, name: str) -> bool:
    return any(c.name == name for c in TABLES.get(sheet, []))


def _infer(col: list) -> str:
    """The kind of a column of a table outside the schema, from its cells (the writer
    puts integers beyond 2**53 and infinities as text into number columns)."""
    vals = [v for v in col if v is not None]
    if not vals:
        return "str"
    nums = [v for v in vals if type(v) in (int, float)]
    texts = [v for v in vals if isinstance(v, str)]
    if len(nums) + len(texts) != len(vals):
        return "str"
    if all(type(v) is int for v in nums) and all(_BIG_INT.fullmatch(t) for t in texts):
        return "int"  # a column of only such texts too (see the writer's warning)
    if not nums:
        return "str"
    if any(type(v) is float for v in nums) and all(t in ("inf", "-inf") for t in texts):
        return "float"
    return "str"


def _convert(
    col: list,
    kind: str,
    sheet: str,
    c: int,
    numbers: list[int],
    path: str,
    name: str = "n",
    shown: str | None = None,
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
        if sheet == "supports" and name == "dofs":
            _dofs_typed_as_numbers(out, col, c, numbers, path)
        return np.array(out, dtype=str) if out else np.zeros(0, "<U1")
    dt = np.int64 if kind == "int" else float
    try:
        ok = all(type(v) in (int, float) for v in col)
        if ok and kind == "float":
            a = np.array(col, dtype=float) if col else np.zeros(0, float)
            if sheet != "nodes" or np.isfinite(a).all():
                return a
        if ok and kind == "int" and _integral(col):
            return np.array(col, dtype=np.int64) if col else np.zeros(0, np.int64)
    except (TypeError, ValueError, OverflowError):
        pass
    out = []
    for k, v in enumerate(col):
        place = _place(shown or sheet, c, numbers[k])
        if v is None:
            if kind == "float" and sheet != "nodes":  # an empty cell is a missing value
                out.append(np.nan)
                continue
            raise InputError(f"column '{name}': empty cell where a number is needed", path, place)
        try:
            if isinstance(v, bool):
                raise ValueError
            if kind == "float":
                x = float(v)
            elif isinstance(v, float):
                if not v.is_integer():
                    raise ValueError
                x = int(v)
            else:
                x = int(v)  # an int, or the text of one (integers beyond 2**53)
            if kind == "int" and not -(2**63) <= x < 2**63:
                raise OverflowError
        except (TypeError, ValueError, OverflowError):
            what = "an integer" if kind == "int" else "a number"
            raise InputError(f"column '{name}' must be {what}, got {v!r}", path, place) from None
        if kind == "float" and not np.isfinite(x) and sheet == "nodes":
            raise InputError(f"column '{name}' must be finite, got {v!r}", path, place)
        out.append(x)
    return np.array(out, dtype=dt) if out else np.zeros(0, dt)


def _dofs_typed_as_numbers(out: list[str], col: list, c: int, numbers: list[int], path: str):
    """Support DOFs are six 0/1 digits; a spreadsheet that took ``010000`` for the number
    10000 dropped the leading zeros: put them back (said as a warning), or refuse."""
    for k, v in enumerate(col):
        if not isinstance(v, int | float) or isinstance(v, bool):
            continue
        place = _place("supports", c, numbers[k])
        digits = out[k]
        if (
            not (isinstance(v, int) or v.is_integer())
            or len(digits) > 6
            or set(digits)
            - {
                "0",
                "1",
            }
        ):
            raise InputError(
                f"column 'dofs' must be six 0/1 digits (ux uy uz rx ry rz), got the number {v!r}",
                path,
                place,
            )
        if len(digits) < 6:
            out[k] = digits.zfill(6)
            warnings.warn(
                f"{path}: {place}: dofs {v!r} is a number (a spreadsheet dropped its leading "
                f"zeros): read as {out[k]}",
                stacklevel=2,
            )


def _int_like(v) -> bool:
    return isinstance(v, float) and v.is_integer()


def _integral(col: list) -> bool:
    return all(isinstance(v, int) or (isinstance(v, float) and v.is_integer()) for v in col)


def _read_ragged(
    data: list[tuple], at: int, sheet: str, numbers: list[int], path: str, shown: str | None = None
) -> Ragged:
    shown = shown or sheet
    counts = _convert(
        [r[at] if at < len(r) else None for r in data], "int", sheet, at, numbers, path, shown=shown
    )
    offsets = np.zeros(len(data) + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    values = np.zeros(int(offsets[-1]), np.int64)
    for k, (r, n) in enumerate(zip(data, counts.tolist(), strict=True)):
        if n < 0:
            raise InputError(
                "vertex count must not be negative", path, _place(shown, at, numbers[k])
            )
        vs = list(r[at + 1 : at + 1 + n])
        if len(vs) < n or any(v is None for v in vs):
            miss = at + 1 + next((q for q, v in enumerate(vs) if v is None), len(vs))
            raise InputError(
                f"row lists {n} vertices but cell {_col_letter(miss)}{numbers[k]} is empty",
                path,
                _place(shown, miss, numbers[k]),
            )
        for q, v in enumerate(vs):
            if isinstance(v, str) and _BIG_INT.fullmatch(v):
                vs[q] = v = int(v)  # beyond 2**53: written as text
            if not (isinstance(v, int) or _int_like(v)):
                raise InputError(
                    f"node id must be an integer, got {v!r}",
                    path,
                    _place(shown, at + 1 + q, numbers[k]),
                )
        values[offsets[k] : offsets[k + 1]] = vs
    return Ragged(offsets, values)
