"""Lazy package exports: a job package (``cutting``, ``ucs``, ``field``) names
its public objects and the submodule of each, and imports a submodule only
when one of its names is first used, so that ``<package>.config`` stays light
for the command line."""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(package: str, exports: dict[str, str]) -> Callable[[str], object]:
    """The module ``__getattr__`` of ``package`` for ``exports`` (name ->
    relative submodule)."""

    def __getattr__(name: str):
        if name in exports:
            return getattr(importlib.import_module(exports[name], package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
