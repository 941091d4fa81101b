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


def executable(name: str) -> str:
    """The installed ``cw-*`` script of this environment, for tests that need a process."""
    import sys
    from pathlib import Path

    return str(Path(sys.executable).with_name(name))


def run_installed(name: str, *args, **kw):
    """The installed script ``name`` run with ``args`` in its own process (text output
    captured, two minutes at most); ``kw`` as for :func:`subprocess.run`."""
    import subprocess

    kw = {"capture_output": True, "text": True, "timeout": 120, **kw}
    return subprocess.run([executable(name), *map(str, args)], **kw)


def modules_loaded(code: str, names) -> list[str]:
    """Which of the modules ``names`` a fresh interpreter has loaded after running ``code``
    (what a command's start pays for)."""
    import subprocess
    import sys

    probe = f"{code}\nimport sys\nprint(sorted(m for m in {tuple(names)!r} if m in sys.modules))"
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return eval(r.stdout.strip())  # a printed list of str
