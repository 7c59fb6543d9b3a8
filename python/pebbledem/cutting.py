"""PDC cutting of a pebbled-sandstone rock under a spring–mass drive, Stribeck
friction and composite impact loads (paper section 4, SPEC 7–8).

The cutter is a rigid, translation-only polygon (16 mm × 8 mm, density
3200 kg/m³, cutting face tilted back by the 15° back-rake angle) whose faces
contact the disks with the disks' own linear law and Stribeck friction
(Eq. 12). Horizontally it is pulled by the two-stage drive chain (driving
point at v_t, k_hp/c_hp, M_eq, k_hb/c_hb, paper Table 3), integrated exactly
(see ``pebbledem-core/src/drive.rs``); vertically it is pressed by the weight on
bit; the composite impact (Eq. 13) adds ``(q·F_wob/2)(1 + sin 2πft)`` on both
axes. Stick–slip thus comes from the drive's compliance, not from a prescribed
cutter speed. A kinematic mode (constant speed and depth, a scratch test) is
there too.

Mass scaling multiplies the *rock's* particle densities (not the cutter's nor
the chain's) to allow a larger time step; it is explicit (``mass_scaling``)
and reported in every result.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from ._core import InputError
from .checkpoint import Checkpointer, Interrupted, Interrupts, read_checkpoint
from .engine import Simulation
from .io import read_toml, write_h5, write_json
from .progress import Progress
from .sample import SampleConfig, make_sample
from .ucs import fragments

__all__ = ["CutConfig", "CASES", "run_cut", "stick_stats", "load_case"]

#: The paper's test set (our reading of its text, SPEC 7).
CASES = {
    "T-1": {"q_h": 0.0, "q_v": 0.0},
    "T-2": {"q_h": 0.0, "q_v": 0.4},
    "T-3": {"q_h": 0.4, "q_v": 0.0},
    "T-4": {"q_h": 0.4, "q_v": 0.4},
}


def _preferred(name: str) -> str:
    """``NAME-calibrated`` when that preset ships with the package, else ``NAME``."""
    from .materials import PRESETS

    return f"{name}-calibrated" if f"{name}-calibrated" in PRESETS else name


@dataclass
class CutConfig:
    """Inputs of a cutting run (SI)."""

    q_h: float = 0.0  #: horizontal impact amplitude coefficient
    q_v: float = 0.0  #: vertical impact amplitude coefficient
    freq: float = 200.0  #: impact frequency (Hz)
    f_wob: float = 2000.0  #: weight on bit (N); section 4.3 of the paper
    v_t: float = 1.0  #: driving-point velocity (m/s)
    cut_length: float = 0.16  #: horizontal cutter travel (m)
    rock_width: float = 0.20
    rock_height: float = 0.04
    gravel: float = 0.4
    rmin: float = 0.3e-3
    rmax: float = 0.5e-3
    depth_of_cut: float = 1e-3  #: initial depth of cut (m)
    cutter_height: float = 0.016
    cutter_thickness: float = 0.008
    back_rake_deg: float = 15.0
    cutter_density: float = 3200.0
    mu_s: float = 0.82  #: Stribeck static coefficient
    mu_d_ratio: float = 0.7  #: μ_d = ratio · μ_s
    v_r: float = 0.2  #: Stribeck velocity (m/s)
    k_hb: float = 1e9
    c_hp: float = 5e4
    alpha: float = 0.005  #: m_pdc / M_eq
    beta: float = 0.01  #: k_hp / k_hb
    gamma: float = 0.001  #: c_hp / c_hb
    thickness: float = 1.0  #: out-of-plane thickness t (m), paper Eq. 10
    local_damping: float = 0.05  #: small: cutting is dynamic
    mass_scaling: float = 1.0  #: rock density factor (1 = none: a scaled rock changes the cutter's bounce, docs/cutting.md)
    kinematic: bool = False  #: scratch test: constant v_t and depth
    matrix: str = dataclasses.field(default_factory=lambda: _preferred("sandstone"))  #: calibrated preset when shipped
    gravel_material: str = dataclasses.field(default_factory=lambda: _preferred("gravel"))
    seed: int = 1
    threads: int = 2
    record_every: float = 2e-5  #: s between time-series rows
    stick_threshold: float = 0.05  #: stuck when |v| < threshold · v_t
    name: str = "custom"

    @property
    def cutter_mass(self) -> float:
        """m_pdc (kg): density × 16 mm × 8 mm × thickness."""
        return self.cutter_density * self.cutter_height * self.cutter_thickness * self.thickness

    def drive_params(self) -> dict[str, float]:
        """The drive chain of paper Table 3 from its ratios, the one place they
        are turned into springs, dampers and masses (SI): ``k_hp = β·k_hb``,
        ``M_eq = m_pdc/α``, ``c_hb = c_hp/γ``; keys as
        :meth:`pebbledem.engine.Simulation.set_body_drive` takes them."""
        return {"v_t": self.v_t, "k_hp": self.beta * self.k_hb, "c_hp": self.c_hp, "m_eq": self.cutter_mass / self.alpha,
                "k_hb": self.k_hb, "c_hb": self.c_hp / self.gamma}

    @property
    def drive_damping_ratio(self) -> float:
        """ζ = c_hp / (2 √(k_hp M_eq)) of the drive's mass stage."""
        d = self.drive_params()
        return d["c_hp"] / (2 * math.sqrt(d["k_hp"] * d["m_eq"]))

    def validate(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            want = {"float": (int, float), "int": (int,), "bool": (bool,), "str": (str,)}.get(str(f.type))
            if want and (not isinstance(v, want) or (isinstance(v, bool) and bool not in want)):
                raise InputError(f"invalid input `{f.name}` = {v!r}: must be a {f.type}")

        def pos(k):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"invalid input `{k}` = {v}: a finite number > 0")

        for k in ("v_t", "cut_length", "rock_width", "rock_height", "rmin", "rmax", "depth_of_cut", "cutter_height",
                  "cutter_thickness", "cutter_density", "v_r", "k_hb", "c_hp", "alpha", "beta", "gamma", "thickness",
                  "mass_scaling", "record_every"):
            pos(k)
        for k in ("q_h", "q_v", "freq", "f_wob", "mu_s"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"invalid input `{k}` = {v}: a finite number >= 0")
        if not (0 < self.mu_d_ratio <= 1):
            raise InputError(f"invalid input `mu_d_ratio` = {self.mu_d_ratio}: in (0, 1]")
        if self.depth_of_cut >= self.rock_height:
            raise InputError(f"invalid input `depth_of_cut` = {self.depth_of_cut} m: must be smaller than the rock height {self.rock_height} m")
        if self.cut_length + self.cutter_thickness + 0.004 > self.rock_width:
            raise InputError(
                f"invalid input `cut_length` = {self.cut_length} m: the cutter must stay on the rock "
                f"(at most {self.rock_width - self.cutter_thickness - 0.004:.4f} m for a {self.rock_width} m rock)"
            )
        if not (0 <= self.back_rake_deg < 60):
            raise InputError(f"invalid input `back_rake_deg` = {self.back_rake_deg}: in [0, 60)")


