//! Measurement on the JPEG pages written by `hpl synth sheets` into `data/pages` (not in git):
//! `cargo test --release -p hpl-vision --test jpeg_pages -- --ignored --nocapture`
//! (`HPL_PAGES=dir`, `HPL_N=40`; `HPL_DUMP_PAGES=1` writes overlays to `/tmp/hpl_dump`).

use hpl_core::{BBox, LayoutMode};
use hpl_vision::*;

/// Minimal reader of the ground-truth JSON: mode and symbol boxes `[x0, y0, x1, y1]`.
fn parse_truth(text: &str) -> (LayoutMode, Vec<BBox>) {
    let mode = if text.contains("\"mode\": \"cards\"") || text.contains("\"mode\":\"cards\"") {
        LayoutMode::Cards
    } else {
        LayoutMode::Sheet
    };
    let mut boxes = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("\"box\"") {
        rest = &rest[i + 5..];
        let a = rest.find('[').unwrap();
        let b = rest.find(']').unwrap();
        let v: Vec<u32> = rest[a + 1..b]
            .split(',')
            .map(|s| s.trim().parse::<f64>().unwrap().round() as u32)
            .collect();
        boxes.push(BBox {
            x0: v[0],
            y0: v[1],
            x1: v[2],
            y1: v[3],
        });
        rest = &rest[b..];
    }
    (mode, boxes)
}

#[test]
#[ignore]
fn jpeg_pages() {
    let dir = std::env::var("HPL_PAGES")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/pages").to_string());
    let dir = std::path::PathBuf::from(dir);
    if !dir.is_dir() {
        println!("no page folder {}: skipped", dir.display());
        return;
    }
    let n: usize = std::env::var("HPL_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let dump = std::env::var("HPL_DUMP_PAGES").is_ok();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    files.sort();
    files.truncate(n);
    let (mut pages, mut exact, mut matched, mut truth_total, mut found_total, mut mode_ok) =
        (0, 0, 0, 0, 0, 0);
    let mut per_mode = [(0usize, 0usize, 0usize); 2];
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f.with_extension("json")) else {
            continue;
        };
        let (mode, truth) = parse_truth(&text);
        let photo = load_photo_file(f, &LoadOptions::default()).unwrap();
        let page = analyse(&photo, None).unwrap();
        let boxes: Vec<BBox> = page
            .glyphs
            .iter()
            .map(|g| g.bbox.scaled(photo.scale))
            .collect();
        let mut used = vec![false; boxes.len()];
        let mut m = 0;
        for t in &truth {
            let best = boxes
                .iter()
                .enumerate()
                .filter(|(j, b)| !used[*j] && b.iou(t) >= 0.5)
                .max_by(|a, b| a.1.iou(t).total_cmp(&b.1.iou(t)));
            if let Some((j, _)) = best {
                used[j] = true;
                m += 1;
            }
        }
        println!(
            "{}: {:?} (found {:?}) truth {} found {} matched {}",
            f.file_name().unwrap().to_string_lossy(),
            mode,
            page.mode,
            truth.len(),
            boxes.len(),
            m
        );
        pages += 1;
        truth_total += truth.len();
        found_total += boxes.len();
        matched += m;
        exact += (boxes.len() == truth.len()) as usize;
        mode_ok += (page.mode == mode) as usize;
        let k = (mode == LayoutMode::Cards) as usize;
        per_mode[k].0 += truth.len();
        per_mode[k].1 += m;
        per_mode[k].2 += 1;
        if dump {
            let mut rgb = photo.rgb.clone();
            let s = 1.0 / photo.scale;
            let mut draw = |b: &BBox, c: [u8; 3]| {
                for x in b.x0..b.x1.min(rgb.width()) {
                    for y in [b.y0, b.y1.saturating_sub(1)] {
                        if y < rgb.height() {
                            rgb.put_pixel(x, y, image::Rgb(c));
                        }
                    }
                }
                for y in b.y0..b.y1.min(rgb.height()) {
                    for x in [b.x0, b.x1.saturating_sub(1)] {
                        if x < rgb.width() {
                            rgb.put_pixel(x, y, image::Rgb(c));
                        }
                    }
                }
            };
            for t in &truth {
                draw(&t.scaled(s), [0, 200, 0]);
            }
            for g in &page.glyphs {
                draw(&g.bbox, [255, 0, 0]);
            }
            for r in &page.rejected {
                draw(r, [0, 0, 255]);
            }
            let stem = f.file_stem().unwrap().to_string_lossy().to_string();
            std::fs::create_dir_all("/tmp/hpl_dump").unwrap();
            rgb.save(format!("/tmp/hpl_dump/{stem}.png")).unwrap();
            page.ink
                .save(format!("/tmp/hpl_dump/{stem}_ink.png"))
                .unwrap();
        }
    }
    let recall = matched as f64 / truth_total.max(1) as f64;
    let precision = matched as f64 / found_total.max(1) as f64;
    println!(
        "JPEG pages: {pages}, exact-count {exact}/{pages}, mode {mode_ok}/{pages}, \
         recall {recall:.3}, precision {precision:.3}, extra {}; sheet recall {:.3} ({} pages), \
         cards recall {:.3} ({} pages)",
        found_total - matched,
        per_mode[0].1 as f64 / per_mode[0].0.max(1) as f64,
        per_mode[0].2,
        per_mode[1].1 as f64 / per_mode[1].0.max(1) as f64,
        per_mode[1].2,
    );
}
