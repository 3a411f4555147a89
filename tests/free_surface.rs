//! Free-surface flow (contract v2): still water under gravity stays still at the hydrostatic
//! pressure, and Martin & Moyce's dam break runs like the experiment, converged, through the
//! impact on the far wall, without gaining energy.

use crate::common;

use std::path::Path;

use sph::{Case, RunOptions};

const G: f64 = 9.81;

type Row = std::collections::HashMap<String, String>;

/// The rows of a CSV file by column name.
fn read_csv(path: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// A number of a row.
fn num(r: &Row, column: &str) -> f64 {
    r[column].parse().unwrap()
}

/// (RMS of p - rho0 g (H - y) over the fluid deeper than 3 dx, relative to the RMS of the
/// exact pressure there; largest speed) of a still tank's final.csv.
fn still_water_errors(dir: &Path, depth: f64, dx: f64) -> (f64, f64) {
    let rows = read_csv(&dir.join("final.csv"));
    let (mut error2, mut exact2, mut speed) = (0.0, 0.0, 0.0_f64);
    let mut fluid = 0;
    for r in rows.iter().filter(|r| r["kind"] == "fluid") {
        let (y, p) = (num(r, "y"), num(r, "p"));
        fluid += 1;
        speed = speed.max(num(r, "vx").hypot(num(r, "vy")));
        if depth - y > 3.0 * dx {
            let exact = 1000.0 * G * (depth - y);
            error2 += (p - exact).powi(2);
            exact2 += exact * exact;
        }
    }
    assert!(fluid > 0);
    ((error2 / exact2).sqrt(), speed)
}

/// The bundled still tank, 40 particles deep, at t = 6.5 s >= 20 sqrt(H / g) = 6.39 s: the
/// pressure within 1 % RMS of hydrostatic, nothing faster than 1 % of sqrt(g H), nothing lost.
#[test]
fn still_water_forty_particles_deep_stays_still_at_the_hydrostatic_pressure() {
    let dir = tempfile::tempdir().unwrap();
    let s = common::run_bundled_in("still-tank", &["output.plots=false"], dir.path());
    assert!(s.time >= 20.0 * (1.0 / G).sqrt());
    assert_eq!(s.particles.lost, 0);
    let (p_error, speed) = still_water_errors(dir.path(), 1.0, 0.025);
    eprintln!(
        "still tank: p RMS {p_error:.4}, max speed / sqrt(gH) {:.5}",
        speed / G.sqrt()
    );
    assert!(p_error <= 0.01, "p RMS {p_error}");
    assert!(speed <= 0.01 * G.sqrt(), "largest speed {speed}");
}

/// A tank of depth `depth` and width `width`, `rows` particles deep, c0 = 10 sqrt(g H), to
/// t = 20 sqrt(H / g): physics only, the free-surface defaults do the rest.
fn still_tank(depth: f64, width: f64, rows: usize, eos: &str) -> Case {
    let dx = depth / rows as f64;
    let c0 = 10.0 * (G * depth).sqrt();
    let end = 20.0 * (depth / G).sqrt();
    let text = format!(
        r#"name = "tank"
[particles]
dx = {dx}
[material]
density = 1000.0
kinematic_viscosity = 1e-6
sound_speed = {c0}
equation_of_state = "{eos}"
[forces]
gravity = [0.0, -9.81]
[[body]]
name = "water"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0], max = [{width}, {depth}] }}
[[body]]
name = "tank"
kind = "wall"
container = true
open = ["top"]
shape = {{ type = "box", min = [0.0, 0.0], max = [{width}, {top}] }}
[time]
end = {end}
[output]
vtk = false
plots = false
"#,
        top = 1.2 * depth
    );
    Case::parse(&text, "tank.toml", &[]).unwrap()
}

#[test]
fn still_water_of_other_depths_widths_and_resolutions_stays_still() {
    for (depth, width, rows, eos) in [
        (0.4, 0.3, 24, "tait"),
        (3.0, 1.5, 20, "tait"),
        (0.8, 2.4, 20, "linear"),
    ] {
        let case = still_tank(depth, width, rows, eos);
        let dir = tempfile::tempdir().unwrap();
        let s = common::run_in_dir(&case, dir.path()).unwrap();
        assert_eq!(s.particles.lost, 0);
        let (p_error, speed) = still_water_errors(dir.path(), depth, depth / rows as f64);
        let what = format!("depth {depth} width {width}, {rows} deep, {eos}");
        eprintln!(
            "{what}: p RMS {p_error:.4}, max speed / sqrt(gH) {:.5}",
            speed / (G * depth).sqrt()
        );
        assert!(p_error <= 0.01, "{what}: p RMS {p_error}");
        assert!(speed <= 0.01 * (G * depth).sqrt(), "{what}: speed {speed}");
    }
}

