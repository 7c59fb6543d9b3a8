//! The motion pass of one chunk of particles, in two halves:
//! - [`gather`]: each particle's force and moment, summed in a fixed order
//!   (its base force, its pairs in pair order, its wall contacts), with the
//!   rows' part lengths as constants for the usual shapes (the loops
//!   unrolled whole);
//! - [`integrate`]: local damping and the central-difference update (SPEC
//!   3), four particles at a time in AVX2 lanes or one at a time. Each
//!   particle gets the same IEEE operations in the same order either way
//!   (written once, in [`Lane`]s), so both builds give the same bits.

use super::params::Sleep;
#[cfg(target_arch = "x86_64")]
use crate::contact::lanes::F64x4;
use crate::contact::lanes::Lane;
use crate::contact::{PairKernel, PairOut};
use crate::wall::WallContact;

/// What one chunk's sums read: its rows of the adjacency (`Contacts::adj`:
/// `as_j` entries of pairs the particle is j of, then `as_i` it is i of),
/// every pair output, the wall contacts with the chunk's offsets into them,
/// and each particle's force and moment before contacts.
pub(super) struct Sums<'a> {
    pub rows: &'a [u32],
    pub as_j: usize,
    pub as_i: usize,
    pub outs: &'a [PairOut],
    pub wcs: &'a [WallContact],
    /// The chunk's particles' first wall contacts, and one past the last.
    pub wc_off: &'a [u32],
    pub base_force: &'a [[f64; 2]],
    pub ext_moment: &'a [f64],
}

/// Each particle's total force and moment into `force` and `moment` (one a
/// particle of the chunk); returns the sum of their finiteness residues
/// (+0 when every one is finite, else NaN).
///
/// # Safety
/// The rows are valid entries of `outs` (`Contacts::entries_valid`: + 8 in
/// the part as j, + 0 in the part as i), `rows` holds `force.len()` rows of
/// `as_j + as_i`, and `wc_off` holds `force.len() + 1` rising offsets that
/// end within `wcs`.
pub(super) unsafe fn gather(s: &Sums<'_>, force: &mut [[f64; 2]], moment: &mut [f64]) -> f64 {
    macro_rules! shapes {
        ($(($j:literal, $i:literal)),*) => {
            match (s.as_j, s.as_i) {
                // SAFETY: the caller's promise.
                $(($j, $i) => unsafe { gather_in::<$j, $i>(s, force, moment) },)*
                _ => unsafe { gather_in::<0, 0>(s, force, moment) },
            }
        };
    }
    // The shapes of nearly every chunk of the packings and rocks measured
    // (5 ± 1 entries a side); others take the loop with run-time lengths.
    shapes!((4, 4), (4, 5), (4, 6), (5, 4), (5, 5), (5, 6), (6, 4), (6, 5), (6, 6))
}

/// [`gather`] with the part lengths `J` and `I` (0: `s.as_j`, `s.as_i`,
/// read at run time).
///
/// # Safety
/// As [`gather`], and a nonzero `J` or `I` is `s.as_j` or `s.as_i`.
#[inline(always)]
unsafe fn gather_in<const J: usize, const I: usize>(s: &Sums<'_>, force: &mut [[f64; 2]], moment: &mut [f64]) -> f64 {
    let (as_j, as_i) = (if J > 0 { J } else { s.as_j }, if I > 0 { I } else { s.as_i });
    let len = as_j + as_i;
    let n = force.len();
    assert!(moment.len() == n && s.base_force.len() == n && s.ext_moment.len() == n);
    let ob = s.outs.as_ptr() as *const u8;
    // SAFETY (the reads): the entry `e` of a pair's output is its byte
    // offset + 8 in a part as j, + 0 in a part as i (the promise): the
    // pair's force is at `e − 8` or `e`, the particle's own moment (on j at
    // +24, on i at +16) at `e + 16`.
    let read = |e: usize, force_at: usize| unsafe {
        (*(ob.add(force_at) as *const [f64; 2]), *(ob.add(e + 16) as *const f64))
    };
    let mut resid = 0.0f64;
    for o in 0..n {
        let mut f = s.base_force[o];
        let mut m = s.ext_moment[o];
        // SAFETY: `rows` holds `n` rows of `len` entries, the first `as_j`
        // of each its part as j (the promise).
        let (rj, ri) = unsafe {
            (s.rows.get_unchecked(o * len..o * len + as_j), s.rows.get_unchecked(o * len + as_j..(o + 1) * len))
        };
        // As j the particle feels +f, as i −f; the row is in pair order, so
        // the sums run in pair order, as they always did (f − x is
        // f + (−x) exactly: IEEE defines subtraction so).
        for &e in rj {
            let e = e as usize;
            let (pf, pm) = read(e, e - 8);
            f[0] += pf[0];
            f[1] += pf[1];
            m += pm;
        }
        for &e in ri {
            let e = e as usize;
            let (pf, pm) = read(e, e);
            f[0] -= pf[0];
            f[1] -= pf[1];
            m += pm;
        }
        // SAFETY: `wc_off` holds `n + 1` rising offsets within `wcs`.
        let wr = unsafe { *s.wc_off.get_unchecked(o) as usize..*s.wc_off.get_unchecked(o + 1) as usize };
        for c in unsafe { s.wcs.get_unchecked(wr) } {
            f[0] += c.f[0];
            f[1] += c.f[1];
            m += c.t;
        }
        force[o] = f;
        moment[o] = m;
        resid += finite_residue(f[0], f[1], m);
    }
    resid
}

