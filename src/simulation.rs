//! A simulation: particles, boundary, neighbour lists and the state of the time loop, for one
//! validated case, in D dimensions.

use rayon::prelude::*;

use crate::store::domain::PeriodicWrap;

use crate::base::error::{Error, Result};
use crate::base::permutation::Permutation;
use crate::base::vector::{Vector, from_slice};
use crate::boundary::open::{OpenBoundaries, OpenState};
use crate::boundary::wall::{self, SurfaceWalls};
use crate::case::{
    Case, Density, DensityDiffusionModel, Disorder, Physics, Pressure, Scheme, ViscousLaplacian,
};
use crate::kernel::SmoothingKernel;
use crate::physics::approx::{Correction, Moments};
use crate::physics::eos::Eos;
use crate::physics::fluid;
use crate::physics::heat::{ConductionOperator, HeatProperties};
use crate::physics::terms::{
    DensityDiffusion, Diffusion, EdacPressure, HydrostaticDensityDiffusion,
    RenormalisedDensityDiffusion, TransportVelocity, WallRepulsion,
};
use crate::physics::thermal::{self, ThermalFlow};
use crate::setup::box_walls::{self, GhostRules, WallParticle};
use crate::setup::fill::{self, Filled};
use crate::setup::lattice;
use crate::store::fields::SavedField;
use crate::store::neighbors::NeighborList;
use crate::store::particles::{Kind, Particles};
use crate::structure::ElasticBody;
use crate::structure::elastic::{ElasticModel, ReferenceParticles};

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

/// Why a step was refused: the first bad value found.
#[derive(Debug, Clone)]
pub struct Instability {
    pub particle: usize,
    pub quantity: &'static str,
    pub value: String,
    pub hint: &'static str,
}

pub struct Simulation<const D: usize> {
    pub case: Case,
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
    pub fn new(case: &Case) -> Result<Self> {
        assert_eq!(case.dim, D, "dimension dispatch");
        let kernel = SmoothingKernel::new(case.kernel, case.h, D);
        let m = &case.material;
        let rho0 = m.density;
        let mass = rho0 * case.dx.powi(D as i32);
        let mut particles = Particles::<D>::default();
        let mut surfaces = Vec::new();
        let mut open = None;
        let boundary = if case.bodies.is_empty() {
            let material = lattice::material_lattice::<D>(case);
            match case.physics {
                Physics::Heat => {
                    for &x in &material {
                        particles.push(Kind::Solid, x, mass, rho0, m.initial_temperature);
                    }
                    let ghosts = box_walls::mirrored_ghosts(case, &material);
                    let mut rules = GhostRules::default();
                    for (x, g) in ghosts {
                        let t = g.offset + g.sign * m.initial_temperature;
                        particles.push(Kind::Boundary, x, mass, rho0, t);
                        rules.push(g.offset, [(g.source, g.sign)]);
                    }
                    BoundaryModel::Ghosts(rules)
                }
                Physics::Fluid => {
                    for &x in &material {
                        particles.push(Kind::Fluid, x, mass, rho0, 0.0);
                    }
                    BoundaryModel::Walls(box_walls::push_walls(case, &mut particles, mass, rho0))
                }
                Physics::Elastic => unreachable!("an elastic case has bodies"),
            }
        } else {
            let Filled {
                material,
                walls,
                buffers,
            } = fill::fill::<D>(case)?;
            let kind = match case.physics {
                Physics::Heat => Kind::Solid,
                Physics::Fluid => Kind::Fluid,
                Physics::Elastic => Kind::Elastic,
            };
            let mut rng = crate::base::rng::SplitMix64::new(case.seed);
            for (x, b) in material {
                let x = if case.jitter > 0.0 {
                    x.map(|xk| xk + case.jitter * case.dx * rng.symmetric())
                } else {
                    x
                };
                // Each body's own material (several only in a heat case).
                let own = &case.bodies[b as usize].material;
                let rho = own.density;
                let mass = rho * case.dx.powi(D as i32);
                particles.push(kind, x, mass, rho, own.initial_temperature);
                *particles.body.last_mut().expect("just pushed") = b;
            }
            for (x, surface) in walls {
                // A solid in a flow: the fluid's wall, with its own temperature.
                let body = &case.bodies[surface.body as usize];
                let (kind, t) = if body.is_solid_in_flow() {
                    (Kind::Solid, body.material.initial_temperature)
                } else if body.kind == crate::case::BodyKind::Rigid {
                    (Kind::Rigid, m.initial_temperature)
                } else if body.kind == crate::case::BodyKind::Elastic {
                    (Kind::Elastic, m.initial_temperature)
                } else {
                    (Kind::Boundary, m.initial_temperature)
                };
                particles.push(Kind::Boundary, x, mass, rho0, t);
                *particles.kind.last_mut().expect("just pushed") = kind;
                *particles.body.last_mut().expect("just pushed") = surface.body;
                surfaces.push(surface);
            }
            for (x, b) in buffers {
                particles.push(Kind::Boundary, x, mass, rho0, m.initial_temperature);
                *particles.body.last_mut().expect("just pushed") = b;
            }
            open = OpenBoundaries::new(case, &particles, surfaces.len());
            if let Some(open) = &open {
                open.start(case, &mut particles, &Eos::of(m));
            }
            set_initial_fields(case, &mut particles, m)?;
            match case.physics {
                // The rules need the lists: set below. Elastic bodies have no boundary
                // particles.
                Physics::Heat | Physics::Elastic => BoundaryModel::Ghosts(GhostRules::default()),
                Physics::Fluid => {
                    let walls_end = particles.n_material + surfaces.len();
                    let mut walls = SurfaceWalls::new(
                        case,
                        std::mem::take(&mut surfaces),
                        &particles.x[..walls_end],
                    );
                    // Before the last-good copy is taken: both buffers hold the wall velocities.
                    walls.set_motion(case, &mut particles, 0.0);
                    BoundaryModel::Surfaces(walls)
                }
            }
        };
        // Heat particles never move: lists without a skin, built once, for material rows only.
        let (skin, rows) = match case.physics {
            Physics::Heat | Physics::Elastic => (0.0, particles.n_material),
            Physics::Fluid => (NEIGHBOR_SKIN * case.h, particles.len()),
        };
        let mut neighbors = if case.bodies.is_empty() {
            NeighborList::for_case(case, kernel.support_radius(), skin, rows)
        } else {
            lists_around(case, &particles.x, kernel.support_radius(), skin, rows)
        };
        if case.physics == Physics::Heat {
            neighbors.build(&particles.x, &particles.id);
        }
        let mut boundary = boundary;
        if let BoundaryModel::Ghosts(rules) = &mut boundary
            && !surfaces.is_empty()
        {
            *rules = wall::mirror_rules(case, &particles, &surfaces, &neighbors, &kernel);
        }
        match case.disorder {
            Disorder::None => {}
            Disorder::Shifting(_) => particles.shift = vec![[0.0; D]; particles.len()],
            Disorder::TransportVelocity(_) => {
                particles.transport_acceleration = vec![[0.0; D]; particles.len()]
            }
        }
        if case.free_surface {
            particles.lambda = vec![1.0; particles.len()];
            particles.free_surface = vec![0.0; particles.len()];
        }
        let n = particles.len();
        let n_material = particles.n_material;
        let previous = particles.rollback_copy();
        let mut sim = Simulation {
            case: case.clone(),
            eos: Eos::of(m),
            // Both act on every fluid particle and enter the wall pressure alike; a
            // Boussinesq fluid's buoyancy takes gravity's place (src/physics/thermal.rs).
            body_force: std::array::from_fn(|k| {
                case.body_force[k]
                    + if case.boussinesq {
                        0.0
                    } else {
                        case.gravity[k]
                    }
            }),
            conduction: ConductionOperator::default(),
            thermal: ThermalFlow::of(case),
            records: Vec::new(),
            wall_records: Vec::new(),
            fell_back: vec![false; n],
            density_gradients: Vec::new(),
            remedy: Vec::new(),
            pressure_rates: Vec::new(),
            cell_order: Permutation::default(),
            scheme_fallbacks: 0,
            previous,
            particles,
            kernel,
            neighbors,
            boundary,
            time: 0.0,
            step_dt: 0.0,
            steps: 0,
            residual: f64::INFINITY,
            max_density_deviation: 0.0,
            pair_speed: 0.0,
            max_acceleration: 0.0,
            lost: Vec::new(),
            initial_fluid: n_material,
            open,
            structure: Vec::new(),
            structure_substeps: 0,
            structure_seconds: 0.0,
            structure_base: n_material,
            neighbor_seconds: 0.0,
            neighbor_builds: 0,
        };
        match case.physics {
            Physics::Heat => {
                sim.refresh_ghosts();
                sim.build_conduction();
            }
            Physics::Elastic => {
                sim.structure = elastic_bodies(case, &mut sim.particles, &sim.kernel);
                sim.compute_elastic_rates()
                    .map_err(|bad| Error::input(format!(
                        "the elastic bodies' initial state is not physical: particle {} has {} = {}",
                        bad.particle, bad.quantity, bad.value
                    )))?;
            }
            Physics::Fluid => {
                sim.rebuild_lists();
                if case.relax_steps > 0 {
                    sim.relax(case.relax_steps)?;
                }
                // Elastic bodies in the flow, their particles among the walls (walls at rest
                // while the fluid is packed).
                sim.structure = elastic_bodies(case, &mut sim.particles, &sim.kernel);
                if !sim.structure.is_empty() {
                    sim.particles.fluid_force = vec![[0.0; D]; sim.particles.len()];
                }
                sim.compute_fluid_rates();
                sim.max_acceleration = sim.largest_acceleration();
                // Their first kick takes the fluid's force of the pass just made.
                sim.compute_elastic_rates().map_err(|bad| {
                    Error::input(format!(
                        "the elastic bodies' initial state is not physical: particle {} has {} = {}",
                        bad.particle, bad.quantity, bad.value
                    ))
                })?;
            }
        }
        Ok(sim)
    }

