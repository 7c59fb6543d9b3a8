//! The disk–disk kernel: geometry of a pair, the linear law and the bond law,
//! the pair's force and moments.
//!
//! Pairs run in groups of `V::WIDTH` (a [`Lane`]: four with AVX2, one
//! otherwise): each lane's particles and history are loaded straight into
//! registers (an x, y pair as one 128-bit load, split in registers), geometry
//! and both laws run with selects instead of branches, and history and output
//! are written back (the output as a 4 × 4 transpose, the history two fields
//! at a time). The laws are [`super::law::linear`] and [`super::law::bond`],
//! the same functions the one-pair reference kernel calls, so every path does
//! the same IEEE operations in the same order, no FMA contraction (Rust never
//! contracts), and gives the same bits: the [`PairKernel::Avx2`] build, the
//! [`PairKernel::Scalar`] build and the reference.

#[cfg(target_arch = "x86_64")]
use super::lanes::F64x4;
use super::lanes::Lane;
use super::law::{
    bond, bond_const, bond_strain, damage, damped_ratio, linear, linear_dissipation, linear_kn, rolling,
    rolling_stiffness, soft_ratio, soften, LinearConst,
};
use super::{BreakEvent, BreakMode, Kin, Pair, PairGeom, PairOut, BOND_BROKEN, BOND_INTACT};
use crate::error::{Error, Result};
use crate::material::MaterialTable;
use crate::thread_team::at;

/// What every kernel reads of the disks and the run: the particle arrays of
/// this step (read-only while the pair pass runs), the material table, the
/// thickness and the time step.
#[derive(Clone, Copy)]
pub(crate) struct KernelCtx<'a> {
    /// Positions (m).
    pub pos: &'a [[f64; 2]],
    /// Velocities (m/s).
    pub vel: &'a [[f64; 2]],
    /// Angular velocities (rad/s).
    pub omega: &'a [f64],
    /// Radii (m).
    pub radius: &'a [f64],
    /// Material ids.
    pub mat: &'a [u8],
    /// Inverse (scaled) masses, 0 for fixed disks.
    pub inv_mass: &'a [f64],
    /// Material table.
    pub mats: &'a MaterialTable,
    /// Out-of-plane thickness (m).
    pub thick: f64,
    /// Time step (s).
    pub dt: f64,
}

/// Which build of the block kernel runs the pair pass. Both give the same
/// bits; only the speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairKernel {
    /// Four pairs at a time in AVX registers (x86-64 with AVX2, detected at
    /// run time; no FMA).
    Avx2,
    /// One pair at a time.
    Scalar,
}

impl PairKernel {
    /// The fastest build this CPU runs. (Eight AVX-512 lanes were tried:
    /// the same bits and no faster; CHANGELOG.md.)
    pub fn best() -> PairKernel {
        if PairKernel::Avx2.available() {
            PairKernel::Avx2
        } else {
            PairKernel::Scalar
        }
    }

    /// True when this CPU can run the build.
    pub fn available(self) -> bool {
        match self {
            PairKernel::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            PairKernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            PairKernel::Avx2 => false,
        }
    }

    /// Its name: `"avx2"` or `"scalar"`.
    pub fn name(self) -> &'static str {
        match self {
            PairKernel::Avx2 => "avx2",
            PairKernel::Scalar => "scalar",
        }
    }

    /// The build named `name`, refused when unknown or not available here.
    pub fn from_name(name: &str) -> Result<PairKernel> {
        let k = match name {
            "avx2" => PairKernel::Avx2,
            "scalar" => PairKernel::Scalar,
            _ => return Err(Error::input("pair_kernel", name, "\"avx2\" or \"scalar\"")),
        };
        k.check()
    }

    /// The build itself, refused when this CPU cannot run it.
    pub fn check(self) -> Result<PairKernel> {
        if !self.available() {
            return Err(Error::input("pair_kernel", self.name(), "a build this CPU runs (\"scalar\"; no AVX2 here)"));
        }
        Ok(self)
    }
}

/// The energy a pair pass dissipates and releases, when asked (J): friction
/// slip and dashpots per lane slot (pair index mod 4, so that the four-lane
/// build and the one-pair build add the same terms in the same order), and
/// the strain energy bonds held when they broke, in pair order.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PairEnergy {
    /// Friction slip, per lane slot.
    pub slip: [f64; 4],
    /// Contact dashpots, per lane slot.
    pub dash: [f64; 4],
    /// Softening bonds (damage, and what a softened bond held when it
    /// broke), per lane slot.
    pub soft: [f64; 4],
    /// Strain energy of the brittle bonds that broke.
    pub released: f64,
}

impl PairEnergy {
    /// (slip, dashpots, softening, released), the slots summed in order.
    pub fn totals(&self) -> [f64; 4] {
        let sum = |a: &[f64; 4]| ((a[0] + a[1]) + a[2]) + a[3];
        [sum(&self.slip), sum(&self.dash), sum(&self.soft), self.released]
    }
}

/// The energy a pass adds up in registers: with four lanes, lane `k` sums
/// pairs `4g + k` (slot `k`); with one, the four slots by pair index mod 4.
/// Either way slot `k` adds the same terms in the same order.
struct EnergySums<V> {
    lanes: [V; 3],
    slots: [[f64; 4]; 3],
}

impl<V: Lane> EnergySums<V> {
    fn new() -> Self {
        EnergySums { lanes: [V::splat(0.0); 3], slots: [[0.0; 4]; 3] }
    }

