//! Contract v2 bodies: heat in a disc and an annulus against their exact solutions (any radius,
//! centre, temperature), second-order convergence, the files a body case writes, and the
//! geometry errors a user can make (exit 2, naming the body and what is wrong).

use crate::common;

use std::process::Command;

use sph::{Case, RunOptions};

fn run_text(text: &str) -> sph::output::summary::Summary {
    let case = Case::parse(text, "test.toml", &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    sph::run(&case, &options).unwrap()
}

/// A disc of radius r at `center` with source q, conductivity k and wall temperature t_w,
/// 20 particles across the radius unless `dx` says otherwise.
fn disc(r: f64, center: [f64; 2], q: f64, k: f64, t_w: f64, dx: f64) -> String {
    format!(
        r#"name = "d"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
scheme = "cspm"
[material]
conductivity = {k}
density = 1.0
heat_source = {q}
[[body]]
name = "disc"
kind = "solid"
shape = {{ type = "circle", center = [{}, {}], radius = {r} }}
[[body]]
name = "rim"
kind = "wall"
container = true
temperature = {t_w}
shape = {{ type = "circle", center = [{}, {}], radius = {r} }}
[time]
end = 1.0
method = "steady"
[output]
vtk = false
plots = false
[analytic]
solution = "disc"
"#,
        center[0], center[1], center[0], center[1]
    )
}

fn annulus(r1: f64, r2: f64, center: [f64; 2], t1: f64, t2: f64, dx: f64) -> String {
    format!(
        r#"name = "a"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
scheme = "cspm"
[material]
density = 1.0
[[body]]
name = "ring"
kind = "solid"
shape = {{ type = "circle", center = [{cx}, {cy}], radius = {r2} }}
[[body]]
name = "inner"
kind = "wall"
temperature = {t1}
shape = {{ type = "circle", center = [{cx}, {cy}], radius = {r1} }}
[[body]]
name = "outer"
kind = "wall"
container = true
temperature = {t2}
shape = {{ type = "circle", center = [{cx}, {cy}], radius = {r2} }}
[time]
end = 1.0
method = "steady"
[output]
vtk = false
plots = false
[analytic]
solution = "annulus"
"#,
        cx = center[0],
        cy = center[1]
    )
}

fn errors(s: &sph::output::summary::Summary) -> (f64, f64) {
    let e = s.error.as_ref().unwrap();
    (e.l2_relative, e.max_relative)
}

#[test]
fn heat_in_a_disc_and_an_annulus_meet_the_exact_solutions() {
    // The bundled radii and centres, then others off the lattice, other temperatures and
    // sources: 20 particles across the radius or the gap, errors relative to T - T_min.
    let cases = [
        disc(1.0, [0.013, -0.021], 4.0, 1.0, 1.0, 0.05),
        disc(0.7, [0.31, -0.17], 2.0, 0.5, -3.0, 0.035),
        annulus(0.5, 1.0, [0.011, 0.007], 1.0, 0.0, 0.025),
        annulus(0.3, 0.9, [0.2, 0.1], 5.0, 2.0, 0.03),
    ];
    for text in &cases {
        let (l2, max) = errors(&run_text(text));
        assert!(l2 <= 0.01 && max <= 0.02, "L2 {l2:e} max {max:e}\n{text}");
    }
}

#[test]
fn heat_at_curved_walls_converges_at_second_order() {
    let disc_errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&dx| errors(&run_text(&disc(1.0, [0.013, -0.021], 4.0, 1.0, 1.0, dx))).0)
        .collect();
    for w in disc_errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 1.8, "disc L2 {disc_errors:?}: order {order}");
    }
    let coarse = errors(&run_text(&annulus(
        0.5,
        1.0,
        [0.011, 0.007],
        1.0,
        0.0,
        0.05,
    )))
    .0;
    let fine = errors(&run_text(&annulus(
        0.5,
        1.0,
        [0.011, 0.007],
        1.0,
        0.0,
        0.0125,
    )))
    .0;
    let order = (coarse / fine).log2() / 2.0;
    assert!(
        order > 1.8,
        "annulus L2 {coarse:e} -> {fine:e}: order {order}"
    );
}

