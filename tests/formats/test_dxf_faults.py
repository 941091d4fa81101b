"""Broken DXF files through ``cw-convert`` in a subprocess, as a user meets them.

Each fault must end with exit status 2 and exactly one stderr line
``cw-convert: error: FILE[:PLACE]: message`` naming the file and, where there is one, the
place (the line of the DXF group code at fault, the entity handle, the header variable),
with no traceback; the input stays byte-identical and no output (nor a temporary file)
is created. Where a case names a line, the test checks that the line holds the token
that was broken, found in the file independently of the reader.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import ezdxf
import pytest

from cellwall.formats._samples import tagged_model
from cellwall.formats.dxf import dxf_text

EXE = str(Path(sys.executable).with_name("cw-convert"))


def cellwall_text() -> str:
    return dxf_text(tagged_model())


def drawing(build, version: str = "R2010", units: int | None = 6) -> bytes:
    """A DXF made by ezdxf: ``build(doc, msp)`` draws into it."""
    doc = ezdxf.new(version)
    if units is not None:
        doc.header["$INSUNITS"] = units
    build(doc, doc.modelspace())
    import io

    buf = io.StringIO()
    doc.write(buf)
    return buf.getvalue().encode()


def frame(doc, msp) -> None:
    msp.add_line((0, 0, 0), (4, 0, 0))
    msp.add_line((4, 0, 0), (4, 3, 0))


def replace_value(text: str, code: str, old: str, new: str) -> str:
    """``text`` with the first value ``old`` of group code ``code`` set to ``new``."""
    pat = f"\n{code}\n{old}\n"
    assert pat in text, pat
    return text.replace(pat, f"\n{code}\n{new}\n", 1)


def line_of(data: bytes, token: str, after: str | None = None) -> int:
    """1-based line number of the first line equal to ``token`` (after line ``after``)."""
    lines = data.decode("latin-1").split("\n")
    start = lines.index(after) if after else 0
    k = next(k for k in range(start, len(lines)) if lines[k].strip() == token)
    return k + 1


def cut(data: bytes, marker: bytes, keep: int = 0) -> bytes:
    at = data.index(marker)
    return data[: at + keep]


def nested_blocks(depth: int):
    def build(doc, msp):
        prev = None
        for k in range(depth):
            blk = doc.blocks.new(f"B{k}")
            blk.add_line((0, 0), (1, 0))
            if prev:
                blk.add_blockref(prev, (0, 1))
            prev = f"B{k}"
        msp.add_blockref(prev, (0, 0))

    return build


def only_text(doc, msp):
    msp.add_text("just a note")
    msp.add_mtext("and more")


def hatch_and_dimension(doc, msp):
    h = msp.add_hatch()
    h.paths.add_polyline_path([(0, 0), (1, 0), (1, 1)])
    msp.add_text("x")


def binary_cut(tmp: Path) -> bytes:
    doc = ezdxf.new("R2010")
    frame(doc, doc.modelspace())
    p = tmp / "_bin.dxf"
    doc.saveas(p, fmt="bin")
    data = p.read_bytes()
    p.unlink()
    return data[: len(data) // 3]


def bad_spline(doc, msp):
    s = msp.add_spline()
    s.dxf.degree = 3  # no control or fit points at all


T = cellwall_text()


def edited(old: str, new: str) -> bytes:
    """The cellwall DXF ``T`` with the first ``old`` replaced by ``new``."""
    assert old in T, old
    return T.replace(old, new, 1).encode()


G = drawing(frame)

# (case id, input bytes or builder of tmp, extra arguments, expected place pattern or
#  a callable giving the expected line number from the input bytes, words of the message)
CASES = [
    ("empty file", b"", [], None, ["empty file"]),
    ("only blanks", b"\n  \n\n", [], None, ["empty file"]),
    ("plain text", b"hello, this is a memo\nnot a drawing\n", [], 1, ["not a DXF"]),
    ("nul bytes", b"\x00\x01\x02binary junk" * 50, [], 1, ["binary data"]),
    (
        "group code not an integer",
        replace_value(G.decode(), "ENTITIES\n  0", "LINE", "LINE\nxx").encode(),
        [],
        lambda d: line_of(d, "xx"),
        ["group code"],
    ),
    (
        "coordinate is text",
        replace_value(
            G.decode(), " 10", "0.0\n 20\n0.0\n 30\n0.0\n 11", "abc\n 20\n0.0\n 30\n0.0\n 11"
        ).encode(),
        [],
        lambda d: line_of(d, "abc") - 1,
        ["needs a number", "abc"],
    ),
    (
        "coordinate nan",
        replace_value(G.decode(), " 11", "4.0", "nan").encode(),
        [],
        lambda d: line_of(d, "nan") - 1,
        ["not finite"],
    ),
    (
        "coordinate inf",
        replace_value(G.decode(), " 21", "3.0", "-inf").encode(),
        [],
        lambda d: line_of(d, "-inf") - 1,
        ["not finite"],
    ),
    (
        "huge coordinate",
        replace_value(G.decode(), " 11", "4.0", "1e300").encode(),
        [],
        lambda d: line_of(d, "1e300") - 1,
        ["out of range"],
    ),
    (
        "unknown version",
        G.replace(b"AC1024", b"AC9999"),
        [],
        lambda d: line_of(d, "AC9999") - 1,
        ["unknown DXF version", "AC9999"],
    ),
    (
        "unknown $INSUNITS code",
        drawing(frame, units=99),
        [],
        "header $INSUNITS",
        ["unknown $INSUNITS code 99"],
    ),
    (
        "truncated in the entities",
        cut(T.encode(), b"1000\nline\n1071\n4\n"),
        [],
        lambda d: len(d.split(b"\n")) - 1,
        ["truncated", "ENTITIES", "LINE entity #"],
    ),
    (
        "truncated in the header",
        cut(T.encode(), b"$EXTMIN"),
        [],
        lambda d: len(d.split(b"\n")) - 1,
        ["truncated", "HEADER"],
    ),
    (
        "truncated in mid pair",
        cut(G, b" 10\n0.0\n", 4),
        [],
        lambda d: len(d.split(b"\n")) - 1,
        ["truncated"],
    ),
    (
        "no EOF marker",
        G[: G.rindex(b"  0\nEOF")],
        [],
        lambda d: len(d.split(b"\n")) - 1,
        ["truncated", "EOF"],
    ),
    (
        "ENDSEC missing",
        G.replace(b"  0\nENDSEC\n  0\nSECTION\n  2\nCLASSES", b"  0\nSECTION\n  2\nCLASSES", 1),
        [],
        lambda d: line_of(d, "CLASSES") - 3,
        ["ENDSEC missing"],
    ),
    (
        "ENDSEC twice",
        G.replace(b"  0\nENDSEC\n", b"  0\nENDSEC\n  0\nENDSEC\n", 1),
        [],
        lambda d: line_of(d, "ENDSEC", after="ENDSEC") + 1,
        ["ENDSEC outside"],
    ),
    (
        "SECTION without its name",
        G.replace(b"  0\nSECTION\n  2\nENTITIES", b"  0\nSECTION\n  8\nENTITIES", 1),
        [],
        lambda d: line_of(d, "ENTITIES") - 3,
        ["SECTION without its name"],
    ),
    ("truncated binary DXF", binary_cut, [], "binary DXF", ["damaged binary DXF"]),
    ("only text", drawing(only_text), [], None, ["no model in the drawing", "1 TEXT", "1 MTEXT"]),
    (
        "unknown entities only",
        drawing(hatch_and_dimension),
        [],
        None,
        ["no model in the drawing", "ignored", "HATCH"],
    ),
    ("blank drawing", drawing(lambda d, m: None), [], None, ["no model", "read nothing"]),
    (
        "blocks nested too deep",
        drawing(nested_blocks(20)),
        [],
        re.compile(r"INSERT entity #\w+ \(INSERT in its block\)"),
        ["nested deeper than 16"],
    ),
    ("unusable SPLINE", drawing(bad_spline), [], re.compile(r"SPLINE entity #\w+"), ["SPLINE"]),
    (
        "cellwall id is text",
        edited("1000\nline\n1071\n4\n", "1000\nline\n1071\nfour\n"),
        [],
        re.compile(r"\d+"),
        ["four"],
    ),
    (
        "cellwall line names a missing node",
        edited("1000\nline\n1071\n1\n1071\n10\n", "1000\nline\n1071\n1\n1071\n777\n"),
        [],
        re.compile(r"LINE entity #[0-9A-F]+"),
        ["777"],
    ),
    (
        "cellwall duplicate node id",
        edited("1000\nnode\n1071\n11\n", "1000\nnode\n1071\n10\n"),
        [],
        re.compile(r"POINT entity #[0-9A-F]+"),
        ["10"],
    ),
    (
        "cellwall cell names a missing node",
        edited(
            "1000\ncell\n1071\n50\n1070\n3\n1071\n21\n", "1000\ncell\n1071\n50\n1070\n3\n1071\n5\n"
        ),
        [],
        re.compile(r"face entity #[0-9A-F]+"),
        ["5"],
    ),
    (
        "cellwall unknown record kind",
        edited("1000\nnode\n1071\n11\n", "1000\nknot\n1071\n11\n"),
        [],
        re.compile(r"POINT entity #[0-9A-F]+"),
        ["knot"],
    ),
    (
        "absurd size in the unit given",
        drawing(lambda d, m: m.add_line((0, 0), (2e5, 0))),
        ["--units", "km"],
        None,
        ["too large"],
    ),
    ("unknown --units", G, ["--units", "furlong"], "option", ["--units must be one of"]),
    ("negative --merge", G, ["--merge", "-1"], "option", ["--merge must be a number >= 0"]),
    ("zero --chord", G, ["--chord", "0"], "option", ["--chord must be a number > 0"]),
    (
        "CRLF line ends, truncated",
        cut(G.replace(b"\n", b"\r\n"), b"AcDbLine"),
        [],
        lambda d: len(d.split(b"\n")) - 1,
        ["truncated"],
    ),
]


@pytest.mark.parametrize(
    ("content", "extra", "place", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_broken_dxf(tmp_path, content, extra, place, words):
    data = content(tmp_path) if callable(content) else content
    src = tmp_path / "in.dxf"
    src.write_bytes(data)
    out = tmp_path / "out.txt"
    r = subprocess.run([EXE, str(src), "-o", str(out), *extra], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    line = lines[0]
    assert line.startswith("cw-convert: error: "), line
    msg = line[len("cw-convert: error: ") :]
    if place == "option":
        pass  # a bad option names the option
    else:
        assert msg.startswith(str(src)), msg
        rest = msg[len(str(src)) :]
        if callable(place) and not isinstance(place, re.Pattern):
            assert rest.startswith(f":{place(data)}: "), (msg, place(data))
        elif isinstance(place, int):
            assert rest.startswith(f":{place}: "), msg
        elif isinstance(place, str):
            assert rest.startswith(f": {place}: "), msg
        elif isinstance(place, re.Pattern):
            assert re.match(r"(:|: )" + place.pattern + ": ", rest), msg
    for w in words:
        assert w in msg, msg
    assert src.read_bytes() == data
    assert not out.exists()
    assert list(tmp_path.glob(".out.txt*")) == []
