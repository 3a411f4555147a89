//! Density diffusion, added to the continuity equation against the noise of weakly
//! compressible pressure fields:
//! - Molteni & Colagrossi 2009: d rho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i)
//!   (r_ji . grad_i W_ij) / (r^2 + eta^2) V_j, over every pair;
//! - Fourtakas, Dominguez, Vacondio & Rogers 2019: the same with rho_j - rho_i less its
//!   hydrostatic part rho_ji^H, over fluid-fluid pairs only, so that still water under
//!   gravity stays still (`HydrostaticDensityDiffusion`).

use super::{Pair, PairTerm, Particle, Rates, dot, fluid_lanes, lanes};
use crate::base::lanes::{F64x4, Real};
use crate::base::vector::Vector;
use crate::physics::eos::Eos;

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
        // walls take no part
        *difference += fluid_lanes(pair, self.fluid_records, excess * pair.f_ij);
    }

    #[inline(always)]
    fn finish(&self, (difference, _): Self::Sum, _: &Particle<D>, rates: &mut Rates<D>) {
        rates.density_rate -= 2.0 * self.coefficient * difference.sum();
    }
}

/// The density diffusion of a case, for the continuity pass (`FluidPairs::density_rates`),
/// which compiles a pass for each.
pub enum Diffusion<'a, const D: usize> {
    None,
    Molteni(DensityDiffusion),
    Fourtakas(HydrostaticDensityDiffusion<D>),
    Antuono(RenormalisedDensityDiffusion<'a, D>),
}

/// Antuono, Colagrossi, Marrone & Molteni 2010 (delta-SPH): Molteni's 2 (rho_j - rho_i)
/// less (<grad rho>_i + <grad rho>_j) . r_ji, the renormalised gradients
/// <grad rho>_i = sum_j V_j (rho_j - rho_i) L_i^T grad_i W_ij of a pass before
/// (`renormalised_density_gradients`), so that a linear density field (still water) diffuses
/// nothing; over fluid pairs, as the hydrostatic form.
pub struct RenormalisedDensityDiffusion<'a, const D: usize> {
    /// delta h c0
    pub coefficient: f64,
    /// <grad rho> of every fluid particle.
    pub gradients: &'a [Vector<D>],
    /// n: the records before the walls' are the fluid's.
    pub fluid_records: usize,
}

impl<const D: usize> PairTerm<D> for RenormalisedDensityDiffusion<'_, D> {
    /// sum_j (2 (rho_j - rho_i) + (<grad rho>_i + <grad rho>_j) . r_ij) V_j F_ij over fluid j,
    /// and <grad rho>_i in lanes
    type Sum = (F64x4, [F64x4; D]);

    #[inline(always)]
    fn start(&self, i: &Particle<D>) -> Self::Sum {
        let g_i = self.gradients[i.index];
        (F64x4::splat(0.0), g_i.map(F64x4::splat))
    }

    #[inline(always)]
    fn add(&self, (sum, g_i): &mut Self::Sum, i: &Particle<D>, pair: &Pair<'_, D>) {
        let n = self.fluid_records;
        let mj = lanes(&pair.other, |o| o.mass);
        // <grad rho>_i + <grad rho>_j per lane (a wall neighbour takes no part: masked below)
        let both: [F64x4; D] = std::array::from_fn(|k| {
            g_i[k]
                + F64x4::from_fn(|l| {
                    let j = pair.j[l];
                    if j < n { self.gradients[j][k] } else { 0.0 }
                })
        });
        let two = F64x4::splat(2.0);
        let term = (two * F64x4::splat(-i.rho).mul_add(pair.volume, mj)
            + pair.volume * dot(&both, &pair.rij))
            * pair.f_ij;
        *sum += fluid_lanes(pair, n, term);
    }

    #[inline(always)]
    fn finish(&self, (sum, _): Self::Sum, _: &Particle<D>, rates: &mut Rates<D>) {
        rates.density_rate -= self.coefficient * sum.sum();
    }
}

/// <grad rho>_i = sum_j V_j (rho_j - rho_i) L_i^T grad_i W_ij for the first `out.len()`
/// particles (the fluid), L_i = (sum_j V_j (x_j - x_i) (x) grad_i W_ij)^-1 (Bonet & Lok 1999;
/// the plain sum where the matrix is singular), over every neighbour, walls included.
pub fn renormalised_density_gradients<const D: usize>(
    x: &[Vector<D>],
    mass: &[f64],
    rho: &[f64],
    neighbors: &crate::store::neighbors::NeighborList<D>,
    kernel: &crate::kernel::SmoothingKernel,
    out: &mut [Vector<D>],
) {
    use rayon::prelude::*;
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let rho_i = rho[i];
        let (mut m, mut sum) = ([[0.0; D]; D], [0.0; D]);
        neighbors.for_each_neighbor(x, i, |j, rij, r2| {
            if r2 == 0.0 {
                return;
            }
            let r = r2.sqrt();
            let volume = mass[j] / rho[j];
            let dw = kernel.dw_dr(r) / r;
            for a in 0..D {
                let grad_a = rij[a] * dw;
                sum[a] += volume * (rho[j] - rho_i) * grad_a;
                for b in 0..D {
                    // (x_j - x_i)_a grad_b
                    m[a][b] -= volume * rij[a] * rij[b] * dw;
                }
            }
        });
        // grad rho = L^T sum with L = M^-1 (M symmetric here: grad W lies along r_ij)
        *g = match invert(&m) {
            Some(l) => std::array::from_fn(|a| (0..D).map(|b| l[b][a] * sum[b]).sum()),
            None => sum,
        };
    });
}

/// The inverse of a 2x2 or 3x3 matrix; None where it is (nearly) singular.
fn invert<const D: usize>(m: &[[f64; D]; D]) -> Option<[[f64; D]; D]> {
    let mut inv = [[0.0; D]; D];
    let det = if D == 2 {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        inv[0][0] = m[1][1];
        inv[0][1] = -m[0][1];
        inv[1][0] = -m[1][0];
        inv[1][1] = m[0][0];
        det
    } else {
        let c = |r: usize, k: usize| {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
            m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
        };
        for r in 0..3 {
            for k in 0..3 {
                inv[k][r] = c(r, k);
            }
        }
        m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2)
    };
    let scale = m.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if det.abs() <= 1e-12 * scale.powi(D as i32) {
        return None;
    }
    Some(inv.map(|row| row.map(|v| v / det)))
}
