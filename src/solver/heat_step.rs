//! The heat step: explicit Euler on the fixed conduction operator, its ghosts and residual.

use rayon::prelude::*;

use crate::physics::heat::ConductionOperator;

use super::health::{max_of, scaled_residual};
use super::{BoundaryModel, Simulation};

impl<const D: usize> Simulation<D> {
    /// One explicit Euler step of Eq. 3 (a pseudo-time march to the steady state).
    pub(super) fn advance_heat(&mut self, dt: f64) {
        let p = &mut self.particles;
        self.conduction
            .temperature_rate(&p.temperature, &p.rho, &mut p.temperature_rate);
        let n = p.n_material;
        // The other rollback fields do not change in a heat step: both buffers hold them.
        p.swap_rollback(&mut self.previous);
        let (old, rate) = (&self.previous.temperature, &p.temperature_rate);
        p.temperature[..n]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, t)| *t = old[i] + dt * rate[i]);
        self.refresh_ghosts();
        self.residual = self.heat_residual();
    }

    /// Residual max|dT/dt| tau / max|T|, tau = L^2 / alpha (docs/case-format.md,
    /// time.steady_tolerance; alpha the least diffusive material's, the slowest), from the last
    /// computed rates and the current temperatures.
    pub(super) fn heat_residual(&self) -> f64 {
        let n = self.particles.n_material;
        let tau = self.case.smallest_extent().powi(2) / self.case.diffusivity_range().0;
        let max_rate = max_of(&self.particles.temperature_rate[..n], |r| r.abs());
        let max_t = max_of(&self.particles.temperature[..n], |t| t.abs());
        scaled_residual(max_rate * tau, max_t)
    }

    /// Heat: the scheme's Laplacian as fixed coefficients, over material rows.
    pub fn conduction(&self) -> &ConductionOperator {
        &self.conduction
    }

    /// Heat: sets the material temperatures to `t` (the ghosts follow their rules) and the
    /// rates dT/dt and the steady residual to their values at that state.
    pub fn set_temperature(&mut self, t: &[f64]) {
        let n = self.particles.n_material;
        self.particles.temperature[..n].copy_from_slice(t);
        self.refresh_ghosts();
        let p = &mut self.particles;
        self.conduction
            .temperature_rate(&p.temperature, &p.rho, &mut p.temperature_rate);
        self.residual = self.heat_residual();
    }

    /// T_g = offset + sign * T_source for every mirrored ghost: call after setting material
    /// temperatures by hand.
    pub fn refresh_ghosts(&mut self) {
        let BoundaryModel::Ghosts(rules) = &self.boundary else {
            return;
        };
        let n = self.particles.n_material;
        let (material, ghost_t) = self.particles.temperature.split_at_mut(n);
        for (g, t) in ghost_t.iter_mut().enumerate() {
            *t = rules.temperature(g, material);
        }
    }

    /// The first material particle whose temperature is not finite (heat).
    pub(super) fn first_bad_temperature(&self) -> Option<usize> {
        let n = self.particles.n_material;
        let t = &self.particles.temperature;
        // In blocks, so that the parallel search (deterministic: the first in index order)
        // costs little per particle.
        const BLOCK: usize = 4096;
        (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .find_map_first(|b| (b * BLOCK..n.min((b + 1) * BLOCK)).find(|&i| !t[i].is_finite()))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::case;
    use super::*;

    /// A plate at its walls' temperature everywhere is steady: the step leaves it to the bit
    /// and its residual is 0.
    #[test]
    fn a_uniform_plate_at_its_walls_temperature_stays_so() {
        let sets = [
            "particles.dx=0.1",
            "material.initial_temperature=0.5",
            "boundary.bottom.temperature=0.5",
            "boundary.top.temperature=0.5",
            "boundary.left.temperature=0.5",
            "boundary.right.temperature=0.5",
        ];
        let plate = case("heat-plate", &sets);
        let (dt, _) = crate::solver::integrate::chosen_dt(&plate);
        let mut sim = Simulation::<2>::new(&plate).unwrap();
        sim.advance(dt).unwrap();
        assert!(sim.particles.temperature.iter().all(|&t| t == 0.5));
        assert_eq!(sim.residual, 0.0);
        assert!(sim.is_steady());
    }
}
