//! [`Photo`], the decoded working image, and [`LoadOptions`], the limits and sizes it is decoded
//! with.

use image::RgbImage;

/// Limits and sizes for [`crate::load_photo`].
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Largest accepted picture, in pixels (width × height from the header), checked before
    /// decoding.
    pub max_pixels: u64,
    /// Largest accepted file, in bytes.
    pub max_bytes: u64,
    /// Longest side of the working image: a larger photo is reduced to at most this.
    pub working_long_side: u32,
    /// Shortest long side a large photo is reduced to (capped by `working_long_side`). A photo
    /// is halved as often as it stays at least this long, up to three times, which are the
    /// scales a JPEG decodes at directly (1/2, 1/4, 1/8 in the DCT domain), and then brought
    /// down to `working_long_side` if it is still longer. The default, 1600, reads a 4032×3024
    /// phone photo at 1600×1200 (decoded at 1/2, then resampled). At 1000 the same photo is
    /// read at 1008×756 with no resampling, faster, but fewer programs come out exact.
    pub min_long_side: u32,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            max_pixels: 120_000_000,
            max_bytes: 64 * 1024 * 1024,
            working_long_side: 1600,
            min_long_side: 1600,
        }
    }
}

/// The long side of the working image for a photo whose long side is `long`: `long` halved
/// as often as it stays at least [`LoadOptions::min_long_side`] long (at most three times; never
/// below `working_long_side` when that is the smaller), then at most
/// [`LoadOptions::working_long_side`].
pub fn working_long_side_for(long: u32, options: &LoadOptions) -> u32 {
    long.div_ceil(denominator(long, options))
        .min(options.working_long_side.max(1))
}

/// How many times (as a power of two: 1, 2, 4 or 8) a photo whose long side is `long` is
/// reduced: the largest factor that keeps the long side at least
/// `min(min_long_side, working_long_side)`.
pub(crate) fn denominator(long: u32, options: &LoadOptions) -> u32 {
    let target = options.min_long_side.min(options.working_long_side).max(1);
    [8u32, 4, 2]
        .into_iter()
        .find(|d| long.div_ceil(*d) >= target)
        .unwrap_or(1)
}

/// A decoded photo, upright, at working size.
#[derive(Debug, Clone)]
pub struct Photo {
    /// Upright (EXIF orientation applied) working image, long side as
    /// [`working_long_side_for`] gives it.
    pub rgb: RgbImage,
    /// Original upright pixels per working pixel (≥ 1).
    pub scale: f64,
    /// Width of the upright original.
    pub original_width: u32,
    /// Height of the upright original.
    pub original_height: u32,
}
