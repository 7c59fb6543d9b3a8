"""The paper command: stages, reuse, report, verdicts."""

import json
from pathlib import Path

from pebbledem.paper import run_paper
from pebbledem.paper.claims import verdicts as _verdicts


def test_field_stage_report_and_reuse(tmp_path):
    s = run_paper(tmp_path, quick=True, progress=False, stages=["field"])
    html = (tmp_path / "report.html").read_text()
    assert "Field test" in html and "data:image/png;base64" in html
    assert any(v["verdict"] == "reproduced" and "WOB" in v["claim"] for v in s["verdicts"])
    marker = json.loads((tmp_path / "field" / "stage.json").read_text())
    assert marker["mode"] == "quick"
    t = (tmp_path / "field" / "stage.json").stat().st_mtime_ns
    run_paper(tmp_path, quick=True, progress=False, stages=["field"])
    assert (tmp_path / "field" / "stage.json").stat().st_mtime_ns == t, "a finished stage is reused"


def test_verdicts_follow_the_numbers():
    res = {
        "ucs": {"rows": [{"material": "sandstone-calibrated", "ucs_pa": 33.2e6, "youngs_modulus_pa": 8.3e9, "poisson_ratio": 0.34,
                          "table1": {"ucs_pa": 33.1e6, "youngs_modulus_pa": 8.25e9, "poisson_ratio": 0.33}}]},
        "study": {"trends": {"E_change_pct_at_40": 80.0, "E_linear_fit_r2": 0.95, "verdict_E": "reproduced",
                             "peak_change_pct_at_40": -5.0, "peak_dips_before_rising": False, "verdict_peak": "not reproduced"}},
        "cutting": {"claims": [{"claim": "T-4 has the least stick-slip", "verdict": "contradicted", "direction": "> 0",
                                "estimates": {"T-1 - T-4": {"mean": -0.1, "lo": -0.2, "hi": -0.05, "n": 3, "level": 0.9}}}]},
    }
    v = {x["claim"]: x["verdict"] for x in _verdicts(res)}
    assert v["Table 1 sandstone-calibrated: UCS, E, ν"] == "reproduced"
    assert v["E rises about linearly with gravel content (+87.86% at 40%)"] == "reproduced"
    assert v["peak strength dips then rises (+12.41% at 40%)"] == "not"
    assert v["T-4 has the least stick-slip"] == "contradicted"


def test_field_verdict_is_computed_from_the_reductions():
    from pebbledem import field as fd

    rows = fd.reference_table()
    good = {"field": {"reductions": [fd.reductions(rows, "composite-impactor", "conventional")]}}
    v = {x["claim"]: x for x in _verdicts(good)}
    claim = "field: mean WOB −57.13%, σ(WOB) −57.29%, ROP +98.31%"
    assert v[claim]["verdict"] == "reproduced"
    # The same claim on numbers that miss the paper's: not reproduced.
    off = dict(good["field"]["reductions"][0]) | {"wob_std_pct": -40.0}
    assert {x["claim"]: x for x in _verdicts({"field": {"reductions": [off]}})}[claim]["verdict"] == "partly"
    wrong = dict(off) | {"rop_mean_pct": -10.0}
    assert {x["claim"]: x for x in _verdicts({"field": {"reductions": [wrong]}})}[claim]["verdict"] == "not"


def test_simulated_field_comparison_is_judged_on_its_interval():
    claim = "simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)"

    def judged(lo, hi):
        e = {"mean": (lo + hi) / 2, "lo": lo, "hi": hi, "n": 5, "level": 0.9}
        res = {"field": {"impact_vs_static": {"thrust_std_change_pct": e, "thrust_mean_change_pct": e}}}
        return {x["claim"]: x for x in _verdicts(res)}[claim]["verdict"]

    assert judged(-40.0, -10.0) == "reproduced"
    assert judged(5.0, 30.0) == "contradicted"
    assert judged(-20.0, 15.0) == "inconclusive"


