//! Removal of exercise-book rulings (long thin near-horizontal and near-vertical lines).
//!
//! Rulings are straight (perspective keeps lines straight), thin, and much longer than any
//! glyph: they cross the whole sheet. They are found with a restricted Hough transform on a 2×
//! downsampled ink map (an OR of 2×2 blocks), for line directions within ±15° of horizontal in
//! 0.5° steps; the vertical family is handled by transposing the buffer. A line is a ruling
//! when its accumulator cell (two adjacent ρ bins, to tolerate a line straddling them) collects
//! at least `frac` of the extent in that direction (25 % on sheets, 90 % on crops, 60 % on cards) and is a local maximum over ±2 angle
//! steps and ±3 ρ bins. A row of arrows cannot reach this: arrows are separated by gaps and
//! their strokes are not aligned to within 2 px over the sheet.
//!
//! On sheets the lines are *found* on a permissive binarisation (every pixel above the ink's
//! low threshold) and *cleared* from the ink map ([`remove_rulings_detected_on`]); a line's
//! coverage counts the columns where it meets ink, not the extent between its first and last
//! hit (see `covered_length`: on squared paper, crossings alone spanned the sheet at any angle).
//!
//! Removal is local and conservative: walking along each detected line at full resolution
//! outwards from its middle, tracking a drift of up to ±5 px (0.5° angle steps leave up to
//! 3 px of error at the ends of a long line; remnants there bridged whole rows of glyphs), an
//! ink run *across* the line (vertical run for a horizontal ruling) that meets the line's ±2 px
//! band is cleared only if it is short: below `max_thickness` (7 px) *and* at most 2 px
//! thicker than the line's own median cross-run, measured by a first walk along it (a stroke
//! lying along a ruling, like the arm of ↰ drawn on a line, is thicker than the ruling and
//! survives). The sheet threshold is 25 % of its extent (rulings are often binarised only
//! over part of the page, where the light is even). A stroke crossing
//! the ruling has a long cross-run and is left whole; a stroke crossing obliquely loses a
//! small gap, which the glyph grouping rejoins.

/// Removes rulings from `ink` in place. `span_x`/`span_y` are the sheet's extent in pixels;
/// a ruling must collect votes from at least `frac` of that extent.
pub fn remove_rulings(ink: &mut [u8], w: usize, h: usize, span_x: usize, span_y: usize, frac: f32) {
    remove_rulings_with(ink, w, h, (span_x, span_y), frac, 7, 1);
}

/// [`remove_rulings`] with the lines *found* on `detect`, a more permissive binarisation of the
/// same picture (faint rulings binarise in dashes at the ink threshold, but run on unbroken
/// just above the paper's grain), and *cleared* from `ink`.
pub fn remove_rulings_detected_on(
    ink: &mut [u8],
    detect: &[u8],
    w: usize,
    h: usize,
    span: (usize, usize),
    frac: f32,
) {
    remove_horizontal(ink, Some(detect), w, h, span.0, frac, 7, 1);
    let mut t = transpose(ink, w, h);
    let td = transpose(detect, w, h);
    remove_horizontal(&mut t, Some(&td), h, w, span.1, frac, 7, 1);
    let back = transpose(&t, h, w);
    ink.copy_from_slice(&back);
}

/// [`remove_rulings`] with an explicit ruling thickness limit (cross-runs up to
/// `max_thickness` px are cleared) and a family size: a direction's lines are removed only
/// when at least `min_lines` of them are found (a squared card has many; an arrow's long
/// straight shaft is one line).
pub fn remove_rulings_with(
    ink: &mut [u8],
    w: usize,
    h: usize,
    span: (usize, usize),
    frac: f32,
    max_thickness: usize,
    min_lines: usize,
) {
    remove_horizontal(ink, None, w, h, span.0, frac, max_thickness, min_lines);
    let mut t = transpose(ink, w, h);
    remove_horizontal(&mut t, None, h, w, span.1, frac, max_thickness, min_lines);
    let back = transpose(&t, h, w);
    ink.copy_from_slice(&back);
}

