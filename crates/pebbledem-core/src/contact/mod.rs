//! Contacts: what a contact is (pairs, their history and output, the break
//! log) and the laws and kernels that compute its force.
//!
//! - [`law`]: the linear contact with Coulomb slip and dashpots, and the
//!   linear parallel bond (SPEC section 2, paper Eq. 1–10);
//! - [`friction`]: friction laws of wall contacts (Coulomb, Stribeck);
//! - [`disk_disk`]: the disk–disk kernel (geometry → laws → forces);
//! - [`disk_wall`]: the disk–wall kernel.
//!
//! Sign conventions, for a pair (i, j) with i < j:
//! - `n` is the unit normal from i to j, `t = (-n_y, n_x)` the tangent;
//! - the gap `g = d − (R_i + R_j)` is negative when the disks overlap;
//! - every stored force is the force **on j** (i feels the opposite);
//!   `fn` components are along `n` (positive pushes j away from i), `fs`
//!   components along `t`;
//! - the bond normal force `bond_fn` is positive in tension (it pulls j
//!   towards i) and the bond moment `bond_m` acts on j (i feels −`bond_m`);
//!   a softening bond stores its undamaged forces and carries `(1 − D)` of
//!   them (`law::soften`).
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

pub(crate) mod disk_disk;
pub(crate) mod disk_wall;
pub mod friction;
pub(crate) mod lanes;
pub(crate) mod law;

pub use disk_disk::PairKernel;

/// Bond state of a pair.
pub const BOND_NONE: u8 = 0;
/// The pair carries an intact parallel bond.
pub const BOND_INTACT: u8 = 1;
/// The pair carried a bond that broke.
pub const BOND_BROKEN: u8 = 2;

/// The unit of a bond's strength factors: a factor is kept as a 12-bit
/// integer code `q`, the factor `q/1024` (so in [1/1024, 4095/1024]).
pub const STRENGTH_UNIT: u32 = 1024;

/// The factor `q/1024` of a strength code `q` (< 2^52), exactly, by the
/// bits of 2^52 + q less 2^52: no integer-to-float conversion, whose
/// instruction's false dependency on its destination register stalled the
/// pair kernel behind its divisions (a 7× slower step).
#[inline(always)]
fn code_factor(q: u32) -> f64 {
    const TWO52: f64 = 4_503_599_627_370_496.0;
    (f64::from_bits(TWO52.to_bits() | u64::from(q)) - TWO52) * (1.0 / STRENGTH_UNIT as f64)
}

/// The three bytes of [`Pair::strength`] for the codes `ten` and `coh`
/// (each below 4096).
pub const fn strength_codes(ten: u32, coh: u32) -> [u8; 3] {
    [(ten & 0xff) as u8, ((ten >> 8) & 0x0f) as u8 | ((coh & 0x0f) << 4) as u8, ((coh >> 4) & 0xff) as u8]
}

/// The code of a strength factor `f` (rounded to 1/[`STRENGTH_UNIT`], kept in [1, 4095]).
pub fn strength_code(f: f64) -> u32 {
    ((f * STRENGTH_UNIT as f64).round() as i64).clamp(1, 4095) as u32
}

