//! The Taylor-Green vortex against its exact decay (issue: flows at Re 100-1000): the bundled
//! case at the 50 x 50 and Re = 100 to t = 2, what EDAC and the solution refuse.

use crate::common;
use sph::validation::taylor_green::Measures;

use sph::{Case, Override};

fn bundled() -> &'static str {
    sph::base::bundled::Bundled::find("taylor-green")
        .unwrap()
        .text
}

fn parse_error(text: &str, sets: &[&str]) -> String {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Case::parse(text, "taylor-green", &o)
        .unwrap_err()
        .to_string()
}

#[test]
fn the_vortex_decays_as_the_exact_solution_without_clumping() {
    let (s, _dir) = common::run_text(bundled(), "taylor-green", &["output.vtk=false"]);
    let m = s
        .figure::<Measures>("taylor_green")
        .expect("taylor-green reports its measures");
    // The limits, the worst over 200 samples (measured: 1.08 %, 1.89 %, 0.519 dx;
    // docs/validation.md §8).
    assert!(m.max_speed_error <= 0.02, "{m:?}");
    assert!(m.l1_error <= 0.03, "{m:?}");
    assert!(m.closest_pair > 0.5, "{m:?}");
    assert!(s.observers["taylor-green"].samples >= 200);
    let e = s.error.unwrap();
    assert_eq!(
        (e.l2_relative, e.max_relative),
        (m.l1_error, m.max_speed_error)
    );
}

#[test]
fn the_equation_of_state_loses_the_vortex_that_edac_keeps() {
    // Started on the lattice, the transport velocity with the summed density's pressure has
    // lost two thirds of the kinetic energy by t = 0.4 (docs/validation.md §8); EDAC's
    // pressure has the L1 error back to about 5 % at t = 0.5 after the lattice gives way.
    let sets = [
        "particles.pressure=\"eos\"",
        "particles.scheme=\"sph\"",
        "material.sound_speed=10.0",
        "particles.jitter=0.0",
        "particles.relax_steps=0",
        "time.end=0.5",
        "output.vtk=false",
    ];
    let l1_at_end = |sets: &[&str]| {
        let (s, _dir) = common::run_text(bundled(), "taylor-green", sets);
        s.observers["taylor-green"].last["l1"]
    };
    let (eos, edac) = (l1_at_end(&sets), l1_at_end(&sets[1..]));
    assert!(
        eos > 0.3 && edac < 0.08,
        "L1 at t = 0.5: eos {eos}, edac {edac}"
    );
}

#[test]
fn taylor_green_refuses_a_field_or_domain_that_is_not_the_vortex() {
    let e = parse_error(
        &bundled().replace("\"sin(2*pi*x)*cos(2*pi*y)\"", "\"sin(2*pi*x)*cos(4*pi*y)\""),
        &[],
    );
    assert!(
        e.contains("analytic.solution = \"taylor-green\"") && e.contains("initial.velocity"),
        "{e}"
    );
    let e = parse_error(
        &bundled().replace(
            "max = [1.0, 1.0]\n\n[boundary",
            "max = [1.0, 0.5]\n\n[boundary",
        ),
        &[],
    );
    assert!(e.contains("square"), "{e}");
    let e = parse_error(bundled(), &["analytic.average_from=1.0"]);
    assert!(e.contains("analytic.average_from"), "{e}");
}

#[test]
fn edac_names_what_it_is_not_built_for() {
    let e = parse_error(
        bundled(),
        &["particles.pressure=\"eos\"", "particles.edac_alpha=0.5"],
    );
    assert!(
        e.contains("particles.edac_alpha") && e.contains("\"edac\""),
        "{e}"
    );
    let e = parse_error(bundled(), &["particles.edac_alpha=0.0"]);
    assert!(e.contains("particles.edac_alpha"), "{e}");
    let e = parse_error(bundled(), &["particles.pressure=\"riemann\""]);
    assert!(e.contains("pressure"), "{e}");
    let still_tank = sph::base::bundled::Bundled::find("still-tank")
        .unwrap()
        .text;
    let e = parse_error(still_tank, &["particles.pressure=\"edac\""]);
    assert!(
        e.contains("particles.pressure = \"edac\"") && e.contains("free surface"),
        "{e}"
    );
    let cylinder = sph::base::bundled::Bundled::find("cylinder-20")
        .unwrap()
        .text;
    let e = parse_error(cylinder, &["particles.pressure=\"edac\""]);
    assert!(e.contains("open boundaries"), "{e}");
}
