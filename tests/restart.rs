//! Checkpoint and restart: a resumed run writes the same files, bit for bit, as one that was
//! never stopped; bad checkpoints and bad resumes are clear input errors.

use crate::common;

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use common::{HEAT, fluid_case, heat_case, run_in_dir};
use sph::case::Override;
use sph::run::checkpoint::{Checkpoint, FILE_NAME};
use sph::{Error, RunOptions};

fn options(dir: &Path, interrupt: bool) -> RunOptions {
    RunOptions {
        out_dir: Some(dir.to_path_buf()),
        quiet: true,
        interrupt: Some(Arc::new(AtomicBool::new(interrupt))),
    }
}

fn resume(dir: &Path, sets: &[&str]) -> sph::Result<sph::output::summary::Summary> {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    sph::resume(dir, &o, &options(dir, false))
}

/// Every output file but summary.json (it holds wall-clock times) is the same in both folders.
fn assert_same_outputs(a: &Path, b: &Path) {
    let mut names: Vec<_> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "summary.json" && n != FILE_NAME)
        .collect();
    names.sort();
    assert!(names.contains(&"final.csv".to_string()), "{names:?}");
    for n in &names {
        if a.join(n).is_dir() {
            // observers/, vtk/: the same files too.
            for e in std::fs::read_dir(a.join(n)).unwrap() {
                let file = Path::new(n).join(e.unwrap().file_name());
                let (x, y) = (
                    std::fs::read(a.join(&file)).unwrap(),
                    std::fs::read(b.join(&file)),
                );
                assert!(
                    Ok(x) == y.map_err(|_| ()),
                    "{file:?} differs after the restart"
                );
            }
            continue;
        }
        let (x, y) = (std::fs::read(a.join(n)).unwrap(), std::fs::read(b.join(n)));
        assert!(Ok(x) == y.map_err(|_| ()), "{n} differs after the restart");
    }
}

#[test]
fn an_interrupted_fluid_run_resumes_to_the_same_bits() {
    let case = fluid_case(&[]);
    let (straight, stopped) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let whole = run_in_dir(&case, straight.path()).unwrap();
    // The flag is already up: the run stops after its first step and checkpoints there.
    let e = sph::run(&case, &options(stopped.path(), true)).unwrap_err();
    assert_eq!(e.exit_code(), 130);
    let Error::Interrupted {
        step, checkpoint, ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!((*step, checkpoint), (1, &stopped.path().join(FILE_NAME)));
    let resumed = resume(stopped.path(), &[]).unwrap();
    assert_eq!((resumed.steps, resumed.time), (whole.steps, whole.time));
    assert_eq!(
        resumed.error.unwrap().l2_relative,
        whole.error.unwrap().l2_relative
    );
    assert_eq!(resumed.max_density_deviation, whole.max_density_deviation);
    assert_same_outputs(straight.path(), stopped.path());
}

/// Runs to `early_end` with checkpoints every `every`, resumes from the last one to `end` and
/// compares with a straight run to `end`. Returns the checkpoint resumed from.
fn extend(make: fn(&[&str]) -> sph::Case, every: &str, early_end: &str, end: &str) -> Checkpoint {
    let (straight, first) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run_in_dir(&make(&[every, end]), straight.path()).unwrap();
    run_in_dir(&make(&[every, early_end]), first.path()).unwrap();
    let c = Checkpoint::read(first.path()).unwrap();
    resume(first.path(), &[end]).unwrap();
    assert_same_outputs(straight.path(), first.path());
    c
}

#[test]
fn a_periodic_checkpoint_resumes_with_a_later_end_to_the_same_bits() {
    let every = "output.checkpoint_interval=0.02";
    // Heat: stops at 0.03; its last checkpoint is the first step past 0.02 (dt = 1.44e-3).
    let c = extend(heat_case, every, "time.end=0.03", "time.end=0.05");
    assert!(
        c.state.time >= 0.02 && c.state.time < 0.0215,
        "{}",
        c.state.time
    );
    // Fluid: the checkpoint past 0.015 already holds a VTK snapshot and the profile at 0.01;
    // the early end 0.02 is an output time of both runs, so both take the same steps.
    let every = "output.checkpoint_interval=0.015";
    let c = extend(fluid_case, every, "time.end=0.02", "time.end=0.03");
    assert!(
        c.state.time >= 0.015 && c.state.time < 0.016,
        "{}",
        c.state.time
    );
    assert_eq!(c.record.profiles.len(), 1);
    assert_eq!(c.record.snapshots.len(), 2);
}

/// `fluid_case` driven hard (as tests/reorder.rs): lists rebuilt every few steps.
fn fast_fluid(sets: &[&str]) -> sph::Case {
    let mut all = vec!["forces.body=[1.25, 0.0]", "material.sound_speed=0.125"];
    all.extend_from_slice(sets);
    fluid_case(&all)
}

#[test]
fn a_fluid_run_that_rebuilds_its_lists_resumes_to_the_same_bits() {
    // The checkpoint falls between two rebuilds: lists rebuilt at the resumed positions would
    // hold other candidates than the original's, and the sums would differ in the last bits.
    let c = extend(
        fast_fluid,
        "output.checkpoint_interval=0.0047",
        "time.end=0.01",
        "time.end=0.02",
    );
    let x = c.state.field("x").unwrap();
    assert_eq!(c.state.list_positions.len(), x.len());
    assert!(
        c.state.list_positions != x,
        "the lists were built at the checkpoint's step: the test shows nothing"
    );
}

#[test]
fn a_resume_may_change_only_the_end_and_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let e = resume(d, &[]).unwrap_err();
    assert!(e.to_string().contains("cannot read checkpoint"), "{e}");
    sph::run(&heat_case(&[]), &options(d, true)).unwrap_err();
    let e = resume(d, &["material.density=2.0"]).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("--set material.density"), "{e}");
    // the loss threshold may move: it changes no step already taken
    let e = resume(d, &["particles.max_lost=1.5"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("max_lost = 1.5") && !e.contains("may change only"),
        "{e}"
    );
    let e = resume(d, &["time.end=1e-9"]).unwrap_err();
    assert!(e.to_string().contains("past time.end"), "{e}");
    let e = resume(d, &["output.interval=-1.0"]).unwrap_err();
    assert!(e.to_string().contains("output.interval"), "{e}");
    resume(d, &["output.vtk=false"]).unwrap();
}

