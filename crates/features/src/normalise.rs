//! Normalisation shared by every feature group: scale, stroke thickness and work bounds.
//!
//! Every glyph goes through the same pipeline before any feature is measured:
//!
//! 1. **Binarise and crop**: ink is `pixel > 127`; the mask is cropped to the bounding box of all
//!    ink (all strokes together: a head that does not touch its shaft is part of the glyph).
//! 2. **Bound the work**: a crop whose long side exceeds `MAX_WORK_SIDE` is first max-pooled
//!    ("any ink in the block") by an integer factor, so a 3000×3000 mask costs one pass over its
//!    pixels and nothing more. Max-pooling, unlike averaging, never breaks a thin ballpoint line.
//! 3. **Scale**: the glyph is resampled into a `CANVAS`×`CANVAS` box, its long side spanning
//!    `CANVAS − 2·PAD` pixels, aspect ratio preserved and centred. Axes that shrink use "any ink in
//!    the source cell" (connectivity survives); axes that grow use the source pixel under the
//!    target pixel's centre (no growth). 64 px is enough to resolve an arrow head and keeps the
//!    whole pipeline well under a millisecond.
//! 4. **Stroke thickness**: the canvas is thinned to a one-pixel skeleton (Zhang–Suen) and
//!    redrawn with a fixed pen (a 3×3 square, i.e. 3 px strokes, `PEN_RADIUS`). A felt-tip and a
//!    ballpoint arrow of the same shape thus give nearly the same redrawn glyph; all features are
//!    measured on the redrawn glyph. (Zhang–Suen erases 2×2 blocks completely; when thinning
//!    leaves nothing the un-thinned canvas is used.)
//! 5. **Join strokes for the contour**: the contour-based features (Fourier descriptors, convexity,
//!    circularity) need one closed outline. Components of the redrawn glyph are joined by
//!    3 px bridges along a minimum spanning tree of nearest boundary pixels (the 16 largest
//!    components take part; smaller specks still count for every pixel-based feature), and the
//!    outer contour of the joined glyph is traced with `imageproc::contours::find_contours`.

use imageproc::contours::{BorderType, find_contours};
use imageproc::point::Point;

/// Side of the square canvas every glyph is resampled into.
pub(crate) const CANVAS: usize = 64;
/// Empty margin around the glyph inside the canvas (room for the pen and bridges).
pub(crate) const PAD: usize = 4;
/// Crops whose long side exceeds this are max-pooled first.
pub(crate) const MAX_WORK_SIDE: usize = 512;
/// Pen radius (Chebyshev) used to redraw the skeleton.
pub(crate) const PEN_RADIUS: usize = 1;
/// At most this many components are bridged into one outline.
const MAX_BRIDGED: usize = 16;

/// A small binary image, row-major.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Bitmap {
    pub w: usize,
    pub h: usize,
    pub data: Vec<bool>,
}

impl Bitmap {
    pub fn new(w: usize, h: usize) -> Bitmap {
        Bitmap {
            w,
            h,
            data: vec![false; w * h],
        }
    }

    /// Ink at `(x, y)`; outside is background.
    pub fn get(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.w
            && (y as usize) < self.h
            && self.data[y as usize * self.w + x as usize]
    }

    /// Ink at the 8 neighbours of `(x, y)`, clockwise from north (Zhang–Suen's P2..P9).
    pub fn neighbours(&self, x: i64, y: i64) -> [bool; 8] {
        const N: [(i64, i64); 8] = [
            (0, -1),
            (1, -1),
            (1, 0),
            (1, 1),
            (0, 1),
            (-1, 1),
            (-1, 0),
            (-1, -1),
        ];
        std::array::from_fn(|k| self.get(x + N[k].0, y + N[k].1))
    }

    pub fn set(&mut self, x: usize, y: usize, v: bool) {
        if x < self.w && y < self.h {
            self.data[y * self.w + x] = v;
        }
    }

    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// Coordinates of all ink pixels.
    pub fn pixels(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for y in 0..self.h {
            for x in 0..self.w {
                if self.data[y * self.w + x] {
                    out.push((x, y));
                }
            }
        }
        out
    }

