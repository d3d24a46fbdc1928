//! Median over a square window of a byte plane, sliding a histogram along each row.
//!
//! Design choices:
//! - **Sampled windows.** Past a radius of 3 every other row and column of the window is
//!   sampled (the paper estimate's windows are large and smooth; a quarter of the window is as
//!   good a sample and four times cheaper).
//! - **Clipped at the borders**: a window near an edge holds only the pixels inside the plane.
//! - **Sliding histogram.** Along each row a histogram of the window's samples (256 fine and 16
//!   coarse counters) loses the columns that leave and gains those that enter, and the median
//!   is read from the counters. A window's sampled columns start at its first column
//!   `x0 = max(x − r, 0)`, so the windows fall into chains whose samples share a residue: those
//!   clipped on the left (`x0 = 0`, one chain growing on the right) and, past them, one chain per
//!   column parity when every other column is sampled (where the right border clips a window,
//!   its chain only loses columns). Sliding through the clipped columns too, rather than
//!   ranking each of them afresh, keeps wide windows cheap.
//! - Written by hand: imageproc's `median_filter` repeats the border pixels instead of clipping
//!   the window and samples every pixel, so its paper estimate would differ.

use crate::plane::Plane;

/// The median of each pixel's `(2r + 1)²` window (clipped at the borders, sampled every other
/// row and column when `r > 3`): the value of rank `n / 2` among the window's `n` samples.
pub(crate) fn median_filter(src: &Plane<u8>, r: usize) -> Plane<u8> {
    let (w, h) = src.dimensions();
    let step = if r > 3 { 2 } else { 1 };
    let mut out = Plane::new(w, h, 0u8);
    if w == 0 {
        return out;
    }
    for (y, out_row) in out.rows_mut().enumerate() {
        let (y0, y1) = (y.saturating_sub(r), (y + r).min(h - 1));
        let rows: Vec<&[u8]> = (y0..=y1).step_by(step).map(|yy| src.row(yy)).collect();
        let window = Window {
            rows: &rows,
            r,
            step,
            w,
        };
        window.chain(out_row, &mut (0..=r.min(w - 1)));
        for first in (r + 1..w).take(step) {
            window.chain(out_row, &mut (first..w).step_by(step));
        }
    }
    out
}

/// One output row's sampled source rows, for [`median_filter`].
struct Window<'a> {
    rows: &'a [&'a [u8]],
    r: usize,
    step: usize,
    w: usize,
}

impl Window<'_> {
    /// Adds (`+1`) or removes (`-1` as `u32::MAX`, wrapping) column `x`'s samples.
    fn count(&self, fine: &mut [u32; 256], coarse: &mut [u32; 16], x: usize, d: u32) {
        for row in self.rows {
            let v = row[x] as usize;
            fine[v] = fine[v].wrapping_add(d);
            coarse[v >> 4] = coarse[v >> 4].wrapping_add(d);
        }
    }

    /// The medians of one chain of windows into `out_row`: `xs` ascending, each window's first
    /// column `x0` at least the previous one's and of the same residue (mod `step`), its last
    /// column not smaller.
    fn chain(&self, out_row: &mut [u8], xs: &mut dyn Iterator<Item = usize>) {
        let mut fine = [0u32; 256];
        let mut coarse = [0u32; 16];
        // Sampled columns in the histogram: `lo`, `lo + step`, … below `next`.
        let (mut lo, mut next) = (usize::MAX, 0usize);
        for x in xs {
            let (x0, x1) = (x.saturating_sub(self.r), (x + self.r).min(self.w - 1));
            if lo == usize::MAX {
                (lo, next) = (x0, x0);
            }
            while lo < x0 {
                self.count(&mut fine, &mut coarse, lo, u32::MAX);
                lo += self.step;
            }
            while next <= x1 {
                self.count(&mut fine, &mut coarse, next, 1);
                next += self.step;
            }
            let columns = (next - lo) / self.step;
            out_row[x] = rank_of(&fine, &coarse, self.rows.len() * columns / 2);
        }
    }
}

