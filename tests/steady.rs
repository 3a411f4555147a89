//! `time.method = "steady"`: the direct solve of the steady heat equations gives the answer the
//! pseudo-time march converges to, with the same outputs, and refuses what it cannot solve.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

use sph::output::summary::Summary;

/// The material temperatures of a run's final.csv, in particle order.
fn material_temperatures(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("final.csv")).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some("solid"))
        .map(|l| l.rsplit(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

/// A bundled case at its 40 x 40 resolution, run with `method`, plus `sets`.
fn run_with(name: &str, method: &str, sets: &[&str]) -> (Summary, Vec<f64>) {
    let dir = tempfile::tempdir().unwrap();
    let method = format!("time.method={method}");
    let mut all = vec![method.as_str(), "output.plots=false"];
    all.extend(sets);
    let s = common::run_bundled_in(name, &all, dir.path());
    (s, material_temperatures(dir.path()))
}

/// The march to a scaled residual of 1e-8 and the steady solve agree: the march stops with
/// max|dT/dt| tau / max|T| < 1e-8, and its remaining error is that rate over the slowest
/// decay rate alpha lambda_1 (lambda_1 = 2 pi^2 / L^2 on the unit square), so |T_explicit -
/// T_steady| <= 1e-8 max|T| / (2 pi^2) ~ 5e-10 max|T|, while the steady solve's own error
/// (relative residual 1e-12) is far below. Asserted with a factor 4 of headroom.
fn steady_matches_the_march(name: &str, scheme: &str) {
    let scheme = format!("particles.scheme={scheme}");
    let (explicit, t_explicit) =
        run_with(name, "explicit", &[&scheme, "time.steady_tolerance=1e-8"]);
    let (steady, t_steady) = run_with(name, "steady", &[&scheme]);
    assert!(explicit.steady && steady.steady);
    assert_eq!(t_explicit.len(), t_steady.len());
    let max_t = t_steady.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    let max_diff = t_explicit
        .iter()
        .zip(&t_steady)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let bound = 1e-8 * max_t / (2.0 * std::f64::consts::PI.powi(2));
    eprintln!(
        "{name} {scheme}: max|dT| = {max_diff:.3e} (bound {bound:.3e}), {} steps vs {} iterations",
        explicit.steps, steady.steps
    );
    assert!(max_diff <= 4.0 * bound, "{name} {scheme}: {max_diff:e}");
    let (l2_explicit, l2_steady) = (
        explicit.error.unwrap().l2_relative,
        steady.error.unwrap().l2_relative,
    );
    // The same L2 error to 3 significant digits.
    assert!(
        ((l2_explicit - l2_steady) / l2_steady).abs() < 5e-4,
        "{name} {scheme}: L2 {l2_explicit:e} vs {l2_steady:e}"
    );
    // steps = solver iterations; the residual is the scaled one of time.steady_tolerance.
    assert!(steady.steps > 0 && steady.steps < 200, "{}", steady.steps);
    assert!(steady.residual.unwrap() < 1e-8);
    assert_eq!(steady.time, 0.0);
}

#[test]
fn plate_sph() {
    steady_matches_the_march("heat-plate", "sph");
}

#[test]
fn heat_source_sph() {
    steady_matches_the_march("heat-source", "sph");
}

#[test]
fn heat_source_cspm() {
    steady_matches_the_march("heat-source", "cspm");
}

#[test]
fn heat_source_dfpm() {
    steady_matches_the_march("heat-source", "dfpm");
}

#[test]
fn heat_source_fpm() {
    steady_matches_the_march("heat-source", "fpm");
}

/// 100 x 100 particles: converged in a bounded number of iterations, the plate's error
/// smaller than at 40 x 40 (the corner singularity dominates L2, so it falls slowly).
#[test]
fn a_100_by_100_plate_converges() {
    let (s, _) = run_with("heat-plate", "steady", &["particles.dx=0.01"]);
    let e = s.error.unwrap();
    assert!(s.steady && s.steps < 200, "{} iterations", s.steps);
    assert!(e.l2_relative < 5e-4, "{}", e.l2_relative);
    assert!(e.max_relative_away_from_corners.unwrap() < 1e-4);
}

#[test]
fn the_solution_does_not_depend_on_the_thread_count() {
    let with = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_with("heat-source", "steady", &["particles.scheme=cspm"]).1)
    };
    let (one, two) = (with(1), with(2));
    assert!(
        one.iter()
            .zip(&two)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

fn sph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(args)
        .output()
        .expect("the sph binary runs")
}

/// `sph run` of a bundled case file with `sets`, in a temporary folder.
fn run_cli(case: &str, sets: &[&str]) -> (Output, String) {
    let dir = tempfile::tempdir().unwrap();
    let case = format!("{}/cases/{case}.toml", env!("CARGO_MANIFEST_DIR"));
    let out_dir = dir.path().to_string_lossy().into_owned();
    let mut args = vec!["run", case.as_str(), "--quiet", "--out", out_dir.as_str()];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = sph(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    (out, err)
}

#[test]
fn steady_fluid_is_bad_input_naming_the_key() {
    let (out, err) = run_cli("poiseuille", &["time.method=steady"]);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("time.method") && err.contains("heat"), "{err}");
}

#[test]
fn an_unknown_method_is_bad_input() {
    let (out, err) = run_cli("heat-plate", &["time.method=implicit"]);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("method") && err.contains("steady"), "{err}");
}

#[test]
fn a_solver_tolerance_outside_0_1_is_bad_input() {
    for tol in ["0.0", "1.5", "-1e-3"] {
        let set = format!("time.solver_tolerance={tol}");
        let (out, err) = run_cli("heat-plate", &["time.method=steady", &set]);
        assert_eq!(out.status.code(), Some(2), "{tol}: {err}");
        assert!(err.contains("time.solver_tolerance"), "{err}");
    }
}

#[test]
fn a_solve_that_cannot_reach_its_tolerance_fails_with_exit_1() {
    // A relative residual of 1e-30 is below rounding: the iteration limit stops the solve.
    let (out, err) = run_cli(
        "heat-plate",
        &[
            "particles.dx=0.1",
            "time.method=steady",
            "time.solver_tolerance=1e-30",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("time.solver_tolerance"), "{err}");
}
