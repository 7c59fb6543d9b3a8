"""How long a struck cutting rock rings before it sleeps, on each base. Prints JSON.

    python benches/studies/ringdown.py [--size full|quick] [--bases fixed quiet quiet-ends] [--seed 1]

The cutting rock of T-4 (full: 200 x 40 mm, about 14,000 disks; quick: 60 x
20 mm) at the cut's local damping, sleeping below 1 um/s (tau = 1e-4 s), no
cutter: a patch of the surface (4 mm either side of x = 20 mm, the top 2 mm)
is set moving at (1, -1) m/s, about what a hit of the cutter gives, and the
rock is stepped for 3 ms. Every 50 us: the free disks at rest, the kinetic
energy and the share of pair chunks sleeping skipped. Bases (one process
each, one thread, in parallel): ``fixed`` (the layer clamped, the paper's),
``quiet`` (the layer anchored: docs/theory.md, "Anchors and the absorbing
base"), ``quiet-ends`` (also the rock's two ends below its top quarter,
:func:`pebbledem.cutting.base.end_layers`). The figures are the times until
half and all of the rock rests: what sleeping can save between two hits.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np


def ring(base: str, size: str, seed: int) -> dict:
    from pebbledem.cutting import CASES, QUICK, CutConfig
    from pebbledem.cutting.base import hold_base
    from pebbledem.sample import make_sample

    cfg = CutConfig(**(CASES["T-4"] | {"name": "T-4", "seed": seed, "threads": 1, "base": base.removesuffix("-ends")}
                       | (QUICK if size == "quick" else {})))
    sample = make_sample(cfg.sample_config())
    sim = sample.to_simulation("system", local_damping=cfg.local_damping, threads=1)
    sim.set_sleep(1e-6, 1e-4)
    info = hold_base(sim, sample, cfg, ends=base == "quiet-ends")
    pos = sim.positions()
    top = pos[:, 1].max()
    hit = np.flatnonzero((pos[:, 1] > top - 2e-3) & (np.abs(pos[:, 0] - (pos[:, 0].min() + 0.02)) < 4e-3))
    v = np.zeros((len(pos), 2))
    v[hit] = [1.0, -1.0]
    sim.set_velocities(v)
    free = len(pos) - info["fixed"]
    n = int(round(5e-5 / sim.dt))
    rows, prev, t0 = [], sim.pair_chunks(), time.perf_counter()
    for _ in range(60):
        sim.run(n)
        pc = sim.pair_chunks()
        rows.append({"t_s": sim.time, "resting_share": sim.resting() / free, "kinetic_energy_j": sim.kinetic_energy(),
                     "pair_chunks_skipped_share": (pc[1] - prev[1]) / max(1, pc[0] - prev[0])})
        prev = pc
    first = {q: next((r["t_s"] for r in rows if r["resting_share"] >= q), None) for q in (0.5, 0.99)}
    return {"base": base, "particles": len(pos), "struck": int(len(hit)), "dt_s": sim.dt, "base_info": info,
            "time_to_half_resting_s": first[0.5], "time_to_99pct_resting_s": first[0.99],
            "wall_seconds": time.perf_counter() - t0, "rows": rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", choices=["full", "quick"], default="full")
    ap.add_argument("--bases", nargs="+", choices=["fixed", "quiet", "quiet-ends"], default=["fixed", "quiet", "quiet-ends"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--one", default=None, help=argparse.SUPPRESS)  # a worker: one base
    a = ap.parse_args()
    if a.one:
        print(json.dumps(ring(a.one, a.size, a.seed)))
        return
    procs = [subprocess.Popen([sys.executable, __file__, "--size", a.size, "--seed", str(a.seed), "--one", b],
                              stdout=subprocess.PIPE, text=True) for b in a.bases]
    runs = [json.loads(p.communicate()[0]) for p in procs]
    if any(p.returncode for p in procs):
        raise SystemExit("ringdown: a worker failed")
    print(json.dumps({"benchmark": "ringdown", "size": a.size, "seed": a.seed, "strike_m_s": [1.0, -1.0],
                      "sleep_speed": 1e-6, "sleep_time": 1e-4, "runs": runs}, indent=1))


if __name__ == "__main__":
    main()
