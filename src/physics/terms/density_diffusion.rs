//! Density diffusion, added to the continuity equation against the noise of weakly
//! compressible pressure fields:
//! - Molteni & Colagrossi 2009: d rho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i)
//!   (r_ji . grad_i W_ij) / (r^2 + eta^2) V_j, over every pair;
//! - Fourtakas, Dominguez, Vacondio & Rogers 2019: the same with rho_j - rho_i less its
//!   hydrostatic part rho_ji^H, over fluid-fluid pairs only, so that still water under
//!   gravity stays still (`HydrostaticDensityDiffusion`).

use super::{Pair, PairTerm, Particle, Rates, dot, lanes};
use crate::lanes::{F64x4, Real};
use crate::physics::eos::Eos;
use crate::vector::Vector;

/// Molteni & Colagrossi's term: delta h c0 (`particles.density_diffusion` is delta).
pub struct DensityDiffusion(pub f64);

impl<const D: usize> PairTerm<D> for DensityDiffusion {
    /// sum_j (rho_j - rho_i) V_j F_ij = sum_j (m_j - rho_i V_j) F_ij
    type Sum = F64x4;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> F64x4 {
        F64x4::splat(0.0)
    }

    #[inline(always)]
    fn add(&self, difference: &mut F64x4, i: &Particle<D>, pair: &Pair<'_, D>) {
        let mj = lanes(&pair.other, |o| o.mass);
        *difference =
            (F64x4::splat(-i.rho).mul_add(pair.volume, mj)).mul_add(pair.f_ij, *difference);
    }

    #[inline(always)]
    fn finish(&self, difference: F64x4, _: &Particle<D>, rates: &mut Rates<D>) {
        // r_ji . grad_i W_ij = -r dW/dr, so the sum enters with a minus sign.
        rates.density_rate -= 2.0 * self.0 * difference.sum();
    }
}

/// Fourtakas et al. 2019's term. The hydrostatic density difference of a pair is taken to
/// first order in z_i - z_j at particle i's density, rho_ji^H = rho_i |g| (z_i - z_j) / c_i^2
/// with c_i^2 = dp/drho at rho_i, z the height along -g: exact for the hydrostatic state of
/// either equation of state to O((z_i - z_j)^2). (The paper's form, rho0 ((1 + rho0 |g|
/// (z_i - z_j) / B)^(1/gamma) - 1), is the same linearised at rho0: 6 % short at the bottom of
/// a tank with c0 = 10 sqrt(g H), where (rho / rho0)^6 = 1.06.)
pub struct HydrostaticDensityDiffusion<const D: usize> {
    /// delta h c0
    pub coefficient: f64,
    pub gravity: Vector<D>,
    pub eos: Eos,
    /// n: the records before the walls' are the fluid's.
    pub fluid_records: usize,
}

impl<const D: usize> PairTerm<D> for HydrostaticDensityDiffusion<D> {
    /// sum_j ((rho_j - rho_i) - rho_ji^H) V_j F_ij over fluid j, and rho_i g / c_i^2 in lanes
    type Sum = (F64x4, [F64x4; D]);

    #[inline(always)]
    fn start(&self, i: &Particle<D>) -> Self::Sum {
        let scale = i.rho / self.eos.sound_speed_squared(i.rho);
        (
            F64x4::splat(0.0),
            self.gravity.map(|g| F64x4::splat(g * scale)),
        )
    }

    #[inline(always)]
    fn add(&self, (difference, g_scaled): &mut Self::Sum, i: &Particle<D>, pair: &Pair<'_, D>) {
        let mj = lanes(&pair.other, |o| o.mass);
        // rho_ji^H = rho_i |g| (z_i - z_j) / c_i^2 = -(rho_i g / c_i^2) . r_ij, so
        // ((rho_j - rho_i) - rho_ji^H) V_j = m_j + V_j ((rho_i g / c_i^2) . r_ij - rho_i)
        let excess = pair
            .volume
            .mul_add(dot(g_scaled, &pair.rij) - F64x4::splat(i.rho), mj);
        let n = self.fluid_records;
        let term = if pair.j.iter().all(|&j| j < n) {
            excess * pair.f_ij
        } else {
            // walls take no part
            excess * pair.f_ij * F64x4::from_fn(|l| (pair.j[l] < n) as u8 as f64)
        };
        *difference += term;
    }

    #[inline(always)]
    fn finish(&self, (difference, _): Self::Sum, _: &Particle<D>, rates: &mut Rates<D>) {
        rates.density_rate -= 2.0 * self.coefficient * difference.sum();
    }
}

/// The density diffusion of a case, for the continuity pass (`FluidPairs::density_rates`),
/// which compiles a pass for each.
pub enum Diffusion<const D: usize> {
    None,
    Molteni(DensityDiffusion),
    Fourtakas(HydrostaticDensityDiffusion<D>),
}
