//! Entropically damped artificial compressibility (EDAC; Ramachandran & Puri 2019): the
//! pressure has an evolution equation of its own instead of the equation of state,
//!   dp_i/dt = -rho_i c0^2 (div v)_i + nu_e (lap p)_i,   nu_e = alpha h c0 / 8,
//! discretised as the continuity equation times c0^2 (`Continuity`) and Brookshaw's Laplacian,
//!   dp_i/dt = rho_i c0^2 sum_j V_j v_ij . grad_i W_ij + 2 nu_e sum_j V_j (p_i - p_j) F_ij,
//! over every neighbour, walls at their extrapolated pressure. The pressure is then not tied
//! to the particles' kernel sum: a lattice the flow stretches holds no spurious pressure.
//!
//! The same pass sums what the momentum equation needs to take the neighbours' mean pressure
//! out of its pressure gradient (Basa, Quinlan & Lastiwka 2009, as Ramachandran & Puri do):
//! with p - p~_i in place of p at i and its neighbours, the symmetric gradient of Eq. 5 gains
//! p~_i G_i, G_i = sum_j m_j (1/rho_i^2 + 1/rho_j^2) grad_i W_ij, the gradient of a uniform
//! unit pressure, which vanishes on an even arrangement and is the gradient's zeroth-order
//! error on an uneven one. (The mean is of the pressures this pass reads, the step's last good
//! ones, while the gradient takes the step's new ones: they differ by dt dp/dt.)

use super::{Pair, PairTerm, Particle, Rates, dot, lanes};
use crate::base::lanes::{F64x4, Real};

pub struct EdacPressure {
    /// c0^2
    pub sound_speed_squared: f64,
    /// nu_e
    pub damping: f64,
    /// The kernel's support radius: the neighbours of the mean pressure lie within it.
    pub support_radius: f64,
}

/// Particle i's sums.
pub struct EdacSums<const D: usize> {
    /// sum_j V_j v_ij . grad_i W_ij
    divergence: F64x4,
    /// sum_j V_j (p_i - p_j) F_ij
    laplacian: F64x4,
    /// sum_j p_j and the count of the neighbours j within the support
    pressure_sum: F64x4,
    count: F64x4,
    /// sum_j m_j (1/rho_i^2 + 1/rho_j^2) grad_i W_ij
    unit_gradient: [F64x4; D],
}

impl<const D: usize> PairTerm<D> for EdacPressure {
    type Sum = EdacSums<D>;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> EdacSums<D> {
        let z = F64x4::splat(0.0);
        EdacSums {
            divergence: z,
            laplacian: z,
            pressure_sum: z,
            count: z,
            unit_gradient: [z; D],
        }
    }

    #[inline(always)]
    fn add(&self, sums: &mut EdacSums<D>, i: &Particle<D>, pair: &Pair<'_, D>) {
        sums.divergence = pair
            .volume
            .mul_add(dot(&pair.vij, &pair.grad_w), sums.divergence);
        let mass = lanes(&pair.other, |o| o.mass);
        // p_j = (p/rho^2)_j rho_j^2, rho_j = m_j / V_j
        let rho_j = mass / pair.volume;
        let p_j = lanes(&pair.other, |o| o.p_over_rho2) * rho_j * rho_j;
        let p_i = F64x4::splat(i.record.p_over_rho2 * i.rho * i.rho);
        sums.laplacian = (pair.volume * (p_i - p_j)).mul_add(pair.f_ij, sums.laplacian);
        let r = pair.r.to_array();
        let within = F64x4::from_fn(|l| (r[l] < self.support_radius) as u8 as f64);
        sums.pressure_sum = within.mul_add(p_j, sums.pressure_sum);
        sums.count += within;
        let weight = mass * F64x4::splat(1.0 / (i.rho * i.rho)) + pair.volume / rho_j;
        for k in 0..D {
            sums.unit_gradient[k] = weight.mul_add(pair.grad_w[k], sums.unit_gradient[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sums: EdacSums<D>, i: &Particle<D>, rates: &mut Rates<D>) {
        rates.pressure_rate = i.rho * self.sound_speed_squared * sums.divergence.sum()
            + 2.0 * self.damping * sums.laplacian.sum();
        // i itself among them (the lists hold its neighbours only)
        let p_i = i.record.p_over_rho2 * i.rho * i.rho;
        rates.mean_pressure = (sums.pressure_sum.sum() + p_i) / (sums.count.sum() + 1.0);
        rates.unit_pressure_gradient = sums.unit_gradient.map(|g| g.sum());
    }
}
