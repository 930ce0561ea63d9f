//! What every picture shares: fonts, a palette, labels, and the error type.

use std::path::PathBuf;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

/// A picture could not be drawn or written.
#[derive(Debug, Error)]
pub enum PictureError {
    /// The backend failed (file not writable, ...).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Registers the embedded DejaVu Sans as `sans-serif` (once).
pub fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        // A font that fails to parse only leaves pictures without text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(230, 25, 75),
    RGBColor(60, 180, 75),
    RGBColor(0, 130, 200),
    RGBColor(245, 130, 48),
    RGBColor(145, 30, 180),
    RGBColor(70, 240, 240),
    RGBColor(240, 50, 230),
    RGBColor(210, 245, 60),
];

/// The colour of object `id`.
pub fn colour_of(id: usize) -> RGBColor {
    PALETTE[id % PALETTE.len()]
}

/// A label on a white box at `at` (pixels).
pub fn draw_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    text: &str,
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let width = 9 * text.len() as i32 + 6;
    area.draw(&Rectangle::new(
        [(at.0, at.1), (at.0 + width, at.1 + 18)],
        WHITE.mix(0.8).filled(),
    ))?;
    area.draw(&Text::new(
        text.to_string(),
        (at.0 + 3, at.1 + 2),
        ("sans-serif", 15).into_font().color(&colour),
    ))
}
