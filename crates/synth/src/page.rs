//! Whole photos: a sheet with rows of arrows, or cards on a table; and single-glyph crops.
//!
//! # Scene model
//! Everything is laid out on a **world plane in millimetres** (the table top). Sheets and cards
//! are rigid rectangles on it (position, rotation, rounded corners, a [`Paper`]); the camera is
//! a homography from world millimetres to image pixels: a similarity (scale, offset) followed
//! by a keystone distortion that pulls one or two sides of the frame inwards by up to 8 % of
//! its size (roughly the look of a phone tilted by up to ~15°).
//!
//! The background is evaluated **per output pixel** through the inverse homography (table
//! texture, soft card shadows, paper with ruling), and glyphs are rasterised **after mapping
//! their stroke points through the homography**. Nothing is resampled, lines stay crisp
//! before the photo effects, and every glyph's coverage mask is its own label layer: its
//! ground-truth box is the tight box of that mask (coverage > 0.3) in the final image.
//!
//! # Sheets
//! A4 (portrait or landscape, 65 % matching the frame) covering 70–100 % of the frame, rotated
//! by ~2.5° s.d. (≤ 8°), on wood / grey / coloured / dark / patterned tables. 1–4 rows of 1–7
//! arrows (≤ 20 in all); the nominal glyph size is 15–45 mm per sheet with ×0.75–1.2 per glyph,
//! gaps of 0.35–1.2 glyph sizes (never below 0.3 of the larger neighbour), rows slope by
//! ~2° s.d. and each glyph drifts vertically. One pen per sheet (a new pen per glyph in 20 %).
//! 40 % of sheets carry distractors: a printed title (a row of blocky letter-like marks), a
//! pencil smudge, a stray short mark, a dot — placed away from the arrows.
//!
//! # Cards
//! 2–10 cards of about 50 × 70 mm (portrait 70 %), white or pastel, square or rounded corners,
//! rotated by up to ±8°, in one or two rows with 5–30 mm gaps and jitter that keeps them apart,
//! each casting a soft shadow in a common light direction; one arrow per card at 50–80 % of the
//! card's width. Half of the layouts use one pen for all cards.
//!
//! A layout whose boxes would overlap or leave the frame is redrawn with a derived seed, so
//! every seed yields valid ground truth.

use crate::photo::{Effects, jpeg_roundtrip};
use crate::render::{Canvas, Coverage, Ink, InkKind, Paper, Ruling, composite, rasterize};
use crate::strokes::{self, Glyph, HeadInfo, HeadStyle, Point, Stroke};
use crate::util::{Homography, Rng, chance, clamped_normal, fbm, hash2, int, mix, uni, weighted};
use hpl_core::{BBox, GroundTruth, LayoutMode, Symbol, TruthSymbol};
use image::RgbImage;
use rand::{RngExt, SeedableRng};

/// A sheet or card on the table.
#[derive(Debug, Clone)]
struct Rect {
    center: (f32, f32),
    half: (f32, f32),
    angle: f32,
    radius: f32,
    paper: Paper,
}

impl Rect {
    /// World → paper coordinates (origin at the top-left corner, mm).
    fn to_local(&self, x: f32, y: f32) -> (f32, f32) {
        let (s, c) = self.angle.sin_cos();
        let (dx, dy) = (x - self.center.0, y - self.center.1);
        (
            dx * c + dy * s + self.half.0,
            -dx * s + dy * c + self.half.1,
        )
    }

    /// Paper → world coordinates.
    fn to_world(&self, u: f32, v: f32) -> (f32, f32) {
        let (s, c) = self.angle.sin_cos();
        let (dx, dy) = (u - self.half.0, v - self.half.1);
        (
            self.center.0 + dx * c - dy * s,
            self.center.1 + dx * s + dy * c,
        )
    }

    /// Signed distance (mm) to the rounded rectangle.
    fn sdf(&self, x: f32, y: f32) -> f32 {
        let (u, v) = self.to_local(x, y);
        let (qx, qy) = (
            (u - self.half.0).abs() - self.half.0 + self.radius,
            (v - self.half.1).abs() - self.half.1 + self.radius,
        );
        let out = (qx.max(0.0).powi(2) + qy.max(0.0).powi(2)).sqrt();
        out + qx.max(qy).min(0.0) - self.radius
    }

    fn reach(&self) -> f32 {
        (self.half.0 * self.half.0 + self.half.1 * self.half.1).sqrt()
    }
}

/// The table top.
#[derive(Debug, Clone)]
struct Table {
    kind: usize,
    a: [f32; 3],
    b: [f32; 3],
    period: f32,
    angle: f32,
    seed: u32,
}

