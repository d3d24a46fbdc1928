//! Preprocessing: flat-field the light, map ink (colour-aware), binarise, tidy.
//!
//! 1. **Background (paper) estimate.** The image is cut into square blocks (`block` ≈ long side
//!    / 200, 8 px at 1600 px) and the per-channel *maximum* of each block is kept: ink and thin
//!    rulings are darker than paper, so a block maximum sees the paper as long as any paper shows
//!    in the block. A max filter over `window` pixels (long side / 16 ≈ 100 px for photos, wider
//!    than any felt-tip stroke or filled head) then removes blocks that are fully inked, and two
//!    3×3 box blurs smooth the result. This is a downsampled greyscale closing, i.e. the classic
//!    "estimate the paper by a large max filter" flat-field, at 1/64 of the cost. The max filter
//!    is followed by a min filter of the same radius (a grey *closing*): a plain max filter
//!    smeared the lit paper ~50 px into every broad shadow, whose edge then binarised as a
//!    huge blob that set the typical glyph size and got every arrow rejected.
//!
//!    Once a photo is known to show a *sheet*, it is redone with [`Background::Median`]: the
//!    *lower* of the closing and a robust estimate — the upper quartile of each block (paper
//!    covers well over a quarter of a block even on squared paper; the median itself let grid
//!    lines binarise), then the median over the same window. The closing follows the brightest
//!    pixels, and JPEG rings a bright halo (chroma overshoot) around strong coloured strokes: on
//!    cream paper a row of blue felt-tip arrows lifted the background of its whole row, which
//!    then binarised as one black bar. The median alone failed at the edges of broad shadows
//!    (it follows whichever side fills most of the window, and lifted the shaded side); taking
//!    the lower of the two never makes paper look darker than the closing did. On the 200
//!    synthetic test photos (seed 3), with the regrouping of `segment`, this raised the sheets
//!    read exactly from 28 to 34 of 103 and the sheet symbols found from 650 to 699 of 882. Cards keep the closing: near a small card's edge the
//!    window holds as much table as card.
//! 2. **Ink strength** at each pixel is `max over R,G,B of (bg_c − I_c) / bg_c`: darkness
//!    relative to the local paper in the channel where the ink is darkest. Grey pencil darkens
//!    all three channels a little; red felt-tip darkens G and B a lot; yellow darkens B. Dividing
//!    by the local background makes the measure independent of the light (shadowed paper has the
//!    same ratio as lit paper) and of a pastel card's colour.
//! 3. **Binarisation** by hysteresis on the strength: the paper's level and noise are measured
//!    from the histogram *of the region of interest only* (the sheet or the card interiors, from
//!    the layout: a whole-frame histogram is dominated by table texture, which pushed the
//!    thresholds to their 120/200 caps and erased all pencil), median `m` and MAD `σ`;
//!    `low = max(16, m + 3.5σ)` and `high = max(34, m + 7σ, 1.6·low)`. Seeds need 7σ, so
//!    noise never seeds; growth through 3.5σ pixels only adds a pixel or two around strokes.
//!    Faint pencil measured at 40–75 peak strength on the generated sheets, hence the floors. Pixels above `high` seed strokes, which grow through pixels
//!    above `low` (8-connected). Faint, grainy pencil survives because its darker grains seed the
//!    stroke and its lighter grains join it; isolated JPEG noise and paper texture never reach
//!    `high`. The absolute floors (16/255 ≈ 6 %, 34/255 ≈ 13 % darker than the paper) are the
//!    global contrast floor that makes a blank page produce no ink at all.
//!
//!    On a sheet the thresholds are measured **tile by tile** ([`binarise_tiled`], 4×4 tiles,
//!    blended bilinearly, never below the global ones): a broad shadow's edge or a grainy corner
//!    binarised as noise with global thresholds; measured locally, that tile gets its own,
//!    higher ones. (Letting clean tiles go *below* the global thresholds kept more faint pencil
//!    but binarised the grid of squared paper.) Then [`trim_halos`] cuts, mark by mark, pixels
//!    weaker than 20 % of the mark's own 90th-percentile strength (never above the seed
//!    threshold): JPEG ringing and blur around bold felt-tip glued neighbouring arrows into one
//!    blob. Measured on 3 × 200 synthetic photos (seeds 3, 4, 5), sheets read exactly: 49, 36, 46
//!    before; 53, 44, 47 with the tiles alone; 54, 49, 48 with the trim at 20 % (at 30 %: 49,
//!    50, 45, more symbols missed). Seeds 3–5 were all looked at while choosing these; seed 6
//!    was kept aside for the figure in the README.
//!
//!    Cards binarise the strength blurred over 3×3 ([`blur121`], binomial weights that keep
//!    half of a 1 px line): pixel by pixel, paper grain and JPEG noise broke faint pencil into
//!    specks. (On sheets the same blur read more photos exactly, 47 → 55 of 104 on seed 7, but
//!    left remnants of aliased rulings that joined a glyph in the ruled-paper test; not yet.)
//! 4. **Morphology**: a 3×3 closing fills pinholes and grain gaps in strokes and smooths edges;
//!    no opening (it would erase 1–2 px ballpoint lines) — specks are removed later by size,
//!    relative to the other marks on the page.

use crate::blocks::{Grid, block_maxima, block_maxima_and_quartiles};
use crate::extrema::{Extreme, running_extreme};
use crate::rank::kth_smallest;
use rayon::prelude::*;

/// Parameters that differ between whole photos and single-glyph crops.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// Background window as a fraction of the long side.
    pub window_frac: f64,
    /// How the paper's level is estimated over that window.
    pub background: Background,
}

/// The paper estimate of step 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    /// Block maxima, then a grey closing: follows a bright card on a darker table up to its
    /// edge, but also picks up the bright JPEG halos that ring around strong coloured strokes
    /// (on cream paper a row of blue felt-tip arrows then lifts the whole row's background,
    /// and the row binarises as one black bar).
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

/// Steps 1–2: the ink-strength map and the block maps.
pub struct Strength {
    /// Ink strength per pixel (0 = paper, 255 = black on white).
    pub strength: Vec<u8>,
    /// Histogram of `strength`.
    pub hist: [u32; 256],
    /// Block size in pixels.
    pub block: usize,
    /// Width in blocks.
    pub bw: usize,
    /// Height in blocks.
    pub bh: usize,
    /// Block maximum of the luma.
    pub block_luma: Vec<u8>,
    /// Per block, the number of pixels with a clear ink strength (≥ [`INK_EVIDENCE`]).
    pub block_ink: Vec<u16>,
    /// Block maximum of each colour channel.
    pub block_rgb: [Vec<u8>; 3],
}

/// Strength that counts as evidence of ink in [`Strength::block_ink`] (≈ 12 % darker than the
/// local paper): used by the layout to tell inked cards from blank table patches.
pub const INK_EVIDENCE: u8 = 32;

#[cfg(test)]
pub fn strength_map(rgb: &image::RgbImage, params: Params) -> Vec<u8> {
    strength(rgb, params).strength
}

/// Steps 3–4: hysteresis with thresholds from `hist` (the histogram of the region of
/// interest), then a 3×3 closing.
pub fn binarise(strength: &[u8], w: usize, h: usize, hist: &[u32; 256]) -> Vec<u8> {
    binarise_with_floors(strength, w, h, hist, FLOORS)
}

/// The absolute contrast floors `(low, high)` of the hysteresis thresholds.
pub const FLOORS: (f64, f64) = (16.0, 34.0);

/// Floors for a crop known to hold a glyph, when [`FLOORS`] found nothing (faint pencil on a
/// small crop).
pub const RELAXED_FLOORS: (f64, f64) = (8.0, 18.0);

/// [`binarise`] with explicit floors.
pub fn binarise_with_floors(
    strength: &[u8],
    w: usize,
    h: usize,
    hist: &[u32; 256],
    floors: (f64, f64),
) -> Vec<u8> {
    let total = hist.iter().map(|&c| c as u64).sum::<u64>().max(1);
    let (low, high) = thresholds(hist, total, floors);
    let mut ink = hysteresis(strength, w, h, low, high);
    close3_in_place(&mut ink, &mut vec![0u8; w * h], w, h);
    ink
}

