"""The small bonded-sample demo (the README's first command, until the paper
reproduction lands): pack a 20 × 40 mm sandstone sample, bond it, compress it
between two platens until it fails, and write the stress–strain curve, the
break log and the final state.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core
from .config import Config
from .params import param
from .engine import Simulation
from .io import write_h5, write_json
from .materials import preset
from .progress import Progress

__all__ = ["DemoConfig", "run_demo"]


@dataclass
class DemoConfig(Config):
    """Inputs of the demo (SI)."""

    width: float = 0.02
    height: float = 0.04
    rmin: float = 0.3e-3
    rmax: float = 0.5e-3
    porosity: float = 0.10
    platen_velocity: float = 0.05  #: m/s each platen
    seed: int = 1
    threads: int = param("threads")
    stop_fraction: float = 0.7  #: stop once stress falls below this fraction of the peak
    max_strain: float = 0.03


def run_demo(out: str | Path, cfg: DemoConfig | None = None, progress: bool = True) -> dict:
    """Runs the demo into folder ``out``; returns the summary dict."""
    cfg = cfg or DemoConfig()
    out = Path(out)
    t0 = time.perf_counter()
    pos, rad, pack_report = _core.pack(cfg.width, cfg.height, cfg.rmin, cfg.rmax, cfg.porosity, cfg.seed, cfg.threads)
    mat = preset("sandstone")
    sim = Simulation(pos, rad, np.zeros(len(rad), dtype=np.int64), [mat], threads=cfg.threads)
    bonds = sim.install_bonds(_core.BOND_GAP_FACTOR * cfg.rmin)
    sim.reset_contact_forces()
    lo = (pos - rad[:, None]).min(axis=0)
    hi = (pos + rad[:, None]).max(axis=0)
    w = hi[0] - lo[0]
    v = cfg.platen_velocity
    bottom = sim.add_wall((lo[0] - w, lo[1]), (hi[0] + w, lo[1]), velocity=(0.0, v))
    top = sim.add_wall((hi[0] + w, hi[1]), (lo[0] - w, hi[1]), velocity=(0.0, -v))
    h0 = hi[1] - lo[1]
    t = sim.thickness
    strain, stress = [0.0], [0.0]
    chunk = 200
    max_steps = int(cfg.max_strain * h0 / (2 * v) / sim.dt) + chunk
    peak = 0.0
    bar = Progress(max_steps, "demo compression", enabled=progress)
    done = 0
    while done < max_steps:
        sim.run(chunk)
        done += chunk
        f = sim.wall_forces()
        seg = sim.wall_segments()
        gap = seg[top, 1] - seg[bottom, 1]
        sig = 0.5 * (f[top, 1] - f[bottom, 1]) / (w * t)  # compression positive
        strain.append((h0 - gap) / h0)
        stress.append(sig)
        peak = max(peak, sig)
        bar.update(done, f"σ = {sig / 1e6:6.2f} MPa, breaks {len(sim.breaks()['step'])}")
        if peak > 0 and sig < cfg.stop_fraction * peak and strain[-1] > 0.001:
            break
    bar.close()
    brk = sim.breaks()
    summary = {
        "particles": sim.particles,
        "bonds": bonds,
        "porosity": pack_report["porosity"],
        "coordination": pack_report["coordination"],
        "peak_stress_pa": peak,
        "cracks_tensile": int((brk["mode"] == 0).sum()),
        "cracks_shear": int((brk["mode"] == 1).sum()),
        "steps": sim.step_count,
        "simulated_time_s": sim.time,
        "dt_s": sim.dt,
        "seed": cfg.seed,
        "threads": cfg.threads,
        "wall_seconds": time.perf_counter() - t0,
        "pebbledem_version": _core.__version__,
    }
    inputs = dict(cfg.__dict__)
    state = sim.state()
    write_h5(
        out / "demo.h5",
        kind="demo-compression",
        inputs=inputs,
        seed=cfg.seed,
        groups={
            "curve": {"axial_strain": np.array(strain), "axial_stress": np.array(stress)},
            "final": state,
            "breaks": brk,
        },
        units={
            "axial_strain": "1", "axial_stress": "Pa", "positions": "m", "velocities": "m/s",
            "rotations": "rad", "angular_velocities": "rad/s", "forces": "N", "moments": "N*m",
            "radii": "m", "time": "s", "x": "m", "y": "m",
        },
        attrs={"summary": json.dumps(summary)},
    )
    write_json(out / "summary.json", summary)
    return summary
