"""Command-line values converted without building pydantic validators when they are plain.

typer (0.2x) converts every parameter's value with a pydantic ``TypeAdapter``; importing
that machinery and building the adapters costs some 0.06-0.1 CPU s in every command,
more than many commands' own work on a small model. Here a parameter of type ``str``,
``bool``, ``int`` or ``float`` (no parser, no range) takes a value that is already of its
type as it is, and a number written plainly (``12``, ``-0.5``, ``1e-3``) through ``int``
or ``float``, which give the same value as pydantic (tests/tools/test_coercion.py); any
other value (a bad number, ``inf``, ``1_000``, a list) goes to typer's own conversion,
built on first use, so its messages are typer's.
"""

from __future__ import annotations

import re
from typing import Any, get_args, get_origin

_FLOAT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_INT = re.compile(r"[+-]?\d+")
_MISS = object()


def plain_value(annotation: Any, value: Any) -> Any:
    """``value`` as ``annotation`` (str, bool, int, float) when that is plain, else a
    sentinel (:data:`_MISS`) meaning: let typer convert it."""
    if annotation is str:
        return value if type(value) is str else _MISS
    if annotation is bool:
        return value if type(value) is bool else _MISS
    if annotation is float:
        if type(value) is float:
            return value
        if type(value) is str and _FLOAT.fullmatch(value):
            return float(value)
        return _MISS
    if annotation is int:
        if type(value) is int:
            return value
        if type(value) is str and _INT.fullmatch(value) and len(value) < 19:
            return int(value)
    return _MISS


def plain_values(annotation: Any, value: Any, multiple: bool) -> Any:
    """The same for ``list[T]`` (a repeated option) and ``tuple[T, ...]`` (an option of
    several values) of plain T, or the sentinel."""
    if multiple and value is None:
        return ()
    if not isinstance(value, list | tuple):
        return _MISS
    args = get_args(annotation)
    if get_origin(annotation) is list and multiple:
        args = args * len(value)
    elif get_origin(annotation) is not tuple or multiple or Ellipsis in args:
        return _MISS
    if len(args) != len(value):
        return _MISS
    out = [plain_value(a, v) for a, v in zip(args, value, strict=True)]
    if any(v is _MISS for v in out):
        return _MISS
    return out if get_origin(annotation) is list else tuple(out)


class _PlainParam:
    """Stands in for typer's runtime parameter; builds the real one when a value is not
    plain."""

    def __init__(self, descriptor, build):
        self.descriptor, self._build, self._full = descriptor, build, None

    def coerce(self, value: Any, param, ctx) -> Any:
        annotation = self.descriptor.annotation
        if get_origin(annotation) in (list, tuple):
            out = plain_values(annotation, value, param.multiple or param.nargs == -1)
        elif param.multiple or param.nargs == -1:
            out = _MISS
        else:
            out = None if value is None else plain_value(annotation, value)
        if out is not _MISS:
            return out
        if self._full is None:
            self._full = self._build(self.descriptor)
        return self._full.coerce(value, param=param, ctx=ctx)


_PLAIN = (str, bool, int, float)


def _plain(descriptor) -> bool:
    info = descriptor.parameter_info
    kind = descriptor.annotation
    if get_origin(kind) in (list, tuple):
        kinds = tuple(a for a in get_args(kind) if a is not Ellipsis)
    else:
        kinds = (kind,)
    return (
        all(k in _PLAIN for k in kinds)
        and getattr(descriptor, "file_annotation", None) is None
        and getattr(info, "parser", None) is None
        and getattr(info, "min", None) is None
        and getattr(info, "max", None) is None
        and not getattr(info, "clamp", False)
    )


def install() -> bool:
    """Route typer's parameter conversion through :class:`_PlainParam` (once); False if
    this typer has no such hook (nothing changes then)."""
    import typer.core

    build = getattr(typer.core, "build_runtime_param", None)
    if build is None or getattr(build, "_plain", False):
        return False

    def build_runtime_param(descriptor):
        return _PlainParam(descriptor, build) if _plain(descriptor) else build(descriptor)

    build_runtime_param._plain = True  # type: ignore[attr-defined]
    typer.core.build_runtime_param = build_runtime_param
    return True
