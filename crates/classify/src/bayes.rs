//! Gaussian naive Bayes from `linfa-bayes`, on standardised features.
//!
//! linfa's `predict_proba` exponentiates the joint log-likelihoods without subtracting their
//! maximum, which underflows to `0/0` with ~130 features; so the public
//! `NaiveBayes::joint_log_likelihood` is normalised here with log-sum-exp. Features are
//! standardised first so that linfa's variance smoothing (a fraction of the largest feature
//! variance) treats every feature alike. With many features, naive Bayes is known to give
//! over-confident (near 0/1) probabilities; they are nonetheless its genuine posteriors.

use crate::ClassifyError;
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;
use linfa::prelude::*;
use linfa_bayes::{GaussianNb, NaiveBayes};
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// A fitted Gaussian naive Bayes model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BayesModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// linfa's model (per-class means, variances, priors).
    pub model: GaussianNb<f64, usize>,
}

impl BayesModel {
    pub(crate) fn fit(x: &[Vec<f64>], y: &[usize]) -> Result<Self, ClassifyError> {
        let standardiser = Standardiser::fit(x);
        let xm = standardiser.transform_matrix(x);
        let ds = Dataset::new(xm, Array1::from(y.to_vec()));
        let model = GaussianNb::params()
            .fit(&ds)
            .map_err(|e| ClassifyError::Backend(format!("naive bayes: {e}")))?;
        Ok(BayesModel {
            standardiser,
            model,
        })
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let z = self.standardiser.transform(x);
        let zm = Array2::from_shape_vec((1, z.len()), z).expect("one row");
        let jll = self.model.joint_log_likelihood(zm.view());
        let mut logp = [f64::NEG_INFINITY; SYMBOL_COUNT];
        for (&&c, v) in &jll {
            if c < SYMBOL_COUNT {
                logp[c] = v[0];
            }
        }
        let max = logp.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut p = [0.0; SYMBOL_COUNT];
        if max.is_finite() {
            for (o, &l) in p.iter_mut().zip(&logp) {
                *o = (l - max).exp();
            }
            let s: f64 = p.iter().sum();
            p.iter_mut().for_each(|v| *v /= s);
        }
        p
    }
}
