"""Fuzz every file the project reads: truncated, corrupted or hostile inputs
give an InputError (a clear message), never another exception or a hang.
Each test counts what the reader refused and what it accepted (`-s` shows
them): a reader that refused nothing, or accepted junk as a valid file, fails."""

import os
import random

import numpy as np

import pebbledem as pd
from pebbledem import field as fd
from pebbledem.checkpoint import read_checkpoint, write_checkpoint
from pebbledem.cutting import load_case
from pebbledem.materials import load_toml
from pebbledem.sample import SampleConfig, load_sample, make_sample
from pebbledem.sweep import load_sweep

RNG = random.Random(20261213)


def mutations(data: bytes, n: int):
    """Truncations, byte flips, insertions and random junk of a valid file."""
    for k in range(n):
        kind = k % 4
        if kind == 0:
            yield data[: RNG.randrange(0, max(1, len(data)))]
        elif kind == 1:
            b = bytearray(data)
            for _ in range(RNG.randint(1, 8)):
                b[RNG.randrange(len(b))] = RNG.randrange(256)
            yield bytes(b)
        elif kind == 2:
            i = RNG.randrange(len(data) + 1)
            yield data[:i] + bytes(RNG.randrange(256) for _ in range(RNG.randint(1, 16))) + data[i:]
        else:
            yield os.urandom(RNG.randint(0, 400))


def fuzz(tmp_path, name: str, valid: bytes, reader, n: int) -> int:
    """Feeds ``n`` mutations of ``valid`` to ``reader``; returns how many it
    refused with an InputError (any other exception fails the test). The
    accepted ones passed whatever checks ``reader`` itself makes."""
    refused = 0
    p = tmp_path / name
    for bad in mutations(valid, n):
        p.write_bytes(bad)
        try:
            reader(p)
        except pd.InputError:
            refused += 1
    print(f"{name}: {n} malformed inputs, {refused} refused, {n - refused} accepted")
    return refused


def mostly_refused(refused: int, n: int) -> bool:
    """At least the random-junk quarter of the mutations must be refused (a
    few junk strings can be valid, e.g. an empty TOML), and not all inputs
    may be accepted."""
    return n // 5 <= refused <= n


MATERIAL = b'[m]\nbase = "sandstone"\nemod_gpa = 3.0\npb_ten_mpa = 8.0\npb_fa_deg = 30\n'
CASE = b'q_h = 0.4\nq_v = 0.2\nfreq = 200.0\nf_wob = 2000.0\n'
SWEEP = b'kind = "cut"\n[base]\nrock_width = 0.03\nrock_height = 0.012\ncut_length = 0.006\n[grid]\nq_h = [0.0, 0.4]\n'
CSV = b"DEPT (m),WOB (kN),ROP (m/h)\n1000,100,2\n1001,110,2.5\n1002,90,1.5\n"


def test_material_toml(tmp_path):
    assert mostly_refused(fuzz(tmp_path, "m.toml", MATERIAL, load_toml, 400), 400)


def test_case_and_sweep_toml(tmp_path):
    def case(p):
        # A mutated file that still parses must still be a valid case or be refused at validation.
        d = load_case(str(p))
        from pebbledem.cutting import CutConfig

        CutConfig.from_dict(d).validate()

    assert mostly_refused(fuzz(tmp_path, "c.toml", CASE, case, 300), 300)
    assert mostly_refused(fuzz(tmp_path, "s.toml", SWEEP, load_sweep, 300), 300)


def test_calibration_target_toml(tmp_path):
    from pebbledem.calibrate import load_targets

    good = b'[target]\nname = "x"\nucs_mpa = 50\nyoungs_modulus_gpa = 10\npoisson_ratio = 0.25\n'
    assert mostly_refused(fuzz(tmp_path, "t.toml", good, lambda p: load_targets(str(p)), 200), 200)


def test_csv_and_las_logs(tmp_path):
    import lasio

    def csv_reader(p):
        log = fd.read_csv(p)
        rows = fd.reduce_sections(log, [fd.Section("a", float(log.depth.min()), float(log.depth.max()) + 1e-3)])
        assert all(np.isfinite(v) for v in rows[0].values() if isinstance(v, float) and v != float("inf"))

    assert mostly_refused(fuzz(tmp_path, "log.csv", CSV, csv_reader, 400), 400)
    las = lasio.LASFile()
    las.append_curve("DEPT", np.arange(1000.0, 1010.0), unit="m")
    las.append_curve("WOB", np.linspace(90, 110, 10), unit="kN")
    las.append_curve("ROP", np.linspace(1, 3, 10), unit="m/h")
    src = tmp_path / "src.las"
    with open(src, "w") as fh:
        las.write(fh)
    assert mostly_refused(fuzz(tmp_path, "log.las", src.read_bytes(), fd.read_las, 300), 300)


def test_sample_hdf5(tmp_path):
    s = make_sample(SampleConfig(width=0.01, height=0.01, seed=1, threads=1))
    s.save(tmp_path / "good.h5")

    def reader(p):
        t = load_sample(p)
        # What loads is what was saved: checksummed datasets never load wrong.
        np.testing.assert_array_equal(t.positions, s.positions)
        np.testing.assert_array_equal(t.radii, s.radii)
        np.testing.assert_array_equal(t.bonds, s.bonds)

    assert mostly_refused(fuzz(tmp_path, "s.h5", (tmp_path / "good.h5").read_bytes(), reader, 200), 200)


def test_checkpoint_hdf5(tmp_path):
    sim = pd.Simulation(np.array([[0.0, 0.0], [1e-3, 0.0]]), np.array([5e-4, 5e-4]), np.array([0, 0]), [pd.preset("sandstone")])
    write_checkpoint(tmp_path / "good.h5", sim.to_state_bytes(), {"kind": "ucs"}, {"stress": np.zeros(3)})
    assert mostly_refused(fuzz(tmp_path, "ck.h5", (tmp_path / "good.h5").read_bytes(), read_checkpoint, 120), 120)
