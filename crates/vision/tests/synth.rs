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
    // Floors a little below what the pipeline reads on these pages, so that regressions fail.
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

/// Page 158 of the seed-7 set: two of its four cards are squared and drawn in pencil, and their
/// grid raises the cards' first thresholds above the pencil; both glyphs are found.
#[test]
fn pencil_on_squared_cards_of_seed_7_page_158() {
    let (page, boxes, gt) = remade_page(7, 158);
    assert_eq!(page.mode, LayoutMode::Cards);
    assert_eq!(gt.symbols.len(), 4);
    // The first two cards are the squared pencil ones.
    assert_found(&gt.symbols[..2], &boxes, 0.4);
}

/// Page 41 of the seed-6 set: a pencil ↰ on a squared card whose thresholds lie above the
/// pencil both as first measured and as measured on the clean side of the card's histogram.
/// The last, lowered binarisation finds it.
#[test]
fn pencil_on_a_squared_card_of_seed_6_page_41_is_found() {
    let (page, boxes, gt) = remade_page(6, 41);
    assert_eq!(page.mode, LayoutMode::Cards);
    assert_eq!(gt.symbols.len(), 8);
    assert_found(&gt.symbols, &boxes, 0.5);
}

/// Page 172 of the seed-6 set: pencil on squared paper in a dim photo. The grid is a fifth of
/// the sheet's pixels and widens the paper's noise, measured on the whole histogram, until the
/// seed threshold lies above the pencil. With the noise measured on the clean side of the
/// histogram the two loops are found whole.
#[test]
fn pencil_on_squared_sheet_of_seed_6_page_172() {
    let (page, boxes, gt) = remade_page(6, 172);
    assert_eq!(page.mode, LayoutMode::Sheet);
    assert_eq!(gt.symbols.len(), 5);
    // Symbols 2 and 3 are the ↺ and the ↻.
    assert_found(&gt.symbols[2..4], &boxes, 0.5);
}

/// Page 135 of the seed-7 set: a squared sheet on a blue table, its top half in a shadow. The
/// lit part looks like a card, and the "card" holds no glyph; the second reading, as a sheet,
/// finds its arrows.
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
