"""What the cutter's vertical inertia does to a cut. Prints JSON, a line per run.

T-1 and T-4 at quick size on rocks 1-3 with the cutter's own mass (0.41 kg on
the 1 m slice), and T-1 with ten and a hundred times it and with the own mass
and a normal dashpot of 0.3 on its contacts; the argued default (82.3 kg) is
the quick ensemble's (`pebbledem cases --quick --seeds 1 2 3`). Two worker
processes of one thread each (results do not depend on it):

    python benches/studies/vertical_inertia.py > vertical-inertia.jsonl
"""

from __future__ import annotations

import json
import tempfile
from concurrent.futures import ProcessPoolExecutor

from pebbledem.cutting import CASES, QUICK, CutConfig, run_cut

#: The summary figures each run reports.
KEYS = ("vcy_std", "vcx_std", "stick_fraction_cutter", "mean_depth_m", "thrust_mean", "thrust_std", "mean_force_y_n",
        "mse_pa", "contact_fraction", "escaped_particles", "wall_seconds", "stick_slip_severity")


def one(job: tuple) -> dict:
    label, case, seed, over = job
    cfg = CutConfig(**(CASES[case] | QUICK | {"name": case, "seed": seed, "threads": 1} | over))
    with tempfile.TemporaryDirectory() as d:
        s = run_cut(cfg, out=d, progress=False)
    return {"label": label, "case": case, "seed": seed} | {k: s[k] for k in KEYS}


def jobs() -> list[tuple]:
    m = CutConfig().cutter_mass
    out = []
    for seed in (1, 2, 3):
        out += [("own mass", "T-1", seed, {"vertical_mass": m}),
                ("own mass x10", "T-1", seed, {"vertical_mass": 10 * m}),
                ("own mass x100", "T-1", seed, {"vertical_mass": 100 * m}),
                ("own mass, dashpot 0.3", "T-1", seed, {"vertical_mass": m, "contact_damping": 0.3}),
                ("own mass", "T-4", seed, {"vertical_mass": m})]
    return out


if __name__ == "__main__":
    with ProcessPoolExecutor(2) as ex:
        for r in ex.map(one, jobs()):
            print(json.dumps(r), flush=True)
