//! The seven classifiers of the EPFL study behind one interface, plus evaluation.
//!
//! A [`FittedClassifier`] gives class probabilities over all `SYMBOL_COUNT` classes
//! ([`hpl_core::Symbol::index`]) for a fixed-length feature vector; classes absent from training
//! get probability 0. It predicts with plain Rust over plain numbers, and it is stored as named
//! arrays ([`params`]), so reading a photo needs no machine-learning framework.
//!
//! Training is behind the `fit` feature (off by default; it brings linfa, candle, ndarray and
//! rand): `fit` trains a [`ClassifierKind`] on feature vectors with class indices,
//! `cnn::CnnModel::fit` the glyph network, and `stratified_split` splits a data set. Each
//! method's fitting sits in its module beside its prediction, which it must match.
//!
//! One module per method, each explaining its choices and hyperparameters:
//! [`tree`] (CART grown here, leaf frequencies), [`forest`] (bagged trees), [`adaboost`]
//! (SAMME over shallow trees), [`svm`] (linfa-svm RBF, one-vs-all), [`mlp`] (candle),
//! [`knn`] (exact linear search), [`bayes`] (Gaussian NB); [`cnn`] for the glyph network,
//! [`standardise`] for z-scores and [`eval`] for the confusion matrix. Fitting is deterministic
//! for a given seed.

#![deny(missing_docs)]

pub mod adaboost;
pub mod bayes;
pub mod cnn;
pub mod eval;
pub mod forest;
pub mod knn;
pub mod mlp;
pub mod params;
pub mod standardise;
pub mod svm;
pub mod tree;

pub use eval::ConfusionMatrix;
#[cfg(feature = "fit")]
pub use eval::stratified_split;
pub use params::{ParamError, Params};

use hpl_core::SYMBOL_COUNT;
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;

/// The seven methods compared by the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ClassifierKind {
    /// Single CART decision tree.
    DecisionTree,
    /// RBF support vector machine, one-vs-all.
    Svm,
    /// Multi-layer perceptron.
    Mlp,
    /// k-nearest neighbours.
    Knn,
    /// Random forest.
    RandomForest,
    /// AdaBoost (SAMME).
    AdaBoost,
    /// Gaussian naive Bayes.
    NaiveBayes,
}

impl ClassifierKind {
    /// All kinds, in the study's order.
    pub const ALL: [ClassifierKind; 7] = [
        ClassifierKind::DecisionTree,
        ClassifierKind::Svm,
        ClassifierKind::Mlp,
        ClassifierKind::Knn,
        ClassifierKind::RandomForest,
        ClassifierKind::AdaBoost,
        ClassifierKind::NaiveBayes,
    ];

    /// Short name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            ClassifierKind::DecisionTree => "tree",
            ClassifierKind::Svm => "svm",
            ClassifierKind::Mlp => "mlp",
            ClassifierKind::Knn => "knn",
            ClassifierKind::RandomForest => "forest",
            ClassifierKind::AdaBoost => "adaboost",
            ClassifierKind::NaiveBayes => "bayes",
        }
    }

    /// Long name accepted by [`FromStr`].
    fn long_name(self) -> &'static str {
        match self {
            ClassifierKind::DecisionTree => "decision_tree",
            ClassifierKind::Svm => "support_vector_machine",
            ClassifierKind::Mlp => "multilayer_perceptron",
            ClassifierKind::Knn => "k_nearest_neighbours",
            ClassifierKind::RandomForest => "random_forest",
            ClassifierKind::AdaBoost => "ada_boost",
            ClassifierKind::NaiveBayes => "naive_bayes",
        }
    }

    /// One-line description with the main hyperparameters.
    pub fn description(self) -> &'static str {
        match self {
            ClassifierKind::DecisionTree => "CART decision tree (Gini, depth <= 12, >= 2 per leaf)",
            ClassifierKind::Svm => {
                "SVM, RBF kernel (gamma = 1/d, C = 10), one-vs-all, softmax probabilities"
            }
            ClassifierKind::Mlp => "MLP 128-64 ReLU, AdamW lr 0.01, 150 epochs, batch 64",
            ClassifierKind::Knn => "k-nearest neighbours, k = 5, distance-weighted, standardised",
            ClassifierKind::RandomForest => {
                "random forest, 100 bagged trees, feature subset per tree"
            }
            ClassifierKind::AdaBoost => "AdaBoost SAMME, 100 rounds of depth-3 trees",
            ClassifierKind::NaiveBayes => "Gaussian naive Bayes, standardised",
        }
    }
}

