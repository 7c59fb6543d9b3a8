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
