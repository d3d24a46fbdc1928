//! Layout: find the sheet, or the cards, from the low-resolution brightness map.
//!
//! The map is the per-block maximum luma computed during preprocessing (8 px blocks at 1600 px):
//! a block maximum ignores ink and thin rulings as long as some paper shows in the block, so a
//! sheet or card appears as a flat bright area. Paper and card edges are *steps* in this map,
//! whereas uneven light is a slow gradient; blocks next to a step of ≥ 16 grey levels are edge
//! blocks, and the 4-connected components of the other blocks are uniform regions. A step of
//! ≥ 16 in one colour channel's block maximum counts too when it persists two blocks further on
//! each side: a pastel card's soft edge on a grey table can step less than 16 in luma per
//! block and more in its strongest channel, while a pale coloured stroke is a dip, not a step
//! (without that condition a pink loop cut its card in two; with one block of persistence an
//! orange felt-tip loop, two blocks wide with its colour bleed, still did). On seeds 6 and 7
//! (400 photos) this took the photos read exactly from 109 to 111 and 103 to 104 (with the
//! mirrored second look of the reader: 112 and 106), symbols missed 166 → 151 and 104 → 99,
//! extra ones 97 → 85 and 71 → 68, sheet-or-cards right 191 → 195 and 194 → 196; without the
//! persistence the exact counts were 109 and 106 with more photos lost to split cards. Each region's
//! holes (loops of thick ink, glyph interiors) are filled, and regions inside them are absorbed
//! unless clearly brighter (a card on a table is a hole of the table, not part of it).
//!
//! * **Cards**: regions of 0.08–20 % of the frame (cards on a far-away table are ~8×6 blocks)
//!   that fill ≥ 75 % of their minimum-area rectangle (imageproc's `min_area_rect`, so rotated
//!   cards count). A card touching an equally bright part of the table (the white checks of a
//!   tablecloth) leaks into it and fills its rectangle badly: such a region (fill < 85 %) is
//!   opened by a square a fifth (then three tenths) of its size wide, which cuts the leaks
//!   off, and judged on its largest remaining piece if that fills ≥ 80 %. The other pieces
//!   that fill ≥ 80 % of their rectangle are candidates too: cards joined by the same pale
//!   stripe of a tablecloth are one region until the opening parts them (seeds 6–11, 1 200
//!   photos: 3 more read exactly, 8 fewer symbols missed, no more extra ones). A card must be
//!   clearly brighter than the frame's median block (the table: +30 levels), or, on a bright
//!   patterned table whose median is paper-like, a clean rectangle (fill ≥ 85 %) at least as
//!   bright as the median − 10. It must hold ink (≥ 15 pixels of strength ≥ 32 in its interior:
//!   blank checks are not cards), but ink on under 30 % of its interior pixels (a coloured check
//!   seen against white ones is "ink" all over). A *clean* candidate — a rectangle (fill ≥ 85 %)
//!   clearly brighter than the table (+30) — is kept whatever its ink evidence, and the card's
//!   own binarisation (`cards`, thresholds from the card's own pixels) decides whether it holds
//!   a glyph: faint pencil on a small card gives less evidence than 15 pixels (seed 6, page 105:
//!   5 of its 9 cards), and a grey card beside brighter ones is "inked" all over, because the
//!   page's paper estimate spreads their level over it (seed 6, page 107: 4 cards in a
//!   shadow). On seeds 6 and 7 (193 card photos) card symbols missed went 111 → 97 and
//!   64 → 56, cards read exactly 49 → 52 and 53 → 56, with as many extra symbols as before
//!   and no change on the 54 patterned-table photos. Candidates must be of similar size, within
//!   ×0.3…×3 of the typical candidate, the median weighted by squared area (a crowd of small
//!   bright patches cannot define it; on the 27 patterned-table photos of seed 4 the plain
//!   median let 60 white checks outvote 5 cards). The card interior is its region eroded by one
//!   block, which keeps the card's edge and shadow out.
//! * **Sheet**: the brightest region covering ≥ 8 % of the frame (and at least as bright as the
//!   median block minus 10 levels; a dark table can be larger than the sheet), holes filled, eroded by one block (paper edge,
//!   shadow). When no such region exists (the sheet fills the frame, or the photo is a close
//!   crop) the whole frame minus a 1-block border is used.
//! * **Auto mode** picks cards when at least one card is found and either no sheet-sized bright
//!   region (≥ 25 % of the frame) exists or the cards hold more ink than the rest of that
//!   "sheet" (white checks or a pale table); otherwise sheet. A Cards request with no card found
//!   is analysed, and reported, as a sheet.

