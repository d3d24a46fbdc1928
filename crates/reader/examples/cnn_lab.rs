//! Trains the glyph network on a folder and reports it alone and averaged with a model's
//! classifier on another folder:
//! `cargo run --release -p hpl-reader --example cnn_lab -- TRAIN TEST MODEL [EPOCHS] [OUT]`
use hpl_classify::ConfusionMatrix;
use hpl_classify::cnn::CnnParams;
use hpl_reader::{Model, dataset, training};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let train = dataset::load_glyphs(Path::new(&args[0]), &|_, _| {})?;
    let test = dataset::load_glyphs(Path::new(&args[1]), &|_, _| {})?;
    let model = Model::load(Path::new(&args[2]))?;
    let epochs = args.get(3).map_or(16, |e| e.parse().unwrap());
    let samples: Vec<_> = train.samples.iter().collect();
    let t = std::time::Instant::now();
    let cnn = training::train_cnn(&samples, CnnParams { epochs, seed: 1 }, &|e, loss| {
        eprintln!(
            "epoch {e}: loss {loss:.4} ({:.0} s)",
            t.elapsed().as_secs_f64()
        )
    })?;
    let mut alone = ConfusionMatrix::new();
    let mut forest = ConfusionMatrix::new();
    let mut both = ConfusionMatrix::new();
    let ensemble = model.clone().with_cnn(cnn.clone());
    for s in &test.samples {
        let argmax = |p: &[f64]| (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
        alone.add(
            s.symbol.index(),
            argmax(&cnn.predict_proba(&s.features.pixels)),
        );
        forest.add(s.symbol.index(), model.predict(&s.features).class.index());
        both.add(
            s.symbol.index(),
            ensemble.predict(&s.features).class.index(),
        );
    }
    for (name, m) in [("classifier", &forest), ("cnn", &alone), ("average", &both)] {
        println!(
            "{name}: accuracy {:.1} %, macro-F1 {:.3}",
            m.accuracy() * 100.0,
            m.macro_f1()
        );
        println!("{}", m.to_table());
    }
    if let Some(out) = args.get(4) {
        ensemble.save(Path::new(out))?;
    }
    Ok(())
}
