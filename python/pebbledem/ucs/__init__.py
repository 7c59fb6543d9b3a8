"""Uniaxial compression (UCS) tests of bonded samples (SPEC 6, paper section 3.2).

Two frictionless platens, wider than the sample, close on it: their speed ramps
linearly from 0 to ``platen_velocity`` (each) over ``ramp_steps`` steps, then
stays constant. Measured every ``record_every`` steps:

- axial stress ``σ = (F_top − F_bottom)/2 / (W·t)`` (compression positive),
  W the initial sample width;
- axial strain ``ε_a = (H₀ − gap)/H₀`` from the platen gap;
- lateral strain ``ε_l = (w − w₀)/w₀`` from *gauge* disks: the disks within
  2·R_max of the left and right faces in the middle third of the height, ``w``
  the distance between the mean x of the two groups.

The run stops once the stress has fallen below ``stop_fraction`` of its peak
after the peak, or at ``max_strain``. From the curve: UCS = peak stress;
Young's modulus **E = secant at 50% of the peak** (σ₅₀/ε_a at the first record
where σ ≥ 0.5·UCS, interpolated); Poisson's ratio ν = ε_l/ε_a at that same
point. Cracks are the broken bonds, by mode and by material pair; fragments are
the connected clusters of intact bonds.

The package: ``config`` (inputs), ``run`` (the test), ``metrics`` (what the
curve measures), ``output`` (files), ``figures``.
"""

from .._lazy import lazy_exports

#: Public names and the submodule that defines each (imported on first use).
_EXPORTS = {
    "UcsConfig": ".config", "DEFAULT_PLATEN_VELOCITY": ".config", "QUASI_STATIC_VELOCITY": ".config",
    "UcsResult": ".metrics", "run_ucs": ".run", "quasi_static_ratio": ".run", "plot_curve": ".figures",
    "plot_failure": ".figures", "fragments": "..fragments", "dt_matching_density_scale": "..scaling",
}

__all__ = sorted(_EXPORTS)
__getattr__ = lazy_exports(__name__, _EXPORTS)
