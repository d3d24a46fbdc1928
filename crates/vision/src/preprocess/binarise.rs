//! Step 3 of preprocessing: the hysteresis thresholds of a region, binarisation (whole, or tile
//! by tile on a sheet), the 3×3 closing, and the halos cut mark by mark (see the module docs of
//! [`crate::preprocess`]).

use crate::filters::hysteresis::{hysteresis, hysteresis_by};
use crate::filters::morphology::close3_in_place;
use crate::filters::runs::{Run, pieces};
use crate::plane::Plane;
use crate::preprocess::blocks::interp_index;
use rayon::prelude::*;

/// The absolute contrast floors `(low, high)` of the hysteresis thresholds.
pub(crate) const FLOORS: (f64, f64) = (16.0, 34.0);

/// Floors for a crop known to hold a glyph, when [`FLOORS`] find nothing (faint pencil on a
/// small crop), and for cards.
pub(crate) const RELAXED_FLOORS: (f64, f64) = (8.0, 18.0);

/// Lowest share of the global thresholds a tile's thresholds may fall to: at 1 a tile can only
/// raise them (lower, the grid of squared paper binarises in clean tiles).
pub(crate) const TILE_FLOOR: f32 = 1.0;

/// Tiles per side of the sheet for [`binarise_tiled`].
pub(crate) const THRESHOLD_TILES: usize = 4;

/// Share of a mark's own typical strength below which its pixels are a halo (JPEG ringing,
/// blur) rather than the mark: see [`trim_halos`].
pub(crate) const HALO_SHARE: f64 = 0.2;

/// Hysteresis with thresholds from `hist` (the histogram of the region of interest), then a
/// 3×3 closing: 1 = ink.
pub(crate) fn binarise(strength: &Plane<u8>, hist: &[u32; 256]) -> Plane<u8> {
    binarise_with_floors(strength, hist, FLOORS)
}

/// [`binarise`] with explicit floors.
pub(crate) fn binarise_with_floors(
    strength: &Plane<u8>,
    hist: &[u32; 256],
    floors: (f64, f64),
) -> Plane<u8> {
    let total = hist.iter().map(|&c| c as u64).sum::<u64>().max(1);
    let (low, high) = thresholds(hist, total, floors);
    let mut ink = hysteresis(strength, low, high);
    let (w, h) = strength.dimensions();
    close3_in_place(&mut ink, &mut Plane::new(w, h, 0));
    ink
}

/// Histogram of `strength` over the blocks (of `block` px) where `mask`, a block map, is set.
pub(crate) fn masked_hist(strength: &Plane<u8>, mask: &Plane<u8>, block: usize) -> [u32; 256] {
    let mut hist = [0u32; 256];
    for (y, row) in strength.rows().enumerate() {
        for (run, &inside) in row.chunks(block).zip(mask.row(y / block)) {
            if inside != 0 {
                for &v in run {
                    hist[v as usize] += 1;
                }
            }
        }
    }
    hist
}

/// Low and high hysteresis thresholds of a region whose histogram is `hist` (`total` pixels):
/// `low = m + 3.5σ` and `high = max(m + 7σ, 1.6·low)`, `m` the median and `σ` the MAD's
/// estimate of the noise, held between the `floors` and caps of 100 and 160.
pub(crate) fn thresholds(hist: &[u32; 256], total: u64, floors: (f64, f64)) -> (u8, u8) {
    thresholds_by(hist, total, floors, false)
}

/// [`thresholds`] with the paper's noise measured on its clean side only: the smaller of the
/// MAD's estimate and `(m − q₂₅) / 0.674`, the spread of the half of the pixels below the
/// median. On squared paper the grid is a broad upper tail of the histogram that doubles the
/// MAD and puts the thresholds above faint pencil. Sheets are always binarised with it; cards
/// only when their first binarisation leaves them blank (see `cards`).
pub(crate) fn thresholds_clean_side(hist: &[u32; 256], total: u64, floors: (f64, f64)) -> (u8, u8) {
    thresholds_by(hist, total, floors, true)
}

fn thresholds_by(hist: &[u32; 256], total: u64, floors: (f64, f64), clean_side: bool) -> (u8, u8) {
    let quantile = |q: f64| -> usize {
        let target = (total as f64 * q) as u64;
        let mut acc = 0u64;
        for (i, &c) in hist.iter().enumerate() {
            acc += c as u64;
            if acc > target {
                return i;
            }
        }
        255
    };
    let m = quantile(0.5) as f64;
    // MAD from the histogram of |v − m|.
    let mut dev = [0u64; 256];
    for (i, &c) in hist.iter().enumerate() {
        dev[(i as f64 - m).abs() as usize] += c as u64;
    }
    let mut acc = 0u64;
    let mut mad = 0.0;
    for (i, &c) in dev.iter().enumerate() {
        acc += c;
        if acc * 2 > total {
            mad = i as f64;
            break;
        }
    }
    let mut sigma = 1.4826 * mad.max(0.5);
    if clean_side {
        let lower = (m - quantile(0.25) as f64).max(0.5) / 0.6745;
        sigma = sigma.min(lower);
    }
    let low = (m + 3.5 * sigma).clamp(floors.0, 100.0);
    let high = (m + 7.0 * sigma).max(1.6 * low).clamp(floors.1, 160.0);
    (low as u8, high as u8)
}