/// (a − a) + (b − b) + (c − c): +0 when all three are finite, NaN when one
/// is not; a sum of residues is +0 exactly when every term is finite.
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the point: NaN unless x is finite
pub(super) fn finite_residue(a: f64, b: f64, c: f64) -> f64 {
    (a - a) + (b - b) + (c - c)
}

/// One motion chunk's terms of the energy budget in one step (J; see
/// [`crate::energy`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct MotionEnergy {
    /// Dissipated by local damping.
    pub damping: f64,
    /// Work of gravity and the applied loads.
    pub applied: f64,
    /// Work of the anchors.
    pub anchors: f64,
    /// Work of the fixed disks on their contacts.
    pub fixed: f64,
    /// Kinetic energy sleeping took away.
    pub sleep: f64,
}

/// The energy terms of a chunk's step: `force`, `moment` its total force
/// and moment (anchors included), `before` and `after` its velocities and
/// spins either side of the update, `held` the anchors' forces on its disks
/// (offset in the chunk, force), `sleeping` whether the update could put
/// disks to sleep. Per free disk and degree of freedom, with `v̄` the mean of
/// the two velocities: damping `α|F|·sign0(v)·v̄·Δt`, applied loads
/// `F_base·v̄·Δt`, anchors `F_a·v̄·Δt`, and with sleeping the kinetic energy
/// the update did not give, `(F − F_d)·v̄·Δt − ΔE_k`; per fixed disk, the work
/// of its contacts on the others, `−(F − F_base − F_a)·v·Δt`. `damping`: the
/// damping term's slots when the update counted them
/// ([`integrate_counting`]; else they are computed here). Four disks at a time in AVX2 lanes with `kernel`
/// Avx2; either build sums disk `o` into slot `o mod 4` and the slots in
/// order, so both give the same bits.
#[allow(clippy::too_many_arguments)]
pub(super) fn chunk_energy(
    kernel: PairKernel,
    s: &Sums<'_>,
    force: &[[f64; 2]],
    moment: &[f64],
    fixed: &[bool],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    before: (&[[f64; 2]], &[f64]),
    after: (&[[f64; 2]], &[f64]),
    held: &[(usize, [f64; 2])],
    k: Coef,
    damping: Option<[f64; 4]>,
) -> MotionEnergy {
    let n = force.len();
    let c = EnergyChunk {
        force,
        moment: &moment[..n],
        base_force: &s.base_force[..n],
        ext_moment: &s.ext_moment[..n],
        fixed: &fixed[..n],
        inv_mass: &inv_mass[..n],
        inv_inertia: &inv_inertia[..n],
        v0: &before.0[..n],
        w0: &before.1[..n],
        v1: &after.0[..n],
        w1: &after.1[..n],
    };
    let slots = match (kernel, damping) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `PairKernel::Avx2` is only held where the CPU has AVX2;
        // every slice of `c` has `n` entries (sliced above).
        (PairKernel::Avx2, Some(d)) => {
            let mut s = unsafe { energy_avx2::<false>(&c, k) };
            s[0] = d;
            s
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        (PairKernel::Avx2, None) => unsafe { energy_avx2::<true>(&c, k) },
        (_, Some(d)) => {
            // SAFETY: as above.
            let mut s = unsafe { energy_lanes::<f64, false>(&c, k) };
            s[0] = d;
            s
        }
        // SAFETY: as above.
        (_, None) => unsafe { energy_lanes::<f64, true>(&c, k) },
    };
    let sum = |a: [f64; 4]| ((a[0] + a[1]) + a[2]) + a[3];
    // The anchors' work, and their share of a fixed disk's force (not its
    // contacts' work).
    let (v0s, v1s) = (c.v0, c.v1);
    let (mut anchors, mut fixed_a) = (0.0, 0.0);
    for &(o, fa) in held {
        if c.fixed[o] {
            fixed_a += fa[0] * v0s[o][0] + fa[1] * v0s[o][1];
        } else {
            anchors += fa[0] * 0.5 * (v0s[o][0] + v1s[o][0]) + fa[1] * 0.5 * (v0s[o][1] + v1s[o][1]);
        }
    }
    MotionEnergy {
        damping: sum(slots[0]) * k.dtv,
        applied: sum(slots[1]) * k.dtv,
        anchors: anchors * k.dtv,
        fixed: (sum(slots[2]) + fixed_a) * k.dtv,
        sleep: sum(slots[3]) * k.dtv,
    }
}

