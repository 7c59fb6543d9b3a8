"""Field logs: exact reductions of logs built here, dirty LAS/CSV, Table 6."""

import json
import subprocess
import sys

import lasio
import numpy as np
import pytest

import pebbledem as pd
from pebbledem import field as fd

KLBF = 4448.2216152605
FT = 0.3048


def make_log(n_per=400, seed=0):
    """Three sections with known WOB/ROP statistics (SI)."""
    rng = np.random.default_rng(seed)
    depth = np.linspace(1000.0, 1300.0, 3 * n_per, endpoint=False) + 50.0 / n_per  # midpoints: no row on a boundary
    wob = np.empty_like(depth)
    rop = np.empty_like(depth)
    for k, (w, s, r) in enumerate([(120e3, 20e3, 1.8), (50e3, 10e3, 2.3), (49e3, 9e3, 3.5)]):
        sl = slice(k * n_per, (k + 1) * n_per)
        wob[sl] = w + s * rng.standard_normal(n_per)
        rop[sl] = (r + 0.2 * rng.standard_normal(n_per)) / 3600
    return depth, wob, rop


SECTIONS = [fd.Section("a", 1000.0, 1100.0), fd.Section("b", 1100.0, 1200.0), fd.Section("c", 1200.0, 1300.0)]


def expected(depth, wob, rop, lo, hi, last=False):
    m = (depth >= lo) & ((depth < hi) | (last & (depth <= hi)))
    w, r = wob[m], rop[m]
    w, r = w[np.isfinite(w)], r[np.isfinite(r)]
    return m.sum(), w.mean() / 1e3, w.std(ddof=1) / 1e3, r.mean() * 3600


def write_las(path, depth_ft, wob_klbf, rop_fph, extra=None, null=-999.25):
    las = lasio.LASFile()
    las.well["NULL"].value = null
    las.append_curve("DEPT", depth_ft, unit="ft")
    las.append_curve("SWOB", wob_klbf, unit="klbf")
    las.append_curve("ROPA", rop_fph, unit="ft/h")
    for name, (vals, unit) in (extra or {}).items():
        las.append_curve(name, vals, unit=unit)
    with open(path, "w") as fh:
        las.write(fh, version=2.0)


def test_las_in_field_units_reduces_exactly(tmp_path):
    depth, wob, rop = make_log()
    wob[::37] = np.nan  # nulls in the file
    p = tmp_path / "log.las"
    w = np.where(np.isfinite(wob), wob / KLBF, -999.25)
    write_las(p, depth / FT, w, rop * 3600 / FT, extra={"TQA": (np.full_like(depth, 10.0), "kN.m"), "RPM": (np.full_like(depth, 60.0), "rpm")})
    log = fd.read_las(p)
    assert log.mnemonics["wob"] == "SWOB" and log.units_in["rop"] == "ft/h"
    rows = fd.reduce_sections(log, SECTIONS, baseline="a")
    # What the file holds (LAS text keeps a few decimals), read independently.
    raw = lasio.read(str(p))
    fd_depth = raw["DEPT"] * FT
    fw = np.where(raw["SWOB"] == -999.25, np.nan, raw["SWOB"]) * KLBF
    fr = raw["ROPA"] * FT / 3600
    for s, r in zip(SECTIONS, rows):
        n, wm, ws, rm = expected(fd_depth, fw, fr, s.top, s.base, last=s.name == "c")
        assert r["samples"] == n
        # Exact reduction of the file's values ...
        assert r["wob_mean_kn"] == pytest.approx(wm, rel=1e-12)
        assert r["wob_std_kn"] == pytest.approx(ws, rel=1e-12)
        assert r["rop_mean_m_per_h"] == pytest.approx(rm, rel=1e-12)
        assert r["wob_cv"] == pytest.approx(ws / wm, rel=1e-12)
        # ... which are the generated statistics to the file's precision.
        n0, wm0, ws0, rm0 = expected(depth, wob, rop, s.top, s.base, last=s.name == "c")
        assert n == n0 and wm == pytest.approx(wm0, rel=1e-6) and rm == pytest.approx(rm0, rel=1e-5)
        assert r["torque_mean_kn_m"] == pytest.approx(10.0) and r["rpm_mean_rpm"] == pytest.approx(60.0)
        assert r["drilling_hours"] == pytest.approx(100.0 / rm, rel=1e-7)
    assert rows[0]["rop_enhancement_pct"] == 0.0
    assert rows[2]["rop_enhancement_pct"] == pytest.approx(100 * (rows[2]["rop_mean_m_per_h"] / rows[0]["rop_mean_m_per_h"] - 1))
    for r in rows:
        assert all(v == v for v in r.values() if isinstance(v, float)), "no NaN in a result"


