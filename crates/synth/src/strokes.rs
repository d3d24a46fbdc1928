//! The stroke-level model of a child's arrow.
//!
//! A [`Glyph`] is what a pen leaves on paper: a list of [`Stroke`]s (polylines with per-point pen
//! pressure) plus optional filled polygons (filled triangle heads, blobs), in a unit box centred
//! on the origin with **y pointing down** (image convention) and the longer side of the ink's
//! bounding box equal to 1.
//!
//! # How a glyph is built
//! Every symbol is drawn in three steps, each with its own random choices:
//!
//! 1. **Body** — the part that carries the motion:
//!    * `up`: a shaft drawn bottom to top, straight or bowed, with low-frequency wobble
//!      (a sum of 2–3 sinusoids of 0.5–2 cycles per shaft) so it looks hand-drawn, not ruled;
//!      20 % of shafts overshoot past the head.
//!    * `forward_right`: a "turtle" path that starts going up and turns right, with a sharp
//!      corner (30 %), a rounded corner (35 %) or a smooth quarter arc ⤴ (35 %); the total turn
//!      is 90° ± ~12°, so the end (and the head) points sideways or diagonally.
//!    * `rotate_right`: an almost closed loop swept **clockwise as seen by the viewer** (the
//!      angle increases in y-down coordinates) through 270–350° (15 % overlap themselves,
//!      up to 400°), started at a uniformly random angle, oval (aspect 0.65–1.35) at a random
//!      tilt, slightly spiral (the radius drifts by ±12 % s.d. over the sweep) and wobbly.
//! 2. **Head** — placed at the end of the body, pointing along the direction of travel (the
//!    tangent, jittered by ~6° s.d.; loop heads are bent up to 15° inwards as children do).
//!    Styles and their weights for straight and arc arrows: open V as a separate stroke
//!    touching the tip (35 %), V continuing the body stroke (15 %), V detached from the shaft
//!    by a visible gap (12 %), closed triangle (12 %), filled triangle (12 %), a single barb
//!    (8 %), a blob/dot (6 %). Barbs have independent lengths and angles (half-angle 22–50°
//!    ± 8°) and a slight bow. Head size is 18–35 % of the body length, tiny (7–14 %) in 10 %
//!    and oversized (40–60 %) in 10 % of glyphs. Loop heads favour single barbs on the outer
//!    or inner side, and 15 % are tiny — the "hard to see" heads of the study.
//! 3. **Whole-glyph jitter** — 10 % of bodies are traced twice; the glyph is rotated (straight
//!    arrows ±20°, the others ±15°, normal with ~7° s.d.), stretched (aspect ×0.8–1.25) and
//!    normalised to the unit box.
//!
//! `down` is `up` flipped vertically, and `forward_left` / `rotate_left` are the left–right
//! mirror images of `forward_right` / `rotate_right` generated from the same random stream, so
//! the left and right classes have exactly mirrored distributions (a classifier cannot learn
//! anything but the direction).

use crate::util::{Rng, Wobble, chance, clamped_normal, int, normal, uni, weighted};
use hpl_core::Symbol;
use rand::SeedableRng;
use std::f32::consts::{FRAC_PI_2, PI, TAU};

type V2 = (f32, f32);

fn add(a: V2, b: V2) -> V2 {
    (a.0 + b.0, a.1 + b.1)
}
fn sub(a: V2, b: V2) -> V2 {
    (a.0 - b.0, a.1 - b.1)
}
fn mul(a: V2, k: f32) -> V2 {
    (a.0 * k, a.1 * k)
}
fn len(a: V2) -> f32 {
    (a.0 * a.0 + a.1 * a.1).sqrt()
}
fn unit(a: V2) -> V2 {
    let l = len(a).max(1e-9);
    (a.0 / l, a.1 / l)
}
/// Rotation by `ang` radians (positive = clockwise on screen, since y points down).
fn rot(a: V2, ang: f32) -> V2 {
    let (s, c) = ang.sin_cos();
    (a.0 * c - a.1 * s, a.0 * s + a.1 * c)
}

