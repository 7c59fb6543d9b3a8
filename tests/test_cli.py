"""The command line as a user runs it."""

import json
import subprocess
import sys

import h5py

from pebbledem.demo import DemoConfig, run_demo


def run(*args):
    return subprocess.run([sys.executable, "-m", "pebbledem.cli", *args], capture_output=True, text=True, timeout=600)


def test_bench_prints_one_json_line():
    r = run("bench", "--particles", "600", "--steps", "50", "--threads", "2")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.strip().splitlines()[-1])
    for k in ("particles", "steps", "threads", "seconds", "particle_steps_per_s", "bytes_per_particle", "contacts", "bonds", "state_checksum"):
        assert k in d
    assert d["threads"] == 2 and d["steps"] == 50 and d["bonds"] > d["particles"]
    r = run("bench", "--particles", "600", "--steps", "50", "--threads", "2", "--pair-kernel", "scalar")
    assert r.returncode == 0, r.stderr
    e = json.loads(r.stdout.strip().splitlines()[-1])
    assert e["pair_kernel"] == "scalar" and e["state_checksum"] == d["state_checksum"]


def test_bench_bad_input_exits_2():
    r = run("bench", "--particles", "3")
    assert r.returncode == 2 and "particles" in r.stderr


def test_demo_writes_self_describing_files(tmp_path):
    s = run_demo(tmp_path, DemoConfig(width=0.01, height=0.02, threads=1), progress=False)
    assert s["peak_stress_pa"] > 1e6
    assert s["cracks_tensile"] + s["cracks_shear"] > 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["seed"] == 1
    with h5py.File(tmp_path / "demo.h5") as f:
        assert f.attrs["units_system"] == "SI"
        assert f.attrs["pebbledem_version"]
        assert f["curve/axial_stress"].attrs["units"] == "Pa"
        assert f["final/positions"].attrs["units"] == "m"
        assert "width" in json.loads(f.attrs["inputs"])


def test_cases_options_for_the_rock_and_the_step_are_checked_before_any_cut(tmp_path):
    r = run("cases", "--quick", "--interface", "granite", "--out", str(tmp_path / "a"), "--quiet")
    assert r.returncode == 2 and "unknown material `granite`" in r.stderr
    r = run("cases", "--quick", "--critical-step", "fast", "--out", str(tmp_path / "b"), "--quiet")
    assert r.returncode == 2 and "--critical-step" in r.stderr
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_the_cut_rock_and_dissipation_flags_reach_the_config_and_are_checked():
    from pebbledem.cli import _parser

    a = _parser().parse_args(["cut", "--quick", "--out", "x", "--matrix", "sandstone-calibrated", "--local-damping", "0.05",
                              "--rock-damping", "none", "--contact-damping", "0"])
    assert (a.matrix, a.local_damping, a.rock_damping, a.contact_damping) == ("sandstone-calibrated", 0.05, [None], 0.0)
    a = _parser().parse_args(["cases", "--out", "x", "--rock-damping", "0.3"])
    assert a.rock_damping == [0.3] and a.matrix is None
    # a bad ratio or matrix: refused by name before any work
    r = run("cut", "--quick", "--rock-damping", "1.5", "--out", "unused", "--quiet")
    assert r.returncode == 2 and "rock_damping" in r.stderr, r.stderr
    r = run("cut", "--quick", "--rock-damping", "strong", "--out", "unused", "--quiet")
    assert r.returncode == 2 and "--rock-damping" in r.stderr, r.stderr
    r = run("cases", "--quick", "--matrix", "granite", "--out", "unused", "--quiet")
    assert r.returncode == 2 and "unknown material `granite`" in r.stderr, r.stderr
