"""Instructions a step, counted by callgrind: a figure that does not move
with the machine's load, for comparing builds on a noisy machine.

    python benches/instruments/instructions.py                      # the working tree
    python benches/instruments/instructions.py --baseline 711c51e   # and a commit, same run

Builds `examples/quickbench` of each tree with `-C target-cpu=haswell`
(AVX2, no AVX-512: valgrind 3.19 does not decode EVEX instructions; the
project's own build is for x86-64-v2, `.cargo/config.toml`) into its own target folder,
saves one bonded packing (the engine bench's, about `--particles` disks)
with the working tree's build, and runs each build under
`valgrind --tool=callgrind` from that state for two step counts. The
difference over the extra steps is the step's count alone (loading and
set-up cancel): total instructions and the pair pass's and the motion
pass's (the stepping closure) per particle-step, and the final-state
checksum of each build (equal when the builds agree bit for bit).

Instructions are not seconds (a cache miss costs more than an add), so read
the counts beside a timed benchmark (`benches/instruments/compare_builds.py`); their
use is that they repeat to the instruction on any load. Prints one JSON line
per build and step count, then a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FLAGS = "-C target-cpu=haswell"
# Function names in callgrind_annotate's output: the pair pass and the
# closure that runs a step's tickets (the motion pass inlined in it).
PARTS = {"pair_pass": "disk_disk::pair_pass", "step": "Simulation>::segment::{{closure}}"}


def build(tree: Path) -> Path:
    """The quickbench binary of `tree`, built for callgrind."""
    target = tree / "target" / "callgrind"
    env = dict(os.environ, RUSTFLAGS=FLAGS)
    subprocess.run(["cargo", "build", "--release", "--example", "quickbench", "--target-dir", str(target)],
                   cwd=tree, env=env, check=True)
    return target / "release" / "examples" / "quickbench"


def count(binary: Path, particles: int, steps: int, state: Path) -> dict:
    """Instructions of one run of `steps` steps from `state`, by function."""
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "callgrind.out"
        run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(binary),
                              str(particles), str(steps), "1", str(state)], capture_output=True, text=True, check=True)
        last = json.loads(run.stdout.strip().splitlines()[-1])
        ann = subprocess.run(["callgrind_annotate", str(out)], capture_output=True, text=True, check=True).stdout
    return {"steps": steps, **parse_annotate(ann), "particles": last["particles"], "checksum": str(last["checksum"])}


def parse_annotate(text: str) -> dict:
    """The program's total and each of `PARTS` (summed over its lines) from
    `callgrind_annotate`'s function table."""
    total = int(re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", text).group(1).replace(",", ""))
    parts = {}
    for key, name in PARTS.items():
        line = r"^\s*([\d,]+) \([\d. %]+\)\s+.*?" + re.escape(name) + r"(?=\s|$)"
        parts[key] = sum(int(m.group(1).replace(",", "")) for m in re.finditer(line, text, re.M))
    return {"total": total, **parts}


def measure(tree: Path, label: str, particles: int, state: Path, s0: int, s1: int) -> dict:
    binary = build(tree)
    if not state.exists():
        subprocess.run([str(binary), str(particles), "1", "1", str(state)], check=True, capture_output=True)
    a, b = count(binary, particles, s0, state), count(binary, particles, s1, state)
    for r in (a, b):
        print(json.dumps({"build": label} | r), flush=True)
    n = b["particles"]
    per = {k: (b[k] - a[k]) / ((s1 - s0) * n) for k in ("total", *PARTS)}
    return {"build": label, "particles": n, "instructions_per_particle_step": per, "checksum": b["checksum"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="a commit to compare with (checked out beside, in a temporary worktree)")
    ap.add_argument("--particles", type=int, default=9000)
    ap.add_argument("--steps", type=int, nargs=2, default=[20, 120], metavar=("FEW", "MORE"))
    a = ap.parse_args()
    if not shutil.which("valgrind"):
        sys.exit("instructions.py: valgrind is not installed (Debian: apt install valgrind)")
    if a.particles < 10 or not 0 <= a.steps[0] < a.steps[1]:
        sys.exit(f"instructions.py: --particles {a.particles} (at least 10) or --steps {a.steps} (FEW < MORE) out of range")
    with tempfile.TemporaryDirectory() as d:
        state = Path(d) / "packing.bin"
        rows = [measure(ROOT, "working tree", a.particles, state, *a.steps)]
        if a.baseline:
            sha = subprocess.run(["git", "rev-parse", a.baseline], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.strip()
            wt = Path(d) / f"base-{sha[:10]}"
            subprocess.run(["git", "worktree", "add", "--detach", str(wt), sha], cwd=ROOT, check=True, capture_output=True)
            try:
                rows.append(measure(wt, sha[:10], a.particles, state, *a.steps))
            finally:
                subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT, check=True)
    summary = {"bench": "instructions", "flags": FLAGS, "builds": rows}
    if len(rows) == 2:
        new, old = (r["instructions_per_particle_step"] for r in rows)
        summary["ratio_working_tree_to_baseline"] = {k: new[k] / old[k] for k in new if old[k]}
        summary["same_final_state"] = rows[0]["checksum"] == rows[1]["checksum"]
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
