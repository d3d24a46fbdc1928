//! The mask of one glyph from a small colour crop around it — the same function for training
//! crops, for `hpl classify` images and for each glyph found on a photo, so that a model sees
//! masks made the same way whether it is being trained or used.
//!
//! Page segmentation only has to find *where* each glyph is; the mask that the classifier sees is
//! then made here from a crop of the photo (the glyph's box plus a margin). A crop holds one
//! glyph on a small patch of paper, which allows simpler and more reliable choices than a whole
//! page does:
//!
//! 1. **Background**: each colour channel's paper level is a grey *closing* (max filter then min
//!    filter) with a radius of 1/12 of the crop's short side (at least 4 px): wider than any pen
//!    stroke at that scale, so strokes vanish from it, yet narrow enough to follow shadows and
//!    light gradients across the crop.
//! 2. **Ink strength**: per pixel, the largest relative darkening over the three channels,
//!    `max_c (bg_c − I_c) / bg_c`. Taking the channel where the ink is darkest keeps coloured
//!    felt-tip (red ink is dark in the green and blue channels) and grey pencil alike.
//! 3. **Threshold with hysteresis**: `high` is Otsu's level of the strength histogram, never below
//!    [`MIN_HIGH`] (so blank paper, JPEG noise and paper grain give nothing) and `low` is
//!    `high / 2` (never below [`MIN_LOW`]); pixels above `low` are kept when connected to a pixel
//!    above `high`, so faint pencil stays joined to its darker parts.
//! 4. **Rulings and grid lines** are not ink: straight lines within ±8° of horizontal or vertical
//!    that run across most of the crop ([`RULING_SPAN`]) *from border to border* (a glyph crop
//!    has a margin, so no stroke of the glyph reaches both borders) are found by projecting the
//!    ink at each angle, and their thin pixels (a run across the line of at most 1/25 of the crop's side) are
//!    cleared; a stroke crossing a ruling keeps its pixels where it is thicker than the ruling.
//! 5. **Which components belong to the glyph**: specks smaller than 1/500 of the crop's area go;
//!    then, when an inner box is given (a glyph found on a page), components touching it are kept;
//!    otherwise components touching the crop's border are dropped (a training crop has a margin
//!    around its glyph, so what reaches the border is a shadow, a ruling end or the table) unless
//!    that would leave nothing — but only when at least a quarter of the component's pixels lie
//!    in the border band (a twelfth of the short side): a loop on squared paper stays joined to
//!    the border by a grid line's remnant or its own tail, and dropping it whole would leave a
//!    fragment or nothing.

use crate::error::VisionError;
use crate::filters::extrema::{Extreme, running_extreme};
use crate::filters::flood::label4;
use crate::plane::Plane;
use hpl_core::BBox;
use image::{GrayImage, Luma, RgbImage};

/// Smallest `high` threshold on relative darkening (16 % darker than the paper).
pub(crate) const MIN_HIGH: f32 = 0.16;
/// Smallest `low` threshold.
pub(crate) const MIN_LOW: f32 = 0.07;
/// A component touching the crop's border is border junk when at least this share
/// (numerator, denominator) of its pixels lies in the border band (see the module docs).
pub(crate) const BORDER_JUNK_SHARE: (usize, usize) = (1, 4);
/// A ruling runs across at least this share of the crop.
pub(crate) const RULING_SPAN: f32 = 0.6;

/// Relative darkening per pixel, in `[0, 1]`, row after row: the ink strength of steps 1–2 of
/// the module docs.
pub fn ink_strength(rgb: &RgbImage) -> Vec<f32> {
    strength_plane(rgb).into_vec()
}