/// One point of a stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Horizontal position (unit box; +x right).
    pub x: f32,
    /// Vertical position (unit box; +y down).
    pub y: f32,
    /// Pen pressure in `(0, 1]`; the renderer maps it to width and darkness.
    pub pressure: f32,
}

/// One pen-down-to-pen-up movement.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    /// The polyline, in drawing order.
    pub points: Vec<Point>,
}

/// How the head of an arrow is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadStyle {
    /// Open V as its own stroke, touching the tip of the body.
    VJoined,
    /// Open V whose first barb continues the body stroke.
    VOneStroke,
    /// Open V drawn a little beyond the shaft, not touching it.
    VDetached,
    /// Outlined triangle.
    Closed,
    /// Filled triangle.
    Filled,
    /// Only one barb.
    SingleBarb,
    /// A blob or dot instead of a head.
    Blob,
}

/// Where the head is and which way it points, in the glyph's final coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadInfo {
    /// Tip of the head.
    pub apex: (f32, f32),
    /// Unit vector of the direction the head points (direction of travel at the end).
    pub direction: (f32, f32),
    /// Drawing style.
    pub style: HeadStyle,
}

/// A hand-drawn symbol as strokes in the unit box (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Glyph {
    /// Pen strokes.
    pub strokes: Vec<Stroke>,
    /// Filled polygons (triangle heads, blobs), drawn with the same pen.
    pub fills: Vec<Vec<(f32, f32)>>,
    /// Centre line of the body (shaft, arc or loop) in drawing order, without the head.
    pub body: Vec<(f32, f32)>,
    /// The head.
    pub head: HeadInfo,
}

impl Glyph {
    /// Applies a point transform to everything (strokes, fills, body, head).
    pub fn map(&self, f: impl Fn(f32, f32) -> (f32, f32)) -> Glyph {
        let strokes = self
            .strokes
            .iter()
            .map(|s| Stroke {
                points: s
                    .points
                    .iter()
                    .map(|p| {
                        let (x, y) = f(p.x, p.y);
                        Point {
                            x,
                            y,
                            pressure: p.pressure,
                        }
                    })
                    .collect(),
            })
            .collect();
        let fills = self
            .fills
            .iter()
            .map(|poly| poly.iter().map(|&(x, y)| f(x, y)).collect())
            .collect();
        let body = self.body.iter().map(|&(x, y)| f(x, y)).collect();
        let (ax, ay) = self.head.apex;
        let apex = f(ax, ay);
        let probe = f(
            ax + self.head.direction.0 * 1e-2,
            ay + self.head.direction.1 * 1e-2,
        );
        Glyph {
            strokes,
            fills,
            body,
            head: HeadInfo {
                apex,
                direction: unit(sub(probe, apex)),
                style: self.head.style,
            },
        }
    }

    /// The left–right mirror image (x → −x).
    pub fn mirrored_x(&self) -> Glyph {
        self.map(|x, y| (-x, y))
    }

    /// Bounding box of all points: `(x0, y0, x1, y1)`.
    pub fn bounds(&self) -> (f32, f32, f32, f32) {
        let mut b = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
        let pts = self
            .strokes
            .iter()
            .flat_map(|s| s.points.iter().map(|p| (p.x, p.y)))
            .chain(self.fills.iter().flatten().copied());
        for (x, y) in pts {
            b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
        }
        if b.0 > b.2 { (0.0, 0.0, 0.0, 0.0) } else { b }
    }
}

/// The glyph for a symbol from a seed (see [`generate`]).
pub fn glyph(symbol: Symbol, seed: u64) -> Glyph {
    let mut rng = Rng::seed_from_u64(seed);
    generate(symbol, &mut rng)
}

