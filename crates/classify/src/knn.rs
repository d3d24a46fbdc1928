//! k-nearest neighbours over `linfa-nn`'s exact linear search, on standardised features.
//!
//! The model stores the standardised training rows and labels. At prediction a
//! `linfa_nn::LinearSearch` index (a view, built at no cost) returns the [`KNN_K`] nearest rows
//! by Euclidean distance; with ~130 features a k-d tree would prune little, so exact linear
//! search is the right index. Each neighbour votes with weight `1 / (distance + 1e-6)`; the
//! probabilities are the normalised weighted votes.

use crate::ClassifyError;
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;
use linfa_nn::{LinearSearch, NearestNeighbour, distance::L2Dist};
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// Number of neighbours.
pub const KNN_K: usize = 5;

/// A fitted kNN model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct KnnModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// Standardised training rows.
    pub data: Array2<f64>,
    /// Their classes.
    pub labels: Vec<usize>,
}

impl KnnModel {
    pub(crate) fn fit(x: &[Vec<f64>], y: &[usize]) -> Self {
        let standardiser = Standardiser::fit(x);
        let data = standardiser.transform_matrix(x);
        KnnModel {
            standardiser,
            data,
            labels: y.to_vec(),
        }
    }

    pub(crate) fn proba(&self, x: &[f64]) -> Result<[f64; SYMBOL_COUNT], ClassifyError> {
        let z = Array1::from(self.standardiser.transform(x));
        let index = LinearSearch::new()
            .from_batch(&self.data, L2Dist)
            .map_err(|e| ClassifyError::Backend(format!("knn index: {e}")))?;
        let found = index
            .k_nearest(z.view(), KNN_K)
            .map_err(|e| ClassifyError::Backend(format!("knn query: {e}")))?;
        let mut p = [0.0; SYMBOL_COUNT];
        for (point, i) in found {
            let dist = point
                .iter()
                .zip(z.iter())
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            p[self.labels[i]] += 1.0 / (dist + 1e-6);
        }
        let s: f64 = p.iter().sum();
        p.iter_mut().for_each(|v| *v /= s);
        Ok(p)
    }
}
