//! The time loop of a whole run and the files it writes: Case -> Simulation -> outputs.

pub mod checkpoint;
pub mod record;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::analytic::{ErrorNorms, ExactSolution};
use crate::base::error::{Error, Result};
use crate::base::progress::{Progress, StepState};
use crate::case::{Case, Override, Physics, Scheme, Solution, TimeMethod};
use crate::integrate::{Schedule, chosen_dt};
use crate::observe;
use crate::output::csv::ProfilePoint;
use crate::output::summary::{ErrorReport, ParticleCounts, ProfileError, Summary};
use crate::output::{create_dir, csv, plot, vtk, write_atomic};
use crate::simulation::{Simulation, unstable_error};
use crate::steady;
use crate::store::particles::Particles;
use checkpoint::Checkpoint;
pub use record::RunRecord;

/// How a run reports and where it writes.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Overrides `output.dir`.
    pub out_dir: Option<PathBuf>,
    /// No progress lines.
    pub quiet: bool,
    /// Checked once per step: once set (by a SIGINT handler), the run writes checkpoint.bin
    /// and stops with `Error::Interrupted`.
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// Runs a case to its end (or steady state) and writes its outputs.
pub fn run(case: &Case, options: &RunOptions) -> Result<Summary> {
    run_from(case, options, None)
}

/// Continues the run checkpointed in `dir` (dir/checkpoint.bin) and writes the usual outputs
/// there. The case is re-validated from the text and overrides the checkpoint holds, with
/// `overrides` on top; they may change `time.end`, `output.*` and `particles.max_lost` only
/// (the last moves only the threshold at which escaped particles fail the run: the steps
/// taken before it are the same under any limit).
pub fn resume(dir: &Path, overrides: &[Override], options: &RunOptions) -> Result<Summary> {
    let checkpoint = Checkpoint::read(dir)?;
    if let Some(o) = overrides.iter().find(|o| {
        o.path != ["time", "end"] && o.path != ["particles", "max_lost"] && o.path[0] != "output"
    }) {
        return Err(Error::input(format!(
            "--set {}: a resumed run may change only time.end, particles.max_lost and output.* keys; anything else would not continue the same run",
            o.path.join(".")
        )));
    }
    let source = &checkpoint.source;
    let all: Vec<Override> = source.overrides.iter().chain(overrides).cloned().collect();
    let case = Case::parse(&source.text, &source.origin, &all)?;
    if checkpoint.state.time > case.time.end {
        return Err(Error::input(format!(
            "the checkpoint in {} is at t = {:e}, past time.end = {:e}",
            dir.display(),
            checkpoint.state.time,
            case.time.end
        )));
    }
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        ..options.clone()
    };
    run_from(&case, &options, Some(checkpoint))
}

fn run_from(case: &Case, options: &RunOptions, resumed: Option<Checkpoint>) -> Result<Summary> {
    // The whole run executes on a worker of rayon's pool: each step's parallel loops then
    // start in place instead of being handed from the main thread to the pool and back, which
    // costs tens of microseconds per loop (measured below in docs/performance.md).
    rayon::scope(|_| match case.dim {
        2 => run_in::<2>(case, options, resumed),
        3 => run_in::<3>(case, options, resumed),
        d => unreachable!("Case admits 2D and 3D only, got {d}"),
    })
}

/// The first multiple of `interval` after `t`.
fn checkpoint_after(t: f64, interval: f64) -> f64 {
    let next = ((t / interval).floor() + 1.0) * interval;
    if next > t { next } else { next + interval }
}

