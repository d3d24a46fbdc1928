//! Decision tree: CART with the Gini criterion, written here and tested against `linfa-trees`.
//!
//! `linfa-trees` 0.8.1 was the first choice, but it proved unusable for this crate: (1) it is
//! not deterministic — it sums class frequencies in `HashMap` iteration order (randomly seeded
//! per map), so equal-in-exact-arithmetic split scores are ranked differently from fit to fit,
//! and a seeded forest gave different probabilities on two fits; (2) with AdaBoost's sample
//! weights it panics (`assertion failed: n_samples > 0.0` in its Gini); (3) its leaves keep only
//! the modal class, not frequencies, and its serialised nodes repeat a feature-name string.
//! So the tree is grown here: exhaustive best split over every feature (sorted sweep,
//! midpoint thresholds, `x < t` goes left as in linfa), weighted Gini computed in fixed class
//! order, the first feature winning exact ties, optional sample weights, depth and
//! minimum-leaf-weight limits, and a minimum impurity decrease. The unit tests check it
//! against `linfa-trees` on tie-free data (≥ 95% identical predictions; linfa's score weights each
//! side's Gini by the other side's share, so they are not expected to match exactly).
//!
//! The fitted tree is a [`CompactTree`] (struct-of-arrays, small JSON) whose leaves hold the
//! weighted class totals of their training rows: honest probabilities (leaf frequencies) that
//! the random forest averages and AdaBoost uses for its votes. Single-tree hyperparameters:
//! max depth [`TREE_MAX_DEPTH`], at least [`TREE_MIN_LEAF`] samples per leaf. A pure leaf
//! still gives a one-hot probability, which is the nature of a single tree.

use crate::ClassifyError;
use hpl_core::SYMBOL_COUNT;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// Maximum depth of the single decision tree.
pub const TREE_MAX_DEPTH: usize = 12;
/// Minimum (weighted) number of samples in a leaf of the single decision tree.
pub const TREE_MIN_LEAF: f32 = 2.0;

/// Growth limits.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GrowParams {
    pub max_depth: usize,
    pub min_leaf: f32,
}

/// A fitted binary tree as flat arrays. Node 0 is the root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactTree {
    /// Feature index for split nodes; `-1` marks a leaf.
    pub feature: Vec<i32>,
    /// Split threshold (`x < t` goes left); unused for leaves.
    pub threshold: Vec<f64>,
    /// Left child for split nodes; for leaves, the index into [`CompactTree::leaves`].
    pub left: Vec<u32>,
    /// Right child for split nodes; unused (0) for leaves.
    pub right: Vec<u32>,
    /// Weighted training-class totals at each leaf.
    pub leaves: Vec<[f32; SYMBOL_COUNT]>,
}

impl CompactTree {
    /// Index of the leaf that `x` falls into.
    pub fn leaf_of(&self, x: &[f64]) -> usize {
        let mut i = 0usize;
        loop {
            let f = self.feature[i];
            if f < 0 {
                return self.left[i] as usize;
            }
            i = if x[f as usize] < self.threshold[i] {
                self.left[i] as usize
            } else {
                self.right[i] as usize
            };
        }
    }

    /// Class distribution (leaf frequencies, summing to 1) for `x`.
    pub fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let leaf = &self.leaves[self.leaf_of(x)];
        let total: f64 = leaf.iter().map(|&v| v as f64).sum();
        let mut p = [0.0; SYMBOL_COUNT];
        if total > 0.0 {
            for (o, &v) in p.iter_mut().zip(leaf) {
                *o = v as f64 / total;
            }
        }
        p
    }

    /// Majority class of the leaf `x` falls into (lowest index on ties).
    pub fn predict(&self, x: &[f64]) -> usize {
        crate::argmax(&self.proba(x))
    }

    /// Number of nodes (splits and leaves).
    pub fn node_count(&self) -> usize {
        self.feature.len()
    }

    fn remap_features(&mut self, map: &[usize]) {
        for f in self.feature.iter_mut().filter(|f| **f >= 0) {
            *f = map[*f as usize] as i32;
        }
    }
}

