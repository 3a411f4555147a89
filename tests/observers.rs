//! The point and line observers interpolate exactly for linear fields up to the walls: the
//! wall particles take part, each with the value that continues the field across its wall
//! (src/observe/measure.rs). Synthetic states: a field is set on the material, the walls'
//! values follow from it, and the observers are compared with the field at 0.25-1.5 dx from a
//! wall; for a field with curvature, with what a fit from the material alone gives there.

use sph::observe::measure::measure;
use sph::physics::approx::mls;
use sph::{Case, Simulation};

/// `points` evenly spaced on the line from `from` to `to` observing `quantities`.
fn line(name: &str, from: [f64; 2], to: [f64; 2], points: usize, quantities: &str) -> String {
    format!(
        "[[observer]]\nname = \"{name}\"\nkind = \"line\"\nfrom = [{}, {}]\nto = [{}, {}]\n\
         points = {points}\nquantities = [{quantities}]\n",
        from[0], from[1], to[0], to[1]
    )
}

/// The line from 1.5 dx to 0.25 dx off a wall at `wall` (a point on it) along `inward` (unit,
/// into the material), in 6 points 0.25 dx apart.
fn near_wall(name: &str, wall: [f64; 2], inward: [f64; 2], dx: f64, quantities: &str) -> String {
    let at = |f: f64| [wall[0] + f * dx * inward[0], wall[1] + f * dx * inward[1]];
    line(name, at(1.5), at(0.25), 6, quantities)
}

/// Each row of observer `name`: (its point, its quantities).
fn rows(sim: &Simulation<2>, name: &str) -> Vec<([f64; 2], Vec<f64>)> {
    let o = sim.case.observers.iter().find(|o| o.name == name).unwrap();
    measure(sim, o)
        .into_iter()
        .map(|r| ([r[1], r[2]], r[3..].to_vec()))
        .collect()
}

/// The old interpolation, from the material particles alone (one-sided at a wall), of the
/// material's `field` at `point`.
fn material_only(sim: &Simulation<2>, point: &[f64; 2], field: impl Fn(usize) -> f64) -> f64 {
    let p = &sim.particles;
    let kernel = &sim.kernel;
    let mut samples = Vec::new();
    sim.neighbors()
        .for_each_near_by_id(&p.x, &p.id, point, kernel.support_radius(), |j, r, r2| {
            if j < p.n_material {
                samples.push((j, r, p.mass[j] / p.rho[j] * kernel.w(r2.sqrt())));
            }
        });
    let mut weights = Vec::new();
    assert_eq!(
        mls::linear_weights(&samples, &mut weights),
        mls::Fit::Linear
    );
    weights.iter().map(|&(j, c)| c * field(j)).sum()
}

/// Sets every material particle's velocity to `v(x)`.
fn set_velocity(sim: &mut Simulation<2>, v: impl Fn(&[f64; 2]) -> [f64; 2]) {
    let p = &mut sim.particles;
    for i in 0..p.n_material {
        p.v[i] = v(&p.x[i]);
    }
}

/// Asserts every row of observer `name` has (vx, vy) = v(point) within `tolerance` of
/// `scale`.
fn assert_velocity(
    sim: &Simulation<2>,
    name: &str,
    v: impl Fn(&[f64; 2]) -> [f64; 2],
    scale: f64,
    tolerance: f64,
) {
    let rows = rows(sim, name);
    assert_eq!(rows.len(), 6);
    let mut worst: f64 = 0.0;
    for (x, q) in rows {
        let exact = v(&x);
        for k in 0..2 {
            let error = (q[k] - exact[k]).abs() / scale;
            worst = worst.max(error);
            assert!(
                error < tolerance,
                "{name} at {x:?}: v[{k}] = {} against {} ({error:e})",
                q[k],
                exact[k]
            );
        }
    }
    println!("{name}: largest relative error {worst:.2e}");
}

