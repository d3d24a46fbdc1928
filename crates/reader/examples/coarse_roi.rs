//! A design measurement for coarse-to-fine page vision (not part of `hpl read`): could a
//! photo be analysed once at low resolution to find *where* the arrows are, so that only those
//! regions need analysing at the working size?
//!
//! `cargo run --release -p hpl-reader --example coarse_roi -- DIR [COARSE_PX] [--rejected] [--verbose]`
//!
//! For each synthetic photo of `DIR` (`hpl synth sheets`, JSON ground truth beside each), the
//! page is analysed twice with today's page vision: at the working size (the fine pass) and
//! with a long side of `COARSE_PX` (504 by default: a 4032 px photo's 1/8 DCT scale). The
//! coarse pass's kept ink (with `--rejected`, also the boxes of the marks it rejected), dilated
//! by a margin of `d` coarse pixels, is the *region* a fine pass would look at. It prints, per
//! margin and per layout, the share of true glyphs with at least 99 % of their fine ink (the
//! fine pass's ink inside the glyph's true box) inside the region (a glyph the fine pass
//! binarises no ink of counts as kept: a coarse pass cannot lose it), the region's share of the
//! frame (the work left for a fine pass), and the truth boxes' own share with the same margin
//! (the floor under it). `--verbose` lists the glyphs lost at the widest margin.
use hpl_core::{GroundTruth, LayoutMode};
use rayon::prelude::*;
use std::path::PathBuf;

