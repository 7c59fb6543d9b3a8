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
    """(rows, WOB mean, WOB σ in kN, section ROP in m/h, mean of the ROP samples in m/h) for
    rows on equal depth steps, each the middle of its step: the section's ROP is its footage
    over its drilling time, Σh / Σ(h/ROP_i), the harmonic mean of the ROP samples."""
    m = (depth >= lo) & ((depth < hi) | (last & (depth <= hi)))
    w, r = wob[m], rop[m]
    w, r = w[np.isfinite(w)], r[np.isfinite(r)]
    return m.sum(), w.mean() / 1e3, w.std(ddof=1) / 1e3, len(r) / np.sum(1 / r) * 3600, r.mean() * 3600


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
    write_las(p, depth / FT, w, rop * 3600 / FT, extra={"TQA": (np.full_like(depth, 10.0), "kN.m"), "RPM": (np.full_like(depth, 60.0), "rpm"),
                                                        "HKLD": (np.full_like(depth, 200.0), "klbf")})
    log = fd.read_las(p)
    assert log.mnemonics["wob"] == "SWOB" and log.units_in["rop"] == "ft/h"
    rows = fd.reduce_sections(log, SECTIONS, baseline="a")
    # What the file holds (LAS text keeps a few decimals), read independently.
    raw = lasio.read(str(p))
    fd_depth = raw["DEPT"] * FT
    fw = np.where(raw["SWOB"] == -999.25, np.nan, raw["SWOB"]) * KLBF
    fr = raw["ROPA"] * FT / 3600
    for s, r in zip(SECTIONS, rows):
        n, wm, ws, rm, ra = expected(fd_depth, fw, fr, s.top, s.base, last=s.name == "c")
        assert r["samples"] == n
        # Exact reduction of the file's values ...
        assert r["wob_mean_kn"] == pytest.approx(wm, rel=1e-12)
        assert r["wob_std_kn"] == pytest.approx(ws, rel=1e-12)
        # LAS keeps a few decimals of depth, so the cells are equal to ~1e-7.
        assert r["rop_mean_m_per_h"] == pytest.approx(rm, rel=1e-6)
        assert r["rop_sample_mean_m_per_h"] == pytest.approx(ra, rel=1e-12)
        assert r["wob_cv"] == pytest.approx(ws / wm, rel=1e-12)
        # ... which are the generated statistics to the file's precision.
        n0, wm0, ws0, rm0, _ = expected(depth, wob, rop, s.top, s.base, last=s.name == "c")
        assert n == n0 and wm == pytest.approx(wm0, rel=1e-6) and rm == pytest.approx(rm0, rel=1e-5)
        assert r["torque_mean_kn_m"] == pytest.approx(10.0) and r["rpm_mean_rpm"] == pytest.approx(60.0)
        assert r["hookload_mean_kn"] == pytest.approx(200.0 * KLBF / 1e3)
        assert r["drilling_hours"] == pytest.approx(100.0 / rm, rel=1e-6)
        assert r["footage_m"] == pytest.approx(100.0, rel=1e-6)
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
    n, wm, ws, _, ra = expected(d2, w2, r2, 1000.0, 1100.0)
    assert rows[0]["samples"] == n and rows[0]["samples_wob"] == n - 1
    assert rows[0]["wob_mean_kn"] == pytest.approx(wm, rel=1e-12)
    assert rows[0]["wob_std_kn"] == pytest.approx(ws, rel=1e-12)
    assert rows[0]["rop_sample_mean_m_per_h"] == pytest.approx(ra, rel=1e-12)
    # A repeated depth shares its cell with the first row of that depth (same ROP): the
    # section's ROP is the harmonic mean over the distinct rows.
    _, _, _, rm, _ = expected(depth, wob, rop, 1000.0, 1100.0)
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
    # Sections without a log: refused by name before anything is written (they
    # used to be ignored silently, and Table 6 written instead).
    r = subprocess.run([sys.executable, "-m", "pebbledem.cli", "field", "--section", "a:0:10", "--out", str(tmp_path / "nolog")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "`--section a:0:10`" in r.stderr and "need a LOG" in r.stderr, r.stderr
    assert not (tmp_path / "nolog").exists()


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
    assert rows["MSE"]["field_pct"] is None  # Table 6 has no torque: no field MSE
    # Sections with MSE: the field's change is set beside the simulated one.
    field_rows = [{"name": "a", "wob_mean_kn": 100.0, "wob_std_kn": 20.0, "wob_cv": 0.2, "rop_mean_m_per_h": 2.0, "mse_mpa": 300.0},
                  {"name": "b", "wob_mean_kn": 50.0, "wob_std_kn": 8.0, "wob_cv": 0.16, "rop_mean_m_per_h": 4.0, "mse_mpa": 150.0}]
    static = json.loads((tmp_path / "t1" / "summary.json").read_text())
    impact = json.loads((tmp_path / "t4" / "summary.json").read_text())
    mse = next(r for r in fd.compare(field_rows, "b", "a", static, impact) if r["quantity"] == "MSE")
    assert mse["field_pct"] == pytest.approx(-50.0) and mse["field_mpa"] == {"b": 150.0, "a": 300.0}
    assert mse["simulated_mpa"] == {"impact": pytest.approx(40.0), "static": pytest.approx(50.0)}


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


@pytest.mark.parametrize("name", ["sample_3.0.las", "sample_3.0_tab_dlm.las", "las-30a-revised-2010.las"])
def test_real_las3_drilling_data_is_read(lasio_examples, name):
    # lasio's LAS 3.0 examples keep WOB and ROP in ~Drilling_Data (comma or tab
    # delimited), which lasio defines but does not read: the rows are read here.
    p = lasio_examples / "3.0" / name
    assert fd.las_data_sections(p)[:2] == ["Log", "Drilling"]
    log = fd.read_las(p)
    assert log.section == "Drilling" and log.index == "depth"
    np.testing.assert_allclose(log.depth, np.array([322.02, 323.05]) * FT)
    np.testing.assert_allclose(log.curves["rop"], np.array([24.0, 37.5]) * FT / 3600)
    np.testing.assert_allclose(log.curves["wob"], np.array([3.0, 2.0]) * 4448.2216152605)
    np.testing.assert_allclose(log.curves["rpm"], np.array([59.0, 69.0]) * 2 * np.pi / 60)
    assert any("AMPS" in w for w in log.warnings), "torque in amps cannot be converted: left out, said"
    # Section = the two rows' cells: footage over time is the harmonic mean of the two ROPs.
    top, base = 322.02 - 0.515, 323.05 + 0.515
    r = fd.reduce_sections(log, [fd.Section("d", top * FT, base * FT)])[0]
    assert r["rop_mean_m_per_h"] == pytest.approx(2 / (1 / 24.0 + 1 / 37.5) * FT, rel=1e-9)
    assert r["rop_sample_mean_m_per_h"] == pytest.approx((24.0 + 37.5) / 2 * FT, rel=1e-9)
    with pytest.raises(pd.InputError, match="las_section.*Core"):
        fd.read_las(p, section="Nope")
    # The log section chosen by name: it has no drilling curves.
    with pytest.raises(pd.InputError, match="no wob curve"):
        fd.read_las(p, section="Log")


def test_every_real_example_gives_a_log_or_a_clear_error(lasio_examples):
    n = 0
    for p in sorted(lasio_examples.rglob("*.las")):
        n += 1
        try:
            fd.read_las(p, required=())
        except pd.InputError as e:
            assert str(p.name) in str(e) or "curve" in str(e) or "LAS" in str(e)
    assert n > 50


# --- footage over time, time-indexed logs, MSE, rolling statistics, LAS 3 (issue 17) ---


def write_csv_log(path, header, cols):
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row) for row in zip(*cols)]
    path.write_text("\n".join(lines) + "\n")


