//! A simulation: particles, neighbour lists and the state of the time loop, for one validated
//! case, in D dimensions, and the stepper of its physics.
//!
//! The solver in rooms of one job. A `Simulation` is a `Core` (what every physics has: the
//! case, the particles, the kernel, the neighbour lists, the last good state, the time, the
//! steps and the counters) and one `Stepper`, chosen by the physics when it is built, that
//! owns its physics' own state and steps it:
//!
//! - `HeatStepper` (heat_step.rs): the fixed conduction operator and the ghosts' rules, the
//!   explicit march and the direct steady solve (steady.rs);
//! - `FluidStepper` (fluid_step.rs): the fluid's records and walls (`FluidWalls`: box sides or
//!   walls of any shape), the equation of state, heat in the flow, the remedies, EDAC, open
//!   boundaries, rigid and elastic bodies in the flow (structure_step.rs), and the particle
//!   set it changes (particle_set.rs);
//! - `ElasticStepper` (structure_step.rs): elastic bodies alone, velocity Verlet.
//!
//! Building (build.rs), the state and its rollback (state.rs), a step's health (health.rs)
//! and the time step and schedule (integrate.rs) serve them all.

mod build;
mod fluid_step;
pub mod health;
mod heat_step;
pub mod integrate;
mod particle_set;
pub mod state;
pub mod steady;
mod structure_step;

pub use fluid_step::{FluidStepper, FluidWalls};
pub use heat_step::HeatStepper;
pub use structure_step::ElasticStepper;

use crate::base::error::{Error, Result};
use crate::base::vector::Vector;
use crate::case::Case;
use crate::kernel::SmoothingKernel;
use crate::physics::heat::ConductionOperator;
use crate::setup::fill;
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;
use crate::structure::{ElasticBody, RigidBody};

use health::Instability;

/// The neighbour-list skin of moving particles, as a fraction of h: lists hold pairs within
/// the support plus this, and are rebuilt once a particle has moved half of it.
pub const NEIGHBOR_SKIN: f64 = 0.1;

/// The cfl of an elastic body's sub-steps in a flow, dt_s = cfl h / c_p: the plate rings
/// stably to 0.42 (docs/validation.md §10).
pub const ELASTIC_SUBSTEP_CFL: f64 = 0.3;

/// A simulation: the core every physics shares, and its physics' stepper. It reads as its
/// core (`sim.particles`, `sim.case`, `sim.time`, ...); what only one physics has is reached
/// through its stepper (`heat`, `fluid`) or the accessors below.
pub struct Simulation<const D: usize> {
    core: Core<D>,
    stepper: Stepper<D>,
}

/// What every physics' simulation has.
pub struct Core<const D: usize> {
    pub case: Case,
    pub particles: Particles<D>,
    pub kernel: SmoothingKernel,
    neighbors: NeighborList<D>,
    /// The last good state: the `rollback` fields only (`Particles::rollback_copy`).
    previous: Particles<D>,
    pub time: f64,
    pub steps: u64,
    /// Steady-state residual max|dQ/dt| tau / max|Q| of the last step.
    pub residual: f64,
    /// The largest |rho / rho0 - 1| over fluid particles seen so far.
    pub max_density_deviation: f64,
    /// FPM fallbacks to the decoupled gradient: particles (heat) or particle-steps (fluid).
    pub scheme_fallbacks: u64,
    /// The ids of the fluid particles that left the domain and were removed, in increasing
    /// order, and the fluid particles the run started with.
    pub lost: Vec<usize>,
    pub initial_fluid: usize,
    /// Wall seconds spent testing and rebuilding the neighbour lists (fluid), and the rebuilds.
    pub neighbor_seconds: f64,
    pub neighbor_builds: u64,
}

/// The physics of a simulation, each with the state only it needs.
pub enum Stepper<const D: usize> {
    Heat(HeatStepper),
    Fluid(Box<FluidStepper<D>>),
    Elastic(ElasticStepper<D>),
}

impl<const D: usize> std::ops::Deref for Simulation<D> {
    type Target = Core<D>;

    fn deref(&self) -> &Core<D> {
        &self.core
    }
}

impl<const D: usize> std::ops::DerefMut for Simulation<D> {
    fn deref_mut(&mut self) -> &mut Core<D> {
        &mut self.core
    }
}

impl<const D: usize> Core<D> {
    /// The neighbour lists (and, through them, the cell grid) of the current state.
    pub fn neighbors(&self) -> &NeighborList<D> {
        &self.neighbors
    }

    /// The name of each body, indexed by `Particles::body`: the case's bodies (contract v2), or
    /// `material` and `boundary` for a v1 case.
    pub fn body_names(&self) -> Vec<String> {
        if self.case.bodies.is_empty() {
            vec!["material".to_string(), "boundary".to_string()]
        } else {
            self.case.bodies.iter().map(|b| b.name.clone()).collect()
        }
    }

