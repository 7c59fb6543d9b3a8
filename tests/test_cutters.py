"""Several cutters on one bit: one rigid body of N cutter sections, each on
its own rock in one simulation, one drive chain and axial stage. The bit's
force is the sum of its cutters' (exact), its loads and springs are N
slices', each rock stays in its own domain box, a run resumes bit for bit,
and bad inputs are refused before work."""

import h5py
import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting import CutConfig, run_cut
from pebbledem.cutting.run import _domain, bit_rocks

SMALL = dict(rock_width=0.03, rock_height=0.012, cut_length=0.008, gravel=0.3, seed=2, threads=2, mass_scaling=100.0)


def test_the_bit_is_n_slices_with_the_ratios_of_one():
    one, three = CutConfig(), CutConfig(cutters=3)
    p1, p3 = one.slice_params(), three.slice_params()
    for k in ("m_pdc", "m_eq", "k_hb", "k_hp", "c_hp", "c_hb", "f_wob", "vertical_mass", "k_axial", "m_axial",
              "k_bit_axial", "c_bit_axial"):
        assert p3[k] == pytest.approx(3 * p1[k], rel=1e-12), k
    assert p3["line_load_n_per_m"] == p1["line_load_n_per_m"]  # per cutter, unchanged
    assert three.drive_damping_ratio == pytest.approx(one.drive_damping_ratio, rel=1e-12)
    assert three.bit_stage_damping_ratio == pytest.approx(one.bit_stage_damping_ratio, rel=1e-12)
    assert CutConfig(cutters=3, axial="hookload").axial_params()["hook_force"] == 3 * one.f_wob
    assert three.rock_seeds() == [1, 1001, 2001] and one.rock_seeds() == [1]


def test_each_rock_has_its_own_seed_and_a_box_no_other_rock_enters():
    cfg = CutConfig(**SMALL, cutters=3)
    sample, starts = bit_rocks(cfg)
    n = len(sample.radii)
    ranges = [range(a, b) for a, b in zip(starts, starts[1:] + [n])]
    boxes = [_domain(cfg, sample.positions[r], sample.radii[r]) for r in ranges]
    for a, b in zip(boxes, boxes[1:]):
        assert a[2] < b[0], "boxes side by side, apart"
    # Rock k is the rock of seed + 1000 k, moved along x.
    single = bit_rocks(CutConfig(**(SMALL | {"seed": 2002})))[0]
    r2 = ranges[2]
    assert len(r2) == len(single.radii)
    shift = sample.positions[r2][0, 0] - single.positions[0, 0]
    assert shift > 0 and np.allclose(sample.positions[r2] - [shift, 0.0], single.positions, atol=1e-15)
    assert np.array_equal(sample.bonds[sample.bonds[:, 0] >= r2.start] - r2.start, single.bonds)


def test_two_cutters_drive_one_body_with_the_sum_of_their_forces(tmp_path):
    cfg = CutConfig(**SMALL, cutters=2, q_v=0.4)
    s = run_cut(cfg, tmp_path / "bit", progress=False)
    with h5py.File(tmp_path / "bit" / "cut.h5") as f:
        g = f["series"]
        fx, fy, cf, cd, depth = (g[k][()] for k in ("f_x", "f_y", "cutter_force", "cutter_depth", "depth"))
    assert cf.shape == (len(fx), 2, 2) and cd.shape == (len(fx), 2)
    # The body sums its parts' forces in wall order: exactly the sum of the two.
    assert np.array_equal(fx, cf[:, 0, 0] + cf[:, 1, 0]) and np.array_equal(fy, cf[:, 0, 1] + cf[:, 1, 1])
    both = np.isfinite(cd).all(axis=1)
    assert np.allclose(depth[both], cd[both].mean(axis=1), rtol=1e-12, atol=0)
    assert s["cutters"] == 2 and s["rock_seeds"] == [2, 1002] and s["bit_f_wob_n"] == 2 * cfg.f_wob
    assert s["mean_depth_m"] == pytest.approx(np.mean(s["mean_depth_cutters_m"]), rel=1e-12)
    # The bit touches rock when either cutter does.
    fr = s["contact_fraction_cutters"]
    assert max(fr) <= s["contact_fraction"] <= min(1.0, sum(fr)) and s["contact_fraction_least_cutter"] == min(fr)
    assert s["energy"]["closure_error"] < 0.025
    assert s["particles"] > 1.8 * bit_rocks(CutConfig(**SMALL))[0].report["particles"]


