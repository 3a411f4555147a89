//! Rigid bodies in a flow (issue 16): a floating box settles at Archimedes' draft without
//! drifting or turning, in the bundled case and with other sizes and densities; bad input.
//! (The body's own motion, free fall and free rotation, is src/structure/rigid.rs's unit
//! tests; its restart is tests/restart.rs.)

use crate::common;
use sph::validation::archimedes::Floating;

use common::{run_bundled, run_text, sph_check};

/// A box `width` x `height` of density `density` floating in water 1 m deep in a tank 3 m
/// wide, released with its bottom `depth` under the surface, at `dx`, for `end` seconds.
fn float(width: f64, height: f64, density: f64, depth: f64, dx: f64, end: f64) -> String {
    let (lo, hi) = (1.5 - 0.5 * width, 1.5 + 0.5 * width);
    let (bottom, top) = (1.0 - depth, 1.0 - depth + height);
    format!(
        r#"name = "float"
[particles]
dx = {dx}
[materials.water]
density = 1000.0
kinematic_viscosity = 1e-2
sound_speed = 31.3
[materials.float]
density = {density}
[forces]
gravity = [0.0, -9.81]
[[body]]
name = "water"
kind = "fluid"
material = "water"
shape = {{ type = "difference", of = [
    {{ type = "box", min = [0.0, 0.0], max = [3.0, 1.0] }},
    {{ type = "box", min = [{lo}, {bottom}], max = [{hi}, {top}] }},
] }}
[[body]]
name = "float"
kind = "rigid"
material = "float"
shape = {{ type = "box", min = [{lo}, {bottom}], max = [{hi}, {top}] }}
[[body]]
name = "tank"
kind = "wall"
container = true
open = ["top"]
shape = {{ type = "box", min = [0.0, 0.0], max = [3.0, 1.5] }}
[time]
end = {end}
[output]
vtk = false
[analytic]
solution = "archimedes"
"#
    )
}

fn settles(s: &sph::output::summary::Summary, width: f64, within: f64) {
    let f = s
        .figure::<Floating>("float")
        .expect("the float is measured");
    let e = s.error.as_ref().unwrap().l2_relative;
    assert!(
        e <= within,
        "draft {} against Archimedes' {}: {e}",
        f.draft,
        f.archimedes
    );
    // It neither drifts (1 % of its width) nor turns (a tenth of a degree).
    assert!(f.drift < 0.01 * width, "{f:?}");
    assert!(f.turn < 0.1f64.to_radians(), "{f:?}");
}

#[test]
fn the_bundled_float_settles_at_archimedes_draft() {
    // 4 particles through the box (the case's own resolution is 10: docs/validation.md).
    let s = run_bundled("floating-box", &["particles.dx=0.05", "output.vtk=false"]);
    let f = s.figure::<Floating>("float").unwrap();
    assert!((f.archimedes - 0.12).abs() < 1e-12, "{f:?}");
    settles(&s, 0.6, 0.02);
}

#[test]
fn other_floats_settle_at_their_drafts() {
    // Heavier, wider and higher, released below its draft (0.7 x 0.3 = 0.21 m): it rises.
    let (s, _dir) = run_text(&float(1.0, 0.3, 700.0, 0.25, 0.05, 8.0), "float", &[]);
    settles(&s, 1.0, 0.02);
    let f = s.figure::<Floating>("float").unwrap();
    assert!((f.archimedes - 0.21).abs() < 1e-12, "{f:?}");
}

#[test]
fn bad_rigid_bodies_are_errors_naming_the_key() {
    let good = float(0.6, 0.2, 600.0, 0.1, 0.05, 1.0);
    let cases = [
        (
            good.replace("density = 600", "density = 0.0"),
            "materials.float.density",
        ),
        (
            good.replace("kind = \"fluid\"", "kind = \"wall\"")
                .replace("material = \"water\"\nshape", "shape"),
            "a rigid body moves in a flow",
        ),
        (
            good.replace("dx = 0.05", "dx = 0.05\nscheme = \"cspm\""),
            "particles.scheme = \"cspm\" is not built for it",
        ),
        (
            good.replace("dx = 0.05", "dx = 0.05\ntransport_velocity = true"),
            "particles.transport_velocity",
        ),
        (
            good.replace(
                "[time]",
                "[[observer]]\nname = \"d\"\nkind = \"displacement\"\nbody = \"tank\"\nat = [1.0, 1.0]\n[time]",
            ),
            "a displacement observer follows an elastic or a rigid one",
        ),
    ];
    for (text, needle) in cases {
        let (code, err) = sph_check(&text);
        assert_eq!(code, Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn a_float_whose_faces_lie_on_lattice_points_is_warned_of() {
    // Its bottom at 0.775 = (15 + 1/2) dx: the first row of particles on the face, the body
    // (as the fluid sees it) dx/2 lower than its shape.
    let text = float(1.0, 0.25, 800.0, 0.225, 0.05, 0.002);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("float.toml");
    std::fs::write(&path, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: body `float`") && err.contains("off the box's centre"),
        "{err}"
    );
}
