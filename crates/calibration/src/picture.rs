//! The strip's picture: [`Strip::render_png`] for the printer (true to scale, with labels, the
//! arrow and a 10 cm scale bar) and [`Strip::ground_png`] for the simulator's ground (the same
//! drawing without the labels). A pixel is painted when its centre lies in a shape, with the
//! same half-open test as [`Strip::is_dark`], so the picture is dark exactly where the fits
//! expect it.

use crate::CalibrationError;
use crate::strip::{Rect, Strip, sensor_circle_radius_cm};

impl Strip {
    /// The printable strip as a PNG at `dpi` (300 for a printer), true to scale: the image is
    /// exactly the strip's size at that resolution and says so in its `pHYs` chunk, so that
    /// "print at 100 %" gives a strip of the stated size.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not [`validate`](Self::validate) or a
    /// `dpi` outside 30..=1200.
    pub fn render_png(&self, dpi: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(30.0..=1200.0).contains(&dpi) {
            return Err(CalibrationError::Invalid(format!(
                "dpi must be within 30..=1200, not {dpi}"
            )));
        }
        let ppc = dpi / 2.54;
        let paper = self.paper_rect();
        let mut canvas = Canvas::new(paper, ppc, ppc);
        self.draw(&mut canvas, true);
        Ok(canvas.into_png(ppc))
    }

    /// The strip as a ground texture for the Aseba playground: the same drawing without the
    /// labels, on white ground `margin_cm` wide all around (so that the arena's walls stay clear
    /// of the robot), at `px_per_cm` (about 20 for the simulator's sensors). The image covers
    /// [`ground_size_cm`](Self::ground_size_cm); the robot starts at
    /// [`ground_start_cm`](Self::ground_start_cm) facing +x. Row 0 is the top (the largest y),
    /// as the playground expects.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not validate, a negative margin or a
    /// resolution outside 2..=100 px/cm.
    pub fn ground_png(&self, px_per_cm: f64, margin_cm: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(2.0..=100.0).contains(&px_per_cm) || !(0.0..=500.0).contains(&margin_cm) {
            return Err(CalibrationError::Invalid(format!(
                "ground texture: px_per_cm must be within 2..=100 and margin_cm within 0..=500, not {px_per_cm} and {margin_cm}"
            )));
        }
        let p = self.paper_rect();
        let area = Rect {
            x0: p.x0 - margin_cm,
            x1: p.x1 + margin_cm,
            y0: p.y0 - margin_cm,
            y1: p.y1 + margin_cm,
        };
        // Whole pixels that cover the area exactly (pixels a hair off square).
        let w = ((area.x1 - area.x0) * px_per_cm).round().max(1.0);
        let h = ((area.y1 - area.y0) * px_per_cm).round().max(1.0);
        let mut canvas = Canvas::new(area, w / (area.x1 - area.x0), h / (area.y1 - area.y0));
        self.draw(&mut canvas, false);
        Ok(canvas.into_png(px_per_cm))
    }

    /// Draws the strip; `labels` adds the text, the arrow and the scale bar.
    fn draw(&self, c: &mut Canvas, labels: bool) {
        const GUIDE: u8 = 150;
        const LINE: f64 = 0.05;
        let p = self.paper_rect();
        let r = sensor_circle_radius_cm();
        // Outline of the paper, to cut along and to measure.
        c.fill(
            Rect {
                x1: p.x0 + LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                x0: p.x1 - LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                y1: p.y0 + LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                y0: p.y1 - LINE,
                ..p
            },
            GUIDE,
        );
        // Start line, thin grey across the strip; black ticks at its ends, beyond the spin circle.
        c.fill(
            Rect {
                x0: -LINE / 2.0,
                x1: LINE / 2.0,
                ..p
            },
            GUIDE,
        );
        let tick = (p.y1 - (r + 1.3)).clamp(0.0, 0.5);
        for (y0, y1) in [(p.y1 - tick, p.y1), (p.y0, p.y0 + tick)] {
            c.fill(
                Rect {
                    x0: -0.1,
                    x1: 0.1,
                    y0,
                    y1,
                },
                0,
            );
        }
        // Dashed centre line.
        let mut x = p.x0 + 0.5;
        while x < p.x1 - 0.5 {
            c.fill(
                Rect {
                    x0: x,
                    x1: (x + 0.6).min(p.x1 - 0.5),
                    y0: -LINE / 2.0,
                    y1: LINE / 2.0,
                },
                GUIDE,
            );
            x += 1.0;
        }
        // What the sensors see.
        c.fill(self.turn_mark_rect(), 0);
        for i in 0..self.bars.len() {
            c.fill(self.bar_rect(i), 0);
        }
        if labels {
            self.draw_labels(c);
        }
    }