/// Draws one random glyph of `symbol` from the random stream.
pub fn generate(symbol: Symbol, rng: &mut Rng) -> Glyph {
    match symbol {
        Symbol::Up => straight(rng),
        Symbol::Down => straight(rng).map(|x, y| (x, -y)),
        Symbol::ForwardRight => arc(rng),
        Symbol::ForwardLeft => arc(rng).mirrored_x(),
        Symbol::RotateRight => rotation(rng),
        Symbol::RotateLeft => rotation(rng).mirrored_x(),
    }
}

/// A glyph under construction (canonical orientation, arbitrary scale).
struct Builder {
    strokes: Vec<Vec<V2>>,
    fills: Vec<Vec<V2>>,
    body: Vec<V2>,
    head: HeadInfo,
}

/// Resamples a polyline to points roughly `step` apart.
fn resample(pts: &[V2], step: f32) -> Vec<V2> {
    let mut out = vec![pts[0]];
    for w in pts.windows(2) {
        let d = len(sub(w[1], w[0]));
        let n = (d / step).ceil().max(1.0) as usize;
        for k in 1..=n {
            let t = k as f32 / n as f32;
            out.push(add(w[0], mul(sub(w[1], w[0]), t)));
        }
    }
    out
}

fn path_length(pts: &[V2]) -> f32 {
    pts.windows(2).map(|w| len(sub(w[1], w[0]))).sum()
}

/// Offsets points along the local normal by a low-frequency wobble of arc length.
fn wobble(pts: &mut [V2], amp: f32, rng: &mut Rng) {
    if pts.len() < 3 || amp <= 0.0 {
        return;
    }
    let total = path_length(pts).max(1e-6);
    let w = Wobble::new(rng, amp, 0.4, 2.2 * total.max(1.0));
    let orig = pts.to_vec();
    let mut s = 0.0;
    for i in 0..orig.len() {
        if i > 0 {
            s += len(sub(orig[i], orig[i - 1]));
        }
        let a = orig[i.saturating_sub(1)];
        let b = orig[(i + 1).min(orig.len() - 1)];
        let t = unit(sub(b, a));
        let n = (-t.1, t.0);
        pts[i] = add(orig[i], mul(n, w.at(s / total)));
    }
}

/// Point at arc length `s` from the start, and the tangent there.
fn point_at(pts: &[V2], s: f32) -> (V2, V2, usize) {
    let mut acc = 0.0;
    for (i, w) in pts.windows(2).enumerate() {
        let d = len(sub(w[1], w[0]));
        if acc + d >= s && d > 0.0 {
            let t = (s - acc) / d;
            return (
                add(w[0], mul(sub(w[1], w[0]), t)),
                unit(sub(w[1], w[0])),
                i + 1,
            );
        }
        acc += d;
    }
    let n = pts.len();
    (pts[n - 1], end_tangent(pts), n)
}

/// Direction of travel at the end of a path (over the last few percent of its length).
fn end_tangent(pts: &[V2]) -> V2 {
    let n = pts.len();
    let last = pts[n - 1];
    let total = path_length(pts);
    let mut i = n - 1;
    while i > 0 && len(sub(last, pts[i])) < 0.03 * total.max(1e-6) {
        i -= 1;
    }
    unit(sub(last, pts[i]))
}

/// A bowed barb from `from` in direction `d` with length `l`.
fn barb(from: V2, d: V2, l: f32, rng: &mut Rng) -> Vec<V2> {
    let end = add(from, mul(d, l));
    let bow = clamped_normal(rng, 0.08, 0.2) * l;
    let n = (-d.1, d.0);
    let mid = add(add(from, mul(d, l * 0.5)), mul(n, bow));
    let mut pts = Vec::with_capacity(9);
    for k in 0..=8 {
        let t = k as f32 / 8.0;
        // Quadratic Bézier from, mid (as control through which the curve passes), end.
        let c = sub(mul(mid, 2.0), mul(add(from, end), 0.5));
        let a = mul(from, (1.0 - t) * (1.0 - t));
        let b = mul(c, 2.0 * t * (1.0 - t));
        let e = mul(end, t * t);
        pts.push(add(add(a, b), e));
    }
    pts
}

