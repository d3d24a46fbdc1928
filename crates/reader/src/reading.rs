//! Reading a photo into a program.
//!
//! There is one way to read a photo, [`Reader::read_bytes`] (or [`Reader::read_file`], which
//! reads the file first): `hpl read`, `hpl run`, `hpl export-aesl`, `hpl collect` and the web
//! app all call it, so they all see the same symbols. Its stages, [`Reader::read_analysed`]
//! and [`Reader::classify_glyph`], are public for profiling and for looking at single glyphs.
//!
//! Boxes are reported in the coordinates of the photo as stored (upright, full resolution),
//! although the work is done on a downscaled copy: a program of a dozen arrows does not need 12
//! megapixels, and decoding at reduced scale is most of the speed-up.

use crate::orientation::{Turn, says_which_way_up, turn_scores, verdict};
use crate::{Model, ReadError};
use hpl_core::{BBox, LayoutMode, Program, Symbol};
use hpl_vision::{LoadOptions, Page, Photo};
use image::{GrayImage, Luma};
use rayon::prelude::*;
use serde::Serialize;

/// One symbol as read from a photo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadSymbol {
    /// The most probable class.
    pub class: Symbol,
    /// Its probability, calibrated (see `Model::temperature`).
    pub confidence: f64,
    /// The classifier's own probability of it, before calibration: what the first look's
    /// "look again" rule compares (see [`Reader::look_again_below`]).
    #[serde(skip)]
    pub classifier_confidence: f64,
    /// Where it is, in the stored photo's upright pixel coordinates.
    #[serde(rename = "box")]
    pub bbox: BBox,
    /// The model is not confident enough: ask the child to redraw this one.
    pub unsure: bool,
    /// Reading-order row (sheet) or card row.
    pub row: usize,
    /// The page's mask of the glyph (255 = ink; in the working copy's pixels), the one the
    /// model read first: what `hpl collect` files as a training glyph.
    #[serde(skip)]
    pub mask: GrayImage,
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
    /// The working copy of the photo (as stored, not turned), for overlays.
    pub photo: Photo,
    /// How far the photo was turned to read it: the marks said it was sideways or upside
    /// down (see [`crate::orientation`]). Boxes are in the photo's pixels as stored all the
    /// same; masks are upright.
    pub turned: Turn,
    /// The cards lay on a patterned table, where some may have gone unfound: whoever took
    /// the photo should check that every card was read.
    pub busy_table: bool,
    /// Cards that were found but gave no arrow (blank, or drawn too faint or too small to
    /// read), in photo coordinates: the program may lack an arrow at each, so whoever took the
    /// photo should check them.
    pub blank_cards: Vec<BBox>,
    /// The cards lay pushed together (edge to edge, or one over the next), where arrows are
    /// often missed or misread: whoever took the photo should lay them apart and take it again.
    pub cards_touch: bool,
    /// Places in the rows of cards where a card lies that was not found (it barely stands out
    /// from the table), in photo coordinates: its arrow is not in the program, so whoever took
    /// the photo should lay the cards on a table they stand out from and take it again.
    pub unfound_cards: Vec<BBox>,
}

/// The mask inverted (ink black) inside a white margin of a fifth of its long side, the way a
/// glyph crop looks: how a glyph folder (`DIR/<id>/*.png`, what `hpl train` reads) holds a
/// glyph found on a page.
pub fn mask_as_crop(mask: &GrayImage) -> GrayImage {
    let margin = (mask.width().max(mask.height()) / 5).max(4);
    let mut out = GrayImage::from_pixel(
        mask.width() + 2 * margin,
        mask.height() + 2 * margin,
        Luma([255]),
    );
    for (x, y, p) in mask.enumerate_pixels() {
        if p[0] > 127 {
            out.put_pixel(x + margin, y + margin, Luma([0]));
        }
    }
    out
}

impl Reading {
    /// The program, best guess for every symbol (unsure ones included).
    pub fn program(&self) -> Program {
        Program::new(self.symbols.iter().map(|s| s.class).collect())
    }

