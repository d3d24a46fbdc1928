//! Reading a photo of cards: each card the layout found is redone at pixel resolution, and
//! gives one glyph, or one per card when it is several cards pushed together.
//!
//! The layout finds cards as block regions; a block-level interior (the region eroded by one
//! block, itself already short of the edge blocks) loses two blocks per side, which on a small
//! card clips the glyph. So each card is redone at pixel level:
//!
//! 1. **Card pixels** ([`card_mask`]): within the card's region dilated by one block, pixels
//!    brighter than the midpoint between the table level and the card level; the 4-connected
//!    piece of those overlapping the region most, holes filled (the ink on the card is a hole
//!    of its bright paper), eroded by `max(2, 2.5·u)` px so the card's anti-aliased edge and
//!    the table never count as ink. Before that, the bright pixels are closed (a square of
//!    `max(2, 1.5·u)` px radius): the grid of a squared card, when darker than the midpoint,
//!    would cut the card into cells, one of which would be taken for the card. A card less than
//!    20 levels brighter than the table (a pastel card on a tablecloth's white checks) is taken
//!    as its block region instead, which the layout has already cut free of the table. Bright
//!    table bits that join the card through the one-block ring (white checks of a tablecloth)
//!    are cut off by an opening with a square of ¾ block radius. Then the card is its convex
//!    hull: a stroke running into the card's edge opens the glyph to the outside, and the hole
//!    filling would take the glyph and the paper inside a loop for table.
//! 2. **Per-card binarisation** ([`binarise_card`]) of the strength blurred over 3×3
//!    (`filters::binomial`): the hysteresis thresholds come from the histogram of the card's
//!    own pixels (a gridded card next to a plain one does not raise the plain card's
//!    thresholds, and a faint pencil card keeps its strokes). A card that gives only specks is
//!    binarised again with the paper's noise measured on the clean side of its histogram, and if
//!    still blank, once more at [`LAST_TRY_SHARE`] of its first thresholds: the grid of a densely
//!    squared card can hold both thresholds above a pencil glyph.
//! 3. **Rulings** of a squared or lined card are removed: thin (≤ `max(5, 5·u)` px) lines
//!    across ≥ 60 % of the card, and only where at least 3 parallel ones are found (a single
//!    long straight line is the arrow's shaft).
//! 4. **The glyph** ([`glyph_on_card`]): solid blobs reaching in from the card's outline (a
//!    shadow cast on it, table the card mask took in) cut out, so that a stroke running into
//!    one does not carry it into the glyph ([`without_edge_blobs`]); specks dropped, and ink
//!    lying mostly within one block of the card's outline (its edge, or table showing at it)
//!    dropped; the rest grouped by gaps
//!    (as on crops), and the group with the most ink is the card's glyph. No "long thin" rule:
//!    the pixel mask keeps the card's edge out, and a pencil shaft is long and thin.
//! 5. **Cards pushed together** are one region for the layout, each card still holding its
//!    arrow. In step 4 another group of a region's ink is a glyph of its own when it is nearly
//!    as large as the main glyph and holds a good share of its ink ([`ALONE`]: a detached head
//!    or a stray mark is not). A region of at least [`SEVERAL_CARDS_AREA`] times the median
//!    region's area (or any, when the layout found one or two) may be several cards: the
//!    seams where they meet are looked for and taken out of its ink before step 4
//!    (`crate::seams`), and where there are seams the limits are looser ([`SEAMED`]). The
//!    glyphs of a region are put in reading order by its box cut into one cell per glyph.
//!    Seams are not looked for on cards lying apart (regions of one size): there they would
//!    cut the shaft of an arrow drawn up to a small card's edge.
//! 6. **Saying that cards touch** ([`Page::cards_touch`]): a region with seams, a region that
//!    gave several glyphs, a region of at least [`SEVERAL_CARDS_AREA`] times the median one
//!    (on a page of three or more), or a region the layout saw as cards pushed together and did
//!    not read (`Layout::merged_cards`). Many arrows of cards pushed together are still missed or
//!    misread, so the reading asks to lay the cards apart.
//! 7. **Cards the layout did not find** ([`Page::unfound_cards`], `crate::unfound`): places in
//!    the rows where a card of the others' size stands out from the table by its edges but not
//!    by its brightness. Not looked for on a patterned table.