fn run_in<const D: usize>(
    case: &Case,
    options: &RunOptions,
    resumed: Option<Checkpoint>,
) -> Result<Summary> {
    let dir = options
        .out_dir
        .clone()
        .unwrap_or_else(|| case.output.dir.clone());
    create_dir(&dir)?;
    let started = Instant::now();
    let mut sim = Simulation::<D>::new(case)?;
    if let Some(why) = case
        .observers
        .iter()
        .find_map(|o| observe::measure::unmeasurable(&sim, o))
    {
        return Err(crate::base::error::Error::input(why));
    }
    let (dt, warning) = chosen_dt(case);
    for w in warning
        .into_iter()
        .chain(case.warnings())
        .chain(crate::setup::fill::face_warnings(case))
        .chain(sim.warnings())
    {
        eprintln!("{w}");
    }
    let analytic_times = case
        .analytic
        .as_ref()
        .map(|a| a.times.clone())
        .unwrap_or_default();
    let mut schedule = Schedule::new(case.time.end, case.output.interval, &analytic_times);
    let exact = ExactSolution::for_case(case);
    let mut record = match resumed {
        Some(c) => {
            sim.restore(c.state)?;
            schedule.skip_to(sim.time);
            c.record
        }
        None => {
            let mut r = RunRecord {
                observers: vec![observe::Series::default(); case.observers.len()],
                ..RunRecord::default()
            };
            observe::sample(&sim, &mut r.observers, false);
            // A steady solve has one state to write, the solution, at t = 0.
            if case.output.vtk && case.time.method == TimeMethod::Explicit {
                sim.mark_free_surface();
                write_snapshot(&dir, case, &sim.particles, 0.0, &mut r.snapshots)?;
            }
            r
        }
    };
    // Steps taken by this process, for the throughput of a resumed run.
    let first_step = sim.steps;
    // The smallest and largest nominal step of an adaptive run (this process's part).
    let mut steps_taken = (f64::INFINITY, 0.0_f64);
    match case.time.method {
        TimeMethod::Steady => steady::solve(&mut sim)?,
        TimeMethod::Explicit => {
            let every = case.output.checkpoint_interval;
            let mut next_checkpoint = every.map(|i| checkpoint_after(sim.time, i));
            let mut progress = Progress::new(
                case.time.end,
                sim.particles.len(),
                options.quiet,
                first_step,
                sim.time,
            );
            while !(sim.is_steady() || schedule.finished()) {
                let nominal = if case.time.adaptive {
                    sim.adaptive_dt()
                } else {
                    dt
                };
                steps_taken.0 = steps_taken.0.min(nominal);
                steps_taken.1 = steps_taken.1.max(nominal);
                let (step, lands) = schedule.step_from(sim.time, nominal);
                if let Err(bad) = sim.advance(step) {
                    // What the observers saw up to the last good state is kept too.
                    observe::write_csv(&dir, case, &record.observers)?;
                    let saved = dir.join("failed.csv");
                    write_atomic(
                        &saved,
                        csv::particles_csv(&sim.particles, &sim.body_names()).as_bytes(),
                    )?;
                    return Err(unstable_error(&bad, sim.steps + 1, sim.time + step, saved));
                }
                if lands {
                    let target = schedule.advance();
                    sim.time = target;
                    if is_multiple(target, case.output.interval) && case.output.vtk {
                        sim.mark_free_surface();
                        write_snapshot(&dir, case, &sim.particles, target, &mut record.snapshots)?;
                    }
                    if let Some(exact) = &exact
                        && analytic_times
                            .iter()
                            .any(|&t| (t - target).abs() <= 1e-12 * case.time.end)
                    {
                        record.profiles.push(profile(
                            &sim.particles,
                            case,
                            exact,
                            target,
                            &mut record.profile_points,
                        ));
                    }
                }
                observe::sample(&sim, &mut record.observers, false);
                let interrupted = options
                    .interrupt
                    .as_ref()
                    .is_some_and(|flag| flag.load(Ordering::Relaxed));
                if interrupted || next_checkpoint.is_some_and(|t| sim.time >= t) {
                    let checkpoint = Checkpoint {
                        source: case.source.clone(),
                        state: sim.state(),
                        record: record.clone(),
                    }
                    .write(&dir)?;
                    if interrupted {
                        return Err(Error::Interrupted {
                            step: sim.steps,
                            time: sim.time,
                            checkpoint,
                        });
                    }
                    next_checkpoint = every.map(|i| checkpoint_after(sim.time, i));
                }
                progress.step(StepState {
                    step: sim.steps,
                    time: sim.time,
                    dt: step,
                    residual: sim.residual,
                });
            }
            drop(progress);
        }
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    observe::sample(&sim, &mut record.observers, true);
    observe::write_csv(&dir, case, &record.observers)?;

    let volume_check = case
        .analytic
        .as_ref()
        .is_some_and(|a| a.solution == Solution::Volume);
    let coefficients = cylinder_coefficients(case, &record.observers);
    let vortex = vortex_measures(case, &record.observers);
    let convection = convection_measures(case, &record.observers);
    let oscillation = case
        .analytic
        .as_ref()
        .and_then(|a| a.plate.as_ref())
        .map(|plate| {
            let tip = added_series(case, &record.observers, crate::oscillating_plate::OBSERVER);
            (plate, plate.oscillation(tip))
        });
    let beam = case.analytic.as_ref().and_then(|a| a.beam).map(|beam| {
        let tip = added_series(case, &record.observers, crate::turek_hron::OBSERVER);
        (beam, beam.motion(tip))
    });
    let float = case
        .analytic
        .as_ref()
        .and_then(|a| a.float.as_ref())
        .map(|float| {
            let motion = added_series(case, &record.observers, crate::archimedes::OBSERVER);
            let level = added_series(case, &record.observers, crate::archimedes::LEVEL_OBSERVER);
            let from = case.analytic.as_ref().expect("matched").average_from;
            (float, float.floating(motion, level, from))
        });
    let deflection = case
        .analytic
        .as_ref()
        .and_then(|a| a.clamped.as_ref())
        .map(|plate| {
            let mid = added_series(case, &record.observers, crate::clamped_plate::OBSERVER);
            let from = case.analytic.as_ref().expect("matched").average_from;
            (plate, plate.deflection(mid, from))
        });
    let error = if volume_check {
        Some(volume_error(&sim.particles, case))
    } else if let Some((cylinder, c)) = &coefficients {
        Some(cylinder.error(c))
    } else if let Some(m) = &vortex {
        Some(crate::taylor_green::Vortex::error(m))
    } else if let Some((cavity, c)) = &convection {
        Some(cavity.error(c))
    } else if let Some((plate, o)) = &oscillation {
        Some(plate.error(o.as_ref()))
    } else if let Some((beam, m)) = &beam {
        Some(beam.error(m.as_ref()))
    } else if let Some((float, f)) = &float {
        Some(float.error(f.as_ref()))
    } else if let Some((plate, d)) = &deflection {
        Some(plate.error(d.as_ref()))
    } else {
        ghia_error(case, &record.observers)
    };
    let error = error.or_else(|| {
        exact.as_ref().map(|exact| {
            if case.physics == Physics::Fluid && !record.profiles.iter().any(|p| p.time == sim.time)
            {
                profile(
                    &sim.particles,
                    case,
                    exact,
                    sim.time,
                    &mut record.profile_points,
                );
            }
            final_errors(&sim.particles, case, exact, sim.time)
        })
    });
    sim.mark_free_surface();
    write_atomic(
        &dir.join("final.csv"),
        csv::particles_csv(&sim.particles, &sim.body_names()).as_bytes(),
    )?;
    let snapshots = &mut record.snapshots;
    if case.output.vtk {
        if snapshots.last().is_none_or(|s| s.0 != sim.time) {
            write_snapshot(&dir, case, &sim.particles, sim.time, snapshots)?;
        }
        write_atomic(
            &dir.join(format!("{}.pvd", case.name)),
            vtk::collection_pvd(snapshots).as_bytes(),
        )?;
    }
    if case.physics == Physics::Fluid && exact.is_some() {
        write_atomic(
            &dir.join("profile.csv"),
            csv::profile_csv(&record.profile_points).as_bytes(),
        )?;
    }
    if case.output.plots {
        plot::run_plots(
            &dir,
            case,
            &sim.particles,
            exact.as_ref(),
            sim.time,
            &record.profile_points,
        )?;
        crate::output::animation::draw_animation(&dir, case, &record.snapshots)?;
        observe::draw(&dir, case, &record.observers)?;
    }
    let particles = &sim.particles;
    let total = particles.len();
    // Material: fluid and solid bodies, solids in a flow among the wall section included.
    let material = (0..total)
        .filter(|&i| particles.kind[i] != crate::store::particles::Kind::Boundary)
        .count();
    let summary = Summary {
        name: case.name.clone(),
        physics: case.physics.name().to_string(),
        dimension: D,
        particles: ParticleCounts {
            total,
            material,
            boundary: total - material,
            lost: sim.lost.len(),
            removed: sim.removed() as usize,
        },
        steps: sim.steps,
        time: sim.time,
        wall_seconds,
        particle_steps_per_second: total as f64 * (sim.steps - first_step) as f64 / wall_seconds,
        // A steady solve that returns has converged (it fails otherwise).
        steady: case.time.method == TimeMethod::Steady || sim.is_steady(),
        residual: sim.residual.is_finite().then_some(sim.residual),
        error,
        kernel: case.kernel.name().to_string(),
        scheme: case.scheme.name().to_string(),
        h: case.h,
        dt,
        dt_range: (case.time.adaptive && steps_taken.1 > 0.0)
            .then_some([steps_taken.0, steps_taken.1]),
        scheme_fallbacks: (case.scheme == Scheme::Fpm).then_some(sim.scheme_fallbacks),
        max_density_deviation: (case.physics == Physics::Fluid)
            .then_some(sim.max_density_deviation),
        observers: observe::summaries(case, &record.observers),
        coefficients: coefficients.map(|(_, c)| c),
        convection: convection.map(|(_, c)| c),
        oscillation: oscillation.and_then(|(_, o)| o),
        beam: beam.and_then(|(_, m)| m),
        float: float.and_then(|(_, f)| f),
        deflection: deflection.and_then(|(_, d)| d),
        structure: (sim.structure_substeps > 0).then(|| crate::output::summary::StructureCost {
            substeps: sim.structure_substeps,
            substeps_per_step: (sim.structure_substeps as f64
                / (sim.steps - first_step).max(1) as f64)
                .round() as u64,
            time_share: sim.structure_seconds / wall_seconds,
        }),
        taylor_green: vortex,
        profiles: record.profiles,
    };
    let json = serde_json::to_string_pretty(&summary).expect("summaries serialise");
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

fn is_multiple(t: f64, interval: f64) -> bool {
    interval > 0.0 && ((t / interval) - (t / interval).round()).abs() < 1e-9
}

fn write_snapshot<const D: usize>(
    dir: &Path,
    case: &Case,
    particles: &Particles<D>,
    time: f64,
    snapshots: &mut Vec<(f64, String)>,
) -> Result<()> {
    let file = format!("{}_{:06}.vtu", case.name, snapshots.len());
    write_atomic(&dir.join(&file), &vtk::particles_vtu(particles))?;
    snapshots.push((time, file));
    Ok(())
}

/// The compared field of material particle i (`ExactSolution::compared`), and the exact
/// value, both from the solution's baseline.
fn compared_pair<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    i: usize,
    t: f64,
) -> (f64, f64) {
    let xl = case.local(&p.x[i]);
    let base = exact.baseline();
    (
        exact.compared(&xl, &p.v[i], p.temperature[i]) - base,
        exact.value(&xl, t) - base,
    )
}

/// Appends the (y, u, u_exact) points of every fluid particle at time t; returns the norms.
fn profile<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
    out: &mut Vec<ProfilePoint>,
) -> ProfileError {
    let mut pairs = Vec::with_capacity(p.n_material);
    for &i in &p.index_of_id()[..p.n_material] {
        let (u, ue) = compared_pair(p, case, exact, i, t);
        out.push(ProfilePoint {
            time: t,
            y: p.x[i][1],
            u_sph: u,
            u_exact: ue,
        });
        pairs.push((u, ue));
    }
    let e = ErrorNorms::from_pairs(pairs);
    ProfileError {
        time: t,
        l2_relative: e.l2_relative,
        max_relative: e.max_relative,
    }
}