def test_csv_with_units_unsorted_repeated_and_gaps(tmp_path):
    depth, wob, rop = make_log(100)
    order = np.random.default_rng(1).permutation(len(depth))
    lines = ["DEPTH (m),WOB [kN],ROP (m/h)"]
    for k in order:
        lines.append(f"{float(depth[k])!r},{float(wob[k] / 1e3)!r},{float(rop[k] * 3600)!r}")
    lines.append(f"{float(depth[5])!r},{float(wob[5] / 1e3)!r},{float(rop[5] * 3600)!r}")  # a repeated depth
    lines.append(f"{float(depth[7])!r},,{float(rop[7] * 3600)!r}")  # a gap in WOB
    p = tmp_path / "log.csv"
    p.write_text("\n".join(lines) + "\n")
    log = fd.read_csv(p)
    assert any("sorted" in w for w in log.warnings) and any("repeated" in w for w in log.warnings)
    assert (np.diff(log.depth) >= 0).all()
    rows = fd.reduce_sections(log, SECTIONS)
    d2 = np.concatenate([depth, [depth[5], depth[7]]])
    w2 = np.concatenate([wob, [wob[5], np.nan]])
    r2 = np.concatenate([rop, [rop[5], rop[7]]])
    n, wm, ws, rm = expected(d2, w2, r2, 1000.0, 1100.0)
    assert rows[0]["samples"] == n and rows[0]["samples_wob"] == n - 1
    assert rows[0]["wob_mean_kn"] == pytest.approx(wm, rel=1e-12)
    assert rows[0]["wob_std_kn"] == pytest.approx(ws, rel=1e-12)
    assert rows[0]["rop_mean_m_per_h"] == pytest.approx(rm, rel=1e-12)


def test_decreasing_depths_are_reversed(tmp_path):
    p = tmp_path / "log.csv"
    p.write_text("DEPT,WOB,ROP\nm,tf,m/h\n12,2,1\n11,4,3\n10,6,5\n")
    log = fd.read_csv(p)
    assert list(log.depth) == [10.0, 11.0, 12.0] and not log.warnings
    assert log.curves["wob"][0] == pytest.approx(6 * 9806.65)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("DEPT,WOB,ROP\nm,furlongs,m/h\n1,2,3\n2,3,4\n", "unit 'furlongs'"),
        ("DEPT,WOB\nm,kN\n1,2\n2,3\n", "no rop curve"),
        ("DEPT,ROP\nm,m/h\n1,2\n2,3\n", "no wob curve"),
        ("DEPT,WOB,ROP\nm,kN,m/h\n1,x,3\n", "'x' is not a number"),
        ("DEPT,WOB,ROP\nm,kN,m/h\n1,2\n", "has 2 fields"),
    ],
)
def test_bad_logs_name_the_curve_or_row(tmp_path, text, needle):
    p = tmp_path / "log.csv"
    p.write_text(text)
    with pytest.raises(pd.InputError, match=needle.replace("(", r"\(")):
        fd.read_csv(p)


