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

use serde::{Deserialize, Serialize};

use crate::case::vortex::Vortex;
use crate::case::{BodyKind, Case, Observer, ObserverKind, Side};
use crate::observe::Series;
use crate::output::summary::ErrorReport;
use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{Benchmark, figure, series};

/// The observer the comparison adds.
pub const OBSERVER: &str = "taylor-green";

/// What the summary reports (summary.json `taylor_green`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// The largest |max speed / (U e^(bt)) - 1| over the samples.
    pub max_speed_error: f64,
    /// The largest L1 velocity error over the samples.
    pub l1_error: f64,
    /// The smallest distance between two fluid particles over the samples, in dx.
    pub closest_pair: f64,
}

/// The vortex of a case (module doc); `Err` says what the case lacks.
pub fn vortex_of(case: &Case) -> std::result::Result<Vortex, String> {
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

/// `taylor-green` bound to a case: its vortex.
#[derive(Debug, Clone, Copy)]
pub struct TaylorGreen(pub Vortex);

impl TaylorGreen {
    /// The observer the solution adds, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        Observer {
            name: OBSERVER.to_string(),
            kind: ObserverKind::TaylorGreen(self.0),
            quantities: Vec::new(),
            interval,
        }
    }

    /// The measures over the observer's `series`.
    pub fn measures(&self, series: &Series) -> Measures {
        let mut m = Measures {
            max_speed_error: 0.0,
            l1_error: 0.0,
            closest_pair: f64::INFINITY,
        };
        for r in &series.rows {
            let exact = self.0.amplitude.abs() * (self.0.decay * r[0]).exp();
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

impl Benchmark for TaylorGreen {
    /// The measures, by default every L / (100 U).
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        let v = &self.0;
        vec![self.observer(interval.unwrap_or(0.01 * v.length / v.amplitude.abs()))]
    }
}

impl<const D: usize> Evaluation<D> for TaylorGreen {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let measures = self.measures(series(end.case, record, OBSERVER));
        Ok(Report {
            error: Some(TaylorGreen::error(&measures)),
            figures: figure("taylor_green", &measures),
        })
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
    fn measures_take_the_worst_sample() {
        let w = vortex();
        let series = Series {
            rows: vec![
                vec![0.0, 2.0, 0.0, 1.0],
                vec![1.0, 2.0 * (-0.3_f64).exp() * 1.03, 0.02, 0.6],
                vec![2.0, 2.0 * (-0.6_f64).exp() * 0.99, 0.01, 0.7],
            ],
        };
        let m = TaylorGreen(w).measures(&series);
        assert!((m.max_speed_error - 0.03).abs() < 1e-12);
        assert_eq!((m.l1_error, m.closest_pair), (0.02, 0.6));
    }
}
