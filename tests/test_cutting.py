"""PDC cutting: the pieces against closed forms, and a small end-to-end cut."""

import json
import subprocess
import sys

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting import CASES, CutConfig, flight_stats, load_case, run_cut, stick_stats

# Mechanics tests: mass scaling 100 keeps them fast (the physics check of scaling is benches/jobs/cutting.py).
TINY = dict(rock_width=0.03, rock_height=0.012, cut_length=0.012, gravel=0.3, seed=2, threads=2, mass_scaling=100.0)


def test_stick_detection_on_a_synthetic_signal():
    # Three stick episodes of known length in a sliding signal.
    v = np.ones(1000)
    for a, b in ((100, 150), (400, 420), (900, 1000)):
        v[a:b] = 0.01
    frac, episodes = stick_stats(v, 1.0, 0.05)
    assert episodes == 3 and frac == pytest.approx((50 + 20 + 100) / 1000)
    frac, episodes = stick_stats(np.zeros(10), 1.0, 0.05)
    assert episodes == 1 and frac == 1.0


def test_flight_stats_on_a_synthetic_ballistic_hop():
    # A cutter launched at 1.2 m/s under 2 kN on 82.3 kg: a parabola of
    # closed form between two contacts; the flight's fitted deceleration, its
    # length and apex come back to rounding.
    a, v0, dt = 2000.0 / 82.3, 1.2, 2e-5
    t = np.arange(0.0, 0.12, dt)
    t_land = 2 * v0 / a
    fly = (t > 0.001) & (t < 0.001 + t_land)
    tau = np.where(fly, t - 0.001, 0.0)
    y = np.where(fly, v0 * tau - 0.5 * a * tau**2, 0.0)
    ts = {"time": t, "f_x": np.where(fly, 0.0, -500.0), "f_y": np.where(fly, 0.0, 2000.0),
          "v_cy": np.where(fly, v0 - a * tau, 0.0), "depth": -y}
    f = flight_stats(ts, 2000.0, 82.3)
    assert f["flights"] == 1 and f["airborne_fraction"] == pytest.approx(fly.mean())
    assert f["longest_flight_deceleration_m_per_s2"] == pytest.approx(a, rel=1e-9)
    assert f["deceleration_closed_form_m_per_s2"] == pytest.approx(a)
    assert f["longest_flight_s"] == pytest.approx(t_land, abs=2 * dt)
    assert f["max_height_above_surface_m"] == pytest.approx(v0**2 / (2 * a), rel=1e-4)
    assert f["longest_flight_launch_m_per_s"] == pytest.approx(v0, abs=1.01 * a * dt)  # sampled one record after the launch at most
    on = {k: (np.zeros(5) if k != "f_x" else -np.ones(5)) for k in ts} | {"depth": np.full(5, np.nan)}
    g = flight_stats(on, 2000.0, 82.3)
    assert g["flights"] == 0 and g["airborne_fraction"] == 0.0 and g["max_height_above_surface_m"] is None


def test_named_cases_and_case_files(tmp_path):
    assert CASES["T-4"] == {"q_h": 0.4, "q_v": 0.4} and load_case("T-2")["q_v"] == 0.4
    p = tmp_path / "c.toml"
    p.write_text("q_h = 0.3\nfreq = 150.0\n")
    assert load_case(str(p)) == {"q_h": 0.3, "freq": 150.0, "name": "c"}
    p.write_text("q_hh = 0.3\n")
    with pytest.raises(pd.InputError, match="unknown keys"):
        load_case(str(p))
    with pytest.raises(pd.InputError, match="unknown case"):
        load_case("T-9")


