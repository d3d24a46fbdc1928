//! Pictures of a map: a preview with the robot's path, and a print at true scale.
//!
//! - [`preview_png`]: the ground at [`PREVIEW_PX_PER_CM`], every location as a ring with its
//!   name, the robot's trajectory in red, the start (green) and the end (blue) as discs with a
//!   stroke showing the heading.
//! - [`print_png`]: the ground at a given dpi (300 for printing), exactly the simulator's
//!   ground ([`crate::Map::ground_image`]) plus the names of the locations and the map's label
//!   shapes in a light grey (darkness 0.2) that the ground sensors read as white, so the print
//!   costs the real robot what the simulator predicts. The PNG carries its dpi (pHYs chunk) so
//!   that printing it at 100 % gives true centimetres.
//!
//! - [`print_pages`]: the same print cut into A4 or A3 pages (whichever orientation needs
//!   fewer), each tile centred on its page with crop marks at its corners and a label in the
//!   margin ("page 2 of 6: row 1, column 2"): trim each page along the marks and tape the tiles
//!   edge to edge. [`print_pdf`] puts the same pages into one PDF (raster pages sized in points,
//!   written with `pdf-writer`), the easiest file to send to a school printer.

use crate::map::{Decoration, Map};
use ab_glyph::FontRef;
use hpl_core::motion::Pose;
use image::{GrayImage, Luma, Rgb, RgbImage};
use imageproc::drawing::{
    draw_filled_circle_mut, draw_hollow_circle_mut, draw_line_segment_mut, draw_text_mut,
};
use std::sync::OnceLock;

/// Resolution of the preview, px/cm.
pub const PREVIEW_PX_PER_CM: f64 = 8.0;
/// Grey of the printed text (0..=255): darkness 0.2, which the sensors read as white.
pub const PRINT_TEXT_GRAY: u8 = 204;
/// Largest image side rendered, px.
pub const MAX_SIDE_PX: u32 = 40_000;

static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSansMono.ttf");

fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image would be too large.
    #[error("the image would be {w} × {h} px, more than {MAX_SIDE_PX} px on a side")]
    TooLarge {
        /// Width, px.
        w: f64,
        /// Height, px.
        h: f64,
    },
    /// The resolution is not a positive number.
    #[error("the resolution must be a positive number, not {0}")]
    BadResolution(f64),
    /// PNG encoding failed.
    #[error("cannot encode the PNG: {0}")]
    Encode(#[from] png::EncodingError),
}

fn check_size(map: &Map, px_per_cm: f64) -> Result<(), RenderError> {
    if !(px_per_cm.is_finite() && px_per_cm > 0.0) {
        return Err(RenderError::BadResolution(px_per_cm));
    }
    let (w, h) = (map.width() * px_per_cm, map.height() * px_per_cm);
    if w > f64::from(MAX_SIDE_PX) || h > f64::from(MAX_SIDE_PX) {
        return Err(RenderError::TooLarge { w, h });
    }
    Ok(())
}

/// Map cm to image pixels.
struct View {
    s: f64,
    h_cm: f64,
}

impl View {
    fn px(&self, x: f64, y: f64) -> (f32, f32) {
        ((x * self.s) as f32, ((self.h_cm - y) * self.s) as f32)
    }

    fn ipx(&self, x: f64, y: f64) -> (i32, i32) {
        let (a, b) = self.px(x, y);
        (a.round() as i32, b.round() as i32)
    }
}

