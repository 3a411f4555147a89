//! What each observer kind measures, from the simulation's current state.
//!
//! - point, line: the quantities interpolated at a point by linear moving least squares
//!   (src/physics/approx/mls.rs) from every particle around it, material and boundary, exact for
//!   linear fields up to and onto the walls. Each boundary particle carries the value that
//!   continues its field across the wall (`values_of`): the velocity 2 v_w - v(x_m) of the
//!   no-slip mirror rule (Morris, Fox & Zhu 1997 in general form; x_m its mirror point in the
//!   fluid, v_w the wall's velocity at its surface point), or at a free-slip wall v(x_m) with
//!   its normal part reflected; the pressure and density extrapolated from the fluid (Adami,
//!   Hu & Adams 2012); the temperature of the heat boundary's mirror rule. A linear field that
//!   meets the wall's condition (a Couette shear, a solid-body turn in a turning drum, a
//!   conduction profile between walls at their temperatures) is then exact at every point,
//!   with the support full up to the wall instead of one-sided. For a field with curvature
//!   f'', the linear fit errs by about f'' sigma^2 / 2 where its support is full (sigma^2 the
//!   kernel's second moment); with the walls that error falls from the interior's to nearly 0
//!   at the wall, where the material alone extrapolates and errs by more (a parabolic channel
//!   profile at dx = h: 1.6e-4 at the wall against 7.6e-3, the interior's 4.8e-3;
//!   tests/observers.rs). Between 0.4 and 2 dx off the wall the one-sided fit of the material
//!   alone happens to err less, its extrapolating weights cancelling part of f'' sigma^2 / 2;
//! - force: the force and torque of the fluid on a wall body, per metre of depth in 2D, by
//!   one of two measures (`ForceMeasure`):
//!   - surface: the surface integral of the fluid's stress sigma = -p I + mu (grad v +
//!     grad v^T) over the body's surface, grad v fitted at the surface points by quadratic
//!     moving least squares from the fluid, p by the linear fit of `at_point` from the fluid
//!     and the walls (`pressure_at`). (Summing Morris's pair forces instead gives the
//!     traction mu dv/dn of the Laplacian form, which misses mu (grad v)^T n: 33 % of the
//!     torque on Taylor-Couette's rotor, where the surface turns.)
//!   - balance: the fluid's momentum balance in a band around a wall at rest
//!     (`force_balance`), which takes the stress only where the fields are the interior's and
//!     near the wall only the particles' accelerations.
//! - nusselt: Nu = q L / (k delta_t), q = Q / A the mean heat flux from a wall body into the
//!   fluid: Q the heat the conduction term moves from the body's particles into the fluid's,
//!   sum over fluid i and wall particles b of V_i V_b 2 k (T_i - T_b) F_ib (src/physics/
//!   thermal.rs: what the step moves), and A the wetted surface, dx^(D-1) per particle of the
//!   body's first layer (depth < dx) whose surface point lies in the domain and that has a
//!   fluid neighbour (exact for a flat wall on the lattice, as the heated cavity's; an
//!   estimate on curved walls).
//! - energy: kinetic sum m |v|^2 / 2 and potential sum m (-g . x) over the fluid, g the
//!   gravity (`forces.gravity`); in an elastic case over the elastic bodies, with their strain
//!   energy sum V0 Psi(F) (src/structure/elastic.rs).
//! - displacement: x - X of the elastic particle whose reference position X is nearest to a
//!   point.
//! - front: the largest coordinate of any fluid particle along an axis.
//! - height: the free surface above a point along -g, where the fluid's kernel sum
//!   sum_j V_j W(|q - x_j|) along the vertical line through it falls to 1/2 (a full support
//!   gives 1, the surface half of it), as DualSPHysics's gauges find it.