use crate::filters::binomial::blur121;
use crate::filters::components::{Labels, label};
use crate::filters::extrema::{max_filter, min_filter};
use crate::filters::flood::{fill_holes, label4};
use crate::filters::hysteresis::hysteresis;
use crate::filters::morphology::{close3_in_place, dilate3, erode_square, open_square};
use crate::filters::transpose::transpose;
use crate::layout::Card;
use crate::look::FirstLook;
use crate::page::{Page, found_page};
use crate::plane::Plane;
use crate::preprocess::binarise::{RELAXED_FLOORS, thresholds, thresholds_clean_side};
use crate::rulings::remove_rulings_with;
use crate::seams::remove_seams;
use crate::segment::{Group, merge_groups, on_outline};
use crate::unfound::unfound_cards;
use hpl_core::{BBox, LayoutMode};
use image::{GrayImage, RgbImage};
use imageproc::drawing::draw_polygon_mut;
use imageproc::geometry::convex_hull;
use imageproc::point::Point;

/// Share of a card's first thresholds used for the last binarisation of a card that gives no
/// glyph: low enough for a faint glyph under a dense grid, high enough that the paper's grain
/// stays below it.
pub(crate) const LAST_TRY_SHARE: f64 = 0.6;

/// Largest share of a card's pixels the last try may ink: on a blank card with paper grain and
/// JPEG noise the lowered thresholds ink most of it (about four fifths), where a glyph with the
/// card's grid inks well under half.
pub(crate) const LAST_TRY_MAX_INK: f64 = 0.5;

/// Reads the cards of a photo: each card's glyph, in reading order of the cards.
pub(crate) fn read_cards(rgb: &RgbImage, look: &FirstLook) -> Page {
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    let mut ink = Plane::new(w, h, 0u8);
    let mut rejected = Vec::new();
    let mut found = Vec::new();
    let mut blank_cards = Vec::new();
    let mut cards_touch = look.layout.merged_cards;
    let large = larger_than_one_card(&look.layout.cards);
    for (card, large) in look.layout.cards.iter().zip(large) {
        // A region much larger than the others is cards pushed together; on a page of one or
        // two regions the cards may all be one region, or two rows.
        let several = large || look.layout.cards.len() <= 2;
        cards_touch |= large;
        let strength = &look.strength.strength;
        let block = look.strength.blocks.block;
        let Some(cg) = card_glyph(rgb, strength, card, block, look.unit, several) else {
            blank_cards.push(card.bbox);
            continue;
        };
        let (cx, cy) = (cg.crop.x0 as usize, cg.crop.y0 as usize);
        for (y, row) in cg.ink.rows().enumerate() {
            for (o, &v) in ink.row_mut(cy + y)[cx..].iter_mut().zip(row) {
                if v != 0 {
                    *o = 1;
                }
            }
        }
        rejected.extend(cg.rejected.iter().copied());
        cards_touch |= cg.seamed || cg.glyphs.len() > 1;
        let order_boxes = split_along(card.bbox, &cg.glyphs);
        for ((bbox, mask), order_box) in cg.glyphs.into_iter().zip(order_boxes) {
            found.push((order_box, bbox, mask));
        }
    }
    let mut page = found_page(LayoutMode::Cards, found, &ink, rejected);
    // On a patterned table the checks and stripes have edges as straight as a card's: the
    // reading says there that cards may be unfound, without pointing at places.
    if !look.layout.busy_table {
        let block = look.strength.blocks.block;
        page.unfound_cards = unfound_cards(rgb, &look.layout.cards, block);
    }
    page.busy_table = look.layout.busy_table;
    page.blank_cards = blank_cards;
    page.cards_touch = cards_touch;
    page
}

/// The glyph of one card, or the glyphs of cards pushed together into one region.
pub(crate) struct CardGlyph {
    /// Each glyph's working-image box and tight mask (255 = ink), the card's main glyph first.
    pub glyphs: Vec<(BBox, GrayImage)>,
    /// Rejected marks (working-image boxes).
    pub rejected: Vec<BBox>,
    /// The glyphs' ink over the card's crop (1 = ink).
    pub ink: Plane<u8>,
    /// The crop (working-image box) that `ink` covers.
    pub crop: BBox,
    /// Whether seams where cards meet were found and taken out of the region's ink.
    pub seamed: bool,
}

/// A card region this many times the median one's area may be several cards pushed together.
pub(crate) const SEVERAL_CARDS_AREA: f64 = 1.6;

/// Which card regions are larger than one card, and so several cards pushed together: those of
/// at least [`SEVERAL_CARDS_AREA`] times the median region's area, on a page of three regions or
/// more (the median of one or two regions says nothing of a card's size). Cards lying apart
/// are regions of one size.
fn larger_than_one_card(cards: &[Card]) -> Vec<bool> {
    let areas: Vec<usize> = cards.iter().map(|c| c.region.count_set()).collect();
    let mut sorted = areas.clone();
    sorted.sort_unstable();
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0) as f64;
    areas
        .iter()
        .map(|&a| cards.len() >= 3 && a as f64 >= SEVERAL_CARDS_AREA * median)
        .collect()
}

