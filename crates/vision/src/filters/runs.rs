//! 8-connected (or 4-connected) pieces of a binary picture, found on runs.
//!
//! Design choices:
//! - A row's pixels that are "on" form runs; each run is joined to the runs of the row above
//!   that it touches (diagonals included) with a union–find over runs. A sheet photo has far
//!   fewer runs than inked pixels, and no pixel's neighbours are looked at, so this is much
//!   quicker than labelling pixel by pixel or flooding from seeds, which look at each pixel's
//!   eight neighbours.
//! - A piece is named by its first run in raster order (the union keeps the smaller index),
//!   which is the run holding the piece's first pixel in raster order: labels numbered by
//!   piece come out in the order a pixel-by-pixel two-pass labelling gives them.
//! - Written by hand: imageproc's `connected_components` labels pixel by pixel and returns an
//!   image to scan again; this is a few dozen lines shared by the labelling and the hysteresis.

use crate::plane::Plane;

/// A run of "on" pixels: row `y`, columns `x0 .. x1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Run {
    pub y: u32,
    pub x0: u32,
    pub x1: u32,
}

/// The runs of a picture in raster order, and for each run the index of its piece's first run.
pub(crate) struct Pieces {
    pub runs: Vec<Run>,
    pub first: Vec<u32>,
}

fn root(parent: &mut [u32], mut r: u32) -> u32 {
    while parent[r as usize] != r {
        let up = parent[parent[r as usize] as usize];
        parent[r as usize] = up;
        r = up;
    }
    r
}

/// How pixels touch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Connectivity {
    /// Through a side.
    Four,
    /// Through a side or a corner.
    Eight,
}

/// The 8-connected pieces of the non-zero pixels of `on`.
pub(crate) fn pieces(on: &Plane<u8>) -> Pieces {
    pieces_with(on, Connectivity::Eight)
}

/// The pieces of the non-zero pixels of `on`, their pixels touching as `connectivity` says.
///
/// A row's runs are found eight pixels at a time where it is blank (one `u64` compared with
/// zero): most of a page is paper, and a pixel by pixel test there is most of the time of the
/// sheet's hysteresis.
pub(crate) fn pieces_with(on: &Plane<u8>, connectivity: Connectivity) -> Pieces {
    // How far past a run's ends a run above may end or start and still touch it.
    let reach = match connectivity {
        Connectivity::Four => 0,
        Connectivity::Eight => 1,
    };
    let w = on.width();
    let mut runs: Vec<Run> = Vec::new();
    let mut parent: Vec<u32> = Vec::new();
    let mut above = 0..0;
    for (y, row) in on.rows().enumerate() {
        let start = runs.len();
        let mut j = above.start;
        let mut x = 0;
        while x < w {
            while x + 8 <= w
                && u64::from_ne_bytes(row[x..x + 8].try_into().expect("eight bytes")) == 0
            {
                x += 8;
            }
            if x >= w {
                break;
            }
            if row[x] == 0 {
                x += 1;
                continue;
            }
            let x0 = x;
            while x < w && row[x] != 0 {
                x += 1;
            }
            let id = runs.len() as u32;
            runs.push(Run {
                y: y as u32,
                x0: x0 as u32,
                x1: x as u32,
            });
            parent.push(id);
            // The runs above touching columns x0 − reach .. x + reach end after x0 − reach and
            // start before x + reach; runs are in column order, so the scan only moves on.
            while j < above.end && runs[j].x1 as usize + reach <= x0 {
                j += 1;
            }
            let mut k = j;
            while k < above.end && (runs[k].x0 as usize) < x + reach {
                let (a, b) = (root(&mut parent, id), root(&mut parent, k as u32));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
                k += 1;
            }
            // The last run above that touched this one may touch the next one too.
            j = j.max(k.saturating_sub(1));
        }
        above = start..runs.len();
    }
    let first = (0..runs.len() as u32)
        .map(|r| root(&mut parent, r))
        .collect();
    Pieces { runs, first }
}

#[cfg(test)]
mod tests {
    use super::pieces;
    use crate::plane::Plane;

    #[test]
    fn diagonal_touches_join_and_gaps_do_not() {
        // Two runs touching only at a corner are one piece; a run two columns off is another.
        let on = vec![
            1, 1, 0, 0, 0, 1, //
            0, 0, 1, 0, 0, 0, //
        ];
        let p = pieces(&Plane::from_vec(6, 2, on));
        assert_eq!(p.runs.len(), 3);
        assert_eq!(p.first, vec![0, 1, 0]);
    }
}
