"""The Python face of the engine: build a simulation from numpy arrays and a
material table, add walls, install bonds, step, read the state back.

Arrays cross into the compiled core as C-contiguous float64 (N, 2) / (N,)
arrays and int64 ids. This module checks shapes and dtypes first and raises
:class:`pebbledem.InputError` naming the argument; values (radii > 0, finite
numbers, known material ids, stable time step) are checked by the core before
anything is built.

A verb that converts its arguments (arrays, points, materials) has its
wrapper here, with keyword arguments and a docstring; a verb that only reads
the core back is one row of ``_FORWARDED`` (name, return type, doc). The
compiled module ``_core`` is private: this module is the typed face of the
engine. The constructor's defaults are the core's own (its schema,
:data:`pebbledem.params.SCHEMA`), defined once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from . import _core
from ._core import InputError
from .materials import Material
from .params import SCHEMA

__all__ = ["Simulation", "DEFAULTS", "as_vec2", "as_vec1", "as_ids"]

#: The engine's run-parameter defaults (SI), as the core's schema declares them.
DEFAULTS: dict = {k: s.default for k, s in SCHEMA.items() if s.group == "engine"}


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
    gravity : body acceleration (m/s²), default none.
    safety : time-step safety factor in (0, 1), default 0.8.
    dt : a user time step (s); refused when above the stable one. ``None``
        picks it automatically (recomputed at every neighbour rebuild).
    threads : worker threads; results are bit-identical for any count.
    density_scale : mass scaling factor (explicit, reported), default 1.
    skin_factor : Verlet skin as a fraction of the smallest radius, default 0.4.
    critical_step : the critical step the automatic step follows,
        ``per-disk`` (default) or ``system`` (:meth:`set_system_step`).
    sleep_speed, sleep_time : sleeping of quiet disks (:meth:`set_sleep`);
        off by default.

    Ranges and defaults: :data:`pebbledem.params.SCHEMA` (the core's).
    """

    def __init__(
        self,
        positions,
        radii,
        material_ids,
        materials: Sequence[Material],
        *,
        thickness: float = DEFAULTS["thickness"],
        local_damping: float = DEFAULTS["local_damping"],
        gravity: tuple[float, float] = DEFAULTS["gravity"],
        safety: float = DEFAULTS["safety"],
        dt: float | None = DEFAULTS["dt"],
        threads: int = DEFAULTS["threads"],
        density_scale: float = DEFAULTS["density_scale"],
        skin_factor: float = DEFAULTS["skin_factor"],
        critical_step: str = DEFAULTS["critical_step"],
        sleep_speed: float | None = DEFAULTS["sleep_speed"],
        sleep_time: float = DEFAULTS["sleep_time"],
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
            density_scale=float(density_scale), skin_factor=float(skin_factor), critical_step=str(critical_step),
            sleep_speed=None if sleep_speed is None else float(sleep_speed), sleep_time=float(sleep_time),
        )

    # -- set-up: materials, walls, bodies --------------------------------
    def set_pair(self, a: int, b: int, material: Material) -> None:
        """Contact parameters between materials ``a`` and ``b`` (e.g. an interface)."""
        d = material.to_core()
        d.pop("name")
        d.pop("density")
        self._sim.set_pair(int(a), int(b), d)

    def pair_params(self, a: int, b: int) -> dict[str, float]:
        """Contact parameters in force between materials ``a`` and ``b`` (SI, radians)."""
        return self._sim.pair_params(int(a), int(b))

    def add_wall(self, a, b, velocity=(0.0, 0.0), friction: float = 0.0) -> int:
        """Adds a wall segment from ``a`` to ``b`` (m) moving at ``velocity`` (m/s); returns its index."""
        return self._sim.add_wall(_pt(a), _pt(b), _pt(velocity), float(friction))

    def set_wall_velocity(self, wall: int, velocity) -> None:
        """Sets the velocity (m/s) of wall ``wall``."""
        self._sim.set_wall_velocity(int(wall), _pt(velocity))

    def set_wall_servo(self, wall: int, *, direction, target: float, gain: float, rate: float) -> None:
        """Puts wall ``wall`` under a stress servo run by the core every step:
        its velocity becomes ``v·direction`` (normalised), ``v = gain·e + I``,
        ``I += rate·gain·e``, ``e = F·direction − target`` with F the disks'
        force on the wall (N); ``gain`` in m/s per N, ``rate`` in [0, 1]."""
        self._sim.set_wall_servo(int(wall), direction=_pt(direction), target=float(target), gain=float(gain), rate=float(rate))

    def set_wall_servo_target(self, wall: int, target: float) -> None:
        """Changes the target force (N) of wall ``wall``'s servo, its state kept."""
        self._sim.set_wall_servo_target(int(wall), float(target))

    def clear_wall_servo(self, wall: int) -> None:
        """Takes wall ``wall`` off its servo (it keeps its last velocity)."""
        self._sim.clear_wall_servo(int(wall))

    def take_wall_servo_mean(self, wall: int) -> tuple[float, int, float]:
        """(mean force along the servo direction since the last call, N;
        steps averaged; integral term, m/s) of wall ``wall``'s servo; resets the mean."""
        return self._sim.take_wall_servo_mean(int(wall))

    def add_body(self, vertices, mass: float, *, velocity=(0.0, 0.0), friction: float = 0.0, dynamic: bool = True) -> int:
        """Adds a translation-only rigid body whose faces are the closed polygon
        ``vertices`` ((K, 2) m, counter-clockwise); ``dynamic=False`` holds its
        velocity (a kinematic scratch). Returns the body's index."""
        return self._sim.add_body(as_vec2(vertices, "vertices"), float(mass), _pt(velocity), float(friction), bool(dynamic))

    def add_body_parts(self, parts, mass: float, *, velocity=(0.0, 0.0), friction: float = 0.0,
                       dynamic: bool = True) -> int:
        """Adds one translation-only rigid body made of several closed
        polygons (``parts``, each (K, 2) m, counter-clockwise): the cutters of
        one bit, moved together by one drive and axial stage under the sum of
        the rock's forces on all of them. The walls of each part follow the
        previous part's (:meth:`wall_forces` in that order). Returns the
        body's index."""
        vs = [as_vec2(p, f"parts[{k}]") for k, p in enumerate(parts)]
        return self._sim.add_body_parts(vs, float(mass), _pt(velocity), float(friction), bool(dynamic))

    def set_body_impact(self, body: int, *, f_wob: float, q_h: float = 0.0, q_v: float = 0.0, freq: float = 0.0) -> None:
        """Weight on bit ``f_wob`` (N, downwards) and the composite impact of
        Eq. 13: ``(q·F_wob/2)(1 + sin 2π·freq·t)`` added on x (``q_h``) and
        down (``q_v``)."""
        self._sim.set_body_impact(int(body), f_wob=float(f_wob), q_h=float(q_h), q_v=float(q_v), freq=float(freq))

    def set_body_drive(self, body: int, *, v_t: float, k_hp: float, c_hp: float, m_eq: float, k_hb: float, c_hb: float) -> None:
        """Pulls body ``body`` horizontally through the two-stage drive chain
        (driving point at ``v_t`` m/s, spring/damper ``k_hp``/``c_hp`` to the
        mass ``m_eq`` kg, ``k_hb``/``c_hb`` to the body; SI)."""
        self._sim.set_body_drive(int(body), v_t=float(v_t), k_hp=float(k_hp), c_hp=float(c_hp), m_eq=float(m_eq),
                                 k_hb=float(k_hb), c_hb=float(c_hb))

    def set_body_axial(self, body: int, *, feed_rate: float, hook_force: float, k_axial: float, c_axial: float,
                       m_axial: float, k_bit_axial: float, c_bit_axial: float) -> None:
        """Puts dynamic body ``body`` on an axial drill-string stage (SI,
        downward positive): a hook feeding down at ``feed_rate`` or holding
        ``hook_force`` on the axial mass ``m_axial``, the string's spring and
        damper (``k_axial``, ``c_axial``) between them, the bit stage's
        (``k_bit_axial``, ``c_bit_axial``) from that mass to the body; the
        body's vertical motion then follows the stage, integrated exactly,
        with its own mass, and the impact's weight on bit is carried by the
        hook (its extra vertical force still acts on the body). Checked
        against :data:`pebbledem.params.SCHEMA`."""
        self._sim.set_body_axial(int(body), feed_rate=float(feed_rate), hook_force=float(hook_force),
                                 k_axial=float(k_axial), c_axial=float(c_axial), m_axial=float(m_axial),
                                 k_bit_axial=float(k_bit_axial), c_bit_axial=float(c_bit_axial))

    def set_body_stribeck(self, body: int, *, mu_s: float, mu_d: float, v_r: float) -> None:
        """Stribeck friction (Eq. 12) on the faces of body ``body``: ``mu_s`` at
        rest falling to ``mu_d`` past a few ``v_r`` (m/s) of sliding."""
        self._sim.set_body_stribeck(int(body), mu_s=float(mu_s), mu_d=float(mu_d), v_r=float(v_r))

    def set_body_vertical_mass(self, body: int, mass: float) -> None:
        """The vertical inertia (kg) of body ``body``: the mass its vertical
        motion answers with (default: its mass, which the drive chain pulls)."""
        self._sim.set_body_vertical_mass(int(body), float(mass))

    def set_body_contact_damping(self, body: int, damp_n: float) -> None:
        """The normal dashpot of body ``body``'s contacts, a critical-damping
        ratio in [0, 1] in place of the disk material's."""
        self._sim.set_body_contact_damping(int(body), float(damp_n))

    def set_body_velocity(self, body: int, velocity) -> None:
        """Sets the velocity (m/s) of body ``body`` (a kinematic body keeps it)."""
        self._sim.set_body_velocity(int(body), _pt(velocity))

    def body_state(self, body: int) -> dict[str, float | tuple[float, float]]:
        """velocity, displacement, contact_force (the rock's force on the body),
        part_forces (the rock's force on each of its polygons, N), mass, vertical_mass, work_on_rock (J: −Σ F_contact·Δx over every step, integrated in the
        core) and, with a drive chain, x_p, x_m, v_m, x_c, v_c, thrust (SI)."""
        return self._sim.body_state(int(body))

    def set_domain(self, domain: tuple[float, float, float, float] | None = None) -> None:
        """Sets (or clears with None) the box (x_min, y_min, x_max, y_max) in m
        outside which free disks are taken out of the run: fixed at rest, their
        contacts and bonds deleted (not logged as breaks)."""
        self._sim.set_domain(None if domain is None else tuple(float(x) for x in domain))

    def set_domains(self, boxes, starts) -> None:
        """One domain box per group of particles: ``boxes`` (x_min, y_min,
        x_max, y_max) in m, ``starts`` the first particle of each group
        (ascending from 0; the last group runs to the end). A free disk that
        leaves its own group's box is taken out of the run (several rocks in
        one simulation, each with its own box)."""
        self._sim.set_domains([tuple(float(x) for x in b) for b in boxes], [int(s) for s in starts])

    # -- set-up: particles -----------------------------------------------
    def set_fixed(self, indices, fixed: bool = True) -> None:
        """Holds (or frees) every degree of freedom of the given particles."""
        self._sim.set_fixed(as_ids(np.atleast_1d(indices), "indices"), bool(fixed))

    def set_anchors(self, indices, x0, k, c) -> None:
        """Holds each particle of ``indices`` at ``x0`` (A, 2) m by springs
        ``k`` (A, 2) N/m and dashpots ``c`` (A, 2) N·s/m along x and y: the
        force ``−(k (x − x0) + c v)`` per axis, every step (an absorbing
        boundary: docs/theory.md, "Anchors and the absorbing base").
        Replaces earlier anchors; empty arrays remove them. Refused, naming the row, for an index out
        of range, a disk anchored twice, negative or non-finite values, or
        ``c Δt/m > 0.5`` or ``k Δt²/m > 0.25`` at the step in use."""
        idx = as_ids(np.atleast_1d(indices), "indices")
        n = len(idx)
        self._sim.set_anchors(idx, as_vec2(np.reshape(x0, (-1, 2)), "x0", n), as_vec2(np.reshape(k, (-1, 2)), "k", n),
                              as_vec2(np.reshape(c, (-1, 2)), "c", n))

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

    def set_positions(self, positions) -> None:
        """Replaces every position (m)."""
        self._sim.set_positions(as_vec2(positions, "positions", self.particles))

    def set_radii(self, radii) -> None:
        """Replaces every radius (m); masses follow."""
        self._sim.set_radii(as_vec1(radii, "radii", self.particles))

    def set_material_ids(self, material_ids) -> None:
        """Replaces every material id."""
        self._sim.set_material_ids(as_ids(material_ids, "material_ids", self.particles))

    def set_local_damping(self, alpha: float) -> None:
        """Changes Cundall's local damping α ∈ [0, 0.99]."""
        self._sim.set_local_damping(float(alpha))

    def set_sleep(self, speed: float | None, time: float | None = None) -> None:
        """Sleeping of quiet disks (docs/theory.md, "Sleeping"): with a speed
        ``speed`` v_s (m/s) and a time ``time`` τ (s), a free disk whose speeds
        and force measures (max(|F_x|, |F_y|)·τ/m, |M|·τ·R/I) all fall below
        v_s is stopped and left out of the step, and a disk at rest moves
        again when a measure passes 2·v_s; pairs whose disks all rest are not
        evaluated again. ``speed=None`` turns it off (the default: every disk
        integrated at every step). τ should reach the slowest period of the
        assembly over 2π. Every determinism of a run is kept; the results
        differ from a run without sleeping by what the thresholds allow."""
        if speed is None:
            self._sim.set_sleep(None)
        else:
            self._sim.set_sleep(float(speed), None if time is None else float(time))

    def set_threads(self, threads: int) -> None:
        """Changes the number of worker threads (results do not depend on it)."""
        self._sim.set_threads(int(threads))

    @property
    def pair_kernel(self) -> str:
        """The build of the pair kernel the steps run: ``"avx2"`` (four pairs a
        register, where the CPU has AVX2: the default there) or ``"scalar"``.
        Both give the same bits; setting one this CPU cannot run is refused."""
        return self._sim.pair_kernel

    @pair_kernel.setter
    def pair_kernel(self, name: str) -> None:
        self._sim.pair_kernel = str(name)

    def set_dt(self, dt: float | None = None) -> None:
        """Sets a user time step (s), refused above the stable one; None: automatic."""
        self._sim.set_dt(None if dt is None else float(dt))

    def set_bond_seed(self, seed: int) -> None:
        """Sets the seed of the bonds' strength draws (materials with a
        spread, ``pb_ten_cv``/``pb_coh_cv``): bonds made from now on get
        their pair's factors under it (an integer in [0, 2**64))."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
            raise InputError(f"invalid `bond_seed` = {seed!r}: an integer in [0, 2**64)")
        self._sim.set_bond_seed(int(seed))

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

    # -- read-back: arrays (copies) ---------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Positions, velocities, rotations, angular velocities, forces, moments, radii, ids (copies)."""
        return {k: getattr(self, k)() for k in ("positions", "velocities", "rotations", "angular_velocities", "forces",
                                                 "moments", "radii", "material_ids")}

    # -- read-back: scalars ---------------------------------------------
    def average_stress(self, area: float) -> tuple[float, float, float]:
        """(σxx, σxy, σyy) of the contact forces over ``area`` m² (Pa, tension +)."""
        return self._sim.average_stress(float(area))

    @property
    def dt(self) -> float:
        """Time step (s) the next step takes: chosen after set-up and held
        (a rebuild lowers it only when it exceeds the critical step). A
        set-up change is settled first (:meth:`settle`), so the value is
        true before the first step too."""
        self._sim.settle()
        return self._sim.dt

    def system_critical_dt(self, iterations: int = 80) -> dict[str, float]:
        """The critical step of the whole linearised assembly (Lanczos, no
        safety factor): ``omega_max`` (rad/s), ``critical_dt`` = 2/omega_max
        (s), ``damping_max`` (1/s: the dashpots' top rate μ_max, 0 without),
        ``bound_dt`` (s: the limit the system step uses, residual and dashpots
        included), ``per_disk_dt`` (SPEC 3's per-disk estimate, s),
        ``iterations``, ``residual``, ``links``."""
        return self._sim.system_critical_dt(int(iterations))

    def set_system_step(self, on: bool = True) -> None:
        """The automatic step follows the whole assembly's critical step
        (Lanczos, :meth:`system_critical_dt`; about 1.8 x longer steps on the
        cutting rocks) instead of the per-disk bound (the default)."""
        self._sim.set_system_step(bool(on))

    def __repr__(self) -> str:
        return f"Simulation(particles={self.particles}, step={self.step_count}, dt={self.dt:.3e} s)"