#[test]
fn a_body_case_names_its_bodies_in_final_csv_and_writes_its_observers() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["run", "cases/taylor-couette.toml", "--quiet", "--out"])
        .arg(dir.path())
        .args([
            "--set",
            "particles.dx=0.05",
            "--set",
            "time.end=0.2",
            "--set",
            "output.vtk=false",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    // The bundled case shifts its particles: their shifts follow `body`.
    assert!(csv.starts_with("id,kind,x,y,vx,vy,rho,p,T,body,shift_x,shift_y\n"));
    for body in ["fluid", "rotor", "stator"] {
        assert!(
            csv.lines().any(|l| l.contains(&format!(",{body},"))),
            "{body}"
        );
    }
    let torque = std::fs::read_to_string(dir.path().join("observers/torque.csv")).unwrap();
    assert!(torque.starts_with("t,fx,fy,tz\n"));
    let gap = std::fs::read_to_string(dir.path().join("observers/gap.csv")).unwrap();
    assert!(gap.starts_with("t,s,x,y,vy,p\n"));
    assert!(dir.path().join("observers.png").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["particles"]["lost"], 0);
    assert_eq!(summary["particles"]["removed"], 0);
    // The rotor turns counter-clockwise: the fluid drags it back (negative torque).
    assert!(
        summary["observers"]["torque"]["last"]["tz"]
            .as_f64()
            .unwrap()
            < 0.0
    );
    // Samples at t = 0, every 0.05 s and at the end.
    assert_eq!(summary["observers"]["torque"]["samples"], 5);
    // The line's points: near the rotor the fluid moves at nearly its speed, at rest near the stator.
    let rows: Vec<Vec<f64>> = gap
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() % 11, 0);
}

/// The message of `sph check` on a case text, which must fail with exit status 2.
fn bad_case(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{text}");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

fn fluid_with(bodies: &str) -> String {
    format!(
        "name = \"b\"\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n[particles]\ndx = 0.05\n\
         [material]\nsound_speed = 1.0\n[time]\nend = 0.1\n{bodies}"
    )
}

#[test]
fn bad_geometry_is_an_input_error_naming_the_body() {
    let water = "[[body]]\nname = \"water\"\nkind = \"fluid\"\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 0.5] }\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            fluid_with("[[body]]\nname = \"w\"\nkind = \"fluid\"\nshape = { type = \"blob\" }\n"),
            vec!["blob", "circle", "polygon"],
        ),
        (
            fluid_with(
                "[[body]]\nname = \"w\"\nkind = \"fluid\"\nshape = { type = \"polygon\", points = [[0.0, 0.0], [1.0, 0.0]] }\n",
            ),
            vec!["body `w`", "3"],
        ),
        (
            fluid_with(
                "[[body]]\nname = \"w\"\nkind = \"fluid\"\nshape = { type = \"polygon\", points = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]] }\n",
            ),
            vec!["body `w`", "intersect"],
        ),
        (
            "name = \"b\"\n[particles]\ndx = 0.05\n[[body]]\nname = \"part\"\nkind = \"solid\"\nshape = { type = \"mesh\", file = \"missing.stl\" }\n[time]\nend = 1.0\n"
                .to_string(),
            vec!["body `part`", "missing.stl"],
        ),
        (
            fluid_with(
                "[[body]]\nname = \"far\"\nkind = \"fluid\"\nshape = { type = \"circle\", center = [5.0, 5.0], radius = 0.2 }\n",
            ),
            vec!["body `far`", "inside the domain"],
        ),
        (
            fluid_with(&format!(
                "{water}[[body]]\nname = \"more\"\nkind = \"fluid\"\nshape = {{ type = \"circle\", center = [0.5, 0.5], radius = 0.2 }}\n"
            )),
            vec!["body `water`", "body `more`", "overlap"],
        ),
        (
            fluid_with(&format!(
                "{water}[[body]]\nname = \"tank\"\nkind = \"wall\"\ncontainer = true\nopen = [\"top\"]\nshape = {{ type = \"circle\", center = [0.5, 0.5], radius = 0.5 }}\n"
            )),
            vec!["body `tank`", "open", "box"],
        ),
        (
            fluid_with(&format!(
                "{water}[[observer]]\nname = \"f\"\nkind = \"force\"\nbody = \"lid\"\n"
            )),
            vec!["observer `f`", "lid"],
        ),
        (
            fluid_with(&format!(
                "{water}[[observer]]\nname = \"p\"\nkind = \"point\"\nat = [2.0, 0.5]\n"
            )),
            vec!["observer `p`", "outside the domain"],
        ),
        (
            fluid_with(&format!("{water}[initial]\npressure = \"1 + (x\"\n")),
            vec!["initial.pressure", "column"],
        ),
        (
            fluid_with(&format!(
                "{water}[initial]\nvelocity = [\"sin(q)\", \"0\"]\n"
            )),
            vec!["initial.velocity[0]", "unknown variable `q`", "column 5"],
        ),
    ];
    for (text, words) in &cases {
        let message = bad_case(text);
        for w in words {
            assert!(message.contains(w), "expected `{w}` in: {message}");
        }
    }
}