/// Which barbs of a V to draw: A is `rot(back, +α)` (the outer side of a clockwise loop).
#[derive(Clone, Copy, PartialEq)]
enum Barbs {
    Both,
    OnlyA,
    OnlyB,
}

fn pick_style(rng: &mut Rng, loop_like: bool) -> HeadStyle {
    use HeadStyle::*;
    let styles = [
        VJoined, VOneStroke, VDetached, Closed, Filled, SingleBarb, Blob,
    ];
    let w: [f32; 7] = if loop_like {
        [0.30, 0.20, 0.08, 0.10, 0.10, 0.15, 0.07]
    } else {
        [0.35, 0.15, 0.12, 0.12, 0.12, 0.08, 0.06]
    };
    styles[weighted(rng, &w)]
}

fn head_size(rng: &mut Rng, tiny_p: f32, big_p: f32, normal_range: (f32, f32)) -> f32 {
    let x = rng_f(rng);
    if x < tiny_p {
        uni(rng, 0.06, 0.13)
    } else if x < tiny_p + big_p {
        uni(rng, 0.4, 0.58)
    } else {
        uni(rng, normal_range.0, normal_range.1)
    }
}

fn rng_f(rng: &mut Rng) -> f32 {
    uni(rng, 0.0, 1.0)
}

/// Adds a head at the end of the body (stroke 0 of the builder).
fn add_head(b: &mut Builder, dir: V2, size: f32, style: HeadStyle, barbs: Barbs, rng: &mut Rng) {
    let apex0 = *b.strokes[0].last().expect("body has points");
    let back = mul(dir, -1.0);
    let base_angle = uni(rng, 22f32, 50.0).to_radians();
    let alpha_a =
        (base_angle + clamped_normal(rng, 4f32.to_radians(), 8f32.to_radians())).max(0.25);
    let alpha_b =
        (base_angle + clamped_normal(rng, 4f32.to_radians(), 8f32.to_radians())).max(0.25);
    let la = size * uni(rng, 0.8, 1.2);
    let lb = size * uni(rng, 0.8, 1.2);
    let da = rot(back, alpha_a);
    let db = rot(back, -alpha_b);
    let jitter = (
        clamped_normal(rng, 0.008, 0.02),
        clamped_normal(rng, 0.008, 0.02),
    );
    let mut apex = apex0;
    match style {
        HeadStyle::VJoined => {
            apex = add(apex0, jitter);
            let mut s: Vec<V2> = barb(apex, da, la, rng).into_iter().rev().collect();
            s.extend(barb(apex, db, lb, rng).into_iter().skip(1));
            b.strokes.push(s);
        }
        HeadStyle::VOneStroke => {
            let first = barb(apex, da, la, rng);
            if chance(rng, 0.5) {
                // Down one barb, back up to the tip, down the other: one pen movement.
                let mut back_up: Vec<V2> = barb(add(apex, jitter), da, la, rng);
                back_up.reverse();
                b.strokes[0].extend(first.into_iter().skip(1));
                b.strokes[0].extend(back_up.into_iter().skip(1));
                b.strokes[0].extend(barb(add(apex, jitter), db, lb, rng).into_iter().skip(1));
            } else {
                b.strokes[0].extend(first.into_iter().skip(1));
                b.strokes.push(barb(add(apex, jitter), db, lb, rng));
            }
        }
        HeadStyle::VDetached => {
            let gap = size.max(0.15) * uni(rng, 0.35, 0.6);
            let alpha_a = alpha_a.max(0.55);
            let alpha_b = alpha_b.max(0.55);
            apex = add(apex0, mul(dir, gap));
            let mut s: Vec<V2> = barb(apex, rot(back, alpha_a), la, rng)
                .into_iter()
                .rev()
                .collect();
            s.extend(barb(apex, rot(back, -alpha_b), lb, rng).into_iter().skip(1));
            b.strokes.push(s);
        }
        HeadStyle::Closed | HeadStyle::Filled => {
            let depth = la.min(lb) * base_angle.cos() * uni(rng, 0.5, 1.0);
            apex = add(apex0, mul(dir, depth));
            let ea = add(apex, mul(da, la));
            let eb = add(apex, mul(db, lb));
            let close = add(apex, mul(da, uni(rng, -0.03, 0.08) * la));
            let mut s = resample(&[apex, ea, eb, close], size / 8.0);
            wobble(&mut s, size * 0.03, rng);
            b.strokes.push(s);
            if style == HeadStyle::Filled {
                b.fills.push(vec![apex, ea, eb]);
            }
        }
        HeadStyle::SingleBarb => {
            let (d, l) = match barbs {
                Barbs::OnlyB => (db, lb),
                Barbs::OnlyA => (da, la),
                Barbs::Both => {
                    if chance(rng, 0.5) {
                        (da, la)
                    } else {
                        (db, lb)
                    }
                }
            };
            let l = l * 1.1;
            if chance(rng, 0.5) {
                b.strokes[0].extend(barb(apex, d, l, rng).into_iter().skip(1));
            } else {
                b.strokes.push(barb(add(apex, jitter), d, l, rng));
            }
        }
        HeadStyle::Blob => {
            let r = size * uni(rng, 0.18, 0.4);
            let c = add(apex0, mul(dir, r * 0.4));
            apex = add(c, mul(dir, r));
            let start = uni(rng, 0.0, TAU);
            let poly: Vec<V2> = (0..24)
                .map(|k| {
                    let a = start + TAU * k as f32 / 24.0;
                    let rr = r * (1.0 + 0.12 * (3.0 * a + start).sin());
                    add(c, (rr * a.cos(), rr * a.sin()))
                })
                .collect();
            let mut outline = poly.clone();
            outline.push(poly[0]);
            b.strokes.push(outline);
            b.fills.push(poly);
        }
    }
    b.head = HeadInfo {
        apex,
        direction: dir,
        style,
    };
}

