"""What the bond-strength spread and rolling resistance cost per simulated
second: the calibrated sandstone's specimen squeezed between platens (the
energy bench's squeeze, long enough for bonds to break and contacts to roll)
with each option on against both off, in runs whose order rotates; the
median ratio of seconds per simulated second, and each run's critical step
(rolling resistance adds a rotational stiffness, so the step may fall).

    python benches/jobs/contact_options.py               # ~9,000 disks, 2,000 steps, 5 rounds, 1 thread
    python benches/jobs/contact_options.py --out benches/results/speed/contact-options.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from energy import squeeze  # noqa: E402  (the same squeeze as the energy bench)

#: name -> the material fields it changes
OPTIONS = {"plain": {}, "spread": {"pb_ten_cv": 0.3, "pb_coh_cv": 0.3}, "rolling": {"rr_fric": 0.3},
           "both": {"pb_ten_cv": 0.3, "pb_coh_cv": 0.3, "rr_fric": 0.3}}


def main() -> None:
    from pebbledem.lab import UcsConfig
    from pebbledem.sample import make_sample

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--width", type=float, default=0.05, help="specimen width (m); height twice it")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    cfg = UcsConfig(material="sandstone-calibrated", width=a.width, height=2 * a.width)
    base = make_sample(cfg.sample_config(cfg.width, cfg.height))
    samples = {k: dataclasses.replace(base, materials=[m.replace(**ch) for m in base.materials]) for k, ch in OPTIONS.items()}
    names = list(OPTIONS)
    rows, ratios = [], {k: [] for k in names if k != "plain"}
    for rep in range(a.repeats):
        order = names[rep % len(names):] + names[:rep % len(names)]
        runs = {}
        for k in order:
            runs[k] = squeeze(samples[k], cfg, a.steps, a.threads, False, None) | {"option": k, "round": rep}
            print(json.dumps(runs[k]), flush=True)
        rows += list(runs.values())
        per = {k: r["seconds"] / (r["steps"] * r["dt_s"]) for k, r in runs.items()}
        for k in ratios:
            ratios[k].append(per[k] / per["plain"])
    first = {k: next(r for r in rows if r["option"] == k) for k in names}
    out = {"benchmark": "contact-options", "particles": rows[0]["particles"], "steps": a.steps, "threads": a.threads,
           "repeats": a.repeats, "options": OPTIONS,
           "median_cost_ratio_per_simulated_second": {k: statistics.median(v) for k, v in ratios.items()},
           "cost_ratios": ratios, "dt_s": {k: first[k]["dt_s"] for k in names},
           "breaks": {k: first[k]["breaks"] for k in names}}
    print(json.dumps(out))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
