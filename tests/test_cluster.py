"""Ensembles on a real loopback Dask cluster: a scheduler and worker processes
started by the test, each worker in a scratch folder of its own, sharing no
run folder with the client. Summaries and bits against local runs; a worker
killed mid-cut; a client restarted; refused workers; batch-queue job scripts."""

import json
import re
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import pebbledem as pd

distributed = pytest.importorskip("distributed")

from pebbledem.cluster import Loopback, VersionMismatch, connect, job_script, load_cluster_config  # noqa: E402
from pebbledem.cutting import CHECKPOINT, CutConfig, load_case, run_cases, run_cut  # noqa: E402

TINY = {"rock_width": 0.03, "rock_height": 0.012, "cut_length": 0.006, "gravel": 0.2, "threads": 1, "mass_scaling": 100.0}
#: Summary keys a run's wall clock and checkpoint cadence set (not its physics).
TIMING = {"wall_seconds", "wall_seconds_before_resume", "checkpoints_written", "checkpoint_seconds", "resumed"}


def same_bits(a, b) -> None:
    """Two cut.h5 files hold the same series, final state and breaks, byte for byte."""
    with h5py.File(a) as fa, h5py.File(b) as fb:
        for g in ("series", "final", "breaks"):
            assert sorted(fa[g]) == sorted(fb[g]), g
            for k in fa[g]:
                x, y = np.asarray(fa[g][k]), np.asarray(fb[g][k])
                assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), f"{g}/{k}"


def physics(s: dict) -> dict:
    return {k: v for k, v in s.items() if k not in TIMING}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with Loopback(tmp_path_factory.mktemp("loopback"), workers=2) as lb:
        yield lb


def test_four_cuts_on_a_loopback_cluster_equal_a_local_run(cluster, tmp_path):
    ex = connect(cluster.address)
    try:
        remote = run_cases(["T-1", "T-2", "T-3", "T-4"], tmp_path / "remote", TINY, progress=False, executor=ex)
    finally:
        ex.shutdown()
    local = run_cases(["T-1", "T-2", "T-3", "T-4"], tmp_path / "local", TINY, progress=False)
    assert remote["table"] == local["table"] and remote["claims"] == local["claims"]
    for case in ("T-1", "T-2", "T-3", "T-4"):
        r, lo = tmp_path / "remote" / case, tmp_path / "local" / case
        assert physics(json.loads((r / "summary.json").read_text())) == physics(json.loads((lo / "summary.json").read_text()))
        same_bits(r / "cut.h5", lo / "cut.h5")
        # The same run folder, written by the client from what came back.
        assert sorted(p.relative_to(r).as_posix() for p in r.rglob("*")) == sorted(p.relative_to(lo).as_posix() for p in lo.rglob("*"))
    traffic = remote["cluster_traffic"]
    assert sorted(t["folder"] for t in traffic) == ["T-1", "T-2", "T-3", "T-4"]
    assert all(t["input_bytes"] > 0 and t["result_bytes"] > 0 and t["checkpoints_posted"] == 0 for t in traffic)
    # Each worker cleaned its scratch folder.
    for wd in cluster.worker_dirs:
        assert not list(wd.rglob("pebbledem-cut-*"))


def test_a_material_file_of_the_client_travels_with_the_cut(cluster, tmp_path, monkeypatch):
    from pebbledem.materials import PRESETS, dump_toml

    # A path relative to the client's folder: a worker (in its own folder)
    # could not open it there.
    monkeypatch.chdir(tmp_path)
    weak = PRESETS["interface"].replace(name="weak", pb_ten=PRESETS["interface"].pb_ten / 4, pb_coh=PRESETS["interface"].pb_coh / 4)
    (tmp_path / "weak.toml").write_text(dump_toml({"weak": weak}))
    base = TINY | {"interface": "weak.toml:weak"}
    ex = connect(cluster.address)
    try:
        remote = run_cases(["T-1"], tmp_path / "remote", base, progress=False, executor=ex)
    finally:
        ex.shutdown()
    local = run_cases(["T-1"], tmp_path / "local", base, progress=False)
    assert remote["table"] == local["table"]
    same_bits(tmp_path / "remote" / "T-1" / "cut.h5", tmp_path / "local" / "T-1" / "cut.h5")
    plain = run_cases(["T-1"], tmp_path / "plain", TINY, progress=False)
    assert plain["table"] != local["table"]  # the file's material was used


