"""Pebbled-sandstone samples: dense bonded packings with random-polygon gravel.

The recipe (SPEC 5, paper section 3.1):

1. radius expansion of disks with radii uniform in [R_min, R_max] to the
   target porosity inside frictionless walls, floaters grown away
   (compiled core, :func:`pebbledem._core.pack`);
2. random regular polygons placed until their area reaches the gravel
   content; particles whose centres fall inside a polygon take the gravel
   material (parry's point-in-polygon);
3. parallel bonds installed on every pair closer than the bond gap and the
   contact forces reset, so the sample starts stress-free; matrix–gravel
   contacts use the *interface* material.

A :class:`Sample` is saved to and loaded from HDF5 bit for bit, and turned
into a ready-to-run :class:`~pebbledem.Simulation` by :meth:`Sample.to_simulation`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from . import _core
from ._core import InputError
from .engine import Simulation
from .io import SEAL_SIZE, atomic_path, open_sealed, seal
from .config import Config
from .params import SCHEMA, param
from .materials import Material, check_interface, resolve

__all__ = ["SampleConfig", "Sample", "make_sample", "load_sample", "plot_sample", "plot_panel"]

MATRIX, GRAVEL = 0, 1


@dataclass
class SampleConfig(Config):
    """Inputs of a sample (SI: metres). Defaults: the paper's 50 × 100 mm UCS core."""

    width: float = 0.05
    height: float = 0.10
    rmin: float = 0.3e-3  #: smallest disk radius (paper 0.3 mm)
    rmax: float = 0.5e-3  #: largest disk radius (paper 0.5 mm)
    porosity: float = 0.10  #: target area porosity (paper: 8753 disks in 50 × 100 mm)
    gravel: float = 0.0  #: gravel content P_g, polygon area / sample area
    gravel_rmin: float = 1.5e-3  #: smallest polygon circumradius (not in the paper; our default)
    gravel_rmax: float = 5.0e-3  #: largest polygon circumradius (not in the paper; our default)
    sides_min: int = 4
    sides_max: int = 8
    centre_dist: str = "uniform"  #: "uniform" or "normal" (truncated)
    radius_dist: str = "uniform"
    angle_dist: str = "uniform"
    max_rejections: int = 200_000
    matrix: str = "sandstone"  #: preset name or FILE.toml[:NAME]
    gravel_material: str = "gravel"
    interface: str = "interface"  #: Table 2's matrix values by default (SPEC 5); preset or FILE.toml[:NAME]
    #: allow an interface stiffer or stronger than both matrix and gravel
    allow_strong_interface: bool = False
    bond_gap_factor: float = float(_core.BOND_GAP_FACTOR)  #: bond installation gap / R_min
    thickness: float = param("thickness")  #: out-of-plane thickness t (m)
    seed: int = 1
    threads: int = param("threads")

    def validate(self) -> None:
        """Cheap checks, before any work; the core checks the rest up front too."""
        self.check_types("sample config")
        for name in ("width", "height", "rmin", "rmax", "gravel_rmin", "gravel_rmax"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"invalid input `{name}` = {v}: a finite number > 0")
        if not (0 <= self.bond_gap_factor <= 1):
            raise InputError(f"invalid input `bond_gap_factor` = {self.bond_gap_factor}: a number in [0, 1]")
        if self.seed < 0:
            raise InputError(f"invalid input `seed` = {self.seed}: an integer >= 0")


