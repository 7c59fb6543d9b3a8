//! Lanes: the number type the contact laws are written in, so that one
//! source runs one contact at a time (`f64`) or four at once in an AVX
//! register ([`F64x4`]).
//!
//! Every operation is an IEEE operation whose result is defined bit for bit
//! (add, sub, mul, div and sqrt correctly rounded; no FMA), and the few whose
//! scalar form in Rust is looser are pinned to the vector instruction's
//! meaning on both sides: `max(a, b)` is `a > b ? a : b` (`vmaxpd`), `min`
//! is `a < b ? a : b` (`vminpd`), comparisons are the ordered ones of Rust's
//! `<`, `>`, `>=` and `!=` is unordered, as in Rust. So the same code gives
//! the same bits in either lane type.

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
    /// The lanes, in the first `WIDTH` places.
    fn to_array(self) -> [f64; 4];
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
    /// `self != o` (true with a NaN).
    fn ne(self, o: Self) -> Self::Mask;
    /// `m ? a : b`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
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
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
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
    fn ne(self, o: f64) -> bool {
        self != o
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::F64x4;

#[cfg(target_arch = "x86_64")]
mod avx {
    //! Four f64 lanes in an AVX register. The intrinsics are inlined only
    //! into code compiled with AVX (the AVX2 build of the pair pass, or a
    //! build for a CPU with AVX); nothing here runs on a CPU without it.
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
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            // SAFETY: four values into a four-value array; AVX as above.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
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
        fn ne(self, o: F64x4) -> M64x4 {
            // SAFETY: as above.
            M64x4(unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn select(m: M64x4, a: F64x4, b: F64x4) -> F64x4 {
            // SAFETY: as above. blendv takes `a` where the mask's sign bit is set.
            F64x4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
        }
    }
}
