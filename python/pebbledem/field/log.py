"""Reading drilling logs (LAS via lasio, CSV): curves found by mnemonic through
an alias table the user can extend, units converted to SI once, nulls and
depth order checked."""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._core import InputError

__all__ = ["ALIASES", "UNITS", "REPORT", "LAS_NULL", "Log", "read_log", "read_las", "read_csv"]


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


#: SI -> report unit factor and name.
REPORT = {"depth": (1.0, "m"), "wob": (1e-3, "kN"), "rop": (3600.0, "m/h"), "torque": (1e-3, "kN.m"), "rpm": (60 / (2 * math.pi), "rpm"), "hookload": (1e-3, "kN")}


LAS_NULL = -999.25


def norm_unit(u: str) -> str:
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
    u = norm_unit(unit)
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
