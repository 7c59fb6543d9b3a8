"""Field drilling logs: read LAS/CSV, split into sections, reduce to statistics
(SPEC 9, paper section 5, Table 6, Fig. 19).

Curves are found by mnemonic through a case-insensitive alias table that the
user can extend; units are read from the file and converted to SI once, here
(depth m, WOB N, ROP m/s, torque N·m, rotary speed rad/s, hookload N). Null
values (−999.25 and the file's own NULL) become missing; rows are checked for
depth order. Reports use drilling units (kN, m/h, kN·m, rpm).

Statistics per section (rows with ``top ≤ depth < base``; the last section
includes its base): sample count, length, mean / standard deviation
(sample, ddof = 1) / coefficient of variation of WOB, mean ROP (and torque,
RPM, hookload when present), ROP enhancement against a baseline section, and
the drilling hours implied by length / mean ROP. A statistic with no valid
sample is an error naming the section and the curve, never a NaN.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._core import InputError
from .io import read_toml

__all__ = [
    "ALIASES", "UNITS", "Log", "Section", "read_log", "read_las", "read_csv", "load_sections", "parse_section",
    "reduce_sections", "TABLE6", "reference_table", "reductions", "plot_log",
]

#: canonical curve -> mnemonics (upper case) recognised for it.
ALIASES: dict[str, list[str]] = {
    "depth": ["DEPT", "DEPTH", "MD", "DMEA", "DBTM", "BITDEPTH", "BIT_DEPTH", "TDEP", "HDTH"],
    "wob": ["WOB", "SWOB", "WOBA", "WOB_AVG", "WOBAVG", "BWOB", "WOB_A", "DWOB", "WOBX"],
    "rop": ["ROP", "ROPA", "ROP5", "ROPI", "ROP_AVG", "ROPAVG", "ROP_I", "ROP_A"],
    "torque": ["TQ", "TQA", "TORQUE", "STOR", "TOR", "TRQ", "TORQUE_AVG", "TQX"],
    "rpm": ["RPM", "SRPM", "RPMA", "RPMB", "TRPM", "RPM_AVG", "ROTARY_RPM"],
    "hookload": ["HKLD", "HKL", "HKLA", "HOOKLOAD", "HKLX", "HOOK_LOAD"],
}

_G = 9.80665
#: canonical curve -> unit (normalised: lower case, no spaces) -> factor to SI.
UNITS: dict[str, dict[str, float]] = {
    "depth": {"m": 1.0, "meter": 1.0, "metre": 1.0, "meters": 1.0, "ft": 0.3048, "f": 0.3048, "feet": 0.3048, "foot": 0.3048},
    "wob": {
        "n": 1.0, "kn": 1e3, "dan": 10.0, "lbf": 4.4482216152605, "klbf": 4448.2216152605, "klb": 4448.2216152605,
        "kip": 4448.2216152605, "1000lbf": 4448.2216152605, "kkgf": 1e3 * _G, "tf": 1e3 * _G, "t": 1e3 * _G,
        "tonne": 1e3 * _G, "ton": 1e3 * _G, "kgf": _G,
    },
    "rop": {
        "m/h": 1 / 3600, "m/hr": 1 / 3600, "mph": 1 / 3600, "m/min": 1 / 60, "m/s": 1.0, "ft/h": 0.3048 / 3600,
        "ft/hr": 0.3048 / 3600, "fph": 0.3048 / 3600, "ft/min": 0.3048 / 60,
    },
    "torque": {
        "n.m": 1.0, "nm": 1.0, "n*m": 1.0, "kn.m": 1e3, "knm": 1e3, "kn*m": 1e3, "ft.lbf": 1.3558179483314,
        "ftlbf": 1.3558179483314, "lbf.ft": 1.3558179483314, "kft.lbf": 1355.8179483314, "kftlbf": 1355.8179483314,
        "klbf.ft": 1355.8179483314, "kgf.m": _G,
    },
    "rpm": {"rpm": 2 * math.pi / 60, "1/min": 2 * math.pi / 60, "c/min": 2 * math.pi / 60, "rev/min": 2 * math.pi / 60, "rad/s": 1.0},
}
UNITS["hookload"] = UNITS["wob"]
#: SI -> report unit factor and name.
REPORT = {"depth": (1.0, "m"), "wob": (1e-3, "kN"), "rop": (3600.0, "m/h"), "torque": (1e-3, "kN.m"), "rpm": (60 / (2 * math.pi), "rpm"), "hookload": (1e-3, "kN")}
LAS_NULL = -999.25


def _norm_unit(u: str) -> str:
    return re.sub(r"\s+", "", (u or "").strip().lower())


@dataclass
class Log:
    """A drilling log in SI: ``curves[name]`` arrays aligned with ``depth``."""

    depth: np.ndarray
    curves: dict[str, np.ndarray]
    source: str
    units_in: dict[str, str] = field(default_factory=dict)
    mnemonics: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


@dataclass
class Section:
    """A depth interval (m) drilled with one method."""

    name: str
    top: float
    base: float
    method: str = ""


def _find(names: list[str], aliases: dict[str, list[str]]) -> dict[str, int]:
    upper = [n.strip().upper() for n in names]
    found = {}
    for canon, alts in aliases.items():
        for a in alts:
            if a.upper() in upper:
                found[canon] = upper.index(a.upper())
                break
    return found


def _merge_aliases(extra: dict[str, list[str]] | None) -> dict[str, list[str]]:
    al = {k: list(v) for k, v in ALIASES.items()}
    for k, v in (extra or {}).items():
        if k not in al:
            raise InputError(f"alias for unknown curve `{k}`; curves are {sorted(al)}")
        al[k] = [m.upper() for m in v] + al[k]
    return al


def _to_si(canon: str, values: np.ndarray, unit: str, source: str, mnemonic: str) -> np.ndarray:
    u = _norm_unit(unit)
    table = UNITS[canon]
    if u not in table:
        raise InputError(
            f"{source}: curve `{mnemonic}` ({canon}) has unit {unit!r}, which pebbledem cannot convert; "
            f"known units: {sorted(table)}"
        )
    return values * table[u]


def _assemble(names, units, data: np.ndarray, source: str, null: float | None, aliases, required) -> Log:
    al = _merge_aliases(aliases)
    idx = _find(names, al)
    for need in ("depth", *required):
        if need not in idx:
            raise InputError(f"{source}: no {need} curve; looked for mnemonics {al[need]} (extend with --alias {need}=NAME)")
    data = np.array(data, dtype=float)
    for nv in {LAS_NULL, null} - {None}:
        data[np.isclose(data, nv, rtol=0, atol=1e-9)] = np.nan
    d_col = data[:, idx["depth"]]
    warnings: list[str] = []
    bad_depth = ~np.isfinite(d_col)
    if bad_depth.any():
        first = int(np.flatnonzero(bad_depth)[0])
        warnings.append(f"{int(bad_depth.sum())} rows without depth dropped (first: data row {first + 1})")
        data = data[~bad_depth]
    if len(data) == 0:
        raise InputError(f"{source}: no data rows with a depth")
    log = Log(np.zeros(0), {}, source, warnings=warnings)
    for canon, k in idx.items():
        log.units_in[canon] = units[k]
        log.mnemonics[canon] = names[k]
        v = _to_si(canon, data[:, k], units[k], source, names[k])
        if canon == "depth":
            log.depth = v
        else:
            log.curves[canon] = v
    d = log.depth
    step = np.diff(d)
    if len(d) > 1 and (step < 0).all():
        order = np.arange(len(d))[::-1]
    elif (step < 0).any():
        first = int(np.flatnonzero(step < 0)[0]) + 1
        warnings.append(f"depths not in order (first at data row {first + 1}): rows sorted by depth")
        order = np.argsort(d, kind="stable")
    else:
        order = None
    if order is not None:
        log.depth = d[order]
        log.curves = {k: v[order] for k, v in log.curves.items()}
    dup = np.flatnonzero(np.diff(log.depth) == 0)
    if len(dup):
        warnings.append(f"{len(dup)} repeated depths (first {log.depth[dup[0]]:.3f} m); every row is kept")
    return log


def read_las(path: str | Path, aliases: dict[str, list[str]] | None = None, required=("wob", "rop")) -> Log:
    """Reads a LAS 2.0 (or LAS 3.0, as far as lasio reads it) file."""
    import lasio

    path = Path(path)
    try:
        las = lasio.read(str(path), ignore_header_errors=False)
    except FileNotFoundError:
        raise InputError(f"log file {path} does not exist") from None
    except Exception as e:  # lasio raises many kinds on bad files
        raise InputError(f"{path}: not a readable LAS file ({type(e).__name__}: {e})") from None
    names, units, cols, skipped = [], [], [], []
    for c in las.curves:
        try:
            cols.append(np.asarray(c.data, dtype=float))
        except (ValueError, TypeError):
            skipped.append(c.mnemonic)  # text curves (lithology, ...) are not drilling data
            continue
        names.append(c.mnemonic)
        units.append(c.unit)
    if not names:
        raise InputError(f"{path}: the LAS file has no numeric curves")
    data = np.column_stack(cols)
    null = None
    if "NULL" in las.well:
        try:
            null = float(las.well["NULL"].value)
        except (TypeError, ValueError):
            null = None
    log = _assemble(names, units, data, str(path), null, aliases, required)
    if skipped:
        log.warnings.append(f"non-numeric curves skipped: {skipped}")
    return log


_HEADER = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*([^\]\)]*)\s*[\]\)])?\s*$")


def read_csv(path: str | Path, aliases: dict[str, list[str]] | None = None, required=("wob", "rop"), units: dict[str, str] | None = None) -> Log:
    """Reads a CSV log: a header of mnemonics, each optionally with its unit as
    ``WOB (kN)`` or ``WOB [kN]``; or a second header row of units; or units
    given by ``units`` (mnemonic -> unit)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"log file {path} does not exist") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a UTF-8 text file") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 2:
        raise InputError(f"{path}: needs a header row and at least one data row")
    head = list(csv.reader(lines[:2]))
    names, uns = [], []
    for h in head[0]:
        m = _HEADER.match(h)
        names.append(m.group(1).strip() if m else h.strip())
        uns.append((m.group(2) or "").strip() if m else "")
    start = 1

    def numeric(cell: str) -> bool:
        try:
            float(cell)
            return True
        except ValueError:
            return cell.strip() == ""

    if not all(numeric(c) for c in head[1]):
        uns = [c.strip() for c in head[1]]
        start = 2
    for k, n in enumerate(names):
        if units and n in units:
            uns[k] = units[n]
    data = None
    body = lines[start:]
    try:
        # Fast path (C parser); anything odd falls back to the checking loop below.
        data = np.loadtxt(body, delimiter=",", ndmin=2, dtype=float)
        if data.shape[1] != len(names):
            data = None
    except ValueError:
        data = None
    if data is None:
        data = np.full((len(body), len(names)), np.nan)
        for r, row in enumerate(csv.reader(body)):
            if len(row) != len(names):
                raise InputError(f"{path}: data row {r + 1} has {len(row)} fields, the header {len(names)}")
            for c, cell in enumerate(row):
                cell = cell.strip()
                if cell == "":
                    continue
                try:
                    data[r, c] = float(cell)
                except ValueError:
                    raise InputError(f"{path}: data row {r + 1}, column `{names[c]}`: {cell!r} is not a number") from None
    return _assemble(names, uns, data, str(path), None, aliases, required)


