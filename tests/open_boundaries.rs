//! Issue 14, item 2: open boundaries. A channel fed by a parabolic inflow and drained at
//! p = 0 carries the inflow's flux with the Poiseuille profile; particles come in with fresh
//! ids and leave counted as removed; restarts and thread counts keep the bits; bad buffers are
//! input errors naming the body.

use crate::common;

use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use common::run_in_dir;
use sph::case::Override;
use sph::{Case, RunOptions, Simulation};

/// A 2D channel 0.6 x 0.2 between walls that run on along the buffers, a parabolic inflow
/// (U_max = 1.5, U_mean = 1) on the left and an outflow at p = 0 on the right: Re = U_mean H
/// / nu = 20. The fluid starts with the inflow's profile.
const CHANNEL: &str = r#"name = "open-channel"

[domain]
min = [0.0, 0.0]
max = [0.6, 0.2]

[particles]
dx = 0.01

[material]
density = 1.0
kinematic_viscosity = 0.01
sound_speed = 10.0

[time]
end = 1.0

[output]
vtk = false

[initial]
velocity = ["6*y*(0.2 - y)/0.2^2", "0"]

[[body]]
name = "water"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0], max = [0.6, 0.2] }

[[body]]
name = "channel"
kind = "wall"
container = true
open = ["left", "right"]
shape = { type = "box", min = [-0.05, 0.0], max = [0.65, 0.2] }

[[body]]
name = "inlet"
kind = "inflow"
shape = { type = "box", min = [-0.05, 0.0], max = [0.0, 0.2] }
velocity = ["6*y*(0.2 - y)/0.2^2", "0"]

[[body]]
name = "outlet"
kind = "outflow"
shape = { type = "box", min = [0.6, 0.0], max = [0.65, 0.2] }
pressure = 0.0
"#;

fn channel(sets: &[&str]) -> Case {
    parse(CHANNEL, sets)
}

fn parse(text: &str, sets: &[&str]) -> Case {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Case::parse(text, "open-channel", &o).unwrap()
}

/// The channel with its outflow non-reflecting (`body.non_reflecting`).
fn non_reflecting_channel() -> String {
    CHANNEL.replace(
        "pressure = 0.0\n",
        "pressure = 0.0\nnon_reflecting = true\n",
    )
}

/// The channel's mean pressure in 12 slabs 0.05 long at t = 0.25 s, from the Poiseuille
/// start with, if `pulse`, a velocity pulse 0.05 exp(-((x - 0.3) / 0.05)^2) m/s along x added:
/// two sound waves of about rho0 c0 0.025 = 0.25 Pa, one running to each end.
fn slab_pressures(text: &str, pulse: bool) -> Vec<f64> {
    let profile = "velocity = [\"6*y*(0.2 - y)/0.2^2\", \"0\"]\n\n[[body]]\nname = \"water\"";
    let pulsed = "velocity = [\"6*y*(0.2 - y)/0.2^2 + 0.05*exp(-((x - 0.3)/0.05)^2)\", \"0\"]\n\n[[body]]\nname = \"water\"";
    assert!(text.contains(profile));
    let text = if pulse {
        text.replace(profile, pulsed)
    } else {
        text.to_string()
    };
    let case = parse(&text, &["time.end=0.25"]);
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let dt = sph::solver::integrate::stable_dt(&case);
    while sim.time < 0.25 - 0.5 * dt {
        sim.advance(dt).unwrap();
    }
    let p = &sim.particles;
    let mut slabs = [(0.0, 0usize); 12];
    for i in 0..p.n_material {
        let slab = &mut slabs[((p.x[i][0] / 0.05) as usize).min(11)];
        slab.0 += p.p[i];
        slab.1 += 1;
    }
    slabs.iter().map(|(sum, n)| sum / *n as f64).collect()
}

/// The mean square, over the slabs, of the pressure the pulse leaves in the channel at
/// t = 0.25 s: the pulsed run's slab pressures less those of the same run without it.
fn pulse_left_in(text: &str) -> f64 {
    let (pulsed, plain) = (slab_pressures(text, true), slab_pressures(text, false));
    pulsed
        .iter()
        .zip(&plain)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / 12.0
}

#[test]
fn a_non_reflecting_outflow_lets_a_sound_wave_out() {
    let held = pulse_left_in(CHANNEL);
    let open = pulse_left_in(&non_reflecting_channel());
    eprintln!(
        "mean square pressure left by the pulse at t = 0.25 s: {held:.3e} Pa^2 held at p = 0, {open:.3e} non-reflecting"
    );
    // Held at p = 0, the outflow sends the waves back (inverted), the inflow again (upright):
    // after four crossings of the channel at c0 they are still in it, damped by the scheme.
    assert!(
        held > 1e-4,
        "no pulse left in the held channel: {held:.3e} Pa^2"
    );
    // Let out, each leaves at its first arrival at the outflow (the one running upstream
    // after its reflection at the inflow), by t = 0.09 s.
    assert!(
        open < 0.02 * held,
        "{open:.3e} Pa^2 left against {held:.3e} held"
    );
}