/// A bond's strength factors (tensile, shear) drawn for the pair `key`
/// (`(i << 32) | j`) under the seed `seed`: each `1 + cv·z` with `z` a
/// standard normal (Box–Muller on the pair's own stream, so the draw does
/// not depend on the order bonds are made in, nor on threads), redrawn
/// until it lies in (0, 4) (a normal truncated there), then rounded to its
/// code. A coefficient of variation of 0 gives the factor 1 exactly.
pub fn draw_strength(seed: u64, key: u64, ten_cv: f64, coh_cv: f64) -> [u8; 3] {
    let mut rng = crate::rng::Rng::new(seed ^ key.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let mut one = |cv: f64| {
        if cv <= 0.0 {
            return STRENGTH_UNIT;
        }
        loop {
            let (u1, u2) = (1.0 - rng.uniform(), rng.uniform());
            let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            let f = 1.0 + cv * z;
            if f > 0.5 / STRENGTH_UNIT as f64 && f < 4095.5 / STRENGTH_UNIT as f64 {
                return strength_code(f);
            }
        }
    };
    let t = one(ten_cv);
    let c = one(coh_cv);
    strength_codes(t, c)
}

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

/// A candidate pair with its history and this step's output. `repr(C)`:
/// the pair kernel loads and stores the f64 fields two at a time
/// (`gref, fs`, `bond_fn, bond_fs`, `bond_m, lin_fn`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Pair {
    /// First particle (i < j).
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Bond state (`BOND_*`).
    pub bond: u8,
    /// The bond's strength factors (tensile, shear), two 12-bit codes in
    /// units of 1/[`STRENGTH_UNIT`] ([`Pair::ten_factor`], [`Pair::coh_factor`]):
    /// its σ̄_c and c̄ are the material's times these; 1 and 1 without a
    /// strength spread. In the struct's padding, beside `bond`.
    pub strength: [u8; 3],
    /// Damage driver κ of a softening bond: the largest ratio of stress to
    /// strength it has seen (1 until its strength is first reached;
    /// `law::soften`). In the struct's padding, so a pair stays 64 bytes.
    pub kappa: f32,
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
#[repr(C)]
pub struct PairOut {
    /// Total force on j (i feels the opposite), N.
    pub f: [f64; 2],
    /// Moment on i, N·m.
    pub ti: f64,
    /// Moment on j, N·m.
    pub tj: f64,
}

impl PairOut {
    /// The outputs as rows `[fx, fy, ti, tj]` (the struct's `repr(C)` layout).
    #[inline]
    pub(crate) fn as_rows_mut(outs: &mut [PairOut]) -> &mut [[f64; 4]] {
        const _: () = assert!(std::mem::size_of::<PairOut>() == 32 && std::mem::align_of::<PairOut>() == 8);
        // SAFETY: `PairOut` is `repr(C)` of four f64 (fx, fy, ti, tj), the
        // size and alignment of `[f64; 4]` (asserted above).
        unsafe { std::slice::from_raw_parts_mut(outs.as_mut_ptr() as *mut [f64; 4], outs.len()) }
    }
}

impl Pair {
    /// f64 places from one pair to the next.
    pub(crate) const STRIDE: usize = std::mem::size_of::<Pair>() / 8;
    /// Offsets (in f64) of the three history pairs (`gref, fs`), (`bond_fn,
    /// bond_fs`), (`bond_m, lin_fn`).
    pub(crate) const HISTORY: [usize; 3] = {
        use std::mem::offset_of;
        assert!(std::mem::size_of::<Pair>() == 64);
        assert!(offset_of!(Pair, fs) == offset_of!(Pair, gref) + 8);
        assert!(offset_of!(Pair, bond_fs) == offset_of!(Pair, bond_fn) + 8);
        assert!(offset_of!(Pair, lin_fn) == offset_of!(Pair, bond_m) + 8);
        [offset_of!(Pair, gref) / 8, offset_of!(Pair, bond_fn) / 8, offset_of!(Pair, bond_m) / 8]
    };

    /// Two adjacent history fields from offset `at` (one of [`Pair::HISTORY`]).
    #[inline(always)]
    pub(crate) fn history(&self, at: usize) -> &[f64; 2] {
        debug_assert!(Pair::HISTORY.contains(&at));
        // SAFETY: `at` is the offset of two adjacent f64 fields of this
        // `repr(C)` struct (asserted in `HISTORY`).
        unsafe { &*((self as *const Pair as *const f64).add(at) as *const [f64; 2]) }
    }

    /// A fresh, unbonded pair.
    pub fn new(i: u32, j: u32) -> Self {
        Pair {
            i,
            j,
            bond: BOND_NONE,
            strength: Pair::UNIT_STRENGTH,
            kappa: 1.0,
            gref: 0.0,
            fs: 0.0,
            bond_fn: 0.0,
            bond_fs: 0.0,
            bond_m: 0.0,
            lin_fn: 0.0,
        }
    }

    /// The codes of strength factors 1 and 1.
    pub const UNIT_STRENGTH: [u8; 3] = strength_codes(STRENGTH_UNIT, STRENGTH_UNIT);

    /// Factor on the material's tensile strength σ̄_c of this pair's bond.
    #[inline(always)]
    pub fn ten_factor(&self) -> f64 {
        code_factor(self.strength_word() >> 8 & 0x0fff)
    }

    /// Bytes 8..12 of the pair (`bond` and the three strength bytes) as one
    /// little-endian word, read by one 32-bit load. (Assembled from the bytes,
    /// the pair kernel's build put the word together with SSE4a's `insertq`,
    /// a legacy-SSE instruction that stalls on the AVX registers around it:
    /// the step ran 3.5× slower.)
    #[inline(always)]
    fn strength_word(&self) -> u32 {
        const {
            use std::mem::offset_of;
            assert!(offset_of!(Pair, bond) == 8 && offset_of!(Pair, strength) == 9);
        }
        // SAFETY: bytes 8..12 of this `repr(C)` struct are `bond` and
        // `strength` (asserted above), plain bytes; the read is unaligned-safe.
        let w = unsafe { std::ptr::read_unaligned((self as *const Pair as *const u8).add(8) as *const u32) };
        u32::from_le(w)
    }

    /// Factor on the material's cohesion c̄ of this pair's bond.
    #[inline(always)]
    pub fn coh_factor(&self) -> f64 {
        code_factor(self.strength_word() >> 20)
    }

    /// Sort key (i, j).
    #[inline]
    pub fn key(&self) -> u64 {
        ((self.i as u64) << 32) | self.j as u64
    }
}

/// Geometry and kinematics of one contact, as the kernels need them.
pub(crate) struct Kin<V = f64> {
    /// Gap (m).
    pub g: V,
    /// Normal relative velocity δ̇_n (positive separating).
    pub vn: V,
    /// Tangential relative velocity δ̇_s at the contact point.
    pub vs: V,
}

/// The constants a contact law reads besides the contact's own state: the
/// pair's parameters, their derived constants and the time step.
pub(crate) struct Law<'a> {
    /// Contact parameters of the pair.
    pub props: &'a crate::material::ContactProps,
    /// Their derived constants.
    pub der: &'a crate::material::Derived,
    /// Time step (s).
    pub dt: f64,
}

