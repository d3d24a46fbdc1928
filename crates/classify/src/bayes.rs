//! Gaussian naive Bayes on standardised features, with `linfa-bayes`'s statistics.
//!
//! Each class keeps its prior (its share of the training rows), the mean of every feature and
//! its variance plus a smoothing term (1e-9 of the largest feature variance over all rows) —
//! what `linfa-bayes`' `GaussianNb` computes, with ndarray's own mean and variance, so the
//! numbers are the same. They are computed here rather than taken from a fitted `GaussianNb`
//! because that type keeps them private and needs linfa to predict, which reading a photo
//! should not. The joint log-likelihood is computed as linfa does, then normalised with
//! log-sum-exp: linfa's `predict_proba` exponentiates without subtracting the maximum, which
//! underflows to `0/0` with ~130 features. Features are standardised first so that the
//! smoothing treats every feature alike. A test checks the log-likelihoods against linfa's.
//!
//! With many features, naive Bayes is known to give over-confident (near 0/1) probabilities;
//! they are nonetheless its genuine posteriors.

use crate::params::{ParamError, Params, invalid};
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;

/// Variance smoothing, as a share of the largest feature variance (linfa's default).
pub const BAYES_VAR_SMOOTHING: f64 = 1e-9;

/// One class's Gaussian.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassGaussian {
    /// The class.
    pub class: usize,
    /// Its share of the training rows.
    pub prior: f64,
    /// Mean of each (standardised) feature.
    pub mean: Vec<f64>,
    /// Variance of each feature, smoothing included.
    pub variance: Vec<f64>,
}

/// A fitted Gaussian naive Bayes model.
#[derive(Debug, Clone)]
pub struct BayesModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// One Gaussian per class present in training, in class order.
    pub classes: Vec<ClassGaussian>,
}

impl ClassGaussian {
    /// `ln p(class) + ln p(z | class)` for a standardised row, in linfa's order of operations.
    fn joint_log_likelihood(&self, z: &[f64]) -> f64 {
        let two_pi = 2.0 * std::f64::consts::PI;
        let log_norm = -0.5 * self.variance.iter().map(|s| (two_pi * s).ln()).sum::<f64>();
        let squares = z
            .iter()
            .zip(&self.mean)
            .zip(&self.variance)
            .map(|((x, m), s)| (x - m).powi(2) / s)
            .sum::<f64>();
        (log_norm - squares * 0.5) + self.prior.ln()
    }
}

impl BayesModel {
    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let z = self.standardiser.transform(x);
        let mut logp = [f64::NEG_INFINITY; SYMBOL_COUNT];
        for c in &self.classes {
            logp[c.class] = c.joint_log_likelihood(&z);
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

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        let (m, d) = (self.classes.len(), self.standardiser.dim());
        self.standardiser.put(p, &format!("{prefix}standardiser."));
        let classes = self.classes.iter().map(|c| c.class as u16).collect();
        p.put_u16(format!("{prefix}classes"), vec![m], classes);
        let priors = self.classes.iter().map(|c| c.prior).collect();
        p.put_f64(format!("{prefix}priors"), vec![m], priors);
        let means = self.classes.iter().flat_map(|c| c.mean.clone()).collect();
        p.put_f64(format!("{prefix}means"), vec![m, d], means);
        let variances = self
            .classes
            .iter()
            .flat_map(|c| c.variance.clone())
            .collect();
        p.put_f64(format!("{prefix}variances"), vec![m, d], variances);
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let name = |n: &str| format!("{prefix}{n}");
        let standardiser = Standardiser::take(p, &name("standardiser."), d)?;
        let (_, classes) = p.take_u16(&name("classes"), &[None])?;
        let m = classes.len();
        if m == 0
            || classes.windows(2).any(|w| w[0] >= w[1])
            || classes.iter().any(|&c| c as usize >= SYMBOL_COUNT)
        {
            return Err(invalid(&name("classes"), "not increasing class indices"));
        }
        let (_, priors) = p.take_f64(&name("priors"), &[Some(m)])?;
        let (_, means) = p.take_f64(&name("means"), &[Some(m), Some(d)])?;
        let (_, variances) = p.take_f64(&name("variances"), &[Some(m), Some(d)])?;
        if variances.iter().any(|v| v.is_nan() || *v <= 0.0) {
            return Err(invalid(&name("variances"), "a variance is not positive"));
        }
        let classes = classes
            .iter()
            .enumerate()
            .map(|(k, &class)| ClassGaussian {
                class: class as usize,
                prior: priors[k],
                mean: means[k * d..(k + 1) * d].to_vec(),
                variance: variances[k * d..(k + 1) * d].to_vec(),
            })
            .collect();
        Ok(BayesModel {
            standardiser,
            classes,
        })
    }
}

