//! Layout: find the sheet, or the cards, from the low-resolution block maps.
//!
//! The maps are the per-block maxima computed during preprocessing (8 px blocks at 1600 px): a
//! block maximum ignores ink and thin rulings as long as some paper shows in the block, so a
//! sheet or card appears as a flat bright area. Paper and card edges are *steps* in the luma
//! map, whereas uneven light is a slow gradient; blocks next to a step of ≥ 16 grey levels are
//! edge blocks, and the 4-connected regions of the other blocks are uniform regions. A step of
//! ≥ 16 in one colour channel's block maximum counts too when it persists two blocks further on
//! each side: a pastel card's soft edge on a grey table can step less than 16 in luma per block
//! and more in its strongest channel, while a pale coloured stroke is a dip, not a step (two
//! blocks wide with its colour bleed, an orange felt-tip loop would otherwise cut its card in
//! two). Each region's holes (loops of thick ink, glyph interiors) are filled, and regions
//! inside them are absorbed unless clearly brighter (a card on a table is a hole of the table,
//! not part of it).
//!
//! * **Cards**: regions of 0.08–20 % of the frame (cards on a far-away table are ~8×6 blocks)
//!   that fill ≥ 75 % of their minimum-area rectangle (imageproc's `min_area_rect`, so rotated
//!   cards count). A card touching an equally bright part of the table (the white checks of a
//!   tablecloth) leaks into it and fills its rectangle badly: such a region (fill < 85 %) is
//!   opened by a square whose half-width is a fifth (then three tenths) of the region's side
//!   (the square root of its area), which cuts the leaks off, and judged on its largest
//!   remaining piece if that fills ≥ 80 %. A card joined by long pale stripes makes a region so
//!   large that those squares are wider than the card itself: when the first opening leaves
//!   nothing of card size, a square of half-width a tenth of the region's side cuts the stripes
//!   and keeps the card. Of that opening, pieces at the frame's border are left out (a stripe's
//!   end cut off by the frame stays as a thin piece; a card the frame cuts is not judged).
//!   The other pieces that fill ≥ 80 % of their rectangle are candidates too: cards joined by
//!   the same pale stripe of a tablecloth are one region until the opening parts them. A card
//!   must be clearly brighter
//!   than the frame's median block (the table: +30 levels), or, on a bright patterned table
//!   whose median is paper-like, a clean rectangle (fill ≥ 85 %) at least as bright as the
//!   median − 10. It must hold ink (≥ 15 pixels of strength ≥ 32 in its interior: blank checks
//!   are not cards), but ink on under half of its interior pixels (a coloured check seen
//!   against white ones is "ink" all over). A candidate inked all over is judged again against
//!   its own paper, the median strength of its interior's pixels: a pastel card among white
//!   checks, which set the page's paper estimate, then holds its glyph, and a coloured check is
//!   blank. A *clean* candidate — a rectangle (fill ≥ 85 %)
//!   clearly brighter than the table (+30) — is kept whatever its ink evidence, and the card's
//!   own binarisation (`cards`, thresholds from the card's own pixels) decides whether it holds
//!   a glyph: faint pencil on a small card gives less evidence than 15 pixels, and a grey card
//!   beside brighter ones is "inked" all over, because the page's paper estimate spreads their
//!   level over it. Candidates must be of similar size, within ×0.3…×3 of the typical
//!   candidate, the median weighted by squared area (a crowd of small bright patches, such as
//!   the white checks of a tablecloth, cannot define it). The card interior is its region
//!   eroded by one block, which keeps the card's edge and shadow out. A table with many edge
//!   blocks away from the cards found is *busy* (a checked or striped tablecloth): there a
//!   card can merge with a light check or stripe and go unfound, and the reading says so.
//!   A region that is not a card but whose part away from the cards found is clearly brighter
//!   than the table, holds ink as a card does, and is at least 1.5 times the median card's
//!   region or over a fifth of the frame, is most likely cards pushed together into one (too
//!   large, or filling its rectangle too badly, to be a card): its arrows go unread, and the
//!   reading says that cards touch.
//! * **Sheet**: the brightest region covering ≥ 8 % of the frame (and at least as bright as the
//!   median block minus 10 levels; a dark table can be larger than the sheet), holes filled,
//!   eroded by one block (paper edge, shadow). When no such region exists (the sheet fills the
//!   frame, or the photo is a close crop) the whole frame minus a 1-block border is used.
//! * **Auto mode** (see `analyse`) picks cards when at least one card is found and either no
//!   sheet-sized bright region (≥ 25 % of the frame) exists or the cards hold more ink than the
//!   rest of that "sheet" (white checks or a pale table).

use crate::filters::components::label;
use crate::filters::flood::{fill_holes, label4};
use crate::filters::morphology::{dilate_square, dilate3, erode_cross, open_square};
use crate::plane::Plane;
use crate::preprocess::strength::{BlockMaps, INK_EVIDENCE};
use hpl_core::BBox;
use imageproc::point::Point;

/// A card found on the table.
#[derive(Debug, Clone)]
pub(crate) struct Card {
    /// Box of the card interior in working pixels.
    pub bbox: BBox,
    /// Interior mask in blocks (1 = interior).
    pub mask: Plane<u8>,
    /// The card's uniform region in blocks, holes filled, not eroded.
    pub region: Plane<u8>,
    /// Mean block-maximum luma of the card's region.
    pub level: f64,
    /// The frame's median block luma (the table).
    pub table: f64,
}

