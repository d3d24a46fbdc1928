//! Steps 1–2 of preprocessing: the paper's level, estimated on the block grid, and the ink
//! strength of every pixel against it (see the module docs of [`crate::preprocess`]).

use crate::filters::box_mean::box3;
use crate::filters::extrema::{max_filter, min_filter};
use crate::filters::median::median_filter;
use crate::filters::rank::kth_smallest;
use crate::plane::Plane;
use crate::preprocess::blocks::{Grid, block_maxima, block_maxima_and_quartiles, interp_index};
use image::RgbImage;
use rayon::prelude::*;

/// Parameters that differ between whole photos and single-glyph crops.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Params {
    /// Background window as a fraction of the long side.
    pub window_frac: f64,
    /// How the paper's level is estimated over that window.
    pub background: Background,
}

/// The paper estimate of step 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Background {
    /// Block maxima, then a grey closing: follows a bright card on a darker table up to its
    /// edge, but also picks up the bright JPEG halos that ring around strong coloured strokes.
    Closing,
    /// The lower of [`Background::Closing`] and block upper quartiles followed by a median over
    /// the window (immune to ink, rulings and halos; on a sheet the paper covers most of every
    /// window). Not for cards: near a small card's edge the window holds as much table as card.
    Median,
}

impl Params {
    /// For photos, before the layout is known (and for cards).
    pub const PHOTO: Params = Params {
        window_frac: 1.0 / 16.0,
        background: Background::Closing,
    };
    /// For a photo once it is known to show a sheet.
    pub const SHEET: Params = Params {
        window_frac: 1.0 / 16.0,
        background: Background::Median,
    };
    /// For crops holding one glyph (nearly uniform light, strokes are large relative to size).
    pub const CROP: Params = Params {
        window_frac: 0.45,
        background: Background::Closing,
    };
}

/// Strength that counts as evidence of ink in [`BlockMaps::ink`] (≈ 12 % darker than the local
/// paper): used by the layout to tell inked cards from blank table patches.
pub(crate) const INK_EVIDENCE: u8 = 32;

/// Grey levels of tolerance added, over the photo's typical closing − quartile offset, before
/// the quartile estimate undercuts the closing (taking the bare quartile makes faint pencil fall
/// under the absolute contrast floors).
const QUARTILE_SLACK: u8 = 6;

/// The block maps the layout is found on, one value per block of the grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockMaps {
    /// Block size in pixels.
    pub block: usize,
    /// Block maximum of the luma.
    pub luma: Plane<u8>,
    /// Block maximum of each colour channel.
    pub rgb: [Plane<u8>; 3],
    /// Per block, the number of pixels with a clear ink strength (≥ [`INK_EVIDENCE`]).
    pub ink: Plane<u16>,
}

/// Steps 1–2: the ink-strength map and the block maps.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Strength {
    /// Ink strength per pixel (0 = paper, 255 = black on white).
    pub strength: Plane<u8>,
    /// Histogram of `strength`.
    pub hist: [u32; 256],
    /// The block maps.
    pub blocks: BlockMaps,
}

/// Steps 1–2 with `params`.
pub(crate) fn strength(rgb: &RgbImage, params: Params) -> Strength {
    let grid = Grid::of(rgb);
    let (bmax, quartiles) = match params.background {
        Background::Median => {
            let (bmax, quartiles) = block_maxima_and_quartiles(rgb, &grid);
            (bmax, Some(quartiles))
        }
        Background::Closing => (block_maxima(rgb, &grid), None),
    };
    let paper = paper_estimate(&bmax, quartiles.as_ref(), params, &grid);
    let [map] = strength_maps(rgb, &grid, [&paper], [true]);
    grid.strength(map, bmax)
}