def load_case(spec: str) -> dict:
    """A named case (T-1 … T-4) or a TOML file of CutConfig fields."""
    if spec in CASES:
        return dict(CASES[spec]) | {"name": spec}
    p = Path(spec)
    if p.suffix != ".toml":
        raise InputError(f"unknown case `{spec}`: {sorted(CASES)} or FILE.toml")
    d = read_toml(p, "case file")
    known = {f.name for f in dataclasses.fields(CutConfig)}
    bad = sorted(set(d) - known)
    if bad:
        raise InputError(f"case file {p}: unknown keys {bad}; allowed: {sorted(known)}")
    return d | {"name": d.get("name", p.stem)}


def stick_stats(v: np.ndarray, v_ref: float, threshold: float) -> tuple[float, int]:
    """Fraction of samples with |v| < threshold·v_ref, and number of stick episodes."""
    stuck = np.abs(v) < threshold * v_ref
    episodes = int(np.sum(stuck[1:] & ~stuck[:-1]) + (1 if len(stuck) and stuck[0] else 0))
    return float(stuck.mean()) if len(stuck) else 0.0, episodes


def _cutter_vertices(cfg: CutConfig, x_face: float, y_tip: float) -> np.ndarray:
    """Counter-clockwise rectangle: the cutting face leans back by the rake angle."""
    a = math.radians(cfg.back_rake_deg)
    h, w = cfg.cutter_height, cfg.cutter_thickness
    up = np.array([-math.sin(a), math.cos(a)])  # along the face, leaning back (−x)
    back = np.array([-math.cos(a), -math.sin(a)])  # into the cutter body
    tip = np.array([x_face, y_tip])
    return np.array([tip, tip + up * h, tip + up * h + back * w, tip + back * w])[::-1].copy()


