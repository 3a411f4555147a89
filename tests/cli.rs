//! The command line contract (docs/case-format.md, Exit status): exit status 0 done, 1 run
//! failed, 2 bad input, one clear message naming the key, never a panic.

use std::path::Path;
use std::process::{Command, Output};

fn sph(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the sph binary runs")
}

const CASE: &str = r#"name = "small"
physics = "heat"

[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]

[particles]
dx = 0.1

[boundary.bottom]
type = "dirichlet"
temperature = 1.0

[time]
end = 0.05

[analytic]
solution = "none"
"#;

fn write_case(dir: &Path, text: &str) -> String {
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// Runs and expects exit 2 with every `needles` in stderr and no panic.
fn bad_input(args: &[&str], dir: &Path, needles: &[&str]) {
    let out = sph(args, dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in: {err}");
    }
}

#[test]
fn a_run_writes_the_contract_files() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), CASE);
    let out = sph(&["run", &case, "--out", "o", "--quiet"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o = dir.path().join("o");
    let csv = std::fs::read_to_string(o.join("final.csv")).unwrap();
    // Contract v2: the body column follows T; a v1 case names its bodies material and boundary.
    assert!(csv.starts_with("id,kind,x,y,vx,vy,rho,p,T,body\n"));
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.ends_with(",material") || l.ends_with(",boundary"))
    );
    // 10 x 10 material; ghosts mirror the two rows within the support (2.4 dx) of each side.
    assert_eq!(csv.lines().count(), 1 + 14 * 14);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("summary.json")).unwrap()).unwrap();
    for key in [
        "name",
        "physics",
        "dimension",
        "particles",
        "steps",
        "time",
        "wall_seconds",
        "particle_steps_per_second",
        "steady",
        "residual",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(json["particles"]["material"], 100);
    assert_eq!(json["time"], 0.05);
    assert!(o.join("small.pvd").exists());
    assert!(o.join("small_000000.vtu").exists());
    assert!(o.join("small_000001.vtu").exists());
}

#[test]
fn default_output_folder_is_out_name() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), CASE);
    let out = sph(
        &["run", &case, "--quiet", "--set", "output.vtk=false"],
        dir.path(),
    );
    assert!(out.status.success());
    assert!(dir.path().join("out/small/final.csv").exists());
}

#[test]
fn check_prints_the_estimates_and_runs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), CASE);
    let out = sph(&["check", &case, "--set", "particles.dx=0.05"], dir.path());
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("particles") && s.contains("dt =") && s.contains("steps"),
        "{s}"
    );
    assert!(s.contains("400 material"), "{s}");
    assert!(!dir.path().join("out").exists());
}

#[test]
fn cases_lists_the_bundled_cases() {
    let dir = tempfile::tempdir().unwrap();
    let out = sph(&["cases"], dir.path());
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("cases/heat-plate.toml") && s.contains("cases/heat-source.toml"));
}

#[test]
fn bad_case_files_exit_2_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bad_input(&["run", "missing.toml"], d, &["missing.toml"]);
    let case = write_case(d, &CASE.replace("dx = 0.1", "dx = 0.1 0.2"));
    bad_input(&["run", &case], d, &["line 9"]);
    let case = write_case(d, &CASE.replace("dx = 0.1", "dxx = 0.1"));
    bad_input(&["run", &case], d, &["dxx", "did you mean `dx`?"]);
    let case = write_case(d, &CASE.replace("dx = 0.1", "dx = \"fine\""));
    bad_input(&["run", &case], d, &["line 9", "column", "string"]);
    let case = write_case(
        d,
        &CASE.replace("physics = \"heat\"", "physics = \"plasma\""),
    );
    bad_input(&["check", &case], d, &["plasma", "heat", "fluid"]);
    let case = write_case(d, &CASE.replace("[time]\nend = 0.05\n", ""));
    bad_input(&["check", &case], d, &["time"]);
}

