//! The time loop of a whole run and the files it writes: Case -> Simulation -> outputs.

pub mod checkpoint;
pub mod evaluation;
pub mod record;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::base::error::{Error, Result};
use crate::base::progress::{Progress, StepState};
use crate::case::{Case, Override, Physics, Scheme, TimeMethod};
use crate::observe;
use crate::output::summary::{ParticleCounts, Summary};
use crate::output::{create_dir, csv, plot, vtk, write_atomic};
use crate::solver::Simulation;
use crate::solver::health::unstable_error;
use crate::solver::integrate::{Schedule, chosen_dt};
use crate::solver::steady;
use crate::store::particles::Particles;
use checkpoint::Checkpoint;
pub use evaluation::{Evaluation, Evaluations, Finish, Report};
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

/// Runs a case to its end (or steady state) and writes its outputs; `evaluation` is the
/// case's benchmark, if any (`sph::run` attaches it from src/validation/).
pub fn run_with(
    case: &Case,
    options: &RunOptions,
    resumed: Option<Checkpoint>,
    evaluation: Option<&dyn Evaluations>,
) -> Result<Summary> {
    // The whole run executes on a worker of rayon's pool: each step's parallel loops then
    // start in place instead of being handed from the main thread to the pool and back, which
    // costs tens of microseconds per loop (measured below in docs/performance.md).
    rayon::scope(|_| match case.dim {
        2 => run_in::<2>(
            case,
            options,
            resumed,
            evaluation.map(|e| e as &dyn Evaluation<2>),
        ),
        3 => run_in::<3>(
            case,
            options,
            resumed,
            evaluation.map(|e| e as &dyn Evaluation<3>),
        ),
        d => unreachable!("Case admits 2D and 3D only, got {d}"),
    })
}

/// The run checkpointed in `dir` (dir/checkpoint.bin), to continue with `run_with`: its
/// case, re-validated from the text and overrides the checkpoint holds with `overrides` on
/// top, the checkpoint, and `options` writing into `dir`. The overrides may change
/// `time.end`, `output.*` and `particles.max_lost` only (the last moves only the threshold at
/// which escaped particles fail the run: the steps taken before it are the same under any
/// limit).
pub fn resumed(
    dir: &Path,
    overrides: &[Override],
    options: &RunOptions,
) -> Result<(Case, Checkpoint, RunOptions)> {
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
    let case = Case::read(&source.text, &source.origin, &all)?;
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
    Ok((case, checkpoint, options))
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
    evaluation: Option<&dyn Evaluation<D>>,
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
    let sample_times = evaluation.map(|e| e.times()).unwrap_or_default();
    let mut schedule = Schedule::new(case.time.end, case.output.interval, &sample_times);
    let mut record = first_record(case, &mut sim, &dir, resumed, &mut schedule)?;
    // Steps taken by this process, for the throughput of a resumed run.
    let first_step = sim.steps;
    let steps_taken = match case.time.method {
        TimeMethod::Steady => {
            steady::solve(&mut sim)?;
            None
        }
        TimeMethod::Explicit => {
            let marched = March {
                case,
                options,
                dir: &dir,
                evaluation,
                sample_times: &sample_times,
                dt,
            };
            Some(marched.run(&mut sim, &mut schedule, &mut record)?)
        }
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    observe::sample(&sim, &mut record.observers, true);
    observe::write_csv(&dir, case, &record.observers)?;

    let report = match evaluation {
        Some(evaluation) => {
            let end = Finish {
                case,
                particles: &sim.particles,
                time: sim.time,
                dir: &dir,
            };
            evaluation.finish(&end, &mut record)?
        }
        None => Report::default(),
    };
    write_outputs(case, &mut sim, &dir, &record)?;
    let summary = summarise(
        case,
        &sim,
        record,
        report,
        Timing {
            wall_seconds,
            first_step,
            dt,
            steps_taken,
        },
    );
    let json = serde_json::to_string_pretty(&summary).expect("summaries serialise");
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

/// The record a run starts from: the checkpoint's, or a new one with the first samples and
/// (explicit runs) the first snapshot.
fn first_record<const D: usize>(
    case: &Case,
    sim: &mut Simulation<D>,
    dir: &Path,
    resumed: Option<Checkpoint>,
    schedule: &mut Schedule,
) -> Result<RunRecord> {
    Ok(match resumed {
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
            observe::sample(sim, &mut r.observers, false);
            // A steady solve has one state to write, the solution, at t = 0.
            if case.output.vtk && case.time.method == TimeMethod::Explicit {
                sim.mark_free_surface();
                write_snapshot(dir, case, &sim.particles, 0.0, &mut r.snapshots)?;
            }
            r
        }
    })
}

/// The explicit march of a run, from the state in `sim` to the schedule's end.
struct March<'a, const D: usize> {
    case: &'a Case,
    options: &'a RunOptions,
    dir: &'a Path,
    evaluation: Option<&'a dyn Evaluation<D>>,
    sample_times: &'a [f64],
    /// The fixed step (adaptive runs find theirs every step).
    dt: f64,
}