    fn draw_labels(&self, c: &mut Canvas) {
        let p = self.paper_rect();
        // The arrow, inside the disc the sensors never visit (radius < 5 cm around the start).
        c.fill(
            Rect {
                x0: -3.5,
                x1: 2.2,
                y0: -0.2,
                y1: 0.2,
            },
            0,
        );
        c.fill_where(
            Rect {
                x0: 2.0,
                x1: 4.2,
                y0: -1.1,
                y1: 1.1,
            },
            |x, y| y.abs() <= (4.2 - x) * 0.5,
            0,
        );
        c.text(-3.5, -0.8, 0.07, "START");
        // Text and the scale bar, above and below the bars' band, clear of the spin circle.
        let left = self.bars[0].x_cm - 1.0;
        let big = 0.08;
        let small = 0.05;
        let mut y = p.y1 - 0.35;
        c.text(left, y, big, "HPL CALIBRATION STRIP");
        y -= 7.0 * big + 0.3;
        c.text(
            left,
            y,
            small,
            &format!(
                "PRINT AT 100 % (NO FIT TO PAGE): THIS STRIP IS {} X {} CM.",
                cm(self.length_cm()),
                cm(self.height_cm)
            ),
        );
        y -= 7.0 * small + 0.25;
        c.text(
            left,
            y,
            small,
            "CHECK WITH A RULER THAT THE SCALE BAR BELOW IS 10 CM LONG.",
        );
        // Scale bar: 10 cm, a tick every centimetre.
        let top = -self.bar_length_cm / 2.0 - 0.6;
        c.fill(
            Rect {
                x0: left,
                x1: left + 10.0,
                y0: top - 0.15,
                y1: top,
            },
            0,
        );
        for i in 0..=10 {
            let x = left + f64::from(i);
            let long = if i % 5 == 0 { 0.45 } else { 0.3 };
            c.fill(
                Rect {
                    x0: x - 0.02,
                    x1: x + 0.02,
                    y0: top - long,
                    y1: top,
                },
                0,
            );
        }
        c.text(left + 10.4, top + 0.05, small, "10 CM");
        let mut y = top - 0.75;
        c.text(
            left,
            y,
            small,
            "PUT THE ROBOT'S WHEEL AXLE ON THE START LINE (LEFT), CENTRED,",
        );
        y -= 7.0 * small + 0.25;
        c.text(
            left,
            y,
            small,
            "FACING THE ARROW. KEEP THE BLACK MARKS UNCOVERED, THE PAPER FLAT.",
        );
    }
}

