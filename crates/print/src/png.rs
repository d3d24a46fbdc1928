//! PNG bytes of a print, with its resolution recorded so that it prints at true scale.

use crate::{PrintError, PrintPixel, is_grey};
use image::ImageBuffer;

/// PNG bytes of `image`, 8 bits per channel, with a `pHYs` chunk (pixels per metre) when `dpi`
/// is given, so that printing at 100 % gives true centimetres.
///
/// # Errors
/// [`PrintError::Encode`].
pub fn encode<P: PrintPixel>(
    image: &ImageBuffer<P, Vec<u8>>,
    dpi: Option<f64>,
) -> Result<Vec<u8>, PrintError> {
    let mut out = Vec::new();
    let mut encoder = ::png::Encoder::new(&mut out, image.width(), image.height());
    encoder.set_color(if is_grey::<P>() {
        ::png::ColorType::Grayscale
    } else {
        ::png::ColorType::Rgb
    });
    encoder.set_depth(::png::BitDepth::Eight);
    if let Some(dpi) = dpi {
        let ppm = (dpi / 0.0254).round() as u32;
        encoder.set_pixel_dims(Some(::png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: ::png::Unit::Meter,
        }));
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(image.as_raw())?;
    writer.finish()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma, Rgb, RgbImage};

    fn phys(png: &[u8]) -> Option<(u32, u32, u8)> {
        let at = png.windows(4).position(|w| w == b"pHYs")? + 4;
        let word = |i: usize| u32::from_be_bytes(png[at + i..at + i + 4].try_into().unwrap());
        Some((word(0), word(4), png[at + 8]))
    }

    #[test]
    fn grey_and_rgb_round_trip_with_their_dpi() {
        let grey = GrayImage::from_fn(7, 5, |x, y| Luma([(x * 30 + y) as u8]));
        let png = encode(&grey, Some(300.0)).unwrap();
        // 300 dpi = 11 811 px/m, unit 1 (metre).
        assert_eq!(phys(&png), Some((11_811, 11_811, 1)));
        let back = image::load_from_memory(&png).unwrap();
        assert_eq!(back.color(), image::ColorType::L8);
        assert_eq!(back.to_luma8(), grey);

        let rgb = RgbImage::from_fn(4, 6, |x, y| Rgb([x as u8 * 60, y as u8 * 40, 7]));
        let png = encode(&rgb, None).unwrap();
        assert_eq!(phys(&png), None);
        let back = image::load_from_memory(&png).unwrap();
        assert_eq!(back.color(), image::ColorType::Rgb8);
        assert_eq!(back.to_rgb8(), rgb);
    }
}
