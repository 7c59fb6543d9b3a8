"""Does the medium size (``--medium``: 140 x 30 mm, 100 mm of cut, 5.6
periods of the horizontal chain) give the full size's figures? Compares the
cuts of a medium ``cases`` run with a full-size ``cases`` run of the same
cases and inputs (the full-size ones banked, e.g. ``paper-full``), figure by
figure: each size's mean and rock-to-rock standard deviation over its rocks,
the difference of the means, and whether it lies within the full size's
rock-to-rock spread (|medium mean - full mean| <= the full size's standard
deviation). The rocks of the two sizes are different samples (a seed draws a
rock of its size), so the comparison is of the two ensembles, not paired.
Also the per-cut cost of each size (wall seconds, steps, disks).

The summaries' measuring window starts at 10% of the cut's length, so it
starts at another distance at each size (10 mm of a medium cut, 16 mm of a
full one). ``--window-from X`` recomputes the medium cuts' figures from
their stored series (``cut.h5``, :func:`pebbledem.cutting.metrics.window_figures`)
over the records with the cutter past X metres, so that both sizes are
measured from the same place (X = 0.016: the full cut's window).

    python benches/studies/medium_size.py --medium DIR --full benches/results/paper-full/cutting \
        --out benches/results/medium-size/comparison-summary-windows.json
    python benches/studies/medium_size.py --medium DIR --full benches/results/paper-full/cutting --window-from 0.016

Prints the comparison as JSON and writes it to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from pebbledem.io import write_json

#: The figures compared (summary keys) and their units for the table.
FIGURES = {
    "contact_fraction": "",
    "mean_depth_m": "m",
    "stick_fraction_cutter": "",
    "stick_slip_severity": "",
    "vcx_std": "m/s",
    "vcy_std": "m/s",
    "thrust_mean": "N",
    "thrust_std": "N",
    "mse_pa": "Pa",
    "mean_force_y_n": "N",
}
#: Inputs that may differ between the two runs (the size, and how the run was made).
SIZE_KEYS = {"rock_width", "rock_height", "cut_length", "threads", "matrix", "name"}


def summaries(root: Path, window_from: float | None = None) -> dict[str, dict[int, dict]]:
    """case -> seed -> summary of a ``cases`` run's folder; with
    ``window_from`` (m) its series figures recomputed over the records with
    the cutter past that distance."""
    out: dict[str, dict[int, dict]] = {}
    for f in sorted(root.glob("*/seed-*/summary.json")):
        s = json.loads(f.read_text())
        if window_from is not None:
            s = s | rewindowed(f.parent, s, window_from)
        out.setdefault(s["case"], {})[int(s["seed"])] = s
    return out


def rewindowed(run: Path, s: dict, window_from: float) -> dict:
    import h5py

    from pebbledem.cutting.config import CutConfig
    from pebbledem.cutting.metrics import window_figures

    cfg = CutConfig.from_dict(s["config"], f"{run}")
    with h5py.File(run / "cut.h5", "r") as f:
        ts = {k: f["series"][k][:] for k in f["series"]}
    return window_figures(cfg, ts, ts["x_c"] >= window_from)


def spread(values: list[float]) -> dict:
    return {"mean": statistics.fmean(values), "std": statistics.stdev(values) if len(values) > 1 else 0.0,
            "values": values}


def compare(medium: dict[str, dict[int, dict]], full: dict[str, dict[int, dict]]) -> dict:
    rows = []
    for case in sorted(set(medium) & set(full)):
        m, f = medium[case], full[case]
        a, b = next(iter(m.values()))["config"], next(iter(f.values()))["config"]
        # A field one run predates is not compared (it was added with the default that kept the behaviour).
        differ = sorted(k for k in set(a) & set(b) if k not in SIZE_KEYS and a[k] != b[k])
        for key, unit in FIGURES.items():
            mv = [s[key] for s in m.values() if s.get(key) is not None]
            fv = [s[key] for s in f.values() if s.get(key) is not None]
            if len(mv) < 2 or len(fv) < 2:
                continue
            ms, fs = spread(mv), spread(fv)
            d = ms["mean"] - fs["mean"]
            rows.append({"case": case, "figure": key, "unit": unit, "medium": ms, "full": fs, "difference": d,
                         "difference_in_full_std": d / fs["std"] if fs["std"] > 0 else None,
                         "within_full_spread": abs(d) <= fs["std"], "inputs_that_differ": differ})
    cost = {}
    for name, runs in (("medium", medium), ("full", full)):
        cuts = [s for by in runs.values() for s in by.values()]
        cost[name] = {"cuts": len(cuts), "disks": statistics.fmean(s["particles"] for s in cuts),
                      "steps": statistics.fmean(s["steps"] for s in cuts),
                      "wall_seconds_median": statistics.median(s["wall_seconds"] for s in cuts),
                      "simulated_time_s": statistics.fmean(s["simulated_time_s"] for s in cuts)}
    return {"rows": rows, "within": sum(r["within_full_spread"] for r in rows), "figures": len(rows), "cost": cost}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--medium", required=True, type=Path, help="a `cases --medium` folder")
    ap.add_argument("--full", required=True, type=Path, help="a full-size `cases` folder of the same cases and inputs")
    ap.add_argument("--window-from", type=float, default=None, metavar="X",
                    help="recompute the medium cuts' figures over the cutter past X m (from their cut.h5)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    r = compare(summaries(a.medium, a.window_from), summaries(a.full)) | {
        "medium": str(a.medium), "full": str(a.full), "medium_window_from_m": a.window_from}
    if a.out:
        write_json(a.out, r, indent=None)
    print(json.dumps(r))


if __name__ == "__main__":
    main()
