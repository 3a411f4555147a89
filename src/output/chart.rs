//! The three kinds of chart the program draws as PNG: dots against curves, a scalar field
//! with a colour bar, and log-log lines. Text is set in DejaVu Sans compiled into the
//! binary, so no system font library is needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use crate::base::error::{Error, Result};

/// The font family every text is set in (registered from embedded bytes).
const FONT: &str = "sans-serif";
/// Series colours (Tableau 10), in order.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];
/// Pixels of the outer margin, the caption, and the axis label areas.
const MARGIN: u32 = 15;
const CAPTION: u32 = 40;
const X_LABELS: u32 = 50;
const Y_LABELS: u32 = 85;
/// Width of the colour bar's column, its tick labels included.
const BAR_COLUMN: u32 = 170;

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
pub type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

/// Measured points and the exact curve at one time, drawn in one colour.
pub struct DotsAndCurve {
    pub label: String,
    pub dots: Vec<(f64, f64)>,
    pub curve: Vec<(f64, f64)>,
}

/// Axis titles and the chart's caption.
pub struct Labels<'a> {
    pub title: &'a str,
    pub x: &'a str,
    pub y: &'a str,
}

/// Dots (measured) and lines (exact), one colour per series, with a legend.
pub fn dots_and_curves(
    path: &Path,
    size: (u32, u32),
    labels: &Labels,
    series: &[DotsAndCurve],
) -> Result<()> {
    let all = || series.iter().flat_map(|s| s.dots.iter().chain(&s.curve));
    let (xs, ys) = (padded(all().map(|p| p.0)), padded(all().map(|p| p.1)));
    save_png(path, size, |root| {
        let mut chart = framed_axes(root, labels, (xs, ys), &|v| tick(*v, xs.1 - xs.0), &|v| {
            tick(*v, ys.1 - ys.0)
        })?;
        for (i, s) in series.iter().enumerate() {
            let c = colour(i);
            chart.draw_series(LineSeries::new(s.curve.iter().copied(), c.stroke_width(2)))?;
            chart
                .draw_series(s.dots.iter().map(|&p| Circle::new(p, 3, c.filled())))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-8, 0), (8, 0)], c.stroke_width(2))
                        + Circle::new((0, 0), 3, c.filled())
                });
        }
        let points = series.iter().flat_map(|s| s.dots.iter().copied());
        chart
            .configure_series_labels()
            .position(emptier_right_corner(points, xs, ys))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()?;
        Ok(())
    })
}

/// A scalar on particles in a 2D box.
pub struct Field<'a> {
    pub labels: Labels<'a>,
    /// What the colour shows, with its unit: the colour bar's title.
    pub quantity: &'a str,
    pub centres: &'a [[f64; 2]],
    pub values: &'a [f64],
    /// Each particle is drawn as a square of this side, the particle spacing.
    pub cell: f64,
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Colour by log10 of the value (for errors spanning decades).
    pub log: bool,
    /// The colour scale's (lowest, highest) value; `None`: the values' own.
    pub range: Option<(f64, f64)>,
    /// Particles drawn grey whatever their value (boundary particles); empty: none.
    pub grey: &'a [bool],
    /// Each particle is drawn as a dot about 0.9 `cell` across (3 pixels at least) instead of
    /// a square, so that the particles stay apart.
    pub dots: bool,
}

/// The colour of a particle that `Field::grey` marks.
const GREY: RGBColor = RGBColor(165, 165, 165);

/// The picture size that keeps a box of `extent` (x, y) to scale in `field` with `width`
/// pixels, its plot between 200 and 600 pixels high.
pub fn field_size(width: u32, extent: [f64; 2]) -> (u32, u32) {
    let plot_width = width - BAR_COLUMN - Y_LABELS - 2 * MARGIN;
    let plot_height = (plot_width as f64 * extent[1] / extent[0]).clamp(200.0, 600.0);
    (width, plot_height as u32 + CAPTION + X_LABELS + 2 * MARGIN)
}

