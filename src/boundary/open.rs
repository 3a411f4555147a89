//! Open boundaries (inflow and outflow; docs/open-boundaries.md), after Tafuni, Dominguez,
//! Vacondio & Crespo 2018, simplified.
//!
//! A buffer is a box of boundary particles outside one side of the domain (`Case::buffers`),
//! at least the kernel support thick. Its particles are neighbours of the fluid (the fluid's
//! sums include them, as they include walls, with their own velocity in the viscous term) but
//! the fluid equations do not evolve them:
//!
//! - inflow: velocity prescribed (the body's expressions at the particle's position and t),
//!   pressure from the fluid with zero gradient along the normal: the fluid's pressure at the
//!   particle's mirror point across the inner face, interpolated exactly for linear fields
//!   (src/physics/approx/mls.rs; the Shepard average where too few fluid particles are near);
//! - outflow: velocity from the fluid with zero normal gradient (the same interpolation at the
//!   mirror point), pressure prescribed;
//!
//! both with the density the equation of state gives for their pressure, and both move with
//! their velocity (explicit Euler, one step behind the fluid's kick).
//!
//! After each good step (`exchange`): an inflow particle past the inner face becomes fluid (same
//! id), and a new inflow particle with a fresh id (a counter, never reused) takes its place one
//! buffer thickness behind it; a fluid particle past an outflow's inner face becomes an outflow
//! particle; an outflow particle past the outer face is removed and counted (`removed`), as are an
//! inflow particle pushed out of the back of its buffer and a buffer particle out through one of
//! its buffer's side faces. Particles are stored fluid first, then
//! walls, then buffer particles (`first_buffer`).
//!
//! A non-reflecting outflow (`body.non_reflecting`) lets the fluid's sound waves out. Held
//! exactly, a pressure reflects every wave that reaches it (inverted), and so does a prescribed
//! velocity (upright): a channel between an inflow and an outflow rings at its quarter-wave modes
//! (2k + 1) c0 / 4L, with nothing but viscosity to damp them. Along the outward normal n, a
//! plane sound wave going out has p' = rho0 c0 u'_n and one coming in p' = -rho0 c0 u'_n; the
//! outflow holds the incoming one at zero (Thompson 1987's characteristic condition), in Rudy &
//! Strikwerda 1980's partially reflecting form, which pulls the mean back to `pressure`: the
//! pressure P its particles hold follows the fluid's mean outward velocity U over the inner
//! face,
//!
//! dP/dt = rho0 c0 dU/dt - K (P - p_out), K = sigma c0 / L,
//!
//! sigma = 0.25 (`RELAXATION`), L the domain's length along n. Steady, P = p_out. U is the mean
//! at fixed probe points dx apart on the inner face (a mean over the buffer's particles would
//! jump as they come and go), interpolated as at the mirror points. The mean velocity over a
//! section of an incompressible flow is its flux, which eddies crossing it do not change, so
//! the condition sees the sound in the flow and not its vortices. An inflow stays reflecting:
//! the same condition there lets its velocity fall by the rise of the inlet's pressure over
//! rho0 c0 until K pulls it back (3 % of the mean flow over t = 2-4 s in the Re = 20 cylinder
//! channel at 10 particles across, measured).

use rayon::prelude::*;

use crate::base::vector::Vector;
use crate::boundary::wall::FluidAt;
use crate::case::{Buffer, Case, OpenFlow};
use crate::kernel::SmoothingKernel;
use crate::physics::eos::Eos;
use crate::store::neighbors::NeighborList;
use crate::store::particles::{Kind, Particles};

/// What a checkpoint keeps of the open boundaries: the counters, and the particle set as it
/// stands (ids come and go), every particle in id order.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct OpenState {
    pub next_id: usize,
    pub created: u64,
    pub removed: u64,
    /// In id order: each particle's id, whether it is fluid (else boundary: wall or buffer),
    /// its body and its mass.
    pub id: Vec<usize>,
    pub fluid: Vec<bool>,
    pub body: Vec<u16>,
    pub mass: Vec<f64>,
    /// Per buffer: a non-reflecting outflow's state (once started), else None.
    pub characteristic: Vec<Option<Characteristic>>,
}

