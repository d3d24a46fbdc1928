//! The inverse DCT at 8, 4, 2 or 1 output pixels per block side.
//!
//! Scaling in the DCT domain: an `n`×`n` block of output (`n` = 8 / scale) is the `n`-point
//! inverse DCT of the block's lowest `n`×`n` coefficients, scaled by `n / 8`. With the 8-point
//! basis `C(u)/2 · cos((2x+1)uπ/16)`, the same form with `2n` in place of 16 carries that scale
//! already: `f(x, y) = Σ_u Σ_v T(x,u) T(y,v) F(u,v)` with `T(x,u) = C(u)/2 · cos((2x+1)uπ/2n)`.
//! For `n` = 1 that is `F(0,0) / 8`, the block's mean. It is done in two separable passes in
//! `f32`: for `n` = 4 and 2 (the sizes photos are read at) by the even/odd butterflies of the
//! 4- and 2-point transforms (6 and 2 multiplications instead of 16 and 4), for `n` = 8 with the
//! basis tabulated (used only for small pictures, read at full size); a block with no AC
//! coefficient in its kept part is filled with its mean straight away (most chroma blocks of a
//! photo of paper, and many luma blocks).
//! Each output is rounded and clamped to 0–255 after adding the level shift of 128.

/// The inverse transform for one output size.
#[derive(Debug, Clone)]
pub(crate) struct Basis {
    n: usize,
}

impl Basis {
    /// The transform for `n` output pixels per side (1, 2, 4 or 8).
    pub(crate) fn new(n: usize) -> Basis {
        assert!(matches!(n, 1 | 2 | 4 | 8), "output size {n}");
        Basis { n }
    }

    /// Output pixels per block side.
    pub(crate) fn n(&self) -> usize {
        self.n
    }

    /// Writes the block whose kept coefficients are `coef` (natural order, `n`×`n`, row = vertical
    /// frequency) into `out` at `stride`. `ac` says whether any AC coefficient is non-zero.
    #[inline]
    pub(crate) fn block(&self, coef: &[i32; 64], ac: bool, out: &mut [u8], stride: usize) {
        let n = self.n;
        if !ac {
            let v = clamp(coef[0] as f32 / 8.0);
            for row in out.chunks_mut(stride).take(n) {
                row[..n].fill(v);
            }
            return;
        }
        match n {
            8 => block8(coef, out, stride),
            4 => block4(coef, out, stride),
            2 => block2(coef, out, stride),
            _ => {
                let v = clamp(coef[0] as f32 / 8.0);
                out[0] = v;
            }
        }
    }
}

/// 1/(2√2), cos(π/8)/2 and cos(3π/8)/2: the 4-point basis values.
const K0: f32 = 0.353_553_39;
const K1: f32 = 0.461_939_77;
const K3: f32 = 0.191_341_72;

/// The 4-point inverse transform: `f(x) = Σ_u C(u)/2 · cos((2x+1)uπ/8) F(u)`.
#[inline(always)]
fn idct4(f: [f32; 4]) -> [f32; 4] {
    let e0 = (f[0] + f[2]) * K0;
    let e1 = (f[0] - f[2]) * K0;
    let o0 = f[1] * K1 + f[3] * K3;
    let o1 = f[1] * K3 - f[3] * K1;
    [e0 + o0, e1 + o1, e1 - o1, e0 - o0]
}

fn block4(coef: &[i32; 64], out: &mut [u8], stride: usize) {
    let mut tmp = [[0f32; 4]; 4];
    for (v, t) in tmp.iter_mut().enumerate() {
        let f = &coef[v * 4..v * 4 + 4];
        *t = idct4([f[0] as f32, f[1] as f32, f[2] as f32, f[3] as f32]);
    }
    let mut cols = [[0f32; 4]; 4];
    for (x, c) in cols.iter_mut().enumerate() {
        *c = idct4([tmp[0][x], tmp[1][x], tmp[2][x], tmp[3][x]]);
    }
    for (y, row) in out.chunks_mut(stride).take(4).enumerate() {
        for x in 0..4 {
            row[x] = clamp(cols[x][y]);
        }
    }
}

