//! Model files: a fitted classifier and everything its features need, in one JSON document.
//!
//! The Hellinger features compare a glyph's density histograms with each class's centroid
//! histograms *computed on the training set*, so the centroids are part of the model: a model
//! without them could not describe a new glyph. The file also records how it was trained and the
//! confidence below which a symbol is reported as unsure.
//!
//! A model may also hold a small convolutional network on the glyph image
//! (`hpl_classify::cnn`); its class probabilities are then averaged with the classifier's. The
//! shipped model is a random forest on the study's features averaged with such a network: the
//! forest alone confuses ↻ and ↺ (its F1 on them was about 0.81 on held-out synthetic glyphs),
//! the network sees the head itself, and two models that look at the glyph in different ways
//! are a hedge against either one fitting the synthetic generator's quirks.
//!
//! Every glyph is looked at twice, as drawn and in a left–right mirror with the classes swapped
//! back ([`GlyphViews`]); the reader, `hpl classify` and `hpl eval` all use the mean of the two.
//!
//! JSON was chosen over a binary format so that a model can be inspected and diffed; the shipped
//! one is about 8 MB (a 100-tree forest fitted on 24 000 glyphs and 150 000 network weights).

use crate::ReadError;
use hpl_classify::cnn::CnnModel;
use hpl_classify::{ClassifierKind, FittedClassifier};
use hpl_core::{SYMBOL_COUNT, Symbol};
use hpl_features::{ClassCentroids, GlyphFeatures};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the model file layout; bumped when a field changes meaning.
const FORMAT_VERSION: u32 = 2;

/// The shipped default model, trained by the command documented in the README.
static SHIPPED_MODEL: &str = include_str!("../../../models/default.json");

/// Confidence below which a symbol is flagged as unsure unless the model says otherwise.
pub const DEFAULT_UNSURE_BELOW: f64 = 0.6;

/// How a model was trained, kept for the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingSummary {
    /// Training glyphs per class, in class-index order.
    pub samples_per_class: [usize; SYMBOL_COUNT],
    /// Seed of the fit.
    pub seed: u64,
}

/// A trained recogniser for single glyphs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    /// File layout version.
    pub format_version: u32,
    /// Number of features the classifier expects.
    pub feature_count: usize,
    /// Per-class centroid histograms for the Hellinger features.
    pub centroids: ClassCentroids,
    /// The fitted classifier.
    pub classifier: FittedClassifier,
    /// A convolutional network on the glyph image, averaged with the classifier when present.
    #[serde(default)]
    pub cnn: Option<CnnModel>,
    /// Symbols with a confidence below this are flagged as unsure.
    pub unsure_below: f64,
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
/// Measured on 2994 held-out synthetic glyphs (seed 2) with the shipped model: accuracy
/// 94.56 % → 94.96 %, rotation arrows 89.7 % → 90.5 %.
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
    /// Its probability.
    pub confidence: f64,
    /// Probabilities of all classes, in class-index order.
    pub probabilities: [f64; SYMBOL_COUNT],
    /// Whether the confidence is below the model's threshold.
    pub unsure: bool,
}

impl Model {
    /// Assembles a model from its parts.
    pub fn new(
        centroids: ClassCentroids,
        classifier: FittedClassifier,
        training: TrainingSummary,
    ) -> Model {
        Model {
            format_version: FORMAT_VERSION,
            feature_count: hpl_features::FEATURE_COUNT,
            centroids,
            classifier,
            cnn: None,
            unsure_below: DEFAULT_UNSURE_BELOW,
            training,
        }
    }

    /// The classifier family.
    pub fn kind(&self) -> ClassifierKind {
        self.classifier.kind()
    }

    /// The default model shipped inside the binary.
    pub fn shipped() -> Result<Model, ReadError> {
        Model::from_json(SHIPPED_MODEL, "<shipped model>")
    }

    /// Loads a model file.
    pub fn load(path: &Path) -> Result<Model, ReadError> {
        let text = std::fs::read_to_string(path).map_err(|e| ReadError::io(path, e))?;
        Model::from_json(&text, &path.display().to_string())
    }

    /// The model given by `path`, or the shipped one.
    pub fn load_or_shipped(path: Option<&Path>) -> Result<Model, ReadError> {
        match path {
            Some(p) => Model::load(p),
            None => Model::shipped(),
        }
    }