/// What the layout analysis found.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Cards (may be empty).
    pub cards: Vec<Card>,
    /// Sheet interior mask in blocks (always present; the whole frame when nothing better).
    pub sheet: Plane<u8>,
    /// Whether a real sheet-sized bright region was seen, at least as bright as the cards
    /// (minus 30 levels) when there are cards: a dark table is not a sheet.
    pub sheet_found: bool,
    /// Ink evidence inside the card interiors.
    pub card_ink: u64,
    /// Ink evidence inside the sheet mask, outside the cards.
    pub sheet_ink: u64,
    /// The table around the cards is patterned (see [`BUSY_TABLE_EDGE_SHARE`]): cards on it
    /// may have gone unfound.
    pub busy_table: bool,
    /// A region as bright as a card, holding ink, but too large for one card (see
    /// [`MERGED_CARDS_AREA`]) was not read as a card: most likely cards pushed together.
    pub merged_cards: bool,
}

const EDGE_STEP: i32 = 16;

/// Blocks on each side over which a colour step must persist to be an edge (see the module
/// docs): a felt-tip stroke with its JPEG colour bleed spans two blocks.
const COLOUR_STEP_REACH: usize = 2;

/// Evidence pixels a card interior must hold to count as a card with a glyph.
const MIN_CARD_INK: u64 = 15;

/// Largest share of a card interior's pixels that may be ink evidence: children's strokes
/// cover well under a third of a card, and the grid of a squared card (ink evidence too) with
/// them stays under a half.
const MAX_CARD_INK_SHARE: f64 = 0.5;

/// Smallest card, as a share of the frame's blocks.
const MIN_CARD_SHARE: f64 = 0.0008;

/// A table is busy (a checked or striped tablecloth) when at least this share of its blocks,
/// away from the cards found, are edge blocks. Plain, dark, coloured and wooden tables have
/// at most 0.12 (wood grain), patterned ones at least 0.15 (tuning photos, seeds 6 and 7).
/// On a busy table cards as bright as its light parts merge with them and can go unfound,
/// so a reading there says so.
pub(crate) const BUSY_TABLE_EDGE_SHARE: f64 = 0.14;

/// Analyses the block maps: edges, uniform regions, then the cards and the sheet among them.
pub(crate) fn analyse_layout(maps: &BlockMaps, strength: &Plane<u8>) -> Layout {
    let mut regions = Regions::of(maps);
    let found = card_candidates(&mut regions);
    let cards = cards_of(&regions, found, maps, strength);
    let busy_table = table_edge_share(&regions.edge, cards.iter().map(|(card, _)| card))
        >= BUSY_TABLE_EDGE_SHARE;
    let card_ink = cards.iter().map(|(_, ink)| ink).sum();
    let cards: Vec<Card> = cards.into_iter().map(|(card, _)| card).collect();
    let merged_cards = holds_merged_cards(&regions, &cards, maps);
    let (sheet, sheet_found) = find_sheet(&regions, &cards);
    let ink = maps.ink.as_slice();
    let sheet_ink = (0..regions.n)
        .filter(|&i| sheet.as_slice()[i] != 0 && !cards.iter().any(|c| c.mask.as_slice()[i] != 0))
        .map(|i| ink[i] as u64)
        .sum();
    Layout {
        cards,
        sheet,
        sheet_found,
        card_ink,
        sheet_ink,
        busy_table,
        merged_cards,
    }
}

/// A bright region this many times the median card's region (or over a fifth of the frame,
/// which no card is) that is not a card is taken for several cards pushed together.
pub(crate) const MERGED_CARDS_AREA: f64 = 1.5;

/// Whether a region the layout did not take as a card looks like cards pushed together: its
/// part away from the cards found (more than one block from their regions: a pale tray or
/// board the cards lie on holds them in its holes) is clearly brighter than the table (+30
/// levels), at least [`MERGED_CARDS_AREA`] times the median card's region or over a fifth of
/// the frame, and holds ink as a card does (a glyph's worth of evidence in its interior, on
/// under half of its pixels). Cards meeting edge to edge, or one lying over the next, make one
/// bright region that is too large, or fills its rectangle too badly, to be a card, and their
/// arrows go unread.
fn holds_merged_cards(regions: &Regions, cards: &[Card], maps: &BlockMaps) -> bool {
    let mut areas: Vec<usize> = cards.iter().map(|c| c.region.count_set()).collect();
    areas.sort_unstable();
    let Some(&median) = areas.get(areas.len() / 2) else {
        return false;
    };
    let (bw, bh) = regions.luma.dimensions();
    let mut near_cards = Plane::new(bw, bh, 0u8);
    for c in cards {
        for (n, &v) in near_cards
            .as_mut_slice()
            .iter_mut()
            .zip(c.region.as_slice())
        {
            *n |= v;
        }
    }
    let near_cards = dilate3(&near_cards);
    let frame = regions.n as f64;
    let block_area = (maps.block * maps.block) as f64;
    regions.list.iter().enumerate().any(|(ri, r)| {
        if !regions.alive[ri] || r.mean < regions.median + 30.0 {
            return false;
        }
        let away: Vec<usize> = r
            .filled
            .iter()
            .copied()
            .filter(|&i| near_cards.as_slice()[i] == 0)
            .collect();
        let a = away.len() as f64;
        if a < MERGED_CARDS_AREA * median as f64 && a <= 0.2 * frame {
            return false;
        }
        let mut mask = Plane::new(bw, bh, 0u8);
        for &i in &away {
            mask.as_mut_slice()[i] = 1;
        }
        let interior = erode_cross(&mask);
        let evidence = ink_in(&interior, &maps.ink);
        evidence >= MIN_CARD_INK
            && (evidence as f64) < MAX_CARD_INK_SHARE * interior.count_set() as f64 * block_area
    })
}

