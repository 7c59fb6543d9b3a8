"""Engine benchmark (issue 2): particle-steps per second of a dense bonded
sandstone packing compressed between platens, on 1 and 2 threads.

Prints one JSON line per run and a final JSON summary with medians over
repeats (this machine's timings are noisy; the median is what we report).

    python benches/jobs/engine.py                 # ~9,000 disks, 1 and 2 threads, 5 repeats
    python benches/jobs/engine.py --large         # also 10,000 vs 1,000,000 disks (scaling, memory)
    python benches/jobs/engine.py --both-kernels  # also one thread on the scalar pair kernel (same bits)
"""

from __future__ import annotations

import argparse
import json
import statistics

from pebbledem import _core


def run(particles: int, steps: int, threads: int, repeats: int, pair_kernel: str | None = None) -> dict:
    rows = []
    for _ in range(repeats):
        r = _core.bench(particles, steps, threads, 1, pair_kernel=pair_kernel)
        print(json.dumps(r), flush=True)
        rows.append(r)
    checks = {r["state_checksum"] for r in rows}
    rates = [r["particle_steps_per_s"] for r in rows]
    return {
        "particles": rows[0]["particles"],
        "threads": threads,
        "steps": steps,
        "repeats": repeats,
        "median_particle_steps_per_s": statistics.median(rates),
        "min_particle_steps_per_s": min(rates),
        "max_particle_steps_per_s": max(rates),
        "median_ns_per_particle_step": 1e9 / statistics.median(rates),
        "bytes_per_particle": rows[0]["bytes_per_particle"],
        "contacts": rows[0]["contacts"],
        "bonds": rows[0]["bonds"],
        "state_checksum": checks.pop() if len(checks) == 1 else sorted(checks),
        "pair_kernel": rows[0]["pair_kernel"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=9000)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--large", action="store_true", help="also measure 10,000 vs --large-n disks")
    ap.add_argument("--large-n", type=int, default=1_000_000, help="size of the large run (default 1,000,000)")
    ap.add_argument("--pair-kernel", choices=["avx2", "scalar"], default=None,
                    help="build of the pair kernel (default the fastest this CPU runs)")
    ap.add_argument("--both-kernels", action="store_true",
                    help="also run one thread on the scalar build: the SIMD / scalar ratio")
    a = ap.parse_args()
    out = {"benchmark": "engine", "runs": []}
    one = run(a.particles, a.steps, 1, a.repeats, a.pair_kernel)
    two = run(a.particles, a.steps, 2, a.repeats, a.pair_kernel)
    out["runs"] += [one, two]
    out["bit_identical_1_vs_2_threads"] = one["state_checksum"] == two["state_checksum"]
    out["speedup_2_threads"] = two["median_particle_steps_per_s"] / one["median_particle_steps_per_s"]
    out["targets"] = {"1_thread": 12e6, "2_threads": 20e6}
    if a.both_kernels and one["pair_kernel"] != "scalar":
        scalar = run(a.particles, a.steps, 1, a.repeats, "scalar")
        out["runs"].append(scalar)
        out["bit_identical_simd_vs_scalar"] = scalar["state_checksum"] == one["state_checksum"]
        out["speedup_simd_vs_scalar_1_thread"] = (one["median_particle_steps_per_s"]
                                                   / scalar["median_particle_steps_per_s"])
    if a.large:
        small = run(10_000, 2000, 2, 3, a.pair_kernel)
        big = run(a.large_n, 200, 2, 1, a.pair_kernel)
        out["runs"] += [small, big]
        out["large_particles"] = big["particles"]
        out["cost_ratio_large_vs_10k"] = small["median_particle_steps_per_s"] / big["median_particle_steps_per_s"]
        out["bytes_per_particle_large"] = big["bytes_per_particle"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