/// `volume`: |V_filled / V - 1| of the first material body, V_filled = its particles x dx^D,
/// as both norms.
fn volume_error<const D: usize>(p: &Particles<D>, case: &Case) -> ErrorReport {
    let (b, body) = case
        .bodies
        .iter()
        .enumerate()
        .find(|(_, b)| b.kind.is_material())
        .expect("checked by Case: volume needs a material body");
    let exact = body
        .shape
        .volume()
        .expect("checked by Case: a shape with a volume");
    let count = p.body[..p.n_material]
        .iter()
        .filter(|&&k| k as usize == b)
        .count();
    let relative = (count as f64 * case.dx.powi(D as i32) / exact - 1.0).abs();
    ErrorReport::norms("volume", relative, relative)
}

/// `ghia`: the time-mean centreline profiles against Ghia's table (src/ghia.rs).
fn ghia_error(case: &Case, series: &[observe::Series]) -> Option<ErrorReport> {
    let a = case.analytic.as_ref()?;
    let cavity = a.cavity?;
    let [u, v] = crate::ghia::OBSERVERS;
    let of = |name| added_series(case, series, name);
    Some(cavity.error([of(u), of(v)], a.average_from))
}

/// `schaefer-turek`: the cylinder's force coefficients from its observer (src/cylinder.rs).
fn cylinder_coefficients(
    case: &Case,
    series: &[observe::Series],
) -> Option<(crate::cylinder::Cylinder, crate::cylinder::Coefficients)> {
    let a = case.analytic.as_ref()?;
    let cylinder = a.cylinder?;
    let force = added_series(case, series, crate::cylinder::OBSERVER);
    Some((cylinder, cylinder.coefficients(force, a.average_from)))
}

