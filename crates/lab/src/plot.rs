//! A confusion matrix as a picture: rows are the true classes, columns the predicted ones, as in
//! the study's table. Each cell is shaded by the share of its row (so a weak class stands out
//! whatever its support) and shows the count; the diagonal is green, mistakes red.

use hpl_classify::ConfusionMatrix;
use hpl_core::{SYMBOL_COUNT, Symbol};
use hpl_print::font;
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_text_mut, text_size};
use imageproc::rect::Rect;

const CELL: u32 = 90;
const LEFT: u32 = 190;
const TOP: u32 = 150;

fn centred(image: &mut RgbImage, cx: i32, cy: i32, text: &str, scale: f32, colour: Rgb<u8>) {
    let (w, h) = text_size(scale, font(), text);
    draw_text_mut(
        image,
        colour,
        cx - w as i32 / 2,
        cy - h as i32 / 2,
        scale,
        font(),
        text,
    );
}

fn mix(a: [u8; 3], b: [u8; 3], t: f64) -> Rgb<u8> {
    let t = t.clamp(0.0, 1.0);
    Rgb(std::array::from_fn(|i| {
        (a[i] as f64 * (1.0 - t) + b[i] as f64 * t).round() as u8
    }))
}

/// Renders the matrix with a title line (e.g. the classifier and its accuracy).
pub fn confusion_matrix(matrix: &ConfusionMatrix, title: &str) -> RgbImage {
    let n = SYMBOL_COUNT as u32;
    let width = LEFT + n * CELL + 30;
    let height = TOP + n * CELL + 80;
    let mut image = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let black = Rgb([20, 20, 20]);
    draw_text_mut(&mut image, black, 12, 10, 26.0, font(), title);
    let summary = format!(
        "accuracy {:.1}%   macro-F1 {:.3}   n = {}",
        matrix.accuracy() * 100.0,
        matrix.macro_f1(),
        matrix.total()
    );
    draw_text_mut(&mut image, black, 12, 44, 20.0, font(), &summary);
    centred(
        &mut image,
        (LEFT + n * CELL / 2) as i32,
        96,
        "predicted",
        18.0,
        black,
    );
    draw_text_mut(&mut image, black, 12, 96, 18.0, font(), "true ↓");
    for (j, s) in Symbol::ALL.iter().enumerate() {
        let cx = (LEFT + j as u32 * CELL + CELL / 2) as i32;
        centred(
            &mut image,
            cx,
            (TOP - 22) as i32,
            &s.arrow().to_string(),
            30.0,
            black,
        );
        let cy = (TOP + j as u32 * CELL + CELL / 2) as i32;
        draw_text_mut(
            &mut image,
            black,
            12,
            cy - 12,
            22.0,
            font(),
            &format!("{} {}", s.arrow(), s.id()),
        );
    }
    for (i, row) in matrix.counts.iter().enumerate() {
        let row_total: u64 = row.iter().sum();
        for (j, &count) in row.iter().enumerate() {
            let share = if row_total == 0 {
                0.0
            } else {
                count as f64 / row_total as f64
            };
            let colour = if i == j {
                mix([255, 255, 255], [30, 150, 70], share)
            } else {
                mix([255, 255, 255], [210, 40, 40], (share * 3.0).min(1.0))
            };
            let x = (LEFT + j as u32 * CELL) as i32;
            let y = (TOP + i as u32 * CELL) as i32;
            draw_filled_rect_mut(
                &mut image,
                Rect::at(x + 1, y + 1).of_size(CELL - 2, CELL - 2),
                colour,
            );
            let text_colour = if share > 0.55 {
                Rgb([255, 255, 255])
            } else {
                black
            };
            centred(
                &mut image,
                x + CELL as i32 / 2,
                y + CELL as i32 / 2,
                &count.to_string(),
                24.0,
                text_colour,
            );
        }
    }
    let f1s: Vec<String> = (0..SYMBOL_COUNT)
        .map(|c| {
            matrix
                .f1(c)
                .map(|f| format!("{} {:.2}", Symbol::ALL[c].arrow(), f))
                .unwrap_or_else(|| format!("{} –", Symbol::ALL[c].arrow()))
        })
        .collect();
    draw_text_mut(
        &mut image,
        black,
        12,
        (TOP + n * CELL + 24) as i32,
        20.0,
        font(),
        &format!("F1: {}", f1s.join("   ")),
    );
    image
}