    /// The steady-state test of `time.steady_tolerance`.
    pub fn is_steady(&self) -> bool {
        self.case
            .time
            .steady_tolerance
            .is_some_and(|tol| self.residual < tol)
    }
}

impl<const D: usize> Simulation<D> {
    /// Advances by `dt`. On an instability the particles are left at the last good state.
    pub fn advance(&mut self, dt: f64) -> std::result::Result<(), Instability> {
        let core = &mut self.core;
        let step = match &mut self.stepper {
            Stepper::Heat(heat) => heat.advance(core, dt),
            Stepper::Fluid(fluid) => fluid.advance(core, dt),
            Stepper::Elastic(elastic) => elastic.advance(core, dt),
        };
        if let Err(bad) = step {
            self.restore_previous();
            return Err(bad);
        }
        self.core.time += dt;
        self.core.steps += 1;
        Ok(())
    }

    /// The stepper of the simulation's physics.
    pub fn stepper(&self) -> &Stepper<D> {
        &self.stepper
    }

    /// The heat stepper, for a heat case.
    pub fn heat(&self) -> Option<&HeatStepper> {
        match &self.stepper {
            Stepper::Heat(heat) => Some(heat),
            _ => None,
        }
    }

    /// The fluid stepper, for a flow.
    pub fn fluid(&self) -> Option<&FluidStepper<D>> {
        match &self.stepper {
            Stepper::Fluid(fluid) => Some(fluid),
            _ => None,
        }
    }

    /// Bytes held by the simulation's arrays: particles, the last good state, neighbour lists
    /// and grid, and the stepper's (rates, packed records, the conduction operator, the
    /// boundary rules, the elastic bodies).
    pub fn memory_bytes(&self) -> usize {
        let core = &self.core;
        let own = match &self.stepper {
            Stepper::Heat(heat) => heat.memory_bytes(),
            Stepper::Fluid(fluid) => fluid.memory_bytes(),
            Stepper::Elastic(elastic) => elastic.memory_bytes(),
        };
        core.particles.memory_bytes()
            + core.previous.memory_bytes()
            + core.neighbors.memory_bytes()
            + own
    }

    /// Heat: the scheme's Laplacian as fixed coefficients, over material rows.
    pub fn conduction(&self) -> Option<&ConductionOperator> {
        self.heat().map(|heat| heat.conduction())
    }

    /// A flow's walls: the v1 box sides' or walls of any shape.
    pub fn fluid_walls(&self) -> Option<&FluidWalls<D>> {
        self.fluid().map(|fluid| fluid.walls())
    }

    /// Walls of any shape (fluid): each wall particle's place behind its surface, by its rank
    /// in the wall section (`Particles::wall`).
    pub fn wall_surfaces(&self) -> Option<&[fill::Surface<D>]> {
        self.fluid()?.surfaces()
    }

    /// Rigid body `b` (src/structure/rigid.rs), if it is one.
    pub fn rigid_body(&self, b: u16) -> Option<&RigidBody<D>> {
        self.fluid()?.rigid_body(b)
    }

    /// The elastic bodies (src/structure/elastic.rs): an elastic case's, or those in a flow.
    pub fn elastic_bodies(&self) -> &[ElasticBody<D>] {
        match &self.stepper {
            Stepper::Heat(_) => &[],
            Stepper::Fluid(fluid) => fluid.elastic_bodies(),
            Stepper::Elastic(elastic) => elastic.bodies(),
        }
    }

    /// The elastic bodies' sub-steps in a flow so far in this process, and the seconds they
    /// took (0 and 0 without).
    pub fn elastic_substeps(&self) -> (u64, f64) {
        self.fluid()
            .map_or((0, 0.0), |fluid| fluid.elastic_substeps())
    }

    /// Fluid with the transport velocity: v~ - v = dt/2 a~ of fluid particle i, the offset
    /// its transport velocity takes at the current state; None without it.
    pub fn transport_offset(&self, i: usize) -> Option<Vector<D>> {
        let fluid = self.fluid()?;
        let a = self.core.particles.transport_acceleration.get(i)?;
        Some(a.map(|a| 0.5 * fluid.step_dt() * a))
    }

    /// The force per unit mass on every fluid particle: `forces.body` and gravity (but for a
    /// Boussinesq fluid's, whose buoyancy takes gravity's place); None but in a flow.
    pub fn body_force(&self) -> Option<&Vector<D>> {
        self.fluid().map(|fluid| fluid.body_force())
    }

    /// The step to take next: a flow's adaptive step with `time.adaptive`
    /// (`FluidStepper::adaptive_dt`), else the case's stable step (`integrate::stable_dt`).
    pub fn adaptive_dt(&self) -> f64 {
        match self.fluid() {
            Some(fluid) => fluid.adaptive_dt(&self.core),
            None => integrate::stable_dt(&self.core.case),
        }
    }