def test_a_bit_on_the_quiet_base_anchors_each_rock_by_its_own_width():
    cfg = CutConfig(**SMALL, cutters=2, base="quiet")
    sample, starts = bit_rocks(cfg)
    sim = sample.to_simulation(**cfg.engine_params())
    from pebbledem.cutting.base import hold_base

    n = len(sample.radii)
    info = hold_base(sim, sample, cfg, rocks=[range(starts[0], starts[1]), range(starts[1], n)])
    assert len(info["base_width_m"]) == 2
    for w in info["base_width_m"]:
        assert w == pytest.approx(cfg.rock_width, rel=0.02)  # one rock's width, not the bit's span
    cfg1 = CutConfig(**SMALL, base="quiet")
    rock = bit_rocks(cfg1)[0]
    one = hold_base(rock.to_simulation(**cfg1.engine_params()), rock, cfg1)
    assert info["anchored"] > 1.8 * one["anchored"]


def test_a_cut_of_two_cutters_resumes_bit_for_bit(tmp_path):
    cfg = CutConfig(**SMALL, cutters=2, q_h=0.4)
    ck = tmp_path / "ck.h5"
    full = run_cut(cfg, progress=False, checkpoint=ck, checkpoint_every_steps=4000, checkpoint_every_seconds=0)
    assert full["checkpoints_written"] >= 1
    res = run_cut(cfg, progress=False, checkpoint=ck, resume=True, checkpoint_every_seconds=0)
    for k in ("mse_pa", "cracks_tensile", "steps", "cut_length_m", "mean_depth_cutters_m", "contact_fraction_cutters"):
        assert res[k] == full[k], k


@pytest.mark.parametrize("n", [0, 65, 1.5, -1])
def test_bad_cutter_counts_fail_before_the_run(n):
    with pytest.raises(pd.InputError, match="cutters"):
        run_cut(CutConfig(**(SMALL | {"cutters": n})), progress=False)


def test_the_engine_refuses_an_empty_bit_and_bad_box_groups():
    sim = pd.Simulation([(0.0, 0.0), (0.01, 0.0)], [5e-4, 5e-4], [0, 0], [pd.materials.preset("sandstone")])
    with pytest.raises(pd.InputError, match="body.parts"):
        sim.add_body_parts([], 0.01)
    with pytest.raises(pd.InputError, match="domain.starts"):
        sim.set_domains([(-1, -1, 1, 1)], [1])
    sim.set_domains([(-0.005, -0.005, 0.005, 0.005), (0.005, -0.005, 0.015, 0.005)], [0, 1])
    assert sim.domains() == [((-0.005, -0.005, 0.005, 0.005), 0), ((0.005, -0.005, 0.015, 0.005), 1)]


def test_a_bit_gives_the_same_bits_on_one_and_two_threads(tmp_path):
    cfg = CutConfig(**(SMALL | {"cut_length": 0.005}), cutters=2, q_v=0.4)
    one = run_cut(CutConfig(**(cfg.to_dict() | {"threads": 1})), tmp_path / "t1", progress=False)
    two = run_cut(CutConfig(**(cfg.to_dict() | {"threads": 2})), tmp_path / "t2", progress=False)
    for k in ("work_j", "mse_pa", "mean_depth_cutters_m", "contact_fraction_cutters", "cracks_tensile", "steps"):
        assert one[k] == two[k], k
    with h5py.File(tmp_path / "t1" / "cut.h5") as a, h5py.File(tmp_path / "t2" / "cut.h5") as b:
        for k in ("positions", "velocities"):
            assert a["final"][k][()].tobytes() == b["final"][k][()].tobytes(), k
        assert a["series"]["cutter_force"][()].tobytes() == b["series"]["cutter_force"][()].tobytes()
