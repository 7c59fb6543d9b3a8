"""Inputs of a cutting run: :class:`CutConfig`, the paper's cases and the quick
size (light: the command line builds its help from these defaults)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from .._core import InputError
from ..config import Config, read_toml
from ..materials import macro_moduli, preferred, resolve
from ..params import param

__all__ = ["CutConfig", "CASES", "QUICK", "MEDIUM", "SIZES", "BRITTLE_CUT", "EARLIER", "AXIAL_MODES", "MAX_CUTTERS", "LINE_LOADS", "load_case",
           "DRIVE_READINGS", "DRIVE_STARTS", "BASES", "MODELS", "apply_model"]

#: How the drive chain starts (`--start`): `rest`, the driving point set off
#: at v_t with the mass unit and the cutter at rest and every spring
#: unstretched (a step in velocity: the barely damped drill-string stage then
#: rings at v_t amplitude for the whole cut); `steady`, the whole chain already
#: moving at v_t, as a bit rotated off bottom meets the rock (docs/validation.md,
#: "The start of the drive").
DRIVE_STARTS = ("rest", "steady")

#: What holds the rock (`--base`): `fixed`, its bottom layer clamped (the
#: paper's model); `quiet`, the same layer anchored by springs and dashpots
#: of the rock's impedance, an absorbing boundary
#: (:mod:`pebbledem.cutting.base`).
BASES = ("fixed", "quiet")

#: The cut as it ran before its dissipation was chosen: the brittle matrix,
#: local damping 0.05, no dashpots (docs/validation.md, "The dissipation of a
#: dynamic cut"); the CutConfig fields that rerun those studies, on today's
#: brittle matrix (its five-rock calibration). Bit for bit as banked with
#: ``matrix`` = the rock-1 calibration they ran on,
#: ``benches/results/recalibration/sandstone-calibrated-rock1.toml:sandstone-calibrated``.
BRITTLE_CUT = {"matrix": "sandstone-calibrated", "local_damping": 0.05, "rock_damping": None, "contact_damping": 0.0}

#: What a field added later meant in the runs stored before it, where that
#: is not its default: a stored cut without `rock_damping` ran on its
#: materials' own dashpots (`None`), whatever the default is now.
EARLIER = {"rock_damping": None}

#: What holds the cutter down (`--axial`): `constant`, the weight on bit
#: pressing the cutter directly, which answers with `vertical_mass` (the
#: paper's model); `hookload`, an axial drill-string stage whose hook holds
#: the weight on bit on the axial mass, which bears on the cutter through the
#: bit stage; `feed`, the same stage with the hook fed down at `feed_rate`
#: (docs/cutting.md, "The axial stage").
AXIAL_MODES = ("constant", "hookload", "feed")

#: Named line loads, the weight on bit per metre of slice (N/m; the run's
#: ``f_wob`` is W·t, `--line-load NAME`): `paper`, the paper's 2 kN on its
#: t = 1 m (section 4.3); `argued`, the load that holds the paper's initial
#: 1 mm in steady cutting on the validated rock, W = F_n/t = ζ ε d from the
#: scratch validation on the cut's own rock at d = 1 mm (mean of three
#: rocks, 7.18 ± 2.99 kN/m; ζ 0.78, ε 9.6 MPa; `benches/studies/line_load.py`,
#: docs/validation.md, "The line load argued from the scratch").
LINE_LOADS = {"paper": 2000.0, "argued": 7200.0}

#: The two named cutting models (`--model`), each the settings of what holds
#: the cutter down over today's rock and drive (Table 3 as read today, the
#: validated rock and its dissipation, both shared):
#:
#: - `paper`: the paper's model as SPEC 7 reads it, its constant weight on
#:   bit pressing one sharp cutter, 2 kN on its 1 m slice;
#: - `on-bottom`: the cutter held by the axial drill-string stage whose hook
#:   holds the argued line load (7.2 kN/m), one sharp cutter. The choice the
#:   drill-string study supports at a cost of one cut (docs/validation.md,
#:   "On the rock"): of the parts measured one at a time, the axial stage
#:   keeps the cutter on the rock most (0.71 of the records alone, 0.76 with
#:   the argued load, paper 0.17); a 0.5 mm wear flat lowered it (0.72), and
#:   four cutters raise the bit's share to 0.94 but each cutter's to 0.48, at
#:   3.93 × the cost.
#:
#: Each maps the CutConfig fields it sets to their values; ``line_load``
#: names a :data:`LINE_LOADS` entry (the run's ``f_wob`` is it × t). A run's
#: summary records the model whose settings it has (``model``; ``custom``
#: when it has neither's).
MODELS = {
    "paper": {"axial": "constant", "line_load": "paper", "cutters": 1, "wear_flat": 0.0},
    "on-bottom": {"axial": "hookload", "line_load": "argued", "cutters": 1, "wear_flat": 0.0},
}


def apply_model(fields: dict, model: str) -> dict:
    """``fields`` (CutConfig fields) with the settings of ``model`` (a
    :data:`MODELS` name) added; a field given in ``fields`` with another
    value than the model's is refused, naming both (the model owns it)."""
    if model not in MODELS:
        raise InputError(f"invalid input `model` = {model!r}: one of {', '.join(MODELS)}")
    t = fields.get("thickness", CutConfig.default("thickness"))
    out = dict(fields)
    for k, v in MODELS[model].items():
        key, value = ("f_wob", LINE_LOADS[v] * t) if k == "line_load" else (k, v)
        if key in fields and not (fields[key] == value or (key == "f_wob" and math.isclose(fields[key], value, rel_tol=1e-9))):
            raise InputError(f"invalid input `{key}` = {fields[key]!r} beside `model` = {model!r}, which sets it to "
                             f"{value!r}: give one")
        out[key] = value
    return out


