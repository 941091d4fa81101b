"""Run a command's typer app in-process: exit code, stdout and stderr apart."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Result:
    returncode: int
    stdout: str
    stderr: str


def invoke(app, *args) -> Result:
    """``app`` invoked with ``args`` (converted to strings) by typer's test runner."""
    from typer.testing import CliRunner

    r = CliRunner().invoke(app, [str(a) for a in args])
    return Result(r.exit_code, r.stdout, r.stderr)


def refused(r, prog: str, out=None) -> str:
    """Assert ``r`` (a finished command) failed as bad input: exit status 2, one stderr line
    ``cw-<prog>: error: ...``, no traceback and, if given, ``out`` not written; the line."""
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"cw-{prog}: error:"), r.stderr
    assert "Traceback" not in r.stderr
    assert out is None or not out.exists()
    return lines[0]
