"""Checkpoints: bit-identical resume, signals, kill -9 during a write, corrupt files."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.checkpoint import read_checkpoint, write_checkpoint
from pebbledem.cutting import CHECKPOINT as CHECKPOINT_NAME
from pebbledem.sample import SampleConfig, make_sample
from pebbledem.lab import UcsConfig, run_ucs

SMALL = dict(width=0.015, height=0.03, seed=4, threads=2)


def test_resume_from_a_checkpoint_is_bit_identical(tmp_path):
    cfg = UcsConfig(**SMALL)
    sample = make_sample(SampleConfig(**SMALL))
    ck = tmp_path / "ck.h5"
    full = run_ucs(cfg, sample=sample, progress=False, checkpoint=ck, checkpoint_every_steps=3000, checkpoint_every_seconds=0)
    assert full.summary["checkpoints_written"] >= 2
    _, meta, _ = read_checkpoint(ck)
    assert 0 < meta["done"] < full.summary["steps"]
    resumed = run_ucs(cfg, sample=sample, progress=False, checkpoint=ck, resume=True, checkpoint_every_steps=0, checkpoint_every_seconds=0)
    assert resumed.summary["resumed"]
    np.testing.assert_array_equal(resumed.stress, full.stress)
    np.testing.assert_array_equal(resumed.strain, full.strain)
    np.testing.assert_array_equal(resumed.final["positions"], full.final["positions"])
    for k in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "cracks_tensile", "cracks_shear", "steps"):
        assert resumed.summary[k] == full.summary[k]


def _ucs_cmd(out, *extra):
    return [sys.executable, "-m", "pebbledem.cli", "ucs", "--width", "0.015", "--height", "0.03", "--seed", "4",
            "--out", str(out), "--quiet", *extra]


@pytest.mark.slow
def test_sigterm_writes_a_checkpoint_and_resume_finishes_identically(tmp_path):
    ref = subprocess.run(_ucs_cmd(tmp_path / "ref"), capture_output=True, text=True, timeout=600)
    assert ref.returncode == 0, ref.stderr
    p = subprocess.Popen(_ucs_cmd(tmp_path / "run", "--checkpoint-every-steps", "3000"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ck = tmp_path / "run" / "checkpoint.h5"
    t0 = time.perf_counter()
    while not ck.exists() and time.perf_counter() - t0 < 300:
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "--resume" in err and ck.exists()
    partial = json.loads((tmp_path / "run" / "partial_summary.json").read_text())
    assert partial["partial"] and partial["steps"] > 0
    r = subprocess.run(_ucs_cmd(tmp_path / "run", "--resume"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    a, b = json.loads(ref.stdout.splitlines()[-1]), json.loads(r.stdout.splitlines()[-1])
    for k in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "cracks_tensile", "cracks_shear", "steps"):
        assert a[k] == b[k], k


def test_kill_9_during_writes_leaves_a_readable_checkpoint(tmp_path):
    # Checkpoints every 100 steps: a SIGKILL lands during or between writes;
    # the file that remains is always a complete checkpoint.
    for delay in (0.05, 0.4, 0.9):
        d = tmp_path / f"k{delay}"
        p = subprocess.Popen(_ucs_cmd(d, "--checkpoint-every-steps", "100"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t0 = time.perf_counter()
        while not (d / "checkpoint.h5").exists() and time.perf_counter() - t0 < 300:
            time.sleep(0.01)
        time.sleep(delay)
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        ck = d / "checkpoint.h5"
        if ck.exists():
            sim, meta, series = read_checkpoint(ck)
            assert meta["done"] > 0 and len(series["stress"]) == meta["done"] // 100 + 1
        leftovers = [f for f in d.iterdir() if f.name.startswith(".checkpoint.h5.")] if d.exists() else []
        # A temporary file may remain after SIGKILL; it never replaces the checkpoint.
        for f in leftovers:
            assert f.suffix == ".tmp"


def test_corrupt_checkpoints_are_refused(tmp_path):
    sim = pd.Simulation(np.array([[0.0, 0.0], [1e-3, 0.0]]), np.array([5e-4, 5e-4]), np.array([0, 0]), [pd.preset("sandstone")])
    good = tmp_path / "good.h5"
    write_checkpoint(good, sim.to_state_bytes(), {"kind": "test"}, {"x": np.arange(3)})
    core, meta, series = read_checkpoint(good)
    assert meta == {"kind": "test"} and list(series["x"]) == [0, 1, 2]
    data = bytearray(sim.to_state_bytes())
    tried = 0
    for cut in range(0, len(data), 7):
        with pytest.raises(pd.InputError):
            pd.Simulation.from_state_bytes(bytes(data[:cut]), [pd.preset("sandstone")])
        tried += 1
    for k in range(0, len(data), 5):
        bad = bytearray(data)
        bad[k] ^= 0x5A
        with pytest.raises(pd.InputError):
            pd.Simulation.from_state_bytes(bytes(bad), [pd.preset("sandstone")])
        tried += 1
    raw = good.read_bytes()
    (tmp_path / "trunc.h5").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(pd.InputError):
        read_checkpoint(tmp_path / "trunc.h5")
    (tmp_path / "junk.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + os.urandom(2000))
    with pytest.raises(pd.InputError):
        read_checkpoint(tmp_path / "junk.h5")
    with pytest.raises(pd.InputError, match="does not exist"):
        read_checkpoint(tmp_path / "none.h5")
    assert tried > 50


def test_cut_resume_is_bit_identical(tmp_path):
    from pebbledem.cutting import CutConfig, run_cut

    cfg = CutConfig(rock_width=0.03, rock_height=0.012, cut_length=0.008, gravel=0.3, q_h=0.4, q_v=0.4, seed=3, threads=2, mass_scaling=100.0)
    ck = tmp_path / "ck.h5"
    full = run_cut(cfg, progress=False, checkpoint=ck, checkpoint_every_steps=4000, checkpoint_every_seconds=0)
    assert full["checkpoints_written"] >= 1
    res = run_cut(cfg, progress=False, checkpoint=ck, resume=True, checkpoint_every_seconds=0)
    for k in ("stick_slip_severity", "vcx_std", "thrust_std", "mse_pa", "cracks_tensile", "steps", "cut_length_m"):
        assert res[k] == full[k], k


def test_atomically_written_files_get_the_ordinary_mode(tmp_path):
    import os

    from pebbledem.io import write_json

    write_json(tmp_path / "a.json", {"x": 1})
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o666 & ~mask


def test_cases_resume_a_cut_from_its_checkpoint_on_another_thread_count(tmp_path, capsys):
    from pebbledem.cutting import CHECKPOINT, CutConfig, load_case, run_cases, run_cut

    base = dict(rock_width=0.03, rock_height=0.012, cut_length=0.008, gravel=0.3, mass_scaling=100.0, threads=2)
    cfg = CutConfig.from_dict(base | load_case("T-4") | {"seed": 3}, "test")
    ref = run_cut(cfg, progress=False)
    # A cut stopped part-way: its folder holds a checkpoint (written on two
    # threads) and no summary yet.
    d = tmp_path / "T-4" / "seed-3"
    ck = d / CHECKPOINT
    run_cut(cfg, progress=False, checkpoint=ck, checkpoint_every_steps=ref["steps"] // 2, checkpoint_every_seconds=0)
    _, meta, _ = read_checkpoint(ck)
    assert 0 < meta["done"] < ref["steps"] and meta["wall_seconds"] > 0
    assert not (d / "summary.json").exists()
    # How far it is, as the ensemble's progress lines report it.
    from pebbledem.cutting import in_progress
    from pebbledem.cutting.cases import _report_in_progress

    p = in_progress(d)
    assert p["steps"] == meta["done"] and p["cut_length_m"] == cfg.cut_length and 0 < p["cut_so_far_m"] < cfg.cut_length
    _report_in_progress({d: "T-4 seed 3"})
    line = capsys.readouterr().out
    assert line.startswith("cases: T-4 seed 3: ") and f"step {meta['done']:,}" in line and "% of the cut" in line
    # Resumed by the ensemble in a worker process of one thread: the same cut.
    r = run_cases(["T-4"], tmp_path, base, progress=False, seeds=[3, 4], workers=2, checkpoint_every=3600.0)
    s = json.loads((d / "summary.json").read_text())
    assert s["resumed"] and s["config"]["threads"] == 1
    assert s["wall_seconds"] > s["wall_seconds_before_resume"] == meta["wall_seconds"]
    for k in ("stick_slip_severity", "vcx_std", "thrust_std", "mse_pa", "cracks_tensile", "steps", "mean_depth_m"):
        assert s[k] == ref[k], k
    assert not ck.exists() and not (tmp_path / "T-4" / "seed-4" / CHECKPOINT).exists()
    assert not json.loads((tmp_path / "T-4" / "seed-4" / "summary.json").read_text())["resumed"]
    assert r["seeds"] == [3, 4]
    # A checkpoint of other inputs is refused by name, before it is used.
    other = CutConfig.from_dict(base | load_case("T-1") | {"seed": 6}, "test")
    run_cut(other, progress=False, checkpoint=tmp_path / "T-4" / "seed-6" / CHECKPOINT, checkpoint_every_steps=ref["steps"] // 2,
            checkpoint_every_seconds=0)
    with pytest.raises(pd.InputError, match="seed-6.*another run"):
        run_cases(["T-4"], tmp_path, base, progress=False, seeds=[5, 6], checkpoint_every=3600.0)
    assert not (tmp_path / "T-4" / "seed-5").exists()


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "60", True])
def test_cases_refuse_a_bad_checkpoint_interval(tmp_path, bad):
    from pebbledem.cutting import run_cases
    from pebbledem.paper import run_paper

    with pytest.raises(pd.InputError, match="checkpoint_every"):
        run_cases(["T-1"], tmp_path, {}, progress=False, checkpoint_every=bad)
    with pytest.raises(pd.InputError, match="checkpoint_every"):
        run_paper(tmp_path / "p", checkpoint_every=bad, progress=False)
    assert not (tmp_path / "T-1").exists() and not (tmp_path / "p" / "samples").exists()


# Long enough that both cuts are still running when the signal comes: at 8 mm
# and mass scaling 100 the cuts of an idle fast machine (an AMD EPYC)
# ended first and the signal came between runs.
TINY_CASE = ('name = "tiny"\nrock_width = 0.03\nrock_height = 0.012\ncut_length = 0.016\ngravel = 0.3\n'
             'mass_scaling = 25.0\nq_h = 0.4\nq_v = 0.4\n')


def _stop_cases_with_workers(tmp_path, to_group: bool, signum: int):
    """`pebbledem cases --workers 2 --checkpoint-every S` on three rocks,
    stopped by ``signum`` (to the process group as Ctrl-C sends it, or to the
    parent alone) while both workers cut: both cuts keep a checkpoint, the
    third never starts, no worker outlives the parent. Returns the command,
    the checkpoints and the third rock's folder."""
    case = tmp_path / "tiny.toml"
    case.write_text(TINY_CASE)
    out = tmp_path / "cases"
    cmd = [sys.executable, "-m", "pebbledem.cli", "cases", "--cases", str(case), "--seeds", "1", "2", "3", "--workers", "2",
           "--checkpoint-every", "0.2", "--out", str(out)]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    cks = [out / "tiny" / f"seed-{s}" / CHECKPOINT_NAME for s in (1, 2)]
    t0 = time.perf_counter()
    while not all(c.exists() for c in cks) and p.poll() is None and time.perf_counter() - t0 < 300:
        time.sleep(0.05)
    assert p.poll() is None, "the cuts finished before both checkpoints appeared: make them longer"
    time.sleep(0.3)  # a progress line or more, from the checkpoints (every 0.2 s)
    assert not any((c.parent / "summary.json").exists() for c in cks), "a cut finished before the signal: make the tiny cut longer"
    (os.killpg if to_group else os.kill)(p.pid, signum)
    stdout, err = p.communicate(timeout=120)
    assert "cases: tiny seed 1: " in stdout and "% of the cut" in stdout, stdout
    assert p.returncode == 128 + signum, err
    assert "--resume" not in err and "the same command again resumes" in err and "1 more run stopped" in err, err
    t0 = time.perf_counter()
    alive = True
    while alive and time.perf_counter() - t0 < 10:  # every worker stopped with the parent
        try:
            os.killpg(p.pid, 0)
            time.sleep(0.1)
        except ProcessLookupError:
            alive = False
    assert not alive, "a worker process outlived the stopped parent"
    for c in cks:
        _, meta, _ = read_checkpoint(c)
        assert meta["done"] > 0 and not (c.parent / "summary.json").exists()
    third = out / "tiny" / "seed-3"
    assert not (third / "summary.json").exists() and not (third / CHECKPOINT_NAME).exists()
    return cmd, case, cks, third


