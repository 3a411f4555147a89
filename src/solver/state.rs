//! The evolving state of a simulation in exact f64 form (what a checkpoint stores), and the
//! last good state a refused step goes back to.

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::base::vector::from_slice;
use crate::boundary::open::OpenState;
use crate::store::fields::SavedField;

use super::health::{Instability, largest_acceleration};
use super::structure_step::elastic_rates;
use super::{Core, FluidStepper, FluidWalls, Simulation, Stepper};

/// Every evolving value of a simulation, in exact f64 form: every field of the registry
/// (src/store/fields.rs) for every particle in id order, boundary included, and the time loop's
/// counters: what a checkpoint stores. The rest of a `Simulation` (masses, kinds, boundary
/// rules, grid) is rebuilt from the case.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct EvolvingState {
    pub dim: usize,
    pub fields: Vec<SavedField>,
    /// Fluid: the positions the neighbour lists were last built from (empty for heat).
    pub list_positions: Vec<f64>,
    /// Walls whose particles move: their motion (`WallMotion::state`; empty without).
    pub wall_motion: Vec<f64>,
    pub time: f64,
    pub steps: u64,
    pub residual: f64,
    pub max_density_deviation: f64,
    pub scheme_fallbacks: u64,
    /// Fluid: the current rates' largest pair speed (`Simulation::adaptive_dt`).
    pub pair_speed: f64,
    /// The ids of the particles removed so far (`Simulation::lost`): a state holds `fields`
    /// for the others only.
    pub lost: Vec<usize>,
    /// Open boundaries: the particle set and the counters (src/boundary/open.rs).
    pub open: Option<OpenState>,
}

impl EvolvingState {
    /// The saved values of the field `name` (src/store/particles.rs), if the state has it.
    pub fn field(&self, name: &str) -> Option<&[f64]> {
        self.fields
            .iter()
            .find(|f| f.name == name)
            .map(|f| &f.values[..])
    }

    pub fn field_mut(&mut self, name: &str) -> Option<&mut Vec<f64>> {
        self.fields
            .iter_mut()
            .find(|f| f.name == name)
            .map(|f| &mut f.values)
    }
}

impl<const D: usize> Simulation<D> {
    /// A copy of every evolving value (see `EvolvingState`), in id order.
    pub fn state(&self) -> EvolvingState {
        let core = &self.core;
        let p = &core.particles;
        let (list_positions, wall_motion, pair_speed, open) = match &self.stepper {
            Stepper::Fluid(fluid) => (
                {
                    let built_from = core.neighbors.built_from();
                    p.index_of_id()
                        .iter()
                        .flat_map(|&i| built_from[i])
                        .collect()
                },
                fluid.wall_motion().map(|m| m.state()).unwrap_or_default(),
                fluid.pair_speed,
                fluid.open.as_ref().map(|o| o.state(p)),
            ),
            Stepper::Heat(_) | Stepper::Elastic(_) => (Vec::new(), Vec::new(), 0.0, None),
        };
        EvolvingState {
            dim: D,
            fields: p.saved(),
            list_positions,
            wall_motion,
            time: core.time,
            steps: core.steps,
            residual: core.residual,
            max_density_deviation: core.max_density_deviation,
            scheme_fallbacks: core.scheme_fallbacks,
            pair_speed,
            lost: core.lost.clone(),
            open,
        }
    }