def test_rop_is_footage_over_time_not_the_mean_of_samples(tmp_path):
    # Equal depth steps drilled alternately at 1 and 3 m/h: 2 m of each pair take 1 + 1/3 h,
    # so 1.5 m/h, not the 2 m/h of the sample mean; invalid ROP rows drill nothing we can time.
    depth = 1000.5 + np.arange(20.0)
    rop = np.where(np.arange(20) % 2 == 0, 1.0, 3.0)
    rop[[4, 5]] = [np.nan, 0.0]  # one null, one zero: both excluded and counted (one of each speed)
    p = tmp_path / "alt.csv"
    write_csv_log(p, ["DEPT (m)", "WOB (kN)", "ROP (m/h)"], [depth, np.full(20, 100.0), rop])
    r = fd.reduce_sections(fd.read_csv(p), [fd.Section("s", 1000.0, 1020.0)])[0]
    assert r["rop_invalid_rows"] == 2 and r["footage_m"] == pytest.approx(18.0)
    assert r["drilling_hours"] == pytest.approx(9 * 1.0 + 9 / 3.0)
    assert r["rop_mean_m_per_h"] == pytest.approx(18.0 / 12.0)
    # The sample mean is the old statistic: every finite sample, the zero included.
    assert r["rop_sample_mean_m_per_h"] == pytest.approx(np.mean(rop[np.isfinite(rop)]))
    # Unequal steps: each row stands for the cell between the midpoints to its neighbours.
    depth = np.array([0.0, 1.0, 3.0, 4.0])
    rop = np.array([2.0, 4.0, 1.0, 2.0])
    p = tmp_path / "uneq.csv"
    write_csv_log(p, ["DEPT (m)", "WOB (kN)", "ROP (m/h)"], [depth, np.full(4, 50.0), rop])
    r = fd.reduce_sections(fd.read_csv(p), [fd.Section("s", -0.5, 4.5)])[0]
    cells = np.array([1.0, 1.5, 1.5, 1.0])
    assert r["footage_m"] == pytest.approx(5.0)
    assert r["drilling_hours"] == pytest.approx(np.sum(cells / rop))
    assert r["rop_mean_m_per_h"] == pytest.approx(5.0 / np.sum(cells / rop))


