"""VTK output of particle states as a time series that ParaView opens.

Each frame is a VTK unstructured grid (``.vtu``, written by meshio) of vertex
cells at the disk centres with point data: ``radius`` (m), ``velocity`` (m/s),
``material_id``, ``bond_damage`` (broken / installed bonds of the disk, 0–1),
``rotation`` (rad). A ParaView collection file (``.pvd``) lists the frames with
their simulated time; open it and glyph the points by ``radius`` to see disks.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from .io import atomic_path

__all__ = ["VtkSeries"]


class VtkSeries:
    """Writes ``DIR/NAME_00000.vtu`` frames and keeps ``DIR/NAME.pvd`` current."""

    def __init__(self, folder: str | Path, name: str = "particles") -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.name = name
        self.frames: list[tuple[float, str]] = []

    def write(self, sim, installed_bonds: np.ndarray | None = None) -> Path:
        """Writes one frame of ``sim`` (a :class:`pebbledem.Simulation`)."""
        pos = sim.positions()
        n = len(pos)
        points = np.column_stack([pos, np.zeros(n)])
        damage = np.zeros(n)
        if installed_bonds is not None and len(installed_bonds):
            b = sim.bonds()
            intact = np.zeros(n)
            ok = b["state"] == 1
            np.add.at(intact, b["i"][ok], 1)
            np.add.at(intact, b["j"][ok], 1)
            total = np.bincount(installed_bonds.ravel(), minlength=n).astype(float)
            damage = np.where(total > 0, 1.0 - intact / np.maximum(total, 1), 0.0)
        v = sim.velocities()
        mesh = meshio.Mesh(
            points,
            [("vertex", np.arange(n).reshape(-1, 1))],
            point_data={
                "radius": sim.radii(),
                "velocity": np.column_stack([v, np.zeros(n)]),
                "material_id": sim.material_ids().astype(np.int32),
                "bond_damage": damage,
                "rotation": sim.rotations(),
            },
        )
        fname = f"{self.name}_{len(self.frames):05d}.vtu"
        path = self.folder / fname
        with atomic_path(path) as tmp:
            meshio.write(tmp, mesh, file_format="vtu", binary=True)
        self.frames.append((float(sim.time), fname))
        self._write_pvd()
        return path

    def _write_pvd(self) -> None:
        rows = "\n".join(
            f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>' for t, f in self.frames
        )
        text = (
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{rows}\n  </Collection>\n</VTKFile>\n"
        )
        with atomic_path(self.folder / f"{self.name}.pvd") as tmp:
            tmp.write_text(text, encoding="utf-8")