    /// Indices into [`Reading::symbols`] (from 0) of the symbols flagged as unsure. People and
    /// JSON count from 1 (`hpl_app::ReadReport`).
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

/// The classifier's own confidence (before calibration), read from the page's own mask of a
/// glyph, below which the glyph is looked at a second time, through a mask made from a crop
/// of the photo (see [`Reader::classify_glyph`]).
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

/// [`Reader::first_look`]'s default: a large photo is first read with its long side halved
/// while it stays at least this long — a 4032×3024 phone photo at 1008×756, decoded at 1/4.
pub const FIRST_LOOK_MIN_LONG_SIDE: u32 = 1000;

/// A photo decoded and analysed for a first look (see [`Reader::first_look`]).
#[derive(Debug)]
struct Look {
    /// The photo at the first look's working size.
    photo: Photo,
    /// Its analysis (or why there is none).
    page: Result<Page, hpl_vision::VisionError>,
    /// The first look is the photo at the default working size (the photo is not large
    /// enough to be read smaller): its reading is final.
    is_default_size: bool,
}

/// Decodes `bytes` and analyses the page for a first look: with the options' working size
/// limited by `first_look` (see [`Reader::first_look`]). Decoding errors are final; an
/// analysis error is kept in the [`Look`] (the default size may still read the photo).
fn look(
    bytes: &[u8],
    options: &LoadOptions,
    first_look: Option<u32>,
    mode: Option<LayoutMode>,
) -> Result<Look, ReadError> {
    let quick = LoadOptions {
        min_long_side: first_look.map_or(options.min_long_side, |m| m.min(options.min_long_side)),
        ..options.clone()
    };
    let photo = hpl_vision::load_photo(bytes, &quick)?;
    let long = photo.original_width.max(photo.original_height);
    // The working size fixes the decoding scale and the resampling, so the same size means the
    // same working copy as a default load would give.
    let is_default_size = hpl_vision::working_long_side_for(long, &quick)
        == hpl_vision::working_long_side_for(long, options);
    let page = hpl_vision::analyse(&photo, mode);
    Ok(Look {
        photo,
        page,
        is_default_size,
    })
}

/// Reads photos with one model.
#[derive(Debug, Clone)]
pub struct Reader {
    /// The glyph classifier.
    pub model: Model,
    /// Decoding limits and working resolution.
    pub load_options: LoadOptions,
    /// A large photo is first read smaller: halved while its long side stays at least this
    /// long (as [`LoadOptions::min_long_side`]). When that reading is sure enough of every
    /// symbol (see [`Reader::look_again_below`]) it is the answer, cards that gave no arrow
    /// and all; otherwise (a symbol in doubt, no arrows found, the page not analysed) the photo
    /// is read again at the default working size. `None` reads every photo once, at the
    /// default size.
    ///
    /// Why: a phone photo decoded at 1/4 is read in a fraction of the time it takes at the
    /// default size, but alone that size reads fewer programs exactly; the classifier's doubt
    /// is a good sign of when to look again.
    pub first_look: Option<u32>,
    /// The first look is read again when the classifier's own probability of a symbol (before
    /// calibration) is below this. It is the rule the first look was measured with, kept apart
    /// from the model's unsure threshold so that moving that threshold changes what is flagged,
    /// not how long a photo takes.
    pub look_again_below: f64,
    /// A reading in doubt is checked for a photo taken sideways or upside down, and read
    /// turned when the marks say so (see [`crate::orientation`]).
    pub check_orientation: bool,
}

/// A reading is checked for its way up when its mean log-confidence per symbol (see
/// [`mean_log_confidence`]) is below this, about 0.86 on average: turned, most of a page's
/// symbols read badly, while an upright page in doubt of one or two symbols among many stays
/// above it.
const ORIENTATION_CHECK_BELOW: f64 = -0.15;

/// A sideways photo read both ways round whose surer reading is surer by less than this (in
/// mean log-confidence per symbol) is refused: nothing tells which way it is meant.
const SIDEWAYS_READ_TIE: f64 = 0.05;

/// The mean over a reading's symbols of the log of the classifier's confidence: how sure the
/// reading is as a whole.
fn mean_log_confidence(reading: &Reading) -> f64 {
    let n = reading.symbols.len().max(1) as f64;
    reading
        .symbols
        .iter()
        .map(|s| s.classifier_confidence.max(1e-6).ln())
        .sum::<f64>()
        / n
}

/// [`Reader::look_again_below`]'s default.
pub const LOOK_AGAIN_BELOW: f64 = 0.6;

impl Reader {
    /// A reader with default decoding limits.
    pub fn new(model: Model) -> Reader {
        Reader {
            model,
            load_options: LoadOptions::default(),
            first_look: Some(FIRST_LOOK_MIN_LONG_SIDE),
            look_again_below: LOOK_AGAIN_BELOW,
            check_orientation: true,
        }
    }