def test_a_saved_sample_of_the_client_travels_with_a_ucs_case(cluster, tmp_path, monkeypatch):
    from pebbledem.sample import SampleConfig, make_sample
    from pebbledem.sweep import run_sweep, validate_sweep

    monkeypatch.chdir(tmp_path)  # a relative path, which a worker could not open
    make_sample(SampleConfig(width=0.01, height=0.02, gravel=0.0, seed=4, threads=1)).save(tmp_path / "core.h5")
    spec = validate_sweep({"kind": "ucs", "base": {"sample": "core.h5", "width": 0.01, "height": 0.02},
                           "grid": {"seed": [4]}})
    ex = connect(cluster.address)
    try:
        remote = run_sweep(spec, tmp_path / "remote", executor=ex, progress=False)
    finally:
        ex.shutdown()
    local = run_sweep(spec, tmp_path / "local", progress=False, workers=1)
    assert remote["ok"] == local["ok"] == 1, remote["failed"]
    r, lo = (json.loads(next((tmp_path / side / "cases").glob("*.json")).read_text())["summary"] for side in ("remote", "local"))
    assert physics(r) == physics(lo) and r["particles"] > 0


def test_the_gravel_study_on_the_loopback_cluster_records_what_a_local_one_does(cluster, tmp_path):
    from pebbledem.study import StudyConfig, run_study

    cfg = StudyConfig(contents=[0.0, 0.3], seeds=[1], width=0.012, height=0.024, workers=1)
    ex = connect(cluster.address)
    try:
        remote = run_study(cfg, tmp_path / "remote", executor=ex, progress=False)
    finally:
        ex.shutdown()
    local = run_study(cfg, tmp_path / "local", progress=False)
    assert remote["table"] == local["table"] and not remote["failed"]
    for name in ("0.00_1.json", "0.30_1.json"):  # each case's record, written by the client
        r, lo = (json.loads((tmp_path / side / "cases" / name).read_text()) for side in ("remote", "local"))
        assert physics(r) == physics(lo)


def test_a_sweep_and_the_scratch_study_on_the_loopback_cluster(cluster, tmp_path):
    from pebbledem.cutting.scratch import ScratchConfig, run_scratch_study
    from pebbledem.sweep import run_sweep, validate_sweep

    spec = validate_sweep({"kind": "cut", "base": TINY, "grid": {"q_h": [0.0, 0.4]}})
    ex = connect(cluster.address)
    try:
        s = run_sweep(spec, tmp_path / "sweep", executor=ex, progress=False)
        cfg = ScratchConfig(depths=[0.5e-3], sizes=["coarse"], local_dampings=[0.0], seeds=[1], measure_ucs=False,
                            cut_length=0.004, jobs=1)
        remote = run_scratch_study(cfg, tmp_path / "scratch", progress=False, executor=ex)
    finally:
        ex.shutdown()
    assert s["ok"] == 2
    local = run_scratch_study(cfg, None, progress=False)
    a, b = remote["rows"][0]["runs"][0], local["rows"][0]["runs"][0]
    for k in ("force_s_n", "force_n_n", "mean_depth_m", "steps"):
        assert a[k] == b[k], k


def test_a_killed_worker_s_cut_resumes_from_its_checkpoint_with_the_same_bits(tmp_path):
    from pebbledem.cluster import run_cuts

    cfg = CutConfig.from_dict(TINY | {"cut_length": 0.016, "mass_scaling": 25.0} | load_case("T-4") | {"name": "T-4"}, "test")
    d = tmp_path / "remote" / "T-4"
    killed = []
    with Loopback(tmp_path / "cluster", workers=2) as lb:
        ex = connect(lb.address)

        def kill_when_checkpointed():
            # The client holds the cut's first checkpoint: kill the worker running it.
            if (d / CHECKPOINT).exists() and not killed:
                names = {a: w["name"] for a, w in ex.client.scheduler_info()["workers"].items()}
                (busy,) = [a for a, keys in ex.client.processing().items() if keys]
                killed.append(int(names[busy].split("-")[1]))
                lb.kill(killed[0])

        try:
            ((_, s, traffic),) = list(run_cuts(ex, {d: cfg}, 1.0, CHECKPOINT, heartbeat=(0.0, kill_when_checkpointed)))
        finally:
            ex.shutdown()
    assert killed, "the cut ended before its first checkpoint: make it longer"
    assert traffic["resumed_from_step"] > 0  # restarted on the other worker from a posted checkpoint
    assert s["resumed"] and not (d / CHECKPOINT).exists()
    ref = run_cut(cfg, out=tmp_path / "local", progress=False)
    assert physics(s) == physics(ref)
    same_bits(d / "cut.h5", tmp_path / "local" / "cut.h5")


