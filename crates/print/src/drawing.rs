//! Vector drawings in real units: what a printed page shows, as shapes in cm from its top-left
//! corner (y down), written to PDF as vector pages ([`crate::pdf`]) and rasterised for PNG
//! files, previews and tests ([`crate::raster`]) from the same items.
//!
//! A [`Drawing`] is a list of [`Item`]s painted in order, each over what lies below:
//! filled paths (a grey, or a [`Hatch`] of black lines on white), stroked paths (round or
//! butt ends), and other drawings placed at a point and clipped to a rectangle (a map placed
//! on each of its tiles is one drawing, written once into the PDF). Text is drawn as the
//! outlines of the one font's glyphs, so both outputs show the same letters and the PDF needs
//! no embedded font.

use crate::canvas::Rect;
use crate::{PrintError, font};
use ab_glyph::{Font, OutlineCurve};
use std::sync::Arc;

/// A point, cm.
pub type Point = (f64, f64);

/// One piece of a [`Path`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// Starts a new subpath.
    MoveTo(Point),
    /// A straight line.
    LineTo(Point),
    /// A quadratic Bézier curve: control point, end.
    QuadTo(Point, Point),
    /// A cubic Bézier curve: two control points, end.
    CubicTo(Point, Point, Point),
    /// Closes the subpath.
    Close,
}

/// Outlines made of lines and curves, cm. Filled paths use the non-zero winding rule.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Path {
    segments: Vec<Segment>,
}

/// The cubic Bézier handle length of a quarter circle of radius 1.
const KAPPA: f64 = 0.552_284_749_8;

impl Path {
    /// An empty path.
    pub fn new() -> Path {
        Path::default()
    }

    /// Starts a subpath at `p`.
    pub fn move_to(&mut self, p: Point) -> &mut Path {
        self.segments.push(Segment::MoveTo(p));
        self
    }

    /// A line to `p`.
    pub fn line_to(&mut self, p: Point) -> &mut Path {
        self.segments.push(Segment::LineTo(p));
        self
    }

    /// A quadratic curve through control `c` to `p`.
    pub fn quad_to(&mut self, c: Point, p: Point) -> &mut Path {
        self.segments.push(Segment::QuadTo(c, p));
        self
    }

    /// A cubic curve through controls `c1`, `c2` to `p`.
    pub fn cubic_to(&mut self, c1: Point, c2: Point, p: Point) -> &mut Path {
        self.segments.push(Segment::CubicTo(c1, c2, p));
        self
    }

    /// Closes the current subpath.
    pub fn close(&mut self) -> &mut Path {
        self.segments.push(Segment::Close);
        self
    }

    /// The rectangle `r`.
    pub fn rect(r: Rect) -> Path {
        let mut p = Path::new();
        p.move_to((r.x0, r.y0))
            .line_to((r.x1, r.y0))
            .line_to((r.x1, r.y1))
            .line_to((r.x0, r.y1))
            .close();
        p
    }

    /// The rectangle `r` with corners rounded to `radius` (at most half its shorter side).
    pub fn rounded_rect(r: Rect, radius: f64) -> Path {
        let k = radius.min(r.width() / 2.0).min(r.height() / 2.0).max(0.0);
        if k == 0.0 {
            return Path::rect(r);
        }
        let h = k * (1.0 - KAPPA);
        let mut p = Path::new();
        p.move_to((r.x0 + k, r.y0))
            .line_to((r.x1 - k, r.y0))
            .cubic_to((r.x1 - h, r.y0), (r.x1, r.y0 + h), (r.x1, r.y0 + k))
            .line_to((r.x1, r.y1 - k))
            .cubic_to((r.x1, r.y1 - h), (r.x1 - h, r.y1), (r.x1 - k, r.y1))
            .line_to((r.x0 + k, r.y1))
            .cubic_to((r.x0 + h, r.y1), (r.x0, r.y1 - h), (r.x0, r.y1 - k))
            .line_to((r.x0, r.y0 + k))
            .cubic_to((r.x0, r.y0 + h), (r.x0 + h, r.y0), (r.x0 + k, r.y0))
            .close();
        p
    }

