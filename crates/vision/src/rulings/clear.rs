//! Binary removal of rulings: each line found is walked at full resolution, and the thin ink
//! runs across it are cleared (see the module docs of [`crate::rulings`]).

use super::Line;
use super::hough::{Candidates, candidate_lines, full_resolution_rho, near_lines, refine_line};
use super::measure::{best_anchor, covered_length, outwards, thin_runs_near};
use crate::plane::Plane;

/// Finds the near-horizontal rulings on `ink` and clears them from it: each line of the
/// family covering `frac` of `span`, when the family holds at least `min_lines` distinct lines.
/// The lines are found (votes, covered length) on `ink` as it is being cleared.
pub(super) fn remove_horizontal(
    ink: &mut Plane<u8>,
    span: usize,
    frac: f32,
    max_thickness: usize,
    min_lines: usize,
) {
    let Some(candidates) = candidate_lines(ink, span, frac) else {
        return;
    };
    if min_lines > 1 && family_size(ink, &candidates, span, frac) < min_lines {
        return;
    }
    let Candidates { lines, angles, off } = candidates;
    for (k, r) in lines {
        let (len, line) = refine_line(ink, &angles, k, r, off);
        if (len as f32) < frac * span as f32 {
            continue;
        }
        clear_line(ink, line, max_thickness);
    }
}

/// The number of distinct lines among the candidates that cover `frac` of `span`, told apart
/// by their height at the middle column (maxima of one stroke at neighbouring angles or offsets
/// are one line; rulings of a family lie ≥ 4 half-resolution px apart). Counted on the
/// untouched ink, before any line is cleared.
fn family_size(ink: &Plane<u8>, candidates: &Candidates, span: usize, frac: f32) -> usize {
    let middle = ink.width() as f32 / 2.0;
    let mut ys: Vec<f32> = Vec::new();
    for &(k, r) in &candidates.lines {
        let rho0 = full_resolution_rho(r, candidates.off);
        let mut best = (0usize, 0f32);
        for (s, c, rho) in near_lines(&candidates.angles, k, rho0) {
            let len = covered_length(ink, (s, c, rho));
            if len > best.0 {
                best = (len, (rho + middle * s) / c);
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
    n
}

/// Clears one ruling from `ink`: the thin ink runs across it along its track.
///
/// The line is walked in both directions from its best-covered point, tracking a small drift
/// (angle quantisation, paper curl, lens distortion): the centre of the thin ink near the
/// prediction pulls the track, by at most ±5 px in all. Two walks: the first measures the
/// line's own thickness (median cross-run), the second clears only runs at most 2 px thicker —
/// a glyph stroke lying along a ruling (the arm of ↰ on a line) is thicker than the ruling and
/// survives.
pub(super) fn clear_line(ink: &mut Plane<u8>, line: Line, max_thickness: usize) {
    let x_mid = best_anchor(ink, line);
    let mut runs: Vec<usize> = Vec::new();
    walk(
        ink,
        line,
        x_mid,
        max_thickness,
        &mut |top: usize, bot: usize| {
            runs.push(bot - top);
            false
        },
    );
    if runs.is_empty() {
        return;
    }
    runs.sort_unstable();
    let limit = (runs[runs.len() / 2] + 3).min(max_thickness);
    walk(
        ink,
        line,
        x_mid,
        max_thickness,
        &mut |top: usize, bot: usize| bot - top < limit,
    );
}

/// One walk of [`clear_line`] along `line` from `x_mid` outwards, both ways: at each column,
/// each thin run across the line (under `max_thickness`) pulls the track, and those whose
/// centre lies within 2.5 px of it are shown to `on_run(top, bot)` (their first and last rows), which says whether
/// to clear the run.
fn walk(
    ink: &mut Plane<u8>,
    (s, c, rho): Line,
    x_mid: usize,
    max_thickness: usize,
    on_run: &mut dyn FnMut(usize, usize) -> bool,
) {
    let (w, h) = ink.dimensions();
    for dir in [1i64, -1] {
        let mut drift = 0f32;
        for xu in outwards(x_mid, w, dir) {
            let yf = (rho + xu as f32 * s) / c + drift;
            if yf < -4.0 || yf > h as f32 + 4.0 {
                continue;
            }
            if let Some(pull) = column_runs(ink, xu, yf, max_thickness, on_run) {
                drift = (drift + 0.3 * pull).clamp(-5.0, 5.0);
            }
        }
    }
}

/// The thin runs across the line in column `x` within ±3 px of its height `yf`, for [`walk`]:
/// each shown to `on_run` when near the track (and cleared when it says so); returns the pull
/// on the track (the mean of the runs' centres, less `yf`), `None` without thin runs.
fn column_runs(
    ink: &mut Plane<u8>,
    x: usize,
    yf: f32,
    max_thickness: usize,
    on_run: &mut dyn FnMut(usize, usize) -> bool,
) -> Option<f32> {
    let (mut sum, mut n) = (0f32, 0f32);
    let mut cleared = [(0, 0); 4];
    let mut n_cleared = 0;
    for (top, bot) in thin_runs_near(ink, x, yf, max_thickness) {
        let centre = (top + bot) as f32 / 2.0;
        sum += centre;
        n += 1.0;
        if (centre - yf).abs() <= 2.5 && on_run(top, bot) {
            cleared[n_cleared] = (top, bot);
            n_cleared += 1;
        }
    }
    for &(top, bot) in &cleared[..n_cleared] {
        for yy in top..=bot {
            ink[(x, yy)] = 0;
        }
    }
    (n > 0.0).then(|| sum / n - yf)
}
