//! Observers (contract v2): time series measured during a run, one CSV each,
//! `observers/<name>.csv`, and one picture of them all, `observers.png`.
//!
//! An observer samples at the start, at the first step at or after each multiple of its
//! interval (every step for interval 0), and at the end of the run, and writes the step's
//! actual t. Sampling reads the state only: observers never change the steps taken.
//! What each kind measures is in `measure.rs`.

pub mod martin_moyce;
pub mod measure;

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use serde::Serialize;

use crate::base::error::Result;
use crate::case::{Case, FrontReference, Observer, ObserverKind};
use crate::output::summary::ObserverSummary;
use crate::output::{chart, create_dir, write_atomic};
use crate::solver::Simulation;

/// The rows one observer has taken: each row is t followed by its columns.
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize, Serialize)]
pub struct Series {
    pub rows: Vec<Vec<f64>>,
}

/// The columns after `t` of an observer of a case in `dim` dimensions.
pub fn columns(o: &Observer, dim: usize) -> Vec<String> {
    let axes = ["x", "y", "z"];
    let owned = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match &o.kind {
        ObserverKind::Point { .. } => o.quantities.clone(),
        ObserverKind::Line { .. } => {
            let mut c = vec!["s".to_string()];
            c.extend(owned(&axes[..dim]));
            c.extend(o.quantities.iter().cloned());
            c
        }
        ObserverKind::Force { .. } if dim == 2 => owned(&["fx", "fy", "tz"]),
        ObserverKind::Force { .. } => owned(&["fx", "fy", "fz", "tx", "ty", "tz"]),
        ObserverKind::Nusselt { .. } => owned(&["nu"]),
        ObserverKind::Energy => owned(&["kinetic", "potential"]),
        ObserverKind::ElasticEnergy => owned(&["kinetic", "potential", "strain"]),
        ObserverKind::Displacement { rigid: false, .. } => owned(&["ux", "uy", "uz"][..dim]),
        ObserverKind::Displacement { .. } if dim == 2 => owned(&["ux", "uy", "angle"]),
        ObserverKind::Displacement { .. } => owned(&["ux", "uy", "uz", "rx", "ry", "rz"]),
        ObserverKind::Front { .. } => owned(&["front"]),
        ObserverKind::Height { .. } => owned(&["height"]),
        ObserverKind::TaylorGreen(_) => owned(&["max_speed", "l1", "closest"]),
    }
}

/// Whether an observer with `interval` samples at a step that ends at `t`, the last sample
/// having been at `last` (None: none yet).
pub fn is_due(interval: f64, last: Option<f64>, t: f64) -> bool {
    let Some(last) = last else { return true };
    if interval <= 0.0 {
        return t > last;
    }
    // The first step at or after the next multiple of the interval after the last sample; a
    // sample a rounding error short of a multiple (0.24999999999999606 for 0.25) counts as at it.
    let next = ((last / interval * (1.0 + 1e-9)).floor() + 1.0) * interval;
    t >= next * (1.0 - 1e-12)
}

/// Takes every due sample of the case's observers at the simulation's current state; `end`
/// forces one (the end of the run) unless one was just taken at this time.
pub fn sample<const D: usize>(sim: &Simulation<D>, series: &mut [Series], end: bool) {
    let t = sim.time;
    for (o, s) in sim.case.observers.iter().zip(series.iter_mut()) {
        let last = s.rows.last().map(|r| r[0]);
        let due = is_due(o.interval, last, t) || (end && last != Some(t));
        if !due {
            continue;
        }
        for values in measure::measure(sim, o) {
            let mut row = Vec::with_capacity(values.len() + 1);
            row.push(t);
            row.extend(values);
            s.rows.push(row);
        }
    }
}