def _domain(cfg: CutConfig, pos: np.ndarray, rad: np.ndarray) -> tuple[float, float, float, float]:
    """The box a chip must leave to be taken out of the run (SI): the rock
    plus two cutter heights above it (the cutter's top sits one height up, so
    a bounce of a whole height still clears a chip frozen at the edge), the
    cutter's width and two heights behind its start, ten largest radii at the
    far end and below. With no gravity a chip outside never comes back."""
    h, r = cfg.cutter_height, cfg.rmax
    return (float((pos[:, 0] - rad).min()) - cfg.cutter_thickness - 2 * h, float((pos[:, 1] - rad).min()) - 10 * r,
            float((pos[:, 0] + rad).max()) + 10 * r, float((pos[:, 1] + rad).max()) + 2 * h)


def run_cut(
    cfg: CutConfig,
    out: str | Path | None = None,
    progress: bool = True,
    *,
    checkpoint: str | Path | None = None,
    checkpoint_every_steps: int = 0,
    checkpoint_every_seconds: float = 60.0,
    resume: bool = False,
) -> dict:
    """Runs one cutting case; writes results into ``out`` when given; returns
    the summary. Checkpoints and ``resume`` work as in :func:`pebbledem.ucs.run_ucs`."""
    cfg.validate()
    t0 = time.perf_counter()
    sample = make_sample(
        SampleConfig(width=cfg.rock_width, height=cfg.rock_height, rmin=cfg.rmin, rmax=cfg.rmax, gravel=cfg.gravel,
                     matrix=cfg.matrix, gravel_material=cfg.gravel_material, thickness=cfg.thickness, seed=cfg.seed, threads=cfg.threads)
    )
    sim = sample.to_simulation(local_damping=cfg.local_damping, density_scale=cfg.mass_scaling, threads=cfg.threads)
    pos, rad = sim.positions(), sim.radii()
    base = np.flatnonzero(pos[:, 1] - rad < 2 * cfg.rmax)
    sim.set_fixed(base)
    top = float((pos[:, 1] + rad).max())
    left = float((pos[:, 0] - rad).min())
    y_tip = top - cfg.depth_of_cut
    verts = _cutter_vertices(cfg, left - 1e-5, y_tip)
    verts[:, 0] -= verts[:, 0].max() - (left - 1e-5)  # whole cutter left of the rock
    mass = cfg.cutter_mass
    mu_d = cfg.mu_d_ratio * cfg.mu_s
    if cfg.kinematic:
        body = sim.add_body(verts, mass, velocity=(cfg.v_t, 0.0), friction=cfg.mu_s, dynamic=False)
    else:
        body = sim.add_body(verts, mass, velocity=(0.0, 0.0), friction=cfg.mu_s, dynamic=True)
        sim.set_body_drive(body, **cfg.drive_params())
        sim.set_body_impact(body, f_wob=cfg.f_wob, q_h=cfg.q_h, q_v=cfg.q_v, freq=cfg.freq)
    sim.set_body_stribeck(body, mu_s=cfg.mu_s, mu_d=mu_d, v_r=cfg.v_r)
    sim.set_domain(_domain(cfg, pos, rad))
    dt = sim.dt
    chunk = max(1, int(round(cfg.record_every / dt)))
    t_end = cfg.cut_length / cfg.v_t * (1.0 if cfg.kinematic else 1.5)
    lp = {"kind": "cut", "config": dataclasses.asdict(cfg), "done": 0, "chunk": chunk, "max_steps": int(t_end / dt) + chunk,
          "tip0": float(verts[:, 1].min()), "top": top, "body": body}
    rows: list = []
    ckpt = Checkpointer(checkpoint, checkpoint_every_steps, checkpoint_every_seconds)
    if resume:
        if checkpoint is None:
            raise InputError("--resume needs a checkpoint path")
        core_sim, lp_saved, series = read_checkpoint(checkpoint)
        if lp_saved.get("kind") != "cut" or lp_saved.get("config") != lp["config"]:
            raise InputError(f"checkpoint {checkpoint} belongs to another run (kind or inputs differ)")
        lp = lp_saved
        sim = Simulation._wrap(core_sim, sim.materials)
        rows = np.asarray(series["rows"]).reshape(-1, 13).tolist() if len(series["rows"]) else []
    chunk, max_steps, tip0, top, body = lp["chunk"], lp["max_steps"], lp["tip0"], lp["top"], lp["body"]
    bar = Progress(cfg.cut_length, f"cut {cfg.name}", enabled=progress)
    with Interrupts() as irq:
        while lp["done"] < max_steps:
            sim.run(chunk)
            lp["done"] += chunk
            st = sim.body_state(body)
            x_c, y_c = st["displacement"]
            rows.append([
                sim.time, st.get("x_p", cfg.v_t * sim.time), st.get("x_m", x_c), st.get("v_m", cfg.v_t), x_c, y_c,
                st["velocity"][0], st["velocity"][1], st.get("thrust", float("nan")), st["contact_force"][0],
                st["contact_force"][1], top - (tip0 + y_c), float(sim.break_count()),
            ])
            bar.update(min(x_c, cfg.cut_length), f"t = {1e3 * sim.time:7.3f} ms  v_c = {st['velocity'][0]:6.3f} m/s  depth = {1e3 * (top - tip0 - y_c):6.3f} mm")
            if x_c >= cfg.cut_length:
                break
            if irq.caught is not None or ckpt.due(lp["done"]):
                if ckpt.path is not None:
                    ckpt.write(lp["done"], sim.to_state_bytes(), lp, {"rows": np.asarray(rows, dtype=float).ravel()})
                if irq.caught is not None:
                    bar.close()
                    if out is not None:
                        write_json(Path(out) / "partial_summary.json", {"partial": True, "steps": lp["done"], "simulated_time_s": sim.time,
                                                                       "cut_so_far_m": x_c, "checkpoint": str(ckpt.path) if ckpt.path else None})
                    raise Interrupted(
                        f"interrupted by signal {irq.caught} at step {lp['done']}"
                        + (f"; checkpoint {ckpt.path} written: rerun the same command with --resume to continue" if ckpt.path else "")
                    )
    bar.close()
    cols = ["time", "x_p", "x_m", "v_m", "x_c", "y_c", "v_cx", "v_cy", "thrust", "f_x", "f_y", "depth", "bonds_broken"]
    ts = {c: np.array([r[k] for r in rows]) for k, c in enumerate(cols)}
    summary = _summarise(cfg, sim, sample, ts, body)
    summary["wall_seconds"] = time.perf_counter() - t0
    summary["checkpoints_written"] = ckpt.written
    summary["checkpoint_seconds"] = ckpt.seconds
    summary["resumed"] = resume
    if out is not None:
        _write(cfg, out, sim, sample, ts, summary)
    return summary


