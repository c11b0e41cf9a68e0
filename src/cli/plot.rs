//! PNG plots with plotters' pure-Rust bitmap backend and a vendored DejaVu Sans, so the
//! images need no system library and come out the same on every machine.

use super::CliError;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

pub(super) fn font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Only a malformed font file fails here, and the vendored one is fixed.
        register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the vendored DejaVu Sans parses"));
    });
}

pub(super) fn err(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

pub(super) fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        (lo - 0.5, hi + 0.5)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A line plot of `(x, y)` with axis labels.
pub fn line(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    xy: &[(f64, f64)],
) -> Result<(), CliError> {
    lines(path, title, x_label, y_label, &[("", xy)])
}

/// Marks on a pressure-drop plot: where the statistics window starts, its mean and the
/// bed weight per area (all in the plot's units).
pub struct DpMarks {
    /// Start of the statistics window (s).
    pub t_startup: f64,
    /// Mean of the window.
    pub mean: f64,
    /// Bed weight over the cross-section, if known.
    pub weight: Option<f64>,
}

/// The pressure-drop trace scaled to the statistics window's range (the start-up, often
/// far outside it, is drawn clipped at the frame and noted in the caption), with the
/// window's start, its mean and the bed weight marked.
pub fn pressure_drop(path: &Path, xy: &[(f64, f64)], m: &DpMarks) -> Result<(), CliError> {
    let root = xy_canvas(path)?;
    let (x0, x1) = bounds(xy.iter().map(|p| p.0));
    let in_window = xy.iter().filter(|p| p.0 >= m.t_startup).map(|p| p.1);
    let (mut y0, mut y1) = bounds(in_window.chain(m.weight));
    if y0 > 0.0 && y0 < 0.3 * y1 {
        y0 = 0.0;
    }
    if y1.is_nan() || y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let clipped = xy.iter().any(|p| p.1 < y0 || p.1 > y1);
    let caption = if clipped {
        "Bed pressure drop (start-up clipped at the frame)"
    } else {
        "Bed pressure drop"
    };
    let mut chart = xy_chart(
        &root,
        path,
        caption,
        ("t (s)", "dp (kPa)"),
        (x0, x1),
        (y0, y1),
    )?;
    let clamp = |y: f64| y.clamp(y0, y1);
    chart
        .draw_series(LineSeries::new(
            xy.iter().map(|&(x, y)| (x, clamp(y))),
            &BLUE,
        ))
        .map_err(|e| err(path, e))?
        .label("dp")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLUE));
    let grey = RGBColor(120, 120, 120);
    chart
        .draw_series(LineSeries::new(
            [(m.t_startup, y0), (m.t_startup, y1)],
            grey.stroke_width(2),
        ))
        .map_err(|e| err(path, e))?
        .label(format!("statistics from t = {} s", m.t_startup))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], grey.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            [(m.t_startup.max(x0), m.mean), (x1, m.mean)],
            RED.stroke_width(2),
        ))
        .map_err(|e| err(path, e))?
        .label(format!("mean {:.3}", m.mean))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RED.stroke_width(2)));
    if let Some(w) = m.weight {
        let green = RGBColor(0, 140, 60);
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, w), (x1, w)],
                8,
                6,
                green.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?
            .label(format!("bed weight / area {w:.3}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], green.stroke_width(2)));
    }
    legend(&mut chart, path)?;
    root.present().map_err(|e| err(path, e))
}

/// A blue-to-red colour for `f` in [0, 1].
fn colour(f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    RGBColor((255.0 * f) as u8, 40, (255.0 * (1.0 - f)) as u8)
}

/// A vertical colour bar for values `lo..hi` labelled `label`, in `area`.
fn colour_bar(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    path: &Path,
    label: &str,
    lo: f64,
    hi: f64,
    palette: fn(f64) -> RGBColor,
) -> Result<(), CliError> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(30)
        .margin_bottom(40)
        .margin_right(8)
        .y_label_area_size(55)
        .caption(label, ("sans-serif", 13))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| err(path, e))?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_labels(6)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(path, e))?;
    let n = 100;
    bar.draw_series((0..n).map(|k| {
        let (a, b) = (
            lo + (hi - lo) * k as f64 / n as f64,
            lo + (hi - lo) * (k + 1) as f64 / n as f64,
        );
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            palette((k as f64 + 0.5) / n as f64).filled(),
        )
    }))
    .map_err(|e| err(path, e))?;
    Ok(())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A white 900 × 500 canvas for a chart of series.
