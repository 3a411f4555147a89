//! `sph bench`: throughput of the solver in particle-steps per second, for heat and fluid, 2D
//! at 1e3 to 1e6 particles and 3D at 1e5, and an elastic plate, with the share of time in neighbour search and the
//! memory per particle. The cases are the bundled ones resized by `--set` overrides, so what
//! is measured is exactly what `sph run` executes.

use std::time::Instant;

use serde::Serialize;

use crate::base::bundled::Bundled;
use crate::base::error::{Error, Result};
use crate::base::memory;
use crate::case::{Case, Override};
use crate::solver::Simulation;
use crate::solver::integrate::chosen_dt;

/// One benchmark: a bundled case resized to about `particles` particles.
#[derive(Debug, Clone)]
pub struct Bench {
    pub name: String,
    pub case: &'static str,
    pub dim: usize,
    pub overrides: Vec<String>,
}

/// The benchmark set. Heat uses the heat-source case on the unit square (material n x n);
/// fluid 2D the PySPH Poiseuille channel (walls 1 apart, periodic length 1, n x n fluid, five
/// wall layers, cspm); fluid 3D the 3D channel with n^3 fluid particles.
pub fn benches(quick: bool) -> Vec<Bench> {
    let mut out = Vec::new();
    let sizes: &[usize] = if quick {
        &[32, 100]
    } else {
        &[32, 100, 316, 1000]
    };
    for &n in sizes {
        let dx = 1.0 / n as f64;
        out.push(Bench {
            name: format!("heat-2d-{}", label(n * n)),
            case: "heat-source",
            dim: 2,
            overrides: vec![format!("particles.dx={dx:?}")],
        });
        out.push(Bench {
            name: format!("fluid-2d-{}", label(n * n)),
            case: "poiseuille-pysph",
            dim: 2,
            overrides: vec![
                format!("particles.dx={dx:?}"),
                "domain.max=[1.0, 1.0]".into(),
            ],
        });
    }
    let n3 = if quick { 20 } else { 46 };
    let dx3 = 1e-3 / n3 as f64;
    out.push(Bench {
        name: format!("fluid-3d-{}", label(n3 * n3 * n3)),
        case: "poiseuille-3d",
        dim: 3,
        overrides: vec![
            format!("particles.dx={dx3:?}"),
            "domain.max=[1e-3, 1e-3, 1e-3]".into(),
        ],
    });
    // An enclosed flow, 1e4 fluid particles: the lid-driven cavity at Re = 100 without a
    // disorder remedy, with shifting and with the transport velocity (its default), for the
    // cost of each remedy's step against the plain one.
    let n = if quick { 32 } else { 100 };
    for (remedy, set) in [
        ("plain", "particles.transport_velocity=false"),
        ("shifting", "particles.shifting=2.0"),
        ("transport-velocity", "particles.transport_velocity=true"),
    ] {
        out.push(Bench {
            name: format!("cavity-{remedy}-{}", label(n * n)),
            case: "cavity-100",
            dim: 2,
            overrides: vec![format!("particles.dx={:?}", 1.0 / n as f64), set.into()],
        });
    }
    // An elastic body: the bundled oscillating plate (1.3e3 particles; full: dx / 3, 1.2e4).
    let (plate_dx, plate_size) = if quick {
        (0.002, 1300)
    } else {
        (0.002 / 3.0, 11700)
    };
    out.push(Bench {
        name: format!("elastic-plate-{}", label(plate_size)),
        case: "oscillating-plate",
        dim: 2,
        overrides: vec![format!("particles.dx={plate_dx:?}")],
    });
    // Free surface in 3D: the bundled dam break with its post (1.7e5 particles; quick: dx
    // doubled, 2.5e4).
    out.push(Bench {
        name: "dam-break-3d".into(),
        case: "dam-break-3d",
        dim: 3,
        overrides: if quick {
            vec!["particles.dx=0.02".into()]
        } else {
            Vec::new()
        },
    });
    out
}

