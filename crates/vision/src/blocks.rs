//! The block grid of a picture and step 1's per-block statistics (`preprocess`): per block and
//! per colour channel, the maximum and the upper quartile of its pixels, from which the paper
//! is estimated. Rows of blocks are independent and shared out between threads.
//!
//! Tried and not kept: working these out on the JPEG decoder's rendering thread while the
//! photo is still being decoded (that thread waited for the entropy decoding about half of the
//! time). It saved 4–7 ms of a 95–100 ms read at first, but once the entropy decoding was made
//! faster the rendering thread had no time to spare, and over three alternated runs of 40
//! reads the read took 82.6 ms with it against 82.5 ms without.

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

/// Per block of `block`² pixels, the upper quartile of each channel: the value of rank
/// `n · 3 / 4` among the block's `n` pixels, as `rank::kth_smallest` would give it, counted here
/// straight from the pixel rows (two passes over each row of blocks, coarse then fine, with
/// no copying of the pixels). Rows of blocks are independent and shared out between threads.
pub(crate) fn block_upper_quartiles(
    data: &[u8],
    w: usize,
    h: usize,
    block: usize,
    bw: usize,
    bh: usize,
) -> [Vec<u8>; 3] {
    let mut cells = vec![[0u8; 3]; bw * bh];
    cells
        .par_chunks_mut(bw.max(1))
        .enumerate()
        .for_each(|(by, out)| quartile_row(data, w, h, block, by, out));
    let channel = |c: usize| cells.iter().map(|q| q[c]).collect::<Vec<u8>>();
    [channel(0), channel(1), channel(2)]
}

/// [`block_upper_quartiles`] of the row of blocks `by`, into `out` (one cell per block).
fn quartile_row(data: &[u8], w: usize, h: usize, block: usize, by: usize, out: &mut [[u8; 3]]) {
    let bw = out.len();
    // Per block of the row and channel: 16 counters, coarse (high nibble), then fine.
    let mut counts = vec![[0u16; 16]; bw * 3];
    let mut bins = vec![0u8; bw * 3];
    let mut below = vec![0usize; bw * 3];
    let rows = by * block..((by + 1) * block).min(h);
    for y in rows.clone() {
        let row = &data[y * w * 3..(y + 1) * w * 3];
        for (bx, run) in row.chunks(block * 3).enumerate() {
            let cell = &mut counts[bx * 3..bx * 3 + 3];
            for p in run.chunks_exact(3) {
                for c in 0..3 {
                    cell[c][(p[c] >> 4) as usize] += 1;
                }
            }
        }
    }
    for bx in 0..bw {
        let n = rows.len() * (((bx + 1) * block).min(w) - bx * block);
        let k = n * 3 / 4;
        for c in 0..3 {
            let i = bx * 3 + c;
            let mut acc = 0usize;
            for (bin, &cnt) in counts[i].iter().enumerate() {
                if acc + cnt as usize > k {
                    bins[i] = bin as u8;
                    break;
                }
                acc += cnt as usize;
            }
            below[i] = k - acc;
        }
    }
    counts.fill([0; 16]);
    for y in rows {
        let row = &data[y * w * 3..(y + 1) * w * 3];
        for (bx, run) in row.chunks(block * 3).enumerate() {
            let cell = &mut counts[bx * 3..bx * 3 + 3];
            let bin = &bins[bx * 3..bx * 3 + 3];
            for p in run.chunks_exact(3) {
                for c in 0..3 {
                    if p[c] >> 4 == bin[c] {
                        cell[c][(p[c] & 15) as usize] += 1;
                    }
                }
            }
        }
    }
    for (bx, o) in out.iter_mut().enumerate() {
        for (c, value) in o.iter_mut().enumerate() {
            let i = bx * 3 + c;
            let mut rest = below[i];
            for (j, &cnt) in counts[i].iter().enumerate() {
                if rest < cnt as usize {
                    *value = bins[i] << 4 | j as u8;
                    break;
                }
                rest -= cnt as usize;
            }
        }
    }
}