fn xy_canvas(path: &Path) -> Result<Area<'_>, CliError> {
    font();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    Ok(root)
}

/// Axes over `x0..x1` × `y0..y1` labelled `(x_label, y_label)` on `area`, titled.
fn xy_chart<'a, 'b>(
    area: &'a Area<'b>,
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<Chart<'a, 'b>, CliError> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    Ok(chart)
}

/// The legend of the labelled series of `chart`, in its upper right corner.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, path: &Path) -> Result<(), CliError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))
}

/// A white canvas for a picture of a `width` × `height` bed at its aspect, 900 pixels
/// high, with 110 pixels on the right for a colour bar; and its bed height in pixels.
fn bed_canvas(path: &Path, width: f64, height: f64) -> Result<(Area<'_>, u32), CliError> {
    font();
    let px_h = 900u32;
    let px_w = ((px_h as f64 * width / height).round() as u32).max(210) + 90;
    let root = BitMapBackend::new(path, (px_w + 110, px_h + 70)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    Ok((root, px_h))
}

/// The bed's axes (x and y in m) on `area`, titled.
fn bed_chart<'a, 'b>(
    area: &'a Area<'b>,
    path: &Path,
    title: &str,
    width: f64,
    height: f64,
) -> Result<Chart<'a, 'b>, CliError> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 14))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..width, 0.0..height)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_labels(4)
        .y_labels(10)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(path, e))?;
    Ok(chart)
}

/// A particle of a picture: its centre (m), its radius (m) and the value colouring it.
#[derive(Debug, Clone, Copy)]
pub struct Disc {
    /// Centre across the width (m).
    pub x: f64,
    /// Centre height (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
    /// What colours it, on the picture's colour range.
    pub value: f64,
}

/// The colour scale of a particle picture: blue at `lo`, red at `hi`, named `label`
/// on the colour bar.
pub struct ColourScale<'a> {
    /// The colour bar's title, with units.
    pub label: &'a str,
    /// The value drawn blue.
    pub lo: f64,
    /// The value drawn red.
    pub hi: f64,
}

/// Particles as discs of their radius in a `width` × `height` bed (m), coloured by
/// their values on `scale` (blue low, red high), with axis titles, a colour bar and the
/// bed's aspect.
pub fn particles(
    path: &Path,
    title: &str,
    (width, height): (f64, f64),
    discs: &[Disc],
    scale: &ColourScale<'_>,
) -> Result<(), CliError> {
    let (root, px_h) = bed_canvas(path, width, height)?;
    let (main, side) = root.split_horizontally(root.dim_in_pixel().0 - 110);
    let mut chart = bed_chart(&main, path, title, width, height)?;
    let (lo, hi) = (scale.lo, scale.hi);
    let px_per_m = px_h as f64 / height;
    chart
        .draw_series(discs.iter().map(|d| {
            let f = (d.value - lo) / (hi - lo);
            Circle::new(
                (d.x, d.y),
                ((d.radius * px_per_m).round() as i32).max(1),
                colour(f).filled(),
            )
        }))
        .map_err(|e| err(path, e))?;
    colour_bar(&side, path, scale.label, lo, hi, colour)
}

/// A grey-scale colour for porosity-like `f` in [0, 1] (dark dense, light dilute).
fn grey(f: f64) -> RGBColor {
    let v = (40.0 + 215.0 * f.clamp(0.0, 1.0)) as u8;
    RGBColor(v, v, v)
}

