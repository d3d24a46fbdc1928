//! End-to-end tests on drawn images.

use hpl_core::{BBox, LayoutMode};
use hpl_vision::*;
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_hollow_circle_mut, draw_line_segment_mut};
use imageproc::rect::Rect;

fn thick_line(img: &mut RgbImage, a: (f32, f32), b: (f32, f32), t: i32, c: Rgb<u8>) {
    for dx in -t / 2..=t / 2 {
        for dy in -t / 2..=t / 2 {
            draw_line_segment_mut(
                img,
                (a.0 + dx as f32, a.1 + dy as f32),
                (b.0 + dx as f32, b.1 + dy as f32),
                c,
            );
        }
    }
}

/// An up arrow in a `s × s` box at (x, y): a shaft and a detached V head.
fn up_arrow(img: &mut RgbImage, x: f32, y: f32, s: f32, t: i32, c: Rgb<u8>) {
    let cx = x + s / 2.0;
    thick_line(img, (cx, y + 0.25 * s), (cx, y + s), t, c);
    // Head, detached by a small gap above the shaft.
    thick_line(img, (cx - 0.3 * s, y + 0.3 * s), (cx, y), t, c);
    thick_line(img, (cx, y), (cx + 0.3 * s, y + 0.3 * s), t, c);
}

fn paper(w: u32, h: u32) -> RgbImage {
    RgbImage::from_pixel(w, h, Rgb([235, 232, 225]))
}

fn photo(rgb: RgbImage) -> Photo {
    let (w, h) = rgb.dimensions();
    Photo {
        rgb,
        scale: 1.0,
        original_width: w,
        original_height: h,
    }
}

fn contains(outer: &BBox, inner: &BBox, slack: u32) -> bool {
    outer.x0 <= inner.x0 + slack
        && outer.y0 <= inner.y0 + slack
        && outer.x1 + slack >= inner.x1
        && outer.y1 + slack >= inner.y1
}

/// An empty 1600×1200 grey table to lay cards on.
fn grey_table() -> RgbImage {
    RgbImage::from_pixel(1600, 1200, Rgb([70, 70, 75]))
}

/// The photo is read as cards, one glyph per card in `truth`'s order, each overlapping its
/// true box by more than `min_iou`.
fn assert_cards_read(img: RgbImage, truth: &[BBox], min_iou: f64) {
    let page = analyse(&photo(img), None).unwrap();
    assert_eq!(page.mode, LayoutMode::Cards);
    let boxes: Vec<BBox> = page.glyphs.iter().map(|g| g.bbox).collect();
    assert_eq!(boxes.len(), truth.len(), "{boxes:?}");
    for (k, (b, t)) in boxes.iter().zip(truth).enumerate() {
        assert!(b.iou(t) > min_iou, "card {k}: {b:?} vs {t:?}");
    }
}

#[test]
fn blank_page_has_no_glyphs() {
    let mut img = paper(1200, 900);
    // Mild noise so the thresholds see something.
    for (i, p) in img.pixels_mut().enumerate() {
        let n = ((i * 2654435761) >> 13) % 7;
        p.0[0] = p.0[0].saturating_sub(n as u8);
    }
    let page = analyse(&photo(img), None).unwrap();
    assert!(
        page.glyphs.is_empty(),
        "{:?}",
        page.glyphs.iter().map(|g| g.bbox).collect::<Vec<_>>()
    );
}

#[test]
fn single_arrow_with_detached_head() {
    let mut img = paper(800, 600);
    up_arrow(&mut img, 300.0, 200.0, 150.0, 6, Rgb([30, 30, 40]));
    let page = analyse(&photo(img), Some(LayoutMode::Sheet)).unwrap();
    assert_eq!(page.glyphs.len(), 1);
    let b = page.glyphs[0].bbox;
    assert!(contains(&BBox::new(325, 197, 455, 353), &b, 2), "{b:?}");
    assert!(b.height() > 140 && b.width() > 80, "{b:?}");
    let m = &page.glyphs[0].mask;
    assert_eq!((m.width(), m.height()), (b.width(), b.height()));
}