/// The share of edge blocks among the blocks more than two blocks away from every card's
/// region: how patterned the table is (0 when under a tenth of the frame is left).
fn table_edge_share<'a>(edge: &Plane<bool>, cards: impl IntoIterator<Item = &'a Card>) -> f64 {
    let (bw, bh) = edge.dimensions();
    let mut on_cards = Plane::new(bw, bh, 0u8);
    for card in cards {
        for (m, &r) in on_cards
            .as_mut_slice()
            .iter_mut()
            .zip(card.region.as_slice())
        {
            *m |= r;
        }
    }
    let near = dilate_square(&on_cards, 2);
    let (mut edges, mut blocks) = (0usize, 0usize);
    for (&e, &n) in edge.as_slice().iter().zip(near.as_slice()) {
        if n == 0 {
            blocks += 1;
            edges += usize::from(e);
        }
    }
    // Cards filling most of the frame leave too little table to judge.
    if blocks * 10 < edge.as_slice().len() {
        0.0
    } else {
        edges as f64 / blocks as f64
    }
}

/// A uniform region of the block map.
struct Region {
    /// Mean block-maximum luma of its own blocks (before its holes are filled).
    mean: f64,
    /// Block indices of the region, holes filled (once it is large enough), in raster order.
    filled: Vec<usize>,
}

/// The uniform regions of the block maps and what they are judged against.
struct Regions {
    /// Regions, numbered in the raster order of their first block; the pieces that the card
    /// search cuts off a region come after the first `whole` of them.
    list: Vec<Region>,
    whole: usize,
    /// Whether each region is its own (not absorbed into a bigger one).
    alive: Vec<bool>,
    /// Each block's region, as its number + 1 (0 on an edge).
    region_of: Plane<u32>,
    /// The edge blocks the regions lie between.
    edge: Plane<bool>,
    /// The block luma map.
    luma: Plane<u8>,
    /// The frame's median block luma (the table).
    median: f64,
    /// The number of blocks.
    n: usize,
}

impl Regions {
    /// The regions of the blocks between edges, holes filled, absorbed into a bigger one
    /// around them when about as bright.
    fn of(maps: &BlockMaps) -> Regions {
        let (bw, bh) = maps.luma.dimensions();
        let n = bw * bh;
        let edge = edge_blocks(maps);
        let (region_of, count) = label4(&edge.map(|&e| u8::from(!e)));
        let mut cells = vec![Vec::new(); count as usize];
        for (i, &l) in region_of.as_slice().iter().enumerate() {
            if l != 0 {
                cells[l as usize - 1].push(i);
            }
        }
        let luma = maps.luma.as_slice();
        let mean = |cells: &[usize]| {
            cells.iter().map(|&i| luma[i] as f64).sum::<f64>() / cells.len() as f64
        };
        // Holes of the larger regions (≥ 0.2 % of the frame) are filled.
        let min_fill = (n / 3000).max(4);
        let list: Vec<Region> = cells
            .into_iter()
            .map(|cells| Region {
                mean: mean(&cells),
                filled: if cells.len() >= min_fill {
                    fill_holes_of(&cells, bw)
                } else {
                    cells
                },
            })
            .collect();
        let mut sorted = luma.to_vec();
        sorted.sort_unstable();
        let whole = list.len();
        let mut regions = Regions {
            alive: vec![true; whole],
            list,
            whole,
            region_of,
            edge,
            luma: maps.luma.clone(),
            median: sorted[n / 2] as f64,
            n,
        };
        regions.absorb_enclosed();
        regions
    }

    /// Marks as absorbed each region one of whose own blocks lies in the filled area of a
    /// bigger region at least about as bright: a loop interior on a card joins the card, but a
    /// card lying on a (darker) table stays a card.
    fn absorb_enclosed(&mut self) {
        let mut order: Vec<usize> = (0..self.list.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(self.list[i].filled.len()));
        let mut owner = vec![u32::MAX; self.n];
        let region_of = self.region_of.as_slice();
        for &ri in &order {
            let r = &self.list[ri];
            let own = r
                .filled
                .iter()
                .copied()
                .find(|&i| region_of[i] == ri as u32 + 1)
                .unwrap_or(r.filled[0]);
            let o = owner[own];
            if o != u32::MAX && self.list[o as usize].mean >= r.mean - 20.0 {
                self.alive[ri] = false;
                continue;
            }
            for &i in &r.filled {
                owner[i] = ri as u32;
            }
        }
    }

    fn width(&self) -> usize {
        self.luma.width()
    }

    /// The mean luma over some blocks.
    fn mean_of(&self, cells: &[usize]) -> f64 {
        let luma = self.luma.as_slice();
        cells.iter().map(|&i| luma[i] as f64).sum::<f64>() / cells.len() as f64
    }

    /// Clearly brighter than the table, or, on a bright patterned table, a clean rectangle at
    /// least about as bright as it.
    fn bright_enough(&self, mean: f64, fill: f64) -> bool {
        mean >= self.median + 30.0 || (fill >= 0.85 && mean >= self.median - 10.0)
    }

    /// A well-filled rectangle clearly brighter than the table.
    fn clean(&self, mean: f64, fill: f64) -> bool {
        fill >= 0.85 && mean >= self.median + 30.0
    }

    /// The block mask of region `ri`'s filled area.
    fn mask(&self, ri: usize) -> Plane<u8> {
        let (bw, bh) = self.luma.dimensions();
        let mut mask = Plane::new(bw, bh, 0u8);
        for &i in &self.list[ri].filled {
            mask.as_mut_slice()[i] = 1;
        }
        mask
    }
}

