//! [`Page`] and [`Glyph`]: what the analysis of a photo finds.

use hpl_core::{BBox, LayoutMode};
use image::GrayImage;

/// One glyph found on the page.
#[derive(Debug, Clone)]
pub struct Glyph {
    /// Working-image box, tight around the glyph's ink.
    pub bbox: BBox,
    /// Tight crop of the glyph's ink: 255 = ink, 0 = background.
    pub mask: GrayImage,
    /// Row (or card row) index, from 0.
    pub row: usize,
}

/// The analysis of one photo.
#[derive(Debug, Clone)]
pub struct Page {
    /// Sheet or cards (as detected, or as requested).
    pub mode: LayoutMode,
    /// Glyphs in reading order.
    pub glyphs: Vec<Glyph>,
    /// Binarised working image (255 = ink kept for segmentation), for debugging overlays.
    pub ink: GrayImage,
    /// Boxes of marks dropped as noise or distractors, for the overlay.
    pub rejected: Vec<BBox>,
}
