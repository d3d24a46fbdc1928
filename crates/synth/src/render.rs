//! Rasterising strokes and compositing ink onto paper.
//!
//! Strokes are rasterised by hand: every segment of a polyline is a capsule whose radius is
//! interpolated between its end points (width follows pen pressure), and a pixel's coverage is
//! `clamp(r + 0.5 − d, 0, 1)` for its distance `d` to the segment — a cheap, good box-filter
//! anti-aliasing. Coverages of overlapping segments are combined with `max`, so a stroke does
//! not darken where its own segments overlap. Filled polygons (triangle heads, blobs) are
//! scan-tested per pixel; their outline stroke provides the anti-aliased edge.
//!
//! Ink is composited multiplicatively (`paper × lerp(1, ink colour, alpha)`), which behaves like
//! a transparent dye or graphite layer: yellow felt-tip on cream paper looks yellowish-cream,
//! dark pencil on a shadowed spot gets darker. The three pen families follow what children use:
//!
//! | ink | share | width | look |
//! |---|---|---|---|
//! | pencil | 35 % | 0.35–0.9 mm | grey graphite, alpha 0.45–0.85, strong per-pixel grain |
//! | ballpoint | 30 % | 0.3–0.65 mm | blue (60 %) / black (30 %) / red or green, random skips |
//! | felt-tip | 35 % | 0.8–2.4 mm | any saturated colour; light yellow/pink in 6 % |
//!
//! Paper is described in millimetres ([`Paper::color_at`]) so ruling (8 mm, faint blue or grey,
//! sometimes a red margin line) and squares (5 mm grid) keep their physical size whatever the
//! glyph or photo scale.

use crate::strokes::Glyph;
use crate::util::{Rng, chance, fbm, hash2, uni, value_noise, weighted};
use rand::RngExt;

