//! Angular ink profile around the glyph's centroid, aligned on the loop's gap: a chirality
//! feature for ↻ vs ↺ that does not depend on where the child started the loop.
//!
//! A rotation arrow is a loop of about 270–350° with a head at the end of the stroke. Walking
//! round the loop *clockwise* (on the page), a ↻ reaches its head and then the gap; a ↺ reaches
//! the gap and then its head. Where the loop starts is random, so absolute angles mean nothing —
//! but the order "head, then gap" versus "gap, then head" is exactly the difference between the
//! two classes, and it survives any rotation while flipping under a mirror.
//!
//! So the ink of the redrawn glyph is binned by its angle around the ink centroid
//! ([`ANGLE_BINS`] = 36 bins of 10°, increasing clockwise on the page since image y points down);
//! the profile is circularly shifted so that the middle of the gap (the longest run of nearly
//! empty bins, ink weighted by 1/r so an oval's narrow ends do not look empty) is bin 0. Per
//! bin the group keeps the ink share and the spread of the radius (a head's barbs stick out of
//! the loop, so the spread peaks at the head). Two summary values follow: the ink share of the
//! 90° just after the gap minus that just before it, and the same difference of radial spread;
//! their signs are the "head after / before the gap" cue. The *spread* asymmetry is the
//! reliable one: the head's barbs cross the gap when it is narrow, which often flips the ink
//! asymmetry. So the test holds the spread asymmetry to its sign on drawn loops (any start
//! angle, 280–340° sweeps); both stay in the vector.
//! 36 bins resolve a head (typically 20–40° of arc) while staying coarse against wobble.
//! For straight arrows the profile is still defined and simply carries other information.

use crate::normalise::Bitmap;

/// Number of angle bins (10° each).
pub const ANGLE_BINS: usize = 36;
/// Number of values in the group: ink share and radial spread per bin, and two asymmetries.
pub const ANGULAR_LEN: usize = 2 * ANGLE_BINS + 2;

/// Names `angle_ink_{bin}`, `angle_spread_{bin}`, `angle_ink_asymmetry`, `angle_spread_asymmetry`.
pub fn names() -> Vec<String> {
    let mut n: Vec<String> = (0..ANGLE_BINS).map(|i| format!("angle_ink_{i}")).collect();
    n.extend((0..ANGLE_BINS).map(|i| format!("angle_spread_{i}")));
    n.push("angle_ink_asymmetry".into());
    n.push("angle_spread_asymmetry".into());
    n
}

/// The gap-aligned angular profile of the glyph's ink.
pub(crate) fn profile(glyph: &Bitmap) -> Vec<f64> {
    profile_of_points(&glyph.pixels())
}

