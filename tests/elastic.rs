//! Elastic bodies (issue 16): Gray, Monaghan & Swift 2001's oscillating plate against
//! thin-plate theory, in the bundled case and in other sizes and materials, its energy over
//! five periods, bad input. (The patch tests are src/structure/elastic.rs's unit tests.)

use crate::common;
use sph::validation::oscillating_plate::Oscillation;

use common::{run_text, sph_check};

/// A plate of free length `length` and thickness `thickness` (10 particles), clamped over
/// 0.3 `length` at x < 0, set ringing in its first mode with Gray's velocity, V_f = 0.01; run
/// for `periods` of thin-plate theory.
fn plate(length: f64, thickness: f64, youngs: f64, density: f64, nu: f64, periods: f64) -> String {
    let kl = sph::validation::oscillating_plate::FIRST_MODE;
    let k = kl / length;
    let (m, n) = (kl.sin() + kl.sinh(), kl.cos() + kl.cosh());
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let c_s = (youngs / (3.0 * (1.0 - 2.0 * nu)) / density).sqrt();
    let omega =
        (youngs * thickness.powi(2) * k.powi(4) / (12.0 * density * (1.0 - nu * nu))).sqrt();
    let end = periods * 2.0 * std::f64::consts::PI / omega;
    let clamp = 0.3 * length;
    let dx = thickness / 10.0;
    format!(
        r#"name = "plate"
[domain]
min = [{lo}, {ylo}]
max = [{hi}, {yhi}]
[particles]
dx = {dx}
[materials.m]
density = {density}
youngs_modulus = {youngs}
poisson_ratio = {nu}
[[body]]
name = "plate"
kind = "elastic"
material = "m"
shape = {{ type = "box", min = [{lo}, 0.0], max = [{length}, {thickness}] }}
clamp = {{ type = "box", min = [{lo}, 0.0], max = [0.0, {thickness}] }}
[initial]
velocity = ["0", "{v:.12} * ({m:.12} * (cos({k:.12} * x) - cosh({k:.12} * x)) - {n:.12} * (sin({k:.12} * x) - sinh({k:.12} * x))) / {q:.12}"]
[[observer]]
name = "energy"
kind = "energy"
interval = {sample}
[time]
end = {end}
[output]
vtk = false
[analytic]
solution = "oscillating-plate"
"#,
        lo = -clamp,
        hi = 1.1 * length,
        ylo = -0.5 * length,
        yhi = 0.5 * length,
        v = 0.01 * c_s,
        sample = end / 400.0,
    )
}

fn period_error(s: &sph::output::summary::Summary) -> f64 {
    s.error.as_ref().expect("the plate's period").l2_relative
}

#[test]
fn the_bundled_plate_rings_at_its_period_and_keeps_its_energy() {
    // Five periods (t = 1.3 s). Measured: period 0.2554 s against thin-plate theory's 0.2540
    // (+0.53 %; with a held clamp +2.07 %, +2.9 % nodal), kinetic + strain energy within
    // 1.5e-6 of its start.
    let dir = tempfile::tempdir().unwrap();
    let s = common::run_bundled_in(
        "oscillating-plate",
        &["time.end=1.3", "output.vtk=false"],
        dir.path(),
    );
    let error = period_error(&s);
    assert!(error <= 0.03, "period off by {error}");
    // The first upward crossing of the mean comes a period in.
    assert!(
        s.figure::<Oscillation>("oscillation").unwrap().periods >= 4,
        "{:?}",
        s.figure::<Oscillation>("oscillation")
    );
    let energy: Vec<f64> = common::observer_rows(dir.path(), "energy")
        .iter()
        .map(|f| f[1] + f[3])
        .collect();
    let drift = energy
        .iter()
        .fold(0.0f64, |m, e| m.max((e / energy[0] - 1.0).abs()));
    assert!(drift <= 0.02, "energy drifts by {drift}");
}

#[test]
fn plates_of_other_sizes_and_materials_ring_at_their_periods() {
    // One period each. Measured: L 0.3, H 0.02 (15 thick), E 5 MPa, rho 2000, nu 0.3: +0.23 %;
    // L 0.1, H 0.01, E 1 MPa, rho 800, nu 0.45: +0.34 % (held clamps: +2.1 and +2.7 %).
    for (length, thickness, youngs, density, nu) in
        [(0.3, 0.02, 5e6, 2000.0, 0.3), (0.1, 0.01, 1e6, 800.0, 0.45)]
    {
        let (s, _dir) = run_text(
            &plate(length, thickness, youngs, density, nu, 1.2),
            "plate",
            &[],
        );
        let error = period_error(&s);
        println!("L {length}, H {thickness}: period off by {error:+.4}");
        assert_eq!(
            s.figure::<Oscillation>("oscillation").unwrap().periods,
            1,
            "{:?}",
            s.figure::<Oscillation>("oscillation")
        );
        assert!(
            error <= 0.03,
            "L {length}, H {thickness}: period off by {error}"
        );
    }
}