use crate::base::vector::{Vector, cross, dot, from_slice};
use crate::boundary::wall::FluidAt;
use crate::case::{ForceMeasure, Observer, ObserverKind};
use crate::physics::approx::mls;
use crate::solver::{FluidWalls, Simulation};
use crate::store::particles::{Particles, Section};

/// One row of values (several for a line), in the order of `super::columns`.
pub fn measure<const D: usize>(sim: &Simulation<D>, o: &Observer) -> Vec<Vec<f64>> {
    match &o.kind {
        ObserverKind::Point { at } => vec![at_point(sim, &from_slice(at), &o.quantities)],
        ObserverKind::Line { from, to, points } => {
            let (a, b): (Vector<D>, Vector<D>) = (from_slice(from), from_slice(to));
            let length = crate::base::vector::norm(&crate::base::vector::sub(&b, &a));
            (0..*points)
                .map(|i| {
                    let f = i as f64 / (*points - 1) as f64;
                    let x: Vector<D> = std::array::from_fn(|k| a[k] + f * (b[k] - a[k]));
                    let mut row = vec![f * length];
                    row.extend(x);
                    row.extend(at_point(sim, &x, &o.quantities));
                    row
                })
                .collect()
        }
        ObserverKind::Force {
            body,
            center,
            measure,
        } => vec![match measure {
            ForceMeasure::Surface => force(sim, *body, &from_slice(center)),
            ForceMeasure::Balance => force_balance(sim, *body, &from_slice(center)),
        }],
        ObserverKind::Nusselt {
            body,
            length,
            delta_t,
        } => vec![vec![nusselt(sim, *body, *length, *delta_t)]],
        ObserverKind::Energy => vec![energy(&sim.particles, &from_slice(&sim.case.gravity))],
        ObserverKind::ElasticEnergy => {
            let mut row = energy(&sim.particles, &from_slice(&sim.case.gravity));
            row.push(sim.elastic_bodies().iter().map(|b| b.strain_energy()).sum());
            vec![row]
        }
        ObserverKind::Displacement { body, at, .. } => {
            vec![displacement(sim, *body, &from_slice(at))]
        }
        ObserverKind::Front { axis, .. } => vec![vec![front(&sim.particles, *axis)]],
        ObserverKind::Height { at } => vec![vec![height(sim, &from_slice(at))]],
        ObserverKind::TaylorGreen(vortex) => {
            let (p, n) = (&sim.particles, sim.particles.n_material);
            let closest = closest_pair(sim) / sim.case.dx;
            vec![vortex.row(&p.x[..n], &p.v[..n], sim.time, closest)]
        }
    }
}

/// The smallest distance between two fluid particles (nearest images across periodic sides),
/// from the neighbour lists; infinite with fewer than two.
fn closest_pair<const D: usize>(sim: &Simulation<D>) -> f64 {
    let (p, lists) = (&sim.particles, sim.neighbors());
    let n = p.n_material;
    let mut closest = f64::INFINITY;
    for i in 0..n {
        lists.for_each_neighbor(&p.x, i, |j, _, r2| {
            if j < n {
                closest = closest.min(r2);
            }
        });
    }
    closest.sqrt()
}