/// What [`chunk_energy`] reads, every slice one entry a disk of the chunk.
struct EnergyChunk<'a> {
    force: &'a [[f64; 2]],
    moment: &'a [f64],
    base_force: &'a [[f64; 2]],
    ext_moment: &'a [f64],
    fixed: &'a [bool],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    v0: &'a [[f64; 2]],
    w0: &'a [f64],
    v1: &'a [[f64; 2]],
    w1: &'a [f64],
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn energy_avx2<const SLEEP: bool>(c: &EnergyChunk<'_>, k: Coef) -> [[f64; 4]; 4] {
    // SAFETY: the caller's promise.
    unsafe { energy_lanes::<F64x4, SLEEP>(c, k) }
}

/// The four sums (damping, applied loads, fixed disks, sleeping; each per
/// dt) of [`chunk_energy`] in four slots each; `SLEEP`: with the damping and
/// sleeping terms (else those are zero).
///
/// # Safety
/// Every slice of `c` has one length.
#[inline(always)]
unsafe fn energy_lanes<V: Lane, const SLEEP: bool>(c: &EnergyChunk<'_>, k: Coef) -> [[f64; 4]; 4] {
    let n = c.force.len();
    let w = V::WIDTH;
    let full = n / w * w;
    let mut acc = [V::splat(0.0); 4];
    let mut slots = [[0.0f64; 4]; 4];
    for o in (0..full).step_by(w) {
        // SAFETY: o + w <= full <= n, the length of every slice (the promise).
        let e = unsafe { energy_block::<V, SLEEP>(c, o, k) };
        if w == 1 {
            for (s, x) in slots.iter_mut().zip(e) {
                s[o % 4] += x.to_array()[0];
            }
        } else {
            acc = [acc[0] + e[0], acc[1] + e[1], acc[2] + e[2], acc[3] + e[3]];
        }
    }
    if w > 1 {
        slots = acc.map(|a| a.to_array());
    }
    for o in full..n {
        // SAFETY: o < n.
        let e = unsafe { energy_block::<f64, SLEEP>(c, o, k) };
        for (s, x) in slots.iter_mut().zip(e) {
            s[o % 4] += x;
        }
    }
    slots
}

/// Disks `o .. o + V::WIDTH`: their (damping, applied, fixed, sleep) terms per dt.
///
/// # Safety
/// `o + V::WIDTH` is at most the length of every slice of `c`.
#[inline(always)]
unsafe fn energy_block<V: Lane, const SLEEP: bool>(c: &EnergyChunk<'_>, o: usize, k: Coef) -> [V; 4] {
    // SAFETY (every access): o + WIDTH within each slice, the promise.
    let (fx, fy) = V::from_pairs(|q| unsafe { c.force.get_unchecked(o + q) });
    let (bx, by) = V::from_pairs(|q| unsafe { c.base_force.get_unchecked(o + q) });
    let (ux, uy) = V::from_pairs(|q| unsafe { c.v0.get_unchecked(o + q) });
    let (vx, vy) = V::from_pairs(|q| unsafe { c.v1.get_unchecked(o + q) });
    let m = V::from_fn(|q| unsafe { *c.moment.get_unchecked(o + q) });
    let mb = V::from_fn(|q| unsafe { *c.ext_moment.get_unchecked(o + q) });
    let w0 = V::from_fn(|q| unsafe { *c.w0.get_unchecked(o + q) });
    let w1 = V::from_fn(|q| unsafe { *c.w1.get_unchecked(o + q) });
    let fixed = V::mask_from_fn(|q| unsafe { *c.fixed.get_unchecked(o + q) });
    let (half, alpha) = (V::splat(0.5), V::splat(k.alpha));
    let (mx, my, mw) = (half * (ux + vx), half * (uy + vy), half * (w0 + w1));
    let (dx, dy, dw) = (alpha * fx.abs() * sign0(ux), alpha * fy.abs() * sign0(uy), alpha * m.abs() * sign0(w0));
    let free = !fixed;
    let damping = if SLEEP { V::keep(free, dx * mx + dy * my + dw * mw) } else { V::splat(0.0) };
    let applied = V::keep(free, bx * mx + by * my + mb * mw);
    let held = V::keep(fixed, V::splat(0.0) - ((fx - bx) * ux + (fy - by) * uy + (m - mb) * w0));
    let sleep = if SLEEP {
        let im = V::from_fn(|q| unsafe { *c.inv_mass.get_unchecked(o + q) });
        let ii = V::from_fn(|q| unsafe { *c.inv_inertia.get_unchecked(o + q) });
        let dtv = V::splat(k.dtv);
        let power = (fx - dx) * mx + (fy - dy) * my + (m - dw) * mw;
        let dk = half * (vx * vx + vy * vy - ux * ux - uy * uy) / (im * dtv) + half * (w1 * w1 - w0 * w0) / (ii * dtv);
        V::keep(free, power - dk)
    } else {
        V::splat(0.0)
    };
    [damping, applied, held, sleep]
}

