//! The continuity equation, seed Eq. 4: d rho_i/dt = rho_i sum_j V_j v_ij . grad_i W_ij, walls
//! at their own velocity.

use super::{Pair, PairTerm, Particle, Rates, dot};
use crate::base::lanes::{F64x4, Real};

pub struct Continuity;

impl<const D: usize> PairTerm<D> for Continuity {
    /// sum_j V_j v_ij . grad_i W_ij
    type Sum = F64x4;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> F64x4 {
        F64x4::splat(0.0)
    }

    #[inline(always)]
    fn add(&self, divergence: &mut F64x4, _: &Particle<D>, pair: &Pair<'_, D>) {
        *divergence = pair
            .volume
            .mul_add(dot(&pair.vij, &pair.grad_w), *divergence);
    }

    #[inline(always)]
    fn finish(&self, divergence: F64x4, i: &Particle<D>, rates: &mut Rates<D>) {
        rates.density_rate += i.rho * divergence.sum();
    }
}
