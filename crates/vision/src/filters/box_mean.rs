//! The 3×3 box mean of a byte plane.
//!
//! Design choices:
//! - **Clipped window**: a pixel's mean is over its neighbours inside the plane (6 on an edge, 4
//!   in a corner), rounded down once.
//! - **Separable**: a row pass of 3-sums, then a column pass over them. Inside the plane every
//!   divisor is 9 (6 or 3 on the first and last rows), written as a constant so that the
//!   divisions vectorise; the first and last columns are divided apart.
//! - Written by hand: imageproc's `box_filter` repeats the border pixels instead of clipping the
//!   window and rounds after each pass, which gives other values at the edges and in between.

use crate::plane::Plane;

/// The mean of each pixel's 3×3 neighbourhood inside the plane, rounded down.
pub(crate) fn box3(src: &Plane<u8>) -> Plane<u8> {
    let (w, h) = src.dimensions();
    if w == 0 || h == 0 {
        return Plane::new(w, h, 0);
    }
    let mut rows = Plane::new(w, h, 0u16);
    for (r, o) in src.rows().zip(rows.rows_mut()) {
        if w == 1 {
            o[0] = r[0] as u16;
            continue;
        }
        o[0] = r[0] as u16 + r[1] as u16;
        o[w - 1] = r[w - 2] as u16 + r[w - 1] as u16;
        for (o, t) in o[1..w - 1].iter_mut().zip(r.windows(3)) {
            *o = t[0] as u16 + t[1] as u16 + t[2] as u16;
        }
    }
    // Neighbours inside the plane along one axis.
    let count = |i: usize, n: usize| -> u32 { 1 + u32::from(i > 0) + u32::from(i + 1 < n) };
    let mut out = Plane::new(w, h, 0u8);
    let mut col = vec![0u16; w];
    for (y, o) in out.rows_mut().enumerate() {
        let (lo, hi) = (y.saturating_sub(1), (y + 1).min(h - 1));
        col.copy_from_slice(rows.row(lo));
        for yy in lo + 1..=hi {
            for (c, &r) in col.iter_mut().zip(rows.row(yy)) {
                *c += r;
            }
        }
        let ny = (hi - lo + 1) as u32;
        for x in [0, w - 1] {
            o[x] = (col[x] as u32 / (ny * count(x, w))) as u8;
        }
        if w > 2 {
            let (inner, sums) = (&mut o[1..w - 1], &col[1..w - 1]);
            let divide = |d: u16, inner: &mut [u8]| {
                for (o, &s) in inner.iter_mut().zip(sums) {
                    *o = (s / d) as u8;
                }
            };
            match ny {
                3 => divide(9, inner),
                2 => divide(6, inner),
                _ => divide(3, inner),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::box3;
    use crate::filters::naive_window;
    use crate::plane::Plane;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn is_the_mean_of_each_pixels_neighbours_in_the_plane(
            w in 1usize..40, h in 1usize..30,
            src in proptest::collection::vec(any::<u8>(), 40 * 30)
        ) {
            let src = Plane::from_vec(w, h, src[..w * h].to_vec());
            let naive = naive_window(&src, 1, |v| {
                (v.iter().map(|&p| p as u32).sum::<u32>() / v.len() as u32) as u8
            });
            prop_assert_eq!(box3(&src), naive);
        }
    }
}