/// A non-reflecting outflow's state at the end of a step (module doc).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Characteristic {
    /// The pressure its particles hold, Pa.
    pub pressure: f64,
    /// The fluid's mean outward velocity over the inner face it was set from, m/s.
    pub face_velocity: f64,
    /// When, s.
    pub time: f64,
}

/// sigma of K = sigma c0 / L, how fast a non-reflecting outflow pulls its pressure back (module doc):
/// Rudy & Strikwerda 1980 found about 0.27 best; Poinsot & Lele 1992 use 0.25.
pub const RELAXATION: f64 = 0.25;

/// The open boundaries of a flow.
#[derive(Debug, Clone)]
pub struct OpenBoundaries<const D: usize> {
    buffers: Vec<Buffer>,
    /// Per body: its buffer (index into `buffers`), or None.
    of_body: Vec<Option<usize>>,
    /// Per buffer: its bounds (the box).
    bounds: Vec<(Vector<D>, Vector<D>)>,
    /// The next id a created particle takes.
    pub next_id: usize,
    /// Inflow particles created, and particles removed past an outflow, so far.
    pub created: u64,
    pub removed: u64,
    /// Per buffer: the probe points on its inner face (a non-reflecting outflow's only).
    probes: Vec<Vec<Vector<D>>>,
    /// Per buffer: a non-reflecting outflow's state at the last good step, and at the step in
    /// progress (taken by `commit` once it is good).
    characteristic: Vec<Option<Characteristic>>,
    trial: Vec<Option<Characteristic>>,
}

impl<const D: usize> OpenBoundaries<D> {
    /// The open boundaries of `case` (None without any), for a store of `particles` whose
    /// buffer section (`Particles::buffers`) holds the buffers' particles.
    pub fn new(case: &Case, particles: &Particles<D>) -> Option<Self> {
        if case.buffers.is_empty() {
            return None;
        }
        let mut of_body = vec![None; case.bodies.len()];
        for (k, b) in case.buffers.iter().enumerate() {
            of_body[b.body] = Some(k);
        }
        let bounds = case
            .buffers
            .iter()
            .map(|b| {
                let (lo, hi) = case.bodies[b.body].shape.bounds();
                (
                    std::array::from_fn(|k| lo[k]),
                    std::array::from_fn(|k| hi[k]),
                )
            })
            .collect();
        let probes = case
            .buffers
            .iter()
            .zip(&bounds)
            .map(|(b, bounds)| face_probes(case, b, bounds))
            .collect();
        Some(OpenBoundaries {
            buffers: case.buffers.clone(),
            of_body,
            bounds,
            next_id: particles.id.iter().max().map_or(0, |m| m + 1),
            created: 0,
            removed: 0,
            probes,
            characteristic: vec![None; case.buffers.len()],
            trial: vec![None; case.buffers.len()],
        })
    }

    /// The step in progress was good: its non-reflecting outflows' states are the ones the
    /// next step starts from.
    pub fn commit(&mut self) {
        self.characteristic.clone_from(&self.trial);
    }

