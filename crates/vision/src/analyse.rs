//! The analysis of a photo: a first look (the strength maps and the layout), then the sheet's
//! or the cards' reading, whichever the layout says.

use crate::cards::read_cards;
use crate::error::VisionError;
use crate::layout::Layout;
use crate::look::FirstLook;
use crate::page::Page;
use crate::photo::Photo;
use crate::sheet::read_sheet;
use hpl_core::LayoutMode;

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
    Ok(match reading(&look.layout, mode) {
        LayoutMode::Cards => read_cards(&photo.rgb, &look),
        LayoutMode::Sheet => read_sheet(&photo.rgb, look),
    })
}

/// How the photo is read for a request of `mode`: a Cards request without any card found is
/// read as a sheet; by itself, cards when some are found and either no sheet-sized bright
/// region exists or the cards hold more ink than the rest of the "sheet" (a white check pattern
/// or a pale table can look like a sheet; its ink is the cards').
fn reading(lay: &Layout, mode: Option<LayoutMode>) -> LayoutMode {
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
