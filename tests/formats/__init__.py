"""Helpers shared by the carrier tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def cli_round_trip(tmp_path, model, there: str, back_from: str | None = None):
    """``model`` -> native -> cw-convert -> ``there`` -> cw-convert -> native, read back.

    ``back_from`` is the file cw-convert reads for the way back (default ``there``)."""
    from cellwall.formats.io import read_model
    from cellwall.formats.native import dumps

    (tmp_path / "m.txt").write_text(dumps(model))
    exe = str(Path(sys.executable).with_name("cw-convert"))
    for a, b in (("m.txt", there), (back_from or there, "back.txt")):
        r = subprocess.run([exe, a, "-o", b], cwd=tmp_path, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return read_model(str(tmp_path / "back.txt"))
