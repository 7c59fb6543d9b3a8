"""Two builds of pebbledem on the same machine in the same run: the engine
benchmark (9,000 disks, 3,000 steps, 1 and 2 threads) and the quick T-4 cut
(2 threads), alternating baseline and candidate so that both see the same
machine state; reports each build's medians, the candidate / baseline
ratios and whether the final states are bit-identical.

    # a baseline build: git worktree add ../base OLD && (cd ../base && python3 -m venv .venv && .venv/bin/pip install .)
    python benches/instruments/compare_builds.py --baseline ../base/.venv/bin/python --candidate .venv/bin/python [--rounds 3]

With ``--competitor`` a busy process runs beside the measurements (the
two-thread engine shares its cores with it, as on a loaded machine).

Prints one JSON line per measurement and a final JSON summary.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

# Runs inside each build's interpreter: one measurement, one JSON line.
PROBE = r"""
import json, sys, time
what = sys.argv[1]
if what == "engine":
    from pebbledem import _core
    r = _core.bench(9000, 3000, int(sys.argv[2]), 1)
    print(json.dumps({"rate": r["particle_steps_per_s"], "checksum": r["state_checksum"]}))
else:
    import pebbledem.engine as eng
    from pebbledem.cutting import CASES, CutConfig, run_cut
    try:
        from pebbledem.cutting import QUICK
    except ImportError:  # builds before the restructure kept it in the CLI
        from pebbledem.cli import QUICK
    last = {}
    run0 = eng.Simulation.run
    def run(self, *a, **k):
        last["sim"] = self
        return run0(self, *a, **k)
    eng.Simulation.run = run
    cfg = CutConfig(**(CASES["T-4"] | {"name": "T-4"} | QUICK | {"threads": 2}))
    t0 = time.perf_counter()
    run_cut(cfg, None, progress=False)
    print(json.dumps({"seconds": time.perf_counter() - t0, "checksum": f"{last['sim'].state_checksum():016x}"}))
"""


def probe(python: str, *args: str) -> dict:
    out = subprocess.run([python, "-c", PROBE, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", required=True, help="python of the baseline build")
    ap.add_argument("--candidate", required=True, help="python of the candidate build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-cut", action="store_true", help="engine benchmark only")
    ap.add_argument("--competitor", action="store_true",
                    help="run a busy process beside the measurements (one spinning Python loop: a shared vCPU)")
    a = ap.parse_args()
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if a.competitor else None
    try:
        run(a)
    finally:
        if busy is not None:
            busy.kill()


def run(a: argparse.Namespace) -> None:
    builds = {"baseline": a.baseline, "candidate": a.candidate}
    rows: dict[str, dict[str, list]] = {b: {"engine_1": [], "engine_2": [], "cut": []} for b in builds}
    sums: dict[str, dict[str, set]] = {b: {"engine": set(), "cut": set()} for b in builds}
    for k in range(a.rounds):
        for b, py in builds.items():
            for th in (1, 2):
                r = probe(py, "engine", str(th))
                rows[b][f"engine_{th}"].append(r["rate"])
                sums[b]["engine"].add(r["checksum"])
                print(json.dumps({"round": k, "build": b, "engine_threads": th} | r), flush=True)
            if not a.no_cut:
                r = probe(py, "cut")
                rows[b]["cut"].append(r["seconds"])
                sums[b]["cut"].add(r["checksum"])
                print(json.dumps({"round": k, "build": b, "cut": "T-4 quick"} | r), flush=True)
    med = {b: {k: statistics.median(v) for k, v in rows[b].items() if v} for b in builds}
    out = {
        "benchmark": "compare_builds", "rounds": a.rounds, "medians": med,
        "ratio_engine_1_thread": med["candidate"]["engine_1"] / med["baseline"]["engine_1"],
        "ratio_engine_2_threads": med["candidate"]["engine_2"] / med["baseline"]["engine_2"],
        "checksums": {b: {k: sorted(v) for k, v in sums[b].items()} for b in builds},
        "bit_identical": sums["baseline"] == sums["candidate"],
        "competitor": a.competitor,
    }
    if not a.no_cut:
        out["ratio_quick_cut_seconds"] = med["candidate"]["cut"] / med["baseline"]["cut"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    sys.exit(main())
