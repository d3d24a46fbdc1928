//! Pictures of a map, drawn with hpl-print: a preview with the robot's path, and the print at
//! true scale.
//!
//! - [`preview_png`]: the ground at [`PREVIEW_PX_PER_CM`], every location as a ring with its
//!   name, the robot's trajectory in red, the start (green) and the end (blue) as discs with a
//!   stroke showing the heading.
//! - [`map_drawing`]: the print as vector shapes: exactly the simulator's ground
//!   ([`crate::Map::darkness_at`]: the background, the path bands as unions of round-ended
//!   segments, the shapes, the location rings darkening what is lighter), and each place's
//!   name, large and dark on a white plate. [`print_map`] cuts it into tiles of a paper (or
//!   one poster page) with an assembly sheet; [`print_pdf`] writes them as vector PDF pages.
//! - With [`MapStyle::ink_saver`], dark ground (darkness ≥ [`INK_SAVER_FROM`]) is printed as a
//!   fine hatch of black lines instead of a solid grey: [`ink_saver_share`] says how much of
//!   it is inked, chosen with the ground sensor's model so that the energy rule reads it at
//!   most [`INK_SAVER_LOSS`] sixteenths lighter than the solid print.
//! - [`sensed_ground`]: a print as the robot's ground sensors see it (averaged over the
//!   sensor's spot), as a simulator ground: what the print costs the robot, measured.
//!
//! Place names never lie on a road band and prefer light ground away from the cut lines of
//! the chosen paper; the tiling then keeps every name whole on one tile.
//!
//! Maps have y up from their bottom-left corner; a canvas has y down from its top-left corner,
//! so every point is flipped on the way.

use crate::map::{
    Decoration, GROUND_PX_PER_CM, Ground, LOCATION_RING_DARKNESS, LOCATION_RING_RADIUS_CM,
    LOCATION_RING_WIDTH_CM, Map,
};
use hpl_core::EnergyRule;
use hpl_core::motion::Pose;
use hpl_print::drawing::{Blend, Cap, Drawing, Hatch, Item, Paint, Path, text_width_cm};
use hpl_print::{Canvas, Rect, TileWords, Tiling};
use image::{GrayImage, Luma, Rgb, RgbImage};
use std::collections::BTreeMap;
use std::sync::Arc;

pub use hpl_print::{Layout, MAX_SIDE_PX, Paper, PrintError as RenderError};

/// Resolution of the preview, px/cm.
pub const PREVIEW_PX_PER_CM: f64 = 8.0;
/// Height of the capitals of the place names on the print, cm.
pub const NAME_CAP_CM: f64 = 0.9;
/// Space between a name and the edge of its plate, cm.
const PLATE_PAD_CM: f64 = 0.25;
/// How far a plate's nearest corner stands from its place's centre, cm (clear of the ring).
const PLATE_OFFSET_CM: f64 = LOCATION_RING_RADIUS_CM + 0.5;
/// How far a plate stays from a road band and from the sheet's edge, cm.
const PLATE_CLEAR_CM: f64 = 0.3;
/// Ground at least this dark is hatched by the ink saver.
pub const INK_SAVER_FROM: f64 = 0.5;
/// How many sixteenths of darkness (the energy rule's unit) the ink saver may lose at most.
pub const INK_SAVER_LOSS: i32 = 2;
/// The ink saver's hatch: lines 1 mm apart (far finer than the ground sensor's spot), at 45°.
pub const INK_SAVER_PERIOD_CM: f64 = 0.1;
/// Direction of the ink saver's lines, degrees.
pub const INK_SAVER_ANGLE_DEG: f64 = 45.0;
/// The spread (standard deviation) of the ground sensor's spot, cm: the Aseba playground's
/// Thymio model (Enki's `GroundSensor`, spatial s.d. 0.4 cm).
pub const SENSOR_SPOT_SD_CM: f64 = 0.4;
/// Resolution at which [`sensed_ground`] draws the print before averaging it, px/cm.
const SENSED_PX_PER_CM: f64 = 50.0;
/// Brush of the trajectory (pixel offsets of a line about two pixels thick).
const PATH_BRUSH: [(f32, f32); 3] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)];
/// Brush of a marker's heading stroke: two pixels thick.
const HEADING_BRUSH: [(f32, f32); 4] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
/// Size of the location names on the preview, cm (16 px).
const PREVIEW_NAME_CM: f64 = 16.0 / PREVIEW_PX_PER_CM;
/// Margin of the light plate around a name on the preview, cm (2 px).
const PREVIEW_PLATE_CM: f64 = 2.0 / PREVIEW_PX_PER_CM;

