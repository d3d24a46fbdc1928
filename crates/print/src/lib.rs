//! Printing for HPL: everything that goes onto paper (map pages, the calibration strip, task
//! cards, class sheets) is drawn and written here, with one font and one writer per format.
//!
//! - [`Drawing`]: a page as vector items in cm (fills, hatches, strokes, text as the font's
//!   outlines, other drawings placed and clipped), written by [`pdf::write`] as vector PDF pages
//!   at true scale and rasterised by [`raster::render`] for PNG files and tests: one
//!   description, two outputs that show the same.
//! - [`Tiling`]: a picture larger than the paper cut into overlapping tiles of a [`Paper`],
//!   with cut lines that never cross a place name, cut marks, and an assembly sheet.
//! - [`cards`]: blank arrow cards, the program sheet, the rule card, two A5 cards on A4.
//! - [`Canvas`]: an image (grey or RGB) drawn in real units at a given resolution: lines,
//!   rings, discs, filled shapes, text and crop marks, for pictures that are pixels from the
//!   start (previews, overlays, the calibration strip).
//! - [`font()`]: the one embedded font (DejaVu Sans Mono, with the program's arrows).
//! - [`png::encode`]: PNG bytes carrying their dpi (`pHYs`), so that printing at 100 % gives true
//!   centimetres.

#![deny(missing_docs)]

pub mod canvas;
pub mod cards;
pub mod drawing;
mod font;
pub mod pdf;
pub mod png;
pub mod raster;
pub mod tiling;

pub use canvas::{Canvas, Rect};
pub use drawing::Drawing;
pub use font::font;
pub use tiling::{Layout, PAGE_MARGIN_CM, Paper, Tile, TileWords, Tiling};

/// Largest image side drawn, px.
pub const MAX_SIDE_PX: u32 = 40_000;

/// Why a print could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PrintError {
    /// The image would be too large.
    #[error("the image would be {w} × {h} px, more than {MAX_SIDE_PX} px on a side")]
    TooLarge {
        /// Width, px.
        w: f64,
        /// Height, px.
        h: f64,
    },
    /// The resolution is not a positive number.
    #[error("the resolution must be a positive number, not {0}")]
    BadResolution(f64),
    /// A size is not a positive number.
    #[error("a size must be a positive number of cm, not {0}")]
    BadSize(f64),
    /// Text does not fit in its box.
    #[error(
        "the text does not fit in a box of {w_cm:.1} × {h_cm:.1} cm at {size_cm:.2} cm: {text:?}"
    )]
    TextDoesNotFit {
        /// The text.
        text: String,
        /// Width of the box, cm.
        w_cm: f64,
        /// Height of the box, cm.
        h_cm: f64,
        /// Size of the text, cm.
        size_cm: f64,
    },
    /// The places to keep whole leave no way to cut the picture into pages.
    #[error(
        "a {width_cm} × {height_cm} cm picture cannot be cut into {paper} pages without cutting \
         a name: print it as a poster"
    )]
    CannotTile {
        /// Width, cm.
        width_cm: f64,
        /// Height, cm.
        height_cm: f64,
        /// The paper.
        paper: &'static str,
    },
    /// PNG encoding failed.
    #[error("cannot encode the PNG: {0}")]
    Encode(#[from] ::png::EncodingError),
}

/// Checks that a picture of `width_cm` × `height_cm` at `px_per_cm` can be drawn: a positive
/// resolution and at most [`MAX_SIDE_PX`] on a side.
///
/// # Errors
/// [`PrintError::BadResolution`] or [`PrintError::TooLarge`].
pub fn check_size(width_cm: f64, height_cm: f64, px_per_cm: f64) -> Result<(), PrintError> {
    if !(px_per_cm.is_finite() && px_per_cm > 0.0) {
        return Err(PrintError::BadResolution(px_per_cm));
    }
    let (w, h) = (width_cm * px_per_cm, height_cm * px_per_cm);
    if w > f64::from(MAX_SIDE_PX) || h > f64::from(MAX_SIDE_PX) {
        return Err(PrintError::TooLarge { w, h });
    }
    Ok(())
}

/// Pixels that print: 8-bit grey ([`image::Luma`]) and 8-bit RGB ([`image::Rgb`]).
pub trait PrintPixel: image::Pixel<Subpixel = u8> + sealed::Sealed {}

impl PrintPixel for image::Luma<u8> {}
impl PrintPixel for image::Rgb<u8> {}

mod sealed {
    pub trait Sealed {}
    impl Sealed for image::Luma<u8> {}
    impl Sealed for image::Rgb<u8> {}
}

/// Whether `P` is grey (one channel) rather than RGB.
fn is_grey<P: PrintPixel>() -> bool {
    P::CHANNEL_COUNT == 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked() {
        assert!(check_size(88.0, 33.0, 300.0 / 2.54).is_ok());
        assert!(matches!(
            check_size(88.0, 33.0, 0.0),
            Err(PrintError::BadResolution(_))
        ));
        assert!(matches!(
            check_size(88.0, 33.0, f64::NAN),
            Err(PrintError::BadResolution(_))
        ));
        // 400 cm at 118 px/cm is 47 244 px.
        assert!(matches!(
            check_size(400.0, 10.0, 300.0 / 2.54),
            Err(PrintError::TooLarge { .. })
        ));
    }
}