#[test]
fn a_checkpoint_from_another_case_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sph::run(&heat_case(&[]), &options(d, true)).unwrap_err();
    // The same state under a finer case: the particle counts no longer match.
    let mut c = Checkpoint::read(d).unwrap();
    c.source.overrides = vec![Override::parse("particles.dx=0.05").unwrap()];
    c.write(d).unwrap();
    let e = resume(d, &[]).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(
        e.to_string()
            .contains("does not fit this case (576 particles in 2D)"),
        "{e}"
    );
}

fn sph(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn ctrl_c_checkpoints_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("case.toml"), HEAT).unwrap();
    // Far more steps than the test waits for.
    let child = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["run", "case.toml", "--out", "o", "--quiet"])
        .args(["--set", "time.end=1e6", "--set", "output.vtk=true"])
        .current_dir(d)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first snapshot is written after the handler is installed.
    let started = Instant::now();
    while !d.join("o/small-heat_000000.vtu").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted at step") && err.contains("sph resume"),
        "{err}"
    );
    let o = d.join("o");
    let c = Checkpoint::read(&o).unwrap();
    assert!(c.state.steps > 0 && c.source.text == HEAT);
    // Continue to just past the checkpoint: one more step.
    let end = format!("time.end={:?}", c.state.time + 1e-3);
    let out = sph(
        &["resume", "o", "--quiet", "--threads", "1", "--set", &end],
        d,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = std::fs::read_to_string(o.join("summary.json")).unwrap();
    assert!(
        summary.contains(&format!("\"steps\": {}", c.state.steps + 1)),
        "{summary}"
    );
}

#[test]
fn broken_checkpoints_exit_2_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("o")).unwrap();
    let out = sph(&["resume", "o"], d);
    assert_eq!(out.status.code(), Some(2));
    sph::run(&heat_case(&[]), &options(&d.join("o"), true)).unwrap_err();
    let path = d.join("o").join(FILE_NAME);
    let good = std::fs::read(&path).unwrap();
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 1;
    // A checkpoint of format 2 (fixed-width fields, before postcard) under its own header.
    let mut older = good.clone();
    older[8..12].copy_from_slice(&2u32.to_le_bytes());
    let older_message = format!(
        "written by an older sph (format 2); this build reads format {}: rerun the case",
        sph::run::checkpoint::FORMAT_VERSION
    );
    for (bytes, needle) in [
        (good[..good.len() - 3].to_vec(), "truncated"),
        (flipped, "checksum"),
        (older, older_message.as_str()),
        (b"garbage".to_vec(), "not an sph checkpoint"),
    ] {
        std::fs::write(&path, bytes).unwrap();
        let out = sph(&["resume", "o"], d);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains(needle) && err.contains("checkpoint.bin"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// Bundled case `name` with the overrides `first`, then `sets`.
fn bundled_case(name: &str, first: &[&str], sets: &[&str]) -> sph::Case {
    let text = sph::base::bundled::Bundled::find(name).unwrap().text;
    let o: Vec<Override> = first
        .iter()
        .chain(sets)
        .map(|s| Override::parse(s).unwrap())
        .collect();
    sph::Case::parse(text, name, &o).unwrap()
}

/// The bundled oscillating plate, short, with `sets`.
fn plate_case(sets: &[&str]) -> sph::Case {
    bundled_case("oscillating-plate", &["output.interval=0.01"], sets)
}

#[test]
fn an_elastic_run_resumes_to_the_same_bits() {
    // The stresses and accelerations are rebuilt from the restored positions.
    let c = extend(
        plate_case,
        "output.checkpoint_interval=0.015",
        "time.end=0.02",
        "time.end=0.03",
    );
    assert!(
        c.state.time >= 0.015 && c.state.time < 0.016,
        "{}",
        c.state.time
    );
}

/// The bundled floating box, coarse and short, with `sets`.
fn float_case(sets: &[&str]) -> sph::Case {
    bundled_case(
        "floating-box",
        &["particles.dx=0.05", "output.interval=0.05"],
        sets,
    )
}

#[test]
fn a_rigid_body_resumes_to_the_same_bits() {
    // The box's motion (centre, velocity, rotation, angular momentum, the fluid's force) is in
    // the checkpoint's wall motion.
    let c = extend(
        float_case,
        "output.checkpoint_interval=0.06",
        "time.end=0.1",
        "time.end=0.15",
    );
    assert!(
        c.state.time >= 0.06 && c.state.time < 0.07,
        "{}",
        c.state.time
    );
    assert_eq!(c.state.wall_motion.len(), 1 + 3 * 3 + 3 * 2 + 15);
}
