//! What was read, drawn on the photo — the picture a child checks before the robot moves.
//!
//! Each glyph gets a box and a label with its position in the program, its arrow and its
//! confidence: green when sure, orange (and a `?`) when the child should redraw it. Ignored marks
//! get a thin grey box so a teacher can see that the smudge was seen and skipped; a card that
//! gave no arrow, and the place of a card that was not found, get an orange box of their own. A
//! banner at the top spells the whole program in arrows and says what to check. The picture is drawn on the working copy of the photo
//! (long side about 1600 px), which is plenty for a phone screen.
//!
//! Labels are placed, in program order, at the first of a few spots around their box (above,
//! below, then the same with the right edges aligned, then beside) that stays on the picture
//! and covers no earlier label, no glyph (its own included) and not the banner; when every
//! spot covers something, the one covering least wins (a label covering a label counts ten
//! times as much as one covering a glyph). Arrows drawn close together would otherwise get labels on top of each
//! other, and a child must be able to read every one.

use crate::Reading;
use hpl_core::BBox;
use hpl_print::font;
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_hollow_rect_mut, draw_text_mut, text_size};
use imageproc::rect::Rect;

const SURE: Rgb<u8> = Rgb([20, 160, 60]);
const UNSURE: Rgb<u8> = Rgb([240, 130, 0]);
const IGNORED: Rgb<u8> = Rgb([150, 150, 150]);
const WHITE: Rgb<u8> = Rgb([255, 255, 255]);

fn rect_of(b: &BBox) -> Option<Rect> {
    (b.width() > 0 && b.height() > 0)
        .then(|| Rect::at(b.x0 as i32, b.y0 as i32).of_size(b.width(), b.height()))
}

fn thick_box(image: &mut RgbImage, b: &BBox, thickness: u32, colour: Rgb<u8>) {
    for t in 0..thickness {
        let grown = BBox::new(
            b.x0.saturating_sub(t),
            b.y0.saturating_sub(t),
            (b.x1 + t).min(image.width()),
            (b.y1 + t).min(image.height()),
        );
        if let Some(r) = rect_of(&grown) {
            draw_hollow_rect_mut(image, r, colour);
        }
    }
}

/// Size of a label's filled rectangle and the padding around its text.
fn label_size(text: &str, scale: f32) -> (u32, u32, u32) {
    let (w, h) = text_size(scale, font(), text);
    let pad = (scale / 6.0).ceil() as u32;
    (w + 2 * pad, h + 2 * pad, pad)
}

fn label(image: &mut RgbImage, x: i32, y: i32, text: &str, scale: f32, colour: Rgb<u8>) {
    let (w, h, pad) = label_size(text, scale);
    let (w, h) = (w - 2 * pad, h - 2 * pad);
    draw_filled_rect_mut(
        image,
        Rect::at(x, y).of_size(w + 2 * pad, h + 2 * pad),
        colour,
    );
    draw_text_mut(
        image,
        WHITE,
        x + pad as i32,
        y + pad as i32,
        scale,
        font(),
        text,
    );
}

/// Where the labels of `sizes` (width, height) go next to `boxes`, in order, on a picture of
/// `width` × `height` whose area `reserved` is taken (see the module docs). Each label stays
/// inside the picture where it fits.
fn place_labels(
    boxes: &[BBox],
    sizes: &[(u32, u32)],
    (width, height): (u32, u32),
    reserved: BBox,
    gap: u32,
) -> Vec<BBox> {
    let mut placed: Vec<BBox> = Vec::new();
    for (b, &(w, h)) in boxes.iter().zip(sizes) {
        let (x0, y0, x1, y1) = (b.x0 as i64, b.y0 as i64, b.x1 as i64, b.y1 as i64);
        let (wi, hi, gap) = (w as i64, h as i64, gap as i64);
        let above = y0 - hi - gap;
        let below = y1 + gap;
        let middle = (y0 + y1 - hi) / 2;
        let candidates = [
            (x0, above),
            (x0, below),
            (x1 - wi, above),
            (x1 - wi, below),
            (x1 + gap, middle),
            (x0 - wi - gap, middle),
        ];
        let at = |(x, y): (i64, i64)| {
            let x = x.min(width as i64 - wi).max(0) as u32;
            let y = y.min(height as i64 - hi).max(0) as u32;
            BBox::new(x, y, x + w, y + h)
        };
        let cost = |rect: &BBox| {
            let on_labels: u64 = placed
                .iter()
                .map(|p| rect.intersection_area(p))
                .sum::<u64>()
                + rect.intersection_area(&reserved);
            // Its own glyph included: a spot pushed onto the picture can cover it.
            let on_glyphs: u64 = boxes.iter().map(|o| rect.intersection_area(o)).sum();
            10 * on_labels + on_glyphs
        };
        let mut best = at(candidates[0]);
        let mut best_cost = cost(&best);
        for c in candidates.into_iter().skip(1) {
            if best_cost == 0 {
                break;
            }
            let c = at(c);
            let c_cost = cost(&c);
            if c_cost < best_cost {
                best = c;
                best_cost = c_cost;
            }
        }
        placed.push(best);
    }
    placed
}

