"""Inputs of a UCS test: :class:`UcsConfig` and the platen-velocity constants
(light: the command line builds its help from these defaults)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._core import InputError
from ..config import Config
from ..params import param

__all__ = ["SpecimenConfig", "UcsConfig", "DEFAULT_PLATEN_VELOCITY", "QUASI_STATIC_VELOCITY"]


#: Largest platen velocity (each, m/s) we call quasi-static for a 0.3–0.5 mm
#: sandstone core; above it `run_ucs` warns with the ratio (see docs/ucs.md).
QUASI_STATIC_VELOCITY = 0.1


#: Default platen velocity (each, m/s): halving it changes the peak of the
#: 50 × 100 mm sandstone core by 1.2% (docs/ucs.md, benches/ucs.py quasistatic).
DEFAULT_PLATEN_VELOCITY = 0.025


@dataclass
class SpecimenConfig(Config):
    """Where a lab test's sample comes from (the UCS test and the tests of
    :mod:`pebbledem.lab` share these): a saved one, or one generated from
    the materials, the gravel content and the seed."""

    material: str = "sandstone"  #: matrix material: preset or FILE.toml[:NAME]
    gravel: float = 0.0  #: gravel content of a generated sample
    sample: str | None = None  #: a saved sample (HDF5) instead of a generated one
    gravel_material: str = "gravel"  #: gravel material of a generated sample
    interface: str = "interface"  #: matrix–gravel contacts of a generated sample: preset or FILE.toml[:NAME]
    allow_strong_interface: bool = False  #: allow an interface stiffer or stronger than both neighbours
    seed: int = 1
    threads: int = param("threads")
    #: The critical step the automatic time step follows (the jobs' default
    #: ``system``, :data:`pebbledem.params.JOB_DEFAULTS`).
    critical_step: str = param("critical_step")
    #: A user time step (s) instead of the automatic one; refused above the
    #: critical step times the safety factor (0.8). None: automatic.
    dt: float | None = param("dt")

    def sample_config(self, width: float, height: float, thickness: float = 1.0):
        """The :class:`~pebbledem.sample.SampleConfig` of a generated
        ``width × height`` sample from these fields."""
        from ..sample import SampleConfig

        return SampleConfig(width=width, height=height, gravel=self.gravel, matrix=self.material,
                            gravel_material=self.gravel_material, interface=self.interface,
                            allow_strong_interface=self.allow_strong_interface, thickness=thickness, seed=self.seed,
                            threads=self.threads)


@dataclass
class UcsConfig(SpecimenConfig):
    """Inputs of a UCS test (SI)."""

    width: float = 0.05
    height: float = 0.10
    platen_velocity: float = DEFAULT_PLATEN_VELOCITY  #: m/s, each platen
    ramp_steps: int = 8000  #: steps over which the platen speed ramps up from 0
    local_damping: float = param("local_damping")
    stop_fraction: float = 0.8  #: stop when σ < stop_fraction · peak after the peak
    max_strain: float = 0.05
    record_every: int = 100  #: steps between curve rows
    vtk_every: int = 0  #: steps between VTK frames (0: initial and final frames only)
    #: Density factor of the gravel material only (explicit mass scaling for
    #: quasi-static work, SPEC 3; reported). See :func:`dt_matching_density_scale`.
    gravel_density_scale: float = 1.0

    def validate(self) -> None:
        """Types (the config layer) and ranges, before any work."""
        self.check_types("ucs config")
        if not (math.isfinite(self.gravel_density_scale) and 1 <= self.gravel_density_scale <= 100):
            raise InputError(f"invalid input `gravel_density_scale` = {self.gravel_density_scale}: a number in [1, 100]")
        if not (self.platen_velocity > 0 and math.isfinite(self.platen_velocity)):
            raise InputError(f"invalid input `platen_velocity` = {self.platen_velocity}: a finite number > 0 (m/s)")
        if not (0 < self.stop_fraction < 1):
            raise InputError(f"invalid input `stop_fraction` = {self.stop_fraction}: a number in (0, 1)")
        if not (0 < self.max_strain < 0.5):
            raise InputError(f"invalid input `max_strain` = {self.max_strain}: a number in (0, 0.5)")
        if self.ramp_steps < 0 or self.record_every < 1 or self.vtk_every < 0:
            raise InputError("invalid input: `ramp_steps` >= 0, `record_every` >= 1, `vtk_every` >= 0")