/// `C(u)/2 · cos((2x+1)uπ/16)` for odd `u` = 1, 3, 5, 7 (columns) and `x` = 0–3 (rows).
const ODD8: [[f32; 4]; 4] = {
    // cos(kπ/16)/2 for k = 1, 3, 5, 7 and their signs, written out from the definition.
    const C1: f32 = 0.490_392_64;
    const C3: f32 = 0.415_734_8;
    const C5: f32 = 0.277_785_12;
    const C7: f32 = 0.097_545_16;
    [
        [C1, C3, C5, C7],
        [C3, -C7, -C1, -C5],
        [C5, -C1, C7, C3],
        [C7, -C5, C3, -C1],
    ]
};

/// The 8-point inverse transform: its even half is the 4-point transform of the even
/// coefficients, mirrored; its odd half a 4×4 product, mirrored with the sign changed.
#[inline(always)]
fn idct8(f: [f32; 8]) -> [f32; 8] {
    let e = idct4([f[0], f[2], f[4], f[6]]);
    let mut out = [0f32; 8];
    for x in 0..4 {
        let k = &ODD8[x];
        let o = k[0] * f[1] + k[1] * f[3] + k[2] * f[5] + k[3] * f[7];
        out[x] = e[x] + o;
        out[7 - x] = e[x] - o;
    }
    out
}

fn block8(coef: &[i32; 64], out: &mut [u8], stride: usize) {
    let mut tmp = [[0f32; 8]; 8];
    for (v, t) in tmp.iter_mut().enumerate() {
        let f = &coef[v * 8..v * 8 + 8];
        if f.iter().all(|&c| c == 0) {
            continue;
        }
        *t = idct8(std::array::from_fn(|u| f[u] as f32));
    }
    let mut cols = [[0f32; 8]; 8];
    for (x, c) in cols.iter_mut().enumerate() {
        *c = idct8(std::array::from_fn(|v| tmp[v][x]));
    }
    for (y, row) in out.chunks_mut(stride).take(8).enumerate() {
        for x in 0..8 {
            row[x] = clamp(cols[x][y]);
        }
    }
}

fn block2(coef: &[i32; 64], out: &mut [u8], stride: usize) {
    let [top, bottom] = pixels2([coef[0], coef[1], coef[2], coef[3]], true);
    out[..2].copy_from_slice(&top);
    out[stride..stride + 2].copy_from_slice(&bottom);
}

/// The 2×2 output of a block's dequantised corner `[F00, F01, F10, F11]` (what
/// [`Basis::block`] writes at `n` = 2, given `ac` as it is given), as two rows.
#[inline(always)]
pub(crate) fn pixels2(coef: [i32; 4], ac: bool) -> [[u8; 2]; 2] {
    if !ac {
        let v = clamp(coef[0] as f32 / 8.0);
        return [[v; 2]; 2];
    }
    let (a, b, c, d) = (
        coef[0] as f32,
        coef[1] as f32,
        coef[2] as f32,
        coef[3] as f32,
    );
    // Rows, then columns, of the 2-point transform (K0 · (F0 ± F1)).
    let (r0, r1) = ((a + b) * K0, (a - b) * K0);
    let (s0, s1) = ((c + d) * K0, (c - d) * K0);
    let top = [clamp((r0 + s0) * K0), clamp((r1 + s1) * K0)];
    let bottom = [clamp((r0 - s0) * K0), clamp((r1 - s1) * K0)];
    [top, bottom]
}

#[inline(always)]
fn clamp(v: f32) -> u8 {
    (v + 128.5).clamp(0.0, 255.0) as u8
}

#[cfg(test)]
mod tests {
    use super::Basis;

