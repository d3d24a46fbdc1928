//! What the unsure threshold does to whole photos: reads a folder of synthetic photos once and,
//! for each threshold, counts photos read exactly, photos wrong with nothing flagged and
//! photos right but flagged:
//! `cargo run --release -p hpl-lab --example threshold_sweep -- DIR [--model M] P1 P2 …`.
//!
//! The reading does not depend on the threshold (only the flags do), so one read serves all.
//! A photo the reader refuses (no arrows found, unreadable) counts as flagged: the child is
//! told.
use hpl_core::GroundTruth;
use hpl_reader::{Model, Reader};
use rayon::prelude::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("DIR"));
    let mut model_path = None;
    let mut thresholds = Vec::new();
    while let Some(a) = args.next() {
        if a == "--model" {
            model_path = Some(std::path::PathBuf::from(args.next().expect("--model M")));
        } else {
            thresholds.push(a.parse::<f64>().expect("a threshold"));
        }
    }
    let mut model = Model::load_or_shipped(model_path.as_deref()).expect("model");
    // Nothing is flagged while reading, so that no threshold changes what is read.
    model.unsure_below = 0.0;
    let reader = Reader::new(model);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("DIR")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    // Per photo: exact or not, and the lowest confidence of its symbols.
    let photos: Vec<(bool, f64)> = files
        .par_iter()
        .map(|json| {
            let truth: GroundTruth =
                serde_json::from_str(&std::fs::read_to_string(json).expect("truth"))
                    .expect("ground truth");
            let photo = json.with_file_name(&truth.image);
            match reader.read_file(&photo, None) {
                Ok(r) => (
                    r.program() == truth.program(),
                    r.symbols.iter().map(|s| s.confidence).fold(1.0, f64::min),
                ),
                // Refused ("no arrows", unreadable): the child is told, so it is flagged.
                Err(_) => (truth.symbols.is_empty(), 0.0),
            }
        })
        .collect();
    let exact = photos.iter().filter(|p| p.0).count();
    println!("{} photos, {exact} exact", photos.len());
    println!("threshold  wrong, nothing flagged  exact but flagged");
    for t in thresholds {
        let wrong_unflagged = photos.iter().filter(|p| !p.0 && p.1 >= t).count();
        let right_flagged = photos.iter().filter(|p| p.0 && p.1 < t).count();
        println!("{t:9.2}  {wrong_unflagged:22}  {right_flagged:8} of {exact}");
    }
}
