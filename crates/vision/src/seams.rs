//! Seams between cards pushed together: the long straight lines of ink where one card's edge
//! meets the next.
//!
//! Cards laid edge to edge, or one lying over the next, are one bright region for the layout,
//! and the card reading binarises their meeting edges (a thin line of table, the shadow of the
//! card on top) as ink: a grid of lines that joins every arrow in the region into one mark. A
//! seam is told from an arrow by where it ends, not by its shape: it runs straight, within
//! [`MAX_TILT_DEG`] of the vertical or the horizontal, from the region's outline to its outline,
//! or from the outline to another seam (the seams of a row of cards end on the seam between two
//! rows). An arrow lies inside its card, with paper around it, so neither end of its shaft
//! reaches the outline.
//!
//! The lines are looked for along every tilt in steps of [`TILT_STEP_DEG`]: every ink pixel
//! extends the run of the straight line it lies on, and runs of ink (gaps of up to [`RUN_GAP`]
//! px bridged) of at least [`MIN_SEAM_SHARE`] of the region's shorter side (and a block) are
//! candidates. A candidate stays while each of its ends reaches past the outline or onto a
//! candidate across it, until none is dropped; once seams are found, what is left of one the
//! binarisation broke (a long run from the outline that ends inside) goes too. A line along the
//! outline is the card's own edge, not a seam. The card reading looks for seams only in regions
//! that may be several cards, and there only when one mark spans nearly the whole region
//! ([`SPANNING_SHARE`] of its width or height). Written by hand: imageproc's Hough transform
//! finds lines, not the runs along them and where they end.

use crate::filters::components::label;
use crate::filters::morphology::{dilate3, erode_square};
use crate::plane::Plane;
use hpl_core::BBox;

/// Largest tilt of a seam from the vertical or the horizontal: the cards' own tilt on the
/// table and the camera's.
pub(crate) const MAX_TILT_DEG: f64 = 10.0;

/// Step between the tilts tried: a seam across a 600 px region drifts by 2.6 px between two.
pub(crate) const TILT_STEP_DEG: f64 = 0.25;

/// Longest gap (px) in a line's ink still counted as one run: JPEG and the binarisation
/// break a thin seam.
pub(crate) const RUN_GAP: usize = 6;

/// How far (px) beyond a run's last ink its end is looked for past the region's outline or on
/// a seam. The card's pixels stop short of its edge already, and a seam, a line between cards,
/// runs right up to where they stop; an arrow keeps paper around it, even on a small card far
/// from the camera.
pub(crate) const END_REACH: usize = 3;

/// Shortest seam, as a share of the region's shorter side: a row of cards is at least one
/// card high, and a region of two rows is at most about twice that.
pub(crate) const MIN_SEAM_SHARE: f64 = 0.3;

/// A line whose middle lies within this share of the region's shorter side (at least 4 px)
/// of its outline runs along the card's edge: it is no seam.
pub(crate) const EDGE_SHARE: f64 = 0.05;

/// Seams are looked for when a mark spans at least this share of the region's width or height.
pub(crate) const SPANNING_SHARE: f64 = 0.9;

/// One run of ink along a straight line: `step` is the line's drift across per pixel along,
/// `offset` where it crosses the first row (or column), `start..=end` the run's extent along.
#[derive(Debug, Clone, Copy)]
struct Run {
    step: f64,
    offset: f64,
    start: usize,
    end: usize,
}

impl Run {
    /// Whether `reached(along, across)` holds within [`END_REACH`] px beyond each end of the
    /// run (of `n_along` positions along): at its start, and at its end. `along` is `None`
    /// off the picture.
    fn ends_reach(
        &self,
        n_along: usize,
        reached: impl Fn(Option<usize>, f64) -> bool,
    ) -> (bool, bool) {
        let at = |along: isize| {
            let across = self.offset + self.step * along as f64;
            let along = usize::try_from(along).ok().filter(|&a| a < n_along);
            reached(along, across)
        };
        let (start, end) = (self.start as isize, self.end as isize);
        let reach = END_REACH as isize;
        let first = (start - reach..=start).any(at);
        let last = (end..=end + reach).any(at);
        (first, last)
    }
}

