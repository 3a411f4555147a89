//! A floating box against Archimedes' principle (`analytic.solution = "archimedes"`).
//!
//! The case is read from its bodies: one rigid box of density rho_b, one fluid body of
//! density rho_f, gravity along one axis, downward. Archimedes: the box of height h (along
//! gravity) floats at the draft d = h rho_b / rho_f, whatever the units. The solution adds the
//! observers `float`, the displacement and turn of the box's centre, and `float-level`, the
//! free surface halfway between the fluid's low side and the box, and measures the draft as
//! that level minus the box's bottom, averaged over t >= `analytic.average_from` (default: the
//! second half of the run). It reports in summary.json `float` the draft, Archimedes' draft,
//! and over that window the box's largest sideways displacement (drift) and largest turn;
//! `l2_relative` and `max_relative` are the draft's relative error.

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{Benchmark, figure, series};
use serde::{Deserialize, Serialize};

use crate::case::{BodyKind, Case, Observer, ObserverKind};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observers the comparison adds.
pub const OBSERVER: &str = "float";
pub const LEVEL_OBSERVER: &str = "float-level";

/// A case's floating box.
#[derive(Debug, Clone, PartialEq)]
pub struct Float {
    pub body: usize,
    /// The axis gravity acts along.
    pub axis: usize,
    /// The box's centre at rest and its bottom's coordinate along `axis`.
    pub center: Vec<f64>,
    pub bottom: f64,
    /// Archimedes' draft, h rho_b / rho_f.
    pub draft: f64,
    /// Where the level is read: halfway between the fluid's low side and the box, on its
    /// floor.
    pub level_at: Vec<f64>,
}

/// What the summary reports (`summary.json` `float`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Floating {
    /// The mean draft over the window, m.
    pub draft: f64,
    pub archimedes: f64,
    /// The largest sideways displacement of the box's centre over the window, m.
    pub drift: f64,
    /// The largest angle the box turned over the window, rad.
    pub turn: f64,
}

/// The axis gravity acts along, toward its low side; `Err` unless it acts along one axis only.
pub(crate) fn downward_axis(case: &Case) -> Result<usize, String> {
    let down: Vec<usize> = (0..case.dim).filter(|&k| case.gravity[k] != 0.0).collect();
    match down[..] {
        [k] if case.gravity[k] < 0.0 => Ok(k),
        _ => Err("needs gravity along one axis, toward its low side".into()),
    }
}

impl Float {
    /// The float of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Float, String> {
        let mut rigid = case
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.kind == BodyKind::Rigid);
        let (Some((body, float)), None) = (rigid.next(), rigid.next()) else {
            return Err("needs one rigid body, the float".into());
        };
        let Shape::Box { min, max } = &float.shape else {
            return Err("needs a box float".into());
        };
        let axis = downward_axis(case)?;
        let Some(fluid) = case.bodies.iter().find(|b| b.kind == BodyKind::Fluid) else {
            return Err("needs a fluid body".into());
        };
        let (low, _) = fluid.shape.bounds();
        let side = if axis == 0 { 1 } else { 0 };
        let center: Vec<f64> = (0..case.dim).map(|k| 0.5 * (min[k] + max[k])).collect();
        let mut level_at = center.clone();
        level_at[side] = 0.5 * (low[side] + min[side]);
        level_at[axis] = low[axis];
        Ok(Float {
            body,
            axis,
            bottom: min[axis],
            draft: (max[axis] - min[axis]) * float.material.density / fluid.material.density,
            center,
            level_at,
        })
    }

    /// The observers `float` and `float-level`, sampling every `interval`.
    pub fn observers(&self, interval: f64) -> [Observer; 2] {
        [
            Observer {
                name: OBSERVER.to_string(),
                kind: ObserverKind::Displacement {
                    body: self.body,
                    rigid: true,
                    at: self.center.clone(),
                },
                quantities: Vec::new(),
                interval,
            },
            Observer {
                name: LEVEL_OBSERVER.to_string(),
                kind: ObserverKind::Height {
                    at: self.level_at.clone(),
                },
                quantities: Vec::new(),
                interval,
            },
        ]
    }

    /// The draft, drift and turn over t >= `from` (module doc); None without samples there.
    pub fn floating(&self, float: &Series, level: &Series, from: f64) -> Option<Floating> {
        let dim = self.center.len();
        let mut drafts = Vec::new();
        let (mut drift, mut turn) = (0.0f64, 0.0f64);
        for (f, l) in float.rows.iter().zip(&level.rows) {
            if f[0] < from {
                continue;
            }
            let u = &f[1..=dim];
            drafts.push(l[1] - (self.bottom + u[self.axis]));
            let sideways = (0..dim)
                .filter(|&k| k != self.axis)
                .map(|k| u[k] * u[k])
                .sum::<f64>();
            drift = drift.max(sideways.sqrt());
            let angle = f[dim + 1..].iter().map(|a| a * a).sum::<f64>().sqrt();
            turn = turn.max(angle);
        }
        (!drafts.is_empty()).then(|| Floating {
            draft: drafts.iter().sum::<f64>() / drafts.len() as f64,
            archimedes: self.draft,
            drift,
            turn,
        })
    }

    /// The draft's error against Archimedes'; an unmeasured draft is an error of 1.
    pub fn error(&self, f: Option<&Floating>) -> ErrorReport {
        let e = f.map_or(1.0, |f| (f.draft / self.draft - 1.0).abs());
        ErrorReport::norms("archimedes", e, e)
    }
}

/// `archimedes` bound to a case: its float and the time the settled means start.
#[derive(Debug, Clone)]
pub struct Archimedes {
    pub float: Float,
    pub average_from: f64,
}

impl Benchmark for Archimedes {
    /// The float's motion and the water level, by default 1000 samples over the run.
    fn observers(&self, case: &Case, interval: Option<f64>) -> Vec<Observer> {
        let interval = interval.unwrap_or(case.time.end / 1000.0);
        self.float.observers(interval).to_vec()
    }
}

impl<const D: usize> Evaluation<D> for Archimedes {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let motion = series(end.case, record, OBSERVER);
        let level = series(end.case, record, LEVEL_OBSERVER);
        let floating = self.float.floating(motion, level, self.average_from);
        Ok(Report {
            error: Some(self.float.error(floating.as_ref())),
            figures: floating.map_or_else(Default::default, |f| figure("float", &f)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_draft_is_the_level_above_the_bottom_over_the_window() {
        let float = Float {
            body: 0,
            axis: 1,
            center: vec![1.5, 1.0],
            bottom: 0.9,
            draft: 0.12,
            level_at: vec![0.6, 0.0],
        };
        // The box sinks by 0.02 and rocks; the level rises by 0.004.
        let f = Series {
            rows: (0..=100)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    let wobble = 0.01 * (t * 7.0).sin();
                    vec![t, 1e-4 * t, -0.02 + wobble, 1e-3 * wobble]
                })
                .collect(),
        };
        let level = Series {
            rows: (0..=100).map(|i| vec![i as f64 * 0.1, 1.004]).collect(),
        };
        let m = float.floating(&f, &level, 5.0).unwrap();
        assert!((m.draft - 0.124).abs() < 1e-3, "{m:?}");
        assert!((m.drift - 1e-3).abs() < 1e-12, "{m:?}");
        assert!(m.turn <= 1e-5 + 1e-12, "{m:?}");
        assert!((float.error(Some(&m)).l2_relative - (m.draft / 0.12 - 1.0).abs()).abs() < 1e-15);
        assert!(float.floating(&f, &level, 11.0).is_none());
    }
}
