//! A picture drawn in real units: cm from the top-left corner, y down, at a resolution in
//! px/cm, so that what is drawn 2 cm wide prints 2 cm wide.
//!
//! Points are placed on the pixel grid as `(cm × px/cm)` in `f32` (lines) or rounded to whole
//! pixels (circles, text); filled shapes paint every pixel whose centre lies inside them.

use crate::font::capitals;
use crate::{PrintError, PrintPixel, check_size, font};
use ab_glyph::{Font, ScaleFont};
use image::ImageBuffer;
use imageproc::drawing::{
    draw_filled_circle_mut, draw_hollow_circle_mut, draw_line_segment_mut, draw_text_mut, text_size,
};

/// A rectangle on a canvas, cm from its top-left corner; half-open: `x0 ≤ x < x1`,
/// `y0 ≤ y < y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl Rect {
    /// The rectangle with its top-left corner at (`x`, `y`), `w` wide and `h` high.
    pub fn new(x: f64, y: f64, w: f64, h: f64) -> Rect {
        Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// Width, cm.
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height, cm.
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// Whether (`x`, `y`) lies inside (left and top edges included, right and bottom not).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.x0 <= x && x < self.x1 && self.y0 <= y && y < self.y1
    }
}

/// Length of a crop mark, cm.
const CROP_MARK_CM: f64 = 0.9;
/// Gap between a crop mark and the corner it marks, cm.
const CROP_MARK_GAP_CM: f64 = 0.2;
/// Thickness of a crop mark, px.
const CROP_MARK_PX: u32 = 3;

/// An image drawn in cm at a resolution (see the module docs).
#[derive(Debug, Clone)]
pub struct Canvas<P: PrintPixel> {
    image: ImageBuffer<P, Vec<u8>>,
    px_per_cm: f64,
}

impl<P: PrintPixel> Canvas<P> {
    /// A canvas of `width_cm` × `height_cm` (whole pixels, at least one) at `px_per_cm`, filled
    /// with `background`.
    ///
    /// # Errors
    /// [`PrintError::BadSize`], [`PrintError::BadResolution`] or [`PrintError::TooLarge`].
    pub fn new(
        width_cm: f64,
        height_cm: f64,
        px_per_cm: f64,
        background: P,
    ) -> Result<Canvas<P>, PrintError> {
        for side in [width_cm, height_cm] {
            if !(side.is_finite() && side > 0.0) {
                return Err(PrintError::BadSize(side));
            }
        }
        check_size(width_cm, height_cm, px_per_cm)?;
        let w = (width_cm * px_per_cm).round().max(1.0) as u32;
        let h = (height_cm * px_per_cm).round().max(1.0) as u32;
        Ok(Canvas {
            image: ImageBuffer::from_pixel(w, h, background),
            px_per_cm,
        })
    }