/// Blocks next to a step in the luma map, or in one colour channel's map when it persists
/// [`COLOUR_STEP_REACH`] blocks further on each side (a pastel card on a grey table of the
/// same brightness): a coloured stroke is a dip in some channels, not a step.
fn edge_blocks(maps: &BlockMaps) -> Plane<bool> {
    let (bw, bh) = maps.luma.dimensions();
    let luma = maps.luma.as_slice();
    let rgb = maps.rgb.each_ref().map(|p| p.as_slice());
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
    let mut edge = Plane::new(bw, bh, false);
    let e = edge.as_mut_slice();
    for y in 0..bh {
        for x in 0..bw {
            let i = y * bw + x;
            let mut here = false;
            if x + 1 < bw && step(i, i + 1, 1, x, bw - x - 2) {
                here = true;
                e[i + 1] = true;
            }
            if y + 1 < bh && step(i, i + bw, bw, y, bh - y - 2) {
                here = true;
                e[i + bw] = true;
            }
            if here {
                e[i] = true;
            }
        }
    }
    edge
}

/// A card candidate: its region, its area in blocks, and whether it is clean (a well-filled
/// rectangle clearly brighter than the table).
struct Candidate {
    region: usize,
    area: f64,
    clean: bool,
}

/// What opening a leaky region found: the card it keeps, its luma and fill, and the other
/// pieces that fill their rectangles well (further cards that touched the same bright part).
struct Repair {
    cells: Vec<usize>,
    mean: f64,
    fill: f64,
    others: Vec<(Vec<usize>, f64, f64)>,
}

/// The card candidates among the regions (see the module docs): each region of card size,
/// repaired by an opening when it leaks, that fills its rectangle and is bright enough; and the
/// pieces those openings cut off, added as regions of their own after the whole ones.
fn card_candidates(regions: &mut Regions) -> Vec<Candidate> {
    let frame = regions.n as f64;
    let bw = regions.width();
    let mut found = Vec::new();
    let mut replacements = Vec::new();
    let mut extras = Vec::new();
    for (ri, r) in regions.list.iter().enumerate() {
        let a = r.filled.len() as f64;
        if !regions.alive[ri]
            || a < MIN_CARD_SHARE * frame
            || a > 0.20 * frame
            || r.mean < regions.median - 10.0
        {
            continue;
        }
        let (mut fill, mut mean, mut area) = (rect_fill(&r.filled, bw), r.mean, a);
        let repair = if fill < 0.85 {
            repair_leak(regions, &r.filled, fill)
        } else {
            None
        };
        if let Some(repair) = repair {
            extras.extend(repair.others);
            (fill, mean, area) = (repair.fill, repair.mean, repair.cells.len() as f64);
            if fill >= 0.75 && regions.bright_enough(mean, fill) {
                replacements.push((ri, repair.cells, mean));
            }
        }
        if fill < 0.75 || !regions.bright_enough(mean, fill) {
            continue;
        }
        found.push(Candidate {
            region: ri,
            area,
            clean: regions.clean(mean, fill),
        });
    }
    for (ri, cells, mean) in replacements {
        regions.list[ri].filled = cells;
        regions.list[ri].mean = mean;
    }
    // Other pieces cut off by the opening: further cards that touched the same bright part.
    // They are card candidates only, not regions the sheet is looked for among.
    for (cells, mean, fill) in extras {
        if !regions.bright_enough(mean, fill) {
            continue;
        }
        found.push(Candidate {
            region: regions.list.len(),
            area: cells.len() as f64,
            clean: regions.clean(mean, fill),
        });
        regions.list.push(Region {
            mean,
            filled: cells,
        });
        regions.alive.push(true);
    }
    found
}

/// A card whose edge touches an equally bright part of the table (the white checks of a
/// tablecloth) leaks into it: an opening by a square of half-width a fifth (then three tenths)
/// of the region's side (√area) cuts the leaks off, and the card is judged on its largest piece
/// when that fills its rectangle (≥ 80 %) better than the region did (`fill`). When the first
/// opening leaves nothing of card size (pale stripes joined the card into a region many times
/// its size), one of half-width a tenth of the side is tried instead, without the pieces at the
/// frame's border.
fn repair_leak(regions: &Regions, cells: &[usize], fill: f64) -> Option<Repair> {
    let a = cells.len() as f64;
    let opening = |frac: f64| {
        let rad = (frac * a.sqrt()).ceil() as usize;
        open_cells(cells, regions.width(), rad)
    };
    let card_sized = |piece: &Vec<usize>| piece.len() as f64 >= MIN_CARD_SHARE * regions.n as f64;
    let pieces = opening(0.2);
    if !pieces.first().is_some_and(card_sized) {
        // Nothing of card size is left: stripes joined a card into a region many times its
        // size, and only the narrow square can keep the card. What it leaves at the frame's
        // border is the end of a stripe, cut off by the frame.
        let (bw, bh) = regions.luma.dimensions();
        let inside = |piece: &Vec<usize>| {
            piece
                .iter()
                .all(|&i| i % bw != 0 && i % bw != bw - 1 && i >= bw && i < (bh - 1) * bw)
        };
        let pieces: Vec<Vec<usize>> = opening(0.1).into_iter().filter(inside).collect();
        return card_among(regions, &pieces, fill);
    }
    card_among(regions, &pieces, fill).or_else(|| card_among(regions, &opening(0.3), fill))
}

