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

/// max_i |dv_i/dt| over the material.
pub(super) fn largest_acceleration<const D: usize>(
    p: &crate::store::particles::Particles<D>,
) -> f64 {
    let n = p.n_material;
    max_of(&p.acceleration[..n], |a| crate::base::vector::dot(a, a)).sqrt()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fluid_particle_is_healthy_while_finite_and_within_its_density_band() {
        let (x, v) = ([0.1, 0.2], [1.0, -1.0]);
        assert!(healthy_fluid(&x, &v, 1.0));
        assert!(healthy_fluid(&x, &v, 0.5) && healthy_fluid(&x, &v, 2.0));
        assert!(!healthy_fluid(&x, &v, 0.499) && !healthy_fluid(&x, &v, 2.001));
        assert!(!healthy_fluid(&x, &v, f64::NAN));
        assert!(!healthy_fluid(&[f64::NAN, 0.0], &v, 1.0));
        assert!(!healthy_fluid(&x, &[0.0, f64::INFINITY], 1.0));
    }

    #[test]
    fn the_escape_bounds_hold_their_faces_and_refuse_nan() {
        let bounds = [(0.0, 1.0), (-1.0, 1.0)];
        assert!(inside(&[0.0, 1.0], &bounds) && inside(&[1.0, -1.0], &bounds));
        assert!(!inside(&[1.0 + 1e-12, 0.0], &bounds));
        assert!(!inside(&[f64::NAN, 0.0], &bounds));
    }

    /// The reduction of a step's extremes is exact: any grouping of the particles gives the
    /// same maxima, the same escaped count and the unhealthy particle of lowest id.
    #[test]
    fn the_step_extremes_combine_in_any_order() {
        let of = |a: f64, s: f64, d: f64, bad: Option<(usize, usize)>, escaped| StepExtremes {
            max_acceleration2: a,
            max_speed2: s,
            max_density_deviation: d,
            first_bad: bad,
            escaped,
        };
        let parts = [
            of(1.0, 4.0, 0.01, Some((7, 0)), 1),
            of(3.0, 2.0, 0.03, None, 0),
            of(2.0, 5.0, 0.02, Some((3, 9)), 2),
        ];
        let left = StepExtremes::combine(StepExtremes::combine(parts[0], parts[1]), parts[2]);
        let right = StepExtremes::combine(parts[2], StepExtremes::combine(parts[1], parts[0]));
        for r in [left, right] {
            assert_eq!(
                (r.max_acceleration2, r.max_speed2, r.max_density_deviation),
                (3.0, 5.0, 0.03)
            );
            assert_eq!((r.first_bad, r.escaped), (Some((3, 9)), 3));
        }
        let none = StepExtremes::combine(StepExtremes::default(), StepExtremes::default());
        assert_eq!((none.first_bad, none.escaped), (None, 0));
    }

    #[test]
    fn the_scaled_residual_of_nothing_is_zero_and_of_a_zero_field_infinite() {
        assert_eq!(scaled_residual(0.0, 0.0), 0.0);
        assert_eq!(scaled_residual(0.0, 3.0), 0.0);
        assert_eq!(scaled_residual(1.0, 0.0), f64::INFINITY);
        assert_eq!(scaled_residual(1.0, 4.0), 0.25);
        assert_eq!(max_of(&[1.0, -5.0, 3.0], |v: &f64| v.abs()), 5.0);
    }

    #[test]
    fn an_instability_names_its_step_particle_and_quantity() {
        let bad = Instability {
            particle: 12,
            quantity: "density ratio",
            value: "2.5".to_string(),
            hint: "lower time.cfl",
        };
        let e = unstable_error(&bad, 41, 0.5, "out/failed.csv".into());
        let message = e.to_string();
        for part in [
            "step 41",
            "particle 12",
            "density ratio 2.5",
            "lower time.cfl",
        ] {
            assert!(message.contains(part), "{message}");
        }
        assert_eq!(e.exit_code(), 1);
    }
}