#[test]
fn a_3d_beam_rings_at_beam_theorys_period() {
    // Gray's plate as a 3D beam of square section, 4 particles through and across (dx = 5
    // mm), its sides free: beam theory's omega^2 = E H^2 k^4 / (12 rho), a period of 0.2768 s.
    // One period. Measured: +0.16 % (5 through, two periods: +0.17 %).
    let kl = sph::validation::oscillating_plate::FIRST_MODE;
    let k = kl / 0.2;
    let (m, n) = (kl.sin() + kl.sinh(), kl.cos() + kl.cosh());
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let c_s = (2e6 / (3.0 * (1.0 - 2.0 * 0.3975)) / 1000.0f64).sqrt();
    let text = format!(
        r#"name = "beam"
[domain]
min = [-0.06, -0.1, -0.01]
max = [0.22, 0.12, 0.03]
[particles]
dx = 0.005
[materials.rubber]
density = 1000.0
youngs_modulus = 2e6
poisson_ratio = 0.3975
[[body]]
name = "beam"
kind = "elastic"
material = "rubber"
shape = {{ type = "box", min = [-0.06, 0.0, 0.0], max = [0.2, 0.02, 0.02] }}
clamp = {{ type = "box", min = [-0.06, 0.0, 0.0], max = [0.0, 0.02, 0.02] }}
[initial]
velocity = ["0", "{v:.12} * ({m:.12} * (cos({k:.12} * x) - cosh({k:.12} * x)) - {n:.12} * (sin({k:.12} * x) - sinh({k:.12} * x))) / {q:.12}", "0"]
[time]
end = 0.34
[output]
vtk = false
[analytic]
solution = "oscillating-plate"
"#,
        v = 0.01 * c_s,
    );
    let (s, _dir) = run_text(&text, "beam", &[]);
    let o = s
        .figure::<Oscillation>("oscillation")
        .expect("the beam's period");
    println!("3D beam: period {} against {}", o.period, o.theory);
    assert!((o.theory - 0.2768).abs() < 1e-4, "{o:?}");
    assert_eq!(o.periods, 1, "{o:?}");
    let error = period_error(&s);
    assert!(error <= 0.03, "period off by {error}");
}

#[test]
fn a_clamp_whose_face_does_not_mirror_the_particles_is_held_and_warned_of() {
    // The bundled plate's clamp face lies halfway between two columns (x = 0): reflected, no
    // warning. Moved to x = 0.0005, a quarter spacing, it is held, and the run says so.
    let text = sph::base::bundled::Bundled::find("oscillating-plate")
        .unwrap()
        .text
        .to_string();
    for (text, reflected) in [
        (text.clone(), true),
        (
            text.replace("max = [0.0, 0.02] }", "max = [0.0005, 0.02] }"),
            false,
        ),
    ] {
        let case = sph::Case::parse(&text, "plate", &[]).unwrap();
        let sim = sph::Simulation::<2>::new(&case).unwrap();
        assert_eq!(sim.elastic_bodies()[0].reflected(), reflected);
        let warned = sim
            .warnings()
            .iter()
            .any(|w| w.contains("body `plate`") && w.contains("held, not reflected"));
        assert_eq!(warned, !reflected, "{:?}", sim.warnings());
    }
}

#[test]
fn bad_elastic_input_is_named() {
    // Without the exact solution, which would refuse a plate without its clamp first.
    let case = sph::base::bundled::Bundled::find("oscillating-plate")
        .unwrap()
        .text
        .split("[analytic]")
        .next()
        .unwrap();
    for (from, to, expect) in [
        (
            "youngs_modulus = 2e6\n",
            "",
            "materials.rubber.youngs_modulus",
        ),
        (
            "poisson_ratio = 0.3975",
            "poisson_ratio = 0.5",
            "materials.rubber.poisson_ratio",
        ),
        (
            "poisson_ratio = 0.3975",
            "poisson_ratio = -1.2",
            "materials.rubber.poisson_ratio",
        ),
        (
            "youngs_modulus = 2e6",
            "youngs_modulus = -2e6",
            "materials.rubber.youngs_modulus",
        ),
        (
            "clamp = { type = \"box\", min = [-0.06, 0.0], max = [0.0, 0.02] }",
            "clamp = { type = \"box\", min = [-0.06, 0.05], max = [0.0, 0.07] }",
            "clamp holds no particle",
        ),
    ] {
        assert!(case.contains(from), "{from}");
        let (code, e) = sph_check(&case.replace(from, to));
        assert_eq!(code, Some(2), "{to}: {e}");
        assert!(e.contains(expect), "{to}: {e}");
    }
    // A heat-conducting solid with an elastic body: not built yet, and says so.
    let with_solid = case.to_string()
        + "[[body]]\nname = \"block\"\nkind = \"solid\"\nshape = { type = \"box\", min = [0.0, 0.05], max = [0.1, 0.1] }\n";
    let (code, e) = sph_check(&with_solid);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("heat in elastic bodies is not built yet"), "{e}");
}

#[test]
fn the_beam_under_gravity_meets_turek_and_hron() {
    // CSM3 to t = 1.5 s, the first two minima of u_y. Measured over three seconds
    // (`sph validate beam-gravity`): u_y -65.1e-3 +- 65.2e-3 m (+2.3 %, -0.02 %), f 1.089 Hz
    // (-1.0 %); u_x -15.1e-3 +- 15.1e-3 (+5.4 %).
    let s = common::run_bundled("beam-gravity", &["time.end=1.5", "output.vtk=false"]);
    let e = s.error.as_ref().unwrap();
    assert!(
        e.l2_relative <= 0.05,
        "u_y's mean or amplitude off by {}",
        e.l2_relative
    );
    assert!(
        e.max_relative <= 0.03,
        "frequency off by {}",
        e.max_relative
    );
}
