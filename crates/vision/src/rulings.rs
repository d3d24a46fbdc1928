//! Exercise-book rulings (long thin near-horizontal and near-vertical lines): found, then
//! divided out of the ink strength (sheets) or cleared from the binary ink (cards, crops).
//!
//! **Finding.** Rulings are straight (perspective keeps lines straight), thin, and much longer
//! than any glyph: they cross the whole sheet. They are found with a restricted Hough transform
//! on a 2× downsampled ink map (an OR of 2×2 blocks), for line directions within ±15° of
//! horizontal in 0.5° steps; the vertical family is handled by transposing the buffer. A line
//! is a ruling when its accumulator cell (two adjacent ρ bins, to tolerate a line straddling
//! them) collects at least `frac` of the extent in that direction (25 % on sheets, 90 % on
//! crops, 60 % on cards), is a local maximum over ±2 angle steps and ±3 ρ bins, and belongs to
//! the page's one family of parallel lines ([`keep_one_family`]: on squared paper the
//! accumulator peaks at every angle). A row of arrows cannot reach this: arrows are separated
//! by gaps and their strokes are not aligned to within 2 px over the sheet. A line's coverage
//! counts the columns where it meets ink, not the extent between its first and last hit (see
//! `covered_length`: on squared paper, crossings alone spanned the sheet at any angle).
//!
//! **Sheets: dividing out** ([`flatten_rulings`]). The lines are found on a permissive
//! binarisation (every pixel above the ink's low threshold), and each line's own strength is
//! measured along it and divided out of the strength map before the sheet is binarised, as if
//! the line were part of the paper: a stroke drawn along or across a ruling keeps its own
//! contrast, and the ruling alone becomes paper. On squared paper, where pencil and ballpoint
//! are the colour and width of the grid, binary removal cut them wherever they lay along a
//! line. Measured on 2 × 200 synthetic photos against binary removal alone, when this was
//! added (2026-12-16): sheet symbols missed 138 → 48 of 958 (seed 7) and 170 → 69 of 890 (seed 6);
//! sheets read exactly 44 → 47 of 104 and 39 → 55 of 103.
//!
//! **Binary removal** (cards, crops, and what flattening left on sheets). Walking along each
//! detected line at full resolution outwards from its middle, tracking a drift of up to ±5 px
//! (0.5° angle steps leave up to 3 px of error at the ends of a long line; remnants there
//! bridged whole rows of glyphs), an ink run *across* the line (vertical run for a horizontal
//! ruling) that meets the line's ±2 px band is cleared only if it is short: below
//! `max_thickness` (7 px) *and* at most 2 px thicker than the line's own median cross-run,
//! measured by a first walk along it (a stroke lying along a ruling, like the arm of ↰ drawn
//! on a line, is thicker than the ruling and survives). A stroke crossing the ruling has a
//! long cross-run and is left whole; a stroke crossing obliquely loses a small gap, which the
//! glyph grouping rejoins. A stroke as thin as the ruling and lying along it is lost, which is
//! why sheets divide the rulings out first.

use rayon::prelude::*;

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
    // The lines depend only on `detect`, which clearing leaves alone: both families are found
    // first, side by side, then cleared in the same order as one by one. The longer side (with
    // its transpose) goes first: it starts at once on this thread, while the other waits to be
    // taken by an idle thread (measured on the benchmark's first look: 3.5 ms against 3.9 the
    // other way round).
    let (cols, rows) = rayon::join(
        || lines_found_on(&transpose(detect, w, h), h, w, span.1, frac),
        || lines_found_on(detect, w, h, span.0, frac),
    );
    clear_rulings(ink, w, h, &Rulings { rows, cols });
}

/// The rulings of a page, found and refined: each as `(sin, cos, rho)` at full resolution.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rulings {
    /// The near-horizontal family.
    pub rows: Vec<Line>,
    /// The near-vertical family, in the coordinates of the transposed picture.
    pub cols: Vec<Line>,
}

/// Clears the `rulings` from the binary `ink` by cross-run length, as
/// [`remove_rulings_detected_on`] does with the lines it finds.
pub fn clear_rulings(ink: &mut [u8], w: usize, h: usize, rulings: &Rulings) {
    for &line in &rulings.rows {
        clear_line(ink, w, h, line, 7);
    }
    if rulings.cols.is_empty() {
        return;
    }
    let mut t = transpose(ink, w, h);
    for &line in &rulings.cols {
        clear_line(&mut t, h, w, line, 7);
    }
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
    remove_horizontal(ink, w, h, span.0, frac, max_thickness, min_lines);
    let mut t = transpose(ink, w, h);
    remove_horizontal(&mut t, h, w, span.1, frac, max_thickness, min_lines);
    let back = transpose(&t, h, w);
    ink.copy_from_slice(&back);
}