impl fmt::Display for ClassifierKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A classifier name that [`ClassifierKind::from_str`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown classifier `{0}`: expected one of tree, svm, mlp, knn, forest, adaboost, bayes \
     (or decision_tree, random_forest, naive_bayes, ...)"
)]
pub struct UnknownClassifier(pub String);

impl FromStr for ClassifierKind {
    type Err = UnknownClassifier;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let norm = s.trim().to_ascii_lowercase().replace(['-', ' '], "_");
        let alias = match norm.as_str() {
            "dt" | "decisiontree" => Some(ClassifierKind::DecisionTree),
            "rf" | "randomforest" => Some(ClassifierKind::RandomForest),
            "nb" | "naivebayes" | "gaussian_nb" => Some(ClassifierKind::NaiveBayes),
            "k_nn" | "nearest_neighbours" | "nearest_neighbors" | "k_nearest_neighbors" => {
                Some(ClassifierKind::Knn)
            }
            "neural_network" | "multi_layer_perceptron" => Some(ClassifierKind::Mlp),
            _ => None,
        };
        alias
            .or_else(|| {
                ClassifierKind::ALL
                    .into_iter()
                    .find(|k| k.name() == norm || k.long_name() == norm)
            })
            .ok_or_else(|| UnknownClassifier(s.to_string()))
    }
}

/// Why a classifier could not be trained (with the `fit` feature).
#[derive(Debug, thiserror::Error)]
pub enum ClassifyError {
    /// No training rows.
    #[error("empty training set")]
    EmptyTrainingSet,
    /// Rows have zero features.
    #[error("feature vectors are empty")]
    NoFeatures,
    /// `x` and `y` differ in length.
    #[error("{rows} feature rows but {labels} labels")]
    LengthMismatch {
        /// Number of rows.
        rows: usize,
        /// Number of labels.
        labels: usize,
    },
    /// A row's length differs from the first row's.
    #[error("row {row} has {found} features, expected {expected}")]
    RaggedFeatures {
        /// Offending row.
        row: usize,
        /// Length of row 0.
        expected: usize,
        /// Length of the offending row.
        found: usize,
    },
    /// A NaN or infinite feature value.
    #[error("non-finite feature value at row {row}, column {column}")]
    NonFinite {
        /// Row.
        row: usize,
        /// Column.
        column: usize,
    },
    /// A label outside `0..SYMBOL_COUNT`.
    #[error("label {label} at row {row} is not a class index below {SYMBOL_COUNT}")]
    InvalidLabel {
        /// Row.
        row: usize,
        /// The label.
        label: usize,
    },
    /// Only one class occurs in the training set; there is nothing to discriminate.
    #[error("training set contains only one class ({0})")]
    OneClass(usize),
    /// The underlying library failed.
    #[error("classifier backend failed: {0}")]
    Backend(String),
}

#[derive(Debug, Clone)]
enum Model {
    DecisionTree(tree::TreeModel),
    Svm(svm::SvmModel),
    Mlp(mlp::MlpModel),
    Knn(knn::KnnModel),
    RandomForest(forest::ForestModel),
    AdaBoost(adaboost::AdaBoostModel),
    NaiveBayes(bayes::BayesModel),
}

/// A trained classifier of any kind; stored as named arrays with
/// [`FittedClassifier::put_params`].
#[derive(Debug, Clone)]
pub struct FittedClassifier {
    kind: ClassifierKind,
    n_features: usize,
    present: [bool; SYMBOL_COUNT],
    model: Model,
}

/// Index of the largest value (lowest index on ties; NaN never wins).
pub(crate) fn argmax(p: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in p.iter().enumerate() {
        if v > p[best] || p[best].is_nan() {
            best = i;
        }
    }
    best
}

#[cfg(feature = "fit")]
fn validate(x: &[Vec<f64>], y: &[usize]) -> Result<[bool; SYMBOL_COUNT], ClassifyError> {
    validate_rows(x, y, None, f64::is_finite)
}

