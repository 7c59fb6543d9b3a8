"""The paper's case set T-1 … T-4 on one or several rocks: each finished run
reused, seed means, the cross-case table and figures, and the paper's claims
checked (:mod:`pebbledem.paper.claims`)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._core import InputError
from ..io import write_json
from ..paper.claims import cutting_claims
from .config import CutConfig, load_case
from .figures import plot_cases
from .run import run_cut

__all__ = ["TABLE_KEYS", "run_cases"]


#: Summary figures of the cross-case table (means over seeds when several).
TABLE_KEYS = ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes", "stick_slip_severity", "vcx_std",
              "vcy_std", "thrust_mean", "thrust_std", "mse_pa", "mean_depth_m", "cracks_tensile", "cracks_shear",
              "fragments", "stripped_gravels")


def run_cases(names: list[str], out: str | Path, base: dict | None = None, progress: bool = True,
              seeds: list[int] | None = None) -> dict:
    """Runs named cases (T-1 … T-4) into ``out/<case>/`` (a case already there
    is reused), then the cross-case figures (paper Fig. 15, 16) and table.

    With several ``seeds`` every case runs on each seed's rock, into
    ``out/<case>/seed-<s>/``, and the table and the claims use the seed means
    (with their standard deviations beside them): one cut of a bouncing cutter
    is chaotic, and a single rock cannot tell two cases apart
    (docs/cutting.md)."""
    out = Path(out)
    seeds = list(seeds) if seeds else [int((base or {}).get("seed", 1))]
    if len(set(seeds)) != len(seeds):
        raise InputError(f"invalid input `seeds` = {seeds}: each seed once")
    rows = []
    for name in names:
        runs = []
        for seed in seeds:
            d = out / name if len(seeds) == 1 else out / name / f"seed-{seed}"
            if (d / "summary.json").exists():
                runs.append(json.loads((d / "summary.json").read_text()))
                continue
            fields = (base or {}) | load_case(name) | {"seed": seed}
            runs.append(run_cut(CutConfig.from_dict(fields, f"case {name}"), out=d, progress=progress))
        rows.append(_seed_mean(runs))
    plot_cases(out, rows)
    table = [{k: r[k] for k in ("case", "q_h", "q_v", "seeds") + TABLE_KEYS}
             | {f"{k}_seed_std": r[f"{k}_seed_std"] for k in TABLE_KEYS if f"{k}_seed_std" in r} for r in rows]
    claims = cutting_claims({r["case"]: r for r in rows})
    write_json(out / "cases.json", {"seeds": seeds, "table": table, "claims": claims})
    return {"seeds": seeds, "table": table, "claims": claims}


def _seed_mean(runs: list[dict]) -> dict:
    """One row for a case: its summary when one seed ran, else the seed means of
    the table figures and quartiles, with ``<key>_seed_std`` beside each figure."""
    row = dict(runs[0]) | {"seeds": [r["seed"] for r in runs]}
    if len(runs) == 1:
        return row
    for k in TABLE_KEYS:
        v = np.array([r[k] if r[k] is not None else np.nan for r in runs], dtype=float)
        row[k] = float(np.nanmean(v)) if np.isfinite(v).any() else None
        row[f"{k}_seed_std"] = float(np.nanstd(v, ddof=1)) if np.isfinite(v).sum() > 1 else None
    for k in ("vcx_quartiles", "vcy_quartiles"):
        row[k] = np.mean([r[k] for r in runs], axis=0).tolist()
    return row
