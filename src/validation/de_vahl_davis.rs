//! The differentially heated square cavity against de Vahl Davis 1983
//! (`analytic.solution = "de-vahl-davis"`).
//!
//! The cavity is read from the case's bodies: one square fluid box of side L, Boussinesq
//! (its material gives `conductivity` and `thermal_expansion`), gravity along -y, and two wall
//! bodies at temperatures, T_h left of the fluid and T_c < T_h right of it (floor and ceiling
//! insulated). Ra = |g| beta (T_h - T_c) L^3 / (nu kappa) picks de Vahl Davis's row (1e3, 1e4
//! or 1e5, within 1 %) and Pr = nu / kappa must be 0.71 (within 1 %). Nothing is fixed in
//! units: any L, kappa and g beta at the same Ra and Pr compare with the same row.
//!
//! The solution adds three observers: `dvd-nu`, the hot wall's Nusselt number (the `nusselt`
//! kind, src/observe/measure.rs), and `dvd-u`, `dvd-v`, u along x = L/2 and v along y = L/2
//! at 201 points each. From `analytic.average_from` to the end their time means give the mean
//! Nu, and u_max, v_max (in units of kappa / L) at the largest point of each mean line,
//! refined by the parabola through it and its two neighbours. `l2_relative` is Nu's relative
//! error and `max_relative` the larger of u_max's and v_max's.

use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::validation::{figure, series};
use serde::{Deserialize, Serialize};

use crate::case::{Case, Observer, ObserverKind, Thermal};
use crate::observe::Series;
use crate::output::summary::ErrorReport;

/// The points along each centreline.
pub const POINTS: usize = 201;

/// The observers the comparison adds (module doc).
pub const OBSERVERS: [&str; 3] = ["dvd-nu", "dvd-u", "dvd-v"];

/// One row of de Vahl Davis 1983 (Pr = 0.71; docs/equations.md §9).
#[derive(Debug, PartialEq)]
pub struct Benchmark {
    pub rayleigh: f64,
    pub nusselt: f64,
    /// u_max on x = L/2 (kappa / L) and its y / L.
    pub u_max: (f64, f64),
    /// v_max on y = L/2 (kappa / L) and its x / L.
    pub v_max: (f64, f64),
}

pub const DE_VAHL_DAVIS: [Benchmark; 3] = [
    Benchmark {
        rayleigh: 1e3,
        nusselt: 1.118,
        u_max: (3.649, 0.813),
        v_max: (3.697, 0.178),
    },
    Benchmark {
        rayleigh: 1e4,
        nusselt: 2.243,
        u_max: (16.178, 0.823),
        v_max: (19.617, 0.119),
    },
    Benchmark {
        rayleigh: 1e5,
        nusselt: 4.519,
        u_max: (34.73, 0.855),
        v_max: (68.59, 0.066),
    },
];

/// A case's heated cavity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatedCavity {
    pub benchmark: &'static Benchmark,
    pub length: f64,
    /// kappa / L: the velocity unit.
    pub velocity_unit: f64,
    pub delta_t: f64,
    /// The fluid's bottom-left corner.
    pub origin: [f64; 2],
    /// The hot wall (its body index).
    pub hot: usize,
}

/// What the summary reports (`summary.json` `convection`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Convection {
    pub rayleigh: f64,
    pub nusselt: f64,
    pub u_max: f64,
    pub y_of_u_max: f64,
    pub v_max: f64,
    pub x_of_v_max: f64,
}

impl HeatedCavity {
    /// The heated cavity of a case (module doc); `Err` says what the case lacks.
    pub fn of(case: &Case) -> Result<HeatedCavity, String> {
        if case.dim != 2 || !case.thermal_flow() || !case.boussinesq {
            return Err(
                "is a 2D Boussinesq fluid: its material gives conductivity and thermal_expansion"
                    .into(),
            );
        }
        let (fluid, min, max) = crate::validation::ghia::square_fluid(case)?;
        let length = max[0] - min[0];
        let g = &case.gravity;
        if g[0] != 0.0 || g[1] >= 0.0 {
            return Err("needs forces.gravity along -y".into());
        }
        let side = |left: bool| {
            case.bodies.iter().enumerate().find_map(|(b, body)| {
                let Thermal::Temperature(t) = body.wall.as_ref()?.thermal else {
                    return None;
                };
                let (lo, hi) = body.shape.bounds();
                let beside = if left {
                    hi[0] <= min[0] + 1e-9 * length
                } else {
                    lo[0] >= max[0] - 1e-9 * length
                };
                beside.then_some((b, t))
            })
        };
        let (Some((hot, t_h)), Some((_, t_c))) = (side(true), side(false)) else {
            return Err(
                "needs a wall at a temperature on each side, left and right of the fluid".into(),
            );
        };
        if t_h <= t_c {
            return Err("needs the left wall hotter than the right".into());
        }
        let m = &fluid.material;
        let kappa = m.diffusivity();
        let prandtl = m.kinematic_viscosity / kappa;
        if (prandtl / 0.71 - 1.0).abs() > 0.01 {
            return Err(format!(
                "de Vahl Davis's table is at Pr = 0.71; this fluid has Pr = nu / kappa = {prandtl:.6}"
            ));
        }
        let delta_t = t_h - t_c;
        let rayleigh = -g[1] * m.thermal_expansion * delta_t * length.powi(3)
            / (m.kinematic_viscosity * kappa);
        let Some(benchmark) = DE_VAHL_DAVIS
            .iter()
            .find(|b| (rayleigh / b.rayleigh - 1.0).abs() <= 0.01)
        else {
            return Err(format!(
                "de Vahl Davis's table is at Ra = 1e3, 1e4 and 1e5; this cavity has Ra = {rayleigh:.6e}"
            ));
        };
        Ok(HeatedCavity {
            benchmark,
            length,
            velocity_unit: kappa / length,
            delta_t,
            origin: [min[0], min[1]],
            hot,
        })
    }