/// The two maps a photo's analysis starts with, [`strength`] with [`Params::PHOTO`] and the
/// strength map of [`strength`] with [`Params::SHEET`], worked out together: the block
/// statistics once (maxima and quartiles side by side), the grey closing of the block maxima
/// once (both estimates start from the same one: their windows are the same), and both maps in
/// one pass over the pixels (each pixel row is unpacked once). The same values as two calls,
/// to the bit (a test checks it).
pub(crate) fn photo_and_sheet_strength(rgb: &RgbImage) -> (Strength, Plane<u8>) {
    let grid = Grid::of(rgb);
    let (bmax, quartiles) = block_maxima_and_quartiles(rgb, &grid);
    let radius = window_radius(Params::PHOTO, &grid);
    debug_assert_eq!(radius, window_radius(Params::SHEET, &grid));
    // Per channel (one per thread), the closing once, then both estimates from it.
    let (photo, sheet): (Vec<Plane<f32>>, Vec<Plane<f32>>) = (0..3)
        .into_par_iter()
        .map(|c| {
            let closing = closing(&bmax[c], radius);
            // The longer task first: it starts at once on this thread, while the other waits
            // to be taken by an idle one (a rayon worker can take a millisecond to wake).
            let (sheet, photo) = rayon::join(
                || paper_channel(closing.clone(), Some(&quartiles[c]), radius),
                || paper_channel(closing.clone(), None, radius),
            );
            (photo, sheet)
        })
        .unzip();
    let (photo, sheet) = (three(photo), three(sheet));
    // The sheet's histogram and block counts are not needed (the analysis takes the histogram
    // of the sheet's own blocks), so they are not counted.
    let [photo_map, sheet_map] = strength_maps(rgb, &grid, [&photo, &sheet], [true, false]);
    (grid.strength(photo_map, bmax), sheet_map.strength)
}

fn three<T>(v: Vec<T>) -> [T; 3] {
    v.try_into().unwrap_or_else(|_| panic!("three channels"))
}

impl Grid {
    /// Puts a map and the block maxima together into a [`Strength`].
    fn strength(&self, map: PixelMap, bmax: [Plane<u8>; 3]) -> Strength {
        let [r, g, b] = &bmax;
        let luma = Plane::from_vec(
            self.bw,
            self.bh,
            (r.as_slice().iter().zip(g.as_slice()).zip(b.as_slice()))
                .map(|((&r, &g), &b)| ((r as u32 + 2 * g as u32 + b as u32) / 4) as u8)
                .collect(),
        );
        Strength {
            strength: map.strength,
            hist: map.hist,
            blocks: BlockMaps {
                block: self.block,
                luma,
                rgb: bmax,
                ink: map.block_ink,
            },
        }
    }
}

/// Step 1's paper estimate on the block grid, per channel (at least 1, as `f32` for step 2).
/// `quartiles` are the block quartiles of [`block_maxima_and_quartiles`], needed by
/// [`Background::Median`] only.
fn paper_estimate(
    bmax: &[Plane<u8>; 3],
    quartiles: Option<&[Plane<u8>; 3]>,
    params: Params,
    g: &Grid,
) -> [Plane<f32>; 3] {
    let radius = window_radius(params, g);
    let quartiles = quartiles.filter(|_| params.background == Background::Median);
    // The three channels' paper estimates are independent: one per thread.
    let bg: Vec<Plane<f32>> = (0..3)
        .into_par_iter()
        .map(|c| paper_channel(closing(&bmax[c], radius), quartiles.map(|q| &q[c]), radius))
        .collect();
    three(bg)
}

/// The radius, in blocks, of a paper estimate's window.
fn window_radius(params: Params, g: &Grid) -> usize {
    (((g.long as f64 * params.window_frac) / (2.0 * g.block as f64)).ceil() as usize).max(1)
}

/// Grey closing (max then min) of one channel's block maxima: removes ink narrower than the
/// window but keeps the steps of broad shadows, which a plain max filter smears into the shade.
fn closing(bmax: &Plane<u8>, radius: usize) -> Plane<u8> {
    min_filter(&max_filter(bmax, radius), radius)
}

/// One channel's paper estimate from its `closing`: the closing itself
/// ([`Background::Closing`]), or with the channel's block `quartiles`, their median over the
/// window held below the closing ([`Background::Median`]); then smoothed.
fn paper_channel(closing: Plane<u8>, quartiles: Option<&Plane<u8>>, radius: usize) -> Plane<f32> {
    let f = match quartiles {
        Some(quartiles) => median_under_closing(&median_filter(quartiles, radius), &closing),
        None => closing,
    };
    box3(&box3(&f)).map(|&v| v.max(1) as f32)
}

/// The window's median of the block quartiles, `med`, held below the `closing`. The closing
/// sits a few levels above the quartile on clean paper (it follows the brightest grain); that
/// typical offset, measured on this photo, is added back so that only the halos' local excess
/// is cut.
fn median_under_closing(med: &Plane<u8>, closing: &Plane<u8>) -> Plane<u8> {
    let pairs = || closing.as_slice().iter().zip(med.as_slice());
    let diff: Vec<u8> = pairs().map(|(&k, &m)| k.saturating_sub(m)).collect();
    let offset = kth_smallest(&diff, diff.len() / 2);
    let slack = offset.saturating_add(QUARTILE_SLACK);
    let (w, h) = med.dimensions();
    Plane::from_vec(
        w,
        h,
        pairs()
            .map(|(&k, &m)| m.saturating_add(slack).min(k))
            .collect(),
    )
}

