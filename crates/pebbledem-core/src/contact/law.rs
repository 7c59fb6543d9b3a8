//! The contact laws (SPEC section 2, paper Eq. 1–10): the linear contact
//! with Coulomb slip and dashpots, and the linear parallel bond. The sign
//! conventions are those of the module [`crate::contact`].
//!
//! Both laws are pure functions of values ([`linear`], [`bond`]): no branch,
//! only selects, so that the block kernel of [`super::disk_disk`] runs them
//! lane by lane in vector registers, and the one-contact kernels (walls, the
//! reference disk–disk kernel) run the same operations in the same order.

use super::lanes::Lane;
#[cfg(test)]
use super::{BreakMode, Pair, BOND_BROKEN};
use super::{Kin, Law, PairGeom};
#[cfg(test)]
use crate::material::ContactProps;

/// Linear normal stiffness of a disk–disk contact:
/// `k_n = 2·min(R)·t·E*/(R_i+R_j)`; `inv_l` is `1/(R_i+R_j)`.
#[inline(always)]
pub(crate) fn linear_kn<V: Lane>(emod: V, ri: V, rj: V, t: V, inv_l: V) -> V {
    V::splat(2.0) * ri.min(rj) * t * emod * inv_l
}

/// Bond section: returns (R̄, Ā, Ī) for the radius multiplier λ̄.
#[inline(always)]
pub(crate) fn bond_section<V: Lane>(rmul: V, ri: V, rj: V, t: V) -> (V, V, V) {
    let rb = rmul * ri.min(rj);
    (rb, V::splat(2.0) * rb * t, V::splat(2.0 / 3.0) * rb * rb * rb * t)
}

/// What the linear law of one contact reads besides its history.
#[derive(Clone, Copy)]
pub(crate) struct LinearConst<V> {
    /// Normal stiffness k_n (N/m).
    pub kn: V,
    /// 1/κ* (k_s = k_n/κ*).
    pub inv_kratio: V,
    /// Friction coefficient μ.
    pub fric: V,
    /// Normal dashpot ratio β_n.
    pub damp_n: V,
    /// Shear dashpot ratio β_s.
    pub damp_s: V,
    /// Reduced mass of the dashpots (kg; 0 without dashpots).
    pub mc: V,
    /// Time step (s).
    pub dt: V,
}

/// The linear law's new history and forces.
#[derive(Clone, Copy)]
pub(crate) struct LinearOut<V> {
    /// Reference gap after the step.
    pub gref: V,
    /// Shear history after the step.
    pub fs: V,
    /// Linear normal force F_n (≥ 0).
    pub fn_lin: V,
    /// Total normal force, dashpot included.
    pub fn_tot: V,
    /// Total shear force, dashpot included.
    pub fs_tot: V,
}

/// The linear part on values: history `gref`, `fs` in, new history and
/// forces out. `DAMP = false` leaves the dashpot terms out, which gives the
/// same bits whenever both ratios are zero (the caller's promise).
#[inline(always)]
pub(crate) fn linear<V: Lane, const DAMP: bool>(
    c: &LinearConst<V>,
    gref: V,
    fs: V,
    k: &Kin<V>,
    bonded: V::Mask,
) -> LinearOut<V> {
    let zero = V::splat(0.0);
    // Branch-free on purpose: after a force reset the penetration of genesis
    // contacts hovers around zero, and a branch on its sign mispredicts.
    let gref = V::select(k.g.ge(zero), zero, gref);
    let pen = gref - k.g;
    let kn = c.kn;
    let ks = kn * c.inv_kratio;
    let fn_lin = kn * pen.max(zero);
    let cap = c.fric * fn_lin;
    let fs_new = (fs - ks * k.vs * c.dt).max(-cap).min(cap);
    let (mut fn_tot, mut fs_tot) = (fn_lin, fs_new);
    if DAMP {
        let on = (c.damp_n.gt(zero) | c.damp_s.gt(zero)) & (pen.gt(zero) | bonded);
        let two = V::splat(2.0);
        let dn = fn_lin - two * c.damp_n * (c.mc * kn).sqrt() * k.vn;
        let ds = fs_new - two * c.damp_s * (c.mc * ks).sqrt() * k.vs;
        fn_tot = V::select(on, dn, fn_tot);
        fs_tot = V::select(on, ds, fs_tot);
    }
    LinearOut { gref, fs: fs_new, fn_lin, fn_tot, fs_tot }
}

