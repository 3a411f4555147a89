//! The lid-driven cavity against Ghia, Ghia & Shin 1982 (`analytic.solution = "ghia"`).
//!
//! The cavity is read from the case's bodies: one square fluid box of side L, and one wall
//! body above it whose surface moves at U along +x (the lid); Re = U L / nu picks Ghia's
//! table (100 or 1000, within 1 %). Nothing is fixed in units: another lid speed, size and
//! viscosity at the same Re is compared with the same table.
//!
//! The solution adds two line observers of 129 points, `ghia-u` (u along x = L/2) and
//! `ghia-v` (v along y = L/2): their points are Ghia's grid, so each of Ghia's points is
//! sampled where it lies, with the observers' interpolation (exact for linear fields up to the
//! walls, src/observe/measure.rs). The error is the time mean from `analytic.average_from`
//! to the end against Ghia's 30 interior points (the 4 on the walls are boundary values):
//! `l2_relative` their RMS, `max_relative` their largest, both in units of U. The mean takes
//! out the noise of the weakly compressible fluid (about 1 % of U at c0 = 10 U).

use crate::case::{Body, BodyKind, Case, Observer, ObserverKind};
use crate::geometry::Shape;
use crate::observe::Series;
use crate::output::summary::ErrorReport;
use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::reference::{GHIA, GhiaTable};
use crate::validation::{Benchmark, series};

/// The points along each centreline: Ghia's grid, k L / 128 for k = 0..=128.
pub const POINTS: usize = 129;

/// The observers the comparison adds (module doc).
pub const OBSERVERS: [&str; 2] = ["ghia-u", "ghia-v"];

/// The one fluid body of a case, a square box: (body, min, max); `Err` says what it is not.
pub(crate) fn square_fluid(case: &Case) -> Result<(&Body, &[f64], &[f64]), String> {
    let mut fluids = case.bodies.iter().filter(|b| b.kind == BodyKind::Fluid);
    let (Some(fluid), None) = (fluids.next(), fluids.next()) else {
        return Err("needs exactly one fluid body".to_string());
    };
    let Shape::Box { min, max } = &fluid.shape else {
        return Err(format!("needs the fluid body `{}` to be a box", fluid.name));
    };
    let length = max[0] - min[0];
    if ((max[1] - min[1]) - length).abs() > 1e-9 * length {
        return Err(format!(
            "needs the fluid body `{}` to be a square",
            fluid.name
        ));
    }
    Ok((fluid, min, max))
}

/// Line observers `names` of `points` points sampling every `interval` along the centrelines
/// of the square of side `length` from `origin`: u along x = L/2, v along y = L/2.
pub(crate) fn centrelines(
    names: [&str; 2],
    origin: [f64; 2],
    length: f64,
    points: usize,
    interval: f64,
) -> [Observer; 2] {
    let [x0, y0] = origin;
    let (l, half) = (length, 0.5 * length);
    let line = |name: &str, from: [f64; 2], to: [f64; 2], quantity: &str| Observer {
        name: name.to_string(),
        kind: ObserverKind::Line {
            from: from.to_vec(),
            to: to.to_vec(),
            points,
        },
        quantities: vec![quantity.to_string()],
        interval,
    };
    [
        line(names[0], [x0 + half, y0], [x0 + half, y0 + l], "vx"),
        line(names[1], [x0, y0 + half], [x0 + l, y0 + half], "vy"),
    ]
}

/// A case's cavity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    pub table: &'static GhiaTable,
    pub lid_speed: f64,
    pub length: f64,
    /// The fluid's bottom-left corner.
    pub origin: [f64; 2],
}