/// Turns builder points into pressured strokes, applies global jitter and normalises.
fn finish(mut b: Builder, rng: &mut Rng, max_rotation_deg: f32) -> Glyph {
    // Sometimes the child goes over the body a second time.
    if chance(rng, 0.1) {
        let off = (
            clamped_normal(rng, 0.015, 0.03),
            clamped_normal(rng, 0.015, 0.03),
        );
        let mut again: Vec<V2> = b.body.iter().map(|&p| add(p, off)).collect();
        let scale = path_length(&again).max(0.1);
        wobble(&mut again, 0.01 * scale, rng);
        b.strokes.push(again);
    }
    let strokes: Vec<Stroke> = b
        .strokes
        .iter()
        .filter(|s| s.len() >= 2)
        .map(|s| pressured(s, rng))
        .collect();
    let g = Glyph {
        strokes,
        fills: b.fills,
        body: b.body,
        head: b.head,
    };
    let angle = clamped_normal(rng, 7f32.to_radians(), max_rotation_deg.to_radians());
    let stretch = (normal(rng) * 0.1).exp().clamp(0.8, 1.25);
    let g = g.map(|x, y| {
        let (x, y) = rot((x, y), angle);
        (x * stretch, y)
    });
    let (x0, y0, x1, y1) = g.bounds();
    let s = 1.0 / (x1 - x0).max(y1 - y0).max(1e-6);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    g.map(|x, y| ((x - cx) * s, (y - cy) * s))
}

