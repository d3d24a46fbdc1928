//! A second, independent stroke-level model of children's hand-drawn arrows.
//!
//! This module was written independently of [`crate::strokes`]: only its output types
//! ([`Glyph`], [`Stroke`], [`Point`], [`HeadInfo`], [`HeadStyle`]) were read, not its model or
//! its generation code, and the design comes from the written description of the six symbols
//! and of how 9–12-year-olds draw them (`shared/reference/symbols.md`). It exists so that a model
//! trained on one generator can be tested on drawings of the other, and so that training sees
//! two people's ideas of variety.
//!
//! # Model
//!
//! Every glyph is drawn by a simulated child ([`glyph`] seeds a ChaCha8 generator from the
//! symbol and the seed). The child has a *hand*: a pen pressure (0.45–0.95), a low-frequency
//! wobble of the pen (amplitude log-uniform 0.002–0.018 of the glyph size, 10 % of children
//! shaky at 0.018–0.026; 0.7–3 waves per unit length), a tremor (0–0.003, 12–30 waves per unit)
//! and a handedness (88 % right-handed: they slant the top of straight shafts a little to the
//! right, mean +3°, and start 70 % of their V heads from the left barb; left-handers lean −2°
//! and prefer the other barb). The wobble fades out over the first 0.05 and the last 0.12 of
//! each path: a child aims the end of a line.
//!
//! Bodies are drawn by a *turtle* that walks with a heading (y down, so a growing heading turns
//! clockwise on screen) through straight runs, arcs whose curvature changes linearly, and sharp
//! corners; wobble is added along the normal of the path. The head is attached to the end of
//! the body, pointing along the end tangent turned by a *tilt*.
//!
//! * `up` / `down`: a shaft of length 1 pointing up or down (heading noise N(0, 3°)), straight
//!   (50 %), bowed by up to ±0.25 rad (35 %) or S-shaped (15 %). Up shafts are drawn top to
//!   bottom 55 % of the time, down shafts 10 % (children pull lines towards themselves). Slant
//!   N(lean, 7°) clipped to ±20°, width ×0.8–1.25, shear ±0.08. Head tilt N(0, 6°) clipped to
//!   ±15°, or 15 % of the time 10–20° to either side.
//! * `forward_right` / `forward_left`: the pen goes up and turns right (left). Shape: a sharp
//!   L-like corner (35 %; a pen lift at the corner in 35 % of those, the vertical overshooting
//!   the corner by up to 0.06, the horizontal drawn first in 20 % of the lifts), a rounded
//!   corner of radius 12–45 % of the shorter leg (35 %), or a ⤴-like arc (30 %; curvature
//!   changing ×0.7–1.4, a straight lead-in of up to 0.25 of the vertical part 50 %, a run-out
//!   40 %). Vertical part 0.45–1.7 × the horizontal one (log-uniform), so long and short
//!   uprights. Start heading −5°…+14° off vertical towards the turn. After a sharp corner the
//!   last leg heads −12°…+10° from the horizontal (80 %; + is falling) or rises 12–30° (20 %);
//!   after a rounded corner or arc −15°…+10° (70 %), falls 10–30° (15 %: a hook, its head
//!   pointing diagonally down, its last leg ×0.5–0.8) or rises 12–28° (15 %: head diagonally
//!   up). Drawn from the head end 10 %. Slant N(0, 4°) clipped to ±10°, width ×0.8–1.25, shear
//!   ±0.08. Tilt as for straight arrows.
//! * `rotate_right` / `rotate_left`: a loop of radius 0.5 turning clockwise (counter-clockwise)
//!   on screen, started anywhere (50 % near the top ±45°, 50 % uniformly), sweep 270–350°
//!   (85 %) or 350–420°, overlapping itself (15 %); curvature constant ±15 % (75 %), tightening
//!   ×1.3–1.8 (12 %: a spiral whose head ends inside) or loosening ×0.55–0.77 (13 %: head
//!   outside). The end curls further inwards (15 %) or runs out straight (15 %); a short
//!   straight lead-in 12 %. The loop is squashed to an oval along a random axis (×0.6–1, 15 %
//!   ×0.45–0.6). Drawn backwards from the head 12 %. Tilt N(0, 8°) clipped to ±16°, plus 20 %
//!   of the time 10–25° either way, at most ±30°. Blob heads are never used on loops: on a loop
//!   a dot would not tell ↻ from ↺.
//!
//! Head size is a fraction of the shaft (of the mean leg for arcs, ×0.8 on ⤴-like arcs; of the
//! diameter for loops): 84 % log-uniform 0.15–0.42 (loops 80 % 0.12–0.30), 8 % oversized
//! 0.4–0.6 (loops 10 % 0.3–0.45), 8 % tiny 0.06–0.13 (loops 10 % 0.06–0.11, "hard to see");
//! triangles are drawn at 0.8 × that. Barbs are 0.8–1.2 × that (15 % of heads 0.6–1.4:
//! lopsided), each at 22–48° (triangles 22–35°) ± 8° from the head axis but kept 10–65° off the
//! backward tangent, each bowed by up to ±12 % of its length.
//!
//! Head styles (weights straight / arc / loop): [`HeadStyle::VJoined`] .30/.30/.34 — a V
//! touching the tip (±0.012), 25 % of them as two separate barbs (each drawn outwards 70 %),
//! 15 % with the shaft overshooting the V by 0.02–0.08; [`HeadStyle::VOneStroke`] .22/.24/.28
//! — the body stroke runs on into the first barb, the second barb is its own stroke (outwards
//! 60 %); [`HeadStyle::VDetached`] .08/.07/.06 — a V 15–45 % of a barb (at most 0.12) beyond
//! the tip; [`HeadStyle::Closed`] .14/.13/.11 — a triangle outline in one stroke (50 %), as V
//! plus base (35 %) or as two barbs plus base (15 %), the shaft piercing into it 15 %;
//! [`HeadStyle::Filled`] .12/.12/.11 — a filled polygon, outlined 70 %, scribbled over 35 %;
//! [`HeadStyle::SingleBarb`] .07/.07/.10 — one barb on a random side, continuing the body
//! stroke 50 %; [`HeadStyle::Blob`] .07/.07/0 — a filled irregular disc (radius 0.15–0.35 of a
//! barb, at most 0.08; 35 % a dot of 0.012–0.025), scribbled round half the time.
//!
//! Pen habits on top of that: the head is drawn before the body 15 % (arrows) / 8 % (loops); a
//! pen-landing hook of 0.008–0.02 starts 12 % of strokes and a flick ends 8 %; a long body
//! stroke is interrupted by a hesitation (lift and resume with a small offset and overlap) 10 %;
//! part of the body is retraced as an extra stroke 7 %; an open V is corrected by drawing it
//! again slightly off 5 %. Pressure rises over the first 3–12 % of each stroke from 45–80 % of
//! the stroke's level, drifts ±2–8 % and falls over the last 5–20 % to 35–80 %.
//!
//! # Output
//!
//! Normalised like every glyph: the ink bounding box is centred on the origin with its longer
//! side 1; strokes and body are resampled to a spacing of 0.01. `body` is the centre line from
//! the tail to the head end (tail first even when the child drew it the other way round);
//! `head.direction` is the way the head visibly points, the bisector of its barbs (for single
//! barbs and blobs the tilted end tangent).