/// The card an opening of a leaky region left: its largest piece, when that is of card size
/// and fills its rectangle (≥ 80 %) better than the region did (`fill`), with the other pieces
/// that fill theirs as well.
fn card_among(regions: &Regions, pieces: &[Vec<usize>], fill: f64) -> Option<Repair> {
    let frame = regions.n as f64;
    let bw = regions.width();
    let opened = pieces.first()?;
    if (opened.len() as f64) < MIN_CARD_SHARE * frame {
        return None;
    }
    let of = rect_fill(opened, bw);
    if of < 0.8 || of <= fill {
        return None;
    }
    let others = pieces[1..]
        .iter()
        .take_while(|piece| piece.len() as f64 >= MIN_CARD_SHARE * frame)
        .map(|piece| (piece, rect_fill(piece, bw)))
        .filter(|&(_, pf)| pf >= 0.8)
        .map(|(piece, pf)| (piece.clone(), regions.mean_of(piece), pf))
        .collect();
    Some(Repair {
        cells: opened.clone(),
        mean: regions.mean_of(opened),
        fill: of,
        others,
    })
}

/// The cards among the candidates, each with the ink evidence of its interior: those that hold
/// ink without being inked all over (or are clean), of a size near the typical card's. The
/// per-pixel `strength` is what a candidate inked all over is judged on again.
fn cards_of(
    regions: &Regions,
    mut found: Vec<Candidate>,
    maps: &BlockMaps,
    strength: &Plane<u8>,
) -> Vec<(Card, u64)> {
    let ink = |mask: &Plane<u8>| ink_in(mask, &maps.ink);
    let block_area = (maps.block * maps.block) as u64;
    // Only inked candidates define the typical card size. A glyph's strokes cover a small share
    // of its card; a patch that is "ink" all over is a coloured check of the tablecloth, seen
    // against the white ones, unless it is a clean bright rectangle: a grey card next to
    // brighter ones (whose level the page's paper estimate spreads over it) looks inked all
    // over too.
    let inked = |evidence: u64, pixels: u64| {
        evidence >= MIN_CARD_INK && (evidence as f64) < MAX_CARD_INK_SHARE * pixels as f64
    };
    let mut evidence_of = Vec::with_capacity(found.len());
    found.retain(|c| {
        let interior = erode_cross(&regions.mask(c.region));
        let evidence = ink(&interior);
        let pixels = interior.count_set() as u64 * block_area;
        if c.clean || inked(evidence, pixels) {
            evidence_of.push(evidence);
            return true;
        }
        // Inked all over against the page's paper estimate: a coloured check seen against
        // white ones, or a pastel card among white checks. Against its own paper level the
        // check is blank and the card holds its glyph.
        let (own, pixels) = ink_against_own_paper(&interior, strength, maps.block);
        let keep = evidence >= MIN_CARD_INK && inked(own, pixels);
        if keep {
            evidence_of.push(own);
        }
        keep
    });
    let Some(typical) = typical_area(&found) else {
        return Vec::new();
    };
    let mut cards = Vec::new();
    for (c, &evidence) in found.iter().zip(&evidence_of) {
        if c.area < 0.3 * typical || c.area > 3.0 * typical {
            continue;
        }
        let region = regions.mask(c.region);
        let mask = erode_cross(&region);
        let Some((x0, y0, x1, y1)) = mask.bounds(|&m| m != 0) else {
            continue;
        };
        if evidence < MIN_CARD_INK && !c.clean {
            continue; // a blank patch (a check of the tablecloth, a blank card)
        }
        let b = maps.block as u32;
        let bbox = BBox::new(x0 as u32 * b, y0 as u32 * b, x1 as u32 * b, y1 as u32 * b);
        let card = Card {
            bbox,
            mask,
            region,
            level: regions.list[c.region].mean,
            table: regions.median,
        };
        cards.push((card, evidence));
    }
    cards
}

/// The typical card: the median candidate area weighted by its square, so that a crowd of
/// small bright patches (checks of a tablecloth with a speck of grain) cannot define it.
fn typical_area(found: &[Candidate]) -> Option<f64> {
    let mut areas: Vec<f64> = found.iter().map(|c| c.area).collect();
    areas.sort_by(|a, b| a.total_cmp(b));
    let last = *areas.last()?;
    let total: f64 = areas.iter().map(|a| a * a).sum();
    let mut acc = 0.0;
    for &a in &areas {
        acc += a * a;
        if 2.0 * acc >= total {
            return Some(a);
        }
    }
    Some(last)
}

/// The sheet's interior mask and whether a real sheet was seen: the brightest large region
/// (a dark table around a sheet can be larger than it), eroded by one block; the frame minus a
/// 1-block border when there is none.
fn find_sheet(regions: &Regions, cards: &[Card]) -> (Plane<u8>, bool) {
    let frame = regions.n as f64;
    let mut best: Option<usize> = None;
    for (ri, r) in regions.list.iter().enumerate().take(regions.whole) {
        if !regions.alive[ri]
            || r.mean < regions.median - 10.0
            || (r.filled.len() as f64) < 0.08 * frame
        {
            continue;
        }
        if best.is_none_or(|b| regions.list[b].mean < r.mean) {
            best = Some(ri);
        }
    }
    let mut card_means: Vec<f64> = cards.iter().map(|c| c.level).collect();
    card_means.sort_by(|a, b| a.total_cmp(b));
    let card_level = card_means.get(card_means.len() / 2).copied().unwrap_or(0.0);
    let found = best.is_some_and(|b| {
        let r = &regions.list[b];
        r.filled.len() as f64 >= 0.25 * frame && r.mean >= card_level - 30.0
    });
    let sheet = match best {
        Some(b) => erode_cross(&regions.mask(b)),
        None => {
            let (bw, bh) = regions.luma.dimensions();
            Plane::from_fn(bw, bh, |x, y| {
                u8::from(x >= 1 && y >= 1 && x + 1 < bw && y + 1 < bh)
            })
        }
    };
    (sheet, found)
}