/// The quantities at `point`, interpolated exactly for linear fields from every particle
/// within the support, boundary particles with the values `values_of` gives them; NaN where
/// no material particle is near.
fn at_point<const D: usize>(
    sim: &Simulation<D>,
    point: &Vector<D>,
    quantities: &[String],
) -> Vec<f64> {
    let p = &sim.particles;
    let n = p.n_material;
    let kernel = &sim.kernel;
    // In id order (`for_each_near_by_id`): the sums below do not depend on the storage order
    // or the thread count.
    let (mut samples, mut values, mut material) = (Vec::new(), Vec::new(), false);
    sim.neighbors()
        .for_each_near_by_id(&p.x, &p.id, point, kernel.support_radius(), |j, r, r2| {
            if let Some(value) = values_of(sim, j) {
                material |= j < n;
                samples.push((values.len(), r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt())));
                values.push(value);
            }
        });
    let mut weights = Vec::new();
    if !material || mls::linear_weights(&samples, &mut weights) == mls::Fit::Empty {
        return vec![f64::NAN; quantities.len()];
    }
    let sum = |f: &dyn Fn(&Values<D>) -> f64| {
        weights.iter().map(|&(s, c)| c * f(&values[s])).sum::<f64>()
    };
    let v: Vector<D> = std::array::from_fn(|k| sum(&|s| s.v[k]));
    quantities
        .iter()
        .map(|q| match q.as_str() {
            "p" => sum(&|s| s.p),
            "rho" => sum(&|s| s.rho),
            "vx" => v[0],
            "vy" => v[1],
            "vz" => v[D - 1],
            "speed" => crate::base::vector::norm(&v),
            "T" => sum(&|s| s.t),
            other => unreachable!("quantity {other} is checked by the case"),
        })
        .collect()
}

/// The values a particle brings to `at_point`.
struct Values<const D: usize> {
    v: Vector<D>,
    p: f64,
    rho: f64,
    t: f64,
}

/// Particle j's values for `at_point`: a material particle's own; a boundary particle's
/// continue each field across its wall so that a linear field that meets the wall's condition
/// stays exactly linear (module doc):
/// - velocity at a no-slip wall, 2 v_s - v(x_m), v_s the wall's velocity at the particle's
///   surface point and v(x_m) the fluid's at its mirror point x_m (the image of x_b across the
///   surface; across its side's plane at the v1 box walls), interpolated exactly for linear
///   fields: the rule the viscous term sees with `particles.wall_velocity = "mirror"`. With
///   `"adami"` (Shepard u~_b) and `"morris"` (per pair), and at the v1 box walls (Morris's
///   rule per pair), the viscous term sees a velocity that is not one value exact for linear
///   fields; the observers take the mirror value there too. At a free-slip wall v(x_m) with its
///   normal part relative to the wall reflected, v(x_m) - 2 ((v(x_m) - v_s) . n) n: exact for a
///   linear field that meets the wall's condition (the viscous term sees u~_b there).
///   Computed from the current fluid velocities (the viscous term's are the step's
///   half-kicked ones). None where no fluid particle is near x_m: then the particle takes no
///   part.
/// - p and rho: its own, extrapolated from the fluid after each step (Adami, Hu & Adams 2012:
///   exact for a linear pressure whose normal gradient is rho (g - a_w) . n).
/// - T: its own, the heat boundary's mirror rule (2 T_w - T(x_m) at a wall at T_w, Neumann
///   and insulated alike: exact for linear fields that meet it). Heat boundary particles
///   (ghosts) take the velocity, pressure and density they hold; a fluid's walls hold the
///   uniform temperature a fluid has.
fn values_of<const D: usize>(sim: &Simulation<D>, j: usize) -> Option<Values<D>> {
    let p = &sim.particles;
    let n = p.n_material;
    let own = Values {
        v: p.v[j],
        p: p.p[j],
        rho: p.rho[j],
        t: p.temperature[j],
    };
    // Heat boundary particles and the open boundaries' buffer particles hold their own.
    let (Section::Wall(w), Some(walls)) = (p.section(j), sim.fluid_walls()) else {
        return Some(own);
    };
    let fluid = FluidAt {
        x: &p.x,
        id: &p.id,
        mass: &p.mass,
        rho: &p.rho,
        v: &p.v[..n],
    };
    let at = |x: Vector<D>| fluid.velocity_at(&x, sim.neighbors(), &sim.kernel);
    let no_slip = |v_s: &Vector<D>, u: Vector<D>| std::array::from_fn(|k| 2.0 * v_s[k] - u[k]);
    let v = match walls {
        FluidWalls::Box(walls) => {
            let wall = &walls[w];
            let mut mirror = p.x[j];
            mirror[wall.axis] = 2.0 * wall.plane - mirror[wall.axis];
            no_slip(&wall.velocity, at(mirror)?)
        }
        FluidWalls::Surfaces(walls) => {
            let (surface, v_s) = (&walls.surface[w], &walls.surface_velocity[w]);
            let u = at(surface.mirror_point(&p.x[j]))?;
            if walls.slip[w] {
                let normal = &surface.normal;
                let u_n = dot(&crate::base::vector::sub(&u, v_s), normal);
                std::array::from_fn(|k| u[k] - 2.0 * u_n * normal[k])
            } else {
                no_slip(v_s, u)
            }
        }
    };
    Some(Values { v, ..own })
}

