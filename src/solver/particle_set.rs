//! The set of particles during a run: escaped ones removed, open boundaries' created and
//! removed, the neighbour lists rebuilt and the material stored in cell order, and what a
//! refused step reports of a particle.

use crate::base::error::{Error, Result};
use crate::case::Physics;
use crate::physics::fluid;

use super::Simulation;
use super::health::{Instability, inside};

impl<const D: usize> Simulation<D> {
    /// Removes the fluid particles outside `escape` (contract v2 `particles.max_lost`), from
    /// the state and the last good state, counts them in `lost` and rebuilds the lists: no
    /// kernel sum is taken over a removed particle.
    pub(super) fn remove_escaped(&mut self, escape: &[(f64, f64); D]) {
        let n = self.particles.n_material;
        let p = &self.particles;
        let gone: Vec<bool> = (0..n).map(|i| !inside(&p.x[i], escape)).collect();
        self.lost
            .extend((0..n).filter(|&i| gone[i]).map(|i| p.id[i]));
        self.lost.sort_unstable();
        self.remove(&gone);
    }

    /// Removes the material particles flagged in `gone` from every per-particle array and
    /// rebuilds the lists.
    pub(super) fn remove(&mut self, gone: &[bool]) {
        self.particles.remove_material(gone);
        self.previous.remove_material_fields(gone);
        crate::store::fields::retain(&mut self.fell_back, gone);
        crate::store::fields::retain(&mut self.records, gone);
        self.neighbors.set_rows(self.particles.len());
        self.follow_wall_section();
        self.rebuild_lists();
    }

    /// Moves the store indices of elastic bodies in a flow (among the walls, after the
    /// material) with the wall section, when the material's count has changed.
    pub(super) fn follow_wall_section(&mut self) {
        let n = self.particles.n_material;
        if n == self.structure_base || self.case.physics != Physics::Fluid {
            return;
        }
        for body in &mut self.structure {
            for i in &mut body.index {
                *i = *i + n - self.structure_base;
            }
        }
        self.structure_base = n;
    }

    /// The records, the fallback flags and the lists' rows sized for the particles there are
    /// now (after open boundaries created or removed some).
    pub(super) fn fit_scratch_to_particles(&mut self) {
        self.follow_wall_section();
        let len = self.particles.len();
        self.records.resize(
            len,
            fluid::FluidRecord::fluid([0.0; D], [0.0; D], 0.0, 1.0, 0.0),
        );
        self.fell_back.resize(len, false);
        self.neighbors.set_rows(len);
    }

    /// Open boundaries: the buffer particles' velocities, pressures and densities at the end
    /// of the step in progress (src/boundary/open.rs).
    pub(super) fn set_open_states(&mut self) {
        if let Some(open) = self.open.as_mut() {
            let t = self.time + self.step_dt;
            open.set_states(
                &self.case,
                &mut self.particles,
                &self.neighbors,
                &self.kernel,
                &self.eos,
                t,
            );
        }
    }

    /// Open boundaries, after a good step: particles change roles, are created and removed
    /// (src/boundary/open.rs); every per-particle array follows and the lists are rebuilt.
    pub(super) fn exchange_open(&mut self) {
        let Some(open) = &mut self.open else {
            return;
        };
        open.commit();
        if !open.exchange(&self.case, &mut self.particles) {
            return;
        }
        // Both buffers hold the new state: the next step starts from it.
        self.particles.copy_rollback_into(&mut self.previous);
        self.fit_scratch_to_particles();
        self.rebuild_lists();
        // Over the new fluid set, as a restore from this state finds it.
        self.max_acceleration = self.largest_acceleration();
    }

    /// Rebuilds the neighbour lists from the current positions, counting the build and its time.
    /// With `particles.reorder` the material particles are first stored in cell order, so that
    /// a particle's neighbours are near it in memory however the flow has mixed them. The lists
    /// are sorted by id, so the order of storage changes no sum: the results are the same to
    /// the bit with or without it.
    pub(super) fn rebuild_lists(&mut self) {
        let started = std::time::Instant::now();
        if self.case.reorder {
            let n = self.particles.n_material;
            self.neighbors
                .cell_order(&self.particles.x, n, &mut self.cell_order.order);
            self.reorder_material();
        }
        self.neighbors.build(&self.particles.x, &self.particles.id);
        self.neighbor_builds += 1;
        self.neighbor_seconds += started.elapsed().as_secs_f64();
    }

    /// Stores the material particles in the order of `cell_order.order` (new particle k is old
    /// particle `order[k]`): every per-particle array, the last good state and the fluid
    /// records. The lists must be rebuilt after it.
    pub(super) fn reorder_material(&mut self) {
        let order = &mut self.cell_order;
        if order.is_identity() {
            return;
        }
        self.particles.reorder(order);
        self.previous.reorder_fields(order);
        order.apply(&mut self.fell_back);
        if self.records.len() >= order.order.len() {
            order.apply(&mut self.records);
        }
    }

