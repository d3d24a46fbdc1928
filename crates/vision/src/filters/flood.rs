//! 4-connected regions of a mask: their labels, and the mask with its holes filled.
//!
//! The regions are found on runs ([`crate::filters::runs`], 4-connectivity) and numbered in
//! the raster order of their first pixel; hole filling labels the mask's complement and keeps
//! the regions that reach the border. (The 8-connected labelling of ink, with per-component
//! statistics, is [`crate::filters::components`].) Written by hand: imageproc's
//! `connected_components` gives the same labels through a union–find over every pixel, several
//! times slower on the layout's block maps and a card's crop (see docs/notes-vision.md).

use crate::filters::runs::{Connectivity, pieces_with};
use crate::plane::Plane;

/// The 4-connected regions of the non-zero pixels of `on`: each pixel's region, numbered from
/// 1 in the raster order of the regions' first pixels (0 off the mask), and the number of
/// regions.
pub(crate) fn label4(on: &Plane<u8>) -> (Plane<u32>, u32) {
    let pieces = pieces_with(on, Connectivity::Four);
    let mut labels = Plane::new(on.width(), on.height(), 0u32);
    // A region is numbered by its first run, which comes first in raster order.
    let mut number = vec![0u32; pieces.runs.len()];
    let mut count = 0;
    for (r, (run, &first)) in pieces.runs.iter().zip(&pieces.first).enumerate() {
        number[r] = if first as usize == r {
            count += 1;
            count
        } else {
            number[first as usize]
        };
        labels.row_mut(run.y as usize)[run.x0 as usize..run.x1 as usize].fill(number[r]);
    }
    (labels, count)
}

/// `region` with its holes filled: 1 on the region and on every pixel that the plane's border
/// cannot reach through 4-connected pixels outside the region, 0 elsewhere.
pub(crate) fn fill_holes(region: &Plane<u8>) -> Plane<u8> {
    let (w, h) = region.dimensions();
    let (outside, count) = label4(&region.map(|&v| u8::from(v == 0)));
    let mut reaches_border = vec![false; count as usize + 1];
    for y in 0..h {
        let step = if y == 0 || y + 1 == h {
            1
        } else {
            w.max(2) - 1
        };
        for x in (0..w).step_by(step) {
            reaches_border[outside[(x, y)] as usize] = true;
        }
    }
    reaches_border[0] = false;
    outside.map(|&l| u8::from(!reaches_border[l as usize]))
}

#[cfg(test)]
mod tests {
    use super::{fill_holes, label4};
    use crate::plane::Plane;
    use proptest::prelude::*;

    /// The definition of the labels: a flood from each unlabelled pixel in raster order.
    fn flood_labels(on: &Plane<u8>) -> (Plane<u32>, u32) {
        let (w, h) = on.dimensions();
        let mut labels = Plane::new(w, h, 0u32);
        let mut next = 0;
        for y in 0..h {
            for x in 0..w {
                if on[(x, y)] == 0 || labels[(x, y)] != 0 {
                    continue;
                }
                next += 1;
                let mut stack = vec![(x, y)];
                labels[(x, y)] = next;
                while let Some((x, y)) = stack.pop() {
                    let near = [
                        (x.wrapping_sub(1), y),
                        (x + 1, y),
                        (x, y.wrapping_sub(1)),
                        (x, y + 1),
                    ];
                    for (nx, ny) in near {
                        if nx < w && ny < h && on[(nx, ny)] != 0 && labels[(nx, ny)] == 0 {
                            labels[(nx, ny)] = next;
                            stack.push((nx, ny));
                        }
                    }
                }
            }
        }
        (labels, next)
    }

    /// The definition of the filling: the outside grows from the border until it stops.
    fn grown_from_the_border(region: &Plane<u8>) -> Plane<u8> {
        let (w, h) = region.dimensions();
        let mut outside = Plane::from_fn(w, h, |x, y| {
            region[(x, y)] == 0 && (x == 0 || y == 0 || x + 1 == w || y + 1 == h)
        });
        loop {
            let grown = Plane::from_fn(w, h, |x, y| {
                let near = [
                    (x.wrapping_sub(1), y),
                    (x + 1, y),
                    (x, y.wrapping_sub(1)),
                    (x, y + 1),
                ];
                outside[(x, y)]
                    || region[(x, y)] == 0
                        && near
                            .iter()
                            .any(|&(nx, ny)| nx < w && ny < h && outside[(nx, ny)])
            });
            if grown == outside {
                return outside.map(|&o| u8::from(!o));
            }
            outside = grown;
        }
    }

    proptest! {
        /// imageproc's labelling (4-connectivity) numbers the regions the same way. From 2×2
        /// up: imageproc 0.27's `connected_components` panics on a 1×1 picture of one ink
        /// pixel (the flood reference above covers the smallest sizes).
        #[test]
        fn labels_are_imageprocs(
            w in 2usize..30, h in 2usize..30,
            bits in proptest::collection::vec(0u8..2, 30 * 30)
        ) {
            use imageproc::region_labelling::{Connectivity, connected_components};
            let on = Plane::from_fn(w, h, |x, y| bits[y * 30 + x] * 255);
            let theirs = connected_components(&on.clone().into_gray(), Connectivity::Four, image::Luma([0u8]));
            let (ours, _) = label4(&on);
            prop_assert_eq!(ours.as_slice(), theirs.as_raw().as_slice());
        }

        #[test]
        fn labels_are_those_of_a_flood_in_raster_order(
            w in 1usize..30, h in 1usize..30,
            bits in proptest::collection::vec(0u8..3, 30 * 30)
        ) {
            let on = Plane::from_fn(w, h, |x, y| bits[y * 30 + x]);
            prop_assert_eq!(label4(&on), flood_labels(&on));
        }

        #[test]
        fn filling_keeps_what_the_border_cannot_reach(
            w in 1usize..30, h in 1usize..30, density in 0.2f64..0.8,
            noise in proptest::collection::vec(0.0f64..1.0, 30 * 30)
        ) {
            let region = Plane::from_fn(w, h, |x, y| u8::from(noise[y * 30 + x] < density));
            prop_assert_eq!(fill_holes(&region), grown_from_the_border(&region));
        }
    }
}

#[cfg(test)]
mod speed {
    use super::label4;
    use crate::plane::Plane;
    use std::time::Instant;

    /// The reason the labelling is not imageproc's: on a squared card's bright pixels (a crop
    /// the size of a card's, cut into cells by its grid) it is several times faster. Prints
    /// both times:
    /// `cargo test --release -p hpl-vision --lib labelling -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn the_labelling_is_faster_than_imageprocs() {
        use imageproc::region_labelling::{Connectivity, connected_components};
        let (w, h) = (300, 220);
        let on = Plane::from_fn(w, h, |x, y| {
            let grid = x % 18 < 2 || y % 18 < 2;
            let edge = x < 6 || y < 6 || x + 6 >= w || y + 6 >= h;
            if grid || edge { 0 } else { 255 }
        });
        let gray = on.clone().into_gray();
        let n = 50;
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(label4(&on));
        }
        let ours = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(connected_components(
                &gray,
                Connectivity::Four,
                image::Luma([0u8]),
            ));
        }
        let theirs = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
        println!("{w}×{h} labelling: {ours:.3} ms here, {theirs:.3} ms with imageproc");
        assert!(ours < theirs / 2.0, "{ours:.3} ms against {theirs:.3} ms");
    }
}