/// The energy one step of the linear law dissipates, as (friction slip,
/// dashpots), from the shear history `fs0` it started from and its output
/// `o`. Slip is the work of the shear force over the step's tangential
/// increment, by the trapezoid rule, less the change of the spring's stored
/// energy `F_s²/(2k_s)`: with the trial force `F* = F_s0 − k_s·δ̇_s·Δt`
/// (the increment is `(F* − F_s0)/k_s`) that is
/// `(F_s0 + F_s)·(F* − F_s)/(2k_s)`, zero when the cap was not reached, and
/// `F_s0²/(2k_s)` when a contact opens (the cap falls to zero). The dashpots
/// dissipate `(c_n·δ̇_n² + c_s·δ̇_s²)·Δt` while they act.
#[inline(always)]
pub(crate) fn linear_dissipation<V: Lane, const DAMP: bool>(
    c: &LinearConst<V>,
    fs0: V,
    k: &Kin<V>,
    o: &LinearOut<V>,
    bonded: V::Mask,
) -> (V, V) {
    let zero = V::splat(0.0);
    let ks = c.kn * c.inv_kratio;
    let trial = fs0 - ks * k.vs * c.dt;
    let slip = (fs0 + o.fs) * (trial - o.fs) / (V::splat(2.0) * ks);
    if !DAMP {
        return (slip, zero);
    }
    let pen = o.gref - k.g;
    let on = (c.damp_n.gt(zero) | c.damp_s.gt(zero)) & (pen.gt(zero) | bonded);
    let two = V::splat(2.0);
    let cn = two * c.damp_n * (c.mc * c.kn).sqrt();
    // (no shear dashpot on any lane: its term is +0 and is left out, the
    // same sum, as cn·δ̇_n² ≥ 0)
    let normal = cn * k.vn * k.vn;
    let sum = if V::any(c.damp_s.gt(zero)) {
        let cs = two * c.damp_s * (c.mc * ks).sqrt();
        normal + cs * k.vs * k.vs
    } else {
        normal
    };
    (slip, V::keep(on, sum * c.dt))
}

/// Rolling resistance on values (Iwashita & Oda 1998; the elastic–plastic
/// spring of Ai, Chen, Rotter & Ooi 2011, without its dashpot): the rolling
/// moment `M_r` on j grows as `−k_r·(ω_j − ω_i)·Δt` and is capped at
/// `μ_r·R̄·F_n`. `wrel` is ω_j − ω_i, `limit` the cap (zero once the contact
/// carries no normal force). Returns the new moment and the energy the step
/// dissipated by rolling slip, `(M_r0 + M_r)·(M* − M_r)/(2k_r)` with `M*`
/// the trial moment: the form of [`linear_dissipation`]'s slip, zero while
/// the cap is not reached and the whole spring's `M_r0²/(2k_r)` when the
/// cap falls to zero.
#[inline(always)]
pub(crate) fn rolling<V: Lane>(mr0: V, kr: V, wrel: V, dt: V, limit: V) -> (V, V) {
    let trial = mr0 - kr * wrel * dt;
    let mr = trial.max(-limit).min(limit);
    (mr, (mr0 + mr) * (trial - mr) / (V::splat(2.0) * kr))
}

/// The rolling stiffness `k_r = k_s·R̄²` and the rolling radius
/// `R̄ = R_i·R_j/(R_i + R_j)` of a contact with linear shear stiffness `ks`
/// (`inv_l` = 1/(R_i + R_j)); a disk on a wall has `R̄ = R`.
#[inline(always)]
pub(crate) fn rolling_stiffness<V: Lane>(ks: V, ri: V, rj: V, inv_l: V) -> (V, V) {
    let rbar = ri * rj * inv_l;
    (ks * rbar * rbar, rbar)
}

/// Strain energy of a linear contact with normal force `fn_lin`, shear
/// force `fs` and normal stiffness `kn`: `F_n²/(2k_n) + F_s²/(2k_s)` (J).
#[inline]
pub(crate) fn linear_strain(fn_lin: f64, fs: f64, kn: f64, inv_kratio: f64) -> f64 {
    let ks = kn * inv_kratio;
    fn_lin * fn_lin / (2.0 * kn) + fs * fs / (2.0 * ks)
}