impl Table {
    /// `weights`: wood, grey, coloured, dark, patterned.
    fn random(rng: &mut Rng, weights: &[f32; 5]) -> Table {
        let kind = weighted(rng, weights);
        let jitter =
            |rng: &mut Rng, c: [f32; 3], d: f32| c.map(|v| (v + uni(rng, -d, d)).clamp(0.0, 1.0));
        let (a, b) = match kind {
            0 => {
                let base = jitter(rng, [0.62, 0.44, 0.27], 0.12);
                (base, base.map(|v| v * uni(rng, 0.6, 0.8)))
            }
            1 => {
                let g = uni(rng, 0.35, 0.75);
                ([g, g, g * uni(rng, 0.95, 1.05)], [g * 0.93; 3])
            }
            2 => {
                let colours = [
                    [0.2, 0.35, 0.6],
                    [0.25, 0.5, 0.3],
                    [0.7, 0.25, 0.2],
                    [0.85, 0.75, 0.4],
                    [0.8, 0.72, 0.6],
                ];
                let pick = colours[rng.random_range(0..colours.len())];
                let c = jitter(rng, pick, 0.06);
                (c, c.map(|v| v * 0.92))
            }
            3 => {
                let g = uni(rng, 0.06, 0.2);
                ([g, g, g * 1.1], [g * 0.8; 3])
            }
            _ => {
                let c1 = jitter(rng, [0.8, 0.25, 0.25], 0.2);
                let c2 = jitter(rng, [0.92, 0.9, 0.85], 0.06);
                (c1, c2)
            }
        };
        Table {
            kind,
            a,
            b,
            period: uni(rng, 6.0, 30.0),
            angle: uni(rng, 0.0, std::f32::consts::PI),
            seed: rng.random(),
        }
    }

    fn color_at(&self, x: f32, y: f32) -> [f32; 3] {
        let (s, c) = self.angle.sin_cos();
        let (u, v) = (x * c + y * s, -x * s + y * c);
        let t = match self.kind {
            0 => {
                // Wood: growth rings along u, warped by noise.
                let warp = 4.0 * fbm(u * 0.01, v * 0.08, 1.0, 3, self.seed);
                let ring = ((v / self.period + warp) * std::f32::consts::TAU).sin() * 0.5 + 0.5;
                let fine = fbm(u * 0.05, v * 1.2, 1.0, 2, self.seed ^ 7);
                (0.6 * ring.powi(3) + 0.4 * fine).clamp(0.0, 1.0)
            }
            4 => {
                // Tablecloth checks (or stripes when the period is long).
                let p = self.period.max(10.0);
                let cu = ((u / p).floor() as i32) & 1;
                let cv = ((v / p).floor() as i32) & 1;
                if self.period > 22.0 {
                    cv as f32
                } else {
                    ((cu + cv) as f32) * 0.5
                }
            }
            _ => 0.6 * fbm(x * 0.02, y * 0.02, 1.0, 3, self.seed),
        };
        let grain = 1.0 + 0.04 * (hash2(x as i32 * 3, y as i32 * 3, self.seed) - 0.5);
        std::array::from_fn(|k| (self.a[k] + (self.b[k] - self.a[k]) * t) * grain)
    }
}

/// Shadow that rectangles cast on the table: offset (mm), blur (mm), darkness.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    dx: f32,
    dy: f32,
    blur: f32,
    dark: f32,
}

/// The world plane and the camera.
struct Scene {
    table: Option<Table>,
    rects: Vec<Rect>,
    shadow: Shadow,
    h: Homography,
    /// Rects may overlap: each is shaded by the shadows of the rects drawn after it (on top).
    stacked: bool,
}

impl Scene {
    fn render_background(&self, w: u32, h: u32) -> Canvas {
        use rayon::prelude::*;
        let mut c = Canvas::new(w, h, [0.0; 3]);
        let inv = self.h.inverse().unwrap_or_else(Homography::identity);
        let (cx, cy) = inv.apply(w as f64 / 2.0, h as f64 / 2.0);
        let px_mm = (1.0 / self.h.local_scale(cx, cy).max(1e-6)) as f32;
        let aa = px_mm.max(1e-3);
        c.data
            .par_chunks_mut(3 * w as usize)
            .enumerate()
            .for_each(|(py, row)| {
                for px in 0..w {
                    let (x, y) = inv.apply(px as f64 + 0.5, py as f64 + 0.5);
                    let (x, y) = (x as f32, y as f32);
                    let mut col = match &self.table {
                        Some(t) => t.color_at(x, y),
                        None => [0.5; 3],
                    };
                    if self.table.is_some() {
                        let lit = self.lit(x, y, &self.rects);
                        col = col.map(|v| v * lit);
                    }
                    for (i, r) in self.rects.iter().enumerate() {
                        if (x - r.center.0).abs() > r.reach() + 1.0
                            || (y - r.center.1).abs() > r.reach() + 1.0
                        {
                            continue;
                        }
                        let d = r.sdf(x, y);
                        let a = (0.5 - d / aa).clamp(0.0, 1.0);
                        if a > 0.0 {
                            let (u, v) = r.to_local(x, y);
                            let mut p = r.paper.color_at(u, v, px_mm);
                            if self.stacked {
                                let lit = self.lit(x, y, &self.rects[i + 1..]);
                                p = p.map(|v| v * lit);
                            }
                            for k in 0..3 {
                                col[k] = col[k] * (1.0 - a) + p[k] * a;
                            }
                        }
                    }
                    let i = 3 * px as usize;
                    row[i..i + 3].copy_from_slice(&col);
                }
            });
        c
    }

    /// The light left at world `(x, y)` under the shadows of `rects`: 1 in full light.
    fn lit(&self, x: f32, y: f32, rects: &[Rect]) -> f32 {
        let mut lit = 1.0;
        for r in rects {
            let (sx, sy) = (x - self.shadow.dx, y - self.shadow.dy);
            if (sx - r.center.0).abs() > r.reach() + 3.0 * self.shadow.blur
                || (sy - r.center.1).abs() > r.reach() + 3.0 * self.shadow.blur
            {
                continue;
            }
            let d = r.sdf(sx, sy);
            let t = (0.5 - d / (2.0 * self.shadow.blur)).clamp(0.0, 1.0);
            lit *= 1.0 - self.shadow.dark * t * t * (3.0 - 2.0 * t);
        }
        lit
    }

