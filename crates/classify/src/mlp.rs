//! Multi-layer perceptron trained with candle.
//!
//! Architecture `d → 128 → 64 → 6`, ReLU, softmax output, trained on standardised features by
//! candle-nn's AdamW (learning rate 0.01 as in the study, weight decay 0.01) on the
//! cross-entropy loss, [`MLP_EPOCHS`] epochs of mini-batches of [`MLP_BATCH`] rows. Weights are
//! initialised from the seeded ChaCha RNG (uniform in `±1/sqrt(fan_in)`, PyTorch's `Linear`
//! default) and put into candle `Var`s with `Tensor::from_vec`, and the batch order is shuffled
//! with the same RNG, so training is deterministic on the CPU device. The trained weights are
//! kept as plain `Vec<f32>` (row-major `fan_in × fan_out`) and inference is plain matrix
//! multiplication, with no candle tensors. Classes absent from training are masked out of the
//! softmax by the caller.

use crate::params::{ParamError, Params, invalid};
use crate::standardise::Standardiser;
use hpl_core::SYMBOL_COUNT;

/// Hidden layer widths.
pub const MLP_HIDDEN: [usize; 2] = [128, 64];
/// Training epochs.
pub const MLP_EPOCHS: usize = 150;
/// Mini-batch size.
pub const MLP_BATCH: usize = 64;
/// AdamW learning rate.
pub const MLP_LR: f64 = 0.01;

/// One dense layer: `y = x W + b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    /// Input width.
    pub fan_in: usize,
    /// Output width.
    pub fan_out: usize,
    /// Row-major `fan_in × fan_out` weights.
    pub weights: Vec<f32>,
    /// Biases.
    pub bias: Vec<f32>,
}

/// A fitted MLP.
#[derive(Debug, Clone)]
pub struct MlpModel {
    /// Feature scaling fitted on the training rows.
    pub standardiser: Standardiser,
    /// Layers, input to output; ReLU between them.
    pub layers: Vec<Dense>,
}

impl Dense {
    /// Writes the layer as `{prefix}weights` (`fan_in × fan_out`) and `{prefix}bias`.
    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        p.put_f32(
            format!("{prefix}weights"),
            vec![self.fan_in, self.fan_out],
            self.weights.clone(),
        );
        p.put_f32(
            format!("{prefix}bias"),
            vec![self.fan_out],
            self.bias.clone(),
        );
    }

    /// Reads a layer [`Dense::put`] wrote, taking `fan_in` inputs.
    pub(crate) fn take(p: &mut Params, prefix: &str, fan_in: usize) -> Result<Dense, ParamError> {
        let (shape, weights) = p.take_f32(&format!("{prefix}weights"), &[Some(fan_in), None])?;
        let fan_out = shape[1];
        let (_, bias) = p.take_f32(&format!("{prefix}bias"), &[Some(fan_out)])?;
        Ok(Dense {
            fan_in,
            fan_out,
            weights,
            bias,
        })
    }
}

/// Writes layers as `{prefix}0.`, `{prefix}1.`, …
pub(crate) fn put_layers(p: &mut Params, prefix: &str, layers: &[Dense]) {
    for (k, layer) in layers.iter().enumerate() {
        layer.put(p, &format!("{prefix}{k}."));
    }
}

/// Reads the layers [`put_layers`] wrote, the first taking `fan_in` inputs, each the one before's
/// outputs, and the last giving one output per class.
pub(crate) fn take_layers(
    p: &mut Params,
    prefix: &str,
    fan_in: usize,
) -> Result<Vec<Dense>, ParamError> {
    let mut layers: Vec<Dense> = Vec::new();
    while p.contains(&format!("{prefix}{}.weights", layers.len())) {
        let inputs = layers.last().map_or(fan_in, |l| l.fan_out);
        layers.push(Dense::take(
            p,
            &format!("{prefix}{}.", layers.len()),
            inputs,
        )?);
    }
    match layers.last() {
        Some(last) if last.fan_out == SYMBOL_COUNT => Ok(layers),
        Some(last) => Err(invalid(
            &format!("{prefix}{}.weights", layers.len() - 1),
            format!(
                "{} outputs, expected one per class ({SYMBOL_COUNT})",
                last.fan_out
            ),
        )),
        None => Err(ParamError::Missing(format!("{prefix}0.weights"))),
    }
}

impl MlpModel {
    /// Output logits for one raw (unstandardised) feature vector.
    pub fn logits(&self, x: &[f64]) -> Vec<f64> {
        let mut h: Vec<f64> = self.standardiser.transform(x);
        for (l, layer) in self.layers.iter().enumerate() {
            let mut out: Vec<f64> = layer.bias.iter().map(|&b| b as f64).collect();
            for (i, &hi) in h.iter().enumerate() {
                let row = &layer.weights[i * layer.fan_out..(i + 1) * layer.fan_out];
                for (o, &w) in out.iter_mut().zip(row) {
                    *o += hi * w as f64;
                }
            }
            if l + 1 < self.layers.len() {
                out.iter_mut().for_each(|v| *v = v.max(0.0));
            }
            h = out;
        }
        h
    }

