//! Decision tree: CART with the Gini criterion, grown here and tested against `linfa-trees`.
//!
//! The tree is grown by hand because `linfa-trees` 0.8.1 does not suit this crate: it sums
//! class frequencies in `HashMap` order (so a seeded fit is not repeatable), it panics on
//! AdaBoost's sample weights, and its leaves keep only the modal class. The grower here makes
//! the exhaustive best split over every feature (sorted sweep, midpoint thresholds, `x < t`
//! goes left as in linfa), with the weighted Gini computed in a fixed class order, the first
//! feature winning exact ties, optional sample weights, depth and minimum-leaf-weight limits
//! and a minimum impurity decrease. Its tests check it against `linfa-trees` on tie-free data
//! (at least 95 % identical predictions: linfa weights each side's Gini by the other side's
//! share, so the two are not expected to match exactly).
//!
//! A fitted tree is a [`CompactTree`]: flat arrays in depth-first order, whose leaves hold the
//! weighted class totals of their training rows — honest probabilities (leaf frequencies)
//! that the random forest averages and AdaBoost uses for its votes. Single-tree
//! hyperparameters: depth at most [`TREE_MAX_DEPTH`], at least [`TREE_MIN_LEAF`] samples per
//! leaf. A pure leaf gives a one-hot probability, which is the nature of a single tree.

use crate::params::{ParamError, Params, invalid};
use hpl_core::SYMBOL_COUNT;

/// Maximum depth of the single decision tree.
pub const TREE_MAX_DEPTH: usize = 12;
/// Minimum (weighted) number of samples in a leaf of the single decision tree.
pub const TREE_MIN_LEAF: f32 = 2.0;

/// The feature index that marks a leaf.
const LEAF: u16 = u16::MAX;

/// A fitted binary tree as flat arrays, nodes in depth-first order: node 0 is the root and a
/// split's left child is the node right after it.
#[derive(Debug, Clone, PartialEq)]
pub struct CompactTree {
    /// Feature index of each split; [`LEAF`] for a leaf.
    feature: Vec<u16>,
    /// Split threshold (`x < t` goes left); 0 for a leaf.
    threshold: Vec<f64>,
    /// A split's right child; a leaf's index into `leaves`.
    link: Vec<u32>,
    /// Weighted training-class totals at each leaf.
    leaves: Vec<[f32; SYMBOL_COUNT]>,
}

