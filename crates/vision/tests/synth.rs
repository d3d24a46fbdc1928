//! Comparison with the synthetic generator's ground truth: 20 sheets + 20 cards.

use hpl_core::{BBox, LayoutMode};
use hpl_vision::*;

struct PageScore {
    truth: usize,
    found: usize,
    matched: usize,
    mode_ok: bool,
    order_ok: bool,
}

fn score(seed: u64, mode: LayoutMode) -> PageScore {
    let (img, gt) = hpl_synth::render_page(seed, Some(mode));
    let photo = photo_from_rgb(img, &LoadOptions::default());
    let page = analyse(&photo, None).unwrap();
    let boxes: Vec<BBox> = page
        .glyphs
        .iter()
        .map(|g| g.bbox.scaled(photo.scale))
        .collect();
    let mut used = vec![false; boxes.len()];
    let mut assign = Vec::new();
    for t in &gt.symbols {
        let best = boxes
            .iter()
            .enumerate()
            .filter(|(j, b)| !used[*j] && b.iou(&t.bbox) >= 0.5)
            .max_by(|a, b| a.1.iou(&t.bbox).total_cmp(&b.1.iou(&t.bbox)));
        if let Some((j, _)) = best {
            used[j] = true;
            assign.push(Some(j));
        } else {
            assign.push(None);
        }
    }
    let matched = assign.iter().filter(|a| a.is_some()).count();
    // Order right: every truth glyph found, no extras, and found in truth order.
    let order_ok =
        boxes.len() == gt.symbols.len() && assign.iter().enumerate().all(|(i, a)| *a == Some(i));
    PageScore {
        truth: gt.symbols.len(),
        found: boxes.len(),
        matched,
        mode_ok: page.mode == gt.mode,
        order_ok,
    }
}

#[test]
fn synthetic_pages_match_ground_truth() {
    let (mut exact, mut matched, mut truth_total, mut found_total, mut pages) = (0, 0, 0, 0, 0);
    let (mut mode_ok, mut order_ok) = (0, 0);
    for mode in [LayoutMode::Sheet, LayoutMode::Cards] {
        for seed in 0..20u64 {
            let s = score(seed, mode);
            println!(
                "{mode:?} seed {seed}: mode_ok {} order_ok {} truth {} found {} matched {}",
                s.mode_ok, s.order_ok, s.truth, s.found, s.matched
            );
            pages += 1;
            truth_total += s.truth;
            found_total += s.found;
            matched += s.matched;
            exact += (s.found == s.truth) as usize;
            mode_ok += s.mode_ok as usize;
            order_ok += s.order_ok as usize;
        }
    }
    let recall = matched as f64 / truth_total.max(1) as f64;
    let precision = matched as f64 / found_total.max(1) as f64;
    println!(
        "exact-count {exact}/{pages}, order {order_ok}/{pages}, mode {mode_ok}/{pages}, \
         recall {recall:.3}, precision {precision:.3}, extra {}",
        found_total - matched
    );
    // Floors just below the measured figures (recall 0.964, exact 34/40, order 33/40,
    // mode 40/40 on 2026-12-16), so regressions fail.
    assert!(recall >= 0.95, "recall {recall:.3}");
    assert!(exact >= 32, "exact-count {exact}/{pages}");
    assert!(order_ok >= 31, "order {order_ok}/{pages}");
    assert!(mode_ok >= 39, "mode {mode_ok}/{pages}");
}

/// A forced Cards analysis of a sheet photo must not panic and must report the mode used.
#[test]
fn forced_cards_on_sheet_is_honest() {
    for seed in 0..4u64 {
        let (img, _) = hpl_synth::render_page(seed, Some(LayoutMode::Sheet));
        let photo = photo_from_rgb(img, &LoadOptions::default());
        let page = analyse(&photo, Some(LayoutMode::Cards)).unwrap();
        if page.mode == LayoutMode::Sheet {
            assert!(!page.glyphs.is_empty() || seed > 100);
        }
    }
}