    fn from_json(text: &str, origin: &str) -> Result<Model, ReadError> {
        let bad = |reason: String| ReadError::Model {
            path: origin.to_string(),
            reason,
        };
        // The version is read first, alone (the rest of the text is skipped, not built), so that
        // a file of another format gets that message rather than a field-by-field complaint;
        // then the model is read straight into its types. (Reading through a
        // `serde_json::Value` tree first made loading the shipped model take twice as long.)
        #[derive(Deserialize)]
        struct Version {
            format_version: Option<u64>,
        }
        let version: Version =
            serde_json::from_str(text).map_err(|e| bad(format!("not a model file ({e})")))?;
        match version.format_version {
            None => {
                return Err(bad(
                    "not an HPL model (no format_version); train one with `hpl train`".into(),
                ));
            }
            Some(v) if v != FORMAT_VERSION as u64 => {
                return Err(bad(format!(
                    "model format {v} is not supported (this build reads format {FORMAT_VERSION}); retrain it"
                )));
            }
            Some(_) => {}
        }
        let model: Model =
            serde_json::from_str(text).map_err(|e| bad(format!("damaged model file ({e})")))?;
        if model.feature_count != hpl_features::FEATURE_COUNT {
            return Err(bad(format!(
                "model expects {} features but this build computes {}; retrain it",
                model.feature_count,
                hpl_features::FEATURE_COUNT
            )));
        }
        Ok(model)
    }

    /// Saves the model as JSON.
    pub fn save(&self, path: &Path) -> Result<(), ReadError> {
        let text = serde_json::to_string(self).expect("models serialise");
        std::fs::write(path, text).map_err(|e| ReadError::io(path, e))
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

    /// Turns class probabilities into a prediction with this model's unsure threshold.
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny_model() -> Model {
        // Two well-separated classes of random-looking but fixed feature vectors.
        let n = hpl_features::FEATURE_COUNT;
        let x: Vec<Vec<f64>> = (0..40)
            .map(|i| {
                (0..n)
                    .map(|j| ((i % 2) as f64) * 2.0 + ((i * 31 + j * 7) % 13) as f64 / 50.0)
                    .collect()
            })
            .collect();
        let y: Vec<usize> = (0..40).map(|i| if i % 2 == 0 { 0 } else { 4 }).collect();
        let classifier = hpl_classify::fit(ClassifierKind::Knn, &x, &y, 1).unwrap();
        Model::new(
            ClassCentroids::fit(std::iter::empty()),
            classifier,
            TrainingSummary {
                samples_per_class: [20, 0, 0, 0, 20, 0],
                seed: 1,
            },
        )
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
    fn save_and_load_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.json");
        let model = tiny_model();
        model.save(&path).unwrap();
        let back = Model::load(&path).unwrap();
        assert_eq!(back.kind(), ClassifierKind::Knn);
        assert_eq!(back.training, model.training);
        let probe = vec![2.1; hpl_features::FEATURE_COUNT];
        assert_eq!(
            back.classifier.predict_proba(&probe),
            model.classifier.predict_proba(&probe)
        );
    }

    #[test]
    fn damaged_or_foreign_files_are_refused_with_a_reason() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            ("garbage", "not a model file"),
            ("{\"weights\": [1, 2]}", "not an HPL model"),
            ("{\"format_version\": 99}", "format 99 is not supported"),
            (
                "{\"format_version\": 2, \"feature_count\": 3}",
                "damaged model file",
            ),
            ("{\"format_version\": 1}", "retrain it"),
        ];
        for (text, expected) in cases {
            let path = dir.path().join("bad.json");
            std::fs::write(&path, text).unwrap();
            let err = Model::load(&path).unwrap_err().to_string();
            assert!(err.contains(expected), "{text}: {err}");
        }
        let mut value = serde_json::to_value(tiny_model()).unwrap();
        value["feature_count"] = 3.into();
        let path = dir.path().join("old.json");
        std::fs::write(&path, value.to_string()).unwrap();
        let err = Model::load(&path).unwrap_err().to_string();
        assert!(err.contains("retrain"), "{err}");
        assert!(Model::load(&dir.path().join("missing.json")).is_err());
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
        let model = Model::shipped().expect("models/default.json is a valid model for this build");
        assert!(model.training.samples_per_class.iter().sum::<usize>() > 1000);
    }
}