    /// Draws a glyph placed at world `center` with `size_mm` per unit; returns its mask.
    fn draw(
        &self,
        canvas: &mut Canvas,
        g: &Glyph,
        center: (f32, f32),
        size_mm: f32,
        ink: &Ink,
    ) -> Coverage {
        let h = self.h;
        let scale = h.local_scale(center.0 as f64, center.1 as f64) as f32;
        let cov = rasterize(
            g,
            |x, y| {
                let (u, v) = h.apply(
                    (center.0 + x * size_mm) as f64,
                    (center.1 + y * size_mm) as f64,
                );
                (u as f32, v as f32)
            },
            scale,
            ink,
        );
        composite(canvas, &cov, ink);
        cov
    }
}

/// The camera: world mm → pixels, with `scale` px/mm, world point `focus` at the image centre,
/// and a random keystone of up to `keystone` of the frame size.
fn camera(
    rng: &mut Rng,
    w: u32,
    h: u32,
    scale: f32,
    focus: (f32, f32),
    keystone: f32,
) -> Homography {
    let (fw, fh) = (w as f64, h as f64);
    let img = [(0.0, 0.0), (fw, 0.0), (fw, fh), (0.0, fh)];
    let s = scale as f64;
    let world: Vec<(f64, f64)> = img
        .iter()
        .map(|&(x, y)| {
            (
                (x - fw / 2.0) / s + focus.0 as f64,
                (y - fh / 2.0) / s + focus.1 as f64,
            )
        })
        .collect();
    // Pull one or two sides inwards (far side of a tilted phone) plus a little jitter.
    let mut dst = img;
    let side = rng.random_range(0..4usize);
    let k = uni(rng, 0.0, keystone) as f64;
    let k2 = if chance(rng, 0.4) {
        uni(rng, 0.0, keystone * 0.5) as f64
    } else {
        0.0
    };
    let pull = |dst: &mut [(f64, f64); 4], side: usize, k: f64| {
        let (a, b) = (side, (side + 1) % 4);
        let (pa, pb) = (dst[a], dst[b]);
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        dst[a] = (pa.0 + dx * k, pa.1 + dy * k);
        dst[b] = (pb.0 - dx * k, pb.1 - dy * k);
    };
    pull(&mut dst, side, k);
    pull(&mut dst, (side + 1) % 4, k2);
    for d in dst.iter_mut() {
        d.0 += uni(rng, -0.01, 0.01) as f64 * fw;
        d.1 += uni(rng, -0.01, 0.01) as f64 * fh;
    }
    let world4 = [world[0], world[1], world[2], world[3]];
    Homography::from_points(world4, dst).unwrap_or_else(|| {
        Homography([
            s,
            0.0,
            fw / 2.0 - s * focus.0 as f64,
            0.0,
            s,
            fh / 2.0 - s * focus.1 as f64,
            0.0,
            0.0,
            1.0,
        ])
    })
}

/// The glyph rotated by `a` (with its paper).
fn turn(g: &Glyph, a: f32) -> Glyph {
    let (s, c) = a.sin_cos();
    g.map(|x, y| (x * c - y * s, x * s + y * c))
}

/// A printed or hand-made mark that is not an arrow.
fn mark_glyph(strokes: Vec<Vec<(f32, f32)>>, fills: Vec<Vec<(f32, f32)>>) -> Glyph {
    Glyph {
        strokes: strokes
            .into_iter()
            .filter(|s| s.len() >= 2)
            .map(|s| Stroke {
                points: s
                    .into_iter()
                    .map(|(x, y)| Point {
                        x,
                        y,
                        pressure: 1.0,
                    })
                    .collect(),
            })
            .collect(),
        fills,
        body: vec![],
        head: HeadInfo {
            apex: (0.0, 0.0),
            direction: (0.0, -1.0),
            style: HeadStyle::Blob,
        },
    }
}

/// A row of blocky letter-like marks, `height` mm tall, roughly `width` mm long, origin at left.
fn title_glyph(rng: &mut Rng, width: f32) -> Glyph {
    let mut strokes = vec![];
    let mut x = 0.0;
    let h = 1.0;
    while x < width {
        let letters = int(rng, 2, 7);
        for _ in 0..letters {
            let lw = uni(rng, 0.45, 0.8);
            match rng.random_range(0..5) {
                0 => strokes.push(vec![(x, 0.0), (x, h)]),
                1 => {
                    strokes.push(vec![(x, 0.0), (x, h), (x + lw, h), (x + lw, 0.0), (x, 0.0)]);
                }
                2 => {
                    strokes.push(vec![(x, 0.0), (x, h)]);
                    strokes.push(vec![(x, h * 0.5), (x + lw, h * 0.5)]);
                    strokes.push(vec![(x + lw, 0.0), (x + lw, h)]);
                }
                3 => strokes.push(vec![(x, 0.0), (x + lw * 0.5, h), (x + lw, 0.0)]),
                _ => {
                    strokes.push(vec![(x + lw, 0.0), (x, 0.0), (x, h), (x + lw, h)]);
                    strokes.push(vec![(x, h * 0.5), (x + lw * 0.7, h * 0.5)]);
                }
            }
            x += lw + 0.3;
        }
        x += 0.8;
    }
    mark_glyph(strokes, vec![])
}

