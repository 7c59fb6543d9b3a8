"""The ``pebbledem`` command line: a thin layer over the package's functions.

Subcommands print one JSON object on stdout (progress goes to stderr); a bad
input exits with status 2 and a message naming the field.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from pathlib import Path

from ._core import InputError, PebbledemError, __version__
from .calibrate import calibrate
from .cutting.config import (AXIAL_MODES, BASES, DRIVE_READINGS, DRIVE_STARTS, LINE_LOADS, MODELS, QUICK, SIZES,
                             CutConfig, apply_model)
from .demo import DemoConfig
from .lab.config import BiaxialConfig, BrazilianConfig, ScbConfig, TensionConfig, UcsConfig
from .params import JOB_DEFAULTS, EngineParams, add_option
from .sample import SampleConfig
from .study import StudyConfig

__all__ = ["main"]


def _cmd_demo(a: argparse.Namespace) -> dict:
    from .demo import DemoConfig, run_demo

    return run_demo(a.out, DemoConfig(seed=a.seed, threads=a.threads), progress=not a.quiet)


def _cmd_bench(a: argparse.Namespace) -> dict:
    from . import _core

    return _core.bench(a.particles, a.steps, a.threads, a.seed, pair_kernel=a.pair_kernel)


def _cmd_sample(a: argparse.Namespace) -> dict:
    from .sample import make_sample, plot_sample

    cfg = SampleConfig(
        width=a.width, height=a.height, rmin=a.rmin, rmax=a.rmax, porosity=a.porosity, gravel=a.gravel,
        gravel_rmin=a.gravel_rmin, gravel_rmax=a.gravel_rmax, sides_min=a.sides[0], sides_max=a.sides[1],
        matrix=a.matrix, gravel_material=a.gravel_material, interface=a.interface,
        allow_strong_interface=a.allow_strong_interface, thickness=a.thickness,
        seed=a.seed, threads=a.threads,
    )
    s = make_sample(cfg, progress=not a.quiet)
    s.save(a.out)
    if a.png:
        plot_sample(s, a.png)
    return s.summary() | {"out": a.out, "png": a.png}


def _cmd_panel(a: argparse.Namespace) -> dict:
    from .sample import make_sample, plot_panel

    samples = [make_sample(SampleConfig(gravel=g / 100, seed=a.seed, threads=a.threads)) for g in a.contents]
    plot_panel(samples, a.out)
    return {"out": a.out, "samples": [s.summary() for s in samples]}


def _cmd_ucs(a: argparse.Namespace) -> dict:
    from .lab import run_ucs

    cfg = UcsConfig(
        material=a.material, gravel=a.gravel, sample=a.sample, width=a.width, height=a.height, seed=a.seed,
        threads=a.threads, platen_velocity=a.platen_velocity, stop_fraction=a.stop_fraction, vtk_every=a.vtk_every,
        gravel_density_scale=a.gravel_density_scale, gravel_material=a.gravel_material, interface=a.interface,
        allow_strong_interface=a.allow_strong_interface, critical_step=a.critical_step,
    )
    ck = a.checkpoint or (str(Path(a.out) / "checkpoint.h5") if (a.resume or a.checkpoint_every_s or a.checkpoint_every_steps) else None)
    res = run_ucs(cfg, out=a.out, progress=not a.quiet, checkpoint=ck, checkpoint_every_steps=a.checkpoint_every_steps,
                  checkpoint_every_seconds=a.checkpoint_every_s or 0.0, resume=a.resume)
    for w in res.summary["warnings"]:
        print(f"pebbledem ucs: warning: {w}", file=sys.stderr)
    return res.summary | {"out": a.out}


def _lab_fields(a: argparse.Namespace) -> dict:
    """The shared lab-test options of the command line as config keys."""
    return {k: getattr(a, k) for k in ("material", "gravel", "sample", "seed", "threads", "loading_velocity", "stop_fraction", "vtk_every",
                                       "gravel_material", "interface", "allow_strong_interface", "critical_step", "rmin", "rmax")}


def _cmd_brazilian(a: argparse.Namespace) -> dict:
    from .lab.brazilian import run_brazilian

    cfg = BrazilianConfig(**_lab_fields(a), diameter=a.diameter, thickness=a.thickness, flat_angle_deg=a.flat_angle_deg)
    s = run_brazilian(cfg, out=a.out, progress=not a.quiet).summary
    for w in s["warnings"]:
        print(f"pebbledem brazilian: warning: {w}", file=sys.stderr)
    return s | {"out": a.out}


def _cmd_scb(a: argparse.Namespace) -> dict:
    from .lab.scb import run_scb

    cfg = ScbConfig(**_lab_fields(a), diameter=a.diameter, notch_length=a.notch_length, span=a.span, notch_width=a.notch_width,
                    thickness=a.thickness, ucs=None if a.ucs_mpa is None else 1e6 * a.ucs_mpa)
    s = run_scb(cfg, out=a.out, progress=not a.quiet).summary
    for w in s["warnings"]:
        print(f"pebbledem scb: warning: {w}", file=sys.stderr)
    return s | {"out": a.out}


def _cmd_tension(a: argparse.Namespace) -> dict:
    from .lab.tension import run_tension

    cfg = TensionConfig(**_lab_fields(a), width=a.width, height=a.height, grip_depth=a.grip_depth)
    return run_tension(cfg, out=a.out, progress=not a.quiet).summary | {"out": a.out}


def _cmd_biaxial(a: argparse.Namespace) -> dict:
    from .lab.biaxial import run_biaxial_series

    cfg = BiaxialConfig(**_lab_fields(a), width=a.width, height=a.height, confinements=[1e6 * c for c in a.confinement_mpa],
                        residual_strain=a.residual_strain)
    r = run_biaxial_series(cfg, out=a.out, progress=not a.quiet)
    return {k: v for k, v in r.items() if k != "tests"} | {"out": a.out}


def _cmd_calibrate(a: argparse.Namespace) -> dict:
    from .calibrate import load_targets
    from .config import read_toml

    if a.target == "interface" or (a.target.endswith(".toml") and "interface_target" in read_toml(a.target, "target file")):
        from .interface import calibrate_interface, load_interface_targets

        return calibrate_interface(load_interface_targets(a.target), a.out, max_iterations=a.max_trials, progress=not a.quiet)
    t = load_targets(a.target)
    return calibrate(
        t, a.out, trial_width=a.trial_width, full_width=a.full_width, max_trials=a.max_trials, seed=a.seed,
        threads=a.threads, progress=not a.quiet, verify_seeds=a.verify_seeds,
    )


def _aliases(items: list[str]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for it in items:
        canon, _, mnem = it.partition("=")
        if not mnem:
            raise InputError(f"--alias {it!r}: expected CURVE=MNEMONIC, e.g. wob=MYWOB")
        out.setdefault(canon.strip().lower(), []).append(mnem.strip())
    return out


def _cmd_field(a: argparse.Namespace) -> dict:
    from . import field as fd

    if a.log is None:
        if a.section or a.sections:
            given = " ".join([f"--sections {a.sections}"] * bool(a.sections) + [f"--section {t}" for t in a.section])
            raise InputError(f"invalid input `{given}`: sections need a LOG to reduce; without one `pebbledem field` writes "
                             "the paper's Table 6, whose three sections are fixed (give the LAS or CSV log first)")
        rows = fd.reference_table(a.baseline or "conventional")
        doc = fd.write_field(rows, a.out, None, {"reference": "paper Table 6", "reductions": [
            fd.reductions(rows, "composite-impactor", "conventional"), fd.reductions(rows, "composite-impactor", "turbine")]})
        return {"out": a.out, "sections": rows, "reductions": doc["reductions"]}
    # Convenience units at the edge, SI inside: inches, kN.
    bit = None if a.bit_diameter_in is None else a.bit_diameter_in * 0.0254
    if a.bit_diameter_in is not None and not a.bit_diameter_in > 0:
        raise InputError(f"invalid input `--bit-diameter-in` = {a.bit_diameter_in}: a bit diameter > 0 (inches)")
    opts = {"on_bottom_tolerance": a.on_bottom_tolerance, "wob_threshold": a.wob_threshold * 1e3}
    fd.check_options(bit, **opts)
    sections = fd.load_sections(a.sections) if a.sections else []
    sections += [fd.parse_section(t) for t in a.section]
    if not sections:
        raise InputError("no sections: give --sections FILE or --section NAME:TOP:BASE[:METHOD]")
    log = fd.read_log(a.log, aliases=_aliases(a.alias), index=a.index, section=a.las_section)
    rows = fd.reduce_sections(log, sections, a.baseline, bit_diameter=bit, **opts)
    roll = fd.rolling(log, a.window, **opts) if a.window > 0 else None
    fd.write_field(rows, a.out, log, {"options": {"bit_diameter_m": bit, "on_bottom_tolerance_m": a.on_bottom_tolerance,
                                                  "wob_threshold_n": a.wob_threshold * 1e3, "window_m": a.window}}, roll)
    for w in log.warnings:
        print(f"pebbledem field: warning: {w}", file=sys.stderr)
    return {"out": a.out, "index": log.index, "sections": rows, "warnings": log.warnings}


def _cmd_compare(a: argparse.Namespace) -> dict:
    from . import field as fd
    from .io import write_json

    if a.field:
        p = Path(a.field)
        doc = json.loads((p / "sections.json" if p.is_dir() else p).read_text())
        rows = doc["sections"]
    else:
        rows = fd.reference_table()
    static = json.loads((Path(a.static) / "summary.json").read_text())
    impact = json.loads((Path(a.impact) / "summary.json").read_text())
    table = fd.compare(rows, a.test, a.against, static, impact)
    write_json(Path(a.out) / "compare.json", {"rows": table})
    return {"out": a.out, "rows": table}


def _cmd_study(a: argparse.Namespace) -> dict:
    from .study import run_study

    cfg = StudyConfig(
        contents=[c / 100 for c in a.contents], seeds=a.seeds, width=a.width, height=a.height,
        platen_velocity=a.platen_velocity, workers=a.workers, match_gravel_dt=not a.no_gravel_dt_match,
        material=a.material, gravel_material=a.gravel_material, interface=a.interface, allow_strong_interface=a.allow_strong_interface,
        critical_step=a.critical_step,
    )
    s = run_study(cfg, a.out, progress=not a.quiet)
    return {"out": a.out, "table": s["table"], "trends": s["trends"], "failed": s["failed"], "wall_seconds": s["wall_seconds"]}


def _ratio_or_none(text: str) -> list:
    """``--rock-damping``'s value: a number, or ``none`` (kept in a list so
    that "not given" and "none" differ)."""
    if text.strip().lower() == "none":
        return [None]
    try:
        return [float(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid value {text!r}: a critical-damping ratio in [0, 1) or none") from None


def _line_load(text: str) -> float:
    """`--line-load`: a name of :data:`pebbledem.cutting.LINE_LOADS` or a line load in N/m > 0."""
    if text in LINE_LOADS:
        return LINE_LOADS[text]
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"invalid value {text!r}: one of {', '.join(LINE_LOADS)} or a line load in N/m > 0")
    return v


def _apply_line_load(a: argparse.Namespace, fields: dict) -> None:
    """Sets ``fields["f_wob"]`` from `--line-load` (times the thickness);
    refuses it beside an explicit `--wob`, which owns the same parameter."""
    if a.line_load is None:
        return
    if getattr(a, "f_wob", None) is not None:
        raise InputError(f"invalid input `line_load` = {a.line_load} N/m beside `f_wob` = {a.f_wob} N: give one of --line-load and --wob")
    fields["f_wob"] = a.line_load * fields.get("thickness", CutConfig.default("thickness"))


def _add_rock_options(p: argparse.ArgumentParser) -> None:
    """The flags of a cut's rock and its dissipation (`cut`, `cases`)."""
    p.add_argument("--matrix", default=None, help=_h(CutConfig, "matrix", "", "the rock's matrix: preset or FILE.toml[:NAME]"))
    add_option(p, CutConfig, "local_damping", default=None, help="of the cut (genesis and lab tests keep 0.7)")
    p.add_argument("--rock-damping", type=_ratio_or_none, default=None, metavar="BETA|none",
                   help=f"contact dashpots of the rock during the cut, critical ratio in [0, 1), or none: the materials' "
                        f"own (default {CutConfig.default('rock_damping')})")


