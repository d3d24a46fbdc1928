//! Evaluation: the confusion matrix of the study's tables and (with the `fit` feature) a
//! stratified train/test split.

use hpl_core::{SYMBOL_COUNT, Symbol};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Counts of (true class, predicted class): rows = truth, columns = prediction.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ConfusionMatrix {
    /// `counts[truth][predicted]`.
    pub counts: [[u64; SYMBOL_COUNT]; SYMBOL_COUNT],
}

impl ConfusionMatrix {
    /// An empty matrix.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records one prediction. Panics if either index is not below `SYMBOL_COUNT`.
    pub fn add(&mut self, truth: usize, predicted: usize) {
        self.counts[truth][predicted] += 1;
    }

    /// Number of recorded predictions.
    pub fn total(&self) -> u64 {
        self.counts.iter().flatten().sum()
    }

    /// Fraction on the diagonal (0 when empty).
    pub fn accuracy(&self) -> f64 {
        let t = self.total();
        if t == 0 {
            return 0.0;
        }
        (0..SYMBOL_COUNT).map(|c| self.counts[c][c]).sum::<u64>() as f64 / t as f64
    }

    fn support(&self, class: usize) -> u64 {
        self.counts[class].iter().sum()
    }

    fn predicted(&self, class: usize) -> u64 {
        self.counts.iter().map(|r| r[class]).sum()
    }

    /// TP / (TP + FP); `None` if the class was never predicted.
    pub fn precision(&self, class: usize) -> Option<f64> {
        let p = self.predicted(class);
        (p > 0).then(|| self.counts[class][class] as f64 / p as f64)
    }

    /// TP / (TP + FN); `None` if the class never occurs in truth.
    pub fn recall(&self, class: usize) -> Option<f64> {
        let s = self.support(class);
        (s > 0).then(|| self.counts[class][class] as f64 / s as f64)
    }

    /// Harmonic mean of precision and recall; `None` unless the class occurs in truth or
    /// predictions. An undefined precision or recall counts as 0, and `P = R = 0` gives 0.
    pub fn f1(&self, class: usize) -> Option<f64> {
        if self.support(class) == 0 && self.predicted(class) == 0 {
            return None;
        }
        let p = self.precision(class).unwrap_or(0.0);
        let r = self.recall(class).unwrap_or(0.0);
        Some(if p + r > 0.0 {
            2.0 * p * r / (p + r)
        } else {
            0.0
        })
    }

    /// Mean F1 over classes present in truth or predictions (0 when empty).
    pub fn macro_f1(&self) -> f64 {
        let f: Vec<f64> = (0..SYMBOL_COUNT).filter_map(|c| self.f1(c)).collect();
        if f.is_empty() {
            0.0
        } else {
            f.iter().sum::<f64>() / f.len() as f64
        }
    }

    /// Plain-text table: a header of predicted class ids, one row per true class with its
    /// counts then precision, recall and F1 (`-` when undefined), then accuracy and macro-F1.
    pub fn to_table(&self) -> String {
        let ids: Vec<&str> = Symbol::ALL.iter().map(|s| s.id()).collect();
        let w = ids.iter().map(|s| s.len()).max().unwrap_or(0).max(6);
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        let mut out = String::new();
        let _ = write!(out, "{:<w$}", "truth\\pred");
        for id in &ids {
            let _ = write!(out, " {id:>w$}");
        }
        let _ = writeln!(out, " {:>6} {:>6} {:>6}", "P", "R", "F1");
        for (c, id) in ids.iter().enumerate() {
            let _ = write!(out, "{id:<w$}");
            for v in &self.counts[c] {
                let _ = write!(out, " {v:>w$}");
            }
            let _ = writeln!(
                out,
                " {:>6} {:>6} {:>6}",
                fmt(self.precision(c)),
                fmt(self.recall(c)),
                fmt(self.f1(c))
            );
        }
        let _ = writeln!(
            out,
            "accuracy: {:.4} ({} samples)",
            self.accuracy(),
            self.total()
        );
        let _ = writeln!(out, "macro-F1: {:.4}", self.macro_f1());
        out
    }

    /// JSON summary: `classes`, `counts`, `per_class` (class, precision, recall, f1, support;
    /// null when undefined), `accuracy` and `macro_f1`.
    pub fn to_json(&self) -> serde_json::Value {
        let per_class: Vec<serde_json::Value> = Symbol::ALL
            .iter()
            .enumerate()
            .map(|(c, s)| {
                serde_json::json!({
                    "class": s.id(),
                    "precision": self.precision(c),
                    "recall": self.recall(c),
                    "f1": self.f1(c),
                    "support": self.support(c),
                })
            })
            .collect();
        serde_json::json!({
            "classes": Symbol::ALL.iter().map(|s| s.id()).collect::<Vec<_>>(),
            "counts": self.counts,
            "per_class": per_class,
            "accuracy": self.accuracy(),
            "macro_f1": self.macro_f1(),
        })
    }
}