/// A picture walked along its rows (vertical lines) or along its columns (horizontal ones).
struct Axis<'a> {
    plane: &'a Plane<u8>,
    across_rows: bool,
}

impl Axis<'_> {
    /// Length along the lines, and across them.
    fn extent(&self) -> (usize, usize) {
        let (w, h) = self.plane.dimensions();
        if self.across_rows { (h, w) } else { (w, h) }
    }

    /// The pixel at `along`, `across`, when it is inside the picture.
    fn at(&self, along: usize, across: f64) -> Option<u8> {
        let (_, n_across) = self.extent();
        let c = across.round();
        if c < 0.0 || c >= n_across as f64 {
            return None;
        }
        let c = c as usize;
        Some(if self.across_rows {
            self.plane[(c, along)]
        } else {
            self.plane[(along, c)]
        })
    }
}

/// The ink of a card region without its seams, and the boxes of the seams taken out (shown as
/// ignored); `None` when the region has no seams. `ink` and `card` (1 = the card's pixels)
/// cover the same crop; `block` is the layout's block size, the shortest seam there is.
pub(crate) fn remove_seams(
    ink: &Plane<u8>,
    card: &Plane<u8>,
    block: usize,
) -> Option<(Plane<u8>, Vec<BBox>)> {
    let (x0, y0, x1, y1) = card.bounds(|&v| v != 0)?;
    let (cw, ch) = ((x1 - x0) as f64, (y1 - y0) as f64);
    let spans = label(ink).components.iter().any(|c| {
        c.bbox.width() as f64 >= SPANNING_SHARE * cw
            || c.bbox.height() as f64 >= SPANNING_SHARE * ch
    });
    if !spans {
        return None;
    }
    let min_len = (MIN_SEAM_SHARE * cw.min(ch)).max(block as f64) as usize;
    // Every long straight run is a candidate; a run stays one while both its ends reach the
    // outline or a candidate across it, until none is dropped: the corner of an arrow (the
    // two legs of ↱ anchor each other at one end only) goes, a grid of seams stays.
    let mut candidates: Vec<(bool, Run)> = [true, false]
        .into_iter()
        .flat_map(|across_rows| {
            let lines = Axis {
                plane: ink,
                across_rows,
            };
            runs(&lines, min_len)
                .into_iter()
                .map(move |run| (across_rows, run))
        })
        .collect();
    // A seam runs through the region; a line along its outline is the card's own edge, which
    // the card reading leaves out already.
    let interior = erode_square(card, ((EDGE_SHARE * cw.min(ch)) as usize).max(4));
    candidates.retain(|&(across_rows, run)| {
        let middle = (run.start + run.end) / 2;
        Axis {
            plane: &interior,
            across_rows,
        }
        .at(middle, run.offset + run.step * middle as f64)
            == Some(1)
    });
    let all = candidates.clone();
    let n_along = |across_rows: bool| {
        Axis {
            plane: ink,
            across_rows,
        }
        .extent()
        .0
    };
    // Past the outline: off the card's pixels, or off the picture.
    let on_outline = |across_rows: bool, along: Option<usize>, across: f64| {
        along.is_none_or(|along| {
            Axis {
                plane: card,
                across_rows,
            }
            .at(along, across)
                != Some(1)
        })
    };
    loop {
        let drawn = [true, false].map(|family| {
            let mut plane = Plane::new(ink.width(), ink.height(), 0u8);
            for (_, run) in candidates.iter().filter(|(f, _)| *f == family) {
                draw(&mut plane, family, run);
            }
            // A seam ends on the ink of the one across it, which may lie a pixel or two off
            // the straight lines found in it.
            dilate3(&dilate3(&plane))
        });
        let before = candidates.len();
        candidates.retain(|&(across_rows, run)| {
            let across_it = &drawn[usize::from(across_rows)];
            let (first, last) = run.ends_reach(n_along(across_rows), |along, across| {
                on_outline(across_rows, along, across)
                    || along.is_some_and(|along| {
                        Axis {
                            plane: across_it,
                            across_rows,
                        }
                        .at(along, across)
                        .is_some_and(|v| v != 0)
                    })
            });
            first && last
        });
        if candidates.len() == before {
            break;
        }
    }
    if candidates.is_empty() {
        return None;
    }
    // What is left of a seam the binarisation broke, once whole seams say that cards meet
    // here: a long straight run from the outline that ends in the region.
    candidates.extend(all.into_iter().filter(|&(across_rows, run)| {
        let (first, last) = run.ends_reach(n_along(across_rows), |along, across| {
            on_outline(across_rows, along, across)
        });
        first || last
    }));
    let mut seam = Plane::new(ink.width(), ink.height(), 0u8);
    for (family, run) in &candidates {
        draw(&mut seam, *family, run);
    }
    if seam.count_set() == 0 {
        return None;
    }
    // The seam's whole width: the ink within two pixels of its lines.
    let near = dilate3(&dilate3(&seam));
    let taken = Plane::from_fn(ink.width(), ink.height(), |x, y| {
        u8::from(ink[(x, y)] != 0 && near[(x, y)] != 0)
    });
    let kept = Plane::from_fn(ink.width(), ink.height(), |x, y| {
        u8::from(ink[(x, y)] != 0 && taken[(x, y)] == 0)
    });
    let boxes = label(&taken).components.iter().map(|c| c.bbox).collect();
    Some((kept, boxes))
}

