//! Four f64 lanes, for pair loops that evaluate four neighbours at once.
//!
//! `F64x4` has lane-wise operators, each one AVX instruction (the build targets x86-64-v3,
//! AVX2 and FMA, by .cargo/config.toml; other targets get a plain array). Lane-wise IEEE
//! arithmetic gives the same bits on every instruction set (Rust never fuses a multiply and an
//! add on its own), so results do not depend on the machine's vector instructions, and a sum
//! over lanes is taken in one fixed order ([`F64x4::sum`]).
//!
//! [`Real`] lets one formula (a kernel shape, a moment update) serve `f64` and `F64x4`.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// How many neighbours a pair loop evaluates at once.
pub const LANES: usize = 4;

/// The arithmetic a formula needs from a scalar or from lanes of scalars.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    fn splat(value: f64) -> Self;
    /// The larger of the two; `other` where `self` is NaN (as `f64::max(NaN, other)`).
    fn max(self, other: Self) -> Self;
    /// The smaller of the two; `other` where `self` is NaN.
    fn min(self, other: Self) -> Self;
    fn sqrt(self) -> Self;
    /// self * a + b with one rounding (fused), the same bits on every machine.
    fn mul_add(self, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self > other { self } else { other }
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        if self < other { self } else { other }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
}

/// Four f64 lanes: one AVX register where the build targets AVX and FMA (the project's default,
/// .cargo/config.toml), an array otherwise.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F64x4(imp::Inner);

impl F64x4 {
    /// Lane l = f(l).
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x4(imp::from_array(std::array::from_fn(f)))
    }

    #[inline(always)]
    pub fn to_array(self) -> [f64; LANES] {
        imp::to_array(self.0)
    }

    /// Each lane rounded to the nearest integer, ties to even.
    #[inline(always)]
    pub fn round(self) -> Self {
        F64x4(imp::round(self.0))
    }

    /// (l0 + l1) + (l2 + l3): the one order every lane sum is taken in.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        imp::sum(self.0)
    }
}

impl std::fmt::Debug for F64x4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "F64x4({:?})", self.to_array())
    }
}

impl PartialEq for F64x4 {
    fn eq(&self, other: &Self) -> bool {
        self.to_array() == other.to_array()
    }
}

macro_rules! lane_wise {
    ($trait:ident, $method:ident, $assign_trait:ident, $assign:ident) => {
        impl $trait for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, other: F64x4) -> F64x4 {
                F64x4(imp::$method(self.0, other.0))
            }
        }
        impl $assign_trait for F64x4 {
            #[inline(always)]
            fn $assign(&mut self, other: F64x4) {
                *self = $trait::$method(*self, other);
            }
        }
    };
}

lane_wise!(Add, add, AddAssign, add_assign);
lane_wise!(Sub, sub, SubAssign, sub_assign);
lane_wise!(Mul, mul, MulAssign, mul_assign);
lane_wise!(Div, div, DivAssign, div_assign);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4(imp::neg(self.0))
    }
}

impl Real for F64x4 {
    #[inline(always)]
    fn splat(value: f64) -> Self {
        F64x4(imp::splat(value))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        F64x4(imp::max(self.0, other.0))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F64x4(imp::min(self.0, other.0))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x4(imp::sqrt(self.0))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F64x4(imp::mul_add(self.0, a.0, b.0))
    }
}

/// The lanes as one AVX register. Every operation is the IEEE operation of each lane
/// (vmaxpd and vminpd return the second operand where the first is NaN, as `Real::max`).
#[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
mod imp {
    use std::arch::x86_64::*;

    pub type Inner = __m256d;

