"""Figures of a UCS test: the stress-strain curve and the failed sample (Fig. 9)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sample import GRAVEL
from .metrics import UcsResult


def plot_curve(res: UcsResult, path: Path) -> None:
    """Stress–strain (axial and lateral) curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import save

    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=150)
    ax.plot(100 * res.strain, res.stress / 1e6, label="axial")
    ax.plot(-100 * res.lateral, res.stress / 1e6, label="lateral (extension plotted negative)", linestyle="--")
    s = res.summary
    ax.axhline(s["ucs_pa"] / 1e6, color="0.7", linewidth=0.8)
    ax.set_xlabel("strain (%)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title(f"UCS {s['ucs_pa'] / 1e6:.2f} MPa, E50 {s['youngs_modulus_pa'] / 1e9:.2f} GPa, ν {s['poisson_ratio']:.3f}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


def plot_failure(res: UcsResult, path: Path) -> None:
    """The failed sample (paper Fig. 9): fragments in colours, cracks by mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import draw_cracks, draw_disks, save

    pos, rad = res.final["positions"], res.final["radii"]
    frag = res.fragment_ids
    sizes = np.bincount(frag)
    big = sizes[frag] >= 10
    rng = np.random.default_rng(0)
    palette = rng.uniform(0.35, 0.9, size=(len(sizes), 3))
    col = np.where(big[:, None], palette[frag], 0.85)
    col = np.where((res.final["material_ids"] == GRAVEL)[:, None], col * 0.55, col)
    w = res.sample.config.width
    h = res.sample.config.height
    fig, ax = plt.subplots(figsize=(6.0 * w / h + 0.6, 6.6), dpi=200)
    draw_disks(ax, pos, rad, col)
    b = res.breaks
    draw_cracks(ax, b["x"], b["y"], b["mode"], size=1.5, legend=True)
    ax.set_aspect("equal")
    ax.set_xlim(pos[:, 0].min() - 2e-3, pos[:, 0].max() + 2e-3)
    ax.set_ylim(pos[:, 1].min() - 1e-3, pos[:, 1].max() + 1e-3)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="upper right", fontsize=7, markerscale=5)
    ax.set_title(f"{res.summary['fragments']} fragments (≥ 10 disks)", fontsize=9)
    fig.tight_layout()
    save(fig, path)
