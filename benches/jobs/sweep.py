"""Sweep-runner benchmark (issue 7). Prints JSON:

- local processes: wall time of 8 quick cutting cases against the serial sum
  of their own run times (target: at most 0.6x);
- Dask: per-case overhead on a LocalCluster with 2 workers, from tiny cases
  (target: under 1 s per case).

    python benches/jobs/sweep.py
"""

from __future__ import annotations

import json
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from pebbledem.cutting import QUICK
from pebbledem.sweep import executor_for, run_sweep, validate_sweep


def main() -> None:
    out = {"benchmark": "sweep"}
    quick = dict(QUICK) | {"cut_length": 0.015}
    spec = validate_sweep({"kind": "cut", "base": quick, "grid": {"q_h": [0.0, 0.2, 0.4, 0.6], "q_v": [0.0, 0.4]}})
    with tempfile.TemporaryDirectory() as d:
        with ProcessPoolExecutor(max_workers=2) as ex:
            s = run_sweep(spec, Path(d) / "local", executor=ex, progress=False)
    out["local"] = {"cases": s["cases"], "wall_seconds": s["wall_seconds"], "serial_sum_seconds": s["serial_seconds"],
                    "ratio": s["wall_seconds"] / s["serial_seconds"], "target_ratio": 0.6}
    from distributed import LocalCluster

    tiny = {"rock_width": 0.03, "rock_height": 0.012, "cut_length": 0.004, "gravel": 0.0, "threads": 1}
    spec2 = validate_sweep({"kind": "cut", "base": tiny, "grid": {"q_h": [0.0, 0.1, 0.2, 0.3, 0.4, 0.5], "seed": [1, 2]}})
    with tempfile.TemporaryDirectory() as d, LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        ex = executor_for(cluster.scheduler_address)
        t = time.perf_counter()
        s2 = run_sweep(spec2, Path(d) / "dask", executor=ex, progress=False)
        wall = time.perf_counter() - t
        ex.shutdown()
    per_case = (wall - s2["serial_seconds"] / 2) / s2["cases"]
    out["dask"] = {"cases": s2["cases"], "wall_seconds": wall, "serial_sum_seconds": s2["serial_seconds"],
                   "overhead_seconds_per_case": per_case, "target_seconds_per_case": 1.0}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
