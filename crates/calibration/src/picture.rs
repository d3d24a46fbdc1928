//! The strip's picture: [`Strip::render_png`] for the printer (true to scale, with labels, the
//! arrow and a 10 cm scale bar), drawn on `hpl-print`'s canvas, and [`Strip::ground_png`] for
//! the simulator's ground (the same marks without the labels). A pixel is painted when its
//! centre lies in a shape, with the same half-open test as [`Strip::is_dark`], so the picture
//! is dark exactly where the fits expect it.
//!
//! The ground texture is computed pixel by pixel over an [`image::GrayImage`] rather than drawn
//! on a [`Canvas`]: its pixels are a hair off square, so that whole pixels cover the playground's
//! ground exactly, and a canvas has one resolution for both axes.

use crate::CalibrationError;
use crate::strip::{Rect, Strip, sensor_circle_radius_cm};
use hpl_print::Canvas;
use image::{GrayImage, Luma};

/// Grey of the guides (outline, start line, centre line): light enough that a ground sensor
/// reads it as white.
pub(crate) const GUIDE: u8 = 150;
/// Width of the guide lines, cm.
pub(crate) const LINE_CM: f64 = 0.05;
/// Height of the title's capital letters, cm.
pub(crate) const TITLE_CAPS_CM: f64 = 0.56;
/// Height of the instructions' capital letters, cm.
pub(crate) const TEXT_CAPS_CM: f64 = 0.35;
/// Height of the capital letters of "START", under the arrow, cm.
const START_CAPS_CM: f64 = 0.49;

impl Strip {
    /// The printable strip as a PNG at `dpi` (300 for a printer), true to scale: the image is
    /// exactly the strip's size at that resolution and says so in its `pHYs` chunk, so that
    /// "print at 100 %" gives a strip of the stated size.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not [`validate`](Self::validate) or a
    /// `dpi` outside 30..=1200; [`CalibrationError::Print`] for a picture too large to draw.
    pub fn render_png(&self, dpi: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(30.0..=1200.0).contains(&dpi) {
            return Err(CalibrationError::Invalid(format!(
                "dpi must be within 30..=1200, not {dpi}"
            )));
        }
        let paper = self.paper_rect();
        let canvas = Canvas::at_dpi(paper.x1 - paper.x0, paper.y1 - paper.y0, dpi, Luma([255]))?;
        let mut page = Page { canvas, paper };
        for (rect, shade) in self.marks() {
            page.fill(rect, shade);
        }
        self.draw_labels(&mut page);
        Ok(page.canvas.to_png()?)
    }

