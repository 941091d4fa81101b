"""Read and write a model in any carrier, by format name or file extension.

Writers are atomic: the data goes to a temporary file beside the target, which is renamed
over it only when complete, so a failed write never leaves a half-written or clobbered
output. Readers never modify their input.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError
from .model import Model

# format name -> file endings (first is the default when writing)
FORMATS: dict[str, tuple[str, ...]] = {
    "native": (".txt", ".cw", ".cwm"),
    "pair": (".nodes", ".conn"),
    "dxf": (".dxf",),
    "xlsx": (".xlsx",),
    "vtu": (".vtu",),
    "vtk": (".vtk",),
}
STDIO = "-"


def format_of(path: str | None, explicit: str | None = None) -> str:
    """The format for ``path``: ``explicit`` if given, else by extension; stdio is native."""
    if explicit:
        f = explicit.lower().lstrip(".")
        for name, exts in FORMATS.items():
            if f == name or f".{f}" in exts:
                return name
        raise InputError(f"unknown format {explicit!r} (known: {', '.join(FORMATS)})")
    if path in (None, STDIO):
        return "native"
    suffix = Path(path).suffix.lower()
    for name, exts in FORMATS.items():
        if suffix in exts:
            return name
    raise InputError(
        f"cannot tell the format from the extension {suffix or '(none)'!r}; "
        f"use a known extension or --from/--to ({', '.join(FORMATS)})",
        path,
    )


def read_model(path: str, fmt: str | None = None, **options) -> Model:
    """Read a model from ``path`` (``-`` for stdin)."""
    fmt = format_of(path, fmt)
    src = "<stdin>" if path == STDIO else path
    if path != STDIO:
        p = Path(path)
        if not p.exists():
            raise InputError("no such file", src)
        if p.is_dir():
            raise InputError("is a directory, not a file", src)
    try:
        return _read(path, fmt, src, options)
    except InputError as e:
        if e.source is None:  # e.g. a consistency error located by line only
            raise e.located(src) from None
        raise


def _read(path: str, fmt: str, src: str, options: dict) -> Model:
    if fmt == "native":
        from .native import loads

        return loads(_read_text(path, src), src, **options)
    if path == STDIO:
        raise InputError(f"{fmt} input cannot come from stdin; give a file path", src)
    if fmt == "pair":
        from .pair import read_pair

        return read_pair(path, **options)
    if fmt == "dxf":
        from .dxf import read_dxf

        return read_dxf(path, **options)
    if fmt == "xlsx":
        from .xlsx import read_xlsx

        return read_xlsx(path, **options)
    from .mesh import read_mesh

    return read_mesh(path, **options)


def write_model(model: Model, path: str, fmt: str | None = None, **options) -> list[str]:
    """Write ``model`` to ``path`` (``-`` for stdout); return the files written."""
    fmt = format_of(path, fmt)
    if fmt == "native":
        from .native import dumps

        text = dumps(model)
        if path == STDIO:
            _write_stdout(text)
            return []
        with atomic_path(path) as tmp:
            Path(tmp).write_text(text, encoding="utf-8")
        return [path]
    if path == STDIO:
        raise InputError(f"{fmt} output cannot go to stdout; give a file path with -o")
    if fmt == "pair":
        from .pair import write_pair

        return write_pair(model, path, **options)
    if fmt == "dxf":
        from .dxf import write_dxf

        writer: Callable = write_dxf
    elif fmt == "xlsx":
        from .xlsx import write_xlsx

        writer = write_xlsx
    else:
        from .mesh import write_mesh

        writer = write_mesh
    with atomic_path(path) as tmp:
        writer(model, tmp, **options)
    return [path]


def _read_text(path: str, src: str) -> str:
    try:
        data = sys.stdin.buffer.read() if path == STDIO else Path(path).read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", src) from None
    if b"\x00" in data[:4096]:
        raise InputError("not a text file (binary data)", src, 1)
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


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None):
    """Yield a temporary path beside ``path``; rename it over ``path`` on success."""
    target = Path(path)
    if target.parent and not target.parent.exists():
        raise InputError("output folder does not exist", str(target.parent))
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=suffix or target.suffix, dir=target.parent or "."
    )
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
    targets = [Path(p) for p in paths]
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
