//! The validation layer: every benchmark a run can be compared with (exact solutions,
//! reference data) behind one `Benchmark` trait, the registry that binds a case's
//! `[analytic]` to its benchmark, `sph validate` (validate.rs) and the convergence study
//! (convergence.rs). Nothing below this layer imports it: a benchmark adds its observers to
//! the case and its figures to the summary through the run's `Evaluation` hook
//! (src/run/evaluation.rs).
//!
//! Where to add a benchmark: a file here with its reference, a type implementing `Benchmark`
//! and `Evaluation<D>`, its name in `Solution` (src/case/schema.rs) and its line in `bind`.

pub mod archimedes;
pub mod clamped_plate;
pub mod convergence;
pub mod cylinder;
pub mod de_vahl_davis;
pub mod exact;
pub mod ghia;
pub mod oscillating_plate;
pub mod reference;
pub mod taylor_green;
pub mod turek_hron;
pub mod validate;

use std::collections::BTreeMap;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::case::schema::RawAnalytic;
use crate::case::{Case, Observer, Override, Physics, Side, Solution, positive};
use crate::observe::Series;
use crate::output::summary::Summary;
use crate::run::{self, Evaluations, RunOptions, RunRecord};

/// A benchmark bound to one case: what the run is compared with.
pub trait Benchmark: Evaluations {
    /// The observers it samples, added to the case's: `interval` is `analytic.interval`.
    fn observers(&self, _case: &Case, _interval: Option<f64>) -> Vec<Observer> {
        Vec::new()
    }
}

impl Case {
    /// Reads, overrides and validates a case file and binds its benchmark (`attach`): a case
    /// the benchmark of its `[analytic]` does not fit is bad input here, before any work.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Case> {
        Ok(attach(&Case::read_file(path, overrides)?)?.0)
    }

    /// `Case::read` and the benchmark bound (`attach`); `origin` names the text in messages.
    pub fn parse(text: &str, origin: &str, overrides: &[Override]) -> Result<Case> {
        Ok(attach(&Case::read(text, origin, overrides)?)?.0)
    }
}

/// Runs a case to its end (or steady state) and writes its outputs, compared with its
/// benchmark (`attach`).
pub fn run(case: &Case, options: &RunOptions) -> Result<Summary> {
    let (case, benchmark) = attach(case)?;
    run::run_with(
        &case,
        options,
        None,
        benchmark.as_deref().map(|b| b as &dyn Evaluations),
    )
}

/// Continues the run checkpointed in `dir` (`run::resumed`), compared with its benchmark.
pub fn resume(dir: &Path, overrides: &[Override], options: &RunOptions) -> Result<Summary> {
    let (case, checkpoint, options) = run::resumed(dir, overrides, options)?;
    let (case, benchmark) = attach(&case)?;
    run::run_with(
        &case,
        &options,
        Some(checkpoint),
        benchmark.as_deref().map(|b| b as &dyn Evaluations),
    )
}

/// The case with its benchmark's observers added, and the benchmark of its `[analytic]`
/// (none without it or with `solution = "none"`). A case the benchmark does not fit is bad
/// input naming the key, as the case's own rules are (prefixed by the case's origin). A case
/// attached already (`Case::parse`) is left as it is: an observer the benchmark adds that the
/// case has as the benchmark would add it is its own; one of the same name that differs is
/// the user's, and refused.
pub fn attach(case: &Case) -> Result<(Case, Option<Box<dyn Benchmark>>)> {
    let mut case = case.clone();
    let Some(a) = case.analytic.clone() else {
        return Ok((case, None));
    };
    let origin = |e: Error| match e {
        Error::Input(m) if !case.source.origin.is_empty() => {
            Error::input(format!("{}: {m}", case.source.origin))
        }
        other => other,
    };
    let benchmark = bind(&a, &case).map_err(origin)?;
    if let Some(b) = &benchmark {
        for o in b.observers(&case, a.interval) {
            if case.observers.contains(&o) {
                continue;
            }
            if case.observers.iter().any(|p| p.name == o.name) {
                return Err(origin(Error::input(format!(
                    "observer `{}`: analytic.solution = \"{}\" adds an observer of this name; rename yours",
                    o.name,
                    a.solution.name()
                ))));
            }
            case.observers.push(o);
        }
    }
    Ok((case, benchmark))
}

