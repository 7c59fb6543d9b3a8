//! Contact kernels: the linear contact with Coulomb slip and dashpots, and the
//! linear parallel bond (SPEC section 2, paper Eq. 1–10).
//!
//! Sign conventions, for a pair (i, j) with i < j:
//! - `n` is the unit normal from i to j, `t = (-n_y, n_x)` the tangent;
//! - the gap `g = d − (R_i + R_j)` is negative when the disks overlap;
//! - every stored force is the force **on j** (i feels the opposite);
//!   `fn` components are along `n` (positive pushes j away from i), `fs`
//!   components along `t`;
//! - the bond normal force `bond_fn` is positive in tension (it pulls j
//!   towards i) and the bond moment `bond_m` acts on j (i feels −`bond_m`).
//!
//! Linear part, absolute form with a per-contact reference gap `gref ≤ 0`:
//! `F_n = k_n·max(0, gref − g)`. `gref` is 0 for a fresh contact; resetting
//! contact forces sets `gref = g` so that a packing's genesis overlaps carry
//! no force, and `gref` returns to 0 once the disks separate. Shear is
//! incremental, `ΔF_s = −k_s·δ̇_s·Δt`, capped by `|F_s| ≤ μ·F_n`.
//! Dashpots `F^d = −2β·sqrt(m_c·k)·δ̇` act while the linear part is active
//! or the bond is intact.
//!
//! Parallel bond: `ΔF̄_n = k̄_n·Ā·δ̇_n·Δt`, `ΔF̄_s = −k̄_s·Ā·δ̇_s·Δt`,
//! `ΔM̄ = −k̄_n·Ī·(ω_j − ω_i)·Δt`; `σ̄ = F̄_n/Ā + β̄·|M̄|·R̄/Ī`, `τ̄ = |F̄_s|/Ā`;
//! tensile break when `σ̄ > σ̄_c`, else shear break when
//! `τ̄ > c̄ − min(F̄_n/Ā, σ̄_c)·tan φ̄`.

use crate::material::{ContactProps, Derived};

/// Bond state of a pair.
pub const BOND_NONE: u8 = 0;
/// The pair carries an intact parallel bond.
pub const BOND_INTACT: u8 = 1;
/// The pair carried a bond that broke.
pub const BOND_BROKEN: u8 = 2;

/// How a bond broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BreakMode {
    /// σ̄ exceeded σ̄_c.
    Tension,
    /// τ̄ exceeded the Mohr–Coulomb shear strength.
    Shear,
}

/// One broken bond, as logged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreakEvent {
    /// Step counter when it broke.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Contact point (m).
    pub pos: [f64; 2],
    /// Mode of failure.
    pub mode: BreakMode,
    /// The two particles (i < j).
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Material of i.
    pub mat_i: u8,
    /// Material of j.
    pub mat_j: u8,
}

/// A candidate pair with its history and this step's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// First particle (i < j).
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Bond state (`BOND_*`).
    pub bond: u8,
    /// Reference gap of the linear part (m, ≤ 0).
    pub gref: f64,
    /// Linear shear force on j along t (N).
    pub fs: f64,
    /// Bond normal force (N, tension positive).
    pub bond_fn: f64,
    /// Bond shear force on j along t (N).
    pub bond_fs: f64,
    /// Bond moment on j (N·m).
    pub bond_m: f64,
    /// Output: linear normal force of this step (N, ≥ 0).
    pub lin_fn: f64,
}

/// Output of one pair in one step, kept apart from the history so that the
/// gather pass reads 32 bytes per pair: total force on j `[fx, fy]` (N),
/// moment on i and moment on j (N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairOut {
    /// Total force on j (i feels the opposite), N.
    pub f: [f64; 2],
    /// Moment on i, N·m.
    pub ti: f64,
    /// Moment on j, N·m.
    pub tj: f64,
}

impl Pair {
    /// A fresh, unbonded pair.
    pub fn new(i: u32, j: u32) -> Self {
        Pair { i, j, bond: BOND_NONE, gref: 0.0, fs: 0.0, bond_fn: 0.0, bond_fs: 0.0, bond_m: 0.0, lin_fn: 0.0 }
    }

    /// Sort key (i, j).
    #[inline]
    pub fn key(&self) -> u64 {
        ((self.i as u64) << 32) | self.j as u64
    }
}

/// Geometry and kinematics of one contact, as the kernels need them.
pub(crate) struct Kin {
    /// Gap (m).
    pub g: f64,
    /// Normal relative velocity δ̇_n (positive separating).
    pub vn: f64,
    /// Tangential relative velocity δ̇_s at the contact point.
    pub vs: f64,
}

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
    gref: &mut f64,
    fs: &mut f64,
    k: &Kin,
    dt: f64,
    kn: f64,
    props: &ContactProps,
    der: &Derived,
    mc: f64,
    bonded: bool,
) -> (f64, f64, f64) {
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
pub(crate) fn bond_law(
    p: &mut Pair,
    k: &Kin,
    wrel: f64,
    dt: f64,
    props: &ContactProps,
    der: &Derived,
    ri: f64,
    rj: f64,
    t: f64,
    inv_l: f64,
) -> Option<BreakMode> {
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
