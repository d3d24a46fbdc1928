//! Calibrates a model's confidence on held-out glyphs and writes the calibrated model:
//! `cargo run --release -p hpl-lab --example calibrate_model -- GLYPHS OUT [--model IN]
//! [--unsure-below P]`.
//!
//! GLYPHS is a glyph folder (`DIR/<id>/*.png`) the model was not trained on — for the shipped
//! model, glyphs of the second hand, a generator it never saw, so that the confidence means
//! probability on writers who draw differently. The temperature that makes the model's
//! probabilities most likely on them (`hpl_lab::calibration::fit_temperature`) is stored in
//! OUT with the model (IN, or the shipped one) with the unsure threshold `--unsure-below`
//! (default `hpl_reader::CALIBRATED_UNSURE_BELOW`). Prints the reliability before and after.
//! `hpl train --calibrate-on` does the same as part of a training.
use hpl_lab::calibration::{Reliability, calibrate_model};
use hpl_reader::Model;
use std::path::PathBuf;

fn print(label: &str, r: &Reliability) {
    println!(
        "{label}: ECE {:.3}, MCE {:.3} over {} glyphs",
        r.ece, r.mce, r.count
    );
    for b in r.bins.iter().filter(|b| b.count > 0) {
        println!(
            "  {:.1}–{:.1}: {:5} glyphs, confidence {:.3}, right {:.3}",
            b.from, b.to, b.count, b.confidence, b.accuracy
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let glyphs = PathBuf::from(args.next().expect("GLYPHS"));
    let out = PathBuf::from(args.next().expect("OUT"));
    let (mut model_path, mut unsure_below) = (None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--model" => model_path = Some(PathBuf::from(args.next().expect("--model IN"))),
            "--unsure-below" => {
                unsure_below = Some(args.next().expect("--unsure-below P").parse::<f64>()?)
            }
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let mut model = Model::load_or_shipped(model_path.as_deref())?;
    let set = hpl_lab::dataset::load_glyphs(&glyphs, &|_, _| {})?;
    let samples: Vec<_> = set.samples.iter().collect();
    let calibration = calibrate_model(&mut model, &samples);
    print("as trained", &calibration.before);
    println!("fitted temperature {:.4}", calibration.temperature);
    print("calibrated", &calibration.after);
    let p = unsure_below.unwrap_or(hpl_reader::CALIBRATED_UNSURE_BELOW);
    if !(0.0..=1.0).contains(&p) {
        return Err("--unsure-below must be a probability".into());
    }
    model.unsure_below = p;
    model.save(&out)?;
    println!(
        "{}: temperature {:.4}, unsure below {}",
        out.display(),
        model.temperature,
        model.unsure_below
    );
    Ok(())
}