use hpl_core::BBox;
use imageproc::point::Point;

/// A card found on the table.
#[derive(Debug, Clone)]
pub struct Card {
    /// Box of the card interior in working pixels.
    pub bbox: BBox,
    /// Interior mask in blocks (`bw × bh`, 1 = interior).
    pub mask: Vec<u8>,
    /// The card's uniform region in blocks, holes filled, not eroded (`bw × bh`).
    pub region: Vec<u8>,
    /// Mean block-maximum luma of the card's region.
    pub level: f64,
    /// The frame's median block luma (the table).
    pub table: f64,
}

/// What the layout analysis found.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Cards (may be empty).
    pub cards: Vec<Card>,
    /// Sheet interior mask in blocks (always present; the whole frame when nothing better).
    pub sheet: Vec<u8>,
    /// Whether a real sheet-sized bright region was seen, at least as bright as the cards
    /// (minus 30 levels) when there are cards: a dark table is not a sheet.
    pub sheet_found: bool,
    /// Ink evidence inside the card interiors.
    pub card_ink: u64,
    /// Ink evidence inside the sheet mask, outside the cards.
    pub sheet_ink: u64,
}

struct Region {
    area: usize,
    mean: f64,
    filled: Vec<usize>, // block indices of the filled region
}

const EDGE_STEP: i32 = 16;

/// Blocks on each side over which a colour step must persist to be an edge (see the module
/// docs): a felt-tip stroke with its JPEG colour bleed spans two blocks.
const COLOUR_STEP_REACH: usize = 2;