impl CompactTree {
    /// Index of the leaf that `x` falls into.
    pub fn leaf_of(&self, x: &[f64]) -> usize {
        let mut i = 0usize;
        loop {
            let f = self.feature[i];
            if f == LEAF {
                return self.link[i] as usize;
            }
            i = if x[f as usize] < self.threshold[i] {
                i + 1
            } else {
                self.link[i] as usize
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

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }
}

/// Writes trees under `prefix`: `nodes` (nodes per tree), `feature` (per node, 65535 for a
/// leaf), `threshold` and `right` (per split), `leaves` (per leaf, the class totals). A split's
/// left child and a leaf's index follow from the depth-first order, so they are not stored.
pub(crate) fn put_trees(p: &mut Params, prefix: &str, trees: &[CompactTree]) {
    let mut nodes = Vec::with_capacity(trees.len());
    let (mut feature, mut threshold, mut right, mut leaves) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for t in trees {
        nodes.push(t.node_count() as u32);
        feature.extend_from_slice(&t.feature);
        for (i, &f) in t.feature.iter().enumerate() {
            if f != LEAF {
                threshold.push(t.threshold[i]);
                right.push(t.link[i]);
            }
        }
        leaves.extend(t.leaves.iter().flatten());
    }
    let (n_nodes, n_splits) = (feature.len(), threshold.len());
    let n_leaves = leaves.len() / SYMBOL_COUNT;
    p.put_u32(format!("{prefix}nodes"), vec![trees.len()], nodes);
    p.put_u16(format!("{prefix}feature"), vec![n_nodes], feature);
    p.put_f64(format!("{prefix}threshold"), vec![n_splits], threshold);
    p.put_u32(format!("{prefix}right"), vec![n_splits], right);
    p.put_f32(
        format!("{prefix}leaves"),
        vec![n_leaves, SYMBOL_COUNT],
        leaves,
    );
}

/// Reads the trees [`put_trees`] wrote, checking that each is a binary tree in depth-first
/// order (so that [`CompactTree::leaf_of`] ends on a leaf) splitting on features below
/// `n_features`.
pub(crate) fn take_trees(
    p: &mut Params,
    prefix: &str,
    n_features: usize,
) -> Result<Vec<CompactTree>, ParamError> {
    let name = |n: &str| format!("{prefix}{n}");
    let (_, nodes) = p.take_u32(&name("nodes"), &[None])?;
    let (_, feature) = p.take_u16(&name("feature"), &[None])?;
    let (_, threshold) = p.take_f64(&name("threshold"), &[None])?;
    let (_, right) = p.take_u32(&name("right"), &[Some(threshold.len())])?;
    let (_, leaves) = p.take_f32(&name("leaves"), &[None, Some(SYMBOL_COUNT)])?;
    let total: usize = nodes.iter().map(|&n| n as usize).sum();
    if total != feature.len() {
        return Err(invalid(
            &name("feature"),
            format!("{} nodes, but the trees have {total}", feature.len()),
        ));
    }
    let splits = feature.iter().filter(|&&f| f != LEAF).count();
    if splits != threshold.len() || feature.len() - splits != leaves.len() / SYMBOL_COUNT {
        return Err(invalid(
            &name("feature"),
            "the numbers of splits and leaves do not match the thresholds and leaf totals",
        ));
    }
    let (mut at_node, mut at_split, mut at_leaf) = (0, 0, 0);
    let mut trees = Vec::with_capacity(nodes.len());
    for (k, &n) in nodes.iter().enumerate() {
        let n = n as usize;
        let feature = feature[at_node..at_node + n].to_vec();
        let mut tree = CompactTree {
            threshold: Vec::with_capacity(n),
            link: Vec::with_capacity(n),
            leaves: Vec::new(),
            feature,
        };
        for &f in &tree.feature {
            if f == LEAF {
                tree.threshold.push(0.0);
                tree.link.push(tree.leaves.len() as u32);
                let row = &leaves[at_leaf * SYMBOL_COUNT..(at_leaf + 1) * SYMBOL_COUNT];
                tree.leaves
                    .push(row.try_into().expect("a row of SYMBOL_COUNT"));
                at_leaf += 1;
            } else if (f as usize) >= n_features {
                return Err(invalid(
                    &name("feature"),
                    format!("tree {k} splits on feature {f} of {n_features}"),
                ));
            } else {
                tree.threshold.push(threshold[at_split]);
                tree.link.push(right[at_split]);
                at_split += 1;
            }
        }
        check_depth_first(&tree)
            .map_err(|reason| invalid(&name("right"), format!("tree {k}: {reason}")))?;
        trees.push(tree);
        at_node += n;
    }
    Ok(trees)
}

/// Checks that the nodes form one binary tree in depth-first order: every split's left
/// subtree is the nodes right after it, its right child the node after that subtree, and the
/// root's subtree is every node.
fn check_depth_first(tree: &CompactTree) -> Result<(), String> {
    let n = tree.node_count();
    if n == 0 {
        return Err("no nodes".into());
    }
    // `end[i]`: one past the last node of the subtree at `i`; children lie after their parent,
    // so a backward pass sees them first.
    let mut end = vec![0usize; n];
    for i in (0..n).rev() {
        if tree.feature[i] == LEAF {
            end[i] = i + 1;
            continue;
        }
        let right = tree.link[i] as usize;
        if i + 1 >= n || right != end[i + 1] || right >= n {
            return Err(format!(
                "node {i}'s right child {right} does not follow its left subtree"
            ));
        }
        end[i] = end[right];
    }
    if end[0] != n {
        return Err(format!("the root's subtree ends at node {} of {n}", end[0]));
    }
    Ok(())
}

/// The single decision tree classifier.
#[derive(Debug, Clone)]
pub struct TreeModel {
    /// The fitted tree.
    pub tree: CompactTree,
}

impl TreeModel {
    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        self.tree.proba(x)
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        put_trees(
            p,
            &format!("{prefix}tree."),
            std::slice::from_ref(&self.tree),
        );
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let name = format!("{prefix}tree.");
        let mut trees = take_trees(p, &name, d)?;
        if trees.len() != 1 {
            return Err(invalid(
                &format!("{name}nodes"),
                format!("{} trees, expected one", trees.len()),
            ));
        }
        Ok(TreeModel {
            tree: trees.remove(0),
        })
    }
}

#[cfg(feature = "fit")]
pub(crate) use training::{GrowParams, grow};

#[cfg(feature = "fit")]
mod training {
    use super::{CompactTree, LEAF, TREE_MAX_DEPTH, TREE_MIN_LEAF, TreeModel};
    use crate::ClassifyError;
    use hpl_core::SYMBOL_COUNT;
    use ndarray::{Array1, Array2};

