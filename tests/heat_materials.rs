//! Heat between bodies of different materials (issue 15): solids in series and in contact
//! against their exact solutions, conservation across a material jump, bad input.

use crate::common;

use common::{run_bundled, run_text, sph_check};

/// Slabs along x between walls at `t_left` and `t_right`, periodic along y: each slab
/// (width, k, rho, c). Particles `dx` apart, a strip 10 dx high.
fn slabs(slabs: &[(f64, f64, f64, f64)], t_left: f64, t_right: f64, dx: f64) -> String {
    let height = 10.0 * dx;
    let mut text = format!(
        r#"name = "slabs"
[domain]
min = [0.0, 0.0]
max = [{}, {height}]
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
[time]
end = 1.0
method = "steady"
[analytic]
solution = "slabs"
[output]
vtk = false
"#,
        slabs.iter().map(|s| s.0).sum::<f64>()
    );
    let mut x = 0.0;
    for (i, &(width, k, rho, c)) in slabs.iter().enumerate() {
        text += &format!(
            "[materials.m{i}]\nconductivity = {k}\ndensity = {rho}\nspecific_heat = {c}\n\
             [[body]]\nname = \"slab{i}\"\nkind = \"solid\"\nmaterial = \"m{i}\"\n\
             shape = {{ type = \"box\", min = [{x}, 0.0], max = [{}, {height}] }}\n",
            x + width
        );
        x += width;
    }
    text += &common::end_walls(t_left, t_right, x, height, dx);
    text
}

#[test]
fn two_slabs_of_conductivity_ratio_10_meet_the_series_solution() {
    // 50 particles across; measured L2 0.080 %, interface 0.022 % of the range.
    let (l2, interface) = common::layer_errors(&run_bundled("two-slab", &[]));
    assert!(l2 <= 5e-3, "L2 {l2}");
    assert!(interface <= 5e-3, "interface {interface}");
}

#[test]
fn slabs_of_other_materials_and_sizes_meet_the_series_solution() {
    // Measured: L2 0.130 % and 0.056 %, interface 0.003 % and 0.010 %.
    for (layers, t_left, t_right, dx) in [
        // A jump of 100 the other way, 3 m across, hot on the right.
        (
            vec![(1.5, 50.0, 2.0, 3.0), (1.5, 0.5, 1.0, 1.0)],
            20.0,
            320.0,
            0.06,
        ),
        // Three slabs of unequal widths, 60 particles across.
        (
            vec![
                (0.2, 1.0, 1.0, 1.0),
                (0.5, 8.0, 3.0, 0.5),
                (0.3, 0.25, 1.0, 1.0),
            ],
            1.0,
            0.0,
            1.0 / 60.0,
        ),
    ] {
        let (s, _dir) = run_text(&slabs(&layers, t_left, t_right, dx), "slabs", &[]);
        let (l2, interface) = common::layer_errors(&s);
        assert!(l2 <= 5e-3, "{layers:?}: L2 {l2}");
        assert!(interface <= 5e-3, "{layers:?}: interface {interface}");
    }
}

#[test]
fn halves_in_contact_hold_the_contact_temperature() {
    // 100 particles across each half; measured: contact temperature within 0.031 % of the
    // range, L2 0.013 %.
    let s = run_bundled("contact", &[]);
    let (l2, interface) = common::layer_errors(&s);
    assert!(interface <= 1e-2, "contact temperature {interface}");
    assert!(l2 <= 1e-2, "L2 {l2}");
    // Other materials, temperatures and times, no change to the code: a good conductor
    // (k = 20, rho c = 5) at 300 against a poor one (k = 0.5, rho c = 2) at 400. Measured:
    // contact temperature within 0.056 %, L2 0.037 %.
    let s = run_bundled(
        "contact",
        &[
            "materials.hot.conductivity=20.0",
            "materials.hot.specific_heat=5.0",
            "materials.hot.initial_temperature=300.0",
            "materials.cold.conductivity=0.5",
            "materials.cold.initial_temperature=400.0",
            "time.end=0.005",
        ],
    );
    let (l2, interface) = common::layer_errors(&s);
    assert!(interface <= 1e-2, "contact temperature {interface}");
    assert!(l2 <= 1e-2, "L2 {l2}");
}

#[test]
fn heat_is_conserved_across_a_material_jump() {
    // A periodic box of two materials, no walls: the harmonic mean's pair fluxes are equal and
    // opposite, so sum m c T stays to round-off while the two even out (measured 6e-17 of
    // the heat's scale).
    let text = r#"
name = "box"
[domain]
min = [0.0, 0.0]
max = [1.0, 0.5]
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[particles]
dx = 0.05
[materials.a]
conductivity = 1.0
density = 2.0
specific_heat = 1.0
initial_temperature = 10.0
[materials.b]
conductivity = 7.0
density = 1.0
specific_heat = 3.0
initial_temperature = -5.0
[[body]]
name = "a"
kind = "solid"
material = "a"
shape = { type = "box", min = [0.0, 0.0], max = [0.4, 0.5] }
[[body]]
name = "b"
kind = "solid"
material = "b"
shape = { type = "box", min = [0.4, 0.0], max = [1.0, 0.5] }
[time]
end = 0.01
[output]
vtk = false
"#;
    let (s, dir) = run_text(text, "box", &[]);
    assert!(s.steps > 10);
    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    let (mut heat, mut spread) = (0.0, (f64::INFINITY, f64::NEG_INFINITY));
    for line in csv.lines().skip(1) {
        let t: f64 = line.rsplit(',').nth(1).unwrap().parse().unwrap();
        let rho_c = if line.ends_with(",a") { 2.0 } else { 3.0 };
        heat += rho_c * t;
        spread = (spread.0.min(t), spread.1.max(t));
    }
    // 80 particles of rho c = 2 at 10, 120 of rho c = 3 at -5 (times dx^2).
    let start = 80.0 * 2.0 * 10.0 + 120.0 * 3.0 * -5.0;
    assert!(
        (heat - start).abs() <= 1e-12 * 1800.0,
        "{heat} against {start}"
    );
    assert!(
        spread.1 - spread.0 < 15.0,
        "the temperatures even out: {spread:?}"
    );
}

/// `sph check`'s message on a case it refuses with exit status 2.
fn refused(text: &str) -> String {
    let (code, stderr) = sph_check(text);
    assert_eq!(code, Some(2), "{stderr}");
    stderr
}

#[test]
fn bad_materials_are_errors_naming_them() {
    let two_slab = sph::base::bundled::Bundled::find("two-slab").unwrap().text;
    let e = refused(&two_slab.replace("conductivity = 10.0", "conductivity = 0.0"));
    assert!(e.contains("materials.conductor.conductivity"), "{e}");
    let e = refused(&two_slab.replace("conductivity = 10.0", "conductivity = -3.0"));
    assert!(e.contains("materials.conductor.conductivity"), "{e}");
    // A solution of slabs with a gap between them.
    let e = refused(&two_slab.replace(
        "min = [0.5, 0.0], max = [1.0",
        "min = [0.6, 0.0], max = [1.0",
    ));
    assert!(
        e.contains("analytic.solution = \"slabs\"") && e.contains("touch"),
        "{e}"
    );
}