fn transpose(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    let mut out = vec![0u8; w * h];
    const T: usize = 32;
    for by in (0..h).step_by(T) {
        for bx in (0..w).step_by(T) {
            for y in by..(by + T).min(h) {
                for x in bx..(bx + T).min(w) {
                    out[x * h + y] = src[y * w + x];
                }
            }
        }
    }
    out
}

/// Largest gap bridged when measuring a line's covered length. Wider gaps would join dashed
/// grid lines, but also join a row of aligned arrow strokes into a false line that cuts them.
const MAX_GAP: usize = 20;

const ANGLE_STEPS: usize = 61; // −15° … +15° in 0.5° steps.

#[allow(clippy::too_many_arguments)]
fn remove_horizontal(
    ink: &mut [u8],
    detect: Option<&[u8]>,
    w: usize,
    h: usize,
    span: usize,
    frac: f32,
    max_thickness: usize,
    min_lines: usize,
) {
    let (hw, hh) = (w / 2, h / 2);
    if hw < 8 || hh < 8 {
        return;
    }
    // Lines are found (votes, covered length) on `detect` when given, else on `ink` as it is
    // being cleared.
    let found_on: &[u8] = detect.unwrap_or(ink);
    // Half-resolution points.
    let mut pts: Vec<(f32, f32)> = Vec::new();
    for y in 0..hh {
        for x in 0..hw {
            let i = 2 * y * w + 2 * x;
            if found_on[i] | found_on[i + 1] | found_on[i + w] | found_on[i + w + 1] != 0 {
                pts.push((x as f32, y as f32));
            }
        }
    }
    if pts.is_empty() {
        return;
    }
    let min_votes = (frac * span as f32 / 2.0).max(20.0) as u32;
    if pts.len() < min_votes as usize {
        return;
    }
    let angles: Vec<(f32, f32)> = (0..ANGLE_STEPS)
        .map(|k| {
            let a = ((k as f32) * 0.5 - 15.0).to_radians();
            (a.sin(), a.cos())
        })
        .collect();
    // rho = y cos a − x sin a, shifted so it is non-negative.
    let off = (hw as f32 * 0.27).ceil() + 2.0;
    let nrho = (hh as f32 + 2.0 * off) as usize + 2;
    let mut acc = vec![0u32; ANGLE_STEPS * nrho];
    for &(x, y) in &pts {
        for (k, &(s, c)) in angles.iter().enumerate() {
            let r = (y * c - x * s + off) as usize;
            acc[k * nrho + r] += 1;
        }
    }
    let pair = |k: usize, r: usize| acc[k * nrho + r] + acc[k * nrho + r + 1];
    let mut lines: Vec<(usize, usize)> = Vec::new();
    for k in 0..ANGLE_STEPS {
        for r in 0..nrho - 1 {
            let v = pair(k, r);
            if v < min_votes {
                continue;
            }
            let mut is_max = true;
            'n: for kk in k.saturating_sub(2)..=(k + 2).min(ANGLE_STEPS - 1) {
                for rr in r.saturating_sub(3)..=(r + 3).min(nrho - 2) {
                    if (kk, rr) == (k, r) {
                        continue;
                    }
                    let u = pair(kk, rr);
                    // Ties broken by position so one of equal neighbours wins.
                    if u > v || (u == v && (kk, rr) < (k, r)) {
                        is_max = false;
                        break 'n;
                    }
                }
            }
            if is_max {
                lines.push((k, r));
            }
        }
    }
    if min_lines > 1 {
        // Family check first, on the untouched ink: distinct passing lines, by their height at
        // the middle column (maxima of one stroke at neighbouring angles or offsets are one
        // line; rulings of a family lie ≥ 4 half-res px apart).
        let mut ys: Vec<f32> = Vec::new();
        for &(k, r) in &lines {
            let rho0 = 2.0 * (r as f32 + 1.0 - off) + 0.5;
            let mut best = (0usize, 0f32);
            for &(s, c) in &angles[k.saturating_sub(1)..=(k + 1).min(ANGLE_STEPS - 1)] {
                for d in [-1.5f32, -0.75, 0.0, 0.75, 1.5] {
                    let len = covered_length(detect.unwrap_or(ink), w, h, s, c, rho0 + d);
                    if len > best.0 {
                        best = (len, (rho0 + d + (w as f32 / 2.0) * s) / c);
                    }
                }
            }
            if best.0 as f32 >= frac * span as f32 {
                ys.push(best.1);
            }
        }
        ys.sort_by(|a, b| a.total_cmp(b));
        let mut n = 0usize;
        let mut last = f32::NEG_INFINITY;
        for y in ys {
            if y - last >= 8.0 {
                n += 1;
                last = y;
            }
        }
        if n < min_lines {
            return;
        }
    }
    for (k, r) in lines {
        // Half-res line: y·c − x·s = r + 1 − off (centre of the two bins) ⇒ full res ×2.
        let rho0 = 2.0 * (r as f32 + 1.0 - off) + 0.5;
        // Refine angle (±1 step) and offset (±1.5 px) by the longest covered stretch: votes
        // count pixels, so a short thick stroke can collect many; the line's *length* covered
        // by ink must reach the threshold too.
        let mut best_fit = (0usize, 0f32, 1f32, rho0);
        for &(s, c) in &angles[k.saturating_sub(1)..=(k + 1).min(ANGLE_STEPS - 1)] {
            for d in [-1.5f32, -0.75, 0.0, 0.75, 1.5] {
                let len = covered_length(detect.unwrap_or(ink), w, h, s, c, rho0 + d);
                if len > best_fit.0 {
                    best_fit = (len, s, c, rho0 + d);
                }
            }
        }
        let (len, s, c, rho_full) = best_fit;
        if (len as f32) < frac * span as f32 {
            if std::env::var("HPL_DBG").is_ok() {
                eprintln!("DBG reject line k {k} rho {rho_full:.0} len {len}");
            }
            continue;
        }
        if std::env::var("HPL_DBG").is_ok() {
            eprintln!("DBG keep line k {k} rho {rho_full:.0} len {len} span {span}");
        }
        // Walk along the line in both directions from its best-covered point, tracking a
        // small drift (angle quantisation, paper curl, lens distortion): the centre of the thin
        // ink near the prediction pulls the track, by at most ±5 px in all.
        let x_mid = best_anchor(ink, w, h, s, c, rho_full);
        // Two walks: the first measures the line's own thickness (median cross-run), the
        // second clears only runs at most 2 px thicker — a glyph stroke lying along a ruling
        // (the arm of ↰ on a line) is thicker than the ruling and survives.
        let mut runs: Vec<usize> = Vec::new();
        let mut limit = max_thickness;
        for pass in 0..2 {
            if pass == 1 {
                if runs.is_empty() {
                    break;
                }
                runs.sort_unstable();
                limit = (runs[runs.len() / 2] + 3).min(max_thickness);
            }
            for dir in [1i64, -1] {
                let mut drift = 0f32;
                let mut x = if dir == 1 {
                    x_mid as i64
                } else {
                    x_mid as i64 - 1
                };
                while x >= 0 && (x as usize) < w {
                    let xu = x as usize;
                    let yf = (rho_full + xu as f32 * s) / c + drift;
                    x += dir;
                    if yf < -4.0 || yf > h as f32 + 4.0 {
                        continue;
                    }
                    let yc = yf.round() as i64;
                    let mut sum = 0f32;
                    let mut n = 0f32;
                    let mut y = (yc - 3).max(0);
                    while y <= (yc + 3).min(h as i64 - 1) {
                        let yu = y as usize;
                        if ink[yu * w + xu] == 0 {
                            y += 1;
                            continue;
                        }
                        let (top, bot) = run_extent(ink, w, h, xu, yu, max_thickness);
                        if bot - top < max_thickness {
                            let centre = (top + bot) as f32 / 2.0;
                            sum += centre;
                            n += 1.0;
                            if (centre - yf).abs() <= 2.5 {
                                if pass == 0 {
                                    runs.push(bot - top);
                                } else if bot - top < limit {
                                    for yy in top..=bot {
                                        ink[yy * w + xu] = 0;
                                    }
                                }
                            }
                        }
                        y = bot as i64 + 1;
                    }
                    if n > 0.0 {
                        let pull = sum / n - yf;
                        drift = (drift + 0.3 * pull).clamp(-5.0, 5.0);
                    }
                }
            }
        }
    }
}

