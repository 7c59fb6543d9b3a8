"""``pebbledem paper --full`` across sessions (issue 15).

The full reproduction is about seven hours of this two-core machine (twenty
full-size cuts of about forty minutes each on one thread, two at a time, plus
the full UCS and gravel study), longer than one working session, and a fresh
machine starts without the last session's ``out/``. The paper command already
reuses every finished stage (``DIR/<stage>/stage.json``) and every finished
cut (``DIR/cutting/<case>/seed-<s>/summary.json``, refused if its inputs
differ). This script moves those finished pieces between a run folder and a
bank committed under ``benches/results/`` so that the next session resumes
where the last stopped, and reports what is banked as JSON:

    python benches/paper_full.py status  [--out out/paper-full]
    python benches/paper_full.py bank    [--out out/paper-full]
    python benches/paper_full.py restore [--out out/paper-full]
    pebbledem paper --full --out out/paper-full      # resumes, reusing both

What is banked of a cut: ``summary.json`` (its inputs, timings and figures),
``cut.h5`` (the series the ensemble figures are drawn from, and the final
state of Fig. 13) and its two figures; not the VTK frames. Of a finished stage:
``stage.json`` and the figures it lists. ``bank`` and ``restore`` never
overwrite a file that is already there with other contents: a cut is either
the same bits (the runs are deterministic) or a mistake to be looked at.

A cut in progress (``paper --full`` checkpoints each cut every 300 s and on
SIGTERM or Ctrl-C) is moved as its ``checkpoint.h5``, which replaces the
other side's only when it is further along; a banked checkpoint goes when
its cut's summary is banked. So a session can stop the cut it is in and the
next one, on any machine, resumes it.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import shutil
import sys
from pathlib import Path

from pebbledem.checkpoint import read_meta
from pebbledem.cutting import CHECKPOINT
from pebbledem.paper import compute_seconds

ROOT = Path(__file__).resolve().parent.parent
BANK = ROOT / "benches" / "results" / "paper-full"
CUT_FILES = ("summary.json", "cut.h5", "fig13_rock.png", "fig14_signals.png")
STAGES = ("samples", "ucs", "study", "cutting", "field")


def finished_cuts(run: Path) -> list[Path]:
    """Run folders (relative to ``run``) of the cuts that finished."""
    return sorted(p.parent.relative_to(run) for p in (run / "cutting").glob("T-*/seed-*/summary.json"))


def cuts_in_progress(run: Path) -> list[Path]:
    """Run folders (relative to ``run``) of the cuts with a checkpoint and no summary."""
    return sorted(p.parent.relative_to(run) for p in (run / "cutting").glob(f"T-*/seed-*/{CHECKPOINT}")
                  if not (p.parent / "summary.json").exists())


def _progress(ck: Path) -> dict:
    """Steps done, of how many, and the wall seconds so far of a checkpoint."""
    m = read_meta(ck)
    return {"done_steps": int(m["done"]), "of_steps": int(m["max_steps"]), "wall_seconds": float(m.get("wall_seconds", 0.0)),
            "cut_so_far_m": m.get("cut_so_far_m")}  # None in checkpoints written before session 12


def finished_stages(run: Path) -> dict[str, list[str]]:
    """Finished full-mode stages and the files each one's report needs."""
    out = {}
    for st in STAGES:
        marker = run / st / "stage.json"
        if marker.exists():
            saved = json.loads(marker.read_text())
            if saved.get("mode") == "full":
                out[st] = ["stage.json"] + list(saved["result"].get("figures", []))
    return out


def _copy(src: Path, dst: Path) -> str:
    """Copies one file; 'same' when an identical copy is there, an error when
    a different one is."""
    if dst.exists():
        if filecmp.cmp(src, dst, shallow=False):
            return "same"
        raise SystemExit(f"{dst} exists with other contents than {src}: look at both before moving either")
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src, dst)
    return "copied"


def move(src_root: Path, dst_root: Path) -> dict[str, int]:
    """Every finished cut and stage of ``src_root`` into ``dst_root``."""
    counts = {"copied": 0, "same": 0}
    for rel in finished_cuts(src_root):
        for name in CUT_FILES:
            f = src_root / rel / name
            if f.exists():
                counts[_copy(f, dst_root / rel / name)] += 1
    for st, files in finished_stages(src_root).items():
        if st == "cutting":
            files = [f for f in files if not f.startswith("T-")] + ["cases.json"]
        for name in files:
            f = src_root / st / name
            if f.exists():
                counts[_copy(f, dst_root / st / name)] += 1
    # Checkpoints of cuts in progress: the one further along wins; one whose
    # cut has finished on the other side is stale.
    counts |= {"checkpoints_copied": 0, "checkpoints_kept": 0, "checkpoints_removed": 0}
    for rel in cuts_in_progress(src_root):
        src, dst = src_root / rel / CHECKPOINT, dst_root / rel / CHECKPOINT
        if (dst_root / rel / "summary.json").exists():
            continue
        if dst.exists() and _progress(dst)["done_steps"] >= _progress(src)["done_steps"]:
            counts["checkpoints_kept"] += 1
            continue
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
        counts["checkpoints_copied"] += 1
    for rel in finished_cuts(dst_root):
        if (dst_root / rel / CHECKPOINT).exists():
            (dst_root / rel / CHECKPOINT).unlink()
            counts["checkpoints_removed"] += 1
    return counts


def status(root: Path) -> dict:
    """What ``root`` holds, and the run's time so far: the cuts' own wall
    seconds plus the other finished stages' (the cutting stage's own time
    would count again the cuts it ran)."""
    cuts = finished_cuts(root)
    stages = {st: json.loads((root / st / "stage.json").read_text())["result"].get("stage_seconds", 0.0)
              for st in finished_stages(root)}
    going = {str(c): _progress(root / c / CHECKPOINT) for c in cuts_in_progress(root)}
    comp = compute_seconds(root, "full")  # the same sum as the report's
    return {"folder": str(root), "cuts_finished": len(cuts), "cuts": [str(c) for c in cuts], "cuts_in_progress": going,
            "cut_wall_seconds": comp["cut_wall_seconds"], "stages_finished": sorted(stages), "stage_seconds": stages,
            "total_seconds": comp["total_seconds"]}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("action", choices=["status", "bank", "restore"])
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "paper-full", help="the paper --full run folder")
    ap.add_argument("--bank", type=Path, default=BANK, help="the committed bank")
    a = ap.parse_args(argv)
    res: dict = {"benchmark": "paper-full", "action": a.action}
    if a.action == "bank":
        if not a.out.exists():
            sys.exit(f"--out {a.out}: no such run folder")
        res["moved"] = move(a.out, a.bank)
    elif a.action == "restore":
        if not a.bank.exists():
            sys.exit(f"--bank {a.bank}: nothing banked")
        res["moved"] = move(a.bank, a.out)
    res["bank"] = status(a.bank) if a.bank.exists() else None
    res["run"] = status(a.out) if a.out.exists() else None
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