#[test]
fn bad_values_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let case = write_case(d, CASE);
    for (set, needle) in [
        ("particles.dx=-0.1", "particles.dx"),
        ("particles.dx=0.3", "whole multiple of dx"),
        ("domain.min=[1.0, 0.0]", "min[0]"),
        ("domain.max=[1.0, 1.0, 1.0]", "domain.max"),
        ("boundary.left.type=periodic", "both opposite sides"),
        ("boundary.top.type=wall", "boundary.top.type"),
        (
            "boundary.bottom.velocity=[1.0, 0.0]",
            "boundary.bottom.velocity",
        ),
        ("material.conductivity=0", "material.conductivity"),
        ("time.cfl=-1", "time.cfl"),
        (
            "time.integrator=verlet",
            "time.integrator: the fluid's step",
        ),
        ("time.integrator=leapfrog", "time.integrator"),
        ("analytic.solution=couette", "physics = \"fluid\""),
        ("analytic.solution=plate", "dirichlet"),
        ("particles.h_ratio=abc", "particles.h_ratio"),
        ("particles.kernel=gaussian", "particles.kernel"),
        ("particles.scheme=magic", "particles.scheme"),
        (
            "particles.viscous_laplacian=second-order",
            "needs particles.scheme = \"fpm\" or \"dfpm\"",
        ),
        (
            "particles.viscous_laplacian=exact",
            "particles.viscous_laplacian",
        ),
        ("particles.boundary_layers=1", "particles.boundary_layers"),
        ("physics.x=1", "physics"),
    ] {
        bad_input(&["check", &case, "--set", set], d, &[needle]);
    }
}

#[test]
fn bad_command_lines_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let case = write_case(d, CASE);
    bad_input(&["run", &case, "--set", "particles.dx"], d, &["KEY=VALUE"]);
    bad_input(&["run", &case, "--threads", "0"], d, &["--threads"]);
    bad_input(&["run", &case, "--bogus"], d, &["--bogus"]);
    bad_input(&["fly"], d, &["fly"]);
    bad_input(&["validate", "no-such-case"], d, &["no-such-case"]);
}

#[test]
fn an_unstable_run_exits_1_and_keeps_the_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let case = write_case(d, CASE);
    // alpha = 1: the stable step is 0.1 h^2 = 1.44e-3 and the march blows up near 0.0053;
    // 0.05 overflows within a few hundred steps.
    let out = sph(
        &[
            "run",
            &case,
            "--out",
            "o",
            "--quiet",
            "--set",
            "material.density=1.0",
            "--set",
            "time.dt=0.05",
            "--set",
            "time.end=50.0",
        ],
        d,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("exceeds the stable step"), "{err}");
    assert!(
        err.contains("unstable at step") && err.contains("temperature"),
        "{err}"
    );
    let failed = std::fs::read_to_string(d.join("o/failed.csv")).unwrap();
    for line in failed.lines().skip(1) {
        // T is the column before `body`.
        let t: f64 = line.rsplit(',').nth(1).unwrap().parse().unwrap();
        assert!(t.is_finite(), "failed.csv holds a non-finite value: {line}");
    }
}

#[test]
fn validate_prints_a_table_and_passes() {
    let dir = tempfile::tempdir().unwrap();
    // water-on-plate's plate, 4 spacings thick, is thinner than the support at 2 dx: it is
    // skipped when it is set up, and the others still run.
    let out = sph(
        &[
            "validate",
            "--quick",
            "heat-plate",
            "water-on-plate",
            "couette",
        ],
        dir.path(),
    );
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{s}");
    assert!(
        s.contains("heat-plate") && s.contains("couette") && s.contains("ok"),
        "{s}"
    );
    assert!(!s.contains("FAIL"));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("water-on-plate: skipped in --quick mode"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn bench_reports_throughput_and_peak_memory_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = sph(
        &[
            "bench",
            "--quick",
            "--json",
            "--particle-steps",
            "2e4",
            "heat-2d-1e3",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let results: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &results[0];
    assert_eq!(r["name"], "heat-2d-1e3");
    assert!(r["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    let (held, peak) = (
        r["bytes_per_particle"].as_f64().unwrap(),
        r["peak_bytes_per_particle"].as_f64().unwrap(),
    );
    // The peak includes the set-up and every array the simulation holds.
    assert!(
        peak >= held && peak < 100.0 * held,
        "held {held}, peak {peak}"
    );
}