impl<const D: usize> March<'_, D> {
    /// Steps to the end, landing on the output, sample and checkpoint times; returns the
    /// smallest and largest nominal step taken by this process.
    fn run(
        &self,
        sim: &mut Simulation<D>,
        schedule: &mut Schedule,
        record: &mut RunRecord,
    ) -> Result<(f64, f64)> {
        let mut steps_taken = (f64::INFINITY, 0.0_f64);
        let every = self.case.output.checkpoint_interval;
        let mut next_checkpoint = every.map(|i| checkpoint_after(sim.time, i));
        let mut progress = Progress::new(
            self.case.time.end,
            sim.particles.len(),
            self.options.quiet,
            sim.steps,
            sim.time,
        );
        while !(sim.is_steady() || schedule.finished()) {
            let nominal = if self.case.time.adaptive {
                sim.adaptive_dt()
            } else {
                self.dt
            };
            steps_taken.0 = steps_taken.0.min(nominal);
            steps_taken.1 = steps_taken.1.max(nominal);
            let (step, lands) = schedule.step_from(sim.time, nominal);
            if let Err(bad) = sim.advance(step) {
                // What the observers saw up to the last good state is kept too.
                observe::write_csv(self.dir, self.case, &record.observers)?;
                let saved = self.dir.join("failed.csv");
                write_atomic(
                    &saved,
                    csv::particles_csv(&sim.particles, &sim.body_names()).as_bytes(),
                )?;
                return Err(unstable_error(&bad, sim.steps + 1, sim.time + step, saved));
            }
            if lands {
                let target = schedule.advance();
                sim.time = target;
                if is_multiple(target, self.case.output.interval) && self.case.output.vtk {
                    sim.mark_free_surface();
                    write_snapshot(
                        self.dir,
                        self.case,
                        &sim.particles,
                        target,
                        &mut record.snapshots,
                    )?;
                }
                if let Some(evaluation) = self.evaluation
                    && self
                        .sample_times
                        .iter()
                        .any(|&t| (t - target).abs() <= 1e-12 * self.case.time.end)
                {
                    evaluation.sample(self.case, &sim.particles, target, record);
                }
            }
            observe::sample(sim, &mut record.observers, false);
            let interrupted = self
                .options
                .interrupt
                .as_ref()
                .is_some_and(|flag| flag.load(Ordering::Relaxed));
            if interrupted || next_checkpoint.is_some_and(|t| sim.time >= t) {
                let checkpoint = Checkpoint {
                    source: self.case.source.clone(),
                    state: sim.state(),
                    record: record.clone(),
                }
                .write(self.dir)?;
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
        Ok(steps_taken)
    }
}

/// The files of the end state: final.csv, the last snapshot and the series, the pictures.
fn write_outputs<const D: usize>(
    case: &Case,
    sim: &mut Simulation<D>,
    dir: &Path,
    record: &RunRecord,
) -> Result<()> {
    sim.mark_free_surface();
    write_atomic(
        &dir.join("final.csv"),
        csv::particles_csv(&sim.particles, &sim.body_names()).as_bytes(),
    )?;
    let mut snapshots = record.snapshots.clone();
    if case.output.vtk {
        if snapshots.last().is_none_or(|s| s.0 != sim.time) {
            write_snapshot(dir, case, &sim.particles, sim.time, &mut snapshots)?;
        }
        write_atomic(
            &dir.join(format!("{}.pvd", case.name)),
            vtk::collection_pvd(&snapshots).as_bytes(),
        )?;
    }
    if case.output.plots {
        plot::run_plots(dir, case, &sim.particles)?;
        crate::output::animation::draw_animation(dir, case, &snapshots)?;
        observe::draw(dir, case, &record.observers)?;
    }
    Ok(())
}

/// What a run's summary needs of its clock and steps.
struct Timing {
    wall_seconds: f64,
    /// The step the run (a resumed one) started from.
    first_step: u64,
    /// The first step.
    dt: f64,
    /// The smallest and largest nominal step of an explicit run.
    steps_taken: Option<(f64, f64)>,
}

/// summary.json's contents.
fn summarise<const D: usize>(
    case: &Case,
    sim: &Simulation<D>,
    record: RunRecord,
    report: Report,
    timing: Timing,
) -> Summary {
    let Timing {
        wall_seconds,
        first_step,
        dt,
        steps_taken,
    } = timing;
    let particles = &sim.particles;
    let total = particles.len();
    // Material: fluid and solid bodies, solids in a flow among the wall section included.
    let material = (0..total)
        .filter(|&i| particles.kind[i] != crate::store::particles::Kind::Boundary)
        .count();
    Summary {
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
        error: report.error,
        kernel: case.kernel.name().to_string(),
        scheme: case.scheme.name().to_string(),
        h: case.h,
        dt,
        dt_range: steps_taken
            .filter(|&(_, largest)| case.time.adaptive && largest > 0.0)
            .map(|(smallest, largest)| [smallest, largest]),
        integrator: sim.fluid().map(|f| f.fluid_step.name().to_string()),
        scheme_fallbacks: (case.scheme == Scheme::Fpm).then_some(sim.scheme_fallbacks),
        max_density_deviation: (case.physics == Physics::Fluid)
            .then_some(sim.max_density_deviation),
        observers: observe::summaries(case, &record.observers),
        figures: report.figures,
        structure: {
            let (substeps, seconds) = sim.elastic_substeps();
            (substeps > 0).then(|| crate::output::summary::StructureCost {
                substeps,
                substeps_per_step: (substeps as f64 / (sim.steps - first_step).max(1) as f64)
                    .round() as u64,
                time_share: seconds / wall_seconds,
            })
        },
        profiles: record.profiles,
    }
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
