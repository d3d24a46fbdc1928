//! Support vector machine: `linfa-svm` C-SVC with an RBF kernel, one-vs-all.
//!
//! For each class present in training, a binary C-SVC (class vs rest) is trained by linfa's SMO
//! solver on standardised features, with the Gaussian kernel `exp(-|a-b|^2 / eps)` and
//! `eps = d` (the number of features; scikit-learn's `gamma = "scale"` for unit-variance
//! features), `C = ` [`SVM_C`], solver tolerance 1e-3 (libsvm's default; linfa's shrinking is left off because it overflows
//! a `usize` in `do_shrinking` on small problems). The
//! dense kernel matrix is `n^2` floats, so at most [`SVM_MAX_TRAIN`] training rows are used (a
//! seeded, stratified subsample when there are more) — this bounds time and memory.
//!
//! Probabilities are a softmax of the one-vs-all decision values `f_c(x)` scaled by `s`:
//! `p_c ∝ exp(s f_c(x))` over present classes. The scale is fitted at training time by a grid
//! search minimising the training cross-entropy, then clamped to `[1, 10]` (training decision
//! values are optimistic, so a too-large `s` is capped).

use crate::ClassifyError;
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;
use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, ArrayView1, Axis};
use serde::{Deserialize, Serialize};

/// Penalty C of the soft margin.
pub const SVM_C: f64 = 10.0;
/// Largest number of training rows given to the SMO solver.
pub const SVM_MAX_TRAIN: usize = 3000;

/// A fitted one-vs-all RBF SVM.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SvmModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// `(class, binary machine)` for each class present in training.
    pub machines: Vec<(usize, Svm<f64, bool>)>,
    /// Softmax scale applied to decision values.
    pub scale: f64,
}

impl SvmModel {
    pub(crate) fn fit(x: &[Vec<f64>], y: &[usize], seed: u64) -> Result<Self, ClassifyError> {
        let (train, _) = if x.len() > SVM_MAX_TRAIN {
            crate::eval::stratified_split(y, SVM_MAX_TRAIN as f64 / x.len() as f64, seed)
        } else {
            ((0..x.len()).collect(), Vec::new())
        };
        let xs: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
        let ys: Vec<usize> = train.iter().map(|&i| y[i]).collect();
        let standardiser = Standardiser::fit(&xs);
        let xm = standardiser.transform_matrix(&xs);
        let d = xm.ncols() as f64;
        let mut present = [false; SYMBOL_COUNT];
        ys.iter().for_each(|&c| present[c] = true);
        let mut machines = Vec::new();
        for c in (0..SYMBOL_COUNT).filter(|&c| present[c]) {
            let target = Array1::from_iter(ys.iter().map(|&v| v == c));
            let ds = Dataset::new(xm.clone(), target);
            let svm = Svm::<f64, bool>::params()
                .gaussian_kernel(d)
                .pos_neg_weights(SVM_C, SVM_C)
                .eps(1e-3)
                .fit(&ds)
                .map_err(|e| ClassifyError::Backend(format!("svm: {e}")))?;
            machines.push((c, svm));
        }
        let mut model = SvmModel {
            standardiser,
            machines,
            scale: 1.0,
        };
        let decisions: Vec<Vec<f64>> = xm.axis_iter(Axis(0)).map(|r| model.decisions(r)).collect();
        model.scale = fit_scale(&decisions, &ys, &model.classes());
        Ok(model)
    }

    fn classes(&self) -> Vec<usize> {
        self.machines.iter().map(|(c, _)| *c).collect()
    }

    fn decisions(&self, z: ArrayView1<f64>) -> Vec<f64> {
        self.machines
            .iter()
            .map(|(_, m)| m.weighted_sum(&z) - m.rho)
            .collect()
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let z = Array1::from(self.standardiser.transform(x));
        let f = self.decisions(z.view());
        let mut p = [0.0; SYMBOL_COUNT];
        for (c, v) in self.classes().into_iter().zip(softmax(&f, self.scale)) {
            p[c] = v;
        }
        p
    }
}

/// `softmax(s * f)`, computed stably.
pub(crate) fn softmax(f: &[f64], s: f64) -> Vec<f64> {
    let max = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = f.iter().map(|v| ((v - max) * s).exp()).collect();
    let sum: f64 = e.iter().sum();
    e.into_iter().map(|v| v / sum).collect()
}

fn fit_scale(decisions: &[Vec<f64>], y: &[usize], classes: &[usize]) -> f64 {
    let nll = |s: f64| -> f64 {
        decisions
            .iter()
            .zip(y)
            .map(|(f, &c)| {
                let j = classes.iter().position(|&k| k == c).unwrap_or(0);
                -softmax(f, s)[j].max(1e-12).ln()
            })
            .sum()
    };
    let mut best = (f64::INFINITY, 1.0);
    for i in 0..=36 {
        let s = 1.0 + 0.25 * i as f64;
        let v = nll(s);
        if v < best.0 {
            best = (v, s);
        }
    }
    best.1
}
