"""The carrier registry: every file format a model is read from or written to.

Each carrier is one :class:`Carrier`: a name, its file endings, a reader and/or a writer
and one line saying what it carries. ``formats.io`` dispatches through this map only, the
``--from/--to`` help and the error messages list what is registered, and
``docs/formats.md`` describes each registered carrier (a test checks they agree).

Readers and writers are given as callables or as ``"module:function"`` strings, imported
on first use, so registering a carrier costs nothing at start-up (``--help`` stays fast).

- ``read(path, **options) -> Model``
- ``write(model, path, **options)``: writes the file at ``path`` (``formats.io`` hands it
  a temporary path and renames it into place); a writer of several files
  (``multi_file=True``) returns the list of files it wrote and manages their atomicity.
- ``loads(text, source) -> Model`` / ``dumps(model) -> str``: text carriers that stream
  through stdin and stdout.

Add a carrier: a module under ``formats/`` with its reader/writer, one :func:`register`
call in :mod:`cellwall.formats.carriers`, and its tests. Third-party packages register
theirs through the ``cellwall.carriers`` entry-point group (a callable that calls
:func:`register`).

>>> from cellwall.formats.registry import carrier_for
>>> carrier_for("wall.dxf").name
'dxf'
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import InputError

STDIO = "-"
Fn = Callable[..., Any] | str | None


@dataclass(frozen=True)
class Carrier:
    """One file format: its name, endings (the first is the one written), functions."""

    name: str
    extensions: tuple[str, ...]
    carries: str
    read: Fn = None
    write: Fn = None
    loads: Fn = None
    dumps: Fn = None
    multi_file: bool = False
    read_options: tuple[str, ...] = ()
    write_options: tuple[str, ...] = ()

    @property
    def can_read(self) -> bool:
        return self.read is not None or self.loads is not None

    @property
    def can_write(self) -> bool:
        return self.write is not None or self.dumps is not None

    @property
    def streams(self) -> bool:
        """Reads stdin and writes stdout."""
        return self.loads is not None and self.dumps is not None

    def function(self, role: str) -> Callable[..., Any]:
        """The reader/writer ``role`` ('read', 'write', 'loads', 'dumps'), imported."""
        fn = getattr(self, role)
        if fn is None:
            raise InputError(f"the {self.name} carrier has no {role} function")
        if isinstance(fn, str):
            module, _, attr = fn.partition(":")
            fn = getattr(importlib.import_module(module), attr)
        return fn


_CARRIERS: dict[str, Carrier] = {}
_plugins_loaded = False


def register(carrier: Carrier) -> Carrier:
    """Add ``carrier`` (replacing one of the same name); return it."""
    if not carrier.extensions or not all(e.startswith(".") for e in carrier.extensions):
        raise ValueError(f"carrier {carrier.name}: extensions must start with '.'")
    if not carrier.can_read and not carrier.can_write:
        raise ValueError(f"carrier {carrier.name}: needs a reader or a writer")
    _CARRIERS[carrier.name] = carrier
    return carrier


def deregister(name: str) -> None:
    """Remove the carrier ``name`` (for tests)."""
    _CARRIERS.pop(name, None)


def carriers() -> list[Carrier]:
    """Every registered carrier, in registration order."""
    _ensure_loaded()
    return list(_CARRIERS.values())


def names(role: str | None = None) -> list[str]:
    """Carrier names; ``role`` 'read' or 'write' keeps those that can."""
    out = carriers()
    if role == "read":
        out = [c for c in out if c.can_read]
    elif role == "write":
        out = [c for c in out if c.can_write]
    return [c.name for c in out]


def _listing(role: str) -> str:
    return ", ".join(
        f"{c.name} ({' '.join(c.extensions)})"
        for c in carriers()
        if (c.can_read if role == "read" else c.can_write)
    )


def get(name: str) -> Carrier:
    """The carrier called ``name`` (or one of its endings, with or without the dot)."""
    _ensure_loaded()
    key = name.lower().strip()
    if key in _CARRIERS:
        return _CARRIERS[key]
    dotted = key if key.startswith(".") else f".{key}"
    for c in _CARRIERS.values():
        if dotted in c.extensions:
            return c
    raise InputError(f"unknown format {name!r} (known: {', '.join(_CARRIERS)})")


def carrier_for(path: str | None, explicit: str | None = None, role: str | None = None) -> Carrier:
    """The carrier of ``path``: ``explicit`` if given, else by extension; stdio is native.

    ``role`` 'read' or 'write' refuses a carrier that cannot do it, naming those that can.
    """
    if explicit:
        c = get(explicit)
    elif path in (None, STDIO):
        c = get("native")
    else:
        c = _by_extension(path, role or "read")
    if role == "read" and not c.can_read:
        raise InputError(
            f"cannot read {c.name} ({' '.join(c.extensions)}): known readers are "
            f"{_listing('read')}",
            None if path in (None, STDIO) else path,
        )
    if role == "write" and not c.can_write:
        raise InputError(
            f"cannot write {c.name} ({' '.join(c.extensions)}): known writers are "
            f"{_listing('write')}",
            None if path in (None, STDIO) else path,
        )
    return c


def _by_extension(path: str, role: str) -> Carrier:
    _ensure_loaded()
    name = Path(path).name.lower()
    best: Carrier | None = None
    best_len = 0
    for c in _CARRIERS.values():  # the longest matching ending wins (.tar.gz-like endings)
        for e in c.extensions:
            if name.endswith(e) and len(e) > best_len:
                best, best_len = c, len(e)
    if best is None:
        suffix = Path(path).suffix.lower()
        raise InputError(
            f"cannot tell the format from the extension {suffix or '(none)'!r}; use a "
            f"known extension or --from/--to: {_listing(role)}",
            path,
        )
    return best


def _ensure_loaded() -> None:
    """Register the built-in carriers, then any from installed plug-ins (once)."""
    global _plugins_loaded
    if "native" not in _CARRIERS:
        from . import carriers as _builtin  # noqa: F401  (registers on import)
    if not _plugins_loaded:
        _plugins_loaded = True
        try:
            from importlib.metadata import entry_points

            for ep in entry_points(group="cellwall.carriers"):
                ep.load()()
        except Exception as e:  # a broken plug-in must not stop the built-in carriers
            import warnings

            warnings.warn(f"a cellwall.carriers plug-in failed to load: {e}", stacklevel=2)
