//! Cards the layout did not find: a place in the rows of cards where a card of the same size
//! lies.
//!
//! The layout finds a card by its brightness: a card not clearly brighter than the table (a
//! grey card on a grey table, a card in a shadow, a yellow card on light wood) is not found, and
//! without this check its arrow would be missing from the program with nothing said. Cards lie
//! in one or two rows at about one pitch, so such a card lies where a card is expected:
//!
//! 1. **Places.** With at least two cards found, they are put in rows (by their centres'
//!    height). The pitch is the median distance between neighbours in a row, kept between
//!    [`MIN_PITCH`] and [`MAX_PITCH`] card widths (with no row of two, a card's width and a
//!    half). The places looked at are one pitch beyond each end of each row, every pitch along
//!    a gap in a row of at least [`GAP_PITCHES`] pitches, and, with two rows, under or over
//!    each card of the other row that has no card beside it in this row. A place lies wholly in
//!    the frame and does not cover a card found or another place.
//! 2. **A card there** is what a card is: a rectangle of the cards' size whose four sides are
//!    each a clear step of colour between its inside and the table outside, whatever the two
//!    colours are. Each side is sampled at [`SAMPLES`] points along its middle part; at each,
//!    the colour [`STRADDLE`] of the card's size inside is set against the colour as far
//!    outside, and the side's step is the per-channel median of the differences. A rectangle's
//!    score is its weakest side's step. The card's position is not known to within a gap (gaps
//!    differ from card to card), so the place's rectangle is moved about its expected centre by
//!    up to [`SEARCH`] of the card's size, and the best score counts. Inside, a card's paper
//!    is uniform: three in four of a grid of samples over its middle lie within
//!    [`UNIFORM_SHARE`] of that step of their median colour (an arrow covers less of it than
//!    that; the checks of a cloth and a knot in wood do not pass).
//! 3. **Against what the cards found show.** The same score at each card found, moved by up to
//!    a block, gives the photo's own measure of a card's edge; a place is a card when its score
//!    reaches [`SHARE_OF_FOUND`] of the found cards' median and at least [`MIN_STEP`] levels:
//!    a textured table gives steps along some sides of a rectangle, rarely along all four.
//!
//! Such a place is pointed at, not read as a card: the reading asks to lay the cards on a
//! table they stand out from and to take the photo again, which also lets the layout find the
//! card (docs/decisions.md says why it is not read).

use crate::layout::Card;
use hpl_core::BBox;
use image::RgbImage;

/// A gap of at least this many pitches between neighbours in a row has places in it.
const GAP_PITCHES: f64 = 1.6;
/// The pitch is at least this many card widths (cards may overlap a little)…
const MIN_PITCH: f64 = 0.8;
/// …and at most this many (a row of two far apart says little of the pitch).
const MAX_PITCH: f64 = 2.0;
/// At most this many places are looked at in one gap.
const MAX_PLACES_IN_GAP: usize = 8;
/// Points sampled along each side of a rectangle.
const SAMPLES: usize = 12;
/// How far inside and outside a side its colours are taken, as a share of the card's side.
const STRADDLE: f64 = 0.08;
/// How far a place's rectangle is moved about its expected centre, as a share of the card's
/// size.
const SEARCH: f64 = 0.35;
/// The coarse step of that search, as a share of the card's size (a quarter of it round the
/// best).
const SEARCH_STEP: f64 = 0.08;
/// A place is a card when its score reaches this share of the found cards' median score…
const SHARE_OF_FOUND: f64 = 0.15;
/// …and at least this many levels (Euclidean distance in RGB).
const MIN_STEP: f64 = 14.0;
/// A card's paper is uniform: three in four samples over its middle lie within this share of
/// its edge's step of their median colour (the checks of a tablecloth do not).
const UNIFORM_SHARE: f64 = 0.25;
/// Samples per side of the grid over a place's middle.
const INTERIOR_GRID: usize = 7;

/// A card's outline in working pixels: its centre and size.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Outline {
    cx: f64,
    cy: f64,
    w: f64,
    h: f64,
}

impl Outline {
    fn bbox(&self) -> BBox {
        BBox::new(
            (self.cx - self.w / 2.0).max(0.0) as u32,
            (self.cy - self.h / 2.0).max(0.0) as u32,
            (self.cx + self.w / 2.0).max(0.0) as u32,
            (self.cy + self.h / 2.0).max(0.0) as u32,
        )
    }

