//! A small convolutional network on the normalised glyph image, trained with candle.
//!
//! The study's classifiers see hand-made features, and for ↻ vs ↺ those carry the head's
//! direction only indirectly (where ink sticks out of the loop, which way the contour turns).
//! A convolutional network sees the head itself — its barbs, where it sits on the loop, which
//! way it opens — so it is offered next to the feature classifiers, and the shipped model
//! averages the two (see `hpl_reader::Model`).
//!
//! # Input
//!
//! [`CNN_CHANNELS`] planes of [`CNN_SIDE`]×[`CNN_SIDE`] values in `0..=1`, produced by
//! `hpl_features` from the same normalised glyph every other feature is measured on: the
//! skeleton redrawn with a fixed pen (the shape, whatever the pen) and the glyph as drawn (filled
//! heads, thickness). Both are 2×2 average-pooled from the 64 px canvas.
//!
//! # Architecture and training
//!
//! Three 3×3 convolutions (16, 32, 64 channels, zero padding), each followed by ReLU and 2×2
//! max-pooling, then a 128-unit ReLU layer with dropout [`CNN_DROPOUT`] in training and a
//! 6-way output: about 150 000 weights. Trained (with the `fit` feature) on the cross-entropy
//! loss with candle-nn's AdamW (learning rate [`CNN_LR`], divided by ten for the last third of
//! the epochs, weight decay 1e-4) on mini-batches of [`CNN_BATCH`]. Each epoch every image is
//! shifted by a random whole number of pixels (up to [`CNN_MAX_SHIFT`] each way), so that where
//! a segmentation box cuts a glyph matters less. Weights are initialised from the seeded ChaCha
//! RNG (uniform in `±1/sqrt(fan_in)`, PyTorch's default) and the batch order and shifts come
//! from the same RNG, so training is deterministic on the CPU device.
//!
//! # Inference
//!
//! Plain Rust over the stored `Vec<f32>` weights (about 2.5 M multiply-adds a glyph), so
//! reading a photo needs no candle tensors; a test checks that it agrees with candle's forward
//! pass. The convolutions sum runs of 16 outputs of two output planes in registers over every
//! tap (see `conv3x3`), in the order of the direct loop, so the values are the same to the bit.

use crate::params::{ParamError, Params, invalid};
use hpl_core::SYMBOL_COUNT;

/// Side of the input planes.
pub const CNN_SIDE: usize = 32;
/// Number of input planes.
pub const CNN_CHANNELS: usize = 2;
/// Length of one input image (`CNN_CHANNELS × CNN_SIDE × CNN_SIDE`, plane after plane).
pub const CNN_INPUT_LEN: usize = CNN_CHANNELS * CNN_SIDE * CNN_SIDE;
/// Output channels of the three convolutions.
pub const CNN_CONV_CHANNELS: [usize; 3] = [16, 32, 64];
/// Width of the hidden dense layer.
pub const CNN_HIDDEN: usize = 128;
/// Mini-batch size.
pub const CNN_BATCH: usize = 64;
/// AdamW learning rate (first two thirds of the epochs).
pub const CNN_LR: f64 = 1e-3;
/// Dropout before the output layer, in training only.
pub const CNN_DROPOUT: f32 = 0.3;
/// Largest random shift, in pixels, applied to training images.
pub const CNN_MAX_SHIFT: i64 = 2;
/// Default number of training epochs.
pub const CNN_EPOCHS: usize = 16;

/// One 3×3 convolution with zero padding: `out × in × 3 × 3` weights, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Conv {
    /// Input channels.
    pub channels_in: usize,
    /// Output channels.
    pub channels_out: usize,
    /// Kernel weights, `[out][in][ky][kx]`.
    pub weights: Vec<f32>,
    /// One bias per output channel.
    pub bias: Vec<f32>,
}

/// A fitted network.
#[derive(Debug, Clone, PartialEq)]
pub struct CnnModel {
    /// The convolutions, input first.
    pub convs: Vec<Conv>,
    /// Dense layers, row-major `fan_in × fan_out` like the MLP's.
    pub dense: Vec<crate::mlp::Dense>,
    /// Classes that occurred in training; the others get probability 0.
    pub present: [bool; SYMBOL_COUNT],
}

