//! AdaBoost, multi-class SAMME (Zhu, Zou, Rosset & Hastie 2009) over shallow trees
//! ([`crate::tree`]).
//!
//! Each of up to [`ADABOOST_ROUNDS`] rounds fits a depth-[`ADABOOST_DEPTH`] tree on the
//! current sample weights, computes its weighted error `err`, and gets
//! `alpha = ln((1 - err) / err) + ln(K - 1)` (`K` = classes present); misclassified samples'
//! weights are multiplied by `exp(alpha)` and renormalised. A round whose error is no better
//! than chance (`err >= 1 - 1/K`) stops boosting; a perfect tree (`err = 0`) is kept with a
//! large finite weight and stops it too. It is written here over the tree grower rather than
//! taken from `linfa-ensemble`, whose fitted `AdaBoost` predicts classes only and cannot be
//! stored.
//!
//! Probabilities are the normalised weighted vote, `p_k = sum_m alpha_m [h_m(x) = k] / sum_m
//! alpha_m` — scikit-learn's SAMME decision function before its softmax. Its argmax is the SAMME
//! prediction, it sums to 1 and it is 0 for classes no tree predicts.

use crate::params::{ParamError, Params, invalid};
use crate::tree::{CompactTree, put_trees, take_trees};
use hpl_core::SYMBOL_COUNT;

/// Maximum number of boosting rounds.
pub const ADABOOST_ROUNDS: usize = 100;
/// Depth of each weak learner.
pub const ADABOOST_DEPTH: usize = 3;

/// A fitted SAMME ensemble.
#[derive(Debug, Clone)]
pub struct AdaBoostModel {
    /// Weak learners.
    pub trees: Vec<CompactTree>,
    /// Their weights (alpha).
    pub alphas: Vec<f64>,
}

/// SAMME weight of a learner with weighted error `err` among `k` classes.
pub fn samme_alpha(err: f64, k: usize) -> f64 {
    let err = err.max(1e-10);
    ((1.0 - err) / err).ln() + ((k.max(2) - 1) as f64).ln()
}

impl AdaBoostModel {
    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let mut p = [0.0; SYMBOL_COUNT];
        for (t, a) in self.trees.iter().zip(&self.alphas) {
            p[t.predict(x)] += a;
        }
        let s: f64 = p.iter().sum();
        if s > 0.0 {
            p.iter_mut().for_each(|v| *v /= s);
        }
        p
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        put_trees(p, &format!("{prefix}trees."), &self.trees);
        p.put_f64(
            format!("{prefix}alphas"),
            vec![self.alphas.len()],
            self.alphas.clone(),
        );
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let trees = take_trees(p, &format!("{prefix}trees."), d)?;
        let name = format!("{prefix}alphas");
        let (_, alphas) = p.take_f64(&name, &[Some(trees.len())])?;
        if alphas.is_empty() {
            return Err(invalid(&name, "no rounds"));
        }
        Ok(AdaBoostModel { trees, alphas })
    }
}

#[cfg(feature = "fit")]
mod training {
    use super::{AdaBoostModel, samme_alpha};
    use crate::ClassifyError;
    use crate::tree::{GrowParams, grow};
    use hpl_core::SYMBOL_COUNT;
    use ndarray::{Array1, Array2};

