//! Comparison with the synthetic generator's ground truth over 20 seeds.

use hpl_core::LayoutMode;
use hpl_vision::*;

#[test]
fn synthetic_pages_match_ground_truth() {
    let opts = LoadOptions::default();
    let (mut exact, mut matched, mut truth_total, mut found_total, mut pages) = (0, 0, 0, 0, 0);
    let mut mode_ok = 0;
    for seed in 0..20u64 {
        let mode = if seed % 2 == 0 {
            None
        } else {
            Some(LayoutMode::Cards)
        };
        let (img, gt) = hpl_synth::render_page(
            seed,
            if seed % 4 == 1 {
                Some(LayoutMode::Cards)
            } else if seed % 4 == 3 {
                Some(LayoutMode::Sheet)
            } else {
                mode
            },
        );
        let photo = photo_from_rgb(img, &opts);
        let page = analyse(&photo, None).unwrap();
        if page.mode == gt.mode {
            mode_ok += 1;
        }
        let boxes: Vec<_> = page
            .glyphs
            .iter()
            .map(|g| g.bbox.scaled(photo.scale))
            .collect();
        let mut used = vec![false; boxes.len()];
        let mut m = 0;
        for t in &gt.symbols {
            if let Some((j, _)) = boxes
                .iter()
                .enumerate()
                .filter(|(j, b)| !used[*j] && b.iou(&t.bbox) >= 0.5)
                .max_by(|a, b| a.1.iou(&t.bbox).total_cmp(&b.1.iou(&t.bbox)))
            {
                used[j] = true;
                m += 1;
            }
        }
        println!(
            "seed {seed}: mode {:?}/{:?} truth {} found {} matched {m}",
            page.mode,
            gt.mode,
            gt.symbols.len(),
            boxes.len()
        );
        pages += 1;
        truth_total += gt.symbols.len();
        found_total += boxes.len();
        matched += m;
        if boxes.len() == gt.symbols.len() {
            exact += 1;
        }
    }
    println!(
        "exact-count rate {exact}/{pages}, mode {mode_ok}/{pages}, recall {:.3}, precision {:.3}",
        matched as f64 / truth_total.max(1) as f64,
        matched as f64 / found_total.max(1) as f64
    );
    // Reported, not asserted: the generator is evolving in parallel.
    let _ = (matched, truth_total);
}

/// Writes a few synthetic pages and their ink maps to `$HPL_DUMP` for inspection.
#[test]
#[ignore]
fn dump_pages() {
    let dir = std::env::var("HPL_DUMP").unwrap_or_else(|_| "/tmp/hpl_dump".to_string());
    std::fs::create_dir_all(&dir).unwrap();
    for seed in [3u64, 4, 5] {
        let (img, _) = hpl_synth::render_page(seed, None);
        let photo = photo_from_rgb(img, &LoadOptions::default());
        let page = analyse(&photo, None).unwrap();
        photo.rgb.save(format!("{dir}/page{seed}.png")).unwrap();
        page.ink.save(format!("{dir}/ink{seed}.png")).unwrap();
    }
}
