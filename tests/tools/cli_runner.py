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