/// Extracts the glyph of `card` (its maps in blocks of `block` px) from the photo and its ink
/// strength; `None` when the card holds no ink. `unit` is the photo's long side / 1600. When
/// the card region may be `several` cards pushed together, the seams where they meet are
/// taken out of its ink, and each card's arrow is read.
pub(crate) fn card_glyph(
    rgb: &RgbImage,
    strength: &Plane<u8>,
    card: &Card,
    block: usize,
    unit: f64,
    several: bool,
) -> Option<CardGlyph> {
    let near = dilate3(&card.region);
    let crop = card_crop(&near, block, rgb)?;
    let mask = card_mask(rgb, card, &near, crop, block, unit)?;
    let (x0, y0) = (crop.x0 as usize, crop.y0 as usize);
    let st = blur121(&strength.crop(x0, y0, crop.width() as usize, crop.height() as usize));
    let ink = binarise_card(&st, &mask, unit)?;
    if !several {
        return glyph_on_card(&ink, &mask, block, unit, crop, &ALONE);
    }
    // Cards pushed together are one region: the seams where they meet are not ink.
    let Some((seamless, seams)) = remove_seams(&ink, &mask, block) else {
        return glyph_on_card(&ink, &mask, block, unit, crop, &ALONE);
    };
    // Seams that took all the ink were the card's own marks after all.
    let Some(mut cg) = glyph_on_card(&seamless, &mask, block, unit, crop, &SEAMED) else {
        return glyph_on_card(&ink, &mask, block, unit, crop, &ALONE);
    };
    cg.seamed = true;
    cg.rejected.extend(seams.iter().map(|b| {
        BBox::new(
            b.x0 + crop.x0,
            b.y0 + crop.y0,
            b.x1 + crop.x0,
            b.y1 + crop.y0,
        )
    }));
    Some(cg)
}

/// The working-image box of the blocks set in `near` (the card's region dilated by one block),
/// clipped to the photo; `None` when it is smaller than 4 px either way.
fn card_crop(near: &Plane<u8>, block: usize, rgb: &RgbImage) -> Option<BBox> {
    let (bx0, by0, bx1, by1) = near.bounds(|&v| v != 0)?;
    let (x0, y0) = (bx0 * block, by0 * block);
    let x1 = (bx1 * block).min(rgb.width() as usize);
    let y1 = (by1 * block).min(rgb.height() as usize);
    if x1 - x0 < 4 || y1 - y0 < 4 {
        return None;
    }
    Some(BBox::new(x0 as u32, y0 as u32, x1 as u32, y1 as u32))
}

/// Step 1: the card's own pixels within `crop` (1 = card), short of its edge (see the module
/// docs); `None` when no bright piece overlaps the card's region.
fn card_mask(
    rgb: &RgbImage,
    card: &Card,
    near: &Plane<u8>,
    crop: BBox,
    block: usize,
    unit: f64,
) -> Option<Plane<u8>> {
    let (bright, core) = bright_pixels(rgb, card, near, crop, block, unit);
    let piece = best_overlap(&bright, &core)?;
    let mut mask = fill_holes(&piece);
    // Bright bits of the table just outside the card (white checks of a tablecloth) may join
    // the card through the one-block ring; an opening of the filled card by a square wider
    // than that ring cuts them off, and the largest piece left is the card.
    open_square(&mut mask, (block * 3).div_ceil(4));
    let mut mask = largest_component(&mask);
    // A card is a (rotated) rectangle. A stroke that runs into the card's edge opens the glyph
    // to the outside, and the hole filling above then takes the glyph, and the paper it
    // encloses, for table; the card's convex hull puts them back.
    fill_convex_hull(&mut mask);
    // Eroded so that the card's anti-aliased edge never counts as ink (and to nothing within
    // that distance of the crop's border).
    let r = (2.5 * unit).round().max(2.0) as usize;
    Some(erode_square(&mask, r))
}