    impl AdaBoostModel {
        pub(crate) fn fit(
            x: &Array2<f64>,
            y: &Array1<usize>,
            rounds: usize,
            depth: usize,
        ) -> Result<Self, ClassifyError> {
            let n = x.nrows();
            let k = {
                let mut seen = [false; SYMBOL_COUNT];
                y.iter().for_each(|&c| seen[c] = true);
                seen.iter().filter(|&&s| s).count()
            };
            let params = GrowParams {
                max_depth: depth,
                min_leaf: 1e-6,
            };
            let rows: Vec<Vec<f64>> = x.outer_iter().map(|r| r.to_vec()).collect();
            // Weights scaled to sum to n, so the grower's split limits (in weight units) behave as
            // counts.
            let mut w = vec![1.0f64; n];
            let mut model = AdaBoostModel {
                trees: Vec::new(),
                alphas: Vec::new(),
            };
            for _ in 0..rounds {
                let wf = Array1::from_iter(w.iter().map(|&v| v as f32));
                let tree = grow(x, y, Some(&wf), params, None)?;
                let miss: Vec<bool> = rows
                    .iter()
                    .zip(y)
                    .map(|(r, &c)| tree.predict(r) != c)
                    .collect();
                let total: f64 = w.iter().sum();
                let err = miss
                    .iter()
                    .zip(&w)
                    .filter(|(m, _)| **m)
                    .map(|(_, w)| w)
                    .sum::<f64>()
                    / total;
                if err >= 1.0 - 1.0 / k as f64 {
                    if model.trees.is_empty() {
                        model.trees.push(tree);
                        model.alphas.push(1.0);
                    }
                    break;
                }
                let alpha = samme_alpha(err, k);
                model.trees.push(tree);
                model.alphas.push(alpha);
                if err <= 0.0 {
                    break;
                }
                for (wi, m) in w.iter_mut().zip(&miss) {
                    if *m {
                        *wi *= alpha.exp();
                    }
                }
                let s: f64 = w.iter().sum();
                w.iter_mut().for_each(|v| *v *= n as f64 / s);
            }
            Ok(model)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "fit")]
    use ndarray::{Array1, Array2};

    #[test]
    fn samme_alpha_by_hand() {
        // K = 3, err = 0.25: ln(0.75/0.25) + ln 2 = ln 6.
        assert!((samme_alpha(0.25, 3) - 6f64.ln()).abs() < 1e-12);
        // Two classes: reduces to discrete AdaBoost, 2 * (1/2 ln((1-e)/e)).
        assert!((samme_alpha(0.1, 2) - 9f64.ln()).abs() < 1e-12);
        // Chance level for K classes gives alpha 0.
        assert!(samme_alpha(5.0 / 6.0, 6).abs() < 1e-12);
    }

    #[cfg(feature = "fit")]
    #[test]
    fn first_round_weights_by_hand() {
        // 1-D, 4 points, classes 0,1,2,0; a stump can isolate only one interval cut.
        let x = Array2::from_shape_vec((4, 1), vec![0.0, 1.0, 2.0, 3.0]).unwrap();
        let y = Array1::from(vec![0, 1, 2, 0]);
        let m = AdaBoostModel::fit(&x, &y, 1, 1).unwrap();
        // Any stump misclassifies at least 2 of 4 points (err = 1/2 < 2/3):
        // alpha = ln(1) + ln(2).
        assert_eq!(m.trees.len(), 1);
        assert!((m.alphas[0] - 2f64.ln()).abs() < 1e-9, "{:?}", m.alphas);
    }

    #[cfg(feature = "fit")]
    #[test]
    fn boosting_beats_a_single_stump_on_an_interval() {
        // Class 1 in the middle of a line, 0 on both sides: one stump cannot fit it,
        // boosted stumps can.
        let n = 60;
        let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let ys: Vec<usize> = xs
            .iter()
            .map(|&v| usize::from((20.0..40.0).contains(&v)))
            .collect();
        let x = Array2::from_shape_vec((n, 1), xs.clone()).unwrap();
        let y = Array1::from(ys.clone());
        let acc = |m: &AdaBoostModel| {
            xs.iter()
                .zip(&ys)
                .filter(|(v, c)| crate::argmax(&m.proba(&[**v])) == **c)
                .count() as f64
                / n as f64
        };
        let single = AdaBoostModel::fit(&x, &y, 1, 1).unwrap();
        let boosted = AdaBoostModel::fit(&x, &y, 30, 1).unwrap();
        assert!(acc(&single) < 0.9, "single stump {}", acc(&single));
        assert_eq!(acc(&boosted), 1.0);
    }
}