#[test]
fn hundred_arrows_in_order() {
    let mut img = paper(1600, 1200);
    let mut truth = Vec::new();
    for r in 0..10 {
        for c in 0..10 {
            let x = 60.0 + c as f32 * 150.0;
            let y = 40.0 + r as f32 * 112.0 + c as f32 * 2.0; // slight slope
            up_arrow(&mut img, x, y, 80.0, 4, Rgb([20, 20, 90]));
            truth.push((x + 40.0, y + 40.0));
        }
    }
    let page = analyse(&photo(img), None).unwrap();
    assert_eq!(page.mode, LayoutMode::Sheet);
    assert_eq!(page.glyphs.len(), 100);
    for (k, g) in page.glyphs.iter().enumerate() {
        let (cx, cy) = g.bbox.center();
        let (tx, ty) = truth[k];
        assert!(
            (cx - tx as f64).abs() < 15.0 && (cy - ty as f64).abs() < 15.0,
            "glyph {k} at {cx},{cy}, expected {tx},{ty}"
        );
        assert_eq!(g.row, k / 10);
    }
}

#[test]
fn ruled_paper_and_uneven_light() {
    let (w, h) = (1200u32, 900u32);
    let mut img = paper(w, h);
    // Blue rulings every 40 px, slightly sloped, and a red margin line.
    for k in 0..22 {
        let y = 20.0 + k as f32 * 40.0;
        draw_line_segment_mut(
            &mut img,
            (0.0, y),
            (w as f32, y + 12.0),
            Rgb([150, 170, 225]),
        );
        draw_line_segment_mut(
            &mut img,
            (0.0, y + 1.0),
            (w as f32, y + 13.0),
            Rgb([150, 170, 225]),
        );
    }
    thick_line(
        &mut img,
        (100.0, 0.0),
        (100.0, h as f32),
        2,
        Rgb([220, 120, 120]),
    );
    let xs = [250.0, 450.0, 650.0, 850.0];
    for &x in &xs {
        up_arrow(&mut img, x, 300.0, 140.0, 5, Rgb([40, 40, 40]));
    }
    // Lighting gradient: darker to the right and bottom.
    for (x, y, p) in img.enumerate_pixels_mut() {
        let f = 1.0 - 0.35 * (x as f32 / w as f32) - 0.15 * (y as f32 / h as f32);
        for c in 0..3 {
            p.0[c] = (p.0[c] as f32 * f) as u8;
        }
    }
    let page = analyse(&photo(img), None).unwrap();
    let boxes: Vec<BBox> = page.glyphs.iter().map(|g| g.bbox).collect();
    assert_eq!(page.glyphs.len(), 4, "{boxes:?}");
    for (g, &x) in page.glyphs.iter().zip(&xs) {
        let truth = BBox::new(x as u32 + 28, 298, x as u32 + 112, 442);
        assert!(g.bbox.iou(&truth) > 0.7, "{:?} vs {truth:?}", g.bbox);
    }
}

#[test]
fn pencil_and_colours() {
    // A sheet's proportions: the shafts are a sixth of its height. (On a page only 3.5 shafts
    // high, five aligned shafts pass for a family of rulings and are divided out.)
    let mut img = paper(1200, 800);
    let colours = [
        Rgb([150, 150, 150]),
        Rgb([220, 40, 40]),
        Rgb([40, 170, 60]),
        Rgb([140, 60, 170]),
        Rgb([240, 150, 30]),
    ];
    for (i, &c) in colours.iter().enumerate() {
        up_arrow(
            &mut img,
            100.0 + i as f32 * 200.0,
            150.0,
            140.0,
            if i == 0 { 3 } else { 8 },
            c,
        );
    }
    let page = analyse(&photo(img), None).unwrap();
    assert_eq!(
        page.glyphs.len(),
        5,
        "{:?}",
        page.glyphs.iter().map(|g| g.bbox).collect::<Vec<_>>()
    );
}

#[test]
fn loop_with_head_and_title() {
    let mut img = paper(1200, 800);
    // A printed-looking title: a row of small marks.
    for k in 0..20 {
        let x = 300 + k * 28;
        draw_filled_rect_mut(&mut img, Rect::at(x, 60).of_size(16, 22), Rgb([20, 20, 20]));
    }
    // Rotation arrow: a circle plus a detached head.
    for r in 60..64 {
        draw_hollow_circle_mut(&mut img, (400, 400), r, Rgb([30, 30, 30]));
    }
    thick_line(
        &mut img,
        (455.0, 330.0),
        (475.0, 360.0),
        4,
        Rgb([30, 30, 30]),
    );
    thick_line(
        &mut img,
        (475.0, 360.0),
        (495.0, 335.0),
        4,
        Rgb([30, 30, 30]),
    );
    up_arrow(&mut img, 700.0, 330.0, 140.0, 5, Rgb([30, 30, 30]));
    // A dot far from anything.
    draw_filled_rect_mut(
        &mut img,
        Rect::at(1000, 700).of_size(5, 5),
        Rgb([30, 30, 30]),
    );
    let page = analyse(&photo(img), None).unwrap();
    let boxes: Vec<BBox> = page.glyphs.iter().map(|g| g.bbox).collect();
    assert_eq!(boxes.len(), 2, "{boxes:?} rejected {:?}", page.rejected);
    assert!(boxes[0].x0 < 345 && boxes[0].x1 > 490, "{:?}", boxes[0]);
    assert!(!page.rejected.is_empty());
}

