//! Line charts of study results, written as SVG and PNG (plotters; text set in the DejaVu
//! Sans that the `dejavu` crate embeds, so a fresh machine needs no system fonts).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

/// A figure could not be drawn or written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The output folder could not be created.
    #[error("cannot create {path}: {source}")]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The plotting backend failed (file not writable, font missing, ...).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// One named line of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
}

/// One chart. X values are whole numbers (object counts, horizons) and labelled so.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// Panels side by side, saved under one file stem.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem (`fig3_random_ratio` → `.svg` and `.png`).
    pub stem: String,
    /// The charts, left to right.
    pub panels: Vec<Panel>,
}

const PANEL_WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Writes `figure` as `DIR/<stem>.svg` and `DIR/<stem>.png`; returns both paths.
pub fn write_figure(dir: &Path, figure: &Figure) -> Result<Vec<PathBuf>, PlotError> {
    crate::picture::register_fonts();
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Folder {
        path: dir.to_path_buf(),
        source,
    })?;
    let size = (PANEL_WIDTH * figure.panels.len().max(1) as u32, HEIGHT);
    let svg = dir.join(format!("{}.svg", figure.stem));
    let png = dir.join(format!("{}.png", figure.stem));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: String| PlotError::Draw { path, message: e }
    };
    draw(SVGBackend::new(&svg, size).into_drawing_area(), figure).map_err(fail(&svg))?;
    draw(BitMapBackend::new(&png, size).into_drawing_area(), figure).map_err(fail(&png))?;
    Ok(vec![svg, png])
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, figure.panels.len().max(1)));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        draw_panel(area, panel).map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

fn range(values: impl Iterator<Item = f64> + Clone, pad_zero: bool) -> (f64, f64) {
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let lo = if pad_zero { lo.min(0.0) } else { lo };
    let span = (hi - lo).max(1e-9);
    (lo, hi + span * 0.08)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let points = || panel.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(points().map(|p| p.0), false);
    let (y0, y1) = range(points().map(|p| p.1), true);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        // One label per whole number (x values are counts), so none repeats when rounded.
        .x_labels(((x1 - x0).floor() as usize + 1).clamp(2, 12))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(panel.y_label.as_str())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (i, series) in panel.series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                series.points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(series.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        chart.draw_series(series.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}