/// A length in cm for a label: "40", or "40.5".
fn cm(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// A grey image over an area of strip coordinates; a pixel is painted when its centre lies in
/// the shape (the same half-open test as [`Strip::is_dark`]).
struct Canvas {
    img: image::GrayImage,
    area: Rect,
    ppc_x: f64,
    ppc_y: f64,
}

impl Canvas {
    fn new(area: Rect, ppc_x: f64, ppc_y: f64) -> Canvas {
        let w = ((area.x1 - area.x0) * ppc_x).round().max(1.0) as u32;
        let h = ((area.y1 - area.y0) * ppc_y).round().max(1.0) as u32;
        Canvas {
            img: image::GrayImage::from_pixel(w, h, image::Luma([255])),
            area,
            ppc_x,
            ppc_y,
        }
    }

    /// The strip coordinates of the centre of pixel (column, row).
    fn centre(&self, col: u32, row: u32) -> (f64, f64) {
        (
            self.area.x0 + (f64::from(col) + 0.5) / self.ppc_x,
            self.area.y1 - (f64::from(row) + 0.5) / self.ppc_y,
        )
    }

    fn fill(&mut self, rect: Rect, value: u8) {
        self.fill_where(rect, |_, _| true, value);
    }

    /// Paints the pixels whose centre lies in `rect` and satisfies `inside`.
    fn fill_where(&mut self, rect: Rect, inside: impl Fn(f64, f64) -> bool, value: u8) {
        let (w, h) = self.img.dimensions();
        let col = |x: f64| ((x - self.area.x0) * self.ppc_x).floor();
        let row = |y: f64| ((self.area.y1 - y) * self.ppc_y).floor();
        let c0 = (col(rect.x0) - 1.0).clamp(0.0, f64::from(w)) as u32;
        let c1 = (col(rect.x1) + 2.0).clamp(0.0, f64::from(w)) as u32;
        let r0 = (row(rect.y1) - 1.0).clamp(0.0, f64::from(h)) as u32;
        let r1 = (row(rect.y0) + 2.0).clamp(0.0, f64::from(h)) as u32;
        for r in r0..r1 {
            for c in c0..c1 {
                let (x, y) = self.centre(c, r);
                if rect.contains(x, y) && inside(x, y) {
                    self.img.put_pixel(c, r, image::Luma([value]));
                }
            }
        }
    }

    /// Black text in the 5 × 7 font, `px` cm per font pixel, the top-left corner at (x, y).
    fn text(&mut self, x: f64, y: f64, px: f64, text: &str) {
        for (i, ch) in text.chars().enumerate() {
            let rows = glyph(ch);
            let gx = x + (6 * i) as f64 * px;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        let x0 = gx + f64::from(col) * px;
                        let y1 = y - r as f64 * px;
                        self.fill(
                            Rect {
                                x0,
                                x1: x0 + px,
                                y0: y1 - px,
                                y1,
                            },
                            0,
                        );
                    }
                }
            }
        }
    }

    /// The PNG, with a `pHYs` chunk saying `ppc` pixels per centimetre.
    fn into_png(self, ppc: f64) -> Vec<u8> {
        let ppm = (ppc * 100.0).round() as u32;
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, self.img.width(), self.img.height());
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
        let mut writer = encoder
            .write_header()
            .expect("encoding a PNG into memory does not fail");
        writer
            .write_image_data(self.img.as_raw())
            .and_then(|()| writer.finish())
            .expect("encoding a PNG into memory does not fail");
        out
    }
}