def _summarise(cfg: CutConfig, sim, sample, ts: dict, body: int) -> dict:
    n = len(ts["time"])
    steady = ts["x_c"] >= 0.1 * min(cfg.cut_length, ts["x_c"].max()) if n else np.zeros(0, bool)
    if steady.sum() < 3:
        steady = np.ones(n, bool)
    vcx, vm = ts["v_cx"][steady], ts["v_m"][steady]
    frac_c, episodes = stick_stats(vcx, cfg.v_t, cfg.stick_threshold)
    frac_m, _ = stick_stats(vm, cfg.v_t, cfg.stick_threshold)
    vmean = float(vcx.mean())
    # Work done on the rock: −∫ F_contact · v dt (F_contact is the rock's force on the cutter).
    dx = np.diff(np.concatenate([[0.0], ts["x_c"]]))
    dy = np.diff(np.concatenate([[0.0], ts["y_c"]]))
    work = float(-np.sum(ts["f_x"] * dx + ts["f_y"] * dy))
    depth = ts["depth"][steady]
    mean_depth = float(np.clip(depth, 0, None).mean())
    swept = mean_depth * float(ts["x_c"][-1]) * cfg.thickness
    b = sim.bonds()
    ok = b["state"] == 1
    frag = fragments(sim.particles, b["i"][ok], b["j"][ok])
    sizes = np.bincount(frag)
    main = int(np.argmax(sizes))
    detached = frag != main
    rad = sim.radii()
    detached_volume = float(np.sum(np.pi * rad[detached] ** 2) * cfg.thickness)
    brk = sim.breaks()
    # Gravel stripped whole: a polygon whose particles all left the main rock together.
    stripped = 0
    if len(sample.polygons):
        from . import _core as core

        inside = core.containing_polygon(sample.positions, sample.polygons)
        for k in range(len(sample.polygons)):
            members = np.flatnonzero(inside == k)
            if len(members) >= 3 and detached[members].all() and len(set(frag[members])) == 1:
                stripped += 1
    removed = swept if swept > 0 else float("nan")
    return {
        "case": cfg.name,
        "q_h": cfg.q_h, "q_v": cfg.q_v, "freq_hz": cfg.freq, "f_wob_n": cfg.f_wob, "v_t": cfg.v_t,
        "stick_threshold_m_per_s": cfg.stick_threshold * cfg.v_t,
        "stick_fraction_cutter": frac_c,
        "stick_fraction_mass": frac_m,
        "stick_episodes": episodes,
        "stick_slip_severity": float((vcx.max() - vcx.min()) / (2 * vmean)) if vmean > 0 else float("inf"),
        "vcx_mean": vmean,
        "vcx_std": float(vcx.std()),
        "vcy_std": float(ts["v_cy"][steady].std()),
        "vcx_quartiles": [float(q) for q in np.percentile(vcx, [0, 25, 50, 75, 100])],
        "vcy_quartiles": [float(q) for q in np.percentile(ts["v_cy"][steady], [0, 25, 50, 75, 100])],
        "thrust_mean": float(np.nanmean(ts["thrust"][steady])) if not cfg.kinematic else float(-ts["f_x"][steady].mean()),
        "thrust_std": float(np.nanstd(ts["thrust"][steady])) if not cfg.kinematic else float(ts["f_x"][steady].std()),
        "mean_force_x_n": float(-ts["f_x"][steady].mean()),
        "mean_force_y_n": float(ts["f_y"][steady].mean()),
        "work_j": work,
        "mse_pa": work / removed if removed == removed and removed > 0 else None,
        "mse_detached_pa": work / detached_volume if detached_volume > 0 else None,
        "removed_volume_swept_m3": swept,
        "removed_volume_detached_m3": detached_volume,
        "mean_depth_m": mean_depth,
        "cracks_tensile": int(np.sum(brk["mode"] == 0)),
        "cracks_shear": int(np.sum(brk["mode"] == 1)),
        "fragments": int(np.sum(sizes[np.arange(len(sizes)) != main] >= 2)),
        "stripped_gravels": stripped,
        "cut_length_m": float(ts["x_c"][-1]) if len(ts["x_c"]) else 0.0,
        "simulated_time_s": float(sim.time),
        "steps": int(sim.step_count),
        "dt_s": float(sim.dt),
        "escaped_particles": int(len(sim.escaped())),
        "neighbour_rebuilds": int(sim.rebuild_count),
        "mass_scaling": cfg.mass_scaling,
        "thickness_m": cfg.thickness,
        "particles": int(sim.particles),
        "kinematic": cfg.kinematic,
        "seed": cfg.seed,
        "pebbledem_version": _core.__version__,
    }