/// Checks training rows (all of length `width`, or of the first row's length when `None`) and
/// labels, and returns which classes occur.
#[cfg(feature = "fit")]
pub(crate) fn validate_rows<T: Copy>(
    x: &[Vec<T>],
    y: &[usize],
    width: Option<usize>,
    finite: impl Fn(T) -> bool,
) -> Result<[bool; SYMBOL_COUNT], ClassifyError> {
    if x.is_empty() {
        return Err(ClassifyError::EmptyTrainingSet);
    }
    if x.len() != y.len() {
        return Err(ClassifyError::LengthMismatch {
            rows: x.len(),
            labels: y.len(),
        });
    }
    let d = width.unwrap_or(x[0].len());
    if d == 0 {
        return Err(ClassifyError::NoFeatures);
    }
    for (row, r) in x.iter().enumerate() {
        if r.len() != d {
            return Err(ClassifyError::RaggedFeatures {
                row,
                expected: d,
                found: r.len(),
            });
        }
        if let Some(column) = r.iter().position(|&v| !finite(v)) {
            return Err(ClassifyError::NonFinite { row, column });
        }
    }
    let mut present = [false; SYMBOL_COUNT];
    for (row, &label) in y.iter().enumerate() {
        if label >= SYMBOL_COUNT {
            return Err(ClassifyError::InvalidLabel { row, label });
        }
        present[label] = true;
    }
    if present.iter().filter(|&&p| p).count() < 2 {
        return Err(ClassifyError::OneClass(y[0]));
    }
    Ok(present)
}

#[cfg(feature = "fit")]
fn to_arrays(x: &[Vec<f64>], y: &[usize]) -> (ndarray::Array2<f64>, ndarray::Array1<usize>) {
    let d = x[0].len();
    let xm = ndarray::Array2::from_shape_fn((x.len(), d), |(i, j)| x[i][j]);
    (xm, ndarray::Array1::from(y.to_vec()))
}

/// Trains a classifier of the given kind.
///
/// `x`: rows of equal length, all finite; `y`: class indices in `0..SYMBOL_COUNT` (some classes
/// may be absent, but at least two must occur). Deterministic for a given `seed`.
#[cfg(feature = "fit")]
pub fn fit(
    kind: ClassifierKind,
    x: &[Vec<f64>],
    y: &[usize],
    seed: u64,
) -> Result<FittedClassifier, ClassifyError> {
    let present = validate(x, y)?;
    let model = match kind {
        ClassifierKind::DecisionTree => {
            let (xm, ym) = to_arrays(x, y);
            Model::DecisionTree(tree::TreeModel::fit(&xm, &ym)?)
        }
        ClassifierKind::RandomForest => {
            let (xm, ym) = to_arrays(x, y);
            Model::RandomForest(forest::ForestModel::fit(
                &xm,
                &ym,
                seed,
                forest::FOREST_TREES,
            )?)
        }
        ClassifierKind::AdaBoost => {
            let (xm, ym) = to_arrays(x, y);
            Model::AdaBoost(adaboost::AdaBoostModel::fit(
                &xm,
                &ym,
                adaboost::ADABOOST_ROUNDS,
                adaboost::ADABOOST_DEPTH,
            )?)
        }
        ClassifierKind::Svm => Model::Svm(svm::SvmModel::fit(x, y, seed)?),
        ClassifierKind::Mlp => Model::Mlp(mlp::MlpModel::fit(x, y, seed, mlp::MLP_EPOCHS)?),
        ClassifierKind::Knn => Model::Knn(knn::KnnModel::fit(x, y)),
        ClassifierKind::NaiveBayes => Model::NaiveBayes(bayes::BayesModel::fit(x, y)?),
    };
    Ok(FittedClassifier {
        kind,
        n_features: x[0].len(),
        present,
        model,
    })
}

impl FittedClassifier {
    /// Which method this is.
    pub fn kind(&self) -> ClassifierKind {
        self.kind
    }

    /// Length of the feature vectors it was trained on.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Which classes occurred in training.
    pub fn classes_present(&self) -> [bool; SYMBOL_COUNT] {
        self.present
    }

    /// Writes the classifier under `prefix`: `classes_present` (one flag per class) and its
    /// method's arrays. The kind and the feature count are not written: the file keeps them
    /// in its header, and [`FittedClassifier::take_params`] is given them.
    pub fn put_params(&self, p: &mut Params, prefix: &str) {
        p.put_flags(format!("{prefix}classes_present"), &self.present);
        match &self.model {
            Model::DecisionTree(m) => m.put(p, prefix),
            Model::Svm(m) => m.put(p, prefix),
            Model::Mlp(m) => m.put(p, prefix),
            Model::Knn(m) => m.put(p, prefix),
            Model::RandomForest(m) => m.put(p, prefix),
            Model::AdaBoost(m) => m.put(p, prefix),
            Model::NaiveBayes(m) => m.put(p, prefix),
        }
    }

