"""Fragment impacts under each dissipation (issue 42 item 1): the restitution
coefficient of a disk–disk and a disk–cutter impact, head on, at the
engine's own time step and at finer ones, against the dashpot's closed form
e = exp(−πβ/√(1−β²)), with the energy budget's closure of each impact; and
what local damping does to the same impacts.

    python benches/studies/impact.py --out benches/results/impact.json

Two sandstone disks of radius 0.2 mm (the scratch's mean disk) approach at
±0.5 m/s; a disk flies at 1 m/s onto a fixed rigid wedge face (the cutter's
body). No gravity. The step is the automatic one of the run (`per-disk`, the
engine's default bound, and `system`, the one cuts use) divided by 1, 4, 16;
each row gives the steps an undamped impact lasts, π/(ω·Δt) with
ω = √(2E*/(ρπR²)), to set beside a cut's (where the bonded packing and the gravel set a
shorter step: a quick T-4 runs at 53 ns, where the smallest, 0.3 mm, sandstone
disk's impact on the cutter lasts about 12 steps).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

R = 0.2e-3


def _material(beta: float):
    from pebbledem.materials import preset

    return preset("sandstone-calibrated").replace(damp_n=beta, damp_s=beta)


def _settle_dt(sim, div: float) -> float:
    """The run's automatic step over ``div`` (one step first: the contact
    is then in the neighbour list and in the step's bound)."""
    sim.run(1)
    dt = sim.stable_dt / div
    sim.set_dt(dt)
    return dt


def disk_disk(beta: float, alpha: float, critical: str, div: float) -> dict:
    import pebbledem as pd

    v0 = 0.5
    sim = pd.Simulation([(0.0, 0.0), (2 * R + 1e-7, 0.0)], [R, R], [0, 0], [_material(beta)], local_damping=alpha,
                        critical_step=critical)
    dt = _settle_dt(sim, div)
    sim.run(1)
    sim.start_energy()
    sim.set_velocities(np.array([[v0, 0.0], [-v0, 0.0]]), np.zeros(2))
    steps = 0
    while steps < 200_000:
        sim.run(10)
        steps += 10
        p = sim.positions()
        if p[1, 0] - p[0, 0] > 2 * R + 2e-7 and sim.velocities()[1, 0] - sim.velocities()[0, 0] >= 0:
            break
    v = sim.velocities()
    return _row("disk-disk", beta, alpha, critical, div, dt, (v[1, 0] - v[0, 0]) / (2 * v0), sim, R)


def disk_cutter(beta: float, alpha: float, critical: str, div: float) -> dict:
    import pebbledem as pd

    v0 = 1.0
    sim = pd.Simulation([(0.0, R + 1e-7)], [R], [0], [_material(beta)], local_damping=alpha, critical_step=critical)
    # the cutter: a fixed rigid wedge whose flat face is the plane y = 0
    sim.add_body([(-0.01, 0.0), (0.01, 0.0), (0.0, -0.01)], 1.0, dynamic=False)
    dt = _settle_dt(sim, div)
    sim.run(1)
    sim.start_energy()
    sim.set_velocities(np.array([[0.0, -v0]]), np.zeros(1))
    steps = 0
    while steps < 200_000:
        sim.run(10)
        steps += 10
        if sim.positions()[0, 1] > R + 2e-7 and sim.velocities()[0, 1] >= 0:
            break
    return _row("disk-cutter", beta, alpha, critical, div, dt, sim.velocities()[0, 1] / v0, sim, R)


def _row(kind, beta, alpha, critical, div, dt, e, sim, r) -> dict:
    en = sim.energy()
    # the undamped impact's half period over the step: k/m_eff = 2E*/(ρπR²) for
    # both impacts (disk–disk: k = tE*, m/2; disk–cutter: k = 2tE*, m)
    m = _material(0.0)
    omega = math.sqrt(2 * m.emod / (m.density * math.pi * r * r))
    theory = math.exp(-math.pi * beta / math.sqrt(1 - beta * beta)) if alpha == 0 else float("nan")
    row = {"impact": kind, "dashpot_ratio": beta, "local_damping": alpha, "critical_step": critical, "step_divisor": div,
           "dt_s": dt, "steps_per_contact": math.pi / (omega * dt), "restitution": e, "dashpot_restitution": theory,
           "restitution_error": e / theory - 1 if alpha == 0 else float("nan"),
           "energy_closure_error": en["closure_error"], "dashpots_j": en["dashpots"], "damping_j": en["damping"]}
    print(json.dumps(row), flush=True)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=None, help="write the JSON record here")
    a = ap.parse_args()
    import pebbledem

    t0 = time.perf_counter()
    rows = []
    settings = [(b, 0.0) for b in (0.0, 0.1, 0.3, 0.7)] + [(0.0, x) for x in (0.05, 0.7)]
    for critical in ("per-disk", "system"):
        for div in (1, 4, 16):
            for beta, alpha in settings:
                rows.append(disk_disk(beta, alpha, critical, div))
                rows.append(disk_cutter(beta, alpha, critical, div))
    out = {"benchmark": "impact", "radius_m": R, "material": "sandstone-calibrated", "rows": rows,
           "wall_seconds": time.perf_counter() - t0, "pebbledem_version": pebbledem.__version__}
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