/// A placed arrow.
struct Placed {
    symbol: Symbol,
    glyph: Glyph,
    center: (f32, f32),
    size: f32,
    ink: usize,
}

/// Renders one layout attempt; `None` if the result breaks an invariant.
fn attempt(
    seed: u64,
    mode: LayoutMode,
    w: u32,
    h: u32,
    hand: crate::Hand,
    spacing: crate::CardSpacing,
) -> Option<(RgbImage, GroundTruth)> {
    let mut rng = Rng::seed_from_u64(seed);
    let long = w.max(h) as f32;
    let mut inks = vec![Ink::random(&mut rng)];
    let mut placed: Vec<Placed> = vec![];
    let mut marks: Vec<Mark> = vec![];
    let scene = match mode {
        LayoutMode::Sheet => sheet(&mut rng, w, h, &mut inks, &mut placed, &mut marks, hand)?,
        LayoutMode::Cards => cards(&mut rng, w, h, &mut inks, &mut placed, hand, spacing)?,
    };
    let mut canvas = scene.render_background(w, h);
    for (g, c, s, ink, alpha) in &marks {
        let mut ink = ink.clone();
        ink.opacity *= alpha;
        scene.draw(&mut canvas, g, *c, *s, &ink);
    }
    let mut symbols = Vec::with_capacity(placed.len());
    for p in &placed {
        let cov = scene.draw(&mut canvas, &p.glyph, p.center, p.size, &inks[p.ink]);
        // The glyph must be entirely inside the frame.
        let (x0, y0, x1, y1) = cov.ink_bounds(0.3)?;
        if x0 < 0 || y0 < 0 || x1 > w as i32 || y1 > h as i32 {
            return None;
        }
        let (x0, y0, x1, y1) = (x0 as u32, y0 as u32, x1 as u32, y1 as u32);
        symbols.push(TruthSymbol {
            class: p.symbol,
            bbox: BBox::new(x0, y0, x1, y1),
        });
    }
    for i in 0..symbols.len() {
        for j in i + 1..symbols.len() {
            if symbols[i].bbox.intersection_area(&symbols[j].bbox) > 0 {
                return None;
            }
        }
    }
    let effects = Effects::random(&mut rng, long / 1600.0);
    effects.apply(&mut canvas);
    let mut tags = scene_tags(&scene, &inks, &effects);
    if !marks.is_empty() {
        tags.push("distractors".to_string());
    }
    let mut img = canvas.to_image();
    if chance(&mut rng, 0.5) {
        let q = rng.random_range(55..=92u8);
        img = jpeg_roundtrip(&img, q).ok()?;
        tags.push("jpeg".to_string());
    }
    tags.sort();
    Some((
        img,
        GroundTruth {
            image: String::new(),
            mode,
            width: w,
            height: h,
            symbols,
            tags,
        },
    ))
}

/// Tags naming the scene's conditions (see [`GroundTruth::tags`]), deduplicated.
fn scene_tags(scene: &Scene, inks: &[Ink], effects: &Effects) -> Vec<String> {
    let mut tags = Vec::new();
    for ink in inks {
        tags.push(
            match ink.kind {
                InkKind::Pencil => "ink:pencil",
                InkKind::Ballpoint => "ink:ballpoint",
                InkKind::FeltTip => "ink:felt-tip",
            }
            .to_string(),
        );
    }
    for r in &scene.rects {
        tags.push(
            match r.paper.ruling {
                Ruling::Plain => "paper:plain",
                Ruling::Ruled { .. } => "paper:ruled",
                Ruling::Squared { .. } => "paper:squared",
            }
            .to_string(),
        );
    }
    if let Some(t) = &scene.table {
        let kind = ["wood", "grey", "coloured", "dark", "patterned"];
        tags.push(format!("table:{}", kind.get(t.kind).unwrap_or(&"other")));
    }
    if scene.stacked {
        tags.push("cards:crowded".to_string());
    }
    if effects.shadow.is_some() {
        tags.push("shadow".to_string());
    }
    if effects.noise > 0.02 {
        tags.push("noisy".to_string());
    }
    tags.sort();
    tags.dedup();
    tags
}

/// A glyph of `symbol` by `hand`. The first generator draws from the page's own stream (so
/// first-hand pages do not depend on the second generator); the second from a seed drawn from
/// it; [`crate::Hand::Both`] tosses a coin per glyph.
fn draw_glyph(hand: crate::Hand, symbol: Symbol, rng: &mut Rng) -> Glyph {
    let second = match hand {
        crate::Hand::First => false,
        crate::Hand::Second => true,
        crate::Hand::Both => chance(rng, 0.5),
    };
    if second {
        crate::second_hand::glyph(symbol, rng.random::<u64>())
    } else {
        strokes::generate(symbol, rng)
    }
}

fn random_symbol(rng: &mut Rng) -> Symbol {
    Symbol::ALL[rng.random_range(0..Symbol::ALL.len())]
}

type Mark = (Glyph, (f32, f32), f32, Ink, f32);

