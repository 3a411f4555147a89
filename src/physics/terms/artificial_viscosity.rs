//! Monaghan 1992's artificial viscosity, for flows with shocks and splashes (a dam break):
//! for approaching pairs, v_ij . r_ij < 0,
//!   Pi_ij = -alpha c0 h mu_ij / rho_bar_ij,  mu_ij = v_ij . r_ij / (r^2 + eta^2),
//!   dv_i/dt += - sum_j m_j Pi_ij grad_i W_ij,
//! with rho_bar_ij = (rho_i + rho_j) / 2; 0 for receding pairs; over fluid pairs only. It
//! conserves momentum pair by pair, as the pressure term does. (With the wall particles in
//! it, at their own velocity, it is a friction of the walls, which is the laminar
//! viscosity's part: on DualSPHysics's dam break it held the front 2.3-2.9 % behind
//! DualSPHysics's, whose single layer of wall particles feels less of it; without, 1.6-1.8 %
//! ahead.)

use super::{Pair, PairTerm, Particle, Rates, dot, fluid_lanes, lanes};
use crate::base::lanes::{F64x4, Real};

/// alpha c0 h (`particles.artificial_viscosity` is alpha), and n: the records before the
/// walls' are the fluid's (walls take no part).
pub struct ArtificialViscosity {
    pub coefficient: f64,
    pub fluid_records: usize,
}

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
        let factor = fluid_lanes(
            pair,
            self.fluid_records,
            F64x4::splat(2.0) * mj * approach / (F64x4::splat(i.rho) + rho_j),
        );
        for k in 0..D {
            sum[k] = factor.mul_add(pair.grad_w[k], sum[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sum: [F64x4; D], _: &Particle<D>, rates: &mut Rates<D>) {
        // - sum_j m_j Pi_ij grad_i W_ij = alpha c0 h sum_j m_j mu_ij / rho_bar_ij grad_i W_ij
        for k in 0..D {
            rates.acceleration[k] += self.coefficient * sum[k].sum();
        }
    }
}