    /// The strip as a ground texture for the Aseba playground: the same marks without the
    /// labels, on white ground `margin_cm` wide all around (so that the arena's walls stay
    /// clear of the robot), at `px_per_cm` (about 20 for the simulator's sensors). The image
    /// covers [`ground_size_cm`](Self::ground_size_cm) in whole pixels; the robot starts at
    /// [`ground_start_cm`](Self::ground_start_cm) facing +x. Row 0 is the top (the largest y),
    /// as the playground expects.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not validate, a negative margin or a
    /// resolution outside 2..=100 px/cm; [`CalibrationError::Print`] for a texture too large.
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
        let (width_cm, height_cm) = (area.x1 - area.x0, area.y1 - area.y0);
        hpl_print::check_size(width_cm, height_cm, px_per_cm)?;
        // Whole pixels that cover the area exactly.
        let w = (width_cm * px_per_cm).round().max(1.0);
        let h = (height_cm * px_per_cm).round().max(1.0);
        let (px_per_cm_x, px_per_cm_y) = (w / width_cm, h / height_cm);
        let marks = self.marks();
        let texture = GrayImage::from_fn(w as u32, h as u32, |col, row| {
            let x = area.x0 + (f64::from(col) + 0.5) / px_per_cm_x;
            let y = area.y1 - (f64::from(row) + 0.5) / px_per_cm_y;
            Luma([shade_at(&marks, x, y)])
        });
        Ok(hpl_print::png::encode(&texture, Some(px_per_cm * 2.54))?)
    }

    /// The marks both pictures share, in painting order (a later mark covers an earlier one):
    /// the paper's outline, the start line and its ticks, the dashed centre line, and what the
    /// sensors see (the turn mark and the bars).
    fn marks(&self) -> Vec<(Rect, u8)> {
        let p = self.paper_rect();
        let r = sensor_circle_radius_cm();
        let mut marks = Vec::new();
        // Outline of the paper, to cut along and to measure.
        for side in [
            Rect {
                x1: p.x0 + LINE_CM,
                ..p
            },
            Rect {
                x0: p.x1 - LINE_CM,
                ..p
            },
            Rect {
                y1: p.y0 + LINE_CM,
                ..p
            },
            Rect {
                y0: p.y1 - LINE_CM,
                ..p
            },
        ] {
            marks.push((side, GUIDE));
        }
        // Start line, thin grey across the strip; black ticks at its ends, beyond the spin circle.
        marks.push((
            Rect {
                x0: -LINE_CM / 2.0,
                x1: LINE_CM / 2.0,
                ..p
            },
            GUIDE,
        ));
        let tick = (p.y1 - (r + 1.3)).clamp(0.0, 0.5);
        for (y0, y1) in [(p.y1 - tick, p.y1), (p.y0, p.y0 + tick)] {
            marks.push((
                Rect {
                    x0: -0.1,
                    x1: 0.1,
                    y0,
                    y1,
                },
                0,
            ));
        }
        // Dashed centre line.
        let mut x = p.x0 + 0.5;
        while x < p.x1 - 0.5 {
            marks.push((
                Rect {
                    x0: x,
                    x1: (x + 0.6).min(p.x1 - 0.5),
                    y0: -LINE_CM / 2.0,
                    y1: LINE_CM / 2.0,
                },
                GUIDE,
            ));
            x += 1.0;
        }
        // What the sensors see.
        marks.push((self.turn_mark_rect(), 0));
        for i in 0..self.bars.len() {
            marks.push((self.bar_rect(i), 0));
        }
        marks
    }

    /// The arrow, the text and the scale bar of the printed strip.
    fn draw_labels(&self, page: &mut Page) {
        let p = self.paper_rect();
        // The arrow, inside the disc the sensors never visit (radius < 5 cm around the start).
        page.fill(
            Rect {
                x0: -3.5,
                x1: 2.2,
                y0: -0.2,
                y1: 0.2,
            },
            0,
        );
        page.fill_where(
            Rect {
                x0: 2.0,
                x1: 4.2,
                y0: -1.1,
                y1: 1.1,
            },
            |x, y| y.abs() <= (4.2 - x) * 0.5,
            0,
        );
        page.text(-3.5, -0.8, START_CAPS_CM, "START");
        // Text and the scale bar, above and below the bars' band, clear of the spin circle.
        let left = self.bars[0].x_cm - 1.0;
        let mut y = p.y1 - 0.35;
        page.text(left, y, TITLE_CAPS_CM, "HPL CALIBRATION STRIP");
        y -= TITLE_CAPS_CM + 0.3;
        page.text(
            left,
            y,
            TEXT_CAPS_CM,
            &format!(
                "PRINT AT 100 % (NO FIT TO PAGE): THIS STRIP IS {} × {} CM.",
                cm(self.length_cm()),
                cm(self.height_cm)
            ),
        );
        y -= TEXT_CAPS_CM + 0.25;
        page.text(
            left,
            y,
            TEXT_CAPS_CM,
            "CHECK WITH A RULER THAT THE SCALE BAR BELOW IS 10 CM LONG.",
        );
        // Scale bar: 10 cm, a tick every centimetre.
        let top = -self.bar_length_cm / 2.0 - 0.6;
        page.fill(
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
            page.fill(
                Rect {
                    x0: x - 0.02,
                    x1: x + 0.02,
                    y0: top - long,
                    y1: top,
                },
                0,
            );
        }
        page.text(left + 10.4, top + 0.05, TEXT_CAPS_CM, "10 CM");
        let mut y = top - 0.75;
        page.text(
            left,
            y,
            TEXT_CAPS_CM,
            "PUT THE ROBOT'S WHEEL AXLE ON THE START LINE (LEFT), CENTRED,",
        );
        y -= TEXT_CAPS_CM + 0.25;
        page.text(
            left,
            y,
            TEXT_CAPS_CM,
            "FACING THE ARROW. KEEP THE BLACK MARKS UNCOVERED, THE PAPER FLAT.",
        );
    }
}