/// The crop's bright pixels (brighter than the midpoint between the table and the card), and
/// its pixels in the card's block region (`core`). A card hardly brighter than the table (a
/// pastel card on white checks) cannot be told from it pixel by pixel: its block region stands
/// for its bright pixels.
fn bright_pixels(
    rgb: &RgbImage,
    card: &Card,
    near: &Plane<u8>,
    crop: BBox,
    block: usize,
    unit: f64,
) -> (Plane<u8>, Plane<bool>) {
    let (x0, y0) = (crop.x0 as usize, crop.y0 as usize);
    let (cw, ch) = (crop.width() as usize, crop.height() as usize);
    let t = card.table + 0.5 * (card.level - card.table);
    let clear = card.level - card.table >= 20.0;
    let block_of = |x: usize, y: usize| ((x0 + x) / block, (y0 + y) / block);
    let mut bright = Plane::new(cw, ch, 0u8);
    let mut core = Plane::new(cw, ch, false);
    for y in 0..ch {
        for x in 0..cw {
            let b = block_of(x, y);
            if near[b] == 0 {
                continue;
            }
            let p = rgb.get_pixel((x0 + x) as u32, (y0 + y) as u32).0;
            let l = (p[0] as f64 + 2.0 * p[1] as f64 + p[2] as f64) / 4.0;
            let in_region = card.region[b] != 0;
            if (clear && l >= t) || (!clear && in_region) {
                bright[(x, y)] = 1;
            }
            core[(x, y)] = in_region;
        }
    }
    // Rulings and grid lines printed on the card, and its ink, are darker than the midpoint and
    // would cut the bright area into cells. A closing bridges dark lines up to `2·bridge` px
    // wide without moving the card's outline.
    if clear {
        let bridge = (1.5 * unit).round().max(2.0) as usize;
        let closed = min_filter(&max_filter(&bright, bridge), bridge);
        bright = Plane::from_fn(cw, ch, |x, y| closed[(x, y)] & near[block_of(x, y)]);
    }
    (bright, core)
}

/// The 4-connected piece of `bright` overlapping `core` most (the first of equals), as a mask;
/// `None` when none overlaps it.
fn best_overlap(bright: &Plane<u8>, core: &Plane<bool>) -> Option<Plane<u8>> {
    let (labels, count) = label4(bright);
    let mut overlap = vec![0usize; count as usize + 1];
    for (&l, &c) in labels.as_slice().iter().zip(core.as_slice()) {
        overlap[l as usize] += usize::from(c);
    }
    let mut best = (0u32, 0usize);
    for (l, &o) in overlap.iter().enumerate().skip(1) {
        if o > best.1 {
            best = (l as u32, o);
        }
    }
    (best.0 != 0).then(|| labels.map(|&l| u8::from(l == best.0)))
}

/// Steps 2 and 3: the card's ink (1 = ink) from its blurred strength `st` over the card's
/// `mask`, rulings removed; thresholds from the card's own histogram, lowered when they leave
/// the card blank (see the module docs). `None` when the mask holds no pixel.
fn binarise_card(st: &Plane<u8>, mask: &Plane<u8>, unit: f64) -> Option<Plane<u8>> {
    let mut hist = [0u32; 256];
    for (&v, &m) in st.as_slice().iter().zip(mask.as_slice()) {
        if m != 0 {
            hist[v as usize] += 1;
        }
    }
    if hist.iter().all(|&c| c == 0) {
        return None;
    }
    let (mx0, my0, mx1, my1) = mask.bounds(|&m| m != 0)?;
    let thin = (5.0 * unit).round().max(5.0) as usize;
    let binarise = |(low, high): (u8, u8)| -> Plane<u8> {
        let mut ink = hysteresis(st, low, high);
        let (w, h) = st.dimensions();
        close3_in_place(&mut ink, &mut Plane::new(w, h, 0));
        for (v, &m) in ink.as_mut_slice().iter_mut().zip(mask.as_slice()) {
            if m == 0 {
                *v = 0;
            }
        }
        remove_rulings_with(&mut ink, (mx1 - mx0, my1 - my0), 0.6, thin, 3);
        ink
    };
    let speck = speck_area(unit);
    let total = hist.iter().map(|&c| c as u64).sum::<u64>();
    let first = thresholds(&hist, total, RELAXED_FLOORS);
    let mut ink = binarise(first);
    // Nothing but specks left: on a squared card the grid can raise the thresholds above a
    // pencil glyph. The card is binarised again with the paper's noise measured on its clean
    // side (doing so on every card binarises more of the grid and loses more glyphs than it
    // finds).
    if (ink.count_set() as f64) < speck {
        let clean = thresholds_clean_side(&hist, total, RELAXED_FLOORS);
        if clean < first {
            ink = binarise(clean);
        }
    }
    // Still nothing: a last try at [`LAST_TRY_SHARE`] of the first thresholds. On a densely
    // squared card the grid widens even the clean side of the histogram, and both thresholds
    // can lie above a faint glyph; lowered, the grid binarises too, but as lines the ruling
    // removal clears, and the glyph is what stays. Only cards that would otherwise be dropped
    // as blank are affected, and the try is kept only when it inks at most
    // [`LAST_TRY_MAX_INK`] of the card: on a blank card it is the paper's grain that
    // binarises, nearly all over.
    if (ink.count_set() as f64) < speck {
        let lowered = (
            lowered_threshold(first.0, RELAXED_FLOORS.0),
            lowered_threshold(first.1, RELAXED_FLOORS.1),
        );
        if lowered < first {
            let retry = binarise(lowered);
            if retry.count_set() as f64 <= LAST_TRY_MAX_INK * mask.count_set() as f64 {
                ink = retry;
            }
        }
    }
    Some(ink)
}