/// A channel 0.6 x 1 periodic along x, dx = 0.05, between a resting plate below and a plate
/// moving at (1, 0) above, walls of any shape (`wall_velocity` the model), with lines near
/// the moving plate and near the resting one.
fn channel(wall_velocity: &str, extra: &str) -> Case {
    let dx = 0.05;
    let mut text = format!(
        r#"name = "channel"
[domain]
min = [0.0, 0.0]
max = [0.6, 1.0]
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
wall_velocity = "{wall_velocity}"
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 1.0
[[body]]
name = "fluid"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0], max = [0.6, 1.0] }}
[[body]]
name = "floor"
kind = "wall"
shape = {{ type = "box", min = [0.0, -0.2], max = [0.6, 0.0] }}
[[body]]
name = "lid"
kind = "wall"
velocity = [1.0, 0.0]
shape = {{ type = "box", min = [0.0, 1.0], max = [0.6, 1.2] }}
[time]
end = 1.0
"#
    );
    text += &near_wall("top", [0.313, 1.0], [0.0, -1.0], dx, "\"vx\", \"vy\"");
    text += &near_wall("bottom", [0.313, 0.0], [0.0, 1.0], dx, "\"vx\", \"vy\"");
    text += extra;
    Case::parse(&text, "channel.toml", &[]).unwrap()
}

#[test]
fn couette_flow_is_observed_exactly_up_to_walls_of_any_shape() {
    // Every no-slip rule: the observers take the mirror value whatever the viscous term sees.
    for model in ["mirror", "adami", "morris"] {
        let case = channel(model, "");
        let mut sim = Simulation::<2>::new(&case).unwrap();
        let couette = |x: &[f64; 2]| [x[1], 0.0];
        set_velocity(&mut sim, couette);
        assert_velocity(&sim, "top", couette, 1.0, 1e-10);
        assert_velocity(&sim, "bottom", couette, 1.0, 1e-10);
    }
}

#[test]
fn couette_flow_is_observed_exactly_up_to_the_v1_box_walls() {
    // The bundled v1 case, 10 x 20 particles (dx = 5e-5 in a 0.5 mm x 1 mm channel).
    let dx = 5e-5;
    let mut text = sph::base::bundled::Bundled::find("couette")
        .unwrap()
        .text
        .to_string();
    text += &near_wall("top", [2.13e-4, 1e-3], [0.0, -1.0], dx, "\"vx\", \"vy\"");
    text += &near_wall("bottom", [2.13e-4, 0.0], [0.0, 1.0], dx, "\"vx\", \"vy\"");
    let set = [sph::Override::parse("particles.dx=5e-5").unwrap()];
    let case = Case::parse(&text, "couette", &set).unwrap();
    let mut sim = Simulation::<2>::new(&case).unwrap();
    assert!(matches!(
        sim.fluid_walls(),
        Some(sph::solver::FluidWalls::Box(_))
    ));
    let (u, l) = (1.25e-5, 1e-3);
    let couette = |x: &[f64; 2]| [u * x[1] / l, 0.0];
    set_velocity(&mut sim, couette);
    assert_velocity(&sim, "top", couette, u, 1e-10);
    assert_velocity(&sim, "bottom", couette, u, 1e-10);
}

#[test]
fn a_turning_container_turns_its_observed_water_exactly() {
    // Solid-body rotation in a circular container turning with it: linear, and at rest
    // relative to the curved wall on its surface.
    let (dx, omega) = (0.05, 2.0);
    let mut text = format!(
        r#"name = "turning"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 1.0
[[body]]
name = "fluid"
kind = "fluid"
shape = {{ type = "circle", center = [0.0, 0.0], radius = 1.0 }}
[[body]]
name = "drum"
kind = "wall"
container = true
angular_velocity = {omega}
shape = {{ type = "circle", center = [0.0, 0.0], radius = 1.0 }}
[time]
end = 1.0
"#
    );
    let angle: f64 = 0.3;
    let (c, s) = (angle.cos(), angle.sin());
    text += &near_wall("rim", [c, s], [-c, -s], dx, "\"vx\", \"vy\"");
    let case = Case::parse(&text, "turning.toml", &[]).unwrap();
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let rotation = |x: &[f64; 2]| [-omega * x[1], omega * x[0]];
    set_velocity(&mut sim, rotation);
    assert_velocity(&sim, "rim", rotation, omega, 1e-10);
}

