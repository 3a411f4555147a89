//! Conjugate heat transfer (issue 15): solid bodies in a flow are its walls and conduct into
//! it, and into each other, with the harmonic mean of the conductivities. Against the series
//! solution, heat conserved with the fluid moving, the solid a no-slip wall like a wall body,
//! bad input.

use crate::common;

use common::{run_bundled, run_text, sph_check};

/// Layers along x between walls at `t_left` and `t_right`, periodic along y, a strip 10 dx
/// high: each layer (kind, width, k, rho, c), kind "fluid" (all fluids share the first
/// fluid's material) or "solid". The fluid is still: no gravity, c0 = `c0`.
fn layers(
    layers: &[(&str, f64, f64, f64, f64)],
    t_left: f64,
    t_right: f64,
    dx: f64,
    c0: f64,
    end: f64,
) -> String {
    let height = 10.0 * dx;
    let width: f64 = layers.iter().map(|l| l.1).sum();
    let start = 0.5 * (t_left + t_right);
    let fluid = layers
        .iter()
        .find(|l| l.0 == "fluid")
        .expect("a fluid layer");
    let mut text = format!(
        r#"name = "layers"
[domain]
min = [0.0, 0.0]
max = [{width}, {height}]
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[particles]
dx = {dx}
[material]
density = {}
conductivity = {}
specific_heat = {}
kinematic_viscosity = 0.01
sound_speed = {c0}
initial_temperature = {start}
[time]
end = {end}
[analytic]
solution = "slabs"
[output]
vtk = false
"#,
        fluid.3, fluid.2, fluid.4
    );
    let mut x = 0.0;
    for (i, &(kind, w, k, rho, c)) in layers.iter().enumerate() {
        let material = if kind == "solid" {
            text += &format!(
                "[materials.m{i}]\nconductivity = {k}\ndensity = {rho}\nspecific_heat = {c}\n\
                 initial_temperature = {start}\n"
            );
            format!("material = \"m{i}\"\n")
        } else {
            String::new()
        };
        text += &format!(
            "[[body]]\nname = \"layer{i}\"\nkind = \"{kind}\"\n{material}\
             shape = {{ type = \"box\", min = [{x}, 0.0], max = [{}, {height}] }}\n",
            x + w
        );
        x += w;
    }
    text += &common::end_walls(t_left, t_right, x, height, dx);
    text
}

#[test]
fn a_wall_between_still_fluids_meets_the_series_solution() {
    // 50 particles across, the wall 5 times as conductive as the fluid; measured: L2 0.030 %,
    // max 0.033 %, the wall's faces within 0.012 % of the range.
    let s = run_bundled("wall-between-fluids", &[]);
    let (l2, interface) = common::layer_errors(&s);
    assert!(l2 <= 1e-2, "L2 {l2}");
    assert!(interface <= 1e-2, "the wall's faces {interface}");
    // 400 fluid particles and the wall's 100.
    assert_eq!(
        s.particles.material, 500,
        "the wall's particles are material"
    );
}

#[test]
fn walls_of_other_materials_and_sizes_meet_the_series_solution() {
    // 2 m across in 40 particles, at 300 and 400: fluid (k 1), an insulating solid (k 0.25), a
    // conducting one (k 4) touching it, fluid; rho c differ, kappa = 0.1 in each, so the
    // slowest mode decays as about exp(-0.25 t): steady by t = 80. Measured: L2 0.091 %, the
    // interfaces within 0.11 %.
    let text = layers(
        &[
            ("fluid", 0.6, 1.0, 2.0, 5.0),
            ("solid", 0.3, 0.25, 0.5, 5.0),
            ("solid", 0.5, 4.0, 8.0, 5.0),
            ("fluid", 0.6, 1.0, 2.0, 5.0),
        ],
        300.0,
        400.0,
        0.05,
        2.0,
        80.0,
    );
    let (s, _dir) = run_text(&text, "layers", &[]);
    let (l2, interface) = common::layer_errors(&s);
    assert!(l2 <= 1e-2, "L2 {l2}");
    assert!(interface <= 1e-2, "interfaces {interface}");
}

