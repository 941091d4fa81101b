"""Plain command-line values converted without pydantic give what typer's pydantic
conversion gives; anything else is left to typer (its messages unchanged)."""

import math

import pytest

from cellwall.tools.coercion import _MISS, plain_value, plain_values

typer_adapters = pytest.importorskip("typer._adapters")
OptionInfo = pytest.importorskip("typer.models").OptionInfo

NUMBERS = ["0", "-0", "+7", "007", "12", "-3", "1.", ".5", "-0.5", "2.50", "1e3", "1E-3"]
NUMBERS += ["-2.5e+2", "0.1", "0.30000000000000004", "1e308", "4.9e-324", "123456789012"]
NUMBERS += ["3.141592653589793238462643383279"]


def typer_value(kind, text):
    return typer_adapters.try_build_adapter(kind, OptionInfo()).validate_python(text)


@pytest.mark.parametrize("text", NUMBERS)
def test_floats_as_typer_gives_them(text):
    ours, theirs = plain_value(float, text), typer_value(float, text)
    assert type(ours) is float and ours == theirs
    assert math.copysign(1, ours) == math.copysign(1, theirs)


@pytest.mark.parametrize("text", [t for t in NUMBERS if t.lstrip("+-").isdigit()])
def test_whole_numbers_as_typer_gives_them(text):
    ours = plain_value(int, text)
    assert type(ours) is int and ours == typer_value(int, text)


@pytest.mark.parametrize(
    "kind, text",
    [(float, s) for s in ("inf", "nan", "1_000", " 1", "1 ", "", "abc", "0x10", "1e")]
    + [(int, s) for s in ("1.0", "1e3", "1_0", " 3", "", "12345678901234567890")]
    + [(str, 3), (bool, "yes"), (float, True)],
)
def test_anything_else_is_left_to_typer(kind, text):
    assert plain_value(kind, text) is _MISS


def test_text_and_flags_pass_as_they_are():
    assert plain_value(str, " a b ") == typer_value(str, " a b ") == " a b "
    assert plain_value(bool, True) is True and plain_value(float, 2.5) == 2.5


def test_repeated_options_and_value_pairs():
    assert plain_values(list[str], ("a", "b"), True) == typer_value(list[str], ("a", "b"))
    assert plain_values(list[str], None, True) == ()
    assert plain_values(tuple[int, int], ("8", "2"), False) == typer_value(
        tuple[int, int], ("8", "2")
    )
    assert plain_values(tuple[int, int], ("8", "x"), False) is _MISS
    assert plain_values(tuple[int, int], ("8",), False) is _MISS