@dataclass
class Sample:
    """A bonded sample: particles, bonds, gravel polygons, materials, provenance."""

    positions: np.ndarray  #: (N, 2) m
    radii: np.ndarray  #: (N,) m
    material_ids: np.ndarray  #: (N,) 0 matrix, 1 gravel
    bonds: np.ndarray  #: (M, 2) particle indices
    polygons: np.ndarray  #: (P, 5) centre x, y (m), circumradius (m), sides, angle (rad)
    materials: list[Material]  #: [matrix, gravel]
    interface: Material
    config: SampleConfig
    report: dict = field(default_factory=dict)

    @property
    def area(self) -> float:
        """Sample area W·H (m²)."""
        return self.config.width * self.config.height

    def to_simulation(self, critical_step: str = SCHEMA["critical_step"].default, dt: float | None = None,
                      **kwargs) -> Simulation:
        """A simulation of this sample: materials, interface, the same bonds,
        forces reset (stress-free); its automatic step follows
        ``critical_step`` (``system`` or ``per-disk``; the engine's default),
        a user step ``dt`` (s) is refused above that critical step times the
        safety factor. ``kwargs`` (the other engine parameters, e.g. from a
        config's :meth:`~pebbledem.config.Config.engine_params`) go to
        :class:`Simulation`."""
        kwargs.setdefault("thickness", self.config.thickness)
        kwargs.setdefault("threads", self.config.threads)
        sim = Simulation(self.positions, self.radii, self.material_ids, self.materials, critical_step=critical_step,
                         **kwargs)
        sim.set_pair(MATRIX, GRAVEL, self.interface)
        if len(self.bonds):
            # the bonds' strength draws (materials with a spread) follow the seed
            sim.set_bond_seed(self.config.seed)
            sim.bond_pairs(self.bonds)
        sim.reset_contact_forces()
        if dt is not None:
            sim.set_dt(dt)
            sim.settle()
        return sim

    def summary(self) -> dict:
        """The JSON summary printed by ``pebbledem sample``."""
        return dict(self.report)

    def save(self, path: str | Path) -> None:
        """Writes the sample to HDF5 (atomically; SI units, inputs, seed, version)."""
        with atomic_path(path) as tmp:
            with h5py.File(tmp, "w", userblock_size=SEAL_SIZE) as f:
                self._write(f)
            seal(tmp)

    def _write(self, f) -> None:
        """Writes the datasets and attributes into an open HDF5 file."""
        f.attrs["kind"] = "pebbledem-sample"
        f.attrs["format_version"] = 1
        f.attrs["pebbledem_version"] = _core.__version__
        f.attrs["units_system"] = "SI"
        f.attrs["seed"] = self.config.seed
        f.attrs["config"] = json.dumps(dataclasses.asdict(self.config), sort_keys=True)
        f.attrs["report"] = json.dumps(self.report, sort_keys=True)
        f.attrs["materials"] = json.dumps([m.to_core() | {"source": m.source} for m in self.materials])
        f.attrs["interface"] = json.dumps(self.interface.to_core() | {"source": self.interface.source})
        g = f.create_group("particles")
        for name, arr, unit in (
            ("positions", self.positions, "m"),
            ("radii", self.radii, "m"),
            ("material_ids", self.material_ids, "1"),
        ):
            # Fletcher-32 checksums: a corrupted sample file fails to load instead of loading wrong.
            g.create_dataset(name, data=arr, fletcher32=True).attrs["units"] = unit
        g.attrs["material_names"] = json.dumps([m.name for m in self.materials])
        f.create_dataset("bonds", data=self.bonds.astype(np.int64), fletcher32=True).attrs["units"] = "particle index"
        p = f.create_dataset("polygons", data=self.polygons, fletcher32=len(self.polygons) > 0)
        p.attrs["columns"] = json.dumps(["centre_x", "centre_y", "circumradius", "sides", "angle"])
        p.attrs["units"] = json.dumps(["m", "m", "m", "1", "rad"])


def _material_from(d: dict) -> Material:
    return Material(**d)


def load_sample(path: str | Path) -> Sample:
    """Reads a sample written by :meth:`Sample.save`, exactly."""
    path = Path(path)
    with open_sealed(path, "sample file") as f:
        try:
            kind = f.attrs.get("kind")
        except (OSError, RuntimeError) as e:
            raise InputError(f"sample file {path} is corrupt: {e}") from None
        if kind != "pebbledem-sample":
            raise InputError(f"{path} is not a pebbledem sample (kind = {kind!r})")
        try:
            cfg_d = json.loads(f.attrs["config"])
            known = {x.name for x in dataclasses.fields(SampleConfig)}
            cfg = SampleConfig(**{k: v for k, v in cfg_d.items() if k in known})
            mats = [_material_from(d) for d in json.loads(f.attrs["materials"])]
            interface = _material_from(json.loads(f.attrs["interface"]))
            s = Sample(
                positions=f["particles/positions"][()],
                radii=f["particles/radii"][()],
                material_ids=f["particles/material_ids"][()],
                bonds=f["bonds"][()].reshape(-1, 2),
                polygons=f["polygons"][()].reshape(-1, 5),
                materials=mats,
                interface=interface,
                config=cfg,
                report=json.loads(f.attrs["report"]),
            )
        except (KeyError, ValueError, TypeError, OSError, RuntimeError) as e:
            raise InputError(f"sample file {path} is incomplete or corrupt: {e}") from None
    n = len(s.radii)
    if s.positions.shape != (n, 2) or s.material_ids.shape != (n,):
        raise InputError(f"sample file {path}: particle arrays disagree in length")
    if len(s.bonds) and (s.bonds.min() < 0 or s.bonds.max() >= n):
        raise InputError(f"sample file {path}: a bond names a particle outside 0..{n - 1}")
    return s


