//! Time stepping: stability limits, and a schedule that lands steps exactly on the output
//! times, the analytic comparison times and `time.end`.

use crate::base::error::{Error, Result};
use crate::base::vector::norm;
use crate::case::{BodyKind, Case, Density, Disorder, Integrator, Physics, Pressure};

/// The stable explicit step of a case, before `time.dt` overrides it (an adaptive run's
/// first step, `Simulation::adaptive_dt`, is the same at rest). With the default
/// `time.cfl = 0.25` these are Morris et al. 1997's limits,
///   dt <= min(0.25 h / c0, 0.125 h^2 / nu, 0.25 sqrt(h / |F|)),
/// and for heat conduction dt <= 0.1 rho c h^2 / k (the largest k / (rho c) of the materials).
/// Measured on the plate problem, the explicit
/// march goes unstable near 0.37 h^2 / alpha (cubic, h = 1.2 dx), 0.55 (quintic, h = dx) and
/// 0.33 (Wendland C2, h = 1.5 dx): the default keeps a margin of 3 or more.
pub fn stable_dt(case: &Case) -> f64 {
    let h = case.h;
    let cfl = case.time.cfl;
    match case.physics {
        // The most diffusive material sets it.
        Physics::Heat => cfl * 0.4 * h * h / case.diffusivity_range().1,
        Physics::Fluid => {
            let m = &case.material;
            let top_wall_speed = case
                .sides
                .iter()
                .filter_map(|s| match s {
                    crate::case::Side::Wall { velocity } => Some(norm_slice(velocity)),
                    _ => None,
                })
                .fold(0.0, f64::max);
            // The acoustic limit counts the wall speed too: the flow never outruns c0 + |v|.
            let acoustic = h / (m.sound_speed + top_wall_speed);
            let viscous = viscous_limit(case);
            let total: Vec<f64> = (0..case.dim)
                .map(|k| case.body_force[k] + case.gravity[k])
                .collect();
            let force = norm_slice(&total);
            let body = if force > 0.0 {
                (h / force).sqrt()
            } else {
                f64::INFINITY
            };
            cfl * acoustic.min(viscous).min(body).min(thermal_limit(case))
        }
        // Elastic bodies: the fastest wave, the P-wave sqrt((lambda + 2 mu) / rho0), crosses h
        // (Zhang, Hu & Adams 2017 take 0.6 h / c; the default cfl keeps a margin), and the
        // gravity limit of the fluid.
        Physics::Elastic => {
            let fastest = case
                .bodies
                .iter()
                .filter_map(|b| b.material.elastic.map(|m| m.p_wave_speed()))
                .fold(0.0, f64::max);
            let g = norm_slice(&case.gravity);
            let body = if g > 0.0 {
                (h / g).sqrt()
            } else {
                f64::INFINITY
            };
            cfl * (h / fastest).min(body)
        }
    }
}

/// The fluid's step (`time.integrator`, docs/architecture.md, steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidStep {
    /// Stormer-Verlet with the density drifting with the positions: the continuity pass at
    /// the drifted positions, then the momentum pass at the new densities. Stable for sound
    /// waves up to omega dt < 2, with or without viscosity.
    Verlet,
    /// Kick-drift-kick with the density kicked like the velocity, both rates from one pass
    /// a step. It amplifies a sound wave of frequency omega = c0 k by 1 + (omega dt)^2 / 4 a
    /// step, which the viscosity's damping, about 1 - nu k^2 dt a step, outweighs at every
    /// wavelength once c0^2 dt < 4 nu: taken where c0^2 dt <= 2 nu, a margin of 2.
    KickDriftKick,
}

impl FluidStep {
    pub fn name(self) -> &'static str {
        match self {
            FluidStep::Verlet => "verlet",
            FluidStep::KickDriftKick => "kick-drift-kick",
        }
    }
}

/// The fluid's step of `case`: `time.integrator`, or for `auto` the kick-drift-kick where it
/// is damped and the case uses none of what it leaves out (`kick_drift_kick_excluded`),
/// Stormer-Verlet otherwise. An explicit kick-drift-kick that is not is bad input.
pub fn fluid_step(case: &Case) -> Result<FluidStep> {
    let damped = || {
        let (c0, nu) = (case.material.sound_speed, case.material.kinematic_viscosity);
        let dt = largest_fluid_step(case);
        if c0 * c0 * dt <= 2.0 * nu {
            Ok(())
        } else {
            Err(format!(
                "sound waves would grow: c0^2 dt = {:.4e} exceeds 2 nu = {:.4e} (the largest step dt = {dt:.4e})",
                c0 * c0 * dt,
                2.0 * nu
            ))
        }
    };
    let allowed = || kick_drift_kick_excluded(case).map_or_else(damped, Err);
    match case.time.integrator {
        Integrator::Verlet => Ok(FluidStep::Verlet),
        Integrator::Auto => Ok(match allowed() {
            Ok(()) => FluidStep::KickDriftKick,
            Err(_) => FluidStep::Verlet,
        }),
        Integrator::KickDriftKick => allowed().map(|()| FluidStep::KickDriftKick).map_err(|why| {
            Error::input(format!(
                "time.integrator = \"kick-drift-kick\": {why}; use \"verlet\" (or \"auto\", which chooses)"
            ))
        }),
    }
}

