"""Lab tests beyond UCS (docs/ucs.md): the Brazilian disc, direct tension and
the biaxial (confined) compression series with its Mohr–Coulomb envelope.

The package: ``config`` (inputs), ``common`` (sample, stress averaging,
files), ``brazilian``, ``tension``, ``biaxial``.
"""

from .._lazy import lazy_exports

#: Public names and the submodule that defines each (imported on first use).
_EXPORTS = {
    "BrazilianConfig": ".config", "TensionConfig": ".config", "BiaxialConfig": ".config", "LabResult": ".common",
    "run_brazilian": ".brazilian", "run_tension": ".tension", "run_biaxial": ".biaxial", "run_biaxial_series": ".biaxial",
    "mohr_coulomb": ".biaxial", "disc_stress": ".brazilian", "centre_average": ".brazilian",
}

__all__ = sorted(_EXPORTS)
__getattr__ = lazy_exports(__name__, _EXPORTS)