@pytest.mark.slow
def test_ctrl_c_on_a_cases_run_with_workers_keeps_every_cut_in_progress(tmp_path):
    # Ctrl-C to the process group while both workers cut and a third cut
    # waits: the third does not start, and the same command again resumes
    # both cuts and ends on the uninterrupted results.
    from pebbledem.cutting import CutConfig, load_case, run_cut

    cmd, case, cks, third = _stop_cases_with_workers(tmp_path, to_group=True, signum=signal.SIGINT)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    for s, c in zip((1, 2), cks):
        got = json.loads((c.parent / "summary.json").read_text())
        ref = run_cut(CutConfig.from_dict(load_case(str(case)) | {"seed": s, "threads": 1}, "test"), progress=False)
        assert got["resumed"] and not c.exists() and not (c.parent / "partial_summary.json").exists()
        for k in ("stick_slip_severity", "vcx_std", "thrust_std", "mse_pa", "cracks_tensile", "steps", "mean_depth_m"):
            assert got[k] == ref[k], (s, k)
    assert not json.loads((third / "summary.json").read_text())["resumed"]


@pytest.mark.slow
def test_sigterm_to_the_parent_alone_stops_its_workers(tmp_path):
    # `kill PID` of the parent only: it passes the signal on to its workers
    # (it used to die at once and leave them cutting).
    _stop_cases_with_workers(tmp_path, to_group=False, signum=signal.SIGTERM)


def test_an_interruption_between_runs_names_no_step_and_survives_pickling():
    import pickle

    from pebbledem.checkpoint import Interrupted

    e = pickle.loads(pickle.dumps(Interrupted(15, None)))
    assert e.step is None and e.exit_code == 143 and "between runs" in str(e)
    assert pickle.loads(pickle.dumps(Interrupted(2, 7, None))).step == 7


def test_a_worker_pool_reports_while_its_jobs_run():
    from pebbledem._pool import run_jobs

    beats = []
    got = dict(run_jobs(time.sleep, {1: (1.0,), 2: (1.0,)}, workers=2, heartbeat=(0.1, lambda: beats.append(1))))
    assert got == {1: None, 2: None} and len(beats) >= 3