/// Contract v2: the hydrostatic start puts each body's free surface at its highest particle
/// + dx/2, p = rho0 |g| (s - z), along any direction of gravity.
#[test]
fn the_hydrostatic_start_puts_the_surface_half_a_spacing_above_the_highest_particle() {
    let case = still_tank(1.0, 0.5, 10, "tait");
    let sim = sph::Simulation::<2>::new(&case).unwrap();
    let p = &sim.particles;
    let top = (0..p.n_material)
        .map(|i| p.x[i][1])
        .fold(f64::MIN, f64::max);
    assert!((top + 0.05 - 1.0).abs() < 1e-12);
    for i in 0..p.n_material {
        let exact = 1000.0 * G * (top + 0.05 - p.x[i][1]);
        assert!(
            (p.p[i] - exact).abs() <= 1e-9 * exact.max(1.0),
            "{} {exact}",
            p.p[i]
        );
    }
}

/// The front observer's x at time t, linear between its samples.
fn front_at(rows: &[Row], t: f64) -> f64 {
    let k = rows.iter().position(|r| num(r, "t") >= t).expect("sampled");
    let (a, b) = (&rows[k - 1], &rows[k]);
    let (ta, tb) = (num(a, "t"), num(b, "t"));
    num(a, "front") + (num(b, "front") - num(a, "front")) * (t - ta) / (tb - ta)
}

/// The bundled dam break (a = 1 m), 50 particles across the column to T = 3.6 (t = 0.8 s) and
/// 25 across (2 dx) to T = 8, through the impact on the far wall: the front within 20 % of the
/// experiment at every tabulated T from 1 to 3.5 and within 3 % of the run at 2 dx there;
/// nothing lost before the impact, under 1 % of the particles lost through it; the mechanical
/// energy never above its start by more than 0.5 % in either run (at 2 dx, measured: 0.07 %
/// at the first step, 6 of 1244 particles lost). The run at dx to T = 8 is the ignored test
/// below (`cargo test --release -- --ignored`): the case has no `[analytic]` tolerance, so
/// `sph validate` does not run it.
#[test]
fn the_dam_break_runs_like_martin_and_moyce_converged_and_without_gaining_energy() {
    dam_break(&["time.end=0.8"], &["particles.dx=0.04"]);
}

/// As above with the run at dx through the impact too (the bundled case to T = 8) and the one
/// at 2 dx to T = 3.6, as the test above ran before: 390 s of the suite's 1594 s, one test at
/// a time on the loaded 2-core machine.
#[test]
#[ignore = "the bundled dam break at dx to T = 8: minutes; run with --ignored"]
fn the_fine_dam_break_runs_through_the_impact_without_gaining_energy() {
    dam_break(&[], &["particles.dx=0.04", "time.end=0.8"]);
}

/// The dam break at the case's dx with `fine` and at 2 dx with `coarse` (each must set
/// particles.dx=0.04), compared as the tests above say.
fn dam_break(fine: &[&str], coarse: &[&str]) {
    let scale = (2.0 * G).sqrt();
    let run = |sets: &[&str]| {
        let dir = tempfile::tempdir().unwrap();
        let sets: Vec<&str> = ["output.plots=false"].iter().chain(sets).copied().collect();
        let s = common::run_bundled_in("dam-break", &sets, dir.path());
        // The front reaches the far wall (x = 6 a) at about T = 4.5: before it, nothing leaves.
        if s.time * scale < 4.0 {
            assert_eq!(s.particles.lost, 0, "{sets:?}");
        } else {
            assert!(
                (s.particles.lost as f64) < 0.01 * s.particles.material as f64,
                "{sets:?}: lost {} of {}",
                s.particles.lost,
                s.particles.material
            );
        }
        let energy = read_csv(&dir.path().join("observers/energy.csv"));
        let total = |r: &Row| num(r, "kinetic") + num(r, "potential");
        let start = total(&energy[0]);
        let highest = energy.iter().map(total).fold(f64::MIN, f64::max);
        eprintln!(
            "{sets:?} to T {:.2}: energy highest {:+.3} % of the start, at the end {:+.1} %",
            s.time * scale,
            100.0 * (highest / start - 1.0),
            100.0 * (total(energy.last().unwrap()) / start - 1.0)
        );
        assert!(
            highest <= 1.005 * start,
            "{sets:?}: energy rose to {highest} from {start}"
        );
        (s, read_csv(&dir.path().join("observers/front.csv")))
    };
    let ((fine, fronts), (coarse, coarse_fronts)) = (run(fine), run(coarse));
    assert!(fine.time.max(coarse.time) * scale >= 8.0);
    for (t_scaled, z) in sph::observe::martin_moyce::MARTIN_MOYCE
        .iter()
        .filter(|(t, _)| (1.0..=3.5).contains(t))
    {
        let t = t_scaled / scale;
        let (front, coarse_front) = (front_at(&fronts, t), front_at(&coarse_fronts, t));
        eprintln!(
            "T {t_scaled}: Z {z}, dx {front:.3} ({:+.1} %), 2 dx {coarse_front:.3} ({:+.1} % from dx)",
            100.0 * (front / z - 1.0),
            100.0 * (coarse_front / front - 1.0)
        );
        assert!(
            (front / z - 1.0).abs() <= 0.2,
            "T {t_scaled}: front {front}, experiment {z}"
        );
        assert!(
            (coarse_front / front - 1.0).abs() <= 0.03,
            "T {t_scaled}: front {front} at dx, {coarse_front} at 2 dx"
        );
    }
}