/// The registry: the benchmark `analytic.solution` names, checked against the case, and the
/// `[analytic]` keys checked against it.
fn bind(a: &RawAnalytic, case: &Case) -> Result<Option<Box<dyn Benchmark>>> {
    let fail = |why: &str| {
        Error::input(format!(
            "analytic.solution = \"{}\": {why}",
            a.solution.name()
        ))
    };
    let average_from = a.average_from.unwrap_or(0.5 * case.time.end);
    let benchmark: Option<Box<dyn Benchmark>> = match a.solution {
        Solution::None => None,
        Solution::Volume => {
            let first = case.bodies.iter().find(|b| b.kind.is_material());
            if first.is_none_or(|b| b.shape.volume().is_none()) {
                return Err(fail(
                    "needs a first material body whose shape has an exact volume (not a union, intersection or difference)",
                ));
            }
            Some(Box::new(exact::Volume))
        }
        Solution::Ghia => Some(Box::new(ghia::Ghia {
            cavity: ghia::Cavity::of(case).map_err(|why| fail(&why))?,
            average_from,
        })),
        Solution::SchaeferTurek => Some(Box::new(cylinder::SchaeferTurek {
            cylinder: cylinder::Cylinder::of(case).map_err(|why| fail(&why))?,
            average_from,
        })),
        Solution::TaylorGreen => Some(Box::new(taylor_green::TaylorGreen(
            taylor_green::vortex_of(case).map_err(|why| fail(&why))?,
        ))),
        Solution::DeVahlDavis => Some(Box::new(de_vahl_davis::DeVahlDavis {
            cavity: de_vahl_davis::HeatedCavity::of(case).map_err(|why| fail(&why))?,
            average_from,
        })),
        Solution::OscillatingPlate => Some(Box::new(
            oscillating_plate::Plate::of(case).map_err(|why| fail(&why))?,
        )),
        Solution::TurekHronCsm3 => Some(Box::new(
            turek_hron::Beam::of(case).map_err(|why| fail(&why))?,
        )),
        Solution::Archimedes => Some(Box::new(archimedes::Archimedes {
            float: archimedes::Float::of(case).map_err(|why| fail(&why))?,
            average_from,
        })),
        Solution::ClampedPlate => Some(Box::new(clamped_plate::ClampedPlate {
            plate: clamped_plate::Plate::of(case).map_err(|why| fail(&why))?,
            average_from,
        })),
        solution if solution.of_bodies() => {
            if case.bodies.is_empty() {
                return Err(fail(
                    "is a solution of bodies: describe the geometry with [[body]] tables",
                ));
            }
            let solution =
                exact::ExactSolution::from_bodies(case, solution).map_err(|why| fail(&why))?;
            Some(Box::new(exact::Exact {
                solution,
                times: a.times.clone(),
            }))
        }
        // The box-side solutions of contract v1 (their sides are checked below).
        Solution::Plate | Solution::HeatSource | Solution::Poiseuille | Solution::Couette => {
            if !case.bodies.is_empty() {
                return Err(fail(
                    "is a solution of the box sides (contract v1), not of [[body]] tables",
                ));
            }
            None
        }
        _ => unreachable!("every solution of bodies is matched above"),
    };
    check_solution(a, case, &fail)?;
    check_keys(a, case)?;
    Ok(match benchmark {
        // The v1 solutions are built once their sides have been checked.
        None if a.solution != Solution::None => Some(Box::new(exact::Exact {
            solution: exact::ExactSolution::for_case(case).expect("a v1 exact solution"),
            times: a.times.clone(),
        })),
        b => b,
    })
}

