//! Binary morphology: 3×3 dilation, erosion and closing; erosion by a cross; erosion,
//! dilation and opening by larger squares.
//!
//! Design choices:
//! - **3×3, clipped**: the 3×3 operations pick the maximum or minimum over the window inside
//!   the plane (the outside counts as neither ink nor paper). Separable, over whole rows
//!   (shifted slices, no per-pixel tests) so that the compiler vectorises them, and the closing
//!   works in buffers the caller already has: on a whole page a fresh picture-sized buffer
//!   costs about as much in page faults as a pass over it.
//! - **Cross and larger squares, outside as paper**: [`erode_cross`] and [`erode_square`] count
//!   the outside of the plane as paper (a shape touching the edge loses its edge); the squares
//!   by prefix sums along rows and then columns, in constant time per pixel whatever the
//!   radius.
//! - Written by hand: imageproc's binary morphology goes through a distance transform, pixel
//!   by pixel, several times slower than these passes on the page's closing (see
//!   docs/notes-vision.md), and its erosion never counts the outside as paper.

use crate::plane::Plane;

/// 3×3 dilation, the window clipped to the plane.
pub(crate) fn dilate3(src: &Plane<u8>) -> Plane<u8> {
    pick3(src, u8::max)
}

/// 3×3 erosion, the window clipped to the plane (the outside counts as neither).
pub(crate) fn erode3(src: &Plane<u8>) -> Plane<u8> {
    pick3(src, u8::min)
}

/// 3×3 closing (dilation, then erosion) of `buf` in place, `scratch` as large: the same as
/// `erode3(&dilate3(buf))`.
pub(crate) fn close3_in_place(buf: &mut Plane<u8>, scratch: &mut Plane<u8>) {
    pick3_in_place(buf, scratch, u8::max);
    pick3_in_place(buf, scratch, u8::min);
}

fn pick3(src: &Plane<u8>, op: impl Fn(u8, u8) -> u8 + Copy) -> Plane<u8> {
    let mut out = src.clone();
    let mut scratch = Plane::new(src.width(), src.height(), 0);
    pick3_in_place(&mut out, &mut scratch, op);
    out
}

/// The separable 3×3 pick over `buf` itself, with `scratch` (as large) for the row pass: each
/// row into `scratch`, then each column of it back into `buf`.
fn pick3_in_place(buf: &mut Plane<u8>, scratch: &mut Plane<u8>, op: impl Fn(u8, u8) -> u8 + Copy) {
    let (w, h) = buf.dimensions();
    assert_eq!(
        scratch.dimensions(),
        (w, h),
        "scratch as large as the plane"
    );
    if w == 0 || h == 0 {
        return;
    }
    for (row, t) in buf.rows().zip(scratch.rows_mut()) {
        t.copy_from_slice(row);
        if w > 1 {
            for ((o, &l), &r) in t[1..w - 1].iter_mut().zip(&row[..w - 2]).zip(&row[2..]) {
                *o = op(op(*o, l), r);
            }
            t[0] = op(row[0], row[1]);
            t[w - 1] = op(row[w - 1], row[w - 2]);
        }
    }
    for y in 0..h {
        let o = buf.row_mut(y);
        o.copy_from_slice(scratch.row(y));
        if y > 0 {
            for (v, &a) in o.iter_mut().zip(scratch.row(y - 1)) {
                *v = op(*v, a);
            }
        }
        if y + 1 < h {
            for (v, &b) in o.iter_mut().zip(scratch.row(y + 1)) {
                *v = op(*v, b);
            }
        }
    }
}

/// Erosion by the cross of a pixel and its four neighbours, the outside of the plane counting
/// as paper: the bitwise and of the five (0 on the plane's border).
pub(crate) fn erode_cross(mask: &Plane<u8>) -> Plane<u8> {
    let (w, h) = mask.dimensions();
    let m = mask.as_slice();
    let mut out = Plane::new(w, h, 0u8);
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let i = y * w + x;
            out[(x, y)] = m[i] & m[i - 1] & m[i + 1] & m[i - w] & m[i + w];
        }
    }
    out
}

/// Erosion by a `(2r + 1)²` square, the outside of the plane counting as paper: 1 where the
/// whole window lies inside the plane and is set, else 0.
pub(crate) fn erode_square(mask: &Plane<u8>, r: usize) -> Plane<u8> {
    columns_pass(&rows_pass(mask, r, Pick::All), r, Pick::All)
}

/// Dilation by a `(2r + 1)²` square, the window clipped to the plane: 1 where any pixel of it
/// is set, else 0.
pub(crate) fn dilate_square(mask: &Plane<u8>, r: usize) -> Plane<u8> {
    columns_pass(&rows_pass(mask, r, Pick::Any), r, Pick::Any)
}