    /// Puts a state taken by `state()` from a simulation of the same case back in place; the
    /// run then continues exactly as the original would have. Refuses a state whose dimension,
    /// particle count or fields do not match this simulation's.
    pub fn restore(&mut self, s: EvolvingState) -> Result<()> {
        let all = self.core.particles.len();
        let mismatch = |what: String| {
            Error::input(format!(
                "the state does not fit this case ({all} particles in {D}D): {what}"
            ))
        };
        if s.dim != D {
            return Err(mismatch(format!("it is {}D", s.dim)));
        }
        let core = &mut self.core;
        match &mut self.stepper {
            Stepper::Fluid(fluid) => fluid.restore_particle_set(core, &s, &mismatch)?,
            // Only a flow opens its boundaries and loses particles.
            Stepper::Heat(_) | Stepper::Elastic(_) => {
                if s.open.is_some() {
                    return Err(mismatch("it has open boundaries".into()));
                }
                if let Some(lost) = s.lost.first() {
                    return Err(mismatch(format!(
                        "it has lost particle {lost}, which is not a fluid particle of the case"
                    )));
                }
            }
        }
        let n = core.particles.len();
        if !(s.list_positions.is_empty() || s.list_positions.len() == n * D) {
            return Err(mismatch(format!(
                "it holds {} list positions",
                s.list_positions.len()
            )));
        }
        if let Stepper::Fluid(fluid) = &mut self.stepper
            && s.open.is_none()
        {
            // The state is in id order: so are the material particles from here on.
            fluid.store_in_id_order(core);
        }
        core.particles.restore_saved(s.fields).map_err(mismatch)?;
        match &mut self.stepper {
            Stepper::Fluid(fluid) => {
                fluid.restore_walls(core, &s.wall_motion, s.time, &mismatch)?
            }
            _ if !s.wall_motion.is_empty() => {
                return Err(mismatch("it has moving walls".into()));
            }
            _ => {}
        }
        core.time = s.time;
        core.steps = s.steps;
        core.residual = s.residual;
        core.max_density_deviation = s.max_density_deviation;
        core.scheme_fallbacks = s.scheme_fallbacks;
        // The stresses and accelerations of the restored positions (and the fluid's restored
        // force): what the step that follows starts from.
        let elastic = match &mut self.stepper {
            Stepper::Fluid(fluid) => {
                fluid.pair_speed = s.pair_speed;
                fluid.restore_rates(core)
            }
            Stepper::Elastic(elastic) => elastic.restored(core),
            Stepper::Heat(_) => Ok(()),
        };
        elastic
            .map_err(|bad| mismatch(format!("its elastic state is not physical: {}", bad.value)))?;
        // The last-good buffers only need the boundary part (never rewritten) to match.
        core.previous = core.particles.rollback_copy();
        if let Stepper::Fluid(fluid) = &mut self.stepper {
            fluid.restore_lists(core, &s.list_positions);
        }
        Ok(())
    }

    /// Swaps the last good state back in after a refused step.
    pub(super) fn restore_previous(&mut self) {
        let core = &mut self.core;
        core.particles.swap_rollback(&mut core.previous);
        if let Stepper::Fluid(fluid) = &mut self.stepper {
            fluid.restore_previous(core);
        }
    }
}

impl<const D: usize> FluidStepper<D> {
    /// A state's particle set: with open boundaries its own replaces the case's; without,
    /// the particles its run lost are removed first.
    fn restore_particle_set(
        &mut self,
        core: &mut Core<D>,
        s: &EvolvingState,
        mismatch: &dyn Fn(String) -> Error,
    ) -> Result<()> {
        if let Some(saved) = &s.open {
            let Some(open) = self.open.as_mut() else {
                return Err(mismatch("it has open boundaries".into()));
            };
            open.restore(saved, &mut core.particles).map_err(mismatch)?;
            core.lost = s.lost.clone();
            self.fit_scratch_to_particles(core);
        } else if self.open.is_some() {
            return Err(mismatch("it has no open boundaries".into()));
        } else if !s.lost.is_empty() {
            let p = &core.particles;
            let mut gone = vec![false; p.n_material];
            let mut index_of = vec![usize::MAX; p.id.iter().max().map_or(0, |m| m + 1)];
            for i in 0..p.n_material {
                index_of[p.id[i]] = i;
            }
            for &lost in &s.lost {
                match index_of.get(lost).copied() {
                    Some(i) if i != usize::MAX && !gone[i] => gone[i] = true,
                    _ => {
                        return Err(mismatch(format!(
                            "it has lost particle {lost}, which is not a fluid particle of the case"
                        )));
                    }
                }
            }
            self.remove(core, &gone);
            core.lost = s.lost.clone();
        }
        Ok(())
    }