    /// Tight bounding box `(x0, y0, x1, y1)` (exclusive ends) of the ink, if any.
    pub fn bbox(&self) -> Option<(usize, usize, usize, usize)> {
        let mut b: Option<(usize, usize, usize, usize)> = None;
        for y in 0..self.h {
            for x in 0..self.w {
                if self.data[y * self.w + x] {
                    b = Some(match b {
                        None => (x, y, x + 1, y + 1),
                        Some((x0, y0, x1, y1)) => {
                            (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1))
                        }
                    });
                }
            }
        }
        b
    }

    /// Chebyshev dilation by `r` pixels.
    pub fn dilate(&self, r: usize) -> Bitmap {
        let mut out = Bitmap::new(self.w, self.h);
        let r = r as i64;
        for (x, y) in self.pixels() {
            for dy in -r..=r {
                for dx in -r..=r {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx >= 0 && ny >= 0 {
                        out.set(nx as usize, ny as usize, true);
                    }
                }
            }
        }
        out
    }

    pub fn to_gray(&self) -> image::GrayImage {
        image::GrayImage::from_fn(self.w as u32, self.h as u32, |x, y| {
            image::Luma([if self.data[y as usize * self.w + x as usize] {
                255
            } else {
                0
            }])
        })
    }

    /// 8-connected components, largest first, each as its pixel list.
    pub fn components(&self) -> Vec<Vec<(usize, usize)>> {
        let mut seen = vec![false; self.data.len()];
        let mut comps = Vec::new();
        for start in 0..self.data.len() {
            if !self.data[start] || seen[start] {
                continue;
            }
            seen[start] = true;
            let mut stack = vec![start];
            let mut comp = Vec::new();
            while let Some(i) = stack.pop() {
                let (x, y) = ((i % self.w) as i64, (i / self.w) as i64);
                comp.push((x as usize, y as usize));
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if self.get(nx, ny) {
                            let j = ny as usize * self.w + nx as usize;
                            if !seen[j] {
                                seen[j] = true;
                                stack.push(j);
                            }
                        }
                    }
                }
            }
            comps.push(comp);
        }
        comps.sort_by_key(|c| std::cmp::Reverse(c.len()));
        comps
    }
}

/// A glyph after normalisation.
#[derive(Debug, Clone)]
pub(crate) struct Canonical {
    /// The glyph resampled into the canvas, before thinning.
    pub raw: Bitmap,
    /// One-pixel skeleton of `raw` (or `raw` itself when thinning erased everything).
    pub skeleton: Bitmap,
    /// The skeleton redrawn with the fixed pen: what features are measured on.
    pub redrawn: Bitmap,
    /// Width of the ink bounding box in the input mask.
    pub crop_w: usize,
    /// Height of the ink bounding box in the input mask.
    pub crop_h: usize,
}

/// Runs steps 1–4 of the module docs; `None` when the mask has no ink.
pub(crate) fn canonical(mask: &image::GrayImage) -> Option<Canonical> {
    let (w, h) = (mask.width() as usize, mask.height() as usize);
    let raw_px = mask.as_raw();
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0usize, 0usize);
    for y in 0..h {
        let row = &raw_px[y * w..(y + 1) * w];
        if let (Some(a), Some(b)) = (
            row.iter().position(|&v| v > 127),
            row.iter().rposition(|&v| v > 127),
        ) {
            x0 = x0.min(a);
            x1 = x1.max(b + 1);
            y0 = y0.min(y);
            y1 = y1.max(y + 1);
        }
    }
    if x0 == usize::MAX {
        return None;
    }
    let (cw, ch) = (x1 - x0, y1 - y0);
    // Step 2: max-pool big crops.
    let f = cw.max(ch).div_ceil(MAX_WORK_SIDE).max(1);
    let (pw, ph) = (cw.div_ceil(f), ch.div_ceil(f));
    let mut pooled = Bitmap::new(pw, ph);
    for y in y0..y1 {
        let row = &raw_px[y * w..(y + 1) * w];
        for (x, &v) in row.iter().enumerate().take(x1).skip(x0) {
            if v > 127 {
                pooled.set((x - x0) / f, (y - y0) / f, true);
            }
        }
    }
    let raw = resample(&pooled, cw, ch);
    let mut skeleton = thin(&raw);
    if skeleton.count() == 0 {
        skeleton = raw.clone();
    }
    let redrawn = skeleton.dilate(PEN_RADIUS);
    Some(Canonical {
        raw,
        skeleton,
        redrawn,
        crop_w: cw,
        crop_h: ch,
    })
}