/// The ink evidence of a card interior (in blocks) against the card's own paper level: the
/// pixels whose strength exceeds the interior's median by at least [`INK_EVIDENCE`], and the
/// number of pixels looked at. Most of a card is paper, so the median is its paper's strength.
fn ink_against_own_paper(interior: &Plane<u8>, strength: &Plane<u8>, block: usize) -> (u64, u64) {
    let (w, h) = strength.dimensions();
    let mut hist = [0u64; 256];
    for (i, _) in interior
        .as_slice()
        .iter()
        .enumerate()
        .filter(|(_, m)| **m != 0)
    {
        let (bx, by) = (i % interior.width(), i / interior.width());
        let (x0, x1) = ((bx * block).min(w), ((bx + 1) * block).min(w));
        for y in by * block..((by + 1) * block).min(h) {
            for &v in &strength.row(y)[x0..x1] {
                hist[v as usize] += 1;
            }
        }
    }
    let pixels: u64 = hist.iter().sum();
    let mut below = 0;
    let median = hist
        .iter()
        .position(|&n| {
            below += n;
            2 * below >= pixels
        })
        .unwrap_or(0);
    let evidence = hist[(median + INK_EVIDENCE as usize).min(256)..]
        .iter()
        .sum();
    (evidence, pixels)
}