/// A cell field on an `nx` × `ny` grid over `width` × `height` (cell `i + nx j`), drawn
/// as filled cells on `lo..hi` with a colour bar labelled `label`, and, when given,
/// gas velocity arrows `(ux, uy)` per cell scaled so the fastest spans a cell.
#[allow(clippy::too_many_arguments)]
pub fn cell_field(
    path: &Path,
    title: &str,
    (nx, ny): (usize, usize),
    (width, height): (f64, f64),
    values: &[f64],
    (lo, hi): (f64, f64),
    label: &str,
    arrows: Option<&[(f64, f64)]>,
) -> Result<(), CliError> {
    let (root, _) = bed_canvas(path, width, height)?;
    let (main, side) = root.split_horizontally(root.dim_in_pixel().0 - 110);
    let mut chart = bed_chart(&main, path, title, width, height)?;
    let (dx, dy) = (width / nx as f64, height / ny as f64);
    let span = (hi - lo).max(1e-300);
    chart
        .draw_series((0..nx * ny).map(|c| {
            let (i, j) = ((c % nx) as f64, (c / nx) as f64);
            let f = (values[c] - lo) / span;
            Rectangle::new(
                [(i * dx, j * dy), ((i + 1.0) * dx, (j + 1.0) * dy)],
                grey(f).filled(),
            )
        }))
        .map_err(|e| err(path, e))?;
    if let Some(u) = arrows {
        let top = u
            .iter()
            .map(|&(a, b)| a.hypot(b))
            .fold(0.0, f64::max)
            .max(1e-300);
        let cell = dx.min(dy);
        chart
            .draw_series((0..nx * ny).map(|c| {
                let (x, y) = (((c % nx) as f64 + 0.5) * dx, ((c / nx) as f64 + 0.5) * dy);
                let (ux, uy) = u[c];
                let s = 0.9 * cell / top;
                PathElement::new([(x, y), (x + s * ux, y + s * uy)], RED.stroke_width(2))
            }))
            .map_err(|e| err(path, e))?;
    }
    colour_bar(&side, path, label, lo, hi, grey)
}

/// Labelled line series in one plot: one in blue, several each in its own colour with a
/// legend.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<(), CliError> {
    let root = xy_canvas(path)?;
    let x = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
    let y = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let mut chart = xy_chart(&root, path, title, (x_label, y_label), x, y)?;
    for (k, (name, xy)) in series.iter().enumerate() {
        // One series is drawn in blue with no legend; several in the palette's colours.
        let c = if series.len() == 1 {
            BLUE.to_rgba()
        } else {
            Palette99::pick(k).to_rgba()
        };
        chart
            .draw_series(LineSeries::new(xy.iter().copied(), c))
            .map_err(|e| err(path, e))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c));
    }
    if series.len() == 1 {
        return root.present().map_err(|e| err(path, e));
    }
    legend(&mut chart, path)?;
    root.present().map_err(|e| err(path, e))
}