def test_a_restarted_client_reuses_finished_cuts_and_resumes_the_others(cluster, tmp_path):
    base = TINY | {"cut_length": 0.008}
    out = tmp_path / "out"
    # What a stopped client left: T-1 finished, T-4 part-way (its checkpoint kept).
    run_cases(["T-1"], out, base, progress=False)
    first = (out / "T-1" / "summary.json").read_bytes()
    cfg = CutConfig.from_dict(base | load_case("T-4") | {"name": "T-4", "seed": 1}, "test")
    ref = run_cut(cfg, out=tmp_path / "ref", progress=False)
    run_cut(cfg, progress=False, checkpoint=out / "T-4" / CHECKPOINT, checkpoint_every_steps=ref["steps"] // 2,
            checkpoint_every_seconds=0)
    ex = connect(cluster.address)
    try:
        r = run_cases(["T-1", "T-4"], out, base, progress=False, executor=ex, checkpoint_every=3600.0)
    finally:
        ex.shutdown()
    assert (out / "T-1" / "summary.json").read_bytes() == first  # reused, not rerun
    (t,) = r["cluster_traffic"]
    assert t["folder"] == "T-4" and 0 < t["resumed_from_step"] < ref["steps"]
    s = json.loads((out / "T-4" / "summary.json").read_text())
    assert s["resumed"] and physics(s) == physics(ref) and not (out / "T-4" / CHECKPOINT).exists()
    same_bits(out / "T-4" / "cut.h5", tmp_path / "ref" / "cut.h5")


def test_a_client_stopped_by_a_signal_keeps_the_checkpoint_and_the_same_command_resumes(cluster, tmp_path):
    import signal

    case = tmp_path / "tiny.toml"
    case.write_text('name = "tiny"\nrock_width = 0.03\nrock_height = 0.012\ncut_length = 0.016\ngravel = 0.3\n'
                    'mass_scaling = 25.0\nq_h = 0.4\nq_v = 0.4\n')
    out = tmp_path / "cases"
    cmd = [sys.executable, "-m", "pebbledem.cli", "cases", "--cases", str(case), "--checkpoint-every", "0.5", "--out", str(out),
           "--scheduler", cluster.address, "--quiet"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ck = out / "tiny" / CHECKPOINT
    t0 = time.perf_counter()
    while not ck.exists() and p.poll() is None and time.perf_counter() - t0 < 120:
        time.sleep(0.05)
    assert p.poll() is None and not (out / "tiny" / "summary.json").exists(), "the cut ended first: make it longer"
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "the same command again resumes" in err, err
    assert ck.exists() and not (out / "tiny" / "summary.json").exists()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    (t,) = json.loads((out / "cases.json").read_text())["cluster_traffic"]
    assert t["resumed_from_step"] > 0 and not ck.exists()
    ref = run_cut(CutConfig.from_dict(load_case(str(case)) | {"threads": 1}, "test"), out=tmp_path / "ref", progress=False)
    assert physics(json.loads((out / "tiny" / "summary.json").read_text())) == physics(ref)
    same_bits(out / "tiny" / "cut.h5", tmp_path / "ref" / "cut.h5")


@pytest.mark.parametrize("fake, needle", [
    ("__version__ = '0.0.0+other'\n", "runs pebbledem 0.0.0+other"),
    ("raise ImportError('not installed')\n", "has no pebbledem"),
])
def test_a_worker_of_another_version_or_without_pebbledem_is_refused_by_name(tmp_path, fake, needle):
    pkg = tmp_path / "fake" / "pebbledem"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(fake)
    with Loopback(tmp_path / "cluster", workers=2, envs=[{}, {"PYTHONPATH": str(tmp_path / "fake")}]) as lb:
        with pytest.raises(VersionMismatch, match=f"worker tcp://127.0.0.1:[0-9]+ {re.escape(needle)}"):
            connect(lb.address)
        r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "cases", "--quick", "--out", str(tmp_path / "out"),
                            "--scheduler", lb.address], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and needle in r.stderr
    assert not (tmp_path / "out").exists()  # refused before any work