/// Nu of wall body `body` (module doc), NaN for a case without walls of any shape.
fn nusselt<const D: usize>(sim: &Simulation<D>, body: usize, length: f64, delta_t: f64) -> f64 {
    let Some(surfaces) = sim.wall_surfaces() else {
        return f64::NAN;
    };
    let p = &sim.particles;
    let n = p.n_material;
    let (kernel, dx) = (&sim.kernel, sim.case.dx);
    let k = sim.case.material.conductivity;
    let eta2 = crate::physics::eta2(kernel.h);
    let domain = &sim.case.domain;
    // An insulated wall takes no part in the conduction (src/physics/thermal.rs).
    let insulated = sim.case.bodies[body]
        .wall
        .as_ref()
        .is_none_or(|w| w.thermal == crate::case::Thermal::Insulated);
    let (mut heat, mut wetted) = (0.0, 0usize);
    for (w, s) in surfaces.iter().enumerate() {
        if s.body as usize != body {
            continue;
        }
        let b = p.wall(w);
        let mut touches = false;
        sim.neighbors().for_each_neighbor(&p.x, b, |i, _, r2| {
            if i < n {
                touches = true;
                if insulated {
                    return;
                }
                let r = r2.sqrt();
                let f_ib = r * kernel.dw_dr(r) / (r2 + eta2);
                let (v_i, v_b) = (p.mass[i] / p.rho[i], p.mass[b] / p.rho[b]);
                heat += v_i * v_b * 2.0 * k * (p.temperature[i] - p.temperature[b]) * f_ib;
            }
        });
        let at = s.surface_point(&p.x[b]);
        let on_domain = (0..D)
            .all(|a| at[a] >= domain.min[a] - 1e-9 * dx && at[a] <= domain.max[a] + 1e-9 * dx);
        if touches && s.depth < dx && on_domain {
            wetted += 1;
        }
    }
    let area = wetted as f64 * dx.powi(D as i32 - 1);
    heat / area * length / (k * delta_t)
}