/// `src` (`w` wide, `h` high) transposed: `h` wide, `w` high.
///
/// By 8×8 tiles: eight rows of eight bytes are read as `u64`s, transposed in registers
/// ([`transpose8`]) and written as eight `u64`s, instead of 64 single-byte loads and stores with
/// an index computation each (this ran seven times per sheet and was 5 % of `hpl read`). The
/// edges that do not fill a tile are copied one byte at a time. Strips of eight output rows
/// (eight source columns) are independent and shared out between threads: a transpose is
/// often the longer side of a `rayon::join` whose other side waits.
fn transpose(src: &[u8], w: usize, h: usize) -> Vec<u8> {
    let mut out = vec![0u8; w * h];
    if w == 0 || h == 0 {
        return out;
    }
    let h8 = h / 8 * 8;
    out.par_chunks_mut(8 * h)
        .enumerate()
        .for_each(|(strip, dst)| {
            let bx = strip * 8;
            let cols = dst.len() / h;
            if cols == 8 {
                for by in (0..h8).step_by(8) {
                    let mut rows = [0u64; 8];
                    for (i, r) in rows.iter_mut().enumerate() {
                        let at = (by + i) * w + bx;
                        *r = u64::from_le_bytes(src[at..at + 8].try_into().expect("8 bytes"));
                    }
                    transpose8(&mut rows);
                    for (i, r) in rows.iter().enumerate() {
                        let at = i * h + by;
                        dst[at..at + 8].copy_from_slice(&r.to_le_bytes());
                    }
                }
            }
            // What the tiles did not cover: the last rows, or a strip narrower than a tile.
            let y0 = if cols == 8 { h8 } else { 0 };
            for i in 0..cols {
                for y in y0..h {
                    dst[i * h + y] = src[y * w + bx + i];
                }
            }
        });
    out
}

/// Transposes an 8×8 byte matrix held as eight little-endian rows: swaps the off-diagonal 4×4
/// blocks, then the 2×2 blocks within each, then the single bytes within each 2×2 block.
fn transpose8(r: &mut [u64; 8]) {
    for (half, mask) in [
        (4usize, 0x0000_0000_FFFF_FFFFu64),
        (2, 0x0000_FFFF_0000_FFFF),
        (1, 0x00FF_00FF_00FF_00FF),
    ] {
        let shift = 8 * half as u32;
        for i in 0..8 {
            if i & half == 0 {
                let (a, b) = (r[i], r[i + half]);
                let t = ((a >> shift) ^ b) & mask;
                r[i] = a ^ (t << shift);
                r[i + half] = b ^ t;
            }
        }
    }
}

/// Largest gap bridged when measuring a line's covered length. Wider gaps would join dashed
/// grid lines, but also join a row of aligned arrow strokes into a false line that cuts them.
const MAX_GAP: usize = 20;

const ANGLE_STEPS: usize = 61; // −15° … +15° in 0.5° steps.

/// The Hough stage: peaks of the line accumulator of `found_on` (half resolution) with at
/// least `frac` of `span` in votes, local maxima over ±2 angle steps and ±3 offset bins, of
/// one family ([`keep_one_family`]).
struct Candidates {
    /// Each line as `(angle step, offset bin)`.
    lines: Vec<(usize, usize)>,
    /// `(sin, cos)` per angle step.
    angles: Vec<(f32, f32)>,
    /// The shift that makes offsets non-negative.
    off: f32,
}

