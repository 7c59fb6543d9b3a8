"""``pebbledem paper``: one command that reproduces the paper's figures and
tables and writes ``DIR/report.html`` setting each of our numbers beside the
paper's, with a verdict per claim (reproduced, partly, not) and the reason.

Stages (each in ``DIR/<stage>/``; a stage already done is reused, not rerun):

1. ``samples``: samples at 5–45% gravel (Fig. 7);
2. ``ucs``: Table 2 as-is and the calibrated presets against Table 1;
3. ``study``: the gravel-content study (Fig. 8, 9);
4. ``cutting``: T-1 … T-4 (Fig. 13–16) and the section-4 claims on the
   paper's model;
5. ``on-bottom``: the same on the on-bottom model (docs/cutting.md, "The two
   models"), so that each claim is judged on both;
6. ``field``: Table 6, Fig. 19, and the field reductions beside the simulated
   ones of both models.

``--quick`` shrinks every stage (documented in docs/paper.md) to finish in
minutes; ``--full`` is the paper's resolution.
"""

from __future__ import annotations

import base64
import html
import json
import time
from pathlib import Path

from .._core import InputError
from ..io import write_json
from ..progress import Progress
from . import claims

__all__ = ["run_paper", "render_report", "compute_seconds", "STAGES", "CUT_STAGES"]

STAGES = ["samples", "ucs", "study", "cutting", "on-bottom", "field"]
#: The cutting stages and the model each runs (:data:`pebbledem.cutting.MODELS`).
CUT_STAGES = {"cutting": "paper", "on-bottom": "on-bottom"}

def _size(quick: bool) -> dict:
    return {"width": 0.025, "height": 0.05} if quick else {"width": 0.05, "height": 0.1}


def _stage_samples(d: Path, quick: bool, progress: bool = False) -> dict:
    from ..sample import SampleConfig, make_sample, plot_panel

    samples = [make_sample(SampleConfig(gravel=g, seed=1, **_size(quick))) for g in (0.05, 0.15, 0.25, 0.35, 0.45)]
    plot_panel(samples, d / "fig7_samples.png")
    return {"samples": [s.summary() for s in samples], "figures": ["fig7_samples.png"]}


def _stage_ucs(d: Path, quick: bool, progress: bool = False) -> dict:
    from ..calibrate import TARGETS
    from ..materials import PRESETS
    from ..sample import SampleConfig, make_sample
    from ..lab import UcsConfig, run_ucs

    rows = []
    for mat in ("sandstone", "gravel", "sandstone-calibrated", "gravel-calibrated"):
        if mat not in PRESETS:
            continue
        s = make_sample(SampleConfig(matrix=mat, seed=1, **_size(quick)))
        r = run_ucs(UcsConfig(seed=1, **_size(quick)), out=d / mat, sample=s, progress=progress).summary
        base = mat.split("-")[0]
        rows.append({"material": mat, "ucs_pa": r["ucs_pa"], "youngs_modulus_pa": r["youngs_modulus_pa"],
                     "poisson_ratio": r["poisson_ratio"], "table1": TARGETS[base].table()})
    return {"rows": rows, "figures": [f"{r['material']}/curve.png" for r in rows] + [f"{rows[0]['material']}/failure.png"] if rows else []}


def _stage_study(d: Path, quick: bool, progress: bool = False, executor=None) -> dict:
    from ..study import StudyConfig, run_study

    cfg = StudyConfig(contents=[0.0, 0.1, 0.2, 0.3, 0.4], seeds=[1, 2], **_size(True)) if quick else StudyConfig()
    s = run_study(cfg, d, executor=executor, progress=progress)
    return {"table": s["table"], "trends": s["trends"], "failed": s["failed"], "interface": cfg.interface,
            "figures": ["fig8_gravel_study.png", "fig9_failure.png", "fig9_break_modes.png"]}


#: Rocks every cutting case runs on: a verdict never rests on one rock. Five
#: in both modes: with three, a percentile bootstrap interval of a paired
#: difference excludes zero whenever the three differences share a sign (a
#: 1-in-4 chance with no effect at all), and three-rock verdicts flipped
#: against five (docs/validation.md, "The ensemble study at quick size").
CUT_SEEDS = {"quick": [1, 2, 3, 4, 5], "full": [1, 2, 3, 4, 5]}

#: Cuts at a time. Several: worker processes of one thread each; one: each cut
#: on the case's two threads. Two processes on this two-core machine: at quick
#: size clearly the faster (two threads scale worse on 2,101 disks), at full
#: size within a few percent of one cut on two threads (docs/paper.md).
CUT_WORKERS = {"quick": 2, "full": 2}