/// One chunk's particles: their summed forces and moments, constants, and
/// the state the update advances in place. Every slice has one entry a
/// particle (the same length; [`integrate`] checks it).
pub(super) struct Chunk<'a> {
    pub force: &'a [[f64; 2]],
    pub moment: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub fixed: &'a [bool],
    /// Positions at the last neighbour rebuild (for the skin test).
    pub pos_ref: &'a [[f64; 2]],
    pub vel: &'a mut [[f64; 2]],
    pub omega: &'a mut [f64],
    pub pos: &'a mut [[f64; 2]],
    pub rot: &'a mut [f64],
}

/// The step's constants: local damping α, the velocity kick `dtv` (the
/// step, or the mean of two steps across a step change) and the step `dt`.
#[derive(Clone, Copy)]
pub(super) struct Coef {
    pub alpha: f64,
    pub dtv: f64,
    pub dt: f64,
}

impl Chunk<'_> {
    fn len(&self) -> usize {
        self.force.len()
    }

    /// Panics naming `who` unless every slice, and each of `more`, has the
    /// chunk's length.
    fn assert_lengths(&self, more: &[usize], who: &str) {
        let n = self.len();
        let own =
            [self.moment.len(), self.inv_mass.len(), self.inv_inertia.len(), self.fixed.len(), self.pos_ref.len()];
        let state = [self.vel.len(), self.omega.len(), self.pos.len(), self.rot.len()];
        assert!(own.iter().chain(&state).chain(more).all(|&l| l == n), "{who}: slices of unequal lengths");
    }
}

/// Advances every particle of `c`: for a free particle, per degree of
/// freedom `F_d = F − α·|F|·sign0(v)` and `v += F_d · (1/m) · dtv`; then
/// `x += v·dt`, `θ += ω·dt` (fixed particles keep their velocities).
/// Returns the largest squared displacement from `pos_ref` (0 at least).
pub(super) fn integrate(kernel: PairKernel, c: &mut Chunk<'_>, k: Coef) -> f64 {
    integrate_counting(kernel, c, k, None)
}

