//! The class's paper: blank arrow cards, the program sheet with its rows, the rule card, and
//! two A5 cards on an A4 page. Every text comes from the caller (a language's words).
//!
//! What the reader must be able to read back shapes these pages:
//!
//! - **Cards** are 5 × 7 cm, the size the reader's training photos show (`hpl-synth` draws
//!   cards of about 50 × 70 mm with the arrow at 50–80 % of their width), nine to an A4 page
//!   in a grid, cut apart along marks in the margins: nothing is printed on a card, so nothing
//!   but the child's arrow is on it when it is photographed.
//! - **The sheet** marks its rows with guide lines across the page, each starting at its row's
//!   number and ending in a small head that shows the reading direction. Every guide, number
//!   and caption is printed in a light grey ([`GUIDE_GREY`]) that the reader does not take for
//!   ink: in a darker grey it reads the caption's letters and the row numbers as arrows
//!   (hpl-cli's `tests/printed_read.rs` reads the blank pages back).

use crate::PrintError;
use crate::canvas::Rect;
use crate::drawing::{Cap, Drawing, Paint, Path, text_width_cm, wrap};
use std::sync::Arc;

/// A4 portrait, cm.
pub const A4_CM: (f64, f64) = (21.0, 29.7);
/// An A5 card in landscape (half an A4 page), cm.
pub const A5_CM: (f64, f64) = (21.0, 14.85);
/// A blank arrow card, cm.
pub const CARD_CM: (f64, f64) = (5.0, 7.0);
/// Cards across and down an A4 page.
pub const CARD_GRID: (usize, usize) = (3, 3);
/// Cards on an A4 page.
pub const CARDS_PER_PAGE: usize = CARD_GRID.0 * CARD_GRID.1;
/// Rows on the program sheet.
pub const SHEET_ROWS: usize = 4;

/// Grey of the printed guides and headers: visible on paper, and light enough that the reader
/// finds no arrow in them.
pub const GUIDE_GREY: f64 = 0.9;
/// Width of guide lines and cut marks, cm.
const THIN_CM: f64 = 0.03;
/// Length of a cut mark and its distance from what it marks, cm.
const MARK_CM: f64 = 0.8;
const MARK_GAP_CM: f64 = 0.2;

/// The top-left corner of the card grid on its page.
fn card_grid_origin() -> (f64, f64) {
    let (cw, ch) = CARD_CM;
    let (gw, gh) = (CARD_GRID.0 as f64 * cw, CARD_GRID.1 as f64 * ch);
    ((A4_CM.0 - gw) / 2.0, (A4_CM.1 - gh) / 2.0)
}

/// Where each card of a card page lies, row by row from the top left, page cm.
pub fn card_rects() -> Vec<Rect> {
    let (x0, y0) = card_grid_origin();
    let (cw, ch) = CARD_CM;
    (0..CARD_GRID.1)
        .flat_map(|r| {
            (0..CARD_GRID.0).map(move |c| Rect::new(x0 + c as f64 * cw, y0 + r as f64 * ch, cw, ch))
        })
        .collect()
}

/// An A4 page of blank arrow cards: the grid's cut lines marked in the margins, `header` (how
/// to use them) above it.
///
/// # Errors
/// [`PrintError::TextDoesNotFit`] when `header` does not fit above the cards.
pub fn card_page(header: &str) -> Result<Drawing, PrintError> {
    let mut page = Drawing::new(A4_CM.0, A4_CM.1)?;
    let (x0, y0) = card_grid_origin();
    let (cw, ch) = CARD_CM;
    let (x1, y1) = (x0 + CARD_GRID.0 as f64 * cw, y0 + CARD_GRID.1 as f64 * ch);
    for c in 0..=CARD_GRID.0 {
        let x = x0 + c as f64 * cw;
        page.line(
            (x, y0 - MARK_GAP_CM - MARK_CM),
            (x, y0 - MARK_GAP_CM),
            THIN_CM,
            0.0,
        );
        page.line(
            (x, y1 + MARK_GAP_CM),
            (x, y1 + MARK_GAP_CM + MARK_CM),
            THIN_CM,
            0.0,
        );
    }
    for r in 0..=CARD_GRID.1 {
        let y = y0 + r as f64 * ch;
        page.line(
            (x0 - MARK_GAP_CM - MARK_CM, y),
            (x0 - MARK_GAP_CM, y),
            THIN_CM,
            0.0,
        );
        page.line(
            (x1 + MARK_GAP_CM, y),
            (x1 + MARK_GAP_CM + MARK_CM, y),
            THIN_CM,
            0.0,
        );
    }
    let room = Rect::new(1.5, 1.0, A4_CM.0 - 3.0, y0 - MARK_GAP_CM - MARK_CM - 1.3);
    page.text_in_box(room, 0.45, header, GUIDE_GREY)?;
    Ok(page)
}