    /// Reads a photo file (see [`Reader::read_bytes`]).
    pub fn read_file(
        &self,
        path: &std::path::Path,
        mode: Option<LayoutMode>,
    ) -> Result<Reading, ReadError> {
        let bytes = hpl_vision::read_photo_bytes(path, &self.load_options)?;
        self.read_bytes(&bytes, mode)
    }

    /// Reads photo bytes (any supported format): a large photo first smaller, then at the
    /// default size if that first look was unsure (see [`Reader::first_look`]). This is the
    /// one reading path (see the module docs).
    pub fn read_bytes(&self, bytes: &[u8], mode: Option<LayoutMode>) -> Result<Reading, ReadError> {
        let first = look(bytes, &self.load_options, self.first_look, mode);
        self.read_after_look(bytes, first, mode)
    }

    /// Reads the photo `bytes` from its first look (made by [`look`] with this reader's
    /// options): the look's reading when it is final or sure of every symbol, otherwise the
    /// reading at the default working size.
    fn read_after_look(
        &self,
        bytes: &[u8],
        first: Result<Look, ReadError>,
        mode: Option<LayoutMode>,
    ) -> Result<Reading, ReadError> {
        let first = first?;
        if first.is_default_size {
            let reading = self.read_analysed(first.photo, first.page?)?;
            return self.upright(reading, mode);
        }
        if let Ok(page) = first.page {
            match self.read_analysed(first.photo, page) {
                Ok(reading)
                    if reading
                        .symbols
                        .iter()
                        .all(|s| s.classifier_confidence >= self.look_again_below) =>
                {
                    return self.upright(reading, mode);
                }
                // In doubt, no arrows: looked at again below. Anything else is final.
                Ok(_) | Err(ReadError::NoArrows(_)) => {}
                Err(e) => return Err(e),
            }
        }
        let photo = hpl_vision::load_photo(bytes, &self.load_options)?;
        let page = hpl_vision::analyse(&photo, mode)?;
        let reading = self.read_analysed(photo, page)?;
        self.upright(reading, mode)
    }

    /// `reading`, or the photo read turned when its marks say it is sideways or upside down;
    /// an error when it is sideways and they do not say which way (see
    /// [`crate::orientation`]). Only a reading in doubt is questioned (see
    /// [`ORIENTATION_CHECK_BELOW`]).
    fn upright(&self, reading: Reading, mode: Option<LayoutMode>) -> Result<Reading, ReadError> {
        let as_it_is = mean_log_confidence(&reading);
        if !self.check_orientation || as_it_is >= ORIENTATION_CHECK_BELOW {
            return Ok(reading);
        }
        let scores = turn_scores(&self.model, reading.symbols.iter().map(|s| &s.mask));
        let Some(turn) = verdict(&scores) else {
            return Ok(reading);
        };
        // The turned photo is read afresh (its rows are not these rows); sideways, it is read
        // both ways round, and the surer reading tells which way.
        let candidates: &[Turn] = if turn == Turn::Half {
            &[Turn::Half]
        } else {
            &[turn, turn.opposite()]
        };
        let mut readings: Vec<(Turn, Reading, f64)> = candidates
            .par_iter()
            .filter_map(|&t| {
                let again = self.read_turned(&reading.photo, t, mode)?;
                let sure = mean_log_confidence(&again);
                Some((t, again, sure))
            })
            .collect();
        readings.sort_by(|a, b| b.2.total_cmp(&a.2));
        let mut readings = readings.into_iter();
        let Some((turn, again, sure)) = readings.next() else {
            return Ok(reading);
        };
        // Turned, the page reads no surer than as it is, or reads as the same program (a
        // single ↻ reads as ↻ every way up): it stands as it is.
        if sure <= as_it_is || again.program() == reading.program() {
            return Ok(reading);
        }
        // Upside down, a page of ↑, ↓, ↻ and ↺ is a program both ways up: only its confidences
        // would turn it, and the photo's own way up is the likelier.
        if !says_which_way_up(turn, &again.program()) {
            return Ok(reading);
        }
        // Both ways round read surer than as it is, about as sure as each other, and as
        // different programs: nothing tells which is meant. (The same program both ways, a
        // single ↻ say, is the program whichever way the photo is.)
        if let Some((_, other, other_sure)) = readings.next()
            && other_sure > as_it_is
            && sure - other_sure < SIDEWAYS_READ_TIE
            && other.program() != again.program()
        {
            return Err(ReadError::Sideways);
        }
        let (w, h) = (reading.photo.original_width, reading.photo.original_height);
        let symbols = again
            .symbols
            .into_iter()
            .map(|s| ReadSymbol {
                bbox: turn.unturn_box(s.bbox, w, h),
                ..s
            })
            .collect();
        let rejected = again
            .rejected
            .iter()
            .map(|b| turn.unturn_box(*b, w, h))
            .collect();
        let unturn = |boxes: &[BBox]| boxes.iter().map(|b| turn.unturn_box(*b, w, h)).collect();
        let blank_cards = unturn(&again.blank_cards);
        let unfound_cards = unturn(&again.unfound_cards);
        Ok(Reading {
            mode: again.mode,
            symbols,
            rejected,
            photo: reading.photo,
            turned: turn,
            busy_table: again.busy_table,
            blank_cards,
            cards_touch: again.cards_touch,
            unfound_cards,
        })
    }

