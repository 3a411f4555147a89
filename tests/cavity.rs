//! The lid-driven cavity against Ghia, Ghia & Shin 1982 (issue: flows at Re 100-1000), at 25
//! particles across; the bundled 50 across run in `sph validate cavity-100`
//! (docs/validation.md).

use crate::common;

use sph::{Case, Override};

/// The bundled cavity-100 at 25 across to t = 8, its time mean from t = 4, with the text
/// changed by `edits` (from, to) and `sets` on top.
fn cavity(edits: &[(&str, &str)], sets: &[&str]) -> sph::output::summary::Summary {
    let bundled = sph::base::bundled::Bundled::find("cavity-100").unwrap();
    let mut text = bundled.text.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let sets: Vec<&str> = sets.iter().copied().chain(["output.vtk=false"]).collect();
    common::run_text(&text, "cavity-100", &sets).0
}

const COARSE: [&str; 3] = ["particles.dx=0.04", "time.end=8", "analytic.average_from=4"];

/// The cavity at Re = 100, 25 across, within the limits set for 50; and the same cavity in
/// other units is the same flow. One test, so that the run in the case's own units serves
/// both (it was run twice, once under each name).
#[test]
fn cavity_at_re_100_and_25_across_is_within_the_limits_set_for_50_in_any_units() {
    // Measured: RMS 1.24 %, max 2.56 % of U (50 across: 0.6 % and 1.0 %, docs/validation.md).
    let unit = cavity(&[], &COARSE);
    let e = unit.error.as_ref().unwrap();
    assert_eq!(e.solution, "ghia");
    assert!(e.l2_relative <= 0.02, "RMS {}", e.l2_relative);
    assert!(e.max_relative <= 0.04, "max {}", e.max_relative);
    assert_eq!(unit.particles.lost, 0);
    // U = 2, L = 0.5, nu = 0.01: Re = 100 again; c0 = 10 U, dx = L / 25, times in L / U.
    let other = cavity(
        &[
            ("velocity = [1.0, 0.0]", "velocity = [2.0, 0.0]"),
            (
                "min = [-0.15, 1.0], max = [1.15, 1.15]",
                "min = [-0.075, 0.5], max = [0.575, 0.575]",
            ),
            (
                "min = [0.0, 0.0], max = [1.0, 1.0] }\n\n[[body]]\nname = \"lid\"",
                "min = [0.0, 0.0], max = [0.5, 0.5] }\n\n[[body]]\nname = \"lid\"",
            ),
            (
                "open = [\"top\"]\nshape = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }",
                "open = [\"top\"]\nshape = { type = \"box\", min = [0.0, 0.0], max = [0.5, 0.5] }",
            ),
        ],
        &[
            "particles.dx=0.02",
            "material.sound_speed=20.0",
            "time.end=2",
            "analytic.average_from=1",
            "analytic.interval=0.0025",
        ],
    );
    let (a, b) = (other.error.unwrap(), unit.error.unwrap());
    assert_eq!(other.particles.total, unit.particles.total);
    // The same dimensionless flow: the errors agree to round-off grown over 8000 steps.
    assert!(
        (a.l2_relative - b.l2_relative).abs() < 1e-3,
        "{} vs {}",
        a.l2_relative,
        b.l2_relative
    );
    assert!(a.l2_relative <= 0.02 && a.max_relative <= 0.04);
}

#[test]
fn ghia_refuses_a_cavity_it_has_no_table_for() {
    let bundled = sph::base::bundled::Bundled::find("cavity-100").unwrap();
    let at = |sets: &[&str]| {
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        Case::parse(bundled.text, "cavity-100", &o)
            .unwrap_err()
            .to_string()
    };
    let e = at(&["material.kinematic_viscosity=0.004"]);
    assert!(
        e.contains("analytic.solution = \"ghia\"") && e.contains("Re = U L / nu = 250"),
        "{e}"
    );
    let e = at(&["analytic.average_from=10"]);
    assert!(e.contains("analytic.average_from = 10"), "{e}");
    let text = bundled.text.replace(
        "[time]",
        "[[observer]]\nname = \"ghia-u\"\nkind = \"energy\"\n\n[time]",
    );
    let e = Case::parse(&text, "cavity-100", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("observer `ghia-u`") && e.contains("rename"),
        "{e}"
    );
    let e = Case::parse(
        &bundled
            .text
            .replace("solution = \"ghia\"", "solution = \"volume\""),
        "cavity-100",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("analytic.average_from") && e.contains("ghia"),
        "{e}"
    );
}
