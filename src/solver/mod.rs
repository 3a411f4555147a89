//! A simulation: particles, boundary, neighbour lists and the state of the time loop, for one
//! validated case, in D dimensions.
//!
//! The solver in rooms of one job: building (build.rs), the state and its rollback
//! (state.rs), the heat, fluid and structure steps (heat_step.rs, fluid_step.rs,
//! structure_step.rs), the particle set (particle_set.rs), a step's health (health.rs), the
//! time step and schedule (integrate.rs) and the steady solve (steady.rs).

mod build;
mod fluid_step;
pub mod health;
mod heat_step;
pub mod integrate;
mod particle_set;
pub mod state;
pub mod steady;
mod structure_step;

use crate::base::permutation::Permutation;
use crate::base::vector::Vector;
use crate::boundary::open::OpenBoundaries;
use crate::boundary::wall::SurfaceWalls;
use crate::case::{Case, Physics};
use crate::kernel::SmoothingKernel;
use crate::physics::eos::Eos;
use crate::physics::fluid;
use crate::physics::heat::ConductionOperator;
use crate::physics::thermal::ThermalFlow;
use crate::setup::box_walls::{GhostRules, WallParticle};
use crate::setup::fill::{self};
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;
use crate::structure::ElasticBody;

use health::Instability;
use integrate::FluidStep;

/// The neighbour-list skin of moving particles, as a fraction of h: lists hold pairs within
/// the support plus this, and are rebuilt once a particle has moved half of it.
pub const NEIGHBOR_SKIN: f64 = 0.1;

/// The cfl of an elastic body's sub-steps in a flow, dt_s = cfl h / c_p: the plate rings
/// stably to 0.42 (docs/validation.md §10).
pub const ELASTIC_SUBSTEP_CFL: f64 = 0.3;

/// The particles outside the domain and how they get their values.
#[derive(Debug, Clone)]
pub enum BoundaryModel<const D: usize> {
    /// Heat: one temperature rule per boundary particle (mirrored ghosts of the box sides, or
    /// the mirror points of walls of any shape).
    Ghosts(GhostRules),
    /// Fluid, v1: wall particles behind the box's sides (Morris 1997), one per boundary particle.
    Walls(Vec<WallParticle<D>>),
    /// Fluid, v2: wall particles of wall bodies of any shape (Adami, Hu & Adams 2012).
    Surfaces(SurfaceWalls<D>),
}