use crate::strokes::{Glyph, HeadInfo, HeadStyle, Point, Stroke};
use hpl_core::Symbol;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f32::consts::{FRAC_PI_2, PI, TAU};

type P = (f32, f32);

/// Sampling step of the turtle, in raw (pre-normalisation) units.
const RAW_STEP: f32 = 0.004;
/// Point spacing of the output, in normalised units.
const OUT_STEP: f32 = 0.01;

/// Head styles in the order of the weight tables.
const STYLES: [HeadStyle; 7] = [
    HeadStyle::VJoined,
    HeadStyle::VOneStroke,
    HeadStyle::VDetached,
    HeadStyle::Closed,
    HeadStyle::Filled,
    HeadStyle::SingleBarb,
    HeadStyle::Blob,
];
const STRAIGHT_STYLES: [f32; 7] = [0.30, 0.22, 0.08, 0.14, 0.12, 0.07, 0.07];
const ARC_STYLES: [f32; 7] = [0.30, 0.24, 0.07, 0.13, 0.12, 0.07, 0.07];
const LOOP_STYLES: [f32; 7] = [0.34, 0.28, 0.06, 0.11, 0.11, 0.10, 0.0];

/// The glyph for a symbol from a seed.
///
/// Deterministic for `(symbol, seed)`; see the module docs for the model.
pub fn glyph(symbol: Symbol, seed: u64) -> Glyph {
    let salt = 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(symbol.index() as u64 + 1);
    let mut d = Dice(ChaCha8Rng::seed_from_u64(
        seed.rotate_left(17) ^ salt ^ 0x5ec0_d4a2,
    ));
    let hand = ChildHand::new(&mut d);
    let sketch = match symbol {
        Symbol::Up => straight(&mut d, &hand, -1.0),
        Symbol::Down => straight(&mut d, &hand, 1.0),
        Symbol::ForwardRight => corner_arrow(&mut d, &hand, 1.0),
        Symbol::ForwardLeft => corner_arrow(&mut d, &hand, -1.0),
        Symbol::RotateRight => loop_arrow(&mut d, &hand, 1.0),
        Symbol::RotateLeft => loop_arrow(&mut d, &hand, -1.0),
    };
    finish(sketch, &mut d, &hand)
}

// ---------------------------------------------------------------------------------------------
// Randomness and geometry helpers

struct Dice(ChaCha8Rng);

impl Dice {
    /// Uniform in `[a, b)` (or `a` when the range is empty).
    fn u(&mut self, a: f32, b: f32) -> f32 {
        if b > a { self.0.random_range(a..b) } else { a }
    }
    /// Log-uniform in `[a, b)`, both positive.
    fn log_u(&mut self, a: f32, b: f32) -> f32 {
        self.u(a.ln(), b.ln()).exp()
    }
    fn chance(&mut self, p: f32) -> bool {
        self.0.random::<f32>() < p
    }
    fn sign(&mut self) -> f32 {
        if self.chance(0.5) { 1.0 } else { -1.0 }
    }
    /// Normal with mean 0 and standard deviation `sd` (Box–Muller).
    fn normal(&mut self, sd: f32) -> f32 {
        let u1 = self.u(1e-6, 1.0);
        let u2 = self.u(0.0, 1.0);
        sd * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }
    /// An index drawn with the given (non-negative, not all zero) weights.
    fn pick(&mut self, weights: &[f32]) -> usize {
        let total: f32 = weights.iter().sum();
        let mut r = self.u(0.0, total);
        for (i, &w) in weights.iter().enumerate() {
            if r < w {
                return i;
            }
            r -= w;
        }
        weights.iter().rposition(|&w| w > 0.0).unwrap_or(0)
    }
}

