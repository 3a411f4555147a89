//! Flow past a cylinder in a channel against Schaefer & Turek 1996 (issue: flows at Re
//! 100-1000): the coefficients `analytic.solution = "schaefer-turek"` reports and what it
//! refuses. The bundled cylinder-20 at 20 particles across runs in `sph validate cylinder-20`
//! (docs/validation.md); here 10 across, for 1 s.

use crate::common;
use sph::validation::cylinder::Coefficients;

use sph::{Case, Override};

fn bundled() -> &'static str {
    sph::base::bundled::Bundled::find("cylinder-20")
        .unwrap()
        .text
}

#[test]
fn a_coarse_cylinder_reports_its_drag_and_lift() {
    // 10 across (40 spacings in the channel); h = 2 dx, since the case's 2.5 dx would make
    // the support, 0.051 m, thicker than the 0.05 m buffers at this spacing.
    let sets = [
        "particles.dx=0.01025",
        "particles.h_ratio=2.0",
        "time.end=1",
        "analytic.average_from=0.5",
        "output.vtk=false",
    ];
    let (s, _dir) = common::run_text(bundled(), "cylinder-20", &sets);
    let c = s
        .figure::<Coefficients>("coefficients")
        .expect("schaefer-turek reports coefficients");
    // Cd over t = 0.5-1 at 10 across (measured 5.2 over t = 2-6, docs/validation.md): the
    // drag of the right size and direction, the lift small beside it.
    assert!(c.drag > 4.0 && c.drag < 7.0, "{c:?}");
    assert!(c.lift.abs() < 0.2 * c.drag, "{c:?}");
    // A steady benchmark: no Strouhal number, no largest values of a period.
    assert!(c.strouhal.is_none() && c.drag_max.is_none() && c.lift_max.is_none());
    // Its standard error needs 8 blocks of 0.4 D / U = 0.2 s; t = 0.5-1 holds 2.
    assert_eq!(c.drag_sem, None);
    let e = s.error.unwrap();
    assert_eq!(e.solution, "schaefer-turek");
    assert!((e.l2_relative - (c.drag / 5.5795 - 1.0).abs()).abs() < 1e-12);
    assert_eq!(e.l2_relative, e.max_relative);
    // The observer it adds samples every D / (100 U) = 5 ms.
    assert!(s.observers["schaefer-turek"].samples >= 200);
    assert!(s.particles.removed > 0 && s.particles.lost == 0);
}

#[test]
fn schaefer_turek_refuses_a_channel_it_has_no_benchmark_for() {
    let parse = |text: &str, sets: &[&str]| {
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        Case::parse(text, "cylinder-20", &o)
            .unwrap_err()
            .to_string()
    };
    let e = parse(bundled(), &["material.kinematic_viscosity=2e-3"]);
    assert!(
        e.contains("analytic.solution = \"schaefer-turek\"") && e.contains("Re = U D / nu = 10"),
        "{e}"
    );
    let no_cylinder = bundled().replace(
        "shape = { type = \"circle\", center = [0.2, 0.2], radius = 0.05 }",
        "shape = { type = \"box\", min = [0.15, 0.15], max = [0.25, 0.25] }",
    );
    let e = parse(&no_cylinder, &[]);
    assert!(e.contains("circular wall body"), "{e}");
    let clash = bundled().replace(
        "[analytic]",
        "[[observer]]\nname = \"schaefer-turek\"\nkind = \"energy\"\n\n[analytic]",
    );
    let e = parse(&clash, &[]);
    assert!(
        e.contains("observer `schaefer-turek`") && e.contains("rename"),
        "{e}"
    );
}

/// The force observer's surface quadrature on the cylinder itself (20 across, the bundled
/// case's particles): a pressure p = G x, carried by the walls too, pushes it with -G pi R^2
/// along x (within 0.2 %), and a uniform shear, whose stress is the same everywhere, not at
/// all.
#[test]
fn the_force_on_the_cylinder_integrates_linear_fields() {
    let case = Case::parse(bundled(), "cylinder-20", &[]).unwrap();
    let mut sim = sph::Simulation::<2>::new(&case).unwrap();
    let observer = surface_observer(&sim);
    let n = sim.particles.n_material;
    let gradient = 1.0;
    // the walls carrying the field's continuation, as their extrapolation does for a pressure
    // that meets the wall's condition
    for i in 0..sim.particles.x.len() {
        sim.particles.p[i] = gradient * sim.particles.x[i][0];
    }
    for i in 0..n {
        sim.particles.v[i] = [0.0, 0.0];
    }
    let force = sph::observe::measure::measure(&sim, &observer)[0].clone();
    let exact = -gradient * std::f64::consts::PI * 0.05f64.powi(2);
    assert!(
        (force[0] / exact - 1.0).abs() < 2e-3,
        "{force:?} against {exact}"
    );
    assert!(force[1].abs() < 1e-3 * exact.abs(), "{force:?}");
    sim.particles.p.fill(0.0);
    for i in 0..n {
        sim.particles.v[i] = [sim.particles.x[i][1] - 0.2, 0.0];
    }
    let shear = sph::observe::measure::measure(&sim, &observer)[0].clone();
    // mu = 1e-3 times a unit shear over the surface, 3e-4 N/m each way: nothing of it remains.
    assert!(shear.iter().all(|f| f.abs() < 1e-12), "{shear:?}");
}

/// The bundled case's `schaefer-turek` observer with the surface integral instead of its
/// momentum balance.
fn surface_observer(sim: &sph::Simulation<2>) -> sph::case::Observer {
    let mut observer = balance_observer(sim);
    let sph::case::ObserverKind::Force { measure, .. } = &mut observer.kind else {
        panic!("a force observer");
    };
    *measure = sph::case::ForceMeasure::Surface;
    observer
}