def _add_model_option(p: argparse.ArgumentParser) -> None:
    """`--model`: a named cutting model's settings (`cut`, `cases`, `optimise`)."""
    p.add_argument("--model", choices=list(MODELS), default=None,
                   help="a named cutting model: paper (the constant 2 kN/m on one sharp cutter, the paper's; the "
                        "defaults) or on-bottom (the axial stage's hook holding the argued 7.2 kN/m on one sharp "
                        "cutter); it sets --axial, --line-load, --cutters and --wear-flat, which may not contradict "
                        "it; docs/cutting.md")


def _add_bit_options(p: argparse.ArgumentParser) -> None:
    """The flags of what holds the cutter down and of its edge (`cut`, `cases`)."""
    _add_model_option(p)
    p.add_argument("--axial", choices=AXIAL_MODES, default=None,
                   help=f"what holds the cutter down: constant (the paper's F_wob on the cutter; default "
                        f"{CutConfig.default('axial')}), hookload (an axial drill-string stage whose hook holds F_wob) "
                        "or feed (its hook fed down at --feed-rate); docs/cutting.md")
    add_option(p, CutConfig, "feed_rate", default=None, help="the hook's speed under --axial feed")
    p.add_argument("--wear-flat", type=float, default=None,
                   help=_h(CutConfig, "wear_flat", "m", "length of the wear flat at the cutting edge (0: sharp)"))
    p.add_argument("--line-load", type=_line_load, default=None, metavar="NAME|N_PER_M",
                   help="weight on bit per metre of slice: paper (2 kN/m), argued (7.2 kN/m, holds 1 mm on the "
                        "validated rock; docs/validation.md) or a value in N/m; sets --wob to it times the thickness")
    p.add_argument("--cutters", type=int, default=None,
                   help=_h(CutConfig, "cutters", "", "cutters on the bit, each on its own rock, on one drive and axial "
                           "stage; the bit's loads, masses and springs are that many slices'"))