#[test]
fn an_open_stl_mesh_is_refused() {
    use sph::geometry::generate;
    let dir = tempfile::tempdir().unwrap();
    let mut cube = generate::cuboid([0.0; 3], [1.0; 3]);
    cube.pop();
    generate::write_binary_stl(&dir.path().join("open.stl"), &cube).unwrap();
    let text = "name = \"b\"\n[particles]\ndx = 0.1\n[[body]]\nname = \"part\"\nkind = \"solid\"\nshape = { type = \"mesh\", file = \"open.stl\" }\n[time]\nend = 1.0\n";
    std::fs::write(dir.path().join("case.toml"), text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sph"))
        .arg("check")
        .arg(dir.path().join("case.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        message.contains("body `part`") && message.contains("closed"),
        "{message}"
    );
}

#[test]
fn a_solid_read_from_the_bundled_stl_fills_its_volume() {
    let text = "name = \"t\"\n[particles]\ndx = 0.05\nkernel = \"quintic\"\nh_ratio = 1.0\n\
        [[body]]\nname = \"torus\"\nkind = \"solid\"\nshape = { type = \"mesh\", file = \"torus.stl\" }\n\
        [[body]]\nname = \"skin\"\nkind = \"wall\"\ncontainer = true\ntemperature = 1.0\nshape = { type = \"mesh\", file = \"torus.stl\" }\n\
        [time]\nend = 1.0\n";
    let case = Case::parse(text, "cases/torus-case.toml", &[]).unwrap();
    let sim = sph::Simulation::<3>::new(&case).unwrap();
    let volume = sim.particles.n_material as f64 * case.dx.powi(3);
    let sph::geometry::shape::Shape::Mesh(mesh) = &case.bodies[0].shape else {
        panic!("a mesh")
    };
    let exact = mesh.volume();
    assert!(
        (volume / exact - 1.0).abs() < 0.02,
        "filled {volume} against the mesh's {exact}"
    );
    assert!(sim.particles.n_boundary() > 0);
}

#[test]
fn bodies_may_take_every_material_from_named_tables() {
    // No [material] table: the fluid's sound speed comes from [materials.oil] alone.
    let text = "name = \"m\"\n[particles]\ndx = 0.05\n[materials.oil]\ndensity = 900.0\nsound_speed = 2.0\nkinematic_viscosity = 1e-3\n\
        [[body]]\nname = \"oil\"\nkind = \"fluid\"\nmaterial = \"oil\"\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 0.5] }\n\
        [[body]]\nname = \"tank\"\nkind = \"wall\"\ncontainer = true\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 0.5] }\n\
        [time]\nend = 0.1\n";
    let case = Case::parse(text, "m.toml", &[]).unwrap();
    assert_eq!(case.material.density, 900.0);
    assert_eq!(case.material.sound_speed, 2.0);
    let e = Case::parse(
        &text.replace("material = \"oil\"", "material = \"tar\""),
        "m.toml",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("body `oil`") && e.contains("tar") && e.contains("oil"),
        "{e}"
    );
}

/// Taylor-Couette at the bundled 20 particles across the gap, to steady state: u_theta against
/// A r + B / r and the rotor's torque against -4 pi mu B (the fluid drags the rotor back).
#[test]
fn taylor_couette_matches_its_profile_and_torque() {
    let dir = tempfile::tempdir().unwrap();
    let s = run_bundled_case("taylor-couette", dir.path());
    let (l2, max) = errors(&s);
    assert!(l2 <= 0.02 && max <= 0.04, "L2 {l2:e} max {max:e}");
    assert_rotor_torque_within_3_percent(dir.path());
}

/// Taylor-Couette as above with Morris, Fox & Zhu 1997's fictitious wall velocity per pair
/// (`particles.wall_velocity = "morris"`): measured L2 0.74 %, max 1.07 %, mean torque
/// -1.025 against -1.047 (the mirror rule: 0.81 %, 1.15 %, -1.027; docs/walls.md).
#[test]
fn taylor_couette_with_morris_wall_velocities_matches_its_profile_and_torque() {
    let dir = tempfile::tempdir().unwrap();
    let s = run_bundled_case_with(
        "taylor-couette",
        dir.path(),
        &["particles.wall_velocity=morris"],
    );
    let (l2, max) = errors(&s);
    assert!(l2 <= 0.01 && max <= 0.015, "L2 {l2:e} max {max:e}");
    assert_rotor_torque_within_3_percent(dir.path());
}

/// The bundled Taylor-Couette's torque on the rotor, the mean of its samples over the
/// settled last third of the run (t >= 2 s; one sample scatters by about 3 % about it, with
/// the disorder of the fluid next to the turning wall), against -4 pi mu B (mu = 0.25,
/// B = w1 r1^2 r2^2 / (r2^2 - r1^2) = 1/3).
fn assert_rotor_torque_within_3_percent(dir: &std::path::Path) {
    let (mu, b) = (1.0 * 0.25, 0.25 / 0.75);
    let exact = -4.0 * std::f64::consts::PI * mu * b;
    let settled: Vec<f64> = common::observer_rows(dir, "torque")
        .into_iter()
        .filter(|row| row[0] >= 2.0)
        .map(|row| row[3])
        .collect();
    let torque = settled.iter().sum::<f64>() / settled.len() as f64;
    assert!(
        (torque / exact - 1.0).abs() <= 0.03,
        "mean torque {torque} over {} samples against {exact}",
        settled.len()
    );
}

/// Hagen-Poiseuille in the bundled 3D pipe, 10 particles across the radius, to t = 1.25 s
/// (the case's 2.5 s run in `sph validate pipe`): from rest, the slowest mode of the start
/// decays as exp(-nu j0^2 t / R^2), j0 = 2.405, and is 7e-4 of the steady flow by then, a
/// thirtieth of the tolerance, so the bounds are the steady state's.
#[test]
fn pipe_flow_matches_hagen_poiseuille() {
    let dir = tempfile::tempdir().unwrap();
    let (l2, max) = errors(&run_bundled_case_with(
        "pipe",
        dir.path(),
        &["time.end=1.25"],
    ));
    assert!(l2 <= 0.02 && max <= 0.04, "L2 {l2:e} max {max:e}");
}

fn run_bundled_case(name: &str, dir: &std::path::Path) -> sph::output::summary::Summary {
    run_bundled_case_with(name, dir, &[])
}

/// Bundled case `name` with the overrides `sets`, written to `dir` without VTK files or plots.
fn run_bundled_case_with(
    name: &str,
    dir: &std::path::Path,
    sets: &[&str],
) -> sph::output::summary::Summary {
    let text = sph::base::bundled::Bundled::find(name).unwrap().text;
    let set: Vec<sph::Override> = ["output.vtk=false", "output.plots=false"]
        .iter()
        .chain(sets)
        .map(|s| sph::Override::parse(s).unwrap())
        .collect();
    let case = Case::parse(text, name, &set).unwrap();
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        quiet: true,
        ..RunOptions::default()
    };
    sph::run(&case, &options).unwrap()
}
