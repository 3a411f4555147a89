//! Heat in a flow (issue 15): natural convection in a heated cavity against de Vahl Davis
//! 1983, heat conserved in an insulated box of moving fluid, bad input.

use crate::common;

use common::{run_bundled, run_text, sph_check as check};

fn convection(s: &sph::output::summary::Summary) -> (f64, f64) {
    let e = s.error.as_ref().expect("de-vahl-davis");
    (e.l2_relative, e.max_relative)
}

#[test]
fn the_heated_cavity_at_ra_1e3_meets_de_vahl_davis() {
    // 25 x 25 (the bundled 50 x 50 runs in `sph validate heated-cavity-1e3`: Nu 1.104
    // (-1.2 %), u_max 3.622 (-0.7 %), v_max 3.681 (-0.4 %)); measured here: Nu -0.25 %,
    // the velocities within 0.52 %.
    let (nu, velocity) = convection(&run_bundled("heated-cavity-1e3", &["particles.dx=0.04"]));
    assert!(nu <= 0.02, "Nu off by {nu}");
    assert!(velocity <= 0.05, "u_max or v_max off by {velocity}");
}

#[test]
fn the_heated_cavity_at_ra_1e4_meets_de_vahl_davis() {
    // 40 x 40 (the bundled 50 x 50 runs in `sph validate heated-cavity-1e4`: Nu 2.233
    // (-0.4 %), u_max 16.082 (-0.6 %), v_max 19.475 (-0.7 %)); measured here: Nu 0.42 % off,
    // the velocities within 1.85 %.
    let (nu, velocity) = convection(&run_bundled("heated-cavity-1e4", &["particles.dx=0.025"]));
    assert!(nu <= 0.02, "Nu off by {nu}");
    assert!(velocity <= 0.05, "u_max or v_max off by {velocity}");
}

#[test]
fn the_heated_cavity_in_other_units_meets_de_vahl_davis() {
    // Ra = 1e3 in water-like units: rho 1000, c 4, kappa = k / (rho c) = 0.02, nu 0.0142,
    // g 9.81, walls at 310 and 300 K, beta = Ra nu kappa / (g dT L^3). 40 x 40 (the bundled
    // 50 x 50 in its own units is `sph validate heated-cavity-1e3`), to t = 0.5 L^2 / kappa,
    // averaged from 0.3 as there. (At 25 x 25 Nu is 2.6 % off here: c0 = 3 is 30 times
    // u_max where the bundled case's 2 is 55 times, and the coarse lattice feels it.)
    let text = sph::base::bundled::Bundled::find("heated-cavity-1e3")
        .unwrap()
        .text
        .replace("temperature = 1.0", "temperature = 310.0")
        .replace("temperature = 0.0", "temperature = 300.0")
        .replace("delta_t = 1.0", "delta_t = 10.0");
    let beta = 1e3 * 0.0142 * 0.02 / (9.81 * 10.0);
    let sets = [
        "particles.dx=0.025".to_string(),
        "material.density=1000.0".to_string(),
        "material.specific_heat=4.0".to_string(),
        "material.conductivity=80.0".to_string(),
        "material.kinematic_viscosity=0.0142".to_string(),
        "material.sound_speed=3.0".to_string(),
        "material.initial_temperature=305.0".to_string(),
        format!("material.thermal_expansion={beta}"),
        "forces.gravity=[0.0, -9.81]".to_string(),
        "time.end=25.0".to_string(),
        "analytic.average_from=15.0".to_string(),
        "output.vtk=false".to_string(),
    ];
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (s, _dir) = run_text(&text, "heated-cavity-1e3", &sets);
    let (nu, velocity) = convection(&s);
    assert!(nu <= 0.02, "Nu off by {nu}");
    assert!(velocity <= 0.05, "u_max or v_max off by {velocity}");
}

#[test]
fn an_insulated_box_of_moving_fluid_keeps_its_heat() {
    // The cavity with every wall insulated, warm on the left and cool on the right: the fluid
    // turns over (0.026 m/s by t = 5), and sum m c T (m and c the same for every particle)
    // stays to round-off (measured 1.5e-15 of it).
    let text = sph::base::bundled::Bundled::find("heated-cavity-1e3")
        .unwrap()
        .text
        .replace("temperature = 1.0\n", "")
        .replace("temperature = 0.0\n", "")
        .replace(
            "[analytic]",
            "[initial]\ntemperature = \"1 - x\"\n[analytic.x]",
        )
        .replace("solution = \"de-vahl-davis\"", "")
        .replace("average_from = 30.0\n", "")
        .replace("l2_tolerance = 0.02\n", "")
        .replace("max_tolerance = 0.05\n", "");
    let text = text.split("[analytic.x]").next().unwrap().to_string();
    let (s, dir) = run_text(&text, "box", &["time.end=5.0", "output.vtk=false"]);
    assert!(s.steps > 1000);
    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (kind, t, vx) = (column("kind"), column("T"), column("vx"));
    let (mut heat, mut start, mut speed) = (0.0, 0.0, 0.0f64);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[kind] != "fluid" {
            continue;
        }
        heat += f[t].parse::<f64>().unwrap();
        speed = speed.max(f[vx].parse::<f64>().unwrap().abs());
        start += 0.5; // the mean of 1 - x over the lattice is 1/2
    }
    assert!(speed > 1e-3, "the fluid moves: {speed}");
    assert!(
        (heat - start).abs() <= 1e-11 * start,
        "{heat} against {start}"
    );
}

#[test]
fn bad_thermal_input_is_named() {
    let cavity = sph::base::bundled::Bundled::find("heated-cavity-1e3")
        .unwrap()
        .text;
    // Thermal expansion without gravity: a warning, the case still runs (without the
    // comparison, which needs gravity).
    let without = cavity.split("[analytic]").next().unwrap();
    let (code, e) = check(&without.replace("gravity = [0.0, -1.0]", "gravity = [0.0, 0.0]"));
    assert_eq!(code, Some(0), "{e}");
    assert!(
        e.contains("warning") && e.contains("thermal_expansion"),
        "{e}"
    );
    // A conductivity <= 0 names the material.
    let (code, e) = check(&cavity.replace("conductivity = 0.01", "conductivity = 0.0"));
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("material.conductivity"), "{e}");
    // Thermal expansion on a fluid that carries no temperature.
    let (code, e) = check(&cavity.replace("conductivity = 0.01\n", ""));
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("thermal_expansion") && e.contains("conductivity"),
        "{e}"
    );
}
