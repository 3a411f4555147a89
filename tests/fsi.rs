//! Fluid-structure interaction (issue 16): an elastic plate under water takes the water's
//! weight. The plate is sub-stepped inside the fluid's steps and loaded by the fluid's force
//! on its particles; under a column of water it deflects as the same plate alone does under
//! the same load as gravity, and within 5 % of thin-plate theory (docs/validation.md §10).

use crate::common;

use common::run_text;

/// The mean of column `c` of observer `name` over t >= `from`.
fn mean_after(dir: &std::path::Path, name: &str, c: usize, from: f64) -> f64 {
    let values: Vec<f64> = common::observer_rows(dir, name)
        .into_iter()
        .filter(|r| r[0] >= from)
        .map(|r| r[c])
        .collect();
    values.iter().sum::<f64>() / values.len() as f64
}

/// The bundled plate (4 particles through, 1 m between its clamps) under `water` of water, or
/// alone under gravity `g`.
fn plate(water: Option<f64>, g: f64, end: f64) -> String {
    let fluid = match water {
        Some(depth) => format!(
            r#"[materials.water]
density = 1000.0
kinematic_viscosity = 1e-6
sound_speed = 88.6
[[body]]
name = "water"
kind = "fluid"
material = "water"
shape = {{ type = "box", min = [0.0, 0.0], max = [1.0, {depth}] }}
[[body]]
name = "left"
kind = "wall"
shape = {{ type = "box", min = [-0.1, 0.0], max = [0.0, {top}] }}
[[body]]
name = "right"
kind = "wall"
shape = {{ type = "box", min = [1.0, 0.0], max = [1.1, {top}] }}
"#,
            top = depth + 0.5
        ),
        None => String::new(),
    };
    format!(
        r#"name = "plate"
[particles]
dx = 0.0125
kernel = "quintic"
h_ratio = 1.0
[materials.aluminium]
density = 2700.0
youngs_modulus = 67.5e9
poisson_ratio = 0.3
constitutive = "saint-venant-kirchhoff"
[forces]
gravity = [0.0, {g}]
[[body]]
name = "plate"
kind = "elastic"
material = "aluminium"
shape = {{ type = "box", min = [-0.05, -0.05], max = [1.05, 0.0] }}
clamp = {{ type = "union", of = [
    {{ type = "box", min = [-0.05, -0.05], max = [0.0, 0.0] }},
    {{ type = "box", min = [1.0, -0.05], max = [1.05, 0.0] }},
] }}
{fluid}[[observer]]
name = "mid"
kind = "displacement"
body = "plate"
at = [0.5, -0.025]
interval = 0.0005
[time]
end = {end}
[output]
vtk = false
"#
    )
}

#[test]
fn water_on_a_plate_loads_it_with_its_weight() {
    // Water 0.5 m deep: q = g (rho_f H_f + rho_s h) = 9.81 (500 + 135) Pa, which the plate
    // alone takes from gravity q / (rho_s h) = 46.14 m/s^2. To t = 0.1 s, the mean over the
    // second half (about 3.5 of the plate's periods): measured -2.1918e-5 m, +0.29 % of the
    // plate alone and +4.4 % of thin-plate theory. Run on to 0.2 s, as this test was before,
    // the mean over t = 0.1-0.2 s is 0.1 % from the one over 0.05-0.1 s; the bundled 2 m of
    // water is `sph validate water-on-plate`.
    let (s, dir) = run_text(&plate(Some(0.5), -9.81, 0.1), "plate", &[]);
    let cost = s.structure.expect("the plate's sub-steps are reported");
    // c_p = 5.8 km/s against the water's c0 = 88.6 m/s
    assert!(cost.substeps_per_step >= 10, "{cost:?}");
    assert!(cost.time_share > 0.0 && cost.time_share < 1.0, "{cost:?}");
    let under_water = mean_after(dir.path(), "mid", 2, 0.05);
    // The plate alone rings about its static deflection without damping: the middle of its
    // range over whole periods (0.1 s holds about 7).
    let (_, alone) = run_text(&plate(None, -46.14, 0.1), "plate", &[]);
    let uy: Vec<f64> = common::observer_rows(alone.path(), "mid")
        .into_iter()
        .map(|r| r[2])
        .collect();
    let (lo, hi) = uy
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), &u| (lo.min(u), hi.max(u)));
    let static_deflection = 0.5 * (lo + hi);
    let thin_plate = -9.81 * 635.0 / (384.0 * 67.5e9 * 0.05f64.powi(3) / (12.0 * 0.91));
    println!(
        "under water {under_water:e}, alone {static_deflection:e}, thin-plate theory {thin_plate:e}"
    );
    assert!(
        (under_water / static_deflection - 1.0).abs() < 0.02,
        "under water {under_water:e}, alone {static_deflection:e} (thin-plate theory {thin_plate:e})"
    );
    // The issue's limit, at 4 particles through (Timoshenko's shear is +3.4 % of it).
    assert!(
        (under_water / thin_plate - 1.0).abs() < 0.05,
        "under water {under_water:e} against thin-plate theory {thin_plate:e}"
    );
}

