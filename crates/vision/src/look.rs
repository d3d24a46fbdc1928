//! The first look at a photo, the steps its sheet and card readings share: the strength maps
//! and the layout found on their block maps.

use crate::error::VisionError;
use crate::layout::{Layout, analyse_layout};
use crate::photo::Photo;
use crate::plane::Plane;
use crate::preprocess::strength::{Params, Strength, photo_and_sheet_strength, strength};
use hpl_core::LayoutMode;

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
    /// The first look at `photo`, for a request of `mode`.
    pub(crate) fn of(photo: &Photo, mode: Option<LayoutMode>) -> Result<FirstLook, VisionError> {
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
        let layout = analyse_layout(&strength.blocks, &strength.strength);
        Ok(FirstLook {
            strength,
            sheet_strength,
            layout,
            unit: w.max(h) as f64 / 1600.0,
        })
    }
}
