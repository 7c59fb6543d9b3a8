"""Checkpoint benchmark (issue 8): cost of one checkpoint of the full-size
cutting rock (200 x 40 mm, about 14,000 disks), the share of run time it costs
at one checkpoint every 60 s, and the time to resume from it. Prints JSON.

    python benches/jobs/checkpoint.py
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

from pebbledem.checkpoint import read_checkpoint, write_checkpoint
from pebbledem.cutting import CutConfig, run_cut


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        ck = Path(d) / "ck.h5"
        cfg = CutConfig(cut_length=0.004, seed=1)
        t = time.perf_counter()
        s = run_cut(cfg, progress=False, checkpoint=ck, checkpoint_every_steps=400, checkpoint_every_seconds=0)
        wall = time.perf_counter() - t
        per = s["checkpoint_seconds"] / max(s["checkpoints_written"], 1)
        t = time.perf_counter()
        core, meta, series = read_checkpoint(ck)
        load = time.perf_counter() - t
        t = time.perf_counter()
        run_cut(cfg, progress=False, checkpoint=ck, resume=True, checkpoint_every_seconds=0)
        resume_total = time.perf_counter() - t
        size = ck.stat().st_size
        # A raw write of the same state, for the record.
        t = time.perf_counter()
        write_checkpoint(Path(d) / "again.h5", core.to_state_bytes(), meta, series)
        raw = time.perf_counter() - t
    print(json.dumps({
        "benchmark": "checkpoint", "particles": s["particles"], "checkpoints": s["checkpoints_written"],
        "seconds_per_checkpoint": per, "raw_write_seconds": raw, "checkpoint_bytes": size,
        "cost_share_at_60s_interval": per / 60.0, "target_cost_share": 0.03,
        "load_seconds": load, "resume_run_seconds_incl_sample_regeneration": resume_total, "target_resume_seconds": 5.0,
        "run_wall_seconds": wall,
    }, indent=2))


if __name__ == "__main__":
    main()
