//! The time loop allocates nothing after its first steps (performance issue): a counting
//! global allocator watches Simulation::advance for heat and fluid cases.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use sph::case::Override;
use sph::{Case, Simulation};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn case(name: &str, sets: &[&str]) -> Case {
    let b = sph::base::bundled::Bundled::find(name).unwrap();
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Case::parse(b.text, name, &o).unwrap()
}

/// Allocations made by `steps` steps after `warmup` steps, and the neighbour-list rebuilds
/// among those steps.
fn allocations_in_steps<const D: usize>(case: &Case, warmup: usize, steps: usize) -> (usize, u64) {
    let mut sim = Simulation::<D>::new(case).unwrap();
    let dt = sph::solver::integrate::chosen_dt(case).0;
    for _ in 0..warmup {
        sim.advance(dt).unwrap();
    }
    let (before, builds) = (ALLOCATIONS.load(Ordering::Relaxed), sim.neighbor_builds);
    for _ in 0..steps {
        sim.advance(dt).unwrap();
    }
    (
        ALLOCATIONS.load(Ordering::Relaxed) - before,
        sim.neighbor_builds - builds,
    )
}

#[test]
fn the_time_loop_does_not_allocate() {
    // One thread, so that rayon's worker bookkeeping is out of the picture.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let heat = case(
            "heat-source",
            &["particles.dx=0.05", "particles.scheme=dfpm"],
        );
        assert_eq!(allocations_in_steps::<2>(&heat, 2, 50).0, 0, "heat");
        // The fluid's neighbour lists are rebuilt in the loop (skin, periodic wraps): rebuilds
        // reuse the lists' storage. Force rebuilds with a body force that moves particles fast.
        let fluid = case(
            "poiseuille",
            &[
                "particles.dx=5e-5",
                "particles.scheme=cspm",
                "forces.body=[3e2, 0.0]",
            ],
        );
        let (allocations, rebuilds) = allocations_in_steps::<2>(&fluid, 5, 50);
        assert!(
            rebuilds > 10,
            "the test must exercise list rebuilds: {rebuilds}"
        );
        assert_eq!(allocations, 0, "fluid");
    });
}
