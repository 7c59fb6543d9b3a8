"""The one config layer: every job's inputs are a dataclass deriving from
:class:`Config`, built from keyword arguments, a dict (:meth:`Config.from_dict`)
or a TOML file (:meth:`Config.from_toml`). Unknown keys and values of the wrong
type are refused with the key's name before any work; a field that holds a
run parameter of the core (declared with :func:`pebbledem.params.param`) is
range-checked there, against the core's schema, and each job's own
``validate`` then checks what is the job's own. The dataclass defaults are the
only defaults: the command line builds its help from them (:meth:`Config.default`).

Light on purpose (standard library only) so that the command line can import
every job's config at start-up.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

from ._core import InputError

__all__ = ["Config", "read_toml"]

C = TypeVar("C", bound="Config")


def read_toml(path: str | Path, what: str) -> dict:
    """Parses a TOML file; a missing, undecodable or invalid file is an
    InputError naming ``what`` and the path (one place for every TOML reader)."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{what} {path} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{what} {path} is not valid TOML: {e}") from None


def _kind(tp: str) -> tuple[str, bool]:
    """(base type name, None allowed) of an annotation string such as ``'float | None'``."""
    parts = [p.strip() for p in tp.split("|")]
    optional = "None" in parts
    parts = [p for p in parts if p != "None"]
    return (parts[0] if len(parts) == 1 else tp), optional


def _ok(value: Any, base: str) -> bool:
    if base == "float":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if base == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if base == "bool":
        return isinstance(value, bool)
    if base == "str":
        return isinstance(value, str)
    if base.startswith("list[") and base.endswith("]"):
        inner = base[5:-1]
        return isinstance(value, (list, tuple)) and all(_ok(v, inner) for v in value)
    if base.startswith("dict"):
        return isinstance(value, Mapping)
    return True  # an annotation this layer does not know: left to validate()


class Config:
    """Mixin of the job configs (dataclasses): construction from dicts and
    TOML with the keys and types checked, and the defaults for the CLI."""

    @classmethod
    def keys(cls) -> list[str]:
        """The config's keys, in declaration order."""
        return [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]

    @classmethod
    def default(cls, key: str) -> Any:
        """The default of ``key`` (what the CLI shows in its help)."""
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            if f.name == key:
                if f.default is not dataclasses.MISSING:
                    return f.default
                if f.default_factory is not dataclasses.MISSING:
                    return f.default_factory()
        raise KeyError(key)

    @classmethod
    def from_dict(cls: type[C], d: Mapping[str, Any], source: str = "config") -> C:
        """A config from ``d``; unknown keys and wrong types are an InputError
        naming the key, the value and what is allowed (``source`` says where
        the keys came from)."""
        if not isinstance(d, Mapping):
            raise InputError(f"{source}: a table of keys is needed; got {type(d).__name__}")
        known = cls.keys()
        bad = sorted(set(d) - set(known))
        if bad:
            raise InputError(f"{source}: unknown keys {bad}; allowed: {sorted(known)}")
        cfg = cls(**dict(d))  # type: ignore[call-arg]
        cfg.check_types(source)
        return cfg

    @classmethod
    def from_toml(cls: type[C], path: str | Path, what: str = "config file") -> C:
        """A config from a TOML file of its keys."""
        return cls.from_dict(read_toml(path, what), f"{what} {path}")

    def check_types(self, source: str = "config") -> None:
        """Every field holds a value of its declared type (ints count as
        floats, bools never count as numbers); floats must be finite; a run
        parameter lies in the range the core's schema declares."""
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            base, optional = _kind(f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type)))
            if v is None and optional:
                continue
            if not _ok(v, base):
                raise InputError(f"{source}: invalid input `{f.name}` = {v!r}: must be a {f.type}")
            if base == "float" and not math.isfinite(v) and "param" not in f.metadata:  # a parameter: the schema's words
                raise InputError(f"{source}: invalid input `{f.name}` = {v!r}: a finite number")
        from .params import check_params

        check_params(self, source)

    def engine_params(self) -> dict[str, Any]:
        """The engine parameters this config holds, by their engine keys
        (the keywords of :class:`pebbledem.Simulation`)."""
        from .params import engine_params

        return engine_params(self)

    def to_dict(self) -> dict[str, Any]:
        """The config as a plain dict (what summaries and checkpoints record)."""
        return dataclasses.asdict(self)  # type: ignore[call-overload]
