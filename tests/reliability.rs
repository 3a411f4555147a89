//! Issue 7: results independent of the thread count, failures that stop loudly with the last
//! good state on disk, and output folders that cannot be written.

use crate::common;

use std::process::Command;

use common::{HEAT, fluid_case, heat_case, run_in_dir};
use sph::Error;

fn final_csv(case: &sph::Case, threads: usize) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_in_dir(case, dir.path()).unwrap());
    std::fs::read(dir.path().join("final.csv")).unwrap()
}

#[test]
fn the_final_state_does_not_depend_on_the_thread_count() {
    // Jitter makes every neighbour sum distinct, so a reordered sum would show in the last bit.
    for case in [
        heat_case(&["particles.jitter=0.2"]),
        fluid_case(&["particles.jitter=0.2", "time.end=0.02"]),
    ] {
        let one = final_csv(&case, 1);
        for threads in [2, 3] {
            assert!(
                one == final_csv(&case, threads),
                "{}: final.csv differs between 1 and {threads} threads",
                case.name
            );
        }
    }
}

/// Runs a case expected to go unstable; returns the message and checks failed.csv.
fn unstable(case: &sph::Case) -> String {
    let dir = tempfile::tempdir().unwrap();
    let e = run_in_dir(case, dir.path()).unwrap_err();
    assert_eq!(e.exit_code(), 1);
    let Error::Unstable {
        saved: Some(ref saved),
        ..
    } = e
    else {
        panic!("expected an instability with its last good state, got {e}");
    };
    assert_eq!(saved, &dir.path().join("failed.csv"));
    let failed = std::fs::read_to_string(saved).unwrap();
    assert!(failed.starts_with("id,kind,x,y,vx,vy,rho,p,T,body\n"));
    for line in failed.lines().skip(1) {
        // Every number: the columns between kind and body.
        let columns: Vec<&str> = line.split(',').collect();
        for value in &columns[2..columns.len() - 1] {
            let v: f64 = value.parse().unwrap();
            assert!(v.is_finite(), "failed.csv holds a non-finite value: {line}");
        }
    }
    let message = e.to_string();
    for field in [
        "unstable at step",
        "(t = ",
        "particle ",
        "hint: ",
        "failed.csv",
    ] {
        assert!(message.contains(field), "no {field:?} in: {message}");
    }
    message
}

#[test]
fn heat_far_above_the_step_limit_overflows_the_temperature() {
    // alpha = 1: the stable step is 1.44e-3 and the march blows up near 5.3e-3.
    let m = unstable(&heat_case(&["time.dt=0.05", "time.end=50.0"]));
    assert!(
        m.contains("has temperature inf") || m.contains("has temperature NaN"),
        "{m}"
    );
    assert!(m.contains("reduce time.dt"), "{m}");
}

#[test]
fn a_tiny_sound_speed_with_a_huge_step_compresses_the_fluid() {
    let m = unstable(&fluid_case(&[
        "material.sound_speed=1e-8",
        "time.dt=0.01",
        "time.end=10.0",
    ]));
    assert!(m.contains("has density rho/rho0 = "), "{m}");
    assert!(m.contains("raise material.sound_speed"), "{m}");
}

#[test]
fn a_huge_body_force_pushes_particles_through_a_wall() {
    let m = unstable(&fluid_case(&[
        "analytic.solution=none",
        "forces.body=[0.0, -1e3]",
        "time.dt=1e-3",
        "time.end=1.0",
    ]));
    assert!(m.contains("left the domain through axis 1"), "{m}");
    assert!(m.contains("at step 1 "), "{m}");
}

#[test]
fn an_overflowing_force_gives_non_finite_velocities() {
    // 1e300 m/s^2 overflows the first kick-drift: inf - inf = NaN in the velocity.
    let m = unstable(&fluid_case(&[
        "analytic.solution=none",
        "forces.body=[1e300, 1e300]",
        "time.dt=1e-3",
        "time.end=1.0",
    ]));
    assert!(m.contains("has position/velocity"), "{m}");
    assert!(m.contains("NaN") || m.contains("inf"), "{m}");
}

#[test]
fn an_output_folder_that_cannot_be_created_exits_1_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("case.toml"), HEAT).unwrap();
    std::fs::write(d.join("a_file"), "not a folder").unwrap();
    // Root ignores permission bits, so make creation fail with a path under a regular file.
    for out in ["a_file/sub", "/proc/sph-cannot-write-here"] {
        let run = Command::new(env!("CARGO_BIN_EXE_sph"))
            .args(["run", "case.toml", "--quiet", "--out", out])
            .current_dir(d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{out}: {err}");
        assert!(
            err.contains(out) && !err.contains("panicked"),
            "{out}: {err}"
        );
    }
}

#[test]
fn a_file_that_cannot_be_written_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let blocked = dir.path().join("final.csv");
    std::fs::write(dir.path().join("x"), "").unwrap();
    let e = sph::output::write_atomic(&dir.path().join("x/f.csv"), b"1").unwrap_err();
    assert_eq!(e.exit_code(), 1);
    assert!(e.to_string().contains("x/.f.csv.tmp"), "{e}");
    // A folder where the file should go cannot be replaced by it.
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("keep"), "").unwrap();
    let e = sph::output::write_atomic(&blocked, b"1").unwrap_err();
    assert_eq!(e.exit_code(), 1);
    assert!(e.to_string().contains("final.csv"), "{e}");
}