def time_log(n_on=600, n_off=200, dt=10.0, r_mph=6.0, wob_kn=80.0, rpm=120.0, tq_knm=12.0):
    """On bottom for n_on samples at r_mph, pulled 5 m off bottom (WOB 0) for n_off, then on
    bottom again for n_on: hole depth grows only on bottom (SI: s, m, N, rad/s, N·m)."""
    n = 2 * n_on + n_off
    t = np.arange(n) * dt
    on = np.r_[np.ones(n_on, bool), np.zeros(n_off, bool), np.ones(n_on, bool)]
    step = np.where(on, r_mph / 3600 * dt, 0.0)
    hole = 2000.0 + np.concatenate([[0.0], np.cumsum(step[:-1])])
    bit = np.where(on, hole, hole - 5.0)
    wob = np.where(on, wob_kn * 1e3, 0.0)
    return t, bit, hole, wob, np.full(n, rpm * 2 * np.pi / 60), np.full(n, tq_knm * 1e3), on


def test_time_log_on_bottom_rop_hours_and_mse(tmp_path):
    t, bit, hole, wob, om, tq, on = time_log()
    # Field units: minutes, feet, klbf, ft.lbf, rpm.
    p = tmp_path / "time.csv"
    write_csv_log(p, ["TIME (min)", "BDEP (ft)", "HDEP (ft)", "WOB (klbf)", "RPM (rpm)", "TQ (ft.lbf)"],
                  [t / 60, bit / FT, hole / FT, wob / KLBF, om * 60 / (2 * np.pi), tq / 1.3558179483314])
    log = fd.read_log(p)
    assert log.index == "time" and log.mnemonics["hole_depth"] == "HDEP"
    np.testing.assert_allclose(log.time, t, rtol=1e-12)
    d_in = 8.5
    top, base = float(hole[0]), float(hole[-1])
    r = fd.reduce_sections(log, [fd.Section("s", top, base)], bit_diameter=d_in * 0.0254)[0]
    # The last sample's interval is not drilled; everything on bottom drilled at 6 m/h.
    on_time = (on[:-1].sum()) * 10.0 / 3600
    assert r["drilling_hours"] == pytest.approx(on_time, rel=1e-9)
    assert r["rop_mean_m_per_h"] == pytest.approx(6.0, rel=1e-9)
    assert r["footage_m"] == pytest.approx(base - top, rel=1e-9)
    assert r["off_bottom_rows"] == 200 and r["on_bottom_rows"] == 1200
    assert r["off_bottom_hours"] == pytest.approx(200 * 10.0 / 3600)
    assert r["wob_mean_kn"] == pytest.approx(80.0) and r["wob_std_kn"] == pytest.approx(0.0, abs=1e-9)
    # Teale: MSE = WOB/A + 2πN·T/(A·ROP), N in rev/s.
    a = np.pi * (d_in * 0.0254) ** 2 / 4
    wob_part = 80e3 / a
    rot_part = 2 * np.pi * (120 / 60) * 12e3 / (a * 6.0 / 3600)
    assert r["mse_wob_mpa"] == pytest.approx(wob_part / 1e6, rel=1e-9)
    assert r["mse_rotary_mpa"] == pytest.approx(rot_part / 1e6, rel=1e-9)
    assert r["mse_mpa"] == pytest.approx((wob_part + rot_part) / 1e6, rel=1e-9)


