//! Support vector machine: `linfa-svm` C-SVC with an RBF kernel, one-vs-all.
//!
//! For each class present in training, a binary C-SVC (class vs rest) is trained by linfa's SMO
//! solver on standardised features, with the Gaussian kernel `exp(-|a-b|^2 / eps)` and
//! `eps = d` (the number of features; scikit-learn's `gamma = "scale"` for unit-variance
//! features), `C = ` [`SVM_C`] and solver tolerance 1e-3 (libsvm's default). linfa's shrinking
//! is left off: it overflows a `usize` in `do_shrinking` on small problems. The dense kernel
//! matrix is `n^2` floats, so at most [`SVM_MAX_TRAIN`] training rows are used (a seeded,
//! stratified subsample when there are more) — this bounds time and memory.
//!
//! Probabilities are a softmax of the one-vs-all decision values `f_c(x)` scaled by `s`:
//! `p_c ∝ exp(s f_c(x))` over present classes. The scale is fitted at training time by a grid
//! search minimising the training cross-entropy, then clamped to `[1, 10]` (training decision
//! values are optimistic, so a too-large `s` is capped).
//!
//! A fitted machine is kept as its support vectors, their coefficients and its offset
//! ([`Machine`]), taken from linfa's model at fit time, and the decision value is computed here
//! in linfa's order of operations: linfa's fitted type needs linfa (and ndarray) to predict,
//! which reading a photo should not. A test checks the two decision values are the same.

use crate::params::{ParamError, Params, invalid};
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;

/// Penalty C of the soft margin.
pub const SVM_C: f64 = 10.0;
/// Largest number of training rows given to the SMO solver.
pub const SVM_MAX_TRAIN: usize = 3000;

/// One binary (class against the rest) machine.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// The class it tells from the others.
    pub class: usize,
    /// Support vectors (standardised training rows), row-major, one row per coefficient.
    pub support: Vec<f64>,
    /// Each support vector's signed dual coefficient.
    pub coefficients: Vec<f64>,
    /// Offset subtracted from the weighted kernel sum.
    pub rho: f64,
}

/// A fitted one-vs-all RBF SVM.
#[derive(Debug, Clone)]
pub struct SvmModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// One machine per class present in training, in class order.
    pub machines: Vec<Machine>,
    /// `eps` of the kernel `exp(-|a-b|^2 / eps)`.
    pub kernel_width: f64,
    /// Softmax scale applied to decision values.
    pub scale: f64,
}

impl Machine {
    /// The decision value for a standardised row: the kernel sum weighted by the coefficients,
    /// minus `rho`.
    fn decision(&self, z: &[f64], kernel_width: f64) -> f64 {
        let weighted: f64 = self
            .support
            .chunks_exact(z.len())
            .zip(&self.coefficients)
            .map(|(sv, a)| {
                let distance = sv
                    .iter()
                    .zip(z)
                    .map(|(x, y)| (*x - *y) * (*x - *y))
                    .sum::<f64>();
                (-distance / kernel_width).exp() * *a
            })
            .sum();
        weighted - self.rho
    }
}