/// `glyph_mask_from_image` on generated crops: never NoInk, and the mask's box covers the
/// union of all ink found in the crop (head included). Reports the seeds where it does not.
#[test]
fn glyph_masks_cover_the_whole_arrow() {
    let mut no_ink = Vec::new();
    let mut short = Vec::new();
    let n = 300u64;
    for seed in 0..n {
        let sym = hpl_core::Symbol::ALL[seed as usize % 6];
        let img = hpl_synth::render_glyph(sym, seed);
        match glyph_mask_from_image(&img) {
            Err(_) => no_ink.push(seed),
            Ok(m) => {
                // The crop is the glyph plus a 10–30 % margin: a mask much smaller than the
                // crop's inner 40 % means a lost part.
                let (w, h) = img.dimensions();
                let inner = (w.max(h) as f64) * 0.4;
                if (m.width().max(m.height()) as f64) < inner {
                    short.push(seed);
                }
            }
        }
    }
    println!("glyph masks: NoInk {no_ink:?}, suspiciously small {short:?}");
    assert!(no_ink.is_empty(), "NoInk on seeds {no_ink:?}");
    assert!(short.len() <= 11, "small masks on {} seeds", short.len());
}

/// Time of `analyse` on 1600-px pages (release: `cargo test --release -- --ignored timing`).
#[test]
#[ignore]
fn timing() {
    for (seed, mode) in [(3u64, LayoutMode::Sheet), (3, LayoutMode::Cards)] {
        let (img, _) = hpl_synth::render_page(seed, Some(mode));
        let photo = photo_from_rgb(img, &LoadOptions::default());
        let t = std::time::Instant::now();
        let runs = 5;
        for _ in 0..runs {
            let _ = analyse(&photo, None).unwrap();
        }
        println!(
            "{mode:?}: analyse {:.1} ms",
            t.elapsed().as_secs_f64() * 1000.0 / runs as f64
        );
    }
}

/// Writes synthetic pages and their ink maps to `$HPL_DUMP` for inspection
/// (`HPL_SEEDS=s1,s2 HPL_MODE=sheet|cards`).
#[test]
#[ignore]
fn dump_pages() {
    let dir = std::env::var("HPL_DUMP").unwrap_or_else(|_| "/tmp/hpl_dump".to_string());
    std::fs::create_dir_all(&dir).unwrap();
    let seeds: Vec<u64> = std::env::var("HPL_SEEDS")
        .unwrap_or_else(|_| "3,4,5".to_string())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let mode = match std::env::var("HPL_MODE").as_deref() {
        Ok("sheet") => Some(LayoutMode::Sheet),
        Ok("cards") => Some(LayoutMode::Cards),
        _ => None,
    };
    for seed in seeds {
        let (img, gt) = hpl_synth::render_page(seed, mode);
        let photo = photo_from_rgb(img, &LoadOptions::default());
        let page = analyse(&photo, None).unwrap();
        let mut rgb = photo.rgb.clone();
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
        for t in &gt.symbols {
            draw(&t.bbox, [0, 200, 0]);
        }
        for g in &page.glyphs {
            draw(&g.bbox, [255, 0, 0]);
        }
        for r in &page.rejected {
            draw(r, [0, 0, 255]);
        }
        rgb.save(format!("{dir}/page{seed}.png")).unwrap();
        page.ink.save(format!("{dir}/ink{seed}.png")).unwrap();
        // Optional zoomed crop (`HPL_CROP=x,y,w,h`, working-image pixels) of page and ink.
        if let Ok(c) = std::env::var("HPL_CROP") {
            let v: Vec<u32> = c.split(',').map(|s| s.trim().parse().unwrap()).collect();
            let (x, y) = (v[0].min(rgb.width() - 1), v[1].min(rgb.height() - 1));
            let (cw, ch) = (v[2].min(rgb.width() - x), v[3].min(rgb.height() - y));
            let a = image::imageops::crop_imm(&rgb, x, y, cw, ch).to_image();
            let ink_rgb = image::DynamicImage::ImageLuma8(page.ink.clone()).to_rgb8();
            let b = image::imageops::crop_imm(&ink_rgb, x, y, cw, ch).to_image();
            let mut both = image::RgbImage::new(cw, ch * 2);
            image::imageops::replace(&mut both, &a, 0, 0);
            image::imageops::replace(&mut both, &b, 0, ch as i64);
            both.save(format!("{dir}/crop{seed}.png")).unwrap();
        }
    }
}