/// Finds the [`Candidates`] on `found_on`.
fn candidate_lines(
    found_on: &[u8],
    w: usize,
    h: usize,
    span: usize,
    frac: f32,
) -> Option<Candidates> {
    let (hw, hh) = (w / 2, h / 2);
    if hw < 8 || hh < 8 {
        return None;
    }
    let pts = half_resolution_points(found_on, w, hw, hh);
    if pts.is_empty() {
        return None;
    }
    let min_votes = (frac * span as f32 / 2.0).max(20.0) as u32;
    if pts.len() < min_votes as usize {
        return None;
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
    // Each point's cells at every angle are worked out together, in a loop over the angles
    // that vectorises, and then counted: one at a time, each angle's float offset, its
    // conversion and the cell's index took most of the search's time. The offsets are the same
    // floats in the same order, and are never negative (`off` is above `hw · sin 15°`).
    let (sines, cosines): (Vec<f32>, Vec<f32>) = angles.iter().copied().unzip();
    let (sines, cosines) = (&sines[..ANGLE_STEPS], &cosines[..ANGLE_STEPS]);
    let rows: [usize; ANGLE_STEPS] = std::array::from_fn(|k| k * nrho);
    let mut cells = [0usize; ANGLE_STEPS];
    for &(x, y) in &pts {
        for k in 0..ANGLE_STEPS {
            let r = truncate_small(y * cosines[k] - x * sines[k] + off);
            cells[k] = rows[k] + r as usize;
        }
        for &cell in &cells {
            acc[cell] += 1;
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
    let votes: Vec<u32> = lines.iter().map(|&(k, r)| pair(k, r)).collect();
    keep_one_family(&mut lines, &votes);
    Some(Candidates { lines, angles, off })
}

/// `v as usize` for `0 ≤ v < 2²³`, in operations that vectorise (`as` saturates, one value
/// at a time): `v + 2²³` is `v` rounded to the nearest integer, shifted into the exponent's
/// range where the float's low bits are that integer; it is then moved down by one where the
/// rounding went up. Values outside the range give 0, which the Hough offsets never are (a
/// test compares it with `as`).
#[inline(always)]
fn truncate_small(v: f32) -> u32 {
    const SHIFT: f32 = 8_388_608.0; // 2²³
    let shifted = v + SHIFT;
    let nearest = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let rounded_up = u32::from(shifted - SHIFT > v);
    let inside = u32::from((0.0..SHIFT).contains(&v));
    nearest.wrapping_sub(rounded_up) * inside
}

/// The points of the `hw × hh` half-resolution grid of `found_on` (a binary map `w` wide) with
/// ink in their 2×2 pixels, row by row. Sixteen of them (32 bytes of both rows), then four
/// (eight bytes), are looked at together first: most of a sheet holds no ink.
fn half_resolution_points(found_on: &[u8], w: usize, hw: usize, hh: usize) -> Vec<(f32, f32)> {
    let mut pts: Vec<(f32, f32)> = Vec::new();
    for y in 0..hh {
        let (top, bottom) = (
            &found_on[2 * y * w..][..w],
            &found_on[(2 * y + 1) * w..][..w],
        );
        let inked = |x: usize| top[2 * x] | top[2 * x + 1] | bottom[2 * x] | bottom[2 * x + 1] != 0;
        let word = |row: &[u8], x: usize| {
            u64::from_le_bytes(row[2 * x..2 * x + 8].try_into().expect("eight bytes"))
        };
        let mut x = 0;
        while x + 16 <= hw {
            let (t, b) = (&top[2 * x..2 * x + 32], &bottom[2 * x..2 * x + 32]);
            if t.iter().zip(b).fold(0u8, |any, (&t, &b)| any | t | b) != 0 {
                for x in (x..x + 16).step_by(4) {
                    if word(top, x) | word(bottom, x) != 0 {
                        for x in x..x + 4 {
                            if inked(x) {
                                pts.push((x as f32, y as f32));
                            }
                        }
                    }
                }
            }
            x += 16;
        }
        while x + 4 <= hw {
            if word(top, x) | word(bottom, x) != 0 {
                for x in x..x + 4 {
                    if inked(x) {
                        pts.push((x as f32, y as f32));
                    }
                }
            }
            x += 4;
        }
        for x in x..hw {
            if inked(x) {
                pts.push((x as f32, y as f32));
            }
        }
    }
    pts
}

fn remove_horizontal(
    ink: &mut [u8],
    w: usize,
    h: usize,
    span: usize,
    frac: f32,
    max_thickness: usize,
    min_lines: usize,
) {
    // Lines are found (votes, covered length) on `ink` as it is being cleared.
    let Some(Candidates { lines, angles, off }) = candidate_lines(ink, w, h, span, frac) else {
        return;
    };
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
                    let len = covered_length(ink, w, h, s, c, rho0 + d);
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
        let (len, s, c, rho_full) = refine_line(ink, w, h, &angles, k, r, off);
        if (len as f32) < frac * span as f32 {
            continue;
        }
        clear_line(ink, w, h, (s, c, rho_full), max_thickness);
    }
}

/// The lines of the horizontal family found on `found_on`, refined, that cover at least `frac`
/// of `span`: each as `(sin, cos, rho)` at full resolution.
fn lines_found_on(found_on: &[u8], w: usize, h: usize, span: usize, frac: f32) -> Vec<Line> {
    let Some(Candidates { lines, angles, off }) = candidate_lines(found_on, w, h, span, frac)
    else {
        return Vec::new();
    };
    lines
        .into_iter()
        .filter_map(|(k, r)| {
            let (len, s, c, rho) = refine_line(found_on, w, h, &angles, k, r, off);
            ((len as f32) >= frac * span as f32).then_some((s, c, rho))
        })
        .collect()
}

/// A line as `(sin, cos, rho)`: its centre is at `y = (rho + x · sin) / cos`.
pub type Line = (f32, f32, f32);

/// The columns of a walk along a line from `x_mid` to the picture's edge: `x_mid`, `x_mid + 1`,
/// … for `dir = 1`; `x_mid − 1`, `x_mid − 2`, … for `dir = −1` (nothing when `x_mid` is off the
/// picture).
fn outwards(x_mid: usize, w: usize, dir: i64) -> impl Iterator<Item = usize> {
    let (right, left) = if x_mid <= w {
        (x_mid..w, 0..x_mid)
    } else {
        (0..0, 0..0)
    };
    let rightwards = if dir == 1 { right } else { 0..0 };
    let leftwards = if dir == 1 { 0..0 } else { left };
    rightwards.chain(leftwards.rev())
}

/// Clears one ruling from `ink`: the thin ink runs across it along its track.
fn clear_line(ink: &mut [u8], w: usize, h: usize, line: Line, max_thickness: usize) {
    let (s, c, rho_full) = line;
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
            for xu in outwards(x_mid, w, dir) {
                let yf = (rho_full + xu as f32 * s) / c + drift;
                if yf < -4.0 || yf > h as f32 + 4.0 {
                    continue;
                }
                let yc = round_to_i64(yf);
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

/// Least votes, as a share of the strongest line's, of the lines the family's angle is fitted on.
const FAMILY_FIT_SHARE: f32 = 0.6;

/// Largest distance, in angle steps (0.5°), between a line and the family's fitted angle.
const FAMILY_TOLERANCE: f32 = 3.0;

/// Keeps only the lines of the one family of rulings: all of a sheet's lines in one direction
/// are images of parallel lines, so their angle is a smooth (in a perspective view, linear)
/// function of their offset. On squared paper the Hough accumulator also peaks at *every*
/// angle: a line slanted by 15° meets a horizontal grid line every few millimetres over ~20
/// columns and a vertical one every 18 px, so it finds ink in ~45 % of its columns, enough to
/// pass the coverage test, and clearing 1100 such phantom lines cut every stroke on the page
/// that was as thin as the grid. The angle is fitted (angle = a + b·offset, by least squares
/// on the inliers of a Theil–Sen fit) on the strong lines, those with at least [`FAMILY_FIT_SHARE`]
/// of the strongest line's votes — a real ruling is covered along its whole length, a phantom
/// along under half — and a line more than [`FAMILY_TOLERANCE`] steps off the fit is dropped.
/// Fewer than 4 strong lines make no family, and all lines are kept.
fn keep_one_family(lines: &mut Vec<(usize, usize)>, votes: &[u32]) {
    let Some(&vmax) = votes.iter().max() else {
        return;
    };
    let mut fit_on: Vec<(f32, f32)> = lines
        .iter()
        .zip(votes)
        .filter(|&(_, &v)| v as f32 >= FAMILY_FIT_SHARE * vmax as f32)
        .map(|(&(k, r), _)| (r as f32, k as f32))
        .collect();
    if fit_on.len() < 4 {
        return;
    }
    // Theil–Sen (median of the pairwise slopes, then the median intercept): robust to the
    // phantoms that pass the vote share; then least squares on its inliers.
    let (a, b) = theil_sen(&fit_on);
    fit_on.retain(|&(r, k)| (k - (a + b * r)).abs() <= FAMILY_TOLERANCE);
    let (a, b) = if fit_on.len() >= 4 {
        least_squares(&fit_on)
    } else {
        (a, b)
    };
    lines.retain(|&(k, r)| (k as f32 - (a + b * r as f32)).abs() <= FAMILY_TOLERANCE);
}

/// The Theil–Sen line `y = a + b·x` through `pts`: the median slope over all pairs with
/// distinct x, then the median of `y − b·x`.
fn theil_sen(pts: &[(f32, f32)]) -> (f32, f32) {
    let mut slopes: Vec<f32> = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        for q in &pts[i + 1..] {
            if (q.0 - p.0).abs() > 1e-6 {
                slopes.push((q.1 - p.1) / (q.0 - p.0));
            }
        }
    }
    let median = |v: &mut Vec<f32>| -> f32 {
        if v.is_empty() {
            return 0.0;
        }
        let mid = v.len() / 2;
        *v.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1
    };
    let b = median(&mut slopes);
    let mut intercepts: Vec<f32> = pts.iter().map(|p| p.1 - b * p.0).collect();
    (median(&mut intercepts), b)
}

/// The least-squares line `y = a + b·x` through `pts` (a flat line through their mean when
/// all share one x).
fn least_squares(pts: &[(f32, f32)]) -> (f32, f32) {
    let n = pts.len() as f32;
    let mx = pts.iter().map(|p| p.0).sum::<f32>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f32>() / n;
    let sxx: f32 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f32 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = if sxx > 1e-6 { sxy / sxx } else { 0.0 };
    (my - b * mx, b)
}

/// A Hough peak `(k, r)` refined at full resolution: the angle (±1 step) and offset (±1.5 px)
/// with the longest covered stretch ([`covered_length`]) on `found_on`, as
/// `(covered length, sin, cos, rho)` of the line `y·cos − x·sin = rho`. Votes count pixels,
/// so a short thick stroke can collect many; the line's *length* covered by ink must reach the
/// threshold too.
fn refine_line(
    found_on: &[u8],
    w: usize,
    h: usize,
    angles: &[(f32, f32)],
    k: usize,
    r: usize,
    off: f32,
) -> (usize, f32, f32, f32) {
    // Half-res line: y·c − x·s = r + 1 − off (centre of the two bins) ⇒ full res ×2.
    let rho0 = 2.0 * (r as f32 + 1.0 - off) + 0.5;
    let mut best_fit = (0usize, 0f32, 1f32, rho0);
    for &(s, c) in &angles[k.saturating_sub(1)..=(k + 1).min(ANGLE_STEPS - 1)] {
        for d in [-1.5f32, -0.75, 0.0, 0.75, 1.5] {
            let len = covered_length(found_on, w, h, s, c, rho0 + d);
            if len > best_fit.0 {
                best_fit = (len, s, c, rho0 + d);
            }
        }
    }
    best_fit
}

/// Half-width, in pixels, of the band around a ruling's track that [`flatten_rulings`] corrects.
const FLATTEN_BAND: i64 = 3;

/// Length, in pixels, of the stretches along a ruling over which its darkness is measured;
/// each stretch uses the median of the [`FLATTEN_WINDOW`] stretches around it.
const FLATTEN_CHUNK: usize = 32;

/// Number of stretches (odd) in the window whose median is a ruling's local darkness: 224 px,
/// so a stroke lying along the ruling for less than 112 px does not count as ruling.
const FLATTEN_WINDOW: usize = 7;

/// Divides the rulings out of an ink-strength map, as if they were part of the paper: for each
/// ruling found on `detect` (the same Hough search and coverage test as
/// [`remove_rulings_detected_on`]), the ruling's own strength `e` is measured along its track,
/// at each offset within ±[`FLATTEN_BAND`] px, as the median over 224 px stretches, and every
/// pixel of the band becomes `1 − (1 − s)/(1 − e)` (strengths as fractions): ink *transmits*
/// light, so a pencil stroke over a grid line darkens it by the stroke's own factor, and
/// dividing the line's factor out leaves the stroke's strength, while the line alone becomes
/// paper. Binary removal had to guess from run lengths which ink pixels were ruling, and on
/// squared paper it cut every stroke as thin as the grid where it lay along a line; here a
/// stroke keeps its contrast wherever it is, crossing or along.
pub fn flatten_rulings(
    strength: &mut [u8],
    detect: &[u8],
    w: usize,
    h: usize,
    span: (usize, usize),
    frac: f32,
) -> Flattened {
    // The lines of both families first (on the picture and on its transpose, one per thread;
    // the longer side, with its transpose, goes first: see `remove_rulings_detected_on`). On
    // plain paper there are none, and nothing else is worked out.
    let ((col_lines, td), row_lines) = rayon::join(
        || {
            let td = transpose(detect, w, h);
            (lines_found_on(&td, h, w, span.1, frac), td)
        },
        || lines_found_on(detect, w, h, span.0, frac),
    );
    let rulings = Rulings {
        rows: row_lines,
        cols: col_lines,
    };
    if rulings.rows.is_empty() && rulings.cols.is_empty() {
        return Flattened {
            rulings,
            changed: false,
        };
    }
    // The rulings' own strength per pixel. The two families are measured independently and,
    // where they cross, the higher level is divided out: a grid is printed in one pass, so a
    // crossing is no darker than a line, and dividing both lines out there in turn erased the
    // strokes' pixels on every crossing. A family without lines has no level.
    let frozen: &[u8] = strength;
    let (cols, rows) = rayon::join(
        || {
            (!rulings.cols.is_empty()).then(|| {
                let t = transpose(frozen, w, h);
                let mut tl = vec![0u8; w * h];
                raise_levels(&t, &td, &mut tl, h, w, &rulings.cols);
                transpose(&tl, h, w)
            })
        },
        || {
            (!rulings.rows.is_empty()).then(|| {
                let mut level = vec![0u8; w * h];
                raise_levels(frozen, detect, &mut level, w, h, &rulings.rows);
                level
            })
        },
    );
    let mut changed = false;
    let mut divide = |s: &mut u8, e: u8| {
        if e > 0 {
            let keep = 255 - *s as u32; // light let through, of 255
            let through = (keep * 255 / (255 - (e as u32).min(254))).min(255);
            let flat = (255 - through) as u8;
            changed |= flat != *s;
            *s = flat;
        }
    };
    match (&rows, &cols) {
        (Some(rows), Some(cols)) => {
            for ((s, &a), &b) in strength.iter_mut().zip(rows).zip(cols) {
                divide(s, a.max(b));
            }
        }
        (Some(level), None) | (None, Some(level)) => {
            for (s, &e) in strength.iter_mut().zip(level) {
                divide(s, e);
            }
        }
        (None, None) => {}
    }
    Flattened { rulings, changed }
}

/// What [`flatten_rulings`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Flattened {
    /// The lines it found on `detect` and divided out: the lines that
    /// [`remove_rulings_detected_on`] finds on the same map.
    pub rulings: Rulings,
    /// Whether any strength changed. When none did, a map made from the strength the same way
    /// as `detect` is `detect` again, and holds exactly these lines.
    pub changed: bool,
}

/// Raises `level` to the strength (measured on `strength`) of each of the horizontal-family
/// `lines` found on `detect`, over the band around its track.
fn raise_levels(
    strength: &[u8],
    detect: &[u8],
    level: &mut [u8],
    w: usize,
    h: usize,
    lines: &[Line],
) {
    for &(s, c, rho) in lines {
        let track = track_line(detect, w, h, s, c, rho);
        level_along(strength, level, w, h, &track);
    }
}

/// The height of a line's centre at each column (`None` off the picture), walking outwards from
/// its best-covered point and following the thin ink near the prediction by up to ±5 px, as
/// the binary removal does.
fn track_line(ink: &[u8], w: usize, h: usize, s: f32, c: f32, rho: f32) -> Vec<Option<f32>> {
    // The centre of the thin run nearest to height `yf` in column `x`, within 2 px of it (a
    // mean over all runs within ±3 px let a stroke running beside the line pull the track
    // off it).
    let centre_near = |x: usize, yf: f32| -> Option<f32> {
        let yc = round_to_i64(yf);
        let mut best: Option<f32> = None;
        let mut y = (yc - 3).max(0);
        while y <= (yc + 3).min(h as i64 - 1) {
            let yu = y as usize;
            if ink[yu * w + x] == 0 {
                y += 1;
                continue;
            }
            let (top, bot) = run_extent(ink, w, h, x, yu, 7);
            let centre = (top + bot) as f32 / 2.0;
            if bot - top < 7
                && (centre - yf).abs() <= 2.0
                && best.is_none_or(|b| (centre - yf).abs() < (b - yf).abs())
            {
                best = Some(centre);
            }
            y = bot as i64 + 1;
        }
        best
    };
    let predict = |x: usize| (rho + x as f32 * s) / c;
    let mut track = vec![None; w];
    let x_mid = best_anchor(ink, w, h, s, c, rho);
    // The drift at the start is settled first, over the 32 columns after it, so both walks
    // start on the line (each walk's first columns were otherwise off by up to the offset
    // step, and their pixels fell in the paper's bins of the profile).
    let mut start_drift = 0f32;
    for _ in 0..2 {
        for x in x_mid..(x_mid + 32).min(w) {
            if let Some(centre) = centre_near(x, predict(x) + start_drift) {
                start_drift =
                    (start_drift + 0.3 * (centre - predict(x) - start_drift)).clamp(-5.0, 5.0);
            }
        }
    }
    for dir in [1i64, -1] {
        let mut drift = start_drift;
        for xu in outwards(x_mid, w, dir) {
            let yf = predict(xu) + drift;
            if yf < 0.0 || yf > (h - 1) as f32 {
                continue;
            }
            track[xu] = Some(yf);
            if let Some(centre) = centre_near(xu, yf) {
                drift = (drift + 0.3 * (centre - yf)).clamp(-5.0, 5.0);
            }
        }
    }
    track
}

/// Resolution, in bins per pixel, of a ruling's cross-profile in [`level_along`].
const PROFILE_BINS_PER_PX: f32 = 4.0;

/// The ruling's strength along one track, raised into `level`. Its cross-profile is
/// measured against the sub-pixel distance `t = y − centre` of each pixel from the track, in
/// quarter-pixel bins: a slightly sloped line's rows meet it at every phase, and a profile by
/// whole-pixel offsets mixed line and paper samples and left part of every line in place.
fn level_along(strength: &[u8], level: &mut [u8], w: usize, h: usize, track: &[Option<f32>]) {
    let reach = FLATTEN_BAND as f32 + 0.5;
    let nbins = (2.0 * reach * PROFILE_BINS_PER_PX) as usize + 1;
    let bin_of = |t: f32| ((t + reach) * PROFILE_BINS_PER_PX).round() as usize;
    let nchunks = w.div_ceil(FLATTEN_CHUNK);
    // The band's pixels of column x, with their bins.
    let band = |x: usize| {
        let yf = track[x];
        let (lo, hi) = match yf {
            Some(yf) => (
                ((yf - reach).ceil().max(0.0)) as usize,
                ((yf + reach).floor().min((h - 1) as f32)) as usize,
            ),
            None => (1, 0),
        };
        (lo..=hi).map(move |y| (y, bin_of(y as f32 - yf.unwrap_or(0.0))))
    };
    // Samples per stretch and bin.
    let mut chunks: Vec<Vec<Vec<u8>>> = vec![vec![Vec::new(); nbins]; nchunks];
    for x in 0..w {
        for (y, b) in band(x) {
            chunks[x / FLATTEN_CHUNK][b.min(nbins - 1)].push(strength[y * w + x]);
        }
    }
    let half = FLATTEN_WINDOW / 2;
    let mut samples: Vec<u8> = Vec::new();
    let levels: Vec<Vec<Option<u8>>> = (0..nchunks)
        .map(|j| {
            (0..nbins)
                .map(|b| {
                    samples.clear();
                    for chunk in &chunks[j.saturating_sub(half)..=(j + half).min(nchunks - 1)] {
                        samples.extend_from_slice(&chunk[b]);
                    }
                    if samples.is_empty() {
                        return None;
                    }
                    let mid = samples.len() / 2;
                    Some(*samples.select_nth_unstable(mid).1)
                })
                .collect()
        })
        .collect();
    for x in 0..w {
        let line = &levels[x / FLATTEN_CHUNK];
        for (y, b) in band(x) {
            if let Some(e) = line[b.min(nbins - 1)] {
                let l = &mut level[y * w + x];
                *l = (*l).max(e);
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
    let mut hits: Vec<usize> = Vec::new();
    for_each_column(ink, w, h, s, c, rho, |x, hit| {
        if hit {
            hits.push(x);
        }
    });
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
    for_each_column(ink, w, h, s, c, rho, |x, hit| {
        if hit {
            hits = match last {
                Some(l) if x - l <= MAX_GAP => hits + 1,
                _ => 1,
            };
            best = best.max(hits);
            last = Some(x);
        }
    });
    best
}

/// Calls `visit(x, hit)` for each column `x` of the picture in order, `hit` saying whether ink
/// lies within ±1 px of the line `y·c − x·s = rho` there (rows `yc − 1 ..= yc + 1` inside the
/// picture, `yc` the line's height rounded as [`round_to_i64`] does).
///
/// The heights are worked out 64 columns at a time by [`line_heights`], in a loop that
/// vectorises: one by one, the division and the rounding were most of the time of measuring
/// lines.
fn for_each_column(
    ink: &[u8],
    w: usize,
    h: usize,
    s: f32,
    c: f32,
    rho: f32,
    mut visit: impl FnMut(usize, bool),
) {
    let mut heights = [0i32; 64];
    for x0 in (0..w).step_by(64) {
        let heights = &mut heights[..64.min(w - x0)];
        line_heights(s, c, rho, x0, h, heights);
        for (i, &yc) in heights.iter().enumerate() {
            let (x, yc) = (x0 + i, yc as i64);
            let hit = if yc >= 1 && yc + 1 < h as i64 {
                // All three rows inside (the usual case): one test of the three pixels.
                let at = (yc as usize - 1) * w + x;
                ink[at] | ink[at + w] | ink[at + 2 * w] != 0
            } else {
                ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1)).any(|y| ink[y as usize * w + x] != 0)
            };
            visit(x, hit);
        }
    }
}

/// The heights `round((rho + x · s) / c)` of a line at the columns `x0 ..` (one per slot of
/// `out`), rounded halves away from zero as [`round_to_i64`] does, for a picture `h` high.
/// Heights more than 4 px off the picture are given as 4 px off (their rows hold no ink
/// within ±1 px either way). Every step is a float operation that vectorises: the quotient is
/// the same float as `(rho + x as f32 * s) / c`; it is clamped, and then rounded through its
/// magnitude, with [`truncate_small`] and the fraction left (exact below 2²³). A NaN height
/// gives 0, as `round_to_i64` gives.
fn line_heights(s: f32, c: f32, rho: f32, x0: usize, h: usize, out: &mut [i32]) {
    let (lowest, highest) = (-4.0f32, h as f32 + 4.0);
    for (i, y) in out.iter_mut().enumerate() {
        let x = (x0 + i) as i32 as f32;
        let v = ((rho + x * s) / c).clamp(lowest, highest);
        let magnitude = v.abs();
        let whole = truncate_small(magnitude);
        let rounded = (whole + u32::from(magnitude - whole as f32 >= 0.5)) as i32;
        *y = if v < 0.0 { -rounded } else { rounded };
    }
}

/// `v.round() as i64` (halves away from zero) without the library call that `f32::round` is on
/// this target (it was a tenth of the time of measuring lines): truncated, then moved by one
/// where the fraction is at least a half. Below 2²³ the fraction `v − trunc(v)` is exact, so
/// the value is the same (a test checks it); larger values, infinities and NaN go through
/// `f32::round`.
#[inline(always)]
fn round_to_i64(v: f32) -> i64 {
    if v.is_nan() || v.abs() >= 8_388_608.0 {
        return v.round() as i64;
    }
    let t = v as i64;
    let fraction = v - t as f32;
    t + i64::from(fraction >= 0.5) - i64::from(fraction <= -0.5)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    /// [`super::round_to_i64`] is `round() as i64` on every `f32` near the halves and on a
    /// spread of all the others (infinities and NaN included).
    #[test]
    fn rounding_is_the_library_rounding() {
        let check = |v: f32| assert_eq!(super::round_to_i64(v), v.round() as i64, "{v}");
        for bits in (0..=u32::MAX).step_by(997) {
            check(f32::from_bits(bits));
        }
        for i in -70_000i32..70_000 {
            let half = i as f32 + 0.5;
            for v in [
                half,
                f32::from_bits(half.to_bits() - 1),
                f32::from_bits(half.to_bits() + 1),
            ] {
                check(v);
            }
            check(i as f32);
        }
        for v in [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            8_388_608.0,
            -8_388_607.5,
            0.49999997,
        ] {
            check(v);
        }
    }

    /// [`super::truncate_small`] is `as usize` on every `f32` below 2²³ near the integers and
    /// on a spread of all the others; negative values and NaN give 0 as `as` does.
    #[test]
    fn small_truncation_is_the_cast() {
        let check = |v: f32| {
            let want = if (0.0..8_388_608.0).contains(&v) {
                v as usize
            } else {
                0
            };
            assert_eq!(super::truncate_small(v) as usize, want, "{v}");
        };
        for bits in (0..=u32::MAX).step_by(997) {
            check(f32::from_bits(bits));
        }
        for i in 0..70_000u32 {
            let v = i as f32;
            check(v);
            check(f32::from_bits(v.to_bits() + 1));
            if i > 0 {
                check(f32::from_bits(v.to_bits() - 1));
            }
            check(v + 0.5);
        }
        for v in [
            -0.0,
            -0.4,
            -1.0,
            f32::NAN,
            f32::NEG_INFINITY,
            8_388_607.5,
            8_388_607.0,
        ] {
            check(v);
        }
    }

    proptest! {
        /// A line's heights and column hits, 64 columns at a time, are those worked out column
        /// by column as before (`round_to_i64` of the quotient, then the rows within ±1 px
        /// inside the picture), for lines anywhere on, near and far off the picture.
        #[test]
        fn column_hits_match_the_column_by_column_test(
            w in 1usize..150, h in 1usize..30, density in 0u8..=255,
            data in proptest::collection::vec(any::<u8>(), 150 * 30),
            angle in -0.27f32..0.27, rho in -60.0f32..60.0,
        ) {
            let ink: Vec<u8> = data[..w * h].iter().map(|&v| u8::from(v < density / 4)).collect();
            let (s, c) = (angle.sin(), angle.cos());
            let mut heights = vec![0i32; w];
            super::line_heights(s, c, rho, 0, h, &mut heights);
            let mut hits = Vec::new();
            super::for_each_column(&ink, w, h, s, c, rho, |x, hit| hits.push((x, hit)));
            prop_assert_eq!(hits.len(), w);
            for x in 0..w {
                let yc = super::round_to_i64((rho + x as f32 * s) / c);
                prop_assert_eq!(heights[x] as i64, yc.clamp(-4, h as i64 + 4), "x {}", x);
                let hit = ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1))
                    .any(|y| ink[y as usize * w + x] != 0);
                prop_assert_eq!(hits[x], (x, hit));
            }
        }

        /// The half-resolution points, sixteen and four at a time, are those of the plain loop,
        /// in order.
        #[test]
        fn half_resolution_points_match_the_plain_loop(
            w in 2usize..60, h in 2usize..12, density in 0u8..=255,
            data in proptest::collection::vec(any::<u8>(), 60 * 12),
        ) {
            let found_on: Vec<u8> =
                data[..w * h].iter().map(|&v| u8::from(v < density / 16)).collect();
            let (hw, hh) = (w / 2, h / 2);
            let mut plain = Vec::new();
            for y in 0..hh {
                for x in 0..hw {
                    let i = 2 * y * w + 2 * x;
                    if found_on[i] | found_on[i + 1] | found_on[i + w] | found_on[i + w + 1] != 0 {
                        plain.push((x as f32, y as f32));
                    }
                }
            }
            prop_assert_eq!(super::half_resolution_points(&found_on, w, hw, hh), plain);
        }

        /// The tiled transpose equals the plain one, edges included.
        #[test]
        fn tiled_transpose_matches_the_plain_one(
            w in 1usize..40, h in 1usize..40,
            data in proptest::collection::vec(any::<u8>(), 40 * 40),
        ) {
            let src = &data[..w * h];
            let got = super::transpose(src, w, h);
            let mut want = vec![0u8; w * h];
            for y in 0..h {
                for x in 0..w {
                    want[x * h + y] = src[y * w + x];
                }
            }
            prop_assert_eq!(got, want);
        }
    }
    use super::*;

    #[test]
    fn walks_go_outwards_from_the_middle_to_each_edge() {
        let walk = |x_mid, w, dir| super::outwards(x_mid, w, dir).collect::<Vec<usize>>();
        assert_eq!(walk(3, 5, 1), [3, 4]);
        assert_eq!(walk(3, 5, -1), [2, 1, 0]);
        assert!(walk(5, 5, 1).is_empty());
        assert_eq!(walk(5, 5, -1), [4, 3, 2, 1, 0]);
        assert!(walk(0, 5, -1).is_empty());
        assert!(walk(7, 5, 1).is_empty());
        assert!(walk(7, 5, -1).is_empty());
    }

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

    /// Strength of ink of strength `a` over ink of strength `b` (transmissions multiply).
    fn over(a: u8, b: u8) -> u8 {
        (255 - (255 - a as u32) * (255 - b as u32) / 255) as u8
    }

    #[test]
    fn flattening_divides_a_grid_out_and_keeps_a_stroke_lying_along_it() {
        // Squared paper: 2 px grid lines of strength 60 every 18 px, both ways, with a little
        // grain, printed in one pass (a crossing is no darker than a line); a pencil stroke of
        // strength 70 lying along one horizontal line for 60 px, and one crossing the grid
        // vertically between two vertical lines.
        let (w, h) = (600, 400);
        let mut s = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let grain = ((x * 7 + y * 13) % 5) as u8;
                let on_grid = y % 18 < 2 || x % 18 < 2;
                s[y * w + x] = if on_grid { 60 + grain } else { grain };
            }
        }
        let along: Vec<usize> = (200..260)
            .flat_map(|x| [180 * w + x, 181 * w + x])
            .collect();
        let across: Vec<usize> = (150..230)
            .flat_map(|y| [y * w + 404, y * w + 405])
            .collect();
        for &i in along.iter().chain(&across) {
            s[i] = over(s[i], 70);
        }
        let detect: Vec<u8> = s.iter().map(|&v| u8::from(v > 30)).collect();
        let flattened = flatten_rulings(&mut s, &detect, w, h, (w, h), 0.25);
        // It says what it did: both families found (the lines the search on `detect` finds),
        // and the strength changed.
        assert!(flattened.changed);
        assert_eq!(
            flattened.rulings.rows,
            lines_found_on(&detect, w, h, w, 0.25),
            "rows"
        );
        assert_eq!(
            flattened.rulings.cols,
            lines_found_on(&transpose(&detect, w, h), h, w, h, 0.25),
            "columns"
        );
        let grid_left = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| y % 18 < 2 || x % 18 < 2)
            .filter(|&(x, y)| !((195..265).contains(&x) && (176..186).contains(&y)))
            .filter(|&(x, y)| !((399..410).contains(&x) && (145..235).contains(&y)))
            .map(|(x, y)| s[y * w + x])
            .max()
            .unwrap();
        assert!(grid_left < 16, "grid strength left: {grid_left}");
        for &i in along.iter().chain(&across) {
            assert!((55..=90).contains(&s[i]), "stroke pixel {i}: {}", s[i]);
        }
    }

    /// On plain paper (strokes, no rulings) nothing is found and nothing changes, so the
    /// sheet's second search may be skipped.
    #[test]
    fn flattening_plain_paper_changes_nothing() {
        let (w, h) = (300, 200);
        let mut s: Vec<u8> = (0..w * h).map(|i| ((i * 7) % 5) as u8).collect();
        // Strokes covering a fifth of the page's width or height: less than a ruling's quarter.
        for y in 80..120 {
            for x in [100, 101, 200, 201] {
                s[y * w + x] = 90;
            }
        }
        for x in 120..180 {
            s[100 * w + x] = 90;
        }
        let before = s.clone();
        let detect: Vec<u8> = s.iter().map(|&v| u8::from(v > 30)).collect();
        let flattened = flatten_rulings(&mut s, &detect, w, h, (w, h), 0.25);
        assert_eq!(flattened.rulings, Rulings::default());
        assert!(!flattened.changed);
        assert_eq!(s, before);
    }

    #[test]
    fn squared_paper_yields_only_its_own_two_families_of_lines() {
        // 2 px grid every 18 px: at 15° the accumulator also peaks (a slanted line meets the
        // grid often enough to be covered), but those lines are not of the family.
        let (w, h) = (600, 400);
        let ink: Vec<u8> = (0..w * h)
            .map(|i| u8::from((i / w) % 18 < 2 || (i % w) % 18 < 2))
            .collect();
        let lines = candidate_lines(&ink, w, h, w, 0.25).expect("lines").lines;
        assert!(!lines.is_empty());
        // Angle step 30 is 0°: every line kept lies within the fit's tolerance of it.
        for &(k, _) in &lines {
            assert!(
                (k as f32 - 30.0).abs() <= FAMILY_TOLERANCE,
                "line at step {k}"
            );
        }
        let mut lines = vec![(30, 10), (30, 19), (31, 28), (30, 37), (60, 40), (0, 50)];
        let votes = [300, 290, 295, 300, 200, 150];
        keep_one_family(&mut lines, &votes);
        assert_eq!(lines, vec![(30, 10), (30, 19), (31, 28), (30, 37)]);
    }
}
