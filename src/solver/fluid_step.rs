//! The fluid stepper: Stormer-Verlet with the density drifting (docs/architecture.md), its pair
//! passes, the wall states they read, and the adaptive step.

use rayon::prelude::*;

use crate::store::domain::PeriodicWrap;

use crate::base::permutation::Permutation;
use crate::base::vector::{Vector, from_slice};
use crate::boundary::motion::WallMotion;
use crate::boundary::open::OpenBoundaries;
use crate::boundary::wall::{self, SurfaceWalls};
use crate::case::{Density, DensityDiffusionModel, Disorder, Pressure, Scheme, ViscousLaplacian};
use crate::physics::eos::Eos;
use crate::physics::fluid;
use crate::physics::terms::{
    DensityDiffusion, Diffusion, EdacPressure, HydrostaticDensityDiffusion,
    RenormalisedDensityDiffusion, TransportVelocity, WallRepulsion,
};
use crate::physics::thermal::{self, ThermalFlow};
use crate::setup::box_walls::WallParticle;
use crate::setup::fill::Surface;
use crate::store::particles::Particles;
use crate::structure::{ElasticBody, RigidBody};

use super::Core;
use super::health::{Instability, StepExtremes, healthy_fluid, inside, scaled_residual};
use super::integrate::FluidStep;

/// A flow's walls: the particles behind its boundaries and how they get their values.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per simulation, held in place
pub enum FluidWalls<const D: usize> {
    /// v1: wall particles behind the box's sides (Morris 1997), one per wall particle.
    Box(Vec<WallParticle<D>>),
    /// v2: wall particles of wall bodies of any shape (Adami, Hu & Adams 2012).
    Surfaces(SurfaceWalls<D>),
}

/// A flow: the fluid's own state beside the core's, what its pair passes read and write,
/// its walls, open boundaries and the bodies in it.
pub struct FluidStepper<const D: usize> {
    /// The step `time.integrator` resolved to (`integrate::fluid_step`).
    pub fluid_step: FluidStep,
    pub(super) walls: FluidWalls<D>,
    pub(super) eos: Eos,
    pub(super) body_force: Vector<D>,
    /// Fluid that carries a temperature (src/physics/thermal.rs).
    pub(super) thermal: Option<ThermalFlow<D>>,
    /// The packed per-particle records the pair loop reads.
    pub(super) records: Vec<fluid::FluidRecord<D>>,
    /// What the viscous term reads of each wall particle besides its record.
    pub(super) wall_records: Vec<fluid::WallRecord<D>>,
    /// Which particles' FPM matrix fell back in the last evaluation.
    pub(super) fell_back: Vec<bool>,
    /// With delta-SPH's diffusion: the renormalised density gradients of the step.
    pub(super) density_gradients: Vec<Vector<D>>,
    /// With a disorder remedy: the transport velocity's v~ - v over the step in progress, or
    /// shifting's concentration gradients at the end of the step.
    pub(super) remedy: Vec<Vector<D>>,
    /// With EDAC: the pressure pass's rates of the step (`fluid::PressureRates`).
    pub(super) pressure_rates: Vec<fluid::PressureRates<D>>,
    /// The cell order of the material particles and its scratch (`rebuild_lists`).
    pub(super) cell_order: Permutation,
    /// The step in progress (the rates of its second kick are those at time + step_dt).
    pub(super) step_dt: f64,
    /// max_ij |h v_ij . r_ij / (r^2 + eta^2)| and max_i |dv_i/dt| of the current rates, for
    /// the adaptive step (`adaptive_dt`; the pair speed only with time.adaptive).
    pub(super) pair_speed: f64,
    pub(super) max_acceleration: f64,
    /// Inflow and outflow buffers (src/boundary/open.rs), if the case has any.
    pub(super) open: Option<OpenBoundaries<D>>,
    /// Elastic bodies in the flow (src/structure/elastic.rs), one per body of kind elastic,
    /// their particles among the walls.
    pub(super) structure: Vec<ElasticBody<D>>,
    /// Their sub-steps so far in this process (`advance_structure_in_flow`), and the seconds
    /// they took.
    pub(super) structure_substeps: u64,
    pub(super) structure_seconds: f64,
    /// The material particles' count the elastic bodies' store indices are for: they lie
    /// among the walls, which move down or up when fluid particles are removed or created
    /// (`follow_wall_section`).
    pub(super) structure_base: usize,
}

