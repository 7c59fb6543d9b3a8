"""Uniaxial compression (UCS) tests of bonded samples (SPEC 6, paper section 3.2).

Two frictionless platens, wider than the sample, close on it: their speed ramps
linearly from 0 to ``platen_velocity`` (each) over ``ramp_steps`` steps, then
stays constant. Measured every ``record_every`` steps:

- axial stress ``σ = (F_top − F_bottom)/2 / (W·t)`` (compression positive),
  W the initial sample width;
- axial strain ``ε_a = (H₀ − gap)/H₀`` from the platen gap;
- lateral strain ``ε_l = (w − w₀)/w₀`` from *gauge* disks: the disks within
  2·R_max of the left and right faces in the middle third of the height, ``w``
  the distance between the mean x of the two groups.

The run stops once the stress has fallen below ``stop_fraction`` of its peak
after the peak, or at ``max_strain``. From the curve: UCS = peak stress;
Young's modulus **E = secant at 50% of the peak** (σ₅₀/ε_a at the first record
where σ ≥ 0.5·UCS, interpolated); Poisson's ratio ν = ε_l/ε_a at that same
point. Cracks are the broken bonds, by mode and by material pair; fragments are
the connected clusters of intact bonds.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from ._core import InputError
from .checkpoint import Checkpointer, Interrupted, Interrupts, read_checkpoint
from .engine import Simulation
from .io import atomic_path, write_h5, write_json
from .progress import Progress
from .sample import GRAVEL, MATRIX, Sample, SampleConfig, load_sample, make_sample

__all__ = [
    "UcsConfig", "UcsResult", "run_ucs", "fragments", "plot_curve", "plot_failure", "quasi_static_ratio",
    "dt_matching_density_scale", "DEFAULT_PLATEN_VELOCITY",
]

#: Largest platen velocity (each, m/s) we call quasi-static for a 0.3–0.5 mm
#: sandstone core; above it `run_ucs` warns with the ratio (see docs/ucs.md).
QUASI_STATIC_VELOCITY = 0.1

#: Default platen velocity (each, m/s): halving it changes the peak of the
#: 50 × 100 mm sandstone core by 1.2% (docs/ucs.md, benches/ucs.py quasistatic).
DEFAULT_PLATEN_VELOCITY = 0.025


@dataclass
class UcsConfig:
    """Inputs of a UCS test (SI)."""

    material: str = "sandstone"  #: matrix material: preset or FILE.toml[:NAME]
    gravel: float = 0.0  #: gravel content of a generated sample
    sample: str | None = None  #: a saved sample (HDF5) instead of a generated one
    width: float = 0.05
    height: float = 0.10
    seed: int = 1
    threads: int = 2
    platen_velocity: float = DEFAULT_PLATEN_VELOCITY  #: m/s, each platen
    ramp_steps: int = 8000  #: steps over which the platen speed ramps up from 0
    local_damping: float = 0.7
    stop_fraction: float = 0.8  #: stop when σ < stop_fraction · peak after the peak
    max_strain: float = 0.05
    record_every: int = 100  #: steps between curve rows
    vtk_every: int = 0  #: steps between VTK frames (0: initial and final frames only)
    #: Density factor of the gravel material only (explicit mass scaling for
    #: quasi-static work, SPEC 3; reported). See :func:`dt_matching_density_scale`.
    gravel_density_scale: float = 1.0

    def validate(self) -> None:
        if not (np.isfinite(self.gravel_density_scale) and 1 <= self.gravel_density_scale <= 100):
            raise InputError(f"invalid input `gravel_density_scale` = {self.gravel_density_scale}: a number in [1, 100]")
        if not (self.platen_velocity > 0 and np.isfinite(self.platen_velocity)):
            raise InputError(f"invalid input `platen_velocity` = {self.platen_velocity}: a finite number > 0 (m/s)")
        if not (0 < self.stop_fraction < 1):
            raise InputError(f"invalid input `stop_fraction` = {self.stop_fraction}: a number in (0, 1)")
        if not (0 < self.max_strain < 0.5):
            raise InputError(f"invalid input `max_strain` = {self.max_strain}: a number in (0, 0.5)")
        if self.ramp_steps < 0 or self.record_every < 1 or self.vtk_every < 0:
            raise InputError("invalid input: `ramp_steps` >= 0, `record_every` >= 1, `vtk_every` >= 0")
        if not (0 <= self.local_damping < 1):
            raise InputError(f"invalid input `local_damping` = {self.local_damping}: a number in [0, 1)")


def dt_matching_density_scale(matrix, gravel) -> float:
    """The density factor that gives gravel disks the critical time step of
    matrix disks of the same size (at least 1).

    A disk's stable step is ``√(m/Σk)``; its stiffnesses scale with the
    contact and bond moduli ``E* + Ē*``, its mass with the density, so the
    factor is ``((E*+Ē*)_g/ρ_g) / ((E*+Ē*)_m/ρ_m)``. Raising the stiff
    gravel's inertia to it lets a quasi-static test of a pebbled sample run
    at the matrix's time step (2.4 times larger for the calibrated
    presets) instead of the gravel's."""
    def rate(m):
        return (m.emod + m.pb_emod) / m.density

    return max(1.0, rate(gravel) / rate(matrix))