    /// `C(u)/2 · cos((2x+1)uπ/2n)` at `t[x * n + u]`.
    fn table(n: usize) -> Vec<f64> {
        let mut t = vec![0f64; n * n];
        for x in 0..n {
            for u in 0..n {
                let c = if u == 0 {
                    std::f64::consts::FRAC_1_SQRT_2
                } else {
                    1.0
                };
                let angle = (2 * x + 1) as f64 * u as f64 * std::f64::consts::PI / (2 * n) as f64;
                t[x * n + u] = c / 2.0 * angle.cos();
            }
        }
        t
    }

    /// The 8-point inverse DCT written out, for reference.
    fn naive8(coef: &[i32; 64]) -> [f64; 64] {
        let c = |u: usize| {
            if u == 0 {
                std::f64::consts::FRAC_1_SQRT_2
            } else {
                1.0
            }
        };
        let mut out = [0f64; 64];
        for y in 0..8 {
            for x in 0..8 {
                let mut s = 0.0;
                for v in 0..8 {
                    for u in 0..8 {
                        s += c(u)
                            * c(v)
                            * coef[v * 8 + u] as f64
                            * (((2 * x + 1) * u) as f64 * std::f64::consts::PI / 16.0).cos()
                            * (((2 * y + 1) * v) as f64 * std::f64::consts::PI / 16.0).cos();
                    }
                }
                out[y * 8 + x] = s / 4.0 + 128.0;
            }
        }
        out
    }

    #[test]
    fn full_size_matches_the_definition() {
        let mut coef = [0i32; 64];
        for (i, c) in coef.iter_mut().enumerate() {
            *c = ((i * 37) % 23) as i32 - 11;
        }
        coef[0] = 300;
        let mut out = [0u8; 64];
        Basis::new(8).block(&coef, true, &mut out, 8);
        for (got, want) in out.iter().zip(naive8(&coef)) {
            assert!(
                (*got as f64 - want.clamp(0.0, 255.0)).abs() <= 0.51,
                "{got} vs {want}"
            );
        }
    }

    /// The butterflies agree with the tabulated basis.
    #[test]
    fn butterflies_match_the_tabulated_basis() {
        for n in [2usize, 4, 8] {
            let basis = Basis::new(n);
            let t = table(n);
            let mut coef = [0i32; 64];
            for (i, c) in coef.iter_mut().take(n * n).enumerate() {
                *c = ((i * 53) % 41) as i32 - 20;
            }
            coef[0] = -100;
            let mut fast = [0u8; 64];
            basis.block(&coef, true, &mut fast, n);
            // The tabulated sum, written out.
            for y in 0..n {
                for x in 0..n {
                    let mut s = 0f64;
                    for v in 0..n {
                        for u in 0..n {
                            s += t[x * n + u] * t[y * n + v] * coef[v * n + u] as f64;
                        }
                    }
                    let want = (s + 128.0).clamp(0.0, 255.0);
                    let got = fast[y * n + x] as f64;
                    assert!(
                        (got - want).abs() <= 0.51,
                        "n {n} ({x},{y}): {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn one_pixel_is_the_block_mean() {
        // A block of the full-size IDCT averaged over its 64 pixels is F(0,0)/8 + 128.
        let mut coef = [0i32; 64];
        coef[0] = -240;
        let mut out = [0u8; 1];
        Basis::new(1).block(&coef, false, &mut out, 1);
        assert_eq!(out[0], 98);
    }

    #[test]
    fn half_size_of_a_smooth_ramp_is_its_two_by_two_means() {
        // Only F(0,1): a horizontal cosine; at n = 4 the four columns follow the 4-point basis,
        // close to the means of pixel pairs of the full-size block.
        let mut coef8 = [0i32; 64];
        coef8[1] = 200;
        let full = naive8(&coef8);
        let mut coef4 = [0i32; 64];
        coef4[1] = 200;
        let mut out = [0u8; 16];
        Basis::new(4).block(&coef4, true, &mut out, 4);
        for x in 0..4 {
            let mean = (full[2 * x] + full[2 * x + 1]) / 2.0;
            assert!((out[x] as f64 - mean).abs() < 3.0, "{} vs {mean}", out[x]);
        }
    }
}