    /// The photo read turned by `turn` (`None` when that finds no arrows or fails).
    fn read_turned(&self, photo: &Photo, turn: Turn, mode: Option<LayoutMode>) -> Option<Reading> {
        let quarter = turn != Turn::Half;
        let turned = Photo {
            rgb: turn.apply(&photo.rgb),
            scale: photo.scale,
            original_width: if quarter {
                photo.original_height
            } else {
                photo.original_width
            },
            original_height: if quarter {
                photo.original_width
            } else {
                photo.original_height
            },
        };
        let page = hpl_vision::analyse(&turned, mode).ok()?;
        self.read_analysed(turned, page).ok()
    }

    /// Classifies one glyph found on the photo.
    ///
    /// The glyph is read first through the page's own mask of it (`glyph.mask`: the page was
    /// binarised as a whole or card by card, with rulings divided out, card edges and the table
    /// cut away, and strokes grouped). When the model is less than `SECOND_LOOK_BELOW` sure of
    /// it, the glyph is masked again from a colour crop of the photo around it, as training
    /// glyphs are, and the two predictions are averaged.
    ///
    /// Why both, and in this order: the crop's mask knows nothing of the page, so it can keep
    /// grid lines or a card's edge, or lose a faint loop to its filled head, where the page's
    /// mask is cleaner; the crop's sometimes keeps a faint stroke the page lost.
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
        // The classifier's own confidence decides: the rule was chosen before calibration.
        if first.classifier_confidence() >= SECOND_LOOK_BELOW {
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

    /// Classifies the glyphs of an analysed photo (`hpl_vision::analyse`), the last stage of
    /// [`Reader::read_bytes`].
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
        let rejected = page.rejected.iter().map(to_photo).collect();
        let blank_cards = page.blank_cards.iter().map(to_photo).collect();
        let unfound_cards = page.unfound_cards.iter().map(to_photo).collect();
        let symbols = page
            .glyphs
            .into_iter()
            .zip(predictions)
            .map(|(glyph, p)| ReadSymbol {
                class: p.class,
                confidence: p.confidence,
                classifier_confidence: p.classifier_confidence(),
                bbox: to_photo(&glyph.bbox),
                unsure: p.unsure,
                row: glyph.row,
                mask: glyph.mask,
            })
            .collect();
        let reading = Reading {
            mode: page.mode,
            symbols,
            rejected,
            photo,
            turned: Turn::None,
            busy_table: page.busy_table,
            blank_cards,
            cards_touch: page.cards_touch,
            unfound_cards,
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
                (p.class == Symbol::Up && p.classifier_confidence() >= SECOND_LOOK_BELOW)
                    .then_some((m, p))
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
        assert!(
            first.classifier_confidence() < SECOND_LOOK_BELOW,
            "{first:?}"
        );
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
