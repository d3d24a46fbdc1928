//! k-nearest neighbours by exact linear search, on standardised features.
//!
//! The model keeps the standardised training rows and labels. A query's [`KNN_K`] nearest rows
//! by Euclidean distance are found by measuring every row: with ~130 features a k-d tree would
//! prune little, so exact linear search is the right index. Each neighbour votes with weight
//! `1 / (distance + 1e-6)`; the probabilities are the normalised weighted votes. The search is
//! written here (a sort of the distances) rather than called from `linfa-nn`, whose index needs
//! ndarray, which reading a photo should not; a test checks both find the same neighbours.

use crate::params::{ParamError, Params, invalid};
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;

/// Number of neighbours.
pub const KNN_K: usize = 5;

/// A fitted kNN model.
#[derive(Debug, Clone)]
pub struct KnnModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// Standardised training rows, row-major.
    pub data: Vec<f64>,
    /// Their classes.
    pub labels: Vec<usize>,
}

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl KnnModel {
    /// Stores the standardised training rows.
    #[cfg(any(feature = "fit", test))]
    pub(crate) fn fit(x: &[Vec<f64>], y: &[usize]) -> Self {
        let standardiser = Standardiser::fit(x);
        KnnModel {
            data: x.iter().flat_map(|r| standardiser.transform(r)).collect(),
            standardiser,
            labels: y.to_vec(),
        }
    }

    /// Indices of the `k` rows nearest to the standardised `z`, nearest first (lower index
    /// first among equal distances).
    fn nearest(&self, z: &[f64], k: usize) -> Vec<usize> {
        let mut by_distance: Vec<(f64, usize)> = self
            .data
            .chunks_exact(z.len().max(1))
            .enumerate()
            .map(|(i, row)| (squared_distance(row, z), i))
            .collect();
        let k = k.min(by_distance.len());
        let order = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if k < by_distance.len() && k > 0 {
            by_distance.select_nth_unstable_by(k - 1, order);
        }
        by_distance.truncate(k);
        by_distance.sort_unstable_by(order);
        by_distance.into_iter().map(|(_, i)| i).collect()
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let z = self.standardiser.transform(x);
        let d = z.len();
        let mut p = [0.0; SYMBOL_COUNT];
        for i in self.nearest(&z, KNN_K) {
            let dist = squared_distance(&self.data[i * d..(i + 1) * d], &z).sqrt();
            p[self.labels[i]] += 1.0 / (dist + 1e-6);
        }
        let s: f64 = p.iter().sum();
        p.iter_mut().for_each(|v| *v /= s);
        p
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        let d = self.standardiser.dim();
        self.standardiser.put(p, &format!("{prefix}standardiser."));
        p.put_f64(
            format!("{prefix}rows"),
            vec![self.labels.len(), d],
            self.data.clone(),
        );
        p.put_u16(
            format!("{prefix}labels"),
            vec![self.labels.len()],
            self.labels.iter().map(|&c| c as u16).collect(),
        );
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let standardiser = Standardiser::take(p, &format!("{prefix}standardiser."), d)?;
        let (shape, data) = p.take_f64(&format!("{prefix}rows"), &[None, Some(d)])?;
        let name = format!("{prefix}labels");
        let (_, labels) = p.take_u16(&name, &[Some(shape[0])])?;
        if labels.is_empty() {
            return Err(invalid(&name, "no training rows"));
        }
        if let Some(c) = labels.iter().find(|&&c| c as usize >= SYMBOL_COUNT) {
            return Err(invalid(
                &name,
                format!("class {c} is not below {SYMBOL_COUNT}"),
            ));
        }
        Ok(KnnModel {
            standardiser,
            data,
            labels: labels.into_iter().map(usize::from).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(rows: &[[f64; 2]], labels: &[usize]) -> KnnModel {
        let x: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
        KnnModel::fit(&x, labels)
    }

    #[test]
    fn nearest_rows_vote_by_inverse_distance() {
        let rows = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [5.0, 5.0],
            [6.0, 5.0],
            [5.0, 6.0],
            [9.0, 9.0],
        ];
        let m = model(&rows, &[0, 0, 0, 3, 3, 3, 3]);
        let z = m.standardiser.transform(&[0.2, 0.1]);
        let near = m.nearest(&z, KNN_K);
        assert_eq!(&near[..3], &[0, 1, 2]);
        assert_eq!(near.len(), 5);
        let p = m.proba(&[0.2, 0.1]);
        assert!(p[0] > 0.9 && p[3] > 0.0, "{p:?}");
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // Equal distances: the lower row first.
        let tied = model(&[[1.0, 0.0], [-1.0, 0.0], [0.0, 5.0]], &[1, 2, 2]);
        let z = tied.standardiser.transform(&[0.0, 0.0]);
        assert_eq!(tied.nearest(&z, 2), vec![0, 1]);
    }

    #[test]
    fn a_stored_model_comes_back_and_bad_labels_are_refused() {
        let m = model(&[[0.0, 0.0], [1.0, 1.0], [2.0, 0.5]], &[0, 5, 5]);
        let mut p = Params::new();
        m.put(&mut p, "");
        let back = KnnModel::take(&mut p.clone(), "", 2).unwrap();
        assert_eq!(
            (back.data.clone(), back.labels.clone()),
            (m.data.clone(), m.labels.clone())
        );
        assert_eq!(back.proba(&[0.5, 0.5]), m.proba(&[0.5, 0.5]));
        p.take_u16("labels", &[Some(3)]).unwrap();
        p.put_u16("labels", vec![3], vec![0, 6, 5]);
        let err = KnnModel::take(&mut p, "", 2).unwrap_err();
        assert!(err.to_string().contains("class 6"), "{err}");
    }

    #[cfg(feature = "fit")]
    #[test]
    fn finds_the_neighbours_linfa_nn_finds() {
        use linfa_nn::{LinearSearch, NearestNeighbour, distance::L2Dist};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let x: Vec<Vec<f64>> = (0..200)
            .map(|_| (0..7).map(|_| rng.random_range(-1.0..1.0)).collect())
            .collect();
        let y: Vec<usize> = (0..200).map(|i| i % SYMBOL_COUNT).collect();
        let m = KnnModel::fit(&x, &y);
        let data = ndarray::Array2::from_shape_vec((200, 7), m.data.clone()).unwrap();
        let index = LinearSearch::new().from_batch(&data, L2Dist).unwrap();
        for _ in 0..100 {
            let q: Vec<f64> = (0..7).map(|_| rng.random_range(-1.5..1.5)).collect();
            let z = m.standardiser.transform(&q);
            let theirs: Vec<usize> = index
                .k_nearest(ndarray::ArrayView1::from(&z), KNN_K)
                .unwrap()
                .into_iter()
                .map(|(_, i)| i)
                .collect();
            assert_eq!(m.nearest(&z, KNN_K), theirs);
        }
    }
}
