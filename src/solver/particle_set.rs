//! A flow's set of particles during a run: escaped ones removed, open boundaries' created
//! and removed, the neighbour lists rebuilt and the material stored in cell order, and what a
//! refused step reports of a particle.

use crate::base::error::{Error, Result};
use crate::physics::fluid;

use super::health::{Instability, inside, largest_acceleration};
use super::{Core, FluidStepper};

impl<const D: usize> FluidStepper<D> {
    /// Removes the fluid particles outside `escape` (contract v2 `particles.max_lost`), from
    /// the state and the last good state, counts them in `lost` and rebuilds the lists: no
    /// kernel sum is taken over a removed particle.
    pub(super) fn remove_escaped(&mut self, core: &mut Core<D>, escape: &[(f64, f64); D]) {
        let n = core.particles.n_material;
        let p = &core.particles;
        let gone: Vec<bool> = (0..n).map(|i| !inside(&p.x[i], escape)).collect();
        core.lost
            .extend((0..n).filter(|&i| gone[i]).map(|i| p.id[i]));
        core.lost.sort_unstable();
        self.remove(core, &gone);
    }

    /// Removes the material particles flagged in `gone` from every per-particle array and
    /// rebuilds the lists.
    pub(super) fn remove(&mut self, core: &mut Core<D>, gone: &[bool]) {
        core.particles.remove_material(gone);
        core.previous.remove_material_fields(gone);
        crate::store::fields::retain(&mut self.fell_back, gone);
        crate::store::fields::retain(&mut self.records, gone);
        core.neighbors.set_rows(core.particles.len());
        self.follow_wall_section(core);
        self.rebuild_lists(core);
    }