impl CnnModel {
    /// Output logits for one image ([`CNN_INPUT_LEN`] values; shorter input is zero-padded).
    pub fn logits(&self, image: &[f32]) -> Vec<f32> {
        let mut h: Vec<f32> = image
            .iter()
            .copied()
            .chain(std::iter::repeat(0.0))
            .take(CNN_INPUT_LEN)
            .collect();
        let mut side = CNN_SIDE;
        for conv in &self.convs {
            h = max_pool2(&relu(conv3x3(&h, conv, side)), conv.channels_out, side);
            side /= 2;
        }
        let last = self.dense.len().saturating_sub(1);
        for (l, layer) in self.dense.iter().enumerate() {
            let mut out = layer.bias.clone();
            for (i, &hi) in h.iter().enumerate().take(layer.fan_in) {
                if hi == 0.0 {
                    continue;
                }
                let row = &layer.weights[i * layer.fan_out..(i + 1) * layer.fan_out];
                for (o, &w) in out.iter_mut().zip(row) {
                    *o += hi * w;
                }
            }
            h = if l < last { relu(out) } else { out };
        }
        h
    }

    /// Class probabilities for one image; classes absent from training get 0.
    pub fn predict_proba(&self, image: &[f32]) -> [f64; SYMBOL_COUNT] {
        let logits = self.logits(image);
        let max = logits
            .iter()
            .zip(&self.present)
            .filter(|(_, p)| **p)
            .map(|(&l, _)| l)
            .fold(f32::MIN, f32::max);
        let mut out = [0.0; SYMBOL_COUNT];
        let mut sum = 0.0;
        for k in 0..SYMBOL_COUNT.min(logits.len()) {
            if self.present[k] {
                out[k] = ((logits[k] - max) as f64).exp();
                sum += out[k];
            }
        }
        if sum > 0.0 {
            out.iter_mut().for_each(|p| *p /= sum);
        }
        out
    }

    /// Writes the network under `prefix`: `classes_present`, `conv{k}.weights`
    /// (`out × in × 3 × 3`) and `.bias`, and the dense layers as `dense{k}.`.
    pub fn put_params(&self, p: &mut Params, prefix: &str) {
        p.put_flags(format!("{prefix}classes_present"), &self.present);
        for (k, conv) in self.convs.iter().enumerate() {
            p.put_f32(
                format!("{prefix}conv{k}.weights"),
                vec![conv.channels_out, conv.channels_in, 3, 3],
                conv.weights.clone(),
            );
            p.put_f32(
                format!("{prefix}conv{k}.bias"),
                vec![conv.channels_out],
                conv.bias.clone(),
            );
        }
        crate::mlp::put_layers(p, &format!("{prefix}dense"), &self.dense);
    }

    /// Reads a network [`CnnModel::put_params`] wrote: convolutions from [`CNN_CHANNELS`] inputs, each
    /// taking the one before's outputs, then dense layers from the pooled planes to one output
    /// per class.
    pub fn take_params(p: &mut Params, prefix: &str) -> Result<CnnModel, ParamError> {
        let present = p.take_flags(&format!("{prefix}classes_present"))?;
        let mut convs: Vec<Conv> = Vec::new();
        let mut side = CNN_SIDE;
        while p.contains(&format!("{prefix}conv{}.weights", convs.len())) {
            let name = format!("{prefix}conv{}.weights", convs.len());
            if side < 2 {
                return Err(invalid(
                    &name,
                    "more convolutions than the image has pixels for",
                ));
            }
            let channels_in = convs.last().map_or(CNN_CHANNELS, |c| c.channels_out);
            let (shape, weights) =
                p.take_f32(&name, &[None, Some(channels_in), Some(3), Some(3)])?;
            let channels_out = shape[0];
            let (_, bias) = p.take_f32(
                &format!("{prefix}conv{}.bias", convs.len()),
                &[Some(channels_out)],
            )?;
            convs.push(Conv {
                channels_in,
                channels_out,
                weights,
                bias,
            });
            side /= 2;
        }
        let Some(last) = convs.last() else {
            return Err(ParamError::Missing(format!("{prefix}conv0.weights")));
        };
        let flat = last.channels_out * side * side;
        let dense = crate::mlp::take_layers(p, &format!("{prefix}dense"), flat)?;
        Ok(CnnModel {
            convs,
            dense,
            present,
        })
    }
}