    /// Growth limits.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct GrowParams {
        pub max_depth: usize,
        pub min_leaf: f32,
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
        let widest = feature_map.map_or(x.ncols(), |m| m.iter().max().map_or(0, |&f| f + 1));
        if widest >= LEAF as usize {
            return Err(ClassifyError::Backend(format!(
                "tree: {widest} features, at most {} are supported",
                LEAF - 1
            )));
        }
        let w: Vec<f64> = (0..x.nrows())
            .map(|i| weights.map_or(1.0, |w| w[i] as f64))
            .collect();
        if w.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(ClassifyError::Backend("tree: invalid sample weight".into()));
        }
        let mut tree = CompactTree {
            feature: Vec::new(),
            threshold: Vec::new(),
            link: Vec::new(),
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
            for f in tree.feature.iter_mut().filter(|f| **f != LEAF) {
                *f = map[*f as usize] as u16;
            }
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
        fn best_split(
            &self,
            idx: &[usize],
            totals: &[f64; SYMBOL_COUNT],
        ) -> Option<(usize, f64, f64)> {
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

        /// Grows the subtree of the rows `idx` at the end of `tree` and returns its root.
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
                    tree.feature.push(f as u16);
                    tree.threshold.push(t);
                    tree.link.push(0);
                    let (l, r): (Vec<usize>, Vec<usize>) =
                        idx.into_iter().partition(|&i| self.x[(i, f)] < t);
                    self.node(tree, l, depth + 1);
                    let right = self.node(tree, r, depth + 1);
                    tree.link[id] = right;
                }
                None => {
                    tree.feature.push(LEAF);
                    tree.threshold.push(0.0);
                    tree.link.push(tree.leaves.len() as u32);
                    tree.leaves.push(totals.map(|v| v as f32));
                }
            }
            id as u32
        }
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tree by hand: the root splits feature 1 at 0.5; its left child is a leaf of class 0,
    /// its right child splits feature 0 at 2 into leaves of classes 1 and 2.
    fn hand_tree() -> CompactTree {
        let mut leaves = vec![[0.0; SYMBOL_COUNT]; 3];
        leaves[0][0] = 4.0;
        leaves[1][1] = 3.0;
        leaves[1][2] = 1.0;
        leaves[2][2] = 2.0;
        CompactTree {
            feature: vec![1, LEAF, 0, LEAF, LEAF],
            threshold: vec![0.5, 0.0, 2.0, 0.0, 0.0],
            link: vec![2, 0, 4, 1, 2],
            leaves,
        }
    }

    #[test]
    fn a_tree_by_hand_is_walked_and_stored() {
        let t = hand_tree();
        assert_eq!(t.leaf_of(&[9.0, 0.0]), 0);
        assert_eq!(t.leaf_of(&[1.0, 0.7]), 1);
        assert_eq!(t.leaf_of(&[2.0, 0.7]), 2);
        assert_eq!(t.proba(&[1.0, 0.7])[1], 0.75);
        let mut p = Params::new();
        put_trees(&mut p, "t.", &[t.clone(), t.clone()]);
        assert_eq!(p.take_u32("t.nodes", &[None]).unwrap().1, vec![5, 5]);
        let mut p = Params::new();
        put_trees(&mut p, "t.", &[t.clone(), t.clone()]);
        assert_eq!(take_trees(&mut p, "t.", 2).unwrap(), vec![t.clone(), t]);
        assert!(p.is_empty());
    }

    #[test]
    fn stored_trees_that_are_not_trees_are_refused() {
        let stored = |t: &CompactTree| {
            let mut p = Params::new();
            put_trees(&mut p, "", std::slice::from_ref(t));
            p
        };
        // Fine, then too few features for it.
        assert!(take_trees(&mut stored(&hand_tree()), "", 2).is_ok());
        let err = take_trees(&mut stored(&hand_tree()), "", 1).unwrap_err();
        assert!(err.to_string().contains("feature 1 of 1"), "{err}");
        // A right child pointing back at the root would loop for ever.
        let mut looped = hand_tree();
        looped.link[2] = 0;
        let err = take_trees(&mut stored(&looped), "", 2).unwrap_err();
        assert!(err.to_string().contains("does not follow"), "{err}");
        // A split as the last node has no children.
        let mut cut = hand_tree();
        cut.feature[4] = 0;
        cut.leaves.pop();
        let err = take_trees(&mut stored(&cut), "", 2).unwrap_err();
        assert!(err.to_string().contains("node 4's right child"), "{err}");
        // Leaf totals missing for a leaf.
        let mut p = stored(&hand_tree());
        let (_, mut leaves) = p.take_f32("leaves", &[None, Some(SYMBOL_COUNT)]).unwrap();
        leaves.truncate(2 * SYMBOL_COUNT);
        p.put_f32("leaves", vec![2, SYMBOL_COUNT], leaves);
        let err = take_trees(&mut p, "", 2).unwrap_err();
        assert!(err.to_string().contains("do not match"), "{err}");
        // Node counts that do not add up.
        let mut p = stored(&hand_tree());
        let mut nodes = p.take_u32("nodes", &[None]).unwrap().1;
        nodes[0] = 4;
        p.put_u32("nodes", vec![1], nodes);
        let err = take_trees(&mut p, "", 2).unwrap_err();
        assert!(
            err.to_string().contains("5 nodes, but the trees have 4"),
            "{err}"
        );
    }

    #[cfg(feature = "fit")]
    mod against_linfa {
        use super::super::*;
        use linfa::prelude::*;
        use linfa_trees::DecisionTree;
        use ndarray::{Array1, Array2};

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
            let qx = Array2::from_shape_fn((500, 4), |_| rng.random_range(0.0..1.0));
            let lp = reference.predict(&qx);
            let agree = qx
                .outer_iter()
                .zip(lp.iter())
                .filter(|(r, p)| ours.predict(&r.to_vec()) == **p)
                .count();
            // Not identical: linfa weights each side's Gini by the *other* side's share
            // (`w_right * gini_left + w_left * gini_right`), and scores in f32; ours is CART.
            assert!(agree >= 475, "agreement {agree}/500");
        }

        #[test]
        fn compact_tree_matches_linfa_predictions_and_has_leaf_frequencies() {
            // x0 separates class 0 from {1,2}; x1 separates 1 from 2.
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
            // Grown trees are stored and read back whole.
            let mut p = Params::new();
            put_trees(&mut p, "", &[t.clone(), stump.clone()]);
            assert_eq!(take_trees(&mut p, "", 2).unwrap(), vec![t, stump]);
        }
    }
}