    /// Whether the two overlap by more than a sliver (their centres are nearer than 0.8 of
    /// their half sizes added up, on both axes).
    fn overlaps(&self, other: &Outline) -> bool {
        (self.cx - other.cx).abs() < 0.5 * (self.w + other.w) * 0.8
            && (self.cy - other.cy).abs() < 0.5 * (self.h + other.h) * 0.8
    }
}

/// The boxes (working pixels) of places where a card lies that the layout did not find.
pub(crate) fn unfound_cards(rgb: &RgbImage, cards: &[Card], block: usize) -> Vec<BBox> {
    let outlines: Vec<Outline> = cards
        .iter()
        .filter_map(|c| {
            let (x0, y0, x1, y1) = c.region.bounds(|&v| v != 0)?;
            // The region stops a block short of the card's edge.
            let (x0, y0) = (x0.saturating_sub(1) * block, y0.saturating_sub(1) * block);
            let (x1, y1) = ((x1 + 1) * block, (y1 + 1) * block);
            Some(Outline {
                cx: (x0 + x1) as f64 / 2.0,
                cy: (y0 + y1) as f64 / 2.0,
                w: (x1 - x0) as f64,
                h: (y1 - y0) as f64,
            })
        })
        .collect();
    if outlines.len() < 2 {
        return Vec::new();
    }
    let (w, h) = (
        median(outlines.iter().map(|o| o.w).collect()),
        median(outlines.iter().map(|o| o.h).collect()),
    );
    // Each card found, moved by up to a block in steps of half a block.
    let found: Vec<f64> = outlines
        .iter()
        .map(|o| {
            let block_share = block as f64 / o.w.min(o.h);
            best_score(rgb, o, block_share, block_share / 2.0).0
        })
        .collect();
    let needed = (SHARE_OF_FOUND * median(found)).max(MIN_STEP);
    let mut kept: Vec<Outline> = Vec::new();
    for place in places(&outlines, w, h, rgb.width() as f64, rgb.height() as f64) {
        let (score, at) = best_score(rgb, &place, SEARCH, SEARCH_STEP);
        // The search may have moved the rectangle onto a card found or a place kept.
        let free = !outlines.iter().chain(&kept).any(|o| o.overlaps(&at));
        if free && score >= needed && interior_spread(rgb, &at) <= UNIFORM_SHARE * score {
            kept.push(at);
        }
    }
    kept.iter().map(Outline::bbox).collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Step 1: the places where a card is expected (see the module docs), of size `w × h`, inside a
/// `width × height` frame.
fn places(outlines: &[Outline], w: f64, h: f64, width: f64, height: f64) -> Vec<Outline> {
    // Rows: cards whose centres lie within half a card's height of the row's first.
    let mut sorted: Vec<Outline> = outlines.to_vec();
    sorted.sort_by(|a, b| a.cy.total_cmp(&b.cy));
    let mut rows: Vec<Vec<Outline>> = Vec::new();
    for o in sorted {
        match rows.last_mut() {
            Some(row) if (o.cy - row[0].cy).abs() < 0.5 * h => row.push(o),
            _ => rows.push(vec![o]),
        }
    }
    for row in &mut rows {
        row.sort_by(|a, b| a.cx.total_cmp(&b.cx));
    }
    let steps: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.windows(2).map(|p| p[1].cx - p[0].cx).collect::<Vec<_>>())
        .collect();
    let pitch = if steps.is_empty() {
        1.5 * w
    } else {
        median(steps).clamp(MIN_PITCH * w, MAX_PITCH * w)
    };
    let mut out: Vec<Outline> = Vec::new();
    let mut add = |cx: f64, cy: f64| {
        let p = Outline { cx, cy, w, h };
        let inside = cx - w / 2.0 >= 0.0
            && cy - h / 2.0 >= 0.0
            && cx + w / 2.0 <= width
            && cy + h / 2.0 <= height;
        if inside && !outlines.iter().any(|o| o.overlaps(&p)) && !out.iter().any(|q| q.overlaps(&p))
        {
            out.push(p);
        }
    };
    for (r, row) in rows.iter().enumerate() {
        let cy = row.iter().map(|o| o.cy).sum::<f64>() / row.len() as f64;
        let (first, last) = (row[0], row[row.len() - 1]);
        add(first.cx - pitch, cy);
        add(last.cx + pitch, cy);
        for pair in row.windows(2) {
            let gap = pair[1].cx - pair[0].cx;
            if gap >= GAP_PITCHES * pitch {
                let n = ((gap / pitch).round() as usize).min(MAX_PLACES_IN_GAP + 1);
                for k in 1..n {
                    add(pair[0].cx + gap * k as f64 / n as f64, cy);
                }
            }
        }
        for (q, other) in rows.iter().enumerate() {
            if q != r {
                for o in other {
                    if !row.iter().any(|c| (c.cx - o.cx).abs() < 0.5 * pitch) {
                        add(o.cx, cy);
                    }
                }
            }
        }
    }
    out
}

