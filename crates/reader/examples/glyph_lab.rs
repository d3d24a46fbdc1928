//! Quick feature/classifier experiments on in-memory synthetic glyphs (no files):
//! `cargo run --release -p hpl-reader --example glyph_lab -- TRAIN TEST [CLASSIFIER]`
use hpl_core::Symbol;
use hpl_reader::dataset::GlyphSample;
use rayon::prelude::*;

fn samples(count: usize, seed_base: u64) -> Vec<GlyphSample> {
    (0..count)
        .into_par_iter()
        .filter_map(|i| {
            let symbol = Symbol::ALL[i % 6];
            let crop = hpl_synth::render_glyph(symbol, seed_base + i as u64);
            let mask = hpl_vision::glyph_mask_in_crop(&crop, None).ok()?;
            let views = hpl_reader::GlyphViews::of_mask(&mask).ok()?;
            Some(GlyphSample {
                path: format!("{i}").into(),
                symbol,
                features: views.direct,
                mirrored: views.mirrored,
            })
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n_train: usize = args.first().map_or(3000, |a| a.parse().unwrap());
    let n_test: usize = args.get(1).map_or(1200, |a| a.parse().unwrap());
    let kinds: Vec<hpl_classify::ClassifierKind> = match args.get(2) {
        Some(k) => k.split(',').map(|k| k.parse().unwrap()).collect(),
        None => vec![hpl_classify::ClassifierKind::RandomForest],
    };
    let t = std::time::Instant::now();
    let train = samples(n_train, 1_000_000);
    let test = samples(n_test, 9_000_000);
    eprintln!(
        "features: {} train, {} test in {:.1}s",
        train.len(),
        test.len(),
        t.elapsed().as_secs_f64()
    );
    let train_refs: Vec<&GlyphSample> = train.iter().collect();
    let test_refs: Vec<&GlyphSample> = test.iter().collect();
    for kind in kinds {
        let t = std::time::Instant::now();
        let model = hpl_reader::training::train(&train_refs, kind, 1).unwrap();
        let eval = hpl_reader::evaluation::evaluate_glyphs(&model, &test_refs);
        println!(
            "== {kind} (fit {:.1}s)\n{}",
            t.elapsed().as_secs_f64(),
            eval.matrix.to_table()
        );
        println!(
            "unsure {} (of which wrong {}), wrong {}",
            eval.unsure, eval.unsure_wrong, eval.wrong
        );
    }
}