fn sheet(
    rng: &mut Rng,
    w: u32,
    h: u32,
    inks: &mut Vec<Ink>,
    placed: &mut Vec<Placed>,
    marks: &mut Vec<Mark>,
    hand: crate::Hand,
) -> Option<Scene> {
    let frame_portrait = h > w;
    let portrait = if chance(rng, 0.65) {
        frame_portrait
    } else {
        !frame_portrait
    };
    let (pw, ph) = if portrait {
        (210.0, 297.0)
    } else {
        (297.0, 210.0)
    };
    let angle = clamped_normal(rng, 2.5f32.to_radians(), 8f32.to_radians());
    let (s, c) = angle.sin_cos();
    let ext_w = pw * c.abs() + ph * s.abs();
    let ext_h = pw * s.abs() + ph * c.abs();
    let fill = uni(rng, 0.7, 0.98);
    let scale = fill * (w as f32 / ext_w).min(h as f32 / ext_h);
    let slack = (
        (w as f32 / scale - ext_w) / 2.0,
        (h as f32 / scale - ext_h) / 2.0,
    );
    let center = (
        uni(rng, -slack.0, slack.0) * 0.8,
        uni(rng, -slack.1, slack.1) * 0.8,
    );
    let rect = Rect {
        center,
        half: (pw / 2.0, ph / 2.0),
        angle,
        radius: 0.5,
        paper: Paper::random_sheet(rng),
    };

    // Layout in paper millimetres.
    let distractors = chance(rng, 0.4);
    let title = distractors && chance(rng, 0.5);
    let margin = (uni(rng, 10.0, 25.0), uni(rng, 10.0, 25.0));
    let top = margin.1 + if title { 22.0 } else { 0.0 };
    let avail = (pw - 2.0 * margin.0, ph - top - margin.1);
    let n_rows = 1 + weighted(rng, &[0.3, 0.3, 0.25, 0.15]);
    let mut counts: Vec<usize> = (0..n_rows).map(|_| int(rng, 1, 7)).collect();
    while counts.iter().sum::<usize>() > 20 {
        let i = rng.random_range(0..counts.len());
        counts[i] = counts[i].saturating_sub(1).max(1);
    }
    let base = uni(rng, 15.0, 45.0);
    let pen_per_glyph = chance(rng, 0.2);
    struct Item {
        symbol: Symbol,
        glyph: Glyph,
        size: f32,
        bw: f32,
        bh: f32,
    }
    let mut rows: Vec<Vec<Item>> = vec![];
    for &n in &counts {
        let mut row = vec![];
        for _ in 0..n {
            let symbol = random_symbol(rng);
            let glyph = draw_glyph(hand, symbol, rng);
            let (x0, y0, x1, y1) = glyph.bounds();
            row.push(Item {
                symbol,
                glyph,
                size: base * uni(rng, 0.75, 1.2),
                bw: x1 - x0,
                bh: y1 - y0,
            });
        }
        rows.push(row);
    }
    // Horizontal gaps and row extents at nominal scale.
    let gaps: Vec<Vec<f32>> = rows
        .iter()
        .map(|r| {
            (0..r.len())
                .map(|i| {
                    if i == 0 {
                        0.0
                    } else {
                        let m = r[i].size.max(r[i - 1].size);
                        (base * uni(rng, 0.35, 1.2)).max(0.3 * m)
                    }
                })
                .collect()
        })
        .collect();
    let slopes: Vec<f32> = (0..n_rows)
        .map(|_| clamped_normal(rng, 2f32.to_radians(), 5f32.to_radians()))
        .collect();
    let widths: Vec<f32> = rows
        .iter()
        .zip(&gaps)
        .map(|(r, g)| r.iter().map(|it| it.size * it.bw).sum::<f32>() + g.iter().sum::<f32>())
        .collect();
    let row_h: Vec<f32> = rows
        .iter()
        .zip(&widths)
        .zip(&slopes)
        .map(|((r, wdt), sl)| {
            r.iter().map(|it| it.size * it.bh).fold(0.0, f32::max) + wdt * sl.abs() + 0.16 * base
        })
        .collect();
    let row_gaps: Vec<f32> = (0..n_rows)
        .map(|i| {
            if i == 0 {
                0.0
            } else {
                base * uni(rng, 0.4, 1.0)
            }
        })
        .collect();
    let total_h: f32 = row_h.iter().sum::<f32>() + row_gaps.iter().sum::<f32>();
    let max_w = widths.iter().fold(0.0f32, |a, &b| a.max(b));
    let k = (avail.0 / max_w).min(avail.1 / total_h).min(1.0);
    let leftover = (avail.1 - total_h * k).max(0.0);
    let spread = if n_rows > 1 {
        uni(rng, 0.0, 0.7) * leftover / (n_rows - 1) as f32
    } else {
        0.0
    };
    let mut y = top + uni(rng, 0.0, (leftover - spread * (n_rows - 1) as f32) * 0.5);
    let mut rects_mm: Vec<(f32, f32, f32, f32)> = vec![];
    for (ri, row) in rows.iter().enumerate() {
        y += row_gaps[ri] * k + if ri > 0 { spread } else { 0.0 };
        let rh = row_h[ri] * k;
        let mut x = margin.0 + uni(rng, 0.0, (avail.0 - widths[ri] * k).max(0.0) * 0.7);
        let x_start = x;
        let mid = y + rh / 2.0;
        for (i, it) in row.iter().enumerate() {
            x += gaps[ri][i] * k;
            let size = it.size * k;
            let gw = it.bw * size;
            let cx = x + gw / 2.0;
            let drift = clamped_normal(rng, 0.03 * base * k, 0.08 * base * k);
            let cy = mid + (cx - x_start - widths[ri] * k / 2.0) * slopes[ri].tan() + drift;
            let ink = if pen_per_glyph && i + ri > 0 {
                inks.push(Ink::random(rng));
                inks.len() - 1
            } else {
                0
            };
            rects_mm.push((
                cx - gw / 2.0,
                cy - it.bh * size / 2.0,
                cx + gw / 2.0,
                cy + it.bh * size / 2.0,
            ));
            placed.push(Placed {
                symbol: it.symbol,
                glyph: turn(&it.glyph, rect.angle),
                center: rect.to_world(cx, cy),
                size,
                ink,
            });
            x += gw;
        }
        y += rh;
    }
    // Distractors, in paper coordinates, away from the arrows.
    if distractors {
        let printed = Ink {
            kind: InkKind::Ballpoint,
            color: [0.12, 0.12, 0.13],
            width_mm: uni(rng, 0.5, 0.9),
            opacity: 0.95,
            grain: 0.0,
            pressure_width: 0.0,
            seed: 1,
        };
        if title {
            let th = uni(rng, 4.0, 7.0);
            let tw = uni(rng, 40.0, avail.0 * 0.8) / th;
            let g = title_glyph(rng, tw);
            let tx = margin.0 + uni(rng, 0.0, (avail.0 - tw * th).max(0.0));
            let ty = margin.1 + uni(rng, 0.0, 8.0);
            // The title glyph's origin is its top-left; shift it through the centre convention.
            let g = turn(&g.map(|x, y| (x * th, y * th)), rect.angle);
            marks.push((g, rect.to_world(tx, ty), 1.0, printed.clone(), 1.0));
        }
        let n = int(rng, 1, 2);
        for _ in 0..n {
            let kind = rng.random_range(0..3);
            let (g, size, ink, alpha) = match kind {
                0 => {
                    // A smudge: a wide, faint graphite blob.
                    let r = uni(rng, 4.0, 12.0);
                    let poly: Vec<(f32, f32)> = (0..20)
                        .map(|i| {
                            let a = i as f32 / 20.0 * std::f32::consts::TAU;
                            let rr = 1.0 + 0.25 * (3.0 * a).sin();
                            (rr * a.cos(), 0.6 * rr * a.sin())
                        })
                        .collect();
                    let mut smudge = Ink::random(rng);
                    smudge.kind = InkKind::Pencil;
                    smudge.color = [0.45, 0.45, 0.47];
                    smudge.grain = 0.8;
                    (
                        mark_glyph(vec![], vec![poly]),
                        r,
                        smudge,
                        uni(rng, 0.15, 0.35),
                    )
                }
                1 => {
                    let l = uni(rng, 3.0, 10.0);
                    let a = uni(rng, 0.0, std::f32::consts::PI);
                    let bow = uni(rng, -0.15, 0.15);
                    let pts = (0..8)
                        .map(|i| {
                            let t = i as f32 / 7.0 - 0.5;
                            (
                                t * a.cos() - bow * (1.0 - 4.0 * t * t) * a.sin(),
                                t * a.sin() + bow * (1.0 - 4.0 * t * t) * a.cos(),
                            )
                        })
                        .collect();
                    (mark_glyph(vec![pts], vec![]), l, inks[0].clone(), 1.0)
                }
                _ => {
                    let poly: Vec<(f32, f32)> = (0..10)
                        .map(|i| {
                            let a = i as f32 / 10.0 * std::f32::consts::TAU;
                            (a.cos(), a.sin())
                        })
                        .collect();
                    let mut ring = poly.clone();
                    ring.push(poly[0]);
                    (
                        mark_glyph(vec![ring], vec![poly]),
                        uni(rng, 0.6, 1.5),
                        inks[0].clone(),
                        1.0,
                    )
                }
            };
            for _ in 0..20 {
                let px = uni(rng, margin.0, pw - margin.0);
                let py = uni(rng, top, ph - margin.1);
                let clear = rects_mm.iter().all(|r| {
                    let pad = 0.3 * base * k + size;
                    px < r.0 - pad || px > r.2 + pad || py < r.1 - pad || py > r.3 + pad
                });
                if clear {
                    marks.push((g, rect.to_world(px, py), size, ink, alpha));
                    break;
                }
            }
        }
    }
    let table = Table::random(rng, &[0.35, 0.25, 0.2, 0.1, 0.1]);
    let cam = camera(rng, w, h, scale, (0.0, 0.0), 0.08);
    let shadow = Shadow {
        dx: uni(rng, -2.0, 2.0),
        dy: uni(rng, -2.0, 2.0),
        blur: uni(rng, 1.5, 5.0),
        dark: uni(rng, 0.1, 0.35),
    };
    Some(Scene {
        table: Some(table),
        rects: vec![rect],
        shadow,
        h: cam,
        stacked: false,
    })
}