/// Strain energy of a parallel bond with forces `fb_n`, `fb_s` and moment
/// `mb` (J): `F̄_n²/(2k̄_nĀ) + F̄_s²/(2k̄_sĀ) + M̄²/(2k̄_nĪ)`; zero for a bond
/// without stiffness.
#[inline(always)]
pub(crate) fn bond_strain<V: Lane>(c: &BondConst<V>, fb_n: V, fb_s: V, mb: V) -> V {
    let kna = c.kbn * c.area;
    let ksa = kna * c.inv_pb_kratio;
    let kni = c.kbn * c.inertia;
    let two = V::splat(2.0);
    let e = fb_n * fb_n / (two * kna) + fb_s * fb_s / (two * ksa) + mb * mb / (two * kni);
    V::keep(c.kbn.gt(V::splat(0.0)), e)
}

/// The linear part with the history in place: returns
/// (linear F_n, total normal force, total shear force) on j, and the energy
/// the step dissipated ([`linear_dissipation`]: slip, dashpots).
#[inline]
pub(crate) fn linear_law(
    law: &Law<'_>,
    gref: &mut f64,
    fs: &mut f64,
    k: &Kin,
    kn: f64,
    mc: f64,
    bonded: bool,
) -> (f64, f64, f64, [f64; 2]) {
    let (props, der) = (law.props, law.der);
    let c = LinearConst {
        kn,
        inv_kratio: der.inv_kratio,
        fric: props.fric,
        damp_n: props.damp_n,
        damp_s: props.damp_s,
        mc,
        dt: law.dt,
    };
    let fs0 = *fs;
    let o = linear::<f64, true>(&c, *gref, fs0, k, bonded);
    (*gref, *fs) = (o.gref, o.fs);
    let (slip, dash) = linear_dissipation::<f64, true>(&c, fs0, k, &o, bonded);
    (o.fn_lin, o.fn_tot, o.fs_tot, [slip, dash])
}

/// What the bond law of one pair reads besides its history.
#[derive(Clone, Copy)]
pub(crate) struct BondConst<V> {
    /// Bond normal stiffness per area k̄_n = Ē*/L (Pa/m).
    pub kbn: V,
    /// 1/κ̄*.
    pub inv_pb_kratio: V,
    /// Bond radius R̄ (m).
    pub rb: V,
    /// Ā (m²).
    pub area: V,
    /// Ī (m⁴).
    pub inertia: V,
    /// σ̄_c (Pa).
    pub ten: V,
    /// c̄ (Pa).
    pub coh: V,
    /// β̄.
    pub mcf: V,
    /// tan φ̄.
    pub tan_fa: V,
    /// Time step (s).
    pub dt: V,
}

/// The bond's new forces and whether it broke (`tension` first: a bond
/// that fails both ways breaks in tension).
#[derive(Clone, Copy)]
pub(crate) struct BondOut<V: Lane> {
    /// F̄_n after the increment (N, tension positive).
    pub fb_n: V,
    /// F̄_s after the increment (N).
    pub fb_s: V,
    /// M̄ after the increment (N·m).
    pub mb: V,
    /// σ̄ > σ̄_c.
    pub tension: V::Mask,
    /// Not `tension`, and τ̄ above the Mohr–Coulomb strength.
    pub shear: V::Mask,
}

/// The parallel bond on values: increments the bond forces and checks
/// strength (the forces returned are those before any break).
///
/// The strength checks are written without divisions: with `Ā = 2R̄t` and
/// `Ī = (2/3)R̄³t`, `σ̄ > σ̄_c` ⇔ `(F̄_n − σ̄_c·Ā)·R̄ + 3β̄·|M̄| > 0`, and
/// `τ̄ > c̄ − σ·tan φ̄` ⇔ `|F̄_s| > c̄·Ā − min(F̄_n, σ̄_c·Ā)·tan φ̄`.
#[inline(always)]
pub(crate) fn bond<V: Lane>(c: &BondConst<V>, fb_n: V, fb_s: V, mb: V, k: &Kin<V>, wrel: V) -> BondOut<V> {
    let kbn_a = c.kbn * c.area;
    let fb_n = fb_n + kbn_a * k.vn * c.dt;
    let fb_s = fb_s - kbn_a * c.inv_pb_kratio * k.vs * c.dt;
    let mb = mb - c.kbn * c.inertia * wrel * c.dt;
    let ten_a = c.ten * c.area;
    let tension = ((fb_n - ten_a) * c.rb + V::splat(3.0) * c.mcf * mb.abs()).gt(V::splat(0.0));
    let strength = c.coh * c.area - fb_n.min(ten_a) * c.tan_fa;
    let shear = !tension & fb_s.abs().gt(strength);
    BondOut { fb_n, fb_s, mb, tension, shear }
}