/// Pressure along a stroke: a ramp-in, a plateau with slow variation and a lift-off taper.
fn pressured(pts: &[V2], rng: &mut Rng) -> Stroke {
    let n = pts.len();
    let base = uni(rng, 0.75, 1.0);
    let ramp = uni(rng, 0.03, 0.12);
    let taper = uni(rng, 0.05, 0.2);
    let start_p = uni(rng, 0.5, 0.9);
    let end_p = uni(rng, 0.4, 0.85);
    let w = Wobble::new(rng, 0.12, 0.5, 3.0);
    let points = pts
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            let t = if n > 1 {
                i as f32 / (n - 1) as f32
            } else {
                0.0
            };
            let mut p = base * (1.0 + w.at(t));
            if t < ramp {
                p *= start_p + (1.0 - start_p) * t / ramp;
            }
            if t > 1.0 - taper {
                p *= end_p + (1.0 - end_p) * (1.0 - t) / taper;
            }
            Point {
                x,
                y,
                pressure: p.clamp(0.15, 1.0),
            }
        })
        .collect();
    Stroke { points }
}

/// `up`: shaft drawn bottom to top, head at the top.
fn straight(rng: &mut Rng) -> Glyph {
    let length = 1.0;
    let mut shaft = resample(&[(0.0, 0.5), (0.0, -0.5)], 0.02);
    let bow = clamped_normal(rng, 0.025, 0.08);
    let n = shaft.len();
    for (i, p) in shaft.iter_mut().enumerate() {
        let t = i as f32 / (n - 1) as f32;
        p.0 += bow * (PI * t).sin();
    }
    let amp = if chance(rng, 0.4) {
        uni(rng, 0.01, 0.035)
    } else {
        uni(rng, 0.0, 0.01)
    };
    wobble(&mut shaft, amp, rng);
    let style = pick_style(rng, false);
    let size = head_size(rng, 0.1, 0.1, (0.18, 0.35));
    build_with_head(shaft, length, style, size, Barbs::Both, 0.0, rng, 20.0)
}

/// Builds a glyph from a body path: optional overshoot, head, finish.
#[allow(clippy::too_many_arguments)]
fn build_with_head(
    path: Vec<V2>,
    length: f32,
    style: HeadStyle,
    size: f32,
    barbs: Barbs,
    inward_bend: f32,
    rng: &mut Rng,
    max_rotation_deg: f32,
) -> Glyph {
    let total = path_length(&path);
    // Overshoot: the head sits a little before the end of the body, which pokes through.
    let overshoot = if chance(rng, 0.2) && !matches!(style, HeadStyle::Blob) {
        uni(rng, 0.03, 0.1) * length
    } else {
        0.0
    };
    let (body_to_head, dir_at, cut) = if overshoot > 0.0 {
        let (p, t, i) = point_at(&path, total - overshoot);
        let mut v = path[..i].to_vec();
        v.push(p);
        (v, t, i)
    } else {
        (path.clone(), end_tangent(&path), path.len())
    };
    let dir = rot(
        dir_at,
        clamped_normal(rng, 6f32.to_radians(), 15f32.to_radians()) + inward_bend,
    );
    let mut b = Builder {
        strokes: vec![body_to_head],
        fills: vec![],
        body: path.clone(),
        head: HeadInfo {
            apex: (0.0, 0.0),
            direction: dir,
            style,
        },
    };
    add_head(&mut b, dir, size * length, style, barbs, rng);
    if overshoot > 0.0 {
        let tail = path[cut.saturating_sub(1)..].to_vec();
        if tail.len() >= 2 {
            // Continue the body past the head as part of the first stroke when it ended there.
            if b.strokes[0].len() == cut + 1 {
                b.strokes[0].extend(tail.into_iter().skip(1));
            } else {
                b.strokes.push(tail);
            }
        }
    }
    finish(b, rng, max_rotation_deg)
}

/// Path of a turtle: straight pieces and arcs given as `(length, total turn)`.
fn turtle(start: V2, heading: f32, pieces: &[(f32, f32)], step: f32) -> Vec<V2> {
    let mut pts = vec![start];
    let mut p = start;
    let mut h = heading;
    for &(l, turn) in pieces {
        if l <= 1e-6 {
            h += turn;
            continue;
        }
        let n = (l / step).ceil().max(1.0) as usize;
        let dl = l / n as f32;
        let dh = turn / n as f32;
        for _ in 0..n {
            h += dh * 0.5;
            p = add(p, (dl * h.cos(), dl * h.sin()));
            h += dh * 0.5;
            pts.push(p);
        }
    }
    pts
}