fn deg(a: f32) -> f32 {
    a.to_radians()
}
fn add(a: P, b: P) -> P {
    (a.0 + b.0, a.1 + b.1)
}
fn sub(a: P, b: P) -> P {
    (a.0 - b.0, a.1 - b.1)
}
fn scale(a: P, k: f32) -> P {
    (a.0 * k, a.1 * k)
}
fn len(a: P) -> f32 {
    a.0.hypot(a.1)
}
fn norm(a: P) -> P {
    let l = len(a);
    if l > 1e-9 {
        scale(a, 1.0 / l)
    } else {
        (1.0, 0.0)
    }
}
fn lerp(a: P, b: P, t: f32) -> P {
    (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
}
/// Rotates by `a` radians; with y down a positive angle turns clockwise on screen.
fn rot(v: P, a: f32) -> P {
    let (s, c) = a.sin_cos();
    (v.0 * c - v.1 * s, v.0 * s + v.1 * c)
}
fn dir_of(heading: f32) -> P {
    (heading.cos(), heading.sin())
}
fn path_len(p: &[P]) -> f32 {
    p.windows(2).map(|w| len(sub(w[1], w[0]))).sum()
}

/// Uniform arc-length resampling with spacing at most `step` (first and last points kept).
fn resample(path: &[P], step: f32) -> Vec<P> {
    if path.len() < 2 {
        return path.to_vec();
    }
    let total = path_len(path);
    if total < 1e-6 {
        return vec![path[0], *path.last().unwrap()];
    }
    let n = (total / step).ceil().max(1.0) as usize;
    let h = total / n as f32;
    let mut out = Vec::with_capacity(n + 1);
    out.push(path[0]);
    let mut seg = 0;
    let mut seg_start = 0.0f32;
    for k in 1..n {
        let s = k as f32 * h;
        while seg + 1 < path.len() - 1 && seg_start + len(sub(path[seg + 1], path[seg])) < s {
            seg_start += len(sub(path[seg + 1], path[seg]));
            seg += 1;
        }
        let l = len(sub(path[seg + 1], path[seg])).max(1e-9);
        let t = ((s - seg_start) / l).clamp(0.0, 1.0);
        out.push(lerp(path[seg], path[seg + 1], t));
    }
    out.push(*path.last().unwrap());
    out
}

/// Point at arc length `back` from the end (or the start if the path is shorter).
fn point_from_end(path: &[P], back: f32) -> P {
    let mut acc = 0.0;
    for i in (1..path.len()).rev() {
        acc += len(sub(path[i], path[i - 1]));
        if acc >= back {
            return path[i - 1];
        }
    }
    path[0]
}

/// Unit direction of travel at the end of a path, over the last `back` of its length.
fn end_tangent(path: &[P], back: f32) -> P {
    norm(sub(*path.last().unwrap(), point_from_end(path, back)))
}

// ---------------------------------------------------------------------------------------------
// The child's hand

struct ChildHand {
    pressure: f32,
    wobble: f32,
    wobble_freq: (f32, f32),
    tremor: f32,
    right_handed: bool,
}

impl ChildHand {
    fn new(d: &mut Dice) -> ChildHand {
        let wobble = if d.chance(0.1) {
            d.u(0.018, 0.026)
        } else {
            d.log_u(0.002, 0.018)
        };
        let f0 = d.u(0.7, 1.6);
        ChildHand {
            pressure: d.u(0.45, 0.95),
            wobble,
            wobble_freq: (f0, f0 + d.u(0.5, 1.4)),
            tremor: d.u(0.0, 0.003),
            right_handed: d.chance(0.88),
        }
    }

    /// Moves the points of a finely sampled path along its normal by smooth noise: a few slow
    /// waves (`amp`) and a fast tremor.
    fn shake(&self, d: &mut Dice, path: &[P], amp: f32) -> Vec<P> {
        if path.len() < 3 {
            return path.to_vec();
        }
        let mut waves = Vec::with_capacity(6);
        for _ in 0..3 {
            waves.push((
                amp * d.u(0.3, 0.8),
                d.u(self.wobble_freq.0, self.wobble_freq.1),
                d.u(0.0, TAU),
            ));
        }
        for _ in 0..3 {
            waves.push((self.tremor * d.u(0.3, 0.7), d.u(12.0, 30.0), d.u(0.0, TAU)));
        }
        // The waves fade out smoothly over the first 0.05 and the last 0.12 of the path: a child
        // aims the end of a line, so it leaves in the intended direction.
        let total = path_len(path);
        let smooth = |x: f32| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let mut s = 0.0;
        let mut out = Vec::with_capacity(path.len());
        for i in 0..path.len() {
            if i > 0 {
                s += len(sub(path[i], path[i - 1]));
            }
            let a = path[i.saturating_sub(1)];
            let b = path[(i + 1).min(path.len() - 1)];
            let t = norm(sub(b, a));
            let n = (-t.1, t.0);
            let off: f32 = waves
                .iter()
                .map(|&(w, f, ph)| w * (TAU * f * s + ph).sin())
                .sum();
            let fade = smooth(s / 0.05) * smooth((total - s) / 0.12);
            out.push(add(path[i], scale(n, off * fade)));
        }
        out
    }
}

// ---------------------------------------------------------------------------------------------
// The turtle that walks the bodies

struct Turtle {
    pts: Vec<P>,
    heading: f32,
    corners: Vec<usize>,
}

impl Turtle {
    fn new(start: P, heading: f32) -> Turtle {
        Turtle {
            pts: vec![start],
            heading,
            corners: Vec::new(),
        }
    }
    fn pos(&self) -> P {
        *self.pts.last().unwrap()
    }
    fn forward(&mut self, length: f32) {
        if length <= 0.0 {
            return;
        }
        let n = (length / RAW_STEP).ceil().max(1.0) as usize;
        let step = scale(dir_of(self.heading), length / n as f32);
        for _ in 0..n {
            let p = add(self.pos(), step);
            self.pts.push(p);
        }
    }
    /// Walks `length` while turning by `turn` radians; the curvature changes linearly so that
    /// it is `ratio` times larger at the end than at the start.
    fn arc(&mut self, length: f32, turn: f32, ratio: f32) {
        if length <= 0.0 {
            self.heading += turn;
            return;
        }
        let n = (length / RAW_STEP).ceil().max(2.0) as usize;
        let w: Vec<f32> = (0..n)
            .map(|i| 1.0 + (ratio - 1.0) * (i as f32 + 0.5) / n as f32)
            .collect();
        let total: f32 = w.iter().sum();
        let ds = length / n as f32;
        for wi in w {
            let dh = turn * wi / total;
            self.heading += dh / 2.0;
            let p = add(self.pos(), scale(dir_of(self.heading), ds));
            self.pts.push(p);
            self.heading += dh / 2.0;
        }
    }
    fn corner(&mut self, turn: f32) {
        self.corners.push(self.pts.len() - 1);
        self.heading += turn;
    }
}

// ---------------------------------------------------------------------------------------------
// Sketch: raw strokes before the final transform

struct Sketch {
    strokes: Vec<Vec<P>>,
    fills: Vec<Vec<P>>,
    body: Vec<P>,
    apex: P,
    direction: P,
    style: HeadStyle,
    /// Row-major 2×2 matrix applied to everything at the end (slant, width, shear).
    affine: [f32; 4],
}

/// How a builder wants its head.
struct HeadSpec {
    weights: [f32; 7],
    /// Nominal barb length.
    size: f32,
    /// Angle between the end tangent and the head axis.
    tilt: f32,
    /// Probability that the body strokes are drawn from the head end.
    reverse_p: f32,
    /// Probability that the head strokes come before the body strokes.
    first_p: f32,
}

/// Head size as a fraction of the reference length (`typical` is the usual range).
fn head_fraction(d: &mut Dice, typical: (f32, f32)) -> f32 {
    let r = d.u(0.0, 1.0);
    if r < 0.08 {
        d.u(0.4, 0.6)
    } else if r < 0.16 {
        d.u(0.06, 0.13)
    } else {
        d.log_u(typical.0, typical.1)
    }
}

fn arrow_tilt(d: &mut Dice) -> f32 {
    if d.chance(0.15) {
        d.sign() * deg(d.u(10.0, 20.0))
    } else {
        d.normal(deg(6.0)).clamp(deg(-15.0), deg(15.0))
    }
}

fn slant_matrix(angle: f32, width: f32, shear: f32) -> [f32; 4] {
    // x' = R · Shear · Scale · x
    let (s, c) = angle.sin_cos();
    // Scale then shear: [[width, shear], [0, 1]]
    let m = [width, shear, 0.0, 1.0];
    [
        c * m[0] - s * m[2],
        c * m[1] - s * m[3],
        s * m[0] + c * m[2],
        s * m[1] + c * m[3],
    ]
}

/// `up` (`dy` = −1) or `down` (`dy` = +1).
fn straight(d: &mut Dice, hand: &ChildHand, dy: f32) -> Sketch {
    let heading0 = dy * FRAC_PI_2 + d.normal(deg(3.0)).clamp(deg(-8.0), deg(8.0));
    let length = 1.0;
    let start = (0.0, -dy * length / 2.0);
    let r = d.u(0.0, 1.0);
    let mut t;
    if r < 0.5 {
        t = Turtle::new(start, heading0);
        t.forward(length);
    } else if r < 0.85 {
        let bow = d.u(-0.25, 0.25);
        t = Turtle::new(start, heading0 - bow / 2.0);
        t.arc(length, bow, d.u(0.8, 1.25));
    } else {
        let a = d.u(0.08, 0.2) * d.sign();
        t = Turtle::new(start, heading0 - a / 2.0);
        t.arc(length / 2.0, a, 1.0);
        t.arc(length / 2.0, -a, 1.0);
    }
    let body = hand.shake(d, &t.pts, hand.wobble);
    let spec = HeadSpec {
        weights: STRAIGHT_STYLES,
        size: length * head_fraction(d, (0.15, 0.42)),
        tilt: arrow_tilt(d),
        reverse_p: if dy < 0.0 { 0.55 } else { 0.1 },
        first_p: 0.15,
    };
    let mut sketch = attach_head(d, hand, body.clone(), vec![body], &spec);
    let lean = if hand.right_handed { 3.0 } else { -2.0 };
    let slant = deg(lean + d.normal(7.0)).clamp(deg(-20.0), deg(20.0));
    sketch.affine = slant_matrix(slant, d.log_u(0.8, 1.25), d.u(-0.08, 0.08));
    sketch
}

/// `forward_right` (`s` = +1) or `forward_left` (`s` = −1).
fn corner_arrow(d: &mut Dice, hand: &ChildHand, s: f32) -> Sketch {
    let mut lh = 1.0;
    let lv = d.log_u(0.45, 1.7);
    // Lean of the first leg towards the turn, and the final heading below the horizontal
    // (negative: rising); the turn is what joins them.
    let lean = deg(d.u(-5.0, 14.0));
    let heading0 = -FRAC_PI_2 + s * lean;
    let shape = d.pick(&[0.35, 0.35, 0.30]);
    let r = d.u(0.0, 1.0);
    let fall = if shape == 0 {
        // A sharp corner is a right angle or opened up a little, never a hook.
        if r < 0.8 {
            deg(d.u(-12.0, 10.0))
        } else {
            deg(d.u(-30.0, -12.0))
        }
    } else if r < 0.7 {
        deg(d.u(-15.0, 10.0))
    } else if r < 0.85 {
        // A hook: over-turned, with a shorter run after the bend.
        lh *= d.u(0.5, 0.8);
        deg(d.u(10.0, 30.0))
    } else {
        deg(d.u(-28.0, -12.0))
    };
    let turn = FRAC_PI_2 + fall - lean;
    let mut t = Turtle::new((0.0, 0.0), heading0);
    let mut lift_at_corner = false;
    match shape {
        0 => {
            // Sharp L-like corner.
            t.forward(lv);
            t.corner(s * turn);
            t.forward(lh);
            lift_at_corner = d.chance(0.35);
        }
        1 => {
            // Rounded corner.
            let radius = d.u(0.12, 0.45) * lv.min(lh);
            t.forward(lv - radius);
            t.arc(radius * turn, s * turn, d.u(0.8, 1.25));
            t.forward(lh - radius);
        }
        _ => {
            // Quarter arc, maybe with a short straight lead-in and run-out.
            let lead = if d.chance(0.5) {
                d.u(0.0, 0.25) * lv
            } else {
                0.0
            };
            t.forward(lead);
            let radius = d.u(0.6, 1.0) * (lv + lh) / 2.0;
            t.arc(radius * turn, s * turn, d.log_u(0.7, 1.4));
            if d.chance(0.4) {
                t.forward(d.u(0.05, 0.25));
            }
        }
    }
    let body = hand.shake(d, &t.pts, hand.wobble);
    let mut body_strokes = vec![body.clone()];
    if lift_at_corner && let Some(&c) = t.corners.first() {
        // Pen lift at the corner: the vertical may overshoot the corner, and the horizontal
        // starts a little off and drifts back onto the line.
        let mut first = body[..=c].to_vec();
        let up = end_tangent(&first, 0.05);
        let over = d.u(0.0, 0.06);
        let corner = body[c];
        let n = (over / RAW_STEP).ceil() as usize;
        for k in 1..=n {
            first.push(add(corner, scale(up, over * k as f32 / n as f32)));
        }
        let off = scale(dir_of(d.u(0.0, TAU)), d.u(0.0, 0.03));
        let m = body.len() - c;
        let second: Vec<P> = body[c..]
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let k = (1.0 - i as f32 / (0.3 * m as f32)).max(0.0);
                add(p, scale(off, k))
            })
            .collect();
        body_strokes = vec![first, second];
        if d.chance(0.2) {
            body_strokes.reverse();
        }
    }
    let spec = HeadSpec {
        weights: ARC_STYLES,
        size: (lv + lh) / 2.0 * head_fraction(d, (0.15, 0.42)) * if shape == 2 { 0.8 } else { 1.0 },
        tilt: arrow_tilt(d),
        reverse_p: 0.1,
        first_p: 0.15,
    };
    let mut sketch = attach_head(d, hand, body, body_strokes, &spec);
    let slant = deg(d.normal(4.0)).clamp(deg(-10.0), deg(10.0));
    sketch.affine = slant_matrix(slant, d.log_u(0.8, 1.25), d.u(-0.08, 0.08));
    sketch
}