/// Analyses the block brightness map (`luma`) with the block maxima of each colour channel
/// (`rgb`, for colour edges) and each block's ink evidence.
pub fn analyse_layout(
    luma: &[u8],
    rgb: &[Vec<u8>; 3],
    block_ink: &[u16],
    bw: usize,
    bh: usize,
    block: usize,
) -> Layout {
    let n = bw * bh;
    // Edge blocks.
    let mut edge = vec![false; n];
    // A step in one colour channel counts too (a pastel card on a grey table of the same
    // brightness), when it persists [`COLOUR_STEP_REACH`] blocks further on each side: a
    // coloured stroke is a dip in some channels, not a step, and it cut its card in two.
    // `before` and `after`: how many blocks the map has before i and after j in direction d.
    let step = |i: usize, j: usize, d: usize, before: usize, after: usize| -> bool {
        if (luma[j] as i32 - luma[i] as i32).abs() >= EDGE_STEP {
            return true;
        }
        rgb.iter().any(|ch| {
            let v = |k: usize| ch[k] as i32;
            (v(j) - v(i)).abs() >= EDGE_STEP
                && (1..=COLOUR_STEP_REACH.min(after))
                    .all(|k| (v(j + k * d) - v(i)).abs() >= EDGE_STEP)
                && (1..=COLOUR_STEP_REACH.min(before))
                    .all(|k| (v(j) - v(i - k * d)).abs() >= EDGE_STEP)
        })
    };
    for y in 0..bh {
        for x in 0..bw {
            let i = y * bw + x;
            let mut e = false;
            if x + 1 < bw && step(i, i + 1, 1, x, bw - x - 2) {
                e = true;
                edge[y * bw + x + 1] = true;
            }
            if y + 1 < bh && step(i, i + bw, bw, y, bh - y - 2) {
                e = true;
                edge[(y + 1) * bw + x] = true;
            }
            if e {
                edge[y * bw + x] = true;
            }
        }
    }
    // 4-connected uniform regions.
    let mut region_of = vec![u32::MAX; n];
    let mut regions: Vec<Region> = Vec::new();
    let mut stack = Vec::new();
    for start in 0..n {
        if edge[start] || region_of[start] != u32::MAX {
            continue;
        }
        let id = regions.len() as u32;
        let mut cells = Vec::new();
        region_of[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            cells.push(i);
            let (x, y) = (i % bw, i / bw);
            let mut push = |j: usize| {
                if !edge[j] && region_of[j] == u32::MAX {
                    region_of[j] = id;
                    stack.push(j);
                }
            };
            if x > 0 {
                push(i - 1);
            }
            if x + 1 < bw {
                push(i + 1);
            }
            if y > 0 {
                push(i - bw);
            }
            if y + 1 < bh {
                push(i + bw);
            }
        }
        let mean = cells.iter().map(|&i| luma[i] as f64).sum::<f64>() / cells.len() as f64;
        regions.push(Region {
            area: cells.len(),
            mean,
            filled: cells,
        });
    }
    // Fill holes of the larger regions (≥ 0.2 % of the frame).
    let min_fill = (n / 3000).max(4);
    for r in regions.iter_mut() {
        if r.area >= min_fill {
            r.filled = fill_holes(&r.filled, bw, bh);
        }
    }
    let mut sorted = luma.to_vec();
    sorted.sort_unstable();
    let median = sorted[n / 2] as f64;

    // Absorb regions lying inside the filled area of a bigger one.
    let mut order: Vec<usize> = (0..regions.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(regions[i].filled.len()));
    let mut owner = vec![u32::MAX; n];
    let mut alive = vec![true; regions.len()];
    for &ri in &order {
        let r = &regions[ri];
        // A region one of whose own cells lies in a bigger region's filled area is absorbed.
        let own = r
            .filled
            .iter()
            .copied()
            .find(|&i| region_of[i] == ri as u32)
            .unwrap_or(r.filled[0]);
        // Absorbed only into a region at least about as bright: a loop interior on a card
        // joins the card, but a card lying on a (darker) table stays a card.
        let o = owner[own];
        if o != u32::MAX && regions[o as usize].mean >= r.mean - 20.0 {
            alive[ri] = false;
            continue;
        }
        for &i in &r.filled {
            owner[i] = ri as u32;
        }
    }

    let frame = n as f64;
    // Card candidates.
    // (region, area, clean): clean = a well-filled rectangle clearly brighter than the table.
    let mut cands: Vec<(usize, f64, bool)> = Vec::new();
    let mut replacements = Vec::new();
    let mut extras: Vec<(Vec<usize>, f64, f64)> = Vec::new();
    // Clearly brighter than the table, or, on a bright patterned table, a clean rectangle at
    // least about as bright as it.
    let bright_enough =
        |mean: f64, fill: f64| mean >= median + 30.0 || (fill >= 0.85 && mean >= median - 10.0);
    for (ri, r) in regions.iter().enumerate() {
        if !alive[ri] {
            continue;
        }
        let a = r.filled.len() as f64;
        if a < 0.0008 * frame || a > 0.20 * frame || r.mean < median - 10.0 {
            continue;
        }
        let mut fill = rect_fill(&r.filled, bw);
        let mut mean = r.mean;
        let mut repaired = None;
        if fill < 0.85 {
            // A card whose edge touches an equally bright part of the table (the white checks
            // of a tablecloth) leaks into it: an opening as wide as a fifth of the card cuts
            // the leaks off, and the card is judged on what remains.
            for frac in [0.2, 0.3] {
                let rad = (frac * a.sqrt()).ceil() as usize;
                let pieces = open_cells(&r.filled, bw, rad);
                let Some(opened) = pieces.first() else {
                    break;
                };
                let oa = opened.len() as f64;
                if oa < 0.0008 * frame {
                    break;
                }
                let of = rect_fill(opened, bw);
                if of >= 0.8 && of > fill {
                    fill = of;
                    mean = opened.iter().map(|&i| luma[i] as f64).sum::<f64>() / oa;
                    repaired = Some(opened.clone());
                    for piece in &pieces[1..] {
                        let pa = piece.len() as f64;
                        if pa < 0.0008 * frame {
                            break;
                        }
                        let pf = rect_fill(piece, bw);
                        if pf >= 0.8 {
                            let pm = piece.iter().map(|&i| luma[i] as f64).sum::<f64>() / pa;
                            extras.push((piece.clone(), pm, pf));
                        }
                    }
                    break;
                }
            }
        }
        if fill < 0.75 {
            continue;
        }
        if !bright_enough(mean, fill) {
            continue;
        }
        let a = match repaired {
            Some(cells) => {
                let a = cells.len() as f64;
                replacements.push((ri, cells, mean));
                a
            }
            None => a,
        };
        let clean = fill >= 0.85 && mean >= median + 30.0;
        cands.push((ri, a, clean));
    }
    for (ri, cells, mean) in replacements {
        regions[ri].filled = cells;
        regions[ri].mean = mean;
    }
    // Other pieces cut off by the opening: further cards that touched the same bright part.
    // They are card candidates only, not regions the sheet is looked for among.
    let whole_regions = regions.len();
    for (cells, mean, fill) in extras {
        if !bright_enough(mean, fill) {
            continue;
        }
        let a = cells.len() as f64;
        let clean = fill >= 0.85 && mean >= median + 30.0;
        cands.push((regions.len(), a, clean));
        regions.push(Region {
            area: cells.len(),
            mean,
            filled: cells,
        });
        alive.push(true);
    }
    let mut cards = Vec::new();
    let mut card_means = Vec::new();
    let mut card_ink = 0u64;
    // Only inked candidates define the typical card size.
    cands.retain(|&(ri, _, clean)| {
        let mut mask = vec![0u8; n];
        for &i in &regions[ri].filled {
            mask[i] = 1;
        }
        let interior = erode4(&mask, bw, bh);
        let ink = ink_in(&interior, block_ink);
        // A glyph's strokes cover a small share of its card; a patch that is "ink" all over
        // is a coloured check of the tablecloth, seen against the white ones, unless it is a
        // clean bright rectangle: a grey card next to brighter ones (whose level the page's
        // paper estimate spreads over it) looks inked all over too.
        let cells = interior.iter().filter(|&&m| m != 0).count() as u64;
        let inked_all_over =
            (ink as f64) >= MAX_CARD_INK_SHARE * (cells * (block * block) as u64) as f64;
        clean || (ink >= MIN_CARD_INK && !inked_all_over)
    });
    if !cands.is_empty() {
        // The typical card: the median candidate area weighted by its square, so that a crowd of
        // small bright patches (checks of a tablecloth with a speck of grain) cannot define it.
        let mut areas: Vec<f64> = cands.iter().map(|c| c.1).collect();
        areas.sort_by(|a, b| a.total_cmp(b));
        let total: f64 = areas.iter().map(|a| a * a).sum();
        let mut acc = 0.0;
        let mut med = areas[areas.len() - 1];
        for &a in &areas {
            acc += a * a;
            if 2.0 * acc >= total {
                med = a;
                break;
            }
        }
        for &(ri, a, clean) in &cands {
            if a < 0.3 * med || a > 3.0 * med {
                continue;
            }
            let mut mask = vec![0u8; n];
            for &i in &regions[ri].filled {
                mask[i] = 1;
            }
            let region = mask.clone();
            let mask = erode4(&mask, bw, bh);
            let Some(bbox) = mask_bbox(&mask, bw, bh, block) else {
                continue;
            };
            let ink = ink_in(&mask, block_ink);
            if ink < MIN_CARD_INK && !clean {
                continue; // a blank patch (a check of the tablecloth, a blank card)
            }
            card_ink += ink;
            cards.push(Card {
                bbox,
                mask,
                region,
                level: regions[ri].mean,
                table: median,
            });
            card_means.push(regions[ri].mean);
        }
    }
    // Sheet.
    let mut best: Option<usize> = None;
    for (ri, r) in regions.iter().enumerate().take(whole_regions) {
        if !alive[ri] || r.mean < median - 10.0 || (r.filled.len() as f64) < 0.08 * frame {
            continue;
        }
        // The brightest large region: a dark table around a sheet can be larger than it.
        if best.is_none_or(|b| regions[b].mean < r.mean) {
            best = Some(ri);
        }
    }
    card_means.sort_by(|a, b| a.total_cmp(b));
    let card_level = card_means.get(card_means.len() / 2).copied().unwrap_or(0.0);
    let sheet_found = best.is_some_and(|b| {
        regions[b].filled.len() as f64 >= 0.25 * frame && regions[b].mean >= card_level - 30.0
    });
    let sheet = match best {
        Some(b) => {
            let mut mask = vec![0u8; n];
            for &i in &regions[b].filled {
                mask[i] = 1;
            }
            erode4(&mask, bw, bh)
        }
        None => {
            let mut mask = vec![0u8; n];
            for y in 1..bh.saturating_sub(1) {
                for x in 1..bw.saturating_sub(1) {
                    mask[y * bw + x] = 1;
                }
            }
            mask
        }
    };
    let mut sheet_ink = 0u64;
    for i in 0..n {
        if sheet[i] != 0 && !cards.iter().any(|c| c.mask[i] != 0) {
            sheet_ink += block_ink[i] as u64;
        }
    }
    Layout {
        cards,
        sheet,
        sheet_found,
        card_ink,
        sheet_ink,
    }
}