    /// The pressure each non-reflecting outflow holds at time t (module doc), from the fluid's
    /// mean outward velocity over its inner face; None for a reflecting buffer. A buffer's
    /// first call starts it at its `pressure`.
    #[allow(clippy::too_many_arguments)]
    fn outflow_pressures(
        &mut self,
        case: &Case,
        fluid: &FluidAt<D>,
        p_fluid: &[f64],
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        eos: &Eos,
        t: f64,
    ) -> Vec<Option<f64>> {
        let mut weights = Vec::new();
        let mut held = vec![None; self.buffers.len()];
        for (k, buffer) in self.buffers.iter().enumerate() {
            let Some(OpenFlow::Pressure(p_out)) = case.bodies[buffer.body].open else {
                continue;
            };
            if !buffer.non_reflecting {
                continue;
            }
            let (mut sum, mut count) = (0.0, 0usize);
            for probe in &self.probes[k] {
                if let Some((_, v)) =
                    fluid.values_at(p_fluid, probe, neighbors, kernel, &mut weights)
                {
                    sum -= buffer.inward() * v[buffer.axis];
                    count += 1;
                }
            }
            let face_velocity = sum / count.max(1) as f64;
            let last = *self.characteristic[k].get_or_insert(Characteristic {
                pressure: p_out,
                face_velocity,
                time: t,
            });
            let relaxation = RELAXATION * eos.c0 / case.domain.extent(buffer.axis);
            // Rudy & Strikwerda 1980: dP/dt = rho0 c0 dU/dt - K (P - p_out)
            let pressure = last.pressure + eos.rho0 * eos.c0 * (face_velocity - last.face_velocity)
                - relaxation * (t - last.time) * (last.pressure - p_out);
            self.trial[k] = Some(Characteristic {
                pressure,
                face_velocity,
                time: t,
            });
            held[k] = Some(pressure);
        }
        held
    }

    /// The index of the first buffer particle.
    pub fn first_buffer(&self, p: &Particles<D>) -> usize {
        p.buffers().start
    }

    fn buffer_of(&self, p: &Particles<D>, b: usize) -> &Buffer {
        &self.buffers[self.of_body[p.body[b] as usize].expect("a buffer particle")]
    }

    /// The starting state of the buffer particles: inflow at the prescribed velocity at t = 0,
    /// outflow at rest, each at the pressure it has before the fluid is read (inflow 0, outflow
    /// its own) and the density of that pressure.
    pub fn start(&self, case: &Case, p: &mut Particles<D>, eos: &Eos) {
        for b in self.first_buffer(p)..p.len() {
            let body = &case.bodies[self.buffer_of(p, b).body];
            let pressure = match body.open.as_ref().expect("an open body") {
                OpenFlow::Velocity(u) => {
                    p.v[b] = velocity_at(u, &p.x[b], 0.0);
                    0.0
                }
                OpenFlow::Pressure(p_out) => *p_out,
            };
            p.p[b] = pressure;
            p.rho[b] = eos.density(pressure);
        }
    }

    /// Moves the buffer particles by `dt` with the velocities of the last good state
    /// (`previous`), wrapped across periodic sides; whether one has moved past the lists'
    /// displacement limit.
    pub fn move_buffers(
        &self,
        case: &Case,
        p: &mut Particles<D>,
        previous: &Particles<D>,
        dt: f64,
        neighbors: &NeighborList<D>,
    ) -> bool {
        let first = self.first_buffer(p);
        let wrap = crate::store::domain::PeriodicWrap::<D>::of(case);
        p.x[first..]
            .par_iter_mut()
            .zip(p.v[first..].par_iter_mut())
            .enumerate()
            .map(|(w, (x, v))| {
                let b = first + w;
                *v = previous.v[b];
                *x = wrap.apply(std::array::from_fn(|k| previous.x[b][k] + dt * v[k]));
                neighbors.has_moved_too_far(b, x)
            })
            .reduce(|| false, |a, b| a | b)
    }

