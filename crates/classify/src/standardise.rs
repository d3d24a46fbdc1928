//! Per-feature standardisation (z-scores).
//!
//! SVM (RBF kernel), kNN (Euclidean distance), the MLP (gradient descent) and naive Bayes (whose
//! variance smoothing is relative to the largest feature variance) are sensitive to feature
//! scale, so each of these models carries a [`Standardiser`] fitted on its own training data and
//! applies it at prediction time. Trees, forests and AdaBoost split on thresholds and need none.

use crate::params::{ParamError, Params, invalid};

/// Mean and standard deviation of every feature, fitted on training rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardiser {
    /// Per-feature mean.
    pub mean: Vec<f64>,
    /// Per-feature (population) standard deviation; constant features store 1 so they map to 0.
    pub std: Vec<f64>,
}

impl Standardiser {
    /// Fits means and standard deviations on `x` (rows of equal, non-zero length).
    pub fn fit(x: &[Vec<f64>]) -> Self {
        let d = x.first().map_or(0, Vec::len);
        let n = x.len().max(1) as f64;
        let mut mean = vec![0.0; d];
        for row in x {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; d];
        for row in x {
            for ((s, v), m) in var.iter_mut().zip(row).zip(&mean) {
                *s += (v - m) * (v - m);
            }
        }
        let std = var
            .into_iter()
            .map(|s| {
                let sd = (s / n).sqrt();
                if sd > 1e-12 && sd.is_finite() {
                    sd
                } else {
                    1.0
                }
            })
            .collect();
        Standardiser { mean, std }
    }

    /// Number of features it was fitted on.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Standardises one row.
    pub fn transform(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.mean)
            .zip(&self.std)
            .map(|((v, m), s)| (v - m) / s)
            .collect()
    }

    /// Writes the means and deviations as `{prefix}mean` and `{prefix}std`.
    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        let d = self.dim();
        p.put_f64(format!("{prefix}mean"), vec![d], self.mean.clone());
        p.put_f64(format!("{prefix}std"), vec![d], self.std.clone());
    }

    /// Reads what [`Standardiser::put`] wrote, for `d` features; a deviation must be positive.
    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let (_, mean) = p.take_f64(&format!("{prefix}mean"), &[Some(d)])?;
        let name = format!("{prefix}std");
        let (_, std) = p.take_f64(&name, &[Some(d)])?;
        if let Some(s) = std.iter().find(|s| !(**s > 0.0 && s.is_finite())) {
            return Err(invalid(&name, format!("deviation {s} is not positive")));
        }
        Ok(Standardiser { mean, std })
    }

    /// Standardises many rows into a row-major `ndarray` matrix.
    #[cfg(feature = "fit")]
    pub fn transform_matrix(&self, x: &[Vec<f64>]) -> ndarray::Array2<f64> {
        let d = self.dim();
        let mut out = ndarray::Array2::zeros((x.len(), d));
        for (i, row) in x.iter().enumerate() {
            for (j, v) in self.transform(row).into_iter().enumerate() {
                out[(i, j)] = v;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_mean_unit_variance_and_constant_features() {
        let x = vec![vec![1.0, 5.0], vec![3.0, 5.0]];
        let s = Standardiser::fit(&x);
        assert_eq!(s.mean, vec![2.0, 5.0]);
        assert_eq!(s.std, vec![1.0, 1.0]);
        assert_eq!(s.transform(&[3.0, 5.0]), vec![1.0, 0.0]);
        let mut p = Params::new();
        s.put(&mut p, "s.");
        assert!(Standardiser::take(&mut p.clone(), "s.", 3).is_err());
        assert_eq!(Standardiser::take(&mut p, "s.", 2).unwrap(), s);
    }

    #[cfg(feature = "fit")]
    #[test]
    fn a_matrix_is_standardised_row_by_row() {
        let x = vec![vec![1.0, 5.0], vec![3.0, 5.0]];
        let m = Standardiser::fit(&x).transform_matrix(&x);
        assert_eq!(m[(0, 0)], -1.0);
        assert_eq!(m[(1, 0)], 1.0);
    }
}
