//! Pages as one PDF: each page a deflated raster, sized in points so that the PDF prints at
//! true scale at 100 %.

use crate::{PrintError, PrintPixel, is_grey};
use image::ImageBuffer;
use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref};

/// The name under which each page draws its raster.
const RASTER: Name<'static> = Name(b"Map");

/// One PDF holding `pages` in order, each a raster at `dpi` (deflated, grey or RGB as the
/// pixels are) filling a page of its own size in points.
///
/// # Errors
/// [`PrintError::BadResolution`] for a `dpi` that is not a positive number.
pub fn encode<'a, P: PrintPixel + 'a>(
    pages: impl IntoIterator<Item = &'a ImageBuffer<P, Vec<u8>>>,
    dpi: f64,
) -> Result<Vec<u8>, PrintError> {
    if !(dpi.is_finite() && dpi > 0.0) {
        return Err(PrintError::BadResolution(dpi));
    }
    let pages: Vec<&ImageBuffer<P, Vec<u8>>> = pages.into_iter().collect();
    let mut pdf = Pdf::new();
    let catalog = Ref::new(1);
    let tree = Ref::new(2);
    // Three objects per page: the page, its content stream, its image.
    let ids = |i: usize| {
        let base = 3 + 3 * i as i32;
        (Ref::new(base), Ref::new(base + 1), Ref::new(base + 2))
    };
    pdf.catalog(catalog).pages(tree);
    pdf.pages(tree)
        .kids((0..pages.len()).map(|i| ids(i).0))
        .count(pages.len() as i32);
    for (i, raster) in pages.iter().enumerate() {
        let (page_id, content_id, image_id) = ids(i);
        let (w, h) = raster.dimensions();
        // Points are 1/72 inch; the raster has `dpi` pixels per inch.
        let (w_pt, h_pt) = (
            (f64::from(w) / dpi * 72.0) as f32,
            (f64::from(h) / dpi * 72.0) as f32,
        );
        let mut page = pdf.page(page_id);
        page.media_box(Rect::new(0.0, 0.0, w_pt, h_pt));
        page.parent(tree);
        page.contents(content_id);
        page.resources().x_objects().pair(RASTER, image_id);
        page.finish();
        let deflated = miniz_oxide::deflate::compress_to_vec_zlib(raster.as_raw(), 6);
        let mut image = pdf.image_xobject(image_id, &deflated);
        image.filter(Filter::FlateDecode);
        image.width(w as i32);
        image.height(h as i32);
        if is_grey::<P>() {
            image.color_space().device_gray();
        } else {
            image.color_space().device_rgb();
        }
        image.bits_per_component(8);
        image.finish();
        let mut content = Content::new();
        content.save_state();
        content.transform([w_pt, 0.0, 0.0, h_pt, 0.0, 0.0]);
        content.x_object(RASTER);
        content.restore_state();
        pdf.stream(content_id, &content.finish());
    }
    Ok(pdf.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma, Rgb, RgbImage};

    fn count(pdf: &[u8], needle: &[u8]) -> usize {
        pdf.windows(needle.len()).filter(|w| *w == needle).count()
    }

    /// The numbers of the first `/MediaBox [...]`.
    fn media_box(pdf: &[u8]) -> Vec<f64> {
        let text = String::from_utf8_lossy(pdf);
        let at = text.find("/MediaBox [").unwrap() + "/MediaBox [".len();
        text[at..]
            .split(']')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|n| n.parse().unwrap())
            .collect()
    }

    /// The first image stream's pixels, inflated.
    fn first_raster(pdf: &[u8]) -> Vec<u8> {
        let at = pdf.windows(6).position(|w| w == b"stream").unwrap();
        let start = at + b"stream\n".len();
        let end = start
            + pdf[start..]
                .windows(9)
                .position(|w| w == b"endstream")
                .unwrap();
        miniz_oxide::inflate::decompress_to_vec_zlib(&pdf[start..end]).unwrap()
    }

    #[test]
    fn every_page_is_its_raster_at_true_size() {
        // 2 × 1 inch at 50 dpi, and a smaller second page.
        let first = GrayImage::from_fn(100, 50, |x, y| Luma([(x + y) as u8]));
        let second = GrayImage::from_pixel(30, 20, Luma([200]));
        let pdf = encode([&first, &second], 50.0).unwrap();
        assert!(pdf.starts_with(b"%PDF-"));
        assert_eq!(count(&pdf, b"/MediaBox"), 2);
        assert_eq!(count(&pdf, b"/Subtype /Image"), 2);
        assert_eq!(count(&pdf, b"/DeviceGray"), 2);
        assert_eq!(media_box(&pdf), vec![0.0, 0.0, 144.0, 72.0]);
        assert_eq!(first_raster(&pdf), first.as_raw().as_slice());
    }

    #[test]
    fn rgb_pages_are_rgb_and_bad_dpi_is_refused() {
        let page = RgbImage::from_pixel(10, 10, Rgb([10, 20, 30]));
        let pdf = encode([&page], 72.0).unwrap();
        assert_eq!(count(&pdf, b"/DeviceRGB"), 1);
        assert_eq!(first_raster(&pdf), page.as_raw().as_slice());
        assert!(matches!(
            encode([&page], 0.0),
            Err(PrintError::BadResolution(_))
        ));
    }
}