/// The value of rank `k` (0-based) in a histogram of bytes with its 16 coarse sums.
fn rank_of(fine: &[u32; 256], coarse: &[u32; 16], k: usize) -> u8 {
    let mut below = 0usize;
    for (bin, &c) in coarse.iter().enumerate() {
        if below + c as usize > k {
            let mut rest = k - below;
            for (j, &f) in fine[bin * 16..bin * 16 + 16].iter().enumerate() {
                if rest < f as usize {
                    return (bin * 16 + j) as u8;
                }
                rest -= f as usize;
            }
        }
        below += c as usize;
    }
    unreachable!("rank {k} beyond the {below} values counted")
}

#[cfg(test)]
mod tests {
    use super::median_filter;
    use crate::filters::naive_window;
    use crate::plane::Plane;
    use proptest::prelude::*;

    /// The definition for any radius: each window's samples (every other row and column from
    /// its clipped corner when `r > 3`) gathered and sorted.
    fn sampled(src: &Plane<u8>, r: usize) -> Plane<u8> {
        let (w, h) = src.dimensions();
        let step = if r > 3 { 2 } else { 1 };
        Plane::from_fn(w, h, |x, y| {
            let mut v = Vec::new();
            let (y0, y1) = (y.saturating_sub(r), (y + r).min(h - 1));
            let (x0, x1) = (x.saturating_sub(r), (x + r).min(w - 1));
            for yy in (y0..=y1).step_by(step) {
                for xx in (x0..=x1).step_by(step) {
                    v.push(src[(xx, yy)]);
                }
            }
            v.sort_unstable();
            v[v.len() / 2]
        })
    }

    fn plane(w: usize, h: usize, src: &[u8]) -> Plane<u8> {
        Plane::from_vec(w, h, src[..w * h].to_vec())
    }

    proptest! {
        #[test]
        fn sampled_windows_match_their_definition(
            w in 1usize..40, h in 1usize..30, r in 1usize..=9,
            src in proptest::collection::vec(any::<u8>(), 40 * 30)
        ) {
            let src = plane(w, h, &src);
            prop_assert_eq!(median_filter(&src, r), sampled(&src, r));
        }

        #[test]
        fn wide_windows_match_their_definition(
            w in 1usize..130, h in 1usize..6, r in 10usize..=50,
            src in proptest::collection::vec(any::<u8>(), 130 * 6)
        ) {
            // Most or all of a row's windows are clipped.
            let src = plane(w, h, &src);
            prop_assert_eq!(median_filter(&src, r), sampled(&src, r));
        }

        #[test]
        fn tall_and_smooth_windows_match_their_definition(
            w in 1usize..50, h in 1usize..130, r in 4usize..=50, levels in 1u8..=255,
            src in proptest::collection::vec(any::<u8>(), 50 * 130)
        ) {
            // Tall planes too, and values of a few levels (paper, where the median stays in one
            // coarse bin of the histogram) as well as of all 256.
            let src: Vec<u8> = src[..w * h].iter().map(|&v| (v % levels).wrapping_add(100)).collect();
            let src = Plane::from_vec(w, h, src);
            prop_assert_eq!(median_filter(&src, r), sampled(&src, r));
        }

        #[test]
        fn small_windows_match_the_naive_median(
            w in 1usize..12, h in 1usize..12, r in 1usize..=3,
            src in proptest::collection::vec(any::<u8>(), 144)
        ) {
            let src = plane(w, h, &src);
            let naive = naive_window(&src, r, |v| {
                v.sort_unstable();
                v[v.len() / 2]
            });
            prop_assert_eq!(median_filter(&src, r), naive);
        }
    }

    #[test]
    fn ink_narrower_than_the_window_leaves_the_paper_level() {
        // Paper at 200 with a dark 5-pixel-wide stroke and a bright halo along it: the median
        // stays at the paper's level everywhere.
        let (w, h) = (40, 30);
        let src = Plane::from_fn(w, h, |x, _| match x {
            18..23 => 40,
            17 | 23 => 250,
            _ => 200,
        });
        let bg = median_filter(&src, 7);
        assert!(bg.as_slice().iter().all(|&v| v == 200), "{bg:?}");
    }
}