/// Histogram of `strength` over the blocks where `mask` (block map, `bw` wide) is set.
pub fn masked_hist(
    strength: &[u8],
    w: usize,
    h: usize,
    mask: &[u8],
    block: usize,
    bw: usize,
) -> [u32; 256] {
    let mut hist = [0u32; 256];
    for (y, row) in strength.chunks_exact(w).take(h).enumerate() {
        let mrow = &mask[(y / block) * bw..];
        for (run, &inside) in row.chunks(block).zip(mrow) {
            if inside != 0 {
                for &v in run {
                    hist[v as usize] += 1;
                }
            }
        }
    }
    hist
}

/// Steps 1–2.
pub fn strength(rgb: &image::RgbImage, params: Params) -> Strength {
    let grid = Grid::of(rgb);
    let (bmax, quartiles) = match params.background {
        Background::Median => {
            let (bmax, quartiles) = block_maxima_and_quartiles(rgb.as_raw(), &grid);
            (bmax, Some(quartiles))
        }
        Background::Closing => (block_maxima(rgb.as_raw(), &grid), None),
    };
    let paper = paper_estimate(&bmax, quartiles.as_ref(), params, &grid);
    let [map] = strength_maps(rgb.as_raw(), &grid, [&paper], [true]);
    grid.strength(map, bmax)
}

/// The two maps a photo's analysis starts with, [`strength`] with [`Params::PHOTO`] and the
/// strength map of [`strength`] with [`Params::SHEET`], worked out together: the block
/// statistics once (maxima and quartiles side by side), the grey closing of the block maxima
/// once (both estimates start from the same one: their windows are the same), and both maps in
/// one pass over the pixels (each pixel row is unpacked once). The same values as two calls,
/// to the bit (a test checks it).
pub fn photo_and_sheet_strength(rgb: &image::RgbImage) -> (Strength, Vec<u8>) {
    let grid = Grid::of(rgb);
    let data = rgb.as_raw();
    let (bmax, quartiles) = block_maxima_and_quartiles(data, &grid);
    let radius = window_radius(Params::PHOTO, &grid);
    debug_assert_eq!(radius, window_radius(Params::SHEET, &grid));
    // Per channel (one per thread), the closing once, then both estimates from it.
    let (photo, sheet): (Vec<Vec<f32>>, Vec<Vec<f32>>) = (0..3)
        .into_par_iter()
        .map(|c| {
            let closing = closing(&bmax[c], &grid, radius);
            // The longer task first: it starts at once on this thread, while the other waits
            // to be taken by an idle one (a rayon worker can take a millisecond to wake).
            let (sheet, photo) = rayon::join(
                || paper_channel(closing.clone(), Some(&quartiles[c]), radius, &grid),
                || paper_channel(closing.clone(), None, radius, &grid),
            );
            (photo, sheet)
        })
        .unzip();
    let three = |v: Vec<Vec<f32>>| -> [Vec<f32>; 3] { v.try_into().expect("three channels") };
    let (photo, sheet) = (three(photo), three(sheet));
    // The sheet's histogram and block counts are not needed (the analysis takes the histogram
    // of the sheet's own blocks), so they are not counted.
    let [photo_map, sheet_map] = strength_maps(data, &grid, [&photo, &sheet], [true, false]);
    (grid.strength(photo_map, bmax), sheet_map.strength)
}

impl Grid {
    /// Puts a map and the block maxima together into a [`Strength`].
    fn strength(&self, map: PixelMap, bmax: [Vec<u8>; 3]) -> Strength {
        let block_luma: Vec<u8> = (0..self.bw * self.bh)
            .map(|i| ((bmax[0][i] as u32 + 2 * bmax[1][i] as u32 + bmax[2][i] as u32) / 4) as u8)
            .collect();
        Strength {
            strength: map.strength,
            hist: map.hist,
            block: self.block,
            bw: self.bw,
            bh: self.bh,
            block_luma,
            block_ink: map.block_ink,
            block_rgb: bmax,
        }
    }
}

/// Step 1's paper estimate on the block grid, per channel (at least 1, as `f32` for step 2).
/// `quartiles` are the block quartiles of [`block_maxima_and_quartiles`], needed by
/// [`Background::Median`] only.
fn paper_estimate(
    bmax: &[Vec<u8>; 3],
    quartiles: Option<&[Vec<u8>; 3]>,
    params: Params,
    g: &Grid,
) -> [Vec<f32>; 3] {
    let radius = window_radius(params, g);
    let quartiles = quartiles.filter(|_| params.background == Background::Median);
    // The three channels' paper estimates are independent: one per thread.
    let bg: Vec<Vec<f32>> = (0..3)
        .into_par_iter()
        .map(|c| {
            let closing = closing(&bmax[c], g, radius);
            paper_channel(closing, quartiles.map(|q| q[c].as_slice()), radius, g)
        })
        .collect();
    bg.try_into().expect("three channels")
}

/// The radius, in blocks, of a paper estimate's window.
fn window_radius(params: Params, g: &Grid) -> usize {
    (((g.long as f64 * params.window_frac) / (2.0 * g.block as f64)).ceil() as usize).max(1)
}

/// Grey closing (max then min) of one channel's block maxima: removes ink narrower than the
/// window but keeps the steps of broad shadows, which a plain max filter would smear into the
/// shade.
fn closing(bmax: &[u8], g: &Grid, radius: usize) -> Vec<u8> {
    let f = max_filter(bmax, g.bw, g.bh, radius);
    min_filter(&f, g.bw, g.bh, radius)
}

/// One channel's paper estimate from its `closing`: the closing itself
/// ([`Background::Closing`]), or with the channel's block `quartiles`, their median over the
/// window held below the closing ([`Background::Median`]); then smoothed.
fn paper_channel(closing: Vec<u8>, quartiles: Option<&[u8]>, radius: usize, g: &Grid) -> Vec<f32> {
    let (bw, bh) = (g.bw, g.bh);
    let f = match quartiles {
        // Each block's upper quartile, then the median over the window.
        Some(quartiles) => {
            let med = median_filter(quartiles, bw, bh, radius);
            // The closing sits a few levels above the quartile on clean paper (it follows
            // the brightest grain); that typical offset, measured on this photo, is added
            // back so that only the halos' local excess is cut.
            let diff: Vec<u8> = closing
                .iter()
                .zip(&med)
                .map(|(&k, &m)| k.saturating_sub(m))
                .collect();
            let offset = kth_smallest(&diff, diff.len() / 2);
            let slack = offset.saturating_add(QUARTILE_SLACK);
            med.iter()
                .zip(&closing)
                .map(|(&m, &k)| m.saturating_add(slack).min(k))
                .collect()
        }
        None => closing,
    };
    let f = box3(&box3(&f, bw, bh), bw, bh);
    f.into_iter().map(|v| v.max(1) as f32).collect()
}

