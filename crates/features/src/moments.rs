//! Image moments: raw, central and normalised moments, Hu's seven invariants and Flusser-style
//! complex-moment invariants (imageproc has none of these).
//!
//! Moments are accumulated in one pass as raw moments `m_pq` (coordinates relative to the first
//! pixel, which keeps the sums small) and converted to central moments `mu_pq` by binomial
//! expansion, up to order 4. Normalised moments are `eta_pq = mu_pq / mu_00^(1 + (p+q)/2)`
//! (scale invariant).
//!
//! Direction matters for HPL, so beyond the classic (rotation- and mirror-invariant) Hu moments
//! this module exposes invariants whose **sign** flips under mirroring: Hu's 7th invariant and
//! the imaginary parts of the complex-moment products `c20·c12²`, `c30·c12³` and `c31·c12²`,
//! where `c_pq = Σ (x + iy)^p (x − iy)^q` over central coordinates. A rotation by θ multiplies
//! `c_pq` by `e^{i(p−q)θ}`, so each product is rotation invariant, and a mirror conjugates it.
//! These are what separate ↻ from ↺ whatever angle the loop was started at.

/// Central moments of a set of unit-mass pixels, up to order 4.
#[derive(Debug, Clone, PartialEq)]
pub struct Moments {
    /// Mass (pixel count).
    pub m00: f64,
    /// Centroid x.
    pub cx: f64,
    /// Centroid y.
    pub cy: f64,
    /// Central moments `mu[p][q]` for `p + q ≤ 4` (others are 0).
    pub mu: [[f64; 5]; 5],
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl Moments {
    /// Moments of the given pixel coordinates (each pixel has mass 1).
    #[allow(clippy::needless_range_loop)] // p, q, a, b are moment orders, not just indices
    pub fn from_pixels(pixels: impl IntoIterator<Item = (f64, f64)>) -> Moments {
        let mut m = [[0.0f64; 5]; 5];
        let mut origin: Option<(f64, f64)> = None;
        for (x, y) in pixels {
            let (ox, oy) = *origin.get_or_insert((x, y));
            let (dx, dy) = (x - ox, y - oy);
            let mut xp = 1.0;
            for row in m.iter_mut() {
                let mut yq = 1.0;
                for v in row.iter_mut() {
                    *v += xp * yq;
                    yq *= dy;
                }
                xp *= dx;
            }
        }
        let (ox, oy) = origin.unwrap_or((0.0, 0.0));
        let m00 = m[0][0];
        if m00 == 0.0 {
            return Moments {
                m00: 0.0,
                cx: 0.0,
                cy: 0.0,
                mu: [[0.0; 5]; 5],
            };
        }
        let (ax, ay) = (m[1][0] / m00, m[0][1] / m00);
        let mut mu = [[0.0f64; 5]; 5];
        for p in 0..5 {
            for q in 0..5 - p {
                let mut s = 0.0;
                for a in 0..=p {
                    for b in 0..=q {
                        s += binomial(p, a)
                            * binomial(q, b)
                            * (-ax).powi((p - a) as i32)
                            * (-ay).powi((q - b) as i32)
                            * m[a][b];
                    }
                }
                mu[p][q] = s;
            }
        }
        mu[1][0] = 0.0;
        mu[0][1] = 0.0;
        Moments {
            m00,
            cx: ox + ax,
            cy: oy + ay,
            mu,
        }
    }

    /// Normalised central moment `eta_pq` (0 for an empty set or `p + q > 4`).
    pub fn eta(&self, p: usize, q: usize) -> f64 {
        if self.m00 <= 0.0 || p + q > 4 {
            return 0.0;
        }
        let v = self.mu[p][q] / self.m00.powf(1.0 + (p + q) as f64 / 2.0);
        if v.is_finite() { v } else { 0.0 }
    }

    /// Hu's seven invariants (rotation, scale and translation invariant; the 7th changes sign
    /// under mirroring).
    pub fn hu(&self) -> [f64; 7] {
        let (n20, n02, n11) = (self.eta(2, 0), self.eta(0, 2), self.eta(1, 1));
        let (n30, n03, n21, n12) = (
            self.eta(3, 0),
            self.eta(0, 3),
            self.eta(2, 1),
            self.eta(1, 2),
        );
        let a = n30 + n12;
        let b = n21 + n03;
        let c = n30 - 3.0 * n12;
        let d = 3.0 * n21 - n03;
        [
            n20 + n02,
            (n20 - n02).powi(2) + 4.0 * n11 * n11,
            c * c + d * d,
            a * a + b * b,
            c * a * (a * a - 3.0 * b * b) + d * b * (3.0 * a * a - b * b),
            (n20 - n02) * (a * a - b * b) + 4.0 * n11 * a * b,
            d * a * (a * a - 3.0 * b * b) - c * b * (3.0 * a * a - b * b),
        ]
    }

    /// Normalised complex moment `c_pq = Σ (x+iy)^p (x−iy)^q / mu00^(1+(p+q)/2)` as `(re, im)`,
    /// for `p + q ≤ 4`.
    pub fn complex(&self, p: usize, q: usize) -> (f64, f64) {
        if p + q > 4 {
            return (0.0, 0.0);
        }
        // (x+iy)^p (x−iy)^q = Σ_j Σ_k C(p,j) C(q,k) x^(p+q−j−k) y^(j+k) i^j (−i)^k
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..=p {
            for k in 0..=q {
                let coef = binomial(p, j) * binomial(q, k);
                // i^j (−i)^k = i^(j + 3k)
                let (ur, ui) = match (j + 3 * k) % 4 {
                    0 => (1.0, 0.0),
                    1 => (0.0, 1.0),
                    2 => (-1.0, 0.0),
                    _ => (0.0, -1.0),
                };
                let e = self.eta(p + q - j - k, j + k);
                re += coef * ur * e;
                im += coef * ui * e;
            }
        }
        (re, im)
    }
}

/// Complex product.
pub(crate) fn cmul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// The three mirror-sign-flipping complex invariants `c20·c12²`, `c30·c12³`, `c31·c12²`, as
/// `(re, im)` pairs (compressed to one factor's scale by [`crate::normalise::signed_root`]-style
/// magnitude roots).
pub(crate) fn chiral_invariants(m: &Moments) -> [(f64, f64); 3] {
    let c12 = m.complex(1, 2);
    let c12_2 = cmul(c12, c12);
    let products = [
        (cmul(m.complex(2, 0), c12_2), 3),
        (cmul(m.complex(3, 0), cmul(c12_2, c12)), 4),
        (cmul(m.complex(3, 1), c12_2), 3),
    ];
    products.map(|(z, k)| compress(z, k))
}

/// Keeps the phase of `z` and replaces its magnitude `r` by `r^(1/k)`.
pub(crate) fn compress(z: (f64, f64), k: i32) -> (f64, f64) {
    let r = (z.0 * z.0 + z.1 * z.1).sqrt();
    if !r.is_finite() || r <= 0.0 {
        return (0.0, 0.0);
    }
    let s = r.powf(1.0 / k as f64) / r;
    (z.0 * s, z.1 * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn naive_mu(px: &[(f64, f64)], p: i32, q: i32) -> f64 {
        let n = px.len() as f64;
        let cx = px.iter().map(|a| a.0).sum::<f64>() / n;
        let cy = px.iter().map(|a| a.1).sum::<f64>() / n;
        px.iter()
            .map(|&(x, y)| (x - cx).powi(p) * (y - cy).powi(q))
            .sum()
    }

    fn chiral_shape() -> Vec<(f64, f64)> {
        // An "F"-like shape: no symmetry at all.
        let mut px = Vec::new();
        for y in 0..20 {
            for x in 0..4 {
                px.push((x as f64, y as f64));
            }
        }
        for y in 0..3 {
            for x in 4..14 {
                px.push((x as f64, y as f64));
            }
        }
        for y in 8..11 {
            for x in 4..10 {
                px.push((x as f64, y as f64));
            }
        }
        px
    }

    #[test]
    fn hu_invariant_under_rotation_and_scaling_and_hu7_flips_under_mirror() {
        let px = chiral_shape();
        let base = Moments::from_pixels(px.iter().copied()).hu();
        let rot = Moments::from_pixels(px.iter().map(|&(x, y)| (-y, x))).hu();
        let scaled = Moments::from_pixels(px.iter().flat_map(|&(x, y)| {
            [
                (0.0, 0.0),
                (1.0, 0.0),
                (0.0, 1.0),
                (1.0, 1.0),
                (2.0, 0.0),
                (2.0, 1.0),
                (0.0, 2.0),
                (1.0, 2.0),
                (2.0, 2.0),
            ]
            .map(|(dx, dy)| (3.0 * x + dx, 3.0 * y + dy))
        }))
        .hu();
        let mirror = Moments::from_pixels(px.iter().map(|&(x, y)| (-x, y))).hu();
        for i in 0..7 {
            assert!(
                (base[i] - rot[i]).abs() <= 1e-9 * base[i].abs().max(1e-12),
                "rot hu{}",
                i + 1
            );
            assert!(
                (base[i] - scaled[i]).abs() <= 0.05 * base[i].abs() + 1e-9,
                "scale hu{}: {} vs {}",
                i + 1,
                base[i],
                scaled[i]
            );
        }
        for i in 0..6 {
            assert!((base[i] - mirror[i]).abs() <= 1e-9 * base[i].abs().max(1e-12));
        }
        assert!(base[6].abs() > 1e-6, "hu7 {}", base[6]);
        assert!((base[6] + mirror[6]).abs() <= 1e-9 * base[6].abs());
    }

    #[test]
    fn chiral_invariants_rotate_freely_and_flip_under_mirror() {
        let px = chiral_shape();
        let m = Moments::from_pixels(px.iter().copied());
        let a = chiral_invariants(&m);
        let t = 0.7f64;
        let rot = chiral_invariants(&Moments::from_pixels(
            px.iter()
                .map(|&(x, y)| (x * t.cos() - y * t.sin(), x * t.sin() + y * t.cos())),
        ));
        let mir = chiral_invariants(&Moments::from_pixels(px.iter().map(|&(x, y)| (-x, y))));
        for i in 0..3 {
            assert!((a[i].0 - rot[i].0).abs() < 1e-9 && (a[i].1 - rot[i].1).abs() < 1e-9);
            assert!((a[i].0 - mir[i].0).abs() < 1e-9 && (a[i].1 + mir[i].1).abs() < 1e-9);
            assert!(
                a[i].1.abs() > 1e-3,
                "invariant {i} is not chiral: {:?}",
                a[i]
            );
        }
    }

    #[test]
    fn empty_and_single_pixel_are_finite() {
        let e = Moments::from_pixels(std::iter::empty());
        assert!(e.hu().iter().all(|v| *v == 0.0));
        let one = Moments::from_pixels([(3.0, 4.0)]);
        assert_eq!((one.cx, one.cy), (3.0, 4.0));
        assert!(one.hu().iter().all(|v| v.is_finite()));
    }

    proptest! {
        #[test]
        fn central_moments_match_naive_summation(bits in proptest::collection::vec(any::<bool>(), 1..144), w in 1usize..12) {
            let px: Vec<(f64, f64)> = bits.iter().enumerate().filter(|(_, b)| **b)
                .map(|(i, _)| ((i % w) as f64 + 5.0, (i / w) as f64 + 7.0)).collect();
            prop_assume!(!px.is_empty());
            let m = Moments::from_pixels(px.iter().copied());
            for p in 0..5 {
                for q in 0..5 - p {
                    let naive = naive_mu(&px, p as i32, q as i32);
                    let tol = 1e-9 * (1.0 + naive.abs()) + 1e-7;
                    prop_assert!((m.mu[p][q] - naive).abs() <= tol, "mu{}{}: {} vs {}", p, q, m.mu[p][q], naive);
                }
            }
        }
    }
}