/// Water on a ledge open at its right end: it runs off and falls out of the domain.
fn spill(sets: &[&str]) -> Case {
    let text = r#"name = "spill"
[particles]
dx = 0.01
max_lost = 0.5
[material]
density = 1000.0
kinematic_viscosity = 1e-6
sound_speed = 14.0
equation_of_state = "tait"
[forces]
gravity = [0.0, -9.81]
[[body]]
name = "water"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0], max = [0.2, 0.2] }
[[body]]
name = "ledge"
kind = "wall"
container = true
open = ["top", "right"]
shape = { type = "box", min = [0.0, 0.0], max = [0.3, 0.25] }
[time]
end = 0.4
[output]
interval = 0.1
vtk = false
plots = false
"#;
    let sets: Vec<sph::case::Override> = sets
        .iter()
        .map(|s| sph::case::Override::parse(s).unwrap())
        .collect();
    Case::parse(text, "spill.toml", &sets).unwrap()
}

/// Particles that leave are removed and counted; past `particles.max_lost` the run fails
/// naming the limit; a run that has lost particles restarts to the bit.
#[test]
fn particles_that_leave_are_removed_counted_limited_and_restart_to_the_bit() {
    let straight = tempfile::tempdir().unwrap();
    let s = common::run_in_dir(
        &spill(&["output.checkpoint_interval=0.25"]),
        straight.path(),
    )
    .unwrap();
    let final_csv = std::fs::read_to_string(straight.path().join("final.csv")).unwrap();
    let fluid_rows = final_csv.lines().filter(|l| l.contains(",fluid,")).count();
    assert!(s.particles.lost > 20, "lost {}", s.particles.lost);
    assert_eq!(fluid_rows, 400 - s.particles.lost);
    assert_eq!(s.particles.material, fluid_rows);

    // Stopped at 0.3 (an output time of both runs, so that both take the same steps), with
    // its checkpoint from past 0.25, when particles were already lost; then resumed.
    let first = tempfile::tempdir().unwrap();
    common::run_in_dir(
        &spill(&["output.checkpoint_interval=0.25", "time.end=0.3"]),
        first.path(),
    )
    .unwrap();
    let c = sph::run::checkpoint::Checkpoint::read(first.path()).unwrap();
    assert!(!c.state.lost.is_empty(), "lost by the checkpoint");
    let end = sph::case::Override::parse("time.end=0.4").unwrap();
    let options = RunOptions {
        quiet: true,
        ..RunOptions::default()
    };
    sph::resume(first.path(), &[end], &options).unwrap();
    for name in ["final.csv", "observers"] {
        let (a, b) = (straight.path().join(name), first.path().join(name));
        if a.is_file() {
            assert!(
                std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
                "{name} differs after the restart"
            );
        }
    }

    // A tighter limit fails the run with exit 1, naming the key.
    let e = sph::run(
        &spill(&["particles.max_lost=0.01"]),
        &RunOptions {
            out_dir: Some(tempfile::tempdir().unwrap().path().to_path_buf()),
            quiet: true,
            ..RunOptions::default()
        },
    )
    .unwrap_err();
    assert_eq!(e.exit_code(), 1);
    assert!(e.to_string().contains("particles.max_lost = 0.01"), "{e}");
}

