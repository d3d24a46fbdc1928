//! Debugging aid: a contact sheet of glyph images and the masks the pipeline makes of them.
//! `cargo run -p hpl-lab --example dump_masks -- OUT.png IMAGE...`
use image::{Rgb, RgbImage};

fn main() {
    let mut args = std::env::args().skip(1);
    let out = args.next().expect("OUT.png");
    let cell = 128u32;
    let paths: Vec<String> = args.collect();
    let mut sheet = RgbImage::from_pixel(
        cell * 2 * 6,
        cell * paths.len().div_ceil(6) as u32,
        Rgb([255, 0, 255]),
    );
    for (i, path) in paths.iter().enumerate() {
        let bytes = std::fs::read(path).expect("read");
        let photo = hpl_vision::load_photo(&bytes, &Default::default()).expect("load");
        let (cx, cy) = ((i as u32 % 6) * cell * 2, (i as u32 / 6) * cell);
        let input = image::DynamicImage::ImageRgb8(photo.rgb.clone())
            .thumbnail(cell, cell)
            .to_rgb8();
        image::imageops::replace(&mut sheet, &input, cx as i64, cy as i64);
        match hpl_vision::glyph_mask_in_crop(&photo.rgb, None) {
            Ok(mask) => {
                let mask = image::DynamicImage::ImageLuma8(mask).to_rgb8();
                let mask = image::DynamicImage::ImageRgb8(mask)
                    .thumbnail(cell - 4, cell - 4)
                    .to_rgb8();
                image::imageops::replace(&mut sheet, &mask, (cx + cell + 2) as i64, cy as i64 + 2);
            }
            Err(e) => eprintln!("{path}: {e}"),
        }
    }
    sheet.save(out).expect("save");
}
