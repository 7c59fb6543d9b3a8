"""PDC cutting of a pebbled-sandstone rock under a spring–mass drive, Stribeck
friction and composite impact loads (paper section 4, SPEC 7–8).

The cutter is a rigid, translation-only polygon (16 mm × 8 mm, density
3200 kg/m³, cutting face tilted back by the 15° back-rake angle) whose faces
contact the disks with the disks' own linear law and Stribeck friction
(Eq. 12). Horizontally it is pulled by the two-stage drive chain (driving
point at v_t, k_hp/c_hp, M_eq, k_hb/c_hb, paper Table 3), integrated exactly
(see ``pebbledem-core/src/drive.rs``); vertically it is pressed by the weight on
bit, directly or through an axial drill-string stage; several cutters, each
on its own rock, can ride one bit; the composite impact (Eq. 13) adds ``(q·F_wob/2)(1 + sin 2πft)`` on both
axes. Stick–slip thus comes from the drive's compliance, not from a prescribed
cutter speed. A kinematic mode (constant speed and depth, a scratch test) is
there too.

Mass scaling multiplies the *rock's* particle densities (not the cutter's nor
the chain's) to allow a larger time step; it is explicit (``mass_scaling``)
and reported in every result.

The package: ``config`` (inputs, cases, the quick size), ``run`` (one cut),
``metrics`` (what a cut measures), ``output`` (files), ``figures``, ``cases``
(T-1 … T-4 on several rocks), ``claims`` (the paper's section-4 claims judged
on those ensembles; the report's verdicts build on them in
:mod:`pebbledem.paper.claims`), ``scratch`` (the scratch study), ``base``
(what holds the rock).
"""

from .._lazy import lazy_exports

#: Public names and the submodule that defines each (imported on first use).
_EXPORTS = {
    "CutConfig": ".config", "CASES": ".config", "QUICK": ".config", "MEDIUM": ".config", "SIZES": ".config",
    "BRITTLE_CUT": ".config", "load_case": ".config",
    "LINE_LOADS": ".config", "MAX_CUTTERS": ".config", "MODELS": ".config", "apply_model": ".config", "bit_rocks": ".run",
    "run_cut": ".run", "with_dashpots": ".run",
    "cutter_vertices": ".run", "SurfaceProfile": ".metrics",
    "stick_stats": ".metrics", "flight_stats": ".metrics", "SERIES": ".metrics", "summarise": ".metrics", "run_cases": ".cases",
    "TABLE_KEYS": ".cases", "CHECKPOINT": ".cases", "in_progress": ".cases",
}

__all__ = sorted(_EXPORTS)
__getattr__ = lazy_exports(__name__, _EXPORTS)