def _cmd_cut(a: argparse.Namespace) -> dict:
    from .cutting import load_case, run_cut

    fields: dict = {}
    if a.case:
        fields |= load_case(a.case)
    fields |= _size_fields(a)
    for key in ("q_h", "q_v", "freq", "f_wob", "cut_length", "thickness", "mass_scaling", "gravel", "seed", "threads",
                "depth_of_cut", "vertical_mass", "contact_damping", "drive", "start", "critical_step", "interface",
                "sleep_speed", "base", "matrix", "local_damping", "axial", "feed_rate", "wear_flat", "cutters"):
        v = getattr(a, key)  # each option's dest is its config key
        if v is not None:
            fields[key] = v
    if a.rock_damping is not None:
        fields["rock_damping"] = a.rock_damping[0]
    _apply_line_load(a, fields)
    if a.model is not None:
        fields = apply_model(fields, a.model)
    if a.kinematic:
        fields["kinematic"] = True
    if "name" not in fields:
        fields["name"] = f"q_h={fields.get('q_h', 0)} q_v={fields.get('q_v', 0)}"
    cfg = CutConfig.from_dict(fields, "cut options")
    ck = a.checkpoint or (str(Path(a.out) / "checkpoint.h5") if (a.resume or a.checkpoint_every_s or a.checkpoint_every_steps) else None)
    return run_cut(cfg, out=a.out, progress=not a.quiet, checkpoint=ck, checkpoint_every_steps=a.checkpoint_every_steps,
                   checkpoint_every_seconds=a.checkpoint_every_s or 0.0, resume=a.resume) | {"out": a.out}


def _cmd_scratch(a: argparse.Namespace) -> dict:
    from .cutting.scratch import QUICK_SCRATCH, ScratchConfig, run_scratch_study

    fields: dict = dict(QUICK_SCRATCH) if a.quick else {}
    for flag in ("depths", "sizes", "local_dampings", "seeds", "jobs"):
        v = getattr(a, flag)
        if v is not None:
            fields[flag] = v
    if a.no_ucs:
        fields["measure_ucs"] = False
    cfg = ScratchConfig.from_dict(fields, "scratch options")
    with _cluster(a) as ex:
        r = run_scratch_study(cfg, out=a.out, progress=not a.quiet, executor=ex)
    return {"out": a.out, "ucs": r["ucs"], "wall_seconds": r["wall_seconds"],
            "rows": [{k: row[k] for k in ("size", "local_damping", "depth_of_cut_m")}
                     | {k: row[k]["mean"] for k in ("specific_energy_over_ucs", "force_ratio", "contact_fraction")}
                     for row in r["rows"]]}


def _cmd_cases(a: argparse.Namespace) -> dict:
    from .cutting import run_cases

    base = _size_fields(a)
    if a.mass_scaling is not None:
        base["mass_scaling"] = a.mass_scaling
    if a.thickness is not None:
        base["thickness"] = a.thickness
    if a.drive is not None:
        base["drive"] = a.drive
    if a.start is not None:
        base["start"] = a.start
    if a.interface is not None:
        base["interface"] = a.interface
    if a.critical_step is not None:
        base["critical_step"] = a.critical_step
    for flag in ("base", "sleep_speed", "matrix", "local_damping", "contact_damping", "axial", "feed_rate", "wear_flat",
                 "cutters"):
        if getattr(a, flag) is not None:
            base[flag] = getattr(a, flag)
    if a.rock_damping is not None:
        base["rock_damping"] = a.rock_damping[0]
    _apply_line_load(a, base)
    if a.model is not None:
        base = apply_model(base, a.model)
    with _cluster(a) as ex:
        return run_cases(a.cases, a.out, base, progress=not a.quiet, seeds=a.seeds, workers=a.workers, executor=ex,
                         checkpoint_every=a.checkpoint_every) | {"out": a.out}


@contextlib.contextmanager
def _cluster(a: argparse.Namespace):
    """The cluster of ``--scheduler`` or ``--cluster``/``--cluster-config``
    (None: neither, local processes), connected and checked before any
    work, closed after it."""
    if a.cluster_config is not None and a.cluster is None:
        raise InputError("--cluster-config needs --cluster slurm|pbs")
    if a.scheduler is None and a.cluster is None:
        yield None
        return
    from .cluster import connect

    ex = connect(a.scheduler, a.cluster, a.cluster_config)
    try:
        yield ex
    finally:
        ex.shutdown(wait=True)


def _add_cluster_options(p: argparse.ArgumentParser) -> None:
    """--scheduler, --cluster and --cluster-config (docs/cluster.md)."""
    from .cluster import CLUSTER_KINDS

    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler (tcp://HOST:8786) whose workers run the jobs; they need no disk in common with "
                        "this machine: inputs go to them and results come back as data (docs/cluster.md)")
    g.add_argument("--cluster", choices=sorted(CLUSTER_KINDS), default=None,
                   help="start Dask workers as batch jobs (dask-jobqueue), set up by the --cluster-config section of that name")
    p.add_argument("--cluster-config", default=None, metavar="FILE",
                   help="TOML with a [slurm] or [pbs] section: cores, memory, walltime, prologue, ... (docs/cluster.md)")


