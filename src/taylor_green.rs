//! The Taylor-Green vortex against its exact decay (`analytic.solution = "taylor-green"`).
//!
//! On the periodic square of side L, with (x, y) measured from the domain's low corner,
//! k = 2 pi / L and b = -2 nu k^2 (Taylor & Green 1937):
//!   u = -U e^(bt) cos(k x) sin(k y),   v = U e^(bt) sin(k x) cos(k y),
//!   p = -rho U^2 e^(2bt) (cos 2kx + cos 2ky) / 4.
//! U is read from the case's `initial.velocity`, which must be that field at t = 0 (checked on
//! a 9 x 9 grid). The solution adds the observer `taylor-green`, whose rows are the largest
//! fluid speed, the L1 velocity error sum_i |v_i - v(x_i, t)| / sum_i |v(x_i, t)| over the
//! fluid particles, and the closest pair of fluid particles in units of dx. The errors are
//! their worst over the run: `max_relative` the largest |max speed / (U e^(bt)) - 1|,
//! `l2_relative` the largest L1 error; summary.json's `taylor_green` gives both and the
//! smallest closest pair.

use std::f64::consts::PI;

use serde::Serialize;

use crate::base::vector::Vector;
use crate::case::{BodyKind, Case, Observer, ObserverKind, Side};
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observer the comparison adds.
pub const OBSERVER: &str = "taylor-green";

/// A case's vortex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortex {
    /// U, the initial largest speed (negative: the vortex turns the other way).
    pub amplitude: f64,
    /// L, the period along both axes.
    pub length: f64,
    /// The domain's low corner.
    pub origin: [f64; 2],
    /// b = -8 pi^2 nu / L^2
    pub decay: f64,
}

/// What the summary reports (summary.json `taylor_green`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measures {
    /// The largest |max speed / (U e^(bt)) - 1| over the samples.
    pub max_speed_error: f64,
    /// The largest L1 velocity error over the samples.
    pub l1_error: f64,
    /// The smallest distance between two fluid particles over the samples, in dx.
    pub closest_pair: f64,
}

