//! Debugging aid: a contact sheet of the glyphs on synthetic photos that `hpl read` reads wrong,
//! each as cropped from the photo beside the page's mask of it, with a caption line on stderr.
//! With `UNSURE_LOOPS` set, the ↻ and ↺ it reads right but flags unsure instead.
//! `[UNSURE_LOOPS=1] cargo run --release -p hpl-lab --example wrong_glyphs -- DIR OUT.png`
use hpl_core::GroundTruth;
use hpl_reader::{Model, Reader};
use image::{Rgb, RgbImage};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("DIR"));
    let out = args.next().expect("OUT.png");
    let reader = Reader::new(Model::shipped().expect("model"));
    let unsure_loops = std::env::var_os("UNSURE_LOOPS").is_some();
    let mut cells: Vec<(RgbImage, RgbImage)> = Vec::new();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    for json in files {
        let truth: GroundTruth =
            serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("truth");
        let photo_path = json.with_extension("jpg");
        let Ok(reading) = reader.read_file(&photo_path, None) else {
            continue;
        };
        let photo = &reading.photo;
        for s in &reading.symbols {
            let Some(t) = truth.symbols.iter().find(|t| t.bbox.iou(&s.bbox) >= 0.5) else {
                continue;
            };
            if unsure_loops {
                if s.class != t.class
                    || !s.unsure
                    || !matches!(
                        s.class,
                        hpl_core::Symbol::RotateLeft | hpl_core::Symbol::RotateRight
                    )
                {
                    continue;
                }
            } else if s.class == t.class {
                continue;
            }
            eprintln!(
                "{} {}: {} read as {} ({:.0} %)",
                cells.len(),
                photo_path.file_name().unwrap().to_string_lossy(),
                t.class.arrow(),
                s.class.arrow(),
                100.0 * s.confidence
            );
            // The box in the working copy's pixels, with a margin of a fifth of its size.
            let bb = s.bbox.scaled(1.0 / photo.scale);
            let m = (bb.width().max(bb.height()) as f64 * 0.2).ceil() as u32;
            let (x0, y0) = (bb.x0.saturating_sub(m), bb.y0.saturating_sub(m));
            let x1 = (bb.x1 + m).min(photo.rgb.width());
            let y1 = (bb.y1 + m).min(photo.rgb.height());
            let crop = image::imageops::crop_imm(&photo.rgb, x0, y0, x1 - x0, y1 - y0).to_image();
            cells.push((
                crop,
                image::DynamicImage::ImageLuma8(s.mask.clone()).to_rgb8(),
            ));
        }
    }
    let cell = 128u32;
    let mut sheet = RgbImage::from_pixel(
        cell * 2 * 6,
        cell * cells.len().div_ceil(6).max(1) as u32,
        Rgb([255, 0, 255]),
    );
    for (i, (crop, mask)) in cells.iter().enumerate() {
        let (cx, cy) = ((i as u32 % 6) * cell * 2, (i as u32 / 6) * cell);
        let a = image::DynamicImage::ImageRgb8(crop.clone()).thumbnail(cell - 2, cell - 2);
        let b = image::DynamicImage::ImageRgb8(mask.clone()).thumbnail(cell - 2, cell - 2);
        image::imageops::replace(&mut sheet, &a.to_rgb8(), cx as i64, cy as i64);
        image::imageops::replace(&mut sheet, &b.to_rgb8(), (cx + cell) as i64, cy as i64);
    }
    sheet.save(out).expect("save");
}