#: Wall seconds between checkpoints of a cut in progress (None: none). A
#: full-size cut takes 20-80 minutes: with a checkpoint, a stopped run (Ctrl-C,
#: SIGTERM, a machine's time running out) resumes the cut it was in.
CUT_CHECKPOINT_EVERY = {"quick": None, "full": 300.0}


def _stage_cutting(d: Path, quick: bool, progress: bool = False, workers: int | None = None,
                   checkpoint_every: float | None = None, executor=None, model: str = "paper") -> dict:
    from ..cutting import QUICK, apply_model, run_cases

    mode = "quick" if quick else "full"
    base = apply_model(dict(QUICK) if quick else {}, model)
    r = run_cases(["T-1", "T-2", "T-3", "T-4"], d, base, progress=progress,
                  seeds=CUT_SEEDS[mode], workers=workers or CUT_WORKERS[mode],
                  checkpoint_every=checkpoint_every or CUT_CHECKPOINT_EVERY[mode], executor=executor)
    rep = r["representative"]  # the rock nearest each case's median severity
    return r | {"figures": [f"T-1/seed-{rep['T-1']}/fig13_rock.png", f"T-4/seed-{rep['T-4']}/fig14_signals.png",
                            "fig15_velocity.png", "fig16_mse_depth.png"]}


def _stage_field(d: Path, quick: bool, out: Path) -> dict:
    from .. import field as fd

    rows = fd.reference_table()
    fd.write_field(rows, d, None)
    red = [fd.reductions(rows, "composite-impactor", "conventional"), fd.reductions(rows, "composite-impactor", "turbine")]
    models = {}
    for st, model in CUT_STAGES.items():
        cases = out / st / "cases.json"
        if not cases.exists():
            continue
        # The seed means of the ensemble, and the per-rock changes with intervals.
        saved = json.loads(cases.read_text())
        table = {r["case"]: r for r in saved["table"]}
        cmp = fd.compare(rows, "composite-impactor", "conventional", table["T-1"], table["T-4"]) \
            if "T-1" in table and "T-4" in table else None
        models[model] = {"compare": cmp, "impact_vs_static": saved.get("impact_vs_static", {})}
    paper = models.get("paper", {})
    return {"sections": rows, "reductions": red, "compare": paper.get("compare"),
            "impact_vs_static": paper.get("impact_vs_static", {}), "models": models, "figures": ["field.png"]}


def compute_seconds(out: str | Path, mode: str) -> dict:
    """The compute a run folder holds, summed as a run spread over several
    invocations (and machines) needs it: each finished cut's own
    ``wall_seconds`` (a resumed cut's includes the part before its resume)
    and the ``stage_seconds`` of each finished stage of ``mode`` but the
    cutting stage's, which would count again the cuts it ran (and only those
    of its last invocation). Seconds; ``total_seconds`` is the sum."""
    out = Path(out)
    walls = [json.loads(p.read_text())["wall_seconds"] for st in CUT_STAGES
             for p in sorted((out / st).glob("T-*/seed-*/summary.json"))]
    stages = {}
    for st in STAGES:
        marker = out / st / "stage.json"
        if st not in CUT_STAGES and marker.exists():
            saved = json.loads(marker.read_text())
            if saved.get("mode") == mode:
                stages[st] = float(saved["result"].get("stage_seconds", 0.0))
    return {"cuts": len(walls), "cut_wall_seconds": float(sum(walls)), "stage_seconds": stages,
            "total_seconds": float(sum(walls) + sum(stages.values()))}


def _img(path: Path, caption: str | None = None, out: Path | None = None) -> str:
    """A figure of the report: inlined as base64, or (``out`` given) linked by
    its path relative to the report's folder ``out``."""
    caption = caption or path.name
    if not path.exists():
        return f"<p><em>missing figure {html.escape(caption)}</em></p>"
    if out is not None:
        src = html.escape(path.relative_to(out).as_posix())
    else:
        src = "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()
    return f'<figure><img src="{src}" style="max-width:100%"><figcaption>{html.escape(caption)}</figcaption></figure>'


def _side_by_side(verdicts: list[dict]) -> str:
    """The claims judged on both models, a row each: every model's verdict
    and numbers side by side ("" when no claim has two models)."""
    models = list(CUT_STAGES.values())
    by: dict[str, dict[str, dict]] = {}
    for v in verdicts:
        if v.get("model") in models:
            by.setdefault(v["claim"], {})[v["model"]] = v
    if not any(len(m) > 1 for m in by.values()):
        return ""
    rows = ["<h2>Each claim on both models</h2><table><tr><th>claim</th>"
            + "".join(f"<th>{html.escape(m)} model</th>" for m in models) + "</tr>"]
    for claim, got in by.items():
        cells = "".join(f"<td class='{got[m]['verdict'].replace(' ', '-')}'><b>{html.escape(got[m]['verdict'])}</b><br>"
                        f"{html.escape(got[m]['ours'])}</td>" if m in got else "<td>–</td>" for m in models)
        rows.append(f"<tr><td>{html.escape(claim)}</td>{cells}</tr>")
    return "".join(rows) + "</table>"


