//! `sph validate`: runs the bundled cases that name an exact solution and tolerances, and
//! tabulates their errors.

use std::fmt::Write as _;
use std::path::Path;

use crate::base::bundled::{Bundled, CASES};
use crate::base::error::{Error, Result};
use crate::case::{Case, Override, Solution};
use crate::run::RunOptions;
use crate::validation::run;

/// One row of the validation table.
#[derive(Debug, Clone)]
pub struct Row {
    pub name: String,
    pub particles: usize,
    pub l2_relative: f64,
    /// max_relative, taken away from the corners for the plate problem.
    pub max_relative: f64,
    pub l2_tolerance: Option<f64>,
    pub max_tolerance: Option<f64>,
    /// `slabs`, `contact`: the interface temperature's error and its limit.
    pub interface_relative: Option<f64>,
    pub interface_tolerance: Option<f64>,
    pub steps: u64,
    pub wall_seconds: f64,
}

impl Row {
    pub fn passed(&self) -> bool {
        self.l2_tolerance.is_none_or(|t| self.l2_relative <= t)
            && self.max_tolerance.is_none_or(|t| self.max_relative <= t)
            && self
                .interface_tolerance
                .is_none_or(|t| self.interface_relative.is_some_and(|e| e <= t))
    }
}

/// In `--quick` mode cases run at twice the spacing; a second-order method's error grows by
/// up to 4x, so the tolerances do too.
pub const QUICK_FACTOR: f64 = 4.0;

/// The bundled cases `sph validate` runs: those whose `[analytic]` sets a tolerance.
pub fn validation_cases() -> Vec<&'static Bundled> {
    CASES
        .iter()
        .filter(|b| {
            Case::parse(b.text, b.name, &[]).is_ok_and(|c| {
                c.analytic
                    .as_ref()
                    .is_some_and(|a| a.l2_tolerance.is_some() || a.max_tolerance.is_some())
            })
        })
        .collect()
}

/// The validation cases named (all when `names` is empty); an unknown name is bad input.
pub fn select(names: &[String]) -> Result<Vec<&'static Bundled>> {
    let all = validation_cases();
    Ok(if names.is_empty() {
        all
    } else {
        names
            .iter()
            .map(|n| {
                all.iter().copied().find(|b| b.name == n).ok_or_else(|| {
                    Error::input(format!(
                        "no validation case named {n:?}; choose from: {}",
                        validation_cases()
                            .iter()
                            .map(|b| b.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })
            })
            .collect::<Result<_>>()?
    })
}

/// Runs the named validation cases (all when `names` is empty), writing each run under
/// `out_root/<name>`.
pub fn validate(names: &[String], quick: bool, out_root: &Path, quiet: bool) -> Result<Vec<Row>> {
    let chosen = select(names)?;
    let mut rows = Vec::new();
    for b in chosen {
        let base = Case::parse(b.text, b.name, &[])?;
        let mut overrides = vec![Override::parse("output.vtk=false")?];
        if quick {
            overrides.push(Override::parse(&format!(
                "particles.dx={:?}",
                2.0 * base.dx
            ))?);
        }
        let options = RunOptions {
            out_dir: Some(out_root.join(b.name)),
            quiet,
            ..RunOptions::default()
        };
        let (case, summary) = match Case::parse(b.text, b.name, &overrides)
            .and_then(|case| run(&case, &options).map(|summary| (case, summary)))
        {
            Ok(done) => done,
            // At 2 dx a case can break a rule (a periodic axis shorter than 3 support radii,
            // a body in a flow thinner than the support) when it is read or when it is set up.
            Err(Error::Input(why)) if quick => {
                eprintln!("{}: skipped in --quick mode: {why}", b.name);
                continue;
            }
            Err(e) => return Err(e),
        };
        let a = case
            .analytic
            .as_ref()
            .expect("validation cases have [analytic]");
        let e = summary
            .error
            .as_ref()
            .expect("validation cases have an exact solution");
        let scale = if quick { QUICK_FACTOR } else { 1.0 };
        rows.push(Row {
            name: b.name.to_string(),
            particles: summary.particles.total,
            l2_relative: e.l2_relative,
            max_relative: if a.solution == Solution::Plate {
                e.max_relative_away_from_corners.unwrap_or(e.max_relative)
            } else {
                e.max_relative
            },
            l2_tolerance: a.l2_tolerance.map(|t| t * scale),
            max_tolerance: a.max_tolerance.map(|t| t * scale),
            interface_relative: e.interface_relative,
            interface_tolerance: a.interface_tolerance.map(|t| t * scale),
            steps: summary.steps,
            wall_seconds: summary.wall_seconds,
        });
    }
    Ok(rows)
}

/// The table `sph validate` prints.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<22} {:>9} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8}  result",
        "case", "particles", "L2 rel", "L2 tol", "max rel", "max tol", "steps", "wall s"
    );
    let tol = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.2e}"));
    for r in rows {
        let _ = writeln!(
            s,
            "{:<22} {:>9} {:>10.3e} {:>10} {:>10.3e} {:>10} {:>8} {:>8.2}  {}",
            r.name,
            r.particles,
            r.l2_relative,
            tol(r.l2_tolerance),
            r.max_relative,
            tol(r.max_tolerance),
            r.steps,
            r.wall_seconds,
            if r.passed() { "ok" } else { "FAIL" }
        );
        if let Some(e) = r.interface_relative {
            let _ = writeln!(
                s,
                "{:<22} interface temperature error {e:.3e} (tolerance {})",
                "",
                tol(r.interface_tolerance)
            );
        }
    }
    s
}