/// The rows of the program sheet: where a child draws each row's arrows, page cm.
pub fn sheet_rows() -> Vec<Rect> {
    let (top, band) = (2.9, 6.4);
    (0..SHEET_ROWS)
        .map(|i| Rect::new(1.6, top + i as f64 * band, 18.0, band - 0.8))
        .collect()
}

/// The program sheet (A4 portrait): `header` at the top, and [`SHEET_ROWS`] rows, each a guide
/// line under the row from its number to a small head pointing right (the reading order).
///
/// # Errors
/// [`PrintError::TextDoesNotFit`] when `header` does not fit above the first row.
pub fn sheet_page(header: &str) -> Result<Drawing, PrintError> {
    let mut page = Drawing::new(A4_CM.0, A4_CM.1)?;
    let rows = sheet_rows();
    page.text_in_box(
        Rect::new(1.6, 0.9, 18.0, rows[0].y0 - 1.1),
        0.42,
        header,
        GUIDE_GREY,
    )?;
    for (i, row) in rows.iter().enumerate() {
        let y = row.y1 + 0.3;
        let number = (i + 1).to_string();
        let cap = 0.42;
        let w = page.text_caps((0.7, y - cap), cap, &number, GUIDE_GREY);
        let start = 0.7 + w + 0.25;
        let tip = row.x1 + 0.5;
        page.line((start, y), (tip - 0.35, y), THIN_CM, GUIDE_GREY);
        page.fill(
            Path::polygon(&[(tip - 0.4, y - 0.17), (tip, y), (tip - 0.4, y + 0.17)]),
            Paint::Grey(GUIDE_GREY),
        );
    }
    Ok(page)
}

/// The words of the rule card.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleWords {
    /// The heading.
    pub title: String,
    /// Each arrow and what it makes the robot do.
    pub arrows: Vec<(char, String)>,
    /// The rules, in order (numbered on the card).
    pub rules: Vec<String>,
    /// Under the picture of two cards a finger apart.
    pub gap_label: String,
}

/// The rule card for children (A5 landscape): the arrows and what they do on the left, the
/// rules on the right, and two cards a finger's width apart.
///
/// # Errors
/// [`PrintError::TextDoesNotFit`] when a text is too long for its place.
pub fn rule_card(words: &RuleWords) -> Result<Drawing, PrintError> {
    let (w, h) = A5_CM;
    let m = 1.0;
    let mut card = Drawing::new(w, h)?;
    card.stroke(
        Path::rounded_rect(Rect::new(0.4, 0.4, w - 0.8, h - 0.8), 0.5),
        THIN_CM,
        GUIDE_GREY,
        Cap::Butt,
    );
    card.text_caps((m, m), 0.65, &words.title, 0.0);
    let top = m + 1.4;
    // The arrows: two columns of three, each arrow large with its meaning beside it.
    let (col_w, row_h) = (4.6, 3.4);
    for (i, (arrow, meaning)) in words.arrows.iter().enumerate().take(6) {
        let (cx, cy) = (m + (i % 2) as f64 * col_w, top + (i / 2) as f64 * row_h);
        card.text((cx, cy - 0.2), 1.6, &arrow.to_string(), 0.0);
        card.text_in_box(
            Rect::new(cx + 1.25, cy + 0.15, col_w - 1.45, row_h - 0.3),
            0.36,
            meaning,
            0.1,
        )?;
    }
    // The rules, numbered, then the picture.
    let x = m + 2.0 * col_w + 0.4;
    let width = w - m - x;
    let mut y = top;
    let size = 0.42;
    for (i, rule) in words.rules.iter().enumerate() {
        let n = format!("{}.", i + 1);
        card.text((x, y), size, &n, 0.0);
        let indent = text_width_cm(size, "0. ");
        let used = card.text_in_box(
            Rect::new(x + indent, y, width - indent, h - m - 3.2 - y),
            size,
            rule,
            0.0,
        )?;
        y += used + 0.35;
    }
    // Two cards a finger's width (1.5 cm) apart, with a bracket over the gap.
    let (cw, ch, gap) = (2.0, 2.8, 1.5);
    let base = h - m - ch;
    let left = x + (width - 2.0 * cw - gap) / 2.0;
    for (k, arrow) in ['\u{2191}', '\u{21b1}'].iter().enumerate() {
        let r = Rect::new(left + k as f64 * (cw + gap), base, cw, ch);
        card.stroke(Path::rect(r), 0.04, 0.0, Cap::Butt);
        let s = 1.4;
        card.text_centred(
            r.x0 + cw / 2.0,
            r.y0 + (ch - s) / 2.0,
            s,
            &arrow.to_string(),
            0.0,
        );
    }
    let (g0, g1) = (left + cw + 0.1, left + cw + gap - 0.1);
    let yb = base + 0.9;
    card.line((g0, yb), (g1, yb), 0.04, 0.0);
    card.line((g0, yb - 0.25), (g0, yb + 0.25), 0.04, 0.0);
    card.line((g1, yb - 0.25), (g1, yb + 0.25), 0.04, 0.0);
    let label_size = 0.3;
    let lines = wrap(&words.gap_label, label_size, gap + 0.6)?;
    for (i, line) in lines.iter().enumerate() {
        card.text_centred(
            (g0 + g1) / 2.0,
            yb + 0.35 + i as f64 * 1.2 * label_size,
            label_size,
            line,
            0.0,
        );
    }
    Ok(card)
}