/// `rotate_right` (`s` = +1, clockwise on screen) or `rotate_left` (`s` = −1).
fn loop_arrow(d: &mut Dice, hand: &ChildHand, s: f32) -> Sketch {
    let radius = 0.5;
    let psi = if d.chance(0.5) {
        -FRAC_PI_2 + d.u(deg(-45.0), deg(45.0))
    } else {
        d.u(-PI, PI)
    };
    let mut t = Turtle::new(scale(dir_of(psi), radius), psi + s * FRAC_PI_2);
    if d.chance(0.12) {
        // A short straight lead-in, drawn before the pen starts turning.
        let lead = d.u(0.05, 0.15);
        t = Turtle::new(
            sub(scale(dir_of(psi), radius), scale(dir_of(t.heading), lead)),
            t.heading,
        );
        t.forward(lead);
    }
    let sweep = if d.chance(0.85) {
        deg(d.u(270.0, 350.0))
    } else {
        deg(d.u(350.0, 420.0))
    };
    let r = d.u(0.0, 1.0);
    let ratio = if r < 0.75 {
        d.u(0.85, 1.15)
    } else if r < 0.87 {
        d.u(1.3, 1.8)
    } else {
        d.u(0.55, 0.77)
    };
    t.arc(radius * sweep, s * sweep, ratio);
    let r = d.u(0.0, 1.0);
    if r < 0.15 {
        t.arc(d.u(0.08, 0.18), s * d.u(0.6, 1.2), 1.3);
    } else if r < 0.3 {
        t.forward(d.u(0.05, 0.15));
    }
    // Squash to an oval along a random axis (positive scale factors keep the turning sense).
    let axis = d.u(0.0, PI);
    let k = if d.chance(0.85) {
        d.u(0.6, 1.0)
    } else {
        d.u(0.45, 0.6)
    };
    let squashed: Vec<P> = t
        .pts
        .iter()
        .map(|&p| {
            let q = rot(p, -axis);
            rot((q.0 * k, q.1), axis)
        })
        .collect();
    let body = hand.shake(d, &squashed, hand.wobble);
    let tilt = {
        let base = d.normal(deg(8.0)).clamp(deg(-16.0), deg(16.0));
        if d.chance(0.2) {
            base + d.sign() * deg(d.u(10.0, 25.0))
        } else {
            base
        }
    };
    let frac = {
        let r = d.u(0.0, 1.0);
        if r < 0.1 {
            d.u(0.06, 0.11)
        } else if r < 0.2 {
            d.u(0.3, 0.45)
        } else {
            d.u(0.12, 0.3)
        }
    };
    let spec = HeadSpec {
        weights: LOOP_STYLES,
        size: 2.0 * radius * frac,
        tilt: tilt.clamp(deg(-30.0), deg(30.0)),
        reverse_p: 0.12,
        first_p: 0.08,
    };
    let mut sketch = attach_head(d, hand, body.clone(), vec![body], &spec);
    sketch.affine = [1.0, 0.0, 0.0, 1.0];
    sketch
}