    /// Velocity, pressure and density of every buffer particle at time t (module doc), from
    /// the fluid's current positions, velocities and pressures.
    pub fn set_states(
        &mut self,
        case: &Case,
        p: &mut Particles<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        eos: &Eos,
        t: f64,
    ) {
        let n = p.n_material;
        let first = self.first_buffer(p);
        let (x, id, mass, body) = (&p.x, &p.id, &p.mass, &p.body);
        let (v_rest, v_buffer) = p.v.split_at_mut(first);
        let (p_rest, p_buffer) = p.p.split_at_mut(first);
        let (rho_rest, rho_buffer) = p.rho.split_at_mut(first);
        let (v_fluid, p_fluid, rho_fluid) = (&v_rest[..n], &p_rest[..n], &rho_rest[..n]);
        let fluid = FluidAt {
            x,
            id,
            mass,
            rho: rho_fluid,
            v: v_fluid,
        };
        let held = self.outflow_pressures(case, &fluid, p_fluid, neighbors, kernel, eos, t);
        v_buffer
            .par_iter_mut()
            .zip(p_buffer.par_iter_mut())
            .zip(rho_buffer.par_iter_mut())
            .enumerate()
            .for_each(|(w, ((v, pressure), rho))| {
                let b = first + w;
                let k = self.of_body[body[b] as usize].expect("a buffer");
                let buffer = &self.buffers[k];
                // The mirror point across the inner face.
                let mut mirror = x[b];
                mirror[buffer.axis] -= 2.0 * buffer.inside(&x[b]) * buffer.inward();
                let mut weights = Vec::new();
                let found = fluid.values_at(p_fluid, &mirror, neighbors, kernel, &mut weights);
                match case.bodies[buffer.body]
                    .open
                    .as_ref()
                    .expect("an open body")
                {
                    OpenFlow::Velocity(u) => {
                        *v = velocity_at(u, &x[b], t);
                        if let Some((p_mirror, _)) = found {
                            *pressure = p_mirror;
                        }
                    }
                    OpenFlow::Pressure(p_out) => {
                        if let Some((_, v_mirror)) = found {
                            *v = v_mirror;
                        }
                        *pressure = held[k].unwrap_or(*p_out);
                    }
                }
                *rho = eos.density(*pressure);
            });
    }

    /// The role changes of a good step (module doc); whether the particle set changed (then
    /// every per-particle array of the simulation must follow `p` and the lists be rebuilt).
    pub fn exchange(&mut self, case: &Case, p: &mut Particles<D>) -> bool {
        let n = p.n_material;
        let first = self.first_buffer(p);
        // (id, index) of the fluid particles entering an outflow buffer, with its body.
        let mut to_buffer: Vec<(usize, usize, u16)> = Vec::new();
        for i in 0..n {
            for (k, buffer) in self.buffers.iter().enumerate() {
                let outflow = matches!(case.bodies[buffer.body].open, Some(OpenFlow::Pressure(_)));
                if outflow && buffer.inside(&p.x[i]) < 0.0 && self.laterally_in(k, &p.x[i]) {
                    to_buffer.push((p.id[i], i, buffer.body as u16));
                    break;
                }
            }
        }
        let mut to_fluid: Vec<(usize, usize)> = Vec::new();
        let mut sources: Vec<(usize, usize)> = Vec::new();
        let mut gone = vec![false; p.len()];
        for b in first..p.len() {
            let k = self.of_body[p.body[b] as usize].expect("a buffer particle");
            let buffer = &self.buffers[k];
            let s = buffer.inside(&p.x[b]);
            let inflow = matches!(case.bodies[buffer.body].open, Some(OpenFlow::Velocity(_)));
            if s >= 0.0 {
                to_fluid.push((p.id[b], b));
                if inflow {
                    sources.push((p.id[b], b));
                }
            } else if s < -buffer.thickness || !self.laterally_in(k, &p.x[b]) {
                // past the outer face, or out through a side face (an outflow particle next
                // to a wall, carried across it by the fluid's velocity at its mirror point)
                gone[b] = true;
            }
        }
        let removed = gone.iter().filter(|g| **g).count();
        if to_buffer.is_empty() && to_fluid.is_empty() && removed == 0 {
            return false;
        }
        to_buffer.sort_unstable();
        to_fluid.sort_unstable();
        sources.sort_unstable();
        for &(_, i, _) in &to_buffer {
            gone[i] = true;
        }
        for &(_, b) in &to_fluid {
            gone[b] = true;
        }
        // New particle k is old particle order[k]; the created ones copy their source.
        let mut order: Vec<usize> = (0..n).filter(|&i| !gone[i]).collect();
        order.extend(to_fluid.iter().map(|&(_, b)| b));
        let n_material = order.len();
        order.extend(n..first);
        order.extend((first..p.len()).filter(|&b| !gone[b]));
        let entering = order.len();
        order.extend(to_buffer.iter().map(|&(_, i, _)| i));
        let created = order.len();
        order.extend(sources.iter().map(|&(_, b)| b));
        p.gather(&order, n_material);
        for k in n_material - to_fluid.len()..n_material {
            p.kind[k] = Kind::Fluid;
            p.acceleration[k] = [0.0; D];
        }
        for (k, &(_, _, body)) in (entering..created).zip(&to_buffer) {
            p.kind[k] = Kind::Boundary;
            p.body[k] = body;
        }
        for k in created..p.len() {
            let buffer = self.buffer_of(p, k);
            let (axis, step) = (buffer.axis, buffer.inward() * buffer.thickness);
            p.x[k][axis] -= step;
            p.id[k] = self.next_id;
            self.next_id += 1;
            p.kind[k] = Kind::Boundary;
        }
        for k in entering..p.len() {
            if !p.shift.is_empty() {
                p.shift[k] = [0.0; D];
            }
            if !p.lambda.is_empty() {
                p.lambda[k] = 1.0;
                p.free_surface[k] = 0.0;
            }
        }
        self.created += sources.len() as u64;
        self.removed += removed as u64;
        true
    }