def read_log(path: str | Path, **kw) -> Log:
    """LAS or CSV by extension."""
    p = Path(path)
    if p.suffix.lower() in (".las", ".las3"):
        return read_las(p, **{k: v for k, v in kw.items() if k != "units"})
    if p.suffix.lower() in (".csv", ".txt"):
        return read_csv(p, **kw)
    raise InputError(f"log file {p}: unknown type {p.suffix!r}; use .las or .csv")


def parse_section(text: str) -> Section:
    """``NAME:TOP:BASE[:METHOD]`` (metres)."""
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise InputError(f"section {text!r}: expected NAME:TOP:BASE[:METHOD] (metres)")
    try:
        return Section(parts[0], float(parts[1]), float(parts[2]), parts[3] if len(parts) == 4 else "")
    except ValueError:
        raise InputError(f"section {text!r}: TOP and BASE must be numbers (metres)") from None


def load_sections(path: str | Path) -> list[Section]:
    """Sections from TOML (``[[section]]`` with name, top, base, method and an
    optional top-level ``depth_unit = "m" | "ft"``) or CSV (name, top, base, method)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"sections file {p} does not exist")
    if p.suffix.lower() == ".toml":
        d = read_toml(p, "sections file")
        f = UNITS["depth"].get(_norm_unit(d.get("depth_unit", "m")))
        if f is None:
            raise InputError(f"{p}: depth_unit {d.get('depth_unit')!r} unknown; use m or ft")
        out = []
        for k, s in enumerate(d.get("section", [])):
            try:
                out.append(Section(str(s["name"]), float(s["top"]) * f, float(s["base"]) * f, str(s.get("method", ""))))
            except (KeyError, TypeError, ValueError):
                raise InputError(f"{p}: section {k + 1} needs name, top and base (numbers)") from None
    else:
        out = []
        with p.open(newline="", encoding="utf-8") as fh:
            for k, row in enumerate(csv.DictReader(fh)):
                try:
                    top = row.get("top_m", row.get("top"))
                    base = row.get("base_m", row.get("base"))
                    out.append(Section(row["name"], float(top), float(base), row.get("method", "") or ""))
                except (KeyError, TypeError, ValueError):
                    raise InputError(f"{p}: row {k + 1} needs name, top_m and base_m (numbers)") from None
    if not out:
        raise InputError(f"{p}: no sections")
    return out


def _check_sections(sections: list[Section], log: Log) -> None:
    names = [s.name for s in sections]
    if len(set(names)) != len(names):
        raise InputError(f"section names repeat: {names}")
    lo, hi = float(log.depth.min()), float(log.depth.max())
    # A section may reach one sample spacing past the first or last row.
    tol = float(np.median(np.diff(log.depth))) if len(log.depth) > 1 else 0.0
    tol = max(1.01 * tol, 1e-6)
    for s in sections:
        if not (math.isfinite(s.top) and math.isfinite(s.base) and s.base > s.top):
            raise InputError(f"section `{s.name}`: base {s.base} m must be below top {s.top} m")
        if s.top < lo - tol or s.base > hi + tol:
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m) lies outside the log's depths {lo}–{hi} m")
    srt = sorted(sections, key=lambda s: s.top)
    for a, b in zip(srt, srt[1:]):
        if b.top < a.base - 1e-9:
            raise InputError(f"sections `{a.name}` ({a.top}–{a.base} m) and `{b.name}` ({b.top}–{b.base} m) overlap")


def _stats(values: np.ndarray, section: str, curve: str) -> tuple[int, float, float]:
    ok = np.isfinite(values)
    n = int(ok.sum())
    if n == 0:
        raise InputError(f"section `{section}`: no valid {curve} sample")
    v = values[ok]
    return n, float(v.mean()), float(v.std(ddof=1)) if n > 1 else 0.0


def reduce_sections(log: Log, sections: list[Section], baseline: str | None = None) -> list[dict]:
    """Per-section statistics (see module doc), in drilling units."""
    _check_sections(sections, log)
    if baseline is not None and baseline not in [s.name for s in sections]:
        raise InputError(f"baseline `{baseline}` is not a section; sections are {[s.name for s in sections]}")
    last_base = max(s.base for s in sections)
    rows = []
    for s in sections:
        m = (log.depth >= s.top) & ((log.depth < s.base) | ((s.base == last_base) & (log.depth <= s.base)))
        if not m.any():
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m) holds no log row")
        n_w, wm, ws = _stats(log.curves["wob"][m], s.name, "WOB")
        n_r, rm, rs = _stats(log.curves["rop"][m], s.name, "ROP")
        if rm <= 0:
            raise InputError(f"section `{s.name}`: mean ROP {rm * 3600:.3g} m/h is not positive")
        kw, kr = REPORT["wob"][0], REPORT["rop"][0]
        row = {
            "name": s.name,
            "method": s.method,
            "top_m": s.top,
            "base_m": s.base,
            "length_m": s.base - s.top,
            "samples": int(m.sum()),
            "samples_wob": n_w,
            "samples_rop": n_r,
            "wob_mean_kn": wm * kw,
            "wob_std_kn": ws * kw,
            "wob_cv": ws / wm if wm != 0 else float("inf"),
            "rop_mean_m_per_h": rm * kr,
            "rop_std_m_per_h": rs * kr,
            "drilling_hours": (s.base - s.top) / rm / 3600,
        }
        for extra in ("torque", "rpm", "hookload"):
            if extra in log.curves and np.isfinite(log.curves[extra][m]).any():
                _, em, es = _stats(log.curves[extra][m], s.name, extra)
                f, unit = REPORT[extra]
                key = {"kN.m": "kn_m", "rpm": "rpm", "kN": "kn"}[unit]
                row[f"{extra}_mean_{key}"] = em * f
                row[f"{extra}_std_{key}"] = es * f
        rows.append(row)
    _enhance(rows, baseline)
    return rows


def _enhance(rows: list[dict], baseline: str | None) -> None:
    base = next((r for r in rows if r["name"] == baseline), rows[0])
    for r in rows:
        r["rop_enhancement_pct"] = 100.0 * (r["rop_mean_m_per_h"] / base["rop_mean_m_per_h"] - 1.0)
        r["wob_mean_change_pct"] = 100.0 * (r["wob_mean_kn"] / base["wob_mean_kn"] - 1.0)
        r["wob_std_change_pct"] = 100.0 * (r["wob_std_kn"] / base["wob_std_kn"] - 1.0) if base["wob_std_kn"] else float("nan")
        r["baseline"] = base["name"]


#: Paper Table 6 (Well T1), summary values as published: these are not a log.
TABLE6 = [
    {"name": "conventional", "method": "conventional double-stabiliser BHA", "top_m": 2612.0, "base_m": 2850.0,
     "wob_mean_kn": 115.27, "wob_std_kn": 22.97, "rop_mean_m_per_h": 1.77},
    {"name": "turbine", "method": "turbine drill", "top_m": 2850.0, "base_m": 3207.0,
     "wob_mean_kn": 49.95, "wob_std_kn": 11.21, "rop_mean_m_per_h": 2.25},
    {"name": "composite-impactor", "method": "composite impactor", "top_m": 3207.0, "base_m": 3569.0,
     "wob_mean_kn": 49.42, "wob_std_kn": 9.81, "rop_mean_m_per_h": 3.51},
]


def reference_table(baseline: str = "conventional") -> list[dict]:
    """Table 6 as section rows, with every derived quantity computed (not typed in)."""
    rows = []
    for r in TABLE6:
        row = dict(r)
        row["source"] = "Zhang et al. 2023, Table 6 (published summary values, not a log)"
        row["length_m"] = row["base_m"] - row["top_m"]
        row["wob_cv"] = row["wob_std_kn"] / row["wob_mean_kn"]
        row["drilling_hours"] = row["length_m"] / row["rop_mean_m_per_h"]
        row["samples"] = None
        rows.append(row)
    if baseline not in [r["name"] for r in rows]:
        raise InputError(f"baseline `{baseline}` is not a Table 6 section: {[r['name'] for r in rows]}")
    _enhance(rows, baseline)
    return rows


def reductions(rows: list[dict], test: str, against: str) -> dict:
    """Changes of section ``test`` against ``against`` (percent)."""
    by = {r["name"]: r for r in rows}
    for n in (test, against):
        if n not in by:
            raise InputError(f"section `{n}` not found; sections are {sorted(by)}")
    a, b = by[test], by[against]
    return {
        "test": test,
        "against": against,
        "wob_mean_pct": 100 * (a["wob_mean_kn"] / b["wob_mean_kn"] - 1),
        "wob_std_pct": 100 * (a["wob_std_kn"] / b["wob_std_kn"] - 1),
        "wob_cv_pct": 100 * (a["wob_cv"] / b["wob_cv"] - 1),
        "rop_mean_pct": 100 * (a["rop_mean_m_per_h"] / b["rop_mean_m_per_h"] - 1),
    }


def plot_log(log: Log | None, rows: list[dict], path: str | Path, title: str = "") -> None:
    """WOB and ROP against depth with sections shaded (paper Fig. 19). Without
    a log, the section means are drawn as steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save


    fig, axes = plt.subplots(1, 2, figsize=(7, 6), sharey=True, dpi=150)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (key, mean_key, label) in zip(axes, [("wob", "wob_mean_kn", "WOB (kN)"), ("rop", "rop_mean_m_per_h", "ROP (m/h)")]):
        if log is not None:
            f = REPORT[key][0]
            ax.plot(log.curves[key] * f, log.depth, linewidth=0.5, color="0.3")
        for k, r in enumerate(rows):
            ax.axhspan(r["top_m"], r["base_m"], color=colours[k % len(colours)], alpha=0.15)
            ax.plot([r[mean_key]] * 2, [r["top_m"], r["base_m"]], color=colours[k % len(colours)], linewidth=2, label=r["name"])
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("depth (m)")
    axes[0].invert_yaxis()
    axes[1].legend(fontsize=7, loc="lower right")
    fig.suptitle(title or "drilling sections", fontsize=10)
    fig.tight_layout()
    save(fig, path)