impl SvmModel {
    fn decisions(&self, z: &[f64]) -> Vec<f64> {
        self.machines
            .iter()
            .map(|m| m.decision(z, self.kernel_width))
            .collect()
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let z = self.standardiser.transform(x);
        let f = self.decisions(&z);
        let mut p = [0.0; SYMBOL_COUNT];
        for (m, v) in self.machines.iter().zip(softmax(&f, self.scale)) {
            p[m.class] = v;
        }
        p
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        let d = self.standardiser.dim();
        self.standardiser.put(p, &format!("{prefix}standardiser."));
        let m = self.machines.len();
        let classes = self.machines.iter().map(|m| m.class as u16).collect();
        let counts = self
            .machines
            .iter()
            .map(|m| m.coefficients.len() as u32)
            .collect();
        let support: Vec<f64> = self
            .machines
            .iter()
            .flat_map(|m| m.support.clone())
            .collect();
        let coefficients: Vec<f64> = self
            .machines
            .iter()
            .flat_map(|m| m.coefficients.clone())
            .collect();
        p.put_u16(format!("{prefix}classes"), vec![m], classes);
        p.put_u32(format!("{prefix}support_counts"), vec![m], counts);
        p.put_f64(
            format!("{prefix}support_vectors"),
            vec![coefficients.len(), d],
            support,
        );
        p.put_f64(
            format!("{prefix}coefficients"),
            vec![coefficients.len()],
            coefficients,
        );
        p.put_f64(
            format!("{prefix}rho"),
            vec![m],
            self.machines.iter().map(|m| m.rho).collect(),
        );
        p.put_f64(
            format!("{prefix}kernel_width"),
            vec![1],
            vec![self.kernel_width],
        );
        p.put_f64(format!("{prefix}scale"), vec![1], vec![self.scale]);
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        let name = |n: &str| format!("{prefix}{n}");
        let standardiser = Standardiser::take(p, &name("standardiser."), d)?;
        let (_, classes) = p.take_u16(&name("classes"), &[None])?;
        let m = classes.len();
        if classes.windows(2).any(|w| w[0] >= w[1])
            || classes.iter().any(|&c| c as usize >= SYMBOL_COUNT)
        {
            return Err(invalid(&name("classes"), "not increasing class indices"));
        }
        let (_, counts) = p.take_u32(&name("support_counts"), &[Some(m)])?;
        let (_, support) = p.take_f64(&name("support_vectors"), &[None, Some(d)])?;
        let total = support.len() / d.max(1);
        let (_, coefficients) = p.take_f64(&name("coefficients"), &[Some(total)])?;
        if counts.iter().map(|&c| c as usize).sum::<usize>() != total {
            return Err(invalid(
                &name("support_counts"),
                format!("they do not add up to the {total} support vectors"),
            ));
        }
        let (_, rho) = p.take_f64(&name("rho"), &[Some(m)])?;
        let kernel_width = p.take_scalar(&name("kernel_width"))?;
        let scale = p.take_scalar(&name("scale"))?;
        let mut machines = Vec::with_capacity(m);
        let mut at = 0;
        for ((&class, &count), rho) in classes.iter().zip(&counts).zip(rho) {
            let count = count as usize;
            machines.push(Machine {
                class: class as usize,
                support: support[at * d..(at + count) * d].to_vec(),
                coefficients: coefficients[at..at + count].to_vec(),
                rho,
            });
            at += count;
        }
        Ok(SvmModel {
            standardiser,
            machines,
            kernel_width,
            scale,
        })
    }
}

/// `softmax(s * f)`, computed stably.
pub(crate) fn softmax(f: &[f64], s: f64) -> Vec<f64> {
    let max = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = f.iter().map(|v| ((v - max) * s).exp()).collect();
    let sum: f64 = e.iter().sum();
    e.into_iter().map(|v| v / sum).collect()
}

#[cfg(feature = "fit")]
mod training {
    use super::{Machine, SVM_C, SVM_MAX_TRAIN, SvmModel, softmax};
    use crate::ClassifyError;
    use crate::standardise::Standardiser;
    use hpl_core::SYMBOL_COUNT;
    use linfa::prelude::*;
    use linfa_svm::Svm;
    use ndarray::{Array1, Array2, Axis};

    /// linfa's one-vs-all machines on the standardised rows, before conversion.
    pub(super) struct Fitted {
        pub standardiser: Standardiser,
        pub rows: Array2<f64>,
        pub labels: Vec<usize>,
        pub machines: Vec<(usize, Svm<f64, bool>)>,
    }

    /// Trains linfa's machines, one per class present.
    pub(super) fn fit_linfa(
        x: &[Vec<f64>],
        y: &[usize],
        seed: u64,
    ) -> Result<Fitted, ClassifyError> {
        let (train, _) = if x.len() > SVM_MAX_TRAIN {
            crate::eval::stratified_split(y, SVM_MAX_TRAIN as f64 / x.len() as f64, seed)
        } else {
            ((0..x.len()).collect(), Vec::new())
        };
        let xs: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
        let labels: Vec<usize> = train.iter().map(|&i| y[i]).collect();
        let standardiser = Standardiser::fit(&xs);
        let rows = standardiser.transform_matrix(&xs);
        let d = rows.ncols() as f64;
        let mut present = [false; SYMBOL_COUNT];
        labels.iter().for_each(|&c| present[c] = true);
        let mut machines = Vec::new();
        for c in (0..SYMBOL_COUNT).filter(|&c| present[c]) {
            let target = Array1::from_iter(labels.iter().map(|&v| v == c));
            let ds = Dataset::new(rows.clone(), target);
            let svm = Svm::<f64, bool>::params()
                .gaussian_kernel(d)
                .pos_neg_weights(SVM_C, SVM_C)
                .eps(1e-3)
                .fit(&ds)
                .map_err(|e| ClassifyError::Backend(format!("svm: {e}")))?;
            machines.push((c, svm));
        }
        Ok(Fitted {
            standardiser,
            rows,
            labels,
            machines,
        })
    }

