"""How conservative is the time step? Prints JSON.

    python benches/studies/timestep.py            # the cutting rock at --quick size (2,101 disks, seconds)
    python benches/studies/timestep.py --full     # the paper's 200 x 40 mm rock (14,070 disks, a few seconds)
    python benches/studies/timestep.py --energy [--steps 1000000]   # undamped quick rock at the engine's step: energy bounded?

The engine's step is SPEC 3's per-disk estimate, min over free disks of
sqrt(m/sum k_tran) and sqrt(I/sum k_rot) (candidate pairs counted, bonds
included), times the safety factor. The central-difference update is stable
for dt < 2/omega_max, omega_max the highest natural frequency of the linearised
disk assembly. This bench assembles that stiffness (3 degrees of freedom per
disk: the bonds' normal, shear and bending springs and the touching contacts'
normal and shear springs, no slip, base disks held) and finds omega_max with
ARPACK (scipy), so the ratio of the true critical step to the estimate is a
measurement, not an assumption. It also reports the percentiles of the
per-disk estimate (how few disks set the step), and the engine's own
matrix-free Lanczos estimate (`Simulation.system_critical_dt`) against ARPACK.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from pebbledem.cutting import QUICK
from pebbledem.cutting import CutConfig
from pebbledem.sample import SampleConfig, make_sample


def _pair_springs(sim, i, j, props, bonded):
    """(k_normal, k_shear, k_bending) of pair (i, j) as the engine has them."""
    t = sim.thickness
    ri, rj = sim.radii()[i], sim.radii()[j]
    kn = 2 * np.minimum(ri, rj) * t * props["emod"] / (ri + rj)
    ks = kn / props["kratio"]
    rb = props["pb_rmul"] * np.minimum(ri, rj)
    area, inertia = 2 * rb * t, 2 / 3 * rb**3 * t
    kbn = props["pb_emod"] / (ri + rj)
    return kn, ks, np.where(bonded, kbn * area, 0.0), np.where(bonded, kbn / props["pb_kratio"] * area, 0.0), \
        np.where(bonded, kbn * inertia, 0.0)


def measure(cfg: CutConfig, iterations: int = 80) -> dict:
    s = make_sample(SampleConfig(width=cfg.rock_width, height=cfg.rock_height, rmin=cfg.rmin, rmax=cfg.rmax,
                                 gravel=cfg.gravel, matrix=cfg.matrix, gravel_material=cfg.gravel_material,
                                 thickness=cfg.thickness, seed=cfg.seed, threads=cfg.threads))
    sim = s.to_simulation(local_damping=cfg.local_damping, threads=cfg.threads)
    pos, rad, mid = sim.positions(), sim.radii(), sim.material_ids()
    n = len(rad)
    m = sim.masses()
    inertia = 0.5 * m * rad**2
    base = pos[:, 1] - rad < 2 * cfg.rmax  # held, as in the cut
    b = sim.bonds()
    intact = b["state"] == 1
    bi, bj = b["i"][intact], b["j"][intact]
    c = sim.contacts()
    touching = {(int(i), int(j)) for i, j, g in zip(c["i"], c["j"], c["gap"]) if g < 0}
    pairs = sorted({(int(i), int(j)) for i, j in zip(bi, bj)} | touching)
    pi = np.array([p[0] for p in pairs])
    pj = np.array([p[1] for p in pairs])
    bonded = np.isin(pi * n + pj, bi * n + bj)
    touch = np.isin(pi * n + pj, np.array([i * n + j for i, j in touching] or [-1]))
    kn = np.zeros(len(pairs))
    ks = np.zeros(len(pairs))
    kbn = np.zeros(len(pairs))
    kbs = np.zeros(len(pairs))
    kbm = np.zeros(len(pairs))
    for a in np.unique(mid):
        for bb in np.unique(mid):
            sel = (np.minimum(mid[pi], mid[pj]) == min(a, bb)) & (np.maximum(mid[pi], mid[pj]) == max(a, bb))
            if not sel.any():
                continue
            props = sim.pair_params(int(min(a, bb)), int(max(a, bb)))
            kn[sel], ks[sel], kbn[sel], kbs[sel], kbm[sel] = _pair_springs(sim, pi[sel], pj[sel], props, bonded[sel])
    # Per-disk estimate of SPEC 3 over these pairs (what the engine counts at genesis).
    ktr = np.maximum(kn + kbn, ks + kbs)
    ksh = ks + kbs
    kt = np.bincount(pi, ktr, n) + np.bincount(pj, ktr, n)
    kr = np.bincount(pi, ksh * rad[pi] ** 2 + kbm, n) + np.bincount(pj, ksh * rad[pj] ** 2 + kbm, n)
    free = ~base & (kt > 0)
    est = np.minimum(np.sqrt(m[free] / kt[free]), np.sqrt(inertia[free] / kr[free]))
    # Assembled stiffness: normal, shear (through the contact point) and bending springs.
    d = pos[pj] - pos[pi]
    dist = np.hypot(d[:, 0], d[:, 1])
    nx, ny = d[:, 0] / dist, d[:, 1] / dist
    g = dist - rad[pi] - rad[pj]
    ai, aj = rad[pi] + g / 2, rad[pj] + g / 2
    kN = np.where(touch, kn, 0.0) + kbn
    kS = np.where(touch, ks, 0.0) + kbs
    z = np.zeros(len(pairs))
    bn = np.stack([-nx, -ny, z, nx, ny, z], 1)
    bs = np.stack([ny, -nx, -ai, -ny, nx, -aj], 1)  # t = (-ny, nx); shear = t.(u_j - u_i) - (a_i w_i + a_j w_j)
    br = np.stack([z, z, -np.ones_like(z), z, z, np.ones_like(z)], 1)
    ke = kN[:, None, None] * bn[:, :, None] * bn[:, None, :] + kS[:, None, None] * bs[:, :, None] * bs[:, None, :] \
        + kbm[:, None, None] * br[:, :, None] * br[:, None, :]
    dofs = np.stack([3 * pi, 3 * pi + 1, 3 * pi + 2, 3 * pj, 3 * pj + 1, 3 * pj + 2], 1)
    rows = np.repeat(dofs, 6, 1).ravel()
    cols = np.tile(dofs, (1, 6)).ravel()
    k = sp.csr_matrix((ke.ravel(), (rows, cols)), shape=(3 * n, 3 * n))
    mv = np.repeat(m, 3).astype(float)
    mv[2::3] = inertia
    keep = np.repeat(~base, 3)
    scale = sp.diags(1 / np.sqrt(mv[keep]))
    a_mat = scale @ k[keep][:, keep] @ scale
    lam = float(sla.eigsh(a_mat, k=1, which="LA", return_eigenvectors=False, tol=1e-8)[0])
    dt_true = 2 / np.sqrt(lam)
    q = np.percentile(est, [0, 1, 5, 25, 50])
    # The engine's own matrix-free Lanczos estimate on the same assembly.
    sim.set_fixed(np.flatnonzero(base))
    eng = sim.system_critical_dt(iterations)
    return {
        "particles": n, "pairs": len(pairs), "bonds": int(intact.sum()),
        "engine_stable_dt_s": sim.stable_dt, "engine_safety": 0.8,
        "estimate_dt_s": float(est.min()),
        "estimate_percentiles_0_1_5_25_50_s": [float(x) for x in q],
        "omega_max_rad_per_s": float(np.sqrt(lam)),
        "critical_dt_s": float(dt_true),
        "critical_over_estimate": float(dt_true / est.min()),
        "engine_dt_over_critical": float(sim.stable_dt / dt_true),
        "lanczos": eng,
        "lanczos_over_arpack_dt": float(eng["critical_dt"] / dt_true),
    }


def energy(cfg: CutConfig, steps: int) -> dict:
    """The quick rock, bonded, base held, no damping, small random velocities,
    stepped `steps` times at the engine's automatic step from the system's
    critical step (`set_system_step(True)`): the largest kinetic
    energy over the run against the initial (all-kinetic) energy. Bounded
    means the step is stable for this assembly; an unstable one grows
    exponentially within a few hundred steps."""
    import time

    s = make_sample(SampleConfig(width=cfg.rock_width, height=cfg.rock_height, rmin=cfg.rmin, rmax=cfg.rmax,
                                 gravel=cfg.gravel, matrix=cfg.matrix, gravel_material=cfg.gravel_material,
                                 thickness=cfg.thickness, seed=cfg.seed, threads=cfg.threads))
    sim = s.to_simulation(local_damping=0.0, threads=cfg.threads)
    pos, rad = sim.positions(), sim.radii()
    base = pos[:, 1] - rad < 2 * cfg.rmax
    sim.set_fixed(np.flatnonzero(base))
    rng = np.random.default_rng(7)
    n = len(rad)
    vel = rng.uniform(-0.005, 0.005, (n, 2))
    vel[base] = 0.0  # a fixed disk keeps its velocity: the held base must be at rest
    sim.set_velocities(vel, np.zeros(n))
    sim.set_system_step(True)  # the step under test
    e0 = sim.kinetic_energy()
    sim.run(1)
    est = sim.system_critical_dt(80)
    ke = []
    t0 = time.perf_counter()
    chunk = max(1, steps // 1000)
    for _ in range(steps // chunk):
        sim.run(chunk)
        ke.append(sim.kinetic_energy())
    ke = np.array(ke)
    return {"particles": n, "steps": int(sim.step_count), "dt_s": sim.dt, "system_critical_dt_s": est["critical_dt"],
            "per_disk_dt_s": est["per_disk_dt"], "dt_over_system_critical": sim.dt / est["critical_dt"],
            "dt_over_per_disk": sim.dt / est["per_disk_dt"], "dt_changes": sim.dt_changes,
            "initial_energy_j": e0, "max_kinetic_over_initial": float(ke.max() / e0),
            "last_kinetic_over_initial": float(ke[-1] / e0), "intact_bonds": sim.intact_bonds(),
            "wall_seconds": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full", action="store_true", help="the paper's 200 x 40 mm rock instead of the quick one")
    ap.add_argument("--iterations", type=int, default=80, help="Lanczos iterations of the engine's estimate")
    ap.add_argument("--energy", action="store_true", help="energy of the undamped rock over --steps at the engine's step")
    ap.add_argument("--steps", type=int, default=1_000_000)
    a = ap.parse_args()
    cfg = CutConfig(**({} if a.full else QUICK))
    if a.energy:
        print(json.dumps({"benchmark": "timestep-energy", "rock": "full" if a.full else "quick"} | energy(cfg, a.steps), indent=2))
        return
    print(json.dumps({"benchmark": "timestep", "rock": "full" if a.full else "quick"} | measure(cfg, a.iterations), indent=2))


if __name__ == "__main__":
    main()
