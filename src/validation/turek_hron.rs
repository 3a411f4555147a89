//! Turek & Hron 2006's CSM3 benchmark: an elastic beam, clamped in a rigid cylinder, swinging
//! under gravity from rest (`analytic.solution = "turek-hron-csm3"`).
//!
//! The case is read from its body: one 2D elastic box, 0.02 thick, its left end inside a
//! circular `clamp` of radius 0.05 (the cylinder) on its axis, its free end 0.4 from the
//! circle's centre (0.35 beyond the cylinder, as Turek & Hron round it); the material of CSM3
//! (rho 1000, E 1.4 MPa, nu 0.4, Saint Venant-Kirchhoff), gravity 2 m/s^2 along -y. The beam
//! swings about its deflected shape without damping; Turek & Hron give the tip A's
//! displacement as mean +- amplitude, (max + min) / 2 +- (max - min) / 2, and the frequency:
//! u_x -14.305e-3 +- 14.305e-3, u_y -63.607e-3 +- 65.160e-3, f = 1.0995 Hz. The solution adds
//! the observer `beam-tip` at A, reads those from all its samples (the frequency from the
//! minima of u_y: the mean spacing of the first and the last), and reports them in summary.json
//! `beam`. `l2_relative` is the larger error of u_y's mean and amplitude, `max_relative` the
//! frequency's.

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{Benchmark, figure, series};
use serde::{Deserialize, Serialize};

use crate::case::elastic::Constitutive;
use crate::case::{Case, Observer};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;
use crate::validation::oscillating_plate::{only_elastic_body, tip_observer};

/// The observer the comparison adds.
pub const OBSERVER: &str = "beam-tip";

/// Turek & Hron's tip displacement (mean, amplitude) along x and y, m, and frequency, Hz.
pub const CSM3: TipMotion = TipMotion {
    ux_mean: -14.305e-3,
    ux_amplitude: 14.305e-3,
    uy_mean: -63.607e-3,
    uy_amplitude: 65.160e-3,
    frequency: 1.0995,
};

/// What the tip does (`summary.json` `beam`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipMotion {
    pub ux_mean: f64,
    pub ux_amplitude: f64,
    pub uy_mean: f64,
    pub uy_amplitude: f64,
    pub frequency: f64,
}

/// A case's beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    pub body: usize,
    /// Point A, the free end's mid-thickness.
    pub tip: [f64; 2],
}

impl Beam {
    /// The beam of a case (module doc); `Err` says what differs from CSM3.
    pub fn of(case: &Case) -> Result<Beam, String> {
        let (body, beam) = only_elastic_body(case, "the beam")?;
        if case.dim != 2 {
            return Err("is a 2D benchmark".into());
        }
        let (Shape::Box { min, max }, Some(Shape::Ball { center, radius })) =
            (&beam.shape, &beam.clamp)
        else {
            return Err("needs a box beam clamped by a circle, the cylinder".into());
        };
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-3);
        let m = beam.material.elastic.expect("an elastic body's material");
        let ok = close(max[1] - min[1], 0.02)
            && close(0.5 * (min[1] + max[1]), center[1])
            && min[0] <= center[0]
            && close(*radius, 0.05)
            && close(max[0] - center[0], 0.4)
            && close(m.density, 1000.0)
            && close(m.youngs_modulus, 1.4e6)
            && close(m.poisson_ratio, 0.4)
            && m.constitutive == Constitutive::SaintVenantKirchhoff
            && case.gravity.len() == 2
            && case.gravity[0] == 0.0
            && close(case.gravity[1], -2.0);
        if !ok {
            return Err(
                "is Turek & Hron's CSM3 only: a beam 0.02 thick, clamped by a circle of radius 0.05 on its axis, its end 0.4 from the circle's centre (0.35 free); rho 1000, E 1.4e6, nu 0.4, saint-venant-kirchhoff; gravity [0, -2]"
                    .into(),
            );
        }
        Ok(Beam {
            body,
            tip: [max[0], 0.5 * (min[1] + max[1])],
        })
    }

    /// The observer `beam-tip`, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        tip_observer(OBSERVER, self.body, &self.tip, interval)
    }

    /// The tip's motion from its samples (module doc); None with fewer than two minima of u_y.
    pub fn motion(&self, series: &Series) -> Option<TipMotion> {
        let column = |c: usize| series.rows.iter().map(move |r| r[c]);
        let range = |c: usize| {
            column(c).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
        };
        let ((x_lo, x_hi), (y_lo, y_hi)) = (range(1), range(2));
        let rows = &series.rows;
        let minima: Vec<f64> = (1..rows.len().saturating_sub(1))
            .filter(|&i| rows[i][2] < rows[i - 1][2] && rows[i][2] <= rows[i + 1][2])
            .map(|i| rows[i][0])
            .collect();
        let (first, last) = (minima.first()?, minima.last()?);
        (minima.len() >= 2).then(|| TipMotion {
            ux_mean: 0.5 * (x_lo + x_hi),
            ux_amplitude: 0.5 * (x_hi - x_lo),
            uy_mean: 0.5 * (y_lo + y_hi),
            uy_amplitude: 0.5 * (y_hi - y_lo),
            frequency: (minima.len() - 1) as f64 / (last - first),
        })
    }

    /// The errors against CSM3 (module doc); an unmeasured motion is an error of 1.
    pub fn error(&self, m: Option<&TipMotion>) -> ErrorReport {
        let relative = |got: f64, reference: f64| (got / reference - 1.0).abs();
        let (l2, max) = m.map_or((1.0, 1.0), |m| {
            (
                relative(m.uy_mean, CSM3.uy_mean).max(relative(m.uy_amplitude, CSM3.uy_amplitude)),
                relative(m.frequency, CSM3.frequency),
            )
        });
        ErrorReport::norms("turek-hron-csm3", l2, max)
    }
}

impl Benchmark for Beam {
    /// The tip, by default 200 samples over CSM3's period.
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        vec![self.observer(interval.unwrap_or(1.0 / (200.0 * CSM3.frequency)))]
    }
}

impl<const D: usize> Evaluation<D> for Beam {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let motion = self.motion(series(end.case, record, OBSERVER));
        Ok(Report {
            error: Some(self.error(motion.as_ref())),
            figures: motion.map_or_else(Default::default, |m| figure("beam", &m)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motion_is_read_from_the_extremes_and_the_minima() {
        // u = -0.06 + 0.06 cos(2 pi 1.1 t) along y, half of it along x, for 3 s.
        let rows = (0..=3000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let s = 0.06 * ((2.0 * std::f64::consts::PI * 1.1 * t).cos() - 1.0);
                vec![t, 0.5 * s, s]
            })
            .collect();
        let beam = Beam {
            body: 0,
            tip: [0.6, 0.2],
        };
        let m = beam.motion(&Series { rows }).unwrap();
        assert!(
            // (the samples miss the exact extremes by 5e-8)
            (m.uy_mean + 0.06).abs() < 1e-6 && (m.uy_amplitude - 0.06).abs() < 1e-6,
            "{m:?}"
        );
        assert!((m.ux_mean + 0.03).abs() < 1e-6, "{m:?}");
        assert!((m.frequency / 1.1 - 1.0).abs() < 1e-3, "{m:?}");
        assert!((beam.error(Some(&m)).max_relative - (1.1 / 1.0995 - 1.0)).abs() < 1e-3);
    }
}