def write_field(rows: list[dict], out: str | Path, log: Log | None = None, extra: dict | None = None) -> dict:
    """Writes ``sections.csv``, ``sections.json`` and ``field.png`` into ``out``."""
    from .io import write_csv, write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sections.csv", rows)
    doc = {"sections": rows} | (extra or {})
    if log is not None:
        doc["log"] = {"source": log.source, "rows": int(len(log.depth)), "mnemonics": log.mnemonics, "units_in": log.units_in, "warnings": log.warnings}
    write_json(out / "sections.json", doc)
    plot_log(log, rows, out / "field.png", title=(log.source if log else "Table 6 (reference, section means)"))
    return doc


def compare(field_rows: list[dict], test: str, against: str, static: dict, impact: dict) -> list[dict]:
    """One table: the field's reductions (``test`` against ``against``) beside
    the simulated ones (cutting summary ``impact`` against ``static``)."""
    red = reductions(field_rows, test, against)

    def pct(key: str) -> float | None:
        a, b = impact.get(key), static.get(key)
        if a is None or b is None or b == 0:
            return None
        return 100.0 * (a / b - 1.0)

    rows = [
        {"quantity": "mean WOB / mean thrust", "field_pct": red["wob_mean_pct"], "simulated_pct": pct("thrust_mean"), "simulated_key": "thrust_mean"},
        {"quantity": "std WOB / std thrust", "field_pct": red["wob_std_pct"], "simulated_pct": pct("thrust_std"), "simulated_key": "thrust_std"},
        {"quantity": "CV of WOB / CV of thrust", "field_pct": red["wob_cv_pct"],
         "simulated_pct": (100 * ((impact["thrust_std"] / impact["thrust_mean"]) / (static["thrust_std"] / static["thrust_mean"]) - 1)
                           if all(k in d for d in (impact, static) for k in ("thrust_std", "thrust_mean")) else None),
         "simulated_key": "thrust_std/thrust_mean"},
        {"quantity": "std of cutter velocity v_cx", "field_pct": None, "simulated_pct": pct("vcx_std"), "simulated_key": "vcx_std"},
        {"quantity": "stick-slip severity", "field_pct": None, "simulated_pct": pct("stick_slip_severity"), "simulated_key": "stick_slip_severity"},
        {"quantity": "MSE", "field_pct": None, "simulated_pct": pct("mse_pa"), "simulated_key": "mse_pa"},
        {"quantity": "ROP / mean depth of cut", "field_pct": red["rop_mean_pct"], "simulated_pct": pct("mean_depth_m"), "simulated_key": "mean_depth_m"},
    ]
    for r in rows:
        r["field"] = f"{test} vs {against}"
        r["simulation"] = "impact case vs static case"
    return rows