/// Step 2's result for one paper estimate: the strength per pixel, its histogram, and per block
/// the pixels of clear ink strength.
struct PixelMap {
    strength: Plane<u8>,
    hist: [u32; 256],
    block_ink: Plane<u16>,
}

/// One row of blocks of a [`PixelMap`] being filled: its pixel rows and its block counts.
type Band<'a> = (&'a mut [u8], &'a mut [u16]);

/// Step 2, ink strength with bilinear interpolation of each paper estimate (block centres),
/// for `N` estimates in one pass.
///
/// Row by row: each estimate is interpolated between its block rows, then along the row, and
/// the strength is a plain loop that the compiler vectorises (the division included); the
/// histogram and the block counts (of the maps `counted` asks for) are a last, byte-wise pass.
///
/// Along the row, the columns between the same two block centres (a run, `block` columns
/// inside the picture) share the interpolation's two ends. Done run by run, those are loops of
/// five columns at the working size, one column at a time; so the float work is done in a
/// row's [`PhaseLayout`] instead: the first column of every run side by side, then every
/// second column, and so on, which makes each run's ends a contiguous row that lines up with
/// its columns. The pixels are put into that layout as they are unpacked, and the strength
/// bytes are taken back out of it.
///
/// Every value is computed with the same operations in the same order as pixel by pixel, so
/// the maps are the same to the bit (a test checks it against that loop).
fn strength_maps<const N: usize>(
    rgb: &RgbImage,
    g: &Grid,
    papers: [&[Plane<f32>; 3]; N],
    counted: [bool; N],
) -> [PixelMap; N] {
    let mut maps: [PixelMap; N] = std::array::from_fn(|_| PixelMap {
        strength: Plane::new(g.w, g.h, 0u8),
        hist: [0; 256],
        block_ink: Plane::new(g.bw, g.bh, 0u16),
    });
    if g.w == 0 || g.h == 0 {
        return maps;
    }
    let job = MapJob {
        data: rgb.as_raw(),
        g,
        papers,
        counted,
        layout: PhaseLayout::new(g.w, g.block, g.bw),
        // Each column's block, looked up rather than divided per pixel.
        xs_block: (0..g.w).map(|x| (x / g.block) as u32).collect(),
    };
    // Rows of blocks are independent (each has its own row of block counts and a histogram that
    // is added up after), so they are shared out between threads. The rows' working buffers
    // are made once per job rather than once per band.
    let hists: Vec<[[u32; 256]; N]> = bands(&mut maps, g)
        .into_par_iter()
        .map_init(
            || RowScratch::new(&job.layout, g.bw),
            |scratch, (by, parts)| job.band(scratch, by, parts),
        )
        .collect();
    for band in &hists {
        for (map, hist) in maps.iter_mut().zip(band) {
            for (t, &c) in map.hist.iter_mut().zip(hist) {
                *t += c;
            }
        }
    }
    maps
}