/// The preview image: ground, locations with names, trajectory, start and end markers.
///
/// # Errors
/// [`RenderError::TooLarge`] for a map over [`MAX_SIDE_PX`] at [`PREVIEW_PX_PER_CM`].
pub fn preview_image(map: &Map, trajectory: &[Pose]) -> Result<RgbImage, RenderError> {
    let s = PREVIEW_PX_PER_CM;
    check_size(map, s)?;
    let ground = map.ground_image(s);
    let mut img = RgbImage::from_fn(ground.width(), ground.height(), |i, j| {
        let v = ground.get_pixel(i, j).0[0];
        Rgb([v, v, v])
    });
    let view = View {
        s,
        h_cm: map.height(),
    };
    let blue = Rgb([30, 60, 200]);
    for loc in &map.locations {
        let c = view.ipx(loc.x, loc.y);
        let r = (crate::map::LOCATION_RING_RADIUS_CM * s).round() as i32;
        draw_hollow_circle_mut(&mut img, c, r, blue);
        draw_hollow_circle_mut(&mut img, c, r + 1, blue);
        if let Some(font) = font() {
            let (x, y) = view.ipx(loc.x + 3.2, loc.y - 1.0);
            draw_text_mut(&mut img, Rgb([0, 0, 120]), x, y, 13.0, font, &loc.name);
        }
    }
    let red = Rgb([220, 20, 20]);
    for w in trajectory.windows(2) {
        let a = view.px(w[0].x, w[0].y);
        let b = view.px(w[1].x, w[1].y);
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)] {
            draw_line_segment_mut(&mut img, (a.0 + dx, a.1 + dy), (b.0 + dx, b.1 + dy), red);
        }
    }
    let marker = |img: &mut RgbImage, p: &Pose, colour: Rgb<u8>| {
        let c = view.ipx(p.x, p.y);
        draw_filled_circle_mut(img, c, (0.9 * s).round() as i32, colour);
        let (hx, hy) = p.point_in_frame(2.5, 0.0);
        let a = view.px(p.x, p.y);
        let b = view.px(hx, hy);
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            draw_line_segment_mut(img, (a.0 + dx, a.1 + dy), (b.0 + dx, b.1 + dy), colour);
        }
    };
    if let Some(first) = trajectory.first() {
        marker(&mut img, first, Rgb([20, 160, 40]));
    }
    if let Some(last) = trajectory.last() {
        marker(&mut img, last, blue);
    }
    Ok(img)
}

/// The preview as PNG bytes (see [`preview_image`]).
///
/// # Errors
/// As [`preview_image`], and [`RenderError::Encode`].
pub fn preview_png(map: &Map, trajectory: &[Pose]) -> Result<Vec<u8>, RenderError> {
    let img = preview_image(map, trajectory)?;
    encode_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ColorType::Rgb8,
        None,
    )
}

/// The printable ground at `dpi`: the simulator's ground plus light-grey names.
///
/// # Errors
/// [`RenderError::BadResolution`] or [`RenderError::TooLarge`].
pub fn print_image(map: &Map, dpi: f64) -> Result<GrayImage, RenderError> {
    let s = dpi / 2.54;
    check_size(map, s)?;
    let mut img = map.ground_image(s);
    let view = View {
        s,
        h_cm: map.height(),
    };
    if let Some(font) = font() {
        let colour = Luma([PRINT_TEXT_GRAY]);
        let scale = (1.2 * s) as f32;
        for loc in &map.locations {
            let (x, y) = view.ipx(loc.x + 3.5, loc.y - 3.0);
            draw_text_mut(&mut img, colour, x, y, scale, font, &loc.name);
        }
        for d in &map.decorations {
            if let Decoration::Label { x, y, text } = d {
                let (px, py) = view.ipx(*x, *y);
                let top = py - (1.2 * s) as i32;
                draw_text_mut(&mut img, colour, px, top, scale, font, text);
            }
        }
    }
    Ok(img)
}

/// The printable ground as PNG bytes at `dpi` (300 for printing), with its dpi recorded.
///
/// # Errors
/// As [`print_image`], and [`RenderError::Encode`].
pub fn print_png(map: &Map, dpi: f64) -> Result<Vec<u8>, RenderError> {
    let img = print_image(map, dpi)?;
    encode_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ColorType::L8,
        Some(dpi),
    )
}

