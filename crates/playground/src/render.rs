//! Pictures of a map, drawn with hpl-print: a preview with the robot's path, and a print at
//! true scale.
//!
//! - [`preview_png`]: the ground at [`PREVIEW_PX_PER_CM`], every location as a ring with its
//!   name, the robot's trajectory in red, the start (green) and the end (blue) as discs with a
//!   stroke showing the heading.
//! - [`print_png`]: the ground at a given dpi (300 for printing), exactly the simulator's
//!   ground ([`crate::Map::ground_image`]) plus the names of the locations and the map's label
//!   shapes in a light grey (darkness 0.2) that the ground sensors read as white, so the print
//!   costs the real robot what the simulator predicts. The PNG carries its dpi (pHYs chunk) so
//!   that printing it at 100 % gives true centimetres.
//! - [`print_pages`]: the same print cut into A4 or A3 pages (whichever orientation needs
//!   fewer; see [`hpl_print::Tiling`]), each tile centred on its page with crop marks at its
//!   corners and a label in the margin ("line: page 2 of 8, row 1, column 2 - print at 100 %,
//!   cut along the marks"): trim each page along the marks and tape the tiles edge to edge.
//!   [`print_pdf`] puts the same pages into one PDF, the easiest file to send to a school
//!   printer.
//!
//! Maps have y up from their bottom-left corner; a canvas has y down from its top-left corner,
//! so every point is flipped on the way.

use crate::map::{Decoration, LOCATION_RING_RADIUS_CM, Map};
use hpl_core::motion::Pose;
use hpl_print::{Canvas, Tiling};
use image::{GrayImage, Luma, Rgb, RgbImage};

pub use hpl_print::{MAX_SIDE_PX, Page, Paper, PrintError as RenderError};

/// Resolution of the preview, px/cm.
pub const PREVIEW_PX_PER_CM: f64 = 8.0;
/// Grey of the printed text (0..=255): darkness 0.2, which the sensors read as white.
pub const PRINT_TEXT_GRAY: u8 = 204;
/// Size of the location names on the preview, cm (13 px).
const PREVIEW_NAME_CM: f64 = 13.0 / PREVIEW_PX_PER_CM;
/// Size of the location names and labels on the print, cm.
const PRINT_NAME_CM: f64 = 1.2;
/// Brush of the trajectory (pixel offsets of a line about two pixels thick).
const PATH_BRUSH: [(f32, f32); 3] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)];
/// Brush of a marker's heading stroke: two pixels thick.
const HEADING_BRUSH: [(f32, f32); 4] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];

/// A map point (cm, y up from the bottom-left) as a canvas point (cm, y down from the top-left).
fn on_canvas(map: &Map, x: f64, y: f64) -> (f64, f64) {
    (x, map.height() - y)
}

/// The map's ground at `px_per_cm`, refused before it is drawn when too large.
fn ground(map: &Map, px_per_cm: f64) -> Result<GrayImage, RenderError> {
    hpl_print::check_size(map.width(), map.height(), px_per_cm)?;
    Ok(map.ground_image(px_per_cm))
}

/// The preview image: ground, locations with names, trajectory, start and end markers.
///
/// # Errors
/// [`RenderError::TooLarge`] for a map over [`MAX_SIDE_PX`] at [`PREVIEW_PX_PER_CM`].
pub fn preview_image(map: &Map, trajectory: &[Pose]) -> Result<RgbImage, RenderError> {
    let ground = ground(map, PREVIEW_PX_PER_CM)?;
    let rgb = RgbImage::from_fn(ground.width(), ground.height(), |i, j| {
        let v = ground.get_pixel(i, j).0[0];
        Rgb([v, v, v])
    });
    let mut canvas = Canvas::from_image(rgb, PREVIEW_PX_PER_CM)?;
    let at = |x: f64, y: f64| on_canvas(map, x, y);
    let blue = Rgb([30, 60, 200]);
    for loc in &map.locations {
        canvas.ring(at(loc.x, loc.y), LOCATION_RING_RADIUS_CM, 2, blue);
        canvas.text(
            at(loc.x + 3.2, loc.y - 1.0),
            PREVIEW_NAME_CM,
            &loc.name,
            Rgb([0, 0, 120]),
        );
    }
    let red = Rgb([220, 20, 20]);
    for w in trajectory.windows(2) {
        canvas.line(at(w[0].x, w[0].y), at(w[1].x, w[1].y), &PATH_BRUSH, red);
    }
    let mut marker = |p: &Pose, colour: Rgb<u8>| {
        canvas.disc(at(p.x, p.y), 0.9, colour);
        let (hx, hy) = p.point_in_frame(2.5, 0.0);
        canvas.line(at(p.x, p.y), at(hx, hy), &HEADING_BRUSH, colour);
    };
    if let Some(first) = trajectory.first() {
        marker(first, Rgb([20, 160, 40]));
    }
    if let Some(last) = trajectory.last() {
        marker(last, blue);
    }
    Ok(canvas.into_image())
}

/// The preview as PNG bytes (see [`preview_image`]).
///
/// # Errors
/// As [`preview_image`], and [`RenderError::Encode`].
pub fn preview_png(map: &Map, trajectory: &[Pose]) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&preview_image(map, trajectory)?, None)
}

/// The printable ground at `dpi` as a canvas.
fn print_canvas(map: &Map, dpi: f64) -> Result<Canvas<Luma<u8>>, RenderError> {
    let s = dpi / 2.54;
    let mut canvas = Canvas::from_image(ground(map, s)?, s)?;
    let colour = Luma([PRINT_TEXT_GRAY]);
    for loc in &map.locations {
        let at = on_canvas(map, loc.x + 3.5, loc.y - 3.0);
        canvas.text(at, PRINT_NAME_CM, &loc.name, colour);
    }
    for d in &map.decorations {
        if let Decoration::Label { x, y, text } = d {
            canvas.text_above(on_canvas(map, *x, *y), PRINT_NAME_CM, text, colour);
        }
    }
    Ok(canvas)
}