fn ink_in(mask: &Plane<u8>, block_ink: &Plane<u16>) -> u64 {
    mask.as_slice()
        .iter()
        .zip(block_ink.as_slice())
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

/// The cells of a set within its box, as a mask of the box, and the box's corner.
fn cells_mask(cells: &[usize], bw: usize) -> (Plane<u8>, (usize, usize)) {
    let (x0, y0, w, h) = cells_box(cells, bw);
    let mut m = Plane::new(w, h, 0u8);
    for &i in cells {
        m[(i % bw - x0, i / bw - y0)] = 1;
    }
    (m, (x0, y0))
}

/// A set of cells with its holes filled (within its box), in raster order.
fn fill_holes_of(cells: &[usize], bw: usize) -> Vec<usize> {
    let (m, (x0, y0)) = cells_mask(cells, bw);
    let w = m.width();
    let filled = fill_holes(&m);
    (0..filled.as_slice().len())
        .filter(|&i| filled.as_slice()[i] != 0)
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

/// Morphological opening of a set of cells by a `(2·rad+1)²` square, then its 8-connected
/// pieces, largest first: parts of the region narrower than the square are cut off.
fn open_cells(cells: &[usize], bw: usize, rad: usize) -> Vec<Vec<usize>> {
    if cells.is_empty() {
        return Vec::new();
    }
    let (mut m, (x0, y0)) = cells_mask(cells, bw);
    let w = m.width();
    open_square(&mut m, rad);
    let labels = label(&m);
    let mut pieces: Vec<Vec<usize>> = vec![Vec::new(); labels.components.len()];
    for (i, &l) in labels.labels.as_slice().iter().enumerate() {
        if l != 0 {
            pieces[l as usize - 1].push((i / w + y0) * bw + (i % w + x0));
        }
    }
    pieces.sort_by_key(|p| std::cmp::Reverse(p.len()));
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout of block maps, the photo's per-pixel strength all 0 (what a candidate inked
    /// all over is judged on again).
    fn layout_of(maps: &BlockMaps) -> Layout {
        let (bw, bh) = maps.luma.dimensions();
        analyse_layout(maps, &Plane::new(bw * maps.block, bh * maps.block, 0u8))
    }

    /// Block maps of one luma map, grey (all channels equal to it).
    fn grey_maps(luma: Plane<u8>, ink: Plane<u16>) -> BlockMaps {
        BlockMaps {
            block: 8,
            rgb: [luma.clone(), luma.clone(), luma.clone()],
            luma,
            ink,
        }
    }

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
        let luma = Plane::from_fn(bw, bh, |x, y| {
            let card = (10..38).contains(&y) && ((10..30).contains(&x) || (45..65).contains(&x));
            if card || (22..25).contains(&y) {
                200
            } else {
                100
            }
        });
        let ink = Plane::from_fn(bw, bh, |x, y| {
            if (10..38).contains(&y) && (x == 20 || x == 55) {
                3
            } else {
                0
            }
        });
        let lay = layout_of(&grey_maps(luma, ink));
        let mut boxes: Vec<BBox> = lay.cards.iter().map(|c| c.bbox).collect();
        boxes.sort_by_key(|b| b.x0);
        assert_eq!(boxes.len(), 2, "{boxes:?}");
        assert!(boxes[0].x1 <= 30 * 8 && boxes[1].x0 >= 45 * 8, "{boxes:?}");
    }

    /// Two equal squares on a map whose median is `table`, at `level`: the left one holds a
    /// thin stroke, the right one is "inked" everywhere.
    fn two_squares(table: u8, level: u8) -> Layout {
        let (bw, bh) = (80, 40);
        let inside = |x: usize, y: usize| {
            (10..30).contains(&y) && ((10..30).contains(&x) || (45..65).contains(&x))
        };
        let luma = Plane::from_fn(bw, bh, |x, y| if inside(x, y) { level } else { table });
        let ink = Plane::from_fn(bw, bh, |x, y| match (x, (10..30).contains(&y)) {
            (45..65, true) => 64,
            (20, true) => 3,
            _ => 0,
        });
        layout_of(&grey_maps(luma, ink))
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
        let outside = |x: usize, y: usize| {
            let dx = 10usize.saturating_sub(x).max(x.saturating_sub(29));
            let dy = 6usize.saturating_sub(y).max(y.saturating_sub(33));
            dx.max(dy)
        };
        let rgb: [Plane<u8>; 3] = std::array::from_fn(|c| {
            Plane::from_fn(bw, bh, |x, y| {
                let out = outside(x, y);
                let t = if out == 0 {
                    1.0
                } else if ramp {
                    (1.0 - out as f64 / 4.0).max(0.0)
                } else {
                    0.0
                };
                let v = table[c] as f64 + t * (card[c] as f64 - table[c] as f64);
                match column {
                    Some(col) if out == 0 && (x == 20 || x == 21) => col[c],
                    _ => v.round() as u8,
                }
            })
        });
        let ink = Plane::from_fn(bw, bh, |x, y| {
            if outside(x, y) == 0 && x == 15 && (12..28).contains(&y) {
                3
            } else {
                0
            }
        });
        let luma = Plane::from_fn(bw, bh, |x, y| {
            let [r, g, b] = [rgb[0][(x, y)], rgb[1][(x, y)], rgb[2][(x, y)]].map(u32::from);
            ((r + 2 * g + b) / 4) as u8
        });
        layout_of(&BlockMaps {
            block: 8,
            luma,
            rgb,
            ink,
        })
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

    /// Two cards (20 × 20 blocks, level 240, a thin stroke each) on a table of 80 × 40
    /// blocks: checks of 4 blocks, alternately at `table` and `check`.
    fn cards_on_checks(table: u8, check: u8) -> Layout {
        let (bw, bh) = (80, 40);
        let on_card = |x: usize, y: usize| {
            (10..30).contains(&y) && ((10..30).contains(&x) || (45..65).contains(&x))
        };
        let luma = Plane::from_fn(bw, bh, |x, y| match on_card(x, y) {
            true => 240,
            false if (x / 4 + y / 4) % 2 == 0 => table,
            false => check,
        });
        let ink = Plane::from_fn(bw, bh, |x, y| u16::from(on_card(x, y) && x % 35 == 20) * 3);
        layout_of(&grey_maps(luma, ink))
    }

    /// Two pastel cards (20 × 20 blocks, level 180) among checks of 4 blocks at 120 and 205
    /// (white checks not much brighter than the cards, so not clean candidates themselves):
    /// against the page's paper, set by the white checks, the cards are ink all over. Their
    /// pixels' strength is 40 (their own paper), and 160 on a stroke one pixel wide down
    /// each card when `strokes`.
    fn pastel_cards_on_white_checks(strokes: bool) -> Layout {
        let (bw, bh) = (80, 40);
        let on_card = |x: usize, y: usize| {
            (10..30).contains(&y) && ((10..30).contains(&x) || (45..65).contains(&x))
        };
        let luma = Plane::from_fn(bw, bh, |x, y| match on_card(x, y) {
            true => 180,
            false if (x / 4 + y / 4) % 2 == 0 => 120,
            false => 205,
        });
        let ink = Plane::from_fn(bw, bh, |x, y| u16::from(on_card(x, y)) * 64);
        let strength = Plane::from_fn(bw * 8, bh * 8, |x, y| match on_card(x / 8, y / 8) {
            true if strokes && x % 280 == 160 => 160,
            true => 40,
            false => 0,
        });
        analyse_layout(&grey_maps(luma, ink), &strength)
    }

    #[test]
    fn pastel_cards_are_judged_against_their_own_paper() {
        let cards = pastel_cards_on_white_checks(true);
        assert_eq!(cards.cards.len(), 2);
        // Without a stroke they are uniform patches, blank against their own paper: checks.
        assert!(pastel_cards_on_white_checks(false).cards.is_empty());
    }

    #[test]
    fn ink_against_own_paper_counts_what_is_darker_than_the_median() {
        let interior = Plane::from_fn(4, 2, |x, _| u8::from(x < 2));
        // Paper at 40 with a few pixels at 71 (under INK_EVIDENCE above it) and at 72 (ink);
        // the blocks outside the interior are all ink and not looked at.
        let strength = Plane::from_fn(32, 16, |x, y| match (x, y) {
            (16.., _) => 255,
            (0, 0..4) => 72,
            (1, 0..3) => 71,
            _ => 40,
        });
        assert_eq!(ink_against_own_paper(&interior, &strength, 8), (4, 256));
    }

    #[test]
    fn a_card_joined_by_long_pale_stripes_is_cut_free_of_them() {
        // Slanted stripes six blocks wide, pale (230) and dark (100), over a frame of
        // 100 × 160 blocks; a card (16 × 20 blocks, as bright as the pale stripes, a stroke
        // down its middle) joins the stripes it touches into one region several times its
        // size, whose openings a fifth and three tenths as wide leave nothing of it.
        let (bw, bh) = (100, 160);
        let on_card = |x: usize, y: usize| (42..58).contains(&x) && (70..90).contains(&y);
        let luma = Plane::from_fn(bw, bh, |x, y| match on_card(x, y) {
            true => 230,
            false if (x + y / 2) % 12 < 6 => 230,
            false => 100,
        });
        let ink = Plane::from_fn(bw, bh, |x, y| u16::from(on_card(x, y) && x == 50) * 3);
        let lay = layout_of(&grey_maps(luma, ink));
        assert_eq!(lay.cards.len(), 1);
        let b = lay.cards[0].bbox;
        // The interior (eroded by a block) of the card, within a block.
        assert!(
            (b.x0 as i64 - 43 * 8).abs() <= 8 && (b.x1 as i64 - 57 * 8).abs() <= 8,
            "{b:?}"
        );
        assert!(
            (b.y0 as i64 - 71 * 8).abs() <= 8 && (b.y1 as i64 - 89 * 8).abs() <= 8,
            "{b:?}"
        );
    }

    /// Three cards apart, each with a stroke, beside a bright region over a fifth of the frame
    /// (`big_ink`: the ink evidence in each of its blocks on one column).
    fn cards_beside_a_bright_region(big_ink: u16) -> Layout {
        let (bw, bh) = (200, 100);
        let card = |x: usize, y: usize| {
            (10..38).contains(&y) && [10, 40, 70].iter().any(|&x0| (x0..x0 + 20).contains(&x))
        };
        let big = |x: usize, y: usize| (100..190).contains(&x) && (10..90).contains(&y);
        let luma = Plane::from_fn(
            bw,
            bh,
            |x, y| {
                if card(x, y) || big(x, y) { 200 } else { 100 }
            },
        );
        let ink = Plane::from_fn(bw, bh, |x, y| {
            if card(x, y) && x % 30 == 20 {
                3
            } else if big(x, y) && x == 140 && (30..60).contains(&y) {
                big_ink
            } else {
                0
            }
        });
        layout_of(&grey_maps(luma, ink))
    }

    #[test]
    fn an_inked_bright_region_too_large_for_a_card_is_cards_pushed_together() {
        let merged = cards_beside_a_bright_region(3);
        assert_eq!(merged.cards.len(), 3, "the region is not read as a card");
        assert!(merged.merged_cards);
        // Without ink it is a blank patch of table (or paper), not cards.
        let blank = cards_beside_a_bright_region(0);
        assert_eq!(blank.cards.len(), 3);
        assert!(!blank.merged_cards);
        // Cards of one size lying apart are not pushed together.
        assert!(!two_squares(100, 200).merged_cards);
    }

    #[test]
    fn two_offset_rows_of_pushed_cards_are_cards_that_touch() {
        // Three cards apart, and two rows of two cards pushed together with an offset: a
        // staircase of four cards' area (a ninth of the frame) that fills its rectangle too
        // badly to be a card, holding the strokes of its cards.
        let (bw, bh) = (200, 100);
        let card = |x: usize, y: usize| {
            (10..38).contains(&y) && [10, 40, 70].iter().any(|&x0| (x0..x0 + 20).contains(&x))
        };
        let stairs = |x: usize, y: usize| {
            ((10..38).contains(&y) && (100..140).contains(&x))
                || ((38..66).contains(&y) && (120..160).contains(&x))
        };
        let luma = Plane::from_fn(
            bw,
            bh,
            |x, y| {
                if card(x, y) || stairs(x, y) { 200 } else { 100 }
            },
        );
        let ink = Plane::from_fn(bw, bh, |x, y| {
            u16::from((card(x, y) || stairs(x, y)) && x % 30 == 20 && y % 28 > 5) * 3
        });
        let lay = layout_of(&grey_maps(luma, ink));
        assert_eq!(lay.cards.len(), 3, "the staircase is not read as a card");
        assert!(lay.merged_cards);
    }

    #[test]
    fn cards_lying_apart_on_a_pale_tray_do_not_touch() {
        // A tray clearly brighter than the table, as large as a sixth of the frame, with three
        // brighter cards on it: the tray holds the cards in its holes, but not their ink.
        let (bw, bh) = (200, 100);
        let card = |x: usize, y: usize| {
            (20..48).contains(&y) && [20, 50, 80].iter().any(|&x0| (x0..x0 + 20).contains(&x))
        };
        let tray = |x: usize, y: usize| (10..110).contains(&x) && (10..58).contains(&y);
        let luma = Plane::from_fn(bw, bh, |x, y| {
            if card(x, y) {
                230
            } else if tray(x, y) {
                170
            } else {
                100
            }
        });
        let ink = Plane::from_fn(bw, bh, |x, y| u16::from(card(x, y) && x % 30 == 0) * 3);
        let lay = layout_of(&grey_maps(luma, ink));
        assert_eq!(lay.cards.len(), 3);
        assert!(!lay.merged_cards);
    }

    #[test]
    fn a_checked_tablecloth_is_a_busy_table_and_a_plain_one_is_not() {
        let checked = cards_on_checks(120, 190);
        assert_eq!(checked.cards.len(), 2);
        assert!(checked.busy_table);
        let plain = cards_on_checks(120, 120);
        assert_eq!(plain.cards.len(), 2);
        assert!(!plain.busy_table);
        // The share is measured away from the cards: their own edges do not make a plain
        // table busy, and neither do gentle steps below the edge threshold.
        assert!(!cards_on_checks(120, 130).busy_table);
    }

    #[test]
    fn a_table_share_is_measured_only_on_enough_table() {
        // One stripe on a plain table: a few edge blocks, not a pattern.
        let edge = Plane::from_fn(80, 40, |x, _| x == 5 || x == 6);
        let share = table_edge_share(&edge, []);
        assert!(share > 0.0 && share < BUSY_TABLE_EDGE_SHARE, "{share}");
        // A card region that leaves 312 table blocks of 3 200 (under a tenth), all of them
        // edges, leaves too little table to judge; one block narrower it is judged busy.
        let lay = cards_on_checks(120, 190);
        let mut card = lay.cards[0].clone();
        let all_edges = Plane::new(80, 40, true);
        card.region = Plane::from_fn(80, 40, |x, y| {
            u8::from((4..76).contains(&x) && (3..37).contains(&y))
        });
        assert_eq!(table_edge_share(&all_edges, [&card]), 0.0);
        card.region = Plane::from_fn(80, 40, |x, y| {
            u8::from((5..75).contains(&x) && (3..37).contains(&y))
        });
        assert_eq!(table_edge_share(&all_edges, [&card]), 1.0);
    }
}