/// `de-vahl-davis`: the heated cavity's time means from its observers (src/de_vahl_davis.rs).
fn convection_measures(
    case: &Case,
    series: &[observe::Series],
) -> Option<(
    crate::de_vahl_davis::HeatedCavity,
    crate::de_vahl_davis::Convection,
)> {
    let a = case.analytic.as_ref()?;
    let cavity = a.heated_cavity?;
    let [nu, u, v] = crate::de_vahl_davis::OBSERVERS.map(|name| added_series(case, series, name));
    Some((cavity, cavity.convection([nu, u, v], a.average_from)))
}

/// The series of observer `name`, one that the case's solution added (`Case` checks that).
/// `taylor-green`: the vortex's measures from its observer (src/taylor_green.rs).
fn vortex_measures(
    case: &Case,
    series: &[observe::Series],
) -> Option<crate::taylor_green::Measures> {
    let vortex = case.analytic.as_ref()?.vortex?;
    let rows = added_series(case, series, crate::taylor_green::OBSERVER);
    Some(vortex.measures(rows))
}

fn added_series<'a>(case: &Case, series: &'a [observe::Series], name: &str) -> &'a observe::Series {
    let i = case.observers.iter().position(|o| o.name == name);
    &series[i.expect("a solution's observers are added by Case")]
}

