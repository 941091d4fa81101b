"""The plumbing every ``cw-*`` command shares.

- INPUT is a path or ``-`` (stdin); ``-o/--output`` a path or ``-`` (stdout, the default
  when stdout is a pipe); formats by extension or ``--from/--to``.
- Diagnostics go to stderr; ``-q`` silences them, ``-v`` explains more.
- Bad input ends with exit status 2 and one line ``cw-x: error: SOURCE:PLACE: message``.
- Heavy modules (numpy included) are imported inside the commands, so ``--help`` is fast.
"""

from __future__ import annotations

import functools
import shlex
import sys
from typing import Annotated

import typer

VERSION = "0.1.0"
_level = 1  # 0 quiet, 1 normal, 2 verbose
_prog = "cw"


def _version_cb(ctx: typer.Context, value: bool) -> None:
    if value:
        typer.echo(f"{ctx.find_root().info_name or _prog} (cellwall) {VERSION}")
        raise typer.Exit()


# Options shared by every command (use as parameter annotations).
InputArg = Annotated[
    str,
    typer.Argument(help="Input model: a path, or - for stdin.", show_default=True),
]
OutputOpt = Annotated[
    str | None,
    typer.Option(
        "-o",
        "--output",
        help="Output path, or - for stdout (the default when stdout is a pipe). "
        "The format follows the extension unless --to is given.",
        show_default=False,
    ),
]
FromOpt = Annotated[
    str | None,
    typer.Option("--from", help="Input format: native, pair, dxf, xlsx, vtu, vtk."),
]
ToOpt = Annotated[
    str | None,
    typer.Option("--to", help="Output format: native, pair, dxf, xlsx, vtu, vtk."),
]
QuietOpt = Annotated[bool, typer.Option("-q", "--quiet", help="Print nothing on stderr.")]
VerboseOpt = Annotated[bool, typer.Option("-v", "--verbose", help="Explain more on stderr.")]
VersionOpt = Annotated[
    bool | None,
    typer.Option("--version", callback=_version_cb, is_eager=True, help="Show the version."),
]
SeedOpt = Annotated[
    int, typer.Option("--seed", help="Seed of the random generator: same seed, same bytes.")
]


def make_app(name: str) -> typer.Typer:
    """A one-command typer application for ``cw-NAME``."""
    return typer.Typer(
        name=name,
        add_completion=False,
        pretty_exceptions_enable=False,
        no_args_is_help=False,
        context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
        rich_markup_mode=None,
    )


def setup(quiet: bool = False, verbose: bool = False) -> None:
    global _level
    _level = 0 if quiet else (2 if verbose else 1)


def info(msg: str) -> None:
    """A summary line on stderr (silenced by ``-q``)."""
    if _level >= 1:
        print(f"{_prog}: {msg}", file=sys.stderr)


def detail(msg: str) -> None:
    """An explanation on stderr (only with ``-v``)."""
    if _level >= 2:
        print(f"{_prog}: {msg}", file=sys.stderr)


def warn(msg: str) -> None:
    """A warning on stderr (silenced by ``-q``)."""
    if _level >= 1:
        print(f"{_prog}: warning: {msg}", file=sys.stderr)


def fail(msg: str, code: int = 2):
    print(f"{_prog}: error: {msg}", file=sys.stderr)
    raise typer.Exit(code)


def verbose() -> bool:
    return _level >= 2


def command_line() -> str:
    """The command line as typed, for the model's provenance."""
    return " ".join([_prog] + [shlex.quote(a) for a in sys.argv[1:]])


def resolve_output(output: str | None) -> str:
    """``-o`` given, or stdout when it is a pipe; else a clear error."""
    if output is not None:
        return output
    if not sys.stdout.isatty():
        return "-"
    fail("no output given: use -o PATH, or pipe stdout into another command")
    raise AssertionError  # unreachable


def guarded(fn):
    """Turn the library's input errors into one line on stderr and exit status 2."""

    module = fn.__module__.rsplit(".", 1)[-1]
    if module == "__main__":  # python -m cellwall.tools.NAME
        from pathlib import Path

        module = Path(sys.argv[0]).stem
    prog = "cw-" + module

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from cellwall.formats.errors import InputError

        global _prog
        _prog = prog  # the command's own name, whatever modules it imports later

        try:
            return fn(*args, **kwargs)
        except InputError as e:
            fail(str(e))
        except FileNotFoundError as e:
            fail(f"{e.filename}: no such file")
        except PermissionError as e:
            fail(f"{e.filename}: permission denied")
        except IsADirectoryError as e:
            fail(f"{e.filename}: is a directory")
        except MemoryError:
            fail("out of memory (the model is too large for this machine)", 1)
        except KeyboardInterrupt:
            fail("interrupted", 130)

    return wrapper


def run(app: typer.Typer) -> None:
    """Entry point: run ``app`` and map broken pipes to a quiet exit."""
    try:
        app()
    except BrokenPipeError:
        sys.exit(1)


def read_input(path: str, fmt: str | None = None, **options):
    """Read the command's input model (path or ``-``)."""
    from cellwall.formats.io import read_model

    model = read_model(path, fmt, **options)
    detail(f"read {'<stdin>' if path == '-' else path}: {model.summary()}")
    return model


def save_workbook(wb, path: str) -> None:
    """Save a workbook (anything with ``save(path)``) atomically and say so."""
    from cellwall.formats.io import atomic_path

    with atomic_path(path) as tmp:
        wb.save(tmp)
    info(f"wrote {path}")


def save_tables(sheets, path: str, what: str) -> None:
    """Write report tables (``formats.workbook.Sheet``) atomically in the format of the
    extension: .xlsx, or .csv/.tsv for a single table; any other is refused."""
    from cellwall.formats.io import atomic_path
    from cellwall.formats.workbook import require_extension, write_tables

    require_extension(path, len(sheets), what)
    with atomic_path(path) as tmp:
        write_tables(tmp, sheets, what)
    info(f"wrote {path}")


def write_output(model, output: str | None, fmt: str | None = None, **options) -> None:
    """Append this command to the provenance and write the model atomically."""
    from cellwall.formats.io import write_model

    target = resolve_output(output)
    model.provenance.append(command_line())
    for f in write_model(model, target, fmt, **options):
        info(f"wrote {f} ({model.summary()})")


def add_group_version(app: typer.Typer) -> None:
    """``--version`` on a command with subcommands (cw-grid PATTERN, cw-mesh STEP)."""

    @app.callback()
    def _group(version: VersionOpt = None) -> None:
        pass