/// A map point (cm, y up from the bottom-left) as a canvas point (cm, y down from the top-left).
fn on_canvas(map: &Map, x: f64, y: f64) -> (f64, f64) {
    (x, map.height() - y)
}

/// The map's ground at `px_per_cm`, refused before it is drawn when too large.
fn ground(map: &Map, px_per_cm: f64) -> Result<GrayImage, RenderError> {
    hpl_print::check_size(map.width(), map.height(), px_per_cm)?;
    Ok(map.ground_image(px_per_cm))
}

/// The preview image: ground, locations with their names (from `names` by location
/// identifier, the identifier where it has none), dark on a light plate so that they read on
/// dark ground too, the trajectory, start and end markers.
///
/// # Errors
/// [`RenderError::TooLarge`] for a map over [`MAX_SIDE_PX`] at [`PREVIEW_PX_PER_CM`].
pub fn preview_image(
    map: &Map,
    trajectory: &[Pose],
    names: &BTreeMap<String, String>,
) -> Result<RgbImage, RenderError> {
    let ground = ground(map, PREVIEW_PX_PER_CM)?;
    let rgb = RgbImage::from_fn(ground.width(), ground.height(), |i, j| {
        let v = ground.get_pixel(i, j).0[0];
        Rgb([v, v, v])
    });
    let mut canvas = Canvas::from_image(rgb, PREVIEW_PX_PER_CM)?;
    let at = |x: f64, y: f64| on_canvas(map, x, y);
    let blue = Rgb([30, 60, 200]);
    let (sheet_w, sheet_h) = (map.width(), map.height());
    let mut plates: Vec<Rect> = Vec::new();
    for loc in &map.locations {
        canvas.ring(at(loc.x, loc.y), LOCATION_RING_RADIUS_CM, 2, blue);
        let name = names.get(&loc.name).unwrap_or(&loc.name);
        let (w, h) = canvas.text_size_cm(PREVIEW_NAME_CM, name);
        let pad = PREVIEW_PLATE_CM;
        let (cx, cy) = at(loc.x, loc.y);
        let r = LOCATION_RING_RADIUS_CM;
        // Under the ring, else over it, else to its right: the first place where the
        // name neither covers nor touches another (a gap of a name's height between them, so
        // each name reads as its ring's) and stays in the picture; the first otherwise.
        let gap = h;
        let places = [
            (cx - w / 2.0, cy + r + 2.0 * pad),
            (cx - w / 2.0, cy - r - 2.0 * pad - h),
            (cx + r + 2.0 * pad, cy - h / 2.0),
        ];
        let plate_at = |(x, y): (f64, f64)| {
            let x = x.clamp(pad, (sheet_w - w - pad).max(pad));
            let y = y.clamp(pad, (sheet_h - h - pad).max(pad));
            Rect::new(x - pad, y - pad, w + 2.0 * pad, h + 2.0 * pad)
        };
        let free = |p: &Rect| {
            plates
                .iter()
                .all(|q| p.x1 + gap <= q.x0 || q.x1 + gap <= p.x0 || p.y1 <= q.y0 || q.y1 <= p.y0)
        };
        let plate = places
            .iter()
            .map(|&p| plate_at(p))
            .find(free)
            .unwrap_or_else(|| plate_at(places[0]));
        canvas.fill_rect(plate, Rgb([255, 255, 255]));
        canvas.text(
            (plate.x0 + pad, plate.y0 + pad),
            PREVIEW_NAME_CM,
            name,
            Rgb([0, 0, 0]),
        );
        plates.push(plate);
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
pub fn preview_png(
    map: &Map,
    trajectory: &[Pose],
    names: &BTreeMap<String, String>,
) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&preview_image(map, trajectory, names)?, None)
}