    #[inline(always)]
    pub fn from_array(a: [f64; 4]) -> Inner {
        unsafe { _mm256_set_pd(a[3], a[2], a[1], a[0]) }
    }
    #[inline(always)]
    pub fn to_array(v: Inner) -> [f64; 4] {
        // SAFETY: __m256d is four f64 in lane order; every bit pattern is a valid f64.
        unsafe { std::mem::transmute::<Inner, [f64; 4]>(v) }
    }
    #[inline(always)]
    pub fn sum(v: Inner) -> f64 {
        unsafe {
            let (low, high) = (_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
            let pair = |p: __m128d| _mm_cvtsd_f64(p) + _mm_cvtsd_f64(_mm_unpackhi_pd(p, p));
            pair(low) + pair(high)
        }
    }
    #[inline(always)]
    pub fn splat(x: f64) -> Inner {
        unsafe { _mm256_set1_pd(x) }
    }
    #[inline(always)]
    pub fn add(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_add_pd(a, b) }
    }
    #[inline(always)]
    pub fn sub(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_sub_pd(a, b) }
    }
    #[inline(always)]
    pub fn mul(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_mul_pd(a, b) }
    }
    #[inline(always)]
    pub fn div(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_div_pd(a, b) }
    }
    #[inline(always)]
    pub fn neg(a: Inner) -> Inner {
        unsafe { _mm256_xor_pd(a, _mm256_set1_pd(-0.0)) }
    }
    #[inline(always)]
    pub fn max(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_max_pd(a, b) }
    }
    #[inline(always)]
    pub fn min(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_min_pd(a, b) }
    }
    #[inline(always)]
    pub fn sqrt(a: Inner) -> Inner {
        unsafe { _mm256_sqrt_pd(a) }
    }
    #[inline(always)]
    pub fn round(a: Inner) -> Inner {
        unsafe { _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(a) }
    }
    #[inline(always)]
    pub fn mul_add(a: Inner, b: Inner, c: Inner) -> Inner {
        unsafe { _mm256_fmadd_pd(a, b, c) }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma")))]
use portable as imp;

/// The lanes as an array, lane by lane: other targets' `imp`, and the reference the AVX
/// version is tested against.
#[cfg_attr(
    all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"),
    allow(dead_code)
)]
mod portable {
    use super::Real;

    pub type Inner = [f64; 4];