/// The area below which a mark is a speck.
fn speck_area(unit: f64) -> f64 {
    (10.0 * unit * unit).max(3.0)
}

/// `threshold` × [`LAST_TRY_SHARE`], never below `floor`.
fn lowered_threshold(threshold: u8, floor: f64) -> u8 {
    (threshold as f64 * LAST_TRY_SHARE).max(floor) as u8
}

/// Step 4: the card's glyph among the marks of its `ink`, in the working image (the card's
/// crop is `crop`); `None` when no mark is left. Other groups as like the main glyph as
/// `another` says are glyphs too (of cards pushed into the same region).
fn glyph_on_card(
    ink: &Plane<u8>,
    mask: &Plane<u8>,
    block: usize,
    unit: f64,
    crop: BBox,
    another: &AnotherGlyph,
) -> Option<CardGlyph> {
    let shift = |b: &BBox| {
        BBox::new(
            b.x0 + crop.x0,
            b.y0 + crop.y0,
            b.x1 + crop.x0,
            b.y1 + crop.y0,
        )
    };
    // What the blob cut takes out is shown as ignored.
    let kept = without_edge_blobs(ink, mask, block);
    let cut = Plane::from_fn(ink.width(), ink.height(), |x, y| {
        u8::from(ink[(x, y)] != 0 && kept[(x, y)] == 0)
    });
    let mut rejected: Vec<BBox> = label(&cut)
        .components
        .iter()
        .map(|c| shift(&c.bbox))
        .collect();
    let ink = &kept;
    let labels = label(ink);
    // Ink hugging the card's outline (its edge or the table showing at it) is not the glyph:
    // a component with most of its pixels within one block of the outline is dropped.
    let hugging = on_outline(&labels, &erode_square(mask, block));
    let speck = speck_area(unit);
    let mut groups = Vec::new();
    for (k, c) in labels.components.iter().enumerate() {
        if (c.area as f64) < speck {
            continue;
        }
        if hugging[k] {
            rejected.push(shift(&c.bbox));
            continue;
        }
        groups.push(Group {
            bbox: c.bbox,
            area: c.area as u64,
            members: vec![k as u32 + 1],
        });
    }
    // Strokes of the glyph join; scattered grid fragments and smudges stay apart, and the
    // card's glyph is the group with the most ink (the last of equals).
    let groups = merge_groups(groups, 0.3, None);
    let best = (0..groups.len()).max_by_key(|&i| groups[i].area)?;
    let mut chosen = vec![best];
    for (i, g) in groups.iter().enumerate() {
        if i != best && is_another_cards_glyph(g, &groups[best], another) {
            chosen.push(i);
        } else if i != best {
            rejected.push(shift(&g.bbox));
        }
    }
    let mut keep_any = vec![false; labels.components.len() + 1];
    let glyphs = chosen
        .iter()
        .map(|&i| {
            let mut keep = vec![false; labels.components.len() + 1];
            for &m in &groups[i].members {
                keep[m as usize] = true;
                keep_any[m as usize] = true;
            }
            let b = groups[i].bbox;
            (shift(&b), kept_mask(&labels, &keep, b))
        })
        .collect();
    Some(CardGlyph {
        glyphs,
        rejected,
        ink: labels
            .labels
            .map(|&l| u8::from(l != 0 && keep_any[l as usize])),
        crop,
        seamed: false,
    })
}

/// How like the main glyph of a card region another group of its ink must be to be read as a
/// glyph of its own (see [`is_another_cards_glyph`]).
struct AnotherGlyph {
    /// Share of the main glyph's size (its box's longer side) the group must reach.
    size: f64,
    /// Share of the main glyph's ink the group must hold.
    ink: f64,
}

/// A region with no seams (or not looked at for them): most likely one card, whose glyph's
/// detached pieces and stray marks must stay out, so another glyph must be nearly as large as
/// the main one and hold a good share of its ink.
const ALONE: AnotherGlyph = AnotherGlyph {
    size: 0.6,
    ink: 0.25,
};

/// A region whose seams show that cards meet in it: each holds an arrow, and a thin ballpoint
/// arrow beside a thick felt-tip one holds a tenth of its ink.
const SEAMED: AnotherGlyph = AnotherGlyph {
    size: 0.5,
    ink: 0.08,
};

