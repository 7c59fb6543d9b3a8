"""The scratch study (issue 14 item 7): kinematic cuts at fixed depth through
homogeneous calibrated sandstone, at two particle sizes and two local
dampings, against the cutting literature.

For every depth of cut ``d`` the cutter moves at constant speed ``v_t`` with
its edge ``d`` below the rock's original surface; over the measuring window
the mean horizontal force ``F_s`` and vertical force ``F_n`` give the
specific energy ``ε = F_s / (d·t)`` (``d`` the measured mean depth of the edge
below the original surface) and the force ratio ``ζ = F_n / F_s``. In the
ductile regime of real scratch tests ``ε`` does not depend on ``d`` and is
about the rock's UCS (Richard et al. 2012); a sharp cutter's ``ζ`` is
``tan(θ + ψ)`` (Detournay & Defourny 1992). Each particle size gets its own
UCS measured on a sample of the same particle count (50 × 100 mm at the
coarse size, 25 × 50 mm at the fine one), so ``ε/UCS`` compares like with
like.
"""

from __future__ import annotations

import json
import math
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

from .._core import InputError
from .._pool import run_jobs
from ..config import Config
from ..params import SCHEMA, param
from ..io import atomic_path
from .config import CutConfig
from .run import run_cut

__all__ = ["ScratchConfig", "run_scratch_study", "SIZES", "QUICK_SCRATCH"]

#: Particle-size ranges of the study (m): the cutting default and half of it.
SIZES = {"coarse": (0.3e-3, 0.5e-3), "fine": (0.15e-3, 0.25e-3)}

#: `scratch --quick`: the coarse size, three depths, the target UCS.
QUICK_SCRATCH = {"sizes": ["coarse"], "depths": [0.5e-3, 1e-3, 2e-3], "measure_ucs": False}


@dataclass
class ScratchConfig(Config):
    """Inputs of the scratch study (SI)."""

    depths: list = field(default_factory=lambda: [0.25e-3, 0.5e-3, 1e-3, 2e-3, 3e-3])  #: depths of cut (m)
    sizes: list = field(default_factory=lambda: ["coarse", "fine"])  #: names in :data:`SIZES`
    #: the cutting default (0: the cut's dashpots dissipate, `CutConfig.rock_damping`) and the quasi-static value
    local_dampings: list = field(default_factory=lambda: [CutConfig.default("local_damping"), 0.7])
    seeds: list = field(default_factory=lambda: [1, 2])  #: one rock per seed
    rock_width: float = 0.03
    rock_height: float = 0.012  #: 4 × the deepest cut
    cut_length: float = 0.015
    v_t: float = param("v_t", 1.0)  #: the cutter's constant speed (m/s)
    matrix: str = field(default_factory=lambda: CutConfig.default("matrix"))  #: the cut's matrix
    measure_ucs: bool = True  #: measure the UCS at each particle size (else use `ucs_pa` for all)
    ucs_pa: float = 33.10e6  #: paper Table 1, used when `measure_ucs` is off
    threads: int = param("threads")  #: threads of each UCS run (the scratch runs use one thread each, `jobs` at a time)
    jobs: int = 2  #: scratch runs in parallel processes (results do not depend on it)

    def validate(self) -> None:
        self.check_types("scratch config")
        if not self.depths or any(not (isinstance(d, (int, float)) and 0 < d < self.rock_height / 2) for d in self.depths):
            raise InputError(f"invalid input `depths` = {self.depths}: depths of cut in (0, rock_height/2 = "
                             f"{self.rock_height / 2} m)")
        bad = [s for s in self.sizes if s not in SIZES]
        if bad or not self.sizes:
            raise InputError(f"invalid input `sizes` = {self.sizes}: names from {sorted(SIZES)}")
        if not self.local_dampings:
            raise InputError("invalid input `local_dampings` = []: at least one local damping")
        for a in self.local_dampings:
            SCHEMA["local_damping"].check(a, "local_dampings")
        if len(set(self.seeds)) != len(self.seeds) or not self.seeds:
            raise InputError(f"invalid input `seeds` = {self.seeds}: distinct seeds, at least one")
        if not (isinstance(self.jobs, int) and 1 <= self.jobs <= 64):
            raise InputError(f"invalid input `jobs` = {self.jobs}: an integer in [1, 64]")
        for k in ("rock_width", "rock_height", "cut_length", "v_t", "ucs_pa"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"invalid input `{k}` = {v}: a finite number > 0")


