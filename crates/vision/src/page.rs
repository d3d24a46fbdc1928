//! [`Page`] and [`Glyph`]: what the analysis of a photo finds, and how a reading puts them
//! together.

use crate::order::reading_order;
use crate::plane::Plane;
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
    /// Cards read on a patterned table (a checked or striped tablecloth), where cards as
    /// bright as its light parts can go unfound: the glyphs may not be all there are.
    pub busy_table: bool,
    /// Cards found on the table that gave no glyph, in working pixels: a blank card, or one
    /// whose arrow was too faint or too small to read, so the program may lack an arrow there.
    pub blank_cards: Vec<BBox>,
    /// Cards found pushed together (edge to edge, or one lying over the next): a card region
    /// held the seams where cards meet or the arrows of several cards, was much larger than the
    /// others, or the layout saw a bright inked region too large for one card that it did not
    /// read. Cards that touch are often misread or missed, so the reading may be short of
    /// arrows or hold wrong ones.
    pub cards_touch: bool,
    /// Places in the rows of cards, in working pixels, where a card of the others' size lies
    /// that the layout did not find (it barely stands out from the table): its arrow is not in
    /// the reading. Empty on a sheet and on a patterned table.
    pub unfound_cards: Vec<BBox>,
}

/// The page a reading ends with: the glyphs found, each as the box it is ordered by, its own
/// box and its mask, put in reading order; the ink map (non-zero = ink) as a picture; the boxes
/// of the marks rejected.
pub(crate) fn found_page(
    mode: LayoutMode,
    found: Vec<(BBox, BBox, GrayImage)>,
    ink: &Plane<u8>,
    rejected: Vec<BBox>,
) -> Page {
    let boxes: Vec<BBox> = found.iter().map(|f| f.0).collect();
    let mut found: Vec<Option<(BBox, GrayImage)>> = found
        .into_iter()
        .map(|(_, bbox, mask)| Some((bbox, mask)))
        .collect();
    let glyphs = reading_order(&boxes)
        .into_iter()
        .map(|(idx, row)| {
            let (bbox, mask) = found[idx].take().expect("each glyph comes once");
            Glyph { bbox, mask, row }
        })
        .collect();
    Page {
        mode,
        glyphs,
        ink: ink.map(|&v| if v != 0 { 255 } else { 0 }).into_gray(),
        rejected,
        busy_table: false,
        blank_cards: Vec::new(),
        cards_touch: false,
        unfound_cards: Vec::new(),
    }
}