def _write(cfg: CutConfig, out, sim, sample, ts: dict, summary: dict) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    units = {"time": "s", "x_p": "m", "x_m": "m", "v_m": "m/s", "x_c": "m", "y_c": "m", "v_cx": "m/s", "v_cy": "m/s",
             "thrust": "N", "f_x": "N", "f_y": "N", "depth": "m", "bonds_broken": "1", "positions": "m", "radii": "m",
             "velocities": "m/s", "x": "m", "y": "m"}
    write_h5(out / "cut.h5", kind="cut", inputs=dataclasses.asdict(cfg), seed=cfg.seed,
             groups={"series": ts, "final": sim.state(), "breaks": sim.breaks()}, units=units,
             attrs={"summary": json.dumps(summary), "series_note": "f_x, f_y: force of the rock on the cutter; thrust: k_hb/c_hb stage"})
    write_json(out / "summary.json", summary)
    _plots(out, sim, ts, summary, cfg)
    from .vtk import VtkSeries

    VtkSeries(out / "vtk", "cut").write(sim, sample.bonds)


def _plots(out: Path, sim, ts: dict, s: dict, cfg: CutConfig) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import draw_cracks, draw_disks, material_colours, save

    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True, dpi=150)
    t = 1e3 * ts["time"]
    axes[0].plot(t, ts["v_cx"], label="v_cx (cutter)", linewidth=0.7)
    axes[0].plot(t, ts["v_m"], label="v_m (mass)", linewidth=0.7)
    axes[0].set_ylabel("m/s")
    axes[0].legend(fontsize=7)
    axes[1].plot(t, ts["v_cy"], linewidth=0.7, color="C2")
    axes[1].set_ylabel("v_cy (m/s)")
    axes[2].plot(t, ts["thrust"], label="thrust F_t", linewidth=0.7)
    axes[2].plot(t, -ts["f_x"], label="rock resistance −F_x", linewidth=0.7)
    axes[2].set_ylabel("N")
    axes[2].set_xlabel("time (ms)")
    axes[2].legend(fontsize=7)
    fig.suptitle(f"{s['case']}: stick fraction {s['stick_fraction_cutter']:.2f}, severity {s['stick_slip_severity']:.2f}", fontsize=9)
    fig.tight_layout()
    save(fig, out / "fig14_signals.png")
    pos, rad, mat = sim.positions(), sim.radii(), sim.material_ids()
    fig, ax = plt.subplots(figsize=(10, 3), dpi=150)
    draw_disks(ax, pos, rad, material_colours(mat))
    b = sim.breaks()
    draw_cracks(ax, b["x"], b["y"], b["mode"], size=0.8)
    seg = sim.wall_segments()[-4:]
    ax.fill(seg[:, 0], seg[:, 1], color="#3060a0", alpha=0.8)
    ax.set_aspect("equal")
    # The rock spans [0, W] × [0, H]; chips thrown further are left out of the frame.
    ax.set_xlim(-0.012, cfg.rock_width + 0.002)
    ax.set_ylim(-0.002, cfg.rock_height + 0.018)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{s['case']}: {s['cracks_tensile']} tensile, {s['cracks_shear']} shear cracks, {s['fragments']} chips", fontsize=9)
    fig.tight_layout()
    save(fig, out / "fig13_rock.png")