    pub(crate) fn proba(&self, x: &[f64]) -> [f64; SYMBOL_COUNT] {
        let p = crate::svm::softmax(&self.logits(x), 1.0);
        let mut out = [0.0; SYMBOL_COUNT];
        out.copy_from_slice(&p[..SYMBOL_COUNT]);
        out
    }

    pub(crate) fn put(&self, p: &mut Params, prefix: &str) {
        self.standardiser.put(p, &format!("{prefix}standardiser."));
        put_layers(p, &format!("{prefix}layer"), &self.layers);
    }

    pub(crate) fn take(p: &mut Params, prefix: &str, d: usize) -> Result<Self, ParamError> {
        Ok(MlpModel {
            standardiser: Standardiser::take(p, &format!("{prefix}standardiser."), d)?,
            layers: take_layers(p, &format!("{prefix}layer"), d)?,
        })
    }
}

#[cfg(feature = "fit")]
mod training {
    use super::{Dense, MLP_BATCH, MLP_HIDDEN, MLP_LR, MlpModel};
    use crate::ClassifyError;
    use crate::standardise::Standardiser;
    use candle_core::{DType, Device, Tensor, Var};
    use candle_nn::{AdamW, Optimizer, ParamsAdamW};
    use hpl_core::SYMBOL_COUNT;
    use rand::{RngExt, SeedableRng, seq::SliceRandom};
    use rand_chacha::ChaCha8Rng;

    fn backend(e: candle_core::Error) -> ClassifyError {
        ClassifyError::Backend(format!("mlp: {e}"))
    }

    impl MlpModel {
        pub(crate) fn fit(
            x: &[Vec<f64>],
            y: &[usize],
            seed: u64,
            epochs: usize,
        ) -> Result<Self, ClassifyError> {
            let dev = Device::Cpu;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let standardiser = Standardiser::fit(x);
            let d = standardiser.dim();
            let z: Vec<Vec<f32>> = x
                .iter()
                .map(|r| {
                    standardiser
                        .transform(r)
                        .into_iter()
                        .map(|v| v as f32)
                        .collect()
                })
                .collect();
            let widths: Vec<usize> = std::iter::once(d)
                .chain(MLP_HIDDEN)
                .chain(std::iter::once(SYMBOL_COUNT))
                .collect();
            let mut vars = Vec::new();
            for w in widths.windows(2) {
                let (fi, fo) = (w[0], w[1]);
                let bound = 1.0 / (fi as f32).sqrt();
                let mut init = |len: usize| -> Vec<f32> {
                    (0..len).map(|_| rng.random_range(-bound..bound)).collect()
                };
                let wt = Tensor::from_vec(init(fi * fo), (fi, fo), &dev).map_err(backend)?;
                let bt = Tensor::from_vec(init(fo), fo, &dev).map_err(backend)?;
                vars.push(Var::from_tensor(&wt).map_err(backend)?);
                vars.push(Var::from_tensor(&bt).map_err(backend)?);
            }
            let params = ParamsAdamW {
                lr: MLP_LR,
                weight_decay: 1e-2,
                ..Default::default()
            };
            let mut opt = AdamW::new(vars.clone(), params).map_err(backend)?;
            let mut order: Vec<usize> = (0..x.len()).collect();
            for _ in 0..epochs {
                order.shuffle(&mut rng);
                for batch in order.chunks(MLP_BATCH) {
                    let flat: Vec<f32> = batch.iter().flat_map(|&i| z[i].iter().copied()).collect();
                    let xb = Tensor::from_vec(flat, (batch.len(), d), &dev).map_err(backend)?;
                    let yb: Vec<u32> = batch.iter().map(|&i| y[i] as u32).collect();
                    let yb = Tensor::from_vec(yb, batch.len(), &dev).map_err(backend)?;
                    let mut h = xb;
                    let n_layers = vars.len() / 2;
                    for (l, pair) in vars.chunks(2).enumerate() {
                        h = h
                            .matmul(pair[0].as_tensor())
                            .and_then(|t| t.broadcast_add(pair[1].as_tensor()))
                            .map_err(backend)?;
                        if l + 1 < n_layers {
                            h = h.relu().map_err(backend)?;
                        }
                    }
                    let loss = candle_nn::loss::cross_entropy(&h, &yb).map_err(backend)?;
                    opt.backward_step(&loss).map_err(backend)?;
                }
            }
            let mut layers = Vec::new();
            for (pair, w) in vars.chunks(2).zip(widths.windows(2)) {
                let weights = pair[0]
                    .as_tensor()
                    .to_dtype(DType::F32)
                    .and_then(|t| t.flatten_all())
                    .and_then(|t| t.to_vec1::<f32>())
                    .map_err(backend)?;
                let bias = pair[1].as_tensor().to_vec1::<f32>().map_err(backend)?;
                layers.push(Dense {
                    fan_in: w[0],
                    fan_out: w[1],
                    weights,
                    bias,
                });
            }
            Ok(MlpModel {
                standardiser,
                layers,
            })
        }
    }
}
