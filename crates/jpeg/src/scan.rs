//! Entropy decoding of a sequential Huffman scan, block by block, into component planes.
//!
//! Each block's DC difference and AC coefficients are decoded in zigzag order (T.81 F.2.2);
//! only those inside the kept `n`×`n` corner are stored, still quantised, in the component's
//! [`Plane`] (as `i16`, which holds any 8-bit JPEG's quantised values). Every coefficient must
//! still be decoded, because Huffman codes have no length of their own: that decoding is the
//! irreducible, sequential cost of any reduced-scale JPEG decode, and [`crate::huffman`] is
//! built to make it cheap. The inverse DCT runs afterwards, row of blocks by row of blocks on
//! every core, straight into the colour conversion ([`Plane::render_rows`], `colour`).
//!
//! What the loop costs per block matters as much as per coefficient: a phone photo of paper
//! has about three AC symbols per block (end of block included). So the usual photo's blocks
//! are written into the band of their MCU row ([`CoefSink::band`]) at offsets worked out once
//! per scan, rather than asked for one by one; the end of a block is found in the same table
//! lookup as a coefficient; and the DC difference is read and sign-extended without a branch.
//!
//! Restart intervals reset the DC predictions and realign on the RSTn marker (found by a
//! forward search when the data before it is damaged). When the data runs out — more than 16
//! bytes of the zeros supplied past its end have been read, counted across restart intervals,
//! or a restart marker is missing — the rest of the scan is left as it was (mid-grey), and the
//! image is marked truncated.

use crate::bits::BitReader;
use crate::error::{JpegError, corrupt};
use crate::huffman::{END_OF_BLOCK, FAST_BITS, HuffmanTable, extend};
use crate::idct::Basis;

/// Zigzag index → natural (row-major 8×8) index.
pub(crate) const ZIGZAG: [u8; 64] = [
    0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5, 12, 19, 26, 33, 40, 48, 41, 34, 27, 20,
    13, 6, 7, 14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51, 58, 59,
    52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63,
];

/// One component's block grid at the output scale.
pub(crate) struct Plane {
    /// Output pixels per block side.
    pub n: usize,
    /// Samples per row (whole blocks).
    pub stride: usize,
    /// Blocks per row and per column in the frame's MCU grid.
    pub blocks_w: usize,
    pub blocks_h: usize,
    /// Block rows per MCU row.
    pub v: usize,
    /// The quantisation table in the same layout as a block's kept coefficients.
    pub quant: [i32; 64],
}

impl Plane {
    /// A plane of `blocks_w × blocks_h` blocks at `n` pixels per block side, `v` block rows per
    /// MCU row.
    pub(crate) fn new(blocks_w: usize, blocks_h: usize, v: usize, n: usize) -> Plane {
        Plane {
            n,
            stride: blocks_w * n,
            blocks_w,
            blocks_h,
            v,
            quant: [0; 64],
        }
    }

    /// Coefficients (`i16`) of one block.
    pub(crate) fn block_len(&self) -> usize {
        self.n * self.n
    }

    /// Coefficients of one MCU row of this plane.
    pub(crate) fn band_len(&self) -> usize {
        self.blocks_w * self.v * self.block_len()
    }

    /// Sets the quantisation table (zigzag order, as in the file).
    pub(crate) fn set_quant(&mut self, zigzag: &[u16; 64]) {
        let keep = kept(self.n);
        for (k, &at) in keep.iter().enumerate() {
            if at != 255 {
                self.quant[at as usize] = zigzag[k] as i32;
            }
        }
    }

    /// Dequantises and inverse-transforms whole block rows (`coefs`, blocks in raster order)
    /// into `out`, rows of `stride` samples.
    pub(crate) fn render_rows(&self, coefs: &[i16], basis: &Basis, out: &mut [u8]) {
        if self.n == 2 {
            self.render_rows2(coefs, out);
        } else {
            self.render_rows_any(coefs, basis, out);
        }
    }

