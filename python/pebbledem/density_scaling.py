"""Explicit density (mass) scaling helpers (SPEC 3): every factor is an input,
reported in every result."""

from __future__ import annotations

__all__ = ["dt_matching_density_scale"]


def dt_matching_density_scale(matrix, gravel) -> float:
    """The density factor that gives gravel disks the critical time step of
    matrix disks of the same size (at least 1).

    A disk's stable step is ``√(m/Σk)``; its stiffnesses scale with the
    contact and bond moduli ``E* + Ē*``, its mass with the density, so the
    factor is ``((E*+Ē*)_g/ρ_g) / ((E*+Ē*)_m/ρ_m)``. Raising the stiff
    gravel's inertia to it lets a quasi-static test of a pebbled sample run
    at the matrix's time step (2.4 times larger for the calibrated
    presets) instead of the gravel's."""
    def rate(m):
        return (m.emod + m.pb_emod) / m.density

    return max(1.0, rate(gravel) / rate(matrix))