/// [`ink_strength`] as a plane.
fn strength_plane(rgb: &RgbImage) -> Plane<f32> {
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    let r = (w.min(h) / 12).max(4);
    let mut strength = Plane::new(w, h, 0.0f32);
    for c in 0..3 {
        let plane = Plane::from_vec(w, h, rgb.pixels().map(|p| p.0[c] as f32).collect());
        let dilated = running_extreme(&plane, r, Extreme::Max);
        let closed = running_extreme(&dilated, r, Extreme::Min);
        let values = plane.as_slice().iter().zip(closed.as_slice());
        for (s, (&v, &bg)) in strength.as_mut_slice().iter_mut().zip(values) {
            let bg = bg.max(24.0);
            *s = s.max(((bg - v) / bg).clamp(0.0, 1.0));
        }
    }
    strength
}

/// Otsu's threshold of values in `[0, 1]`, on 256 bins: imageproc's level of the values as
/// bytes, at the middle of its bin.
fn otsu(values: &Plane<f32>) -> f32 {
    let bytes = values.map(|&v| (v * 255.0).round().clamp(0.0, 255.0) as u8);
    (imageproc::contrast::otsu_level(&bytes.into_gray()) as f32 + 0.5) / 255.0
}

/// Clears the thin pixels of long near-horizontal and near-vertical straight lines that run
/// from border to border (see the module docs), found on the more permissive `faint` map.
fn remove_rulings(ink: &mut Plane<bool>, faint: &Plane<bool>) {
    for vertical in [false, true] {
        for step in -8i32..=8 {
            let lines = Lines::new(ink.dimensions(), vertical, step);
            for off in lines.rulings(faint) {
                lines.clear_thin(ink, off);
            }
        }
    }
}

/// The family of parallel lines of one slope, for [`remove_rulings`]: along = the lines'
/// direction, across = the other axis, a line's offset `c − slope·a` at pixel `(a, c)`.
struct Lines {
    vertical: bool,
    slope: f64,
    along_len: usize,
    across_len: usize,
    /// The shift that makes offsets non-negative.
    span: i64,
    /// Thickest run across a line that is cleared.
    max_thickness: i64,
}

impl Lines {
    fn new((w, h): (usize, usize), vertical: bool, step: i32) -> Lines {
        let (along_len, across_len) = if vertical { (h, w) } else { (w, h) };
        let slope = (step as f64).to_radians().tan();
        Lines {
            vertical,
            slope,
            along_len,
            across_len,
            span: (slope.abs() * along_len as f64).ceil() as i64,
            max_thickness: (w.min(h) / 25).max(2) as i64,
        }
    }

    /// The pixel `(x, y)` at `a` along and `c` across.
    fn at(&self, a: usize, c: usize) -> (usize, usize) {
        if self.vertical { (c, a) } else { (a, c) }
    }

    /// The offsets of the lines that `faint` covers over [`RULING_SPAN`] of their length and
    /// that run on through both margins (the first and last twelfth of the crop): a ruling
    /// does, a glyph's stroke (crossed by rulings there) does not.
    fn rulings(&self, faint: &Plane<bool>) -> Vec<i64> {
        let bins = (self.across_len as i64 + 2 * self.span + 1) as usize;
        let mut count = vec![0u32; bins];
        let edge = self.along_len / 12 + 1;
        let mut near_start = vec![0usize; bins];
        let mut near_end = vec![0usize; bins];
        for a in 0..self.along_len {
            for c in 0..self.across_len {
                if faint[self.at(a, c)] {
                    let off =
                        ((c as f64 - self.slope * a as f64).round() as i64 + self.span) as usize;
                    count[off] += 1;
                    if a < edge {
                        near_start[off] += 1;
                    } else if a + edge >= self.along_len {
                        near_end[off] += 1;
                    }
                }
            }
        }
        let needed = (RULING_SPAN * self.along_len as f32) as u32;
        (0..bins)
            .filter(|&off| {
                count[off] >= needed && near_start[off] * 2 >= edge && near_end[off] * 2 >= edge
            })
            .map(|off| off as i64 - self.span)
            .collect()
    }