fn cards(
    rng: &mut Rng,
    w: u32,
    h: u32,
    inks: &mut Vec<Ink>,
    placed: &mut Vec<Placed>,
    hand: crate::Hand,
    spacing: crate::CardSpacing,
) -> Option<Scene> {
    let crowded = spacing == crate::CardSpacing::Crowded;
    let n = int(rng, 2, 10);
    let n_rows = if n <= 3 {
        if chance(rng, 0.85) { 1 } else { 2 }
    } else if n >= 7 {
        if chance(rng, 0.8) { 2 } else { 1 }
    } else if chance(rng, 0.5) {
        2
    } else {
        1
    };
    let n_rows = n_rows.min(n);
    let cols = n.div_ceil(n_rows);
    let portrait = chance(rng, 0.7);
    let (cw, ch) = {
        let j = uni(rng, 0.93, 1.07);
        if portrait {
            (50.0 * j, 70.0 * j)
        } else {
            (70.0 * j, 50.0 * j)
        }
    };
    let max_tilt = 8f32.to_radians();
    let ext_w = cw * max_tilt.cos() + ch * max_tilt.sin();
    let ext_h = cw * max_tilt.sin() + ch * max_tilt.cos();
    let mut gap_x = uni(rng, 5.0, 30.0);
    let mut gap_y = uni(rng, 5.0, 30.0);
    let mut pitch = (ext_w + gap_x, ext_h + gap_y);
    let mut jitter = (gap_x * 0.3, gap_y * 0.3);
    if crowded {
        // Negative gaps: the next card (drawn later, so on top) lies over this one.
        gap_x = uni(rng, -6.0, 1.5);
        gap_y = uni(rng, -5.0, 3.0);
        pitch = (cw + gap_x, ch + gap_y);
        jitter = (0.8, 0.8);
    }
    // What the neighbour to the right and the row below may cover of a card, with room for
    // the jitter and the tilt of two cards.
    let covered_right = (-gap_x).max(0.0) + 2.0 * jitter.0 + 0.15 * ch;
    let covered_below = (-gap_y).max(0.0) + 2.0 * jitter.1 + 0.15 * cw;
    let layout_w = cols as f32 * pitch.0;
    let layout_h = n_rows as f32 * pitch.1;
    let fill = uni(rng, 0.6, 0.95);
    // Keep glyphs within typical photo sizes (≤ ~260 px at 1600 px).
    let long = w.max(h) as f32;
    let cap = 6.5 * long / 1600.0;
    let scale = (fill * (w as f32 / layout_w).min(h as f32 / layout_h)).min(cap);
    let same_pen = chance(rng, 0.5);
    let corner = if chance(rng, 0.4) {
        uni(rng, 0.0, 0.5)
    } else {
        uni(rng, 2.0, 6.0)
    };
    let mut rects = vec![];
    let mut k = 0;
    let row_shift = uni(rng, -0.5, 0.5) * pitch.0;
    for r in 0..n_rows {
        let in_row = if r + 1 == n_rows { n - k } else { cols };
        let row_w = in_row as f32 * pitch.0;
        for c in 0..in_row {
            // Apart, the jitter is computed as it always was, so that seeded pages stay the same
            // to the last bit.
            let (jx, jy) = if crowded {
                (
                    uni(rng, -1.0, 1.0) * jitter.0,
                    uni(rng, -1.0, 1.0) * jitter.1,
                )
            } else {
                (
                    uni(rng, -1.0, 1.0) * gap_x * 0.3,
                    uni(rng, -1.0, 1.0) * gap_y * 0.3,
                )
            };
            let shift = if r > 0 {
                row_shift.clamp(-(layout_w - row_w) / 2.0, (layout_w - row_w) / 2.0)
            } else {
                0.0
            };
            let center = (
                -row_w / 2.0 + (c as f32 + 0.5) * pitch.0 + jx + shift,
                -layout_h / 2.0 + (r as f32 + 0.5) * pitch.1 + jy,
            );
            let tilt = clamped_normal(rng, 3.5f32.to_radians(), max_tilt);
            let rect = Rect {
                center,
                half: (cw / 2.0, ch / 2.0),
                angle: if crowded { tilt / 2.0 } else { tilt },
                radius: corner,
                paper: Paper::random_card(rng),
            };
            let symbol = random_symbol(rng);
            let glyph = draw_glyph(hand, symbol, rng);
            let (x0, y0, x1, y1) = glyph.bounds();
            // The part of the card no neighbour covers (all of it when the cards lie apart).
            let (open_w, open_h) = if crowded {
                let right = if c + 1 < in_row { covered_right } else { 0.0 };
                let below = if r + 1 < n_rows { covered_below } else { 0.0 };
                (cw - right, ch - below)
            } else {
                (cw, ch)
            };
            let size = (cw * uni(rng, 0.5, 0.8))
                .min(0.8 * open_w / (x1 - x0).max(0.05))
                .min(0.8 * open_h / (y1 - y0).max(0.05));
            let free = (
                (open_w - (x1 - x0) * size) / 2.0 * 0.6,
                (open_h - (y1 - y0) * size) / 2.0 * 0.6,
            );
            let local = (
                open_w / 2.0 + uni(rng, -free.0, free.0) - (x0 + x1) / 2.0 * size,
                open_h / 2.0 + uni(rng, -free.1, free.1) - (y0 + y1) / 2.0 * size,
            );
            let ink = if same_pen || k == 0 {
                0
            } else {
                inks.push(Ink::random(rng));
                inks.len() - 1
            };
            // Glyphs are drawn on the card, so they turn with it.
            let glyph = turn(&glyph, rect.angle);
            placed.push(Placed {
                symbol,
                glyph,
                center: rect.to_world(local.0, local.1),
                size,
                ink,
            });
            rects.push(rect);
            k += 1;
        }
    }
    // A card lying over the one before it must leave that card's glyph in view.
    if crowded {
        for (k, p) in placed.iter().enumerate() {
            if covered(&p.glyph, p.center, p.size, &rects[k + 1..], 1.0) {
                return None;
            }
        }
    }
    let table = Table::random(rng, &[0.3, 0.25, 0.1, 0.2, 0.15]);
    let focus = (uni(rng, -10.0, 10.0), uni(rng, -10.0, 10.0));
    let cam = camera(rng, w, h, scale, focus, 0.08);
    let shadow = Shadow {
        dx: uni(rng, -2.5, 2.5),
        dy: uni(rng, -2.5, 2.5),
        blur: uni(rng, 1.0, 4.0),
        dark: uni(rng, 0.2, 0.5),
    };
    Some(Scene {
        table: Some(table),
        rects,
        shadow,
        h: cam,
        stacked: crowded,
    })
}