def make_sample(cfg: SampleConfig | None = None, progress: bool = False) -> Sample:
    """Generates a sample (deterministic for a seed, whatever ``threads``)."""
    cfg = cfg or SampleConfig()
    cfg.validate()
    matrix = resolve(cfg.matrix)
    gravel = resolve(cfg.gravel_material)
    interface = resolve(cfg.interface)
    check_interface(interface, matrix, gravel, cfg.allow_strong_interface)
    t0 = time.perf_counter()
    # Gravel first: it is cheap and refuses impossible targets before the packing runs.
    if cfg.gravel > 0:
        polys = _core.place_gravel(
            cfg.width, cfg.height, cfg.gravel, cfg.gravel_rmin, cfg.gravel_rmax, cfg.sides_min, cfg.sides_max,
            cfg.centre_dist, cfg.radius_dist, cfg.angle_dist, cfg.max_rejections, cfg.seed,
        )
    else:
        polys = np.zeros((0, 5))
    if progress:
        print(f"sample: {len(polys)} gravel polygons placed; packing ...", flush=True)
    pos, rad, pack_report = _core.pack(cfg.width, cfg.height, cfg.rmin, cfg.rmax, cfg.porosity, cfg.seed, cfg.threads)
    inside = _core.containing_polygon(pos, polys) if len(polys) else np.full(len(rad), -1)
    ids = np.where(inside >= 0, GRAVEL, MATRIX).astype(np.int64)
    sim = Simulation(pos, rad, ids, [matrix, gravel], thickness=cfg.thickness, threads=cfg.threads)
    sim.set_pair(MATRIX, GRAVEL, interface)
    sim.set_bond_seed(cfg.seed)
    nb = sim.install_bonds(cfg.bond_gap_factor * cfg.rmin)
    sim.reset_contact_forces()
    b = sim.bonds()
    bonds = np.column_stack([b["i"][b["state"] == 1], b["j"][b["state"] == 1]]).astype(np.int64)
    area_disks = np.pi * rad**2
    poly_area = float(np.sum(0.5 * polys[:, 3] * polys[:, 2] ** 2 * np.sin(2 * np.pi / polys[:, 3]))) if len(polys) else 0.0
    coord = np.bincount(bonds.ravel(), minlength=len(rad)) if len(bonds) else np.zeros(len(rad))
    report = {
        "particles": int(len(rad)),
        "porosity": float(pack_report["porosity"]),
        "bonds": int(nb),
        "coordination": float(coord.mean()),
        "floaters": int(np.sum(coord < 3)),
        "gravel_target": cfg.gravel,
        "gravel_fraction_polygons": poly_area / (cfg.width * cfg.height),
        "gravel_fraction_particles": float(area_disks[ids == GRAVEL].sum() / area_disks.sum()),
        "polygons": int(len(polys)),
        "gravel_particles": int(np.sum(ids == GRAVEL)),
        "locked_in_stress_pa": float(pack_report["locked_in_stress_pa"]),
        "packing_floaters": int(pack_report["floaters"]),
        "packing_steps": int(pack_report["packing_steps"]),
        "width_m": cfg.width,
        "height_m": cfg.height,
        "thickness_m": cfg.thickness,
        "seed": cfg.seed,
        "interface": interface.name,
        "wall_seconds": time.perf_counter() - t0,
        "pebbledem_version": _core.__version__,
    }
    return Sample(pos, rad, ids, bonds, polys, [matrix, gravel], interface, cfg, report)


def _draw(ax, s: Sample, title: str | None = None) -> None:
    from matplotlib.patches import Polygon as MplPolygon

    from .plots import draw_disks, material_colours

    draw_disks(ax, s.positions, s.radii, material_colours(s.material_ids))
    for cx, cy, r, n, a in s.polygons:
        k = np.arange(int(n))
        v = np.column_stack([cx + r * np.cos(a + 2 * np.pi * k / n), cy + r * np.sin(a + 2 * np.pi * k / n)])
        ax.add_patch(MplPolygon(v, closed=True, fill=False, edgecolor="#b03020", linewidth=0.6))
    ax.set_xlim(0, s.config.width)
    ax.set_ylim(0, s.config.height)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title or f"P_g = {100 * s.report.get('gravel_fraction_polygons', 0):.1f}%", fontsize=9)


def plot_sample(s: Sample, path: str | Path) -> None:
    """A picture like the paper's Fig. 7: matrix light, gravel dark, polygon outlines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    w, h = s.config.width, s.config.height
    size = (6.0 * w / h + 0.6, 6.6) if h >= w else (10.0, 10.0 * h / w + 0.9)
    fig, ax = plt.subplots(figsize=size, dpi=200)
    _draw(ax, s, f"{len(s.radii)} disks\nP_g = {100 * s.report.get('gravel_fraction_polygons', 0):.1f}%, seed {s.config.seed}")
    fig.tight_layout()
    save(fig, path)


def plot_panel(samples: list[Sample], path: str | Path) -> None:
    """A row of samples (e.g. 5–45% gravel), like the paper's Fig. 7."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    fig, axes = plt.subplots(1, len(samples), figsize=(2.0 * len(samples), 4.0), dpi=200, squeeze=False)
    for ax, s in zip(axes[0], samples):
        _draw(ax, s)
    fig.tight_layout()
    save(fig, path)
