//! The normalised glyph as a small image, for the convolutional network.
//!
//! Two planes of [`PIXELS_SIDE`]×[`PIXELS_SIDE`] values in `0..=1`, each the 2×2 average of the
//! 64 px canvas ([`normalise`](crate::normalise)): first the skeleton redrawn with the fixed pen —
//! the shape whatever the pen, like every other feature — then the glyph as resampled before
//! thinning, which keeps what thinning loses (a filled head, a blob). 32 px keeps an arrow head a
//! few pixels wide while the network stays small enough to train on two CPU cores.

use crate::normalise::{Bitmap, CANVAS, Canonical};

/// Side of each plane.
pub const PIXELS_SIDE: usize = CANVAS / 2;
/// Number of planes.
pub const PIXELS_CHANNELS: usize = 2;
/// Length of the image, plane after plane, row-major.
pub const PIXELS_LEN: usize = PIXELS_CHANNELS * PIXELS_SIDE * PIXELS_SIDE;

fn pooled(b: &Bitmap, out: &mut Vec<f32>) {
    for y in 0..PIXELS_SIDE {
        for x in 0..PIXELS_SIDE {
            let hits = [(0, 0), (1, 0), (0, 1), (1, 1)]
                .iter()
                .filter(|(dx, dy)| b.get((2 * x + dx) as i64, (2 * y + dy) as i64))
                .count();
            out.push(hits as f32 / 4.0);
        }
    }
}

/// The two planes of a normalised glyph.
pub(crate) fn image(g: &Canonical) -> Vec<f32> {
    let mut out = Vec::with_capacity(PIXELS_LEN);
    pooled(&g.redrawn, &mut out);
    pooled(&g.raw, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_average_two_by_two_blocks() {
        let mut b = Bitmap::new(CANVAS, CANVAS);
        b.set(0, 0, true);
        b.set(1, 1, true);
        b.set(63, 62, true);
        let mut out = Vec::new();
        pooled(&b, &mut out);
        assert_eq!(out.len(), PIXELS_SIDE * PIXELS_SIDE);
        assert_eq!(out[0], 0.5);
        assert_eq!(out[PIXELS_SIDE * PIXELS_SIDE - 1], 0.25);
        assert_eq!(out.iter().sum::<f32>(), 0.75);
    }
}