// ---------------------------------------------------------------------------------------------
// Heads

/// A barb from the apex outwards along `dir`, bowed sideways by `bend` of its length.
fn barb(hand: &ChildHand, d: &mut Dice, apex: P, dir: P, length: f32, bend: f32) -> Vec<P> {
    let n = ((length / RAW_STEP).ceil() as usize).max(3);
    let side = (-dir.1, dir.0);
    let pts: Vec<P> = (0..=n)
        .map(|i| {
            let u = i as f32 / n as f32;
            add(
                add(apex, scale(dir, length * u)),
                scale(side, bend * length * 4.0 * u * (1.0 - u)),
            )
        })
        .collect();
    hand.shake(d, &pts, hand.wobble * 0.4)
}

fn reversed(mut p: Vec<P>) -> Vec<P> {
    p.reverse();
    p
}

/// A straight-ish line from `a` to `b` with a small bow.
fn line(hand: &ChildHand, d: &mut Dice, a: P, b: P, bow: f32) -> Vec<P> {
    let l = len(sub(b, a));
    barb(hand, d, a, norm(sub(b, a)), l, bow)
}

/// Joins polylines end to start (dropping duplicated joints).
fn join(parts: &[Vec<P>]) -> Vec<P> {
    let mut out: Vec<P> = Vec::new();
    for p in parts {
        let skip = usize::from(!out.is_empty());
        out.extend(p.iter().skip(skip));
    }
    out
}

/// Extends a stroke straight on along its end tangent by `by`.
fn extend(stroke: &mut Vec<P>, by: f32) {
    let t = end_tangent(stroke, 0.04);
    let e = *stroke.last().unwrap();
    let n = (by / RAW_STEP).ceil().max(1.0) as usize;
    for k in 1..=n {
        stroke.push(add(e, scale(t, by * k as f32 / n as f32)));
    }
}

/// An irregular closed polygon around `c` with mean radius `r`.
fn blob_polygon(d: &mut Dice, c: P, r: f32) -> Vec<P> {
    let n = 14;
    let phase = d.u(0.0, TAU);
    let squash = d.u(0.75, 1.0);
    (0..n)
        .map(|i| {
            let a = phase + TAU * i as f32 / n as f32;
            let rr = r * d.u(0.85, 1.15);
            add(c, rot((rr * a.cos(), rr * a.sin() * squash), phase))
        })
        .collect()
}