/// The maps cut into rows of blocks: for each row of blocks, its band of each map.
fn bands<'m, const N: usize>(maps: &'m mut [PixelMap; N], g: &Grid) -> Vec<(usize, [Band<'m>; N])> {
    let band = (g.block * g.w).max(1);
    let mut chunks: Vec<_> = maps
        .iter_mut()
        .map(|m| {
            m.strength
                .as_mut_slice()
                .chunks_mut(band)
                .zip(m.block_ink.as_mut_slice().chunks_mut(g.bw.max(1)))
        })
        .collect();
    let mut bands = Vec::with_capacity(g.bh);
    for by in 0..g.bh {
        let parts: [Band<'m>; N] =
            std::array::from_fn(|k| chunks[k].next().expect("one band per row of blocks"));
        bands.push((by, parts));
    }
    bands
}

/// What every band of [`strength_maps`] shares.
struct MapJob<'a, const N: usize> {
    /// The picture's pixels, RGB.
    data: &'a [u8],
    g: &'a Grid,
    papers: [&'a [Plane<f32>; 3]; N],
    counted: [bool; N],
    layout: PhaseLayout,
    /// Each column's block.
    xs_block: Vec<u32>,
}

impl<const N: usize> MapJob<'_, N> {
    /// Fills one row of blocks (`by`) of every map; returns the band's histograms.
    fn band(&self, sc: &mut RowScratch, by: usize, mut parts: [Band<'_>; N]) -> [[u32; 256]; N] {
        let (w, block) = (self.g.w, self.g.block);
        let mut hists = [[0u32; 256]; N];
        let rows = parts[0].0.len() / w.max(1);
        for dy in 0..rows {
            let y = by * block + dy;
            let row = &self.data[y * w * 3..(y + 1) * w * 3];
            for (p, &at) in row.chunks_exact(3).zip(&self.layout.slot) {
                for (channel, &v) in sc.pixel.iter_mut().zip(p) {
                    channel[at as usize] = v as f32;
                }
            }
            let between = interp_index(y, block, self.g.bh);
            for (k, paper) in self.papers.iter().enumerate() {
                self.row_strength(sc, paper, between);
                let (out, band_ink) = &mut parts[k];
                let out = &mut out[dy * w..(dy + 1) * w];
                for (o, &at) in out.iter_mut().zip(&self.layout.slot) {
                    *o = sc.bytes[at as usize];
                }
                if self.counted[k] {
                    self.count(out, &mut hists[k], band_ink);
                }
            }
        }
        hists
    }

    /// The strength of the row whose pixels are in `sc.pixel` against one paper estimate, into
    /// `sc.bytes`: the grid between block rows `y0` and `y1` (`col`), each run's ends, then the
    /// strength phase by phase.
    fn row_strength(
        &self,
        sc: &mut RowScratch,
        paper: &[Plane<f32>; 3],
        (y0, y1, fy): (usize, usize, f32),
    ) {
        let layout = &self.layout;
        let runs = layout.x0.len();
        let RowScratch {
            pixel,
            col,
            ends: (g0, step),
            s,
            bytes,
        } = sc;
        s.fill(0.0);
        for c in 0..3 {
            let (top, bot) = (paper[c].row(y0), paper[c].row(y1));
            for ((v, &t), &b) in col.iter_mut().zip(top).zip(bot) {
                *v = t + (b - t) * fy;
            }
            for (((g, st), &x0), &x1) in g0
                .iter_mut()
                .zip(step.iter_mut())
                .zip(&layout.x0)
                .zip(&layout.x1)
            {
                (*g, *st) = (col[x0 as usize], col[x1 as usize] - col[x0 as usize]);
            }
            for ((s, fx), p) in s
                .chunks_exact_mut(runs)
                .zip(layout.fx.chunks_exact(runs))
                .zip(pixel[c].chunks_exact(runs))
            {
                for ((((s, &fx), &p), &g0), &step) in
                    s.iter_mut().zip(fx).zip(p).zip(&g0[..]).zip(&step[..])
                {
                    let b = g0 + step * fx;
                    let d = (b - p) / b;
                    *s = if d > *s { d } else { *s };
                }
            }
        }
        for (o, &v) in bytes.iter_mut().zip(s.iter()) {
            *o = truncate_to_u8((v * 255.0).clamp(0.0, 255.0));
        }
    }

    /// Counts a row's strengths into `hist` and its pixels of ink evidence into `band_ink`.
    fn count(&self, out: &[u8], hist: &mut [u32; 256], band_ink: &mut [u16]) {
        for (x, &v) in out.iter().enumerate() {
            hist[v as usize] += 1;
            if v >= INK_EVIDENCE {
                let bi = self.xs_block[x] as usize;
                band_ink[bi] = band_ink[bi].saturating_add(1);
            }
        }
    }
}

/// A row's columns in phase-major order, for [`strength_maps`]: the columns between the same
/// two block centres form a run, and slot `phase · runs + run` holds column `phase` of run
/// `run`. Slots that no column has (the phases past a short run's end, at the row's ends) are
/// computed with the rest and never read back.
struct PhaseLayout {
    /// Each run's left and right block centre.
    x0: Vec<u32>,
    x1: Vec<u32>,
    /// Each column's slot.
    slot: Vec<u32>,
    /// Each slot's interpolation fraction (0 in the slots no column has).
    fx: Vec<f32>,
}

impl PhaseLayout {
    /// The layout of a row of `w` columns, blocks of `block`, `bw` blocks across (`w > 0`).
    fn new(w: usize, block: usize, bw: usize) -> PhaseLayout {
        let xs: Vec<(usize, usize, f32)> = (0..w).map(|x| interp_index(x, block, bw)).collect();
        // Runs of columns between the same two block centres: `(first, end, x0, x1)`.
        let mut runs: Vec<(usize, usize, usize, usize)> = Vec::new();
        for (x, &(x0, x1, _)) in xs.iter().enumerate() {
            match runs.last_mut() {
                Some(r) if (r.2, r.3) == (x0, x1) => r.1 = x + 1,
                _ => runs.push((x, x + 1, x0, x1)),
            }
        }
        let phases = runs.iter().map(|r| r.1 - r.0).max().unwrap_or(0);
        let n = runs.len();
        let mut slot = vec![0u32; w];
        let mut fx = vec![0f32; phases * n];
        for (j, &(first, end, _, _)) in runs.iter().enumerate() {
            for x in first..end {
                let at = (x - first) * n + j;
                slot[x] = at as u32;
                fx[at] = xs[x].2;
            }
        }
        PhaseLayout {
            x0: runs.iter().map(|r| r.2 as u32).collect(),
            x1: runs.iter().map(|r| r.3 as u32).collect(),
            slot,
            fx,
        }
    }
}

/// A [`strength_maps`] job's row buffers, in a row's [`PhaseLayout`] where they are per slot.
/// Every value read from them has been written first, or is the zero it was made with: the
/// pixels of the slots that no column has, whose strengths are never taken back out.
struct RowScratch {
    /// The row's pixels, one buffer per channel.
    pixel: [Vec<f32>; 3],
    /// One channel's paper estimate between two block rows, per block.
    col: Vec<f32>,
    /// Per run: the estimate at its left centre, and the step to its right one.
    ends: (Vec<f32>, Vec<f32>),
    /// Strength per slot, and as a byte.
    s: Vec<f32>,
    bytes: Vec<u8>,
}

impl RowScratch {
    fn new(layout: &PhaseLayout, bw: usize) -> RowScratch {
        let (runs, slots) = (layout.x0.len(), layout.fx.len());
        RowScratch {
            pixel: [vec![0f32; slots], vec![0f32; slots], vec![0f32; slots]],
            col: vec![0f32; bw],
            ends: (vec![0f32; runs], vec![0f32; runs]),
            s: vec![0f32; slots],
            bytes: vec![0u8; slots],
        }
    }
}

/// `x as u8` for `x` in `0.0..=255.0`, in operations the compiler vectorises (its saturating
/// `as` conversions it does one lane at a time): adding 2²³ rounds `x` to the nearest integer,
/// which is then read from the sum's bits and lowered by one where the rounding went up. The
/// same value (a test checks it on every `f32` from ¼ to 255 and on every 64th below).
#[inline(always)]
fn truncate_to_u8(x: f32) -> u8 {
    const TWO_23: f32 = 8_388_608.0;
    let y = x + TWO_23;
    let rounded = y.to_bits().wrapping_sub(TWO_23.to_bits());
    (rounded.wrapping_sub(u32::from(y - TWO_23 > x))) as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every `f32` from ¼ to 255, and every 64th below, converts as `as u8` converts it.
    #[test]
    fn truncation_to_u8_is_as_u8() {
        let check = |x: f32| assert_eq!(truncate_to_u8(x), x as u8, "{x}");
        for bits in (0..0.25f32.to_bits()).step_by(64) {
            check(f32::from_bits(bits));
        }
        for bits in 0.25f32.to_bits()..=255f32.to_bits() {
            check(f32::from_bits(bits));
        }
    }

    /// Step 1 by its definition, one channel at a time: the paper estimate per block.
    fn naive_paper(bmax: &Plane<u8>, quartiles: &Plane<u8>, params: Params, g: &Grid) -> Vec<f32> {
        let radius = window_radius(params, g);
        let closing = min_filter(&max_filter(bmax, radius), radius);
        let f = match params.background {
            Background::Closing => closing,
            Background::Median => {
                let med = median_filter(quartiles, radius);
                let diff: Vec<u8> = (closing.as_slice().iter().zip(med.as_slice()))
                    .map(|(&k, &m)| k.saturating_sub(m))
                    .collect();
                let slack = kth_smallest(&diff, diff.len() / 2).saturating_add(QUARTILE_SLACK);
                Plane::from_fn(g.bw, g.bh, |x, y| {
                    med[(x, y)].saturating_add(slack).min(closing[(x, y)])
                })
            }
        };
        box3(&box3(&f))
            .as_slice()
            .iter()
            .map(|&v| v.max(1) as f32)
            .collect()
    }

    /// Step 2 by its definition, pixel by pixel: the strength against the paper estimate
    /// interpolated bilinearly between block centres.
    fn naive_strength(rgb: &RgbImage, bg: &[Vec<f32>; 3], g: &Grid) -> Plane<u8> {
        Plane::from_fn(g.w, g.h, |x, y| {
            let (x0, x1, fx) = interp_index(x, g.block, g.bw);
            let (y0, y1, fy) = interp_index(y, g.block, g.bh);
            let p = rgb.get_pixel(x as u32, y as u32).0;
            let mut s = 0f32;
            for c in 0..3 {
                let at = |bx: usize, by: usize| bg[c][by * g.bw + bx];
                let (t0, t1) = (at(x0, y0), at(x1, y0));
                let (b0, b1) = (at(x0, y1), at(x1, y1));
                let (l, r) = (t0 + (b0 - t0) * fy, t1 + (b1 - t1) * fy);
                let b = l + (r - l) * fx;
                let d = (b - p[c] as f32) / b;
                if d > s {
                    s = d;
                }
            }
            (s * 255.0).clamp(0.0, 255.0) as u8
        })
    }

    /// Steps 1–2 by their definitions, one map at a time.
    fn reference(rgb: &RgbImage, params: Params) -> Strength {
        let g = Grid::of(rgb);
        let (bmax, quartiles) = block_maxima_and_quartiles(rgb, &g);
        let bg: [Vec<f32>; 3] =
            std::array::from_fn(|c| naive_paper(&bmax[c], &quartiles[c], params, &g));
        let strength = naive_strength(rgb, &bg, &g);
        let mut hist = [0u32; 256];
        let mut block_ink = Plane::new(g.bw, g.bh, 0u16);
        for y in 0..g.h {
            for x in 0..g.w {
                let v = strength[(x, y)];
                hist[v as usize] += 1;
                if v >= INK_EVIDENCE {
                    block_ink[(x / g.block, y / g.block)] += 1;
                }
            }
        }
        let map = PixelMap {
            strength,
            hist,
            block_ink,
        };
        g.strength(map, bmax)
    }

    /// A picture of paper, light falling off across it, strokes of several colours and noise:
    /// every pixel from a seeded hash, so a case is reproducible from its numbers.
    fn page(w: u32, h: u32, seed: u64) -> RgbImage {
        let hash = |x: u32, y: u32, c: u32| {
            let mut v = seed ^ (x as u64) << 32 ^ (y as u64) << 8 ^ c as u64;
            v = v.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            v ^= v >> 29;
            v = v.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            (v >> 56) as u8
        };
        RgbImage::from_fn(w, h, |x, y| {
            let light = 255 - (x * 60 / w.max(1)) as u8 - (y * 30 / h.max(1)) as u8;
            let stroke = (x + 2 * y + seed as u32) % 37 < 3 || (3 * x + y) % 53 < 2;
            image::Rgb(std::array::from_fn(|c| {
                let base = if stroke {
                    light / (2 + c as u8 + (seed % 3) as u8)
                } else {
                    light
                };
                base.saturating_sub(hash(x, y, c as u32) % 24)
            }))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn the_row_wise_maps_are_the_pixel_by_pixel_ones(
            w in 1u32..700, h in 1u32..90, seed in 0u64..1000, which in 0usize..3
        ) {
            let rgb = page(w, h, seed);
            let params = [Params::PHOTO, Params::SHEET, Params::CROP][which];
            prop_assert_eq!(strength(&rgb, params), reference(&rgb, params));
        }

        #[test]
        fn the_photo_and_sheet_maps_together_are_the_two_alone(
            w in 1u32..700, h in 1u32..90, seed in 0u64..1000
        ) {
            let rgb = page(w, h, seed);
            let (photo, sheet) = photo_and_sheet_strength(&rgb);
            prop_assert_eq!(photo, reference(&rgb, Params::PHOTO));
            prop_assert_eq!(sheet, reference(&rgb, Params::SHEET).strength);
        }
    }

    /// Pages at both working sizes (blocks of 8 and 5 px, windows of many blocks), both ways.
    #[test]
    fn a_working_size_page_is_the_same_both_ways() {
        for (w, h) in [(1600, 1200), (1008, 756)] {
            let rgb = page(w, h, 7);
            let (photo, sheet) = photo_and_sheet_strength(&rgb);
            assert_eq!(photo, reference(&rgb, Params::PHOTO));
            assert_eq!(sheet, reference(&rgb, Params::SHEET).strength);
            assert!(photo.hist[0] < w * h, "the page has ink");
        }
    }
}
