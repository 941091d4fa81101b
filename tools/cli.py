"""The plumbing every ``cw-*`` command shares (no engineering here).

- :func:`command` declares a command: it adds ``-q/--quiet``, ``-v/--verbose`` and
  ``--version``, sets the verbosity, turns the libraries' ``warnings`` into
  ``cw-x: warning: ...`` lines and their :class:`InputError` into one
  ``cw-x: error: SOURCE:PLACE: message`` line with exit status 2 (no traceback).
- Bad options (a value out of range, an unknown flag) are one line and exit status 2 too.
- SIGTERM is handled like Ctrl-C: temporary files are removed, the exit status is 130/143.
- All or none: the files a command writes (``-o``, ``--report``, ``--vtu``, ...) appear
  together when it succeeds; a command that fails leaves none of them.
- INPUT is a path or ``-`` (stdin); ``-o/--output`` a path or ``-`` (stdout, the default
  when stdout is a pipe); formats by extension or ``--from/--to``.
- Heavy modules (numpy included) are imported inside the commands, so ``--help`` is fast.

The shared options themselves live in :mod:`cellwall.tools.options`.
"""

from __future__ import annotations

import functools
import inspect
import shlex
import signal
import sys
from typing import Annotated

import typer
import typer.core

try:  # typer >= 0.26 carries its own click
    from typer import _click as click
except ImportError:  # pragma: no cover - older typer on the real click
    import click

VERSION = "0.1.0"

if hasattr(typer.core, "TyperArgument"):  # an argument's METAVAR says what it is: no '<str>'
    _type_of = typer.core.TyperArgument.display_type_rich

    def _argument_type(self, ctx):
        return None if self.metavar else _type_of(self, ctx)

    typer.core.TyperArgument.display_type_rich = _argument_type

from .coercion import install as _plain_values  # noqa: E402  (typer's start-up cost)

_plain_values()


class _State:
    level = 1  # 0 quiet, 1 normal, 2 verbose
    prog = "cw"
    pending: list[str] = []  # library warnings not yet shown (dropped if the command fails)
    failed = False  # an error line was printed


state = _State()


# -- messages ------------------------------------------------------------------------------
def setup(quiet: bool = False, verbose: bool = False) -> None:
    state.level = 0 if quiet else (2 if verbose else 1)


def prog() -> str:
    """The running command's name (``cw-solve``)."""
    return state.prog


def flush_warnings() -> None:
    """Show the library warnings collected so far, in order."""
    pending, state.pending = state.pending, []
    for msg in pending:
        warn(msg)


def info(msg: str) -> None:
    """A summary line on stderr (silenced by ``-q``); pending warnings come first."""
    flush_warnings()
    if state.level >= 1:
        print(f"{state.prog}: {msg}", file=sys.stderr)


def detail(msg: str) -> None:
    """An explanation on stderr (only with ``-v``)."""
    if state.level >= 2:
        print(f"{state.prog}: {msg}", file=sys.stderr)


def warn(msg: str) -> None:
    """A warning on stderr (silenced by ``-q``)."""
    from cellwall.formats.errors import clip

    if state.level >= 1:
        print(f"{state.prog}: warning: {clip(msg)}", file=sys.stderr)


def fail(msg: str, code: int = 2):
    """One error line (long quoted values cut) and exit status ``code``."""
    from cellwall.formats.errors import clip

    print(f"{state.prog}: error: {clip(msg)}", file=sys.stderr)
    state.failed = True
    raise typer.Exit(code)


def verbose() -> bool:
    return state.level >= 2