/// [`integrate`], and with `damping` the work of the local damping forces
/// over the step (`α|F|·sign0(v)·v̄` per degree of freedom and free disk, per
/// Δt) added into its slots: disk `o` of the chunk into slot `o mod 4`, so
/// that both builds add the same terms in the same order.
pub(super) fn integrate_counting(
    kernel: PairKernel,
    c: &mut Chunk<'_>,
    k: Coef,
    damping: Option<&mut [f64; 4]>,
) -> f64 {
    c.assert_lengths(&[], "integrate");
    match (kernel, damping) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `PairKernel::Avx2` is only ever held where the CPU has
        // AVX2 (`PairKernel::from_name` and `best` check it); the lengths
        // are checked above.
        (PairKernel::Avx2, None) => unsafe { integrate_avx2::<false>(c, k, &mut [0.0; 4]) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        (PairKernel::Avx2, Some(d)) => unsafe { integrate_avx2::<true>(c, k, d) },
        // SAFETY: the lengths are checked above.
        (_, None) => unsafe { integrate_lanes::<f64, false>(c, k, &mut [0.0; 4]) },
        // SAFETY: as above.
        (_, Some(d)) => unsafe { integrate_lanes::<f64, true>(c, k, d) },
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2<const COUNT: bool>(c: &mut Chunk<'_>, k: Coef, damping: &mut [f64; 4]) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { integrate_lanes::<F64x4, COUNT>(c, k, damping) }
}

/// Every particle of `c`, `V::WIDTH` at a time and the rest one at a time.
///
/// # Safety
/// The slices of `c` have one length.
#[inline(always)]
unsafe fn integrate_lanes<V: Lane, const COUNT: bool>(c: &mut Chunk<'_>, k: Coef, damping: &mut [f64; 4]) -> f64 {
    let w = V::WIDTH;
    let full = c.len() / w * w;
    let mut dmax = V::splat(0.0);
    let mut acc = V::splat(0.0);
    for o in (0..full).step_by(w) {
        // SAFETY: o + w <= full <= len, the caller's promise for the rest.
        let (d, e) = unsafe { block::<V, COUNT>(c, o, k, dmax) };
        dmax = d;
        if COUNT {
            if w == 1 {
                damping[o % 4] += e.to_array()[0];
            } else {
                acc = acc + e;
            }
        }
    }
    if COUNT && w > 1 {
        let a = acc.to_array();
        for q in 0..4 {
            damping[q] += a[q];
        }
    }
    // The lanes' running maxima, then the rest one at a time: the largest
    // of the same values (a NaN never wins a `>`), so the number one
    // running maximum over the particles in order gives.
    let mut d = dmax.to_array()[..w].iter().fold(0.0, |a, &x| if x > a { x } else { a });
    for o in full..c.len() {
        // SAFETY: as above.
        let (dn, e) = unsafe { block::<f64, COUNT>(c, o, k, d) };
        d = dn;
        if COUNT {
            damping[o % 4] += e;
        }
    }
    d
}

/// sign(x) with sign(0) = 0 (SPEC 3), as (x > 0 ? 1 : 0) − (x < 0 ? 1 : 0):
/// ±1.0 or +0.0, with no branch.
#[inline(always)]
fn sign0<V: Lane>(x: V) -> V {
    let (zero, one) = (V::splat(0.0), V::splat(1.0));
    V::keep(x.gt(zero), one) - V::keep(zero.gt(x), one)
}

/// The damped kick of one degree of freedom, in the order of the scalar
/// statement `v += (F − α·|F|·sign0(v)) · (1/m) · dtv`. A function, not a
/// closure: a closure does not take its caller's target features, so in a
/// build for a CPU without AVX its lane operations would not be inlined into
/// the AVX2 kernel (every one a call).
#[inline(always)]
fn kick<V: Lane>(f: V, v: V, inv: V, alpha: V, dtv: V) -> V {
    v + (f - alpha * f.abs() * sign0(v)) * inv * dtv
}

/// The local damping force's work per Δt in one degree of freedom,
/// `α|F|·sign0(u)·(u + v)/2` (`u`, `v`: the speed before and after the step).
#[inline(always)]
fn damping_work<V: Lane>(f: V, u: V, v: V, alpha: V) -> V {
    alpha * f.abs() * sign0(u) * (V::splat(0.5) * (u + v))
}

/// What an update reads of particles `o .. o + V::WIDTH` of a chunk, in lanes.
struct Lanes<V: Lane> {
    fx: V,
    fy: V,
    vx: V,
    vy: V,
    x: V,
    y: V,
    rx: V,
    ry: V,
    m: V,
    om: V,
    th: V,
    im: V,
    ii: V,
    free: V::Mask,
}

/// Loads particles `o .. o + V::WIDTH` of `c`.
///
/// # Safety
/// `o + V::WIDTH` is at most the length of every slice of `c`.
#[inline(always)]
unsafe fn load<V: Lane>(c: &Chunk<'_>, o: usize) -> Lanes<V> {
    let w = V::WIDTH;
    // SAFETY (every access below): o + w is within each slice (the promise).
    let (fx, fy) = V::from_pairs(|q| unsafe { c.force.get_unchecked(o + q) });
    let (vx, vy) = V::from_pairs(|q| unsafe { c.vel.get_unchecked(o + q) });
    let (x, y) = V::from_pairs(|q| unsafe { c.pos.get_unchecked(o + q) });
    let (rx, ry) = V::from_pairs(|q| unsafe { c.pos_ref.get_unchecked(o + q) });
    Lanes {
        fx,
        fy,
        vx,
        vy,
        x,
        y,
        rx,
        ry,
        m: V::load(unsafe { c.moment.get_unchecked(o..o + w) }),
        om: V::load(unsafe { c.omega.get_unchecked(o..o + w) }),
        th: V::load(unsafe { c.rot.get_unchecked(o..o + w) }),
        im: V::load(unsafe { c.inv_mass.get_unchecked(o..o + w) }),
        ii: V::load(unsafe { c.inv_inertia.get_unchecked(o..o + w) }),
        free: V::mask_from_fn(|q| unsafe { !*c.fixed.get_unchecked(o + q) }),
    }
}

/// Stores the new velocities, positions, spins and rotations of particles
/// `o .. o + V::WIDTH` of `c`.
///
/// # Safety
/// As [`load`].
#[inline(always)]
unsafe fn store<V: Lane>(c: &mut Chunk<'_>, o: usize, (vx, vy): (V, V), (x, y): (V, V), om: V, th: V) {
    let w = V::WIDTH;
    // SAFETY: w pairs of f64 from `o` within `vel` and `pos`.
    unsafe {
        V::write_pairs(vx, vy, c.vel.as_mut_ptr().add(o) as *mut f64, 2, w);
        V::write_pairs(x, y, c.pos.as_mut_ptr().add(o) as *mut f64, 2, w);
    }
    om.store(unsafe { c.omega.get_unchecked_mut(o..o + w) });
    th.store(unsafe { c.rot.get_unchecked_mut(o..o + w) });
}

/// Particles `o .. o + V::WIDTH` of `c`; returns the running maximum of
/// the squared displacement and, with `COUNT`, the damping forces' work per
/// Δt (else zero).
///
/// # Safety
/// `o + V::WIDTH` is at most the length of every slice of `c`.
#[inline(always)]
unsafe fn block<V: Lane, const COUNT: bool>(c: &mut Chunk<'_>, o: usize, k: Coef, dmax: V) -> (V, V) {
    // SAFETY: the caller's promise.
    let Lanes { fx, fy, vx, vy, x, y, rx, ry, m, om, th, im, ii, free } = unsafe { load::<V>(c, o) };
    let (alpha, dtv, dt) = (V::splat(k.alpha), V::splat(k.dtv), V::splat(k.dt));
    // Damped force and kick, per degree of freedom (the order of the scalar
    // statement `v += (F − α·|F|·sign0(v)) · (1/m) · dtv`).
    let (ux, uy, u0) = (vx, vy, om);
    let vx = V::select(free, kick(fx, vx, im, alpha, dtv), vx);
    let vy = V::select(free, kick(fy, vy, im, alpha, dtv), vy);
    let om = V::select(free, kick(m, om, ii, alpha, dtv), om);
    let (x, y) = (x + vx * dt, y + vy * dt);
    let th = th + om * dt;
    // SAFETY: the caller's promise.
    unsafe { store(c, o, (vx, vy), (x, y), om, th) };
    let (dx, dy) = (x - rx, y - ry);
    // The damping forces' work: α|F|·sign0(v)·v̄ per degree of freedom.
    let work = if COUNT {
        V::keep(
            free,
            damping_work(fx, ux, vx, alpha) + damping_work(fy, uy, vy, alpha) + damping_work(m, u0, om, alpha),
        )
    } else {
        V::splat(0.0)
    };
    // d2 > dmax ? d2 : dmax (a NaN never wins).
    ((dx * dx + dy * dy).max(dmax), work)
}

/// [`integrate`] with sleeping (the rules of `Params::sleep`): a free disk
/// at rest whose force and moment measures are at most `2·v_s` is not
/// moved; every other free disk is updated as by [`integrate`], then falls
/// asleep (velocity and spin set to +0) when its speeds and measures are
/// all below `v_s`. Sets bit `k % 64` of `moved[k / 64]` for each disk `k`
/// of the chunk that moved this step (nonzero velocity or spin after its
/// update, before it fell asleep), clears the others; returns the largest
/// squared displacement from `pos_ref`. Either build gives the same bits.
pub(super) fn integrate_sleep(
    kernel: PairKernel,
    c: &mut Chunk<'_>,
    k: Coef,
    nap: Sleep,
    radius: &[f64],
    moved: &mut [u64],
) -> f64 {
    c.assert_lengths(&[radius.len()], "integrate_sleep");
    assert!(moved.len() == c.len().div_ceil(64), "integrate_sleep: one mask word a 64 disks");
    moved.fill(0);
    match kernel {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `integrate`; the lengths are checked above.
        PairKernel::Avx2 => unsafe { integrate_sleep_avx2(c, k, nap, radius, moved) },
        // SAFETY: the lengths are checked above.
        _ => unsafe { integrate_sleep_lanes::<f64>(c, k, nap, radius, moved) },
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_sleep_avx2(c: &mut Chunk<'_>, k: Coef, nap: Sleep, radius: &[f64], moved: &mut [u64]) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { integrate_sleep_lanes::<F64x4>(c, k, nap, radius, moved) }
}

/// # Safety
/// The slices of `c` and `radius` have one length, `moved` one word per 64.
#[inline(always)]
unsafe fn integrate_sleep_lanes<V: Lane>(
    c: &mut Chunk<'_>,
    k: Coef,
    nap: Sleep,
    radius: &[f64],
    moved: &mut [u64],
) -> f64 {
    let w = V::WIDTH;
    let full = c.len() / w * w;
    let mut dmax = V::splat(0.0);
    for o in (0..full).step_by(w) {
        // SAFETY: o + w <= full <= len (the promise); o % 64 + w <= 64.
        let (d, b) = unsafe { block_sleep::<V>(c, o, k, nap, radius, dmax) };
        dmax = d;
        moved[o / 64] |= u64::from(b) << (o % 64);
    }
    let mut d = dmax.to_array()[..w].iter().fold(0.0, |a, &x| if x > a { x } else { a });
    for o in full..c.len() {
        // SAFETY: as above.
        let (dd, b) = unsafe { block_sleep::<f64>(c, o, k, nap, radius, d) };
        d = dd;
        moved[o / 64] |= u64::from(b) << (o % 64);
    }
    d
}

/// Particles `o .. o + V::WIDTH` of `c` with sleeping; returns the running
/// maximum of the squared displacement and the lanes that moved (bits).
///
/// # Safety
/// `o + V::WIDTH` is at most the length of every slice of `c` and of `radius`.
#[inline(always)]
unsafe fn block_sleep<V: Lane>(c: &mut Chunk<'_>, o: usize, k: Coef, nap: Sleep, radius: &[f64], dmax: V) -> (V, u32) {
    // SAFETY: the caller's promise (for `c` and for `radius`).
    let Lanes { fx, fy, vx, vy, x, y, rx, ry, m, om, th, im, ii, free } = unsafe { load::<V>(c, o) };
    let r = V::load(unsafe { radius.get_unchecked(o..o + V::WIDTH) });
    let (alpha, dtv, dt) = (V::splat(k.alpha), V::splat(k.dtv), V::splat(k.dt));
    let (zero, vs, vs2, tau) = (V::splat(0.0), V::splat(nap.speed), V::splat(2.0 * nap.speed), V::splat(nap.time));
    // The force and moment measures: the speed each would add in τ.
    let qf = fx.abs().max(fy.abs()) * im * tau;
    let qm = m.abs() * ii * tau * r;
    // At rest and lightly loaded: stays (a NaN measure fails `ge` and moves).
    let rest = !vx.abs().max(vy.abs()).max(om.abs()).gt(zero);
    let stay = rest & vs2.ge(qf) & vs2.ge(qm);
    let moves = free & !stay;
    let vx = V::select(moves, kick(fx, vx, im, alpha, dtv), vx);
    let vy = V::select(moves, kick(fy, vy, im, alpha, dtv), vy);
    let om = V::select(moves, kick(m, om, ii, alpha, dtv), om);
    let (x, y) = (x + vx * dt, y + vy * dt);
    let th = th + om * dt;
    let moved = vx.abs().max(vy.abs()).max(om.abs()).gt(zero);
    // Falls asleep: every speed and measure below v_s (strictly; a NaN
    // fails `gt` and stays awake).
    let naps = free & vs.gt(vx.abs().max(vy.abs()).max(om.abs() * r)) & vs.gt(qf) & vs.gt(qm);
    let (vx, vy, om) = (V::select(naps, zero, vx), V::select(naps, zero, vy), V::select(naps, zero, om));
    // SAFETY: the caller's promise.
    unsafe { store(c, o, (vx, vy), (x, y), om, th) };
    let (dx, dy) = (x - rx, y - ry);
    ((dx * dx + dy * dy).max(dmax), V::bits(moved))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Pair;
    use crate::rng::Rng;
    use crate::sim::Contacts;

    /// The old per-particle statement of the update, the reference.
    fn reference(c: &mut Chunk<'_>, k: Coef) -> f64 {
        let s0 = |x: f64| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        let mut dmax2 = 0.0f64;
        for o in 0..c.len() {
            let (f, m) = (c.force[o], c.moment[o]);
            let (mut vk, mut wk, mut xk) = (c.vel[o], c.omega[o], c.pos[o]);
            if !c.fixed[o] {
                for d in 0..2 {
                    let fd = f[d] - k.alpha * f[d].abs() * s0(vk[d]);
                    vk[d] += fd * c.inv_mass[o] * k.dtv;
                }
                let md = m - k.alpha * m.abs() * s0(wk);
                wk += md * c.inv_inertia[o] * k.dtv;
            }
            xk[0] += vk[0] * k.dt;
            xk[1] += vk[1] * k.dt;
            (c.vel[o], c.omega[o], c.pos[o]) = (vk, wk, xk);
            c.rot[o] += wk * k.dt;
            let (dx, dy) = (xk[0] - c.pos_ref[o][0], xk[1] - c.pos_ref[o][1]);
            let d2 = dx * dx + dy * dy;
            dmax2 = if d2 > dmax2 { d2 } else { dmax2 };
        }
        dmax2
    }

    /// Random pairs among `n` particles (i < j, sorted; j among the next
    /// `w`, each with probability `p`) with random outputs, and their
    /// adjacency in chunks.
    fn contacts(n: u32, (w, p): (u32, f64), chunk: usize, seed: u64) -> Contacts {
        let mut rng = Rng::new(seed);
        let mut c = Contacts::new();
        for i in 0..n {
            for j in i + 1..(i + 1 + w).min(n) {
                if rng.uniform() < p {
                    c.pairs.push(Pair::new(i, j));
                }
            }
        }
        c.reset_outputs();
        let np = c.pairs.len();
        for o in &mut c.out[..np] {
            *o = PairOut {
                f: [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)],
                ti: rng.range(-1.0, 1.0),
                tj: rng.range(-1.0, 1.0),
            };
        }
        c.build_adjacency(n as usize, chunk);
        c
    }

    #[test]
    fn gather_sums_in_pair_order_with_either_loop() {
        let n = 150;
        // About 5 pairs a side: shapes around (5, 5), some of them the
        // constant ones (15-particle chunks); 2 and 9: only the loop of
        // run-time lengths.
        for (per, seed) in [((6, 0.85), 1), ((3, 0.7), 2), ((12, 0.75), 3)] {
            let c = contacts(n, per, 15, seed);
            assert!(c.entries_valid());
            let mut rng = Rng::new(seed + 10);
            let base: Vec<[f64; 2]> = (0..n).map(|_| [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)]).collect();
            let ext: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
            // The reference: base, then every pair of the particle in pair
            // order, −f as i and +f as j.
            let (mut want_f, mut want_m) = (base.clone(), ext.clone());
            for (p, o) in c.pairs.iter().zip(&c.out) {
                let (i, j) = (p.i as usize, p.j as usize);
                want_f[i] = [want_f[i][0] + -o.f[0], want_f[i][1] + -o.f[1]];
                want_m[i] += o.ti;
                want_f[j] = [want_f[j][0] + o.f[0], want_f[j][1] + o.f[1]];
                want_m[j] += o.tj;
            }
            let wc_off = [0u32; 16];
            let mut shapes = Vec::new();
            for (t, row) in c.rows.iter().enumerate() {
                let r = t * 15..t * 15 + row.count;
                let s = Sums {
                    rows: &c.adj[row.base..row.base + row.count * row.len()],
                    as_j: row.as_j,
                    as_i: row.as_i,
                    outs: &c.out,
                    wcs: &[],
                    wc_off: &wc_off[..row.count + 1],
                    base_force: &base[r.clone()],
                    ext_moment: &ext[r.clone()],
                };
                shapes.push((row.as_j, row.as_i));
                for dynamic in [false, true] {
                    let (mut f, mut m) = (vec![[0.0; 2]; row.count], vec![0.0; row.count]);
                    // SAFETY: a valid adjacency (tested above), no wall contacts.
                    let resid = unsafe {
                        if dynamic {
                            gather_in::<0, 0>(&s, &mut f, &mut m)
                        } else {
                            gather(&s, &mut f, &mut m)
                        }
                    };
                    assert_eq!(resid.to_bits(), 0);
                    let bits = |v: &[[f64; 2]]| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
                    assert_eq!(bits(&f), bits(&want_f[r.clone()]), "ticket {t} {:?}", (row.as_j, row.as_i));
                    let b1 = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(b1(&m), b1(&want_m[r.clone()]));
                }
            }
            if seed == 1 {
                assert!(shapes.iter().any(|&(j, i)| (4..=6).contains(&j) && (4..=6).contains(&i)), "{shapes:?}");
            }
        }
    }

    #[test]
    fn the_validity_test_refuses_a_wrong_side_or_shape() {
        let c = contacts(60, (6, 0.7), 16, 4);
        assert!(c.entries_valid());
        // An entry as j without its +8, or one past the padding outputs.
        let row = c.rows[1];
        for (at, e) in [(row.base, c.adj[row.base] & !8), (row.base + row.as_j, (c.pairs.len() as u32 + 2) << 5)] {
            let mut bad = c.clone();
            bad.adj[at] = e;
            assert!(!bad.entries_valid(), "{at} {e}");
        }
        let mut bad = c.clone();
        bad.rows[1].count += 1;
        assert!(!bad.entries_valid());
        let mut bad = c.clone();
        bad.out.pop();
        assert!(!bad.entries_valid());
    }

    #[test]
    fn sign0_is_zero_at_zero() {
        let s: [f64; 4] = [2.5, -1e-300, 0.0, -0.0].map(sign0::<f64>);
        assert_eq!(s.map(f64::to_bits), [1.0f64, -1.0, 0.0, 0.0].map(f64::to_bits));
    }

    #[test]
    fn both_builds_match_the_per_particle_update_bit_for_bit() {
        let mut rng = Rng::new(11);
        // 4k + 3 particles (a remainder); every fifth value zero (sign0(0)
        // = 0, a free particle at rest), every seventh particle fixed.
        let n = 103;
        let mut vals =
            |s: f64| -> Vec<f64> { (0..2 * n).map(|k| if k % 5 == 0 { 0.0 } else { rng.range(-s, s) }).collect() };
        let pairs = |v: Vec<f64>| -> Vec<[f64; 2]> { v.chunks(2).map(|c| [c[0], c[1]]).collect() };
        let (force, vel0, pos0, pos_ref) = (pairs(vals(1.0)), pairs(vals(1.0)), pairs(vals(1.0)), pairs(vals(1.0)));
        let (moment, omega0, rot0) = (vals(1.0)[..n].to_vec(), vals(1.0)[n..].to_vec(), vals(3.0)[..n].to_vec());
        let inv_mass: Vec<f64> = vals(1.0)[..n].iter().map(|x| 1.0 + x.abs()).collect();
        let inv_inertia: Vec<f64> = vals(1.0)[..n].iter().map(|x| 3.0 + x.abs()).collect();
        let fixed: Vec<bool> = (0..n).map(|k| k % 7 == 3).collect();
        let k = Coef { alpha: 0.7, dtv: 1.3e-3, dt: 1.1e-3 };
        let run = |f: &dyn Fn(&mut Chunk<'_>) -> f64| {
            let (mut vel, mut omega, mut pos, mut rot) = (vel0.clone(), omega0.clone(), pos0.clone(), rot0.clone());
            let mut c = Chunk {
                force: &force,
                moment: &moment,
                inv_mass: &inv_mass,
                inv_inertia: &inv_inertia,
                fixed: &fixed,
                pos_ref: &pos_ref,
                vel: &mut vel,
                omega: &mut omega,
                pos: &mut pos,
                rot: &mut rot,
            };
            let d = f(&mut c);
            let bits = |v: &[[f64; 2]]| v.iter().flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            let b1 = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (d.to_bits(), bits(&vel), b1(&omega), bits(&pos), b1(&rot))
        };
        let want = run(&|c| reference(c, k));
        for kernel in [PairKernel::Scalar, PairKernel::Avx2].into_iter().filter(|x| x.available()) {
            assert!(want == run(&|c| integrate(kernel, c, k)), "{kernel:?}");
        }
        // A fixed particle keeps its velocity (particle 3's x is value 6).
        assert_eq!(want.1[6], vel0[3][0].to_bits());
    }
}