/// What of `case` the kick-drift-kick leaves out, if anything: all that needs the density,
/// the pressure or the particles' order at the drifted positions before the momentum pass,
/// and the bodies that move with the fluid's force.
fn kick_drift_kick_excluded(case: &Case) -> Option<String> {
    let moving_body = case
        .bodies
        .iter()
        .find(|b| matches!(b.kind, BodyKind::Elastic | BodyKind::Rigid));
    if case.density == Density::Summation {
        Some(
            "the summed density (particles.density = \"summation\") needs a pass of its own".into(),
        )
    } else if case.density_diffusion > 0.0 {
        Some("the density diffusion (particles.density_diffusion) drifts with the density".into())
    } else if matches!(case.pressure, Pressure::Edac { .. }) {
        Some("EDAC's pressure (particles.pressure) needs a pass of its own".into())
    } else if case.disorder != Disorder::None {
        Some("the disorder remedies (particles.shifting, particles.transport_velocity) need the Verlet step".into())
    } else if !case.buffers.is_empty() {
        Some("open boundaries need the Verlet step".into())
    } else {
        moving_body.map(|body| {
            format!(
                "body `{}` of kind {} moves with the fluid's force, which needs the Verlet step",
                body.name,
                body.kind.name()
            )
        })
    }
}

/// The largest step a fluid run of `case` can take: `time.dt`, or the cfl times the acoustic,
/// viscous and thermal limits, which bound both `stable_dt` and `Simulation::adaptive_dt`.
fn largest_fluid_step(case: &Case) -> f64 {
    case.time.fixed_dt.unwrap_or_else(|| {
        let acoustic = case.h / case.material.sound_speed;
        case.time.cfl * acoustic.min(viscous_limit(case)).min(thermal_limit(case))
    })
}

/// A viscous fluid's limit before the cfl, 0.5 h^2 / nu (0.125 h^2 / nu at the default cfl,
/// Morris et al. 1997).
pub fn viscous_limit(case: &Case) -> f64 {
    0.5 * case.h * case.h / case.material.kinematic_viscosity
}

/// A fluid that carries a temperature: 0.4 h^2 / kappa, kappa = k / (rho c) the largest of
/// the fluid's and the solids' it touches, the heat step's limit (times the cfl, 0.1 h^2 /
/// kappa by default); unbounded otherwise.
pub fn thermal_limit(case: &Case) -> f64 {
    if case.thermal_flow() {
        0.4 * case.h * case.h / case.diffusivity_range().1
    } else {
        f64::INFINITY
    }
}

fn norm_slice(v: &[f64]) -> f64 {
    match v.len() {
        2 => norm(&[v[0], v[1]]),
        _ => norm(&[v[0], v[1], v[2]]),
    }
}

/// The step the case runs with, and whether a fixed `time.dt` exceeds the stable limit.
pub fn chosen_dt(case: &Case) -> (f64, Option<String>) {
    let stable = stable_dt(case);
    match case.time.fixed_dt {
        Some(dt) if dt > stable => (
            dt,
            Some(format!(
                "warning: time.dt = {dt:.4e} exceeds the stable step {stable:.4e} (time.cfl = {}); the run may go unstable",
                case.time.cfl
            )),
        ),
        Some(dt) => (dt, None),
        None => (stable, None),
    }
}

/// Times a run must land on exactly, in increasing order, `end` last.
#[derive(Debug, Clone)]
pub struct Schedule {
    targets: Vec<f64>,
    next: usize,
}

