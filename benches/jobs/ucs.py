"""UCS benchmarks (issue 4). Prints JSON.

    python benches/jobs/ucs.py single        # one UCS of the 50 x 100 mm sample (target < 60 s)
    python benches/jobs/ucs.py quasistatic   # peak at the default 0.025 vs 0.0125 m/s per platen (target < 2%)
    python benches/jobs/ucs.py table2        # Table 2 as-is against Table 1, sandstone and gravel
    python benches/jobs/ucs.py gravel-dt     # 40% gravel cores with and without the gravel density matched
"""

from __future__ import annotations

import json
import sys
import time

from pebbledem.sample import SampleConfig, make_sample
from pebbledem.lab import UcsConfig, quasi_static_ratio, run_ucs

TABLE1 = {"sandstone": (33.10e6, 8.25e9, 0.33), "gravel": (203.45e6, 70.47e9, 0.177)}


def single() -> dict:
    t = time.perf_counter()
    s = make_sample(SampleConfig(seed=1))
    setup = time.perf_counter() - t
    res = run_ucs(UcsConfig(seed=1), sample=s, progress=False)
    return {"benchmark": "ucs-single", "sample_seconds": setup, "ucs_seconds": res.summary["wall_seconds"], "target_seconds": 60,
            "particles": res.summary["particles"], "steps": res.summary["steps"], "ucs_pa": res.summary["ucs_pa"],
            "youngs_modulus_pa": res.summary["youngs_modulus_pa"], "poisson_ratio": res.summary["poisson_ratio"]}


def quasistatic() -> dict:
    return {"benchmark": "ucs-quasistatic"} | quasi_static_ratio(UcsConfig(seed=1))


def table2() -> dict:
    rows = []
    for name in ("sandstone", "gravel"):
        s = make_sample(SampleConfig(seed=1, matrix=name))
        r = run_ucs(UcsConfig(seed=1), sample=s, progress=False).summary
        u, e, nu = TABLE1[name]
        rows.append({"material": name, "ucs_pa": r["ucs_pa"], "youngs_modulus_pa": r["youngs_modulus_pa"], "poisson_ratio": r["poisson_ratio"],
                     "table1_ucs_pa": u, "table1_youngs_modulus_pa": e, "table1_poisson_ratio": nu,
                     "ucs_error_pct": 100 * (r["ucs_pa"] / u - 1), "E_error_pct": 100 * (r["youngs_modulus_pa"] / e - 1), "wall_seconds": r["wall_seconds"]})
    return {"benchmark": "ucs-table2-as-is", "rows": rows}


def gravel_dt() -> dict:
    """What matching the gravel's time step to the matrix's (the study default) changes."""
    from pebbledem.sample import GRAVEL, MATRIX
    from pebbledem.lab import dt_matching_density_scale

    rows = []
    for seed in (1, 2):
        s = make_sample(SampleConfig(seed=seed, gravel=0.4, matrix="sandstone-calibrated", gravel_material="gravel-calibrated"))
        k = dt_matching_density_scale(s.materials[MATRIX], s.materials[GRAVEL])
        for scale in (1.0, k):
            r = run_ucs(UcsConfig(seed=seed, gravel_density_scale=scale), sample=s, progress=False).summary
            rows.append({"seed": seed, "gravel_density_scale": scale} | {key: r[key] for key in (
                "ucs_pa", "youngs_modulus_pa", "poisson_ratio", "cracks_tensile", "cracks_shear", "dt_s", "steps", "wall_seconds")})
            print(json.dumps(rows[-1]), flush=True)
    diffs = []
    for a, b in zip(rows[::2], rows[1::2]):
        diffs.append({"seed": a["seed"]} | {f"{key}_change_pct": 100 * (b[key] / a[key] - 1)
                                            for key in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "steps", "wall_seconds")})
    return {"benchmark": "ucs-gravel-dt-match", "rows": rows, "changes": diffs}


if __name__ == "__main__":
    which = sys.argv[1] if len(sys.argv) > 1 else "single"
    print(json.dumps({"single": single, "quasistatic": quasistatic, "table2": table2, "gravel-dt": gravel_dt}[which](), indent=2))