#[test]
fn flow_along_a_free_slip_wall_is_observed_exactly() {
    // u = (a + b x, -b y): no flow through the floor y = 0 and no shear on it.
    let dx = 0.05;
    let mut text = format!(
        r#"name = "slip"
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 1.0
[[body]]
name = "fluid"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }}
[[body]]
name = "tank"
kind = "wall"
container = true
slip = true
shape = {{ type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }}
[time]
end = 1.0
"#
    );
    text += &near_wall("floor", [0.513, 0.0], [0.0, 1.0], dx, "\"vx\", \"vy\"");
    let case = Case::parse(&text, "slip.toml", &[]).unwrap();
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let (a, b) = (0.7, 0.4);
    let slip = |x: &[f64; 2]| [a + b * x[0], -b * x[1]];
    set_velocity(&mut sim, slip);
    assert_velocity(&sim, "floor", slip, a, 1e-10);
}

/// The band 0-2 dx off a wall at `wall` along `inward` in 17 points dx/8 apart.
fn band(name: &str, wall: [f64; 2], inward: [f64; 2], dx: f64, quantity: &str) -> String {
    let at = |f: f64| [wall[0] + f * dx * inward[0], wall[1] + f * dx * inward[1]];
    line(name, at(0.0), at(2.0), 17, &format!("\"{quantity}\""))
}

/// Observer `name`'s band (`band`) of a field with curvature, `exact` at each point and
/// `field` of the material: the errors with the walls and from the material alone at each
/// distance from the wall (in dx), and the interpolation's error at `inside`, a point whose
/// support holds no boundary particle. Asserts that with the walls the error at the wall and
/// up to 0.25 dx off it is smaller, and that across the band it is at most the interior's.
///
/// A linear fit of a field with curvature f'' errs by about f'' sigma^2 / 2 wherever its
/// support is full, sigma^2 the kernel's second moment; the walls' mirror values keep the
/// support full (with the curvature's sign flipped behind the wall), so the error falls
/// from the interior's to nearly 0 at the wall. The material alone extrapolates there, and
/// errs by more at the wall; between about 0.4 dx and 2 dx its extrapolating weights cancel
/// part of the curvature error, and it is the closer one there (not asserted; printed).
fn assert_walls_help(
    sim: &Simulation<2>,
    name: &str,
    wall: [f64; 2],
    inside: [f64; 2],
    exact: impl Fn(&[f64; 2]) -> f64,
    field: impl Fn(usize) -> f64,
) {
    let dx = sim.case.dx;
    let interior = (material_only(sim, &inside, &field) - exact(&inside)).abs();
    let (mut worst_walls, mut worst_alone): (f64, f64) = (0.0, 0.0);
    for (x, q) in rows(sim, name) {
        let eta = (x[0] - wall[0]).hypot(x[1] - wall[1]) / dx;
        let walls = (q[0] - exact(&x)).abs();
        let alone = (material_only(sim, &x, &field) - exact(&x)).abs();
        println!("{name} {eta:.3} dx off the wall: with walls {walls:.3e}, alone {alone:.3e}");
        if eta <= 0.25 + 1e-9 {
            assert!(walls < alone, "{name} at {x:?}: {walls:e} >= {alone:e}");
        }
        (worst_walls, worst_alone) = (worst_walls.max(walls), worst_alone.max(alone));
    }
    println!(
        "{name}: largest with walls {worst_walls:.3e}, alone {worst_alone:.3e}, interior {interior:.3e}"
    );
    assert!(worst_walls < worst_alone, "{name}");
    assert!(worst_walls <= 1.01 * interior, "{name}");
}

