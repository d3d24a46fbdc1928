//! Synthetic children's handwriting: the only source of HPL's training data.
//!
//! HPL reads phone photos of arrows hand-drawn by 9–12-year-olds. No real data set exists, so
//! this crate draws them: [`render_glyph`] makes single-glyph crops for classifier training and
//! [`render_page`] whole photos (a sheet with rows of arrows, or cards on a table) with exact
//! ground truth for detector training and end-to-end evaluation.
//!
//! The generator is layered so each layer can be tested on its own:
//!
//! * [`strokes`] — a stroke-level model of how children draw each of the six arrows (the
//!   variations of `shared/reference/symbols.md`: wobbly or slanted shafts, overshoot, seven
//!   head styles, loops started anywhere, three corner styles of arc arrows, …);
//! * [`second_hand`] — an independent second stroke model of the same six arrows, written from
//!   `symbols.md` alone, for cross-generator generalisation tests and extra training variety;
//! * [`render`] — anti-aliased rasterisation of strokes with pressure-dependent width, three
//!   pen families (pencil, ballpoint, felt-tip) and exercise-book papers;
//! * [`photo`] — uneven light, shadows, white balance, blur, sensor noise, JPEG artefacts;
//! * [`page`] — scenes on a table seen through a perspective camera, with per-glyph label
//!   layers for exact boxes.
//!
//! Everything is deterministic for a seed (ChaCha8); bulk writers derive item seeds from
//! `(seed, index)` so parallel generation gives identical files.

#![deny(missing_docs)]
// Pixel and channel loops index several buffers at once; ranges read better than zips there.
#![allow(clippy::needless_range_loop)]

pub mod page;
pub mod photo;
pub mod render;
pub mod second_hand;
pub mod strokes;
mod util;

use hpl_core::{GroundTruth, LayoutMode, Symbol};
use image::RgbImage;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Why writing synthetic data failed.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A file or folder could not be written.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
    /// An image could not be encoded.
    #[error("image encoding failed: {0}")]
    Image(#[from] image::ImageError),
    /// Ground truth could not be serialised.
    #[error("ground truth serialisation failed: {0}")]
    Json(#[from] serde_json::Error),
}

/// A photo-like crop of one hand-drawn symbol on paper.
///
/// The glyph (40–260 px, log-uniform) plus a margin of 10–30 % of its size on each side,
/// showing paper texture, ruling and lighting but no other glyph.
pub fn render_glyph(symbol: Symbol, seed: u64) -> RgbImage {
    page::render_glyph(symbol, seed, Hand::First)
}

/// Which stroke generator draws the glyphs of a glyph set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hand {
    /// [`strokes`], the first generator (what [`render_glyph`] draws).
    First,
    /// [`second_hand`], written independently of the first from the same description.
    Second,
    /// Both. In a glyph set ([`write_glyphs`]) item `i` is drawn by the first when `(i / 6)` is
    /// even and by the second otherwise (each symbol gets half of each when the count is a
    /// multiple of 12); a single glyph ([`render_glyph_by`]) by the seed's lowest bit; on a page
    /// ([`render_page_by`]) a coin is tossed per glyph.
    Both,
}

/// How the cards of a photo of cards lie on the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CardSpacing {
    /// Apart, 5–30 mm between neighbours (what [`render_page`] draws).
    #[default]
    Apart,
    /// Crowded: neighbours at most 1.5 mm apart (3 mm between rows), mostly touching or one
    /// lying over the next by up to 6 mm (of a 50 mm card), the one on top casting its shadow on
    /// the one below, as children push cards together on a small table. No glyph is covered.
    /// Sheets are drawn as with `Apart`.
    Crowded,
}

/// [`render_glyph`] with the strokes of `hand` ([`Hand::Both`] picks by the seed's lowest bit).
/// The ink, paper, size and photo effects are drawn the same way for both generators.
pub fn render_glyph_by(hand: Hand, symbol: Symbol, seed: u64) -> RgbImage {
    page::render_glyph(symbol, seed, hand)
}

/// A whole photo (long side 1600 px, 4:3, landscape or portrait at random) with ground truth.
///
/// `mode` `None` picks sheet or cards with equal probability. Boxes are tight boxes of each
/// glyph's ink in the returned image, in program order; `image` of the truth is left empty.
pub fn render_page(seed: u64, mode: Option<LayoutMode>) -> (RgbImage, GroundTruth) {
    render_page_by(Hand::First, seed, mode)
}

/// [`render_page`] with the glyphs drawn by `hand` ([`Hand::Both`]: a coin per glyph). Scenes
/// (table, paper, light, camera) come from the same distributions for both generators, but not
/// the same scene for a seed: the second hand takes its own draws from the page's random stream.
/// The first hand's draws do not depend on the second hand's code, so a first-hand page (what
/// [`render_page`] gives) stays the same for a seed, and data sets made from seeds can be made
/// again.
pub fn render_page_by(hand: Hand, seed: u64, mode: Option<LayoutMode>) -> (RgbImage, GroundTruth) {
    render_page_spaced(hand, seed, mode, CardSpacing::Apart)
}

