"""The Python face of the engine: build a simulation from numpy arrays and a
material table, add walls, install bonds, step, read the state back.

Arrays cross into the compiled core as C-contiguous float64 (N, 2) / (N,)
arrays and int64 ids. This module checks shapes and dtypes first and raises
:class:`pebbledem.InputError` naming the argument; values (radii > 0, finite
numbers, known material ids, stable time step) are checked by the core before
anything is built.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from . import _core
from ._core import InputError
from .materials import Material

__all__ = ["Simulation", "as_vec2", "as_vec1", "as_ids"]


def _array(x, name: str) -> np.ndarray:
    a = np.asarray(x)
    if a.dtype.kind not in "fiu":
        raise InputError(f"`{name}` must hold numbers; got dtype {a.dtype}")
    return a


def as_vec2(x, name: str, n: int | None = None) -> np.ndarray:
    """(N, 2) float64, C-contiguous, or InputError naming `name`."""
    a = _array(x, name)
    if a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"`{name}` must have shape (N, 2); got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"`{name}` must have {n} rows (one per particle); got {a.shape[0]}")
    return np.ascontiguousarray(a, dtype=np.float64)


def as_vec1(x, name: str, n: int | None = None) -> np.ndarray:
    """(N,) float64, C-contiguous, or InputError naming `name`."""
    a = _array(x, name)
    if a.ndim != 1:
        raise InputError(f"`{name}` must have shape (N,); got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"`{name}` must have {n} entries (one per particle); got {a.shape[0]}")
    return np.ascontiguousarray(a, dtype=np.float64)


def as_ids(x, name: str, n: int | None = None) -> np.ndarray:
    """(N,) int64 from an integer array, or InputError naming `name`."""
    a = np.asarray(x)
    if a.dtype.kind not in "iu":
        raise InputError(f"`{name}` must be an integer array; got dtype {a.dtype}")
    if a.ndim != 1:
        raise InputError(f"`{name}` must have shape (N,); got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"`{name}` must have {n} entries (one per particle); got {a.shape[0]}")
    return np.ascontiguousarray(a, dtype=np.int64)


class Simulation:
    """A 2D bonded-particle simulation (SI units throughout).

    Parameters
    ----------
    positions : (N, 2) array of disk centres (m).
    radii : (N,) array of radii (m), all > 0.
    material_ids : (N,) integer array of indices into ``materials``.
    materials : sequence of :class:`~pebbledem.materials.Material`. Contacts
        between two different materials use the lower id's parameters unless
        :meth:`set_pair` says otherwise (material 0 is the matrix).
    thickness : out-of-plane thickness t (m), default 1.
    local_damping : Cundall's local damping α, default 0.7 (quasi-static).
    gravity : body acceleration (m/s²).
    safety : time-step safety factor in (0, 1), default 0.8.
    dt : a user time step (s); refused when above the stable one. ``None``
        picks it automatically (recomputed at every neighbour rebuild).
    threads : worker threads; results are bit-identical for any count.
    density_scale : mass scaling factor (explicit, reported), default 1.
    """

    def __init__(
        self,
        positions,
        radii,
        material_ids,
        materials: Sequence[Material],
        *,
        thickness: float = 1.0,
        local_damping: float = 0.7,
        gravity: tuple[float, float] = (0.0, 0.0),
        safety: float = 0.8,
        dt: float | None = None,
        threads: int = 1,
        density_scale: float = 1.0,
        skin_factor: float = 0.4,
    ) -> None:
        pos = as_vec2(positions, "positions")
        n = pos.shape[0]
        rad = as_vec1(radii, "radii", n)
        ids = as_ids(material_ids, "material_ids", n)
        if not materials:
            raise InputError("`materials` must hold at least one material")
        for k, m in enumerate(materials):
            if not isinstance(m, Material):
                raise InputError(f"`materials[{k}]` must be a pebbledem Material; got {type(m).__name__}")
        self.materials: list[Material] = list(materials)
        self._sim = _core.Simulation(
            pos, rad, ids, [m.to_core() for m in self.materials],
            thickness=float(thickness), local_damping=float(local_damping),
            gravity=(float(gravity[0]), float(gravity[1])), safety=float(safety),
            dt=None if dt is None else float(dt), threads=int(threads),
            density_scale=float(density_scale), skin_factor=float(skin_factor),
        )

    # -- set-up ---------------------------------------------------------
    def set_pair(self, a: int, b: int, material: Material) -> None:
        """Contact parameters between materials ``a`` and ``b`` (e.g. an interface)."""
        d = material.to_core()
        d.pop("name")
        d.pop("density")
        self._sim.set_pair(int(a), int(b), d)

    def add_wall(self, a, b, velocity=(0.0, 0.0), friction: float = 0.0) -> int:
        """Adds a wall segment from ``a`` to ``b`` (m) moving at ``velocity`` (m/s)."""
        return self._sim.add_wall(tuple(map(float, a)), tuple(map(float, b)), tuple(map(float, velocity)), float(friction))

    def set_fixed(self, indices, fixed: bool = True) -> None:
        """Holds (or frees) every degree of freedom of the given particles."""
        self._sim.set_fixed(as_ids(np.atleast_1d(indices), "indices"), bool(fixed))

    def set_velocities(self, velocities, angular_velocities=None) -> None:
        """Sets velocities (N, 2) m/s and angular velocities (N,) rad/s."""
        n = self.particles
        v = as_vec2(velocities, "velocities", n)
        w = np.zeros(n) if angular_velocities is None else as_vec1(angular_velocities, "angular_velocities", n)
        self._sim.set_velocities(v, w)

    def set_external_loads(self, forces, moments=None) -> None:
        """Applied forces (N, 2) N and moments (N,) N·m, held until changed."""
        n = self.particles
        f = as_vec2(forces, "forces", n)
        m = np.zeros(n) if moments is None else as_vec1(moments, "moments", n)
        self._sim.set_external_loads(f, m)

    def install_bonds(self, gap: float) -> int:
        """Bonds every pair with a gap of at most ``gap`` (m); returns the count."""
        return self._sim.install_bonds(float(gap))

    def bond_pairs(self, pairs) -> int:
        """Bonds the listed (M, 2) pairs of near neighbours; returns the count."""
        p = np.asarray(pairs)
        if p.dtype.kind not in "iu" or p.ndim != 2 or (p.size and p.shape[1] != 2):
            raise InputError(f"`pairs` must be an integer array of shape (M, 2); got dtype {p.dtype}, shape {p.shape}")
        return self._sim.bond_pairs(np.ascontiguousarray(p.reshape(-1, 2), dtype=np.int64))

    # -- stepping -------------------------------------------------------
    def run(self, steps: int, *, callback: Callable[[int], None] | None = None, chunk: int | None = None) -> None:
        """Advances ``steps`` steps with the GIL released.

        Ctrl-C raises ``KeyboardInterrupt`` between chunks, with the state
        consistent; ``callback(done)`` is called after each chunk (progress).
        """
        steps = int(steps)
        if steps < 0:
            raise InputError(f"`steps` = {steps}: must be >= 0")
        self._sim.run(steps, chunk, callback)

    # -- checkpoints ----------------------------------------------------
    def to_state_bytes(self) -> bytes:
        """The full engine state (see :mod:`pebbledem.checkpoint`)."""
        return self._sim.to_state_bytes()

    @classmethod
    def from_state_bytes(cls, data: bytes, materials: Sequence[Material]) -> "Simulation":
        """A simulation continuing bit-identically from :meth:`to_state_bytes`."""
        return cls._wrap(_core.Simulation.from_state_bytes(bytes(data)), materials)

    @classmethod
    def _wrap(cls, core_sim, materials: Sequence[Material]) -> "Simulation":
        obj = cls.__new__(cls)
        obj._sim = core_sim
        obj.materials = list(materials)
        return obj

    # -- read-back ------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Positions, velocities, rotations, angular velocities, forces, moments, radii, ids (copies)."""
        s = self._sim
        return {
            "positions": s.positions(),
            "velocities": s.velocities(),
            "rotations": s.rotations(),
            "angular_velocities": s.angular_velocities(),
            "forces": s.forces(),
            "moments": s.moments(),
            "radii": s.radii(),
            "material_ids": s.material_ids(),
        }

    def __getattr__(self, name: str):
        # Everything else (positions(), contacts(), bonds(), breaks(),
        # wall_forces(), step_count, dt, ...) is the core's; see _core.pyi.
        if name == "_sim":
            raise AttributeError(name)
        return getattr(self._sim, name)

    def __repr__(self) -> str:
        return f"Simulation(particles={self.particles}, step={self.step_count}, dt={self.dt:.3e} s)"