fn profile_of_points(pixels: &[(usize, usize)]) -> Vec<f64> {
    let mut out = vec![0.0; ANGULAR_LEN];
    if pixels.is_empty() {
        return out;
    }
    let n = pixels.len() as f64;
    let cx = pixels.iter().map(|p| p.0 as f64).sum::<f64>() / n;
    let cy = pixels.iter().map(|p| p.1 as f64).sum::<f64>() / n;
    let mut mass = [0.0f64; ANGLE_BINS];
    let mut r_sum = [0.0f64; ANGLE_BINS];
    let mut r2_sum = [0.0f64; ANGLE_BINS];
    let mut count = [0.0f64; ANGLE_BINS];
    let mut weight_sum = 0.0;
    let mut mean_r = 0.0;
    for &(x, y) in pixels {
        let (dx, dy) = (x as f64 - cx, y as f64 - cy);
        let r = dx.hypot(dy);
        mean_r += r;
        // atan2 with image y down: the angle grows clockwise as seen on the page.
        let angle = dy.atan2(dx).rem_euclid(std::f64::consts::TAU);
        let bin =
            ((angle / std::f64::consts::TAU * ANGLE_BINS as f64) as usize).min(ANGLE_BINS - 1);
        // Weight by 1/r: ink per unit angle of a loop grows with its radius, so without this the
        // ends of an oval's minor axis would look as empty as the gap.
        let w = 1.0 / r.max(1.0);
        mass[bin] += w;
        weight_sum += w;
        count[bin] += 1.0;
        r_sum[bin] += r;
        r2_sum[bin] += r * r;
    }
    mean_r = (mean_r / n).max(1e-9);
    let spread: Vec<f64> = (0..ANGLE_BINS)
        .map(|b| {
            if count[b] < 1.0 {
                0.0
            } else {
                let m = r_sum[b] / count[b];
                ((r2_sum[b] / count[b] - m * m).max(0.0)).sqrt() / mean_r
            }
        })
        .collect();
    // The gap: the longest circular run of (nearly) empty bins; without one, the emptiest 3-bin
    // stretch. Measuring the head side and the tail side from the run's two *edges* keeps a wide
    // gap (a loop of only 270°) from swallowing the windows that compare them.
    let mean_mass = mass.iter().sum::<f64>() / ANGLE_BINS as f64;
    let empty: Vec<bool> = mass.iter().map(|&m| m < 0.25 * mean_mass).collect();
    let (mut run_start, mut run_len) = (0usize, 0usize);
    if empty.iter().any(|&e| e) && !empty.iter().all(|&e| e) {
        for start in 0..ANGLE_BINS {
            // Runs start right after a non-empty bin.
            if !empty[start] || empty[(start + ANGLE_BINS - 1) % ANGLE_BINS] {
                continue;
            }
            let len = (0..ANGLE_BINS)
                .take_while(|k| empty[(start + k) % ANGLE_BINS])
                .count();
            if len > run_len {
                (run_start, run_len) = (start, len);
            }
        }
    }
    if run_len == 0 {
        let window = |b: usize| {
            (0..3)
                .map(|k| mass[(b + ANGLE_BINS - 1 + k) % ANGLE_BINS])
                .sum::<f64>()
        };
        let gap =
            (0..ANGLE_BINS).fold(0, |best, b| if window(b) < window(best) { b } else { best });
        (run_start, run_len) = (gap, 1);
    }
    let centre = run_start + run_len / 2;
    for i in 0..ANGLE_BINS {
        let b = (centre + i) % ANGLE_BINS;
        out[i] = mass[b] / weight_sum.max(1e-9);
        out[ANGLE_BINS + i] = spread[b];
    }
    let quarter = ANGLE_BINS / 4;
    let after_gap = |k: usize| (run_start + run_len + k) % ANGLE_BINS;
    let before_gap = |k: usize| (run_start + ANGLE_BINS - 1 - k) % ANGLE_BINS;
    let side = |values: &dyn Fn(usize) -> f64, pick: &dyn Fn(usize) -> usize| {
        (0..quarter).map(|k| values(pick(k))).sum::<f64>()
    };
    let ink = |b: usize| mass[b] / weight_sum.max(1e-9);
    let spr = |b: usize| spread[b];
    out[2 * ANGLE_BINS] = side(&ink, &after_gap) - side(&ink, &before_gap);
    out[2 * ANGLE_BINS + 1] = (side(&spr, &after_gap) - side(&spr, &before_gap)) / quarter as f64;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clockwise (on the page) loop of `sweep` degrees starting at `start`, with a two-barb head
    /// at its end, as points on a 64×64 grid. `clockwise = false` draws its mirror image.
    fn loop_glyph(start_deg: f64, sweep_deg: f64, clockwise: bool) -> Vec<(usize, usize)> {
        let mut pts = Vec::new();
        let (c, r) = (32.0, 20.0);
        let dir = if clockwise { 1.0 } else { -1.0 };
        let steps = 400;
        let mut end = (0.0, 0.0, 0.0);
        for i in 0..=steps {
            let a = (start_deg + dir * sweep_deg * i as f64 / steps as f64).to_radians();
            let (x, y) = (c + r * a.cos(), c + r * a.sin());
            pts.push((x.round() as usize, y.round() as usize));
            end = (x, y, a);
        }
        // Travel direction at the end (tangent), and two barbs pointing back from the tip.
        let (ex, ey, a) = end;
        let (tx, ty) = (-a.sin() * dir, a.cos() * dir);
        for side in [-1.0f64, 1.0] {
            let (bx, by) = (-tx * 0.8 - side * ty * 0.6, -ty * 0.8 + side * tx * 0.6);
            for k in 0..8 {
                let t = k as f64;
                pts.push((
                    (ex + bx * t).round() as usize,
                    (ey + by * t).round() as usize,
                ));
            }
        }
        pts
    }

    #[test]
    fn names_match_length() {
        assert_eq!(names().len(), ANGULAR_LEN);
        assert_eq!(profile_of_points(&[]).len(), ANGULAR_LEN);
    }

    #[test]
    fn spread_asymmetry_sign_tells_clockwise_from_counter_clockwise_at_any_start() {
        for start in (0..360).step_by(17) {
            for sweep in [280.0, 310.0, 340.0] {
                let cw = profile_of_points(&loop_glyph(start as f64, sweep, true));
                let ccw = profile_of_points(&loop_glyph(start as f64, sweep, false));
                let (a, b) = (cw[2 * ANGLE_BINS + 1], ccw[2 * ANGLE_BINS + 1]);
                assert!(
                    a < 0.0 && b > 0.0,
                    "start {start} sweep {sweep}: clockwise {a}, counter-clockwise {b}"
                );
            }
        }
    }

    #[test]
    fn profile_is_rotation_invariant_up_to_binning() {
        let a = profile_of_points(&loop_glyph(10.0, 300.0, true));
        let b = profile_of_points(&loop_glyph(190.0, 300.0, true));
        let d: f64 = a
            .iter()
            .zip(&b)
            .take(ANGLE_BINS)
            .map(|(x, y)| (x - y).abs())
            .sum();
        assert!(
            d < 0.25,
            "ink profiles of a loop and its half-turn differ by {d}"
        );
    }
}
