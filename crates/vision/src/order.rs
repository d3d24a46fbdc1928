//! Reading order: rows top to bottom, each row left to right.
//!
//! Rows are not ruled: they drift, slope a little, and arrows differ in height. Rows are built
//! by *chaining*: the top-most unassigned glyph seeds a row, which then grows to the right and
//! to the left, one nearest neighbour at a time, accepting the closest glyph (in x) whose
//! centre lies within half a typical glyph height of the row's line predicted at that x, or of
//! the row's end glyph when it is next to it (cards laid unevenly zigzag, and a line through
//! two of them can slope past the next). The line is a least-squares fit through the centres already in the row, so
//! a sloping or drifting row is followed step by step instead of being cut by a fixed
//! horizontal band. Rows are then sorted by the height of their fitted line at the middle of
//! the page, and each row by x.

use hpl_core::BBox;

/// Returns `(index into boxes, row)` in reading order.
pub fn reading_order(boxes: &[BBox]) -> Vec<(usize, usize)> {
    if boxes.is_empty() {
        return Vec::new();
    }
    let page = Layout::of(boxes);
    let mut assigned = vec![false; boxes.len()];
    let mut rows: Vec<Vec<usize>> = Vec::new();
    // The top-most unassigned glyph seeds each row.
    loop {
        let seed = (0..boxes.len())
            .filter(|&i| !assigned[i])
            .min_by(|&a, &b| page.centres[a].1.total_cmp(&page.centres[b].1));
        let Some(seed) = seed else { break };
        rows.push(page.chain_row(seed, &mut assigned));
    }
    page.in_order(rows)
}

/// The glyphs' boxes and centres, and their median height.
struct Layout<'a> {
    boxes: &'a [BBox],
    centres: Vec<(f64, f64)>,
    median_height: f64,
}

impl Layout<'_> {
    fn of(boxes: &[BBox]) -> Layout<'_> {
        let mut heights: Vec<f64> = boxes.iter().map(|b| b.height().max(1) as f64).collect();
        heights.sort_by(|a, b| a.total_cmp(b));
        Layout {
            boxes,
            centres: boxes.iter().map(|b| b.center()).collect(),
            median_height: heights[heights.len() / 2],
        }
    }

    /// The row that `seed` starts: grown to the right, then to the left, one nearest neighbour
    /// at a time (the closest glyph in x whose centre lies within half a typical height of the
    /// row's fitted line there, or of the row's end glyph when next to it), sorted by x.
    fn chain_row(&self, seed: usize, assigned: &mut [bool]) -> Vec<usize> {
        let centres = &self.centres;
        assigned[seed] = true;
        let mut row = vec![seed];
        for dir in [1.0f64, -1.0] {
            while let Some(j) = self.next_in_row(&row, dir, assigned) {
                assigned[j] = true;
                row.push(j);
            }
        }
        row.sort_by(|&a, &b| centres[a].0.total_cmp(&centres[b].0));
        row
    }

    /// The unassigned glyph nearest beyond the row's end in direction `dir` whose centre lies
    /// on the row's line, or level with the row's end glyph when next to it (at most the two
    /// boxes' widths further on).
    fn next_in_row(&self, row: &[usize], dir: f64, assigned: &[bool]) -> Option<usize> {
        let (centres, boxes) = (&self.centres, self.boxes);
        let end = *row
            .iter()
            .max_by(|&&a, &&b| (dir * centres[a].0).total_cmp(&(dir * centres[b].0)))
            .expect("row is not empty");
        let (slope, icpt) = fit(row, centres);
        let (ex, ey) = centres[end];
        let mut best: Option<(usize, f64)> = None;
        for j in 0..boxes.len() {
            if assigned[j] {
                continue;
            }
            let (cx, cy) = centres[j];
            let dx = dir * (cx - ex);
            if dx <= 0.0 {
                continue;
            }
            let pred = icpt + slope * cx;
            let tol = 0.5
                * self
                    .median_height
                    .max((boxes[end].height() + boxes[j].height()) as f64 / 2.0);
            // On the row's line, or level with the row's end and next to it: a line fitted
            // through two cards laid unevenly (one higher, the next lower) can slope past the
            // third. Only next to the end: further on, a tilted sheet's next row can be level
            // with it.
            let next_to_end = dx <= (boxes[end].width() + boxes[j].width()) as f64;
            let level = if next_to_end {
                (cy - ey).abs()
            } else {
                f64::INFINITY
            };
            let off = (cy - pred).abs().min(level);
            if off <= tol && best.is_none_or(|(_, d)| dx < d) {
                best = Some((j, dx));
            }
        }
        best.map(|(j, _)| j)
    }

    /// The rows sorted by the height of their fitted line at the middle of the page, as
    /// `(glyph, row)` in reading order.
    fn in_order(&self, rows: Vec<Vec<usize>>) -> Vec<(usize, usize)> {
        let centres = &self.centres;
        let mid_x = {
            let mut xs: Vec<f64> = centres.iter().map(|c| c.0).collect();
            xs.sort_by(|a, b| a.total_cmp(b));
            xs[xs.len() / 2]
        };
        let mut keyed: Vec<(f64, Vec<usize>)> = rows
            .into_iter()
            .map(|r| {
                let (s, c) = fit(&r, centres);
                // Clamp the slope's influence: rows slope only a little.
                let y = c + s * mid_x;
                let mean = r.iter().map(|&i| centres[i].1).sum::<f64>() / r.len() as f64;
                let y = if (y - mean).abs() > self.median_height {
                    mean
                } else {
                    y
                };
                (y, r)
            })
            .collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        keyed
            .into_iter()
            .enumerate()
            .flat_map(|(ri, (_, r))| r.into_iter().map(move |i| (i, ri)))
            .collect()
    }
}