/// Writes `render_glyph` crops next to their masks to `$HPL_DUMP/glyph{seed}.png`
/// (`HPL_SEEDS=s1,s2`).
#[test]
#[ignore]
fn dump_glyphs() {
    let dir = std::env::var("HPL_DUMP").unwrap_or_else(|_| "/tmp/hpl_dump".to_string());
    std::fs::create_dir_all(&dir).unwrap();
    let seeds: Vec<u64> = std::env::var("HPL_SEEDS")
        .unwrap_or_else(|_| "46,70,76".to_string())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    for seed in seeds {
        let sym = hpl_core::Symbol::ALL[seed as usize % 6];
        let img = hpl_synth::render_glyph(sym, seed);
        let (w, h) = img.dimensions();
        let mut both = image::RgbImage::new(w * 2, h);
        image::imageops::replace(&mut both, &img, 0, 0);
        if let Ok(m) = glyph_mask_from_image(&img) {
            let m = image::DynamicImage::ImageLuma8(m).to_rgb8();
            image::imageops::replace(&mut both, &m, w as i64, 0);
        }
        both.save(format!("{dir}/glyph{seed}.png")).unwrap();
    }
}

/// Page `index` of the set `hpl synth sheets --seed SET` writes, remade from its seed and
/// JPEG-encoded as the set was, and analysed: the page, its glyph boxes in the photo's pixels,
/// and the ground truth.
fn remade_page(set: u64, index: usize) -> (Page, Vec<BBox>, hpl_core::GroundTruth) {
    let seed = hpl_synth::page_seed(set, index);
    let (img, gt) = hpl_synth::render_page(seed, None);
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(&img)
        .unwrap();
    let photo = load_photo(&jpeg, &LoadOptions::default()).unwrap();
    let page = analyse(&photo, None).unwrap();
    let boxes = page
        .glyphs
        .iter()
        .map(|g| g.bbox.scaled(photo.scale))
        .collect();
    (page, boxes, gt)
}

fn assert_found(truth: &[hpl_core::TruthSymbol], boxes: &[BBox], iou: f64) {
    for t in truth {
        assert!(
            boxes.iter().any(|b| b.iou(&t.bbox) >= iou),
            "{:?} not found in {boxes:?}",
            t.bbox
        );
    }
}

/// Page 158 of the seed-7 set: two of its four cards are squared and drawn in pencil, and
/// their grid raised the cards' thresholds above the pencil, so both came out blank.
#[test]
fn pencil_on_squared_cards_of_seed_7_page_158() {
    let (page, boxes, gt) = remade_page(7, 158);
    assert_eq!(page.mode, LayoutMode::Cards);
    assert_eq!(gt.symbols.len(), 4);
    // The first two cards are the squared pencil ones.
    assert_found(&gt.symbols[..2], &boxes, 0.4);
}

/// Page 41 of the seed-6 set: a pencil ↰ on a squared card came out blank, its thresholds
/// above the pencil both as first measured and as measured on the clean side of the card's
/// histogram. The last, lowered binarisation finds it.
#[test]
fn pencil_on_a_squared_card_of_seed_6_page_41_is_found() {
    let (page, boxes, gt) = remade_page(6, 41);
    assert_eq!(page.mode, LayoutMode::Cards);
    assert_eq!(gt.symbols.len(), 8);
    assert_found(&gt.symbols, &boxes, 0.5);
}

/// Page 172 of the seed-6 set: pencil on squared paper in a dim photo. The grid is a fifth of
/// the sheet's pixels and widened the paper's measured noise until the seed threshold (133)
/// lay above the pencil (80–110): of the five arrows only fragments were found. With the noise
/// measured on the clean side of the histogram the two loops are found whole.
#[test]
fn pencil_on_squared_sheet_of_seed_6_page_172() {
    let (page, boxes, gt) = remade_page(6, 172);
    assert_eq!(page.mode, LayoutMode::Sheet);
    assert_eq!(gt.symbols.len(), 5);
    // Symbols 2 and 3 are the ↺ and the ↻.
    assert_found(&gt.symbols[2..4], &boxes, 0.5);
}

/// Page 135 of the seed-7 set: a squared sheet on a blue table, its top half in a shadow. The
/// lit part looked like a card, and the "card" held no glyph, so the photo came out as "no
/// arrows found"; the second reading, as a sheet, finds its arrows.
#[test]
fn a_sheet_half_in_shadow_is_not_left_unread_as_an_empty_card() {
    let (page, boxes, gt) = remade_page(7, 135);
    assert_eq!(page.mode, LayoutMode::Sheet);
    assert_eq!(gt.symbols.len(), 4);
    let found = gt
        .symbols
        .iter()
        .filter(|t| boxes.iter().any(|b| b.iou(&t.bbox) >= 0.5))
        .count();
    assert!(found >= 3, "{found} of 4 found: {boxes:?}");
}
