//! Flow past a cylinder in a channel against Schaefer & Turek 1996
//! (`analytic.solution = "schaefer-turek"`).
//!
//! The flow is read from the case's bodies: one circular wall that is not a container (the
//! cylinder, diameter D) and one inflow, whose velocity along its inward normal, averaged over
//! its inner face at `time.end`, is the mean speed U. Re = U D / nu picks the benchmark: 20
//! (2D-1, steady) or 100 (2D-2, periodic), within 1 %. Nothing is fixed in units.
//!
//! The solution adds the force observer `schaefer-turek` on the cylinder (src/observe), and
//! takes the coefficients Cd = 2 F_x / (rho U^2 D), Cl = 2 F_y / (rho U^2 D) (per unit depth,
//! the flow along +x) over t >= `analytic.average_from`: their means, and for 2D-2 the
//! Strouhal number St = f D / U of the lift's oscillation and the largest Cd and Cl over its
//! period (`Cylinder::periodic`). The error is relative to the benchmark's values (`error`).

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{figure, series};
use serde::{Deserialize, Serialize};

use crate::case::{BodyKind, Case, ForceMeasure, Observer, ObserverKind, OpenFlow};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The observer the comparison adds.
pub const OBSERVER: &str = "schaefer-turek";

/// A benchmark of Schaefer & Turek 1996 (docs/equations.md §9): the centre of their bounds.
#[derive(Debug, PartialEq)]
pub struct Benchmark {
    pub reynolds: f64,
    /// 2D-1: the steady drag coefficient; 2D-2: the largest over a period.
    pub drag: f64,
    /// 2D-2 only.
    pub strouhal: Option<f64>,
}

pub const BENCHMARKS: [Benchmark; 2] = [
    // 2D-1: Cd 5.5795
    Benchmark {
        reynolds: 20.0,
        drag: 5.5795,
        strouhal: None,
    },
    // 2D-2: Cd_max 3.22-3.24, St 0.295-0.305
    Benchmark {
        reynolds: 100.0,
        drag: 3.23,
        strouhal: Some(0.30),
    },
];

/// A case's cylinder in its channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub benchmark: &'static Benchmark,
    /// The cylinder body (index into `Case::bodies`).
    pub body: usize,
    pub diameter: f64,
    pub center: [f64; 2],
    /// U, the inflow's mean speed.
    pub mean_speed: f64,
    pub density: f64,
}

/// What the summary reports (summary.json `coefficients`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// Time means over t >= `analytic.average_from`.
    pub drag: f64,
    pub lift: f64,
    /// 2D-2: St, and the largest Cd and Cl over a period of their fit by harmonics of f
    /// (`periodic`); None for the steady 2D-1, and while fewer than two periods are sampled.
    pub strouhal: Option<f64>,
    pub drag_max: Option<f64>,
    pub lift_max: Option<f64>,
    /// 2D-1: the standard error of `drag` (`standard_error`); None for the periodic 2D-2, and
    /// with fewer than `MIN_BLOCKS` blocks sampled.
    pub drag_sem: Option<f64>,
}

/// Blocks of `BLOCK` D / U over which `standard_error` averages Cd, and how many it needs.
const BLOCK: f64 = 0.4;
const MIN_BLOCKS: usize = 8;