/// Step 2's result for one paper estimate: the strength per pixel, its histogram, and per block
/// the pixels of clear ink strength.
struct PixelMap {
    strength: Vec<u8>,
    hist: [u32; 256],
    block_ink: Vec<u16>,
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
/// inside the picture) share the interpolation's two ends. Done run by run, those were loops
/// of five columns at the working size, done one column at a time; in a one-core profile they
/// had about 40 % of these maps' samples. So the float work is done in a row's
/// [`PhaseLayout`] instead: the first column of every run side by side, then every second
/// column, and so on, which makes each run's ends a contiguous row that lines up with its
/// columns. The pixels are put into that layout as they are unpacked, and the strength bytes
/// are taken back out of it, one at a time, and that costs most of what the vectorised loop
/// saves: both maps of a 1008×756 page with their paper estimates
/// ([`photo_and_sheet_strength`], one core) went from 22.1–22.6 ms to 21.4–21.7 ms.
///
/// Every value is computed with the same operations in the same order as pixel by pixel, so
/// the maps are the same to the bit (a test checks it against that loop).
fn strength_maps<const N: usize>(
    data: &[u8],
    g: &Grid,
    papers: [&[Vec<f32>; 3]; N],
    counted: [bool; N],
) -> [PixelMap; N] {
    let (w, h, block, bw, bh) = (g.w, g.h, g.block, g.bw, g.bh);
    let mut maps: [PixelMap; N] = std::array::from_fn(|_| PixelMap {
        strength: vec![0u8; w * h],
        hist: [0; 256],
        block_ink: vec![0u16; bw * bh],
    });
    if w == 0 || h == 0 {
        return maps;
    }
    let layout = PhaseLayout::new(w, block, bw);
    let (runs, slots) = (layout.x0.len(), layout.fx.len());
    // Each column's block, looked up rather than divided per pixel.
    let xs_block: Vec<u32> = (0..w).map(|x| (x / block) as u32).collect();
    let band = (block * w).max(1);
    // Rows of blocks are independent (each has its own row of block counts and a histogram that
    // is added up after), so they are shared out between threads.
    let mut bands: Vec<(usize, [Band<'_>; N])> = Vec::new();
    {
        let mut strength_chunks: Vec<_> = maps
            .iter_mut()
            .map(|m| {
                m.strength
                    .chunks_mut(band)
                    .zip(m.block_ink.chunks_mut(bw.max(1)))
            })
            .collect();
        for by in 0..bh {
            let parts: [Band<'_>; N] = std::array::from_fn(|k| {
                strength_chunks[k]
                    .next()
                    .expect("one band per row of blocks")
            });
            bands.push((by, parts));
        }
    }
    // The rows' working buffers, made once per job rather than once per band. Every value read
    // from them has been written first, or is the zero it was made with: the pixels of the
    // slots that no column has, whose strengths are never taken back out.
    let scratch = || RowScratch {
        pixel: [vec![0f32; slots], vec![0f32; slots], vec![0f32; slots]],
        col: vec![0f32; bw],
        ends: (vec![0f32; runs], vec![0f32; runs]),
        s: vec![0f32; slots],
        bytes: vec![0u8; slots],
    };
    let hists: Vec<[[u32; 256]; N]> = bands
        .into_par_iter()
        .map_init(scratch, |sc, (by, mut parts)| {
            let RowScratch {
                pixel,
                col,
                ends: (g0, step),
                s,
                bytes,
            } = sc;
            let mut hists = [[0u32; 256]; N];
            let rows = parts[0].0.len() / w.max(1);
            for dy in 0..rows {
                let y = by * block + dy;
                let row = &data[y * w * 3..(y + 1) * w * 3];
                for (p, &at) in row.chunks_exact(3).zip(&layout.slot) {
                    for c in 0..3 {
                        pixel[c][at as usize] = p[c] as f32;
                    }
                }
                let (y0, y1, fy) = interp_index(y, block, bh);
                for (k, paper) in papers.iter().enumerate() {
                    s.fill(0.0);
                    for c in 0..3 {
                        // The grid between block rows (`col`), each run's ends, then the
                        // strength phase by phase.
                        let (top, bot) = (
                            &paper[c][y0 * bw..(y0 + 1) * bw],
                            &paper[c][y1 * bw..(y1 + 1) * bw],
                        );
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
                    let (out, band_ink) = &mut parts[k];
                    let out = &mut out[dy * w..(dy + 1) * w];
                    for (o, &at) in out.iter_mut().zip(&layout.slot) {
                        *o = bytes[at as usize];
                    }
                    if !counted[k] {
                        continue;
                    }
                    let hist = &mut hists[k];
                    for (x, &v) in out.iter().enumerate() {
                        hist[v as usize] += 1;
                        if v >= INK_EVIDENCE {
                            let bi = xs_block[x] as usize;
                            band_ink[bi] = band_ink[bi].saturating_add(1);
                        }
                    }
                }
            }
            hists
        })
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

/// `x as u8` for `x` in `0.0..=255.0`, in operations the compiler vectorises (its saturating
/// `as` conversions it does one lane at a time, which took about a fifth of [`strength_maps`]
/// in a profile): adding 2²³ rounds `x` to the nearest integer, which is then read from the
/// sum's bits and lowered by one where the rounding went up. The same value (a test checks it
/// on every `f32` from ¼ to 255 and on every 64th below).
#[inline(always)]
fn truncate_to_u8(x: f32) -> u8 {
    const TWO_23: f32 = 8_388_608.0;
    let y = x + TWO_23;
    let rounded = y.to_bits().wrapping_sub(TWO_23.to_bits());
    (rounded.wrapping_sub(u32::from(y - TWO_23 > x))) as u8
}

/// Median over a `(2r + 1)²` window (clipped at the borders), sampling every other row and
/// column of the window when `r > 3` (the window is large and smooth; a quarter of it is as good
/// a sample and four times cheaper).
///
/// Along each row the window slides: a histogram of its samples (256 fine and 16 coarse
/// counters) loses the columns that leave and gains those that enter, and the median is read
/// from the counters. A window's sampled columns start at its first column `x0 = max(x − r, 0)`,
/// so the windows fall into chains whose samples share a residue: those clipped on the left
/// (`x0 = 0`, one chain growing on the right) and, past them, one chain per column parity when
/// every other column is sampled (where the right border clips a window, its chain only loses
/// columns). Every window's median is the value of the same rank among the same samples as
/// window by window (property tests check it against that definition). Sliding through the
/// clipped columns too, rather than ranking each of them afresh, keeps wide windows cheap (at a
/// radius of 45 blocks on a 200-block-wide grid nearly half the columns are clipped).
///
/// The sheet's radius is 7 blocks at both working sizes, so each step counts two columns of 8
/// samples. Two other ways were measured on a 202 × 152 grid and dropped: column histograms
/// added whole, with fine counters brought up to date lazily (Perreault and Hébert), took
/// 1.96 ms against 1.50 at radius 7 (and 2.0 against 5.0 at radius 45); finding the rank
/// without branches, by counting the bins whose running total is at most the rank, took 2.37.
pub fn median_filter(src: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    let step = if r > 3 { 2 } else { 1 };
    let mut out = vec![0u8; w * h];
    if w == 0 {
        return out;
    }
    for y in 0..h {
        let (y0, y1) = (y.saturating_sub(r), (y + r).min(h - 1));
        let rows: Vec<usize> = (y0..=y1).step_by(step).collect();
        let out_row = &mut out[y * w..(y + 1) * w];
        // Adds (`+1`) or removes (`-1` as `u32::MAX`, wrapping) column `x`'s samples.
        let count = |fine: &mut [u32; 256], coarse: &mut [u32; 16], x: usize, d: u32| {
            for &yy in &rows {
                let v = src[yy * w + x] as usize;
                fine[v] = fine[v].wrapping_add(d);
                coarse[v >> 4] = coarse[v >> 4].wrapping_add(d);
            }
        };
        // One chain of windows: `xs` ascending, each window's first column `x0` at least the
        // previous one's and of the same residue (mod `step`), its last column not smaller.
        let mut chain = |xs: &mut dyn Iterator<Item = usize>| {
            let mut fine = [0u32; 256];
            let mut coarse = [0u32; 16];
            // Sampled columns in the histogram: `lo`, `lo + step`, … below `next`.
            let (mut lo, mut next) = (usize::MAX, 0usize);
            for x in xs {
                let (x0, x1) = (x.saturating_sub(r), (x + r).min(w - 1));
                if lo == usize::MAX {
                    (lo, next) = (x0, x0);
                }
                while lo < x0 {
                    count(&mut fine, &mut coarse, lo, u32::MAX);
                    lo += step;
                }
                while next <= x1 {
                    count(&mut fine, &mut coarse, next, 1);
                    next += step;
                }
                let columns = (next - lo) / step;
                out_row[x] = rank_of(&fine, &coarse, rows.len() * columns / 2);
            }
        };
        chain(&mut (0..=r.min(w - 1)));
        for first in (r + 1..w).take(step) {
            chain(&mut (first..w).step_by(step));
        }
    }
    out
}

/// The value of rank `k` (0-based) in a histogram of bytes with its 16 coarse sums.
fn rank_of(fine: &[u32; 256], coarse: &[u32; 16], k: usize) -> u8 {
    let mut below = 0usize;
    for (bin, &c) in coarse.iter().enumerate() {
        if below + c as usize > k {
            let mut rest = k - below;
            for (j, &f) in fine[bin * 16..bin * 16 + 16].iter().enumerate() {
                if rest < f as usize {
                    return (bin * 16 + j) as u8;
                }
                rest -= f as usize;
            }
        }
        below += c as usize;
    }
    unreachable!("rank {k} beyond the {below} values counted")
}

fn interp_index(x: usize, block: usize, n: usize) -> (usize, usize, f32) {
    let pos = (x as f32 + 0.5) / block as f32 - 0.5;
    if pos <= 0.0 {
        return (0, 0, 0.0);
    }
    let i0 = (pos.floor() as usize).min(n - 1);
    let i1 = (i0 + 1).min(n - 1);
    (i0, i1, pos - i0 as f32)
}

/// Lowest share of the global thresholds a tile's thresholds may fall to. At 1 a tile can only
/// raise them: letting clean tiles go down to ⅔ binarised the grid of squared paper in them
/// (seed 3 sheets: 256 symbols missed against 220 at 1).
pub const TILE_FLOOR: f32 = 1.0;

/// Tiles per side of the sheet for [`binarise_tiled`].
pub const THRESHOLD_TILES: usize = 4;

/// Hysteresis with thresholds measured tile by tile (`global`: the sheet's own [`thresholds`]):
/// the sheet (`mask`, in blocks) is cut into
/// `tiles × tiles` tiles, each tile's thresholds come from its own histogram (see
/// [`thresholds`]; a tile with too little sheet in it takes the global ones), and every pixel
/// uses the bilinear blend of the four nearest tile centres. A broad shadow's edge or a
/// grainy corner binarises as noise under thresholds measured over the whole sheet; measured
/// locally, that part gets higher ones. A tile's thresholds are never below [`TILE_FLOOR`] ×
/// the global ones, so a clean tile does not binarise its grain or the grid of squared paper.
/// Returns the ink (after the usual 3×3 closing).
#[allow(clippy::too_many_arguments)]
pub fn binarise_tiled(
    strength: &[u8],
    w: usize,
    h: usize,
    mask: &[u8],
    block: usize,
    bw: usize,
    tiles: usize,
    global: (u8, u8),
) -> Vec<u8> {
    let tiles = tiles.max(1);
    let (tw, th) = (w.div_ceil(tiles).max(1), h.div_ceil(tiles).max(1));
    let mut hists = vec![[0u32; 256]; tiles * tiles];
    // Each column's tile, looked up rather than divided per pixel.
    let tile_of_x: Vec<usize> = (0..w).map(|x| (x / tw).min(tiles - 1)).collect();
    // Rows of tiles are counted side by side (the last one also takes the rows past
    // `tiles × th`, as `(y / th).min(tiles − 1)` puts them there).
    hists
        .par_chunks_mut(tiles)
        .enumerate()
        .for_each(|(ty, tile_row)| {
            let last = ty + 1 == tiles;
            let rows = (ty * th).min(h)..if last { h } else { ((ty + 1) * th).min(h) };
            for y in rows {
                let mrow = &mask[(y / block) * bw..];
                let row = &strength[y * w..(y + 1) * w];
                for (bx, (run, &inside)) in row.chunks(block).zip(mrow).enumerate() {
                    if inside != 0 {
                        for (i, &v) in run.iter().enumerate() {
                            tile_row[tile_of_x[bx * block + i]][v as usize] += 1;
                        }
                    }
                }
            }
        });
    let tile_area = (tw * th) as u64;
    let per_tile: Vec<(f32, f32)> = hists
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
        .collect();
    // Per-pixel thresholds by bilinear blending of the tile centres, into a map of seeds (2)
    // and pixels that may grow a stroke (1), once per pixel: the flood fill asks about a pixel
    // once per inked neighbour. A pixel below the global low threshold is neither (tiles never
    // go below the global thresholds).
    //
    // The blend along x depends only on the column and the tile row, so it is worked out once
    // per tile row (`along_x`); each pixel row then blends two of those rows along y. These are
    // the same operations in the same order as blending the four tile centres pixel by pixel,
    // so the thresholds are bit for bit the same, but the rows are now plain loops without
    // branches or lookups, which vectorise (pixel by pixel, with a test of the global
    // threshold first, this was 3–5 % of `hpl read` on one core). `v ≥ round(t)` is tested as
    // `t < v + ½`, which is the same for an integer `v` and `t ≥ 0` (round half away from zero
    // is ⌊t + ½⌋ there) and also holds for `t < 0`, without a call to `roundf` per pixel.
    let xs: Vec<_> = (0..w).map(|x| interp_index(x, tw, tiles)).collect();
    let along_x: Vec<[Vec<f32>; 2]> = (0..tiles)
        .map(|ty| {
            let tile_row = &per_tile[ty * tiles..(ty + 1) * tiles];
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
    let (glow, ghigh) = (global.0, global.1);
    let mut class = vec![0u8; w * h];
    // Rows are independent and shared out between threads.
    class
        .par_chunks_mut(w.max(1))
        .zip(strength.par_chunks(w.max(1)))
        .enumerate()
        .for_each(|(y, (cls_row, row))| {
            let (y0, y1, fy) = interp_index(y, th, tiles);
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
    // A seed that is below its own low threshold still joins a stroke: it is ink either way,
    // and the strokes through it are flooded from it when the scan reaches it.
    let mut out = hysteresis_by(w, h, &class, |i| class[i] == 2);
    // Closed in place, with the class map (no longer needed) as scratch.
    close3_in_place(&mut out, &mut class, w, h);
    out
}

/// Runs of a binary mask along one axis: out = 1 where the `(2r+1)` window around the pixel
/// holds at least `need` ones (`need` = window size: erosion, outside counts as 0; 1: dilation).
pub(crate) fn window_pass(
    src: &[u8],
    w: usize,
    h: usize,
    r: usize,
    horizontal: bool,
    erode: bool,
) -> Vec<u8> {
    let (len, lines) = if horizontal { (w, h) } else { (h, w) };
    let at = |line: usize, k: usize| {
        if horizontal {
            line * w + k
        } else {
            k * w + line
        }
    };
    let mut out = vec![0u8; w * h];
    let mut prefix = vec![0u32; len + 1];
    for line in 0..lines {
        for k in 0..len {
            prefix[k + 1] = prefix[k] + u32::from(src[at(line, k)] != 0);
        }
        for k in 0..len {
            let lo = k.saturating_sub(r);
            let hi = (k + r + 1).min(len);
            let ones = prefix[hi] - prefix[lo];
            let v = if erode {
                k >= r && k + r < len && ones as usize == 2 * r + 1
            } else {
                ones > 0
            };
            out[at(line, k)] = u8::from(v);
        }
    }
    out
}

/// Morphological opening by a `(2r+1)²` square (separable, prefix sums).
pub(crate) fn open_square(mask: &mut Vec<u8>, w: usize, h: usize, r: usize) {
    if r == 0 || w == 0 || h == 0 {
        return;
    }
    let e = window_pass(
        &window_pass(mask, w, h, r, true, true),
        w,
        h,
        r,
        false,
        true,
    );
    *mask = window_pass(
        &window_pass(&e, w, h, r, true, false),
        w,
        h,
        r,
        false,
        false,
    );
}

/// Share of a mark's own typical strength below which its pixels are a halo (JPEG ringing,
/// blur) rather than the mark: see [`trim_halos`] and the module docs for how it was chosen.
pub const HALO_SHARE: f64 = 0.2;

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
pub fn trim_halos(ink: &mut [u8], strength: &[u8], w: usize, h: usize, share: f64, max_cut: u8) {
    // Marks are the 8-connected pieces of the ink, visited run by run (`crate::runs`): only
    // the inked pixels are read, with no label picture built and scanned twice.
    let pieces = crate::runs::pieces(ink, w, h);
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
    let span = |run: &crate::runs::Run| {
        let row = run.y as usize * w;
        row + run.x0 as usize..row + run.x1 as usize
    };
    let mut hist = vec![[0u32; 64]; marks];
    for (run, &n) in pieces.runs.iter().zip(&number) {
        for &s in &strength[span(run)] {
            hist[n as usize][(s >> 2) as usize] += 1;
        }
    }
    let cut: Vec<u8> = hist
        .iter()
        .map(|hh| {
            let total: u32 = hh.iter().sum();
            let target = total - total / 10;
            let mut acc = 0;
            let mut p90 = 255u32;
            for (b, &c) in hh.iter().enumerate() {
                acc += c;
                if acc >= target {
                    p90 = (b as u32) * 4 + 2;
                    break;
                }
            }
            (p90 as f64 * share).min(max_cut as f64) as u8
        })
        .collect();
    for (run, &n) in pieces.runs.iter().zip(&number) {
        let cut = cut[n as usize];
        let range = span(run);
        for (v, &s) in ink[range.clone()].iter_mut().zip(&strength[range]) {
            if s < cut {
                *v = 0;
            }
        }
    }
}

/// Low and high hysteresis thresholds: see the module docs.
pub fn thresholds(hist: &[u32; 256], total: u64, floors: (f64, f64)) -> (u8, u8) {
    thresholds_by(hist, total, floors, false)
}

/// [`thresholds`] with the paper's noise measured on its clean side only: the smaller of the
/// MAD's estimate and `(m − q₂₅) / 0.674`, the spread of the half of the pixels below the
/// median. On a squared card the grid is a broad upper tail of the histogram that doubled the
/// MAD, and the thresholds (47/83 and 65/112 on seed 7, page 158) lay above the pencil. Sheets
/// are always binarised with it; cards only when their first binarisation left them blank
/// (see `cards`).
pub fn thresholds_clean_side(hist: &[u32; 256], total: u64, floors: (f64, f64)) -> (u8, u8) {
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

/// Hysteresis: pixels ≥ `high` seed, growing through 8-connected pixels ≥ `low`.
pub fn hysteresis(s: &[u8], w: usize, h: usize, low: u8, high: u8) -> Vec<u8> {
    let inked: Vec<u8> = s.iter().map(|&v| u8::from(v >= low || v >= high)).collect();
    hysteresis_by(w, h, &inked, |i| s[i] >= high)
}

/// Hysteresis with a per-pixel test: pixels where `seed` holds seed strokes, growing through
/// the 8-connected non-zero pixels of `inked` (which holds every seed too).
fn hysteresis_by(w: usize, h: usize, inked: &[u8], seed: impl Fn(usize) -> bool) -> Vec<u8> {
    // A pixel is ink when a seed reaches it through growing pixels, 8-connected: that is, when
    // its 8-connected piece of the seed-or-growing pixels holds a seed (the last seed on a path
    // from any seed of the piece reaches it through growing pixels). The pieces are found on
    // runs (`crate::runs`): on a wooden table a third of the photo binarises before the sheet's
    // mask clears it, and flooding it pixel by pixel was a fifth of the page analysis.
    let mut out = vec![0u8; w * h];
    let pieces = crate::runs::pieces(inked, w, h);
    let mut seeded = vec![false; pieces.runs.len()];
    for (run, &first) in pieces.runs.iter().zip(&pieces.first) {
        if !seeded[first as usize] {
            let row = run.y as usize * w;
            seeded[first as usize] = (run.x0..run.x1).any(|x| seed(row + x as usize));
        }
    }
    for (run, &first) in pieces.runs.iter().zip(&pieces.first) {
        if seeded[first as usize] {
            let row = run.y as usize * w;
            out[row + run.x0 as usize..row + run.x1 as usize].fill(1);
        }
    }
    out
}

/// Max filter of radius `r` (square window).
pub fn max_filter(src: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    running_extreme(src, w, h, r, Extreme::Max)
}

/// Min filter of radius `r` (square window).
pub fn min_filter(src: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    running_extreme(src, w, h, r, Extreme::Min)
}

/// 3×3 box mean (edges clamped: the mean of the neighbours inside the picture), separably: a
/// row pass of 3-sums, then a column pass over them (it also runs on whole photos). Inside the
/// picture every divisor is 9 (6 or 3 on the first and last rows), written as a constant so the
/// divisions vectorise; the first and last columns are divided apart.
pub fn box3(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let mut rows = vec![0u16; w * h];
    for (r, o) in src.chunks_exact(w).zip(rows.chunks_exact_mut(w)) {
        if w == 1 {
            o[0] = r[0] as u16;
            continue;
        }
        o[0] = r[0] as u16 + r[1] as u16;
        o[w - 1] = r[w - 2] as u16 + r[w - 1] as u16;
        for (o, t) in o[1..w - 1].iter_mut().zip(r.windows(3)) {
            *o = t[0] as u16 + t[1] as u16 + t[2] as u16;
        }
    }
    // Neighbours inside the picture along one axis.
    let count = |i: usize, n: usize| -> u32 { 1 + u32::from(i > 0) + u32::from(i + 1 < n) };
    let mut out = vec![0u8; w * h];
    let mut col = vec![0u16; w];
    for (y, o) in out.chunks_exact_mut(w).enumerate() {
        let (lo, hi) = (y.saturating_sub(1), (y + 1).min(h - 1));
        col.copy_from_slice(&rows[lo * w..(lo + 1) * w]);
        for yy in lo + 1..=hi {
            for (c, &r) in col.iter_mut().zip(&rows[yy * w..(yy + 1) * w]) {
                *c += r;
            }
        }
        let ny = (hi - lo + 1) as u32;
        for x in [0, w - 1] {
            o[x] = (col[x] as u32 / (ny * count(x, w))) as u8;
        }
        if w > 2 {
            let (inner, sums) = (&mut o[1..w - 1], &col[1..w - 1]);
            let divide = |d: u16, inner: &mut [u8]| {
                for (o, &s) in inner.iter_mut().zip(sums) {
                    *o = (s / d) as u8;
                }
            };
            match ny {
                3 => divide(9, inner),
                2 => divide(6, inner),
                _ => divide(3, inner),
            }
        }
    }
    out
}

/// 3×3 binomial blur (`[1 2 1] ⊗ [1 2 1] / 16`, border pixels repeated), separably. Gentler on
/// thin lines than [`box3`]: a 1 px stroke keeps half its strength instead of a third.
pub fn blur121(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let mut rows = vec![0u16; w * h];
    for y in 0..h {
        let r = &src[y * w..(y + 1) * w];
        for x in 0..w {
            let (a, b) = (r[x.saturating_sub(1)], r[(x + 1).min(w - 1)]);
            rows[y * w + x] = a as u16 + 2 * r[x] as u16 + b as u16;
        }
    }
    let mut out = vec![0u8; w * h];
    for y in 0..h {
        let (ya, yb) = (y.saturating_sub(1), (y + 1).min(h - 1));
        for x in 0..w {
            let s = rows[ya * w + x] as u32 + 2 * rows[y * w + x] as u32 + rows[yb * w + x] as u32;
            out[y * w + x] = ((s + 8) / 16) as u8;
        }
    }
    out
}

fn morph3(src: &[u8], w: usize, h: usize, dilate: bool) -> Vec<u8> {
    if dilate {
        morph3_by(src, w, h, u8::max)
    } else {
        morph3_by(src, w, h, u8::min)
    }
}

/// The separable 3×3 pick of [`morph3`]: each row, then each column, with the window clipped
/// at the borders (see [`morph3_in_place`]).
fn morph3_by(src: &[u8], w: usize, h: usize, op: impl Fn(u8, u8) -> u8 + Copy) -> Vec<u8> {
    let mut out = src[..w * h].to_vec();
    let mut scratch = vec![0u8; w * h];
    morph3_in_place(&mut out, &mut scratch, w, h, op);
    out
}

/// [`morph3_by`] over `buf` itself, with `scratch` (as large) for the row pass: each row into
/// `scratch`, then each column of it back into `buf`. Written over whole rows (shifted slices,
/// no per-pixel tests) so that the compiler vectorises it. The sheet's binarisation closes its
/// ink this way in the buffers it already has: on this machine a fresh picture-sized buffer
/// costs about as much in page faults as a pass over it.
fn morph3_in_place(
    buf: &mut [u8],
    scratch: &mut [u8],
    w: usize,
    h: usize,
    op: impl Fn(u8, u8) -> u8 + Copy,
) {
    if w == 0 || h == 0 {
        return;
    }
    for (row, t) in buf.chunks_exact(w).zip(scratch.chunks_exact_mut(w)).take(h) {
        t.copy_from_slice(row);
        if w > 1 {
            for ((o, &l), &r) in t[1..w - 1].iter_mut().zip(&row[..w - 2]).zip(&row[2..]) {
                *o = op(op(*o, l), r);
            }
            t[0] = op(row[0], row[1]);
            t[w - 1] = op(row[w - 1], row[w - 2]);
        }
    }
    for y in 0..h {
        let o = &mut buf[y * w..(y + 1) * w];
        o.copy_from_slice(&scratch[y * w..(y + 1) * w]);
        if y > 0 {
            for (v, &a) in o.iter_mut().zip(&scratch[(y - 1) * w..y * w]) {
                *v = op(*v, a);
            }
        }
        if y + 1 < h {
            for (v, &b) in o.iter_mut().zip(&scratch[(y + 1) * w..(y + 2) * w]) {
                *v = op(*v, b);
            }
        }
    }
}

/// 3×3 closing (dilation, then erosion) of `buf` in place, `scratch` as large: the same as
/// `erode3(&dilate3(buf))`.
pub fn close3_in_place(buf: &mut [u8], scratch: &mut [u8], w: usize, h: usize) {
    morph3_in_place(buf, scratch, w, h, u8::max);
    morph3_in_place(buf, scratch, w, h, u8::min);
}

/// 3×3 binary dilation (the pipeline closes with [`close3_in_place`]; this is its test's
/// reference).
#[cfg(test)]
pub fn dilate3(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    morph3(src, w, h, true)
}

/// 3×3 binary erosion (outside the image counts as neither: edges use the clamped window).
pub fn erode3(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    morph3(src, w, h, false)
}

#[cfg(test)]
mod window_tests {
    /// Naive reference for window filters: `pick` over the `(2r + 1)²` window of each pixel,
    /// clipped to the picture.
    pub fn naive_window(
        src: &[u8],
        w: usize,
        h: usize,
        r: usize,
        pick: impl Fn(&mut Vec<u8>) -> u8,
    ) -> Vec<u8> {
        let mut out = vec![0; w * h];
        let mut v = Vec::new();
        for y in 0..h {
            for x in 0..w {
                v.clear();
                for yy in y.saturating_sub(r)..=(y + r).min(h - 1) {
                    v.extend_from_slice(
                        &src[yy * w + x.saturating_sub(r)..=yy * w + (x + r).min(w - 1)],
                    );
                }
                out[y * w + x] = pick(&mut v);
            }
        }
        out
    }
}

#[cfg(test)]
mod threshold_tests {
    /// `binarise_tiled` tests `v ≥ round(t)` as `t < v + ½`: the same for every byte `v` and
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
}

#[cfg(test)]
mod morph_tests {
    use super::{dilate3, erode3};
    use proptest::prelude::*;

    /// Naive reference: the pick over the 3×3 window clipped to the picture.
    fn naive(src: &[u8], w: usize, h: usize, dilate: bool) -> Vec<u8> {
        super::window_tests::naive_window(src, w, h, 1, |v| {
            if dilate {
                *v.iter().max().unwrap()
            } else {
                *v.iter().min().unwrap()
            }
        })
    }

    proptest! {
        #[test]
        fn dilation_and_erosion_match_the_window(
            w in 1usize..14, h in 1usize..14,
            src in proptest::collection::vec(any::<u8>(), 14 * 14)
        ) {
            let src = &src[..w * h];
            prop_assert_eq!(dilate3(src, w, h), naive(src, w, h, true));
            prop_assert_eq!(erode3(src, w, h), naive(src, w, h, false));
            let mut closed = src.to_vec();
            super::close3_in_place(&mut closed, &mut vec![7u8; w * h], w, h);
            prop_assert_eq!(closed, naive(&naive(src, w, h, true), w, h, false));
        }
    }
}

#[cfg(test)]
mod probe {
    #[test]
    #[ignore]
    fn probe_strength() {
        for seed in 0..20u64 {
            let (img, gt) = hpl_synth::render_page(seed, Some(hpl_core::LayoutMode::Sheet));
            let s = super::strength_map(&img, super::Params::PHOTO);
            let w = img.width() as usize;
            let mut hist = [0u32; 256];
            for &v in &s {
                hist[v as usize] += 1;
            }
            let (lo, hi) = super::thresholds(&hist, s.len() as u64, super::FLOORS);
            let mut per = Vec::new();
            for t in &gt.symbols {
                let b = t.bbox;
                let mut v: Vec<u8> = Vec::new();
                for y in b.y0..b.y1 {
                    for x in b.x0..b.x1 {
                        v.push(s[y as usize * w + x as usize]);
                    }
                }
                v.sort_unstable();
                let n = v.len();
                per.push((v[n * 97 / 100], v[n - 1]));
            }
            println!("seed {seed}: thr {lo}/{hi} glyph p97/max {:?}", per);
        }
    }
}

#[cfg(test)]
mod hysteresis_tests {
    use super::hysteresis;
    use proptest::prelude::*;

    /// Reference: a flood fill from every seed through growing pixels, 8-connected.
    fn flood(s: &[u8], w: usize, h: usize, low: u8, high: u8) -> Vec<u8> {
        let mut out = vec![0u8; w * h];
        let mut stack = Vec::new();
        for i in 0..w * h {
            if out[i] != 0 || s[i] < high {
                continue;
            }
            out[i] = 1;
            stack.push(i);
            while let Some(p) = stack.pop() {
                let (x, y) = ((p % w) as i64, (p / w) as i64);
                for (dx, dy) in (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))) {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let k = ny as usize * w + nx as usize;
                    if out[k] == 0 && s[k] >= low {
                        out[k] = 1;
                        stack.push(k);
                    }
                }
            }
        }
        out
    }

    proptest! {
        #[test]
        fn runs_give_what_a_flood_from_the_seeds_gives(
            w in 1usize..40, h in 1usize..30, low in 0u8..4, high in 0u8..6,
            s in proptest::collection::vec(0u8..6, 40 * 30)
        ) {
            // Values 0–5 against low 0–3 and high 0–5: dense, tangled pieces, seeds that do not
            // grow (high < low) included.
            let s = &s[..w * h];
            prop_assert_eq!(hysteresis(s, w, h, low, high), flood(s, w, h, low, high));
        }
    }
}

#[cfg(test)]
mod median_tests {
    use super::median_filter;
    use crate::blocks::{Grid, block_maxima, block_maxima_and_quartiles};
    use proptest::prelude::*;

    /// Naive reference: the full window, sorted.
    fn naive(src: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
        super::window_tests::naive_window(src, w, h, r, |v| {
            v.sort_unstable();
            v[v.len() / 2]
        })
    }

    /// Reference for any radius: each window's samples (every other row and column from its
    /// clipped corner when `r > 3`) gathered and sorted.
    fn sampled(src: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
        let step = if r > 3 { 2 } else { 1 };
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut v = Vec::new();
                let (y0, y1) = (y.saturating_sub(r), (y + r).min(h - 1));
                let (x0, x1) = (x.saturating_sub(r), (x + r).min(w - 1));
                for yy in (y0..=y1).step_by(step) {
                    for xx in (x0..=x1).step_by(step) {
                        v.push(src[yy * w + xx]);
                    }
                }
                v.sort_unstable();
                out.push(v[v.len() / 2]);
            }
        }
        out
    }

    /// Naive reference for the block quartiles: each block's pixels gathered and sorted.
    fn naive_quartiles(data: &[u8], w: usize, h: usize, block: usize) -> [Vec<u8>; 3] {
        let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
        let mut out: [Vec<u8>; 3] = Default::default();
        for (c, o) in out.iter_mut().enumerate() {
            for by in 0..bh {
                for bx in 0..bw {
                    let mut v = Vec::new();
                    for y in by * block..((by + 1) * block).min(h) {
                        for x in bx * block..((bx + 1) * block).min(w) {
                            v.push(data[(y * w + x) * 3 + c]);
                        }
                    }
                    v.sort_unstable();
                    o.push(v[v.len() * 3 / 4]);
                }
            }
        }
        out
    }

    /// Every `f32` from ¼ to 255, and every 64th below, converts as `as u8` converts it.
    #[test]
    fn truncation_to_u8_is_as_u8() {
        let check = |x: f32| assert_eq!(super::truncate_to_u8(x), x as u8, "{x}");
        for bits in (0..0.25f32.to_bits()).step_by(64) {
            check(f32::from_bits(bits));
        }
        for bits in 0.25f32.to_bits()..=255f32.to_bits() {
            check(f32::from_bits(bits));
        }
    }

    proptest! {
        #[test]
        /// The quartiles against sorting and the maxima against their definition and
        /// [`block_maxima`], for blocks up to 16 px (256 values, where a byte count would wrap).
        fn block_maxima_and_quartiles_match_sorting_and_maxima_alone(
            w in 1usize..40, h in 1usize..40, block in 1usize..=16,
            data in proptest::collection::vec(any::<u8>(), 40 * 40 * 3)
        ) {
            let data = &data[..w * h * 3];
            let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
            let grid = Grid { w, h, long: w.max(h), block, bw, bh };
            let (maxima, quartiles) = block_maxima_and_quartiles(data, &grid);
            prop_assert_eq!(quartiles, naive_quartiles(data, w, h, block));
            let naive_maxima: [Vec<u8>; 3] = std::array::from_fn(|c| {
                (0..bw * bh)
                    .map(|i| {
                        let (bx, by) = (i % bw, i / bw);
                        (by * block..((by + 1) * block).min(h))
                            .flat_map(|y| (bx * block..((bx + 1) * block).min(w)).map(move |x| (y, x)))
                            .map(|(y, x)| data[(y * w + x) * 3 + c])
                            .max()
                            .unwrap_or(0)
                    })
                    .collect()
            });
            prop_assert_eq!(&maxima, &naive_maxima);
            prop_assert_eq!(maxima, block_maxima(data, &grid));
        }

        #[test]
        fn sampled_windows_match_their_definition(
            w in 1usize..40, h in 1usize..30, r in 1usize..=9,
            src in proptest::collection::vec(any::<u8>(), 40 * 30)
        ) {
            let src = &src[..w * h];
            prop_assert_eq!(median_filter(src, w, h, r), sampled(src, w, h, r));
        }

        #[test]
        fn wide_windows_match_their_definition(
            w in 1usize..130, h in 1usize..6, r in 10usize..=50,
            src in proptest::collection::vec(any::<u8>(), 130 * 6)
        ) {
            // The sheet's radius: most or all of a row's windows are clipped.
            let src = &src[..w * h];
            prop_assert_eq!(median_filter(src, w, h, r), sampled(src, w, h, r));
        }

        #[test]
        fn tall_and_smooth_windows_match_their_definition(
            w in 1usize..50, h in 1usize..130, r in 4usize..=50, levels in 1u8..=255,
            src in proptest::collection::vec(any::<u8>(), 50 * 130)
        ) {
            // Tall grids too, and values of a few levels (paper, where the median stays in one
            // coarse bin of the histogram) as well as of all 256.
            let src: Vec<u8> = src[..w * h].iter().map(|&v| (v % levels).wrapping_add(100)).collect();
            prop_assert_eq!(median_filter(&src, w, h, r), sampled(&src, w, h, r));
        }

        #[test]
        fn small_windows_match_the_naive_median(
            w in 1usize..12, h in 1usize..12, r in 1usize..=3,
            src in proptest::collection::vec(any::<u8>(), 144)
        ) {
            let src = &src[..w * h];
            prop_assert_eq!(median_filter(src, w, h, r), naive(src, w, h, r));
        }
    }

    #[test]
    fn ink_narrower_than_the_window_leaves_the_paper_level() {
        // Paper at 200 with a dark 5-block-wide stroke: the background stays at paper level
        // everywhere (a closing would too; a median also ignores bright halos, below).
        let (w, h) = (40, 30);
        let mut src = vec![200u8; w * h];
        for y in 0..h {
            for x in 18..23 {
                src[y * w + x] = 40;
            }
            src[y * w + 17] = 250; // bright JPEG halo along the stroke
            src[y * w + 23] = 250;
        }
        let bg = median_filter(&src, w, h, 7);
        assert!(bg.iter().all(|&v| v == 200), "{bg:?}");
    }
}

/// Grey levels of tolerance added, over the photo's typical closing − quartile offset, before
/// the quartile estimate undercuts the closing (taking the bare quartile made faint pencil fall
/// under the absolute contrast floors).
const QUARTILE_SLACK: u8 = 6;

#[cfg(test)]
mod local_threshold_tests {
    use super::{HALO_SHARE, THRESHOLD_TILES, binarise_tiled, trim_halos};

    /// A bold stroke with a halo of ringing around it, and a faint stroke far away.
    fn strokes() -> (Vec<u8>, usize, usize) {
        let (w, h) = (60, 20);
        let mut s = vec![0u8; w * h];
        for y in 5..15 {
            for x in 10..14 {
                s[y * w + x] = 200; // bold felt-tip
            }
            s[y * w + 8] = 25; // halo pixels, weak next to the stroke
            s[y * w + 9] = 35;
            s[y * w + 14] = 35;
            for x in 44..46 {
                s[y * w + x] = 45; // faint pencil, on its own
            }
        }
        (s, w, h)
    }

    #[test]
    fn blur121_matches_its_weights_and_keeps_half_a_thin_line() {
        let (w, h) = (31, 17);
        let src: Vec<u8> = (0..w * h).map(|i| ((i * 7919) % 251) as u8).collect();
        let out = super::blur121(&src, w, h);
        let at = |x: i64, y: i64| {
            let (x, y) = (x.clamp(0, w as i64 - 1), y.clamp(0, h as i64 - 1));
            src[y as usize * w + x as usize] as u32
        };
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let mut s = 0u32;
                for (dy, wy) in [(-1, 1u32), (0, 2), (1, 1)] {
                    for (dx, wx) in [(-1, 1u32), (0, 2), (1, 1)] {
                        s += wy * wx * at(x + dx, y + dy);
                    }
                }
                assert_eq!(out[y as usize * w + x as usize] as u32, (s + 8) / 16);
            }
        }
        // A 1 px vertical line of strength 80 keeps 40.
        let mut line = vec![0u8; w * h];
        for y in 0..h {
            line[y * w + 10] = 80;
        }
        assert_eq!(super::blur121(&line, w, h)[5 * w + 10], 40);
    }

    #[test]
    fn box3_is_the_mean_of_each_pixels_neighbours_in_the_picture() {
        for (w, h) in [(37, 23), (1, 1), (1, 5), (5, 1), (2, 2), (2, 7), (3, 3)] {
            box3_matches_its_definition(w, h);
        }
    }

    fn box3_matches_its_definition(w: usize, h: usize) {
        let src: Vec<u8> = (0..w * h).map(|i| 255 - ((i * 7919) % 251) as u8).collect();
        let out = super::box3(&src, w, h);
        for y in 0..h {
            for x in 0..w {
                let (mut s, mut n) = (0u32, 0u32);
                for yy in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                    for xx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                        s += src[yy * w + xx] as u32;
                        n += 1;
                    }
                }
                assert_eq!(out[y * w + x] as u32, s / n, "at ({x}, {y})");
            }
        }
    }

    #[test]
    fn halos_are_cut_relative_to_their_own_mark() {
        let (s, w, h) = strokes();
        let mut ink: Vec<u8> = s.iter().map(|&v| u8::from(v >= 16)).collect();
        trim_halos(&mut ink, &s, w, h, HALO_SHARE, 255);
        for y in 5..15 {
            assert_eq!(ink[y * w + 8], 0, "halo next to the bold stroke is cut");
            assert_eq!(ink[y * w + 9], 0);
            assert_eq!(ink[y * w + 11], 1, "the bold stroke stays");
            assert_eq!(
                ink[y * w + 44],
                1,
                "the faint stroke, judged on its own, stays"
            );
        }
    }

    #[test]
    fn the_cut_never_exceeds_the_seed_threshold() {
        let (s, w, h) = strokes();
        let mut ink: Vec<u8> = s.iter().map(|&v| u8::from(v >= 16)).collect();
        // With a cap of 30, pixels of 35 next to the stroke are kept.
        trim_halos(&mut ink, &s, w, h, HALO_SHARE, 30);
        assert_eq!(ink[7 * w + 9], 1);
        assert_eq!(ink[7 * w + 8], 0);
    }

    #[test]
    fn a_noisy_corner_gets_its_own_higher_thresholds() {
        // Clean paper with one stroke, and one noisy corner tile (grain or a shadow's edge)
        // whose noise reaches the global seed threshold.
        let (w, h) = (160, 160);
        let mut s = vec![0u8; w * h];
        let mut state = 12345u32;
        for y in 0..h {
            for x in 0..w {
                let v = if x >= 120 && y < 40 {
                    state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                    ((state >> 16) % 50) as u8
                } else {
                    ((x * 7 + y * 3) % 3) as u8
                };
                s[y * w + x] = v;
            }
            if (60..140).contains(&y) {
                s[y * w + 40] = 120;
                s[y * w + 41] = 120;
            }
        }
        let (bw, bh) = (w.div_ceil(8), h.div_ceil(8));
        let mask = vec![1u8; bw * bh];
        let noise_in = |ink: &[u8]| -> usize {
            (0..40)
                .flat_map(|y| (124..w).map(move |x| (y, x)))
                .map(|(y, x)| ink[y * w + x] as usize)
                .sum()
        };
        let hist = super::masked_hist(&s, w, h, &mask, 8, bw);
        let global = super::binarise(&s, w, h, &hist);
        assert!(
            noise_in(&global) > 0,
            "global thresholds binarise the noise"
        );
        let total = hist.iter().map(|&c| c as u64).sum::<u64>();
        let global_t = super::thresholds(&hist, total, super::FLOORS);
        let ink = binarise_tiled(&s, w, h, &mask, 8, bw, THRESHOLD_TILES, global_t);
        assert_eq!(noise_in(&ink), 0, "the noisy tile gets its own thresholds");
        let stroke: usize = (60..140).map(|y| ink[y * w + 40] as usize).sum();
        assert_eq!(stroke, 80, "the stroke on clean paper is kept");
    }
}

#[cfg(test)]
mod strength_tests {
    use super::*;
    use proptest::prelude::*;