    /// Warnings about the filled bodies: a rigid body whose particles (its mass and inertia)
    /// are not its shape's: their volume (mass over density) more than 1 % off the shape's, or
    /// for a box their centre of mass off its centre, a face on a row of lattice points; an
    /// elastic body whose clamp was to be reflected and is held.
    pub fn warnings(&self) -> Vec<String> {
        let case = &self.core.case;
        let held = self
            .elastic_bodies()
            .iter()
            .filter(|e| {
                case.elastic_clamp == crate::case::elastic::Clamp::Reflected
                    && case.bodies[e.body as usize].clamp.is_some()
                    && !e.reflected()
            })
            .map(|e| {
                format!(
                    "warning: body `{}`: its clamp's face does not mirror the particles (a face halfway between two rows of them does), so the clamp is held, not reflected (particles.elastic_clamp)",
                    case.bodies[e.body as usize].name
                )
            });
        let rigid = self.fluid().map(|fluid| fluid.rigid_bodies());
        let rigid = rigid.into_iter().flatten().filter_map(|r| {
                let body = &case.bodies[r.body as usize];
                let filled = r.mass / body.material.density;
                let shape = body.shape.volume().unwrap_or(filled);
                let off_center = match &body.shape {
                    crate::geometry::Shape::Box { min, max } => (0..D)
                        .map(|k| (r.rest_center[k] - 0.5 * (min[k] + max[k])).abs())
                        .fold(0.0, f64::max),
                    _ => 0.0,
                };
                ((filled / shape - 1.0).abs() > 0.01 || off_center > 1e-6 * case.dx).then(|| {
                    format!(
                        "warning: body `{}`: its particles fill {filled:.4e} of its shape's {shape:.4e}, their centre of mass {off_center:.3e} off the box's centre (its mass, inertia and surface are its particles'): put its faces between lattice points (particles.dx)",
                        body.name
                    )
                })
        });
        held.chain(rigid).collect()
    }

    /// Particles removed past an outflow so far (summary.json `particles.removed`).
    pub fn removed(&self) -> u64 {
        self.fluid().map_or(0, |fluid| fluid.removed())
    }

    /// Particles created at an inflow so far.
    pub fn created(&self) -> u64 {
        self.fluid().map_or(0, |fluid| fluid.created())
    }

    /// Heat: sets the material temperatures to `t` (the ghosts follow their rules) and the
    /// rates dT/dt and the steady residual to their values at that state. Other physics carry
    /// no conduction of their own: only the temperatures are set.
    pub fn set_temperature(&mut self, t: &[f64]) {
        let n = self.core.particles.n_material;
        self.core.particles.temperature[..n].copy_from_slice(t);
        if let Stepper::Heat(heat) = &self.stepper {
            heat.settle(&mut self.core);
        }
    }

    /// Heat: T_g = offset + sign * T_source for every ghost, by its rules: call after setting
    /// material temperatures by hand. Nothing for other physics.
    pub fn refresh_ghosts(&mut self) {
        if let Stepper::Heat(heat) = &self.stepper {
            heat.refresh_ghosts(&mut self.core.particles);
        }
    }

    /// A free-surface flow's `lambda` and `free_surface` fields at the current state
    /// (src/physics/free_surface.rs), for the outputs; nothing for other cases.
    pub fn mark_free_surface(&mut self) {
        let core = &mut self.core;
        if core.particles.lambda.is_empty() {
            return;
        }
        let p = &mut core.particles;
        let n = p.n_material;
        crate::physics::free_surface::lambdas(
            &p.x,
            &p.mass,
            &p.rho,
            &core.neighbors,
            &core.kernel,
            &mut p.lambda[..n],
        );
        for (flag, &lambda) in p.free_surface.iter_mut().zip(&p.lambda) {
            *flag = (lambda < crate::physics::free_surface::THRESHOLD) as u8 as f64;
        }
    }

    /// Stores the material particles in `order` (new particle k is old particle `order[k]`, a
    /// permutation of 0..n_material) and rebuilds the lists: what a flow that has mixed its
    /// particles looks like in memory. The results do not change
    /// (`FluidStepper::rebuild_lists`), at whatever step it is called.
    /// Fluid only: heat particles keep the lattice order their boundary rules and repeated
    /// conduction rows rely on.
    pub fn store_material_in(&mut self, order: &[u32]) -> Result<()> {
        match &mut self.stepper {
            Stepper::Fluid(fluid) => fluid.store_material_in(&mut self.core, order),
            Stepper::Heat(_) | Stepper::Elastic(_) => {
                Err(Error::input("heat particles keep their lattice order"))
            }
        }
    }
}

/// What the rooms' unit tests build their simulations from.
#[cfg(test)]
mod testing {
    use crate::case::{Case, Override};