/// How a map is printed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapStyle {
    /// Dark ground as a hatch of black lines instead of solid grey.
    pub ink_saver: bool,
    /// Names to print instead of the locations' own labels, by location identifier (a
    /// language's place names).
    pub labels: BTreeMap<String, String>,
    /// Leave the names out (the bare ground, as the simulator has it).
    pub no_names: bool,
}

/// A name on the print, on its plate.
#[derive(Debug, Clone, PartialEq)]
pub struct NamePlate {
    /// The name.
    pub text: String,
    /// The plate, canvas cm (y down from the map's top-left corner).
    pub plate: Rect,
    /// Where the capitals' top-left corner is, canvas cm.
    pub caps_at: (f64, f64),
}

/// The share of a hatch's area the ink saver inks for ground of `darkness`, or `None` for
/// ground it leaves solid (lighter than [`INK_SAVER_FROM`]).
///
/// The share is the least whose mean grey the default energy rule reads as dark as the solid
/// print less [`INK_SAVER_LOSS`] sixteenths, aimed at the middle of that sixteenth (the
/// rule rounds towards zero, so a share at its very edge would read one less wherever the
/// sensor's spot catches a light edge).
pub fn ink_saver_share(darkness: f64) -> Option<f64> {
    if darkness.is_nan() || darkness < INK_SAVER_FROM {
        return None;
    }
    let rule = EnergyRule::default();
    let solid = rule.darkness_of_gray(1.0 - darkness);
    let target = f64::from(solid - INK_SAVER_LOSS) + 0.5;
    let continuous = |share: f64| {
        let reading = hpl_core::energy::ground_reading(1.0 - share);
        (f64::from(rule.white) - reading) * 16.0 / f64::from(rule.range())
    };
    if continuous(darkness) <= target {
        return Some(darkness);
    }
    let (mut lo, mut hi) = (0.0, darkness);
    for _ in 0..50 {
        let mid = (lo + hi) / 2.0;
        if continuous(mid) >= target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// What fills ground of `darkness` on the print.
fn ground_paint(darkness: f64, ink_saver: bool) -> Paint {
    match ink_saver.then(|| ink_saver_share(darkness)).flatten() {
        Some(ink) => Paint::Hatch(Hatch {
            ink,
            period_cm: INK_SAVER_PERIOD_CM,
            angle_deg: INK_SAVER_ANGLE_DEG,
        }),
        None => Paint::Grey(1.0 - darkness),
    }
}

/// Every point within `radius` of the polyline `points` (canvas cm): one round-ended capsule
/// per segment, all wound the same way, so that their union fills under the non-zero rule.
fn band_path(points: &[(f64, f64)], radius: f64) -> Path {
    let mut path = Path::new();
    let quarter = |path: &mut Path, c: (f64, f64), e0: (f64, f64), e1: (f64, f64)| {
        const K: f64 = 0.552_284_749_8;
        let p = |a: f64, b: f64| (c.0 + radius * a, c.1 + radius * b);
        path.cubic_to(
            p(e0.0 + K * e1.0, e0.1 + K * e1.1),
            p(e1.0 + K * e0.0, e1.1 + K * e0.1),
            p(e1.0, e1.1),
        );
    };
    let segments: Vec<((f64, f64), (f64, f64))> = if points.len() == 1 {
        vec![(points[0], points[0])]
    } else {
        points.windows(2).map(|w| (w[0], w[1])).collect()
    };
    for (a, b) in segments {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let u = if len > 1e-12 {
            ((b.0 - a.0) / len, (b.1 - a.1) / len)
        } else {
            (1.0, 0.0)
        };
        let n = (-u.1, u.0);
        let neg = |v: (f64, f64)| (-v.0, -v.1);
        path.move_to((a.0 + radius * n.0, a.1 + radius * n.1));
        path.line_to((b.0 + radius * n.0, b.1 + radius * n.1));
        quarter(&mut path, b, n, u);
        quarter(&mut path, b, u, neg(n));
        path.line_to((a.0 - radius * n.0, a.1 - radius * n.1));
        quarter(&mut path, a, neg(n), neg(u));
        quarter(&mut path, a, neg(u), n);
        path.close();
    }
    path
}

/// A path band on the canvas: its corner points, its half width and its darkness.
type Band = (Vec<(f64, f64)>, f64, f64);

/// The corner points of each path band on the canvas, with its half width.
fn bands(map: &Map) -> Vec<Band> {
    map.paths
        .iter()
        .map(|p| {
            let at = |name: &str| map.location(name).map(|l| on_canvas(map, l.x, l.y));
            let mut pts = Vec::with_capacity(p.via.len() + 2);
            pts.extend(at(&p.from));
            pts.extend(p.via.iter().map(|v| on_canvas(map, v[0], v[1])));
            pts.extend(at(&p.to));
            (pts, p.width_cm / 2.0, p.darkness)
        })
        .collect()
}

/// The size of a name's plate.
fn plate_size(text: &str) -> (f64, f64) {
    let m = hpl_print::drawing::text_metrics();
    let size = NAME_CAP_CM / m.cap_height;
    (
        text_width_cm(size, text) + 2.0 * PLATE_PAD_CM,
        NAME_CAP_CM + 2.0 * PLATE_PAD_CM,
    )
}

/// Distance from point `p` to the segment `a`–`b`.
fn to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// Distance from a rectangle to the segment `a`–`b` (0 when they meet), sampled finely enough
/// for plates next to roads.
fn rect_to_segment(r: Rect, a: (f64, f64), b: (f64, f64)) -> f64 {
    let steps = 24;
    let mut best = f64::INFINITY;
    for i in 0..=steps {
        for j in 0..=steps {
            let p = (
                r.x0 + r.width() * f64::from(i) / f64::from(steps),
                r.y0 + r.height() * f64::from(j) / f64::from(steps),
            );
            best = best.min(to_segment(p, a, b));
        }
    }
    // The segment may pass through the inside between samples.
    let inside = |p: (f64, f64)| r.x0 <= p.0 && p.0 <= r.x1 && r.y0 <= p.1 && p.1 <= r.y1;
    if inside(a) || inside(b) || inside(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0)) {
        0.0
    } else {
        best
    }
}

fn rects_meet(a: Rect, b: Rect, gap: f64) -> bool {
    a.x0 < b.x1 + gap && b.x0 < a.x1 + gap && a.y0 < b.y1 + gap && b.y0 < a.y1 + gap
}

/// Where the names go: for each location in order, the best of eight places round it (the
/// four diagonals, then above, below, right and left): never on a road band, a ring or
/// another name, nor off the sheet; then off the `cuts` (x of vertical cut lines, y of
/// horizontal ones, canvas cm); then on the lightest ground; then the first in that order.
pub fn name_plates(map: &Map, style: &MapStyle, cuts: (&[f64], &[f64])) -> Vec<NamePlate> {
    let bands = bands(map);
    let mut plates: Vec<NamePlate> = Vec::new();
    let (w, h) = (map.width(), map.height());
    for loc in &map.locations {
        let text = style
            .labels
            .get(&loc.name)
            .cloned()
            .unwrap_or_else(|| loc.label());
        let (pw, ph) = plate_size(&text);
        let (cx, cy) = on_canvas(map, loc.x, loc.y);
        let d = PLATE_OFFSET_CM * std::f64::consts::FRAC_1_SQRT_2;
        let o = PLATE_OFFSET_CM;
        let candidates = [
            (cx + d, cy + d),
            (cx + d, cy - d - ph),
            (cx - d - pw, cy + d),
            (cx - d - pw, cy - d - ph),
            (cx - pw / 2.0, cy - o - ph),
            (cx - pw / 2.0, cy + o),
            (cx + o, cy - ph / 2.0),
            (cx - o - pw, cy - ph / 2.0),
        ];
        let score = |r: Rect| {
            let mut s = 0.0;
            if r.x0 < PLATE_CLEAR_CM
                || r.y0 < PLATE_CLEAR_CM
                || r.x1 > w - PLATE_CLEAR_CM
                || r.y1 > h - PLATE_CLEAR_CM
            {
                s += 10_000.0;
            }
            for (pts, half, _) in &bands {
                let hit = if pts.len() == 1 {
                    rect_to_segment(r, pts[0], pts[0]) < half + PLATE_CLEAR_CM
                } else {
                    pts.windows(2)
                        .any(|s| rect_to_segment(r, s[0], s[1]) < half + PLATE_CLEAR_CM)
                };
                if hit {
                    s += 1_000.0;
                }
            }
            for other in &map.locations {
                let c = on_canvas(map, other.x, other.y);
                if rect_to_segment(r, c, c) < LOCATION_RING_RADIUS_CM + LOCATION_RING_WIDTH_CM {
                    s += 1_000.0;
                }
            }
            for p in &plates {
                if rects_meet(r, p.plate, PLATE_CLEAR_CM) {
                    s += 1_000.0;
                }
            }
            let crosses = cuts.0.iter().any(|&x| r.x0 - 0.3 < x && x < r.x1 + 0.3)
                || cuts.1.iter().any(|&y| r.y0 - 0.3 < y && y < r.y1 + 0.3);
            if crosses {
                s += 100.0;
            }
            // Mean darkness under the plate.
            let n = 8;
            let mut dark = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let x = r.x0 + r.width() * (f64::from(i) + 0.5) / f64::from(n);
                    let y = r.y0 + r.height() * (f64::from(j) + 0.5) / f64::from(n);
                    dark += map.darkness_at(x, h - y);
                }
            }
            s + 10.0 * dark / f64::from(n * n)
        };
        let best = candidates
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let r = Rect::new(x, y, pw, ph);
                (score(r) + 0.01 * i as f64, r)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, r)| r)
            .expect("eight candidates");
        plates.push(NamePlate {
            text,
            caps_at: (best.x0 + PLATE_PAD_CM, best.y0 + PLATE_PAD_CM),
            plate: best,
        });
    }
    plates
}

