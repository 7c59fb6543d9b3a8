"""Files of a field reduction: sections.csv, sections.json and field.png."""

from __future__ import annotations

from pathlib import Path

from .figures import plot_log
from .log import Log


def write_field(rows: list[dict], out: str | Path, log: Log | None = None, extra: dict | None = None, roll: dict | None = None) -> dict:
    """Writes ``sections.csv``, ``sections.json``, ``field.png`` and, with
    rolling statistics, ``rolling.csv`` into ``out``. Everything is computed
    before this is called, so a failed reduction writes nothing."""
    from ..io import write_csv, write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sections.csv", rows)
    doc = {"sections": rows} | (extra or {})
    if log is not None:
        doc["log"] = {"source": log.source, "index": log.index, "las_section": log.section or None, "rows": int(len(log.depth)),
                      "mnemonics": log.mnemonics, "units_in": log.units_in, "warnings": log.warnings}
    if roll is not None:
        keys = list(roll)
        write_csv(out / "rolling.csv", [{k: float(roll[k][i]) for k in keys} for i in range(len(roll["depth_m"]))])
        doc["rolling"] = {"file": "rolling.csv", "window_m": float(roll["window_m"][0]) if len(roll["window_m"]) else None,
                          "columns": keys}
    write_json(out / "sections.json", doc)
    plot_log(log, rows, out / "field.png", title=(log.source if log else "Table 6 (reference, section means)"), roll=roll)
    return doc