    /// Adds a group's (slip, dashpots, softening); `g` the group's index
    /// in the pass.
    #[inline(always)]
    fn add(&mut self, g: usize, e: [V; 3]) {
        if V::WIDTH == 1 {
            for (s, x) in self.slots.iter_mut().zip(e) {
                s[g % 4] += x.to_array()[0];
            }
        } else {
            self.lanes = [self.lanes[0] + e[0], self.lanes[1] + e[1], self.lanes[2] + e[2]];
        }
    }

    /// Into `en`'s slots.
    fn finish(self, en: &mut PairEnergy) {
        let slots = if V::WIDTH == 1 { self.slots } else { self.lanes.map(|l| l.to_array()) };
        for k in 0..4 {
            en.slip[k] += slots[0][k];
            en.dash[k] += slots[1][k];
            en.soft[k] += slots[2][k];
        }
    }
}

/// Pairs a group key covers: the width of the widest lane type, so that a
/// key's group is one AVX2 group (and four one-pair groups of the scalar
/// build).
pub(crate) const GROUP: usize = 4;
/// The group key of a group whose pairs are not all of one material pair.
pub(crate) const MIXED: u32 = u32::MAX;

/// The group keys of `pairs` into `keys`: for each run of [`GROUP`] pairs
/// (the last one shorter) the index of their material pair
/// ([`MaterialTable::pair_index`]) when they share it, else [`MIXED`]. The
/// pair pass then loads a group's constants from its key, with no lookup
/// of the disks' materials; only mixed groups look them up lane by lane.
///
/// Also the test the pair pass relies on to read the particle arrays
/// without bounds checks: panics unless every pair's `i` and `j` is below
/// the particle count `mat.len()`.
pub(crate) fn group_keys(pairs: &[Pair], mat: &[u8], mats: &MaterialTable, keys: &mut Vec<u32>) {
    let n = mat.len();
    keys.clear();
    keys.extend(pairs.chunks(GROUP).map(|g| {
        let key = |p: &Pair| {
            assert!((p.i as usize) < n && (p.j as usize) < n, "pair ({}, {}) outside the {n} particles", p.i, p.j);
            mats.pair_index(mat[p.i as usize], mat[p.j as usize]) as u32
        };
        let k0 = key(&g[0]);
        if g.iter().all(|p| key(p) == k0) {
            k0
        } else {
            MIXED
        }
    }));
}

/// The constants of each lane's material pair.
struct Consts<V> {
    emod: V,
    inv_kratio: V,
    fric: V,
    damp_n: V,
    damp_s: V,
    pb_emod: V,
    inv_pb_kratio: V,
    pb_ten: V,
    pb_coh: V,
    pb_mcf: V,
    pb_rmul: V,
    tan_fa: V,
    pb_gf: V,
    rr_fric: V,
    spread: V,
}

impl<V: Lane> Consts<V> {
    /// Lane `k` holds the constants of material pair `keys[k]`: broadcasts
    /// of one row when every lane has the same pair (`uniform`, the usual
    /// case; `keys[0]` is then that pair), else each lane's rows loaded and
    /// transposed.
    #[inline(always)]
    fn of(uniform: bool, keys: &[usize; 4], mats: &MaterialTable) -> Consts<V> {
        // (Written out: `array::map` here was not inlined.)
        if uniform {
            let r = mats.kernel_row(keys[0]);
            let s = |q: usize, k: usize| V::splat(r[q][k]);
            Consts {
                emod: s(0, 0),
                inv_kratio: s(0, 1),
                fric: s(0, 2),
                damp_n: s(0, 3),
                damp_s: s(1, 0),
                pb_emod: s(1, 1),
                inv_pb_kratio: s(1, 2),
                pb_ten: s(1, 3),
                pb_coh: s(2, 0),
                pb_mcf: s(2, 1),
                pb_rmul: s(2, 2),
                tan_fa: s(2, 3),
                pb_gf: s(3, 0),
                rr_fric: s(3, 1),
                spread: s(3, 2),
            }
        } else {
            let r = |k: usize| mats.kernel_row(keys[k]);
            let [emod, inv_kratio, fric, damp_n] = V::from_rows(|k| &r(k)[0]);
            let [damp_s, pb_emod, inv_pb_kratio, pb_ten] = V::from_rows(|k| &r(k)[1]);
            let [pb_coh, pb_mcf, pb_rmul, tan_fa] = V::from_rows(|k| &r(k)[2]);
            let [pb_gf, rr_fric, spread, _] = V::from_rows(|k| &r(k)[3]);
            Consts {
                emod,
                inv_kratio,
                fric,
                damp_n,
                damp_s,
                pb_emod,
                inv_pb_kratio,
                pb_ten,
                pb_coh,
                pb_mcf,
                pb_rmul,
                tan_fa,
                pb_gf,
                rr_fric,
                spread,
            }
        }
    }
}

