//! The pressure gradient of seed Eq. 5 in its symmetric form, which conserves momentum exactly:
//! dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij.

use super::{Pair, PairTerm, Particle, Rates, lanes};
use crate::base::lanes::{F64x4, Real};

pub struct PressureGradient;

impl<const D: usize> PairTerm<D> for PressureGradient {
    /// sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
    type Sum = [F64x4; D];

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> [F64x4; D] {
        [F64x4::splat(0.0); D]
    }

    #[inline(always)]
    fn add(&self, pressure: &mut [F64x4; D], i: &Particle<D>, pair: &Pair<'_, D>) {
        let factor = lanes(&pair.other, |o| o.mass)
            * (F64x4::splat(i.record.p_over_rho2) + lanes(&pair.other, |o| o.p_over_rho2));
        for k in 0..D {
            pressure[k] = factor.mul_add(pair.grad_w[k], pressure[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, pressure: [F64x4; D], _: &Particle<D>, rates: &mut Rates<D>) {
        for k in 0..D {
            rates.acceleration[k] -= pressure[k].sum();
        }
    }
}
