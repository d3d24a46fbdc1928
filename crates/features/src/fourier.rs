//! Fourier descriptors of the glyph's outer contour, kept sensitive to direction.
//!
//! The contour (outer border of the joined, redrawn glyph, see [`crate::normalise`]) is read as
//! complex numbers `z = x + iy`, traversed in one fixed orientation (positive shoelace area) and
//! resampled to [`SAMPLES`] = 128 points equally spaced by arc length (enough for 8 harmonics
//! with a wide margin; a power of two for the FFT). `rustfft` gives `c_k`, `k = −63..64`; `c_0`
//! (position) is dropped and all coefficients are divided by the contour's energy
//! `sqrt(Σ_{k≠0} |c_k|²)` (scale). Rotating the glyph by θ multiplies every `c_k` by `e^{iθ}`;
//! moving the start point by τ multiplies `c_k` by `e^{ikτ}`; mirroring (then re-orienting the
//! traversal) conjugates every `c_k`.
//!
//! Three sub-groups come out of that, 30 values in all:
//!
//! * `fourier_mag_p{k}` / `fourier_mag_n{k}`, `k = 1..8`: `|c_k|` and `|c_−k|` kept separately —
//!   the classic rotation- and start-point-invariant shape descriptor. Note: contrary to a common
//!   belief, with the traversal orientation fixed these magnitudes are **mirror invariant too**
//!   (a mirror conjugates the coefficients), so they describe shape, not direction.
//! * `fourier_chiral_{re,im}{k}`, `k = 2..5`: `D_k = c_{1+k}·c_{1−k}·e^{−2i·arg c_1}` — invariant
//!   to rotation, start point and scale, and conjugated by a mirror: the **imaginary parts change
//!   sign** between a glyph and its mirror image (↻ vs ↺, ↱ vs ↰) whatever the drawing angle.
//! * `fourier_orient_{re,im}{j}`: `F_1 = c_2·c_−1·conj(c_1)`, `F_2 = c_3·c_−2·conj(c_1)`,
//!   `F_3 = c_4·c_−3·conj(c_1)` — start-point invariant but turning with the glyph (`e^{iθ}`), so
//!   a 180° rotation negates them: they tell ↑ from ↓.
//!
//! Products are compressed to one coefficient's scale (magnitude `r ↦ r^{1/degree}`, phase
//! kept) so they stay comparable with the magnitudes.

use crate::moments::{cmul, compress};
use crate::normalise::finite;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

/// Contour resampling length.
pub const SAMPLES: usize = 128;
/// Harmonics kept on each side for the magnitudes.
pub const HARMONICS: usize = 8;
/// Chirality descriptors `D_k` for `k = 2..=CHIRAL_MAX`.
const CHIRAL_MAX: usize = 5;
/// Number of values [`descriptors`] returns.
pub const FOURIER_LEN: usize = 2 * HARMONICS + 2 * (CHIRAL_MAX - 1) + 6;

/// Names of the values [`descriptors`] returns, in order.
pub fn names() -> Vec<String> {
    let mut n = Vec::with_capacity(FOURIER_LEN);
    for k in 1..=HARMONICS {
        n.push(format!("fourier_mag_p{k}"));
        n.push(format!("fourier_mag_n{k}"));
    }
    for k in 2..=CHIRAL_MAX {
        n.push(format!("fourier_chiral_re{k}"));
        n.push(format!("fourier_chiral_im{k}"));
    }
    for j in 1..=3 {
        n.push(format!("fourier_orient_re{j}"));
        n.push(format!("fourier_orient_im{j}"));
    }
    n
}