    /// [`Plane::render_rows`] at any size, block by block through [`Basis::block`].
    fn render_rows_any(&self, coefs: &[i16], basis: &Basis, out: &mut [u8]) {
        let (n, stride) = (self.n, self.stride);
        let nn = n * n;
        let quant = &self.quant;
        let mut coef = [0i32; 64];
        for (r, row_coefs) in coefs.chunks_exact(self.blocks_w * nn).enumerate() {
            let dst = &mut out[r * n * stride..];
            for (bx, block) in row_coefs.chunks_exact(nn).enumerate() {
                let mut ac = false;
                for (i, (&c, &q)) in block.iter().zip(quant).enumerate() {
                    coef[i] = c as i32 * q;
                    ac |= i > 0 && c != 0;
                }
                basis.block(&coef, ac, &mut dst[bx * n..], stride);
            }
        }
    }
}

impl Plane {
    /// [`Plane::render_rows`] at 2 pixels per block (a quarter of the size, a phone photo's
    /// first look), written out: every block of a row of blocks into its two output rows, with
    /// the same values ([`crate::idct::pixels2`]).
    fn render_rows2(&self, coefs: &[i16], out: &mut [u8]) {
        let stride = self.stride;
        let q = [self.quant[0], self.quant[1], self.quant[2], self.quant[3]];
        for (row_coefs, rows) in coefs
            .chunks_exact(self.blocks_w * 4)
            .zip(out.chunks_mut(2 * stride))
        {
            let (top, bottom) = rows.split_at_mut(stride.min(rows.len()));
            for ((block, t), b) in row_coefs
                .chunks_exact(4)
                .zip(top.chunks_exact_mut(2))
                .zip(bottom.chunks_exact_mut(2))
            {
                let ac = block[1] != 0 || block[2] != 0 || block[3] != 0;
                let [pt, pb] = crate::idct::pixels2(
                    [
                        block[0] as i32 * q[0],
                        block[1] as i32 * q[1],
                        block[2] as i32 * q[2],
                        block[3] as i32 * q[3],
                    ],
                    ac,
                );
                t.copy_from_slice(&pt);
                b.copy_from_slice(&pb);
            }
        }
    }
}

/// Where decoded coefficients go.
pub(crate) trait CoefSink {
    /// The slot of block (`row`, `col`) of plane `plane`, or `None` outside the grid. A slot
    /// holds zeros until written.
    fn slot(&mut self, plane: usize, row: usize, col: usize) -> Option<&mut [i16]>;
    /// Called after each MCU row; `false` stops decoding.
    fn row_done(&mut self, mcu_row: usize) -> bool;
    /// The slots of MCU row `mcu_row` all at once when the sink keeps them so: one buffer per
    /// plane, its `v` block rows of `blocks_w` blocks in raster order (the pipeline's bands).
    /// `None` (the default): every block is asked for through [`CoefSink::slot`].
    fn band(&mut self, _mcu_row: usize) -> Option<&mut [Vec<i16>]> {
        None
    }
}

/// Every plane's coefficients, whole (for pictures of several scans).
pub(crate) struct Store<'p> {
    pub planes: &'p [Plane],
    pub coefs: &'p mut [Vec<i16>],
}

impl CoefSink for Store<'_> {
    #[inline(always)]
    fn slot(&mut self, plane: usize, row: usize, col: usize) -> Option<&mut [i16]> {
        let p = &self.planes[plane];
        if row >= p.blocks_h || col >= p.blocks_w {
            return None;
        }
        let nn = p.block_len();
        let at = (row * p.blocks_w + col) * nn;
        Some(&mut self.coefs[plane][at..at + nn])
    }

    fn row_done(&mut self, _mcu_row: usize) -> bool {
        true
    }
}

/// What one scan component decodes with.
pub(crate) struct ScanPart<'t> {
    /// Index of the plane it fills.
    pub plane: usize,
    /// Blocks per MCU across and down (1×1 in a scan of one component).
    pub h: usize,
    pub v: usize,
    pub dc: &'t HuffmanTable,
    pub ac: &'t HuffmanTable,
    /// Blocks per row of the plane it fills, and block rows per MCU row of the frame.
    pub blocks_w: usize,
    pub plane_v: usize,
}

/// The scan's MCU grid.
pub(crate) struct ScanGrid {
    pub mcus_w: usize,
    pub mcus_h: usize,
    pub restart_interval: usize,
}