#[test]
fn the_fluid_pushes_on_the_plate_as_hard_as_the_plate_on_the_fluid() {
    // At rest, hydrostatic: the fluid's force on the plate's particles is the water's weight
    // above it, rho g H L = 4905 N/m (measured 4905.83), which the vertical side walls do not
    // share.
    let case = sph::Case::parse(&plate(Some(0.5), -9.81, 1e-3), "plate", &[]).unwrap();
    let sim = sph::Simulation::<2>::new(&case).unwrap();
    let p = &sim.particles;
    let on_plate: f64 = (0..p.len())
        .filter(|&i| p.kind[i] == sph::store::particles::Kind::Elastic)
        .map(|i| p.fluid_force[i][1])
        .sum();
    // And the water at rest: all its supports (the plate and the walls) hold its weight.
    let n = p.n_material;
    let on_fluid: f64 = (0..n)
        .map(|i| p.mass[i] * (p.acceleration[i][1] + 9.81))
        .sum();
    assert!((on_plate / -4905.0 - 1.0).abs() < 1e-3, "{on_plate}");
    assert!(
        ((on_fluid + on_plate) / 4905.0).abs() < 1e-5,
        "{on_fluid} {on_plate}"
    );
}

#[test]
fn an_elastic_body_in_a_flow_takes_its_observers() {
    let text = plate(Some(0.5), -9.81, 1e-4)
        + "[[observer]]\nname = \"load\"\nkind = \"force\"\nbody = \"plate\"\n";
    let (s, _dir) = run_text(&text, "plate", &[]);
    assert!(s.observers.contains_key("load") && s.observers.contains_key("mid"));
}

#[test]
fn an_elastic_body_in_a_corrected_scheme_is_refused() {
    let text =
        plate(Some(0.5), -9.81, 0.01).replace("h_ratio = 1.0", "h_ratio = 1.0\nscheme = \"cspm\"");
    let (code, err) = common::sph_check(&text);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("body `plate`: an elastic body in a flow")
            && err.contains("particles.scheme = \"cspm\" is not built for it"),
        "{err}"
    );
}

#[test]
fn the_water_pushes_the_rubber_gate_open() {
    // The bundled elastic-gate (Antoci 2007) over its first 0.03 s: the water's pressure swings
    // the gate's free foot downstream and, on its arc about the clamp, up; the full run's
    // curve is docs/validation.md §10's picture.
    let dir = tempfile::tempdir().unwrap();
    let s = common::run_bundled_in(
        "elastic-gate",
        &["time.end=0.03", "output.interval=0.03"],
        dir.path(),
    );
    assert_eq!(s.particles.lost, 0);
    let tip = common::observer_rows(dir.path(), "tip");
    let last = tip.last().unwrap();
    let (ux, uy) = (last[1], last[2]);
    // The full run: ux 4.1e-3 m at t = 0.02 s, 0.0148 at 0.04.
    assert!(ux > 5e-3 && ux < 0.02, "{last:?}");
    // Up along the arc about the clamp, 0.079 m above: uy about ux^2 / (2 R), R ~ 0.08 m.
    assert!(uy > 0.0 && uy < ux * ux / 0.08, "{last:?}");
    // The tip moved downstream every sample after the first ones.
    assert!(
        tip.windows(2).skip(5).all(|w| w[1][1] >= w[0][1]),
        "{tip:?}"
    );
}

#[test]
fn particle_shifting_leaves_the_fluids_force_on_the_plate_alone() {
    // Shifting moves the fluid's positions only (the pair terms' exchange with the plate stays
    // the fluid's whole force on it): over the first 40 steps under 0.5 m of water, while the
    // plate starts to sag, the force on it with shifting is the force without, to 1e-4.
    let load = |shifting: bool| {
        let mut text = plate(Some(0.5), -9.81, 1.0);
        if shifting {
            text = text.replace("h_ratio = 1.0", "h_ratio = 1.0\nshifting = 0.5");
        }
        let case = sph::Case::parse(&text, "plate", &[]).unwrap();
        assert_eq!(
            matches!(case.disorder, sph::case::Disorder::Shifting(_)),
            shifting
        );
        let mut sim = sph::Simulation::<2>::new(&case).unwrap();
        for _ in 0..40 {
            sim.advance(0.25 * 0.0125 / 88.6).unwrap();
        }
        let p = &sim.particles;
        let shifted = p.shift.iter().any(|s| s.iter().any(|c| *c != 0.0));
        let on_plate: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == sph::store::particles::Kind::Elastic)
            .map(|i| p.fluid_force[i][1])
            .sum();
        (on_plate, shifted)
    };
    let ((plain, _), (shifted, moved)) = (load(false), load(true));
    assert!(moved, "shifting moved no particle");
    assert!(plain < -3000.0, "{plain}");
    assert!(
        (shifted / plain - 1.0).abs() < 1e-4,
        "{shifted} against {plain}"
    );
}
