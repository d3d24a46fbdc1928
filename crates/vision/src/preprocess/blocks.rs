//! The block grid of a picture and step 1's per-block statistics (see [`crate::preprocess`]):
//! per block and per colour channel, the maximum and the upper quartile of its pixels, from
//! which the paper is estimated. Rows of blocks are independent and shared out between threads.

use crate::filters::rank::kth_smallest;
use crate::plane::Plane;
use image::RgbImage;
use rayon::prelude::*;

/// The block grid of a picture: `block`-pixel squares (long side / 200, 1 to 16 px), `bw × bh`
/// of them, the last row and column possibly cut.
pub(crate) struct Grid {
    pub w: usize,
    pub h: usize,
    pub long: usize,
    pub block: usize,
    pub bw: usize,
    pub bh: usize,
}

impl Grid {
    /// The grid of a picture.
    pub(crate) fn of(rgb: &RgbImage) -> Grid {
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        let long = w.max(h).max(1);
        let block = (long / 200).clamp(1, 16);
        Grid {
            w,
            h,
            long,
            block,
            bw: w.div_ceil(block),
            bh: h.div_ceil(block),
        }
    }
}

/// Where pixel `x` lies between the centres of cells `cell` pixels wide, `n` of them: the two
/// cells around it and the fraction of the way from the first to the second (the first cell
/// alone before its centre, the last alone past its centre).
pub(crate) fn interp_index(x: usize, cell: usize, n: usize) -> (usize, usize, f32) {
    let pos = (x as f32 + 0.5) / cell as f32 - 0.5;
    if pos <= 0.0 {
        return (0, 0, 0.0);
    }
    let i0 = (pos.floor() as usize).min(n - 1);
    let i1 = (i0 + 1).min(n - 1);
    (i0, i1, pos - i0 as f32)
}

/// Step 1's block maxima per channel.
pub(crate) fn block_maxima(rgb: &RgbImage, g: &Grid) -> [Plane<u8>; 3] {
    let mut cells = vec![[0u8; 3]; g.bw * g.bh];
    let band = (g.block * g.w * 3).max(1);
    cells
        .par_chunks_mut(g.bw.max(1))
        .zip(rgb.as_raw().par_chunks(band))
        .for_each(|(out, rows)| maxima_row(rows, g, out));
    planes(&cells, g)
}

/// The maxima of one row of blocks: `rows` are its pixel rows (`block` of them, fewer at the
/// bottom), `out` its cells.
fn maxima_row(rows: &[u8], g: &Grid, out: &mut [[u8; 3]]) {
    for row in rows.chunks_exact(g.w * 3) {
        for (run, m) in row.chunks(g.block * 3).zip(out.iter_mut()) {
            for p in run.chunks_exact(3) {
                for c in 0..3 {
                    m[c] = m[c].max(p[c]);
                }
            }
        }
    }
}

/// Cells of three values → one block plane per channel.
fn planes(cells: &[[u8; 3]], g: &Grid) -> [Plane<u8>; 3] {
    std::array::from_fn(|c| Plane::from_vec(g.bw, g.bh, cells.iter().map(|m| m[c]).collect()))
}

/// [`block_maxima`] and, per block, the upper quartile of each channel: the value of rank
/// `n · 3 / 4` among the block's `n` pixels, as [`kth_smallest`] gives it. One pass over the
/// pixels for both (the maxima come from the values laid out for the quartiles).
pub(crate) fn block_maxima_and_quartiles(
    rgb: &RgbImage,
    g: &Grid,
) -> ([Plane<u8>; 3], [Plane<u8>; 3]) {
    let mut maxima = vec![[0u8; 3]; g.bw * g.bh];
    let mut quartiles = vec![[0u8; 3]; g.bw * g.bh];
    quartiles
        .par_chunks_mut(g.bw.max(1))
        .zip(maxima.par_chunks_mut(g.bw.max(1)))
        .enumerate()
        .for_each(|(by, (q, m))| {
            let full = (g.w / g.block).min(q.len());
            full_blocks_row(rgb, g, by, &mut q[..full], &mut m[..full]);
            cut_blocks_row(rgb, g, by, full, q, m);
        });
    (planes(&maxima, g), planes(&quartiles, g))
}

