"""Files a UCS test writes: curve.csv, ucs.h5 (with units, inputs, seed and
version), summary.json and the figures."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

from ..io import atomic_path, write_h5, write_json
from .config import UcsConfig
from .figures import plot_curve, plot_failure
from .metrics import UcsResult


def write_ucs(res: UcsResult, cfg: UcsConfig, out: Path) -> None:
    """Writes every output file of a finished test into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "curve.csv") as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "axial_strain", "axial_stress_pa", "lateral_strain"])
        for row in zip(res.time, res.strain, res.stress, res.lateral):
            w.writerow([repr(float(x)) for x in row])
    write_h5(
        out / "ucs.h5",
        kind="ucs",
        inputs=cfg.to_dict() | {"sample_config": dataclasses.asdict(res.sample.config)},
        seed=res.sample.config.seed,
        groups={
            "curve": {"time": res.time, "axial_strain": res.strain, "axial_stress": res.stress, "lateral_strain": res.lateral},
            "final": res.final | {"fragment_id": res.fragment_ids},
            "breaks": res.breaks,
            "sample": {"bonds": res.sample.bonds, "polygons": res.sample.polygons},
        },
        units={
            "time": "s", "axial_strain": "1", "axial_stress": "Pa", "lateral_strain": "1", "positions": "m",
            "velocities": "m/s", "rotations": "rad", "angular_velocities": "rad/s", "forces": "N", "moments": "N*m",
            "radii": "m", "x": "m", "y": "m",
        },
        attrs={"summary": json.dumps(res.summary)},
    )
    plot_curve(res, out / "curve.png")
    plot_failure(res, out / "failure.png")
    write_json(out / "summary.json", res.summary)
