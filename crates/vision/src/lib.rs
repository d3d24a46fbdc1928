//! The vision front end of HPL: from a phone photo to ordered glyph masks.
//!
//! Pipeline, one module per operation:
//!
//! 1. [`decode`](load_photo) — format sniffing, header-size check before decoding, DCT-domain
//!    downscaling of JPEGs, EXIF orientation. See the `decode` module.
//! 2. `preprocess` — flat-field (block-max closing for the layout and cards; for a sheet the
//!    lower of that and a median of block quartiles), colour-aware ink strength, hysteresis
//!    binarisation with a global contrast floor (thresholds measured tile by tile on a sheet),
//!    3×3 closing, halos cut mark by mark.
//! 3. `layout` — sheet vs cards from a low-resolution brightness map; sheet or card interiors.
//!    Cards are then redone one by one at pixel resolution (`cards`: card pixels and their
//!    convex hull, per-card thresholds, grid removal, the card's glyph).
//! 4. `rulings` — removal of exercise-book rulings (restricted Hough, cross-runs no thicker
//!    than the line's own median thickness + 2 px, so strokes lying along a ruling survive).
//! 5. `components` + `segment` — connected components, stroke grouping, distractor rejection
//!    (printed title lines and solid smudges included).
//! 6. `order` — reading order by row chaining.
//!
//! Shared building blocks: `extrema` (running maximum and minimum over a window, constant work
//! per pixel) and `rank` (order statistics of bytes by counting), each tested against the naive
//! loop it replaces.
//!
//! Everything runs on the *working image* (long side ≤ 1600 px by default, see
//! [`working_long_side_for`]); all boxes are in its coordinates, and [`Photo::scale`] maps them
//! back to the original photo.

#![deny(missing_docs)]

mod blocks;
mod cards;
mod components;
mod crop_mask;
mod decode;
mod extrema;
mod layout;
mod order;
mod preprocess;
mod rank;
mod rulings;
mod runs;
mod segment;

use hpl_core::{BBox, LayoutMode};
use image::{GrayImage, RgbImage};

pub use crop_mask::{glyph_mask_in_crop, ink_strength};
pub use order::reading_order;

/// Limits and sizes for [`load_photo`].
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Largest accepted picture, in pixels (width × height from the header), checked before
    /// decoding.
    pub max_pixels: u64,
    /// Largest accepted file, in bytes.
    pub max_bytes: u64,
    /// Longest side of the working image: a larger photo is reduced to at most this.
    pub working_long_side: u32,
    /// Shortest long side a large photo is reduced to (capped by `working_long_side`). A photo
    /// is halved as often as it stays at least this long, up to three times, which are the
    /// scales a JPEG decodes at directly (1/2, 1/4, 1/8 in the DCT domain), and then brought
    /// down to `working_long_side` if it is still longer. The default, 1600, reads a 4032×3024
    /// phone photo at 1600×1200 (decoded at 1/2, then resampled). At 1000 the same photo is
    /// read at 1008×756 with no resampling, in 0.6 of the time, but fewer programs come
    /// out exact: see the `decode` module for the measurements.
    pub min_long_side: u32,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            max_pixels: 120_000_000,
            max_bytes: 64 * 1024 * 1024,
            working_long_side: 1600,
            min_long_side: 1600,
        }
    }
}

/// The long side of the working image for a photo whose long side is `long`: `long` halved
/// as often as it stays at least [`LoadOptions::min_long_side`] long (at most three times; never
/// below `working_long_side` when that is the smaller), then at most
/// [`LoadOptions::working_long_side`].
pub fn working_long_side_for(long: u32, options: &LoadOptions) -> u32 {
    long.div_ceil(decode::denominator(long, options))
        .min(options.working_long_side.max(1))
}

/// A decoded photo, upright, at working size.
#[derive(Debug, Clone)]
pub struct Photo {
    /// Upright (EXIF orientation applied) working image, long side as
    /// [`working_long_side_for`] gives it.
    pub rgb: RgbImage,
    /// Original upright pixels per working pixel (≥ 1).
    pub scale: f64,
    /// Width of the upright original.
    pub original_width: u32,
    /// Height of the upright original.
    pub original_height: u32,
}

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

