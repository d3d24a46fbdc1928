//! Connected components of a binary buffer (8-connectivity), with per-component statistics.
//!
//! The pieces are found on runs of inked pixels ([`crate::filters::runs`]), and the labels,
//! boxes and areas are filled in run by run. Components are numbered in the raster order of
//! their first pixel, as a classic pixel-by-pixel two-pass labelling numbers them (a property
//! test checks the two agree). Written by hand: imageproc's `connected_components` labels pixel
//! by pixel and returns an image to scan again for the statistics.

use crate::filters::runs::{Run, pieces};
use crate::plane::Plane;
use hpl_core::BBox;

/// One connected component.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Component {
    /// Tight box around the component's pixels.
    pub bbox: BBox,
    /// Number of pixels.
    pub area: u32,
}

/// Labels of every pixel (0 = background, `k + 1` = component `k`) and the components.
pub(crate) struct Labels {
    /// Per-pixel labels.
    pub labels: Plane<u32>,
    /// Components, indexed by label − 1.
    pub components: Vec<Component>,
    /// The runs of ink pixels the components are made of, in raster order.
    pub runs: Vec<Run>,
    /// The label of each run.
    pub run_labels: Vec<u32>,
}

/// Labels the non-zero pixels of `ink`.
pub(crate) fn label(ink: &Plane<u8>) -> Labels {
    let pieces = pieces(ink);
    let mut labels = Plane::new(ink.width(), ink.height(), 0u32);
    // Components are numbered by their first run, in raster order (see [`crate::filters::runs`]).
    let mut number = vec![0u32; pieces.runs.len()];
    let mut comps: Vec<Component> = Vec::new();
    for (r, (run, &first)) in pieces.runs.iter().zip(&pieces.first).enumerate() {
        if first as usize == r {
            comps.push(Component {
                bbox: BBox {
                    x0: run.x0,
                    y0: run.y,
                    x1: run.x1,
                    y1: run.y + 1,
                },
                area: 0,
            });
            number[r] = comps.len() as u32;
        } else {
            number[r] = number[first as usize];
        }
        let l = number[r];
        let comp = &mut comps[l as usize - 1];
        comp.area += run.x1 - run.x0;
        let b = &mut comp.bbox;
        b.x0 = b.x0.min(run.x0);
        b.x1 = b.x1.max(run.x1);
        b.y1 = run.y + 1;
        labels.row_mut(run.y as usize)[run.x0 as usize..run.x1 as usize].fill(l);
    }
    Labels {
        labels,
        components: comps,
        runs: pieces.runs,
        run_labels: number,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reference: the classic pixel-by-pixel two-pass labelling with union–find over
    /// provisional labels.
    fn two_pass(ink: &[u8], width: usize, height: usize) -> (Vec<u32>, Vec<(BBox, u32)>) {
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                x = parent[x as usize];
            }
            x
        }
        let mut labels = vec![0u32; width * height];
        let mut parent: Vec<u32> = vec![0];
        for y in 0..height {
            for x in 0..width {
                let i = y * width + x;
                if ink[i] == 0 {
                    continue;
                }
                let mut near = Vec::new();
                if x > 0 {
                    near.push(labels[i - 1]);
                }
                if y > 0 {
                    let up = i - width;
                    if x > 0 {
                        near.push(labels[up - 1]);
                    }
                    near.push(labels[up]);
                    if x + 1 < width {
                        near.push(labels[up + 1]);
                    }
                }
                let mut l = 0u32;
                for n in near.into_iter().filter(|&n| n != 0) {
                    if l == 0 {
                        l = find(&mut parent, n);
                    } else {
                        let (a, b) = (find(&mut parent, l), find(&mut parent, n));
                        parent[a.max(b) as usize] = a.min(b);
                        l = a.min(b);
                    }
                }
                if l == 0 {
                    l = parent.len() as u32;
                    parent.push(l);
                }
                labels[i] = l;
            }
        }
        let mut compact = vec![0u32; parent.len()];
        let mut next = 0;
        for p in 1..parent.len() as u32 {
            let r = find(&mut parent, p);
            if r == p {
                next += 1;
                compact[p as usize] = next;
            } else {
                compact[p as usize] = compact[r as usize];
            }
        }
        let empty = BBox {
            x0: u32::MAX,
            y0: u32::MAX,
            x1: 0,
            y1: 0,
        };
        let mut comps = vec![(empty, 0u32); next as usize];
        for y in 0..height {
            for x in 0..width {
                let i = y * width + x;
                if labels[i] == 0 {
                    continue;
                }
                labels[i] = compact[labels[i] as usize];
                let (b, area) = &mut comps[labels[i] as usize - 1];
                *area += 1;
                b.x0 = b.x0.min(x as u32);
                b.y0 = b.y0.min(y as u32);
                b.x1 = b.x1.max(x as u32 + 1);
                b.y1 = b.y1.max(y as u32 + 1);
            }
        }
        (labels, comps)
    }

    proptest! {
        #[test]
        fn runs_label_as_the_two_pass_labelling_does(
            w in 1usize..40, h in 1usize..30, density in 0.1f64..0.7,
            noise in proptest::collection::vec(0.0f64..1.0, 40 * 30)
        ) {
            let ink: Vec<u8> = noise[..w * h].iter().map(|&v| u8::from(v < density)).collect();
            let got = label(&Plane::from_vec(w, h, ink.clone()));
            let (labels, comps) = two_pass(&ink, w, h);
            prop_assert_eq!(got.labels.as_slice(), &labels[..]);
            let got: Vec<(BBox, u32)> = got.components.iter().map(|c| (c.bbox, c.area)).collect();
            prop_assert_eq!(got, comps);
        }
    }

    #[test]
    fn labels_u_shape_as_one() {
        // A "U": two arms joined at the bottom must be one component.
        let ink = vec![
            1, 0, 0, 0, 1, //
            1, 0, 0, 0, 1, //
            1, 1, 1, 1, 1, //
            0, 0, 0, 0, 0, //
            0, 1, 0, 0, 1, //
        ];
        let l = label(&Plane::from_vec(5, 5, ink));
        assert_eq!(l.components.len(), 3);
        assert_eq!(l.components[0].area, 9);
        assert_eq!(l.components[0].bbox, BBox::new(0, 0, 5, 3));
        // Diagonal neighbours connect.
        let ink = Plane::from_vec(2, 2, vec![1, 0, 0, 1]);
        assert_eq!(label(&ink).components.len(), 1);
    }
}