fn relu(mut v: Vec<f32>) -> Vec<f32> {
    v.iter_mut().for_each(|x| *x = x.max(0.0));
    v
}

/// 3×3 convolution with zero padding of `channels_in` planes of `side × side`.
///
/// Done as one matrix product: the input is unfolded into rows of `side²` values, one per
/// (input channel, kernel tap), each the input plane shifted by that tap with zeros outside; an
/// output plane is then its bias plus each row times the row's weight, in the order
/// (channel, ky, kx) — the order of the direct loop, so the sums are the same to the bit. The
/// rows are long and contiguous, so the inner loop vectorises; the direct loop's were the
/// width of a plane minus the edge (8 floats for the last layer) with index arithmetic around
/// each.
fn conv3x3(input: &[f32], conv: &Conv, side: usize) -> Vec<f32> {
    let plane = side * side;
    let taps = conv.channels_in * 9;
    let mut rows = vec![0.0f32; taps * plane];
    for i in 0..conv.channels_in {
        let src = &input[i * plane..(i + 1) * plane];
        for ky in 0..3 {
            for kx in 0..3 {
                let row = &mut rows[(i * 9 + ky * 3 + kx) * plane..][..plane];
                // Output (x, y) reads input (x + kx − 1, y + ky − 1).
                let (dy, dx) = (ky as i64 - 1, kx as i64 - 1);
                let y_range = (0.max(-dy) as usize)..((side as i64).min(side as i64 - dy) as usize);
                let x_lo = 0.max(-dx) as usize;
                let x_hi = (side as i64).min(side as i64 - dx) as usize;
                for y in y_range {
                    let sy = (y as i64 + dy) as usize;
                    let s_row = &src[sy * side..(sy + 1) * side];
                    let d_row = &mut row[y * side..(y + 1) * side];
                    let sx0 = (x_lo as i64 + dx) as usize;
                    d_row[x_lo..x_hi].copy_from_slice(&s_row[sx0..sx0 + (x_hi - x_lo)]);
                }
            }
        }
    }
    let mut out = vec![0.0f32; conv.channels_out * plane];
    // Runs of `LANES` values of two output planes at a time are summed over every tap in
    // registers, then stored: each value gets the same operations in the same order as tap by
    // tap over whole planes (bias, then each tap's product unless its weight is 0), without
    // loading and storing the partial sums at each tap, and each run of a row is loaded once
    // for both outputs.
    let full = plane / LANES * LANES;
    for (g, pair) in out.chunks_mut(2 * plane).enumerate() {
        let (o0, o1) = (2 * g, 2 * g + 1);
        if pair.len() == 2 * plane {
            let (w0, w1) = (
                &conv.weights[o0 * taps..(o0 + 1) * taps],
                &conv.weights[o1 * taps..(o1 + 1) * taps],
            );
            let (d0, d1) = pair.split_at_mut(plane);
            let biases = (conv.bias[o0], conv.bias[o1]);
            // Trained weights are almost never exactly 0; when none is, no test is needed.
            if w0.iter().chain(w1).all(|&w| w != 0.0) {
                pair_runs::<false>(&rows, plane, full, (w0, w1), biases, (d0, d1));
            } else {
                pair_runs::<true>(&rows, plane, full, (w0, w1), biases, (d0, d1));
            }
        }
        // What the runs did not cover (a plane of fewer than `LANES` values, a last odd output
        // plane), tap by tap.
        let from = if pair.len() == 2 * plane { full } else { 0 };
        for (k, dst) in pair.chunks_exact_mut(plane).enumerate() {
            let o = 2 * g + k;
            let dst = &mut dst[from..];
            dst.fill(conv.bias[o]);
            for (&w, row) in conv.weights[o * taps..(o + 1) * taps]
                .iter()
                .zip(rows.chunks_exact(plane))
            {
                if w == 0.0 {
                    continue;
                }
                for (d, &v) in dst.iter_mut().zip(&row[from..]) {
                    *d += w * v;
                }
            }
        }
    }
    out
}

