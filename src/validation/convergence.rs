//! `sph validate --convergence`: each validation case at 2 dx and dx, heat cases also at
//! dx / 2 when that is cheap; the L2 error against dx, the fitted order, convergence.png.

use std::fmt::Write as _;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::case::{Case, Override, Physics};
use crate::output::chart::{self, Labels, LogLogSeries};
use crate::run::RunOptions;
use crate::validation::run;
use crate::validation::validate::select;

/// Pixel size of convergence.png.
pub const CONVERGENCE_SIZE: (u32, u32) = (760, 560);
/// A dx / 2 run costs about 16 times the dx run in 2D (4x the particles, 4x the steps); it is
/// done only when that estimate stays under this many seconds.
pub const CHEAP_SECONDS: f64 = 60.0;

/// One run of the study.
#[derive(Debug, Clone)]
pub struct Point {
    pub dx: f64,
    pub particles: usize,
    pub l2_relative: f64,
    /// `plate`: the L2 error away from the two bottom corners.
    pub l2_away_from_corners: Option<f64>,
    pub wall_seconds: f64,
}

/// The runs of one case, coarsest first.
#[derive(Debug, Clone)]
pub struct CaseStudy {
    pub name: String,
    /// The box's height (extent along y: the channel width of the flows), to plot dx / H.
    pub height: f64,
    pub points: Vec<Point>,
}

impl CaseStudy {
    /// Least-squares slope of log(error) against log(dx).
    pub fn order(&self) -> f64 {
        fitted_order(self.points.iter().map(|p| (p.dx, p.l2_relative)))
    }

    pub fn order_away_from_corners(&self) -> Option<f64> {
        let pairs: Option<Vec<(f64, f64)>> = self
            .points
            .iter()
            .map(|p| p.l2_away_from_corners.map(|e| (p.dx, e)))
            .collect();
        pairs.map(fitted_order)
    }
}

/// The slope of the least-squares line through (log dx, log error).
pub fn fitted_order(points: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    let logs: Vec<(f64, f64)> = points
        .into_iter()
        .map(|(dx, e)| (dx.ln(), e.ln()))
        .collect();
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Runs the study for the named validation cases (all when empty) under
/// `out_root/convergence/` and draws `out_root/convergence.png`.
pub fn study(names: &[String], out_root: &Path) -> Result<Vec<CaseStudy>> {
    let mut studies = Vec::new();
    for b in select(names)? {
        let base = Case::parse(b.text, b.name, &[])?;
        let mut study = CaseStudy {
            name: b.name.to_string(),
            height: base.domain.extent(1),
            points: Vec::new(),
        };
        for factor in [2.0, 1.0, 0.5] {
            if factor < 1.0 {
                let last = study.points.last().map_or(0.0, |p| p.wall_seconds);
                if base.physics != Physics::Heat || 16.0 * last > CHEAP_SECONDS {
                    break;
                }
            }
            let dx = factor * base.dx;
            let overrides = [
                Override::parse("output.vtk=false")?,
                Override::parse("output.plots=false")?,
                Override::parse(&format!("particles.dx={dx:?}"))?,
            ];
            let options = RunOptions {
                out_dir: Some(
                    out_root
                        .join("convergence")
                        .join(format!("{}-dx{dx:e}", b.name)),
                ),
                quiet: false,
                ..RunOptions::default()
            };
            let summary = match Case::parse(b.text, b.name, &overrides)
                .and_then(|case| run(&case, &options))
            {
                Ok(summary) => summary,
                // A coarser spacing can break a rule of the case (a periodic side shorter than
                // three support radii, a body in a flow thinner than the support), when it is
                // read or set up: that resolution is left out.
                Err(Error::Input(why)) => {
                    eprintln!("{} at dx = {dx:e}: left out: {why}", b.name);
                    continue;
                }
                Err(e) => return Err(e),
            };
            let e = summary
                .error
                .expect("validation cases have an exact solution");
            eprintln!(
                "{} at dx = {dx:e}: L2 {:.3e} in {:.1} s",
                b.name, e.l2_relative, summary.wall_seconds
            );
            study.points.push(Point {
                dx,
                particles: summary.particles.total,
                l2_relative: e.l2_relative,
                l2_away_from_corners: e.l2_relative_away_from_corners,
                wall_seconds: summary.wall_seconds,
            });
        }
        if study.points.len() < 2 {
            eprintln!("{}: fewer than two resolutions run, no order", b.name);
        } else {
            studies.push(study);
        }
    }
    draw(&out_root.join("convergence.png"), &studies)?;
    Ok(studies)
}

fn draw(path: &Path, studies: &[CaseStudy]) -> Result<()> {
    let mut series = Vec::new();
    for s in studies {
        let scaled = |e: &dyn Fn(&Point) -> Option<f64>| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .filter_map(|p| e(p).map(|e| (p.dx / s.height, e)))
                .collect()
        };
        series.push(LogLogSeries {
            label: format!("{} (order {:.2})", s.name, s.order()),
            points: scaled(&|p| Some(p.l2_relative)),
        });
        if let Some(order) = s.order_away_from_corners() {
            series.push(LogLogSeries {
                label: format!("{}, away from corners (order {order:.2})", s.name),
                points: scaled(&|p| p.l2_away_from_corners),
            });
        }
    }
    let labels = Labels {
        title: "Convergence: L2 error against particle spacing",
        x: "dx / H  (H: the height of the box, along y)",
        y: "L2 relative error",
    };
    chart::log_log(path, CONVERGENCE_SIZE, &labels, &series)
}

/// The table `sph validate --convergence` prints.
pub fn table(studies: &[CaseStudy]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:>10} {:>9} {:>10} {:>8}",
        "case", "dx", "particles", "L2 rel", "wall s"
    );
    for st in studies {
        for p in &st.points {
            let _ = writeln!(
                s,
                "{:<16} {:>10.3e} {:>9} {:>10.3e} {:>8.2}",
                st.name, p.dx, p.particles, p.l2_relative, p.wall_seconds
            );
        }
        let _ = write!(s, "{:<16} order {:.2}", st.name, st.order());
        if let Some(o) = st.order_away_from_corners() {
            let _ = write!(s, " (away from the corners {o:.2})");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_order_is_the_log_log_slope() {
        let second = [(0.1, 4e-3), (0.05, 1e-3), (0.025, 2.5e-4)];
        assert!((fitted_order(second) - 2.0).abs() < 1e-12);
        assert!((fitted_order([(0.2, 0.1), (0.1, 0.05)]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn convergence_png_is_drawn_at_its_size() {
        let dir = tempfile::tempdir().unwrap();
        let point = |dx: f64, e: f64| Point {
            dx,
            particles: 100,
            l2_relative: e,
            l2_away_from_corners: Some(e / 10.0),
            wall_seconds: 0.1,
        };
        let study = CaseStudy {
            name: "plate".to_string(),
            height: 1.0,
            points: vec![point(0.1, 4e-3), point(0.05, 1e-3)],
        };
        let path = dir.path().join("convergence.png");
        draw(&path, &[study]).unwrap();
        let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
        let info = png::Decoder::new(file).read_info().unwrap().info().clone();
        assert_eq!((info.width, info.height), CONVERGENCE_SIZE);
    }
}
