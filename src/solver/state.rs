//! The evolving state of a simulation in exact f64 form (what a checkpoint stores), and the
//! last good state a refused step goes back to.

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::base::vector::from_slice;
use crate::boundary::open::OpenState;
use crate::boundary::wall::SurfaceWalls;
use crate::case::Physics;
use crate::store::fields::SavedField;

use super::{BoundaryModel, Simulation};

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
        let p = &self.particles;
        let list_positions = match self.case.physics {
            Physics::Heat | Physics::Elastic => Vec::new(),
            Physics::Fluid => {
                let built_from = self.neighbors.built_from();
                p.index_of_id()
                    .iter()
                    .flat_map(|&i| built_from[i])
                    .collect()
            }
        };
        let wall_motion = match &self.boundary {
            BoundaryModel::Surfaces(SurfaceWalls {
                motion: Some(m), ..
            }) => m.state(),
            _ => Vec::new(),
        };
        EvolvingState {
            dim: D,
            fields: p.saved(),
            list_positions,
            wall_motion,
            time: self.time,
            steps: self.steps,
            residual: self.residual,
            max_density_deviation: self.max_density_deviation,
            scheme_fallbacks: self.scheme_fallbacks,
            pair_speed: self.pair_speed,
            lost: self.lost.clone(),
            open: self.open.as_ref().map(|o| o.state(p)),
        }
    }

    /// Puts a state taken by `state()` from a simulation of the same case back in place; the
    /// run then continues exactly as the original would have. Refuses a state whose dimension,
    /// particle count or fields do not match this simulation's.
    pub fn restore(&mut self, s: EvolvingState) -> Result<()> {
        let all = self.particles.len();
        let mismatch = |what: String| {
            Error::input(format!(
                "the state does not fit this case ({all} particles in {D}D): {what}"
            ))
        };
        if s.dim != D {
            return Err(mismatch(format!("it is {}D", s.dim)));
        }
        if let Some(saved) = &s.open {
            // Open boundaries: the state's particle set replaces the case's.
            let Some(open) = self.open.as_mut() else {
                return Err(mismatch("it has open boundaries".into()));
            };
            open.restore(saved, &mut self.particles).map_err(mismatch)?;
            self.lost = s.lost.clone();
            self.fit_scratch_to_particles();
        } else if self.open.is_some() {
            return Err(mismatch("it has no open boundaries".into()));
        } else if !s.lost.is_empty() {
            // The particles the state's run lost are removed first.
            let p = &self.particles;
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
            self.remove(&gone);
            self.lost = s.lost.clone();
        }
        let n = self.particles.len();
        if !(s.list_positions.is_empty() || s.list_positions.len() == n * D) {
            return Err(mismatch(format!(
                "it holds {} list positions",
                s.list_positions.len()
            )));
        }
        // The state is in id order: so are the material particles from here on.
        let index = self.particles.index_of_id();
        if s.open.is_none() {
            self.cell_order.order.clear();
            self.cell_order
                .order
                .extend(index[..self.particles.n_material].iter().map(|&i| i as u32));
            self.reorder_material();
        }
        self.particles.restore_saved(s.fields).map_err(mismatch)?;
        match &mut self.boundary {
            BoundaryModel::Surfaces(walls) if walls.motion.is_some() => {
                let motion = walls.motion.as_mut().expect("matched");
                motion.restore(&s.wall_motion).map_err(mismatch)?;
                // The walls' normals and velocities at the restored time (their positions
                // come out as saved).
                walls.set_motion(&self.case, &mut self.particles, s.time);
            }
            _ if !s.wall_motion.is_empty() => {
                return Err(mismatch("it has moving walls".into()));
            }
            _ => {}
        }
        self.time = s.time;
        self.steps = s.steps;
        self.residual = s.residual;
        self.max_density_deviation = s.max_density_deviation;
        self.scheme_fallbacks = s.scheme_fallbacks;
        self.pair_speed = s.pair_speed;
        if !self.structure.is_empty() {
            // The stresses and accelerations of the restored positions (and the fluid's
            // restored force): what the step that follows starts from.
            self.compute_elastic_rates().map_err(|bad| {
                mismatch(format!("its elastic state is not physical: {}", bad.value))
            })?;
        }
        self.max_acceleration = self.largest_acceleration();
        let p = &self.particles;
        // The last-good buffers only need the boundary part (never rewritten) to match.
        self.previous = p.rollback_copy();
        // Lists built from the positions the original run built them from hold the same
        // candidates, sorted by id: the same sums to the bit. (A state without them rebuilds
        // at the current positions: the same physics, not always the same bits, since the
        // candidates beyond the support shift the pair loop's lanes.)
        if self.case.physics == Physics::Fluid {
            let built_from = if s.list_positions.is_empty() {
                p.x.clone()
            } else {
                // In id order: each to where its particle is stored.
                let mut at = p.x.clone();
                for (&i, x) in p.index_of_id().iter().zip(s.list_positions.chunks_exact(D)) {
                    at[i] = from_slice(x);
                }
                at
            };
            self.neighbors.build(&built_from, &p.id);
        }
        Ok(())
    }

    /// Swaps the last good state back in after a refused step.
    pub(super) fn restore_previous(&mut self) {
        self.particles.swap_rollback(&mut self.previous);
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary
            && let Some(motion) = &mut walls.motion
        {
            motion.rollback();
        }
        if self.case.physics == Physics::Fluid {
            // The walls' too: the refused step extrapolated theirs from its bad state.
            let p = &mut self.particles;
            let eos = &self.eos;
            p.p.par_iter_mut()
                .zip(&p.rho)
                .for_each(|(p, &rho)| *p = eos.pressure(rho));
        }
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