/// The softening length of a bond as a ratio to its elastic one,
/// `r_f = max(1, 2·G_f·k̄_n/σ̄_c²)`: in pure tension the bond carries
/// `σ̄_c` at the opening `δ_c = σ̄_c/k̄_n`, then softens linearly to zero at
/// `r_f·δ_c`, so that the whole curve encloses `G_f` per unit area. 1 (no
/// softening: today's brittle bond) when `G_f` is at most the elastic energy
/// at the peak, `σ̄_c²/(2k̄_n)`, or the bond has no tensile strength.
#[inline(always)]
pub(crate) fn soft_ratio<V: Lane>(gf: V, kbn: V, ten: V) -> V {
    let one = V::splat(1.0);
    let rf = V::splat(2.0) * gf * kbn / (ten * ten);
    V::select(ten.gt(V::splat(0.0)) & rf.gt(one), rf, one)
}

/// Damage `D(κ) = 1 − (r_f − κ)/((r_f − 1)·κ)` of a softening bond with
/// damage driver `κ` (0 up to κ = 1, 1 at κ = r_f): with it the bond
/// carries `(1 − D)·k·δ`, which falls linearly from the peak to zero as κ
/// goes from 1 to `r_f`, and unloads along the secant `(1 − D)·k`.
#[inline(always)]
pub(crate) fn damage<V: Lane>(kappa: V, rf: V) -> V {
    let one = V::splat(1.0);
    let d = one - (rf - kappa) / ((rf - one) * kappa);
    V::select(kappa.gt(one), d.max(V::splat(0.0)).min(one), V::splat(0.0))
}

/// The factor on a pair's dashpot ratios: `√(1 − D)` for a damaged bond
/// (`soft`: a softening bond, D its damage at the step's start) whose disks
/// are out of touch (no penetration, `gref − g ≤ 0` with `gref` as the
/// linear part reads it), so that the dashpot `2β√(m_c k)` follows the
/// stiffness `(1 − D)k` the bond has left and vanishes with it; 1
/// otherwise (touching: the linear part's stiffness is there). Without it
/// a bond stretched far past its peak kept the full dashpot acting through
/// the long lever arm `R + g/2` of the open pair, and explicit integration
/// blew up.
#[inline(always)]
pub(crate) fn damped_ratio<V: Lane>(soft: V::Mask, d: V, gref: V, g: V) -> V {
    let zero = V::splat(0.0);
    let pen = V::select(g.ge(zero), zero, gref) - g;
    V::select(soft & !pen.gt(zero), (V::splat(1.0) - d).sqrt(), V::splat(1.0))
}

/// A softening bond's step, after [`bond`] has incremented its undamaged
/// forces: the damage driver after the step, the damage before and after,
/// whether it broke (κ reached `r_f`) and whether in tension.
#[derive(Clone, Copy)]
pub(crate) struct SoftOut<V: Lane> {
    /// κ after the step.
    pub kappa: V,
    /// D before the step.
    pub d_old: V,
    /// D after the step.
    pub d_new: V,
    /// κ reached `r_f`: the bond is gone.
    pub broke: V::Mask,
    /// The tensile ratio led the shear ratio (the break's mode).
    pub tension: V::Mask,
}

/// Softening (the bond's fracture energy, [`soft_ratio`]): the damage
/// driver is the largest ratio of stress to strength so far, in tension
/// `σ̄/σ̄_c` with `σ̄ = F̄_n/Ā + β̄·|M̄|·R̄/Ī` and in shear `τ̄/(c̄ − min(σ_n, σ̄_c)·tan φ̄)`
/// (infinite when that strength is gone), both of the undamaged forces
/// `b`; `kappa0` the driver before the step; `damaged`: whether some lane's
/// `kappa0` exceeds 1 (false: D before the step is 0 on every lane, and is
/// not computed).
#[inline(always)]
pub(crate) fn soften<V: Lane>(c: &BondConst<V>, rf: V, b: &BondOut<V>, kappa0: V, damaged: bool) -> SoftOut<V> {
    let zero = V::splat(0.0);
    let ten_a = c.ten * c.area;
    let rt = (b.fb_n * c.rb + V::splat(3.0) * c.mcf * b.mb.abs()) / (ten_a * c.rb);
    let strength = c.coh * c.area - b.fb_n.min(ten_a) * c.tan_fa;
    let rs = V::select(strength.gt(zero), b.fb_s.abs() / strength, V::splat(f64::INFINITY));
    // (to the f32 the pair keeps, so that the damage after this step is the
    // damage the next one starts from)
    let k = kappa0.max(rt.max(rs)).to_array();
    let kappa = V::from_fn(|q| f64::from(k[q] as f32));
    let one = V::splat(1.0);
    let d_old = if damaged { damage(kappa0, rf) } else { zero };
    let d_new = if damaged || V::any(kappa.gt(one)) { damage(kappa, rf) } else { zero };
    SoftOut { kappa, d_old, d_new, broke: kappa.ge(rf), tension: rt.ge(rs) }
}

