//! Layout: find the sheet, or the cards, from the low-resolution brightness map.
//!
//! The map is the per-block maximum luma computed during preprocessing (8 px blocks at 1600 px):
//! a block maximum ignores ink and thin rulings as long as some paper shows in the block, so a
//! sheet or card appears as a flat bright area. Paper and card edges are *steps* in this map,
//! whereas uneven light is a slow gradient; blocks next to a step of ≥ 16 grey levels are edge
//! blocks, and the 4-connected components of the other blocks are uniform regions. Each region's
//! holes (loops of thick ink, glyph interiors) are filled, and regions inside them are absorbed
//! unless clearly brighter (a card on a table is a hole of the table, not part of it).
//!
//! * **Cards**: regions of 0.08–20 % of the frame (cards on a far-away table are ~8×6 blocks),
//!   holding ink (≥ 15 pixels of strength ≥ 32 in the interior: blank checks of a tablecloth
//!   are not cards, and only inked candidates define the typical card size), clearly brighter than the frame's median block
//!   (the table: +30 levels), filling ≥ 75 % of their minimum-area rectangle (imageproc's
//!   `min_area_rect`, so rotated cards count), and of similar size (within ×0.3…×3 of the median
//!   card candidate). The card interior is its region eroded by one block, which keeps the
//!   card's edge and shadow out.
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

/// Analyses the block brightness map.
pub fn analyse_layout(
    luma: &[u8],
    block_ink: &[u16],
    bw: usize,
    bh: usize,
    block: usize,
) -> Layout {
    let n = bw * bh;
    // Edge blocks.
    let mut edge = vec![false; n];
    for y in 0..bh {
        for x in 0..bw {
            let v = luma[y * bw + x] as i32;
            let mut e = false;
            if x + 1 < bw && (luma[y * bw + x + 1] as i32 - v).abs() >= EDGE_STEP {
                e = true;
                edge[y * bw + x + 1] = true;
            }
            if y + 1 < bh && (luma[(y + 1) * bw + x] as i32 - v).abs() >= EDGE_STEP {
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
    let mut cands: Vec<(usize, f64)> = Vec::new();
    for (ri, r) in regions.iter().enumerate() {
        if !alive[ri] {
            continue;
        }
        let a = r.filled.len() as f64;
        if a < 0.0008 * frame || a > 0.20 * frame || r.mean < median + 30.0 {
            continue;
        }
        let pts: Vec<Point<i32>> = r
            .filled
            .iter()
            .map(|&i| Point::new((i % bw) as i32, (i / bw) as i32))
            .collect();
        let rect = imageproc::geometry::min_area_rect(&pts);
        let rect_area = quad_area(&rect) + perimeter(&rect) / 2.0 + 1.0;
        if a / rect_area < 0.75 {
            continue;
        }
        cands.push((ri, a));
    }
    let mut cards = Vec::new();
    let mut card_means = Vec::new();
    let mut card_ink = 0u64;
    // Only inked candidates define the typical card size.
    cands.retain(|&(ri, _)| {
        let mut mask = vec![0u8; n];
        for &i in &regions[ri].filled {
            mask[i] = 1;
        }
        ink_in(&erode4(&mask, bw, bh), block_ink) >= MIN_CARD_INK
    });
    if !cands.is_empty() {
        let mut areas: Vec<f64> = cands.iter().map(|c| c.1).collect();
        areas.sort_by(|a, b| a.total_cmp(b));
        let med = areas[areas.len() / 2];
        for &(ri, a) in &cands {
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
            if ink < MIN_CARD_INK {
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
    for (ri, r) in regions.iter().enumerate() {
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

/// Fills the holes of a block region: cells of its bbox not reachable from the bbox border
/// through non-region cells.
fn fill_holes(cells: &[usize], bw: usize, _bh: usize) -> Vec<usize> {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for &i in cells {
        let (x, y) = (i % bw, i / bw);
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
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
