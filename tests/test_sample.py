"""Pebbled-sandstone samples: counts, gravel content, determinism, HDF5 round trip, bad input."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pebbledem as pd
from pebbledem import _core
from pebbledem.sample import SampleConfig, load_sample, make_sample, plot_panel, plot_sample

SMALL = dict(width=0.02, height=0.02, seed=3, threads=2)


def poly_areas(polys):
    return 0.5 * polys[:, 3] * polys[:, 2] ** 2 * np.sin(2 * np.pi / polys[:, 3])


def test_paper_core_has_about_8750_disks_and_reaches_gravel_content():
    s = make_sample(SampleConfig(gravel=0.4, seed=1))
    r = s.report
    assert abs(r["particles"] - 8750) <= 0.05 * 8750, r["particles"]
    area = 0.05 * 0.1
    a = poly_areas(s.polygons)
    assert a.sum() >= 0.4 * area and a.sum() - a[-1] < 0.4 * area
    assert r["gravel_fraction_polygons"] == pytest.approx(a.sum() / area)
    # Particle-area content follows the polygons (within 3 points).
    assert abs(r["gravel_fraction_particles"] - r["gravel_fraction_polygons"]) < 0.03
    assert r["bonds"] > 2 * r["particles"] and 4.0 < r["coordination"] < 6.0
    assert 0.08 < r["porosity"] < 0.12


def test_same_seed_same_sample_bit_for_bit_on_1_and_2_threads():
    # Large enough that the engine really runs two threads (it keeps one below
    # MIN_PARTICLES_PER_THREAD disks a thread), in the packing and after it.
    two = SMALL | {"width": 0.03, "height": 0.03}
    a = make_sample(SampleConfig(gravel=0.3, **(two | {"threads": 1})))
    b = make_sample(SampleConfig(gravel=0.3, **two))
    assert len(a.radii) >= 2 * pd._core.MIN_PARTICLES_PER_THREAD
    for k in ("positions", "radii", "material_ids", "bonds", "polygons"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    sa, sb = a.to_simulation(threads=1), b.to_simulation(threads=2)
    sa.run(200)
    sb.run(200)
    assert sa.state_checksum() == sb.state_checksum()
    c = make_sample(SampleConfig(gravel=0.3, **(two | {"seed": 4})))
    assert not np.array_equal(a.positions[:10], c.positions[:10])


def test_save_load_round_trip_is_exact(tmp_path):
    s = make_sample(SampleConfig(gravel=0.3, **SMALL))
    s.save(tmp_path / "s.h5")
    t = load_sample(tmp_path / "s.h5")
    for k in ("positions", "radii", "material_ids", "bonds", "polygons"):
        np.testing.assert_array_equal(getattr(s, k), getattr(t, k))
    assert t.materials == s.materials and t.interface == s.interface and t.config == s.config
    assert t.report == json.loads(json.dumps(s.report))
    # The loaded sample simulates exactly like the generated one.
    sa, sb = s.to_simulation(), t.to_simulation()
    assert sa.intact_bonds() == sb.intact_bonds() == len(s.bonds)
    sa.run(50)
    sb.run(50)
    assert sa.state_checksum() == sb.state_checksum()


def test_sample_starts_stress_free():
    s = make_sample(SampleConfig(**SMALL))
    sim = s.to_simulation()
    sim.run(200)
    # Contact forces were reset: nothing moves (kinetic energy at rounding level).
    assert sim.kinetic_energy() < 1e-12
    assert max(abs(x) for x in sim.average_stress(s.area)) < 1.0  # Pa


def test_interface_material_is_used_between_matrix_and_gravel():
    s = make_sample(SampleConfig(gravel=0.3, interface="gravel", **SMALL))
    sim = s.to_simulation()
    assert sim.pair_params(0, 1)["pb_ten"] == pd.preset("gravel").pb_ten
    assert sim.pair_params(0, 0)["pb_ten"] == pd.preset("sandstone").pb_ten


@settings(max_examples=25, deadline=None)
@given(
    fraction=st.floats(0.01, 0.35),
    w=st.floats(0.02, 0.2),
    h=st.floats(0.02, 0.2),
    rmin=st.floats(1e-3, 3e-3),
    span=st.floats(1.0, 2.5),
    seed=st.integers(0, 2**32),
)
def test_polygons_never_overlap_and_stay_inside(fraction, w, h, rmin, span, seed):
    rmax = min(rmin * span, 0.45 * min(w, h))
    rmin = min(rmin, rmax)
    try:
        p = _core.place_gravel(w, h, fraction, rmin, rmax, 3, 8, seed=seed, max_rejections=20000)
    except pd.InputError as e:
        assert "gravel" in str(e)
        return
    c, r = p[:, :2], p[:, 2]
    assert (c[:, 0] - r >= 0).all() and (c[:, 0] + r <= w).all() and (c[:, 1] - r >= 0).all() and (c[:, 1] + r <= h).all()
    d = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1])
    np.fill_diagonal(d, np.inf)
    assert (d >= r[:, None] + r[None, :]).all()
    a = poly_areas(p)
    # Placement stops at the first polygon that reaches the target area; the
    # core sums in its own order, so the comparison allows rounding (a
    # hypothesis case hit 2e-6 + 2e-6 against a target of 4e-6 exactly).
    target = fraction * w * h
    assert a.sum() >= target * (1 - 1e-12) and a.sum() - a[-1] < target * (1 + 1e-12)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        (dict(gravel=0.95), "gravel.fraction"),
        (dict(gravel=0.55, max_rejections=500), "reached"),
        (dict(rmin=0.6e-3, rmax=0.5e-3), "rmin"),
        (dict(rmax=0.02, rmin=0.01), "rmax"),
        (dict(porosity=0.01), "porosity"),
        (dict(gravel=0.3, gravel_rmin=0.05, gravel_rmax=0.06), "gravel.rmin"),
        (dict(width=-1.0), "width"),
    ],
)
def test_bad_sample_inputs_fail_fast_with_names(kwargs, needle):
    t0 = time.perf_counter()
    with pytest.raises(pd.InputError, match=needle.replace(".", r"\.")):
        make_sample(SampleConfig(**(dict(width=0.05, height=0.1) | kwargs)))
    assert time.perf_counter() - t0 < 5


def test_corrupt_sample_file_is_refused(tmp_path):
    p = tmp_path / "bad.h5"
    p.write_bytes(b"not hdf5 at all")
    with pytest.raises(pd.InputError, match="seal|not a readable HDF5"):
        load_sample(p)
    with pytest.raises(pd.InputError, match="does not exist"):
        load_sample(tmp_path / "missing.h5")


def test_cli_sample_prints_summary_and_writes_files(tmp_path):
    out, png = tmp_path / "s.h5", tmp_path / "s.png"
    r = subprocess.run(
        [sys.executable, "-m", "pebbledem.cli", "sample", "--width", "0.02", "--height", "0.02", "--gravel", "0.2",
         "--seed", "2", "--out", str(out), "--png", str(png), "--quiet"],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.strip().splitlines()[-1])
    for k in ("particles", "porosity", "bonds", "gravel_fraction_polygons", "gravel_fraction_particles", "coordination", "seed"):
        assert k in d
    assert out.exists() and png.stat().st_size > 10_000
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "sample", "--gravel", "2.0", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and "gravel.fraction" in r.stderr


def test_pictures(tmp_path):
    s = make_sample(SampleConfig(gravel=0.3, **SMALL))
    plot_sample(s, tmp_path / "one.png")
    plot_panel([s, s], tmp_path / "panel.png")
    assert (tmp_path / "one.png").stat().st_size > 10_000 and (tmp_path / "panel.png").stat().st_size > 10_000
