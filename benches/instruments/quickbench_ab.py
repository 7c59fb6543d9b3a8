"""Two builds of the engine timed in alternation from saved states: the
working tree against a commit, on one machine in one run, at one or more
sizes. For a noisy machine: many short paired rounds, the order swapped
every round, and the median of the paired ratios as the figure.

    python benches/instruments/quickbench_ab.py --baseline 3766a80                 # 9,000 disks, 1 thread
    python benches/instruments/quickbench_ab.py --baseline 3766a80 --threads 2 \\
        --size 9000:2000 --size 1000000:60:/tmp/s1m.bin                # and the 1M cost ratio

Builds `examples/quickbench` of each tree (the project's own
`.cargo/config.toml` build) into `target/quickbench-ab` of that tree. Each
`--size N:STEPS[:STATE]` runs STEPS steps from a saved bonded packing of
about N disks (the engine bench's): STATE when that file exists (both
builds must read its state format), else one packed
here by each build (and kept at STATE when given, by the candidate's build
then; a million disks take minutes to pack). Prints one JSON line per run, then a
JSON summary: each build's median rate per size (M particle-steps/s), the
median paired ratio candidate / baseline per size, each build's median
cost ratio of the largest size to the smallest (per particle-step),
whether both builds ended every size on the same state, and each build's
median context switches a run per size (a two-thread run with thousands
spent its time parked or descheduled: such runs ran at about one thread's
rate).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def build(tree: Path) -> Path:
    """The quickbench binary of `tree`, built with the tree's own flags."""
    target = tree / "target" / "quickbench-ab"
    subprocess.run(["cargo", "build", "--release", "--example", "quickbench", "--target-dir", str(target)],
                   cwd=tree, check=True)
    return target / "release" / "examples" / "quickbench"


def parse_size(text: str) -> tuple[int, int, str | None]:
    parts = text.split(":")
    if len(parts) not in (2, 3) or not all(p.isdigit() for p in parts[:2]) or int(parts[0]) < 10 or int(parts[1]) < 1:
        raise argparse.ArgumentTypeError(f"--size {text!r}: want N:STEPS[:STATE], N >= 10 disks, STEPS >= 1")
    return int(parts[0]), int(parts[1]), parts[2] if len(parts) == 3 else None


def prepare_states(binary: Path, sizes: list[tuple[int, int, str | None]], scratch: Path) -> list[Path]:
    """The saved state of each size: its STATE when that file exists, else a
    bonded packing of about N disks packed by `binary` (written to STATE
    when given, else into `scratch`)."""
    states = []
    for n, _, given in sizes:
        state = Path(given) if given else scratch / f"packing-{n}.bin"
        if not state.exists():
            subprocess.run([str(binary), str(n), "1", "1", str(state)], check=True, capture_output=True)
        states.append(state)
    return states


def run(binary: Path, n: int, steps: int, threads: int, state: Path) -> dict:
    """One run of the quickbench binary: its JSON line, plus
    `context_switches`, the run's voluntary and involuntary context switches
    (all its threads, from `getrusage`). A two-thread run with thousands of
    them spent its time parked or descheduled (such runs, in every build,
    ran at about one thread's rate on an idle machine)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([str(binary), str(n), str(steps), str(threads), str(state)], capture_output=True, text=True,
                         check=True).stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = json.loads(out.strip().splitlines()[-1])
    res["context_switches"] = (after.ru_nvcsw - before.ru_nvcsw) + (after.ru_nivcsw - before.ru_nivcsw)
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="the commit to compare with (built in a temporary worktree)")
    ap.add_argument("--size", type=parse_size, action="append", metavar="N:STEPS[:STATE]",
                    help="disks, steps and optionally a saved state (repeatable; default 9000:2000)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=8)
    a = ap.parse_args()
    if a.threads < 1 or a.rounds < 1:
        sys.exit(f"quickbench_ab.py: --threads {a.threads} and --rounds {a.rounds} must be at least 1")
    sizes = a.size or [(9000, 2000, None)]
    sha = subprocess.run(["git", "rev-parse", a.baseline], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout.strip()
    with tempfile.TemporaryDirectory() as d:
        wt = Path(d) / f"base-{sha[:10]}"
        subprocess.run(["git", "worktree", "add", "--detach", str(wt), sha], cwd=ROOT, check=True, capture_output=True)
        try:
            builds = {"candidate": build(ROOT), "baseline": build(wt)}
            # Each build packs its own states (the packing is deterministic:
            # the same disks when the packer did not change, which the final
            # checksums show), so builds of different state formats compare.
            states = {}
            for name, binary in builds.items():
                (Path(d) / name).mkdir()
                states[name] = prepare_states(binary, sizes, Path(d) / name)
            rows = []
            for r in range(a.rounds):
                order = ["candidate", "baseline"] if r % 2 == 0 else ["baseline", "candidate"]
                for name in order:
                    for (n, steps, _), state in zip(sizes, states[name]):
                        res = run(builds[name], n, steps, a.threads, state)
                        row = {"round": r, "build": name, "particles": res["particles"], "steps": steps,
                               "threads": a.threads, "mps": res["mps"], "checksum": str(res["checksum"]),
                               "context_switches": res["context_switches"]}
                        rows.append(row)
                        print(json.dumps(row), flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT, check=True)
    summary: dict = {"bench": "quickbench_ab", "baseline": sha[:10], "threads": a.threads, "rounds": a.rounds,
                     "unit": "M particle-steps/s", "sizes": {}}
    counts = sorted({row["particles"] for row in rows})
    for p in counts:
        pick = {b: [row for row in rows if row["particles"] == p and row["build"] == b] for b in builds}
        ratios = [c["mps"] / b["mps"] for c, b in zip(pick["candidate"], pick["baseline"])]
        summary["sizes"][str(p)] = {
            "median_baseline": statistics.median(row["mps"] for row in pick["baseline"]),
            "median_candidate": statistics.median(row["mps"] for row in pick["candidate"]),
            "median_paired_ratio": statistics.median(ratios),
            "candidate_faster_rounds": sum(x > 1 for x in ratios),
            "median_context_switches": {b: statistics.median(row["context_switches"] for row in pick[b]) for b in builds},
            "same_final_state": len({row["checksum"] for row in pick["baseline"] + pick["candidate"]}) == 1,
        }
    if len(counts) > 1:
        small, large = counts[0], counts[-1]
        summary["cost_ratio_largest_to_smallest"] = {}
        for b in builds:
            per_round = {}
            for row in rows:
                if row["build"] == b and row["particles"] in (small, large):
                    per_round.setdefault(row["round"], {})[row["particles"]] = row["mps"]
            summary["cost_ratio_largest_to_smallest"][b] = statistics.median(
                v[small] / v[large] for v in per_round.values())
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