/// Attaches a head to the end of `body` and decides the stroke order.
fn attach_head(
    d: &mut Dice,
    hand: &ChildHand,
    body: Vec<P>,
    mut body_strokes: Vec<Vec<P>>,
    spec: &HeadSpec,
) -> Sketch {
    let end = *body.last().unwrap();
    let tangent = end_tangent(&body, 0.05);
    let axis = rot(tangent, spec.tilt);
    let back = scale(axis, -1.0);
    let style = STYLES[d.pick(&spec.weights)];

    // Barb geometry shared by the open and closed styles.
    let lopsided = d.chance(0.15);
    let (lo, hi) = if lopsided { (0.6, 1.4) } else { (0.8, 1.2) };
    // Triangles are kept a little smaller: an oversized one would swallow the shaft.
    let size = if matches!(style, HeadStyle::Closed | HeadStyle::Filled) {
        spec.size * 0.8
    } else {
        spec.size
    };
    let la = size * d.u(lo, hi);
    let lb = size * d.u(lo, hi);
    let half = if matches!(style, HeadStyle::Closed | HeadStyle::Filled) {
        deg(d.u(22.0, 35.0))
    } else {
        deg(d.u(22.0, 48.0))
    };
    // Each barb 10–65° off the backward tangent, whatever the tilt: a barb lying along the
    // shaft or square to it would no longer read as an arrow head.
    let aa = (half + deg(d.u(-8.0, 8.0))).clamp(spec.tilt + deg(10.0), spec.tilt + deg(65.0));
    let ab = (half + deg(d.u(-8.0, 8.0))).clamp(deg(10.0) - spec.tilt, deg(65.0) - spec.tilt);
    let dir_a = rot(back, -aa);
    let dir_b = rot(back, ab);
    // The way the head visibly points: the bisector of its barbs.
    let pointing = if matches!(style, HeadStyle::Blob | HeadStyle::SingleBarb) {
        axis
    } else {
        rot(axis, (ab - aa) / 2.0)
    };
    let bend_a = d.u(-0.12, 0.12);
    let bend_b = d.u(-0.12, 0.12);
    // Children's preferred V order: from the left-hand barb for right-handers.
    let a_is_left = dir_a.0 < dir_b.0;
    let left_first = if hand.right_handed { 0.7 } else { 0.3 };
    let a_first = d.chance(if a_is_left {
        left_first
    } else {
        1.0 - left_first
    });

    let mut head: Vec<Vec<P>> = Vec::new();
    let mut fills: Vec<Vec<P>> = Vec::new();
    let mut joined_tail: Option<Vec<P>> = None;
    let apex: P;

    let open_v = |d: &mut Dice, apex: P| -> Vec<Vec<P>> {
        let ba = barb(hand, d, apex, dir_a, la, bend_a);
        let bb = barb(hand, d, apex, dir_b, lb, bend_b);
        if d.chance(0.25) {
            // Two separate barbs, each usually drawn from the tip outwards.
            let mut out = Vec::new();
            for b in [ba, bb] {
                out.push(if d.chance(0.7) { b } else { reversed(b) });
            }
            out
        } else if a_first {
            vec![join(&[reversed(ba), bb])]
        } else {
            vec![join(&[reversed(bb), ba])]
        }
    };

    match style {
        HeadStyle::VJoined => {
            let mut a = add(end, scale(axis, d.u(-0.012, 0.012)));
            if d.chance(0.15) {
                // The shaft overshoots: the V is drawn a little below the tip.
                let o = d.u(0.02, 0.08);
                a = sub(end, scale(tangent, o * 0.7));
                extend(body_strokes.last_mut().unwrap(), o * 0.3);
            }
            apex = a;
            head = open_v(d, apex);
        }
        HeadStyle::VOneStroke => {
            apex = add(end, scale(axis, d.u(0.0, 0.006)));
            let (first, other, lens) = if a_first {
                (dir_a, dir_b, (la, bend_a, lb, bend_b))
            } else {
                (dir_b, dir_a, (lb, bend_b, la, bend_a))
            };
            joined_tail = Some(barb(hand, d, apex, first, lens.0, lens.1));
            let second = barb(hand, d, apex, other, lens.2, lens.3);
            head.push(if d.chance(0.6) {
                second
            } else {
                reversed(second)
            });
        }
        HeadStyle::VDetached => {
            apex = add(end, scale(axis, (spec.size * d.u(0.15, 0.45)).min(0.12)));
            head = open_v(d, apex);
        }
        HeadStyle::Closed | HeadStyle::Filled => {
            let depth = (la * aa.cos() + lb * ab.cos()) / 2.0;
            apex = add(end, scale(axis, depth * d.u(0.95, 1.1)));
            if d.chance(0.15) {
                extend(body_strokes.last_mut().unwrap(), depth * d.u(0.3, 0.8));
            }
            let ea = add(apex, scale(dir_a, la));
            let eb = add(apex, scale(dir_b, lb));
            let base_bow = d.u(-0.1, 0.1);
            let closing = add(
                apex,
                scale(dir_of(d.u(0.0, TAU)), spec.size * d.u(0.0, 0.12)),
            );
            let one_stroke = |d: &mut Dice| {
                let s1 = line(hand, d, apex, ea, bend_a * 0.5);
                let s2 = line(hand, d, ea, eb, base_bow);
                let s3 = line(hand, d, eb, closing, bend_b * 0.5);
                join(&[s1, s2, s3])
            };
            if style == HeadStyle::Closed {
                let mode = d.pick(&[0.5, 0.35, 0.15]);
                let jitter = spec.size * 0.08;
                let b0 = add(ea, (d.u(-jitter, jitter), d.u(-jitter, jitter)));
                let b1 = add(eb, (d.u(-jitter, jitter), d.u(-jitter, jitter)));
                match mode {
                    0 => head.push(one_stroke(d)),
                    1 => {
                        head.extend(open_v(d, apex));
                        head.push(line(hand, d, b0, b1, base_bow));
                    }
                    _ => {
                        head.push(barb(hand, d, apex, dir_a, la, bend_a));
                        head.push(barb(hand, d, apex, dir_b, lb, bend_b));
                        head.push(line(hand, d, b0, b1, base_bow));
                    }
                }
            } else {
                let j = spec.size * 0.06;
                let mid = add(lerp(ea, eb, 0.5), scale(axis, -base_bow * len(sub(eb, ea))));
                let poly: Vec<P> = [apex, lerp(apex, ea, 0.5), ea, mid, eb, lerp(apex, eb, 0.5)]
                    .iter()
                    .map(|&p| add(p, (d.u(-j, j), d.u(-j, j))))
                    .collect();
                fills.push(poly);
                if d.chance(0.7) {
                    head.push(one_stroke(d));
                }
                if d.chance(0.35) {
                    // Scribble back and forth from the base towards the tip.
                    let passes = 3 + (d.u(0.0, 4.0) as usize);
                    let mut z = Vec::new();
                    for k in 0..=passes {
                        let f = k as f32 / passes as f32 * 0.85;
                        let (p, q) = (lerp(ea, apex, f), lerp(eb, apex, f));
                        z.push(if k % 2 == 0 { p } else { q });
                    }
                    let z: Vec<P> = z
                        .windows(2)
                        .flat_map(|w| line(hand, d, w[0], w[1], 0.0))
                        .collect();
                    head.push(z);
                }
            }
        }
        HeadStyle::SingleBarb => {
            apex = add(end, scale(axis, d.u(-0.006, 0.006)));
            let (bd, bl, bb) = if d.chance(0.5) {
                (dir_a, la, bend_a)
            } else {
                (dir_b, lb, bend_b)
            };
            let bl = bl * d.u(1.0, 1.3);
            let b = barb(hand, d, apex, bd, bl, bb);
            if d.chance(0.5) {
                joined_tail = Some(b);
            } else {
                head.push(if d.chance(0.6) { b } else { reversed(b) });
            }
        }
        HeadStyle::Blob => {
            let r = if d.chance(0.35) {
                d.u(0.012, 0.025)
            } else {
                (spec.size * d.u(0.15, 0.35)).min(0.08)
            };
            let centre = add(end, scale(axis, r * d.u(0.3, 0.8)));
            apex = add(centre, scale(axis, r));
            fills.push(blob_polygon(d, centre, r));
            if r > 0.03 && d.chance(0.5) {
                let turns = d.u(1.5, 2.5);
                let phase = d.u(0.0, TAU);
                let n = 40;
                head.push(
                    (0..=n)
                        .map(|i| {
                            let u = i as f32 / n as f32;
                            let a = phase + TAU * turns * u;
                            add(centre, scale(dir_of(a), r * (0.9 - 0.6 * u)))
                        })
                        .collect(),
                );
            }
        }
    }

    // A correction: the open V drawn a second time slightly off.
    if matches!(style, HeadStyle::VJoined | HeadStyle::VDetached) && d.chance(0.05) {
        let off = scale(dir_of(d.u(0.0, TAU)), d.u(0.01, 0.03));
        let turn = deg(d.u(-8.0, 8.0));
        let again: Vec<Vec<P>> = head
            .iter()
            .map(|s| {
                s.iter()
                    .map(|&p| add(add(apex, rot(sub(p, apex), turn)), off))
                    .collect()
            })
            .collect();
        head.extend(again);
    }

    if let Some(tail) = joined_tail {
        let last = body_strokes.last_mut().unwrap();
        let joined = join(&[last.clone(), tail]);
        *last = joined;
    }

    // Hesitation: a long body stroke lifted and resumed a little off the line.
    let mut strokes_b: Vec<Vec<P>> = Vec::new();
    for s in body_strokes {
        if s.len() > 60 && path_len(&s) > 0.4 && d.chance(0.1) {
            let k = (s.len() as f32 * d.u(0.3, 0.7)) as usize;
            let back_n = (d.u(0.0, 0.02) / RAW_STEP) as usize;
            let off = scale(dir_of(d.u(0.0, TAU)), d.u(0.003, 0.012));
            let first = s[..=k].to_vec();
            let rest = &s[k.saturating_sub(back_n)..];
            let m = rest.len() as f32;
            let second: Vec<P> = rest
                .iter()
                .enumerate()
                .map(|(i, &p)| add(p, scale(off, (1.0 - i as f32 / (0.25 * m)).max(0.0))))
                .collect();
            strokes_b.push(first);
            strokes_b.push(second);
        } else {
            strokes_b.push(s);
        }
    }
    // Retracing part of the body as an extra stroke.
    if d.chance(0.07) {
        let n = body.len();
        let a = (n as f32 * d.u(0.0, 0.5)) as usize;
        let b = (n as f32 * d.u(0.6, 1.0)) as usize;
        if b > a + 2 {
            let off = scale(dir_of(d.u(0.0, TAU)), d.u(0.002, 0.01));
            let again: Vec<P> = body[a..b].iter().map(|&p| add(p, off)).collect();
            let again = hand.shake(d, &again, hand.wobble * 0.5);
            strokes_b.push(again);
        }
    }
    if d.chance(spec.reverse_p) {
        strokes_b.reverse();
        for s in &mut strokes_b {
            s.reverse();
        }
    }
    let strokes = if d.chance(spec.first_p) {
        head.into_iter().chain(strokes_b).collect()
    } else {
        strokes_b.into_iter().chain(head).collect()
    };
    Sketch {
        strokes,
        fills,
        body,
        apex,
        direction: pointing,
        style,
        affine: [1.0, 0.0, 0.0, 1.0],
    }
}

