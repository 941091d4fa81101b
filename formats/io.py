"""Read and write a model in any registered carrier, by format name or file extension.

The carriers are those of :mod:`cellwall.formats.registry`. Writers are atomic: the data
goes to a temporary file beside the target, which is renamed over it only when complete,
so a failed write never leaves a half-written or clobbered output. A symbolic link is
followed and its target replaced (the link stays); a device, FIFO or socket
(``/dev/stdout``, ``/dev/null``, a named pipe) is written straight through once the data
is complete, never replaced. Readers never modify their input. Within
:func:`all_or_none`, the completed temporaries wait and are renamed together at its end
(or all removed), so a command writing several files writes all of them or none.
"""

from __future__ import annotations

import contextvars
import os
import shutil
import stat
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from . import registry
from .errors import InputError
from .model import Model

STDIO = registry.STDIO

# (temporary, target) pairs completed within all_or_none(), renamed at its end
_waiting: contextvars.ContextVar[list[tuple[str, Path]] | None] = contextvars.ContextVar(
    "cellwall_waiting_outputs", default=None
)


def format_of(path: str | None, explicit: str | None = None) -> str:
    """The carrier name for ``path``: ``explicit`` if given, else by extension."""
    return registry.carrier_for(path, explicit).name


def read_model(path: str, fmt: str | None = None, **options) -> Model:
    """Read a model from ``path`` (``-`` for stdin) with the carrier of its extension."""
    src = "<stdin>" if path == STDIO else path
    if path != STDIO:
        p = Path(path)
        if not p.exists():
            raise InputError("no such file", src)
        if p.is_dir():
            raise InputError("is a directory, not a file", src)
    carrier = registry.carrier_for(path, fmt, role="read")
    try:
        if carrier.loads is not None and (path == STDIO or carrier.read is None):
            return carrier.function("loads")(_read_text(path, src), src, **options)
        if path == STDIO:
            raise InputError(f"{carrier.name} input cannot come from stdin; give a file path", src)
        return carrier.function("read")(path, **options)
    except InputError as e:
        if e.source is None:  # e.g. a consistency error located by line only
            raise e.located(src) from None
        raise


def write_model(model: Model, path: str, fmt: str | None = None, **options) -> list[str]:
    """Write ``model`` to ``path`` (``-`` for stdout); return the files written."""
    carrier = registry.carrier_for(path, fmt, role="write")
    if carrier.dumps is not None and (path == STDIO or carrier.write is None):
        text = carrier.function("dumps")(model, **options)
        if path == STDIO:
            _write_stdout(text)
            return []
        with atomic_path(path, suffix=carrier.extensions[0]) as tmp:
            Path(tmp).write_text(text, encoding="utf-8")
        return [path]
    if path == STDIO:
        raise InputError(f"{carrier.name} output cannot go to stdout; give a file path with -o")
    writer = carrier.function("write")
    if carrier.multi_file:
        return list(writer(model, path, **options) or [path])
    with atomic_path(path, suffix=carrier.extensions[0]) as tmp:
        writer(model, tmp, **options)
    return [path]


def _read_text(path: str, src: str) -> str:
    try:
        data = sys.stdin.buffer.read() if path == STDIO else Path(path).read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", src) from None
    except (AttributeError, ValueError):  # stdin closed or absent
        raise InputError("cannot read: standard input is closed", src) from None
    if b"\x00" in data:
        line = data[: data.index(b"\x00")].count(b"\n") + 1
        raise InputError("not a text file (binary data: a NUL byte)", src, line)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise InputError("not UTF-8 text", src, line) from None


def _write_stdout(text: str) -> None:
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away: not our error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


def is_special(path: str | os.PathLike) -> bool:
    """True for an existing device, FIFO or socket (written through, never replaced)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def _final(path: str | os.PathLike) -> Path:
    """The file a write to ``path`` lands in: a symbolic link's target, else ``path``."""
    p = Path(path)
    return Path(os.path.realpath(p)) if p.is_symlink() else p


def check_writable(path: str) -> None:
    """Refuse, before any work, an output that cannot be written (folder, permission)."""
    if path == STDIO or is_special(path):
        return
    target = _final(path)
    parent = target.parent
    if target.is_dir():
        raise InputError("is a directory, not a file", path)
    if not parent.exists():
        raise InputError("output folder does not exist", str(parent))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError("cannot write in this folder (permission denied)", str(parent))


@contextmanager
def _through(target: Path, suffix: str):
    """A temporary file whose complete content is then copied into a device or pipe."""
    folder = tempfile.mkdtemp(prefix=".cellwall-")
    tmp = os.path.join(folder, "out" + suffix)
    try:
        yield tmp
        with open(tmp, "rb") as src, open(target, "wb") as dst:
            shutil.copyfileobj(src, dst)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@contextmanager
def all_or_none(keep=lambda exc: False):
    """Hold back the renames of the atomic writes made inside: at the end rename every
    completed temporary over its target; on an exception remove them all, unless
    ``keep(exc)`` is true (then the outputs still appear). Nested uses join the outer one."""
    if _waiting.get() is not None:
        yield
        return
    waiting: list[tuple[str, Path]] = []
    token = _waiting.set(waiting)
    try:
        try:
            yield
        except BaseException as e:
            if not keep(e):
                raise
            _commit(waiting)
            raise
        _commit(waiting)
    except BaseException:
        for tmp, _ in waiting:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
    finally:
        _waiting.reset(token)


def _commit(waiting: list[tuple[str, Path]]) -> None:
    while waiting:
        tmp, target = waiting[0]
        os.replace(tmp, target)
        waiting.pop(0)


def _done(tmp: str, target: Path) -> None:
    """A complete temporary: renamed over its target now, or at the end of all_or_none."""
    os.chmod(tmp, 0o644)
    waiting = _waiting.get()
    if waiting is None:
        os.replace(tmp, target)
    else:
        waiting.append((tmp, target))


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None):
    """Yield a temporary path beside ``path``; rename it over ``path`` on success.

    ``suffix`` is the temporary file's ending (default: that of ``path``). A symbolic link
    is followed (its target is replaced); a device or FIFO is written through.
    """
    if is_special(path):
        with _through(Path(path), suffix or Path(path).suffix) as tmp:
            yield tmp
        return
    target = _final(path)
    if target.parent and not target.parent.exists():
        raise InputError("output folder does not exist", str(target.parent))
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=suffix or target.suffix, dir=target.parent or "."
        )
    except PermissionError:
        raise InputError("cannot write in this folder (permission denied)", str(path)) from None
    os.close(fd)
    try:
        yield tmp
        _done(tmp, target)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        _name_output(e, path)
        raise


def _name_output(e: BaseException, path) -> None:
    """A failed write (disk full, file too large) as an error naming the output."""
    if isinstance(e, OSError) and e.filename is None:
        raise InputError(f"cannot write: {e.strerror or e}; nothing written", str(path)) from None


@contextmanager
def atomic_paths(paths: list[str]):
    """Like :func:`atomic_path` for several files that must appear together."""
    tmps: list[str] = []
    targets = [_final(p) for p in paths]
    try:
        for t in targets:
            if not t.parent.exists():
                raise InputError("output folder does not exist", str(t.parent))
            fd, tmp = tempfile.mkstemp(prefix=f".{t.name}.", suffix=t.suffix, dir=t.parent)
            os.close(fd)
            tmps.append(tmp)
        yield tmps
        for tmp, t in zip(tmps, targets, strict=True):
            _done(tmp, t)
    except BaseException as e:
        for tmp in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)
        _name_output(e, paths[0])
        raise