@pytest.mark.parametrize(
    "kw, needle",
    [
        (dict(q_h=-0.1), "q_h"),
        (dict(depth_of_cut=0.05), "depth_of_cut"),
        (dict(depth_of_cut=0.004), "at least 4 x the depth of cut"),
        (dict(drive="welded"), "drive"),
        (dict(start="moving"), "start"),
        (dict(cut_length=0.5), "cut_length"),
        (dict(k_hb=-1.0), "k_hb"),
        (dict(cutter_density=0.0), "cutter_density"),
        (dict(back_rake_deg=0.0), "back_rake_deg"),
        (dict(back_rake_deg=45.0), "back_rake_deg"),
        (dict(vertical_mass=0.0), "vertical_mass"),
        (dict(vertical_mass=-1.0), "vertical_mass"),
        (dict(contact_damping=1.5), "contact_damping"),
        (dict(contact_damping=1.0), "contact_damping"),
        (dict(contact_damping=float("nan")), "contact_damping"),
        (dict(rock_damping=1.0), "rock_damping"),
        (dict(rock_damping=-0.1), "rock_damping"),
        (dict(rock_damping=float("nan")), "rock_damping"),
        (dict(local_damping=1.0), "local_damping"),
        (dict(sleep_speed=0.0), "sleep_speed"),
        (dict(sleep_speed=float("nan")), "sleep_speed"),
        (dict(sleep_time=-1e-4), "sleep_time"),
        (dict(base="soft"), "base"),
        (dict(base="quiet", matrix="sandstone"), "calibration record"),
    ],
)
def test_bad_cut_inputs_fail_before_the_run(kw, needle):
    with pytest.raises(pd.InputError, match=needle):
        run_cut(CutConfig(**(TINY | kw)), progress=False)


def test_unresolvable_impact_frequency_is_refused():
    with pytest.raises(pd.InputError, match="impact.freq"):
        run_cut(CutConfig(**(TINY | {"freq": 5e5, "q_h": 0.4})), progress=False)


def test_small_cut_end_to_end(tmp_path):
    s = run_cut(CutConfig(**(TINY | {"q_h": 0.4, "q_v": 0.4, "name": "tiny-T4"})), out=tmp_path, progress=False)
    for k in ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes", "stick_slip_severity", "vcx_mean", "vcx_std",
              "vcy_std", "thrust_mean", "thrust_std", "mse_pa", "mean_depth_m", "cracks_tensile", "cracks_shear", "fragments",
              "stripped_gravels", "simulated_time_s", "steps", "wall_seconds", "mass_scaling", "escaped_particles",
              "neighbour_rebuilds", "sleep_speed", "resting_particles_end", "pair_chunks_skipped_share"):
        assert k in s, k
    assert s["sleep_speed"] is None and s["pair_chunks_skipped_share"] == 0.0  # sleeping is off by default
    # (escape itself is provoked and counted in test_engine's domain test)
    assert s["neighbour_rebuilds"] > 0 and s["escaped_particles"] < s["particles"]
    assert s["cut_length_m"] >= 0.012
    assert s["cracks_tensile"] + s["cracks_shear"] > 0
    assert 0.2 < s["vcx_mean"] < 3.0  # pulled along at about v_t = 1 m/s
    assert json.loads((tmp_path / "summary.json").read_text())["case"] == "tiny-T4"
    for f in ("cut.h5", "fig13_rock.png", "fig14_signals.png", "energy.png", "vtk/cut.pvd"):
        assert (tmp_path / f).exists()


def test_a_cut_with_sleeping_rests_quiet_rock_and_says_so(tmp_path):
    # The tiny cut with sleeping below 1 µm/s: the same on 1 and 2 threads
    # (the engine's determinism, sleeping included), pair evaluations saved
    # (about half of them on this 632-disk rock, in two pair chunks), the
    # setting in the summary and its config.
    runs = [run_cut(CutConfig(**(TINY | {"q_h": 0.4, "q_v": 0.4, "sleep_speed": 1e-6, "threads": th})), progress=False)
            for th in (1, 2)]
    a, b = runs
    for k in ("vcx_mean", "thrust_std", "mean_depth_m", "cracks_tensile", "resting_particles_end", "pair_chunks_skipped_share"):
        assert a[k] == b[k], k
    assert a["sleep_speed"] == 1e-6 and a["config"]["sleep_speed"] == 1e-6 and a["config"]["sleep_time"] == 1e-4
    assert 0.1 < a["pair_chunks_skipped_share"] < 1
    assert 0 <= a["resting_particles_end"] < a["particles"]
    assert 0.2 < a["vcx_mean"] < 3.0  # still pulled along at about v_t