fn label(n: usize) -> String {
    let e = (n as f64).log10().round() as i32;
    format!("1e{e}")
}

/// What one benchmark measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub name: String,
    pub particles: usize,
    pub material_particles: usize,
    pub steps: u64,
    pub wall_seconds: f64,
    /// All particles (boundary included) times steps, per second.
    pub particle_steps_per_second: f64,
    /// Material (fluid or solid) particles only.
    pub material_particle_steps_per_second: f64,
    /// Share of the time spent testing and rebuilding neighbour lists.
    pub neighbor_share: f64,
    /// Bytes the simulation's arrays hold after the first step, per particle.
    pub bytes_per_particle: f64,
    /// The most heap bytes in use at once, from before the simulation was set up to the end
    /// of the run, per particle (`None` unless `memory::PeakTracker` is the global allocator).
    pub peak_bytes_per_particle: Option<f64>,
    /// Particle-steps per second of every run of this bench (`median` keeps the median run).
    pub runs: Vec<f64>,
}

/// The run with the median particle-steps/s among `runs` of one bench (the upper of the two
/// middle runs for an even count), holding every run's figure in `runs`.
pub fn median(mut runs: Vec<BenchResult>) -> BenchResult {
    assert!(!runs.is_empty(), "at least one run");
    runs.sort_by(|a, b| {
        a.particle_steps_per_second
            .total_cmp(&b.particle_steps_per_second)
    });
    let all: Vec<f64> = runs.iter().map(|r| r.particle_steps_per_second).collect();
    let middle = runs.len() / 2;
    BenchResult {
        runs: all,
        ..runs.swap_remove(middle)
    }
}

/// The case a benchmark runs: its bundled case with its overrides, compared with nothing.
fn bench_case(bench: &Bench) -> Result<Case> {
    let bundled = Bundled::find(bench.case)
        .ok_or_else(|| Error::input(format!("no bundled case {}", bench.case)))?;
    let mut overrides: Vec<Override> = bench
        .overrides
        .iter()
        .map(|o| Override::parse(o))
        .collect::<Result<_>>()?;
    overrides.push(Override::parse("analytic.solution=none")?);
    overrides.push(Override::parse("analytic.times=[]")?);
    Case::parse(bundled.text, bench.case, &overrides)
}

/// Runs one benchmark for about `particle_steps` particle-steps (at least 5 steps).
pub fn run_bench(bench: &Bench, particle_steps: f64) -> Result<BenchResult> {
    let case = bench_case(bench)?;
    // On a pool worker, as `run` does (src/run/mod.rs).
    rayon::scope(|_| match bench.dim {
        2 => measure::<2>(bench, &case, particle_steps),
        _ => measure::<3>(bench, &case, particle_steps),
    })
}

fn measure<const D: usize>(bench: &Bench, case: &Case, particle_steps: f64) -> Result<BenchResult> {
    let mark = memory::mark();
    let mut sim = Simulation::<D>::new(case)?;
    // An adaptive case's first step throughout: the throughput is what is measured.
    let (dt, _) = chosen_dt(case);
    let n = sim.particles.len();
    let steps = ((particle_steps / n as f64).ceil() as u64).max(5);
    // One step outside the timing: first-touch of every buffer.
    step(&mut sim, dt)?;
    let memory = sim.memory_bytes() as f64;
    let neighbor_before = sim.neighbor_seconds;
    let started = Instant::now();
    for _ in 0..steps {
        step(&mut sim, dt)?;
    }
    let wall = started.elapsed().as_secs_f64();
    let peak = memory::peak_since(mark);
    Ok(BenchResult {
        name: bench.name.clone(),
        particles: n,
        material_particles: sim.particles.n_material,
        steps,
        wall_seconds: wall,
        particle_steps_per_second: n as f64 * steps as f64 / wall,
        material_particle_steps_per_second: sim.particles.n_material as f64 * steps as f64 / wall,
        neighbor_share: (sim.neighbor_seconds - neighbor_before) / wall,
        bytes_per_particle: memory / n as f64,
        peak_bytes_per_particle: peak.map(|b| b as f64 / n as f64),
        runs: vec![n as f64 * steps as f64 / wall],
    })
}