    /// `particles.relax_steps`: packs the fluid before t = 0. A lattice is an ordered crystal:
    /// sheared, it holds the strain and gives it back all at once (a Taylor-Green vortex started
    /// on the lattice keeps 0.38 of the exact energy at t = 0.4: docs/validation.md §8);
    /// packed, the particles are in the glassy order the flow itself leaves them in (SPHinXsys
    /// relaxes its bodies so too). Each step is one of the transport velocity at p_b =
    /// rho0 c0^2 with the velocities set to 0 before it: the background pressure and the
    /// case's pressure (the summed density's, or EDAC's) push the particles down their
    /// gradients, walls in place.
    /// A lattice is an equilibrium of that push: `particles.jitter` unsettles it first. The
    /// case's initial fields are then set at the packed positions.
    fn relax(&mut self, steps: usize) -> Result<()> {
        let n = self.particles.n_material;
        // The packing is the transport velocity's alone (its p_b, its summed density), on a
        // copy of the case that the case itself replaces after.
        let case = self.case.clone();
        let (rho0, c0) = (case.material.density, case.material.sound_speed);
        self.case.disorder = Disorder::TransportVelocity(rho0 * c0 * c0);
        self.case.density = Density::Summation;
        self.case.background_pressure = 0.0;
        self.particles.transport_acceleration = vec![[0.0; D]; self.particles.len()];
        let dt = crate::integrate::stable_dt(&self.case);
        let p = &mut self.particles;
        p.v[..n].fill([0.0; D]);
        // The walls stay in place: moving ones, rigid bodies too, are put back after.
        let motion = match &self.boundary {
            BoundaryModel::Surfaces(walls) => walls.motion.clone(),
            _ => None,
        };
        self.compute_fluid_rates();
        for step in 0..steps {
            self.particles.v[..n].fill([0.0; D]);
            let first_bad = self.advance_fluid(dt).map_err(|bad| {
                Error::input(format!(
                    "particles.relax_steps: the packing went unstable: particle {} has {} = {}",
                    bad.particle, bad.quantity, bad.value
                ))
            })?;
            if let Some(i) = first_bad {
                let bad = self.describe_instability(i);
                return Err(Error::input(format!(
                    "particles.relax_steps: the packing went unstable at its step {}: particle {} has {} = {}",
                    step + 1,
                    bad.particle,
                    bad.quantity,
                    bad.value
                )));
            }
        }
        self.case = case;
        // The run's extremes and counts are of t >= 0, not of the packing's steps.
        self.max_density_deviation = 0.0;
        self.scheme_fallbacks = 0;
        let p = &mut self.particles;
        if !matches!(self.case.disorder, Disorder::TransportVelocity(_)) {
            p.transport_acceleration = Vec::new();
        }
        p.transport_acceleration
            .iter_mut()
            .for_each(|a| *a = [0.0; D]);
        p.v[..n].fill([0.0; D]);
        p.rho[..n].fill(rho0);
        p.p[..n].fill(0.0);
        set_initial_fields(&self.case, p, &self.case.material)?;
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary {
            walls.motion = motion;
            walls.set_motion(&self.case, p, 0.0);
        }
        self.previous = p.rollback_copy();
        self.rebuild_lists();
        Ok(())
    }

    /// The scheme's correction of every material particle, from its kernel moments, folded
    /// into the fixed conduction operator.
    fn build_conduction(&mut self) {
        let scheme = self.case.scheme;
        let n = self.particles.n_material;
        let p = &self.particles;
        let corrections = if scheme == Scheme::Sph {
            vec![Correction::plain(); n]
        } else {
            (0..n)
                .into_par_iter()
                .map(|i| {
                    let (m, hm) = Moments::of(
                        i,
                        &p.x,
                        |j| p.mass[j] / p.rho[j],
                        &self.neighbors,
                        &self.kernel,
                    );
                    Correction::with_hessian(scheme, &m, &hm)
                })
                .collect()
        };
        self.scheme_fallbacks = corrections.iter().filter(|c| c.fell_back).count() as u64;
        let properties = if self.case.bodies.is_empty() {
            HeatProperties::uniform(&self.case.material)
        } else {
            let materials: Vec<_> = self
                .case
                .bodies
                .iter()
                .map(|b| b.material.clone())
                .collect();
            HeatProperties::per_body(&materials, &p.body[..n])
        };
        self.conduction =
            ConductionOperator::new(p, &self.neighbors, &self.kernel, &corrections, properties);
    }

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