#[cfg(feature = "fit")]
mod training {
    use super::{BAYES_VAR_SMOOTHING, BayesModel, ClassGaussian};
    use crate::ClassifyError;
    use crate::standardise::Standardiser;
    use hpl_core::SYMBOL_COUNT;
    use ndarray::Axis;

    impl BayesModel {
        /// Per-class priors, means and smoothed variances, computed as `linfa-bayes` does.
        pub(crate) fn fit(x: &[Vec<f64>], y: &[usize]) -> Result<Self, ClassifyError> {
            let standardiser = Standardiser::fit(x);
            let xm = standardiser.transform_matrix(x);
            let largest = xm
                .var_axis(Axis(0), 0.0)
                .iter()
                .cloned()
                .fold(f64::NEG_INFINITY, f64::max);
            if !largest.is_finite() {
                return Err(ClassifyError::Backend(
                    "naive bayes: no feature variance".into(),
                ));
            }
            let epsilon = BAYES_VAR_SMOOTHING * largest;
            let mut classes = Vec::new();
            for class in 0..SYMBOL_COUNT {
                let rows: Vec<usize> = (0..y.len()).filter(|&i| y[i] == class).collect();
                if rows.is_empty() {
                    continue;
                }
                let members = xm.select(Axis(0), &rows);
                let mean = members.mean_axis(Axis(0)).expect("rows of the class");
                let variance = members.var_axis(Axis(0), 0.0) + epsilon;
                classes.push(ClassGaussian {
                    class,
                    prior: rows.len() as f64 / y.len() as f64,
                    mean: mean.to_vec(),
                    variance: variance.to_vec(),
                });
            }
            Ok(BayesModel {
                standardiser,
                classes,
            })
        }
    }
}

#[cfg(all(test, feature = "fit"))]
mod tests {
    use super::*;
    use linfa::prelude::*;
    use linfa_bayes::{GaussianNb, NaiveBayes};
    use rand::{RngExt, SeedableRng};

    #[test]
    fn log_likelihoods_are_linfa_s() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let x: Vec<Vec<f64>> = (0..120)
            .map(|i| {
                (0..6)
                    .map(|j| rng.random_range(-1.0..1.0) + ((i % 4 == j) as u8 as f64) * 2.0)
                    .collect()
            })
            .collect();
        let y: Vec<usize> = (0..120).map(|i| [0, 1, 3, 5][i % 4]).collect();
        let ours = BayesModel::fit(&x, &y).unwrap();
        let xm = ours.standardiser.transform_matrix(&x);
        let theirs = GaussianNb::params()
            .fit(&Dataset::new(xm, ndarray::Array1::from(y.clone())))
            .unwrap();
        for _ in 0..40 {
            let q: Vec<f64> = (0..6).map(|_| rng.random_range(-2.0..3.0)).collect();
            let z = ours.standardiser.transform(&q);
            let row = ndarray::Array2::from_shape_vec((1, 6), z.clone()).unwrap();
            let jll = theirs.joint_log_likelihood(row.view());
            assert_eq!(jll.len(), ours.classes.len());
            for c in &ours.classes {
                let (a, b) = (c.joint_log_likelihood(&z), jll[&c.class][0]);
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "class {}: {a} against linfa's {b}",
                    c.class
                );
            }
        }
    }

    #[test]
    fn a_stored_model_predicts_the_same() {
        let x: Vec<Vec<f64>> = (0..30)
            .map(|i| vec![(i % 3) as f64 + i as f64 / 60.0, (i % 2) as f64])
            .collect();
        let y: Vec<usize> = (0..30).map(|i| i % 3).collect();
        let model = BayesModel::fit(&x, &y).unwrap();
        let mut p = Params::new();
        model.put(&mut p, "nb.");
        let back = BayesModel::take(&mut p, "nb.", 2).unwrap();
        assert!(p.is_empty());
        assert_eq!(back.classes, model.classes);
        assert_eq!(back.proba(&[1.2, 0.0]), model.proba(&[1.2, 0.0]));
    }
}
