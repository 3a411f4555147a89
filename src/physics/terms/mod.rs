//! The terms of the fluid's pair loop, one unit each. A term says what it sums over a
//! particle's neighbours (`PairTerm::add`, four at a time in lanes) and what the sums add to
//! the particle's rates (`PairTerm::finish`); the stepper fuses the terms a case needs into one
//! pass over the neighbours (`FluidPairs`, src/physics/fluid.rs), chosen at compile time like
//! the scheme and the kernel, so that a term a case does not use costs nothing.
//!
//! A new term is a file here: a struct with its parameters, its `PairTerm` impl with the
//! paper's formula above `add`, and its place in a pass's term list (`FluidPairs`). What every
//! pair needs (r_ij, grad W, V_j, v_ij) is computed once in `Pair` and shared.

use crate::base::lanes::{F64x4, Real};
use crate::base::vector::Vector;
use crate::kernel::{Kernel, SmoothingKernel};
use crate::physics::records::FluidRecord;

mod artificial_viscosity;
mod body_force;
mod concentration;
mod continuity;
mod density_diffusion;
mod density_summation;
mod edac;
mod pressure;
mod signal_speed;
mod transport_velocity;
pub mod viscosity;
mod wall_repulsion;

pub use artificial_viscosity::ArtificialViscosity;
pub use body_force::BodyForce;
pub use concentration::ConcentrationGradient;
pub use continuity::Continuity;
pub use density_diffusion::{
    DensityDiffusion, Diffusion, HydrostaticDensityDiffusion, RenormalisedDensityDiffusion,
    renormalised_density_gradients,
};
pub use density_summation::DensitySummation;
pub use edac::EdacPressure;
pub use pressure::PressureGradient;
pub use signal_speed::SignalSpeed;
pub use transport_velocity::TransportVelocity;
pub use viscosity::Viscosity;
pub use wall_repulsion::WallRepulsion;

/// Particle i, whose rates the pass sums.
pub struct Particle<const D: usize> {
    /// Its index among the records.
    pub index: usize,
    pub record: FluidRecord<D>,
    /// v_i in every lane.
    pub v: [F64x4; D],
    pub rho: f64,
}

impl<const D: usize> Particle<D> {
    #[inline(always)]
    pub fn of(index: usize, record: &FluidRecord<D>) -> Self {
        Particle {
            index,
            record: *record,
            v: record.v.map(F64x4::splat),
            rho: record.mass / record.volume,
        }
    }
}

/// Four neighbours j of particle i (lanes past the list's end are at a distance beyond the
/// support, where every kernel factor is exactly 0).
pub struct Pair<'a, const D: usize> {
    /// The neighbours' indices.
    pub j: [usize; 4],
    pub other: [&'a FluidRecord<D>; 4],
    /// r_ij = x_i - x_j (nearest image)
    pub rij: [F64x4; D],
    pub r2: F64x4,
    pub r: F64x4,
    /// grad_i W_ij = r_ij / r dW/dr
    pub grad_w: [F64x4; D],
    /// F_ij = r dW/dr / (r^2 + eta^2)
    pub f_ij: F64x4,
    /// r^2 + eta^2
    pub guarded: F64x4,
    /// V_j = m_j / rho_j
    pub volume: F64x4,
    /// v_ij = v_i - v_j
    pub vij: [F64x4; D],
}

impl<'a, const D: usize> Pair<'a, D> {
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn new<K: Kernel>(
        j: [usize; 4],
        other: [&'a FluidRecord<D>; 4],
        rij: [F64x4; D],
        i: &Particle<D>,
        kernel: &SmoothingKernel,
        shape: &K,
        eta2: F64x4,
    ) -> Self {
        let r2 = dot(&rij, &rij);
        let r = r2.sqrt();
        // One division for 1/r and 1/(r^2 + eta^2).
        let guarded = r2 + eta2;
        let dw_dr_over = kernel.dw_dr_of(shape, r) / (r * guarded);
        let dw_over_r = dw_dr_over * guarded;
        Pair {
            j,
            other,
            rij,
            r2,
            r,
            grad_w: std::array::from_fn(|k| rij[k] * dw_over_r),
            f_ij: dw_dr_over * r2,
            guarded,
            volume: lanes(&other, |o| o.volume),
            vij: std::array::from_fn(|k| i.v[k] - F64x4::from_fn(|l| other[l].v[k])),
        }
    }
}

/// What the terms add up to at particle i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates<const D: usize> {
    /// dv_i/dt
    pub acceleration: Vector<D>,
    /// d rho_i/dt
    pub density_rate: f64,
    /// rho_i = sum_j m_j W_ij (`DensitySummation`).
    pub summed_density: f64,
    /// FPM fell back to the decoupled gradient at i.
    pub fell_back: bool,
    /// max_j |h v_ij . r_ij / (r^2 + eta^2)| (`SignalSpeed`; 0 without it).
    pub pair_speed: f64,
    /// a~_i, the background pressure's push of the transport velocity (`TransportVelocity`).
    pub transport_acceleration: Vector<D>,
    /// grad C_i, what particle shifting moves i down (`ConcentrationGradient`).
    pub concentration_gradient: Vector<D>,
    /// dp_i/dt of EDAC (`EdacPressure`).
    pub pressure_rate: f64,
    /// The mean pressure of i's neighbours, p~_i (`EdacPressure`).
    pub mean_pressure: f64,
    /// G_i, the symmetric gradient of a uniform unit pressure (`EdacPressure`).
    pub unit_pressure_gradient: Vector<D>,
}

