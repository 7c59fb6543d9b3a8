"""Files of a field reduction: sections.csv, sections.json and field.png."""

from __future__ import annotations

from pathlib import Path

from .figures import plot_log
from .log import Log


def write_field(rows: list[dict], out: str | Path, log: Log | None = None, extra: dict | None = None) -> dict:
    """Writes ``sections.csv``, ``sections.json`` and ``field.png`` into ``out``."""
    from ..io import write_csv, write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sections.csv", rows)
    doc = {"sections": rows} | (extra or {})
    if log is not None:
        doc["log"] = {"source": log.source, "rows": int(len(log.depth)), "mnemonics": log.mnemonics, "units_in": log.units_in, "warnings": log.warnings}
    write_json(out / "sections.json", doc)
    plot_log(log, rows, out / "field.png", title=(log.source if log else "Table 6 (reference, section means)"))
    return doc
