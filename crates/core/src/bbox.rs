//! Axis-aligned boxes in pixel coordinates.

use serde::{Deserialize, Serialize};

/// A half-open pixel box `[x0, x1) × [y0, y1)`; serialised as `[x0, y0, x1, y1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(from = "[u32; 4]", into = "[u32; 4]")]
pub struct BBox {
    /// Left edge (inclusive).
    pub x0: u32,
    /// Top edge (inclusive).
    pub y0: u32,
    /// Right edge (exclusive).
    pub x1: u32,
    /// Bottom edge (exclusive).
    pub y1: u32,
}

impl From<[u32; 4]> for BBox {
    fn from([x0, y0, x1, y1]: [u32; 4]) -> Self {
        BBox { x0, y0, x1, y1 }
    }
}

impl From<BBox> for [u32; 4] {
    fn from(b: BBox) -> Self {
        [b.x0, b.y0, b.x1, b.y1]
    }
}

impl BBox {
    /// A box from its edges; the corners are put in order.
    pub fn new(x0: u32, y0: u32, x1: u32, y1: u32) -> BBox {
        BBox {
            x0: x0.min(x1),
            y0: y0.min(y1),
            x1: x0.max(x1),
            y1: y0.max(y1),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// Area in pixels.
    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    /// Centre point.
    pub fn center(&self) -> (f64, f64) {
        (
            (self.x0 as f64 + self.x1 as f64) / 2.0,
            (self.y0 as f64 + self.y1 as f64) / 2.0,
        )
    }

    /// The smallest box containing both.
    pub fn union(&self, other: &BBox) -> BBox {
        BBox {
            x0: self.x0.min(other.x0),
            y0: self.y0.min(other.y0),
            x1: self.x1.max(other.x1),
            y1: self.y1.max(other.y1),
        }
    }

    /// Area of the overlap (0 when disjoint).
    pub fn intersection_area(&self, other: &BBox) -> u64 {
        let w = self.x1.min(other.x1).saturating_sub(self.x0.max(other.x0));
        let h = self.y1.min(other.y1).saturating_sub(self.y0.max(other.y0));
        w as u64 * h as u64
    }

    /// Intersection over union, in `[0, 1]`.
    pub fn iou(&self, other: &BBox) -> f64 {
        let inter = self.intersection_area(other);
        let union = self.area() + other.area() - inter;
        if union == 0 {
            0.0
        } else {
            inter as f64 / union as f64
        }
    }

    /// Pairs `truth[i]` with `found[j]` one to one, best overlap first, keeping pairs whose
    /// intersection over union is at least `min_iou`; returns `(i, j)` pairs in no set order.
    /// Greedy rather than optimal: on photos the boxes of one symbol overlap far more than those
    /// of neighbours, so the greedy and the optimal assignment agree.
    pub fn match_pairs(truth: &[BBox], found: &[BBox], min_iou: f64) -> Vec<(usize, usize)> {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, t) in truth.iter().enumerate() {
            for (j, f) in found.iter().enumerate() {
                let iou = t.iou(f);
                if iou >= min_iou {
                    pairs.push((iou, i, j));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut truth_used = vec![false; truth.len()];
        let mut found_used = vec![false; found.len()];
        let mut out = Vec::new();
        for (_, i, j) in pairs {
            if !truth_used[i] && !found_used[j] {
                truth_used[i] = true;
                found_used[j] = true;
                out.push((i, j));
            }
        }
        out
    }

    /// Gap between the boxes along x and y (0 where they overlap on that axis).
    pub fn gap(&self, other: &BBox) -> (u32, u32) {
        let gx = self.x0.max(other.x0).saturating_sub(self.x1.min(other.x1));
        let gy = self.y0.max(other.y0).saturating_sub(self.y1.min(other.y1));
        (gx, gy)
    }

    /// The box with every coordinate multiplied by `factor` (rounded outwards).
    pub fn scaled(&self, factor: f64) -> BBox {
        BBox {
            x0: (self.x0 as f64 * factor).floor() as u32,
            y0: (self.y0 as f64 * factor).floor() as u32,
            x1: (self.x1 as f64 * factor).ceil() as u32,
            y1: (self.y1 as f64 * factor).ceil() as u32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry() {
        let a = BBox::new(0, 0, 10, 10);
        let b = BBox::new(5, 5, 15, 15);
        assert_eq!(a.intersection_area(&b), 25);
        assert!((a.iou(&b) - 25.0 / 175.0).abs() < 1e-12);
        assert_eq!(a.union(&b), BBox::new(0, 0, 15, 15));
        assert_eq!(a.gap(&BBox::new(13, 2, 20, 4)), (3, 0));
        assert_eq!(BBox::new(10, 10, 0, 0), a);
        assert_eq!(a.scaled(2.0), BBox::new(0, 0, 20, 20));
    }

    #[test]
    fn matching_is_one_to_one_best_overlap_first() {
        let truth = [BBox::new(0, 0, 10, 10), BBox::new(20, 0, 30, 10)];
        // Found 0 overlaps truth 0 a little and truth 1 not at all; found 1 is truth 0 exactly;
        // found 2 is far from both.
        let found = [
            BBox::new(4, 0, 14, 10),
            BBox::new(0, 0, 10, 10),
            BBox::new(50, 50, 60, 60),
        ];
        let mut pairs = BBox::match_pairs(&truth, &found, 0.3);
        pairs.sort();
        assert_eq!(pairs, vec![(0, 1)]);
        assert_eq!(BBox::match_pairs(&truth, &found, 1.1), vec![]);
        let mut loose = BBox::match_pairs(&truth, &found[..1], 0.3);
        loose.sort();
        assert_eq!(loose, vec![(0, 0)]);
    }

    #[test]
    fn serialises_as_array() {
        let json = serde_json::to_string(&BBox::new(1, 2, 3, 4)).unwrap();
        assert_eq!(json, "[1,2,3,4]");
        let back: BBox = serde_json::from_str(&json).unwrap();
        assert_eq!(back, BBox::new(1, 2, 3, 4));
    }
}