    /// Steps 1–2 as they were written before `strength_maps`: pixel by pixel, one map at a time.
    fn reference(rgb: &image::RgbImage, params: Params) -> Strength {
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        let long = w.max(h).max(1);
        let block = (long / 200).clamp(1, 16);
        let bw = w.div_ceil(block);
        let bh = h.div_ceil(block);
        let data = rgb.as_raw();

        // 1. Block maxima per channel.
        let mut bmax = [vec![0u8; bw * bh], vec![0u8; bw * bh], vec![0u8; bw * bh]];
        for y in 0..h {
            let by = y / block;
            let row = &data[y * w * 3..(y + 1) * w * 3];
            for (bx, run) in row.chunks(block * 3).enumerate() {
                let bi = by * bw + bx;
                let mut m = [bmax[0][bi], bmax[1][bi], bmax[2][bi]];
                for p in run.chunks_exact(3) {
                    for c in 0..3 {
                        m[c] = m[c].max(p[c]);
                    }
                }
                for c in 0..3 {
                    bmax[c][bi] = m[c];
                }
            }
        }
        let block_luma: Vec<u8> = (0..bw * bh)
            .map(|i| ((bmax[0][i] as u32 + 2 * bmax[1][i] as u32 + bmax[2][i] as u32) / 4) as u8)
            .collect();
        let radius = ((long as f64 * params.window_frac) / (2.0 * block as f64)).ceil() as usize;
        let quartiles = match params.background {
            Background::Median => {
                let grid = Grid {
                    w,
                    h,
                    long,
                    block,
                    bw,
                    bh,
                };
                block_maxima_and_quartiles(data, &grid).1
            }
            Background::Closing => Default::default(),
        };
        // The three channels' paper estimates are independent: one per thread.
        let bg: Vec<Vec<f32>> = (0..3)
            .into_par_iter()
            .map(|c| {
                let f = match params.background {
                    // Grey closing (max then min): removes ink narrower than the window but keeps
                    // the steps of broad shadows, which a plain max filter would smear into the
                    // shade.
                    Background::Closing => {
                        let f = max_filter(&bmax[c], bw, bh, radius.max(1));
                        min_filter(&f, bw, bh, radius.max(1))
                    }
                    // Each block's upper quartile, then the median over the window.
                    Background::Median => {
                        let med = median_filter(&quartiles[c], bw, bh, radius.max(1));
                        let f = max_filter(&bmax[c], bw, bh, radius.max(1));
                        let closing = min_filter(&f, bw, bh, radius.max(1));
                        // The closing sits a few levels above the quartile on clean paper (it follows
                        // the brightest grain); that typical offset, measured on this photo, is added
                        // back so that only the halos' local excess is cut.
                        let diff: Vec<u8> = closing
                            .iter()
                            .zip(&med)
                            .map(|(&k, &m)| k.saturating_sub(m))
                            .collect();
                        let offset = kth_smallest(&diff, diff.len() / 2);
                        let slack = offset.saturating_add(QUARTILE_SLACK);
                        med.iter()
                            .zip(&closing)
                            .map(|(&m, &k)| m.saturating_add(slack).min(k))
                            .collect()
                    }
                };
                let f = box3(&box3(&f, bw, bh), bw, bh);
                f.into_iter().map(|v| v.max(1) as f32).collect()
            })
            .collect();

        // 2. Ink strength with bilinear interpolation of the background grid (block centres).
        let xs: Vec<(usize, usize, f32)> = (0..w).map(|x| interp_index(x, block, bw)).collect();
        // Each column's block, looked up rather than divided per pixel.
        let xs_block: Vec<u32> = (0..w).map(|x| (x / block) as u32).collect();
        let mut strength = vec![0u8; w * h];
        let mut block_ink = vec![0u16; bw * bh];
        // Rows of blocks are independent (each has its own row of block counts and a histogram that
        // is added up after), so they are shared out between threads.
        let band_hists: Vec<[u32; 256]> = strength
            .par_chunks_mut((block * w).max(1))
            .zip(block_ink.par_chunks_mut(bw.max(1)))
            .enumerate()
            .map(|(by, (band, band_ink))| {
                let mut hist = [0u32; 256];
                // The grid is interpolated between block rows once per pixel row (`col`), then
                // along it.
                let mut col = [vec![0f32; bw], vec![0f32; bw], vec![0f32; bw]];
                for (dy, out) in band.chunks_exact_mut(w).enumerate() {
                    let y = by * block + dy;
                    let (y0, y1, fy) = interp_index(y, block, bh);
                    for (c, col) in col.iter_mut().enumerate() {
                        let (top, bot) = (
                            &bg[c][y0 * bw..(y0 + 1) * bw],
                            &bg[c][y1 * bw..(y1 + 1) * bw],
                        );
                        for ((v, &t), &b) in col.iter_mut().zip(top).zip(bot) {
                            *v = t + (b - t) * fy;
                        }
                    }
                    let row = &data[y * w * 3..(y + 1) * w * 3];
                    for (x, p) in row.chunks_exact(3).enumerate() {
                        let (x0, x1, fx) = xs[x];
                        let mut s = 0f32;
                        for c in 0..3 {
                            let g = &col[c];
                            let b = g[x0] + (g[x1] - g[x0]) * fx;
                            let d = (b - p[c] as f32) / b;
                            if d > s {
                                s = d;
                            }
                        }
                        let v = (s * 255.0).clamp(0.0, 255.0) as u8;
                        out[x] = v;
                        hist[v as usize] += 1;
                        if v >= INK_EVIDENCE {
                            let bi = xs_block[x] as usize;
                            band_ink[bi] = band_ink[bi].saturating_add(1);
                        }
                    }
                }
                hist
            })
            .collect();
        let mut hist = [0u32; 256];
        for band in &band_hists {
            for (t, &c) in hist.iter_mut().zip(band) {
                *t += c;
            }
        }

        Strength {
            strength,
            hist,
            block,
            bw,
            bh,
            block_luma,
            block_ink,
            block_rgb: bmax,
        }
    }

