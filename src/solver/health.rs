//! What makes a step good: a refused step's instability, the health of a fluid particle, the
//! step's extremes reduced over the particles, and the steady residual.

use rayon::prelude::*;

use crate::base::error::Error;
use crate::base::vector::Vector;

/// Why a step was refused: the first bad value found.
#[derive(Debug, Clone)]
pub struct Instability {
    pub particle: usize,
    pub quantity: &'static str,
    pub value: String,
    pub hint: &'static str,
}

/// A fluid particle is healthy when its position and velocity are finite and its density
/// ratio rho / rho0 is within [0.5, 2].
pub(super) fn healthy_fluid<const D: usize>(
    x: &Vector<D>,
    v: &Vector<D>,
    density_ratio: f64,
) -> bool {
    // NaN fails every comparison
    (0.5..=2.0).contains(&density_ratio) && x.iter().chain(v).all(|c| c.is_finite())
}

/// Whether x is within the escape bounds (`Simulation::escape_bounds`); NaN is not.
pub(super) fn inside<const D: usize>(x: &Vector<D>, escape: &[(f64, f64); D]) -> bool {
    (0..D).all(|k| x[k] >= escape[k].0 && x[k] <= escape[k].1)
}

/// What the second kick finds over the fluid particles, reduced in parallel: maxima and the
/// first unhealthy index are exact reductions, independent of the thread count.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct StepExtremes {
    /// max |dv/dt|^2 and max |v|^2 (one square root per step, not two per particle)
    pub(super) max_acceleration2: f64,
    pub(super) max_speed2: f64,
    pub(super) max_density_deviation: f64,
    /// The unhealthy particle of lowest id, as (id, index): the same for any storage order.
    pub(super) first_bad: Option<(usize, usize)>,
    /// Healthy particles outside the escape bounds (lost, with `particles.max_lost`).
    pub(super) escaped: usize,
}

impl StepExtremes {
    pub(super) fn combine(a: Self, b: Self) -> Self {
        StepExtremes {
            max_acceleration2: a.max_acceleration2.max(b.max_acceleration2),
            max_speed2: a.max_speed2.max(b.max_speed2),
            max_density_deviation: a.max_density_deviation.max(b.max_density_deviation),
            first_bad: match (a.first_bad, b.first_bad) {
                (Some(i), Some(j)) => Some(i.min(j)),
                (i, j) => i.or(j),
            },
            escaped: a.escaped + b.escaped,
        }
    }
}

/// The largest f(v) over `values`, in parallel (max is exact, so the result does not depend on
/// the thread count).
pub(super) fn max_of<T: Sync>(values: &[T], f: impl Fn(&T) -> f64 + Sync + Send) -> f64 {
    values.par_iter().map(f).reduce(|| 0.0, f64::max)
}

/// rate * tau / max|Q|, with 0/0 = 0 (nothing changes) and r/0 = inf.
pub(super) fn scaled_residual(rate_times_tau: f64, max_q: f64) -> f64 {
    if rate_times_tau == 0.0 {
        0.0
    } else if max_q == 0.0 {
        f64::INFINITY
    } else {
        rate_times_tau / max_q
    }
}

/// Turns a refused step into the library error, after `saved` was written.
pub fn unstable_error(bad: &Instability, step: u64, time: f64, saved: std::path::PathBuf) -> Error {
    Error::Unstable {
        message: format!(
            "run went unstable at step {step} (t = {time:.6e}): particle {} has {} {}\nhint: {}",
            bad.particle, bad.quantity, bad.value, bad.hint
        ),
        saved: Some(saved),
    }
}