#[test]
fn a_channel_carries_the_inflow_flux_with_the_poiseuille_profile() {
    let case = channel(&[]);
    let (h, u_max, dx) = (0.2, 1.5, 0.01);
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let dt = sph::solver::integrate::stable_dt(&case);
    let start = sim.particles.n_material;
    let (mut flux, mut samples) = (0.0, 0);
    // Profile mid-channel: u summed per lattice row of the slab 0.25 <= x < 0.35.
    let rows = 20;
    let mut profile = vec![(0.0, 0usize); rows];
    let mut counts = Vec::new();
    while sim.time < 1.0 - 0.5 * dt {
        sim.advance(dt).unwrap();
        if sim.time >= 0.5 && sim.steps.is_multiple_of(10) {
            let p = &sim.particles;
            // The mass flux per unit depth: sum m v_x over the slab 0.1 <= x < 0.5, over its length.
            let slab = (0..p.n_material)
                .filter(|&i| (0.1..0.5).contains(&p.x[i][0]))
                .map(|i| p.mass[i] * p.v[i][0])
                .sum::<f64>()
                / 0.4;
            flux += slab;
            samples += 1;
            for i in 0..p.n_material {
                if (0.25..0.35).contains(&p.x[i][0]) {
                    let row = ((p.x[i][1] / dx).floor() as usize).min(rows - 1);
                    profile[row].0 += p.v[i][0];
                    profile[row].1 += 1;
                }
            }
            counts.push(p.n_material);
        }
    }
    let flux = flux / samples as f64;
    // The inflow's: rho0 times the integral of the profile, 2/3 U_max H.
    let prescribed = 2.0 / 3.0 * u_max * h;
    let flux_error = (flux / prescribed - 1.0).abs();
    let mut worst: f64 = 0.0;
    for (row, (sum, count)) in profile.iter().enumerate() {
        let y = (row as f64 + 0.5) * dx;
        let exact = 4.0 * u_max * y * (h - y) / (h * h);
        worst = worst.max((sum / *count as f64 - exact).abs() / u_max);
    }
    let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    let (created, removed) = (sim.created(), sim.removed());
    eprintln!(
        "flux {flux:.5} (prescribed {prescribed:.5}, {:.2} %), profile max |u - u_P| / U_max {:.2} %, fluid particles {start} at the start, {lo}..{hi} over t in [0.5, 1], created {created}, removed {removed}",
        100.0 * flux_error,
        100.0 * worst
    );
    assert!(flux_error < 0.03, "flux {flux} against {prescribed}");
    assert!(worst < 0.04, "profile off Poiseuille by {worst} U_max");
    assert!(
        (hi - lo) as f64 / (start as f64) < 0.03,
        "the fluid count drifts: {lo}..{hi}"
    );
    // About U_mean H / dx^2 = 2000 particles a second come in and go out.
    assert!((1800..2200).contains(&created), "{created}");
    assert!(
        (created as f64 - removed as f64).abs() < 0.03 * created as f64,
        "created {created}, removed {removed}"
    );
    assert_eq!(sim.lost.len(), 0);
}

#[test]
fn created_particles_take_fresh_ids_and_the_removed_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let s = run_in_dir(&channel(&["time.end=0.1"]), dir.path()).unwrap();
    let initial = Simulation::<2>::new(&channel(&[])).unwrap().particles.len();
    let text = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    let ids: Vec<usize> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "final.csv in id order");
    assert_eq!(ids.len(), s.particles.total);
    // Ids past the case's particles are created ones; some of the case's have left.
    let fresh = ids.iter().filter(|&&id| id >= initial).count();
    assert!(fresh > 100, "{fresh} created particles in final.csv");
    assert!(
        ids.len() < initial + fresh,
        "none of the case's particles left"
    );
    assert_eq!(s.particles.lost, 0);
    assert!(s.particles.removed > 100, "{:?}", s.particles);
    // What left is what is missing.
    assert_eq!(ids.len() + s.particles.removed, initial + fresh);
    // Created particles that crossed the inlet's face are fluid of body `inlet`.
    assert!(
        text.lines()
            .any(|l| l.contains(",fluid,") && l.ends_with(",inlet")),
        "no fluid particle came in through the inlet"
    );
    let summary = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    assert!(summary.contains("\"removed\": "), "{summary}");
}

