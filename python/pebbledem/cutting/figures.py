"""Figures of cutting runs: the signals and the rock of one run (Fig. 13, 14)
and the cross-case comparison (Fig. 15, 16)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .config import CutConfig


def plot_cut(out: Path, sim, ts: dict, s: dict, cfg: CutConfig) -> None:
    """fig14_signals.png (velocities, vertical velocity, thrust) and fig13_rock.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import draw_cracks, draw_disks, material_colours, save

    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True, dpi=150)
    t = 1e3 * ts["time"]
    axes[0].plot(t, ts["v_cx"], label="v_cx (cutter)", linewidth=0.7)
    axes[0].plot(t, ts["v_m"], label="v_m (mass)", linewidth=0.7)
    axes[0].set_ylabel("m/s")
    axes[0].legend(fontsize=7)
    axes[1].plot(t, ts["v_cy"], linewidth=0.7, color="C2")
    axes[1].set_ylabel("v_cy (m/s)")
    axes[2].plot(t, ts["thrust"], label="thrust F_t", linewidth=0.7)
    axes[2].plot(t, -ts["f_x"], label="rock resistance −F_x", linewidth=0.7)
    axes[2].set_ylabel("N")
    axes[2].set_xlabel("time (ms)")
    axes[2].legend(fontsize=7)
    fig.suptitle(f"{s['case']}: stick fraction {s['stick_fraction_cutter']:.2f}, severity {s['stick_slip_severity']:.2f}", fontsize=9)
    fig.tight_layout()
    save(fig, out / "fig14_signals.png")
    pos, rad, mat = sim.positions(), sim.radii(), sim.material_ids()
    fig, ax = plt.subplots(figsize=(10, 3), dpi=150)
    draw_disks(ax, pos, rad, material_colours(mat))
    b = sim.breaks()
    draw_cracks(ax, b["x"], b["y"], b["mode"], size=0.8)
    seg = sim.wall_segments()[-4:]
    ax.fill(seg[:, 0], seg[:, 1], color="#3060a0", alpha=0.8)
    ax.set_aspect("equal")
    # The rock spans [0, W] × [0, H]; chips thrown further are left out of the frame.
    ax.set_xlim(-0.012, cfg.rock_width + 0.002)
    ax.set_ylim(-0.002, cfg.rock_height + 0.018)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{s['case']}: {s['cracks_tensile']} tensile, {s['cracks_shear']} shear cracks, {s['fragments']} chips", fontsize=9)
    fig.tight_layout()
    save(fig, out / "fig13_rock.png")


def _steady_series(run_dir: Path) -> dict[str, np.ndarray]:
    """v_cx and v_cy of one run over its measuring window (the cutter past 10%
    of its travel), read back from its cut.h5."""
    import h5py

    with h5py.File(run_dir / "cut.h5", "r") as f:
        g = f["series"]
        xc = g["x_c"][:]
        steady = xc >= 0.1 * xc.max() if len(xc) else np.zeros(0, bool)
        return {k: g[k][:][steady] for k in ("v_cx", "v_cy")}


def plot_cases(out: Path, rows: list[dict], by_rock: dict[str, list[dict]] | None = None,
               dirs: dict[str, list[Path]] | None = None) -> None:
    """fig15_velocity.png and fig16_mse_depth.png of the cross-case table.

    With the runs of every rock (``by_rock``, ``dirs``: case → summaries and
    run directories), Fig. 15's boxes pool every sample of every rock's
    measuring window (of the runs whose cut.h5 is kept), and Fig. 16's bars
    are the means over rocks with their 90% bootstrap intervals and each rock
    as a dot; with one rock per case, or no series kept for a case, the boxes
    are the quartiles of the table's rows and the bars their values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import save
    from ..stats import estimate

    if not rows:
        return
    names = [r["case"] for r in rows]
    several = by_rock is not None and dirs is not None and all(len(by_rock.get(n, [])) >= 2 for n in names)
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.5), dpi=150)
    # A run kept as its summary alone (a banked one, reused) has no series to pool.
    kept = {n: [d for d in dirs[n] if (d / "cut.h5").exists()] for n in names} if several else {}
    if several and all(kept[n] for n in names):
        pooled = {n: [_steady_series(d) for d in kept[n]] for n in names}
        for ax, key in ((axes[0], "v_cx"), (axes[1], "v_cy")):
            ax.boxplot([np.concatenate([x[key] for x in pooled[n]]) for n in names], showfliers=False, whis=(5, 95))
            ax.set_xticks(range(1, len(names) + 1), names)
        k = min(len(kept[n]) for n in names)
        rocks = f"{k} rocks" if all(len(kept[n]) == len(dirs[n]) for n in names) else f"the {k}+ rocks whose series are kept"
        axes[0].set_title(f"every sample of {rocks}, whiskers 5-95%", fontsize=7)
    else:
        def boxes(key: str) -> list[dict]:
            return [dict(label=r["case"], whislo=r[key][0], q1=r[key][1], med=r[key][2], q3=r[key][3], whishi=r[key][4],
                         fliers=[]) for r in rows]

        axes[0].bxp(boxes("vcx_quartiles"), showfliers=False)
        axes[1].bxp(boxes("vcy_quartiles"), showfliers=False)
    axes[0].set_ylabel("v_cx (m/s)")
    axes[1].set_ylabel("v_cy (m/s)")
    x = np.arange(len(rows))

    def bars(ax, key: str, offset: float, scale: float, label: str, colour: str) -> None:
        if several:
            es = [estimate([r[key] for r in by_rock[n]], f"{n} {key}") for n in names]
            m = np.array([e["mean"] for e in es]) * scale
            err = np.array([[e["mean"] - e["lo"], e["hi"] - e["mean"]] for e in es]).T * scale
            ax.bar(x + offset, m, 0.4, yerr=err, capsize=3, color=colour, label=label + " (90% interval)")
            for i, n in enumerate(names):
                ax.plot(np.full(len(by_rock[n]), x[i] + offset), [scale * r[key] for r in by_rock[n]], "k.", ms=3)
        else:
            ax.bar(x + offset, [scale * (r[key] or 0) for r in rows], 0.4, color=colour, label=label)

    bars(axes[2], "vcx_std", -0.2, 1.0, "std v_cx", "C0")
    bars(axes[2], "vcy_std", 0.2, 1.0, "std v_cy", "C1")
    axes[2].set_xticks(x, names)
    axes[2].set_ylabel("m/s")
    axes[2].legend(fontsize=6)
    fig.tight_layout()
    save(fig, out / "fig15_velocity.png")
    fig, ax = plt.subplots(figsize=(5.5, 3.5), dpi=150)
    if several and all(r["mse_pa"] is not None for n in names for r in by_rock[n]):
        bars(ax, "mse_pa", -0.2, 1e-6, "MSE (MPa)", "C0")
    elif not several:
        bars(ax, "mse_pa", -0.2, 1e-6, "MSE (MPa)", "C0")
    ax2 = ax.twinx()
    bars(ax2, "mean_depth_m", 0.2, 1e3, "mean depth (mm)", "C1")
    ax.set_xticks(x, names)
    ax.set_ylabel("MSE (MPa)")
    ax2.set_ylabel("mean depth of cut (mm)")
    fig.legend(fontsize=6, loc="upper center", ncol=2)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    save(fig, out / "fig16_mse_depth.png")
