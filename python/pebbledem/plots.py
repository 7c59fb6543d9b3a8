"""Drawing helpers shared by the figures (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import atomic_path

__all__ = ["MATRIX_COLOUR", "GRAVEL_COLOUR", "material_colours", "draw_disks", "draw_cracks", "save"]

MATRIX_COLOUR = np.array([0.93, 0.85, 0.68])
GRAVEL_COLOUR = np.array([0.33, 0.31, 0.30])


def material_colours(material_ids: np.ndarray) -> np.ndarray:
    """Matrix light, gravel dark (paper Fig. 7)."""
    return np.where((np.asarray(material_ids) == 1)[:, None], GRAVEL_COLOUR, MATRIX_COLOUR)


def draw_disks(ax, positions: np.ndarray, radii: np.ndarray, colours: np.ndarray) -> None:
    """Disks at their true size (data units)."""
    from matplotlib.collections import EllipseCollection

    d = 2 * np.asarray(radii)
    ax.add_collection(
        EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=positions, offset_transform=ax.transData,
                          facecolors=colours, edgecolors="none")
    )


def draw_cracks(ax, x: np.ndarray, y: np.ndarray, mode: np.ndarray, size: float = 1.0, legend: bool = False) -> None:
    """Broken bonds: tensile red, shear blue."""
    x, y, mode = np.asarray(x), np.asarray(y), np.asarray(mode)
    for code, colour, label in ((0, "#d62728", "tensile"), (1, "#1f5fbf", "shear")):
        m = mode == code
        ax.plot(x[m], y[m], ".", color=colour, markersize=size, label=f"{label} ({int(m.sum())})" if legend else None)


def save(fig, path: str | Path) -> None:
    """Saves a figure as PNG atomically and closes it."""
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