def _bank_module():
    """benches/instruments/paper_full.py, the bank that carries `paper --full` across machines."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "benches" / "instruments" / "paper_full.py"
    spec = importlib.util.spec_from_file_location("paper_full", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_full_paper_bank_round_trip_and_refuses_a_different_cut(tmp_path, capsys):
    import pytest

    bank = _bank_module()
    run, store, fresh = tmp_path / "run", tmp_path / "bank", tmp_path / "fresh"
    # Two finished cuts and one in progress (no summary yet), a finished full
    # stage and a quick one (not banked: another mode).
    for case, seed, wall in (("T-1", 1, 1800.0), ("T-2", 3, 1700.0)):
        d = run / "cutting" / case / f"seed-{seed}"
        d.mkdir(parents=True)
        (d / "summary.json").write_text(json.dumps({"wall_seconds": wall, "case": case, "seed": seed}))
        (d / "cut.h5").write_bytes(b"series" + bytes([seed]))
        (d / "vtk").mkdir()
    (run / "cutting" / "T-3" / "seed-1").mkdir(parents=True)
    (run / "ucs").mkdir()
    (run / "ucs" / "stage.json").write_text(json.dumps({"mode": "full", "result": {"figures": ["curve.png"], "stage_seconds": 60.0}}))
    from PIL import Image

    Image.new("RGBA", (40, 30), (200, 10, 10, 255)).save(run / "ucs" / "curve.png")
    (run / "study").mkdir()
    (run / "study" / "stage.json").write_text(json.dumps({"mode": "quick", "result": {}}))

    bank.main(["bank", "--out", str(run), "--bank", str(store)])
    got = json.loads(capsys.readouterr().out)
    # The two summaries, the stage record and its figure; not the cuts' series.
    assert {k: got["moved"][k] for k in ("copied", "same")} == {"copied": 4, "same": 0}
    assert got["bank"]["cuts_finished"] == 2 and got["bank"]["cut_wall_seconds"] == 3500.0
    assert got["bank"]["stages_finished"] == ["ucs"] and got["bank"]["total_seconds"] == 3560.0
    assert not (store / "cutting" / "T-1" / "seed-1" / "vtk").exists(), "VTK frames are not banked"
    assert not list(store.rglob("cut.h5")), "series are not banked"
    with Image.open(store / "ucs" / "curve.png") as im:  # a 256-colour copy of the figure
        assert im.mode == "P" and im.size == (40, 30) and im.convert("RGB").getpixel((5, 5)) == (200, 10, 10)
    assert not (store / "cutting" / "T-3").exists(), "an unfinished cut is not banked"

    bank.main(["restore", "--out", str(fresh), "--bank", str(store)])
    got = json.loads(capsys.readouterr().out)
    assert got["moved"]["copied"] == 4 and got["run"]["cuts_finished"] == 2
    assert json.loads((fresh / "cutting" / "T-2" / "seed-3" / "summary.json").read_text())["seed"] == 3
    bank.main(["bank", "--out", str(run), "--bank", str(store)])
    again = json.loads(capsys.readouterr().out)["moved"]
    assert again == {"copied": 0, "same": 4, "checkpoints_copied": 0, "checkpoints_kept": 0, "checkpoints_removed": 0}, \
        "banking again changes nothing (the figure slims to the same bytes)"

    # A cut with other contents than the banked one is refused, not overwritten.
    banked = (store / "cutting" / "T-1" / "seed-1" / "summary.json").read_text()
    (run / "cutting" / "T-1" / "seed-1" / "summary.json").write_text(json.dumps({"wall_seconds": 1.0, "case": "T-1", "seed": 1}))
    with pytest.raises(SystemExit, match="other contents"):
        bank.main(["bank", "--out", str(run), "--bank", str(store)])
    assert (store / "cutting" / "T-1" / "seed-1" / "summary.json").read_text() == banked


def test_full_paper_bank_moves_the_checkpoint_of_a_cut_in_progress(tmp_path, capsys):
    # A cut stopped part-way travels as its checkpoint: the copy further
    # along wins on either side, and the banked one goes when the cut is done.
    from pebbledem.checkpoint import write_checkpoint

    bank = _bank_module()
    run, store, fresh = tmp_path / "run", tmp_path / "bank", tmp_path / "fresh"
    rel = Path("cutting") / "T-3" / "seed-2"

    def ck(root, done):
        write_checkpoint(root / rel / "checkpoint.h5", bytes([done % 256]) * 8,
                         {"kind": "cut", "config": {}, "done": done, "max_steps": 1000, "wall_seconds": done / 10,
                          "cut_so_far_m": done * 1e-4}, {})

    def call(*args):
        bank.main(list(args))
        return json.loads(capsys.readouterr().out)

    (run / rel).mkdir(parents=True)
    ck(run, 100)
    got = call("bank", "--out", str(run), "--bank", str(store))
    assert got["moved"]["checkpoints_copied"] == 1
    assert got["bank"]["cuts_in_progress"] == {str(rel): {"done_steps": 100, "of_steps": 1000, "wall_seconds": 10.0,
                                                          "cut_so_far_m": 0.01}}
    assert got["bank"]["cuts_finished"] == 0
    ck(run, 500)
    assert call("bank", "--out", str(run), "--bank", str(store))["bank"]["cuts_in_progress"][str(rel)]["done_steps"] == 500
    (fresh / rel).mkdir(parents=True)
    ck(fresh, 300)
    got = call("restore", "--out", str(fresh), "--bank", str(store))
    assert got["moved"]["checkpoints_copied"] == 1 and got["run"]["cuts_in_progress"][str(rel)]["done_steps"] == 500
    ck(fresh, 700)
    got = call("restore", "--out", str(fresh), "--bank", str(store))
    assert got["moved"]["checkpoints_kept"] == 1 and got["run"]["cuts_in_progress"][str(rel)]["done_steps"] == 700
    # The cut finishes in the run folder: its checkpoint is gone there, its
    # summary is banked and the banked checkpoint removed.
    (run / rel / "checkpoint.h5").unlink()
    (run / rel / "summary.json").write_text(json.dumps({"wall_seconds": 90.0}))
    got = call("bank", "--out", str(run), "--bank", str(store))
    assert got["moved"]["checkpoints_removed"] == 1 and not (store / rel / "checkpoint.h5").exists()
    assert got["bank"]["cuts_finished"] == 1 and got["bank"]["cuts_in_progress"] == {}


def test_cut_workers_out_of_range_is_refused_before_any_stage(tmp_path):
    import pytest

    from pebbledem.config import InputError

    for bad in (0, 65, 1.5, True):
        with pytest.raises(InputError, match="cut_workers"):
            run_paper(tmp_path / "p", quick=True, progress=False, stages=["field"], cut_workers=bad)
    assert not (tmp_path / "p").exists(), "nothing was written"


def test_report_cutting_table_shows_the_share_of_records_on_the_rock(tmp_path):
    # The cutting table of the report, from two rocks' summaries through the
    # seed means of `cases`: the contact share is a column, mean ± spread.
    from pebbledem.cutting.cases import TABLE_KEYS, _seed_mean
    from pebbledem.paper import _report

    runs = [{k: 0.0 for k in TABLE_KEYS} | {"case": "T-1", "seed": s, "q_h": 0.0, "q_v": 0.0, "contact_fraction": c,
                                            "vcx_quartiles": [0, 0, 0, 0, 0], "vcy_quartiles": [0, 0, 0, 0, 0]}
            for s, c in ((1, 0.10), (2, 0.30))]
    row = _seed_mean(runs)
    assert row["contact_fraction"] == 0.2 and abs(row["contact_fraction_seed_std"] - 0.1414) < 1e-3
    _report(tmp_path, {"cutting": {"seeds": [1, 2], "table": [row], "representative": {"T-1": 2},
                                   "figures": ["T-1/seed-2/fig13_rock.png"]}}, [], quick=True)
    html = (tmp_path / "report.html").read_text()
    assert "cutter on the rock (share of records)" in html and "<td>0.2 ± 0.14</td>" in html
    assert "median severity: T-1 rock 2." in html and "T-1/seed-2/fig13_rock.png" in html, "the representative rock is named"


def test_compute_time_sums_the_cuts_own_walls_and_the_other_stages(tmp_path):
    # A run spread over several invocations: its time is each cut's own wall
    # time plus the other stages' of the same mode; the cutting stage's own
    # time (only its last invocation, and the cuts again) is not added.
    from pebbledem.paper import _report, compute_seconds

    for case, seed, wall in (("T-1", 1, 1800.0), ("T-4", 2, 2200.0)):
        d = tmp_path / "cutting" / case / f"seed-{seed}"
        d.mkdir(parents=True)
        (d / "summary.json").write_text(json.dumps({"wall_seconds": wall}))
    for st, mode, secs in (("cutting", "full", 50.0), ("ucs", "full", 900.0), ("study", "quick", 70.0)):
        (tmp_path / st).mkdir(exist_ok=True)
        (tmp_path / st / "stage.json").write_text(json.dumps({"mode": mode, "result": {"stage_seconds": secs}}))
    c = compute_seconds(tmp_path, "full")
    assert c == {"cuts": 2, "cut_wall_seconds": 4000.0, "stage_seconds": {"ucs": 900.0}, "total_seconds": 4900.0}
    _report(tmp_path, {"compute": c}, [], quick=False)
    assert "Compute: 1.36 h in all: 2 cuts 1.11 h" in (tmp_path / "report.html").read_text()


def test_claim_numbers_are_written_for_people():
    # Units and names, not summary keys in SI: a thrust difference in kN, a
    # depth in mm, a stick fraction without a sign.
    from pebbledem.paper.claims import describe

    e = {"mean": -252.0, "lo": -4790.0, "hi": 4080.0, "n": 5, "level": 0.9}
    got = describe({"claim": "T-4 has the smallest thrust fluctuation", "estimates": {"T-1 - T-4": e}})
    assert got == "T-1 − T-4 σ thrust: -0.252 [-4.79, +4.08] kN (90% intervals over 5 rocks)"
    d = {"mean": -1.37e-4, "lo": -2.57e-4, "hi": -1.77e-5, "n": 5, "level": 0.9}
    got = describe({"claim": "depth", "estimates": {"T-3 - T-2 mean_depth_m": d}})
    assert got.startswith("T-3 − T-2 depth: -0.137 [-0.257, -0.0177] mm")
    s = {"mean": 0.024, "lo": 0.0128, "hi": 0.035, "n": 5, "level": 0.9}
    got = describe({"claim": "every case shows stick-slip (v_cx = 0 moments)", "estimates": {"T-2": s}})
    assert got == "T-2 stick fraction: 0.024 [0.0128, 0.035] (90% intervals over 5 rocks)"


def test_the_banked_full_run_renders_a_report_that_links_its_figures(tmp_path):
    # The committed bank: summaries, stage records, paper.json and the figures
    # the stages list. Its report, rendered again, links every figure by a
    # path that exists; inlined, it carries the same figures as data.
    import html
    import re
    import shutil

    from pebbledem.paper import render_report

    bank = Path(__file__).resolve().parent.parent / "benches" / "results" / "paper-full"
    run = tmp_path / "paper-full"
    shutil.copytree(bank, run)
    page = render_report(run, inline=False).read_text()
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert len(srcs) == 14 and "missing figure" not in page and "data:image" not in page
    assert all((run / s).is_file() for s in srcs)
    assert page == (bank / "report.html").read_text()  # the committed report is this rendering
    verdicts = json.loads((run / "paper.json").read_text())["verdicts"]
    assert verdicts and all(html.escape(v["claim"]) in page for v in verdicts)
    inline = render_report(run).read_text()
    assert inline.count("data:image/png;base64,") == 14 and len(inline) > 10 * len(page)
    assert not list(bank.rglob("cut.h5"))  # series are regenerated, not tracked


def test_each_claim_is_judged_on_both_models_side_by_side(tmp_path, monkeypatch):
    # The cutting stages run T-1 … T-4 on their models; the verdicts carry
    # the model, and the report sets each claim's two verdicts side by side.
    import pebbledem.cutting as cutting
    from pebbledem.cutting import CutConfig
    from pebbledem.paper import CUT_STAGES, _report, _stage_cutting

    seen = {}

    def fake_run_cases(names, d, base, **kw):
        seen[CutConfig.from_dict(base, "t").model] = (names, kw["seeds"])
        return {"representative": {"T-1": 1, "T-4": 1}, "claims": [], "table": []}

    monkeypatch.setattr(cutting, "run_cases", fake_run_cases)
    for st, model in CUT_STAGES.items():
        _stage_cutting(tmp_path / st, True, model=model)
    assert seen == {"paper": (["T-1", "T-2", "T-3", "T-4"], [1, 2, 3, 4, 5]), "on-bottom": (["T-1", "T-2", "T-3", "T-4"], [1, 2, 3, 4, 5])}

    def claim(verdict, n):
        e = {"mean": 0.1, "lo": 0.05, "hi": 0.2, "n": n, "level": 0.9}
        return {"claim": "T-4 has the least stick-slip", "verdict": verdict, "rule_verdict": "reproduced", "rocks": n,
                "direction": "> 0", "estimates": {"T-1 - T-4": e}, "contact_fraction": {"T-1": 0.9, "T-4": 0.95}}

    ens = {"thrust_std_change_pct": {"mean": -20.0, "lo": -30.0, "hi": -10.0, "n": 5, "level": 0.9},
           "thrust_mean_change_pct": {"mean": -5.0, "lo": -8.0, "hi": -1.0, "n": 5, "level": 0.9},
           "mean_depth_m_change_pct": {"mean": -3.0, "lo": -6.0, "hi": -1.0, "n": 5, "level": 0.9}}
    res = {"cutting": {"claims": [claim("too few rocks", 3)], "null": {}},
           "on-bottom": {"claims": [claim("reproduced", 5)],
                         "null": {"rocks": 5, "permutations": 400, "claims": {"T-4 has the least stick-slip": {"decided": 0.27}}}},
           "field": {"models": {"paper": {"impact_vs_static": {}}, "on-bottom": {"impact_vs_static": ens}}}}
    v = _verdicts(res)
    got = {(x["claim"], x.get("model")): x for x in v}
    assert got[("T-4 has the least stick-slip", "paper")]["verdict"] == "too few rocks"
    both = got[("T-4 has the least stick-slip", "on-bottom")]
    assert both["verdict"] == "reproduced" and "decides this claim 27% of the time" in both["reason"]
    assert "Cutter on the rock: T-1 90%, T-4 95%" in both["reason"]
    field = got[("simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)", "on-bottom")]
    assert field["verdict"] == "reproduced" and "mean thrust -5% [-8, -1]" in field["ours"]
    rop = got[("simulation: impacts raise the rate of penetration (mean depth of cut) as the field's ROP", "on-bottom")]
    assert rop["verdict"] == "contradicted" and rop["paper"] == "+98.31% (field)"
    assert ("simulation: impacts reduce the WOB fluctuation at the bit as the field reduces σ(WOB)", "on-bottom") not in got
    _report(tmp_path, {}, v, quick=True)
    page = (tmp_path / "report.html").read_text()
    assert "Each claim on both models" in page and "<th>paper model</th><th>on-bottom model</th>" in page
    assert "<td class='too-few-rocks'><b>too few rocks</b>" in page and "<td class='reproduced'><b>reproduced</b>" in page