#[test]
fn an_open_channel_resumes_to_the_same_bits_and_ignores_the_thread_count() {
    let every = "output.checkpoint_interval=0.02";
    let (straight, first) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run_in_dir(&channel(&[every, "time.end=0.06"]), straight.path()).unwrap();
    run_in_dir(&channel(&[every, "time.end=0.03"]), first.path()).unwrap();
    let c = sph::run::checkpoint::Checkpoint::read(first.path()).unwrap();
    let open = c.state.open.as_ref().expect("the open boundaries' state");
    assert!(open.created > 0 && open.removed > 0, "{open:?}");
    let options = RunOptions {
        out_dir: Some(first.path().to_path_buf()),
        quiet: true,
        interrupt: Some(Arc::new(AtomicBool::new(false))),
    };
    sph::resume(
        first.path(),
        &[Override::parse("time.end=0.06").unwrap()],
        &options,
    )
    .unwrap();
    let read = |d: &std::path::Path| std::fs::read(d.join("final.csv")).unwrap();
    assert!(
        read(straight.path()) == read(first.path()),
        "final.csv differs after the restart"
    );

    let on = |threads: usize| {
        let dir = tempfile::tempdir().unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| run_in_dir(&channel(&["time.end=0.03"]), dir.path()).unwrap());
        read(dir.path())
    };
    assert!(on(1) == on(2), "final.csv differs between 1 and 2 threads");

    // A non-reflecting outflow's state is part of the checkpoint.
    let text = non_reflecting_channel();
    let (straight, first) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run_in_dir(&parse(&text, &[every, "time.end=0.06"]), straight.path()).unwrap();
    run_in_dir(&parse(&text, &[every, "time.end=0.03"]), first.path()).unwrap();
    let c = sph::run::checkpoint::Checkpoint::read(first.path()).unwrap();
    let open = c.state.open.as_ref().expect("the open boundaries' state");
    assert!(
        open.characteristic[1].is_some(),
        "{:?}",
        open.characteristic
    );
    sph::resume(
        first.path(),
        &[Override::parse("time.end=0.06").unwrap()],
        &options,
    )
    .unwrap();
    assert!(
        read(straight.path()) == read(first.path()),
        "final.csv differs after the restart with a non-reflecting outflow"
    );
}

/// `sph check` on the channel with one key changed: its exit status and stderr.
fn check(replace: &str, with: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    assert!(CHANNEL.contains(replace), "{replace}");
    std::fs::write(&path, CHANNEL.replace(replace, with)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_open_boundaries_exit_2_naming_the_key() {
    let (code, e) = check(
        r#"velocity = ["6*y*(0.2 - y)/0.2^2", "0"]
"#,
        r#"velocity = ["6*y*(0.2 - y/0.2^2", "0"]
"#,
    );
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("body `inlet`: velocity[0]"), "{e}");

    // A periodic side: the buffers across x, with x periodic.
    let (code, e) = check(
        "[material]",
        "[boundary.left]\ntype = \"periodic\"\n[boundary.right]\ntype = \"periodic\"\n\n[material]",
    );
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("body[2] (`inlet`") && e.contains("boundary.left, which is periodic"),
        "{e}"
    );

    // Thinner than the support (2 h = 2.4 dx: 3 layers).
    let (code, e) = check(
        "min = [-0.05, 0.0], max = [0.0, 0.2] }\nvelocity",
        "min = [-0.02, 0.0], max = [0.0, 0.2] }\nvelocity",
    );
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("body[2] (`inlet`") && e.contains("needs at least 3"),
        "{e}"
    );

    // Outside two sides at once (a corner), and overlapping the domain.
    let (code, e) = check(
        "min = [0.6, 0.0], max = [0.65, 0.2]",
        "min = [0.6, 0.2], max = [0.65, 0.25]",
    );
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("body[3] (`outlet`") && e.contains("exactly one side"),
        "{e}"
    );
    let (code, e) = check(
        "min = [0.6, 0.0], max = [0.65, 0.2]",
        "min = [0.5, 0.0], max = [0.65, 0.2]",
    );
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("body[3] (`outlet`") && e.contains("overlaps"),
        "{e}"
    );

    // `non_reflecting` is the outflow's alone.
    let (code, e) = check(
        "kind = \"inflow\"\n",
        "kind = \"inflow\"\nnon_reflecting = true\n",
    );
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("body `inlet`: `non_reflecting` is an outflow key"),
        "{e}"
    );
    let (code, e) = check("pressure = 0.0\n", "pressure = 0.0\nnon_reflecting = 1\n");
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("non_reflecting"), "{e}");
}