/// Sets the pixels of `run` (of the vertical lines when `across_rows`) in `plane`.
fn draw(plane: &mut Plane<u8>, across_rows: bool, run: &Run) {
    let (w, h) = plane.dimensions();
    for t in run.start..=run.end {
        let across = (run.offset + run.step * t as f64).round();
        if across < 0.0 {
            continue;
        }
        let (x, y) = if across_rows {
            (across as usize, t)
        } else {
            (t, across as usize)
        };
        if x < w && y < h {
            plane[(x, y)] = 1;
        }
    }
}

/// The runs of ink of at least `min_len` px along every straight line through `lines` within
/// [`MAX_TILT_DEG`] of its axis. Only the ink is visited: each ink pixel, taken in order along
/// the lines, extends the run of the line it lies on, tilt by tilt.
fn runs(lines: &Axis, min_len: usize) -> Vec<Run> {
    let (n_along, n_across) = lines.extent();
    let mut points = Vec::new();
    for along in 0..n_along {
        for across in 0..n_across {
            if lines.at(along, across as f64).is_some_and(|v| v != 0) {
                points.push((along, across as f64));
            }
        }
    }
    let steps = (MAX_TILT_DEG / TILT_STEP_DEG).round() as i32;
    let mut out = Vec::new();
    for k in -steps..=steps {
        let step = (k as f64 * TILT_STEP_DEG).to_radians().tan();
        // Lines are numbered by where they cross the first row (or column), from the lowest.
        let low = (-step * n_along as f64).min(0.0).floor();
        let count = (n_across as f64 + (step * n_along as f64).abs()).ceil() as usize + 2;
        let mut open: Vec<Option<(usize, usize)>> = vec![None; count];
        let close = |line: usize, (start, end): (usize, usize), out: &mut Vec<Run>| {
            if end + 1 - start >= min_len {
                out.push(Run {
                    step,
                    offset: low + line as f64,
                    start,
                    end,
                });
            }
        };
        for &(along, across) in &points {
            let line = (across - step * along as f64 - low).round() as usize;
            let Some(slot) = open.get_mut(line) else {
                continue;
            };
            match *slot {
                Some((start, end)) if along - end <= RUN_GAP + 1 => *slot = Some((start, along)),
                Some(run) => {
                    close(line, run, &mut out);
                    *slot = Some((along, along));
                }
                None => *slot = Some((along, along)),
            }
        }
        for (line, slot) in open.iter().enumerate() {
            if let Some(run) = *slot {
                close(line, run, &mut out);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w`×`h` card (all card) with ink where `ink` says.
    fn card_with(w: usize, h: usize, ink: impl Fn(usize, usize) -> bool) -> (Plane<u8>, Plane<u8>) {
        (
            Plane::from_fn(w, h, |x, y| u8::from(ink(x, y))),
            Plane::new(w, h, 1u8),
        )
    }

    /// The marks of more than 100 px left in `ink` (the arrows, not a seam's crumbs).
    fn marks_left(ink: &Plane<u8>) -> Vec<crate::filters::components::Component> {
        label(ink)
            .components
            .into_iter()
            .filter(|c| c.area > 100)
            .collect()
    }

    /// An arrow-like mark inside the card: a shaft with a V head, clear of the outline.
    fn arrow(x: usize, y: usize, cx: usize, top: usize, len: usize) -> bool {
        let shaft = x.abs_diff(cx) <= 2 && (top..top + len).contains(&y);
        let head = (top..top + 20).contains(&y) && {
            let d = y - top;
            x.abs_diff(cx + d) <= 1 || x.abs_diff(cx.saturating_sub(d)) <= 1
        };
        shaft || head
    }

    #[test]
    fn the_seam_between_two_cards_is_taken_out_and_their_arrows_stay() {
        // Two cards side by side, 200 px wide, 280 px high; their meeting edge a slightly
        // tilted line from top to bottom, an arrow on each.
        let (ink, card) = card_with(400, 280, |x, y| {
            let seam_x = 200.0 + 0.04 * y as f64;
            (x as f64 - seam_x).abs() <= 2.0
                || arrow(x, y, 100, 60, 150)
                || arrow(x, y, 300, 70, 150)
        });
        let (kept, boxes) = remove_seams(&ink, &card, 8).expect("a seam");
        assert_eq!(boxes.len(), 1, "one seam: {boxes:?}");
        assert!(boxes[0].height() >= 270, "{:?}", boxes[0]);
        let big = marks_left(&kept);
        assert_eq!(big.len(), 2, "two arrows left: {big:?}");
        assert!(big.iter().all(|c| c.bbox.height() >= 140));
    }

    #[test]
    fn the_seams_of_two_rows_end_on_the_seam_between_them() {
        // A 2×2 block of cards: one seam across the middle, one down each row, offset.
        let (ink, card) = card_with(400, 560, |x, y| {
            (y as i64 - 280).abs() <= 2
                || (y < 280 && x.abs_diff(190) <= 2)
                || (y > 280 && x.abs_diff(215) <= 2)
                || arrow(x, y, 100, 60, 150)
                || arrow(x, y, 300, 340, 150)
        });
        let (kept, boxes) = remove_seams(&ink, &card, 8).expect("seams");
        assert!(!boxes.is_empty());
        let big = marks_left(&kept);
        assert_eq!(big.len(), 2, "only the arrows are left: {big:?}");
    }

    #[test]
    fn the_legs_of_an_arc_arrow_between_two_seamed_cards_stay() {
        // Two cards and their seam; on the left one a ↱ whose long legs meet at a corner:
        // they anchor each other at one end only, and neither reaches the outline.
        let (ink, card) = card_with(400, 280, |x, y| {
            let upright = x.abs_diff(60) <= 2 && (90..240).contains(&y);
            let across = y.abs_diff(90) <= 2 && (60..170).contains(&x);
            // A V head at the right end: two barbs 4 px thick, opening to the left.
            let head = (150..172).contains(&x) && {
                let reach = 172 - x;
                y.abs_diff(90) <= reach && y.abs_diff(90) >= reach.saturating_sub(4)
            };
            x.abs_diff(200) <= 2 || upright || across || head || arrow(x, y, 300, 70, 150)
        });
        let (kept, boxes) = remove_seams(&ink, &card, 8).expect("the seam");
        assert_eq!(boxes.len(), 1, "only the seam: {boxes:?}");
        let big = marks_left(&kept);
        assert_eq!(big.len(), 2, "{big:?}");
        assert!(
            big.iter()
                .any(|c| c.bbox.width() >= 100 && c.bbox.height() >= 140)
        );
    }

    #[test]
    fn a_card_of_its_own_is_left_alone() {
        // One card with a long arrow: nothing spans the card, and the shaft reaches no edge.
        let (ink, card) = card_with(200, 280, |x, y| arrow(x, y, 100, 30, 220));
        assert!(remove_seams(&ink, &card, 8).is_none());
    }

    #[test]
    fn a_shaft_that_spans_the_card_but_ends_inside_it_stays() {
        // The trigger fires (the shaft spans over nine tenths of the card's height), but the
        // shaft's ends lie beyond the band along the outline: it is no seam.
        let (ink, card) = card_with(200, 280, |x, y| arrow(x, y, 100, 12, 256));
        assert!(remove_seams(&ink, &card, 8).is_none());
    }
}
