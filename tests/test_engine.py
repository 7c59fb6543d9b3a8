"""The Python API of the engine: arrays in and out, named errors, GIL and Ctrl-C."""

import _thread
import os
import signal
import threading
import time

import numpy as np
import pytest

import pebbledem as pd
from pebbledem import _core

R = 0.5e-3


def test_installed_package_is_not_the_source_tree():
    # The compiled module exists only in the wheel; its package must not be python/.
    assert "site-packages" in pd.__file__, pd.__file__


def test_build_step_and_read_back(pair):
    # Two touching disks, the right one leaving at 1 mm/s: no overlap, so no
    # force; it moves v t exactly and everything else stays as it was.
    pair.set_velocities(np.array([[0.0, 0.0], [1e-3, 0.0]]))
    pair.run(10)
    st = pair.state()
    assert st["positions"].shape == (2, 2) and st["positions"].dtype == np.float64
    t = 10 * pair.dt
    np.testing.assert_allclose(st["positions"], [[0.0, 0.0], [2 * R + 1e-3 * t, 0.0]], rtol=1e-12, atol=0.0)
    np.testing.assert_array_equal(st["velocities"], [[0.0, 0.0], [1e-3, 0.0]])
    for k in ("rotations", "angular_velocities", "moments"):
        np.testing.assert_array_equal(st[k], [0.0, 0.0])
    np.testing.assert_array_equal(st["forces"], 0.0)
    np.testing.assert_array_equal(st["radii"], [R, R])
    assert st["material_ids"].dtype == np.int64 and list(st["material_ids"]) == [0, 0]
    assert pair.step_count == 10
    assert pair.time == pytest.approx(10 * pair.dt)
    assert pair.dt <= pair.stable_dt


def test_pulled_bond_breaks_in_tension_and_is_logged(pair, sandstone):
    assert pair.install_bonds(1e-9) == 1
    pair.set_fixed([0, 1])
    pair.set_velocities(np.array([[0.0, 0.0], [1e-2, 0.0]]))
    assert pair.break_count() == 0
    pair.run(200_000)
    b = pair.breaks()
    assert len(b["step"]) == 1 == pair.break_count()
    assert b["mode"][0] == 0  # tension
    assert (b["i"][0], b["j"][0], b["mat_i"][0], b["mat_j"][0]) == (0, 1, 0, 0)
    # Broken at σ̄_c·Ā: the bond stretch at the break is σ̄_c·Ā/(k̄_n·Ā), k̄_n = Ē/(2R).
    stretch = b["time"][0] * 1e-2
    assert stretch == pytest.approx(sandstone.pb_ten * 2 * R / sandstone.pb_emod, rel=0.01)
    # The separated pair left the neighbour list; no bond is intact.
    assert pair.intact_bonds() == 0
    assert 1 not in set(pair.bonds()["state"])


def test_contacts_and_wall_forces(sandstone):
    sim = pd.Simulation(np.array([[0.0, R]]), np.array([R]), np.array([0]), [sandstone], gravity=(0.0, -9.81))
    sim.add_wall((-1e-3, 0.0), (1e-3, 0.0))
    sim.run(20_000)
    f = sim.wall_forces()
    assert f.shape == (1, 2)
    # The wall carries the disk's weight (0.5%).
    assert f[0, 1] == pytest.approx(-sim.masses()[0] * 9.81, rel=5e-3)
    c = sim.contacts()
    assert set(c) >= {"i", "j", "normal_force", "gap", "bonded"}


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        (dict(positions=np.array([["a", "b"]])), "positions"),
        (dict(positions=np.zeros((2, 3))), "shape (N, 2)"),
        (dict(radii=np.array([R, -1.0])), "radii[1]"),
        (dict(radii=np.array([R, np.nan])), "radii[1]"),
        (dict(radii=np.array([R])), "radii"),
        (dict(material_ids=np.array([0, 5])), "material_ids[1]"),
        (dict(material_ids=np.array([0.0, 1.0])), "integer"),
        (dict(positions=np.array([[0.0, np.inf], [1.0, 0.0]])), "positions[0][1]"),
        (dict(thickness=-1.0), "thickness"),
        (dict(local_damping=1.5), "local_damping"),
    ],
)
def test_bad_input_is_refused_naming_the_field(sandstone, kwargs, needle):
    args = dict(positions=np.array([[0.0, 0.0], [2 * R, 0.0]]), radii=np.array([R, R]), material_ids=np.array([0, 0]))
    args.update(kwargs)
    extra = {k: v for k, v in args.items() if k not in ("positions", "radii", "material_ids")}
    with pytest.raises(pd.InputError) as e:
        pd.Simulation(args["positions"], args["radii"], args["material_ids"], [sandstone], **extra)
    assert needle in str(e.value)