/// Least-squares line `y = icpt + slope·x` through the centres (slope 0 for one point, and
/// clamped to ±0.35 ≈ ±20°).
fn fit(idx: &[usize], c: &[(f64, f64)]) -> (f64, f64) {
    let n = idx.len() as f64;
    let mx = idx.iter().map(|&i| c[i].0).sum::<f64>() / n;
    let my = idx.iter().map(|&i| c[i].1).sum::<f64>() / n;
    let sxx: f64 = idx.iter().map(|&i| (c[i].0 - mx).powi(2)).sum();
    let sxy: f64 = idx.iter().map(|&i| (c[i].0 - mx) * (c[i].1 - my)).sum();
    let slope = if idx.len() < 2 || sxx < 1e-9 {
        0.0
    } else {
        (sxy / sxx).clamp(-0.35, 0.35)
    };
    (slope, my - slope * mx)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(cx: f64, cy: f64, w: f64, h: f64) -> BBox {
        BBox::new(
            (cx - w / 2.0) as u32,
            (cy - h / 2.0) as u32,
            (cx + w / 2.0) as u32,
            (cy + h / 2.0) as u32,
        )
    }

    /// Builds a layout of `rows × cols`, shuffles it, and checks the order comes back.
    fn check(rows: usize, cols: usize, slope: f64, jitter: bool) {
        let mut truth = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let x = 100.0 + c as f64 * 150.0;
                let drift = if jitter {
                    ((r * 7 + c * 13) % 5) as f64 * 6.0 - 12.0
                } else {
                    0.0
                };
                let y = 200.0 + r as f64 * 170.0 + slope * x + drift;
                let h = if jitter {
                    70.0 + ((c * 31 + r) % 4) as f64 * 15.0
                } else {
                    100.0
                };
                truth.push(bx(x, y, 90.0, h));
            }
        }
        let n = truth.len();
        // Deterministic shuffle.
        let perm: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
        let mut uniq = perm.clone();
        uniq.sort_unstable();
        uniq.dedup();
        let perm: Vec<usize> = if uniq.len() == n {
            perm
        } else {
            (0..n).rev().collect()
        };
        let shuffled: Vec<BBox> = perm.iter().map(|&i| truth[i]).collect();
        let order = reading_order(&shuffled);
        let got: Vec<usize> = order.iter().map(|&(i, _)| perm[i]).collect();
        assert_eq!(
            got,
            (0..n).collect::<Vec<_>>(),
            "rows {rows} cols {cols} slope {slope}"
        );
        for (k, &(_, row)) in order.iter().enumerate() {
            assert_eq!(row, k / cols);
        }
    }

    #[test]
    fn one_row() {
        check(1, 7, 0.0, false);
    }

    #[test]
    fn four_rows_sloped_and_jittered() {
        check(4, 6, 0.08, true);
        check(4, 6, -0.08, true);
    }

    #[test]
    fn hundred_glyphs() {
        check(10, 10, 0.03, true);
    }

    #[test]
    fn cards_laid_unevenly_are_one_row() {
        // Four 200 × 150 cards in one row, each laid a little higher or lower than the last:
        // the line through the first two found (the highest and the one after it) slopes past
        // the card before them, which is still level with its neighbour.
        let cards: Vec<BBox> = [
            (280.0, 460.0),
            (620.0, 500.0),
            (980.0, 455.0),
            (1320.0, 495.0),
        ]
        .iter()
        .map(|&(x, y): &(f64, f64)| {
            BBox::new(
                (x - 100.0) as u32,
                (y - 75.0) as u32,
                (x + 100.0) as u32,
                (y + 75.0) as u32,
            )
        })
        .collect();
        assert_eq!(reading_order(&cards), vec![(0, 0), (1, 0), (2, 0), (3, 0)]);
    }

    #[test]
    fn a_tilted_sheet_keeps_its_rows_apart() {
        // Two rows of 40 × 40 glyphs falling 0.2 to the right (11°), 52 px apart vertically,
        // the first one starting four pitches further right: growing left, the first row's end
        // is level with the second row's first glyphs, which are far from it.
        let glyph = |x: f64, y: f64| {
            BBox::new(
                (x - 20.0) as u32,
                (y - 20.0) as u32,
                (x + 20.0) as u32,
                (y + 20.0) as u32,
            )
        };
        let pitch = 60.0;
        let mut boxes = Vec::new();
        for k in 0..4 {
            let x = 100.0 + (4 + k) as f64 * pitch;
            boxes.push(glyph(x, 200.0 + 0.2 * x));
        }
        for k in 0..4 {
            let x = 100.0 + k as f64 * pitch;
            boxes.push(glyph(x, 252.0 + 0.2 * x));
        }
        let rows: Vec<usize> = {
            let mut by_box = vec![0; boxes.len()];
            for (i, row) in reading_order(&boxes) {
                by_box[i] = row;
            }
            by_box
        };
        assert_eq!(rows, vec![0, 0, 0, 0, 1, 1, 1, 1]);
    }

    #[test]
    fn empty() {
        assert!(reading_order(&[]).is_empty());
    }
}
