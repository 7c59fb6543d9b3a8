//! The contact laws (SPEC section 2, paper Eq. 1–10): the linear contact
//! with Coulomb slip and dashpots, and the linear parallel bond. The sign
//! conventions are those of the module [`crate::contact`].

use super::{BreakMode, Kin, Law, Pair, PairGeom, BOND_BROKEN};
use crate::material::ContactProps;

/// Linear normal stiffness of a disk–disk contact:
/// `k_n = 2·min(R)·t·E*/(R_i+R_j)`; `inv_l` is `1/(R_i+R_j)`.
#[inline]
pub(crate) fn linear_kn(props: &ContactProps, ri: f64, rj: f64, t: f64, inv_l: f64) -> f64 {
    2.0 * ri.min(rj) * t * props.emod * inv_l
}

/// Bond section: returns (R̄, Ā, Ī).
#[inline]
pub(crate) fn bond_section(props: &ContactProps, ri: f64, rj: f64, t: f64) -> (f64, f64, f64) {
    let rb = props.pb_rmul * ri.min(rj);
    (rb, 2.0 * rb * t, 2.0 / 3.0 * rb * rb * rb * t)
}

/// The linear part: updates `gref`/`fs` history and returns
/// (linear F_n, total normal force, total shear force) on j.
/// `kn` normal stiffness; `mc` reduced mass for the dashpots.
#[inline]
pub(crate) fn linear_law(
    law: &Law<'_>,
    gref: &mut f64,
    fs: &mut f64,
    k: &Kin,
    kn: f64,
    mc: f64,
    bonded: bool,
) -> (f64, f64, f64) {
    let (props, der, dt) = (law.props, law.der, law.dt);
    // Branch-free on purpose: after a force reset the penetration of genesis
    // contacts hovers around zero, and a branch on its sign mispredicts.
    *gref = if k.g >= 0.0 { 0.0 } else { *gref };
    let pen = *gref - k.g;
    let ks = kn * der.inv_kratio;
    let fn_lin = kn * pen.max(0.0);
    let cap = props.fric * fn_lin;
    let mut fs_new = (*fs - ks * k.vs * dt).max(-cap).min(cap);
    *fs = fs_new;
    let mut fn_tot = fn_lin;
    if (props.damp_n > 0.0 || props.damp_s > 0.0) && (pen > 0.0 || bonded) {
        fn_tot -= 2.0 * props.damp_n * (mc * kn).sqrt() * k.vn;
        fs_new -= 2.0 * props.damp_s * (mc * ks).sqrt() * k.vs;
    }
    (fn_lin, fn_tot, fs_new)
}

/// The parallel bond: increments the bond forces and checks strength.
/// Returns the failure mode when the bond breaks (its forces are then zeroed).
///
/// The strength checks are written without divisions: with `Ā = 2R̄t` and
/// `Ī = (2/3)R̄³t`, `σ̄ > σ̄_c` ⇔ `(F̄_n − σ̄_c·Ā)·R̄ + 3β̄·|M̄| > 0`, and
/// `τ̄ > c̄ − σ·tan φ̄` ⇔ `|F̄_s| > c̄·Ā − min(F̄_n, σ̄_c·Ā)·tan φ̄`.
#[inline]
pub(crate) fn bond_law(p: &mut Pair, k: &Kin, wrel: f64, law: &Law<'_>, geom: &PairGeom) -> Option<BreakMode> {
    let (props, der, dt) = (law.props, law.der, law.dt);
    let PairGeom { ri, rj, t, inv_l } = *geom;
    let (rb, area, inertia) = bond_section(props, ri, rj, t);
    let kbn = props.pb_emod * inv_l;
    let kbn_a = kbn * area;
    p.bond_fn += kbn_a * k.vn * dt;
    p.bond_fs -= kbn_a * der.inv_pb_kratio * k.vs * dt;
    p.bond_m -= kbn * inertia * wrel * dt;
    let ten_a = props.pb_ten * area;
    let mode = if (p.bond_fn - ten_a) * rb + 3.0 * props.pb_mcf * p.bond_m.abs() > 0.0 {
        Some(BreakMode::Tension)
    } else {
        let strength = props.pb_coh * area - p.bond_fn.min(ten_a) * der.tan_fa;
        (p.bond_fs.abs() > strength).then_some(BreakMode::Shear)
    };
    if mode.is_some() {
        p.bond = BOND_BROKEN;
        p.bond_fn = 0.0;
        p.bond_fs = 0.0;
        p.bond_m = 0.0;
    }
    mode
}