    /// A picture of paper, light falling off across it, strokes of several colours and noise:
    /// every pixel from a seeded hash, so a case is reproducible from its numbers.
    fn page(w: u32, h: u32, seed: u64) -> image::RgbImage {
        let hash = |x: u32, y: u32, c: u32| {
            let mut v = seed ^ (x as u64) << 32 ^ (y as u64) << 8 ^ c as u64;
            v = v.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            v ^= v >> 29;
            v = v.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            (v >> 56) as u8
        };
        image::RgbImage::from_fn(w, h, |x, y| {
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

    fn same(a: &Strength, b: &Strength) {
        assert_eq!(a.strength, b.strength);
        assert_eq!(a.hist, b.hist);
        assert_eq!((a.block, a.bw, a.bh), (b.block, b.bw, b.bh));
        assert_eq!(a.block_luma, b.block_luma);
        assert_eq!(a.block_ink, b.block_ink);
        assert_eq!(a.block_rgb, b.block_rgb);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn the_row_wise_maps_are_the_pixel_by_pixel_ones(
            w in 1u32..700, h in 1u32..90, seed in 0u64..1000, which in 0usize..3
        ) {
            let rgb = page(w, h, seed);
            let params = [Params::PHOTO, Params::SHEET, Params::CROP][which];
            same(&strength(&rgb, params), &reference(&rgb, params));
        }

        #[test]
        fn the_photo_and_sheet_maps_together_are_the_two_alone(
            w in 1u32..700, h in 1u32..90, seed in 0u64..1000
        ) {
            let rgb = page(w, h, seed);
            let (photo, sheet) = photo_and_sheet_strength(&rgb);
            same(&photo, &reference(&rgb, Params::PHOTO));
            prop_assert_eq!(sheet, reference(&rgb, Params::SHEET).strength);
        }
    }

    /// Pages at both working sizes (blocks of 8 and 5 px, windows of many blocks), both ways.
    #[test]
    fn a_working_size_page_is_the_same_both_ways() {
        for (w, h) in [(1600, 1200), (1008, 756)] {
            let rgb = page(w, h, 7);
            let (photo, sheet) = photo_and_sheet_strength(&rgb);
            same(&photo, &reference(&rgb, Params::PHOTO));
            assert_eq!(sheet, reference(&rgb, Params::SHEET).strength);
            assert!(photo.hist[0] < w * h, "the page has ink");
        }
    }
}
