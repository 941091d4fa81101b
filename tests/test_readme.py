"""The README's two commands are the ones CI and the main job use."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    assert blocks[0] == "pip install . && pipelines/snhm.sh out"
    assert blocks[1] == "pip install '.[test]' && pytest"
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert blocks[1] in ci


def test_readme_pictures_exist():
    readme = (ROOT / "README.md").read_text()
    for img in re.findall(r"\]\((docs/img/[^)]+)\)", readme):
        assert (ROOT / img).stat().st_size > 10_000, img