@dataclass
class UcsResult:
    """What a UCS test measured (SI)."""

    summary: dict
    strain: np.ndarray  #: axial strain
    stress: np.ndarray  #: axial stress (Pa, compression positive)
    lateral: np.ndarray  #: lateral strain
    time: np.ndarray  #: s
    breaks: dict  #: the break log (arrays)
    fragment_ids: np.ndarray  #: cluster id of each particle at the end
    final: dict  #: final particle state
    sample: Sample


def fragments(n: int, bonds_i: np.ndarray, bonds_j: np.ndarray) -> np.ndarray:
    """Cluster id of each of ``n`` particles, clusters = connected intact bonds."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    g = coo_matrix((np.ones(len(bonds_i)), (bonds_i, bonds_j)), shape=(n, n))
    _, labels = connected_components(g, directed=False)
    return labels


def _secant(strain: np.ndarray, stress: np.ndarray, lateral: np.ndarray, peak: float) -> tuple[float, float, float]:
    """(E, ν, ε) at the first crossing of 0.5·peak, linearly interpolated."""
    half = 0.5 * peak
    k = int(np.argmax(stress >= half))
    if k == 0:
        return float("nan"), float("nan"), float("nan")
    f = (half - stress[k - 1]) / (stress[k] - stress[k - 1])
    e = strain[k - 1] + f * (strain[k] - strain[k - 1])
    lat = lateral[k - 1] + f * (lateral[k] - lateral[k - 1])
    # Axial strain is compression-positive and lateral strain extension-positive.
    return half / e, lat / e, e


def _ucs_materials(sample: Sample, cfg: UcsConfig) -> list:
    """The sample's materials with the gravel's density scaled by the config."""
    mats = list(sample.materials)
    if cfg.gravel_density_scale != 1.0 and len(mats) > GRAVEL:
        g = mats[GRAVEL]
        mats[GRAVEL] = g.replace(density=g.density * cfg.gravel_density_scale)
    return mats


def _ucs_simulation(sample: Sample, cfg: UcsConfig) -> Simulation:
    """The test's simulation: the sample (its materials as the config scales them)."""
    scaled = dataclasses.replace(sample, materials=_ucs_materials(sample, cfg))
    return scaled.to_simulation(local_damping=cfg.local_damping, threads=cfg.threads)


