//! Small shared helpers: random draws, hash noise and a homography.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The generator's random number generator.
pub(crate) type Rng = ChaCha8Rng;

/// Uniform draw in `[a, b)` (also fine when `a == b`).
pub(crate) fn uni(rng: &mut Rng, a: f32, b: f32) -> f32 {
    a + (b - a) * rng.random::<f32>()
}

/// Bernoulli draw.
pub(crate) fn chance(rng: &mut Rng, p: f32) -> bool {
    rng.random::<f32>() < p
}

/// Standard normal draw (Box–Muller).
pub(crate) fn normal(rng: &mut Rng) -> f32 {
    let u1 = rng.random::<f32>().max(1e-7);
    let u2 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// Normal draw with the given standard deviation, clamped to `±limit`.
pub(crate) fn clamped_normal(rng: &mut Rng, sd: f32, limit: f32) -> f32 {
    (normal(rng) * sd).clamp(-limit, limit)
}

/// Picks an index with probability proportional to its weight.
pub(crate) fn weighted(rng: &mut Rng, weights: &[f32]) -> usize {
    let total: f32 = weights.iter().sum();
    let mut x = rng.random::<f32>() * total;
    for (i, w) in weights.iter().enumerate() {
        if x < *w {
            return i;
        }
        x -= w;
    }
    weights.len() - 1
}

/// Integer uniform in `[a, b]`.
pub(crate) fn int(rng: &mut Rng, a: usize, b: usize) -> usize {
    rng.random_range(a..=b)
}

/// Derives a well-mixed child seed (SplitMix64 finaliser).
pub(crate) fn mix(seed: u64, salt: u64) -> u64 {
    let mut z = seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hash of a lattice point to `[0, 1)`.
#[inline]
pub(crate) fn hash2(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^= h >> 15;
    (h >> 8) as f32 / 16_777_216.0
}

/// Smooth value noise in `[0, 1)` with unit lattice spacing.
#[inline]
pub(crate) fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let xf = x.floor();
    let yf = y.floor();
    let (ix, iy) = (xf as i32, yf as i32);
    let (fx, fy) = (x - xf, y - yf);
    let sx = fx * fx * (3.0 - 2.0 * fx);
    let sy = fy * fy * (3.0 - 2.0 * fy);
    let a = hash2(ix, iy, seed);
    let b = hash2(ix + 1, iy, seed);
    let c = hash2(ix, iy + 1, seed);
    let d = hash2(ix + 1, iy + 1, seed);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// Fractal (fBm) value noise in roughly `[0, 1)`; `scale` is the size of the coarsest octave.
pub(crate) fn fbm(x: f32, y: f32, scale: f32, octaves: u32, seed: u32) -> f32 {
    let mut sum = 0.0;
    let mut amp = 0.5;
    let mut norm = 0.0;
    let mut f = 1.0 / scale.max(1e-3);
    for o in 0..octaves {
        sum += amp * value_noise(x * f, y * f, seed.wrapping_add(o * 7919));
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

/// A 1-D smooth random function of `t` built from a few sinusoids (low-frequency wobble).
#[derive(Debug, Clone)]
pub(crate) struct Wobble {
    terms: Vec<(f32, f32, f32)>,
}

impl Wobble {
    /// `amp`: total amplitude; frequencies in cycles per unit of `t` from `f0` to `f1`.
    pub(crate) fn new(rng: &mut Rng, amp: f32, f0: f32, f1: f32) -> Wobble {
        let n = int(rng, 2, 3);
        let terms = (0..n)
            .map(|_| {
                (
                    amp * uni(rng, 0.3, 1.0) / n as f32,
                    uni(rng, f0, f1),
                    uni(rng, 0.0, std::f32::consts::TAU),
                )
            })
            .collect();
        Wobble { terms }
    }

    /// Value at `t`.
    pub(crate) fn at(&self, t: f32) -> f32 {
        self.terms
            .iter()
            .map(|(a, f, p)| a * (std::f32::consts::TAU * f * t + p).sin())
            .sum()
    }
}

/// A projective transform of the plane (row-major 3×3).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Homography(pub [f64; 9]);

impl Homography {
    pub(crate) fn identity() -> Homography {
        Homography([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    }

    /// The homography taking each `src[i]` to `dst[i]`; `None` if degenerate.
    pub(crate) fn from_points(src: [(f64, f64); 4], dst: [(f64, f64); 4]) -> Option<Homography> {
        let mut a = [[0.0f64; 9]; 8];
        for i in 0..4 {
            let (x, y) = src[i];
            let (u, v) = dst[i];
            a[2 * i] = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, u];
            a[2 * i + 1] = [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, v];
        }
        // Gaussian elimination with partial pivoting.
        for col in 0..8 {
            let pivot = (col..8).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
            if a[pivot][col].abs() < 1e-12 {
                return None;
            }
            a.swap(col, pivot);
            for row in 0..8 {
                if row != col {
                    let f = a[row][col] / a[col][col];
                    for k in col..9 {
                        a[row][k] -= f * a[col][k];
                    }
                }
            }
        }
        let mut h = [0.0; 9];
        for i in 0..8 {
            h[i] = a[i][8] / a[i][i];
        }
        h[8] = 1.0;
        Some(Homography(h))
    }

    /// Applies the transform to a point.
    #[inline]
    pub(crate) fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let h = &self.0;
        let w = h[6] * x + h[7] * y + h[8];
        let w = if w.abs() < 1e-12 { 1e-12 } else { w };
        (
            (h[0] * x + h[1] * y + h[2]) / w,
            (h[3] * x + h[4] * y + h[5]) / w,
        )
    }

    /// The inverse transform.
    pub(crate) fn inverse(&self) -> Option<Homography> {
        let m = &self.0;
        let c00 = m[4] * m[8] - m[5] * m[7];
        let c01 = m[5] * m[6] - m[3] * m[8];
        let c02 = m[3] * m[7] - m[4] * m[6];
        let det = m[0] * c00 + m[1] * c01 + m[2] * c02;
        if det.abs() < 1e-15 {
            return None;
        }
        let inv = [
            c00 / det,
            (m[2] * m[7] - m[1] * m[8]) / det,
            (m[1] * m[5] - m[2] * m[4]) / det,
            c01 / det,
            (m[0] * m[8] - m[2] * m[6]) / det,
            (m[2] * m[3] - m[0] * m[5]) / det,
            c02 / det,
            (m[1] * m[6] - m[0] * m[7]) / det,
            (m[0] * m[4] - m[1] * m[3]) / det,
        ];
        Some(Homography(inv))
    }

    /// Local linear scale (square root of the Jacobian determinant) at a point.
    pub(crate) fn local_scale(&self, x: f64, y: f64) -> f64 {
        let (ax, ay) = self.apply(x, y);
        let (bx, by) = self.apply(x + 1.0, y);
        let (cx, cy) = self.apply(x, y + 1.0);
        ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)).abs().sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn homography_maps_corners_and_inverts() {
        let src = [(0.0, 0.0), (100.0, 0.0), (100.0, 80.0), (0.0, 80.0)];
        let dst = [(5.0, 3.0), (96.0, 8.0), (102.0, 77.0), (-2.0, 85.0)];
        let h = Homography::from_points(src, dst).unwrap();
        for i in 0..4 {
            let (u, v) = h.apply(src[i].0, src[i].1);
            assert!((u - dst[i].0).abs() < 1e-6 && (v - dst[i].1).abs() < 1e-6);
        }
        let inv = h.inverse().unwrap();
        let (x, y) = inv.apply(dst[2].0, dst[2].1);
        assert!((x - 100.0).abs() < 1e-6 && (y - 80.0).abs() < 1e-6);
    }

    #[test]
    fn noise_is_bounded() {
        for i in 0..1000 {
            let v = fbm(i as f32 * 0.37, i as f32 * 0.11, 8.0, 3, 7);
            assert!((0.0..1.0).contains(&v));
        }
    }
}
