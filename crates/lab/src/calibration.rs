//! Whether a model's confidence means probability: the reliability of its top-class confidence.
//!
//! The predictions are put in equal-width bins by confidence (0–1 in [`BINS`] bins); in each
//! bin the share read right is set against the mean confidence. A calibrated model is right
//! 70 % of the time when it says 0.7. The *expected calibration error* (ECE) is the mean gap
//! between the two, weighted by how many predictions fall in the bin; the *maximum calibration
//! error* is the largest gap of a bin that holds any. Equal-width bins, as in Guo et al. (2017,
//! "On calibration of modern neural networks"), so that figures compare with the literature.

use serde::Serialize;

/// Bins of the reliability table.
pub const BINS: usize = 10;

/// One bin of the reliability table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bin {
    /// Its lowest confidence (included).
    pub from: f64,
    /// Its highest confidence (excluded, but 1.0 is in the last bin).
    pub to: f64,
    /// Predictions in it.
    pub count: usize,
    /// Their mean confidence (0 for an empty bin).
    pub confidence: f64,
    /// The share of them that was right (0 for an empty bin).
    pub accuracy: f64,
}

/// The reliability of a set of predictions.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Reliability {
    /// The bins, lowest confidence first.
    pub bins: Vec<Bin>,
    /// Expected calibration error.
    pub ece: f64,
    /// Maximum calibration error.
    pub mce: f64,
    /// Predictions measured.
    pub count: usize,
}

/// The bin of `confidence` among `bins` equal-width bins.
fn bin_of(confidence: f64, bins: usize) -> usize {
    ((confidence.clamp(0.0, 1.0) * bins as f64) as usize).min(bins - 1)
}

/// The reliability of `predictions`, each its confidence and whether it was right, in `bins`
/// equal-width bins (at least one).
pub fn reliability(predictions: &[(f64, bool)], bins: usize) -> Reliability {
    let bins = bins.max(1);
    let mut sums = vec![(0usize, 0.0f64, 0usize); bins];
    for &(confidence, right) in predictions {
        let b = &mut sums[bin_of(confidence, bins)];
        b.0 += 1;
        b.1 += confidence;
        b.2 += usize::from(right);
    }
    let count = predictions.len();
    let mut ece = 0.0;
    let mut mce = 0.0f64;
    let bins: Vec<Bin> = sums
        .iter()
        .enumerate()
        .map(|(i, &(n, confidence_sum, right))| {
            let (confidence, accuracy) = if n == 0 {
                (0.0, 0.0)
            } else {
                (confidence_sum / n as f64, right as f64 / n as f64)
            };
            if n > 0 {
                let gap = (accuracy - confidence).abs();
                ece += gap * n as f64 / count as f64;
                mce = mce.max(gap);
            }
            Bin {
                from: i as f64 / bins as f64,
                to: (i + 1) as f64 / bins as f64,
                count: n,
                confidence,
                accuracy,
            }
        })
        .collect();
    Reliability {
        bins,
        ece,
        mce,
        count,
    }
}

impl Reliability {
    /// The table for a terminal: one line per bin that holds predictions.
    pub fn to_table(&self) -> String {
        let mut out = format!(
            "{:>11} {:>7} {:>11} {:>9}\n",
            "confidence", "glyphs", "mean conf.", "right"
        );
        for b in self.bins.iter().filter(|b| b.count > 0) {
            out.push_str(&format!(
                "{:>4.1} – {:<4.1} {:>7} {:>11.3} {:>9.3}\n",
                b.from, b.to, b.count, b.confidence, b.accuracy
            ));
        }
        out.push_str(&format!(
            "expected calibration error: {:.4}, maximum: {:.4} ({} bins)",
            self.ece,
            self.mce,
            self.bins.len()
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// ECE straight from its definition, one bin at a time over all predictions.
    fn naive_ece(predictions: &[(f64, bool)], bins: usize) -> f64 {
        let n = predictions.len() as f64;
        (0..bins)
            .map(|b| {
                let inside: Vec<&(f64, bool)> = predictions
                    .iter()
                    .filter(|(c, _)| {
                        let lo = b as f64 / bins as f64;
                        let hi = (b + 1) as f64 / bins as f64;
                        (*c >= lo && *c < hi) || (b == bins - 1 && *c >= 1.0)
                    })
                    .collect();
                if inside.is_empty() {
                    return 0.0;
                }
                let k = inside.len() as f64;
                let conf = inside.iter().map(|(c, _)| c).sum::<f64>() / k;
                let acc = inside.iter().filter(|(_, r)| *r).count() as f64 / k;
                (acc - conf).abs() * k / n
            })
            .sum()
    }

    #[test]
    fn a_model_right_as_often_as_it_says_has_no_calibration_error() {
        // 0.75 confidence, right 3 times in 4; 0.25, right once in 4.
        let mut p = vec![(0.75, true), (0.75, true), (0.75, true), (0.75, false)];
        p.extend([(0.25, true), (0.25, false), (0.25, false), (0.25, false)]);
        let r = reliability(&p, BINS);
        assert!(r.ece.abs() < 1e-12, "{r:?}");
        assert_eq!(r.count, 8);
        assert_eq!(r.bins[7].count, 4);
        assert_eq!(r.bins[2].count, 4);
    }

    #[test]
    fn an_overconfident_model_has_the_gap_as_its_error() {
        // Says 0.95, is right half the time.
        let p: Vec<(f64, bool)> = (0..10).map(|i| (0.95, i % 2 == 0)).collect();
        let r = reliability(&p, BINS);
        assert!((r.ece - 0.45).abs() < 1e-12, "{r:?}");
        assert!((r.mce - 0.45).abs() < 1e-12);
    }

    #[test]
    fn full_confidence_is_in_the_last_bin_and_nothing_is_no_error() {
        let r = reliability(&[(1.0, true)], BINS);
        assert_eq!(r.bins[BINS - 1].count, 1);
        assert_eq!(r.ece, 0.0);
        let empty = reliability(&[], BINS);
        assert_eq!(empty.ece, 0.0);
        assert_eq!(empty.count, 0);
    }

    proptest! {
        #[test]
        fn the_binned_error_is_the_definitions(
            p in proptest::collection::vec((0.0f64..=1.0, any::<bool>()), 1..200),
            bins in 1usize..20,
        ) {
            let r = reliability(&p, bins);
            prop_assert!((r.ece - naive_ece(&p, bins)).abs() < 1e-9);
            prop_assert!(r.ece <= r.mce + 1e-12);
            prop_assert_eq!(r.bins.iter().map(|b| b.count).sum::<usize>(), p.len());
        }
    }
}
