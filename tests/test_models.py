"""The two named cutting models: what each sets, that a run's summary and an
ensemble's table record which one it ran, and that a model beside a flag
that contradicts it is refused before any work."""

import json

import pytest

import pebbledem as pd
from pebbledem import cli
from pebbledem.cutting import LINE_LOADS, MODELS, CutConfig, apply_model, load_case, run_cases
from pebbledem.sweep import validate_sweep

SMALL = dict(rock_width=0.03, rock_height=0.012, cut_length=0.008, gravel=0.3, threads=1, mass_scaling=100.0)


def test_each_model_sets_what_holds_the_cutter_down():
    assert CutConfig().model == "paper"  # the defaults are the paper's model
    on = CutConfig.from_dict(apply_model({"thickness": 0.25}, "on-bottom"), "test")
    assert (on.axial, on.cutters, on.wear_flat) == ("hookload", 1, 0.0)
    assert on.f_wob == pytest.approx(0.25 * LINE_LOADS["argued"], rel=1e-15) and on.model == "on-bottom"
    paper = CutConfig.from_dict(apply_model({}, "paper"), "test")
    assert paper.to_dict() == CutConfig().to_dict()
    # Off either model's settings: custom (the feed rate and the stage's
    # parameters are neither's).
    assert CutConfig(axial="feed", feed_rate=1e-3).model == "custom"
    assert CutConfig(cutters=2).model == "custom" and CutConfig(wear_flat=5e-4).model == "custom"
    assert CutConfig.from_dict(apply_model({"k_axial": 1e6}, "on-bottom"), "test").model == "on-bottom"
    assert set(MODELS) == {"paper", "on-bottom"}


def test_a_model_beside_a_setting_it_owns_is_refused_unless_they_agree():
    with pytest.raises(pd.InputError, match=r"`axial` = 'constant' beside `model` = 'on-bottom'"):
        apply_model({"axial": "constant"}, "on-bottom")
    with pytest.raises(pd.InputError, match="`f_wob`"):
        apply_model({"f_wob": 100.0}, "paper")
    with pytest.raises(pd.InputError, match="`model` = 'drilling': one of paper, on-bottom"):
        apply_model({}, "drilling")
    # The same value given twice is no conflict.
    assert apply_model({"axial": "hookload", "f_wob": LINE_LOADS["argued"]}, "on-bottom")["axial"] == "hookload"


def test_case_and_sweep_files_name_a_model(tmp_path):
    case = tmp_path / "deep.toml"
    case.write_text('model = "on-bottom"\nq_h = 0.4\n')
    d = load_case(str(case))
    assert CutConfig.from_dict({k: v for k, v in d.items() if k != "name"}, "t").model == "on-bottom"
    case.write_text('model = "on-bottom"\naxial = "constant"\n')
    with pytest.raises(pd.InputError, match="`axial`"):
        load_case(str(case))
    s = validate_sweep({"kind": "cut", "base": SMALL | {"model": "on-bottom"}, "grid": {"q_h": [0.0, 0.4]}})
    assert all(CutConfig.from_dict(c["params"], "t").model == "on-bottom" for c in s["cases"])
    with pytest.raises(pd.InputError, match="may not vary them"):
        validate_sweep({"kind": "cut", "base": SMALL | {"model": "on-bottom"}, "grid": {"axial": ["constant"]}})


def test_the_cli_refuses_a_model_beside_a_contradicting_flag_before_work(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["cut", "--quick", "--model", "on-bottom", "--line-load", "paper", "--out", str(out)]) == 2
    assert "`model` = 'on-bottom'" in capsys.readouterr().err and not out.exists()
    assert cli.main(["cases", "--quick", "--model", "paper", "--axial", "hookload", "--out", str(out)]) == 2
    assert "`axial`" in capsys.readouterr().err and not out.exists()
    with pytest.raises(SystemExit):
        cli._parser().parse_args(["cases", "--model", "bottom", "--out", "x"])


def test_summaries_and_the_ensemble_record_their_model(tmp_path):
    r = run_cases(["T-1"], tmp_path / "on", apply_model(dict(SMALL), "on-bottom"), progress=False, seeds=[2])
    s = json.loads((tmp_path / "on" / "T-1" / "summary.json").read_text())
    assert s["model"] == "on-bottom" and s["axial"] == "hookload" and s["line_load_reading"] == "argued"
    assert r["model"] == "on-bottom" and r["table"][0]["model"] == "on-bottom"
    # A summary written before the models were named: read off its inputs.
    from pebbledem.cutting.cases import model_of

    assert model_of({k: v for k, v in s.items() if k != "model"}) == "on-bottom"
    assert model_of({"config": CutConfig().to_dict() | {"retired_field": 1}}) == "paper"


def test_a_stored_cut_on_a_material_recalibrated_since_is_not_reused(tmp_path):
    # The summary records the materials' values; a run whose matrix, named
    # alike, had other values is refused by name, not reused.
    from pebbledem.cutting.cases import _reuse, _stored

    cfg = CutConfig(**SMALL, seed=2)
    stored = {"config": _stored(cfg), "materials": json.loads(json.dumps(cfg.materials()))}
    (tmp_path / "summary.json").write_text(json.dumps(stored))
    assert _reuse(tmp_path, cfg)["materials"] == stored["materials"]
    stored["materials"]["matrix"]["pb_ten"] *= 1.05
    (tmp_path / "summary.json").write_text(json.dumps(stored))
    with pytest.raises(pd.InputError, match=r"another matrix `sandstone-tough` \(pb_ten differ"):
        _reuse(tmp_path, cfg)
    del stored["materials"]  # stored before the values were recorded: taken by the names
    (tmp_path / "summary.json").write_text(json.dumps(stored))
    assert _reuse(tmp_path, cfg)["config"] == stored["config"]
