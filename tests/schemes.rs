//! The corrected schemes on the seed problems (issue: corrected schemes): disordered
//! particles, near boundaries, and the flows.

use crate::common;

use common::{assert_profiles_within, run_bundled, run_bundled_in};
use sph::validation::exact::ExactSolution;

fn heat_source_l2(scheme: &str, jitter: f64) -> f64 {
    let s = run_bundled(
        "heat-source",
        &[
            &format!("particles.scheme={scheme}"),
            &format!("particles.jitter={jitter}"),
        ],
    );
    s.error.unwrap().l2_relative
}

#[test]
fn heat_source_on_jittered_particles() {
    // 40 x 40, jitter 0.2 dx. Measured L2: sph 4.0 %, cspm 0.50 %, dfpm 0.25 %, fpm 0.25 %.
    let plain = heat_source_l2("sph", 0.2);
    for scheme in ["cspm", "dfpm", "fpm"] {
        let e = heat_source_l2(scheme, 0.2);
        assert!(e <= 0.01, "{scheme}: L2 {e}");
        assert!(e <= plain / 4.0, "{scheme}: L2 {e} vs plain SPH {plain}");
    }
}

#[test]
fn heat_source_on_the_regular_lattice() {
    // The corrected Laplacians remove the eta^2 bias: measured 0.25 % for each (sph 0.83 %).
    for scheme in ["cspm", "dfpm", "fpm"] {
        let e = heat_source_l2(scheme, 0.0);
        assert!(e <= 0.003, "{scheme}: L2 {e}");
    }
}

/// The largest |T - T_exact| over the first particle row next to the bottom (Dirichlet) side,
/// away from the corners.
fn plate_first_row_error(scheme: &str) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let sets = [
        format!("particles.scheme={scheme}"),
        "particles.jitter=0.2".to_string(),
    ];
    let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    run_bundled_in("heat-plate", &sets, dir.path());
    let exact = ExactSolution::Plate {
        a: 1.0,
        b: 1.0,
        t0: 1.0,
        terms: 400,
    };
    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    let mut worst = 0.0f64;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (x, y, t): (f64, f64, f64) = (
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
            f[8].parse().unwrap(),
        );
        if f[1] == "solid" && y < 0.025 && x > 0.1 && x < 0.9 {
            worst = worst.max((t - exact.value(&[x, y], 0.0)).abs());
        }
    }
    worst
}

#[test]
fn corrected_schemes_lower_the_error_next_to_a_dirichlet_side() {
    // Plate, jitter 0.2, first row: measured sph 1.3e-2, cspm 6.2e-3, dfpm 4.8e-4, fpm 4.6e-4.
    let plain = plate_first_row_error("sph");
    for scheme in ["cspm", "dfpm", "fpm"] {
        let e = plate_first_row_error(scheme);
        assert!(
            e < 0.6 * plain,
            "{scheme}: first-row error {e} vs plain SPH {plain}"
        );
    }
}

#[test]
fn flows_with_cspm_and_dfpm_stay_within_bounds() {
    for case in ["poiseuille", "couette"] {
        for scheme in ["cspm", "dfpm"] {
            let s = run_bundled(case, &[&format!("particles.scheme={scheme}")]);
            assert_profiles_within(&s, 0.01, 0.02);
        }
    }
}

#[test]
fn pysph_poiseuille_example_within_0_3_percent() {
    // PySPH 1.0b2 reaches L2 0.69 % on its own example; cspm removes the viscous lattice bias.
    let s = run_bundled("poiseuille-pysph", &[]);
    assert_eq!(s.particles.total, 1680);
    assert_eq!(s.steps, 28_800);
    let e = s.error.unwrap();
    assert!(e.l2_relative <= 0.003, "L2 {}", e.l2_relative);
}

/// A heat case of two regions, dx = 0.1, quintic kernel (support 0.3): a 10 x 5 block on the
/// bottom (Dirichlet) side, whose supports the side's ghosts complete, and a lone row of 10
/// particles at y = 1.05, 0.6 from the block and 0.45 from the top side: all the row's
/// neighbours (its left and right ghosts too) lie on its line, so the y-moments of FPM's
/// Taylor matrix vanish and the matrix is singular at each of its particles.
const BLOCK_AND_ROW: &str = r#"name = "block-and-row"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.5]
[particles]
dx = 0.1
kernel = "quintic"
h_ratio = 1.0
scheme = "fpm"
[[region]]
min = [0.0, 0.0]
max = [1.0, 0.5]
[[region]]
min = [0.0, 1.0]
max = [1.0, 1.1]
[boundary.bottom]
type = "dirichlet"
temperature = 0.0
[material]
density = 1.0
heat_source = 1.0
[time]
end = 0.01
"#;

/// `scheme_fallbacks` of summary.json, as the run wrote it.
fn reported_fallbacks(dir: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    summary["scheme_fallbacks"].clone()
}

#[test]
fn fpm_counts_exactly_the_particles_whose_matrix_is_singular() {
    let dir = tempfile::tempdir().unwrap();
    let case = sph::Case::parse(BLOCK_AND_ROW, "block-and-row", &[]).unwrap();
    let s = common::run_in_dir(&case, dir.path()).unwrap();
    assert_eq!(s.particles.material, 60);
    // The row's 10 particles; the block's, even along its free top edge, are well conditioned.
    assert_eq!(s.scheme_fallbacks, Some(10));
    assert_eq!(reported_fallbacks(dir.path()), serde_json::json!(10));
}

#[test]
fn fpm_reports_no_fallback_on_well_conditioned_lattices() {
    // The bundled heat source at 10 x 10, regular and jittered (0.3 dx, more than the 0.2
    // the schemes are measured at): every support is complete (ghosts at the sides).
    for jitter in ["0.0", "0.3"] {
        let dir = tempfile::tempdir().unwrap();
        let s = run_bundled_in(
            "heat-source",
            &[
                "particles.scheme=fpm",
                "particles.dx=0.1",
                &format!("particles.jitter={jitter}"),
            ],
            dir.path(),
        );
        assert_eq!(s.scheme_fallbacks, Some(0), "jitter {jitter}");
        assert_eq!(reported_fallbacks(dir.path()), serde_json::json!(0));
    }
    // Other schemes do not report the field.
    let dir = tempfile::tempdir().unwrap();
    let s = run_bundled_in("heat-source", &["particles.dx=0.1"], dir.path());
    assert_eq!(s.scheme_fallbacks, None);
    assert_eq!(reported_fallbacks(dir.path()), serde_json::Value::Null);
}
