//! 4-connected regions of a mask: their labels, and the mask with its holes filled.
//!
//! The labelling is imageproc's `connected_components` (4-connectivity), which numbers the
//! regions in the raster order of their first pixel; hole filling labels the mask's complement
//! and keeps the regions that reach the border. (The 8-connected labelling of ink, with
//! per-component statistics, is [`crate::filters::components`].)

use crate::plane::Plane;
use image::{GrayImage, Luma};
use imageproc::region_labelling::{Connectivity, connected_components};

/// The 4-connected regions of the non-zero pixels of `on`: each pixel's region, numbered from
/// 1 in the raster order of the regions' first pixels (0 off the mask), and the number of
/// regions.
pub(crate) fn label4(on: &Plane<u8>) -> (Plane<u32>, u32) {
    let (w, h) = on.dimensions();
    // Neighbours join when their values are equal: every set pixel gets the same one.
    let binary = on.map(|&v| if v != 0 { 255 } else { 0 });
    let image = GrayImage::from_raw(w as u32, h as u32, binary.into_vec())
        .expect("a plane holds width × height bytes");
    let labels = connected_components(&image, Connectivity::Four, Luma([0u8])).into_raw();
    let count = labels.iter().copied().max().unwrap_or(0);
    (Plane::from_vec(w, h, labels), count)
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
