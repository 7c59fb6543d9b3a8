"""The run parameters as the core declares them, and their one path into every
layer above it.

Every engine-level parameter (time step and its rule, damping, threads,
density scale, sleeping, the impact load, the drive chain, body friction and
contact damping) is declared once, in the Rust core (``pebbledem_core::schema``:
key, default, unit, allowed range, a one-line doc) and exported by the binding
as ``_core.PARAM_SCHEMA``. From that one declaration this module builds

- :data:`SCHEMA`, a :class:`Spec` per key, whose :meth:`Spec.check` is the only
  range check of the Python layers (the core checks the same ranges again);
- :func:`param`, the dataclass field a job config declares for a parameter
  (it carries the key; the config layer checks it through the schema, and a
  job's own default, where it differs from the engine's, is written there);
- :class:`EngineParams`, the engine-parameter type (the ``engine`` group), and
  :func:`engine_params`, which collects a config's engine parameters for
  :class:`pebbledem.Simulation`;
- :func:`add_option`, the command-line flag of a config field, its type,
  choices and help read off the schema.

Light on purpose (no numpy): the command line imports it at start-up.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from . import _core
from ._core import InputError

__all__ = ["Spec", "SCHEMA", "JOB_DEFAULTS", "param", "spec_of", "params_of", "check_params", "engine_params",
           "EngineParams", "add_option"]


@dataclasses.dataclass(frozen=True)
class Spec:
    """One run parameter as the core declares it."""

    key: str  #: the key a user types (configs, TOML, sweeps)
    group: str  #: engine, impact, drive, axial, friction or body
    field: str  #: the name the core's errors use
    flag: str  #: the command-line flag without its dashes
    kind: str  #: float, int, choice or vec2
    choices: tuple[str, ...]  #: the words of a choice
    default: Any  #: the engine's default (None: off, automatic or required)
    required: bool  #: no default: a caller must give it
    optional: bool  #: None is a value (the feature off, or automatic)
    unit: str  #: SI unit ("" when dimensionless)
    lo: float
    lo_closed: bool
    hi: float
    hi_closed: bool
    allowed: str  #: the allowed values in words, as errors print them
    doc: str  #: one line

    @property
    def annotation(self) -> str:
        """The type annotation of a config field holding it."""
        base = {"float": "float", "int": "int", "choice": "str", "vec2": "list[float]"}[self.kind]
        return f"{base} | None" if self.optional else base

    def contains(self, v: float) -> bool:
        """Whether the number ``v`` is finite and in the range."""
        return (math.isfinite(v) and (v > self.lo or (self.lo_closed and v == self.lo))
                and (v < self.hi or (self.hi_closed and v == self.hi)))

    def check(self, value: Any, name: str | None = None, source: str | None = None) -> None:
        """Refuses ``value`` outside the declared range or choices with an
        :class:`~pebbledem.InputError` naming ``name`` (default: the key),
        the value and what is allowed."""
        name = name or self.key
        if value is None and self.optional:
            return
        ok: bool
        if self.kind == "choice":
            ok = value in self.choices
        elif self.kind == "vec2":
            ok = (isinstance(value, (list, tuple)) and len(value) == 2
                  and all(_is_number(x) and self.contains(float(x)) for x in value))
        elif self.kind == "int":
            ok = isinstance(value, int) and not isinstance(value, bool) and self.contains(float(value))
        else:
            ok = _is_number(value) and self.contains(float(value))
        if not ok:
            head = f"{source}: " if source else ""
            raise InputError(f"{head}invalid input `{name}` = {value!r}: {self.allowed}")

    def help(self, default: Any = dataclasses.MISSING) -> str:
        """Command-line help: the doc, the unit, the allowed values, the default."""
        text = f"{self.doc}; {self.allowed}"  # the allowed values carry the unit
        if default is not dataclasses.MISSING:
            text += f" (default {'none' if default is None else default})"
        return text.replace("%", "%%")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _spec(d: Mapping[str, Any]) -> Spec:
    d = dict(d)
    d["choices"] = tuple(d["choices"])
    if d["kind"] == "vec2" and d["default"] is not None:
        d["default"] = tuple(d["default"])
    return Spec(**d)


#: Every run parameter by key, as the core declares it.
SCHEMA: dict[str, Spec] = {d["key"]: _spec(d) for d in _core.PARAM_SCHEMA}

#: Where every job (the lab tests, the studies, the cuts) departs from the
#: engine's defaults, the one place it is written: the automatic step follows
#: the whole assembly's critical step (2.1-2.4 x the per-disk bound on the lab
#: cores, about 1.8 x on the cutting rocks; docs/theory.md, "The time step"),
#: and a job uses both cores (results do not depend on it). The engine's own
#: defaults (per-disk, one thread) stay what packing and bonding use.
JOB_DEFAULTS: dict[str, Any] = {"critical_step": "system", "threads": 2}


def param(key: str, default: Any = dataclasses.MISSING) -> Any:
    """The dataclass field of a job config that holds run parameter ``key``:
    its default is ``default`` where the job's differs (otherwise the job
    default of :data:`JOB_DEFAULTS`, otherwise the engine's), its type and
    range come from the schema (checked by :meth:`pebbledem.config.Config.check_types`)."""
    s = SCHEMA[key]  # a KeyError here is a bug: an undeclared parameter
    if default is dataclasses.MISSING:
        default = JOB_DEFAULTS.get(key, s.default)
    if s.required and default is None:
        raise TypeError(f"parameter {key!r} has no engine default: the config must give one")
    if isinstance(default, tuple):
        return dataclasses.field(default_factory=lambda: list(default), metadata={"param": key})
    return dataclasses.field(default=default, metadata={"param": key})


def spec_of(f: dataclasses.Field) -> Spec | None:
    """The :class:`Spec` a config field holds, or None."""
    key = f.metadata.get("param")
    return SCHEMA[key] if key else None


def params_of(cfg_or_cls: Any) -> dict[str, Spec]:
    """{field name: Spec} of the fields of a config (class or instance) that
    hold run parameters."""
    return {f.name: s for f in dataclasses.fields(cfg_or_cls) if (s := spec_of(f)) is not None}


def check_params(cfg: Any, source: str | None = None) -> None:
    """Checks every run-parameter field of ``cfg`` against the schema."""
    for name, s in params_of(cfg).items():
        s.check(getattr(cfg, name), name, source)


def engine_params(cfg: Any) -> dict[str, Any]:
    """{engine key: value} of the ``engine``-group parameters ``cfg`` holds:
    the keywords of :class:`pebbledem.Simulation` (and
    :meth:`pebbledem.sample.Sample.to_simulation`) for this config."""
    out = {}
    for name, s in params_of(cfg).items():
        if s.group == "engine":
            v = getattr(cfg, name)
            out[s.key] = tuple(v) if s.kind == "vec2" else v
    return out


def _engine_type() -> type:
    from .config import Config

    fields = [(k, s.annotation, param(k) if k not in JOB_DEFAULTS else param(k, s.default))
              for k, s in SCHEMA.items() if s.group == "engine"]
    cls = dataclasses.make_dataclass("EngineParams", fields, bases=(Config,))
    cls.__module__ = __name__
    cls.__doc__ = ("The engine's run parameters (SI) with the engine's defaults, built from the core's schema: "
                   + "; ".join(f"``{k}``: {s.doc}" for k, s in SCHEMA.items() if s.group == "engine") + ".")
    cls.validate = lambda self: self.check_types("engine parameters")  # type: ignore[attr-defined]
    return cls


#: The engine-parameter type: one field per ``engine`` parameter of the schema,
#: with the engine's defaults; ``EngineParams(**kw).validate()`` checks them.
EngineParams = _engine_type()


def add_option(parser: Any, cfg_cls: type, name: str, *, flag: str | None = None, default: Any = dataclasses.MISSING,
               help: str | None = None) -> Any:
    """Adds the command-line flag of field ``name`` of ``cfg_cls`` (a run
    parameter): ``--`` plus ``flag`` (default: the schema's flag when the field
    is the parameter's key, else the field's name with dashes), the schema's
    type and choices, help from the schema ending in the config's default.
    ``default``: the argparse default (default: the config's; None leaves it
    to the config, whose default the help then shows). Returns the argparse
    action, marked with ``param``."""
    f = {f.name: f for f in dataclasses.fields(cfg_cls)}[name]
    s = spec_of(f)
    if s is None:
        raise TypeError(f"{cfg_cls.__name__}.{name} is not a run parameter")
    if flag is None:
        flag = s.flag if name == s.key else name.replace("_", "-")
    cfg_default = cfg_cls.default(name)
    given = cfg_default if default is dataclasses.MISSING else default
    kw: dict[str, Any] = {"default": given,
                          "help": (help + "; " if help else "") + s.help(cfg_default if given is None else given)}
    if s.kind == "choice":
        kw["choices"] = list(s.choices)
    elif s.kind == "vec2":
        kw |= {"type": float, "nargs": 2, "metavar": ("X", "Y")}
    else:
        kw["type"] = int if s.kind == "int" else float
    action = parser.add_argument(f"--{flag}", dest=name, **kw)
    action.param = s.key
    return action
