"""The compact binary carrier (``.cwz``): the native model's columns as one numpy
``.npz`` archive plus its layout, meta and provenance as JSON.

It carries exactly what the native text carries (every table, column kind, meta and
provenance) and reads and writes at the speed of numpy's own files; see
``docs/formats.md``. Text columns are stored as their distinct values and an index.
"""

from __future__ import annotations

import json
import zipfile

import numpy as np

from .errors import InputError
from .model import Model, Ragged, Table
from .schema import kind_of
from .validate import require_valid

FORMAT = "cellwall-model-cwz"
VERSION = 1
LAYOUT = "layout"


def write_cwz(model: Model, path: str) -> None:
    """Write ``model`` to ``path`` (an uncompressed ``.npz`` archive, no pickles)."""
    arrays: dict[str, np.ndarray] = {}
    tables = []
    for t, (name, table) in enumerate(model.tables.items()):
        cols = []
        for c, cname in enumerate(table.names):
            v = table[cname]
            key = f"t{t}c{c}"
            kind = kind_of(name, cname, v)
            if kind == "ragged":
                arrays[key + "o"] = np.asarray(v.offsets, np.int64)
                arrays[key + "v"] = np.asarray(v.values, np.int64)
            elif kind in ("str", "tags"):
                kind = "str"
                uniq, inv = np.unique(np.asarray(v, dtype=str), return_inverse=True)
                arrays[key + "u"] = uniq
                arrays[key + "k"] = inv.ravel().astype(np.int32 if len(uniq) < 2**31 else np.int64)
            else:
                kind = "int" if kind == "int" else "float"
                arrays[key] = np.asarray(v, dtype=np.int64 if kind == "int" else np.float64)
            cols.append({"name": cname, "kind": kind})
        tables.append({"name": name, "rows": len(table), "columns": cols})
    layout = {
        "format": FORMAT,
        "version": VERSION,
        "tables": tables,
        "meta": {str(k): str(v) for k, v in model.meta.items()},
        "provenance": [str(p) for p in model.provenance],
    }
    arrays[LAYOUT] = np.frombuffer(json.dumps(layout).encode("utf-8"), np.uint8)
    with open(path, "wb") as f:
        np.savez(f, allow_pickle=False, **arrays)


def read_cwz(path: str, validate: bool = True) -> Model:
    """Read a ``.cwz`` file; a broken or foreign file raises :class:`InputError`."""
    try:
        with np.load(path, allow_pickle=False) as z:
            if LAYOUT not in z.files:
                raise InputError("not a cellwall binary model (no layout)", path)
            layout = _layout(z[LAYOUT], path)
            model = Model(tables={})
            for t, spec in enumerate(layout["tables"]):
                model.tables[spec["name"]] = _table(z, t, spec, path)
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except (KeyError, TypeError, AttributeError):
        raise InputError("not a cellwall binary model (incomplete layout)", path) from None
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as e:
        what = f"{e.__class__.__name__}: {e}"
        raise InputError(f"not a cellwall binary model ({what})", path) from None
    model.meta = dict(layout.get("meta", {}))
    model.provenance = list(layout.get("provenance", []))
    model.__post_init__()
    if validate:
        try:
            require_valid(model, locate=lambda t, r: f"table {t} row {r + 1}" if r >= 0 else t)
        except InputError as e:
            raise e.located(path) from None
    return model


def _layout(raw: np.ndarray, path: str) -> dict:
    try:
        layout = json.loads(raw.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise InputError("not a cellwall binary model (layout is not JSON)", path) from None
    if not isinstance(layout, dict) or layout.get("format") != FORMAT:
        raise InputError(f"not a cellwall binary model (format is not {FORMAT})", path)
    if not isinstance(layout.get("version"), int) or layout["version"] > VERSION:
        raise InputError(
            f"binary format version {layout.get('version')} is newer than this program "
            f"reads ({VERSION})",
            path,
        )
    return layout


def _table(z, t: int, spec: dict, path: str) -> Table:
    name, rows = spec["name"], int(spec["rows"])
    cols = {}
    for c, col in enumerate(spec["columns"]):
        key, cname, kind = f"t{t}c{c}", col["name"], col["kind"]
        where = f"table {name} column {cname}"
        try:
            if kind == "ragged":
                off, val = z[key + "o"], z[key + "v"]
                ok = len(off) == rows + 1 and off[0] == 0 and off[-1] == len(val)
                ok = ok and bool((np.diff(off) >= 0).all())
                v = Ragged(off.astype(np.int64), val.astype(np.int64)) if ok else None
            elif kind == "str":
                uniq, k = z[key + "u"], z[key + "k"]
                ok = len(k) == rows and (len(k) == 0 or 0 <= k.min() <= k.max() < len(uniq))
                v = uniq[k] if ok else None
            else:
                v = z[key]
                want = "iu" if kind == "int" else "f"
                ok = len(v) == rows and v.ndim == 1 and v.dtype.kind in want
        except KeyError:
            raise InputError(f"{where}: its array is missing", path) from None
        if not ok:
            raise InputError(f"{where}: its arrays do not match {rows} rows", path)
        cols[cname] = v
    return Table(cols)
