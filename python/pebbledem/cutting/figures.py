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


def plot_cases(out: Path, rows: list[dict]) -> None:
    """fig15_velocity.png and fig16_mse_depth.png of the cross-case table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import save

    if not rows:
        return
    names = [r["case"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.5), dpi=150)
    def boxes(key: str) -> list[dict]:
        return [dict(label=r["case"], whislo=r[key][0], q1=r[key][1], med=r[key][2], q3=r[key][3], whishi=r[key][4], fliers=[]) for r in rows]

    axes[0].bxp(boxes("vcx_quartiles"), showfliers=False)
    axes[0].set_ylabel("v_cx (m/s)")
    axes[1].bxp(boxes("vcy_quartiles"), showfliers=False)
    axes[1].set_ylabel("v_cy (m/s)")
    x = np.arange(len(rows))
    axes[2].bar(x - 0.2, [r["vcx_std"] for r in rows], 0.4, label="std v_cx")
    axes[2].bar(x + 0.2, [r["vcy_std"] for r in rows], 0.4, label="std v_cy")
    axes[2].set_xticks(x, names)
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    save(fig, out / "fig15_velocity.png")
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=150)
    ax.bar(x - 0.2, [(r["mse_pa"] or 0) / 1e6 for r in rows], 0.4, label="MSE (MPa)")
    ax2 = ax.twinx()
    ax2.bar(x + 0.2, [1e3 * r["mean_depth_m"] for r in rows], 0.4, color="C1", label="mean depth (mm)")
    ax.set_xticks(x, names)
    ax.set_ylabel("MSE (MPa)")
    ax2.set_ylabel("mean depth of cut (mm)")
    fig.tight_layout()
    save(fig, out / "fig16_mse_depth.png")
