"""Reading drilling logs (LAS via lasio, CSV): curves found by mnemonic through
an alias table the user can extend, units converted to SI once, nulls and
index order checked.

Two kinds of log: *depth-indexed* (one row per depth step: depth, WOB, ROP,
...) and *time-indexed* (one row per time sample: time, bit depth, hole depth,
WOB, ...; the index is time, so rows stay in time order and on-bottom drilling
is decided later from bit depth against hole depth and WOB). LAS 3.0 files may
hold their drilling data in a section of its own (``~Drilling_Data``); lasio
reads its definition, the rows are read here.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._core import InputError

__all__ = ["ALIASES", "UNITS", "REPORT", "LAS_NULL", "INDEXES", "Log", "read_log", "read_las", "read_csv", "las_data_sections"]

#: How a log may be indexed: by depth, by time, or decided from its first column.
INDEXES = ("auto", "depth", "time")


#: canonical curve -> mnemonics (upper case) recognised for it.
ALIASES: dict[str, list[str]] = {
    "depth": ["DEPT", "DEPTH", "MD", "DMEA", "DBTM", "BITDEPTH", "BIT_DEPTH", "TDEP", "HDTH"],
    "wob": ["WOB", "SWOB", "WOBA", "WOB_AVG", "WOBAVG", "BWOB", "WOB_A", "DWOB", "WOBX"],
    "rop": ["ROP", "ROPA", "ROP5", "ROPI", "ROP_AVG", "ROPAVG", "ROP_I", "ROP_A"],
    "torque": ["TQ", "TQA", "TORQUE", "STOR", "TOR", "TRQ", "TORQUE_AVG", "TQX"],
    "rpm": ["RPM", "SRPM", "RPMA", "RPMB", "TRPM", "RPM_AVG", "ROTARY_RPM"],
    "hookload": ["HKLD", "HKL", "HKLA", "HOOKLOAD", "HKLX", "HOOK_LOAD"],
    # Time-indexed logs (WITS-style mnemonics among them: DBTM bit depth, DMEA hole depth).
    "time": ["TIME", "TIM", "ETIM", "ELTIM", "TIME_S", "ETIME", "SECONDS"],
    "bit_depth": ["BDEP", "BITDEP", "BIT_DEPTH", "BITDEPTH", "DBTM", "BDTH", "BDMD"],
    "hole_depth": ["HDEP", "HOLEDEPTH", "HOLE_DEPTH", "DMEA", "HDTH", "HDMD", "TDH"],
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
    "time": {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3, "min": 60.0, "minute": 60.0,
             "minutes": 60.0, "h": 3600.0, "hr": 3600.0, "hrs": 3600.0, "hour": 3600.0, "hours": 3600.0, "d": 86400.0,
             "day": 86400.0, "days": 86400.0},
}


UNITS["hookload"] = UNITS["wob"]
UNITS["bit_depth"] = UNITS["depth"]
UNITS["hole_depth"] = UNITS["depth"]


#: SI -> report unit factor and name.
REPORT = {"depth": (1.0, "m"), "wob": (1e-3, "kN"), "rop": (3600.0, "m/h"), "torque": (1e-3, "kN.m"), "rpm": (60 / (2 * math.pi), "rpm"),
          "hookload": (1e-3, "kN"), "time": (1 / 3600, "h"), "bit_depth": (1.0, "m"), "hole_depth": (1.0, "m")}

#: Curves a log of each index kind must have.
REQUIRED = {"depth": ("depth", "wob", "rop"), "time": ("time", "bit_depth", "hole_depth", "wob")}


LAS_NULL = -999.25


def norm_unit(u: str) -> str:
    return re.sub(r"\s+", "", (u or "").strip().lower())


@dataclass
class Log:
    """A drilling log in SI: ``curves[name]`` arrays aligned with ``depth``.

    A depth-indexed log (``index == "depth"``) is sorted by depth. A
    time-indexed one (``index == "time"``) keeps its rows in time order
    (``time``, s, strictly increasing); its ``depth`` is the hole depth, and
    ``curves`` holds ``bit_depth`` and ``hole_depth`` too."""

    depth: np.ndarray
    curves: dict[str, np.ndarray]
    source: str
    units_in: dict[str, str] = field(default_factory=dict)
    mnemonics: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    index: str = "depth"
    time: np.ndarray | None = None
    section: str = ""  #: the LAS data section read (LAS 3.0), else empty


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


def _factor(canon: str, unit: str) -> float | None:
    """The factor from ``unit`` to SI for a ``canon`` curve, or None if unknown."""
    return UNITS[canon].get(norm_unit(unit))


def _unit_error(canon: str, unit: str, source: str, mnemonic: str) -> InputError:
    return InputError(
        f"{source}: curve `{mnemonic}` ({canon}) has unit {unit!r}, which pebbledem cannot convert; "
        f"known units: {sorted(UNITS[canon])}"
    )


#: Extra curves a depth-indexed / time-indexed log must have by default.
DEFAULT_REQUIRED = {"depth": ("wob", "rop"), "time": ("wob",)}


def _index_kind(names: list[str], al: dict[str, list[str]], index: str, source: str) -> str:
    if index not in INDEXES:
        raise InputError(f"invalid input `index` = {index!r}: one of {list(INDEXES)}")
    if index != "auto":
        return index
    first = names[0].strip().upper() if names else ""
    return "time" if first in {a.upper() for a in al["time"]} else "depth"


def _drop_rows(data: np.ndarray, bad: np.ndarray, what: str, warnings: list[str]) -> np.ndarray:
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        warnings.append(f"{int(bad.sum())} rows without {what} dropped (first: data row {first + 1})")
        data = data[~bad]
    return data


def _assemble(names, units, data: np.ndarray, source: str, null: float | None, aliases, required, index: str = "auto") -> Log:
    al = _merge_aliases(aliases)
    idx = _find(names, al)
    kind = _index_kind(names, al, index, source)
    need = ("depth",) if kind == "depth" else ("time", "bit_depth", "hole_depth")
    extra = DEFAULT_REQUIRED[kind] if required is None else tuple(required)
    for c in (*need, *extra):
        if c not in idx:
            why = " (a time-indexed log needs bit and hole depth: on-bottom drilling cannot be decided without them)" \
                if c in ("bit_depth", "hole_depth") else ""
            raise InputError(f"{source}: no {c.replace('_', ' ')} curve{why}; looked for mnemonics {al[c]} "
                             f"(extend with --alias {c}=NAME)")
    if kind == "time":
        idx.pop("depth", None)  # the hole depth stands for depth
    data = np.array(data, dtype=float)
    for nv in {LAS_NULL, null} - {None}:
        data[np.isclose(data, nv, rtol=0, atol=1e-9)] = np.nan
    warnings: list[str] = []
    key = "depth" if kind == "depth" else "time"
    data = _drop_rows(data, ~np.isfinite(data[:, idx[key]]), key, warnings)
    if len(data) == 0:
        raise InputError(f"{source}: no data rows with a {key}")
    log = Log(np.zeros(0), {}, source, warnings=warnings, index=kind)
    for canon, k in idx.items():
        f = _factor(canon, units[k])
        if f is None:
            if canon in (*need, *extra):
                raise _unit_error(canon, units[k], source, names[k])
            warnings.append(f"curve `{names[k]}` ({canon}) in {units[k]!r} cannot be converted to SI: left out")
            continue
        log.units_in[canon] = units[k]
        log.mnemonics[canon] = names[k]
        v = data[:, k] * f
        if canon == "depth":
            log.depth = v
        elif canon == "time":
            log.time = v
        else:
            log.curves[canon] = v
    if kind == "time":
        _check_time(log, source)
        return log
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


def _check_time(log: Log, source: str) -> None:
    """A time index must increase strictly; the hole depth stands for depth."""
    t = log.time
    back = np.flatnonzero(np.diff(t) <= 0)
    if len(back):
        k = int(back[0]) + 1
        raise InputError(f"{source}: the time index does not increase at data row {k + 1} "
                         f"({t[k - 1]:.6g} s then {t[k]:.6g} s): a time-indexed log must be in time order")
    log.depth = log.curves["hole_depth"]
    ok = np.isfinite(log.depth)
    if not ok.any():
        raise InputError(f"{source}: the hole depth curve holds no value")


def las_data_sections(path: str | Path) -> list[str]:
    """Names of the data sections of a LAS file that hold numbers: ``Log``
    (lasio's ``~Log_Data`` / ``~ASCII``) and, in LAS 3.0, every other
    ``~<Name>_Data`` section (``Drilling``, ...)."""
    return ["Log"] + list(_las3_blocks(Path(path).read_text(encoding="utf-8", errors="replace")))


_DATA_HEADER = re.compile(r"^~\s*([A-Za-z0-9_]+?)_Data(\[\d+\])?\s*\|\s*([A-Za-z0-9_]+)", re.I)


def _las3_blocks(text: str) -> dict[str, tuple[str, list[str]]]:
    """LAS 3.0 data sections other than the log: name -> (definition section, rows)."""
    out: dict[str, tuple[str, list[str]]] = {}
    cur = None
    for line in text.splitlines():
        st = line.strip()
        if st.startswith("~"):
            m = _DATA_HEADER.match(st)
            cur = None
            if m and m.group(1).lower() not in ("log", "ascii"):
                cur = m.group(1) + (m.group(2) or "")
                out[cur] = (m.group(3), [])
            continue
        if cur is not None and st and not st.startswith("#"):
            out[cur][1].append(st)
    return out


def _split_rows(rows: list[str], dlm: str, ncols: int) -> list[list[str]]:
    sep = {"COMMA": ",", "TAB": "\t"}.get(dlm.upper())
    out = []
    for r in rows:
        cells = [c.strip() for c in (r.split(sep) if sep else r.split())]
        out.append((cells + [""] * ncols)[:ncols])
    return out


def _numeric_columns(names, units, cells: list[list[str]]):
    """The numeric columns of text rows (text columns are left out, named)."""
    keep_n, keep_u, cols, text = [], [], [], []
    for k, (n, u) in enumerate(zip(names, units)):
        try:
            col = np.array([float(r[k]) if r[k] != "" else np.nan for r in cells], dtype=float)
        except ValueError:
            text.append(n)
            continue
        keep_n.append(n)
        keep_u.append(u)
        cols.append(col)
    return keep_n, keep_u, cols, text


def read_las(path: str | Path, aliases: dict[str, list[str]] | None = None, required=None, index: str = "auto",
             section: str | None = None) -> Log:
    """Reads a LAS 2.0 or 3.0 file. In LAS 3.0 the drilling data may sit in a
    section of its own (``~Drilling_Data``): ``section`` names the data
    section to read (``"Log"``, ``"Drilling"``, ...); without it the log
    section is read when it has the needed curves, else the one other data
    section that has them (several: an error asking for ``section``)."""
    import lasio

    path = Path(path)
    try:
        las = lasio.read(str(path), ignore_header_errors=False)
    except FileNotFoundError:
        raise InputError(f"log file {path} does not exist") from None
    except Exception as e:  # lasio raises many kinds on bad files
        raise InputError(f"{path}: not a readable LAS file ({type(e).__name__}: {e})") from None
    null = None
    if "NULL" in las.well:
        try:
            null = float(las.well["NULL"].value)
        except (TypeError, ValueError):
            null = None
    candidates: dict[str, tuple] = {}
    names, units, cols, skipped = [], [], [], []
    for c in las.curves:
        try:
            cols.append(np.asarray(c.data, dtype=float))
        except (ValueError, TypeError):
            skipped.append(c.mnemonic)  # text curves (lithology, ...) are not drilling data
            continue
        names.append(c.mnemonic)
        units.append(c.unit)
    if names and cols and len(cols[0]):
        candidates["Log"] = (names, units, np.column_stack(cols), skipped)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e})") from None
    dlm = str(las.version["DLM"].value) if "DLM" in las.version else "SPACE"
    for name, (defn, rows) in _las3_blocks(text).items():
        if defn not in las.sections or not rows:
            continue
        items = list(las.sections[defn])
        n_, u_ = [i.mnemonic for i in items], [i.unit for i in items]
        kn, ku, kc, txt = _numeric_columns(n_, u_, _split_rows(rows, dlm, len(n_)))
        if kn:
            candidates[name] = (kn, ku, np.column_stack(kc), txt)
    if not candidates:
        raise InputError(f"{path}: the LAS file has no numeric curves")
    if section is not None:
        match = [k for k in candidates if k.lower() == section.lower()]
        if not match:
            raise InputError(f"invalid input `las_section` = {section!r}: {path} has the data sections {sorted(candidates)}")
        chosen = match[0]
    else:
        al = _merge_aliases(aliases)

        def fits(k: str) -> bool:
            n_ = candidates[k][0]
            kind = _index_kind(n_, al, index, str(path))
            need = ("depth",) if kind == "depth" else ("time", "bit_depth", "hole_depth")
            extra = DEFAULT_REQUIRED[kind] if required is None else tuple(required)
            return all(c in _find(n_, al) for c in (*need, *extra))

        ok = [k for k in candidates if fits(k)]
        if "Log" in ok or not ok:
            chosen = "Log" if "Log" in candidates else next(iter(candidates))
        elif len(ok) == 1:
            chosen = ok[0]
        else:
            raise InputError(f"{path}: the data sections {ok} all hold drilling curves; choose one with --las-section NAME")
    names, units, data, skipped = candidates[chosen]
    log = _assemble(names, units, data, str(path), null, aliases, required, index)
    log.section = chosen
    if chosen != "Log":
        log.warnings.append(f"read the LAS 3.0 section ~{chosen}_Data")
    if skipped:
        log.warnings.append(f"non-numeric curves skipped: {skipped}")
    return log


_HEADER = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*([^\]\)]*)\s*[\]\)])?\s*$")


def read_csv(path: str | Path, aliases: dict[str, list[str]] | None = None, required=None, units: dict[str, str] | None = None,
             index: str = "auto") -> Log:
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
    return _assemble(names, uns, data, str(path), None, aliases, required, index)


def read_log(path: str | Path, **kw) -> Log:
    """LAS or CSV by extension (keywords of :func:`read_las` / :func:`read_csv`)."""
    p = Path(path)
    if p.suffix.lower() in (".las", ".las3"):
        return read_las(p, **{k: v for k, v in kw.items() if k != "units"})
    if p.suffix.lower() in (".csv", ".txt"):
        if kw.get("section") is not None:
            raise InputError(f"--las-section {kw['section']!r}: {p} is a CSV log, not LAS")
        return read_csv(p, **{k: v for k, v in kw.items() if k != "section"})
    raise InputError(f"log file {p}: unknown type {p.suffix!r}; use .las or .csv")