def quiet() -> bool:
    return state.level == 0


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Library warnings wait until the next summary line or the end of the command, so a
    command that fails prints its one error line only."""
    state.pending.append(" ".join(str(message).split()))


class Progress:
    """Progress of a long step on stderr (rich.progress: a bar with elapsed and remaining
    time) when stderr is a terminal and not ``-q``; the ``-v`` detail lines otherwise, and
    nothing in pipes. Call it with the step number (and the largest move, for the
    iterative pattern steps); :meth:`done` ends the bar."""

    def __init__(self, what: str, total: int):
        self.what, self.total = what, max(int(total), 1)
        self.bar = None
        if sys.stderr.isatty() and state.level == 1:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )
            from rich.progress import Progress as Bar

            self.bar = Bar(
                TextColumn(f"{state.prog}: {{task.description}}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self.task = self.bar.add_task(what, total=self.total)
            self.bar.start()

    def __call__(self, step: int, move: float | None = None) -> None:
        extra = "" if move is None else f", largest move {move:.1e} h"
        if self.bar is not None:
            self.bar.update(self.task, completed=min(step, self.total))
        else:
            detail(f"{self.what} step {step}/{self.total}{extra}")

    def phase(self, step: int, name: str) -> None:
        """Name the phase now running (``step`` of ``total``)."""
        if self.bar is not None:
            self.bar.update(self.task, completed=step, description=f"{self.what}: {name}")
        else:
            detail(f"{self.what}: {name}")

    def done(self) -> None:
        if self.bar is not None:
            self.bar.update(self.task, completed=self.total)
            self.bar.stop()
            self.bar = None


def progress(what: str, total: int) -> Progress:
    return Progress(what, total)


# -- the command decorator -----------------------------------------------------------------
def _version_cb(ctx: typer.Context, value: bool) -> None:
    if value:
        typer.echo(f"{ctx.find_root().info_name or state.prog} (cellwall) {VERSION}")
        raise typer.Exit()


QuietOpt = Annotated[bool, typer.Option("-q", "--quiet", help="Print nothing on stderr.")]
VerboseOpt = Annotated[bool, typer.Option("-v", "--verbose", help="Explain more on stderr.")]
VersionOpt = Annotated[
    bool | None,
    typer.Option("--version", callback=_version_cb, is_eager=True, help="Show the version."),
]
_COMMON = (
    ("quiet", QuietOpt, False),
    ("verbose", VerboseOpt, False),
    ("version", VersionOpt, None),
)


def _one_line_main(base, prog_name: str | None = None):
    """A click command/group class whose usage errors are one line with exit status 2."""

    class OneLine(base):
        program = prog_name

        def main(self, args=None, prog_name=None, standalone_mode=True, **extra):
            if not standalone_mode:
                return super().main(args, prog_name, standalone_mode=False, **extra)
            name = prog_name or click.utils._detect_program_name()
            try:
                rv = super().main(args, name, standalone_mode=False, **extra)
            except click.exceptions.ClickException as e:
                from cellwall.formats.errors import clip

                where = self.program or (name.split()[0] if name else state.prog)
                print(f"{where}: error: {clip(e.format_message())} (see --help)", file=sys.stderr)
                sys.exit(2)
            except typer.Abort:
                print(f"{state.prog}: error: interrupted", file=sys.stderr)
                sys.exit(130)
            sys.exit(rv if isinstance(rv, int) else 0)

    OneLine.__name__ = base.__name__
    return OneLine


def make_app(name: str, help: str | None = None) -> typer.Typer:
    """A typer application for ``cw-NAME`` (one command, or a group of subcommands)."""
    return typer.Typer(
        name=name,
        help=help,
        cls=_one_line_main(typer.core.TyperGroup, name),
        add_completion=True,
        pretty_exceptions_enable=False,
        no_args_is_help=False,
        context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
        rich_markup_mode=None,
    )


# the options that name files a command writes: checked before the command starts
OUTPUT_OPTIONS = ("output", "report", "dxf", "vtu", "md", "png", "segments_dxf", "xlsx")


class Group:
    """Options declared once and shared by several commands: a command parameter whose
    default is a Group receives the group's values as one dict (name -> value)."""

    def __init__(self, *params: tuple[str, object, object]):
        self.params = params  # (name, Annotated type, default)

    def names(self) -> list[str]:
        return [n for n, _, _ in self.params]


