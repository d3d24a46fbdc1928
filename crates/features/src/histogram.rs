//! Pixel-density histograms and their Hellinger distances to per-class centroids.
//!
//! The study compares a glyph's x and y ink-density profiles with each class's mean profile.
//! Here the profiles are taken on the redrawn (thickness-normalised) glyph over the whole
//! aspect-preserving canvas, so the histograms also carry the glyph's aspect ratio, and are
//! rebinned to [`BINS`] = 16 bins (4 canvas pixels each: fine enough to see where a head sits,
//! coarse enough to be stable against wobble). Each histogram sums to 1.
//!
//! Distances use the Hellinger distance `H(p, q) = sqrt(1 − Σ sqrt(p_i q_i))`, which lies in
//! `[0, 1]`, is 0 for identical histograms, symmetric, and 1 for disjoint support. Centroids are
//! the arithmetic mean of the training histograms of each class (a mean of distributions is a
//! distribution). A class without training samples has no centroid and every distance to it is
//! 1.0 (the largest possible), as the contract asks. The histograms themselves also go into the
//! feature vector: unlike the distances, they carry direction directly (the head of ↑ puts mass
//! at the top of the y profile, that of ↓ at the bottom).

use crate::normalise::{Bitmap, CANVAS};
use hpl_core::{SYMBOL_COUNT, Symbol};
use serde::{Deserialize, Serialize};

/// Bins in each density histogram.
pub const BINS: usize = 16;

/// The x (per column) and y (per row) ink-density profiles of a glyph; each sums to 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DensityHistograms {
    /// Ink mass per column band, left to right.
    pub x: Vec<f64>,
    /// Ink mass per row band, top to bottom.
    pub y: Vec<f64>,
}

impl DensityHistograms {
    /// Profiles of a canvas-sized bitmap.
    pub(crate) fn of(glyph: &Bitmap) -> DensityHistograms {
        let mut x = vec![0.0; BINS];
        let mut y = vec![0.0; BINS];
        for (px, py) in glyph.pixels() {
            x[(px * BINS / glyph.w.max(1)).min(BINS - 1)] += 1.0;
            y[(py * BINS / glyph.h.max(1)).min(BINS - 1)] += 1.0;
        }
        debug_assert_eq!(glyph.w, CANVAS);
        DensityHistograms {
            x: normalised(&x),
            y: normalised(&y),
        }
    }
}

/// Clamps to non-negative finite values and rescales to sum 1 (uniform when nothing is left).
pub fn normalised(h: &[f64]) -> Vec<f64> {
    let clean: Vec<f64> = h
        .iter()
        .map(|&v| if v.is_finite() && v > 0.0 { v } else { 0.0 })
        .collect();
    let s: f64 = clean.iter().sum();
    if !s.is_finite() || s <= 0.0 {
        let n = h.len().max(1);
        return vec![1.0 / n as f64; h.len()];
    }
    clean.iter().map(|v| v / s).collect()
}

/// Mass-preserving rebinning of a histogram to `n` bins (linear overlap of bin intervals).
pub fn rebin(h: &[f64], n: usize) -> Vec<f64> {
    if h.len() == n || h.is_empty() {
        return if h.is_empty() {
            vec![1.0 / n.max(1) as f64; n]
        } else {
            h.to_vec()
        };
    }
    let m = h.len();
    let mut out = vec![0.0; n];
    for (i, &v) in h.iter().enumerate() {
        // Source bin i covers [i/m, (i+1)/m); spread its mass over the target bins it overlaps.
        let (a, b) = (i as f64 / m as f64, (i + 1) as f64 / m as f64);
        let first = ((a * n as f64).floor() as usize).min(n - 1);
        let last = (((b * n as f64).ceil() as usize).max(first + 1)).min(n);
        for (j, o) in out.iter_mut().enumerate().take(last).skip(first) {
            let (c, d) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
            let overlap = (b.min(d) - a.max(c)).max(0.0);
            *o += v * overlap / (b - a);
        }
    }
    out
}

/// Hellinger distance between two histograms (each normalised first; rebinned to the first's
/// length when the lengths differ). In `[0, 1]`.
pub fn hellinger_distance(p: &[f64], q: &[f64]) -> f64 {
    if p.is_empty() && q.is_empty() {
        return 0.0;
    }
    let n = if p.is_empty() { q.len() } else { p.len() };
    let p = normalised(&rebin(p, n));
    let q = normalised(&rebin(q, n));
    let bc: f64 = p.iter().zip(&q).map(|(a, b)| (a * b).sqrt()).sum();
    let d = (1.0 - bc.min(1.0)).max(0.0).sqrt();
    if d.is_finite() { d.min(1.0) } else { 1.0 }
}

/// Per-class centroid histograms computed on the training set, stored inside the model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassCentroids {
    /// Centroid of each class in [`Symbol::ALL`] order; `None` for a class without samples.
    pub classes: Vec<Option<DensityHistograms>>,
}

