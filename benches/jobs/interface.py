"""Interface benchmarks (issue 19). Prints JSON.

    python benches/jobs/interface.py calibrate OUT      # calibrate --target interface (paper Fig. 8 at 40%), target < 30 min
    python benches/jobs/interface.py study OUT [IFACE]  # the full gravel study (0-45%, seeds 1-3, 50 x 100 mm), target < 20 min
    python benches/jobs/interface.py dt-match [IFACE]   # 40% cores, seeds 1 and 2, with and without the gravel density matching

IFACE: the interface (preset or FILE.toml[:NAME]; default the shipped
calibrated one when present). Two worker processes of one thread each.
"""

from __future__ import annotations

import json
import sys
import time

from pebbledem.materials import preferred


def calibrate(out: str) -> dict:
    from pebbledem.interface import InterfaceTargets, calibrate_interface

    t = time.perf_counter()
    r = calibrate_interface(InterfaceTargets(), out)
    return {"benchmark": "interface-calibrate", "seconds": time.perf_counter() - t, "target_seconds": 1800} | r


def study(out: str, interface: str | None = None) -> dict:
    from pebbledem.study import StudyConfig, run_study

    t = time.perf_counter()
    s = run_study(StudyConfig(interface=interface or preferred("interface")), out)
    return {"benchmark": "gravel-study", "seconds": time.perf_counter() - t, "target_seconds": 1200, "interface": interface or preferred("interface"),
            "trends": s["trends"], "bounds": s["bounds"], "table": s["table"], "failed": s["failed"]}


def dt_match(interface: str | None = None) -> dict:
    from pebbledem.sample import GRAVEL, MATRIX, SampleConfig, make_sample
    from pebbledem.density_scaling import dt_matching_density_scale
    from pebbledem.lab import UcsConfig, run_ucs

    iface = interface or preferred("interface")
    rows = []
    for seed in (1, 2):
        s = make_sample(SampleConfig(seed=seed, gravel=0.4, matrix=preferred("sandstone"), gravel_material=preferred("gravel"), interface=iface))
        k = dt_matching_density_scale(s.materials[MATRIX], s.materials[GRAVEL])
        for scale in (1.0, k):
            r = run_ucs(UcsConfig(seed=seed, gravel_density_scale=scale), sample=s, progress=False).summary
            rows.append({"seed": seed, "gravel_density_scale": scale} | {key: r[key] for key in (
                "ucs_pa", "youngs_modulus_pa", "cracks_by_material", "dt_s", "steps", "wall_seconds")})
            print(json.dumps(rows[-1]), flush=True)
    diffs = [{"seed": rows[2 * i]["seed"], "peak_change_pct": 100 * (rows[2 * i + 1]["ucs_pa"] / rows[2 * i]["ucs_pa"] - 1),
              "E_change_pct": 100 * (rows[2 * i + 1]["youngs_modulus_pa"] / rows[2 * i]["youngs_modulus_pa"] - 1)} for i in range(2)]
    return {"benchmark": "ucs-gravel-dt", "interface": iface, "rows": rows, "matched_against_unmatched": diffs}


if __name__ == "__main__":
    which = sys.argv[1] if len(sys.argv) > 1 else ""
    if which == "calibrate":
        print(json.dumps(calibrate(sys.argv[2]), indent=1))
    elif which == "study":
        print(json.dumps(study(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None), indent=1))
    elif which == "dt-match":
        print(json.dumps(dt_match(sys.argv[2] if len(sys.argv) > 2 else None), indent=1))
    else:
        sys.exit("usage: interface.py calibrate OUT | study OUT [IFACE] | dt-match [IFACE]")
