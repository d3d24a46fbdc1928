//! End-to-end checks of the public API.

use hpl_core::{LayoutMode, Symbol};
use std::sync::atomic::{AtomicUsize, Ordering};

#[test]
fn glyphs_never_panic_and_have_sane_sizes() {
    for seed in 0..200u64 {
        let s = Symbol::ALL[seed as usize % 6];
        let img = hpl_synth::render_glyph(s, seed);
        assert!(img.width() >= 8 && img.height() >= 8);
        assert!(
            img.width() <= 600 && img.height() <= 600,
            "{}x{}",
            img.width(),
            img.height()
        );
    }
}

#[test]
fn pages_never_panic_and_boxes_are_valid() {
    for seed in 0..200u64 {
        let mode = if seed % 2 == 0 {
            LayoutMode::Sheet
        } else {
            LayoutMode::Cards
        };
        let (w, h) = if seed % 3 == 0 {
            (300, 400)
        } else {
            (400, 300)
        };
        let (img, truth) = hpl_synth::render_page_sized(seed, Some(mode), w, h);
        assert_eq!(img.dimensions(), (w, h));
        assert_eq!((truth.width, truth.height), (w, h));
        assert_eq!(truth.mode, mode);
        assert!(!truth.symbols.is_empty(), "seed {seed}");
        if mode == LayoutMode::Cards {
            assert!((2..=10).contains(&truth.symbols.len()));
        } else {
            assert!(truth.symbols.len() <= 20);
        }
        for (i, a) in truth.symbols.iter().enumerate() {
            let b = a.bbox;
            assert!(
                b.x0 < b.x1 && b.y0 < b.y1 && b.x1 <= w && b.y1 <= h,
                "seed {seed}: {b:?}"
            );
            for c in &truth.symbols[i + 1..] {
                assert_eq!(
                    b.intersection_area(&c.bbox),
                    0,
                    "seed {seed}: {b:?} {:?}",
                    c.bbox
                );
            }
        }
    }
}

#[test]
fn pages_are_reproducible_and_default_sized() {
    let (a, ta) = hpl_synth::render_page(7, None);
    let (b, tb) = hpl_synth::render_page(7, None);
    assert_eq!(a.as_raw(), b.as_raw());
    assert_eq!(ta, tb);
    assert_eq!(a.width().max(a.height()), 1600);
}

#[test]
fn write_glyphs_layout_and_reproducibility() {
    let d1 = tempfile::tempdir().unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let calls = AtomicUsize::new(0);
    let progress = |_: usize| {
        calls.fetch_add(1, Ordering::Relaxed);
    };
    hpl_synth::write_glyphs(d1.path(), 14, 3, hpl_synth::Hand::First, &progress).unwrap();
    hpl_synth::write_glyphs(d2.path(), 14, 3, hpl_synth::Hand::First, &|_| {}).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 14);
    let mut total = 0;
    for s in Symbol::ALL {
        let mut names: Vec<_> = std::fs::read_dir(d1.path().join(s.id()))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert!(names.len() == 2 || names.len() == 3, "{s}: {names:?}");
        for n in &names {
            assert!(n.ends_with(".png") && n.len() == 9, "{n}");
            let a = std::fs::read(d1.path().join(s.id()).join(n)).unwrap();
            let b = std::fs::read(d2.path().join(s.id()).join(n)).unwrap();
            assert_eq!(a, b, "{s}/{n}");
        }
        total += names.len();
    }
    assert_eq!(total, 14);
}

#[test]
fn write_pages_writes_jpeg_and_truth() {
    let d = tempfile::tempdir().unwrap();
    hpl_synth::write_pages(
        d.path(),
        1,
        9,
        Some(LayoutMode::Cards),
        hpl_synth::Hand::First,
        hpl_synth::CardSpacing::Apart,
        &|_| {},
    )
    .unwrap();
    let json = std::fs::read_to_string(d.path().join("page_00000.json")).unwrap();
    let truth: hpl_core::GroundTruth = serde_json::from_str(&json).unwrap();
    assert_eq!(truth.image, "page_00000.jpg");
    let img = image::open(d.path().join("page_00000.jpg")).unwrap();
    assert_eq!((img.width(), img.height()), (truth.width, truth.height));
}

#[test]
fn pages_name_their_scene_conditions() {
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..40u64 {
        let (_, truth) = hpl_synth::render_page_sized(seed, None, 300, 400);
        if truth.symbols.is_empty() {
            continue; // the generator's blank fallback
        }
        assert!(
            truth.tags.iter().any(|t| t.starts_with("ink:")),
            "seed {seed}: {:?}",
            truth.tags
        );
        assert!(truth.tags.iter().any(|t| t.starts_with("paper:")));
        assert!(truth.tags.windows(2).all(|w| w[0] < w[1]), "sorted, unique");
        seen.extend(truth.tags);
    }
    for tag in [
        "ink:pencil",
        "ink:ballpoint",
        "ink:felt-tip",
        "paper:plain",
        "shadow",
    ] {
        assert!(
            seen.contains(tag),
            "{tag} never drawn in 40 pages: {seen:?}"
        );
    }
    // The tags survive the JSON round trip the evaluation reads back.
    let (_, truth) = hpl_synth::render_page_sized(3, None, 300, 400);
    let back: hpl_core::GroundTruth =
        serde_json::from_str(&serde_json::to_string(&truth).unwrap()).unwrap();
    assert_eq!(back.tags, truth.tags);
}

