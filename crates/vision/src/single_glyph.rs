//! The glyph of an image known to hold one (a crop of a photo, a training crop), found with the
//! page's preprocessing: strokes merged, specks, rulings and border junk dropped.

use crate::error::VisionError;
use crate::filters::box_mean::box3;
use crate::filters::components::label;
use crate::filters::hysteresis::hysteresis;
use crate::plane::Plane;
use crate::preprocess::binarise::{RELAXED_FLOORS, binarise, binarise_with_floors};
use crate::preprocess::strength::{Params, strength};
use crate::rulings::remove_rulings;
use crate::segment::{Group, group_mask, merge_groups};
use image::{GrayImage, RgbImage};

/// Extracts the glyph of a single-symbol image (a crop from a photo, or a training crop) with
/// the same preprocessing as photos: strokes merged, specks, rulings and border junk dropped.
/// Returns the tight mask (255 = ink). [`VisionError::NoInk`] when nothing is found.
pub fn glyph_mask_from_image(rgb: &RgbImage) -> Result<GrayImage, VisionError> {
    if rgb.width() == 0 || rgb.height() == 0 {
        return Err(VisionError::NoInk);
    }
    let st = strength(rgb, Params::CROP);
    match glyph_mask_of(binarise(&st.strength, &st.hist)) {
        Err(VisionError::NoInk) => {}
        found => return found,
    }
    // A crop is known to hold a glyph: retry on a 3×3-smoothed strength map (noise σ / 3, so
    // the noise-relative thresholds drop) with lower contrast floors.
    let smooth = box3(&st.strength);
    let mut hist = [0u32; 256];
    for &v in smooth.as_slice() {
        hist[v as usize] += 1;
    }
    match glyph_mask_of(binarise_with_floors(&smooth, &hist, RELAXED_FLOORS)) {
        Err(VisionError::NoInk) => {}
        found => return found,
    }
    // Last resort for very faint strokes on a noisy crop: the strongest 1 % of the smoothed
    // strength seeds, the strongest 5 % grows.
    let mut sorted = smooth.as_slice().to_vec();
    sorted.sort_unstable();
    let q = |f: f64| sorted[((sorted.len() - 1) as f64 * f) as usize];
    let (low, high) = (q(0.95).max(1), q(0.99).max(2));
    glyph_mask_of(hysteresis(&smooth, low, high))
}

/// The glyph among the marks of a crop's binarised `ink`: rulings and border junk dropped, the
/// rest grouped by gaps, and the group with the most ink (the last of equals).
fn glyph_mask_of(mut ink: Plane<u8>) -> Result<GrayImage, VisionError> {
    let (w, h) = ink.dimensions();
    // Only lines crossing (nearly) the whole crop are rulings here: a glyph's own shaft may
    // span most of a tight crop.
    remove_rulings(&mut ink, (w, h), 0.9);
    let labels = label(&ink);
    let long = w.max(h) as f64;
    let speck = (long * long * 0.0004).clamp(3.0, 60.0);
    let mut groups = Vec::new();
    for (k, c) in labels.components.iter().enumerate() {
        if (c.area as f64) < speck {
            continue;
        }
        let b = c.bbox;
        let touches = b.x0 == 0 || b.y0 == 0 || b.x1 as usize == w || b.y1 as usize == h;
        let len = b.width().max(b.height()) as f64;
        let thin = (c.area as f64 / len.max(1.0)) < 0.04 * long + 1.0;
        let spans = b.width() as usize >= w * 9 / 10 || b.height() as usize >= h * 9 / 10;
        if touches && thin && (spans || len < 0.15 * long) {
            continue; // border junk: edge lines, ruling remnants, cut-off neighbours' tips
        }
        groups.push(Group {
            bbox: b,
            area: c.area as u64,
            members: vec![k as u32 + 1],
        });
    }
    let groups = merge_groups(groups, 0.3, None);
    let best = groups
        .into_iter()
        .max_by_key(|g| g.area)
        .ok_or(VisionError::NoInk)?;
    Ok(group_mask(&labels, &best))
}