/// The 5 × 7 glyph of a character (rows top to bottom, bit 4 the leftmost column); lower case
/// prints as upper case, unknown characters as '?'.
fn glyph(ch: char) -> [u8; 7] {
    match ch.to_ascii_uppercase() {
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        ' ' => [0; 7],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        ',' => [0, 0, 0, 0, 0x0C, 0x04, 0x08],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        ':' => [0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        '\'' => [0x0C, 0x04, 0x08, 0, 0, 0, 0],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '+' => [0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0],
        '=' => [0, 0, 0x1F, 0, 0x1F, 0, 0],
        _ => [0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strip::GROUND_SENSOR_SIDE_CM;

    fn decode(png: &[u8]) -> image::GrayImage {
        image::load_from_memory(png).unwrap().to_luma8()
    }

    #[test]
    fn the_printed_strip_is_true_to_scale_and_says_so() {
        let s = Strip::default();
        let png = s.render_png(150.0).unwrap();
        let img = decode(&png);
        let ppc: f64 = 150.0 / 2.54;
        assert_eq!(img.width(), (40.0 * ppc).round() as u32);
        assert_eq!(img.height(), (18.0 * ppc).round() as u32);
        // pHYs: 5906 px/m on both axes, unit metre (the decoder above checked the CRCs).
        let at = png.windows(4).position(|w| w == b"pHYs").unwrap();
        assert_eq!(
            u32::from_be_bytes(png[at + 4..at + 8].try_into().unwrap()),
            5906
        );
        assert_eq!(
            u32::from_be_bytes(png[at + 8..at + 12].try_into().unwrap()),
            5906
        );
        assert_eq!(png[at + 12], 1);
        // The 10 cm scale bar is 10 cm of pixels: find its row and measure it.
        let px = |x: f64, y: f64| {
            let c = ((x + s.behind_cm) * ppc) as u32;
            let r = ((s.height_cm / 2.0 - y) * ppc) as u32;
            img.get_pixel(c, r).0[0]
        };
        let y = -s.bar_length_cm / 2.0 - 0.67;
        let row: Vec<bool> = (0..img.width())
            .map(|c| img.get_pixel(c, ((s.height_cm / 2.0 - y) * ppc) as u32).0[0] < 128)
            .collect();
        let first = row.iter().position(|&d| d).unwrap();
        let run = row[first..].iter().take_while(|&&d| d).count();
        let length_cm = run as f64 / ppc;
        assert!((length_cm - 10.04).abs() < 0.05, "{length_cm}");
        // A bar, the mark, the white between bars, a grey guide.
        assert_eq!(px(10.7, 0.0), 0);
        assert_eq!(px(0.0, 7.3), 0);
        assert_eq!(px(12.0, 2.0), 255);
        assert_eq!(px(0.0, -3.0), 150);
    }

    /// Where the sensors can pass (the drive's band, the spin ring), the print is black exactly
    /// where `is_dark` says, and no darker than light grey elsewhere: no label can fool them.
    #[test]
    fn labels_and_guides_stay_out_of_the_sensors_way() {
        let s = Strip::default();
        let ppc: f64 = 100.0 / 2.54;
        let img = decode(&s.render_png(100.0).unwrap());
        let r = sensor_circle_radius_cm();
        let mut checked = 0;
        for (c, row, px) in img.enumerate_pixels() {
            let x = (f64::from(c) + 0.5) / ppc - s.behind_cm;
            let y = s.height_cm / 2.0 - (f64::from(row) + 0.5) / ppc;
            let d = x.hypot(y);
            let on_drive = x > 5.0 && y.abs() < GROUND_SENSOR_SIDE_CM + 2.5;
            let on_ring = (d - r).abs() < 1.25;
            if on_drive || on_ring {
                checked += 1;
                let v = px.0[0];
                if s.is_dark(x, y) {
                    assert_eq!(v, 0, "({x:.2}, {y:.2})");
                } else {
                    assert!(v >= 150, "({x:.2}, {y:.2}) is {v}");
                }
            }
        }
        assert!(checked > 100_000);
    }

    #[test]
    fn the_ground_texture_is_the_strip_on_a_margin() {
        let s = Strip::default();
        let img = decode(&s.ground_png(10.0, 10.0).unwrap());
        assert_eq!((img.width(), img.height()), (600, 380));
        assert_eq!(s.ground_size_cm(10.0), (60.0, 38.0));
        let (sx, sy) = s.ground_start_cm(10.0);
        assert_eq!((sx, sy), (19.0, 19.0));
        // The first bar, 10.7 cm ahead of the start, in image rows counted from the top.
        let at = |x: f64, y: f64| {
            img.get_pixel((x * 10.0) as u32, ((38.0 - y) * 10.0) as u32)
                .0[0]
        };
        assert_eq!(at(sx + 10.7, sy), 0);
        assert_eq!(
            at(sx, sy + 7.29),
            0,
            "the turn mark is to the robot's left (up)"
        );
        assert_eq!(
            at(sx + 12.0, sy + 7.0),
            255,
            "no labels on the ground texture"
        );
        assert_eq!(at(3.0, 3.0), 255);
    }
}
