"""Four quick cuts on a loopback Dask cluster against the local process pool:
the same T-1 … T-4 quick cuts (rock 1) on two local worker processes of one
thread each (``cases --workers 2``) and on a ``dask scheduler`` with two
single-thread ``dask worker`` processes, each in a scratch folder of its own
(``cases --scheduler``: inputs to the workers, run folders back as data, each
cut posting its checkpoints), in rounds whose order alternates. Reports each
side's wall seconds per round, the median throughput ratio (cluster /
local; ≥ 0.9 is the target), whether the summaries agree (timing aside), and
the traffic per cut (bytes in, checkpoints posted, results back).

    python benches/jobs/cluster.py                          # 2 rounds, checkpoints every 10 s
    python benches/jobs/cluster.py --out benches/results/speed/cluster-loopback.json
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time
from pathlib import Path

CASES = ["T-1", "T-2", "T-3", "T-4"]
TIMING = {"wall_seconds", "wall_seconds_before_resume", "checkpoints_written", "checkpoint_seconds", "resumed"}


def _summaries(out: Path) -> dict:
    return {c: {k: v for k, v in json.loads((out / c / "summary.json").read_text()).items() if k not in TIMING}
            for c in CASES}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--checkpoint-every", type=float, default=10.0, help="wall seconds between a cut's checkpoints")
    ap.add_argument("--out", default=None, help="write the JSON summary here too")
    a = ap.parse_args()

    from pebbledem import __version__
    from pebbledem.cluster import Loopback, connect
    from pebbledem.cutting import QUICK, run_cases

    root = Path(tempfile.mkdtemp(prefix="pebbledem-cluster-bench-"))
    walls: dict[str, list[float]] = {"local": [], "cluster": []}
    traffic, agree = [], []
    try:
        with Loopback(root / "cluster", workers=2) as lb:
            for k in range(a.rounds):
                order = ["local", "cluster"] if k % 2 == 0 else ["cluster", "local"]
                outs = {}
                for side in order:
                    out = root / f"{side}-{k}"
                    t0 = time.perf_counter()
                    if side == "local":
                        run_cases(CASES, out, dict(QUICK), progress=False, workers=2, checkpoint_every=a.checkpoint_every)
                    else:
                        ex = connect(lb.address)
                        try:
                            r = run_cases(CASES, out, dict(QUICK), progress=False, executor=ex,
                                          checkpoint_every=a.checkpoint_every)
                        finally:
                            ex.shutdown()
                        traffic += r["cluster_traffic"]
                    walls[side].append(time.perf_counter() - t0)
                    outs[side] = out
                    print(json.dumps({"round": k, "side": side, "wall_seconds": walls[side][-1]}), flush=True)
                agree.append(_summaries(outs["local"]) == _summaries(outs["cluster"]))
                for o in outs.values():
                    shutil.rmtree(o)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    med = {s: statistics.median(v) for s, v in walls.items()}
    per_cut = {k: statistics.median(t[k] for t in traffic) for k in ("input_bytes", "checkpoints_posted", "checkpoint_bytes", "result_bytes")}
    per_cut["bytes_per_checkpoint"] = (statistics.median(t["checkpoint_bytes"] / t["checkpoints_posted"] for t in traffic
                                                         if t["checkpoints_posted"]) if any(t["checkpoints_posted"] for t in traffic) else None)
    print(json.dumps(summary := {
        "benchmark": "cluster_loopback", "pebbledem": __version__, "cuts": CASES, "preset": "quick, rock 1",
        "workers": "2 processes of 1 thread each on both sides", "rounds": a.rounds,
        "checkpoint_every_s": a.checkpoint_every, "wall_seconds": walls, "median_wall_seconds": med,
        "throughput_ratio_cluster_over_local": med["local"] / med["cluster"], "summaries_agree": all(agree),
        "traffic_per_cut_median": per_cut,
    }, indent=1))
    if a.out:
        Path(a.out).write_text(json.dumps(summary, indent=1) + "\n")


if __name__ == "__main__":
    main()