    /// A circle of `radius` round `c`, as four cubic curves (within 0.03 % of the radius).
    pub fn circle(c: Point, radius: f64) -> Path {
        let (x, y, r) = (c.0, c.1, radius);
        let k = r * KAPPA;
        let mut p = Path::new();
        p.move_to((x + r, y))
            .cubic_to((x + r, y + k), (x + k, y + r), (x, y + r))
            .cubic_to((x - k, y + r), (x - r, y + k), (x - r, y))
            .cubic_to((x - r, y - k), (x - k, y - r), (x, y - r))
            .cubic_to((x + k, y - r), (x + r, y - k), (x + r, y))
            .close();
        p
    }

    /// An open polyline through `points`.
    pub fn polyline(points: &[Point]) -> Path {
        let mut p = Path::new();
        if let Some((first, rest)) = points.split_first() {
            p.move_to(*first);
            for q in rest {
                p.line_to(*q);
            }
        }
        p
    }

    /// A closed polygon through `points`.
    pub fn polygon(points: &[Point]) -> Path {
        let mut p = Path::polyline(points);
        if !points.is_empty() {
            p.close();
        }
        p
    }

    /// Appends every subpath of `other`.
    pub fn extend(&mut self, other: &Path) {
        self.segments.extend_from_slice(&other.segments);
    }

    /// The pieces, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Whether the path has no pieces.
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// The box of every point and control point (it holds the path); `None` when empty.
    pub fn bounds(&self) -> Option<Rect> {
        let mut b: Option<Rect> = None;
        let mut add = |(x, y): Point| {
            b = Some(match b {
                None => Rect {
                    x0: x,
                    y0: y,
                    x1: x,
                    y1: y,
                },
                Some(r) => Rect {
                    x0: r.x0.min(x),
                    y0: r.y0.min(y),
                    x1: r.x1.max(x),
                    y1: r.y1.max(y),
                },
            });
        };
        for s in &self.segments {
            match *s {
                Segment::MoveTo(p) | Segment::LineTo(p) => add(p),
                Segment::QuadTo(c, p) => {
                    add(c);
                    add(p);
                }
                Segment::CubicTo(c1, c2, p) => {
                    add(c1);
                    add(c2);
                    add(p);
                }
                Segment::Close => {}
            }
        }
        b
    }
}

/// Black lines on white that stand for a grey: `ink` of the area is black, in lines `period_cm`
/// apart at `angle_deg` (counter-clockwise from the page's x axis, as seen on the page).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hatch {
    /// Share of the area inked, 0..=1 (the line width over the period).
    pub ink: f64,
    /// Distance between neighbouring lines, cm.
    pub period_cm: f64,
    /// Direction of the lines, degrees.
    pub angle_deg: f64,
}

impl Hatch {
    /// The line width, cm.
    pub fn line_width_cm(&self) -> f64 {
        self.ink.clamp(0.0, 1.0) * self.period_cm
    }

    /// The centre lines of the hatch lines that cross `area`, each as its two ends.
    pub fn lines(&self, area: Rect) -> Vec<(Point, Point)> {
        let a = self.angle_deg.to_radians();
        // Direction along the lines, and the normal (page coordinates have y down, so a
        // counter-clockwise angle on the page is a negative one in them).
        let (dx, dy) = (a.cos(), -a.sin());
        let (nx, ny) = (-dy, dx);
        let corners = [
            (area.x0, area.y0),
            (area.x1, area.y0),
            (area.x0, area.y1),
            (area.x1, area.y1),
        ];
        let along = |p: Point| p.0 * dx + p.1 * dy;
        let across = |p: Point| p.0 * nx + p.1 * ny;
        let (t0, t1) = min_max(corners.iter().map(|&p| along(p)));
        let (s0, s1) = min_max(corners.iter().map(|&p| across(p)));
        let pad = self.line_width_cm();
        let first = ((s0 - pad) / self.period_cm).floor() as i64;
        let last = ((s1 + pad) / self.period_cm).ceil() as i64;
        (first..=last)
            .map(|k| {
                let s = k as f64 * self.period_cm;
                let at = |t: f64| (t * dx + s * nx, t * dy + s * ny);
                (at(t0 - pad), at(t1 + pad))
            })
            .collect()
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// What fills a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Paint {
    /// A grey level: 0 black … 1 white.
    Grey(f64),
    /// Black lines on white.
    Hatch(Hatch),
}

/// How a stroke ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cap {
    /// Square at the end point.
    Butt,
    /// A half disc round the end point.
    Round,
}