    /// Stores the material particles in id order, as a state holds them.
    fn store_in_id_order(&mut self, core: &mut Core<D>) {
        let index = core.particles.index_of_id();
        self.cell_order.order.clear();
        self.cell_order
            .order
            .extend(index[..core.particles.n_material].iter().map(|&i| i as u32));
        self.reorder_material(core);
    }

    /// The walls' motion of a state, and their normals and velocities at its time (their
    /// positions come out as saved).
    fn restore_walls(
        &mut self,
        core: &mut Core<D>,
        wall_motion: &[f64],
        time: f64,
        mismatch: &dyn Fn(String) -> Error,
    ) -> Result<()> {
        match &mut self.walls {
            FluidWalls::Surfaces(walls) if walls.motion.is_some() => {
                let motion = walls.motion.as_mut().expect("matched");
                motion.restore(wall_motion).map_err(mismatch)?;
                walls.set_motion(&core.case, &mut core.particles, time);
            }
            _ if !wall_motion.is_empty() => {
                return Err(mismatch("it has moving walls".into()));
            }
            _ => {}
        }
        Ok(())
    }

    /// The elastic bodies' rates and the largest acceleration at the restored state.
    fn restore_rates(&mut self, core: &mut Core<D>) -> std::result::Result<(), Instability> {
        if !self.structure.is_empty() {
            elastic_rates(&mut self.structure, &mut core.particles, &core.case)?;
        }
        self.max_acceleration = largest_acceleration(&core.particles);
        Ok(())
    }

    /// Lists built from the positions the original run built them from hold the same
    /// candidates, sorted by id: the same sums to the bit. (A state without them rebuilds at
    /// the current positions: the same physics, not always the same bits, since the
    /// candidates beyond the support shift the pair loop's lanes.)
    fn restore_lists(&mut self, core: &mut Core<D>, list_positions: &[f64]) {
        let p = &core.particles;
        let built_from = if list_positions.is_empty() {
            p.x.clone()
        } else {
            // In id order: each to where its particle is stored.
            let mut at = p.x.clone();
            for (&i, x) in p.index_of_id().iter().zip(list_positions.chunks_exact(D)) {
                at[i] = from_slice(x);
            }
            at
        };
        core.neighbors.build(&built_from, &p.id);
    }

    /// After the core swapped the last good state back: the walls' motion, and the
    /// pressures of every particle from its density (the walls' too: the refused step
    /// extrapolated theirs from its bad state).
    fn restore_previous(&mut self, core: &mut Core<D>) {
        if let Some(motion) = self.wall_motion_mut() {
            motion.rollback();
        }
        let p = &mut core.particles;
        let eos = &self.eos;
        p.p.par_iter_mut()
            .zip(&p.rho)
            .for_each(|(p, &rho)| *p = eos.pressure(rho));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::case;
    use super::*;

    /// A run taken up again from its evolving state continues to the bit, and the state
    /// holds every field by name.
    #[test]
    fn a_restored_state_continues_to_the_bit() {
        let couette = case("couette", &["particles.dx=5e-5"]);
        let (dt, _) = crate::solver::integrate::chosen_dt(&couette);
        let mut run = Simulation::<2>::new(&couette).unwrap();
        for _ in 0..3 {
            run.advance(dt).unwrap();
        }
        let saved = run.state();
        assert!(saved.field("x").is_some() && saved.field("velocity").is_some());
        let mut resumed = Simulation::<2>::new(&couette).unwrap();
        resumed.restore(saved).unwrap();
        for _ in 0..2 {
            run.advance(dt).unwrap();
            resumed.advance(dt).unwrap();
        }
        assert_eq!(run.state(), resumed.state());
        assert_eq!((resumed.steps, resumed.time), (run.steps, run.time));
    }
}
