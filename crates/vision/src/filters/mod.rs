//! Generic operations on planes, one per module, each tested against its naive definition:
//!
//! - [`extrema`]: running maximum and minimum over a square window (grey dilation and erosion),
//!   in constant time per pixel.
//! - [`median`]: median over a square window (sampled when wide), by a sliding histogram.
//! - [`rank`]: the k-th smallest of a set of bytes, by counting.
//! - [`box_mean`]: 3×3 box mean; [`binomial`]: 3×3 binomial blur.
//! - [`morphology`]: binary 3×3 dilation, erosion, closing; erosion, dilation and opening by
//!   larger squares.
//! - [`hysteresis`]: seeds growing through weaker evidence.
//! - [`runs`]: 8-connected pieces found on runs; [`components`]: their labels, boxes and areas;
//!   [`flood`]: 4-connected regions and hole filling.
//! - [`transpose`]: rows become columns.
//!
//! `imageproc` does some of these too: its Otsu level is used (in `crop_mask`); where its
//! result is the same but it is measurably slower (binary morphology, 4-connected labelling),
//! the property tests check that it gives the same result, and each module's docs say why it is
//! hand-written.

pub(crate) mod binomial;
pub(crate) mod box_mean;
pub(crate) mod components;
pub(crate) mod extrema;
pub(crate) mod flood;
pub(crate) mod hysteresis;
pub(crate) mod median;
pub(crate) mod morphology;
pub(crate) mod rank;
pub(crate) mod runs;
pub(crate) mod transpose;

/// The naive definition of a window filter, for tests: `pick` over the `(2r + 1)²` window of
/// each pixel, clipped to the plane.
#[cfg(test)]
pub(crate) fn naive_window(
    src: &crate::plane::Plane<u8>,
    r: usize,
    pick: impl Fn(&mut Vec<u8>) -> u8,
) -> crate::plane::Plane<u8> {
    let (w, h) = src.dimensions();
    let mut v = Vec::new();
    crate::plane::Plane::from_fn(w, h, |x, y| {
        v.clear();
        for yy in y.saturating_sub(r)..=(y + r).min(h - 1) {
            v.extend_from_slice(&src.row(yy)[x.saturating_sub(r)..=(x + r).min(w - 1)]);
        }
        pick(&mut v)
    })
}
