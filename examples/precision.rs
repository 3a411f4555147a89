//! f32 or f64 particle storage: what single precision would cost in accuracy and gain in speed,
//! measured in one run (docs/precision.md).
//! Run: `cargo run --release --features examples --example precision [-- accuracy | speed | all] [2]` (no argument:
//! both parts, one thread; a trailing `2` times two threads as well).
//!
//! 1. Accuracy, in f64 and in four single-precision designs (`Variant`): f32 throughout; f32
//!    storage computed in f64; f64 positions with every other field and the arithmetic f32;
//!    f32 positions relative to the neighbour-grid cell with f32 rho - rho0. (1a) The
//!    pressure-gradient sum -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W_ij in a hydrostatic
//!    column (H = 1 m, Tait gamma = 7, c0 = 10 sqrt(g H)) at the far wall of a 4 m tank that
//!    starts at x = 0 or at x = 100 m, against +g, and the Tait pressure recomputed from a
//!    stored density. (1b) x += v dt and rho += rhodot dt over 1e5 steps of dt = 0.25 h / c0,
//!    against exact, and the slowest speed that moves an f32 position at all. (1c) The
//!    continuity sum of a small velocity perturbation in the same column. (1d) A uniform
//!    background pressure on the unit square (cavity, Taylor-Green), which must give no
//!    force. As a yardstick: what the same f64 sums make of the lattice jittered by 1e-4 dx.
//! 2. Speed, f64 against f32 arrays, in alternating rounds (medians, and the median of each
//!    round's time ratio): a kick-drift streaming pass (read x, v, a; write x, v) at 1e6 and
//!    1e7 particles, and a neighbour gather like the fluid pair loop (packed records, 4 f64 or
//!    8 f32 lanes, the crate's quintic kernel, the crate's `NeighborList` on a 2D lattice) at
//!    1e5 and 1e6 particles, each record loaded field by field (as the solver) or whole.
//!
//! The crate's `Real` trait (src/base/lanes.rs) has impls for f64 and `F64x4` only; the f32 scalar
//! and lane types here (`F32`, `F32x8`) implement it, so the crate's kernels evaluate in f32.

// Index loops over the two components read like the component formulas, as in the library.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::time::Instant;

use rayon::prelude::*;
use sph::base::lanes::Real;
use sph::base::rng::SplitMix64;
use sph::kernel::{KernelKind, QuinticSpline, SmoothingKernel};
use sph::store::neighbors::NeighborList;

const G: f64 = 9.81;
const H: f64 = 1.0;
const RHO0: f64 = 1000.0;
/// h / dx: quintic kernel, support 3 h = 3.6 dx (36 neighbours on a square lattice).
const H_RATIO: f64 = 1.2;
/// Timed rounds: every variant once per round, the order reversed every other round.
const ROUNDS: usize = 7;

fn c0() -> f64 {
    10.0 * (G * H).sqrt()
}

/// Tait's B = rho0 c0^2 / gamma.
fn tait_b() -> f64 {
    RHO0 * c0() * c0() / 7.0
}

fn tait_p(rho: f64) -> f64 {
    tait_b() * ((rho / RHO0).powi(7) - 1.0)
}

fn tait_rho(p: f64) -> f64 {
    RHO0 * (1.0 + p / tait_b()).powf(1.0 / 7.0)
}

/// Tait in f32 from a stored f32 density.
fn tait_p32(rho: f32) -> f32 {
    tait_b() as f32 * ((rho / RHO0 as f32).powi(7) - 1.0)
}

/// Tait in f32 from a stored density difference rho - rho0: (1 + e)^7 - 1 expanded, so that
/// nothing cancels.
fn tait_p32_from_difference(drho: f32) -> f32 {
    let e = drho / RHO0 as f32;
    let poly = 7.0 + e * (21.0 + e * (35.0 + e * (35.0 + e * (21.0 + e * (7.0 + e)))));
    tait_b() as f32 * e * poly
}

/// The time step: dt = 0.25 h / c0.
fn dt_of(dx: f64) -> f64 {
    0.25 * H_RATIO * dx / c0()
}

// ---------------------------------------------------------------------------------------------
// f32 as the crate's `Real`: a scalar and eight lanes (one AVX register on x86-64-v3).

/// One f32, so that the crate's kernels (generic over `Real`) evaluate in single precision.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
struct F32(f32);

macro_rules! scalar_op {
    ($tr:ident, $m:ident, $atr:ident, $am:ident, $op:tt) => {
        impl $tr for F32 {
            type Output = F32;
            #[inline(always)]
            fn $m(self, o: F32) -> F32 {
                F32(self.0 $op o.0)
            }
        }
        impl $atr for F32 {
            #[inline(always)]
            fn $am(&mut self, o: F32) {
                self.0 = self.0 $op o.0;
            }
        }
    };
}

scalar_op!(Add, add, AddAssign, add_assign, +);
scalar_op!(Sub, sub, SubAssign, sub_assign, -);
scalar_op!(Mul, mul, MulAssign, mul_assign, *);
scalar_op!(Div, div, DivAssign, div_assign, /);

impl Neg for F32 {
    type Output = F32;
    #[inline(always)]
    fn neg(self) -> F32 {
        F32(-self.0)
    }
}

impl Real for F32 {
    #[inline(always)]
    fn splat(value: f64) -> Self {
        F32(value as f32)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self.0 > other.0 { self } else { other }
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        if self.0 < other.0 { self } else { other }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32(self.0.sqrt())
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F32(self.0.mul_add(a.0, b.0))
    }
}

/// Lanes of one precision, both built by `lanes!` on the pattern of the crate's `F64x4`
/// (src/base/lanes.rs): one AVX register where the build targets AVX and FMA (the project's
/// default, .cargo/config.toml), an array otherwise. The example keeps its own f64 lanes,
/// `F64L`, with the crate's instructions, so that both precisions are built and loaded the
/// same way: from arrays written out lane by lane (`std::array::from_fn` and `array::map`,
/// which the crate's `F64x4::from_fn` uses, were not always inlined into this example's
/// generic loops, and a closure left out of line costs more than the precision).
macro_rules! lanes {
    ($name:ident, $imp:ident, $scalar:ty, $n:literal) => {
        #[derive(Clone, Copy)]
        #[repr(transparent)]
        struct $name($imp::Inner);

        impl $name {
            #[inline(always)]
            fn from_array(a: [$scalar; $n]) -> Self {
                $name($imp::from_array(a))
            }
            #[inline(always)]
            fn to_array(self) -> [$scalar; $n] {
                $imp::to_array(self.0)
            }
            #[inline(always)]
            fn splat_s(x: $scalar) -> Self {
                $name($imp::splat(x))
            }
        }

        lanes!(@op $name, $imp, Add, add, AddAssign, add_assign);
        lanes!(@op $name, $imp, Sub, sub, SubAssign, sub_assign);
        lanes!(@op $name, $imp, Mul, mul, MulAssign, mul_assign);
        lanes!(@op $name, $imp, Div, div, DivAssign, div_assign);

        impl Neg for $name {
            type Output = $name;
            #[inline(always)]
            fn neg(self) -> $name {
                $name($imp::neg(self.0))
            }
        }

        impl Real for $name {
            #[inline(always)]
            fn splat(value: f64) -> Self {
                $name::splat_s(value as $scalar)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                $name($imp::max(self.0, other.0))
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                $name($imp::min(self.0, other.0))
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $name($imp::sqrt(self.0))
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                $name($imp::mul_add(self.0, a.0, b.0))
            }
        }
    };
    (@op $name:ident, $imp:ident, $tr:ident, $m:ident, $atr:ident, $am:ident) => {
        impl $tr for $name {
            type Output = $name;
            #[inline(always)]
            fn $m(self, o: $name) -> $name {
                $name($imp::$m(self.0, o.0))
            }
        }
        impl $atr for $name {
            #[inline(always)]
            fn $am(&mut self, o: $name) {
                *self = $tr::$m(*self, o);
            }
        }
    };
}

lanes!(F32x8, imp32, f32, 8);
lanes!(F64L, imp64, f64, 4);

impl F32x8 {
    /// Eight f64 values (lanes 0-3, 4-7), each rounded to f32.
    #[inline(always)]
    fn narrow(low: F64L, high: F64L) -> Self {
        F32x8(imp32::narrow(low.0, high.0))
    }
    /// Eight 32-byte records loaded whole and transposed: `[field 0 of each, ...]`.
    #[inline(always)]
    fn transpose(rows: [&[f32; 8]; 8]) -> [Self; 8] {
        let t = imp32::transpose(rows);
        [
            F32x8(t[0]),
            F32x8(t[1]),
            F32x8(t[2]),
            F32x8(t[3]),
            F32x8(t[4]),
            F32x8(t[5]),
            F32x8(t[6]),
            F32x8(t[7]),
        ]
    }
    /// Each lane's two packed i16 cell coordinates, as f32 lanes.
    #[inline(always)]
    fn cells(self) -> (Self, Self) {
        let (x, y) = imp32::cells(self.0);
        (F32x8(x), F32x8(y))
    }
}

impl F64L {
    /// Four 64-byte records loaded whole and transposed.
    #[inline(always)]
    fn transpose(rows: [&[f64; 8]; 4]) -> [Self; 8] {
        let t = imp64::transpose(rows);
        [
            F64L(t[0]),
            F64L(t[1]),
            F64L(t[2]),
            F64L(t[3]),
            F64L(t[4]),
            F64L(t[5]),
            F64L(t[6]),
            F64L(t[7]),
        ]
    }
}

/// One AVX instruction per operation (vmaxps/vminps return the second operand where the first
/// is NaN, as `Real::max`).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
mod imp32 {
    use std::arch::x86_64::*;

    pub type Inner = __m256;

