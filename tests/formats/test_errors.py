"""Messages: one line, long quoted values cut (formats/errors.py)."""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import SHOWN, InputError, clip, shown


def test_a_huge_token_is_cut_to_its_head_and_length():
    token = "x" * 5_000_000
    msg = str(InputError(f"coordinate x must be a number, got {token!r}", "m.txt", 12))
    assert msg.startswith("m.txt:12: coordinate x must be a number, got 'xxx")
    assert msg.endswith("... (5,000,000 characters)")
    assert len(msg) < 150


def test_short_values_and_numbers_are_shown_whole():
    assert shown("L9") == "'L9'"
    assert shown(np.str_("L9")) == "'L9'"  # not np.str_('L9')
    assert shown(np.int64(99999)) == "99999"
    assert shown("a" * SHOWN) == repr("a" * SHOWN)
    assert clip("got 'short' and \"also short\"") == "got 'short' and \"also short\""


def test_double_quoted_and_multi_line_messages_are_one_cut_line():
    msg = clip('first line\nvalue "' + "y" * 100 + '" end')
    assert "\n" not in msg
    assert msg == f"first line value {'y' * SHOWN!r}... (100 characters) end"