impl<const D: usize> FluidStepper<D> {
    /// A flow's stepper for the particles of `core` with these walls and open boundaries,
    /// before its first rates (`FluidStepper::start`).
    pub(super) fn new(
        core: &Core<D>,
        fluid_step: FluidStep,
        walls: FluidWalls<D>,
        open: Option<OpenBoundaries<D>>,
    ) -> Self {
        let case = &core.case;
        FluidStepper {
            fluid_step,
            walls,
            eos: Eos::of(&case.material),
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
            thermal: ThermalFlow::of(case),
            records: Vec::new(),
            wall_records: Vec::new(),
            fell_back: vec![false; core.particles.len()],
            density_gradients: Vec::new(),
            remedy: Vec::new(),
            pressure_rates: Vec::new(),
            cell_order: Permutation::default(),
            step_dt: 0.0,
            pair_speed: 0.0,
            max_acceleration: 0.0,
            open,
            structure: Vec::new(),
            structure_substeps: 0,
            structure_seconds: 0.0,
            structure_base: core.particles.n_material,
        }
    }

    /// The flow's walls.
    pub fn walls(&self) -> &FluidWalls<D> {
        &self.walls
    }

    /// Walls of any shape: each wall particle's place behind its surface, by its rank in the
    /// wall section; None for the v1 box sides.
    pub fn surfaces(&self) -> Option<&[Surface<D>]> {
        match &self.walls {
            FluidWalls::Surfaces(walls) => Some(&walls.surface),
            FluidWalls::Box(_) => None,
        }
    }

    /// The walls' motion (walls that move, rigid bodies), if some move.
    pub fn wall_motion(&self) -> Option<&WallMotion<D>> {
        match &self.walls {
            FluidWalls::Surfaces(walls) => walls.motion.as_ref(),
            FluidWalls::Box(_) => None,
        }
    }

    pub(super) fn wall_motion_mut(&mut self) -> Option<&mut WallMotion<D>> {
        match &mut self.walls {
            FluidWalls::Surfaces(walls) => walls.motion.as_mut(),
            FluidWalls::Box(_) => None,
        }
    }

    /// The rigid bodies in the flow (src/structure/rigid.rs).
    pub fn rigid_bodies(&self) -> &[RigidBody<D>] {
        self.wall_motion().map_or(&[], |m| &m.rigid[..])
    }

    /// Rigid body `b`, if it is one.
    pub fn rigid_body(&self, b: u16) -> Option<&RigidBody<D>> {
        self.wall_motion()?.rigid(b)
    }

    /// The elastic bodies in the flow.
    pub fn elastic_bodies(&self) -> &[ElasticBody<D>] {
        &self.structure
    }

    /// The elastic bodies' sub-steps so far in this process, and the seconds they took.
    pub fn elastic_substeps(&self) -> (u64, f64) {
        (self.structure_substeps, self.structure_seconds)
    }

    /// The force per unit mass on every fluid particle: `forces.body` and gravity (but for a
    /// Boussinesq fluid's, whose buoyancy takes gravity's place).
    pub fn body_force(&self) -> &Vector<D> {
        &self.body_force
    }

    /// The packed records of the last rate evaluation (every particle).
    pub fn records(&self) -> &[fluid::FluidRecord<D>] {
        &self.records
    }

    /// The step in progress, or the last one taken.
    pub fn step_dt(&self) -> f64 {
        self.step_dt
    }