/// The printable ground at `dpi`: the simulator's ground plus light-grey names.
///
/// # Errors
/// [`RenderError::BadResolution`] or [`RenderError::TooLarge`].
pub fn print_image(map: &Map, dpi: f64) -> Result<GrayImage, RenderError> {
    Ok(print_canvas(map, dpi)?.into_image())
}

/// The printable ground as PNG bytes at `dpi` (300 for printing), with its dpi recorded.
///
/// # Errors
/// As [`print_image`], and [`RenderError::Encode`].
pub fn print_png(map: &Map, dpi: f64) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&print_image(map, dpi)?, Some(dpi))
}

/// The print cut into pages of `paper`, each tile with crop marks and a label naming the map.
///
/// # Errors
/// As [`print_image`].
pub fn print_pages(map: &Map, dpi: f64, paper: Paper) -> Result<Vec<Page>, RenderError> {
    let print = print_canvas(map, dpi)?;
    Ok(Tiling::new(map.width(), map.height(), paper).cut(&print, &map.name))
}

/// The print as one PDF: every page of [`print_pages`] as a deflated grey raster, sized in
/// points so that the PDF prints at true scale at 100 %.
///
/// # Errors
/// As [`print_pages`].
pub fn print_pdf(map: &Map, dpi: f64, paper: Paper) -> Result<Vec<u8>, RenderError> {
    let pages = print_pages(map, dpi, paper)?;
    hpl_print::pdf::encode(pages.iter().map(|p| &p.image), dpi)
}

/// A page as PNG bytes with its dpi recorded.
///
/// # Errors
/// [`RenderError::Encode`].
pub fn page_png(page: &Page, dpi: f64) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&page.image, Some(dpi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pdf_holds_every_page_at_true_size() {
        let map = Map::builtin("line").unwrap();
        let pdf = print_pdf(&map, 30.0, Paper::A4).unwrap();
        assert!(pdf.starts_with(b"%PDF-"));
        let pages = print_pages(&map, 30.0, Paper::A4).unwrap();
        // Each page has a media box of A4 in points (595.3 × 841.9; landscape here) and an image.
        let count = |needle: &[u8]| pdf.windows(needle.len()).filter(|w| *w == needle).count();
        assert_eq!(count(b"/MediaBox"), pages.len());
        assert_eq!(count(b"/Subtype /Image"), pages.len());
        let text = String::from_utf8_lossy(&pdf);
        let at = text.find("/MediaBox [").unwrap() + "/MediaBox [".len();
        let numbers: Vec<f64> = text[at..]
            .split(']')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|n| n.parse().unwrap())
            .collect();
        // Whole pixels at 30 dpi round the page by up to half a pixel (1.2 pt).
        assert!((numbers[2] - 841.9).abs() < 1.3, "{numbers:?}");
        assert!((numbers[3] - 595.3).abs() < 1.3, "{numbers:?}");
    }

    #[test]
    fn pages_tile_the_map_at_true_scale() {
        let map = Map::builtin("justhink").unwrap();
        let dpi = 50.0;
        let pages = print_pages(&map, dpi, Paper::A4).unwrap();
        // 99 × 77 cm on A4 portrait (18 × 26.7 cm of tile): 6 × 3 = 18 pages; landscape would
        // take 4 × 5 = 20.
        let (cols, rows) = (
            pages.iter().map(|p| p.column).max().unwrap(),
            pages.iter().map(|p| p.row).max().unwrap(),
        );
        assert_eq!(pages.len(), cols * rows);
        assert_eq!((cols, rows), (6, 3), "portrait needs fewer pages");
        let s = dpi / 2.54;
        for p in &pages {
            assert_eq!(p.image.width(), (21.0 * s).round() as u32);
            assert_eq!(p.image.height(), (29.7 * s).round() as u32);
        }
        // The first tile's top-left pixel is the map's top-left pixel, at the margin.
        let full = print_image(&map, dpi).unwrap();
        let m = (hpl_print::PAGE_MARGIN_CM * s).round() as u32;
        let first = &pages[0].image;
        for (dx, dy) in [(5, 5), (100, 40), (200, 300)] {
            assert_eq!(first.get_pixel(m + dx, m + dy), full.get_pixel(dx, dy));
        }
        // A crop mark sits in the margin just left of the tile's top-left corner.
        let mark_x = m - (0.5 * s) as u32;
        assert_eq!(first.get_pixel(mark_x, m)[0], 0);
        let small = Map::builtin("line").unwrap();
        // 88 × 33 cm on A3 portrait (26.7 × 39 cm): 4 × 1 pages (landscape: 3 × 2).
        assert_eq!(print_pages(&small, dpi, Paper::A3).unwrap().len(), 4);
    }

    #[test]
    fn png_with_dpi_still_decodes() {
        let map = Map::builtin("line").unwrap();
        let png = print_png(&map, 20.0).unwrap();
        let pos = png.windows(4).position(|w| w == b"pHYs").unwrap();
        let ppm = u32::from_be_bytes(png[pos + 4..pos + 8].try_into().unwrap());
        assert_eq!(ppm, (20.0f64 / 0.0254).round() as u32);
        let img = image::load_from_memory(&png).unwrap();
        assert_eq!(img.width(), (88.0f64 * 20.0 / 2.54).round() as u32);
    }
}
