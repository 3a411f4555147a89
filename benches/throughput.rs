//! Criterion benchmarks of one time step (`cargo bench`): heat and fluid in 2D at 1e4
//! particles, using the same resized bundled cases as `sph bench`. Throughput is reported in
//! particle-steps (elements) per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sph::case::Override;
use sph::{Case, Simulation};

fn case(name: &str, sets: &[String]) -> Case {
    let b = sph::base::bundled::Bundled::find(name).expect("bundled case");
    let mut o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    o.push(Override::parse("analytic.solution=none").unwrap());
    o.push(Override::parse("analytic.times=[]").unwrap());
    Case::parse(b.text, name, &o).unwrap()
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for bench in sph::app::bench::benches(true)
        .into_iter()
        .filter(|b| b.dim == 2 && b.name.ends_with("1e4"))
    {
        let case = case(bench.case, &bench.overrides);
        let mut sim = Simulation::<2>::new(&case).unwrap();
        let dt = sph::solver::integrate::chosen_dt(&case).0;
        group.throughput(Throughput::Elements(sim.particles.len() as u64));
        group.bench_function(&bench.name, |b| b.iter(|| sim.advance(dt).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
