//! Reading a photo into a program.
//!
//! Boxes are reported in the coordinates of the photo as stored (upright, full resolution),
//! although the work is done on a downscaled copy: a program of a dozen arrows does not need 12
//! megapixels, and decoding at reduced scale is most of the speed-up.

use crate::{Model, ReadError};
use hpl_core::{BBox, LayoutMode, Program, Symbol};
use hpl_vision::{LoadOptions, Page, Photo};
use rayon::prelude::*;
use serde::Serialize;

/// One symbol as read from a photo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadSymbol {
    /// The most probable class.
    pub class: Symbol,
    /// Its probability.
    pub confidence: f64,
    /// Where it is, in the stored photo's upright pixel coordinates.
    #[serde(rename = "box")]
    pub bbox: BBox,
    /// The model is not confident enough: ask the child to redraw this one.
    pub unsure: bool,
    /// Reading-order row (sheet) or card row.
    pub row: usize,
}

/// Everything read from one photo.
#[derive(Debug, Clone)]
pub struct Reading {
    /// Sheet or cards, as detected or as requested.
    pub mode: LayoutMode,
    /// The symbols in program order.
    pub symbols: Vec<ReadSymbol>,
    /// Marks that were ignored (specks, titles, stray lines), in photo coordinates.
    pub rejected: Vec<BBox>,
    /// The working copy of the photo, for overlays.
    pub photo: Photo,
}

impl Reading {
    /// The program, best guess for every symbol (unsure ones included).
    pub fn program(&self) -> Program {
        Program::new(self.symbols.iter().map(|s| s.class).collect())
    }

    /// Positions (0-based) of the symbols flagged as unsure.
    pub fn unsure_positions(&self) -> Vec<usize> {
        self.symbols
            .iter()
            .enumerate()
            .filter(|(_, s)| s.unsure)
            .map(|(i, _)| i)
            .collect()
    }
}

/// Share of a glyph's size added around its box when it is cropped for masking.
const CROP_MARGIN: f64 = 0.2;

/// Confidence, read from the page's own mask of a glyph, below which the glyph is looked at a
/// second time, through a mask made from a crop of the photo (see [`Reader::classify_glyph`]).
/// At 0.9 and at 0.75 the readings of the tuning seeds 6 and 7 were the same as when every
/// glyph gets both looks.
pub const SECOND_LOOK_BELOW: f64 = 0.9;

/// The glyph's mask made the way training masks are: from a colour crop of the photo around it
/// (see `hpl_vision::glyph_mask_in_crop`). `None` when that finds no ink.
fn glyph_mask(rgb: &image::RgbImage, glyph: &hpl_vision::Glyph) -> Option<image::GrayImage> {
    let b = glyph.bbox;
    let margin = (b.width().max(b.height()) as f64 * CROP_MARGIN).ceil() as u32;
    let x0 = b.x0.saturating_sub(margin);
    let y0 = b.y0.saturating_sub(margin);
    let x1 = (b.x1 + margin).min(rgb.width());
    let y1 = (b.y1 + margin).min(rgb.height());
    let crop = image::imageops::crop_imm(rgb, x0, y0, x1 - x0, y1 - y0).to_image();
    let inner = BBox::new(b.x0 - x0, b.y0 - y0, b.x1 - x0, b.y1 - y0);
    hpl_vision::glyph_mask_in_crop(&crop, Some(inner)).ok()
}

/// Reads photos with one model.
#[derive(Debug, Clone)]
pub struct Reader {
    /// The glyph classifier.
    pub model: Model,
    /// Decoding limits and working resolution.
    pub load_options: LoadOptions,
}

impl Reader {
    /// A reader with default decoding limits.
    pub fn new(model: Model) -> Reader {
        Reader {
            model,
            load_options: LoadOptions::default(),
        }
    }

    /// Reads a photo file.
    pub fn read_file(
        &self,
        path: &std::path::Path,
        mode: Option<LayoutMode>,
    ) -> Result<Reading, ReadError> {
        let photo = hpl_vision::load_photo_file(path, &self.load_options)?;
        self.read_photo(photo, mode)
    }

    /// Reads photo bytes (any supported format).
    pub fn read_bytes(&self, bytes: &[u8], mode: Option<LayoutMode>) -> Result<Reading, ReadError> {
        let photo = hpl_vision::load_photo(bytes, &self.load_options)?;
        self.read_photo(photo, mode)
    }

    /// Reads a decoded photo.
    pub fn read_photo(&self, photo: Photo, mode: Option<LayoutMode>) -> Result<Reading, ReadError> {
        let page = hpl_vision::analyse(&photo, mode)?;
        self.read_analysed(photo, page)
    }