/// The runs of [`conv3x3`] for two output planes: values `0..full` of `d0` and `d1`, from
/// the unfolded `rows` and each output's weights, skipping the taps whose weight is 0 when
/// `SKIP_ZEROS` (the same sums either way, as adding `0 · v` changes nothing but the sign of a
/// zero sum).
#[inline(always)]
fn pair_runs<const SKIP_ZEROS: bool>(
    rows: &[f32],
    plane: usize,
    full: usize,
    (w0, w1): (&[f32], &[f32]),
    (b0, b1): (f32, f32),
    (d0, d1): (&mut [f32], &mut [f32]),
) {
    for at in (0..full).step_by(LANES) {
        let mut a0 = [b0; LANES];
        let mut a1 = [b1; LANES];
        for ((row, &x0), &x1) in rows.chunks_exact(plane).zip(w0).zip(w1) {
            let v: &[f32; LANES] = row[at..at + LANES].try_into().expect("a run");
            if !SKIP_ZEROS || x0 != 0.0 {
                for (a, &v) in a0.iter_mut().zip(v) {
                    *a += x0 * v;
                }
            }
            if !SKIP_ZEROS || x1 != 0.0 {
                for (a, &v) in a1.iter_mut().zip(v) {
                    *a += x1 * v;
                }
            }
        }
        d0[at..at + LANES].copy_from_slice(&a0);
        d1[at..at + LANES].copy_from_slice(&a1);
    }
}

/// Values of an output plane summed together in [`conv3x3`].
const LANES: usize = 16;

/// 2×2 max-pooling of `channels` planes of `side × side` (side even).
fn max_pool2(input: &[f32], channels: usize, side: usize) -> Vec<f32> {
    let half = side / 2;
    let mut out = vec![0.0f32; channels * half * half];
    for c in 0..channels {
        for y in 0..half {
            for x in 0..half {
                let at = |yy: usize, xx: usize| input[c * side * side + yy * side + xx];
                out[c * half * half + y * half + x] = at(2 * y, 2 * x)
                    .max(at(2 * y, 2 * x + 1))
                    .max(at(2 * y + 1, 2 * x))
                    .max(at(2 * y + 1, 2 * x + 1));
            }
        }
    }
    out
}

#[cfg(feature = "fit")]
pub use training::CnnParams;

#[cfg(feature = "fit")]
mod training {
    use super::{
        CNN_BATCH, CNN_CHANNELS, CNN_CONV_CHANNELS, CNN_DROPOUT, CNN_EPOCHS, CNN_HIDDEN,
        CNN_INPUT_LEN, CNN_LR, CNN_MAX_SHIFT, CNN_SIDE, CnnModel, Conv,
    };
    use crate::ClassifyError;
    use candle_core::{DType, Device, Tensor, Var};
    use candle_nn::{AdamW, Optimizer, ParamsAdamW};
    use hpl_core::SYMBOL_COUNT;
    use rand::{RngExt, SeedableRng, seq::SliceRandom};
    use rand_chacha::ChaCha8Rng;

    fn backend(e: candle_core::Error) -> ClassifyError {
        ClassifyError::Backend(format!("cnn: {e}"))
    }

    /// `image` shifted by `(dx, dy)` pixels in every plane, zeros shifted in.
    pub(super) fn shifted(image: &[f32], dx: i64, dy: i64) -> Vec<f32> {
        let s = CNN_SIDE as i64;
        let mut out = vec![0.0; image.len()];
        for c in 0..CNN_CHANNELS {
            let plane = c * CNN_SIDE * CNN_SIDE;
            for y in 0..s {
                let sy = y - dy;
                if !(0..s).contains(&sy) {
                    continue;
                }
                for x in 0..s {
                    let sx = x - dx;
                    if (0..s).contains(&sx) {
                        out[plane + (y * s + x) as usize] = image[plane + (sy * s + sx) as usize];
                    }
                }
            }
        }
        out
    }

    /// Training settings.
    #[derive(Debug, Clone, Copy)]
    pub struct CnnParams {
        /// Passes over the training images.
        pub epochs: usize,
        /// Seed of the initialisation, batch order and shifts.
        pub seed: u64,
    }