    /// Moves the store indices of elastic bodies in a flow (among the walls, after the
    /// material) with the wall section, when the material's count has changed.
    pub(super) fn follow_wall_section(&mut self, core: &mut Core<D>) {
        let n = core.particles.n_material;
        if n == self.structure_base {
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
    pub(super) fn fit_scratch_to_particles(&mut self, core: &mut Core<D>) {
        self.follow_wall_section(core);
        let len = core.particles.len();
        self.records.resize(
            len,
            fluid::FluidRecord::fluid([0.0; D], [0.0; D], 0.0, 1.0, 0.0),
        );
        self.fell_back.resize(len, false);
        core.neighbors.set_rows(len);
    }

    /// Open boundaries: the buffer particles' velocities, pressures and densities at the end
    /// of the step in progress (src/boundary/open.rs).
    pub(super) fn set_open_states(&mut self, core: &mut Core<D>) {
        if let Some(open) = self.open.as_mut() {
            let t = core.time + self.step_dt;
            open.set_states(
                &core.case,
                &mut core.particles,
                &core.neighbors,
                &core.kernel,
                &self.eos,
                t,
            );
        }
    }

    /// Open boundaries, after a good step: particles change roles, are created and removed
    /// (src/boundary/open.rs); every per-particle array follows and the lists are rebuilt.
    pub(super) fn exchange_open(&mut self, core: &mut Core<D>) {
        let Some(open) = &mut self.open else {
            return;
        };
        open.commit();
        if !open.exchange(&core.case, &mut core.particles) {
            return;
        }
        // Both buffers hold the new state: the next step starts from it.
        core.particles.copy_rollback_into(&mut core.previous);
        self.fit_scratch_to_particles(core);
        self.rebuild_lists(core);
        // Over the new fluid set, as a restore from this state finds it.
        self.max_acceleration = largest_acceleration(&core.particles);
    }

    /// Rebuilds the neighbour lists from the current positions, counting the build and its time.
    /// With `particles.reorder` the material particles are first stored in cell order, so that
    /// a particle's neighbours are near it in memory however the flow has mixed them. The lists
    /// are sorted by id, so the order of storage changes no sum: the results are the same to
    /// the bit with or without it.
    pub(super) fn rebuild_lists(&mut self, core: &mut Core<D>) {
        let started = std::time::Instant::now();
        if core.case.reorder {
            let n = core.particles.n_material;
            core.neighbors
                .cell_order(&core.particles.x, n, &mut self.cell_order.order);
            self.reorder_material(core);
        }
        core.neighbors.build(&core.particles.x, &core.particles.id);
        core.neighbor_builds += 1;
        core.neighbor_seconds += started.elapsed().as_secs_f64();
    }

    /// Stores the material particles in the order of `cell_order.order` (new particle k is old
    /// particle `order[k]`): every per-particle array, the last good state and the fluid
    /// records. The lists must be rebuilt after it.
    pub(super) fn reorder_material(&mut self, core: &mut Core<D>) {
        let order = &mut self.cell_order;
        if order.is_identity() {
            return;
        }
        core.particles.reorder(order);
        core.previous.reorder_fields(order);
        order.apply(&mut self.fell_back);
        if self.records.len() >= order.order.len() {
            order.apply(&mut self.records);
        }
    }

    /// Stores the material particles in `order` (new particle k is old particle `order[k]`, a
    /// permutation of 0..n_material) and rebuilds the lists: what a flow that has mixed its
    /// particles looks like in memory. The results do not change (see `rebuild_lists`), at
    /// whatever step it is called.
    pub(super) fn store_material_in(&mut self, core: &mut Core<D>, order: &[u32]) -> Result<()> {
        let n = core.particles.n_material;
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
        let mut built_from = core.neighbors.built_from().to_vec();
        self.cell_order.apply(&mut built_from);
        self.reorder_material(core);
        core.neighbors.build(&built_from, &core.particles.id);
        Ok(())
    }

    /// A particle has escaped when it is beyond these bounds, a support radius outside the
    /// non-periodic sides (none on a periodic axis).
    pub(super) fn escape_bounds(&self, core: &Core<D>) -> [(f64, f64); D] {
        let reach = core.kernel.support_radius();
        let domain = &core.case.domain;
        std::array::from_fn(|k| {
            if core.case.is_periodic(k) {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (domain.min[k] - reach, domain.max[k] + reach)
            }
        })
    }

    /// What is wrong with fluid particle i, which `healthy_fluid` or the escape bounds refused.
    pub(super) fn describe_instability(&self, core: &Core<D>, i: usize) -> Instability {
        let p = &core.particles;
        let fail = |quantity, value: String, hint| Instability {
            particle: p.id[i],
            quantity,
            value,
            hint,
        };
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
        let escape = self.escape_bounds(core);
        let axis = (0..D)
            .find(|&k| x[k] < escape[k].0 || x[k] > escape[k].1)
            .unwrap_or(0);
        if core.case.max_lost > 0.0 {
            return fail(
                "position",
                format!(
                    "x = {x:?} left the domain through axis {axis}, and {} of the {} fluid particles have been lost: more than particles.max_lost = {}",
                    core.lost.len() + 1,
                    core.initial_fluid,
                    core.case.max_lost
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
    use super::super::Simulation;
    use super::super::testing::case;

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

    /// Open boundaries create and remove particles after good steps: the material section
    /// holds the fluid, the wall section keeps the walls' particles (one per surface, in
    /// place), and the buffer section the inflow's and outflow's.
    #[test]
    fn the_sections_hold_their_roles_as_particles_come_and_go() {
        use crate::store::particles::{Kind, Section};
        let channel = case("cylinder-20", &["particles.dx=0.01"]);
        let (dt, _) = crate::solver::integrate::chosen_dt(&channel);
        let mut sim = Simulation::<2>::new(&channel).unwrap();
        let walls = sim.particles.walls().len();
        let wall_ids: Vec<usize> = sim.particles.id[sim.particles.walls()].to_vec();
        let material = sim.particles.n_material;
        for _ in 0..20 {
            sim.advance(dt).unwrap();
        }
        assert!(sim.created() > 0, "the inflow fed the channel");
        let p = &sim.particles;
        assert!(p.n_material > material / 2);
        assert_eq!(p.walls().len(), walls);
        assert_eq!(sim.wall_surfaces().unwrap().len(), walls);
        let open = |i: usize| channel.bodies[p.body[i] as usize].open.is_some();
        for i in 0..p.len() {
            match p.section(i) {
                Section::Material => assert_eq!(p.kind[i], Kind::Fluid),
                Section::Wall(w) => {
                    assert!(!open(i));
                    assert_eq!(p.id[i], wall_ids[w], "wall particle {w} moved");
                }
                Section::Buffer => assert!(open(i) && p.kind[i] == Kind::Boundary),
            }
        }
    }
}