/// The tiles of [`binarise_tiled`]: `count × count` of `size` pixels (the last row and column
/// also take the pixels past `count × size`).
#[derive(Clone, Copy)]
struct Tiles {
    count: usize,
    size: (usize, usize),
}

/// Hysteresis with thresholds measured tile by tile (`global`: the sheet's own
/// [`thresholds`]): the sheet (`mask`, a map of blocks of `block` px) is cut into
/// `tiles × tiles` tiles, each tile's thresholds come from its own histogram (a tile with too
/// little sheet in it takes the global ones), and every pixel uses the bilinear blend of the
/// four nearest tile centres. A broad shadow's edge or a grainy corner binarises as noise under
/// thresholds measured over the whole sheet; measured locally, that part gets higher ones. A
/// tile's thresholds are never below [`TILE_FLOOR`] × the global ones, so a clean tile does not
/// binarise its grain or the grid of squared paper. Returns the ink (after the usual 3×3
/// closing).
pub(crate) fn binarise_tiled(
    strength: &Plane<u8>,
    mask: &Plane<u8>,
    block: usize,
    tiles: usize,
    global: (u8, u8),
) -> Plane<u8> {
    let (w, h) = strength.dimensions();
    let count = tiles.max(1);
    let tiles = Tiles {
        count,
        size: (w.div_ceil(count).max(1), h.div_ceil(count).max(1)),
    };
    let hists = tile_histograms(strength, mask, block, tiles);
    let per_tile = tile_thresholds(&hists, tiles, global);
    let mut class = seed_classes(strength, &per_tile, tiles, global);
    // A seed that is below its own low threshold still joins a stroke: it is ink either way,
    // and the strokes through it are flooded from it when the scan reaches it.
    let mut out = {
        let classes = class.as_slice();
        hysteresis_by(&class, |i| classes[i] == 2)
    };
    // Closed in place, with the class map (no longer needed) as scratch.
    close3_in_place(&mut out, &mut class);
    out
}

/// Each tile's histogram of the strength over the sheet's blocks. Rows of tiles are counted
/// side by side.
fn tile_histograms(
    strength: &Plane<u8>,
    mask: &Plane<u8>,
    block: usize,
    tiles: Tiles,
) -> Vec<[u32; 256]> {
    let (w, h) = strength.dimensions();
    let (n, (tw, th)) = (tiles.count, tiles.size);
    let mut hists = vec![[0u32; 256]; n * n];
    // Each column's tile, looked up rather than divided per pixel.
    let tile_of_x: Vec<usize> = (0..w).map(|x| (x / tw).min(n - 1)).collect();
    hists
        .par_chunks_mut(n)
        .enumerate()
        .for_each(|(ty, tile_row)| {
            let last = ty + 1 == n;
            let rows = (ty * th).min(h)..if last { h } else { ((ty + 1) * th).min(h) };
            for y in rows {
                let mrow = mask.row(y / block);
                for (bx, (run, &inside)) in strength.row(y).chunks(block).zip(mrow).enumerate() {
                    if inside != 0 {
                        for (i, &v) in run.iter().enumerate() {
                            tile_row[tile_of_x[bx * block + i]][v as usize] += 1;
                        }
                    }
                }
            }
        });
    hists
}

/// Each tile's `(low, high)` thresholds: its own, never below [`TILE_FLOOR`] × the global ones,
/// or the global ones where under a quarter of the tile is sheet.
fn tile_thresholds(hists: &[[u32; 256]], tiles: Tiles, global: (u8, u8)) -> Vec<(f32, f32)> {
    let tile_area = (tiles.size.0 * tiles.size.1) as u64;
    hists
        .iter()
        .map(|hist| {
            let total = hist.iter().map(|&c| c as u64).sum::<u64>();
            if total * 4 < tile_area {
                return (global.0 as f32, global.1 as f32);
            }
            let (lo, hi) = thresholds(hist, total, FLOORS);
            let lo = (lo as f32).max(global.0 as f32 * TILE_FLOOR);
            let hi = (hi as f32).max(global.1 as f32 * TILE_FLOOR);
            (lo, hi)
        })
        .collect()
}