/// The plates of the map's own text labels ([`Decoration::Label`]): the text stands on its
/// point as the file says.
fn label_plates(map: &Map) -> Vec<NamePlate> {
    map.decorations
        .iter()
        .filter_map(|d| match d {
            Decoration::Label { x, y, text } => {
                let (pw, ph) = plate_size(text);
                let (bx, by) = on_canvas(map, *x, *y);
                let plate = Rect::new(bx - PLATE_PAD_CM, by - ph + PLATE_PAD_CM, pw, ph);
                Some(NamePlate {
                    text: text.clone(),
                    caps_at: (bx, by - NAME_CAP_CM),
                    plate,
                })
            }
            _ => None,
        })
        .collect()
}

/// The map as a drawing (see the module docs), names on `plates` (from [`name_plates`]).
///
/// # Errors
/// [`RenderError::BadSize`] for a map without a positive size.
pub fn map_drawing(
    map: &Map,
    style: &MapStyle,
    plates: &[NamePlate],
) -> Result<Drawing, RenderError> {
    let (w, h) = (map.width(), map.height());
    let mut d = Drawing::new(w, h)?;
    let sheet = Rect::new(0.0, 0.0, w, h);
    if map.background > 0.0 {
        d.fill(
            Path::rect(sheet),
            ground_paint(map.background, style.ink_saver),
        );
    }
    for (pts, half, darkness) in bands(map) {
        if !pts.is_empty() {
            d.fill(
                band_path(&pts, half),
                ground_paint(darkness, style.ink_saver),
            );
        }
    }
    for deco in &map.decorations {
        match *deco {
            Decoration::Rect {
                x,
                y,
                w: rw,
                h: rh,
                darkness,
            } => {
                let r = Rect::new(x, h - y - rh, rw, rh);
                d.fill(Path::rect(r), ground_paint(darkness, style.ink_saver));
            }
            Decoration::Disc { x, y, r, darkness } => {
                let c = on_canvas(map, x, y);
                d.fill(Path::circle(c, r), ground_paint(darkness, style.ink_saver));
            }
            Decoration::Label { .. } => {}
        }
    }
    for loc in &map.locations {
        d.push(Item::Stroke {
            path: Path::circle(on_canvas(map, loc.x, loc.y), LOCATION_RING_RADIUS_CM),
            width_cm: LOCATION_RING_WIDTH_CM,
            grey: 1.0 - LOCATION_RING_DARKNESS,
            cap: Cap::Butt,
            blend: Blend::Darken,
        });
    }
    if !style.no_names {
        for p in plates.iter().cloned().chain(label_plates(map)) {
            d.fill(Path::rounded_rect(p.plate, 0.2), Paint::Grey(1.0));
            d.stroke(Path::rounded_rect(p.plate, 0.2), 0.03, 0.35, Cap::Butt);
            d.text_caps(p.caps_at, NAME_CAP_CM, &p.text, 0.0);
        }
    }
    Ok(d)
}