/// An A4 portrait page holding `top` and `bottom` (A5 landscape cards, see [`A5_CM`]) one above
/// the other, with marks in the side margins where to cut them apart.
///
/// # Errors
/// Never for cards of [`A5_CM`]; [`PrintError::BadSize`] is kept for the page's own check.
pub fn two_up(top: &Arc<Drawing>, bottom: Option<&Arc<Drawing>>) -> Result<Drawing, PrintError> {
    let mut page = Drawing::new(A4_CM.0, A4_CM.1)?;
    let half = A5_CM.1;
    page.place(top.clone(), (0.0, 0.0), Rect::new(0.0, 0.0, A5_CM.0, half));
    if let Some(b) = bottom {
        page.place(b.clone(), (0.0, half), Rect::new(0.0, half, A5_CM.0, half));
    }
    page.line((0.0, half), (0.3, half), THIN_CM, 0.0);
    page.line((A4_CM.0 - 0.3, half), (A4_CM.0, half), THIN_CM, 0.0);
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::render;

    #[test]
    fn cards_are_their_size_and_blank() {
        let rects = card_rects();
        assert_eq!(rects.len(), CARDS_PER_PAGE);
        for r in &rects {
            assert!((r.width() - 5.0).abs() < 1e-9 && (r.height() - 7.0).abs() < 1e-9);
            assert!(
                r.x0 >= 1.0 && r.x1 <= 20.0 && r.y0 >= 1.5 && r.y1 <= 28.7,
                "{r:?}"
            );
        }
        let page = card_page("Cut along the marks. One arrow per card.").unwrap();
        let img = render(&page, 20.0).unwrap();
        for r in &rects {
            // Nothing printed on a card, a pixel in from its edges.
            for y in (r.y0 * 20.0) as u32 + 1..(r.y1 * 20.0) as u32 - 1 {
                for x in (r.x0 * 20.0) as u32 + 1..(r.x1 * 20.0) as u32 - 1 {
                    assert_eq!(img.get_pixel(x, y).0[0], 255, "ink on a card at ({x}, {y})");
                }
            }
        }
        // The marks: on the first column's line, above the grid.
        let (x0, y0) = card_grid_origin();
        let p = img
            .get_pixel((x0 * 20.0) as u32, ((y0 - 0.5) * 20.0) as u32)
            .0[0];
        assert!(p < 200, "{p}");
        assert!(card_page(&"word ".repeat(400)).is_err());
    }

    #[test]
    fn sheet_rows_are_marked_outside_their_writing_area() {
        let page = sheet_page("Draw your program in rows.").unwrap();
        let img = render(&page, 20.0).unwrap();
        let rows = sheet_rows();
        for r in &rows {
            let ink = (((r.y0 * 20.0) as u32)..((r.y1 * 20.0) as u32))
                .flat_map(|y| (((r.x0 * 20.0) as u32)..((r.x1 * 20.0) as u32)).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0[0] < 250)
                .count();
            assert_eq!(ink, 0, "a row's writing area is blank");
        }
        // Each row's guide line runs under it.
        for r in &rows {
            let y = ((r.y1 + 0.3) * 20.0) as u32;
            let inked = (((r.x0 + 1.0) * 20.0) as u32..((r.x1 - 1.0) * 20.0) as u32)
                .filter(|&x| img.get_pixel(x, y).0[0] < 250)
                .count();
            assert!(inked > 300, "{inked}");
        }
    }

    #[test]
    fn the_rule_card_and_two_cards_on_a_page() {
        let words = RuleWords {
            title: "How to draw".into(),
            arrows: "↑↓↱↰↻↺"
                .chars()
                .map(|c| (c, "drives".to_string()))
                .collect(),
            rules: vec![
                "One arrow per card.".into(),
                "Draw the head clearly.".into(),
            ],
            gap_label: "a finger".into(),
        };
        let card = Arc::new(rule_card(&words).unwrap());
        assert_eq!(card.size_cm(), A5_CM);
        let page = two_up(&card, Some(&card)).unwrap();
        let img = render(&page, 10.0).unwrap();
        assert_eq!(img.dimensions(), (210, 297));
        // Both halves carry the card: the same ink above and below the cut.
        let ink = |y0: u32, y1: u32| {
            (y0..y1)
                .flat_map(|y| (0..210).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0[0] < 128)
                .count()
        };
        let (a, b) = (ink(0, 148), ink(149, 297));
        assert!(a > 200 && a.abs_diff(b) < a / 20, "{a} {b}");
        let long = RuleWords {
            rules: vec!["word ".repeat(300)],
            ..words
        };
        assert!(rule_card(&long).is_err());
    }
}