/// Whether `group`, on the card whose main glyph (the group with the most ink) is `main`, is
/// the glyph of another card: cards pushed edge to edge, or one lying over the next, are one
/// bright region, each still holding its own arrow. It must reach `like`'s shares of the main
/// glyph's size and ink (a stray mark or a speck of grid does not), and not be a line (the
/// edge of a card lying on this one).
fn is_another_cards_glyph(group: &Group, main: &Group, like: &AnotherGlyph) -> bool {
    let size = |g: &Group| g.bbox.width().max(g.bbox.height()) as f64;
    let short = group.bbox.width().min(group.bbox.height()) as f64;
    size(group) >= like.size * size(main)
        && group.area as f64 >= like.ink * main.area as f64
        && short >= 0.1 * size(group)
}

/// The boxes the glyphs of one card region are put in reading order by: the card's box when
/// it holds one glyph; for cards pushed together, the region's box cut into one cell per
/// glyph, so that each glyph is ordered as the card it is on. The glyphs are taken in rows
/// (a centre more than [`ROW_STEP`] glyph heights below its row's starts the next), the box is
/// cut between rows and, within a row, between neighbouring glyphs.
fn split_along(card: BBox, glyphs: &[(BBox, GrayImage)]) -> Vec<BBox> {
    if glyphs.len() < 2 {
        return vec![card; glyphs.len()];
    }
    let centre = |i: usize| glyphs[i].0.center();
    let mut heights: Vec<u32> = glyphs.iter().map(|(b, _)| b.height()).collect();
    heights.sort_unstable();
    let height = heights[heights.len() / 2] as f64;
    let mut by_y: Vec<usize> = (0..glyphs.len()).collect();
    by_y.sort_by(|&a, &b| centre(a).1.total_cmp(&centre(b).1));
    let mut rows: Vec<Vec<usize>> = Vec::new();
    for i in by_y {
        match rows.last_mut() {
            Some(row) if centre(i).1 - mean_y(row, &centre) <= ROW_STEP * height => row.push(i),
            _ => rows.push(vec![i]),
        }
    }
    // A cut halfway between two centres, as a pixel of the card's box.
    let cut = |a: f64, b: f64| ((a + b) / 2.0).round().max(0.0) as u32;
    let mut boxes = vec![card; glyphs.len()];
    for (r, row) in rows.iter().enumerate() {
        let y0 = if r == 0 {
            card.y0
        } else {
            cut(mean_y(&rows[r - 1], &centre), mean_y(row, &centre))
        };
        let y1 = if r + 1 == rows.len() {
            card.y1
        } else {
            cut(mean_y(row, &centre), mean_y(&rows[r + 1], &centre))
        };
        let mut row = row.clone();
        row.sort_by(|&a, &b| centre(a).0.total_cmp(&centre(b).0));
        for (k, &i) in row.iter().enumerate() {
            let x0 = if k == 0 {
                card.x0
            } else {
                cut(centre(row[k - 1]).0, centre(i).0)
            };
            let x1 = if k + 1 == row.len() {
                card.x1
            } else {
                cut(centre(i).0, centre(row[k + 1]).0)
            };
            boxes[i] = BBox::new(x0, y0, x1.max(x0 + 1), y1.max(y0 + 1));
        }
    }
    boxes
}

/// How far below its row's centre line, in glyph heights, a glyph's centre starts the next row
/// of cards in a region of cards pushed together: rows of cards lie a card's height apart,
/// well over a glyph's.
const ROW_STEP: f64 = 0.6;

/// The mean `y` of the centres of the glyphs `row` (their indices) by `centre`.
fn mean_y(row: &[usize], centre: &impl Fn(usize) -> (f64, f64)) -> f64 {
    row.iter().map(|&i| centre(i).1).sum::<f64>() / row.len() as f64
}