/// How what is painted meets what lies below.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blend {
    /// Painted over.
    Normal,
    /// Only darkens: each point keeps the darker of the two greys.
    Darken,
}

/// One thing painted on a drawing.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A filled path.
    Fill {
        /// The outline.
        path: Path,
        /// What fills it.
        paint: Paint,
        /// How it meets what lies below.
        blend: Blend,
    },
    /// A stroked path: every point within half the width of it (round joins).
    Stroke {
        /// The centre line.
        path: Path,
        /// Width, cm.
        width_cm: f64,
        /// Grey level: 0 black … 1 white.
        grey: f64,
        /// The ends.
        cap: Cap,
        /// How it meets what lies below.
        blend: Blend,
    },
    /// Another drawing with its top-left corner at `at`, scaled by `scale`, showing only what
    /// lies inside `clip` (in this drawing's cm).
    Place {
        /// The drawing.
        drawing: Arc<Drawing>,
        /// Where its top-left corner goes.
        at: Point,
        /// Its size on this drawing over its own (1: true size).
        scale: f64,
        /// What of it shows.
        clip: Rect,
    },
}

/// A page or picture in cm (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    width_cm: f64,
    height_cm: f64,
    items: Vec<Item>,
}

/// Where the letters of a line of text stand, as fractions of its size (the em box height that
/// [`Drawing::text`] is given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextMetrics {
    /// From the top of the line to the baseline.
    pub ascent: f64,
    /// From the top of the line to the top of the capitals.
    pub cap_top: f64,
    /// Height of the capitals.
    pub cap_height: f64,
}

/// The font's metrics (see [`TextMetrics`]).
pub fn text_metrics() -> TextMetrics {
    let f = font();
    let size = f64::from(f.height_unscaled());
    let (cap_top, cap_height) = crate::font::capitals();
    TextMetrics {
        ascent: f64::from(f.ascent_unscaled()) / size,
        cap_top,
        cap_height,
    }
}

/// The advance of `text` on one line at `size_cm` (its em box height), cm.
pub fn text_width_cm(size_cm: f64, text: &str) -> f64 {
    let f = font();
    let k = size_cm / f64::from(f.height_unscaled());
    let mut width = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = previous {
            width += f64::from(f.kern_unscaled(p, id)) * k;
        }
        width += f64::from(f.h_advance_unscaled(id)) * k;
        previous = Some(id);
    }
    width
}

/// The outlines of `text` on one line at `size_cm`, its baseline starting at `baseline_left`.
pub fn text_path(baseline_left: Point, size_cm: f64, text: &str) -> Path {
    let f = font();
    let k = size_cm / f64::from(f.height_unscaled());
    let mut path = Path::new();
    let (mut x, y) = baseline_left;
    let mut previous = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = previous {
            x += f64::from(f.kern_unscaled(p, id)) * k;
        }
        if let Some(outline) = f.outline(id) {
            // Font units have y up from the baseline; the page has y down.
            let at = |p: ab_glyph::Point| (x + f64::from(p.x) * k, y - f64::from(p.y) * k);
            let mut last: Option<Point> = None;
            for curve in &outline.curves {
                match *curve {
                    OutlineCurve::Line(a, b) => {
                        start(&mut path, at(a), &mut last);
                        path.line_to(at(b));
                        last = Some(at(b));
                    }
                    OutlineCurve::Quad(a, c, b) => {
                        start(&mut path, at(a), &mut last);
                        path.quad_to(at(c), at(b));
                        last = Some(at(b));
                    }
                    OutlineCurve::Cubic(a, c1, c2, b) => {
                        start(&mut path, at(a), &mut last);
                        path.cubic_to(at(c1), at(c2), at(b));
                        last = Some(at(b));
                    }
                }
            }
            if last.is_some() {
                path.close();
            }
        }
        x += f64::from(f.h_advance_unscaled(id)) * k;
        previous = Some(id);
    }
    path
}