#: The verbs that only read the core back (or act without arguments): each is
#: written once, here, as (name, a property?, return type, doc), and becomes a
#: method or property of :class:`Simulation` that calls the core's own.
_FORWARDED = [
    ("pair_chunks", False, "tuple[int, int]", "``(chunks, skipped)``: pair chunks (1,024 pairs) of the steps so far, chunks × steps, and "
                                              "how many of them sleeping skipped."),
    ("resting", False, "int", "Free disks at rest (zero velocity and spin): with sleeping on, the disks asleep."),
    ("bond_seed", False, "int", "The seed of the bonds' strength draws (:meth:`set_bond_seed`)."),
    ("reset_contact_forces", False, "None", "Makes the current overlaps carry no force (a packing's genesis state)."),
    ("zero_velocities", False, "None", "Zeroes every velocity and angular velocity."),
    ("clear_walls", False, "None", "Removes every wall and body (e.g. the packing vessel)."),
    ("to_state_bytes", False, "bytes", "The full engine state (see :mod:`pebbledem.checkpoint`)."),
    ("positions", False, "np.ndarray", "(N, 2) centres (m)."),
    ("velocities", False, "np.ndarray", "(N, 2) velocities at the last half step (m/s)."),
    ("rotations", False, "np.ndarray", "(N,) rotations (rad)."),
    ("angular_velocities", False, "np.ndarray", "(N,) angular velocities (rad/s)."),
    ("forces", False, "np.ndarray", "(N, 2) resultant forces of the last step (N)."),
    ("moments", False, "np.ndarray", "(N,) resultant moments of the last step (N·m)."),
    ("radii", False, "np.ndarray", "(N,) radii (m)."),
    ("masses", False, "np.ndarray", "(N,) masses (kg, unscaled)."),
    ("material_ids", False, "np.ndarray", "(N,) material ids."),
    ("fixed", False, "np.ndarray", "(N,) fixed flags."),
    ("coordination", False, "np.ndarray", "(N,) contacts per particle (active pairs and wall contacts)."),
    ("escaped", False, "np.ndarray", "Indices of the disks taken out for leaving the domain, in order."),
    ("domains", False, "list", "The domain boxes, each as ((x_min, y_min, x_max, y_max), first particle of its group)."),
    ("wall_forces", False, "np.ndarray", "(W, 2) force on each wall in the last step (N)."),
    ("wall_segments", False, "np.ndarray", "(W, 4) wall end points ax, ay, bx, by (m)."),
    ("contacts", False, "dict[str, np.ndarray]", "Pairs carrying force: i, j, normal_force (N), force_x, force_y (on j, N), gap (m), "
                                                 "bonded."),
    ("bonds", False, "dict[str, np.ndarray]", "Bonds: i, j, state (1 intact, 2 broken), normal_force (N, tension +), shear_force (N), "
                                              "moment (N·m; 0 for a broken bond), ten_factor and coh_factor (the bond's "
                                              "factors on its material's σ̄_c and c̄: 1 without a spread)."),
    ("breaks", False, "dict[str, np.ndarray]", "The break log: step, time (s), x, y (m), mode (0 tension, 1 shear), i, j, mat_i, mat_j."),
    ("kinetic_energy", False, "float", "Translational plus rotational kinetic energy (J, unscaled masses)."),
    ("start_energy", False, "None", "Starts (or restarts) the energy budget from the state now: every later step adds up the work "
                                    "done on the disks and where it goes (docs/theory.md, \"Energy budget\")."),
    ("stop_energy", False, "None", "Stops the energy budget."),
    ("energy", False, "dict | None", "The energy budget now (J), None unless started: work by walls, bodies, applied loads, anchors "
                                     "and fixed disks; strain and kinetic energy now and at the start; dissipation by damping, "
                                     "friction, dashpots and sleeping; energy released by broken bonds; set-up changes "
                                     "(``outside``); the totals ``work_in``, ``dissipated``, ``strain``, ``kinetic`` and the "
                                     "``closure`` (J) with its ``closure_error`` relative to the budget's scale."),
    ("state_checksum", False, "int", "FNV-1a hash of every position and rotation: equal means bit-identical."),
    ("bytes_per_particle", False, "float", "State bytes per particle, contacts included."),
    ("active_contacts", False, "int", "Pairs carrying force now."),
    ("intact_bonds", False, "int", "Intact bonds."),
    ("break_count", False, "int", "Bond breaks so far."),
    ("settle", False, "None", "Settles a set-up change now rather than at the next step (the step chosen, a stale neighbour list "
                              "rebuilt): what :meth:`run` does first, so it changes no result. Raises when a user step exceeds the "
                              "stable step."),
    ("anchors", False, "dict", "The anchors, sorted by particle: ``indices`` (A,), ``x0``, ``k``, ``c`` (A, 2) in m, N/m, N·s/m."),
    ("sleep", True, "tuple[float, float] | None", "The sleeping thresholds ``(speed, time)`` (m/s, s), None when off."),
    ("particles", True, "int", "Number of disks."),
    ("step_count", True, "int", "Steps done."),
    ("time", True, "float", "Simulated time (s)."),
    ("system_step", True, "bool", "Whether the automatic step follows the whole assembly's critical step."),
    ("dt_changes", True, "int", "Times a rebuild lowered the held step (it exceeded the critical step)."),
    ("stable_dt", True, "float", "Stable time step, safety factor included (s)."),
    ("thickness", True, "float", "Out-of-plane thickness (m)."),
    ("density_scale", True, "float", "Mass scaling factor."),
    ("local_damping", True, "float", "Local damping α."),
    ("threads", True, "int", "Worker threads."),
    ("rebuild_count", True, "int", "Neighbour-list rebuilds so far (a diagnostic of the Verlet skin)."),
]


def _forwarder(name: str, is_property: bool, returns: str, doc: str):
    def verb(self):
        return getattr(self._sim, name) if is_property else getattr(self._sim, name)()

    verb.__name__, verb.__qualname__, verb.__doc__ = name, f"Simulation.{name}", doc
    verb.__annotations__ = {"return": returns}
    return property(verb) if is_property else verb


for _row in _FORWARDED:
    setattr(Simulation, _row[0], _forwarder(*_row))
del _row


def _pt(v) -> tuple[float, float]:
    """A 2-vector as a tuple of floats."""
    return (float(v[0]), float(v[1]))