    /// Clears the ink runs across the line of offset `off` that are thinner than
    /// `max_thickness`; a stroke crossing the ruling keeps its pixels where it is thicker.
    fn clear_thin(&self, ink: &mut Plane<bool>, off: i64) {
        let (across, limit) = (self.across_len as i64, self.max_thickness);
        for a in 0..self.along_len {
            let centre = (off as f64 + self.slope * a as f64).round() as i64;
            // The projection bin is ±1 px wide: look for the line's pixel around it.
            for c in centre - 1..=centre + 1 {
                if c < 0 || c >= across || !ink[self.at(a, c as usize)] {
                    continue;
                }
                // Measure the ink run across the line through (a, c); clear it if thin.
                let set = |ink: &Plane<bool>, c: i64| ink[self.at(a, c as usize)];
                let mut lo = c;
                while lo > 0 && set(ink, lo - 1) && c - lo <= limit {
                    lo -= 1;
                }
                let mut hi = c;
                while hi + 1 < across && set(ink, hi + 1) && hi - c <= limit {
                    hi += 1;
                }
                if hi - lo < limit {
                    for cc in lo..=hi {
                        ink[self.at(a, cc as usize)] = false;
                    }
                }
            }
        }
    }
}

/// The glyph's mask (255 = ink), cropped tight, from a colour crop around it.
///
/// `inner`, in crop coordinates, is where the glyph is known to be (from page segmentation):
/// components touching it are kept. Without it, components touching the crop's border are dropped
/// unless nothing else is left.
pub fn glyph_mask_in_crop(rgb: &RgbImage, inner: Option<BBox>) -> Result<GrayImage, VisionError> {
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    if w < 3 || h < 3 {
        return Err(VisionError::NoInk);
    }
    let strength = strength_plane(rgb);
    let high = otsu(&strength).max(MIN_HIGH);
    let low = (high / 2.0).max(MIN_LOW);
    let mut ink = hysteresis4(&strength, low, high);
    // Rulings are found on a more permissive mask: a faint ruling is broken into dashes at the
    // ink threshold, but still runs border to border just above the paper's grain.
    remove_rulings(&mut ink, &strength.map(|&s| s > low * 0.75));
    let (labels, n) = label4(&ink.map(|&v| u8::from(v)));
    let marks = Marks::of(&labels, n as usize, inner);
    let speck = (w * h / 500).max(6);
    let mut keep = marks.kept(speck, inner.is_some(), true);
    if !keep.iter().any(|&k| k) {
        keep = marks.kept(speck, inner.is_some(), false);
    }
    let (x0, y0, x1, y1) = labels
        .bounds(|&l| keep[l as usize])
        .ok_or(VisionError::NoInk)?;
    Ok(GrayImage::from_fn(
        (x1 - x0) as u32,
        (y1 - y0) as u32,
        |x, y| {
            let l = labels[(x as usize + x0, y as usize + y0)];
            Luma([if keep[l as usize] { 255 } else { 0 }])
        },
    ))
}

/// Pixels above `low` 4-connected to a pixel above `high` (`high > low`).
fn hysteresis4(strength: &Plane<f32>, low: f32, high: f32) -> Plane<bool> {
    let (labels, n) = label4(&strength.map(|&s| u8::from(s > low)));
    let mut strong = vec![false; n as usize + 1];
    for (&l, &s) in labels.as_slice().iter().zip(strength.as_slice()) {
        if s > high {
            strong[l as usize] = true;
        }
    }
    labels.map(|&l| l != 0 && strong[l as usize])
}

/// Per component (by label, 0 = none): its area, whether it touches the crop's border, its
/// pixels in the border band (a twelfth of the short side), whether it touches the inner box.
struct Marks {
    area: Vec<usize>,
    touches_border: Vec<bool>,
    in_band: Vec<usize>,
    touches_inner: Vec<bool>,
}