/// (fx, fy, tz) in 2D, (fx, fy, fz, tx, ty, tz) in 3D: the fluid's force on wall body `body`
/// and its torque about `center` by the surface integral (module doc), NaN for a case without
/// walls of any shape.
fn force<const D: usize>(sim: &Simulation<D>, body: usize, center: &Vector<D>) -> Vec<f64> {
    let columns = if D == 2 { 3 } else { 6 };
    let Some(surfaces) = sim.wall_surfaces() else {
        return vec![f64::NAN; columns];
    };
    let p = &sim.particles;
    let n = p.n_material;
    let (kernel, dx) = (&sim.kernel, sim.case.dx);
    let mu = sim.case.material.density * sim.case.material.kinematic_viscosity;
    let mut wrench = Wrench::new();
    let (mut near, mut samples, mut weights, mut linear) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // The surface integral as a volume integral over the wall's band 0 < d < L:
    //   oint f dA = int f(x_s) phi(d) (A_s / A(d)) dV,  phi(d) = 30/L (d/L)^2 (1 - d/L)^2,
    // phi of unit integral and smooth at both ends, so that the lattice samples the band
    // without the O(1) counting error of a sharp-edged layer (14 % on a circle of 20 dx);
    // A_s / A(d) = (1 - kappa d / (D - 1))^(D - 1), kappa = div n at the particle (exact for
    // circles and spheres).
    let band = sim.case.boundary_layers as f64 * dx;
    for (w, s) in surfaces.iter().enumerate() {
        if s.body as usize != body || s.depth >= band {
            continue;
        }
        let at = s.surface_point(&p.x[p.wall(w)]);
        near.clear();
        sim.neighbors().for_each_near_by_id(
            &p.x,
            &p.id,
            &at,
            kernel.support_radius(),
            |j, r, r2| near.push((j, r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt()))),
        );
        samples.clear();
        samples.extend(near.iter().filter(|s| s.0 < n));
        if mls::quadratic_weights(&samples, kernel.h, &mut weights) == mls::Fit::Empty {
            continue;
        }
        let Some(pressure) = pressure_at(p, &near, &mut linear) else {
            continue;
        };
        let sigma = fluid_stress(mu, pressure, &velocity_gradient(&p.v, &weights));
        // The fluid's stress on the wall, whose outward normal is -n: t = -sigma n.
        let q = s.depth / band;
        let phi = 30.0 / band * q * q * (1.0 - q) * (1.0 - q);
        let faces = (D - 1) as f64;
        let area = dx.powi(D as i32) * phi * (1.0 - s.curvature * s.depth / faces).powf(faces);
        let traction: Vector<D> = std::array::from_fn(|k| {
            let sigma_n: f64 = (0..D).map(|a| sigma[k][a] * s.normal[a]).sum();
            -sigma_n * area
        });
        wrench.add(&at, center, &traction);
    }
    wrench.row()
}

/// The momentum balance's weight phi is 1 up to `BALANCE_INNER` kernel supports from the
/// body's surface and falls smoothly to 0 over the next `BALANCE_WIDTH`: the band where its
/// gradient lies is as far from the wall as a particle's support reaches, so that the stress
/// there is fitted from the interior's full supports, and two supports wide, so that the
/// particles' pressure noise averages over some hundreds of them.
const BALANCE_INNER: f64 = 1.0;
const BALANCE_WIDTH: f64 = 2.0;

/// (inner, width) of the balance's band in metres for this simulation's kernel.
fn balance_band<const D: usize>(sim: &Simulation<D>) -> (f64, f64) {
    let support = sim.kernel.support_radius();
    (BALANCE_INNER * support, BALANCE_WIDTH * support)
}

/// Why observer `o` cannot measure in this simulation, if it cannot: a momentum balance whose
/// band reaches another wall would count that wall's force on the fluid too.
pub fn unmeasurable<const D: usize>(sim: &Simulation<D>, o: &Observer) -> Option<String> {
    let ObserverKind::Force {
        body,
        measure: ForceMeasure::Balance,
        ..
    } = o.kind
    else {
        return None;
    };
    let (inner, width) = balance_band(sim);
    let reach = inner + width;
    let bodies = &sim.case.bodies;
    let shape = &bodies[body].shape;
    let p = &sim.particles;
    let surfaces = sim.wall_surfaces()?;
    let (w, s) = surfaces.iter().enumerate().find(|(w, s)| {
        s.body as usize != body && shape.signed_distance(&p.x[p.wall(*w)]) < reach
    })?;
    Some(format!(
        "observer `{}`: measure = \"balance\" sums the fluid's momentum within {reach:.4e} m of body `{}` ({} kernel supports), and body `{}` reaches into it (its particle at {:?}); move the bodies apart or take measure = \"surface\"",
        o.name,
        bodies[body].name,
        BALANCE_INNER + BALANCE_WIDTH,
        bodies[s.body as usize].name,
        p.x[p.wall(w)]
    ))
}