#: The most cutters one bit may carry (`--cutters`): an 8½-inch PDC bit
#: carries about 30 to 60.
MAX_CUTTERS = 64

#: The two readings of Table 3's damper (SPEC 7), `--drive`.
DRIVE_READINGS = ("literal", "table-b")


#: The paper's test set (our reading of its text, SPEC 7).
CASES = {
    "T-1": {"q_h": 0.0, "q_v": 0.0},
    "T-2": {"q_h": 0.0, "q_v": 0.4},
    "T-3": {"q_h": 0.4, "q_v": 0.0},
    "T-4": {"q_h": 0.4, "q_v": 0.4},
}

#: The quick size of `cut --quick`, `cases --quick` and `paper --quick`: a
#: 60 x 20 mm rock and 30 mm of cut (about 1.5–3 minutes a case on one thread on the defaults).
QUICK = {"rock_width": 0.06, "rock_height": 0.02, "cut_length": 0.03}

#: The medium size of `cut --medium` and `cases --medium`: a 140 x 30 mm rock
#: and 100 mm of cut, which at v_t = 1 m/s lasts 5.6 periods of the
#: horizontal chain (18 ms; the quick cut 1.7, the full one 9) at about a
#: fifth of a full cut's wall time (docs/validation.md, "A medium size").
MEDIUM = {"rock_width": 0.14, "rock_height": 0.03, "cut_length": 0.10}

#: The named sizes: the fields each sets (`full`: the defaults, the paper's).
SIZES = {"quick": QUICK, "medium": MEDIUM, "full": {}}