/// Seeded stratified split of `0..y.len()` into `(train, test)`: within each class the indices
/// are shuffled and `round(train_fraction * n_class)` go to train (`train_fraction` is clamped
/// to `[0, 1]`). Both lists are sorted.
#[cfg(feature = "fit")]
pub fn stratified_split(y: &[usize], train_fraction: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let frac = if train_fraction.is_nan() {
        0.0
    } else {
        train_fraction.clamp(0.0, 1.0)
    };
    use rand::{SeedableRng, seq::SliceRandom};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let max = y.iter().copied().max().map_or(0, |m| m + 1);
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for c in 0..max {
        let mut idx: Vec<usize> = (0..y.len()).filter(|&i| y[i] == c).collect();
        idx.shuffle(&mut rng);
        let k = (frac * idx.len() as f64).round() as usize;
        train.extend_from_slice(&idx[..k]);
        test.extend_from_slice(&idx[k..]);
    }
    train.sort_unstable();
    test.sort_unstable();
    (train, test)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> ConfusionMatrix {
        // truth 0: 3 correct, 1 predicted as 1; truth 1: 2 correct, 2 as 0; truth 2: 1 as 1.
        let mut m = ConfusionMatrix::new();
        for (t, p, n) in [(0, 0, 3), (0, 1, 1), (1, 1, 2), (1, 0, 2), (2, 1, 1)] {
            for _ in 0..n {
                m.add(t, p);
            }
        }
        m
    }

    #[test]
    fn precision_recall_f1_by_hand() {
        let m = example();
        assert_eq!(m.total(), 9);
        assert!((m.accuracy() - 5.0 / 9.0).abs() < 1e-12);
        // class 0: TP 3, FP 2, FN 1 → P 3/5, R 3/4, F1 = 2·0.6·0.75/1.35 = 2/3.
        assert!((m.precision(0).unwrap() - 0.6).abs() < 1e-12);
        assert!((m.recall(0).unwrap() - 0.75).abs() < 1e-12);
        assert!((m.f1(0).unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // class 1: TP 2, FP 2, FN 2 → P = R = F1 = 1/2.
        assert!((m.f1(1).unwrap() - 0.5).abs() < 1e-12);
        // class 2: never predicted → P undefined, R 0, F1 0.
        assert_eq!(m.precision(2), None);
        assert_eq!(m.recall(2), Some(0.0));
        assert_eq!(m.f1(2), Some(0.0));
        // classes 3..6 absent everywhere.
        assert_eq!(m.f1(4), None);
        assert!((m.macro_f1() - (2.0 / 3.0 + 0.5) / 3.0).abs() < 1e-12);
        let j = m.to_json();
        assert_eq!(j["per_class"][0]["support"], 4);
        assert_eq!(j["counts"][1][0], 2);
        assert!(j["per_class"][2]["precision"].is_null());
    }

    #[test]
    fn table_layout() {
        let t = example().to_table();
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 1 + SYMBOL_COUNT + 2);
        let header: Vec<&str> = lines[0].split_whitespace().collect();
        assert_eq!(header[0], "truth\\pred");
        assert_eq!(&header[1..7], &Symbol::ALL.map(|s| s.id())[..]);
        assert_eq!(&header[7..], &["P", "R", "F1"]);
        let row0: Vec<&str> = lines[1].split_whitespace().collect();
        assert_eq!(
            row0,
            vec![
                "up", "3", "1", "0", "0", "0", "0", "0.600", "0.750", "0.667"
            ]
        );
        let row2: Vec<&str> = lines[3].split_whitespace().collect();
        assert_eq!(&row2[7..], &["-", "0.000", "0.000"]);
        assert!(lines[7].starts_with("accuracy: 0.5556"));
        assert!(lines[8].starts_with("macro-F1: "));
    }

    #[cfg(feature = "fit")]
    #[test]
    fn split_is_stratified_and_seeded() {
        let y: Vec<usize> = (0..100).map(|i| if i < 80 { 0 } else { 3 }).collect();
        let (tr, te) = stratified_split(&y, 0.75, 7);
        assert_eq!(tr.len() + te.len(), 100);
        assert_eq!(tr.iter().filter(|&&i| y[i] == 0).count(), 60);
        assert_eq!(tr.iter().filter(|&&i| y[i] == 3).count(), 15);
        assert_eq!((tr.clone(), te.clone()), stratified_split(&y, 0.75, 7));
        assert_ne!(tr, stratified_split(&y, 0.75, 8).0);
    }
}
