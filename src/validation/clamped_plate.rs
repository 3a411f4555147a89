//! Water on an elastic plate clamped at both ends against thin-plate theory
//! (`analytic.solution = "clamped-plate"`).
//!
//! The case is read from its bodies: one elastic box, the plate, of thickness h (along
//! gravity), whose `clamp` holds both its ends; one fluid box on it, the water, of depth H_f;
//! gravity along one axis, downward. L is the span between the clamps: the longest stretch of
//! the plate's mid-line outside its clamp. The water's weight and the plate's own load the
//! plate evenly, and a clamped-clamped plate of bending stiffness D = E h^3 / (12 (1 - nu^2))
//! (plane strain) deflects at mid-span by
//!
//!   w = g (rho_f H_f + rho_s h) L^4 / (384 D)
//!
//! (Timoshenko & Woinowsky-Krieger 1959, Sec. 1.3). The solution adds the observer
//! `plate-mid`, the displacement of the plate's mid-span, mid-thickness point, and reports in
//! summary.json `deflection` its mean over t >= `analytic.average_from` (default: the second
//! half of the run) beside w; `l2_relative` and `max_relative` are the mean's relative error.
//! Shear (Timoshenko's beam) adds 4 E' / (kappa G) (h / L)^2 to thin-plate theory, 3.4 % on
//! the bundled plate: the 2D solid's own answer lies that much above w.

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{Benchmark, figure, series};
use serde::{Deserialize, Serialize};

use crate::case::{BodyKind, Case, Observer, ObserverKind};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observer the comparison adds.
pub const OBSERVER: &str = "plate-mid";

/// A case's clamped plate.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    pub body: usize,
    /// The axis gravity acts along.
    pub axis: usize,
    /// The plate's mid-span, mid-thickness point.
    pub mid: Vec<f64>,
    /// Thin-plate theory's mid-span deflection, m (positive down).
    pub deflection: f64,
}

/// What the summary reports (`summary.json` `deflection`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Deflection {
    /// The mean mid-span deflection over the window, m, positive along gravity.
    pub mean: f64,
    /// Thin-plate theory's.
    pub theory: f64,
}

impl Plate {
    /// The plate of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Plate, String> {
        let (body, plate) =
            crate::validation::oscillating_plate::only_elastic_body(case, "the plate")?;
        let Shape::Box { min, max } = &plate.shape else {
            return Err("needs a box plate".into());
        };
        let Some(clamp) = &plate.clamp else {
            return Err("needs the plate's clamp".into());
        };
        let axis = crate::validation::archimedes::downward_axis(case)?;
        let Some(water) = case.bodies.iter().find(|b| b.kind == BodyKind::Fluid) else {
            return Err("needs a fluid body, the water".into());
        };
        let Shape::Box {
            min: w_min,
            max: w_max,
        } = &water.shape
        else {
            return Err("needs a box of water".into());
        };
        let Some(solid) = plate.material.elastic else {
            return Err("needs an elastic material for the plate".into());
        };
        // The span: the longest unclamped stretch of the mid-line along the first axis across
        // gravity, sampled at 1e4 points.
        let along = if axis == 0 { 1 } else { 0 };
        let mut mid: Vec<f64> = (0..case.dim).map(|k| 0.5 * (min[k] + max[k])).collect();
        let samples = 10_000;
        let step = (max[along] - min[along]) / samples as f64;
        let (mut best, mut run_start) = ((0.0, 0.0), None);
        for s in 0..=samples {
            let mut x = mid.clone();
            x[along] = min[along] + (s as f64) * step;
            let free = s < samples && !clamp.contains(&x);
            match (free, run_start) {
                (true, None) => run_start = Some(x[along]),
                (false, Some(start)) => {
                    if x[along] - start > best.1 - best.0 {
                        best = (start, x[along]);
                    }
                    run_start = None;
                }
                _ => {}
            }
        }
        let span = best.1 - best.0;
        if span <= 0.0 || (best.0 - min[along]).abs() < step || (max[along] - best.1).abs() < step {
            return Err("needs a clamp that holds both ends of the plate".into());
        }
        mid[along] = 0.5 * (best.0 + best.1);
        let h = max[axis] - min[axis];
        let g = -case.gravity[axis];
        let nu = solid.poisson_ratio;
        let stiffness = solid.youngs_modulus * h.powi(3) / (12.0 * (1.0 - nu * nu));
        let load = g * (water.material.density * (w_max[axis] - w_min[axis]) + solid.density * h);
        Ok(Plate {
            body,
            axis,
            mid,
            deflection: load * span.powi(4) / (384.0 * stiffness),
        })
    }

    /// The observer `plate-mid`, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        Observer {
            name: OBSERVER.to_string(),
            kind: ObserverKind::Displacement {
                body: self.body,
                rigid: false,
                at: self.mid.clone(),
            },
            quantities: Vec::new(),
            interval,
        }
    }

    /// The mean deflection over t >= `from`; None without samples there.
    pub fn deflection(&self, mid: &Series, from: f64) -> Option<Deflection> {
        let down: Vec<f64> = mid
            .rows
            .iter()
            .filter(|r| r[0] >= from)
            .map(|r| -r[1 + self.axis])
            .collect();
        (!down.is_empty()).then(|| Deflection {
            mean: down.iter().sum::<f64>() / down.len() as f64,
            theory: self.deflection,
        })
    }

    /// The mean deflection's error against theory; an unmeasured one is an error of 1.
    pub fn error(&self, d: Option<&Deflection>) -> ErrorReport {
        let e = d.map_or(1.0, |d| (d.mean / d.theory - 1.0).abs());
        ErrorReport::norms("clamped-plate", e, e)
    }
}

/// `clamped-plate` bound to a case: its plate and the time the mean deflection starts.
#[derive(Debug, Clone)]
pub struct ClampedPlate {
    pub plate: Plate,
    pub average_from: f64,
}

impl Benchmark for ClampedPlate {
    /// The mid-span, by default 1000 samples over the run.
    fn observers(&self, case: &Case, interval: Option<f64>) -> Vec<Observer> {
        vec![
            self.plate
                .observer(interval.unwrap_or(case.time.end / 1000.0)),
        ]
    }
}

impl<const D: usize> Evaluation<D> for ClampedPlate {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let mid = series(end.case, record, OBSERVER);
        let deflection = self.plate.deflection(mid, self.average_from);
        Ok(Report {
            error: Some(self.plate.error(deflection.as_ref())),
            figures: deflection.map_or_else(Default::default, |d| figure("deflection", &d)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deflection_is_the_mean_over_the_window() {
        let plate = Plate {
            body: 0,
            axis: 1,
            mid: vec![0.5, -0.025],
            deflection: 7.0e-5,
        };
        // It sags to 7.35e-5 and rings about it.
        let mid = Series {
            rows: (0..=100)
                .map(|i| {
                    let t = i as f64 * 0.01;
                    let ring = 1e-5 * (t * 200.0).cos() * (t >= 0.5) as u8 as f64;
                    vec![t, 0.0, -7.35e-5 - ring]
                })
                .collect(),
        };
        let d = plate.deflection(&mid, 0.5).unwrap();
        assert!((d.mean - 7.35e-5).abs() < 5e-7, "{d:?}");
        assert!((plate.error(Some(&d)).l2_relative - 0.05).abs() < 1e-2);
        assert!(plate.deflection(&mid, 1.5).is_none());
        assert_eq!(plate.error(None).l2_relative, 1.0);
    }
}