/// Step 3: resample `src` (whose original extent was `ow × oh`) into the canvas.
fn resample(src: &Bitmap, ow: usize, oh: usize) -> Bitmap {
    let span = (CANVAS - 2 * PAD) as f64;
    let s = span / ow.max(oh) as f64;
    let tw = ((ow as f64 * s).round() as usize).clamp(1, CANVAS - 2 * PAD);
    let th = ((oh as f64 * s).round() as usize).clamp(1, CANVAS - 2 * PAD);
    let (ox, oy) = ((CANVAS - tw) / 2, (CANVAS - th) / 2);
    // Summed-area table of the source.
    let sw = src.w + 1;
    let mut sat = vec![0u32; sw * (src.h + 1)];
    for y in 0..src.h {
        let mut row = 0u32;
        for x in 0..src.w {
            row += src.data[y * src.w + x] as u32;
            sat[(y + 1) * sw + x + 1] = sat[y * sw + x + 1] + row;
        }
    }
    let range = |i: usize, t: usize, n: usize| -> (usize, usize) {
        let scale = t as f64 / n as f64; // target px per source px
        if scale >= 1.0 {
            let c = (((i as f64 + 0.5) / scale) as usize).min(n - 1);
            (c, c + 1)
        } else {
            let a = ((i as f64 / scale).floor() as usize).min(n - 1);
            let b = (((i + 1) as f64 / scale).ceil() as usize).clamp(a + 1, n);
            (a, b)
        }
    };
    let mut out = Bitmap::new(CANVAS, CANVAS);
    for j in 0..th {
        let (ya, yb) = range(j, th, src.h);
        for i in 0..tw {
            let (xa, xb) = range(i, tw, src.w);
            let sum = sat[yb * sw + xb] + sat[ya * sw + xa] - sat[ya * sw + xb] - sat[yb * sw + xa];
            if sum > 0 {
                out.set(ox + i, oy + j, true);
            }
        }
    }
    out
}

/// The crossing number of a pixel whose [`Bitmap::neighbours`] are `p`: the background-to-ink
/// steps once round them.
pub(crate) fn crossing_number(p: &[bool; 8]) -> usize {
    (0..8).filter(|&k| !p[k] && p[(k + 1) % 8]).count()
}

/// Zhang–Suen thinning to an 8-connected one-pixel skeleton.
pub(crate) fn thin(src: &Bitmap) -> Bitmap {
    let mut img = src.clone();
    let (w, h) = (img.w as i64, img.h as i64);
    loop {
        let mut changed = false;
        for pass in 0..2 {
            let mut remove = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    if !img.get(x, y) {
                        continue;
                    }
                    let p = img.neighbours(x, y);
                    let b = p.iter().filter(|&&v| v).count();
                    if !(2..=6).contains(&b) || crossing_number(&p) != 1 {
                        continue;
                    }
                    let (p2, p4, p6, p8) = (p[0], p[2], p[4], p[6]);
                    let ok = if pass == 0 {
                        !(p4 && p6 && (p2 || p8))
                    } else {
                        !(p2 && p8 && (p4 || p6))
                    };
                    if ok {
                        remove.push((x as usize, y as usize));
                    }
                }
            }
            changed |= !remove.is_empty();
            for (x, y) in remove {
                img.set(x, y, false);
            }
        }
        if !changed {
            return img;
        }
    }
}

/// Step 5: joins the components of `glyph` with 3 px bridges into one outline.
pub(crate) fn join_components(glyph: &Bitmap) -> Bitmap {
    let comps = glyph.components();
    if comps.len() <= 1 {
        return glyph.clone();
    }
    let comps: Vec<_> = comps.into_iter().take(MAX_BRIDGED).collect();
    // Boundary pixels of each component (those with a 4-neighbour in the background).
    let boundary: Vec<Vec<(i64, i64)>> = comps
        .iter()
        .map(|c| {
            c.iter()
                .map(|&(x, y)| (x as i64, y as i64))
                .filter(|&(x, y)| {
                    !glyph.get(x - 1, y)
                        || !glyph.get(x + 1, y)
                        || !glyph.get(x, y - 1)
                        || !glyph.get(x, y + 1)
                })
                .collect()
        })
        .collect();
    let nearest = |a: &[(i64, i64)], b: &[(i64, i64)]| {
        let mut best = (i64::MAX, (0, 0), (0, 0));
        for &p in a {
            for &q in b {
                let d = (p.0 - q.0).pow(2) + (p.1 - q.1).pow(2);
                if d < best.0 {
                    best = (d, p, q);
                }
            }
        }
        best
    };
    // Prim's algorithm over components.
    let n = comps.len();
    let mut in_tree = vec![false; n];
    in_tree[0] = true;
    let mut best: Vec<_> = (0..n)
        .map(|j| nearest(&boundary[0], &boundary[j]))
        .collect();
    let mut out = glyph.clone();
    for _ in 1..n {
        let Some(j) = (0..n).filter(|&j| !in_tree[j]).min_by_key(|&j| best[j].0) else {
            break;
        };
        in_tree[j] = true;
        let (_, p, q) = best[j];
        draw_bridge(&mut out, p, q);
        for k in 0..n {
            if !in_tree[k] {
                let cand = nearest(&boundary[j], &boundary[k]);
                if cand.0 < best[k].0 {
                    best[k] = cand;
                }
            }
        }
    }
    out
}

