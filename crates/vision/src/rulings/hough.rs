//! Finding the rulings of one direction: the Hough accumulator of a half-resolution map, its
//! peaks, the one family of parallel lines among them, each refined at full resolution.

use super::Line;
use super::measure::{covered_length, truncate_small};
use crate::plane::Plane;

/// Line directions searched: −15° … +15° in 0.5° steps.
pub(super) const ANGLE_STEPS: usize = 61;

/// Least votes, as a share of the strongest line's, of the lines the family's angle is fitted on.
const FAMILY_FIT_SHARE: f32 = 0.6;

/// Largest distance, in angle steps (0.5°), between a line and the family's fitted angle.
const FAMILY_TOLERANCE: f32 = 3.0;

/// The Hough stage: peaks of the line accumulator of a map (at half resolution) with at least
/// `frac` of `span` in votes, local maxima over ±2 angle steps and ±3 offset bins, of one
/// family ([`keep_one_family`]).
pub(super) struct Candidates {
    /// Each line as `(angle step, offset bin)`.
    pub lines: Vec<(usize, usize)>,
    /// `(sin, cos)` per angle step.
    pub angles: Vec<(f32, f32)>,
    /// The shift that makes offsets non-negative.
    pub off: f32,
}

/// The lines of the horizontal family found on `found_on`, refined, that cover at least `frac`
/// of `span`.
pub(super) fn lines_found_on(found_on: &Plane<u8>, span: usize, frac: f32) -> Vec<Line> {
    let Some(Candidates { lines, angles, off }) = candidate_lines(found_on, span, frac) else {
        return Vec::new();
    };
    lines
        .into_iter()
        .filter_map(|(k, r)| {
            let (len, line) = refine_line(found_on, &angles, k, r, off);
            ((len as f32) >= frac * span as f32).then_some(line)
        })
        .collect()
}

/// Finds the [`Candidates`] on `found_on`.
pub(super) fn candidate_lines(found_on: &Plane<u8>, span: usize, frac: f32) -> Option<Candidates> {
    let (hw, hh) = (found_on.width() / 2, found_on.height() / 2);
    if hw < 8 || hh < 8 {
        return None;
    }
    let pts = half_resolution_points(found_on);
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
    let acc = accumulate(&pts, &angles, off, nrho);
    let pair = |k: usize, r: usize| acc[k * nrho + r] + acc[k * nrho + r + 1];
    let mut lines = peaks(&pair, nrho, min_votes);
    let votes: Vec<u32> = lines.iter().map(|&(k, r)| pair(k, r)).collect();
    keep_one_family(&mut lines, &votes);
    Some(Candidates { lines, angles, off })
}

/// The Hough accumulator of `pts`: `ANGLE_STEPS` rows of `nrho` offset bins.
///
/// Each point's cells at every angle are worked out together, in a loop over the angles that
/// vectorises, and then counted (one at a time, each angle's float offset, its conversion and
/// the cell's index are most of the search's time). The offsets are the same floats in the
/// same order, and are never negative (`off` is above `hw · sin 15°`).
fn accumulate(pts: &[(f32, f32)], angles: &[(f32, f32)], off: f32, nrho: usize) -> Vec<u32> {
    let mut acc = vec![0u32; ANGLE_STEPS * nrho];
    let (sines, cosines): (Vec<f32>, Vec<f32>) = angles.iter().copied().unzip();
    let (sines, cosines) = (&sines[..ANGLE_STEPS], &cosines[..ANGLE_STEPS]);
    let rows: [usize; ANGLE_STEPS] = std::array::from_fn(|k| k * nrho);
    let mut cells = [0usize; ANGLE_STEPS];
    for &(x, y) in pts {
        for k in 0..ANGLE_STEPS {
            let r = truncate_small(y * cosines[k] - x * sines[k] + off);
            cells[k] = rows[k] + r as usize;
        }
        for &cell in &cells {
            acc[cell] += 1;
        }
    }
    acc
}

/// The cells `(angle step, offset bin)` whose votes (`pair`: two adjacent offset bins) reach
/// `min_votes` and are a local maximum over ±2 angle steps and ±3 offset bins, ties broken by
/// position so that one of equal neighbours wins.
fn peaks(pair: &impl Fn(usize, usize) -> u32, nrho: usize, min_votes: u32) -> Vec<(usize, usize)> {
    let mut lines: Vec<(usize, usize)> = Vec::new();
    for k in 0..ANGLE_STEPS {
        for r in 0..nrho - 1 {
            let v = pair(k, r);
            if v < min_votes {
                continue;
            }
            let beaten = (k.saturating_sub(2)..=(k + 2).min(ANGLE_STEPS - 1)).any(|kk| {
                (r.saturating_sub(3)..=(r + 3).min(nrho - 2)).any(|rr| {
                    let u = pair(kk, rr);
                    (kk, rr) != (k, r) && (u > v || (u == v && (kk, rr) < (k, r)))
                })
            });
            if !beaten {
                lines.push((k, r));
            }
        }
    }
    lines
}