def test_an_unreachable_scheduler_writes_nothing(tmp_path):
    for cmd in (["cases", "--quick"], ["scratch", "--quick"], ["paper", "--quick"]):
        out = tmp_path / cmd[0]
        r = subprocess.run([sys.executable, "-m", "pebbledem.cli", *cmd, "--out", str(out), "--scheduler", "tcp://127.0.0.1:9"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and "unreachable" in r.stderr, (cmd, r.stderr)
        assert not out.exists()


SLURM = """
[slurm]
cores = 8
memory = "16GB"
walltime = "02:00:00"
processes = 8
jobs = 3
queue = "compute"
account = "rockcut"
prologue = ["module load python/3.11", "source $HOME/venvs/pebbledem/bin/activate"]
directives = ["--constraint=avx2"]
local_directory = "$TMPDIR"
"""


def test_the_slurm_and_pbs_job_scripts_carry_the_cluster_section(tmp_path):
    pytest.importorskip("dask_jobqueue")
    f = tmp_path / "cluster.toml"
    f.write_text(SLURM + SLURM.replace("[slurm]", "[pbs]").replace('directives = ["--constraint=avx2"]', 'directives = ["-l place=scatter"]'))
    s = job_script("slurm", f)
    for line in ("#SBATCH -p compute", "#SBATCH -A rockcut", "#SBATCH -n 1", "#SBATCH --cpus-per-task=8", "#SBATCH -t 02:00:00",
                 "#SBATCH --constraint=avx2", "module load python/3.11", "source $HOME/venvs/pebbledem/bin/activate"):
        assert line in s, line
    assert "--nworkers 8" in s and "--nthreads 1" in s and "--local-directory $TMPDIR" in s
    assert s.index("module load") < s.index("distributed.cli.dask_worker")  # the prologue runs first
    p = job_script("pbs", f)
    for line in ("#PBS -q compute", "#PBS -A rockcut", "#PBS -l walltime=02:00:00", "#PBS -l place=scatter", "module load python/3.11"):
        assert line in p, line
    # The command prints the same script.
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "cluster-script", "--cluster", "slurm", "--cluster-config", str(f)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "#SBATCH --cpus-per-task=8" in r.stdout


@pytest.mark.parametrize("text, needle", [
    ("[slurm]\ncores = 4\nmemory = '8GB'\nwaltime = '01:00:00'\n", "unknown keys \\['waltime'\\]"),
    ("[slurm]\nmemory = '8GB'\n", "`cores` is required"),
    ("[slurm]\ncores = 0\nmemory = '8GB'\n", "`cores` = 0: an integer in \\[1, inf\\]"),
    ("[slurm]\ncores = 4\nmemory = '8GB'\nprocesses = 5\n", "`processes` = 5: an integer in \\[1, 4\\]"),
    ("[slurm]\ncores = 4\nmemory = '8GB'\nwalltime = '90 min'\n", "`walltime` = '90 min': HH:MM:SS"),
    ("[slurm]\ncores = 4\nmemory = '8GB'\nprologue = 'module load x'\n", "`prologue` = 'module load x': a list of strings"),
    ("[pbs]\ncores = 4\nmemory = '8GB'\n", "no \\[slurm\\] section"),
])
def test_a_bad_cluster_section_is_refused_by_key_before_any_work(tmp_path, text, needle):
    f = tmp_path / "cluster.toml"
    f.write_text(text)
    with pytest.raises(pd.InputError, match=needle):
        load_cluster_config(f, "slurm")
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "cases", "--quick", "--out", str(tmp_path / "out"),
                        "--cluster", "slurm", "--cluster-config", str(f)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "cluster.toml [slurm]" in r.stderr or "no [slurm] section" in r.stderr
    assert not (tmp_path / "out").exists()


def test_the_paper_hands_its_study_and_cuts_to_the_executor(tmp_path, monkeypatch):
    import pebbledem.cutting as cutting
    import pebbledem.study as study
    from pebbledem.paper import run_paper

    seen = {}
    marker = object()

    def fake_cases(*a, executor=None, **k):
        seen["cutting"] = executor
        raise pd.InputError("stop here")

    def fake_study(cfg, out, executor=None, progress=True):
        seen["study"] = executor
        return {"table": [], "trends": {}, "failed": []}

    monkeypatch.setattr(cutting, "run_cases", fake_cases)
    monkeypatch.setattr(study, "run_study", fake_study)
    with pytest.raises(pd.InputError, match="stop here"):
        run_paper(tmp_path, stages=["study", "cutting"], progress=False, executor=marker)
    assert seen == {"study": marker, "cutting": marker}