def command(app: typer.Typer, help: str, name: str | None = None):
    """Declare ``fn`` as a command of ``app``: shared -q/-v/--version, guarded errors,
    option groups (:class:`Group` defaults) expanded in place.

    The function receives its own parameters only; the verbosity is set before it runs.
    """

    def deco(fn):
        guarded_fn = guarded(fn)
        sig = inspect.signature(fn, eval_str=True)
        groups: dict[str, list[str]] = {}
        params: list[inspect.Parameter] = []
        for p in sig.parameters.values():
            if isinstance(p.default, Group):
                groups[p.name] = p.default.names()
                params += [
                    inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=d, annotation=a)
                    for n, a, d in p.default.params
                ]
            else:
                params.append(p.replace(kind=inspect.Parameter.KEYWORD_ONLY))
        params += [
            inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=d, annotation=a)
            for n, a, d in _COMMON
        ]

        @functools.wraps(fn)
        def wrapper(**kw):
            setup(kw.pop("quiet", False), kw.pop("verbose", False))
            kw.pop("version", None)
            outputs = [kw.get(n) for n in OUTPUT_OPTIONS if isinstance(kw.get(n), str)]
            guarded(check_outputs, fn)(*outputs)  # before any work: no half a command
            for g, members in groups.items():
                kw[g] = {n: kw.pop(n) for n in members}
            from cellwall.formats.io import all_or_none

            with all_or_none(keep=_completed):  # every output, or none
                return guarded_fn(**kw)

        wrapper.__signature__ = sig.replace(parameters=params)
        wrapper.__annotations__ = {p.name: p.annotation for p in params}
        del wrapper.__wrapped__  # typer reads the signature above, not fn's
        cls = _one_line_main(typer.core.TyperCommand, app.info.name)
        app.command(name=name, help=help, cls=cls)(wrapper)
        return fn

    return deco


def _completed(exc: BaseException) -> bool:
    """A command that ends with an exit status but no error (``--strict``: a criterion
    failed) keeps its outputs."""
    return isinstance(exc, typer.Exit) and not state.failed


def _command_name(fn) -> str:
    module = fn.__module__.rsplit(".", 1)[-1]
    if module == "__main__":  # python -m cellwall.tools.NAME
        from pathlib import Path

        module = Path(sys.argv[0]).stem
    return "cw-" + module


def guarded(fn, command=None):
    """Turn the library's input errors into one line on stderr and exit status 2, and its
    warnings into warning lines (``command``: the function whose name the lines carry)."""
    prog_name = _command_name(command or fn)

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import warnings

        from cellwall.formats.errors import InputError

        state.prog = prog_name  # the command's own name, whatever modules it imports later
        state.pending = []
        state.failed = False
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("default")
                warnings.showwarning = _show_warning
                result = fn(*args, **kwargs)
            flush_warnings()
            return result
        except typer.Exit:
            flush_warnings()
            raise
        except InputError as e:
            given = kwargs.get("input")  # a library's error about the command's input model
            if e.source is None and isinstance(given, str) and not e.message.startswith("-"):
                e = e.located(source_name(given))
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
        except BrokenPipeError:
            raise
        except OSError as e:  # disk full, read-only folder, ...
            where = f"{e.filename}: " if getattr(e, "filename", None) else ""
            fail(f"{where}{e.strerror or e}")

    return wrapper


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt


def run(app: typer.Typer) -> None:
    """Entry point: run ``app``; SIGTERM cleans up like Ctrl-C; broken pipes exit quietly;
    OpenBLAS on one thread and no huge-page advice unless the environment says otherwise
    (:mod:`.runtime`)."""
    from .runtime import command_defaults

    command_defaults()
    try:
        signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread
        pass
    try:
        app()
    except BrokenPipeError:
        sys.exit(1)


# -- reading and writing -------------------------------------------------------------------
def command_line() -> str:
    """The command line as typed, for the model's provenance."""
    return " ".join([state.prog] + [shlex.quote(a) for a in sys.argv[1:]])


def resolve_output(output: str | None) -> str:
    """``-o`` given, or stdout when it is a pipe; else a clear error."""
    if output is not None:
        return output
    if not sys.stdout.isatty():
        return "-"
    fail("no output given: use -o PATH, or pipe stdout into another command")
    raise AssertionError  # unreachable