/// A map's print: its tiling and its pages (the assembly sheet first when there are tiles).
#[derive(Debug, Clone)]
pub struct MapPrint {
    /// How the map is cut.
    pub tiling: Tiling,
    /// The names and where they are, canvas cm.
    pub plates: Vec<NamePlate>,
    /// The map as one drawing.
    pub drawing: Arc<Drawing>,
    /// Every page, in order.
    pub pages: Vec<Drawing>,
}

impl MapPrint {
    /// Each name whose plate a tile's cut lines cross, with that tile's name (none, as
    /// [`print_map`] places names and cuts).
    pub fn names_cut(&self) -> Vec<(String, String)> {
        let mut cut = Vec::new();
        for tile in self.tiling.tiles() {
            let v = tile.visible;
            for p in &self.plates {
                let r = p.plate;
                let inside = r.x0 >= v.x0 && r.x1 <= v.x1 && r.y0 >= v.y0 && r.y1 <= v.y1;
                let apart = r.x1 <= v.x0 || r.x0 >= v.x1 || r.y1 <= v.y0 || r.y0 >= v.y1;
                if !inside && !apart {
                    cut.push((p.text.clone(), tile.name.clone()));
                }
            }
        }
        cut
    }
}

/// The print of `map` on `layout`: names placed away from the paper's cut lines, the map cut
/// so that no name is cut, and its pages.
///
/// # Errors
/// [`RenderError::CannotTile`] when no cut keeps every name whole (a poster always works),
/// [`RenderError::TextDoesNotFit`] when the words do not fit the assembly sheet.
pub fn print_map(
    map: &Map,
    layout: Layout,
    style: &MapStyle,
    words: &TileWords,
) -> Result<MapPrint, RenderError> {
    let (w, h) = (map.width(), map.height());
    let plain = Tiling::new(w, h, layout, &[])?;
    let xs: Vec<f64> = plain.columns.iter().skip(1).map(|c| c.0).collect();
    let ys: Vec<f64> = plain.rows.iter().skip(1).map(|r| r.0).collect();
    let plates = name_plates(map, style, (&xs, &ys));
    let keep: Vec<Rect> = if style.no_names {
        Vec::new()
    } else {
        plates
            .iter()
            .chain(label_plates(map).iter())
            .map(|p| p.plate)
            .collect()
    };
    let tiling = Tiling::new(w, h, layout, &keep)?;
    let drawing = Arc::new(map_drawing(map, style, &plates)?);
    let title = if map.title.is_empty() {
        map.name.clone()
    } else {
        format!("{} ({})", map.title, map.name)
    };
    let pages = tiling.pages_of(&drawing, &title, words)?;
    Ok(MapPrint {
        tiling,
        plates,
        drawing,
        pages,
    })
}