    /// Rebuilds a classifier of `kind` on `n_features` features from what
    /// [`FittedClassifier::put_params`] wrote, taking its arrays out of `p`.
    pub fn take_params(
        kind: ClassifierKind,
        n_features: usize,
        p: &mut Params,
        prefix: &str,
    ) -> Result<FittedClassifier, ParamError> {
        let flags = format!("{prefix}classes_present");
        let present: [bool; SYMBOL_COUNT] = p.take_flags(&flags)?;
        if present.iter().filter(|&&c| c).count() < 2 {
            return Err(params::invalid(&flags, "fewer than two classes"));
        }
        if n_features == 0 {
            return Err(params::invalid(&flags, "a classifier of no features"));
        }
        let d = n_features;
        let model = match kind {
            ClassifierKind::DecisionTree => {
                Model::DecisionTree(tree::TreeModel::take(p, prefix, d)?)
            }
            ClassifierKind::Svm => Model::Svm(svm::SvmModel::take(p, prefix, d)?),
            ClassifierKind::Mlp => Model::Mlp(mlp::MlpModel::take(p, prefix, d)?),
            ClassifierKind::Knn => Model::Knn(knn::KnnModel::take(p, prefix, d)?),
            ClassifierKind::RandomForest => {
                Model::RandomForest(forest::ForestModel::take(p, prefix, d)?)
            }
            ClassifierKind::AdaBoost => {
                Model::AdaBoost(adaboost::AdaBoostModel::take(p, prefix, d)?)
            }
            ClassifierKind::NaiveBayes => Model::NaiveBayes(bayes::BayesModel::take(p, prefix, d)?),
        };
        Ok(FittedClassifier {
            kind,
            n_features,
            present,
            model,
        })
    }

    /// Probabilities over the `SYMBOL_COUNT` classes, summing to 1; classes absent from training
    /// get 0. A non-finite model output (not expected) falls back to uniform over present
    /// classes.
    ///
    /// # Panics
    /// If `x.len()` differs from [`FittedClassifier::n_features`].
    pub fn predict_proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        assert_eq!(
            x.len(),
            self.n_features,
            "feature vector has {} values, the model expects {}",
            x.len(),
            self.n_features
        );
        let mut p = match &self.model {
            Model::DecisionTree(m) => m.proba(x),
            Model::Svm(m) => m.proba(x),
            Model::Mlp(m) => m.proba(x),
            Model::Knn(m) => m.proba(x),
            Model::RandomForest(m) => m.proba(x),
            Model::AdaBoost(m) => m.proba(x),
            Model::NaiveBayes(m) => m.proba(x),
        };
        for (v, &present) in p.iter_mut().zip(&self.present) {
            if !present || !v.is_finite() || *v < 0.0 {
                *v = 0.0;
            }
        }
        let s: f64 = p.iter().sum();
        if s > 0.0 {
            p.iter_mut().for_each(|v| *v /= s);
        } else {
            let k = self.present.iter().filter(|&&b| b).count() as f64;
            for (v, &present) in p.iter_mut().zip(&self.present) {
                *v = if present { 1.0 / k } else { 0.0 };
            }
        }
        p
    }

    /// The most probable class (lowest index on ties).
    pub fn predict(&self, x: &[f64]) -> usize {
        argmax(&self.predict_proba(x))
    }

    /// [`FittedClassifier::predict_proba`] for many rows, in parallel.
    pub fn predict_batch(&self, x: &[Vec<f64>]) -> Vec<[f64; SYMBOL_COUNT]> {
        x.par_iter().map(|r| self.predict_proba(r)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_aliases() {
        for k in ClassifierKind::ALL {
            assert_eq!(k.name().parse::<ClassifierKind>().unwrap(), k);
            assert_eq!(k.to_string().parse::<ClassifierKind>().unwrap(), k);
            assert_eq!(k.long_name().parse::<ClassifierKind>().unwrap(), k);
            assert!(!k.description().is_empty());
        }
        assert_eq!(
            "Random-Forest".parse::<ClassifierKind>().unwrap(),
            ClassifierKind::RandomForest
        );
        assert_eq!(
            "naive_bayes".parse::<ClassifierKind>().unwrap(),
            ClassifierKind::NaiveBayes
        );
        assert_eq!(
            "adaboost".parse::<ClassifierKind>().unwrap(),
            ClassifierKind::AdaBoost
        );
        let err = "lasso".parse::<ClassifierKind>().unwrap_err().to_string();
        for k in ClassifierKind::ALL {
            assert!(err.contains(k.name()), "{err}");
        }
    }

    #[test]
    fn argmax_ties_and_nan() {
        assert_eq!(argmax(&[0.2, 0.4, 0.4]), 1);
        assert_eq!(argmax(&[f64::NAN, 0.1]), 1);
    }
}