/// phi(d) and dphi/dd at distance d from the surface: 1 - s^3 (10 - 15 s + 6 s^2) for
/// s = (d - inner) / width in [0, 1] (smoothstep of second order: phi and its first two
/// derivatives continuous, so that the lattice samples the band without a counting error).
fn balance_weight(d: f64, inner: f64, width: f64) -> (f64, f64) {
    let s = ((d - inner) / width).clamp(0.0, 1.0);
    let phi = 1.0 - s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let slope = -30.0 * s * s * (1.0 - s) * (1.0 - s) / width;
    (phi, slope)
}

/// The fluid's force on wall body `body` at rest, and its torque about `center`, from the
/// fluid's momentum balance around it (module doc). With phi a weight that is 1 on the body's
/// surface and 0 beyond a band around it, the momentum equation
/// rho dv/dt = div (sigma + A) + rho g times phi, integrated over the fluid, gives (the
/// divergence theorem, the body's surface the only boundary phi is not 0 on)
///   F = -int (sigma + A) . grad phi dV - int phi rho (dv/dt - g) dV,
///   T = -int r x ((sigma + A) . grad phi) dV - int phi r x rho (dv/dt - g) dV,  r = x - center,
/// sigma = -p I + mu (grad v + grad v^T), A = rho v (x) (v~ - v) the transport velocity's
/// stress (Adami, Hu & Adams 2013; 0 without it), g the body force; exact at every instant
/// for any phi, and summed over the fluid particles as sum_i V_i (...) and sum_i m_i (...).
/// The stress enters only in the band, a kernel support and more from the wall, where
/// grad v is the quadratic fit of the interior; near the wall only the particles'
/// accelerations enter, which are what the wall's pair terms give them. (The surface integral
/// takes the stress at the wall from fits that lean on the first layers: at Re = 20 it read
/// the cylinder's drag 6 % under this balance of the same flow, docs/validation.md §8.)
/// Summed in id order: the same bits for any storage order and thread count.
fn force_balance<const D: usize>(sim: &Simulation<D>, body: usize, center: &Vector<D>) -> Vec<f64> {
    let Some(g) = sim.body_force() else {
        // No flow, no fluid's force.
        return vec![f64::NAN; if D == 2 { 3 } else { 6 }];
    };
    let p = &sim.particles;
    let n = p.n_material;
    let kernel = &sim.kernel;
    let support = kernel.support_radius();
    let (inner, width) = balance_band(sim);
    let shape = &sim.case.bodies[body].shape;
    let mu = sim.case.material.density * sim.case.material.kinematic_viscosity;
    let (lo, hi) = shape.bounds();
    let reach = inner + width;
    let mut around: Vec<usize> = (0..n)
        .filter(|&i| (0..D).all(|k| p.x[i][k] > lo[k] - reach && p.x[i][k] < hi[k] + reach))
        .collect();
    around.sort_unstable_by_key(|&i| p.id[i]);
    let mut wrench = Wrench::new();
    let (mut samples, mut weights) = (Vec::new(), Vec::new());
    for i in around {
        let x = &p.x[i];
        let (phi, slope) = balance_weight(shape.signed_distance(x), inner, width);
        if phi == 0.0 {
            continue;
        }
        // - m phi (dv/dt - g)
        let mut f: Vector<D> =
            std::array::from_fn(|k| -p.mass[i] * phi * (p.acceleration[i][k] - g[k]));
        if slope != 0.0 {
            samples.clear();
            sim.neighbors()
                .for_each_near_by_id(&p.x, &p.id, x, support, |j, r, r2| {
                    if j < n {
                        samples.push((j, r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt())));
                    }
                });
            // i itself is among them: the fit is never empty
            mls::quadratic_weights(&samples, kernel.h, &mut weights);
            let normal = shape.normal(x);
            let grad_phi: Vector<D> = std::array::from_fn(|a| slope * normal[a]);
            let sigma = fluid_stress(mu, p.p[i], &velocity_gradient(&p.v, &weights));
            let offset = sim.transport_offset(i).unwrap_or([0.0; D]);
            let volume = p.mass[i] / p.rho[i];
            for k in 0..D {
                // (sigma + A)_ka, A_ka = rho v_k (v~ - v)_a
                let stress_grad_phi: f64 = (0..D)
                    .map(|a| (sigma[k][a] + p.rho[i] * p.v[i][k] * offset[a]) * grad_phi[a])
                    .sum();
                f[k] -= volume * stress_grad_phi;
            }
        }
        wrench.add(x, center, &f);
    }
    wrench.row()
}

