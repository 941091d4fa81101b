"""The layers of docs/architecture.md, enforced: libraries import no command module and
no CLI plumbing; commands import no other command; command modules stay thin."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLUMBING = {"cli", "options", "coercion", "runtime"}
COMMANDS = {p.stem for p in (ROOT / "tools").glob("*.py") if p.stem not in {"__init__", *PLUMBING}}
LIBRARIES = ["formats", "fe", "tools/surface", "tools/patterns", "tools/design"]


def imported(path: Path) -> set[str]:
    """The cellwall.tools modules a file imports (as names under tools)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = ".".join(["cellwall", *path.relative_to(ROOT).parent.parts])
    out = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            names = [base] + [f"{base}.{a.name}" for a in node.names]
        for n in names:
            if n.startswith("cellwall.tools."):
                out.add(n.removeprefix("cellwall.tools.").split(".")[0])
            elif n.startswith("tools."):
                out.add(n.removeprefix("tools.").split(".")[0])
    return out


def test_libraries_import_no_command_and_no_cli_plumbing():
    bad = []
    for lib in LIBRARIES:
        for p in (ROOT / lib).rglob("*.py"):
            hit = imported(p) & (COMMANDS | PLUMBING)
            if hit:
                bad.append(f"{p.relative_to(ROOT)} imports {sorted(hit)}")
    assert not bad, "\n".join(bad)


def test_commands_import_no_other_command():
    bad = []
    for c in COMMANDS:
        p = ROOT / "tools" / f"{c}.py"
        hit = imported(p) & (COMMANDS - {c})
        if hit:
            bad.append(f"tools/{c}.py imports {sorted(hit)}")
    assert not bad, "\n".join(bad)


def test_command_modules_are_thin():
    long = [
        f"tools/{c}.py: {n} lines"
        for c in COMMANDS
        if (n := len((ROOT / "tools" / f"{c}.py").read_text().splitlines())) > 310
    ]
    assert not long, long


def test_the_architecture_page_names_every_command_and_library():
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    for c in COMMANDS - {"pictures"}:
        assert f"tools/{c}.py" in text, c
    for lib in LIBRARIES:
        assert f"{lib}/" in text, lib
