"""The distribution installs under the cellwall namespace only."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_no_bare_top_level_names(tmp_path):
    for name in ("tools", "formats", "fe"):
        r = subprocess.run(
            [sys.executable, "-c", f"import {name}"], capture_output=True, cwd=tmp_path
        )
        assert r.returncode != 0, f"'import {name}' must fail outside the checkout"
    r = subprocess.run(
        [sys.executable, "-c", "import cellwall.formats, cellwall.fe, cellwall.tools"],
        capture_output=True,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr


def test_every_package_folder_is_listed():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    for top in ("formats", "fe", "tools"):
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT).as_posix().replace("/", ".")
            assert f"cellwall.{rel}" in listed, f"cellwall.{rel} missing from pyproject packages"