/// The quartiles and maxima of the blocks of full width in row of blocks `by`, one cell each
/// in `out` and `maxima`.
///
/// The blocks are done side by side, one lane per block: their pixels are first laid out value
/// by value (`values[c][i · lanes + bx]` is value `i` of block `bx`), then each block's
/// quartile is found bit by bit, from the top: the quartile is the smallest `t` with more than
/// `k` values `≤ t`, so for each bit, counting the values `≤` the candidate with that bit clear
/// and every lower bit set says whether the bit is set. Eight passes of compares over the
/// values, in plain loops over the lanes that the compiler vectorises (counting each block's
/// values into a histogram scatters its increments).
fn full_blocks_row(
    rgb: &RgbImage,
    g: &Grid,
    by: usize,
    out: &mut [[u8; 3]],
    maxima: &mut [[u8; 3]],
) {
    let (w, block) = (g.w, g.block);
    let rows = by * block..((by + 1) * block).min(g.h);
    let full = out.len();
    let n = rows.len() * block;
    if full == 0 || n == 0 {
        return;
    }
    let data = rgb.as_raw();
    // Whole vectors of lanes: the padding lanes' answers are not used.
    let lanes = full.next_multiple_of(32);
    let mut values = [
        vec![0u8; n * lanes],
        vec![0u8; n * lanes],
        vec![0u8; n * lanes],
    ];
    for (dy, y) in rows.enumerate() {
        let row = &data[y * w * 3..y * w * 3 + full * block * 3];
        for (bx, run) in row.chunks_exact(block * 3).enumerate() {
            for (dx, p) in run.chunks_exact(3).enumerate() {
                let i = (dy * block + dx) * lanes + bx;
                for c in 0..3 {
                    values[c][i] = p[c];
                }
            }
        }
    }
    let mut max = vec![0u8; lanes];
    for (c, values) in values.iter().enumerate() {
        max.fill(0);
        for value_i in values.chunks_exact(lanes) {
            for (m, &v) in max.iter_mut().zip(value_i) {
                *m = (*m).max(v);
            }
        }
        for (o, &m) in maxima.iter_mut().zip(&max[..full]) {
            o[c] = m;
        }
    }
    let k = u8::try_from(n * 3 / 4).expect("at most 16 × 16 pixels a block");
    let mut quartile = vec![0u8; lanes];
    // Counts saturate at 255, above any rank `k` (at most 3/4 of 256).
    let mut count = vec![0u8; lanes];
    for (c, values) in values.iter().enumerate() {
        quartile.fill(0);
        for bit in (0..8).rev() {
            let lower = (1u8 << bit) - 1;
            count.fill(0);
            for value_i in values.chunks_exact(lanes) {
                for ((count, &v), &t) in count.iter_mut().zip(value_i).zip(&quartile) {
                    *count = count.saturating_add(u8::from(v <= t | lower));
                }
            }
            for (t, &count) in quartile.iter_mut().zip(&count) {
                *t |= if count <= k { 1 << bit } else { 0 };
            }
        }
        for (o, &t) in out.iter_mut().zip(&quartile[..full]) {
            o[c] = t;
        }
    }
}

/// The quartiles and maxima of the blocks from `full` on in row of blocks `by` (the block cut
/// by the right edge), each ranked on its own by [`kth_smallest`].
fn cut_blocks_row(
    rgb: &RgbImage,
    g: &Grid,
    by: usize,
    full: usize,
    out: &mut [[u8; 3]],
    maxima: &mut [[u8; 3]],
) {
    let (w, block, data) = (g.w, g.block, rgb.as_raw());
    let rows = by * block..((by + 1) * block).min(g.h);
    for (bx, o) in out.iter_mut().enumerate().skip(full) {
        let cols = bx * block..((bx + 1) * block).min(w);
        for (c, value) in o.iter_mut().enumerate() {
            let values: Vec<u8> = rows
                .clone()
                .flat_map(|y| cols.clone().map(move |x| (y, x)))
                .map(|(y, x)| data[(y * w + x) * 3 + c])
                .collect();
            *value = kth_smallest(&values, values.len() * 3 / 4);
            maxima[bx][c] = values.iter().copied().max().unwrap_or(0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The definition of a block statistic: each block's pixels of channel `c` gathered, and
    /// `pick` of them.
    fn naive(rgb: &RgbImage, g: &Grid, pick: impl Fn(&mut Vec<u8>) -> u8) -> [Plane<u8>; 3] {
        std::array::from_fn(|c| {
            Plane::from_fn(g.bw, g.bh, |bx, by| {
                let mut v = Vec::new();
                for y in by * g.block..((by + 1) * g.block).min(g.h) {
                    for x in bx * g.block..((bx + 1) * g.block).min(g.w) {
                        v.push(rgb.get_pixel(x as u32, y as u32).0[c]);
                    }
                }
                pick(&mut v)
            })
        })
    }

    proptest! {
        /// The quartiles against sorting and the maxima against their definition and
        /// [`block_maxima`], for blocks up to 16 px (256 values, where a byte count would wrap).
        #[test]
        fn block_maxima_and_quartiles_match_sorting_and_maxima_alone(
            w in 1usize..40, h in 1usize..40, block in 1usize..=16,
            data in proptest::collection::vec(any::<u8>(), 40 * 40 * 3)
        ) {
            let rgb = RgbImage::from_raw(w as u32, h as u32, data[..w * h * 3].to_vec()).unwrap();
            let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
            let grid = Grid { w, h, long: w.max(h), block, bw, bh };
            let (maxima, quartiles) = block_maxima_and_quartiles(&rgb, &grid);
            let sorted = naive(&rgb, &grid, |v| {
                v.sort_unstable();
                v[v.len() * 3 / 4]
            });
            prop_assert_eq!(quartiles, sorted);
            prop_assert_eq!(&maxima, &naive(&rgb, &grid, |v| *v.iter().max().unwrap()));
            prop_assert_eq!(maxima, block_maxima(&rgb, &grid));
        }
    }
}