def _ucs_at(size: str, cfg: ScratchConfig) -> dict:
    """UCS of the matrix at one particle size, on a sample of the calibration's
    particle count (about 8,800 disks)."""
    from ..sample import SampleConfig, make_sample
    from ..lab import UcsConfig, run_ucs

    rmin, rmax = SIZES[size]
    scale = rmax / SIZES["coarse"][1]
    sample = make_sample(SampleConfig(width=0.05 * scale, height=0.10 * scale, rmin=rmin, rmax=rmax, gravel=0.0,
                                      matrix=cfg.matrix, seed=1, threads=cfg.threads))
    s = run_ucs(UcsConfig(material=cfg.matrix, threads=cfg.threads), progress=False, sample=sample).summary
    return {"ucs_pa": s["ucs_pa"], "youngs_modulus_pa": s.get("youngs_modulus_pa"), "particles": s.get("particles"),
            "sample_m": [0.05 * scale, 0.10 * scale], "wall_seconds": s.get("wall_seconds")}


def _scratch_run(c: CutConfig) -> dict:
    """One scratch (in a worker process): the forces over the measuring window."""
    s = run_cut(c, progress=False)
    fs, fn, dm = s["mean_force_x_n"], s["mean_force_y_n"], s["mean_depth_m"]
    return {"seed": c.seed, "force_s_n": fs, "force_n_n": fn, "mean_depth_m": dm,
            "specific_energy_pa": fs / (dm * c.thickness) if dm > 0 else float("nan"),
            "force_ratio": fn / fs if fs > 0 else float("nan"), "contact_fraction": s["contact_fraction"],
            "mse_pa": s["mse_pa"], "wall_seconds": s["wall_seconds"], "particles": s["particles"], "steps": s["steps"],
            "dt_changes": s["dt_changes"], "warnings": s["warnings"], "energy": s["energy"]}


def _say(name: str, r: dict) -> None:
    print(f"{name}: eps {r['specific_energy_pa'] / 1e6:.3g} MPa, F_n/F_s {r['force_ratio']:.3g}, "
          f"in contact {r['contact_fraction']:.2f}, {r['wall_seconds']:.1f} s", flush=True)


def _summary(values: list[float]) -> dict:
    m = statistics.mean(values)
    return {"mean": m, "std": statistics.stdev(values) if len(values) > 1 else 0.0, "values": values}