#[test]
fn a_curved_profile_is_observed_at_a_moving_wall_without_extrapolating() {
    // Couette-Poiseuille u = y + 4 y (1 - y): no-slip at both plates, curved.
    let dx = 0.05;
    let bands = band("lid", [0.313, 1.0], [0.0, -1.0], dx, "vx")
        + &band("floor", [0.313, 0.0], [0.0, 1.0], dx, "vx");
    let case = channel("mirror", &bands);
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let u = |y: f64| y + 4.0 * y * (1.0 - y);
    set_velocity(&mut sim, |x| [u(x[1]), 0.0]);
    let v = |j: usize| sim.particles.v[j][0];
    let inside = [0.313, 0.5];
    assert_walls_help(&sim, "lid", [0.313, 1.0], inside, |x| u(x[1]), v);
    assert_walls_help(&sim, "floor", [0.313, 0.0], inside, |x| u(x[1]), v);
}

/// A heat plate 1 x 1 (dx = 0.05) with the bottom at T = 1 and the top at 0, insulated sides
/// (mirrored ghosts); lines near the bottom and the top.
fn heat_plate() -> Case {
    let dx = 0.05;
    let mut text = format!(
        r#"name = "plate"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
[particles]
dx = {dx}
kernel = "quintic"
h_ratio = 1.0
[boundary.bottom]
type = "dirichlet"
temperature = 1.0
[boundary.top]
type = "dirichlet"
temperature = 0.0
[boundary.left]
type = "insulated"
[boundary.right]
type = "insulated"
[material]
density = 1.0
conductivity = 1.0
specific_heat = 1.0
[time]
end = 1.0
"#
    );
    text += &near_wall("bottom", [0.513, 0.0], [0.0, 1.0], dx, "\"T\"");
    text += &near_wall("top", [0.513, 1.0], [0.0, -1.0], dx, "\"T\"");
    text += &band("hot", [0.513, 0.0], [0.0, 1.0], dx, "T");
    text += &band("cold", [0.513, 1.0], [0.0, -1.0], dx, "T");
    Case::parse(&text, "plate.toml", &[]).unwrap()
}

#[test]
fn temperatures_near_heat_walls_take_the_ghosts_in() {
    let case = heat_plate();
    let mut sim = Simulation::<2>::new(&case).unwrap();
    let n = sim.particles.n_material;
    // Linear and meeting both walls: exact.
    let linear = |y: f64| 1.0 - y;
    let t: Vec<f64> = (0..n).map(|i| linear(sim.particles.x[i][1])).collect();
    sim.set_temperature(&t);
    for name in ["bottom", "top"] {
        for (x, q) in rows(&sim, name) {
            assert!(
                (q[0] - linear(x[1])).abs() < 1e-10,
                "{name} at {x:?}: {}",
                q[0]
            );
        }
    }
    // Curved.
    let curved = |y: f64| 1.0 - y + 3.0 * y * (1.0 - y);
    let t: Vec<f64> = (0..n).map(|i| curved(sim.particles.x[i][1])).collect();
    sim.set_temperature(&t);
    let t = |j: usize| sim.particles.temperature[j];
    let inside = [0.513, 0.5];
    assert_walls_help(&sim, "hot", [0.513, 0.0], inside, |x| curved(x[1]), t);
    assert_walls_help(&sim, "cold", [0.513, 1.0], inside, |x| curved(x[1]), t);
}

#[test]
fn observed_values_do_not_depend_on_the_thread_count() {
    let case = channel("mirror", "");
    let observe = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::<2>::new(&case).unwrap();
            set_velocity(&mut sim, |x| [x[1] * (2.0 - x[1]), 0.1 * x[0]]);
            let dt = sph::solver::integrate::chosen_dt(&case).0;
            for _ in 0..20 {
                sim.advance(dt).unwrap();
            }
            let mut values = rows(&sim, "top");
            values.extend(rows(&sim, "bottom"));
            values
        })
    };
    let (one, two) = (observe(1), observe(2));
    for ((x1, q1), (x2, q2)) in one.iter().zip(&two) {
        assert_eq!(x1, x2);
        let (b1, b2): (Vec<u64>, Vec<u64>) = (
            q1.iter().map(|q| q.to_bits()).collect(),
            q2.iter().map(|q| q.to_bits()).collect(),
        );
        assert_eq!(b1, b2, "at {x1:?}");
    }
}
