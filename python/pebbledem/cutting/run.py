"""Running one cut: the rock, the cutter body with its drive, impact and
Stribeck friction, the domain, and the recording loop (through the shared
:class:`~pebbledem.checkpoint.RunLoop`)."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..checkpoint import RunLoop
from ..energy import energy_warnings
from ..engine import Simulation
from ..progress import Progress
from ..sample import make_sample
from .base import hold_base
from .config import CutConfig
from .metrics import SERIES, SurfaceProfile, summarise
from .output import write_cut

__all__ = ["run_cut", "cutter_vertices", "with_dashpots", "bit_rocks"]


def cutter_vertices(cfg: CutConfig, x_edge: float, y_edge: float) -> np.ndarray:
    """The cutter's 2D section, counter-clockwise from the cutting edge: a
    rectangle ``cutter_height`` along the face by ``cutter_thickness`` along
    the cutter's axis, tilted by the back-rake angle θ as a PDC cutter sits on
    a bit. The face rises from the edge along ``(sin θ, cos θ)``, so its
    outward normal ``(cos θ, −sin θ)`` points forward and down (the rock
    pushes the cutter back and up: ``F_n/F_s = tan(θ + ψ)`` for a sharp
    cutter, Detournay & Defourny 1992); the body runs back from the edge along
    ``(−cos θ, sin θ)``, rising behind it with a clearance angle θ, so the
    cutting edge is the lowest point.

    A wear flat of length ``l_w = cfg.wear_flat`` (Detournay, Richard &
    Shepherd 2008) replaces the edge by a horizontal face of that length at
    the edge's height: the sharp section cut by the horizontal line
    ``δ = l_w sin θ cos θ`` above its edge (which meets the face ``δ tan θ``
    ahead of the edge and the underside ``δ/tan θ`` behind it), lowered by
    δ. The first vertex is then the flat's front end, on the face."""
    a = math.radians(cfg.back_rake_deg)
    h, w = cfg.cutter_height, cfg.cutter_thickness
    up = np.array([math.sin(a), math.cos(a)])
    back = np.array([-math.cos(a), math.sin(a)])
    edge = np.array([x_edge, y_edge])
    if cfg.wear_flat == 0:
        return np.array([edge, edge + up * h, edge + up * h + back * w, edge + back * w])
    d = cfg.wear_flat * math.sin(a) * math.cos(a)
    down = np.array([0.0, d])
    front = edge + up * (d / math.cos(a)) - down
    rear = edge + back * (d / math.sin(a)) - down
    return np.array([front, edge + up * h - down, edge + up * h + back * w - down, edge + back * w - down, rear])


def with_dashpots(sample, beta: float | None):
    """``sample`` with normal contact dashpots of ratio ``beta`` and no shear
    dashpot on every material and the interface (the tangential loss is the
    friction's, as on the cutter's contacts); None: unchanged (the
    materials' own ``damp_n``/``damp_s``). Only the cut's simulation sees
    them: the sample was made and bonded without them."""
    if beta is None:
        return sample
    return dataclasses.replace(sample, materials=[m.replace(damp_n=beta, damp_s=0.0) for m in sample.materials],
                               interface=sample.interface.replace(damp_n=beta, damp_s=0.0))


def _domain(cfg: CutConfig, pos: np.ndarray, rad: np.ndarray) -> tuple[float, float, float, float]:
    """The box a chip must leave to be taken out of the run (SI): the rock
    plus two cutter heights above it (the cutter's top sits one height up, so
    a bounce of a whole height still clears a chip frozen at the edge), the
    cutter's width and two heights behind its start, ten largest radii at the
    far end and below. With no gravity a chip outside never comes back."""
    h, r = cfg.cutter_height, cfg.rmax
    return (float((pos[:, 0] - rad).min()) - cfg.cutter_thickness - 2 * h, float((pos[:, 1] - rad).min()) - 10 * r,
            float((pos[:, 0] + rad).max()) + 10 * r, float((pos[:, 1] + rad).max()) + 2 * h)