def check_outputs(*paths: str | None) -> None:
    """Refuse, before any work, outputs that cannot be written or that repeat."""
    from cellwall.formats.errors import InputError
    from cellwall.formats.io import check_writable

    given = [p for p in paths if p and p != "-"]
    if len(set(given)) != len(given):
        raise InputError(f"the same output path is given twice: {' '.join(given)}")
    for p in given:
        check_writable(p)


# how long a pipe on stdin may stay silent before the command says it is waiting (s)
STDIN_NOTE_AFTER = 2.0


def stdin_is_data() -> bool:
    """Whether stdin holds data to read: a regular file or a pipe (FIFO or socket).

    Not data: a terminal, a device such as ``/dev/null``, a closed or absent stdin. A
    stream without a file descriptor (an in-process test runner) counts as data unless
    it is a terminal.
    """
    import os
    import stat

    f = sys.stdin
    if f is None or getattr(f, "closed", False):
        return False
    try:
        fd = f.fileno()
    except (AttributeError, ValueError, OSError):
        return not f.isatty()
    try:
        mode = os.fstat(fd).st_mode
    except OSError:
        return False
    return stat.S_ISREG(mode) or stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode)


def input_or_stdin(path: str | None, what: str) -> str | None:
    """An optional INPUT: ``path`` when given; else ``-`` when stdin is a file or a pipe
    with data (read whole here, then offered again as stdin); else ``None``, and the
    command uses its built-in ``what`` (the caller says so). An empty stdin (end of file
    at once) is no input. A pipe silent for :data:`STDIN_NOTE_AFTER` seconds gets a note
    on stderr: the command waits for it (give INPUT, or ``</dev/null`` for the built-in).
    """
    import io

    if path is not None or not stdin_is_data():
        return path
    try:
        fd = sys.stdin.fileno()
    except (AttributeError, ValueError, OSError):
        fd = None
    if fd is not None:
        import os
        import select
        import stat

        if not stat.S_ISREG(os.fstat(fd).st_mode):
            ready, _, _ = select.select([fd], [], [], STDIN_NOTE_AFTER)
            if not ready:
                info(
                    f"waiting for the input on stdin (a pipe); give it as an argument, "
                    f"or </dev/null for {what}"
                )
    try:
        data = sys.stdin.buffer.read()
    except (AttributeError, ValueError, OSError):
        return None
    if not data.strip():
        detail(f"no input and an empty stdin: {what}")
        return None
    sys.stdin = io.TextIOWrapper(io.BytesIO(data), encoding="utf-8")
    return "-"


def source_name(path: str) -> str:
    """How messages name an input: its path, or ``<stdin>``."""
    return "<stdin>" if path == "-" else path


def read_input(path: str, fmt: str | None = None, **options):
    """Read the command's input model (path or ``-``)."""
    from cellwall.formats.io import read_model

    if path == "-" and sys.stdin is not None and sys.stdin.isatty():
        info("reading the model from the terminal (stdin); end with Ctrl-D")
    notes: list[str] | None = None
    if "notes" not in options and path != "-":
        from cellwall.formats.registry import carrier_for

        if "notes" in carrier_for(path, fmt, role="read").read_options:
            notes = options["notes"] = []  # what a drawing reader read and ignored
    model = read_model(path, fmt, **options)
    for note in notes or ():
        info(note)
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


def record(model, step: str, **params) -> None:
    """Put the effective parameters of this step into the model's meta: ``steps`` (the
    chain of pattern steps, e.g. ``tri+hex``) and ``parameters`` (``grid.size=11.2 ...``),
    which cw-compare reports; ``None`` values are left out."""
    command = state.prog.removeprefix("cw-")
    steps = [x for x in model.meta.get("steps", "").split("+") if x]
    model.meta["steps"] = "+".join([*steps, step])
    words = model.meta.get("parameters", "").split()
    words += [
        f"{command}.{k.replace('_', '-')}={v:g}"
        if isinstance(v, float)
        else f"{command}.{k.replace('_', '-')}={v}"
        for k, v in params.items()
        if v is not None
    ]
    model.meta["parameters"] = " ".join(words)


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
