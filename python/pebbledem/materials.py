"""Materials: paper Table 2 presets, user materials from TOML.

Inside the code every value is SI (Pa, kg/m³, radians). TOML files use the
units a rock-mechanics engineer writes (GPa, MPa, degrees); they are converted
once, here, when read.

A TOML material file holds one or more tables::

    [sandstone]
    density = 2000          # kg/m³
    emod_gpa = 4.33         # effective modulus E*
    kratio = 1.5            # normal-to-shear stiffness ratio κ*
    fric = 0.65             # friction coefficient μ
    pb_emod_gpa = 4.33      # bond effective modulus Ē*
    pb_kratio = 1.5
    pb_ten_mpa = 9.98       # bond tensile strength σ̄_c
    pb_coh_mpa = 11.96      # bond cohesion c̄
    pb_fa_deg = 32          # bond friction angle φ̄
    # optional: damp_n, damp_s (critical ratios), pb_rmul (λ̄), pb_mcf (β̄), base = "sandstone"

A table may name a ``base`` preset and override only some keys.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ._core import InputError

__all__ = ["Material", "PRESETS", "preset", "load_toml", "dump_toml", "resolve"]


@dataclass(frozen=True)
class Material:
    """One particle material. All fields SI (Pa, kg/m³, rad)."""

    name: str
    density: float  #: particle density (kg/m³)
    emod: float  #: effective modulus E* of the linear contact (Pa)
    kratio: float  #: normal-to-shear stiffness ratio κ*
    fric: float  #: friction coefficient μ
    pb_emod: float  #: bond effective modulus Ē* (Pa)
    pb_kratio: float  #: bond normal-to-shear stiffness ratio κ̄*
    pb_ten: float  #: bond tensile strength σ̄_c (Pa)
    pb_coh: float  #: bond cohesion c̄ (Pa)
    pb_fa: float  #: bond friction angle φ̄ (rad)
    damp_n: float = 0.0  #: normal critical-damping ratio of the dashpot
    damp_s: float = 0.0  #: shear critical-damping ratio of the dashpot
    pb_rmul: float = 1.0  #: bond radius multiplier λ̄
    pb_mcf: float = 1.0  #: moment-contribution factor β̄
    source: str = field(default="", compare=False)  #: where it came from

    def to_core(self) -> dict:
        """The dict the compiled core takes (SI)."""
        d = dataclasses.asdict(self)
        d.pop("source")
        return d

    def replace(self, **changes) -> "Material":
        """A copy with some fields changed (SI values)."""
        return dataclasses.replace(self, **changes)


PRESETS: dict[str, Material] = {
    # Paper (Zhang et al. 2023) Table 2, as read in SPEC section 5.
    "sandstone": Material(
        "sandstone", 2000.0, 4.33e9, 1.50, 0.65, 4.33e9, 1.50, 9.98e6, 11.96e6, math.radians(32.0),
        source="paper Table 2 (matrix)",
    ),
    "gravel": Material(
        "gravel", 2650.0, 33.82e9, 1.58, 0.65, 33.82e9, 1.58, 67.20e6, 78.33e6, math.radians(25.0),
        source="paper Table 2 (gravel)",
    ),
}
PRESETS["interface"] = PRESETS["sandstone"].replace(name="interface", source="matrix values (SPEC 5 default)")

# TOML key -> (field, factor to SI)
_TOML_KEYS = {
    "density": ("density", 1.0),
    "emod_gpa": ("emod", 1e9),
    "emod_pa": ("emod", 1.0),
    "kratio": ("kratio", 1.0),
    "fric": ("fric", 1.0),
    "pb_emod_gpa": ("pb_emod", 1e9),
    "pb_emod_pa": ("pb_emod", 1.0),
    "pb_kratio": ("pb_kratio", 1.0),
    "pb_ten_mpa": ("pb_ten", 1e6),
    "pb_ten_pa": ("pb_ten", 1.0),
    "pb_coh_mpa": ("pb_coh", 1e6),
    "pb_coh_pa": ("pb_coh", 1.0),
    "pb_fa_deg": ("pb_fa", math.pi / 180.0),
    "damp_n": ("damp_n", 1.0),
    "damp_s": ("damp_s", 1.0),
    "pb_rmul": ("pb_rmul", 1.0),
    "pb_mcf": ("pb_mcf", 1.0),
}


def preset(name: str) -> Material:
    """A built-in material by name (``sandstone``, ``gravel``, ``interface``)."""
    try:
        return PRESETS[name]
    except KeyError:
        raise InputError(f"unknown material `{name}`; presets are {sorted(PRESETS)}") from None


def _from_table(name: str, table: dict, source: str) -> Material:
    if not isinstance(table, dict):
        raise InputError(f"{source}: `{name}` must be a table of material values")
    base_name = table.get("base")
    fields: dict = {}
    if base_name is not None:
        base = preset(str(base_name))
        fields = base.to_core()
    for key, value in table.items():
        if key == "base":
            continue
        if key not in _TOML_KEYS:
            raise InputError(f"{source}: unknown key `{name}.{key}`; allowed keys are {sorted(_TOML_KEYS)} and `base`")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{source}: `{name}.{key}` = {value!r} must be a number")
        fname, factor = _TOML_KEYS[key]
        fields[fname] = float(value) * factor
    fields["name"] = name
    required = [f.name for f in dataclasses.fields(Material) if f.default is dataclasses.MISSING and f.name != "name"]
    missing = [k for k in required if k not in fields]
    if missing:
        raise InputError(f"{source}: material `{name}` lacks {missing} (or give `base = \"sandstone\"`)")
    _check(fields, f"{source}: `{name}")
    return Material(source=source, **fields)


def _check(f: dict, ctx: str) -> None:
    def need(key: str, ok: bool, allowed: str) -> None:
        if not ok or not math.isfinite(f[key]):
            raise InputError(f"{ctx}.{key}` = {f[key]}: {allowed}")

    for k in ("density", "emod", "kratio", "pb_kratio", "pb_rmul"):
        need(k, f[k] > 0, "must be > 0")
    for k in ("fric", "pb_emod", "pb_ten", "pb_coh"):
        need(k, f[k] >= 0, "must be >= 0")
    for k in ("damp_n", "damp_s", "pb_mcf"):
        need(k, 0 <= f.get(k, 0.0) <= 1, "must be in [0, 1]")
    need("pb_fa", 0 <= f["pb_fa"] < math.pi / 2, "must be in [0, 90) degrees")


def load_toml(path: str | Path) -> dict[str, Material]:
    """Reads every material table of a TOML file (convenience units, see module doc)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"material file {path} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"material file {path} is not valid TOML: {e}") from None
    if not data:
        raise InputError(f"material file {path} holds no material table")
    return {name: _from_table(name, table, str(path)) for name, table in data.items()}


def dump_toml(materials: dict[str, Material]) -> str:
    """TOML text (convenience units) that :func:`load_toml` reads back."""
    lines = []
    inverse = {}
    for key, (fname, factor) in _TOML_KEYS.items():
        if key.endswith("_pa"):
            continue
        inverse[fname] = (key, factor)
    for name, m in materials.items():
        lines.append(f"[{name}]")
        for fname, value in m.to_core().items():
            if fname == "name":
                continue
            key, factor = inverse[fname]
            lines.append(f"{key} = {value / factor!r}")
        lines.append("")
    return "\n".join(lines)


def resolve(spec: str) -> Material:
    """A preset name, or ``FILE.toml`` (its first table), or ``FILE.toml:NAME``."""
    if spec in PRESETS:
        return PRESETS[spec]
    path, _, name = spec.partition(":")
    if path.endswith(".toml"):
        mats = load_toml(path)
        if name:
            if name not in mats:
                raise InputError(f"material `{name}` is not in {path}; it holds {sorted(mats)}")
            return mats[name]
        return next(iter(mats.values()))
    raise InputError(f"unknown material `{spec}`; use a preset {sorted(PRESETS)} or FILE.toml[:NAME]")