def bit_rocks(cfg: CutConfig):
    """The rocks of the cut, one per cutter, in one sample: rock ``k`` made
    from seed ``cfg.rock_seeds()[k]`` and moved ``k`` pitches along x, the
    pitch the rock's width plus its domain box's margins (:func:`_domain`)
    and twenty largest radii between them, so that no two boxes overlap. Returns
    ``(sample, starts)``: the joined sample (with ``rock_damping`` applied)
    and the first particle of each rock. One cutter: the cut's own rock,
    unchanged."""
    base = cfg.sample_config()
    rocks = [with_dashpots(make_sample(dataclasses.replace(base, seed=s)), cfg.rock_damping) for s in cfg.rock_seeds()]
    if len(rocks) == 1:
        return rocks[0], [0]
    pitch = cfg.rock_width + cfg.cutter_thickness + 2 * cfg.cutter_height + 30 * cfg.rmax
    starts = list(np.cumsum([0] + [len(r.radii) for r in rocks[:-1]]).astype(int))
    pos = np.concatenate([r.positions + [k * pitch, 0.0] for k, r in enumerate(rocks)])
    polys = [r.polygons.copy() for r in rocks]
    for k, pg in enumerate(polys):
        pg[:, 0] += k * pitch
    bonds = np.concatenate([r.bonds + st for r, st in zip(rocks, starts)])
    r0 = rocks[0]
    report = {"particles": int(len(pos)), "porosity": float(np.mean([r.report["porosity"] for r in rocks])),
              "rocks": [r.report for r in rocks], "pitch_m": pitch}
    joined = dataclasses.replace(r0, positions=pos, radii=np.concatenate([r.radii for r in rocks]),
                                 material_ids=np.concatenate([r.material_ids for r in rocks]), bonds=bonds,
                                 polygons=np.concatenate(polys), report=report)
    return joined, [int(x) for x in starts]


def _rock_ranges(starts: list[int], n: int) -> list[range]:
    """Each rock's particles from the first particle of each."""
    return [range(a, b) for a, b in zip(starts, starts[1:] + [n])]


