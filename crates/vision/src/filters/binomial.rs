//! The 3×3 binomial blur of a byte plane: weights `[1 2 1] ⊗ [1 2 1] / 16`.
//!
//! Design choices:
//! - Gentler on thin lines than the box mean: a 1 px stroke keeps half its strength, not a
//!   third.
//! - **Border pixels repeated**, and the sum of the sixteen weights rounded once,
//!   `(s + 8) / 16`.
//! - Written by hand: imageproc's separable filters round after each pass, which gives other
//!   values.

use crate::plane::Plane;

/// Each pixel's binomial-weighted 3×3 mean, border pixels repeated, rounded to nearest.
pub(crate) fn blur121(src: &Plane<u8>) -> Plane<u8> {
    let (w, h) = src.dimensions();
    if w == 0 || h == 0 {
        return Plane::new(w, h, 0);
    }
    let mut rows = Plane::new(w, h, 0u16);
    for (r, o) in src.rows().zip(rows.rows_mut()) {
        for x in 0..w {
            let (a, b) = (r[x.saturating_sub(1)], r[(x + 1).min(w - 1)]);
            o[x] = a as u16 + 2 * r[x] as u16 + b as u16;
        }
    }
    let mut out = Plane::new(w, h, 0u8);
    for (y, o) in out.rows_mut().enumerate() {
        let (above, row, below) = (
            rows.row(y.saturating_sub(1)),
            rows.row(y),
            rows.row((y + 1).min(h - 1)),
        );
        for x in 0..w {
            let s = above[x] as u32 + 2 * row[x] as u32 + below[x] as u32;
            o[x] = ((s + 8) / 16) as u8;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::blur121;
    use crate::plane::Plane;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn matches_its_weights_with_border_pixels_repeated(
            w in 1usize..40, h in 1usize..30,
            src in proptest::collection::vec(any::<u8>(), 40 * 30)
        ) {
            let src = Plane::from_vec(w, h, src[..w * h].to_vec());
            let at = |x: i64, y: i64| {
                let (x, y) = (x.clamp(0, w as i64 - 1), y.clamp(0, h as i64 - 1));
                src[(x as usize, y as usize)] as u32
            };
            let naive = Plane::from_fn(w, h, |x, y| {
                let mut s = 0u32;
                for (dy, wy) in [(-1, 1u32), (0, 2), (1, 1)] {
                    for (dx, wx) in [(-1, 1u32), (0, 2), (1, 1)] {
                        s += wy * wx * at(x as i64 + dx, y as i64 + dy);
                    }
                }
                ((s + 8) / 16) as u8
            });
            prop_assert_eq!(blur121(&src), naive);
        }
    }

    #[test]
    fn a_thin_line_keeps_half_its_strength() {
        let line = Plane::from_fn(31, 17, |x, _| if x == 10 { 80 } else { 0 });
        assert_eq!(blur121(&line)[(10, 5)], 40);
    }
}