/// One group of at most `V::WIDTH` pairs: loads each lane's particles and
/// history straight into registers (lanes past the end repeat the last
/// pair, computed on but never written back), geometry and both laws
/// branch-free, then history and output written back and breaks logged.
/// `DAMP` as in [`linear`]; `gkey` the group's key ([`group_keys`]; a
/// one-pair group takes the key of the [`GROUP`] it belongs to, which is
/// its own pair's unless [`MIXED`]). `FULL`: the group has exactly
/// `V::WIDTH` pairs (every group but a pass's last), so lane `k` is pair
/// `k` with no clamping to the last pair and no per-lane count in the
/// stores.
///
/// Returns the finiteness residue of the outputs written, lane by lane the
/// sum of x − x over the four outputs: +0 when all are finite, NaN when one
/// is infinite or NaN.
///
/// # Safety
/// Every particle array of `cx` is `cx.pos.len()` long (`pass` tests it)
/// and every pair's `i` and `j` is below that length (the contract of
/// [`pair_pass`]): the group reads the arrays without bounds checks.
#[inline(always)]
unsafe fn group<V: Lane, const DAMP: bool, const FULL: bool, const ENERGY: bool, const SOFT: bool>(
    pairs: &mut [Pair],
    outs: &mut [PairOut],
    gkey: u32,
    cx: &KernelCtx<'_>,
    breaks: &mut Vec<BreakEvent>,
    en: &mut PairEnergy,
) -> (V, [V; 3]) {
    let (pos, vel, omega, radius, inv_mass) = (cx.pos, cx.vel, cx.omega, cx.radius, cx.inv_mass);
    // Lane k reads pair `k.min(last)`; a full group's `last` is the
    // constant `WIDTH − 1`, so the clamp folds away.
    let last = if FULL {
        assert!(pairs.len() == V::WIDTH && outs.len() == V::WIDTH, "a full group has WIDTH pairs");
        V::WIDTH - 1
    } else {
        pairs.len() - 1
    };
    let (mut ii, mut jj, mut keys) = ([0usize; 4], [0usize; 4], [0usize; 4]);
    let n = pos.len();
    for k in 0..V::WIDTH {
        let q = &pairs[k.min(last)];
        (ii[k], jj[k]) = (q.i as usize, q.j as usize);
        debug_assert!(ii[k] < n && jj[k] < n, "pair index outside the {n} particles");
    }
    // SAFETY (of every `at` below): ii[k], jj[k] < n, the caller's promise.
    let uniform = gkey != MIXED;
    if uniform {
        keys[0] = gkey as usize;
    } else {
        for k in 0..V::WIDTH {
            keys[k] = cx.mats.pair_index(unsafe { *at(cx.mat, ii[k]) }, unsafe { *at(cx.mat, jj[k]) });
        }
    }
    let (zero, half, one) = (V::splat(0.0), V::splat(0.5), V::splat(1.0));
    let (thick, dt) = (V::splat(cx.thick), V::splat(cx.dt));
    let c = Consts::<V>::of(uniform, &keys, cx.mats);

    let (xi, yi) = V::from_pairs(|k| unsafe { at(pos, ii[k]) });
    let (xj, yj) = V::from_pairs(|k| unsafe { at(pos, jj[k]) });
    let (dx, dy) = (xj - xi, yj - yi);
    let ri = V::from_fn(|k| unsafe { *at(radius, ii[k]) });
    let rj = V::from_fn(|k| unsafe { *at(radius, jj[k]) });
    let d2 = dx * dx + dy * dy;
    let rsum = ri + rj;
    let dist = d2.sqrt();
    let inv_d = one / dist;
    let inv_l = one / rsum;
    let bonded = V::mask_from_fn(|k| pairs[k.min(last)].bond == BOND_INTACT);
    // An unbonded pair out of touch carries nothing and forgets its history.
    let apart = !bonded & d2.ge(rsum * rsum);
    let n = [dx * inv_d, dy * inv_d];
    let t = [-n[1], n[0]];
    let g = dist - rsum;
    let ai = ri + half * g;
    let aj = rj + half * g;
    let wi = V::from_fn(|k| unsafe { *at(omega, ii[k]) });
    let wj = V::from_fn(|k| unsafe { *at(omega, jj[k]) });
    let (vxi, vyi) = V::from_pairs(|k| unsafe { at(vel, ii[k]) });
    let (vxj, vyj) = V::from_pairs(|k| unsafe { at(vel, jj[k]) });
    let (dvx, dvy) = (vxj - vxi, vyj - vyi);
    let kin = Kin { g, vn: dvx * n[0] + dvy * n[1], vs: dvx * t[0] + dvy * t[1] - (ai * wi + aj * wj) };
    let kn = linear_kn(c.emod, ri, rj, thick, inv_l);
    let imsum = V::from_fn(|k| unsafe { *at(inv_mass, ii[k]) + *at(inv_mass, jj[k]) });
    let mc = V::select(imsum.gt(zero) & (c.damp_n.gt(zero) | c.damp_s.gt(zero)), one / imsum, zero);
    let lc = LinearConst { kn, inv_kratio: c.inv_kratio, fric: c.fric, damp_n: c.damp_n, damp_s: c.damp_s, mc, dt };
    let [h_gref, h_bond, h_m] = Pair::HISTORY;
    let two = |at: usize| V::from_pairs(|k| pairs[k.min(last)].history(at));
    let (gref0, fs0) = two(h_gref);
    let geom = PairGeom { ri, rj, t: thick, inv_l };
    // Each bond's strengths: where its pair has a spread, the material's
    // times the bond's own factors (read only then: groups without a spread
    // run as before, bit for bit and at the same speed).
    let spread = c.spread.gt(zero);
    let (ten, coh) = if V::any(spread) {
        let ft = V::from_fn(|k| pairs[k.min(last)].ten_factor());
        let fc = V::from_fn(|k| pairs[k.min(last)].coh_factor());
        (V::select(spread, c.pb_ten * ft, c.pb_ten), V::select(spread, c.pb_coh * fc, c.pb_coh))
    } else {
        (c.pb_ten, c.pb_coh)
    };
    let bc = bond_const(c.pb_rmul, c.pb_emod, c.inv_pb_kratio, ten, coh, c.pb_mcf, c.tan_fa, &geom, dt);
    // A damaged bond out of touch keeps dashpots that fall with the
    // stiffness it has left: ratios times √(1 − D) (law::damped_ratio).
    // (Groups with no softening bond, e.g. gravel's, skip the softening
    // work: its results are selected away on such lanes.)
    let rf = if SOFT { soft_ratio(c.pb_gf, bc.kbn, ten) } else { one };
    let soft = rf.gt(one);
    let softening = SOFT && V::any(soft & bonded);
    // The damage driver at the step's start (read once), and whether any
    // softening bond of the group is damaged: where none is, D = 0 on every
    // lane, so √(1 − D) = 1 and both damages below are 0 (skipped).
    let kappa0 = if softening { V::from_fn(|k| f64::from(pairs[k.min(last)].kappa)) } else { zero };
    let damaged = softening && V::any(bonded & soft & kappa0.gt(one));
    let lc = if damaged && DAMP {
        let s = damped_ratio(bonded & soft, damage(kappa0, rf), gref0, kin.g);
        LinearConst { damp_n: lc.damp_n * s, damp_s: lc.damp_s * s, ..lc }
    } else {
        lc
    };
    let lin = linear::<V, DAMP>(&lc, gref0, fs0, &kin, bonded);
    let ((fb_n, fb_s), (mb, _)) = (two(h_bond), two(h_m));
    let b = bond(&bc, fb_n, fb_s, mb, &kin, wj - wi);
    // A softening bond (`SOFT`: some pair's G_f > 0; lanes with r_f = 1 stay
    // brittle) breaks when its damage driver reaches r_f and carries
    // (1 − D) of its stored forces.
    let (broke, tension, soft, sf) = if softening {
        let sf = soften(&bc, rf, &b, kappa0, damaged);
        let broke = bonded & ((soft & sf.broke) | (!soft & (b.tension | b.shear)));
        (broke, (soft & sf.tension) | (!soft & b.tension), soft, Some(sf))
    } else {
        (bonded & (b.tension | b.shear), b.tension, V::mask_from_fn(|_| false), None)
    };
    let carried = |x: V| match &sf {
        Some(sf) => V::select(soft, x * (one - sf.d_new), x),
        None => x,
    };
    let holds = bonded & !broke;
    let live = |x: V| V::select(apart, zero, x);
    // Rolling resistance on the pairs without an intact bond (their bond
    // moment slot holds the rolling moment), where the material has it.
    let rolls = !bonded & c.rr_fric.gt(zero);
    let (mr, roll_slip) = if V::any(rolls) {
        let (kr, rbar) = rolling_stiffness(lc.kn * c.inv_kratio, ri, rj, inv_l);
        let (mr, slip) = rolling(mb, kr, wj - wi, dt, c.rr_fric * rbar * lin.fn_lin);
        (V::select(rolls, live(mr), zero), V::keep(rolls, slip))
    } else {
        (zero, zero)
    };
    let fnt = V::select(holds, lin.fn_tot - carried(b.fb_n), lin.fn_tot);
    let fst = V::select(holds, lin.fs_tot + carried(b.fb_s), lin.fs_tot);
    let m = V::select(holds, carried(b.mb), mr);
    let fx = fnt * n[0] + fst * t[0];
    let fy = fnt * n[1] + fst * t[1];
    let ti = -ai * fst - m;
    let tj = -aj * fst + m;

    // A broken bond's forces are zeroed; an unbonded pair's stay (zero).
    let bond_new = |new: V, old: V| V::select(holds, new, V::select(broke, zero, old));
    let base = pairs.as_mut_ptr() as *mut f64;
    let np = if FULL { V::WIDTH } else { pairs.len() };
    // SAFETY: `np` pairs from `base`, each `Pair::STRIDE` f64 apart, with two
    // adjacent history fields at each offset of `Pair::HISTORY`.
    unsafe {
        V::write_pairs(live(lin.gref), live(lin.fs), base.add(h_gref), Pair::STRIDE, np);
        V::write_pairs(bond_new(b.fb_n, fb_n), bond_new(b.fb_s, fb_s), base.add(h_bond), Pair::STRIDE, np);
        V::write_pairs(V::select(rolls, mr, bond_new(b.mb, mb)), live(lin.fn_lin), base.add(h_m), Pair::STRIDE, np);
    }
    if let Some(sf) = &sf {
        let on = V::bits(soft & holds);
        if on != 0 {
            let kappa = sf.kappa.to_array();
            for (k, p) in pairs.iter_mut().enumerate().take(np) {
                if on >> k & 1 == 1 {
                    p.kappa = kappa[k] as f32;
                }
            }
        }
    }
    // (slip not `live`: a contact that opens this step lets its shear
    // spring go, and that loss is the slip term's; lanes past the end out)
    // A softening bond dissipates D's growth times its undamaged strain
    // energy, and when it breaks what it still held.
    let lost = if ENERGY {
        let (slip, dash) = linear_dissipation::<V, DAMP>(&lc, fs0, &kin, &lin, bonded);
        let slip = slip + roll_slip;
        // (zero where D did not grow and no bond broke: the strain energy
        // is then not needed)
        let softened = match &sf {
            Some(sf) if V::any(soft & bonded & (broke | sf.d_new.gt(sf.d_old))) => {
                let w = bond_strain(&bc, b.fb_n, b.fb_s, b.mb);
                let e = V::select(broke, (one - sf.d_old) * w, (sf.d_new - sf.d_old) * w);
                V::keep(soft & bonded, e)
            }
            _ => zero,
        };
        if FULL {
            [slip, dash, softened]
        } else {
            let m = V::mask_from_fn(|k| k < np);
            [V::keep(m, slip), V::keep(m, dash), V::keep(m, softened)]
        }
    } else {
        [zero; 3]
    };
    let (ofx, ofy, oti, otj) = (live(fx), live(fy), live(ti), live(tj));
    V::write_rows(ofx, ofy, oti, otj, PairOut::as_rows_mut(outs));
    // x − x: +0 when finite, NaN otherwise (not the zero clippy expects).
    #[allow(clippy::eq_op)]
    let residue = (ofx - ofx) + (ofy - ofy) + (oti - oti) + (otj - otj);
    // Breaks are rare: the loop over lanes only when one broke (a lane past
    // the end repeats the last pair, so it breaks only when that one does).
    if !V::any(broke) {
        return (residue, lost);
    }
    let brk = V::select(broke, V::select(tension, one, V::splat(2.0)), zero).to_array();
    let (cpx, cpy) = ((ai * n[0]).to_array(), (ai * n[1]).to_array());
    // (what a brittle bond held is released; a softening one's is booked above)
    let held = if ENERGY { V::keep(!soft, bond_strain(&bc, b.fb_n, b.fb_s, b.mb)).to_array() } else { [0.0; 4] };
    for (k, p) in pairs.iter_mut().enumerate() {
        if brk[k] != 0.0 {
            if ENERGY {
                en.released += held[k];
            }
            p.bond = BOND_BROKEN;
            let i = p.i as usize;
            breaks.push(BreakEvent {
                step: 0,
                time: 0.0,
                pos: [pos[i][0] + cpx[k], pos[i][1] + cpy[k]],
                mode: if brk[k] == 1.0 { BreakMode::Tension } else { BreakMode::Shear },
                i: p.i,
                j: p.j,
                mat_i: cx.mat[i],
                mat_j: cx.mat[p.j as usize],
            });
        }
    }
    (residue, lost)
}