    /// As [`new`](Self::new), at `dpi` dots per inch.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn at_dpi(
        width_cm: f64,
        height_cm: f64,
        dpi: f64,
        background: P,
    ) -> Result<Canvas<P>, PrintError> {
        Canvas::new(width_cm, height_cm, dpi / 2.54, background)
    }

    /// A canvas on an existing image whose pixels are `px_per_cm` to the cm.
    ///
    /// # Errors
    /// [`PrintError::BadResolution`].
    pub fn from_image(
        image: ImageBuffer<P, Vec<u8>>,
        px_per_cm: f64,
    ) -> Result<Canvas<P>, PrintError> {
        if !(px_per_cm.is_finite() && px_per_cm > 0.0) {
            return Err(PrintError::BadResolution(px_per_cm));
        }
        Ok(Canvas { image, px_per_cm })
    }

    /// Resolution, px/cm.
    pub fn px_per_cm(&self) -> f64 {
        self.px_per_cm
    }

    /// Resolution, dots per inch.
    pub fn dpi(&self) -> f64 {
        self.px_per_cm * 2.54
    }

    /// Width and height, cm (whole pixels).
    pub fn size_cm(&self) -> (f64, f64) {
        (
            f64::from(self.image.width()) / self.px_per_cm,
            f64::from(self.image.height()) / self.px_per_cm,
        )
    }

    /// A length in cm as pixels.
    pub fn px(&self, cm: f64) -> f32 {
        (cm * self.px_per_cm) as f32
    }

    /// A point in cm as a position on the pixel grid.
    pub fn point(&self, (x, y): (f64, f64)) -> (f32, f32) {
        (self.px(x), self.px(y))
    }

    /// A point in cm as the nearest whole pixel.
    pub fn pixel(&self, at: (f64, f64)) -> (i32, i32) {
        let (x, y) = self.point(at);
        (x.round() as i32, y.round() as i32)
    }

    /// A one-pixel line from `from` to `to`, drawn once for every offset (px) of `brush`:
    /// `&[(0.0, 0.0)]` is a hairline, `&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]` a line
    /// two pixels thick.
    pub fn line(&mut self, from: (f64, f64), to: (f64, f64), brush: &[(f32, f32)], colour: P) {
        let (a, b) = (self.point(from), self.point(to));
        for &(dx, dy) in brush {
            draw_line_segment_mut(
                &mut self.image,
                (a.0 + dx, a.1 + dy),
                (b.0 + dx, b.1 + dy),
                colour,
            );
        }
    }

    /// A ring round `centre`: circles of `radius_cm` (in whole pixels) and the next
    /// `width_px − 1` pixels out.
    pub fn ring(&mut self, centre: (f64, f64), radius_cm: f64, width_px: u32, colour: P) {
        let c = self.pixel(centre);
        let r = (radius_cm * self.px_per_cm).round() as i32;
        for k in 0..width_px as i32 {
            draw_hollow_circle_mut(&mut self.image, c, r + k, colour);
        }
    }

    /// A filled disc of `radius_cm` (in whole pixels) round `centre`.
    pub fn disc(&mut self, centre: (f64, f64), radius_cm: f64, colour: P) {
        let c = self.pixel(centre);
        let r = (radius_cm * self.px_per_cm).round() as i32;
        draw_filled_circle_mut(&mut self.image, c, r, colour);
    }

    /// Paints the pixels whose centre lies in `rect`.
    pub fn fill_rect(&mut self, rect: Rect, colour: P) {
        self.fill_where(rect, |_, _| true, colour);
    }

    /// Paints the pixels whose centre lies in `bounds` and satisfies `inside` (given the
    /// centre in cm): any shape within a rectangle.
    pub fn fill_where(&mut self, bounds: Rect, inside: impl Fn(f64, f64) -> bool, colour: P) {
        let s = self.px_per_cm;
        let (w, h) = (
            f64::from(self.image.width()),
            f64::from(self.image.height()),
        );
        // Every pixel that can have its centre inside, and a pixel more on each side.
        let first = |cm: f64, len: f64| ((cm * s).floor() - 1.0).clamp(0.0, len) as u32;
        let last = |cm: f64, len: f64| ((cm * s).floor() + 2.0).clamp(0.0, len) as u32;
        for row in first(bounds.y0, h)..last(bounds.y1, h) {
            let y = (f64::from(row) + 0.5) / s;
            for col in first(bounds.x0, w)..last(bounds.x1, w) {
                let x = (f64::from(col) + 0.5) / s;
                if bounds.contains(x, y) && inside(x, y) {
                    self.image.put_pixel(col, row, colour);
                }
            }
        }
    }

    /// Text of `size_cm` (its em height) with its top-left corner at `top_left`, on one line.
    pub fn text(&mut self, top_left: (f64, f64), size_cm: f64, text: &str, colour: P) {
        let (x, y) = self.pixel(top_left);
        self.text_px(x, y, self.px(size_cm), text, colour);
    }

    /// Text sized and placed by its capital letters, on one line: capitals `cap_height_cm`
    /// tall with their top at `top_left`, as a label is laid out on paper (the font's own
    /// space above the capitals left out).
    pub fn text_caps(&mut self, top_left: (f64, f64), cap_height_cm: f64, text: &str, colour: P) {
        let (top, height) = capitals();
        let size_cm = cap_height_cm / height;
        self.text(
            (top_left.0, top_left.1 - top * size_cm),
            size_cm,
            text,
            colour,
        );
    }

    /// Text of `size_cm` standing on `bottom_left`: its em box ends there.
    pub fn text_above(&mut self, bottom_left: (f64, f64), size_cm: f64, text: &str, colour: P) {
        let (x, y) = self.pixel(bottom_left);
        let top = y - (size_cm * self.px_per_cm) as i32;
        self.text_px(x, top, self.px(size_cm), text, colour);
    }

    /// Width and height in cm of `text` at `size_cm` on one line, as [`text`](Self::text)
    /// draws it.
    pub fn text_size_cm(&self, size_cm: f64, text: &str) -> (f64, f64) {
        let (w, h) = text_size(self.px(size_cm), font(), text);
        (f64::from(w) / self.px_per_cm, f64::from(h) / self.px_per_cm)
    }

    /// `text` at `size_cm`, wrapped at spaces to the width of `rect` from its top-left corner,
    /// a line break in `text` starting a new line. Returns the number of lines.
    ///
    /// # Errors
    /// [`PrintError::TextDoesNotFit`] when a word is wider than the box or the lines are
    /// higher than it; nothing is drawn then.
    pub fn text_in_box(
        &mut self,
        rect: Rect,
        size_cm: f64,
        text: &str,
        colour: P,
    ) -> Result<usize, PrintError> {
        let scale = self.px(size_cm);
        let width_px = rect.width() * self.px_per_cm;
        let fits = |line: &str| f64::from(text_size(scale, font(), line).0) <= width_px;
        let too_big = || PrintError::TextDoesNotFit {
            text: text.to_string(),
            w_cm: rect.width(),
            h_cm: rect.height(),
            size_cm,
        };
        let lines = crate::drawing::wrap_where(text, fits).ok_or_else(too_big)?;
        let scaled = font().as_scaled(scale);
        let step = f64::from(scaled.height() + scaled.line_gap());
        let ink = f64::from(scaled.height().ceil());
        let height_px = rect.height() * self.px_per_cm;
        if (lines.len() as f64 - 1.0) * step + ink > height_px {
            return Err(too_big());
        }
        let (x, y) = self.pixel((rect.x0, rect.y0));
        for (i, line) in lines.iter().enumerate() {
            let top = y + (i as f64 * step).round() as i32;
            self.text_px(x, top, scale, line, colour);
        }
        Ok(lines.len())
    }

    /// Crop marks at the four corners of `rect`: short lines in the margin continuing its
    /// edges, clear of the corner, so that the paper is trimmed along `rect`. Each mark is
    /// 0.9 cm long, starts 0.2 cm from its corner and is 3 px thick, thickened right and down
    /// from the edge it continues.
    pub fn crop_marks(&mut self, rect: Rect, colour: P) {
        let (l, t) = self.point((rect.x0, rect.y0));
        let (r, b) = self.point((rect.x1, rect.y1));
        crop_marks_px(&mut self.image, (l, t, r, b), self.px_per_cm, colour);
    }

    /// The pixels.
    pub fn image(&self) -> &ImageBuffer<P, Vec<u8>> {
        &self.image
    }

    /// The pixels, to draw on directly.
    pub fn image_mut(&mut self) -> &mut ImageBuffer<P, Vec<u8>> {
        &mut self.image
    }

    /// The pixels, giving up the canvas.
    pub fn into_image(self) -> ImageBuffer<P, Vec<u8>> {
        self.image
    }

    /// PNG bytes that say the canvas's resolution (see [`crate::png::encode`]).
    ///
    /// # Errors
    /// [`PrintError::Encode`].
    pub fn to_png(&self) -> Result<Vec<u8>, PrintError> {
        crate::png::encode(&self.image, Some(self.dpi()))
    }

    fn text_px(&mut self, x: i32, y: i32, scale: f32, text: &str, colour: P) {
        draw_text_mut(&mut self.image, colour, x, y, scale, font(), text);
    }
}

