//! The fluid pair loop three ways, timed side by side on one thread (docs/performance.md):
//!
//! - lanes: `FluidPairs::density_rates` and `accelerations`, each particle sums its own
//!   neighbours four at a time (the solver's two passes);
//! - per particle: the same sums one neighbour at a time, every pair evaluated twice (once from
//!   each side), as the scalar loop of the previous version;
//! - pairwise symmetric: each fluid-fluid pair evaluated once and added to both particles
//!   (Newton's third law), one neighbour at a time, sequentially.
//!
//! Plain SPH scheme, PySPH's channel at dx = 1/300 (36 000 fluid particles), Eqs. 4-5 with
//! Morris wall velocities. Run: `cargo run --release --features examples --example pair_loop_alternatives`.

// Index loops over the two components read like the component formulas, as in the library.
#![allow(clippy::needless_range_loop)]

use sph::base::bundled::Bundled;
use sph::case::Scheme;
use sph::kernel::SmoothingKernel;
use sph::physics::fluid::{FluidPairs, FluidRecord, Remedy, pack};
use sph::physics::terms::{Diffusion, WallRepulsion};
use sph::setup::box_walls::{WallParticle, push_walls};
use sph::setup::lattice::material_lattice;
use sph::store::neighbors::NeighborList;
use sph::store::particles::{Kind, Particles};
use sph::{Case, Override};
use std::time::Instant;

type Rates = (Vec<[f64; 2]>, Vec<f64>);

/// What the scalar loops read: the records, the lists, the walls and the constants.
struct Setup {
    records: Vec<FluidRecord<2>>,
    walls: Vec<WallParticle<2>>,
    neighbors: NeighborList<2>,
    kernel: SmoothingKernel,
    n: usize,
    mu: f64,
    eta2: f64,
}

/// Each fluid particle's sums of Eqs. 4-5: sum V_j v_ij . grad W, the pressure sum, and the
/// viscous Laplacian.
struct Sums {
    divergence: Vec<f64>,
    pressure: Vec<[f64; 2]>,
    laplacian: Vec<[f64; 2]>,
}

/// What a pair shares between its two sides.
struct Pair {
    grad: [f64; 2],
    vij: [f64; 2],
    /// F_ij = r dW/dr / (r^2 + eta^2)
    f: f64,
    /// p_i / rho_i^2 + p_j / rho_j^2
    p_sum: f64,
}

impl Setup {
    fn pair(&self, me: &FluidRecord<2>, o: &FluidRecord<2>, rij: [f64; 2], r2: f64) -> Pair {
        let dw_over_r = self.kernel.dw_dr(r2.sqrt()) / r2.sqrt();
        Pair {
            grad: rij.map(|c| c * dw_over_r),
            vij: [me.v[0] - o.v[0], me.v[1] - o.v[1]],
            f: r2 * dw_over_r / (r2 + self.eta2),
            p_sum: me.p_over_rho2 + o.p_over_rho2,
        }
    }

    /// Pair (i, j) added to fluid particle i's sums; a wall j at its fictitious velocity.
    fn add_to_i(&self, sums: &mut Sums, i: usize, j: usize, o: &FluidRecord<2>, pair: &Pair) {
        let me = &self.records[i];
        let v_viscous = if j < self.n {
            o.v
        } else {
            self.walls[j - self.n].fictitious_velocity(&me.x, &me.v)
        };
        sums.divergence[i] += o.volume * (pair.vij[0] * pair.grad[0] + pair.vij[1] * pair.grad[1]);
        for k in 0..2 {
            sums.pressure[i][k] -= o.mass * pair.p_sum * pair.grad[k];
            sums.laplacian[i][k] += 2.0 * o.volume * pair.f * (me.v[k] - v_viscous[k]);
        }
    }

    /// Fluid pair (i, j) added to j's sums, by symmetry: grad_j W = -grad_i W, v_ji = -v_ij.
    fn add_to_j(&self, sums: &mut Sums, i: usize, j: usize, pair: &Pair) {
        let me = &self.records[i];
        sums.divergence[j] += me.volume * (pair.vij[0] * pair.grad[0] + pair.vij[1] * pair.grad[1]);
        for k in 0..2 {
            sums.pressure[j][k] += me.mass * pair.p_sum * pair.grad[k];
            sums.laplacian[j][k] -= 2.0 * me.volume * pair.f * pair.vij[k];
        }
    }

    /// `visit(sums, i, j, record j, pair)` for every pair (i, j) within the support that
    /// `keep(i, j)` keeps (the pair quantities are computed for those only), then
    /// (dv/dt, d rho/dt) from the sums.
    fn rates(
        &self,
        keep: impl Fn(usize, usize) -> bool,
        mut visit: impl FnMut(&mut Sums, usize, usize, &FluidRecord<2>, &Pair),
    ) -> Rates {
        let mut sums = Sums {
            divergence: vec![0.0; self.n],
            pressure: vec![[0.0; 2]; self.n],
            laplacian: vec![[0.0; 2]; self.n],
        };
        for i in 0..self.n {
            let me = &self.records[i];
            self.neighbors.for_each_neighbor_in(
                &self.records,
                |r| &r.x,
                i,
                |j, o, rij, r2| {
                    if keep(i, j) {
                        visit(&mut sums, i, j, o, &self.pair(me, o, rij, r2));
                    }
                },
            );
        }
        let rho = |i: usize| self.records[i].mass / self.records[i].volume;
        let dvdt = (0..self.n)
            .map(|i| {
                std::array::from_fn(|k| {
                    sums.pressure[i][k] + self.mu / rho(i) * sums.laplacian[i][k]
                })
            })
            .collect();
        (
            dvdt,
            (0..self.n).map(|i| rho(i) * sums.divergence[i]).collect(),
        )
    }

