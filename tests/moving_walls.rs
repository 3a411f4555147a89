//! Walls whose particles move (`moves = true`, src/boundary/motion.rs): a tank carried along at a
//! constant velocity carries its water exactly along (Galilean invariance), a square tank
//! turning about its centre turns its water as a solid body, and a run with moving walls
//! restarts to the bit.

use sph::solver::integrate::chosen_dt;
use sph::{Case, Simulation};

/// Water filling the unit square, in a square tank with `tank` keys, `initial` fields.
fn tank(tank: &str, initial: &str, extra: &str) -> Case {
    let text = format!(
        r#"name = "tank"
[domain]
min = [-0.5, -0.5]
max = [2.0, 1.5]
[particles]
dx = 0.025
kernel = "quintic"
h_ratio = 1.0
{extra}
[material]
density = 1.0
kinematic_viscosity = 0.01
sound_speed = 10.0
[[body]]
name = "water"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }}
[[body]]
name = "tank"
kind = "wall"
container = true
shape = {{ type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }}
{tank}
[initial]
{initial}
[time]
end = 1.0
[output]
vtk = false
plots = false
"#
    );
    Case::parse(&text, "tank.toml", &[]).unwrap()
}

fn advance(sim: &mut Simulation<2>, case: &Case, until: f64) {
    let dt = chosen_dt(case).0;
    while sim.time < until - 0.5 * dt {
        sim.advance(dt).unwrap();
    }
}

#[test]
fn a_tank_carried_along_carries_its_water_exactly_along() {
    let u = [0.3, -0.1];
    let case = tank(
        &format!("velocity = [{}, {}]\nmoves = true", u[0], u[1]),
        &format!("velocity = [{}, {}]", u[0], u[1]),
        "",
    );
    let mut sim = Simulation::<2>::new(&case).unwrap();
    // By id: the fluid is stored in cell order, which changes as it moves.
    let mut start = vec![[0.0; 2]; sim.particles.len()];
    for (i, &id) in sim.particles.id.iter().enumerate() {
        start[id] = sim.particles.x[i];
    }
    advance(&mut sim, &case, 1.0);
    let p = &sim.particles;
    let t = sim.time;
    // Every particle, water and tank, is where the motion took it: 0.3 m = 12 dx along x.
    for i in 0..p.len() {
        let x0 = start[p.id[i]];
        let expected = [x0[0] + u[0] * t, x0[1] + u[1] * t];
        let off = (p.x[i][0] - expected[0]).hypot(p.x[i][1] - expected[1]);
        assert!(off < 1e-9, "particle {} is {off:e} m off", p.id[i]);
    }
    for i in 0..p.n_material {
        let dv = (p.v[i][0] - u[0]).hypot(p.v[i][1] - u[1]);
        assert!(
            dv < 1e-9,
            "water particle {} moves {dv:e} m/s relative to the tank",
            p.id[i]
        );
        assert!((p.rho[i] - 1.0).abs() < 1e-9, "density {}", p.rho[i]);
    }
}

/// The L2 error of the velocity against a solid body rotation at 1 rad/s about (0.5, 0.5).
fn rotation_error(sim: &Simulation<2>) -> f64 {
    let p = &sim.particles;
    let (mut error, mut norm) = (0.0, 0.0);
    for i in 0..p.n_material {
        let (rx, ry) = (p.x[i][0] - 0.5, p.x[i][1] - 0.5);
        let exact = [-ry, rx];
        error += (p.v[i][0] - exact[0]).powi(2) + (p.v[i][1] - exact[1]).powi(2);
        norm += exact[0].powi(2) + exact[1].powi(2);
    }
    (error / norm).sqrt()
}

#[test]
fn a_turning_square_tank_turns_its_water_as_a_solid() {
    // Solid-body rotation at 1 rad/s with its pressure p = rho w^2 r^2 / 2, for a quarter turn.
    let initial = r#"velocity = ["-(y - 0.5)", "x - 0.5"]
pressure = "0.5 * ((x - 0.5)^2 + (y - 0.5)^2)""#;
    // Without density diffusion the acoustic noise of the start grows at Re = 70 (the circle
    // and square alike, resting or moving: L2 1.7-2.6 after half a radian); delta = 0.1 damps it.
    // Without the transport velocity, the enclosed flow's default: with it (p_b = rho0 c0^2)
    // the resting tank, whose corners hold the water back, sends a particle through its floor
    // at t = 0.86 (stable with p_b <= 0.25 rho0 c0^2; docs/validation.md).
    let turning = |moves: bool| {
        let case = tank(
            &format!("angular_velocity = 1.0\nmoves = {moves}"),
            initial,
            "density_diffusion = 0.1\ntransport_velocity = false",
        );
        let mut sim = Simulation::<2>::new(&case).unwrap();
        advance(&mut sim, &case, std::f64::consts::FRAC_PI_2);
        sim
    };
    let sim = turning(true);
    let error = rotation_error(&sim);
    // Measured 1.65 % (40 x 40 particles).
    assert!(
        error < 0.025,
        "L2 {error:e} against the solid-body rotation"
    );
    // Every particle stays in the tank, turned by a quarter turn: the same square.
    let p = &sim.particles;
    for i in 0..p.n_material {
        let inside = p.x[i].iter().all(|&c| (-0.01..=1.01).contains(&c));
        assert!(inside, "water particle {} at {:?}", p.id[i], p.x[i]);
    }
    // A tank whose particles stay in place (only its surface moves) cannot turn the water
    // rigidly: the corners hold it back (measured L2 40 %).
    let resting = rotation_error(&turning(false));
    assert!(
        resting > 5.0 * error,
        "resting walls: L2 {resting:e}, moving {error:e}"
    );
}

#[test]
fn a_run_with_moving_walls_restarts_to_the_bit() {
    let case = tank(
        "velocity = [\"0.2 * sin(3 * t)\", \"0\"]\nangular_velocity = 0.5\nmoves = true",
        "",
        "",
    );
    let dt = chosen_dt(&case).0;
    let mut straight = Simulation::<2>::new(&case).unwrap();
    let mut first = Simulation::<2>::new(&case).unwrap();
    for _ in 0..40 {
        straight.advance(dt).unwrap();
        first.advance(dt).unwrap();
    }
    let state = first.state();
    assert!(state.wall_motion.iter().any(|&x| x != 0.0));
    let mut resumed = Simulation::<2>::new(&case).unwrap();
    resumed.restore(state).unwrap();
    for _ in 0..40 {
        straight.advance(dt).unwrap();
        resumed.advance(dt).unwrap();
    }
    let (a, b) = (straight.state(), resumed.state());
    for (f, g) in a.fields.iter().zip(&b.fields) {
        let differ = f
            .values
            .iter()
            .zip(&g.values)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .count();
        assert_eq!(differ, 0, "{}: {differ} values differ", f.name);
    }
    assert!(a == b);
    // A state with moving walls does not fit a case without.
    let still = tank("", "", "");
    let e = Simulation::<2>::new(&still)
        .unwrap()
        .restore(straight.state())
        .unwrap_err();
    assert!(e.to_string().contains("moving walls"), "{e}");
}

#[test]
fn a_heat_case_refuses_walls_that_move() {
    let text = r#"name = "h"
[particles]
dx = 0.1
[material]
conductivity = 1.0
[[body]]
name = "plate"
kind = "solid"
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }
[[body]]
name = "rim"
kind = "wall"
container = true
temperature = 0.0
moves = true
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }
[time]
end = 1.0
"#;
    let e = Case::parse(text, "h.toml", &[]).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("body `rim`: moves = true"), "{e}");
}