def run_scratch_study(cfg: ScratchConfig | None = None, out: str | Path | None = None, progress: bool = True,
                      executor=None) -> dict:
    """Runs the study; writes ``scratch.json`` and ``fig_scratch.png`` into
    ``out`` when given; returns the result (rows per size, damping and depth,
    each with the seed mean and spread of ε, ε/UCS and ζ). ``executor``:
    the scratch runs go there instead of ``cfg.jobs`` local processes (a
    :class:`~pebbledem.cluster.ClusterExecutor`: a Dask cluster; each run's
    inputs and results travel as data); the UCS runs stay here."""
    cfg = cfg or ScratchConfig()
    cfg.validate()
    t0 = time.perf_counter()
    ucs = {}
    for size in cfg.sizes:
        ucs[size] = _ucs_at(size, cfg) if cfg.measure_ucs else {"ucs_pa": cfg.ucs_pa, "source": "given"}
        if progress:
            print(f"scratch: UCS at the {size} size {ucs[size]['ucs_pa'] / 1e6:.3g} MPa", flush=True)
    cases = [(size, alpha, d) for size in cfg.sizes for alpha in cfg.local_dampings for d in cfg.depths]
    cuts = [CutConfig(kinematic=True, gravel=0.0, depth_of_cut=d, rmin=SIZES[size][0], rmax=SIZES[size][1],
                      local_damping=alpha, seed=seed, rock_width=cfg.rock_width, rock_height=cfg.rock_height,
                      cut_length=cfg.cut_length, v_t=cfg.v_t, matrix=cfg.matrix, threads=1,
                      name=f"scratch-{size}-{alpha}-{d}-seed{seed}")
            for size, alpha, d in cases for seed in cfg.seeds]
    for c in cuts:
        c.validate()
    done = {}
    for name, r in run_jobs(_scratch_run, {c.name: (c,) for c in cuts}, cfg.jobs, executor):
        done[name] = r
        if progress:
            _say(name, r)
    rows = []
    for size, alpha, d in cases:
        runs = [done[f"scratch-{size}-{alpha}-{d}-seed{seed}"] for seed in cfg.seeds]
        u = ucs[size]["ucs_pa"]
        rows.append({
            "size": size, "rmin_m": SIZES[size][0], "rmax_m": SIZES[size][1], "local_damping": alpha,
            "depth_of_cut_m": d,
            "specific_energy_pa": _summary([r["specific_energy_pa"] for r in runs]),
            "specific_energy_over_ucs": _summary([r["specific_energy_pa"] / u for r in runs]),
            "force_ratio": _summary([r["force_ratio"] for r in runs]),
            "mean_depth_m": _summary([r["mean_depth_m"] for r in runs]),
            "contact_fraction": _summary([r["contact_fraction"] for r in runs]),
            "runs": runs,
        })
    c0 = CutConfig()
    result = {
        "study": "scratch", "config": cfg.to_dict(), "ucs": ucs, "rows": rows,
        "sharp_cutter_force_ratio": math.tan(math.radians(c0.back_rake_deg) + math.atan(c0.mu_d_ratio * c0.mu_s)),
        "back_rake_deg": c0.back_rake_deg,
        "wall_seconds": time.perf_counter() - t0,
    }
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        with atomic_path(out / "scratch.json") as tmp:
            Path(tmp).write_text(json.dumps(result, indent=1))
        plot_scratch(result, out / "fig_scratch.png")
    return result


def plot_scratch(result: dict, path: str | Path) -> None:
    """ε/UCS and F_n/F_s against the depth of cut, one line per particle size
    and local damping, error bars the seed spread."""
    from ..plots import figure

    with figure(path, 1, 2, figsize=(10, 4), dpi=100) as (fig, (a, b)):
        _draw_scratch(result, a, b)


def _draw_scratch(result: dict, a, b) -> None:
    keys = sorted({(r["size"], r["local_damping"]) for r in result["rows"]})
    for size, alpha in keys:
        rs = [r for r in result["rows"] if r["size"] == size and r["local_damping"] == alpha]
        d = [1e3 * r["depth_of_cut_m"] for r in rs]
        style = "-o" if size == "coarse" else "--s"
        lab = f"{size} ({1e3 * rs[0]['rmin_m']:.2g}-{1e3 * rs[0]['rmax_m']:.2g} mm), damping {alpha}"
        a.errorbar(d, [r["specific_energy_over_ucs"]["mean"] for r in rs], [r["specific_energy_over_ucs"]["std"] for r in rs],
                   fmt=style, capsize=3, label=lab)
        b.errorbar(d, [r["force_ratio"]["mean"] for r in rs], [r["force_ratio"]["std"] for r in rs], fmt=style, capsize=3,
                   label=lab)
    a.axhline(1.0, color="k", lw=0.8, ls=":")
    a.text(0.02, 1.02, "ε = UCS (Richard et al. 2012, ductile regime)", transform=a.get_yaxis_transform(), fontsize=7)
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel("depth of cut d (mm)")
    a.set_ylabel("ε / UCS  (ε = F_s / (d t))")
    b.axhline(result["sharp_cutter_force_ratio"], color="k", lw=0.8, ls=":")
    b.text(0.02, result["sharp_cutter_force_ratio"] * 1.02, "tan(θ + ψ), sharp cutter", transform=b.get_yaxis_transform(),
           fontsize=7)
    b.set_xscale("log")
    b.set_xlabel("depth of cut d (mm)")
    ticks = sorted({1e3 * r["depth_of_cut_m"] for r in result["rows"]})
    for ax in (a, b):
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
    b.set_ylabel("F_n / F_s")
    b.legend(fontsize=7)
    a.figure.suptitle("Scratch tests in calibrated sandstone (no gravel), 1 m/s, θ = 15°")