/// The print as one vector PDF (see [`print_map`]).
///
/// # Errors
/// As [`print_map`].
pub fn print_pdf(map: &Map, layout: Layout, style: &MapStyle) -> Result<Vec<u8>, RenderError> {
    let print = print_map(map, layout, style, &TileWords::default())?;
    Ok(hpl_print::pdf::write(&print.pages))
}

/// The whole map at `dpi` with its names, as one image (no margins).
///
/// # Errors
/// [`RenderError::BadResolution`] or [`RenderError::TooLarge`].
pub fn print_image(map: &Map, dpi: f64) -> Result<GrayImage, RenderError> {
    let style = MapStyle::default();
    let plates = name_plates(map, &style, (&[], &[]));
    let drawing = map_drawing(map, &style, &plates)?;
    hpl_print::raster::render(&drawing, dpi / 2.54)
}

/// [`print_image`] as PNG bytes with its dpi recorded.
///
/// # Errors
/// As [`print_image`], and [`RenderError::Encode`].
pub fn print_png(map: &Map, dpi: f64) -> Result<Vec<u8>, RenderError> {
    hpl_print::png::encode(&print_image(map, dpi)?, Some(dpi))
}

/// A page as PNG bytes at `dpi`, with its dpi recorded.
///
/// # Errors
/// [`RenderError::BadResolution`], [`RenderError::TooLarge`] or [`RenderError::Encode`].
pub fn page_png(page: &Drawing, dpi: f64) -> Result<Vec<u8>, RenderError> {
    let image = hpl_print::raster::render(page, dpi / 2.54)?;
    hpl_print::png::encode(&image, Some(dpi))
}