@dataclass
class CutConfig(Config):
    """Inputs of a cutting run (SI). Fields declared with
    :func:`~pebbledem.params.param` are the engine's run parameters: their
    unit, range and doc are the core's schema (:data:`pebbledem.params.SCHEMA`);
    a default written here is the cut's own (the paper's section 4.3 and
    Table 3)."""

    q_h: float = param("q_h")  #: horizontal impact amplitude coefficient
    q_v: float = param("q_v")  #: vertical impact amplitude coefficient
    freq: float = param("freq", 200.0)  #: impact frequency (Hz)
    f_wob: float = param("f_wob", 2000.0)  #: weight on bit (N) on the slice of thickness t; section 4.3 of the paper
    v_t: float = param("v_t", 1.0)  #: driving-point velocity (m/s)
    cut_length: float = 0.16  #: horizontal cutter travel (m)
    rock_width: float = 0.20
    rock_height: float = 0.04
    gravel: float = 0.4
    rmin: float = 0.3e-3
    rmax: float = 0.5e-3
    depth_of_cut: float = 1e-3  #: initial depth of cut (m)
    cutter_height: float = 0.016
    cutter_thickness: float = 0.008
    back_rake_deg: float = 15.0  #: θ: the face's normal points forward and down by θ, the body rises behind the edge
    #: Length of the wear flat at the cutting edge (m; 0: sharp): a horizontal
    #: face at the edge's height whose contact is frictional like the face's
    #: (Detournay, Richard & Shepherd 2008).
    wear_flat: float = 0.0
    #: Vertical inertia of the cutter (kg, on the slice of thickness t); None:
    #: ``m_pdc + M_eq``, the cutter moving vertically with the drive's mass unit
    #: (the paper has no vertical spring or damper between them; docs/validation.md,
    #: "Vertical inertia and a contact dashpot").
    vertical_mass: float | None = None
    #: Normal dashpot of the cutter's contacts (critical-damping ratio, 0-1);
    #: 0: the rock's own contact law (undamped). The default is the rock's
    #: (`rock_damping`): a fragment's impact on the cutter loses what one on
    #: the rock does (docs/validation.md, "The dissipation of a dynamic cut").
    contact_damping: float = param("contact_damping", 0.1)
    #: Contact dashpots of the rock during the cut: the normal critical-
    #: damping ratio β of every rock–rock contact, in [0, 1), and no shear
    #: dashpot (the tangential loss is the friction's, as on the cutter's
    #: contacts); the restitution of a disk–disk impact is
    #: e = exp(−πβ/√(1−β²)), 0.73 at 0.1. None: the materials' own
    #: ``damp_n``/``damp_s`` (0 in the presets, which the quasi-static lab
    #: tests calibrate with). The sample's genesis and the lab tests never
    #: see it.
    rock_damping: float | None = 0.1
    cutter_density: float = 3200.0
    mu_s: float = param("mu_s", 0.82)  #: Stribeck static coefficient
    mu_d_ratio: float = 0.7  #: μ_d = ratio · μ_s
    v_r: float = param("v_r", 0.2)  #: Stribeck velocity (m/s)
    #: bit-stage spring (N/m) per metre of thickness (Table 3 at t = 1 m); the
    #: run uses k_hb·t, the engine's ``k_hb`` (:meth:`slice_params`)
    k_hb: float = dataclasses.field(default=1e9, metadata={"per_metre": "k_hb"})
    #: Table 3's one absolute damper (N·s/m per metre of thickness, at the
    #: paper's t = 1 m; the run uses it × t): the mass stage's c_hp under the
    #: `literal` reading, the bit stage's c_hb under `table-b` (see `drive`).
    c_hp: float = dataclasses.field(default=5e4, metadata={"per_metre": "c_hp"})
    #: What holds the cutter down, one of :data:`AXIAL_MODES`.
    axial: str = "constant"
    #: The axial stage (`hookload`, `feed`; per metre of thickness like
    #: `k_hb`, the run uses each × t): the string's spring and damper from the
    #: hook to the axial mass (inert under `hookload`: a hook that holds its
    #: load transmits it unchanged), the axial mass (the bottom-hole
    #: assembly's share of one cutter), the bit stage's spring and damper from
    #: that mass to the cutter. Defaults from a string assumed typical of the
    #: paper's Well T1 (its 8½-inch hole; docs/cutting.md, "The axial stage").
    k_axial: float = dataclasses.field(default=4.65e5, metadata={"per_metre": "k_axial"})
    c_axial: float = dataclasses.field(default=0.0, metadata={"per_metre": "c_axial"})
    m_axial: float = dataclasses.field(default=5.69e4, metadata={"per_metre": "m_axial"})
    k_bit_axial: float = dataclasses.field(default=1e9, metadata={"per_metre": "k_bit_axial"})
    c_bit_axial: float = dataclasses.field(default=5e4, metadata={"per_metre": "c_bit_axial"})
    #: The hook's downward speed under `feed` (m/s; absolute).
    feed_rate: float = param("feed_rate", 0.0)
    #: Reading of Table 3's damper (SPEC 7): `table-b` (the default;
    #: docs/validation.md, "The two readings of Table 3's damper"), the absolute value is the second
    #: stage's, c_hb = 5e4 and c_hp = γ·c_hb; `literal`, c_hp = 5e4 and
    #: c_hb = c_hp/γ (mass stage ζ ≈ 0.87, cutter stage welded).
    drive: str = "table-b"
    #: The drive's state at t = 0, one of :data:`DRIVE_STARTS`.
    start: str = "rest"
    alpha: float = 0.005  #: m_pdc / M_eq
    beta: float = 0.01  #: k_hp / k_hb
    gamma: float = 0.001  #: c_hp / c_hb
    thickness: float = param("thickness")  #: out-of-plane thickness t (m), paper Eq. 10; see :meth:`slice_params`
    #: Cundall's local damping of the cut: 0, the cut is dynamic and its
    #: dissipation is physical (the contacts' dashpots, friction, the bonds'
    #: softening and breaking); 0.05 was the default before the dashpots
    #: (docs/validation.md, "The dissipation of a dynamic cut").
    local_damping: float = param("local_damping", 0.0)
    #: rock density factor, the engine's ``density_scale`` (1 = none: a scaled
    #: rock changes the cut, docs/validation.md, "Mass scaling")
    mass_scaling: float = param("density_scale")
    kinematic: bool = False  #: scratch test: constant v_t and depth
    #: The rock's matrix: `sandstone-tough` (softening bonds calibrated to
    #: Table 1 and a sandstone's K_Ic, the material whose scratch reaches the
    #: ductile regime; docs/validation.md, "The scratch against depth") when
    #: shipped; `sandstone-calibrated` is the brittle one.
    matrix: str = dataclasses.field(default_factory=lambda: preferred("sandstone", "tough"))
    gravel_material: str = dataclasses.field(default_factory=lambda: preferred("gravel"))
    #: matrix–gravel contacts: the calibrated interface when shipped (docs/ucs.md)
    interface: str = dataclasses.field(default_factory=lambda: preferred("interface"))
    allow_strong_interface: bool = False  #: allow an interface stiffer or stronger than both neighbours
    seed: int = 1
    #: Cutters on the bit (SPEC's model: 1): each cuts its own rock (rock
    #: ``k`` from seed ``seed + 1000 k``, so its own pebbles), all held
    #: rigidly on one body with one drive chain and one axial stage. Each
    #: cutter is a slice of thickness t; the bit's masses, springs, dampers
    #: and weight on bit are ``cutters`` slices' (:meth:`slice_params`), so
    #: the line load per cutter is that of one (docs/cutting.md, "Several
    #: cutters on one bit").
    cutters: int = 1
    threads: int = param("threads")
    record_every: float = 2e-5  #: s between time-series rows
    #: The critical step the automatic step follows (the jobs' `system`:
    #: about 1.8 x longer steps on the cutting rocks than `per-disk`).
    critical_step: str = param("critical_step")
    #: Sleeping of quiet rock (m/s; None: off, every disk integrated at every
    #: step): a disk whose speed and force measures fall below this speed
    #: rests until a force wakes it (docs/theory.md, "Sleeping").
    sleep_speed: float | None = param("sleep_speed")
    #: τ of sleeping (s): the time over which a disk's force is judged
    #: (about the rock's slowest period over 2π or longer).
    sleep_time: float = param("sleep_time")
    #: The rock's base, one of :data:`BASES`:
    #: `fixed` (the bottom layer clamped, as the paper's model; the default)
    #: or `quiet` (the same layer held by springs and dashpots of the rock's
    #: impedance, an absorbing boundary: waves leave instead of ringing;
    #: docs/theory.md, "Anchors and the absorbing base").
    base: str = "fixed"
    stick_threshold: float = 0.05  #: stuck when |v| < threshold · v_t
    name: str = "custom"

    def sample_config(self):
        """The :class:`~pebbledem.sample.SampleConfig` of the cut's rock."""
        from ..sample import SampleConfig

        return SampleConfig(width=self.rock_width, height=self.rock_height, rmin=self.rmin, rmax=self.rmax,
                            gravel=self.gravel, matrix=self.matrix, gravel_material=self.gravel_material,
                            interface=self.interface, allow_strong_interface=self.allow_strong_interface,
                            thickness=self.thickness, seed=self.seed, threads=self.threads)

    @property
    def cutter_mass(self) -> float:
        """m_pdc (kg) of one cutter: density × 16 mm × 8 mm × thickness."""
        return self.cutter_density * self.cutter_height * self.cutter_thickness * self.thickness

    def materials(self) -> dict[str, dict]:
        """The micro-parameters (SI) of the rock's matrix, gravel and
        interface as the names resolve today: what a stored run records so
        that a preset recalibrated since is not taken for the one it ran on."""
        return {"matrix": resolve(self.matrix).to_core(), "gravel": resolve(self.gravel_material).to_core(),
                "interface": resolve(self.interface).to_core()}

    def rock_seeds(self) -> list[int]:
        """The seed of each cutter's rock: ``seed``, then ``seed + 1000 k``
        (distinct from the rocks of an ensemble's seeds below 1000)."""
        return [self.seed + 1000 * k for k in range(self.cutters)]

    def slice_params(self) -> dict[str, float]:
        """Every force, stiffness, damper and mass of the cutter and its drive
        on the slice of thickness ``t`` (SI), the one place where thickness
        enters them (SPEC 10):

        - per metre of thickness, multiplied by ``t``: the drive's springs and
          dampers (``k_hb``, ``c_hp``, as Table 3 gives them for the paper's
          t = 1 m; ``k_hp = β·k_hb``, ``c_hb = c_hp/γ`` follow) and the masses
          (``m_pdc`` = density × 16 mm × 8 mm × t, ``M_eq = m_pdc/α``), like
          every force and stiffness of the rock;
        The one absolute damper is placed by ``drive`` (``literal``: it is
        c_hp; ``table-b``: it is c_hb).

        - absolute, on the slice: ``f_wob`` (and the impact amplitudes
          ``q·F_wob``) and an explicit ``vertical_mass``.

        So the drive's damping ratios do not move with ``t`` and the whole cut
        depends on ``t`` only through the line load ``F_wob/t`` (a test runs
        (t, F_wob) and (t/2, F_wob/2) and gets the same motion).

        With several ``cutters`` every one of these is the bit's: ``cutters``
        slices of thickness ``t`` (the per-metre values times ``cutters · t``,
        ``m_pdc``, ``f_wob`` and an explicit ``vertical_mass`` times
        ``cutters``), so the ratios and the line load per cutter stay."""
        n = self.cutters
        t = self.thickness * n
        m = self.cutter_mass * n
        m_eq = m / self.alpha
        if self.drive == "table-b":
            c_hb = self.c_hp * t
            c_hp = self.gamma * c_hb
        else:
            c_hp = self.c_hp * t
            c_hb = c_hp / self.gamma
        return {"m_pdc": m, "m_eq": m_eq, "k_hb": self.k_hb * t, "k_hp": self.beta * self.k_hb * t,
                "c_hp": c_hp, "c_hb": c_hb, "f_wob": self.f_wob * n,
                "vertical_mass": self.vertical_mass * n if self.vertical_mass is not None else m + m_eq,
                "line_load_n_per_m": self.f_wob / self.thickness,
                **{k: getattr(self, k) * t for k in ("k_axial", "c_axial", "m_axial", "k_bit_axial", "c_bit_axial")}}

    def axial_params(self) -> dict[str, float] | None:
        """The axial stage on the slice (the keys
        :meth:`pebbledem.engine.Simulation.set_body_axial` takes), or None
        under `constant`: under `hookload` the hook holds F_wob and the
        string is inert, under `feed` it feeds at `feed_rate` through it."""
        if self.axial == "constant":
            return None
        p = self.slice_params()
        hold = self.axial == "hookload"
        return {"feed_rate": 0.0 if hold else self.feed_rate, "hook_force": p["f_wob"] if hold else 0.0,
                "k_axial": 0.0 if hold else p["k_axial"], "c_axial": 0.0 if hold else p["c_axial"],
                "m_axial": p["m_axial"], "k_bit_axial": p["k_bit_axial"], "c_bit_axial": p["c_bit_axial"]}

    @property
    def line_load_reading(self) -> str:
        """The name in :data:`LINE_LOADS` of this cut's line load
        ``f_wob / thickness``, or ``custom``."""
        w = self.f_wob / self.thickness
        return next((k for k, v in LINE_LOADS.items() if math.isclose(w, v, rel_tol=1e-9)), "custom")

    @property
    def model(self) -> str:
        """The name in :data:`MODELS` whose settings this cut has, or
        ``custom`` (the feed rate and the axial stage's parameters, which
        neither model names, are free)."""
        mine = {"axial": self.axial, "line_load": self.line_load_reading, "cutters": self.cutters, "wear_flat": self.wear_flat}
        return next((k for k, v in MODELS.items() if v == mine), "custom")

    def drive_params(self) -> dict[str, float]:
        """The drive chain of paper Table 3 from its ratios on the slice
        (:meth:`slice_params`): ``k_hp = β·k_hb``, ``M_eq = m_pdc/α``,
        ``c_hb = c_hp/γ``; keys as :meth:`pebbledem.engine.Simulation.set_body_drive`
        takes them."""
        p = self.slice_params()
        return {"v_t": self.v_t} | {k: p[k] for k in ("k_hp", "c_hp", "m_eq", "k_hb", "c_hb")}

    @property
    def vertical_inertia(self) -> float:
        """The bit's vertical inertia (kg): ``vertical_mass`` or, by default,
        ``m_pdc + M_eq`` (times ``cutters``); on an axial stage the cutters'
        own ``m_pdc`` (the stage's mass holds them through the bit stage)."""
        if self.axial != "constant":
            return self.slice_params()["m_pdc"]
        return self.slice_params()["vertical_mass"]

    @property
    def drive_damping_ratio(self) -> float:
        """ζ = c_hp / (2 √(k_hp M_eq)) of the drive's mass stage."""
        d = self.drive_params()
        return d["c_hp"] / (2 * math.sqrt(d["k_hp"] * d["m_eq"]))

    @property
    def bit_stage_damping_ratio(self) -> float:
        """ζ = c_hb / (2 √(k_hb m_pdc)) of the cutter stage (the cutter on k_hb
        against a fixed mass unit)."""
        d = self.slice_params()
        return d["c_hb"] / (2 * math.sqrt(d["k_hb"] * d["m_pdc"]))

    def validate(self) -> None:
        """Types (the config layer) and ranges, before any work."""
        self.check_types("cut config")

        def pos(k):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"invalid input `{k}` = {v}: a finite number > 0")

        # v_t > 0 is the cut's own rule (the engine's drive also runs at rest):
        # the cutter must travel `cut_length`.
        for k in ("v_t", "cut_length", "rock_width", "rock_height", "rmin", "rmax", "depth_of_cut", "cutter_height",
                  "cutter_thickness", "cutter_density", "k_hb", "c_hp", "alpha", "beta", "gamma", "record_every"):
            pos(k)
        if not (isinstance(self.cutters, int) and 1 <= self.cutters <= MAX_CUTTERS):
            raise InputError(f"invalid input `cutters` = {self.cutters}: a whole number of cutters in [1, {MAX_CUTTERS}]")
        if self.cutters > 1 and self.seed + 1000 * (self.cutters - 1) >= 2**32:
            raise InputError(f"invalid input `seed` = {self.seed}: with {self.cutters} cutters the rocks' seeds "
                             f"seed + 1000 k must stay below 2^32")
        if not (0 < self.mu_d_ratio <= 1):
            raise InputError(f"invalid input `mu_d_ratio` = {self.mu_d_ratio}: in (0, 1]")
        if 4 * self.depth_of_cut > self.rock_height:
            raise InputError(f"invalid input `depth_of_cut` = {self.depth_of_cut} m: the rock (`rock_height` = {self.rock_height} m) "
                             f"must be at least 4 x the depth of cut to resolve the cut (at most {self.rock_height / 4} m)")
        if self.cut_length + self.cutter_thickness + 0.004 > self.rock_width:
            raise InputError(
                f"invalid input `cut_length` = {self.cut_length} m: the cutter must stay on the rock "
                f"(at most {self.rock_width - self.cutter_thickness - 0.004:.4f} m for a {self.rock_width} m rock)"
            )
        if self.vertical_mass is not None and not (math.isfinite(self.vertical_mass) and self.vertical_mass > 0):
            raise InputError(f"invalid input `vertical_mass` = {self.vertical_mass} kg: a finite mass > 0 (or none: the cutter's)")
        if self.base not in BASES:
            raise InputError(f"invalid input `base` = {self.base!r}: one of {', '.join(BASES)}")
        if self.base == "quiet":  # the wave speeds of its materials
            for name in (self.matrix,) + ((self.gravel_material,) if self.gravel > 0 else ()):
                macro_moduli(resolve(name))
        if self.axial not in AXIAL_MODES:
            raise InputError(f"invalid input `axial` = {self.axial!r}: one of {', '.join(AXIAL_MODES)}")
        for k in ("k_axial", "c_axial", "k_bit_axial", "c_bit_axial"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"invalid input `{k}` = {v}: a finite number >= 0")
        pos("m_axial")
        if self.axial == "feed" and not (self.feed_rate > 0 and self.k_axial > 0):
            raise InputError(f"invalid input `feed_rate` = {self.feed_rate} m/s with `k_axial` = {self.k_axial}: "
                             "a hook that feeds needs a feed rate > 0 and a string spring > 0")
        if self.drive not in DRIVE_READINGS:
            raise InputError(f"invalid input `drive` = {self.drive!r}: one of {', '.join(DRIVE_READINGS)}")
        if self.start not in DRIVE_STARTS:
            raise InputError(f"invalid input `start` = {self.start!r}: one of {', '.join(DRIVE_STARTS)}")
        if self.rock_damping is not None and not (
                isinstance(self.rock_damping, (int, float)) and 0 <= self.rock_damping < 1):
            raise InputError(f"invalid input `rock_damping` = {self.rock_damping}: a critical-damping ratio in [0, 1) "
                             "(or none: the materials' own damp_n and damp_s)")
        if not (0 < self.back_rake_deg < 45):
            raise InputError(f"invalid input `back_rake_deg` = {self.back_rake_deg}: a back-rake angle in (0, 45) degrees")
        # the flat must leave the face and the underside their ends: δ/cos θ < h and δ/sin θ < w
        t = math.radians(self.back_rake_deg)
        lw_max = min(self.cutter_height / math.sin(t), self.cutter_thickness / math.cos(t))
        if not (isinstance(self.wear_flat, (int, float)) and 0 <= self.wear_flat < lw_max):
            raise InputError(f"invalid input `wear_flat` = {self.wear_flat} m: a length in [0, {lw_max:.4g}) m "
                             "(the flat must fit the cutter's face and underside)")

    def warnings(self) -> list[str]:
        """What the run can do but may not resolve (said before the run and
        kept in the summary)."""
        out = []
        r_mean = 0.5 * (self.rmin + self.rmax)
        if self.depth_of_cut < r_mean:
            out.append(f"depth_of_cut {1e3 * self.depth_of_cut:.3g} mm is below one mean particle radius "
                       f"({1e3 * r_mean:.3g} mm): the groove is not resolved by the particles")
        if self.sleep_speed is not None:
            out.append(f"sleep_speed {self.sleep_speed:.3g} m/s: sleeping changes the cut, not only its cost; at full size "
                       "(T-4, five rocks, 1e-6 m/s) it raised the stick-slip severity by 0.35 (about one rock-to-rock "
                       "spread) and the tensile cracks by about 290; do not compare runs with and without it "
                       "(docs/validation.md, \"Sleeping of quiet rock\")")
        return out


def load_case(spec: str) -> dict:
    """A named case (T-1 … T-4) or a TOML file of CutConfig fields, as a dict
    of fields (with ``name``); unknown keys and wrong types are refused. A
    file's ``model`` key (a :data:`MODELS` name) stands for that model's
    settings (:func:`apply_model`)."""
    if spec in CASES:
        return dict(CASES[spec]) | {"name": spec}
    p = Path(spec)
    if p.suffix != ".toml":
        raise InputError(f"unknown case `{spec}`: {sorted(CASES)} or FILE.toml")
    d = read_toml(p, "case file")
    if "model" in d:
        d = apply_model({k: v for k, v in d.items() if k != "model"}, d["model"])
    CutConfig.from_dict(d, f"case file {p}")  # keys and types checked here, once
    return d | {"name": d.get("name", p.stem)}
