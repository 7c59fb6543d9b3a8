"""Figures of a UCS test: the stress-strain curve and the failed sample (Fig. 9)."""

from __future__ import annotations

from pathlib import Path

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
    from ..plots import plot_fragments

    plot_fragments(path, res.final, res.fragment_ids, res.breaks, f"{res.summary['fragments']} fragments (≥ 10 disks)")
