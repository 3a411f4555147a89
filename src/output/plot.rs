//! The pictures of a finished run (`output.plots`): field.png for 2D heat cases, and the
//! pictures benchmarks draw with these functions (profile.png of a flow's exact solution,
//! error.png of a heat case's).

use std::path::Path;

use crate::base::error::Result;
use crate::case::{Case, Physics};
use crate::output::chart::{self, DotsAndCurve, Field, Labels};
use crate::output::csv::ProfilePoint;
use crate::store::particles::Particles;

/// Pixel sizes of the pictures.
pub const PROFILE_SIZE: (u32, u32) = (800, 600);
pub const FIELD_SIZE: (u32, u32) = (820, 640);

/// Writes the pictures of the state that fit the case into `dir`: field.png for 2D heat.
/// A benchmark draws its own (src/validation/exact.rs: error.png and profile.png).
pub fn run_plots<const D: usize>(dir: &Path, case: &Case, particles: &Particles<D>) -> Result<()> {
    if case.physics == Physics::Heat && D == 2 {
        let n = particles.n_material;
        let centres = centres_2d(particles);
        let title = format!("{}: temperature, {n} particles", case.name);
        heat_png(
            &dir.join("field.png"),
            case,
            &centres,
            &particles.temperature[..n],
            &title,
            "T (K)",
            false,
        )?;
    }
    Ok(())
}

/// The material particles' centres in the plane.
pub fn centres_2d<const D: usize>(particles: &Particles<D>) -> Vec<[f64; 2]> {
    let n = particles.n_material;
    particles.x[..n].iter().map(|x| [x[0], x[1]]).collect()
}

/// u(y) at every comparison time: SPH dots, exact lines.
pub fn profile_png(path: &Path, case: &Case, points: &[ProfilePoint]) -> Result<()> {
    let mut series: Vec<(f64, DotsAndCurve)> = Vec::new();
    for p in points {
        if series.last().is_none_or(|s| s.0 != p.time) {
            let label = format!("t = {} s", p.time);
            series.push((
                p.time,
                DotsAndCurve {
                    label,
                    dots: Vec::new(),
                    curve: Vec::new(),
                },
            ));
        }
        let s = &mut series.last_mut().expect("a series was just pushed").1;
        s.dots.push((p.u_sph, p.y));
        s.curve.push((p.u_exact, p.y));
    }
    for (_, s) in &mut series {
        s.curve.sort_by(|a, b| a.1.total_cmp(&b.1));
        s.curve.dedup_by(|a, b| a.1 == b.1);
    }
    let series: Vec<DotsAndCurve> = series.into_iter().map(|s| s.1).collect();
    let title = format!(
        "{}: velocity profile, SPH (dots) and exact (lines)",
        case.name
    );
    let labels = Labels {
        title: &title,
        x: "u, velocity along x (m/s)",
        y: "y (m)",
    };
    chart::dots_and_curves(path, PROFILE_SIZE, &labels, &series)
}

/// A 2D field of values at `centres`, on a log scale when `log`.
pub fn heat_png(
    path: &Path,
    case: &Case,
    centres: &[[f64; 2]],
    values: &[f64],
    title: &str,
    quantity: &str,
    log: bool,
) -> Result<()> {
    let field = Field {
        labels: Labels {
            title,
            x: "x (m)",
            y: "y (m)",
        },
        quantity,
        centres,
        values,
        cell: case.dx,
        min: [case.domain.min[0], case.domain.min[1]],
        max: [case.domain.max[0], case.domain.max[1]],
        log,
        range: None,
        grey: &[],
        dots: false,
    };
    chart::field(path, FIELD_SIZE, &field)
}