/// The Schaefer & Turek channel, 2.2 x 0.41 with a cylinder, and these buffers: accepted.
#[test]
fn the_cylinder_channel_with_buffers_is_accepted() {
    let text = r#"name = "cylinder-open"

[domain]
min = [0.0, 0.0]
max = [2.2, 0.41]

[particles]
dx = 0.01025

[material]
density = 1.0
kinematic_viscosity = 1e-3
sound_speed = 3.0

[time]
end = 1.0

[[body]]
name = "water"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0], max = [2.2, 0.41] }

[[body]]
name = "channel"
kind = "wall"
container = true
open = ["left", "right"]
shape = { type = "box", min = [-0.05, 0.0], max = [2.25, 0.41] }

[[body]]
name = "cylinder"
kind = "wall"
shape = { type = "circle", center = [0.2, 0.2], radius = 0.05 }

[[body]]
name = "inlet"
kind = "inflow"
shape = { type = "box", min = [-0.05, 0.0], max = [0.0, 0.41] }
velocity = ["1.2*y*(0.41 - y)/0.41^2", "0"]

[[body]]
name = "outlet"
kind = "outflow"
shape = { type = "box", min = [2.2, 0.0], max = [2.25, 0.41] }
pressure = 0.0
"#;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // And without [domain]: the fluid's box is the domain, the buffers lie outside it.
    let no_domain = text.replace("[domain]\nmin = [0.0, 0.0]\nmax = [2.2, 0.41]\n", "");
    let case = Case::parse(&no_domain, "cylinder-open", &[]).unwrap();
    assert_eq!(
        (case.domain.min.clone(), case.domain.max.clone()),
        (vec![0.0, 0.0], vec![2.2, 0.41])
    );
    assert_eq!(case.buffers.len(), 2);
    let sim = Simulation::<2>::new(&case).unwrap();
    assert!(sim.particles.n_boundary() > 0);
}

/// The bundled cylinder-100 (Schaefer & Turek's 2D-2, Re = 100) with its channel cut to 0.8 m,
/// 10 particles across the cylinder: the wake's pressure falls below the outlet's.
fn wake(sets: &[&str]) -> Case {
    let text = sph::base::bundled::Bundled::find("cylinder-100")
        .unwrap()
        .text;
    let text = text
        .split("[analytic]")
        .next()
        .unwrap()
        .replace("max = [2.2, 0.41]", "max = [0.8, 0.41]")
        .replace("max = [2.25, 0.41]", "max = [0.85, 0.41]")
        .replace("min = [2.2, 0.0]", "min = [0.8, 0.0]");
    let o: Vec<Override> = ["particles.dx=0.01", "time.end=1.0"]
        .iter()
        .chain(sets)
        .map(|s| Override::parse(s).unwrap())
        .collect();
    Case::parse(&text, "wake", &o).unwrap()
}

/// Shifting in an open channel past a cylinder: with the continuity equation the fluid
/// thinned out behind it (23 % fewer particles at t = 1 s), the summed density alone went
/// unstable in the wake (rho / rho0 = 0.49 at t = 0.74 s), the summed density with a
/// background pressure of rho0 U_max^2 keeps the channel full (docs/validation.md §10). The
/// background pressure leaves the particles' pressures gauge.
#[test]
fn shifting_with_the_summed_density_and_a_background_pressure_keeps_the_channel_full() {
    let case = wake(&[
        "particles.transport_velocity=false",
        "particles.shifting=0.5",
        "particles.density=\"summation\"",
        "particles.background_pressure=2.25",
    ]);
    assert_eq!(case.domain.max, vec![0.8, 0.41]);
    // rho0 U_max^2, in the pressure gradient only
    assert_eq!(case.background_pressure, 2.25);
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let start = sim.particles.n_material;
    let dt = sph::solver::integrate::stable_dt(&case);
    let mut fewest = start;
    while sim.time < 1.0 - 0.5 * dt {
        sim.advance(dt).unwrap();
        fewest = fewest.min(sim.particles.n_material);
    }
    let p = &sim.particles;
    let n = p.n_material;
    let mean_pressure = p.p[..n].iter().sum::<f64>() / n as f64;
    eprintln!(
        "fluid particles {start} at the start, {n} at t = 1 s, {fewest} at fewest; removed {}; mean pressure {mean_pressure:.3}",
        sim.removed()
    );
    assert_eq!(sim.lost.len(), 0);
    assert!(
        (n as f64 / start as f64 - 1.0).abs() < 0.01,
        "{n} of {start}"
    );
    assert!(fewest as f64 > 0.98 * start as f64, "{fewest} of {start}");
    // gauge: the channel's viscous pressure drop is about 0.1 Pa, the wake's dip below the
    // outlet's pressure about rho0 U^2 = 1 Pa; p_b = 2.25 added would show
    assert!(mean_pressure.abs() < 1.0, "{mean_pressure}");
}