def test_unknown_las_unit_and_broken_las(tmp_path):
    depth, wob, rop = make_log(10)
    las = lasio.LASFile()
    las.append_curve("DEPT", depth, unit="m")
    las.append_curve("WOB", wob, unit="stone")
    las.append_curve("ROP", rop, unit="m/h")
    p = tmp_path / "u.las"
    with open(p, "w") as fh:
        las.write(fh)
    with pytest.raises(pd.InputError, match="curve `WOB`.*'stone'"):
        fd.read_las(p)
    q = tmp_path / "broken.las"
    q.write_bytes(b"~V\nthis is not a las file\x00\x01")
    with pytest.raises(pd.InputError):
        fd.read_las(q)


def test_bad_sections(tmp_path):
    depth, wob, rop = make_log(50)
    log = fd.Log(depth, {"wob": wob, "rop": rop}, "synthetic")
    with pytest.raises(pd.InputError, match="outside"):
        fd.reduce_sections(log, [fd.Section("x", 900.0, 1000.0)])
    with pytest.raises(pd.InputError, match="overlap"):
        fd.reduce_sections(log, [fd.Section("x", 1000.0, 1150.0), fd.Section("y", 1100.0, 1200.0)])
    with pytest.raises(pd.InputError, match="holds no log row"):
        fd.reduce_sections(log, [fd.Section("x", 1001.5, 1002.5)])
    with pytest.raises(pd.InputError, match="baseline `z`"):
        fd.reduce_sections(log, SECTIONS, baseline="z")
    nan_log = fd.Log(depth, {"wob": np.full_like(wob, np.nan), "rop": rop}, "synthetic")
    with pytest.raises(pd.InputError, match="section `a`: no valid WOB"):
        fd.reduce_sections(nan_log, SECTIONS)


def test_sections_from_toml_and_csv(tmp_path):
    t = tmp_path / "s.toml"
    t.write_text('depth_unit = "ft"\n[[section]]\nname = "a"\ntop = 1000\nbase = 2000\nmethod = "conventional"\n')
    s = fd.load_sections(t)
    assert s[0].top == pytest.approx(304.8) and s[0].method == "conventional"
    c = tmp_path / "s.csv"
    c.write_text("name,top_m,base_m,method\na,1,2,x\n")
    assert fd.load_sections(c)[0].base == 2.0
    assert fd.parse_section("b:1:2").name == "b"


def test_table6_reductions_are_computed():
    rows = fd.reference_table()
    red = fd.reductions(rows, "composite-impactor", "conventional")
    assert red["wob_mean_pct"] == pytest.approx(-57.13, abs=0.01)
    assert red["wob_std_pct"] == pytest.approx(-57.29, abs=0.01)
    assert red["rop_mean_pct"] == pytest.approx(98.31, abs=0.01)
    assert fd.reductions(rows, "composite-impactor", "turbine")["rop_mean_pct"] == pytest.approx(56.0, abs=0.01)
    by = {r["name"]: r for r in rows}
    assert by["turbine"]["rop_enhancement_pct"] == pytest.approx(27.12, abs=0.01)
    assert by["composite-impactor"]["length_m"] == 362.0
    assert by["composite-impactor"]["drilling_hours"] == pytest.approx(103.13, abs=0.01)
    assert by["conventional"]["wob_cv"] == pytest.approx(0.199, abs=0.001)
    assert by["composite-impactor"]["wob_cv"] == pytest.approx(0.199, abs=0.001)