def test_quiet_base_anchors_the_base_layer_with_the_rocks_impedance():
    # The tiny rock's base layer anchored as docs/theory.md says: per disk
    # the dashpots ρ c_p ℓ t (across) and ρ c_s ℓ t (along), the springs
    # G/(2H) ℓ t, with ℓ = 2 r W / Σ 2 r over the layer (the shares add up
    # to the base's width); a sandstone disk's values against the closed
    # forms to 1e-12.
    from pebbledem.cutting.base import base_layer, end_layers, quiet_base
    from pebbledem.materials import macro_moduli
    from pebbledem.sample import make_sample

    cfg = CutConfig(**(TINY | {"threads": 1}))
    sample = make_sample(cfg.sample_config())
    sim = sample.to_simulation("system", density_scale=4.0, threads=1)
    pos, rad = sim.positions(), sim.radii()
    layer = base_layer(pos, rad, cfg.rmax)
    phi = float(sample.report["porosity"])
    info = quiet_base(sim, sample.materials, layer, phi, cfg.rock_height, 1.0, density_scale=4.0)
    a = sim.anchors()
    assert info["anchored"] == len(layer) and list(a["indices"]) == sorted(layer)
    width = info["base_width_m"]
    share = 2 * rad[a["indices"]] * width / np.sum(2 * rad[layer])
    assert np.sum(share) == pytest.approx(width, rel=1e-12)
    np.testing.assert_array_equal(a["x0"], pos[a["indices"]])
    sand = np.flatnonzero(sim.material_ids()[a["indices"]] == 0)
    assert len(sand) > 0
    e, nu = macro_moduli(sample.materials[0])
    rho = sample.materials[0].density * 4.0 * (1 - phi)
    g = e / (2 * (1 + nu))
    q = sand[0]
    assert a["c"][q, 1] == pytest.approx(np.sqrt(rho * e / (1 - nu * nu)) * share[q], rel=1e-12)
    assert a["c"][q, 0] == pytest.approx(np.sqrt(rho * g) * share[q], rel=1e-12)
    assert a["k"][q, 0] == a["k"][q, 1] == pytest.approx(g / (2 * cfg.rock_height) * share[q], rel=1e-12)
    # With the ends (benches/studies/ringdown.py): their disks' normal is x, so the
    # P-wave dashpot acts along x; none of them in the base layer or the top quarter.
    sim2 = sample.to_simulation("system", threads=1)
    ends = end_layers(pos, rad, cfg.rmax, cfg.rock_height / 4, layer)
    assert len(ends) > 0 and not set(ends) & set(layer)
    assert np.all(pos[ends, 1] < (pos[:, 1] + rad).max() - cfg.rock_height / 4)
    info2 = quiet_base(sim2, sample.materials, layer, phi, cfg.rock_height, 1.0, ends=ends)
    a2 = sim2.anchors()
    assert info2["anchored"] == len(layer) + len(ends) and info2["anchored_ends"] == len(ends)
    e_rows = np.isin(a2["indices"], ends) & (sim2.material_ids()[a2["indices"]] == 0)
    zp, zs = np.sqrt(rho / 4.0 * e / (1 - nu * nu)), np.sqrt(rho / 4.0 * g)
    np.testing.assert_allclose(a2["c"][e_rows, 0] / a2["c"][e_rows, 1], zp / zs, rtol=1e-12)


def test_a_cut_on_the_quiet_base_runs_the_same_on_both_thread_counts_and_says_so():
    runs = [run_cut(CutConfig(**(TINY | {"q_h": 0.4, "q_v": 0.4, "base": "quiet", "threads": th})), progress=False)
            for th in (1, 2)]
    a, b = runs
    for k in ("vcx_mean", "thrust_std", "mean_depth_m", "cracks_tensile"):
        assert a[k] == b[k], k
    assert a["config"]["base"] == "quiet" and a["base"]["anchored"] > 0
    assert {m["material"] for m in a["base"]["materials"]} <= {a["config"]["matrix"], "gravel-calibrated"}
    assert 0.2 < a["vcx_mean"] < 3.0  # pulled along at about v_t: the freed base holds the rock


def test_anchors_refuse_bad_rows_through_python():
    sim = pd.Simulation([[0.0, 0.0], [1e-3, 0.0]], [5e-4, 5e-4], [0, 0], [pd.preset("sandstone")])
    with pytest.raises(pd.InputError, match="x0"):
        sim.set_anchors([0, 1], [[0.0, 0.0]], [[0.0, 0.0]] * 2, [[1.0, 1.0]] * 2)
    with pytest.raises(pd.InputError, match=r"anchors\[0\]\.c"):
        sim.set_anchors([1], [[1e-3, 0.0]], [[0.0, 0.0]], [[1.0, -1.0]])
    with pytest.raises(pd.InputError, match=r"anchors\[0\]\.p"):
        sim.set_anchors([5], [[0.0, 0.0]], [[0.0, 0.0]], [[1.0, 1.0]])
    assert len(sim.anchors()["indices"]) == 0
    sim.set_anchors([1, 0], [[1e-3, 0.0], [0.0, 0.0]], [[0.0, 0.0]] * 2, [[1.0, 2.0], [3.0, 4.0]])
    a = sim.anchors()
    assert list(a["indices"]) == [0, 1] and a["c"].tolist() == [[3.0, 4.0], [1.0, 2.0]]


