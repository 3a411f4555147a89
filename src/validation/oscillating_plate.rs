//! Gray, Monaghan & Swift 2001's oscillating cantilever plate
//! (`analytic.solution = "oscillating-plate"`).
//!
//! The plate is read from the case: one elastic body, a box of thickness H along y, with a
//! `clamp` box at its low-x end across its whole section; the free length L runs from the
//! clamp's face to the plate's end. Thin-plate theory (plane strain, 2D) gives the first
//! bending mode's angular frequency
//!
//!   omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)),   k L = 1.875104 (cos kL cosh kL = -1),
//!
//! and in 3D, for a beam no wider (along z) than two thicknesses, its sides free, beam
//! theory's: the same without the 1 - nu^2.
//!
//! whatever the units. The solution adds the observer `plate-tip`, the displacement of the
//! particle nearest the free end's mid-thickness, and measures the period from the times u_y
//! crosses its mean upward (interpolated linearly between samples): the mean spacing of the
//! first and last crossings over the whole periods between them. `l2_relative` and
//! `max_relative` are the period's relative error against the theory.

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{Benchmark, figure, series};
use serde::{Deserialize, Serialize};

use crate::case::{Body, BodyKind, Case, Observer, ObserverKind};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observer the comparison adds.
pub const OBSERVER: &str = "plate-tip";

/// kL of the first mode of a clamped-free beam.
pub const FIRST_MODE: f64 = 1.875_104_068_711_961;

/// A case's plate.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// The elastic body.
    pub body: usize,
    pub length: f64,
    pub thickness: f64,
    /// The free end's mid-thickness point (in 3D, mid-width too).
    pub tip: Vec<f64>,
    /// Thin-plate theory's period (in 3D, beam theory's), s.
    pub period: f64,
}

/// What the summary reports (`summary.json` `oscillation`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Oscillation {
    pub period: f64,
    pub theory: f64,
    /// Whole periods measured.
    pub periods: usize,
    /// Half the range of u_y at the tip, m.
    pub amplitude: f64,
}

impl Plate {
    /// The plate of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Plate, String> {
        let (body, plate) = only_elastic_body(case, "the plate")?;
        let (
            Shape::Box { min, max },
            Some(Shape::Box {
                min: c_min,
                max: c_max,
            }),
        ) = (&plate.shape, &plate.clamp)
        else {
            return Err("needs a box plate with a box clamp".into());
        };
        let thickness = max[1] - min[1];
        if (1..case.dim).any(|k| c_min[k] > min[k] || c_max[k] < max[k])
            || c_min[0] > min[0]
            || c_max[0] >= max[0]
        {
            return Err(
                "needs the clamp at the plate's low-x end, across its whole section".into(),
            );
        }
        // In 3D a beam, its sides free: E, not the plane strain's E / (1 - nu^2), which holds
        // for a width of the order of the thickness.
        if case.dim == 3 && max[2] - min[2] > 2.0 * thickness {
            return Err(format!(
                "in 3D is beam theory's: the width {} is over 2 thicknesses ({thickness})",
                max[2] - min[2]
            ));
        }
        let length = max[0] - c_max[0];
        if length < 5.0 * thickness {
            return Err(format!(
                "thin-plate theory needs a slender plate: its free length {length} is under 5 thicknesses ({thickness})"
            ));
        }
        let m = plate.material.elastic.expect("an elastic body's material");
        let k = FIRST_MODE / length;
        let plane_strain = if case.dim == 2 {
            1.0 - m.poisson_ratio.powi(2)
        } else {
            1.0
        };
        let omega2 =
            m.youngs_modulus * thickness.powi(2) * k.powi(4) / (12.0 * m.density * plane_strain);
        let mut tip: Vec<f64> = (0..case.dim).map(|k| 0.5 * (min[k] + max[k])).collect();
        tip[0] = max[0];
        Ok(Plate {
            body,
            length,
            thickness,
            tip,
            period: 2.0 * std::f64::consts::PI / omega2.sqrt(),
        })
    }

    /// The observer `plate-tip`, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        tip_observer(OBSERVER, self.body, &self.tip, interval)
    }

    /// The period from the tip's u_y (module doc); None with fewer than two upward crossings.
    pub fn oscillation(&self, series: &Series) -> Option<Oscillation> {
        let rows: Vec<(f64, f64)> = series.rows.iter().map(|r| (r[0], r[2])).collect();
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.1), hi.max(r.1))
            });
        let mean = rows.iter().map(|r| r.1).sum::<f64>() / rows.len() as f64;
        let crossings: Vec<f64> = rows
            .windows(2)
            .filter(|w| w[0].1 < mean && w[1].1 >= mean)
            .map(|w| w[0].0 + (mean - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
            .collect();
        let (first, last) = (crossings.first()?, crossings.last()?);
        let periods = crossings.len() - 1;
        (periods > 0).then(|| Oscillation {
            period: (last - first) / periods as f64,
            theory: self.period,
            periods,
            amplitude: 0.5 * (hi - lo),
        })
    }

    /// The period's error against the theory; an unmeasured period is an error of 1.
    pub fn error(&self, o: Option<&Oscillation>) -> ErrorReport {
        let relative = o.map_or(1.0, |o| (o.period / self.period - 1.0).abs());
        ErrorReport::norms("oscillating-plate", relative, relative)
    }
}

/// The case's one elastic body and its index (`what` names it in the message otherwise).
pub(crate) fn only_elastic_body<'a>(
    case: &'a Case,
    what: &str,
) -> Result<(usize, &'a Body), String> {
    let mut elastic = case
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.kind == BodyKind::Elastic);
    match (elastic.next(), elastic.next()) {
        (Some(one), None) => Ok(one),
        _ => Err(format!("needs one elastic body, {what}")),
    }
}

/// A displacement observer `name` of elastic body `body` at `tip`.
pub(crate) fn tip_observer(name: &str, body: usize, tip: &[f64], interval: f64) -> Observer {
    Observer {
        name: name.to_string(),
        kind: ObserverKind::Displacement {
            rigid: false,
            body,
            at: tip.to_vec(),
        },
        quantities: Vec::new(),
        interval,
    }
}

impl Benchmark for Plate {
    /// The tip, by default 200 samples a period.
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        vec![self.observer(interval.unwrap_or(self.period / 200.0))]
    }
}

impl<const D: usize> Evaluation<D> for Plate {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let oscillation = self.oscillation(series(end.case, record, OBSERVER));
        Ok(Report {
            error: Some(self.error(oscillation.as_ref())),
            figures: oscillation.map_or_else(Default::default, |o| figure("oscillation", &o)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_period_is_read_from_the_upward_crossings() {
        let plate = Plate {
            body: 0,
            length: 0.2,
            thickness: 0.02,
            tip: vec![0.2, 0.01],
            period: 0.25,
        };
        // u_y = 0.01 sin(2 pi t / 0.3) + 0.002, sampled every 1e-3 s for a second.
        let rows = (0..=1000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                vec![
                    t,
                    0.0,
                    0.01 * (2.0 * std::f64::consts::PI * t / 0.3).sin() + 0.002,
                ]
            })
            .collect();
        let o = plate.oscillation(&Series { rows }).unwrap();
        assert!((o.period - 0.3).abs() < 1e-4, "{o:?}");
        assert_eq!(o.periods, 3);
        assert!((o.amplitude - 0.01).abs() < 1e-6);
        assert!((plate.error(Some(&o)).l2_relative - 0.2).abs() < 1e-3);
        assert_eq!(plate.error(None).l2_relative, 1.0);
    }
}
