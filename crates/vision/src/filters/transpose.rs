//! The transpose of a byte plane (rows become columns), by 8×8 tiles.
//!
//! Design choices:
//! - Eight rows of eight bytes are read as `u64`s, transposed in registers ([`transpose8`]) and
//!   written as eight `u64`s, instead of 64 single-byte loads and stores with an index
//!   computation each. The edges that do not fill a tile are copied one byte at a time.
//! - Strips of eight output rows (eight source columns) are independent and shared out between
//!   threads: a transpose is often the longer side of a `rayon::join` whose other side waits.
//! - Written by hand: `image::imageops` turns and flips images of pixels one pixel at a time.

use crate::plane::Plane;
use rayon::prelude::*;

/// `src` transposed: pixel `(x, y)` of `src` is pixel `(y, x)` of the result.
pub(crate) fn transpose(src: &Plane<u8>) -> Plane<u8> {
    let (w, h) = src.dimensions();
    let mut out = Plane::new(h, w, 0u8);
    if w == 0 || h == 0 {
        return out;
    }
    let src = src.as_slice();
    let h8 = h / 8 * 8;
    out.as_mut_slice()
        .par_chunks_mut(8 * h)
        .enumerate()
        .for_each(|(strip, dst)| {
            let bx = strip * 8;
            let cols = dst.len() / h;
            if cols == 8 {
                for by in (0..h8).step_by(8) {
                    let mut rows = [0u64; 8];
                    for (i, r) in rows.iter_mut().enumerate() {
                        let at = (by + i) * w + bx;
                        *r = u64::from_le_bytes(src[at..at + 8].try_into().expect("8 bytes"));
                    }
                    transpose8(&mut rows);
                    for (i, r) in rows.iter().enumerate() {
                        let at = i * h + by;
                        dst[at..at + 8].copy_from_slice(&r.to_le_bytes());
                    }
                }
            }
            // What the tiles did not cover: the last rows, or a strip narrower than a tile.
            let y0 = if cols == 8 { h8 } else { 0 };
            for i in 0..cols {
                for y in y0..h {
                    dst[i * h + y] = src[y * w + bx + i];
                }
            }
        });
    out
}

/// Transposes an 8×8 byte matrix held as eight little-endian rows: swaps the off-diagonal 4×4
/// blocks, then the 2×2 blocks within each, then the single bytes within each 2×2 block.
fn transpose8(r: &mut [u64; 8]) {
    for (half, mask) in [
        (4usize, 0x0000_0000_FFFF_FFFFu64),
        (2, 0x0000_FFFF_0000_FFFF),
        (1, 0x00FF_00FF_00FF_00FF),
    ] {
        let shift = 8 * half as u32;
        for i in 0..8 {
            if i & half == 0 {
                let (a, b) = (r[i], r[i + half]);
                let t = ((a >> shift) ^ b) & mask;
                r[i] = a ^ (t << shift);
                r[i + half] = b ^ t;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::transpose;
    use crate::plane::Plane;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn tiles_give_the_plain_transpose(
            w in 1usize..40, h in 1usize..40,
            data in proptest::collection::vec(any::<u8>(), 40 * 40),
        ) {
            let src = Plane::from_vec(w, h, data[..w * h].to_vec());
            let want = Plane::from_fn(h, w, |x, y| src[(y, x)]);
            prop_assert_eq!(transpose(&src), want);
        }
    }
}
