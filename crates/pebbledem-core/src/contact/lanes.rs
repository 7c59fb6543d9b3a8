//! Lanes: the number type the contact laws are written in, so that one
//! source runs one contact at a time (`f64`) or four at once in an AVX
//! register ([`F64x4`]).
//!
//! Every operation is an IEEE operation whose result is defined bit for bit
//! (add, sub, mul, div and sqrt correctly rounded; no FMA), and the few whose
//! scalar form in Rust is looser are pinned to the vector instruction's
//! meaning on both sides: `max(a, b)` is `a > b ? a : b` (`vmaxpd`), `min`
//! is `a < b ? a : b` (`vminpd`), comparisons are the ordered ones of Rust's
//! `>` and `>=`. So the same code gives the same bits in either lane type.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// A lane of f64 values and its comparison mask.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// The result of a comparison, lane by lane.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// Values a lane holds.
    const WIDTH: usize;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane `k` holds `f(k)` (built in registers, not through memory: a
    /// vector load of values just stored one by one stalls).
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
    /// The mask whose lane `k` is `f(k)` (built in integer registers from
    /// the flags, without a branch a lane).
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> Self::Mask;
    /// The lanes, in the first `WIDTH` places.
    fn to_array(self) -> [f64; 4];
    /// Lane `k` from `s[k]` (`s` holds at least `WIDTH` values).
    fn load(s: &[f64]) -> Self;
    /// Lane `k` into `s[k]` (`s` holds at least `WIDTH` values).
    fn store(self, s: &mut [f64]);
    /// Two lanes from `WIDTH` pairs of values: lane `k` of the first is
    /// `f(k)[0]`, of the second `f(k)[1]` (an x, y pair loaded as one).
    fn from_pairs<'a>(f: impl Fn(usize) -> &'a [f64; 2]) -> (Self, Self);
    /// Four lanes from `WIDTH` rows of four values: lane `k` of the `q`-th
    /// is `f(k)[q]` (rows loaded whole and transposed).
    fn from_rows<'a>(f: impl Fn(usize) -> &'a [f64; 4]) -> [Self; 4];
    /// Writes row `k` = `[a_k, b_k, c_k, d_k]` into `out[k]`, for every row
    /// of `out` (at most `WIDTH`).
    fn write_rows(a: Self, b: Self, c: Self, d: Self, out: &mut [[f64; 4]]);
    /// Writes `[a_k, b_k]` to `base + k·stride` for `k < n` (`n ≤ WIDTH`).
    ///
    /// # Safety
    /// Each of those `n` places must be two f64 the caller may write.
    unsafe fn write_pairs(a: Self, b: Self, base: *mut f64, stride: usize, n: usize);
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// |x| (the sign bit cleared).
    fn abs(self) -> Self;
    /// `self > o ? self : o`.
    fn max(self, o: Self) -> Self;
    /// `self < o ? self : o`.
    fn min(self, o: Self) -> Self;
    /// `self > o` (false with a NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self >= o` (false with a NaN).
    fn ge(self, o: Self) -> Self::Mask;
    /// `m ? a : b`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `m ? x : +0.0`, lane by lane, as a bitwise and with the mask (no
    /// branch in either lane type).
    fn keep(m: Self::Mask, x: Self) -> Self;
    /// True when some lane of `m` is set.
    fn any(m: Self::Mask) -> bool;
    /// Bit `k` set where lane `k` of `m` is (the first `WIDTH` bits).
    fn bits(m: Self::Mask) -> u32;
}