/// Particles coloured by value (viridis), the box kept to scale, with a colour bar.
pub fn field(path: &Path, size: (u32, u32), f: &Field) -> Result<()> {
    save_png(path, size, |root| field_on(root, f))
}

/// Draws `field`'s picture on `root`.
pub fn field_on(root: &Area, f: &Field) -> DrawResult {
    let size = root.dim_in_pixel();
    let mapped: Vec<f64> = if f.log {
        let top = f.values.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
        let floor = top * 1e-5;
        f.values.iter().map(|v| v.max(floor).log10()).collect()
    } else {
        f.values.to_vec()
    };
    let (lo, mut hi) = f.range.unwrap_or_else(|| {
        let lo = mapped.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = mapped.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    });
    if hi <= lo {
        hi = lo + 1.0;
    }
    let shade = |v: f64| ViridisRGB::get_color_normalized(v, lo, hi);
    let extent = [f.max[0] - f.min[0], f.max[1] - f.min[1]];
    // Margins that keep one metre the same number of pixels along x and y.
    let width = size.0 - BAR_COLUMN - Y_LABELS - 2 * MARGIN;
    let height = size.1 - CAPTION - X_LABELS - 2 * MARGIN;
    let scale = (width as f64 / extent[0]).min(height as f64 / extent[1]);
    let spare_x = width - (scale * extent[0]) as u32;
    let spare_y = height - (scale * extent[1]) as u32;
    let x_label_pixels = if (1e-2..1e4).contains(&extent[0]) {
        45
    } else {
        80
    };
    let bar_label = |v: f64| {
        if f.log {
            format!("{:.1e}", 10f64.powf(v))
        } else {
            tick(v, hi - lo)
        }
    };
    {
        let below_title = root.titled(f.labels.title, (FONT, 22))?;
        let (plot_area, bar_area) = below_title.split_horizontally(size.0 - BAR_COLUMN);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_left(MARGIN + spare_x / 2)
            .margin_right(MARGIN + spare_x - spare_x / 2)
            .margin_top(MARGIN + spare_y / 2)
            .margin_bottom(MARGIN + spare_y - spare_y / 2)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(f.min[0]..f.max[0], f.min[1]..f.max[1])?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(f.labels.x)
            .y_desc(f.labels.y)
            // As many ticks as fit their labels, up to plotters' default 11 (a narrow box has
            // few; `tick` writes long ones in scientific notation).
            .x_labels(((scale * extent[0]) as usize / x_label_pixels).clamp(2, 11))
            .y_labels(((scale * extent[1]) as usize / 40).clamp(2, 11))
            .x_label_formatter(&|v| tick(*v, extent[0]))
            .y_label_formatter(&|v| tick(*v, extent[1]))
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        let colour = |k: usize, v: f64| {
            if f.grey.get(k) == Some(&true) {
                GREY
            } else {
                shade(v)
            }
        };
        let inside = |c: &[f64; 2]| (0..2).all(|a| (f.min[a]..=f.max[a]).contains(&c[a]));
        let particles = f.centres.iter().zip(&mapped).enumerate();
        if f.dots {
            let radius = ((0.45 * f.cell * scale).round() as i32).max(1);
            chart.draw_series(
                particles
                    .filter(|(_, (c, _))| inside(c))
                    .map(|(k, (c, &v))| Circle::new((c[0], c[1]), radius, colour(k, v).filled())),
            )?;
        } else {
            let half = f.cell / 2.0;
            chart.draw_series(particles.map(|(k, (c, &v))| {
                Rectangle::new(
                    [(c[0] - half, c[1] - half), (c[0] + half, c[1] + half)],
                    colour(k, v).filled(),
                )
            }))?;
        }

        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(MARGIN + spare_y / 2)
            .margin_bottom(MARGIN + X_LABELS + spare_y - spare_y / 2)
            .margin_right(MARGIN + 20)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(f.quantity)
            .y_label_formatter(&|v| bar_label(*v))
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        let steps = 256;
        let dv = (hi - lo) / steps as f64;
        bar.draw_series((0..steps).map(|k| {
            let v = lo + k as f64 * dv;
            Rectangle::new([(0.0, v), (1.0, v + dv)], shade(v + dv / 2.0).filled())
        }))?;
    }
    Ok(())
}

