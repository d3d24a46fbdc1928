//! Writes example glyph crops and pages to /tmp/synth-preview (or the folder given).

use hpl_core::{LayoutMode, Symbol};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/synth-preview".into()),
    );
    std::fs::create_dir_all(&out)?;
    // A contact sheet of glyph crops: 6 classes × 12 seeds.
    let cell = 140u32;
    let mut sheet = image::RgbImage::from_pixel(cell * 12, cell * 6, image::Rgb([255, 255, 255]));
    let t = Instant::now();
    for (r, s) in Symbol::ALL.iter().enumerate() {
        for c in 0..12u32 {
            let g = render_glyph_scaled(*s, c as u64 + 100 * r as u64, cell);
            image::imageops::overlay(&mut sheet, &g, (c * cell) as i64, (r as u32 * cell) as i64);
        }
    }
    println!("72 glyphs in {:?}", t.elapsed());
    sheet.save(out.join("glyphs.png"))?;
    for seed in 0..6u64 {
        let mode = if seed % 2 == 0 {
            LayoutMode::Sheet
        } else {
            LayoutMode::Cards
        };
        let t = Instant::now();
        let (img, truth) = hpl_synth::render_page(seed, Some(mode));
        println!(
            "page {seed} ({}) in {:?}: {}",
            mode.id(),
            t.elapsed(),
            truth.program()
        );
        let mut boxed = img.clone();
        for s in &truth.symbols {
            let b = s.bbox;
            for x in b.x0..b.x1 {
                boxed.put_pixel(x, b.y0, image::Rgb([255, 0, 255]));
                boxed.put_pixel(x, b.y1 - 1, image::Rgb([255, 0, 255]));
            }
            for y in b.y0..b.y1 {
                boxed.put_pixel(b.x0, y, image::Rgb([255, 0, 255]));
                boxed.put_pixel(b.x1 - 1, y, image::Rgb([255, 0, 255]));
            }
        }
        img.save(out.join(format!("page_{seed}.jpg")))?;
        image::imageops::resize(
            &boxed,
            boxed.width() / 2,
            boxed.height() / 2,
            image::imageops::FilterType::Triangle,
        )
        .save(out.join(format!("page_{seed}_boxes.png")))?;
    }
    let t = Instant::now();
    let _ = hpl_synth::render_page_sized(42, None, 4032, 3024);
    println!("4032x3024 page in {:?}", t.elapsed());
    Ok(())
}

fn render_glyph_scaled(s: Symbol, seed: u64, cell: u32) -> image::RgbImage {
    let g = hpl_synth::render_glyph(s, seed);
    let k = (cell as f32 - 4.0) / g.width().max(g.height()) as f32;
    let k = k.min(1.0);
    image::imageops::resize(
        &g,
        ((g.width() as f32 * k) as u32).max(1),
        ((g.height() as f32 * k) as u32).max(1),
        image::imageops::FilterType::Triangle,
    )
}
