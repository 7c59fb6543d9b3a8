"""The config layer: configs from dicts and TOML refuse unknown keys and wrong
types by name; the CLI's defaults and help come from the dataclasses; the
run loop's exit code comes from the signal number."""

import signal

import pytest

import pebbledem as pd
from pebbledem.checkpoint import Interrupted
from pebbledem.cli import _parser
from pebbledem.cutting import QUICK, CutConfig
from pebbledem.sample import SampleConfig
from pebbledem.study import StudyConfig
from pebbledem.lab import UcsConfig


@pytest.mark.parametrize("cls", [CutConfig, UcsConfig, SampleConfig, StudyConfig])
def test_unknown_keys_are_refused_by_name(cls):
    with pytest.raises(pd.InputError, match=r"unknown keys \['bogus_key'\]"):
        cls.from_dict({"bogus_key": 1})


@pytest.mark.parametrize("cls, key, value", [
    (CutConfig, "f_wob", "2 kN"), (CutConfig, "kinematic", 1), (CutConfig, "q_h", True), (CutConfig, "v_t", float("nan")),
    (UcsConfig, "seed", 1.5), (UcsConfig, "sample", 3), (SampleConfig, "sides_min", "4"), (StudyConfig, "seeds", [1, "2"]),
])
def test_wrong_types_are_refused_by_name(cls, key, value):
    with pytest.raises(pd.InputError, match=f"`{key}`"):
        cls.from_dict({key: value})


def test_good_dicts_and_toml_build_the_config(tmp_path):
    c = CutConfig.from_dict({"q_h": 0.4, "f_wob": 2000, "name": "x"})  # an int counts as a float
    assert c.q_h == 0.4 and c.f_wob == 2000 and c.name == "x"
    assert UcsConfig.from_dict({"sample": None}).sample is None  # Optional accepts None
    (tmp_path / "c.toml").write_text('q_h = 0.4\nseed = 3\n')
    assert CutConfig.from_toml(tmp_path / "c.toml") == CutConfig(q_h=0.4, seed=3)
    (tmp_path / "bad.toml").write_text('seed = "three"\n')
    with pytest.raises(pd.InputError, match=r"bad\.toml.*`seed`"):
        CutConfig.from_toml(tmp_path / "bad.toml")


def test_cli_defaults_and_help_come_from_the_dataclasses():
    p = _parser()
    ucs = p.parse_args(["ucs", "--out", "x"])
    assert ucs.platen_velocity == UcsConfig().platen_velocity and ucs.stop_fraction == UcsConfig().stop_fraction
    st = p.parse_args(["study", "--out", "x"])
    assert st.platen_velocity == StudyConfig().platen_velocity
    assert [c / 100 for c in st.contents] == pytest.approx(StudyConfig().contents)
    s = p.parse_args(["sample"])
    assert (s.width, s.rmin, s.sides) == (SampleConfig().width, SampleConfig().rmin, [SampleConfig().sides_min, SampleConfig().sides_max])
    help_text = p._subparsers._group_actions[0].choices["cut"].format_help()
    assert f"(default {CutConfig().f_wob})" in help_text
    assert f"{round(1e3 * QUICK['rock_width'])} x {round(1e3 * QUICK['rock_height'])} mm" in help_text


def test_cut_options_with_a_wrong_type_are_refused_before_any_work(tmp_path):
    from pebbledem.cli import main

    case = tmp_path / "c.toml"
    case.write_text('f_wob = "heavy"\n')
    assert main(["cut", "--case", str(case), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_interrupted_exit_code_is_128_plus_the_signal():
    assert Interrupted(signal.SIGINT, 10).exit_code == 130
    assert Interrupted(signal.SIGTERM, 10).exit_code == 143
    e = Interrupted(signal.SIGTERM, 42, None)
    assert e.signum == signal.SIGTERM and e.step == 42 and "signal 15 at step 42" in str(e)
    import pickle

    back = pickle.loads(pickle.dumps(e))  # crosses worker processes
    assert (back.signum, back.step, str(back)) == (e.signum, e.step, str(e))
