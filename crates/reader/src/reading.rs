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

/// The glyph's mask made the way training masks are: from a colour crop of the photo around it
/// (see `hpl_vision::glyph_mask_in_crop`), so that the model sees the same kind of mask it was
/// trained on. `None` when that finds no ink (the segmentation's own mask is used then).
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
        self.read_page(photo, page)
    }

    /// Masks one glyph found on the photo the way training glyphs are masked, and classifies it.
    pub fn classify_glyph(
        &self,
        rgb: &image::RgbImage,
        glyph: &hpl_vision::Glyph,
    ) -> Result<crate::Prediction, ReadError> {
        let mask = glyph_mask(rgb, glyph);
        self.model
            .classify_mask(mask.as_ref().unwrap_or(&glyph.mask))
    }

    fn read_page(&self, photo: Photo, page: Page) -> Result<Reading, ReadError> {
        let predictions: Vec<_> = page
            .glyphs
            .par_iter()
            .map(|glyph| {
                let mask = glyph_mask(&photo.rgb, glyph);
                self.model
                    .classify_mask(mask.as_ref().unwrap_or(&glyph.mask))
            })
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