/// What the solution needs of the case's physics, regions and (contract v1) sides.
fn check_solution(a: &RawAnalytic, case: &Case, fail: &dyn Fn(&str) -> Error) -> Result<()> {
    let dirichlet = |s: usize| match case.sides[s] {
        Side::Dirichlet { temperature } => Some(temperature),
        _ => None,
    };
    let resting_wall = |s: usize| matches!(&case.sides[s], Side::Wall { velocity } if velocity.iter().all(|v| *v == 0.0));
    let needs = match a.solution {
        Solution::Disc
        | Solution::Annulus
        | Solution::Slabs
        | Solution::Contact
        | Solution::TaylorCouette
        | Solution::Pipe
        | Solution::Volume => None,
        Solution::None => None,
        Solution::Ghia
        | Solution::SchaeferTurek
        | Solution::TaylorGreen
        | Solution::DeVahlDavis
        | Solution::Archimedes
        | Solution::ClampedPlate => Some(Physics::Fluid),
        Solution::OscillatingPlate | Solution::TurekHronCsm3 => Some(Physics::Elastic),
        Solution::Plate | Solution::HeatSource => Some(Physics::Heat),
        Solution::Poiseuille | Solution::Couette => Some(Physics::Fluid),
    };
    if let Some(p) = needs
        && p != case.physics
    {
        return Err(fail(&format!("needs physics = \"{}\"", p.name())));
    }
    if a.solution != Solution::None && !case.regions.is_empty() {
        return Err(fail(
            "the exact solution is for the whole box; remove the [[region]] tables",
        ));
    }
    match a.solution {
        Solution::None
        | Solution::Disc
        | Solution::Annulus
        | Solution::Slabs
        | Solution::Contact
        | Solution::TaylorCouette
        | Solution::Pipe
        | Solution::Volume
        | Solution::Ghia
        | Solution::SchaeferTurek
        | Solution::TaylorGreen
        | Solution::DeVahlDavis
        | Solution::OscillatingPlate
        | Solution::TurekHronCsm3
        | Solution::Archimedes
        | Solution::ClampedPlate => {}
        Solution::Plate => {
            if case.dim != 2 {
                return Err(fail("is a 2D solution"));
            }
            if dirichlet(2).is_none() || [0, 1, 3].iter().any(|&s| dirichlet(s) != Some(0.0)) {
                return Err(fail(
                    "needs type = \"dirichlet\" on all four sides, temperature 0 except on bottom",
                ));
            }
            if case.material.heat_source != 0.0 {
                return Err(fail("has no heat source; set material.heat_source = 0"));
            }
        }
        Solution::HeatSource => {
            if case.dim != 2 {
                return Err(fail("is a 2D solution"));
            }
            if (0..4).any(|s| dirichlet(s) != Some(0.0)) {
                return Err(fail(
                    "needs type = \"dirichlet\" with temperature 0 on all four sides",
                ));
            }
        }
        Solution::Poiseuille | Solution::Couette => {
            if (0..case.dim).any(|k| k != 1 && !case.is_periodic(k)) {
                return Err(fail("needs periodic sides on every axis but y"));
            }
            if !resting_wall(2) {
                return Err(fail("needs a resting wall on bottom"));
            }
            if case.body_force.iter().skip(1).any(|f| *f != 0.0) {
                return Err(fail("takes a body force along x only"));
            }
            if a.solution == Solution::Poiseuille {
                if !resting_wall(3) {
                    return Err(fail("needs a resting wall on top"));
                }
            } else {
                let Side::Wall { velocity } = &case.sides[3] else {
                    return Err(fail("needs a moving wall on top"));
                };
                if velocity.iter().skip(1).any(|v| *v != 0.0) {
                    return Err(fail("needs the top wall to move along x only"));
                }
                if case.body_force[0] != 0.0 {
                    return Err(fail("has no body force; set forces.body to zero"));
                }
            }
        }
    }
    Ok(())
}