def test_zero_length_wall_and_bad_material_are_refused(pair, sandstone):
    with pytest.raises(pd.InputError, match=r"walls\[0\]\.length"):
        pair.add_wall((0.0, 0.0), (0.0, 0.0))
    with pytest.raises(pd.InputError, match=r"materials\[0\]\.kratio"):
        pd.Simulation(np.zeros((1, 2)), np.array([R]), np.array([0]), [sandstone.replace(kratio=-1.0)])


def test_sleeping_is_set_read_back_refused_when_bad_and_kept_in_the_state(pair):
    assert pair.sleep is None
    with pytest.raises(pd.InputError, match=r"sleep\.time"):
        pair.set_sleep(1e-6)
    for speed, time_, field in ((0.0, 1e-4, "sleep.speed"), (1e-6, float("inf"), "sleep.time"), (-1.0, 1e-4, "sleep.speed")):
        with pytest.raises(pd.InputError, match=field.replace(".", r"\.")):
            pair.set_sleep(speed, time_)
    assert pair.sleep is None  # a refused setting changes nothing
    # Two disks coasting apart below the speed fall asleep after one step;
    # the setting travels in the state bytes.
    pair.set_sleep(1e-3, 1e-4)
    pair.set_velocities(np.array([[-1e-4, 0.0], [1e-4, 0.0]]))
    pair.run(3)
    assert pair.resting() == 2 and np.all(pair.velocities() == 0.0)
    # One pair chunk a step: evaluated at the first two (the first step of a
    # run evaluates all; the disks moved in it), skipped at the third.
    assert pair.pair_chunks() == (3, 1)
    back = pd.Simulation.from_state_bytes(pair.to_state_bytes(), pair.materials)
    assert back.sleep == (1e-3, 1e-4)
    pair.set_sleep(None)
    assert pair.sleep is None


def test_unstable_time_step_is_a_time_step_error(sandstone):
    probe = pd.Simulation(np.array([[0.0, 0.0], [2 * R, 0.0]]), np.array([R, R]), np.array([0, 0]), [sandstone])
    with pytest.raises(pd.TimeStepError, match="stable time step") as e:
        pd.Simulation(
            np.array([[0.0, 0.0], [2 * R, 0.0]]), np.array([R, R]), np.array([0, 0]), [sandstone], dt=2 * probe.stable_dt
        )
    assert isinstance(e.value, pd.InputError)


def test_domain_takes_out_a_disk_that_left_and_refuses_bad_boxes(sandstone):
    # A free disk shot upwards out of the box is fixed at rest at the next
    # rebuild; the other stays where it was (no contact: the gap is 2R).
    sim = pd.Simulation(np.array([[0.0, 0.0], [4 * R, 0.0]]), np.array([R, R]), np.array([0, 0]), [sandstone])
    for box, needle in (((0, 0, -1, 1), "domain.x_max"), ((0, 0, 1, float("nan")), "domain.y_max"),
                        ((R, -R, 8 * R, R), "free particle 0")):
        with pytest.raises(pd.InputError, match=needle.replace(".", r"\.")):
            sim.set_domain(box)
    sim.set_domain((-2 * R, -2 * R, 6 * R, 20 * R))
    sim.set_velocities(np.array([[0.0, 0.0], [0.0, 30.0]]), np.zeros(2))
    sim.run(int(25 * R / 30.0 / sim.dt))
    assert sim.escaped().tolist() == [1]
    assert sim.fixed()[1] and np.all(sim.velocities()[1] == 0.0)
    assert 20 * R < sim.positions()[1, 1] < 25 * R
    np.testing.assert_array_equal(sim.positions()[0], [0.0, 0.0])


