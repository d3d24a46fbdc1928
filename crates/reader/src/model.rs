//! A trained recogniser: a fitted classifier and everything its features need.
//!
//! The Hellinger features compare a glyph's density histograms with each class's centroid
//! histograms *computed on the training set*, so the centroids are part of the model: a model
//! without them could not describe a new glyph. The model also records how it was trained and
//! the confidence below which a symbol is reported as unsure. It is stored as one binary file
//! ([`crate::model_file`]).
//!
//! A model may also hold a small convolutional network on the glyph image
//! (`hpl_classify::cnn`); its class probabilities are then averaged with the classifier's. The
//! shipped model is a random forest on the study's features averaged with such a network: the
//! forest alone confuses ↻ and ↺, the network sees the head itself, and two models that look at
//! the glyph in different ways are a hedge against either one fitting the synthetic generator's
//! quirks.
//!
//! Every glyph is looked at twice, as drawn and in a left–right mirror with the classes swapped
//! back ([`GlyphViews`]); the reader, `hpl classify` and `hpl eval` all use the mean of the two.
//!
//! The mean's top probability is then calibrated ([`Model::temperature`], [`calibrate`]) so
//! that a confidence is the chance of being right on writers the model was not trained on; the
//! unsure threshold is compared with that calibrated confidence.

use crate::ReadError;
use hpl_classify::cnn::CnnModel;
use hpl_classify::{ClassifierKind, FittedClassifier};
use hpl_core::{SYMBOL_COUNT, Symbol};
use hpl_features::{ClassCentroids, GlyphFeatures};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The shipped default model, trained by the command documented in the README.
static SHIPPED_MODEL: &[u8] = include_bytes!("../../../models/default.safetensors");

/// Confidence below which a symbol is flagged as unsure unless the model says otherwise.
pub const DEFAULT_UNSURE_BELOW: f64 = 0.6;

/// The unsure threshold of a calibrated model (see [`Model::temperature`]): a symbol the model
/// is less than nine times in ten right about is shown to the child to check. Chosen on
/// tuning photos of both hands as the threshold that costs least when a photo wrong without a
/// flag counts five times a needless flag (docs/decisions.md).
pub const CALIBRATED_UNSURE_BELOW: f64 = 0.9;

/// How a model was trained, kept for the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingSummary {
    /// Training glyphs per class, in class-index order.
    pub samples_per_class: [usize; SYMBOL_COUNT],
    /// Seed of the fit.
    pub seed: u64,
}

/// A trained recogniser for single glyphs.
#[derive(Debug, Clone)]
pub struct Model {
    /// Number of features the classifier expects.
    pub feature_count: usize,
    /// Per-class centroid histograms for the Hellinger features.
    pub centroids: ClassCentroids,
    /// The fitted classifier.
    pub classifier: FittedClassifier,
    /// A convolutional network on the glyph image, averaged with the classifier when present.
    pub cnn: Option<CnnModel>,
    /// Symbols with a confidence below this are flagged as unsure.
    pub unsure_below: f64,
    /// Calibration: the classifier's probabilities `p` become `p^(1/T)`, renormalised, so that
    /// a confidence of 0.9 is right nine times in ten (fitted on held-out glyphs by
    /// `hpl_lab::calibration::fit_temperature`). 1 leaves them as they are; below 1 sharpens
    /// an under-confident model.
    pub temperature: f64,
    /// How the model was trained.
    pub training: TrainingSummary,
}

/// A glyph described as drawn and as seen in a left–right mirror.
///
/// The six symbols are closed under that mirror: ↑ and ↓ stay themselves, ↱ and ↰ swap, ↻ and
/// ↺ swap. So a model has two looks at every glyph: what it says of the glyph, and what it says
/// of the mirror image with the classes swapped back. The two agree for a model that has learnt
/// the symmetry; where they differ, their mean is the better guess, because a bias towards one
/// class of a pair (↻ over ↺ on loops whose head is hard to see) is cancelled by the mirror.
#[derive(Debug, Clone)]
pub struct GlyphViews {
    /// The glyph as drawn.
    pub direct: GlyphFeatures,
    /// Its left–right mirror image.
    pub mirrored: GlyphFeatures,
}