pub struct Simulation<const D: usize> {
    pub case: Case,
    /// Fluid: the step `time.integrator` resolved to (`integrate::fluid_step`).
    pub fluid_step: FluidStep,
    pub particles: Particles<D>,
    pub kernel: SmoothingKernel,
    neighbors: NeighborList<D>,
    boundary: BoundaryModel<D>,
    eos: Eos,
    body_force: Vector<D>,
    /// Heat: the scheme's Laplacian as fixed coefficients (particles do not move).
    conduction: ConductionOperator,
    /// Fluid that carries a temperature (src/physics/thermal.rs).
    thermal: Option<ThermalFlow<D>>,
    /// Fluid: the packed per-particle records the pair loop reads.
    records: Vec<fluid::FluidRecord<D>>,
    /// Fluid: what the viscous term reads of each wall particle besides its record.
    wall_records: Vec<fluid::WallRecord<D>>,
    /// Fluid: which particles' FPM matrix fell back in the last evaluation.
    fell_back: Vec<bool>,
    /// Fluid with delta-SPH's diffusion: the renormalised density gradients of the step.
    density_gradients: Vec<Vector<D>>,
    /// Fluid with a disorder remedy: the transport velocity's v~ - v over the step in
    /// progress, or shifting's concentration gradients at the end of the step.
    remedy: Vec<Vector<D>>,
    /// Fluid with EDAC: the pressure pass's rates of the step (`fluid::PressureRates`).
    pressure_rates: Vec<fluid::PressureRates<D>>,
    /// Fluid: the cell order of the material particles and its scratch (`rebuild_lists`).
    cell_order: Permutation,
    /// FPM fallbacks to the decoupled gradient: particles (heat) or particle-steps (fluid).
    pub scheme_fallbacks: u64,
    /// The last good state: the `rollback` fields only (`Particles::rollback_copy`).
    previous: Particles<D>,
    pub time: f64,
    /// The step in progress (the rates of its second kick are those at time + step_dt).
    step_dt: f64,
    pub steps: u64,
    /// Steady-state residual max|dQ/dt| tau / max|Q| of the last step.
    pub residual: f64,
    /// The largest |rho / rho0 - 1| over fluid particles seen so far.
    pub max_density_deviation: f64,
    /// Fluid: max_ij |h v_ij . r_ij / (r^2 + eta^2)| and max_i |dv_i/dt| of the current
    /// rates, for the adaptive step (`adaptive_dt`; the pair speed only with time.adaptive).
    pair_speed: f64,
    max_acceleration: f64,
    /// The ids of the fluid particles that left the domain and were removed, in increasing
    /// order, and the fluid particles the run started with.
    pub lost: Vec<usize>,
    pub initial_fluid: usize,
    /// Inflow and outflow buffers (src/boundary/open.rs), if the case has any.
    open: Option<OpenBoundaries<D>>,
    /// Elastic bodies (src/structure/elastic.rs), one per body of kind elastic.
    pub structure: Vec<ElasticBody<D>>,
    /// The elastic bodies' sub-steps in a flow so far in this process
    /// (`advance_structure_in_flow`), and the seconds they took.
    pub structure_substeps: u64,
    pub structure_seconds: f64,
    /// The material particles' count the elastic bodies' store indices are for: in a flow
    /// they lie among the walls, which move down or up when fluid particles are removed or
    /// created (`follow_wall_section`).
    structure_base: usize,
    /// Wall seconds spent testing and rebuilding the neighbour lists (fluid), and the rebuilds.
    pub neighbor_seconds: f64,
    pub neighbor_builds: u64,
}

impl<const D: usize> Simulation<D> {
    /// Bytes held by the simulation's arrays: particles, the last good state, rates, packed
    /// records, neighbour lists and grid, the conduction operator and the boundary rules.
    pub fn memory_bytes(&self) -> usize {
        let boundary = match &self.boundary {
            BoundaryModel::Ghosts(g) => g.memory_bytes(),
            BoundaryModel::Walls(w) => w.capacity() * std::mem::size_of::<WallParticle<D>>(),
            BoundaryModel::Surfaces(w) => {
                w.surface.capacity() * std::mem::size_of::<fill::Surface<D>>()
                    + (w.acceleration.capacity()
                        + w.surface_velocity.capacity()
                        + w.fluid_velocity.capacity())
                        * 8
                        * D
                    + w.slip.capacity()
            }
        };
        self.particles.memory_bytes()
            + self.previous.memory_bytes()
            + self.records.capacity() * std::mem::size_of::<fluid::FluidRecord<D>>()
            + self.wall_records.capacity() * std::mem::size_of::<fluid::WallRecord<D>>()
            + self.fell_back.capacity()
            + self.neighbors.memory_bytes()
            + self.conduction.memory_bytes()
            + self
                .structure
                .iter()
                .map(|b| b.memory_bytes())
                .sum::<usize>()
            + boundary
    }

    pub fn boundary(&self) -> &BoundaryModel<D> {
        &self.boundary
    }

    /// The neighbour lists (and, through them, the cell grid) of the current state.
    pub fn neighbors(&self) -> &NeighborList<D> {
        &self.neighbors
    }

