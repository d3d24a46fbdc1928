//! The analysis of a photo: the steps a sheet and a card photo share (the strength maps and the
//! layout), the choice between the two readings, and the page they both end with.

use crate::cards::read_cards;
use crate::error::VisionError;
use crate::layout::{Layout, analyse_layout};
use crate::order::reading_order;
use crate::page::{Glyph, Page};
use crate::photo::Photo;
use crate::plane::Plane;
use crate::preprocess::strength::{Params, Strength, photo_and_sheet_strength, strength};
use crate::sheet::read_sheet;
use hpl_core::{BBox, LayoutMode};
use image::GrayImage;

/// Analyses a photo. `mode` `None` detects sheet vs cards by itself. A page without arrows is
/// `Ok` with no glyphs.
///
/// When the layout chosen by itself gives no glyph at all, the photo is read the other way
/// before saying so: a sheet half in a shadow can look like a card (its lit part) on the table,
/// and the "card" then holds no glyph. The other reading is kept if it finds anything.
pub fn analyse(photo: &Photo, mode: Option<LayoutMode>) -> Result<Page, VisionError> {
    let page = analyse_as(photo, mode)?;
    if mode.is_some() || !page.glyphs.is_empty() {
        return Ok(page);
    }
    let other = match page.mode {
        LayoutMode::Cards => LayoutMode::Sheet,
        LayoutMode::Sheet => LayoutMode::Cards,
    };
    let retry = analyse_as(photo, Some(other))?;
    Ok(if retry.glyphs.is_empty() { page } else { retry })
}

/// [`analyse`] without the second try.
fn analyse_as(photo: &Photo, mode: Option<LayoutMode>) -> Result<Page, VisionError> {
    let look = FirstLook::of(photo, mode)?;
    Ok(match look.reading(mode) {
        LayoutMode::Cards => read_cards(&photo.rgb, &look),
        LayoutMode::Sheet => read_sheet(&photo.rgb, look),
    })
}

/// What a photo's analysis starts with, whichever way it is then read.
pub(crate) struct FirstLook {
    /// The ink strength against the paper estimate of [`Params::PHOTO`], and the block maps.
    pub strength: Strength,
    /// The strength against the sheet's paper estimate ([`Params::SHEET`]), unless cards were
    /// asked for. It is worked out with the first map, in the same pass over the pixels, rather
    /// than after the layout.
    pub sheet_strength: Option<Plane<u8>>,
    /// The sheet and the cards found on the block maps.
    pub layout: Layout,
    /// The photo's long side / 1600: sizes in pixels scale with it.
    pub unit: f64,
}

impl FirstLook {
    fn of(photo: &Photo, mode: Option<LayoutMode>) -> Result<FirstLook, VisionError> {
        let rgb = &photo.rgb;
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        if w == 0 || h == 0 {
            return Err(VisionError::Decode("the picture has no pixels".to_string()));
        }
        let (strength, sheet_strength) = if mode == Some(LayoutMode::Cards) {
            (strength(rgb, Params::PHOTO), None)
        } else {
            let (photo, sheet) = photo_and_sheet_strength(rgb);
            (photo, Some(sheet))
        };
        let layout = analyse_layout(&strength.blocks);
        Ok(FirstLook {
            strength,
            sheet_strength,
            layout,
            unit: w.max(h) as f64 / 1600.0,
        })
    }

    /// How the photo is read for a request of `mode`: a Cards request without any card found
    /// is read as a sheet; by itself, cards when some are found and either no sheet-sized
    /// bright region exists or the cards hold more ink than the rest of the "sheet" (a white
    /// check pattern or a pale table can look like a sheet; its ink is the cards').
    fn reading(&self, mode: Option<LayoutMode>) -> LayoutMode {
        let lay = &self.layout;
        let cards = match mode {
            Some(LayoutMode::Cards) => !lay.cards.is_empty(),
            Some(LayoutMode::Sheet) => false,
            None => !lay.cards.is_empty() && (!lay.sheet_found || lay.card_ink > lay.sheet_ink),
        };
        if cards {
            LayoutMode::Cards
        } else {
            LayoutMode::Sheet
        }
    }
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
    }
}