def test_cli_field_reference_and_log(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "field", "--out", str(tmp_path / "ref")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["reductions"][0]["wob_mean_pct"] == pytest.approx(-57.13, abs=0.01)
    assert (tmp_path / "ref" / "field.png").exists() and (tmp_path / "ref" / "sections.csv").exists()
    depth, wob, rop = make_log(50)
    p = tmp_path / "log.las"
    write_las(p, depth / FT, wob / KLBF, rop * 3600 / FT)
    r = subprocess.run(
        [sys.executable, "-m", "pebbledem.cli", "field", str(p), "--section", "a:1000:1100", "--section", "c:1200:1300",
         "--baseline", "a", "--out", str(tmp_path / "log")],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr
    rows = json.loads((tmp_path / "log" / "sections.json").read_text())["sections"]
    for k in ("name", "top_m", "base_m", "samples", "wob_mean_kn", "wob_std_kn", "wob_cv", "rop_mean_m_per_h", "rop_enhancement_pct"):
        assert k in rows[0]
    header = (tmp_path / "log" / "sections.csv").read_text().splitlines()[0]
    assert header.startswith("name,method,top_m,base_m")
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "field", str(p), "--section", "a:0:10", "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert r.returncode == 2 and "outside" in r.stderr


def test_compare_sets_field_beside_simulation(tmp_path):
    (tmp_path / "t1").mkdir()
    (tmp_path / "t4").mkdir()
    (tmp_path / "t1" / "summary.json").write_text(json.dumps({"thrust_mean": 100.0, "thrust_std": 40.0, "vcx_std": 0.5, "stick_slip_severity": 1.0, "mse_pa": 50e6, "mean_depth_m": 1e-3}))
    (tmp_path / "t4" / "summary.json").write_text(json.dumps({"thrust_mean": 80.0, "thrust_std": 20.0, "vcx_std": 0.25, "stick_slip_severity": 0.5, "mse_pa": 40e6, "mean_depth_m": 1.2e-3}))
    r = subprocess.run(
        [sys.executable, "-m", "pebbledem.cli", "compare", "--static", str(tmp_path / "t1"), "--impact", str(tmp_path / "t4"), "--out", str(tmp_path / "c")],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr
    rows = {row["quantity"]: row for row in json.loads(r.stdout)["rows"]}
    assert rows["std WOB / std thrust"]["field_pct"] == pytest.approx(-57.29, abs=0.01)
    assert rows["std WOB / std thrust"]["simulated_pct"] == pytest.approx(-50.0)
    assert rows["CV of WOB / CV of thrust"]["simulated_pct"] == pytest.approx(100 * ((20 / 80) / (40 / 100) - 1))
    assert rows["MSE"]["simulated_pct"] == pytest.approx(-20.0)


@pytest.fixture(scope="module")
def lasio_examples(tmp_path_factory):
    """lasio's example LAS files, from its source distribution (see the Makefile)."""
    import os
    import tarfile

    sdist = os.environ.get("PEBBLEDEM_LASIO_SDIST")
    if not sdist:
        pytest.skip("PEBBLEDEM_LASIO_SDIST not set (make pytest sets it)")
    d = tmp_path_factory.mktemp("lasio")
    with tarfile.open(sdist) as t:
        members = [m for m in t.getmembers() if "/tests/examples/" in m.name and m.name.lower().endswith(".las")]
        assert members, f"{sdist} holds no example LAS files"
        t.extractall(d, members=members, filter="data")
    return next(d.glob("lasio-*")) / "tests" / "examples"


def test_real_las_with_rop_only(lasio_examples):
    # issue83.las: depth in F(eet), ROP in Ft/Hr, no WOB curve.
    p = lasio_examples / "issue83.las"
    with pytest.raises(pd.InputError, match="no wob curve"):
        fd.read_las(p)
    log = fd.read_las(p, required=("rop",))
    assert log.units_in["depth"] == "F" and log.units_in["rop"] == "Ft/Hr"
    raw = lasio.read(str(p))
    np.testing.assert_allclose(np.sort(log.depth), np.sort(raw["DEPTH"] * FT))


def test_real_las3_drilling_file_names_the_missing_curve(lasio_examples):
    # sample_3.0.las keeps WOB in a ~Drilling_Data section, which lasio does not read.
    with pytest.raises(pd.InputError, match="no wob curve"):
        fd.read_las(lasio_examples / "3.0" / "sample_3.0.las")


def test_every_real_example_gives_a_log_or_a_clear_error(lasio_examples):
    n = 0
    for p in sorted(lasio_examples.rglob("*.las")):
        n += 1
        try:
            fd.read_las(p, required=())
        except pd.InputError as e:
            assert str(p.name) in str(e) or "curve" in str(e) or "LAS" in str(e)
    assert n > 50