/// Why a photo could not be read or analysed. Messages are meant for a teacher.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    /// Zero bytes.
    #[error("the file is empty")]
    Empty,
    /// The header announces more pixels than allowed.
    #[error("the picture is too large ({width} × {height} pixels; the limit is {limit} pixels)")]
    TooLarge {
        /// Announced width.
        width: u32,
        /// Announced height.
        height: u32,
        /// The limit in pixels.
        limit: u64,
    },
    /// The file has more bytes than allowed.
    #[error("the file is too large ({bytes} bytes; the limit is {limit} bytes)")]
    FileTooLarge {
        /// File size.
        bytes: u64,
        /// The limit in bytes.
        limit: u64,
    },
    /// Not a format we read.
    #[error("unsupported picture format: {0}")]
    UnsupportedFormat(String),
    /// The data is damaged.
    #[error("the picture could not be read: {0}")]
    Decode(String),
    /// The file ends before the picture does (an upload or a copy cut short): reading what is
    /// there would give a program with its end missing, without saying so.
    #[error(
        "the photo file is incomplete: it ends before the picture does, so part of the page is \
         missing; please send the photo again"
    )]
    Incomplete,
    /// No ink at all was found.
    #[error("no drawing was found in the picture")]
    NoInk,
    /// Reading the file failed.
    #[error("the file could not be read: {0}")]
    Io(#[from] std::io::Error),
}

/// Decodes a photo from memory: format guessed from the bytes, size checked from the header
/// before decoding, EXIF orientation applied, downscaled to the working size.
pub fn load_photo(bytes: &[u8], options: &LoadOptions) -> Result<Photo, VisionError> {
    decode::load_photo(bytes, options)
}

/// Makes a [`Photo`] from an already decoded upright image (downscaled like [`load_photo`]).
pub fn photo_from_rgb(rgb: RgbImage, options: &LoadOptions) -> Photo {
    decode::from_rgb(rgb, options)
}

/// Reads a photo file's bytes, undecoded; the file size is checked (against
/// [`LoadOptions::max_bytes`]) before reading.
pub fn read_photo_bytes(
    path: &std::path::Path,
    options: &LoadOptions,
) -> Result<Vec<u8>, VisionError> {
    decode::read_photo_bytes(path, options)
}

/// Reads and decodes a photo file; the file size is checked before reading.
pub fn load_photo_file(
    path: &std::path::Path,
    options: &LoadOptions,
) -> Result<Photo, VisionError> {
    decode::load_photo_file(path, options)
}