fn cards_scene(rotate: bool) -> (RgbImage, Vec<BBox>) {
    let mut img = RgbImage::from_pixel(1600, 1200, Rgb([90, 70, 55])); // wooden table
    for (i, p) in img.pixels_mut().enumerate() {
        let n = (((i / 7) * 2654435761) >> 11) % 9;
        p.0[1] = p.0[1].saturating_add(n as u8);
    }
    let colours = [
        Rgb([250, 250, 245]),
        Rgb([250, 230, 200]),
        Rgb([210, 235, 250]),
        Rgb([250, 245, 190]),
    ];
    let mut glyph_boxes = Vec::new();
    for r in 0..2 {
        for c in 0..4 {
            let x = 120 + c * 360 + if rotate { r * 20 } else { 0 };
            let y = 150 + r * 480 + if rotate { c * 15 } else { 0 };
            draw_filled_rect_mut(
                &mut img,
                Rect::at(x, y).of_size(280, 390),
                colours[(r * 4 + c) as usize % 4],
            );
            let ink = if c % 2 == 0 {
                Rgb([30, 30, 160])
            } else {
                Rgb([200, 30, 60])
            };
            up_arrow(&mut img, x as f32 + 60.0, y as f32 + 90.0, 160.0, 8, ink);
            glyph_boxes.push(BBox::new(
                x as u32 + 88,
                y as u32 + 86,
                x as u32 + 192,
                y as u32 + 254,
            ));
        }
    }
    (img, glyph_boxes)
}

#[test]
fn cards_on_a_table() {
    let (img, truth) = cards_scene(true);
    let page = analyse(&photo(img), None).unwrap();
    assert_eq!(page.mode, LayoutMode::Cards);
    let boxes: Vec<BBox> = page.glyphs.iter().map(|g| g.bbox).collect();
    assert_eq!(boxes.len(), 8, "{boxes:?}");
    for (k, (b, t)) in boxes.iter().zip(&truth).enumerate() {
        assert!(b.iou(t) > 0.7, "card {k}: {b:?} vs {t:?}");
        assert_eq!(page.glyphs[k].row, k / 4);
    }
}

#[test]
fn glyph_mask_from_crop() {
    let mut img = RgbImage::from_pixel(120, 120, Rgb([240, 240, 235]));
    // Ruling across the crop, a speck and the arrow.
    draw_line_segment_mut(&mut img, (0.0, 60.0), (119.0, 62.0), Rgb([150, 170, 225]));
    draw_filled_rect_mut(&mut img, Rect::at(5, 110).of_size(2, 2), Rgb([40, 40, 40]));
    up_arrow(&mut img, 20.0, 15.0, 80.0, 4, Rgb([40, 40, 40]));
    let m = glyph_mask_from_image(&img).unwrap();
    assert!((78..=90).contains(&m.height()), "{:?}", m.dimensions());
    assert!((44..=56).contains(&m.width()), "{:?}", m.dimensions());
    let blank = RgbImage::from_pixel(64, 64, Rgb([240, 240, 235]));
    assert!(matches!(
        glyph_mask_from_image(&blank),
        Err(VisionError::NoInk)
    ));
}