/// `forward_right`: goes up, turns right (sharp, rounded or as a quarter arc).
fn arc(rng: &mut Rng) -> Glyph {
    let up = -FRAC_PI_2;
    let h0 = up + clamped_normal(rng, 5f32.to_radians(), 15f32.to_radians());
    let turn = FRAC_PI_2 + clamped_normal(rng, 10f32.to_radians(), 22f32.to_radians());
    let step = 0.015;
    let kind = weighted(rng, &[0.3, 0.35, 0.35]);
    let v = uni(rng, 0.5, 1.0);
    let hz = uni(rng, 0.35, 0.8);
    let pieces: Vec<(f32, f32)> = match kind {
        0 => vec![(v, 0.0), (0.0, turn), (hz, clamped_normal(rng, 0.1, 0.3))],
        1 => {
            let r = uni(rng, 0.08, 0.35) * v.min(hz);
            vec![
                (v - r, 0.0),
                (r * turn, turn),
                ((hz - r).max(0.05), clamped_normal(rng, 0.1, 0.3)),
            ]
        }
        _ => {
            let radius = uni(rng, 0.5, 0.9);
            let sweep = (turn + clamped_normal(rng, 0.1, 0.25))
                .clamp(70f32.to_radians(), 115f32.to_radians());
            vec![
                (uni(rng, 0.0, 0.25), 0.0),
                (radius * sweep, sweep),
                (uni(rng, 0.0, 0.25), 0.0),
            ]
        }
    };
    let mut path = turtle((0.0, 0.0), h0, &pieces, step);
    let l = path_length(&path);
    let amp = if chance(rng, 0.4) {
        uni(rng, 0.01, 0.03)
    } else {
        uni(rng, 0.0, 0.01)
    } * l;
    wobble(&mut path, amp, rng);
    let (x0, y0, x1, y1) = bounds(&path);
    let extent = (x1 - x0).max(y1 - y0);
    let style = pick_style(rng, false);
    let size = head_size(rng, 0.1, 0.1, (0.18, 0.35));
    build_with_head(path, extent, style, size, Barbs::Both, 0.0, rng, 15.0)
}

fn bounds(pts: &[V2]) -> (f32, f32, f32, f32) {
    pts.iter()
        .fold((f32::MAX, f32::MAX, f32::MIN, f32::MIN), |b, &(x, y)| {
            (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y))
        })
}