// ---------------------------------------------------------------------------------------------
// Finishing: pen habits, transform, resampling, normalisation, pressure

/// Adds a pen-landing hook at the start or a flick at the end of some strokes.
fn pen_habits(d: &mut Dice, strokes: &mut [Vec<P>]) {
    for s in strokes.iter_mut() {
        if s.len() < 3 || path_len(s) < 0.15 {
            continue;
        }
        if d.chance(0.12) {
            let p0 = s[0];
            let t = norm(sub(s[(s.len() - 1).min(5)], p0));
            let a = d.sign() * deg(d.u(100.0, 160.0));
            let hook = add(p0, scale(rot(t, a), d.u(0.008, 0.02)));
            s.insert(0, hook);
        }
        if d.chance(0.08) {
            let e = *s.last().unwrap();
            let t = end_tangent(s, 0.03);
            let a = d.sign() * deg(d.u(40.0, 120.0));
            s.push(add(e, scale(rot(t, a), d.u(0.008, 0.025))));
        }
    }
}

/// Pressure profile along a stroke of `n` points.
fn pressures(d: &mut Dice, hand: &ChildHand, n: usize) -> Vec<f32> {
    let base = hand.pressure * d.u(0.9, 1.1);
    let ramp = d.u(0.03, 0.12);
    let ramp_from = d.u(0.45, 0.8);
    let lift = d.u(0.05, 0.2);
    let lift_to = d.u(0.35, 0.8);
    let drift = d.u(0.02, 0.08);
    let cycles = d.u(0.5, 2.0);
    let phase = d.u(0.0, TAU);
    (0..n)
        .map(|i| {
            let u = if n > 1 {
                i as f32 / (n - 1) as f32
            } else {
                0.5
            };
            let mut k = 1.0 + drift * (TAU * cycles * u + phase).sin();
            if u < ramp {
                k *= ramp_from + (1.0 - ramp_from) * u / ramp;
            }
            if u > 1.0 - lift {
                k *= lift_to + (1.0 - lift_to) * (1.0 - u) / lift;
            }
            (base * k).clamp(0.05, 1.0)
        })
        .collect()
}