    // SAFETY (every block): the build enables AVX and FMA (the cfg above).
    #[inline(always)]
    pub fn from_array(a: [f32; 8]) -> Inner {
        unsafe { _mm256_set_ps(a[7], a[6], a[5], a[4], a[3], a[2], a[1], a[0]) }
    }
    #[inline(always)]
    pub fn to_array(v: Inner) -> [f32; 8] {
        // SAFETY: __m256 is eight f32 in lane order; every bit pattern is a valid f32.
        unsafe { std::mem::transmute::<Inner, [f32; 8]>(v) }
    }
    #[inline(always)]
    pub fn narrow(low: __m256d, high: __m256d) -> Inner {
        unsafe { _mm256_set_m128(_mm256_cvtpd_ps(high), _mm256_cvtpd_ps(low)) }
    }
    /// Eight 32-byte records, one load each, transposed: field f of every record.
    #[inline(always)]
    pub fn transpose(rows: [&[f32; 8]; 8]) -> [Inner; 8] {
        // SAFETY: each row is eight f32, 32 readable bytes.
        unsafe {
            let load = |l: usize| _mm256_loadu_ps(rows[l].as_ptr());
            let r = [
                load(0),
                load(1),
                load(2),
                load(3),
                load(4),
                load(5),
                load(6),
                load(7),
            ];
            let t0 = _mm256_unpacklo_ps(r[0], r[1]);
            let t1 = _mm256_unpackhi_ps(r[0], r[1]);
            let t2 = _mm256_unpacklo_ps(r[2], r[3]);
            let t3 = _mm256_unpackhi_ps(r[2], r[3]);
            let t4 = _mm256_unpacklo_ps(r[4], r[5]);
            let t5 = _mm256_unpackhi_ps(r[4], r[5]);
            let t6 = _mm256_unpacklo_ps(r[6], r[7]);
            let t7 = _mm256_unpackhi_ps(r[6], r[7]);
            let u0 = _mm256_shuffle_ps::<0x44>(t0, t2);
            let u1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
            let u2 = _mm256_shuffle_ps::<0x44>(t1, t3);
            let u3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
            let u4 = _mm256_shuffle_ps::<0x44>(t4, t6);
            let u5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
            let u6 = _mm256_shuffle_ps::<0x44>(t5, t7);
            let u7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
            [
                _mm256_permute2f128_ps::<0x20>(u0, u4),
                _mm256_permute2f128_ps::<0x20>(u1, u5),
                _mm256_permute2f128_ps::<0x20>(u2, u6),
                _mm256_permute2f128_ps::<0x20>(u3, u7),
                _mm256_permute2f128_ps::<0x31>(u0, u4),
                _mm256_permute2f128_ps::<0x31>(u1, u5),
                _mm256_permute2f128_ps::<0x31>(u2, u6),
                _mm256_permute2f128_ps::<0x31>(u3, u7),
            ]
        }
    }
    /// Lanes holding two i16 each (low: x, high: y), as two lanes of f32.
    #[inline(always)]
    pub fn cells(v: Inner) -> (Inner, Inner) {
        unsafe {
            let bits = _mm256_castps_si256(v);
            let x = _mm256_srai_epi32::<16>(_mm256_slli_epi32::<16>(bits));
            let y = _mm256_srai_epi32::<16>(bits);
            (_mm256_cvtepi32_ps(x), _mm256_cvtepi32_ps(y))
        }
    }
    #[inline(always)]
    pub fn splat(x: f32) -> Inner {
        unsafe { _mm256_set1_ps(x) }
    }
    #[inline(always)]
    pub fn add(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_add_ps(a, b) }
    }
    #[inline(always)]
    pub fn sub(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_sub_ps(a, b) }
    }
    #[inline(always)]
    pub fn mul(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_mul_ps(a, b) }
    }
    #[inline(always)]
    pub fn div(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_div_ps(a, b) }
    }
    #[inline(always)]
    pub fn neg(a: Inner) -> Inner {
        unsafe { _mm256_xor_ps(a, _mm256_set1_ps(-0.0)) }
    }
    #[inline(always)]
    pub fn max(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_max_ps(a, b) }
    }
    #[inline(always)]
    pub fn min(a: Inner, b: Inner) -> Inner {
        unsafe { _mm256_min_ps(a, b) }
    }
    #[inline(always)]
    pub fn sqrt(a: Inner) -> Inner {
        unsafe { _mm256_sqrt_ps(a) }
    }
    #[inline(always)]
    pub fn mul_add(a: Inner, b: Inner, c: Inner) -> Inner {
        unsafe { _mm256_fmadd_ps(a, b, c) }
    }
}

/// The crate's F64x4 instructions (src/base/lanes.rs).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
mod imp64 {
    use std::arch::x86_64::*;

    pub type Inner = __m256d;

    // SAFETY (every block): the build enables AVX and FMA (the cfg above).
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
    pub fn splat(x: f64) -> Inner {
        unsafe { _mm256_set1_pd(x) }
    }
    /// Four 64-byte records, two loads each, transposed: field f of every record.
    #[inline(always)]
    pub fn transpose(rows: [&[f64; 8]; 4]) -> [Inner; 8] {
        // SAFETY: each row is eight f64, 64 readable bytes.
        unsafe {
            let half = |h: usize| {
                let load = |l: usize| _mm256_loadu_pd(rows[l].as_ptr().add(4 * h));
                let r = [load(0), load(1), load(2), load(3)];
                let t0 = _mm256_unpacklo_pd(r[0], r[1]);
                let t1 = _mm256_unpackhi_pd(r[0], r[1]);
                let t2 = _mm256_unpacklo_pd(r[2], r[3]);
                let t3 = _mm256_unpackhi_pd(r[2], r[3]);
                [
                    _mm256_permute2f128_pd::<0x20>(t0, t2),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                ]
            };
            let (a, b) = (half(0), half(1));
            [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
        }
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
    pub fn mul_add(a: Inner, b: Inner, c: Inner) -> Inner {
        unsafe { _mm256_fmadd_pd(a, b, c) }
    }
}

/// Lanes as arrays, lane by lane, on targets without AVX and FMA.
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
macro_rules! portable {
    ($mod:ident, $scalar:ty, $n:literal) => {
        mod $mod {
            pub type Inner = [$scalar; $n];
            fn each(a: Inner, b: Inner, f: impl Fn($scalar, $scalar) -> $scalar) -> Inner {
                std::array::from_fn(|l| f(a[l], b[l]))
            }
            pub fn from_array(a: Inner) -> Inner {
                a
            }
            pub fn to_array(v: Inner) -> Inner {
                v
            }
            pub fn splat(x: $scalar) -> Inner {
                [x; $n]
            }
            pub fn add(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| x + y)
            }
            pub fn sub(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| x - y)
            }
            pub fn mul(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| x * y)
            }
            pub fn div(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| x / y)
            }
            pub fn neg(a: Inner) -> Inner {
                a.map(|x| -x)
            }
            pub fn max(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| if x > y { x } else { y })
            }
            pub fn min(a: Inner, b: Inner) -> Inner {
                each(a, b, |x, y| if x < y { x } else { y })
            }
            pub fn sqrt(a: Inner) -> Inner {
                a.map(<$scalar>::sqrt)
            }
            pub fn mul_add(a: Inner, b: Inner, c: Inner) -> Inner {
                std::array::from_fn(|l| a[l].mul_add(b[l], c[l]))
            }
        }
    };
}

#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
mod imp64 {
    portable!(lanes, f64, 4);
    pub use lanes::*;

    pub fn transpose(rows: [&[f64; 8]; 4]) -> [Inner; 8] {
        std::array::from_fn(|f| std::array::from_fn(|l| rows[l][f]))
    }
}

#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
mod imp32 {
    portable!(lanes, f32, 8);
    pub use lanes::*;

    pub fn narrow(low: [f64; 4], high: [f64; 4]) -> Inner {
        std::array::from_fn(|l| if l < 4 { low[l] } else { high[l - 4] } as f32)
    }
    pub fn transpose(rows: [&[f32; 8]; 8]) -> [Inner; 8] {
        std::array::from_fn(|f| std::array::from_fn(|l| rows[l][f]))
    }
    pub fn cells(v: Inner) -> (Inner, Inner) {
        let b = v.map(f32::to_bits);
        (
            b.map(|b| b as u16 as i16 as f32),
            b.map(|b| (b >> 16) as u16 as i16 as f32),
        )
    }
}

/// A scalar of either precision, for the accuracy sums.
trait Scalar: Real + Send + Sync {
    fn get(self) -> f64;
}

impl Scalar for f64 {
    fn get(self) -> f64 {
        self
    }
}

impl Scalar for F32 {
    fn get(self) -> f64 {
        self.0 as f64
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Accuracy.

/// How a design stores and computes.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Variant {
    /// f64 storage and arithmetic (the solver today).
    F64,
    /// f32 storage (positions in the global frame, density) and f32 arithmetic.
    F32,
    /// f32 storage as `F32`, loaded into f64 and computed in f64 (f64 accumulation).
    F32StoreF64Math,
    /// f64 positions (r_ij formed in f64, then rounded), every other field and all the
    /// arithmetic f32.
    F64PosF32Rest,
    /// f32 positions relative to the centre of the particle's neighbour-grid cell (integer
    /// cell coordinates beside them), f32 rho - rho0, f32 arithmetic.
    F32CellRelative,
}

const VARIANTS: [Variant; 5] = [
    Variant::F64,
    Variant::F32,
    Variant::F32StoreF64Math,
    Variant::F64PosF32Rest,
    Variant::F32CellRelative,
];

impl Variant {
    fn label(self) -> &'static str {
        match self {
            Variant::F64 => "f64",
            Variant::F32 => "f32",
            Variant::F32StoreF64Math => "f32 st/f64 math",
            Variant::F64PosF32Rest => "f64 x + f32",
            Variant::F32CellRelative => "f32 cell-rel",
        }
    }
}