/// `rotate_right`: an almost closed clockwise loop with the head at its end.
fn rotation(rng: &mut Rng) -> Glyph {
    let aspect = uni(rng, 0.65, 1.35);
    let (rx, ry) = (0.5, 0.5 * aspect);
    let tilt = uni(rng, 0.0, PI);
    let start = uni(rng, 0.0, TAU);
    let sweep = if chance(rng, 0.15) {
        uni(rng, 350.0f32, 400.0).to_radians()
    } else {
        uni(rng, 270.0f32, 350.0).to_radians()
    };
    let drift = clamped_normal(rng, 0.12, 0.3);
    let n = int(rng, 90, 140);
    let noise_amp = uni(rng, 0.0, 0.06);
    let noise = Wobble::new(rng, noise_amp, 1.0, 3.0);
    let path: Vec<V2> = (0..=n)
        .map(|i| {
            let t = i as f32 / n as f32;
            // Increasing angle in y-down coordinates is clockwise for the viewer.
            let a = start + sweep * t;
            let m = 1.0 + drift * (t - 0.5) + noise.at(t);
            rot((rx * m * a.cos(), ry * m * a.sin()), tilt)
        })
        .collect();
    let style = pick_style(rng, true);
    let size = head_size(rng, 0.15, 0.08, (0.15, 0.35));
    let barbs = if chance(rng, 0.6) {
        Barbs::OnlyA
    } else {
        Barbs::OnlyB
    };
    let inward = uni(rng, 0.0, 15f32.to_radians());
    build_with_head(path, 1.0, style, size, barbs, inward, rng, 15.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed_area(pts: &[(f32, f32)]) -> f32 {
        let n = pts.len();
        (0..n)
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f32>()
            / 2.0
    }

    fn centroid(pts: &[(f32, f32)]) -> (f32, f32) {
        let n = pts.len() as f32;
        let s = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        (s.0 / n, s.1 / n)
    }

    #[test]
    fn rotate_right_loops_clockwise_on_screen() {
        for seed in 0..300 {
            // In y-down coordinates a positive shoelace area is clockwise for the viewer.
            let r = glyph(Symbol::RotateRight, seed);
            assert!(signed_area(&r.body) > 0.0, "seed {seed}");
            let l = glyph(Symbol::RotateLeft, seed);
            assert!(signed_area(&l.body) < 0.0, "seed {seed}");
        }
    }

    #[test]
    fn rotation_heads_point_along_travel() {
        for seed in 0..300 {
            for (sym, sign) in [(Symbol::RotateRight, 1.0), (Symbol::RotateLeft, -1.0)] {
                let g = glyph(sym, seed);
                let end = *g.body.last().unwrap();
                let c = centroid(&g.body);
                let r = sub(end, c);
                let d = g.head.direction;
                // r × d > 0 is clockwise motion in y-down coordinates.
                let cross = r.0 * d.1 - r.1 * d.0;
                assert!(cross * sign > 0.0, "{sym} seed {seed}");
                let t = end_tangent(&g.body);
                assert!(t.0 * d.0 + t.1 * d.1 > 0.5, "{sym} seed {seed}");
            }
        }
    }

    #[test]
    fn straight_heads_point_the_right_way() {
        for seed in 0..300 {
            let up = glyph(Symbol::Up, seed);
            let c = centroid(&up.body);
            assert!(up.head.apex.1 < c.1, "seed {seed}");
            assert!(up.head.direction.1 < -0.7, "seed {seed}");
            let down = glyph(Symbol::Down, seed);
            let c = centroid(&down.body);
            assert!(down.head.apex.1 > c.1, "seed {seed}");
            assert!(down.head.direction.1 > 0.7, "seed {seed}");
        }
    }

    #[test]
    fn arcs_turn_the_right_way() {
        for seed in 0..300 {
            let g = glyph(Symbol::ForwardRight, seed);
            assert!(g.head.direction.0 > 0.3, "seed {seed}: {:?}", g.head);
            let start = g.body[0];
            let end = *g.body.last().unwrap();
            assert!(end.0 > start.0 && end.1 < start.1, "seed {seed}");
            let l = glyph(Symbol::ForwardLeft, seed);
            assert!(l.head.direction.0 < -0.3, "seed {seed}");
        }
    }

    #[test]
    fn left_classes_are_mirrored_right_classes() {
        for seed in 0..50 {
            for (left, right) in [
                (Symbol::ForwardLeft, Symbol::ForwardRight),
                (Symbol::RotateLeft, Symbol::RotateRight),
            ] {
                let l = glyph(left, seed);
                let r = glyph(right, seed).mirrored_x();
                assert_eq!(l.strokes, r.strokes);
                assert_eq!(l.fills, r.fills);
            }
        }
    }

    #[test]
    fn glyphs_are_normalised_and_finite() {
        for seed in 0..200 {
            for s in Symbol::ALL {
                let g = glyph(s, seed);
                let (x0, y0, x1, y1) = g.bounds();
                assert!(((x1 - x0).max(y1 - y0) - 1.0).abs() < 1e-3);
                assert!(x0 >= -0.51 && y0 >= -0.51 && x1 <= 0.51 && y1 <= 0.51);
                for st in &g.strokes {
                    assert!(st.points.len() >= 2);
                    for p in &st.points {
                        assert!(p.x.is_finite() && p.y.is_finite());
                        assert!(p.pressure > 0.0 && p.pressure <= 1.0);
                    }
                }
            }
        }
    }
}