/// The shade at (x, y) cm of the marks painted in order: the last one there, or white.
pub(crate) fn shade_at(marks: &[(Rect, u8)], x: f64, y: f64) -> u8 {
    marks
        .iter()
        .rev()
        .find(|(rect, _)| rect.contains(x, y))
        .map_or(255, |&(_, shade)| shade)
}

/// A length in cm for a label: "40", or "40.5".
pub(crate) fn cm(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// The printed page in strip coordinates: `hpl-print`'s canvas (cm from the paper's top-left
/// corner, y down) seen from the start line, y up.
pub(crate) struct Page {
    pub(crate) canvas: Canvas<Luma<u8>>,
    pub(crate) paper: Rect,
}

impl Page {
    pub(crate) fn fill(&mut self, rect: Rect, shade: u8) {
        self.fill_where(rect, |_, _| true, shade);
    }

    /// Paints the pixels whose centre lies in `rect` and satisfies `inside` (both in strip
    /// coordinates).
    fn fill_where(&mut self, rect: Rect, inside: impl Fn(f64, f64) -> bool, shade: u8) {
        let p = self.paper;
        // The rectangle on the canvas, a pixel larger all round: the flip turns its half-open
        // edges around, and the test in strip coordinates decides.
        let pixel = 1.0 / self.canvas.px_per_cm();
        let bounds = hpl_print::Rect {
            x0: rect.x0 - p.x0 - pixel,
            y0: p.y1 - rect.y1 - pixel,
            x1: rect.x1 - p.x0 + pixel,
            y1: p.y1 - rect.y0 + pixel,
        };
        self.canvas.fill_where(
            bounds,
            |cx, cy| {
                let (x, y) = (p.x0 + cx, p.y1 - cy);
                rect.contains(x, y) && inside(x, y)
            },
            Luma([shade]),
        );
    }

    /// Black text, its capitals `cap_height_cm` tall with their top-left corner at (x, y).
    pub(crate) fn text(&mut self, x: f64, y: f64, cap_height_cm: f64, text: &str) {
        let p = self.paper;
        self.canvas
            .text_caps((x - p.x0, p.y1 - y), cap_height_cm, text, Luma([0]));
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

    #[test]
    fn the_labels_are_set_at_their_size_where_they_belong() {
        let s = Strip::default();
        let ppc: f64 = 300.0 / 2.54;
        let img = decode(&s.render_png(300.0).unwrap());
        // The title's ink, in the band above the first line of instructions.
        let (mut cols, mut rows) = (Vec::new(), Vec::new());
        for (c, r, px) in img.enumerate_pixels() {
            let x = (f64::from(c) + 0.5) / ppc - s.behind_cm;
            let y = s.height_cm / 2.0 - (f64::from(r) + 0.5) / ppc;
            if px.0[0] < 128 && (7.9..8.8).contains(&y) && (8.0..30.0).contains(&x) {
                cols.push(x);
                rows.push(y);
            }
        }
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (top, height) = (max(&rows), max(&rows) - min(&rows));
        assert!(
            (top - 8.65).abs() < 0.03,
            "the title's capitals start at {top:.3} cm"
        );
        assert!(
            (height - TITLE_CAPS_CM).abs() < 0.03,
            "they are {height:.3} cm tall"
        );
        // "HPL CALIBRATION STRIP": 21 characters from the bars' left, about 10 cm.
        let (left, right) = (min(&cols), max(&cols));
        assert!(
            (left - 9.0).abs() < 0.1 && (18.0..20.0).contains(&right),
            "{left}..{right}"
        );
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