/// [`render_page_by`] with the cards of a photo of cards laid as `spacing` says. With
/// [`CardSpacing::Apart`] it is [`render_page_by`].
pub fn render_page_spaced(
    hand: Hand,
    seed: u64,
    mode: Option<LayoutMode>,
    spacing: CardSpacing,
) -> (RgbImage, GroundTruth) {
    let portrait = util::mix(seed, 0x0f1e) & 1 == 1;
    let (w, h) = if portrait { (1200, 1600) } else { (1600, 1200) };
    page::render_page_sized(seed, mode, w, h, hand, spacing)
}

/// Same as [`render_page`] with an explicit output size.
pub fn render_page_sized(
    seed: u64,
    mode: Option<LayoutMode>,
    width: u32,
    height: u32,
) -> (RgbImage, GroundTruth) {
    page::render_page_sized(seed, mode, width, height, Hand::First, CardSpacing::Apart)
}

/// A phone's photo of a page: [`render_page_sized`] at 4032 × 3024, the size a phone takes,
/// encoded as a quality-90 JPEG, with its ground truth.
pub fn phone_jpeg(seed: u64, mode: Option<LayoutMode>) -> (Vec<u8>, GroundTruth) {
    let (image, truth) = render_page_sized(seed, mode, 4032, 3024);
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&image)
        .expect("encoding a JPEG into memory does not fail");
    (jpeg, truth)
}

/// Writes `out/<symbol id>/NNNNN.png`: `count` glyph crops spread evenly over the six classes.
///
/// Item `i` is class `i mod 6` with a seed derived from `(seed, i)`, so the output is
/// reproducible and independent of thread scheduling; `hand` picks the stroke generator (see
/// [`Hand::Both`] for how the two take turns). `progress` receives the number done.
pub fn write_glyphs(
    out: &Path,
    count: usize,
    seed: u64,
    hand: Hand,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<(), SynthError> {
    for s in Symbol::ALL {
        std::fs::create_dir_all(out.join(s.id()))?;
    }
    let done = AtomicUsize::new(0);
    (0..count).into_par_iter().try_for_each(|i| {
        let symbol = Symbol::ALL[i % Symbol::ALL.len()];
        let item_hand = match hand {
            Hand::Both if (i / Symbol::ALL.len()) % 2 == 1 => Hand::Second,
            Hand::Both => Hand::First,
            one => one,
        };
        let img = page::render_glyph(symbol, util::mix(seed, i as u64), item_hand);
        img.save_with_format(
            out.join(symbol.id()).join(format!("{i:05}.png")),
            image::ImageFormat::Png,
        )?;
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        Ok::<(), SynthError>(())
    })
}

/// The seed [`render_page`] is given for page `index` of the set that [`write_pages`] writes
/// for `set_seed`: a page can be remade alone, to study or test it.
pub fn page_seed(set_seed: u64, index: usize) -> u64 {
    util::mix(set_seed ^ 0x5eed_9a9e, index as u64)
}

/// The JPEG quality (75–92) [`write_pages`] encodes the page of `page_seed` with.
pub fn page_quality(page_seed: u64) -> u8 {
    75 + (util::mix(page_seed, 77) % 18) as u8
}

/// Writes `out/page_NNNNN.jpg` and `out/page_NNNNN.json` (the [`GroundTruth`]) for `count`
/// pages, JPEG quality 75–92, reproducible for a seed, their glyphs drawn by `hand` and their
/// cards laid as `spacing` says.
pub fn write_pages(
    out: &Path,
    count: usize,
    seed: u64,
    mode: Option<LayoutMode>,
    hand: Hand,
    spacing: CardSpacing,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<(), SynthError> {
    std::fs::create_dir_all(out)?;
    let done = AtomicUsize::new(0);
    (0..count).into_par_iter().try_for_each(|i| {
        let page_seed = page_seed(seed, i);
        let (img, mut truth) = render_page_spaced(hand, page_seed, mode, spacing);
        let name = format!("page_{i:05}.jpg");
        truth.image = name.clone();
        let quality = page_quality(page_seed);
        let file = std::io::BufWriter::new(std::fs::File::create(out.join(&name))?);
        image::codecs::jpeg::JpegEncoder::new_with_quality(file, quality).encode_image(&img)?;
        let json = std::io::BufWriter::new(std::fs::File::create(
            out.join(format!("page_{i:05}.json")),
        )?);
        serde_json::to_writer_pretty(json, &truth)?;
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        Ok::<(), SynthError>(())
    })
}
