//! Connected components of a binary buffer (8-connectivity), with per-component statistics.
//!
//! A classic two-pass labelling with a union-find over provisional labels: one pass over the
//! pixels, one over the labels, no recursion and no per-pixel allocation. imageproc's
//! `connected_components` would do the same job but returns an image we would have to scan again
//! for statistics; here the bounding boxes and areas come out of the second pass directly.

use hpl_core::BBox;

/// One connected component.
#[derive(Debug, Clone, Copy)]
pub struct Component {
    /// Tight box around the component's pixels.
    pub bbox: BBox,
    /// Number of pixels.
    pub area: u32,
}

/// Labels of every pixel (0 = background, `k + 1` = component `k`) and the components.
pub struct Labels {
    /// Width of the labelled buffer.
    pub width: usize,
    /// Per-pixel labels.
    pub labels: Vec<u32>,
    /// Components, indexed by label − 1.
    pub components: Vec<Component>,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) -> u32 {
    let ra = find(parent, a);
    let rb = find(parent, b);
    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
    parent[hi as usize] = lo;
    lo
}

/// Labels the non-zero pixels of `ink` (`width × height`, row-major).
pub fn label(ink: &[u8], width: usize, height: usize) -> Labels {
    let mut labels = vec![0u32; width * height];
    let mut parent: Vec<u32> = vec![0];
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            if ink[i] == 0 {
                continue;
            }
            let mut l = 0u32;
            let consider = |n: u32, l: &mut u32, parent: &mut Vec<u32>| {
                if n != 0 {
                    *l = if *l == 0 { n } else { union(parent, *l, n) };
                }
            };
            if x > 0 {
                consider(labels[i - 1], &mut l, &mut parent);
            }
            if y > 0 {
                let up = i - width;
                if x > 0 {
                    consider(labels[up - 1], &mut l, &mut parent);
                }
                consider(labels[up], &mut l, &mut parent);
                if x + 1 < width {
                    consider(labels[up + 1], &mut l, &mut parent);
                }
            }
            if l == 0 {
                l = parent.len() as u32;
                parent.push(l);
            }
            labels[i] = l;
        }
    }
    // Resolve to compact labels.
    let mut compact = vec![0u32; parent.len()];
    let mut next = 0u32;
    for p in 1..parent.len() as u32 {
        let r = find(&mut parent, p);
        if r == p {
            next += 1;
            compact[p as usize] = next;
        } else {
            compact[p as usize] = compact[r as usize];
        }
    }
    let mut comps = vec![
        Component {
            bbox: BBox {
                x0: u32::MAX,
                y0: u32::MAX,
                x1: 0,
                y1: 0
            },
            area: 0
        };
        next as usize
    ];
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            let l = labels[i];
            if l == 0 {
                continue;
            }
            let c = compact[l as usize];
            labels[i] = c;
            let comp = &mut comps[c as usize - 1];
            comp.area += 1;
            let b = &mut comp.bbox;
            b.x0 = b.x0.min(x as u32);
            b.y0 = b.y0.min(y as u32);
            b.x1 = b.x1.max(x as u32 + 1);
            b.y1 = b.y1.max(y as u32 + 1);
        }
    }
    Labels {
        width,
        labels,
        components: comps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_u_shape_as_one() {
        // A "U": two arms joined at the bottom must be one component.
        let w = 5;
        let ink = [
            1, 0, 0, 0, 1, //
            1, 0, 0, 0, 1, //
            1, 1, 1, 1, 1, //
            0, 0, 0, 0, 0, //
            0, 1, 0, 0, 1, //
        ];
        let l = label(&ink, w, 5);
        assert_eq!(l.components.len(), 3);
        assert_eq!(l.components[0].area, 9);
        assert_eq!(l.components[0].bbox, BBox::new(0, 0, 5, 3));
        // Diagonal neighbours connect.
        let ink = [1, 0, 0, 1];
        assert_eq!(label(&ink, 2, 2).components.len(), 1);
    }
}
