//! Small 3-vector helpers on `[T; 3]` (no dependency, inlined in the hot loops), generic over
//! the scalar [`Real`]: `f64`, or [`F2`], two `f64` lanes (one per pair) that the bond law uses to
//! compute two bonds at once. Every `F2` operation is the IEEE operation of each lane, so a value
//! computed in lanes is bit-identical to the same expression computed in `f64`.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A 3-vector.
pub type V3 = [f64; 3];

/// The scalar of the vector helpers: `f64` or [`F2`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The value `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// Minimum of two non-NaN values.
    fn min(self, o: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
}

#[cfg(target_arch = "x86_64")]
mod lanes {
    // SAFETY (every `unsafe` block below): the intrinsics only need SSE2, which is part of the
    // x86-64 baseline, so it is present wherever this code runs.
    use std::arch::x86_64::*;

    /// Two `f64` lanes (SSE2, which every x86-64 has).
    #[derive(Clone, Copy, Debug)]
    pub struct F2(__m128d);

    impl F2 {
        /// Lanes (a, b).
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> Self {
            F2(unsafe { _mm_set_pd(b, a) })
        }
        /// The two lanes.
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            // SAFETY: `out` holds two f64; the unaligned store has no alignment requirement.
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
        /// Bit mask of the lanes where `self < o` (bit 0: lane 0).
        #[inline(always)]
        pub fn lt_mask(self, o: Self) -> u32 {
            unsafe { _mm_movemask_pd(_mm_cmplt_pd(self.0, o.0)) as u32 }
        }
        /// Per lane: `pos` where self > 0, `neg` where self < 0, `zero` otherwise (0 or NaN).
        #[inline(always)]
        pub fn sign_select(self, pos: Self, neg: Self, zero: Self) -> Self {
            unsafe {
                let z = _mm_setzero_pd();
                let (p, n) = (_mm_cmpgt_pd(self.0, z), _mm_cmplt_pd(self.0, z));
                let pn = _mm_or_pd(_mm_and_pd(p, pos.0), _mm_and_pd(n, neg.0));
                F2(_mm_or_pd(pn, _mm_andnot_pd(_mm_or_pd(p, n), zero.0)))
            }
        }
    }

    macro_rules! op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    op!(Add, add, _mm_add_pd);
    op!(Sub, sub, _mm_sub_pd);
    op!(Mul, mul, _mm_mul_pd);
    op!(Div, div, _mm_div_pd);

    impl std::ops::Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            F2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }

    impl super::Real for F2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            F2(unsafe { _mm_set1_pd(x) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            F2(unsafe { _mm_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            F2(unsafe { _mm_min_pd(self.0, o.0) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod lanes {
    /// Two `f64` lanes (portable fallback).
    #[derive(Clone, Copy, Debug)]
    pub struct F2([f64; 2]);

    impl F2 {
        /// Lanes (a, b).
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> Self {
            F2([a, b])
        }
        /// The two lanes.
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            self.0
        }
        /// Bit mask of the lanes where `self < o` (bit 0: lane 0).
        #[inline(always)]
        pub fn lt_mask(self, o: Self) -> u32 {
            (self.0[0] < o.0[0]) as u32 | ((self.0[1] < o.0[1]) as u32) << 1
        }
        /// Per lane: `pos` where self > 0, `neg` where self < 0, `zero` otherwise (0 or NaN).
        #[inline(always)]
        pub fn sign_select(self, pos: Self, neg: Self, zero: Self) -> Self {
            let f = |l: usize| {
                let x = self.0[l];
                if x > 0.0 {
                    pos.0[l]
                } else if x < 0.0 {
                    neg.0[l]
                } else {
                    zero.0[l]
                }
            };
            F2([f(0), f(1)])
        }
    }

    macro_rules! op {
        ($tr:ident, $f:ident, $o:tt) => {
            impl std::ops::$tr for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2([self.0[0] $o o.0[0], self.0[1] $o o.0[1]])
                }
            }
        };
    }
    op!(Add, add, +);
    op!(Sub, sub, -);
    op!(Mul, mul, *);
    op!(Div, div, /);

    impl std::ops::Neg for F2 {
        type Output = F2;
        #[inline(always)]
        fn neg(self) -> F2 {
            F2([-self.0[0], -self.0[1]])
        }
    }

    impl super::Real for F2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            F2([x, x])
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            F2([self.0[0].sqrt(), self.0[1].sqrt()])
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            F2([self.0[0].min(o.0[0]), self.0[1].min(o.0[1])])
        }
    }
}

pub use lanes::F2;

/// A lane type for the pair laws: [`F2`] or [`F4`].
pub trait Lanes: Real {
    /// Number of lanes.
    const N: usize;
    /// Lane m = `f(m)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The lanes (the first [`Lanes::N`] are valid).
    fn to_array(self) -> [f64; 4];
    /// Bit mask of the lanes where `self < o` (bit m: lane m).
    fn lt_mask(self, o: Self) -> u32;
}

impl Lanes for F2 {
    const N: usize = 2;
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F2::new(f(0), f(1))
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let l = self.lanes();
        [l[0], l[1], 0.0, 0.0]
    }
    #[inline(always)]
    fn lt_mask(self, o: Self) -> u32 {
        F2::lt_mask(self, o)
    }
}

