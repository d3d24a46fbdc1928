//! Per-card glyph extraction at pixel resolution.
//!
//! The layout finds cards as block regions; a block-level interior (the region eroded by one
//! block, itself already short of the edge blocks) loses two blocks per side, which on a small
//! card clipped the glyph. Here each card is redone at pixel level:
//!
//! 1. **Card pixels**: within the card's region dilated by one block, pixels brighter than the
//!    midpoint between the table level and the card level; the component of those overlapping
//!    the region most, holes filled (the ink on the card is a hole of its bright paper), eroded
//!    by `max(2, 2.5·u)` px so the card's anti-aliased edge and the table never count as ink.
//!    Before that, the bright pixels are closed (a square of `max(2, 1.5·u)` px radius): the
//!    grid of a squared card, when darker than the midpoint, cut the card into cells, one of
//!    which was taken for the card, and the glyph was lost (seeds 6 and 7: card symbols missed
//!    124 → 111 and 70 → 64, cards read exactly 47 → 49 and 52 → 53 of 97 and 96).
//!    A card less than 20 levels brighter than the table (a pastel card on a tablecloth's
//!    white checks) is taken as its block region instead, which the layout has already cut
//!    free of the table.
//!    Bright table bits that join the card through the one-block ring (white checks of a
//!    tablecloth) are cut off by an opening with a square of ¾ block radius. Then the card is
//!    its convex hull: a stroke running into the card's edge opened the glyph to the outside,
//!    and the hole filling took the glyph and the paper inside a loop for table (seeds 6 and 7:
//!    cards read exactly 53 → 56 and 57 → 64, card symbols missed 83 → 77 and 51 → 40).
//! 2. **Per-card binarisation** of the strength blurred over 3×3 (`preprocess::blur121`): the
//!    hysteresis thresholds come from the histogram of the card's own pixels (a gridded card
//!    next to a plain one no longer raises the plain card's thresholds, and a faint pencil card
//!    keeps its strokes). A card that gives only specks is binarised again with the paper's
//!    noise measured on the clean side of its histogram, and if still blank, once more at
//!    [`LAST_TRY_SHARE`] of its first thresholds: the grid of a densely squared card can hold
//!    both thresholds above a pencil glyph.
//! 3. **Rulings** of a squared or lined card are removed: thin (≤ `max(3, 2.5·u)` px) lines
//!    across ≥ 60 % of the card, and only where at least 3 parallel ones are found (a single
//!    long straight line is the arrow's shaft).
//! 4. Components: specks dropped, and ink lying mostly within one block of the card's outline
//!    (its edge, or table showing at it) dropped; the rest grouped by gaps (as on crops), and the group with
//!    the most ink is the card's glyph. No "long thin" rule: the pixel mask keeps the card's
//!    edge out, and a pencil shaft is long and thin.

use crate::extrema::{Extreme, running_extreme};
use crate::layout::Card;
use crate::{components, preprocess, rulings, segment};
use hpl_core::BBox;
use image::{GrayImage, RgbImage};
use imageproc::drawing::draw_polygon_mut;
use imageproc::geometry::convex_hull;
use imageproc::point::Point;

/// The glyph of one card.
pub struct CardGlyph {
    /// Working-image box of the glyph's ink.
    pub bbox: BBox,
    /// Tight mask (255 = ink).
    pub mask: GrayImage,
    /// Rejected marks (working-image boxes).
    pub rejected: Vec<BBox>,
    /// The card's binarised ink (crop at `crop`).
    pub ink: Vec<u8>,
    /// The crop (working-image box) that `ink` covers.
    pub crop: BBox,
}