/// What the ground sensors see of `drawing` (a map's print, map cm): the print drawn finely,
/// averaged over a Gaussian spot of `spot_sd_cm`, at [`GROUND_PX_PER_CM`], as a ground the
/// simulator reads ([`crate::Simulator::with_ground`]). The Aseba playground's sensor takes
/// the same mean grey before its response curve.
///
/// # Errors
/// [`RenderError::TooLarge`] for a map too large to draw at 50 px/cm.
pub fn sensed_ground(map: &Map, drawing: &Drawing, spot_sd_cm: f64) -> Result<Ground, RenderError> {
    let fine = hpl_print::raster::render(drawing, SENSED_PX_PER_CM)?;
    let k = (SENSED_PX_PER_CM / GROUND_PX_PER_CM).round() as u32;
    let (w, h) = (fine.width() / k, fine.height() / k);
    // The mean grey of each k × k block (linear in grey, as the sensor's sum is).
    let mut mean = vec![0.0f32; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0u32;
            for j in 0..k {
                for i in 0..k {
                    sum += u32::from(fine.get_pixel(x * k + i, y * k + j).0[0]);
                }
            }
            mean[(y * w + x) as usize] = sum as f32 / (k * k) as f32;
        }
    }
    let blurred = gaussian(&mean, w as usize, h as usize, spot_sd_cm * GROUND_PX_PER_CM);
    let image = GrayImage::from_fn(w, h, |x, y| {
        Luma([blurred[(y * w + x) as usize].round().clamp(0.0, 255.0) as u8])
    });
    Ok(Ground::from_image(map, image))
}