def _report(out: Path, res: dict, verdicts: list[dict], quick: bool, inline: bool = True) -> None:
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>pebbledem: reproduction of Zhang et al. 2023</title>",
             "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px;font-size:13px}"
             ".reproduced{background:#dfd}.partly,.inconclusive{background:#ffd}.not,.contradicted{background:#fdd}.too-few-rocks{background:#eee}</style></head><body>",
             f"<h1>pebbledem reproduction of Zhang et al., Processes 2023, 11, 671</h1><p>Mode: {'quick (reduced sizes, see docs/paper.md)' if quick else 'full (paper resolution)'}.</p>"]
    comp = res.get("compute")
    if comp:
        st = ", ".join(f"{k} {v:.0f} s" for k, v in comp["stage_seconds"].items())
        parts.append(f"<p>Compute: {comp['total_seconds'] / 3600:.2f} h in all: {comp['cuts']} cuts "
                     f"{comp['cut_wall_seconds'] / 3600:.2f} h (each cut's own wall time, a resumed cut's "
                     f"before its resume included){', ' + st if st else ''}.</p>")
    parts.append(_side_by_side(verdicts))
    parts.append("<h2>Verdicts</h2><table><tr><th>claim</th><th>model</th><th>paper</th><th>ours</th><th>verdict</th><th>reason</th></tr>")
    for v in verdicts:
        parts.append(f"<tr class='{v['verdict'].replace(' ', '-')}'><td>{html.escape(v['claim'])}</td><td>{html.escape(v.get('model', ''))}</td>"
                     f"<td>{html.escape(v['paper'])}</td><td>{html.escape(v['ours'])}</td>"
                     f"<td>{v['verdict']}</td><td>{html.escape(v['reason'])}</td></tr>")
    parts.append("</table>")
    titles = {"samples": "Samples (Fig. 7)", "ucs": "UCS against Table 1", "study": "Gravel-content study (Fig. 8, 9)",
              "cutting": "PDC cutting T-1 … T-4 (Fig. 13–16), the paper's model",
              "on-bottom": "PDC cutting T-1 … T-4, the on-bottom model", "field": "Field test (Table 6, Fig. 19)"}
    for st in STAGES:
        if st not in res:
            continue
        parts.append(f"<h2>{titles[st]}</h2>")
        if st == "ucs":
            parts.append("<table><tr><th>material</th><th>UCS (MPa)</th><th>E (GPa)</th><th>ν</th><th>Table 1</th></tr>")
            for r in res[st]["rows"]:
                t = r["table1"]
                parts.append(f"<tr><td>{r['material']}</td><td>{r['ucs_pa'] / 1e6:.2f}</td><td>{r['youngs_modulus_pa'] / 1e9:.2f}</td><td>{r['poisson_ratio']:.3f}</td>"
                             f"<td>{t['ucs_pa'] / 1e6:.2f} / {t['youngs_modulus_pa'] / 1e9:.2f} / {t['poisson_ratio']}</td></tr>")
            parts.append("</table>")
        if st in CUT_STAGES:
            # (key, heading, factor to the shown unit)
            cols = [("stick_fraction_cutter", "stick fraction", 1), ("stick_slip_severity", "severity", 1),
                    ("vcx_std", "σ v_cx (m/s)", 1), ("vcy_std", "σ v_cy (m/s)", 1), ("thrust_std", "σ thrust (kN)", 1e-3),
                    ("mse_pa", "MSE (MPa)", 1e-6), ("mean_depth_m", "depth (mm)", 1e3),
                    ("contact_fraction", "cutter on the rock (share of records)", 1)]
            seeds = res[st].get("seeds", [])
            model = res[st].get("model", CUT_STAGES[st])  # a stage run before the models were named ran the paper's
            parts.append(f"<p>Model: {html.escape(model)} (docs/cutting.md, \"The two models\"). Mean ± standard "
                         f"deviation over {len(seeds)} rocks (seeds {', '.join(map(str, seeds))}).</p>")
            parts.append("<table><tr><th>case</th>" + "".join(f"<th>{html.escape(h)}</th>" for _, h, _ in cols) + "</tr>")
            for r in res[st]["table"]:
                cells = []
                for k, _, f in cols:
                    m, sd = r.get(k), r.get(f"{k}_seed_std")
                    cells.append("–" if m is None else f"{m * f:.3g}" + ("" if sd is None else f" ± {sd * f:.2g}"))
                parts.append(f"<tr><td>{r['case']}</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
            parts.append("</table>")
            rep = res[st].get("representative")
            if rep:
                parts.append("<p>Figures 13 and 14 are of a representative rock, the one nearest its case's median "
                             "severity: " + ", ".join(f"{c} rock {s}" for c, s in sorted(rep.items())) + ".</p>")
        for f in res[st].get("figures", []):
            parts.append(_img(out / st / f, f, None if inline else out))  # the relative path names the case and rock
    parts.append("</body></html>")
    (out / "report.html").write_text("\n".join(parts), encoding="utf-8")


def render_report(out: str | Path, inline: bool = True) -> Path:
    """Writes ``out/report.html`` again from a finished run folder: its
    stages' ``stage.json`` and its ``paper.json`` (verdicts, compute), no
    run. ``inline=False`` links the figures by their paths in ``out`` instead
    of inlining them (a report of a few kilobytes beside its figures, as the
    banked full-size run keeps it). Returns the report's path."""
    out = Path(out)
    summary_path = out / "paper.json"
    if not summary_path.exists():
        raise InputError(f"{summary_path} does not exist: not a finished `pebbledem paper` run folder")
    summary = json.loads(summary_path.read_text())
    mode = summary["mode"]
    res: dict = {}
    for st in STAGES:
        marker = out / st / "stage.json"
        if marker.exists() and json.loads(marker.read_text()).get("mode") == mode:
            res[st] = json.loads(marker.read_text())["result"]
    _report(out, res | {"compute": summary["compute"]}, summary["verdicts"], mode == "quick", inline)
    return out / "report.html"


def run_paper(out: str | Path, quick: bool = True, progress: bool = True, stages: list[str] | None = None,
              cut_workers: int | None = None, checkpoint_every: float | None = None, executor=None) -> dict:
    """Runs (or completes) every stage into ``out`` and writes the report.
    ``cut_workers``: cuts at a time (default :data:`CUT_WORKERS` of the mode;
    results do not depend on it). ``checkpoint_every``: wall seconds between
    checkpoints of each cut in progress, from which a rerun resumes it
    (default :data:`CUT_CHECKPOINT_EVERY` of the mode). ``executor``: the
    gravel study's UCS tests and the cuts run there instead (a
    :class:`~pebbledem.cluster.ClusterExecutor`: on a Dask cluster, no disk
    shared); the other stages run here."""
    from .._pool import check_workers
    from ..cutting.cases import check_checkpoint_every

    check_checkpoint_every(checkpoint_every)  # before any stage runs
    if cut_workers is not None:
        check_workers("cut_workers", cut_workers)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    mode = "quick" if quick else "full"
    res: dict = {}
    todo = stages or STAGES
    bar = Progress(len(todo), f"paper ({mode})", enabled=progress)
    for k, st in enumerate(todo):
        d = out / st
        d.mkdir(parents=True, exist_ok=True)
        marker = d / "stage.json"
        if marker.exists():
            prev = json.loads(marker.read_text())
            if prev.get("mode") == mode:
                res[st] = prev["result"]
                bar.update(k + 1, f"{st}: reused")
                continue
        bar.update(k, f"{st} ...")
        ts = time.perf_counter()
        if st == "field":
            r = _stage_field(d, quick, out)
        elif st in CUT_STAGES:
            r = _stage_cutting(d, quick, progress, cut_workers, checkpoint_every, executor, CUT_STAGES[st])
        elif st == "study":
            r = _stage_study(d, quick, progress, executor)
        else:
            # Each stage shows its own progress bar under the overall one.
            r = {"samples": _stage_samples, "ucs": _stage_ucs}[st](d, quick, progress)
        r["stage_seconds"] = time.perf_counter() - ts
        write_json(marker, {"mode": mode, "result": r})
        res[st] = r
        bar.update(k + 1, f"{st}: {r['stage_seconds']:.0f} s")
    bar.close()
    verdicts = claims.verdicts(res)
    compute = compute_seconds(out, mode)
    _report(out, res | {"compute": compute}, verdicts, quick)
    # wall_seconds: this invocation; compute: the run's, over every invocation.
    summary = {"mode": mode, "verdicts": verdicts, "wall_seconds": time.perf_counter() - t0, "compute": compute,
               "report": str(out / "report.html")}
    write_json(out / "paper.json", summary)
    return summary