impl<const D: usize> Rates<D> {
    pub fn zero() -> Self {
        Rates {
            acceleration: [0.0; D],
            density_rate: 0.0,
            summed_density: 0.0,
            fell_back: false,
            pair_speed: 0.0,
            transport_acceleration: [0.0; D],
            concentration_gradient: [0.0; D],
            pressure_rate: 0.0,
            mean_pressure: 0.0,
            unit_pressure_gradient: [0.0; D],
        }
    }
}

/// One term of the pair loop (see the module header).
pub trait PairTerm<const D: usize> {
    /// What the term sums over the neighbours, in lanes.
    type Sum;
    fn start(&self, i: &Particle<D>) -> Self::Sum;
    fn add(&self, sum: &mut Self::Sum, i: &Particle<D>, pair: &Pair<'_, D>);
    fn finish(&self, sum: Self::Sum, i: &Particle<D>, rates: &mut Rates<D>);
}

/// A term borrowed is the term.
impl<const D: usize, T: PairTerm<D>> PairTerm<D> for &T {
    type Sum = T::Sum;
    #[inline(always)]
    fn start(&self, i: &Particle<D>) -> Self::Sum {
        (*self).start(i)
    }
    #[inline(always)]
    fn add(&self, sum: &mut Self::Sum, i: &Particle<D>, pair: &Pair<'_, D>) {
        (*self).add(sum, i, pair)
    }
    #[inline(always)]
    fn finish(&self, sum: Self::Sum, i: &Particle<D>, rates: &mut Rates<D>) {
        (*self).finish(sum, i, rates)
    }
}

/// Terms side by side are one term: their sums in one pass, finished in order.
macro_rules! fused {
    ($($t:ident $k:tt),+) => {
        impl<const D: usize, $($t: PairTerm<D>),+> PairTerm<D> for ($($t,)+) {
            type Sum = ($($t::Sum,)+);
            #[inline(always)]
            fn start(&self, i: &Particle<D>) -> Self::Sum {
                ($(self.$k.start(i),)+)
            }
            #[inline(always)]
            fn add(&self, sum: &mut Self::Sum, i: &Particle<D>, pair: &Pair<'_, D>) {
                $(self.$k.add(&mut sum.$k, i, pair);)+
            }
            #[inline(always)]
            fn finish(&self, sum: Self::Sum, i: &Particle<D>, rates: &mut Rates<D>) {
                $(self.$k.finish(sum.$k, i, rates);)+
            }
        }
    };
}
fused!(A 0);
fused!(A 0, B 1);
fused!(A 0, B 1, C 2);
fused!(A 0, B 1, C 2, E 3);
fused!(A 0, B 1, C 2, E 3, F 4);
fused!(A 0, B 1, C 2, E 3, F 4, G 5);
fused!(A 0, B 1, C 2, E 3, F 4, G 5, H 6);

/// One value of the four neighbours' records, in lanes.
#[inline(always)]
pub fn lanes<const D: usize>(
    other: &[&FluidRecord<D>; 4],
    field: fn(&FluidRecord<D>) -> f64,
) -> F64x4 {
    F64x4::from_fn(|l| field(other[l]))
}

/// `value` in the lanes whose neighbour is a fluid particle (index below `fluid_records`),
/// 0 in those of wall particles: for the terms that walls take no part in.
#[inline(always)]
pub fn fluid_lanes<const D: usize>(
    pair: &Pair<'_, D>,
    fluid_records: usize,
    value: F64x4,
) -> F64x4 {
    if pair.j.iter().all(|&j| j < fluid_records) {
        value
    } else {
        value * F64x4::from_fn(|l| (pair.j[l] < fluid_records) as u8 as f64)
    }
}

/// a . b, lane-wise, by multiply-adds.
#[inline(always)]
pub fn dot<const D: usize>(a: &[F64x4; D], b: &[F64x4; D]) -> F64x4 {
    let mut s = a[0] * b[0];
    for k in 1..D {
        s = a[k].mul_add(b[k], s);
    }
    s
}
