"""Material presets and TOML files (convenience units converted once to SI)."""

import math

import pytest

import pebbledem as pd
from pebbledem.materials import dump_toml, load_toml


def test_presets_are_paper_table_2():
    s, g = pd.preset("sandstone"), pd.preset("gravel")
    assert (s.density, s.emod, s.pb_ten, s.pb_coh) == (2000.0, 4.33e9, 9.98e6, 11.96e6)
    assert (g.density, g.emod, g.pb_ten, g.pb_coh) == (2650.0, 33.82e9, 67.20e6, 78.33e6)
    assert s.pb_fa == pytest.approx(math.radians(32)) and g.pb_fa == pytest.approx(math.radians(25))
    assert pd.preset("interface").pb_ten == s.pb_ten


def test_toml_round_trip(tmp_path):
    mats = {"mine": pd.preset("gravel").replace(name="mine", pb_ten=70e6)}
    p = tmp_path / "m.toml"
    p.write_text(dump_toml(mats))
    back = load_toml(p)["mine"]
    assert back == mats["mine"]


def test_toml_base_and_units(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text('[soft]\nbase = "sandstone"\nemod_gpa = 2.0\npb_fa_deg = 30\n')
    m = pd.resolve(f"{p}:soft")
    assert m.emod == 2.0e9 and m.pb_fa == pytest.approx(math.radians(30)) and m.density == 2000.0


@pytest.mark.parametrize(
    "text, needle",
    [
        ('[a]\nbase = "sandstone"\nbogus = 1\n', "unknown key `a.bogus`"),
        ('[a]\nbase = "sandstone"\nemod_gpa = -3\n', "a.emod"),
        ('[a]\nbase = "sandstone"\nemod_gpa = "x"\n', "must be a number"),
        ('[a]\nemod_gpa = 3\n', "lacks"),
        ("not toml ===", "not valid TOML"),
        ('[a]\nbase = "granite"\n', "unknown material `granite`"),
    ],
)
def test_bad_toml_is_refused(tmp_path, text, needle):
    p = tmp_path / "m.toml"
    p.write_text(text)
    with pytest.raises(pd.InputError, match=needle.replace("[", r"\[").replace(".", r"\.")):
        load_toml(p)