    /// Every pair evaluated from both sides.
    fn per_particle(&self) -> Rates {
        self.rates(
            |_, _| true,
            |sums, i, j, o, pair| self.add_to_i(sums, i, j, o, pair),
        )
    }

    /// Each fluid-fluid pair once (j > i), added to both particles; fluid-wall pairs once, to
    /// the fluid.
    fn symmetric(&self) -> Rates {
        self.rates(
            |i, j| j > i,
            |sums, i, j, o, pair| {
                self.add_to_i(sums, i, j, o, pair);
                if j < self.n {
                    self.add_to_j(sums, i, j, pair);
                }
            },
        )
    }
}

fn main() {
    let set: Vec<Override> = ["particles.scheme=sph", "particles.dx=0.0033333333333333335"]
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
    let case = Case::parse(
        Bundled::find("poiseuille-pysph").unwrap().text,
        "channel",
        &set,
    )
    .unwrap();
    let kernel = SmoothingKernel::new(case.kernel, case.h, 2);
    let mass = case.dx * case.dx;
    let mut p = Particles::<2>::default();
    for x in material_lattice::<2>(&case) {
        // a sheared, slightly compressed state, so that every term is non-zero
        p.push(Kind::Fluid, x, mass, 1.0 + 1e-4 * (5.0 * x[0]).cos(), 0.0);
        let last = p.len() - 1;
        p.v[last] = [1e-4 * (7.0 * x[1]).sin(), 1e-5];
    }
    let walls = push_walls(&case, &mut p, mass, 1.0);
    p.p = p.rho.iter().map(|rho| 0.01 * (rho - 1.0)).collect();
    let mut neighbors =
        NeighborList::for_case(&case, kernel.support_radius(), 0.1 * case.h, p.len());
    neighbors.build(&p.x, &p.id);
    let (mut records, mut wall_records) = (Vec::new(), Vec::new());
    pack(&p, &walls, &mut records, &mut wall_records);
    let n = p.n_material;
    let setup = Setup {
        records,
        walls,
        neighbors,
        kernel,
        n,
        mu: 0.01,
        eta2: sph::physics::eta2(case.h),
    };
    let pairs = FluidPairs {
        records: &setup.records,
        wall_records: &wall_records,
        neighbors: &setup.neighbors,
        kernel: &setup.kernel,
        dynamic_viscosity: setup.mu,
        body_force: [0.0; 2],
        scheme: Scheme::Sph,
        diffusion: Diffusion::None,
        artificial_viscosity: 0.0,
        wall_repulsion: WallRepulsion::NONE,
        pair_speed: false,
        remedy: Remedy::None,
    };
    let lanes = || {
        let (mut dvdt, mut drhodt, mut fell_back) =
            (vec![[0.0; 2]; n], vec![0.0; n], vec![false; n]);
        pairs.density_rates(&mut drhodt);
        pairs.accelerations(&mut dvdt, &mut fell_back, &mut []);
        (dvdt, drhodt)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let variants: [(&str, &(dyn Fn() -> Rates + Sync)); 3] = [
        ("lanes, per particle (the solver)", &lanes),
        ("scalar, per particle", &|| setup.per_particle()),
        ("scalar, pairwise symmetric", &|| setup.symmetric()),
    ];
    // Rounds over the three, so that a slow spell of the machine spreads over all.
    let (rounds, reps) = (5, 20);
    let mut times = vec![Vec::new(); variants.len()];
    let mut results = Vec::new();
    for _ in 0..rounds {
        for (v, (_, run)) in variants.iter().enumerate() {
            let started = Instant::now();
            let mut last = None;
            pool.install(|| {
                for _ in 0..reps {
                    last = Some(run());
                }
            });
            times[v].push(started.elapsed().as_secs_f64() / reps as f64);
            if results.len() < variants.len() {
                results.push(last.unwrap());
            }
        }
    }
    let scale = results[0]
        .0
        .iter()
        .map(|a| a[0].abs().max(a[1].abs()))
        .fold(0.0, f64::max);
    println!("{n} fluid particles, one thread, median of {rounds} rounds of {reps} evaluations");
    for (v, (name, _)) in variants.iter().enumerate() {
        times[v].sort_by(f64::total_cmp);
        let worst = (0..n)
            .flat_map(|i| (0..2).map(move |k| (i, k)))
            .map(|(i, k)| (results[v].0[i][k] - results[0].0[i][k]).abs())
            .fold(0.0, f64::max);
        println!(
            "{name:<34} {:>8.3} ms per evaluation   max |dv/dt - lanes| / max |dv/dt| = {:.1e}",
            1e3 * times[v][rounds / 2],
            worst / scale
        );
    }
}