/// The points of the half-resolution grid of `found_on` with ink in their 2×2 pixels, row by
/// row. Sixteen of them (32 bytes of both rows), then four (eight bytes), are looked at
/// together first: most of a sheet holds no ink.
pub(super) fn half_resolution_points(found_on: &Plane<u8>) -> Vec<(f32, f32)> {
    let (hw, hh) = (found_on.width() / 2, found_on.height() / 2);
    let mut pts: Vec<(f32, f32)> = Vec::new();
    for y in 0..hh {
        let (top, bottom) = (found_on.row(2 * y), found_on.row(2 * y + 1));
        let inked = |x: usize| top[2 * x] | top[2 * x + 1] | bottom[2 * x] | bottom[2 * x + 1] != 0;
        let word = |row: &[u8], x: usize| {
            u64::from_le_bytes(row[2 * x..2 * x + 8].try_into().expect("eight bytes"))
        };
        let mut push_four = |x: usize| {
            if word(top, x) | word(bottom, x) != 0 {
                for x in x..x + 4 {
                    if inked(x) {
                        pts.push((x as f32, y as f32));
                    }
                }
            }
        };
        let mut x = 0;
        while x + 16 <= hw {
            let (t, b) = (&top[2 * x..2 * x + 32], &bottom[2 * x..2 * x + 32]);
            if t.iter().zip(b).fold(0u8, |any, (&t, &b)| any | t | b) != 0 {
                for x in (x..x + 16).step_by(4) {
                    push_four(x);
                }
            }
            x += 16;
        }
        while x + 4 <= hw {
            push_four(x);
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

/// Keeps only the lines of the one family of rulings: all of a sheet's lines in one direction
/// are images of parallel lines, so their angle is a smooth (in a perspective view, linear)
/// function of their offset. On squared paper the Hough accumulator also peaks at *every*
/// angle: a line slanted by 15° meets a horizontal grid line every few millimetres over ~20
/// columns and a vertical one every 18 px, so it finds ink in ~45 % of its columns, enough to
/// pass the coverage test, and clearing such phantom lines would cut every stroke on the page
/// as thin as the grid. The angle is fitted (angle = a + b·offset, by least squares on the
/// inliers of a Theil–Sen fit) on the strong lines, those with at least [`FAMILY_FIT_SHARE`]
/// of the strongest line's votes — a real ruling is covered along its whole length, a phantom
/// along under half — and a line more than [`FAMILY_TOLERANCE`] steps off the fit is dropped.
/// Fewer than 4 strong lines make no family, and all lines are kept.
pub(super) fn keep_one_family(lines: &mut Vec<(usize, usize)>, votes: &[u32]) {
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

/// The offset at full resolution of the centre of offset bins `r` and `r + 1`.
pub(super) fn full_resolution_rho(r: usize, off: f32) -> f32 {
    // Half-res line: y·c − x·s = r + 1 − off (centre of the two bins) ⇒ full res ×2.
    2.0 * (r as f32 + 1.0 - off) + 0.5
}

/// The lines near a Hough peak `(k, r)` at full resolution: ±1 angle step and ±1.5 px of
/// offset.
pub(super) fn near_lines(angles: &[(f32, f32)], k: usize, rho0: f32) -> impl Iterator<Item = Line> {
    angles[k.saturating_sub(1)..=(k + 1).min(ANGLE_STEPS - 1)]
        .iter()
        .flat_map(move |&(s, c)| [-1.5f32, -0.75, 0.0, 0.75, 1.5].map(|d| (s, c, rho0 + d)))
}

/// A Hough peak `(k, r)` refined at full resolution: of the [`near_lines`], the one with the
/// longest covered stretch ([`covered_length`]) on `found_on`, with that length. Votes count
/// pixels, so a short thick stroke can collect many; the line's *length* covered by ink must
/// reach the threshold too.
pub(super) fn refine_line(
    found_on: &Plane<u8>,
    angles: &[(f32, f32)],
    k: usize,
    r: usize,
    off: f32,
) -> (usize, Line) {
    let rho0 = full_resolution_rho(r, off);
    let mut best = (0usize, (0f32, 1f32, rho0));
    for line in near_lines(angles, k, rho0) {
        let len = covered_length(found_on, line);
        if len > best.0 {
            best = (len, line);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The half-resolution points, sixteen and four at a time, are those of the plain loop,
        /// in order.
        #[test]
        fn half_resolution_points_match_the_plain_loop(
            w in 2usize..60, h in 2usize..12, density in 0u8..=255,
            data in proptest::collection::vec(any::<u8>(), 60 * 12),
        ) {
            let found_on = Plane::from_vec(
                w,
                h,
                data[..w * h].iter().map(|&v| u8::from(v < density / 16)).collect(),
            );
            let mut plain = Vec::new();
            for y in 0..h / 2 {
                for x in 0..w / 2 {
                    let (x2, y2) = (2 * x, 2 * y);
                    let block = [(x2, y2), (x2 + 1, y2), (x2, y2 + 1), (x2 + 1, y2 + 1)];
                    if block.iter().any(|&at| found_on[at] != 0) {
                        plain.push((x as f32, y as f32));
                    }
                }
            }
            prop_assert_eq!(half_resolution_points(&found_on), plain);
        }
    }

    #[test]
    fn squared_paper_yields_only_its_own_two_families_of_lines() {
        // 2 px grid every 18 px: at 15° the accumulator also peaks (a slanted line meets the
        // grid often enough to be covered), but those lines are not of the family.
        let (w, h) = (600, 400);
        let ink = Plane::from_fn(w, h, |x, y| u8::from(y % 18 < 2 || x % 18 < 2));
        let lines = candidate_lines(&ink, w, 0.25).expect("lines").lines;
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
