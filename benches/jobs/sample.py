"""Sample-generation benchmark (issue 3). Prints JSON with wall seconds for
the 50 x 100 mm core (target < 15 s), the 200 x 40 mm cutting rock (< 30 s),
and, with --large, a one-million-disk sample (< 10 min).

    python benches/jobs/sample.py [--large]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

from pebbledem.sample import SampleConfig, make_sample


def timed(cfg: SampleConfig) -> dict:
    t = time.perf_counter()
    s = make_sample(cfg)
    with tempfile.TemporaryDirectory() as d:
        s.save(Path(d) / "s.h5")
    return {"seconds": time.perf_counter() - t} | {k: s.report[k] for k in ("particles", "bonds", "porosity", "gravel_fraction_polygons", "floaters")}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--large", action="store_true")
    a = ap.parse_args()
    out = {"benchmark": "sample"}
    out["ucs_core_50x100mm_40pct"] = timed(SampleConfig(gravel=0.4, seed=1)) | {"target_seconds": 15}
    out["cutting_rock_200x40mm_40pct"] = timed(SampleConfig(width=0.2, height=0.04, gravel=0.4, seed=1)) | {"target_seconds": 30}
    if a.large:
        area = 1e6 * math.pi * (0.3e-3**2 + 0.3e-3 * 0.5e-3 + 0.5e-3**2) / 3 / 0.9
        w = math.sqrt(area / 2)
        out["one_million"] = timed(SampleConfig(width=w, height=2 * w, gravel=0.3, seed=1)) | {"target_seconds": 600}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