fn finish(mut sk: Sketch, d: &mut Dice, hand: &ChildHand) -> Glyph {
    pen_habits(d, &mut sk.strokes);
    let [a, b, c, e] = sk.affine;
    let f = |p: P| (a * p.0 + b * p.1, c * p.0 + e * p.1);
    let strokes: Vec<Vec<P>> = sk
        .strokes
        .iter()
        .map(|s| s.iter().map(|&p| f(p)).collect())
        .collect();
    let fills: Vec<Vec<P>> = sk
        .fills
        .iter()
        .map(|s| s.iter().map(|&p| f(p)).collect())
        .collect();
    let body: Vec<P> = sk.body.iter().map(|&p| f(p)).collect();
    let apex = f(sk.apex);
    let direction = norm(f(sk.direction));

    // Resample at a step that becomes OUT_STEP after normalisation.
    let mut bx = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for &(x, y) in strokes.iter().flatten().chain(fills.iter().flatten()) {
        bx = (bx.0.min(x), bx.1.min(y), bx.2.max(x), bx.3.max(y));
    }
    let long = (bx.2 - bx.0).max(bx.3 - bx.1).max(1e-3);
    let step = OUT_STEP * long;
    let raw = Glyph {
        strokes: strokes
            .iter()
            .map(|s| {
                let pts = resample(s, step);
                let pr = pressures(d, hand, pts.len());
                Stroke {
                    points: pts
                        .iter()
                        .zip(pr)
                        .map(|(&(x, y), pressure)| Point { x, y, pressure })
                        .collect(),
                }
            })
            .collect(),
        fills,
        body: resample(&body, step),
        head: HeadInfo {
            apex,
            direction,
            style: sk.style,
        },
    };
    let (x0, y0, x1, y1) = raw.bounds();
    let long = (x1 - x0).max(y1 - y0).max(1e-6);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    raw.map(|x, y| ((x - cx) / long, (y - cy) / long))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEEDS: u64 = 500;

    fn all_points(g: &Glyph) -> Vec<P> {
        g.strokes
            .iter()
            .flat_map(|s| s.points.iter().map(|p| (p.x, p.y)))
            .chain(g.fills.iter().flatten().copied())
            .collect()
    }

    fn shoelace(p: &[P]) -> f32 {
        let n = p.len();
        (0..n)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f32>()
            / 2.0
    }

    #[test]
    fn same_seed_same_glyph_and_seeds_differ() {
        for s in Symbol::ALL {
            assert_eq!(glyph(s, 42), glyph(s, 42), "{s:?}");
            assert_ne!(glyph(s, 42), glyph(s, 43), "{s:?}");
        }
        assert_ne!(glyph(Symbol::Up, 7).body, glyph(Symbol::Down, 7).body);
    }

    #[test]
    fn normalised_long_side_one_and_centred() {
        for s in Symbol::ALL {
            for seed in 0..SEEDS {
                let g = glyph(s, seed);
                let (x0, y0, x1, y1) = g.bounds();
                let long = (x1 - x0).max(y1 - y0);
                assert!((long - 1.0).abs() < 1e-3, "{s:?} {seed}: long side {long}");
                assert!(((x0 + x1) / 2.0).abs() < 1e-3, "{s:?} {seed}: x centre");
                assert!(((y0 + y1) / 2.0).abs() < 1e-3, "{s:?} {seed}: y centre");
            }
        }
    }

    #[test]
    fn finite_points_pressure_in_range_and_smooth_sampling() {
        for s in Symbol::ALL {
            for seed in 0..SEEDS {
                let g = glyph(s, seed);
                assert!(!g.strokes.is_empty());
                for st in &g.strokes {
                    assert!(st.points.len() >= 2, "{s:?} {seed}: short stroke");
                    for p in &st.points {
                        assert!(p.x.is_finite() && p.y.is_finite(), "{s:?} {seed}");
                        assert!(p.pressure > 0.0 && p.pressure <= 1.0, "{s:?} {seed}");
                    }
                    for w in st.points.windows(2) {
                        let gap = (w[1].x - w[0].x).hypot(w[1].y - w[0].y);
                        assert!(gap <= 0.02, "{s:?} {seed}: spacing {gap}");
                    }
                }
                assert!(
                    all_points(&g)
                        .iter()
                        .all(|p| p.0.is_finite() && p.1.is_finite())
                );
                assert!(g.body.len() >= 10);
                assert!(g.body.iter().all(|p| p.0.is_finite() && p.1.is_finite()));
                let (dx, dy) = g.head.direction;
                assert!(((dx * dx + dy * dy).sqrt() - 1.0).abs() < 1e-3);
                assert!(g.head.apex.0.is_finite() && g.head.apex.1.is_finite());
            }
        }
    }

    #[test]
    fn head_sits_at_the_end_of_the_body() {
        for s in Symbol::ALL {
            for seed in 0..SEEDS {
                let g = glyph(s, seed);
                let end = *g.body.last().unwrap();
                let dist = len(sub(g.head.apex, end));
                let from_start = len(sub(g.head.apex, g.body[0]));
                assert!(dist < 0.5, "{s:?} {seed}: apex {dist} from the body end");
                if !matches!(s, Symbol::RotateRight | Symbol::RotateLeft) {
                    assert!(dist < from_start, "{s:?} {seed}: apex nearer the tail");
                }
            }
        }
    }

    #[test]
    fn up_points_up_and_down_points_down() {
        for seed in 0..SEEDS {
            let g = glyph(Symbol::Up, seed);
            assert!(g.head.apex.1 < -0.25, "up {seed}: apex {:?}", g.head.apex);
            assert!(
                g.head.direction.1 < -0.5,
                "up {seed}: {:?}",
                g.head.direction
            );
            assert!(g.body[0].1 > g.body.last().unwrap().1 + 0.3);
            let g = glyph(Symbol::Down, seed);
            assert!(g.head.apex.1 > 0.25, "down {seed}: apex {:?}", g.head.apex);
            assert!(
                g.head.direction.1 > 0.5,
                "down {seed}: {:?}",
                g.head.direction
            );
            assert!(g.body[0].1 < g.body.last().unwrap().1 - 0.3);
        }
    }

    fn check_arc(s: Symbol, sign: f32) {
        for seed in 0..SEEDS {
            let g = glyph(s, seed);
            let (dx, _) = g.head.direction;
            assert!(
                dx * sign > 0.2,
                "{s:?} {seed}: head direction {:?}",
                g.head.direction
            );
            let b = &g.body;
            let (ymin, ymax) = b
                .iter()
                .fold((f32::MAX, f32::MIN), |m, p| (m.0.min(p.1), m.1.max(p.1)));
            assert!(
                b[0].1 > (ymin + ymax) / 2.0,
                "{s:?} {seed}: body starts high"
            );
            // After the first tenth of a unit the pen has gone up.
            let mut acc = 0.0;
            let mut i = 0;
            while acc < 0.1 && i + 1 < b.len() {
                acc += len(sub(b[i + 1], b[i]));
                i += 1;
            }
            assert!(
                b[i].1 < b[0].1 - 0.05,
                "{s:?} {seed}: body does not go up first"
            );
            // It ends at its far side in the direction of the turn.
            let end = *b.last().unwrap();
            let (near, far) = b.iter().fold((f32::MAX, f32::MIN), |m, p| {
                (m.0.min(p.0 * sign), m.1.max(p.0 * sign))
            });
            assert!(
                end.0 * sign > far - 0.02,
                "{s:?} {seed}: body does not end outermost"
            );
            assert!(
                end.0 * sign - near > 0.2,
                "{s:?} {seed}: body does not turn"
            );
        }
    }

    #[test]
    fn forward_right_goes_up_then_right() {
        check_arc(Symbol::ForwardRight, 1.0);
    }

    #[test]
    fn forward_left_goes_up_then_left() {
        check_arc(Symbol::ForwardLeft, -1.0);
    }

    #[test]
    fn rotate_right_is_clockwise_on_screen() {
        // With y down, a clockwise loop on screen has a positive shoelace area.
        for seed in 0..SEEDS {
            let a = shoelace(&glyph(Symbol::RotateRight, seed).body);
            assert!(a > 0.05, "rotate_right {seed}: area {a}");
        }
    }

    #[test]
    fn rotate_left_is_counter_clockwise_on_screen() {
        for seed in 0..SEEDS {
            let a = shoelace(&glyph(Symbol::RotateLeft, seed).body);
            assert!(a < -0.05, "rotate_left {seed}: area {a}");
        }
    }

    #[test]
    fn loop_head_points_along_the_stroke() {
        // The head points on along the loop (never back against it) and is never a blob.
        for s in [Symbol::RotateRight, Symbol::RotateLeft] {
            for seed in 0..SEEDS {
                let g = glyph(s, seed);
                assert_ne!(g.head.style, HeadStyle::Blob, "{s:?} {seed}");
                let t = end_tangent(&g.body, 0.05);
                let h = g.head.direction;
                let dot = t.0 * h.0 + t.1 * h.1;
                assert!(dot > 0.6, "{s:?} {seed}: head against the stroke ({dot})");
            }
        }
    }

    #[test]
    fn every_head_style_occurs() {
        for s in [Symbol::Up, Symbol::ForwardLeft] {
            let seen: Vec<HeadStyle> = (0..SEEDS).map(|seed| glyph(s, seed).head.style).collect();
            for style in STYLES {
                assert!(seen.contains(&style), "{s:?}: no {style:?}");
            }
        }
    }
}