/// Lines through points on log-log axes, one colour per series, with a legend.
pub struct LogLogSeries {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

pub fn log_log(
    path: &Path,
    size: (u32, u32),
    labels: &Labels,
    series: &[LogLogSeries],
) -> Result<()> {
    // Drawn in log10 coordinates on linear axes, whole decades wide, ticks labelled 10^v:
    // plotters' own log axes label only the powers of ten, one tick for a one-decade study.
    let logs: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .map(|p| (p.0.log10(), p.1.log10()))
                .collect()
        })
        .collect();
    let decades = |axis: fn(&(f64, f64)) -> f64| {
        let values = logs.iter().flatten().map(axis);
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
    };
    let (xs, ys) = (decades(|p| p.0), decades(|p| p.1));
    let power = |v: &f64| format!("{:.1e}", 10f64.powf(*v));
    save_png(path, size, |root| {
        let mut chart = framed_axes(root, labels, (xs, ys), &power, &power)?;
        for (i, (s, points)) in series.iter().zip(&logs).enumerate() {
            let c = colour(i);
            chart.draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))?;
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled())))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-8, 0), (8, 0)], c.stroke_width(2))
                        + Circle::new((0, 0), 4, c.filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()?;
        Ok(())
    })
}

/// Draws on a white picture of `size` pixels and writes it to `path`, through a temporary
/// file and a rename like every output.
type Axes<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The frame the line plots share: title, margins, x/y ranges, grid and labelled axes.
fn framed_axes<'a, 'b>(
    root: &'a Area<'b>,
    labels: &Labels,
    (xs, ys): ((f64, f64), (f64, f64)),
    x_tick: &dyn Fn(&f64) -> String,
    y_tick: &dyn Fn(&f64) -> String,
) -> std::result::Result<Axes<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(root)
        .caption(labels.title, (FONT, 22))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)?;
    chart
        .configure_mesh()
        .x_desc(labels.x)
        .y_desc(labels.y)
        .x_label_formatter(x_tick)
        .y_label_formatter(y_tick)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()?;
    Ok(chart)
}

/// Registers the embedded DejaVu Sans as `FONT`, once.
pub(crate) fn register_font() {
    static FONT_ONCE: Once = Once::new();
    FONT_ONCE.call_once(|| {
        let registered =
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        assert!(registered.is_ok(), "DejaVu Sans is a valid font");
    });
}

/// The temporary name a picture is drawn to before its rename: `.<stem>.tmp.<extension>`
/// beside it.
pub(crate) fn temporary(path: &Path, extension: &str) -> PathBuf {
    let dir = path.parent().unwrap_or(Path::new("."));
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.join(format!(".{stem}.tmp.{extension}"))
}

/// A drawing error as an I/O error of the file being drawn.
pub(crate) fn drawing_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(e.to_string()))
}