/// Starts a new subpath at `p` unless the outline goes on from `last` (the font's curves
/// carry no contour ends: a curve that starts elsewhere starts a contour).
fn start(path: &mut Path, p: Point, last: &mut Option<Point>) {
    let near = last.is_some_and(|l| (l.0 - p.0).abs() + (l.1 - p.1).abs() < 1e-9);
    if !near {
        if last.is_some() {
            path.close();
        }
        path.move_to(p);
    }
}

/// `text` broken at spaces into lines no wider than `width_cm` at `size_cm`, a line break in
/// `text` starting a new line.
///
/// # Errors
/// [`PrintError::TextDoesNotFit`] when a word alone is wider.
pub fn wrap(text: &str, size_cm: f64, width_cm: f64) -> Result<Vec<String>, PrintError> {
    let fits = |line: &str| text_width_cm(size_cm, line) <= width_cm + 1e-9;
    wrap_where(text, fits).ok_or_else(|| PrintError::TextDoesNotFit {
        text: text.to_string(),
        w_cm: width_cm,
        h_cm: f64::NAN,
        size_cm,
    })
}

/// `text` broken at spaces into the longest lines that `fits` accepts, a line break in `text`
/// starting a new line; `None` when a word alone does not fit. The one line breaker of the
/// drawings and the raster canvas, which measure text each in their own units.
pub(crate) fn wrap_where(text: &str, fits: impl Fn(&str) -> bool) -> Option<Vec<String>> {
    let mut lines = Vec::new();
    for paragraph in text.lines() {
        let mut line = String::new();
        for word in paragraph.split_whitespace() {
            if !fits(word) {
                return None;
            }
            let longer = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if fits(&longer) {
                line = longer;
            } else {
                lines.push(std::mem::replace(&mut line, word.to_string()));
            }
        }
        lines.push(line);
    }
    Some(lines)
}

/// The distance between the baselines of wrapped lines, as a fraction of the text size.
pub const LINE_SPACING: f64 = 1.2;

impl Drawing {
    /// An empty (white) drawing of `width_cm` × `height_cm`.
    ///
    /// # Errors
    /// [`PrintError::BadSize`] unless both are positive and finite.
    pub fn new(width_cm: f64, height_cm: f64) -> Result<Drawing, PrintError> {
        for side in [width_cm, height_cm] {
            if !(side.is_finite() && side > 0.0) {
                return Err(PrintError::BadSize(side));
            }
        }
        Ok(Drawing {
            width_cm,
            height_cm,
            items: Vec::new(),
        })
    }

    /// Width and height, cm.
    pub fn size_cm(&self) -> (f64, f64) {
        (self.width_cm, self.height_cm)
    }

    /// The whole drawing as a rectangle from (0, 0).
    pub fn bounds(&self) -> Rect {
        Rect::new(0.0, 0.0, self.width_cm, self.height_cm)
    }

    /// The items, in painting order.
    pub fn items(&self) -> &[Item] {
        &self.items
    }

    /// Adds an item on top.
    pub fn push(&mut self, item: Item) {
        self.items.push(item);
    }

    /// Fills `path` with `paint`.
    pub fn fill(&mut self, path: Path, paint: Paint) {
        self.push(Item::Fill {
            path,
            paint,
            blend: Blend::Normal,
        });
    }

    /// Fills `rect` with a grey (0 black … 1 white).
    pub fn fill_rect(&mut self, rect: Rect, grey: f64) {
        self.fill(Path::rect(rect), Paint::Grey(grey));
    }

    /// Strokes `path` `width_cm` wide in a grey.
    pub fn stroke(&mut self, path: Path, width_cm: f64, grey: f64, cap: Cap) {
        self.push(Item::Stroke {
            path,
            width_cm,
            grey,
            cap,
            blend: Blend::Normal,
        });
    }