/// An RGB image in linear-ish `[0, 1]` floats, interleaved.
#[derive(Debug, Clone)]
pub struct Canvas {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 × width × height` values, row-major RGB.
    pub data: Vec<f32>,
}

impl Canvas {
    /// A canvas filled with one colour.
    pub fn new(width: u32, height: u32, color: [f32; 3]) -> Canvas {
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(3 * n);
        for _ in 0..n {
            data.extend_from_slice(&color);
        }
        Canvas {
            width,
            height,
            data,
        }
    }

    /// Converts to an 8-bit image (clamping).
    pub fn to_image(&self) -> image::RgbImage {
        let buf: Vec<u8> = self
            .data
            .iter()
            .map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
            .collect();
        image::RgbImage::from_raw(self.width, self.height, buf).expect("buffer size matches")
    }
}

/// A coverage (alpha) mask over a rectangle of image pixels.
#[derive(Debug, Clone)]
pub struct Coverage {
    /// Left edge of the mask in image pixels.
    pub x0: i32,
    /// Top edge of the mask in image pixels.
    pub y0: i32,
    /// Width of the mask.
    pub width: u32,
    /// Height of the mask.
    pub height: u32,
    /// Coverage in `[0, 1]`, row-major.
    pub data: Vec<f32>,
}

impl Coverage {
    /// An empty mask covering the given rectangle.
    pub fn new(x0: i32, y0: i32, width: u32, height: u32) -> Coverage {
        Coverage {
            x0,
            y0,
            width,
            height,
            data: vec![0.0; width as usize * height as usize],
        }
    }

    /// Tight box `(x0, y0, x1, y1)` (half-open, image pixels) of coverage above `threshold`,
    /// clipped to `[0, w) × [0, h)`; `None` if nothing is covered there.
    pub fn tight_box(&self, threshold: f32, w: u32, h: u32) -> Option<(u32, u32, u32, u32)> {
        let (x0, y0, x1, y1) = self.ink_bounds(threshold)?;
        let (x0, y0) = (x0.max(0) as u32, y0.max(0) as u32);
        let (x1, y1) = (x1.max(0) as u32, y1.max(0) as u32);
        let (x1, y1) = (x1.min(w), y1.min(h));
        if x0 >= x1 || y0 >= y1 {
            None
        } else {
            Some((x0, y0, x1, y1))
        }
    }

    /// Unclipped tight box (half-open, image pixels) of coverage above `threshold`.
    pub fn ink_bounds(&self, threshold: f32) -> Option<(i32, i32, i32, i32)> {
        let mut b: Option<(i32, i32, i32, i32)> = None;
        for yy in 0..self.height as i32 {
            let y = yy + self.y0;
            for xx in 0..self.width as i32 {
                let x = xx + self.x0;
                if self.data[(yy * self.width as i32 + xx) as usize] > threshold {
                    b = Some(match b {
                        None => (x, y, x + 1, y + 1),
                        Some(b) => (b.0.min(x), b.1.min(y), b.2.max(x + 1), b.3.max(y + 1)),
                    });
                }
            }
        }
        b
    }
}

/// The three pen families.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InkKind {
    /// Grey, grainy graphite.
    Pencil,
    /// Thin blue or black line with skips.
    Ballpoint,
    /// Thick saturated colour.
    FeltTip,
}

/// A pen: kind, colour (as a transmittance filter), width and opacity.
#[derive(Debug, Clone)]
pub struct Ink {
    /// Pen family.
    pub kind: InkKind,
    /// Colour the ink gives on white paper at full alpha.
    pub color: [f32; 3],
    /// Line width in millimetres at full pressure.
    pub width_mm: f32,
    /// Alpha at full coverage.
    pub opacity: f32,
    /// Strength of the pencil grain (0 = none).
    pub grain: f32,
    /// How much pressure modulates width (0 = constant width).
    pub pressure_width: f32,
    /// Seed of the ink's own noise (grain, skips).
    pub seed: u32,
}

impl Ink {
    /// A random pen, with the shares of the module docs.
    pub fn random(rng: &mut Rng) -> Ink {
        let seed = rng.random::<u32>();
        match weighted(rng, &[0.35, 0.3, 0.35]) {
            0 => {
                let g = uni(rng, 0.22, 0.45);
                Ink {
                    kind: InkKind::Pencil,
                    color: [g, g, g * uni(rng, 1.0, 1.08)],
                    width_mm: uni(rng, 0.35, 0.9),
                    opacity: uni(rng, 0.45, 0.85),
                    grain: uni(rng, 0.35, 0.7),
                    pressure_width: 0.4,
                    seed,
                }
            }
            1 => {
                let color = match weighted(rng, &[0.6, 0.3, 0.05, 0.05]) {
                    0 => [
                        uni(rng, 0.05, 0.2),
                        uni(rng, 0.1, 0.25),
                        uni(rng, 0.45, 0.7),
                    ],
                    1 => {
                        let g = uni(rng, 0.06, 0.18);
                        [g, g, g + 0.02]
                    }
                    2 => [uni(rng, 0.65, 0.8), 0.12, 0.15],
                    _ => [0.1, uni(rng, 0.4, 0.55), 0.2],
                };
                Ink {
                    kind: InkKind::Ballpoint,
                    color,
                    width_mm: uni(rng, 0.3, 0.65),
                    opacity: uni(rng, 0.75, 0.97),
                    grain: 0.0,
                    pressure_width: 0.3,
                    seed,
                }
            }
            _ => {
                let palette: [[f32; 3]; 12] = [
                    [0.85, 0.1, 0.12],  // red
                    [0.1, 0.55, 0.2],   // green
                    [0.1, 0.25, 0.8],   // blue
                    [0.45, 0.15, 0.6],  // purple
                    [0.95, 0.5, 0.08],  // orange
                    [0.08, 0.08, 0.1],  // black
                    [0.45, 0.25, 0.12], // brown
                    [0.9, 0.25, 0.55],  // pink
                    [0.05, 0.1, 0.4],   // dark blue
                    [0.15, 0.6, 0.85],  // light blue
                    [0.1, 0.65, 0.6],   // teal
                    [0.35, 0.7, 0.15],  // light green
                ];
                let color = if chance(rng, 0.06) {
                    // The rare light colours: yellow, light pink.
                    if chance(rng, 0.6) {
                        [0.98, 0.88, 0.15]
                    } else {
                        [0.98, 0.65, 0.75]
                    }
                } else {
                    let c = palette[rng.random_range(0..palette.len())];
                    c.map(|v| (v + uni(rng, -0.06, 0.06)).clamp(0.0, 1.0))
                };
                Ink {
                    kind: InkKind::FeltTip,
                    color,
                    width_mm: uni(rng, 0.8, 2.4),
                    opacity: uni(rng, 0.85, 1.0),
                    grain: if chance(rng, 0.3) {
                        uni(rng, 0.05, 0.2)
                    } else {
                        0.0
                    },
                    pressure_width: 0.15,
                    seed,
                }
            }
        }
    }
}

/// Rasterises `glyph` into an image-space coverage mask.
///
/// `to_px` maps unit-box glyph coordinates to image pixels and `px_per_mm` is the local scale
/// of that mapping (for the pen width).
pub fn rasterize(
    glyph: &Glyph,
    to_px: impl Fn(f32, f32) -> (f32, f32),
    px_per_mm: f32,
    ink: &Ink,
) -> Coverage {
    let width_px = (ink.width_mm * px_per_mm).max(0.6);
    let strokes: Vec<Vec<(f32, f32, f32)>> = glyph
        .strokes
        .iter()
        .map(|s| {
            s.points
                .iter()
                .map(|p| {
                    let (x, y) = to_px(p.x, p.y);
                    let w = width_px * (1.0 - ink.pressure_width + ink.pressure_width * p.pressure);
                    (x, y, w)
                })
                .collect()
        })
        .collect();
    let fills: Vec<Vec<(f32, f32)>> = glyph
        .fills
        .iter()
        .map(|poly| poly.iter().map(|&(x, y)| to_px(x, y)).collect())
        .collect();
    let mut b = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for &(x, y, _) in strokes.iter().flatten() {
        b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
    }
    for &(x, y) in fills.iter().flatten() {
        b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
    }
    if b.0 > b.2 || !b.0.is_finite() || !b.3.is_finite() {
        return Coverage::new(0, 0, 0, 0);
    }
    let pad = width_px + 2.0;
    let x0 = (b.0 - pad).floor() as i32;
    let y0 = (b.1 - pad).floor() as i32;
    let x1 = (b.2 + pad).ceil() as i32;
    let y1 = (b.3 + pad).ceil() as i32;
    let mut cov = Coverage::new(x0, y0, (x1 - x0).max(1) as u32, (y1 - y0).max(1) as u32);
    for poly in &fills {
        fill_polygon(&mut cov, poly);
    }
    for (si, s) in strokes.iter().enumerate() {
        let mut arc = 0.0f32;
        for w in s.windows(2) {
            let (a, bb) = (w[0], w[1]);
            let seg = ((bb.0 - a.0).powi(2) + (bb.1 - a.1).powi(2)).sqrt();
            let (alpha_a, alpha_b) = match ink.kind {
                InkKind::Ballpoint => (
                    skip(arc, ink.seed, si as u32, px_per_mm),
                    skip(arc + seg, ink.seed, si as u32, px_per_mm),
                ),
                _ => (1.0, 1.0),
            };
            capsule(&mut cov, a, bb, alpha_a, alpha_b);
            arc += seg;
        }
    }
    cov
}

/// Ballpoint skips: stretches of 0.5–2 mm where the ball rolls dry.
fn skip(arc_px: f32, seed: u32, stroke: u32, px_per_mm: f32) -> f32 {
    let v = value_noise(
        arc_px / (1.2 * px_per_mm.max(0.5)),
        stroke as f32 * 17.3,
        seed,
    );
    if v > 0.88 { 0.5 } else { 1.0 }
}

fn capsule(cov: &mut Coverage, a: (f32, f32, f32), b: (f32, f32, f32), alpha_a: f32, alpha_b: f32) {
    let r = a.2.max(b.2) / 2.0 + 1.0;
    let lx0 = ((a.0.min(b.0) - r).floor() as i32 - cov.x0).max(0);
    let ly0 = ((a.1.min(b.1) - r).floor() as i32 - cov.y0).max(0);
    let lx1 = ((a.0.max(b.0) + r).ceil() as i32 - cov.x0).min(cov.width as i32 - 1);
    let ly1 = ((a.1.max(b.1) + r).ceil() as i32 - cov.y0).min(cov.height as i32 - 1);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = (dx * dx + dy * dy).max(1e-9);
    for ly in ly0..=ly1 {
        let py = (ly + cov.y0) as f32 + 0.5;
        let row = ly as usize * cov.width as usize;
        for lx in lx0..=lx1 {
            let px = (lx + cov.x0) as f32 + 0.5;
            let t = (((px - a.0) * dx + (py - a.1) * dy) / l2).clamp(0.0, 1.0);
            let (qx, qy) = (a.0 + t * dx - px, a.1 + t * dy - py);
            let d = (qx * qx + qy * qy).sqrt();
            let w = a.2 + (b.2 - a.2) * t;
            let c = if w >= 1.0 {
                (w / 2.0 + 0.5 - d).clamp(0.0, 1.0)
            } else {
                (1.0 - d).clamp(0.0, 1.0) * w
            };
            let c = c * (alpha_a + (alpha_b - alpha_a) * t);
            let cell = &mut cov.data[row + lx as usize];
            if c > *cell {
                *cell = c;
            }
        }
    }
}

fn fill_polygon(cov: &mut Coverage, poly: &[(f32, f32)]) {
    if poly.len() < 3 {
        return;
    }
    let mut b = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for &(x, y) in poly {
        b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
    }
    let lx0 = (b.0.floor() as i32 - cov.x0).max(0);
    let ly0 = (b.1.floor() as i32 - cov.y0).max(0);
    let lx1 = (b.2.ceil() as i32 - cov.x0).min(cov.width as i32 - 1);
    let ly1 = (b.3.ceil() as i32 - cov.y0).min(cov.height as i32 - 1);
    for ly in ly0..=ly1 {
        let py = (ly + cov.y0) as f32 + 0.5;
        for lx in lx0..=lx1 {
            let px = (lx + cov.x0) as f32 + 0.5;
            let mut inside = false;
            let mut j = poly.len() - 1;
            for i in 0..poly.len() {
                let (xi, yi) = poly[i];
                let (xj, yj) = poly[j];
                if (yi > py) != (yj > py) && px < (xj - xi) * (py - yi) / (yj - yi) + xi {
                    inside = !inside;
                }
                j = i;
            }
            if inside {
                cov.data[ly as usize * cov.width as usize + lx as usize] = 1.0;
            }
        }
    }
}

/// Composites a coverage mask of `ink` onto the canvas.
pub fn composite(canvas: &mut Canvas, cov: &Coverage, ink: &Ink) {
    let (w, h) = (canvas.width as i32, canvas.height as i32);
    for ly in 0..cov.height as i32 {
        let y = ly + cov.y0;
        if y < 0 || y >= h {
            continue;
        }
        for lx in 0..cov.width as i32 {
            let x = lx + cov.x0;
            if x < 0 || x >= w {
                continue;
            }
            let c = cov.data[(ly * cov.width as i32 + lx) as usize];
            if c <= 0.0 {
                continue;
            }
            let mut a = c * ink.opacity;
            if ink.grain > 0.0 {
                // Graphite catches on the paper's tooth: fine, slightly streaky grain.
                let n = 0.6 * hash2(x, y, ink.seed)
                    + 0.4 * value_noise(x as f32 * 0.7, y as f32 * 0.35, ink.seed ^ 0x55);
                a *= 1.0 - ink.grain * (1.0 - n * 1.4).clamp(0.0, 1.0);
            }
            let i = 3 * (y as usize * canvas.width as usize + x as usize);
            for k in 0..3 {
                canvas.data[i + k] *= 1.0 - a + a * ink.color[k];
            }
        }
    }
}

/// Ruling of a sheet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ruling {
    /// No lines.
    Plain,
    /// Horizontal lines `spacing_mm` apart, optionally with a red margin line.
    Ruled {
        /// Distance between lines.
        spacing_mm: f32,
        /// Distance of the vertical margin line from the left edge, if any.
        margin_mm: Option<f32>,
    },
    /// A square grid.
    Squared {
        /// Size of one square.
        spacing_mm: f32,
    },
}

/// A paper surface: base colour, texture and printed ruling, in millimetres.
#[derive(Debug, Clone)]
pub struct Paper {
    /// Base colour (white to cream, or a pastel card colour).
    pub color: [f32; 3],
    /// Printed lines.
    pub ruling: Ruling,
    /// Colour of the printed lines (faint blue or grey).
    pub line_color: [f32; 3],
    /// Width of printed lines in mm.
    pub line_mm: f32,
    /// Offset of the ruling in mm (lines do not start at the sheet's edge).
    pub offset: (f32, f32),
    /// Strength of the paper's fibre texture.
    pub texture: f32,
    /// Noise seed.
    pub seed: u32,
}

impl Paper {
    /// A random exercise-book sheet: white to cream; 35 % plain, 35 % ruled, 30 % squared.
    pub fn random_sheet(rng: &mut Rng) -> Paper {
        let warm = uni(rng, 0.0, 1.0).powi(2);
        let bright = uni(rng, 0.93, 1.0);
        let color = [
            bright,
            bright * (1.0 - 0.03 * warm),
            bright * (1.0 - 0.1 * warm),
        ];
        let ruling = match weighted(rng, &[0.35, 0.35, 0.3]) {
            0 => Ruling::Plain,
            1 => Ruling::Ruled {
                spacing_mm: uni(rng, 7.0, 9.0),
                margin_mm: if chance(rng, 0.4) {
                    Some(uni(rng, 20.0, 35.0))
                } else {
                    None
                },
            },
            _ => Ruling::Squared {
                spacing_mm: uni(rng, 4.8, 5.2),
            },
        };
        let line_color = if chance(rng, 0.7) {
            [
                uni(rng, 0.55, 0.75),
                uni(rng, 0.7, 0.85),
                uni(rng, 0.88, 0.97),
            ]
        } else {
            let g = uni(rng, 0.6, 0.8);
            [g, g, g]
        };
        Paper {
            color,
            ruling,
            line_color,
            line_mm: uni(rng, 0.15, 0.35),
            offset: (uni(rng, 0.0, 10.0), uni(rng, 0.0, 10.0)),
            texture: uni(rng, 0.005, 0.03),
            seed: rng.random(),
        }
    }

    /// A random card: white (50 %) or a pastel colour, unruled (15 % squared).
    pub fn random_card(rng: &mut Rng) -> Paper {
        let color = if chance(rng, 0.5) {
            let b = uni(rng, 0.93, 1.0);
            [b, b * uni(rng, 0.98, 1.0), b * uni(rng, 0.95, 1.0)]
        } else {
            let pastels: [[f32; 3]; 6] = [
                [1.0, 0.95, 0.7],
                [0.99, 0.82, 0.85],
                [0.8, 0.9, 1.0],
                [0.82, 0.95, 0.8],
                [0.9, 0.85, 0.98],
                [1.0, 0.88, 0.75],
            ];
            pastels[rng.random_range(0..pastels.len())]
                .map(|v| (v + uni(rng, -0.04, 0.02)).min(1.0))
        };
        let mut p = Paper::random_sheet(rng);
        p.color = color;
        p.ruling = if chance(rng, 0.15) {
            Ruling::Squared { spacing_mm: 5.0 }
        } else {
            Ruling::Plain
        };
        p
    }

    /// Colour at paper position `(u, v)` mm; `px_mm` is the size of one image pixel in mm.
    pub fn color_at(&self, u: f32, v: f32, px_mm: f32) -> [f32; 3] {
        let tex = 1.0 - self.texture * fbm(u * 2.0, v * 2.0, 1.5, 2, self.seed);
        let mut c = self.color.map(|x| x * tex);
        let half = self.line_mm / 2.0;
        let line = |d: f32| -> f32 {
            // Box-filtered line of half-width `half` seen through a pixel of size px_mm.
            let lo = (d - px_mm / 2.0).max(-half);
            let hi = (d + px_mm / 2.0).min(half);
            ((hi - lo) / px_mm).clamp(0.0, 1.0)
        };
        let mut ink = 0.0f32;
        let dist = |x: f32, s: f32| -> f32 {
            let m = (x).rem_euclid(s);
            m.min(s - m)
        };
        match self.ruling {
            Ruling::Plain => {}
            Ruling::Ruled {
                spacing_mm,
                margin_mm,
            } => {
                ink = ink.max(line(dist(v - self.offset.1, spacing_mm)));
                if let Some(m) = margin_mm {
                    let a = line((u - m).abs()) * 0.9;
                    if a > 0.0 {
                        let red = [0.92, 0.45, 0.45];
                        for k in 0..3 {
                            c[k] *= 1.0 - a + a * red[k];
                        }
                    }
                }
            }
            Ruling::Squared { spacing_mm } => {
                ink = ink
                    .max(line(dist(v - self.offset.1, spacing_mm)))
                    .max(line(dist(u - self.offset.0, spacing_mm)));
            }
        }
        if ink > 0.0 {
            for k in 0..3 {
                c[k] *= 1.0 - ink + ink * self.line_color[k];
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strokes::glyph;
    use hpl_core::Symbol;
    use rand::SeedableRng;

    #[test]
    fn rasterised_glyph_covers_its_strokes() {
        let g = glyph(Symbol::Up, 3);
        let mut rng = Rng::seed_from_u64(1);
        let ink = Ink::random(&mut rng);
        let cov = rasterize(&g, |x, y| (50.0 + 80.0 * x, 50.0 + 80.0 * y), 4.0, &ink);
        let b = cov.tight_box(0.25, 100, 100).unwrap();
        assert!(b.0 >= 5 && b.2 <= 95 && b.1 >= 5 && b.3 <= 95, "{b:?}");
        assert!(b.3 - b.1 > 70, "{b:?}");
    }
}