impl Vortex {
    /// The vortex of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Vortex, String> {
        if case.dim != 2 {
            return Err("is a 2D vortex".to_string());
        }
        if !case.sides.iter().all(|s| *s == Side::Periodic) {
            return Err("needs every side periodic".to_string());
        }
        let length = case.domain.extent(0);
        if (case.domain.extent(1) - length).abs() > 1e-9 * length {
            return Err("needs a square domain".to_string());
        }
        if case.bodies.iter().any(|b| b.kind != BodyKind::Fluid) {
            return Err("needs fluid bodies only".to_string());
        }
        let Some(velocity) = &case.initial.velocity else {
            return Err("needs initial.velocity, the vortex at t = 0".to_string());
        };
        let origin = [case.domain.min[0], case.domain.min[1]];
        let at = |x: f64, y: f64| [origin[0] + x, origin[1] + y, 0.0, 0.0];
        // v(L/4, 0) = U
        let amplitude = velocity[1].eval(&at(0.25 * length, 0.0));
        if !amplitude.is_finite() || amplitude == 0.0 {
            return Err(format!(
                "needs initial.velocity to be the vortex (v = U at x = L/4, y = 0 is {amplitude})"
            ));
        }
        let vortex = Vortex {
            amplitude,
            length,
            origin,
            decay: -8.0 * PI * PI * case.material.kinematic_viscosity / (length * length),
        };
        for a in 0..9 {
            for c in 0..9 {
                let (x, y) = (a as f64 * length / 9.0, c as f64 * length / 9.0);
                let exact = vortex.velocity(&[origin[0] + x, origin[1] + y], 0.0);
                let given = [velocity[0].eval(&at(x, y)), velocity[1].eval(&at(x, y))];
                if (0..2).any(|k| (given[k] - exact[k]).abs() > 1e-9 * amplitude.abs()) {
                    return Err(format!(
                        "needs initial.velocity to be the vortex u = -U cos(2 pi x / L) sin(2 pi y / L), v = U sin(2 pi x / L) cos(2 pi y / L) (U = {amplitude}, L = {length}, from the domain's low corner); at (x, y) = ({x}, {y}) from it, it gives {given:?}, the vortex {exact:?}"
                    ));
                }
            }
        }
        Ok(vortex)
    }

    /// The exact velocity at `x` (absolute coordinates) and time t.
    pub fn velocity(&self, x: &[f64], t: f64) -> [f64; 2] {
        let k = 2.0 * PI / self.length;
        let (kx, ky) = (k * (x[0] - self.origin[0]), k * (x[1] - self.origin[1]));
        let u = self.amplitude * (self.decay * t).exp();
        [-u * kx.cos() * ky.sin(), u * kx.sin() * ky.cos()]
    }

    /// The observer the solution adds, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        Observer {
            name: OBSERVER.to_string(),
            kind: ObserverKind::TaylorGreen(*self),
            quantities: Vec::new(),
            interval,
        }
    }

    /// The observer's row at time t (its columns: max_speed, l1, closest): the fluid's
    /// positions and velocities `x`, `v`, and the closest pair's distance in dx, measured by
    /// the caller from the neighbour lists.
    pub fn row<const D: usize>(
        &self,
        x: &[Vector<D>],
        v: &[Vector<D>],
        t: f64,
        closest: f64,
    ) -> Vec<f64> {
        let (mut max_speed, mut error, mut norm) = (0.0_f64, 0.0, 0.0);
        for (x, v) in x.iter().zip(v) {
            let exact = self.velocity(x, t);
            max_speed = max_speed.max(v[0].hypot(v[1]));
            error += (v[0] - exact[0]).hypot(v[1] - exact[1]);
            norm += exact[0].hypot(exact[1]);
        }
        vec![max_speed, error / norm, closest]
    }

    /// The measures over the observer's `series`.
    pub fn measures(&self, series: &Series) -> Measures {
        let mut m = Measures {
            max_speed_error: 0.0,
            l1_error: 0.0,
            closest_pair: f64::INFINITY,
        };
        for r in &series.rows {
            let exact = self.amplitude.abs() * (self.decay * r[0]).exp();
            m.max_speed_error = m.max_speed_error.max((r[1] / exact - 1.0).abs());
            m.l1_error = m.l1_error.max(r[2]);
            m.closest_pair = m.closest_pair.min(r[3]);
        }
        m
    }

    pub fn error(m: &Measures) -> ErrorReport {
        ErrorReport::norms("taylor-green", m.l1_error, m.max_speed_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vortex() -> Vortex {
        Vortex {
            amplitude: 2.0,
            length: 0.5,
            origin: [1.0, -1.0],
            decay: -0.3,
        }
    }

    #[test]
    fn the_exact_field_is_divergence_free_and_decays() {
        let w = vortex();
        let (x, h) = ([1.13, -0.71], 1e-6);
        let du = (w.velocity(&[x[0] + h, x[1]], 0.0)[0] - w.velocity(&[x[0] - h, x[1]], 0.0)[0])
            / (2.0 * h);
        let dv = (w.velocity(&[x[0], x[1] + h], 0.0)[1] - w.velocity(&[x[0], x[1] - h], 0.0)[1])
            / (2.0 * h);
        assert!((du + dv).abs() < 1e-6, "div v = {}", du + dv);
        let ratio = w.velocity(&x, 2.0)[0] / w.velocity(&x, 0.0)[0];
        assert!((ratio - (-0.6_f64).exp()).abs() < 1e-12);
        // v = U at (L/4, 0) from the origin
        assert!((w.velocity(&[1.125, -1.0], 0.0)[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn measures_take_the_worst_sample() {
        let w = vortex();
        let series = Series {
            rows: vec![
                vec![0.0, 2.0, 0.0, 1.0],
                vec![1.0, 2.0 * (-0.3_f64).exp() * 1.03, 0.02, 0.6],
                vec![2.0, 2.0 * (-0.6_f64).exp() * 0.99, 0.01, 0.7],
            ],
        };
        let m = w.measures(&series);
        assert!((m.max_speed_error - 0.03).abs() < 1e-12);
        assert_eq!((m.l1_error, m.closest_pair), (0.02, 0.6));
    }

    #[test]
    fn the_exact_field_at_the_particles_has_no_error() {
        let w = vortex();
        let x: Vec<[f64; 2]> = (0..50)
            .map(|i| [1.0 + 0.01 * i as f64, -1.0 + 0.007 * i as f64])
            .collect();
        let v: Vec<[f64; 2]> = x.iter().map(|x| w.velocity(x, 0.5)).collect();
        let row = w.row(&x, &v, 0.5, 0.8);
        assert!(row[1] < 1e-12 && row[2] == 0.8);
        let slower: Vec<[f64; 2]> = v.iter().map(|v| [0.9 * v[0], 0.9 * v[1]]).collect();
        assert!((w.row(&x, &slower, 0.5, 0.8)[1] - 0.1).abs() < 1e-12);
    }
}
