//! Fitting a [`Model`] on described glyphs: [`train_model`] is the recipe of `hpl train`.
//!
//! The order matters and is the reason this lives in one function: the class-centroid histograms
//! are fitted on the training glyphs *only* (never on evaluation glyphs, which would leak their
//! labels into the Hellinger features), then every training glyph's full feature vector is
//! computed against those centroids, then the classifier is fitted on the vectors.

use crate::LabError;
use crate::dataset::GlyphSample;
use hpl_classify::ClassifierKind;
use hpl_classify::cnn::{CnnModel, CnnParams};
use hpl_core::SYMBOL_COUNT;
use hpl_features::ClassCentroids;
use hpl_reader::{Model, TrainingSummary};

/// Fits a model of the given kind on the samples.
pub fn train(samples: &[&GlyphSample], kind: ClassifierKind, seed: u64) -> Result<Model, LabError> {
    let centroids = ClassCentroids::fit(samples.iter().map(|s| (&s.features.histograms, s.symbol)));
    let x: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| hpl_features::feature_vector(&s.features, &centroids))
        .collect();
    let y: Vec<usize> = samples.iter().map(|s| s.symbol.index()).collect();
    let classifier = hpl_classify::fit(kind, &x, &y, seed)?;
    let mut samples_per_class = [0usize; SYMBOL_COUNT];
    for &label in &y {
        samples_per_class[label] += 1;
    }
    Ok(Model::new(
        centroids,
        classifier,
        TrainingSummary {
            samples_per_class,
            seed,
        },
    ))
}

/// Fits the convolutional network on the samples' glyph images ([`hpl_features::pixels`]) and
/// on their left–right mirror images, labelled with the mirrored symbol (↱ ↔ ↰, ↻ ↔ ↺). A
/// mirrored child's drawing is as plausible a drawing as the original, so this doubles the
/// variety the network sees without inventing a label, and it teaches the one symmetry the six
/// symbols have: a loop's direction is in its head, not in which side it bulges. `progress`
/// gets the epoch (from 1) and its mean loss.
pub fn train_cnn(
    samples: &[&GlyphSample],
    params: CnnParams,
    progress: &dyn Fn(usize, f64),
) -> Result<CnnModel, LabError> {
    let mut images: Vec<Vec<f32>> = samples.iter().map(|s| s.features.pixels.clone()).collect();
    let mut labels: Vec<usize> = samples.iter().map(|s| s.symbol.index()).collect();
    images.extend(samples.iter().map(|s| s.mirrored.pixels.clone()));
    labels.extend(samples.iter().map(|s| s.symbol.mirrored().index()));
    Ok(CnnModel::fit(&images, &labels, params, progress)?)
}

/// Fits the classifier of `kind` on the samples and, with `cnn_epochs > 0`, the glyph network
/// averaged with it (the shipped model's recipe), both with `seed`. `cnn_progress` gets each
/// epoch of the network (from 1) and its mean loss.
pub fn train_model(
    samples: &[&GlyphSample],
    kind: ClassifierKind,
    seed: u64,
    cnn_epochs: usize,
    cnn_progress: &dyn Fn(usize, f64),
) -> Result<Model, LabError> {
    let model = train(samples, kind, seed)?;
    if cnn_epochs == 0 {
        return Ok(model);
    }
    let params = CnnParams {
        epochs: cnn_epochs,
        seed,
    };
    Ok(model.with_cnn(train_cnn(samples, params, cnn_progress)?))
}
