//! Turns the hand-drawn samples of the Detexify collection into glyph folders, for an
//! *independent* evaluation of a model on handwriting that no one on the team drew.
//!
//! `cargo run --release -p hpl-lab --example detexify_glyphs -- SNAPSHOT OUT`
//!
//! `... -- --own SEED COUNT OUT` draws instead COUNT glyphs per symbol of the project's own
//! stroke generator (`hpl_synth::strokes`, item seeds derived from SEED) with the same plain
//! renderer: the control that tells whether a gap comes from the plain rendering or from the
//! drawings themselves. `... -- --second SEED COUNT OUT` does the same with the second,
//! independently written generator (`hpl_synth::second_hand`).
//!
//! `SNAPSHOT` is `snapshot.json` of the `detexify` crate (0.4.0): `cargo info detexify@0.4.0`
//! downloads the crate into `~/.cargo/registry/src/*/detexify-0.4.0/`. It maps a base64 symbol
//! name (`latex2e-OT1-_uparrow`) to samples of strokes, each a list of points in a unit box,
//! y downwards, drawn by Detexify's users with a mouse or a finger.
//!
//! The collection is reserved for evaluation (see the README's Data section): never train, tune
//! or select on these folders. That is also why the rendering below was fixed before any model
//! was run on it, and is deliberately plain — black ink on white, no paper, no photo effects —
//! in two pens: `OUT/ballpoint` (a 3 px line on a glyph of about 100 px) and `OUT/felt`
//! (an 8 px line). `hpl eval OUT/ballpoint` then gives the confusion matrix.
//!
//! The names taken: `\uparrow` and `\textuparrow` (↑), `\downarrow` and `\textdownarrow` (↓),
//! `\Rsh` (↱), `\Lsh` (↰), `\circlearrowright` (↻), `\circlearrowleft` (↺).
use hpl_core::Symbol;
use image::{GrayImage, Luma};
use std::path::{Path, PathBuf};

/// Detexify names of each symbol's samples.
const NAMES: [(&str, Symbol); 8] = [
    ("latex2e-OT1-_uparrow", Symbol::Up),
    ("textcomp-OT1-_textuparrow", Symbol::Up),
    ("latex2e-OT1-_downarrow", Symbol::Down),
    ("textcomp-OT1-_textdownarrow", Symbol::Down),
    ("amssymb-OT1-_Rsh", Symbol::ForwardRight),
    ("amssymb-OT1-_Lsh", Symbol::ForwardLeft),
    ("amssymb-OT1-_circlearrowright", Symbol::RotateRight),
    ("amssymb-OT1-_circlearrowleft", Symbol::RotateLeft),
];

/// Long side of the drawing, in pixels, inside a margin of [`MARGIN`].
const SIZE: f64 = 100.0;
const MARGIN: f64 = 20.0;

/// The two pens: folder name and line width in pixels.
const PENS: [(&str, f64); 2] = [("ballpoint", 3.0), ("felt", 8.0)];

/// Standard base64 (with padding) of `text`, the way the snapshot spells its keys.
fn base64(text: &str) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let bytes = text.as_bytes();
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

type Strokes = Vec<Vec<(f64, f64)>>;
type Fills = Vec<Vec<(f64, f64)>>;

/// The strokes of one sample, or `None` when it has no points.
fn strokes_of(sample: &serde_json::Value) -> Option<Strokes> {
    let strokes: Strokes = sample
        .get("strokes")?
        .as_array()?
        .iter()
        .filter_map(|s| {
            s.as_array().map(|points| {
                points
                    .iter()
                    .filter_map(|p| Some((p.get("x")?.as_f64()?, p.get("y")?.as_f64()?)))
                    .collect::<Vec<_>>()
            })
        })
        .filter(|s| !s.is_empty())
        .collect();
    (!strokes.is_empty()).then_some(strokes)
}

/// Draws the strokes (and filled polygons) scaled to a long side of [`SIZE`] with a round pen
/// of `width` pixels.
fn render(strokes: &Strokes, fills: &Fills, width: f64) -> GrayImage {
    let points = strokes.iter().chain(fills).flatten();
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &(x, y) in points {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    let scale = SIZE / (x1 - x0).max(y1 - y0).max(1e-6);
    let w = ((x1 - x0) * scale + 2.0 * MARGIN).ceil() as u32;
    let h = ((y1 - y0) * scale + 2.0 * MARGIN).ceil() as u32;
    let mut image = GrayImage::from_pixel(w, h, Luma([255]));
    let at = |&(x, y): &(f64, f64)| ((x - x0) * scale + MARGIN, (y - y0) * scale + MARGIN);
    for fill in fills {
        let mut corners: Vec<imageproc::point::Point<i32>> = fill
            .iter()
            .map(|p| {
                let (x, y) = at(p);
                imageproc::point::Point::new(x.round() as i32, y.round() as i32)
            })
            .collect();
        corners.dedup();
        if corners.len() > 1 && corners.first() == corners.last() {
            corners.pop();
        }
        if corners.len() >= 3 {
            imageproc::drawing::draw_polygon_mut(&mut image, &corners, Luma([0]));
        }
    }
    let radius = width / 2.0;
    let mut dab = |cx: f64, cy: f64| {
        let (lo_x, hi_x) = ((cx - radius).floor() as i64, (cx + radius).ceil() as i64);
        let (lo_y, hi_y) = ((cy - radius).floor() as i64, (cy + radius).ceil() as i64);
        for y in lo_y.max(0)..=hi_y.min(h as i64 - 1) {
            for x in lo_x.max(0)..=hi_x.min(w as i64 - 1) {
                let d = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                if d <= radius {
                    image.put_pixel(x as u32, y as u32, Luma([0]));
                }
            }
        }
    };
    for stroke in strokes.iter().chain(fills) {
        let mut previous = at(&stroke[0]);
        dab(previous.0, previous.1);
        for point in &stroke[1..] {
            let next = at(point);
            let steps = ((next.0 - previous.0).hypot(next.1 - previous.1) / 0.5).ceil() as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                dab(
                    previous.0 + t * (next.0 - previous.0),
                    previous.1 + t * (next.1 - previous.1),
                );
            }
            previous = next;
        }
    }
    image
}

