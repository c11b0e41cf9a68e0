//! PNG plots with plotters' pure-Rust bitmap backend and a vendored DejaVu Sans, so the
//! images need no system library and come out the same on every machine.

use super::CliError;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Only a malformed font file fails here, and the vendored one is fixed.
        register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the vendored DejaVu Sans parses"));
    });
}

fn err(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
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
    font();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (x0, x1) = bounds(xy.iter().map(|p| p.0));
    let (y0, y1) = bounds(xy.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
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
    chart
        .draw_series(LineSeries::new(xy.iter().copied(), &BLUE))
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// Particle centres in the x-y plane of a `width` × `height` bed, coloured by their
/// height at t = 0 (blue low, red high: the mixing), as discs of their radius.
pub fn particles(
    path: &Path,
    title: &str,
    width: f64,
    height: f64,
    xy_r_h0: &[(f64, f64, f64, f64)],
) -> Result<(), CliError> {
    font();
    let px_h = 900u32;
    let px_w = ((px_h as f64 * width / height).round() as u32).max(80) + 80;
    let root = BitMapBackend::new(path, (px_w, px_h + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 14))
        .margin(6)
        .x_label_area_size(25)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..width, 0.0..height)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(|e| err(path, e))?;
    let (h_lo, h_hi) = bounds(xy_r_h0.iter().map(|p| p.3));
    let scale = px_h as f64 / height;
    chart
        .draw_series(xy_r_h0.iter().map(|&(x, y, r, h0)| {
            let f = ((h0 - h_lo) / (h_hi - h_lo)).clamp(0.0, 1.0);
            let colour = RGBColor((255.0 * f) as u8, 40, (255.0 * (1.0 - f)) as u8);
            Circle::new((x, y), ((r * scale).round() as i32).max(1), colour.filled())
        }))
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}
