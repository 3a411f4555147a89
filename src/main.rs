//! The `sph` command line: parse arguments, call the library, map errors to exit codes
//! (0 done, 1 the run failed, 2 bad input).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use sph::app::budget;
use sph::case::{DEFAULT_MAX_PARTICLES, Override, Physics, TimeMethod};
use sph::output::summary::Summary;
use sph::{Case, Error, RunOptions};

/// Counts heap bytes, so that `sph bench` can report the peak memory per particle.
#[global_allocator]
static ALLOCATOR: sph::base::memory::PeakTracker = sph::base::memory::PeakTracker;

#[derive(Parser)]
#[command(
    name = "sph",
    version,
    about = "Smoothed Particle Hydrodynamics: heat conduction and viscous flow"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file and write final.csv, summary.json and VTK snapshots.
    Run {
        case: PathBuf,
        /// Output folder (default: output.dir, or out/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a case key: --set particles.dx=0.0125 (a TOML value; bare words are strings).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Refuse a case that would create more particles than this.
        #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_PARTICLES)]
        max_particles: usize,
    },

    /// Continue the run checkpointed in DIR (DIR/checkpoint.bin, written every
    /// output.checkpoint_interval and on Ctrl-C) and write the usual outputs there.
    Resume {
        dir: PathBuf,
        /// Change time.end or an output.* key: --set time.end=2.0 (other keys are refused).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Parse and validate a case; print particle count, h, dt, the step and run time estimates.
    Check {
        case: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Refuse a case that would create more particles than this.
        #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_PARTICLES)]
        max_particles: usize,
    },
    /// Write NAME.toml, a commented starter case with every key; never overwrites.
    New {
        name: String,
        #[arg(long, default_value = "heat", value_parser = ["heat", "fluid"])]
        physics: String,
    },
    /// Run the bundled validation cases and print their errors; exit 1 if any exceeds its tolerance.
    Validate {
        /// Twice the particle spacing, tolerances 4x (second order).
        #[arg(long)]
        quick: bool,
        /// Output folder for the runs.
        #[arg(long, default_value = "out/validate")]
        out: PathBuf,
        /// Run each case at 2 dx and dx (heat also dx / 2), draw convergence.png, print the orders.
        #[arg(long, conflicts_with = "quick")]
        convergence: bool,
        /// Validation cases to run (default: all).
        names: Vec<String>,
    },
    /// Measure throughput (particle-steps per second) of heat and fluid, 2D 1e3-1e6 and 3D 1e5.
    Bench {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Only the small sizes (1e3, 1e4 and a 3D 8e3).
        #[arg(long)]
        quick: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Particle-steps per benchmark (sets the step count).
        #[arg(long, default_value_t = 2e7)]
        particle_steps: f64,
        /// Runs of each benchmark, in rounds over all of them; the median run is reported.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: u32,
        /// Benchmarks whose name contains this (default: all).
        filter: Option<String>,
    },
    /// List the bundled cases.
    Cases,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn overrides(set: &[String]) -> sph::Result<Vec<Override>> {
    set.iter().map(|s| Override::parse(s)).collect()
}

fn execute(command: Command) -> sph::Result<ExitCode> {
    match command {
        Command::Run {
            case,
            out,
            set,
            threads,
            quiet,
            max_particles,
        } => {
            let case = Case::load(&case, &overrides(&set)?)?;
            case.check_particle_limit(max_particles)?;
            use_threads(threads)?;
            let options = RunOptions {
                out_dir: out,
                quiet,
                interrupt: stop_on_ctrl_c(),
            };
            print_summary(&sph::run(&case, &options)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Resume {
            dir,
            set,
            threads,
            quiet,
        } => {
            let overrides = overrides(&set)?;
            use_threads(threads)?;
            let options = RunOptions {
                out_dir: None,
                quiet,
                interrupt: stop_on_ctrl_c(),
            };
            print_summary(&sph::resume(&dir, &overrides, &options)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Check {
            case,
            set,
            max_particles,
        } => {
            let case = Case::load(&case, &overrides(&set)?)?;
            case.check_particle_limit(max_particles)?;
            let (dt, warning) = sph::solver::integrate::chosen_dt(&case);
            for w in warning
                .into_iter()
                .chain(case.warnings())
                .chain(sph::setup::fill::face_warnings(&case))
            {
                eprintln!("{w}");
            }
            let steps = (case.time.end / dt).ceil();
            let step = (case.physics == sph::case::Physics::Fluid)
                .then(|| sph::solver::integrate::fluid_step(&case))
                .transpose()?;
            // Bodies are filled to be counted: their geometry errors show here too.
            let (total, material) = if case.bodies.is_empty() {
                (
                    sph::setup::lattice::estimated_particles(&case),
                    sph::setup::lattice::material_particle_estimate(&case),
                )
            } else {
                sph::setup::fill::count(&case)?
            };
            println!(
                "{}: {}D {}, about {} particles ({} material), dx = {:e}, h = {:e}, dt = {:.4e}, up to {} steps to t = {:e}",
                case.name,
                case.dim,
                case.physics.name(),
                total,
                material,
                case.dx,
                case.h,
                dt,
                steps,
                case.time.end
            );
            if case.time.method == TimeMethod::Steady {
                println!(
                    "time.method = \"steady\": one sparse linear solve replaces the steps (under a second of CPU for 40 000 particles)"
                );
                return Ok(ExitCode::SUCCESS);
            }
            if let Some(step) = step {
                println!("step: {} (time.integrator)", step.name());
            }
            let seconds = duration(budget::estimated_seconds(&case, steps));
            let bound = if case.time.steady_tolerance.is_some() {
                format!("at most {seconds}; it stops earlier once steady")
            } else {
                format!("about {seconds}")
            };
            println!(
                "estimated run time: {bound} (an estimate, assuming {:.0e} particle-steps/s)",
                budget::assumed_throughput(&case)
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate {
            convergence: true,
            out,
            names,
            ..
        } => {
            let study = sph::validation::convergence::study(&names, &out)?;
            print!("{}", sph::validation::convergence::table(&study));
            println!("wrote {}", out.join("convergence.png").display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate {
            quick, out, names, ..
        } => {
            let rows = sph::validation::validate::validate(&names, quick, &out, true)?;
            print!("{}", sph::validation::validate::table(&rows));
            Ok(if rows.iter().all(|r| r.passed()) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Bench {
            json,
            quick,
            threads,
            particle_steps,
            repeat,
            filter,
        } => {
            use_threads(threads)?;
            let chosen: Vec<_> = sph::app::bench::benches(quick)
                .into_iter()
                .filter(|b| filter.as_ref().is_none_or(|f| b.name.contains(f.as_str())))
                .collect();
            // Round by round, so that a slow spell of a shared machine spreads over all.
            let mut runs: Vec<Vec<sph::app::bench::BenchResult>> = vec![Vec::new(); chosen.len()];
            for _ in 0..repeat {
                for (b, runs) in chosen.iter().zip(&mut runs) {
                    let r = sph::app::bench::run_bench(b, particle_steps)?;
                    if !json {
                        eprintln!(
                            "{}: {:.3e} particle-steps/s",
                            r.name, r.particle_steps_per_second
                        );
                    }
                    runs.push(r);
                }
            }
            let results: Vec<_> = runs.into_iter().map(sph::app::bench::median).collect();
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&results).expect("results serialise")
                );
            } else {
                print!("{}", sph::app::bench::table(&results));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::New { name, physics } => {
            let physics = match physics.as_str() {
                "fluid" => Physics::Fluid,
                _ => Physics::Heat,
            };
            let stem = name.strip_suffix(".toml").unwrap_or(&name);
            let path = PathBuf::from(format!("{stem}.toml"));
            let case_name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            sph::app::starter::write_starter(&path, &case_name, physics)?;
            println!(
                "wrote {}: check it with `sph check {0}`, run it with `sph run {0}`",
                path.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Cases => {
            for b in sph::base::bundled::CASES {
                println!("cases/{}.toml  {}", b.name, b.description());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Seconds as a person reads them.
fn duration(seconds: f64) -> String {
    if seconds < 10.0 {
        format!("{seconds:.1} s")
    } else if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

/// Sets the rayon pool size for the whole process.
fn use_threads(threads: Option<usize>) -> sph::Result<()> {
    let Some(n) = threads else {
        return Ok(());
    };
    if n == 0 {
        return Err(Error::input("--threads 0: expected at least 1 thread"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| Error::input(format!("--threads {n}: {e}")))
}

/// A flag that Ctrl-C (SIGINT) sets: the run checks it once per step, writes checkpoint.bin
/// and exits 130. A second Ctrl-C exits 130 at once, without a checkpoint. If the handler
/// cannot be installed, Ctrl-C simply ends the process.
fn stop_on_ctrl_c() -> Option<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let set = Arc::clone(&flag);
    let handler = move || {
        if set.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
    };
    match ctrlc::set_handler(handler) {
        Ok(()) => Some(flag),
        Err(e) => {
            eprintln!("warning: Ctrl-C will not write a checkpoint: {e}");
            None
        }
    }
}

/// The report of a finished run, with its errors against the exact solution.
fn print_summary(s: &Summary) {
    let mut line = format!(
        "{}: {} particles, {} steps to t = {:.4e} in {:.2} s ({:.3e} particle-steps/s)",
        s.name, s.particles.total, s.steps, s.time, s.wall_seconds, s.particle_steps_per_second
    );
    if s.steady {
        line += &format!(", steady (residual {:.2e})", s.residual.unwrap_or(0.0));
    }
    if let Some(e) = &s.error {
        line += &format!(
            "\n  error vs {}: L2 {:.4e}, max {:.4e}",
            e.solution, e.l2_relative, e.max_relative
        );
        if let (Some(l2), Some(max)) = (
            e.l2_relative_away_from_corners,
            e.max_relative_away_from_corners,
        ) {
            line += &format!(" (away from the corners: L2 {l2:.4e}, max {max:.4e})");
        }
    }
    if let Some(c) = s.figure::<sph::validation::cylinder::Coefficients>("coefficients") {
        line += &format!("\n  Cd {:.4}", c.drag);
        if let Some(sem) = c.drag_sem {
            line += &format!(" (standard error {sem:.3})");
        }
        line += &format!(", Cl {:.4}", c.lift);
        if let (Some(st), Some(cd_max)) = (c.strouhal, c.drag_max) {
            line += &format!(", St {st:.4}, Cd_max {cd_max:.4}");
        }
    }
    println!("{line}");
}