    /// A straight line from `a` to `b`, butt ends.
    pub fn line(&mut self, a: Point, b: Point, width_cm: f64, grey: f64) {
        self.stroke(Path::polyline(&[a, b]), width_cm, grey, Cap::Butt);
    }

    /// Places `drawing` at true size with its top-left corner at `at`, showing what lies
    /// inside `clip`.
    pub fn place(&mut self, drawing: Arc<Drawing>, at: Point, clip: Rect) {
        self.place_scaled(drawing, at, 1.0, clip);
    }

    /// Places `drawing` scaled by `scale` with its top-left corner at `at`, showing what lies
    /// inside `clip`.
    pub fn place_scaled(&mut self, drawing: Arc<Drawing>, at: Point, scale: f64, clip: Rect) {
        self.push(Item::Place {
            drawing,
            at,
            scale,
            clip,
        });
    }

    /// Text of `size_cm` (its em box height) on one line, the em box's top-left corner at
    /// `top_left`.
    pub fn text(&mut self, top_left: Point, size_cm: f64, text: &str, grey: f64) {
        let m = text_metrics();
        let path = text_path((top_left.0, top_left.1 + m.ascent * size_cm), size_cm, text);
        if !path.is_empty() {
            self.fill(path, Paint::Grey(grey));
        }
    }

    /// Text on one line sized and placed by its capitals: capitals `cap_height_cm` tall with
    /// their top at `top_left`. Returns the text's width, cm.
    pub fn text_caps(&mut self, top_left: Point, cap_height_cm: f64, text: &str, grey: f64) -> f64 {
        let m = text_metrics();
        let size = cap_height_cm / m.cap_height;
        self.text(
            (top_left.0, top_left.1 - m.cap_top * size),
            size,
            text,
            grey,
        );
        text_width_cm(size, text)
    }

    /// Text on one line centred on `centre_x`, its em box's top at `top`.
    pub fn text_centred(&mut self, centre_x: f64, top: f64, size_cm: f64, text: &str, grey: f64) {
        let w = text_width_cm(size_cm, text);
        self.text((centre_x - w / 2.0, top), size_cm, text, grey);
    }

    /// `text` wrapped at spaces to the width of `rect` from its top-left corner (see [`wrap`]),
    /// lines [`LINE_SPACING`] × `size_cm` apart. Returns the height used, cm.
    ///
    /// # Errors
    /// [`PrintError::TextDoesNotFit`] when a word is wider than the box or the lines are
    /// higher than it; nothing is drawn then.
    pub fn text_in_box(
        &mut self,
        rect: Rect,
        size_cm: f64,
        text: &str,
        grey: f64,
    ) -> Result<f64, PrintError> {
        let too_big = || PrintError::TextDoesNotFit {
            text: text.to_string(),
            w_cm: rect.width(),
            h_cm: rect.height(),
            size_cm,
        };
        let lines = wrap(text, size_cm, rect.width()).map_err(|_| too_big())?;
        let height = text_block_height(lines.len(), size_cm);
        if height > rect.height() + 1e-9 {
            return Err(too_big());
        }
        for (i, line) in lines.iter().enumerate() {
            let top = rect.y0 + i as f64 * LINE_SPACING * size_cm;
            self.text((rect.x0, top), size_cm, line, grey);
        }
        Ok(height)
    }

    /// Crop marks at the four corners of `rect`: lines `length_cm` long continuing its edges
    /// outwards from `gap_cm` beyond each corner, `width_cm` thick, black.
    pub fn crop_marks(&mut self, rect: Rect, gap_cm: f64, length_cm: f64, width_cm: f64) {
        for (x, y, dx, dy) in [
            (rect.x0, rect.y0, -1.0, -1.0),
            (rect.x1, rect.y0, 1.0, -1.0),
            (rect.x0, rect.y1, -1.0, 1.0),
            (rect.x1, rect.y1, 1.0, 1.0),
        ] {
            self.line(
                (x + dx * gap_cm, y),
                (x + dx * (gap_cm + length_cm), y),
                width_cm,
                0.0,
            );
            self.line(
                (x, y + dy * gap_cm),
                (x, y + dy * (gap_cm + length_cm)),
                width_cm,
                0.0,
            );
        }
    }
}

