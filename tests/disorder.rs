//! The remedies against disorder (issue: flows at Re 100-1000): what each does to particles
//! that are out of order.

use crate::common;

use sph::{Case, Override};

/// A periodic unit square of fluid at rest, 25 x 25 particles jittered by 0.3 dx.
const JITTERED: &str = r#"
name = "jittered"

[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]

[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"

[particles]
dx = 0.04
kernel = "quintic"
jitter = 0.3

[material]
density = 1.0
kinematic_viscosity = 0.01
sound_speed = 10.0

[[body]]
name = "fluid"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }

[time]
end = 1.0

[output]
vtk = false
"#;

/// The closest pair of particles in final.csv, in units of dx, across the periodic sides.
fn closest_pair(dir: &std::path::Path, dx: f64) -> f64 {
    let text = std::fs::read_to_string(dir.join("final.csv")).unwrap();
    let x: Vec<[f64; 2]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            [c[2].parse().unwrap(), c[3].parse().unwrap()]
        })
        .collect();
    let mut closest = f64::INFINITY;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let d: Vec<f64> = (0..2)
                .map(|k| {
                    let d = x[i][k] - x[j][k];
                    d - d.round()
                })
                .collect();
            closest = closest.min((d[0] * d[0] + d[1] * d[1]).sqrt());
        }
    }
    closest / dx
}

fn run(sets: &[&str]) -> (sph::output::summary::Summary, f64) {
    let (s, dir) = common::run_text(JITTERED, "jittered", sets);
    (s, closest_pair(dir.path(), 0.04))
}

#[test]
fn the_transport_velocity_evens_out_a_jittered_fluid_at_rest() {
    // The closest pair is 0.4-0.5 dx at t = 0 and 0.77 dx at t = 1 (measured): the background
    // pressure pushes the particles apart. With the continuity equation instead of the summed
    // density they collapsed into pairs (0.0015 dx by t = 1 at dx = 0.02). Without a remedy
    // nothing moves: no pressure difference drives them.
    let (_, start) = run(&["time.end=1e-9", "time.dt=1e-9"]);
    let (s, evened) = run(&[]);
    let (_, plain) = run(&["particles.transport_velocity=false"]);
    assert!(start < 0.55, "closest pair at the start {start} dx");
    assert!(
        evened > 0.7,
        "closest pair with the transport velocity {evened} dx"
    );
    assert!((plain - start).abs() < 1e-9, "{plain} vs {start}");
    assert_eq!(s.particles.total, 625);
}

#[test]
fn packing_spreads_the_particles_before_t_0_and_sets_the_initial_fields_there() {
    // 300 steps of packing from the jittered start: the closest pair at t = 0 is what the
    // transport velocity reaches at t = 0.3 (about 0.7 dx), and the initial velocity is the
    // expression evaluated at the packed positions. The summary's largest density deviation
    // is of t >= 0: 0.011 packed (measured), where the jittered start's summed density is 0.36
    // off rho0 and the packing's first steps, once counted, reported 0.32.
    let text = JITTERED.replace(
        "[time]",
        "[initial]\nvelocity = [\"sin(2*pi*y)\", \"0\"]\n\n[time]",
    );
    let (summary, dir) = common::run_text(
        &text,
        "packed",
        &["particles.relax_steps=300", "time.end=1e-9", "time.dt=1e-9"],
    );
    let closest = closest_pair(dir.path(), 0.04);
    assert!(closest > 0.6, "closest pair after packing {closest} dx");
    let deviation = summary.max_density_deviation.unwrap();
    assert!(
        deviation < 0.05,
        "largest density deviation after packing {deviation}"
    );
    let text = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    for line in text.lines().skip(1) {
        let c: Vec<f64> = line
            .split(',')
            .skip(2)
            .take(4)
            .map(|v| v.parse().unwrap())
            .collect();
        let (y, vx, vy) = (c[1], c[2], c[3]);
        assert!(
            (vx - (2.0 * std::f64::consts::PI * y).sin()).abs() < 1e-6,
            "{line}"
        );
        assert!(vy.abs() < 1e-6, "{line}");
    }
    // Packing is for enclosed flows: under gravity it is refused, naming the key.
    let e = Case::parse(
        &text_with_gravity(),
        "packed",
        &[Override::parse("particles.relax_steps=10").unwrap()],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("particles.relax_steps = 10"), "{e}");
}

#[test]
fn the_packing_steps_count_in_no_fallback() {
    // fpm with a narrow cubic spline (h = 0.6 dx) falls back on the jittered start's
    // ill-conditioned particles (14 particle-steps in one step, measured) and on none packed:
    // the 17 the packing's own steps met were counted before.
    let sets = [
        "particles.scheme=fpm",
        "particles.kernel=cubic",
        "particles.h_ratio=0.6",
        "time.end=1e-9",
        "time.dt=1e-9",
    ];
    let (jittered, _) = common::run_text(JITTERED, "jittered", &sets);
    let packed_sets: Vec<&str> = sets
        .iter()
        .copied()
        .chain(["particles.relax_steps=300"])
        .collect();
    let (packed, _) = common::run_text(JITTERED, "packed", &packed_sets);
    assert!(
        jittered.scheme_fallbacks.unwrap() > 0,
        "{:?}",
        jittered.scheme_fallbacks
    );
    assert_eq!(packed.scheme_fallbacks, Some(0));
}

fn text_with_gravity() -> String {
    JITTERED.replace("[time]", "[forces]\ngravity = [0.0, -9.81]\n\n[time]")
}

/// With the summed density the equation of state's pressure follows the particles'
/// arrangement from the first step, so that `initial.pressure` has no lasting effect: a run
/// warns of it; with the continuity equation, or EDAC's own pressure, it holds and nothing is said.
#[test]
fn an_initial_pressure_the_summed_density_overrides_is_warned_of() {
    let text = format!("{JITTERED}\n[initial]\npressure = \"0.1*x\"\n");
    let warned = |sets: &[&str]| {
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        Case::parse(&text, "jittered", &o)
            .unwrap()
            .warnings()
            .iter()
            .any(|w| w.contains("initial.pressure has no effect"))
    };
    assert!(warned(&[]), "the transport velocity sums the density");
    assert!(!warned(&["particles.transport_velocity=false"]));
    assert!(!warned(&["particles.pressure=edac"]));
}