/// Four `f64` lanes as two [`F2`]: two independent dependency chains side by side.
#[derive(Clone, Copy, Debug)]
pub struct F4(pub F2, pub F2);

macro_rules! op4 {
    ($tr:ident, $f:ident) => {
        impl std::ops::$tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                F4(
                    std::ops::$tr::$f(self.0, o.0),
                    std::ops::$tr::$f(self.1, o.1),
                )
            }
        }
    };
}
op4!(Add, add);
op4!(Sub, sub);
op4!(Mul, mul);
op4!(Div, div);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(-self.0, -self.1)
    }
}

impl Real for F4 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F4(F2::splat(x), F2::splat(x))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        F4(self.0.min(o.0), self.1.min(o.1))
    }
}

impl Lanes for F4 {
    const N: usize = 4;
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F4(F2::new(f(0), f(1)), F2::new(f(2), f(3)))
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let (a, b) = (self.0.lanes(), self.1.lanes());
        [a[0], a[1], b[0], b[1]]
    }
    #[inline(always)]
    fn lt_mask(self, o: Self) -> u32 {
        self.0.lt_mask(o.0) | self.1.lt_mask(o.1) << 2
    }
}

/// a + b
#[inline(always)]
pub fn add<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// a − b
#[inline(always)]
pub fn sub<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// s·a
#[inline(always)]
pub fn scale<T: Real>(a: [T; 3], s: T) -> [T; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// a·b
#[inline(always)]
pub fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// a × b
#[inline(always)]
pub fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// |a|²
#[inline(always)]
pub fn norm2<T: Real>(a: [T; 3]) -> T {
    dot(a, a)
}
/// |a|
#[inline(always)]
pub fn norm<T: Real>(a: [T; 3]) -> T {
    dot(a, a).sqrt()
}
/// Sign with sign(0) = 0 (as Yade's `Mathr::Sign`).
#[inline(always)]
pub fn sign0(x: f64) -> f64 {
    // branchless: the sign of the damping term is data-dependent and unpredictable
    ((x > 0.0) as i8 - (x < 0.0) as i8) as f64
}

#[cfg(test)]
mod tests {
    use super::{F2, Real};

    #[test]
    fn lanes_are_the_f64_operations() {
        let (a, b) = (F2::new(1.5, -2.25), F2::new(0.1, 3.0));
        let l = |x: F2| x.lanes();
        assert_eq!(l(a + b), [1.5 + 0.1, -2.25 + 3.0]);
        assert_eq!(l(a - b), [1.5 - 0.1, -2.25 - 3.0]);
        assert_eq!(l(a * b), [1.5 * 0.1, -2.25 * 3.0]);
        assert_eq!(l(a / b), [1.5 / 0.1, -2.25 / 3.0]);
        assert_eq!(l(-a), [-1.5, 2.25]);
        assert_eq!(l(b.sqrt()), [0.1f64.sqrt(), 3.0f64.sqrt()]);
        assert_eq!(l(a.min(b)), [0.1, -2.25]);
        assert_eq!(l(F2::splat(7.0)), [7.0, 7.0]);
        assert_eq!(a.lt_mask(b), 0b10);
        let (p, n, z) = (F2::splat(1.0), F2::splat(2.0), F2::splat(3.0));
        assert_eq!(a.sign_select(p, n, z).lanes(), [1.0, 2.0]);
        let odd = F2::new(-0.0, f64::NAN).sign_select(p, n, z).lanes();
        assert_eq!(odd, [3.0, 3.0]);
        assert_eq!(b.lt_mask(a), 0b01);
    }

    #[test]
    fn sign0_matches_yade() {
        assert_eq!(super::sign0(2.5), 1.0);
        assert_eq!(super::sign0(-1e-300), -1.0);
        assert_eq!(super::sign0(0.0), 0.0);
        assert_eq!(super::sign0(-0.0), 0.0);
        assert_eq!(super::sign0(f64::NAN), 0.0);
    }
}
