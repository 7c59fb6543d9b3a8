"""The field figure: WOB and ROP against depth with the sections (Fig. 19)."""

from __future__ import annotations

from pathlib import Path

from .log import REPORT, Log


def plot_log(log: Log | None, rows: list[dict], path: str | Path, title: str = "", roll: dict | None = None) -> None:
    """WOB and ROP against depth with sections shaded (paper Fig. 19); under
    it, with ``roll`` (:func:`pebbledem.field.rolling`), a second row of the
    moving-window mean ± σ of WOB, the window ROP (footage over on-bottom
    time) and the torque. Without a log, the section means are drawn as steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import save

    nrows = 2 if roll is not None and len(roll.get("depth_m", [])) else 1
    ncols = 3 if nrows == 2 and "torque_mean_kn_m" in roll else 2
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 6 * nrows), sharey=True, dpi=150, squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    top = axes[0]
    for ax, (key, mean_key, label) in zip(top, [("wob", "wob_mean_kn", "WOB (kN)"), ("rop", "rop_mean_m_per_h", "ROP (m/h)")]):
        if log is not None and key in log.curves:
            f = REPORT[key][0]
            ax.plot(log.curves[key] * f, log.depth, linewidth=0.5, color="0.3")
        for k, r in enumerate(rows):
            ax.axhspan(r["top_m"], r["base_m"], color=colours[k % len(colours)], alpha=0.15)
            ax.plot([r[mean_key]] * 2, [r["top_m"], r["base_m"]], color=colours[k % len(colours)], linewidth=2, label=r["name"])
        ax.set_xlabel(label + (" (section: footage / on-bottom time)" if key == "rop" else ""), fontsize=8)
        ax.grid(alpha=0.3)
    for ax in top[2:]:
        ax.axis("off")
    top[0].set_ylabel("depth (m)")
    top[0].invert_yaxis()
    top[1].legend(fontsize=7, loc="lower right")
    if nrows == 2:
        d = roll["depth_m"]
        w = roll["window_m"][0]
        panels = [("wob_mean_kn", "wob_std_kn", "WOB (kN)"), ("rop_m_per_h", None, "ROP (m/h)")]
        if ncols == 3:
            panels.append(("torque_mean_kn_m", "torque_std_kn_m", "torque (kN·m)"))
        for ax, (mk, sk, label) in zip(axes[1], panels):
            ax.plot(roll[mk], d, color="C3", linewidth=1)
            if sk is not None:
                ax.fill_betweenx(d, roll[mk] - roll[sk], roll[mk] + roll[sk], color="C3", alpha=0.2, linewidth=0)
            for k, r in enumerate(rows):
                ax.axhspan(r["top_m"], r["base_m"], color=colours[k % len(colours)], alpha=0.1)
            ax.set_xlabel(f"{label}, {w:g} m window" + (" (mean ± σ)" if sk else ""), fontsize=8)
            ax.grid(alpha=0.3)
        axes[1][0].set_ylabel("depth (m)")
    fig.suptitle(title or "drilling sections", fontsize=10)
    fig.tight_layout()
    save(fig, path)
