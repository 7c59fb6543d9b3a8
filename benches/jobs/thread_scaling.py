"""One build of the engine on one and two threads and at two or more sizes,
timed in paired rounds from saved states: the two-thread speed-up and the
cost of a particle-step at a large size against a small one (issue 16's
"two threads >= 1.9x one" and "1,000,000 disks at <= 1.2x the cost of
10,000"). For a noisy machine: each round runs every (size, threads) once,
the order reversed every other round, and the figures are medians of the
ratios within rounds, never ratios of medians taken at different times.

    python benches/jobs/thread_scaling.py                                          # 9,000 disks, 1 and 2 threads
    python benches/jobs/thread_scaling.py --size 9000:2000 --size 1000000:60:/tmp/s1m.bin --rounds 8

Builds `examples/quickbench` of the working tree (the project's own build, `.cargo/config.toml`, as
`benches/instruments/quickbench_ab.py` does). `--size N:STEPS[:STATE]` as there: STATE
when that file exists, else a bonded packing of about N disks packed here
(kept at STATE when given; a million disks take minutes to pack). Prints
one JSON line per run, then a JSON summary: per size the median rate on
each thread count (M particle-steps/s) and the median paired two-thread /
one-thread ratio; per thread count the median paired cost ratio of the
largest size to the smallest (small rate / large rate: the cost of a
particle-step at the large size in units of the small one's); whether
every run of a size ended on the same state (1 and 2 threads included);
per size and thread count the median context switches a run (each row
has its own, `context_switches`).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "instruments"))
from quickbench_ab import ROOT, build, parse_size, prepare_states, run  # noqa: E402
from machine import Window, steal_fraction  # noqa: E402,F401  (steal_fraction: the name this bench has always had)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=parse_size, action="append", metavar="N:STEPS[:STATE]",
                    help="disks, steps and optionally a saved state (repeatable; default 9000:2000)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    ap.add_argument("--rounds", type=int, default=12)
    a = ap.parse_args()
    if a.rounds < 1 or any(t < 1 for t in a.threads):
        sys.exit(f"thread_scaling.py: --rounds {a.rounds} and --threads {a.threads} must be at least 1")
    sizes = a.size or [(9000, 2000, None)]
    binary = build(ROOT)
    rows = []
    with Window() as w, tempfile.TemporaryDirectory() as d:
        states = prepare_states(binary, sizes, Path(d))
        runs = [(k, t) for k in range(len(sizes)) for t in a.threads]
        for r in range(a.rounds):
            for k, t in runs if r % 2 == 0 else runs[::-1]:
                n, steps, _ = sizes[k]
                res = run(binary, n, steps, t, states[k])
                row = {"round": r, "particles": res["particles"], "steps": steps, "threads": t, "mps": res["mps"],
                       "checksum": str(res["checksum"]), "context_switches": res["context_switches"]}
                rows.append(row)
                print(json.dumps(row), flush=True)
    summary = summarise(rows, a.threads, a.rounds)
    machine = w.report()
    if "steal_fraction" in machine:
        summary["steal_fraction"] = machine["steal_fraction"]
    summary["machine"] = machine
    print(json.dumps(summary))


def summarise(rows: list[dict], threads: list[int], rounds: int) -> dict:
    """The summary of the runs `rows` (one per round, size and thread
    count): medians of rates and of the ratios within each round."""
    rate = {(row["round"], row["particles"], row["threads"]): row["mps"] for row in rows}
    counts = sorted({row["particles"] for row in rows})
    summary: dict = {"bench": "scaling", "rounds": rounds, "threads": threads, "unit": "M particle-steps/s",
                     "sizes": {}}
    lo, hi = min(threads), max(threads)
    for p in counts:
        s: dict = {f"median_{t}_threads": statistics.median(rate[r, p, t] for r in range(rounds)) for t in threads}
        if hi > lo:
            ratios = [rate[r, p, hi] / rate[r, p, lo] for r in range(rounds)]
            s[f"median_paired_ratio_{hi}_to_{lo}_threads"] = statistics.median(ratios)
            s["paired_ratios"] = sorted(ratios)
        s["same_final_state"] = len({row["checksum"] for row in rows if row["particles"] == p}) == 1
        s["median_context_switches"] = {str(t): statistics.median(row["context_switches"] for row in rows
                                                                  if row["particles"] == p and row["threads"] == t)
                                        for t in threads}
        summary["sizes"][str(p)] = s
    if len(counts) > 1:
        small, large = counts[0], counts[-1]
        summary["cost_ratio_largest_to_smallest"] = {
            str(t): statistics.median(rate[r, small, t] / rate[r, large, t] for r in range(rounds))
            for t in threads}
    return summary


if __name__ == "__main__":
    main()