    /// Whether x lies within buffer k's box across its side (on every axis but its own).
    fn laterally_in(&self, k: usize, x: &Vector<D>) -> bool {
        let (lo, hi) = &self.bounds[k];
        let axis = self.buffers[k].axis;
        (0..D).all(|a| a == axis || (x[a] >= lo[a] && x[a] <= hi[a]))
    }

    /// What a checkpoint keeps (see `OpenState`).
    pub fn state(&self, p: &Particles<D>) -> OpenState {
        let index = p.index_of_id();
        OpenState {
            next_id: self.next_id,
            created: self.created,
            removed: self.removed,
            id: index.iter().map(|&i| p.id[i]).collect(),
            fluid: index.iter().map(|&i| i < p.n_material).collect(),
            body: index.iter().map(|&i| p.body[i]).collect(),
            mass: index.iter().map(|&i| p.mass[i]).collect(),
            characteristic: self.characteristic.clone(),
        }
    }

    /// Rebuilds the particle set of a saved state in `p` (fluid, then walls, then buffers, each
    /// in id order), its fields zero until the saved fields are restored; the counters too.
    pub fn restore(&mut self, s: &OpenState, p: &mut Particles<D>) -> Result<(), String> {
        let count = s.id.len();
        if s.fluid.len() != count || s.body.len() != count || s.mass.len() != count {
            return Err("its open-boundary particle lists differ in length".into());
        }
        let is_buffer = |body: u16| {
            self.of_body
                .get(body as usize)
                .ok_or_else(|| {
                    format!("it has a particle of body {body}, which this case does not have")
                })
                .map(|b| b.is_some())
        };
        let mut fluid = Vec::new();
        let mut walls = Vec::new();
        let mut buffers = Vec::new();
        for k in 0..count {
            if s.fluid[k] {
                fluid.push(k);
            } else if is_buffer(s.body[k])? {
                buffers.push(k);
            } else {
                walls.push(k);
            }
        }
        if walls.len() != p.n_walls {
            return Err(format!(
                "it has {} wall particles; this case has {}",
                walls.len(),
                p.n_walls
            ));
        }
        let mut q = Particles::<D>::default();
        for &k in fluid.iter().chain(&walls).chain(&buffers) {
            if s.fluid[k] {
                q.push(Kind::Fluid, [0.0; D], s.mass[k], 0.0, 0.0);
            } else if is_buffer(s.body[k])? {
                q.push_buffer([0.0; D], s.mass[k], 0.0, 0.0, s.body[k]);
            } else {
                q.push(Kind::Boundary, [0.0; D], s.mass[k], 0.0, 0.0);
            }
            let last = q.len() - 1;
            q.id[last] = s.id[k];
            q.body[last] = s.body[k];
        }
        if s.characteristic.len() != self.buffers.len() {
            return Err(format!(
                "it has the states of {} open boundaries; this case has {}",
                s.characteristic.len(),
                self.buffers.len()
            ));
        }
        *p = q;
        self.characteristic.clone_from(&s.characteristic);
        self.trial.clone_from(&s.characteristic);
        self.next_id = s.next_id;
        self.created = s.created;
        self.removed = s.removed;
        Ok(())
    }
}