#[test]
fn the_second_hand_draws_other_glyphs_and_both_hands_take_turns() {
    use hpl_synth::{Hand, render_glyph, render_glyph_by};
    for s in Symbol::ALL {
        let first = render_glyph(s, 10);
        assert_ne!(first, render_glyph_by(Hand::Second, s, 10), "{s}");
        assert_eq!(render_glyph_by(Hand::Both, s, 10), first, "{s}: even seed");
        assert_eq!(
            render_glyph_by(Hand::Both, s, 11),
            render_glyph_by(Hand::Second, s, 11),
            "{s}: odd seed"
        );
    }
    // A set drawn by both: items 0–5 and 12–17 as the first hand draws them, 6–11 and 18–23 as
    // the second does.
    let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (d, hand) in dirs.iter().zip([Hand::First, Hand::Second, Hand::Both]) {
        hpl_synth::write_glyphs(d.path(), 24, 5, hand, &|_| {}).unwrap();
    }
    for i in 0..24 {
        let file = |d: &tempfile::TempDir| {
            let s = Symbol::ALL[i % 6];
            std::fs::read(d.path().join(s.id()).join(format!("{i:05}.png"))).unwrap()
        };
        let expected = if (i / 6) % 2 == 0 { &dirs[0] } else { &dirs[1] };
        assert_eq!(file(&dirs[2]), file(expected), "item {i}");
        assert_ne!(file(&dirs[0]), file(&dirs[1]), "item {i}");
    }
}

#[test]
fn pages_of_the_second_hand_are_other_pages_with_their_own_truth() {
    use hpl_synth::{Hand, render_page, render_page_by};
    let brightness = |p: &image::Rgb<u8>| p.0.iter().map(|&c| c as u32).sum::<u32>();
    for seed in [3u64, 4] {
        let (first, _) = render_page(seed, None);
        let (second, truth) = render_page_by(Hand::Second, seed, None);
        assert_ne!(first, second, "seed {seed}");
        assert!(!truth.symbols.is_empty(), "seed {seed}");
        // Every glyph of the truth lies inside the picture and its box holds both ink and
        // paper: a clear step between its darkest and brightest pixels.
        for t in &truth.symbols {
            let b = t.bbox;
            assert!(b.x1 <= second.width() && b.y1 <= second.height(), "{b:?}");
            let levels: Vec<u32> = (b.y0..b.y1)
                .flat_map(|y| (b.x0..b.x1).map(move |x| (x, y)))
                .map(|(x, y)| brightness(second.get_pixel(x, y)))
                .collect();
            let (lo, hi) = (levels.iter().min().unwrap(), levels.iter().max().unwrap());
            assert!(hi - lo > 60, "seed {seed}: no ink in {b:?} ({lo}..{hi})");
        }
    }
}

#[test]
fn crowded_cards_are_their_own_pages_and_apart_ones_stay_as_they_were() {
    use hpl_synth::{CardSpacing, Hand};
    for seed in 0..8u64 {
        let cards = Some(LayoutMode::Cards);
        let (apart, apart_truth) =
            hpl_synth::render_page_spaced(Hand::First, seed, cards, CardSpacing::Apart);
        let (plain, _) = hpl_synth::render_page_by(Hand::First, seed, cards);
        assert!(
            apart == plain,
            "seed {seed}: apart is what render_page_by draws"
        );
        assert!(!apart_truth.tags.iter().any(|t| t == "cards:crowded"));
        let (crowded, truth) =
            hpl_synth::render_page_spaced(Hand::First, seed, cards, CardSpacing::Crowded);
        assert!(crowded != apart, "seed {seed}");
        assert!(
            truth.tags.iter().any(|t| t == "cards:crowded"),
            "{:?}",
            truth.tags
        );
        assert!(truth.symbols.len() >= 2, "seed {seed}: a layout was found");
    }
}

/// FNV-1a of a picture's bytes.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn photos_of_cards_apart_are_the_ones_the_figures_were_measured_on() {
    // The card photos the seeded sets (and the figures measured on them) are made of: a change
    // to the cards' draws or arithmetic remakes them.
    let hashes: Vec<u64> = (0..3u64)
        .map(|seed| {
            let (img, _) =
                hpl_synth::render_page_by(hpl_synth::Hand::First, seed, Some(LayoutMode::Cards));
            fnv(img.as_raw())
        })
        .collect();
    assert_eq!(hashes, PINNED, "{hashes:#x?}");
}

const PINNED: [u64; 3] = [
    0x368a_b4f7_0e01_204a,
    0x9128_f8ea_07a3_bbf9,
    0x5388_cfde_4a7c_abd2,
];
