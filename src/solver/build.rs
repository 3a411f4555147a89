//! Building a simulation from a case: the particles of every body, their walls and ghosts,
//! the neighbour lists, the initial fields, the stepper of the physics and the packing before
//! t = 0.

use crate::base::error::{Error, Result};
use crate::base::vector::{Vector, from_slice};
use crate::boundary::open::OpenBoundaries;
use crate::boundary::wall::{self, SurfaceWalls};
use crate::case::{Case, Density, Disorder, Physics};
use crate::kernel::SmoothingKernel;
use crate::physics::eos::Eos;
use crate::setup::box_walls::{self, GhostRules};
use crate::setup::fill::{self, Filled};
use crate::setup::lattice;
use crate::store::neighbors::NeighborList;
use crate::store::particles::{Kind, Particles};

use super::health::largest_acceleration;
use super::integrate::FluidStep;
use super::structure_step::{elastic_bodies, elastic_rates, unphysical};
use super::{
    Core, ElasticStepper, FluidStepper, FluidWalls, HeatStepper, NEIGHBOR_SKIN, Simulation, Stepper,
};

impl<const D: usize> Simulation<D> {
    /// The simulation of `case`: its particles, lists and the stepper of its physics, at its
    /// first state (a flow packed and with its first rates).
    pub fn new(case: &Case) -> Result<Self> {
        assert_eq!(case.dim, D, "dimension dispatch");
        let kernel = SmoothingKernel::new(case.kernel, case.h, D);
        let mass = case.material.density * case.dx.powi(D as i32);
        let mut particles = Particles::<D>::default();
        let built = if case.bodies.is_empty() {
            box_particles(case, &mut particles, mass)?
        } else {
            body_particles(case, &mut particles, mass)?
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
        optional_fields(case, &mut particles);
        let previous = particles.rollback_copy();
        let mut core = Core {
            case: case.clone(),
            initial_fluid: particles.n_material,
            previous,
            particles,
            kernel,
            neighbors,
            time: 0.0,
            steps: 0,
            residual: f64::INFINITY,
            max_density_deviation: 0.0,
            scheme_fallbacks: 0,
            lost: Vec::new(),
            neighbor_seconds: 0.0,
            neighbor_builds: 0,
        };
        let stepper = match built {
            Built::Heat(ghosts) => {
                let ghosts = ghosts.unwrap_or_else(|surfaces| {
                    wall::mirror_rules(
                        &core.case,
                        &core.particles,
                        &surfaces,
                        &core.neighbors,
                        &core.kernel,
                    )
                });
                Stepper::Heat(HeatStepper::new(&mut core, ghosts))
            }
            Built::Fluid(walls, open) => {
                let step = crate::solver::integrate::fluid_step(&core.case)?;
                let mut fluid = Box::new(FluidStepper::new(&core, step, walls, open));
                fluid.start(&mut core)?;
                Stepper::Fluid(fluid)
            }
            Built::Elastic => Stepper::Elastic(ElasticStepper::new(&mut core)?),
        };
        Ok(Simulation { core, stepper })
    }
}

/// What the build of the particles leaves each physics' stepper.
#[allow(clippy::large_enum_variant)] // one per build, moved once
enum Built<const D: usize> {
    /// Heat: the ghosts' rules of a v1 box, or the surfaces of walls of any shape, whose
    /// rules need the lists.
    Heat(std::result::Result<GhostRules, Vec<fill::Surface<D>>>),
    /// A flow: its walls and open boundaries.
    Fluid(FluidWalls<D>, Option<OpenBoundaries<D>>),
    /// Elastic bodies: their particles are the material (they have no walls).
    Elastic,
}

impl<const D: usize> FluidStepper<D> {
    /// A flow's first state: its lists, packing, elastic bodies and first rates.
    fn start(&mut self, core: &mut Core<D>) -> Result<()> {
        self.rebuild_lists(core);
        if core.case.relax_steps > 0 {
            self.relax(core, core.case.relax_steps)?;
        }
        // Elastic bodies in the flow, their particles among the walls (walls at rest while
        // the fluid is packed).
        self.structure = elastic_bodies(&core.case, &mut core.particles, &core.kernel);
        if !self.structure.is_empty() {
            core.particles.fluid_force = vec![[0.0; D]; core.particles.len()];
        }
        self.compute_fluid_rates(core);
        self.max_acceleration = largest_acceleration(&core.particles);
        // Their first kick takes the fluid's force of the pass just made.
        elastic_rates(&mut self.structure, &mut core.particles, &core.case).map_err(unphysical)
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
    fn relax(&mut self, core: &mut Core<D>, steps: usize) -> Result<()> {
        let n = core.particles.n_material;
        // The packing is the transport velocity's alone (its p_b, its summed density), on a
        // copy of the case that the case itself replaces after.
        let (case, fluid_step) = (core.case.clone(), self.fluid_step);
        self.fluid_step = FluidStep::Verlet;
        let (rho0, c0) = (case.material.density, case.material.sound_speed);
        core.case.disorder = Disorder::TransportVelocity(rho0 * c0 * c0);
        core.case.density = Density::Summation;
        core.case.background_pressure = 0.0;
        core.particles.transport_acceleration = vec![[0.0; D]; core.particles.len()];
        let dt = crate::solver::integrate::stable_dt(&core.case);
        let p = &mut core.particles;
        p.v[..n].fill([0.0; D]);
        // The walls stay in place: moving ones, rigid bodies too, are put back after.
        let motion = self.wall_motion().cloned();
        self.compute_fluid_rates(core);
        for step in 0..steps {
            core.particles.v[..n].fill([0.0; D]);
            let first_bad = self.step(core, dt).map_err(|bad| {
                Error::input(format!(
                    "particles.relax_steps: the packing went unstable: particle {} has {} = {}",
                    bad.particle, bad.quantity, bad.value
                ))
            })?;
            if let Some(i) = first_bad {
                let bad = self.describe_instability(core, i);
                return Err(Error::input(format!(
                    "particles.relax_steps: the packing went unstable at its step {}: particle {} has {} = {}",
                    step + 1,
                    bad.particle,
                    bad.quantity,
                    bad.value
                )));
            }
        }
        (core.case, self.fluid_step) = (case, fluid_step);
        // The run's extremes and counts are of t >= 0, not of the packing's steps.
        core.max_density_deviation = 0.0;
        core.scheme_fallbacks = 0;
        let p = &mut core.particles;
        if !matches!(core.case.disorder, Disorder::TransportVelocity(_)) {
            p.transport_acceleration = Vec::new();
        }
        p.transport_acceleration
            .iter_mut()
            .for_each(|a| *a = [0.0; D]);
        p.v[..n].fill([0.0; D]);
        p.rho[..n].fill(rho0);
        p.p[..n].fill(0.0);
        set_initial_fields(&core.case, p, &core.case.material)?;
        if let FluidWalls::Surfaces(walls) = &mut self.walls {
            walls.motion = motion;
            walls.set_motion(&core.case, p, 0.0);
        }
        core.previous = p.rollback_copy();
        self.rebuild_lists(core);
        Ok(())
    }
}

/// A v1 case's particles on the box lattice: the material, then the heat ghosts or the
/// fluid's walls behind the sides.
fn box_particles<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    mass: f64,
) -> Result<Built<D>> {
    let m = &case.material;
    let rho0 = m.density;
    let material = lattice::material_lattice::<D>(case);
    let built = match case.physics {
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
            Built::Heat(Ok(rules))
        }
        Physics::Fluid => {
            for &x in &material {
                particles.push(Kind::Fluid, x, mass, rho0, 0.0);
            }
            let walls = box_walls::push_walls(case, particles, mass, rho0);
            Built::Fluid(FluidWalls::Box(walls), None)
        }
        Physics::Elastic => {
            return Err(Error::input(
                "physics = \"elastic\": an elastic body is a [[body]] of kind \"elastic\" (the v1 box's material is not one)",
            ));
        }
    };
    Ok(built)
}