def run_ucs(
    cfg: UcsConfig | None = None,
    out: str | Path | None = None,
    progress: bool = True,
    sample: Sample | None = None,
    *,
    checkpoint: str | Path | None = None,
    checkpoint_every_steps: int = 0,
    checkpoint_every_seconds: float = 60.0,
    resume: bool = False,
) -> UcsResult:
    """Runs one UCS test; writes results into ``out`` when given.

    With ``checkpoint``, the full state is written there every
    ``checkpoint_every_steps`` steps or ``checkpoint_every_seconds`` of wall
    time, and on SIGINT/SIGTERM (then :class:`~pebbledem.checkpoint.Interrupted`
    is raised); ``resume=True`` continues from it, bit-identically."""
    cfg = cfg or UcsConfig()
    cfg.validate()
    warnings = []
    if cfg.platen_velocity > QUASI_STATIC_VELOCITY:
        ratio = cfg.platen_velocity / QUASI_STATIC_VELOCITY
        warnings.append(
            f"platen velocity {cfg.platen_velocity} m/s is {ratio:.1f}x the quasi-static limit "
            f"{QUASI_STATIC_VELOCITY} m/s: the peak is rate-dependent"
        )
    t_start = time.perf_counter()
    if sample is None:
        if cfg.sample:
            sample = load_sample(cfg.sample)
        else:
            sample = make_sample(
                SampleConfig(width=cfg.width, height=cfg.height, gravel=cfg.gravel, matrix=cfg.material, seed=cfg.seed, threads=cfg.threads)
            )
    ckpt = Checkpointer(checkpoint, checkpoint_every_steps, checkpoint_every_seconds)
    if resume:
        if checkpoint is None:
            raise InputError("--resume needs a checkpoint path")
        core_sim, st, series = read_checkpoint(checkpoint)
        if st.get("kind") != "ucs" or st.get("config") != dataclasses.asdict(cfg):
            raise InputError(f"checkpoint {checkpoint} belongs to another run (kind or inputs differ)")
        sim = Simulation._wrap(core_sim, _ucs_materials(sample, cfg))
        strain, stress, lateral, times = (list(series[k]) for k in ("strain", "stress", "lateral", "time"))
    else:
        sim = _ucs_simulation(sample, cfg)
        pos, rad = sim.positions(), sim.radii()
        lo = (pos - rad[:, None]).min(axis=0)
        hi = (pos + rad[:, None]).max(axis=0)
        w0, h0 = hi[0] - lo[0], hi[1] - lo[1]
        ext = w0
        bottom = sim.add_wall((lo[0] - ext, lo[1]), (hi[0] + ext, lo[1]))
        top = sim.add_wall((hi[0] + ext, hi[1]), (lo[0] - ext, hi[1]))
        rmax = rad.max()
        mid = (pos[:, 1] > lo[1] + h0 / 3) & (pos[:, 1] < hi[1] - h0 / 3)
        left = np.flatnonzero(mid & (pos[:, 0] - rad < lo[0] + 2 * rmax))
        right = np.flatnonzero(mid & (pos[:, 0] + rad > hi[0] - 2 * rmax))
        if len(left) == 0 or len(right) == 0:
            raise InputError("sample too small for lateral gauges: no disks near the side faces")
        gauge0 = pos[right, 0].mean() - pos[left, 0].mean()
        # Steps needed to reach max_strain at full speed, plus the ramp.
        max_steps = int(cfg.max_strain * h0 / (2 * cfg.platen_velocity) / sim.dt) + cfg.ramp_steps + cfg.record_every
        st = {"kind": "ucs", "config": dataclasses.asdict(cfg), "done": 0, "peak": 0.0, "peak_k": 0, "max_steps": max_steps,
              "w0": w0, "h0": h0, "gauge0": gauge0, "left": left.tolist(), "right": right.tolist(), "bottom": bottom,
              "top": top, "vtk_frames": [], "bonds0": int(sim.intact_bonds())}
        strain, stress, lateral, times = [0.0], [0.0], [0.0], [0.0]
    left, right = np.array(st["left"]), np.array(st["right"])
    bottom, top, w0, h0, gauge0 = st["bottom"], st["top"], st["w0"], st["h0"], st["gauge0"]
    t = sim.thickness
    vtk = None
    installed = sample.bonds
    if out is not None:
        from .vtk import VtkSeries

        vtk = VtkSeries(Path(out) / "vtk", "ucs")
        vtk.frames = [tuple(f) for f in st["vtk_frames"]]
        if not resume:
            vtk.write(sim, installed)
    max_steps = st["max_steps"]
    bar = Progress(max_steps, "ucs", enabled=progress)

    def save() -> None:
        st["vtk_frames"] = [list(f) for f in vtk.frames] if vtk is not None else []
        ckpt.write(st["done"], sim.to_state_bytes(), st,
                   {"strain": strain, "stress": stress, "lateral": lateral, "time": times})

    with Interrupts() as irq:
        while st["done"] < max_steps:
            done = st["done"]
            k = cfg.record_every
            if done < cfg.ramp_steps:
                v = cfg.platen_velocity * min(1.0, (done + 0.5 * k) / max(cfg.ramp_steps, 1))
                sim.set_wall_velocity(bottom, (0.0, v))
                sim.set_wall_velocity(top, (0.0, -v))
            elif done - k < cfg.ramp_steps:
                sim.set_wall_velocity(bottom, (0.0, cfg.platen_velocity))
                sim.set_wall_velocity(top, (0.0, -cfg.platen_velocity))
            sim.run(k)
            done += k
            st["done"] = done
            f = sim.wall_forces()
            seg = sim.wall_segments()
            gap = seg[top, 1] - seg[bottom, 1]
            sig = 0.5 * (f[top, 1] - f[bottom, 1]) / (w0 * t)
            p = sim.positions()
            lat = (p[right, 0].mean() - p[left, 0].mean() - gauge0) / gauge0
            strain.append((h0 - gap) / h0)
            stress.append(sig)
            lateral.append(lat)
            times.append(sim.time)
            if sig > st["peak"]:
                st["peak"], st["peak_k"] = sig, len(stress) - 1
            if vtk is not None and cfg.vtk_every and done % cfg.vtk_every < k:
                vtk.write(sim, installed)
            bar.update(done, f"σ = {sig / 1e6:7.2f} MPa  peak {st['peak'] / 1e6:7.2f} MPa")
            peak = st["peak"]
            # A drop counts as failure only once bonds have broken: a bonded core
            # cannot soften without cracks, and an elastic transient early in
            # the loading (a wave between the platens) must not end the test.
            if peak > 0 and len(stress) - 1 > st["peak_k"] and sig < cfg.stop_fraction * peak and (
                sim.intact_bonds() < st.get("bonds0", 0) or st.get("bonds0", 0) == 0
            ):
                break
            if irq.caught is not None:
                bar.close()
                if ckpt.path is not None:
                    save()
                if out is not None:
                    write_json(Path(out) / "partial_summary.json", {
                        "partial": True, "steps": done, "simulated_time_s": sim.time, "peak_so_far_pa": st["peak"],
                        "cracks_so_far": int(len(sim.breaks()["step"])), "checkpoint": str(ckpt.path) if ckpt.path else None,
                        "signal": irq.caught,
                    })
                raise Interrupted(
                    f"interrupted by signal {irq.caught} at step {done}"
                    + (f"; checkpoint {ckpt.path} written: rerun the same command with --resume to continue" if ckpt.path else "")
                )
            if ckpt.due(done):
                save()
    peak, peak_k = st["peak"], st["peak_k"]
    bar.close()
    strain_a, stress_a, lateral_a = np.array(strain), np.array(stress), np.array(lateral)
    stopped_post_peak = bool(peak > 0 and stress_a[-1] < cfg.stop_fraction * peak)
    e50, nu, e_at = _secant(strain_a, stress_a, lateral_a, peak)
    brk = sim.breaks()
    b = sim.bonds()
    ok = b["state"] == 1
    frag = fragments(sim.particles, b["i"][ok], b["j"][ok])
    sizes = np.bincount(frag)
    mi, mj = brk["mat_i"], brk["mat_j"]
    pair = np.where((mi == MATRIX) & (mj == MATRIX), "matrix", np.where((mi == GRAVEL) & (mj == GRAVEL), "gravel", "interface"))
    cracks_by = {
        f"{kind}_{mode}": int(np.sum((pair == kind) & (brk["mode"] == code)))
        for kind in ("matrix", "interface", "gravel")
        for mode, code in (("tensile", 0), ("shear", 1))
    }
    summary = {
        "ucs_pa": float(peak),
        "youngs_modulus_pa": float(e50),
        "poisson_ratio": float(nu),
        "modulus_definition": "secant at 50% of peak",
        "strain_at_peak": float(strain_a[peak_k]),
        "strain_at_half_peak": float(e_at),
        "cracks_tensile": int(np.sum(brk["mode"] == 0)),
        "cracks_shear": int(np.sum(brk["mode"] == 1)),
        "cracks_by_material": cracks_by,
        "fragments": int(np.sum(sizes >= 10)),
        "clusters_all": int(len(sizes)),
        "largest_fragment_particles": int(sizes.max()),
        "particles": int(sim.particles),
        "bonds_installed": int(len(sample.bonds)),
        "gravel_fraction_polygons": float(sample.report.get("gravel_fraction_polygons", 0.0)),
        "seed": int(sample.config.seed),
        "platen_velocity_m_per_s": cfg.platen_velocity,
        "local_damping": cfg.local_damping,
        "density_scale": sim.density_scale,
        "gravel_density_scale": cfg.gravel_density_scale,
        "thickness_m": t,
        "dt_s": sim.dt,
        "steps": int(sim.step_count),
        "simulated_time_s": float(sim.time),
        "stopped_post_peak": stopped_post_peak,
        "wall_seconds": time.perf_counter() - t_start,
        "checkpoints_written": ckpt.written,
        "checkpoint_seconds": ckpt.seconds,
        "resumed": resume,
        "threads": cfg.threads,
        "warnings": warnings,
        "pebbledem_version": _core.__version__,
    }
    res = UcsResult(summary, strain_a, stress_a, lateral_a, np.array(times), brk, frag, sim.state(), sample)
    if out is not None:
        if vtk is not None:
            vtk.write(sim, installed)
        _write(res, cfg, Path(out))
    return res