def test_kinematic_scratch_moves_at_constant_speed(tmp_path):
    s = run_cut(CutConfig(**(TINY | {"kinematic": True})), progress=False)
    assert s["vcx_std"] < 1e-9 and s["vcx_mean"] == pytest.approx(1.0)
    assert s["mean_force_x_n"] > 0  # the rock resists the scratch


@pytest.mark.slow
def test_cli_cut_quick_flags(tmp_path):
    # Mass-scaled: the flags reaching the run is the point, not the cut (the
    # unscaled 10 mm took 95 s beside two busy cuts on a slow machine, the
    # longest test of the suite).
    r = subprocess.run(
        [sys.executable, "-m", "pebbledem.cli", "cut", "--q-h", "0.4", "--q-v", "0.2", "--freq", "200", "--cut-length", "0.01",
         "--mass-scaling", "100", "--out", str(tmp_path), "--quiet", "--quick"],
        capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.splitlines()[-1])
    assert d["q_h"] == 0.4 and d["q_v"] == 0.2 and d["freq_hz"] == 200.0 and d["mass_scaling"] == 100.0
    assert d["config"]["rock_width"] == 0.06 and d["config"]["rock_height"] == 0.02  # --quick: the quick rock
    assert d["particles"] < 5000  # ... and it was built (the full-size rock has about 14,000 disks)


@pytest.mark.slow
def test_cases_on_several_rocks_use_the_seed_means(tmp_path):
    from pebbledem.cutting import TABLE_KEYS, run_cases

    base = {k: v for k, v in TINY.items() if k != "seed"}
    # Two worker processes, one thread each; the rerun below, in this process
    # with two threads, must find and reuse every run (threads change nothing).
    r = run_cases(["T-1", "T-4"], tmp_path, base, progress=False, seeds=[1, 2], workers=2)
    assert r["seeds"] == [1, 2] and len(r["table"]) == 2
    for row in r["table"]:
        runs = [json.loads((tmp_path / row["case"] / f"seed-{s}" / "summary.json").read_text()) for s in (1, 2)]
        assert [x["seed"] for x in runs] == [1, 2]
        for k in ("vcx_std", "thrust_std", "mean_depth_m"):
            assert row[k] == pytest.approx((runs[0][k] + runs[1][k]) / 2, rel=1e-12)
            assert row[f"{k}_seed_std"] == pytest.approx(abs(runs[0][k] - runs[1][k]) / np.sqrt(2), rel=1e-9, abs=1e-15)
        assert set(TABLE_KEYS) <= set(row)
    saved = json.loads((tmp_path / "cases.json").read_text())
    assert saved["seeds"] == [1, 2] and saved["claims"] == [] and (tmp_path / "fig15_velocity.png").exists()
    assert set(saved["representative"]) == {"T-1", "T-4"} and saved["representative"]["T-1"] in (1, 2)
    assert saved["resolution"]["rule"] and isinstance(saved["resolution"]["resolved"], bool)
    # T-4 against T-1 per rock, with its interval, as the field compares.
    ch = saved["impact_vs_static"]["thrust_std_change_pct"]
    t1 = {x["seed"]: x for x in (json.loads((tmp_path / "T-1" / f"seed-{s}" / "summary.json").read_text()) for s in (1, 2))}
    t4 = {x["seed"]: x for x in (json.loads((tmp_path / "T-4" / f"seed-{s}" / "summary.json").read_text()) for s in (1, 2))}
    pct = [100 * (t4[s]["thrust_std"] / t1[s]["thrust_std"] - 1) for s in (1, 2)]
    assert ch["mean"] == pytest.approx(np.mean(pct), rel=1e-12) and ch["lo"] <= ch["mean"] <= ch["hi"]
    # A rerun reuses every finished case.
    stamp = (tmp_path / "T-1" / "seed-1" / "summary.json").stat().st_mtime_ns
    run_cases(["T-1", "T-4"], tmp_path, base, progress=False, seeds=[1, 2])
    assert (tmp_path / "T-1" / "seed-1" / "summary.json").stat().st_mtime_ns == stamp
    # Runs kept as their summaries alone (as banked): reused, judged alike,
    # and the figures drawn from what is kept.
    (tmp_path / "T-1" / "seed-1" / "cut.h5").unlink()
    for s in (1, 2):
        (tmp_path / "T-4" / f"seed-{s}" / "cut.h5").unlink()
    (tmp_path / "fig15_velocity.png").unlink()
    again = run_cases(["T-1", "T-4"], tmp_path, base, progress=False, seeds=[1, 2])
    assert again["table"] == r["table"] and (tmp_path / "fig15_velocity.png").exists()
    assert (tmp_path / "T-1" / "seed-1" / "summary.json").stat().st_mtime_ns == stamp
    with pytest.raises(pd.InputError, match="seeds"):
        run_cases(["T-1"], tmp_path, base, progress=False, seeds=[1, 1])
    # A changed option never reuses a stale run: refused, naming the field.
    with pytest.raises(pd.InputError, match="other inputs.*`drive`"):
        run_cases(["T-1"], tmp_path, base | {"drive": "literal"}, progress=False, seeds=[1, 2])
    assert (tmp_path / "T-1" / "seed-1" / "summary.json").stat().st_mtime_ns == stamp