/// One value per category with its interval: a point at `mean` and a bar from `mean −
/// half_width` to `mean + half_width`, the categories' labels under the axis. A
/// category whose mean is not finite (no value) is left empty; one with no half-width
/// (a single replica) gets a point alone.
pub fn intervals(
    path: &Path,
    title: &str,
    y_label: &str,
    labels: &[String],
    points: &[(f64, Option<f64>)],
) -> Result<(), CliError> {
    font();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let spans = points
        .iter()
        .filter(|p| p.0.is_finite())
        .flat_map(|&(m, h)| {
            let h = h.unwrap_or(0.0);
            [m - h, m + h]
        });
    let (y0, y1) = bounds(spans);
    // A discrete range's end is one of its values: 0..=n-1 for n categories.
    let last = labels.len().max(1) as i32 - 1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(60)
        .y_label_area_size(75)
        .build_cartesian_2d((0..last).into_segmented(), y0..y1)
        .map_err(|e| err(path, e))?;
    let label_of = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
            labels.get(*i as usize).cloned().unwrap_or_default()
        }
        SegmentValue::Last => String::new(),
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .y_max_light_lines(1)
        .x_labels(labels.len().max(1))
        .x_label_formatter(&label_of)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    let style = BLUE.stroke_width(2);
    for (i, &(m, h)) in points.iter().enumerate() {
        if !m.is_finite() {
            continue;
        }
        let x = || SegmentValue::CenterOf(i as i32);
        if let Some(h) = h.filter(|h| h.is_finite()) {
            chart
                .draw_series([PathElement::new([(x(), m - h), (x(), m + h)], style)])
                .map_err(|e| err(path, e))?;
            for y in [m - h, m + h] {
                chart
                    .draw_series([
                        EmptyElement::at((x(), y)) + PathElement::new([(-8, 0), (8, 0)], style)
                    ])
                    .map_err(|e| err(path, e))?;
            }
        }
        chart
            .draw_series([Circle::new((x(), m), 5, BLUE.filled())])
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// Lacey's mixing index `(t, M)` against time on `0..` just above 1, with the random
/// mixture's M = 1 marked.
pub fn mixing(path: &Path, title: &str, tm: &[(f64, f64)]) -> Result<(), CliError> {
    let root = xy_canvas(path)?;
    let (t0, t1) = bounds(tm.iter().map(|p| p.0));
    let top = tm
        .iter()
        .map(|p| p.1)
        .filter(|m| m.is_finite())
        .fold(1.0, f64::max);
    let mut chart = xy_chart(
        &root,
        path,
        title,
        ("t (s)", "Lacey index M (-)"),
        (t0, t1),
        (0.0, 1.05 * top + 0.05),
    )?;
    chart
        .draw_series(LineSeries::new(tm.iter().copied(), BLUE.stroke_width(2)))
        .map_err(|e| err(path, e))?
        .label("M")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(tm.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))
        .map_err(|e| err(path, e))?;
    let grey = RGBColor(120, 120, 120);
    chart
        .draw_series(DashedLineSeries::new(
            [(t0, 1.0), (t1, 1.0)],
            8,
            6,
            grey.stroke_width(2),
        ))
        .map_err(|e| err(path, e))?
        .label("random mixture (M = 1)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], grey.stroke_width(2)));
    legend(&mut chart, path)?;
    root.present().map_err(|e| err(path, e))
}

/// Labelled points on a logarithmic x axis (each label one legend entry), the `front`
/// joined by a line, and a dashed line at y = 1 (the tolerance). The axis is drawn in
/// log10 of x, labelled in x itself, so that a range inside one decade gets labels.
/// `x` to three significant figures (a log axis' tick: 15.8, 251, 0.631).
fn three_figures(x: f64) -> String {
    let decimals = if x.abs() >= 100.0 {
        0
    } else if x.abs() >= 10.0 {
        1
    } else if x.abs() >= 1.0 {
        2
    } else {
        3
    };
    format!("{x:.decimals$}")
}

pub fn scatter(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(String, Vec<(f64, f64)>)],
    front: &[(f64, f64)],
) -> Result<(), CliError> {
    font();
    // The chart on the left 900 pixels, the legend beside it: inside the chart it
    // would hide points wherever they fall.
    let canvas = BitMapBackend::new(path, (1400, 500)).into_drawing_area();
    canvas.fill(&WHITE).map_err(|e| err(path, e))?;
    let (root, side) = canvas.split_horizontally(900);
    let log = |(x, y): (f64, f64)| (x.log10(), y);
    let lx = points
        .iter()
        .flat_map(|p| p.1.iter().map(|q| q.0))
        .filter(|x| x.is_finite() && *x > 0.0)
        .map(f64::log10);
    let (x0, x1) = bounds(lx);
    let ys = points.iter().flat_map(|p| p.1.iter().map(|q| q.1));
    let (_, y1) = bounds(ys.chain([0.0, 1.2]));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, 0.0..y1)
        .map_err(|e| err(path, e))?;
    let in_x = |v: &f64| three_figures(10f64.powf(*v));
    chart
        .configure_mesh()
        .x_labels(8)
        .x_label_formatter(&in_x)
        .y_max_light_lines(1)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    let dashes = (0..40).map(|k| {
        let f = |i: f64| x0 + (x1 - x0) * i / 40.0;
        PathElement::new([(f(k as f64), 1.0), (f(k as f64 + 0.5), 1.0)], BLACK)
    });
    chart.draw_series(dashes).map_err(|e| err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            front.iter().copied().map(log),
            BLACK.mix(0.5),
        ))
        .map_err(|e| err(path, e))?;
    for (k, (name, xy)) in points.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        chart
            .draw_series(xy.iter().map(|&p| Circle::new(log(p), 6, c.filled())))
            .map_err(|e| err(path, e))?;
        let y = 50 + 22 * k as i32;
        side.draw(&Circle::new((14, y), 5, c.filled()))
            .map_err(|e| err(path, e))?;
        side.draw(&Text::new(name.as_str(), (26, y - 8), ("sans-serif", 14)))
            .map_err(|e| err(path, e))?;
    }
    canvas.present().map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::three_figures;

    #[test]
    fn log_ticks_read_to_three_figures() {
        assert_eq!(three_figures(15.848_93), "15.8");
        assert_eq!(three_figures(251.188_6), "251");
        assert_eq!(three_figures(6.309_57), "6.31");
        assert_eq!(three_figures(0.630_957), "0.631");
        assert_eq!(three_figures(10.0), "10.0");
    }
}