def run_cut(
    cfg: CutConfig,
    out: str | Path | None = None,
    progress: bool = True,
    *,
    checkpoint: str | Path | None = None,
    checkpoint_every_steps: int = 0,
    checkpoint_every_seconds: float = 60.0,
    resume: bool = False,
    on_checkpoint=None,
) -> dict:
    """Runs one cutting case; writes results into ``out`` when given; returns
    the summary. Checkpoints and ``resume`` work as in :func:`pebbledem.lab.run_ucs`;
    ``on_checkpoint(path, step)`` is called after each checkpoint written."""
    cfg.validate()
    for w in cfg.warnings():
        print(f"pebbledem cut: warning: {w}", file=sys.stderr)
    t0 = time.perf_counter()
    sample, starts = bit_rocks(cfg)
    sim = sample.to_simulation(**cfg.engine_params())
    pos, rad = sim.positions(), sim.radii()
    rocks = _rock_ranges(starts, len(rad))
    base_info = hold_base(sim, sample, cfg, rocks=rocks)
    surfaces = [SurfaceProfile.of(pos[r], rad[r], cfg.rmax) for r in rocks]
    parts = []
    for r, surface in zip(rocks, surfaces):
        # The edge at the nominal depth below the rock's mean original surface,
        # the whole cutter left of the rock (the top of the face is its front).
        verts = cutter_vertices(cfg, 0.0, surface.mean - cfg.depth_of_cut)
        verts[:, 0] += (float((pos[r, 0] - rad[r]).min()) - 1e-5) - verts[:, 0].max()
        parts.append(verts)
    p = cfg.slice_params()
    mass = p["m_pdc"]
    mu_d = cfg.mu_d_ratio * cfg.mu_s
    if cfg.kinematic:
        body = sim.add_body_parts(parts, mass, velocity=(cfg.v_t, 0.0), friction=cfg.mu_s, dynamic=False)
    else:
        # The chain takes the body's velocity at attachment (rest: all at 0).
        v0 = cfg.v_t if cfg.start == "steady" else 0.0
        body = sim.add_body_parts(parts, mass, velocity=(v0, 0.0), friction=cfg.mu_s, dynamic=True)
        sim.set_body_drive(body, **cfg.drive_params())
        sim.set_body_impact(body, f_wob=p["f_wob"], q_h=cfg.q_h, q_v=cfg.q_v, freq=cfg.freq)
    sim.set_body_stribeck(body, mu_s=cfg.mu_s, mu_d=mu_d, v_r=cfg.v_r)
    if not cfg.kinematic:
        sim.set_body_vertical_mass(body, cfg.vertical_inertia)
        if (ax := cfg.axial_params()) is not None:
            sim.set_body_axial(body, **ax)
    if cfg.contact_damping > 0:
        sim.set_body_contact_damping(body, cfg.contact_damping)
    sim.set_domains([_domain(cfg, pos[r], rad[r]) for r in rocks], starts)
    dt = sim.dt
    chunk = max(1, int(round(cfg.record_every / dt)))
    t_end = cfg.cut_length / cfg.v_t * (1.0 if cfg.kinematic else 1.5)
    lp = {"kind": "cut", "config": cfg.to_dict(), "done": 0, "chunk": chunk, "max_steps": int(t_end / dt) + chunk,
          "body": body, "edges0": [[float(v[0, 0]), float(v[0, 1])] for v in parts]}
    rows: list = []
    n_cut = cfg.cutters
    cutter_rows: list = []  # several cutters: each one's depth, then its force (x, y), per record
    sim.start_energy()
    loop = RunLoop("cut", lp["config"], checkpoint=checkpoint, every_steps=checkpoint_every_steps,
                   every_seconds=checkpoint_every_seconds, resume=resume, out=out, on_write=on_checkpoint)
    wall_before = 0.0  # wall seconds of the run before the checkpoint resumed
    if resume:
        core_sim, lp, series = loop.load()
        wall_before = float(lp.get("wall_seconds", 0.0))
        sim = Simulation._wrap(core_sim, sim.materials)
        rows = np.asarray(series["rows"]).reshape(-1, len(SERIES)).tolist() if len(series["rows"]) else []
        if n_cut > 1:
            per = np.asarray(series["cutters"]).reshape(-1, 3 * n_cut)
            cutter_rows = per.tolist() if len(series["rows"]) else []
    chunk, max_steps, body, edges0 = lp["chunk"], lp["max_steps"], lp["body"], lp["edges0"]
    bar = Progress(cfg.cut_length, f"cut {cfg.name}", enabled=progress, start=lp.get("cut_so_far_m", 0.0))
    with loop:
        while lp["done"] < max_steps:
            sim.run(chunk)
            lp["done"] += chunk
            st = sim.body_state(body)
            x_c, y_c = st["displacement"]
            depths = [float(sf.at(x0 + x_c) - (y0 + y_c)) for sf, (x0, y0) in zip(surfaces, edges0)]
            on = [d for d in depths if d == d]
            depth = float(np.mean(on)) if on else float("nan")  # the mean over the cutters on their rocks
            if n_cut > 1:
                cutter_rows.append(depths + [f for pf in st["part_forces"] for f in pf])
            rows.append([
                sim.time, st.get("x_p", cfg.v_t * sim.time), st.get("x_m", x_c), st.get("v_m", cfg.v_t), x_c, y_c,
                st["velocity"][0], st["velocity"][1], st.get("thrust", float("nan")), st["contact_force"][0],
                st["contact_force"][1], depth, float(sim.break_count()), st["work_on_rock"],
            ])
            bar.update(min(x_c, cfg.cut_length), f"t = {1e3 * sim.time:7.3f} ms  v_c = {st['velocity'][0]:6.3f} m/s  depth = {1e3 * depth:6.3f} mm")
            if x_c >= cfg.cut_length:
                break
            lp["wall_seconds"] = wall_before + time.perf_counter() - t0
            lp["cut_so_far_m"] = float(x_c)  # in the checkpoint: how far the cut is (progress reports)
            loop.tick(lp["done"], sim, lp, series=lambda: {"rows": np.asarray(rows, dtype=float).ravel()}
                      | ({"cutters": np.asarray(cutter_rows, dtype=float).ravel()} if n_cut > 1 else {}),
                      partial=lambda: {"cut_so_far_m": x_c}, before_stop=bar.close)
    bar.close()
    ts = {c: np.array([r[k] for r in rows]) for k, c in enumerate(SERIES)}
    if n_cut > 1:
        per = np.asarray(cutter_rows, dtype=float).reshape(-1, 3 * n_cut)
        ts["cutter_depth"] = per[:, :n_cut]
        ts["cutter_force"] = per[:, n_cut:].reshape(-1, n_cut, 2)
    summary = summarise(cfg, sim, sample, ts, body, edge0=tuple(edges0[0]), surface=surfaces[0], rocks=rocks)
    summary["base"] = base_info
    summary["warnings"] = cfg.warnings() + energy_warnings(summary["energy"])
    # Of the whole run, across a resume (the part before it as checkpointed).
    summary["wall_seconds"] = wall_before + time.perf_counter() - t0
    summary["wall_seconds_before_resume"] = wall_before
    summary["checkpoints_written"] = loop.written
    summary["checkpoint_seconds"] = loop.seconds
    summary["resumed"] = resume
    if out is not None:
        write_cut(cfg, out, sim, sample, ts, summary)
    return summary
