"""Drawing helpers shared by the figures (matplotlib, Agg backend)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .io import atomic_path

__all__ = ["MATRIX_COLOUR", "GRAVEL_COLOUR", "material_colours", "draw_disks", "draw_cracks", "plot_fragments", "save",
           "pyplot", "figure"]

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


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@contextmanager
def figure(path: str | Path, nrows: int = 1, ncols: int = 1, figsize: tuple[float, float] = (5, 3.6),
           dpi: int = 150) -> Iterator[tuple]:
    """``with figure(path) as (fig, ax): ...`` draws a figure of ``nrows x
    ncols`` axes and, on leaving, lays it out and saves it to ``path`` as PNG
    (atomically, then closed); an error while drawing writes nothing."""
    fig, axes = pyplot().subplots(nrows, ncols, figsize=figsize, dpi=dpi)
    try:
        yield fig, axes
        fig.tight_layout()
        save(fig, path)
    except BaseException:
        pyplot().close(fig)
        raise


def save(fig, path: str | Path) -> None:
    """Saves a figure as PNG atomically and closes it."""
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def plot_fragments(path: str | Path, final: dict, fragment_ids: np.ndarray, breaks: dict, title: str) -> None:
    """A failed sample (paper Fig. 9): fragments of >= 10 disks in colours,
    the rest grey, gravel darker, cracks by mode. ``final`` holds the
    particle state (positions, radii, material_ids)."""
    plt = pyplot()
    pos, rad = final["positions"], final["radii"]
    sizes = np.bincount(fragment_ids)
    big = sizes[fragment_ids] >= 10
    rng = np.random.default_rng(0)
    palette = rng.uniform(0.35, 0.9, size=(len(sizes), 3))
    col = np.where(big[:, None], palette[fragment_ids], 0.85)
    col = np.where((final["material_ids"] == 1)[:, None], col * 0.55, col)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    w, h = max(hi[0] - lo[0], 1e-9), max(hi[1] - lo[1], 1e-9)
    fig, ax = plt.subplots(figsize=(6.0 * w / h + 0.6, 6.6) if h >= w else (6.6, 6.0 * h / w + 0.9), dpi=200)
    draw_disks(ax, pos, rad, col)
    draw_cracks(ax, breaks["x"], breaks["y"], breaks["mode"], size=1.5, legend=True)
    ax.set_aspect("equal")
    ax.set_xlim(lo[0] - 2e-3, hi[0] + 2e-3)
    ax.set_ylim(lo[1] - 1e-3, hi[1] + 1e-3)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="upper right", fontsize=7, markerscale=5)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    save(fig, path)