/// Analyses a photo. `mode` `None` detects sheet vs cards by itself. A page without arrows is
/// `Ok` with no glyphs.
///
/// When the layout chosen by itself gives no glyph at all, the photo is read the other way
/// before saying so: a sheet half in a shadow can look like a card (its lit part) on the table,
/// and the "card" then holds no glyph (seed 7, page 135: four arrows in plain view were "no
/// arrows found"). The other reading is kept if it finds anything.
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
    let rgb = &photo.rgb;
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    if w == 0 || h == 0 {
        return Err(VisionError::Decode("the picture has no pixels".to_string()));
    }
    let unit = w.max(h) as f64 / 1600.0;
    // The sheet's strength map (a different paper estimate, see `preprocess`) is needed unless
    // the photo turns out to show cards; it is worked out with the first map, in the same pass
    // over the pixels, rather than after the layout.
    let (pre, sheet_map) = if mode == Some(LayoutMode::Cards) {
        (preprocess::strength(rgb, preprocess::Params::PHOTO), None)
    } else {
        let (pre, sheet) = preprocess::photo_and_sheet_strength(rgb);
        (pre, Some(sheet))
    };
    let lay = layout::analyse_layout(
        &pre.block_luma,
        &pre.block_rgb,
        &pre.block_ink,
        pre.bw,
        pre.bh,
        pre.block,
    );
    let cards_mode = match mode {
        Some(LayoutMode::Cards) => !lay.cards.is_empty(),
        Some(LayoutMode::Sheet) => false,
        // Cards when some are found and either no sheet-sized bright region exists or the
        // cards hold more ink than the rest of the "sheet" (a white check pattern or a pale
        // table can look like a sheet; its ink is the cards').
        None => !lay.cards.is_empty() && (!lay.sheet_found || lay.card_ink > lay.sheet_ink),
    };
    // The mode actually used: a Cards request without any card found is read as a sheet.
    let out_mode = if cards_mode {
        LayoutMode::Cards
    } else {
        LayoutMode::Sheet
    };
    let block = pre.block;
    let bw = pre.bw;
    // Cards are binarised one by one (the `cards` module); the sheet as a whole.
    // The sheet's ink threshold `low` also sets the permissive map rulings are found on.
    let mask_with = |ink: &mut [u8], m: &[u8]| {
        for (y, row) in ink.chunks_exact_mut(w).enumerate() {
            let mrow = &m[(y / block) * bw..];
            for (run, &keep) in row.chunks_mut(block).zip(mrow) {
                if keep == 0 {
                    run.fill(0);
                }
            }
        }
    };
    let sheet_ext = mask_extent(&lay.sheet, pre.bw, pre.bh, block);
    let span = (sheet_ext.0 as usize, sheet_ext.1 as usize);
    let mut sheet_low = 0u8;
    let mut sheet_strength = Vec::new();
    let mut flattened = None;
    let mut ink = if cards_mode {
        vec![0u8; w * h]
    } else {
        sheet_strength = sheet_map
            .unwrap_or_else(|| preprocess::strength(rgb, preprocess::Params::SHEET).strength);
        let hist = preprocess::masked_hist(&sheet_strength, w, h, &lay.sheet, block, bw);
        let total = hist.iter().map(|&c| c as u64).sum::<u64>().max(1);
        // The paper's noise is measured on the clean side of its histogram: the grid of
        // squared paper is a broad upper tail that doubled the MAD's estimate and put the seed
        // threshold above faint pencil (seed 6, page 172: 81/133 against 71/114; the pencil
        // there is 80–110). Sheets of seeds 6 and 7 read exactly: 69 → 71 and 57 → 63.
        let (low, sheet_seed) = preprocess::thresholds_clean_side(&hist, total, preprocess::FLOORS);
        sheet_low = low;
        // Rulings are found on a permissive map — every pixel above the ink's `low` threshold,
        // seeded or not — where faint grid lines that binarise in dashes run on, and divided
        // out of the strength as if they were paper (`rulings::flatten_rulings`) before the
        // sheet is binarised. (Above 3/4 of `low`, noise made false lines: 533 sheet symbols
        // found of 882 on the 200 JPEG test photos, against 629 at `low` and 583 with `ink`
        // itself.)
        let mut detect: Vec<u8> = sheet_strength.iter().map(|&v| u8::from(v > low)).collect();
        mask_with(&mut detect, &lay.sheet);
        flattened = Some(rulings::flatten_rulings(
            &mut sheet_strength,
            &detect,
            w,
            h,
            span,
            0.25,
        ));
        let mut ink = preprocess::binarise_tiled(
            &sheet_strength,
            w,
            h,
            &lay.sheet,
            block,
            bw,
            preprocess::THRESHOLD_TILES,
            (low, sheet_seed),
        );
        // Halos are judged mark by mark (see `preprocess::trim_halos`). This runs before the
        // sheet mask, so the sheet's rulings, joined through its edge to the table's texture,
        // form one network whose cut is the seed threshold: faint rulings below it go, which
        // helps their removal (measured on seed 4 with an earlier setting — a 30 % share, tiles
        // allowed down to ⅔ of the global thresholds: 85 of 200 photos exact against 81 when
        // trimmed after masking).
        preprocess::trim_halos(
            &mut ink,
            &sheet_strength,
            w,
            h,
            preprocess::HALO_SHARE,
            sheet_seed,
        );
        ink
    };
    let mut glyphs = Vec::new();
    let mut rejected = Vec::new();
    if cards_mode {
        // Each card is binarised on its own, at pixel resolution (see the `cards` module).
        let mut found = Vec::new();
        for card in &lay.cards {
            let Some(cg) = cards::card_glyph(rgb, &pre.strength, card, block, pre.bw, pre.bh, unit)
            else {
                continue;
            };
            let c = cg.crop;
            let cw = c.width() as usize;
            for y in 0..c.height() as usize {
                for x in 0..cw {
                    if cg.ink[y * cw + x] != 0 {
                        ink[(c.y0 as usize + y) * w + c.x0 as usize + x] = 1;
                    }
                }
            }
            rejected.extend(cg.rejected.iter().copied());
            found.push((card.bbox, cg));
        }
        let boxes: Vec<BBox> = found.iter().map(|f| f.0).collect();
        for (idx, row) in reading_order(&boxes) {
            let cg = &found[idx].1;
            glyphs.push(Glyph {
                bbox: cg.bbox,
                mask: cg.mask.clone(),
                row,
            });
        }
    } else {
        mask_with(&mut ink, &lay.sheet);
        // What the flattening left of rulings found only there (a line covered too little of
        // the sheet on the first map, a dark remnant where the light changes along a line) is
        // cleared from the binary map as before: found on the flattened strength above `low`,
        // cleared by cross-run length. (Measured on 200 photos, seed 7: 122 symbols missed with
        // this pass, 146 without it, most of the difference on ruled paper.) When the
        // flattening changed no pixel, that map is the one the flattening found its lines on,
        // so they are the lines to clear, and the search is not run again.
        match flattened {
            Some(f) if !f.changed => rulings::clear_rulings(&mut ink, w, h, &f.rulings),
            _ => {
                let mut detect: Vec<u8> = sheet_strength
                    .iter()
                    .map(|&v| u8::from(v > sheet_low))
                    .collect();
                mask_with(&mut detect, &lay.sheet);
                rulings::remove_rulings_detected_on(&mut ink, &detect, w, h, span, 0.25);
            }
        }
        let labels = components::label(&ink, w, h);
        // Ink within one block of the sheet's outline is its edge or the table (as on cards).
        let inner_blocks = preprocess::erode3(&lay.sheet, pre.bw, pre.bh);
        let hugging = segment::on_outline_blocks(&labels, &inner_blocks, bw, block);
        let seg = segment::segment_sheet(&labels, unit, sheet_ext, 0.15, &hugging);
        rejected.extend(seg.rejected);
        let boxes: Vec<BBox> = seg.glyphs.iter().map(|g| g.bbox).collect();
        for (idx, row) in reading_order(&boxes) {
            let g = &seg.glyphs[idx];
            glyphs.push(Glyph {
                bbox: g.bbox,
                mask: segment::group_mask(&labels, g),
                row,
            });
        }
    }
    let ink_img = GrayImage::from_raw(
        w as u32,
        h as u32,
        ink.iter().map(|&v| if v != 0 { 255 } else { 0 }).collect(),
    )
    .expect("buffer size matches");
    Ok(Page {
        mode: out_mode,
        glyphs,
        ink: ink_img,
        rejected,
    })
}

