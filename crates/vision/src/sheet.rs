//! Reading a photo of a sheet: the sheet's strength, its rulings divided out, binarised tile by
//! tile, its halos trimmed, what rulings remain cleared, then segmented into glyphs.

use crate::filters::components::label;
use crate::filters::morphology::erode3;
use crate::look::FirstLook;
use crate::page::{Page, found_page};
use crate::plane::Plane;
use crate::preprocess::binarise::{
    FLOORS, HALO_SHARE, THRESHOLD_TILES, binarise_tiled, masked_hist, thresholds_clean_side,
    trim_halos,
};
use crate::preprocess::strength::{Params, strength};
use crate::rulings::{clear_rulings, flatten_rulings, remove_rulings_detected_on};
use crate::segment::{group_mask, on_outline_blocks, segment_sheet};
use hpl_core::LayoutMode;
use image::RgbImage;

/// Share of the sheet's extent a ruling must cover.
const RULING_SHARE: f32 = 0.25;

/// Gap factor of the sheet's stroke grouping (see `segment`).
const GAP_FACTOR: f64 = 0.15;

/// Reads the sheet of a photo: its glyphs in reading order.
pub(crate) fn read_sheet(rgb: &RgbImage, look: FirstLook) -> Page {
    let sheet = &look.layout.sheet;
    let block = look.strength.blocks.block;
    let mut strength = look
        .sheet_strength
        .unwrap_or_else(|| strength(rgb, Params::SHEET).strength);
    let extent = sheet_extent(sheet, block);
    let span = (extent.0 as usize, extent.1 as usize);
    let hist = masked_hist(&strength, sheet, block);
    let total = hist.iter().map(|&c| c as u64).sum::<u64>().max(1);
    // The paper's noise is measured on the clean side of its histogram: the grid of squared
    // paper is a broad upper tail that would double the MAD's estimate and put the seed
    // threshold above faint pencil.
    let (low, seed) = thresholds_clean_side(&hist, total, FLOORS);
    // Rulings are found on a permissive map — every pixel above the ink's `low` threshold,
    // seeded or not — where faint grid lines that binarise in dashes run on, and divided out
    // of the strength as if they were paper before the sheet is binarised (above 3/4 of `low`,
    // noise makes false lines).
    let detect = |strength: &Plane<u8>| {
        let mut detect = strength.map(|&v| u8::from(v > low));
        keep_blocks(&mut detect, sheet, block);
        detect
    };
    let found_on = detect(&strength);
    let flattened = flatten_rulings(&mut strength, &found_on, span, RULING_SHARE);
    let mut ink = binarise_tiled(&strength, sheet, block, THRESHOLD_TILES, (low, seed));
    // Halos are judged mark by mark. This runs before the sheet mask, so the sheet's rulings,
    // joined through its edge to the table's texture, form one network whose cut is the seed
    // threshold: faint rulings below it go, which helps their removal.
    trim_halos(&mut ink, &strength, HALO_SHARE, seed);
    keep_blocks(&mut ink, sheet, block);
    // What the flattening left of rulings found only there (a line that covers too little of
    // the sheet on the first map, a dark remnant where the light changes along a line) is
    // cleared from the binary map: found on the flattened strength above `low`, cleared by
    // cross-run length. When the flattening changed no pixel, that map is the one the
    // flattening found its lines on, so they are the lines to clear, and the search is not
    // run again.
    if flattened.changed {
        remove_rulings_detected_on(&mut ink, &detect(&strength), span, RULING_SHARE);
    } else {
        clear_rulings(&mut ink, &flattened.rulings);
    }
    let labels = label(&ink);
    // Ink within one block of the sheet's outline is its edge or the table (as on cards).
    let hugging = on_outline_blocks(&labels, &erode3(sheet), block);
    let seg = segment_sheet(&labels, look.unit, extent, GAP_FACTOR, &hugging);
    let found = seg
        .glyphs
        .iter()
        .map(|g| (g.bbox, g.bbox, group_mask(&labels, g)))
        .collect();
    found_page(LayoutMode::Sheet, found, &ink, seg.rejected)
}

/// Clears the pixels of `ink` outside the blocks (of `block` px) that `mask` sets.
fn keep_blocks(ink: &mut Plane<u8>, mask: &Plane<u8>, block: usize) {
    for (y, row) in ink.rows_mut().enumerate() {
        for (run, &keep) in row.chunks_mut(block).zip(mask.row(y / block)) {
            if keep == 0 {
                run.fill(0);
            }
        }
    }
}

/// The size in pixels of the box around the sheet's blocks (the whole block map when it holds
/// none).
fn sheet_extent(mask: &Plane<u8>, block: usize) -> (u32, u32) {
    let (bw, bh) = mask.dimensions();
    let (x0, y0, x1, y1) = mask.bounds(|&m| m != 0).unwrap_or((0, 0, bw, bh));
    (((x1 - x0) * block) as u32, ((y1 - y0) * block) as u32)
}