def test_cutter_mass_and_drive_damping_ratio_of_table_3():
    c = CutConfig(drive="literal")
    assert c.cutter_mass == pytest.approx(3200 * 0.016 * 0.008 * 1.0)  # 0.41 kg at t = 1 m
    # zeta = c_hp / (2 sqrt(k_hp M_eq)), k_hp = 1e7 N/m, M_eq = 0.4096 / 0.005 = 81.92 kg
    assert c.drive_damping_ratio == pytest.approx(5e4 / (2 * (1e7 * 81.92) ** 0.5))
    # The cutter moves vertically with the mass unit: m_pdc + M_eq = 201 m_pdc.
    assert c.vertical_inertia == pytest.approx(0.4096 * 201)
    assert CutConfig(vertical_mass=3.0).vertical_inertia == 3.0


def test_slice_params_scale_with_thickness_so_damping_ratios_do_not():
    a, b = CutConfig(drive="literal"), CutConfig(drive="literal", thickness=0.008, f_wob=200.0)
    pa, pb = a.slice_params(), b.slice_params()
    for k in ("m_pdc", "m_eq", "k_hb", "k_hp", "c_hp", "c_hb", "vertical_mass"):
        assert pb[k] == pytest.approx(0.008 * pa[k], rel=1e-12), k
    assert b.drive_damping_ratio == pytest.approx(a.drive_damping_ratio, rel=1e-12)  # 0.87 at any t
    assert pa["line_load_n_per_m"] == 2e3 and pb["line_load_n_per_m"] == pytest.approx(25e3)  # SPEC 10


def test_cut_depends_on_thickness_only_through_the_line_load():
    # Every force, stiffness and mass of rock, cutter and drive is proportional
    # to t and the WOB is given on the slice: (t, F_wob) and (t/2, F_wob/2)
    # are the same problem, so the motion must agree (halving is exact in
    # binary floating point; the tolerance allows for the drive's matrix
    # exponential). A drive that kept k and c fixed while M_eq fell with t
    # would fail this. On the per-disk step, which halving leaves exact (m/k):
    # the system step's Lanczos estimate (sqrt of the halved inverse masses)
    # moves in its last bits, enough to put a chaotic cut on another path.
    runs = [run_cut(CutConfig(**(TINY | {"q_h": 0.4, "q_v": 0.4, "thickness": t, "f_wob": 2000.0 * t,
                                         "critical_step": "per-disk"})), progress=False)
            for t in (1.0, 0.5)]
    for k in ("vcx_mean", "vcx_std", "vcy_std", "mean_depth_m", "steps"):
        assert runs[1][k] == pytest.approx(runs[0][k], rel=1e-7, abs=1e-12), k
    for k in ("thrust_mean", "work_j", "mean_force_y_n"):
        assert runs[1][k] == pytest.approx(0.5 * runs[0][k], rel=1e-7), k