impl GlyphViews {
    /// Describes a binary glyph mask (255 = ink) and its mirror image.
    pub fn of_mask(mask: &image::GrayImage) -> Result<GlyphViews, ReadError> {
        Ok(GlyphViews {
            direct: hpl_features::describe(mask)?,
            mirrored: hpl_features::describe(&image::imageops::flip_horizontal(mask))?,
        })
    }
}

/// The model's answer for one glyph.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Most probable class.
    pub class: Symbol,
    /// Its probability, calibrated (see [`Model::temperature`]): what the child and teacher
    /// are shown and what [`Model::unsure_below`] is compared with.
    pub confidence: f64,
    /// The classifier's own probabilities of all classes, in class-index order, before
    /// calibration (what two views of a glyph average).
    pub probabilities: [f64; SYMBOL_COUNT],
    /// Whether the confidence is below the model's threshold.
    pub unsure: bool,
}

impl Prediction {
    /// The classifier's own probability of the predicted class, before calibration.
    pub fn classifier_confidence(&self) -> f64 {
        self.probabilities[self.class.index()]
    }
}

impl Model {
    /// Assembles a model from its parts.
    pub fn new(
        centroids: ClassCentroids,
        classifier: FittedClassifier,
        training: TrainingSummary,
    ) -> Model {
        Model {
            feature_count: hpl_features::FEATURE_COUNT,
            centroids,
            classifier,
            cnn: None,
            unsure_below: DEFAULT_UNSURE_BELOW,
            temperature: 1.0,
            training,
        }
    }

    /// The classifier family.
    pub fn kind(&self) -> ClassifierKind {
        self.classifier.kind()
    }

    /// The default model shipped inside the binary.
    pub fn shipped() -> Result<Model, ReadError> {
        crate::model_file::read(SHIPPED_MODEL, "<shipped model>")
    }

    /// Loads a model file (as `hpl train` writes it).
    pub fn load(path: &Path) -> Result<Model, ReadError> {
        let bytes = std::fs::read(path).map_err(|e| ReadError::io(path, e))?;
        crate::model_file::read(&bytes, &path.display().to_string())
    }

    /// The model given by `path`, or the shipped one.
    pub fn load_or_shipped(path: Option<&Path>) -> Result<Model, ReadError> {
        match path {
            Some(p) => Model::load(p),
            None => Model::shipped(),
        }
    }

    /// A model from the bytes of a model file; `origin` names them in errors.
    pub fn from_bytes(bytes: &[u8], origin: &str) -> Result<Model, ReadError> {
        crate::model_file::read(bytes, origin)
    }

