"""Field drilling logs: read LAS/CSV, split into sections, reduce to statistics
(SPEC 9, paper section 5, Table 6, Fig. 19).

Curves are found by mnemonic through a case-insensitive alias table that the
user can extend; units are read from the file and converted to SI once, here
(depth m, WOB N, ROP m/s, torque N·m, rotary speed rad/s, hookload N). Null
values (−999.25 and the file's own NULL) become missing; rows are checked for
depth order. Reports use drilling units (kN, m/h, kN·m, rpm).

Statistics per section (rows with ``top ≤ depth < base``; the last section
includes its base): sample count, length, mean / standard deviation
(sample, ddof = 1) / coefficient of variation of WOB, mean ROP (and torque,
RPM, hookload when present), ROP enhancement against a baseline section, and
the drilling hours implied by length / mean ROP. A statistic with no valid
sample is an error naming the section and the curve, never a NaN.

The package: ``log`` (reading), ``sections``, ``reduce`` (statistics, Table 6,
reductions, the comparison with the simulation), ``output``, ``figures``.
"""

from .._lazy import lazy_exports

#: Public names and the submodule that defines each (imported on first use).
_EXPORTS = {
    "ALIASES": ".log", "UNITS": ".log", "REPORT": ".log", "LAS_NULL": ".log", "Log": ".log",
    "read_log": ".log", "read_las": ".log", "read_csv": ".log", "Section": ".sections",
    "parse_section": ".sections", "load_sections": ".sections", "reduce_sections": ".reduce",
    "TABLE6": ".reduce", "reference_table": ".reduce", "rolling": ".reduce", "increments": ".reduce",
    "on_bottom": ".reduce", "ON_BOTTOM_TOLERANCE_M": ".reduce", "WOB_THRESHOLD_N": ".reduce", "STAND_M": ".reduce",
    "INDEXES": ".log", "las_data_sections": ".log", "reductions": ".reduce", "compare": ".reduce", "check_options": ".reduce",
    "plot_log": ".figures", "write_field": ".output",
}

__all__ = sorted(_EXPORTS)
__getattr__ = lazy_exports(__name__, _EXPORTS)