/// Whether any point of `glyph`, placed at `center` with `size` mm per unit, lies under one of
/// `rects` (or within `margin` mm of its edge).
fn covered(glyph: &Glyph, center: (f32, f32), size: f32, rects: &[Rect], margin: f32) -> bool {
    let points = glyph
        .strokes
        .iter()
        .flat_map(|s| s.points.iter().map(|p| (p.x, p.y)))
        .chain(glyph.fills.iter().flatten().copied());
    points.into_iter().any(|(x, y)| {
        let (wx, wy) = (center.0 + x * size, center.1 + y * size);
        rects.iter().any(|r| r.sdf(wx, wy) < margin)
    })
}

/// Renders a page of the given size; retries with derived seeds until the layout is valid.
pub(crate) fn render_page_sized(
    seed: u64,
    mode: Option<LayoutMode>,
    w: u32,
    h: u32,
    hand: crate::Hand,
    spacing: crate::CardSpacing,
) -> (RgbImage, GroundTruth) {
    let (w, h) = (w.max(64), h.max(64));
    let mut rng = Rng::seed_from_u64(mix(seed, 0x9a9e));
    let mode = mode.unwrap_or(if rng.random::<bool>() {
        LayoutMode::Sheet
    } else {
        LayoutMode::Cards
    });
    for attempt_no in 0..32u64 {
        if let Some(r) = attempt(mix(seed, 1000 + attempt_no), mode, w, h, hand, spacing) {
            return r;
        }
    }
    // Extremely unlikely: a plain photo of the table with no symbols.
    let c = Canvas::new(w, h, [0.5, 0.5, 0.5]);
    (
        c.to_image(),
        GroundTruth {
            image: String::new(),
            mode,
            width: w,
            height: h,
            symbols: vec![],
            tags: vec![],
        },
    )
}

