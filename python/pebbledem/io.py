"""Self-describing output files: HDF5 with units, inputs, seed and version,
and small JSON summaries. Every file is written to a temporary name in the
same folder and renamed into place, so a failing or interrupted run never
leaves a half-written file or destroys an earlier result.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ._core import __version__

__all__ = ["atomic_path", "write_json", "write_h5", "read_h5_group"]

FORMAT_VERSION = 1


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The process umask, read once at import (reading it means setting it, which
#: is not safe while other threads create files).
_UMASK = _read_umask()


@contextmanager
def atomic_path(path: str | Path):
    """Yields a temporary path beside ``path``; renames it to ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp creates the file private (0600); give it the mode an
        # ordinary open() would have (0666 less the umask).
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(path: str | Path, rows: list[Mapping[str, Any]]) -> None:
    """Writes dict rows as CSV, atomically: the columns are every key in order
    of first appearance; a missing or ``None`` value is an empty cell."""
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    return x


def write_json(path: str | Path, data: Mapping[str, Any], indent: int | None = 2) -> None:
    """Writes ``data`` as JSON, atomically (``indent`` as :func:`json.dumps`'s;
    None: one line)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(dict(data)), indent=indent, sort_keys=False) + "\n", encoding="utf-8")


def _write_group(g: h5py.Group, data: Mapping[str, Any], units: Mapping[str, str]) -> None:
    for key, value in data.items():
        if isinstance(value, Mapping):
            _write_group(g.create_group(key), value, units)
            continue
        arr = np.asarray(value)
        if arr.dtype.kind == "U":
            g.attrs[key] = str(value) if arr.ndim == 0 else json.dumps(_jsonable(value))
            continue
        ds = g.create_dataset(key, data=arr, compression="gzip" if arr.size > 1024 else None)
        unit = units.get(key)
        if unit is not None:
            ds.attrs["units"] = unit


def write_h5(
    path: str | Path,
    *,
    kind: str,
    inputs: Mapping[str, Any],
    seed: int | None,
    groups: Mapping[str, Mapping[str, Any]],
    units: Mapping[str, str],
    attrs: Mapping[str, Any] | None = None,
) -> None:
    """Writes one run file atomically.

    Root attributes: ``kind``, ``pebbledem_version``, ``format_version``,
    ``seed``, ``units_system`` = "SI", ``inputs`` (JSON). Every dataset whose
    name is in ``units`` carries a ``units`` attribute.
    """
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["kind"] = kind
            f.attrs["pebbledem_version"] = __version__
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["units_system"] = "SI"
            f.attrs["seed"] = -1 if seed is None else int(seed)
            f.attrs["inputs"] = json.dumps(_jsonable(dict(inputs)), sort_keys=True)
            for k, v in (attrs or {}).items():
                f.attrs[k] = json.dumps(_jsonable(v)) if isinstance(v, (dict, list, tuple)) else v
            for name, data in groups.items():
                _write_group(f.create_group(name), data, units)


def read_h5_group(path: str | Path, group: str) -> dict[str, np.ndarray]:
    """Every dataset of one group, as arrays."""
    with h5py.File(path, "r") as f:
        return {k: v[()] for k, v in f[group].items() if isinstance(v, h5py.Dataset)}


#: HDF5 user block holding a SHA-256 of the rest of the file (a "seal").
SEAL_SIZE = 512
_SEAL_MAGIC = b"PEBBLEDEM-SEAL-SHA256 "


def seal(path: str | Path) -> None:
    """Writes the SHA-256 of everything after the user block into the user
    block of an HDF5 file created with ``userblock_size=SEAL_SIZE``."""
    import hashlib

    with open(path, "r+b") as fh:
        fh.seek(SEAL_SIZE)
        digest = hashlib.sha256(fh.read()).hexdigest().encode()
        fh.seek(0)
        fh.write(_SEAL_MAGIC + digest + b"\n")


def check_seal(path: str | Path, what: str) -> None:
    """Refuses a sealed HDF5 file whose bytes changed, before HDF5 parses it
    (a corrupted file can make the HDF5 library fail in odd ways, even hang)."""
    import hashlib

    from ._core import InputError

    with open(path, "rb") as fh:
        head = fh.read(SEAL_SIZE)
        if not head.startswith(_SEAL_MAGIC):
            raise InputError(f"{what} {path} has no pebbledem seal: not written by pebbledem, or its first bytes are corrupted")
        want = head[len(_SEAL_MAGIC):len(_SEAL_MAGIC) + 64]
        if hashlib.sha256(fh.read()).hexdigest().encode() != want:
            raise InputError(f"{what} {path} is corrupted or truncated (its SHA-256 does not match the seal)")


#: Input files a job was given as data (on a cluster worker): the path as the
#: job's inputs write it → the local copy (:func:`provided`).
_PROVIDED: dict[str, Path] = {}

#: Suffixes of the input files a job's inputs may name: material TOML files
#: (``FILE.toml[:NAME]``) and saved samples (``.h5``).
INPUT_SUFFIXES = (".toml", ".h5")


def local_path(path: str | Path) -> Path:
    """Where to read the input file ``path``: the copy of a file given as
    data (:func:`provided`), else ``path`` itself."""
    return _PROVIDED.get(str(Path(path)), Path(path))


def input_files(strings) -> dict[str, bytes]:
    """The bytes of every input file that ``strings`` name and this machine
    holds: a ``FILE.toml`` or ``FILE.toml:NAME`` (a material), a ``.h5``
    file (a saved sample), by the path as written. What a cluster job
    carries so that its worker needs no shared disk (:func:`provided`)."""
    out = {}
    for s in strings:
        if not isinstance(s, str):
            continue
        path = s.partition(":")[0] if ".toml:" in s else s
        if path in out or not path.endswith(INPUT_SUFFIXES):
            continue
        p = local_path(path)
        if p.is_file():
            out[path] = p.read_bytes()
    return out


@contextmanager
def provided(files: dict[str, bytes], root: str | Path | None = None):
    """Within the block, the input files ``files`` (:func:`input_files`)
    are read from copies written to a temporary folder under ``root``
    (:func:`local_path`); the folder goes when the block ends."""
    import shutil

    if not files:
        yield
        return
    tmp = Path(tempfile.mkdtemp(prefix="pebbledem-inputs-", dir=root))
    old = dict(_PROVIDED)
    try:
        for k, (path, data) in enumerate(sorted(files.items())):
            copy = tmp / f"{k}-{Path(path).name}"
            copy.write_bytes(data)
            _PROVIDED[str(Path(path))] = copy
        yield
    finally:
        _PROVIDED.clear()
        _PROVIDED.update(old)
        shutil.rmtree(tmp, ignore_errors=True)


def open_sealed(path: str | Path, what: str, missing: str = ""):
    """Opens a sealed HDF5 file for reading, after :func:`check_seal`; every
    failure is an InputError naming the file (``missing`` is added to the
    message for a file that does not exist). A file given as data
    (:func:`provided`) is read from its copy."""
    from ._core import InputError

    path = local_path(path)
    if not path.exists():
        raise InputError(f"{what} {path} does not exist{missing}")
    check_seal(path, what)
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{what} {path} is not a readable HDF5 file: {e}") from None