/// A lattice of particles, row by row (x fastest), with its exact (f64) state.
struct Lattice {
    dx: f64,
    nx: usize,
    ny: usize,
    x: Vec<[f64; 2]>,
    rho: Vec<f64>,
    p: Vec<f64>,
    v: Vec<[f64; 2]>,
    /// Whether the variants recompute p from their stored density by Tait (as the solver
    /// does every step), or store p itself.
    tait: bool,
}

impl Lattice {
    /// nx x ny particles at origin + (i + 1/2) dx, with (rho, p, v) of each position.
    fn new(
        origin: [f64; 2],
        (nx, ny): (usize, usize),
        dx: f64,
        tait: bool,
        state: impl Fn([f64; 2]) -> (f64, f64, [f64; 2]),
    ) -> Self {
        let mut l = Lattice {
            dx,
            nx,
            ny,
            x: Vec::with_capacity(nx * ny),
            rho: Vec::with_capacity(nx * ny),
            p: Vec::with_capacity(nx * ny),
            v: Vec::with_capacity(nx * ny),
            tait,
        };
        for iy in 0..ny {
            for ix in 0..nx {
                let x = [
                    origin[0] + (ix as f64 + 0.5) * dx,
                    origin[1] + (iy as f64 + 0.5) * dx,
                ];
                let (rho, p, v) = state(x);
                l.x.push(x);
                l.rho.push(rho);
                l.p.push(p);
                l.v.push(v);
            }
        }
        l
    }

    /// The same lattice with every position moved by a uniform random amount in
    /// [-amount, amount) dx per component (the state stays that of the lattice points).
    fn jittered(&self, amount: f64) -> Lattice {
        let mut rng = SplitMix64::new(11);
        Lattice {
            x: self
                .x
                .iter()
                .map(|x| {
                    [
                        x[0] + amount * self.dx * rng.symmetric(),
                        x[1] + amount * self.dx * rng.symmetric(),
                    ]
                })
                .collect(),
            rho: self.rho.clone(),
            p: self.p.clone(),
            v: self.v.clone(),
            ..*self
        }
    }

    /// The interior: particles whose whole support lies in the lattice.
    fn interior(&self) -> Vec<usize> {
        let m = (3.0 * H_RATIO).ceil() as usize;
        let mut out = Vec::new();
        for iy in m..self.ny - m {
            for ix in m..self.nx - m {
                out.push(iy * self.nx + ix);
            }
        }
        out
    }
}

/// The lattice offsets within the quintic support (3 h = 3.6 dx), self excluded.
fn stencil() -> Vec<(isize, isize)> {
    let reach = (3.0 * H_RATIO).ceil() as isize;
    let mut out = Vec::new();
    for oy in -reach..=reach {
        for ox in -reach..=reach {
            let r2 = (ox * ox + oy * oy) as f64;
            if r2 > 0.0 && r2 < (3.0 * H_RATIO).powi(2) {
                out.push((ox, oy));
            }
        }
    }
    out
}

/// What the sums read per particle, in one precision.
struct Fields<T> {
    p_over_rho2: Vec<T>,
    mass: Vec<T>,
    volume: Vec<T>,
    v: Vec<[T; 2]>,
}

/// Per interior particle: the pressure-gradient acceleration -sum_j m_j (P_i + P_j) grad W_ij
/// and the divergence -sum_j V_j v_ij . grad W_ij, summed in T, neighbour by neighbour.
fn pair_sums<T: Scalar>(
    lat: &Lattice,
    kernel: &SmoothingKernel,
    f: &Fields<T>,
    rij: impl Fn(usize, usize) -> [T; 2] + Sync,
) -> Vec<([f64; 2], f64)> {
    let stencil = stencil();
    lat.interior()
        .into_par_iter()
        .map(|i| {
            let (ix, iy) = ((i % lat.nx) as isize, (i / lat.nx) as isize);
            let zero = T::splat(0.0);
            let (mut a, mut div) = ([zero; 2], zero);
            for &(ox, oy) in &stencil {
                let j = (iy + oy) as usize * lat.nx + (ix + ox) as usize;
                let r = rij(i, j);
                let dist = Real::sqrt(r[0] * r[0] + r[1] * r[1]);
                let dw_over_r = kernel.dw_dr(dist) / dist;
                let pressure = f.mass[j] * (f.p_over_rho2[i] + f.p_over_rho2[j]) * dw_over_r;
                let vij = [f.v[i][0] - f.v[j][0], f.v[i][1] - f.v[j][1]];
                for k in 0..2 {
                    a[k] -= pressure * r[k];
                }
                div -= f.volume[j] * (vij[0] * r[0] + vij[1] * r[1]) * dw_over_r;
            }
            ([a[0].get(), a[1].get()], div.get())
        })
        .collect()
}

/// The position of `x` as a neighbour-grid cell (cells of the support radius, from the
/// origin) and the f32 offset from the cell's centre.
fn cell_relative(x: f64, cell: f64) -> (f32, f32) {
    let c = (x / cell).floor();
    (c as f32, (x - (c + 0.5) * cell) as f32)
}

/// `pair_sums` of `lat` as `variant` stores and computes it.
fn variant_sums(lat: &Lattice, kernel: &SmoothingKernel, variant: Variant) -> Vec<([f64; 2], f64)> {
    let n = lat.x.len();
    let area = lat.dx * lat.dx;
    // m_j = rho_j dx^2: the lattice's summation density is then rho_j.
    let mass: Vec<f64> = lat.rho.iter().map(|r| r * area).collect();
    let f32_fields = |rho32: &[f32], p32: &[f32]| Fields {
        p_over_rho2: (0..n)
            .map(|i| F32(p32[i] / (rho32[i] * rho32[i])))
            .collect(),
        mass: mass.iter().map(|&m| F32(m as f32)).collect(),
        volume: (0..n).map(|i| F32(mass[i] as f32 / rho32[i])).collect(),
        v: lat.v.iter().map(|v| v.map(|c| F32(c as f32))).collect(),
    };
    // The stored f32 density and the pressure the solver would take from it.
    let rho32: Vec<f32> = lat.rho.iter().map(|&r| r as f32).collect();
    let p32: Vec<f32> = if lat.tait {
        rho32.iter().map(|&r| tait_p32(r)).collect()
    } else {
        lat.p.iter().map(|&p| p as f32).collect()
    };
    let x32: Vec<[f32; 2]> = lat.x.iter().map(|x| x.map(|c| c as f32)).collect();
    match variant {
        Variant::F64 => {
            let p: Vec<f64> = if lat.tait {
                lat.rho.iter().map(|&r| tait_p(r)).collect()
            } else {
                lat.p.clone()
            };
            let f = Fields {
                p_over_rho2: (0..n).map(|i| p[i] / (lat.rho[i] * lat.rho[i])).collect(),
                mass: mass.clone(),
                volume: (0..n).map(|i| mass[i] / lat.rho[i]).collect(),
                v: lat.v.clone(),
            };
            pair_sums(lat, kernel, &f, |i, j| {
                [lat.x[i][0] - lat.x[j][0], lat.x[i][1] - lat.x[j][1]]
            })
        }
        Variant::F32 => {
            let f = f32_fields(&rho32, &p32);
            pair_sums(lat, kernel, &f, |i, j| {
                [F32(x32[i][0] - x32[j][0]), F32(x32[i][1] - x32[j][1])]
            })
        }
        Variant::F32StoreF64Math => {
            let rho: Vec<f64> = rho32.iter().map(|&r| r as f64).collect();
            let p: Vec<f64> = if lat.tait {
                rho.iter().map(|&r| tait_p(r)).collect()
            } else {
                lat.p.iter().map(|&p| p as f32 as f64).collect()
            };
            let m: Vec<f64> = mass.iter().map(|&m| m as f32 as f64).collect();
            let f = Fields {
                p_over_rho2: (0..n).map(|i| p[i] / (rho[i] * rho[i])).collect(),
                volume: (0..n).map(|i| m[i] / rho[i]).collect(),
                mass: m,
                v: lat.v.iter().map(|v| v.map(|c| c as f32 as f64)).collect(),
            };
            pair_sums(lat, kernel, &f, |i, j| {
                std::array::from_fn(|k| x32[i][k] as f64 - x32[j][k] as f64)
            })
        }
        Variant::F64PosF32Rest => {
            let f = f32_fields(&rho32, &p32);
            pair_sums(lat, kernel, &f, |i, j| {
                std::array::from_fn(|k| F32((lat.x[i][k] - lat.x[j][k]) as f32))
            })
        }
        Variant::F32CellRelative => {
            // Density stored as rho - rho0; the cell size is an f32 number, so that the grid
            // in f64 and the offsets in f32 agree.
            let drho: Vec<f32> = lat.rho.iter().map(|&r| (r - RHO0) as f32).collect();
            let rho32: Vec<f32> = drho.iter().map(|&d| RHO0 as f32 + d).collect();
            let p32: Vec<f32> = if lat.tait {
                drho.iter().map(|&d| tait_p32_from_difference(d)).collect()
            } else {
                p32.clone()
            };
            let f = f32_fields(&rho32, &p32);
            let cell32 = kernel.support_radius() as f32;
            let cell = cell32 as f64;
            let rel: Vec<[(f32, f32); 2]> = lat
                .x
                .iter()
                .map(|x| x.map(|c| cell_relative(c, cell)))
                .collect();
            pair_sums(lat, kernel, &f, |i, j| {
                std::array::from_fn(|k| {
                    let ((ci, oi), (cj, oj)) = (rel[i][k], rel[j][k]);
                    F32(ci - cj).mul_add(F32(cell32), F32(oi - oj))
                })
            })
        }
    }
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in values {
        s += v * v;
        n += 1;
    }
    (s / n as f64).sqrt()
}

fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |m, v| m.max(v.abs()))
}