impl Lane for f64 {
    type Mask = bool;
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> bool {
        f(0)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn load(s: &[f64]) -> f64 {
        s[0]
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[0] = self;
    }
    #[inline(always)]
    fn from_pairs<'a>(f: impl Fn(usize) -> &'a [f64; 2]) -> (f64, f64) {
        let v = f(0);
        (v[0], v[1])
    }
    #[inline(always)]
    fn from_rows<'a>(f: impl Fn(usize) -> &'a [f64; 4]) -> [f64; 4] {
        *f(0)
    }
    #[inline(always)]
    fn write_rows(a: f64, b: f64, c: f64, d: f64, out: &mut [[f64; 4]]) {
        out[0] = [a, b, c, d];
    }
    #[inline(always)]
    unsafe fn write_pairs(a: f64, b: f64, base: *mut f64, _stride: usize, _n: usize) {
        // SAFETY: the caller's promise.
        unsafe { (base as *mut [f64; 2]).write_unaligned([a, b]) }
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        if self < o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn bits(m: bool) -> u32 {
        u32::from(m)
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn keep(m: bool, x: f64) -> f64 {
        f64::from_bits(u64::from(m).wrapping_neg() & x.to_bits())
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::F64x4;

#[cfg(target_arch = "x86_64")]
mod avx {
    //! Four f64 lanes in an AVX register. The intrinsics are inlined only
    //! into code compiled with AVX (the AVX2 build of the pair pass, or a
    //! build for a CPU with AVX); nothing here runs on a CPU without it.
    //!
    //! In a build for a baseline without AVX (x86-64-v2, the shipped one)
    //! code generic over [`Lane`] must reach its `#[target_feature]` kernel
    //! through `#[inline(always)]` functions only: a closure, or a function
    //! left to the inliner's judgement, is compiled without AVX, and every
    //! lane operation in it becomes a call (`objdump -d` of the library then
    //! shows calls to `core_arch` functions; there are none today).
    use super::Lane;
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    /// Four f64 lanes.
    #[derive(Clone, Copy)]
    pub(crate) struct F64x4(__m256d);

    /// Four comparison lanes (all bits set: true).
    #[derive(Clone, Copy)]
    pub(crate) struct M64x4(__m256d);

    macro_rules! binop {
        ($tr:ident, $f:ident, $ty:ident, $intr:ident) => {
            impl $tr for $ty {
                type Output = $ty;
                #[inline(always)]
                fn $f(self, o: $ty) -> $ty {
                    // SAFETY: only reached on a CPU with AVX (module doc).
                    $ty(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    binop!(Add, add, F64x4, _mm256_add_pd);
    binop!(Sub, sub, F64x4, _mm256_sub_pd);
    binop!(Mul, mul, F64x4, _mm256_mul_pd);
    binop!(Div, div, F64x4, _mm256_div_pd);
    binop!(BitAnd, bitand, M64x4, _mm256_and_pd);
    binop!(BitOr, bitor, M64x4, _mm256_or_pd);

    impl Neg for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn neg(self) -> F64x4 {
            // SAFETY: as above. Flips the sign bit, as f64's negation does.
            F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Not for M64x4 {
        type Output = M64x4;
        #[inline(always)]
        fn not(self) -> M64x4 {
            // SAFETY: as above.
            M64x4(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
        }
    }

    impl Lane for F64x4 {
        type Mask = M64x4;
        const WIDTH: usize = 4;
        #[inline(always)]
        fn splat(x: f64) -> F64x4 {
            // SAFETY: as above.
            F64x4(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn from_fn(f: impl Fn(usize) -> f64) -> F64x4 {
            // SAFETY: as above.
            F64x4(unsafe { _mm256_set_pd(f(3), f(2), f(1), f(0)) })
        }
        #[inline(always)]
        fn mask_from_fn(f: impl Fn(usize) -> bool) -> M64x4 {
            // All bits set where true (0 − 1), as a comparison's mask.
            let m = |k: usize| -i64::from(f(k));
            // SAFETY: as above.
            M64x4(unsafe { _mm256_castsi256_pd(_mm256_set_epi64x(m(3), m(2), m(1), m(0))) })
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            // SAFETY: four values into a four-value array; AVX as above.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn load(s: &[f64]) -> F64x4 {
            assert!(s.len() >= 4);
            // SAFETY: four values in bounds (checked); AVX as above.
            F64x4(unsafe { _mm256_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            assert!(s.len() >= 4);
            // SAFETY: four values in bounds (checked); AVX as above.
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn from_pairs<'a>(f: impl Fn(usize) -> &'a [f64; 2]) -> (F64x4, F64x4) {
            // SAFETY: each pointer is a reference to two f64; AVX as above.
            unsafe {
                let ld = |k: usize| _mm_loadu_pd(f(k).as_ptr());
                // [x0 y0 x2 y2] and [x1 y1 x3 y3], then x and y apart.
                let a = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(ld(0)), ld(2));
                let b = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(ld(1)), ld(3));
                (F64x4(_mm256_unpacklo_pd(a, b)), F64x4(_mm256_unpackhi_pd(a, b)))
            }
        }
        #[inline(always)]
        fn from_rows<'a>(f: impl Fn(usize) -> &'a [f64; 4]) -> [F64x4; 4] {
            // SAFETY: each pointer is a reference to four f64; AVX as above.
            // Columns from rows: a 4 × 4 transpose in registers.
            unsafe {
                let ld = |k: usize| _mm256_loadu_pd(f(k).as_ptr());
                let (r0, r1, r2, r3) = (ld(0), ld(1), ld(2), ld(3));
                let t0 = _mm256_unpacklo_pd(r0, r1); // r0[0] r1[0] r0[2] r1[2]
                let t1 = _mm256_unpackhi_pd(r0, r1); // r0[1] r1[1] r0[3] r1[3]
                let t2 = _mm256_unpacklo_pd(r2, r3);
                let t3 = _mm256_unpackhi_pd(r2, r3);
                [
                    F64x4(_mm256_permute2f128_pd::<0x20>(t0, t2)),
                    F64x4(_mm256_permute2f128_pd::<0x20>(t1, t3)),
                    F64x4(_mm256_permute2f128_pd::<0x31>(t0, t2)),
                    F64x4(_mm256_permute2f128_pd::<0x31>(t1, t3)),
                ]
            }
        }
        #[inline(always)]
        fn write_rows(a: F64x4, b: F64x4, c: F64x4, d: F64x4, out: &mut [[f64; 4]]) {
            if out.len() < 4 {
                let (a, b, c, d) = (a.to_array(), b.to_array(), c.to_array(), d.to_array());
                for (k, row) in out.iter_mut().enumerate() {
                    *row = [a[k], b[k], c[k], d[k]];
                }
                return;
            }
            // SAFETY: four rows of four f64 in bounds (checked above); AVX as above.
            // Rows from columns: a 4 × 4 transpose in registers.
            unsafe {
                let t0 = _mm256_unpacklo_pd(a.0, b.0); // a0 b0 a2 b2
                let t1 = _mm256_unpackhi_pd(a.0, b.0); // a1 b1 a3 b3
                let t2 = _mm256_unpacklo_pd(c.0, d.0); // c0 d0 c2 d2
                let t3 = _mm256_unpackhi_pd(c.0, d.0); // c1 d1 c3 d3
                let o = out.as_mut_ptr() as *mut f64;
                _mm256_storeu_pd(o, _mm256_permute2f128_pd::<0x20>(t0, t2));
                _mm256_storeu_pd(o.add(4), _mm256_permute2f128_pd::<0x20>(t1, t3));
                _mm256_storeu_pd(o.add(8), _mm256_permute2f128_pd::<0x31>(t0, t2));
                _mm256_storeu_pd(o.add(12), _mm256_permute2f128_pd::<0x31>(t1, t3));
            }
        }
        #[inline(always)]
        unsafe fn write_pairs(a: F64x4, b: F64x4, base: *mut f64, stride: usize, n: usize) {
            // SAFETY: the caller's promise; AVX as above.
            unsafe {
                let t0 = _mm256_unpacklo_pd(a.0, b.0); // a0 b0 a2 b2
                let t1 = _mm256_unpackhi_pd(a.0, b.0); // a1 b1 a3 b3
                let rows = [
                    _mm256_castpd256_pd128(t0),
                    _mm256_castpd256_pd128(t1),
                    _mm256_extractf128_pd::<1>(t0),
                    _mm256_extractf128_pd::<1>(t1),
                ];
                let store = |k: usize| _mm_storeu_pd(base.add(k * stride), rows[k]);
                // A whole group (all but a chunk's last) with a constant
                // count, which the compiler unrolls: no per-lane test.
                if n == 4 {
                    (0..4).for_each(store)
                } else {
                    (0..n).for_each(store)
                }
            }
        }
        #[inline(always)]
        fn sqrt(self) -> F64x4 {
            // SAFETY: as above.
            F64x4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> F64x4 {
            // SAFETY: as above. Clears the sign bit, as f64::abs does.
            F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn max(self, o: F64x4) -> F64x4 {
            // SAFETY: as above. vmaxpd(a, b) = a > b ? a : b.
            F64x4(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: F64x4) -> F64x4 {
            // SAFETY: as above. vminpd(a, b) = a < b ? a : b.
            F64x4(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: F64x4) -> M64x4 {
            // SAFETY: as above.
            M64x4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn ge(self, o: F64x4) -> M64x4 {
            // SAFETY: as above.
            M64x4(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn any(m: M64x4) -> bool {
            // SAFETY: as above.
            unsafe { _mm256_movemask_pd(m.0) != 0 }
        }
        #[inline(always)]
        fn bits(m: M64x4) -> u32 {
            // SAFETY: as above.
            unsafe { _mm256_movemask_pd(m.0) as u32 }
        }
        #[inline(always)]
        fn select(m: M64x4, a: F64x4, b: F64x4) -> F64x4 {
            // SAFETY: as above. blendv takes `a` where the mask's sign bit is set.
            F64x4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
        }
        #[inline(always)]
        fn keep(m: M64x4, x: F64x4) -> F64x4 {
            // SAFETY: as above.
            F64x4(unsafe { _mm256_and_pd(m.0, x.0) })
        }
    }
}