    /// Warnings about the filled bodies: a rigid body whose particles (its mass and inertia)
    /// are not its shape's: their volume (mass over density) more than 1 % off the shape's, or
    /// for a box their centre of mass off its centre, a face on a row of lattice points; an
    /// elastic body whose clamp was to be reflected and is held.
    pub fn warnings(&self) -> Vec<String> {
        let held = self
            .structure
            .iter()
            .filter(|e| {
                self.case.elastic_clamp == crate::case::elastic::Clamp::Reflected
                    && self.case.bodies[e.body as usize].clamp.is_some()
                    && !e.reflected()
            })
            .map(|e| {
                format!(
                    "warning: body `{}`: its clamp's face does not mirror the particles (a face halfway between two rows of them does), so the clamp is held, not reflected (particles.elastic_clamp)",
                    self.case.bodies[e.body as usize].name
                )
            });
        let rigid = match &self.boundary {
            BoundaryModel::Surfaces(walls) => walls.motion.as_ref().map(|m| &m.rigid[..]),
            _ => None,
        };
        let rigid = rigid.into_iter().flatten().filter_map(|r| {
                let body = &self.case.bodies[r.body as usize];
                let filled = r.mass / body.material.density;
                let shape = body.shape.volume().unwrap_or(filled);
                let off_center = match &body.shape {
                    crate::geometry::Shape::Box { min, max } => (0..D)
                        .map(|k| (r.rest_center[k] - 0.5 * (min[k] + max[k])).abs())
                        .fold(0.0, f64::max),
                    _ => 0.0,
                };
                ((filled / shape - 1.0).abs() > 0.01 || off_center > 1e-6 * self.case.dx).then(|| {
                    format!(
                        "warning: body `{}`: its particles fill {filled:.4e} of its shape's {shape:.4e}, their centre of mass {off_center:.3e} off the box's centre (its mass, inertia and surface are its particles'): put its faces between lattice points (particles.dx)",
                        body.name
                    )
                })
        });
        held.chain(rigid).collect()
    }

    /// Rigid body `b` (src/structure/rigid.rs), if it is one.
    pub fn rigid_body(&self, b: u16) -> Option<&crate::structure::RigidBody<D>> {
        match &self.boundary {
            BoundaryModel::Surfaces(w) => w.motion.as_ref()?.rigid(b),
            _ => None,
        }
    }

    /// Walls of any shape (fluid): each wall particle's place behind its surface, in the
    /// order of `particles[n_material..]`.
    pub fn wall_surfaces(&self) -> Option<&[fill::Surface<D>]> {
        match &self.boundary {
            BoundaryModel::Surfaces(w) => Some(&w.surface),
            _ => None,
        }
    }

    /// Fluid with the transport velocity: v~ - v = dt/2 a~ of fluid particle i, the offset
    /// its transport velocity takes at the current state; None without it.
    pub fn transport_offset(&self, i: usize) -> Option<Vector<D>> {
        let a = self.particles.transport_acceleration.get(i)?;
        Some(a.map(|a| 0.5 * self.step_dt * a))
    }

    /// The force per unit mass on every fluid particle: `forces.body` and gravity (but for a
    /// Boussinesq fluid's, whose buoyancy takes gravity's place).
    pub fn body_force(&self) -> &Vector<D> {
        &self.body_force
    }

    /// Fluid: the packed records of the last rate evaluation (every particle).
    pub fn records(&self) -> &[fluid::FluidRecord<D>] {
        &self.records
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

    /// Advances by `dt`. On an instability the particles are left at the last good state.
    pub fn advance(&mut self, dt: f64) -> std::result::Result<(), Instability> {
        let first_bad = match self.case.physics {
            Physics::Heat => {
                self.advance_heat(dt);
                self.first_bad_temperature()
            }
            Physics::Fluid => match self.advance_fluid(dt) {
                Ok(first_bad) => first_bad,
                Err(bad) => {
                    self.restore_previous();
                    return Err(bad);
                }
            },
            Physics::Elastic => {
                if let Err(bad) = self.advance_elastic(dt) {
                    self.restore_previous();
                    return Err(bad);
                }
                None
            }
        };
        if let Some(i) = first_bad {
            let bad = self.describe_instability(i);
            self.restore_previous();
            return Err(bad);
        }
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// Particles removed past an outflow so far (summary.json `particles.removed`).
    pub fn removed(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.removed)
    }

    /// Particles created at an inflow so far.
    pub fn created(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.created)
    }

    /// The steady-state test of `time.steady_tolerance`.
    pub fn is_steady(&self) -> bool {
        self.case
            .time
            .steady_tolerance
            .is_some_and(|tol| self.residual < tol)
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
