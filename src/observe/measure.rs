//! What each observer kind measures, from the simulation's current state.
//!
//! - point, line: the quantities interpolated at a point from the material particles around
//!   it, exact for linear fields, near walls too (src/approx/mls.rs);
//! - force: the force and torque of the fluid on a wall body, the surface integral of the
//!   fluid's stress sigma = -p I + mu (grad v + grad v^T) over the body's surface, p and grad v
//!   fitted at the surface points (quadratic moving least squares from the fluid); per metre of
//!   depth in 2D. (Summing Morris's pair forces instead gives the traction mu dv/dn of the
//!   Laplacian form, which misses mu (grad v)^T n: 33 % of the torque on Taylor-Couette's
//!   rotor, where the surface turns.)
//! - energy: kinetic sum m |v|^2 / 2 and potential sum m (-g . x) over the fluid, g the
//!   gravity (`forces.gravity`).
//! - front: the largest coordinate of any fluid particle along an axis.
//! - height: the free surface above a point along -g, where the fluid's kernel sum
//!   sum_j V_j W(|q - x_j|) along the vertical line through it falls to 1/2 (a full support
//!   gives 1, the surface half of it), as DualSPHysics's gauges find it.

use crate::approx::mls;
use crate::case::{Observer, ObserverKind};
use crate::particles::Particles;
use crate::simulation::Simulation;
use crate::vector::{Vector, cross, dot, from_slice};

/// One row of values (several for a line), in the order of `super::columns`.
pub fn measure<const D: usize>(sim: &Simulation<D>, o: &Observer) -> Vec<Vec<f64>> {
    match &o.kind {
        ObserverKind::Point { at } => vec![at_point(sim, &from_slice(at), &o.quantities)],
        ObserverKind::Line { from, to, points } => {
            let (a, b): (Vector<D>, Vector<D>) = (from_slice(from), from_slice(to));
            let length = crate::vector::norm(&crate::vector::sub(&b, &a));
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
        ObserverKind::Force { body, center } => vec![force(sim, *body, &from_slice(center))],
        ObserverKind::Energy => vec![energy(&sim.particles, &from_slice(&sim.case.gravity))],
        ObserverKind::Front { axis, .. } => vec![vec![front(&sim.particles, *axis)]],
        ObserverKind::Height { at } => vec![vec![height(sim, &from_slice(at))]],
    }
}

/// The quantities at `point`, interpolated from the material particles within the support;
/// NaN where no material particle is near.
fn at_point<const D: usize>(
    sim: &Simulation<D>,
    point: &Vector<D>,
    quantities: &[String],
) -> Vec<f64> {
    let p = &sim.particles;
    let n = p.n_material;
    let kernel = &sim.kernel;
    let mut samples = Vec::new();
    sim.neighbors()
        .for_each_near_by_id(&p.x, &p.id, point, kernel.support_radius(), |j, r, r2| {
            if j < n {
                samples.push((j, r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt())));
            }
        });
    let mut weights = Vec::new();
    if mls::linear_weights(&samples, &mut weights) == mls::Fit::Empty {
        return vec![f64::NAN; quantities.len()];
    }
    let sum = |f: &dyn Fn(usize) -> f64| weights.iter().map(|&(j, c)| c * f(j)).sum::<f64>();
    let v: Vector<D> = std::array::from_fn(|k| sum(&|j| p.v[j][k]));
    quantities
        .iter()
        .map(|q| match q.as_str() {
            "p" => sum(&|j| p.p[j]),
            "rho" => sum(&|j| p.rho[j]),
            "vx" => v[0],
            "vy" => v[1],
            "vz" => v[D - 1],
            "speed" => crate::vector::norm(&v),
            "T" => sum(&|j| p.temperature[j]),
            other => unreachable!("quantity {other} is checked by the case"),
        })
        .collect()
}

/// (fx, fy, tz) in 2D, (fx, fy, fz, tx, ty, tz) in 3D: the fluid's force on wall body `body`
/// and its torque about `center` (module doc), NaN for a case without walls of any shape.
fn force<const D: usize>(sim: &Simulation<D>, body: usize, center: &Vector<D>) -> Vec<f64> {
    let columns = if D == 2 { 3 } else { 6 };
    let Some(surfaces) = sim.wall_surfaces() else {
        return vec![f64::NAN; columns];
    };
    let p = &sim.particles;
    let n = p.n_material;
    let (kernel, dx) = (&sim.kernel, sim.case.dx);
    let mu = sim.case.material.density * sim.case.material.kinematic_viscosity;
    let mut total = [0.0; D];
    let mut torque = [0.0; 3];
    let (mut samples, mut weights) = (Vec::new(), Vec::new());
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
        let at = s.surface_point(&p.x[n + w]);
        samples.clear();
        sim.neighbors().for_each_near_by_id(
            &p.x,
            &p.id,
            &at,
            kernel.support_radius(),
            |j, r, r2| {
                if j < n {
                    samples.push((j, r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt())));
                }
            },
        );
        if mls::quadratic_weights(&samples, kernel.h, &mut weights) == mls::Fit::Empty {
            continue;
        }
        let pressure: f64 = weights.iter().map(|&(j, c, _)| c * p.p[j]).sum();
        // grad_v[k][a] = d v_k / d x_a
        let grad_v: [Vector<D>; D] = std::array::from_fn(|k| {
            std::array::from_fn(|a| weights.iter().map(|(j, _, g)| g[a] * p.v[*j][k]).sum())
        });
        // The fluid's stress sigma = -p I + mu (grad v + grad v^T) on the wall, whose outward
        // normal is -n: t = -sigma n.
        let q = s.depth / band;
        let phi = 30.0 / band * q * q * (1.0 - q) * (1.0 - q);
        let faces = (D - 1) as f64;
        let area = dx.powi(D as i32) * phi * (1.0 - s.curvature * s.depth / faces).powf(faces);
        let traction: Vector<D> = std::array::from_fn(|k| {
            let sigma_n: f64 = (0..D)
                .map(|a| {
                    let sigma =
                        mu * (grad_v[k][a] + grad_v[a][k]) - if a == k { pressure } else { 0.0 };
                    sigma * s.normal[a]
                })
                .sum();
            -sigma_n * area
        });
        let arm: [f64; 3] = std::array::from_fn(|k| if k < D { at[k] - center[k] } else { 0.0 });
        let force3: [f64; 3] = std::array::from_fn(|k| if k < D { traction[k] } else { 0.0 });
        let t = cross(&arm, &force3);
        for k in 0..D {
            total[k] += traction[k];
        }
        for k in 0..3 {
            torque[k] += t[k];
        }
    }
    let mut row = total.to_vec();
    if D == 2 {
        row.push(torque[2]);
    } else {
        row.extend(torque);
    }
    row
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
    let up: Vector<D> = std::array::from_fn(|k| -g[k] / crate::vector::norm(&g));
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