    /// The model as the bytes of a model file.
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::model_file::write(self)
    }

    /// Saves the model file.
    pub fn save(&self, path: &Path) -> Result<(), ReadError> {
        std::fs::write(path, self.to_bytes()).map_err(|e| ReadError::io(path, e))
    }

    /// This model with a convolutional network added to its vote.
    pub fn with_cnn(mut self, cnn: CnnModel) -> Model {
        self.cnn = Some(cnn);
        self
    }

    /// A short name of what votes: `forest`, or `forest+cnn`.
    pub fn describe_kind(&self) -> String {
        match self.cnn {
            Some(_) => format!("{}+cnn", self.kind()),
            None => self.kind().to_string(),
        }
    }

    /// Classifies a described glyph: the classifier's probabilities, averaged with the network's
    /// when the model has one.
    pub fn predict(&self, features: &GlyphFeatures) -> Prediction {
        let vector = hpl_features::feature_vector(features, &self.centroids);
        let mut probabilities = self.classifier.predict_proba(&vector);
        if let Some(cnn) = &self.cnn {
            let net = cnn.predict_proba(&features.pixels);
            for (p, q) in probabilities.iter_mut().zip(net) {
                *p = 0.5 * (*p + q);
            }
        }
        self.prediction_from(probabilities)
    }

    /// Classifies a glyph from its features as drawn and those of its mirror image: the mean of
    /// the direct prediction and the mirrored one with its classes mirrored back (see
    /// [`GlyphViews`]).
    pub fn predict_views(&self, direct: &GlyphFeatures, mirrored: &GlyphFeatures) -> Prediction {
        let direct = self.predict(direct).probabilities;
        let mirrored = self.predict(mirrored).probabilities;
        let mut probabilities = [0.0; SYMBOL_COUNT];
        for (k, p) in probabilities.iter_mut().enumerate() {
            let class = Symbol::from_index(k).expect("index within SYMBOL_COUNT");
            *p = 0.5 * (direct[k] + mirrored[class.mirrored().index()]);
        }
        self.prediction_from(probabilities)
    }

    /// The mean of two predictions of the same glyph (two masks of it), with this model's unsure
    /// threshold.
    pub fn mean_prediction(&self, a: &Prediction, b: &Prediction) -> Prediction {
        let mut probabilities = [0.0; SYMBOL_COUNT];
        for (k, p) in probabilities.iter_mut().enumerate() {
            *p = 0.5 * (a.probabilities[k] + b.probabilities[k]);
        }
        self.prediction_from(probabilities)
    }

    /// The classifier's probabilities calibrated with this model's temperature.
    pub fn calibrated(&self, probabilities: &[f64; SYMBOL_COUNT]) -> [f64; SYMBOL_COUNT] {
        calibrate(probabilities, self.temperature)
    }

    /// Turns the classifier's class probabilities into a prediction: the most probable class,
    /// its calibrated confidence and this model's unsure threshold.
    pub fn prediction_from(&self, probabilities: [f64; SYMBOL_COUNT]) -> Prediction {
        let (index, confidence) =
            probabilities
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::MIN),
                    |best, (i, p)| {
                        if p > best.1 { (i, p) } else { best }
                    },
                );
        let confidence = if self.temperature == 1.0 {
            confidence
        } else {
            self.calibrated(&probabilities)[index]
        };
        Prediction {
            class: Symbol::from_index(index).expect("index within SYMBOL_COUNT"),
            confidence,
            probabilities,
            unsure: confidence < self.unsure_below,
        }
    }

    /// Classifies a binary glyph mask (255 = ink).
    pub fn classify_mask(&self, mask: &image::GrayImage) -> Result<Prediction, ReadError> {
        let views = GlyphViews::of_mask(mask)?;
        Ok(self.predict_views(&views.direct, &views.mirrored))
    }

    /// Classifies an image holding one symbol (a crop or a photo of one card).
    pub fn classify_image(&self, rgb: &image::RgbImage) -> Result<Prediction, ReadError> {
        let mask = hpl_vision::glyph_mask_in_crop(rgb, None)?;
        self.classify_mask(&mask)
    }

    /// Classifies an image file holding one symbol (see [`Model::classify_image`]), decoded
    /// with the default limits.
    pub fn classify_file(&self, path: &Path) -> Result<Prediction, ReadError> {
        let photo = hpl_vision::load_photo_file(path, &hpl_vision::LoadOptions::default())?;
        self.classify_image(&photo.rgb)
    }
}

