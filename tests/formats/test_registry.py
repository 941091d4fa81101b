"""The carrier registry: a new carrier is one registration; io, --from/--to and the
error messages follow it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cellwall.formats import registry
from cellwall.formats._samples import grid_model
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model
from cellwall.formats.native import dumps

DOC = Path(__file__).resolve().parents[2] / "docs" / "formats.md"


def write_toy(model: Model, path: str) -> None:
    """Nodes only, as JSON: a toy carrier written as a user would write one."""
    Path(path).write_text(
        json.dumps({"ids": model.nodes["id"].tolist(), "xyz": model.xyz.tolist()})
    )


def read_toy(path: str) -> Model:
    d = json.loads(Path(path).read_text())
    return Model.from_arrays(d["ids"], d["xyz"])


@pytest.fixture
def toy():
    yield registry.register(registry.Carrier("toy", (".toyj",), "nodes only", write=write_toy))
    registry.deregister("toy")


def test_a_registered_writer_is_used_by_io_and_cw_convert(tmp_path, toy):
    from cellwall.tools import convert

    from ..tools.cli_runner import invoke

    src = tmp_path / "m.txt"
    src.write_text(dumps(grid_model(3, 2)))
    out = tmp_path / "m.toyj"
    r = invoke(convert.app, src, "-o", out)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["ids"] == grid_model(3, 2).nodes["id"].tolist()
    # by name too
    r = invoke(convert.app, src, "-o", tmp_path / "x.any", "--to", "toy")
    assert r.returncode == 0, r.stderr
    # a write-only carrier is refused for reading, naming those that can read
    with pytest.raises(InputError, match=r"cannot read toy \(\.toyj\): known readers are native"):
        read_model(str(out))


def test_adding_the_reader_makes_it_round_trip(tmp_path, toy):
    registry.register(registry.Carrier("toy", (".toyj",), "nodes only", read_toy, write_toy))
    m = grid_model(4, 3)
    p = tmp_path / "m.toyj"
    write_model(m, str(p))
    back = read_model(str(p))
    np.testing.assert_array_equal(back.nodes["id"], m.nodes["id"])
    np.testing.assert_array_equal(back.xyz, m.xyz)


def test_unknown_endings_and_names_list_the_registered_carriers(toy):
    with pytest.raises(InputError, match=r"toy \(\.toyj\)"):
        registry.carrier_for("wall.gwax", role="write")
    with pytest.raises(InputError, match="known: native, pair"):
        registry.get("nosuch")


def test_every_builtin_carrier_is_documented_in_the_format_page():
    text = DOC.read_text(encoding="utf-8").lower()
    for c in registry.carriers():
        assert c.name in text, f"docs/formats.md does not describe the {c.name} carrier"
        for e in c.extensions:
            assert e in text, f"docs/formats.md does not name the ending {e}"