    /// Stores the material particles in `order` (new particle k is old particle `order[k]`, a
    /// permutation of 0..n_material) and rebuilds the lists: what a flow that has mixed its
    /// particles looks like in memory. The results do not change (see `rebuild_lists`), at
    /// whatever step it is called.
    /// Fluid only: heat particles keep the lattice order their boundary rules and repeated
    /// conduction rows rely on.
    pub fn store_material_in(&mut self, order: &[u32]) -> Result<()> {
        if self.case.physics != Physics::Fluid {
            return Err(Error::input("heat particles keep their lattice order"));
        }
        let n = self.particles.n_material;
        let mut seen = vec![false; n];
        let permutation = order.len() == n
            && order
                .iter()
                .all(|&k| (k as usize) < n && !std::mem::replace(&mut seen[k as usize], true));
        if !permutation {
            return Err(Error::input(format!(
                "an order of the {n} material particles must hold each of 0..{n} once"
            )));
        }
        self.cell_order.order.clear();
        self.cell_order.order.extend_from_slice(order);
        // The lists are built again from the positions they were built from, in the new
        // order: the same candidates, so the same bits, at any point of a run.
        let mut built_from = self.neighbors.built_from().to_vec();
        self.cell_order.apply(&mut built_from);
        self.reorder_material();
        self.neighbors.build(&built_from, &self.particles.id);
        Ok(())
    }

    /// A particle has escaped when it is beyond these bounds, a support radius outside the
    /// non-periodic sides (none on a periodic axis).
    pub(super) fn escape_bounds(&self) -> [(f64, f64); D] {
        let reach = self.kernel.support_radius();
        let domain = &self.case.domain;
        std::array::from_fn(|k| {
            if self.case.is_periodic(k) {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (domain.min[k] - reach, domain.max[k] + reach)
            }
        })
    }

    /// What is wrong with particle i, which `healthy_fluid` or `first_bad_temperature` refused.
    pub(super) fn describe_instability(&self, i: usize) -> Instability {
        let p = &self.particles;
        let fail = |quantity, value: String, hint| Instability {
            particle: p.id[i],
            quantity,
            value,
            hint,
        };
        if self.case.physics == Physics::Heat {
            return fail(
                "temperature",
                format!("{}", p.temperature[i]),
                "reduce time.dt or time.cfl (the explicit step limit is 0.1 rho c h^2 / k)",
            );
        }
        let (x, v) = (&p.x[i], &p.v[i]);
        let ratio = p.rho[i] / self.eos.rho0;
        if x.iter().chain(v).any(|c| !c.is_finite()) {
            return fail(
                "position/velocity",
                format!("x = {x:?}, v = {v:?}"),
                "reduce time.dt or time.cfl, or raise material.sound_speed",
            );
        }
        if !(0.5..=2.0).contains(&ratio) {
            return fail(
                "density",
                format!("rho/rho0 = {ratio}"),
                "raise material.sound_speed (about 10x the largest speed) or refine particles.dx",
            );
        }
        let escape = self.escape_bounds();
        let axis = (0..D)
            .find(|&k| x[k] < escape[k].0 || x[k] > escape[k].1)
            .unwrap_or(0);
        if self.case.max_lost > 0.0 {
            return fail(
                "position",
                format!(
                    "x = {x:?} left the domain through axis {axis}, and {} of the {} fluid particles have been lost: more than particles.max_lost = {}",
                    self.lost.len() + 1,
                    self.initial_fluid,
                    self.case.max_lost
                ),
                "raise particles.max_lost, enlarge the domain, or check the wall boundaries",
            );
        }
        fail(
            "position",
            format!("x = {x:?} left the domain through axis {axis}"),
            "reduce time.dt or time.cfl, or check the wall boundaries",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::case;
    use super::*;

    /// The material stored in another order is the same particle set (the state goes by id)
    /// and steps to the same bits.
    #[test]
    fn another_storage_order_is_the_same_state_and_the_same_step() {
        let couette = case("couette", &["particles.dx=5e-5"]);
        let (dt, _) = crate::solver::integrate::chosen_dt(&couette);
        let mut lattice_order = Simulation::<2>::new(&couette).unwrap();
        let mut reversed = Simulation::<2>::new(&couette).unwrap();
        let n = reversed.particles.n_material as u32;
        let order: Vec<u32> = (0..n).rev().collect();
        reversed.store_material_in(&order).unwrap();
        assert_eq!(
            reversed.particles.x[0],
            lattice_order.particles.x[n as usize - 1]
        );
        assert_eq!(reversed.state(), lattice_order.state());
        for _ in 0..2 {
            lattice_order.advance(dt).unwrap();
            reversed.advance(dt).unwrap();
        }
        assert_eq!(reversed.state(), lattice_order.state());
    }
}