/// Evidence pixels a card interior must hold to count as a card with a glyph.
const MIN_CARD_INK: u64 = 15;

/// Largest share of a card interior's pixels that may be ink evidence: children's strokes
/// cover well under a third of a card, and the grid of a squared card (ink evidence too) with
/// them stays under a half.
const MAX_CARD_INK_SHARE: f64 = 0.5;

fn ink_in(mask: &[u8], block_ink: &[u16]) -> u64 {
    mask.iter()
        .zip(block_ink)
        .filter(|(m, _)| **m != 0)
        .map(|(_, &k)| k as u64)
        .sum()
}

fn quad_area(p: &[Point<i32>; 4]) -> f64 {
    let mut s = 0.0;
    for i in 0..4 {
        let a = p[i];
        let b = p[(i + 1) % 4];
        s += a.x as f64 * b.y as f64 - b.x as f64 * a.y as f64;
    }
    s.abs() / 2.0
}

fn perimeter(p: &[Point<i32>; 4]) -> f64 {
    (0..4)
        .map(|i| {
            let a = p[i];
            let b = p[(i + 1) % 4];
            (((a.x - b.x) as f64).powi(2) + ((a.y - b.y) as f64).powi(2)).sqrt()
        })
        .sum()
}

/// The box of a set of cells: its top-left cell and its size.
fn cells_box(cells: &[usize], bw: usize) -> (usize, usize, usize, usize) {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for &i in cells {
        let (x, y) = (i % bw, i / bw);
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    (x0, y0, x1 - x0 + 1, y1 - y0 + 1)
}

/// Fills the holes of a block region: cells of its bbox not reachable from the bbox border
/// through non-region cells.
fn fill_holes(cells: &[usize], bw: usize, _bh: usize) -> Vec<usize> {
    let (x0, y0, w, h) = cells_box(cells, bw);
    let mut m = vec![0u8; w * h]; // 1 region, 2 outside
    for &i in cells {
        m[(i / bw - y0) * w + (i % bw - x0)] = 1;
    }
    let mut stack = Vec::new();
    for x in 0..w {
        stack.push(x);
        stack.push((h - 1) * w + x);
    }
    for y in 0..h {
        stack.push(y * w);
        stack.push(y * w + w - 1);
    }
    while let Some(i) = stack.pop() {
        if m[i] != 0 {
            continue;
        }
        m[i] = 2;
        let (x, y) = (i % w, i / w);
        if x > 0 {
            stack.push(i - 1);
        }
        if x + 1 < w {
            stack.push(i + 1);
        }
        if y > 0 {
            stack.push(i - w);
        }
        if y + 1 < h {
            stack.push(i + w);
        }
    }
    (0..w * h)
        .filter(|&i| m[i] != 2)
        .map(|i| (i / w + y0) * bw + (i % w + x0))
        .collect()
}

/// Share of the minimum-area rectangle (imageproc's `min_area_rect`, so rotated cards count)
/// that the cells fill; the rectangle's area is taken from cell centres, plus half its
/// perimeter and one cell for the cells' own extent.
fn rect_fill(cells: &[usize], bw: usize) -> f64 {
    let pts: Vec<Point<i32>> = cells
        .iter()
        .map(|&i| Point::new((i % bw) as i32, (i / bw) as i32))
        .collect();
    let rect = imageproc::geometry::min_area_rect(&pts);
    let rect_area = quad_area(&rect) + perimeter(&rect) / 2.0 + 1.0;
    cells.len() as f64 / rect_area
}

/// Morphological opening of a set of cells by a `(2·rad+1)²` square, then its components,
/// largest first: parts of the region narrower than the square are cut off.
fn open_cells(cells: &[usize], bw: usize, rad: usize) -> Vec<Vec<usize>> {
    if cells.is_empty() {
        return Vec::new();
    }
    let (x0, y0, w, h) = cells_box(cells, bw);
    let mut m = vec![0u8; w * h];
    for &i in cells {
        m[(i / bw - y0) * w + (i % bw - x0)] = 1;
    }
    crate::preprocess::open_square(&mut m, w, h, rad);
    let labels = crate::components::label(&m, w, h);
    let mut pieces: Vec<Vec<usize>> = vec![Vec::new(); labels.components.len()];
    for i in 0..w * h {
        let l = labels.labels[i];
        if l != 0 {
            pieces[l as usize - 1].push((i / w + y0) * bw + (i % w + x0));
        }
    }
    pieces.sort_by_key(|p| std::cmp::Reverse(p.len()));
    pieces
}

fn erode4(mask: &[u8], bw: usize, bh: usize) -> Vec<u8> {
    let mut out = vec![0u8; bw * bh];
    for y in 1..bh.saturating_sub(1) {
        for x in 1..bw.saturating_sub(1) {
            let i = y * bw + x;
            out[i] = mask[i] & mask[i - 1] & mask[i + 1] & mask[i - bw] & mask[i + bw];
        }
    }
    out
}

fn mask_bbox(mask: &[u8], bw: usize, bh: usize, block: usize) -> Option<BBox> {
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
    (x0 != usize::MAX).then(|| {
        BBox::new(
            (x0 * block) as u32,
            (y0 * block) as u32,
            (x1 * block) as u32,
            (y1 * block) as u32,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opening_cuts_a_leak_off_a_card_region() {
        // A 20×28-cell card with a 6×6 check attached to its right side.
        let bw = 60;
        let mut cells = Vec::new();
        for y in 10..38 {
            for x in 10..30 {
                cells.push(y * bw + x);
            }
        }
        for y in 20..26 {
            for x in 30..36 {
                cells.push(y * bw + x);
            }
        }
        let fill_before = rect_fill(&cells, bw);
        let pieces = open_cells(&cells, bw, 4);
        assert_eq!(pieces.len(), 1);
        let opened = &pieces[0];
        assert_eq!(
            opened.len(),
            20 * 28,
            "the card stays whole, the check goes"
        );
        assert!(opened.iter().all(|&i| i % bw < 30));
        assert!(rect_fill(opened, bw) > fill_before);
        assert!(rect_fill(opened, bw) > 0.9);
    }

    #[test]
    fn two_cards_joined_by_a_pale_stripe_are_both_found() {
        // A stripe of the tablecloth as bright as the cards runs through both: one region,
        // which the opening cuts into the two cards.
        let (bw, bh) = (160, 60);
        let mut luma = vec![100u8; bw * bh];
        let mut ink = vec![0u16; bw * bh];
        for y in 10..38 {
            for x in (10..30).chain(45..65) {
                luma[y * bw + x] = 200;
            }
            ink[y * bw + 20] = 3;
            ink[y * bw + 55] = 3;
        }
        for y in 22..25 {
            for x in 0..bw {
                luma[y * bw + x] = 200;
            }
        }
        let grey = [luma.clone(), luma.clone(), luma.clone()];
        let lay = analyse_layout(&luma, &grey, &ink, bw, bh, 8);
        let mut boxes: Vec<BBox> = lay.cards.iter().map(|c| c.bbox).collect();
        boxes.sort_by_key(|b| b.x0);
        assert_eq!(boxes.len(), 2, "{boxes:?}");
        assert!(boxes[0].x1 <= 30 * 8 && boxes[1].x0 >= 45 * 8, "{boxes:?}");
    }

    /// Two equal squares on a map whose median is `table`, at `level`: the left one holds a
    /// thin stroke, the right one is "inked" everywhere.
    fn two_squares(table: u8, level: u8) -> Layout {
        let (bw, bh) = (80, 40);
        let mut luma = vec![table; bw * bh];
        let mut ink = vec![0u16; bw * bh];
        for y in 10..30 {
            for x in 10..30 {
                luma[y * bw + x] = level;
            }
            for x in 45..65 {
                luma[y * bw + x] = level;
                ink[y * bw + x] = 64;
            }
            ink[y * bw + 20] = 3;
        }
        let grey = [luma.clone(), luma.clone(), luma.clone()];
        analyse_layout(&luma, &grey, &ink, bw, bh, 8)
    }

    #[test]
    fn a_check_that_is_ink_all_over_is_not_a_card() {
        // A bright patterned tablecloth: squares only 25 levels above its median are cards
        // only as clean rectangles, and the one inked all over is a coloured check.
        let lay = two_squares(200, 225);
        assert_eq!(
            lay.cards.len(),
            1,
            "{:?}",
            lay.cards.iter().map(|c| c.bbox).collect::<Vec<_>>()
        );
        assert!(lay.cards[0].bbox.x1 <= 30 * 8);
    }

    #[test]
    fn a_clean_bright_card_inked_all_over_stays_a_card() {
        // Far brighter than a dark table: a grey card beside brighter ones is "inked" all over
        // by the page's paper estimate, and is still a card (its own binarisation decides).
        let lay = two_squares(60, 220);
        assert_eq!(lay.cards.len(), 2);
    }

    /// A map of 60 × 40 blocks of colour `table`, with a 20 × 28-block card of colour `card`
    /// at (10, 6) holding a thin stroke's ink evidence. With `ramp`, the card's edge is soft:
    /// it fades into the table over four steps. `column` paints two block columns of the card.
    fn card_on_table(table: [u8; 3], card: [u8; 3], ramp: bool, column: Option<[u8; 3]>) -> Layout {
        let (bw, bh) = (60, 40);
        let mut rgb = [vec![0u8; bw * bh], vec![0u8; bw * bh], vec![0u8; bw * bh]];
        let mut ink = vec![0u16; bw * bh];
        for y in 0..bh {
            for x in 0..bw {
                let dx = 10usize.saturating_sub(x).max(x.saturating_sub(29));
                let dy = 6usize.saturating_sub(y).max(y.saturating_sub(33));
                let outside = dx.max(dy);
                let t = if outside == 0 {
                    1.0
                } else if ramp {
                    (1.0 - outside as f64 / 4.0).max(0.0)
                } else {
                    0.0
                };
                for c in 0..3 {
                    let v = table[c] as f64 + t * (card[c] as f64 - table[c] as f64);
                    rgb[c][y * bw + x] = match column {
                        Some(col) if outside == 0 && (x == 20 || x == 21) => col[c],
                        _ => v.round() as u8,
                    };
                }
                if outside == 0 && x == 15 && (12..28).contains(&y) {
                    ink[y * bw + x] = 3;
                }
            }
        }
        let luma: Vec<u8> = (0..bw * bh)
            .map(|i| ((rgb[0][i] as u32 + 2 * rgb[1][i] as u32 + rgb[2][i] as u32) / 4) as u8)
            .collect();
        analyse_layout(&luma, &rgb, &ink, bw, bh, 8)
    }

    #[test]
    fn a_pastel_card_with_a_soft_edge_is_found_by_its_colour() {
        // Green card on a grey table: 37 levels brighter, but over a soft edge whose luma
        // steps are 9 levels per block; green steps by 17.
        let lay = card_on_table([180, 180, 180], [185, 250, 185], true, None);
        assert_eq!(lay.cards.len(), 1);
        let b = lay.cards[0].bbox;
        assert!(
            b.x0 >= 10 * 8 && b.x1 <= 30 * 8 && b.y0 >= 6 * 8 && b.y1 <= 34 * 8,
            "{b:?}"
        );
        // The same card and edge in grey have nothing to step on.
        let lay = card_on_table([180, 180, 180], [218, 218, 218], true, None);
        assert!(lay.cards.is_empty());
    }

    #[test]
    fn a_pale_coloured_stroke_does_not_cut_its_card() {
        // A pink stroke two blocks wide across the card: 18 levels down in green and blue,
        // 13.5 in luma.
        let lay = card_on_table([60, 60, 60], [250, 250, 250], false, Some([250, 232, 232]));
        assert_eq!(lay.cards.len(), 1);
        let b = lay.cards[0].bbox;
        assert!(b.x0 <= 12 * 8 && b.x1 >= 28 * 8, "the whole card: {b:?}");
    }
}