fn step<const D: usize>(sim: &mut Simulation<D>, dt: f64) -> Result<()> {
    sim.advance(dt).map_err(|bad| Error::Unstable {
        message: format!(
            "benchmark went unstable: particle {} {}",
            bad.particle, bad.quantity
        ),
        saved: None,
    })
}

/// The table `sph bench` prints.
pub fn table(results: &[BenchResult]) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "{:<16} {:>9} {:>9} {:>7} {:>8} {:>14} {:>14} {:>9} {:>8} {:>8}  {}\n",
        "bench",
        "particles",
        "material",
        "steps",
        "wall s",
        "p-steps/s",
        "material p-s/s",
        "nbr share",
        "B/part",
        "peak B/p",
        "runs (p-steps/s)"
    );
    for r in results {
        let _ = writeln!(
            s,
            "{:<16} {:>9} {:>9} {:>7} {:>8.2} {:>14.3e} {:>14.3e} {:>8.1}% {:>8.0} {:>8}  {}",
            r.name,
            r.particles,
            r.material_particles,
            r.steps,
            r.wall_seconds,
            r.particle_steps_per_second,
            r.material_particle_steps_per_second,
            100.0 * r.neighbor_share,
            r.bytes_per_particle,
            r.peak_bytes_per_particle
                .map_or("-".to_string(), |b| format!("{b:.0}")),
            spread(&r.runs)
        );
    }
    s
}

/// "min-max of n" of several runs' figures, "" for one run.
fn spread(runs: &[f64]) -> String {
    let (lo, hi) = runs.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| {
        (lo.min(r), hi.max(r))
    });
    match runs.len() {
        0 | 1 => String::new(),
        n => format!("{lo:.2e}-{hi:.2e} of {n}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bench_case_is_valid_and_near_its_size() {
        for b in benches(false) {
            let c = bench_case(&b).unwrap();
            if b.name == "dam-break-3d" {
                // the bundled case at its own size: 1.7e5 particles, 8.04e4 of them fluid
                let all = crate::setup::lattice::material_particle_estimate(&c) as f64;
                assert!(all > 8e4, "{}: {all} fluid particles", b.name);
                continue;
            }
            let target: f64 = b
                .name
                .rsplit('-')
                .next()
                .unwrap()
                .replace("1e", "")
                .parse()
                .unwrap();
            // (the estimate of a case of bodies is its bounding box's lattice: count them)
            let material = if c.bodies.is_empty() {
                crate::setup::lattice::material_particle_estimate(&c) as f64
            } else {
                let sim = crate::solver::Simulation::<2>::new(&c).unwrap();
                sim.particles.n_material as f64
            };
            assert!(
                (material.log10() - target).abs() < 0.1,
                "{}: {material}",
                b.name
            );
        }
    }

    #[test]
    fn median_keeps_the_middle_run_and_every_figure() {
        let b = &benches(true)[0];
        let one = run_bench(b, 1e4).unwrap();
        let runs: Vec<BenchResult> = [3.0, 1.0, 2.0]
            .iter()
            .map(|&pps| BenchResult {
                particle_steps_per_second: pps,
                steps: pps as u64,
                ..one.clone()
            })
            .collect();
        let m = median(runs);
        assert_eq!((m.particle_steps_per_second, m.steps), (2.0, 2));
        assert_eq!(m.runs, vec![1.0, 2.0, 3.0]);
        assert!(table(&[m]).contains("1.00e0-3.00e0 of 3"));
    }

    #[test]
    fn a_small_bench_runs() {
        let b = &benches(true)[0];
        let r = run_bench(b, 1e4).unwrap();
        assert!(r.particle_steps_per_second > 0.0 && r.steps >= 5);
    }
}