/// Per pixel, against the bilinear blend of the tile centres' thresholds: 2 for a seed, 1 for a
/// pixel that may grow a stroke, 0 otherwise (once per pixel: the flood asks about a pixel once
/// per inked neighbour). A pixel below the global low threshold is neither (tiles never go
/// below the global thresholds).
///
/// The blend along x depends only on the column and the tile row, so it is worked out once
/// per tile row (`along_x`); each pixel row then blends two of those rows along y: the same
/// operations in the same order as blending the four tile centres pixel by pixel, in plain
/// loops without branches or lookups, which vectorise. `v ≥ round(t)` is tested as
/// `t < v + ½`, which is the same for an integer `v` and `t ≥ 0` (round half away from zero is
/// ⌊t + ½⌋ there) and also holds for `t < 0`, without a call to `roundf` per pixel.
fn seed_classes(
    strength: &Plane<u8>,
    per_tile: &[(f32, f32)],
    tiles: Tiles,
    global: (u8, u8),
) -> Plane<u8> {
    let (w, h) = strength.dimensions();
    let (n, (tw, th)) = (tiles.count, tiles.size);
    let xs: Vec<_> = (0..w).map(|x| interp_index(x, tw, n)).collect();
    let along_x: Vec<[Vec<f32>; 2]> = (0..n)
        .map(|ty| {
            let tile_row = &per_tile[ty * n..(ty + 1) * n];
            let blend = |pick: fn(&(f32, f32)) -> f32| -> Vec<f32> {
                xs.iter()
                    .map(|&(x0, x1, fx)| {
                        let (a, b) = (pick(&tile_row[x0]), pick(&tile_row[x1]));
                        a + (b - a) * fx
                    })
                    .collect()
            };
            [blend(|t| t.0), blend(|t| t.1)]
        })
        .collect();
    let (glow, ghigh) = global;
    let mut class = Plane::new(w, h, 0u8);
    // Rows are independent and shared out between threads.
    class
        .as_mut_slice()
        .par_chunks_mut(w.max(1))
        .zip(strength.as_slice().par_chunks(w.max(1)))
        .enumerate()
        .for_each(|(y, (cls_row, row))| {
            let (y0, y1, fy) = interp_index(y, th, n);
            let ([lo0, hi0], [lo1, hi1]) = (&along_x[y0], &along_x[y1]);
            // Slices of one length, so that the loop has no bounds checks and vectorises.
            let n = row.len();
            let (lo0, lo1, hi0, hi1) = (&lo0[..n], &lo1[..n], &hi0[..n], &hi1[..n]);
            let cls_row = &mut cls_row[..n];
            for x in 0..n {
                let v = row[x];
                let lo = lo0[x] + (lo1[x] - lo0[x]) * fy;
                let hi = hi0[x] + (hi1[x] - hi0[x]) * fy;
                let half_up = v as f32 + 0.5;
                let grows = lo < half_up;
                let seeds = (v >= ghigh) & (hi < half_up);
                let inked = u8::from(v >= glow);
                cls_row[x] = inked * if seeds { 2 } else { u8::from(grows) };
            }
        });
    class
}

/// Clears, in each connected mark of `ink`, the pixels weaker than `share` × that mark's own
/// 90th-percentile strength. The hysteresis thresholds are set by the paper's noise, so around
/// a bold felt-tip stroke JPEG ringing and blur pass them and glue neighbours together; judged
/// against the stroke's own contrast they do not, while a faint pencil mark, judged against
/// its own, keeps all its pixels (a sheet with both pens is handled mark by mark).
///
/// The cut never exceeds `max_cut` (the binarisation's seed threshold): rulings can tie a
/// sheet's marks into one network whose 90th percentile is a dark title or shadow edge, and a
/// pencil stroke on it, seeded on its own, must not be erased; its halo and the faint rulings
/// still are.
pub(crate) fn trim_halos(ink: &mut Plane<u8>, strength: &Plane<u8>, share: f64, max_cut: u8) {
    // Marks are the 8-connected pieces of the ink, visited run by run: only the inked pixels
    // are read, with no label picture built and scanned twice.
    let pieces = pieces(ink);
    let mut number = vec![0u32; pieces.runs.len()];
    let mut marks = 0usize;
    for (r, &first) in pieces.first.iter().enumerate() {
        number[r] = if first as usize == r {
            marks += 1;
            marks as u32 - 1
        } else {
            number[first as usize]
        };
    }
    let span = |run: &Run| run.x0 as usize..run.x1 as usize;
    let mut hist = vec![[0u32; 64]; marks];
    for (run, &n) in pieces.runs.iter().zip(&number) {
        for &s in &strength.row(run.y as usize)[span(run)] {
            hist[n as usize][(s >> 2) as usize] += 1;
        }
    }
    let cut: Vec<u8> = hist
        .iter()
        .map(|hh| (percentile_90(hh) as f64 * share).min(max_cut as f64) as u8)
        .collect();
    for (run, &n) in pieces.runs.iter().zip(&number) {
        let cut = cut[n as usize];
        let y = run.y as usize;
        for (v, &s) in ink.row_mut(y)[span(run)]
            .iter_mut()
            .zip(&strength.row(y)[span(run)])
        {
            if s < cut {
                *v = 0;
            }
        }
    }
}