/// Resamples a closed polygon to `n` points equally spaced along its length.
fn resample_closed(pts: &[(f64, f64)], n: usize) -> Option<Vec<Complex64>> {
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len();
    let mut cum = Vec::with_capacity(m + 1);
    cum.push(0.0);
    for i in 0..m {
        let (a, b) = (pts[i], pts[(i + 1) % m]);
        let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        cum.push(cum[i] + d);
    }
    let total = cum[m];
    if total.is_nan() || total <= 1e-9 {
        return None;
    }
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for s in 0..n {
        let t = total * s as f64 / n as f64;
        while seg + 1 < m && cum[seg + 1] <= t {
            seg += 1;
        }
        let len = cum[seg + 1] - cum[seg];
        let f = if len > 0.0 { (t - cum[seg]) / len } else { 0.0 };
        let (a, b) = (pts[seg], pts[(seg + 1) % m]);
        out.push(Complex64::new(a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
    }
    Some(out)
}

/// Normalised Fourier coefficients `c_k` (index `k mod SAMPLES`), or `None` for a degenerate
/// contour.
pub(crate) fn coefficients(contour: &[(f64, f64)]) -> Option<Vec<Complex64>> {
    let mut z = resample_closed(contour, SAMPLES)?;
    FftPlanner::new().plan_fft_forward(SAMPLES).process(&mut z);
    let n = SAMPLES as f64;
    z.iter_mut().for_each(|c| *c /= n);
    z[0] = Complex64::new(0.0, 0.0);
    let energy = z.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    if !energy.is_finite() || energy <= 1e-12 {
        return None;
    }
    z.iter_mut().for_each(|c| *c /= energy);
    Some(z)
}

/// The Fourier descriptors of a closed contour (see the module docs); zeros when degenerate.
pub fn descriptors(contour: &[(f64, f64)]) -> Vec<f64> {
    let Some(c) = coefficients(contour) else {
        return vec![0.0; FOURIER_LEN];
    };
    let at = |k: i64| -> (f64, f64) {
        let v = c[k.rem_euclid(SAMPLES as i64) as usize];
        (v.re, v.im)
    };
    let conj = |z: (f64, f64)| (z.0, -z.1);
    let mut out = Vec::with_capacity(FOURIER_LEN);
    for k in 1..=HARMONICS as i64 {
        let (p, q) = (at(k), at(-k));
        out.push((p.0 * p.0 + p.1 * p.1).sqrt());
        out.push((q.0 * q.0 + q.1 * q.1).sqrt());
    }
    let c1 = at(1);
    let r1 = (c1.0 * c1.0 + c1.1 * c1.1).sqrt();
    // e^{-2i arg c1}
    let phase2 = if r1 > 1e-12 {
        let u = (c1.0 / r1, -c1.1 / r1);
        cmul(u, u)
    } else {
        (1.0, 0.0)
    };
    for k in 2..=CHIRAL_MAX as i64 {
        let d = cmul(cmul(at(1 + k), at(1 - k)), phase2);
        let d = compress(d, 2);
        out.push(d.0);
        out.push(d.1);
    }
    for (a, b) in [(2, -1), (3, -2), (4, -3)] {
        let f = compress(cmul(cmul(at(a), at(b)), conj(c1)), 3);
        out.push(f.0);
        out.push(f.1);
    }
    out.into_iter().map(finite).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipse_with_bump(start: f64, rot: f64, mirror: bool, reverse: bool) -> Vec<(f64, f64)> {
        let n = 97;
        let mut pts: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = start + std::f64::consts::TAU * i as f64 / n as f64;
                let r = 1.0 + 0.3 * (t * 2.0).cos() + 0.2 * (3.0 * t + 0.4).sin();
                let (mut x, y) = (30.0 * r * t.cos(), 18.0 * r * t.sin());
                if mirror {
                    x = -x;
                }
                (
                    x * rot.cos() - y * rot.sin() + 50.0,
                    x * rot.sin() + y * rot.cos() + 40.0,
                )
            })
            .collect();
        if reverse {
            pts.reverse();
        }
        if crate::normalise::signed_area(&pts) < 0.0 {
            pts.reverse();
        }
        pts
    }

    #[test]
    fn invariances_and_chirality() {
        let base = descriptors(&ellipse_with_bump(0.0, 0.0, false, false));
        let moved = descriptors(&ellipse_with_bump(1.3, 0.9, false, true));
        let mirrored = descriptors(&ellipse_with_bump(0.5, 0.0, true, false));
        let turned = descriptors(&ellipse_with_bump(2.0, std::f64::consts::PI, false, false));
        let names = names();
        assert_eq!(base.len(), FOURIER_LEN);
        assert_eq!(names.len(), FOURIER_LEN);
        for i in 0..FOURIER_LEN {
            let n = &names[i];
            let tol = 0.02;
            if n.starts_with("fourier_mag") || n.starts_with("fourier_chiral") {
                assert!(
                    (base[i] - moved[i]).abs() < tol,
                    "{n}: {} vs {}",
                    base[i],
                    moved[i]
                );
            }
            if n.starts_with("fourier_mag") || n.starts_with("fourier_chiral_re") {
                assert!((base[i] - mirrored[i]).abs() < tol, "{n} mirror");
            }
            if n.starts_with("fourier_chiral_im") {
                assert!((base[i] + mirrored[i]).abs() < tol, "{n} mirror sign");
            }
            if n.starts_with("fourier_orient") {
                assert!(
                    (base[i] + turned[i]).abs() < tol,
                    "{n} 180°: {} vs {}",
                    base[i],
                    turned[i]
                );
            }
        }
        let chiral_im: f64 = (0..FOURIER_LEN)
            .filter(|&i| names[i].starts_with("fourier_chiral_im"))
            .map(|i| base[i].abs())
            .sum();
        assert!(chiral_im > 0.01, "{chiral_im}");
    }

    #[test]
    fn degenerate_contours_give_zeros() {
        assert_eq!(descriptors(&[]), vec![0.0; FOURIER_LEN]);
        assert_eq!(descriptors(&[(1.0, 1.0)]), vec![0.0; FOURIER_LEN]);
        assert_eq!(
            descriptors(&[(1.0, 1.0), (1.0, 1.0), (1.0, 1.0)]),
            vec![0.0; FOURIER_LEN]
        );
        assert!(
            descriptors(&[(0.0, 0.0), (5.0, 0.0)])
                .iter()
                .all(|v| v.is_finite())
        );
    }
}