/// Grows a CART tree (Gini) on `x` (already column-subset if `feature_map` is given), with
/// optional sample weights, and returns it with leaf totals and global feature indices.
pub(crate) fn grow(
    x: &Array2<f64>,
    y: &Array1<usize>,
    weights: Option<&Array1<f32>>,
    params: GrowParams,
    feature_map: Option<&[usize]>,
) -> Result<CompactTree, ClassifyError> {
    let w: Vec<f64> = (0..x.nrows())
        .map(|i| weights.map_or(1.0, |w| w[i] as f64))
        .collect();
    if w.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err(ClassifyError::Backend("tree: invalid sample weight".into()));
    }
    let mut tree = CompactTree {
        feature: Vec::new(),
        threshold: Vec::new(),
        left: Vec::new(),
        right: Vec::new(),
        leaves: Vec::new(),
    };
    let idx: Vec<usize> = (0..x.nrows()).filter(|&i| w[i] > 0.0).collect();
    let g = Grower {
        x,
        y,
        w: &w,
        params,
    };
    g.node(&mut tree, idx, 0);
    if let Some(map) = feature_map {
        tree.remap_features(map);
    }
    Ok(tree)
}

fn gini(t: &[f64; SYMBOL_COUNT], total: f64) -> f64 {
    if total <= 0.0 {
        return 0.0;
    }
    1.0 - t.iter().map(|v| (v / total) * (v / total)).sum::<f64>()
}

struct Grower<'a> {
    x: &'a Array2<f64>,
    y: &'a Array1<usize>,
    w: &'a [f64],
    params: GrowParams,
}

impl Grower<'_> {
    fn totals(&self, idx: &[usize]) -> [f64; SYMBOL_COUNT] {
        let mut t = [0.0; SYMBOL_COUNT];
        idx.iter().for_each(|&i| t[self.y[i]] += self.w[i]);
        t
    }

    /// Best `(feature, threshold, weighted child impurity)`; first feature wins exact ties.
    fn best_split(&self, idx: &[usize], totals: &[f64; SYMBOL_COUNT]) -> Option<(usize, f64, f64)> {
        let total: f64 = totals.iter().sum();
        let min_leaf = self.params.min_leaf as f64;
        let mut best: Option<(usize, f64, f64)> = None;
        let mut order = idx.to_vec();
        for f in 0..self.x.ncols() {
            order.sort_by(|&a, &b| self.x[(a, f)].total_cmp(&self.x[(b, f)]).then(a.cmp(&b)));
            let mut left = [0.0; SYMBOL_COUNT];
            let mut wl = 0.0;
            for k in 0..order.len() - 1 {
                let i = order[k];
                left[self.y[i]] += self.w[i];
                wl += self.w[i];
                let (a, b) = (self.x[(i, f)], self.x[(order[k + 1], f)]);
                let wr = total - wl;
                if a == b || wl < min_leaf || wr < min_leaf {
                    continue;
                }
                let mut right = *totals;
                right
                    .iter_mut()
                    .zip(&left)
                    .for_each(|(r, l)| *r = (*r - l).max(0.0));
                let score = wl * gini(&left, wl) + wr * gini(&right, wr);
                if best.is_none_or(|(_, _, s)| score < s - 1e-12 * total) {
                    let mut t = 0.5 * (a + b);
                    if t <= a {
                        t = b;
                    }
                    best = Some((f, t, score));
                }
            }
        }
        best
    }

    fn node(&self, tree: &mut CompactTree, idx: Vec<usize>, depth: usize) -> u32 {
        let id = tree.feature.len();
        let totals = self.totals(&idx);
        let total: f64 = totals.iter().sum();
        let impure = totals.iter().filter(|&&v| v > 0.0).count() > 1;
        let split = if impure
            && depth < self.params.max_depth
            && total >= 2.0 * self.params.min_leaf as f64
            && idx.len() >= 2
        {
            self.best_split(&idx, &totals)
                .filter(|&(_, _, s)| gini(&totals, total) * total - s > 1e-9 * total)
        } else {
            None
        };
        match split {
            Some((f, t, _)) => {
                tree.feature.push(f as i32);
                tree.threshold.push(t);
                tree.left.push(0);
                tree.right.push(0);
                let (l, r): (Vec<usize>, Vec<usize>) =
                    idx.into_iter().partition(|&i| self.x[(i, f)] < t);
                let li = self.node(tree, l, depth + 1);
                let ri = self.node(tree, r, depth + 1);
                tree.left[id] = li;
                tree.right[id] = ri;
            }
            None => {
                tree.feature.push(-1);
                tree.threshold.push(0.0);
                tree.left.push(tree.leaves.len() as u32);
                tree.right.push(0);
                tree.leaves.push(totals.map(|v| v as f32));
            }
        }
        id as u32
    }
}