    /// Particles removed past an outflow so far.
    pub fn removed(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.removed)
    }

    /// Particles created at an inflow so far.
    pub fn created(&self) -> u64 {
        self.open.as_ref().map_or(0, |o| o.created)
    }

    pub(super) fn memory_bytes(&self) -> usize {
        let walls = match &self.walls {
            FluidWalls::Box(w) => w.capacity() * std::mem::size_of::<WallParticle<D>>(),
            FluidWalls::Surfaces(w) => {
                w.surface.capacity() * std::mem::size_of::<Surface<D>>()
                    + (w.acceleration.capacity()
                        + w.surface_velocity.capacity()
                        + w.fluid_velocity.capacity())
                        * 8
                        * D
                    + w.slip.capacity()
            }
        };
        self.records.capacity() * std::mem::size_of::<fluid::FluidRecord<D>>()
            + self.wall_records.capacity() * std::mem::size_of::<fluid::WallRecord<D>>()
            + self.fell_back.capacity()
            + self
                .structure
                .iter()
                .map(|b| b.memory_bytes())
                .sum::<usize>()
            + walls
    }

    /// One step of `dt` (`step`), refused at its first unhealthy particle.
    pub(super) fn advance(&mut self, core: &mut Core<D>, dt: f64) -> Result<(), Instability> {
        match self.step(core, dt)? {
            Some(i) => Err(self.describe_instability(core, i)),
            None => Ok(()),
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
    /// Where viscosity damps sound (`FluidStep::KickDriftKick`) the density is kicked with the
    /// velocity instead, by the rates of the one pass at x'' (Monaghan 1992's leapfrog):
    ///   v' = v + dt/2 a;  rho' = rho + dt/2 D;  x'' = x + dt v';
    ///   (a, D)'' at (x'', rho', v');  v'' = v' + dt/2 a'';  rho'' = rho' + dt/2 D''.
    ///
    /// Each pass over the particles does all it can, since from 1e5 particles on the passes
    /// stream from memory: the first kick and the drift also give the fluid records and the
    /// lists' displacement test; the density update gives the pressures and the records
    /// again; the second kick also gives the residual, the density deviation and the health of
    /// every particle.
    pub(super) fn step(
        &mut self,
        core: &mut Core<D>,
        dt: f64,
    ) -> std::result::Result<Option<usize>, Instability> {
        self.step_dt = dt;
        self.start_fluid_step(core, dt);
        if self.kick_and_drift(core, dt)? {
            self.rebuild_lists(core);
        }
        self.set_wall_velocities(core);
        self.set_open_states(core);
        self.refresh_wall_records(core);
        if self.fluid_step == FluidStep::Verlet {
            self.drift_density(core, dt);
        }
        self.accelerations(core);
        if let FluidWalls::Surfaces(walls) = &mut self.walls
            && let Some(motion) = &mut walls.motion
        {
            motion.kick_rigid(0.5 * dt);
        }
        let escape = self.escape_bounds(core);
        let after = self.second_kick(core, dt, &escape);
        Ok(self.end_fluid_step(core, &after, &escape, dt))
    }

    /// The step's start from the last good state: what a fluid step does not change (the
    /// boundary particles, the pressures until they are found again), and the temperature's
    /// explicit step.
    pub(super) fn start_fluid_step(&mut self, core: &mut Core<D>, dt: f64) {
        let prev = &mut core.previous;
        // Boundary particles and the temperature do not change in a fluid step (the walls'
        // velocities are set again before they are read): both buffers hold them, but for
        // the walls' densities, which the last step's extrapolation wrote into the buffer that
        // is now the last good one.
        core.particles.swap_rollback(prev);
        core.particles.p.copy_from_slice(&prev.p);
        if self.thermal.is_some() {
            // T' = T + dt dT/dt, the rates of the step's start, for the fluid and the solids
            // (src/physics/thermal.rs; the walls' rates are 0, their rules set them again)
            let p = &mut core.particles;
            let rate = &p.temperature_rate;
            p.temperature
                .par_iter_mut()
                .zip(&prev.temperature)
                .zip(rate)
                .for_each(|((t, &t0), &r)| *t = t0 + dt * r);
        }
    }

    /// The first kick and the drift of the fluid, with the records and the lists'
    /// displacement test, and the moving walls, elastic bodies and open buffers to the step's
    /// end: whether a particle moved too far for the lists.
    pub(super) fn kick_and_drift(
        &mut self,
        core: &mut Core<D>,
        dt: f64,
    ) -> std::result::Result<bool, Instability> {
        let n = core.particles.n_material;
        let half = 0.5 * dt;
        let prev = &core.previous;
        let p_b = core.case.background_pressure;
        let Particles {
            x,
            v,
            rho,
            p: pressure,
            mass,
            acceleration: a,
            density_rate: drho,
            transport_acceleration: transport,
            ..
        } = &mut core.particles;
        rho[n..].copy_from_slice(&prev.rho[n..]);
        let kick_density = self.fluid_step == FluidStep::KickDriftKick;
        let eos = &self.eos;
        // The transport velocity v~' = v' + dt/2 a~ moves the particles (Adami, Hu & Adams
        // 2013; `TransportVelocity`), and the continuity pass sees them at it.
        let (a, drho, transport) = (&*a, &*drho, &*transport);
        let wrap = PeriodicWrap::<D>::of(&core.case);
        let neighbors = &core.neighbors;
        // Boundary particles do not move: both buffers hold the same positions and velocities.
        let mut moved_too_far = v[..n]
            .par_iter_mut()
            .zip(x[..n].par_iter_mut())
            .zip(rho[..n].par_iter_mut())
            .zip(pressure[..n].par_iter_mut())
            .zip(self.records[..n].par_iter_mut())
            .enumerate()
            .map(|(i, ((((v, x), rho), pressure), record))| {
                *v = std::array::from_fn(|k| prev.v[i][k] + half * a[i][k]);
                let moves_with = match transport.get(i) {
                    Some(t) => std::array::from_fn(|k| v[k] + half * t[k]),
                    None => *v,
                };
                *x = wrap.apply(std::array::from_fn(|k| prev.x[i][k] + dt * moves_with[k]));
                if kick_density {
                    *rho = prev.rho[i] + half * drho[i];
                    *pressure = eos.pressure(*rho);
                } else {
                    // rho and p of the last good state, until the continuity pass moves them
                    *rho = prev.rho[i];
                }
                *record = fluid::FluidRecord::fluid(*x, moves_with, mass[i], *rho, *pressure + p_b);
                neighbors.has_moved_too_far(i, x)
            })
            .reduce(|| false, |a, b| a | b);
        if let FluidWalls::Surfaces(walls) = &mut self.walls
            && walls.motion.is_some()
        {
            // Walls that move are where they are at the end of the step before the lists are
            // tested: their particles count in the displacement test too.
            walls.set_motion(&core.case, &mut core.particles, core.time + dt);
            let (x, neighbors) = (&core.particles.x, &core.neighbors);
            moved_too_far |= (n..x.len())
                .into_par_iter()
                .any(|b| neighbors.has_moved_too_far(b, &x[b]));
        }
        if !self.structure.is_empty() {
            // The elastic bodies to the step's end, their particles in the displacement test.
            self.advance_structure_in_flow(core, dt)?;
            let (x, neighbors) = (&core.particles.x, &core.neighbors);
            moved_too_far |= self
                .structure
                .iter()
                .flat_map(|b| &b.index)
                .any(|&i| neighbors.has_moved_too_far(i, &x[i]));
        }
        if let Some(open) = &self.open {
            moved_too_far |= open.move_buffers(
                &core.case,
                &mut core.particles,
                &core.previous,
                dt,
                &core.neighbors,
            );
        }
        Ok(moved_too_far)
    }

    /// The density and the pressure at the drifted positions: summed or drifted by the
    /// continuity rates, the pressure by the equation of state or EDAC's pass, the records
    /// again; the transport velocity's offset of the step.
    pub(super) fn drift_density(&mut self, core: &mut Core<D>, dt: f64) {
        let n = core.particles.n_material;
        let half = 0.5 * dt;
        // The density by summation (`DensitySummation`) or the continuity equation.
        let summation = core.case.density == Density::Summation;
        if summation {
            let mut rho = std::mem::take(&mut core.particles.rho);
            self.fluid_pairs(core)
                .summed_densities(&mut rho[..n], core.case.dx);
            core.particles.rho = rho;
        } else {
            self.density_rates(core);
        }
        let Particles {
            v,
            rho,
            p: pressure,
            density_rate: drho,
            transport_acceleration: transport,
            ..
        } = &mut core.particles;
        let (eos, v, drho, prev) = (&self.eos, &*v, &*drho, &core.previous);
        let p_b = core.case.background_pressure;
        let edac = matches!(core.case.pressure, Pressure::Edac { .. });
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
            self.pressure_rates(core);
            let Particles { rho, p, .. } = &mut core.particles;
            let rho = &*rho;
            let (rates, prev) = (&self.pressure_rates, &core.previous);
            p[..n]
                .par_iter_mut()
                .zip(self.records[..n].par_iter_mut())
                .enumerate()
                .for_each(|(i, (p, record))| {
                    *p = prev.p[i] + dt * rates[i].rate;
                    record.p_over_rho2 = *p / (rho[i] * rho[i]);
                });
        }
    }

    /// The second kick, and what it finds over the fluid particles: the extremes and the
    /// first unhealthy one.
    pub(super) fn second_kick(
        &mut self,
        core: &mut Core<D>,
        dt: f64,
        escape: &[(f64, f64); D],
    ) -> StepExtremes {
        let n = core.particles.n_material;
        let half = 0.5 * dt;
        let rho0 = self.eos.rho0;
        let Particles {
            x,
            v,
            rho,
            p: pressure,
            id,
            acceleration: a,
            density_rate: drho,
            ..
        } = &mut core.particles;
        let (x, id, a, drho) = (&*x, &*id, &*a, &*drho);
        let (kick_density, eos) = (self.fluid_step == FluidStep::KickDriftKick, &self.eos);
        // With particles.max_lost > 0, a particle that escapes is lost, not a failure.
        let may_lose = core.case.max_lost > 0.0;
        v[..n]
            .par_iter_mut()
            .zip(rho[..n].par_iter_mut())
            .zip(pressure[..n].par_iter_mut())
            .enumerate()
            .map(|(i, ((v, rho), pressure))| {
                for k in 0..D {
                    v[k] += half * a[i][k];
                }
                if kick_density {
                    *rho += half * drho[i];
                    *pressure = eos.pressure(*rho);
                }
                let ratio = *rho / rho0;
                let escaped = !inside(&x[i], escape);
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
            .reduce(StepExtremes::default, StepExtremes::combine)
    }

    /// After the second kick: the residual; a good step takes its extremes, shifts, removes
    /// the escaped and exchanges the open boundaries' particles. Returns the first particle
    /// that fails the step.
    pub(super) fn end_fluid_step(
        &mut self,
        core: &mut Core<D>,
        after: &StepExtremes,
        escape: &[(f64, f64); D],
        dt: f64,
    ) -> Option<usize> {
        let n = core.particles.n_material;
        // Residual max|dv/dt| tau / max|v|, tau = L^2 / nu
        // (an inviscid fluid: the acoustic time L / c0)
        let (length, m) = (core.case.smallest_extent(), &core.case.material);
        let tau = if m.kinematic_viscosity > 0.0 {
            length * length / m.kinematic_viscosity
        } else {
            length / m.sound_speed
        };
        core.residual = scaled_residual(
            after.max_acceleration2.sqrt() * tau,
            after.max_speed2.sqrt(),
        );
        if after.first_bad.is_none() && after.escaped > 0 {
            // Over the limit: the first escaped particle, by id, fails the step.
            let allowed = (core.case.max_lost * core.initial_fluid as f64).floor() as usize;
            if core.lost.len() + after.escaped > allowed {
                let (x, id) = (&core.particles.x, &core.particles.id);
                return (0..n)
                    .filter(|&i| !inside(&x[i], escape))
                    .min_by_key(|&i| id[i]);
            }
        }
        if after.first_bad.is_none() {
            self.max_acceleration = after.max_acceleration2.sqrt();
            core.max_density_deviation =
                core.max_density_deviation.max(after.max_density_deviation);
            // (before any removal, which reorders the particles the gradients are of)
            if let Disorder::Shifting(a) = core.case.disorder {
                self.shift_particles(core, a, dt);
            }
            if after.escaped > 0 {
                self.remove_escaped(core, escape);
            }
            self.exchange_open(core);
        }
        after.first_bad.map(|(_, i)| i)
    }

    /// Particle shifting (src/physics/shifting.rs, coefficient `a`) after a good step of
    /// `dt`, from the concentration gradients of its momentum pass, positions wrapped across
    /// the periodic sides.
    pub(super) fn shift_particles(&mut self, core: &mut Core<D>, a: f64, dt: f64) {
        let n = core.particles.n_material;
        let p = &mut core.particles;
        crate::physics::shifting::shifts(
            &self.remedy[..n],
            &p.v[..n],
            core.kernel.h,
            a,
            dt,
            &mut p.shift[..n],
        );
        let wrap = PeriodicWrap::<D>::of(&core.case);
        let p = &mut core.particles;
        for (x, s) in p.x[..n].iter_mut().zip(&p.shift) {
            *x = wrap.apply(std::array::from_fn(|k| x[k] + s[k]));
        }
    }

    /// Neighbour lists (rebuilt when a particle has moved half the skin), pressures, records,
    /// then both passes (`density_rates`, `accelerations`): Eqs. 4-5 at the current state.
    pub(super) fn compute_fluid_rates(&mut self, core: &mut Core<D>) {
        if core.neighbors.needs_rebuild(&core.particles.x) {
            self.rebuild_lists(core);
        }
        if core.case.pressure == Pressure::EquationOfState {
            fluid::update_pressure(&mut core.particles, &self.eos);
        }
        fluid::pack_fluid(
            &core.particles,
            core.case.background_pressure,
            &mut self.records,
        );
        self.set_wall_velocities(core);
        self.set_open_states(core);
        self.refresh_wall_records(core);
        if self.fluid_step == FluidStep::Verlet {
            self.density_rates(core);
        }
        self.pressure_rates(core);
        self.accelerations(core);
    }

    /// The pair loops' view of the case and the current records.
    pub(super) fn fluid_pairs<'a>(&'a self, core: &'a Core<D>) -> fluid::FluidPairs<'a, D> {
        let case = &core.case;
        let second_order = case.viscous_laplacian == ViscousLaplacian::SecondOrder;
        let c0 = case.material.sound_speed;
        let h = core.kernel.h;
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
                    fluid_records: core.particles.n_material,
                })
            }
            (delta, DensityDiffusionModel::Antuono) => {
                Diffusion::Antuono(RenormalisedDensityDiffusion {
                    coefficient: delta * h * c0,
                    gradients: &self.density_gradients,
                    fluid_records: core.particles.n_material,
                })
            }
        };
        fluid::FluidPairs {
            records: &self.records,
            wall_records: &self.wall_records,
            neighbors: &core.neighbors,
            kernel: &core.kernel,
            // The second-order viscous Laplacian has a pass of its own (`accelerations`).
            dynamic_viscosity: if second_order {
                0.0
            } else {
                self.dynamic_viscosity(core)
            },
            body_force: self.body_force,
            scheme: if second_order {
                Scheme::Sph
            } else {
                case.scheme
            },
            diffusion,
            artificial_viscosity: case.artificial_viscosity * c0 * h,
            wall_repulsion: WallRepulsion::new(
                case.wall_repulsion,
                case.dx,
                c0,
                core.particles.walls(),
            ),
            pair_speed: case.time.adaptive,
            remedy: match case.disorder {
                Disorder::None => fluid::Remedy::None,
                Disorder::Shifting(_) => fluid::Remedy::Shifting {
                    inverse_w_dx: 1.0 / core.kernel.w(case.dx),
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
    pub(super) fn set_wall_velocities(&mut self, core: &mut Core<D>) {
        if let FluidWalls::Surfaces(walls) = &mut self.walls
            && walls.time_dependent
            && walls.motion.is_none()
        {
            walls.set_motion(&core.case, &mut core.particles, core.time + self.step_dt);
        }
    }

    /// The wall and buffer particles' records from their current positions and velocities,
    /// with the pressures (raised by the pressure gradient's background pressure) and
    /// densities of the last extrapolation: what the continuity pass reads of them.
    pub(super) fn refresh_wall_records(&mut self, core: &mut Core<D>) {
        let (p, p_b) = (&core.particles, core.case.background_pressure);
        let boundary = p.sections().boundary();
        self.records[boundary.clone()]
            .par_iter_mut()
            .zip(boundary)
            .for_each(|(r, j)| {
                *r = fluid::FluidRecord::fluid(p.x[j], p.v[j], p.mass[j], p.rho[j], p.p[j] + p_b);
            });
    }

    /// The first pass: d rho/dt of the fluid (continuity and density diffusion) from the
    /// current records and lists.
    pub(super) fn density_rates(&mut self, core: &mut Core<D>) {
        let n = core.particles.n_material;
        if core.case.density_diffusion > 0.0
            && core.case.density_diffusion_model == DensityDiffusionModel::Antuono
        {
            let mut gradients = std::mem::take(&mut self.density_gradients);
            gradients.resize(n, [0.0; D]);
            let p = &core.particles;
            crate::physics::terms::renormalised_density_gradients(
                &p.x,
                &p.mass,
                &p.rho,
                &core.neighbors,
                &core.kernel,
                &mut gradients,
            );
            self.density_gradients = gradients;
        }
        let mut rates = std::mem::take(&mut core.particles.density_rate);
        self.fluid_pairs(core).density_rates(&mut rates[..n]);
        core.particles.density_rate = rates;
    }

    /// EDAC's pass (src/physics/terms/edac.rs) at the current records; nothing under the
    /// equation of state.
    pub(super) fn pressure_rates(&mut self, core: &mut Core<D>) {
        let Pressure::Edac { alpha } = core.case.pressure else {
            return;
        };
        let c0 = core.case.material.sound_speed;
        let edac = EdacPressure {
            sound_speed_squared: c0 * c0,
            damping: alpha * core.kernel.h * c0 / 8.0,
            support_radius: core.kernel.support_radius(),
        };
        let n = core.particles.n_material;
        let mut rates = std::mem::take(&mut self.pressure_rates);
        rates.resize(n, fluid::PressureRates::ZERO);
        self.fluid_pairs(core).pressure_rates(&edac, &mut rates);
        self.pressure_rates = rates;
    }

    /// The second pass: wall extrapolation and the wall records from the fluid's current
    /// pressures and velocities, then dv/dt of the fluid (Eq. 5).
    pub(super) fn accelerations(&mut self, core: &mut Core<D>) {
        match &mut self.walls {
            FluidWalls::Box(walls) => {
                crate::boundary::wall_state::extrapolate_wall_pressure(
                    &mut core.particles,
                    &core.neighbors,
                    &core.kernel,
                    &self.eos,
                    &self.body_force,
                );
                fluid::pack_walls(
                    &core.particles,
                    walls,
                    core.case.background_pressure,
                    &mut self.records,
                    &mut self.wall_records,
                );
            }
            FluidWalls::Surfaces(walls) => {
                walls.extrapolate(
                    &mut core.particles,
                    &core.neighbors,
                    &core.kernel,
                    &self.eos,
                    &self.body_force,
                );
                wall::pack_surface_walls(
                    &core.particles,
                    walls,
                    core.case.background_pressure,
                    &mut self.records,
                    &mut self.wall_records,
                );
            }
        }
        let n = core.particles.n_material;
        let mut acceleration = std::mem::take(&mut core.particles.acceleration);
        let mut fell_back = std::mem::take(&mut self.fell_back);
        // What the remedy's sums go to: a~ (a field), or shifting's gradients (scratch).
        let mut remedy_out = match core.case.disorder {
            Disorder::None => Vec::new(),
            Disorder::Shifting(_) => {
                let mut gradients = std::mem::take(&mut self.remedy);
                gradients.resize(n, [0.0; D]);
                gradients
            }
            Disorder::TransportVelocity(_) => {
                self.remedy.resize(n, [0.0; D]);
                std::mem::take(&mut core.particles.transport_acceleration)
            }
        };
        self.pair_speed = match self.fluid_step {
            FluidStep::Verlet => self.fluid_pairs(core).accelerations(
                &mut acceleration[..n],
                &mut fell_back[..n],
                &mut remedy_out,
            ),
            FluidStep::KickDriftKick => {
                let mut drho = std::mem::take(&mut core.particles.density_rate);
                let pairs = self.fluid_pairs(core);
                let speed =
                    pairs.rates(&mut drho[..n], &mut acceleration[..n], &mut fell_back[..n]);
                core.particles.density_rate = drho;
                speed
            }
        };
        if core.case.viscous_laplacian == ViscousLaplacian::SecondOrder {
            crate::physics::terms::viscosity::add_second_order_viscosity(
                core.case.scheme,
                self.dynamic_viscosity(core),
                &core.particles,
                (&self.records, &self.wall_records),
                &core.neighbors,
                &core.kernel,
                &mut acceleration[..n],
                &mut fell_back[..n],
            );
        }
        if let (Some(heat), FluidWalls::Surfaces(walls)) = (&self.thermal, &self.walls) {
            wall::set_wall_temperatures(
                &core.case,
                &mut core.particles,
                &walls.surface,
                &core.neighbors,
                &core.kernel,
            );
            let mut rates = std::mem::take(&mut core.particles.temperature_rate);
            thermal::temperature_rates(
                heat,
                &core.particles,
                &core.neighbors,
                &core.kernel,
                &mut rates,
            );
            core.particles.temperature_rate = rates;
            thermal::add_buoyancy(
                heat,
                &core.particles.temperature[..n],
                &mut acceleration[..n],
            );
        }
        if matches!(core.case.pressure, Pressure::Edac { .. }) {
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
        core.particles.acceleration = acceleration;
        self.fell_back = fell_back;
        match core.case.disorder {
            Disorder::None => {}
            Disorder::Shifting(_) => self.remedy = remedy_out,
            Disorder::TransportVelocity(_) => core.particles.transport_acceleration = remedy_out,
        }
        if core.case.scheme == Scheme::Fpm {
            core.scheme_fallbacks += self.fell_back.iter().filter(|f| **f).count() as u64;
        }
        self.rigid_reactions(core);
        self.elastic_reactions(core);
    }

    /// mu = rho0 nu of the fluid.
    pub(super) fn dynamic_viscosity(&self, core: &Core<D>) -> f64 {
        core.case.material.density * core.case.material.kinematic_viscosity
    }

    /// The step of Monaghan & Kos 1999 from the current rates (`time.adaptive`),
    ///   dt = cfl min(min_i sqrt(h / |a_i|), h / (c0 + max_ij |h v_ij . r_ij / (r^2 + eta^2)|)),
    /// and the viscous limit cfl 0.5 h^2 / nu of the fixed step (`integrate::stable_dt`).
    pub fn adaptive_dt(&self, core: &Core<D>) -> f64 {
        let case = &core.case;
        let h = core.kernel.h;
        let force = if self.max_acceleration > 0.0 {
            (h / self.max_acceleration).sqrt()
        } else {
            f64::INFINITY
        };
        let acoustic = h / (case.material.sound_speed + self.pair_speed);
        case.time.cfl
            * force
                .min(acoustic)
                .min(crate::solver::integrate::viscous_limit(case))
                .min(crate::solver::integrate::thermal_limit(case))
    }
}

#[cfg(test)]
mod tests {
    use super::super::Simulation;
    use super::super::testing::case;

    /// Poiseuille's channel from rest: the fluid far from the walls feels the body force alone
    /// in the first steps (a uniform velocity has no viscous stress, a uniform density no
    /// pressure gradient), so its velocity is F t; the walls hold the fluid next to them back.
    #[test]
    fn the_channel_centre_accelerates_at_the_body_force() {
        let channel = case("poiseuille", &[]);
        let (dt, _) = crate::solver::integrate::chosen_dt(&channel);
        let mut sim = Simulation::<2>::new(&channel).unwrap();
        let steps = 3;
        for _ in 0..steps {
            sim.advance(dt).unwrap();
        }
        let (p, force) = (&sim.particles, channel.body_force[0]);
        let expected = steps as f64 * dt * force;
        let mid = 0.5 * channel.domain.extent(1);
        for i in 0..p.n_material {
            let u = p.v[i][0];
            if (p.x[i][1] - mid).abs() < 0.25 * mid {
                assert!(
                    (u / expected - 1.0).abs() < 1e-12,
                    "u {u} against F t {expected}"
                );
                assert_eq!(p.v[i][1], 0.0);
            }
        }
        let wall_side = (0..p.n_material)
            .filter(|&i| p.x[i][1] < channel.dx)
            .map(|i| p.v[i][0])
            .fold(f64::INFINITY, f64::min);
        assert!(
            wall_side < expected,
            "next to the wall {wall_side} against {expected}"
        );
    }

    /// The two fluid steps are two integrators of the same equations: on the viscous channel,
    /// where both are stable, they agree to the step's truncation error, far below the
    /// discretisation error (0.18 % on PySPH's channel by either, docs/validation.md).
    #[test]
    fn both_steps_agree_on_the_viscous_channel() {
        let run = |integrator: &str| {
            let set = format!("time.integrator=\"{integrator}\"");
            let channel = case("poiseuille-pysph", &[set.as_str()]);
            let (dt, _) = crate::solver::integrate::chosen_dt(&channel);
            let mut sim = Simulation::<2>::new(&channel).unwrap();
            assert_eq!(sim.fluid().unwrap().fluid_step.name(), integrator);
            for _ in 0..400 {
                sim.advance(dt).unwrap();
            }
            sim.particles.clone()
        };
        let (kdk, verlet) = (run("kick-drift-kick"), run("verlet"));
        let n = kdk.n_material;
        let peak = (0..n).map(|i| verlet.v[i][0]).fold(0.0, f64::max);
        assert!(peak > 0.0);
        let largest = (0..n)
            .map(|i| (kdk.v[i][0] - verlet.v[i][0]).abs())
            .fold(0.0, f64::max);
        assert!(
            largest < 1e-6 * peak,
            "{largest:e} against the peak {peak:e}"
        );
        assert!(largest > 0.0, "two integrators, not one");
        let density = (0..n)
            .map(|i| (kdk.rho[i] - verlet.rho[i]).abs())
            .fold(0.0, f64::max);
        assert!(density < 1e-9, "rho differs by {density:e}");
    }
}
