//! Exercise-book rulings (long thin near-horizontal and near-vertical lines): found, then
//! divided out of the ink strength (sheets) or cleared from the binary ink (cards, crops).
//!
//! **Finding** ([`hough`]). Rulings are straight (perspective keeps lines straight), thin, and
//! much longer than any glyph: they cross the whole sheet. They are found with a restricted
//! Hough transform on a 2× downsampled ink map (an OR of 2×2 blocks), for line directions
//! within ±15° of horizontal in 0.5° steps; the vertical family is handled by transposing the
//! plane. A line is a ruling when its accumulator cell (two adjacent ρ bins, to tolerate a line
//! straddling them) collects at least `frac` of the extent in that direction (25 % on sheets,
//! 90 % on crops, 60 % on cards), is a local maximum over ±2 angle steps and ±3 ρ bins, and
//! belongs to the page's one family of parallel lines (on squared paper the accumulator peaks
//! at every angle). A row of arrows cannot reach this: arrows are separated by gaps and their
//! strokes are not aligned to within 2 px over the sheet. A line's coverage counts the columns
//! where it meets ink, not the extent between its first and last hit ([`measure`]: on squared
//! paper, crossings alone span the sheet at any angle).
//!
//! **Sheets: dividing out** ([`flatten`]). The lines are found on a permissive binarisation
//! (every pixel above the ink's low threshold), and each line's own strength is measured along
//! it and divided out of the strength map before the sheet is binarised, as if the line were
//! part of the paper: a stroke drawn along or across a ruling keeps its own contrast, and the
//! ruling alone becomes paper. On squared paper, where pencil and ballpoint are the colour and
//! width of the grid, binary removal cuts them wherever they lie along a line.
//!
//! **Binary removal** ([`clear`]: cards, crops, and what flattening leaves on sheets). Walking
//! along each detected line at full resolution outwards from its middle, tracking a drift of up
//! to ±5 px (0.5° angle steps leave up to 3 px of error at the ends of a long line, where
//! remnants would bridge whole rows of glyphs), an ink run *across* the line (vertical run for
//! a horizontal ruling) that meets the line's ±2 px band is cleared only if it is short: below
//! `max_thickness` (7 px) *and* at most 2 px thicker than the line's own median cross-run,
//! measured by a first walk along it (a stroke lying along a ruling, like the arm of ↰ drawn
//! on a line, is thicker than the ruling and survives). A stroke crossing the ruling has a
//! long cross-run and is left whole; a stroke crossing obliquely loses a small gap, which the
//! glyph grouping rejoins. A stroke as thin as the ruling and lying along it is lost, which is
//! why sheets divide the rulings out first.

mod clear;
mod flatten;
mod hough;
mod measure;

pub(crate) use flatten::flatten_rulings;

use crate::filters::transpose::transpose;
use crate::plane::Plane;
use clear::{clear_line, remove_horizontal};
use hough::lines_found_on;

/// A line as `(sin, cos, rho)`: its centre is at `y = (rho + x · sin) / cos`.
pub(crate) type Line = (f32, f32, f32);

/// The rulings of a page, found and refined: each at full resolution.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Rulings {
    /// The near-horizontal family.
    pub rows: Vec<Line>,
    /// The near-vertical family, in the coordinates of the transposed picture.
    pub cols: Vec<Line>,
}

/// Largest cross-run, in pixels, that a ruling's clearing removes by default.
const MAX_THICKNESS: usize = 7;

/// Removes rulings from `ink` in place. `span` is the sheet's extent in pixels `(x, y)`; a
/// ruling must collect votes from at least `frac` of that extent.
pub(crate) fn remove_rulings(ink: &mut Plane<u8>, span: (usize, usize), frac: f32) {
    remove_rulings_with(ink, span, frac, MAX_THICKNESS, 1);
}

/// [`remove_rulings`] with the lines *found* on `detect`, a more permissive binarisation of the
/// same picture (faint rulings binarise in dashes at the ink threshold, but run on unbroken
/// just above the paper's grain), and *cleared* from `ink`.
pub(crate) fn remove_rulings_detected_on(
    ink: &mut Plane<u8>,
    detect: &Plane<u8>,
    span: (usize, usize),
    frac: f32,
) {
    // The lines depend only on `detect`, which clearing leaves alone: both families are found
    // first, side by side, then cleared in the same order as one by one. The longer side (with
    // its transpose) goes first: it starts at once on this thread, while the other waits to be
    // taken by an idle thread.
    let (cols, rows) = rayon::join(
        || lines_found_on(&transpose(detect), span.1, frac),
        || lines_found_on(detect, span.0, frac),
    );
    clear_rulings(ink, &Rulings { rows, cols });
}

/// Clears the `rulings` from the binary `ink` by cross-run length, as
/// [`remove_rulings_detected_on`] does with the lines it finds.
pub(crate) fn clear_rulings(ink: &mut Plane<u8>, rulings: &Rulings) {
    for &line in &rulings.rows {
        clear_line(ink, line, MAX_THICKNESS);
    }
    if rulings.cols.is_empty() {
        return;
    }
    let mut t = transpose(ink);
    for &line in &rulings.cols {
        clear_line(&mut t, line, MAX_THICKNESS);
    }
    *ink = transpose(&t);
}

/// [`remove_rulings`] with an explicit ruling thickness limit (cross-runs up to
/// `max_thickness` px are cleared) and a family size: a direction's lines are removed only
/// when at least `min_lines` of them are found (a squared card has many; an arrow's long
/// straight shaft is one line).
pub(crate) fn remove_rulings_with(
    ink: &mut Plane<u8>,
    span: (usize, usize),
    frac: f32,
    max_thickness: usize,
    min_lines: usize,
) {
    remove_horizontal(ink, span.0, frac, max_thickness, min_lines);
    let mut t = transpose(ink);
    remove_horizontal(&mut t, span.1, frac, max_thickness, min_lines);
    *ink = transpose(&t);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_long_line_keeps_crossing_stroke() {
        let (w, h) = (400, 300);
        // A slightly sloped ruling, 2 px thick, and a vertical stroke crossing it, 4 px wide
        // and 80 px long.
        let mut ink = Plane::from_fn(w, h, |x, y| {
            let line = y == 100 + x / 40 || y == 101 + x / 40;
            let stroke = (60..140).contains(&y) && (200..204).contains(&x);
            u8::from(line || stroke)
        });
        remove_rulings(&mut ink, (w, h), 0.4);
        let line_left: u32 = (0..150).map(|x| ink[(x, 100 + x / 40)] as u32).sum();
        assert_eq!(line_left, 0);
        let stroke: u32 = (60..140).map(|y| ink[(201, y)] as u32).sum();
        assert_eq!(stroke, 80, "the crossing stroke must stay whole");
    }
}