#: Summary figures of the cross-case table (means over seeds when several).
TABLE_KEYS = ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes", "stick_slip_severity", "vcx_std",
              "vcy_std", "thrust_mean", "thrust_std", "mse_pa", "mean_depth_m", "cracks_tensile", "cracks_shear",
              "fragments", "stripped_gravels")


def run_cases(names: list[str], out: str | Path, base: dict | None = None, progress: bool = True,
              seeds: list[int] | None = None) -> dict:
    """Runs named cases (T-1 … T-4) into ``out/<case>/`` (a case already there
    is reused), then the cross-case figures (paper Fig. 15, 16) and table.

    With several ``seeds`` every case runs on each seed's rock, into
    ``out/<case>/seed-<s>/``, and the table and the claims use the seed means
    (with their standard deviations beside them): one cut of a bouncing cutter
    is chaotic, and a single rock cannot tell two cases apart
    (docs/cutting.md)."""
    out = Path(out)
    seeds = list(seeds) if seeds else [int((base or {}).get("seed", 1))]
    if len(set(seeds)) != len(seeds):
        raise InputError(f"invalid input `seeds` = {seeds}: each seed once")
    known = {f.name for f in dataclasses.fields(CutConfig)}
    rows = []
    for name in names:
        runs = []
        for seed in seeds:
            d = out / name if len(seeds) == 1 else out / name / f"seed-{seed}"
            if (d / "summary.json").exists():
                runs.append(json.loads((d / "summary.json").read_text()))
                continue
            fields = (base or {}) | load_case(name) | {"seed": seed}
            runs.append(run_cut(CutConfig(**{k: v for k, v in fields.items() if k in known}), out=d, progress=progress))
        rows.append(_seed_mean(runs))
    _case_figures(out, rows)
    table = [{k: r[k] for k in ("case", "q_h", "q_v", "seeds") + TABLE_KEYS}
             | {f"{k}_seed_std": r[f"{k}_seed_std"] for k in TABLE_KEYS if f"{k}_seed_std" in r} for r in rows]
    claims = _claims({r["case"]: r for r in rows})
    write_json(out / "cases.json", {"seeds": seeds, "table": table, "claims": claims})
    return {"seeds": seeds, "table": table, "claims": claims}