def _cmd_cluster_script(a: argparse.Namespace) -> dict | None:
    from .cluster import job_script

    text = job_script(a.cluster, a.cluster_config)
    if a.out is None:
        print(text, end="")
        return None
    Path(a.out).write_text(text)
    return {"cluster": a.cluster, "config": a.cluster_config, "out": a.out}


def _cmd_sweep(a: argparse.Namespace) -> dict:
    from .sweep import load_sweep, run_sweep

    spec = load_sweep(a.spec)  # validates every case before any starts
    with _cluster(a) as ex:  # None: local worker processes, stopped cleanly by a signal
        return run_sweep(spec, a.out, executor=ex, progress=not a.quiet, workers=a.workers) | {"out": a.out}


def _cmd_optimise(a: argparse.Namespace) -> dict:
    from .sweep import optimise

    base = dict(QUICK) if a.quick else {}
    if a.thickness is not None:
        base["thickness"] = a.thickness
    if a.model is not None:
        base = apply_model(base, a.model)
    if a.angles is not None:
        from .sweep import DEFAULT_ANGLES, angle_scan, angle_to_q

        for flag, v in (("--budget", a.budget), ("--q-max", a.q_max)):
            if v is not None:
                raise InputError(f"invalid input `{flag}` = {v} beside `--angles`: an angle scan runs every angle given "
                                 "at one `--amplitude`; give one of the two")
        angles, amplitude = a.angles or list(DEFAULT_ANGLES), 0.4 if a.amplitude is None else a.amplitude
        for x in angles:  # every angle checked before a cluster starts
            angle_to_q(x, amplitude)
        with _cluster(a) as ex:
            return angle_scan(base, a.out, angles=angles, amplitude=amplitude, objective=a.objective,
                              seeds=a.seeds, executor=ex, progress=not a.quiet, workers=a.workers) | {"out": a.out}
    if a.amplitude is not None:
        raise InputError(f"invalid input `--amplitude` = {a.amplitude}: only with `--angles`")
    with _cluster(a) as ex:
        return optimise(base, a.out, objective=a.objective, budget=16 if a.budget is None else a.budget,
                        q_max=0.6 if a.q_max is None else a.q_max, executor=ex, seeds=a.seeds,
                        progress=not a.quiet, workers=a.workers) | {"out": a.out}


def _cmd_paper(a: argparse.Namespace) -> dict:
    from .paper import run_paper

    with _cluster(a) as ex:
        s = run_paper(a.out, quick=not a.full, progress=not a.quiet, stages=a.stages, cut_workers=a.cut_workers,
                      checkpoint_every=a.checkpoint_every, executor=ex)
    return {"report": s["report"], "mode": s["mode"], "wall_seconds": s["wall_seconds"],
            "verdicts": [{k: v[k] for k in ("claim", "verdict")} for v in s["verdicts"]]}


def _h(cfg, key: str, unit: str = "", what: str = "") -> str:
    """Help text ending in the default, read off the config dataclass (the one definition)."""
    v = cfg.default(key)
    head = ", ".join(x for x in (what, unit) if x)
    return f"{head} (default {v})" if head else f"default {v}"


def _arg_default(func, name: str):
    """The default of keyword ``name`` of ``func`` (its one definition)."""
    import inspect

    return inspect.signature(func).parameters[name].default


def _field_default(name: str) -> float:
    from .field import reduce

    return float(getattr(reduce, name))


def _quick_help() -> str:
    return _size_help("quick") + " (1.5–3 minutes on one thread)"


def _size_fields(a: argparse.Namespace) -> dict:
    """The CutConfig fields of the size a command's `--quick` or `--medium` names (none: the full size)."""
    return dict(SIZES["quick" if a.quick else "medium" if a.medium else "full"])


def _size_help(name: str) -> str:
    mm = {k: round(1e3 * v) for k, v in SIZES[name].items()}
    return f"{mm['rock_width']} x {mm['rock_height']} mm rock, {mm['cut_length']} mm of cut"