/// The height of `lines` lines of text at `size_cm` laid out by [`Drawing::text_in_box`], cm.
pub fn text_block_height(lines: usize, size_cm: f64) -> f64 {
    if lines == 0 {
        0.0
    } else {
        (lines as f64 - 1.0) * LINE_SPACING * size_cm + size_cm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_stands_on_its_baseline_with_capitals_of_their_height() {
        let path = text_path((1.0, 5.0), 2.0, "H");
        let b = path.bounds().unwrap();
        let m = text_metrics();
        // The capital H rises from the baseline (y = 5) by the capital height.
        assert!((b.y1 - 5.0).abs() < 0.02, "{b:?}");
        assert!(
            (5.0 - b.y0 - m.cap_height * 2.0).abs() < 0.02,
            "{b:?} {m:?}"
        );
        assert!(b.x0 > 1.0 && b.x1 < 1.0 + text_width_cm(2.0, "H"), "{b:?}");
        // A monospace font: every letter advances the same.
        let one = text_width_cm(1.0, "i");
        assert!((text_width_cm(1.0, "iWiW") - 4.0 * one).abs() < 1e-9);
        assert!(text_path((0.0, 0.0), 1.0, " ").is_empty());
    }

    #[test]
    fn text_wraps_at_spaces_and_refuses_what_does_not_fit() {
        let lines = wrap(
            "drive to the tree\nthen stop",
            1.0,
            9.0 * text_width_cm(1.0, "x"),
        )
        .unwrap();
        assert_eq!(lines, ["drive to", "the tree", "then stop"]);
        assert!(wrap("calibration", 1.0, 2.0).is_err());
        let mut d = Drawing::new(10.0, 10.0).unwrap();
        let low = Rect::new(0.0, 0.0, 10.0, 1.5);
        assert!(d.text_in_box(low, 1.0, "one\ntwo", 0.0).is_err());
        assert!(d.items().is_empty(), "nothing drawn when it does not fit");
        let h = d
            .text_in_box(Rect::new(0.0, 0.0, 10.0, 3.0), 1.0, "one\ntwo", 0.0)
            .unwrap();
        assert!((h - 2.2).abs() < 1e-9);
    }

    #[test]
    fn hatch_lines_cover_the_area_at_their_period() {
        let h = Hatch {
            ink: 0.5,
            period_cm: 0.1,
            angle_deg: 0.0,
        };
        let lines = h.lines(Rect::new(0.0, 0.0, 2.0, 1.0));
        // Horizontal lines every 1 mm across 1 cm, and one more beyond each edge.
        assert!((11..=15).contains(&lines.len()), "{}", lines.len());
        for (a, b) in &lines {
            assert!(
                (a.1 - b.1).abs() < 1e-9 && a.0 <= 0.0 && b.0 >= 2.0,
                "{a:?} {b:?}"
            );
        }
        let diagonal = Hatch {
            angle_deg: 45.0,
            ..h
        };
        let (a, b) = diagonal.lines(Rect::new(0.0, 0.0, 1.0, 1.0))[0];
        // Up and to the right on the page: y falls as x grows.
        assert!((b.0 - a.0) > 0.0 && (b.1 - a.1) < 0.0, "{a:?} {b:?}");
    }

    #[test]
    fn shapes_have_their_bounds() {
        let c = Path::circle((2.0, 3.0), 1.0).bounds().unwrap();
        assert_eq!((c.x0, c.y0, c.x1, c.y1), (1.0, 2.0, 3.0, 4.0));
        let r = Path::rounded_rect(Rect::new(1.0, 1.0, 4.0, 2.0), 5.0);
        assert_eq!(r.bounds().unwrap(), Rect::new(1.0, 1.0, 4.0, 2.0));
        assert!(Path::new().bounds().is_none());
        assert!(Drawing::new(0.0, 1.0).is_err());
    }
}