def test_cutter_geometry_is_a_back_raked_pdc_cutter():
    from pebbledem.cutting import cutter_vertices

    for theta in (5.0, 15.0, 30.0):
        cfg = CutConfig(back_rake_deg=theta)
        v = cutter_vertices(cfg, 0.01, 0.002)
        t = np.radians(theta)
        # The cutting edge is the first vertex and the lowest point (strictly).
        assert np.all(v[1:, 1] > v[0, 1]) and tuple(v[0]) == (0.01, 0.002)
        # Counter-clockwise (positive area) and the 16 x 8 mm rectangle.
        x, y = v[:, 0], v[:, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert area == pytest.approx(cfg.cutter_height * cfg.cutter_thickness, rel=1e-12)
        # The face's outward normal points forward and down by θ: the face runs
        # along (sin θ, cos θ) from the edge, the rest of the body lies behind it.
        face = v[1] - v[0]
        normal = np.array([face[1], -face[0]]) / np.hypot(*face)  # right of the edge→top direction: outward for CCW
        np.testing.assert_allclose(normal, [np.cos(t), -np.sin(t)], atol=1e-12)
        # The clearance: the underside rises behind the edge at θ.
        under = v[3] - v[0]
        assert np.degrees(np.arctan2(under[1], -under[0])) == pytest.approx(theta)


def test_a_wear_flat_is_a_horizontal_face_of_its_length_at_the_edge_height():
    from pebbledem.cutting import cutter_vertices

    for theta in (10.0, 15.0, 30.0):
        sharp = cutter_vertices(CutConfig(back_rake_deg=theta), 0.01, 0.002)
        assert np.array_equal(cutter_vertices(CutConfig(back_rake_deg=theta, wear_flat=0.0), 0.01, 0.002), sharp)
        for lw in (0.5e-3, 1e-3):
            v = cutter_vertices(CutConfig(back_rake_deg=theta, wear_flat=lw), 0.01, 0.002)
            front, rear = v[0], v[-1]
            # the flat: horizontal, of length l_w, at the edge's height, the lowest face
            assert front[1] == pytest.approx(0.002, abs=1e-15) and rear[1] == pytest.approx(0.002, abs=1e-15)
            assert front[0] - rear[0] == pytest.approx(lw, rel=1e-12)
            assert np.all(v[1:-1, 1] > 0.002)
            # the face keeps its rake (parallel to the sharp face), the polygon is convex and CCW
            f, fs = v[1] - v[0], sharp[1] - sharp[0]
            assert abs(f[0] * fs[1] - f[1] * fs[0]) < 1e-18
            e = np.roll(v, -1, axis=0) - v
            assert np.all(e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0] > 0)
    with pytest.raises(pd.InputError, match="wear_flat"):
        run_cut(CutConfig(**(TINY | {"wear_flat": 0.1})), progress=False)
    with pytest.raises(pd.InputError, match="wear_flat"):
        run_cut(CutConfig(**(TINY | {"wear_flat": -1e-3})), progress=False)


def test_shallow_cut_warns_with_the_resolution():
    w = CutConfig(depth_of_cut=0.2e-3).warnings()
    assert len(w) == 1 and "0.4 mm" in w[0] and "not resolved" in w[0]
    assert CutConfig().warnings() == []


def test_sleeping_warns_that_it_moves_the_cut():
    # At full size sleeping at 1 µm/s moved the stick-slip figures by about
    # one rock sd (docs/validation.md, "Sleeping of quiet rock"): a run with it says so.
    w = CutConfig(sleep_speed=1e-6).warnings()
    assert len(w) == 1 and "sleep_speed 1e-06 m/s" in w[0] and "changes the cut" in w[0]


