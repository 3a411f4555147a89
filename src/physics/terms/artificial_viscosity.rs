//! Monaghan 1992's artificial viscosity, for flows with shocks and splashes (a dam break):
//! for approaching pairs, v_ij . r_ij < 0,
//!   Pi_ij = -alpha c0 h mu_ij / rho_bar_ij,  mu_ij = v_ij . r_ij / (r^2 + eta^2),
//!   dv_i/dt += - sum_j m_j Pi_ij grad_i W_ij,
//! with rho_bar_ij = (rho_i + rho_j) / 2; 0 for receding pairs. Walls enter at their own
//! velocity. It conserves momentum pair by pair, as the pressure term does.

use super::{Pair, PairTerm, Particle, Rates, dot, lanes};
use crate::lanes::{F64x4, Real};

/// alpha c0 h (`particles.artificial_viscosity` is alpha).
pub struct ArtificialViscosity(pub f64);

impl<const D: usize> PairTerm<D> for ArtificialViscosity {
    /// sum_j m_j min(mu_ij, 0) / rho_bar_ij grad_i W_ij
    type Sum = [F64x4; D];

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> [F64x4; D] {
        [F64x4::splat(0.0); D]
    }

    #[inline(always)]
    fn add(&self, sum: &mut [F64x4; D], i: &Particle<D>, pair: &Pair<'_, D>) {
        let approach = (dot(&pair.vij, &pair.rij) / pair.guarded).min(F64x4::splat(0.0));
        let mj = lanes(&pair.other, |o| o.mass);
        let rho_j = mj / pair.volume;
        // m_j mu_ij / rho_bar_ij = 2 m_j mu_ij / (rho_i + rho_j)
        let factor = F64x4::splat(2.0) * mj * approach / (F64x4::splat(i.rho) + rho_j);
        for k in 0..D {
            sum[k] = factor.mul_add(pair.grad_w[k], sum[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sum: [F64x4; D], _: &Particle<D>, rates: &mut Rates<D>) {
        // - sum_j m_j Pi_ij grad_i W_ij = alpha c0 h sum_j m_j mu_ij / rho_bar_ij grad_i W_ij
        for k in 0..D {
            rates.acceleration[k] += self.0 * sum[k].sum();
        }
    }
}