/// Vertical run of ink through `(x, y)`, explored up to `limit + 1` pixels each way.
fn run_extent(ink: &[u8], w: usize, h: usize, x: usize, y: usize, limit: usize) -> (usize, usize) {
    let mut top = y;
    while top > 0 && ink[(top - 1) * w + x] != 0 && y - top <= limit {
        top -= 1;
    }
    let mut bot = y;
    while bot + 1 < h && ink[(bot + 1) * w + x] != 0 && bot - top <= limit {
        bot += 1;
    }
    (top, bot)
}

/// An x where the line is covered by ink (the start of tracking): the middle of the covered
/// columns.
fn best_anchor(ink: &[u8], w: usize, h: usize, s: f32, c: f32, rho: f32) -> usize {
    let hits: Vec<usize> = (0..w)
        .filter(|&x| {
            let yc = ((rho + x as f32 * s) / c).round() as i64;
            ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1)).any(|y| ink[y as usize * w + x] != 0)
        })
        .collect();
    hits.get(hits.len() / 2).copied().unwrap_or(w / 2)
}

/// Ink along the line `y·c − x·s = rho`: the number of columns where ink lies within ±1 px
/// of it, in the best stretch whose gaps are at most [`MAX_GAP`] px (faint rulings binarise
/// with holes; a column of aligned arrow shafts has gaps of a row spacing). Columns are
/// counted, not the stretch's extent: on squared paper a line at *any* angle meets a crossing
/// grid line every few millimetres, so its extent spans the sheet while only a tenth of its
/// columns hold ink, and such phantom lines cut through the arrows.
fn covered_length(ink: &[u8], w: usize, h: usize, s: f32, c: f32, rho: f32) -> usize {
    let (mut best, mut hits, mut last) = (0usize, 0usize, None::<usize>);
    for x in 0..w {
        let yc = ((rho + x as f32 * s) / c).round() as i64;
        let hit =
            ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1)).any(|y| ink[y as usize * w + x] != 0);
        if hit {
            hits = match last {
                Some(l) if x - l <= MAX_GAP => hits + 1,
                _ => 1,
            };
            best = best.max(hits);
            last = Some(x);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_of_perpendicular_lines_do_not_cover_a_line() {
        // Squared paper: vertical lines 2 px wide every 18 px. A horizontal line through them
        // meets ink in 2 of every 18 columns; its covered length is that count, not the
        // 400 px its crossings span.
        let (w, h) = (400, 100);
        let mut ink = vec![0u8; w * h];
        for x in (0..w).filter(|x| x % 18 < 2) {
            for y in 0..h {
                ink[y * w + x] = 1;
            }
        }
        let len = covered_length(&ink, w, h, 0.0, 1.0, 50.0);
        assert_eq!(len, (0..w).filter(|x| x % 18 < 2).count());
        // A real ruling with holes (2 px missing every 10) counts its inked columns.
        for x in (0..w).filter(|x| x % 10 >= 2) {
            ink[20 * w + x] = 1;
        }
        assert_eq!(
            covered_length(&ink, w, h, 0.0, 1.0, 20.0),
            (0..w).filter(|x| x % 10 >= 2 || x % 18 < 2).count()
        );
    }

    #[test]
    fn removes_long_line_keeps_crossing_stroke() {
        let (w, h) = (400, 300);
        let mut ink = vec![0u8; w * h];
        // Slightly sloped ruling, 2 px thick.
        for x in 0..w {
            let y = 100 + x / 40;
            ink[y * w + x] = 1;
            ink[(y + 1) * w + x] = 1;
        }
        // Vertical stroke crossing it, 4 px wide, 80 px long.
        for y in 60..140 {
            for x in 200..204 {
                ink[y * w + x] = 1;
            }
        }
        remove_rulings(&mut ink, w, h, w, h, 0.4);
        let line_left: u32 = (0..150).map(|x| ink[(100 + x / 40) * w + x] as u32).sum();
        assert_eq!(line_left, 0);
        let stroke: u32 = (60..140).map(|y| ink[y * w + 201] as u32).sum();
        assert_eq!(stroke, 80, "the crossing stroke must stay whole");
    }
}