/// A sheet of paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paper {
    /// 21 × 29.7 cm.
    A4,
    /// 29.7 × 42 cm.
    A3,
}

impl Paper {
    /// (short, long) side in cm.
    pub fn size_cm(self) -> (f64, f64) {
        match self {
            Paper::A4 => (21.0, 29.7),
            Paper::A3 => (29.7, 42.0),
        }
    }
}

/// The white margin round every tile, cm (most printers cannot print the outer 5 mm).
pub const PAGE_MARGIN_CM: f64 = 1.5;

/// One printed page of a tiled map.
#[derive(Debug, Clone)]
pub struct Page {
    /// Row of the tile, from the top, 1-based.
    pub row: usize,
    /// Column of the tile, from the left, 1-based.
    pub column: usize,
    /// The page at the print's dpi.
    pub image: GrayImage,
}

/// The print cut into pages of `paper`, each tile with crop marks and a label.
///
/// # Errors
/// As [`print_image`].
pub fn print_pages(map: &Map, dpi: f64, paper: Paper) -> Result<Vec<Page>, RenderError> {
    let full = print_image(map, dpi)?;
    let s = dpi / 2.54;
    let (short, long) = paper.size_cm();
    let tiles = |pw: f64, ph: f64| {
        let tw = pw - 2.0 * PAGE_MARGIN_CM;
        let th = ph - 2.0 * PAGE_MARGIN_CM;
        let cols = (map.width() / tw).ceil().max(1.0) as usize;
        let rows = (map.height() / th).ceil().max(1.0) as usize;
        (cols, rows, pw, ph, tw, th)
    };
    let portrait = tiles(short, long);
    let landscape = tiles(long, short);
    let (cols, rows, pw, ph, tw, th) = if landscape.0 * landscape.1 < portrait.0 * portrait.1 {
        landscape
    } else {
        portrait
    };
    let px = |cm: f64| (cm * s).round() as i64;
    let (page_w, page_h) = (px(pw) as u32, px(ph) as u32);
    let total = rows * cols;
    let mut pages = Vec::with_capacity(total);
    for row in 0..rows {
        for col in 0..cols {
            let mut page = GrayImage::from_pixel(page_w, page_h, Luma([255]));
            // The tile: map cm [x0, x1) × [top, bottom) from the top-left corner of the map.
            let x0 = px(col as f64 * tw);
            let y0 = px(row as f64 * th);
            let x1 = px(((col + 1) as f64 * tw).min(map.width()));
            let y1 = px(((row + 1) as f64 * th).min(map.height()));
            let (ox, oy) = (px(PAGE_MARGIN_CM), px(PAGE_MARGIN_CM));
            for y in y0..y1.min(i64::from(full.height())) {
                for x in x0..x1.min(i64::from(full.width())) {
                    let v = full.get_pixel(x as u32, y as u32);
                    let (tx, ty) = (ox + x - x0, oy + y - y0);
                    if tx < i64::from(page_w) && ty < i64::from(page_h) {
                        page.put_pixel(tx as u32, ty as u32, *v);
                    }
                }
            }
            // Crop marks: short lines in the margin, continuing the tile's edges.
            let (l, t) = (ox as f32, oy as f32);
            let (r, b) = ((ox + x1 - x0) as f32, (oy + y1 - y0) as f32);
            let gap = (0.2 * s) as f32;
            let len = (0.9 * s) as f32;
            let black = Luma([0u8]);
            for &(cx, cy, dx, dy) in &[
                (l, t, -1.0f32, -1.0f32),
                (r, t, 1.0, -1.0),
                (l, b, -1.0, 1.0),
                (r, b, 1.0, 1.0),
            ] {
                for w in 0..3 {
                    let w = w as f32;
                    draw_line_segment_mut(
                        &mut page,
                        (cx + dx * gap, cy + w),
                        (cx + dx * (gap + len), cy + w),
                        black,
                    );
                    draw_line_segment_mut(
                        &mut page,
                        (cx + w, cy + dy * gap),
                        (cx + w, cy + dy * (gap + len)),
                        black,
                    );
                }
            }
            if let Some(font) = font() {
                let n = row * cols + col + 1;
                let label = format!(
                    "{}: page {n} of {total}, row {}, column {} - print at 100 %, cut along the marks",
                    map.name,
                    row + 1,
                    col + 1
                );
                let scale = (0.45 * s) as f32;
                draw_text_mut(
                    &mut page,
                    Luma([90]),
                    (ox as f64 + 0.3 * s) as i32,
                    (0.5 * s) as i32,
                    scale,
                    font,
                    &label,
                );
            }
            pages.push(Page {
                row: row + 1,
                column: col + 1,
                image: page,
            });
        }
    }
    Ok(pages)
}