def test_non_finite_force_stops_the_run(sandstone):
    sim = pd.Simulation(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([R, R]), np.array([0, 0]), [sandstone])
    before = sim.positions()
    with pytest.raises(pd.NonFiniteError, match="particle 0 at step 0"):
        sim.run(5)
    np.testing.assert_array_equal(sim.positions(), before)


def _big(threads=1):
    n = 40
    x, y = np.meshgrid(np.arange(n) * 2.1 * R, np.arange(n) * 2.1 * R)
    pos = np.column_stack([x.ravel(), y.ravel()])
    return pd.Simulation(pos, np.full(len(pos), R), np.zeros(len(pos), dtype=np.int64), [pd.preset("sandstone")], threads=threads)


def test_run_releases_the_gil():
    sim = _big()
    counter = 0
    done = threading.Event()

    def work():
        sim.run(20_000, chunk=20_000)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        counter += 1
        time.sleep(0)
    t.join()
    # With the GIL held for the whole (single-chunk) run, the loop could not turn.
    assert counter > 100


def test_ctrl_c_interrupts_between_chunks():
    # A process started in the background by a non-interactive shell has SIGINT
    # ignored, and then interrupt_main does nothing: give it Python's handler.
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        sim = _big()
        timer = threading.Timer(0.3, _thread.interrupt_main)
        timer.start()
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            sim.run(10**9, chunk=500)
        assert time.perf_counter() - t0 < 10
        assert sim.step_count % 500 == 0 and sim.step_count > 0
    finally:
        signal.signal(signal.SIGINT, old)


def test_callback_reports_progress():
    sim = _big()
    seen = []
    sim.run(1000, chunk=250, callback=seen.append)
    assert seen == [250, 500, 750, 1000]


def test_pair_kernels_give_the_same_bits_and_bad_names_are_refused():
    kernels = ["scalar"]
    first = _core.bench(1200, 200, 1, 3)
    if first["pair_kernel"] == "avx2":
        kernels.append("avx2")
    runs = {k: _core.bench(1200, 200, 2, 3, pair_kernel=k) for k in kernels}
    assert {r["state_checksum"] for r in runs.values()} == {first["state_checksum"]}
    assert all(runs[k]["pair_kernel"] == k for k in kernels)
    with pytest.raises(_core.InputError, match="pair_kernel.*sse9"):
        _core.bench(1200, 10, 1, 3, pair_kernel="sse9")
    sim = _big()
    sim.pair_kernel = "scalar"
    assert sim.pair_kernel == "scalar"
    with pytest.raises(_core.InputError, match="pair_kernel"):
        sim.pair_kernel = "neon"


def test_one_and_two_threads_bit_identical():
    a = _core.bench(1200, 200, 1, 3)
    b = _core.bench(1200, 200, 2, 3)
    assert a["state_checksum"] == b["state_checksum"]
    for k in ("particles", "steps", "threads", "seconds", "particle_steps_per_s", "bytes_per_particle", "contacts", "bonds"):
        assert k in a
    assert a["bytes_per_particle"] < 1000