/// final.csv of a run: its header's columns and its rows.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(dir: &std::path::Path) -> Table {
        let csv = std::fs::read_to_string(dir.join("final.csv")).unwrap();
        let mut lines = csv
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect());
        Table {
            header: lines.next().unwrap(),
            rows: lines.collect(),
        }
    }

    /// Column `name` of the rows of kind `kind`, as numbers.
    fn column(&self, kind: &str, name: &str) -> Vec<f64> {
        let at = |n: &str| self.header.iter().position(|h| h == n).unwrap();
        let (k, c) = (at("kind"), at(name));
        self.rows
            .iter()
            .filter(|r| r[k] == kind)
            .map(|r| r[c].parse().unwrap())
            .collect()
    }
}

#[test]
fn an_insulated_box_of_moving_fluid_and_a_solid_keeps_its_heat() {
    // The heated cavity with every wall insulated, a solid block of another material in it
    // (rho c = 6 against the fluid's 1), warm on the left and cool on the right: the fluid
    // turns over around the block, which conducts into it. The heat sum m c T, rho0 dx^2 c T
    // over the fluid and rho_s dx^2 c_s T over the block, stays to round-off (measured 4.4e-16
    // of it at t = 5, the fluid at 0.021 m/s).
    let text = sph::base::bundled::Bundled::find("heated-cavity-1e3")
        .unwrap()
        .text
        .replace("temperature = 1.0\n", "")
        .replace("temperature = 0.0\n", "");
    let text = text
        .split("# The cold wall's Nusselt")
        .next()
        .unwrap()
        .to_string()
        + r#"
[materials.block]
density = 3.0
specific_heat = 2.0
conductivity = 0.05
[[body]]
name = "block"
kind = "solid"
material = "block"
shape = { type = "box", min = [0.3, 0.3], max = [0.5, 0.5] }
[initial]
temperature = "1 - x"
[time]
end = 5.0
[output]
vtk = false
"#;
    // The fluid fills the cavity around the block.
    let text = text.replacen(
        "shape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }",
        "shape = { type = \"difference\", of = [\
         { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }, \
         { type = \"box\", min = [0.3, 0.3], max = [0.5, 0.5] }] }",
        1,
    );
    let (s, dir) = run_text(&text, "box", &[]);
    assert!(s.steps > 1000);
    let table = Table::read(dir.path());
    let (fluid_t, solid_t) = (table.column("fluid", "T"), table.column("solid", "T"));
    let solid_x = table.column("solid", "x");
    assert_eq!(solid_t.len(), 100, "the block's 10 x 10 particles");
    let speed = table
        .column("fluid", "vx")
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(speed > 1e-3, "the fluid moves: {speed}");
    // The block's particles stay where they start; the lattice's 1 - x sums to 2500 / 2.
    let block_start: f64 = solid_x.iter().map(|x| 1.0 - x).sum();
    let start = (1250.0 - block_start) + 6.0 * block_start;
    let heat = fluid_t.iter().sum::<f64>() + 6.0 * solid_t.iter().sum::<f64>();
    assert!(
        (heat - start).abs() <= 1e-11 * start,
        "{heat} against {start}"
    );
    // Heat went into the block and out of it: its temperatures are not where they began.
    let moved = solid_t
        .iter()
        .zip(&solid_x)
        .fold(0.0f64, |m, (t, x)| m.max((t - (1.0 - x)).abs()));
    assert!(moved > 1e-3, "the block conducts: {moved}");
}