/// A case of bodies' particles: each material body's with its own material, the walls' with
/// their surfaces, the open boundaries' buffers, and the initial fields.
fn body_particles<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    mass: f64,
) -> Result<Built<D>> {
    let m = &case.material;
    let rho0 = m.density;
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
    let mut surfaces = Vec::with_capacity(walls.len());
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
        particles.push_buffer(x, mass, rho0, m.initial_temperature, b);
    }
    let open = OpenBoundaries::new(case, particles);
    if let Some(open) = &open {
        open.start(case, particles, &Eos::of(m));
    }
    set_initial_fields(case, particles, m)?;
    Ok(match case.physics {
        // The rules need the lists: found once they are built.
        Physics::Heat => Built::Heat(Err(surfaces)),
        // Elastic bodies have no boundary particles.
        Physics::Elastic => Built::Elastic,
        Physics::Fluid => {
            let walls_end = particles.walls().end;
            let mut walls = SurfaceWalls::new(case, surfaces, &particles.x[..walls_end]);
            // Before the last-good copy is taken: both buffers hold the wall velocities.
            walls.set_motion(case, particles, 0.0);
            Built::Fluid(FluidWalls::Surfaces(walls), open)
        }
    })
}

/// The fields only some cases carry: the remedies' and the free surface's.
fn optional_fields<const D: usize>(case: &Case, particles: &mut Particles<D>) {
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
}