impl Cavity {
    /// The cavity of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<Cavity, String> {
        if case.dim != 2 || case.bodies.is_empty() {
            return Err("is a 2D cavity of [[body]] tables".to_string());
        }
        let (fluid, min, max) = square_fluid(case)?;
        let length = max[0] - min[0];
        let top = max[1];
        let mut lids = case.bodies.iter().filter_map(|b| {
            let w = b.wall.as_ref()?;
            let v: Vec<f64> = w.velocity.iter().map(|e| e.eval(&[0.0])).collect();
            let moving = v.iter().any(|c| *c != 0.0) || w.angular_velocity[2] != 0.0;
            moving.then_some((b, w, v))
        });
        let (Some((lid, wall, v)), None) = (lids.next(), lids.next()) else {
            return Err("needs exactly one wall body whose surface moves (the lid)".to_string());
        };
        let steady = wall.velocity.iter().all(|e| e.is_constant());
        if !steady || wall.angular_velocity[2] != 0.0 || v[1] != 0.0 || v[0] <= 0.0 {
            return Err(format!(
                "needs the lid `{}` to move at a constant velocity [U, 0] with U > 0",
                lid.name
            ));
        }
        if lid.shape.bounds().0[1] < top - 1e-9 * length {
            return Err(format!(
                "needs the lid `{}` above the fluid (its lowest point at y >= {top})",
                lid.name
            ));
        }
        let lid_speed = v[0];
        let nu = fluid.material.kinematic_viscosity;
        let reynolds = lid_speed * length / nu;
        let Some(table) = GHIA
            .iter()
            .find(|t| (reynolds / t.reynolds - 1.0).abs() <= 0.01)
        else {
            return Err(format!(
                "Ghia's tables are at Re = 100 and 1000; this cavity has Re = U L / nu = {reynolds:.6}"
            ));
        };
        Ok(Cavity {
            table,
            lid_speed,
            length,
            origin: [min[0], min[1]],
        })
    }

    /// The centreline observers `ghia-u` and `ghia-v`, sampling every `interval`.
    pub fn observers(&self, interval: f64) -> [Observer; 2] {
        centrelines(OBSERVERS, self.origin, self.length, POINTS, interval)
    }

    /// The time-mean error of `ghia-u` and `ghia-v` (`series`, in that order) from
    /// `average_from` on (module doc).
    pub fn error(&self, series: [&Series; 2], average_from: f64) -> ErrorReport {
        let interior = |table: &[(usize, f64); 17]| table[1..16].to_vec();
        let deviations: Vec<f64> = [interior(&self.table.u), interior(&self.table.v)]
            .iter()
            .zip(series)
            .flat_map(|(points, s)| {
                let mean = time_mean(s, average_from);
                points
                    .iter()
                    .map(|&(k, reference)| mean[k] / self.lid_speed - reference)
                    .collect::<Vec<_>>()
            })
            .collect();
        let rms = (deviations.iter().map(|d| d * d).sum::<f64>() / deviations.len() as f64).sqrt();
        let max = deviations.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        ErrorReport::norms("ghia", rms, max)
    }
}

/// The mean over the samples at t >= `from` of a line observer's last column, per point; NaN
/// where there is none (a run that ended before `from`).
fn time_mean(series: &Series, from: f64) -> Vec<f64> {
    let mut sum = vec![0.0; POINTS];
    let mut count = 0usize;
    for sample in series.rows.chunks(POINTS) {
        if sample[0][0] < from * (1.0 - 1e-12) {
            continue;
        }
        for (s, row) in sum.iter_mut().zip(sample) {
            *s += row[row.len() - 1];
        }
        count += 1;
    }
    sum.into_iter().map(|s| s / count as f64).collect()
}

/// `ghia` bound to a case: its cavity and the time its means start.
#[derive(Debug, Clone, Copy)]
pub struct Ghia {
    pub cavity: Cavity,
    pub average_from: f64,
}

impl Benchmark for Ghia {
    /// The centreline lines, by default every L / (100 U).
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        let c = &self.cavity;
        let interval = interval.unwrap_or(0.01 * c.length / c.lid_speed);
        c.observers(interval).to_vec()
    }
}

impl<const D: usize> Evaluation<D> for Ghia {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let [u, v] = OBSERVERS.map(|name| series(end.case, record, name));
        Ok(Report {
            error: Some(self.cavity.error([u, v], self.average_from)),
            ..Report::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published coordinates of Ghia's points (docs/equations.md §9), to their 4 decimals.
    #[test]
    fn ghia_indices_are_the_published_coordinates() {
        let y = [
            1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000, 0.4531, 0.2813,
            0.1719, 0.1016, 0.0703, 0.0625, 0.0547, 0.0000,
        ];
        let x = [
            1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000, 0.2344, 0.2266,
            0.1563, 0.0938, 0.0781, 0.0703, 0.0625, 0.0000,
        ];
        for table in &GHIA {
            for (i, &(k, _)) in table.u.iter().enumerate() {
                assert!((k as f64 / 128.0 - y[i]).abs() < 5.1e-5, "u point {i}");
            }
            for (i, &(k, _)) in table.v.iter().enumerate() {
                assert!((k as f64 / 128.0 - x[i]).abs() < 5.1e-5, "v point {i}");
            }
        }
    }

    /// Samples equal to Ghia's values give 0; a uniform offset of 0.01 U gives 0.01 in both
    /// norms; samples before `average_from` do not count.
    #[test]
    fn the_error_is_the_time_mean_against_the_table() {
        let cavity = Cavity {
            table: &GHIA[0],
            lid_speed: 2.0,
            length: 1.0,
            origin: [0.0, 0.0],
        };
        let line = |t: f64, table: &[(usize, f64); 17], offset: f64| -> Vec<Vec<f64>> {
            (0..POINTS)
                .map(|k| {
                    let value = table
                        .iter()
                        .find(|p| p.0 == k)
                        .map_or(0.0, |p| p.1 + offset);
                    vec![t, k as f64 / 128.0, 0.5, 0.5, 2.0 * value]
                })
                .collect()
        };
        let series = |table: &[(usize, f64); 17]| Series {
            rows: [
                line(1.0, table, 0.5),
                line(5.0, table, 0.0),
                line(6.0, table, 0.02),
            ]
            .concat(),
        };
        let (u, v) = (series(&GHIA[0].u), series(&GHIA[0].v));
        let e = cavity.error([&u, &v], 5.0);
        assert!((e.l2_relative - 0.01).abs() < 1e-12, "{}", e.l2_relative);
        assert!((e.max_relative - 0.01).abs() < 1e-12, "{}", e.max_relative);
    }
}
