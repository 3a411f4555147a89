//! Helpers shared by the integration tests.

// Each test binary uses its own subset of these helpers.
#![allow(dead_code)]

use sph::case::Override;
use sph::output::summary::Summary;
use sph::{Case, RunOptions};

/// Runs a case text named `name` with overrides in a temporary folder, which it returns with
/// the summary (the run's files are there).
pub fn run_text(text: &str, name: &str, sets: &[&str]) -> (Summary, tempfile::TempDir) {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let case = Case::parse(text, name, &overrides).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    (sph::run(&case, &options).unwrap(), dir)
}

/// Runs a bundled case with overrides (and no VTK) in a temporary folder.
pub fn run_bundled(name: &str, sets: &[&str]) -> Summary {
    run_bundled_in(name, sets, tempfile::tempdir().unwrap().path())
}

pub fn run_bundled_in(name: &str, sets: &[&str], dir: &std::path::Path) -> Summary {
    let bundled = sph::base::bundled::Bundled::find(name).expect("bundled case");
    let mut overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    overrides.push(Override::parse("output.vtk=false").unwrap());
    let case = Case::parse(bundled.text, name, &overrides).unwrap();
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    sph::run(&case, &options).unwrap()
}

/// Asserts the final error and the error at every `analytic.times` entry are within bounds.
pub fn assert_profiles_within(s: &Summary, l2: f64, max: f64) {
    let e = s.error.as_ref().unwrap();
    assert!(
        e.l2_relative <= l2,
        "{}: final L2 {}",
        s.name,
        e.l2_relative
    );
    assert!(
        e.max_relative <= max,
        "{}: final max {}",
        s.name,
        e.max_relative
    );
    assert!(!s.profiles.is_empty());
    for p in &s.profiles {
        assert!(
            p.l2_relative <= l2,
            "{}: L2 {} at t = {}",
            s.name,
            p.l2_relative,
            p.time
        );
        assert!(
            p.max_relative <= max,
            "{}: max {} at t = {}",
            s.name,
            p.max_relative,
            p.time
        );
    }
}

/// A small heat case: 10 x 10 particles, alpha = 1 (stable step 1.44e-3), 35 steps.
pub const HEAT: &str = r#"name = "small-heat"
physics = "heat"

[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]

[particles]
dx = 0.1

[boundary.bottom]
type = "dirichlet"
temperature = 1.0

[material]
density = 1.0

[time]
end = 0.05
"#;

fn parse(text: &str, origin: &str, base: &[&str], sets: &[&str]) -> Case {
    let overrides: Vec<Override> = base
        .iter()
        .chain(sets)
        .map(|s| Override::parse(s).unwrap())
        .collect();
    Case::parse(text, origin, &overrides).unwrap()
}

/// `HEAT` with overrides.
pub fn heat_case(sets: &[&str]) -> Case {
    parse(HEAT, "small-heat", &[], sets)
}

/// The bundled Poiseuille flow at 10 x 20 particles, to t = 0.03 (96 steps), VTK every 0.01
/// and the exact profile at 0.01.
pub fn fluid_case(sets: &[&str]) -> Case {
    let text = sph::base::bundled::Bundled::find("poiseuille")
        .unwrap()
        .text;
    let base = [
        "particles.dx=5e-5",
        "analytic.times=[0.01]",
        "time.end=0.03",
        "output.interval=0.01",
    ];
    parse(text, "poiseuille", &base, sets)
}

/// Runs a case quietly with its outputs in `dir`.
pub fn run_in_dir(case: &Case, dir: &std::path::Path) -> sph::Result<Summary> {
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    sph::run(case, &options)
}

/// Layered heat cases (tests/heat_materials.rs, tests/conjugate_heat.rs): the walls at
/// `t_left` left of x = 0 and at `t_right` right of x = `right`, 5 dx deep, `height` high.
pub fn end_walls(t_left: f64, t_right: f64, right: f64, height: f64, dx: f64) -> String {
    format!(
        "[[body]]\nname = \"left\"\nkind = \"wall\"\ntemperature = {t_left}\n\
         shape = {{ type = \"box\", min = [{}, 0.0], max = [0.0, {height}] }}\n\
         [[body]]\nname = \"right\"\nkind = \"wall\"\ntemperature = {t_right}\n\
         shape = {{ type = \"box\", min = [{right}, 0.0], max = [{}, {height}] }}\n",
        -5.0 * dx,
        right + 5.0 * dx
    )
}

/// (L2, interface) errors of a layered heat case.
pub fn layer_errors(s: &Summary) -> (f64, f64) {
    let e = s.error.as_ref().expect("an exact solution");
    (e.l2_relative, e.interface_relative.expect("interfaces"))
}

/// `sph check` on a case text written to a temporary file: its exit status and its stderr,
/// which never reports a panic.
pub fn sph_check(text: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code(), stderr)
}

/// The rows of observer `name`'s CSV in run folder `dir`, t first.
pub fn observer_rows(dir: &std::path::Path, name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("observers").join(format!("{name}.csv"))).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}