def _seed_mean(runs: list[dict]) -> dict:
    """One row for a case: its summary when one seed ran, else the seed means of
    the table figures and quartiles, with ``<key>_seed_std`` beside each figure."""
    row = dict(runs[0]) | {"seeds": [r["seed"] for r in runs]}
    if len(runs) == 1:
        return row
    for k in TABLE_KEYS:
        v = np.array([r[k] if r[k] is not None else np.nan for r in runs], dtype=float)
        row[k] = float(np.nanmean(v)) if np.isfinite(v).any() else None
        row[f"{k}_seed_std"] = float(np.nanstd(v, ddof=1)) if np.isfinite(v).sum() > 1 else None
    for k in ("vcx_quartiles", "vcy_quartiles"):
        row[k] = np.mean([r[k] for r in runs], axis=0).tolist()
    return row


def _claims(by: dict) -> list[dict]:
    """The paper's claims (SPEC 7) checked on our numbers."""
    out = []
    if all(k in by for k in ("T-1", "T-2", "T-3", "T-4")):
        t1, t2, t3, t4 = (by[k] for k in ("T-1", "T-2", "T-3", "T-4"))
        every = all(by[k]["stick_fraction_cutter"] > 0 for k in by)
        out.append({"claim": "every case shows stick-slip (v_cx = 0 moments)", "holds": every,
                    "numbers": {k: by[k]["stick_fraction_cutter"] for k in by}})
        least = min(by, key=lambda k: by[k]["stick_slip_severity"])
        out.append({"claim": "T-4 has the least stick-slip", "holds": least == "T-4",
                    "numbers": {k: by[k]["stick_slip_severity"] for k in by}})
        smooth = min(by, key=lambda k: by[k]["thrust_std"])
        out.append({"claim": "T-4 has the smallest thrust fluctuation", "holds": smooth == "T-4",
                    "numbers": {k: by[k]["thrust_std"] for k in by}})
        out.append({"claim": "vertical impact alone can worsen the vibration (T-2 vs T-1)",
                    "holds": t2["vcx_std"] > t1["vcx_std"] or t2["vcy_std"] > t1["vcy_std"],
                    "numbers": {"vcx_std": [t1["vcx_std"], t2["vcx_std"]], "vcy_std": [t1["vcy_std"], t2["vcy_std"]]}})
        if t3["mse_pa"] and t2["mse_pa"]:
            out.append({"claim": "horizontal impact lowers MSE more than vertical impact (T-3 < T-2)", "holds": t3["mse_pa"] < t2["mse_pa"],
                        "numbers": {"T-2": t2["mse_pa"], "T-3": t3["mse_pa"]}})
        out.append({"claim": "horizontal impact raises the depth of cut more than vertical (T-3 > T-2)",
                    "holds": t3["mean_depth_m"] > t2["mean_depth_m"], "numbers": {"T-2": t2["mean_depth_m"], "T-3": t3["mean_depth_m"]}})
    return out


def _case_figures(out: Path, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    if not rows:
        return
    names = [r["case"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.5), dpi=150)
    def boxes(key: str) -> list[dict]:
        return [dict(label=r["case"], whislo=r[key][0], q1=r[key][1], med=r[key][2], q3=r[key][3], whishi=r[key][4], fliers=[]) for r in rows]

    axes[0].bxp(boxes("vcx_quartiles"), showfliers=False)
    axes[0].set_ylabel("v_cx (m/s)")
    axes[1].bxp(boxes("vcy_quartiles"), showfliers=False)
    axes[1].set_ylabel("v_cy (m/s)")
    x = np.arange(len(rows))
    axes[2].bar(x - 0.2, [r["vcx_std"] for r in rows], 0.4, label="std v_cx")
    axes[2].bar(x + 0.2, [r["vcy_std"] for r in rows], 0.4, label="std v_cy")
    axes[2].set_xticks(x, names)
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    save(fig, out / "fig15_velocity.png")
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=150)
    ax.bar(x - 0.2, [(r["mse_pa"] or 0) / 1e6 for r in rows], 0.4, label="MSE (MPa)")
    ax2 = ax.twinx()
    ax2.bar(x + 0.2, [1e3 * r["mean_depth_m"] for r in rows], 0.4, color="C1", label="mean depth (mm)")
    ax.set_xticks(x, names)
    ax.set_ylabel("MSE (MPa)")
    ax2.set_ylabel("mean depth of cut (mm)")
    fig.tight_layout()
    save(fig, out / "fig16_mse_depth.png")
