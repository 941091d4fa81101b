"""The example in docs/formats.md is a valid model file."""

from __future__ import annotations

import re
from pathlib import Path

from cellwall.formats.native import loads

DOC = Path(__file__).resolve().parents[2] / "docs" / "formats.md"


def test_native_example_in_the_format_page_reads():
    blocks = re.findall(r"```\n(cellwall-model 1\n.*?)```", DOC.read_text(), re.S)
    assert blocks, "the format page lost its example"
    m = loads(blocks[0], "docs/formats.md")
    assert len(m.nodes) == 4 and len(m.lines) == 4 and len(m.cells) == 1
    assert m.tables["supports"]["dofs"].tolist() == ["111111", "111111"]
    assert m.has_tag("bottom").tolist() == [True, True, False, False]