/// Marrone et al. 2010's lambda finds the free surface of a tank at rest: its top row, and
/// nothing along the walls or inside; final.csv carries `lambda` and `free_surface`.
#[test]
fn the_free_surface_particles_are_the_top_row() {
    let case = still_tank(1.0, 1.0, 20, "tait");
    let mut sim = sph::Simulation::<2>::new(&case).unwrap();
    sim.mark_free_surface();
    let p = &sim.particles;
    let dx = 0.05;
    let (mut top, mut flagged_top) = (0, 0);
    for i in 0..p.n_material {
        let in_top_row = p.x[i][1] > 1.0 - dx;
        let flagged = p.free_surface[i] == 1.0;
        assert!(
            !flagged || in_top_row,
            "particle at {:?} flagged, lambda {}",
            p.x[i],
            p.lambda[i]
        );
        if in_top_row {
            top += 1;
            flagged_top += flagged as usize;
        } else if p.x[i][1] < 1.0 - 2.0 * dx {
            assert!(p.lambda[i] > 0.9, "lambda {} at {:?}", p.lambda[i], p.x[i]);
        }
    }
    assert_eq!(flagged_top, top, "the whole top row");
    let dir = tempfile::tempdir().unwrap();
    common::run_in_dir(
        &Case::parse(
            &case.source.text,
            "tank.toml",
            &[sph::Override::parse("time.end=0.01").unwrap()],
        )
        .unwrap(),
        dir.path(),
    )
    .unwrap();
    let rows = read_csv(&dir.path().join("final.csv"));
    let surface = rows.iter().filter(|r| r["free_surface"] == "1.0").count();
    assert_eq!(surface, top);
}

/// The bundled 3D dam break with its post, coarse (4x the case's dx, 7 917 particles; at its
/// own 1.7e5 it is `sph bench`'s dam-break-3d): through the collapse's first 0.1 s the front
/// on its way and the density within 3 %; and its walls hold its water at the post's first
/// impact and the splash that follows (to t = 0.6 s): nothing lost, no fluid particle more
/// than dx / 2 past the tank's walls (where their first layer lies) or dx / 4 inside the post. Without the repulsive wall force, 3 were past the tank's walls and 1 inside the
/// post at t = 0.6 (at 2 dx, 72 inside the post by t = 0.5; docs/validation.md §7).
#[test]
fn the_3d_dam_break_keeps_its_water_out_of_the_walls() {
    let dx = 0.04;
    let dir = tempfile::tempdir().unwrap();
    let s = common::run_bundled_in(
        "dam-break-3d",
        &["particles.dx=0.04", "time.end=0.6", "output.plots=false"],
        dir.path(),
    );
    assert_eq!(s.dimension, 3);
    assert_eq!(s.particles.lost, 0);
    let fronts = read_csv(&dir.path().join("observers/front.csv"));
    // The column's face starts at x = 0.4 m; in 0.1 s it runs more than a particle spacing
    // (measured 0.452 m).
    let early = front_at(&fronts, 0.1);
    assert!(early > 0.4 + dx, "front {early} at t = 0.1 s");
    // The summary's density deviation is the whole run's (3.7 % with the impact): the first
    // 0.1 s alone, 3 s more (measured 0.29 %).
    let collapse = common::run_bundled(
        "dam-break-3d",
        &["particles.dx=0.04", "time.end=0.1", "output.plots=false"],
    );
    let deviation = collapse.max_density_deviation.unwrap();
    assert!(deviation < 0.03, "density off by {deviation} by t = 0.1 s");
    let rows = read_csv(&dir.path().join("final.csv"));
    let (mut through_tank, mut in_post) = (0, 0);
    for r in rows.iter().filter(|r| r["kind"] == "fluid") {
        let (x, y, z) = (num(r, "x"), num(r, "y"), num(r, "z"));
        let past = [-x, x - 1.6, -y, y - 0.67, -z]
            .into_iter()
            .fold(f64::MIN, f64::max);
        if z < 0.4 && past > 0.5 * dx {
            through_tank += 1;
        }
        let inside = [x - 0.9, 1.02 - x, y - 0.275, 0.395 - y, 0.45 - z]
            .into_iter()
            .fold(f64::MAX, f64::min);
        if inside > 0.25 * dx {
            in_post += 1;
        }
    }
    assert_eq!(
        (through_tank, in_post),
        (0, 0),
        "fluid particles through the tank's walls, in the post"
    );
}