impl<const D: usize> FluidAt<'_, D> {
    /// The fluid's pressure and velocity at `point`, interpolated exactly for linear fields
    /// (`weights_at`); None where no fluid particle is within the support. A point next to a
    /// wall has fluid on one side only, where the linear fit extrapolates and can overshoot
    /// (outflow particles at 5-7 m/s in a flow of 0.5 m/s at the floor of the Re = 100
    /// channel): each value is limited to the range of those it is made from, as a slope
    /// limiter keeps a reconstruction within its neighbours' values.
    fn values_at(
        &self,
        pressure: &[f64],
        point: &Vector<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        weights: &mut Vec<(usize, f64)>,
    ) -> Option<(f64, Vector<D>)> {
        if !self.weights_at(point, neighbors, kernel, weights) {
            return None;
        }
        let (mut sum_p, mut sum_v) = (0.0, [0.0; D]);
        let (mut p_range, mut v_range) = ((f64::MAX, f64::MIN), [(f64::MAX, f64::MIN); D]);
        let widen = |r: &mut (f64, f64), value: f64| *r = (r.0.min(value), r.1.max(value));
        for &(f, c) in weights.iter() {
            sum_p += c * pressure[f];
            widen(&mut p_range, pressure[f]);
            for k in 0..D {
                sum_v[k] += c * self.v[f][k];
                widen(&mut v_range[k], self.v[f][k]);
            }
        }
        let v = std::array::from_fn(|k| sum_v[k].clamp(v_range[k].0, v_range[k].1));
        Some((sum_p.clamp(p_range.0, p_range.1), v))
    }
}

/// Probe points dx apart over buffer `b`'s inner face, within the domain across it, where a
/// non-reflecting outflow takes the fluid's mean velocity; none for any other buffer.
fn face_probes<const D: usize>(
    case: &Case,
    b: &Buffer,
    (lo, hi): &(Vector<D>, Vector<D>),
) -> Vec<Vector<D>> {
    if !b.non_reflecting {
        return Vec::new();
    }
    let dx = case.dx;
    // Points per lateral axis (1 along the buffer's own), and their first coordinates.
    let count: [usize; D] = std::array::from_fn(|a| {
        if a == b.axis {
            1
        } else {
            let from = lo[a].max(case.domain.min[a]);
            let to = hi[a].min(case.domain.max[a]);
            ((to - from) / dx + 1e-9).floor().max(0.0) as usize
        }
    });
    let start: Vector<D> = std::array::from_fn(|a| {
        if a == b.axis {
            b.face
        } else {
            lo[a].max(case.domain.min[a]) + 0.5 * dx
        }
    });
    let total: usize = count.iter().product();
    (0..total)
        .map(|mut index| {
            std::array::from_fn(|a| {
                let along = index % count[a];
                index /= count[a];
                start[a] + along as f64 * dx
            })
        })
        .collect()
}

/// The inflow velocity at x and time t.
fn velocity_at<const D: usize>(u: &[crate::expr::Expr], x: &Vector<D>, t: f64) -> Vector<D> {
    let at = [x[0], x[1], if D == 3 { x[2] } else { 0.0 }, t];
    std::array::from_fn(|k| u[k].eval(&at))
}