def _start_help() -> str:
    return (f"the drive at t = 0: rest (the chain at rest, the driving point set off at v_t) or steady (the whole "
            f"chain moving at v_t, as a bit meets the rock) (default {CutConfig.default('start')}; docs/cutting.md)")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pebbledem", description="Open, fast 2D bonded-particle DEM for rock cutting.")
    p.add_argument("--version", action="version", version=f"pebbledem {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    from .paper import STAGES as PAPER_STAGES

    pp = sub.add_parser("paper", help="reproduce the paper's figures and tables; writes DIR/report.html")
    mode = pp.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="reduced sizes (default)")
    mode.add_argument("--full", action="store_true", help="the paper's resolution (hours)")
    pp.add_argument("--stages", nargs="+", default=None, choices=PAPER_STAGES)
    pp.add_argument("--out", default="out/paper")
    pp.add_argument("--cut-workers", type=int, default=None, metavar="N",
                    help="cuts at a time: N worker processes of one thread each, or 1 for one cut at a time on two threads "
                         "(default 2; results do not depend on it)")
    pp.add_argument("--checkpoint-every", type=float, default=None, metavar="S",
                    help="each cut keeps DIR/cutting/<case>/seed-<s>/checkpoint.h5, written every S wall seconds and on "
                         "Ctrl-C or SIGTERM, and resumes from it (default: 300 with --full, none with --quick)")
    _add_cluster_options(pp)
    pp.add_argument("--quiet", action="store_true")
    pp.set_defaults(func=_cmd_paper)

    d = sub.add_parser("demo", help="pack, bond and crush a small sandstone sample")
    d.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    d.add_argument("--seed", type=int, default=DemoConfig.default("seed"))
    add_option(d, DemoConfig, "threads")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=_cmd_demo)

    s = sub.add_parser("sample", help="make a pebbled-sandstone sample (HDF5, optional PNG)")
    s.add_argument("--width", type=float, default=SampleConfig.default("width"), help=_h(SampleConfig, "width", "m"))
    s.add_argument("--height", type=float, default=SampleConfig.default("height"), help=_h(SampleConfig, "height", "m"))
    s.add_argument("--rmin", type=float, default=SampleConfig.default("rmin"), help=_h(SampleConfig, "rmin", "m", "smallest disk radius"))
    s.add_argument("--rmax", type=float, default=SampleConfig.default("rmax"), help=_h(SampleConfig, "rmax", "m", "largest disk radius"))
    s.add_argument("--porosity", type=float, default=SampleConfig.default("porosity"), help=_h(SampleConfig, "porosity"))
    s.add_argument("--gravel", type=float, default=SampleConfig.default("gravel"), help=_h(SampleConfig, "gravel", "", "gravel content P_g as a fraction (0.4 = 40%%)"))
    s.add_argument("--gravel-rmin", type=float, default=SampleConfig.default("gravel_rmin"), help=_h(SampleConfig, "gravel_rmin", "m", "smallest polygon circumradius"))
    s.add_argument("--gravel-rmax", type=float, default=SampleConfig.default("gravel_rmax"), help=_h(SampleConfig, "gravel_rmax", "m", "largest polygon circumradius"))
    s.add_argument("--sides", type=int, nargs=2, default=[SampleConfig.default("sides_min"), SampleConfig.default("sides_max")], metavar=("MIN", "MAX"))
    s.add_argument("--matrix", default=SampleConfig.default("matrix"), help=_h(SampleConfig, "matrix", "", "preset or FILE.toml[:NAME]"))
    s.add_argument("--gravel-material", default=SampleConfig.default("gravel_material"), help=_h(SampleConfig, "gravel_material", "", "preset or FILE.toml[:NAME]"))
    s.add_argument("--interface", default=SampleConfig.default("interface"), help=_h(SampleConfig, "interface", "", "preset or FILE.toml[:NAME]"))
    s.add_argument("--allow-strong-interface", action="store_true", help="allow an interface stiffer or stronger than both matrix and gravel")
    add_option(s, SampleConfig, "thickness")
    s.add_argument("--seed", type=int, default=SampleConfig.default("seed"))
    add_option(s, SampleConfig, "threads")
    s.add_argument("--out", default="sample.h5")
    s.add_argument("--png", default=None)
    s.add_argument("--quiet", action="store_true")
    s.set_defaults(func=_cmd_sample)

    u = sub.add_parser("ucs", help="uniaxial compression test (summary.json, curve.csv, ucs.h5, figures, VTK)")
    u.add_argument("--material", default=UcsConfig.default("material"), help=_h(UcsConfig, "material", "", "matrix material: sandstone|gravel|FILE.toml[:NAME]"))
    u.add_argument("--gravel", type=float, default=UcsConfig.default("gravel"), help=_h(UcsConfig, "gravel", "", "gravel content of the generated sample (fraction)"))
    u.add_argument("--sample", default=None, help="a saved sample (HDF5) instead of a generated one")
    u.add_argument("--gravel-material", default=UcsConfig.default("gravel_material"), help=_h(UcsConfig, "gravel_material", "", "preset or FILE.toml[:NAME]"))
    u.add_argument("--interface", default=UcsConfig.default("interface"), help=_h(UcsConfig, "interface", "", "matrix-gravel contacts: preset or FILE.toml[:NAME]"))
    u.add_argument("--allow-strong-interface", action="store_true", help="allow an interface stiffer or stronger than both matrix and gravel")
    add_option(u, UcsConfig, "critical_step")
    u.add_argument("--width", type=float, default=UcsConfig.default("width"), help=_h(UcsConfig, "width", "m"))
    u.add_argument("--height", type=float, default=UcsConfig.default("height"), help=_h(UcsConfig, "height", "m"))
    u.add_argument("--seed", type=int, default=UcsConfig.default("seed"))
    add_option(u, UcsConfig, "threads")
    u.add_argument("--platen-velocity", type=float, default=UcsConfig.default("platen_velocity"), help=_h(UcsConfig, "platen_velocity", "m/s", "each platen"))
    u.add_argument("--gravel-density-scale", type=float, default=UcsConfig.default("gravel_density_scale"),
                   help=_h(UcsConfig, "gravel_density_scale", "", "density factor of the gravel only (explicit mass scaling, 1-100)"))
    u.add_argument("--stop-fraction", type=float, default=UcsConfig.default("stop_fraction"), help=_h(UcsConfig, "stop_fraction", "", "stop when stress < this fraction of the peak"))
    u.add_argument("--vtk-every", type=int, default=UcsConfig.default("vtk_every"), help=_h(UcsConfig, "vtk_every", "", "steps between VTK frames (0: first and last)"))
    u.add_argument("--out", required=True)
    u.add_argument("--checkpoint", default=None, help="checkpoint file (default OUT/checkpoint.h5 when checkpointing)")
    u.add_argument("--checkpoint-every-s", type=float, default=None, help="wall seconds between checkpoints (e.g. 60)")
    u.add_argument("--checkpoint-every-steps", type=int, default=0, help="steps between checkpoints")
    u.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    u.add_argument("--quiet", action="store_true")
    u.set_defaults(func=_cmd_ucs)

    def lab_options(q, cfg) -> None:
        q.add_argument("--material", default=cfg.default("material"), help=_h(cfg, "material", "", "matrix material: preset or FILE.toml[:NAME]"))
        q.add_argument("--gravel", type=float, default=cfg.default("gravel"), help=_h(cfg, "gravel", "", "gravel content of the generated sample (fraction)"))
        q.add_argument("--sample", default=None, help="a saved sample (HDF5) to cut the specimen from")
        q.add_argument("--gravel-material", default=cfg.default("gravel_material"), help=_h(cfg, "gravel_material", "", "preset or FILE.toml[:NAME]"))
        q.add_argument("--interface", default=cfg.default("interface"), help=_h(cfg, "interface", "", "matrix-gravel contacts: preset or FILE.toml[:NAME]"))
        q.add_argument("--allow-strong-interface", action="store_true", help="allow an interface stiffer or stronger than both matrix and gravel")
        add_option(q, cfg, "critical_step")
        q.add_argument("--seed", type=int, default=cfg.default("seed"))
        q.add_argument("--rmin", type=float, default=cfg.default("rmin"), help=_h(cfg, "rmin", "m", "smallest disk radius of a generated sample"))
        q.add_argument("--rmax", type=float, default=cfg.default("rmax"), help=_h(cfg, "rmax", "m", "largest disk radius of a generated sample"))
        add_option(q, cfg, "threads")
        q.add_argument("--loading-velocity", type=float, default=cfg.default("loading_velocity"),
                       help=_h(cfg, "loading_velocity", "m/s", "each platen or grip"))
        q.add_argument("--stop-fraction", type=float, default=cfg.default("stop_fraction"),
                       help=_h(cfg, "stop_fraction", "", "stop when the load < this fraction of the peak"))
        q.add_argument("--vtk-every", type=int, default=cfg.default("vtk_every"), help=_h(cfg, "vtk_every", "", "steps between VTK frames (0: first and last)"))
        q.add_argument("--out", required=True)
        q.add_argument("--quiet", action="store_true")

    bz = sub.add_parser("brazilian", help="Brazilian disc test: BTS = 2F/(pi D t), failure pattern (summary.json, curve.csv, brazilian.h5, figures)")
    lab_options(bz, BrazilianConfig)
    bz.add_argument("--diameter", type=float, default=BrazilianConfig.default("diameter"), help=_h(BrazilianConfig, "diameter", "m", "disc diameter D"))
    add_option(bz, BrazilianConfig, "thickness")
    bz.add_argument("--flat-angle-deg", type=float, default=BrazilianConfig.default("flat_angle_deg"),
                    help=_h(BrazilianConfig, "flat_angle_deg", "degrees", "half-angle of the two loading flats (0: plain disc)"))
    bz.set_defaults(func=_cmd_brazilian)

    sb = sub.add_parser("scb", help="semi-circular bend test: fracture toughness K_Ic = Y'P sqrt(pi a)/(2Rt) (ISRM; summary.json, "
                        "curve.csv, scb.h5, curve.png, failure.png: the crack path)")
    lab_options(sb, ScbConfig)
    sb.add_argument("--diameter", type=float, default=ScbConfig.default("diameter"), help=_h(ScbConfig, "diameter", "m", "diameter 2R of the half-disc"))
    sb.add_argument("--notch-length", type=float, default=ScbConfig.default("notch_length"),
                    help=_h(ScbConfig, "notch_length", "m", "notch length a, in (0, R)"))
    sb.add_argument("--span", type=float, default=ScbConfig.default("span"), help=_h(ScbConfig, "span", "m", "support span 2S, in (0, 2R)"))
    sb.add_argument("--notch-width", type=float, default=None, help="width of the cut notch, m (default: two largest disk diameters)")
    add_option(sb, ScbConfig, "thickness")
    sb.add_argument("--ucs-mpa", type=float, default=None, help="a UCS (MPa) to report the intrinsic length (K_Ic/UCS)^2 against")
    sb.set_defaults(func=_cmd_scb)

    tn = sub.add_parser("tension", help="direct tension test: tensile strength and modulus (summary.json, curve.csv, tension.h5, figures)")
    lab_options(tn, TensionConfig)
    tn.add_argument("--width", type=float, default=TensionConfig.default("width"), help=_h(TensionConfig, "width", "m"))
    tn.add_argument("--height", type=float, default=TensionConfig.default("height"), help=_h(TensionConfig, "height", "m"))
    tn.add_argument("--grip-depth", type=float, default=TensionConfig.default("grip_depth"),
                    help=_h(TensionConfig, "grip_depth", "m", "depth of each gripped end (0: 3 x the largest radius)"))
    tn.set_defaults(func=_cmd_tension)

    bx = sub.add_parser("biaxial", help="biaxial (confined) compression series and Mohr-Coulomb fit (summary.json, envelope.png, a folder per test)")
    lab_options(bx, BiaxialConfig)
    bx.add_argument("--width", type=float, default=BiaxialConfig.default("width"), help=_h(BiaxialConfig, "width", "m"))
    bx.add_argument("--height", type=float, default=BiaxialConfig.default("height"), help=_h(BiaxialConfig, "height", "m"))
    bx.add_argument("--confinement-mpa", type=float, nargs="+", default=[c / 1e6 for c in BiaxialConfig.default("confinements")],
                    help="confining stresses sigma3, MPa (default %(default)s)")
    bx.add_argument("--residual-strain", type=float, default=BiaxialConfig.default("residual_strain"),
                    help=_h(BiaxialConfig, "residual_strain", "", "axial strain run past the peak for the residual strength"))
    bx.set_defaults(func=_cmd_biaxial)

    c = sub.add_parser("calibrate", help="calibrate micro-parameters to lab UCS targets (writes a material TOML)")
    c.add_argument("--target", required=True, help="sandstone|gravel (paper Table 1), sandstone-tough (Table 1 with K_Ic 0.78 MPa sqrt(m), softening bonds), interface (paper Fig. 8 at 40%% gravel), "
                   "or FILE.toml with a [target] (material) or [interface_target] table")
    c.add_argument("--out", required=True)
    c.add_argument("--trial-width", type=float, default=_arg_default(calibrate, "trial_width"),
                   help="width of the trial samples, m (height 2x; default %(default)s)")
    c.add_argument("--full-width", type=float, default=_arg_default(calibrate, "full_width"),
                   help="width of the verification sample, m (height 2x; default %(default)s)")
    c.add_argument("--max-trials", type=int, default=_arg_default(calibrate, "max_trials"), help="default %(default)s")
    c.add_argument("--seed", type=int, default=1, help="the trials' rock (default %(default)s)")
    c.add_argument("--verify-seeds", type=int, nargs="+", default=None,
                   help="rocks whose mean the full-size verification meets (default: --seed alone)")
    add_option(c, EngineParams, "threads", default=JOB_DEFAULTS["threads"])
    c.add_argument("--quiet", action="store_true")
    c.set_defaults(func=_cmd_calibrate)

    fl = sub.add_parser("field", help="drilling-log section statistics (paper Table 6, Fig. 19)")
    fl.add_argument("log", nargs="?", default=None, help="LAS or CSV log; omit to use the paper's Table 6 reference")
    fl.add_argument("--sections", default=None, help="sections file (TOML or CSV)")
    fl.add_argument("--section", action="append", default=[], help="NAME:TOP:BASE[:METHOD] in metres (repeatable)")
    fl.add_argument("--baseline", default=None, help="section the ROP enhancement is measured against (default: first)")
    fl.add_argument("--alias", action="append", default=[], help="extra mnemonic, CURVE=NAME (e.g. wob=MYWOB)")
    fl.add_argument("--index", default="auto", choices=["auto", "depth", "time"],
                    help="depth- or time-indexed log (default auto: time when the first column is a time curve)")
    fl.add_argument("--las-section", default=None, help="LAS 3.0 data section to read, e.g. Drilling (default: the one with the drilling curves)")
    fl.add_argument("--bit-diameter-in", type=float, default=None, help="bit diameter, inches: adds the mechanical specific energy (Teale 1965)")
    fl.add_argument("--on-bottom-tolerance", type=float, default=_field_default("ON_BOTTOM_TOLERANCE_M"),
                    help="time logs: on bottom when the bit is within this of hole depth, m (default %(default)s)")
    fl.add_argument("--wob-threshold", type=float, default=_field_default("WOB_THRESHOLD_N") / 1e3,
                    help="time logs: on bottom when WOB is above this, kN (default %(default)s)")
    fl.add_argument("--window", type=float, default=_field_default("STAND_M"),
                    help="rolling-statistics window, m (default %(default)s: one stand; 0: none)")
    fl.add_argument("--out", required=True)
    fl.set_defaults(func=_cmd_field)

    cp = sub.add_parser("compare", help="field reductions beside simulated ones (T-1 against T-4)")
    cp.add_argument("--field", default=None, help="a `pebbledem field` output folder or sections.json (default: Table 6)")
    cp.add_argument("--test", default="composite-impactor")
    cp.add_argument("--against", default="conventional")
    cp.add_argument("--static", required=True, help="cutting output folder of the static case (e.g. T-1)")
    cp.add_argument("--impact", required=True, help="cutting output folder of the impact case (e.g. T-4)")
    cp.add_argument("--out", required=True)
    cp.set_defaults(func=_cmd_compare)

    st = sub.add_parser("study", help="gravel-content study: UCS from 0 to 45%% gravel, several seeds (Fig. 8, 9)")
    st.add_argument("--contents", type=float, nargs="+", default=[round(100 * c, 6) for c in StudyConfig.default("contents")], help="percent")
    st.add_argument("--seeds", type=int, nargs="+", default=StudyConfig.default("seeds"))
    st.add_argument("--width", type=float, default=StudyConfig.default("width"), help=_h(StudyConfig, "width", "m"))
    st.add_argument("--height", type=float, default=StudyConfig.default("height"), help=_h(StudyConfig, "height", "m"))
    st.add_argument("--platen-velocity", type=float, default=StudyConfig.default("platen_velocity"), help=_h(StudyConfig, "platen_velocity", "m/s", "each platen"))
    st.add_argument("--workers", type=int, default=StudyConfig.default("workers"), help=_h(StudyConfig, "workers", "", "parallel processes (1 thread each)"))
    st.add_argument("--material", default=StudyConfig.default("material"), help=_h(StudyConfig, "material", "", "matrix: preset or FILE.toml[:NAME]"))
    st.add_argument("--gravel-material", default=StudyConfig.default("gravel_material"), help=_h(StudyConfig, "gravel_material", "", "preset or FILE.toml[:NAME]"))
    st.add_argument("--interface", default=StudyConfig.default("interface"), help=_h(StudyConfig, "interface", "", "matrix-gravel contacts: preset or FILE.toml[:NAME]"))
    st.add_argument("--allow-strong-interface", action="store_true", help="allow an interface stiffer or stronger than both matrix and gravel")
    add_option(st, StudyConfig, "critical_step")
    st.add_argument("--no-gravel-dt-match", action="store_true",
                    help="keep the gravel's density (default: raise it so gravel disks have the matrix's time step)")
    st.add_argument("--out", required=True)
    st.add_argument("--quiet", action="store_true")
    st.set_defaults(func=_cmd_study)

    ct = sub.add_parser("cut", help="PDC cutting under a spring-mass drive and composite impact (paper Fig. 13-16)")
    ct.add_argument("--case", default=None, help="T-1|T-2|T-3|T-4 or FILE.toml of CutConfig fields")
    size = ct.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help=_quick_help())
    size.add_argument("--medium", action="store_true", help=_size_help("medium"))
    for key in ("q_h", "q_v", "freq", "f_wob"):  # --q-h, --q-v, --freq, --wob
        add_option(ct, CutConfig, key, default=None)
    ct.add_argument("--cut-length", type=float, default=None, help=_h(CutConfig, "cut_length", "m"))
    ct.add_argument("--depth-of-cut", type=float, default=None, help=_h(CutConfig, "depth_of_cut", "m", "initial depth of cut"))
    add_option(ct, CutConfig, "thickness", default=None)
    add_option(ct, CutConfig, "mass_scaling", default=None, help="rock density factor")
    ct.add_argument("--gravel", type=float, default=None, help=_h(CutConfig, "gravel", "", "gravel content of the rock"))
    ct.add_argument("--interface", default=None, help=_h(CutConfig, "interface", "", "matrix-gravel contacts: preset or FILE.toml[:NAME]"))
    ct.add_argument("--kinematic", action="store_true", help="scratch test: constant speed v_t and depth")
    ct.add_argument("--vertical-mass", type=float, default=None, help="the cutter's vertical inertia on the slice, kg (default: m_pdc + M_eq, it moves vertically with the drive's mass unit)")
    add_option(ct, CutConfig, "contact_damping", default=None, help="the cutter's")
    _add_rock_options(ct)
    _add_bit_options(ct)
    ct.add_argument("--drive", choices=DRIVE_READINGS, default=None,
                    help=f"reading of Table 3's damper (default {CutConfig.default('drive')}; docs/cutting.md)")
    ct.add_argument("--start", choices=DRIVE_STARTS, default=None, help=_start_help())
    add_option(ct, CutConfig, "critical_step", default=None)
    add_option(ct, CutConfig, "sleep_speed", default=None, help="e.g. 1e-6; it moves the full-size results (docs/theory.md)")
    ct.add_argument("--base", choices=BASES, default=None,
                    help="the rock's base: fixed (clamped, the paper's; default) or quiet (absorbing springs and dashpots; docs/theory.md)")
    ct.add_argument("--seed", type=int, default=None)
    add_option(ct, CutConfig, "threads", default=None)
    ct.add_argument("--out", required=True)
    ct.add_argument("--checkpoint", default=None, help="checkpoint file (default OUT/checkpoint.h5 when checkpointing)")
    ct.add_argument("--checkpoint-every-s", type=float, default=None, help="wall seconds between checkpoints (e.g. 60)")
    ct.add_argument("--checkpoint-every-steps", type=int, default=0)
    ct.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    ct.add_argument("--quiet", action="store_true")
    ct.set_defaults(func=_cmd_cut)

    sc = sub.add_parser("scratch", help="scratch study: specific energy and F_n/F_s against depth at two particle sizes")
    sc.add_argument("--depths", type=float, nargs="+", default=None, help="depths of cut, m (default 0.25-3 mm)")
    sc.add_argument("--sizes", nargs="+", default=None, help="particle sizes: coarse (0.3-0.5 mm), fine (0.15-0.25 mm)")
    sc.add_argument("--local-dampings", type=float, nargs="+", default=None, help="local damping values (default 0 0.7: the cut's and the quasi-static; the cut's contact dashpots act in both)")
    sc.add_argument("--seeds", type=int, nargs="+", default=None, help="rocks (default 1 2)")
    sc.add_argument("--jobs", type=int, default=None, help="parallel processes (default 2)")
    sc.add_argument("--no-ucs", action="store_true", help="use the target UCS 33.1 MPa instead of measuring it per size")
    sc.add_argument("--quick", action="store_true", help="coarse size, three depths, no UCS runs (about a minute)")
    sc.add_argument("--out", required=True)
    _add_cluster_options(sc)
    sc.add_argument("--quiet", action="store_true")
    sc.set_defaults(func=_cmd_scratch)

    cs = sub.add_parser("cases", help="run T-1..T-4 and compare them (paper Fig. 15, 16; claims of section 4)")
    cs.add_argument("--cases", nargs="+", default=["T-1", "T-2", "T-3", "T-4"])
    size = cs.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help=_quick_help())
    size.add_argument("--medium", action="store_true", help=_size_help("medium"))
    add_option(cs, CutConfig, "mass_scaling", default=None, help="rock density factor")
    add_option(cs, CutConfig, "thickness", default=None)
    cs.add_argument("--drive", choices=DRIVE_READINGS, default=None, help="reading of Table 3's damper")
    cs.add_argument("--start", choices=DRIVE_STARTS, default=None, help=_start_help())
    cs.add_argument("--interface", default=None, help=_h(CutConfig, "interface", "", "matrix-gravel contacts of the rocks: preset or FILE.toml[:NAME]"))
    add_option(cs, CutConfig, "contact_damping", default=None, help="the cutter's")
    _add_rock_options(cs)
    _add_bit_options(cs)
    add_option(cs, CutConfig, "critical_step", default=None)
    cs.add_argument("--base", choices=BASES, default=None,
                    help="the rocks' base: fixed (clamped, the paper's; default) or quiet (absorbing; docs/theory.md)")
    add_option(cs, CutConfig, "sleep_speed", default=None, help="it moves the full-size results (docs/theory.md)")
    cs.add_argument("--seeds", type=int, nargs="+", default=None,
                    help="rocks to run every case on: seed means in the table, claims judged on intervals (default: seed 1 only)")
    cs.add_argument("--workers", type=int, default=1, help="cuts run in parallel processes, one thread each (default 1)")
    _add_cluster_options(cs)
    cs.add_argument("--checkpoint-every", type=float, default=None, metavar="S",
                    help="each cut keeps OUT/<case>/seed-<s>/checkpoint.h5, written every S wall seconds and on Ctrl-C or "
                         "SIGTERM, and a rerun resumes from it (default: no checkpoints)")
    cs.add_argument("--out", required=True)
    cs.add_argument("--quiet", action="store_true")
    cs.set_defaults(func=_cmd_cases)

    sw = sub.add_parser("sweep", help="grid of cutting (or UCS) cases on local processes or a Dask cluster")
    sw.add_argument("spec", help="sweep TOML (kind, [base], [grid])")
    sw.add_argument("--out", required=True)
    _add_cluster_options(sw)
    sw.add_argument("--workers", type=int, default=2, help="local processes (without --scheduler or --cluster)")
    sw.add_argument("--quiet", action="store_true")
    sw.set_defaults(func=_cmd_sweep)

    op = sub.add_parser("optimise", help="find q_h, q_v minimising stick-slip and/or MSE within a run budget")
    op.add_argument("--objective", default="severity", choices=["severity", "mse", "weighted"])
    op.add_argument("--budget", type=int, default=None,
                    help="settings (q_h, q_v) to try; each runs on every seed's rock (default 16)")
    op.add_argument("--seeds", type=int, nargs="+", default=[1], help="rocks every setting runs on (>= 2: intervals and ties)")
    op.add_argument("--q-max", type=float, default=None, help="largest q_h and q_v of the grid (default 0.6)")
    op.add_argument("--angles", type=float, nargs="*", default=None, metavar="DEG",
                    help="scan the impactor's angle instead of the (q_h, q_v) grid: q_h = A sin(angle), "
                         "q_v = A cos(angle), and no impact; no DEG: 0 10 50 70 90 (the tool's rods and the ends)")
    op.add_argument("--amplitude", type=float, default=None,
                    help="the impact amplitude coefficient A of --angles (default 0.4: 0 and 90 deg are T-2 and T-3)")
    op.add_argument("--quick", action="store_true")
    add_option(op, CutConfig, "thickness", default=None)
    _add_model_option(op)
    _add_cluster_options(op)
    op.add_argument("--workers", type=int, default=2, help="local processes (without --scheduler or --cluster)")
    op.add_argument("--out", required=True)
    op.add_argument("--quiet", action="store_true")
    op.set_defaults(func=_cmd_optimise)

    cj = sub.add_parser("cluster-script", help="the batch script a --cluster worker job submits (nothing is submitted)")
    from .cluster import CLUSTER_KINDS

    cj.add_argument("--cluster", required=True, choices=sorted(CLUSTER_KINDS))
    cj.add_argument("--cluster-config", required=True, metavar="FILE", help="TOML with a [slurm] or [pbs] section")
    cj.add_argument("--out", default=None, help="write the script here (default: print it)")
    cj.set_defaults(func=_cmd_cluster_script)

    pn = sub.add_parser("panel", help="picture of samples at several gravel contents (paper Fig. 7)")
    pn.add_argument("--contents", type=float, nargs="+", default=[5, 15, 25, 35, 45], help="percent")
    pn.add_argument("--seed", type=int, default=1)
    add_option(pn, EngineParams, "threads", default=JOB_DEFAULTS["threads"])
    pn.add_argument("--out", default="panel.png")
    pn.set_defaults(func=_cmd_panel)

    b = sub.add_parser("bench", help="engine benchmark: one JSON line")
    b.add_argument("--particles", type=int, default=9000)
    b.add_argument("--steps", type=int, default=2000)
    add_option(b, EngineParams, "threads")
    b.add_argument("--seed", type=int, default=1)
    b.add_argument("--pair-kernel", choices=["avx2", "scalar"], default=None,
                   help="build of the pair kernel (default: the fastest this CPU runs; both give the same bits)")
    b.set_defaults(func=_cmd_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pebbledem`` script."""
    args = _parser().parse_args(argv)
    from .checkpoint import Interrupted

    try:
        result = args.func(args)
    except Interrupted as e:
        print(f"pebbledem {args.command}: {e}", file=sys.stderr)
        return e.exit_code
    except PebbledemError as e:
        print(f"pebbledem {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pebbledem {args.command}: interrupted", file=sys.stderr)
        return 130
    if result is not None:  # a command that printed its own output returns None
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