/// The hydrostatic pressure of Tait's fluid at depth H - y: dp/dy = -rho(p) g integrates to
/// p = B ((1 + (6/7) rho0 g (H - y) / B)^(7/6) - 1) (rho0 g (H - y) to first order).
fn hydrostatic(y: f64) -> f64 {
    let b = tait_b();
    b * ((1.0 + 6.0 / 7.0 * RHO0 * G * (H - y) / b).powf(7.0 / 6.0) - 1.0)
}

/// The hydrostatic column at the far wall of a 4 m tank starting at `tank_start`:
/// `hydrostatic` p, rho from Tait inverted, at rest but for v_y = amplitude sin(k y).
fn column(tank_start: f64, dx: f64, amplitude: f64, k: f64) -> Lattice {
    let width = (0.05f64).max(24.0 * dx);
    let nx = (width / dx).round() as usize;
    let ny = (H / dx).round() as usize;
    let left = tank_start + 4.0 - nx as f64 * dx;
    Lattice::new([left, 0.0], (nx, ny), dx, true, |x| {
        let p = hydrostatic(x[1]);
        (tait_rho(p), p, [0.0, amplitude * (k * x[1]).sin()])
    })
}

fn accuracy() {
    let sound = c0();
    println!(
        "1. ACCURACY (quintic kernel, h = {H_RATIO} dx; c0 = {sound:.2} m/s; the last column of 1a, 1c, 1d:"
    );
    println!(
        "   f64 on the lattice jittered by up to 1e-4 dx, the scale of a rounding of the positions)"
    );
    println!();
    let mut columns: Vec<String> = VARIANTS
        .iter()
        .map(|v| format!("{:>16}", v.label()))
        .collect();
    // The calibration: a rounding of the positions is a displacement, and this is what the
    // same sums make, in f64, of a displacement of the lattice by 1e-4 dx.
    columns.push(format!("{:>16}", "f64 jit 1e-4 dx"));
    const JITTER: f64 = 1e-4;
    // 1a and 1c on the same columns.
    let amplitude = 0.01 * (G * H).sqrt();
    let k = 2.0 * std::f64::consts::PI / (H / 4.0);
    let mut continuity = Vec::new();
    println!(
        "1a. hydrostatic column, |a - g|/g at interior particles, RMS / max; a = pressure-gradient sum"
    );
    println!("tank at  dx     {}", columns.join(""));
    for tank_start in [0.0, 100.0] {
        for dx in [1e-2, 1e-3] {
            let lat = column(tank_start, dx, amplitude, k);
            let kernel = SmoothingKernel::new(KernelKind::Quintic, H_RATIO * dx, 2);
            let interior = lat.interior();
            let exact_div: Vec<f64> = interior
                .iter()
                .map(|&i| amplitude * k * (k * lat.x[i][1]).cos())
                .collect();
            let mut results: Vec<Vec<([f64; 2], f64)>> = VARIANTS
                .iter()
                .map(|&v| variant_sums(&lat, &kernel, v))
                .collect();
            results.push(variant_sums(&lat.jittered(JITTER), &kernel, Variant::F64));
            let cells: Vec<String> = results
                .iter()
                .map(|r| {
                    let e = || r.iter().map(|(a, _)| a[0].hypot(a[1] - G) / G);
                    format!("{:>16}", format!("{:.1e}/{:.1e}", rms(e()), max_abs(e())))
                })
                .collect();
            println!("x = {tank_start:<4} {dx:<6} {}", cells.join(""));
            // 1c: f64 against the exact divergence, the others against f64.
            let reference = &results[0];
            let cells: Vec<String> = results
                .iter()
                .enumerate()
                .map(|(n, r)| {
                    let e = rms(r
                        .iter()
                        .zip(reference)
                        .zip(&exact_div)
                        .map(|((a, b), d)| if n == 0 { a.1 - d } else { a.1 - b.1 }));
                    format!("{:>16}", format!("{:.1e}", e / (amplitude * k)))
                })
                .collect();
            continuity.push(format!("x = {tank_start:<4} {dx:<6} {}", cells.join("")));
        }
    }
    println!();
    println!(
        "1c. continuity sum of v_y = a sin(k y), a = 0.01 sqrt(gH), k = 8 pi / H: RMS error / (a k);"
    );
    println!(
        "    f64 against the exact a k cos(k y), the others against f64 (their rounding alone)"
    );
    println!("tank at  dx     {}", columns.join(""));
    for line in continuity {
        println!("{line}");
    }

    // The Tait pressure from a stored density, over the whole column.
    println!();
    println!("1a'. Tait pressure from the stored density, RMS |p - p_hydrostatic| over the column");
    println!(
        "dx      rho f64              rho f32              rho - rho0 f32   (units: rho0 g dx | rho0 g H)"
    );
    for dx in [1e-2, 1e-3] {
        let lat = column(0.0, dx, 0.0, 0.0);
        let exact = |i: usize| lat.p[i];
        let n = lat.x.len();
        let err = |p: &dyn Fn(usize) -> f64| rms((0..n).map(|i| p(i) - exact(i)));
        let e64 = err(&|i| tait_p(lat.rho[i]));
        let e32 = err(&|i| tait_p32(lat.rho[i] as f32) as f64);
        let ed = err(&|i| tait_p32_from_difference((lat.rho[i] - RHO0) as f32) as f64);
        let cell = |e: f64| format!("{:.1e} | {:.1e}", e / (RHO0 * G * dx), e / (RHO0 * G * H));
        println!("{dx:<7} {:<20} {:<20} {}", cell(e64), cell(e32), cell(ed));
    }

    let linear = |y: f64| RHO0 * G * (H - y);
    let ys: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) * 1e-3).collect();
    println!(
        "     (the compressible p_hydrostatic exceeds rho0 g (H - y) by {:.2} % of rho0 g H at the bottom, {:.2} % RMS over the column)",
        100.0 * (hydrostatic(0.0) - linear(0.0)) / (RHO0 * G * H),
        100.0 * rms(ys.iter().map(|&y| hydrostatic(y) - linear(y))) / (RHO0 * G * H)
    );

    // 1b. Time integration.
    println!();
    println!(
        "1b. x += v dt, dt = 0.25 h / c0, 1e5 steps from x = 3.9 m (tank at 0) or 103.9 m (at 100):"
    );
    println!("    displacement error / exact displacement (-1: the particle never moves)");
    println!("dx     v/sqrt(gH)  v dt      f32 x=3.9    f32 x=103.9  f32 cell-rel  f64 x=103.9");
    let steps = 100_000;
    for dx in [1e-2, 1e-3] {
        for speed in [0.01, 0.001] {
            let v = speed * (G * H).sqrt();
            let dt = dt_of(dx);
            let exact = steps as f64 * v * dt;
            let f32_drift = |x0: f64| {
                let (mut x, v32, dt32) = (x0 as f32, v as f32, dt as f32);
                let start = x;
                for _ in 0..steps {
                    x += v32 * dt32;
                }
                (x as f64 - start as f64) / exact - 1.0
            };
            let f64_drift = |x0: f64| {
                let mut x = x0;
                for _ in 0..steps {
                    x += v * dt;
                }
                (x - x0) / exact - 1.0
            };
            // The cell-relative position: an f32 offset from the cell's centre, moved to the
            // next cell when it leaves its own (cells of the support radius, an f32 number).
            let cell_drift = |x0: f64| {
                let cell32 = (3.0 * H_RATIO * dx) as f32;
                let cell = cell32 as f64;
                let (c, o) = cell_relative(x0, cell);
                let (mut c, mut o) = (c as i64, o);
                let start = (c as f64 + 0.5) * cell + o as f64;
                let (v32, dt32) = (v as f32, dt as f32);
                for _ in 0..steps {
                    o += v32 * dt32;
                    if o >= 0.5 * cell32 {
                        o -= cell32;
                        c += 1;
                    }
                }
                ((c as f64 + 0.5) * cell + o as f64 - start) / exact - 1.0
            };
            println!(
                "{dx:<6} {speed:<11} {:<9.2e} {:<12.2e} {:<12.2e} {:<13.2e} {:.2e}",
                v * dt,
                f32_drift(3.9),
                f32_drift(103.9),
                cell_drift(103.9),
                f64_drift(103.9)
            );
        }
    }
    // The slowest speed that moves a particle at all: half a unit in the last place per step.
    let ulp32 = |x: f64| {
        let x = x as f32;
        (f32::from_bits(x.to_bits() + 1) - x) as f64
    };
    println!();
    println!("    the slowest speed that moves a particle at all, ulp(x) / (2 dt), / sqrt(gH):");
    println!("dx     f32 x=3.9   f32 x=4.1   f32 x=103.9 f32 cell-rel f64 x=103.9");
    for dx in [1e-2, 1e-3] {
        let threshold = |ulp: f64| ulp / (2.0 * dt_of(dx)) / (G * H).sqrt();
        let f64_ulp = f64::from_bits(103.9f64.to_bits() + 1) - 103.9;
        println!(
            "{dx:<6} {:<11.1e} {:<11.1e} {:<11.1e} {:<12.1e} {:.1e}",
            threshold(ulp32(3.9)),
            threshold(ulp32(4.1)),
            threshold(ulp32(103.9)),
            threshold(ulp32(0.5 * 3.0 * H_RATIO * dx * 0.999)),
            threshold(f64_ulp)
        );
    }
    // Density: a slow change that, over the 20 sqrt(H/g) still-water test, would move the
    // pressure by the whole 1 % tolerance (1e-4 rho0 at c0 = 10 sqrt(gH)), at the bottom.
    let t_test = 20.0 * (H / G).sqrt();
    let rate = 1e-4 * RHO0 / t_test;
    let bottom = tait_rho(RHO0 * G * H);
    println!();
    println!(
        "    rho += rhodot dt, rhodot = 1e-4 rho0 / (20 sqrt(H/g)) = {rate:.2e} kg/m^3/s, at the bottom (rho = {bottom:.2}):"
    );
    println!("    change error / exact change");
    println!("dx     rhodot dt   rho f32      rho - rho0 f32  rho f64");
    for dx in [1e-2, 1e-3] {
        let dt = dt_of(dx);
        let exact = steps as f64 * rate * dt;
        let (mut r32, mut d32, mut r64) = (bottom as f32, (bottom - RHO0) as f32, bottom);
        let (start32, startd) = (r32, d32);
        let inc32 = (rate * dt) as f32;
        for _ in 0..steps {
            r32 += inc32;
            d32 += inc32;
            r64 += rate * dt;
        }
        println!(
            "{dx:<6} {:<11.2e} {:<12.2e} {:<15.2e} {:.2e}",
            rate * dt,
            (r32 - start32) as f64 / exact - 1.0,
            (d32 - startd) as f64 / exact - 1.0,
            (r64 - bottom) / exact - 1.0
        );
    }

    // 1d. Background pressure.
    println!();
    println!(
        "1d. unit square (cavity, Taylor-Green), U = 1, rho0 = 1, uniform p_b = rho0 c0^2 = 100 (c0 = 10 U):"
    );
    println!(
        "    |a| / (U^2/L) at interior particles, RMS / max (exactly 0 in exact arithmetic; scales with p_b)"
    );
    println!("dx      {}", columns.join(""));
    for dx in [1e-2f64, 1e-3] {
        let n = (1.0 / dx).round() as usize;
        let lat = Lattice::new([0.0, 0.0], (n, n), dx, false, |_| (1.0, 100.0, [0.0; 2]));
        let kernel = SmoothingKernel::new(KernelKind::Quintic, H_RATIO * dx, 2);
        let mut results: Vec<Vec<([f64; 2], f64)>> = VARIANTS
            .iter()
            .map(|&v| variant_sums(&lat, &kernel, v))
            .collect();
        results.push(variant_sums(&lat.jittered(JITTER), &kernel, Variant::F64));
        let cells: Vec<String> = results
            .iter()
            .map(|r| {
                let e = || r.iter().map(|(a, _)| a[0].hypot(a[1]));
                format!("{:>16}", format!("{:.1e}/{:.1e}", rms(e()), max_abs(e())))
            })
            .collect();
        println!("{dx:<7} {}", cells.join(""));
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Speed.

/// The median of `values`.
fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times `variants` in `ROUNDS` alternating rounds (the order reversed every other round);
/// returns each variant's seconds per call, one per round.
fn rounds(variants: &mut [Box<dyn FnMut() + '_>]) -> Vec<Vec<f64>> {
    let mut times = vec![Vec::new(); variants.len()];
    for round in 0..ROUNDS {
        let order: Vec<usize> = if round % 2 == 0 {
            (0..variants.len()).collect()
        } else {
            (0..variants.len()).rev().collect()
        };
        for v in order {
            let started = Instant::now();
            variants[v]();
            times[v].push(started.elapsed().as_secs_f64());
        }
    }
    times
}

/// One table row per variant: median ns per particle, and the median over rounds of the
/// round's time of the first variant (f64) over this variant's.
fn report(labels: &[&str], times: &[Vec<f64>], per_call: f64, bytes: &[f64]) {
    for (v, t) in times.iter().enumerate() {
        let ratios: Vec<f64> = (0..ROUNDS).map(|r| times[0][r] / t[r]).collect();
        let ns = median(t) / per_call * 1e9;
        let bandwidth = if bytes[v] > 0.0 {
            format!("{:>7.1} GB/s", bytes[v] / ns)
        } else {
            String::new()
        };
        println!(
            "    {:<18} {:>8.2} ns/particle   f64/this {:>5.2}  (rounds {:.2}-{:.2}){bandwidth}",
            labels[v],
            ns,
            median(&ratios),
            ratios.iter().cloned().fold(f64::INFINITY, f64::min),
            ratios.iter().cloned().fold(0.0, f64::max),
        );
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

const CHUNK: usize = 1 << 14;

/// 2a: v += a dt, x += v dt over arrays of one precision.
fn kick_drift<T>(x: &mut [[T; 2]], v: &mut [[T; 2]], a: &[[T; 2]], dt: T)
where
    T: Copy + Send + Sync + Add<Output = T> + Mul<Output = T>,
{
    x.par_chunks_mut(CHUNK)
        .zip(v.par_chunks_mut(CHUNK))
        .zip(a.par_chunks(CHUNK))
        .for_each(|((x, v), a)| {
            for ((x, v), a) in x.iter_mut().zip(v.iter_mut()).zip(a) {
                for k in 0..2 {
                    v[k] = v[k] + a[k] * dt;
                    x[k] = x[k] + v[k] * dt;
                }
            }
        });
}

/// 2a with f64 positions and f32 velocities and accelerations.
fn kick_drift_mixed(x: &mut [[f64; 2]], v: &mut [[f32; 2]], a: &[[f32; 2]], dt: f32) {
    x.par_chunks_mut(CHUNK)
        .zip(v.par_chunks_mut(CHUNK))
        .zip(a.par_chunks(CHUNK))
        .for_each(|((x, v), a)| {
            for ((x, v), a) in x.iter_mut().zip(v.iter_mut()).zip(a) {
                for k in 0..2 {
                    v[k] += a[k] * dt;
                    x[k] += (v[k] * dt) as f64;
                }
            }
        });
}

/// 2a with cell-relative f32 positions: an offset leaving its cell moves to the next one
/// (the cell coordinates are read and written every step, so that the loop vectorises).
fn kick_drift_cell(
    (o, c): (&mut [[f32; 2]], &mut [[i32; 2]]),
    v: &mut [[f32; 2]],
    a: &[[f32; 2]],
    dt: f32,
    cell: f32,
) {
    let half = 0.5 * cell;
    o.par_chunks_mut(CHUNK)
        .zip(c.par_chunks_mut(CHUNK))
        .zip(v.par_chunks_mut(CHUNK))
        .zip(a.par_chunks(CHUNK))
        .for_each(|(((o, c), v), a)| {
            for (((o, c), v), a) in o.iter_mut().zip(c.iter_mut()).zip(v.iter_mut()).zip(a) {
                for k in 0..2 {
                    v[k] += a[k] * dt;
                    o[k] += v[k] * dt;
                    // branch-free: -1, 0 or 1 cells (a step moves less than half a cell)
                    let shift = (o[k] > half) as i32 - (o[k] < -half) as i32;
                    o[k] -= shift as f32 * cell;
                    c[k] += shift;
                }
            }
        });
}

fn streaming(pools: &[rayon::ThreadPool]) {
    println!("2a. kick-drift pass, 2D: read x, v, a, write x, v (GB/s: those bytes / time)");
    let mut rng = SplitMix64::new(3);
    for n in [1_000_000usize, 10_000_000] {
        let passes = if n <= 1_000_000 { 10 } else { 1 };
        let dt = 1e-5;
        let x64: Vec<[f64; 2]> = (0..n).map(|i| [3.9 * (i as f64 / n as f64), 0.5]).collect();
        let v64: Vec<[f64; 2]> = (0..n).map(|_| [0.03 * rng.symmetric(), 0.0]).collect();
        let a64: Vec<[f64; 2]> = (0..n).map(|_| [rng.symmetric(), -9.81]).collect();
        let to32 =
            |a: &[[f64; 2]]| -> Vec<[f32; 2]> { a.iter().map(|x| x.map(|c| c as f32)).collect() };
        let (mut x, mut v, a) = (x64.clone(), v64.clone(), a64.clone());
        let (mut x32, mut v32, a32) = (to32(&x64), to32(&v64), to32(&a64));
        let (mut xm, mut vm, am) = (x64.clone(), to32(&v64), to32(&a64));
        let cell = 3.6e-3f32;
        let mut oc: Vec<[f32; 2]> = x64
            .iter()
            .map(|x| x.map(|c| cell_relative(c, cell as f64).1))
            .collect();
        let mut cc: Vec<[i32; 2]> = x64
            .iter()
            .map(|x| x.map(|c| cell_relative(c, cell as f64).0 as i32))
            .collect();
        let (mut vc, ac) = (to32(&v64), to32(&a64));
        let labels = ["f64", "f32", "f64 x + f32 v,a", "f32 cell-rel"];
        let bytes = [80.0, 40.0, 56.0, 56.0];
        for (t, pool) in pools.iter().enumerate() {
            let times = {
                let mut variants: Vec<Box<dyn FnMut() + '_>> = vec![
                    Box::new(|| {
                        pool.install(|| {
                            (0..passes).for_each(|_| kick_drift(&mut x, &mut v, &a, dt))
                        })
                    }),
                    Box::new(|| {
                        pool.install(|| {
                            (0..passes)
                                .for_each(|_| kick_drift(&mut x32, &mut v32, &a32, dt as f32))
                        })
                    }),
                    Box::new(|| {
                        pool.install(|| {
                            (0..passes)
                                .for_each(|_| kick_drift_mixed(&mut xm, &mut vm, &am, dt as f32))
                        })
                    }),
                    Box::new(|| {
                        pool.install(|| {
                            (0..passes).for_each(|_| {
                                kick_drift_cell((&mut oc, &mut cc), &mut vc, &ac, dt as f32, cell)
                            })
                        })
                    }),
                ];
                rounds(&mut variants)
            };
            println!("  {n:.0e} particles, {} thread(s):", t + 1);
            report(&labels, &times, (n * passes) as f64, &bytes);
        }
        // keep the results observable
        std::hint::black_box((&x, &x32, &xm, &oc));
    }
}

/// A neighbour list as one array: the neighbours of i are `j[start[i]..start[i + 1]]`.
struct Csr {
    start: Vec<usize>,
    j: Vec<u32>,
}

/// The lists of an n x n lattice at dx = 1 / n: the crate's `NeighborList` (support 3 h
/// plus a skin of 0.1 h, every candidate within support + skin, in increasing index).
fn lattice_lists(side: usize) -> (Vec<[f64; 2]>, Csr, SmoothingKernel) {
    let dx = 1.0 / side as f64;
    let kernel = SmoothingKernel::new(KernelKind::Quintic, H_RATIO * dx, 2);
    let x: Vec<[f64; 2]> = (0..side * side)
        .map(|i| {
            [
                ((i % side) as f64 + 0.5) * dx,
                ((i / side) as f64 + 0.5) * dx,
            ]
        })
        .collect();
    let id: Vec<usize> = (0..x.len()).collect();
    let skin = 0.1 * kernel.h;
    let mut list = NeighborList::<2>::new(
        kernel.support_radius(),
        skin,
        [-dx; 2],
        [1.0 + dx; 2],
        [false; 2],
        x.len(),
    );
    list.build(&x, &id);
    let mut csr = Csr {
        start: vec![0],
        j: Vec::new(),
    };
    for i in 0..x.len() {
        // The lanes past a list's end hold i itself: the list is the other indices.
        for (js, _, _) in list.lanes(&x, |p| p, i) {
            csr.j
                .extend(js.iter().filter(|&&j| j != i).map(|&j| j as u32));
        }
        csr.start.push(csr.j.len());
    }
    (x, csr, kernel)
}

/// Lanes of one precision, as the pair loop loads them.
trait Lanes: Real + Send + Sync {
    type S: Copy + Send + Sync + Default + 'static;
    /// The neighbour indices of one set of lanes.
    type Indices: Copy;
    /// A list as whole sets of lanes and the rest.
    fn split(list: &[u32]) -> (&[Self::Indices], &[u32]);
    /// The rest of a list, padded with `dummy`.
    fn pad(rest: &[u32], dummy: u32) -> Self::Indices;
    /// The lanes added up, in one fixed order.
    fn total(self) -> Self::S;
}

impl Lanes for F64L {
    type S = f64;
    type Indices = [u32; 4];
    #[inline(always)]
    fn split(list: &[u32]) -> (&[[u32; 4]], &[u32]) {
        list.as_chunks::<4>()
    }
    #[inline(always)]
    fn pad(rest: &[u32], dummy: u32) -> [u32; 4] {
        let mut js = [dummy; 4];
        js[..rest.len()].copy_from_slice(rest);
        js
    }
    #[inline(always)]
    fn total(self) -> f64 {
        let a = self.to_array();
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

impl Lanes for F32x8 {
    type S = f32;
    type Indices = [u32; 8];
    #[inline(always)]
    fn split(list: &[u32]) -> (&[[u32; 8]], &[u32]) {
        list.as_chunks::<8>()
    }
    #[inline(always)]
    fn pad(rest: &[u32], dummy: u32) -> [u32; 8] {
        let mut js = [dummy; 8];
        js[..rest.len()].copy_from_slice(rest);
        js
    }
    #[inline(always)]
    fn total(self) -> f32 {
        let a = self.to_array();
        ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
    }
}

/// Field `f` of four records, as f64 lanes (widened from f32 records).
#[inline(always)]
fn gather4<T: Copy + Into<f64>, const W: usize>(recs: &[[T; W]], js: &[u32; 4], f: usize) -> F64L {
    F64L::from_array([
        recs[js[0] as usize][f].into(),
        recs[js[1] as usize][f].into(),
        recs[js[2] as usize][f].into(),
        recs[js[3] as usize][f].into(),
    ])
}

/// Field `f` of eight f32 records.
#[inline(always)]
fn gather8<const W: usize>(recs: &[[f32; W]], js: &[u32; 8], f: usize) -> F32x8 {
    F32x8::from_array([
        recs[js[0] as usize][f],
        recs[js[1] as usize][f],
        recs[js[2] as usize][f],
        recs[js[3] as usize][f],
        recs[js[4] as usize][f],
        recs[js[5] as usize][f],
        recs[js[6] as usize][f],
        recs[js[7] as usize][f],
    ])
}

/// What a pair reads of its neighbours (lanes j).
struct Neighbours<L> {
    r: [L; 2],
    v: [L; 2],
    mass: L,
    volume: L,
    p_over_rho2: L,
}

/// A record layout: how lanes of neighbours are loaded from packed records.
trait Layout {
    type L: Lanes;
    type Rec: Copy + Send + Sync;
    /// The neighbours `js` of the particle whose record is `me`; `cell` is the cell size of
    /// cell-relative records.
    fn load(
        recs: &[Self::Rec],
        me: &Self::Rec,
        js: &<Self::L as Lanes>::Indices,
        cell: f32,
    ) -> Neighbours<Self::L>;
    /// (v_i, p_i / rho_i^2) as lanes.
    fn own(me: &Self::Rec) -> ([Self::L; 2], Self::L);
}

/// Fields of the plain records: x, y, vx, vy, m, V, p / rho^2, and one unused.
const X: usize = 0;
const VX: usize = 2;
const M: usize = 4;
const VOL: usize = 5;
const P: usize = 6;

/// f64 records (64 bytes), f64 lanes: the solver's loop today.
struct Plain64;
impl Layout for Plain64 {
    type L = F64L;
    type Rec = [f64; 8];
    #[inline(always)]
    fn load(recs: &[[f64; 8]], me: &[f64; 8], js: &[u32; 4], _cell: f32) -> Neighbours<F64L> {
        let s = F64L::splat_s;
        Neighbours {
            r: [
                s(me[X]) - gather4(recs, js, X),
                s(me[X + 1]) - gather4(recs, js, X + 1),
            ],
            v: [gather4(recs, js, VX), gather4(recs, js, VX + 1)],
            mass: gather4(recs, js, M),
            volume: gather4(recs, js, VOL),
            p_over_rho2: gather4(recs, js, P),
        }
    }
    #[inline(always)]
    fn own(me: &[f64; 8]) -> ([F64L; 2], F64L) {
        let s = F64L::splat_s;
        ([s(me[VX]), s(me[VX + 1])], s(me[P]))
    }
}

/// f32 records (32 bytes), f32 lanes.
struct Plain32;
impl Layout for Plain32 {
    type L = F32x8;
    type Rec = [f32; 8];
    #[inline(always)]
    fn load(recs: &[[f32; 8]], me: &[f32; 8], js: &[u32; 8], _cell: f32) -> Neighbours<F32x8> {
        let s = F32x8::splat_s;
        Neighbours {
            r: [
                s(me[X]) - gather8(recs, js, X),
                s(me[X + 1]) - gather8(recs, js, X + 1),
            ],
            v: [gather8(recs, js, VX), gather8(recs, js, VX + 1)],
            mass: gather8(recs, js, M),
            volume: gather8(recs, js, VOL),
            p_over_rho2: gather8(recs, js, P),
        }
    }
    #[inline(always)]
    fn own(me: &[f32; 8]) -> ([F32x8; 2], F32x8) {
        let s = F32x8::splat_s;
        ([s(me[VX]), s(me[VX + 1])], s(me[P]))
    }
}

/// f32 records, widened to f64 lanes as they load: f32 storage, f64 arithmetic.
struct Plain32Math64;
impl Layout for Plain32Math64 {
    type L = F64L;
    type Rec = [f32; 8];
    #[inline(always)]
    fn load(recs: &[[f32; 8]], me: &[f32; 8], js: &[u32; 4], _cell: f32) -> Neighbours<F64L> {
        let s = |x: f32| F64L::splat_s(x as f64);
        Neighbours {
            r: [
                s(me[X]) - gather4(recs, js, X),
                s(me[X + 1]) - gather4(recs, js, X + 1),
            ],
            v: [gather4(recs, js, VX), gather4(recs, js, VX + 1)],
            mass: gather4(recs, js, M),
            volume: gather4(recs, js, VOL),
            p_over_rho2: gather4(recs, js, P),
        }
    }
    #[inline(always)]
    fn own(me: &[f32; 8]) -> ([F64L; 2], F64L) {
        let s = |x: f32| F64L::splat_s(x as f64);
        ([s(me[VX]), s(me[VX + 1])], s(me[P]))
    }
}

/// f32 records with the position as an offset from the centre of the particle's cell and
/// the cell's coordinates packed as two i16 in the last field (32 bytes):
/// r_ij = (c_i - c_j) L + (o_i - o_j), f32 lanes.
struct CellRelative32;
/// The field of a cell-relative record that holds its packed cell coordinates.
const CELLS: usize = 7;

/// Cell coordinates packed in the bits of one f32 field: x in the low half, y in the high.
fn pack_cells(cx: i32, cy: i32) -> f32 {
    assert!(cx.unsigned_abs() < 1 << 15 && cy.unsigned_abs() < 1 << 15);
    f32::from_bits(((cy as i16 as u16 as u32) << 16) | cx as i16 as u16 as u32)
}

/// The (x, y) cell coordinates of a record, as f32.
#[inline(always)]
fn unpack_cells(packed: f32) -> [f32; 2] {
    let b = packed.to_bits();
    [b as u16 as i16 as f32, (b >> 16) as u16 as i16 as f32]
}

/// r_ij of cell-relative records from the neighbours' offsets and packed cells.
#[inline(always)]
fn cell_relative_r(me: &[f32; 8], o: [F32x8; 2], packed: F32x8, cell: f32) -> [F32x8; 2] {
    let s = F32x8::splat_s;
    let mine = unpack_cells(me[CELLS]);
    let (cx, cy) = packed.cells();
    [
        (s(mine[0]) - cx).mul_add(s(cell), s(me[X]) - o[0]),
        (s(mine[1]) - cy).mul_add(s(cell), s(me[X + 1]) - o[1]),
    ]
}

impl Layout for CellRelative32 {
    type L = F32x8;
    type Rec = [f32; 8];
    #[inline(always)]
    fn load(recs: &[[f32; 8]], me: &[f32; 8], js: &[u32; 8], cell: f32) -> Neighbours<F32x8> {
        let o = [gather8(recs, js, X), gather8(recs, js, X + 1)];
        Neighbours {
            r: cell_relative_r(me, o, gather8(recs, js, CELLS), cell),
            v: [gather8(recs, js, VX), gather8(recs, js, VX + 1)],
            mass: gather8(recs, js, M),
            volume: gather8(recs, js, VOL),
            p_over_rho2: gather8(recs, js, P),
        }
    }
    #[inline(always)]
    fn own(me: &[f32; 8]) -> ([F32x8; 2], F32x8) {
        Plain32::own(me)
    }
}

/// The eight records of `js`, for a transposed load.
#[inline(always)]
fn rows8<'a, T>(recs: &'a [T], js: &[u32; 8]) -> [&'a T; 8] {
    [
        &recs[js[0] as usize],
        &recs[js[1] as usize],
        &recs[js[2] as usize],
        &recs[js[3] as usize],
        &recs[js[4] as usize],
        &recs[js[5] as usize],
        &recs[js[6] as usize],
        &recs[js[7] as usize],
    ]
}

/// `Plain64`'s records, each loaded whole (two 32-byte loads) and transposed in registers.
struct Plain64Transposed;
impl Layout for Plain64Transposed {
    type L = F64L;
    type Rec = [f64; 8];
    #[inline(always)]
    fn load(recs: &[[f64; 8]], me: &[f64; 8], js: &[u32; 4], _cell: f32) -> Neighbours<F64L> {
        let rows = [
            &recs[js[0] as usize],
            &recs[js[1] as usize],
            &recs[js[2] as usize],
            &recs[js[3] as usize],
        ];
        let f = F64L::transpose(rows);
        let s = F64L::splat_s;
        Neighbours {
            r: [s(me[X]) - f[X], s(me[X + 1]) - f[X + 1]],
            v: [f[VX], f[VX + 1]],
            mass: f[M],
            volume: f[VOL],
            p_over_rho2: f[P],
        }
    }
    #[inline(always)]
    fn own(me: &[f64; 8]) -> ([F64L; 2], F64L) {
        Plain64::own(me)
    }
}

/// `Plain32`'s records, each loaded whole (one 32-byte load) and transposed in registers.
struct Plain32Transposed;
impl Layout for Plain32Transposed {
    type L = F32x8;
    type Rec = [f32; 8];
    #[inline(always)]
    fn load(recs: &[[f32; 8]], me: &[f32; 8], js: &[u32; 8], _cell: f32) -> Neighbours<F32x8> {
        let f = F32x8::transpose(rows8(recs, js));
        let s = F32x8::splat_s;
        Neighbours {
            r: [s(me[X]) - f[X], s(me[X + 1]) - f[X + 1]],
            v: [f[VX], f[VX + 1]],
            mass: f[M],
            volume: f[VOL],
            p_over_rho2: f[P],
        }
    }
    #[inline(always)]
    fn own(me: &[f32; 8]) -> ([F32x8; 2], F32x8) {
        Plain32::own(me)
    }
}

/// `CellRelative32`'s records loaded whole and transposed.
struct CellRelative32Transposed;
impl Layout for CellRelative32Transposed {
    type L = F32x8;
    type Rec = [f32; 8];
    #[inline(always)]
    fn load(recs: &[[f32; 8]], me: &[f32; 8], js: &[u32; 8], cell: f32) -> Neighbours<F32x8> {
        let f = F32x8::transpose(rows8(recs, js));
        Neighbours {
            r: cell_relative_r(me, [f[X], f[X + 1]], f[CELLS], cell),
            v: [f[VX], f[VX + 1]],
            mass: f[M],
            volume: f[VOL],
            p_over_rho2: f[P],
        }
    }
    #[inline(always)]
    fn own(me: &[f32; 8]) -> ([F32x8; 2], F32x8) {
        Plain32::own(me)
    }
}

/// f64 positions beside f32 fields (40 bytes): r_ij in f64, rounded to f32 lanes.
#[derive(Clone, Copy)]
struct Mixed {
    x: [f64; 2],
    /// vx, vy, m, V, p / rho^2, unused
    f: [f32; 6],
}
struct Mixed64x;

/// f32 field `f` of eight mixed records.
#[inline(always)]
fn mixed_field(recs: &[Mixed], js: &[u32; 8], f: usize) -> F32x8 {
    let r = rows8(recs, js);
    F32x8::from_array([
        r[0].f[f], r[1].f[f], r[2].f[f], r[3].f[f], r[4].f[f], r[5].f[f], r[6].f[f], r[7].f[f],
    ])
}

/// Component k of r_ij from f64 positions, each lane rounded to f32.
#[inline(always)]
fn mixed_r(recs: &[Mixed], me: &Mixed, js: &[u32; 8], k: usize) -> F32x8 {
    let r = rows8(recs, js);
    let xi = F64L::splat_s(me.x[k]);
    let low = xi - F64L::from_array([r[0].x[k], r[1].x[k], r[2].x[k], r[3].x[k]]);
    let high = xi - F64L::from_array([r[4].x[k], r[5].x[k], r[6].x[k], r[7].x[k]]);
    F32x8::narrow(low, high)
}

impl Layout for Mixed64x {
    type L = F32x8;
    type Rec = Mixed;
    #[inline(always)]
    fn load(recs: &[Mixed], me: &Mixed, js: &[u32; 8], _cell: f32) -> Neighbours<F32x8> {
        Neighbours {
            r: [mixed_r(recs, me, js, 0), mixed_r(recs, me, js, 1)],
            v: [mixed_field(recs, js, 0), mixed_field(recs, js, 1)],
            mass: mixed_field(recs, js, 2),
            volume: mixed_field(recs, js, 3),
            p_over_rho2: mixed_field(recs, js, 4),
        }
    }
    #[inline(always)]
    fn own(me: &Mixed) -> ([F32x8; 2], F32x8) {
        let s = F32x8::splat_s;
        ([s(me.f[0]), s(me.f[1])], s(me.f[4]))
    }
}

/// The sums of one particle.
struct Sums<L> {
    pressure: [L; 2],
    laplacian: [L; 2],
    divergence: L,
}

/// One set of lanes added to the sums, as the solver's loop (src/physics/fluid.rs): the
/// pressure gradient, the continuity sum and Morris's viscous Laplacian.
#[inline(always)]
fn accumulate<L: Real>(
    s: &mut Sums<L>,
    o: &Neighbours<L>,
    (vi, pi): &([L; 2], L),
    kernel: &SmoothingKernel,
    eta2: L,
) {
    let r2 = o.r[0] * o.r[0] + o.r[1] * o.r[1];
    let r = Real::sqrt(r2);
    let guarded = r2 + eta2;
    let dw_dr_over = kernel.dw_dr_of(&QuinticSpline, r) / (r * guarded);
    let dw_over_r = dw_dr_over * guarded;
    let grad = [o.r[0] * dw_over_r, o.r[1] * dw_over_r];
    let f_ij = dw_dr_over * r2;
    let vij = [vi[0] - o.v[0], vi[1] - o.v[1]];
    s.divergence = o
        .volume
        .mul_add(vij[0] * grad[0] + vij[1] * grad[1], s.divergence);
    let pressure_factor = o.mass * (*pi + o.p_over_rho2);
    let laplacian_weight = o.volume * f_ij;
    for k in 0..2 {
        s.pressure[k] = pressure_factor.mul_add(grad[k], s.pressure[k]);
        s.laplacian[k] = laplacian_weight.mul_add(vij[k], s.laplacian[k]);
    }
}

/// The sums of particle i over its neighbour list, a set of lanes at a time; `dummy` is a
/// record far beyond any support, for the lanes past the list's end. (a_x, a_y, div, 0).
#[inline(always)]
fn particle<Y: Layout>(
    recs: &[Y::Rec],
    list: &[u32],
    i: usize,
    dummy: u32,
    kernel: &SmoothingKernel,
    cell: f32,
) -> [<Y::L as Lanes>::S; 4] {
    let c = <Y::L as Real>::splat;
    let eta2 = c(sph::physics::eta2(kernel.h));
    let me = &recs[i];
    let own = Y::own(me);
    let mut s = Sums {
        pressure: [c(0.0); 2],
        laplacian: [c(0.0); 2],
        divergence: c(0.0),
    };
    let (chunks, rest) = <Y::L as Lanes>::split(list);
    for js in chunks {
        accumulate(&mut s, &Y::load(recs, me, js, cell), &own, kernel, eta2);
    }
    if !rest.is_empty() {
        let js = <Y::L as Lanes>::pad(rest, dummy);
        accumulate(&mut s, &Y::load(recs, me, &js, cell), &own, kernel, eta2);
    }
    let nu = c(1e-6);
    let ax = nu.mul_add(s.laplacian[0], -s.pressure[0]);
    let ay = nu.mul_add(s.laplacian[1], -s.pressure[1]);
    [
        ax.total(),
        ay.total(),
        s.divergence.total(),
        Default::default(),
    ]
}

/// One pass of the gather over every particle, into `out` (not inlined: `count` attributes
/// instructions to it).
#[inline(never)]
fn gather_pass<Y: Layout>(
    recs: &[Y::Rec],
    csr: &Csr,
    kernel: &SmoothingKernel,
    out: &mut [[<Y::L as Lanes>::S; 4]],
) {
    let cell = kernel.support_radius() as f32;
    let dummy = (recs.len() - 1) as u32;
    out.par_chunks_mut(1024)
        .enumerate()
        .for_each(|(chunk, out)| {
            for (k, o) in out.iter_mut().enumerate() {
                let i = chunk * 1024 + k;
                let list = &csr.j[csr.start[i]..csr.start[i + 1]];
                *o = particle::<Y>(recs, list, i, dummy, kernel, cell);
            }
        });
}

/// `gather_pass` once, its accelerations in f64 (for the check of the variants).
fn accelerations<Y: Layout>(recs: &[Y::Rec], csr: &Csr, kernel: &SmoothingKernel) -> Vec<[f64; 2]>
where
    <Y::L as Lanes>::S: Into<f64>,
{
    let n = csr.start.len() - 1;
    let mut out = vec![[Default::default(); 4]; n];
    gather_pass::<Y>(recs, csr, kernel, &mut out);
    out.iter().map(|o| [o[0].into(), o[1].into()]).collect()
}

/// `passes` passes of `gather_pass` into `out`, in `pool`.
fn timed<'a, Y: Layout + 'a>(
    pool: &'a rayon::ThreadPool,
    passes: usize,
    recs: &'a [Y::Rec],
    csr: &'a Csr,
    kernel: &'a SmoothingKernel,
) -> Box<dyn FnMut() + 'a> {
    let mut out = vec![[Default::default(); 4]; csr.start.len() - 1];
    Box::new(move || {
        pool.install(|| {
            for _ in 0..passes {
                gather_pass::<Y>(recs, csr, kernel, &mut out);
            }
        })
    })
}

/// The median, min and max over rounds of time(a) / time(b).
fn ratios(times: &[Vec<f64>], a: usize, b: usize) -> (f64, f64, f64) {
    let r: Vec<f64> = (0..ROUNDS).map(|k| times[a][k] / times[b][k]).collect();
    let min = r.iter().cloned().fold(f64::INFINITY, f64::min);
    (median(&r), min, r.iter().cloned().fold(0.0, f64::max))
}

/// The gather's inputs on an n x n lattice: the lists, the kernel and the records of every
/// layout (with the dummy record last).
struct Setup {
    csr: Csr,
    kernel: SmoothingKernel,
    r64: Vec<[f64; 8]>,
    r32: Vec<[f32; 8]>,
    rcell: Vec<[f32; 8]>,
    rmixed: Vec<Mixed>,
}

fn setup(side: usize) -> Setup {
    let (x, csr, kernel) = lattice_lists(side);
    let cell32 = kernel.support_radius() as f32;
    let mut rng = SplitMix64::new(7);
    // A state with every term non-zero: a column's pressure, small velocities.
    let state: Vec<[f64; 8]> = x
        .iter()
        .map(|x| {
            let rho = tait_rho(hydrostatic(x[1]));
            let m = RHO0 * kernel.h * kernel.h / (H_RATIO * H_RATIO);
            let p = tait_p(rho);
            let v = [0.03 * rng.symmetric(), 0.03 * rng.symmetric()];
            [x[0], x[1], v[0], v[1], m, m / rho, p / (rho * rho), 0.0]
        })
        .collect();
    // The dummy record at index n, far away (100 m: cells within i16), with nothing to add.
    let far = [100.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let r64: Vec<[f64; 8]> = state.iter().copied().chain([far]).collect();
    let r32: Vec<[f32; 8]> = r64.iter().map(|r| r.map(|c| c as f32)).collect();
    let rcell: Vec<[f32; 8]> = r64
        .iter()
        .map(|r| {
            let (cx, ox) = cell_relative(r[0], cell32 as f64);
            let (cy, oy) = cell_relative(r[1], cell32 as f64);
            let f = r.map(|c| c as f32);
            let cells = pack_cells(cx as i32, cy as i32);
            [ox, oy, f[2], f[3], f[4], f[5], f[6], cells]
        })
        .collect();
    let rmixed: Vec<Mixed> = r64
        .iter()
        .map(|r| Mixed {
            x: [r[0], r[1]],
            f: [2, 3, 4, 5, 6, 7].map(|k| if k < 7 { r[k] as f32 } else { 0.0 }),
        })
        .collect();
    Setup {
        csr,
        kernel,
        r64,
        r32,
        rcell,
        rmixed,
    }
}

/// Gather variant `which` (0-7, in the order of the speed table) once at 316 x 316, untimed:
/// for instruction counts, which do not depend on the machine's load (`valgrind
/// --tool=callgrind ... -- count N`, then `callgrind_annotate --inclusive=yes`: the count of
/// `gather_pass`).
fn count(which: usize) {
    let Setup {
        csr,
        kernel: k,
        r64,
        r32,
        rcell,
        rmixed,
    } = setup(316);
    let n = csr.start.len() - 1;
    let (mut o64, mut o32) = (vec![[0.0f64; 4]; n], vec![[0.0f32; 4]; n]);
    pool(1).install(|| match which {
        0 => gather_pass::<Plain64>(&r64, &csr, &k, &mut o64),
        1 => gather_pass::<Plain32>(&r32, &csr, &k, &mut o32),
        2 => gather_pass::<Plain32Math64>(&r32, &csr, &k, &mut o64),
        3 => gather_pass::<Mixed64x>(&rmixed, &csr, &k, &mut o32),
        4 => gather_pass::<CellRelative32>(&rcell, &csr, &k, &mut o32),
        5 => gather_pass::<Plain64Transposed>(&r64, &csr, &k, &mut o64),
        6 => gather_pass::<Plain32Transposed>(&r32, &csr, &k, &mut o32),
        _ => gather_pass::<CellRelative32Transposed>(&rcell, &csr, &k, &mut o32),
    });
    println!("{n} particles, {} candidates", csr.j.len());
}

fn gather(pools: &[rayon::ThreadPool]) {
    println!(
        "2b. neighbour gather like the pair loop: packed records (x, v, m, V, p/rho^2), quintic, h = 1.2 dx,"
    );
    println!(
        "    the crate's NeighborList (support + 0.1 h skin) on an n x n lattice; pressure gradient, continuity, viscosity;"
    );
    println!(
        "    lane loads: each field of each neighbour loaded alone (as the solver); whole: each record in one or two loads, transposed"
    );
    for side in [316usize, 1000] {
        let Setup {
            csr,
            kernel,
            r64,
            r32,
            rcell,
            rmixed,
        } = setup(side);
        let n = csr.start.len() - 1;
        let labels = [
            "f64, lane loads",
            "f32, lane loads",
            "f32 stored, f64 math",
            "f64 x + f32, lane",
            "f32 cell-rel, lane",
            "f64, whole",
            "f32, whole",
            "f32 cell-rel, whole",
        ];
        // The check: every variant computes the same sums (the state is random; this checks
        // the code, it does not measure accuracy).
        let reference = accelerations::<Plain64>(&r64, &csr, &kernel);
        let results = [
            accelerations::<Plain32>(&r32, &csr, &kernel),
            accelerations::<Plain32Math64>(&r32, &csr, &kernel),
            accelerations::<Mixed64x>(&rmixed, &csr, &kernel),
            accelerations::<CellRelative32>(&rcell, &csr, &kernel),
            accelerations::<Plain64Transposed>(&r64, &csr, &kernel),
            accelerations::<Plain32Transposed>(&r32, &csr, &kernel),
            accelerations::<CellRelative32Transposed>(&rcell, &csr, &kernel),
        ];
        let scale = reference
            .iter()
            .map(|a| a[0].hypot(a[1]))
            .fold(0.0, f64::max);
        let differences: Vec<String> = results
            .iter()
            .map(|r| {
                let d = r
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .fold(0.0, f64::max);
                format!("{:.0e}", d / scale)
            })
            .collect();
        let passes = if n < 500_000 { 10 } else { 1 };
        let neighbours = csr.j.len() as f64 / n as f64;
        for (t, pool) in pools.iter().enumerate() {
            let times = {
                let k = &kernel;
                let mut variants = vec![
                    timed::<Plain64>(pool, passes, &r64, &csr, k),
                    timed::<Plain32>(pool, passes, &r32, &csr, k),
                    timed::<Plain32Math64>(pool, passes, &r32, &csr, k),
                    timed::<Mixed64x>(pool, passes, &rmixed, &csr, k),
                    timed::<CellRelative32>(pool, passes, &rcell, &csr, k),
                    timed::<Plain64Transposed>(pool, passes, &r64, &csr, k),
                    timed::<Plain32Transposed>(pool, passes, &r32, &csr, k),
                    timed::<CellRelative32Transposed>(pool, passes, &rcell, &csr, k),
                ];
                rounds(&mut variants)
            };
            println!(
                "  {side} x {side} = {n:.1e} particles, {neighbours:.1} candidates each, {} thread(s):",
                t + 1
            );
            report(&labels, &times, (n * passes) as f64, &[0.0; 8]);
            let (m, lo, hi) = ratios(&times, 5, 6);
            let (mc, loc, hic) = ratios(&times, 5, 7);
            println!(
                "    whole-record loads, f64 / f32: {m:.2} ({lo:.2}-{hi:.2}); f64 / f32 cell-rel: {mc:.2} ({loc:.2}-{hic:.2})"
            );
        }
        println!(
            "    check, max |a - a_f64| / max |a| of the others in order: {}",
            differences.join(" ")
        );
    }
}

fn main() {
    // `-- accuracy` or `-- speed` runs one part, no argument both; `-- speed 2` (or `-- all 2`)
    // times two threads as well as one; `-- count` runs each gather once, for callgrind.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let part = args.first().cloned().unwrap_or_default();
    let two = args.get(1).is_some_and(|a| a == "2");
    let started = Instant::now();
    if part == "count" {
        count(args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0));
        return;
    }
    if part != "speed" {
        accuracy();
        println!();
    }
    if part == "accuracy" {
        return;
    }
    println!(
        "2. SPEED ({ROUNDS} alternating rounds; medians; f64/this = median over rounds of the round's time ratio)"
    );
    let pools = if two {
        vec![pool(1), pool(2)]
    } else {
        vec![pool(1)]
    };
    streaming(&pools);
    gather(&pools);
    println!();
    println!("total {:.0} s", started.elapsed().as_secs_f64());
}
