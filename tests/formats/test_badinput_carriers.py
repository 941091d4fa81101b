"""Broken inputs, tried the way a new user would: through ``cw-convert`` in a subprocess.

Each must end with exit status 2 and exactly one line on stderr that names the file and
the place (line, sheet/cell, DXF entity), with no traceback, and must leave an existing
output file byte-identical.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

GOOD_NODES = "id x y z tags\n1 0 0 0 bottom\n2 1 0 0 -\n3 1 1 0 top\n"


def native(nodes_body: str = GOOD_NODES, lines: str = "", count: int | None = None) -> str:
    n = count if count is not None else len(nodes_body.strip().split("\n")) - 1
    text = f"cellwall-model 1\n[nodes] {n}\n{nodes_body}"
    if lines:
        k = len(lines.strip().split("\n")) - 1
        text += f"[lines] {k}\n{lines}"
    return text + "[end]\n"


def xlsx_bytes(tmp: Path, sheets: dict[str, list[list]]) -> bytes:
    import openpyxl

    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for name, rows in sheets.items():
        ws = wb.create_sheet(name)
        for r in rows:
            ws.append(r)
    p = tmp / "_scratch.xlsx"
    wb.save(p)
    data = p.read_bytes()
    p.unlink()
    return data


def dxf_bytes_missing_node(tmp: Path) -> bytes:
    """A cellwall DXF whose LINE names a node that has no POINT."""
    from cellwall.formats.dxf import dxf_text
    from cellwall.formats.model import Model

    m = Model.from_arrays([1, 2, 3], [(0, 0, 0), (1, 0, 0), (1, 1, 0)], lines=[(1, 2), (2, 3)])
    text = dxf_text(m)
    # drop the POINT of node 3: its record ends with 'node\n1071\n3\n'
    start = text.index("  0\nPOINT\n", text.index("1071\n2\n"))
    end = text.index("  0\n", start + 4)
    return (text[:start] + text[end:]).encode()


# name, input file name, content (bytes or a builder of tmp), expected place text
CASES = [
    (
        "truncated native file",
        "m.txt",
        b"cellwall-model 1\n[nodes] 3\nid x y z tags\n1 0 0 0 -\n2 1 0 0 -\n",
        "m.txt:5:",
    ),
    (
        "wrong column count",
        "m.txt",
        native("id x y z tags\n1 0 0 0 -\n2 1 0 -\n3 1 1 0 -\n").encode(),
        "m.txt:5:",
    ),
    (
        "text in a number column",
        "m.txt",
        native("id x y z tags\n1 0 0 0 -\n2 one 0 0 -\n3 1 1 0 -\n").encode(),
        "m.txt:5:",
    ),
    (
        "NaN coordinate",
        "m.txt",
        native("id x y z tags\n1 0 0 0 -\n2 1 nan 0 -\n3 1 1 0 -\n").encode(),
        "m.txt:5:",
    ),
    (
        "infinite coordinate in a nodal coordinate list",
        "w.nodes",
        {"w.nodes": b"1 0 0 0\n2 1 0 inf\n", "w.conn": b"element 1 beam 1 2\n"},
        "w.nodes:2:",
    ),
    (
        "line naming a missing node",
        "m.txt",
        native(lines="id i j section\n1 1 2 A\n2 2 9 A\n").encode(),
        "m.txt:10:",
    ),
    (
        "duplicate node ids",
        "m.txt",
        native("id x y z tags\n1 0 0 0 -\n2 1 0 0 -\n2 1 1 0 -\n").encode(),
        "m.txt:6:",
    ),
    ("empty file", "m.txt", b"", "m.txt:"),
    ("binary garbage", "m.txt", bytes(range(256)) * 8, "m.txt:1:"),
    ("a DXF that is not DXF", "m.dxf", b"hello, this is a memo\nnot a drawing\n", "m.dxf"),
    ("a truncated DXF", "m.dxf", lambda tmp: dxf_bytes_missing_node(tmp)[:3000], "m.dxf:"),
    ("a DXF line naming a missing node", "m.dxf", dxf_bytes_missing_node, "LINE entity #"),
    (
        "xlsx without a nodes sheet",
        "m.xlsx",
        lambda tmp: xlsx_bytes(tmp, {"points": [["id", "x"], [1, 0.0]]}),
        "m.xlsx: sheet 'nodes'",
    ),
    (
        "xlsx nodes sheet missing the x header",
        "m.xlsx",
        lambda tmp: xlsx_bytes(tmp, {"nodes": [["id", "y [m]", "z [m]", "tags"], [1, 0, 0, ""]]}),
        "m.xlsx: sheet 'nodes' cell B1",
    ),
    (
        "xlsx text in a number cell",
        "m.xlsx",
        lambda tmp: xlsx_bytes(
            tmp,
            {
                "nodes": [
                    ["id", "x [m]", "y [m]", "z [m]", "tags"],
                    [1, 0, 0, 0, ""],
                    [2, 1, "1,5", 0, ""],
                ]
            },
        ),
        "m.xlsx: sheet 'nodes' cell C3",
    ),
    ("xlsx that is not a workbook", "m.xlsx", b"PK\x03\x04 broken zip", "m.xlsx:"),
    (
        "connectivity list with an unknown element type",
        "w.nodes",
        {
            "w.nodes": b"1 0 0 0\n2 1 0 0\n3 1 1 0\n",
            "w.conn": b"element 1 beam 1 2\nelement 2 tria 1 2 3\n",
        },
        "w.conn:2:",
    ),
    (
        "connectivity list without its nodal coordinate list",
        "w.conn",
        {"w.conn": b"element 1 beam 1 2\n"},
        "w.nodes:",
    ),
    ("VTU that is not VTU", "m.vtu", b"<html><body>no mesh</body></html>\n", "m.vtu:"),
    ("a path that does not exist", None, None, "nowhere.txt:"),
]


def _cw_convert() -> list[str]:
    exe = Path(sys.executable).with_name("cw-convert")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "cellwall.tools.convert"]


@pytest.mark.parametrize("name,fname,content,place", CASES, ids=[c[0] for c in CASES])
def test_bad_input_exit_2_one_line_output_untouched(tmp_path, name, fname, content, place):
    if fname is None:
        src = tmp_path / "nowhere.txt"
    else:
        src = tmp_path / fname
        if callable(content):
            content = content(tmp_path)
        files = content if isinstance(content, dict) else {fname: content}
        for f, data in files.items():
            (tmp_path / f).write_bytes(data)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    out = tmp_path / "existing.txt"
    out.write_bytes(b"precious output, must survive\n")
    r = subprocess.run(
        [*_cw_convert(), str(src), "-o", str(out)], capture_output=True, text=True, timeout=60
    )
    lines = r.stderr.strip().split("\n")
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert lines[0].startswith("cw-convert: error: "), r.stderr
    assert str(tmp_path) in lines[0] and place in lines[0], lines[0]
    assert out.read_bytes() == b"precious output, must survive\n"
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p != out} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*before, out.name])
