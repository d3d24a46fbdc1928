//! Cuts the glyphs the reader finds on photos with ground truth into a labelled glyph folder,
//! so that a model can be trained on the masks it will really see when reading photos.
//!
//! `cargo run --release -p hpl-lab --example harvest_masks -- PAGES OUT [--prefix P]`
//!
//! `PAGES` holds photos with a JSON ground truth each (as `hpl synth sheets` writes them, or
//! collected and labelled by hand). Every photo is read as `hpl read` reads it (the shipped
//! model, layout found by itself); each glyph whose box overlaps a true symbol's box at IoU ≥ 0.5 is written as
//! `OUT/<symbol id>/<P>_<photo>_<k>.png`: the page's own mask (rulings divided out, card edges and
//! table cut away, strokes grouped), black ink on white with a margin, the way a glyph crop
//! looks. Glyphs that match no symbol (distractors, split pieces) are not written.
use hpl_core::{BBox, GroundTruth};
use hpl_reader::{Model, Reader};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn harvest_page(
    reader: &Reader,
    truth_path: &Path,
    out: &Path,
    prefix: &str,
) -> Result<usize, String> {
    let text = std::fs::read_to_string(truth_path).map_err(|e| e.to_string())?;
    let truth: GroundTruth = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let image = truth_path.with_file_name(&truth.image);
    let reading = reader.read_file(&image, None).map_err(|e| e.to_string())?;
    let found: Vec<BBox> = reading.symbols.iter().map(|s| s.bbox).collect();
    let truth_boxes: Vec<BBox> = truth.symbols.iter().map(|s| s.bbox).collect();
    let stem = image
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("photo")
        .to_string();
    let pairs = BBox::match_pairs(&truth_boxes, &found, 0.5);
    for &(ti, gi) in &pairs {
        let dir = out.join(truth.symbols[ti].class.id());
        let path = dir.join(format!("{prefix}_{stem}_{ti:02}.png"));
        hpl_reader::mask_as_crop(&reading.symbols[gi].mask)
            .save(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(pairs.len())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: harvest_masks PAGES OUT [--prefix P]";
    let pages = PathBuf::from(args.first().ok_or(usage)?);
    let out = PathBuf::from(args.get(1).ok_or(usage)?);
    let prefix = match args.iter().position(|a| a == "--prefix") {
        Some(i) => args.get(i + 1).ok_or(usage)?.clone(),
        None => pages
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("pages")
            .to_string(),
    };
    for symbol in hpl_core::Symbol::ALL {
        std::fs::create_dir_all(out.join(symbol.id()))?;
    }
    let mut truths: Vec<PathBuf> = std::fs::read_dir(&pages)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    truths.sort();
    let reader = Reader::new(Model::shipped()?);
    let written = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    truths
        .par_iter()
        .for_each(|t| match harvest_page(&reader, t, &out, &prefix) {
            Ok(n) => {
                written.fetch_add(n, Ordering::Relaxed);
            }
            Err(e) => {
                failed.fetch_add(1, Ordering::Relaxed);
                eprintln!("{}: {e}", t.display());
            }
        });
    println!(
        "{} glyph masks from {} photos written to {} ({} photos not read)",
        written.into_inner(),
        truths.len(),
        out.display(),
        failed.into_inner()
    );
    Ok(())
}