fn save_png(path: &Path, size: (u32, u32), draw: impl FnOnce(&Area) -> DrawResult) -> Result<()> {
    register_font();
    let tmp = temporary(path, "png");
    let drawn = (|| -> DrawResult {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
        Ok(())
    })();
    drawn.map_err(|e| drawing_error(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// The range of the values with 5 % padding on each side.
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        // No finite value (an observer that saw no material): any range draws nothing.
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

/// The right-hand corner of the chart with fewer points, for the legend.
fn emptier_right_corner(
    points: impl Iterator<Item = (f64, f64)>,
    xs: (f64, f64),
    ys: (f64, f64),
) -> SeriesLabelPosition {
    let (x_mid, y_mid) = ((xs.0 + xs.1) / 2.0, (ys.0 + ys.1) / 2.0);
    let (upper, lower) = points.filter(|p| p.0 > x_mid).fold((0, 0), |(u, l), p| {
        if p.1 > y_mid { (u + 1, l) } else { (u, l + 1) }
    });
    if upper <= lower {
        SeriesLabelPosition::UpperRight
    } else {
        SeriesLabelPosition::LowerRight
    }
}

/// A tick label with as many digits as a tenth of the axis span needs: fixed for values from
/// 1e-3 to 1e5, else in powers of ten, whatever the offset (a free surface's level, 1.004 +-
/// 0.003, reads 1.0040 and 1.0070, not 1.0e0 twice).
fn tick(v: f64, span: f64) -> String {
    // Rounding leaves 1e-20 where the tick is 0.
    if v.abs() < 1e-9 * span {
        return "0".to_string();
    }
    let step = if span > 0.0 { span / 10.0 } else { v.abs() };
    if (1e-3..1e5).contains(&v.abs()) && step >= 1e-8 {
        let digits = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
        format!("{v:.digits$}")
    } else {
        let mantissa = (v.abs().log10().floor() - step.log10().floor()).clamp(1.0, 8.0) as usize;
        format!("{v:.mantissa$e}")
    }
}

/// One line of a panel.
pub struct Line {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Drawn as dots (reference data) instead of a line.
    pub markers: bool,
}

/// A titled chart of lines against t.
pub struct Panel {
    pub title: String,
    pub lines: Vec<Line>,
}

/// Panels stacked in one picture (observers.png): each its own axes, lines coloured in
/// order, with a legend; a panel with no finite point is left blank but titled.
pub fn panels(path: &Path, panels: &[Panel]) -> Result<()> {
    let height = 320 * panels.len().max(1) as u32;
    save_png(path, (900, height), |root| {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(&areas) {
            let finite = || {
                panel
                    .lines
                    .iter()
                    .flat_map(|l| l.points.iter())
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
            };
            let (xs, ys) = (padded(finite().map(|p| p.0)), padded(finite().map(|p| p.1)));
            let labels = Labels {
                title: &panel.title,
                x: "t",
                y: "",
            };
            let mut chart =
                framed_axes(area, &labels, (xs, ys), &|v| tick(*v, xs.1 - xs.0), &|v| {
                    tick(*v, ys.1 - ys.0)
                })?;
            for (i, line) in panel.lines.iter().enumerate() {
                let c = colour(i);
                let points = line
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite());
                if line.markers {
                    chart
                        .draw_series(points.map(|p| Circle::new(p, 4, c.filled())))?
                        .label(&line.label)
                        .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
                } else {
                    chart
                        .draw_series(LineSeries::new(points, c.stroke_width(2)))?
                        .label(&line.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x - 8, y), (x + 8, y)], c.stroke_width(2))
                        });
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 15))
                .draw()?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_the_digits_the_span_needs() {
        assert_eq!(tick(0.2, 1.0), "0.2");
        assert_eq!(tick(0.25, 0.98), "0.25");
        assert_eq!(tick(40.0, 100.0), "40");
        assert_eq!(tick(1.2e-5, 1.3e-5), "1.2e-5");
        assert_eq!(tick(-1.36e-20, 1e-3), "0");
        assert_eq!(tick(1.004, 0.005), "1.0040");
        assert_eq!(tick(-0.005, 0.025), "-0.005");
        assert_eq!(tick(2e-5, 1e-4), "2.0e-5");
        assert_eq!(tick(3e6, 1e6), "3.0e6");
    }

    #[test]
    fn panels_without_finite_points_or_with_one_time_are_drawn() {
        // A line observer whose middle point lies in no material, sampled once (a steady
        // solve): this hung plotters with an infinite range before.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("observers.png");
        let drawn = [
            Panel {
                title: "empty".into(),
                lines: vec![Line {
                    label: "T".into(),
                    points: vec![(0.0, f64::NAN)],
                    markers: false,
                }],
            },
            Panel {
                title: "one time".into(),
                lines: vec![Line {
                    label: "p".into(),
                    points: vec![(0.0, 2.0)],
                    markers: true,
                }],
            },
        ];
        panels(&path, &drawn).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 0);
    }
}