/// The two radii of a pair, the disks' thickness and `1/(R_i + R_j)`.
#[derive(Clone, Copy)]
pub(crate) struct PairGeom<V = f64> {
    /// Radius of i (m).
    pub ri: V,
    /// Radius of j (m).
    pub rj: V,
    /// Out-of-plane thickness (m).
    pub t: V,
    /// `1/(R_i + R_j)` (1/m).
    pub inv_l: V,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments(cv: f64, coh: bool) -> (f64, f64, f64, f64) {
        let n = 40_000u64;
        let f: Vec<f64> = (0..n)
            .map(|k| {
                let p = Pair { strength: draw_strength(5, (k << 32) | (k + 1), cv, 0.5 * cv), ..Pair::new(0, 1) };
                if coh {
                    p.coh_factor()
                } else {
                    p.ten_factor()
                }
            })
            .collect();
        let mean = f.iter().sum::<f64>() / n as f64;
        let sd = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        (mean, sd, f.iter().cloned().fold(f64::INFINITY, f64::min), f.iter().cloned().fold(0.0, f64::max))
    }

    /// The strength factors follow the stated normal: mean 1 and standard
    /// deviation cv to within 3 standard errors of 40,000 draws (and the
    /// 1/2048 rounding), the shear one with its own cv; inside (0, 4).
    #[test]
    fn strength_factors_follow_the_stated_normal() {
        for cv in [0.1, 0.3] {
            for (coh, want) in [(false, cv), (true, 0.5 * cv)] {
                let (mean, sd, lo, hi) = moments(cv, coh);
                let se = want / 200.0;
                assert!((mean - 1.0).abs() < 3.0 * se + 1e-3, "cv {cv}: mean {mean}");
                assert!((sd / want - 1.0).abs() < 0.03, "cv {cv}: sd {sd} against {want}");
                assert!(lo > 0.0 && hi < 4.0);
            }
        }
        // A wide spread is truncated, never zero or negative.
        let (_, _, lo, hi) = moments(0.95, false);
        assert!(lo >= 1.0 / STRENGTH_UNIT as f64 && hi <= 4095.0 / STRENGTH_UNIT as f64);
    }

    /// No spread gives the factors 1 exactly; the codes round-trip; the draw
    /// is the pair's own (the same key, the same factors; another seed,
    /// others).
    #[test]
    fn strength_codes_round_trip_and_draws_are_per_pair() {
        let p = Pair { strength: draw_strength(9, 77, 0.0, 0.0), ..Pair::new(0, 1) };
        assert_eq!((p.ten_factor(), p.coh_factor()), (1.0, 1.0));
        assert_eq!(p.strength, Pair::UNIT_STRENGTH);
        for (t, c) in [(1, 4095), (4095, 1), (1024, 2047), (3000, 17)] {
            let q = Pair { strength: strength_codes(t, c), ..Pair::new(0, 1) };
            assert_eq!((q.ten_factor(), q.coh_factor()), (t as f64 / 1024.0, c as f64 / 1024.0));
        }
        assert_eq!(draw_strength(9, 77, 0.3, 0.2), draw_strength(9, 77, 0.3, 0.2));
        assert_ne!(draw_strength(9, 77, 0.3, 0.2), draw_strength(10, 77, 0.3, 0.2));
        assert_eq!(strength_code(1.0), STRENGTH_UNIT);
    }
}