/// grad_v[k][a] = d v_k / d x_a from a fit's gradient weights (j, _, d/dx of its weight).
fn velocity_gradient<const D: usize>(
    v: &[Vector<D>],
    weights: &[(usize, f64, Vector<D>)],
) -> [Vector<D>; D] {
    std::array::from_fn(|k| {
        std::array::from_fn(|a| weights.iter().map(|(j, _, g)| g[a] * v[*j][k]).sum())
    })
}

/// The fluid's stress sigma[k][a] = -p delta_ka + mu (d v_k / d x_a + d v_a / d x_k).
fn fluid_stress<const D: usize>(mu: f64, p: f64, grad_v: &[Vector<D>; D]) -> [Vector<D>; D] {
    std::array::from_fn(|k| {
        std::array::from_fn(|a| mu * (grad_v[k][a] + grad_v[a][k]) - if a == k { p } else { 0.0 })
    })
}

/// A force and its torque, summed from forces at points.
struct Wrench<const D: usize> {
    force: Vector<D>,
    torque: [f64; 3],
}

impl<const D: usize> Wrench<D> {
    fn new() -> Self {
        Wrench {
            force: [0.0; D],
            torque: [0.0; 3],
        }
    }

    /// Force `f` at `at`, its torque about `center`.
    fn add(&mut self, at: &Vector<D>, center: &Vector<D>, f: &Vector<D>) {
        let arm: [f64; 3] = std::array::from_fn(|k| if k < D { at[k] - center[k] } else { 0.0 });
        let force3: [f64; 3] = std::array::from_fn(|k| if k < D { f[k] } else { 0.0 });
        let t = cross(&arm, &force3);
        for k in 0..D {
            self.force[k] += f[k];
        }
        for k in 0..3 {
            self.torque[k] += t[k];
        }
    }

    /// (fx, fy, tz) in 2D, (fx, fy, fz, tx, ty, tz) in 3D.
    fn row(self) -> Vec<f64> {
        let mut row = self.force.to_vec();
        if D == 2 {
            row.push(self.torque[2]);
        } else {
            row.extend(self.torque);
        }
        row
    }
}

/// The pressure at a surface point by linear moving least squares from `near`, every particle
/// within the support (j, x - x_j, V_j W), the walls' with the pressure extrapolated to them
/// (as `at_point`): the wall's condition (Adami, Hu & Adams 2012: dp/dn = rho (g - a_w) . n,
/// the normal momentum balance at a no-slip wall) makes the fit two-sided. A one-sided
/// quadratic fit from the fluid alone extrapolates the noise and the first layer's error onto
/// the surface: at Re = 100 it gave the cylinder's mean pressure drag half of what the
/// pressure around it says (docs/validation.md §8). None where no fluid particle is near.
fn pressure_at<const D: usize>(
    p: &Particles<D>,
    near: &[(usize, Vector<D>, f64)],
    weights: &mut Vec<(usize, f64)>,
) -> Option<f64> {
    let fluid = near.iter().any(|s| s.0 < p.n_material);
    if !fluid || mls::linear_weights(near, weights) == mls::Fit::Empty {
        return None;
    }
    Some(weights.iter().map(|&(j, c)| c * p.p[j]).sum())
}