/// The repulsive wall force's range is refused at 1 dx and more (it would push the fluid at
/// rest) and below 0, naming the key; 0 turns it off.
#[test]
fn the_wall_repulsion_range_is_checked() {
    let bundled = sph::base::bundled::Bundled::find("dam-break").unwrap();
    let parse = |set: &str| {
        let set = sph::case::Override::parse(set).unwrap();
        Case::parse(bundled.text, "dam-break", &[set])
    };
    for bad in ["1.0", "1.5", "-0.1"] {
        let e = parse(&format!("particles.wall_repulsion={bad}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("particles.wall_repulsion"), "{bad}: {e}");
    }
    assert_eq!(
        parse("particles.wall_repulsion=0").unwrap().wall_repulsion,
        0.0
    );
    assert_eq!(parse("particles.dx=0.02").unwrap().wall_repulsion, 0.55);
}

/// delta-SPH's diffusion (Antuono et al. 2010, renormalised gradients) keeps still water
/// still too: measured 20 deep, p 0.9-1.4 % RMS (Fourtakas's, the default: 0.6 %), speeds 0.4 %
/// of sqrt(g H).
#[test]
fn delta_sph_diffusion_keeps_still_water_still() {
    let mut case = still_tank(1.0, 2.0, 20, "tait");
    case.density_diffusion_model = sph::case::DensityDiffusionModel::Antuono;
    let dir = tempfile::tempdir().unwrap();
    let s = common::run_in_dir(&case, dir.path()).unwrap();
    assert_eq!(s.particles.lost, 0);
    let (p_error, speed) = still_water_errors(dir.path(), 1.0, 0.05);
    eprintln!(
        "antuono: p RMS {p_error:.4}, speed / sqrt(gH) {:.5}",
        speed / G.sqrt()
    );
    assert!(p_error <= 0.02, "p RMS {p_error}");
    assert!(speed <= 0.01 * G.sqrt(), "largest speed {speed}");
}

/// A small 3D tank under gravity along -z: open upwards, written `z+` or `back`, it holds its
/// water without a warning; written `open = ["top"]` (the y+ face in 3D) it warns before any
/// step, naming the face that is up, `back (z+)`.
#[test]
fn a_3d_tank_open_upwards_by_either_name_holds_its_water() {
    let tank = |open: &str| {
        format!(
            r#"name = "tank-3d"
[particles]
dx = 0.02
[material]
density = 1000.0
kinematic_viscosity = 1e-6
sound_speed = 20.0
[forces]
gravity = [0.0, 0.0, -9.81]
[[body]]
name = "water"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0, 0.0], max = [0.2, 0.2, 0.1] }}
[[body]]
name = "tank"
kind = "wall"
container = true
open = ["{open}"]
shape = {{ type = "box", min = [0.0, 0.0, 0.0], max = [0.2, 0.2, 0.2] }}
[time]
end = 0.05
[output]
interval = 0.0
vtk = false
plots = false
"#
        )
    };
    let sideways = Case::parse(&tank("top"), "tank-3d", &[]).unwrap();
    let warned: Vec<String> = sideways
        .warnings()
        .into_iter()
        .filter(|w| w.contains("body `tank`"))
        .collect();
    assert_eq!(warned.len(), 1, "{warned:?}");
    assert!(
        warned[0].contains("open = [top (y+)]") && warned[0].contains("is back (z+)"),
        "{}",
        warned[0]
    );
    for open in ["z+", "back"] {
        let case = Case::parse(&tank(open), "tank-3d", &[]).unwrap();
        assert!(
            case.warnings().iter().all(|w| !w.contains("body `tank`")),
            "{open}: {:?}",
            case.warnings()
        );
        let (summary, dir) = common::run_text(&tank(open), "tank-3d", &[]);
        assert_eq!(summary.particles.lost, 0, "{open}");
        let rows = read_csv(&dir.path().join("final.csv"));
        let fluid: Vec<&Row> = rows.iter().filter(|r| r["kind"] == "fluid").collect();
        assert_eq!(fluid.len(), 500, "{open}");
        for r in fluid {
            for axis in ["x", "y"] {
                let at = num(r, axis);
                assert!(
                    (0.0..=0.2).contains(&at),
                    "{open}: a fluid particle at {axis} = {at}"
                );
            }
            assert!(
                num(r, "z") < 0.15,
                "{open}: a fluid particle at z = {}",
                num(r, "z")
            );
        }
    }
}
