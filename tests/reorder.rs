//! Cell reordering (`particles.reorder`, performance issue): the fluid solver stores its
//! particles in cell order at every list rebuild, and that changes where particles live in
//! memory but not a single bit of any result, nor which particle an instability names.

use crate::common;

use common::fluid_case;
use sph::base::permutation::random_order;
use sph::solver::integrate::chosen_dt;
use sph::solver::state::EvolvingState;
use sph::{Case, Simulation};

/// The 10 x 20 Poiseuille channel driven hard enough that particles cross many cells: its
/// lists are rebuilt every few steps and particles wrap through the periodic sides.
fn fast_channel(sets: &[&str]) -> Case {
    let mut all = vec![
        "forces.body=[1.25, 0.0]",
        "material.sound_speed=0.125",
        "analytic.solution=none",
        "analytic.times=[]",
    ];
    all.extend_from_slice(sets);
    fluid_case(&all)
}

/// Every value of a state as bits (so that -0.0 and 0.0, or two NaNs, are told apart): every
/// field of the registry, the lists' build positions, the residual and density deviation.
fn bits(s: &EvolvingState) -> Vec<u64> {
    s.fields
        .iter()
        .map(|f| &f.values)
        .chain([&s.list_positions])
        .flat_map(|a| a.iter().map(|v| v.to_bits()))
        .chain([s.residual.to_bits(), s.max_density_deviation.to_bits()])
        .collect()
}

/// `steps` steps of `case`, after storing the material particles in `order` if given.
fn run(case: &Case, order: Option<&[u32]>, steps: usize) -> Simulation<2> {
    let mut sim = Simulation::<2>::new(case).unwrap();
    if let Some(order) = order {
        sim.store_material_in(order).unwrap();
    }
    let dt = chosen_dt(case).0;
    for _ in 0..steps {
        sim.advance(dt).unwrap();
    }
    sim
}

fn in_id_order(sim: &Simulation<2>) -> bool {
    sim.particles.id.iter().enumerate().all(|(i, &id)| i == id)
}

#[test]
fn cell_order_changes_the_storage_and_not_one_bit_of_the_results() {
    for scheme in ["sph", "cspm"] {
        let scheme = format!("particles.scheme={scheme}");
        let reordered = run(&fast_channel(&[&scheme]), None, 150);
        let plain = run(
            &fast_channel(&[&scheme, "particles.reorder=false"]),
            None,
            150,
        );
        assert!(
            reordered.neighbor_builds > 20,
            "the test must rebuild the lists often: {}",
            reordered.neighbor_builds
        );
        assert!(!in_id_order(&reordered), "{scheme}: no reordering happened");
        assert!(in_id_order(&plain), "{scheme}: reorder = false reordered");
        assert_eq!(reordered.neighbor_builds, plain.neighbor_builds);
        assert!(
            bits(&reordered.state()) == bits(&plain.state()),
            "{scheme}: the results depend on the storage order"
        );
    }
}

#[test]
fn any_storage_order_gives_the_same_bits() {
    let case = fast_channel(&["particles.reorder=false"]);
    let n = Simulation::<2>::new(&case).unwrap().particles.n_material;
    let reference = bits(&run(&case, None, 100).state());
    for seed in [1, 2] {
        let order = random_order(n, seed);
        let kept = run(&case, Some(&order), 100);
        assert!(!in_id_order(&kept));
        assert!(bits(&kept.state()) == reference, "shuffle {seed}, kept");
        // Shuffled, then sorted back into cells at each rebuild.
        let sorted = run(&fast_channel(&[]), Some(&order), 100);
        assert!(bits(&sorted.state()) == reference, "shuffle {seed}, sorted");
    }
}

#[test]
fn storing_in_another_order_mid_run_changes_no_bit() {
    let case = fast_channel(&["particles.reorder=false"]);
    let reference = bits(&run(&case, None, 120).state());
    let mut sim = run(&case, None, 60);
    let n = sim.particles.n_material;
    sim.store_material_in(&random_order(n, 5)).unwrap();
    let dt = chosen_dt(&case).0;
    for _ in 0..60 {
        sim.advance(dt).unwrap();
    }
    assert!(bits(&sim.state()) == reference);
}

#[test]
fn an_instability_names_the_same_particle_in_any_storage_order() {
    // Pushed through the bottom wall: many particles escape in the same step.
    let first_bad = |sets: &[&str], order: Option<Vec<u32>>| {
        let mut all = vec!["forces.body=[0.0, -1e3]", "time.dt=1e-3"];
        all.extend_from_slice(sets);
        let case = fast_channel(&all);
        let mut sim = Simulation::<2>::new(&case).unwrap();
        if let Some(order) = order {
            sim.store_material_in(&order).unwrap();
        }
        for step in 0.. {
            if let Err(bad) = sim.advance(1e-3) {
                return (step, bad.particle, bad.quantity);
            }
        }
        unreachable!()
    };
    let plain = first_bad(&["particles.reorder=false"], None);
    let n = Simulation::<2>::new(&fast_channel(&[]))
        .unwrap()
        .particles
        .n_material;
    for seed in [3, 4] {
        assert_eq!(first_bad(&[], Some(random_order(n, seed))), plain);
    }
}

#[test]
fn storing_in_an_order_that_is_not_a_permutation_is_refused() {
    let mut sim = Simulation::<2>::new(&fast_channel(&[])).unwrap();
    let n = sim.particles.n_material as u32;
    let mut repeated: Vec<u32> = (0..n).collect();
    repeated[1] = 0;
    for bad in [vec![0, 1], repeated, (1..=n).collect()] {
        let e = sim.store_material_in(&bad).unwrap_err();
        assert!(e.to_string().contains("each of 0.."), "{e}");
        assert_eq!(e.exit_code(), 2);
    }
    let heat = common::heat_case(&[]);
    let mut sim = Simulation::<2>::new(&heat).unwrap();
    let n = sim.particles.n_material as u32;
    let e = sim
        .store_material_in(&(0..n).collect::<Vec<_>>())
        .unwrap_err();
    assert!(e.to_string().contains("lattice order"), "{e}");
}