const DILATIONS: [usize; 6] = [2, 4, 8, 12, 16, 24];

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .expect("usage: coarse_roi DIR [COARSE_PX] [--rejected] [--verbose]"),
    );
    let coarse: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(504);
    let flags: Vec<String> = args.collect();
    let with_rejected = flags.iter().any(|a| a == "--rejected");
    let verbose = flags.iter().any(|a| a == "--verbose");
    let mut photos: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("read DIR")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "jpg"))
        .collect();
    photos.sort();
    let options = hpl_vision::LoadOptions {
        working_long_side: coarse,
        ..Default::default()
    };
    // Per photo: its layout, per margin (glyphs kept, glyphs, region share), and per margin the
    // truth boxes' share. Photos that cannot be read or analysed are left out (the count says).
    let rows: Vec<_> = photos
        .par_iter()
        .filter_map(|path| {
            let truth: GroundTruth =
                serde_json::from_str(&std::fs::read_to_string(path.with_extension("json")).ok()?)
                    .ok()?;
            let bytes = std::fs::read(path).ok()?;
            let photo = hpl_vision::load_photo(&bytes, &options).ok()?;
            let (w, h) = (photo.rgb.width() as usize, photo.rgb.height() as usize);
            let sx = w as f64 / truth.width as f64;
            let sy = h as f64 / truth.height as f64;
            let boxes: Vec<(usize, usize, usize, usize)> = truth
                .symbols
                .iter()
                .map(|s| {
                    let b = s.bbox;
                    (
                        (b.x0 as f64 * sx).floor() as usize,
                        (b.y0 as f64 * sy).floor() as usize,
                        ((b.x1 as f64 * sx).ceil() as usize).min(w),
                        ((b.y1 as f64 * sy).ceil() as usize).min(h),
                    )
                })
                .collect();
            // The fine pass's ink, as `hpl read` finds it at the working size, inside the
            // truth boxes: the pixels a coarse region must not lose.
            let fine = hpl_vision::load_photo(&bytes, &Default::default()).ok()?;
            let fine_ink = hpl_vision::analyse(&fine, None).ok()?.ink;
            let coarse_page = hpl_vision::analyse(&photo, None).ok()?;
            let coarse_ink = &coarse_page.ink;
            let (fw, fh) = (fine_ink.width() as usize, fine_ink.height() as usize);
            let (fx, fy) = (
                fw as f64 / truth.width as f64,
                fh as f64 / truth.height as f64,
            );
            let mut cells = Vec::new();
            let mut seed: Vec<bool> = coarse_ink.as_raw().iter().map(|&v| v > 0).collect();
            // Marks the coarse pass rejected (specks, distractors) may be glyphs seen finely.
            if with_rejected {
                for b in &coarse_page.rejected {
                    for y in (b.y0 as usize).min(h)..(b.y1 as usize).min(h) {
                        seed[y * w + (b.x0 as usize).min(w)..y * w + (b.x1 as usize).min(w)]
                            .fill(true);
                    }
                }
            }
            for &d in &DILATIONS {
                let roi = dilate(&seed, w, h, d);
                let mut kept = 0;
                for s in &truth.symbols {
                    let b = s.bbox;
                    let (x0, y0) = ((b.x0 as f64 * fx) as usize, (b.y0 as f64 * fy) as usize);
                    let (x1, y1) = (
                        ((b.x1 as f64 * fx).ceil() as usize).min(fw),
                        ((b.y1 as f64 * fy).ceil() as usize).min(fh),
                    );
                    let (mut ink, mut inside) = (0usize, 0usize);
                    for y in y0..y1 {
                        for x in x0..x1 {
                            if fine_ink.as_raw()[y * fw + x] > 0 {
                                ink += 1;
                                let cx = ((x as f64 + 0.5) * w as f64 / fw as f64) as usize;
                                let cy = ((y as f64 + 0.5) * h as f64 / fh as f64) as usize;
                                inside += roi[cy.min(h - 1) * w + cx.min(w - 1)] as usize;
                            }
                        }
                    }
                    if ink == 0 || inside * 100 >= ink * 99 {
                        kept += 1;
                    } else if verbose && d == DILATIONS[DILATIONS.len() - 1] {
                        eprintln!(
                            "{} {:?}: {inside} of {ink} ink pixels inside ({})",
                            path.display(),
                            s.class,
                            truth.tags.join(" ")
                        );
                    }
                }
                let share = roi.iter().filter(|&&r| r).count() as f64 / (w * h) as f64;
                cells.push((kept, truth.symbols.len(), share));
            }
            let mut inside = vec![false; w * h];
            for &(x0, y0, x1, y1) in &boxes {
                for y in y0..y1 {
                    inside[y * w + x0..y * w + x1].fill(true);
                }
            }
            let mut floor = Vec::new();
            for &d in &DILATIONS {
                let roi = dilate(&inside, w, h, d);
                floor.push(roi.iter().filter(|&&r| r).count() as f64 / (w * h) as f64);
            }
            Some((truth.mode, cells, floor))
        })
        .collect();
    println!("{} photos at {coarse} px (long side)", rows.len());
    for (label, mode) in [
        ("all", None),
        ("sheet", Some(LayoutMode::Sheet)),
        ("cards", Some(LayoutMode::Cards)),
    ] {
        let rows: Vec<_> = rows
            .iter()
            .filter(|(m, _, _)| mode.is_none_or(|want| *m == want))
            .collect();
        let n = rows.len().max(1) as f64;
        println!(
            "{label} ({} photos): margin d, glyphs with 99 % of their ink inside, region share of the frame (mean / worst), truth boxes with the same margin",
            rows.len()
        );
        for (i, &d) in DILATIONS.iter().enumerate() {
            let (mut cov, mut all, mut share, mut worst, mut floor) = (0, 0, 0.0, 0.0f64, 0.0);
            for (_, cells, floors) in &rows {
                let (c, a, s) = cells[i];
                cov += c;
                all += a;
                share += s;
                worst = worst.max(s);
                floor += floors[i];
            }
            println!(
                "  {d:2}  {cov:5}/{all:5} ({:5.1} %)  {:5.1} % / {:5.1} %  {:5.1} %",
                100.0 * cov as f64 / all.max(1) as f64,
                100.0 * share / n,
                100.0 * worst,
                100.0 * floor / n
            );
        }
    }
}

/// Square dilation of a mask by `d` pixels (separable: rows, then columns).
fn dilate(mask: &[bool], w: usize, h: usize, d: usize) -> Vec<bool> {
    let mut rows = vec![false; w * h];
    for y in 0..h {
        let src = &mask[y * w..(y + 1) * w];
        let dst = &mut rows[y * w..(y + 1) * w];
        for (x, &m) in src.iter().enumerate() {
            if m {
                dst[x.saturating_sub(d)..(x + d + 1).min(w)].fill(true);
            }
        }
    }
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            if rows[y * w + x] {
                for yy in y.saturating_sub(d)..(y + d + 1).min(h) {
                    out[yy * w + x] = true;
                }
            }
        }
    }
    out
}