def test_mse_of_a_depth_log_is_teales(tmp_path):
    depth = 500.5 + np.arange(50.0)
    p = tmp_path / "d.csv"
    write_csv_log(p, ["DEPT (m)", "WOB (kN)", "ROP (m/h)", "TQA (kN.m)", "RPM (rpm)"],
                  [depth, np.full(50, 100.0), np.full(50, 4.0), np.full(50, 8.0), np.full(50, 90.0)])
    r = fd.reduce_sections(fd.read_csv(p), [fd.Section("s", 500.0, 550.0)], bit_diameter=0.2159)[0]
    a = np.pi * 0.2159 ** 2 / 4
    assert r["mse_mpa"] == pytest.approx((100e3 / a + 2 * np.pi * 1.5 * 8e3 / (a * 4.0 / 3600)) / 1e6, rel=1e-9)
    assert r["mse_wob_mpa"] == pytest.approx(100e3 / a / 1e6, rel=1e-9)
    # Without torque and RPM there is no MSE, and it says why.
    q = tmp_path / "n.csv"
    write_csv_log(q, ["DEPT (m)", "WOB (kN)", "ROP (m/h)"], [depth, np.full(50, 100.0), np.full(50, 4.0)])
    r = fd.reduce_sections(fd.read_csv(q), [fd.Section("s", 500.0, 550.0)], bit_diameter=0.2159)[0]
    assert r["mse_mpa"] is None and "torque" in r["mse_note"]


def test_rolling_statistics_in_closed_form(tmp_path):
    # Two 60 m sections: WOB alternating 90/110 kN (mean 100, σ of n samples known), ROP 2
    # and 4 m/h; a 28 m window inside a section sees exactly that section.
    depth = 0.25 + 0.5 * np.arange(240)
    wob = np.where(np.arange(240) % 2 == 0, 90.0, 110.0)
    rop = np.where(depth < 60, 2.0, 4.0)
    p = tmp_path / "r.csv"
    write_csv_log(p, ["DEPT (m)", "WOB (kN)", "ROP (m/h)"], [depth, wob, rop])
    roll = fd.rolling(fd.read_csv(p), 28.0, 2.0)
    d = roll["depth_m"]
    assert d[0] == pytest.approx(depth[0] + 14.0) and np.all(np.diff(d) == pytest.approx(2.0))
    inside1, inside2 = (d + 14 <= 60.0), (d - 14 >= 60.0)
    n = 56  # rows in a 28 m window at 0.5 m
    sigma = np.sqrt(n / (n - 1)) * 10.0
    np.testing.assert_allclose(roll["wob_mean_kn"][inside1 | inside2], 100.0, rtol=1e-9)
    np.testing.assert_allclose(roll["wob_std_kn"][inside1 | inside2], sigma, rtol=1e-9)
    np.testing.assert_allclose(roll["rop_m_per_h"][inside1], 2.0, rtol=1e-9)
    np.testing.assert_allclose(roll["rop_m_per_h"][inside2], 4.0, rtol=1e-9)
    # A window straddling the boundary: footage over time of the rows whose cells it holds
    # (a row counts when its depth is in [centre − 14, centre + 14)).
    k = int(np.argmin(np.abs(d - 60.0)))
    inwin = (depth >= d[k] - 14) & (depth < d[k] + 14)
    foot_a, foot_b = 0.5 * np.sum(inwin & (depth < 60)), 0.5 * np.sum(inwin & (depth >= 60))
    assert foot_a > 0 and foot_b > 0
    assert roll["rop_m_per_h"][k] == pytest.approx((foot_a + foot_b) / (foot_a / 2.0 + foot_b / 4.0), rel=1e-9)


def test_time_log_rolling_uses_on_bottom_rows_only():
    t, bit, hole, wob, om, tq, on = time_log()
    log = fd.Log(hole, {"bit_depth": bit, "hole_depth": hole, "wob": wob, "torque": tq, "rpm": om}, "synthetic", index="time", time=t)
    roll = fd.rolling(log, 1.0)
    # The hole grows only on bottom, so every 1 m window holds on-bottom rows:
    # 1 m at 6 m/h is 600 s, 60 rows of 10 s; the 200 rows pulled off bottom
    # (WOB 0) would pull the mean WOB below 80 kN if they counted. Every value
    # is compared (a NaN fails).
    assert len(roll["depth_m"]) == 76
    np.testing.assert_array_equal(roll["samples"], 60)
    np.testing.assert_allclose(roll["wob_mean_kn"], 80.0, rtol=1e-12)
    np.testing.assert_allclose(roll["wob_std_kn"], 0.0, atol=1e-9)
    np.testing.assert_allclose(roll["rop_m_per_h"], 6.0, rtol=1e-9)
    np.testing.assert_allclose(roll["torque_mean_kn_m"], 12.0, rtol=1e-12)