def test_scratch_on_homogeneous_rock_pushes_the_cutter_back_and_up():
    # Kinematic scratch, 1 mm deep, no gravel: the rock's force on the cutter
    # points back and up, and F_n/F_s lies within a factor 5 of the sharp-cutter
    # value tan(θ + ψ) = 0.99 (θ = 15°, ψ = atan μ_d = 29.9°; Detournay &
    # Defourny 1992). Our DEM gives 0.28–0.65 on three rocks at this size
    # (docs/cutting.md); the band is wide on purpose: it checks the direction
    # and order of the reaction, the ratio's value is the scratch study's.
    import math

    cfg = CutConfig(kinematic=True, gravel=0.0, depth_of_cut=1e-3, rock_width=0.03, rock_height=0.012, cut_length=0.015,
                    seed=1, threads=2, mass_scaling=100.0)
    s = run_cut(cfg, progress=False)
    fs, fn = s["mean_force_x_n"], s["mean_force_y_n"]
    assert fs > 0 and fn > 0, (fs, fn)
    ideal = math.tan(math.radians(cfg.back_rake_deg) + math.atan(cfg.mu_d_ratio * cfg.mu_s))
    assert ideal / 5 < fn / fs < 5 * ideal, fn / fs
    # The edge cuts at the nominal depth below the original surface (within a particle radius).
    assert abs(s["mean_depth_m"] - 1e-3) < 0.5 * (cfg.rmin + cfg.rmax)
    assert s["work_j"] > 0 and s["mse_pa"] > 0 and s["warnings"] == []
    assert s["vertical_mass_kg"] is None  # a kinematic cutter has no vertical dynamics
    # the dissipation the summary names is the cut's default (dashpots, no local damping)
    assert (s["contact_damping"], s["rock_damping"], s["local_damping"]) == (0.1, 0.1, 0.0)


@pytest.mark.slow
def test_scratch_study_reports_specific_energy_from_the_forces(tmp_path):
    # Two rocks, one depth, the coarse size: eps = F_s / (d t) per run from
    # the run's own forces and depth, the seed mean and spread of it, and the
    # files. (The study's numbers are docs/cutting.md's, from the bench.)
    from pebbledem.cutting.scratch import ScratchConfig, run_scratch_study

    cfg = ScratchConfig(depths=[1e-3], sizes=["coarse"], local_dampings=[0.7], seeds=[1, 2], measure_ucs=False, jobs=1)
    r = run_scratch_study(cfg, out=tmp_path, progress=False)
    (row,) = r["rows"]
    for run in row["runs"]:
        assert run["force_s_n"] > 0 and run["force_n_n"] > 0 and abs(run["mean_depth_m"] - 1e-3) < 0.4e-3
        assert run["specific_energy_pa"] == pytest.approx(run["force_s_n"] / (run["mean_depth_m"] * 1.0), rel=1e-12)
        assert 0 < run["contact_fraction"] <= 1
    eps = [x["specific_energy_pa"] for x in row["runs"]]
    assert row["specific_energy_pa"]["mean"] == pytest.approx(np.mean(eps), rel=1e-12)
    assert row["specific_energy_over_ucs"]["mean"] == pytest.approx(np.mean(eps) / 33.10e6, rel=1e-12)
    assert (tmp_path / "scratch.json").exists() and (tmp_path / "fig_scratch.png").exists()


def test_scratch_study_refuses_bad_options():
    from pebbledem.cutting.scratch import ScratchConfig

    for kw, needle in ((dict(depths=[0.0]), "depths"), (dict(depths=[0.01]), "depths"), (dict(sizes=["tiny"]), "sizes"),
                       (dict(local_dampings=[1.0]), "local_dampings"), (dict(seeds=[1, 1]), "seeds"), (dict(jobs=0), "jobs")):
        with pytest.raises(pd.InputError, match=needle):
            ScratchConfig(**kw).validate()


def test_two_readings_of_table_3s_damper():
    # SPEC 7: literal, c_hp = 5e4 (mass stage zeta 0.87, bit stage welded);
    # table-b, c_hb = 5e4 and c_hp = gamma c_hb = 50 (zeta 0.0009 and 1.2).
    lit, tb = CutConfig(drive="literal"), CutConfig()  # table-b is the default
    assert lit.drive_params()["c_hp"] == 5e4 and lit.drive_params()["c_hb"] == pytest.approx(5e7)
    assert tb.drive_params()["c_hb"] == 5e4 and tb.drive_params()["c_hp"] == pytest.approx(50.0)
    assert lit.drive_damping_ratio == pytest.approx(0.873, abs=1e-3) and tb.drive_damping_ratio == pytest.approx(8.73e-4, rel=1e-3)
    assert tb.bit_stage_damping_ratio == pytest.approx(1.235, abs=1e-3)
    with pytest.raises(pd.InputError, match="drive"):
        CutConfig(drive="table-c").validate()