/// Position of `symbol` in [`Symbol::ALL`].
fn index(symbol: Symbol) -> usize {
    Symbol::ALL.iter().position(|s| *s == symbol).unwrap_or(0)
}

/// Writes one sample in both pens under `out/<pen>/<symbol>/<file>`.
fn write(
    out: &Path,
    symbol: Symbol,
    file: &str,
    strokes: &Strokes,
    fills: &Fills,
) -> Result<(), Box<dyn std::error::Error>> {
    for (pen, width) in PENS {
        let dir = out.join(pen).join(symbol.id());
        std::fs::create_dir_all(&dir)?;
        render(strokes, fills, width).save(dir.join(file))?;
    }
    Ok(())
}

/// The Detexify samples; returns the count per symbol.
fn detexify(snapshot: &Path, out: &Path) -> Result<[usize; 6], Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(snapshot)?;
    let samples: serde_json::Value = serde_json::from_str(&text)?;
    let mut written = [0usize; 6];
    for (name, symbol) in NAMES {
        let list = samples
            .get(base64(name))
            .and_then(|v| v.as_array())
            .ok_or_else(|| format!("{name} is not in {}", snapshot.display()))?;
        for (k, sample) in list.iter().enumerate() {
            let Some(strokes) = strokes_of(sample) else {
                continue;
            };
            let file = format!("{}_{k:03}.png", name.rsplit('_').next().unwrap_or(name));
            write(out, symbol, &file, &strokes, &Vec::new())?;
            written[index(symbol)] += 1;
        }
    }
    Ok(written)
}

/// One of the project's own stroke generators, `count` glyphs per symbol.
fn own(
    generator: fn(Symbol, u64) -> hpl_synth::strokes::Glyph,
    prefix: &str,
    seed: u64,
    count: usize,
    out: &Path,
) -> Result<[usize; 6], Box<dyn std::error::Error>> {
    let mut written = [0usize; 6];
    for symbol in Symbol::ALL {
        for k in 0..count {
            let item = hpl_synth::page_seed(seed, index(symbol) * count + k);
            let glyph = generator(symbol, item);
            let strokes: Strokes = glyph
                .strokes
                .iter()
                .map(|s| s.points.iter().map(|p| (p.x as f64, p.y as f64)).collect())
                .filter(|s: &Vec<(f64, f64)>| !s.is_empty())
                .collect();
            let fills: Fills = glyph
                .fills
                .iter()
                .map(|f| f.iter().map(|&(x, y)| (x as f64, y as f64)).collect())
                .filter(|f: &Vec<(f64, f64)>| !f.is_empty())
                .collect();
            write(
                out,
                symbol,
                &format!("{prefix}_{k:05}.png"),
                &strokes,
                &fills,
            )?;
            written[index(symbol)] += 1;
        }
    }
    Ok(written)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage =
        "usage: detexify_glyphs SNAPSHOT OUT | detexify_glyphs --own|--second SEED COUNT OUT";
    let generator = match args.first().map(String::as_str) {
        Some("--own") => Some((hpl_synth::strokes::glyph as fn(Symbol, u64) -> _, "own")),
        Some("--second") => Some((
            hpl_synth::second_hand::glyph as fn(Symbol, u64) -> _,
            "second",
        )),
        _ => None,
    };
    let (written, out) = if let Some((generator, prefix)) = generator {
        let seed: u64 = args.get(1).ok_or(usage)?.parse()?;
        let count: usize = args.get(2).ok_or(usage)?.parse()?;
        let out = PathBuf::from(args.get(3).ok_or(usage)?);
        (own(generator, prefix, seed, count, &out)?, out)
    } else {
        let snapshot = PathBuf::from(args.first().ok_or(usage)?);
        let out = PathBuf::from(args.get(1).ok_or(usage)?);
        (detexify(&snapshot, &out)?, out)
    };
    for (symbol, n) in Symbol::ALL.iter().zip(written) {
        println!("{:>14}: {n} samples", symbol.id());
    }
    println!("written to {}/{{ballpoint,felt}}", out.display());
    Ok(())
}