impl Marks {
    fn of(labels: &Plane<u32>, n: usize, inner: Option<BBox>) -> Marks {
        let (w, h) = labels.dimensions();
        let mut marks = Marks {
            area: vec![0; n + 1],
            touches_border: vec![false; n + 1],
            in_band: vec![0; n + 1],
            touches_inner: vec![false; n + 1],
        };
        let band = (w.min(h) / 12).max(2);
        // The inner box, widened by a twentieth of its size.
        let inner = inner.map(|b| {
            let pad = (b.width().max(b.height()) / 20) as i64;
            (
                b.x0 as i64 - pad,
                b.y0 as i64 - pad,
                b.x1 as i64 + pad,
                b.y1 as i64 + pad,
            )
        });
        for (y, row) in labels.rows().enumerate() {
            for (x, &l) in row.iter().enumerate() {
                if l == 0 {
                    continue;
                }
                let l = l as usize;
                marks.area[l] += 1;
                if x == 0 || y == 0 || x == w - 1 || y == h - 1 {
                    marks.touches_border[l] = true;
                }
                if x < band || y < band || x + band >= w || y + band >= h {
                    marks.in_band[l] += 1;
                }
                let (x, y) = (x as i64, y as i64);
                if let Some((x0, y0, x1, y1)) = inner
                    && x >= x0
                    && x < x1
                    && y >= y0
                    && y < y1
                {
                    marks.touches_inner[l] = true;
                }
            }
        }
        marks
    }

