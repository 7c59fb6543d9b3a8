"""The run parameters have one definition, the core's schema: every config
field and command-line flag that holds one is built from it, checked through
it, and the engine's own defaults and checks are the same."""

import argparse
import dataclasses
import importlib
import pkgutil

import numpy as np
import pytest

import pebbledem as pd
from pebbledem import _core
from pebbledem.cli import _parser
from pebbledem.config import Config
from pebbledem.params import JOB_DEFAULTS, SCHEMA, EngineParams, spec_of


def _all_configs() -> list[type]:
    for m in pkgutil.walk_packages(pd.__path__, "pebbledem."):
        importlib.import_module(m.name)
    out, todo = [], list(Config.__subclasses__())
    while todo:
        c = todo.pop()
        out.append(c)
        todo.extend(c.__subclasses__())
    return sorted(set(out), key=lambda c: c.__qualname__)


CONFIGS = _all_configs()


def _outside(s) -> object:
    """A value the schema refuses."""
    if s.kind == "choice":
        return "no-such-choice"
    if s.kind == "vec2":
        return [0.0, float("nan")]
    if s.kind == "int":
        return int(s.hi) + 1
    return s.lo - 1.0 if np.isfinite(s.lo) else float("inf")


def test_the_schema_is_the_cores_and_its_defaults_lie_in_range():
    keys = [d["key"] for d in _core.PARAM_SCHEMA]
    assert keys == list(SCHEMA) and len(set(keys)) == len(keys)
    for s in SCHEMA.values():
        assert s.doc and s.allowed
        if s.default is not None:
            s.check(list(s.default) if s.kind == "vec2" else s.default)
        else:
            assert s.optional or s.required, s.key
    assert {f.name for f in dataclasses.fields(EngineParams)} == {k for k, s in SCHEMA.items() if s.group == "engine"}
    assert set(JOB_DEFAULTS) <= set(SCHEMA)


def test_the_engine_takes_its_defaults_from_the_schema():
    sim = pd.Simulation([[0.0, 0.0], [2e-3, 0.0]], [1e-3, 1e-3], [0, 0], [pd.preset("sandstone")])
    assert sim.thickness == SCHEMA["thickness"].default
    assert sim.system_step == (SCHEMA["critical_step"].default == "system")
    assert sim.sleep is None and SCHEMA["sleep_speed"].default is None
    assert pd.engine.DEFAULTS == EngineParams().to_dict() | {"gravity": SCHEMA["gravity"].default}
    on = pd.Simulation([[0.0, 0.0], [2e-3, 0.0]], [1e-3, 1e-3], [0, 0], [pd.preset("sandstone")],
                       critical_step="system", sleep_speed=1e-6)
    assert on.system_step and on.sleep == (1e-6, SCHEMA["sleep_time"].default)


@pytest.mark.parametrize("key", [k for k, s in SCHEMA.items() if s.group == "engine" and s.kind in ("float", "int")])
def test_the_engine_and_the_configs_refuse_the_same_values(key):
    s = SCHEMA[key]
    bad = _outside(s)
    with pytest.raises(pd.InputError, match=f"`{key}` = "):
        EngineParams(**{key: bad}).validate()
    kw = {key: bad} | ({"sleep_speed": 1e-6} if key == "sleep_time" else {})  # tau matters only when sleeping
    with pytest.raises(pd.InputError) as e:
        pd.Simulation([[0.0, 0.0], [2e-3, 0.0]], [1e-3, 1e-3], [0, 0], [pd.preset("sandstone")], **kw)
    assert s.field in str(e.value) or key in str(e.value)


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__qualname__)
def test_every_config_field_of_a_run_parameter_is_declared_by_the_schema(cls):
    names = {f.name for f in dataclasses.fields(cls)}
    for f in dataclasses.fields(cls):
        s = spec_of(f)
        if s is None:
            # A field named as a parameter must hold it, or say what it is instead.
            assert f.name not in SCHEMA or f.metadata.get("per_metre") == f.name, f"{cls.__name__}.{f.name}"
            continue
        assert s.kind != "choice" or cls.default(f.name) in s.choices
        cfg = cls()
        # The config's check is the schema's: the same words, the field's name.
        setattr(cfg, f.name, _outside(s))
        with pytest.raises(pd.InputError, match=f"`{f.name}` = .*{_re(s.allowed)}"):
            cfg.check_types()
    assert names  # a config with fields


def _re(text: str) -> str:
    import re

    return re.escape(text)


def _actions(p: argparse.ArgumentParser):
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                for b in sub._actions:
                    yield name, b


def test_every_flag_of_a_run_parameter_is_built_from_the_schema():
    param_fields = {f.name: spec_of(f).key for c in CONFIGS for f in dataclasses.fields(c) if spec_of(f)}
    seen = set()
    for cmd, a in _actions(_parser()):
        key = getattr(a, "param", None)
        if key is None:
            assert a.dest not in SCHEMA and a.dest not in param_fields, f"pebbledem {cmd} {a.option_strings}: not from the schema"
            continue
        s = SCHEMA[key]
        seen.add(key)
        assert s.doc.replace("%", "%%") in a.help and s.allowed.replace("%", "%%") in a.help, (cmd, a.option_strings)
        if s.kind == "choice":
            assert list(a.choices) == list(s.choices)
        else:
            assert a.type is (int if s.kind == "int" else float)
    # The flags a user knows by name keep their names.
    flags = {o for _, a in _actions(_parser()) for o in a.option_strings}
    assert {"--wob", "--q-h", "--q-v", "--freq", "--critical-step", "--sleep-speed", "--mass-scaling", "--threads"} <= flags
    assert {"f_wob", "q_h", "critical_step", "threads", "thickness", "density_scale", "sleep_speed"} <= seen


def test_a_job_default_differs_from_the_engines_only_where_a_config_says_so():
    from pebbledem.cutting import CutConfig
    from pebbledem.lab import UcsConfig

    assert UcsConfig().local_damping == SCHEMA["local_damping"].default == 0.7
    assert CutConfig().local_damping == 0.0  # cutting is dynamic: the cut's own default (its dashpots dissipate)
    for cls in (UcsConfig, CutConfig):
        assert cls().critical_step == JOB_DEFAULTS["critical_step"] and cls().threads == JOB_DEFAULTS["threads"]
    assert CutConfig().engine_params() == {
        "thickness": 1.0, "local_damping": 0.0, "density_scale": 1.0, "threads": 2, "critical_step": "system",
        "sleep_speed": None, "sleep_time": SCHEMA["sleep_time"].default}