/// One cropped glyph on paper (see [`crate::render_glyph`]).
pub(crate) fn render_glyph(symbol: Symbol, seed: u64, hand: crate::Hand) -> RgbImage {
    let mut rng = Rng::seed_from_u64(mix(seed, 0x6c79));
    let second = match hand {
        crate::Hand::First => false,
        crate::Hand::Second => true,
        crate::Hand::Both => seed & 1 == 1,
    };
    // The first generator draws from the crop's own stream (so its crops do not depend on the
    // second generator); the second from a seed of its own.
    let glyph = if second {
        crate::second_hand::glyph(symbol, mix(seed, 0x2d))
    } else {
        strokes::generate(symbol, &mut rng)
    };
    let ink = Ink::random(&mut rng);
    let paper = if chance(&mut rng, 0.75) {
        Paper::random_sheet(&mut rng)
    } else {
        Paper::random_card(&mut rng)
    };
    // Log-uniform glyph size in pixels, physical size 15–45 mm.
    let size_px = (40f32.ln() + (260f32.ln() - 40f32.ln()) * rng.random::<f32>()).exp();
    let size_mm = uni(&mut rng, 15.0, 45.0);
    let scale = size_px / size_mm;
    let (x0, y0, x1, y1) = glyph.bounds();
    let (gw, gh) = ((x1 - x0) * size_px, (y1 - y0) * size_px);
    let pen = ink.width_mm * scale;
    let m = |rng: &mut Rng| uni(rng, 0.1, 0.3) * size_px + pen;
    let (ml, mr, mt, mb) = (m(&mut rng), m(&mut rng), m(&mut rng), m(&mut rng));
    let w = (gw + ml + mr).ceil().max(8.0) as u32;
    let h = (gh + mt + mb).ceil().max(8.0) as u32;
    // World = paper mm; the glyph centre sits at the world origin, the paper pattern at a slight
    // angle and a mild perspective.
    let focus = (
        ((mr - ml) / 2.0 + (x0 + x1) / 2.0 * size_px) / scale,
        ((mb - mt) / 2.0 + (y0 + y1) / 2.0 * size_px) / scale,
    );
    let cam = camera(&mut rng, w, h, scale, focus, 0.05);
    let rect = Rect {
        center: (0.0, 0.0),
        half: (2000.0, 2000.0),
        angle: clamped_normal(&mut rng, 2f32.to_radians(), 6f32.to_radians()),
        radius: 0.0,
        paper,
    };
    let scene = Scene {
        table: None,
        rects: vec![rect],
        shadow: Shadow {
            dx: 0.0,
            dy: 0.0,
            blur: 1.0,
            dark: 0.0,
        },
        h: cam,
        stacked: false,
    };
    let mut canvas = scene.render_background(w, h);
    scene.draw(&mut canvas, &glyph, (0.0, 0.0), size_mm, &ink);
    let mut fx = Effects::random(&mut rng, 0.6);
    fx.gradient = (fx.gradient.0 * 0.4, fx.gradient.1 * 0.4);
    fx.vignette *= 0.3;
    fx.apply(&mut canvas);
    let img = canvas.to_image();
    if chance(&mut rng, 0.7) {
        let q = rng.random_range(35..=92u8);
        if let Ok(j) = jpeg_roundtrip(&img, q) {
            return j;
        }
    }
    img
}
