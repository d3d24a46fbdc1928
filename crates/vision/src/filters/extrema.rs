//! Running maximum and minimum over a square window (grey dilation and erosion), in constant
//! time per pixel whatever the radius.
//!
//! Design choices:
//! - **van Herk / Gil–Werman.** Each line is cut into blocks of the window's length `k = 2r + 1`;
//!   a forward pass takes the running extreme from each block's start and a backward pass the
//!   running extreme to each block's end. Any window of length `k` spans at most two blocks, so
//!   its extreme is one pick between the backward value at its start and the forward value at
//!   its end: three comparisons per pixel instead of `k`. The glyph masks close each crop with a
//!   radius of 1/12 of its side (a 25-px window on a 300-px crop), where the direct loop would
//!   be the largest single cost of reading a photo.
//! - **Borders** behave as if the picture were padded with the identity of the pick (−∞ for a
//!   maximum), so a window near an edge covers only the pixels inside the picture, exactly like
//!   the direct loop it replaces (`naive` in the tests).
//! - **Separable**: rows first, then columns, with each column gathered into a buffer so that
//!   the inner loop runs over contiguous memory.
//! - Written by hand: imageproc's grey morphology works on `u8` images only, with a structuring
//!   element walked pixel by pixel, and the glyph masks filter `f32` planes.

use crate::plane::Plane;

/// Which extreme a window keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extreme {
    /// Grey dilation.
    Max,
    /// Grey erosion.
    Min,
}

/// Values a running extreme can be taken over.
pub(crate) trait Level: Copy + PartialOrd {
    /// The value no pixel is beyond: the padding past the picture's edges.
    fn identity(extreme: Extreme) -> Self;
}

impl Level for f32 {
    fn identity(extreme: Extreme) -> Self {
        match extreme {
            Extreme::Max => f32::NEG_INFINITY,
            Extreme::Min => f32::INFINITY,
        }
    }
}

impl Level for u8 {
    fn identity(extreme: Extreme) -> Self {
        match extreme {
            Extreme::Max => u8::MIN,
            Extreme::Min => u8::MAX,
        }
    }
}

#[inline]
fn pick<T: Level>(extreme: Extreme, a: T, b: T) -> T {
    match extreme {
        Extreme::Max => {
            if b > a {
                b
            } else {
                a
            }
        }
        Extreme::Min => {
            if b < a {
                b
            } else {
                a
            }
        }
    }
}

/// Scratch space for [`running_line`], reused across the lines of a plane.
struct Scratch<T> {
    padded: Vec<T>,
    forward: Vec<T>,
    backward: Vec<T>,
}

/// The running extreme of `line` over windows `[i − r, i + r]` (clipped to the line) into `out`.
fn running_line<T: Level>(
    line: &[T],
    out: &mut [T],
    r: usize,
    extreme: Extreme,
    s: &mut Scratch<T>,
) {
    let n = line.len();
    if n == 0 {
        return;
    }
    let k = 2 * r + 1;
    let id = T::identity(extreme);
    // Padded line: r identities, the line, r identities; padded index p ↔ line index p − r.
    let len = n + 2 * r;
    s.padded.clear();
    s.padded.resize(len, id);
    s.padded[r..r + n].copy_from_slice(line);
    s.forward.resize(len, id);
    s.backward.resize(len, id);
    for start in (0..len).step_by(k) {
        let end = (start + k).min(len);
        let mut acc = id;
        for p in start..end {
            acc = pick(extreme, acc, s.padded[p]);
            s.forward[p] = acc;
        }
        let mut acc = id;
        for p in (start..end).rev() {
            acc = pick(extreme, acc, s.padded[p]);
            s.backward[p] = acc;
        }
    }
    // Line index i's window is padded [i, i + 2r].
    for (i, o) in out.iter_mut().enumerate().take(n) {
        *o = pick(extreme, s.backward[i], s.forward[i + 2 * r]);
    }
}

/// Running extreme of a plane over the `(2r + 1)²` window around each pixel, clipped to the
/// plane.
pub(crate) fn running_extreme<T: Level>(plane: &Plane<T>, r: usize, extreme: Extreme) -> Plane<T> {
    let (w, h) = plane.dimensions();
    let id = T::identity(extreme);
    let mut scratch = Scratch {
        padded: Vec::new(),
        forward: Vec::new(),
        backward: Vec::new(),
    };
    let mut rows = Plane::new(w, h, id);
    for (line, out) in plane.rows().zip(rows.rows_mut()) {
        running_line(line, out, r, extreme, &mut scratch);
    }
    let mut out = Plane::new(w, h, id);
    let mut column = vec![id; h];
    let mut filtered = vec![id; h];
    for x in 0..w {
        for y in 0..h {
            column[y] = rows[(x, y)];
        }
        running_line(&column, &mut filtered, r, extreme, &mut scratch);
        for y in 0..h {
            out[(x, y)] = filtered[y];
        }
    }
    out
}

/// Grey dilation of a byte plane by a `(2r + 1)²` square, clipped to the plane.
pub(crate) fn max_filter(src: &Plane<u8>, r: usize) -> Plane<u8> {
    running_extreme(src, r, Extreme::Max)
}

/// Grey erosion of a byte plane by a `(2r + 1)²` square, clipped to the plane.
pub(crate) fn min_filter(src: &Plane<u8>, r: usize) -> Plane<u8> {
    running_extreme(src, r, Extreme::Min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The direct definition: every pixel of the clipped window.
    fn naive<T: Level>(plane: &Plane<T>, r: usize, extreme: Extreme) -> Plane<T> {
        let (w, h) = plane.dimensions();
        Plane::from_fn(w, h, |x, y| {
            let mut v = T::identity(extreme);
            for yy in y.saturating_sub(r)..=(y + r).min(h - 1) {
                for xx in x.saturating_sub(r)..=(x + r).min(w - 1) {
                    v = pick(extreme, v, plane[(xx, yy)]);
                }
            }
            v
        })
    }

    proptest! {
        #[test]
        fn matches_the_direct_window_on_u8(
            (w, h, plane) in (1usize..24, 1usize..24)
                .prop_flat_map(|(w, h)| (Just(w), Just(h), prop::collection::vec(any::<u8>(), w * h))),
            r in 0usize..12,
            max in any::<bool>(),
        ) {
            let e = if max { Extreme::Max } else { Extreme::Min };
            let plane = Plane::from_vec(w, h, plane);
            prop_assert_eq!(running_extreme(&plane, r, e), naive(&plane, r, e));
        }

        #[test]
        fn matches_the_direct_window_on_f32(
            (w, h, plane) in (1usize..20, 1usize..20)
                .prop_flat_map(|(w, h)| (Just(w), Just(h), prop::collection::vec(-1.0e3f32..1.0e3, w * h))),
            r in 0usize..9,
            max in any::<bool>(),
        ) {
            let e = if max { Extreme::Max } else { Extreme::Min };
            let plane = Plane::from_vec(w, h, plane);
            prop_assert_eq!(running_extreme(&plane, r, e), naive(&plane, r, e));
        }
    }

    #[test]
    fn a_single_bright_pixel_grows_into_a_square() {
        let (w, h) = (9, 7);
        let mut plane = Plane::new(w, h, 0u8);
        plane[(4, 3)] = 200;
        let out = max_filter(&plane, 2);
        for y in 0..h {
            for x in 0..w {
                let inside = (2..=6).contains(&x) && (1..=5).contains(&y);
                assert_eq!(out[(x, y)], if inside { 200 } else { 0 }, "({x}, {y})");
            }
        }
    }
}