/// The card's ink without the solid patches that reach into it from its outline: a shadow
/// cast on the card, or table showing where the card's pixels were not told from it, binarise
/// as broad blobs, and a stroke running into one would carry the blob into the glyph. A blob
/// is what an opening by a square of side two strokes and a pixel leaves (the strokes, as
/// thick as the card's typical run of ink, vanish); those of its pieces that come within one
/// block of the card's outline and cover at least 16 strokes squared are cut out, with a
/// pixel's rim. A filled head away from the edge, or smaller, stays. A cut that would leave
/// the card no ink longer than a stub is not made: the card's edge rules then decide.
fn without_edge_blobs(ink: &Plane<u8>, mask: &Plane<u8>, block: usize) -> Plane<u8> {
    let Some(stroke) = stroke_width(ink) else {
        return ink.clone();
    };
    let mut solid = ink.clone();
    open_square(&mut solid, stroke);
    let inner = erode_square(mask, block);
    let pieces = label(&solid);
    let mut reaches_edge = vec![false; pieces.components.len() + 1];
    for (&l, (&m, &i)) in pieces
        .labels
        .as_slice()
        .iter()
        .zip(mask.as_slice().iter().zip(inner.as_slice()))
    {
        if l != 0 && m != 0 && i == 0 {
            reaches_edge[l as usize] = true;
        }
    }
    for (k, c) in pieces.components.iter().enumerate() {
        if (c.area as usize) < 16 * stroke * stroke {
            reaches_edge[k + 1] = false;
        }
    }
    if !reaches_edge.iter().any(|&r| r) {
        return ink.clone();
    }
    let cut = dilate3(
        &pieces
            .labels
            .map(|&l| u8::from(l != 0 && reaches_edge[l as usize])),
    );
    let left = Plane::from_fn(ink.width(), ink.height(), |x, y| {
        u8::from(ink[(x, y)] != 0 && cut[(x, y)] == 0)
    });
    // Stubs of strokes that ran into a blob, too short to be a glyph's, go with it: on a sheet
    // half in shadow that was taken for a card, they would be its "glyph".
    let near_cut = dilate3(&cut);
    let remnants = label(&left);
    let mut stub = vec![false; remnants.components.len() + 1];
    for (k, c) in remnants.components.iter().enumerate() {
        stub[k + 1] = (c.bbox.width().max(c.bbox.height()) as usize) < 4 * stroke;
    }
    let mut touches = vec![false; stub.len()];
    for (&l, &n) in remnants.labels.as_slice().iter().zip(near_cut.as_slice()) {
        if l != 0 && n != 0 {
            touches[l as usize] = true;
        }
    }
    let kept = remnants
        .labels
        .map(|&l| u8::from(l != 0 && !(stub[l as usize] && touches[l as usize])));
    if kept.count_set() == 0 {
        return ink.clone();
    }
    kept
}

/// The typical thickness of the ink in pixels: over its pixels, the 30th percentile of the
/// shorter of the horizontal and vertical runs through each (low, so that a blob's pixels do
/// not raise it); `None` without ink.
fn stroke_width(ink: &Plane<u8>) -> Option<usize> {
    let across = run_lengths(ink);
    let down = run_lengths(&transpose(ink));
    let mut thickness: Vec<u16> = ink
        .as_slice()
        .iter()
        .enumerate()
        .filter(|(_, v)| **v != 0)
        .map(|(i, _)| {
            let (x, y) = (i % ink.width(), i / ink.width());
            across[(x, y)].min(down[(y, x)])
        })
        .collect();
    if thickness.is_empty() {
        return None;
    }
    let at = thickness.len() * 3 / 10;
    Some(*thickness.select_nth_unstable(at).1 as usize)
}

/// At each set pixel, the length of the horizontal run of set pixels through it (0 elsewhere).
fn run_lengths(ink: &Plane<u8>) -> Plane<u16> {
    let (w, h) = ink.dimensions();
    let mut out = Plane::new(w, h, 0u16);
    for (row, lengths) in ink.rows().zip(out.rows_mut()) {
        let mut x = 0;
        while x < w {
            let start = x;
            while x < w && row[x] != 0 {
                x += 1;
            }
            let len = (x - start).min(u16::MAX as usize) as u16;
            lengths[start..x].fill(len);
            x += usize::from(x == start);
        }
    }
    out
}

/// The tight mask (255 = ink) over box `b` of the labels `keep` holds.
fn kept_mask(labels: &Labels, keep: &[bool], b: BBox) -> GrayImage {
    let mut out = GrayImage::new(b.width(), b.height());
    for y in b.y0..b.y1 {
        for x in b.x0..b.x1 {
            let l = labels.labels[(x as usize, y as usize)];
            if l != 0 && keep[l as usize] {
                out.put_pixel(x - b.x0, y - b.y0, image::Luma([255]));
            }
        }
    }
    out
}