/// For each zigzag index, where its coefficient goes in the kept `n`×`n` corner (row-major), or
/// 255 when it is outside and only decoded.
pub(crate) fn kept(n: usize) -> [u8; 64] {
    let mut keep = [255u8; 64];
    for (k, &z) in ZIGZAG.iter().enumerate() {
        let (row, col) = (z as usize / 8, z as usize % 8);
        if row < n && col < n {
            keep[k] = (row * n + col) as u8;
        }
    }
    keep
}

/// Decodes one scan starting at `pos` into `sink`; returns where it ended and whether the data
/// ran out.
pub(crate) fn decode_scan<S: CoefSink>(
    data: &[u8],
    pos: usize,
    parts: &[ScanPart<'_>],
    grid: &ScanGrid,
    sink: &mut S,
    n: usize,
) -> Result<(usize, bool), JpegError> {
    let keep = kept(n);
    let nn = n * n;
    let mut reader = BitReader::new(data, pos);
    let mut preds = vec![0i32; parts.len()];
    let mut scratch = [0i16; 64];
    let mut mcu = 0usize;
    let mut truncated = false;
    // Where each block of an MCU goes in its plane's band, for sinks that hand out whole
    // bands: (part, offset of the block in the MCU row's first MCU).
    let blocks: Vec<(usize, usize)> = parts
        .iter()
        .enumerate()
        .flat_map(|(i, part)| {
            (0..part.v)
                .flat_map(move |by| (0..part.h).map(move |bx| (i, (by * part.blocks_w + bx) * nn)))
        })
        .collect();
    // Bands hold the frame's MCU rows: a scan of one component of a subsampled picture walks
    // that component's own block rows instead, and is given its blocks one by one.
    let banded = parts.iter().all(|p| p.v == p.plane_v);
    for my in 0..grid.mcus_h {
        let mut cut = false;
        if let Some(band) = sink.band(my).filter(|_| banded) {
            for mx in 0..grid.mcus_w {
                if !next_mcu(&mut reader, &mut preds, &mut mcu, grid) {
                    cut = true;
                    break;
                }
                for &(i, base) in &blocks {
                    let part = &parts[i];
                    let at = base + mx * part.h * nn;
                    let slot = &mut band[part.plane][at..at + nn];
                    decode_block(&mut reader, part, &mut preds[i], &keep, slot)?;
                }
                // A few bytes of padding are normal at the very end; more means the data is
                // gone.
                if reader.overrun() > 16 {
                    cut = true;
                    break;
                }
            }
        } else {
            for mx in 0..grid.mcus_w {
                if !next_mcu(&mut reader, &mut preds, &mut mcu, grid) {
                    cut = true;
                    break;
                }
                for (part, pred) in parts.iter().zip(preds.iter_mut()) {
                    for by in 0..part.v {
                        for bx in 0..part.h {
                            let (row, col) = (my * part.v + by, mx * part.h + bx);
                            let slot = match sink.slot(part.plane, row, col) {
                                Some(slot) => slot,
                                // Outside the grid (blocks that pad a lone component's last
                                // MCU column or row): decoded, dropped.
                                None => {
                                    scratch[..nn].fill(0);
                                    &mut scratch[..nn]
                                }
                            };
                            decode_block(&mut reader, part, pred, &keep, slot)?;
                        }
                    }
                }
                if reader.overrun() > 16 {
                    cut = true;
                    break;
                }
            }
        }
        if cut {
            truncated = true;
            sink.row_done(my);
            break;
        }
        if !sink.row_done(my) {
            break;
        }
    }
    Ok((reader.end_of_scan(), truncated))
}

/// Starts the next MCU: at a restart interval, skips the RSTn marker and resets the DC
/// predictions. `false` when the marker is not where it must be (the data ended or is cut).
#[inline(always)]
fn next_mcu(
    reader: &mut BitReader<'_>,
    preds: &mut [i32],
    mcu: &mut usize,
    grid: &ScanGrid,
) -> bool {
    if grid.restart_interval > 0 && *mcu > 0 && mcu.is_multiple_of(grid.restart_interval) {
        if !reader.restart() {
            return false;
        }
        preds.iter_mut().for_each(|p| *p = 0);
    }
    *mcu += 1;
    true
}

/// Decodes a Huffman symbol.
#[inline(always)]
fn symbol(reader: &mut BitReader<'_>, table: &HuffmanTable) -> Result<u8, JpegError> {
    let peek = reader.peek32();
    let e = table.fast((peek >> (32 - FAST_BITS)) as usize);
    if e != 0 {
        reader.consume((e >> 8) as u32);
        return Ok(e as u8);
    }
    let (s, len) = table
        .slow(peek >> 16)
        .ok_or_else(|| corrupt("a bit pattern that is no Huffman code"))?;
    reader.consume(len);
    Ok(s)
}

/// Decodes one block's coefficients, storing the kept ones (quantised) in `coef`.
#[inline(always)]
fn decode_block(
    reader: &mut BitReader<'_>,
    part: &ScanPart<'_>,
    pred: &mut i32,
    keep: &[u8; 64],
    coef: &mut [i16],
) -> Result<(), JpegError> {
    reader.refill();
    let size = symbol(reader, part.dc)? as u32;
    if size > 11 {
        return Err(corrupt(format!("a DC difference of {size} bits")));
    }
    let bits = reader.take(size);
    *pred = pred.wrapping_add(extend(bits, size));
    coef[0] = *pred as i16;
    let mut k = 1usize;
    while k < 64 {
        if reader.count() < 32 {
            reader.refill();
        }
        let peek = reader.peek32();
        let prefix = (peek >> (32 - FAST_BITS)) as usize;
        let f = part.ac.fast_ac(prefix);
        let (run, value) = if f != 0 {
            reader.consume((f & 255) as u32);
            let run = ((f >> 8) & 255) as u32;
            if run == END_OF_BLOCK {
                break;
            }
            (run as usize, f >> 16)
        } else {
            let rs = symbol(reader, part.ac)? as u32;
            let (run, size) = ((rs >> 4) as usize, rs & 15);
            if size == 0 {
                if run == 15 {
                    k += 16;
                    continue;
                }
                break;
            }
            (run, extend(reader.take(size), size))
        };
        k += run;
        if k > 63 {
            return Err(corrupt("a block of more than 64 coefficients"));
        }
        let at = keep[k] as usize;
        if at < coef.len() {
            coef[at] = value as i16;
        }
        k += 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Basis, Plane, ZIGZAG, kept};

    /// The written-out quarter-size rendering gives what block-by-block rendering gives.
    #[test]
    fn quarter_size_rows_are_rendered_as_block_by_block() {
        let mut plane = Plane::new(37, 2, 2, 2);
        let zigzag: [u16; 64] = std::array::from_fn(|k| (k as u16 * 7) % 23 + 1);
        plane.set_quant(&zigzag);
        let mut state = 12345u32;
        let coefs: Vec<i16> = (0..plane.band_len())
            .map(|i| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                // Flat blocks (no AC) now and then, values of either sign.
                if i % 4 != 0 && (state >> 28) < 6 {
                    0
                } else {
                    ((state >> 16) % 201) as i16 - 100
                }
            })
            .collect();
        let basis = Basis::new(2);
        let mut a = vec![0u8; plane.stride * 4];
        let mut b = vec![1u8; plane.stride * 4];
        plane.render_rows(&coefs, &basis, &mut a);
        plane.render_rows_any(&coefs, &basis, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn zigzag_is_a_permutation() {
        let mut seen = [false; 64];
        for &z in &ZIGZAG {
            assert!(!seen[z as usize]);
            seen[z as usize] = true;
        }
    }

    #[test]
    fn the_kept_corner_at_half_scale() {
        let keep = kept(4);
        assert_eq!(keep.iter().filter(|&&k| k != 255).count(), 16);
        assert_eq!(keep[0], 0);
        assert_eq!(keep[1], 1); // zigzag 1 is (0, 1)
        assert_eq!(keep[2], 4); // zigzag 2 is (1, 0)
        assert_eq!(keep[63], 255);
        assert_eq!(kept(1).iter().filter(|&&k| k != 255).count(), 1);
    }
}