def _bench_module(name: str):
    """The module benches/*/NAME.py (jobs, studies or instruments), loaded
    from its file (benches/ is not a package)."""
    import importlib.util
    from pathlib import Path

    (path,) = (Path(__file__).resolve().parent.parent / "benches").glob(f"*/{name}.py")
    spec = importlib.util.spec_from_file_location(f"{name}_bench", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_instruction_bench_reads_callgrind_annotate_tables():
    # benches/instruments/instructions.py's parser on callgrind_annotate's function table
    # (the layout of valgrind 3.19): the total, the pair pass, and the step
    # closure (whose name has spaces in it; its nested closures not counted).
    mod = _bench_module("instructions")
    text = """
697,115,907 (100.0%)  PROGRAM TOTALS
--------------------------------------------------------------------------------
358,274,068 (51.39%)  ???:pebbledem_core::contact::disk_disk::pair_pass [/tmp/qb]
280,722,799 (40.27%)  ???:pebbledem_core::sim::step::<impl pebbledem_core::sim::Simulation>::segment::{{closure}} [/tmp/qb]
      1,000 ( 0.00%)  ???:pebbledem_core::sim::step::<impl pebbledem_core::sim::Simulation>::segment::{{closure}}::{{closure}} [/tmp/qb]
 14,914,816 ( 2.14%)  ???:pebbledem_core::codec::R::take [/tmp/qb]
"""
    assert mod.parse_annotate(text) == {"total": 697115907, "pair_pass": 358274068, "step": 280722799}


def test_quickbench_ab_sizes_are_parsed_or_refused_with_the_form():
    # benches/instruments/quickbench_ab.py's --size N:STEPS[:STATE]: parsed, or refused
    # naming the value and the form before anything is built.
    import argparse

    mod = _bench_module("quickbench_ab")
    assert mod.parse_size("9000:2000") == (9000, 2000, None)
    assert mod.parse_size("1000000:60:/tmp/s1m.bin") == (1000000, 60, "/tmp/s1m.bin")
    for bad in ("9000", "9:100", "9000:0", "a:b", "1:2:3:4"):
        with pytest.raises(argparse.ArgumentTypeError, match="N:STEPS"):
            mod.parse_size(bad)


def test_thread_scaling_bench_summarises_ratios_within_rounds():
    # benches/jobs/thread_scaling.py: medians of the ratios taken within each round
    # (not ratios of medians), the cost ratio as small rate / large rate,
    # a size whose runs ended on two states flagged, the median context
    # switches per thread count; steal from /proc/stat.
    mod = _bench_module("thread_scaling")
    # Round 0 a fast machine, round 1 one at half speed, round 2 at a
    # quarter: within each round two threads are 1.8x one thread and the
    # large size costs 1.25x the small one, whatever the machine's speed.
    rows = []
    for r, speed in enumerate([1.0, 0.5, 0.25]):
        for p, cost in [(9013, 1.0), (1000180, 1.25)]:
            for t, gain in [(1, 1.0), (2, 1.8)]:
                rows.append({"round": r, "particles": p, "threads": t, "mps": 10.0 * speed * gain / cost,
                             "checksum": "b" if (p, t, r) == (1000180, 2, 2) else "a",
                             "context_switches": 40 * t + 1000 * r})
    s = mod.summarise(rows, [1, 2], 3)
    assert s["sizes"]["9013"]["median_paired_ratio_2_to_1_threads"] == pytest.approx(1.8)
    assert s["sizes"]["9013"]["median_1_threads"] == pytest.approx(5.0)
    assert s["cost_ratio_largest_to_smallest"]["1"] == pytest.approx(1.25)
    assert s["cost_ratio_largest_to_smallest"]["2"] == pytest.approx(1.25)
    assert s["sizes"]["9013"]["same_final_state"] and not s["sizes"]["1000180"]["same_final_state"]
    assert s["sizes"]["9013"]["median_context_switches"] == {"1": 1040, "2": 1080}
    assert mod.steal_fraction([10, 0, 5, 80, 0, 0, 0, 5], [30, 0, 10, 140, 0, 0, 0, 20]) == pytest.approx(0.15)


def test_machine_bench_helper_reads_shares_and_names_the_cpu():
    # benches/instruments/machine.py: steal and idle (+ iowait) as shares of the CPU
    # time between two /proc/stat readings; a window that saw no ticks
    # gives 0, not a division by zero; the CPU named for every timed bench.
    mod = _bench_module("machine")
    before, after = [10, 0, 5, 80, 2, 0, 0, 5], [30, 0, 10, 140, 12, 0, 0, 20]
    assert mod.steal_fraction(before, after) == pytest.approx(15 / 110)
    assert mod.idle_fraction(before, after) == pytest.approx(70 / 110)
    assert mod.idle_fraction(before, before) == 0.0 and mod.steal_fraction(before, before) == 0.0
    d = mod.describe()
    assert d["cpu_model"] and d["cpus"] == os.cpu_count()
    # The tests run on Linux: /proc/stat is there and the window reads it.
    assert os.path.exists("/proc/stat") and mod.cpu_ticks() is not None
    with mod.Window() as w:
        sum(range(100_000))
    r = w.report()
    assert r["cpu_model"] == d["cpu_model"]
    assert 0.0 <= r["steal_fraction"] <= 1.0 and 0.0 <= r["idle_fraction"] <= 1.0
    assert r["steal_fraction"] + r["idle_fraction"] <= 1.0
