//! Debugging aid: the binarised ink map the sheet/card analysis ends with (after ruling removal),
//! with accepted glyph boxes in green and rejected groups in red.
//! `cargo run --release -p hpl-vision --example dump_ink -- PHOTO OUT.png [WORKING_PX]`
use image::{Rgb, RgbImage};

fn main() {
    let mut args = std::env::args().skip(1);
    let photo_path = args.next().expect("PHOTO");
    let out = args.next().expect("OUT.png");
    let bytes = std::fs::read(&photo_path).expect("read photo");
    let mut options = hpl_vision::LoadOptions::default();
    if let Some(px) = args.next().and_then(|a| a.parse().ok()) {
        options.working_long_side = px;
        options.min_long_side = px;
    }
    let photo = hpl_vision::load_photo(&bytes, &options).expect("load photo");
    let page = hpl_vision::analyse(&photo, None).expect("analyse");
    let (w, h) = page.ink.dimensions();
    let mut img = RgbImage::from_fn(w, h, |x, y| {
        if page.ink.get_pixel(x, y).0[0] != 0 {
            Rgb([0, 0, 0])
        } else {
            let p = photo.rgb.get_pixel(x, y).0;
            Rgb(p.map(|v| 200 + v / 5))
        }
    });
    let mut frame = |b: hpl_core::BBox, c: Rgb<u8>| {
        for x in b.x0..b.x1.min(w) {
            for y in [b.y0, b.y1.saturating_sub(1).min(h - 1)] {
                img.put_pixel(x, y, c);
            }
        }
        for y in b.y0..b.y1.min(h) {
            for x in [b.x0, b.x1.saturating_sub(1).min(w - 1)] {
                img.put_pixel(x, y, c);
            }
        }
    };
    for b in &page.rejected {
        frame(*b, Rgb([230, 0, 0]));
    }
    for g in &page.glyphs {
        frame(g.bbox, Rgb([0, 180, 0]));
    }
    println!(
        "{:?}: {} glyphs, {} rejected",
        page.mode,
        page.glyphs.len(),
        page.rejected.len()
    );
    img.save(out).expect("save");
}
