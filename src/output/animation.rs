//! animation.gif: the snapshots a 2D fluid run wrote, read back from its folder (so that a
//! resumed run's animation has every frame), one frame each, the particles as dots coloured
//! by speed on one scale for the whole animation, the boundary particles grey.

use std::path::Path;

use crate::base::error::{Error, Result};
use crate::case::{Case, Physics};
use crate::output::chart::{self, Field, Labels};
use crate::output::gif_file::Gif;
use crate::output::vtk;

/// Frame width in pixels; the height keeps the first frame's particles to scale.
const WIDTH: u32 = 800;
/// At most this many frames: every k-th snapshot of a longer series, and the last.
const MAX_FRAMES: usize = 200;
/// How long each frame shows.
const FRAME_DELAY_MS: u32 = 100;

/// One snapshot's particles as drawn: positions, speeds and which are boundary particles.
struct Frame {
    centres: Vec<[f64; 2]>,
    speed: Vec<f64>,
    boundary: Vec<bool>,
}

/// Draws `dir/animation.gif` from the snapshots listed in `snapshots` (time, .vtu file name in
/// `dir`) when the case is a 2D fluid that writes snapshots at an interval and draws plots;
/// does nothing otherwise.
pub fn draw_animation(dir: &Path, case: &Case, snapshots: &[(f64, String)]) -> Result<()> {
    let output = &case.output;
    let wanted = case.dim == 2
        && case.physics == Physics::Fluid
        && output.vtk
        && output.interval > 0.0
        && output.plots;
    if !wanted || snapshots.is_empty() {
        return Ok(());
    }
    let chosen: Vec<&(f64, String)> = frame_indices(snapshots.len())
        .map(|k| &snapshots[k])
        .collect();
    // One pass for the colour scale and the box, one to draw: a frame at a time in memory.
    let mut top = 0.0f64;
    let mut bounds = None;
    for (_, file) in &chosen {
        let frame = read_frame(&dir.join(file))?;
        top = frame
            .speed
            .iter()
            .zip(&frame.boundary)
            .filter(|(_, b)| !**b)
            .fold(top, |top, (s, _)| top.max(*s));
        bounds.get_or_insert_with(|| bounding_box(&frame.centres));
    }
    let (min, max) = bounds.expect("at least one frame");
    let size = chart::field_size(WIDTH, [max[0] - min[0], max[1] - min[1]]);
    let mut gif = Gif::create(&dir.join("animation.gif"), size, FRAME_DELAY_MS)?;
    for (time, file) in chosen {
        let frame = read_frame(&dir.join(file))?;
        let title = format!("{}: speed, t = {} s", case.name, shown(*time));
        let field = Field {
            labels: Labels {
                title: &title,
                x: "x (m)",
                y: "y (m)",
            },
            quantity: "|v| (m/s)",
            centres: &frame.centres,
            values: &frame.speed,
            cell: case.dx,
            min,
            max,
            log: false,
            range: Some((0.0, top)),
            grey: &frame.boundary,
            dots: true,
        };
        gif.frame(|root| chart::field_on(root, &field))?;
    }
    gif.finish()
}

/// The snapshots drawn of `n`: all of them up to `MAX_FRAMES`, otherwise every k-th with the
/// smallest k that keeps them (and the last) within it.
fn frame_indices(n: usize) -> impl Iterator<Item = usize> {
    let k = if n <= MAX_FRAMES {
        1
    } else {
        (n - 1).div_ceil(MAX_FRAMES - 1)
    };
    (0..n).filter(move |i| i % k == 0 || *i == n - 1)
}

/// A snapshot's positions, speeds |v| and boundary flags.
fn read_frame(path: &Path) -> Result<Frame> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let invalid = |reason: String| {
        Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, reason),
        )
    };
    let snapshot = vtk::read_vtu(&bytes).map_err(|e| invalid(e.to_string()))?;
    let n = snapshot.points.len();
    let array = |name: &str, components: usize| {
        snapshot
            .array(name)
            .filter(|a| a.components == components && a.values.len() == n * components)
            .ok_or_else(|| invalid(format!("no {name} array of {components} components")))
    };
    let velocity = array("velocity", 3)?;
    let boundary = array("boundary", 1)?;
    Ok(Frame {
        centres: snapshot.points.iter().map(|p| [p[0], p[1]]).collect(),
        speed: velocity
            .values
            .chunks_exact(3)
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .collect(),
        boundary: boundary.values.iter().map(|&b| b == 1.0).collect(),
    })
}

/// The box of `points` (finite ones), 2 % wider on each side than their extent; a unit box
/// around a single point.
fn bounding_box(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for p in points
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
    {
        for a in 0..2 {
            min[a] = min[a].min(p[a]);
            max[a] = max[a].max(p[a]);
        }
    }
    if min[0] > max[0] {
        return ([0.0; 2], [1.0; 2]);
    }
    let span = (max[0] - min[0]).max(max[1] - min[1]);
    let pad = if span > 0.0 { 0.02 * span } else { 0.5 };
    (min.map(|v| v - pad), max.map(|v| v + pad))
}

/// A time in its shortest form at 6 significant digits (0.030000000000000002 as 0.03).
fn shown(t: f64) -> String {
    let rounded: f64 = format!("{t:.5e}").parse().unwrap_or(t);
    format!("{rounded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_series_is_thinned_to_every_kth_snapshot_and_the_last() {
        assert!(frame_indices(5).eq(0..5));
        assert!(frame_indices(MAX_FRAMES).eq(0..MAX_FRAMES));
        for n in [MAX_FRAMES + 1, 399, 400, 401, 1000, 12345] {
            let chosen: Vec<usize> = frame_indices(n).collect();
            assert!(chosen.len() <= MAX_FRAMES, "{n}: {}", chosen.len());
            assert!(chosen.len() >= MAX_FRAMES / 2, "{n}: {}", chosen.len());
            assert_eq!(chosen[0], 0);
            assert_eq!(*chosen.last().unwrap(), n - 1, "{n}: the last");
            let k = chosen[1];
            assert!(
                chosen[..chosen.len() - 1]
                    .iter()
                    .enumerate()
                    .all(|(i, &c)| c == i * k)
            );
        }
    }

    #[test]
    fn times_are_shown_short() {
        assert_eq!(shown(0.030000000000000002), "0.03");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(1.25), "1.25");
    }

    #[test]
    fn the_box_holds_every_point_and_survives_one_point() {
        let (min, max) = bounding_box(&[[0.0, 0.0], [1.0, 0.5]]);
        assert!(min[0] < 0.0 && min[1] < 0.0 && max[0] > 1.0 && max[1] > 0.5);
        let (min, max) = bounding_box(&[[2.0, 3.0]]);
        assert!(max[0] > min[0] && max[1] > min[1]);
        assert_eq!(bounding_box(&[]), ([0.0; 2], [1.0; 2]));
    }
}
