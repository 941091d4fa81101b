"""The openpyxl workbook writer cellwall used before formats/workbook.py, kept here only
as the benchmark's baseline (bench_carriers.py measures both in the same run)."""

from __future__ import annotations

import math
import re
import warnings
from contextlib import contextmanager

import numpy as np

from cellwall.formats._convert import no_gc
from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Ragged, Table
from cellwall.formats.schema import kind_of, unit_of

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