impl Cylinder {
    /// The cylinder of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Cylinder, String> {
        if case.dim != 2 || case.bodies.is_empty() {
            return Err("is a 2D channel of [[body]] tables".to_string());
        }
        let mut circles =
            case.bodies
                .iter()
                .enumerate()
                .filter_map(|(k, b)| match (&b.shape, &b.wall) {
                    (Shape::Ball { center, radius }, Some(w)) if !w.container => {
                        Some((k, center, *radius))
                    }
                    _ => None,
                });
        let (Some((body, center, radius)), None) = (circles.next(), circles.next()) else {
            return Err("needs exactly one circular wall body that is not a container".to_string());
        };
        let mut inflows = case
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.kind == BodyKind::Inflow);
        let (Some((inflow, _)), None) = (inflows.next(), inflows.next()) else {
            return Err("needs exactly one inflow body".to_string());
        };
        let buffer = case
            .buffers
            .iter()
            .find(|b| b.body == inflow)
            .expect("every inflow has its buffer");
        if buffer.axis != 0 || buffer.high {
            return Err("needs the inflow on the left side (the flow along +x)".to_string());
        }
        let Some(OpenFlow::Velocity(velocity)) = &case.bodies[inflow].open else {
            unreachable!("an inflow prescribes a velocity")
        };
        let (lo, hi) = case.bodies[inflow].shape.bounds();
        // The mean of u over the inner face, by the midpoint rule (exact to 1e-6 for the
        // parabola).
        const SAMPLES: usize = 1000;
        let width = hi[1] - lo[1];
        let mean_speed = (0..SAMPLES)
            .map(|k| {
                let y = lo[1] + (k as f64 + 0.5) / SAMPLES as f64 * width;
                velocity[0].eval(&[buffer.face, y, 0.0, case.time.end])
            })
            .sum::<f64>()
            / SAMPLES as f64;
        if mean_speed <= 0.0 {
            return Err(format!(
                "needs the inflow to carry fluid in (its mean u at t = time.end is {mean_speed})"
            ));
        }
        // The fluid's material (the cylinder's wall body carries one too)
        let fluid = case
            .bodies
            .iter()
            .find(|b| b.kind == BodyKind::Fluid)
            .map_or(&case.material, |b| &b.material);
        let diameter = 2.0 * radius;
        let reynolds = mean_speed * diameter / fluid.kinematic_viscosity;
        let Some(benchmark) = BENCHMARKS
            .iter()
            .find(|b| (reynolds / b.reynolds - 1.0).abs() <= 0.01)
        else {
            return Err(format!(
                "Schaefer & Turek's benchmarks are at Re = 20 and 100; this channel has Re = U D / nu = {reynolds:.6} (U = {mean_speed:.6}, the inflow's mean speed)"
            ));
        };
        Ok(Cylinder {
            benchmark,
            body,
            diameter,
            center: [center[0], center[1]],
            mean_speed,
            density: fluid.density,
        })
    }

    /// The force observer on the cylinder, sampling every `interval`.
    pub fn observer(&self, interval: f64) -> Observer {
        Observer {
            name: OBSERVER.to_string(),
            kind: ObserverKind::Force {
                body: self.body,
                center: self.center.to_vec(),
                measure: ForceMeasure::Balance,
            },
            quantities: Vec::new(),
            interval,
        }
    }

    /// The coefficients from the force observer's `series` over t >= `from`.
    pub fn coefficients(&self, series: &Series, from: f64) -> Coefficients {
        let scale = 2.0 / (self.density * self.mean_speed * self.mean_speed * self.diameter);
        let samples: Vec<(f64, f64, f64)> = series
            .rows
            .iter()
            .filter(|r| r[0] >= from * (1.0 - 1e-12))
            .map(|r| (r[0], scale * r[1], scale * r[2]))
            .collect();
        let n = samples.len() as f64;
        let drag = samples.iter().map(|s| s.1).sum::<f64>() / n;
        let lift = samples.iter().map(|s| s.2).sum::<f64>() / n;
        let periodic = self
            .benchmark
            .strouhal
            .and_then(|_| self.periodic(&samples, lift));
        let drag_sem = match self.benchmark.strouhal {
            None => standard_error(&samples, BLOCK * self.diameter / self.mean_speed),
            Some(_) => None,
        };
        Coefficients {
            drag,
            lift,
            strouhal: periodic.map(|p| p.0),
            drag_max: periodic.map(|p| p.1),
            lift_max: periodic.map(|p| p.2),
            drag_sem,
        }
    }

    /// The vortex street's (St, Cd_max, Cl_max) from samples (t, Cd, Cl) of mean lift `lift`.
    ///
    /// The force of a weakly compressible fluid carries the channel's acoustic modes (c0 / 2H
    /// and up) and the particles' noise, as large as the shedding itself, so neither Cl's
    /// crossings of its mean nor the raw largest values measure the street. f is the largest
    /// peak of Cl's periodogram |sum_k (Cl_k - mean) e^(-2 pi i f t_k)|^2 for St = f D / U up
    /// to 1 (bluff bodies shed at 0.1-0.5), on a grid 8 times finer than 1 / T and refined by
    /// the parabola through the peak and its neighbours. Cd_max and Cl_max are the largest
    /// values over a period of the least-squares fit of the mean and the first `HARMONICS`
    /// harmonics of f (over the whole periods sampled), in which what is not periodic at f
    /// averages out. None unless the samples span two periods of f.
    fn periodic(&self, samples: &[(f64, f64, f64)], lift: f64) -> Option<(f64, f64, f64)> {
        const HARMONICS: usize = 2;
        const OVERSAMPLING: f64 = 8.0;
        let (first, last) = (samples.first()?.0, samples.last()?.0);
        let span = last - first;
        let top = self.mean_speed / self.diameter;
        if span <= 0.0 || span * top < 2.0 {
            return None;
        }
        let power = |f: f64| {
            let (mut re, mut im) = (0.0, 0.0);
            for &(t, _, cl) in samples {
                let (sin, cos) = (2.0 * std::f64::consts::PI * f * t).sin_cos();
                re += (cl - lift) * cos;
                im -= (cl - lift) * sin;
            }
            re * re + im * im
        };
        let step = 1.0 / (OVERSAMPLING * span);
        let lowest = 2.0 / span;
        let grid: Vec<f64> = (0..)
            .map(|k| lowest + k as f64 * step)
            .take_while(|f| *f <= top)
            .collect();
        let powers: Vec<f64> = grid.iter().map(|&f| power(f)).collect();
        let peak = (0..powers.len()).max_by(|&a, &b| powers[a].total_cmp(&powers[b]))?;
        let mut frequency = grid[peak];
        if peak > 0 && peak + 1 < powers.len() {
            // the vertex of the parabola through the peak and its neighbours
            let (a, b, c) = (powers[peak - 1], powers[peak], powers[peak + 1]);
            let curvature = a - 2.0 * b + c;
            if curvature < 0.0 {
                frequency += 0.5 * (a - c) / curvature * step;
            }
        }
        if span * frequency < 2.0 {
            return None;
        }
        // Whole periods only, so that the harmonics are orthogonal over the samples.
        let periods = (span * frequency).floor();
        let whole: Vec<&(f64, f64, f64)> = samples
            .iter()
            .filter(|s| s.0 <= first + periods / frequency)
            .collect();
        let count = whole.len() as f64;
        let omega = |n: usize| 2.0 * std::f64::consts::PI * n as f64 * frequency;
        let largest_of_fit = |value: fn(&(f64, f64, f64)) -> f64| {
            let mean = whole.iter().map(|s| value(s)).sum::<f64>() / count;
            let terms: Vec<(f64, f64)> = (1..=HARMONICS)
                .map(|n| {
                    whole.iter().fold((0.0, 0.0), |(a, b), s| {
                        let (sin, cos) = (omega(n) * s.0).sin_cos();
                        let v = 2.0 * (value(s) - mean) / count;
                        (a + v * cos, b + v * sin)
                    })
                })
                .collect();
            // the fitted period's largest value, on a grid of 1000 phases
            (0..1000)
                .map(|k| {
                    let t = k as f64 / (1000.0 * frequency);
                    let periodic: f64 = (1..=HARMONICS)
                        .zip(&terms)
                        .map(|(n, (a, b))| {
                            let (sin, cos) = (omega(n) * t).sin_cos();
                            a * cos + b * sin
                        })
                        .sum();
                    mean + periodic
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (drag_max, lift_max) = (largest_of_fit(|s| s.1), largest_of_fit(|s| s.2));
        Some((
            frequency * self.diameter / self.mean_speed,
            drag_max,
            lift_max,
        ))
    }

    /// The error against the benchmark (module doc): 2D-1 |Cd / Cd_ref - 1| in both norms;
    /// 2D-2 St's relative error as `l2_relative` and Cd_max's as `max_relative` (each 1, 100 %,
    /// while there is none), so that `analytic.l2_tolerance` and `max_tolerance` are
    /// their limits.
    pub fn error(&self, c: &Coefficients) -> ErrorReport {
        let b = self.benchmark;
        let (first, second) = match b.strouhal {
            None => {
                let drag = (c.drag / b.drag - 1.0).abs();
                (drag, drag)
            }
            Some(st) => (
                c.strouhal.map_or(1.0, |s| (s / st - 1.0).abs()),
                c.drag_max.map_or(1.0, |d| (d / b.drag - 1.0).abs()),
            ),
        };
        ErrorReport::norms("schaefer-turek", first, second)
    }
}

/// The standard error of the mean Cd of samples (t, Cd, Cl): the standard deviation of Cd's
/// means over consecutive blocks of `block` seconds, over the square root of their number
/// (the batch means method). A weakly compressible fluid's force is noisy, a standard
/// deviation of 13 % of the mean drag at Re = 20, and white over the block lengths that
/// matter: one run gave 0.159, 0.162, 0.162, 0.188 and 0.144 for blocks of 0.2, 0.4, 0.8, 1
/// and 2 D / U (docs/validation.md §8). None with fewer than `MIN_BLOCKS` whole blocks.
fn standard_error(samples: &[(f64, f64, f64)], block: f64) -> Option<f64> {
    let first = samples.first()?.0;
    let mut means: Vec<(f64, usize)> = Vec::new();
    for &(t, cd, _) in samples {
        let k = ((t - first) / block + 1e-9).floor() as usize;
        if means.len() <= k {
            means.resize(k + 1, (0.0, 0));
        }
        means[k].0 += cd;
        means[k].1 += 1;
    }
    // The last block is whole only if the samples reach its end.
    let last = samples.last()?.0;
    if last < first + means.len() as f64 * block - 1e-9 * block {
        means.pop();
    }
    let means: Vec<f64> = means
        .iter()
        .filter(|m| m.1 > 0)
        .map(|(sum, n)| sum / *n as f64)
        .collect();
    let k = means.len();
    if k < MIN_BLOCKS {
        return None;
    }
    let mean = means.iter().sum::<f64>() / k as f64;
    let variance = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
    Some((variance / k as f64).sqrt())
}

/// `schaefer-turek` bound to a case: its cylinder and the time the coefficients' means start.
#[derive(Debug, Clone, Copy)]
pub struct SchaeferTurek {
    pub cylinder: Cylinder,
    pub average_from: f64,
}

impl crate::validation::Benchmark for SchaeferTurek {
    /// The force on the cylinder, by default every D / (100 U).
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        let c = &self.cylinder;
        vec![c.observer(interval.unwrap_or(0.01 * c.diameter / c.mean_speed))]
    }
}

impl<const D: usize> Evaluation<D> for SchaeferTurek {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let force = series(end.case, record, OBSERVER);
        let coefficients = self.cylinder.coefficients(force, self.average_from);
        Ok(Report {
            error: Some(self.cylinder.error(&coefficients)),
            figures: figure("coefficients", &coefficients),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder(benchmark: &'static Benchmark) -> Cylinder {
        Cylinder {
            benchmark,
            body: 0,
            diameter: 0.1,
            center: [0.2, 0.2],
            mean_speed: 1.0,
            density: 1.0,
        }
    }

    /// A force F_x = 0.5 rho U^2 D (3.2 + 0.03 cos(4 pi f t)), F_y = 0.5 rho U^2 D
    /// sin(2 pi f t) with St = 0.3, under a noise of amplitude 2 (the acoustic modes and the
    /// particles' noise of a run): the means, St and the largest values of the period come
    /// back.
    #[test]
    fn coefficients_of_an_oscillating_force_under_noise() {
        let c = cylinder(&BENCHMARKS[1]);
        let f = 0.3 * c.mean_speed / c.diameter;
        let half = 0.5 * c.diameter;
        let mut noise = uniform_noise(12345);
        let rows = (0..=8000)
            .map(|k| {
                let t = k as f64 * 0.001;
                let phase = 2.0 * std::f64::consts::PI * f * t;
                let cd = 3.2 + 0.03 * (2.0 * phase).cos() + noise();
                let cl = phase.sin() + noise();
                vec![t, half * cd, half * cl, 0.0]
            })
            .collect();
        let got = c.coefficients(&Series { rows }, 2.0);
        assert!((got.drag - 3.2).abs() < 0.02, "{got:?}");
        assert!(got.lift.abs() < 0.02, "{got:?}");
        assert!((got.strouhal.unwrap() / 0.3 - 1.0).abs() < 0.003, "{got:?}");
        // The fit's coefficients carry the noise's sigma sqrt(2 / N) = 0.02 each (sigma 1.15,
        // N = 6000 samples): the largest value of the fitted period is about 1 % high.
        assert!(
            (got.drag_max.unwrap() / 3.23 - 1.0).abs() < 0.015,
            "{got:?}"
        );
        assert!((got.lift_max.unwrap() - 1.0).abs() < 0.05, "{got:?}");
        let e = c.error(&got);
        assert!(e.l2_relative < 0.003 && e.max_relative < 0.015, "{e:?}");
        // Less than two periods after `from`: no St, and both errors 100 %.
        let rows = vec![vec![0.0, 100.0, 0.0, 0.0], vec![4.0, half * 3.23, 0.0, 0.0]];
        let got = c.coefficients(&Series { rows }, 4.0);
        assert!(
            (got.drag - 3.23).abs() < 1e-12 && got.strouhal.is_none(),
            "{got:?}"
        );
        let e = c.error(&got);
        assert!(e.l2_relative == 1.0 && e.max_relative == 1.0, "{e:?}");
    }

    /// A white noise uniform in [-2, 2), from a linear congruential generator.
    fn uniform_noise(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            4.0 * ((seed >> 11) as f64 / (1u64 << 53) as f64) - 2.0
        }
    }

    /// 2D-1: the standard error of the mean drag under a white noise of standard deviation
    /// sigma, sampled N times, is sigma / sqrt(N), which the block means find; the 2D-2 and a
    /// short series give none.
    #[test]
    fn the_drag_standard_error_of_a_white_noise() {
        let c = cylinder(&BENCHMARKS[0]);
        let half = 0.5 * c.diameter;
        // sigma = 2 / sqrt(3)
        let mut noise = uniform_noise(777);
        // 8000 samples over 8 s: 200 blocks of 0.4 D / U = 0.04 s.
        let rows = (0..8000)
            .map(|k| vec![k as f64 * 0.001, half * (5.58 + noise()), 0.0, 0.0])
            .collect();
        let got = c.coefficients(&Series { rows }, 0.0);
        let exact = 2.0 / 3f64.sqrt() / 8000f64.sqrt();
        let sem = got.drag_sem.unwrap();
        // The estimate from 200 blocks is itself uncertain by 1 / sqrt(2 * 199) = 5 %.
        assert!((sem / exact - 1.0).abs() < 0.15, "{sem} against {exact}");
        assert!((got.drag - 5.58).abs() < 4.0 * exact, "{got:?}");
        // Seven blocks: none.
        let rows = (0..280)
            .map(|k| vec![k as f64 * 0.001, half * 5.58, 0.0, 0.0])
            .collect();
        assert_eq!(c.coefficients(&Series { rows }, 0.0).drag_sem, None);
        // The periodic benchmark: none.
        let c = cylinder(&BENCHMARKS[1]);
        let rows = (0..8000)
            .map(|k| vec![k as f64 * 0.001, half * 3.2, 0.0, 0.0])
            .collect();
        assert_eq!(c.coefficients(&Series { rows }, 0.0).drag_sem, None);
    }

    /// 2D-1: the error is Cd's alone.
    #[test]
    fn the_steady_error_is_the_drag_coefficients() {
        let c = cylinder(&BENCHMARKS[0]);
        let rows = vec![vec![1.0, 0.05 * 5.5795 * 1.02, 0.0, 0.0]];
        let e = c.error(&c.coefficients(&Series { rows }, 0.0));
        assert!((e.l2_relative - 0.02).abs() < 1e-12 && (e.max_relative - 0.02).abs() < 1e-12);
    }
}