/// Opening by a `(2r + 1)²` square ([`erode_square`], then [`dilate_square`]): parts of the
/// mask narrower than the square go, what remains keeps its shape. Nothing changes at `r = 0`.
pub(crate) fn open_square(mask: &mut Plane<u8>, r: usize) {
    if r == 0 || mask.width() == 0 || mask.height() == 0 {
        return;
    }
    *mask = dilate_square(&erode_square(mask, r), r);
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Pick {
    /// Every pixel of the window, all inside the plane (erosion).
    All,
    /// Any pixel of the window (dilation).
    Any,
}

impl Pick {
    /// The pick of a window of `2r + 1` around position `k` of a line `len` long, holding
    /// `ones` set pixels inside the line.
    #[inline]
    fn of(self, ones: u32, k: usize, r: usize, len: usize) -> u8 {
        u8::from(match self {
            Pick::All => k >= r && k + r < len && ones as usize == 2 * r + 1,
            Pick::Any => ones > 0,
        })
    }
}

/// The `(2r + 1)` window along each row, by prefix sums of the set pixels.
fn rows_pass(src: &Plane<u8>, r: usize, pick: Pick) -> Plane<u8> {
    let (w, h) = src.dimensions();
    let mut out = Plane::new(w, h, 0u8);
    let mut prefix = vec![0u32; w + 1];
    for (row, o) in src.rows().zip(out.rows_mut()) {
        for (k, &v) in row.iter().enumerate() {
            prefix[k + 1] = prefix[k] + u32::from(v != 0);
        }
        for (k, o) in o.iter_mut().enumerate() {
            let ones = prefix[(k + r + 1).min(w)] - prefix[k.saturating_sub(r)];
            *o = pick.of(ones, k, r, w);
        }
    }
    out
}

/// The `(2r + 1)` window along each column: the set pixels of the window's rows, counted in a
/// running sum per column that gains the row entering the window and loses the row leaving it,
/// row by row.
fn columns_pass(src: &Plane<u8>, r: usize, pick: Pick) -> Plane<u8> {
    let (w, h) = src.dimensions();
    let mut out = Plane::new(w, h, 0u8);
    let mut ones = vec![0u32; w];
    let add = |ones: &mut [u32], row: &[u8]| {
        for (n, &v) in ones.iter_mut().zip(row) {
            *n += u32::from(v != 0);
        }
    };
    for y in 0..r.min(h) {
        add(&mut ones, src.row(y));
    }
    for y in 0..h {
        if y + r < h {
            add(&mut ones, src.row(y + r));
        }
        if y > r {
            for (n, &v) in ones.iter_mut().zip(src.row(y - r - 1)) {
                *n -= u32::from(v != 0);
            }
        }
        for (o, &n) in out.row_mut(y).iter_mut().zip(&ones) {
            *o = pick.of(n, y, r, h);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filters::naive_window;
    use proptest::prelude::*;

    fn plane(w: usize, h: usize, src: &[u8]) -> Plane<u8> {
        Plane::from_vec(w, h, src[..w * h].to_vec())
    }

    /// Erosion by the definition: every pixel of the window inside the plane and set.
    fn naive_erode(src: &Plane<u8>, r: usize) -> Plane<u8> {
        let (w, h) = src.dimensions();
        Plane::from_fn(w, h, |x, y| {
            let inside = x >= r && y >= r && x + r < w && y + r < h;
            let all = (y.saturating_sub(r)..=(y + r).min(h - 1))
                .all(|yy| (x.saturating_sub(r)..=(x + r).min(w - 1)).all(|xx| src[(xx, yy)] != 0));
            u8::from(inside && all)
        })
    }

    proptest! {
        #[test]
        fn three_by_three_picks_match_the_window(
            w in 1usize..14, h in 1usize..14,
            src in proptest::collection::vec(any::<u8>(), 14 * 14)
        ) {
            let src = plane(w, h, &src);
            let max = naive_window(&src, 1, |v| *v.iter().max().unwrap());
            let min = naive_window(&src, 1, |v| *v.iter().min().unwrap());
            prop_assert_eq!(dilate3(&src), max.clone());
            prop_assert_eq!(erode3(&src), min);
            let mut closed = src.clone();
            close3_in_place(&mut closed, &mut Plane::new(w, h, 7));
            prop_assert_eq!(closed, naive_window(&max, 1, |v| *v.iter().min().unwrap()));
        }

        #[test]
        fn squares_match_their_definitions(
            w in 1usize..30, h in 1usize..30, r in 0usize..6,
            bits in proptest::collection::vec(any::<bool>(), 30 * 30)
        ) {
            let src = Plane::from_fn(w, h, |x, y| u8::from(bits[y * 30 + x]));
            let eroded = naive_erode(&src, r);
            prop_assert_eq!(erode_square(&src, r), eroded.clone());
            let any = |v: &mut Vec<u8>| u8::from(v.iter().any(|&p| p != 0));
            prop_assert_eq!(dilate_square(&src, r), naive_window(&src, r, any));
            let mut opened = src.clone();
            open_square(&mut opened, r);
            let want = if r == 0 { src } else { naive_window(&eroded, r, any) };
            prop_assert_eq!(opened, want);
        }
    }

    proptest! {
        #[test]
        fn the_cross_matches_its_definition(
            w in 1usize..20, h in 1usize..20,
            bits in proptest::collection::vec(any::<bool>(), 20 * 20)
        ) {
            let src = Plane::from_fn(w, h, |x, y| u8::from(bits[y * 20 + x]));
            let want = Plane::from_fn(w, h, |x, y| {
                let (l, u) = (x.wrapping_sub(1), y.wrapping_sub(1));
                let near = [(x, y), (l, y), (x + 1, y), (x, u), (x, y + 1)];
                u8::from(near.iter().all(|&(nx, ny)| nx < w && ny < h && src[(nx, ny)] != 0))
            });
            prop_assert_eq!(erode_cross(&src), want);
        }
    }

    #[test]
    fn opening_cuts_a_thin_strip_off_a_square() {
        // A 20 px square with a 4 px strip leaving it to the right.
        let mut m = Plane::from_fn(40, 30, |x, y| {
            u8::from(
                (5..25).contains(&x) && (5..25).contains(&y)
                    || (25..38).contains(&x) && (12..16).contains(&y),
            )
        });
        open_square(&mut m, 3);
        assert_eq!(m[(32, 14)], 0, "the strip is cut off");
        assert_eq!(m[(14, 14)], 1, "the square stays");
        assert_eq!(m[(5, 5)], 1, "square corners survive a square opening");
        assert_eq!(m.count_set(), 400);
    }
}

#[cfg(test)]
mod against_imageproc {
    use super::*;
    use imageproc::distance_transform::Norm;
    use proptest::prelude::*;
    use std::time::Instant;

    fn random_mask(w: usize, h: usize, seed: u32) -> Plane<u8> {
        let mut state = seed;
        Plane::from_fn(w, h, |_, _| {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            u8::from((state >> 16).is_multiple_of(5))
        })
    }

    fn same(ours: &Plane<u8>, theirs: &image::GrayImage) -> bool {
        (ours.as_slice().iter().zip(theirs.as_raw())).all(|(&a, &b)| (a != 0) == (b != 0))
    }

    proptest! {
        /// imageproc's closing and erosion by the 3×3 square (`Norm::LInf`, 1) give what these
        /// give: the choice between them is one of speed only.
        #[test]
        fn imageproc_gives_the_same_3x3_closing_and_erosion(
            w in 1usize..40, h in 1usize..40, seed in any::<u32>()
        ) {
            let src = random_mask(w, h, seed);
            let gray = src.map(|&v| v * 255).into_gray();
            let mut closed = src.clone();
            close3_in_place(&mut closed, &mut Plane::new(w, h, 0));
            prop_assert!(same(&closed, &imageproc::morphology::close(&gray, Norm::LInf, 1)));
            prop_assert!(same(&erode3(&src), &imageproc::morphology::erode(&gray, Norm::LInf, 1)));
        }
    }

    /// The reason these are not imageproc's: on a page's binary map the 3×3 closing here is
    /// many times faster. Prints both times:
    /// `cargo test --release -p hpl-vision --lib imageproc -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn the_page_closing_is_faster_than_imageprocs() {
        for (w, h) in [(1008usize, 756usize), (1600, 1200)] {
            let src = random_mask(w, h, 1);
            let gray = src.map(|&v| v * 255).into_gray();
            let n = 20;
            let t = Instant::now();
            for _ in 0..n {
                let mut ours = src.clone();
                close3_in_place(&mut ours, &mut Plane::new(w, h, 0));
                std::hint::black_box(ours);
            }
            let ours = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
            let t = Instant::now();
            for _ in 0..n {
                std::hint::black_box(imageproc::morphology::close(&gray, Norm::LInf, 1));
            }
            let theirs = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
            println!("{w}×{h} closing: {ours:.2} ms here, {theirs:.2} ms with imageproc");
            assert!(ours < theirs / 2.0, "{ours:.2} ms against {theirs:.2} ms");
        }
    }
}