    /// Bundled case `name` with `sets` applied (`--set` syntax) and no outputs, its
    /// `[analytic]` unbound (the rooms do not run benchmarks).
    pub fn case(name: &str, sets: &[&str]) -> Case {
        let bundled = crate::base::bundled::Bundled::find(name).expect("a bundled case");
        let overrides: Vec<Override> = sets
            .iter()
            .chain(&["output.vtk=false", "output.plots=false"])
            .map(|s| Override::parse(s).unwrap())
            .collect();
        Case::read(bundled.text, name, &overrides).unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::testing::case;
    use super::*;

    /// The physics picks the stepper: heat's with a rule per wall particle, a flow's with
    /// the box sides' walls (v1) or walls of any shape, an elastic case's with its bodies; and
    /// what one physics has is not found in another's.
    #[test]
    fn each_physics_builds_its_own_stepper() {
        let plate = Simulation::<2>::new(&case("heat-plate", &["particles.dx=0.1"])).unwrap();
        let Stepper::Heat(heat) = plate.stepper() else {
            panic!("heat-plate is heat")
        };
        assert_eq!(heat.ghosts().len(), plate.particles.walls().len());
        assert!(plate.fluid_walls().is_none() && plate.elastic_bodies().is_empty());
        assert!(plate.body_force().is_none() && plate.transport_offset(0).is_none());

        let channel = Simulation::<2>::new(&case("poiseuille", &[])).unwrap();
        assert!(
            matches!(channel.fluid_walls(), Some(FluidWalls::Box(w)) if w.len() == channel.particles.walls().len())
        );
        assert!(channel.wall_surfaces().is_none() && channel.conduction().is_none());
        assert!(channel.particles.buffers().is_empty());

        let cavity = Simulation::<2>::new(&case("cavity-100", &["particles.dx=0.05"])).unwrap();
        let surfaces = cavity.wall_surfaces().expect("walls of any shape");
        assert_eq!(surfaces.len(), cavity.particles.walls().len());
        assert_eq!(
            cavity.fluid().unwrap().records().len(),
            cavity.particles.len()
        );

        let beam = Simulation::<2>::new(&case("beam-gravity", &["particles.dx=0.005"])).unwrap();
        assert!(matches!(beam.stepper(), Stepper::Elastic(_)));
        assert_eq!(beam.elastic_bodies().len(), 1);
        assert!(beam.particles.walls().is_empty() && beam.heat().is_none());
        // An elastic case steps at its stable limit: it has no adaptive step.
        assert_eq!(beam.adaptive_dt(), integrate::stable_dt(&beam.case));
    }

    /// A good step advances the time and the count; a refused one leaves both, names the
    /// particle and its quantity, and leaves the state where the step started.
    #[test]
    fn a_refused_step_leaves_the_time_the_count_and_the_state() {
        let plate = case("heat-plate", &["particles.dx=0.1"]);
        let (dt, _) = integrate::chosen_dt(&plate);
        let mut sim = Simulation::<2>::new(&plate).unwrap();
        sim.advance(dt).unwrap();
        assert_eq!((sim.steps, sim.time), (1, dt));
        let bad = 37;
        sim.particles.temperature[bad] = f64::NAN;
        let before = sim.particles.temperature.clone();
        let refused = sim.advance(dt).unwrap_err();
        // The NaN spread to its neighbours within the step: the first of them in store order.
        assert_eq!(refused.quantity, "temperature");
        assert!(refused.particle <= sim.particles.id[bad]);
        assert_eq!((sim.steps, sim.time), (1, dt));
        let after = &sim.particles.temperature;
        assert!(
            before
                .iter()
                .zip(after)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "the state the step started from"
        );
    }

    /// A v1 case of physics "elastic" has no elastic body to step: refused as input.
    #[test]
    fn an_elastic_case_without_bodies_is_refused() {
        let text = crate::base::bundled::Bundled::find("heat-plate")
            .unwrap()
            .text
            .replace("physics = \"heat\"", "physics = \"elastic\"")
            .replace("type = \"dirichlet\"", "type = \"periodic\"")
            .replace(
                "specific_heat = 1.0",
                "specific_heat = 1.0\nyoungs_modulus = 1e6\npoisson_ratio = 0.3",
            );
        let text = text.split("[analytic]").next().unwrap();
        let text = text
            .lines()
            .filter(|l| !l.starts_with("temperature"))
            .collect::<Vec<_>>()
            .join("\n");
        let elastic = Case::parse(&text, "elastic-box", &[]).unwrap();
        let e = Simulation::<2>::new(&elastic).err().expect("refused");
        assert!(
            e.to_string().contains("[[body]] of kind \"elastic\""),
            "{e}"
        );
        assert_eq!(e.exit_code(), 2);
    }
}