/// The `[analytic]` keys beside `solution`.
fn check_keys(a: &RawAnalytic, case: &Case) -> Result<()> {
    if a.terms == 0 {
        return Err(Error::input(
            "analytic.terms = 0: expected at least 1 series term",
        ));
    }
    for (i, &t) in a.times.iter().enumerate() {
        if !(t > 0.0 && t <= case.time.end) {
            return Err(Error::input(format!(
                "analytic.times[{i}] = {t}: expected 0 < t <= time.end = {}",
                case.time.end
            )));
        }
        if i > 0 && t <= a.times[i - 1] {
            return Err(Error::input(format!(
                "analytic.times[{i}] = {t}: the times must increase"
            )));
        }
    }
    for (key, v) in [
        ("analytic.l2_tolerance", a.l2_tolerance),
        ("analytic.max_tolerance", a.max_tolerance),
        ("analytic.interface_tolerance", a.interface_tolerance),
    ] {
        if let Some(v) = v {
            positive(key, v)?;
        }
    }
    if a.interface_tolerance.is_some() && !matches!(a.solution, Solution::Slabs | Solution::Contact)
    {
        return Err(Error::input(
            "analytic.interface_tolerance: is a key of analytic.solution = \"slabs\" and \"contact\" only",
        ));
    }
    if !(0.0..0.5).contains(&a.corner_radius) {
        return Err(Error::input(format!(
            "analytic.corner_radius = {}: expected 0 <= r < 0.5 (a fraction of the width)",
            a.corner_radius
        )));
    }
    // (`none` compares with nothing: the keys of the others lie idle, as `sph bench` leaves them)
    let averaged = matches!(
        a.solution,
        Solution::Ghia
            | Solution::SchaeferTurek
            | Solution::DeVahlDavis
            | Solution::Archimedes
            | Solution::ClampedPlate
            | Solution::None
    );
    if !averaged && a.average_from.is_some() {
        return Err(Error::input(
            "analytic.average_from: is a key of analytic.solution = \"ghia\", \"schaefer-turek\", \"de-vahl-davis\", \"archimedes\" and \"clamped-plate\" only",
        ));
    }
    if !(averaged
        || matches!(
            a.solution,
            Solution::TaylorGreen | Solution::OscillatingPlate | Solution::TurekHronCsm3
        ))
        && a.interval.is_some()
    {
        return Err(Error::input(
            "analytic.interval: is a key of analytic.solution = \"ghia\", \"schaefer-turek\", \"taylor-green\", \"de-vahl-davis\", \"archimedes\", \"clamped-plate\", \"oscillating-plate\" and \"turek-hron-csm3\" only",
        ));
    }
    let average_from = a.average_from.unwrap_or(0.5 * case.time.end);
    if !(0.0..case.time.end).contains(&average_from) {
        return Err(Error::input(format!(
            "analytic.average_from = {average_from}: expected 0 <= t < time.end = {}",
            case.time.end
        )));
    }
    if let Some(interval) = a.interval {
        positive("analytic.interval", interval)?;
    }
    Ok(())
}

/// A benchmark's figures under one summary.json key.
pub(crate) fn figure(
    key: &str,
    value: &impl serde::Serialize,
) -> BTreeMap<String, serde_json::Value> {
    let value = serde_json::to_value(value).expect("a benchmark's figures serialise");
    BTreeMap::from([(key.to_string(), value)])
}

/// The series of observer `name`, one a benchmark added (`attach`).
pub(crate) fn series<'a>(case: &Case, record: &'a RunRecord, name: &str) -> &'a Series {
    let i = case.observers.iter().position(|o| o.name == name);
    &record.observers[i.expect("a benchmark's observers are added by attach")]
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "t"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 0.5]
[particles]
dx = 0.1
[time]
end = 1.0
"#;

    #[test]
    fn analytic_solutions_check_the_case_matches() {
        let attached = |set: &str| {
            let o = [Override::parse(set).unwrap()];
            attach(&Case::read(MINIMAL, "t.toml", &o).unwrap()).map(|_| ())
        };
        let e = attached("analytic.solution=plate").unwrap_err().to_string();
        assert!(e.contains("dirichlet") && e.starts_with("t.toml: "), "{e}");
        let e = attached("analytic.solution=poiseuille")
            .unwrap_err()
            .to_string();
        assert!(e.contains("physics = \"fluid\""), "{e}");
    }
}
