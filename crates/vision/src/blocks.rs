//! The block grid of a picture and step 1's per-block statistics (`preprocess`): per block and
//! per colour channel, the maximum and the upper quartile of its pixels, from which the paper
//! is estimated. Rows of blocks are independent and shared out between threads.
//!
//! Tried and not kept: working these out on the JPEG decoder's rendering thread while the
//! photo is still being decoded (that thread waited for the entropy decoding about half of the
//! time). It saved 4–7 ms of a 95–100 ms read at first, but once the entropy decoding was made
//! faster the rendering thread had no time to spare, and over three alternated runs of 40
//! reads the read took 82.6 ms with it against 82.5 ms without.

use crate::rank::kth_smallest;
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
    pub(crate) fn of(rgb: &image::RgbImage) -> Grid {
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

/// Step 1's block maxima per channel. Rows of blocks are independent and shared out between
/// threads.
pub(crate) fn block_maxima(data: &[u8], g: &Grid) -> [Vec<u8>; 3] {
    let mut cells = vec![[0u8; 3]; g.bw * g.bh];
    let band = (g.block * g.w * 3).max(1);
    cells
        .par_chunks_mut(g.bw.max(1))
        .zip(data.par_chunks(band))
        .for_each(|(out, rows)| maxima_row(rows, g.w, g.block, out));
    planes(&cells)
}

/// The maxima of one row of blocks: `rows` are its pixel rows (`block` of them, fewer at the
/// bottom), `out` its cells.
fn maxima_row(rows: &[u8], w: usize, block: usize, out: &mut [[u8; 3]]) {
    for row in rows.chunks_exact(w * 3) {
        for (run, m) in row.chunks(block * 3).zip(out.iter_mut()) {
            for p in run.chunks_exact(3) {
                for c in 0..3 {
                    m[c] = m[c].max(p[c]);
                }
            }
        }
    }
}

/// Cells of three values → one plane per channel.
fn planes(cells: &[[u8; 3]]) -> [Vec<u8>; 3] {
    let channel = |c: usize| cells.iter().map(|m| m[c]).collect::<Vec<u8>>();
    [channel(0), channel(1), channel(2)]
}

/// [`block_maxima`] and, per block of `block`² pixels, the upper quartile of each channel: the
/// value of rank `n · 3 / 4` among the block's `n` pixels, as `rank::kth_smallest` would give
/// it. One pass over the pixels for both (the maxima come from the values laid out for the
/// quartiles); rows of blocks are independent and shared out between threads.
pub(crate) fn block_maxima_and_quartiles(data: &[u8], g: &Grid) -> ([Vec<u8>; 3], [Vec<u8>; 3]) {
    let mut maxima = vec![[0u8; 3]; g.bw * g.bh];
    let mut quartiles = vec![[0u8; 3]; g.bw * g.bh];
    quartiles
        .par_chunks_mut(g.bw.max(1))
        .zip(maxima.par_chunks_mut(g.bw.max(1)))
        .enumerate()
        .for_each(|(by, (q, m))| quartile_row(data, g.w, g.h, g.block, by, q, m));
    (planes(&maxima), planes(&quartiles))
}

/// The quartiles of the row of blocks `by` into `out` and its maxima into `maxima` (one cell
/// per block), for [`block_maxima_and_quartiles`].
///
/// The blocks of full width are done side by side, one lane per block: their pixels are first
/// laid out value by value (`values[c][i · lanes + bx]` is value `i` of block `bx`), then each
/// block's quartile is found bit by bit, from the top: the quartile is the smallest `t` with
/// more than `k` values `≤ t`, so for each bit, counting the values `≤` the candidate with that
/// bit clear and every lower bit set says whether the bit is set. Eight passes of compares over
/// the values, in plain loops over the lanes that the compiler vectorises. This replaced
/// counting each block's values into histograms, whose increments were scattered: in a
/// one-thread profile of a read, the quartiles and maxima (then a pass of their own) went from
/// 6.6 % of the samples to 2.8 %. A cut block at the right edge is ranked on its own by
/// `rank::kth_smallest`.
fn quartile_row(
    data: &[u8],
    w: usize,
    h: usize,
    block: usize,
    by: usize,
    out: &mut [[u8; 3]],
    maxima: &mut [[u8; 3]],
) {
    let rows = by * block..((by + 1) * block).min(h);
    let full = (w / block).min(out.len());
    let n = rows.len() * block;
    if full > 0 && n > 0 {
        let k = n * 3 / 4;
        // Whole vectors of lanes: the padding lanes' answers are not used.
        let lanes = full.next_multiple_of(32);
        let mut values = [
            vec![0u8; n * lanes],
            vec![0u8; n * lanes],
            vec![0u8; n * lanes],
        ];
        for (dy, y) in rows.clone().enumerate() {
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
        let k = u8::try_from(k).expect("at most 16 × 16 pixels a block");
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