/// Extracts the glyph of `card`; `None` when the card holds no ink.
pub fn card_glyph(
    rgb: &RgbImage,
    strength: &[u8],
    card: &Card,
    block: usize,
    bw: usize,
    bh: usize,
    unit: f64,
) -> Option<CardGlyph> {
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    // Region dilated by one block (8-neighbourhood).
    let mut dil = vec![0u8; bw * bh];
    for y in 0..bh {
        for x in 0..bw {
            if card.region[y * bw + x] == 0 {
                continue;
            }
            for yy in y.saturating_sub(1)..=(y + 1).min(bh - 1) {
                for xx in x.saturating_sub(1)..=(x + 1).min(bw - 1) {
                    dil[yy * bw + xx] = 1;
                }
            }
        }
    }
    let (mut bx0, mut by0, mut bx1, mut by1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..bh {
        for x in 0..bw {
            if dil[y * bw + x] != 0 {
                bx0 = bx0.min(x);
                by0 = by0.min(y);
                bx1 = bx1.max(x + 1);
                by1 = by1.max(y + 1);
            }
        }
    }
    if bx0 == usize::MAX {
        return None;
    }
    let (x0, y0) = (bx0 * block, by0 * block);
    let (x1, y1) = ((bx1 * block).min(w), (by1 * block).min(h));
    let (cw, ch) = (x1 - x0, y1 - y0);
    if cw < 4 || ch < 4 {
        return None;
    }
    // 1. Card pixels. A card hardly brighter than the table (a pastel card on white checks)
    // cannot be told from it pixel by pixel: its block region stands for it.
    let t = card.table + 0.5 * (card.level - card.table);
    let clear = card.level - card.table >= 20.0;
    let data = rgb.as_raw();
    let mut bright = vec![0u8; cw * ch];
    let mut core = vec![false; cw * ch];
    for y in 0..ch {
        let gy = y0 + y;
        for x in 0..cw {
            let gx = x0 + x;
            let bi = (gy / block) * bw + gx / block;
            if dil[bi] == 0 {
                continue;
            }
            let p = &data[(gy * w + gx) * 3..(gy * w + gx) * 3 + 3];
            let l = (p[0] as f64 + 2.0 * p[1] as f64 + p[2] as f64) / 4.0;
            if (clear && l >= t) || (!clear && card.region[bi] != 0) {
                bright[y * cw + x] = 1;
            }
            core[y * cw + x] = card.region[bi] != 0;
        }
    }
    // Rulings and grid lines printed on the card, and its ink, are darker than the midpoint and
    // would cut the bright area into cells (on a squared card the component below was one
    // square of the grid, and the glyph was lost). A closing bridges dark lines up to
    // `2·bridge` px wide without moving the card's outline.
    if clear {
        let bridge = (1.5 * unit).round().max(2.0) as usize;
        let grown = running_extreme(&bright, cw, ch, bridge, Extreme::Max);
        let closed = running_extreme(&grown, cw, ch, bridge, Extreme::Min);
        for (i, (b, c)) in bright.iter_mut().zip(closed).enumerate() {
            let (gx, gy) = (x0 + i % cw, y0 + i / cw);
            *b = c & dil[(gy / block) * bw + gx / block];
        }
    }
    // The bright 4-component overlapping the region most.
    let mut comp = vec![0u32; cw * ch];
    let mut best = (0u32, 0usize);
    let mut next = 1u32;
    let mut stack = Vec::new();
    for start in 0..cw * ch {
        if bright[start] == 0 || comp[start] != 0 {
            continue;
        }
        let id = next;
        next += 1;
        comp[start] = id;
        stack.push(start);
        let mut overlap = 0usize;
        while let Some(i) = stack.pop() {
            overlap += core[i] as usize;
            let (x, y) = (i % cw, i / cw);
            let mut push = |j: usize| {
                if bright[j] != 0 && comp[j] == 0 {
                    comp[j] = id;
                    stack.push(j);
                }
            };
            if x > 0 {
                push(i - 1);
            }
            if x + 1 < cw {
                push(i + 1);
            }
            if y > 0 {
                push(i - cw);
            }
            if y + 1 < ch {
                push(i + cw);
            }
        }
        if overlap > best.1 {
            best = (id, overlap);
        }
    }
    if best.0 == 0 {
        return None;
    }
    // Fill holes: what the crop border cannot reach through non-card pixels.
    let mut outside = vec![false; cw * ch];
    for x in 0..cw {
        stack.push(x);
        stack.push((ch - 1) * cw + x);
    }
    for y in 0..ch {
        stack.push(y * cw);
        stack.push(y * cw + cw - 1);
    }
    while let Some(i) = stack.pop() {
        if outside[i] || comp[i] == best.0 {
            continue;
        }
        outside[i] = true;
        let (x, y) = (i % cw, i / cw);
        if x > 0 {
            stack.push(i - 1);
        }
        if x + 1 < cw {
            stack.push(i + 1);
        }
        if y > 0 {
            stack.push(i - cw);
        }
        if y + 1 < ch {
            stack.push(i + cw);
        }
    }
    let mut mask: Vec<u8> = outside.iter().map(|&o| (!o) as u8).collect();
    // Bright bits of the table just outside the card (white checks of a tablecloth) may join
    // the card through the one-block ring; an opening of the filled card by a square wider
    // than that ring cuts them off, and the largest piece left is the card.
    preprocess::open_square(&mut mask, cw, ch, (block * 3).div_ceil(4));
    let mut mask = largest_component(&mask, cw, ch);
    // A card is a (rotated) rectangle. A stroke that runs into the card's edge opens the glyph
    // to the outside, and the hole filling above then takes the glyph, and the paper it
    // encloses, for table (seed 6, page 179: a felt-tip loop whose tail touches the edge kept 81
    // ink pixels). The card's convex hull puts them back.
    fill_convex_hull(&mut mask, cw, ch);
    let r = (2.5 * unit).round().max(2.0) as usize;
    for _ in 0..r {
        mask = preprocess::erode3(&mask, cw, ch);
    }
    // Erosion at the crop border: the clamped window keeps border pixels; clear them.
    for y in 0..ch {
        for x in 0..cw {
            if x < r || y < r || x + r >= cw || y + r >= ch {
                mask[y * cw + x] = 0;
            }
        }
    }
    // 2. Per-card binarisation.
    let mut st = vec![0u8; cw * ch];
    for y in 0..ch {
        st[y * cw..(y + 1) * cw].copy_from_slice(&strength[(y0 + y) * w + x0..][..cw]);
    }
    // The strength is blurred over 3×3 before binarising (grain and JPEG noise broke faint
    // strokes; on 2 × 200 synthetic photos, seeds 7 and 6, cards read exactly 52 → 52 of 96
    // and 40 → 47 of 97).
    let st = preprocess::blur121(&st, cw, ch);
    let mut hist = [0u32; 256];
    for (v, &m) in st.iter().zip(&mask) {
        if m != 0 {
            hist[*v as usize] += 1;
        }
    }
    if hist.iter().all(|&c| c == 0) {
        return None;
    }
    // 3. Rulings of a squared or lined card (after binarising, below).
    let (mut mx0, mut my0, mut mx1, mut my1) = (cw, ch, 0, 0);
    for y in 0..ch {
        for x in 0..cw {
            if mask[y * cw + x] != 0 {
                mx0 = mx0.min(x);
                my0 = my0.min(y);
                mx1 = mx1.max(x + 1);
                my1 = my1.max(y + 1);
            }
        }
    }
    if mx1 <= mx0 {
        return None;
    }
    let thin = (5.0 * unit).round().max(5.0) as usize;
    let binarise = |(low, high): (u8, u8)| -> Vec<u8> {
        let ink = preprocess::hysteresis(&st, cw, ch, low, high);
        let mut ink = ink;
        preprocess::close3_in_place(&mut ink, &mut vec![0u8; cw * ch], cw, ch);
        for (v, &m) in ink.iter_mut().zip(&mask) {
            if m == 0 {
                *v = 0;
            }
        }
        rulings::remove_rulings_with(&mut ink, cw, ch, (mx1 - mx0, my1 - my0), 0.6, thin, 3);
        ink
    };
    let speck = (10.0 * unit * unit).max(3.0);
    let total = hist.iter().map(|&c| c as u64).sum::<u64>();
    let first = preprocess::thresholds(&hist, total, preprocess::RELAXED_FLOORS);
    let mut ink = binarise(first);
    // Nothing but specks left: on a squared card the grid can raise the thresholds above a
    // pencil glyph (seed 7, page 158: 47/83 and 65/112, with no ink found on two cards). The
    // card is binarised again with the paper's noise measured on its clean side. Doing so on
    // every card binarised more of the grid and lost more glyphs than it found (seeds 6 and 7:
    // card symbols missed 77 → 90 and 40 → 55).
    if set_pixels(&ink) < speck {
        let clean = preprocess::thresholds_clean_side(&hist, total, preprocess::RELAXED_FLOORS);
        if clean < first {
            ink = binarise(clean);
        }
    }
    // Still nothing: a last try at [`LAST_TRY_SHARE`] of the first thresholds. On a densely
    // squared card the grid widens even the clean side of the histogram, and both thresholds
    // can lie above a faint glyph; lowered, the grid binarises too, but as lines the ruling
    // removal clears, and the glyph is what stays. Only cards that would
    // otherwise be dropped as blank are affected, and the try is kept only when it inks at most
    // [`LAST_TRY_MAX_INK`] of the card: on a blank card it is the paper's grain that binarises,
    // nearly all over.
    if set_pixels(&ink) < speck {
        let lowered = (
            lowered_threshold(first.0, preprocess::RELAXED_FLOORS.0),
            lowered_threshold(first.1, preprocess::RELAXED_FLOORS.1),
        );
        if lowered < first {
            let retry = binarise(lowered);
            if set_pixels(&retry) <= LAST_TRY_MAX_INK * set_pixels(&mask) {
                ink = retry;
            }
        }
    }
    // 4. Components.
    let labels = components::label(&ink, cw, ch);
    let mut rejected = Vec::new();
    let shift = |b: &BBox| {
        BBox::new(
            b.x0 + x0 as u32,
            b.y0 + y0 as u32,
            b.x1 + x0 as u32,
            b.y1 + y0 as u32,
        )
    };
    // Ink hugging the card's outline (its edge or the table showing at it) is not the glyph:
    // a component with most of its pixels within one block of the outline is dropped.
    let inner = {
        let e = preprocess::window_pass(&mask, cw, ch, block, true, true);
        preprocess::window_pass(&e, cw, ch, block, false, true)
    };
    let hugging = segment::on_outline(&labels, &inner);
    let mut groups = Vec::new();
    for (k, c) in labels.components.iter().enumerate() {
        if (c.area as f64) < speck {
            continue;
        }
        if hugging[k] {
            rejected.push(shift(&c.bbox));
            continue;
        }
        groups.push(segment::Group {
            bbox: c.bbox,
            area: c.area as u64,
            members: vec![k as u32 + 1],
        });
    }
    // Strokes of the glyph join; scattered grid fragments and smudges stay apart, and the
    // card's glyph is the group with the most ink.
    let groups = segment::merge_groups(groups, 0.3, None);
    let best_i = (0..groups.len()).max_by_key(|&i| groups[i].area)?;
    let mut keep = vec![false; labels.components.len() + 1];
    for (i, g) in groups.iter().enumerate() {
        if i == best_i {
            for &m in &g.members {
                keep[m as usize] = true;
            }
        } else {
            rejected.push(shift(&g.bbox));
        }
    }
    let bbox = Some(groups[best_i].bbox);
    let b = bbox?;
    let mut out = GrayImage::new(b.width(), b.height());
    for y in b.y0..b.y1 {
        for x in b.x0..b.x1 {
            let l = labels.labels[y as usize * cw + x as usize];
            if l != 0 && keep[l as usize] {
                out.put_pixel(x - b.x0, y - b.y0, image::Luma([255]));
            }
        }
    }
    let kept: Vec<u8> = labels
        .labels
        .iter()
        .map(|&l| (l != 0 && keep[l as usize]) as u8)
        .collect();
    Some(CardGlyph {
        bbox: shift(&b),
        mask: out,
        rejected,
        ink: kept,
        crop: BBox::new(x0 as u32, y0 as u32, x1 as u32, y1 as u32),
    })
}

/// Share of a card's first thresholds used for the last binarisation of a card that gave no
/// glyph. Chosen on seeds 6 and 7 among 0.5–0.8, before the ink limit below was added (cards
/// read exactly 69/77 before; 73/78 at 0.5, 75/78 at 0.6 and 0.7, 74/78 at 0.8; card symbols
/// missed 77/37 → 69/33 at 0.6, extra marks 17/12 → 19/13, 19/12 with the limit); checked on
/// seeds 8 and 9 (photos read exactly 130 → 132 and 135 → 136, with or without the limit).
/// A second try at 0.4 after this one changed nothing on seeds 6 and 7.
pub const LAST_TRY_SHARE: f64 = 0.6;

/// Largest share of a card's pixels the last try may ink. Of the 15 last tries on seeds 6 and 7,
/// 13 inked 3–16 % of their card and one 42 % (seed 6, page 159, read right with it); the 15th
/// inked 78 % and made a false glyph (seed 7, page 51); a blank card with paper grain and JPEG
/// noise (a test) gives 82 %.
pub const LAST_TRY_MAX_INK: f64 = 0.5;

/// The number of set pixels of a binary map.
fn set_pixels(map: &[u8]) -> f64 {
    map.iter().filter(|&&v| v != 0).count() as f64
}

/// `threshold` × [`LAST_TRY_SHARE`], never below `floor`.
fn lowered_threshold(threshold: u8, floor: f64) -> u8 {
    (threshold as f64 * LAST_TRY_SHARE).max(floor) as u8
}

/// Sets every pixel inside the convex hull of the mask's pixels (the hull of each row's first
/// and last pixel, drawn filled).
fn fill_convex_hull(mask: &mut [u8], w: usize, h: usize) {
    let mut ends = Vec::new();
    for (y, row) in mask.chunks_exact(w).enumerate().take(h) {
        if let (Some(a), Some(b)) = (
            row.iter().position(|&m| m != 0),
            row.iter().rposition(|&m| m != 0),
        ) {
            ends.push(Point::new(a as i32, y as i32));
            ends.push(Point::new(b as i32, y as i32));
        }
    }
    let hull = convex_hull(ends);
    if hull.len() < 3 {
        return;
    }
    let mut canvas = GrayImage::new(w as u32, h as u32);
    draw_polygon_mut(&mut canvas, &hull, image::Luma([1]));
    for (m, &c) in mask.iter_mut().zip(canvas.as_raw()) {
        *m |= c;
    }
}

/// The largest (8-connected) component of a binary mask.
fn largest_component(mask: &[u8], w: usize, h: usize) -> Vec<u8> {
    let labels = components::label(mask, w, h);
    let Some(best) = (0..labels.components.len()).max_by_key(|&k| labels.components[k].area) else {
        return vec![0; w * h];
    };
    let best = best as u32 + 1;
    labels.labels.iter().map(|&l| u8::from(l == best)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opening_cuts_a_thin_strip_off_a_square() {
        let (w, h) = (40, 30);
        let mut m = vec![0u8; w * h];
        for y in 5..25 {
            for x in 5..25 {
                m[y * w + x] = 1;
            }
        }
        // A 4-px strip leaving the square to the right.
        for y in 12..16 {
            for x in 25..38 {
                m[y * w + x] = 1;
            }
        }
        preprocess::open_square(&mut m, w, h, 3);
        assert_eq!(m[14 * w + 32], 0, "the strip is cut off");
        assert_eq!(m[14 * w + 14], 1, "the square stays");
        assert_eq!(m[5 * w + 5], 1, "square corners survive a square opening");
        let kept = m.iter().filter(|&&v| v != 0).count();
        assert_eq!(kept, 400);
    }

    #[test]
    fn largest_component_keeps_only_the_biggest() {
        let (w, h) = (10, 4);
        let mut m = vec![0u8; w * h];
        m[0] = 1;
        for x in 4..9 {
            m[2 * w + x] = 1;
        }
        let l = largest_component(&m, w, h);
        assert_eq!(l[0], 0);
        assert_eq!(l.iter().filter(|&&v| v != 0).count(), 5);
    }
}