fn final_errors<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
) -> ErrorReport {
    let analytic = case
        .analytic
        .as_ref()
        .expect("an exact solution comes from [analytic]");
    let values: Vec<([f64; D], f64, f64)> = material_in_id_order(p)
        .map(|i| {
            let (u, ue) = compared_pair(p, case, exact, i, t);
            (case.local(&p.x[i]), u, ue)
        })
        .collect();
    let all = ErrorNorms::from_pairs(values.iter().map(|v| (v.1, v.2)));
    let away = (analytic.solution == Solution::Plate).then(|| {
        let a = case.domain.extent(0);
        let radius = analytic.corner_radius * a;
        ErrorNorms::from_pairs(
            values
                .iter()
                .filter(|(x, _, _)| {
                    let to_left = (x[0] * x[0] + x[1] * x[1]).sqrt();
                    let to_right = ((a - x[0]).powi(2) + x[1] * x[1]).sqrt();
                    to_left.min(to_right) > radius
                })
                .map(|v| (v.1, v.2)),
        )
    });
    let interface = interface_error(p, case, exact, t);
    ErrorReport {
        solution: analytic.solution.name().to_string(),
        l2_relative: all.l2_relative,
        max_relative: all.max_relative,
        l2_relative_away_from_corners: away.map(|e| e.l2_relative),
        max_relative_away_from_corners: away.map(|e| e.max_relative),
        interface_relative: interface,
    }
}

/// The material particles (fluid and solid: in a flow the solids' lie among the walls), in id
/// order.
fn material_in_id_order<const D: usize>(p: &Particles<D>) -> impl Iterator<Item = usize> + '_ {
    p.index_of_id()
        .into_iter()
        .filter(|&i| p.kind[i] != crate::store::particles::Kind::Boundary)
}

/// `slabs`, `contact`: the temperature where two materials meet, from the material particles
/// within dx of the plane on each side (the first layer, dx/2 from it on the lattice): their
/// means T_l and T_r balanced as the series flux through the two half-layers balances them,
/// (k_l T_l + k_r T_r) / (k_l + k_r); the largest error over the interfaces, relative to the
/// temperature range (T - T_min at its largest). None without interfaces.
fn interface_error<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
) -> Option<f64> {
    let interfaces = exact.interfaces(t);
    if interfaces.is_empty() {
        return None;
    }
    let base = exact.baseline();
    let range = material_in_id_order(p)
        .map(|i| (exact.value(&case.local(&p.x[i]), t) - base).abs())
        .fold(0.0, f64::max);
    let error = |at: &crate::analytic::Interface| {
        let (mut left, mut right) = ((0.0, 0usize), (0.0, 0usize));
        for i in material_in_id_order(p) {
            let s = case.local(&p.x[i])[0] - at.at;
            if s.abs() < case.dx {
                let side = if s < 0.0 { &mut left } else { &mut right };
                side.0 += p.temperature[i];
                side.1 += 1;
            }
        }
        let (t_l, t_r) = (left.0 / left.1 as f64, right.0 / right.1 as f64);
        let measured = (at.k_left * t_l + at.k_right * t_r) / (at.k_left + at.k_right);
        (measured - at.temperature).abs() / range
    };
    Some(interfaces.iter().map(error).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_next_checkpoint_is_the_next_multiple_of_the_interval() {
        assert_eq!(checkpoint_after(0.0, 0.02), 0.02);
        assert_eq!(checkpoint_after(0.0201, 0.02), 0.04);
        // 0.06 / 0.02 = 2.9999999999999996: still the multiple after 0.06.
        assert!(checkpoint_after(0.06, 0.02) > 0.06);
        assert!(checkpoint_after(0.06, 0.02) < 0.0801);
    }
}
