//! What was read, drawn on the photo — the picture a child checks before the robot moves.
//!
//! Each glyph gets a box and a label with its position in the program, its arrow and its
//! confidence: green when sure, orange (and a `?`) when the child should redraw it. Ignored marks
//! get a thin grey box so a teacher can see that the smudge was seen and skipped. A banner at the
//! top spells the whole program in arrows. The picture is drawn on the working copy of the photo
//! (long side about 1600 px), which is plenty for a phone screen.

use crate::Reading;
use crate::font::font;
use hpl_core::BBox;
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

fn label(image: &mut RgbImage, x: i32, y: i32, text: &str, scale: f32, colour: Rgb<u8>) {
    let (w, h) = text_size(scale, font(), text);
    let pad = (scale / 6.0).ceil() as u32;
    let y = y.max(0);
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
    for (i, s) in reading.symbols.iter().enumerate() {
        let b = to_working(&s.bbox);
        let colour = if s.unsure { UNSURE } else { SURE };
        thick_box(&mut image, &b, thickness, colour);
        let flag = if s.unsure { "?" } else { "" };
        let text = format!(
            "{} {}{} {:.0}%",
            i + 1,
            s.class.arrow(),
            flag,
            s.confidence * 100.0
        );
        let y = b.y0 as i32 - (scale * 1.4) as i32 - thickness as i32;
        let y = if y < 0 {
            b.y1 as i32 + thickness as i32
        } else {
            y
        };
        label(&mut image, b.x0 as i32, y, &text, scale, colour);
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
        )
    };
    label(&mut image, 0, 0, &banner, scale, Rgb([40, 40, 40]));
    image
}
