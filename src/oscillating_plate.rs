//! Gray, Monaghan & Swift 2001's oscillating cantilever plate
//! (`analytic.solution = "oscillating-plate"`).
//!
//! The plate is read from the case: one 2D elastic body, a box of thickness H along y, with a
//! `clamp` box at its low-x end across the whole thickness; the free length L runs from the
//! clamp's face to the plate's end. Thin-plate theory (plane strain) gives the first bending
//! mode's angular frequency
//!
//!   omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)),   k L = 1.875104 (cos kL cosh kL = -1),
//!
//! whatever the units. The solution adds the observer `plate-tip`, the displacement of the
//! particle nearest the free end's mid-thickness, and measures the period from the times u_y
//! crosses its mean upward (interpolated linearly between samples): the mean spacing of the
//! first and last crossings over the whole periods between them. `l2_relative` and
//! `max_relative` are the period's relative error against the theory.

use serde::Serialize;

use crate::case::{Body, BodyKind, Case, Observer, ObserverKind};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observer the comparison adds.
pub const OBSERVER: &str = "plate-tip";

/// kL of the first mode of a clamped-free beam.
pub const FIRST_MODE: f64 = 1.875_104_068_711_961;

/// A case's plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plate {
    /// The elastic body.
    pub body: usize,
    pub length: f64,
    pub thickness: f64,
    /// The free end's mid-thickness point.
    pub tip: [f64; 2],
    /// Thin-plate theory's period, s.
    pub period: f64,
}

/// What the summary reports (`summary.json` `oscillation`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
        if case.dim != 2 {
            return Err("is a 2D solution (plane strain)".into());
        }
        let thickness = max[1] - min[1];
        if c_min[0] > min[0] || c_max[0] >= max[0] || c_min[1] > min[1] || c_max[1] < max[1] {
            return Err(
                "needs the clamp at the plate's low-x end, across its whole thickness".into(),
            );
        }
        let length = max[0] - c_max[0];
        if length < 5.0 * thickness {
            return Err(format!(
                "thin-plate theory needs a slender plate: its free length {length} is under 5 thicknesses ({thickness})"
            ));
        }
        let m = plate.material.elastic.expect("an elastic body's material");
        let k = FIRST_MODE / length;
        let omega2 = m.youngs_modulus * thickness.powi(2) * k.powi(4)
            / (12.0 * m.density * (1.0 - m.poisson_ratio.powi(2)));
        Ok(Plate {
            body,
            length,
            thickness,
            tip: [max[0], 0.5 * (min[1] + max[1])],
            period: 2.0 * std::f64::consts::PI / omega2.sqrt(),
        })
    }

    /// The observer `plate-tip`, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        tip_observer(OBSERVER, self.body, self.tip, interval)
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
pub(crate) fn tip_observer(name: &str, body: usize, tip: [f64; 2], interval: f64) -> Observer {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_period_is_read_from_the_upward_crossings() {
        let plate = Plate {
            body: 0,
            length: 0.2,
            thickness: 0.02,
            tip: [0.2, 0.01],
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