/// The print as one PDF: every page of [`print_pages`] as a deflated grey raster, sized in
/// points so that the PDF prints at true scale at 100 %.
///
/// # Errors
/// As [`print_pages`].
pub fn print_pdf(map: &Map, dpi: f64, paper: Paper) -> Result<Vec<u8>, RenderError> {
    use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref};
    let pages = print_pages(map, dpi, paper)?;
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
    let image_name = Name(b"Map");
    for (i, page) in pages.iter().enumerate() {
        let (page_id, content_id, image_id) = ids(i);
        let (w, h) = (page.image.width(), page.image.height());
        // Points are 1/72 inch; the raster has `dpi` pixels per inch.
        let (w_pt, h_pt) = (
            (f64::from(w) / dpi * 72.0) as f32,
            (f64::from(h) / dpi * 72.0) as f32,
        );
        let mut p = pdf.page(page_id);
        p.media_box(Rect::new(0.0, 0.0, w_pt, h_pt));
        p.parent(tree);
        p.contents(content_id);
        p.resources().x_objects().pair(image_name, image_id);
        p.finish();
        let deflated = miniz_oxide::deflate::compress_to_vec_zlib(page.image.as_raw(), 6);
        let mut image = pdf.image_xobject(image_id, &deflated);
        image.filter(Filter::FlateDecode);
        image.width(w as i32);
        image.height(h as i32);
        image.color_space().device_gray();
        image.bits_per_component(8);
        image.finish();
        let mut content = Content::new();
        content.save_state();
        content.transform([w_pt, 0.0, 0.0, h_pt, 0.0, 0.0]);
        content.x_object(image_name);
        content.restore_state();
        pdf.stream(content_id, &content.finish());
    }
    Ok(pdf.finish())
}

/// A page as PNG bytes with its dpi recorded.
///
/// # Errors
/// [`RenderError::Encode`].
pub fn page_png(page: &Page, dpi: f64) -> Result<Vec<u8>, RenderError> {
    encode_png(
        page.image.as_raw(),
        page.image.width(),
        page.image.height(),
        image::ColorType::L8,
        Some(dpi),
    )
}

/// PNG bytes of raw 8-bit pixels, with a pHYs chunk (pixels per metre) when `dpi` is given,
/// so that printing at 100 % gives true centimetres.
pub(crate) fn encode_png(
    raw: &[u8],
    w: u32,
    h: u32,
    colour: image::ColorType,
    dpi: Option<f64>,
) -> Result<Vec<u8>, RenderError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(if colour == image::ColorType::L8 {
        png::ColorType::Grayscale
    } else {
        png::ColorType::Rgb
    });
    encoder.set_depth(png::BitDepth::Eight);
    if let Some(dpi) = dpi {
        let ppm = (dpi / 0.0254).round() as u32;
        encoder.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(raw)?;
    writer.finish()?;
    Ok(out)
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
        let m = (PAGE_MARGIN_CM * s).round() as u32;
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