    #[inline(always)]
    pub fn from_array(a: [f64; 4]) -> Inner {
        a
    }
    #[inline(always)]
    pub fn to_array(v: Inner) -> [f64; 4] {
        v
    }
    #[inline(always)]
    pub fn sum(v: Inner) -> f64 {
        (v[0] + v[1]) + (v[2] + v[3])
    }
    #[inline(always)]
    pub fn splat(x: f64) -> Inner {
        [x; 4]
    }
    #[inline(always)]
    pub fn add(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| a[l] + b[l])
    }
    #[inline(always)]
    pub fn sub(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| a[l] - b[l])
    }
    #[inline(always)]
    pub fn mul(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| a[l] * b[l])
    }
    #[inline(always)]
    pub fn div(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| a[l] / b[l])
    }
    #[inline(always)]
    pub fn neg(a: Inner) -> Inner {
        a.map(|x| -x)
    }
    #[inline(always)]
    pub fn max(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| Real::max(a[l], b[l]))
    }
    #[inline(always)]
    pub fn min(a: Inner, b: Inner) -> Inner {
        std::array::from_fn(|l| Real::min(a[l], b[l]))
    }
    #[inline(always)]
    pub fn sqrt(a: Inner) -> Inner {
        a.map(f64::sqrt)
    }
    #[inline(always)]
    pub fn round(a: Inner) -> Inner {
        a.map(f64::round_ties_even)
    }
    #[inline(always)]
    pub fn mul_add(a: Inner, b: Inner, c: Inner) -> Inner {
        std::array::from_fn(|l| a[l].mul_add(b[l], c[l]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_what_scalars_compute() {
        let (a, b) = ([1.5, -2.0, f64::NAN, 4.0], [0.5, 3.0, 1.0, -1.0]);
        let (la, lb) = (F64x4::from_fn(|l| a[l]), F64x4::from_fn(|l| b[l]));
        for l in 0..LANES {
            let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
            assert!(same((la + lb).to_array()[l], a[l] + b[l]));
            assert!(same((la - lb).to_array()[l], a[l] - b[l]));
            assert!(same((la * lb).to_array()[l], a[l] * b[l]));
            assert!(same((la / lb).to_array()[l], a[l] / b[l]));
            assert!(same((-la).to_array()[l], -a[l]));
            assert!(same(Real::sqrt(la).to_array()[l], a[l].sqrt()));
            assert!(same(
                (la * lb).round().to_array()[l],
                (a[l] * b[l]).round_ties_even()
            ));
            let fused = Real::mul_add(la, lb, la).to_array()[l];
            assert!(same(fused, a[l].mul_add(b[l], a[l])));
        }
        // NaN in self: max and min take the other lane, as f64::max does.
        assert_eq!(Real::max(la, lb).to_array(), [1.5, 3.0, 1.0, 4.0]);
        assert_eq!(Real::min(la, lb).to_array(), [0.5, -2.0, 1.0, -1.0]);
        assert_eq!(Real::max(f64::NAN, 0.0), 0.0);
        assert_eq!(
            F64x4::splat(-0.0).to_array()[2].to_bits(),
            (-0.0f64).to_bits()
        );
        // one rounding: (1 + 2^-30)^2 - 1 - 2^-29 = 2^-60 exactly, lost without fusing
        let e = 1.0 + 2f64.powi(-30);
        let fused = Real::mul_add(
            F64x4::splat(e),
            F64x4::splat(e),
            F64x4::splat(-(1.0 + 2f64.powi(-29))),
        );
        assert_eq!(fused.to_array(), [2f64.powi(-60); 4]);
    }

    #[test]
    fn every_operation_gives_the_bits_of_the_portable_lanes() {
        let mut rng = crate::base::rng::SplitMix64::new(17);
        let mut draw = || std::array::from_fn(|_| 1e3 * rng.symmetric());
        for _ in 0..1000 {
            let (a, b, c): ([f64; 4], [f64; 4], [f64; 4]) = (draw(), draw(), draw());
            let (va, vb, vc) = (imp::from_array(a), imp::from_array(b), imp::from_array(c));
            let same = |x: imp::Inner, y: [f64; 4]| {
                imp::to_array(x).map(f64::to_bits) == y.map(f64::to_bits)
            };
            assert!(same(imp::add(va, vb), portable::add(a, b)));
            assert!(same(imp::sub(va, vb), portable::sub(a, b)));
            assert!(same(imp::mul(va, vb), portable::mul(a, b)));
            assert!(same(imp::div(va, vb), portable::div(a, b)));
            assert!(same(imp::neg(va), portable::neg(a)));
            assert!(same(imp::max(va, vb), portable::max(a, b)));
            assert!(same(imp::min(va, vb), portable::min(a, b)));
            assert!(same(
                imp::sqrt(imp::mul(va, va)),
                portable::sqrt(portable::mul(a, a))
            ));
            assert!(same(imp::round(va), portable::round(a)));
            assert!(same(imp::mul_add(va, vb, vc), portable::mul_add(a, b, c)));
            assert_eq!(imp::sum(va).to_bits(), portable::sum(a).to_bits());
        }
    }

    #[test]
    fn lane_sum_has_one_order() {
        // (1e16 + 1) + (-1e16 + 1) = 1e16 - 1e16 + 1 in this order (1e16 + 1 rounds to 1e16)
        let v = F64x4::from_fn(|l| [1e16, 1.0, -1e16, 1.0][l]);
        assert_eq!(v.sum(), (1e16 + 1.0) + (-1e16 + 1.0));
        assert_eq!(F64x4::from_fn(|l| l as f64).sum(), 6.0);
    }
}
