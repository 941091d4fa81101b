"""Read and write a model in any registered carrier, by format name or file extension.

The carriers are those of :mod:`cellwall.formats.registry`. Writers are atomic: the data
goes to a temporary file beside the target, which is renamed over it only when complete,
so a failed write never leaves a half-written or clobbered output. A symbolic link is
followed and its target replaced (the link stays); a device, FIFO or socket
(``/dev/stdout``, ``/dev/null``, a named pipe) is written straight through once the data
is complete, never replaced. Readers never modify their input.
"""

from __future__ import annotations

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


def format_of(path: str | None, explicit: str | None = None) -> str:
    """The carrier name for ``path``: ``explicit`` if given, else by extension."""
    return registry.carrier_for(path, explicit).name


def read_model(path: str, fmt: str | None = None, **options) -> Model:
    """Read a model from ``path`` (``-`` for stdin) with the carrier of its extension."""
    src = "<stdin>" if path == STDIO else path
    carrier = registry.carrier_for(path, fmt, role="read")
    if path != STDIO:
        p = Path(path)
        if not p.exists():
            raise InputError("no such file", src)
        if p.is_dir():
            raise InputError("is a directory, not a file", src)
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
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
            os.chmod(tmp, 0o644)
            os.replace(tmp, t)
    except BaseException:
        for tmp in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