    /// A linfa machine as plain numbers: its support vectors are the training rows whose dual
    /// coefficient linfa keeps (magnitude above 100 ε, linfa's own cut), in row order.
    pub(super) fn machine(class: usize, svm: &Svm<f64, bool>, rows: &Array2<f64>) -> Machine {
        let cut = 100.0 * f64::EPSILON;
        let kept: Vec<usize> = (0..svm.alpha.len())
            .filter(|&i| svm.alpha[i].abs() > cut)
            .collect();
        Machine {
            class,
            support: rows.select(Axis(0), &kept).iter().copied().collect(),
            coefficients: kept.iter().map(|&i| svm.alpha[i]).collect(),
            rho: svm.rho,
        }
    }

    impl SvmModel {
        pub(crate) fn fit(x: &[Vec<f64>], y: &[usize], seed: u64) -> Result<Self, ClassifyError> {
            let fitted = fit_linfa(x, y, seed)?;
            let mut model = SvmModel {
                kernel_width: fitted.rows.ncols() as f64,
                machines: fitted
                    .machines
                    .iter()
                    .map(|(c, svm)| machine(*c, svm, &fitted.rows))
                    .collect(),
                standardiser: fitted.standardiser,
                scale: 1.0,
            };
            let decisions: Vec<Vec<f64>> = fitted
                .rows
                .axis_iter(Axis(0))
                .map(|r| model.decisions(r.as_slice().expect("rows are contiguous")))
                .collect();
            let classes: Vec<usize> = model.machines.iter().map(|m| m.class).collect();
            model.scale = fit_scale(&decisions, &fitted.labels, &classes);
            Ok(model)
        }
    }

    fn fit_scale(decisions: &[Vec<f64>], y: &[usize], classes: &[usize]) -> f64 {
        let nll = |s: f64| -> f64 {
            decisions
                .iter()
                .zip(y)
                .map(|(f, &c)| {
                    let j = classes.iter().position(|&k| k == c).unwrap_or(0);
                    -softmax(f, s)[j].max(1e-12).ln()
                })
                .sum()
        };
        let mut best = (f64::INFINITY, 1.0);
        for i in 0..=36 {
            let s = 1.0 + 0.25 * i as f64;
            let v = nll(s);
            if v < best.0 {
                best = (v, s);
            }
        }
        best.1
    }
}

#[cfg(all(test, feature = "fit"))]
mod tests {
    use super::training::{fit_linfa, machine};
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn decision_values_are_linfa_s_to_the_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let x: Vec<Vec<f64>> = (0..90)
            .map(|i| {
                let c = (i % 3) as f64;
                vec![
                    c + rng.random_range(-0.8..0.8),
                    rng.random_range(-1.0..1.0) * c,
                    rng.random_range(0.0..1.0),
                ]
            })
            .collect();
        let y: Vec<usize> = (0..90).map(|i| [0, 2, 5][i % 3]).collect();
        let fitted = fit_linfa(&x, &y, 1).unwrap();
        let d = fitted.rows.ncols() as f64;
        for (c, svm) in &fitted.machines {
            let ours = machine(*c, svm, &fitted.rows);
            assert!(ours.coefficients.len() < 90, "every row a support vector?");
            for _ in 0..50 {
                let q: Vec<f64> = (0..3).map(|_| rng.random_range(-3.0..3.0)).collect();
                let z = fitted.standardiser.transform(&q);
                let theirs = svm.weighted_sum(&ndarray::Array1::from(z.clone())) - svm.rho;
                assert_eq!(
                    ours.decision(&z, d).to_bits(),
                    theirs.to_bits(),
                    "class {c}"
                );
            }
        }
    }

    #[test]
    fn a_stored_svm_predicts_the_same() {
        let x: Vec<Vec<f64>> = (0..40)
            .map(|i| vec![(i % 2) as f64 * 3.0 + (i as f64) / 40.0, 1.0])
            .collect();
        let y: Vec<usize> = (0..40).map(|i| i % 2 * 4).collect();
        let model = SvmModel::fit(&x, &y, 3).unwrap();
        let mut p = Params::new();
        model.put(&mut p, "svm.");
        let back = SvmModel::take(&mut p, "svm.", 2).unwrap();
        assert!(p.is_empty());
        assert_eq!(back.machines, model.machines);
        for q in [[0.5, 1.0], [2.0, 0.0], [3.5, 1.0]] {
            assert_eq!(back.proba(&q), model.proba(&q));
        }
    }
}
