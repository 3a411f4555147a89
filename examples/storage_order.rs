//! What storing the fluid in cell order buys and costs, timed on one thread
//! (docs/performance.md): PySPH's channel (the `fluid-2d` benchmark case, cspm) stored
//!
//! - in lattice order, `particles.reorder = true` (the default: cell order at every rebuild);
//! - in lattice order, `particles.reorder = false` (the order particles were created in);
//! - shuffled at random, `particles.reorder = false`: what a flow that has mixed its particles
//!   looks like in memory when nothing sorts them.
//!
//! All three give the same bits (tests/reorder.rs); only the time differs. Then what sorting
//! costs at a rebuild: storing the lattice in cell order and rebuilding the lists, against
//! rebuilding them alone.
//! Run: `cargo run --release --features examples --example storage_order [n ...]` (n x n fluid; default 316 1000).

use std::time::Instant;

use sph::base::bundled::Bundled;
use sph::solver::integrate::chosen_dt;
use sph::{Case, Override, Simulation};

fn case(n: usize, reorder: bool) -> Case {
    let sets = [
        format!("particles.dx={:?}", 1.0 / n as f64),
        "domain.max=[1.0, 1.0]".into(),
        format!("particles.reorder={reorder}"),
        "analytic.solution=none".into(),
        "analytic.times=[]".into(),
    ];
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let text = Bundled::find("poiseuille-pysph").unwrap().text;
    Case::parse(text, "poiseuille-pysph", &overrides).unwrap()
}

/// Particle-steps per second of `steps` steps after one untimed step.
fn throughput(case: &Case, shuffle: bool, steps: usize) -> f64 {
    let mut sim = Simulation::<2>::new(case).unwrap();
    if shuffle {
        let order = sph::base::permutation::random_order(sim.particles.n_material, 1);
        sim.store_material_in(&order).unwrap();
    }
    let dt = chosen_dt(case).0;
    sim.advance(dt).unwrap();
    let started = Instant::now();
    for _ in 0..steps {
        sim.advance(dt).unwrap();
    }
    (sim.particles.len() * steps) as f64 / started.elapsed().as_secs_f64()
}

/// Seconds to store the lattice-ordered particles in cell order and rebuild the lists, and to
/// rebuild the lists alone (the identity order), medians of 3.
fn sort_and_build_seconds(n: usize) -> (f64, f64) {
    let cells = Simulation::<2>::new(&case(n, true)).unwrap();
    let to_cells: Vec<u32> = cells.particles.id[..cells.particles.n_material]
        .iter()
        .map(|&id| id as u32)
        .collect();
    let identity: Vec<u32> = (0..to_cells.len() as u32).collect();
    let time = |order: &[u32]| {
        let runs = (0..3)
            .map(|_| {
                let mut sim = Simulation::<2>::new(&case(n, false)).unwrap();
                let started = Instant::now();
                sim.store_material_in(order).unwrap();
                started.elapsed().as_secs_f64()
            })
            .collect();
        median(runs)
    };
    (time(&to_cells), time(&identity))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("n x n fluid particles: n"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![316, 1000]
    } else {
        sizes
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        println!("fluid n x n, one thread, particle-steps/s (median of 3 rounds)");
        println!(
            "{:>6} {:>14} {:>14} {:>14}",
            "n", "cell order", "lattice order", "shuffled"
        );
        for n in sizes {
            let steps = (2e7 / (n * n) as f64).ceil() as usize;
            let variants = [(true, false), (false, false), (false, true)];
            let mut runs = vec![Vec::new(); 3];
            for _ in 0..3 {
                for (k, &(reorder, shuffle)) in variants.iter().enumerate() {
                    runs[k].push(throughput(&case(n, reorder), shuffle, steps));
                }
            }
            let m: Vec<f64> = runs.into_iter().map(median).collect();
            let (sort_and_build, build) = sort_and_build_seconds(n);
            println!(
                "{n:>6} {:>14.3e} {:>14.3e} {:>14.3e}   sort + lists {:.1} ms, lists alone {:.1} ms",
                m[0],
                m[1],
                m[2],
                1e3 * sort_and_build,
                1e3 * build
            );
        }
    });
}