    impl Default for CnnParams {
        fn default() -> Self {
            CnnParams {
                epochs: CNN_EPOCHS,
                seed: 1,
            }
        }
    }

    pub(super) struct Vars {
        pub(super) convs: Vec<(Var, Var)>,
        pub(super) dense: Vec<(Var, Var)>,
    }

    impl Vars {
        fn all(&self) -> Vec<Var> {
            self.convs
                .iter()
                .chain(&self.dense)
                .flat_map(|(w, b)| [w.clone(), b.clone()])
                .collect()
        }

        /// Logits for a batch `(n, CNN_CHANNELS, CNN_SIDE, CNN_SIDE)`.
        pub(super) fn forward(
            &self,
            x: &Tensor,
            dropout: Option<f32>,
        ) -> candle_core::Result<Tensor> {
            let mut h = x.clone();
            for (w, b) in &self.convs {
                let c = b.as_tensor().dims1()?;
                h = h
                    .conv2d(w.as_tensor(), 1, 1, 1, 1)?
                    .broadcast_add(&b.as_tensor().reshape((1, c, 1, 1))?)?
                    .relu()?
                    .max_pool2d(2)?;
            }
            h = h.flatten_from(1)?;
            let last = self.dense.len() - 1;
            for (l, (w, b)) in self.dense.iter().enumerate() {
                h = h.matmul(w.as_tensor())?.broadcast_add(b.as_tensor())?;
                if l < last {
                    h = h.relu()?;
                    if let Some(p) = dropout {
                        h = candle_nn::ops::dropout(&h, p)?;
                    }
                }
            }
            Ok(h)
        }
    }

