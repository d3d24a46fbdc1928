//! Random forest: bagged trees ([`crate::tree`]) with a random feature subset per tree.
//!
//! Each of [`FOREST_TREES`] trees sees a bootstrap sample (drawn with replacement, given to
//! the grower as integer sample weights) and a random subset of `max(ceil(sqrt(d)), ceil(d/3))`
//! features, chosen per tree as `linfa-ensemble` does. Trees are grown to depth
//! [`FOREST_MAX_DEPTH`] with at least [`FOREST_MIN_LEAF`] samples per leaf, which keeps a
//! 100-tree model on ~5000 samples small. The probability is the mean of the trees' leaf class
//! frequencies (as in scikit-learn). Trees are grown in parallel with rayon; each tree has its
//! own seed derived from the model seed, so the result does not depend on the thread count.
//!
//! The bagging is written here rather than taken from `linfa-ensemble`, whose fitted ensemble
//! only votes classes (no probabilities) and cannot be stored.

use crate::params::{ParamError, Params};
use crate::tree::{CompactTree, put_trees, take_trees};
use hpl_core::SYMBOL_COUNT;

/// Number of trees.
pub const FOREST_TREES: usize = 100;
/// Maximum depth of each tree.
pub const FOREST_MAX_DEPTH: usize = 14;
/// Minimum (weighted) samples per leaf.
pub const FOREST_MIN_LEAF: f32 = 2.0;

/// A fitted random forest.
#[derive(Debug, Clone)]
pub struct ForestModel {
    /// The trees (feature indices refer to the full feature vector).
    pub trees: Vec<CompactTree>,
}

/// Features each tree sees for `d` features in total.
pub fn features_per_tree(d: usize) -> usize {
    let sqrt = (d as f64).sqrt().ceil() as usize;
    sqrt.max(d.div_ceil(3)).clamp(1, d.max(1))
}

impl ForestModel {
    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let mut p = [0.0; SYMBOL_COUNT];
        for t in &self.trees {
            for (o, v) in p.iter_mut().zip(t.proba(x)) {
                *o += v;
            }
        }
        let k = self.trees.len().max(1) as f64;
        p.iter_mut().for_each(|v| *v /= k);
        p
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        put_trees(p, &format!("{prefix}trees."), &self.trees);
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        Ok(ForestModel {
            trees: take_trees(p, &format!("{prefix}trees."), d)?,
        })
    }
}

#[cfg(feature = "fit")]
mod training {
    use super::{FOREST_MAX_DEPTH, FOREST_MIN_LEAF, ForestModel, features_per_tree};
    use crate::ClassifyError;
    use crate::tree::{GrowParams, grow};
    use ndarray::{Array1, Array2, Axis};
    use rand::{RngExt, SeedableRng, seq::SliceRandom};
    use rand_chacha::ChaCha8Rng;
    use rayon::prelude::*;

    impl ForestModel {
        pub(crate) fn fit(
            x: &Array2<f64>,
            y: &Array1<usize>,
            seed: u64,
            n_trees: usize,
        ) -> Result<Self, ClassifyError> {
            let (n, d) = x.dim();
            let m = features_per_tree(d);
            let params = GrowParams {
                max_depth: FOREST_MAX_DEPTH,
                min_leaf: FOREST_MIN_LEAF,
            };
            let trees = (0..n_trees)
                .into_par_iter()
                .map(|t| {
                    let mut rng = ChaCha8Rng::seed_from_u64(
                        seed ^ (t as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                    );
                    let mut counts = vec![0u32; n];
                    for _ in 0..n {
                        counts[rng.random_range(0..n)] += 1;
                    }
                    let rows: Vec<usize> = (0..n).filter(|&i| counts[i] > 0).collect();
                    let mut cols: Vec<usize> = (0..d).collect();
                    cols.shuffle(&mut rng);
                    cols.truncate(m);
                    cols.sort_unstable();
                    let xs = x.select(Axis(0), &rows).select(Axis(1), &cols);
                    let ys = Array1::from_iter(rows.iter().map(|&i| y[i]));
                    let w = Array1::from_iter(rows.iter().map(|&i| counts[i] as f32));
                    grow(&xs, &ys, Some(&w), params, Some(&cols))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(ForestModel { trees })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feature_subset_sizes() {
        assert_eq!(features_per_tree(130), 44);
        assert_eq!(features_per_tree(4), 2);
        assert_eq!(features_per_tree(1), 1);
    }
}
