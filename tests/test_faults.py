"""The fault battery: bad input, bad options and failing outputs, tried on every command
and carrier the way a user meets them.

Each case must end with exit status 2 and exactly one line on stderr, ``cw-x: error: ...``,
naming the file (or option) and the place, with no traceback; the case's output folder
holds nothing afterwards but a precious file that was there before, unchanged; the
inputs are byte for byte as they were. The commands run in-process (typer's runner), so
the whole battery takes seconds; the few cases that need a real process (a closed stdin,
a size limit on written files) run one.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from cellwall.tools import (
    compare,
    convert,
    grid,
    loads,
    loft,
    members,
    mesh,
    plot,
    solve,
    uvmap,
    view,
)

from .tools.cli_runner import executable as _exe
from .tools.cli_runner import run_installed

APPS = {
    "cw-convert": convert.app,
    "cw-grid": grid.app,
    "cw-mesh": mesh.app,
    "cw-loads": loads.app,
    "cw-solve": solve.app,
    "cw-members": members.app,
    "cw-plot": plot.app,
    "cw-compare": compare.app,
    "cw-loft": loft.app,
    "cw-uvmap": uvmap.app,
    "cw-view": view.app,
}
PRECIOUS = b"precious output, must survive\n"


@dataclass
class Run:
    code: int
    stderr: str


def run(command: str, args: list, stdin: bytes | None = None) -> Run:
    from typer.testing import CliRunner

    r = CliRunner().invoke(APPS[command], [str(a) for a in args], input=stdin)
    return Run(r.exit_code, r.stderr)


def edit(text: str, table: str, row: int, column: int, value: str) -> str:
    """``text`` (native) with the token ``column`` of data row ``row`` of ``[table]`` set."""
    lines = text.split("\n")
    k = next(i for i, ln in enumerate(lines) if ln.startswith(f"[{table}]"))
    k += 1
    while lines[k].startswith("#"):
        k += 1
    k += 1 + row  # past the header
    tokens = lines[k].split()
    tokens[column] = value
    lines[k] = " ".join(tokens)
    return "\n".join(lines)


@pytest.fixture(scope="module")
def ws(tmp_path_factory) -> Path:
    """A surface, a small tri grid and rect wall (loaded, solved), and broken copies."""
    d = tmp_path_factory.mktemp("faults")
    steps = [
        ("cw-loft", ["-o", d / "s.txt"]),
        ("cw-grid", ["rect", d / "s.txt", "-L", 30, "-o", d / "g.txt"]),
        ("cw-grid", ["tri", d / "s.txt", "-L", 30, "-o", d / "t.txt"]),
        ("cw-uvmap", [d / "g.txt", "--surface", d / "s.txt", "-o", d / "w.txt"]),
        ("cw-loads", [d / "w.txt", "-o", d / "l.txt"]),
        ("cw-solve", [d / "l.txt", "-o", d / "r.txt", "--case", "none", "--vtu", d / "r.vtu"]),
        ("cw-convert", [d / "l.txt", "-o", d / "l.xlsx"]),
        ("cw-convert", [d / "w.txt", "-o", d / "w.nodes"]),
    ]
    for command, args in steps:
        r = run(command, [*args, "-q"])
        assert r.code == 0, (command, r.stderr)
    good = (d / "l.txt").read_text()
    solved = (d / "r.txt").read_text()
    broken = {
        "nan_load.txt": edit(good, "loads", 2, 4, "nan"),
        "inf_load.txt": edit(good, "loads", 0, 2, "-inf"),
        "nan_factor.txt": edit(good, "combinations", 3, 2, "nan"),
        "missing_case.txt": edit(good, "combinations", 9, 1, "L9"),
        "load_case.txt": edit(good, "loads", 1, 0, "L7"),
        "load_node.txt": edit(good, "loads", 1, 1, "99999"),
        "neg_t.txt": edit(solved, "sections", 0, 4, "-0.02"),
        "zero_t.txt": edit(solved, "sections", 0, 4, "0"),
        "nan_D.txt": edit(solved, "sections", 0, 2, "nan"),
        "thick_t.txt": edit(solved, "sections", 0, 4, "0.5"),
        "bad_material.txt": edit(solved, "sections", 0, 5, "unobtainium"),
        "bad_dofs.txt": edit(solved, "supports", 0, 1, "11x111"),
        "short_dofs.txt": edit(solved, "supports", 0, 1, "111"),
        "support_node.txt": edit(solved, "supports", 0, 0, "99999"),
        "huge_x.txt": edit(good, "nodes", 0, 1, "1e308"),
        "far_x.txt": edit(good, "nodes", 0, 1, "2e6"),
        "bad_section.txt": edit(good, "lines", 0, 3, "IPE300"),
    }
    for name, text in broken.items():
        (d / name).write_text(text)
    first = good.split("\n")
    k = first.index(next(ln for ln in first if ln.startswith("[nodes]")))
    structural = {
        "nan_x.txt": edit(good, "nodes", 1, 2, "nan"),
        "zero_line.txt": edit(edit(good, "lines", 0, 1, "1"), "lines", 0, 2, "1"),
        "unknown_node.txt": edit(good, "lines", 2, 2, "99999"),
        "dup_node.txt": edit(good, "nodes", 1, 0, "1"),
        "text_number.txt": edit(good, "nodes", 3, 3, "one"),
        "neg_count.txt": "\n".join([*first[:k], "[nodes] -3", *first[k + 1 :]]),
        "truncated.txt": good[: len(good) // 2],
        "empty.txt": "",
        "long_token.txt": edit(good, "nodes", 2, 1, "x" * 1_000_000),
    }
    for name, text in structural.items():
        (d / name).write_text(text)
    (d / "nul.txt").write_bytes(good.encode()[:5000] + b"\x00" + good.encode()[5000:])
    (d / "latin1.txt").write_bytes(good.encode().replace(b"bottom", b"b\xf6ttom", 1))
    (d / "a_folder.txt").mkdir()
    (d / "garbage.vtu").write_bytes(b"<VTKFile>" + bytes(range(256)) * 4)
    (d / "garbage.xlsx").write_bytes(b"PK\x03\x04 not really a zip")
    (d / "bad.nodes").write_text("1 0 0 0\n2 1 zero 0\n")
    (d / "bad.conn").write_text("element 1 beam 1 2\n")
    (d / "polygon.txt").write_text("0 0\n10 0\nnot a point\n")
    return d


@dataclass
class Case:
    id: str
    command: str
    args: list  # '{d}' is the inputs' folder, '{o}' the case's output folder
    words: tuple[str, ...]  # each must be in the error line
    stdin: bytes | None = None
    quiet: bool = False  # errors after the work: -q leaves the error line alone
    outputs: list = field(default_factory=list)


# -- reading: every command that reads a model, every broken file ----------------------------
READERS = {
    "cw-convert": lambda f: [f, "-o", "{o}/out.txt"],
    "cw-solve": lambda f: [f, "-o", "{o}/out.txt"],
    "cw-members": lambda f: [f, "-o", "{o}/out.txt"],
    "cw-loads": lambda f: [f, "-o", "{o}/out.txt"],
    "cw-uvmap": lambda f: [f, "-o", "{o}/out.txt"],
    "cw-mesh": lambda f: ["clean", f, "-o", "{o}/out.txt"],
    "cw-plot": lambda f: [f, "-o", "{o}/out.png"],
    "cw-view": lambda f: [f, "-o", "{o}/out.html"],
    "cw-compare": lambda f: ["{d}/r.txt", f, "-o", "{o}/out.csv"],
}
BROKEN = {
    "nan_x.txt": ("nan_x.txt:", "non-finite"),
    "zero_line.txt": ("zero_line.txt:", "line 1 has zero length"),
    "unknown_node.txt": ("unknown_node.txt:", "unknown node 99999"),
    "dup_node.txt": ("dup_node.txt:", "duplicate node id 1"),
    "text_number.txt": ("text_number.txt:", "'one'"),
    "neg_count.txt": ("neg_count.txt:", "[nodes]"),
    "truncated.txt": ("truncated.txt:",),
    "empty.txt": ("empty.txt",),
    "nul.txt": ("nul.txt:", "NUL"),
    "latin1.txt": ("latin1.txt:", "UTF-8"),
    "long_token.txt": ("long_token.txt:", "characters)"),
    "missing.txt": ("missing.txt", "no such file"),
    "a_folder.txt": ("a_folder.txt", "directory"),
    "garbage.vtu": ("garbage.vtu",),
    "garbage.xlsx": ("garbage.xlsx",),
    "bad.nodes": ("bad.nodes:2:", "'zero'"),
}
CASES = [
    Case(f"{cmd}-{name}", cmd, make(f"{{d}}/{name}"), words)
    for cmd, make in READERS.items()
    for name, words in BROKEN.items()
]

# -- the analysis: what the model names must exist, numbers must be plausible ----------------
SEMANTIC = {
    "nan_load.txt": ("nan_load.txt: [loads] row 3:", "fz", "nan"),
    "inf_load.txt": ("inf_load.txt: [loads] row 1:", "fx", "-inf"),
    "nan_factor.txt": ("nan_factor.txt: [combinations] row 4:", "factor"),
    "missing_case.txt": ("missing_case.txt: [combinations] row 10:", "'L9'"),
    "load_case.txt": ("load_case.txt: [loads] row 2:", "'L7'"),
    "load_node.txt": ("load_node.txt: [loads] row 2:", "node 99999"),
    "neg_t.txt": ("neg_t.txt: [sections] row 1:", "t must be > 0", "-0.02"),
    "zero_t.txt": ("zero_t.txt: [sections] row 1:", "t must be > 0"),
    "nan_D.txt": ("nan_D.txt: [sections] row 1:", "D must be a finite number"),
    "thick_t.txt": ("thick_t.txt: [sections] row 1:", "min(D, B)/2"),
    "bad_material.txt": ("bad_material.txt: [sections] row 1:", "'unobtainium'", "steel"),
    "bad_dofs.txt": ("bad_dofs.txt: [supports] row 1:", "'11x111'"),
    "short_dofs.txt": ("short_dofs.txt: [supports] row 1:", "six 0/1 digits"),
    "support_node.txt": ("support_node.txt: [supports] row 1:", "node 99999"),
    "huge_x.txt": ("huge_x.txt: [nodes] row 1:", "1e+308"),
    "far_x.txt": ("far_x.txt: [nodes] row 1:", "2e+06"),
    "bad_section.txt": ("bad_section.txt: [lines] row 1:", "'IPE300'"),
    "w.txt": ("w.txt:", "no loads"),
    "r.vtu": ("r.vtu:", "no loads"),
    "w.nodes": ("w.nodes:", "no loads"),
}
CASES += [
    Case(f"{cmd}-{name}", cmd, [f"{{d}}/{name}", "-o", "{o}/out.txt"], words)
    for cmd in ("cw-solve", "cw-members")
    for name, words in SEMANTIC.items()
]

# -- options: each numeric option outside its range, unknown choices --------------------------
OPTIONS = [
    ("cw-grid", ["tri", "-L", "0"], "--size must be a number > 0, got 0.0"),
    ("cw-grid", ["tri", "-L", "nan"], "--size must be a number > 0"),
    ("cw-grid", ["tri", "-L", "-5"], "--size must be a number > 0"),
    ("cw-grid", ["tri", "-L", "5000"], "--size 5000 m is larger than the domain"),
    ("cw-grid", ["tri", "{d}/s.txt", "-L", "5000"], "s.txt"),
    ("cw-grid", ["rect", "-L", "1e9"], "larger than the domain"),
    ("cw-grid", ["brick", "--height", "-1"], "--height must be a number > 0"),
    ("cw-grid", ["rect", "--height", "400"], "--height 400 m is larger than the domain"),
    ("cw-grid", ["tri", "--rsc", "0.7"], "--rsc must be in [0, 0.5)"),
    ("cw-grid", ["tri", "--lean", "inf"], "--lean must be a finite number"),
    ("cw-grid", ["tri", "--seed", "-1"], "--seed must be >= 0"),
    ("cw-grid", ["tri", "--rows", "diagonal"], "--rows must be one of L, equilateral"),
    ("cw-grid", ["springs", "--iterations", "-3"], "--iterations must be >= 1"),
    ("cw-grid", ["springs", "--count", "0"], "--count must be >= 1"),
    ("cw-grid", ["springs", "--pressure", "-1"], "--pressure must be a number >= 0"),
    ("cw-grid", ["springs", "-L", "2000"], "larger than the domain"),
    ("cw-grid", ["springs", "--grade", "nan"], "--grade must be a number >= 0"),
    ("cw-grid", ["packing", "--ratio", "0"], "--ratio must be a number > 0"),
    ("cw-grid", ["packing", "--seed", "-7"], "--seed must be >= 0"),
    ("cw-grid", ["rect", "--continuous", "diagonal"], "--continuous must be one of"),
    ("cw-grid", ["tri", "{d}/polygon.txt"], "polygon.txt:3:"),
    ("cw-grid", ["tri", "-L", "abc"], "'--size'"),
    ("cw-solve", ["{d}/l.txt", "--backend", "magic"], "--backend must be one of"),
    ("cw-solve", ["{d}/l.txt", "--modes", "-1"], "--modes must be >= 1"),
    ("cw-solve", ["{d}/l.txt", "--modes", "0"], "--modes must be >= 1"),
    ("cw-solve", ["{d}/l.txt", "--stations", "0"], "--stations must be >= 1"),
    ("cw-solve", ["{d}/l.txt", "--subdivide", "-2"], "--subdivide must be >= 1"),
    ("cw-solve", ["{d}/l.txt", "--D", "-0.6"], "--D must be a number > 0"),
    ("cw-solve", ["{d}/l.txt", "--t", "0"], "--t must be > 0"),
    ("cw-solve", ["{d}/l.txt", "--B", "inf"], "--B must be a number > 0"),
    ("cw-solve", ["{d}/l.txt", "--allowable", "0"], "--allowable must be a number > 0"),
    ("cw-solve", ["{d}/l.txt", "--deflection-ratio", "-200"], "--deflection-ratio must be"),
    ("cw-solve", ["{d}/l.txt", "--span", "nan"], "--span must be a number > 0"),
    ("cw-solve", ["{d}/l.txt", "--buckling-min", "-6"], "--buckling-min must be"),
    ("cw-solve", ["{d}/l.txt", "--geometric", "half"], "--geometric must be one of"),
    ("cw-solve", ["{d}/l.txt", "--stress", "vague"], "--stress must be one of"),
    ("cw-solve", ["{d}/l.txt", "--support", "nowhere=111111"], "'nowhere'"),
    ("cw-solve", ["{d}/l.txt", "--support", "bottom=12"], "'bottom=12'"),
    ("cw-solve", ["{d}/l.txt", "--imperfection", "1:L/300"], "--imperfection needs"),
    ("cw-solve", ["{d}/l.txt", "--frobnicate"], "--frobnicate"),
    ("cw-members", ["{d}/l.txt", "--method", "guess"], "--method must be one of"),
    ("cw-members", ["{d}/l.txt", "--max-iter", "0"], "--max-iter must be >= 1"),
    ("cw-members", ["{d}/l.txt", "--regions", "0"], "--regions must be >= 1"),
    ("cw-members", ["{d}/l.txt", "--allowable", "-1"], "--allowable must be a number > 0"),
    ("cw-loads", ["{d}/w.txt", "--roof-dead", "-24"], "--roof-dead must be a number >= 0"),
    ("cw-loads", ["{d}/w.txt", "--roof-live", "nan"], "--roof-live must be a number >= 0"),
    ("cw-loads", ["{d}/w.txt", "--roof-share", "1.5"], "--roof-share must be a number in [0, 1]"),
    ("cw-loads", ["{d}/w.txt", "--glass-density", "-25"], "--glass-density must be"),
    ("cw-loads", ["{d}/w.txt", "--glass-ratio", "0"], "--glass-ratio must be a number > 0"),
    ("cw-loads", ["{d}/w.txt", "--glass-thickness", "-0.01"], "--glass-thickness must be"),
    ("cw-loads", ["{d}/w.txt", "--wind-pressure", "inf"], "--wind-pressure must be a finite"),
    ("cw-loads", ["{d}/w.txt", "--wind-direction", "nan"], "--wind-direction must be a finite"),
    ("cw-loads", ["{d}/w.txt", "--glass-span", "long"], "--glass-span must be one of"),
    ("cw-loads", ["{d}/w.txt", "--span-law", "{d}/missing.txt"], "missing.txt"),
    ("cw-loads", ["{d}/g.txt"], "g.txt"),
    ("cw-plot", ["{d}/r.txt", "--mode", "0"], "--mode must be >= 1"),
    ("cw-plot", ["{d}/r.txt", "--scale", "nan"], "--scale must be a finite number"),
    ("cw-plot", ["{d}/r.txt", "--allowable", "0"], "--allowable must be a number > 0"),
    ("cw-plot", ["{d}/l.txt", "--kind", "stress", "-o", "{o}/p.png"], "l.txt"),
    ("cw-plot", ["{d}/r.txt", "-o", "{o}/p.txt"], "NAME.png"),
    ("cw-loft", ["--degree", "0"], "--degree must be 1 to 5"),
    ("cw-loft", ["--degree", "9"], "--degree must be 1 to 5"),
    ("cw-loft", ["--segments", "0", "3"], "--segments NU NV must be positive integers"),
    ("cw-loft", ["{d}/missing.txt", "{d}/s.txt"], "missing.txt"),
    ("cw-uvmap", ["{d}/g.txt", "--method", "guess"], "--method"),
    ("cw-uvmap", ["{d}/g.txt", "--surface", "{d}/missing.txt"], "missing.txt"),
    ("cw-convert", ["{d}/l.txt", "--merge", "-1"], "--merge must be a number >= 0"),
    ("cw-convert", ["{d}/l.txt", "--to", "pdf"], "pdf"),
    ("cw-convert", ["{d}/l.txt", "--from", "gwa"], "l.txt"),
    ("cw-mesh", ["hex", "{d}/g.txt"], "g.txt: no triangle cells"),
    ("cw-mesh", ["hex", "{d}/r.vtu"], "r.vtu: no triangle cells"),
    ("cw-mesh", ["shuffle", "{d}/t.txt"], "shuffle"),
]
CASES += [
    Case(f"option-{k}-{c}", c, a if "-o" in a else [*a, "-o", "{o}/out.txt"], (w,))
    for k, (c, a, w) in enumerate(OPTIONS)
]

# -- outputs: where nothing can be written, nothing is --------------------------------------
OUTPUTS = [
    ("cw-solve", ["{d}/l.txt", "-o", "{o}/nowhere/r.txt"], "nowhere: output folder does not"),
    ("cw-solve", ["{d}/l.txt", "-o", "{o}/r.txt", "--vtu", "{o}/no/r.vtu"], "no: output folder"),
    ("cw-solve", ["{d}/l.txt", "-o", "{o}/r.txt", "--report", "{o}/r.txt"], "given twice"),
    ("cw-solve", ["{d}/l.txt", "-o", "{d}/a_folder.txt"], "a_folder.txt: is a directory"),
    ("cw-solve", ["{d}/l.txt", "-o", "{o}/r.txt", "--report", "{o}/r.pdf"], "r.pdf"),
    ("cw-grid", ["tri", "-o", "{o}/x/g.txt"], "x: output folder does not exist"),
    ("cw-convert", ["{d}/l.txt", "-o", "{o}/x/l.nodes"], "x: output folder does not exist"),
    ("cw-convert", ["{d}/l.txt", "-o", "{d}/a_folder.txt"], "a_folder.txt: is a directory"),
    ("cw-loft", ["-o", "{o}/s.txt", "--dxf", "{o}/none/s.dxf"], "none: output folder"),
    ("cw-loads", ["{d}/w.txt", "-o", "{o}/l.txt", "--report", "{o}/n/t.xlsx"], "n: output"),
    ("cw-members", ["{d}/l.txt", "-o", "{o}/m.txt", "--dxf", "{o}/n/m.dxf"], "n: output"),
    ("cw-compare", ["{d}/r.txt", "-o", "{o}/c.csv", "--md", "{o}/n/c.md"], "n: output"),
    ("cw-mesh", ["hex", "{d}/t.txt", "-o", "{o}/gone/h.txt"], "gone: output folder"),
    ("cw-plot", ["{d}/r.txt", "-o", "{o}/gone/p.png"], "gone: output folder"),
    ("cw-view", ["{d}/r.txt", "-o", "{o}/gone/v.html"], "gone: output folder"),
    ("cw-uvmap", ["{d}/g.txt", "-o", "{o}/gone/w.txt"], "gone: output folder"),
]
CASES += [Case(f"output-{k}-{c}", c, a, (w,)) for k, (c, a, w) in enumerate(OUTPUTS)]

# -- stdin: what comes on it is read, and checked like a file ---------------------------------
STDIN = [
    ("cw-convert", ["-", "-o", "{o}/x.txt"], b"", "<stdin>"),
    ("cw-convert", ["-", "-o", "{o}/x.txt"], b"cellwall-model 1\n[nodes] 1\n\x00", "NUL"),
    ("cw-convert", ["-", "-o", "{o}/x.txt"], b"\xff\xfe garbage", "<stdin>:1: not UTF-8"),
    ("cw-solve", ["-o", "{o}/x.txt"], b"hello\n", "<stdin>"),
    ("cw-grid", ["tri", "-o", "{o}/g.txt"], b"cellwall-model 1\n[nodes] 9\n", "<stdin>"),
    ("cw-grid", ["rect", "-o", "{o}/g.txt"], b"cellwall-model 1\n[end]\n", "<stdin>"),
    ("cw-uvmap", ["-o", "{o}/w.txt"], b"not a model", "<stdin>"),
    ("cw-convert", ["-", "-o", "{o}/x.xlsx", "--from", "xlsx"], b"PK", "stdin"),
]
CASES += [Case(f"stdin-{k}-{c}", c, a, (w,), stdin=s) for k, (c, a, s, w) in enumerate(STDIN)]


def fill(args: list, d: Path, o: Path) -> list[str]:
    return [str(a).replace("{d}", str(d)).replace("{o}", str(o)) for a in args]


def snapshot(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()}


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_fault(ws, tmp_path, case):
    before = snapshot(ws)
    (tmp_path / "out.txt").write_bytes(PRECIOUS)
    args = fill(case.args, ws, tmp_path) + (["-q"] if case.quiet else [])
    r = run(case.command, args, case.stdin)
    lines = r.stderr.strip().split("\n")
    assert r.code == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"{case.command}: error: "), lines[0]
    assert len(lines[0]) < 600, lines[0][:600]
    for w in case.words:
        assert fill([w], ws, tmp_path)[0] in lines[0], lines[0]
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]  # nothing else, not even a temp
    assert (tmp_path / "out.txt").read_bytes() == PRECIOUS
    assert snapshot(ws) == before


def test_battery_size():
    assert len(CASES) >= 150


# -- cases that need a process of their own ---------------------------------------------------
def _limit_file_size(size: int):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, resource.RLIM_INFINITY))

    return apply


@pytest.mark.parametrize(
    "command, args, limit",
    [
        (
            "cw-solve",
            ["{d}/l.txt", "-o", "{o}/r.txt", "--report", "{o}/r.xlsx", "--vtu", "{o}/r.vtu"],
            40_000,
        ),
        (
            "cw-solve",
            ["{d}/l.txt", "-o", "{o}/r.txt", "--report", "{o}/r.xlsx", "--dxf", "{o}/r.dxf"],
            20_000,
        ),
        ("cw-convert", ["{d}/l.txt", "-o", "{o}/l.nodes"], 300),
        ("cw-loft", ["-o", "{o}/s.txt", "--dxf", "{o}/s.dxf"], 30_000),
    ],
    ids=["solve-vtu", "solve-dxf", "convert-pair", "loft-dxf"],
)
def test_disk_full_writes_nothing(ws, tmp_path, command, args, limit):
    """A write refused midway (RLIMIT_FSIZE: EFBIG, as a full disk's ENOSPC): one error
    line naming the output, and none of the command's outputs appear."""
    (tmp_path / "out.txt").write_bytes(PRECIOUS)
    before = snapshot(ws)
    r = subprocess.run(
        [_exe(command), *fill(args, ws, tmp_path), "-q"],
        capture_output=True,
        text=True,
        preexec_fn=_limit_file_size(limit),
        timeout=120,
    )
    lines = r.stderr.strip().split("\n")
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert lines[0].startswith(f"{command}: error: {tmp_path}/") and "too large" in lines[0]
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    assert snapshot(ws) == before


def test_closed_stdin(ws, tmp_path):
    """stdin closed (``<&-``): reading '-' is one error; cw-grid without input takes the
    built-in domain and says so."""
    close = lambda: os.close(0)  # noqa: E731
    r = run_installed("cw-convert", "-", "-o", str(tmp_path / "x.txt"), preexec_fn=close)
    assert r.returncode == 2 and r.stderr.strip() == (
        "cw-convert: error: <stdin>: cannot read: standard input is closed"
    ), r.stderr
    r = run_installed(
        "cw-grid", "rect", "-L", "30", "-o", str(tmp_path / "g.txt"), preexec_fn=close
    )
    assert r.returncode == 0, r.stderr
    assert "(no input: the built-in SNHM domain)" in r.stderr


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder(ws, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        r = run("cw-solve", [ws / "l.txt", "-o", ro / "r.txt", "--report", tmp_path / "r.xlsx"])
        assert r.code == 2 and r.stderr.count("\n") == 1, r.stderr
        assert f"{ro}: cannot write in this folder" in r.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == ["ro"]
    finally:
        ro.chmod(0o755)


def test_strict_exit_1_keeps_every_output(ws, tmp_path):
    """A failed criterion under --strict is exit status 1, not an error: the outputs are
    the command's result and all of them appear."""
    out, rep = tmp_path / "r.txt", tmp_path / "r.xlsx"
    r = run("cw-solve", [ws / "l.txt", "-o", out, "--report", rep, "--allowable", "1", "--strict"])
    assert r.code == 1, r.stderr
    assert "error" not in r.stderr
    assert out.exists() and rep.exists()


def test_all_or_none_removes_the_written_temporaries(tmp_path):
    from pathlib import Path as P

    from cellwall.formats.io import all_or_none, atomic_path

    with pytest.raises(RuntimeError), all_or_none():
        with atomic_path(tmp_path / "a.txt") as t:
            P(t).write_text("complete")
        raise RuntimeError("the second output failed")
    assert list(tmp_path.iterdir()) == []
    with all_or_none():
        with atomic_path(tmp_path / "a.txt") as t:
            P(t).write_text("complete")
        assert not (tmp_path / "a.txt").exists()  # waits for the end
    assert (tmp_path / "a.txt").read_text() == "complete"
