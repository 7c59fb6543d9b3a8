"""Why a cutter on the axial stage leaves the rock: the vertical momentum of
the cutter and the bottom-hole assembly over a finished cut.

Under ``--axial hookload`` the only vertical forces on the cutter and the
axial mass together are the rock's push up on the cutter, f_y, and the hook's
constant force F_hook down (the bit stage between the two is internal; the
cutter's 0.4 kg against the mass's tonnes carries no momentum), so the
assembly starting at rest rises by

    y_a(T) = integral over t < T of I(t) / (m_axial + m_cutter) dt,   I(t) = integral of (f_y - F_hook),

a conservation law the recorded series must keep. The rise measured is the
cutter's less the bit stage's compression f_y / k_bit (the cutter rings on
the stiff stage with a period of a few records); the two differ by the
sampling of f_y at the records. No
balance is drawn for a cut with a vertical impact (q_v > 0), a third force
the series do not hold. Both rises are averaged over the last millisecond.
Where the rock pushes up harder than the hook holds,
on average over the cut, the assembly is launched: the study reports the
mean push against the hook's force, the impulse and the assembly's speed up
at the end it gives, the predicted and measured rises and their relative
difference, the share of the records on the rock and the time of the last
contact, and the axial stage's period on the rock, 2 pi sqrt(m / k_rock)
with k_rock the mean push on the rock over the mean depth there (per metre
of slice): the time the stage needs to settle, against the cut's duration.
Reads ``cases``/``cut`` folders whose
series are kept (``cut.h5``)::

    python benches/studies/axial_bounce.py DIR [DIR ...] --out FILE.json

Prints one JSON object: a row per cut and the means per folder and case.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from pebbledem.io import write_json


def one(d: Path) -> dict:
    import h5py
    import numpy as np

    s = json.loads((d / "summary.json").read_text())
    if s.get("axial") != "hookload":
        raise SystemExit(f"{d}: axial = {s.get('axial')!r}; this study reads cuts on the hookload axial stage")
    with h5py.File(d / "cut.h5", "r") as f:
        ts = {k: f["series"][k][:] for k in ("time", "f_x", "f_y", "y_c", "depth")}
    t, fy = ts["time"], ts["f_y"]
    hook = float(s["axial_on_slice"]["hook_force"])
    mass = float(s["axial_on_slice"]["m_axial"]) + float(s["vertical_mass_kg"])
    # The impulse over the records, f_y held over each record's interval (the
    # recorder's sample of the force at the interval's end), and the axial
    # mass's rise it predicts (the cut starts at rest): the law in
    # displacement form, which the records' sampling disturbs least.
    cum = np.concatenate(([0.0], np.cumsum((fy[1:] - hook) * np.diff(t))))
    pred = np.concatenate(([0.0], np.cumsum(cum[1:] / mass * np.diff(t))))
    # The mass's rise measured: the cutter's, less the bit stage's compression
    # (f_y / k_bit, quasi-static: the cutter's 0.4 kg rings on it with a
    # period of a few records); both rises averaged over the last millisecond.
    k_bit = float(s["axial_on_slice"]["k_bit_axial"])
    last = t >= t[-1] - 1e-3
    rise_pred = float(pred[last].mean())
    rise_meas = float(ts["y_c"][last].mean() - ts["y_c"][0]) - float(fy[last].mean() - fy[0]) / k_bit
    # A vertical impact (q_v > 0) is a third force on the cutter that the
    # series do not hold: no balance is drawn for it.
    balanced = float(s["q_v"]) == 0.0
    on = (ts["f_x"] != 0.0) | (fy != 0.0)
    depth = np.where(on, ts["depth"], np.nan)
    mean_depth = float(np.nanmean(depth)) if on.any() else float("nan")
    push_on = float(fy[on].mean()) if on.any() else 0.0
    k_rock = push_on / mean_depth if mean_depth > 0 else float("nan")
    period = 2 * math.pi * math.sqrt(mass / k_rock) if k_rock > 0 else float("nan")
    return {"cut": str(d), "case": s["case"], "seed": int(s["seed"]), "hook_force_n": hook,
            "mean_push_n": float(fy.mean()), "mean_push_on_rock_n": push_on, "push_over_hook": float(fy.mean()) / hook,
            "impulse_n_s": float(cum[-1]) if balanced else None,
            "v_axial_end_m_per_s": float(cum[-1]) / mass if balanced else None,
            "rise_predicted_m": rise_pred if balanced else None, "rise_measured_m": rise_meas,
            "rise_relative_difference": (rise_meas - rise_pred) / abs(rise_pred) if balanced and rise_pred else None,
            "on_rock_share": float(on.mean()), "window_contact_fraction": s["contact_fraction"],
            "last_contact_s": float(t[on][-1]) if on.any() else None, "cut_duration_s": float(t[-1]),
            "mean_depth_on_rock_m": mean_depth, "k_rock_n_per_m": k_rock, "axial_period_on_rock_s": period,
            "cut_over_period": float(t[-1]) / period if period == period else None,
            "summary_mean_depth_m": s["mean_depth_m"], "stick_fraction_cutter": s["stick_fraction_cutter"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="cut folders, or `cases` folders holding them")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    cuts = []
    for r in a.runs:
        found = [r] if (r / "cut.h5").exists() else sorted(p.parent for p in r.glob("*/seed-*/cut.h5"))
        if not found:
            raise SystemExit(f"{r}: no cut.h5 (a cut folder or a `cases` folder of cuts whose series are kept)")
        cuts += [one(d) | {"folder": str(r)} for d in found]
    groups: dict[tuple[str, str], list[dict]] = {}
    for c in cuts:
        groups.setdefault((c["folder"], c["case"]), []).append(c)
    keys = ("push_over_hook", "on_rock_share", "window_contact_fraction", "v_axial_end_m_per_s", "rise_measured_m",
            "axial_period_on_rock_s", "cut_over_period", "rise_relative_difference")
    def mean(vals: list) -> float | None:
        vals = [v for v in vals if v is not None]
        return statistics.fmean(vals) if vals else None

    means = [{"folder": f, "case": k, "cuts": len(g)} | {key: mean([c[key] for c in g]) for key in keys}
             for (f, k), g in groups.items()]
    r = {"cuts": cuts, "means": means}
    if a.out:
        write_json(a.out, r, indent=None)
    print(json.dumps(r))


if __name__ == "__main__":
    main()
