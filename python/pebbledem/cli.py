"""The ``pebbledem`` command line: a thin layer over the package's functions.

Subcommands print one JSON object on stdout (progress goes to stderr); a bad
input exits with status 2 and a message naming the field.
"""

from __future__ import annotations

import argparse
import json
import sys

from ._core import PebbledemError, __version__

__all__ = ["main"]


def _cmd_demo(a: argparse.Namespace) -> dict:
    from .demo import DemoConfig, run_demo

    return run_demo(a.out, DemoConfig(seed=a.seed, threads=a.threads), progress=not a.quiet)


def _cmd_bench(a: argparse.Namespace) -> dict:
    from . import _core

    return _core.bench(a.particles, a.steps, a.threads, a.seed)


def _cmd_sample(a: argparse.Namespace) -> dict:
    from .sample import SampleConfig, make_sample, plot_sample

    cfg = SampleConfig(
        width=a.width, height=a.height, rmin=a.rmin, rmax=a.rmax, porosity=a.porosity, gravel=a.gravel,
        gravel_rmin=a.gravel_rmin, gravel_rmax=a.gravel_rmax, sides_min=a.sides[0], sides_max=a.sides[1],
        matrix=a.matrix, gravel_material=a.gravel_material, interface=a.interface, thickness=a.thickness,
        seed=a.seed, threads=a.threads,
    )
    s = make_sample(cfg, progress=not a.quiet)
    s.save(a.out)
    if a.png:
        plot_sample(s, a.png)
    return s.summary() | {"out": a.out, "png": a.png}


def _cmd_panel(a: argparse.Namespace) -> dict:
    from .sample import SampleConfig, make_sample, plot_panel

    samples = [make_sample(SampleConfig(gravel=g / 100, seed=a.seed, threads=a.threads)) for g in a.contents]
    plot_panel(samples, a.out)
    return {"out": a.out, "samples": [s.summary() for s in samples]}


def _cmd_ucs(a: argparse.Namespace) -> dict:
    from .ucs import UcsConfig, run_ucs

    cfg = UcsConfig(
        material=a.material, gravel=a.gravel, sample=a.sample, width=a.width, height=a.height, seed=a.seed,
        threads=a.threads, platen_velocity=a.platen_velocity, stop_fraction=a.stop_fraction, vtk_every=a.vtk_every,
    )
    res = run_ucs(cfg, out=a.out, progress=not a.quiet)
    for w in res.summary["warnings"]:
        print(f"pebbledem ucs: warning: {w}", file=sys.stderr)
    return res.summary | {"out": a.out}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pebbledem", description="Open, fast 2D bonded-particle DEM for rock cutting.")
    p.add_argument("--version", action="version", version=f"pebbledem {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="pack, bond and crush a small sandstone sample")
    d.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    d.add_argument("--seed", type=int, default=1)
    d.add_argument("--threads", type=int, default=2)
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=_cmd_demo)

    s = sub.add_parser("sample", help="make a pebbled-sandstone sample (HDF5, optional PNG)")
    s.add_argument("--width", type=float, default=0.05, help="m (default 0.05)")
    s.add_argument("--height", type=float, default=0.1, help="m (default 0.1)")
    s.add_argument("--rmin", type=float, default=0.3e-3, help="smallest disk radius, m")
    s.add_argument("--rmax", type=float, default=0.5e-3, help="largest disk radius, m")
    s.add_argument("--porosity", type=float, default=0.10)
    s.add_argument("--gravel", type=float, default=0.0, help="gravel content P_g as a fraction (0.4 = 40%%)")
    s.add_argument("--gravel-rmin", type=float, default=1.5e-3, help="smallest polygon circumradius, m")
    s.add_argument("--gravel-rmax", type=float, default=5.0e-3, help="largest polygon circumradius, m")
    s.add_argument("--sides", type=int, nargs=2, default=[4, 8], metavar=("MIN", "MAX"))
    s.add_argument("--matrix", default="sandstone", help="preset or FILE.toml[:NAME]")
    s.add_argument("--gravel-material", default="gravel", help="preset or FILE.toml[:NAME]")
    s.add_argument("--interface", default="interface", help="preset or FILE.toml[:NAME]")
    s.add_argument("--thickness", type=float, default=1.0, help="out-of-plane thickness t, m")
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--threads", type=int, default=2)
    s.add_argument("--out", default="sample.h5")
    s.add_argument("--png", default=None)
    s.add_argument("--quiet", action="store_true")
    s.set_defaults(func=_cmd_sample)

    u = sub.add_parser("ucs", help="uniaxial compression test (summary.json, curve.csv, ucs.h5, figures, VTK)")
    u.add_argument("--material", default="sandstone", help="matrix material: sandstone|gravel|FILE.toml[:NAME]")
    u.add_argument("--gravel", type=float, default=0.0, help="gravel content of the generated sample (fraction)")
    u.add_argument("--sample", default=None, help="a saved sample (HDF5) instead of a generated one")
    u.add_argument("--width", type=float, default=0.05)
    u.add_argument("--height", type=float, default=0.1)
    u.add_argument("--seed", type=int, default=1)
    u.add_argument("--threads", type=int, default=2)
    u.add_argument("--platen-velocity", type=float, default=0.05, help="m/s, each platen")
    u.add_argument("--stop-fraction", type=float, default=0.8, help="stop when stress < this fraction of the peak")
    u.add_argument("--vtk-every", type=int, default=0, help="steps between VTK frames (0: first and last)")
    u.add_argument("--out", required=True)
    u.add_argument("--quiet", action="store_true")
    u.set_defaults(func=_cmd_ucs)

    pn = sub.add_parser("panel", help="picture of samples at several gravel contents (paper Fig. 7)")
    pn.add_argument("--contents", type=float, nargs="+", default=[5, 15, 25, 35, 45], help="percent")
    pn.add_argument("--seed", type=int, default=1)
    pn.add_argument("--threads", type=int, default=2)
    pn.add_argument("--out", default="panel.png")
    pn.set_defaults(func=_cmd_panel)

    b = sub.add_parser("bench", help="engine benchmark: one JSON line")
    b.add_argument("--particles", type=int, default=9000)
    b.add_argument("--steps", type=int, default=2000)
    b.add_argument("--threads", type=int, default=1)
    b.add_argument("--seed", type=int, default=1)
    b.set_defaults(func=_cmd_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pebbledem`` script."""
    args = _parser().parse_args(argv)
    try:
        result = args.func(args)
    except PebbledemError as e:
        print(f"pebbledem {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pebbledem {args.command}: interrupted", file=sys.stderr)
        return 130
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