/// `probabilities` raised to the power `1 / temperature` and renormalised (temperature
/// scaling on the log-probabilities, Guo et al. 2017). The order of the classes is kept.
pub fn calibrate(probabilities: &[f64; SYMBOL_COUNT], temperature: f64) -> [f64; SYMBOL_COUNT] {
    let t = if temperature.is_finite() && temperature > 0.0 {
        temperature
    } else {
        1.0
    };
    let logs: Vec<f64> = probabilities
        .iter()
        .map(|p| p.max(1e-12).ln() / t)
        .collect();
    let top = logs.iter().copied().fold(f64::MIN, f64::max);
    let mut out = [0.0; SYMBOL_COUNT];
    let mut sum = 0.0;
    for (o, l) in out.iter_mut().zip(&logs) {
        *o = (l - top).exp();
        sum += *o;
    }
    for o in &mut out {
        *o /= sum;
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use hpl_classify::Params;

    /// A model that needs no training: one tree that calls a glyph ↻ when its first feature
    /// is at least 1, else ↑, with made-up centroids.
    pub(crate) fn tiny_model() -> Model {
        let mut p = Params::new();
        p.put_flags("classes_present", &[true, false, false, false, true, false]);
        p.put_u32("tree.nodes", vec![1], vec![3]);
        p.put_u16("tree.feature", vec![3], vec![0, u16::MAX, u16::MAX]);
        p.put_f64("tree.threshold", vec![1], vec![1.0]);
        p.put_u32("tree.right", vec![1], vec![2]);
        let mut leaves = vec![0.0f32; 2 * SYMBOL_COUNT];
        leaves[Symbol::Up.index()] = 3.0;
        leaves[SYMBOL_COUNT + Symbol::RotateRight.index()] = 2.0;
        p.put_f32("tree.leaves", vec![2, SYMBOL_COUNT], leaves);
        let classifier = FittedClassifier::take_params(
            ClassifierKind::DecisionTree,
            hpl_features::FEATURE_COUNT,
            &mut p,
            "",
        )
        .expect("a valid tree");
        let histogram = |k: usize| hpl_features::DensityHistograms {
            x: (0..hpl_features::BINS)
                .map(|i| ((i + k) % 5) as f64 / 30.0)
                .collect(),
            y: (0..hpl_features::BINS)
                .map(|i| ((i * k) % 7) as f64 / 40.0)
                .collect(),
        };
        let centroids = ClassCentroids {
            classes: (0..SYMBOL_COUNT)
                .map(|k| (k == 0 || k == 4).then(|| histogram(k)))
                .collect(),
        };
        Model::new(
            centroids,
            classifier,
            TrainingSummary {
                samples_per_class: [20, 0, 0, 0, 20, 0],
                seed: 1,
            },
        )
    }

    #[test]
    fn calibration_keeps_the_order_and_sums_to_one() {
        let p = [0.5, 0.2, 0.1, 0.1, 0.05, 0.05];
        let same = calibrate(&p, 1.0);
        for (a, b) in p.iter().zip(same) {
            assert!((a - b).abs() < 1e-12);
        }
        for t in [0.3, 0.7, 2.0] {
            let c = calibrate(&p, t);
            assert!((c.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(c.windows(2).all(|w| w[0] >= w[1]), "{c:?}");
            // Below 1 the top class gains, above 1 it loses.
            assert_eq!(c[0] > p[0], t < 1.0, "{t}: {c:?}");
        }
    }

    #[test]
    fn a_mirrored_glyph_gets_the_mirrored_answer() {
        // The two looks are averaged symmetrically, so mirroring the glyph mirrors the
        // probabilities exactly: ↱ ↔ ↰ and ↻ ↔ ↺ swap, ↑ and ↓ keep theirs.
        let model = Model::shipped().unwrap();
        for (k, symbol) in Symbol::ALL.into_iter().enumerate() {
            let crop = hpl_synth::render_glyph(symbol, 40 + k as u64);
            let mask = hpl_vision::glyph_mask_in_crop(&crop, None).unwrap();
            let direct = model.classify_mask(&mask).unwrap();
            let mirrored = model
                .classify_mask(&image::imageops::flip_horizontal(&mask))
                .unwrap();
            for s in Symbol::ALL {
                let (a, b) = (
                    direct.probabilities[s.index()],
                    mirrored.probabilities[s.mirrored().index()],
                );
                assert!((a - b).abs() < 1e-9, "{symbol:?}: {s:?} {a} vs {b}");
            }
            assert_eq!(mirrored.class, direct.class.mirrored());
        }
    }

    #[test]
    fn low_confidence_is_flagged() {
        let model = tiny_model();
        let p = model.prediction_from([0.4, 0.35, 0.25, 0.0, 0.0, 0.0]);
        assert_eq!(p.class, Symbol::Up);
        assert!(p.unsure);
        let p = model.prediction_from([0.05, 0.0, 0.0, 0.0, 0.95, 0.0]);
        assert_eq!(p.class, Symbol::RotateRight);
        assert!(!p.unsure);
    }

    #[test]
    fn the_shipped_model_loads() {
        let model = Model::shipped().expect("the shipped model is valid for this build");
        assert!(model.training.samples_per_class.iter().sum::<usize>() > 1000);
        assert_eq!(model.describe_kind(), "forest+cnn");
    }
}
