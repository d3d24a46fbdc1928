//! A coarse ink-density grid: the study's "and the like", added for direction.
//!
//! The redrawn glyph's canvas (aspect preserved, glyph centred) is cut into
//! [`GRID`]×[`GRID`] = 6×6 cells and each cell gets its share of the ink (the grid sums to 1).
//! Six cells per side put an arrow's head, shaft and turn into different cells while staying
//! coarse enough that wobble and slant move mass only between neighbours. Unlike almost every
//! classic shape descriptor, the grid is not invariant to anything but scale and thickness, so
//! it tells ↑ from ↓ and ↱ from ↰ directly.

use crate::normalise::Bitmap;

/// Cells per side.
pub const GRID: usize = 6;
/// Number of grid values.
pub const GRID_LEN: usize = GRID * GRID;

/// Names `grid_r{row}_c{col}`, row-major from the top left.
pub fn names() -> Vec<String> {
    (0..GRID)
        .flat_map(|r| (0..GRID).map(move |c| format!("grid_r{r}_c{c}")))
        .collect()
}

/// Ink share per cell, row-major.
pub(crate) fn density(glyph: &Bitmap) -> Vec<f64> {
    let mut g = vec![0.0; GRID_LEN];
    let pixels = glyph.pixels();
    for &(x, y) in &pixels {
        let c = (x * GRID / glyph.w.max(1)).min(GRID - 1);
        let r = (y * GRID / glyph.h.max(1)).min(GRID - 1);
        g[r * GRID + c] += 1.0;
    }
    let n = pixels.len().max(1) as f64;
    g.iter().map(|v| v / n).collect()
}