    /// Classifies one glyph found on the photo.
    ///
    /// The glyph is read first through the page's own mask of it (`glyph.mask`: the page was
    /// binarised as a whole or card by card, with rulings divided out, card edges and the table
    /// cut away, and strokes grouped). When the model is less than [`SECOND_LOOK_BELOW`] sure of
    /// it, the glyph is masked again from a colour crop of the photo around it, as training
    /// glyphs are, and the two predictions are averaged.
    ///
    /// Why both, and in this order: the crop's mask knows nothing of the page, and on a contact
    /// sheet of the glyphs read wrong on seed 6 most of the mistakes were masks that kept grid
    /// lines or a card's edge, or lost a faint loop to its filled head; the page's mask is cleaner
    /// there, while the crop's sometimes keeps a faint stroke the page lost. Measured on the 400
    /// tuning photos of seeds 6 and 7 (exact programs; symbols named right): crop mask alone
    /// 116 + 120 (96.7 %, 96.6 %); page mask alone 134 + 128 (98.4 %, 97.9 %); both averaged
    /// for every glyph 135 + 134 (98.7 %, 98.4 %), the same as this order.
    pub fn classify_glyph(
        &self,
        rgb: &image::RgbImage,
        glyph: &hpl_vision::Glyph,
    ) -> Result<crate::Prediction, ReadError> {
        let first = match self.model.classify_mask(&glyph.mask) {
            Ok(p) => p,
            // The page's mask could not be described (too little ink): the crop's decides.
            Err(e) => {
                return glyph_mask(rgb, glyph).map_or(Err(e), |m| self.model.classify_mask(&m));
            }
        };
        if first.confidence >= SECOND_LOOK_BELOW {
            return Ok(first);
        }
        let Some(mask) = glyph_mask(rgb, glyph) else {
            return Ok(first);
        };
        match self.model.classify_mask(&mask) {
            Ok(second) => Ok(self.model.mean_prediction(&first, &second)),
            Err(_) => Ok(first),
        }
    }

    /// Classifies the glyphs of an analysed photo (`hpl_vision::analyse`): with the analysis,
    /// [`Reader::read_photo`]. Apart, a photo can be decoded and analysed before the model is
    /// loaded, or while it is.
    pub fn read_analysed(&self, photo: Photo, page: Page) -> Result<Reading, ReadError> {
        let predictions: Vec<_> = page
            .glyphs
            .par_iter()
            .map(|glyph| self.classify_glyph(&photo.rgb, glyph))
            .collect::<Result<_, _>>()?;
        let to_photo = |b: &BBox| {
            let scaled = b.scaled(photo.scale);
            BBox::new(
                scaled.x0.min(photo.original_width),
                scaled.y0.min(photo.original_height),
                scaled.x1.min(photo.original_width),
                scaled.y1.min(photo.original_height),
            )
        };
        let symbols = page
            .glyphs
            .iter()
            .zip(predictions)
            .map(|(glyph, p)| ReadSymbol {
                class: p.class,
                confidence: p.confidence,
                bbox: to_photo(&glyph.bbox),
                unsure: p.unsure,
                row: glyph.row,
            })
            .collect();
        let rejected = page.rejected.iter().map(to_photo).collect();
        let reading = Reading {
            mode: page.mode,
            symbols,
            rejected,
            photo,
        };
        if reading.symbols.is_empty() {
            return Err(ReadError::NoArrows(Box::new(reading)));
        }
        Ok(reading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_vision::Glyph;
    use image::{GrayImage, Luma, RgbImage};

    /// A glyph found on `photo` (its box: the middle two thirds) whose page mask is `mask`.
    fn glyph_on(photo: &RgbImage, mask: GrayImage) -> Glyph {
        let (w, h) = photo.dimensions();
        Glyph {
            bbox: BBox::new(w / 6, h / 6, w * 5 / 6, h * 5 / 6),
            mask,
            row: 0,
        }
    }

    fn mask_of(symbol: Symbol, seed: u64) -> GrayImage {
        hpl_vision::glyph_mask_in_crop(&hpl_synth::render_glyph(symbol, seed), None).unwrap()
    }

    #[test]
    fn a_confident_page_mask_is_not_second_guessed_by_the_crop() {
        // The photo shows ↓ but the page's mask of the glyph is a ↑ the model is sure of: the
        // page's reading stands, untouched by the crop (which would say ↓).
        let reader = Reader::new(Model::shipped().unwrap());
        let (up, first) = (0..40)
            .map(|seed| mask_of(Symbol::Up, seed))
            .find_map(|m| {
                let p = reader.model.classify_mask(&m).unwrap();
                (p.class == Symbol::Up && p.confidence >= SECOND_LOOK_BELOW).then_some((m, p))
            })
            .expect("some synthetic ↑ is read with confidence");
        let photo = hpl_synth::render_glyph(Symbol::Down, 3);
        let crop_says = reader.model.classify_image(&photo).unwrap();
        assert_eq!(crop_says.class, Symbol::Down);
        let p = reader
            .classify_glyph(&photo, &glyph_on(&photo, up))
            .unwrap();
        assert_eq!(p, first);
    }

    #[test]
    fn an_unsure_page_mask_is_averaged_with_the_crop() {
        // A ring with no head is a loop either way round: the model cannot be sure of it, so
        // the photo's crop (a ↻) is looked at too and the two predictions are averaged.
        let reader = Reader::new(Model::shipped().unwrap());
        let ring = GrayImage::from_fn(90, 90, |x, y| {
            let r = ((x as f64 - 45.0).powi(2) + (y as f64 - 45.0).powi(2)).sqrt();
            Luma([if (34.0..40.0).contains(&r) { 255 } else { 0 }])
        });
        let first = reader.model.classify_mask(&ring).unwrap();
        assert!(first.confidence < SECOND_LOOK_BELOW, "{first:?}");
        let photo = hpl_synth::render_glyph(Symbol::RotateRight, 5);
        let glyph = glyph_on(&photo, ring);
        let crop = glyph_mask(&photo, &glyph).expect("the crop has ink");
        let second = reader.model.classify_mask(&crop).unwrap();
        let p = reader.classify_glyph(&photo, &glyph).unwrap();
        for k in 0..p.probabilities.len() {
            let mean = 0.5 * (first.probabilities[k] + second.probabilities[k]);
            assert!((p.probabilities[k] - mean).abs() < 1e-12, "{p:?}");
        }
        assert_eq!(p, reader.model.prediction_from(p.probabilities));
    }
}