/// The pair pass over `pairs` (outputs into `outs`, aligned; `gkeys` their
/// group keys), `V::WIDTH` pairs at a time; breaks appended to `breaks`
/// with step and time left for the caller. True when every output is
/// finite (the groups' residues summed in registers: no second sweep over
/// the outputs).
///
/// # Safety
/// Every pair's `i` and `j` is below `cx.pos.len()`.
#[inline(always)]
unsafe fn pass<V: Lane, const DAMP: bool, const ENERGY: bool, const SOFT: bool>(
    pairs: &mut [Pair],
    outs: &mut [PairOut],
    gkeys: &[u32],
    cx: &KernelCtx<'_>,
    breaks: &mut Vec<BreakEvent>,
    en: &mut PairEnergy,
) -> bool {
    const { assert!(GROUP % V::WIDTH == 0) };
    let n = cx.pos.len();
    // `group` reads these arrays by pair index without bounds checks (every
    // index below `n` is the caller's promise).
    assert!(
        [cx.vel.len(), cx.omega.len(), cx.radius.len(), cx.mat.len(), cx.inv_mass.len()].iter().all(|&l| l == n),
        "particle arrays of different lengths"
    );
    assert!(outs.len() == pairs.len(), "one output row a pair");
    assert!(gkeys.len() == pairs.len().div_ceil(GROUP), "one key a group of pairs");
    let key = |g: usize| gkeys[g * V::WIDTH / GROUP];
    let mut pc = pairs.chunks_exact_mut(V::WIDTH);
    let mut oc = outs.chunks_exact_mut(V::WIDTH);
    let mut g = 0;
    let mut residue = V::splat(0.0);
    let mut sums = EnergySums::<V>::new();
    for (pb, ob) in (&mut pc).zip(&mut oc) {
        // SAFETY: the lengths were tested above, the indices are the
        // caller's promise.
        let (r, e) = unsafe { group::<V, DAMP, true, ENERGY, SOFT>(pb, ob, key(g), cx, breaks, en) };
        residue = residue + r;
        if ENERGY {
            sums.add(g, e);
        }
        g += 1;
    }
    let (pb, ob) = (pc.into_remainder(), oc.into_remainder());
    if !pb.is_empty() {
        // SAFETY: as above.
        let (r, e) = unsafe { group::<V, DAMP, false, ENERGY, SOFT>(pb, ob, key(g), cx, breaks, en) };
        residue = residue + r;
        if ENERGY {
            sums.add(g, e);
        }
    }
    if ENERGY {
        sums.finish(en);
    }
    // +0 in every lane unless some output was not finite (NaN: not ≥ 0).
    !V::any(!residue.ge(V::splat(0.0)))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pass_avx2<const DAMP: bool, const ENERGY: bool, const SOFT: bool>(
    pairs: &mut [Pair],
    outs: &mut [PairOut],
    gkeys: &[u32],
    cx: &KernelCtx<'_>,
    breaks: &mut Vec<BreakEvent>,
    en: &mut PairEnergy,
) -> bool {
    // SAFETY: the caller's promise (and AVX2, checked by `pair_pass`'s caller).
    unsafe { pass::<F64x4, DAMP, ENERGY, SOFT>(pairs, outs, gkeys, cx, breaks, en) }
}

/// # Safety
/// As [`pass`].
unsafe fn pass_scalar<const DAMP: bool, const ENERGY: bool, const SOFT: bool>(
    pairs: &mut [Pair],
    outs: &mut [PairOut],
    gkeys: &[u32],
    cx: &KernelCtx<'_>,
    breaks: &mut Vec<BreakEvent>,
    en: &mut PairEnergy,
) -> bool {
    // SAFETY: the caller's promise.
    unsafe { pass::<f64, DAMP, ENERGY, SOFT>(pairs, outs, gkeys, cx, breaks, en) }
}

/// The disk–disk forces of `pairs` (history updated in place, output into
/// the aligned `outs`; `gkeys` their [`group_keys`], `pairs` starting at a
/// multiple of [`GROUP`]) with the `kernel` build; bonds that broke are
/// appended to `breaks` (step and time are the caller's to fill in); with
/// `energy`, the energy the pass dissipated and released is added to it.
/// Returns true when every output is finite.
///
/// # Safety
/// Every pair's `i` and `j` is below `cx.pos.len()` (the particle arrays
/// are read without bounds checks): [`group_keys`] of these pairs with
/// the same particles tests it.
#[inline(never)]
pub(crate) unsafe fn pair_pass(
    kernel: PairKernel,
    pairs: &mut [Pair],
    outs: &mut [PairOut],
    gkeys: &[u32],
    cx: &KernelCtx<'_>,
    breaks: &mut Vec<BreakEvent>,
    energy: Option<&mut PairEnergy>,
) -> bool {
    debug_assert_eq!(pairs.len(), outs.len());
    let (damp, soft) = (cx.mats.has_dashpots(), cx.mats.has_softening());
    macro_rules! build {
        ($f:ident) => {{
            let mut none = PairEnergy::default();
            let (counting, en) = match energy {
                Some(en) => (true, en),
                None => (false, &mut none),
            };
            match (damp, counting, soft) {
                (false, false, false) => $f::<false, false, false>(pairs, outs, gkeys, cx, breaks, en),
                (true, false, false) => $f::<true, false, false>(pairs, outs, gkeys, cx, breaks, en),
                (false, true, false) => $f::<false, true, false>(pairs, outs, gkeys, cx, breaks, en),
                (true, true, false) => $f::<true, true, false>(pairs, outs, gkeys, cx, breaks, en),
                (false, false, true) => $f::<false, false, true>(pairs, outs, gkeys, cx, breaks, en),
                (true, false, true) => $f::<true, false, true>(pairs, outs, gkeys, cx, breaks, en),
                (false, true, true) => $f::<false, true, true>(pairs, outs, gkeys, cx, breaks, en),
                (true, true, true) => $f::<true, true, true>(pairs, outs, gkeys, cx, breaks, en),
            }
        }};
    }
    match kernel {
        #[cfg(target_arch = "x86_64")]
        PairKernel::Avx2 => {
            // SAFETY: a `PairKernel::Avx2` is only ever held where the CPU
            // has AVX2 (`PairKernel::from_name` and `best` check it).
            unsafe { build!(pass_avx2) }
        }
        // SAFETY: the caller's promise.
        _ => unsafe { build!(pass_scalar) },
    }
}

/// The one-pair kernel the block kernel replaced, with branches where the
/// block has selects: the readable statement of the physics, and the
/// reference the block kernel is tested against bit for bit.
#[cfg(test)]
pub(crate) fn pair_kernel(p: &mut Pair, o: &mut PairOut, cx: &KernelCtx<'_>) -> Option<BreakEvent> {
    use super::law::{bond_law, linear_law};
    use super::Law;
    let (pos, vel, omega, radius) = (cx.pos, cx.vel, cx.omega, cx.radius);
    let (i, j) = (p.i as usize, p.j as usize);
    let (ri, rj) = (radius[i], radius[j]);
    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
    let d2 = d[0] * d[0] + d[1] * d[1];
    let bonded = p.bond == BOND_INTACT;
    let rsum = ri + rj;
    if !bonded && d2 >= rsum * rsum {
        p.gref = 0.0;
        p.fs = 0.0;
        p.lin_fn = 0.0;
        if cx.mats.pair(cx.mat[i], cx.mat[j]).rr_fric > 0.0 {
            p.bond_m = 0.0;
        }
        *o = PairOut::default();
        return None;
    }
    let dist = d2.sqrt();
    let inv_d = 1.0 / dist;
    let n = [d[0] * inv_d, d[1] * inv_d];
    let t = [-n[1], n[0]];
    let g = dist - rsum;
    let ai = ri + 0.5 * g;
    let aj = rj + 0.5 * g;
    let dv = [vel[j][0] - vel[i][0], vel[j][1] - vel[i][1]];
    let kin =
        Kin { g, vn: dv[0] * n[0] + dv[1] * n[1], vs: dv[0] * t[0] + dv[1] * t[1] - (ai * omega[i] + aj * omega[j]) };
    let (mi, mj) = (cx.mat[i], cx.mat[j]);
    let props = cx.mats.pair(mi, mj);
    let law = Law { props, der: cx.mats.pair_derived(mi, mj), dt: cx.dt };
    let inv_l = 1.0 / rsum;
    let kn = linear_kn::<f64>(props.emod, ri, rj, cx.thick, inv_l);
    let imsum = cx.inv_mass[i] + cx.inv_mass[j];
    let mc = if imsum > 0.0 && (props.damp_n > 0.0 || props.damp_s > 0.0) { 1.0 / imsum } else { 0.0 };
    let rf = super::law::soft_ratio(props.pb_gf, props.pb_emod * inv_l, super::law::bond_strengths(p, props).0);
    let d0 = super::law::damage(f64::from(p.kappa), rf);
    let s = super::law::damped_ratio(bonded && rf > 1.0, d0, p.gref, g);
    let damped = crate::material::ContactProps { damp_n: props.damp_n * s, damp_s: props.damp_s * s, ..*props };
    let law_d = Law { props: &damped, ..law };
    let (lin_fn, mut fnt, mut fst, _) = linear_law(&law_d, &mut p.gref, &mut p.fs, &kin, kn, mc, bonded);
    p.lin_fn = lin_fn;
    let mut m = 0.0;
    let mut event = None;
    if !bonded && props.rr_fric > 0.0 {
        let (kr, rbar) = super::law::rolling_stiffness(kn * law.der.inv_kratio, ri, rj, inv_l);
        (p.bond_m, _) = super::law::rolling(p.bond_m, kr, omega[j] - omega[i], cx.dt, props.rr_fric * rbar * lin_fn);
        m = p.bond_m;
    }
    if bonded {
        let geom = PairGeom { ri, rj, t: cx.thick, inv_l };
        if let Some(mode) = bond_law(p, &kin, omega[j] - omega[i], &law, &geom) {
            event = Some(BreakEvent {
                step: 0,
                time: 0.0,
                pos: [pos[i][0] + ai * n[0], pos[i][1] + ai * n[1]],
                mode,
                i: p.i,
                j: p.j,
                mat_i: mi,
                mat_j: mj,
            });
        } else {
            let scale = super::law::bond_scale(p, &law, &geom);
            let carried = |x: f64| if scale == 1.0 { x } else { x * scale };
            fnt -= carried(p.bond_fn);
            fst += carried(p.bond_fs);
            m = carried(p.bond_m);
        }
    }
    o.f = [fnt * n[0] + fst * t[0], fnt * n[1] + fst * t[1]];
    o.ti = -ai * fst - m;
    o.tj = -aj * fst + m;
    event
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{BOND_INTACT, BOND_NONE};
    use crate::material::{ContactProps, Material};
    use crate::rng::Rng;

    /// Random pairs in every state the kernel meets: apart, touching,
    /// bonded and loaded up to and past strength, two materials, a dashpot
    /// on the mixed pair, a fixed disk, bonds of their own strengths; the block kernel (both builds)
    /// against the one-pair reference, bit for bit.
    #[test]
    fn block_kernel_matches_the_one_pair_reference_bit_for_bit() {
        let mut mats = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
        let mut mixed: ContactProps = *mats.pair(0, 1);
        mixed.damp_n = 0.3;
        mixed.damp_s = 0.1;
        mats.set_pair(0, 1, mixed).unwrap();
        let undamped = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
        // Softening bonds: the sandstone's fracture energy ten times its
        // elastic energy at the peak (r_f ≈ 10 here), the gravel brittle.
        let mut soft = mats.clone();
        let mut ss: ContactProps = *soft.pair(0, 0);
        ss.pb_gf = 10.0 * ss.pb_ten * ss.pb_ten / (2.0 * ss.pb_emod / 0.8e-3);
        soft.set_pair(0, 0, ss).unwrap();
        // Softening bonds with dashpots (damaged ones out of touch damp less).
        let mut soft_damped = soft.clone();
        ss.damp_n = 0.3;
        ss.damp_s = 0.2;
        soft_damped.set_pair(0, 0, ss).unwrap();
        // Rolling resistance on the sandstone and the mixed pair.
        let mut rolling = mats.clone();
        for (a, b) in [(0, 0), (0, 1)] {
            let mut rr: ContactProps = *rolling.pair(a, b);
            rr.rr_fric = 0.3;
            rolling.set_pair(a as usize, b as usize, rr).unwrap();
        }
        let mut rng = Rng::new(11);
        let n = 400;
        let radius: Vec<f64> = (0..n).map(|_| rng.range(0.3e-3, 0.5e-3)).collect();
        let pos: Vec<[f64; 2]> = (0..n).map(|k| [k as f64 * 1e-3, rng.range(-1e-5, 1e-5)]).collect();
        let vel: Vec<[f64; 2]> = (0..n).map(|_| [rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)]).collect();
        let omega: Vec<f64> = (0..n).map(|_| rng.range(-300.0, 300.0)).collect();
        let mat: Vec<u8> = (0..n).map(|_| u8::from(rng.uniform() < 0.3)).collect();
        let inv_mass: Vec<f64> = (0..n).map(|k| if k == 7 { 0.0 } else { rng.range(1e2, 1e3) }).collect();
        let mut pairs = Vec::new();
        for i in 0..n - 1 {
            for j in [i + 1, (i + 2).min(n - 1)] {
                if j == i || pairs.iter().any(|p: &Pair| p.i == i as u32 && p.j == j as u32) {
                    continue;
                }
                let mut p = Pair::new(i as u32, j as u32);
                let s = rng.uniform();
                p.bond = if s < 0.6 { BOND_INTACT } else { BOND_NONE };
                p.gref = if rng.uniform() < 0.3 { -rng.range(0.0, 1e-5) } else { 0.0 };
                p.fs = rng.range(-2e4, 2e4);
                if p.bond == BOND_INTACT {
                    // Some bonds already softened.
                    if rng.uniform() < 0.3 {
                        p.kappa = rng.range(1.0, 12.0) as f32;
                    }
                    // Some bonds with strengths of their own.
                    if rng.uniform() < 0.5 {
                        p.strength = crate::contact::draw_strength(3, p.key(), 0.4, 0.3);
                    }
                    // From far below to past the strength (~1e4 N here).
                    let scale = rng.range(0.0, 4e4);
                    p.bond_fn = rng.range(-1.0, 1.0) * scale;
                    p.bond_fs = rng.range(-1.0, 1.0) * scale;
                    p.bond_m = rng.range(-1.0, 1.0) * scale * 1e-4;
                } else if rng.uniform() < 0.5 {
                    // a rolling moment carried over, some above a cap
                    p.bond_m = rng.range(-1.0, 1.0) * 0.5;
                }
                pairs.push(p);
            }
        }
        // Spacing 1 mm against radius sums of 0.6–1 mm: i, i+1 overlap or
        // not; i, i+2 are always apart (bonded ones are stretched).
        for table in [&mats, &undamped, &soft, &soft_damped, &rolling] {
            let cx = KernelCtx {
                pos: &pos,
                vel: &vel,
                omega: &omega,
                radius: &radius,
                mat: &mat,
                inv_mass: &inv_mass,
                mats: table,
                thick: 1.0,
                dt: 1e-7,
            };
            let mut ref_pairs = pairs.clone();
            let mut ref_outs = vec![PairOut::default(); pairs.len()];
            let mut ref_breaks = Vec::new();
            for (p, o) in ref_pairs.iter_mut().zip(ref_outs.iter_mut()) {
                ref_breaks.extend(pair_kernel(p, o, &cx));
            }
            assert!(ref_breaks.len() > 5, "some bonds should break ({})", ref_breaks.len());
            assert!(ref_breaks.iter().any(|e| e.mode == BreakMode::Shear));
            assert!(ref_breaks.iter().any(|e| e.mode == BreakMode::Tension));
            assert!(ref_outs.iter().filter(|o| **o == PairOut::default()).count() > 10, "some pairs apart");
            let mut energies = Vec::new();
            for kernel in [PairKernel::Scalar, PairKernel::Avx2] {
                if !kernel.available() {
                    continue;
                }
                let mut p2 = pairs.clone();
                let mut o2 = vec![PairOut::default(); pairs.len()];
                let mut b2 = Vec::new();
                let mut gkeys = Vec::new();
                group_keys(&p2, &mat, table, &mut gkeys);
                assert!(gkeys.contains(&MIXED) && gkeys.iter().any(|&k| k != MIXED));
                // The same pass counting its energy: the same forces, and
                // the same energy from either build.
                let (mut p4, mut o4, mut en) = (pairs.clone(), o2.clone(), PairEnergy::default());
                // SAFETY: the same pairs, tested by group_keys.
                assert!(unsafe { pair_pass(kernel, &mut p4, &mut o4, &gkeys, &cx, &mut Vec::new(), Some(&mut en)) });
                energies.push(en);
                // SAFETY: group_keys tested the pairs' indices.
                let finite = unsafe { pair_pass(kernel, &mut p2, &mut o2, &gkeys, &cx, &mut b2, None) };
                assert!(o4 == o2 && p4 == p2, "{kernel:?}: counting energy changed the pass");
                assert!(finite, "{kernel:?}: every output is finite here");
                let bits = |o: &[PairOut]| -> Vec<u64> {
                    o.iter().flat_map(|o| [o.f[0], o.f[1], o.ti, o.tj]).map(f64::to_bits).collect()
                };
                let hist = |p: &[Pair]| -> Vec<u64> {
                    p.iter()
                        .flat_map(|p| {
                            [
                                p.gref,
                                p.fs,
                                p.bond_fn,
                                p.bond_fs,
                                p.bond_m,
                                p.lin_fn,
                                f64::from(p.bond),
                                f64::from(p.kappa),
                            ]
                        })
                        .map(f64::to_bits)
                        .collect()
                };
                assert_eq!(bits(&o2), bits(&ref_outs), "{kernel:?} outputs");
                assert_eq!(hist(&p2), hist(&ref_pairs), "{kernel:?} history");
                assert_eq!(b2, ref_breaks, "{kernel:?} breaks");
                // A disk at a NaN position (inside a full group): reported.
                let mut bad_pos = pos.clone();
                bad_pos[200][0] = f64::NAN;
                let bad = KernelCtx { pos: &bad_pos, ..cx };
                let (mut p3, mut o3) = (pairs.clone(), vec![PairOut::default(); pairs.len()]);
                // SAFETY: the same pairs, tested by group_keys above.
                assert!(!unsafe { pair_pass(kernel, &mut p3, &mut o3, &gkeys, &bad, &mut Vec::new(), None) });
            }
            let [slip, dash, softened, released] = energies[0].totals();
            assert!(slip > 0.0 && released > 0.0, "slip {slip}, released {released}");
            assert_eq!(dash > 0.0, table.has_dashpots());
            assert_eq!(softened > 0.0, table.has_softening(), "softening {softened}");
            assert!(energies.iter().all(|e| *e == energies[0]), "both builds count the same energy");
        }
    }

    /// The keys of groups of four: uniform groups their pair's index,
    /// mixed ones MIXED, a short last group by its own pairs; and a pair
    /// outside the particles refused (the pair pass reads unchecked).
    #[test]
    fn group_keys_mark_mixed_groups_and_refuse_pairs_outside_the_particles() {
        let mats = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
        let mat = [0u8, 0, 1, 1, 0, 1];
        let pairs: Vec<Pair> = [(0, 1), (0, 1), (1, 0), (0, 1), (0, 2), (2, 3), (2, 3), (3, 2), (2, 3), (3, 5)]
            .map(|(i, j)| Pair::new(i, j))
            .into();
        let mut keys = Vec::new();
        group_keys(&pairs, &mat, &mats, &mut keys);
        assert_eq!(keys, vec![mats.pair_index(0, 0) as u32, MIXED, mats.pair_index(1, 1) as u32]);
        let out = std::panic::catch_unwind(|| {
            let mut keys = Vec::new();
            group_keys(&[Pair::new(0, 6)], &mat, &mats, &mut keys);
        });
        assert!(out.is_err(), "a pair past the last particle must be refused");
    }

    #[test]
    fn unknown_kernel_names_are_refused_with_the_choices() {
        let e = PairKernel::from_name("sse9").unwrap_err().to_string();
        assert!(e.contains("pair_kernel") && e.contains("sse9") && e.contains("avx2"), "{e}");
        assert_eq!(PairKernel::from_name("scalar").unwrap(), PairKernel::Scalar);
    }
}