    /// The observers `dvd-nu`, `dvd-u` and `dvd-v`, sampling every `interval`.
    pub fn observers(&self, interval: f64) -> [Observer; 3] {
        let [u, v] = crate::validation::ghia::centrelines(
            [OBSERVERS[1], OBSERVERS[2]],
            self.origin,
            self.length,
            POINTS,
            interval,
        );
        let nusselt = Observer {
            name: OBSERVERS[0].to_string(),
            kind: ObserverKind::Nusselt {
                body: self.hot,
                length: self.length,
                delta_t: self.delta_t,
            },
            quantities: Vec::new(),
            interval,
        };
        [nusselt, u, v]
    }

    /// The time means of the three observers (`series`, in that order) from `average_from`.
    pub fn convection(&self, series: [&Series; 3], average_from: f64) -> Convection {
        let after = |row: &Vec<f64>| row[0] >= average_from * (1.0 - 1e-12);
        let nu: Vec<f64> = series[0]
            .rows
            .iter()
            .filter(|r| after(r))
            .map(|r| r[1])
            .collect();
        let nusselt = nu.iter().sum::<f64>() / nu.len() as f64;
        let peak = |s: &Series| {
            let mut sum = vec![0.0; POINTS];
            let mut count = 0usize;
            for sample in s.rows.chunks(POINTS).filter(|c| after(&c[0])) {
                for (m, row) in sum.iter_mut().zip(sample) {
                    *m += row[row.len() - 1];
                }
                count += 1;
            }
            let mean: Vec<f64> = sum.iter().map(|m| m / count as f64).collect();
            let k = (1..POINTS - 1)
                .max_by(|&a, &b| mean[a].total_cmp(&mean[b]))
                .expect("points");
            // The parabola through the largest point and its neighbours: its vertex.
            let (a, b, c) = (mean[k - 1], mean[k], mean[k + 1]);
            let curvature = a - 2.0 * b + c;
            let shift = if curvature < 0.0 {
                0.5 * (a - c) / curvature
            } else {
                0.0
            };
            let top = b - 0.25 * (a - c) * shift;
            let at = (k as f64 + shift) / (POINTS - 1) as f64;
            (top / self.velocity_unit, at)
        };
        let (u_max, y_of_u_max) = peak(series[1]);
        let (v_max, x_of_v_max) = peak(series[2]);
        Convection {
            rayleigh: self.benchmark.rayleigh,
            nusselt,
            u_max,
            y_of_u_max,
            v_max,
            x_of_v_max,
        }
    }

    /// The error against the benchmark (module doc).
    pub fn error(&self, c: &Convection) -> ErrorReport {
        let b = self.benchmark;
        let relative = |got: f64, reference: f64| (got / reference - 1.0).abs();
        ErrorReport::norms(
            "de-vahl-davis",
            relative(c.nusselt, b.nusselt),
            relative(c.u_max, b.u_max.0).max(relative(c.v_max, b.v_max.0)),
        )
    }
}

/// `de-vahl-davis` bound to a case: its cavity and the time the means start.
#[derive(Debug, Clone, Copy)]
pub struct DeVahlDavis {
    pub cavity: HeatedCavity,
    pub average_from: f64,
}

impl crate::validation::Benchmark for DeVahlDavis {
    /// Nu and the centrelines, by default 100 samples over the diffusive time L^2 / kappa.
    fn observers(&self, _case: &Case, interval: Option<f64>) -> Vec<Observer> {
        let c = &self.cavity;
        let interval = interval.unwrap_or(0.01 * c.length / c.velocity_unit);
        c.observers(interval).to_vec()
    }
}

impl<const D: usize> Evaluation<D> for DeVahlDavis {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let [nu, u, v] = OBSERVERS.map(|name| series(end.case, record, name));
        let convection = self.cavity.convection([nu, u, v], self.average_from);
        Ok(Report {
            error: Some(self.cavity.error(&convection)),
            figures: figure("convection", &convection),
        })
    }
}