    /// Which labels are kept: no specks; with an inner box, the components touching it;
    /// without, all but border junk when `skip_border`.
    fn kept(&self, speck: usize, has_inner: bool, skip_border: bool) -> Vec<bool> {
        (0..self.area.len())
            .map(|l| {
                let junk = self.touches_border[l]
                    && self.in_band[l] * BORDER_JUNK_SHARE.1 >= self.area[l] * BORDER_JUNK_SHARE.0;
                l != 0
                    && self.area[l] >= speck
                    && if has_inner {
                        self.touches_inner[l]
                    } else {
                        !(skip_border && junk)
                    }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;
    use imageproc::drawing::{draw_filled_circle_mut, draw_line_segment_mut};

    fn paper(w: u32, h: u32) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| {
            let v = 235 - (x / 20) as u8 - (y / 30) as u8; // a light gradient
            Rgb([v, v, v.saturating_sub(8)])
        })
    }

    fn thick_line(img: &mut RgbImage, a: (f32, f32), b: (f32, f32), r: i32, c: Rgb<u8>) {
        let steps = 60;
        for i in 0..=steps {
            let t = i as f32 / steps as f32;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            draw_filled_circle_mut(img, (p.0 as i32, p.1 as i32), r, c);
        }
    }

    #[test]
    fn blank_paper_has_no_ink() {
        assert!(matches!(
            glyph_mask_in_crop(&paper(120, 160), None),
            Err(VisionError::NoInk)
        ));
    }

    #[test]
    fn ruled_paper_arrow_keeps_the_arrow_and_drops_the_rulings() {
        let mut img = paper(140, 200);
        for y in (12..200).step_by(30) {
            draw_line_segment_mut(
                &mut img,
                (0.0, y as f32),
                (139.0, y as f32 + 2.0),
                Rgb([150, 170, 215]),
            );
        }
        let ink = Rgb([70, 70, 75]); // pencil grey
        thick_line(&mut img, (70.0, 170.0), (70.0, 35.0), 2, ink);
        // A detached head.
        thick_line(&mut img, (52.0, 52.0), (68.0, 28.0), 2, ink);
        thick_line(&mut img, (88.0, 52.0), (72.0, 28.0), 2, ink);
        let mask = glyph_mask_in_crop(&img, None).unwrap();
        // The mask spans the arrow (≈ 40 × 147 px), not the page-wide rulings.
        assert!(mask.width() < 50, "width {}", mask.width());
        assert!(
            (140..=160).contains(&mask.height()),
            "height {}",
            mask.height()
        );
        let ink_px = mask.pixels().filter(|p| p.0[0] > 0).count();
        assert!(ink_px > 500, "{ink_px}");
    }

    #[test]
    fn inner_box_selects_the_glyph_and_drops_a_neighbour() {
        let mut img = paper(200, 120);
        let ink = Rgb([30, 40, 140]);
        thick_line(&mut img, (50.0, 100.0), (50.0, 20.0), 3, ink);
        thick_line(&mut img, (175.0, 100.0), (175.0, 20.0), 3, ink); // part of the next arrow
        let mask = glyph_mask_in_crop(&img, Some(BBox::new(30, 10, 70, 110))).unwrap();
        assert!(
            mask.width() < 15,
            "only the first stroke: width {}",
            mask.width()
        );
    }

    /// A loop joined to the crop's border by a stroke (a grid line's remnant, a long tail) is
    /// the glyph; a smudge at the border (or the table showing there) is not.
    #[test]
    fn a_glyph_reaching_the_border_by_a_stub_is_kept_and_border_junk_is_not() {
        let mut img = paper(200, 200);
        let ink = Rgb([40, 40, 45]);
        for r in 55..59 {
            imageproc::drawing::draw_hollow_circle_mut(&mut img, (100, 100), r, ink);
        }
        thick_line(&mut img, (100.0, 158.0), (100.0, 199.0), 1, ink); // the stub
        // A smudge at the right-hand border (or the table showing there).
        draw_filled_circle_mut(&mut img, (194, 30), 10, Rgb([90, 85, 80]));
        let mask = glyph_mask_in_crop(&img, None).unwrap();
        // The loop (≈ 118 px across) and its stub down to the border, without the smudge.
        assert!(
            (110..=125).contains(&mask.width()),
            "width {}",
            mask.width()
        );
        assert!(
            (150..=160).contains(&mask.height()),
            "height {}",
            mask.height()
        );
    }

    #[test]
    fn coloured_felt_tip_is_ink() {
        let mut img = RgbImage::from_pixel(100, 100, Rgb([240, 236, 225]));
        thick_line(&mut img, (20.0, 80.0), (80.0, 20.0), 4, Rgb([230, 60, 40]));
        let mask = glyph_mask_in_crop(&img, None).unwrap();
        assert!(mask.width() > 55 && mask.height() > 55);
    }

    #[test]
    fn otsu_splits_two_levels() {
        let mut v = vec![0.05f32; 900];
        v.extend(vec![0.6f32; 100]);
        let t = otsu(&Plane::from_vec(100, 10, v));
        assert!(t > 0.05 && t < 0.6, "{t}");
    }

    /// Otsu's level by its definition: the first threshold of the largest between-class
    /// variance `w₀·w₁·(m₀ − m₁)·(m₀ − m₁)` of the 256-bin histogram.
    fn naive_otsu(values: &[f32]) -> f32 {
        let mut hist = [0u64; 256];
        for &v in values {
            hist[(v * 255.0).round().clamp(0.0, 255.0) as usize] += 1;
        }
        let total = values.len() as f64;
        let sum_all: f64 = hist
            .iter()
            .enumerate()
            .map(|(i, &c)| i as f64 * c as f64)
            .sum();
        let (mut w0, mut sum0, mut best, mut best_t) = (0.0, 0.0, -1.0, 0usize);
        for (t, &c) in hist.iter().enumerate() {
            w0 += c as f64;
            sum0 += t as f64 * c as f64;
            let w1 = total - w0;
            if w0 == 0.0 || w1 == 0.0 {
                continue;
            }
            let (m0, m1) = (sum0 / w0, (sum_all - sum0) / w1);
            let between = w0 * w1 * (m0 - m1) * (m0 - m1);
            if between > best {
                best = between;
                best_t = t;
            }
        }
        (best_t as f32 + 0.5) / 255.0
    }

    proptest::proptest! {
        #[test]
        fn otsu_is_the_definition(
            values in proptest::collection::vec(0.0f32..=1.0, 1..400),
            levels in 2u32..40,
        ) {
            // Values on a few levels too, where thresholds tie.
            let coarse: Vec<f32> = values.iter().map(|&v| (v * levels as f32).round() / levels as f32).collect();
            for v in [values, coarse] {
                let n = v.len();
                proptest::prop_assert_eq!(otsu(&Plane::from_vec(n, 1, v.clone())), naive_otsu(&v));
            }
        }
    }
}
