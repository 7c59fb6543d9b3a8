"""Bond strengths with a spread (docs/theory.md, "Bond-strength spread"):
each bond's tensile strength and cohesion are the material's times factors
drawn from a normal of the stated coefficient of variation, seeded, kept in
the state; without a spread every factor is 1 and a run keeps its bits; bad
input is refused before any work."""

import dataclasses
import math

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.materials import load_toml, preset


def _spread(cv_t: float, cv_c: float):
    def change(mats):
        return [m.replace(pb_ten_cv=cv_t, pb_coh_cv=cv_c) for m in mats]

    return change


def test_factors_follow_the_stated_spread_and_the_seed(squeeze):
    sim = squeeze(_spread(0.3, 0.15))
    b = sim.bonds()
    ft, fc = b["ten_factor"], b["coh_factor"]
    n = len(ft)
    assert n > 500
    # Mean 1 and standard deviation cv, to three standard errors (plus the
    # 1/2048 rounding of a factor's code).
    for f, cv in ((ft, 0.3), (fc, 0.15)):
        assert abs(f.mean() - 1) < 3 * cv / math.sqrt(n) + 1e-3
        assert f.std(ddof=1) == pytest.approx(cv, rel=4 / math.sqrt(2 * n) + 0.01)
        assert f.min() > 0
    # Independent draws for the two strengths.
    assert abs(np.corrcoef(ft, fc)[0, 1]) < 4 / math.sqrt(n)
    # The same seed, the same factors; the sample's seed is the draws' seed.
    again = squeeze(_spread(0.3, 0.15)).bonds()
    assert np.array_equal(again["ten_factor"], ft)
    assert sim.bond_seed() == 1


def test_a_spread_survives_a_checkpoint(squeeze):
    sim = squeeze(_spread(0.25, 0.25))
    sim.run(200)
    back = pd.Simulation.from_state_bytes(sim.to_state_bytes(), sim.materials)
    assert np.array_equal(back.bonds()["ten_factor"], sim.bonds()["ten_factor"])
    assert np.array_equal(back.bonds()["coh_factor"], sim.bonds()["coh_factor"])
    assert back.bond_seed() == sim.bond_seed()
    sim.run(300)
    back.run(300)
    assert np.array_equal(back.positions(), sim.positions())


def test_no_spread_is_every_factor_one_and_the_same_bits(squeeze):
    plain = squeeze()
    zero = squeeze(_spread(0.0, 0.0))
    assert np.all(plain.bonds()["ten_factor"] == 1.0) and np.all(plain.bonds()["coh_factor"] == 1.0)
    plain.run(3000)
    zero.run(3000)
    assert np.array_equal(plain.positions(), zero.positions())
    assert plain.break_count() == zero.break_count()


def test_weaker_bonds_break_first(squeeze):
    """Under a spread the bonds that break first are the weak ones: the
    tensile factors of the bonds broken in tension average below 1."""
    sim = squeeze(_spread(0.4, 0.4))
    b0 = sim.bonds()
    factor = {(i, j): f for i, j, f in zip(b0["i"], b0["j"], b0["ten_factor"])}
    sim.run(20_000)
    br = sim.breaks()
    tens = [factor[(i, j)] for i, j, m in zip(br["i"], br["j"], br["mode"]) if m == 0]
    assert len(tens) >= 20
    assert np.mean(tens) < 0.9


@pytest.mark.parametrize("key", ["pb_ten_cv", "pb_coh_cv"])
@pytest.mark.parametrize("bad", [-0.1, 1.0, 1.5, float("nan")])
def test_a_bad_spread_is_refused_naming_the_field(tmp_path, key, bad):
    f = tmp_path / "m.toml"
    f.write_text(f'[rock]\nbase = "sandstone"\n{key} = {bad}\n')
    with pytest.raises(pd.InputError, match=rf"{key}.*\[0, 1\)"):
        load_toml(f)
    with pytest.raises(pd.InputError, match=rf"{key}.*\[0, 1\)"):
        m = dataclasses.replace(preset("sandstone"), **{key: bad})
        pd.Simulation([(0.0, 0.0)], [1e-3], [0], [m])


def test_a_spread_is_read_from_toml(tmp_path):
    f = tmp_path / "m.toml"
    f.write_text('[rock]\nbase = "sandstone"\npb_ten_cv = 0.2\npb_coh_cv = 0.1\n')
    m = load_toml(f)["rock"]
    assert (m.pb_ten_cv, m.pb_coh_cv) == (0.2, 0.1)


@pytest.mark.parametrize("key", ["damp_n", "damp_s"])
def test_a_damping_ratio_of_one_is_refused(tmp_path, key):
    f = tmp_path / "m.toml"
    f.write_text(f'[rock]\nbase = "sandstone"\n{key} = 1.0\n')
    with pytest.raises(pd.InputError, match=rf"{key}.*\[0, 1\)"):
        load_toml(f)