def test_bad_time_logs_and_options_are_named(tmp_path):
    t, bit, hole, wob, om, tq, on = time_log(50, 10)
    p = tmp_path / "nohole.csv"
    write_csv_log(p, ["TIME (s)", "BDEP (m)", "WOB (kN)"], [t, bit, wob / 1e3])
    with pytest.raises(pd.InputError, match="no hole depth curve.*on-bottom"):
        fd.read_csv(p)
    q = tmp_path / "back.csv"
    t2 = t.copy()
    t2[30] = t2[28]
    write_csv_log(q, ["TIME (s)", "BDEP (m)", "HDEP (m)", "WOB (kN)"], [t2, bit, hole, wob / 1e3])
    with pytest.raises(pd.InputError, match="time index does not increase at data row 31"):
        fd.read_csv(q)
    good = tmp_path / "good.csv"
    write_csv_log(good, ["TIME (s)", "BDEP (m)", "HDEP (m)", "WOB (kN)"], [t, bit, hole, wob / 1e3])
    log = fd.read_csv(good)
    # All on bottom in the first part; a section in the pulled-off stretch has no on-bottom row.
    off_depth = float(hole[55])
    with pytest.raises(pd.InputError, match="section `x`.*no on-bottom row"):
        fd.reduce_sections(log, [fd.Section("x", off_depth - 1e-6, off_depth + 1e-6)], wob_threshold=1e12)
    with pytest.raises(pd.InputError, match="bit_diameter"):
        fd.reduce_sections(log, [fd.Section("a", float(hole[0]), float(hole[-1]))], bit_diameter=0.0)
    with pytest.raises(pd.InputError, match="on_bottom_tolerance"):
        fd.reduce_sections(log, [fd.Section("a", float(hole[0]), float(hole[-1]))], on_bottom_tolerance=-1.0)


def test_cli_time_log_with_mse_and_rolling(tmp_path):
    t, bit, hole, wob, om, tq, on = time_log()
    p = tmp_path / "time.csv"
    write_csv_log(p, ["TIME (s)", "BDEP (m)", "HDEP (m)", "WOB (kN)", "RPM (rpm)", "TQ (kN.m)"],
                  [t, bit, hole, wob / 1e3, om * 60 / (2 * np.pi), tq / 1e3])
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "pebbledem.cli", "field", str(p), "--section", f"a:{hole[0]}:{hole[-1]}",
           "--bit-diameter-in", "8.5", "--window", "2", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "sections.json").read_text())
    row = doc["sections"][0]
    assert doc["log"]["index"] == "time" and row["rop_mean_m_per_h"] == pytest.approx(6.0, rel=1e-9)
    assert row["mse_mpa"] > 0 and doc["options"]["bit_diameter_m"] == pytest.approx(8.5 * 0.0254)
    assert (out / "rolling.csv").exists() and (out / "field.png").exists()
    # A bad bit diameter is refused before anything is written.
    bad = tmp_path / "bad"
    r = subprocess.run(cmd[:-5] + ["--bit-diameter-in", "-1", "--out", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "bit-diameter-in" in r.stderr and not bad.exists()


def test_las3_with_two_drilling_sections_asks_which(tmp_path):
    text = (
        "~Version\nVERS. 3.0 :\nWRAP. NO :\nDLM . COMMA :\n"
        "~Well\nNULL. -999.25 :\n"
        "~Log_Definition\nDEPT.m : depth\nGR.API : gamma ray\n~Log_Data | Log_Definition\n1000.0,50\n1001.0,60\n"
        "~Drilling_Definition\nDEPT.m : depth\nWOB.kN : wob\nROP.m/h : rop\n"
        "~Drilling_Data | Drilling_Definition\n1000.5,100,2\n1001.5,120,4\n"
        "~Survey_Definition\nMD.m : depth\nWOB.kN : wob\nROP.m/h : rop\n"
        "~Survey_Data | Survey_Definition\n1000.5,1,1\n1001.5,1,1\n"
    )
    p = tmp_path / "two.las"
    p.write_text(text)
    with pytest.raises(pd.InputError, match=r"\['Drilling', 'Survey'\].*--las-section"):
        fd.read_las(p)
    log = fd.read_las(p, section="drilling")
    assert log.section == "Drilling"
    r = fd.reduce_sections(log, [fd.Section("s", 1000.0, 1002.0)])[0]
    assert r["rop_mean_m_per_h"] == pytest.approx(2 / (1 / 2 + 1 / 4))