fn balance_observer(sim: &sph::Simulation<2>) -> sph::case::Observer {
    let observer = sim
        .case
        .observers
        .iter()
        .find(|o| o.name == "schaefer-turek")
        .unwrap()
        .clone();
    assert!(matches!(
        observer.kind,
        sph::case::ObserverKind::Force {
            measure: sph::case::ForceMeasure::Balance,
            ..
        }
    ));
    observer
}

/// The momentum balance on states that hold it exactly (20 across, the bundled case's
/// particles): a fluid at rest under p = G x, accelerated by it (dv/dt = -G / rho) or held by
/// a body force G / rho, pushes the cylinder with -G A, A the area the fluid's particles
/// leave to it: the lattice's points inside the circle times dx^2 (0.6 % over pi R^2 here),
/// to 1e-3; a uniform shear does not push it; the torque of either is 0.
#[test]
fn the_momentum_balance_on_the_cylinder_holds_for_exact_states() {
    let dx = 0.005;
    let (radius, center) = (0.05, [0.2, 0.2]);
    // the fill's lattice, x = (k + 1/2) dx from the channel's corner
    let inside = (0..(0.41 / dx) as usize)
        .flat_map(|a| (0..(0.41 / dx) as usize).map(move |b| (a, b)))
        .filter(|&(a, b)| {
            let (x, y) = ((a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx);
            (x - center[0]).hypot(y - center[1]) < radius
        })
        .count();
    let area = inside as f64 * dx * dx;
    let disc = std::f64::consts::PI * radius * radius;
    assert!((area / disc - 1.0).abs() < 0.02, "{area} against {disc}");
    let gradient = 1.0;
    for body_force in [false, true] {
        let sets: &[&str] = if body_force {
            &["forces.body=[1.0, 0.0]"]
        } else {
            &[]
        };
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let case = Case::parse(bundled(), "cylinder-20", &o).unwrap();
        let mut sim = sph::Simulation::<2>::new(&case).unwrap();
        let observer = balance_observer(&sim);
        let n = sim.particles.n_material;
        let rho0 = case.material.density;
        for i in 0..n {
            let p = &mut sim.particles;
            p.p[i] = gradient * p.x[i][0];
            p.v[i] = [0.0, 0.0];
            p.rho[i] = rho0;
            p.acceleration[i] = if body_force {
                [0.0, 0.0]
            } else {
                [-gradient / rho0, 0.0]
            };
        }
        let force = sph::observe::measure::measure(&sim, &observer)[0].clone();
        let exact = -gradient * area;
        assert!(
            (force[0] / exact - 1.0).abs() < 1e-3,
            "body force {body_force}: {force:?} against {exact}"
        );
        assert!(force[1].abs() < 1e-4 * exact.abs(), "{force:?}");
        assert!(force[2].abs() < 1e-4 * exact.abs() * radius, "{force:?}");
    }
    let case = Case::parse(bundled(), "cylinder-20", &[]).unwrap();
    let mut sim = sph::Simulation::<2>::new(&case).unwrap();
    let observer = balance_observer(&sim);
    for i in 0..sim.particles.n_material {
        let p = &mut sim.particles;
        p.p[i] = 0.0;
        p.v[i] = [p.x[i][1] - 0.2, 0.0];
        p.acceleration[i] = [0.0, 0.0];
    }
    let shear = sph::observe::measure::measure(&sim, &observer)[0].clone();
    // mu times a unit shear over the surface is 3e-4 N/m each way
    assert!(shear.iter().all(|f| f.abs() < 1e-7), "{shear:?}");
}

/// `observer.measure` is checked where the case is read, and a balance whose band reaches
/// another wall where the run starts: each an error naming what is wrong, exit status 2.
#[test]
fn a_force_balance_it_cannot_take_is_refused() {
    let with = |observer: &str| bundled().replace("[analytic]", &format!("{observer}\n[analytic]"));
    let force = |body: &str, measure: &str| {
        format!(
            "[[observer]]\nname = \"f\"\nkind = \"force\"\nbody = \"{body}\"\nmeasure = \"{measure}\"\n"
        )
    };
    let refusals = [
        (
            with(&force("cylinder", "volume")),
            "expected \"surface\" or \"balance\"",
        ),
        (
            with("[[observer]]\nname = \"f\"\nkind = \"energy\"\nmeasure = \"balance\"\n"),
            "`measure` is for force observers",
        ),
        (with(&force("channel", "balance")), "is a container"),
        (
            with(&force("cylinder", "balance"))
                .replace("radius = 0.05 }", "radius = 0.05 }\nmoves = true"),
            "body \"cylinder\" moves",
        ),
    ];
    for (text, expected) in refusals {
        let (code, e) = common::sph_check(&text);
        assert_eq!(code, Some(2), "{e}");
        assert!(e.contains("observer `f`") && e.contains(expected), "{e}");
    }
    // A cylinder 0.02 off the floor: the band, 3 supports (0.06 m at 20 across), reaches
    // the channel's wall.
    let near_floor = bundled().replace("center = [0.2, 0.2]", "center = [0.2, 0.07]");
    let case = Case::parse(&near_floor, "cylinder-20", &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = common::run_in_dir(&case, dir.path()).unwrap_err();
    assert!(matches!(e, sph::Error::Input(_)), "{e}");
    let e = e.to_string();
    assert!(
        e.contains("observer `schaefer-turek`")
            && e.contains("body `channel` reaches into it")
            && e.contains("measure = \"surface\""),
        "{e}"
    );
}