/// Sets every pixel inside the convex hull of the mask's pixels (the hull of each row's first
/// and last pixel, drawn filled).
fn fill_convex_hull(mask: &mut Plane<u8>) {
    let mut ends = Vec::new();
    for (y, row) in mask.rows().enumerate() {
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
    let (w, h) = mask.dimensions();
    let mut canvas = GrayImage::new(w as u32, h as u32);
    draw_polygon_mut(&mut canvas, &hull, image::Luma([1]));
    for (m, &c) in mask.as_mut_slice().iter_mut().zip(canvas.as_raw()) {
        *m |= c;
    }
}

/// The largest (8-connected) component of a binary mask (the last of equals).
fn largest_component(mask: &Plane<u8>) -> Plane<u8> {
    let labels = label(mask);
    let Some(best) = (0..labels.components.len()).max_by_key(|&k| labels.components[k].area) else {
        return mask.map(|_| 0);
    };
    let best = best as u32 + 1;
    labels.labels.map(|&l| u8::from(l == best))
}

#[cfg(test)]
mod tests {

    /// Glyph boxes with empty masks, for the reading order of a region.
    fn glyphs_at(boxes: &[BBox]) -> Vec<(BBox, GrayImage)> {
        boxes.iter().map(|&b| (b, GrayImage::new(1, 1))).collect()
    }

    #[test]
    fn a_region_of_two_rows_of_cards_is_read_row_by_row() {
        // Four cards pushed into one region, two rows of two, each right glyph drawn a little
        // higher than its left neighbour: the order is top-left, top-right, bottom-left,
        // bottom-right, not by height alone.
        let region = BBox::new(0, 0, 400, 560);
        let glyphs = glyphs_at(&[
            BBox::new(260, 330, 340, 460),
            BBox::new(60, 80, 150, 200),
            BBox::new(50, 350, 140, 460),
            BBox::new(250, 60, 330, 190),
        ]);
        let boxes = split_along(region, &glyphs);
        let order: Vec<usize> = crate::order::reading_order(&boxes)
            .into_iter()
            .map(|(i, _)| i)
            .collect();
        assert_eq!(order, vec![1, 3, 2, 0], "{boxes:?}");
    }

    #[test]
    fn one_glyph_is_ordered_by_its_card() {
        let card = BBox::new(10, 20, 110, 160);
        assert_eq!(
            split_along(card, &glyphs_at(&[BBox::new(30, 40, 90, 140)])),
            vec![card]
        );
    }

    use super::*;

    #[test]
    fn largest_component_keeps_only_the_biggest() {
        let m = Plane::from_fn(10, 4, |x, y| {
            u8::from((x, y) == (0, 0) || y == 2 && (4..9).contains(&x))
        });
        let l = largest_component(&m);
        assert_eq!(l[(0, 0)], 0);
        assert_eq!(l.count_set(), 5);
    }

    #[test]
    fn a_blob_reaching_in_from_the_edge_is_cut_and_the_glyph_kept() {
        // A 120 × 100 crop, the card's mask short of its border by 2 px; a shaft with a
        // filled head in the middle, and a shadow blob in the bottom-left corner that a
        // second stroke runs into.
        let inside = |x: usize, y: usize, (x0, x1): (usize, usize), (y0, y1): (usize, usize)| {
            (x0..x1).contains(&x) && (y0..y1).contains(&y)
        };
        let mask = Plane::from_fn(120, 100, |x, y| u8::from(inside(x, y, (2, 118), (2, 98))));
        let ink = Plane::from_fn(120, 100, |x, y| {
            u8::from(
                inside(x, y, (60, 63), (20, 80))
                    || inside(x, y, (55, 68), (15, 28))
                    || inside(x, y, (2, 22), (82, 98))
                    || inside(x, y, (12, 15), (40, 85)),
            )
        });
        assert_eq!(stroke_width(&ink), Some(3));
        let cut = without_edge_blobs(&ink, &mask, 8);
        assert_eq!(cut[(10, 90)], 0, "the blob goes");
        assert_eq!(cut[(61, 20)], 1, "the filled head away from the edge stays");
        assert_eq!(cut[(61, 50)], 1, "the shaft stays");
        assert_eq!(cut[(13, 50)], 1, "the stroke that ran into the blob stays");
        // Without the blob nothing changes.
        let clean = Plane::from_fn(120, 100, |x, y| {
            u8::from(inside(x, y, (60, 63), (20, 80)) || inside(x, y, (55, 68), (15, 28)))
        });
        assert_eq!(
            without_edge_blobs(&clean, &mask, 8).as_slice(),
            clean.as_slice()
        );
        // A filled head by the edge, smaller than a blob, stays too.
        let by_edge = Plane::from_fn(120, 100, |x, y| {
            u8::from(inside(x, y, (60, 63), (10, 80)) || inside(x, y, (55, 66), (3, 14)))
        });
        assert_eq!(
            without_edge_blobs(&by_edge, &mask, 8).as_slice(),
            by_edge.as_slice()
        );
        assert_eq!(stroke_width(&Plane::new(5, 5, 0u8)), None);
    }

    #[test]
    fn run_lengths_are_each_pixels_row_run() {
        let m = Plane::from_vec(7, 1, vec![1, 1, 0, 1, 1, 1, 0]);
        assert_eq!(run_lengths(&m).into_vec(), vec![2, 2, 0, 3, 3, 3, 0]);
    }

    #[test]
    fn the_convex_hull_fills_a_notch() {
        // A square with a notch cut into its right side: the hull closes the notch.
        let mut m = Plane::from_fn(20, 20, |x, y| {
            u8::from(
                (2..18).contains(&x) && (2..18).contains(&y) && !(x >= 12 && (8..12).contains(&y)),
            )
        });
        fill_convex_hull(&mut m);
        assert_eq!(m[(15, 10)], 1);
        assert_eq!(m[(19, 10)], 0);
    }
}
