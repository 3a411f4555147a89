//! The seed's heat conduction problems against their exact solutions (issue: foundation and
//! heat model). Run with `cargo test --release`: the 40 x 40 cases take a few seconds each.

use crate::common;

use common::run_bundled;
use sph::{Case, RunOptions};

#[test]
fn plate_at_40x40_within_0_2_percent() {
    let s = run_bundled("heat-plate", &[]);
    let e = s.error.unwrap();
    assert!(s.steady);
    assert!(e.l2_relative <= 2e-3, "L2 {}", e.l2_relative);
    let away = e.max_relative_away_from_corners.unwrap();
    assert!(away <= 2e-3, "max away from the corners {away}");
}

#[test]
fn plate_on_a_rectangle_with_other_constants() {
    // 2 x 1 plate, 80 x 40 particles, k = 3, rho = 2, c = 0.5, T0 = 5: no change to the code.
    let s = run_bundled(
        "heat-plate",
        &[
            "domain.max=[2.0, 1.0]",
            "material.conductivity=3.0",
            "material.density=2.0",
            "material.specific_heat=0.5",
            "boundary.bottom.temperature=5.0",
        ],
    );
    let e = s.error.unwrap();
    assert!(e.l2_relative <= 2e-3, "L2 {}", e.l2_relative);
    assert!(e.max_relative_away_from_corners.unwrap() <= 2e-3);
}

#[test]
fn heat_source_at_40x40_within_1_percent() {
    let s = run_bundled("heat-source", &[]);
    let e = s.error.unwrap();
    assert!(s.steady);
    assert!(e.l2_relative <= 1e-2, "L2 {}", e.l2_relative);
    assert!(e.max_relative <= 1e-2, "max {}", e.max_relative);
}

#[test]
fn heat_source_on_a_rectangle_with_other_constants() {
    // 1 x 2 plate, 40 x 80 particles, k = 0.5, Q = 7, c = 4, shifted origin.
    let s = run_bundled(
        "heat-source",
        &[
            "domain.min=[-0.5, 1.0]",
            "domain.max=[0.5, 3.0]",
            "material.conductivity=0.5",
            "material.heat_source=7.0",
            "material.specific_heat=4.0",
        ],
    );
    let e = s.error.unwrap();
    assert!(e.l2_relative <= 1e-2, "L2 {}", e.l2_relative);
    assert!(e.max_relative <= 1e-2, "max {}", e.max_relative);
}

#[test]
fn plate_error_falls_at_second_order_away_from_the_corners() {
    let coarse = run_bundled("heat-plate", &["particles.dx=0.1"]);
    let fine = run_bundled("heat-plate", &["particles.dx=0.05"]);
    let (ec, ef) = (
        coarse.error.unwrap().l2_relative_away_from_corners.unwrap(),
        fine.error.unwrap().l2_relative_away_from_corners.unwrap(),
    );
    let order = (ec / ef).log2();
    assert!(
        order >= 1.8,
        "observed order {order} ({ec:.3e} -> {ef:.3e})"
    );
}

#[test]
fn insulated_block_with_a_source_heats_uniformly() {
    // All sides insulated: every joule of Q stays, T = Q t / (rho c) everywhere.
    let text = r#"
name = "insulated"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 0.6]
[particles]
dx = 0.05
[material]
density = 2.0
specific_heat = 3.0
heat_source = 6.0
[time]
end = 0.1
[output]
vtk = false
"#;
    let dir = tempfile::tempdir().unwrap();
    let case = Case::parse(text, "insulated", &[]).unwrap();
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    sph::run(&case, &options).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    let expected = 6.0 * 0.1 / (2.0 * 3.0);
    for line in csv.lines().skip(1) {
        // T is the column before `body`.
        let t: f64 = line.rsplit(',').nth(1).unwrap().parse().unwrap();
        assert!((t - expected).abs() < 1e-12, "{line}");
    }
}