impl ClassCentroids {
    /// Mean histograms per class. Classes without samples get no centroid.
    pub fn fit<'a>(
        samples: impl IntoIterator<Item = (&'a DensityHistograms, Symbol)>,
    ) -> ClassCentroids {
        let mut sums = vec![(vec![0.0; BINS], vec![0.0; BINS], 0usize); SYMBOL_COUNT];
        for (h, s) in samples {
            let (sx, sy, n) = &mut sums[s.index()];
            for (acc, v) in sx.iter_mut().zip(normalised(&rebin(&h.x, BINS))) {
                *acc += v;
            }
            for (acc, v) in sy.iter_mut().zip(normalised(&rebin(&h.y, BINS))) {
                *acc += v;
            }
            *n += 1;
        }
        ClassCentroids {
            classes: sums
                .into_iter()
                .map(|(x, y, n)| {
                    (n > 0).then(|| DensityHistograms {
                        x: normalised(&x),
                        y: normalised(&y),
                    })
                })
                .collect(),
        }
    }

    /// `2 * SYMBOL_COUNT` distances: x-profile distance to each class centroid in
    /// [`Symbol::ALL`] order, then the y-profile distances. A missing class gives 1.0.
    pub fn hellinger(&self, h: &DensityHistograms) -> Vec<f64> {
        let get = |i: usize| self.classes.get(i).and_then(|c| c.as_ref());
        let xs = (0..SYMBOL_COUNT).map(|i| get(i).map_or(1.0, |c| hellinger_distance(&h.x, &c.x)));
        let ys = (0..SYMBOL_COUNT).map(|i| get(i).map_or(1.0, |c| hellinger_distance(&h.y, &c.y)));
        xs.chain(ys).collect()
    }

    /// Names of the values [`ClassCentroids::hellinger`] returns, e.g. `hellinger_x_up`.
    pub fn names() -> Vec<String> {
        ["x", "y"]
            .iter()
            .flat_map(|axis| {
                Symbol::ALL
                    .iter()
                    .map(move |s| format!("hellinger_{axis}_{}", s.id()))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn hist() -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(0.0f64..10.0, BINS)
    }

    proptest! {
        #[test]
        fn hellinger_properties(p in hist(), q in hist(), r in hist()) {
            let d = hellinger_distance(&p, &q);
            prop_assert!((0.0..=1.0).contains(&d));
            prop_assert!(hellinger_distance(&p, &p) < 1e-6);
            prop_assert!((d - hellinger_distance(&q, &p)).abs() < 1e-12);
            // Triangle inequality (the Hellinger distance is a metric).
            prop_assert!(d <= hellinger_distance(&p, &r) + hellinger_distance(&r, &q) + 1e-9);
        }

        #[test]
        fn rebin_preserves_mass(h in proptest::collection::vec(0.0f64..5.0, 1..40), n in 1usize..40) {
            let total: f64 = h.iter().sum();
            let r = rebin(&h, n);
            prop_assert_eq!(r.len(), n);
            prop_assert!((r.iter().sum::<f64>() - total).abs() < 1e-9 * (1.0 + total));
        }
    }

    #[test]
    fn disjoint_histograms_are_at_distance_one() {
        let mut p = vec![0.0; BINS];
        let mut q = vec![0.0; BINS];
        p[0] = 1.0;
        q[5] = 1.0;
        assert!((hellinger_distance(&p, &q) - 1.0).abs() < 1e-12);
        assert_eq!(hellinger_distance(&[], &[]), 0.0);
        assert!(hellinger_distance(&[f64::NAN, 1.0], &[0.0, 0.0]).is_finite());
    }

    #[test]
    fn centroids_fit_and_missing_classes_give_one() {
        let mut a = vec![0.0; BINS];
        a[2] = 1.0;
        let up = DensityHistograms {
            x: a.clone(),
            y: normalised(&[1.0; BINS]),
        };
        let c = ClassCentroids::fit([(&up, Symbol::Up), (&up, Symbol::Up)]);
        let d = c.hellinger(&up);
        assert_eq!(d.len(), 2 * SYMBOL_COUNT);
        assert!(d[Symbol::Up.index()] < 1e-9);
        assert!(d[SYMBOL_COUNT + Symbol::Up.index()] < 1e-9);
        for s in Symbol::ALL.iter().skip(1) {
            assert_eq!(d[s.index()], 1.0);
            assert_eq!(d[SYMBOL_COUNT + s.index()], 1.0);
        }
        assert_eq!(ClassCentroids::names().len(), 2 * SYMBOL_COUNT);
        assert_eq!(ClassCentroids::names()[SYMBOL_COUNT], "hellinger_y_up");
        let json = serde_json::to_string(&c).unwrap();
        let back: ClassCentroids = serde_json::from_str(&json).unwrap();
        assert_eq!(back, c);
        let empty = ClassCentroids::fit(std::iter::empty());
        assert!(empty.hellinger(&up).iter().all(|&v| v == 1.0));
    }
}