/// The strengths (σ̄_c, c̄) of the bond of `p` with pair parameters
/// `props`: the material's times the bond's own factors where the pair has a
/// spread, the material's otherwise.
#[inline]
pub(crate) fn bond_strengths(p: &super::Pair, props: &crate::material::ContactProps) -> (f64, f64) {
    if props.has_spread() {
        (props.pb_ten * p.ten_factor(), props.pb_coh * p.coh_factor())
    } else {
        (props.pb_ten, props.pb_coh)
    }
}

/// The constants of [`bond`] for the pair geometry `g` from the parameters
/// λ̄, Ē*, 1/κ̄*, σ̄_c, c̄, β̄ and tan φ̄.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bond_const<V: Lane>(
    rmul: V,
    pb_emod: V,
    inv_pb_kratio: V,
    ten: V,
    coh: V,
    mcf: V,
    tan_fa: V,
    g: &PairGeom<V>,
    dt: V,
) -> BondConst<V> {
    let (rb, area, inertia) = bond_section(rmul, g.ri, g.rj, g.t);
    BondConst { kbn: pb_emod * g.inv_l, inv_pb_kratio, rb, area, inertia, ten, coh, mcf, tan_fa, dt }
}

/// The parallel bond with the history in `p`: returns the failure mode when
/// the bond breaks (its forces are then zeroed); a softening bond's damage
/// driver is updated (its forces carried are `(1 − D)` of those stored:
/// [`bond_scale`]). The reference kernel's form (the block kernel runs
/// [`bond`] and [`soften`] on its lanes).
#[cfg(test)]
pub(crate) fn bond_law(p: &mut Pair, k: &Kin, wrel: f64, law: &Law<'_>, geom: &PairGeom) -> Option<BreakMode> {
    let props: &ContactProps = law.props;
    let (ten, coh) = bond_strengths(p, props);
    let c = bond_const(
        props.pb_rmul,
        props.pb_emod,
        law.der.inv_pb_kratio,
        ten,
        coh,
        props.pb_mcf,
        law.der.tan_fa,
        geom,
        law.dt,
    );
    let o = bond::<f64>(&c, p.bond_fn, p.bond_fs, p.bond_m, k, wrel);
    (p.bond_fn, p.bond_fs, p.bond_m) = (o.fb_n, o.fb_s, o.mb);
    let rf = soft_ratio(props.pb_gf, c.kbn, ten);
    let mode = if rf > 1.0 {
        let sf = soften(&c, rf, &o, f64::from(p.kappa), true);
        if sf.broke {
            Some(if sf.tension { BreakMode::Tension } else { BreakMode::Shear })
        } else {
            p.kappa = sf.kappa as f32;
            None
        }
    } else if o.tension {
        Some(BreakMode::Tension)
    } else if o.shear {
        Some(BreakMode::Shear)
    } else {
        None
    };
    if mode.is_some() {
        p.bond = BOND_BROKEN;
        p.bond_fn = 0.0;
        p.bond_fs = 0.0;
        p.bond_m = 0.0;
    }
    mode
}

/// The share `1 − D` of its stored (undamaged) forces that the bond of `p`
/// carries: 1 for a bond that does not soften. The reference kernel's form.
#[cfg(test)]
pub(crate) fn bond_scale(p: &Pair, law: &Law<'_>, geom: &PairGeom) -> f64 {
    let rf = soft_ratio(law.props.pb_gf, law.props.pb_emod * geom.inv_l, bond_strengths(p, law.props).0);
    if rf > 1.0 {
        1.0 - damage(f64::from(p.kappa), rf)
    } else {
        1.0
    }
}
