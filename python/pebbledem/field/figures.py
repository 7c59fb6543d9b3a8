"""The field figure: WOB and ROP against depth with the sections (Fig. 19)."""

from __future__ import annotations

from pathlib import Path

from .log import REPORT, Log


def plot_log(log: Log | None, rows: list[dict], path: str | Path, title: str = "") -> None:
    """WOB and ROP against depth with sections shaded (paper Fig. 19). Without
    a log, the section means are drawn as steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import save


    fig, axes = plt.subplots(1, 2, figsize=(7, 6), sharey=True, dpi=150)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (key, mean_key, label) in zip(axes, [("wob", "wob_mean_kn", "WOB (kN)"), ("rop", "rop_mean_m_per_h", "ROP (m/h)")]):
        if log is not None:
            f = REPORT[key][0]
            ax.plot(log.curves[key] * f, log.depth, linewidth=0.5, color="0.3")
        for k, r in enumerate(rows):
            ax.axhspan(r["top_m"], r["base_m"], color=colours[k % len(colours)], alpha=0.15)
            ax.plot([r[mean_key]] * 2, [r["top_m"], r["base_m"]], color=colours[k % len(colours)], linewidth=2, label=r["name"])
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("depth (m)")
    axes[0].invert_yaxis()
    axes[1].legend(fontsize=7, loc="lower right")
    fig.suptitle(title or "drilling sections", fontsize=10)
    fig.tight_layout()
    save(fig, path)