    impl CnnModel {
        /// Fits a network on `images` (each [`CNN_INPUT_LEN`] values) with class indices `labels`;
        /// `progress` is called after every epoch with the epoch number (from 1) and its mean loss.
        pub fn fit(
            images: &[Vec<f32>],
            labels: &[usize],
            params: CnnParams,
            progress: &dyn Fn(usize, f64),
        ) -> Result<CnnModel, ClassifyError> {
            let present =
                crate::validate_rows(images, labels, Some(CNN_INPUT_LEN), |v: f32| v.is_finite())?;
            let dev = Device::Cpu;
            let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
            let mut uniform = |len: usize, fan_in: usize| -> Vec<f32> {
                let bound = 1.0 / (fan_in as f32).sqrt();
                (0..len).map(|_| rng.random_range(-bound..bound)).collect()
            };
            let var = |v: Vec<f32>, shape: &[usize]| -> Result<Var, ClassifyError> {
                let t = Tensor::from_vec(v, shape, &dev).map_err(backend)?;
                Var::from_tensor(&t).map_err(backend)
            };
            let mut convs = Vec::new();
            let mut cin = CNN_CHANNELS;
            for &cout in &CNN_CONV_CHANNELS {
                let fan_in = cin * 9;
                let w = var(uniform(cout * cin * 9, fan_in), &[cout, cin, 3, 3])?;
                let b = var(uniform(cout, fan_in), &[cout])?;
                convs.push((w, b));
                cin = cout;
            }
            let side = CNN_SIDE >> CNN_CONV_CHANNELS.len();
            let flat = cin * side * side;
            let mut dense = Vec::new();
            for (fi, fo) in [(flat, CNN_HIDDEN), (CNN_HIDDEN, SYMBOL_COUNT)] {
                let w = var(uniform(fi * fo, fi), &[fi, fo])?;
                let b = var(uniform(fo, fi), &[fo])?;
                dense.push((w, b));
            }
            let vars = Vars { convs, dense };
            let mut opt = AdamW::new(
                vars.all(),
                ParamsAdamW {
                    lr: CNN_LR,
                    weight_decay: 1e-4,
                    ..Default::default()
                },
            )
            .map_err(backend)?;
            let mut order: Vec<usize> = (0..images.len()).collect();
            let mut rng = ChaCha8Rng::seed_from_u64(params.seed ^ 0x5eed);
            for epoch in 0..params.epochs {
                if epoch == params.epochs * 2 / 3 {
                    opt.set_learning_rate(CNN_LR / 10.0);
                }
                order.shuffle(&mut rng);
                let (mut loss_sum, mut batches) = (0.0, 0usize);
                for batch in order.chunks(CNN_BATCH) {
                    let mut flat = Vec::with_capacity(batch.len() * CNN_INPUT_LEN);
                    for &i in batch {
                        let dx = rng.random_range(-CNN_MAX_SHIFT..=CNN_MAX_SHIFT);
                        let dy = rng.random_range(-CNN_MAX_SHIFT..=CNN_MAX_SHIFT);
                        flat.extend(shifted(&images[i], dx, dy));
                    }
                    let yb: Vec<u32> = batch.iter().map(|&i| labels[i] as u32).collect();
                    let xb = Tensor::from_vec(
                        flat,
                        (batch.len(), CNN_CHANNELS, CNN_SIDE, CNN_SIDE),
                        &dev,
                    )
                    .map_err(backend)?;
                    let yb = Tensor::from_vec(yb, batch.len(), &dev).map_err(backend)?;
                    let logits = vars.forward(&xb, Some(CNN_DROPOUT)).map_err(backend)?;
                    let loss = candle_nn::loss::cross_entropy(&logits, &yb).map_err(backend)?;
                    opt.backward_step(&loss).map_err(backend)?;
                    loss_sum += loss.to_scalar::<f32>().map_err(backend)? as f64;
                    batches += 1;
                }
                progress(epoch + 1, loss_sum / batches.max(1) as f64);
            }
            let to_vec = |v: &Var| -> Result<Vec<f32>, ClassifyError> {
                v.as_tensor()
                    .to_dtype(DType::F32)
                    .and_then(|t| t.flatten_all())
                    .and_then(|t| t.to_vec1::<f32>())
                    .map_err(backend)
            };
            let mut model = CnnModel {
                convs: Vec::new(),
                dense: Vec::new(),
                present,
            };
            let mut cin = CNN_CHANNELS;
            for ((w, b), &cout) in vars.convs.iter().zip(&CNN_CONV_CHANNELS) {
                model.convs.push(Conv {
                    channels_in: cin,
                    channels_out: cout,
                    weights: to_vec(w)?,
                    bias: to_vec(b)?,
                });
                cin = cout;
            }
            for ((w, b), (fi, fo)) in vars
                .dense
                .iter()
                .zip([(flat, CNN_HIDDEN), (CNN_HIDDEN, SYMBOL_COUNT)])
            {
                model.dense.push(crate::mlp::Dense {
                    fan_in: fi,
                    fan_out: fo,
                    weights: to_vec(w)?,
                    bias: to_vec(b)?,
                });
            }
            Ok(model)
        }
    }
}

#[cfg(test)]
mod tests {
    #[cfg(feature = "fit")]
    use super::training::{Vars, shifted};
    use super::*;
    #[cfg(feature = "fit")]
    use candle_core::{Device, Tensor, Var};

