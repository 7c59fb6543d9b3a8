"""Sweeps on local processes and on a real Dask LocalCluster; the optimiser."""

import json
import subprocess
import sys

import pytest

import pebbledem as pd
from pebbledem.sweep import executor_for, load_sweep, optimise, run_sweep, validate_sweep

TINY = {"rock_width": 0.03, "rock_height": 0.012, "cut_length": 0.006, "gravel": 0.2, "threads": 1, "mass_scaling": 100.0}


def sweep_file(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


GOOD = """
kind = "cut"
[base]
rock_width = 0.03
rock_height = 0.012
cut_length = 0.006
gravel = 0.2
mass_scaling = 100.0
[grid]
q_h = [0.0, 0.4]
q_v = [0.0, 0.4]
"""


def test_sweep_on_local_processes_records_and_skips(tmp_path):
    spec = load_sweep(sweep_file(tmp_path, GOOD))
    assert len(spec["cases"]) == 4
    s = run_sweep(spec, tmp_path / "out", progress=False)
    assert s["ok"] == 4 and not s["failed"]
    rows = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(rows) == 5 and "stick_slip_severity" in rows[0] and "q_h" in rows[0]
    assert (tmp_path / "out" / "heatmaps.png").exists()
    # A rerun skips every finished case.
    s2 = run_sweep(spec, tmp_path / "out", progress=False)
    assert s2["ok"] == 4 and s2["wall_seconds"] < s["wall_seconds"]


def test_sweep_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        ex = executor_for(cluster.scheduler_address)
        spec = validate_sweep({"kind": "cut", "base": TINY, "grid": {"q_h": [0.0, 0.4]}})
        s = run_sweep(spec, tmp_path / "dask", executor=ex, progress=False)
        ex.shutdown()
    assert s["ok"] == 2


def test_failed_case_is_recorded_and_others_continue(tmp_path):
    # A frequency the time step cannot resolve fails at run time (in the worker).
    spec = validate_sweep({"kind": "cut", "base": TINY, "grid": {"freq": [200.0, 9e6], "q_h": [0.4]}})
    s = run_sweep(spec, tmp_path / "f", progress=False)
    assert s["ok"] == 1 and len(s["failed"]) == 1 and "impact.freq" in s["failed"][0]["error"]


def test_an_interrupted_sweep_case_is_not_recorded_as_failed(tmp_path, monkeypatch):
    import pebbledem.cutting as cutting
    from pebbledem.checkpoint import Interrupted
    from pebbledem.sweep import run_cases_on

    def stopped(cfg, progress=False):
        raise Interrupted(15, 42, None)

    monkeypatch.setattr(cutting, "run_cut", stopped)  # in this process: workers=1
    spec = validate_sweep({"kind": "cut", "base": TINY, "grid": {"q_h": [0.0]}})
    with pytest.raises(Interrupted):
        run_cases_on(spec["cases"], tmp_path, None, 1, False, workers=1)
    assert not list((tmp_path / "cases").glob("*.json"))
    with pytest.raises(pd.InputError, match="workers"):
        run_cases_on(spec["cases"], tmp_path, None, 1, False, workers=0)


@pytest.mark.parametrize(
    "text, needle",
    [
        ('kind = "cut"\n[grid]\nq_hh = [0.1]\n', "unknown grid keys"),
        ('kind = "cut"\n[grid]\nq_h = []\n', "non-empty list"),
        ('kind = "cut"\n[grid]\n', "`grid` is empty"),
        ('kind = "cut"\nbogus = 1\n[grid]\nq_h = [0.1]\n', "unknown top-level"),
        ('kind = "cut"\n[grid]\nq_h = [-0.5]\n', "impossible"),
        ('kind = "drill"\n[grid]\nq_h = [0.1]\n', "kind"),
        ('kind = "cut"\n[base]\ncut_length = 5.0\n[grid]\nq_h = [0.1]\n', "cut_length"),
    ],
)
def test_bad_sweep_files_fail_before_any_case(tmp_path, text, needle):
    with pytest.raises(pd.InputError, match=needle):
        load_sweep(sweep_file(tmp_path, text))


@pytest.mark.slow
def test_unreachable_scheduler_is_an_error(tmp_path):
    p = sweep_file(tmp_path, GOOD)
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "sweep", str(p), "--out", str(tmp_path / "o"),
                        "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "unreachable" in r.stderr
    assert not (tmp_path / "o" / "cases").exists()


def test_optimiser_on_several_rocks_gives_intervals_and_ties(tmp_path):
    r = optimise(TINY, tmp_path / "opt", budget=4, q_max=0.4, seeds=[1, 2], progress=False)
    assert r["runs"] == 8 and r["seeds"] == [1, 2]
    best = r["best"]
    lo, hi = best["interval_90"]
    assert lo <= best["value"] <= hi
    # The objective of a setting is the mean over its rocks; the best is the smallest mean.
    values = {(s["q_h"], s["q_v"]): s["value"] for s in r["settings"]}
    assert best["value"] == min(values.values()) and len(values) == 4
    assert {"q_h": best["q_h"], "q_v": best["q_v"]} in r["tied_with_best"]
    for s in r["settings"]:
        if (s["q_h"], s["q_v"]) != (best["q_h"], best["q_v"]):
            d = s["difference_from_best"]
            assert d["mean"] == pytest.approx(s["value"] - best["value"], rel=1e-9, abs=1e-12)
            assert ({"q_h": s["q_h"], "q_v": s["q_v"]} in r["tied_with_best"]) == (not d["interval_90"][0] > 0)
    assert r["paper_conclusion"]["verdict"] in ("reproduced", "contradicted", "inconclusive")
    with pytest.raises(pd.InputError, match="seeds"):
        optimise(TINY, tmp_path / "bad", budget=4, seeds=[1, 1], progress=False)


def test_optimiser_reports_best_and_the_paper_check(tmp_path):
    r = optimise(TINY, tmp_path / "opt", budget=6, q_max=0.4, progress=False)
    assert r["runs"] >= 4
    assert 0 <= r["best"]["q_h"] <= 0.4 and 0 <= r["best"]["q_v"] <= 0.4
    assert "holds" in r["paper_conclusion"]
    assert json.loads((tmp_path / "opt" / "optimise.json").read_text())["objective"] == "severity"


def test_angle_maps_to_the_impact_coefficients_as_a_helical_face_splits_a_blow():
    import math

    from pebbledem.sweep import angle_to_q

    assert angle_to_q(0, 0.4) == (0.0, 0.4)  # purely axial: T-2
    assert angle_to_q(90, 0.4) == (0.4, 0.0)  # purely torsional: T-3
    qh, qv = angle_to_q(70, 0.4)
    assert math.degrees(math.atan2(qh, qv)) == pytest.approx(70.0, abs=1e-9)
    assert math.hypot(qh, qv) == pytest.approx(0.4, rel=1e-10)
    for bad, match in (((-1, 0.4), "angles"), ((91, 0.4), "angles"), ((float("nan"), 0.4), "angles"),
                       ((70, 0.0), "amplitude"), ((70, -0.1), "amplitude")):
        with pytest.raises(pd.InputError, match=match):
            angle_to_q(*bad)


def test_verdict_on_the_70_degree_rod():
    from pebbledem.sweep import choice_verdict

    rocks = range(1, 6)
    base = {k: 1.0 + 0.1 * k for k in rocks}  # rock-to-rock spread the pairing cancels

    def shifted(d):
        return {k: v + d + 0.01 * (k % 2) for k, v in base.items()}

    assert choice_verdict({70.0: base, 10.0: shifted(0.5), 50.0: shifted(0.3)})[0] == "reproduced"
    assert choice_verdict({70.0: base, 10.0: shifted(0.5), 50.0: shifted(-0.3)})[0] == "contradicted"
    mixed = {k: v + (0.2 if k % 2 else -0.2) for k, v in base.items()}
    assert choice_verdict({70.0: base, 10.0: shifted(0.5), 50.0: mixed})[0] == "inconclusive"
    four = {k: base[k] for k in range(1, 5)}
    assert choice_verdict({70.0: four, 50.0: shifted(0.3)})[0] == "too few rocks"
    assert choice_verdict({10.0: base, 50.0: base})[0] == "not judged"


def test_angle_scan_runs_every_angle_and_no_impact_on_every_rock(tmp_path):
    from pebbledem.sweep import angle_scan, angle_to_q

    r = angle_scan(TINY, tmp_path / "ang", angles=[50, 70], amplitude=0.4, seeds=[1, 2], progress=False)
    rows = {s["angle_deg"]: s for s in r["settings"]}
    assert set(rows) == {None, 50.0, 70.0} and all(s["rocks"] == 2 for s in rows.values())
    assert (rows[None]["q_h"], rows[None]["q_v"]) == (0.0, 0.0)
    assert (rows[70.0]["q_h"], rows[70.0]["q_v"]) == angle_to_q(70, 0.4)
    d = rows[50.0]["difference_from_70"]
    assert d["mean"] == pytest.approx(rows[50.0]["value"] - rows[70.0]["value"], rel=1e-9, abs=1e-12)
    assert r["best"]["value"] == min(rows[50.0]["value"], rows[70.0]["value"])
    assert r["paper_choice"]["verdict"] == "too few rocks"  # two rocks: no verdict
    assert r["models"] == ["paper"]  # TINY keeps the paper model's defaults
    for f in ("angles.json", "results.csv", "angles.png"):
        assert (tmp_path / "ang" / f).exists()


def test_angle_scan_bad_input_is_refused_before_any_run(tmp_path):
    for args, match in ((["--angles", "95"], "angles"), (["--angles", "--budget", "4"], "--budget"),
                        (["--amplitude", "0.3"], "--amplitude"), (["--angles", "70", "--amplitude", "0"], "amplitude")):
        r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "optimise", "--quick", *args, "--out", str(tmp_path / "o")],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and match in r.stderr, (args, r.stderr)
        assert not (tmp_path / "o").exists()
