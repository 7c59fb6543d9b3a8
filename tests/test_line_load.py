"""The named line loads: `argued` is what the banked scratch validation
gives at 1 mm (F_n/t = ζ ε d on the cut's rock), `--line-load` sets the
weight on bit from it, and bad or conflicting inputs are refused before
any work."""

import json
import sys
from pathlib import Path

import pytest

from pebbledem import cli
from pebbledem.cutting import LINE_LOADS, CutConfig

ROOT = Path(__file__).resolve().parents[1]


def test_the_argued_line_load_is_the_scratch_validations_force_at_1_mm():
    sys.path.insert(0, str(ROOT / "benches" / "studies"))
    try:
        from line_load import ROWS, argued_line_load
    finally:
        sys.path.pop(0)
    rows = [json.loads(line) for line in ROWS.read_text().splitlines() if line.strip()]
    arg = argued_line_load(rows)
    assert len(arg["per_rock"]) == 3
    # Shipped to two figures: within 0.5% of the derivation.
    assert LINE_LOADS["argued"] == pytest.approx(arg["line_load_n_per_m"], rel=5e-3)
    # W = ζ ε d rock by rock, to the interpolation's consistency (10%: ζ and ε
    # are interpolated linearly, F_n in log–log).
    for v in arg["per_rock"].values():
        assert v["line_load_n_per_m"] == pytest.approx(v["zeta"] * v["specific_energy_pa"] * 1e-3, rel=0.1)
    assert LINE_LOADS["paper"] == CutConfig.default("f_wob") / CutConfig.default("thickness")


def test_the_reading_is_named_in_the_config():
    assert CutConfig().line_load_reading == "paper"
    assert CutConfig(f_wob=LINE_LOADS["argued"] * 0.5, thickness=0.5).line_load_reading == "argued"
    assert CutConfig(f_wob=3000.0).line_load_reading == "custom"


def test_line_load_sets_the_weight_on_bit_from_the_thickness():
    a = cli._parser().parse_args(["cut", "--line-load", "argued", "--thickness", "0.25", "--out", "x"])
    fields = {"thickness": 0.25}
    cli._apply_line_load(a, fields)
    assert fields["f_wob"] == pytest.approx(0.25 * LINE_LOADS["argued"], rel=1e-15)
    a = cli._parser().parse_args(["cases", "--line-load", "5000", "--out", "x"])
    fields = {}
    cli._apply_line_load(a, fields)
    assert fields["f_wob"] == 5000.0 * CutConfig.default("thickness")


@pytest.mark.parametrize("value", ["heavy", "-1", "nan", "0"])
def test_a_bad_line_load_is_refused_by_the_parser(value, capsys):
    with pytest.raises(SystemExit):
        cli._parser().parse_args(["cut", "--line-load", value, "--out", "x"])
    assert "line-load" in capsys.readouterr().err


def test_line_load_beside_wob_is_refused_before_work(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["cut", "--quick", "--line-load", "argued", "--wob", "100", "--out", str(out)]) == 2
    assert "line_load" in capsys.readouterr().err and not out.exists()