    /// The direct loop the unfolded product replaced: the reference it must equal.
    fn conv3x3_direct(input: &[f32], conv: &Conv, side: usize) -> Vec<f32> {
        let plane = side * side;
        let mut out = vec![0.0f32; conv.channels_out * plane];
        for o in 0..conv.channels_out {
            let dst = &mut out[o * plane..(o + 1) * plane];
            dst.iter_mut().for_each(|v| *v = conv.bias[o]);
            for i in 0..conv.channels_in {
                let src = &input[i * plane..(i + 1) * plane];
                let k = &conv.weights
                    [(o * conv.channels_in + i) * 9..(o * conv.channels_in + i + 1) * 9];
                for ky in 0..3 {
                    for kx in 0..3 {
                        let w = k[ky * 3 + kx];
                        if w == 0.0 {
                            continue;
                        }
                        // Output (x, y) reads input (x + kx − 1, y + ky − 1).
                        let (dy, dx) = (ky as i64 - 1, kx as i64 - 1);
                        let y_range =
                            (0.max(-dy) as usize)..((side as i64).min(side as i64 - dy) as usize);
                        let x_range =
                            (0.max(-dx) as usize)..((side as i64).min(side as i64 - dx) as usize);
                        for y in y_range {
                            let sy = (y as i64 + dy) as usize;
                            let d_row = &mut dst[y * side..(y + 1) * side];
                            let s_row = &src[sy * side..(sy + 1) * side];
                            for x in x_range.clone() {
                                d_row[x] += w * s_row[(x as i64 + dx) as usize];
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The unfolded product gives the direct loop's sums to the bit (same order of additions),
    /// with and without weights of 0 (the paths that skip them and that do not), for planes
    /// whose size is not a whole number of runs and an odd number of output planes.
    #[test]
    fn unfolded_convolution_equals_the_direct_loop() {
        for (cin, cout, side, zeros) in [
            (2usize, 16usize, 32usize, true),
            (16, 32, 16, true),
            (32, 64, 8, true),
            (3, 2, 1, true),
            (2, 16, 32, false),
            (32, 64, 8, false),
            (3, 3, 6, false),
            (4, 5, 5, true),
        ] {
            let weights: Vec<f32> = (0..cout * cin * 9)
                .map(|i| {
                    if zeros && i % 11 == 0 {
                        0.0
                    } else {
                        ((i * 37 % 101) as f32 - 50.5) / 77.0
                    }
                })
                .collect();
            let bias: Vec<f32> = (0..cout).map(|o| o as f32 / 10.0 - 0.5).collect();
            let conv = Conv {
                channels_in: cin,
                channels_out: cout,
                weights,
                bias,
            };
            let input: Vec<f32> = (0..cin * side * side)
                .map(|i| ((i * 53 % 97) as f32) / 97.0)
                .collect();
            let a = conv3x3(&input, &conv, side);
            let b = conv3x3_direct(&input, &conv, side);
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.to_bits(), y.to_bits(), "{cin}→{cout} at {side}");
            }
        }
    }

    /// A network of the shipped shape with made-up weights.
    fn made_up_network() -> CnnModel {
        let value = |i: usize| ((i * 37 % 101) as f32 - 50.5) / 500.0;
        let mut convs = Vec::new();
        let mut cin = CNN_CHANNELS;
        for &cout in &CNN_CONV_CHANNELS {
            convs.push(Conv {
                channels_in: cin,
                channels_out: cout,
                weights: (0..cout * cin * 9).map(value).collect(),
                bias: (0..cout).map(value).collect(),
            });
            cin = cout;
        }
        let flat = cin * (CNN_SIDE >> CNN_CONV_CHANNELS.len()).pow(2);
        let dense = [(flat, CNN_HIDDEN), (CNN_HIDDEN, SYMBOL_COUNT)]
            .map(|(fan_in, fan_out)| crate::mlp::Dense {
                fan_in,
                fan_out,
                weights: (0..fan_in * fan_out).map(|i| value(i + 7)).collect(),
                bias: (0..fan_out).map(value).collect(),
            })
            .to_vec();
        CnnModel {
            convs,
            dense,
            present: [true, true, false, true, true, true],
        }
    }

    #[test]
    fn a_stored_network_comes_back_and_a_wrong_one_is_refused() {
        let net = made_up_network();
        let mut p = Params::new();
        net.put_params(&mut p, "cnn.");
        let back = CnnModel::take_params(&mut p.clone(), "cnn.").unwrap();
        assert_eq!(
            (&back.convs, &back.dense, back.present),
            (&net.convs, &net.dense, net.present)
        );
        let image: Vec<f32> = (0..CNN_INPUT_LEN).map(|i| (i % 7) as f32 / 7.0).collect();
        assert_eq!(back.predict_proba(&image), net.predict_proba(&image));
        assert_eq!(back.predict_proba(&image)[2], 0.0);
        // The second convolution's inputs no longer match the first's outputs.
        let (_, w) = p
            .take_f32("cnn.conv1.weights", &[None, None, None, None])
            .unwrap();
        p.put_f32(
            "cnn.conv1.weights",
            vec![32, 8, 3, 3],
            w[..32 * 8 * 9].to_vec(),
        );
        let err = CnnModel::take_params(&mut p, "cnn.").unwrap_err();
        assert!(err.to_string().contains("cnn.conv1.weights"), "{err}");
    }

    #[cfg(feature = "fit")]
    /// Two classes a convolution separates at once: a bar in the top half or in the bottom half.
    fn bars(n: usize) -> (Vec<Vec<f32>>, Vec<usize>) {
        let mut images = Vec::new();
        let mut labels = Vec::new();
        for i in 0..n {
            let mut im = vec![0.0f32; CNN_INPUT_LEN];
            let label = i % 2;
            let y = if label == 0 { 6 + i % 5 } else { 21 + i % 5 };
            let x0 = 4 + (i * 7) % 9;
            for x in x0..x0 + 14 {
                for c in 0..CNN_CHANNELS {
                    im[c * CNN_SIDE * CNN_SIDE + y * CNN_SIDE + x] = 1.0;
                }
            }
            images.push(im);
            labels.push(if label == 0 { 0 } else { 1 });
        }
        (images, labels)
    }

    #[cfg(feature = "fit")]
    #[test]
    fn learns_top_from_bottom_and_masks_absent_classes() {
        let (images, labels) = bars(256);
        let model = CnnModel::fit(
            &images,
            &labels,
            CnnParams { epochs: 6, seed: 3 },
            &|_, _| {},
        )
        .unwrap();
        let (test, truth) = bars(41);
        let right = test
            .iter()
            .zip(&truth)
            .filter(|(im, t)| {
                let p = model.predict_proba(im);
                assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                assert!(p[2..].iter().all(|&q| q == 0.0), "absent classes get {p:?}");
                (if p[1] > p[0] { 1 } else { 0 }) == **t
            })
            .count();
        assert!(right >= 39, "{right}/41 right");
    }

    #[cfg(feature = "fit")]
    #[test]
    fn plain_inference_matches_candle_forward() {
        let (images, labels) = bars(64);
        let model = CnnModel::fit(
            &images,
            &labels,
            CnnParams { epochs: 1, seed: 5 },
            &|_, _| {},
        )
        .unwrap();
        let dev = Device::Cpu;
        let var = |v: &[f32], shape: &[usize]| {
            Var::from_tensor(&Tensor::from_vec(v.to_vec(), shape, &dev).unwrap()).unwrap()
        };
        let vars = Vars {
            convs: model
                .convs
                .iter()
                .map(|c| {
                    (
                        var(&c.weights, &[c.channels_out, c.channels_in, 3, 3]),
                        var(&c.bias, &[c.channels_out]),
                    )
                })
                .collect(),
            dense: model
                .dense
                .iter()
                .map(|d| {
                    (
                        var(&d.weights, &[d.fan_in, d.fan_out]),
                        var(&d.bias, &[d.fan_out]),
                    )
                })
                .collect(),
        };
        let x = Tensor::from_vec(
            images[3].clone(),
            (1, CNN_CHANNELS, CNN_SIDE, CNN_SIDE),
            &dev,
        )
        .unwrap();
        let candle: Vec<f32> = vars
            .forward(&x, None)
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1()
            .unwrap();
        let plain = model.logits(&images[3]);
        for (a, b) in candle.iter().zip(&plain) {
            assert!((a - b).abs() < 1e-4, "candle {candle:?} vs plain {plain:?}");
        }
    }

    #[cfg(feature = "fit")]
    #[test]
    fn shifting_moves_ink_and_fills_zeros() {
        let mut im = vec![0.0f32; CNN_INPUT_LEN];
        im[5 * CNN_SIDE + 5] = 1.0;
        let s = shifted(&im, 2, -1);
        assert_eq!(s[4 * CNN_SIDE + 7], 1.0);
        assert_eq!(s.iter().sum::<f32>(), 1.0);
        assert_eq!(shifted(&im, 40, 0).iter().sum::<f32>(), 0.0);
    }

    #[cfg(feature = "fit")]
    #[test]
    fn bad_training_input_is_refused() {
        let (images, labels) = bars(4);
        let p = CnnParams { epochs: 1, seed: 1 };
        assert!(CnnModel::fit(&[], &[], p, &|_, _| {}).is_err());
        assert!(CnnModel::fit(&images, &labels[..3], p, &|_, _| {}).is_err());
        assert!(CnnModel::fit(&[vec![0.0; 5]], &[0], p, &|_, _| {}).is_err());
        assert!(CnnModel::fit(&images, &[0, 1, 9, 0], p, &|_, _| {}).is_err());
    }
}