/// A channel along x, periodic, driven by a body force, between plates at y < 0.2 and
/// y > 0.8 of kind `plate` ("wall" or "solid"); the fluid carries a temperature (1 to 0 from
/// bottom to top) that does not act on it.
fn channel(plate: &str) -> String {
    let material = if plate == "solid" {
        "material = \"plate\"\n"
    } else {
        ""
    };
    let mut text = r#"name = "channel"
[domain]
min = [0.0, 0.0]
max = [0.2, 1.0]
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[particles]
dx = 0.02
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 5.0
conductivity = 0.1
specific_heat = 1.0
[materials.plate]
density = 2.0
conductivity = 0.1
specific_heat = 1.0
[forces]
body = [1.0, 0.0]
[initial]
temperature = "1 - y"
[time]
end = 0.5
[output]
vtk = false
[[body]]
name = "water"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.2], max = [0.2, 0.8] }
"#
    .to_string();
    for (name, y) in [("floor", [0.0, 0.2]), ("ceiling", [0.8, 1.0])] {
        text += &format!(
            "[[body]]\nname = \"{name}\"\nkind = \"{plate}\"\n{material}\
             shape = {{ type = \"box\", min = [0.0, {}], max = [0.2, {}] }}\n",
            y[0], y[1]
        );
    }
    text
}

#[test]
fn a_solid_plate_holds_the_fluid_as_a_wall_plate_does() {
    // The solid's diffusivity is the fluid's, so the step is the same; its particles reach
    // deeper than the wall's, out of the fluid's reach. Measured: 2.8e-15 apart at 0.33 m/s.
    let (wall, wall_dir) = run_text(&channel("wall"), "channel", &[]);
    let (solid, solid_dir) = run_text(&channel("solid"), "channel", &[]);
    assert_eq!(wall.steps, solid.steps);
    let (a, b) = (Table::read(wall_dir.path()), Table::read(solid_dir.path()));
    let (ua, ub) = (a.column("fluid", "vx"), b.column("fluid", "vx"));
    let top = ua.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(top > 0.05, "the flow develops: {top}");
    let apart = ua
        .iter()
        .zip(&ub)
        .chain(a.column("fluid", "vy").iter().zip(&b.column("fluid", "vy")))
        .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
    assert!(
        apart <= 1e-12 * top,
        "velocities differ by {apart} of {top}"
    );
}

#[test]
fn bad_conjugate_input_is_named() {
    // Without the exact solution, which would refuse the layers first.
    let case = sph::base::bundled::Bundled::find("wall-between-fluids")
        .unwrap()
        .text
        .split("[analytic]")
        .next()
        .unwrap();
    // The fluid carries no temperature: the solid cannot conduct into it.
    let fluid = case.split("[materials.wall]").next().unwrap();
    let (code, e) = sph_check(&case.replace(fluid, &fluid.replace("conductivity = 1.0\n", "")));
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("body `wall`") && e.contains("conductivity"),
        "{e}"
    );
    // Thinner than the kernel support.
    let (code, e) = sph_check(&case.replace(
        "min = [0.4, 0.0], max = [0.6, 0.2]",
        "min = [0.4, 0.0], max = [0.42, 0.2]",
    ));
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("body `wall`") && e.contains("thick"), "{e}");
    // A fluid reaching into the solid.
    let (code, e) = sph_check(&case.replace(
        "min = [0.0, 0.0], max = [0.4, 0.2]",
        "min = [0.0, 0.0], max = [0.5, 0.2]",
    ));
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("`wall`") && e.contains("`left`") && e.contains("overlap"),
        "{e}"
    );
    // Fluids of two materials.
    let two = case
        .replacen(
            "kind = \"fluid\"\nshape = { type = \"box\", min = [0.6",
            "kind = \"fluid\"\nmaterial = \"oil\"\nshape = { type = \"box\", min = [0.6",
            1,
        )
        .replace(
            "[materials.wall]",
            "[materials.oil]\ndensity = 0.9\nkinematic_viscosity = 0.02\nsound_speed = 10.0\n\
             conductivity = 0.5\nspecific_heat = 2.0\n[materials.wall]",
        );
    assert_ne!(two, case);
    let (code, e) = sph_check(&two);
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("`left`")
            && e.contains("`right`")
            && e.contains("fluids of different materials"),
        "{e}"
    );
}