/// The single decision tree classifier.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TreeModel {
    /// The fitted tree.
    pub tree: CompactTree,
}

impl TreeModel {
    pub(crate) fn fit(x: &Array2<f64>, y: &Array1<usize>) -> Result<Self, ClassifyError> {
        let params = GrowParams {
            max_depth: TREE_MAX_DEPTH,
            min_leaf: TREE_MIN_LEAF,
        };
        Ok(TreeModel {
            tree: grow(x, y, None, params, None)?,
        })
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        self.tree.proba(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use linfa::prelude::*;
    use linfa_trees::DecisionTree;

    #[test]
    fn agrees_with_linfa_trees_on_tie_free_data() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let n = 300;
        let x = Array2::from_shape_fn((n, 4), |_| rng.random_range(0.0..1.0));
        let y = Array1::from_iter(x.outer_iter().map(|r| {
            usize::from(r[0] + 0.5 * r[1] > 0.7) + usize::from(r[2] > 0.6 && r[3] < 0.5) * 2
        }));
        let ours = grow(
            &x,
            &y,
            None,
            GrowParams {
                max_depth: 4,
                min_leaf: 1.0,
            },
            None,
        )
        .unwrap();
        let reference = DecisionTree::params()
            .max_depth(Some(4))
            .min_weight_leaf(1.0)
            .min_weight_split(2.0)
            .fit(&Dataset::new(x.clone(), y.clone()))
            .unwrap();
        let (qx, _) = (
            Array2::from_shape_fn((500, 4), |_| rng.random_range(0.0..1.0)),
            (),
        );
        let lp = reference.predict(&qx);
        let agree = qx
            .outer_iter()
            .zip(lp.iter())
            .filter(|(r, p)| ours.predict(&r.to_vec()) == **p)
            .count();
        // Not identical: linfa weights each side's Gini by the *other* side's share
        // (`w_right * gini_left + w_left * gini_right`), and scores in f32; ours is standard CART.
        assert!(agree >= 475, "agreement {agree}/500");
    }

    #[test]
    fn compact_tree_matches_linfa_predictions_and_has_leaf_frequencies() {
        // x0 separates class 0 from {1,2}; x1 separates 1 from 2 with one noisy point.
        let rows: Vec<[f64; 2]> = vec![
            [0.0, 0.0],
            [0.1, 1.0],
            [0.2, 0.5],
            [1.0, 0.0],
            [1.1, 0.1],
            [1.2, 0.2],
            [1.0, 1.0],
            [1.1, 1.1],
            [1.2, 1.2],
        ];
        let y = Array1::from(vec![0, 0, 0, 1, 1, 1, 2, 2, 2]);
        let x = Array2::from_shape_fn((rows.len(), 2), |(i, j)| rows[i][j]);
        let params = GrowParams {
            max_depth: 5,
            min_leaf: 1.0,
        };
        let t = grow(&x, &y, None, params, None).unwrap();
        let linfa_tree = DecisionTree::params()
            .max_depth(Some(5))
            .min_weight_leaf(1.0)
            .min_weight_split(2.0)
            .fit(&Dataset::new(x.clone(), y.clone()))
            .unwrap();
        let lp = linfa_tree.predict(&x);
        for (i, row) in x.outer_iter().enumerate() {
            assert_eq!(t.predict(&row.to_vec()), lp[i]);
            assert_eq!(t.predict(&row.to_vec()), y[i]);
        }
        // Depth-1 tree: the leaf holding {1,2} has frequencies 1/2, 1/2.
        let stump = grow(
            &x,
            &y,
            None,
            GrowParams {
                max_depth: 1,
                min_leaf: 1.0,
            },
            None,
        )
        .unwrap();
        let p = stump.proba(&[1.1, 0.5]);
        assert!(
            (p[1] - 0.5).abs() < 1e-6 && (p[2] - 0.5).abs() < 1e-6,
            "{p:?}"
        );
        assert_eq!(stump.proba(&[0.0, 0.0])[0], 1.0);
    }
}
