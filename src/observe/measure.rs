//! What each observer kind measures, from the simulation's current state.
//!
//! - point, line: the quantities interpolated at a point from the material particles around
//!   it, exact for linear fields, near walls too (src/approx/mls.rs);
//! - force: the force and torque of the fluid on a wall body, summed pair by pair over the
//!   fluid particles' wall neighbours in that body, with the pair forms of Eq. 5 (pressure and
//!   Morris viscosity with the wall's viscous velocity; the plain SPH forms for every scheme),
//!   the torque of each pair force taken at the pair's midpoint; per metre of depth in 2D;
//! - energy: kinetic sum m |v|^2 / 2 and potential sum m (-g . x) over the fluid, g the
//!   gravity (`forces.gravity`).

use crate::approx::mls;
use crate::case::{Observer, ObserverKind};
use crate::particles::Particles;
use crate::physics::eta2;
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
        .for_each_near(&p.x, point, kernel.support_radius(), |j, r, r2| {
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
/// and its torque about `center` (module doc).
fn force<const D: usize>(sim: &Simulation<D>, body: usize, center: &Vector<D>) -> Vec<f64> {
    let p = &sim.particles;
    let n = p.n_material;
    let records = sim.records();
    let kernel = &sim.kernel;
    let eta2 = eta2(kernel.h);
    let mu = sim.case.material.density * sim.case.material.kinematic_viscosity;
    let mut total = [0.0; D];
    let mut torque = [0.0; 3];
    for f in 0..n {
        let me = &records[f];
        let rho_f = me.mass / me.volume;
        sim.neighbors().for_each_neighbor(&p.x, f, |b, r_fb, r2| {
            if b < n || p.body[b] as usize != body {
                return;
            }
            let wall = &records[b];
            let r = r2.sqrt();
            let dw = kernel.dw_dr(r);
            // Eq. 5 for the pair, on fluid particle f: pressure and Morris viscosity.
            let pressure = me.mass * wall.mass * (me.p_over_rho2 + wall.p_over_rho2) * dw / r;
            let viscous = me.mass * 2.0 * mu / rho_f * wall.volume * r * dw / (r2 + eta2);
            // The force on the wall is minus the force on the fluid particle.
            let on_wall: Vector<D> = std::array::from_fn(|k| {
                let v_fb = me.v[k] - wall.v[k] + wall.viscous_shift[k];
                pressure * r_fb[k] - viscous * v_fb
            });
            let arm: [f64; 3] = std::array::from_fn(|k| {
                if k < D {
                    p.x[f][k] - 0.5 * r_fb[k] - center[k]
                } else {
                    0.0
                }
            });
            let force3: [f64; 3] = std::array::from_fn(|k| if k < D { on_wall[k] } else { 0.0 });
            let t = cross(&arm, &force3);
            for k in 0..D {
                total[k] += on_wall[k];
            }
            for k in 0..3 {
                torque[k] += t[k];
            }
        });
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
