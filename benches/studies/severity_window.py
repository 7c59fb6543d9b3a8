"""How the stick-slip figures of a cut depend on the length of the window
they are measured over. The severity index, (max v_cx - min v_cx)/(2 mean
v_cx) over the window, is an extreme: for a signal that keeps the same
statistics along the cut, its expected value grows with the window's length,
so a shorter cut gives a smaller severity without cutting any differently.
This study measures that on stored cuts: for each cut of a ``cases`` folder
whose series are kept (``cut.h5``), the figures of
:func:`pebbledem.cutting.metrics.window_figures` over windows that start at
the same place (``--from``, m of the cutter's travel) and last ``--lengths``
(m), and per case and length the mean and the values over the rocks.

    python benches/studies/severity_window.py --runs DIR --from 0.016 --lengths 0.02 0.04 0.06 0.084 \\
        --out benches/results/medium-size/severity-window.json

A window longer than a cut's travel is cut at its end (the row says how far
each window reached). Prints the table as JSON and writes it to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from pebbledem.io import write_json

#: The figures tabulated (``window_figures`` keys).
FIGURES = ("stick_slip_severity", "stick_fraction_cutter", "vcx_std", "vcx_mean")


def window_rows(runs: Path, start: float, lengths: list[float]) -> list[dict]:
    import h5py

    from pebbledem.cutting.config import CutConfig
    from pebbledem.cutting.metrics import window_figures

    per: dict[tuple[str, float], list[dict]] = {}
    for f in sorted(runs.glob("*/seed-*/summary.json")):
        if not (f.parent / "cut.h5").exists():
            continue
        s = json.loads(f.read_text())
        cfg = CutConfig.from_dict(s["config"], f"{f.parent}")
        with h5py.File(f.parent / "cut.h5", "r") as h:
            ts = {k: h["series"][k][:] for k in h["series"]}
        x = ts["x_c"]
        for length in lengths:
            inside = (x >= start) & (x < start + length)
            if inside.sum() < 2:
                continue
            fig = window_figures(cfg, ts, inside)
            per.setdefault((s["case"], length), []).append(
                {"seed": int(s["seed"]), "reached_m": float(x[inside].max())} | {k: fig[k] for k in FIGURES})
    rows = []
    for (case, length), cuts in sorted(per.items()):
        rows.append({"case": case, "from_m": start, "length_m": length, "rocks": len(cuts)}
                    | {k: {"mean": statistics.fmean(c[k] for c in cuts), "values": [c[k] for c in cuts]}
                       for k in FIGURES}
                    | {"seeds": [c["seed"] for c in cuts], "reached_m": [c["reached_m"] for c in cuts]})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", required=True, type=Path, help="a `cases` folder whose cuts keep cut.h5")
    ap.add_argument("--from", dest="start", type=float, default=0.016, help="where every window starts (m of travel)")
    ap.add_argument("--lengths", type=float, nargs="+", default=[0.02, 0.04, 0.06, 0.084], help="window lengths (m)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    for name, v in (("--from", a.start), *(("--lengths", x) for x in a.lengths)):
        if not v >= 0 or v != v:
            raise SystemExit(f"{name} = {v}: a distance >= 0 m")
    if not any(x > 0 for x in a.lengths):
        raise SystemExit("--lengths: at least one length > 0 m")
    r = {"runs": str(a.runs), "rows": window_rows(a.runs, a.start, a.lengths)}
    if a.out:
        write_json(a.out, r, indent=None)
    print(json.dumps(r))


if __name__ == "__main__":
    main()