/// Draws the reading on a copy of its photo.
pub fn draw(reading: &Reading) -> RgbImage {
    let mut image = reading.photo.rgb.clone();
    let (width, height) = image.dimensions();
    let to_working = |b: &BBox| {
        let s = 1.0 / reading.photo.scale;
        let scaled = b.scaled(s);
        BBox::new(
            scaled.x0.min(width),
            scaled.y0.min(height),
            scaled.x1.min(width),
            scaled.y1.min(height),
        )
    };
    let long_side = image.width().max(image.height()) as f32;
    let scale = (long_side / 55.0).clamp(12.0, 48.0);
    let thickness = (long_side / 400.0).ceil().max(2.0) as u32;
    for b in &reading.rejected {
        thick_box(&mut image, &to_working(b), 1, IGNORED);
    }
    let boxes: Vec<BBox> = reading
        .symbols
        .iter()
        .map(|s| to_working(&s.bbox))
        .collect();
    let texts: Vec<String> = reading
        .symbols
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let flag = if s.unsure { "?" } else { "" };
            format!(
                "{} {}{} {:.0}%",
                i + 1,
                s.class.arrow(),
                flag,
                s.confidence * 100.0
            )
        })
        .collect();
    for (s, b) in reading.symbols.iter().zip(&boxes) {
        let colour = if s.unsure { UNSURE } else { SURE };
        thick_box(&mut image, b, thickness, colour);
    }
    for card in reading.blank_cards.iter().chain(&reading.unfound_cards) {
        thick_box(&mut image, &to_working(card), thickness, UNSURE);
    }
    let banner = if reading.symbols.is_empty() {
        "no arrows found: draw them darker or closer, then take the photo again".to_string()
    } else {
        format!(
            "{} ({} symbols{})",
            reading.program().to_arrows(),
            reading.symbols.len(),
            match reading.unsure_positions().len() {
                0 => String::new(),
                n => format!(", {n} to redraw"),
            }
        ) + if reading.busy_table {
            "; check that every card has a box"
        } else {
            ""
        } + if reading.cards_touch {
            "; cards touch: lay them apart"
        } else {
            ""
        } + match reading.blank_cards.len() {
            0 => String::new(),
            1 => "; 1 card gave no arrow".to_string(),
            n => format!("; {n} cards gave no arrow"),
        }
        .as_str()
            + match reading.unfound_cards.len() {
                0 => String::new(),
                1 => "; 1 card not found: use a darker table".to_string(),
                n => format!("; {n} cards not found: use a darker table"),
            }
            .as_str()
    };
    let (banner_w, banner_h, _) = label_size(&banner, scale);
    let sizes: Vec<(u32, u32)> = texts
        .iter()
        .map(|t| {
            let (w, h, _) = label_size(t, scale);
            (w, h)
        })
        .collect();
    let spots = place_labels(
        &boxes,
        &sizes,
        (width, height),
        BBox::new(0, 0, banner_w, banner_h),
        thickness,
    );
    for ((s, text), spot) in reading.symbols.iter().zip(&texts).zip(spots) {
        let colour = if s.unsure { UNSURE } else { SURE };
        label(
            &mut image,
            spot.x0 as i32,
            spot.y0 as i32,
            text,
            scale,
            colour,
        );
    }
    label(&mut image, 0, 0, &banner, scale, Rgb([40, 40, 40]));
    image
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_of_arrows_drawn_side_by_side_do_not_cover_each_other() {
        // Two glyphs 10 px apart: labels of 120 px, placed above each box's left edge,
        // would overlap by 70 px.
        let boxes = [BBox::new(100, 300, 160, 400), BBox::new(170, 300, 230, 400)];
        let sizes = [(120, 30), (120, 30)];
        let spots = place_labels(&boxes, &sizes, (1000, 800), BBox::new(0, 0, 0, 0), 3);
        assert_eq!(
            spots[0],
            BBox::new(100, 267, 220, 297),
            "the first label stays above its box"
        );
        assert_eq!(
            spots[0].intersection_area(&spots[1]),
            0,
            "labels at {spots:?} overlap"
        );
        for spot in &spots {
            for glyph in &boxes {
                assert_eq!(spot.intersection_area(glyph), 0, "{spots:?}");
            }
        }
    }

    #[test]
    fn a_label_pushed_onto_the_picture_does_not_cover_its_own_glyph() {
        // A glyph at the top edge, clear of the banner: the spot above it is pushed down onto
        // the glyph, so the label goes below.
        let boxes = [BBox::new(900, 10, 960, 80)];
        let spots = place_labels(
            &boxes,
            &[(100, 30)],
            (1000, 800),
            BBox::new(0, 0, 300, 30),
            3,
        );
        assert_eq!(spots[0].intersection_area(&boxes[0]), 0, "{spots:?}");
    }

    #[test]
    fn labels_stay_on_the_picture_and_off_the_banner() {
        // A glyph in the top-right corner, under the banner's row.
        let boxes = [BBox::new(950, 5, 995, 60)];
        let banner = BBox::new(0, 0, 1000, 30);
        let spots = place_labels(&boxes, &[(120, 30)], (1000, 800), banner, 3);
        let spot = spots[0];
        assert!(spot.x1 <= 1000 && spot.y1 <= 800, "{spots:?}");
        assert_eq!((spot.width(), spot.height()), (120, 30));
        assert_eq!(spot.intersection_area(&banner), 0);
        assert_eq!(spot.intersection_area(&boxes[0]), 0);
    }
}