/// Four cards on a dark table: a plain one, two squared ones whose grid is darker than the
/// midpoint between card and table (it would cut the card into cells, one of which would be
/// taken for the card), and one with a faint pencil arrow, too faint to count as ink evidence in
/// the layout (a blank patch, by that evidence alone).
#[test]
fn squared_and_faintly_drawn_cards() {
    let mut img = grey_table();
    let mut truth = Vec::new();
    for c in 0..4u32 {
        let (x, y) = (120 + c as i32 * 360, 400);
        draw_filled_rect_mut(
            &mut img,
            Rect::at(x, y).of_size(280, 390),
            Rgb([248, 248, 244]),
        );
        if c == 1 || c == 2 {
            for k in 1..14 {
                let gx = (x + k * 20) as f32;
                draw_line_segment_mut(
                    &mut img,
                    (gx, y as f32),
                    (gx, (y + 389) as f32),
                    Rgb([120, 140, 190]),
                );
            }
            for k in 1..19 {
                let gy = (y + k * 20) as f32;
                draw_line_segment_mut(
                    &mut img,
                    (x as f32, gy),
                    ((x + 279) as f32, gy),
                    Rgb([120, 140, 190]),
                );
            }
        }
        let (ink, t) = if c == 3 {
            (Rgb([222, 222, 222]), 2) // about 10 % darker than the card
        } else {
            (Rgb([30, 30, 160]), 6)
        };
        up_arrow(&mut img, x as f32 + 60.0, y as f32 + 90.0, 160.0, t, ink);
        truth.push(BBox::new(
            x as u32 + 88,
            y as u32 + 86,
            x as u32 + 192,
            y as u32 + 254,
        ));
    }
    assert_cards_read(img, &truth, 0.6);
}

/// Three cards whose loop has a tail running into the card's left edge: the stroke opens the
/// loop to the table, and the card's outline (its bright pixels with their holes filled) loses
/// the loop and the paper inside it, until the card's convex hull gives them back.
#[test]
fn a_stroke_that_runs_into_the_card_edge_keeps_its_glyph() {
    let mut img = grey_table();
    let mut truth = Vec::new();
    for c in 0..3u32 {
        let (x, y) = (150 + c as i32 * 460, 400);
        draw_filled_rect_mut(
            &mut img,
            Rect::at(x, y).of_size(300, 380),
            Rgb([248, 248, 244]),
        );
        let (cx, cy, r) = (x + 160, y + 190, 100);
        for k in -3..=3 {
            draw_hollow_circle_mut(&mut img, (cx, cy), r + k, Rgb([40, 150, 40]));
        }
        // The tail: from the loop's left side out past the card's left edge.
        thick_line(
            &mut img,
            ((cx - r) as f32, cy as f32),
            ((x - 3) as f32, (cy + 20) as f32),
            7,
            Rgb([40, 150, 40]),
        );
        truth.push(BBox::new(
            x as u32,
            (cy - r - 3) as u32,
            (cx + r + 4) as u32,
            (cy + r + 4) as u32,
        ));
    }
    assert_cards_read(img, &truth, 0.8);
}

/// A blank card among drawn ones gives no glyph, even with paper grain and JPEG noise on it:
/// a card that comes out blank is binarised again at lower thresholds (`cards`), and that
/// last try must not turn the grain of an empty card into a symbol.
#[test]
fn a_blank_card_among_drawn_ones_gives_no_glyph() {
    let mut img = grey_table();
    let mut truth = Vec::new();
    for c in 0..3u32 {
        let (x, y) = (200 + c * 420, 400);
        draw_filled_rect_mut(
            &mut img,
            Rect::at(x as i32, y as i32).of_size(280, 390),
            Rgb([238, 236, 228]),
        );
        if c != 1 {
            up_arrow(
                &mut img,
                x as f32 + 60.0,
                y as f32 + 90.0,
                160.0,
                6,
                Rgb([60, 60, 70]),
            );
            truth.push(BBox::new(x + 88, y + 86, x + 192, y + 254));
        }
    }
    // Paper grain: a deterministic ±8 level texture over the whole photo, then JPEG.
    for (i, p) in img.pixels_mut().enumerate() {
        let n = ((i as u64).wrapping_mul(2654435761) >> 13) % 17;
        for v in p.0.iter_mut() {
            *v = (*v as i32 + n as i32 - 8).clamp(0, 255) as u8;
        }
    }
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 75)
        .encode_image(&img)
        .unwrap();
    let img = image::load_from_memory(&jpeg).unwrap().to_rgb8();
    let page = analyse(&photo(img.clone()), None).unwrap();
    // The blank card is found and said to hold no arrow: it lies between the other two.
    assert_eq!(page.blank_cards.len(), 1, "{:?}", page.blank_cards);
    let (cx, _) = page.blank_cards[0].center();
    assert!((620.0..900.0).contains(&cx), "{:?}", page.blank_cards);
    assert_cards_read(img, &truth, 0.5);
}