/// The text of one observer's CSV: header `t` and its columns, then the rows, full precision.
pub fn csv_text(o: &Observer, dim: usize, series: &Series) -> String {
    let mut s = String::from("t");
    for c in columns(o, dim) {
        let _ = write!(s, ",{c}");
    }
    s.push('\n');
    for row in &series.rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Writes observers/<name>.csv for every observer (nothing without observers).
pub fn write_csv(dir: &Path, case: &Case, series: &[Series]) -> Result<()> {
    if case.observers.is_empty() {
        return Ok(());
    }
    let folder = dir.join("observers");
    create_dir(&folder)?;
    for (o, s) in case.observers.iter().zip(series) {
        let text = csv_text(o, case.dim, s);
        write_atomic(&folder.join(format!("{}.csv", o.name)), text.as_bytes())?;
    }
    Ok(())
}

/// summary.json's `observers`: per observer, its number of samples and its last row by column.
pub fn summaries(case: &Case, series: &[Series]) -> BTreeMap<String, ObserverSummary> {
    case.observers
        .iter()
        .zip(series)
        .map(|(o, s)| {
            let names = columns(o, case.dim);
            let last = s
                .rows
                .last()
                .map(|row| {
                    names
                        .iter()
                        .cloned()
                        .zip(row[1..].iter().copied())
                        .collect()
                })
                .unwrap_or_default();
            let samples = match &o.kind {
                ObserverKind::Line { points, .. } => s.rows.len() / points,
                _ => s.rows.len(),
            };
            (o.name.clone(), ObserverSummary { samples, last })
        })
        .collect()
}

/// observers.png: one panel per observer, each column against t (a line observer: its
/// quantities at the line's middle point).
pub fn draw(dir: &Path, case: &Case, series: &[Series]) -> Result<()> {
    if case.observers.is_empty() {
        return Ok(());
    }
    let panels: Vec<chart::Panel> = case
        .observers
        .iter()
        .zip(series)
        .map(|(o, s)| {
            let names = columns(o, case.dim);
            let (rows, first_column): (Vec<&Vec<f64>>, usize) = match &o.kind {
                ObserverKind::Line { points, .. } => (
                    s.rows.iter().skip(points / 2).step_by(*points).collect(),
                    1 + 1 + case.dim,
                ),
                _ => (s.rows.iter().collect(), 1),
            };
            let mut lines: Vec<chart::Line> = (first_column..=names.len())
                .map(|c| chart::Line {
                    label: names[c - 1].clone(),
                    points: rows.iter().map(|r| (r[0], r[c])).collect(),
                    markers: false,
                })
                .collect();
            if let ObserverKind::Front {
                reference: Some(FrontReference::MartinMoyce { width }),
                ..
            } = &o.kind
            {
                let g = case.gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
                lines.push(chart::Line {
                    label: "Martin & Moyce 1952".to_string(),
                    points: crate::observe::martin_moyce::martin_moyce_front(*width, g),
                    markers: true,
                });
            }
            chart::Panel {
                title: format!("{} ({})", o.name, kind_name(&o.kind)),
                lines,
            }
        })
        .collect();
    chart::panels(&dir.join("observers.png"), &panels)
}

fn kind_name(kind: &ObserverKind) -> &'static str {
    match kind {
        ObserverKind::Point { .. } => "point",
        ObserverKind::Line { .. } => "line, middle point",
        ObserverKind::Force { .. } => "force",
        ObserverKind::Nusselt { .. } => "nusselt",
        ObserverKind::Energy | ObserverKind::ElasticEnergy => "energy",
        ObserverKind::Displacement { .. } => "displacement",
        ObserverKind::Front { .. } => "front",
        ObserverKind::Height { .. } => "height",
        ObserverKind::TaylorGreen(_) => "taylor-green",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_on_the_first_step_past_each_multiple() {
        assert!(is_due(0.1, None, 0.0));
        assert!(!is_due(0.1, Some(0.0), 0.05));
        assert!(is_due(0.1, Some(0.0), 0.1));
        assert!(is_due(0.1, Some(0.0), 0.13));
        assert!(!is_due(0.1, Some(0.13), 0.17));
        assert!(is_due(0.1, Some(0.13), 0.2));
        // A step landing a rounding error before a multiple took that multiple's sample.
        assert!(!is_due(
            0.25,
            Some(0.24999999999999606),
            0.25031249999999605
        ));
        assert!(is_due(0.25, Some(0.24999999999999606), 0.5));
        // every step
        assert!(is_due(0.0, Some(0.2), 0.21));
        assert!(!is_due(0.0, Some(0.2), 0.2));
    }
}