/// Steps 2 and 3: the best rectangle score of `o` moved about its centre by up to `reach` of
/// the card's smaller side, and the rectangle that scored it. The search is coarse to fine:
/// steps of `step` first, then a quarter of that round the best.
fn best_score(rgb: &RgbImage, o: &Outline, reach: f64, step: f64) -> (f64, Outline) {
    let size = o.w.min(o.h);
    let search = |centre: Outline, reach: f64, step: f64, best: (f64, Outline)| {
        let n = (reach / step).round() as i64;
        let mut best = best;
        for dy in -n..=n {
            for dx in -n..=n {
                let moved = Outline {
                    cx: centre.cx + dx as f64 * step * size,
                    cy: centre.cy + dy as f64 * step * size,
                    ..centre
                };
                let score = rectangle_score(rgb, &moved);
                if score > best.0 {
                    best = (score, moved);
                }
            }
        }
        best
    };
    let coarse = search(*o, reach, step, (0.0, *o));
    search(coarse.1, step, step / 4.0, coarse)
}

/// How far the colours inside a rectangle stray from their median: the distance from their
/// per-channel median that three in four of a grid of samples over its middle stay within
/// (levels). An arrow covers less than a quarter of the grid; the other colour of a
/// two-coloured patch covers more.
fn interior_spread(rgb: &RgbImage, o: &Outline) -> f64 {
    let mut samples = Vec::new();
    for j in 0..INTERIOR_GRID {
        for i in 0..INTERIOR_GRID {
            let u = 0.2 + 0.6 * (i as f64 + 0.5) / INTERIOR_GRID as f64;
            let v = 0.2 + 0.6 * (j as f64 + 0.5) / INTERIOR_GRID as f64;
            if let Some(p) = pixel(rgb, o.cx + (u - 0.5) * o.w, o.cy + (v - 0.5) * o.h) {
                samples.push(p);
            }
        }
    }
    if samples.is_empty() {
        return f64::MAX;
    }
    let centre: Vec<f64> = (0..3)
        .map(|c| median(samples.iter().map(|p| p[c]).collect()))
        .collect();
    let mut distances: Vec<f64> = samples
        .iter()
        .map(|p| {
            (0..3)
                .map(|c| (p[c] - centre[c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    distances.sort_by(f64::total_cmp);
    distances[(distances.len() * 3 / 4).min(distances.len() - 1)]
}

/// The weakest of a rectangle's four side steps (levels, Euclidean in RGB).
fn rectangle_score(rgb: &RgbImage, o: &Outline) -> f64 {
    let d = STRADDLE * o.w.min(o.h);
    let (x0, x1, y0, y1) = (
        o.cx - o.w / 2.0,
        o.cx + o.w / 2.0,
        o.cy - o.h / 2.0,
        o.cy + o.h / 2.0,
    );
    // Each side: where it starts, the way along it to its end, and the inward normal.
    let sides = [
        ((x0, y0), (o.w, 0.0), (0.0, 1.0)),
        ((x0, y1), (o.w, 0.0), (0.0, -1.0)),
        ((x0, y0), (0.0, o.h), (1.0, 0.0)),
        ((x1, y0), (0.0, o.h), (-1.0, 0.0)),
    ];
    let mut weakest = f64::MAX;
    for ((sx, sy), (ax, ay), (nx, ny)) in sides {
        let mut diffs: [Vec<f64>; 3] = Default::default();
        for k in 0..SAMPLES {
            let t = 0.2 + 0.6 * (k as f64 + 0.5) / SAMPLES as f64;
            let (px, py) = (sx + t * ax, sy + t * ay);
            let (Some(inside), Some(outside)) = (
                pixel(rgb, px + nx * d, py + ny * d),
                pixel(rgb, px - nx * d, py - ny * d),
            ) else {
                return 0.0;
            };
            for c in 0..3 {
                diffs[c].push(inside[c] - outside[c]);
            }
        }
        let step: f64 = diffs
            .into_iter()
            .map(|v| median(v).powi(2))
            .sum::<f64>()
            .sqrt();
        weakest = weakest.min(step);
    }
    weakest
}

/// The mean colour of the 3×3 pixels round `(x, y)`, `None` when they leave the frame.
fn pixel(rgb: &RgbImage, x: f64, y: f64) -> Option<[f64; 3]> {
    const R: i64 = 1;
    let (x, y) = (x as i64, y as i64);
    if x < R || y < R || x + R >= rgb.width() as i64 || y + R >= rgb.height() as i64 {
        return None;
    }
    let mut sum = [0.0; 3];
    for py in y - R..=y + R {
        for px in x - R..=x + R {
            let p = rgb.get_pixel(px as u32, py as u32);
            for c in 0..3 {
                sum[c] += p[c] as f64;
            }
        }
    }
    let n = ((2 * R + 1) * (2 * R + 1)) as f64;
    Some(sum.map(|v| v / n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::Plane;
    use image::Rgb;

    const BLOCK: usize = 8;
    /// A card's size in pixels (about 5 × 7 cm at a phone's distance).
    const CARD: (u32, u32) = (120, 168);

    /// A 1600 × 900 table of colour `table` with cards of colour `card` whose top-left corners
    /// are `corners`; `texture` paints the table.
    fn photo(
        table: [u8; 3],
        corners: &[((u32, u32), [u8; 3])],
        texture: impl Fn(u32, u32) -> i16,
    ) -> RgbImage {
        let mut img = RgbImage::from_fn(1600, 900, |x, y| {
            let t = texture(x, y);
            Rgb(table.map(|c| (c as i16 + t).clamp(0, 255) as u8))
        });
        for &((x0, y0), colour) in corners {
            for y in y0..y0 + CARD.1 {
                for x in x0..x0 + CARD.0 {
                    img.put_pixel(x, y, Rgb(colour));
                }
            }
        }
        img
    }

    /// The card the layout found at `corner`: its region a block short of its edge.
    fn found(corner: (u32, u32)) -> Card {
        let (bw, bh) = (1600 / BLOCK, 900 / BLOCK);
        let (x0, y0) = (corner.0 as usize / BLOCK + 1, corner.1 as usize / BLOCK + 1);
        let (x1, y1) = (
            (corner.0 + CARD.0) as usize / BLOCK - 1,
            (corner.1 + CARD.1) as usize / BLOCK - 1,
        );
        let region = Plane::from_fn(bw, bh, |x, y| {
            ((x0..x1).contains(&x) && (y0..y1).contains(&y)) as u8
        });
        Card {
            bbox: BBox::new(
                (x0 * BLOCK) as u32,
                (y0 * BLOCK) as u32,
                (x1 * BLOCK) as u32,
                (y1 * BLOCK) as u32,
            ),
            mask: region.clone(),
            region,
            level: 230.0,
            table: 90.0,
        }
    }

    const WHITE: [u8; 3] = [232, 230, 226];
    const TABLE: [u8; 3] = [120, 118, 115];
    const ROW: [(u32, u32); 3] = [(200, 300), (400, 310), (600, 295)];

    fn plain(_: u32, _: u32) -> i16 {
        0
    }

    #[test]
    fn a_grey_card_at_the_end_of_a_row_is_pointed_at() {
        // The fourth card is only 22 levels brighter than the table: not found by brightness.
        let grey = [142, 140, 138];
        let mut cards: Vec<_> = ROW.iter().map(|&c| (c, WHITE)).collect();
        cards.push(((805, 305), grey));
        let img = photo(TABLE, &cards, plain);
        let found: Vec<Card> = ROW.iter().map(|&c| found(c)).collect();
        let places = unfound_cards(&img, &found, BLOCK);
        assert_eq!(places.len(), 1, "{places:?}");
        let (cx, cy) = places[0].center();
        assert!(
            (cx - 865.0).abs() < 20.0 && (cy - 389.0).abs() < 20.0,
            "{:?} is not the grey card's place",
            places[0]
        );
    }

    #[test]
    fn a_card_in_a_gap_of_a_row_is_pointed_at() {
        // One row: white cards at the first, second and fourth places, a pale yellow card at
        // the third (its edges step 40–45 levels; the white cards' about 195).
        let pale = [150, 150, 120];
        let whites = [(200, 300), (400, 300), (800, 300)];
        let mut cards: Vec<_> = whites.iter().map(|&c| (c, WHITE)).collect();
        cards.push(((600, 300), pale));
        let img = photo(TABLE, &cards, plain);
        let found: Vec<Card> = whites.iter().map(|&c| found(c)).collect();
        let places = unfound_cards(&img, &found, BLOCK);
        assert_eq!(places.len(), 1, "{places:?}");
        assert!(
            (places[0].center().0 - 660.0).abs() < 20.0,
            "{:?}",
            places[0]
        );
    }

    #[test]
    fn a_card_under_one_of_the_other_row_is_pointed_at() {
        // Four cards in the top row; below, one under the first and a grey one under the
        // fourth: neither the bottom row's ends nor a gap in it point there, its column does.
        let top = [(200, 100), (400, 100), (600, 100), (800, 100)];
        let mut cards: Vec<_> = top.iter().map(|&c| (c, WHITE)).collect();
        cards.extend([((200, 400), WHITE), ((800, 400), [142, 140, 138])]);
        let img = photo(TABLE, &cards, plain);
        let mut known: Vec<Card> = top.iter().map(|&c| found(c)).collect();
        known.push(found((200, 400)));
        let places = unfound_cards(&img, &known, BLOCK);
        assert_eq!(places.len(), 1, "{places:?}");
        let (cx, cy) = places[0].center();
        assert!(
            (cx - 860.0).abs() < 20.0 && (cy - 484.0).abs() < 20.0,
            "{:?}",
            places[0]
        );
    }

    #[test]
    fn a_rectangle_of_two_colours_is_not_a_card() {
        // At the row's end, a card-sized rectangle half mid grey, half light grey: a step on
        // all four sides, but no uniform paper inside (a tablecloth's checks).
        let mut img = photo(
            TABLE,
            &ROW.iter().map(|&c| (c, WHITE)).collect::<Vec<_>>(),
            plain,
        );
        for y in 305..305 + CARD.1 {
            for x in 805..805 + CARD.0 {
                let v = if x < 805 + CARD.0 / 2 { 170 } else { 230 };
                img.put_pixel(x, y, Rgb([v, v, v]));
            }
        }
        let found: Vec<Card> = ROW.iter().map(|&c| found(c)).collect();
        let places = unfound_cards(&img, &found, BLOCK);
        assert!(places.is_empty(), "{places:?}");
    }

    #[test]
    fn cards_found_on_top_of_each_other_give_a_bounded_number_of_places() {
        // Three pieces of one card found at nearly the same place and a card far along the
        // row: the median step between neighbours is all but zero, the gap to the far card
        // huge.
        let img = photo(TABLE, &[((200, 100), WHITE), ((900, 100), WHITE)], plain);
        let outlines: Vec<Outline> = [(200, 100), (200, 110), (200, 120), (900, 100)]
            .iter()
            .map(|&(x, y)| Outline {
                cx: x as f64 + 60.0,
                cy: y as f64 + 84.0,
                w: 120.0,
                h: 168.0,
            })
            .collect();
        let expected = places(&outlines, 120.0, 168.0, 1600.0, 900.0);
        assert!(
            expected.len() <= MAX_PLACES_IN_GAP + 2,
            "{}",
            expected.len()
        );
        let found: Vec<Card> = [(200, 100), (200, 110), (200, 120), (900, 100)]
            .iter()
            .map(|&c| found(c))
            .collect();
        assert!(unfound_cards(&img, &found, BLOCK).is_empty());
    }

    #[test]
    fn no_card_no_place() {
        let cards: Vec<_> = ROW.iter().map(|&c| (c, WHITE)).collect();
        let img = photo(TABLE, &cards, plain);
        let found: Vec<Card> = ROW.iter().map(|&c| found(c)).collect();
        assert!(unfound_cards(&img, &found, BLOCK).is_empty());
    }

    #[test]
    fn the_grain_of_a_wooden_table_is_not_a_card() {
        // Dark and light bands of wood and a knot: straight steps along two sides of a
        // rectangle, never along all four.
        let grain = |x: u32, y: u32| {
            let band = ((y as f64 / 37.0 + (x as f64 / 300.0).sin()) as i64 % 2) as i16;
            let knot = (((x as i64 - 900).pow(2) + (y as i64 - 380).pow(2)) < 40 * 40) as i16;
            30 * band - 25 * knot
        };
        let cards: Vec<_> = ROW.iter().map(|&c| (c, WHITE)).collect();
        let img = photo(TABLE, &cards, grain);
        let found: Vec<Card> = ROW.iter().map(|&c| found(c)).collect();
        assert!(unfound_cards(&img, &found, BLOCK).is_empty());
    }

    #[test]
    fn one_card_gives_no_row_to_look_along() {
        let img = photo(
            TABLE,
            &[(ROW[0], WHITE), ((400, 310), [142, 140, 138])],
            plain,
        );
        assert!(unfound_cards(&img, &[found(ROW[0])], BLOCK).is_empty());
    }
}
