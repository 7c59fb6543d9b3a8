"""What a lab test's curve and final state measure: the secant modulus and
Poisson's ratio at half the peak, cracks by mode and material, fragments."""

from __future__ import annotations

import numpy as np

from ..fragments import fragments
from ..sample import GRAVEL, MATRIX

__all__ = ["secant", "crack_counts", "fragment_stats"]


def secant(strain: np.ndarray, stress: np.ndarray, lateral: np.ndarray, peak: float) -> tuple[float, float, float]:
    """(E, ν, ε) at the first crossing of 0.5·peak, linearly interpolated."""
    half = 0.5 * peak
    k = int(np.argmax(stress >= half))
    if k == 0:
        return float("nan"), float("nan"), float("nan")
    f = (half - stress[k - 1]) / (stress[k] - stress[k - 1])
    e = strain[k - 1] + f * (strain[k] - strain[k - 1])
    lat = lateral[k - 1] + f * (lateral[k] - lateral[k - 1])
    # Axial strain is compression-positive and lateral strain extension-positive.
    return half / e, lat / e, e


def crack_counts(breaks: dict) -> dict[str, int]:
    """Broken bonds by material pair (matrix, interface, gravel) and mode
    (tensile, shear), keys ``<pair>_<mode>``."""
    mi, mj = breaks["mat_i"], breaks["mat_j"]
    pair = np.where((mi == MATRIX) & (mj == MATRIX), "matrix", np.where((mi == GRAVEL) & (mj == GRAVEL), "gravel", "interface"))
    return {
        f"{kind}_{mode}": int(np.sum((pair == kind) & (breaks["mode"] == code)))
        for kind in ("matrix", "interface", "gravel")
        for mode, code in (("tensile", 0), ("shear", 1))
    }


def fragment_stats(sim) -> tuple[np.ndarray, np.ndarray]:
    """(cluster id of each particle, cluster sizes) of ``sim``'s intact bonds."""
    b = sim.bonds()
    ok = b["state"] == 1
    frag = fragments(sim.particles, b["i"][ok], b["j"][ok])
    return frag, np.bincount(frag)