def test_the_drive_starts_at_rest_or_steady(tmp_path):
    # rest: the chain at rest, the driving point set off at v_t (the mass
    # unit then rings, drive.rs tests the closed form); steady: the whole chain
    # at v_t, so off the rock nothing moves but at v_t (SI, 1e-9 m/s).
    h5py = pytest.importorskip("h5py")
    for start in ("rest", "steady"):
        s = run_cut(CutConfig(**(TINY | {"start": start})), out=tmp_path / start, progress=False)
        assert s["drive_start"] == start and s["config"]["start"] == start
        with h5py.File(tmp_path / start / "cut.h5") as f:
            v_m, v_c, f_x = (f["series"][k][:] for k in ("v_m", "v_cx", "f_x"))
        first = int(np.argmax(f_x != 0.0))  # records before the cutter first touches the rock
        assert f_x[first] != 0.0 and first > 5
        if start == "steady":
            assert np.abs(v_m[:first] - 1.0).max() < 1e-9 and np.abs(v_c[:first] - 1.0).max() < 1e-9
        else:
            assert v_m[0] < 0.05 and np.all(np.diff(v_m[:first]) > 0)  # accelerating from rest


def test_cases_from_files_run_under_their_names_and_a_name_twice_is_refused(tmp_path):
    from pebbledem.cutting import run_cases

    (tmp_path / "a").mkdir()
    for d in ("a", "."):
        (tmp_path / d / "x.toml").write_text('name = "same"\nq_h = 0.4\n')
    with pytest.raises(pd.InputError, match="named alike"):
        run_cases([str(tmp_path / "a" / "x.toml"), str(tmp_path / "x.toml")], tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_a_worn_cutter_cuts_at_its_flat_and_says_so():
    # A kinematic scratch at 0.5 mm with a 1 mm flat: the depth is measured at
    # the flat (the cutter's lowest face), at the nominal depth within a disk
    # radius, and the summary records the flat. (What the flat does to the
    # forces is the E–S study's question, not this test's.)
    base = dict(kinematic=True, gravel=0.0, depth_of_cut=0.5e-3, rock_width=0.03, rock_height=0.012,
                cut_length=0.01, seed=1, threads=2, mass_scaling=100.0)
    worn = run_cut(CutConfig(**base, wear_flat=1e-3), progress=False)
    assert worn["wear_flat_m"] == 1e-3
    assert abs(worn["mean_depth_m"] - 0.5e-3) < 0.4e-3, worn["mean_depth_m"]
    assert worn["mean_force_x_n"] > 0 and worn["mean_force_y_n"] > 0


def test_medium_size_lasts_five_periods_of_the_chain_and_the_quick_one_does_not():
    import math

    from pebbledem.cutting import MEDIUM, QUICK, SIZES

    for size, at_least_five in ((MEDIUM, True), (QUICK, False), (SIZES["full"], True)):
        cfg = CutConfig(**size)
        p = cfg.drive_params()
        period = 2 * math.pi * math.sqrt(p["m_eq"] / p["k_hp"])  # the horizontal chain's free period
        assert (cfg.cut_length / cfg.v_t >= 5 * period) == at_least_five
    assert MEDIUM["cut_length"] < MEDIUM["rock_width"] and MEDIUM["rock_height"] > QUICK["rock_height"]


def test_cli_sizes_are_exclusive(tmp_path):
    for cmd in ("cut", "cases"):
        r = subprocess.run([sys.executable, "-m", "pebbledem.cli", cmd, "--quick", "--medium", "--out", str(tmp_path / "o")],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and "not allowed with" in r.stderr
        assert not (tmp_path / "o").exists()


def test_window_figures_from_the_stored_series_equal_the_summary(tmp_path):
    import h5py

    from pebbledem.cutting.metrics import WINDOW_KEYS, window_figures

    cfg = CutConfig(**(TINY | {"q_h": 0.4}))
    s = run_cut(cfg, out=tmp_path, progress=False)
    with h5py.File(tmp_path / "cut.h5", "r") as f:
        ts = {k: f["series"][k][:] for k in f["series"]}
    steady = ts["x_c"] >= 0.1 * min(cfg.cut_length, ts["x_c"].max())
    w = window_figures(cfg, ts, steady)
    assert {k: w[k] for k in WINDOW_KEYS} == {k: s[k] for k in WINDOW_KEYS}  # bit for bit
    later = window_figures(cfg, ts, ts["x_c"] >= 0.5 * cfg.cut_length)
    assert later["measuring_window_s"][0] > w["measuring_window_s"][0]
    assert 0 <= later["removed_volume_swept_m3"] <= w["removed_volume_swept_m3"]  # a part of the same groove