/// Crop marks round the pixel rectangle `(left, top, right, bottom)` (see
/// [`Canvas::crop_marks`]).
pub(crate) fn crop_marks_px<P: PrintPixel>(
    image: &mut ImageBuffer<P, Vec<u8>>,
    (l, t, r, b): (f32, f32, f32, f32),
    px_per_cm: f64,
    colour: P,
) {
    let gap = (CROP_MARK_GAP_CM * px_per_cm) as f32;
    let len = (CROP_MARK_CM * px_per_cm) as f32;
    for &(cx, cy, dx, dy) in &[
        (l, t, -1.0f32, -1.0f32),
        (r, t, 1.0, -1.0),
        (l, b, -1.0, 1.0),
        (r, b, 1.0, 1.0),
    ] {
        for w in 0..CROP_MARK_PX {
            let w = w as f32;
            draw_line_segment_mut(
                image,
                (cx + dx * gap, cy + w),
                (cx + dx * (gap + len), cy + w),
                colour,
            );
            draw_line_segment_mut(
                image,
                (cx + w, cy + dy * gap),
                (cx + w, cy + dy * (gap + len)),
                colour,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma};

    const WHITE: Luma<u8> = Luma([255]);
    const BLACK: Luma<u8> = Luma([0]);

    fn blank(w_cm: f64, h_cm: f64, px_per_cm: f64) -> Canvas<Luma<u8>> {
        Canvas::new(w_cm, h_cm, px_per_cm, WHITE).unwrap()
    }

    fn dark(img: &GrayImage) -> Vec<(u32, u32)> {
        img.enumerate_pixels()
            .filter(|(_, _, p)| p.0[0] < 128)
            .map(|(x, y, _)| (x, y))
            .collect()
    }

    /// The box of the dark pixels: `(x0, y0, x1, y1)`, all inclusive.
    fn ink_box(img: &GrayImage) -> (u32, u32, u32, u32) {
        let ink = dark(img);
        assert!(!ink.is_empty(), "nothing is drawn");
        let xs = || ink.iter().map(|p| p.0);
        let ys = || ink.iter().map(|p| p.1);
        let (x0, x1) = (xs().min().unwrap(), xs().max().unwrap());
        let (y0, y1) = (ys().min().unwrap(), ys().max().unwrap());
        (x0, y0, x1, y1)
    }

    #[test]
    fn a_canvas_is_its_size_in_whole_pixels() {
        // A4 at 300 dpi: 2480 × 3508 px.
        let c = Canvas::at_dpi(21.0, 29.7, 300.0, WHITE).unwrap();
        assert_eq!(c.image().dimensions(), (2480, 3508));
        assert!((c.dpi() - 300.0).abs() < 1e-9);
        let (w, h) = c.size_cm();
        assert!((w - 21.0).abs() < 0.5 / c.px_per_cm() && (h - 29.7).abs() < 0.5 / c.px_per_cm());
        assert!(matches!(
            Canvas::new(0.0, 1.0, 10.0, WHITE),
            Err(PrintError::BadSize(_))
        ));
        assert!(matches!(
            Canvas::new(1.0, 1.0, -3.0, WHITE),
            Err(PrintError::BadResolution(_))
        ));
        assert!(matches!(
            Canvas::new(500.0, 1.0, 100.0, WHITE),
            Err(PrintError::TooLarge { .. })
        ));
        assert!(matches!(
            Canvas::from_image(GrayImage::new(3, 3), 0.0),
            Err(PrintError::BadResolution(_))
        ));
    }

    #[test]
    fn filled_shapes_paint_exactly_the_pixels_whose_centre_is_inside() {
        // Rectangles at awkward resolutions, some off the canvas, against the definition
        // checked at every pixel.
        let mut seed = 0x2545_f491_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 10_000) as f64 / 10_000.0
        };
        for _ in 0..200 {
            let s = 3.0 + 20.0 * next();
            let mut c = blank(4.0, 3.0, s);
            let rect = Rect::new(
                6.0 * next() - 1.0,
                5.0 * next() - 1.0,
                3.0 * next(),
                2.0 * next(),
            );
            let disc = |x: f64, y: f64| (x - 2.0).powi(2) + (y - 1.5).powi(2) < 1.0;
            c.fill_where(rect, disc, BLACK);
            for (x, y, p) in c.image().enumerate_pixels() {
                let (cx, cy) = ((f64::from(x) + 0.5) / s, (f64::from(y) + 0.5) / s);
                let want = rect.contains(cx, cy) && disc(cx, cy);
                assert_eq!(p.0[0] == 0, want, "pixel ({x}, {y}) at {s} px/cm, {rect:?}");
            }
        }
        // A 1 × 0.5 cm rectangle at 10 px/cm is 10 × 5 pixels.
        let mut c = blank(3.0, 3.0, 10.0);
        c.fill_rect(Rect::new(1.0, 1.0, 1.0, 0.5), BLACK);
        let painted = dark(c.image());
        assert_eq!(painted.len(), 50);
        assert_eq!(painted[0], (10, 10));
        assert_eq!(painted[49], (19, 14));
    }

    #[test]
    fn lines_rings_and_discs_land_where_the_cm_say() {
        let mut c = blank(3.0, 2.0, 10.0);
        c.line((0.5, 1.0), (2.5, 1.0), &[(0.0, 0.0)], BLACK);
        assert_eq!(
            dark(c.image()),
            (5..=25).map(|x| (x, 10)).collect::<Vec<_>>()
        );
        let mut c = blank(3.0, 2.0, 10.0);
        c.line(
            (0.5, 1.0),
            (2.5, 1.0),
            &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)],
            BLACK,
        );
        let rows: Vec<u32> = dark(c.image()).iter().map(|p| p.1).collect();
        assert!(rows.iter().all(|&r| r == 10 || r == 11), "{rows:?}");
        assert_eq!(dark(c.image()).len(), 2 * 22);

        let mut c = blank(4.0, 4.0, 10.0);
        c.disc((2.0, 2.0), 1.0, BLACK);
        for (x, y) in dark(c.image()) {
            let d = (f64::from(x) - 20.0).hypot(f64::from(y) - 20.0);
            assert!(d <= 10.5, "({x}, {y})");
        }
        assert_eq!(c.image().get_pixel(20, 20).0[0], 0);
        assert_eq!(c.image().get_pixel(29, 20).0[0], 0);
        assert_eq!(c.image().get_pixel(32, 20).0[0], 255);

        let mut c = blank(4.0, 4.0, 10.0);
        c.ring((2.0, 2.0), 1.0, 2, BLACK);
        assert_eq!(c.image().get_pixel(20, 20).0[0], 255, "a ring is hollow");
        assert_eq!(c.image().get_pixel(30, 20).0[0], 0);
        assert_eq!(c.image().get_pixel(31, 20).0[0], 0);
        assert_eq!(c.image().get_pixel(32, 20).0[0], 255);
    }

    #[test]
    fn text_is_drawn_at_its_corner_and_its_size() {
        let mut c = blank(10.0, 4.0, 20.0);
        let (w, h) = c.text_size_cm(1.0, "HPL 42");
        assert!(w > 2.0 && w < 5.0 && (h - 1.0).abs() < 0.25, "{w} × {h}");
        c.text((2.0, 1.0), 1.0, "HPL 42", BLACK);
        let (x0, y0, x1, y1) = ink_box(c.image());
        assert!(x0 >= 40 && f64::from(x1) <= 40.0 + w * 20.0, "{x0}..{x1}");
        assert!(y0 >= 20 && f64::from(y1) <= 20.0 + h * 20.0, "{y0}..{y1}");

        let mut c = blank(10.0, 4.0, 20.0);
        c.text_above((2.0, 3.0), 1.0, "HPL", BLACK);
        let (_, y0, _, y1) = ink_box(c.image());
        assert!(
            y0 >= 40 && y1 < 60,
            "{y0}..{y1}: the text stands on y = 3 cm"
        );
    }

    #[test]
    fn capitals_are_drawn_at_their_height_from_their_top() {
        let mut c = blank(10.0, 4.0, 50.0);
        c.text_caps((1.0, 1.0), 1.0, "HELL", BLACK);
        let (x0, y0, _, y1) = ink_box(c.image());
        // Rows 50 to 99 at 50 px/cm, give or take the rounding of a pixel.
        assert!(
            (49..=51).contains(&y0) && (98..=100).contains(&y1),
            "{y0}..{y1}"
        );
        assert!((50..60).contains(&x0), "{x0}");
    }

    #[test]
    fn text_in_a_box_wraps_at_its_width_and_stays_inside() {
        let text = "Drive to the tree, turn left twice\nthen stop on the star";
        let rect = Rect::new(1.0, 1.0, 6.0, 5.0);
        let mut c = blank(8.0, 7.0, 30.0);
        let lines = c.text_in_box(rect, 0.6, text, BLACK).unwrap();
        // "Drive to the tree, turn left twice" is wider than 6 cm at 0.6 cm; the second
        // paragraph starts a line of its own.
        assert!(lines >= 3, "{lines}");
        for (x, y) in dark(c.image()) {
            let (cx, cy) = (f64::from(x) / 30.0, f64::from(y) / 30.0);
            assert!(
                rect.x0 - 0.05 <= cx && cx <= rect.x1 && rect.y0 <= cy && cy <= rect.y1,
                "ink at ({cx:.2}, {cy:.2}) cm"
            );
        }
        // Ink on as many separate bands of rows as there are lines.
        let mut rows: Vec<u32> = dark(c.image()).iter().map(|p| p.1).collect();
        rows.sort_unstable();
        rows.dedup();
        let bands = 1 + rows.windows(2).filter(|w| w[1] > w[0] + 1).count();
        assert_eq!(bands, lines);

        let mut c = blank(8.0, 7.0, 30.0);
        let narrow = Rect::new(1.0, 1.0, 1.0, 5.0);
        assert!(matches!(
            c.text_in_box(narrow, 0.6, "calibration", BLACK),
            Err(PrintError::TextDoesNotFit { .. })
        ));
        let low = Rect::new(1.0, 1.0, 6.0, 1.0);
        assert!(matches!(
            c.text_in_box(low, 0.6, text, BLACK),
            Err(PrintError::TextDoesNotFit { .. })
        ));
        assert!(
            dark(c.image()).is_empty(),
            "nothing is drawn when the text does not fit"
        );
    }

    #[test]
    fn crop_marks_continue_the_edges_outside_the_corners() {
        let mut c = blank(6.0, 6.0, 10.0);
        let tile = Rect::new(2.0, 2.0, 2.0, 2.0);
        c.crop_marks(tile, BLACK);
        let ink = dark(c.image());
        // Nothing inside the tile or at its corners' gap.
        assert!(
            ink.iter()
                .all(|&(x, y)| !tile.contains(f64::from(x) / 10.0, f64::from(y) / 10.0))
        );
        assert_eq!(c.image().get_pixel(19, 19).0[0], 255);
        // The top edge continued to the left (0.2 to 1.1 cm before the corner), three pixels thick.
        for y in 20..23 {
            assert_eq!(c.image().get_pixel(15, y).0[0], 0, "row {y}");
        }
        assert_eq!(c.image().get_pixel(15, 23).0[0], 255);
        // The right edge continued downwards from the bottom-right corner.
        assert_eq!(c.image().get_pixel(40, 45).0[0], 0);
        // 8 marks of 3 lines, each 10 px long (0.9 cm at 10 px/cm, both ends drawn); the marks
        // are thickened right and down, so the two at the bottom-right corner share a pixel.
        assert_eq!(ink.len(), 8 * 3 * 10 - 1);
    }

    #[test]
    fn the_png_says_the_canvas_resolution() {
        let c = Canvas::at_dpi(2.54, 2.54, 150.0, Luma([255u8])).unwrap();
        let png = c.to_png().unwrap();
        let at = png.windows(4).position(|w| w == b"pHYs").unwrap() + 4;
        let ppm = u32::from_be_bytes(png[at..at + 4].try_into().unwrap());
        assert_eq!(ppm, 5906);
        assert_eq!(image::load_from_memory(&png).unwrap().width(), 150);
    }
}