fn mask_extent(mask: &[u8], bw: usize, bh: usize, block: usize) -> (u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..bh {
        for x in 0..bw {
            if mask[y * bw + x] != 0 {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x + 1);
                y1 = y1.max(y + 1);
            }
        }
    }
    if x0 == usize::MAX {
        return ((bw * block) as u32, (bh * block) as u32);
    }
    (((x1 - x0) * block) as u32, ((y1 - y0) * block) as u32)
}

/// Extracts the glyph of a single-symbol image (a crop from a photo, or a training crop) with
/// the same preprocessing as photos: strokes merged, specks, rulings and border junk dropped.
/// Returns the tight mask (255 = ink). [`VisionError::NoInk`] when nothing is found.
pub fn glyph_mask_from_image(rgb: &RgbImage) -> Result<GrayImage, VisionError> {
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    if w == 0 || h == 0 {
        return Err(VisionError::NoInk);
    }
    let mut st = preprocess::strength(rgb, preprocess::Params::CROP);
    let ink = preprocess::binarise(&st.strength, w, h, &st.hist);
    match crop_mask(ink, w, h) {
        Err(VisionError::NoInk) => {
            // A crop is known to hold a glyph: retry on a 3×3-smoothed strength map (noise
            // σ / 3, so the noise-relative thresholds drop) with lower contrast floors.
            st.strength = preprocess::box3(&st.strength, w, h);
            st.hist = [0; 256];
            for &v in &st.strength {
                st.hist[v as usize] += 1;
            }
            let ink = preprocess::binarise_with_floors(
                &st.strength,
                w,
                h,
                &st.hist,
                preprocess::RELAXED_FLOORS,
            );
            match crop_mask(ink, w, h) {
                Err(VisionError::NoInk) => {
                    // Last resort for very faint strokes on a noisy crop: the strongest 1 %
                    // of the smoothed strength seeds, the strongest 5 % grows.
                    let mut sorted = st.strength.clone();
                    sorted.sort_unstable();
                    let q = |f: f64| sorted[((sorted.len() - 1) as f64 * f) as usize];
                    let (low, high) = (q(0.95).max(1), q(0.99).max(2));
                    let ink = preprocess::hysteresis(&st.strength, w, h, low, high);
                    crop_mask(ink, w, h)
                }
                r => r,
            }
        }
        r => r,
    }
}

fn crop_mask(mut ink: Vec<u8>, w: usize, h: usize) -> Result<GrayImage, VisionError> {
    // Only lines crossing (nearly) the whole crop are rulings here: a glyph's own shaft may
    // span most of a tight crop.
    rulings::remove_rulings(&mut ink, w, h, w, h, 0.9);
    let labels = components::label(&ink, w, h);
    let long = w.max(h) as f64;
    let speck = (long * long * 0.0004).clamp(3.0, 60.0);
    let mut groups = Vec::new();
    for (k, c) in labels.components.iter().enumerate() {
        if (c.area as f64) < speck {
            continue;
        }
        let b = c.bbox;
        let touches = b.x0 == 0 || b.y0 == 0 || b.x1 as usize == w || b.y1 as usize == h;
        let len = b.width().max(b.height()) as f64;
        let thin = (c.area as f64 / len.max(1.0)) < 0.04 * long + 1.0;
        let spans = b.width() as usize >= w * 9 / 10 || b.height() as usize >= h * 9 / 10;
        if touches && thin && (spans || len < 0.15 * long) {
            continue; // border junk: edge lines, ruling remnants, cut-off neighbours' tips
        }
        groups.push(segment::Group {
            bbox: b,
            area: c.area as u64,
            members: vec![k as u32 + 1],
        });
    }
    let groups = segment::merge_groups(groups, 0.3, None);
    let best = groups
        .into_iter()
        .max_by_key(|g| g.area)
        .ok_or(VisionError::NoInk)?;
    Ok(segment::group_mask(&labels, &best))
}