/// (kinetic, potential) over the fluid; the potential of gravity g is sum m (-g . x).
fn energy<const D: usize>(p: &Particles<D>, g: &Vector<D>) -> Vec<f64> {
    let (mut kinetic, mut potential) = (0.0, 0.0);
    for i in 0..p.n_material {
        kinetic += 0.5 * p.mass[i] * dot(&p.v[i], &p.v[i]);
        potential -= p.mass[i] * dot(g, &p.x[i]);
    }
    vec![kinetic, potential]
}

/// x - X of the particle of elastic body `body` whose reference position X is nearest to
/// `at` (the first such in the body's order).
fn displacement<const D: usize>(sim: &Simulation<D>, body: usize, at: &Vector<D>) -> Vec<f64> {
    if let Some(rigid) = sim.rigid_body(body as u16) {
        let (x, _) = rigid.place(at, &[0.0; D]);
        let turned = rigid.turned();
        let turned = if D == 2 { &turned[2..] } else { &turned[..] };
        return (0..D)
            .map(|k| x[k] - at[k])
            .chain(turned.iter().copied())
            .collect();
    }
    let elastic = sim
        .elastic_bodies()
        .iter()
        .find(|b| b.body as usize == body)
        .expect("a displacement observer's body is elastic");
    let distance = |x: &Vector<D>| crate::base::vector::norm(&crate::base::vector::sub(x, at));
    let nearest = (0..elastic.len())
        .min_by(|&a, &b| {
            distance(&elastic.reference[a]).total_cmp(&distance(&elastic.reference[b]))
        })
        .expect("an elastic body has particles");
    let x = sim.particles.x[elastic.index[nearest]];
    (0..D)
        .map(|k| x[k] - elastic.reference[nearest][k])
        .collect()
}

/// The largest coordinate along `axis` of any fluid particle (NaN without fluid).
fn front<const D: usize>(p: &Particles<D>, axis: usize) -> f64 {
    p.x[..p.n_material]
        .iter()
        .map(|x| x[axis])
        .reduce(f64::max)
        .unwrap_or(f64::NAN)
}

/// The fluid's kernel sum sum_j V_j W(|q - x_j|) at q, over fluid particles.
fn fluid_kernel_sum<const D: usize>(sim: &Simulation<D>, q: &Vector<D>) -> f64 {
    let p = &sim.particles;
    let n = p.n_material;
    let mut sum = 0.0;
    sim.neighbors()
        .for_each_near_by_id(&p.x, &p.id, q, sim.kernel.support_radius(), |j, _, r2| {
            if j < n {
                sum += p.mass[j] / p.rho[j] * sim.kernel.w(r2.sqrt());
            }
        });
    sum
}

/// The height above `at` along -g of the free surface: marching up from `at` in steps of
/// dx / 4, the first place past the fluid (kernel sum at least 1/2) where the kernel sum falls
/// below 1/2, interpolated linearly between the two samples around it; 0 where no fluid is
/// above `at`. The march stops at the domain's edge.
fn height<const D: usize>(sim: &Simulation<D>, at: &Vector<D>) -> f64 {
    let g: Vector<D> = from_slice(&sim.case.gravity);
    let up: Vector<D> = std::array::from_fn(|k| -g[k] / crate::base::vector::norm(&g));
    let ds = 0.25 * sim.case.dx;
    let domain = &sim.case.domain;
    let reach = (0..D).map(|k| domain.extent(k)).fold(0.0, f64::max);
    let steps = (reach / ds).ceil() as usize;
    let (mut wet, mut last) = (false, fluid_kernel_sum(sim, at));
    wet |= last >= 0.5;
    for step in 1..=steps {
        let s = step as f64 * ds;
        let q: Vector<D> = std::array::from_fn(|k| at[k] + s * up[k]);
        let sum = fluid_kernel_sum(sim, &q);
        if wet && sum < 0.5 {
            // between s - ds (sum `last` >= 1/2) and s
            return s - ds + ds * (last - 0.5) / (last - sum);
        }
        wet |= sum >= 0.5;
        last = sum;
    }
    if wet { reach } else { 0.0 }
}