impl Schedule {
    pub fn new(end: f64, interval: f64, extra: &[f64]) -> Self {
        let mut targets: Vec<f64> = extra.iter().copied().filter(|&t| t < end).collect();
        if interval > 0.0 {
            let n = (end / interval).floor() as usize;
            targets.extend((1..=n).map(|k| k as f64 * interval).filter(|&t| t < end));
        }
        targets.push(end);
        targets.sort_by(f64::total_cmp);
        targets.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * end);
        Schedule { targets, next: 0 }
    }

    /// The step to take from `t` with nominal step `dt`, and whether it lands on a target.
    /// A step that would stop just short of a target (by less than 1e-6 dt) is stretched onto it.
    pub fn step_from(&self, t: f64, dt: f64) -> (f64, bool) {
        let target = self.targets[self.next.min(self.targets.len() - 1)];
        let left = target - t;
        if left <= dt * (1.0 + 1e-6) {
            (left.max(0.0), true)
        } else {
            (dt, false)
        }
    }

    /// Marks the current target reached; returns it.
    pub fn advance(&mut self) -> f64 {
        let t = self.targets[self.next];
        self.next += 1;
        t
    }

    /// Marks every target up to and including `t` reached: where a resumed run picks up.
    pub fn skip_to(&mut self, t: f64) {
        while !self.finished() && self.targets[self.next] <= t {
            self.next += 1;
        }
    }

    pub fn finished(&self) -> bool {
        self.next >= self.targets.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_lands_on_every_target() {
        let mut s = Schedule::new(1.0, 0.3, &[0.45]);
        let mut t = 0.0;
        let mut hits = Vec::new();
        let mut steps = 0;
        while !s.finished() {
            let (dt, hit) = s.step_from(t, 0.07);
            t += dt;
            steps += 1;
            if hit {
                let target = s.advance();
                t = target;
                hits.push(target);
            }
        }
        assert_eq!(hits.len(), 5);
        assert!((hits[0] - 0.3).abs() < 1e-15 && (hits[1] - 0.45).abs() < 1e-15);
        assert_eq!(t, 1.0);
        assert!(steps <= 19, "{steps}");
    }

    /// `time.integrator = "auto"` takes the one-pass step where viscosity damps sound (the
    /// channels at Re << 1) and Stormer-Verlet where it does not (water under gravity) or where
    /// the case needs the density at the drifted positions (the cavity's transport velocity).
    #[test]
    fn auto_takes_the_one_pass_step_where_viscosity_damps_sound() {
        use crate::solver::testing::case;
        for (name, step) in [
            ("poiseuille-pysph", FluidStep::KickDriftKick),
            ("couette", FluidStep::KickDriftKick),
            ("poiseuille-3d", FluidStep::KickDriftKick),
            ("dam-break", FluidStep::Verlet),
            ("cavity-100", FluidStep::Verlet),
        ] {
            assert_eq!(fluid_step(&case(name, &[])).unwrap(), step, "{name}");
        }
        // The same channel with sound 1e4 times faster: c0 h / nu = 21, c0^2 dt = 0.052 > 2 nu.
        let fast = case("poiseuille-pysph", &["material.sound_speed=12.5"]);
        assert_eq!(fluid_step(&fast).unwrap(), FluidStep::Verlet);
        let verlet = case("poiseuille-pysph", &["time.integrator=\"verlet\""]);
        assert_eq!(fluid_step(&verlet).unwrap(), FluidStep::Verlet);
    }

    /// An explicit kick-drift-kick that would amplify sound, or that leaves out what the case
    /// uses, is bad input naming why.
    #[test]
    fn an_undamped_or_unsupported_kick_drift_kick_is_refused() {
        use crate::solver::testing::case;
        let kdk = "time.integrator=\"kick-drift-kick\"";
        for (name, sets, why) in [
            (
                "poiseuille-pysph",
                vec![kdk, "material.sound_speed=12.5"],
                "sound waves would grow: c0^2 dt = 5.2",
            ),
            ("dam-break", vec![kdk], "the density diffusion"),
            (
                "cavity-100",
                vec![
                    kdk,
                    "particles.transport_velocity=false",
                    "particles.shifting=2.0",
                ],
                "the disorder remedies",
            ),
            (
                "poiseuille-pysph",
                vec![kdk, "particles.density=\"summation\""],
                "the summed density",
            ),
        ] {
            let err = fluid_step(&case(name, &sets)).unwrap_err();
            assert!(matches!(err, Error::Input(_)), "{name}: {err}");
            let message = err.to_string();
            assert!(
                message.starts_with("time.integrator = \"kick-drift-kick\": ")
                    && message.contains(why),
                "{name}: {message}"
            );
        }
    }

    #[test]
    fn a_resumed_schedule_picks_up_after_the_last_target_reached() {
        let mut s = Schedule::new(1.0, 0.3, &[]);
        s.skip_to(0.3);
        assert!(s.step_from(0.3, 1.0).1, "lands on 0.6");
        s.skip_to(0.95);
        assert_eq!(s.advance(), 1.0);
        assert!(s.finished());
        s.skip_to(2.0);
        assert!(s.finished());
    }
}