/// Contract v2 `[initial]`: velocity and pressure (fluid; the density follows from the
/// equation of state) and temperature (heat, a fluid that conducts and the solids in it) of
/// every material particle from its expressions.
pub(super) fn set_initial_fields<const D: usize>(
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

/// Contract v2 `initial.hydrostatic`: each fluid body at p = rho0 |g| (s - z), z = -g . x / |g|
/// the height and s the body's free surface, its highest particle's z + dx/2; the density from
/// the equation of state, and the mass rho dx^D of the particle's lattice cell. (With the mass
/// rho0 dx^D of the rest state, the lattice would be less dense than its particles say, and
/// the symmetric pressure gradient, exact where sum_j m_j grad W_ij = grad rho, would add
/// 2 p grad(rho) / rho^2 to gravity: 2 g d / c0^2 of it at depth d, which held a tank 40
/// particles deep at 2 % over rho0 g d at its bottom.)
pub(super) fn hydrostatic_start<const D: usize>(case: &Case, p: &mut Particles<D>, eos: &Eos) {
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
pub(super) fn lists_around<const D: usize>(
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

#[cfg(test)]
mod tests {
    use super::super::testing::case;
    use super::*;

    /// A box heat case mirrors each material particle within the kernel's support across
    /// each side (cubic, h = 1.2 dx: the first two rows), and across both sides at a corner;
    /// a case of bodies gives each wall particle its surface.
    #[test]
    fn a_box_case_mirrors_its_rows_and_a_case_of_bodies_has_its_surfaces() {
        let plate = case("heat-plate", &["particles.dx=0.1"]);
        let sim = Simulation::<2>::new(&plate).unwrap();
        let p = &sim.particles;
        assert_eq!(p.n_material, 100);
        assert_eq!(p.len() - 100, 4 * 2 * 10 + 4 * 2 * 2);
        assert!(p.len() <= lattice::estimated_particles(&plate));
        assert!(p.kind[..100].iter().all(|&k| k == Kind::Solid));
        assert!(p.kind[100..].iter().all(|&k| k == Kind::Boundary));
        let rules = sim.heat().expect("a heat stepper").ghosts();
        assert_eq!(rules.len(), p.len() - 100);
        assert_eq!(p.walls(), 100..p.len());

        let cavity = case("cavity-100", &["particles.dx=0.05"]);
        let sim = Simulation::<2>::new(&cavity).unwrap();
        let walls = sim.wall_surfaces().expect("walls of any shape");
        assert_eq!(walls.len(), sim.particles.len() - sim.particles.n_material);
        let deepest = cavity.boundary_layers as f64 * cavity.dx;
        assert!(walls.iter().all(|s| s.depth > 0.0 && s.depth < deepest));
    }
}