def _write(res: UcsResult, cfg: UcsConfig, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "curve.csv") as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "axial_strain", "axial_stress_pa", "lateral_strain"])
        for row in zip(res.time, res.strain, res.stress, res.lateral):
            w.writerow([repr(float(x)) for x in row])
    write_h5(
        out / "ucs.h5",
        kind="ucs",
        inputs=dataclasses.asdict(cfg) | {"sample_config": dataclasses.asdict(res.sample.config)},
        seed=res.sample.config.seed,
        groups={
            "curve": {"time": res.time, "axial_strain": res.strain, "axial_stress": res.stress, "lateral_strain": res.lateral},
            "final": res.final | {"fragment_id": res.fragment_ids},
            "breaks": res.breaks,
            "sample": {"bonds": res.sample.bonds, "polygons": res.sample.polygons},
        },
        units={
            "time": "s", "axial_strain": "1", "axial_stress": "Pa", "lateral_strain": "1", "positions": "m",
            "velocities": "m/s", "rotations": "rad", "angular_velocities": "rad/s", "forces": "N", "moments": "N*m",
            "radii": "m", "x": "m", "y": "m",
        },
        attrs={"summary": json.dumps(res.summary)},
    )
    plot_curve(res, out / "curve.png")
    plot_failure(res, out / "failure.png")
    write_json(out / "summary.json", res.summary)


def plot_curve(res: UcsResult, path: Path) -> None:
    """Stress–strain (axial and lateral) curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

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

    from .plots import draw_cracks, draw_disks, save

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


def quasi_static_ratio(cfg: UcsConfig, sample: Sample | None = None, progress: bool = False) -> dict:
    """Runs the test at ``platen_velocity`` and at half of it on the same
    sample; returns both peaks and their relative difference."""
    if sample is None:
        sample = make_sample(SampleConfig(width=cfg.width, height=cfg.height, gravel=cfg.gravel, matrix=cfg.material, seed=cfg.seed, threads=cfg.threads))
    a = run_ucs(cfg, sample=sample, progress=progress)
    half = dataclasses.replace(cfg, platen_velocity=cfg.platen_velocity / 2, ramp_steps=2 * cfg.ramp_steps)
    b = run_ucs(half, sample=sample, progress=progress)
    pa, pb = a.summary["ucs_pa"], b.summary["ucs_pa"]
    return {"velocity": cfg.platen_velocity, "ucs_pa": pa, "ucs_half_velocity_pa": pb, "relative_difference": abs(pa - pb) / pb}