/// Draws a line from `p` to `q` with the fixed pen.
fn draw_bridge(img: &mut Bitmap, p: (i64, i64), q: (i64, i64)) {
    let steps = (q.0 - p.0).abs().max((q.1 - p.1).abs()).max(1);
    let r = PEN_RADIUS as i64;
    for s in 0..=steps {
        let x = p.0 + ((q.0 - p.0) * s + steps / 2).div_euclid(steps);
        let y = p.1 + ((q.1 - p.1) * s + steps / 2).div_euclid(steps);
        for dy in -r..=r {
            for dx in -r..=r {
                if x + dx >= 0 && y + dy >= 0 {
                    img.set((x + dx) as usize, (y + dy) as usize, true);
                }
            }
        }
    }
}

/// The outer contour (pixel centres) of the largest outer border of `img`, traversed so that its
/// shoelace area in image coordinates is positive. Empty when `img` has no ink.
pub(crate) fn outer_contour(img: &Bitmap) -> Vec<(f64, f64)> {
    let contours = find_contours::<i32>(&img.to_gray());
    let best = contours
        .into_iter()
        .filter(|c| c.border_type == BorderType::Outer)
        .max_by(|a, b| {
            let (aa, ab) = (shoelace_i(&a.points).abs(), shoelace_i(&b.points).abs());
            aa.partial_cmp(&ab)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.points.len().cmp(&b.points.len()))
        });
    let Some(c) = best else {
        return Vec::new();
    };
    let mut pts: Vec<(f64, f64)> = c.points.iter().map(|p| (p.x as f64, p.y as f64)).collect();
    if signed_area(&pts) < 0.0 {
        pts.reverse();
    }
    pts
}

fn shoelace_i(points: &[Point<i32>]) -> f64 {
    let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.x as f64, p.y as f64)).collect();
    signed_area(&pts)
}

/// Shoelace area of a closed polygon (positive for the orientation [`outer_contour`] returns).
pub(crate) fn signed_area(pts: &[(f64, f64)]) -> f64 {
    if pts.len() < 3 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
        s += a.0 * b.1 - a.1 * b.0;
    }
    0.5 * s
}

/// Length of a closed polygon.
pub(crate) fn perimeter(pts: &[(f64, f64)]) -> f64 {
    if pts.len() < 2 {
        return 0.0;
    }
    (0..pts.len())
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
        })
        .sum()
}

/// Keeps `v` finite (non-finite values become 0).
pub(crate) fn finite(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

/// `sign(v)·|v|^(1/k)`: compresses a degree-`k` product of normalised moments or coefficients
/// back to the scale of one factor, so that every feature has a comparable range.
pub(crate) fn signed_root(v: f64, k: i32) -> f64 {
    finite(v.signum() * v.abs().powf(1.0 / k as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_fits_the_canvas_and_keeps_aspect() {
        let mut img = image::GrayImage::new(300, 100);
        for y in 10..90 {
            for x in 20..280 {
                img.put_pixel(x, y, image::Luma([255]));
            }
        }
        let c = canonical(&img).unwrap();
        let (x0, y0, x1, y1) = c.raw.bbox().unwrap();
        assert_eq!(x1 - x0, CANVAS - 2 * PAD);
        let h = y1 - y0;
        assert!((17..=18).contains(&h), "{h}");
        assert_eq!((c.crop_w, c.crop_h), (260, 80));
    }

    #[test]
    fn thinning_a_bar_gives_a_line() {
        let mut b = Bitmap::new(30, 12);
        for y in 3..9 {
            for x in 2..28 {
                b.set(x, y, true);
            }
        }
        let s = thin(&b);
        let (_, y0, _, y1) = s.bbox().unwrap();
        assert!(y1 - y0 <= 2);
        assert!(s.count() >= 15);
    }

    #[test]
    fn bridging_joins_everything() {
        let mut b = Bitmap::new(40, 40);
        for &(x, y) in &[(5, 5), (30, 8), (20, 30), (35, 35)] {
            b.set(x, y, true);
            b.set(x + 1, y, true);
        }
        assert_eq!(b.components().len(), 4);
        assert_eq!(join_components(&b).components().len(), 1);
    }

    #[test]
    fn empty_mask_has_no_canonical_form() {
        assert!(canonical(&image::GrayImage::new(10, 10)).is_none());
        assert!(canonical(&image::GrayImage::from_pixel(5, 5, image::Luma([127]))).is_none());
    }
}