/// A separable Gaussian blur of s.d. `sd` px, white (255) beyond the edges as off the sheet.
fn gaussian(data: &[f32], w: usize, h: usize, sd: f64) -> Vec<f32> {
    if sd <= 0.0 {
        return data.to_vec();
    }
    let r = (3.0 * sd).ceil() as isize;
    let kernel: Vec<f32> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sd * sd)).exp() as f32)
        .collect();
    let total: f32 = kernel.iter().sum();
    let kernel: Vec<f32> = kernel.iter().map(|v| v / total).collect();
    let pass = |src: &[f32], along_x: bool| {
        let mut out = vec![0.0f32; src.len()];
        for y in 0..h {
            for x in 0..w {
                let mut acc = 0.0;
                for (t, kv) in kernel.iter().enumerate() {
                    let o = t as isize - r;
                    let (sx, sy) = if along_x {
                        (x as isize + o, y as isize)
                    } else {
                        (x as isize, y as isize + o)
                    };
                    let v = if sx < 0 || sy < 0 || sx >= w as isize || sy >= h as isize {
                        255.0
                    } else {
                        src[sy as usize * w + sx as usize]
                    };
                    acc += kv * v;
                }
                out[y * w + x] = acc;
            }
        }
        out
    };
    let across = pass(data, true);
    pass(&across, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_drawn_ground_is_the_simulators_ground() {
        // The vector shapes rasterised where the simulator samples the ground: the same grey
        // but at anti-aliased edges.
        for name in Map::builtin_names() {
            let map = Map::builtin(name).unwrap();
            let style = MapStyle {
                no_names: true,
                ..MapStyle::default()
            };
            let drawn =
                hpl_print::raster::render(&map_drawing(&map, &style, &[]).unwrap(), 10.0).unwrap();
            let truth = map.ground_image(10.0);
            assert_eq!(drawn.dimensions(), truth.dimensions());
            // Pixels away from any edge of the simulator's ground: their 3 × 3 neighbourhood
            // is one grey there.
            let (w, h) = truth.dimensions();
            let inside = |x: u32, y: u32| {
                let g = truth.get_pixel(x, y).0[0];
                (x.saturating_sub(1)..(x + 2).min(w)).all(|i| {
                    (y.saturating_sub(1)..(y + 2).min(h)).all(|j| truth.get_pixel(i, j).0[0] == g)
                })
            };
            let mut off = 0;
            let mut total = 0;
            for (x, y, p) in truth.enumerate_pixels() {
                if inside(x, y) {
                    total += 1;
                    if drawn.get_pixel(x, y).0[0].abs_diff(p.0[0]) > 2 {
                        off += 1;
                    }
                }
            }
            assert!(
                total > (w * h) / 2,
                "{name}: {total} pixels away from edges"
            );
            assert!(
                off * 1000 < total,
                "{name}: {off} of {total} pixels away from edges differ"
            );
        }
    }

    #[test]
    fn no_name_straddles_a_cut_and_the_tiles_are_balanced() {
        // The maps' own names; hpl-cli checks every language's.
        for name in Map::builtin_names() {
            let map = Map::builtin(name).unwrap();
            for paper in [Paper::A4, Paper::A3] {
                let layout = Layout::Sheets(paper);
                let print =
                    print_map(&map, layout, &MapStyle::default(), &TileWords::default()).unwrap();
                assert!(print.plates.len() >= map.locations.len().min(1));
                assert_eq!(print.names_cut(), Vec::<(String, String)>::new(), "{name}");
                // No sliver: every span is at least half the widest.
                let t = &print.tiling;
                for spans in [&t.columns, &t.rows] {
                    let widest = spans.iter().map(|s| s.1 - s.0).fold(0.0, f64::max);
                    assert!(
                        spans.iter().all(|s| s.1 - s.0 >= widest / 2.0),
                        "{name} on {paper:?}: {spans:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_ink_saver_hatches_dark_ground_only() {
        assert_eq!(ink_saver_share(0.45), None);
        assert_eq!(ink_saver_share(f64::NAN), None);
        let rule = EnergyRule::default();
        for darkness in [0.5, 0.6, 0.8, 0.9, 1.0] {
            let ink = ink_saver_share(darkness).unwrap();
            assert!(ink <= darkness + 1e-12 && ink > 0.3, "{darkness}: {ink}");
            let solid = rule.darkness_of_gray(1.0 - darkness);
            let hatched = rule.darkness_of_gray(1.0 - ink);
            assert_eq!(hatched, solid - INK_SAVER_LOSS, "{darkness}: {ink}");
        }
    }

    #[test]
    fn bands_are_round_ended_capsules() {
        let d = {
            let mut d = Drawing::new(10.0, 4.0).unwrap();
            d.fill(band_path(&[(2.0, 2.0), (8.0, 2.0)], 1.0), Paint::Grey(0.0));
            d
        };
        let img = hpl_print::raster::render(&d, 20.0).unwrap();
        let at = |x: f64, y: f64| img.get_pixel((x * 20.0) as u32, (y * 20.0) as u32).0[0];
        assert_eq!(at(5.0, 2.0), 0);
        assert_eq!(at(5.0, 2.9), 0);
        assert_eq!(at(5.0, 3.1), 255);
        assert_eq!(at(1.1, 2.0), 0, "a round end");
        assert_eq!(at(1.2, 1.2), 255, "round, not square");
    }
}