/// The 90th percentile of a histogram of strengths in bins of 4, as its bin's middle.
fn percentile_90(hist: &[u32; 64]) -> u32 {
    let total: u32 = hist.iter().sum();
    let target = total - total / 10;
    let mut acc = 0;
    for (b, &c) in hist.iter().enumerate() {
        acc += c;
        if acc >= target {
            return (b as u32) * 4 + 2;
        }
    }
    255
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `seed_classes` tests `v ≥ round(t)` as `t < v + ½`: the same for every byte `v` and
    /// every threshold, checked at and beside every half step from −2 to 258.
    #[test]
    fn the_half_step_test_equals_rounding() {
        for k in 0..=520 {
            let base = k as f32 / 2.0 - 2.0;
            let beside = [
                base,
                f32::from_bits(base.to_bits().wrapping_add(1)),
                f32::from_bits(base.to_bits().wrapping_sub(1)),
                base + 0.25,
            ];
            for t in beside {
                for v in 0..=255u8 {
                    assert_eq!(v as f32 >= t.round(), t < v as f32 + 0.5, "v {v}, t {t}");
                }
            }
        }
    }

    /// A bold stroke with a halo of ringing around it, and a faint stroke far away.
    fn strokes() -> Plane<u8> {
        Plane::from_fn(60, 20, |x, y| match (x, (5..15).contains(&y)) {
            (10..14, true) => 200, // bold felt-tip
            (8, true) => 25,       // halo pixels, weak next to the stroke
            (9 | 14, true) => 35,
            (44..46, true) => 45, // faint pencil, on its own
            _ => 0,
        })
    }

    #[test]
    fn halos_are_cut_relative_to_their_own_mark() {
        let s = strokes();
        let mut ink = s.map(|&v| u8::from(v >= 16));
        trim_halos(&mut ink, &s, HALO_SHARE, 255);
        for y in 5..15 {
            assert_eq!(ink[(8, y)], 0, "halo next to the bold stroke is cut");
            assert_eq!(ink[(9, y)], 0);
            assert_eq!(ink[(11, y)], 1, "the bold stroke stays");
            assert_eq!(
                ink[(44, y)],
                1,
                "the faint stroke, judged on its own, stays"
            );
        }
    }

    #[test]
    fn the_cut_never_exceeds_the_seed_threshold() {
        let s = strokes();
        let mut ink = s.map(|&v| u8::from(v >= 16));
        // With a cap of 30, pixels of 35 next to the stroke are kept.
        trim_halos(&mut ink, &s, HALO_SHARE, 30);
        assert_eq!(ink[(9, 7)], 1);
        assert_eq!(ink[(8, 7)], 0);
    }

    #[test]
    fn a_noisy_corner_gets_its_own_higher_thresholds() {
        // Clean paper with one stroke, and one noisy corner tile (grain or a shadow's edge)
        // whose noise reaches the global seed threshold.
        let (w, h) = (160, 160);
        let mut state = 12345u32;
        let s = Plane::from_fn(w, h, |x, y| {
            if (x == 40 || x == 41) && (60..140).contains(&y) {
                120
            } else if x >= 120 && y < 40 {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                ((state >> 16) % 50) as u8
            } else {
                ((x * 7 + y * 3) % 3) as u8
            }
        });
        let mask = Plane::new(w.div_ceil(8), h.div_ceil(8), 1u8);
        let noise_in = |ink: &Plane<u8>| -> usize {
            (0..40)
                .flat_map(|y| (124..w).map(move |x| (x, y)))
                .map(|at| ink[at] as usize)
                .sum()
        };
        let hist = masked_hist(&s, &mask, 8);
        let global = binarise(&s, &hist);
        assert!(
            noise_in(&global) > 0,
            "global thresholds binarise the noise"
        );
        let total = hist.iter().map(|&c| c as u64).sum::<u64>();
        let global_t = thresholds(&hist, total, FLOORS);
        let ink = binarise_tiled(&s, &mask, 8, THRESHOLD_TILES, global_t);
        assert_eq!(noise_in(&ink), 0, "the noisy tile gets its own thresholds");
        let stroke: usize = (60..140).map(|y| ink[(40, y)] as usize).sum();
        assert_eq!(stroke, 80, "the stroke on clean paper is kept");
    }
}