    /// One explicit Euler step of Eq. 3 (a pseudo-time march to the steady state).
    fn advance_heat(&mut self, dt: f64) {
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

    /// Residual max|dT/dt| tau / max|T|, tau = L^2 / alpha (CASE_FORMAT.md,
    /// time.steady_tolerance; alpha the least diffusive material's, the slowest), from the last
    /// computed rates and the current temperatures.
    fn heat_residual(&self) -> f64 {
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

    /// One Stormer-Verlet step in which the density moves with the positions: kick v by
    /// half a step with a(t), drift x and, after the continuity pass at the new positions with
    /// the half-step velocity, rho by a whole step; then the momentum pass at the new x and
    /// rho gives a(t + dt) for the second half kick:
    ///   v' = v + dt/2 a(x, rho);  x'' = x + dt v';  rho'' = rho + dt D(x'', v');
    ///   v'' = v' + dt/2 a(x'', rho'', v').
    /// For an acoustic mode (rho' = w v, v' = -w rho) this is stable for w dt < 2 and keeps
    /// the amplitude, where kicking rho like v with the rates of one pass per step (the step
    /// this replaced) multiplies it by sqrt(1 + (w dt)^2 / 2 + (w dt)^4 / 16) every step,
    /// for any dt: a still tank under gravity blew up within a second (docs/architecture.md).
    /// Returns the first material particle that is not `healthy` after the step.
    ///
    /// Each pass over the particles does all it can, since from 1e5 particles on the passes
    /// stream from memory: the first kick and the drift also give the fluid records and the
    /// lists' displacement test; the density update gives the pressures and the records
    /// again; the second kick also gives the residual, the density deviation and the health of
    /// every particle.
    fn advance_fluid(&mut self, dt: f64) -> std::result::Result<Option<usize>, Instability> {
        let n = self.particles.n_material;
        self.step_dt = dt;
        let half = 0.5 * dt;
        let prev = &mut self.previous;
        // Boundary particles and the temperature do not change in a fluid step (the walls'
        // velocities are set again before they are read): both buffers hold them, but for
        // the walls' densities, which the last step's extrapolation wrote into the buffer that
        // is now the last good one.
        self.particles.swap_rollback(prev);
        self.particles.p.copy_from_slice(&prev.p);
        if self.thermal.is_some() {
            // T' = T + dt dT/dt, the rates of the step's start, for the fluid and the solids
            // (src/physics/thermal.rs; the walls' rates are 0, their rules set them again)
            let p = &mut self.particles;
            let rate = &p.temperature_rate;
            p.temperature
                .par_iter_mut()
                .zip(&prev.temperature)
                .zip(rate)
                .for_each(|((t, &t0), &r)| *t = t0 + dt * r);
        }
        let p_b = self.case.background_pressure;
        let Particles {
            x,
            v,
            rho,
            p: pressure,
            mass,
            acceleration: a,
            transport_acceleration: transport,
            ..
        } = &mut self.particles;
        rho[n..].copy_from_slice(&prev.rho[n..]);
        // The transport velocity v~' = v' + dt/2 a~ moves the particles (Adami, Hu & Adams
        // 2013; `TransportVelocity`), and the continuity pass sees them at it.
        let (a, transport) = (&*a, &*transport);
        let wrap = PeriodicWrap::<D>::of(&self.case);
        let neighbors = &self.neighbors;
        // Boundary particles do not move: both buffers hold the same positions and velocities.
        let mut moved_too_far = v[..n]
            .par_iter_mut()
            .zip(x[..n].par_iter_mut())
            .zip(rho[..n].par_iter_mut())
            .zip(self.records[..n].par_iter_mut())
            .enumerate()
            .map(|(i, (((v, x), rho), record))| {
                *v = std::array::from_fn(|k| prev.v[i][k] + half * a[i][k]);
                let moves_with = match transport.get(i) {
                    Some(t) => std::array::from_fn(|k| v[k] + half * t[k]),
                    None => *v,
                };
                *x = wrap.apply(std::array::from_fn(|k| prev.x[i][k] + dt * moves_with[k]));
                // rho and p of the last good state, until the continuity pass moves them
                *rho = prev.rho[i];
                *record =
                    fluid::FluidRecord::fluid(*x, moves_with, mass[i], *rho, pressure[i] + p_b);
                neighbors.has_moved_too_far(i, x)
            })
            .reduce(|| false, |a, b| a | b);
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary
            && walls.motion.is_some()
        {
            // Walls that move are where they are at the end of the step before the lists are
            // tested: their particles count in the displacement test too.
            walls.set_motion(&self.case, &mut self.particles, self.time + dt);
            let (x, neighbors) = (&self.particles.x, &self.neighbors);
            moved_too_far |= (n..x.len())
                .into_par_iter()
                .any(|b| neighbors.has_moved_too_far(b, &x[b]));
        }
        if !self.structure.is_empty() {
            // The elastic bodies to the step's end, their particles in the displacement test.
            self.advance_structure_in_flow(dt)?;
            let (x, neighbors) = (&self.particles.x, &self.neighbors);
            moved_too_far |= self
                .structure
                .iter()
                .flat_map(|b| &b.index)
                .any(|&i| neighbors.has_moved_too_far(i, &x[i]));
        }
        if let Some(open) = &self.open {
            moved_too_far |= open.move_buffers(
                &self.case,
                &mut self.particles,
                &self.previous,
                dt,
                &self.neighbors,
            );
        }
        if moved_too_far {
            self.rebuild_lists();
        }
        self.set_wall_velocities();
        self.set_open_states();
        self.refresh_wall_records();
        // The density by summation (`DensitySummation`) or the continuity equation.
        let summation = self.case.density == Density::Summation;
        if summation {
            let mut rho = std::mem::take(&mut self.particles.rho);
            self.fluid_pairs()
                .summed_densities(&mut rho[..n], self.case.dx);
            self.particles.rho = rho;
        } else {
            self.density_rates();
        }
        let Particles {
            v,
            rho,
            p: pressure,
            density_rate: drho,
            transport_acceleration: transport,
            ..
        } = &mut self.particles;
        let (eos, v, drho, prev) = (&self.eos, &*v, &*drho, &self.previous);
        let p_b = self.case.background_pressure;
        let edac = matches!(self.case.pressure, Pressure::Edac { .. });
        rho[..n]
            .par_iter_mut()
            .zip(pressure[..n].par_iter_mut())
            .zip(self.records[..n].par_iter_mut())
            .enumerate()
            .for_each(|(i, ((rho, pressure), record))| {
                if !summation {
                    *rho = prev.rho[i] + dt * drho[i];
                }
                // EDAC: p of the last good state, which its pass moves next
                if !edac {
                    *pressure = eos.pressure(*rho);
                }
                *record =
                    fluid::FluidRecord::fluid(record.x, v[i], record.mass, *rho, *pressure + p_b);
            });
        if !transport.is_empty() {
            // v~' - v' = dt/2 a~, in the order the lists' rebuild may have changed
            self.remedy.resize(n, [0.0; D]);
            self.remedy
                .par_iter_mut()
                .zip(&transport[..n])
                .for_each(|(dv, t)| *dv = t.map(|t| half * t));
        }
        if edac {
            // p' = p + dt dp/dt at the new positions and densities (Ramachandran & Puri 2019)
            self.pressure_rates();
            let Particles { rho, p, .. } = &mut self.particles;
            let rho = &*rho;
            let (rates, prev) = (&self.pressure_rates, &self.previous);
            p[..n]
                .par_iter_mut()
                .zip(self.records[..n].par_iter_mut())
                .enumerate()
                .for_each(|(i, (p, record))| {
                    *p = prev.p[i] + dt * rates[i].rate;
                    record.p_over_rho2 = *p / (rho[i] * rho[i]);
                });
        }
        self.accelerations();
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary
            && let Some(motion) = &mut walls.motion
        {
            motion.kick_rigid(half);
        }
        let rho0 = self.eos.rho0;
        let escape = self.escape_bounds();
        let Particles {
            x,
            v,
            rho,
            id,
            acceleration: a,
            ..
        } = &mut self.particles;
        let (x, id, a, rho) = (&*x, &*id, &*a, &*rho);
        // With particles.max_lost > 0, a particle that escapes is lost, not a failure.
        let may_lose = self.case.max_lost > 0.0;
        let after = v[..n]
            .par_iter_mut()
            .enumerate()
            .map(|(i, v)| {
                for k in 0..D {
                    v[k] += half * a[i][k];
                }
                let ratio = rho[i] / rho0;
                let escaped = !inside(&x[i], &escape);
                let bad = !healthy_fluid(&x[i], v, ratio) || (escaped && !may_lose);
                StepExtremes {
                    // a particle on its way out does not set the step
                    max_acceleration2: if escaped {
                        0.0
                    } else {
                        crate::base::vector::dot(&a[i], &a[i])
                    },
                    max_speed2: crate::base::vector::dot(v, v),
                    max_density_deviation: (ratio - 1.0).abs(),
                    first_bad: bad.then_some((id[i], i)),
                    escaped: escaped as usize,
                }
            })
            .reduce(StepExtremes::default, StepExtremes::combine);
        // Residual max|dv/dt| tau / max|v|, tau = L^2 / nu
        // (an inviscid fluid: the acoustic time L / c0)
        let (length, m) = (self.case.smallest_extent(), &self.case.material);
        let tau = if m.kinematic_viscosity > 0.0 {
            length * length / m.kinematic_viscosity
        } else {
            length / m.sound_speed
        };
        self.residual = scaled_residual(
            after.max_acceleration2.sqrt() * tau,
            after.max_speed2.sqrt(),
        );
        if after.first_bad.is_none() && after.escaped > 0 {
            // Over the limit: the first escaped particle, by id, fails the step.
            let allowed = (self.case.max_lost * self.initial_fluid as f64).floor() as usize;
            if self.lost.len() + after.escaped > allowed {
                let (x, id) = (&self.particles.x, &self.particles.id);
                return Ok((0..n)
                    .filter(|&i| !inside(&x[i], &escape))
                    .min_by_key(|&i| id[i]));
            }
        }
        if after.first_bad.is_none() {
            self.max_acceleration = after.max_acceleration2.sqrt();
            self.max_density_deviation =
                self.max_density_deviation.max(after.max_density_deviation);
            // (before any removal, which reorders the particles the gradients are of)
            if let Disorder::Shifting(a) = self.case.disorder {
                self.shift_particles(a, dt);
            }
            if after.escaped > 0 {
                self.remove_escaped(&escape);
            }
            self.exchange_open();
        }
        Ok(after.first_bad.map(|(_, i)| i))
    }

    /// Removes the fluid particles outside `escape` (contract v2 `particles.max_lost`), from
    /// the state and the last good state, counts them in `lost` and rebuilds the lists: no
    /// kernel sum is taken over a removed particle.
    fn remove_escaped(&mut self, escape: &[(f64, f64); D]) {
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
    fn remove(&mut self, gone: &[bool]) {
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
    fn follow_wall_section(&mut self) {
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

    /// Particle shifting (src/physics/shifting.rs, coefficient `a`) after a good step of
    /// `dt`, from the concentration gradients of its momentum pass, positions wrapped across
    /// the periodic sides.
    fn shift_particles(&mut self, a: f64, dt: f64) {
        let n = self.particles.n_material;
        let p = &mut self.particles;
        crate::physics::shifting::shifts(
            &self.remedy[..n],
            &p.v[..n],
            self.kernel.h,
            a,
            dt,
            &mut p.shift[..n],
        );
        let wrap = PeriodicWrap::<D>::of(&self.case);
        let p = &mut self.particles;
        for (x, s) in p.x[..n].iter_mut().zip(&p.shift) {
            *x = wrap.apply(std::array::from_fn(|k| x[k] + s[k]));
        }
    }

    /// Neighbour lists (rebuilt when a particle has moved half the skin), pressures, records,
    /// then both passes (`density_rates`, `accelerations`): Eqs. 4-5 at the current state.
    fn compute_fluid_rates(&mut self) {
        if self.neighbors.needs_rebuild(&self.particles.x) {
            self.rebuild_lists();
        }
        if self.case.pressure == Pressure::EquationOfState {
            fluid::update_pressure(&mut self.particles, &self.eos);
        }
        fluid::pack_fluid(
            &self.particles,
            self.case.background_pressure,
            &mut self.records,
        );
        self.set_wall_velocities();
        self.set_open_states();
        self.refresh_wall_records();
        self.density_rates();
        self.pressure_rates();
        self.accelerations();
    }

    /// The records, the fallback flags and the lists' rows sized for the particles there are
    /// now (after open boundaries created or removed some).
    fn fit_scratch_to_particles(&mut self) {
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
    fn set_open_states(&mut self) {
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
    fn exchange_open(&mut self) {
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

    /// Particles removed past an outflow so far (summary.json `particles.removed`).
    pub fn removed(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.removed)
    }

    /// Particles created at an inflow so far.
    pub fn created(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.created)
    }

    /// Rebuilds the neighbour lists from the current positions, counting the build and its time.
    /// With `particles.reorder` the material particles are first stored in cell order, so that
    /// a particle's neighbours are near it in memory however the flow has mixed them. The lists
    /// are sorted by id, so the order of storage changes no sum: the results are the same to
    /// the bit with or without it.
    fn rebuild_lists(&mut self) {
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
    fn reorder_material(&mut self) {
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

    /// The pair loops' view of the case and the current records.
    fn fluid_pairs(&self) -> fluid::FluidPairs<'_, D> {
        let case = &self.case;
        let second_order = case.viscous_laplacian == ViscousLaplacian::SecondOrder;
        let c0 = case.material.sound_speed;
        let h = self.kernel.h;
        let diffusion = match (case.density_diffusion, case.density_diffusion_model) {
            (0.0, _) => Diffusion::None,
            (delta, DensityDiffusionModel::Molteni) => {
                Diffusion::Molteni(DensityDiffusion(delta * h * c0))
            }
            (delta, DensityDiffusionModel::Fourtakas) => {
                Diffusion::Fourtakas(HydrostaticDensityDiffusion {
                    coefficient: delta * h * c0,
                    gravity: from_slice(&case.gravity),
                    eos: self.eos,
                    fluid_records: self.particles.n_material,
                })
            }
            (delta, DensityDiffusionModel::Antuono) => {
                Diffusion::Antuono(RenormalisedDensityDiffusion {
                    coefficient: delta * h * c0,
                    gradients: &self.density_gradients,
                    fluid_records: self.particles.n_material,
                })
            }
        };
        fluid::FluidPairs {
            records: &self.records,
            wall_records: &self.wall_records,
            neighbors: &self.neighbors,
            kernel: &self.kernel,
            // The second-order viscous Laplacian has a pass of its own (`accelerations`).
            dynamic_viscosity: if second_order {
                0.0
            } else {
                self.dynamic_viscosity()
            },
            body_force: self.body_force,
            scheme: if second_order {
                Scheme::Sph
            } else {
                case.scheme
            },
            diffusion,
            artificial_viscosity: case.artificial_viscosity * c0 * h,
            wall_repulsion: {
                let n = self.particles.n_material;
                let walls = match &self.boundary {
                    BoundaryModel::Ghosts(_) => 0,
                    BoundaryModel::Walls(walls) => walls.len(),
                    BoundaryModel::Surfaces(walls) => walls.surface.len(),
                };
                WallRepulsion::new(case.wall_repulsion, case.dx, c0, n..n + walls)
            },
            pair_speed: case.time.adaptive,
            remedy: match case.disorder {
                Disorder::None => fluid::Remedy::None,
                Disorder::Shifting(_) => fluid::Remedy::Shifting {
                    inverse_w_dx: 1.0 / self.kernel.w(case.dx),
                },
                Disorder::TransportVelocity(background_pressure) => {
                    fluid::Remedy::TransportVelocity(TransportVelocity {
                        background_pressure,
                        transport: &self.remedy,
                    })
                }
            },
        }
    }

    /// Walls of any shape whose surface velocity changes in time but whose particles stay:
    /// their velocities at the end of the step in progress (walls that move were moved there
    /// by `advance_fluid`).
    fn set_wall_velocities(&mut self) {
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary
            && walls.time_dependent
            && walls.motion.is_none()
        {
            walls.set_motion(&self.case, &mut self.particles, self.time + self.step_dt);
        }
    }

    /// The wall particles' records from their current positions and velocities, with the
    /// pressures (raised by the pressure gradient's background pressure) and densities of the
    /// last extrapolation: what the continuity pass reads of them.
    fn refresh_wall_records(&mut self) {
        let (p, p_b) = (&self.particles, self.case.background_pressure);
        let n = p.n_material;
        self.records[n..]
            .par_iter_mut()
            .enumerate()
            .for_each(|(w, r)| {
                let j = n + w;
                *r = fluid::FluidRecord::fluid(p.x[j], p.v[j], p.mass[j], p.rho[j], p.p[j] + p_b);
            });
    }

    /// The first pass: d rho/dt of the fluid (continuity and density diffusion) from the
    /// current records and lists.
    fn density_rates(&mut self) {
        let n = self.particles.n_material;
        if self.case.density_diffusion > 0.0
            && self.case.density_diffusion_model == DensityDiffusionModel::Antuono
        {
            let mut gradients = std::mem::take(&mut self.density_gradients);
            gradients.resize(n, [0.0; D]);
            let p = &self.particles;
            crate::physics::terms::renormalised_density_gradients(
                &p.x,
                &p.mass,
                &p.rho,
                &self.neighbors,
                &self.kernel,
                &mut gradients,
            );
            self.density_gradients = gradients;
        }
        let mut rates = std::mem::take(&mut self.particles.density_rate);
        self.fluid_pairs().density_rates(&mut rates[..n]);
        self.particles.density_rate = rates;
    }

    /// EDAC's pass (src/physics/terms/edac.rs) at the current records; nothing under the
    /// equation of state.
    fn pressure_rates(&mut self) {
        let Pressure::Edac { alpha } = self.case.pressure else {
            return;
        };
        let c0 = self.case.material.sound_speed;
        let edac = EdacPressure {
            sound_speed_squared: c0 * c0,
            damping: alpha * self.kernel.h * c0 / 8.0,
            support_radius: self.kernel.support_radius(),
        };
        let n = self.particles.n_material;
        let mut rates = std::mem::take(&mut self.pressure_rates);
        rates.resize(n, fluid::PressureRates::ZERO);
        self.fluid_pairs().pressure_rates(&edac, &mut rates);
        self.pressure_rates = rates;
    }

    /// The second pass: wall extrapolation and the wall records from the fluid's current
    /// pressures and velocities, then dv/dt of the fluid (Eq. 5).
    fn accelerations(&mut self) {
        match &mut self.boundary {
            BoundaryModel::Walls(walls) => {
                crate::boundary::wall_state::extrapolate_wall_pressure(
                    &mut self.particles,
                    &self.neighbors,
                    &self.kernel,
                    &self.eos,
                    &self.body_force,
                );
                fluid::pack_walls(
                    &self.particles,
                    walls,
                    self.case.background_pressure,
                    &mut self.records,
                    &mut self.wall_records,
                );
            }
            BoundaryModel::Surfaces(walls) => {
                walls.extrapolate(
                    &mut self.particles,
                    &self.neighbors,
                    &self.kernel,
                    &self.eos,
                    &self.body_force,
                );
                wall::pack_surface_walls(
                    &self.particles,
                    walls,
                    self.case.background_pressure,
                    &mut self.records,
                    &mut self.wall_records,
                );
            }
            BoundaryModel::Ghosts(_) => unreachable!("fluid cases have walls"),
        }
        let n = self.particles.n_material;
        let mut acceleration = std::mem::take(&mut self.particles.acceleration);
        let mut fell_back = std::mem::take(&mut self.fell_back);
        // What the remedy's sums go to: a~ (a field), or shifting's gradients (scratch).
        let mut remedy_out = match self.case.disorder {
            Disorder::None => Vec::new(),
            Disorder::Shifting(_) => {
                let mut gradients = std::mem::take(&mut self.remedy);
                gradients.resize(n, [0.0; D]);
                gradients
            }
            Disorder::TransportVelocity(_) => {
                self.remedy.resize(n, [0.0; D]);
                std::mem::take(&mut self.particles.transport_acceleration)
            }
        };
        self.pair_speed = self.fluid_pairs().accelerations(
            &mut acceleration[..n],
            &mut fell_back[..n],
            &mut remedy_out,
        );
        if self.case.viscous_laplacian == ViscousLaplacian::SecondOrder {
            crate::physics::terms::viscosity::add_second_order_viscosity(
                self.case.scheme,
                self.dynamic_viscosity(),
                &self.particles,
                (&self.records, &self.wall_records),
                &self.neighbors,
                &self.kernel,
                &mut acceleration[..n],
                &mut fell_back[..n],
            );
        }
        if let (Some(heat), BoundaryModel::Surfaces(walls)) = (&self.thermal, &self.boundary) {
            wall::set_wall_temperatures(
                &self.case,
                &mut self.particles,
                &walls.surface,
                &self.neighbors,
                &self.kernel,
            );
            let mut rates = std::mem::take(&mut self.particles.temperature_rate);
            thermal::temperature_rates(
                heat,
                &self.particles,
                &self.neighbors,
                &self.kernel,
                &mut rates,
            );
            self.particles.temperature_rate = rates;
            thermal::add_buoyancy(
                heat,
                &self.particles.temperature[..n],
                &mut acceleration[..n],
            );
        }
        if matches!(self.case.pressure, Pressure::Edac { .. }) {
            // The neighbours' mean pressure out of the pressure gradient (Basa, Quinlan &
            // Lastiwka 2009): p~_i G_i (src/physics/terms/edac.rs).
            acceleration[..n]
                .par_iter_mut()
                .zip(&self.pressure_rates[..n])
                .for_each(|(a, r)| {
                    for k in 0..D {
                        a[k] += r.mean * r.unit_gradient[k];
                    }
                });
        }
        self.particles.acceleration = acceleration;
        self.fell_back = fell_back;
        match self.case.disorder {
            Disorder::None => {}
            Disorder::Shifting(_) => self.remedy = remedy_out,
            Disorder::TransportVelocity(_) => self.particles.transport_acceleration = remedy_out,
        }
        if self.case.scheme == Scheme::Fpm {
            self.scheme_fallbacks += self.fell_back.iter().filter(|f| **f).count() as u64;
        }
        self.rigid_reactions();
        self.elastic_reactions();
    }

    /// The fluid's force on each particle b of the elastic bodies in a flow from the pass just
    /// made, into `fluid_force`: f_b = -sum_i m_i a_i^b, a_i^b the part of fluid particle i's
    /// dv/dt that b gives it through the pair terms (`FluidPairs::acceleration_from`), equal
    /// and opposite pair by pair; summed in id order.
    fn elastic_reactions(&mut self) {
        if self.structure.is_empty() {
            return;
        }
        let p = &self.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs();
        let elastic = self.elastic_indices();
        let forces: Vec<Vector<D>> = elastic
            .par_iter()
            .map(|&b| {
                let mut f = [0.0; D];
                for i in self.fluid_near([b]) {
                    let a = pairs.acceleration_from(i, n, &|j| j == b);
                    for k in 0..D {
                        f[k] -= p.mass[i] * a[k];
                    }
                }
                f
            })
            .collect();
        for (&b, f) in elastic.iter().zip(forces) {
            self.particles.fluid_force[b] = f;
        }
    }

    /// The particle store's indices of the elastic bodies' particles, body by body.
    fn elastic_indices(&self) -> Vec<usize> {
        self.structure
            .iter()
            .flat_map(|b| b.index.iter().copied())
            .collect()
    }

    /// The fluid particles within the support of any of the particles `of`, once each, in id
    /// order: sums over them then give the same bits whatever order the particles are stored
    /// in (a restart stores them in id order).
    fn fluid_near(&self, of: impl IntoIterator<Item = usize>) -> Vec<usize> {
        let p = &self.particles;
        let n = p.n_material;
        let mut near = Vec::new();
        for w in of {
            self.neighbors.for_each_neighbor(&p.x, w, |i, _, _| {
                if i < n {
                    near.push(i);
                }
            });
        }
        near.sort_unstable_by_key(|&i| p.id[i]);
        near.dedup();
        near
    }

    /// Fluid-structure interaction: the elastic bodies from the last good state to the end of
    /// the step of `dt`, in k sub-steps of velocity Verlet at the solid's own stable step
    /// (cfl `ELASTIC_SUBSTEP_CFL`, h / c_p), holding the fluid's force of the step's start;
    /// then their particles' accelerations and velocities are the walls' the fluid sees.
    fn advance_structure_in_flow(&mut self, dt: f64) -> std::result::Result<(), Instability> {
        let started = std::time::Instant::now();
        let fastest = self
            .structure
            .iter()
            .map(|b| b.model.material.p_wave_speed())
            .fold(0.0, f64::max);
        let substeps = (dt / (ELASTIC_SUBSTEP_CFL * self.kernel.h / fastest))
            .ceil()
            .max(1.0);
        let ds = dt / substeps;
        let elastic = self.elastic_indices();
        {
            let (p, prev) = (&mut self.particles, &self.previous);
            for &i in &elastic {
                p.x[i] = prev.x[i];
                p.v[i] = prev.v[i];
            }
        }
        let kick = |p: &mut Particles<D>| {
            for &i in &elastic {
                for k in 0..D {
                    p.v[i][k] += 0.5 * ds * p.acceleration[i][k];
                }
            }
        };
        for _ in 0..substeps as usize {
            kick(&mut self.particles);
            let p = &mut self.particles;
            for &i in &elastic {
                for k in 0..D {
                    p.x[i][k] += ds * p.v[i][k];
                }
            }
            self.compute_elastic_rates()?;
            kick(&mut self.particles);
        }
        self.structure_substeps += substeps as u64;
        let p = &self.particles;
        if let Some(&i) = elastic
            .iter()
            .find(|&&i| p.x[i].iter().chain(&p.v[i]).any(|c| !c.is_finite()))
        {
            return Err(Instability {
                particle: p.id[i],
                quantity: "position/velocity",
                value: format!("x = {:?}, v = {:?} (an elastic body)", p.x[i], p.v[i]),
                hint: "reduce time.cfl, or refine particles.dx",
            });
        }
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary {
            let n = p.n_material;
            // The wall's acceleration stays out of the fluid's wall pressure (Adami, Hu &
            // Adams 2012's (g - a_w) . r_wf, a_w = 0): with it, the sub-steps' accelerations
            // (the solid's fast modes) or their mean over the step, the water on a plate
            // grew unstable, the added mass of the explicit coupling (docs/validation.md §10).
            for &i in &elastic {
                walls.surface_velocity[i - n] = p.v[i];
            }
        }
        self.structure_seconds += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// The fluid's force F and torque T on each rigid body (src/structure/rigid.rs) from the
    /// pass just made: minus what the body's particles gave the fluid through the pair terms,
    /// F = -sum_i m_i a_i^B, a_i^B the part of fluid particle i's dv/dt from the body's
    /// particles (`FluidPairs::acceleration_from`), equal and opposite pair by pair. T =
    /// -sum_i (x_i - c) x m_i a_i^B takes each pair's force at the fluid particle: exact for
    /// the pressure and the repulsion, which act along x_i - x_b; the viscous pair force's arm
    /// is off by at most the support.
    fn rigid_reactions(&mut self) {
        let BoundaryModel::Surfaces(walls) = &self.boundary else {
            return;
        };
        let Some(motion) = walls.motion.as_ref().filter(|m| !m.rigid.is_empty()) else {
            return;
        };
        let p = &self.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs();
        let reactions: Vec<(Vector<D>, [f64; 3])> = motion
            .rigid
            .iter()
            .map(|rigid| {
                let body = rigid.body;
                let near = self.fluid_near(
                    (0..walls.surface.len())
                        .filter(|&w| walls.surface[w].body == body)
                        .map(|w| n + w),
                );
                let of = |j: usize| j >= n && p.body[j] == body;
                let from: Vec<Vector<D>> = near
                    .par_iter()
                    .map(|&i| pairs.acceleration_from(i, n, &of))
                    .collect();
                let (mut force, mut torque) = ([0.0; D], [0.0; 3]);
                for (&i, a) in near.iter().zip(&from) {
                    let f: [f64; 3] =
                        std::array::from_fn(|k| if k < D { -p.mass[i] * a[k] } else { 0.0 });
                    let arm: [f64; 3] = std::array::from_fn(|k| {
                        if k < D {
                            p.x[i][k] - rigid.center[k]
                        } else {
                            0.0
                        }
                    });
                    let t = crate::base::vector::cross(&arm, &f);
                    for k in 0..D {
                        force[k] += f[k];
                    }
                    for k in 0..3 {
                        torque[k] += t[k];
                    }
                }
                (force, torque)
            })
            .collect();
        let BoundaryModel::Surfaces(walls) = &mut self.boundary else {
            unreachable!("matched above");
        };
        let motion = walls.motion.as_mut().expect("matched above");
        for (rigid, (force, torque)) in motion.rigid.iter_mut().zip(reactions) {
            rigid.force = force;
            rigid.torque = torque;
        }
    }

    /// mu = rho0 nu of the fluid.
    fn dynamic_viscosity(&self) -> f64 {
        self.case.material.density * self.case.material.kinematic_viscosity
    }

    /// Swaps the last good state back in after a refused step.
    fn restore_previous(&mut self) {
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

    /// A particle has escaped when it is beyond these bounds, a support radius outside the
    /// non-periodic sides (none on a periodic axis).
    fn escape_bounds(&self) -> [(f64, f64); D] {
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

    /// The first material particle whose temperature is not finite (heat).
    fn first_bad_temperature(&self) -> Option<usize> {
        let n = self.particles.n_material;
        let t = &self.particles.temperature;
        // In blocks, so that the parallel search (deterministic: the first in index order)
        // costs little per particle.
        const BLOCK: usize = 4096;
        (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .find_map_first(|b| (b * BLOCK..n.min((b + 1) * BLOCK)).find(|&i| !t[i].is_finite()))
    }

    /// What is wrong with particle i, which `healthy_fluid` or `first_bad_temperature` refused.
    fn describe_instability(&self, i: usize) -> Instability {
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

    /// A free-surface flow's `lambda` and `free_surface` fields at the current state
    /// (src/physics/free_surface.rs), for the outputs; nothing for other cases.
    pub fn mark_free_surface(&mut self) {
        if self.particles.lambda.is_empty() {
            return;
        }
        let n = self.particles.n_material;
        let p = &mut self.particles;
        crate::physics::free_surface::lambdas(
            &p.x,
            &p.mass,
            &p.rho,
            &self.neighbors,
            &self.kernel,
            &mut p.lambda[..n],
        );
        for (flag, &lambda) in p.free_surface.iter_mut().zip(&p.lambda) {
            *flag = (lambda < crate::physics::free_surface::THRESHOLD) as u8 as f64;
        }
    }

    /// The step of Monaghan & Kos 1999 from the current rates (`time.adaptive`),
    ///   dt = cfl min(min_i sqrt(h / |a_i|), h / (c0 + max_ij |h v_ij . r_ij / (r^2 + eta^2)|)),
    /// and the viscous limit cfl 0.5 h^2 / nu of the fixed step (`integrate::stable_dt`).
    pub fn adaptive_dt(&self) -> f64 {
        let case = &self.case;
        let h = self.kernel.h;
        let force = if self.max_acceleration > 0.0 {
            (h / self.max_acceleration).sqrt()
        } else {
            f64::INFINITY
        };
        let acoustic = h / (case.material.sound_speed + self.pair_speed);
        let viscous = 0.5 * h * h / case.material.kinematic_viscosity;
        case.time.cfl
            * force
                .min(acoustic)
                .min(viscous)
                .min(crate::integrate::thermal_limit(case))
    }

    /// max_i |dv_i/dt| over the fluid.
    /// Elastic: F, P and dv/dt of every elastic body's particles at the current positions
    /// (src/structure/elastic.rs).
    fn compute_elastic_rates(&mut self) -> std::result::Result<(), Instability> {
        let g: Vector<D> = from_slice(&self.case.gravity);
        let p = &mut self.particles;
        for body in &mut self.structure {
            if let Err(bad) = body.update_stress(&p.x) {
                return Err(Instability {
                    particle: p.id[body.index[bad.particle]],
                    quantity: "det F",
                    value: format!("{:e} (the material turned inside out)", bad.det_f),
                    hint: "reduce time.dt or time.cfl, or refine particles.dx",
                });
            }
            let mut a = vec![[0.0; D]; body.len()];
            body.accelerations(&g, &mut a);
            // In a flow, the fluid's force f / (rho_s V0) on the particles not held.
            let density = body.model.material.density;
            for (b, (a, &i)) in a.iter().zip(&body.index).enumerate() {
                p.acceleration[i] = *a;
                if let Some(f) = p.fluid_force.get(i).filter(|_| !body.clamped[b]) {
                    for k in 0..D {
                        p.acceleration[i][k] += f[k] / (density * body.volume[b]);
                    }
                }
            }
        }
        Ok(())
    }

    /// Elastic: one velocity-Verlet step, symplectic (a free vibration keeps its energy, with
    /// no drift), clamped particles at rest (their a is 0):
    ///   v' = v + dt/2 a(x);  x'' = x + dt v';  v'' = v' + dt/2 a(x'').
    fn advance_elastic(&mut self, dt: f64) -> std::result::Result<(), Instability> {
        self.particles.copy_rollback_into(&mut self.previous);
        let kick = |p: &mut Particles<D>| {
            let n = p.n_material;
            let a = &p.acceleration;
            p.v[..n].par_iter_mut().zip(&a[..n]).for_each(|(v, a)| {
                for k in 0..D {
                    v[k] += 0.5 * dt * a[k];
                }
            });
        };
        kick(&mut self.particles);
        let p = &mut self.particles;
        let n = p.n_material;
        p.x[..n].par_iter_mut().zip(&p.v[..n]).for_each(|(x, v)| {
            for k in 0..D {
                x[k] += dt * v[k];
            }
        });
        self.compute_elastic_rates()?;
        kick(&mut self.particles);
        let p = &self.particles;
        if let Some(i) =
            (0..p.n_material).find(|&i| p.x[i].iter().chain(&p.v[i]).any(|c| !c.is_finite()))
        {
            return Err(Instability {
                particle: p.id[i],
                quantity: "position/velocity",
                value: format!("x = {:?}, v = {:?}", p.x[i], p.v[i]),
                hint: "reduce time.dt or time.cfl",
            });
        }
        Ok(())
    }

    fn largest_acceleration(&self) -> f64 {
        let n = self.particles.n_material;
        max_of(&self.particles.acceleration[..n], |a| {
            crate::base::vector::dot(a, a)
        })
        .sqrt()
    }

    /// The steady-state test of `time.steady_tolerance`.
    pub fn is_steady(&self) -> bool {
        self.case
            .time
            .steady_tolerance
            .is_some_and(|tol| self.residual < tol)
    }
}

/// Contract v2 `[initial]`: velocity and pressure (fluid; the density follows from the
/// equation of state) and temperature (heat, a fluid that conducts and the solids in it) of
/// every material particle from its expressions.
fn set_initial_fields<const D: usize>(
    case: &Case,
    p: &mut Particles<D>,
    m: &crate::case::Material,
) -> Result<()> {
    let initial = &case.initial;
    let eos = Eos::of(m);
    if initial.hydrostatic {
        hydrostatic_start(case, p, &eos);
    }
    for i in 0..p.len() {
        // Solids in a flow lie among the walls.
        if i >= p.n_material && p.kind[i] != Kind::Solid {
            continue;
        }
        let x = p.x[i];
        let at = [x[0], x[1], if D == 3 { x[2] } else { 0.0 }, 0.0];
        let finite = |key: &str, value: f64| -> Result<f64> {
            if value.is_finite() {
                Ok(value)
            } else {
                Err(Error::input(format!(
                    "{key} is {value} at x = {x:?}: expected a finite value everywhere in the material"
                )))
            }
        };
        if let Some(e) = initial.temperature.as_ref().filter(|_| m.conducts) {
            p.temperature[i] = finite("initial.temperature", e.eval(&at))?;
        }
        if case.physics != Physics::Heat && i < p.n_material {
            if let Some(v) = &initial.velocity {
                for k in 0..D {
                    p.v[i][k] = finite(&format!("initial.velocity[{k}]"), v[k].eval(&at))?;
                }
            }
            if let Some(e) = &initial.pressure {
                let pressure = finite("initial.pressure", e.eval(&at))?;
                p.rho[i] = eos.density(pressure);
                p.p[i] = pressure;
            }
        }
    }
    Ok(())
}

/// The elastic bodies of an elastic case, each with its particles (in store order), their
/// lattice positions as the reference configuration, V0 = dx^D, and the clamp's particles
/// held (at rest from the start).
fn elastic_bodies<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    kernel: &SmoothingKernel,
) -> Vec<ElasticBody<D>> {
    let volume = case.dx.powi(D as i32);
    case.bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.kind == crate::case::BodyKind::Elastic)
        .map(|(b, body)| {
            // In a flow its particles lie among the walls.
            let index: Vec<usize> = (0..particles.len())
                .filter(|&i| particles.body[i] as usize == b && particles.kind[i] == Kind::Elastic)
                .collect();
            let reference: Vec<Vector<D>> = index.iter().map(|&i| particles.x[i]).collect();
            let clamped: Vec<bool> = reference
                .iter()
                .map(|x| {
                    body.clamp
                        .as_ref()
                        .is_some_and(|c| c.signed_distance(x) < 0.0)
                })
                .collect();
            for (&i, &held) in index.iter().zip(&clamped) {
                if held {
                    particles.v[i] = [0.0; D];
                }
            }
            let model = ElasticModel {
                material: body
                    .material
                    .elastic
                    .expect("an elastic body's material is elastic"),
                hourglass: case.hourglass,
                gradient: case.elastic_gradient,
                quadrature: case.elastic_quadrature,
            };
            let volume = vec![volume; index.len()];
            let mirror = body
                .clamp
                .as_ref()
                .filter(|_| case.elastic_clamp == crate::case::elastic::Clamp::Reflected)
                .and_then(|c| {
                    crate::structure::elastic::clamp_mirrors(
                        &reference,
                        &clamped,
                        kernel.support_radius(),
                        |x| c.signed_distance(x),
                    )
                })
                .unwrap_or_default();
            let particles = ReferenceParticles {
                index,
                position: reference,
                volume,
                clamped,
                mirror,
            };
            ElasticBody::new(b as u16, model, particles, kernel)
        })
        .collect()
}

/// Contract v2 `initial.hydrostatic`: each fluid body at p = rho0 |g| (s - z), z = -g . x / |g|
/// the height and s the body's free surface, its highest particle's z + dx/2; the density from
/// the equation of state, and the mass rho dx^D of the particle's lattice cell. (With the mass
/// rho0 dx^D of the rest state, the lattice would be less dense than its particles say, and
/// the symmetric pressure gradient, exact where sum_j m_j grad W_ij = grad rho, would add
/// 2 p grad(rho) / rho^2 to gravity: 2 g d / c0^2 of it at depth d, which held a tank 40
/// particles deep at 2 % over rho0 g d at its bottom.)
fn hydrostatic_start<const D: usize>(case: &Case, p: &mut Particles<D>, eos: &Eos) {
    let g: Vector<D> = from_slice(&case.gravity);
    let g_norm = crate::base::vector::norm(&g);
    let height = |x: &Vector<D>| -crate::base::vector::dot(&g, x) / g_norm;
    let n = p.n_material;
    let mut surface = vec![f64::NEG_INFINITY; case.bodies.len()];
    for i in 0..n {
        let b = p.body[i] as usize;
        surface[b] = surface[b].max(height(&p.x[i]) + 0.5 * case.dx);
    }
    let cell = case.dx.powi(D as i32);
    for i in 0..n {
        let pressure = eos.rho0 * g_norm * (surface[p.body[i] as usize] - height(&p.x[i]));
        p.p[i] = pressure;
        p.rho[i] = eos.density(pressure);
        p.mass[i] = p.rho[i] * cell;
    }
}

/// Neighbour lists whose grid spans every particle (contract v2 bodies may reach past the
/// domain), one period on the periodic axes.
fn lists_around<const D: usize>(
    case: &Case,
    x: &[Vector<D>],
    support: f64,
    skin: f64,
    rows: usize,
) -> NeighborList<D> {
    let periodic: [bool; D] = std::array::from_fn(|k| case.is_periodic(k));
    let mut lo: Vector<D> = std::array::from_fn(|k| case.domain.min[k]);
    let mut hi: Vector<D> = std::array::from_fn(|k| case.domain.max[k]);
    for xi in x {
        for k in 0..D {
            if !periodic[k] {
                lo[k] = lo[k].min(xi[k] - case.dx);
                hi[k] = hi[k].max(xi[k] + case.dx);
            }
        }
    }
    NeighborList::new(support, skin, lo, hi, periodic, rows)
}

/// A fluid particle is healthy when its position and velocity are finite and its density
/// ratio rho / rho0 is within [0.5, 2].
fn healthy_fluid<const D: usize>(x: &Vector<D>, v: &Vector<D>, density_ratio: f64) -> bool {
    // NaN fails every comparison
    (0.5..=2.0).contains(&density_ratio) && x.iter().chain(v).all(|c| c.is_finite())
}

/// Whether x is within the escape bounds (`Simulation::escape_bounds`); NaN is not.
fn inside<const D: usize>(x: &Vector<D>, escape: &[(f64, f64); D]) -> bool {
    (0..D).all(|k| x[k] >= escape[k].0 && x[k] <= escape[k].1)
}

/// What the second kick finds over the fluid particles, reduced in parallel: maxima and the
/// first unhealthy index are exact reductions, independent of the thread count.
#[derive(Debug, Clone, Copy, Default)]
struct StepExtremes {
    /// max |dv/dt|^2 and max |v|^2 (one square root per step, not two per particle)
    max_acceleration2: f64,
    max_speed2: f64,
    max_density_deviation: f64,
    /// The unhealthy particle of lowest id, as (id, index): the same for any storage order.
    first_bad: Option<(usize, usize)>,
    /// Healthy particles outside the escape bounds (lost, with `particles.max_lost`).
    escaped: usize,
}

impl StepExtremes {
    fn combine(a: Self, b: Self) -> Self {
        StepExtremes {
            max_acceleration2: a.max_acceleration2.max(b.max_acceleration2),
            max_speed2: a.max_speed2.max(b.max_speed2),
            max_density_deviation: a.max_density_deviation.max(b.max_density_deviation),
            first_bad: match (a.first_bad, b.first_bad) {
                (Some(i), Some(j)) => Some(i.min(j)),
                (i, j) => i.or(j),
            },
            escaped: a.escaped + b.escaped,
        }
    }
}

/// The largest f(v) over `values`, in parallel (max is exact, so the result does not depend on
/// the thread count).
fn max_of<T: Sync>(values: &[T], f: impl Fn(&T) -> f64 + Sync + Send) -> f64 {
    values.par_iter().map(f).reduce(|| 0.0, f64::max)
}

/// rate * tau / max|Q|, with 0/0 = 0 (nothing changes) and r/0 = inf.
fn scaled_residual(rate_times_tau: f64, max_q: f64) -> f64 {
    if rate_times_tau == 0.0 {
        0.0
    } else if max_q == 0.0 {
        f64::INFINITY
    } else {
        rate_times_tau / max_q
    }
}

/// Turns a refused step into the library error, after `saved` was written.
pub fn unstable_error(bad: &Instability, step: u64, time: f64, saved: std::path::PathBuf) -> Error {
    Error::Unstable {
        message: format!(
            "run went unstable at step {step} (t = {time:.6e}): particle {} has {} {}\nhint: {}",
            bad.particle, bad.quantity, bad.value, bad.hint
        ),
        saved: Some(saved),
    }
}
