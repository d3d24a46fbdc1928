//! Whether a model's confidence means probability: the reliability of its top-class confidence.
//!
//! The predictions are put in equal-width bins by confidence (0–1 in [`BINS`] bins); in each
//! bin the share read right is set against the mean confidence. A calibrated model is right
//! 70 % of the time when it says 0.7. The *expected calibration error* (ECE) is the mean gap
//! between the two, weighted by how many predictions fall in the bin; the *maximum calibration
//! error* is the largest gap of a bin that holds any. Equal-width bins, as in Guo et al. (2017,
//! "On calibration of modern neural networks"), so that figures compare with the literature.

use hpl_core::SYMBOL_COUNT;
use hpl_reader::calibrate;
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

/// Mean negative log-likelihood of the true classes after calibrating with `temperature`.
fn mean_nll(samples: &[([f64; SYMBOL_COUNT], usize)], temperature: f64) -> f64 {
    let total: f64 = samples
        .iter()
        .map(|(p, truth)| -calibrate(p, temperature)[*truth].max(1e-12).ln())
        .sum();
    total / samples.len().max(1) as f64
}

/// The temperature that makes the classifier's probabilities most likely on `samples` (each
/// the classifier's probabilities and the true class index): the fit of temperature scaling,
/// a golden-section search over its logarithm between 1/20 and 5 (the likelihood is unimodal
/// in it). 1 when there are no samples.
pub fn fit_temperature(samples: &[([f64; SYMBOL_COUNT], usize)]) -> f64 {
    if samples.is_empty() {
        return 1.0;
    }
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = ((0.05f64).ln(), 5f64.ln());
    let f = |log_t: f64| mean_nll(samples, log_t.exp());
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..60 {
        if fc < fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    (0.5 * (a + b)).exp()
}

/// Each sample's top-class confidence once calibrated with `temperature`, and whether that
/// class is the true one: what [`reliability`] takes.
pub fn top_confidences(
    samples: &[([f64; SYMBOL_COUNT], usize)],
    temperature: f64,
) -> Vec<(f64, bool)> {
    samples
        .iter()
        .map(|(p, truth)| {
            let c = calibrate(p, temperature);
            let top = (0..SYMBOL_COUNT).fold(0, |b, k| if c[k] > c[b] { k } else { b });
            (c[top], top == *truth)
        })
        .collect()
}

/// What calibrating a model did: the temperature fitted and the reliability before and after.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The fitted temperature, now the model's (see `hpl_reader::Model::temperature`).
    pub temperature: f64,
    /// Reliability of the model's confidence on the glyphs as it was trained.
    pub before: Reliability,
    /// Reliability on the same glyphs once calibrated.
    pub after: Reliability,
}

/// Fits `model`'s temperature on `glyphs` (held out from its training; for the shipped model,
/// a hand it was not trained on) and sets it.
pub fn calibrate_model(
    model: &mut hpl_reader::Model,
    glyphs: &[&crate::dataset::GlyphSample],
) -> Calibration {
    use rayon::prelude::*;
    let samples: Vec<([f64; SYMBOL_COUNT], usize)> = glyphs
        .par_iter()
        .map(|s| {
            let p = model.predict_views(&s.features, &s.mirrored);
            (p.probabilities, s.symbol.index())
        })
        .collect();
    let reliability_at = |t: f64| reliability(&top_confidences(&samples, t), BINS);
    let before = reliability_at(1.0);
    let temperature = fit_temperature(&samples);
    model.temperature = temperature;
    Calibration {
        temperature,
        before,
        after: reliability_at(temperature),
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
    fn the_fitted_temperature_undoes_a_known_distortion() {
        // True probabilities q; the truth drawn from q; the classifier reports q flattened
        // (an under-confident model, as the shipped one is) by temperature 2.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let samples: Vec<([f64; SYMBOL_COUNT], usize)> = (0..20_000)
            .map(|_| {
                let mut q = [0.0; SYMBOL_COUNT];
                for v in &mut q {
                    *v = uniform().powi(4) + 1e-3;
                }
                let sum: f64 = q.iter().sum();
                q.iter_mut().for_each(|v| *v /= sum);
                let r = uniform();
                let mut acc = 0.0;
                let truth = (0..SYMBOL_COUNT)
                    .find(|&k| {
                        acc += q[k];
                        r < acc
                    })
                    .unwrap_or(SYMBOL_COUNT - 1);
                (calibrate(&q, 2.0), truth)
            })
            .collect();
        let t = fit_temperature(&samples);
        assert!((t - 0.5).abs() < 0.03, "fitted {t}");
        assert_eq!(fit_temperature(&[]), 1.0);
        // Calibrated, the confidences are right as often as they say.
        let (after, before) = (
            reliability(&top_confidences(&samples, t), BINS).ece,
            reliability(&top_confidences(&samples, 1.0), BINS).ece,
        );
        assert!(
            after < 0.02 && after < before / 3.0,
            "ECE {before} -> {after}"
        );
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
